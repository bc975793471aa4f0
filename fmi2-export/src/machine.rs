//! The FMI 2.0 Co-Simulation state machine (standard §4.2.4) as one declarative table: which
//! function may be called in which state, and where a call's status takes the instance.

use serde::{Deserialize, Serialize};

/// The states of an instantiated Co-Simulation slave. `StepInProgress` and `StepCanceled` of
/// the standard never occur: this crate never runs a step asynchronously.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    /// After `fmi2DoStep` returned `fmi2Discard`.
    StepFailed,
    Terminated,
    /// After any call returned `fmi2Error`: only reset, free, reads and FMU-state restore.
    Error,
    /// After any call returned `fmi2Fatal` (e.g. a caught panic): nothing but
    /// `fmi2FreeInstance`, which needs no state check (it is legal everywhere).
    Fatal,
}

impl State {
    pub const ALL: [State; 7] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    const fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// A set of [`State`]s as a bit mask, so the table reads as a list of state names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct States(u8);

impl States {
    pub const fn of(states: &[State]) -> States {
        let mut mask = 0;
        let mut i = 0;
        while i < states.len() {
            mask |= states[i].bit();
            i += 1;
        }
        States(mask)
    }

    pub const fn contains(self, s: State) -> bool {
        self.0 & s.bit() != 0
    }

    /// For log lines: the states' names, or why there are none.
    pub fn describe(self) -> String {
        let names: Vec<String> = State::ALL
            .iter()
            .filter(|&&s| self.contains(s))
            .map(|s| format!("{s:?}"))
            .collect();
        if names.is_empty() {
            "no state of this FMU (it never runs a step asynchronously)".to_owned()
        } else {
            names.join(", ")
        }
    }
}

/// Every `fmi2*` function that takes an instance and is checked against the state table
/// (`fmi2FreeInstance` is legal in every state, so `ffi::free_instance` frees directly).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Function {
    /// The C name, for log lines.
    pub const fn c_name(self) -> &'static str {
        match self {
            Function::SetDebugLogging => "fmi2SetDebugLogging",
            Function::SetupExperiment => "fmi2SetupExperiment",
            Function::EnterInitializationMode => "fmi2EnterInitializationMode",
            Function::ExitInitializationMode => "fmi2ExitInitializationMode",
            Function::Terminate => "fmi2Terminate",
            Function::Reset => "fmi2Reset",
            Function::GetReal => "fmi2GetReal",
            Function::GetInteger => "fmi2GetInteger",
            Function::GetBoolean => "fmi2GetBoolean",
            Function::GetString => "fmi2GetString",
            Function::SetReal => "fmi2SetReal",
            Function::SetInteger => "fmi2SetInteger",
            Function::SetBoolean => "fmi2SetBoolean",
            Function::SetString => "fmi2SetString",
            Function::GetFmuState => "fmi2GetFMUstate",
            Function::SetFmuState => "fmi2SetFMUstate",
            Function::FreeFmuState => "fmi2FreeFMUstate",
            Function::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Function::SerializeFmuState => "fmi2SerializeFMUstate",
            Function::DeSerializeFmuState => "fmi2DeSerializeFMUstate",
            Function::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Function::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Function::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Function::DoStep => "fmi2DoStep",
            Function::CancelStep => "fmi2CancelStep",
            Function::GetStatus => "fmi2GetStatus",
            Function::GetRealStatus => "fmi2GetRealStatus",
            Function::GetIntegerStatus => "fmi2GetIntegerStatus",
            Function::GetBooleanStatus => "fmi2GetBooleanStatus",
            Function::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the standard allows this call (the Co-Simulation table of §4.2.4,
    /// less the asynchronous states). `fmi2GetTypesPlatform`, `fmi2GetVersion` and
    /// `fmi2Instantiate` take no instance and are always legal.
    pub const fn allowed_in(self) -> States {
        use State::*;
        const ANY_BUT_FATAL: States = States::of(&[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
        ]);
        const READABLE: States = States::of(&[
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
        ]);
        const SETTABLE: States = States::of(&[Instantiated, InitializationMode, StepComplete]);
        const STATUS: States = States::of(&[StepComplete, StepFailed, Terminated]);
        match self {
            Function::SetDebugLogging | Function::Reset => ANY_BUT_FATAL,
            Function::SetupExperiment | Function::EnterInitializationMode => {
                States::of(&[Instantiated])
            }
            Function::ExitInitializationMode => States::of(&[InitializationMode]),
            Function::Terminate => States::of(&[StepComplete, StepFailed]),
            Function::GetReal
            | Function::GetInteger
            | Function::GetBoolean
            | Function::GetString
            | Function::GetDirectionalDerivative => READABLE,
            Function::SetReal
            | Function::SetInteger
            | Function::SetBoolean
            | Function::SetString
            | Function::SetRealInputDerivatives => SETTABLE,
            Function::GetFmuState
            | Function::SetFmuState
            | Function::FreeFmuState
            | Function::SerializedFmuStateSize
            | Function::SerializeFmuState
            | Function::DeSerializeFmuState => ANY_BUT_FATAL,
            Function::GetRealOutputDerivatives => {
                States::of(&[StepComplete, StepFailed, Terminated, Error])
            }
            Function::DoStep => States::of(&[StepComplete]),
            // Legal only while a step is in progress, which never happens here.
            Function::CancelStep => States::of(&[]),
            Function::GetStatus
            | Function::GetRealStatus
            | Function::GetIntegerStatus
            | Function::GetBooleanStatus
            | Function::GetStringStatus => STATUS,
        }
    }
}

/// An FMI status in the order of its severity (the order of `fmi2Status`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// Where a returned status takes the instance: `fmi2Error` and `fmi2Fatal` are sticky (§2.1.3),
/// whatever function returned them; the regular transitions are made by the function itself.
pub fn after(state: State, status: Status) -> State {
    match (state, status) {
        (State::Fatal, _) | (_, Status::Fatal) => State::Fatal,
        (_, Status::Error) => State::Error,
        _ => state,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_in_the_table_is_legal_when_fatal() {
        use Function::*;
        let all = [
            SetDebugLogging,
            SetupExperiment,
            EnterInitializationMode,
            ExitInitializationMode,
            Terminate,
            Reset,
            GetReal,
            SetReal,
            GetFmuState,
            SetFmuState,
            DoStep,
            GetStatus,
        ];
        for f in all {
            assert!(!f.allowed_in().contains(State::Fatal), "{f:?}");
        }
    }

    #[test]
    fn error_and_fatal_are_sticky() {
        assert_eq!(after(State::StepComplete, Status::Error), State::Error);
        assert_eq!(after(State::Fatal, Status::Ok), State::Fatal);
        assert_eq!(after(State::Error, Status::Fatal), State::Fatal);
        assert_eq!(
            after(State::StepComplete, Status::Warning),
            State::StepComplete
        );
    }
}
