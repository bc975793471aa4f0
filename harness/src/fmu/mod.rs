//! FMU import: unpack a `.fmu`, read its `modelDescription.xml`, load the library of the
//! platform `ghv` runs on (`binaries/linux64/<modelIdentifier>.so`, `binaries/win64/….dll`)
//! with every `fmi2*` symbol resolved up front, and drive instances through a safe type. This
//! module (with `ffi`, the C declarations, and `log_sink`, the logger callback) is the harness's
//! only `unsafe` code: each call passes pointers that
//! live for the call, and an [`Instance`] keeps its library, the unpacked folder (its
//! `resources/` and the binary itself) and its callback block alive until it frees itself on
//! drop (or, after `fmi2Fatal` or during a pending step, when no call may be made, until the
//! end of the process; `ghv` ends by removing the folders such binaries were loaded from).
//!
//! The `fmi` crate's importer is not used: this master needs only unpack, a lenient-but-strict
//! XML reader, and a dozen calls, and owning them lets every failure become one error naming
//! the file, function and the FMU's own last log message.

mod archive;
mod ffi;
mod log_sink;
use crate::temporary::TempFolder;
use crate::value::Value;
pub(crate) use archive::description_in;
use archive::{open_archive, platforms_in};
pub use archive::{platforms_text, read_description, Contents, Platform};
pub use ffi::REQUIRED_SYMBOLS;
use log_sink::{c_text, log_message, reason_of, shown_and_last, LogSink, Registered};

use crate::model_description::{ModelDescription, ModelDescriptionError};
use crate::platform;
use std::ffi::{c_int, CString};
use std::path::{Path, PathBuf};
use std::ptr::NonNull;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Once};

/// Why an FMU could not be loaded or a call into it failed.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    #[error("cannot read {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "{} is an SSP archive (a system of FMUs, as `ghv pack` writes PaperCase.ssp), not an \
         FMU: give one of the FMUs it holds ({}); `ghv info` describes the system",
        path.display(),
        if fmus.is_empty() { "none".to_string() } else { fmus.join(", ") }
    )]
    SspNotFmu { path: PathBuf, fmus: Vec<String> },
    #[error("{} is not a readable FMU (zip) archive: {source}", path.display())]
    Zip {
        path: PathBuf,
        source: zip::result::ZipError,
    },
    #[error("cannot unpack {} into {}: {source}", path.display(), into.display())]
    Unpack {
        path: PathBuf,
        into: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Description {
        path: PathBuf,
        source: ModelDescriptionError,
    },
    #[error("{} has no binary binaries/{}/{binary}, which this master ({}) loads; its binaries: {platforms}", path.display(), platform::HOST, platform::HOST)]
    MissingBinary {
        path: PathBuf,
        /// The library's name in `binaries/<host>/`.
        binary: String,
        /// What the archive has instead, as [`platforms_text`] words it.
        platforms: String,
    },
    #[error("{}: {source}; ghv info describes it", path.display())]
    NotCoSimulation {
        path: PathBuf,
        source: ModelDescriptionError,
    },
    #[error("cannot load {}: {source}", path.display())]
    Load {
        path: PathBuf,
        source: libloading::Error,
    },
    #[error("{} does not export {symbol}, which FMI 2.0 Co-Simulation requires", path.display())]
    MissingSymbol { path: PathBuf, symbol: &'static str },
    #[error("{instance}: {call} returned {}{}", ffi::status_name(*status), detail.as_deref().map(|d| format!(": {d}")).unwrap_or_default())]
    Status {
        instance: String,
        call: String,
        status: ffi::Status,
        /// The FMU's last log message at Discard level or worse, if it logged one.
        detail: Option<String>,
    },
    #[error("{}: the archive entry {entry} is a symbolic link, which an FMU does not need and ghv does not unpack (it could point outside the unpacked folder)", path.display())]
    Symlink { path: PathBuf, entry: String },
    #[error(
        "{instance}: interrupted while its step at t = {t} s was pending; the step is cancelled"
    )]
    Interrupted { instance: String, t: String },
    #[error("{instance}: {call} not called: {why}")]
    NotCalled {
        instance: String,
        call: &'static str,
        why: Barred,
    },
    #[error("{instance}: fmi2Instantiate failed (returned NULL){}", detail.as_deref().map(|d| format!(": {d}")).unwrap_or_default())]
    Instantiate {
        instance: String,
        detail: Option<String>,
    },
    #[error("{instance}: {call} answered {answer}, {problem}")]
    Answer {
        instance: String,
        call: &'static str,
        answer: String,
        problem: &'static str,
    },
    #[error("{0} contains a NUL byte and cannot be passed to C")]
    Nul(String),
    #[error("{instance}: {call} was given a snapshot of instance {owner}; snapshots serve the instance that made them (move one through serialization)")]
    ForeignState {
        instance: String,
        call: &'static str,
        owner: String,
    },
}

