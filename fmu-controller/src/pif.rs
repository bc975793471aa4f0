//! The PIF law (eq. 18) and its discrete bookkeeping (controller-spec §3, steps 4–6):
//! v = K_ff Δz* − K1 Δx − K2 e_I − K3 Δu with K_ff = K1 G12 + K3 G22, ė_I = H Δx − Δz*,
//! Δu̇ = v.

use nalgebra::{Matrix2, SMatrix, Vector2};
use serde::{Deserialize, Serialize};

use crate::design::Gain;
use crate::steady_state::{index_matrix, SteadyState};
use crate::{ControllerError, State};

/// The gains of eq. (18) from K = [K1 K2 K3] and G.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PifGains {
    pub k1: SMatrix<f64, 2, 5>,
    pub k2: Matrix2<f64>,
    pub k3: Matrix2<f64>,
    /// K_ff = K1 G12 + K3 G22.
    pub kff: Matrix2<f64>,
}

impl PifGains {
    pub fn new(k: &Gain, g: &SteadyState) -> Self {
        let k1 = k.fixed_view::<2, 5>(0, 0).into_owned();
        let k2 = k.fixed_view::<2, 2>(0, 5).into_owned();
        let k3 = k.fixed_view::<2, 2>(0, 7).into_owned();
        PifGains {
            k1,
            k2,
            k3,
            kff: k1 * g.g12 + k3 * g.g22,
        }
    }
}

/// Box limits on Δu (the actuator limits as deviations from the trim commands).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InputLimits {
    pub lower: Vector2<f64>,
    pub upper: Vector2<f64>,
}

/// The law's memory: the command deviation Δu_k and the index error integral e_I,k.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PifState {
    /// Δu_k = [Δδ_T, Δδ_e (rad)].
    pub du: Vector2<f64>,
    /// e_I,k = ∫ (H Δx − Δz*) dt, [m, m·s].
    pub e_i: Vector2<f64>,
}

