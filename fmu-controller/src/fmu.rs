//! The FMI face of the controller (`AdaptivePIF`, interfaces.md §2): the variable table, the
//! value references, and the mapping of FMI calls onto [`AdaptivePif`]. No math lives here
//! but the tracking errors' one subtraction.

use fmi2_export::table::{input, local, matrix_index, output, parameter, Row};
use fmi2_export::Initial::Exact;
use fmi2_export::VarType::{Boolean, Integer, Real};
use fmi2_export::{Guid, Model, ModelError, ModelInfo, StepOutcome, Value, ValueRef};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::command::OMEGA_RANGE_RAD_S;
use crate::controller::{
    AdaptivePif, Settings, StepReport, ELEVON_RANGE_RAD, FLIGHT_ENVELOPE, THROTTLE_RANGE,
};
use crate::defaults::initial_model;
use crate::design::Method;
use crate::State;
use ghv_plant::linearize::RIGID_ENTRIES;
use ghv_plant::state::{self, N_INPUT, N_RIGID};

/// Entry `k` of A0 or B0, the initial model Δẋ = A0 Δx + B0 Δu at the trim (controller-spec
/// §2): named, described and in the unit of the plant's calculated parameter it defaults to.
const fn entry(k: usize) -> Row {
    let e = RIGID_ENTRIES[k];
    parameter(e.name, Real, e.description)
        .initial(Exact)
        .unit_if(e.unit)
}

/// Entry `$k` (in `RIGID_ENTRIES`' order) of the identified Θ̂ = [Â B̂] (eq. 32) at the time
/// reached, in SI: it starts at the A0 or B0 entry of the same indices, whose derivative and
/// unit it takes. A local, so that a master records its 35 columns only when asked for them.
/// A macro, as the description is put together at compile time from that entry's texts.
macro_rules! estimate {
    ($name:literal, $k:literal) => {
        local(
            $name,
            Real,
            const_format::concatcp!(
                "identified ",
                RIGID_ENTRIES[$k].derivative,
                " (eq. 32) at the time reached; starts at ",
                RIGID_ENTRIES[$k].name
            ),
        )
        .discrete()
        .unit_if(RIGID_ENTRIES[$k].unit)
    };
}

/// `row` for state `k` of [V, γ, h, α_r, q], bounded by the flight envelope the controller
/// takes measurements in: a trim point or a command outside it (a negative speed, an altitude
/// below the ground) is no flight condition, so setting one is refused rather than flown.
const fn in_envelope(k: usize, row: Row) -> Row {
    let (lo, hi) = FLIGHT_ENVELOPE[k];
    row.above(lo).below(hi)
}

/// Trim state `k`, a parameter in the flight envelope.
const fn trim(k: usize, row: Row) -> Row {
    in_envelope(k, row).initial(Exact)
}

/// Real part of closed-loop pole `name`'s number: stable, so below zero.
const fn pole_re(name: &'static str) -> Row {
    parameter(
        name,
        Real,
        "real part of a closed-loop pole of A_e - B_e K that every method places (section VII)",
    )
    .unit("1/s")
    .below(0.0)
    .initial(Exact)
}

/// Imaginary part of closed-loop pole `name`'s number: a complex pole needs its conjugate
/// among the nine.
const fn pole_im(name: &'static str) -> Row {
    parameter(
        name,
        Real,
        "imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)",
    )
    .unit("1/s")
    .initial(Exact)
}

/// The outputs' direct dependencies (`ModelStructure`): the command, the filtered command and
/// the design figures change only in a step; the tracking errors subtract V* and h* from the
/// measured V and h as set.
const NO_INPUT: &[ValueRef] = &[];
const ON_V: &[ValueRef] = &[V];
const ON_H: &[ValueRef] = &[H];

