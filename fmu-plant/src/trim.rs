//! Trim: the steady flight of eqs. (1)–(4) at a given V, h, γ (plant spec §6), by Newton's
//! method on the six equilibrium equations with the exact complex-step Jacobian.

use crate::aero::{forces, Forces};
use crate::atmosphere::TOP_ALTITUDE_M;
use crate::beam::MODES;
use crate::dynamics::derivatives;
use crate::limits::{ALPHA_MEANINGFUL_RAD, ELEVON_MAX_RAD, THROTTLE_MAX, THROTTLE_MIN};
use crate::linearize::complex_step_jacobian;
use crate::params::Params;
use crate::scalar::Scalar;
use crate::state::{ALPHA, ELEVON, ETA, ETA_DOT, GAMMA, H, N_INPUT, N_STATE, Q, THROTTLE, V};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// The paper's flight condition (section VII, Tables I and II): Mach 10 at 30 km, level.
/// The plant FMU starts here by default, and the controller's trim point and initial model
/// are taken here, so the two agree by construction. V in m/s.
pub const PAPER_V_MPS: f64 = 3026.0;
/// h in m.
pub const PAPER_H_M: f64 = 30_000.0;
/// γ in rad.
pub const PAPER_GAMMA_RAD: f64 = 0.0;

/// The paper's Table I, the trim at its flight condition, as printed there (angles in deg):
/// what the plant's calibration reproduces (plant spec §6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableOne {
    /// α_r (deg).
    pub alpha_deg: f64,
    /// Fore-body deformation angle (deg).
    pub fore_body_deformation_deg: f64,
    /// Aft-body deformation angle (deg).
    pub aft_body_deformation_deg: f64,
    /// δ_T.
    pub throttle: f64,
    /// δ_e,r (deg).
    pub elevon_deg: f64,
}

/// The values of [`TableOne`].
pub const TABLE_I: TableOne = TableOne {
    alpha_deg: 0.0822,
    fore_body_deformation_deg: 0.1229,
    aft_body_deformation_deg: 0.1816,
    throttle: 0.0630,
    elevon_deg: -7.8850,
};

/// Newton iterations before giving up.
pub const MAX_ITERATIONS: usize = 50;
/// Converged when every Newton update is below this, relative to the largest unknown.
pub const STEP_TOLERANCE: f64 = 1e-13;

/// Unknowns z = [α_r, δ_T, δ_e,r, η1, η2, η3].
const N_UNKNOWN: usize = 3 + MODES;
/// The equations: V̇ = γ̇ = q̇ = 0 and η̈_i = 0 (with η̇_i = 0).
const EQUATIONS: [usize; N_UNKNOWN] = [V, GAMMA, Q, ETA_DOT[0], ETA_DOT[1], ETA_DOT[2]];
/// α = 0, δ_T = 0.1, δ_e = 0, η = 0.
const NEUTRAL_GUESS: [f64; N_UNKNOWN] = [0.0, 0.1, 0.0, 0.0, 0.0, 0.0];

/// A steady flight condition (Table I).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Trim {
    /// The state, plant spec §1 order; q = η̇ = 0.
    pub x: [f64; N_STATE],
    /// u = [δ_T, δ_e,r (rad)].
    pub u: [f64; N_INPUT],
    /// Forces, effective angles and deformations at the trim.
    pub forces: Forces<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Largest |ẋ_k| of the six equilibrium equations at the solution, each scaled by the
    /// size of its terms.
    pub residual: f64,
}

/// Why no trim was returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    #[error("{0}")]
    BadParameters(#[from] crate::params::DomainError),
    #[error("trim condition {name} = {value:?} is not valid: {why}")]
    BadCondition {
        name: &'static str,
        value: f64,
        why: &'static str,
    },
    #[error("trim Jacobian is singular at iteration {0}")]
    Singular(usize),
    #[error("trim produced a non-finite value at iteration {0}")]
    NonFinite(usize),
    #[error("trim did not converge in {MAX_ITERATIONS} iterations (last update {0:e})")]
    NotConverged(f64),
    /// An angle is shown in rad, the unit it is set in, and in deg, the unit of its limit.
    #[error(
        "trim solution has {name} = {value:?}{}, outside {limit}",
        if *angle { format!(" rad ({:.2} deg)", value.to_degrees()) } else { String::new() }
    )]
    OutOfLimits {
        name: &'static str,
        value: f64,
        angle: bool,
        limit: &'static str,
    },
}

fn state_and_input<S: Scalar>(
    base: &[f64; N_STATE],
    z: &[S; N_UNKNOWN],
) -> ([S; N_STATE], [S; N_INPUT]) {
    let mut x: [S; N_STATE] = base.map(S::from);
    x[ALPHA] = z[0];
    for i in 0..MODES {
        x[ETA[i]] = z[3 + i];
    }
    (x, [z[1], z[2]])
}

