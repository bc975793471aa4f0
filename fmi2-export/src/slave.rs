//! The safe half of the export layer: one Co-Simulation slave as the model plus the export
//! layer's own state (machine state and time), with every FMI function's checks and transitions
//! in plain Rust. `ffi` only turns C pointers into slices and the [`Outcome`] into a status and a
//! log line.

use serde::{Deserialize, Serialize};

use crate::machine::{State, Status};
use crate::model::{Model, StepOutcome, Value, ValueRef, VarType, Variable};
use crate::rules;

/// A call's status and, unless it is `fmi2OK`, the reason for the one log line.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub status: Status,
    pub reason: Option<String>,
}

impl Outcome {
    pub const OK: Outcome = Outcome {
        status: Status::Ok,
        reason: None,
    };

    pub fn new(status: Status, reason: impl Into<String>) -> Outcome {
        Outcome {
            status,
            reason: Some(reason.into()),
        }
    }

    pub fn error(reason: impl Into<String>) -> Outcome {
        Outcome::new(Status::Error, reason)
    }
}

impl<T> From<Result<T, String>> for Outcome {
    fn from(r: Result<T, String>) -> Outcome {
        match r {
            Ok(_) => Outcome::OK,
            Err(why) => Outcome::error(why),
        }
    }
}

/// Relative tolerance for `currentCommunicationPoint` against the slave's time: masters add
/// step sizes in floating point, so exact equality would reject valid steps.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// What `fmi2GetFMUstate` copies and `fmi2SerializeFMUstate` writes: the model and the export
/// layer's state, so restoring a snapshot also restores the time and the machine state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Slave<M> {
    pub model: M,
    pub state: State,
    /// The current communication point in seconds.
    pub time: f64,
    /// (value reference, index in the variable table), sorted: every get and set looks up each
    /// reference, and the table is in declaration order.
    by_vr: Vec<(ValueRef, u16)>,
}

impl<M: Model> Slave<M> {
    /// `fmi2Instantiate` and `fmi2Reset`: the model's start values at time 0.
    pub fn new() -> Result<Slave<M>, String> {
        if let Some(why) = rules::table_violation(M::info().variables) {
            return Err(format!("the variable table is invalid: {why}"));
        }
        let model = M::instantiate().map_err(|e| format!("model instantiation failed: {e}"))?;
        let variables = M::info().variables;
        // `table_violation` has checked the references unique and the table within u16.
        let mut by_vr: Vec<(ValueRef, u16)> = (0..variables.len() as u16)
            .map(|k| (variables[usize::from(k)].vr, k))
            .collect();
        by_vr.sort_unstable();
        Ok(Slave {
            model,
            state: State::Instantiated,
            time: 0.0,
            by_vr,
        })
    }

