//! The seam between FMI and a model: what a model must provide so that this crate can export
//! it as an FMI 2.0 Co-Simulation slave. Everything here is safe Rust; the C side lives in
//! `ffi` and is generated once for a model type by [`crate::export_fmu!`].

use serde::{de::DeserializeOwned, Serialize};

/// A value reference (`valueReference` in `modelDescription.xml`).
pub type ValueRef = u32;

/// The FMI 2.0 base types this crate exports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

/// A variable's value, tagged by its base type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// `causality` of FMI 2.0 §2.2.7.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// `variability` of FMI 2.0 §2.2.7.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// `initial` of FMI 2.0 §2.2.7; `None` in [`Variable::initial`] means the standard's default
/// for the causality/variability pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// One row of a model's variable table: the single source of `modelDescription.xml` and of the
/// value references the model code matches on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub vr: ValueRef,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    /// SI unit of a Real (e.g. `"m/s"`, `"rad"`); `None` for dimensionless or non-Real.
    pub unit: Option<&'static str>,
    /// Display unit, e.g. `"deg"` for a `"rad"` variable a person reads in degrees.
    pub display_unit: Option<&'static str>,
    /// Range checked on every set (out of range: an input's value `fmi2Error`, a parameter's
    /// `fmi2Discard`, clipped where [`Variable::saturates`]); inclusive, as the XML's
    /// `min`/`max` say, unless [`Variable::open`] excludes a bound.
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Whether `min` (`.0`) and `max` (`.1`) are themselves refused: FMI 2.0 can only write
    /// inclusive bounds, so the XML declares the nearest value inside
    /// ([`crate::rules::declared_bounds`]: `min="2.2250738585072014e-308"` for a quantity that
    /// must be positive) and the set refuses 0 with a message saying `(0, …)`.
    pub open: (bool, bool),
    /// For a Real input with both bounds, inclusive: a finite value beyond them is clipped to
    /// the nearer one (`fmi2Warning`) instead of refused, as an actuator saturates.
    pub saturates: bool,
    /// For an output: the value references of the inputs it depends on directly at a
    /// communication point (`dependencies` of `ModelStructure/Outputs`, FMI 2.0 §2.2.8);
    /// `None` keeps the standard's default, a dependence on every input.
    pub depends_on: Option<&'static [ValueRef]>,
    pub description: &'static str,
}

impl Variable {
    /// A Real variable with no unit, range or explicit `initial`; refine with struct update
    /// syntax (`Variable { unit: Some("m"), ..Variable::real(...) }`).
    pub const fn real(
        name: &'static str,
        vr: ValueRef,
        causality: Causality,
        variability: Variability,
        description: &'static str,
    ) -> Self {
        Variable {
            name,
            vr,
            ty: VarType::Real,
            causality,
            variability,
            initial: None,
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            open: (false, false),
            saturates: false,
            depends_on: None,
            description,
        }
    }
}

/// Static facts about a model: the `fmiModelDescription` attributes and its variable table.
#[derive(Debug)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// Also the shared library's file stem (`binaries/linux64/<id>.so`).
    pub model_identifier: &'static str,
    /// Checked against `fmuGUID` at `fmi2Instantiate`; derived from the description
    /// ([`crate::description::guid`]), so write `Guid::derived()`.
    pub guid: Guid,
    pub description: &'static str,
    pub variables: &'static [Variable],
    /// `DefaultExperiment`: (start, stop, step size) in seconds.
    pub default_experiment: Option<(f64, f64, f64)>,
}

