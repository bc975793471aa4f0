//! FMI 2.0 Co-Simulation export glue shared by both FMUs of ghv-fmi.
//!
//! # The seam
//!
//! A model implements the safe [`Model`] trait: a variable table ([`ModelInfo`]), start values
//! (`instantiate`), `get`/`set` by value reference, `compute_initial_values` and `do_step`. It
//! never sees a pointer, a status code or the call order. [`export_fmu!`] then emits every
//! `fmi2*` symbol of the common and Co-Simulation API for that type; each symbol is one call
//! into a generic function of [`ffi`], so the FMI logic exists once for all models. The same
//! table produces `modelDescription.xml` ([`description`]), so the XML and the code cannot
//! disagree.
//!
//! Layers, from C inwards:
//! - [`ffi`] (the only `unsafe` code): NULL checks, C arrays to slices, `catch_unwind` around
//!   every entry (a panic becomes `fmi2Fatal`), one log line per non-OK status through the
//!   master's logger, FMU-state pointers.
//! - [`machine`]: the standard's state table — for each function the set of states in which it
//!   is legal — and the sticky `fmi2Error`/`fmi2Fatal` transitions. An illegal call returns
//!   `fmi2Error` with a log line naming the function and the state.
//!
//!   | state | legal calls |
//!   |---|---|
//!   | Instantiated | setup experiment, enter initialisation, set (start values), FMU state, reset, free, debug logging |
//!   | InitializationMode | exit initialisation, get, set (`initial = exact` and inputs), FMU state, reset, free, debug logging |
//!   | StepComplete | do step (not past a defined `stopTime`), get, set (inputs, tunable parameters), status, terminate, FMU state, reset, free, debug logging |
//!   | StepFailed (after `fmi2Discard`) | get, status, terminate, FMU state, reset, free, debug logging |
//!   | Terminated | get, status, FMU state, reset, free, debug logging |
//!   | Error | get, FMU state (restoring one puts the instance in the state the snapshot saved), reset, free, debug logging |
//!   | Fatal | free only |
//!
//!   In Initialization Mode a get after a set first has the model compute its initial values
//!   again ([`Model::compute_initial_values`]), so outputs and calculated parameters are
//!   functions of what was set (§4.2.4); the exit computes them only if something changed.
//! - [`slave`]: the safe per-instance logic — argument checks (value references, types,
//!   settability by causality/variability/`initial` ([`rules`]), finite and in-range Reals, step
//!   size and communication point) and the model calls.
//! - [`logging`]: categories `logStatusWarning`, `logStatusDiscard`, `logStatusError`,
//!   `logStatusFatal` (the last two always on) and `logAll`, and the `fmi2SetDebugLogging`
//!   filter.
//! - [`envelope`]: the checked byte format of serialized FMU states (model GUID, length, CRC).
//! - [`description`]: `modelDescription.xml` and the GUID, derived from a hash of it, so the
//!   GUID changes whenever the contract does.
//!
//! Both FMUs write their variable tables with [`table`]'s builders and [`variable_table!`].
//!
//! # A further FMU
//!
//! The crate serves this workspace's FMUs, and a third one is made as they are:
//! 1. A plain-Rust crate with the model and a type implementing [`Model`] (its table with
//!    [`variable_table!`]); `examples/first_order_lag.rs` with `tests/common/lag.rs` is a
//!    complete small one.
//! 2. A `cdylib` crate that invokes [`export_fmu!`] once for that type, with
//!    `build = "../../fmi2-export/cdylib-build.rs"` (the path from that crate), so that the
//!    library exports the `fmi2*` symbols and nothing else.
//! 3. A test, with this crate's `testing` feature, that calls `testing::assert_committed_xml`
//!    on `modelDescription/<model_identifier>.xml` (written with `GHV_BLESS=1`), and
//!    `testing::check_table` and `testing::check_start_values` on the table.
//! 4. The archive: `modelDescription.xml` and the library as
//!    `binaries/linux64/<model_identifier>.so` (cargo names it `lib<crate name>.so`). The
//!    harness's `pack` writes the two FMUs of this project and is where a third one is added.
//!
//! The XML's `generationTool`, `author` and `version` are this project's.

pub mod description;
pub mod envelope;
pub mod ffi;
pub mod logging;
pub mod machine;
pub mod model;
pub mod rules;
pub mod slave;
pub mod table;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
mod units;

pub use model::*;

/// The raw FMI 2.0 C types the exported symbols use.
pub use fmi_sys::fmi2 as sys;

