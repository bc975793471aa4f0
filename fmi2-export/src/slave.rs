//! The safe half of the export layer: one Co-Simulation slave as the model plus the export
//! layer's own state (machine state and time), with every FMI function's checks and transitions
//! in plain Rust. `ffi` only turns C pointers into slices and the [`Outcome`] into a status and a
//! log line.

use serde::{Deserialize, Serialize};

use crate::logging::exact;
use crate::machine::{State, Status};
use crate::model::{Causality, Initial, Model, StepOutcome, Value, ValueRef, VarType, Variable};
use crate::rules;

/// A call's status and, unless it is `fmi2OK`, the reason for the one log line.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub status: Status,
    pub reason: Option<String>,
    /// A discarded step that ends the simulation ([`StepOutcome::End`]).
    pub ends_simulation: bool,
}

impl Outcome {
    pub const OK: Outcome = Outcome {
        status: Status::Ok,
        reason: None,
        ends_simulation: false,
    };

    pub fn new(status: Status, reason: impl Into<String>) -> Outcome {
        Outcome {
            status,
            reason: Some(reason.into()),
            ends_simulation: false,
        }
    }

    /// The status the reason is logged with: the call's own, but a warning for a step that
    /// ends the simulation, whose reason the user must see although a discard's is a debug
    /// message (FMI 2.0 §2.1.3).
    pub fn logged_as(&self) -> Status {
        match self.ends_simulation {
            true => Status::Warning,
            false => self.status,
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

/// Relative tolerance for `currentCommunicationPoint` against the slave's time, and for the end
/// of a step against `stopTime`: masters add step sizes in floating point (FMPy, fmusim) or
/// compute the last point as `t_end` itself (`ghv`), so exact comparisons would reject valid
/// steps. A step may end up to 1e-9·max(|stopTime|, 1 s) past `stopTime`: over 10⁶ steps an
/// accumulating master is off by far less, and no model here changes measurably in that time.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// Whether a time `t` lies past `stop` by more than [`TIME_TOLERANCE`]: the one rule for a
/// step's end and for a restored state's time, so every state a step can reach can be
/// restored. An infinite `stopTime` (`fmi2SetupExperiment` takes one) is never passed.
fn past_stop(t: f64, stop: f64) -> bool {
    let limit = stop + TIME_TOLERANCE * stop.abs().max(1.0);
    // A NaN limit (a NaN stop, or −inf + inf) is passed by every time.
    limit.is_nan() || t > limit
}

/// What `fmi2GetFMUstate` copies and `fmi2SerializeFMUstate` writes: the model and the export
/// layer's state, so restoring a snapshot also restores the time, the stop time, the machine
/// state and whether the initial values are current.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound(serialize = "M: Serialize", deserialize = "M: Model"))]
pub struct Slave<M> {
    pub model: M,
    pub state: State,
    /// The current communication point in seconds.
    pub time: f64,
    /// `stopTime` of `fmi2SetupExperiment` when defined (s): no step may end past it.
    pub stop: Option<f64>,
    /// Whether something was set since the model last computed its initial values (true until
    /// it first has): the next get in Initialization Mode, or the exit, computes them again.
    initial_values_stale: bool,
    /// Why the last step was discarded, said again by a call refused in StepFailed: masters
    /// that step on past a discard (FMPy's `simulate_fmu`, fmi-sim) leave the user with that
    /// refusal, as the discard's own message is logged only with debug logging (FMI 2.0 §2.1.3).
    pub(crate) discarded: Option<String>,
    /// Whether that discard ended the simulation ([`StepOutcome::End`]): `fmi2Terminated`.
    pub(crate) ended: bool,
    /// (value reference, index in the variable table), sorted: every get and set looks up each
    /// reference, and the table is in declaration order. Derived from the table, so never
    /// serialized: a restored state is indexed by the table of the build that reads it.
    #[serde(skip, default = "index_of::<M>")]
    by_vr: Vec<(ValueRef, u16)>,
    /// The saturating inputs ([`Variable::saturates`]) last set beyond their range, with the
    /// bound they were clipped to: the log says when one starts to saturate at a bound, not
    /// at every set while it stays there. Not serialized: a restored state says it again at
    /// its first clipped set.
    #[serde(skip)]
    saturated: Vec<(ValueRef, f64)>,
}

/// Whether `x` is outside the inclusive range the model description declares for `v`
/// ([`rules::declared_bounds`]): the check and the XML are one range, so a subnormal above an
/// excluded 0 is refused as the declared `min` says, not let in to underflow the model.
fn beyond(v: &Variable, x: f64) -> bool {
    let (lo, hi) = rules::declared_bounds(v);
    lo.is_some_and(|lo| x < lo) || hi.is_some_and(|hi| x > hi)
}

/// What a refusal of `x` adds to the range's text: for a value inside the nominal open range
/// but not the declared one (a subnormal beside an excluded 0), the bound it missed.
fn subnormal_note(v: &Variable, x: f64) -> String {
    let (lo, hi) = rules::declared_bounds(v);
    match (lo, hi) {
        (Some(lo), _) if x < lo && v.open.0 && v.min == Some(0.0) && x > 0.0 => {
            format!(": a subnormal, below the declared min {}", exact(lo))
        }
        (_, Some(hi)) if x > hi && v.open.1 && v.max == Some(0.0) && x < 0.0 => {
            format!(": a subnormal, above the declared max {}", exact(hi))
        }
        _ => String::new(),
    }
}

/// Whether a variable's value in Initialization Mode comes from the model's computation of its
/// initial values rather than from what was set.
fn is_computed(v: &Variable) -> bool {
    matches!(
        v.causality,
        Causality::Output | Causality::CalculatedParameter | Causality::Local
    ) || v.initial == Some(Initial::Calculated)
}

/// The sorted index of `M`'s variable table; empty for a table `rules::table_violation`
/// refuses, which `Slave::new` never serves.
fn index_of<M: Model>() -> Vec<(ValueRef, u16)> {
    let variables = M::info().variables;
    let Ok(n) = u16::try_from(variables.len()) else {
        return Vec::new();
    };
    let mut by_vr: Vec<(ValueRef, u16)> =
        (0..n).map(|k| (variables[usize::from(k)].vr, k)).collect();
    by_vr.sort_unstable();
    by_vr
}

impl<M: Model> Slave<M> {
    /// Why a state read back by `fmi2DeSerializeFMUstate` is not one `fmi2GetFMUstate` could
    /// have made, if it is not: its checksum holds for any bytes that were sealed, forged
    /// ones included. A non-finite time would pass every later time check (NaN compares
    /// false) and be returned by `fmi2GetRealStatus`; no state is saved in Fatal.
    pub fn check_restored(&self) -> Result<(), String> {
        if !self.time.is_finite() {
            return Err(format!(
                "serialized FMU state has time {}",
                exact(self.time)
            ));
        }
        if let Some(stop) = self.stop.filter(|&s| past_stop(self.time, s)) {
            return Err(format!(
                "serialized FMU state has stop time {} (time {})",
                exact(stop),
                exact(self.time)
            ));
        }
        if self.state == State::Fatal {
            return Err("serialized FMU state is in state Fatal, where none is saved".to_owned());
        }
        let forged = |why: String| format!("serialized FMU state: {why}");
        self.model
            .check_restored()
            .map_err(|e| forged(e.to_string()))?;
        // Values computed from the others are there from the first step on.
        let computed = matches!(
            self.state,
            State::StepComplete | State::StepFailed | State::Terminated
        );
        for v in M::info().variables {
            let given = matches!(v.causality, Causality::Parameter | Causality::Input);
            if !(given || computed) {
                continue;
            }
            let value = self
                .model
                .get(v.vr)
                .map_err(|e| forged(format!("{} cannot be read: {e}", v.name)))?;
            let x = match value {
                Value::Real(x) => x,
                Value::Integer(i) => f64::from(i),
                Value::Boolean(_) => continue,
            };
            if !x.is_finite() || (given && beyond(v, x)) {
                return Err(forged(format!(
                    "{} = {} is no value it can hold",
                    v.name,
                    exact(x)
                )));
            }
        }
        Ok(())
    }

    /// `fmi2Instantiate` and `fmi2Reset`: the model's start values at time 0.
    pub fn new() -> Result<Slave<M>, String> {
        if let Some(why) = rules::table_violation(M::info().variables) {
            return Err(format!("the variable table is invalid: {why}"));
        }
        let model = M::instantiate().map_err(|e| format!("model instantiation failed: {e}"))?;
        Ok(Slave {
            model,
            state: State::Instantiated,
            time: 0.0,
            stop: None,
            initial_values_stale: true,
            discarded: None,
            ended: false,
            by_vr: index_of::<M>(),
            saturated: Vec::new(),
        })
    }

    fn variable(&self, vr: ValueRef) -> Result<&'static Variable, String> {
        self.by_vr
            .binary_search_by_key(&vr, |&(r, _)| r)
            .ok()
            .and_then(|at| M::info().variables.get(usize::from(self.by_vr[at].1)))
            .ok_or_else(|| format!("unknown value reference {vr}"))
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
            return Outcome::error(format!("startTime {} s is not finite", exact(start)));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Outcome::error(format!(
                    "stopTime {} s is before startTime {} s",
                    exact(stop),
                    exact(start)
                ));
            }
        }
        self.time = start;
        self.stop = stop;
        Outcome::OK
    }

