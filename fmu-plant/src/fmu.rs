//! The FMI face of the plant: `ElasticGHV`, its variable table (interfaces §1) and the safe
//! [`Model`] implementation the export layer serves.

use crate::aero::{forces, Forces};
use crate::atmosphere::TOP_ALTITUDE_M;
use crate::integrate::{integrate, IntegrateError};
use crate::limits::{
    meaningless, Condition, Excursions, ELEVON_MAX_RAD, THROTTLE_MAX, THROTTLE_MIN,
};
use crate::linearize::{rigid_model, RigidModel, RIGID_ENTRIES};
use crate::params::Params;
use crate::state::{
    ALPHA, ELEVON, ETA, ETA_DOT, GAMMA, H, N_INPUT, N_RIGID, N_STATE, Q, THROTTLE, V,
};
use crate::trim::{trim, Trim, PAPER_GAMMA_RAD, PAPER_H_M, PAPER_V_MPS};
use fmi2_export::logging::{exact, readable};
use fmi2_export::table::{calculated_parameter, input, matrix_index, output, parameter, Row};
use fmi2_export::VarType::Real;
use fmi2_export::{Guid, Model, ModelError, ModelInfo, StepOutcome, Value, ValueRef};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// The RK4 sub-step cap of interfaces §1 (s).
const MAX_STEP_DEFAULT_S: f64 = 1e-3;

/// The direct dependencies of the outputs (`ModelStructure`): the states and what follows
/// from them alone (the angles of eq. (4) but δ_e, Mach, q̄) depend on no input at a
/// communication point; the forces of eq. (2) and (3) read δ_e (C_L, C_D, C_M, P) and δ_T
/// (C_T) as set.
const NO_INPUT: &[ValueRef] = &[];
const ELEVON_ONLY: &[ValueRef] = &[VR_ELEVON];
const THROTTLE_ONLY: &[ValueRef] = &[VR_THROTTLE];
const BOTH_INPUTS: &[ValueRef] = &[VR_THROTTLE, VR_ELEVON];

/// Entry `k` of [`RIGID_ENTRIES`]: the truncated rigid model (plant spec §8) at the trim at
/// (V0, h0, gamma0), a calculated parameter named as AdaptivePIF's initial-model parameter.
const fn rigid_entry(k: usize) -> Row {
    let e = RIGID_ENTRIES[k];
    calculated_parameter(e.name, Real, e.description).unit_if(e.unit)
}

