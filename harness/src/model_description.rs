//! Reading `modelDescription.xml` (FMI 2.0 §2.2): tolerant of what the standard lets tools add
//! (vendor annotations, extra attributes such as `author`, unknown elements), strict about what
//! a master needs: `fmiVersion="2.0"`, a `CoSimulation` or `ModelExchange` element with a
//! `modelIdentifier` that is a C identifier (it names the binary and its functions' prefix), a
//! `guid`, and for every `ScalarVariable` a unique `name`, a `valueReference`, a known
//! `causality` and base type, and a `declaredType` (if any) that `TypeDefinitions` defines with
//! that base type. Only a Co-Simulation FMU can be simulated ([`ModelDescription::require_co_simulation`]);
//! any can be described.

use std::collections::{HashMap, HashSet};

use serde::Deserialize;

/// Why a `modelDescription.xml` cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ModelDescriptionError {
    #[error("malformed modelDescription.xml: {0}")]
    Xml(String),
    #[error(
        "modelDescription.xml nests elements more than {MAX_DEPTH} deep: no model description does"
    )]
    TooDeep,
    #[error("modelDescription.xml has fmiVersion=\"{0}\", but only FMI 2.0 is supported")]
    WrongVersion(String),
    #[error("modelDescription.xml: <{element}> lacks the required attribute {attribute}")]
    MissingAttribute {
        element: String,
        attribute: &'static str,
    },
    #[error("modelDescription.xml has no <CoSimulation> element: not a Co-Simulation FMU")]
    NotCoSimulation,
    #[error("modelDescription.xml has neither <CoSimulation> nor <ModelExchange>: no FMU type")]
    NoFmuType,
    #[error("modelDescription.xml: <{element}> modelIdentifier=\"{value}\" is not a C identifier (letters, digits and _, not starting with a digit): it names the binary and its functions")]
    BadIdentifier {
        element: &'static str,
        value: String,
    },
    #[error("modelDescription.xml: variable {name}: declaredType=\"{declared}\" {problem}")]
    BadDeclaredType {
        name: String,
        declared: String,
        problem: String,
    },
    #[error("modelDescription.xml: <{element}> {attribute}=\"{value}\" is not a number")]
    NotANumber {
        element: &'static str,
        attribute: &'static str,
        value: String,
    },
    #[error("modelDescription.xml has no <ModelVariables>, which FMI 2.0 requires")]
    NoModelVariables,
    #[error("modelDescription.xml: a ScalarVariable (valueReference {0}) has an empty name")]
    EmptyName(String),
    #[error(
        "modelDescription.xml: variable {name}: causality=\"{}\" with \
         variability=\"{variability}\", which FMI 2.0 (§2.2.7) does not allow{}",
        causality.as_str(),
        forbidden_combination(*causality, variability, *ty).unwrap_or_default()
    )]
    ForbiddenCombination {
        name: String,
        causality: Causality,
        variability: String,
        ty: VarType,
    },
    #[error("modelDescription.xml: variable {name}: min=\"{min}\" is above max=\"{max}\"")]
    EmptyRange {
        name: String,
        // Boxed: a third String would make every error (and the master's results) larger.
        min: Box<str>,
        max: Box<str>,
    },
    #[error("modelDescription.xml: variable {name}: {attribute}=\"{value}\" is not valid")]
    BadAttribute {
        name: String,
        attribute: &'static str,
        value: String,
    },
    #[error("modelDescription.xml: variable {0} has no Real, Integer, Boolean, String or Enumeration element")]
    MissingType(String),
    #[error("modelDescription.xml: variable name {0} appears more than once")]
    DuplicateName(String),
    #[error("modelDescription.xml: variables {0} and {1} are aliases (one base type and valueReference) and both have a start value, which FMI 2.0 allows one of an alias set that is not constant")]
    AliasStarts(String, String),
    #[error("modelDescription.xml: <CoSimulation> {attribute}=\"{value}\" is not a boolean")]
    BadFlag {
        attribute: &'static str,
        value: String,
    },
}

/// FMI 2.0 base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

/// `causality` (FMI 2.0 §2.2.7); absent means `local`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            _ => return None,
        })
    }

    /// The name the XML uses, for messages.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// One `ScalarVariable`, reduced to what a master uses.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub ty: VarType,
    /// The `start` attribute as written, if any.
    pub start: Option<String>,
    /// The variable's `quantity`, `unit`, `displayUnit`, `min` and `max` as written, each
    /// from its `declaredType` (a `TypeDefinitions/SimpleType`) where the variable does not
    /// give it itself (FMI 2.0 §2.2.3).
    pub quantity: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
    /// The variable's `description`, if given.
    pub description: Option<String>,
}

impl ScalarVariable {
    /// `min` and `max` as numbers (blanks around them dropped, as they were validated).
    pub fn bounds(&self) -> (Option<f64>, Option<f64>) {
        let bound = |b: &Option<String>| b.as_deref().and_then(|t| t.trim().parse().ok());
        (bound(&self.min), bound(&self.max))
    }
}

/// `DefaultExperiment` (all optional in the standard).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// Relative tolerance, for the slave's own solver.
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// One `UnitDefinitions/Unit` (FMI 2.0 §2.2.2): the unit `name` variables refer to, as
/// `factor · (SI base units with these exponents) + offset`; display units are left out.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitDefinition {
    pub name: String,
    /// Exponents of kg, m, s, A, K, mol, cd and rad, in [`BASE_UNITS`]' order.
    pub exponents: [i32; 8],
    pub factor: f64,
    pub offset: f64,
}

/// The SI base units of `BaseUnit`'s exponents, with rad, by their attribute names.
pub const BASE_UNITS: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// A validated FMI 2.0 Co-Simulation model description.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub model_name: String,
    /// The optional `description`, `author`, `version`, `copyright`, `license` and
    /// `generationTool` of the model.
    pub description: Option<String>,
    pub author: Option<String>,
    pub version: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub guid: String,
    /// Also the shared library's stem: `binaries/linux64/<model_identifier>.so`. The
    /// `CoSimulation` one, or the `ModelExchange` one of a Model-Exchange-only FMU.
    pub model_identifier: String,
    /// Which interfaces the FMU declares (at least one).
    pub co_simulation: bool,
    pub model_exchange: bool,
    pub variables: Vec<ScalarVariable>,
    /// `UnitDefinitions`, in the XML's order.
    pub units: Vec<UnitDefinition>,
    pub default_experiment: Option<DefaultExperiment>,
    /// `canHandleVariableCommunicationStepSize` (false when absent, as the standard has it):
    /// whether the slave takes steps of another size than the first.
    pub variable_step: bool,
    /// `canBeInstantiatedOnlyOncePerProcess` (false when absent): whether a master may hold
    /// at most one instance of the FMU at a time.
    pub once_per_process: bool,
}