/// Why the master makes no call to an instance, which the standard then forbids.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Barred {
    /// An instance of the same binary answered `fmi2Fatal`.
    #[error(
        "an instance of this FMU returned fmi2Fatal, after which FMI 2.0 (§2.1.3) allows no \
         call to any of its instances"
    )]
    FatalBefore,
    /// The instance's step is still running.
    #[error(
        "its step is still pending (fmi2Pending), during which FMI 2.0 (§4.2.3) allows only \
         fmi2GetStatus and fmi2CancelStep"
    )]
    StillPending,
    /// The instance's step was cancelled.
    #[error(
        "its step was cancelled (fmi2CancelStep), after which FMI 2.0 (§4.2.3) allows only \
         fmi2FreeInstance and fmi2Reset"
    )]
    Cancelled,
}

/// Where an instance's last step stands, for what may still be called.
#[derive(Debug, Clone, Copy, PartialEq)]
enum StepState {
    /// Done (or none yet): any call the standard allows.
    Done,
    /// Answered `fmi2Pending` and neither seen to finish nor cancelled: nothing may be called,
    /// not even `fmi2FreeInstance`, and the slave may still be running it and call back.
    Pending,
    /// Cancelled: only `fmi2FreeInstance` (or `fmi2Reset`, which this master does not use).
    Cancelled,
}

impl FmuError {
    /// Whether the FMU answered `fmi2Fatal`, or was not called because it had: nothing more
    /// can be asked of any of its instances.
    pub fn is_fatal(&self) -> bool {
        match self {
            FmuError::Status { status, .. } => *status == ffi::FATAL,
            FmuError::NotCalled { why, .. } => *why == Barred::FatalBefore,
            _ => false,
        }
    }

    /// The error of a call that asked for the variables `names`, naming them: its value
    /// references say nothing to the person reading the message.
    pub fn asking_for(self, names: &[&str]) -> Self {
        match self {
            FmuError::Status {
                instance,
                call,
                status,
                detail,
            } => FmuError::Status {
                instance,
                call: format!("{call} of {}", names.join(", ")),
                status,
                detail,
            },
            other => other,
        }
    }
}

/// How a `fmi2DoStep` that did not fail ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StepResult {
    /// `fmi2OK` or `fmi2Warning` (warnings reach the log).
    Completed,
    /// `fmi2Discard`: the slave could not complete the step; the text is its last complaint.
    Discarded(String),
    /// `fmi2Discard` with the slave's `fmi2Terminated` status true: it ended the simulation,
    /// at `at` (its `fmi2LastSuccessfulTime`), where its outputs can still be read; `reason`
    /// is the last thing it logged in that step (also shown as it logged it).
    Ended { at: f64, reason: Option<String> },
}

/// A loaded binary and the folder it was unpacked into, shared by the [`Fmu`] and every
/// [`Instance`] of it: the folder holds the binary and the `resources/` an instance may read
/// at any time, so it goes only when the last of them does.
struct Library {
    path: PathBuf,
    fns: ffi::Functions,
    /// Set once any instance answered `fmi2Fatal`: "the model computations are irreparably
    /// corrupted for all FMU instances" (FMI 2.0 §2.1.3), so no function of this binary is
    /// called again, `fmi2FreeInstance` included (the instances are leaked, the folder still
    /// deleted).
    fatal: AtomicBool,
    // Fields drop in order: the library is unloaded after every use of `fns`, and the folder
    // is deleted after the library is unloaded.
    _lib: libloading::Library,
    _dir: TempFolder,
}

/// An unpacked FMU with its model description read and its binary loaded.
pub struct Fmu {
    pub description: ModelDescription,
    library: Arc<Library>,
    resource_uri: CString,
    guid: CString,
}

impl Fmu {
    /// Unpacks `path` into a temporary folder, validates its `modelDescription.xml` (a
    /// Co-Simulation FMU's), and loads the library of this platform
    /// (`binaries/linux64/<modelIdentifier>.so` on Linux), resolving every
    /// required `fmi2*` symbol.
    pub fn open(path: &Path) -> Result<Fmu, FmuError> {
        let mut archive = open_archive(path)?;
        let description = description_in(&mut archive, path)?;
        description
            .require_co_simulation()
            .map_err(|source| FmuError::NotCoSimulation {
                path: path.to_path_buf(),
                source,
            })?;
        let platforms = platforms_in(archive.file_names(), &description.model_identifier);
        let dir = tempfile::Builder::new()
            .prefix("ghv-fmu-")
            .tempdir()
            .map(TempFolder::new)
            .map_err(|source| FmuError::Io {
                path: std::env::temp_dir(),
                source,
            })?;
        // An FMU is files and folders; a symbolic link would let its binary or resources
        // come from outside the folder it is unpacked into, which the identifier check keeps
        // the binary within.
        for i in 0..archive.len() {
            let entry = archive.by_index_raw(i).map_err(|source| FmuError::Zip {
                path: path.to_path_buf(),
                source,
            })?;
            if entry.is_symlink() {
                return Err(FmuError::Symlink {
                    path: path.to_path_buf(),
                    entry: entry.name().to_string(),
                });
            }
        }
        archive.extract(dir.path()).map_err(|source| match source {
            // Writing failed (a full or read-only temporary folder): no fault of the archive.
            // A damaged entry (a bad checksum, a broken deflate stream) comes as I/O too.
            zip::result::ZipError::Io(source) if cannot_write(source.kind()) => FmuError::Unpack {
                path: path.to_path_buf(),
                into: dir.path().to_path_buf(),
                source,
            },
            source => FmuError::Zip {
                path: path.to_path_buf(),
                source,
            },
        })?;
        let binary = platform::binary_name(platform::HOST, &description.model_identifier);
        let so = dir
            .path()
            .join("binaries")
            .join(platform::HOST)
            .join(&binary);
        if !so.is_file() {
            return Err(FmuError::MissingBinary {
                path: path.to_path_buf(),
                binary,
                platforms: platforms_text(&platforms),
            });
        }
        let resource_uri = CString::new(file_uri(&dir.path().join("resources")))
            .map_err(|_| FmuError::Nul(dir.path().display().to_string()))?;
        let guid = CString::new(description.guid.clone())
            .map_err(|_| FmuError::Nul(format!("guid {}", description.guid)))?;
        let library = Library::load(&so, path, dir)?;
        Ok(Fmu {
            description,
            library: Arc::new(library),
            resource_uri,
            guid,
        })
    }

