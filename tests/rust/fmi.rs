//! Raw C access to the project's two FMU libraries, for the reliability tests that must pass
//! what no safe master would (NULL pointers, unknown references, calls out of order): every
//! `fmi2*` symbol resolved from the `.so` that `cargo build --release --workspace` put beside
//! the CLI binary, and a logger that records each line per instance.
//!
//! Module `fmi` of the system tests' library, shared by the reliability test binaries.

use fmi2_export::machine::Status;
use fmi2_export::{Model, ModelInfo, Value};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

pub type Component = *mut c_void;
pub type FmuState = *mut c_void;
pub type Str = *const c_char;
pub type Vr = c_uint;

/// `fmi2CallbackLogger` without its variadic tail: on the System V x86-64 ABI a variadic caller
/// passes the fixed arguments as for this signature, and the export layer formats `message`
/// itself (see `harness/src/fmu/ffi.rs`).
pub type Logger = unsafe extern "C" fn(*mut c_void, Str, c_int, Str, Str);

#[repr(C)]
pub struct Callbacks {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

/// One logged line.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub status: c_int,
    pub category: String,
    pub message: String,
}

/// Where an instance's logger writes; its address is the instance's `componentEnvironment`.
#[derive(Default)]
pub struct Sink(pub Mutex<Vec<Line>>);

impl Sink {
    pub fn take(&self) -> Vec<Line> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }
}

fn text(p: Str) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: the FMU passes NUL-terminated strings valid during the callback.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

unsafe extern "C" fn record(env: *mut c_void, _name: Str, status: c_int, cat: Str, msg: Str) {
    // SAFETY: `env` is the `Sink` boxed beside the instance for its whole life.
    let sink = unsafe { &*(env as *const Sink) };
    sink.0.lock().unwrap().push(Line {
        status,
        category: text(cat),
        message: text(msg),
    });
}

/// The callback block for `sink` (with the C allocator, which these FMUs never use).
pub fn callbacks(sink: &Sink) -> Box<Callbacks> {
    extern "C" {
        fn calloc(n: usize, size: usize) -> *mut c_void;
        fn free(p: *mut c_void);
    }
    Box::new(Callbacks {
        logger: Some(record),
        allocate_memory: Some(calloc),
        free_memory: Some(free),
        step_finished: None,
        component_environment: sink as *const Sink as *mut c_void,
    })
}

/// The status a C call returned, `None` for a value outside `fmi2Status`.
pub fn status(s: c_int) -> Option<Status> {
    [
        Status::Ok,
        Status::Warning,
        Status::Discard,
        Status::Error,
        Status::Fatal,
    ]
    .get(usize::try_from(s).ok()?)
    .copied()
}

type C = Component;
type R = c_int;

