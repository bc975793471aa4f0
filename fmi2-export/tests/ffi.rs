//! The exported `fmi2*` symbols of the toy lag model, called as a C master calls them.

mod common;
#[path = "common/lag.rs"]
mod lag;

use std::ffi::CString;
use std::ptr;

use common::*;
use fmi2_export::machine::{Function, State};
use fmi2_export::slave::TIME_TOLERANCE;
use lag::{Lag, EXACT, GAIN, RATE, SUBSTEPS, TAU, THETA, U, Y, Y0};

fmi2_export::export_fmu!(lag::Lag);

/// The lag's GUID (derived from its description).
fn guid() -> &'static str {
    fmi2_export::description::guid::<Lag>().unwrap()
}

fn slave() -> Slave {
    Slave::new(guid())
}

fn initialised() -> Slave {
    let s = slave();
    s.initialise(0.0);
    s
}

/// A fresh instance brought into `state` by legal calls, its log emptied.
fn slave_in(state: State) -> Slave {
    let s = slave();
    match state {
        State::Instantiated => {}
        State::InitializationMode => {
            assert_eq!(s.setup(0.0), OK);
            assert_eq!(s.enter(), OK);
        }
        State::StepComplete => s.initialise(0.0),
        State::StepFailed => {
            s.initialise(0.0);
            assert_eq!(s.set_real(U, 2.0 * lag::U_DISCARD), OK);
            assert_eq!(s.step(0.0, 0.1), DISCARD);
        }
        State::Terminated => {
            s.initialise(0.0);
            assert_eq!(unsafe { fmi2Terminate(s.c) }, OK);
        }
        State::Error => {
            s.initialise(0.0);
            assert_eq!(s.step(1.0, 0.1), ERROR);
        }
        State::Fatal => unreachable!("the lag model never panics; see tests/panic_guard.rs"),
    }
    s.log.take();
    s
}

/// One call of `f` with arguments that are harmless where the call is legal.
fn call(s: &Slave, f: Function) -> fmi2Status {
    let c = s.c;
    let vr = Y;
    let mut real = 0.0;
    let mut int = 0;
    let mut status = OK;
    let mut string: fmi2String = ptr::null();
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    unsafe {
        match f {
            Function::SetDebugLogging => s.set_debug_logging(true, &[]),
            Function::SetupExperiment => s.setup(0.0),
            Function::EnterInitializationMode => s.enter(),
            Function::ExitInitializationMode => s.exit(),
            Function::Terminate => fmi2Terminate(c),
            Function::Reset => fmi2Reset(c),
            Function::GetReal => fmi2GetReal(c, &vr, 1, &mut real),
            Function::GetInteger => fmi2GetInteger(c, &SUBSTEPS, 1, &mut int),
            Function::GetBoolean => fmi2GetBoolean(c, &EXACT, 1, &mut int),
            Function::GetString => fmi2GetString(c, ptr::null(), 0, ptr::null_mut()),
            Function::SetReal => s.set_real(U, 0.1),
            Function::SetInteger => s.set_integer(SUBSTEPS, 5),
            Function::SetBoolean => s.set_boolean(EXACT, false),
            Function::SetString => fmi2SetString(c, ptr::null(), 0, ptr::null()),
            Function::GetFmuState => {
                let st = fmi2GetFMUstate(c, &mut state);
                fmi2FreeFMUstate(c, &mut state);
                st
            }
            Function::SetFmuState => fmi2SetFMUstate(c, ptr::null_mut()),
            Function::FreeFmuState => fmi2FreeFMUstate(c, &mut state),
            Function::SerializedFmuStateSize => {
                fmi2SerializedFMUstateSize(c, ptr::null_mut(), &mut size)
            }
            Function::SerializeFmuState => {
                fmi2SerializeFMUstate(c, ptr::null_mut(), ptr::null_mut(), 0)
            }
            Function::DeSerializeFmuState => fmi2DeSerializeFMUstate(c, ptr::null(), 0, &mut state),
            Function::GetDirectionalDerivative => fmi2GetDirectionalDerivative(
                c,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                ptr::null_mut(),
            ),
            Function::SetRealInputDerivatives => {
                fmi2SetRealInputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null())
            }
            Function::GetRealOutputDerivatives => {
                fmi2GetRealOutputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null_mut())
            }
            Function::DoStep => s.step(0.0, 0.1),
            Function::CancelStep => fmi2CancelStep(c),
            Function::GetStatus => fmi2GetStatus(c, fmi2StatusKind_fmi2DoStepStatus, &mut status),
            Function::GetRealStatus => {
                fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut real)
            }
            Function::GetIntegerStatus => {
                fmi2GetIntegerStatus(c, fmi2StatusKind_fmi2PendingStatus, &mut int)
            }
            Function::GetBooleanStatus => {
                fmi2GetBooleanStatus(c, fmi2StatusKind_fmi2Terminated, &mut int)
            }
            Function::GetStringStatus => {
                fmi2GetStringStatus(c, fmi2StatusKind_fmi2PendingStatus, &mut string)
            }
        }
    }
}

const FUNCTIONS: [Function; 30] = [
    Function::SetDebugLogging,
    Function::SetupExperiment,
    Function::EnterInitializationMode,
    Function::ExitInitializationMode,
    Function::Terminate,
    Function::Reset,
    Function::GetReal,
    Function::GetInteger,
    Function::GetBoolean,
    Function::GetString,
    Function::SetReal,
    Function::SetInteger,
    Function::SetBoolean,
    Function::SetString,
    Function::GetFmuState,
    Function::SetFmuState,
    Function::FreeFmuState,
    Function::SerializedFmuStateSize,
    Function::SerializeFmuState,
    Function::DeSerializeFmuState,
    Function::GetDirectionalDerivative,
    Function::SetRealInputDerivatives,
    Function::GetRealOutputDerivatives,
    Function::DoStep,
    Function::CancelStep,
    Function::GetStatus,
    Function::GetRealStatus,
    Function::GetIntegerStatus,
    Function::GetBooleanStatus,
    Function::GetStringStatus,
];