    fn variable(&self, vr: ValueRef) -> Result<&'static Variable, String> {
        self.by_vr
            .binary_search_by_key(&vr, |&(r, _)| r)
            .map(|at| &M::info().variables[usize::from(self.by_vr[at].1)])
            .map_err(|_| format!("unknown value reference {vr}"))
    }

    fn typed_variable(
        &self,
        vr: ValueRef,
        ty: Option<VarType>,
    ) -> Result<&'static Variable, String> {
        let v = self.variable(vr)?;
        match ty {
            Some(t) if t == v.ty => Ok(v),
            _ => Err(format!(
                "variable {} (vr {vr}) is {:?}, not {}",
                v.name,
                v.ty,
                ty.map_or("String".to_owned(), |t| format!("{t:?}"))
            )),
        }
    }

    /// `fmi2SetupExperiment`: the start time becomes the slave's time.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Outcome {
        if !start.is_finite() {
            return Outcome::error(format!("startTime {start} is not finite"));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Outcome::error(format!("stopTime {stop} is before startTime {start}"));
            }
        }
        self.time = start;
        Outcome::OK
    }

    pub fn enter_initialization(&mut self) -> Outcome {
        self.state = State::InitializationMode;
        Outcome::OK
    }

    pub fn exit_initialization(&mut self) -> Outcome {
        match self.model.exit_initialization() {
            Ok(()) => {
                self.state = State::StepComplete;
                Outcome::OK
            }
            Err(e) => Outcome::error(format!("model initialisation failed: {e}")),
        }
    }

    pub fn terminate(&mut self) -> Outcome {
        self.state = State::Terminated;
        Outcome::OK
    }

    pub fn reset(&mut self) -> Outcome {
        match Slave::new() {
            Ok(fresh) => {
                *self = fresh;
                Outcome::OK
            }
            Err(why) => Outcome::error(why),
        }
    }

    /// `fmi2Get*`: the values of `vrs`, each of type `ty` (`None` for String, which no model
    /// here has, so every String reference is refused), handed to `put` in order: no
    /// allocation.
    pub fn get(
        &self,
        vrs: &[ValueRef],
        ty: Option<VarType>,
        mut put: impl FnMut(usize, Value) -> Result<(), String>,
    ) -> Result<(), String> {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.typed_variable(vr, ty)?;
            let value = self
                .model
                .get(vr)
                .map_err(|e| format!("getting {} (vr {vr}): {e}", v.name))?;
            if value_type(value) != v.ty {
                return Err(format!(
                    "model returned a {:?} for {} (vr {vr}), declared {:?}",
                    value_type(value),
                    v.name,
                    v.ty
                ));
            }
            put(k, value)?;
        }
        Ok(())
    }

    /// `fmi2Set*`: checks every pair first (reference, type, whether the state allows setting
    /// it, finite and within `[min, max]`), so a refused call changes nothing in the export
    /// layer's checks, then hands them to the model in order. `values` yields one value per
    /// reference, twice (C arrays convert on the fly: no allocation).
    pub fn set<I>(&mut self, vrs: &[ValueRef], values: I, ty: Option<VarType>) -> Outcome
    where
        I: IntoIterator<Item = Value>,
        I::IntoIter: Clone,
    {
        let values = values.into_iter();
        for (&vr, value) in vrs.iter().zip(values.clone()) {
            if let Err(why) = self.check_set(vr, value, ty) {
                return Outcome::error(why);
            }
        }
        for (&vr, value) in vrs.iter().zip(values) {
            if let Err(e) = self.model.set(vr, value) {
                return Outcome::error(format!("setting vr {vr}: {e}"));
            }
        }
        Outcome::OK
    }

    fn check_set(&self, vr: ValueRef, value: Value, ty: Option<VarType>) -> Result<(), String> {
        let state = self.state;
        let v = self.typed_variable(vr, ty)?;
        if !rules::settable(v, state) {
            return Err(format!(
                "variable {} (vr {vr}, causality {:?}, variability {:?}) cannot be set in state {:?}",
                v.name, v.causality, v.variability, state
            ));
        }
        let x = match value {
            Value::Real(x) if !x.is_finite() => {
                return Err(format!("value {x} for {} (vr {vr}) is not finite", v.name))
            }
            Value::Real(x) => x,
            Value::Integer(i) => f64::from(i),
            Value::Boolean(_) => return Ok(()),
        };
        let below = v.min.is_some_and(|lo| x < lo);
        let above = v.max.is_some_and(|hi| x > hi);
        if below || above {
            return Err(format!(
                "value {x} for {} (vr {vr}) is outside [{}, {}]",
                v.name,
                v.min.unwrap_or(f64::NEG_INFINITY),
                v.max.unwrap_or(f64::INFINITY)
            ));
        }
        Ok(())
    }

    /// `fmi2DoStep` from `t` over `h`. On success the time becomes `t + h` computed from the
    /// master's `t`, so the master's and the slave's clocks never drift apart.
    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        if !(h.is_finite() && h > 0.0) {
            return Outcome::error(format!(
                "communicationStepSize {h} is not a positive finite number"
            ));
        }
        if !t.is_finite() || (t - self.time).abs() > TIME_TOLERANCE * self.time.abs().max(1.0) {
            return Outcome::error(format!(
                "currentCommunicationPoint {t} does not match the FMU's time {}",
                self.time
            ));
        }
        match self.model.do_step(t, h) {
            Ok(StepOutcome::Ok) => {
                self.time = t + h;
                Outcome::OK
            }
            Ok(StepOutcome::Warning(why)) => {
                self.time = t + h;
                Outcome::new(Status::Warning, why)
            }
            Ok(StepOutcome::Discard(why)) => {
                self.state = State::StepFailed;
                Outcome::new(Status::Discard, why)
            }
            Err(e) => Outcome::error(format!("step from t = {t} s over h = {h} s failed: {e}")),
        }
    }
}

/// The base type of a value.
pub fn value_type(v: Value) -> VarType {
    match v {
        Value::Real(_) => VarType::Real,
        Value::Integer(_) => VarType::Integer,
        Value::Boolean(_) => VarType::Boolean,
    }
}