impl ModelDescription {
    /// Parses and validates the text of a `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Self, ModelDescriptionError> {
        within_depth(xml)?;
        let raw: RawModelDescription =
            quick_xml::de::from_str(xml).map_err(|e| ModelDescriptionError::Xml(e.to_string()))?;
        raw.validate()
    }

    /// Refuses a Model-Exchange-only FMU, which this master cannot drive.
    pub fn require_co_simulation(&self) -> Result<(), ModelDescriptionError> {
        match self.co_simulation {
            true => Ok(()),
            false => Err(ModelDescriptionError::NotCoSimulation),
        }
    }

    /// The variable called `name`, if declared.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Whether `name` is an output.
    pub fn has_output(&self, name: &str) -> bool {
        self.variable(name)
            .is_some_and(|v| v.causality == Causality::Output)
    }

    /// The definition of unit `name`, if `UnitDefinitions` has one.
    pub fn unit(&self, name: &str) -> Option<&UnitDefinition> {
        self.units.iter().find(|u| u.name == name)
    }

    /// Variables of one causality, in the XML's order.
    pub fn with_causality(&self, causality: Causality) -> impl Iterator<Item = &ScalarVariable> {
        self.variables
            .iter()
            .filter(move |v| v.causality == causality)
    }
}

// Raw serde mirror: every field optional so that a missing one becomes a message naming it
// instead of a serde error; unknown elements and attributes are ignored by serde's default.

#[derive(Deserialize)]
struct RawModelDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: Option<String>,
    #[serde(rename = "@modelName")]
    model_name: Option<String>,
    #[serde(rename = "@guid")]
    guid: Option<String>,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@author")]
    author: Option<String>,
    #[serde(rename = "@version")]
    version: Option<String>,
    #[serde(rename = "@copyright")]
    copyright: Option<String>,
    #[serde(rename = "@license")]
    license: Option<String>,
    #[serde(rename = "@generationTool")]
    generation_tool: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<RawCoSimulation>,
    #[serde(rename = "ModelExchange")]
    model_exchange: Option<RawModelExchange>,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: Option<RawUnitDefinitions>,
    #[serde(rename = "TypeDefinitions")]
    type_definitions: Option<RawTypeDefinitions>,
    #[serde(rename = "ModelVariables")]
    model_variables: Option<RawModelVariables>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<RawDefaultExperiment>,
}

#[derive(Deserialize)]
struct RawCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: Option<String>,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: Option<String>,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: Option<String>,
}

#[derive(Deserialize)]
struct RawModelExchange {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: Option<String>,
}

#[derive(Deserialize)]
struct RawUnitDefinitions {
    #[serde(rename = "Unit", default)]
    units: Vec<RawUnit>,
}

#[derive(Deserialize)]
struct RawUnit {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "BaseUnit")]
    base: Option<RawBaseUnit>,
}

/// `BaseUnit`: every attribute optional, exponents 0, factor 1 and offset 0 by default.
#[derive(Deserialize, Default)]
struct RawBaseUnit {
    #[serde(rename = "@kg", default, deserialize_with = "number_attribute")]
    kg: Option<i32>,
    #[serde(rename = "@m", default, deserialize_with = "number_attribute")]
    m: Option<i32>,
    #[serde(rename = "@s", default, deserialize_with = "number_attribute")]
    s: Option<i32>,
    #[serde(rename = "@A", default, deserialize_with = "number_attribute")]
    a: Option<i32>,
    #[serde(rename = "@K", default, deserialize_with = "number_attribute")]
    k: Option<i32>,
    #[serde(rename = "@mol", default, deserialize_with = "number_attribute")]
    mol: Option<i32>,
    #[serde(rename = "@cd", default, deserialize_with = "number_attribute")]
    cd: Option<i32>,
    #[serde(rename = "@rad", default, deserialize_with = "number_attribute")]
    rad: Option<i32>,
    #[serde(rename = "@factor", default, deserialize_with = "number_attribute")]
    factor: Option<f64>,
    #[serde(rename = "@offset", default, deserialize_with = "number_attribute")]
    offset: Option<f64>,
}

impl RawUnit {
    fn validate(self) -> Result<UnitDefinition, ModelDescriptionError> {
        let name = required(self.name, "Unit", "name")?;
        let b = self.base.unwrap_or_default();
        let exponents = [b.kg, b.m, b.s, b.a, b.k, b.mol, b.cd, b.rad].map(|e| e.unwrap_or(0));
        Ok(UnitDefinition {
            name,
            exponents,
            factor: b.factor.unwrap_or(1.0),
            offset: b.offset.unwrap_or(0.0),
        })
    }
}

#[derive(Deserialize)]
struct RawTypeDefinitions {
    #[serde(rename = "SimpleType", default)]
    types: Vec<RawSimpleType>,
}

#[derive(Deserialize)]
struct RawSimpleType {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(flatten)]
    ty: RawTyped,
}

/// The one base-type element of a `ScalarVariable` or `SimpleType`.
#[derive(Deserialize)]
struct RawTyped {
    #[serde(rename = "Real")]
    real: Option<RawTypeAttributes>,
    #[serde(rename = "Integer")]
    integer: Option<RawTypeAttributes>,
    #[serde(rename = "Boolean")]
    boolean: Option<RawTypeAttributes>,
    #[serde(rename = "String")]
    string: Option<RawTypeAttributes>,
    #[serde(rename = "Enumeration")]
    enumeration: Option<RawTypeAttributes>,
}

impl RawTyped {
    /// The base type and its attributes, if an element of a known base type is there.
    fn base(self) -> Option<(VarType, RawTypeAttributes)> {
        [
            (VarType::Real, self.real),
            (VarType::Integer, self.integer),
            (VarType::Boolean, self.boolean),
            (VarType::String, self.string),
            (VarType::Enumeration, self.enumeration),
        ]
        .into_iter()
        .find_map(|(ty, attrs)| attrs.map(|a| (ty, a)))
    }
}

