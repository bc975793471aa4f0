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

    /// Against what the plant spec prints and eq. (1) implies, not against the plant calls
    /// `initial_model` makes: Table I's trim (§6) and entries of the rigid model (§8).
    #[test]
    fn defaults_are_the_plants_trim_and_linearisation() {
        let m = initial_model().unwrap();
        let deg = std::f64::consts::PI / 180.0;
        assert_eq!(
            (m.x0[0], m.x0[1], m.x0[2], m.x0[4]),
            (PAPER_V_MPS, PAPER_GAMMA_RAD, PAPER_H_M, 0.0)
        );
        let table = ghv_plant::trim::TABLE_I;
        assert!(
            (m.x0[3] / deg - table.alpha_deg).abs() < 5e-5,
            "alpha_r {}",
            m.x0[3]
        );
        assert!(
            (m.u0[0] - table.throttle).abs() < 5e-5,
            "throttle {}",
            m.u0[0]
        );
        assert!(
            (m.u0[1] / deg - table.elevon_deg).abs() < 5e-5,
            "elevon {}",
            m.u0[1]
        );
        // eq. (1): ḣ = V sin γ, α̇_r = q − γ̇, and only α̇_r and q̇ see q.
        assert_eq!(m.a0[(2, 1)], PAPER_V_MPS);
        assert_eq!(m.a0.row(2).iter().filter(|v| **v != 0.0).count(), 1);
        assert_eq!(m.b0.row(2).iter().filter(|v| **v != 0.0).count(), 0);
        assert_eq!(
            m.a0.column(4).transpose().as_slice(),
            &[0.0, 0.0, 0.0, 1.0, 0.0]
        );
        for j in 0..4 {
            assert_eq!(m.a0[(3, j)], -m.a0[(1, j)], "A0[3][{j}]");
        }
        for j in 0..2 {
            assert_eq!(m.b0[(3, j)], -m.b0[(1, j)], "B0[3][{j}]");
        }
        // Plant spec §8, one entry of each kind: gravity in V̇, lift in γ̇, the moment in q̇.
        let spec = [
            (m.a0[(0, 1)], -9.72842),
            (m.a0[(1, 3)], 8.37404e-2),
            (m.a0[(4, 3)], 7.12571),
            (m.b0[(0, 0)], 24.0527),
            (m.b0[(4, 1)], -2.32580),
        ];
        for (got, want) in spec {
            assert!((got / want - 1.0).abs() < 1e-5, "{got} against {want}");
        }
    }
}