fmi2_export::variable_table! {
    /// Every variable of `ElasticGHV`; the single source of `modelDescription/ElasticGHV.xml`.
    pub static VARIABLES;
    // Inputs.
    // Plant spec §9: the inputs saturate at their limits (the states are only reported).
    VR_THROTTLE = 1 => input("throttle", Real, "δ_T, throttle setting, eq. (2); saturates at 0 and 1 (fmi2Warning); start = trim at the default V0, h0, gamma0 (trim_throttle is the trim at the V0, h0, gamma0 set)")
        .range(THROTTLE_MIN, THROTTLE_MAX)
        .saturating();
    VR_ELEVON = 2 => input("elevon", Real, "δ_e,r, rigid elevon deflection (trailing edge down positive), eq. (2); saturates at ±20° (fmi2Warning); start = trim at the default V0, h0, gamma0 (trim_elevon is the trim at the V0, h0, gamma0 set)")
        .angle()
        .range(-ELEVON_MAX_RAD, ELEVON_MAX_RAD)
        .saturating();
    // Outputs: the states.
    VR_V = 10 => output("V", Real, "V, speed, eq. (1)").unit("m/s").depends_on(NO_INPUT);
    VR_GAMMA = 11 => output("gamma", Real, "γ, flight-path angle, eq. (1)").angle().depends_on(NO_INPUT);
    VR_H = 12 => output("h", Real, "h, altitude, eq. (1)").unit("m").depends_on(NO_INPUT);
    VR_ALPHA = 13 => output("alpha", Real, "α_r, rigid angle of attack, eq. (1)").angle().depends_on(NO_INPUT);
    VR_Q = 14 => output("q", Real, "q, pitch rate, eq. (1)").unit("rad/s").display_unit("deg/s").depends_on(NO_INPUT);
    VR_ETA1 = 15 => output("eta1", Real, "η_1, first bending mode amplitude (hinge displacement), eq. (3)").unit("m").depends_on(NO_INPUT);
    VR_ETA2 = 16 => output("eta2", Real, "η_2, second bending mode amplitude (hinge displacement), eq. (3)").unit("m").depends_on(NO_INPUT);
    VR_ETA3 = 17 => output("eta3", Real, "η_3, third bending mode amplitude (hinge displacement), eq. (3)").unit("m").depends_on(NO_INPUT);
    VR_ETA1_DOT = 18 => output("eta1_dot", Real, "dη_1/dt, eq. (3)").unit("m/s").depends_on(NO_INPUT);
    VR_ETA2_DOT = 19 => output("eta2_dot", Real, "dη_2/dt, eq. (3)").unit("m/s").depends_on(NO_INPUT);
    VR_ETA3_DOT = 20 => output("eta3_dot", Real, "dη_3/dt, eq. (3)").unit("m/s").depends_on(NO_INPUT);
    // Outputs: eq. (2) and (4).
    VR_ALPHA_EFF = 30 => output("alpha_eff", Real, "α = α_r + Σ τ_n,i η_i, effective angle of attack, eq. (4)").angle().depends_on(NO_INPUT);
    VR_ELEVON_EFF = 31 => output("elevon_eff", Real, "δ_e = δ_e,r + Σ τ_t,i η_i, effective elevon deflection, eq. (4)").angle().depends_on(ELEVON_ONLY);
    VR_FORE_BODY_DEFORMATION = 32 => output("fore_body_deformation", Real, "Σ τ_n,i η_i, elastic angle of attack, eq. (4)").angle().depends_on(NO_INPUT);
    VR_AFT_BODY_DEFORMATION = 33 => output("aft_body_deformation", Real, "Σ τ_t,i η_i, elastic elevon deflection, eq. (4)").angle().depends_on(NO_INPUT);
    VR_MACH = 34 => output("Mach", Real, "Ma = V/a(h), US-76 speed of sound, eq. (2)").depends_on(NO_INPUT);
    VR_QBAR = 35 => output("qbar", Real, "q̄ = ½ρV², dynamic pressure, eq. (2)").unit("Pa").depends_on(NO_INPUT);
    VR_L = 36 => output("L", Real, "L = q̄ S C_L, lift, eq. (2)").unit("N").depends_on(ELEVON_ONLY);
    VR_D = 37 => output("D", Real, "D = q̄ S C_D, drag, eq. (2)").unit("N").depends_on(ELEVON_ONLY);
    VR_T = 38 => output("T", Real, "T = q̄ S C_T, thrust, eq. (2)").unit("N").depends_on(THROTTLE_ONLY);
    VR_MY = 39 => output("My", Real, "M_y = q̄ S c̄ C_M + z_T T, pitching moment, eq. (2)").unit("N*m").depends_on(BOTH_INPUTS);
    VR_P = 40 => output("P", Real, "P = q̄ S C_Pδ (α + δ_e), normal force at the elevon hinge, eq. (3)").unit("N").depends_on(ELEVON_ONLY);
    // Flight condition and integration.
    VR_V0 = 100 => parameter("V0", Real, "initial speed; the plant starts at its trim there (AdaptivePIF's V_trim)").unit("m/s").positive();
    VR_H0 = 101 => parameter("h0", Real, "initial altitude; the plant starts at its trim there (AdaptivePIF's h_trim)").unit("m").positive().below(TOP_ALTITUDE_M);
    VR_GAMMA0 = 102 => parameter("gamma0", Real, "initial flight-path angle; the plant starts at its trim there (AdaptivePIF's gamma_trim)").angle().above(-FRAC_PI_2).below(FRAC_PI_2);
    VR_MAX_STEP = 103 => parameter("max_step", Real, "largest RK4 sub-step inside one communication step").unit("s").positive();
    // The trim found at initialisation.
    VR_TRIM_THROTTLE = 200 => calculated_parameter("trim_throttle", Real, "δ_T of the trim at (V0, h0, gamma0) (AdaptivePIF's throttle_trim)");
    VR_TRIM_ELEVON = 201 => calculated_parameter("trim_elevon", Real, "δ_e,r of the trim at (V0, h0, gamma0) (AdaptivePIF's elevon_trim)").angle();
    VR_TRIM_ALPHA = 202 => calculated_parameter("trim_alpha", Real, "α_r of the trim at (V0, h0, gamma0) (AdaptivePIF's alpha_trim)").angle();
    // The truncated rigid model at that trim (plant spec §8), named as AdaptivePIF's initial
    // model so that a master copies it by name.
    VR_A0_11 = 210 => rigid_entry(0); VR_A0_12 = 211 => rigid_entry(1); VR_A0_13 = 212 => rigid_entry(2);
    VR_A0_14 = 213 => rigid_entry(3); VR_A0_15 = 214 => rigid_entry(4);
    VR_A0_21 = 215 => rigid_entry(5); VR_A0_22 = 216 => rigid_entry(6); VR_A0_23 = 217 => rigid_entry(7);
    VR_A0_24 = 218 => rigid_entry(8); VR_A0_25 = 219 => rigid_entry(9);
    VR_A0_31 = 220 => rigid_entry(10); VR_A0_32 = 221 => rigid_entry(11); VR_A0_33 = 222 => rigid_entry(12);
    VR_A0_34 = 223 => rigid_entry(13); VR_A0_35 = 224 => rigid_entry(14);
    VR_A0_41 = 225 => rigid_entry(15); VR_A0_42 = 226 => rigid_entry(16); VR_A0_43 = 227 => rigid_entry(17);
    VR_A0_44 = 228 => rigid_entry(18); VR_A0_45 = 229 => rigid_entry(19);
    VR_A0_51 = 230 => rigid_entry(20); VR_A0_52 = 231 => rigid_entry(21); VR_A0_53 = 232 => rigid_entry(22);
    VR_A0_54 = 233 => rigid_entry(23); VR_A0_55 = 234 => rigid_entry(24);
    VR_B0_11 = 240 => rigid_entry(25); VR_B0_12 = 241 => rigid_entry(26);
    VR_B0_21 = 242 => rigid_entry(27); VR_B0_22 = 243 => rigid_entry(28);
    VR_B0_31 = 244 => rigid_entry(29); VR_B0_32 = 245 => rigid_entry(30);
    VR_B0_41 = 246 => rigid_entry(31); VR_B0_42 = 247 => rigid_entry(32);
    VR_B0_51 = 248 => rigid_entry(33); VR_B0_52 = 249 => rigid_entry(34);
    // Model constants of params.json.
    VR_MU = 300 => parameter("mu", Real, "μ, gravitational parameter, eq. (1)").unit("m^3/s^2").positive();
    VR_R_E = 301 => parameter("R_E", Real, "R_E, Earth radius in r = h + R_E, eq. (1)").unit("m").positive();
    VR_M = 302 => parameter("m", Real, "m, vehicle mass, eq. (1)").unit("kg").positive();
    VR_IYY = 303 => parameter("Iyy", Real, "I_y, pitch moment of inertia, eq. (1)").unit("kg*m^2").positive();
    VR_CBAR = 304 => parameter("cbar", Real, "c̄, mean aerodynamic chord, eq. (2)").unit("m").positive();
    VR_ZT = 305 => parameter("zT", Real, "z_T, thrust moment arm").unit("m");
    VR_L_BEAM = 306 => parameter("L_beam", Real, "L, length of the free-free beam of eq. (3)").unit("m").positive();
    VR_S = 307 => parameter("S", Real, "S, reference area, eq. (2)").unit("m^2").positive();
    VR_MACH_REF = 308 => parameter("Mach_ref", Real, "reference Mach of ΔM = Ma − Mach_ref").positive();
    VR_CL0 = 309 => parameter("CL0", Real, "C_L0 of C_L, eq. (2)");
    VR_CL_A = 310 => parameter("CL_a", Real, "C_Lα of C_L, eq. (2)").unit("1/rad");
    VR_CL_DE = 311 => parameter("CL_de", Real, "C_Lδ of C_L, eq. (2)").unit("1/rad");
    VR_CL_M = 312 => parameter("CL_M", Real, "C_LM of C_L, eq. (2)").unit("1/Mach");
    VR_CD0 = 313 => parameter("CD0", Real, "C_D0 of C_D, eq. (2)");
    VR_CD_A = 314 => parameter("CD_a", Real, "C_Dα of C_D, eq. (2)").unit("1/rad");
    VR_CD_A2 = 315 => parameter("CD_a2", Real, "C_Dα2 of C_D, eq. (2)").unit("1/rad^2");
    VR_CD_DE = 316 => parameter("CD_de", Real, "C_Dδ of C_D, eq. (2)").unit("1/rad");
    VR_CD_DE2 = 317 => parameter("CD_de2", Real, "C_Dδ2 of C_D, eq. (2)").unit("1/rad^2");
    VR_CD_M = 318 => parameter("CD_M", Real, "C_DM of C_D, eq. (2)").unit("1/Mach");
    VR_CT_C1 = 319 => parameter("CT_c1", Real, "c1 (α³ δ_T) of C_T, eq. (2)");
    VR_CT_C2 = 320 => parameter("CT_c2", Real, "c2 (α³) of C_T, eq. (2)");
    VR_CT_C3 = 321 => parameter("CT_c3", Real, "c3 (α² δ_T) of C_T, eq. (2)");
    VR_CT_C4 = 322 => parameter("CT_c4", Real, "c4 (α²) of C_T, eq. (2)");
    VR_CT_C5 = 323 => parameter("CT_c5", Real, "c5 (α δ_T) of C_T, eq. (2)");
    VR_CT_C6 = 324 => parameter("CT_c6", Real, "c6 (α) of C_T, eq. (2)");
    VR_CT_C7 = 325 => parameter("CT_c7", Real, "c7 (δ_T) of C_T, eq. (2)");
    VR_CT_C8 = 326 => parameter("CT_c8", Real, "c8 (constant) of C_T, eq. (2)");
    VR_K_T = 327 => parameter("k_T", Real, "k_T, scale of the throttle-dependent part of C_T, eq. (2)").positive();
    VR_CT_M = 328 => parameter("CT_M", Real, "C_TM of C_T, eq. (2)").unit("1/Mach");
    VR_CM0 = 329 => parameter("CM0", Real, "C_M0 of C_M, eq. (2)");
    VR_CM_A = 330 => parameter("CM_a", Real, "C_Mα of C_M, eq. (2)").unit("1/rad");
    VR_CM_A2 = 331 => parameter("CM_a2", Real, "C_Mα2 of C_M, eq. (2)").unit("1/rad^2");
    VR_CM_DE = 332 => parameter("CM_de", Real, "C_Mδ of C_M, eq. (2)").unit("1/rad");
    VR_C_PDE = 333 => parameter("C_Pde", Real, "C_Pδ, hinge normal-force slope of P, eq. (3)").unit("1/rad");
    VR_K_N = 334 => parameter("k_n", Real, "k_n: τ_n,i = k_n φ̃_i'(0), eq. (4)");
    VR_K_TAIL = 335 => parameter("k_t", Real, "k_t: τ_t,i = −k_t φ̃_i'(L), eq. (4)");
    VR_MGEN_FRAC = 336 => parameter("Mgen_frac", Real, "M_i/m, generalized modal mass fraction, eq. (3)").positive();
    VR_OMEGA1 = 337 => parameter("omega1", Real, "ω_1, in-vacuo frequency of mode 1, eq. (3)").unit("rad/s").positive();
    VR_OMEGA2 = 338 => parameter("omega2", Real, "ω_2, in-vacuo frequency of mode 2, eq. (3)").unit("rad/s").positive();
    VR_OMEGA3 = 339 => parameter("omega3", Real, "ω_3, in-vacuo frequency of mode 3, eq. (3)").unit("rad/s").positive();
    VR_ZETA1 = 340 => parameter("zeta1", Real, "ζ_1, damping ratio of mode 1, eq. (3)").min(0.0);
    VR_ZETA2 = 341 => parameter("zeta2", Real, "ζ_2, damping ratio of mode 2, eq. (3)").min(0.0);
    VR_ZETA3 = 342 => parameter("zeta3", Real, "ζ_3, damping ratio of mode 3, eq. (3)").min(0.0);
}

