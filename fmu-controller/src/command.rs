//! The command filter P(s) = ω²/(s² + 2ζω s + ω²) of eq. (33), critically damped (ζ = 1; the
//! paper's ω = 0.05 rad/s, 2ζω = 0.1 /s, by default), one per index channel (ΔV, Δh),
//! discretised exactly for a command held over each communication step (zero-order hold,
//! controller-spec §1).

use nalgebra::{Matrix2, Matrix3, Vector2};
use serde::{Deserialize, Serialize};

use crate::ControllerError;

/// ω of eq. (33), rad/s: the default of the parameter `command_omega`. The damping term 0.1 /s
/// of eq. (33) is 2ω (ζ = 1), kept critically damped for any ω.
pub const OMEGA_RAD_S: f64 = 0.05;
/// The ω accepted, rad/s (the parameter's declared range): with ωh ≤ `SETTLED` it keeps the
/// matrix exponential's entries (h and ω²h) below about 10⁹, where its scaling and squaring
/// returns; above that ωh the settled shortcut takes over. Far wider than a filter needs.
pub const OMEGA_RANGE_RAD_S: (f64, f64) = (1e-6, 1e3);

/// ωh beyond which e^(−ωh)(1 + ωh) underflows to zero (it does from about 745).
const SETTLED: f64 = 800.0;

/// The filter's exact ZOH discretisation for one step size: ξ_{k+1} = Φ ξ_k + Γ r_k with the
/// state ξ = [y, ẏ] of the companion form of P(s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Discretisation {
    step_s: f64,
    phi: Matrix2<f64>,
    gamma: Vector2<f64>,
}

impl Discretisation {
    /// Φ and Γ from one matrix exponential of the augmented matrix [[A, B], [0, 0]] h.
    fn new(omega_rad_s: f64, step_s: f64) -> Result<Self, ControllerError> {
        crate::check_step(step_s)?;
        if omega_rad_s * step_s > SETTLED {
            // Φ's entries, e^(−ωh) times polynomials in ωh, are below the smallest f64: the
            // filter has settled on the held command (P(0) = 1). The exponential is not asked:
            // nalgebra's squaring count overflows for h near 1e39 s and never returns.
            return Ok(Discretisation {
                step_s,
                phi: Matrix2::zeros(),
                gamma: Vector2::new(1.0, 0.0),
            });
        }
        let w2 = omega_rad_s * omega_rad_s;
        let damping = 2.0 * omega_rad_s;
        #[rustfmt::skip]
        let augmented = Matrix3::new(
            0.0, 1.0,      0.0,
            -w2, -damping, w2,
            0.0, 0.0,      0.0,
        ) * step_s;
        let e = augmented.exp();
        if e.iter().any(|x| !x.is_finite()) {
            return Err(ControllerError::BadStep(step_s));
        }
        Ok(Discretisation {
            step_s,
            phi: e.fixed_view::<2, 2>(0, 0).into_owned(),
            gamma: e.fixed_view::<2, 1>(0, 2).into_owned(),
        })
    }
}

/// Both channels of the command filter: Δz_ref (raw) in, Δz* = [ΔV*, Δh*] out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommandFilter {
    /// ω, rad/s.
    omega_rad_s: f64,
    /// Column j is channel j's state [y, ẏ] (m/s and m/s², or m and m/s).
    state: Matrix2<f64>,
    disc: Option<Discretisation>,
}

impl CommandFilter {
    /// A filter of bandwidth ω (rad/s) at rest (Δz* = 0); an error outside
    /// [`OMEGA_RANGE_RAD_S`].
    pub fn new(omega_rad_s: f64) -> Result<Self, ControllerError> {
        let (lo, hi) = OMEGA_RANGE_RAD_S;
        if !(lo..=hi).contains(&omega_rad_s) {
            return Err(ControllerError::BadParameter(format!(
                "command_omega must lie in [{lo:e}, {hi:e}] rad/s, got {omega_rad_s}"
            )));
        }
        Ok(CommandFilter {
            omega_rad_s,
            state: Matrix2::zeros(),
            disc: None,
        })
    }

    /// The filtered command Δz* at the current time.
    pub fn output(&self) -> Vector2<f64> {
        self.state.row(0).transpose()
    }