    pub fn enter_initialization(&mut self) -> Outcome {
        self.state = State::InitializationMode;
        Outcome::OK
    }

    /// Brings the initial values up to date with everything set so far. Values computed from
    /// parameters or inputs far outside anything physical (a radius of 1e120 m) can overflow
    /// while the computation itself succeeds: every computed Real must read finite, or the
    /// initialisation fails here, naming it, rather than at the first read or step.
    fn compute_initial_values(&mut self) -> Result<(), String> {
        if self.initial_values_stale {
            let failed = |why: String| format!("model initialisation failed: {why}");
            self.model
                .compute_initial_values()
                .map_err(|e| failed(e.to_string()))?;
            for v in M::info().variables {
                if v.ty != VarType::Real || !is_computed(v) {
                    continue;
                }
                match self.model.get(v.vr) {
                    Ok(Value::Real(x)) if !x.is_finite() => {
                        return Err(failed(format!(
                            "{} (vr {}) is {x}: the parameters or inputs leave the float range",
                            v.name, v.vr
                        )))
                    }
                    Err(e) => return Err(failed(format!("{} cannot be read: {e}", v.name))),
                    _ => {}
                }
            }
            self.initial_values_stale = false;
        }
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> Outcome {
        if let Err(why) = self.compute_initial_values() {
            return Outcome::error(why);
        }
        self.state = State::StepComplete;
        match self.model.initial_warning() {
            Some(why) => Outcome::new(Status::Warning, why),
            None => Outcome::OK,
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
    /// allocation. In Initialization Mode the initial values are first brought up to date when
    /// one of `vrs` is computed from what was set (an output, a calculated parameter or
    /// local, a calculated initial value), so that it reflects what was set (FMI 2.0 §4.2.4).
    /// A read of parameters and inputs only is what was set, and computes nothing: a master
    /// that reads each parameter back as it sets it must not meet the failure of a
    /// combination it has not finished setting (a trim condition half changed).
    pub fn get(
        &mut self,
        vrs: &[ValueRef],
        ty: Option<VarType>,
        mut put: impl FnMut(usize, Value) -> Result<(), String>,
    ) -> Result<(), String> {
        if self.state == State::InitializationMode
            && vrs
                .iter()
                .any(|&vr| self.variable(vr).is_ok_and(is_computed))
        {
            self.compute_initial_values()?;
        }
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
            // A master must never be handed a silent NaN or infinity: a model whose values
            // overflow (parameters far outside anything physical) says so instead.
            if let Value::Real(x) = value {
                if !x.is_finite() {
                    return Err(format!(
                        "{} (vr {vr}) is {x}: the model's parameters or state leave the float range",
                        v.name
                    ));
                }
            }
            put(k, value)?;
        }
        Ok(())
    }

    /// `fmi2Set*`: checks every pair first (reference, type, whether the state allows setting
    /// it, finite and within `[min, max]` unless the input saturates), so a refused call
    /// changes nothing in the export layer's checks, then hands them to the model in order,
    /// a saturating input's value clipped to its range. `values` yields one value per
    /// reference, twice (C arrays convert on the fly: no allocation). A call whose only
    /// fault is a parameter's value is discarded, not an error (FMI 2.0 §2.2.3).
    pub fn set<I>(&mut self, vrs: &[ValueRef], values: I, ty: Option<VarType>) -> Outcome
    where
        I: IntoIterator<Item = Value>,
        I::IntoIter: Clone,
    {
        let values = values.into_iter();
        let mut discarded = None;
        for (&vr, value) in vrs.iter().zip(values.clone()) {
            match self.check_set(vr, value, ty) {
                Ok(()) => {}
                Err(refused) if refused.status == Status::Discard => {
                    discarded.get_or_insert(refused);
                }
                Err(refused) => return refused,
            }
        }
        if let Some(refused) = discarded {
            return refused;
        }
        self.initial_values_stale |= !vrs.is_empty();
        let mut outcome = Outcome::OK;
        for (&vr, value) in vrs.iter().zip(values) {
            let value = match self.variable(vr) {
                Ok(v) if v.saturates => self.saturate(v, value, &mut outcome),
                _ => value,
            };
            if let Err(e) = self.model.set(vr, value) {
                return Outcome::error(format!("setting vr {vr}: {e}"));
            }
        }
        outcome
    }

    /// `value` of a saturating input clipped to its range. An input that starts saturating at
    /// a bound makes `outcome` a warning with a message; while it stays beyond that bound, it
    /// is clipped with `fmi2OK`, so that a lasting saturation is one log line (as the
    /// controller's held commands are).
    fn saturate(&mut self, v: &Variable, value: Value, outcome: &mut Outcome) -> Value {
        let (Value::Real(x), Some(lo), Some(hi)) = (value, v.min, v.max) else {
            return value;
        };
        let clipped = x.clamp(lo, hi);
        let known = self.saturated.iter().position(|&(r, _)| r == v.vr);
        if clipped == x {
            if let Some(at) = known {
                self.saturated.swap_remove(at);
            }
            return value;
        }
        match known {
            Some(at) if self.saturated[at].1 == clipped => return Value::Real(clipped),
            Some(at) => self.saturated[at].1 = clipped,
            None => self.saturated.push((v.vr, clipped)),
        }
        let said = format!(
            "{} = {} is beyond {}: it saturates at {} (further values beyond the range are \
             clipped with fmi2OK until it is set inside)",
            v.name,
            exact(x),
            rules::range_with_unit(v),
            exact(clipped)
        );
        outcome.reason = Some(match outcome.reason.take() {
            Some(before) => format!("{before}; {said}"),
            None => said,
        });
        outcome.status = Status::Warning;
        Value::Real(clipped)
    }

    /// Whether one pair of `fmi2Set*` may be set: an error for a call the model description
    /// or the state does not allow, and for an input's value; a discard for a parameter's
    /// value, the strategy FMI 2.0 §2.2.3 recommends to an FMU that checks min and max ("on
    /// a fixed or tunable parameter fmi2Status = fmi2Discard is returned"), so that a master
    /// probing a parameter's range keeps its instance and every value set before.
    fn check_set(&self, vr: ValueRef, value: Value, ty: Option<VarType>) -> Result<(), Outcome> {
        let state = self.state;
        let v = self.typed_variable(vr, ty).map_err(Outcome::error)?;
        if !rules::settable(v, state) {
            return Err(Outcome::error(format!(
                "variable {} (vr {vr}, causality {:?}, variability {:?}) cannot be set in state {:?}",
                v.name, v.causality, v.variability, state
            )));
        }
        let refused = |why: String| match v.causality {
            Causality::Parameter => Outcome::new(
                Status::Discard,
                format!("{why}: refused, {} keeps the value it had", v.name),
            ),
            _ => Outcome::error(why),
        };
        let x = match value {
            Value::Real(x) if !x.is_finite() => {
                return Err(refused(format!(
                    "value {x} for {} (vr {vr}) is not finite",
                    v.name
                )))
            }
            Value::Real(x) => x,
            Value::Integer(i) => f64::from(i),
            Value::Boolean(_) => return Ok(()),
        };
        if v.saturates {
            return Ok(()); // A finite value beyond the range is clipped, not refused.
        }
        if beyond(v, x) {
            // The refused value exactly (it may be a hair outside), the bounds readably.
            return Err(refused(format!(
                "value {} for {} (vr {vr}) is outside {}{}",
                exact(x),
                v.name,
                rules::range_with_unit(v),
                subnormal_note(v, x)
            )));
        }
        Ok(())
    }

    /// `fmi2DoStep` from `t` over `h`. On success the time becomes `t + h` computed from the
    /// master's `t`, so the master's and the slave's clocks never drift apart.
    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        if !(h.is_finite() && h > 0.0) {
            return Outcome::error(format!(
                "communicationStepSize {} is not a positive finite number",
                exact(h)
            ));
        }
        if !t.is_finite() || (t - self.time).abs() > TIME_TOLERANCE * self.time.abs().max(1.0) {
            return Outcome::error(format!(
                "currentCommunicationPoint {} s does not match the FMU's time {} s",
                exact(t),
                exact(self.time)
            ));
        }
        if let Some(stop) = self.stop {
            // FMI 2.0 §2.1.6: computing past a defined stopTime is an error.
            if past_stop(t + h, stop) {
                return Outcome::error(format!(
                    "the step from t = {} s over h = {} s would end past stopTime {} s",
                    exact(t),
                    exact(h),
                    exact(stop)
                ));
            }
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
                self.discarded = Some(why.clone());
                self.ended = false;
                Outcome::new(Status::Discard, why)
            }
            Ok(StepOutcome::End(why)) => {
                self.state = State::StepFailed;
                self.discarded = Some(why.clone());
                self.ended = true;
                let said = format!("the simulation ends at t = {} s: {why}", exact(self.time));
                Outcome {
                    ends_simulation: true,
                    ..Outcome::new(Status::Discard, said)
                }
            }
            Err(e) => Outcome::error(format!(
                "step from t = {} s over h = {} s failed: {e}",
                exact(t),
                exact(h)
            )),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Guid, ModelError, ModelInfo};
    use crate::table::output;

    crate::variable_table! {
        pub static TABLE;
        A = 7 => output("a", VarType::Real, "a");
        B = 3 => output("b", VarType::Real, "b");
        C = 5 => output("c", VarType::Real, "c, overflowed");
    }

    #[derive(Debug, Clone, Serialize, Deserialize)]
    struct Two;

    impl Model for Two {
        fn info() -> &'static ModelInfo {
            static INFO: ModelInfo = ModelInfo {
                model_name: "two",
                model_identifier: "two",
                guid: Guid::derived(),
                description: "",
                variables: TABLE,
                default_experiment: None,
            };
            &INFO
        }
        fn instantiate() -> Result<Self, ModelError> {
            Ok(Two)
        }
        fn compute_initial_values(&mut self) -> Result<(), ModelError> {
            Ok(())
        }
        fn get(&self, vr: ValueRef) -> Result<Value, ModelError> {
            Ok(Value::Real(if vr == C {
                f64::INFINITY
            } else {
                f64::from(vr)
            }))
        }
        fn set(&mut self, _: ValueRef, _: Value) -> Result<(), ModelError> {
            Ok(())
        }
        fn do_step(&mut self, _: f64, _: f64) -> Result<StepOutcome, ModelError> {
            Ok(StepOutcome::Ok)
        }
    }

