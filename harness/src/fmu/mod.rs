//! FMU import: unpack a `.fmu`, read its `modelDescription.xml`, load the library of the
//! platform `ghv` runs on (`binaries/linux64/<modelIdentifier>.so`, `binaries/win64/….dll`)
//! with every `fmi2*` symbol resolved up front, and drive instances through a safe type. This
//! module (with its `ffi`) is the harness's only `unsafe` code: each call passes pointers that
//! live for the call, and an [`Instance`] keeps its library, the unpacked folder (its
//! `resources/` and the binary itself) and its callback block alive until it frees itself on
//! drop (or, after `fmi2Fatal` or during a pending step, when no call may be made, until the
//! end of the process).
//!
//! The `fmi` crate's importer is not used: this master needs only unpack, a lenient-but-strict
//! XML reader, and a dozen calls, and owning them lets every failure become one error naming
//! the file, function and the FMU's own last log message.

mod ffi;
pub use ffi::REQUIRED_SYMBOLS;

use crate::model_description::{ModelDescription, ModelDescriptionError, VarType};
use crate::platform;
use std::collections::HashMap;
use std::ffi::{c_int, CStr, CString};
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, Once};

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
    #[error("{instance}: {call} returned {status}{}", detail.as_deref().map(|d| format!(": {d}")).unwrap_or_default())]
    Status {
        instance: String,
        call: String,
        status: &'static str,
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
        why: &'static str,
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

/// Why no call reaches a binary one of whose instances answered `fmi2Fatal`.
const FATAL_BEFORE: &str = "an instance of this FMU returned fmi2Fatal, after which FMI 2.0 \
    (§2.1.3) allows no call to any of its instances";

/// Why no call reaches an instance whose step is still running.
const STILL_PENDING: &str = "its step is still pending (fmi2Pending), during which FMI 2.0 \
    (§4.2.3) allows only fmi2GetStatus and fmi2CancelStep";

/// Why no call reaches an instance whose step was cancelled.
const CANCELLED: &str = "its step was cancelled (fmi2CancelStep), after which FMI 2.0 \
    (§4.2.3) allows only fmi2FreeInstance and fmi2Reset";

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
            FmuError::Status { status, .. } => *status == ffi::status_name(ffi::FATAL),
            FmuError::NotCalled { why, .. } => *why == FATAL_BEFORE,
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

/// A value of one of the base types this master exchanges.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    /// Parses `text` as a value of base type `ty`, accepting what an input CSV cell may hold
    /// (see [`number`]): a finite Real; for Integer and Enumeration a whole number within
    /// `i32`, however written (`3`, `3.0`, `3e0`); for Boolean 0 or 1 or `true`/`false`. A
    /// String is the text exactly as given.
    pub fn parse(ty: VarType, text: &str) -> Option<Value> {
        if ty == VarType::String {
            return Some(Value::String(text.to_string()));
        }
        Value::of_number(ty, number(text.trim())?)
    }

    /// The value of base type `ty` that the number `x` stands for, if it is one: the rule of
    /// [`Self::parse`], for numbers already read (an input CSV's cells).
    pub fn of_number(ty: VarType, x: f64) -> Option<Value> {
        if !x.is_finite() {
            return None;
        }
        match ty {
            VarType::Real => Some(Value::Real(x)),
            VarType::Integer | VarType::Enumeration => {
                let whole =
                    x.fract() == 0.0 && (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&x);
                // Exact: a whole number within i32's range.
                whole.then_some(Value::Integer(x as i32))
            }
            VarType::Boolean => match x {
                0.0 => Some(Value::Boolean(false)),
                1.0 => Some(Value::Boolean(true)),
                _ => None,
            },
            VarType::String => None,
        }
    }
}

/// A number as `--set` and input CSV cells write it: decimal or exponent notation, or
/// `true`/`false` (any case, as FMPy and fmusim write Booleans) for 1 and 0.
pub fn number(text: &str) -> Option<f64> {
    if text.eq_ignore_ascii_case("true") {
        Some(1.0)
    } else if text.eq_ignore_ascii_case("false") {
        Some(0.0)
    } else {
        text.parse().ok()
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
    /// at `at` (its `fmi2LastSuccessfulTime`), where its outputs can still be read.
    Ended { at: f64 },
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
    _dir: tempfile::TempDir,
}

/// An unpacked FMU with its model description read and its binary loaded.
pub struct Fmu {
    pub description: ModelDescription,
    library: Arc<Library>,
    resource_uri: CString,
    guid: CString,
    /// The archive's name, for messages.
    pub label: String,
}

/// A folder under `binaries/` of an archive, and whether it holds the binary of the model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Platform {
    pub name: String,
    /// The name the model's binary has there (`<modelIdentifier>.so`, `.dll` or `.dylib`).
    pub binary: String,
    pub has_binary: bool,
}

