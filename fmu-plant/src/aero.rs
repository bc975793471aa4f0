//! Aerodynamic, propulsive and hinge forces, eq. (2) with the Parker-type fits of plant spec §3,
//! evaluated at the effective angles of eq. (4).

use crate::atmosphere::air;
use crate::beam::MODES;
use crate::params::Params;
use crate::scalar::Scalar;
use crate::state::{ALPHA, ELEVON, ETA, H, N_INPUT, N_STATE, THROTTLE, V};
use serde::{Deserialize, Serialize};

/// Everything eq. (2) and eq. (4) produce at one state and input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Forces<S> {
    /// α = α_r + Σ τ_n,i η_i (rad), eq. (4).
    pub alpha_eff: S,
    /// δ_e = δ_e,r + Σ τ_t,i η_i (rad), eq. (4).
    pub elevon_eff: S,
    /// Σ τ_n,i η_i (rad): fore-body deformation of Table I.
    pub fore_body_deformation: S,
    /// Σ τ_t,i η_i (rad): aft-body deformation of Table I.
    pub aft_body_deformation: S,
    /// Ma = V/a(h).
    pub mach: S,
    /// q̄ = ½ρV² (Pa).
    pub qbar: S,
    /// L = q̄ S C_L (N).
    pub lift: S,
    /// D = q̄ S C_D (N).
    pub drag: S,
    /// T = q̄ S C_T (N).
    pub thrust: S,
    /// M_y = q̄ S c̄ C_M + z_T T (N m).
    pub pitch_moment: S,
    /// P = q̄ S C_Pδ (α + δ_e) (N), the hinge normal force of eq. (3).
    pub hinge_force: S,
}

fn dot<S: Scalar>(tau: &[f64; MODES], x: &[S; N_STATE]) -> S {
    (0..MODES).fold(S::from(0.0), |acc, i| acc + x[ETA[i]] * tau[i])
}

/// Eq. (2) and (4) at state `x` and input `u` (plant spec §1 layouts).
pub fn forces<S: Scalar>(p: &Params, x: &[S; N_STATE], u: &[S; N_INPUT]) -> Forces<S> {
    let fore = dot(&p.tau_n(), x);
    let aft = dot(&p.tau_t(), x);
    let alpha = x[ALPHA] + fore;
    let de = u[ELEVON] + aft;
    let air = air(x[H]);
    let speed = x[V];
    let mach = speed / air.speed_of_sound;
    let dmach = mach - p.mach_ref;
    let qbar = air.density * speed * speed * 0.5;
    let qs = qbar * p.s;

    let cl = S::from(p.cl0) + alpha * p.cl_a + de * p.cl_de + dmach * p.cl_m;
    let cd = S::from(p.cd0)
        + alpha * p.cd_a
        + alpha * alpha * p.cd_a2
        + de * p.cd_de
        + de * de * p.cd_de2
        + dmach * p.cd_m;
    let [c1, c2, c3, c4, c5, c6, c7, c8] = p.ct_poly;
    let cubic = |a3: f64, a2: f64, a1: f64, a0: f64| ((alpha * a3 + a2) * alpha + a1) * alpha + a0;
    let ct =
        cubic(c1, c3, c5, c7) * u[THROTTLE] * p.k_thrust + cubic(c2, c4, c6, c8) + dmach * p.ct_m;
    let cm = S::from(p.cm0) + alpha * p.cm_a + alpha * alpha * p.cm_a2 + de * p.cm_de;

    let thrust = qs * ct;
    Forces {
        alpha_eff: alpha,
        elevon_eff: de,
        fore_body_deformation: fore,
        aft_body_deformation: aft,
        mach,
        qbar,
        lift: qs * cl,
        drag: qs * cd,
        thrust,
        pitch_moment: qs * cm * p.cbar + thrust * p.z_t,
        hinge_force: qs * (alpha + de) * p.c_pde,
    }
}