/// Exports every `fmi2*` function of the FMI 2.0 common and Co-Simulation API for a type that
/// implements [`Model`]. Invoke it once, in the crate that becomes the FMU's shared library,
/// and give that crate `build = "<path to>/fmi2-export/cdylib-build.rs"`, so that the library
/// exports these functions and no other.
#[macro_export]
macro_rules! export_fmu {
    ($t:ty) => {
        // SAFETY (every `unsafe` block below): each forwards the master's arguments unchanged
        // to the function of `ffi` with the same contract, FMI 2.0's for that symbol, which the
        // master calling the symbol keeps (the safety contract at the head of `ffi`).
        const _: () = {
            use $crate::ffi;
            use $crate::machine::Function;
            use $crate::sys::*;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
                ffi::get_types_platform()
            }

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
                ffi::get_version()
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                loggingOn: fmi2Boolean,
                nCategories: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::set_debug_logging::<$t>(c, loggingOn, nCategories, categories) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                instanceName: fmi2String,
                fmuType: fmi2Type,
                fmuGUID: fmi2String,
                fmuResourceLocation: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                loggingOn: fmi2Boolean,
            ) -> fmi2Component {
                unsafe {
                    ffi::instantiate::<$t>(
                        instanceName,
                        fmuType,
                        fmuGUID,
                        fmuResourceLocation,
                        functions,
                        visible,
                        loggingOn,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { ffi::free_instance::<$t>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                toleranceDefined: fmi2Boolean,
                tolerance: fmi2Real,
                startTime: fmi2Real,
                stopTimeDefined: fmi2Boolean,
                stopTime: fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    ffi::setup_experiment::<$t>(
                        c,
                        toleranceDefined,
                        tolerance,
                        startTime,
                        stopTimeDefined,
                        stopTime,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::enter_initialization_mode::<$t>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::exit_initialization_mode::<$t>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::terminate::<$t>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::reset::<$t>(c) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::get::<$t, ffi::Real>(c, vr, nvr, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { ffi::get::<$t, ffi::Integer>(c, vr, nvr, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::get::<$t, ffi::Boolean>(c, vr, nvr, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe {
                    ffi::strings::<$t, _>(c, Function::GetString, vr, nvr, value.cast_const())
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::set::<$t, ffi::Real>(c, vr, nvr, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { ffi::set::<$t, ffi::Integer>(c, vr, nvr, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { ffi::set::<$t, ffi::Boolean>(c, vr, nvr, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2String,
            ) -> fmi2Status {
                unsafe { ffi::strings::<$t, _>(c, Function::SetString, vr, nvr, value) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                FMUstate: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { ffi::get_fmu_state::<$t>(c, FMUstate) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                FMUstate: fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { ffi::set_fmu_state::<$t>(c, FMUstate) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                FMUstate: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { ffi::free_fmu_state::<$t>(c, FMUstate) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                FMUstate: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { ffi::serialized_fmu_state_size::<$t>(c, FMUstate, size) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                FMUstate: fmi2FMUstate,
                serializedState: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { ffi::serialize_fmu_state::<$t>(c, FMUstate, serializedState, size) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                serializedState: *const fmi2Byte,
                size: usize,
                FMUstate: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { ffi::de_serialize_fmu_state::<$t>(c, serializedState, size, FMUstate) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _vUnknown_ref: *const fmi2ValueReference,
                _nUnknown: usize,
                _vKnown_ref: *const fmi2ValueReference,
                _nKnown: usize,
                _dvKnown: *const fmi2Real,
                _dvUnknown: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    ffi::unsupported::<$t>(
                        c,
                        Function::GetDirectionalDerivative,
                        "providesDirectionalDerivative is false",
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *const fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    ffi::unsupported::<$t>(
                        c,
                        Function::SetRealInputDerivatives,
                        "canInterpolateInputs is false",
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    ffi::unsupported::<$t>(
                        c,
                        Function::GetRealOutputDerivatives,
                        "maxOutputDerivativeOrder is 0",
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                currentCommunicationPoint: fmi2Real,
                communicationStepSize: fmi2Real,
                noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
            ) -> fmi2Status {
                unsafe {
                    ffi::do_step::<$t>(
                        c,
                        currentCommunicationPoint,
                        communicationStepSize,
                        noSetFMUStatePriorToCurrentPoint,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe {
                    ffi::unsupported::<$t>(
                        c,
                        Function::CancelStep,
                        "canRunAsynchronuously is false",
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                value: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { ffi::status::<$t, _>(c, Function::GetStatus, s, value, ffi::no_answer) }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    ffi::status::<$t, _>(
                        c,
                        Function::GetRealStatus,
                        s,
                        value,
                        ffi::last_successful_time,
                    )
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe {
                    ffi::status::<$t, _>(c, Function::GetIntegerStatus, s, value, ffi::no_answer)
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe {
                    ffi::status::<$t, _>(c, Function::GetBooleanStatus, s, value, ffi::terminated)
                }
            }

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe {
                    ffi::status::<$t, _>(c, Function::GetStringStatus, s, value, ffi::no_answer)
                }
            }
        };
    };
}