/// Every `fmi2*` function of the common and Co-Simulation API.
pub struct Api {
    pub get_types_platform: unsafe extern "C" fn() -> Str,
    pub get_version: unsafe extern "C" fn() -> Str,
    pub set_debug_logging: unsafe extern "C" fn(C, c_int, usize, *const Str) -> R,
    pub instantiate:
        unsafe extern "C" fn(Str, c_int, Str, Str, *const Callbacks, c_int, c_int) -> C,
    pub free_instance: unsafe extern "C" fn(C),
    pub setup_experiment: unsafe extern "C" fn(C, c_int, f64, f64, c_int, f64) -> R,
    pub enter_initialization_mode: unsafe extern "C" fn(C) -> R,
    pub exit_initialization_mode: unsafe extern "C" fn(C) -> R,
    pub terminate: unsafe extern "C" fn(C) -> R,
    pub reset: unsafe extern "C" fn(C) -> R,
    pub get_real: unsafe extern "C" fn(C, *const Vr, usize, *mut f64) -> R,
    pub get_integer: unsafe extern "C" fn(C, *const Vr, usize, *mut c_int) -> R,
    pub get_boolean: unsafe extern "C" fn(C, *const Vr, usize, *mut c_int) -> R,
    pub get_string: unsafe extern "C" fn(C, *const Vr, usize, *mut Str) -> R,
    pub set_real: unsafe extern "C" fn(C, *const Vr, usize, *const f64) -> R,
    pub set_integer: unsafe extern "C" fn(C, *const Vr, usize, *const c_int) -> R,
    pub set_boolean: unsafe extern "C" fn(C, *const Vr, usize, *const c_int) -> R,
    pub set_string: unsafe extern "C" fn(C, *const Vr, usize, *const Str) -> R,
    pub get_fmu_state: unsafe extern "C" fn(C, *mut FmuState) -> R,
    pub set_fmu_state: unsafe extern "C" fn(C, FmuState) -> R,
    pub free_fmu_state: unsafe extern "C" fn(C, *mut FmuState) -> R,
    pub serialized_fmu_state_size: unsafe extern "C" fn(C, FmuState, *mut usize) -> R,
    pub serialize_fmu_state: unsafe extern "C" fn(C, FmuState, *mut u8, usize) -> R,
    pub de_serialize_fmu_state: unsafe extern "C" fn(C, *const u8, usize, *mut FmuState) -> R,
    pub get_directional_derivative:
        unsafe extern "C" fn(C, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> R,
    pub set_real_input_derivatives:
        unsafe extern "C" fn(C, *const Vr, usize, *const c_int, *const f64) -> R,
    pub get_real_output_derivatives:
        unsafe extern "C" fn(C, *const Vr, usize, *const c_int, *mut f64) -> R,
    pub do_step: unsafe extern "C" fn(C, f64, f64, c_int) -> R,
    pub cancel_step: unsafe extern "C" fn(C) -> R,
    pub get_status: unsafe extern "C" fn(C, c_int, *mut c_int) -> R,
    pub get_real_status: unsafe extern "C" fn(C, c_int, *mut f64) -> R,
    pub get_integer_status: unsafe extern "C" fn(C, c_int, *mut c_int) -> R,
    pub get_boolean_status: unsafe extern "C" fn(C, c_int, *mut c_int) -> R,
    pub get_string_status: unsafe extern "C" fn(C, c_int, *mut Str) -> R,
    // Dropped after every use of the pointers above: the `Api` lives in a static.
    _lib: libloading::Library,
}

/// The library of `identifier` that `cargo build --release --workspace` put in the folder of
/// the test binaries' parent (`target/release`, beside the CLI binary).
pub fn library_path(identifier: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let release = exe
        .ancestors()
        .nth(2)
        .expect("the test binary is in target/release/deps");
    let path = release.join(format!("lib{identifier}.so"));
    crate::assert_library_current(&path);
    path
}

impl Api {
    fn load(path: &Path) -> Api {
        // SAFETY: the project's own FMU library; its initialisers are Rust's.
        let lib = unsafe { libloading::Library::new(path) }.unwrap_or_else(|e| {
            panic!(
                "{}: {e} (run `cargo build --release --workspace` first)",
                path.display()
            )
        });
        macro_rules! sym {
            ($name:literal) => {
                // SAFETY: the type of each field is the FMI 2.0 signature of the name.
                *unsafe { lib.get(concat!($name, "\0").as_bytes()) }
                    .unwrap_or_else(|e| panic!("{}: {}: {e}", path.display(), $name))
            };
        }
        Api {
            get_types_platform: sym!("fmi2GetTypesPlatform"),
            get_version: sym!("fmi2GetVersion"),
            set_debug_logging: sym!("fmi2SetDebugLogging"),
            instantiate: sym!("fmi2Instantiate"),
            free_instance: sym!("fmi2FreeInstance"),
            setup_experiment: sym!("fmi2SetupExperiment"),
            enter_initialization_mode: sym!("fmi2EnterInitializationMode"),
            exit_initialization_mode: sym!("fmi2ExitInitializationMode"),
            terminate: sym!("fmi2Terminate"),
            reset: sym!("fmi2Reset"),
            get_real: sym!("fmi2GetReal"),
            get_integer: sym!("fmi2GetInteger"),
            get_boolean: sym!("fmi2GetBoolean"),
            get_string: sym!("fmi2GetString"),
            set_real: sym!("fmi2SetReal"),
            set_integer: sym!("fmi2SetInteger"),
            set_boolean: sym!("fmi2SetBoolean"),
            set_string: sym!("fmi2SetString"),
            get_fmu_state: sym!("fmi2GetFMUstate"),
            set_fmu_state: sym!("fmi2SetFMUstate"),
            free_fmu_state: sym!("fmi2FreeFMUstate"),
            serialized_fmu_state_size: sym!("fmi2SerializedFMUstateSize"),
            serialize_fmu_state: sym!("fmi2SerializeFMUstate"),
            de_serialize_fmu_state: sym!("fmi2DeSerializeFMUstate"),
            get_directional_derivative: sym!("fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: sym!("fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: sym!("fmi2GetRealOutputDerivatives"),
            do_step: sym!("fmi2DoStep"),
            cancel_step: sym!("fmi2CancelStep"),
            get_status: sym!("fmi2GetStatus"),
            get_real_status: sym!("fmi2GetRealStatus"),
            get_integer_status: sym!("fmi2GetIntegerStatus"),
            get_boolean_status: sym!("fmi2GetBooleanStatus"),
            get_string_status: sym!("fmi2GetStringStatus"),
            _lib: lib,
        }
    }
}

/// One of the project's FMUs: its library and, from its crate, the variable table and the
/// start values the XML is generated from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Plant,
    Controller,
}

impl Kind {
    pub const BOTH: [Kind; 2] = [Kind::Plant, Kind::Controller];

