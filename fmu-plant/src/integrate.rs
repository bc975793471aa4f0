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
    #[error("a step of {0:?} s would need more than {MAX_SUBSTEPS} RK4 sub-steps")]
    TooLong(f64),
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

/// The number of equal sub-steps, none longer than `max_step`, that cover `h`.
pub fn substeps(h: f64, max_step: f64) -> Result<usize, IntegrateError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(IntegrateError::BadInterval(h));
    }
    if !(max_step.is_finite() && max_step > 0.0) {
        return Err(IntegrateError::BadMaxStep(max_step));
    }
    // A ratio that is an integer up to rounding must not grow an extra sub-step.
    let ratio = h / max_step;
    let n = (ratio * (1.0 - 4.0 * f64::EPSILON)).ceil();
    if n > MAX_SUBSTEPS as f64 {
        return Err(IntegrateError::TooLong(h));
    }
    Ok((n as usize).max(1))
}

/// x(t + h) from x(t) with `u` held, in [`substeps`] equal RK4 steps. `check` sees the state
/// after every sub-step and stops the integration with its reason: a step is judged by its
/// whole path, so a long step cannot pass through a state a short one would stop at.
pub fn integrate(
    p: &Params,
    x: &[f64; N_STATE],
    u: &[f64; N_INPUT],
    h: f64,
    max_step: f64,
    check: impl Fn(&[f64; N_STATE]) -> Option<String>,
) -> Result<[f64; N_STATE], IntegrateError> {
    let n = substeps(h, max_step)?;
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
        assert_eq!(substeps(1e9, 1e-3), Err(IntegrateError::TooLong(1e9)));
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