#[derive(Deserialize)]
struct RawModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    variables: Vec<RawScalarVariable>,
}

#[derive(Deserialize)]
struct RawScalarVariable {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "@valueReference")]
    value_reference: Option<String>,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(rename = "@variability")]
    variability: Option<String>,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(flatten)]
    ty: RawTyped,
}

/// Elements a `modelDescription.xml` may nest: the schema's deepest path is 5, vendor
/// annotations may add their own levels.
pub const MAX_DEPTH: usize = 256;

/// Refuses XML nested deeper than [`MAX_DEPTH`] before serde sees it: the deserializer
/// buffers an unknown element inside a `ScalarVariable` (the `flatten`ed base type) by
/// recursion, so a few thousand levels there would overflow the stack and abort the process.
/// Also refuses content after the root element, which the deserializer never reads: an XML
/// document has one root (comments and processing instructions may follow it).
fn within_depth(xml: &str) -> Result<(), ModelDescriptionError> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let (mut depth, mut rooted) = (0usize, false);
    loop {
        let event = reader
            .read_event()
            .map_err(|e| ModelDescriptionError::Xml(e.to_string()))?;
        let content = match &event {
            Event::Start(_) | Event::Empty(_) | Event::CData(_) | Event::GeneralRef(_) => true,
            Event::Text(t) => !t.iter().all(u8::is_ascii_whitespace),
            _ => false,
        };
        if content && rooted && depth == 0 {
            return Err(ModelDescriptionError::Xml(
                "content after the root element".to_owned(),
            ));
        }
        // The deserializer reads any root as the model description's.
        if let (Event::Start(e) | Event::Empty(e), 0) = (&event, depth) {
            if e.name().as_ref() != b"fmiModelDescription" {
                return Err(ModelDescriptionError::Xml(format!(
                    "the root element is <{}>, not <fmiModelDescription>",
                    String::from_utf8_lossy(e.name().as_ref())
                )));
            }
        }
        match event {
            Event::Start(_) => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Err(ModelDescriptionError::TooDeep);
                }
            }
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                rooted |= depth == 0;
            }
            Event::Empty(_) => rooted |= depth == 0,
            Event::Eof => return Ok(()),
            _ => {}
        }
    }
}

/// A numeric attribute as XML Schema reads an `xs:double` or `xs:int`: blanks around it
/// collapsed (`stopTime=" 1 "` is 1), then parsed.
fn number_attribute<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: std::str::FromStr,
{
    let Some(text) = Option::<String>::deserialize(d)? else {
        return Ok(None);
    };
    text.trim()
        .parse()
        .map(Some)
        .map_err(|_| serde::de::Error::custom(format!("{text:?} is not a number")))
}

#[derive(Deserialize, Default)]
struct RawTypeAttributes {
    #[serde(rename = "@declaredType")]
    declared_type: Option<String>,
    #[serde(rename = "@start")]
    start: Option<String>,
    #[serde(rename = "@quantity")]
    quantity: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "@displayUnit")]
    display_unit: Option<String>,
    #[serde(rename = "@min")]
    min: Option<String>,
    #[serde(rename = "@max")]
    max: Option<String>,
}

/// A `SimpleType` of `TypeDefinitions`: its base type and the attributes it gives variables.
struct SimpleType {
    name: String,
    ty: VarType,
    attrs: RawTypeAttributes,
}

/// Its numbers as written, parsed where the attribute can be named ([`Self::read`]).
#[derive(Deserialize)]
struct RawDefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: Option<String>,
    #[serde(rename = "@stopTime")]
    stop_time: Option<String>,
    #[serde(rename = "@tolerance")]
    tolerance: Option<String>,
    #[serde(rename = "@stepSize")]
    step_size: Option<String>,
}

impl RawDefaultExperiment {
    fn read(self) -> Result<DefaultExperiment, ModelDescriptionError> {
        let number = |text: Option<String>, attribute| {
            text.map(|text| {
                lexical(VarType::Real, &text).ok_or(ModelDescriptionError::NotANumber {
                    element: "DefaultExperiment",
                    attribute,
                    value: text,
                })
            })
            .transpose()
        };
        Ok(DefaultExperiment {
            start_time: number(self.start_time, "startTime")?,
            stop_time: number(self.stop_time, "stopTime")?,
            tolerance: number(self.tolerance, "tolerance")?,
            step_size: number(self.step_size, "stepSize")?,
        })
    }
}

/// `text` as a `modelIdentifier` of `element`: a C identifier, so that it can neither leave
/// the folder its binary is looked up in nor fail to prefix the binary's function names.
fn identifier(text: String, element: &'static str) -> Result<String, ModelDescriptionError> {
    let mut chars = text.chars();
    let c_identifier = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    match c_identifier {
        true => Ok(text),
        false => Err(ModelDescriptionError::BadIdentifier {
            element,
            value: text,
        }),
    }
}

fn required(
    value: Option<String>,
    element: &str,
    attribute: &'static str,
) -> Result<String, ModelDescriptionError> {
    value.ok_or_else(|| ModelDescriptionError::MissingAttribute {
        element: element.to_string(),
        attribute,
    })
}