    /// `fmi2Instantiate` as a Co-Simulation slave, invisible, with logging on (messages go to
    /// the `log` facade; filter them there).
    pub fn instantiate(&self, instance_name: &str) -> Result<Instance, FmuError> {
        if self.library.fatal.load(Ordering::Relaxed) {
            return Err(FmuError::NotCalled {
                instance: instance_name.to_string(),
                call: "fmi2Instantiate",
                why: Barred::FatalBefore,
            });
        }
        let name_c =
            CString::new(instance_name).map_err(|_| FmuError::Nul(instance_name.to_string()))?;
        static FORWARD: Once = Once::new();
        // SAFETY: `log_message` has the signature the shim calls and lives for the program.
        FORWARD.call_once(|| unsafe { ffi::ghv_logger_forward_to(log_message) });
        let sink = Registered::new(LogSink::for_description(&self.description));
        // Owned through a raw pointer from here on: the component keeps this address, which no
        // move of the instance may retag or invalidate.
        let callbacks = NonNull::from(Box::leak(Box::new(ffi::CallbackFunctions {
            logger: ffi::ghv_fmi2_logger,
            allocate_memory: ffi::calloc,
            free_memory: ffi::free,
            step_finished: None,
            component_environment: sink.environment(),
        })));
        // SAFETY: every pointer is valid for the call; the instance returned frees `callbacks`
        // only after the component (or never), as FMI 2.0 requires.
        let component = unsafe {
            (self.library.fns.instantiate)(
                name_c.as_ptr(),
                ffi::CO_SIMULATION,
                self.guid.as_ptr(),
                self.resource_uri.as_ptr(),
                callbacks.as_ptr(),
                ffi::FALSE,
                ffi::TRUE,
            )
        };
        if component.is_null() {
            // SAFETY: from `Box::leak` above; an FMU that made no instance keeps no callbacks.
            drop(unsafe { Box::from_raw(callbacks.as_ptr()) });
            return Err(FmuError::Instantiate {
                instance: instance_name.to_string(),
                detail: sink.take(),
            });
        }
        Ok(Instance {
            component,
            name: instance_name.to_string(),
            library: Arc::clone(&self.library),
            callbacks,
            sink,
            snapshots: Vec::new(),
            step: StepState::Done,
        })
    }
}

/// Whether an I/O error of unpacking is the destination's: the folder cannot take the files.
fn cannot_write(kind: std::io::ErrorKind) -> bool {
    use std::io::ErrorKind::*;
    matches!(
        kind,
        StorageFull | QuotaExceeded | FileTooLarge | PermissionDenied | ReadOnlyFilesystem
    )
}

/// The shared library `so`. On Windows the DLLs it needs are also looked for in its own
/// folder, as an FMU's `binaries/win64` may ship them (the default search starts at ghv.exe's).
fn open_library(so: &Path) -> Result<libloading::Library, libloading::Error> {
    // SAFETY (both): loading runs the library's initialisers; an FMU binary is trusted code by
    // the nature of co-simulation.
    #[cfg(windows)]
    {
        use libloading::os::windows;
        unsafe { windows::Library::load_with_flags(so, windows::LOAD_WITH_ALTERED_SEARCH_PATH) }
            .map(libloading::Library::from)
    }
    #[cfg(not(windows))]
    unsafe {
        libloading::Library::new(so)
    }
}