/// The Co-Simulation state table of the FMI 2.0 standard (§4.2.4), row by row as printed there,
/// written out here rather than taken from `Function::allowed_in`, so that the implementation is
/// checked against the standard and not against itself. Columns, in the standard's order:
/// instantiated, initialization mode, stepComplete, stepInProgress, stepFailed, stepCanceled,
/// terminated, error, fatal; `x` where the call is allowed.
const FMI2_CS_STATE_TABLE: [(Function, &str); 30] = [
    (Function::SetDebugLogging, "xxxxxxxx-"),
    (Function::SetupExperiment, "x--------"),
    (Function::EnterInitializationMode, "x--------"),
    (Function::ExitInitializationMode, "-x-------"),
    (Function::Terminate, "--x-x----"),
    (Function::Reset, "xxx-xxxx-"),
    (Function::GetReal, "-xx-xxxx-"),
    (Function::GetInteger, "-xx-xxxx-"),
    (Function::GetBoolean, "-xx-xxxx-"),
    (Function::GetString, "-xx-xxxx-"),
    (Function::SetReal, "xxx------"),
    (Function::SetInteger, "xxx------"),
    (Function::SetBoolean, "xxx------"),
    (Function::SetString, "xxx------"),
    (Function::GetFmuState, "xxx-xxxx-"),
    (Function::SetFmuState, "xxx-xxxx-"),
    (Function::FreeFmuState, "xxx-xxxx-"),
    (Function::SerializedFmuStateSize, "xxx-xxxx-"),
    (Function::SerializeFmuState, "xxx-xxxx-"),
    (Function::DeSerializeFmuState, "xxx-xxxx-"),
    (Function::GetDirectionalDerivative, "-xx-xxxx-"),
    (Function::SetRealInputDerivatives, "xxx------"),
    (Function::GetRealOutputDerivatives, "--x-xxxx-"),
    (Function::DoStep, "--x------"),
    (Function::CancelStep, "---x-----"),
    (Function::GetStatus, "--xxx-x--"),
    (Function::GetRealStatus, "--xxx-x--"),
    (Function::GetIntegerStatus, "--xxx-x--"),
    (Function::GetBooleanStatus, "--xxx-x--"),
    (Function::GetStringStatus, "--xxx-x--"),
];

/// Whether the standard's table allows `f` in `state`. This implementation has no asynchronous
/// steps, so its states are the table's columns but stepInProgress and stepCanceled.
fn standard_allows(f: Function, state: State) -> bool {
    let column = match state {
        State::Instantiated => 0,
        State::InitializationMode => 1,
        State::StepComplete => 2,
        State::StepFailed => 4,
        State::Terminated => 6,
        State::Error => 7,
        State::Fatal => 8,
    };
    let (_, row) = FMI2_CS_STATE_TABLE
        .iter()
        .find(|(g, _)| *g == f)
        .unwrap_or_else(|| panic!("{f:?} is not in the table"));
    row.as_bytes()[column] == b'x'
}

/// `Function::allowed_in`, which the exported functions and the fuzz oracle of the system tests
/// use, is the standard's table in every state, Fatal (unreachable through a model) included.
#[test]
fn allowed_states_are_the_standards_table() {
    assert_eq!(FMI2_CS_STATE_TABLE.map(|(f, _)| f), FUNCTIONS);
    for (f, row) in FMI2_CS_STATE_TABLE {
        assert_eq!(row.len(), 9, "{f:?}");
        for state in State::ALL {
            assert_eq!(
                f.allowed_in().contains(state),
                standard_allows(f, state),
                "{f:?} in {state:?}"
            );
        }
    }
}

#[test]
fn every_call_outside_its_states_is_refused_with_one_line() {
    let reachable = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::Terminated,
        State::Error,
    ];
    for state in reachable {
        for f in FUNCTIONS {
            let s = slave_in(state);
            let got = call(&s, f);
            let lines = s.log.take();
            let refused = lines.iter().any(|l| {
                l.message
                    .contains(&format!("illegal call in state {state:?}"))
            });
            if standard_allows(f, state) {
                assert!(!refused, "{f:?} in {state:?} was refused: {lines:?}");
            } else {
                assert_eq!(got, ERROR, "{f:?} in {state:?}");
                assert_eq!(lines.len(), 1, "{f:?} in {state:?}: {lines:?}");
                assert!(refused, "{f:?} in {state:?}: {lines:?}");
                assert!(lines[0].message.starts_with(f.c_name()), "{lines:?}");
            }
        }
    }
}

#[test]
fn the_standard_sequence_runs_silently_and_steps_the_lag() {
    let s = slave();
    assert_eq!(s.set_real(TAU, 0.5), OK);
    assert_eq!(s.set_boolean(EXACT, false), OK);
    s.initialise(0.0);
    let (y0, h) = (s.real(Y), 0.1);
    assert_eq!(y0, s.real(Y0));
    let mut expected = y0;
    for i in 0..5 {
        assert_eq!(s.step(f64::from(i) * h, h), OK);
        expected = lag::lag_step(expected, s.real(GAIN) * s.real(U), 0.5, h, false, 10);
    }
    assert_eq!(s.real(Y), expected);
    assert_eq!(s.real(RATE), 2.0);
    assert_eq!(unsafe { fmi2Terminate(s.c) }, OK);
    s.no_lines();
}

#[test]
fn version_and_platform() {
    let text = |p| {
        unsafe { std::ffi::CStr::from_ptr(p) }
            .to_str()
            .unwrap()
            .to_owned()
    };
    assert_eq!(text(unsafe { fmi2GetVersion() }), "2.0");
    assert_eq!(text(unsafe { fmi2GetTypesPlatform() }), "default");
}

#[test]
fn error_is_sticky_until_reset() {
    let s = slave();
    s.expect(ERROR, s.step(0.0, 0.1), "fmi2DoStep", "state Instantiated");
    s.expect(ERROR, s.setup(0.0), "fmi2SetupExperiment", "state Error");
    s.expect(ERROR, s.set_real(U, 0.1), "fmi2SetReal", "state Error");
    assert_eq!(s.get_real(Y).0, OK);
    assert_eq!(unsafe { fmi2Reset(s.c) }, OK);
    s.initialise(0.0);
    assert_eq!(s.step(0.0, 0.1), OK);
}

#[test]
fn model_errors_are_logged_and_sticky() {
    let s = slave();
    assert_eq!(s.set_real(Y0, 2.0 * lag::Y0_MAX), OK);
    assert_eq!(s.setup(0.0), OK);
    assert_eq!(s.enter(), OK);
    s.expect(ERROR, s.exit(), "fmi2ExitInitializationMode", "is beyond");
    s.expect(ERROR, s.step(0.0, 0.1), "fmi2DoStep", "state Error");

    let s = slave();
    assert_eq!(s.set_boolean(EXACT, false), OK);
    assert_eq!(s.set_integer(SUBSTEPS, 1), OK);
    s.initialise(0.0);
    let tau = s.real(TAU);
    s.expect(ERROR, s.step(0.0, 3.0 * tau), "fmi2DoStep", "unstable");
    s.expect(ERROR, s.step(0.0, 0.1), "fmi2DoStep", "state Error");
}

#[test]
fn reset_restores_start_values_and_time() {
    let fresh = <Lag as fmi2_export::Model>::instantiate().unwrap();
    let s = initialised();
    assert_eq!(s.set_real(GAIN, 3.0), OK);
    assert_eq!(s.step(0.0, 1.0), OK);
    assert_eq!(unsafe { fmi2Reset(s.c) }, OK);
    assert_eq!(s.setup(0.0), OK, "Instantiated again");
    assert_eq!(s.enter(), OK);
    assert_eq!(s.real(GAIN), fresh.k);
    assert_eq!(s.real(TAU), fresh.tau);
    assert_eq!(s.exit(), OK);
    assert_eq!(s.last_successful_time(), (OK, 0.0));
    s.no_lines();
}