impl ModelInfo {
    /// The variable named `name`, if the table has one: how code outside the table (a master,
    /// a benchmark, a test) finds a value reference without writing it down again.
    pub fn variable(&self, name: &str) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

/// Where a model's GUID is kept once [`crate::description::guid`] has derived it: a hand-written
/// GUID would let an XML and a binary from builds with different tables pass as one FMU.
#[derive(Debug)]
pub struct Guid(pub(crate) std::sync::OnceLock<[u8; crate::description::GUID_LEN]>);

impl Guid {
    /// Empty until first asked for (a `const fn`, so a `static ModelInfo` can hold it).
    pub const fn derived() -> Guid {
        Guid(std::sync::OnceLock::new())
    }
}

/// An error inside a model; the export layer turns it into `fmi2Error` plus one log line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ModelError(pub String);

impl ModelError {
    pub fn new(msg: impl Into<String>) -> Self {
        ModelError(msg.into())
    }
}

/// How a successful `do_step` ended, in FMI terms.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`: the step was taken; the text is logged under `logStatusWarning`.
    Warning(String),
    /// `fmi2Discard`: the step was not (wholly) taken. The model must leave its outputs at
    /// their last valid values (the layer restores nothing: gets are served from the model).
    Discard(String),
    /// `fmi2Discard`, and the slave asks the master to end the simulation: `fmi2Terminated`
    /// answers true (FMI 2.0 §4.2.3), and `fmi2LastSuccessfulTime` says where it ended. For a
    /// model that reached a point it cannot simulate past (a vehicle lost). The text is
    /// logged as a warning, as the user must learn why the run ended (a plain discard's is a
    /// debug message, §2.1.3). The outputs stay at their last valid values, as for `Discard`.
    End(String),
}

/// A model the export layer can serve. The export layer has already checked, before any call
/// here, that the value reference exists, has the value's type, may be set in the current state,
/// and that a Real is finite and within the declared range (`min` and `max` as the model
/// description writes them, `rules::declared_bounds`).
///
/// `Clone` gives `fmi2GetFMUstate`; `Serialize`/`DeserializeOwned` give
/// `fmi2SerializeFMUstate`/`fmi2DeSerializeFMUstate`, in postcard's format, which is not
/// self-describing: serde attributes that need one (`untagged`, `flatten`,
/// `skip_serializing_if`) fail when a state is read back.
pub trait Model: Clone + Send + Serialize + DeserializeOwned + 'static {
    /// The variable table and the XML attributes.
    fn info() -> &'static ModelInfo;
    /// A fresh instance holding every variable's start value (`fmi2Instantiate`, `fmi2Reset`).
    fn instantiate() -> Result<Self, ModelError>;
    /// The initial values: calculated parameters, the initial state and everything outputs
    /// are read from, computed **from scratch** from the start values and whatever was set
    /// since instantiation. The export layer calls it at `fmi2ExitInitializationMode` and
    /// before a get in Initialization Mode that follows a set (FMI 2.0 §4.2.4: initial
    /// unknowns are functions of the knowns set so far), so it may run several times and must
    /// not depend on an earlier run. Afterwards every computed Real (output, calculated
    /// parameter, local) must read finite: the layer checks, and fails the initialisation
    /// naming the first that does not.
    fn compute_initial_values(&mut self) -> Result<(), ModelError>;
    /// A warning about the initial values just computed, if any: `fmi2ExitInitializationMode`
    /// then returns `fmi2Warning` with it (a start outside what the model's data cover, say),
    /// and the instance goes on as after `fmi2OK`.
    fn initial_warning(&self) -> Option<String> {
        None
    }
    /// Current value of a variable the table declares.
    fn get(&self, vr: ValueRef) -> Result<Value, ModelError>;
    /// Set a variable the table declares (already checked as described above).
    fn set(&mut self, vr: ValueRef, value: Value) -> Result<(), ModelError>;
    /// `fmi2DoStep` from communication point `t` over `h > 0` seconds.
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, ModelError>;
    /// Why a state read back by `fmi2DeSerializeFMUstate` is not one this model can be in,
    /// beyond what its variables show (the export layer checks that every variable reads, is
    /// finite and, for parameters and inputs, lies in its range): the shapes of internal
    /// matrices, say. The checksum catches damaged bytes, not bytes sealed again by hand.
    fn check_restored(&self) -> Result<(), ModelError> {
        Ok(())
    }
}
