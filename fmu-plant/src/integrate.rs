//! Fixed-step RK4 over a communication interval with the input held (zero-order hold).

use crate::dynamics::derivatives;
use crate::params::Params;
use crate::state::{N_INPUT, N_STATE};

/// A step request that cannot be integrated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    #[error("step size {0:?} s is not a positive finite number")]
    BadInterval(f64),
    #[error("max_step {0:?} s is not a positive finite number")]
    BadMaxStep(f64),
    #[error(
        "a step of {h:?} s would need more than {MAX_SUBSTEPS} RK4 sub-steps of at most \
         {sub_step:?} s"
    )]
    TooLong { h: f64, sub_step: f64 },
    /// The check of [`integrate`] refused a sub-step's state, `after_s` into the step.
    #[error("{why}, {after_s:?} s into the step")]
    Refused { after_s: f64, why: String },
}

/// Sub-steps allowed in one call, so that an absurd interval is refused instead of hanging.
pub const MAX_SUBSTEPS: usize = 10_000_000;

/// One classical RK4 step of length `dt` (s).
pub fn rk4_step(p: &Params, x: &[f64; N_STATE], u: &[f64; N_INPUT], dt: f64) -> [f64; N_STATE] {
    let shifted = |k: &[f64; N_STATE], c: f64| std::array::from_fn(|i| x[i] + c * k[i]);
    let k1 = derivatives(p, x, u);
    let k2 = derivatives(p, &shifted(&k1, 0.5 * dt), u);
    let k3 = derivatives(p, &shifted(&k2, 0.5 * dt), u);
    let k4 = derivatives(p, &shifted(&k3, dt), u);
    std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Relative slack in h / max_step before a sub-step is added. Masters compute h as
/// t_{k+1} − t_k, which at t = 400 s misses 10 ms by up to ulp(400 s) ≈ 6e-14 s, some 6e-12
/// relative: a ratio that is an integer up to such rounding must not grow an extra sub-step
/// (11 instead of 10 on a third of the paper case's steps with a slack of a few ε). A sub-step
/// may so exceed `max_step` by 1e-9 of it, which no accuracy notices. The slack covers
/// ulp(t) up to 1e-9 h: to t ≈ 65 000 s at h = 10 ms, 8 000 s at 1 ms.
const RATIO_SLACK: f64 = 1e-9;

/// The number of equal sub-steps, none longer than `max_step` (up to `RATIO_SLACK`), that
/// cover `h`.
pub fn substeps(h: f64, max_step: f64) -> Result<usize, IntegrateError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(IntegrateError::BadInterval(h));
    }
    if !(max_step.is_finite() && max_step > 0.0) {
        return Err(IntegrateError::BadMaxStep(max_step));
    }
    let n = (h / max_step * (1.0 - RATIO_SLACK)).ceil();
    if n > MAX_SUBSTEPS as f64 {
        let sub_step = max_step;
        return Err(IntegrateError::TooLong { h, sub_step });
    }
    Ok((n as usize).max(1))
}

/// The largest |λ| h RK4 is given for a bending mode's poles λ. RK4 is stable where
/// |1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1, a region that holds the left half-disc |z| ≤ 2.6 (it
/// reaches 2.83 on the imaginary axis, 2.79 on the real one); 2 leaves room for the coupling
/// of eq. (4), which moves the modes' poles a little (mode 3's from 115.8 to 116.0 /s on the
/// paper's vehicle).
const MODE_STABILITY_RADIUS: f64 = 2.0;

/// The longest RK4 sub-step (s) that keeps every bending mode of eq. (3) stable: |λ| h at
/// most 2 for its poles λ = ω_i(−ζ_i ± √(ζ_i² − 1)), |λ| = ω_i when
/// under-damped. Beyond it a mode's numerical solution grows by orders of magnitude a
/// second (mode 3 at sub-steps of 50 ms: about 40× a sub-step), which no physics explains.
pub fn stable_step(p: &Params) -> f64 {
    let fastest = p
        .omega
        .iter()
        .zip(&p.zeta)
        .map(|(&w, &z)| match z <= 1.0 {
            true => w,
            false => w * (z + (z * z - 1.0).sqrt()),
        })
        .fold(0.0, f64::max);
    MODE_STABILITY_RADIUS / fastest
}