impl RawModelDescription {
    fn validate(self) -> Result<ModelDescription, ModelDescriptionError> {
        let version = required(self.fmi_version, "fmiModelDescription", "fmiVersion")?;
        if version != "2.0" {
            return Err(ModelDescriptionError::WrongVersion(version));
        }
        let model_name = required(self.model_name, "fmiModelDescription", "modelName")?;
        let guid = required(self.guid, "fmiModelDescription", "guid")?;
        let me_identifier = self
            .model_exchange
            .map(|me| {
                let id = required(me.model_identifier, "ModelExchange", "modelIdentifier")?;
                identifier(id, "ModelExchange")
            })
            .transpose()?;
        let (co_simulation, model_exchange) =
            (self.co_simulation.is_some(), me_identifier.is_some());
        let (model_identifier, variable_step, once_per_process) =
            match (self.co_simulation, me_identifier) {
                (Some(cs), _) => {
                    let id = required(cs.model_identifier, "CoSimulation", "modelIdentifier")?;
                    (
                        identifier(id, "CoSimulation")?,
                        flag(cs.variable_step, "canHandleVariableCommunicationStepSize")?,
                        flag(cs.once_per_process, "canBeInstantiatedOnlyOncePerProcess")?,
                    )
                }
                (None, Some(id)) => (id, false, false),
                (None, None) => return Err(ModelDescriptionError::NoFmuType),
            };
        let units = self
            .unit_definitions
            .map(|u| u.units)
            .unwrap_or_default()
            .into_iter()
            .map(RawUnit::validate)
            .collect::<Result<Vec<_>, _>>()?;
        let types = self
            .type_definitions
            .map(|t| t.types)
            .unwrap_or_default()
            .into_iter()
            .map(RawSimpleType::validate)
            .collect::<Result<Vec<_>, _>>()?;
        let raw_vars = self
            .model_variables
            .ok_or(ModelDescriptionError::NoModelVariables)?
            .variables;
        let mut variables: Vec<ScalarVariable> = Vec::with_capacity(raw_vars.len());
        // The non-constant variables with a start value, as (reference space, value
        // reference): Integer and Enumeration share fmi2Get/SetInteger, so one space.
        let space = |ty| match ty {
            VarType::Enumeration => VarType::Integer,
            other => other,
        };
        // Hashed, not scanned: a large exported model has hundreds of thousands of variables,
        // and a scan per variable took 25 s for 100 000 of them.
        let mut names = HashSet::with_capacity(raw_vars.len());
        let mut started = HashMap::new();
        for raw in raw_vars {
            let constant = raw.variability.as_deref() == Some("constant");
            let v = raw.validate(&types)?;
            if !names.insert(v.name.clone()) {
                return Err(ModelDescriptionError::DuplicateName(v.name));
            }
            if v.start.is_some() && !constant {
                let alias = (space(v.ty), v.value_reference);
                if let Some(&at) = started.get(&alias) {
                    let first: &ScalarVariable = &variables[at];
                    return Err(ModelDescriptionError::AliasStarts(
                        first.name.clone(),
                        v.name,
                    ));
                }
                started.insert(alias, variables.len());
            }
            variables.push(v);
        }
        Ok(ModelDescription {
            model_name,
            description: self.description,
            author: self.author,
            version: self.version,
            copyright: self.copyright,
            license: self.license,
            generation_tool: self.generation_tool,
            guid,
            model_identifier,
            co_simulation,
            model_exchange,
            variables,
            units,
            default_experiment: self
                .default_experiment
                .map(RawDefaultExperiment::read)
                .transpose()?,
            variable_step,
            once_per_process,
        })
    }
}

/// A boolean capability flag of `<CoSimulation>` (false when absent).
fn flag(value: Option<String>, attribute: &'static str) -> Result<bool, ModelDescriptionError> {
    match value.as_deref().map(str::trim) {
        None | Some("false" | "0") => Ok(false),
        Some("true" | "1") => Ok(true),
        Some(other) => Err(ModelDescriptionError::BadFlag {
            attribute,
            value: other.to_string(),
        }),
    }
}

impl RawSimpleType {
    fn validate(self) -> Result<SimpleType, ModelDescriptionError> {
        let name = required(self.name, "SimpleType", "name")?;
        let (ty, attrs) =
            self.ty
                .base()
                .ok_or_else(|| ModelDescriptionError::MissingAttribute {
                    element: format!("SimpleType name=\"{name}\""),
                    attribute: "a Real, Integer, Boolean, String or Enumeration element",
                })?;
        Ok(SimpleType { name, ty, attrs })
    }
}

/// `text` as a value of type `ty`, blanks around it collapsed as XML Schema reads an
/// xs:double, xs:int or xs:boolean (true, false, 1 or 0, as 1 or 0); `None` when it is none.
/// Any text is a String (read as 0).
fn lexical(ty: VarType, text: &str) -> Option<f64> {
    let t = text.trim();
    match ty {
        VarType::Real => t.parse().ok(),
        VarType::Integer | VarType::Enumeration => t.parse::<i32>().ok().map(f64::from),
        VarType::Boolean => match t {
            "true" | "1" => Some(1.0),
            "false" | "0" => Some(0.0),
            _ => None,
        },
        VarType::String => Some(0.0),
    }
}

/// Why FMI 2.0's table of causality and variability (§2.2.7) forbids `variability` (as
/// written) for a variable of `causality` and type `ty`, if it does; an unknown variability
/// too. Only a variability the XML states is checked: its default, continuous, is absent.
fn forbidden_combination(
    causality: Causality,
    variability: &str,
    ty: VarType,
) -> Option<&'static str> {
    use Causality::*;
    if !matches!(
        variability,
        "constant" | "fixed" | "tunable" | "discrete" | "continuous"
    ) {
        return Some(": no variability FMI 2.0 has");
    }
    match (causality, variability) {
        (_, "continuous") if ty != VarType::Real => Some(": only a Real may be continuous"),
        (Parameter | CalculatedParameter, "constant" | "discrete" | "continuous") => {
            Some(": a parameter is fixed or tunable")
        }
        (Input, "constant" | "fixed" | "tunable") => Some(": an input is discrete or continuous"),
        (Output, "fixed" | "tunable") => Some(": an output is constant, discrete or continuous"),
        (Independent, v) if v != "continuous" => Some(": the independent variable is continuous"),
        _ => None,
    }
}