#[test]
fn null_component_is_an_error_not_a_crash() {
    let null = ptr::null_mut();
    let mut v = 0.0;
    unsafe {
        assert_eq!(fmi2DoStep(null, 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2GetReal(null, &Y, 1, &mut v), ERROR);
        assert_eq!(fmi2SetReal(null, &U, 1, &v), ERROR);
        assert_eq!(fmi2Reset(null), ERROR);
        assert_eq!(fmi2ExitInitializationMode(null), ERROR);
        fmi2FreeInstance(null);
    }
}

#[test]
fn null_arrays_are_refused_unless_empty() {
    let s = initialised();
    let mut v = 0.0;
    let got = unsafe { fmi2GetReal(s.c, ptr::null(), 1, &mut v) };
    s.expect(ERROR, got, "fmi2GetReal", "vr[] is NULL");
    let s = initialised();
    let got = unsafe { fmi2GetReal(s.c, &Y, 1, ptr::null_mut()) };
    s.expect(ERROR, got, "fmi2GetReal", "value[] is NULL");
    let s = initialised();
    let got = unsafe { fmi2SetReal(s.c, &U, 1, ptr::null()) };
    s.expect(ERROR, got, "fmi2SetReal", "value[] is NULL");
    let s = initialised();
    assert_eq!(
        unsafe { fmi2GetReal(s.c, ptr::null(), 0, ptr::null_mut()) },
        OK
    );
    assert_eq!(
        unsafe { fmi2SetInteger(s.c, ptr::null(), 0, ptr::null()) },
        OK
    );
    let got = unsafe { fmi2SetDebugLogging(s.c, 1, 1, ptr::null()) };
    s.expect(ERROR, got, "fmi2SetDebugLogging", "categories is NULL");
}

/// A master may pass one buffer for the references and the Reals written over them (C
/// allows it): the values come out as from two buffers, though the first value written
/// covers the second reference.
#[test]
fn one_buffer_for_references_and_values_is_read_before_it_is_written() {
    let s = initialised();
    assert_eq!(s.set_real(U, 1.0), OK);
    assert_eq!(s.step(0.0, 0.3), OK);
    let expected = [s.real(Y), s.real(TAU), s.real(GAIN)];
    let mut reals = [0.0_f64; 3];
    // One pointer for both arguments, as a C master has.
    let p = reals.as_mut_ptr();
    unsafe {
        let vrs: *mut u32 = p.cast();
        for (k, vr) in [Y, TAU, GAIN].into_iter().enumerate() {
            vrs.add(k).write(vr);
        }
        assert_eq!(fmi2GetReal(s.c, vrs, 3, p), OK);
    }
    assert_eq!(reals, expected);
    s.no_lines();
}

/// A count of elements no array can have (more than `isize::MAX` bytes) is refused before
/// anything is read: no slice may be made of it.
#[test]
fn a_count_beyond_any_array_is_refused() {
    let s = initialised();
    let mut v = 0.0;
    let got = unsafe { fmi2GetReal(s.c, &Y, usize::MAX / 2, &mut v) };
    s.expect(ERROR, got, "fmi2GetReal", "more than any array can hold");
    let s = initialised();
    let got = unsafe { fmi2SetReal(s.c, &U, usize::MAX / 4, &v) };
    s.expect(ERROR, got, "fmi2SetReal", "more than any array can hold");
    // References that fit while the Reals for them do not: refused on the values, before
    // the references could be copied.
    let s = initialised();
    let got = unsafe { fmi2GetReal(s.c, &Y, 1 << 60, &mut v) };
    s.expect(
        ERROR,
        got,
        "fmi2GetReal",
        "value[] has 1152921504606846976 elements",
    );
}

#[test]
fn unknown_and_mistyped_value_references_are_refused() {
    let s = initialised();
    s.expect(
        ERROR,
        s.get_real(99).0,
        "fmi2GetReal",
        "unknown value reference 99",
    );
    let s = initialised();
    let mut i = 0;
    let got = unsafe { fmi2GetInteger(s.c, &Y, 1, &mut i) };
    s.expect(ERROR, got, "fmi2GetInteger", "is Real, not Integer");
    let s = initialised();
    s.expect(
        ERROR,
        s.set_real(SUBSTEPS, 2.0),
        "fmi2SetReal",
        "is Integer, not Real",
    );
    let s = initialised();
    let mut text: fmi2String = ptr::null();
    let got = unsafe { fmi2GetString(s.c, &Y, 1, &mut text) };
    s.expect(ERROR, got, "fmi2GetString", "not String");
}

#[test]
fn non_finite_and_out_of_range_values_are_refused() {
    for (vr, x, why) in [
        (U, f64::NAN, "not finite"),
        (U, f64::INFINITY, "not finite"),
        (U, f64::NEG_INFINITY, "not finite"),
        (U, 1e4, "outside"),
    ] {
        let s = slave();
        s.expect(ERROR, s.set_real(vr, x), "fmi2SetReal", why);
    }
    // A parameter's value is discarded, FMI 2.0 §2.2.3's strategy: the instance goes on
    // with the value it had, and says why even with logging off.
    for (x, why) in [
        (0.0, "outside"),
        (-1.0, "outside"),
        (f64::NAN, "not finite"),
    ] {
        let s = Slave::try_new(guid(), false).unwrap();
        assert_eq!(s.set_real(TAU, 0.5), OK);
        s.expect(DISCARD, s.set_real(TAU, x), "fmi2SetReal", why);
        assert_eq!(s.setup(0.0), OK);
        assert_eq!(s.enter(), OK);
        assert_eq!(s.real(TAU), 0.5);
    }
    let s = slave();
    s.expect(
        DISCARD,
        s.set_integer(SUBSTEPS, 0),
        "fmi2SetInteger",
        "outside",
    );
    assert_eq!(s.set_integer(SUBSTEPS, 5), OK, "the instance goes on");
    // A discarded call sets none of its values, the valid ones included.
    let s = slave();
    let (vrs, xs) = ([U, TAU], [0.5, 0.0]);
    let got = unsafe { fmi2SetReal(s.c, vrs.as_ptr(), 2, xs.as_ptr()) };
    s.expect(DISCARD, got, "fmi2SetReal", "outside");
    assert_eq!(s.setup(0.0), OK);
    assert_eq!(s.enter(), OK);
    let fresh = <Lag as fmi2_export::Model>::instantiate().unwrap();
    assert_eq!((s.real(U), s.real(TAU)), (fresh.u, fresh.tau));
    // A call with a discarded value and a fault of the call itself is an error, whatever
    // the order.
    for (vrs, xs) in [([TAU, Y], [0.0, 1.0]), ([Y, TAU], [1.0, 0.0])] {
        let s = slave();
        let got = unsafe { fmi2SetReal(s.c, vrs.as_ptr(), 2, xs.as_ptr()) };
        s.expect(ERROR, got, "fmi2SetReal", "cannot be set");
    }
    let s = slave();
    let top = lag::VARIABLES[0].max.unwrap();
    assert_eq!(s.set_real(U, top), OK, "the bounds are inclusive");
}

/// What docs/bad-input.md says the FMUs accept of the calls FMI 2.0 puts on the master: an
/// input set before initialisation, no fmi2SetupExperiment (t = 0, no stop time), reads of
/// what was set in Initialization Mode, and a read after a set without a step between.
#[test]
fn the_master_obligations_the_fmus_accept() {
    let s = slave();
    assert_eq!(s.set_real(U, 0.5), OK, "an input before initialisation");
    assert_eq!(s.enter(), OK, "no fmi2SetupExperiment before");
    assert_eq!(s.real(U), 0.5, "an input read in Initialization Mode");
    let fresh = <Lag as fmi2_export::Model>::instantiate().unwrap();
    assert_eq!(s.real(TAU), fresh.tau, "a parameter read there");
    assert_eq!(s.exit(), OK);
    assert_eq!(s.step(0.0, 1e6), OK, "started at t = 0, no stop time");
    assert_eq!(s.set_real(U, 0.25), OK);
    assert_eq!(s.real(U), 0.25, "a read after a set, no step between");
    s.no_lines();
}

#[test]
fn settability_follows_causality_variability_and_state() {
    let s = slave();
    s.expect(
        ERROR,
        s.set_real(Y, 1.0),
        "fmi2SetReal",
        "cannot be set in state Instantiated",
    );
    let s = slave();
    s.expect(ERROR, s.set_real(RATE, 1.0), "fmi2SetReal", "cannot be set");
    let s = slave_in(State::InitializationMode);
    assert_eq!(s.set_real(Y0, 1.0), OK);
    let s = initialised();
    s.expect(
        ERROR,
        s.set_real(TAU, 1.0),
        "fmi2SetReal",
        "cannot be set in state StepComplete",
    );
    let s = initialised();
    assert_eq!(s.set_real(GAIN, 2.0), OK, "tunable parameter");
    assert_eq!(s.set_real(U, 2.0), OK, "input");
    s.no_lines();
}

#[test]
fn a_refused_set_changes_nothing() {
    let s = initialised();
    let before = s.real(U);
    let vrs = [U, TAU];
    let values = [before + 1.0, 5.0];
    let got = unsafe { fmi2SetReal(s.c, vrs.as_ptr(), 2, values.as_ptr()) };
    s.expect(ERROR, got, "fmi2SetReal", "tau");
    assert_eq!(s.real(U), before);
}

fn instantiate_raw(
    name: Option<&str>,
    ty: fmi2Type,
    guid: &str,
    functions: Option<&fmi2CallbackFunctions>,
    logging_on: bool,
) -> fmi2Component {
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = CString::new(guid).unwrap();
    unsafe {
        fmi2Instantiate(
            name.as_ref().map_or(ptr::null(), |n| n.as_ptr()),
            ty,
            guid.as_ptr(),
            ptr::null(),
            functions.map_or(ptr::null(), |f| f as *const _),
            0,
            logging_on as fmi2Boolean,
        )
    }
}

#[test]
fn instantiation_refuses_wrong_guid_type_and_name_with_one_line() {
    for (name, ty, guid, why) in [
        (
            Some(NAME),
            fmi2Type_fmi2CoSimulation,
            "{wrong}",
            "fmuGUID {wrong} does not match",
        ),
        (
            Some(NAME),
            fmi2Type_fmi2ModelExchange,
            guid(),
            "Co-Simulation only",
        ),
        (
            None,
            fmi2Type_fmi2CoSimulation,
            guid(),
            "instanceName is NULL",
        ),
        (
            Some(""),
            fmi2Type_fmi2CoSimulation,
            guid(),
            "instanceName is empty or only white space",
        ),
        (
            Some(" \t "),
            fmi2Type_fmi2CoSimulation,
            guid(),
            "instanceName is empty or only white space",
        ),
    ] {
        for logging_on in [true, false] {
            let rec = Recorder::default();
            let f = callbacks(&rec);
            let c = instantiate_raw(name, ty, guid, Some(&f), logging_on);
            assert!(c.is_null(), "{why}");
            let lines = rec.take();
            assert_eq!(lines.len(), 1, "{lines:?}");
            assert_eq!(lines[0].status, ERROR);
            assert_eq!(lines[0].category, "logStatusError");
            assert!(
                lines[0].message.starts_with("fmi2Instantiate: "),
                "{lines:?}"
            );
            assert!(lines[0].message.contains(why), "{lines:?}");
        }
    }
}

#[test]
fn instantiation_without_callbacks_or_logger_is_refused() {
    let g = guid();
    assert!(instantiate_raw(Some(NAME), fmi2Type_fmi2CoSimulation, g, None, true).is_null());
    let rec = Recorder::default();
    let no_logger = fmi2CallbackFunctions {
        logger: None,
        ..callbacks(&rec)
    };
    let c = instantiate_raw(
        Some(NAME),
        fmi2Type_fmi2CoSimulation,
        g,
        Some(&no_logger),
        true,
    );
    assert!(c.is_null());
}

#[test]
fn bad_step_sizes_are_refused() {
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let s = initialised();
        s.expect(ERROR, s.step(0.0, h), "fmi2DoStep", "communicationStepSize");
    }
}