    /// Advance by `step_s` with the raw command `dz_ref` held; Φ, Γ are recomputed only when
    /// the step size changes.
    pub fn advance(&mut self, dz_ref: &Vector2<f64>, step_s: f64) -> Result<(), ControllerError> {
        let disc = match self.disc {
            Some(d) if d.step_s == step_s => d,
            _ => {
                let d = Discretisation::new(self.omega_rad_s, step_s)?;
                self.disc = Some(d);
                d
            }
        };
        let state = disc.phi * self.state + disc.gamma * dz_ref.transpose();
        // A command near the float range can overflow inside the filter; refusing it keeps
        // Δz* finite for the law and the outputs.
        if state.iter().any(|x| !x.is_finite()) {
            return Err(ControllerError::Diverged(format!(
                "the command filter left the floating-point range with the raw command [{:e}, {:e}]",
                dz_ref[0], dz_ref[1]
            )));
        }
        self.state = state;
        Ok(())
    }
}

/// The analytic unit step response of eq. (33), for the tests' checks: P(s) = 0.05²/(s² +
/// 0.1 s + 0.05²) is the double pole at −ω, ω = 0.05 rad/s (written out here, not taken from
/// the filter, so that a wrong filter constant fails them), y(t) = 1 − (1 + ω t) e^(−ω t).
#[cfg(test)]
pub fn unit_step_response(t_s: f64) -> f64 {
    step_response_at(0.05, t_s)
}

/// The unit step response of the critically damped P(s) = ω²/(s + ω)², ω in rad/s.
#[cfg(test)]
pub fn step_response_at(omega_rad_s: f64, t_s: f64) -> f64 {
    1.0 - (1.0 + omega_rad_s * t_s) * (-omega_rad_s * t_s).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_step_follows_the_analytic_response_at_every_sample() {
        let mut f = CommandFilter::new(OMEGA_RAD_S).unwrap();
        let r = Vector2::new(300.0, 3660.0);
        let h = 0.01;
        let mut worst: f64 = 0.0;
        for k in 1..=40_000 {
            f.advance(&r, h).unwrap();
            let y = unit_step_response(k as f64 * h);
            let out = f.output();
            worst = worst
                .max((out[0] / r[0] - y).abs())
                .max((out[1] / r[1] - y).abs());
        }
        assert!(worst < 1e-10, "worst relative deviation {worst}");
    }

    /// Another bandwidth keeps the filter critically damped: its response is that of the double
    /// pole at −ω.
    #[test]
    fn another_bandwidth_is_the_double_pole_there() {
        for omega in [0.01, 0.2, 3.0] {
            let mut f = CommandFilter::new(omega).unwrap();
            let r = Vector2::new(1.0, -2.0);
            for k in 1..=2000 {
                f.advance(&r, 0.01).unwrap();
                let y = step_response_at(omega, k as f64 * 0.01);
                assert!((f.output() - r * y).amax() < 1e-12, "omega {omega}, k {k}");
            }
        }
    }

    #[test]
    fn a_bandwidth_that_is_no_filter_is_refused() {
        for omega in [0.0, -0.05, 1e-7, 2e3, f64::NAN, f64::INFINITY] {
            let e = CommandFilter::new(omega).unwrap_err().to_string();
            assert!(e.contains("command_omega"), "{e}");
        }
    }

    #[test]
    fn step_size_change_is_exact_too() {
        let mut f = CommandFilter::new(OMEGA_RAD_S).unwrap();
        let r = Vector2::new(1.0, 1.0);
        f.advance(&r, 0.5).unwrap();
        f.advance(&r, 2.0).unwrap();
        assert!((f.output()[0] - unit_step_response(2.5)).abs() < 1e-13);
    }

    /// Steps long enough for the filter to settle, up to those near 1e39 s whose matrix
    /// exponential never returned: the output is the held command, and on either side of the
    /// settled branch's threshold the same to rounding.
    #[test]
    fn a_step_the_filter_settles_in_gives_the_held_command() {
        let r = Vector2::new(300.0, 3660.0);
        for h in [
            0.99 * SETTLED / OMEGA_RAD_S,
            1.01 * SETTLED / OMEGA_RAD_S,
            1e5,
            5.2e39,
            f64::MAX,
        ] {
            // From a state in motion towards another command, so that Φ is seen too.
            let mut f = CommandFilter::new(OMEGA_RAD_S).unwrap();
            for _ in 0..100 {
                f.advance(&Vector2::new(-50.0, 900.0), 0.5).unwrap();
            }
            f.advance(&r, h).unwrap();
            let err = (f.output() - r).norm() / r.norm();
            assert!(err < 1e-13, "h = {h:e} s: {:?}", f.output());
            let rate = f.state.row(1);
            assert!(rate.amax() < 1e-13 * r.norm(), "h = {h:e} s: rate {rate:?}");
        }
    }

    #[test]
    fn bad_step_sizes_are_errors() {
        let mut f = CommandFilter::new(OMEGA_RAD_S).unwrap();
        for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(f.advance(&Vector2::new(1.0, 1.0), h).is_err());
        }
        assert_eq!(f.output(), Vector2::zeros());
    }
}