    pub fn info(self) -> &'static ModelInfo {
        match self {
            Kind::Plant => <ghv_plant::fmu::Plant as Model>::info(),
            Kind::Controller => <ghv_controller::fmu::Controller as Model>::info(),
        }
    }

    pub fn api(self) -> &'static Api {
        static APIS: [OnceLock<Api>; 2] = [const { OnceLock::new() }; 2];
        APIS[self as usize].get_or_init(|| Api::load(&library_path(self.info().model_identifier)))
    }

    /// A second copy of the library, loaded from another file: what a master gets that
    /// unpacks the same FMU twice (the loader shares a library only by its path). Its statics,
    /// the table of FMU states among them, are its own.
    pub fn second_copy(self) -> &'static Api {
        static APIS: [OnceLock<Api>; 2] = [const { OnceLock::new() }; 2];
        APIS[self as usize].get_or_init(|| {
            let dir = tempfile::tempdir().expect("a temporary folder");
            let original = library_path(self.info().model_identifier);
            let copy = dir.path().join(original.file_name().expect("a file name"));
            std::fs::copy(&original, &copy).expect("the library copies");
            // Mapped once loaded: the file and its folder may go.
            Api::load(&copy)
        })
    }

    /// Every variable's start value, as `fmi2Instantiate` holds it.
    pub fn starts(self) -> &'static [Value] {
        fn of<M: Model>() -> Vec<Value> {
            let m = M::instantiate().expect("the model instantiates");
            M::info()
                .variables
                .iter()
                .map(|v| m.get(v.vr).expect("every variable reads"))
                .collect()
        }
        static PLANT: OnceLock<Vec<Value>> = OnceLock::new();
        static CONTROLLER: OnceLock<Vec<Value>> = OnceLock::new();
        match self {
            Kind::Plant => PLANT.get_or_init(of::<ghv_plant::fmu::Plant>),
            Kind::Controller => CONTROLLER.get_or_init(of::<ghv_controller::fmu::Controller>),
        }
    }

    /// The GUID the binary expects (derived from the model description).
    pub fn guid(self) -> &'static str {
        match self {
            Kind::Plant => fmi2_export::description::guid::<ghv_plant::fmu::Plant>(),
            Kind::Controller => fmi2_export::description::guid::<ghv_controller::fmu::Controller>(),
        }
        .expect("the model description is valid")
    }

    /// The value reference of the variable `name`.
    pub fn vr(self, name: &str) -> Vr {
        self.info()
            .variable(name)
            .unwrap_or_else(|| panic!("{} has no variable {name}", self.info().model_name))
            .vr
    }
}

/// An instance made through the C API, with its logger; freed on drop.
pub struct Raw {
    pub kind: Kind,
    api: &'static Api,
    pub c: Component,
    pub sink: Box<Sink>,
    _callbacks: Box<Callbacks>,
}

impl Raw {
    /// A Co-Simulation instance with logging on; `None` if `fmi2Instantiate` returned NULL.
    pub fn new(kind: Kind, name: &str) -> Option<Raw> {
        Raw::new_in(kind, kind.api(), name)
    }