#[test]
fn communication_point_must_match_within_tolerance() {
    let s = initialised();
    assert_eq!(s.step(0.0, 0.1), OK);
    s.expect(
        ERROR,
        s.step(0.2, 0.1),
        "fmi2DoStep",
        "does not match the FMU's time 0.1",
    );

    let start = 1000.0;
    let s = slave();
    s.initialise(start);
    let inside = start * (1.0 + 0.5 * TIME_TOLERANCE);
    assert_eq!(s.step(inside, 0.25), OK);
    assert_eq!(
        s.last_successful_time(),
        (OK, inside + 0.25),
        "the master's t + h"
    );
    let outside = (inside + 0.25) * (1.0 + 2.0 * TIME_TOLERANCE);
    s.expect(ERROR, s.step(outside, 0.25), "fmi2DoStep", "does not match");
}

#[test]
fn an_accumulating_master_clock_is_followed() {
    let s = initialised();
    let (mut t, h) = (0.0_f64, 0.01);
    for _ in 0..2000 {
        assert_eq!(s.step(t, h), OK);
        t += h;
    }
    assert_eq!(s.last_successful_time(), (OK, t));
    s.no_lines();
}

/// Steps `s` (initialised at 0) by 1 s with a gain that takes the lag beyond its warning
/// level, expects the first non-OK step to be that warning with its one line, and returns the
/// time it reached (s).
fn step_to_the_warning(s: &Slave) -> f64 {
    assert_eq!(s.set_real(GAIN, 10.0 * lag::Y_WARN), OK);
    let mut t = 0.0;
    let warned = loop {
        let got = s.step(t, 1.0);
        t += 1.0;
        if got != OK {
            break got;
        }
    };
    s.expect(WARNING, warned, "fmi2DoStep", "beyond");
    t
}