    /// The index is derived from the table: not in the bytes, rebuilt when they are read.
    #[test]
    fn the_index_is_not_serialized_and_is_rebuilt() {
        let mut slave = Slave::<Two>::new().unwrap();
        slave.state = State::StepComplete;
        let bytes = postcard::to_allocvec(&slave).unwrap();
        let fields = (
            &slave.model,
            slave.state,
            slave.time,
            slave.stop,
            slave.initial_values_stale,
            &slave.discarded,
            slave.ended,
        );
        assert_eq!(bytes, postcard::to_allocvec(&fields).unwrap());
        let mut back: Slave<Two> = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(back.by_vr, [(B, 1), (C, 2), (A, 0)]);
        let mut read = Vec::new();
        back.get(&[A, B], Some(VarType::Real), |_, v| {
            read.push(v);
            Ok(())
        })
        .unwrap();
        assert_eq!(read, [Value::Real(7.0), Value::Real(3.0)]);
    }

    /// A value that is not a number never reaches the master: the get fails naming it.
    #[test]
    fn a_non_finite_value_is_an_error_not_a_result() {
        let mut slave = Slave::<Two>::new().unwrap();
        slave.state = State::StepComplete;
        let mut read = Vec::new();
        let e = slave
            .get(&[A, C], Some(VarType::Real), |_, v| {
                read.push(v);
                Ok(())
            })
            .unwrap_err();
        assert!(e.starts_with("c (vr 5) is inf"), "{e}");
        assert_eq!(read, [Value::Real(7.0)]);
    }

