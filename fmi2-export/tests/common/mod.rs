//! A minimal C master for the export tests: the `fmi2*` symbols declared as a C master sees
//! them, a logger that records every line per instance, and a handle that frees its instance.
// Shared by several test binaries, each of which uses a different part.
#![allow(dead_code)]

use std::ffi::{c_void, CStr, CString};
use std::ptr;
use std::sync::Mutex;

pub use fmi2_export::sys::*;

unsafe extern "C" {
    pub fn fmi2GetTypesPlatform() -> *const std::ffi::c_char;
    pub fn fmi2GetVersion() -> *const std::ffi::c_char;
    pub fn fmi2SetDebugLogging(
        c: fmi2Component,
        on: fmi2Boolean,
        n: usize,
        categories: *const fmi2String,
    ) -> fmi2Status;
    pub fn fmi2Instantiate(
        name: fmi2String,
        ty: fmi2Type,
        guid: fmi2String,
        resources: fmi2String,
        functions: *const fmi2CallbackFunctions,
        visible: fmi2Boolean,
        logging_on: fmi2Boolean,
    ) -> fmi2Component;
    pub fn fmi2FreeInstance(c: fmi2Component);
    pub fn fmi2SetupExperiment(
        c: fmi2Component,
        tol_defined: fmi2Boolean,
        tol: fmi2Real,
        start: fmi2Real,
        stop_defined: fmi2Boolean,
        stop: fmi2Real,
    ) -> fmi2Status;
    pub fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status;
    pub fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status;
    pub fn fmi2Terminate(c: fmi2Component) -> fmi2Status;
    pub fn fmi2Reset(c: fmi2Component) -> fmi2Status;
    pub fn fmi2GetReal(c: fmi2Component, vr: *const u32, n: usize, v: *mut f64) -> fmi2Status;
    pub fn fmi2GetInteger(c: fmi2Component, vr: *const u32, n: usize, v: *mut i32) -> fmi2Status;
    pub fn fmi2GetBoolean(c: fmi2Component, vr: *const u32, n: usize, v: *mut i32) -> fmi2Status;
    pub fn fmi2GetString(
        c: fmi2Component,
        vr: *const u32,
        n: usize,
        v: *mut fmi2String,
    ) -> fmi2Status;
    pub fn fmi2SetReal(c: fmi2Component, vr: *const u32, n: usize, v: *const f64) -> fmi2Status;
    pub fn fmi2SetInteger(c: fmi2Component, vr: *const u32, n: usize, v: *const i32) -> fmi2Status;
    pub fn fmi2SetBoolean(c: fmi2Component, vr: *const u32, n: usize, v: *const i32) -> fmi2Status;
    pub fn fmi2SetString(
        c: fmi2Component,
        vr: *const u32,
        n: usize,
        v: *const fmi2String,
    ) -> fmi2Status;
    pub fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status;
    pub fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status;
    pub fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status;
    pub fn fmi2SerializedFMUstateSize(
        c: fmi2Component,
        s: fmi2FMUstate,
        size: *mut usize,
    ) -> fmi2Status;
    pub fn fmi2SerializeFMUstate(
        c: fmi2Component,
        s: fmi2FMUstate,
        bytes: *mut fmi2Byte,
        size: usize,
    ) -> fmi2Status;
    pub fn fmi2DeSerializeFMUstate(
        c: fmi2Component,
        bytes: *const fmi2Byte,
        size: usize,
        s: *mut fmi2FMUstate,
    ) -> fmi2Status;
    pub fn fmi2GetDirectionalDerivative(
        c: fmi2Component,
        unknown: *const u32,
        n_unknown: usize,
        known: *const u32,
        n_known: usize,
        dv_known: *const f64,
        dv_unknown: *mut f64,
    ) -> fmi2Status;
    pub fn fmi2SetRealInputDerivatives(
        c: fmi2Component,
        vr: *const u32,
        n: usize,
        order: *const i32,
        v: *const f64,
    ) -> fmi2Status;
    pub fn fmi2GetRealOutputDerivatives(
        c: fmi2Component,
        vr: *const u32,
        n: usize,
        order: *const i32,
        v: *mut f64,
    ) -> fmi2Status;
    pub fn fmi2DoStep(c: fmi2Component, t: f64, h: f64, no_set_prior: fmi2Boolean) -> fmi2Status;
    pub fn fmi2CancelStep(c: fmi2Component) -> fmi2Status;
    pub fn fmi2GetStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status;
    pub fn fmi2GetRealStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut f64) -> fmi2Status;
    pub fn fmi2GetIntegerStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut i32) -> fmi2Status;
    pub fn fmi2GetBooleanStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut i32) -> fmi2Status;
    pub fn fmi2GetStringStatus(
        c: fmi2Component,
        k: fmi2StatusKind,
        v: *mut fmi2String,
    ) -> fmi2Status;
}

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const WARNING: fmi2Status = fmi2Status_fmi2Warning;
pub const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;
pub const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// One call of the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
}

/// The lines logged by one instance; its address is the instance's `componentEnvironment`.
#[derive(Default)]
pub struct Recorder(Mutex<Vec<Line>>);

impl Recorder {
    pub fn take(&self) -> Vec<Line> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }
}

pub fn owned(p: fmi2String) -> String {
    assert!(!p.is_null(), "the FMU passed a NULL string to the logger");
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_owned()
}

unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let recorder = unsafe { &*(env as *const Recorder) };
    recorder.0.lock().unwrap().push(Line {
        instance: owned(instance),
        status,
        category: owned(category),
        message: owned(message),
    });
}

/// A logger as stable Rust can define it: the standard's without the variadic tail.
pub type FixedLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);

/// `logger` as the standard's variadic logger type.
pub fn variadic(
    logger: FixedLogger,
) -> unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
) {
    // Stable Rust cannot define a C-variadic function. On the C ABIs this project targets
    // (x86-64 System V, AArch64) a variadic call with only the fixed arguments — the only kind
    // the export layer makes — passes them exactly as a call of the non-variadic function.
    unsafe { std::mem::transmute(logger) }
}

/// Callbacks whose logger records into `recorder`.
pub fn callbacks(recorder: &Recorder) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(variadic(record)),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: recorder as *const Recorder as *mut c_void,
    }
}

/// An instance of the FMU linked into the test binary, freed on drop.
pub struct Slave {
    pub c: fmi2Component,
    pub log: Box<Recorder>,
}

pub const NAME: &str = "inst";

/// `fmi2Instantiate` of a Co-Simulation slave named [`NAME`] with `functions`.
pub fn instantiate(
    functions: &fmi2CallbackFunctions,
    guid: &str,
    logging_on: bool,
) -> fmi2Component {
    let name = CString::new(NAME).unwrap();
    let guid = CString::new(guid).unwrap();
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            functions,
            0,
            logging_on as fmi2Boolean,
        )
    }
}

impl Slave {
    /// `fmi2Instantiate` as a Co-Simulation slave; `None` (with the recorder) when refused.
    pub fn try_new(guid: &str, logging_on: bool) -> Result<Slave, Vec<Line>> {
        let log = Box::<Recorder>::default();
        let c = instantiate(&callbacks(&log), guid, logging_on);
        if c.is_null() {
            Err(log.take())
        } else {
            Ok(Slave { c, log })
        }
    }

    pub fn new(guid: &str) -> Slave {
        Slave::try_new(guid, true).unwrap_or_else(|lines| panic!("refused: {lines:?}"))
    }

    /// The one line logged since the last look; fails unless there is exactly one.
    pub fn one_line(&self) -> Line {
        let mut lines = self.log.take();
        assert_eq!(
            lines.len(),
            1,
            "expected exactly one log line, got {lines:?}"
        );
        lines.pop().unwrap()
    }

    pub fn no_lines(&self) {
        assert_eq!(self.log.take(), vec![], "expected no log line");
    }

    /// Expects `status` with exactly one line of the matching category that names `function`
    /// and contains `fragment`.
    pub fn expect(&self, status: fmi2Status, got: fmi2Status, function: &str, fragment: &str) {
        assert_eq!(got, status, "status of {function}");
        let line = self.one_line();
        assert_eq!(line.status, status);
        let category = match status {
            ERROR => "logStatusError",
            FATAL => "logStatusFatal",
            DISCARD => "logStatusDiscard",
            _ => "logStatusWarning",
        };
        assert_eq!(line.category, category, "{line:?}");
        assert_eq!(line.instance, NAME);
        assert!(
            line.message.starts_with(&format!("{function}: ")),
            "{line:?}"
        );
        assert!(
            line.message.contains(fragment),
            "{line:?} lacks {fragment:?}"
        );
        assert!(!line.message.contains('%'), "{line:?}");
    }

    pub fn setup(&self, start: f64) -> fmi2Status {
        unsafe { fmi2SetupExperiment(self.c, 0, 0.0, start, 0, 0.0) }
    }

    /// `fmi2SetupExperiment` from `start` with `stopTime` defined.
    pub fn setup_until(&self, start: f64, stop: f64) -> fmi2Status {
        unsafe { fmi2SetupExperiment(self.c, 0, 0.0, start, 1, stop) }
    }

    pub fn enter(&self) -> fmi2Status {
        unsafe { fmi2EnterInitializationMode(self.c) }
    }

    pub fn exit(&self) -> fmi2Status {
        unsafe { fmi2ExitInitializationMode(self.c) }
    }

    /// Instantiated → StepComplete at `start`, every call OK and silent.
    pub fn initialise(&self, start: f64) {
        assert_eq!(self.setup(start), OK);
        assert_eq!(self.enter(), OK);
        assert_eq!(self.exit(), OK);
        self.no_lines();
    }

    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 0) }
    }

    pub fn get_real(&self, vr: u32) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) };
        (s, v)
    }

    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_real(vr);
        assert_eq!(s, OK, "fmi2GetReal({vr}): {:?}", self.log.take());
        v
    }

    pub fn set_real(&self, vr: u32, x: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &x) }
    }

    pub fn set_integer(&self, vr: u32, x: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &vr, 1, &x) }
    }

    pub fn set_boolean(&self, vr: u32, x: bool) -> fmi2Status {
        let b = x as fmi2Boolean;
        unsafe { fmi2SetBoolean(self.c, &vr, 1, &b) }
    }

    pub fn last_successful_time(&self) -> (fmi2Status, f64) {
        let mut t = f64::NAN;
        let s = unsafe { fmi2GetRealStatus(self.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) };
        (s, t)
    }

    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap())
            .collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        unsafe { fmi2SetDebugLogging(self.c, on as fmi2Boolean, ptrs.len(), ptrs.as_ptr()) }
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}
