//! Reading `modelDescription.xml` (FMI 2.0 §2.2): tolerant of what the standard lets tools add
//! (vendor annotations, extra attributes such as `author`, unknown elements), strict about what
//! a master needs to drive a Co-Simulation slave: `fmiVersion="2.0"`, a `CoSimulation` element
//! with a `modelIdentifier`, a `guid`, and for every `ScalarVariable` a unique `name`, a
//! `valueReference` and a known `causality` and base type.

use serde::Deserialize;

/// Why a `modelDescription.xml` cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ModelDescriptionError {
    #[error("malformed modelDescription.xml: {0}")]
    Xml(String),
    #[error("modelDescription.xml has fmiVersion=\"{0}\", but only FMI 2.0 is supported")]
    WrongVersion(String),
    #[error("modelDescription.xml: <{element}> lacks the required attribute {attribute}")]
    MissingAttribute {
        element: String,
        attribute: &'static str,
    },
    #[error("modelDescription.xml has no <CoSimulation> element: not a Co-Simulation FMU")]
    NotCoSimulation,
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
    #[error("modelDescription.xml: <CoSimulation> {attribute}=\"{value}\" is not a boolean")]
    BadFlag {
        attribute: &'static str,
        value: String,
    },
}

/// FMI 2.0 base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
    /// The `unit` of a Real, and the variable's `description`, if given.
    pub unit: Option<String>,
    pub description: Option<String>,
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

/// A validated FMI 2.0 Co-Simulation model description.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub model_name: String,
    /// The optional `description`, `version` and `generationTool` of the model.
    pub description: Option<String>,
    pub version: Option<String>,
    pub generation_tool: Option<String>,
    pub guid: String,
    /// Also the shared library's stem: `binaries/linux64/<model_identifier>.so`.
    pub model_identifier: String,
    pub variables: Vec<ScalarVariable>,
    pub default_experiment: Option<DefaultExperiment>,
    /// `canHandleVariableCommunicationStepSize` (false when absent, as the standard has it):
    /// whether the slave takes steps of another size than the first.
    pub variable_step: bool,
}

impl ModelDescription {
    /// Parses and validates the text of a `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Self, ModelDescriptionError> {
        let raw: RawModelDescription =
            quick_xml::de::from_str(xml).map_err(|e| ModelDescriptionError::Xml(e.to_string()))?;
        raw.validate()
    }

    /// The variable called `name`, if declared.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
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
    #[serde(rename = "@version")]
    version: Option<String>,
    #[serde(rename = "@generationTool")]
    generation_tool: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<RawCoSimulation>,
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
    #[serde(rename = "@description")]
    description: Option<String>,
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

#[derive(Deserialize)]
struct RawTypeAttributes {
    #[serde(rename = "@start")]
    start: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
}

#[derive(Deserialize)]
struct RawDefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: Option<f64>,
    #[serde(rename = "@stopTime")]
    stop_time: Option<f64>,
    #[serde(rename = "@tolerance")]
    tolerance: Option<f64>,
    #[serde(rename = "@stepSize")]
    step_size: Option<f64>,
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
        let cs = self
            .co_simulation
            .ok_or(ModelDescriptionError::NotCoSimulation)?;
        let model_identifier = required(cs.model_identifier, "CoSimulation", "modelIdentifier")?;
        let variable_step = match cs.variable_step.as_deref().map(str::trim) {
            None | Some("false" | "0") => false,
            Some("true" | "1") => true,
            Some(other) => {
                return Err(ModelDescriptionError::BadFlag {
                    attribute: "canHandleVariableCommunicationStepSize",
                    value: other.to_string(),
                })
            }
        };
        let raw_vars = self
            .model_variables
            .map(|m| m.variables)
            .unwrap_or_default();
        let mut variables: Vec<ScalarVariable> = Vec::with_capacity(raw_vars.len());
        for raw in raw_vars {
            let v = raw.validate()?;
            if variables.iter().any(|w| w.name == v.name) {
                return Err(ModelDescriptionError::DuplicateName(v.name));
            }
            variables.push(v);
        }
        Ok(ModelDescription {
            model_name,
            description: self.description,
            version: self.version,
            generation_tool: self.generation_tool,
            guid,
            model_identifier,
            variables,
            default_experiment: self.default_experiment.map(|d| DefaultExperiment {
                start_time: d.start_time,
                stop_time: d.stop_time,
                tolerance: d.tolerance,
                step_size: d.step_size,
            }),
            variable_step,
        })
    }
}

impl RawScalarVariable {
    fn validate(self) -> Result<ScalarVariable, ModelDescriptionError> {
        let name = required(self.name, "ScalarVariable", "name")?;
        let element = format!("ScalarVariable name=\"{name}\"");
        let vr_text = required(self.value_reference, &element, "valueReference")?;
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
        let (ty, attrs) = [
            (VarType::Real, self.real),
            (VarType::Integer, self.integer),
            (VarType::Boolean, self.boolean),
            (VarType::String, self.string),
            (VarType::Enumeration, self.enumeration),
        ]
        .into_iter()
        .find_map(|(ty, attrs)| attrs.map(|a| (ty, a)))
        .ok_or_else(|| ModelDescriptionError::MissingType(name.clone()))?;
        Ok(ScalarVariable {
            name,
            value_reference,
            causality,
            ty,
            start: attrs.start,
            unit: attrs.unit,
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
    }

    #[test]
    fn rejects_model_exchange_only_and_broken_xml() {
        let text = xml(OK_ROOT, OK_VARS).replace(
            "<CoSimulation modelIdentifier=\"Lag\" canHandleVariableCommunicationStepSize=\"true\"/>",
            "<ModelExchange modelIdentifier=\"Lag\"/>",
        );
        assert!(matches!(
            ModelDescription::parse(&text).unwrap_err(),
            ModelDescriptionError::NotCoSimulation
        ));
        assert!(matches!(
            ModelDescription::parse("<fmiModelDescription fmiVersion=\"2.0\"").unwrap_err(),
            ModelDescriptionError::Xml(_)
        ));
    }
}