fmi2_export::variable_table! {
    /// The controller's variables: the single source of `modelDescription/AdaptivePIF.xml`.
    pub static VARIABLES;
    V = 1 => input("V", Real, "measured airspeed V").unit("m/s");
    GAMMA = 2 => input("gamma", Real, "measured flight-path angle gamma").angle();
    H = 3 => input("h", Real, "measured altitude h").unit("m");
    ALPHA = 4 => input("alpha", Real, "measured rigid angle of attack alpha_r").angle();
    Q = 5 => input("q", Real, "measured pitch rate q").unit("rad/s").display_unit("deg/s");
    V_REF = 6 => in_envelope(state::V, input("V_ref", Real, "raw airspeed command (absolute), filtered by eq. 33").unit("m/s"));
    H_REF = 7 => in_envelope(state::H, input("h_ref", Real, "raw altitude command (absolute), filtered by eq. 33").unit("m"));
    THROTTLE_CMD = 10 => output("throttle_cmd", Real, "throttle command delta_T = u0 + du").discrete().depends_on(NO_INPUT);
    ELEVON_CMD = 11 => output("elevon_cmd", Real, "rigid elevon command delta_e,r = u0 + du").discrete().angle().depends_on(NO_INPUT);
    V_STAR = 12 => output("V_star", Real, "filtered airspeed command V* (eq. 33)").discrete().unit("m/s").depends_on(NO_INPUT);
    H_STAR = 13 => output("h_star", Real, "filtered altitude command h* (eq. 33)").discrete().unit("m").depends_on(NO_INPUT);
    V_ERR = 14 => output("V_err", Real, "tracking error V - V* (input V against V_star)").discrete().unit("m/s").depends_on(ON_V);
    H_ERR = 15 => output("h_err", Real, "tracking error h - h* (input h against h_star)").discrete().unit("m").depends_on(ON_H);
    KAPPA_X = 16 => output("kappa_X", Real, "condition number kappa_2(X) of the design in use").discrete().depends_on(NO_INPUT);
    EQ25_BOUND = 17 => output("eq25_bound", Real, "robustness bound min Re(-lambda)/kappa_2(X), eq. 25").discrete().unit("1/s").depends_on(NO_INPUT);
    DESIGNS = 18 => output("designs", Integer, "accepted designs, the initial one included").discrete().depends_on(NO_INPUT);
    DESIGNS_REJECTED = 19 => output("designs_rejected", Integer, "rejected designs (gain and G kept)").discrete().depends_on(NO_INPUT);
    DESIGNS_SKIPPED = 21 => output("designs_skipped", Integer, "due redesigns skipped: the model moved less than redesign_tolerance").discrete().depends_on(NO_INPUT);
    SATURATED = 20 => output("saturated", Boolean, "the actuator clip acted in the last step").discrete().depends_on(NO_INPUT);
    THETA_DRIFT = 22 => output("theta_drift", Real, "identified model's move from [A0 B0]: |Theta - Theta0|_F / |Theta0|_F in design coordinates (as redesign_tolerance)").discrete().depends_on(NO_INPUT);
    METHOD = 30 => parameter("method", Integer, "1 = robust KNV/Tits-Yang (M1), 2 = rank-one (M2), 3 = unoptimised KNV (M2b)").range(1.0, 3.0).initial(Exact);
    ADAPT = 31 => parameter("adapt", Boolean, "on-line identification and redesign; false = fixed gains from A0, B0").initial(Exact);
    ALPHA_ID = 32 => parameter("alpha_id", Real, "gradient gain alpha of eq. 32 (0 < alpha < 2)").above(0.0).below(2.0).initial(Exact);
    C_ID = 33 => parameter("c_id", Real, "normalisation c of eq. 32 (c > 0)").positive().initial(Exact);
    LAMBDA_ID = 34 => parameter("lambda_id", Real, "filter pole lambda of Lambda(s) = s + lambda, eq. 31 (lambda > 0)").unit("1/s").positive().initial(Exact);
    REDESIGN_EVERY = 35 => parameter("redesign_every", Integer, "redesign every this many steps").min(1.0).initial(Exact);
    REDESIGN_TOLERANCE = 40 => parameter("redesign_tolerance", Real, "skip a due redesign while the identified [A B] (design coordinates) moved less than this, relative, since the design in use; 0 = never skip").min(0.0).initial(Exact);
    SCALED_REGRESSOR = 36 => parameter("scaled_regressor", Boolean, "gradient in design-scaled regressor coordinates; false = raw SI (the paper)").initial(Exact);
    M2_K0 = 37 => parameter("m2_k0", Real, "M2 integrator pre-gain K0[0,5] = K0[1,6] (design coordinates)").initial(Exact);
    M2_Q1 = 38 => parameter("m2_q1", Real, "M2 input direction q, throttle component (design coordinates)").initial(Exact);
    M2_Q2 = 39 => parameter("m2_q2", Real, "M2 input direction q, elevon component (design coordinates)").initial(Exact);
    COMMAND_OMEGA = 41 => parameter("command_omega", Real, "bandwidth omega of the command filter P(s) = omega^2/(s + omega)^2, eq. 33 (critically damped)").unit("rad/s").range(OMEGA_RANGE_RAD_S.0, OMEGA_RANGE_RAD_S.1).initial(Exact);
    POLE_1_RE = 60 => pole_re("pole_1_re");
    POLE_2_RE = 61 => pole_re("pole_2_re");
    POLE_3_RE = 62 => pole_re("pole_3_re");
    POLE_4_RE = 63 => pole_re("pole_4_re");
    POLE_5_RE = 64 => pole_re("pole_5_re");
    POLE_6_RE = 65 => pole_re("pole_6_re");
    POLE_7_RE = 66 => pole_re("pole_7_re");
    POLE_8_RE = 67 => pole_re("pole_8_re");
    POLE_9_RE = 68 => pole_re("pole_9_re");
    POLE_1_IM = 70 => pole_im("pole_1_im");
    POLE_2_IM = 71 => pole_im("pole_2_im");
    POLE_3_IM = 72 => pole_im("pole_3_im");
    POLE_4_IM = 73 => pole_im("pole_4_im");
    POLE_5_IM = 74 => pole_im("pole_5_im");
    POLE_6_IM = 75 => pole_im("pole_6_im");
    POLE_7_IM = 76 => pole_im("pole_7_im");
    POLE_8_IM = 77 => pole_im("pole_8_im");
    POLE_9_IM = 78 => pole_im("pole_9_im");
    V_TRIM = 50 => trim(state::V, parameter("V_trim", Real, "trim airspeed V0 (deviations are taken from it)").unit("m/s"));
    GAMMA_TRIM = 51 => trim(state::GAMMA, parameter("gamma_trim", Real, "trim flight-path angle").angle());
    H_TRIM = 52 => trim(state::H, parameter("h_trim", Real, "trim altitude h0").unit("m"));
    ALPHA_TRIM = 53 => trim(state::ALPHA, parameter("alpha_trim", Real, "trim rigid angle of attack").angle());
    Q_TRIM = 54 => trim(state::Q, parameter("q_trim", Real, "trim pitch rate").unit("rad/s").display_unit("deg/s"));
    THROTTLE_TRIM = 55 => parameter("throttle_trim", Real, "trim throttle u0").range(THROTTLE_RANGE.0, THROTTLE_RANGE.1).initial(Exact);
    ELEVON_TRIM = 56 => parameter("elevon_trim", Real, "trim rigid elevon u0").angle().range(ELEVON_RANGE_RAD.0, ELEVON_RANGE_RAD.1).initial(Exact);
    A0_11 = 100 => entry(0);
    A0_12 = 101 => entry(1);
    A0_13 = 102 => entry(2);
    A0_14 = 103 => entry(3);
    A0_15 = 104 => entry(4);
    A0_21 = 105 => entry(5);
    A0_22 = 106 => entry(6);
    A0_23 = 107 => entry(7);
    A0_24 = 108 => entry(8);
    A0_25 = 109 => entry(9);
    A0_31 = 110 => entry(10);
    A0_32 = 111 => entry(11);
    A0_33 = 112 => entry(12);
    A0_34 = 113 => entry(13);
    A0_35 = 114 => entry(14);
    A0_41 = 115 => entry(15);
    A0_42 = 116 => entry(16);
    A0_43 = 117 => entry(17);
    A0_44 = 118 => entry(18);
    A0_45 = 119 => entry(19);
    A0_51 = 120 => entry(20);
    A0_52 = 121 => entry(21);
    A0_53 = 122 => entry(22);
    A0_54 = 123 => entry(23);
    A0_55 = 124 => entry(24);
    B0_11 = 200 => entry(25);
    B0_12 = 201 => entry(26);
    B0_21 = 202 => entry(27);
    B0_22 = 203 => entry(28);
    B0_31 = 204 => entry(29);
    B0_32 = 205 => entry(30);
    B0_41 = 206 => entry(31);
    B0_42 = 207 => entry(32);
    B0_51 = 208 => entry(33);
    B0_52 = 209 => entry(34);
    A_HAT_11 = 300 => estimate!("A_hat_11", 0);
    A_HAT_12 = 301 => estimate!("A_hat_12", 1);
    A_HAT_13 = 302 => estimate!("A_hat_13", 2);
    A_HAT_14 = 303 => estimate!("A_hat_14", 3);
    A_HAT_15 = 304 => estimate!("A_hat_15", 4);
    A_HAT_21 = 305 => estimate!("A_hat_21", 5);
    A_HAT_22 = 306 => estimate!("A_hat_22", 6);
    A_HAT_23 = 307 => estimate!("A_hat_23", 7);
    A_HAT_24 = 308 => estimate!("A_hat_24", 8);
    A_HAT_25 = 309 => estimate!("A_hat_25", 9);
    A_HAT_31 = 310 => estimate!("A_hat_31", 10);
    A_HAT_32 = 311 => estimate!("A_hat_32", 11);
    A_HAT_33 = 312 => estimate!("A_hat_33", 12);
    A_HAT_34 = 313 => estimate!("A_hat_34", 13);
    A_HAT_35 = 314 => estimate!("A_hat_35", 14);
    A_HAT_41 = 315 => estimate!("A_hat_41", 15);
    A_HAT_42 = 316 => estimate!("A_hat_42", 16);
    A_HAT_43 = 317 => estimate!("A_hat_43", 17);
    A_HAT_44 = 318 => estimate!("A_hat_44", 18);
    A_HAT_45 = 319 => estimate!("A_hat_45", 19);
    A_HAT_51 = 320 => estimate!("A_hat_51", 20);
    A_HAT_52 = 321 => estimate!("A_hat_52", 21);
    A_HAT_53 = 322 => estimate!("A_hat_53", 22);
    A_HAT_54 = 323 => estimate!("A_hat_54", 23);
    A_HAT_55 = 324 => estimate!("A_hat_55", 24);
    B_HAT_11 = 400 => estimate!("B_hat_11", 25);
    B_HAT_12 = 401 => estimate!("B_hat_12", 26);
    B_HAT_21 = 402 => estimate!("B_hat_21", 27);
    B_HAT_22 = 403 => estimate!("B_hat_22", 28);
    B_HAT_31 = 404 => estimate!("B_hat_31", 29);
    B_HAT_32 = 405 => estimate!("B_hat_32", 30);
    B_HAT_41 = 406 => estimate!("B_hat_41", 31);
    B_HAT_42 = 407 => estimate!("B_hat_42", 32);
    B_HAT_51 = 408 => estimate!("B_hat_51", 33);
    B_HAT_52 = 409 => estimate!("B_hat_52", 34);
}