#[test]
fn model_warning_is_logged_once_and_stepping_continues() {
    let s = initialised();
    let t = step_to_the_warning(&s);
    assert_eq!(s.step(t, 1.0), WARNING, "still StepComplete");
}

/// FMI 2.0 §2.1.3: the logger is called for every fmi2Warning, but for fmi2Discard only in
/// debug mode, so with `loggingOn` false a warning still comes with its line and a discard
/// comes alone.
#[test]
fn without_logging_a_warning_keeps_its_line_and_a_discard_has_none() {
    let s = Slave::try_new(guid(), false).unwrap();
    s.initialise(0.0);
    let t = step_to_the_warning(&s);
    assert_eq!(s.set_real(U, 2.0 * lag::U_DISCARD), OK);
    assert_eq!(s.step(t, 1.0), DISCARD);
    s.no_lines();
}

#[test]
fn discard_leads_to_step_failed_with_status_answers() {
    let s = initialised();
    assert_eq!(s.step(0.0, 0.5), OK);
    let y = s.real(Y);
    assert_eq!(s.set_real(U, 2.0 * lag::U_DISCARD), OK);
    s.expect(DISCARD, s.step(0.5, 0.5), "fmi2DoStep", "100 percent");
    assert_eq!(s.real(Y), y, "outputs keep their last values");
    assert_eq!(s.last_successful_time(), (OK, 0.5));
    let mut terminated = 1;
    let got = unsafe { fmi2GetBooleanStatus(s.c, fmi2StatusKind_fmi2Terminated, &mut terminated) };
    assert_eq!((got, terminated), (OK, 0));
    // A master that steps on past the discard learns why from the refusal, logged whatever the
    // debug logging: the discard's own message is a debug one.
    s.expect(
        ERROR,
        s.step(0.5, 0.5),
        "fmi2DoStep",
        "state StepFailed (the step was discarded: input u = ",
    );
}

/// A step that ends the simulation (FMI 2.0 §4.2.3) is a discard whose slave answers
/// `fmi2Terminated` true, at `fmi2LastSuccessfulTime`, and whose reason is a warning, logged
/// with `loggingOn` false too (a plain discard's is a debug message). A state from before it
/// restored, after which a plain discard is answered false, or a reset takes the answer back
/// to false, and so does `fmi2Terminate`, which leaves the step-failed state.
#[test]
fn a_step_that_ends_the_simulation_is_a_discard_with_fmi2terminated() {
    let terminated = |s: &Slave| {
        let mut answer = -1;
        let got = unsafe { fmi2GetBooleanStatus(s.c, fmi2StatusKind_fmi2Terminated, &mut answer) };
        assert_eq!(got, OK);
        answer
    };
    let s = Slave::try_new(guid(), false).unwrap();
    s.initialise(0.0);
    assert_eq!(s.step(0.0, 0.5), OK);
    let mut saved = ptr::null_mut();
    get_state(&s, &mut saved);
    let y = s.real(Y);
    assert_eq!(s.set_real(U, 2.0 * lag::U_END), OK);
    assert_eq!(s.step(0.5, 0.5), DISCARD);
    let line = s.one_line();
    assert_eq!(
        (line.status, line.category.as_str()),
        (WARNING, "logStatusWarning")
    );
    assert!(
        line.message
            .starts_with("fmi2DoStep: the simulation ends at t = 0.5 s: input u = 1000"),
        "{line:?}"
    );
    assert_eq!(terminated(&s), 1);
    assert_eq!(s.last_successful_time(), (OK, 0.5));
    assert_eq!(s.real(Y), y, "outputs keep their last values");
    assert_eq!(unsafe { fmi2SetFMUstate(s.c, saved) }, OK);
    assert_eq!(terminated(&s), 0);
    // The end is not kept past the restore: a plain discard then does not end anything.
    assert_eq!(s.set_real(U, 2.0 * lag::U_DISCARD), OK);
    assert_eq!(s.step(0.5, 0.5), DISCARD);
    assert_eq!(terminated(&s), 0);
    assert_eq!(unsafe { fmi2SetFMUstate(s.c, saved) }, OK);
    assert_eq!(unsafe { fmi2FreeFMUstate(s.c, &mut saved) }, OK);
    assert_eq!(s.set_real(U, 2.0 * lag::U_END), OK);
    assert_eq!(s.step(0.5, 0.5), DISCARD);
    assert_eq!(terminated(&s), 1);
    assert_eq!(unsafe { fmi2Terminate(s.c) }, OK);
    assert_eq!(terminated(&s), 0);
    s.log.take();
    // After a reset and a new start the end is forgotten (the status may be asked only while
    // stepping).
    assert_eq!(unsafe { fmi2Reset(s.c) }, OK);
    s.initialise(0.0);
    assert_eq!(terminated(&s), 0);
    s.no_lines();
}

#[test]
fn status_kinds_without_an_answer_are_discards_and_stepping_goes_on() {
    let s = initialised();
    assert_eq!(s.step(0.0, 0.1), OK);
    let mut status = OK;
    let got = unsafe { fmi2GetStatus(s.c, fmi2StatusKind_fmi2DoStepStatus, &mut status) };
    s.expect(
        DISCARD,
        got,
        "fmi2GetStatus",
        "never runs a step asynchronously",
    );
    let mut text: fmi2String = ptr::null();
    let got = unsafe { fmi2GetStringStatus(s.c, fmi2StatusKind_fmi2PendingStatus, &mut text) };
    s.expect(DISCARD, got, "fmi2GetStringStatus", "status kind");
    let mut n = 0;
    let got = unsafe { fmi2GetIntegerStatus(s.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut n) };
    s.expect(DISCARD, got, "fmi2GetIntegerStatus", "status kind");
    let mut t = 0.0;
    let got = unsafe { fmi2GetRealStatus(s.c, fmi2StatusKind_fmi2Terminated, &mut t) };
    s.expect(DISCARD, got, "fmi2GetRealStatus", "status kind");
    assert_eq!(
        s.step(0.1, 0.1),
        OK,
        "a discarded status query leaves StepComplete"
    );
    assert_eq!(s.last_successful_time(), (OK, 0.2));
    let got = unsafe { fmi2GetStatus(s.c, fmi2StatusKind_fmi2DoStepStatus, ptr::null_mut()) };
    s.expect(ERROR, got, "fmi2GetStatus", "value is NULL");
}

