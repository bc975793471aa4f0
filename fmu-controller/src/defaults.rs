//! The initial trim point and model (controller-spec §1–2): the plant's trim at V = 3026 m/s,
//! h = 30 000 m, γ = 0 and its truncated rigid linearisation (plant spec §8), derived from the
//! plant code once per process, never copied.

use std::sync::OnceLock;

use ghv_plant::state::{ELEVON, THROTTLE};
use ghv_plant::{linearize, params::Params, trim};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::{ControllerError, InputMatrix, State, StateMatrix, Theta};

/// The initial flight condition of section VII, the plant's own.
pub use ghv_plant::trim::{PAPER_GAMMA_RAD, PAPER_H_M, PAPER_V_MPS};

/// The operating point deviations are taken from, and the model the first design uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InitialModel {
    /// x0 = [V, γ, h, α_r, q] at trim (SI).
    pub x0: State,
    /// u0 = [δ_T, δ_e,r (rad)] at trim.
    pub u0: Vector2<f64>,
    /// A0 (5×5).
    pub a0: StateMatrix,
    /// B0 (5×2).
    pub b0: InputMatrix,
}

impl InitialModel {
    /// Θ0 = [A0 B0], where the identifier starts (controller-spec §5).
    pub fn theta(&self) -> Theta {
        let mut theta = Theta::zeros();
        theta.fixed_view_mut::<5, 5>(0, 0).copy_from(&self.a0);
        theta.fixed_view_mut::<5, 2>(0, 5).copy_from(&self.b0);
        theta
    }
}

static INITIAL: OnceLock<Result<InitialModel, String>> = OnceLock::new();

/// The plant's trim and rigid linearisation at the paper's initial condition.
pub fn initial_model() -> Result<InitialModel, ControllerError> {
    INITIAL
        .get_or_init(|| {
            let p = Params::default();
            let t = trim::trim(&p, PAPER_V_MPS, PAPER_H_M, PAPER_GAMMA_RAD)
                .map_err(|e| e.to_string())?;
            let (a0, b0) = linearize::rigid_model(&p, &t);
            Ok(InitialModel {
                x0: State::from_fn(|i, _| t.x[i]),
                u0: Vector2::new(t.u[THROTTLE], t.u[ELEVON]),
                a0,
                b0,
            })
        })
        .clone()
        .map_err(ControllerError::Defaults)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_plants_trim_and_linearisation() {
        let m = initial_model().unwrap();
        let p = Params::default();
        let t = trim::trim(&p, PAPER_V_MPS, PAPER_H_M, PAPER_GAMMA_RAD).unwrap();
        let (a, b) = linearize::rigid_model(&p, &t);
        assert_eq!(m.x0.as_slice(), &t.x[..5]);
        assert_eq!(m.u0.as_slice(), &t.u[..]);
        assert_eq!(m.a0, a);
        assert_eq!(m.b0, b);
        // And the trim is the requested flight condition.
        assert_eq!(
            (m.x0[0], m.x0[1], m.x0[2]),
            (PAPER_V_MPS, PAPER_GAMMA_RAD, PAPER_H_M)
        );
    }
}