impl PifState {
    /// One communication step of `step_s` seconds: v_k (step 4), the clipped Euler update of
    /// Δu (step 5; the clip is the only anti-windup) and of e_I (step 6). Returns whether the
    /// clip acted.
    ///
    /// A law that has left the floating-point range (an integral grown to ±∞ over huge steps,
    /// a gain times ∞) is an error and leaves the state as it was: the clip would otherwise
    /// turn a NaN into a limit, a command that looks valid.
    pub fn advance(
        &mut self,
        gains: &PifGains,
        dx: &State,
        dz_star: &Vector2<f64>,
        limits: &InputLimits,
        step_s: f64,
    ) -> Result<bool, ControllerError> {
        crate::check_step(step_s)?;
        // NaN fails the comparisons too (the clip would pass a NaN limit on as the command),
        // and a lower bound of +∞ or an upper one of −∞ would make the command infinite.
        let usable = |i: usize| {
            let (lo, hi) = (limits.lower[i], limits.upper[i]);
            lo <= hi && lo < f64::INFINITY && hi > f64::NEG_INFINITY
        };
        if !(0..2).all(usable) {
            return Err(ControllerError::BadParameter(format!(
                "input limits need lower ≤ upper, got lower {:?}, upper {:?}",
                limits.lower.as_slice(),
                limits.upper.as_slice()
            )));
        }
        let v = gains.kff * dz_star - gains.k1 * dx - gains.k2 * self.e_i - gains.k3 * self.du;
        let unclipped = self.du + v * step_s;
        let e_i = self.e_i + (index_matrix() * dx - dz_star) * step_s;
        if unclipped.iter().chain(e_i.iter()).any(|x| !x.is_finite()) {
            return Err(ControllerError::Diverged(format!(
                "the PIF law left the floating-point range over a step of {step_s:?} s \
                 (du + h v = [{:e}, {:e}], e_I = [{:e}, {:e}])",
                unclipped[0], unclipped[1], e_i[0], e_i[1]
            )));
        }
        let clipped = unclipped.sup(&limits.lower).inf(&limits.upper);
        self.du = clipped;
        self.e_i = e_i;
        Ok(clipped != unclipped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wide() -> InputLimits {
        InputLimits {
            lower: Vector2::repeat(-1e9),
            upper: Vector2::repeat(1e9),
        }
    }

    fn steady() -> SteadyState {
        SteadyState {
            g12: SMatrix::<f64, 5, 2>::from_fn(|i, j| (i + 2 * j) as f64 * 0.5),
            g22: Matrix2::new(0.2, -0.1, 0.05, 0.3),
        }
    }

    fn gains() -> PifGains {
        let k = Gain::from_fn(|i, j| 0.1 * (i + 1) as f64 + 0.01 * j as f64);
        PifGains::new(&k, &steady())
    }

    #[test]
    fn law_is_eq_18_and_steps_follow_the_spec_order() {
        let g = gains();
        let mut s = PifState {
            du: Vector2::new(0.01, -0.02),
            e_i: Vector2::new(3.0, -4.0),
        };
        let dx = State::from_fn(|i, _| 0.1 * i as f64 - 0.2);
        let dz = Vector2::new(1.5, -2.5);
        let h = 0.01;
        let before = s;
        let saturated = s.advance(&g, &dx, &dz, &wide(), h).unwrap();
        let v = g.kff * dz - g.k1 * dx - g.k2 * before.e_i - g.k3 * before.du;
        assert!(!saturated);
        assert_eq!(s.du, before.du + v * h);
        assert_eq!(s.e_i, before.e_i + (Vector2::new(dx[0], dx[2]) - dz) * h);
    }

    /// K_ff = K1 G12 + K3 G22 is what makes the steady state of eq. (7)-(9) an equilibrium of
    /// the law: at Δx = G12 Δz*, Δu = G22 Δz*, e_I = 0 the law asks for no change (v = 0),
    /// whatever K. Checked on the state the law moves, not on K_ff itself.
    #[test]
    fn the_steady_state_of_g_is_an_equilibrium_of_the_law() {
        let (g, gs) = (gains(), steady());
        let dz = Vector2::new(1.5, -2.5);
        let mut s = PifState {
            du: gs.g22 * dz,
            e_i: Vector2::zeros(),
        };
        let before = s;
        s.advance(&g, &(gs.g12 * dz), &dz, &wide(), 0.01).unwrap();
        let moved = (s.du - before.du).amax();
        assert!(moved <= 1e-12 * before.du.amax(), "du moved by {moved:e}");
        // Any other feedforward moves it: the law is not at rest there.
        let mut off = g;
        off.kff = g.k1 * gs.g12;
        let mut s = before;
        s.advance(&off, &(gs.g12 * dz), &dz, &wide(), 0.01).unwrap();
        assert!((s.du - before.du).amax() > 1e-4);
    }

    #[test]
    fn clip_holds_the_limits_and_raises_the_flag() {
        let g = gains();
        let mut s = PifState::default();
        let limits = InputLimits {
            lower: Vector2::new(-0.05, -0.1),
            upper: Vector2::new(0.05, 0.1),
        };
        let saturated = s
            .advance(&g, &State::zeros(), &Vector2::new(1e6, 1e6), &limits, 0.01)
            .unwrap();
        assert!(saturated);
        assert!(s
            .du
            .iter()
            .zip(limits.lower.iter().zip(limits.upper.iter()))
            .all(|(u, (l, h))| u >= l && u <= h));
    }

    /// Limits that cross or hold a NaN, and steps of no length or backwards, are refused
    /// before the law changes: the clip would turn them into a command that looks valid.
    #[test]
    fn bad_limits_and_steps_are_refused_and_change_nothing() {
        let g = gains();
        let mut s = PifState {
            du: Vector2::new(0.01, -0.02),
            e_i: Vector2::new(3.0, -4.0),
        };
        let before = s;
        let dx = State::from_element(1.0);
        let crossed = InputLimits {
            lower: Vector2::new(0.1, -0.1),
            upper: Vector2::new(-0.1, 0.1),
        };
        let nan = InputLimits {
            lower: Vector2::new(f64::NAN, -0.1),
            upper: Vector2::new(0.1, 0.1),
        };
        let infinite = InputLimits {
            lower: Vector2::new(-0.1, f64::INFINITY),
            upper: Vector2::new(0.1, f64::INFINITY),
        };
        for limits in [crossed, nan, infinite] {
            let r = s.advance(&g, &dx, &Vector2::zeros(), &limits, 0.01);
            assert!(matches!(r, Err(ControllerError::BadParameter(_))), "{r:?}");
        }
        for h in [0.0, -0.01, f64::NAN] {
            let r = s.advance(&g, &dx, &Vector2::zeros(), &wide(), h);
            assert!(matches!(r, Err(ControllerError::BadStep(_))), "{r:?}");
        }
        assert_eq!(s, before);
    }

    #[test]
    fn a_law_beyond_the_float_range_is_an_error_and_changes_nothing() {
        let g = gains();
        let mut s = PifState {
            du: Vector2::new(0.01, -0.02),
            e_i: Vector2::new(f64::MAX, -4.0),
        };
        let before = s;
        let dx = State::from_element(1.0);
        let result = s.advance(&g, &dx, &Vector2::zeros(), &wide(), 1e300);
        assert!(
            matches!(result, Err(ControllerError::Diverged(_))),
            "{result:?}"
        );
        assert_eq!(s, before);
    }
}