#[test]
fn unsupported_functions_say_so() {
    let cases: [(Function, &str); 4] = [
        (
            Function::GetDirectionalDerivative,
            "providesDirectionalDerivative",
        ),
        (Function::SetRealInputDerivatives, "canInterpolateInputs"),
        (
            Function::GetRealOutputDerivatives,
            "maxOutputDerivativeOrder",
        ),
        (Function::CancelStep, "asynchronously"),
    ];
    for (f, why) in cases {
        let s = initialised();
        s.expect(ERROR, call(&s, f), f.c_name(), why);
    }
}

#[test]
fn debug_logging_filters_warnings_and_discards_but_never_errors() {
    // Logging off at instantiation: warnings and discards are silent, errors are not.
    let s = Slave::try_new(guid(), false).unwrap();
    s.initialise(0.0);
    assert_eq!(s.set_real(U, 2.0 * lag::U_DISCARD), OK);
    assert_eq!(s.step(0.0, 0.1), DISCARD);
    s.no_lines();
    s.expect(ERROR, s.step(0.0, 0.1), "fmi2DoStep", "StepFailed");

    // Only warnings asked for: errors still come.
    let s = initialised();
    assert_eq!(s.set_debug_logging(true, &["logStatusWarning"]), OK);
    s.expect(ERROR, s.get_real(99).0, "fmi2GetReal", "unknown");

    // All off, or errors off by name (which is answered with a warning saying they stay
    // on): errors still come.
    let s = initialised();
    assert_eq!(s.set_debug_logging(false, &[]), OK);
    s.expect(ERROR, s.get_real(99).0, "fmi2GetReal", "unknown");
    let s = initialised();
    let got = s.set_debug_logging(false, &["logStatusError", "logStatusFatal"]);
    s.expect(
        WARNING,
        got,
        "fmi2SetDebugLogging",
        "logStatusError, logStatusFatal stay on",
    );
    s.expect(ERROR, s.get_real(99).0, "fmi2GetReal", "unknown");

    // A discard is logged under logStatusDiscard, and only when that category is on.
    let s = initialised();
    assert_eq!(s.set_debug_logging(true, &["logStatusWarning"]), OK);
    assert_eq!(s.set_real(U, 2.0 * lag::U_DISCARD), OK);
    assert_eq!(s.step(0.0, 0.1), DISCARD);
    s.no_lines();
    let s = initialised();
    assert_eq!(s.set_debug_logging(true, &["logStatusDiscard"]), OK);
    assert_eq!(s.set_real(U, 2.0 * lag::U_DISCARD), OK);
    s.expect(DISCARD, s.step(0.0, 0.1), "fmi2DoStep", "100 percent");
}

#[test]
fn unknown_log_categories_warn_and_the_known_ones_apply() {
    for unknown in ["logEvents", "logStatusPending"] {
        let s = Slave::try_new(guid(), false).unwrap();
        s.initialise(0.0);
        let got = s.set_debug_logging(true, &[unknown, "logStatusDiscard"]);
        s.expect(WARNING, got, "fmi2SetDebugLogging", unknown);
        assert_eq!(s.set_real(U, 2.0 * lag::U_DISCARD), OK);
        s.expect(DISCARD, s.step(0.0, 0.1), "fmi2DoStep", "100 percent");
        assert_eq!(unsafe { fmi2Terminate(s.c) }, OK, "the instance lives on");
    }
    // The warning is logged even when the request leaves warnings off.
    let s = initialised();
    let got = s.set_debug_logging(true, &["logEvents"]);
    s.expect(WARNING, got, "fmi2SetDebugLogging", "logEvents");
    // A name that is not UTF-8 names no category either: the same warning, and the instance
    // lives on (an error would have ended it).
    let s = initialised();
    let bad = c"log\xffEvents";
    let names = [bad.as_ptr(), c"logStatusDiscard".as_ptr()];
    let got = unsafe { fmi2SetDebugLogging(s.c, 1, names.len(), names.as_ptr()) };
    s.expect(WARNING, got, "fmi2SetDebugLogging", "log\u{fffd}Events");
    assert_eq!(s.step(0.0, 0.1), OK, "the instance lives on");
}

fn get_state(s: &Slave, state: &mut fmi2FMUstate) {
    assert_eq!(unsafe { fmi2GetFMUstate(s.c, state) }, OK);
    assert!(!state.is_null());
}

#[test]
fn fmu_state_round_trip_restores_model_time_and_machine_state() {
    let s = initialised();
    assert_eq!(s.step(0.0, 0.5), OK);
    let (y, t) = (s.real(Y), 0.5);
    let mut saved = ptr::null_mut();
    get_state(&s, &mut saved);
    let first = saved;
    assert_eq!(s.step(t, 0.5), OK);
    get_state(&s, &mut saved);
    assert_eq!(saved, first, "an existing state is overwritten in place");
    let (y_later, t_later) = (s.real(Y), t + 0.5);
    assert_eq!(s.step(t_later, 0.5), OK);
    assert_eq!(unsafe { fmi2Terminate(s.c) }, OK);

    assert_eq!(unsafe { fmi2SetFMUstate(s.c, saved) }, OK);
    assert_eq!(s.real(Y), y_later);
    assert_eq!(s.last_successful_time(), (OK, t_later));
    assert_eq!(s.step(t_later, 0.5), OK, "StepComplete again");
    assert!(y != y_later);

    assert_eq!(unsafe { fmi2FreeFMUstate(s.c, &mut saved) }, OK);
    assert!(saved.is_null());
    s.no_lines();
}

#[test]
fn fmu_state_recovers_from_error() {
    let s = initialised();
    let mut saved = ptr::null_mut();
    get_state(&s, &mut saved);
    assert_eq!(s.step(3.0, 0.1), ERROR);
    s.log.take();
    assert_eq!(unsafe { fmi2SetFMUstate(s.c, saved) }, OK);
    assert_eq!(s.step(0.0, 0.1), OK);
    assert_eq!(unsafe { fmi2FreeFMUstate(s.c, &mut saved) }, OK);
}