static INFO: ModelInfo = ModelInfo {
    model_name: "ElasticGHV",
    model_identifier: "ElasticGHV",
    guid: Guid::derived(),
    description: "Elastic generic hypersonic vehicle, Yan eqs. (1)-(4), calibrated to the paper's Tables I and II",
    variables: VARIABLES,
    default_experiment: Some((0.0, 400.0, 0.01)),
};

/// The model constant behind a value reference, for both reading and writing.
fn param_slot(p: &mut Params, vr: ValueRef) -> Option<&mut f64> {
    Some(match vr {
        VR_MU => &mut p.mu,
        VR_R_E => &mut p.r_e,
        VR_M => &mut p.m,
        VR_IYY => &mut p.iyy,
        VR_CBAR => &mut p.cbar,
        VR_ZT => &mut p.z_t,
        VR_L_BEAM => &mut p.l_beam,
        VR_S => &mut p.s,
        VR_MACH_REF => &mut p.mach_ref,
        VR_CL0 => &mut p.cl0,
        VR_CL_A => &mut p.cl_a,
        VR_CL_DE => &mut p.cl_de,
        VR_CL_M => &mut p.cl_m,
        VR_CD0 => &mut p.cd0,
        VR_CD_A => &mut p.cd_a,
        VR_CD_A2 => &mut p.cd_a2,
        VR_CD_DE => &mut p.cd_de,
        VR_CD_DE2 => &mut p.cd_de2,
        VR_CD_M => &mut p.cd_m,
        VR_CT_C1..=VR_CT_C8 => &mut p.ct_poly[(vr - VR_CT_C1) as usize],
        VR_K_T => &mut p.k_thrust,
        VR_CT_M => &mut p.ct_m,
        VR_CM0 => &mut p.cm0,
        VR_CM_A => &mut p.cm_a,
        VR_CM_A2 => &mut p.cm_a2,
        VR_CM_DE => &mut p.cm_de,
        VR_C_PDE => &mut p.c_pde,
        VR_K_N => &mut p.k_n,
        VR_K_TAIL => &mut p.k_t,
        VR_MGEN_FRAC => &mut p.mgen_frac,
        VR_OMEGA1..=VR_OMEGA3 => &mut p.omega[(vr - VR_OMEGA1) as usize],
        VR_ZETA1..=VR_ZETA3 => &mut p.zeta[(vr - VR_ZETA1) as usize],
        _ => return None,
    })
}