impl Library {
    /// Loads `so`, which lies in `dir`, the folder `archive` was unpacked into.
    fn load(so: &Path, archive: &Path, dir: TempFolder) -> Result<Library, FmuError> {
        let lib = open_library(so).map_err(|source| FmuError::Load {
            path: archive.to_path_buf(),
            source,
        })?;
        for name in ffi::REQUIRED_SYMBOLS {
            // SAFETY: only the address is looked up, never called through this type.
            unsafe { symbol::<*const ()>(&lib, archive, name) }?;
        }
        // SAFETY: each type is the signature FMI 2.0 gives that function name.
        let fns = unsafe {
            ffi::Functions {
                instantiate: symbol(&lib, archive, "fmi2Instantiate")?,
                free_instance: symbol(&lib, archive, "fmi2FreeInstance")?,
                setup_experiment: symbol(&lib, archive, "fmi2SetupExperiment")?,
                enter_initialization_mode: symbol(&lib, archive, "fmi2EnterInitializationMode")?,
                exit_initialization_mode: symbol(&lib, archive, "fmi2ExitInitializationMode")?,
                terminate: symbol(&lib, archive, "fmi2Terminate")?,
                get_real: symbol(&lib, archive, "fmi2GetReal")?,
                set_real: symbol(&lib, archive, "fmi2SetReal")?,
                get_integer: symbol(&lib, archive, "fmi2GetInteger")?,
                set_integer: symbol(&lib, archive, "fmi2SetInteger")?,
                get_boolean: symbol(&lib, archive, "fmi2GetBoolean")?,
                set_boolean: symbol(&lib, archive, "fmi2SetBoolean")?,
                get_string: symbol(&lib, archive, "fmi2GetString")?,
                set_string: symbol(&lib, archive, "fmi2SetString")?,
                do_step: symbol(&lib, archive, "fmi2DoStep")?,
                cancel_step: symbol(&lib, archive, "fmi2CancelStep")?,
                get_status: symbol(&lib, archive, "fmi2GetStatus")?,
                get_real_status: symbol(&lib, archive, "fmi2GetRealStatus")?,
                get_boolean_status: symbol(&lib, archive, "fmi2GetBooleanStatus")?,
                get_fmu_state: symbol(&lib, archive, "fmi2GetFMUstate")?,
                set_fmu_state: symbol(&lib, archive, "fmi2SetFMUstate")?,
                free_fmu_state: symbol(&lib, archive, "fmi2FreeFMUstate")?,
                serialized_fmu_state_size: symbol(&lib, archive, "fmi2SerializedFMUstateSize")?,
                serialize_fmu_state: symbol(&lib, archive, "fmi2SerializeFMUstate")?,
                de_serialize_fmu_state: symbol(&lib, archive, "fmi2DeSerializeFMUstate")?,
            }
        };
        Ok(Library {
            path: so.to_path_buf(),
            fns,
            fatal: AtomicBool::new(false),
            _lib: lib,
            _dir: dir,
        })
    }
}

/// A function pointer of type `T` for `name`.
///
/// # Safety
/// `T` must be the C signature of `name`, and the pointer must not outlive `lib`.
unsafe fn symbol<T: Copy>(
    lib: &libloading::Library,
    archive: &Path,
    name: &'static str,
) -> Result<T, FmuError> {
    // SAFETY: forwarded to the caller.
    unsafe { lib.get::<T>(name.as_bytes()) }
        .map(|s| *s)
        .map_err(|_| FmuError::MissingSymbol {
            path: archive.to_path_buf(),
            symbol: name,
        })
}

