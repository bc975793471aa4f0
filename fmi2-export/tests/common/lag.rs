//! The toy model of the export tests: a first-order lag τ ẏ = k u − y, integrated exactly
//! (or by explicit Euler sub-steps), with parameters of every exported base type.

use fmi2_export::{
    Causality, Guid, Initial, Model, ModelError, ModelInfo, StepOutcome, Value, ValueRef, VarType,
    Variability, Variable,
};
use serde::{Deserialize, Serialize};

pub const U: ValueRef = 0;
pub const Y: ValueRef = 1;
pub const TAU: ValueRef = 2;
pub const GAIN: ValueRef = 3;
pub const SUBSTEPS: ValueRef = 4;
pub const EXACT: ValueRef = 5;
pub const RATE: ValueRef = 6;
pub const Y0: ValueRef = 7;
pub const THETA: ValueRef = 8;
pub const TARGET: ValueRef = 9;

/// |u| beyond this makes `do_step` discard the step, beyond `U_END` end the simulation; |y|
/// beyond `Y_WARN` makes it warn; |y0| beyond `Y0_MAX` fails initialisation.
pub const U_DISCARD: f64 = 100.0;
pub const U_END: f64 = 500.0;
pub const Y_WARN: f64 = 10.0;
pub const Y0_MAX: f64 = 1000.0;

pub const VARIABLES: &[Variable] = &[
    Variable {
        min: Some(-1000.0),
        max: Some(1000.0),
        ..Variable::real("u", U, Causality::Input, Variability::Continuous, "Input u")
    },
    Variable {
        depends_on: Some(&[]),
        ..Variable::real(
            "y",
            Y,
            Causality::Output,
            Variability::Continuous,
            "Output y & its <lag>",
        )
    },
    Variable {
        unit: Some("s"),
        min: Some(1e-6),
        ..Variable::real(
            "tau",
            TAU,
            Causality::Parameter,
            Variability::Fixed,
            "Time constant τ",
        )
    },
    Variable::real(
        "k",
        GAIN,
        Causality::Parameter,
        Variability::Tunable,
        "Gain k",
    ),
    Variable {
        ty: VarType::Integer,
        min: Some(1.0),
        max: Some(1000.0),
        ..Variable::real(
            "substeps",
            SUBSTEPS,
            Causality::Parameter,
            Variability::Fixed,
            "Euler sub-steps",
        )
    },
    Variable {
        ty: VarType::Boolean,
        ..Variable::real(
            "exact",
            EXACT,
            Causality::Parameter,
            Variability::Fixed,
            "Exact solution instead of Euler",
        )
    },
    Variable {
        unit: Some("1/s"),
        ..Variable::real(
            "rate",
            RATE,
            Causality::CalculatedParameter,
            Variability::Fixed,
            "1/τ",
        )
    },
    Variable {
        initial: Some(Initial::Exact),
        ..Variable::real(
            "y0",
            Y0,
            Causality::Parameter,
            Variability::Fixed,
            "Initial output",
        )
    },
    Variable {
        unit: Some("rad"),
        display_unit: Some("deg"),
        depends_on: Some(&[]),
        ..Variable::real(
            "theta",
            THETA,
            Causality::Output,
            Variability::Continuous,
            "y as an angle",
        )
    },
    Variable {
        depends_on: Some(&[U]),
        ..Variable::real(
            "target",
            TARGET,
            Causality::Output,
            Variability::Continuous,
            "k u, where y tends to (direct feedthrough of u)",
        )
    },
];

pub static INFO: ModelInfo = ModelInfo {
    model_name: "FirstOrderLag",
    model_identifier: "first_order_lag",
    guid: Guid::derived(),
    description: "First-order lag for the export tests",
    variables: VARIABLES,
    default_experiment: Some((0.0, 10.0, 0.01)),
};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Lag {
    pub u: f64,
    pub y: f64,
    pub tau: f64,
    pub k: f64,
    pub substeps: i32,
    pub exact: bool,
    pub y0: f64,
}

impl Model for Lag {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn instantiate() -> Result<Self, ModelError> {
        Ok(Lag {
            u: 0.5,
            y: 0.0,
            tau: 2.0,
            k: 1.0,
            substeps: 10,
            exact: true,
            y0: 0.25,
        })
    }

    fn compute_initial_values(&mut self) -> Result<(), ModelError> {
        if self.y0.abs() > Y0_MAX {
            return Err(ModelError::new(format!(
                "y0 = {} is beyond {Y0_MAX}",
                self.y0
            )));
        }
        self.y = self.y0;
        Ok(())
    }

    fn get(&self, vr: ValueRef) -> Result<Value, ModelError> {
        Ok(match vr {
            U => Value::Real(self.u),
            Y | THETA => Value::Real(self.y),
            TARGET => Value::Real(self.k * self.u),
            TAU => Value::Real(self.tau),
            GAIN => Value::Real(self.k),
            SUBSTEPS => Value::Integer(self.substeps),
            EXACT => Value::Boolean(self.exact),
            RATE => Value::Real(1.0 / self.tau),
            Y0 => Value::Real(self.y0),
            _ => return Err(ModelError::new(format!("no variable {vr}"))),
        })
    }

    fn set(&mut self, vr: ValueRef, value: Value) -> Result<(), ModelError> {
        match (vr, value) {
            (U, Value::Real(x)) => self.u = x,
            (TAU, Value::Real(x)) => self.tau = x,
            (GAIN, Value::Real(x)) => self.k = x,
            (Y0, Value::Real(x)) => self.y0 = x,
            (SUBSTEPS, Value::Integer(n)) => self.substeps = n,
            (EXACT, Value::Boolean(b)) => self.exact = b,
            _ => return Err(ModelError::new(format!("cannot set {vr} to {value:?}"))),
        }
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<StepOutcome, ModelError> {
        if self.u.abs() > U_END {
            return Ok(StepOutcome::End(format!(
                "input u = {} is past all use",
                self.u
            )));
        }
        if self.u.abs() > U_DISCARD {
            return Ok(StepOutcome::Discard(format!(
                "input u = {} is over 100% of its usable range",
                self.u
            )));
        }
        let euler_ratio = h / f64::from(self.substeps) / self.tau;
        if !self.exact && euler_ratio > 2.0 {
            return Err(ModelError::new(format!(
                "Euler sub-step of {euler_ratio} time constants is unstable"
            )));
        }
        self.y = lag_step(
            self.y,
            self.k * self.u,
            self.tau,
            h,
            self.exact,
            self.substeps,
        );
        if self.y.abs() > Y_WARN {
            return Ok(StepOutcome::Warning(format!(
                "y = {} beyond {Y_WARN}",
                self.y
            )));
        }
        Ok(StepOutcome::Ok)
    }
}

/// One communication step of τ ẏ = target − y from `y` over `h` seconds.
pub fn lag_step(y: f64, target: f64, tau: f64, h: f64, exact: bool, substeps: i32) -> f64 {
    if exact {
        return target + (y - target) * (-h / tau).exp();
    }
    let dt = h / f64::from(substeps);
    (0..substeps).fold(y, |y, _| y + dt * (target - y) / tau)
}