/// The `ElasticGHV` slave: parameters, the trim it started from and its rigid model, and the
/// 11-state x.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Plant {
    params: Params,
    v0: f64,
    h0: f64,
    gamma0: f64,
    max_step: f64,
    trim: Trim,
    /// (A0, B0) of [`rigid_model`] at `trim`.
    rigid: RigidModel,
    x: [f64; N_STATE],
    u: [f64; N_INPUT],
    /// The ranges the last committed state was outside, so that each excursion is reported
    /// once.
    outside: Excursions,
}

impl Plant {
    /// The model constants, as set (for what evaluates the model itself beside its FMU, as
    /// `ghv trim` does).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The trim it starts from (computed by its initialisation).
    pub fn trim(&self) -> &Trim {
        &self.trim
    }

    /// The trim at (V0, h0, γ0) and the rigid model there.
    fn trimmed(
        params: &Params,
        v0: f64,
        h0: f64,
        gamma0: f64,
    ) -> Result<(Trim, RigidModel), ModelError> {
        let t = trim(params, v0, h0, gamma0).map_err(|e| {
            ModelError::new(format!(
                "no trim at V0 = {} m/s, h0 = {} m, gamma0 = {} rad: {e}",
                exact(v0),
                exact(h0),
                exact(gamma0)
            ))
        })?;
        Ok((t, rigid_model(params, &t)))
    }

    fn forces(&self) -> Forces<f64> {
        forces(&self.params, &self.x, &self.u)
    }

    /// Where the current state is, for the ranges of plant spec §9.
    fn condition(&self) -> Condition {
        let f = self.forces();
        Condition {
            alpha_eff_rad: f.alpha_eff,
            mach: f.mach,
            h_m: self.x[H],
        }
    }

    /// A warning for each range the committed state has just left, once per excursion.
    fn report_excursions(&mut self) -> StepOutcome {
        let c = self.condition();
        let out = Excursions::of(&c);
        let left = out.since(self.outside);
        self.outside = out;
        if left.any() {
            StepOutcome::Warning(left.describe(&c, "left"))
        } else {
            StepOutcome::Ok
        }
    }
}

impl Model for Plant {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn instantiate() -> Result<Self, ModelError> {
        let params = Params::default();
        let (trim, rigid) = Self::trimmed(&params, PAPER_V_MPS, PAPER_H_M, PAPER_GAMMA_RAD)?;
        Ok(Plant {
            params,
            v0: PAPER_V_MPS,
            h0: PAPER_H_M,
            gamma0: PAPER_GAMMA_RAD,
            max_step: MAX_STEP_DEFAULT_S,
            x: trim.x,
            u: trim.u,
            trim,
            rigid,
            outside: Excursions::default(),
        })
    }