/// A pointer that is no live state of this FMU (freed already, or the address of the
/// master's own variable where the state itself is due) is refused before it is followed,
/// by every function that takes one, and nothing is freed or written.
#[test]
fn a_state_this_fmu_did_not_make_or_freed_is_refused_not_followed() {
    let s = initialised();
    let mut saved = ptr::null_mut();
    get_state(&s, &mut saved);
    let mut stale = saved;
    assert_eq!(unsafe { fmi2FreeFMUstate(s.c, &mut saved) }, OK);
    let got = unsafe { fmi2FreeFMUstate(s.c, &mut stale) };
    s.expect(ERROR, got, "fmi2FreeFMUstate", "freed");
    assert!(!stale.is_null(), "the master's pointer is left as it was");

    // A state made after the free (which may take the freed one's memory) is no target for
    // the stale copy: neither freed nor overwritten through it.
    let s = initialised();
    assert_eq!(s.step(0.0, 0.5), OK);
    let mut newer = ptr::null_mut();
    get_state(&s, &mut newer);
    assert_ne!(newer, stale, "a handle is never handed out twice");
    let got = unsafe { fmi2FreeFMUstate(s.c, &mut stale) };
    s.expect(ERROR, got, "fmi2FreeFMUstate", "freed");
    let s = initialised();
    let got = unsafe { fmi2GetFMUstate(s.c, &mut stale) };
    s.expect(ERROR, got, "fmi2GetFMUstate", "freed");
    let s = initialised();
    assert_eq!(unsafe { fmi2SetFMUstate(s.c, newer) }, OK);
    assert_eq!(
        s.last_successful_time(),
        (OK, 0.5),
        "the newer state is intact"
    );
    assert_eq!(unsafe { fmi2FreeFMUstate(s.c, &mut newer) }, OK);
    s.no_lines();

    let s = initialised();
    let mut live = ptr::null_mut();
    get_state(&s, &mut live);
    let mut foreign: fmi2FMUstate = (&mut live as *mut fmi2FMUstate).cast();
    let got = unsafe { fmi2FreeFMUstate(s.c, &mut foreign) };
    s.expect(ERROR, got, "fmi2FreeFMUstate", "not a state this FMU made");
    let s = initialised();
    let got = unsafe { fmi2SetFMUstate(s.c, foreign) };
    s.expect(ERROR, got, "fmi2SetFMUstate", "not a state this FMU made");
    let s = initialised();
    let mut size = 0;
    let got = unsafe { fmi2SerializedFMUstateSize(s.c, foreign, &mut size) };
    s.expect(
        ERROR,
        got,
        "fmi2SerializedFMUstateSize",
        "not a state this FMU made",
    );
    let s = initialised();
    let mut buffer = [0u8; 64];
    let got = unsafe { fmi2SerializeFMUstate(s.c, foreign, buffer.as_mut_ptr().cast(), 64) };
    s.expect(
        ERROR,
        got,
        "fmi2SerializeFMUstate",
        "not a state this FMU made",
    );
    assert_eq!(buffer, [0u8; 64]);
    let s = initialised();
    let got = unsafe { fmi2GetFMUstate(s.c, &mut foreign) };
    s.expect(ERROR, got, "fmi2GetFMUstate", "not a state this FMU made");

    // The state itself where the address of a pointer to it is due (fmusim 0.0.39's
    // fmi2FreeFMUstate): refused, not read as a pointer.
    let s = initialised();
    let state_as_slot: *mut fmi2FMUstate = live.cast();
    let got = unsafe { fmi2FreeFMUstate(s.c, state_as_slot) };
    s.expect(
        ERROR,
        got,
        "fmi2FreeFMUstate",
        "where the address of a pointer",
    );
    let s = initialised();
    let got = unsafe { fmi2GetFMUstate(s.c, state_as_slot) };
    s.expect(
        ERROR,
        got,
        "fmi2GetFMUstate",
        "where the address of a pointer",
    );
    let s = initialised();
    let bytes = [0u8; 8];
    let got = unsafe { fmi2DeSerializeFMUstate(s.c, bytes.as_ptr().cast(), 8, state_as_slot) };
    s.expect(
        ERROR,
        got,
        "fmi2DeSerializeFMUstate",
        "where the address of a pointer",
    );

    // the live state itself is untouched by all of it and frees once
    let s = initialised();
    assert_eq!(unsafe { fmi2SetFMUstate(s.c, live) }, OK);
    assert_eq!(unsafe { fmi2FreeFMUstate(s.c, &mut live) }, OK);
    assert!(live.is_null());
    s.no_lines();
}

fn serialize(s: &Slave, state: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(s.c, state, &mut size) },
        OK
    );
    let mut bytes = vec![0u8; size];
    let got = unsafe { fmi2SerializeFMUstate(s.c, state, bytes.as_mut_ptr().cast(), size) };
    assert_eq!(got, OK);
    bytes
}

/// The size a master gives is what it knows to be enough: any larger one, `usize::MAX`
/// included, serializes the state into the buffer's start.
#[test]
fn a_serialization_buffer_may_be_stated_larger_than_it_is() {
    let s = initialised();
    assert_eq!(s.step(0.0, 0.3), OK);
    let mut saved = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(s.c, &mut saved) }, OK);
    let exact = serialize(&s, saved);
    let mut bytes = vec![0u8; exact.len()];
    let got = unsafe { fmi2SerializeFMUstate(s.c, saved, bytes.as_mut_ptr().cast(), usize::MAX) };
    assert_eq!(got, OK);
    assert_eq!(bytes, exact);
    assert_eq!(unsafe { fmi2FreeFMUstate(s.c, &mut saved) }, OK);
    s.no_lines();
}

fn deserialize(s: &Slave, bytes: &[u8], state: &mut fmi2FMUstate) -> fmi2Status {
    unsafe { fmi2DeSerializeFMUstate(s.c, bytes.as_ptr().cast(), bytes.len(), state) }
}

#[test]
fn serialized_state_moves_between_instances_exactly() {
    let a = initialised();
    assert_eq!(a.set_real(GAIN, 2.5), OK);
    assert_eq!(a.step(0.0, 0.3), OK);
    let mut saved = ptr::null_mut();
    get_state(&a, &mut saved);
    let bytes = serialize(&a, saved);

    let b = slave();
    let mut restored = ptr::null_mut();
    assert_eq!(deserialize(&b, &bytes, &mut restored), OK);
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, restored) }, OK);
    assert_eq!(b.real(GAIN), 2.5);
    assert_eq!(b.last_successful_time(), (OK, 0.3));
    assert_eq!(a.step(0.3, 0.2), OK);
    assert_eq!(b.step(0.3, 0.2), OK, "StepComplete came along");
    assert_eq!(a.real(Y).to_bits(), b.real(Y).to_bits());
    unsafe {
        fmi2FreeFMUstate(a.c, &mut saved);
        fmi2FreeFMUstate(b.c, &mut restored);
    }
    a.no_lines();
    b.no_lines();
}

