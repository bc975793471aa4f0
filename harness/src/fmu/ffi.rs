//! The C side of FMI 2.0 Co-Simulation as this master calls it: our own minimal type
//! definitions (FMI 2.0 §2.1) and the table of every `fmi2*` function, resolved once at load.
//!
//! Own definitions rather than `fmi-sys`: the subset is small. The variadic logger FMI 2.0
//! requires is the C shim `logger.c` (stable Rust cannot define a variadic function), which
//! formats the message and forwards it to a plain [`Forward`] function in Rust.

use std::ffi::{c_char, c_int, c_uint, c_void};

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type ValueReference = c_uint;
pub type Status = c_int;
pub type Boolean = c_int;
pub type Str = *const c_char;

pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
pub const PENDING: Status = 5;

/// `fmi2CoSimulation` of `fmi2Type`.
pub const CO_SIMULATION: c_int = 1;
pub const FALSE: Boolean = 0;
pub const TRUE: Boolean = 1;

/// `fmi2CallbackLogger` (FMI 2.0 §2.1.5): `message` is a printf format for the arguments after it.
pub type Logger = unsafe extern "C" fn(ComponentEnvironment, Str, Status, Str, Str, ...);
/// What the C logger shim calls with the message formatted (bounded, a cut marked).
pub type Forward = unsafe extern "C" fn(ComponentEnvironment, Str, Status, Str, Str);
pub type AllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type FreeMemory = unsafe extern "C" fn(*mut c_void);
pub type StepFinished = unsafe extern "C" fn(ComponentEnvironment, Status);

/// `fmi2CallbackFunctions`; must stay at one address for the instance's life.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Logger,
    pub allocate_memory: AllocateMemory,
    pub free_memory: FreeMemory,
    pub step_finished: Option<StepFinished>,
    pub component_environment: ComponentEnvironment,
}

extern "C" {
    /// The shim's logger, given to every instance (`logger.c`).
    pub fn ghv_fmi2_logger(
        env: ComponentEnvironment,
        instance: Str,
        status: Status,
        category: Str,
        message: Str,
        ...
    );
    /// Registers the function the shim forwards formatted messages to.
    pub fn ghv_logger_forward_to(forward: Forward);
    /// The C library's allocator, as the standard expects for `allocateMemory`.
    pub fn calloc(n: usize, size: usize) -> *mut c_void;
    pub fn free(p: *mut c_void);
}

pub type InstantiateFn = unsafe extern "C" fn(
    Str,
    c_int,
    Str,
    Str,
    *const CallbackFunctions,
    Boolean,
    Boolean,
) -> Component;
pub type ComponentFn = unsafe extern "C" fn(Component) -> Status;
pub type FreeInstanceFn = unsafe extern "C" fn(Component);
pub type SetupExperimentFn =
    unsafe extern "C" fn(Component, Boolean, f64, f64, Boolean, f64) -> Status;
pub type GetRealFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut f64) -> Status;
pub type SetRealFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const f64) -> Status;
pub type GetIntFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut c_int) -> Status;
pub type SetIntFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const c_int) -> Status;
pub type GetStringFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut Str) -> Status;
pub type SetStringFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const Str) -> Status;
pub type DoStepFn = unsafe extern "C" fn(Component, f64, f64, Boolean) -> Status;
/// `fmi2StatusKind`.
pub type StatusKind = c_int;
pub const DO_STEP_STATUS: StatusKind = 0;
pub const LAST_SUCCESSFUL_TIME: StatusKind = 2;
pub const TERMINATED: StatusKind = 3;
pub type GetStatusFn = unsafe extern "C" fn(Component, StatusKind, *mut Status) -> Status;
pub type GetRealStatusFn = unsafe extern "C" fn(Component, StatusKind, *mut f64) -> Status;
pub type GetBooleanStatusFn = unsafe extern "C" fn(Component, StatusKind, *mut Boolean) -> Status;
/// `fmi2FMUstate`: an opaque pointer owned by the FMU.
pub type FmuState = *mut c_void;
pub type GetFmuStateFn = unsafe extern "C" fn(Component, *mut FmuState) -> Status;
pub type SetFmuStateFn = unsafe extern "C" fn(Component, FmuState) -> Status;
pub type FreeFmuStateFn = unsafe extern "C" fn(Component, *mut FmuState) -> Status;
pub type SerializedSizeFn = unsafe extern "C" fn(Component, FmuState, *mut usize) -> Status;
pub type SerializeFn = unsafe extern "C" fn(Component, FmuState, *mut u8, usize) -> Status;
pub type DeSerializeFn = unsafe extern "C" fn(Component, *const u8, usize, *mut FmuState) -> Status;

/// Every function an FMI 2.0 Co-Simulation FMU must export (FMI 2.0 §2.1 and §4.2). All are
/// resolved at load so that an incomplete binary is rejected before anything runs, as other
/// masters (FMPy) do; the ones this master never calls are only checked for presence.
pub const REQUIRED_SYMBOLS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The functions this master calls, as typed pointers.
#[derive(Clone, Copy)]
pub struct Functions {
    pub instantiate: InstantiateFn,
    pub free_instance: FreeInstanceFn,
    pub setup_experiment: SetupExperimentFn,
    pub enter_initialization_mode: ComponentFn,
    pub exit_initialization_mode: ComponentFn,
    pub terminate: ComponentFn,
    pub get_real: GetRealFn,
    pub set_real: SetRealFn,
    pub get_integer: GetIntFn,
    pub set_integer: SetIntFn,
    pub get_boolean: GetIntFn,
    pub set_boolean: SetIntFn,
    pub get_string: GetStringFn,
    pub set_string: SetStringFn,
    pub do_step: DoStepFn,
    pub cancel_step: ComponentFn,
    pub get_status: GetStatusFn,
    pub get_real_status: GetRealStatusFn,
    pub get_boolean_status: GetBooleanStatusFn,
    pub get_fmu_state: GetFmuStateFn,
    pub set_fmu_state: SetFmuStateFn,
    pub free_fmu_state: FreeFmuStateFn,
    pub serialized_fmu_state_size: SerializedSizeFn,
    pub serialize_fmu_state: SerializeFn,
    pub de_serialize_fmu_state: DeSerializeFn,
}

/// The standard's name of a status, for messages.
pub fn status_name(status: Status) -> &'static str {
    match status {
        OK => "fmi2OK",
        WARNING => "fmi2Warning",
        DISCARD => "fmi2Discard",
        ERROR => "fmi2Error",
        FATAL => "fmi2Fatal",
        PENDING => "fmi2Pending",
        _ => "an unknown status",
    }
}