impl RawScalarVariable {
    fn validate(self, types: &[SimpleType]) -> Result<ScalarVariable, ModelDescriptionError> {
        let name = required(self.name, "ScalarVariable", "name")?;
        let element = format!("ScalarVariable name=\"{name}\"");
        let vr_text = required(self.value_reference, &element, "valueReference")?;
        if name.is_empty() {
            return Err(ModelDescriptionError::EmptyName(vr_text));
        }
        let value_reference =
            vr_text
                .trim()
                .parse()
                .map_err(|_| ModelDescriptionError::BadAttribute {
                    name: name.clone(),
                    attribute: "valueReference",
                    value: vr_text.clone(),
                })?;
        let causality = match self.causality {
            None => Causality::Local,
            Some(c) => Causality::parse(&c).ok_or(ModelDescriptionError::BadAttribute {
                name: name.clone(),
                attribute: "causality",
                value: c,
            })?,
        };
        let (ty, attrs) = self
            .ty
            .base()
            .ok_or_else(|| ModelDescriptionError::MissingType(name.clone()))?;
        if let Some(variability) = self.variability {
            if forbidden_combination(causality, &variability, ty).is_some() {
                return Err(ModelDescriptionError::ForbiddenCombination {
                    name,
                    causality,
                    variability,
                    ty,
                });
            }
        }
        if ty == VarType::Enumeration && attrs.declared_type.is_none() {
            return Err(ModelDescriptionError::MissingAttribute {
                element: format!("Enumeration of {element}"),
                attribute: "declaredType",
            });
        }
        let declared = match &attrs.declared_type {
            None => None,
            Some(d) => {
                let bad = |problem: String| ModelDescriptionError::BadDeclaredType {
                    name: name.clone(),
                    declared: d.clone(),
                    problem,
                };
                let t = types
                    .iter()
                    .find(|t| &t.name == d)
                    .ok_or_else(|| bad("is not a SimpleType of TypeDefinitions".into()))?;
                if t.ty != ty {
                    return Err(bad(format!("is {:?}, but the variable is {ty:?}", t.ty)));
                }
                Some(&t.attrs)
            }
        };
        // The variable's own attribute, else its declared type's.
        let inherit = |own: Option<String>, of: fn(&RawTypeAttributes) -> &Option<String>| {
            own.or_else(|| declared.and_then(|t| of(t).clone()))
        };
        // A bound is a number of the variable's type, an xs:double or an xs:int (blanks
        // around it collapsed): one that is not would silently bound nothing.
        let bound = |text: Option<String>, attribute| match text {
            Some(t) => {
                let trimmed = t.trim();
                let valid = match ty {
                    VarType::Boolean | VarType::String => true,
                    _ => lexical(ty, trimmed).is_some_and(|x| !x.is_nan()),
                };
                if valid {
                    Ok(Some(trimmed.to_string()))
                } else {
                    Err(ModelDescriptionError::BadAttribute {
                        name: name.clone(),
                        attribute,
                        value: t,
                    })
                }
            }
            None => Ok(None),
        };
        let (min, max) = (
            bound(inherit(attrs.min, |t| &t.min), "min")?,
            bound(inherit(attrs.max, |t| &t.max), "max")?,
        );
        if let (Some(lo), Some(hi)) = (&min, &max) {
            // Both are the type's numbers (checked above), NaN excluded.
            if lexical(ty, lo) > lexical(ty, hi) {
                return Err(ModelDescriptionError::EmptyRange {
                    name,
                    min: lo.as_str().into(),
                    max: hi.as_str().into(),
                });
            }
        }
        // A start value is one of the type's (xs:boolean is true, false, 1 or 0): one that is
        // not would reach the FMU as something else, or fail only when the master sets it.
        if let Some(start) = &attrs.start {
            if lexical(ty, start).is_none() {
                return Err(ModelDescriptionError::BadAttribute {
                    name,
                    attribute: "start",
                    value: start.clone(),
                });
            }
        }
        Ok(ScalarVariable {
            name,
            value_reference,
            causality,
            ty,
            start: attrs.start,
            quantity: inherit(attrs.quantity, |t| &t.quantity),
            unit: inherit(attrs.unit, |t| &t.unit),
            display_unit: inherit(attrs.display_unit, |t| &t.display_unit),
            min,
            max,
            description: self.description,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xml(root_attrs: &str, body: &str) -> String {
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription {root_attrs}>
  <CoSimulation modelIdentifier="Lag" canHandleVariableCommunicationStepSize="true"/>
  {body}
</fmiModelDescription>"#
        )
    }

    const OK_ROOT: &str = r#"fmiVersion="2.0" modelName="Lag" guid="{g}" author="someone""#;
    const OK_VARS: &str = r#"<ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" vendorThing="x"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/><Annotations/></ScalarVariable>
    <ScalarVariable name="n" valueReference="0"><Integer start="3"/></ScalarVariable>
  </ModelVariables>"#;

    /// What FMI 2.0 forbids a variable to declare is refused, naming the variable and the
    /// attribute: a start value or bounds its type cannot hold, an empty range, a causality
    /// with a variability its table does not allow, an Enumeration without its type; and a
    /// description without variables or under another root.
    #[test]
    fn declarations_fmi_forbids_are_refused_naming_what() {
        let u = r#"<ScalarVariable name="u" valueReference="0" causality="input" vendorThing="x"><Real start="0"/></ScalarVariable>"#;
        let with = |replacement: &str| xml(OK_ROOT, &OK_VARS.replace(u, replacement));
        let var = |attrs: &str, element: &str| {
            with(&format!("<ScalarVariable name=\"u\" valueReference=\"0\" {attrs}>{element}</ScalarVariable>"))
        };
        for (text, needles) in [
            (
                var("causality=\"input\"", "<Real start=\"abc\"/>"),
                vec!["variable u", "start=\"abc\""],
            ),
            (
                var("causality=\"input\"", "<Integer start=\"1.5\"/>"),
                vec!["start=\"1.5\""],
            ),
            (
                var(
                    "causality=\"input\" variability=\"discrete\"",
                    "<Boolean start=\"yes\"/>",
                ),
                vec!["start=\"yes\""],
            ),
            (
                var(
                    "causality=\"input\"",
                    "<Real start=\"0\" min=\"2\" max=\"1\"/>",
                ),
                vec!["min=\"2\" is above max=\"1\""],
            ),
            (
                var("causality=\"input\"", "<Real start=\"0\" min=\"NaN\"/>"),
                vec!["min=\"NaN\" is not valid"],
            ),
            (
                var(
                    "causality=\"input\" variability=\"discrete\"",
                    "<Integer start=\"0\" min=\"5\" max=\"-5\"/>",
                ),
                vec!["is above"],
            ),
            (
                var(
                    "causality=\"input\" variability=\"constant\"",
                    "<Real start=\"0\"/>",
                ),
                vec![
                    "causality=\"input\" with variability=\"constant\"",
                    "discrete or continuous",
                ],
            ),
            (
                var(
                    "causality=\"parameter\" variability=\"continuous\"",
                    "<Real start=\"0\"/>",
                ),
                vec!["fixed or tunable"],
            ),
            (
                var("causality=\"output\" variability=\"tunable\"", "<Real/>"),
                vec!["an output is"],
            ),
            (
                var(
                    "causality=\"independent\" variability=\"discrete\"",
                    "<Real/>",
                ),
                vec!["independent variable is continuous"],
            ),
            (
                var(
                    "causality=\"input\" variability=\"continuous\"",
                    "<Integer start=\"0\"/>",
                ),
                vec!["only a Real"],
            ),
            (
                var(
                    "causality=\"input\" variability=\"sometimes\"",
                    "<Real start=\"0\"/>",
                ),
                vec!["no variability FMI 2.0 has"],
            ),
            (
                var(
                    "causality=\"input\" variability=\"discrete\"",
                    "<Enumeration start=\"1\"/>",
                ),
                vec!["lacks the required attribute declaredType"],
            ),
            (
                with(r#"<ScalarVariable name="" valueReference="0"><Real/></ScalarVariable>"#),
                vec!["empty name"],
            ),
            (xml(OK_ROOT, ""), vec!["no <ModelVariables>"]),
            (
                xml(OK_ROOT, OK_VARS).replace("fmiModelDescription", "fmuDescription"),
                vec!["the root element is <fmuDescription>"],
            ),
        ] {
            let err = ModelDescription::parse(&text).expect_err(&text).to_string();
            assert!(needles.iter().all(|n| err.contains(n)), "{err}");
        }
        // What the table allows, and the unstated default variability, are read.
        for (attrs, element) in [
            (
                "causality=\"parameter\" variability=\"tunable\"",
                "<Real start=\"1\" min=\"1\" max=\"1\"/>",
            ),
            (
                "causality=\"output\" variability=\"constant\"",
                "<Integer start=\" 3 \"/>",
            ),
            (
                "causality=\"input\" variability=\"discrete\"",
                "<Boolean start=\"1\"/>",
            ),
            ("causality=\"parameter\"", "<Real start=\"INF\"/>"),
            (
                "causality=\"local\" variability=\"fixed\"",
                "<String start=\"any text\"/>",
            ),
        ] {
            let text = var(attrs, element);
            assert!(ModelDescription::parse(&text).is_ok(), "{text}");
        }
    }

    #[test]
    fn content_after_the_root_element_is_refused() {
        let ok = xml(OK_ROOT, OK_VARS);
        assert!(ModelDescription::parse(&format!("{ok}\n<!-- a comment -->\n")).is_ok());
        for tail in ["<junk/>", "<bad>x</bad>", "text", "&amp;", "<![CDATA[x]]>"] {
            let err = ModelDescription::parse(&format!("{ok}\n{tail}")).err();
            assert!(
                matches!(&err, Some(ModelDescriptionError::Xml(e)) if e.contains("after the root")),
                "{tail}: {err:?}"
            );
        }
    }

    #[test]
    fn deep_nesting_is_refused_not_a_stack_overflow() {
        let nested = |depth: usize| "<x>".repeat(depth) + &"</x>".repeat(depth);
        // Inside a ScalarVariable, 20 000 levels used to overflow the stack and abort.
        let deep = OK_VARS.replace("<Real start=\"0\"/>", &(nested(20_000) + "<Real/>"));
        let err = ModelDescription::parse(&xml(OK_ROOT, &deep)).err();
        assert!(
            matches!(err, Some(ModelDescriptionError::TooDeep)),
            "{err:?}"
        );
        // Vendor annotations may nest, within the limit (root, annotations, tool: 3 levels).
        let body = format!(
            "<VendorAnnotations><Tool name=\"t\">{}</Tool></VendorAnnotations>{OK_VARS}",
            nested(MAX_DEPTH - 3)
        );
        assert!(ModelDescription::parse(&xml(OK_ROOT, &body)).is_ok());
        // And inside a ScalarVariable, where the recursion was (root, variables, variable).
        let deepest = OK_VARS.replace(
            "<Real start=\"0\"/>",
            &(nested(MAX_DEPTH - 3) + "<Real start=\"0\"/>"),
        );
        assert!(ModelDescription::parse(&xml(OK_ROOT, &deepest)).is_ok());
    }

    #[test]
    fn reads_variables_and_tolerates_vendor_additions() {
        let body = format!("<VendorAnnotations><Tool name=\"t\"><x/></Tool></VendorAnnotations>{OK_VARS}<Unknown a=\"1\"/>");
        let md = ModelDescription::parse(&xml(OK_ROOT, &body)).unwrap();
        assert_eq!(md.model_identifier, "Lag");
        assert_eq!(md.guid, "{g}");
        assert_eq!(md.variables.len(), 3);
        let u = md.variable("u").unwrap();
        assert_eq!(
            (u.value_reference, u.causality, u.ty),
            (0, Causality::Input, VarType::Real)
        );
        assert_eq!(u.start.as_deref(), Some("0"));
        assert_eq!(md.variable("n").unwrap().causality, Causality::Local);
        assert_eq!(md.variable("n").unwrap().ty, VarType::Integer);
        assert_eq!(md.with_causality(Causality::Output).count(), 1);
    }

    #[test]
    fn variable_steps_only_when_declared() {
        let with = |attrs: &str| {
            let text = xml(OK_ROOT, OK_VARS).replace(
                " canHandleVariableCommunicationStepSize=\"true\"/>",
                &format!("{attrs}/>"),
            );
            ModelDescription::parse(&text)
        };
        assert!(
            with(" canHandleVariableCommunicationStepSize=\"true\"")
                .unwrap()
                .variable_step
        );
        assert!(
            with(" canHandleVariableCommunicationStepSize=\"1\"")
                .unwrap()
                .variable_step
        );
        assert!(
            !with(" canHandleVariableCommunicationStepSize=\"false\"")
                .unwrap()
                .variable_step
        );
        assert!(!with("").unwrap().variable_step, "absent is false");
        assert!(matches!(
            with(" canHandleVariableCommunicationStepSize=\"yes\""),
            Err(ModelDescriptionError::BadFlag { .. })
        ));
        let once = " canBeInstantiatedOnlyOncePerProcess";
        assert!(with(&format!("{once}=\"true\"")).unwrap().once_per_process);
        assert!(!with(&format!("{once}=\"false\"")).unwrap().once_per_process);
        assert!(!with("").unwrap().once_per_process, "absent is false");
        let err = with(&format!("{once}=\"maybe\"")).unwrap_err();
        assert!(
            err.to_string()
                .contains("canBeInstantiatedOnlyOncePerProcess=\"maybe\""),
            "{err}"
        );
    }

    #[test]
    fn rejects_other_fmi_versions() {
        let root = OK_ROOT.replace("2.0", "3.0");
        let err = ModelDescription::parse(&xml(&root, OK_VARS)).unwrap_err();
        assert!(matches!(err, ModelDescriptionError::WrongVersion(v) if v == "3.0"));
    }

    #[test]
    fn rejects_missing_required_attributes() {
        let root = OK_ROOT.replace(r#"guid="{g}""#, "");
        let err = ModelDescription::parse(&xml(&root, OK_VARS)).unwrap_err();
        assert!(err.to_string().contains("guid"), "{err}");
        let vars = OK_VARS.replace(r#"valueReference="1" "#, "");
        let err = ModelDescription::parse(&xml(OK_ROOT, &vars)).unwrap_err();
        assert!(err.to_string().contains("valueReference"), "{err}");
        assert!(err.to_string().contains("\"y\""), "{err}");
    }

    #[test]
    fn rejects_bad_causality_duplicates_and_missing_type() {
        let vars = OK_VARS.replace("causality=\"output\"", "causality=\"outlet\"");
        let err = ModelDescription::parse(&xml(OK_ROOT, &vars)).unwrap_err();
        assert!(err.to_string().contains("outlet"), "{err}");
        let vars = OK_VARS.replace("name=\"n\"", "name=\"u\"");
        let err = ModelDescription::parse(&xml(OK_ROOT, &vars)).unwrap_err();
        assert!(matches!(err, ModelDescriptionError::DuplicateName(n) if n == "u"));
        let vars = OK_VARS.replace("<Integer start=\"3\"/>", "");
        let err = ModelDescription::parse(&xml(OK_ROOT, &vars)).unwrap_err();
        assert!(matches!(err, ModelDescriptionError::MissingType(n) if n == "n"));
        // Aliases: one start value a set, unless constant; another base type is no alias
        // (u, Real, and n, Integer, share reference 0), but Enumeration is Integer's.
        let alias = |attrs: &str, start: &str| {
            let extra = format!("<ScalarVariable name=\"w\" valueReference=\"0\" {attrs}><Real {start}/></ScalarVariable>\n  </ModelVariables>");
            ModelDescription::parse(&xml(OK_ROOT, &OK_VARS.replace("</ModelVariables>", &extra)))
        };
        let err = alias(
            "causality=\"parameter\" variability=\"fixed\"",
            "start=\"1\"",
        )
        .unwrap_err();
        assert!(
            matches!(&err, ModelDescriptionError::AliasStarts(a, b) if a == "u" && b == "w"),
            "{err}"
        );
        assert!(alias("causality=\"output\"", "").is_ok());
        assert!(alias("variability=\"constant\"", "start=\"1\"").is_ok());
        let enumeration = OK_VARS.replace("</ModelVariables>", "<ScalarVariable name=\"e\" valueReference=\"0\" causality=\"parameter\" variability=\"fixed\"><Enumeration declaredType=\"E\" start=\"1\"/></ScalarVariable>\n  </ModelVariables>");
        let types = "<TypeDefinitions><SimpleType name=\"E\"><Enumeration><Item name=\"a\" value=\"1\"/></Enumeration></SimpleType></TypeDefinitions>";
        let err =
            ModelDescription::parse(&xml(OK_ROOT, &format!("{types}{enumeration}"))).unwrap_err();
        assert!(
            matches!(&err, ModelDescriptionError::AliasStarts(a, b) if a == "n" && b == "e"),
            "{err}"
        );
    }

    #[test]
    fn reads_model_exchange_only_but_refuses_to_simulate_it_and_broken_xml() {
        let cs = "<CoSimulation modelIdentifier=\"Lag\" canHandleVariableCommunicationStepSize=\"true\"/>";
        let text = xml(OK_ROOT, OK_VARS).replace(cs, "<ModelExchange modelIdentifier=\"LagMe\"/>");
        let md = ModelDescription::parse(&text).unwrap();
        assert_eq!(
            (
                md.co_simulation,
                md.model_exchange,
                md.model_identifier.as_str()
            ),
            (false, true, "LagMe")
        );
        assert!(matches!(
            md.require_co_simulation().unwrap_err(),
            ModelDescriptionError::NotCoSimulation
        ));
        let both = xml(OK_ROOT, OK_VARS).replace(
            cs,
            &format!("{cs}<ModelExchange modelIdentifier=\"LagMe\"/>"),
        );
        let md = ModelDescription::parse(&both).unwrap();
        assert_eq!(
            (
                md.co_simulation,
                md.model_exchange,
                md.model_identifier.as_str()
            ),
            (true, true, "Lag")
        );
        assert!(md.require_co_simulation().is_ok());
        assert!(matches!(
            ModelDescription::parse(&xml(OK_ROOT, OK_VARS).replace(cs, "")).unwrap_err(),
            ModelDescriptionError::NoFmuType
        ));
        assert!(matches!(
            ModelDescription::parse("<fmiModelDescription fmiVersion=\"2.0\"").unwrap_err(),
            ModelDescriptionError::Xml(_)
        ));
    }

    #[test]
    fn model_identifiers_must_be_c_identifiers() {
        for bad in ["../../x", "a/b", "", "1abc", "a b", "a.so", "é"] {
            let text = xml(OK_ROOT, OK_VARS).replace(
                "modelIdentifier=\"Lag\"",
                &format!("modelIdentifier=\"{bad}\""),
            );
            let err = ModelDescription::parse(&text).unwrap_err();
            assert!(
                matches!(&err, ModelDescriptionError::BadIdentifier { value, .. } if value == bad),
                "{bad}: {err}"
            );
            assert!(err.to_string().contains("not a C identifier"), "{err}");
        }
        for good in ["_x", "Lag_2", "BouncingBall"] {
            let text = xml(OK_ROOT, OK_VARS).replace(
                "modelIdentifier=\"Lag\"",
                &format!("modelIdentifier=\"{good}\""),
            );
            assert_eq!(
                ModelDescription::parse(&text).unwrap().model_identifier,
                good
            );
        }
        let me = xml(OK_ROOT, OK_VARS).replace(
            "/>\n  <ModelVariables>",
            "/><ModelExchange modelIdentifier=\"../y\"/>\n  <ModelVariables>",
        );
        assert!(matches!(
            ModelDescription::parse(&me).unwrap_err(),
            ModelDescriptionError::BadIdentifier {
                element: "ModelExchange",
                ..
            }
        ));
    }

    #[test]
    fn variables_inherit_attributes_from_their_declared_type() {
        let types = r#"<TypeDefinitions>
    <SimpleType name="Position"><Real quantity="Length" unit="m" displayUnit="km" min="0" max="1e5"/></SimpleType>
    <SimpleType name="Count"><Integer min="0"/></SimpleType>
  </TypeDefinitions>"#;
        let vars = r#"<ModelVariables>
    <ScalarVariable name="h" valueReference="0" causality="output"><Real declaredType="Position"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="1" causality="output"><Real declaredType="Position" unit="m/s" max="10"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="2" causality="output"><Integer declaredType="Count"/></ScalarVariable>
  </ModelVariables>"#;
        let md = ModelDescription::parse(&xml(OK_ROOT, &format!("{types}{vars}"))).unwrap();
        let h = md.variable("h").unwrap();
        let attrs = |v: &ScalarVariable| {
            [&v.quantity, &v.unit, &v.display_unit, &v.min, &v.max].map(|a| a.clone())
        };
        let some = |s: &str| Some(s.to_string());
        assert_eq!(
            attrs(h),
            [
                some("Length"),
                some("m"),
                some("km"),
                some("0"),
                some("1e5")
            ]
        );
        let v = md.variable("v").unwrap();
        assert_eq!(
            attrs(v),
            [
                some("Length"),
                some("m/s"),
                some("km"),
                some("0"),
                some("10")
            ],
            "its own win"
        );
        assert_eq!(md.variable("n").unwrap().min.as_deref(), Some("0"));
        let unknown = vars.replace("declaredType=\"Count\"", "declaredType=\"Nope\"");
        let err = ModelDescription::parse(&xml(OK_ROOT, &format!("{types}{unknown}"))).unwrap_err();
        assert!(
            err.to_string().contains("\"Nope\" is not a SimpleType"),
            "{err}"
        );
        let mismatch = vars.replace(
            "<Integer declaredType=\"Count\"/>",
            "<Integer declaredType=\"Position\"/>",
        );
        let err =
            ModelDescription::parse(&xml(OK_ROOT, &format!("{types}{mismatch}"))).unwrap_err();
        assert!(
            err.to_string()
                .contains("is Real, but the variable is Integer"),
            "{err}"
        );
    }

    #[test]
    fn reads_unit_definitions_with_the_standards_defaults() {
        let units = r#"<UnitDefinitions>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="degC"><BaseUnit K="1" offset="273.15"/><DisplayUnit name="degF" factor="1.8"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>"#;
        let md = ModelDescription::parse(&xml(OK_ROOT, &format!("{units}{OK_VARS}"))).unwrap();
        let names: Vec<_> = md.units.iter().map(|u| u.name.as_str()).collect();
        assert_eq!(names, ["m/s", "degC", "1"]);
        let speed = md.unit("m/s").unwrap();
        assert_eq!(speed.exponents, [0, 1, -1, 0, 0, 0, 0, 0]);
        assert_eq!((speed.factor, speed.offset), (1.0, 0.0));
        let celsius = md.unit("degC").unwrap();
        assert_eq!(
            celsius.exponents[BASE_UNITS.iter().position(|b| *b == "K").unwrap()],
            1
        );
        assert_eq!(
            (celsius.factor, celsius.offset),
            (1.0, 273.15),
            "not the display unit's"
        );
        assert_eq!(md.unit("1").unwrap().exponents, [0; 8]);
        assert!(md.unit("rad").is_none());
        let unnamed = units.replace("<Unit name=\"1\"/>", "<Unit/>");
        let err = ModelDescription::parse(&xml(OK_ROOT, &unnamed)).unwrap_err();
        assert!(
            err.to_string()
                .contains("<Unit> lacks the required attribute name"),
            "{err}"
        );
        let fractional = units.replace("s=\"-1\"", "s=\"-0.5\"");
        assert!(ModelDescription::parse(&xml(OK_ROOT, &fractional)).is_err());
    }

    /// XML Schema collapses the blanks around an `xs:double` or `xs:int`, so `" 1 "` is 1 in a
    /// unit's exponent, the default experiment and a bound; a bound that is no number is
    /// refused rather than bounding nothing.
    #[test]
    fn numbers_may_have_blanks_around_them() {
        let body = r#"<UnitDefinitions><Unit name="m/s"><BaseUnit m=" 1" s="-1 "/></Unit></UnitDefinitions>
  <DefaultExperiment startTime=" 0" stopTime=" 2.5 " stepSize="0.5 "/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0" min=" -1" max="1 "/></ScalarVariable>
  </ModelVariables>"#;
        let md = ModelDescription::parse(&xml(OK_ROOT, body)).unwrap();
        assert_eq!(md.unit("m/s").unwrap().exponents, [0, 1, -1, 0, 0, 0, 0, 0]);
        let d = md.default_experiment.unwrap();
        assert_eq!(
            (d.start_time, d.stop_time, d.step_size),
            (Some(0.0), Some(2.5), Some(0.5))
        );
        let u = md.variable("u").unwrap();
        assert_eq!(
            (u.min.as_deref(), u.max.as_deref()),
            (Some("-1"), Some("1"))
        );
        let bad = body.replace("max=\"1 \"", "max=\"one\"");
        let err = ModelDescription::parse(&xml(OK_ROOT, &bad)).unwrap_err();
        assert!(
            err.to_string().contains("max=\"one\" is not valid"),
            "{err}"
        );
        for (bound, why) in [("true", "not a number"), ("1.5", "not an Integer")] {
            let integer = body.replace(
                "<Real start=\"0\" min=\" -1\" max=\"1 \"/>",
                &format!("<Integer start=\"0\" min=\"{bound}\"/>"),
            );
            let err = ModelDescription::parse(&xml(OK_ROOT, &integer)).unwrap_err();
            assert!(err.to_string().contains("is not valid"), "{why}: {err}");
        }
        let bad = body.replace("stopTime=\" 2.5 \"", "stopTime=\"later\"");
        let err = ModelDescription::parse(&xml(OK_ROOT, &bad)).unwrap_err();
        assert!(
            err.to_string()
                .contains("<DefaultExperiment> stopTime=\"later\" is not a number"),
            "{err}"
        );
    }
}