/// x(t + h) from x(t) with `u` held, in [`substeps`] equal RK4 steps of at most `max_step`
/// and at most the [`stable_step`] of the bending modes, so that a `max_step` set beyond it
/// (or stiffer modes) gives a coarse solution rather than a diverging one. `check` sees the state
/// after every sub-step and stops the integration with its reason: a step is judged by its
/// whole path, so a long step cannot pass through a state a short one would stop at.
///
/// `u` is taken as it is: the actuator limits (throttle in [0, 1], elevon ±20°) are the
/// FMU's, which clips its inputs to them ([`crate::limits`]); a loop calling this directly
/// clips its own commands.
pub fn integrate(
    p: &Params,
    x: &[f64; N_STATE],
    u: &[f64; N_INPUT],
    h: f64,
    max_step: f64,
    check: impl Fn(&[f64; N_STATE]) -> Option<String>,
) -> Result<[f64; N_STATE], IntegrateError> {
    let stable = stable_step(p);
    // A mode so stiff that its pole overflows leaves no sub-step to take (2 / inf = 0).
    if stable == 0.0 {
        let sub_step = stable;
        return Err(IntegrateError::TooLong { h, sub_step });
    }
    let n = substeps(h, max_step.min(stable))?;
    let dt = h / n as f64;
    let mut state = *x;
    for k in 1..=n {
        state = rk4_step(p, &state, u, dt);
        if let Some(why) = check(&state) {
            let after_s = k as f64 * dt;
            return Err(IntegrateError::Refused { after_s, why });
        }
    }
    Ok(state)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substeps_cover_the_interval() {
        assert_eq!(substeps(0.01, 0.001), Ok(10));
        assert_eq!(substeps(0.0105, 0.001), Ok(11));
        assert_eq!(substeps(0.0001, 0.001), Ok(1));
        assert_eq!(substeps(0.3, 0.1), Ok(3));
        assert!(substeps(0.0, 0.001).is_err());
        assert!(substeps(f64::NAN, 0.001).is_err());
        assert!(substeps(0.01, -1.0).is_err());
        let too_long = IntegrateError::TooLong {
            h: 1e9,
            sub_step: 1e-3,
        };
        assert_eq!(substeps(1e9, 1e-3), Err(too_long));
        assert_eq!(substeps(0.01 * (1.0 + 2e-9), 0.001), Ok(11));
    }

    /// Every step of the paper's grid, h = t_{k+1} − t_k with t_k = k · 10 ms as masters
    /// compute it, takes the 10 sub-steps of 1 ms that 10 ms needs, to t = 400 s and beyond.
    #[test]
    fn steps_between_grid_times_take_no_extra_sub_step() {
        let t = |k: u32| f64::from(k) * 0.01;
        let mut last = 0.0;
        for k in 0..400_000 {
            let (t0, t1) = (t(k), t(k + 1));
            assert_eq!(substeps(t1 - t0, 0.001), Ok(10), "t = {t0}");
            // The same grid as a running sum, as some masters keep their time.
            let next = last + 0.01;
            assert_eq!(substeps(next - last, 0.001), Ok(10), "sum at {last}");
            last = next;
        }
    }

    /// A `max_step` beyond the bending modes' stable step is not taken: at 50 ms a mode 3
    /// set ringing stays bounded (RK4 at 50 ms multiplies it by about 40 a sub-step).
    #[test]
    fn sub_steps_stay_where_rk4_keeps_the_bending_modes_stable() {
        let p = Params::default();
        let stable = stable_step(&p);
        assert_eq!(stable, 2.0 / p.omega[2], "the fastest mode, under-damped");
        let mut stiff = p.clone();
        stiff.zeta[0] = 3.0;
        stiff.omega[0] = 1e3;
        // Over-damped: the fast pole ω(ζ + √(ζ² − 1)).
        let fast = 1e3 * (3.0 + 8.0_f64.sqrt());
        assert!((stable_step(&stiff) - 2.0 / fast).abs() < 1e-15 * stable_step(&stiff));
        // A pole that overflows: no sub-step, and the refusal says so, not max_step.
        stiff.zeta[0] = 1e300;
        let (x, u) = ([1.0; N_STATE], [0.0; N_INPUT]);
        let refused = integrate(&stiff, &x, &u, 0.01, 0.001, |_| None);
        let too_long = IntegrateError::TooLong {
            h: 0.01,
            sub_step: 0.0,
        };
        assert_eq!(refused, Err(too_long));

        let t = crate::trim::trim(&p, 3026.0, 30_000.0, 0.0).unwrap();
        let mut x = t.x;
        x[crate::state::ETA_DOT[2]] = 0.01;
        let seen = std::cell::Cell::new(0);
        let count = |_: &[f64; N_STATE]| {
            seen.set(seen.get() + 1);
            None
        };
        let coarse = integrate(&p, &x, &t.u, 0.05, 0.05, count).unwrap();
        assert_eq!(seen.get(), (0.05 / stable).ceil() as usize);
        let fine = integrate(&p, &x, &t.u, 0.05, 1e-4, |_| None).unwrap();
        let eta3 = crate::state::ETA[2];
        // Its amplitude is v/ω ≈ 8.6e-5 m about the trim's deflection.
        let (trim_eta, amplitude) = (t.x[eta3], 0.01 / p.omega[2]);
        for y in [coarse, fine] {
            assert!((y[eta3] - trim_eta).abs() < 1.5 * amplitude, "{}", y[eta3]);
        }
    }

    #[test]
    fn the_check_sees_every_sub_step_and_stops_at_the_first_refusal() {
        let p = Params::default();
        let (x, u) = ([1.0; N_STATE], [0.0; N_INPUT]);
        let seen = std::cell::Cell::new(0);
        let count = |_: &[f64; N_STATE]| {
            seen.set(seen.get() + 1);
            None
        };
        assert!(integrate(&p, &x, &u, 0.01, 0.001, count).is_ok());
        assert_eq!(seen.get(), 10);
        seen.set(0);
        let third = |_: &[f64; N_STATE]| {
            seen.set(seen.get() + 1);
            (seen.get() == 3).then(|| "refused".to_string())
        };
        match integrate(&p, &x, &u, 0.01, 0.001, third) {
            Err(IntegrateError::Refused { after_s, why }) => {
                assert_eq!((why.as_str(), seen.get()), ("refused", 3));
                assert!((after_s - 0.003).abs() < 1e-15, "{after_s}");
            }
            other => panic!("{other:?}"),
        }
    }
}