    /// Trims at (V0, h0, gamma0) with the parameters as set, linearises there and starts the
    /// state there: from the settings alone, so it may run again after any set in
    /// Initialization Mode. The inputs keep what was set, else their start values (FMI 2.0
    /// §2.2.7: a start value the master does not write is the value the FMU holds), the trim
    /// at the default condition; `trim_throttle`, `trim_elevon` give this condition's.
    fn compute_initial_values(&mut self) -> Result<(), ModelError> {
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return Err(ModelError::new(format!(
                "max_step = {} s must be positive",
                exact(self.max_step)
            )));
        }
        (self.trim, self.rigid) = Self::trimmed(&self.params, self.v0, self.h0, self.gamma0)?;
        self.x = self.trim.x;
        // A start outside a range is said once, here; the steps then report leaving another.
        self.outside = Excursions::of(&self.condition());
        Ok(())
    }

    fn initial_warning(&self) -> Option<String> {
        self.outside.any().then(|| {
            format!(
                "the trim at V0 = {} m/s, h0 = {} m starts outside what the model covers: {}",
                readable(self.v0),
                readable(self.h0),
                self.outside.describe(&self.condition(), "is outside")
            )
        })
    }

    fn get(&self, vr: ValueRef) -> Result<Value, ModelError> {
        let (a0, b0) = &self.rigid;
        if let Some(ij) = matrix_index(vr, VR_A0_11, VR_A0_55, N_RIGID) {
            return Ok(Value::Real(a0[ij]));
        }
        if let Some(ij) = matrix_index(vr, VR_B0_11, VR_B0_52, N_INPUT) {
            return Ok(Value::Real(b0[ij]));
        }
        let x = &self.x;
        let v = match vr {
            VR_THROTTLE => self.u[THROTTLE],
            VR_ELEVON => self.u[ELEVON],
            VR_V => x[V],
            VR_GAMMA => x[GAMMA],
            VR_H => x[H],
            VR_ALPHA => x[ALPHA],
            VR_Q => x[Q],
            VR_ETA1..=VR_ETA3 => x[ETA[(vr - VR_ETA1) as usize]],
            VR_ETA1_DOT..=VR_ETA3_DOT => x[ETA_DOT[(vr - VR_ETA1_DOT) as usize]],
            VR_ALPHA_EFF => self.forces().alpha_eff,
            VR_ELEVON_EFF => self.forces().elevon_eff,
            VR_FORE_BODY_DEFORMATION => self.forces().fore_body_deformation,
            VR_AFT_BODY_DEFORMATION => self.forces().aft_body_deformation,
            VR_MACH => self.forces().mach,
            VR_QBAR => self.forces().qbar,
            VR_L => self.forces().lift,
            VR_D => self.forces().drag,
            VR_T => self.forces().thrust,
            VR_MY => self.forces().pitch_moment,
            VR_P => self.forces().hinge_force,
            VR_V0 => self.v0,
            VR_H0 => self.h0,
            VR_GAMMA0 => self.gamma0,
            VR_MAX_STEP => self.max_step,
            VR_TRIM_THROTTLE => self.trim.u[THROTTLE],
            VR_TRIM_ELEVON => self.trim.u[ELEVON],
            VR_TRIM_ALPHA => self.trim.x[ALPHA],
            _ => {
                let mut p = self.params.clone();
                *param_slot(&mut p, vr).ok_or_else(|| {
                    ModelError::new(format!(
                        "ElasticGHV has no variable with value reference {vr}"
                    ))
                })?
            }
        };
        Ok(Value::Real(v))
    }

    fn set(&mut self, vr: ValueRef, value: Value) -> Result<(), ModelError> {
        let Value::Real(v) = value else {
            return Err(ModelError::new(format!(
                "value reference {vr} is a Real, got {value:?}"
            )));
        };
        let slot = match vr {
            VR_THROTTLE => &mut self.u[THROTTLE],
            VR_ELEVON => &mut self.u[ELEVON],
            VR_V0 => &mut self.v0,
            VR_H0 => &mut self.h0,
            VR_GAMMA0 => &mut self.gamma0,
            VR_MAX_STEP => &mut self.max_step,
            _ => param_slot(&mut self.params, vr)
                .ok_or_else(|| ModelError::new(format!("value reference {vr} cannot be set")))?,
        };
        *slot = v;
        Ok(())
    }

    /// RK4 sub-steps of at most `max_step` and of the modes' stable step
    /// ([`crate::integrate::stable_step`]) over [t, t + h]; a step through a meaningless
    /// state (checked after every sub-step) ends the simulation, the last valid state kept. The
    /// fit ranges are judged where the step ends, at the communication points.
    fn do_step(&mut self, _t: f64, h: f64) -> Result<StepOutcome, ModelError> {
        let next = match integrate(
            &self.params,
            &self.x,
            &self.u,
            h,
            self.max_step,
            meaningless,
        ) {
            Ok(next) => next,
            // Past a meaningless state there is no flight to simulate: the vehicle is lost,
            // and the slave asks the master to end the simulation (fmi2Terminated).
            Err(e @ IntegrateError::Refused { .. }) => {
                return Ok(StepOutcome::End(format!(
                    "step discarded, {e}; the state stays at the last valid one"
                )))
            }
            Err(e) => return Err(ModelError::new(e.to_string())),
        };
        self.x = next;
        Ok(self.report_excursions())
    }

    /// A state no step commits (a meaningless one) is no state to restore.
    fn check_restored(&self) -> Result<(), ModelError> {
        match meaningless(&self.x) {
            Some(why) => Err(ModelError::new(why)),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_export::machine::Status;
    use fmi2_export::slave::{Outcome, Slave};
    use fmi2_export::{Causality, VarType};

    fn initialised() -> Plant {
        let mut p = Plant::instantiate().unwrap();
        p.compute_initial_values().unwrap();
        p
    }

    /// The layout the envelope's magic digit names (`fmi2-export/src/envelope.rs`): postcard
    /// writes no field names, so a changed serialized struct shows as another length here.
    /// Then raise the digit, and record the new length.
    #[test]
    fn serialized_state_has_the_layout_its_magic_names() {
        let bytes = fmi2_export::envelope::seal("", &initialised()).unwrap();
        assert_eq!((&bytes[..8], bytes.len()), (&b"GHVFMUS8"[..], 988));
    }

    fn real(p: &Plant, vr: ValueRef) -> f64 {
        match p.get(vr).unwrap() {
            Value::Real(v) => v,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn variable_table_and_start_values_are_valid() {
        assert_eq!(fmi2_export::testing::check_table(VARIABLES), Ok(()));
        assert_eq!(fmi2_export::testing::check_start_values::<Plant>(), Ok(()));
    }

    #[test]
    fn every_variable_reads_and_every_parameter_round_trips() {
        let mut p = initialised();
        for v in VARIABLES {
            let value = real(&p, v.vr);
            assert!(value.is_finite(), "{} = {value}", v.name);
        }
        let defaults = serde_json::to_value(Params::default()).unwrap();
        for v in VARIABLES.iter().filter(|v| v.vr >= VR_MU) {
            let before = real(&p, v.vr);
            p.set(v.vr, Value::Real(before * 2.0 + 1.0)).unwrap();
            assert_eq!(real(&p, v.vr), before * 2.0 + 1.0, "{}", v.name);
            p.set(v.vr, Value::Real(before)).unwrap();
        }
        assert_eq!(serde_json::to_value(&p.params).unwrap(), defaults);
        assert!(p.get(9999).is_err());
        assert!(p.set(VR_V, Value::Real(1.0)).is_err());
    }

    /// Each params.json value is exposed under its key (arrays as key stems 1…n).
    #[test]
    fn parameter_names_are_the_json_keys() {
        // The names as Params::check reports them, which a test there holds to serde's keys.
        let p = initialised();
        let mut seen = 0;
        for (name, want) in Params::default().named_values() {
            let var = Plant::info()
                .variable(&name)
                .unwrap_or_else(|| panic!("no variable {name}"));
            assert_eq!(var.causality, Causality::Parameter);
            assert_eq!(real(&p, var.vr), want, "{name}");
            seen += 1;
        }
        assert_eq!(seen, VARIABLES.iter().filter(|v| v.vr >= VR_MU).count());
    }

    /// The default start is the paper's trim, and 5 s of 10 ms steps stay there.
    #[test]
    fn stays_at_trim_with_default_inputs() {
        let mut p = initialised();
        let (v0, a0) = (real(&p, VR_V), real(&p, VR_ALPHA));
        assert_eq!(real(&p, VR_TRIM_ALPHA), a0);
        assert_eq!(real(&p, VR_THROTTLE), real(&p, VR_TRIM_THROTTLE));
        let steps = 500;
        for k in 0..steps {
            let outcome = p.do_step(k as f64 * 0.01, 0.01).unwrap();
            assert_eq!(outcome, StepOutcome::Ok, "step {k}");
            assert!((real(&p, VR_V) - v0).abs() < 1e-6, "V drifted at step {k}");
            assert!(
                (real(&p, VR_ALPHA) - a0).abs() < 1e-8,
                "alpha drifted at step {k}"
            );
        }
    }

    #[test]
    fn a_changed_condition_trims_there() {
        let mut p = Plant::instantiate().unwrap();
        p.set(VR_V0, Value::Real(3200.0)).unwrap();
        p.set(VR_H0, Value::Real(32_000.0)).unwrap();
        p.set(VR_S, Value::Real(p.params.s * 1.1)).unwrap();
        p.compute_initial_values().unwrap();
        assert_eq!((real(&p, VR_V), real(&p, VR_H)), (3200.0, 32_000.0));
        let default_trim = Plant::instantiate().unwrap().trim;
        assert_ne!(p.trim.u, default_trim.u);
        // The inputs keep their start values, the default trim, until set.
        assert_eq!(p.u, default_trim.u);
        for (vr, value) in [
            (VR_THROTTLE, p.trim.u[THROTTLE]),
            (VR_ELEVON, p.trim.u[ELEVON]),
        ] {
            p.set(vr, Value::Real(value)).unwrap();
        }
        assert_eq!(real(&p, VR_THROTTLE), real(&p, VR_TRIM_THROTTLE));
        assert_eq!(real(&p, VR_ELEVON), real(&p, VR_TRIM_ELEVON));
        let dx = crate::dynamics::derivatives(&p.params, &p.x, &p.u);
        assert!(dx[V].abs() < 1e-9 && dx[Q].abs() < 1e-9, "{dx:?}");
    }

    /// gamma0 = 0.5° (a climb) starts the plant at the trim of that flight-path angle, not the
    /// level one: the output gamma is gamma0; the altitude rate of the dynamics is the
    /// kinematic ḣ = V sin gamma0 of eq. (1), V as read; and with the inputs set to this
    /// trim's (they keep their start values, the level trim's, until set) the flight balances,
    /// V̇, γ̇, α̇_r and q̇ vanishing to the tolerance of `a_changed_condition_trims_there`.
    #[test]
    fn a_changed_flight_path_angle_trims_there() {
        let gamma0 = 0.5f64.to_radians();
        let mut p = Plant::instantiate().unwrap();
        p.set(VR_GAMMA0, Value::Real(gamma0)).unwrap();
        p.compute_initial_values().unwrap();
        assert_eq!(real(&p, VR_GAMMA), gamma0);
        for (vr, value) in [
            (VR_THROTTLE, real(&p, VR_TRIM_THROTTLE)),
            (VR_ELEVON, real(&p, VR_TRIM_ELEVON)),
        ] {
            p.set(vr, Value::Real(value)).unwrap();
        }
        let dx = crate::dynamics::derivatives(&p.params, &p.x, &p.u);
        let climb = real(&p, VR_V) * gamma0.sin();
        assert!(
            (dx[H] - climb).abs() <= 1e-12 * climb,
            "{} vs {climb}",
            dx[H]
        );
        for k in [V, GAMMA, ALPHA, Q] {
            assert!(
                dx[k].abs() < 1e-9,
                "{}: {dx:?}",
                crate::state::STATE_NAMES[k]
            );
        }
    }

    /// A start outside the calibrated envelope (plant spec §9) is said once, at the start
    /// (fmi2ExitInitializationMode's warning), and not again by the first step; leaving
    /// another range later is.
    #[test]
    fn a_start_outside_the_calibration_warns_at_the_start() {
        assert_eq!(initialised().initial_warning(), None);
        let mut p = Plant::instantiate().unwrap();
        p.set(VR_H0, Value::Real(40_000.0)).unwrap();
        p.compute_initial_values().unwrap();
        let w = p.initial_warning().expect("a warning at 40 km");
        assert!(
            w.ends_with(
                "h0 = 40000 m starts outside what the model covers: h = 40000 m is outside \
                 the calibrated range (28000 to 36000 m)"
            ),
            "{w}"
        );
        assert_eq!(p.do_step(0.0, 0.01).unwrap(), StepOutcome::Ok);
        p.x[ALPHA] = 6f64.to_radians();
        match p.do_step(0.01, 0.01).unwrap() {
            StepOutcome::Warning(m) => assert!(m.starts_with("alpha_eff = "), "{m}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn an_input_set_before_initialisation_is_kept() {
        let mut p = Plant::instantiate().unwrap();
        p.set(VR_THROTTLE, Value::Real(0.2)).unwrap();
        p.compute_initial_values().unwrap();
        assert_eq!(real(&p, VR_THROTTLE), 0.2);
        assert_eq!(real(&p, VR_ELEVON), real(&p, VR_TRIM_ELEVON));
    }

    #[test]
    fn impossible_trim_is_an_error() {
        let mut p = Plant::instantiate().unwrap();
        p.set(VR_V0, Value::Real(300.0)).unwrap();
        let err = p.compute_initial_values().unwrap_err();
        assert!(err.0.contains("V0 = 300"), "{err}");
        let mut p = Plant::instantiate().unwrap();
        p.set(VR_MAX_STEP, Value::Real(0.0)).unwrap();
        assert!(p.compute_initial_values().is_err());
    }

    #[test]
    fn meaningless_state_ends_the_simulation_and_is_not_committed() {
        let cases = [
            (V, f64::NAN, "V = NaN is not finite"),
            (ALPHA, 0.6, "alpha = "),
            (H, -1.0, "h = "),
            (V, -5.0, "V = "),
            // An infinite mode amplitude spreads NaN to every state through the forces.
            (ETA[1], f64::INFINITY, "is not finite"),
        ];
        for (k, value, expected) in cases {
            let mut p = initialised();
            p.x[k] = value;
            let before = p.x;
            match p.do_step(0.0, 0.01).unwrap() {
                StepOutcome::End(msg) => assert!(msg.contains(expected), "{msg}"),
                other => panic!("{expected}: {other:?}"),
            }
            assert_eq!(format!("{:?}", p.x), format!("{before:?}"), "{expected}");
        }
    }

    #[test]
    fn a_restored_state_must_be_one_a_step_can_commit() {
        let mut p = initialised();
        assert_eq!(p.check_restored().map_err(|e| e.to_string()), Ok(()));
        p.x[ALPHA] = 1.0;
        let why = p.check_restored().unwrap_err().to_string();
        assert!(why.contains("alpha = 1 rad"), "{why}");
    }

    #[test]
    fn a_long_step_through_a_meaningless_state_ends_as_short_steps_do() {
        // Elevon −0.1 rad pitches the vehicle down past |α| = 30° in about 1.8 s.
        let start = |p: &mut Plant| p.set(VR_ELEVON, Value::Real(-0.1)).unwrap();
        let mut short = initialised();
        start(&mut short);
        let mut t = 0.0;
        while let StepOutcome::Ok | StepOutcome::Warning(_) = short.do_step(t, 0.01).unwrap() {
            t += 0.01;
            assert!(t < 3.0, "short steps never stopped");
        }
        let mut long = initialised();
        start(&mut long);
        let before = long.x;
        let StepOutcome::End(msg) = long.do_step(0.0, 3.0).unwrap() else {
            panic!("one step of 3 s went through |alpha| > 30 deg");
        };
        assert!(
            msg.contains("alpha = ") && msg.contains("beyond ±30 deg"),
            "{msg}"
        );
        let after_s: f64 = msg
            .split(", ")
            .find_map(|part| {
                part.strip_suffix(" s into the step; the state stays at the last valid one")
            })
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{msg}"));
        // The same sub-steps: the long step stops inside the short step that did.
        assert!(
            t < after_s && after_s <= t + 0.01 + 1e-12,
            "{t} vs {after_s}"
        );
        assert_eq!(long.x, before);
    }

    #[test]
    fn leaving_the_fit_range_warns_once_per_excursion() {
        let mut p = initialised();
        let trim_x = p.x;
        let excursion = |p: &mut Plant| {
            p.x = trim_x;
            p.x[ALPHA] = 6f64.to_radians();
            let first = p.do_step(0.0, 0.01).unwrap();
            assert!(
                matches!(&first, StepOutcome::Warning(m) if m.contains("alpha_eff")),
                "{first:?}"
            );
            assert_eq!(
                p.do_step(0.01, 0.01).unwrap(),
                StepOutcome::Ok,
                "warned twice"
            );
            p.x = trim_x;
            assert_eq!(p.do_step(0.02, 0.01).unwrap(), StepOutcome::Ok);
        };
        excursion(&mut p);
        excursion(&mut p);

        p.x = trim_x;
        p.x[V] = 3500.0; // Mach 11.6
        assert!(
            matches!(p.do_step(0.0, 0.01).unwrap(), StepOutcome::Warning(m) if m.contains("Mach"))
        );
    }

    fn slave_get(s: &mut Slave<Plant>, vr: ValueRef) -> f64 {
        let mut x = f64::NAN;
        s.get(&[vr], Some(VarType::Real), |_, v| {
            if let Value::Real(r) = v {
                x = r;
            }
            Ok(())
        })
        .unwrap();
        x
    }

    fn slave_set(s: &mut Slave<Plant>, vr: ValueRef, x: f64) -> Outcome {
        s.set(&[vr], [Value::Real(x)], Some(VarType::Real))
    }

    /// FMI 2.0 §4.2.4: in Initialization Mode the outputs and calculated parameters are those
    /// of the trim at the V0, h0 set so far, not the default flight's; the inputs not set keep
    /// their start values.
    #[test]
    fn initialization_mode_reads_the_trim_of_the_condition_set() {
        let default_trim = Plant::instantiate().unwrap().trim;
        let mut s = Slave::<Plant>::new().unwrap();
        assert_eq!(slave_set(&mut s, VR_V0, 3100.0), Outcome::OK);
        assert_eq!(s.setup_experiment(0.0, Some(10.0)), Outcome::OK);
        assert_eq!(s.enter_initialization(), Outcome::OK);
        assert_eq!(slave_get(&mut s, VR_V), 3100.0);
        let throttle = slave_get(&mut s, VR_TRIM_THROTTLE);
        assert_ne!(throttle, default_trim.u[THROTTLE]);
        assert_eq!(
            slave_get(&mut s, VR_THROTTLE),
            default_trim.u[THROTTLE],
            "an unset input keeps its start value"
        );
        let elevon = slave_get(&mut s, VR_TRIM_ELEVON);
        assert_eq!(slave_set(&mut s, VR_H0, 31_000.0), Outcome::OK);
        assert_eq!(slave_get(&mut s, VR_H), 31_000.0);
        assert_ne!(slave_get(&mut s, VR_TRIM_ELEVON), elevon);
        let mut direct = Plant::instantiate().unwrap();
        direct.set(VR_V0, Value::Real(3100.0)).unwrap();
        direct.set(VR_H0, Value::Real(31_000.0)).unwrap();
        direct.compute_initial_values().unwrap();
        assert_eq!(s.exit_initialization(), Outcome::OK);
        for vr in [
            VR_V,
            VR_H,
            VR_ALPHA,
            VR_TRIM_THROTTLE,
            VR_TRIM_ELEVON,
            VR_THROTTLE,
        ] {
            assert_eq!(slave_get(&mut s, vr), real(&direct, vr), "vr {vr}");
        }
    }

    /// The calculated A0_ij, B0_ij (1-based, row-major names) are the rigid model of plant
    /// spec §8 at the trim of the V0, h0 set in Initialization Mode, not the default flight's.
    #[test]
    fn calculated_rigid_model_is_the_linearisation_at_the_condition_set() {
        let p = Params::default();
        let there = trim(&p, 3100.0, 31_000.0, PAPER_GAMMA_RAD).unwrap();
        let (a, b) = rigid_model(&p, &there);
        let (a_paper, _) = rigid_model(&p, &Plant::instantiate().unwrap().trim);
        let mut s = Slave::<Plant>::new().unwrap();
        assert_eq!(slave_set(&mut s, VR_V0, 3100.0), Outcome::OK);
        assert_eq!(slave_set(&mut s, VR_H0, 31_000.0), Outcome::OK);
        assert_eq!(s.setup_experiment(0.0, None), Outcome::OK);
        assert_eq!(s.enter_initialization(), Outcome::OK);
        let mut seen = 0;
        for v in VARIABLES {
            let (matrix, rest) = match v.name.split_at_checked(3) {
                Some(("A0_", rest)) => (a.as_slice(), rest),
                Some(("B0_", rest)) => (b.as_slice(), rest),
                _ => continue,
            };
            assert_eq!(v.causality, Causality::CalculatedParameter, "{}", v.name);
            let digits: Vec<usize> = rest.bytes().map(|d| usize::from(d - b'0')).collect();
            // Both matrices have five rows; as_slice is column-major.
            let want = matrix[(digits[0] - 1) + 5 * (digits[1] - 1)];
            assert_eq!(slave_get(&mut s, v.vr), want, "{}", v.name);
            seen += 1;
        }
        assert_eq!(seen, 35);
        assert_ne!(a, a_paper, "the condition moved the model");
        assert_eq!(
            slave_get(&mut s, VR_A0_32),
            3100.0,
            "dh/dt = V sin γ: ∂/∂γ = V"
        );
    }

    #[test]
    fn declared_dependencies_match_the_forces() {
        let deltas = [(VR_THROTTLE, 0.05), (VR_ELEVON, 0.05)];
        assert_eq!(
            fmi2_export::testing::check_dependencies::<Plant>(0.01, &deltas),
            Ok(())
        );
    }

    /// The FMU's declared domain of each model constant is the plain-Rust [`Params::check`]'s:
    /// a value one refuses the other refuses, naming the same variable.
    #[test]
    fn the_fmu_refuses_the_constants_params_check_refuses() {
        let constants: Vec<_> = VARIABLES
            .iter()
            .filter(|v| param_slot(&mut Params::default(), v.vr).is_some())
            .collect();
        assert_eq!(constants.len(), 43);
        for v in constants {
            for x in [-1.0, -1e-12, 0.0, 1e-12, 1.0, f64::NAN, f64::INFINITY] {
                let mut s = Slave::<Plant>::new().unwrap();
                let fmu = slave_set(&mut s, v.vr, x).status == Status::Ok;
                let mut p = Params::default();
                *param_slot(&mut p, v.vr).unwrap() = x;
                let check = p.check();
                assert_eq!(fmu, check.is_ok(), "{} = {x}: {check:?}", v.name);
                if let Err(e) = check {
                    assert_eq!(e.name, v.name);
                }
            }
        }
    }

    /// Mass, inertia, lengths, areas, frequencies, … must be positive: 0 is refused at set
    /// (the XML can only say min = 0), with a message naming the variable and the range.
    #[test]
    fn physically_positive_parameters_refuse_zero_and_below() {
        let positive: Vec<&str> = VARIABLES
            .iter()
            .filter(|v| v.min == Some(0.0) && v.open.0)
            .map(|v| v.name)
            .collect();
        for name in [
            "m",
            "Iyy",
            "S",
            "L_beam",
            "cbar",
            "Mgen_frac",
            "omega1",
            "V0",
            "h0",
        ] {
            assert!(positive.contains(&name), "{name} is not declared positive");
        }
        for v in VARIABLES.iter().filter(|v| positive.contains(&v.name)) {
            for x in [0.0, -1.0] {
                let mut s = Slave::<Plant>::new().unwrap();
                let refused = slave_set(&mut s, v.vr, x);
                assert_eq!(refused.status, Status::Discard, "{} = {x}", v.name);
                let why = refused.reason.unwrap();
                assert!(
                    why.contains(&format!("for {} ", v.name)) && why.contains("(0, "),
                    "{why}"
                );
            }
        }
        // The trim's flight conditions end at the atmosphere table's top and short of ±90°.
        for (vr, x, range) in [
            (VR_H0, 86_000.0, "(0, 85999.95290624202) m"),
            (VR_H0, TOP_ALTITUDE_M, "(0, 85999.95290624202) m"),
            (
                VR_GAMMA0,
                1.6,
                "(-1.5707963267948966, 1.5707963267948966) rad",
            ),
            (
                VR_GAMMA0,
                -FRAC_PI_2,
                "(-1.5707963267948966, 1.5707963267948966) rad",
            ),
        ] {
            let mut s = Slave::<Plant>::new().unwrap();
            let refused = slave_set(&mut s, vr, x);
            assert_eq!(refused.status, Status::Discard, "{vr} = {x}");
            let why = refused.reason.unwrap();
            assert!(why.contains(range), "{why}");
        }
        let mut s = Slave::<Plant>::new().unwrap();
        assert_eq!(slave_set(&mut s, VR_H0, 85_999.0), Outcome::OK);
        let mut s = Slave::<Plant>::new().unwrap();
        assert_eq!(
            slave_set(&mut s, VR_ZETA1, 0.0),
            Outcome::OK,
            "undamped is physical"
        );
    }

    #[test]
    fn fit_range_warning_reads_in_plain_degrees() {
        let mut p = initialised();
        p.x[ALPHA] = 6f64.to_radians();
        match p.do_step(0.0, 0.01).unwrap() {
            StepOutcome::Warning(m) => assert!(m.contains("(-3 to 5 deg)"), "{m}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn state_survives_serialisation() {
        let mut p = initialised();
        p.do_step(0.0, 0.05).unwrap();
        let text = serde_json::to_string(&p).unwrap();
        let q: Plant = serde_json::from_str(&text).unwrap();
        assert_eq!(q.x, p.x);
        assert_eq!(q.trim, p.trim);
        assert_eq!(q.rigid, p.rigid);
    }
}
