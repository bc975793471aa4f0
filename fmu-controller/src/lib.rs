//! The adaptive PIF tracker of Yan, sections IV–VII, per `shared/model/controller-spec.md`:
//! command filter (eq. 33), on-line identification (eqs. 29–32), steady-state map (eqs. 7–9),
//! pole assignment on the augmented system (eqs. 15–25) and the PIF law (eq. 18). Everything
//! but [`fmu`] is plain math, usable and tested without FMI.

// The math is plain safe Rust: the FMI face's `unsafe` lives in fmi2-export alone.
#![forbid(unsafe_code)]

pub mod command;
pub mod controller;
pub mod coordinates;
pub mod defaults;
pub mod design;
pub mod fmu;
pub mod identify;
pub mod pif;
pub mod steady_state;

use nalgebra::{SMatrix, SVector};

/// Δx = [ΔV (m/s), Δγ (rad), Δh (m), Δα (rad), Δq (rad/s)].
pub type State = SVector<f64, 5>;
/// A (5×5) of eq. (5).
pub type StateMatrix = SMatrix<f64, 5, 5>;
/// B (5×2) of eq. (5), columns [δ_T, δ_e (rad)].
pub type InputMatrix = SMatrix<f64, 5, 2>;
/// Θ = [A B] (5×7) of eq. (30).
pub type Theta = SMatrix<f64, 5, 7>;

/// Why the controller could not do what was asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControllerError {
    #[error("invalid step size {0:?} s")]
    BadStep(f64),
    #[error("invalid parameter: {0}")]
    BadParameter(String),
    #[error("model not designable: {0}")]
    NotDesignable(String),
    #[error("pole placement failed: {0}")]
    Placement(#[from] pole_placement::PlaceError),
    #[error("design rejected: {0}")]
    Rejected(String),
    #[error("initial trim/linearisation from the plant failed: {0}")]
    Defaults(String),
    #[error("diverged: {0}")]
    Diverged(String),
}

/// A step `step_s` (s) every discrete recipe can take: positive and finite, else
/// [`ControllerError::BadStep`].
pub(crate) fn check_step(step_s: f64) -> Result<(), ControllerError> {
    if step_s.is_finite() && step_s > 0.0 {
        Ok(())
    } else {
        Err(ControllerError::BadStep(step_s))
    }
}
