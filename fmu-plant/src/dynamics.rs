//! The 11-state equations of motion: eqs. (1), (3), (4) (plant spec §2).

use crate::aero::forces;
use crate::beam::MODES;
use crate::params::Params;
use crate::scalar::Scalar;
use crate::state::{ALPHA, ETA, ETA_DOT, GAMMA, H, N_INPUT, N_STATE, Q, V};

/// ẋ = f(x, u). Gravity μ/r² and the centrifugal term V²/r enter through r = h + R_E, eq. (1).
pub fn derivatives<S: Scalar>(p: &Params, x: &[S; N_STATE], u: &[S; N_INPUT]) -> [S; N_STATE] {
    let f = forces(p, x, u);
    let (speed, gamma, alpha_r) = (x[V], x[GAMMA], x[ALPHA]);
    let r = x[H] + p.r_e;
    let r2 = r * r;
    let (sin_a, cos_a) = (alpha_r.sin(), alpha_r.cos());

    let mut dx = [S::from(0.0); N_STATE];
    dx[V] = (f.thrust * cos_a - f.drag) / p.m - gamma.sin() * p.mu / r2;
    dx[GAMMA] = (f.lift + f.thrust * sin_a) / (speed * p.m)
        - (-(speed * speed * r) + p.mu) * gamma.cos() / (speed * r2);
    dx[H] = speed * gamma.sin();
    dx[ALPHA] = x[Q] - dx[GAMMA];
    dx[Q] = f.pitch_moment / p.iyy;
    let generalized_force = f.hinge_force / p.modal_mass();
    for i in 0..MODES {
        let (w, z) = (p.omega[i], p.zeta[i]);
        dx[ETA[i]] = x[ETA_DOT[i]];
        // eq. (3)
        dx[ETA_DOT[i]] = x[ETA_DOT[i]] * (-2.0 * z * w) - x[ETA[i]] * (w * w) + generalized_force;
    }
    dx
}