static INFO: ModelInfo = ModelInfo {
    model_name: "AdaptivePIF",
    model_identifier: "AdaptivePIF",
    guid: Guid::derived(),
    description:
        "Adaptive PIF velocity/altitude tracker with robust pole assignment (Yan, eqs. 5-33)",
    variables: VARIABLES,
    default_experiment: Some((0.0, 400.0, 0.01)),
};

/// The controller FMU: parameters until initialisation, then an [`AdaptivePif`].
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Controller {
    settings: Settings,
    /// Latest inputs [V, γ, h, α_r, q] (SI).
    measured: State,
    /// Latest raw command [V_ref, h_ref].
    reference: Vector2<f64>,
    running: Option<AdaptivePif>,
}

impl Controller {
    /// [V*, h*] at the time reached: the trim values until the first step.
    fn filtered_command(&self) -> Vector2<f64> {
        match &self.running {
            Some(c) => c.filtered_command(),
            None => Vector2::new(
                self.settings.initial.x0[state::V],
                self.settings.initial.x0[state::H],
            ),
        }
    }

    fn command(&self) -> Vector2<f64> {
        self.running
            .as_ref()
            .map_or(self.settings.initial.u0, AdaptivePif::command)
    }
}

fn real(v: Value) -> Result<f64, ModelError> {
    match v {
        Value::Real(x) => Ok(x),
        other => Err(ModelError::new(format!("expected a Real, got {other:?}"))),
    }
}

fn count(n: u32) -> Value {
    Value::Integer(i32::try_from(n).unwrap_or(i32::MAX))
}

impl Model for Controller {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn instantiate() -> Result<Self, ModelError> {
        let initial = initial_model().map_err(|e| ModelError::new(e.to_string()))?;
        let settings = Settings::new(initial);
        Ok(Controller {
            measured: initial.x0,
            reference: Vector2::new(initial.x0[state::V], initial.x0[state::H]),
            settings,
            running: None,
        })
    }

    /// The initial design from the settings as set; the previous one, if any, is dropped
    /// first, so every run starts from scratch (it may run again in Initialization Mode).
    fn compute_initial_values(&mut self) -> Result<(), ModelError> {
        self.running = None;
        let c = AdaptivePif::new(self.settings)
            .map_err(|e| ModelError::new(format!("initial design failed: {e}")))?;
        self.running = Some(c);
        Ok(())
    }

    fn get(&self, vr: ValueRef) -> Result<Value, ModelError> {
        let s = &self.settings;
        let m = &s.initial;
        if let Some(ij) = matrix_index(vr, A0_11, A0_55, N_RIGID) {
            return Ok(Value::Real(m.a0[ij]));
        }
        if let Some(ij) = matrix_index(vr, B0_11, B0_52, N_INPUT) {
            return Ok(Value::Real(m.b0[ij]));
        }
        let theta = |i, j| match &self.running {
            Some(c) => c.theta()[(i, j)],
            None => m.theta()[(i, j)],
        };
        if let Some((i, j)) = matrix_index(vr, A_HAT_11, A_HAT_55, N_RIGID) {
            return Ok(Value::Real(theta(i, j)));
        }
        if let Some((i, j)) = matrix_index(vr, B_HAT_11, B_HAT_52, N_INPUT) {
            return Ok(Value::Real(theta(i, N_RIGID + j)));
        }
        let design = self.running.as_ref().map(AdaptivePif::design);
        Ok(match vr {
            V..=Q => Value::Real(self.measured[(vr - V) as usize]),
            V_REF => Value::Real(self.reference[0]),
            H_REF => Value::Real(self.reference[1]),
            THROTTLE_CMD => Value::Real(self.command()[0]),
            ELEVON_CMD => Value::Real(self.command()[1]),
            V_STAR => Value::Real(self.filtered_command()[0]),
            H_STAR => Value::Real(self.filtered_command()[1]),
            V_ERR => Value::Real(self.measured[state::V] - self.filtered_command()[0]),
            H_ERR => Value::Real(self.measured[state::H] - self.filtered_command()[1]),
            KAPPA_X => Value::Real(design.map_or(0.0, |d| d.kappa)),
            EQ25_BOUND => Value::Real(design.map_or(0.0, |d| d.eq25_bound)),
            DESIGNS => count(self.running.as_ref().map_or(0, AdaptivePif::designs)),
            DESIGNS_REJECTED => count(
                self.running
                    .as_ref()
                    .map_or(0, AdaptivePif::designs_rejected),
            ),
            DESIGNS_SKIPPED => count(
                self.running
                    .as_ref()
                    .map_or(0, AdaptivePif::designs_skipped),
            ),
            THETA_DRIFT => Value::Real(self.running.as_ref().map_or(0.0, AdaptivePif::theta_drift)),
            SATURATED => Value::Boolean(self.running.as_ref().is_some_and(AdaptivePif::saturated)),
            METHOD => Value::Integer(s.method.code()),
            ADAPT => Value::Boolean(s.adapt),
            ALPHA_ID => Value::Real(s.identifier.alpha),
            C_ID => Value::Real(s.identifier.c),
            LAMBDA_ID => Value::Real(s.identifier.lambda_per_s),
            REDESIGN_EVERY => count(s.redesign_every),
            REDESIGN_TOLERANCE => Value::Real(s.redesign_tolerance),
            SCALED_REGRESSOR => Value::Boolean(s.identifier.scaled_regressor),
            M2_K0 => Value::Real(s.rank_one.k0),
            M2_Q1 => Value::Real(s.rank_one.q[0]),
            M2_Q2 => Value::Real(s.rank_one.q[1]),
            COMMAND_OMEGA => Value::Real(s.command_omega_rad_s),
            POLE_1_RE..=POLE_9_RE => Value::Real(s.poles[(vr - POLE_1_RE) as usize].re),
            POLE_1_IM..=POLE_9_IM => Value::Real(s.poles[(vr - POLE_1_IM) as usize].im),
            V_TRIM..=Q_TRIM => Value::Real(m.x0[(vr - V_TRIM) as usize]),
            THROTTLE_TRIM => Value::Real(m.u0[0]),
            ELEVON_TRIM => Value::Real(m.u0[1]),
            _ => {
                return Err(ModelError::new(format!(
                    "no variable with value reference {vr}"
                )))
            }
        })
    }