    /// [`Raw::new`] from the library `api` of `kind` (e.g. its [`Kind::second_copy`]).
    pub fn new_in(kind: Kind, api: &'static Api, name: &str) -> Option<Raw> {
        let sink = Box::new(Sink::default());
        let cb = callbacks(&sink);
        let name = std::ffi::CString::new(name).unwrap();
        let guid = std::ffi::CString::new(kind.guid()).unwrap();
        // SAFETY: valid strings and callbacks, which the returned `Raw` keeps alive.
        let c = unsafe {
            (api.instantiate)(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                c"file:///nonexistent".as_ptr(),
                &*cb,
                0,
                1,
            )
        };
        (!c.is_null()).then(|| Raw {
            kind,
            api,
            c,
            sink,
            _callbacks: cb,
        })
    }

    /// Takes ownership of a component made by a test's own `fmi2Instantiate` call with `cb`,
    /// whose environment is `sink`.
    pub fn from_parts(kind: Kind, c: Component, sink: Box<Sink>, cb: Box<Callbacks>) -> Raw {
        Raw {
            kind,
            api: kind.api(),
            c,
            sink,
            _callbacks: cb,
        }
    }

    pub fn api(&self) -> &'static Api {
        self.api
    }

    /// Setup at t = 0 without a stop time and Initialization Mode, each required to return
    /// fmi2OK.
    pub fn enter_initialization(&mut self) {
        let api = self.api();
        // SAFETY: live component; scalars only.
        unsafe {
            assert_eq!((api.setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!((api.enter_initialization_mode)(self.c), 0);
        }
    }

    /// [`Raw::enter_initialization`] and (after `init`, which may set start values) exit,
    /// required to return fmi2OK.
    pub fn initialise(&mut self, init: impl FnOnce(&mut Raw)) {
        self.enter_initialization();
        init(self);
        // SAFETY: live component.
        let s = unsafe { (self.api().exit_initialization_mode)(self.c) };
        assert_eq!(s, 0, "{:?}", self.sink.take());
    }

    pub fn get_reals(&self, vrs: &[Vr]) -> (Option<Status>, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: both buffers hold `vrs.len()` elements.
        let s = unsafe { (self.api().get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (status(s), out)
    }

    pub fn set_reals(&mut self, vrs: &[Vr], values: &[f64]) -> Option<Status> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both buffers hold `vrs.len()` elements.
        status(unsafe { (self.api().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) })
    }

    pub fn set_integer(&mut self, vr: Vr, value: i32) -> Option<Status> {
        // SAFETY: one-element buffers.
        status(unsafe { (self.api().set_integer)(self.c, &vr, 1, &value) })
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Option<Status> {
        // SAFETY: live component; scalars only.
        status(unsafe { (self.api().do_step)(self.c, t, h, 1) })
    }

    /// A new FMU state of this instance (`fmi2GetFMUstate` into a NULL slot), required OK.
    pub fn get_fmu_state(&self) -> FmuState {
        let mut state = std::ptr::null_mut();
        // SAFETY: live component; `state` is a NULL slot to fill.
        let s = unsafe { (self.api().get_fmu_state)(self.c, &mut state) };
        assert_eq!(status(s), Some(Status::Ok), "{:?}", self.sink.take());
        state
    }

    // The project's FMUs look a state up in their table of handles, never dereference it.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_fmu_state(&mut self, state: FmuState) -> Option<Status> {
        // SAFETY: live component; the FMU checks the handle.
        status(unsafe { (self.api().set_fmu_state)(self.c, state) })
    }

    /// `fmi2FreeFMUstate`, required OK.
    pub fn free_fmu_state(&self, mut state: FmuState) {
        // SAFETY: live component, a valid slot.
        let s = unsafe { (self.api().free_fmu_state)(self.c, &mut state) };
        assert_eq!(status(s), Some(Status::Ok), "{:?}", self.sink.take());
    }

    /// `state` serialized, both calls required OK.
    // The project's FMUs look a state up in their table of handles, never dereference it.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize_fmu_state(&self, state: FmuState) -> Vec<u8> {
        let api = self.api();
        let mut size = 0;
        // SAFETY: live component and state; a valid out-pointer; `bytes` holds `size` bytes.
        unsafe {
            assert_eq!((api.serialized_fmu_state_size)(self.c, state, &mut size), 0);
            let mut bytes = vec![0_u8; size];
            let s = (api.serialize_fmu_state)(self.c, state, bytes.as_mut_ptr(), size);
            assert_eq!(s, 0);
            bytes
        }
    }
}

impl Drop for Raw {
    fn drop(&mut self) {
        // SAFETY: live component, freed once.
        unsafe { (self.api().free_instance)(self.c) };
    }
}