/// The platforms of an archive with the files `names`, for the model `identifier`.
fn platforms_in<'n>(names: impl Iterator<Item = &'n str>, identifier: &str) -> Vec<Platform> {
    let files: Vec<&str> = names.filter_map(|n| n.strip_prefix("binaries/")).collect();
    let mut dirs: Vec<&str> = files
        .iter()
        .filter_map(|f| Some(f.split_once('/')?.0))
        .collect();
    dirs.sort_unstable();
    dirs.dedup();
    dirs.into_iter()
        .map(|dir| {
            let binary = platform::binary_name(dir, identifier);
            let has_binary = files.contains(&format!("{dir}/{binary}").as_str());
            Platform {
                name: dir.to_string(),
                binary,
                has_binary,
            }
        })
        .collect()
}

/// The platforms in words: `linux64, win64 (no binaries/win64/M.dll)`, or `none`.
pub fn platforms_text(platforms: &[Platform]) -> String {
    if platforms.is_empty() {
        return "none".into();
    }
    let named: Vec<String> = platforms
        .iter()
        .map(|p| match p.has_binary {
            true => p.name.clone(),
            false => format!("{} (no binaries/{}/{})", p.name, p.name, p.binary),
        })
        .collect();
    named.join(", ")
}

/// The `.fmu` at `path` as a zip archive.
fn open_archive(path: &Path) -> Result<zip::ZipArchive<File>, FmuError> {
    let file = File::open(path).map_err(|source| FmuError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    zip::ZipArchive::new(file).map_err(|source| FmuError::Zip {
        path: path.to_path_buf(),
        source,
    })
}

/// The archive's `modelDescription.xml`, read and validated (`path` names the archive in
/// messages).
pub(crate) fn description_in<R: Read + std::io::Seek>(
    archive: &mut zip::ZipArchive<R>,
    path: &Path,
) -> Result<ModelDescription, FmuError> {
    let io_err = |source| FmuError::Io {
        path: path.join("modelDescription.xml"),
        source,
    };
    if archive.index_for_name("modelDescription.xml").is_none()
        && archive.index_for_name("SystemStructure.ssd").is_some()
    {
        let fmus = archive.file_names().filter(|n| n.ends_with(".fmu"));
        return Err(FmuError::SspNotFmu {
            path: path.to_path_buf(),
            fmus: fmus.map(str::to_string).collect(),
        });
    }
    let mut entry = archive.by_name("modelDescription.xml").map_err(|_| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            "not in the archive",
        ))
    })?;
    let mut xml = String::new();
    entry.read_to_string(&mut xml).map_err(io_err)?;
    ModelDescription::parse(&xml).map_err(|source| FmuError::Description {
        path: path.to_path_buf(),
        source,
    })
}

/// What an archive holds besides its model description.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Contents {
    /// The folders under `binaries/`.
    pub platforms: Vec<Platform>,
    /// Whether it has `documentation/index.html`, the entry point FMI 2.0 §2.3 gives an FMU's
    /// documentation.
    pub documentation: bool,
}