    fn set(&mut self, vr: ValueRef, value: Value) -> Result<(), ModelError> {
        let s = &mut self.settings;
        if let Some(ij) = matrix_index(vr, A0_11, A0_55, N_RIGID) {
            s.initial.a0[ij] = real(value)?;
            return Ok(());
        }
        if let Some(ij) = matrix_index(vr, B0_11, B0_52, N_INPUT) {
            s.initial.b0[ij] = real(value)?;
            return Ok(());
        }
        match (vr, value) {
            (V..=Q, Value::Real(x)) => self.measured[(vr - V) as usize] = x,
            (V_REF, Value::Real(x)) => self.reference[0] = x,
            (H_REF, Value::Real(x)) => self.reference[1] = x,
            (METHOD, Value::Integer(code)) => {
                s.method = Method::from_code(code).ok_or_else(|| {
                    ModelError::new(format!("method must be 1, 2 or 3, got {code}"))
                })?
            }
            (ADAPT, Value::Boolean(b)) => s.adapt = b,
            (ALPHA_ID, Value::Real(x)) => s.identifier.alpha = x,
            (C_ID, Value::Real(x)) => s.identifier.c = x,
            (LAMBDA_ID, Value::Real(x)) => s.identifier.lambda_per_s = x,
            (REDESIGN_EVERY, Value::Integer(n)) => {
                s.redesign_every = u32::try_from(n).ok().filter(|n| *n >= 1).ok_or_else(|| {
                    ModelError::new(format!("redesign_every must be ≥ 1, got {n}"))
                })?
            }
            (REDESIGN_TOLERANCE, Value::Real(x)) => s.redesign_tolerance = x,
            (SCALED_REGRESSOR, Value::Boolean(b)) => s.identifier.scaled_regressor = b,
            (M2_K0, Value::Real(x)) => s.rank_one.k0 = x,
            (M2_Q1, Value::Real(x)) => s.rank_one.q[0] = x,
            (M2_Q2, Value::Real(x)) => s.rank_one.q[1] = x,
            (COMMAND_OMEGA, Value::Real(x)) => s.command_omega_rad_s = x,
            (POLE_1_RE..=POLE_9_RE, Value::Real(x)) => s.poles[(vr - POLE_1_RE) as usize].re = x,
            (POLE_1_IM..=POLE_9_IM, Value::Real(x)) => s.poles[(vr - POLE_1_IM) as usize].im = x,
            (V_TRIM..=Q_TRIM, Value::Real(x)) => s.initial.x0[(vr - V_TRIM) as usize] = x,
            (THROTTLE_TRIM, Value::Real(x)) => s.initial.u0[0] = x,
            (ELEVON_TRIM, Value::Real(x)) => s.initial.u0[1] = x,
            _ => {
                return Err(ModelError::new(format!(
                    "cannot set value reference {vr} to {value:?}"
                )))
            }
        }
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<StepOutcome, ModelError> {
        let (x, r) = (self.measured, self.reference);
        let c = self
            .running
            .as_mut()
            .ok_or_else(|| ModelError::new("the controller is not initialised"))?;
        match c.step(&x, &r, h) {
            Ok(StepReport::Done) => Ok(StepOutcome::Ok),
            Ok(StepReport::HeldCommand(why)) => {
                Ok(StepOutcome::Warning(format!("{why}: command held")))
            }
            Ok(StepReport::DesignRejected(why)) => Ok(StepOutcome::Warning(why)),
            Ok(StepReport::StillHeld) => Ok(StepOutcome::Ok),
            Err(e) => Err(ModelError::new(e.to_string())),
        }
    }

    fn check_restored(&self) -> Result<(), ModelError> {
        match &self.running {
            Some(c) => c.check_restored().map_err(ModelError::new),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::{step_response_at, unit_step_response};
    use crate::coordinates::{rescale, REGRESSOR_SCALE, STATE_SCALE};
    use crate::design::{augmented, design, RankOneSettings, Start, PAPER_POLES, POLE_TOLERANCE};
    use crate::identify::{Identifier, IdentifierSettings};
    use crate::Theta;
    use fmi2_export::machine::Status;
    use fmi2_export::slave::{Outcome, Slave};
    use fmi2_export::{Causality, VarType};
    use ghv_plant::fmu as plant;
    use nalgebra::DMatrix;
    use num_complex::Complex64;
    use pole_placement::{eigenvalues, max_pole_error};

    fn started() -> Controller {
        let mut c = Controller::instantiate().unwrap();
        c.compute_initial_values().unwrap();
        c
    }

    fn get_real(c: &Controller, vr: ValueRef) -> f64 {
        match c.get(vr).unwrap() {
            Value::Real(x) => x,
            other => panic!("vr {vr}: {other:?}"),
        }
    }

    /// The layout the envelope's magic digit names (`fmi2-export/src/envelope.rs`): postcard
    /// writes no field names, so a changed serialized struct shows as another length here.
    /// Then raise the digit, and record the new length.
    #[test]
    fn serialized_state_has_the_layout_its_magic_names() {
        let bytes = fmi2_export::envelope::seal("", &started()).unwrap();
        assert_eq!((&bytes[..8], bytes.len()), (&b"GHVFMUS8"[..], 3724));
    }

    #[test]
    fn variable_table_and_start_values_are_valid() {
        assert_eq!(fmi2_export::testing::check_table(VARIABLES), Ok(()));
        assert_eq!(
            fmi2_export::testing::check_start_values::<Controller>(),
            Ok(())
        );
    }

    #[test]
    fn every_variable_can_be_read_with_its_declared_type() {
        for c in [Controller::instantiate().unwrap(), started()] {
            for v in VARIABLES {
                let value = c.get(v.vr).unwrap();
                let ty = match value {
                    Value::Real(_) => VarType::Real,
                    Value::Integer(_) => VarType::Integer,
                    Value::Boolean(_) => VarType::Boolean,
                };
                assert_eq!(ty, v.ty, "{}", v.name);
            }
        }
    }

    /// The matrix entries are named A0_ij / B0_ij (1-based) and read the matching entry.
    #[test]
    fn model_entries_map_to_their_matrix_positions() {
        let c = Controller::instantiate().unwrap();
        let m = initial_model().unwrap();
        let mut seen = 0;
        for v in VARIABLES {
            let (matrix, rest) = match v.name.split_at_checked(3) {
                Some(("A0_", rest)) => (m.a0.as_slice(), rest),
                Some(("B0_", rest)) => (m.b0.as_slice(), rest),
                _ => continue,
            };
            let digits: Vec<usize> = rest
                .chars()
                .map(|ch| ch.to_digit(10).unwrap() as usize)
                .collect();
            let (i, j) = (digits[0] - 1, digits[1] - 1);
            // Both matrices have five rows; as_slice is column-major.
            assert_eq!(get_real(&c, v.vr), matrix[i + 5 * j], "{}", v.name);
            seen += 1;
        }
        assert_eq!(seen, 35);
    }

    /// Steps `c` through `n` steps of a measurement wandering around the trim, so that the
    /// identifier has something to learn from.
    fn wander(c: &mut Controller, n: usize) {
        let m = initial_model().unwrap();
        for k in 0..n {
            let t = 0.01 * k as f64;
            c.set(V, Value::Real(m.x0[0] + 2.0 * (3.0 * t).sin()))
                .unwrap();
            c.set(ALPHA, Value::Real(m.x0[3] + 1e-3 * (7.0 * t).cos()))
                .unwrap();
            c.do_step(t, 0.01).unwrap();
        }
    }

    /// A_hat_ij / B_hat_ij read Θ̂ (row i, column j of Â, or of B̂ after Â's five columns):
    /// A0 / B0 before the first step, the identifier's estimate after it; `theta_drift` is
    /// the estimate's move in design coordinates.
    #[test]
    fn the_identified_model_is_readable_entry_by_entry() {
        let mut c = started();
        let hats: Vec<_> = VARIABLES
            .iter()
            .filter(|v| v.name.contains("_hat_"))
            .collect();
        assert_eq!(hats.len(), 35);
        let index = |name: &str| {
            let d: Vec<usize> = name[6..]
                .chars()
                .map(|ch| ch.to_digit(10).unwrap() as usize - 1)
                .collect();
            let column = if name.starts_with('B') {
                5 + d[1]
            } else {
                d[1]
            };
            (d[0], column)
        };
        let theta0 = initial_model().unwrap().theta();
        for v in &hats {
            assert_eq!(v.causality, fmi2_export::Causality::Local, "{}", v.name);
            // Named, described and in the unit of the entry it starts from.
            let start = v.name.replace("_hat_", "0_");
            let entry = RIGID_ENTRIES.iter().find(|e| e.name == start).unwrap();
            assert_eq!(v.unit, entry.unit, "{}", v.name);
            let from = format!(
                "{} (eq. 32) at the time reached; starts at {start}",
                entry.derivative
            );
            assert!(
                v.description.ends_with(&from),
                "{}: {}",
                v.name,
                v.description
            );
            assert_eq!(get_real(&c, v.vr), theta0[index(v.name)], "{}", v.name);
        }
        assert_eq!(get_real(&c, THETA_DRIFT), 0.0);
        wander(&mut c, 100);
        let running = c.running.as_ref().unwrap();
        let theta = *running.theta();
        assert_ne!(theta, theta0);
        for v in &hats {
            assert_eq!(get_real(&c, v.vr), theta[index(v.name)], "{}", v.name);
        }
        let drift = get_real(&c, THETA_DRIFT);
        assert!(drift > 0.0 && drift.is_finite(), "{drift}");
        assert_eq!(drift, running.theta_drift());
        // Without adaptation Θ̂ stays Θ0.
        let mut fixed = Controller::instantiate().unwrap();
        fixed.set(ADAPT, Value::Boolean(false)).unwrap();
        fixed.compute_initial_values().unwrap();
        wander(&mut fixed, 100);
        assert_eq!(get_real(&fixed, THETA_DRIFT), 0.0);
        assert_eq!(get_real(&fixed, A_HAT_14), theta0[(0, 3)]);
    }

    /// The identified model is the controller's own: no state lets a master set it.
    #[test]
    fn the_identified_model_cannot_be_set() {
        let mut s = Slave::<Controller>::new().unwrap();
        let refused = |s: &mut Slave<Controller>| {
            let o = s.set(&[A_HAT_12], [Value::Real(1.0)], Some(VarType::Real));
            assert_eq!(o.status, Status::Error);
            assert!(o.reason.unwrap().contains("A_hat_12"));
            let o = s.set(&[THETA_DRIFT], [Value::Real(0.0)], Some(VarType::Real));
            assert_eq!(o.status, Status::Error);
        };
        refused(&mut s);
        assert_eq!(s.setup_experiment(0.0, None), Outcome::OK);
        assert_eq!(s.enter_initialization(), Outcome::OK);
        refused(&mut s);
        assert_eq!(s.exit_initialization(), Outcome::OK);
        refused(&mut s);
        let theta0 = initial_model().unwrap().theta();
        assert_eq!(
            slave_get(&mut s, A_HAT_12, VarType::Real),
            Value::Real(theta0[(0, 1)])
        );
    }

    #[test]
    fn start_values_are_the_trim_and_the_outputs_show_the_trim_commands() {
        let c = started();
        let m = initial_model().unwrap();
        for (vr, x) in [
            (V, m.x0[0]),
            (H, m.x0[2]),
            (V_REF, m.x0[0]),
            (H_REF, m.x0[2]),
        ] {
            assert_eq!(get_real(&c, vr), x);
        }
        assert_eq!(get_real(&c, THROTTLE_CMD), m.u0[0]);
        assert_eq!(get_real(&c, ELEVON_CMD), m.u0[1]);
        assert_eq!(get_real(&c, V_ERR), 0.0);
        assert!(get_real(&c, KAPPA_X) > 1.0);
        assert_eq!(c.get(DESIGNS).unwrap(), Value::Integer(1));
    }

    #[test]
    fn after_a_step_outputs_belong_to_the_time_reached() {
        let mut c = started();
        let v0 = get_real(&c, V);
        c.set(V_REF, Value::Real(v0 + 300.0)).unwrap();
        assert_eq!(get_real(&c, V_STAR), v0);
        for k in 1..=3 {
            assert_eq!(
                c.do_step(0.01 * (k - 1) as f64, 0.01).unwrap(),
                StepOutcome::Ok
            );
            let expected = v0 + 300.0 * unit_step_response(0.01 * k as f64);
            assert!((get_real(&c, V_STAR) - expected).abs() < 1e-9);
            assert!((get_real(&c, V_ERR) - (v0 - expected)).abs() < 1e-9);
        }
    }

    #[test]
    fn absurd_measurement_is_a_warning_and_holds_the_command() {
        let mut c = started();
        c.set(H_REF, Value::Real(get_real(&c, H) + 3660.0)).unwrap();
        for k in 0..10 {
            c.do_step(0.01 * k as f64, 0.01).unwrap();
        }
        let held = (get_real(&c, THROTTLE_CMD), get_real(&c, ELEVON_CMD));
        c.set(V, Value::Real(-5.0)).unwrap();
        match c.do_step(0.1, 0.01).unwrap() {
            StepOutcome::Warning(why) => assert!(why.contains("V = -5"), "{why}"),
            other => panic!("{other:?}"),
        }
        assert_eq!((get_real(&c, THROTTLE_CMD), get_real(&c, ELEVON_CMD)), held);
    }

    #[test]
    fn a_rejected_redesign_is_a_warning_and_keeps_the_commands_at_trim() {
        let mut c = started();
        c.do_step(0.0, 0.01).unwrap();
        crate::controller::tests::lose_the_throttle(c.running.as_mut().unwrap());
        match c.do_step(0.01, 0.01).unwrap() {
            StepOutcome::Warning(why) => {
                assert!(why.contains("rejected, gain and G kept"), "{why}")
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(c.get(DESIGNS_REJECTED).unwrap(), Value::Integer(1));
        let m = initial_model().unwrap();
        assert_eq!(get_real(&c, THROTTLE_CMD), m.u0[0]);
        assert_eq!(get_real(&c, ELEVON_CMD), m.u0[1]);
    }

    #[test]
    fn parameters_reach_the_controller() {
        let mut c = Controller::instantiate().unwrap();
        c.set(METHOD, Value::Integer(3)).unwrap();
        c.set(ADAPT, Value::Boolean(false)).unwrap();
        c.set(REDESIGN_EVERY, Value::Integer(4)).unwrap();
        c.set(REDESIGN_TOLERANCE, Value::Real(1e-3)).unwrap();
        assert!(c.set(METHOD, Value::Integer(4)).is_err());
        assert!(c.set(REDESIGN_EVERY, Value::Integer(0)).is_err());
        assert!(c.set(V, Value::Integer(1)).is_err());
        c.compute_initial_values().unwrap();
        let s = c.running.as_ref().unwrap().settings();
        assert_eq!(
            (s.method, s.adapt, s.redesign_every, s.redesign_tolerance),
            (Method::Unoptimised, false, 4, 1e-3)
        );
        // M2b's κ₂ is larger than the default M1's.
        assert!(get_real(&c, KAPPA_X) > get_real(&started(), KAPPA_X));
    }

    /// Other poles, given in another order than section VII's and with the pair elsewhere,
    /// are the ones placed: eig(A_e − B_e K) of the SI augmented system (eq. 16) for the
    /// initial gain, computed here, match them and not the paper's; eq. (25)'s bound takes the
    /// new slowest pole. `command_omega` reaches the filter: V* follows the critically damped
    /// response at that bandwidth.
    #[test]
    fn poles_and_the_command_bandwidth_are_parameters() {
        let requested = [
            (-6.0, 0.0),
            (-0.2, 0.0),
            (-1.5, 1.5),
            (-0.6, 0.0),
            (-1.5, -1.5),
            (-2.5, 0.0),
            (-3.5, 0.0),
            (-4.5, 0.0),
            (-1.2, 0.0),
        ];
        let mut c = Controller::instantiate().unwrap();
        for (k, (re, im)) in requested.iter().enumerate() {
            c.set(POLE_1_RE + k as ValueRef, Value::Real(*re)).unwrap();
            c.set(POLE_1_IM + k as ValueRef, Value::Real(*im)).unwrap();
        }
        c.set(COMMAND_OMEGA, Value::Real(0.2)).unwrap();
        c.compute_initial_values().unwrap();
        let m = initial_model().unwrap();
        let (a_e, b_e) = augmented(&m.a0, &m.b0);
        let closed = a_e - b_e * c.running.as_ref().unwrap().design().k;
        let poles = eigenvalues(&DMatrix::from_column_slice(9, 9, closed.as_slice())).unwrap();
        let wanted: Vec<Complex64> = requested
            .iter()
            .map(|(re, im)| Complex64::new(*re, *im))
            .collect();
        let error = max_pole_error(&poles, &wanted);
        assert!(error <= 1e-6, "pole error {error:e}: {poles:?}");
        assert!(max_pole_error(&poles, &PAPER_POLES) > 0.1);
        let bound = get_real(&c, EQ25_BOUND) * get_real(&c, KAPPA_X);
        assert!((bound - 0.2).abs() < 1e-12, "min Re(-lambda) {bound}");

        let v0 = get_real(&c, V);
        c.set(V_REF, Value::Real(v0 + 300.0)).unwrap();
        for k in 1..=500 {
            c.do_step(0.01 * (k - 1) as f64, 0.01).unwrap();
            let want = v0 + 300.0 * step_response_at(0.2, 0.01 * k as f64);
            let got = get_real(&c, V_STAR);
            assert!((got - want).abs() < 1e-9, "k {k}: V* {got} against {want}");
        }
    }

    /// A complex pole without its conjugate, or a pole requested more often than there are
    /// inputs, cannot be placed: initialisation fails and names why. An unstable pole is
    /// refused when set (the parameter's bound) and by the controller itself.
    #[test]
    fn poles_that_cannot_be_placed_fail_initialisation_clearly() {
        for (set, why) in [
            (&[(POLE_6_IM, 2.0)][..], "conjugate pairs"),
            (
                &[(POLE_2_RE, -0.1), (POLE_3_RE, -0.1)][..],
                "more than rank(B)",
            ),
        ] {
            let mut c = Controller::instantiate().unwrap();
            for (vr, x) in set {
                c.set(*vr, Value::Real(*x)).unwrap();
            }
            let e = c.compute_initial_values().unwrap_err();
            assert!(
                e.0.contains("initial design failed") && e.0.contains(why),
                "{e}"
            );
        }
        let mut s = Slave::<Controller>::new().unwrap();
        let o = s.set(&[POLE_1_RE], [Value::Real(0.1)], Some(VarType::Real));
        assert_eq!(o.status, Status::Discard);
        assert!(o.reason.unwrap().contains("pole_1_re"));
        let mut settings = Settings::new(initial_model().unwrap());
        for re in [0.0, f64::NAN, f64::NEG_INFINITY] {
            settings.poles[0].re = re;
            let e = AdaptivePif::new(settings).unwrap_err().to_string();
            assert!(e.contains("not a finite stable pole"), "{e}");
        }
    }

    #[test]
    fn an_undesignable_initial_model_fails_initialisation_clearly() {
        let mut c = Controller::instantiate().unwrap();
        for vr in B0_11..=B0_52 {
            c.set(vr, Value::Real(0.0)).unwrap();
        }
        let e = c.compute_initial_values().unwrap_err();
        assert!(e.0.contains("initial design failed"), "{e}");
        assert!(c.do_step(0.0, 0.01).is_err());
    }

    fn slave_get(s: &mut Slave<Controller>, vr: ValueRef, ty: VarType) -> Value {
        let mut x = Value::Boolean(false);
        s.get(&[vr], Some(ty), |_, v| {
            x = v;
            Ok(())
        })
        .unwrap();
        x
    }

    /// FMI 2.0 §4.2.4: the design figures are readable in Initialization Mode and follow the
    /// parameters set there.
    #[test]
    fn initialization_mode_reads_the_design_of_the_settings() {
        let mut s = Slave::<Controller>::new().unwrap();
        assert_eq!(s.setup_experiment(0.0, None), Outcome::OK);
        assert_eq!(s.enter_initialization(), Outcome::OK);
        let kappa = slave_get(&mut s, KAPPA_X, VarType::Real);
        assert_eq!(kappa, Value::Real(get_real(&started(), KAPPA_X)));
        assert_eq!(
            slave_get(&mut s, DESIGNS, VarType::Integer),
            Value::Integer(1)
        );
        let bound = slave_get(&mut s, EQ25_BOUND, VarType::Real);
        assert!(matches!(bound, Value::Real(b) if b > 0.0), "{bound:?}");
        assert_eq!(
            s.set(&[METHOD], [Value::Integer(3)], Some(VarType::Integer)),
            Outcome::OK
        );
        let mut m2b = Controller::instantiate().unwrap();
        m2b.set(METHOD, Value::Integer(3)).unwrap();
        m2b.compute_initial_values().unwrap();
        let expected = Value::Real(get_real(&m2b, KAPPA_X));
        assert_eq!(slave_get(&mut s, KAPPA_X, VarType::Real), expected);
        assert_ne!(expected, kappa);
        assert_eq!(s.exit_initialization(), Outcome::OK);
        assert_eq!(slave_get(&mut s, KAPPA_X, VarType::Real), expected);
    }

    #[test]
    fn declared_dependencies_match_the_controller() {
        let deltas = [
            (V, 1.0),
            (GAMMA, 1e-3),
            (H, 1.0),
            (ALPHA, 1e-3),
            (Q, 1e-3),
            (V_REF, 10.0),
            (H_REF, 10.0),
        ];
        assert_eq!(
            fmi2_export::testing::check_dependencies::<Controller>(0.01, &deltas),
            Ok(())
        );
    }

    /// c > 0, λ > 0 and 0 < α < 2 (eq. 31-32): the boundary is refused at set, not at
    /// initialisation; the XML declares the nearest values inside, FMI 2.0's bounds being
    /// inclusive.
    #[test]
    fn identifier_gains_refuse_their_boundaries_at_set() {
        for (vr, x, range) in [
            (C_ID, 0.0, "(0, inf)"),
            (LAMBDA_ID, 0.0, "(0, inf)"),
            (ALPHA_ID, 0.0, "(0, 2)"),
            (ALPHA_ID, 2.0, "(0, 2)"),
        ] {
            let mut s = Slave::<Controller>::new().unwrap();
            let refused = s.set(&[vr], [Value::Real(x)], Some(VarType::Real));
            assert_eq!(refused.status, Status::Discard, "vr {vr} = {x}");
            let why = refused.reason.unwrap();
            assert!(why.contains(range), "{why}");
        }
        let mut s = Slave::<Controller>::new().unwrap();
        let inside = [Value::Real(1e-3), Value::Real(1.999)];
        assert_eq!(
            s.set(&[C_ID, ALPHA_ID], inside, Some(VarType::Real)),
            Outcome::OK
        );
        let alpha = VARIABLES.iter().find(|v| v.vr == ALPHA_ID).unwrap();
        assert_eq!((alpha.min, alpha.max), (Some(0.0), Some(2.0)));
    }

    /// Every parameter (Real, Integer and Boolean) takes a valid value other than its start
    /// and reads it back: Reals halfway to their upper bound (x + 1 + |x| without one),
    /// Integers one up, Booleans negated. All are set before any is read, so that a setter that
    /// is missing, refused inside the declared range or writing another parameter's slot shows.
    #[test]
    fn every_parameter_round_trips() {
        let mut s = Slave::<Controller>::new().unwrap();
        let parameters: Vec<_> = VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .collect();
        let changed: Vec<Value> = parameters
            .iter()
            .map(|v| {
                let start = slave_get(&mut s, v.vr, v.ty);
                let value = match start {
                    Value::Real(x) => {
                        Value::Real(v.max.map_or(x + 1.0 + x.abs(), |max| (x + max) / 2.0))
                    }
                    Value::Integer(n) => Value::Integer(n + 1),
                    Value::Boolean(b) => Value::Boolean(!b),
                };
                assert_ne!(value, start, "{}", v.name);
                value
            })
            .collect();
        for (v, value) in parameters.iter().zip(&changed) {
            assert_eq!(
                s.set(&[v.vr], [*value], Some(v.ty)),
                Outcome::OK,
                "{}",
                v.name
            );
        }
        for (v, value) in parameters.iter().zip(&changed) {
            assert_eq!(slave_get(&mut s, v.vr, v.ty), *value, "{}", v.name);
        }
        let count = |ty| parameters.iter().filter(|v| v.ty == ty).count();
        // METHOD, REDESIGN_EVERY; ADAPT, SCALED_REGRESSOR; 15 more Reals, the poles' 18 parts
        // and A0, B0.
        assert_eq!(
            (
                count(VarType::Integer),
                count(VarType::Boolean),
                count(VarType::Real)
            ),
            (2, 2, 15 + 18 + 35)
        );
    }

    /// The communication step of [`fly`], s.
    const STEP_S: f64 = 0.01;

    /// `c` flies the plant FMU from its default trim (the controller's x0, u0) for `n` steps,
    /// connected as a master connects them, with h_ref raised by 100 m. Returns the samples
    /// the identifier takes, one a step (controller.rs, `observe`): Δx_k = x_k − x0, the
    /// measurement at t_k, and Δu_k = u_k − u0, the command held over the step, each read at
    /// the controller's face.
    fn fly(c: &mut Controller, n: usize) -> Vec<(State, Vector2<f64>)> {
        let mut p = plant::Plant::instantiate().unwrap();
        p.compute_initial_values().unwrap();
        let x0 = State::from_fn(|i, _| get_real(c, V_TRIM + i as ValueRef));
        let u0 = Vector2::new(get_real(c, THROTTLE_TRIM), get_real(c, ELEVON_TRIM));
        c.set(H_REF, Value::Real(x0[2] + 100.0)).unwrap();
        let measured = [
            plant::VR_V,
            plant::VR_GAMMA,
            plant::VR_H,
            plant::VR_ALPHA,
            plant::VR_Q,
        ];
        (0..n)
            .map(|k| {
                let t = k as f64 * STEP_S;
                let u = Vector2::new(get_real(c, THROTTLE_CMD), get_real(c, ELEVON_CMD));
                p.set(plant::VR_THROTTLE, Value::Real(u[0])).unwrap();
                p.set(plant::VR_ELEVON, Value::Real(u[1])).unwrap();
                for (vr, from) in (V..=Q).zip(measured) {
                    c.set(vr, p.get(from).unwrap()).unwrap();
                }
                let x = State::from_fn(|i, _| get_real(c, V + i as ValueRef));
                assert_eq!(c.do_step(t, STEP_S).unwrap(), StepOutcome::Ok, "step {k}");
                assert_eq!(p.do_step(t, STEP_S).unwrap(), StepOutcome::Ok, "step {k}");
                (x - x0, u - u0)
            })
            .collect()
    }

    /// Θ̂ = [Â B̂] as the locals A_hat_ij, B_hat_ij read it (row-major value references).
    fn theta_hat(c: &Controller) -> Theta {
        Theta::from_fn(|i, j| {
            if j < 5 {
                get_real(c, A_HAT_11 + (5 * i + j) as ValueRef)
            } else {
                get_real(c, B_HAT_11 + (2 * i + j - 5) as ValueRef)
            }
        })
    }

    /// `lambda_id`, `c_id`, `alpha_id` and `scaled_regressor` reach the running identifier:
    /// for each set alone, the Θ̂ read after 50 steps of flight is that of an [`Identifier`]
    /// built directly with those settings (λ of Λ(s) = s + λ, eq. (31); α, c and the regressor
    /// coordinates of eq. (32)) and fed the same samples, to rounding (the samples' Δu is
    /// u − u0 taken back from the command), and far from what the default settings make of
    /// those samples. Distances in design coordinates, where no entry of Θ dominates.
    #[test]
    fn identifier_settings_reach_the_running_identifier() {
        let theta0 = initial_model().unwrap().theta();
        let default = IdentifierSettings::default();
        let distance =
            |a: &Theta, b: &Theta| rescale(&(a - b), &STATE_SCALE, &REGRESSOR_SCALE).norm();
        for (vr, value, settings) in [
            (
                LAMBDA_ID,
                Value::Real(2.0),
                IdentifierSettings {
                    lambda_per_s: 2.0,
                    ..default
                },
            ),
            (
                C_ID,
                Value::Real(0.05),
                IdentifierSettings { c: 0.05, ..default },
            ),
            (
                ALPHA_ID,
                Value::Real(0.05),
                IdentifierSettings {
                    alpha: 0.05,
                    ..default
                },
            ),
            (
                SCALED_REGRESSOR,
                Value::Boolean(false),
                IdentifierSettings {
                    scaled_regressor: false,
                    ..default
                },
            ),
        ] {
            let mut c = Controller::instantiate().unwrap();
            c.set(vr, value).unwrap();
            c.compute_initial_values().unwrap();
            let samples = fly(&mut c, 50);
            let identified = |settings| {
                let mut id = Identifier::new(settings, theta0).unwrap();
                for (dx, du) in &samples {
                    id.observe(dx, du, STEP_S).unwrap();
                }
                *id.theta()
            };
            let theta = theta_hat(&c);
            let moved = distance(&theta, &theta0);
            let off = distance(&theta, &identified(settings));
            let off_default = distance(&theta, &identified(default));
            assert!(moved > 0.0, "vr {vr}: Θ̂ never moved");
            assert!(
                off <= 1e-9 * moved,
                "vr {vr}: {off:e} off the oracle, moved {moved:e}"
            );
            assert!(
                off_default >= 0.1 * moved,
                "vr {vr}: {off_default:e} off the default settings' Θ̂, moved {moved:e}"
            );
        }
    }

    /// `m2_q1`, `m2_q2` and `m2_k0` (controller-spec §4) reach the M2 design (method = 2): with
    /// q = [1, 0], q = [0, 1] or k0 = 0.2 the initial gain is that of the rank-one design made
    /// directly with those settings on (A0, B0), to rounding (only q's direction matters, not
    /// its length, so each of q's components left at its default shows in one of the cases),
    /// it is not the default M2's, and it still places the paper's poles: eig(A_e − B_e K) of
    /// the SI augmented system (eq. 16) within the accepted pole error.
    #[test]
    fn m2_settings_shape_the_rank_one_design() {
        let m = initial_model().unwrap();
        let gain = |set: &[(ValueRef, f64)]| {
            let mut c = Controller::instantiate().unwrap();
            c.set(METHOD, Value::Integer(Method::RankOne.code()))
                .unwrap();
            for (vr, x) in set {
                c.set(*vr, Value::Real(*x)).unwrap();
            }
            c.compute_initial_values().unwrap();
            c.running.unwrap().design().k
        };
        let default = gain(&[]);
        let (a_e, b_e) = augmented(&m.a0, &m.b0);
        for (set, settings) in [
            (
                &[(M2_Q1, 1.0), (M2_Q2, 0.0)][..],
                RankOneSettings {
                    q: [1.0, 0.0],
                    ..RankOneSettings::default()
                },
            ),
            (
                &[(M2_Q1, 0.0), (M2_Q2, 1.0)][..],
                RankOneSettings {
                    q: [0.0, 1.0],
                    ..RankOneSettings::default()
                },
            ),
            (
                &[(M2_K0, 0.2)][..],
                RankOneSettings {
                    k0: 0.2,
                    ..RankOneSettings::default()
                },
            ),
        ] {
            let k = gain(set);
            let direct = design(
                Method::RankOne,
                &m.a0,
                &m.b0,
                &PAPER_POLES,
                &settings,
                Start::Cold,
            )
            .unwrap()
            .k;
            let off = (k - direct).norm() / direct.norm();
            assert!(
                off <= 1e-9,
                "{settings:?}: K {off:e} off the direct design's"
            );
            let change = (k - default).norm() / default.norm();
            assert!(
                change > 0.1,
                "{settings:?}: K moved {change:e} from the default M2's"
            );
            let closed = a_e - b_e * k;
            let poles = eigenvalues(&DMatrix::from_column_slice(9, 9, closed.as_slice())).unwrap();
            let error = max_pole_error(&poles, &PAPER_POLES);
            assert!(
                error <= POLE_TOLERANCE,
                "{settings:?}: pole error {error:e}"
            );
        }
    }

    #[test]
    fn state_survives_serialisation() {
        let mut c = started();
        c.set(H_REF, Value::Real(get_real(&c, H) + 3660.0)).unwrap();
        c.do_step(0.0, 0.01).unwrap();
        let copy: Controller = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        let mut a = c.clone();
        let mut b = copy;
        for k in 1..20 {
            a.do_step(0.01 * k as f64, 0.01).unwrap();
            b.do_step(0.01 * k as f64, 0.01).unwrap();
        }
        for v in VARIABLES {
            assert_eq!(a.get(v.vr).unwrap(), b.get(v.vr).unwrap(), "{}", v.name);
        }
    }
}