    /// A state read back must be one `fmi2GetFMUstate` could have saved: finite time, a stop
    /// time not before it by more than a step may overrun it, not Fatal, and variables that
    /// read finite. A time a hair past
    /// the stop time (three steps of 0.1 s end at 0.30000000000000004 s) and an infinite stop
    /// time are states a run reaches, so they are restored.
    #[test]
    fn a_restored_state_is_checked_for_what_no_saved_state_has() {
        let mut slave = Slave::<Two>::new().unwrap();
        slave.state = State::Instantiated;
        slave.time = 2.0;
        slave.stop = Some(10.0);
        assert_eq!(slave.check_restored(), Ok(()));
        let reached = 0.1 + 0.1 + 0.1;
        assert!(reached > 0.3);
        for (time, stop) in [(reached, 0.3), (2.0, f64::INFINITY)] {
            let mut saved = slave.clone();
            (saved.time, saved.stop) = (time, Some(stop));
            assert_eq!(saved.check_restored(), Ok(()), "time {time}, stop {stop}");
        }
        for (time, stop, state, why) in [
            (f64::NAN, None, State::Instantiated, "time NaN"),
            (f64::INFINITY, None, State::Instantiated, "time inf"),
            (2.0, Some(f64::NAN), State::Instantiated, "stop time NaN"),
            (2.0, Some(1.0), State::Instantiated, "stop time 1 (time 2)"),
            (
                2.0,
                Some(f64::NEG_INFINITY),
                State::Instantiated,
                "stop time -inf",
            ),
            (
                0.300001,
                Some(0.3),
                State::Instantiated,
                "stop time 0.3 (time 0.300001)",
            ),
            (2.0, None, State::Fatal, "state Fatal"),
            // Once stepping has begun every variable must read finite: Two's c is infinite.
            (
                2.0,
                None,
                State::StepComplete,
                "c = inf is no value it can hold",
            ),
        ] {
            let mut forged = slave.clone();
            (forged.time, forged.stop, forged.state) = (time, stop, state);
            let e = forged.check_restored().unwrap_err();
            assert!(e.contains(why), "{e}");
        }
    }
}