fn residual<S: Scalar>(p: &Params, base: &[f64; N_STATE], z: &[S; N_UNKNOWN]) -> [S; N_UNKNOWN] {
    let (x, u) = state_and_input(base, z);
    let dx = derivatives(p, &x, &u);
    EQUATIONS.map(|k| dx[k])
}

fn check_condition(v_mps: f64, h_m: f64, gamma_rad: f64) -> Result<(), TrimError> {
    let bad = |name, value, why| Err(TrimError::BadCondition { name, value, why });
    if !(v_mps.is_finite() && v_mps > 0.0) {
        return bad("V", v_mps, "speed must be positive and finite");
    }
    if !(h_m.is_finite() && h_m > 0.0 && h_m < TOP_ALTITUDE_M) {
        return bad(
            "h",
            h_m,
            "altitude must lie inside the US-76 table (0 to 84.852 km geopotential, about 86 km geometric)",
        );
    }
    if !(gamma_rad.is_finite() && gamma_rad.abs() < std::f64::consts::FRAC_PI_2) {
        return bad(
            "gamma",
            gamma_rad,
            "flight-path angle must be finite and within ±90°",
        );
    }
    Ok(())
}

fn check_limits(x: &[f64; N_STATE], u: &[f64; N_INPUT]) -> Result<(), TrimError> {
    let out = |name, value, angle, limit| {
        Err(TrimError::OutOfLimits {
            name,
            value,
            angle,
            limit,
        })
    };
    if !(THROTTLE_MIN..=THROTTLE_MAX).contains(&u[THROTTLE]) {
        return out("throttle", u[THROTTLE], false, "[0, 1]");
    }
    if u[ELEVON].abs() > ELEVON_MAX_RAD {
        return out("elevon", u[ELEVON], true, "±20 deg");
    }
    if x[ALPHA].abs() > ALPHA_MEANINGFUL_RAD {
        return out("alpha", x[ALPHA], true, "±30 deg");
    }
    Ok(())
}

/// The trim at speed `v_mps`, altitude `h_m`, flight-path angle `gamma_rad`, solved from the
/// neutral guess of plant spec §6.
pub fn trim(p: &Params, v_mps: f64, h_m: f64, gamma_rad: f64) -> Result<Trim, TrimError> {
    p.check()?;
    check_condition(v_mps, h_m, gamma_rad)?;
    let mut base = [0.0; N_STATE];
    base[V] = v_mps;
    base[H] = h_m;
    base[GAMMA] = gamma_rad;

    let mut z = NEUTRAL_GUESS;
    let mut iterations = 0;
    let mut last_update = f64::INFINITY;
    while last_update > STEP_TOLERANCE {
        if iterations == MAX_ITERATIONS {
            return Err(TrimError::NotConverged(last_update));
        }
        iterations += 1;
        let (f, jac) = residual_and_jacobian(p, &base, &z);
        let update = jac.lu().solve(&f).ok_or(TrimError::Singular(iterations))?;
        if !update.iter().all(|d| d.is_finite()) {
            return Err(TrimError::NonFinite(iterations));
        }
        let scale = z.iter().fold(1e-3_f64, |m, v| m.max(v.abs()));
        last_update = update.amax() / scale;
        for (zi, di) in z.iter_mut().zip(update.iter()) {
            *zi -= di;
        }
    }

    let (x, u) = state_and_input(&base, &z);
    check_limits(&x, &u)?;
    let f = forces(p, &x, &u);
    Ok(Trim {
        x,
        u,
        forces: f,
        iterations,
        residual: scaled_residual(p, &x, &u, &f),
    })
}

/// Complex step on every unknown: exact first derivatives, no cancellation.
fn residual_and_jacobian(
    p: &Params,
    base: &[f64; N_STATE],
    z: &[f64; N_UNKNOWN],
) -> (SVector<f64, N_UNKNOWN>, SMatrix<f64, N_UNKNOWN, N_UNKNOWN>) {
    let f = SVector::from(residual(p, base, z));
    (f, complex_step_jacobian(z, |zc| residual(p, base, zc)))
}