/// `file://` URI of a local path (RFC 8089), percent-encoding what a URI path may not hold.
fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for b in uri_path_bytes(path) {
        // A drive's colon (`file:///C:/…`) is kept as RFC 8089 writes it.
        if b.is_ascii_alphanumeric() || b"/-._~:".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

/// What follows `file://` in the URI of `path`: its own bytes on Unix (a lossy text would turn a
/// byte that is no UTF-8 into U+FFFD, another path).
#[cfg(unix)]
fn uri_path_bytes(path: &Path) -> Vec<u8> {
    std::os::unix::ffi::OsStrExt::as_bytes(path.as_os_str()).to_vec()
}

/// What follows `file://` in the URI of `path`, on Windows: `C:\a\b` as `/C:/a/b`, a share
/// `\\srv\s\a` as `srv/s/a` (its host, then its path: RFC 8089), in UTF-8 (a path of unpaired
/// UTF-16 surrogates, which no folder `ghv` makes has, loses them).
#[cfg(windows)]
fn uri_path_bytes(path: &Path) -> Vec<u8> {
    let text = path.to_string_lossy().replace('\\', "/");
    if let Some(share) = text
        .strip_prefix("//?/UNC/")
        .or_else(|| text.strip_prefix("//").filter(|t| !t.starts_with("?/")))
    {
        return share.as_bytes().to_vec();
    }
    let local = text.strip_prefix("//?/").unwrap_or(&text);
    format!("/{}", local.trim_start_matches('/')).into_bytes()
}

/// A snapshot made by `fmi2GetFMUstate` or `fmi2DeSerializeFMUstate` of one instance, which
/// alone takes it back ([`Instance::set_fmu_state`], [`Instance::free_fmu_state`]). The FMU owns
/// its memory: a snapshot dropped without being freed is freed with its instance (which, after
/// `fmi2Fatal` or during a pending step, frees nothing, and after a cancelled step only itself,
/// as FMI 2.0 §4.2.3 allows nothing else).
#[derive(Debug)]
pub struct FmuState {
    ptr: ffi::FmuState,
    /// The number of the instance that made it, never another's (addresses are reused).
    owner: usize,
    owner_name: String,
}

/// A live FMI 2.0 Co-Simulation instance; `fmi2FreeInstance` on drop, unless the standard
/// forbids any call by then.
pub struct Instance {
    component: ffi::Component,
    name: String,
    library: Arc<Library>,
    /// The callbacks the component holds (from `Box::leak`), freed after it, or never.
    callbacks: NonNull<ffi::CallbackFunctions>,
    sink: Registered,
    /// Snapshots made and not yet freed, freed before the instance is.
    snapshots: Vec<ffi::FmuState>,
    step: StepState,
}

impl Instance {
    /// The instance name given at instantiation.
    pub fn name(&self) -> &str {
        &self.name
    }

    fn check(&self, call: impl FnOnce() -> String, status: ffi::Status) -> Result<(), FmuError> {
        match status {
            ffi::OK | ffi::WARNING => {
                self.sink.flush();
                Ok(())
            }
            _ => Err(self.status_error(call(), status)),
        }
    }

    /// The binary's functions, for a call of `call`, unless the instance may not be called any
    /// more: every call a method and [`Drop`] make goes through here (only the status
    /// questions right after a step do not).
    fn fns(&self, call: &'static str) -> Result<&ffi::Functions, FmuError> {
        let why = match self.step {
            _ if self.library.fatal.load(Ordering::Relaxed) => Barred::FatalBefore,
            StepState::Pending => Barred::StillPending,
            StepState::Cancelled => Barred::Cancelled,
            StepState::Done => return Ok(&self.library.fns),
        };
        Err(FmuError::NotCalled {
            instance: self.name.clone(),
            call,
            why,
        })
    }

    fn status_error(&self, call: String, status: ffi::Status) -> FmuError {
        if status == ffi::FATAL {
            self.library.fatal.store(true, Ordering::Relaxed);
        }
        FmuError::Status {
            instance: self.name.clone(),
            call,
            status,
            detail: self.sink.take(),
        }
    }

    /// `fmi2SetupExperiment`, with the relative `tolerance` and the `stop` time when the master
    /// has them.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmuError> {
        let fns = self.fns("fmi2SetupExperiment")?;
        let defined = |x: Option<f64>| match x {
            Some(v) => (ffi::TRUE, v),
            None => (ffi::FALSE, 0.0),
        };
        let (tol_defined, tolerance) = defined(tolerance);
        let (stop_defined, stop) = defined(stop);
        self.sink.set_start(start);
        // SAFETY: valid component; scalars only.
        let s = unsafe {
            (fns.setup_experiment)(
                self.component,
                tol_defined,
                tolerance,
                start,
                stop_defined,
                stop,
            )
        };
        self.check(|| "fmi2SetupExperiment".into(), s)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        let fns = self.fns("fmi2EnterInitializationMode")?;
        // SAFETY: valid component.
        let s = unsafe { (fns.enter_initialization_mode)(self.component) };
        self.check(|| "fmi2EnterInitializationMode".into(), s)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        let fns = self.fns("fmi2ExitInitializationMode")?;
        // SAFETY: valid component.
        let s = unsafe { (fns.exit_initialization_mode)(self.component) };
        self.check(|| "fmi2ExitInitializationMode".into(), s)
    }

    pub fn terminate(&mut self) -> Result<(), FmuError> {
        let fns = self.fns("fmi2Terminate")?;
        // SAFETY: valid component.
        let s = unsafe { (fns.terminate)(self.component) };
        self.check(|| "fmi2Terminate".into(), s)
    }

    /// `fmi2GetReal` of `vrs` into `out` (same length).
    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmuError> {
        let fns = self.fns("fmi2GetReal")?;
        assert_eq!(vrs.len(), out.len(), "one value per value reference");
        // SAFETY: both buffers hold `vrs.len()` elements for the call.
        let s =
            unsafe { (fns.get_real)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check(|| "fmi2GetReal".into(), s)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        let fns = self.fns("fmi2SetReal")?;
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both buffers hold `vrs.len()` elements for the call.
        let s = unsafe { (fns.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check(|| "fmi2SetReal".into(), s)
    }

    /// `fmi2GetInteger` of `vrs` into `out` (same length).
    pub fn get_integer(&self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmuError> {
        let fns = self.fns("fmi2GetInteger")?;
        assert_eq!(vrs.len(), out.len(), "one value per value reference");
        // SAFETY: both buffers hold `vrs.len()` elements for the call.
        let s =
            unsafe { (fns.get_integer)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check(|| "fmi2GetInteger".into(), s)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmuError> {
        let fns = self.fns("fmi2SetInteger")?;
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both buffers hold `vrs.len()` elements for the call.
        let s =
            unsafe { (fns.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check(|| "fmi2SetInteger".into(), s)
    }

    /// `fmi2GetBoolean` of `vrs` into `out` (same length); `fmi2Boolean` is a C `int`.
    pub fn get_boolean(&self, vrs: &[u32], out: &mut [bool]) -> Result<(), FmuError> {
        let fns = self.fns("fmi2GetBoolean")?;
        assert_eq!(vrs.len(), out.len(), "one value per value reference");
        let mut raw: Vec<c_int> = vec![0; vrs.len()];
        // SAFETY: both buffers hold `vrs.len()` elements for the call.
        let s =
            unsafe { (fns.get_boolean)(self.component, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr()) };
        self.check(|| "fmi2GetBoolean".into(), s)?;
        for (o, r) in out.iter_mut().zip(raw) {
            *o = r != ffi::FALSE;
        }
        Ok(())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        let fns = self.fns("fmi2SetBoolean")?;
        let raw: Vec<c_int> = values
            .iter()
            .map(|&b| if b { ffi::TRUE } else { ffi::FALSE })
            .collect();
        assert_eq!(vrs.len(), raw.len(), "one value per value reference");
        // SAFETY: both buffers hold `vrs.len()` elements for the call.
        let s = unsafe { (fns.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), raw.as_ptr()) };
        self.check(|| "fmi2SetBoolean".into(), s)
    }

    /// `fmi2GetString` of `vrs` into `out` (same length), copied at once: the FMU's strings
    /// live only until its next call.
    pub fn get_string(&self, vrs: &[u32], out: &mut [String]) -> Result<(), FmuError> {
        let fns = self.fns("fmi2GetString")?;
        assert_eq!(vrs.len(), out.len(), "one value per value reference");
        let mut raw: Vec<ffi::Str> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: both buffers hold `vrs.len()` elements for the call.
        let s =
            unsafe { (fns.get_string)(self.component, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr()) };
        self.check(|| "fmi2GetString".into(), s)?;
        for ((o, &p), &vr) in out.iter_mut().zip(&raw).zip(vrs) {
            if p.is_null() {
                return Err(FmuError::Answer {
                    instance: self.name.clone(),
                    call: "fmi2GetString",
                    answer: format!("NULL for value reference {vr}"),
                    problem: "not a string",
                });
            }
            *o = c_text(p);
        }
        Ok(())
    }

    /// `fmi2SetString`; a text holding a NUL byte cannot reach C and is refused.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmuError> {
        let fns = self.fns("fmi2SetString")?;
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        let owned = values
            .iter()
            .map(|v| CString::new(*v).map_err(|_| FmuError::Nul(format!("the text {v:?}"))))
            .collect::<Result<Vec<_>, _>>()?;
        let raw: Vec<ffi::Str> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: both buffers hold `vrs.len()` elements, and the strings `owned` keeps are
        // NUL-terminated and outlive the call (the FMU copies what it keeps).
        let s = unsafe { (fns.set_string)(self.component, vrs.as_ptr(), vrs.len(), raw.as_ptr()) };
        self.check(|| "fmi2SetString".into(), s)
    }

    /// Sets one variable of any supported type.
    pub fn set_value(&mut self, vr: u32, value: &Value) -> Result<(), FmuError> {
        match value {
            Value::Real(x) => self.set_real(&[vr], &[*x]),
            Value::Integer(i) => self.set_integer(&[vr], &[*i]),
            Value::Boolean(b) => self.set_boolean(&[vr], &[*b]),
            Value::String(t) => self.set_string(&[vr], &[t]),
        }
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`: `Discard` is an outcome,
    /// `Error`/`Fatal` are errors, and a `Pending` step is awaited through
    /// `fmi2GetStatus(fmi2DoStepStatus)` and ends as its final status says.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepResult, FmuError> {
        let fns = self.fns("fmi2DoStep")?;
        // Its messages are told at the step's start; what follows it, at its end.
        self.sink.set_time(t, h);
        // SAFETY: valid component; scalars only.
        let s = unsafe { (fns.do_step)(self.component, t, h, ffi::TRUE) };
        let s = if s == ffi::PENDING {
            self.finish_pending(t, h)?
        } else {
            s
        };
        match s {
            ffi::OK | ffi::WARNING => {
                self.sink.step_done(&self.name, s == ffi::WARNING, t + h, h);
                Ok(StepResult::Completed)
            }
            ffi::DISCARD => {
                // The step's own messages, before the status queries log theirs.
                let problems = self.sink.hold();
                Ok(match self.ended_at(t, h)? {
                    // Ending the simulation is an outcome, not a failure of the call: what the
                    // slave said about it is shown as it said it.
                    Some(at) => StepResult::Ended {
                        at,
                        reason: shown_and_last(problems),
                    },
                    None => StepResult::Discarded(
                        reason_of(problems).unwrap_or_else(|| "no reason logged".to_string()),
                    ),
                })
            }
            _ => {
                let t = crate::csv::format_number(self.sink.shown(t, h));
                Err(self.status_error(format!("fmi2DoStep at t = {t} s"), s))
            }
        }
    }

    /// A step answered `fmi2Pending` runs on (FMI 2.0 §4.2.3). This master passes no
    /// `stepFinished` callback, so it asks `fmi2GetStatus(fmi2DoStepStatus)` every millisecond
    /// until the step is done, calling nothing else meanwhile, and the status that answer
    /// delivers is the step's. A slave that cannot say, or a signal asking ghv to stop
    /// ([`crate::master::interrupted`]), has the step cancelled (`fmi2CancelStep`, after which
    /// the instance may only be freed); one that cannot cancel it is never called again.
    fn finish_pending(&mut self, t: f64, h: f64) -> Result<ffi::Status, FmuError> {
        self.step = StepState::Pending;
        let shown = crate::csv::format_number(self.sink.shown(t, h));
        loop {
            let mut result = ffi::PENDING;
            // SAFETY: valid component; `result` lives for the call.
            let s = unsafe {
                (self.library.fns.get_status)(self.component, ffi::DO_STEP_STATUS, &mut result)
            };
            let error = if !matches!(s, ffi::OK | ffi::WARNING) {
                let call =
                    format!("fmi2GetStatus(fmi2DoStepStatus) of the pending step at t = {shown} s");
                self.status_error(call, s)
            } else if result != ffi::PENDING {
                self.step = StepState::Done;
                return Ok(result);
            } else if crate::master::interrupted() {
                FmuError::Interrupted {
                    instance: self.name.clone(),
                    t: shown,
                }
            } else {
                std::thread::sleep(std::time::Duration::from_millis(1));
                continue;
            };
            if s != ffi::FATAL {
                self.cancel();
            }
            return Err(error);
        }
    }

    /// `fmi2CancelStep` of the pending step; the instance may then only be freed, or, if the
    /// slave could not cancel it, not even that.
    fn cancel(&mut self) {
        // SAFETY: valid component whose step is pending.
        let s = unsafe { (self.library.fns.cancel_step)(self.component) };
        match s {
            ffi::OK | ffi::WARNING => self.step = StepState::Cancelled,
            ffi::FATAL => self.library.fatal.store(true, Ordering::Relaxed),
            _ => {}
        }
        // What the slave said of it is not the user's question: the error is the step's.
        self.sink.forget();
    }

    /// After the step from `t` of `h` was discarded: the time the slave reached, if its
    /// `fmi2Terminated` status says it ended the simulation there (FMI 2.0 §4.2.3), as FMPy and
    /// fmusim ask. A slave that cannot answer `fmi2Terminated` has not ended it: that step was
    /// discarded.
    fn ended_at(&self, t: f64, h: f64) -> Result<Option<f64>, FmuError> {
        let mut ended = ffi::FALSE;
        // SAFETY: valid component; `ended` lives for the call.
        let s = unsafe {
            (self.library.fns.get_boolean_status)(self.component, ffi::TERMINATED, &mut ended)
        };
        if s == ffi::FATAL {
            return Err(self.status_error("fmi2GetBooleanStatus(fmi2Terminated)".into(), s));
        }
        // The complaint of a slave that cannot answer is not the step's, nor the user's.
        self.sink.forget();
        if !matches!(s, ffi::OK | ffi::WARNING) || ended == ffi::FALSE {
            return Ok(None);
        }
        let call = "fmi2GetRealStatus(fmi2LastSuccessfulTime)";
        let mut at = f64::NAN;
        // SAFETY: valid component; `at` lives for the call.
        let s = unsafe {
            (self.library.fns.get_real_status)(self.component, ffi::LAST_SUCCESSFUL_TIME, &mut at)
        };
        self.check(|| call.into(), s)?;
        // The slave keeps its own time, which may round differently from t + h.
        let slack = 1e-9 * (t.abs() + h);
        if !(t - slack..=t + h + slack).contains(&at) {
            return Err(FmuError::Answer {
                instance: self.name.clone(),
                call,
                answer: format!("{at} s"),
                problem: "outside the step the slave ended in",
            });
        }
        Ok(Some(at))
    }
}

impl Instance {
    /// `fmi2GetFMUstate` into a new snapshot (the FMU must declare `canGetAndSetFMUstate`).
    pub fn get_fmu_state(&mut self) -> Result<FmuState, FmuError> {
        let fns = self.fns("fmi2GetFMUstate")?;
        let mut ptr: ffi::FmuState = std::ptr::null_mut();
        // SAFETY: valid component; `ptr` is NULL, so the FMU allocates a new snapshot.
        let s = unsafe { (fns.get_fmu_state)(self.component, &mut ptr) };
        self.check(|| "fmi2GetFMUstate".into(), s)?;
        Ok(self.snapshot(ptr))
    }

    /// A snapshot the FMU has just made, tracked until it is freed.
    fn snapshot(&mut self, ptr: ffi::FmuState) -> FmuState {
        self.snapshots.push(ptr);
        FmuState {
            ptr,
            owner: self.sink.id(),
            owner_name: self.name.clone(),
        }
    }

    /// Refuses a snapshot another instance made: its pointer means nothing to this one.
    fn own(&self, state: &FmuState, call: &'static str) -> Result<(), FmuError> {
        if state.owner == self.sink.id() && self.snapshots.contains(&state.ptr) {
            Ok(())
        } else {
            Err(FmuError::ForeignState {
                instance: self.name.clone(),
                call,
                owner: state.owner_name.clone(),
            })
        }
    }

    /// `fmi2SetFMUstate`: the instance continues from `state`.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<(), FmuError> {
        let fns = self.fns("fmi2SetFMUstate")?;
        self.own(state, "fmi2SetFMUstate")?;
        // SAFETY: valid component; `state` is a live snapshot of this instance (checked).
        let s = unsafe { (fns.set_fmu_state)(self.component, state.ptr) };
        self.check(|| "fmi2SetFMUstate".into(), s)
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<(), FmuError> {
        let free = self.fns("fmi2FreeFMUstate")?.free_fmu_state;
        self.own(&state, "fmi2FreeFMUstate")?;
        self.snapshots.retain(|p| *p != state.ptr);
        let mut ptr = state.ptr;
        // SAFETY: valid component; `state` is a live snapshot of this instance (checked),
        // consumed here and no longer tracked, so it is freed once.
        let s = unsafe { free(self.component, &mut ptr) };
        self.check(|| "fmi2FreeFMUstate".into(), s)
    }

    /// `fmi2SerializedFMUstateSize` then `fmi2SerializeFMUstate`.
    pub fn serialize_fmu_state(&self, state: &FmuState) -> Result<Vec<u8>, FmuError> {
        let fns = self.fns("fmi2SerializedFMUstateSize")?;
        self.own(state, "fmi2SerializedFMUstateSize")?;
        let mut size = 0usize;
        // SAFETY: valid component and snapshot; `size` lives for the call.
        let s = unsafe { (fns.serialized_fmu_state_size)(self.component, state.ptr, &mut size) };
        self.check(|| "fmi2SerializedFMUstateSize".into(), s)?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds the `size` bytes the FMU asked for.
        let s = unsafe {
            (fns.serialize_fmu_state)(self.component, state.ptr, bytes.as_mut_ptr(), size)
        };
        self.check(|| "fmi2SerializeFMUstate".into(), s)?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new snapshot.
    pub fn de_serialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState, FmuError> {
        let fns = self.fns("fmi2DeSerializeFMUstate")?;
        let mut ptr: ffi::FmuState = std::ptr::null_mut();
        // SAFETY: valid component; `bytes` is valid for its length; `ptr` is NULL, so the FMU
        // allocates a new snapshot.
        let s = unsafe {
            (fns.de_serialize_fmu_state)(self.component, bytes.as_ptr(), bytes.len(), &mut ptr)
        };
        self.check(|| "fmi2DeSerializeFMUstate".into(), s)?;
        Ok(self.snapshot(ptr))
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        let path = self.library.path.display().to_string();
        // After a cancelled step only fmi2FreeInstance may be called (FMI 2.0 §4.2.3): the
        // snapshots go with the instance.
        if self.fns("fmi2FreeFMUstate").is_ok() {
            for mut ptr in std::mem::take(&mut self.snapshots) {
                // SAFETY: a live snapshot of this still-live component, freed once (the list
                // is emptied).
                let s = unsafe { (self.library.fns.free_fmu_state)(self.component, &mut ptr) };
                if !matches!(s, ffi::OK | ffi::WARNING) {
                    // A drop has no caller to tell: the user is told. After fmi2Fatal nothing
                    // more is called, the free of the instance included (below).
                    let e = self.status_error("fmi2FreeFMUstate".into(), s);
                    if e.is_fatal() {
                        log::error!("{e}; the instance is not freed");
                        break;
                    }
                    log::warn!("{e}");
                }
            }
        }
        if let Err(FmuError::NotCalled {
            why: why @ (Barred::FatalBefore | Barred::StillPending),
            ..
        }) = self.fns("fmi2FreeInstance")
        {
            // No call after fmi2Fatal (FMI 2.0 §2.1.3) nor during a pending step (§4.2.3),
            // not even a free: the component keeps its callbacks and its sink stays
            // registered. A step may still be running in the slave, which may call back into
            // them and runs the binary's code, so then the binary stays loaded for the rest of
            // the process too, and its folder until the process's last act
            // (`temporary::remove_all`); after fmi2Fatal alone the binary, of which nothing
            // runs any more, is unloaded.
            log::debug!(target: "fmu", "not freeing {} of {path}: {why}", self.name);
            self.sink.flush();
            self.sink.keep();
            if why == Barred::StillPending {
                std::mem::forget(Arc::clone(&self.library));
            }
            return;
        }
        log::debug!(target: "fmu", "freeing {} of {path}", self.name);
        // SAFETY: the component came from this library's fmi2Instantiate and is freed once.
        unsafe { (self.library.fns.free_instance)(self.component) };
        // SAFETY: from `Box::leak` in `instantiate`; the component that held it is freed.
        drop(unsafe { Box::from_raw(self.callbacks.as_ptr()) });
        self.sink.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn file_uri_encodes_unsafe_bytes() {
        assert_eq!(file_uri(Path::new("/tmp/a b/r")), "file:///tmp/a%20b/r");
        assert_eq!(file_uri(Path::new("/tmp/é")), "file:///tmp/%C3%A9");
        // A byte that is no UTF-8 is encoded as itself, not as U+FFFD.
        let raw: &std::ffi::OsStr = std::os::unix::ffi::OsStrExt::from_bytes(b"/tmp/\xff");
        assert_eq!(file_uri(Path::new(raw)), "file:///tmp/%FF");
    }

    #[cfg(windows)]
    #[test]
    fn file_uri_of_a_drive_path() {
        assert_eq!(file_uri(Path::new(r"C:\Temp\a b")), "file:///C:/Temp/a%20b");
        assert_eq!(file_uri(Path::new(r"\\?\C:\Temp\r")), "file:///C:/Temp/r");
        assert_eq!(file_uri(Path::new(r"\\?\UNC\srv\s\r")), "file://srv/s/r");
        assert_eq!(file_uri(Path::new(r"\\srv\s\r")), "file://srv/s/r");
    }

    #[test]
    fn opening_a_missing_file_names_it() {
        let err = Fmu::open(Path::new("/nonexistent/x.fmu")).err().unwrap();
        assert!(err.to_string().contains("/nonexistent/x.fmu"), "{err}");
    }
}