#[test]
fn truncated_or_corrupted_serialized_state_is_refused() {
    let s = initialised();
    let mut saved = ptr::null_mut();
    get_state(&s, &mut saved);
    let bytes = serialize(&s, saved);
    unsafe { fmi2FreeFMUstate(s.c, &mut saved) };

    let s = initialised();
    let mut out = ptr::null_mut();
    let got = deserialize(&s, &bytes[..bytes.len() - 1], &mut out);
    s.expect(ERROR, got, "fmi2DeSerializeFMUstate", "declares");
    assert!(out.is_null());

    let s = initialised();
    let got = deserialize(&s, &bytes[..10], &mut out);
    s.expect(ERROR, got, "fmi2DeSerializeFMUstate", "truncated");

    let s = initialised();
    let mut corrupted = bytes.clone();
    let last = corrupted.len() - 1;
    corrupted[last] ^= 0x01;
    let got = deserialize(&s, &corrupted, &mut out);
    s.expect(ERROR, got, "fmi2DeSerializeFMUstate", "checksum");

    let s = initialised();
    get_state(&s, &mut saved);
    let mut short = vec![0u8; bytes.len() - 1];
    let got = unsafe { fmi2SerializeFMUstate(s.c, saved, short.as_mut_ptr().cast(), short.len()) };
    s.expect(ERROR, got, "fmi2SerializeFMUstate", "size");
    unsafe { fmi2FreeFMUstate(s.c, &mut saved) };
}

#[test]
fn serializing_into_a_larger_buffer_writes_the_state_at_its_start() {
    let s = initialised();
    assert_eq!(s.step(0.0, 0.4), OK);
    let mut saved = ptr::null_mut();
    get_state(&s, &mut saved);
    let exact = serialize(&s, saved);
    let mut larger = vec![0xAAu8; exact.len() + 17];
    let got =
        unsafe { fmi2SerializeFMUstate(s.c, saved, larger.as_mut_ptr().cast(), larger.len()) };
    assert_eq!(got, OK);
    assert_eq!(larger[..exact.len()], exact[..]);
    s.no_lines();
    // Deserialization stays exact: the state's own length, not the buffer's.
    let mut restored = ptr::null_mut();
    let got = deserialize(&s, &larger, &mut restored);
    s.expect(ERROR, got, "fmi2DeSerializeFMUstate", "declares");
    let s = initialised();
    assert_eq!(deserialize(&s, &exact, &mut restored), OK);
    assert_eq!(unsafe { fmi2SetFMUstate(s.c, restored) }, OK);
    assert_eq!(s.last_successful_time(), (OK, 0.4));
    unsafe {
        fmi2FreeFMUstate(s.c, &mut saved);
        fmi2FreeFMUstate(s.c, &mut restored);
    }
}

/// A build with another table has another GUID (it is derived from the description), and a
/// state sealed under another GUID is refused.
#[test]
fn a_state_of_another_build_is_refused() {
    let s = initialised();
    let slave = fmi2_export::slave::Slave::<Lag>::new().unwrap();
    let xml = fmi2_export::description::model_description_xml::<Lag>().unwrap();
    let other_build = fmi2_export::description::uuid_of(&xml.replace("Gain k", "Gain K"));
    assert_ne!(other_build, guid());
    let bytes = fmi2_export::envelope::seal(&other_build, &slave).unwrap();
    let mut restored = ptr::null_mut();
    let got = deserialize(&s, &bytes, &mut restored);
    s.expect(
        ERROR,
        got,
        "fmi2DeSerializeFMUstate",
        "belongs to model GUID",
    );
    assert!(restored.is_null());
}

#[test]
fn freeing_a_null_fmu_state_pointer_is_ignored() {
    let s = initialised();
    assert_eq!(unsafe { fmi2FreeFMUstate(s.c, ptr::null_mut()) }, OK);
    let mut none: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2FreeFMUstate(s.c, &mut none) }, OK);
    s.no_lines();
    assert_eq!(s.step(0.0, 0.1), OK);
}

#[test]
fn initialization_mode_reads_follow_what_was_set() {
    let s = slave();
    assert_eq!(s.set_real(Y0, 0.5), OK);
    assert_eq!(s.set_real(TAU, 4.0), OK);
    assert_eq!(s.setup(0.0), OK);
    assert_eq!(s.enter(), OK);
    assert_eq!(s.real(Y), 0.5, "set before Initialization Mode");
    assert_eq!(s.real(RATE), 0.25);
    assert_eq!(s.set_real(Y0, -0.75), OK);
    assert_eq!(s.real(Y), -0.75, "set in Initialization Mode");
    assert_eq!(s.real(THETA), -0.75);
    assert_eq!(s.exit(), OK);
    assert_eq!(s.real(Y), -0.75);
    assert_eq!(s.step(0.0, 1.0), OK);
    let expected = lag::lag_step(-0.75, s.real(GAIN) * s.real(U), 4.0, 1.0, true, 10);
    assert_eq!(s.real(Y), expected);
    s.no_lines();
}

#[test]
fn a_failing_initial_computation_fails_the_get_that_needed_it() {
    let s = slave_in(State::InitializationMode);
    assert_eq!(s.set_real(Y0, 2.0 * lag::Y0_MAX), OK);
    s.expect(ERROR, s.get_real(Y).0, "fmi2GetReal", "is beyond");
    s.expect(ERROR, s.exit(), "fmi2ExitInitializationMode", "state Error");
    // A get that needs no recomputation (nothing set since) succeeds without a second run.
    let s = slave_in(State::InitializationMode);
    assert_eq!(s.real(Y), s.real(Y0));
    assert_eq!(s.exit(), OK);
    s.no_lines();
}

#[test]
fn stop_time_is_enforced_with_the_documented_tolerance() {
    // An accumulating master: 0.1 added ten times is 0.9999999999999999, then one more step
    // whose end rounds past 1 by far less than the tolerance.
    let s = slave();
    assert_eq!(s.setup_until(0.0, 1.0), OK);
    assert_eq!(s.enter(), OK);
    assert_eq!(s.exit(), OK);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(s.step(t, 0.1), OK, "t = {t}");
        t += 0.1;
    }
    assert!(t != 1.0, "the accumulated clock is not exactly 1: {t}");
    s.expect(ERROR, s.step(t, 0.1), "fmi2DoStep", "past stopTime 1 s");

    // The last step ends within 1e-9·max(|stop|, 1 s) of stopTime: accepted; beyond: refused.
    let stop = 1000.0;
    for (overshoot, status) in [(0.5, OK), (2.0, ERROR)] {
        let s = slave();
        assert_eq!(s.setup_until(0.0, stop), OK);
        assert_eq!(s.enter(), OK);
        assert_eq!(s.exit(), OK);
        let got = s.step(0.0, stop * (1.0 + overshoot * TIME_TOLERANCE));
        assert_eq!(got, status, "overshoot {overshoot}e-9");
        s.log.take();
    }

    // Without a defined stopTime any step is fine; Reset forgets the stop time.
    let s = slave();
    assert_eq!(s.setup_until(0.0, 0.5), OK);
    assert_eq!(unsafe { fmi2Reset(s.c) }, OK);
    s.initialise(0.0);
    assert_eq!(s.step(0.0, 10.0), OK);
    s.no_lines();
}