/// The equilibrium residuals as fractions of the terms that balance in them.
fn scaled_residual(p: &Params, x: &[f64; N_STATE], u: &[f64; N_INPUT], f: &Forces<f64>) -> f64 {
    let dx = derivatives(p, x, u);
    let accel = (f.thrust.abs() + f.drag.abs() + f.lift.abs()) / p.m;
    let turn = accel / x[V];
    let pitch = f.pitch_moment.abs().max(f.thrust.abs() * p.z_t) / p.iyy;
    let modal = f.hinge_force.abs() / p.modal_mass();
    let scales = [accel, turn, pitch, modal, modal, modal];
    EQUATIONS
        .iter()
        .zip(scales)
        .map(|(k, s)| dx[*k].abs() / s.max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Plant spec §6, the paper's Table I: V = 3026 m/s, h = 30 km, γ = 0.
    #[test]
    fn reproduces_table_one() {
        let p = Params::default();
        let t = trim(&p, 3026.0, 30_000.0, 0.0).unwrap();
        let cases = [
            ("alpha", t.x[ALPHA] / DEG, TABLE_I.alpha_deg),
            ("throttle", t.u[THROTTLE], TABLE_I.throttle),
            ("elevon", t.u[ELEVON] / DEG, TABLE_I.elevon_deg),
            (
                "fore",
                t.forces.fore_body_deformation / DEG,
                TABLE_I.fore_body_deformation_deg,
            ),
            (
                "aft",
                t.forces.aft_body_deformation / DEG,
                TABLE_I.aft_body_deformation_deg,
            ),
        ];
        // The spec's calibration met these to < 1e-14; params.json's constants, rounded in
        // their last digits, leave 2.1e-10 (α_r): 1e-9 holds the entries to that.
        for (name, got, want) in cases {
            assert!(rel(got, want) <= 1e-9, "{name}: {got} vs {want}");
        }
        assert!(t.residual < 1e-12, "residual {}", t.residual);
        assert_eq!((t.x[Q], t.x[GAMMA]), (0.0, 0.0));
        assert!(t.x[ETA_DOT[0]] == 0.0 && t.x[ETA_DOT[2]] == 0.0);
    }

    /// The other values plant spec §6 lists (quoted to 3–4 digits).
    #[test]
    fn derived_trim_values() {
        let p = Params::default();
        let t = trim(&p, 3026.0, 30_000.0, 0.0).unwrap();
        let f = &t.forces;
        let qs = f.qbar * p.s;
        let cases = [
            ("alpha_eff", f.alpha_eff / DEG, 0.2051, 5e-4),
            ("elevon_eff", f.elevon_eff / DEG, -7.7034, 1e-4),
            ("eta1", t.x[ETA[0]], -1.613e-2, 5e-4),
            ("eta2", t.x[ETA[1]], -1.909e-3, 5e-4),
            ("eta3", t.x[ETA[2]], -4.92e-4, 2e-3),
            ("L", f.lift, 363.2e3, 2e-4),
            ("D", f.drag, 58.58e3, 1e-4),
            ("T", f.thrust, 58.58e3, 1e-4),
            ("P", f.hinge_force, -72.23e3, 1e-4),
            ("C_L", f.lift / qs, 0.1539, 5e-4),
            ("C_D", f.drag / qs, 0.02483, 5e-4),
            ("Mach", f.mach, 10.030, 1e-4),
            ("qbar", f.qbar, 84_288.0, 1e-5),
        ];
        for (name, got, want, tol) in cases {
            assert!(rel(got, want) <= tol, "{name}: {got} vs {want}");
        }
    }

    #[test]
    fn climbing_trim_balances_too() {
        let p = Params::default();
        let t = trim(&p, 3100.0, 31_000.0, 0.5 * DEG).unwrap();
        assert!(t.residual < 1e-12, "residual {}", t.residual);
        let dx = derivatives(&p, &t.x, &t.u);
        assert!((dx[H] - 3100.0 * (0.5 * DEG).sin()).abs() < 1e-9);
    }

    #[test]
    fn impossible_conditions_are_errors() {
        let p = Params::default();
        for (v, h, g) in [
            (f64::NAN, 30_000.0, 0.0),
            (3026.0, f64::NAN, 0.0),
            (3026.0, 30_000.0, f64::INFINITY),
            (-5.0, 30_000.0, 0.0),
            (3026.0, -10.0, 0.0),
            (3026.0, 200_000.0, 0.0),
        ] {
            assert!(
                matches!(trim(&p, v, h, g), Err(TrimError::BadCondition { .. })),
                "{v} {h} {g}"
            );
        }
        // Far too slow for lift to carry the weight within the fits' angles and controls.
        let slow = trim(&p, 300.0, 30_000.0, 0.0);
        assert!(slow.is_err(), "{slow:?}");
    }

    /// An angle out of its limit is shown in rad, as it is set, and in deg, as the limit is.
    #[test]
    fn an_angle_out_of_limits_is_shown_in_both_units() {
        // 30 m instead of 30 km: the air is so dense that the elevon trims beyond its stop.
        let e = trim(&Params::default(), 3026.0, 30.0, 0.0).unwrap_err();
        let TrimError::OutOfLimits { value, .. } = e else {
            panic!("{e:?}");
        };
        let text = e.to_string();
        let deg = format!("({:.2} deg)", value.to_degrees());
        assert!(
            text.contains(&format!("{value} rad {deg}, outside ±")) && text.ends_with(" deg"),
            "{text}"
        );
    }
}