/// The model description of the `.fmu` at `path` (of any FMU type: a Model-Exchange-only one
/// is described too) and what else the archive holds, read without unpacking or loading
/// anything.
pub fn read_description(path: &Path) -> Result<(ModelDescription, Contents), FmuError> {
    let mut archive = open_archive(path)?;
    let md = description_in(&mut archive, path)?;
    let contents = Contents {
        platforms: platforms_in(archive.file_names(), &md.model_identifier),
        documentation: archive
            .file_names()
            .any(|n| n == "documentation/index.html"),
    };
    Ok((md, contents))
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
        archive
            .extract(dir.path())
            .map_err(|source| FmuError::Zip {
                path: path.to_path_buf(),
                source,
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
            label: path.display().to_string(),
        })
    }

    /// `fmi2Instantiate` as a Co-Simulation slave, invisible, with logging on (messages go to
    /// the `log` facade; filter them there).
    pub fn instantiate(&self, instance_name: &str) -> Result<Instance, FmuError> {
        if self.library.fatal.load(Ordering::Relaxed) {
            return Err(FmuError::NotCalled {
                instance: instance_name.to_string(),
                call: "fmi2Instantiate",
                why: FATAL_BEFORE,
            });
        }
        let name_c =
            CString::new(instance_name).map_err(|_| FmuError::Nul(instance_name.to_string()))?;
        static FORWARD: Once = Once::new();
        // SAFETY: `log_message` has the signature the shim calls and lives for the program.
        FORWARD.call_once(|| unsafe { ffi::ghv_logger_forward_to(log_message) });
        let sink = Box::new(LogSink::for_description(&self.description));
        let callbacks = Box::new(ffi::CallbackFunctions {
            logger: ffi::ghv_fmi2_logger,
            allocate_memory: ffi::calloc,
            free_memory: ffi::free,
            step_finished: None,
            component_environment: &*sink as *const LogSink as ffi::ComponentEnvironment,
        });
        // SAFETY: every pointer is valid for the call; `callbacks` and `sink` are boxed and
        // owned by the returned instance, so they outlive the component, as FMI 2.0 requires.
        let component = unsafe {
            (self.library.fns.instantiate)(
                name_c.as_ptr(),
                ffi::CO_SIMULATION,
                self.guid.as_ptr(),
                self.resource_uri.as_ptr(),
                &*callbacks,
                ffi::FALSE,
                ffi::TRUE,
            )
        };
        if component.is_null() {
            return Err(FmuError::Instantiate {
                instance: instance_name.to_string(),
                detail: sink.take(),
            });
        }
        Ok(Instance {
            component,
            name: instance_name.to_string(),
            library: Arc::clone(&self.library),
            callbacks: Some(callbacks),
            sink,
            snapshots: Vec::new(),
            step: StepState::Done,
        })
    }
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
    fn load(so: &Path, archive: &Path, dir: tempfile::TempDir) -> Result<Library, FmuError> {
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

/// What an FMU logs that its user must see (FMI 2.0 §2.1.5), kept per instance by its log
/// callback: the communication point its messages are told at, and its problems (messages of
/// status Discard or worse), held until the call that logged them returns. A call that fails
/// takes the last one as its reason ([`Self::take`]); one that returns OK or Warning after all
/// has them printed ([`Self::flush`]). Either way each reaches the user once.
#[derive(Default)]
struct LogSink {
    state: Mutex<SinkState>,
    /// The variables a message may refer to as `#<type><vr>#`, by type letter and value
    /// reference.
    names: HashMap<(char, u32), String>,
}

#[derive(Default)]
struct SinkState {
    /// The start time of `fmi2SetupExperiment` (s): its decimals are shown too.
    start: f64,
    /// The time the instance is at and the step whose decimals it is shown at (s); `None`
    /// before `fmi2SetupExperiment`.
    time: Option<(f64, f64)>,
    problems: Vec<Problem>,
}

/// A held problem: the level it is printed at, the line printed, and the FMU's message.
struct Problem {
    level: log::Level,
    line: String,
    message: String,
}

/// The letter FMI 2.0 §2.1.5 gives a base type in a variable reference `#<type><vr>#`: an
/// enumeration is an fmi2Integer.
fn reference_letter(ty: VarType) -> char {
    match ty {
        VarType::Real => 'r',
        VarType::Integer | VarType::Enumeration => 'i',
        VarType::Boolean => 'b',
        VarType::String => 's',
    }
}

/// A message as its reader should see it (FMI 2.0 §2.1.5): `##` is one `#`, and a reference
/// `#r12#` (or `i`, `b`, `s`) is the name of that variable, left as written, both its `#`
/// included, when `name_of` knows none. Any other `#` stays.
fn expand_references<'a>(message: &str, name_of: impl Fn(char, u32) -> Option<&'a str>) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(at) = rest.find('#') {
        out.push_str(&rest[..at]);
        let after = &rest[at + 1..];
        if let Some(tail) = after.strip_prefix('#') {
            out.push('#');
            rest = tail;
            continue;
        }
        // A well-formed reference: a type letter and digits, then the closing `#`.
        let reference = after.split_once('#').filter(|(inside, _)| {
            let mut chars = inside.chars();
            let letter = chars.next().is_some_and(|c| "ribs".contains(c));
            let digits = chars.as_str();
            letter && !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())
        });
        match reference {
            Some((inside, tail)) => {
                let named = inside[1..]
                    .parse()
                    .ok()
                    .and_then(|vr| name_of(inside.as_bytes()[0] as char, vr));
                match named {
                    Some(name) => out.push_str(name),
                    None => {
                        out.push('#');
                        out.push_str(inside);
                        out.push('#');
                    }
                }
                rest = tail;
            }
            None => {
                out.push('#');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

impl LogSink {
    /// The sink of an instance of the FMU `description` describes.
    fn for_description(description: &ModelDescription) -> LogSink {
        let names = description
            .variables
            .iter()
            .map(|v| ((reference_letter(v.ty), v.value_reference), v.name.clone()))
            .collect();
        LogSink {
            names,
            ..LogSink::default()
        }
    }

    /// `message` with its variable references by name and `##` as `#`.
    fn expand(&self, message: &str) -> String {
        expand_references(message, |letter, vr| {
            self.names.get(&(letter, vr)).map(String::as_str)
        })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, SinkState> {
        // A panic while holding it cannot leave the state inconsistent: take it anyway.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The last problem, the reason of the call that failed; earlier ones are printed.
    fn take(&self) -> Option<String> {
        reason_of(self.hold())
    }

    /// The problems logged so far, taken out of the sink (so that a later call's do not mix
    /// with them).
    fn hold(&self) -> Vec<Problem> {
        std::mem::take(&mut self.lock().problems)
    }

    /// Drops the problems of a call whose failure the master expected.
    fn forget(&self) {
        self.lock().problems.clear();
    }

    /// Prints the problems of a call that returned OK or Warning.
    fn flush(&self) {
        let problems = std::mem::take(&mut self.lock().problems);
        print_problems(problems);
    }

    /// Messages from now on are told at the experiment's start (s).
    fn set_start(&self, start: f64) {
        let mut s = self.lock();
        s.start = start;
        s.time = Some((start, start));
    }

    /// Messages from now on are told at `t`, a point of the grid from the start in steps of
    /// `step` (s).
    fn set_time(&self, t: f64, step: f64) {
        self.lock().time = Some((t, step));
    }

    /// A step that returned OK or Warning: its problems are printed, and messages from now
    /// on are told at `t_next`, the point it reached (s).
    fn step_done(&self, t_next: f64, step: f64) {
        let problems = {
            let mut s = self.lock();
            s.time = Some((t_next, step));
            std::mem::take(&mut s.problems)
        };
        print_problems(problems);
    }

    /// `t` (s) as the grid from the start in steps of `step` writes it.
    fn shown(&self, t: f64, step: f64) -> f64 {
        crate::master::shown_time(t, &[self.lock().start, step])
    }

    /// The line that tells the user `message` of `instance`: `<instance> at t = <t> s: ...`.
    fn line(&self, instance: &str, message: &str) -> String {
        let (start, time) = {
            let s = self.lock();
            (s.start, s.time)
        };
        let shown = time.map(|(t, step)| crate::master::shown_time(t, &[start, step]));
        user_line(instance, shown, message)
    }
}

/// The last of `problems`, the reason of the call that failed; the earlier ones are printed.
fn reason_of(mut problems: Vec<Problem>) -> Option<String> {
    let last = problems.pop();
    print_problems(problems);
    last.map(|p| p.message)
}

fn print_problems(problems: Vec<Problem>) {
    for p in problems {
        log::log!(p.level, "{}", p.line);
    }
}

/// `t`: the time to tell, already as shown (s).
fn user_line(instance: &str, t: Option<f64>, message: &str) -> String {
    match t {
        Some(t) => format!(
            "{instance} at t = {} s: {message}",
            crate::csv::format_number(t)
        ),
        None => format!("{instance}: {message}"),
    }
}

/// The level at which a message reaches the user: by its status, or by the `logStatus*`
/// category an FMU logs it under (FMI 2.0 §2.1.5 suggests them; some FMUs log a warning with
/// status OK). A discard is a warning: the FMU declines a step, which is no error of the
/// master's. `None`: information, shown only when `RUST_LOG` asks for target `fmu`.
fn severity(status: ffi::Status, category: &str) -> Option<log::Level> {
    match (status, category) {
        (ffi::ERROR | ffi::FATAL, _) | (_, "logStatusError" | "logStatusFatal") => {
            Some(log::Level::Error)
        }
        (ffi::WARNING | ffi::DISCARD, _) | (_, "logStatusWarning" | "logStatusDiscard") => {
            Some(log::Level::Warn)
        }
        _ => None,
    }
}

fn c_text(p: ffi::Str) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings, valid for the call or callback that
        // hands them over.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Where the logger shim sends every instance's messages, formatted. Each goes to the `log`
/// facade under target `fmu` at its [`severity`] (info when none), off unless `RUST_LOG` asks;
/// warnings and errors also reach the user by default as `<instance> at t = ... s: <message>`
/// (the master's own target): at once, or, for a status of Discard or worse, once the call
/// that logged it returns ([`LogSink`]).
unsafe extern "C" fn log_message(
    env: ffi::ComponentEnvironment,
    instance: ffi::Str,
    status: ffi::Status,
    category: ffi::Str,
    message: ffi::Str,
) {
    // Called from C: a panic here (a logging backend's own, say) must not unwind into the
    // FMU, which would abort the master; the message is lost instead.
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the caller's guarantees, passed on unchanged.
        unsafe { log_message_unguarded(env, instance, status, category, message) }
    });
}

/// [`log_message`]'s body. Safety: `instance`, `category` and `message` are NUL-terminated
/// strings (or null) valid for the call, and `env` is null or an instance's `LogSink`.
unsafe fn log_message_unguarded(
    env: ffi::ComponentEnvironment,
    instance: ffi::Str,
    status: ffi::Status,
    category: ffi::Str,
    message: ffi::Str,
) {
    let (instance, category) = (c_text(instance), c_text(category));
    // SAFETY: a non-null `env` is the boxed `LogSink` of the instance, alive while it exists.
    let sink = (!env.is_null()).then(|| unsafe { &*(env as *const LogSink) });
    let message = match sink {
        Some(sink) => sink.expand(&c_text(message)),
        None => expand_references(&c_text(message), |_, _| None),
    };
    let level = severity(status, &category);
    log::log!(target: "fmu", level.unwrap_or(log::Level::Info), "{instance} [{category}] {message}");
    let Some(level) = level else {
        return;
    };
    let Some(sink) = sink else {
        log::log!(level, "{}", user_line(&instance, None, &message));
        return;
    };
    let line = sink.line(&instance, &message);
    if matches!(status, ffi::OK | ffi::WARNING | ffi::PENDING) {
        log::log!(level, "{line}");
    } else {
        sink.lock().problems.push(Problem {
            level,
            line,
            message,
        });
    }
}

/// A snapshot made by `fmi2GetFMUstate` or `fmi2DeSerializeFMUstate` of one instance, which
/// alone takes it back ([`Instance::set_fmu_state`], [`Instance::free_fmu_state`]). The FMU owns
/// its memory: a snapshot dropped without being freed is freed with its instance (which, after
/// `fmi2Fatal` or during a pending step, frees nothing).
#[derive(Debug)]
pub struct FmuState {
    ptr: ffi::FmuState,
    /// The component that made it.
    owner: ffi::Component,
    owner_name: String,
}

/// A live FMI 2.0 Co-Simulation instance; `fmi2FreeInstance` on drop, unless the standard
/// forbids any call by then.
pub struct Instance {
    component: ffi::Component,
    name: String,
    library: Arc<Library>,
    /// The callbacks the component holds, kept as long as it may call them.
    callbacks: Option<Box<ffi::CallbackFunctions>>,
    sink: Box<LogSink>,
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

    /// Leaves the callbacks to a component that is not freed, which may still hold them.
    fn leak_callbacks(&mut self) {
        if let Some(callbacks) = self.callbacks.take() {
            Box::leak(callbacks);
        }
    }

    /// The binary's functions, for a call of `call`, unless the instance may not be called any
    /// more: every call a method makes goes through here (only the status questions right
    /// after a step, and the frees of [`Drop`], which decides for itself, do not).
    fn fns(&self, call: &'static str) -> Result<&ffi::Functions, FmuError> {
        let why = match self.step {
            _ if self.library.fatal.load(Ordering::Relaxed) => FATAL_BEFORE,
            StepState::Pending => STILL_PENDING,
            StepState::Cancelled => CANCELLED,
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
            status: ffi::status_name(status),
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
                self.sink.step_done(t + h, h);
                Ok(StepResult::Completed)
            }
            ffi::DISCARD => {
                // The step's own messages, before the status queries log theirs.
                let problems = self.sink.hold();
                Ok(match self.ended_at(t, h)? {
                    // Ending the simulation is an outcome, not a failure of the call: what the
                    // slave said about it is shown as it said it.
                    Some(at) => {
                        print_problems(problems);
                        StepResult::Ended { at }
                    }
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
            owner: self.component,
            owner_name: self.name.clone(),
        }
    }

    /// Refuses a snapshot another instance made: its pointer means nothing to this one.
    fn own(&self, state: &FmuState, call: &'static str) -> Result<(), FmuError> {
        if state.owner == self.component && self.snapshots.contains(&state.ptr) {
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
        let path = self.library.path.display();
        let fatal = self.library.fatal.load(Ordering::Relaxed);
        if fatal || self.step == StepState::Pending {
            // No call after fmi2Fatal (FMI 2.0 §2.1.3) nor during a pending step (§4.2.3),
            // not even a free: the component keeps its callbacks. A step may still be running
            // in the slave, which may call back into them and runs the binary's code, so then
            // the binary (and its folder) stays loaded for the rest of the process too; after
            // fmi2Fatal alone the binary, of which nothing runs any more, is unloaded.
            let why = if fatal { FATAL_BEFORE } else { STILL_PENDING };
            log::debug!(target: "fmu", "not freeing {} of {path}: {why}", self.name);
            self.sink.flush();
            Box::leak(std::mem::take(&mut self.sink));
            self.leak_callbacks();
            if self.step == StepState::Pending {
                std::mem::forget(Arc::clone(&self.library));
            }
            return;
        }
        log::debug!(target: "fmu", "freeing {} of {path}", self.name);
        for mut ptr in std::mem::take(&mut self.snapshots) {
            // SAFETY: a live snapshot of this still-live component, freed once (the list is
            // emptied). A failure cannot be reported from a drop; the instance goes next.
            unsafe { (self.library.fns.free_fmu_state)(self.component, &mut ptr) };
        }
        // SAFETY: the component came from this library's fmi2Instantiate and is freed once.
        unsafe { (self.library.fns.free_instance)(self.component) };
        self.sink.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_discards_and_errors_reach_the_user_by_status_or_category() {
        use log::Level::{Error, Warn};
        assert_eq!(severity(ffi::OK, "logAll"), None);
        assert_eq!(severity(ffi::WARNING, "logAll"), Some(Warn));
        assert_eq!(severity(ffi::OK, "logStatusWarning"), Some(Warn));
        // A discard is the FMU declining a step: a warning, not an error of the master.
        assert_eq!(severity(ffi::DISCARD, "logStatusDiscard"), Some(Warn));
        assert_eq!(severity(ffi::OK, "logStatusDiscard"), Some(Warn));
        assert_eq!(severity(ffi::ERROR, "logAll"), Some(Error));
        assert_eq!(severity(ffi::OK, "logStatusFatal"), Some(Error));
    }

    #[test]
    fn variable_references_read_as_names_and_a_double_hash_as_one() {
        let names = |letter, vr| match (letter, vr) {
            ('r', 12) => Some("V"),
            ('i', 3) => Some("method"),
            _ => None,
        };
        for (message, shown) in [
            ("#r12# = 5 at #i3#", "V = 5 at method"),
            ("category ##2 and ## alone", "category #2 and # alone"),
            ("unknown #r99# and #b1#", "unknown #r99# and #b1#"),
            (
                "not a reference: #x12#, #r# #r1a# #",
                "not a reference: #x12#, #r# #r1a# #",
            ),
            ("####r12##", "##r12#"),
            ("#r99##r12#", "#r99#V"),
            ("#r99#r12#", "#r99#r12#"),
            ("#r99999999999# x", "#r99999999999# x"),
            ("end #r12", "end #r12"),
            ("", ""),
        ] {
            assert_eq!(expand_references(message, names), shown, "{message}");
        }
    }

    #[test]
    fn a_sink_names_the_references_of_its_fmus_variables() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="7" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="n" valueReference="7" causality="parameter" variability="fixed"><Integer start="1"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="7" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
</fmiModelDescription>"#;
        let sink = LogSink::for_description(&ModelDescription::parse(xml).unwrap());
        assert_eq!(sink.expand("#r7#, #i7#, #b7#, #s7#"), "x, n, on, #s7#");
    }

    #[test]
    fn a_held_problem_is_the_reason_of_the_failed_call_or_printed() {
        let sink = LogSink::default();
        assert_eq!(
            sink.line("plant", "m"),
            "plant: m",
            "no time before fmi2SetupExperiment"
        );
        sink.set_time(635.0 * 0.01, 0.01);
        assert_eq!(sink.line("plant", "m"), "plant at t = 6.35 s: m");
        // A start with more decimals than the step shows them (the grid 0.125, 0.375, ...).
        sink.set_start(0.125);
        sink.set_time(0.125 + 0.25, 0.25);
        assert_eq!(sink.line("plant", "m"), "plant at t = 0.375 s: m");
        sink.set_start(0.0);
        sink.set_time(635.0 * 0.01, 0.01);
        for message in ["first", "second"] {
            let line = sink.line("plant", message);
            sink.lock().problems.push(Problem {
                level: log::Level::Warn,
                line,
                message: message.into(),
            });
        }
        assert_eq!(sink.take().as_deref(), Some("second"));
        assert!(sink.lock().problems.is_empty(), "the first is printed");
        assert_eq!(sink.take(), None);
    }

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
    fn values_parse_by_type() {
        assert_eq!(Value::parse(VarType::Real, " 2.5"), Some(Value::Real(2.5)));
        assert_eq!(Value::parse(VarType::Real, "1e400"), None, "not finite");
        assert_eq!(Value::parse(VarType::Real, "nan"), None);
        assert_eq!(Value::parse(VarType::Integer, "3"), Some(Value::Integer(3)));
        assert_eq!(Value::parse(VarType::Integer, "3.5"), None);
        assert_eq!(
            Value::parse(VarType::Integer, "-3.0"),
            Some(Value::Integer(-3))
        );
        assert_eq!(
            Value::parse(VarType::Integer, "1e3"),
            Some(Value::Integer(1000))
        );
        assert_eq!(
            Value::parse(VarType::Integer, "-2147483648"),
            Some(Value::Integer(i32::MIN))
        );
        assert_eq!(Value::parse(VarType::Integer, "3e9"), None);
        assert_eq!(Value::parse(VarType::Integer, "2147483648"), None);
        assert_eq!(
            Value::parse(VarType::Boolean, "1"),
            Some(Value::Boolean(true))
        );
        assert_eq!(
            Value::parse(VarType::Boolean, "FALSE"),
            Some(Value::Boolean(false))
        );
        assert_eq!(Value::parse(VarType::Boolean, "yes"), None);
        assert_eq!(Value::parse(VarType::Boolean, "2"), None);
        assert_eq!(
            Value::parse(VarType::String, "  a, b  "),
            Some(Value::String("  a, b  ".into())),
            "a String is the text as given"
        );
    }

    #[test]
    fn platforms_say_which_lack_the_binary() {
        let names = [
            "modelDescription.xml",
            "binaries/linux64/M.so",
            "binaries/win64/Other.dll",
            "binaries/darwin64/M.dylib",
            "binaries/linux64/libextra.so",
        ];
        let p = platforms_in(names.into_iter(), "M");
        let found: Vec<(&str, bool)> = p.iter().map(|p| (p.name.as_str(), p.has_binary)).collect();
        assert_eq!(
            found,
            [("darwin64", true), ("linux64", true), ("win64", false)]
        );
        assert_eq!(
            platforms_text(&p),
            "darwin64, linux64, win64 (no binaries/win64/M.dll)"
        );
        assert_eq!(platforms_text(&[]), "none");
    }

    #[test]
    fn opening_a_missing_file_names_it() {
        let err = Fmu::open(Path::new("/nonexistent/x.fmu")).err().unwrap();
        assert!(err.to_string().contains("/nonexistent/x.fmu"), "{err}");
    }
}
