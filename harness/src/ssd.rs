//! Reading an SSP archive (SSP 1.0) for `ghv info`: its `SystemStructure.ssd` (the system,
//! its components and their sources, connections, inline parameter values and default
//! experiment) and the model description of each FMU it holds. Element and attribute names
//! are matched without their namespace prefix, as the SSP schemas qualify every element.

use crate::fmu::{self, FmuError};
use crate::model_description::ModelDescription;
use serde::Deserialize;
use std::io::Read;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum SsdError {
    #[error("cannot read {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{} is not a readable SSP (zip) archive: {source}", path.display())]
    Zip {
        path: PathBuf,
        source: zip::result::ZipError,
    },
    #[error("{}/SystemStructure.ssd is malformed: {reason}", path.display())]
    Malformed { path: PathBuf, reason: String },
}

/// One component (an FMU, for the systems this reads) and what its archive entry says.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    pub name: String,
    /// The `source` URI, relative to the archive's root for an FMU it holds.
    pub source: String,
    /// The connectors: name, kind and the unit of a Real one.
    pub connectors: Vec<(String, String, Option<String>)>,
    /// The model description of the FMU at `source` in the archive, or why there is none.
    pub model: Result<ModelDescription, String>,
}

/// A connection; an absent element is the system itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub start: (Option<String>, String),
    pub end: (Option<String>, String),
}

/// An inline parameter value bound to a component or the system: (element, name, type, value,
/// unit).
pub type Parameter = (Option<String>, String, &'static str, String, Option<String>);

/// What an SSP archive describes.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructure {
    pub name: String,
    pub version: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    pub system: String,
    pub components: Vec<Component>,
    /// Names of nested systems (not described further).
    pub subsystems: Vec<String>,
    pub connections: Vec<Connection>,
    pub parameters: Vec<Parameter>,
    /// Parameter bindings whose values are in another file (`source`), by element.
    pub parameter_files: Vec<(Option<String>, String)>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// The communication step as tools' annotations give it (SSP 1.0 has no field for it):
    /// (which annotation, the step in seconds as written), or why the annotations cannot be
    /// read.
    pub steps: Result<Vec<(&'static str, String)>, String>,
}

/// Reads the SSP archive at `path`.
pub fn read(path: &Path) -> Result<SystemStructure, SsdError> {
    let file = std::fs::File::open(path).map_err(|source| SsdError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut archive = zip::ZipArchive::new(file).map_err(|source| SsdError::Zip {
        path: path.to_path_buf(),
        source,
    })?;
    let mut xml = String::new();
    archive
        .by_name("SystemStructure.ssd")
        .map_err(|_| SsdError::Io {
            path: path.join("SystemStructure.ssd"),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "not in the archive"),
        })?
        .read_to_string(&mut xml)
        .map_err(|source| SsdError::Io {
            path: path.join("SystemStructure.ssd"),
            source,
        })?;
    let malformed = |reason: String| SsdError::Malformed {
        path: path.to_path_buf(),
        reason,
    };
    let raw: RawSsd = quick_xml::de::from_str(&xml).map_err(|e| malformed(e.to_string()))?;
    let required = |value: Option<String>, what: &str| {
        value.ok_or_else(|| malformed(format!("{what} is missing")))
    };
    let system = raw.system;
    let elements = system.elements.unwrap_or_default();
    let mut parameters = Vec::new();
    let mut parameter_files = Vec::new();
    let mut bindings = |element: Option<&str>, b: Option<RawBindings>| {
        for binding in b.map(|b| b.bindings).unwrap_or_default() {
            if let Some(source) = binding.source.filter(|s| !s.is_empty()) {
                parameter_files.push((element.map(str::to_string), source));
            }
            let sets = binding.values.map(|v| v.sets).unwrap_or_default();
            for p in sets.into_iter().flat_map(|s| s.parameters.parameters) {
                let (ty, typed) = p.typed();
                let value = typed.and_then(|t| t.value.clone()).unwrap_or_default();
                let unit = typed.and_then(|t| t.unit.clone());
                parameters.push((element.map(str::to_string), p.name, ty, value, unit));
            }
        }
    };
    bindings(None, system.bindings);
    let mut components = Vec::new();
    for c in elements.components {
        let name = required(c.name, "a Component's name")?;
        let source = required(c.source, &format!("Component {name}'s source"))?;
        bindings(Some(&name), c.bindings);
        let connectors = c
            .connectors
            .map(|c| c.connectors)
            .unwrap_or_default()
            .into_iter()
            .map(|k| {
                let unit = k.real.and_then(|r| r.unit);
                (k.name.unwrap_or_default(), k.kind.unwrap_or_default(), unit)
            })
            .collect();
        let model = embedded_description(&mut archive, &source);
        components.push(Component {
            name,
            source,
            connectors,
            model,
        });
    }
    let connections = system
        .connections
        .map(|c| c.connections)
        .unwrap_or_default()
        .into_iter()
        .map(|c| {
            // An empty element is the system itself, as an absent one.
            let end = |element: Option<String>, connector, what| {
                Ok((
                    element.filter(|e| !e.is_empty()),
                    required(connector, what)?,
                ))
            };
            Ok(Connection {
                start: end(
                    c.start_element,
                    c.start_connector,
                    "a Connection's startConnector",
                )?,
                end: end(
                    c.end_element,
                    c.end_connector,
                    "a Connection's endConnector",
                )?,
            })
        })
        .collect::<Result<_, SsdError>>()?;
    let experiment = raw.default_experiment.unwrap_or_default();
    Ok(SystemStructure {
        name: required(raw.name, "the SystemStructureDescription's name")?,
        version: required(raw.version, "the SystemStructureDescription's version")?,
        description: raw.description,
        generation_tool: raw.generation_tool,
        system: required(system.name, "the System's name")?,
        components,
        subsystems: elements
            .systems
            .into_iter()
            .map(|s| s.name.unwrap_or_default())
            .collect(),
        connections,
        parameters,
        parameter_files,
        start_time: experiment.start_time,
        stop_time: experiment.stop_time,
        steps: steps(&xml),
    })
}

/// The steps OMSimulator's annotation of the system and libcosim's of the default experiment
/// give, every one found, in the order written. A pass of its own over the SSD: another
/// tool's annotation may hold anything, and must not make the system unreadable.
fn steps(xml: &str) -> Result<Vec<(&'static str, String)>, String> {
    let raw: RawAnnotatedSsd = quick_xml::de::from_str(xml).map_err(|e| e.to_string())?;
    let of_type = |a: Option<RawAnnotated>, kind: &'static str| {
        a.and_then(|a| a.annotations)
            .map(|a| a.annotations)
            .unwrap_or_default()
            .into_iter()
            .filter(move |a| a.kind.as_deref() == Some(kind))
    };
    let oms = of_type(raw.system, crate::ssp::OMS_ANNOTATION)
        .flat_map(|a| a.oms)
        .flat_map(|o| o.information)
        .flat_map(|i| i.masters)
        .filter_map(|m| m.step_size)
        .map(|step| ("OMSimulator's oms:FixedStepMaster", step));
    let osp = of_type(raw.experiment, crate::ssp::OSP_ANNOTATION)
        .flat_map(|a| a.osp)
        .flat_map(|o| o.fixed_steps)
        .filter_map(|f| f.base_step_size)
        .map(|step| ("libcosim's osp:FixedStepAlgorithm", step));
    Ok(oms.chain(osp).collect())
}

/// The model description of the FMU the archive holds at `source`, or why it has none.
fn embedded_description(
    archive: &mut zip::ZipArchive<std::fs::File>,
    source: &str,
) -> Result<ModelDescription, String> {
    let mut bytes = Vec::new();
    archive
        .by_name(source)
        .map_err(|_| "not in the archive".to_string())?
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    let path = Path::new(source);
    let mut fmu = zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(|source| {
        let path = path.to_path_buf();
        FmuError::Zip { path, source }.to_string()
    })?;
    fmu::description_in(&mut fmu, path).map_err(|e| e.to_string())
}

// Raw serde mirror, every field optional so that a missing one is a message naming it.

#[derive(Deserialize)]
struct RawSsd {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "@version")]
    version: Option<String>,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@generationTool")]
    generation_tool: Option<String>,
    #[serde(rename = "System")]
    system: RawSystem,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<RawExperiment>,
}

#[derive(Deserialize)]
struct RawSystem {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "ParameterBindings")]
    bindings: Option<RawBindings>,
    #[serde(rename = "Elements")]
    elements: Option<RawElements>,
    #[serde(rename = "Connections")]
    connections: Option<RawConnections>,
}

#[derive(Deserialize, Default)]
struct RawElements {
    #[serde(rename = "Component", default)]
    components: Vec<RawComponent>,
    #[serde(rename = "System", default)]
    systems: Vec<RawNamed>,
}

#[derive(Deserialize)]
struct RawNamed {
    #[serde(rename = "@name")]
    name: Option<String>,
}

#[derive(Deserialize)]
struct RawComponent {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "@source")]
    source: Option<String>,
    #[serde(rename = "Connectors")]
    connectors: Option<RawConnectors>,
    #[serde(rename = "ParameterBindings")]
    bindings: Option<RawBindings>,
}

#[derive(Deserialize)]
struct RawConnectors {
    #[serde(rename = "Connector", default)]
    connectors: Vec<RawConnector>,
}

#[derive(Deserialize)]
struct RawConnector {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "@kind")]
    kind: Option<String>,
    #[serde(rename = "Real")]
    real: Option<RawTyped>,
}

#[derive(Deserialize)]
struct RawConnections {
    #[serde(rename = "Connection", default)]
    connections: Vec<RawConnection>,
}

#[derive(Deserialize)]
struct RawConnection {
    #[serde(rename = "@startElement")]
    start_element: Option<String>,
    #[serde(rename = "@startConnector")]
    start_connector: Option<String>,
    #[serde(rename = "@endElement")]
    end_element: Option<String>,
    #[serde(rename = "@endConnector")]
    end_connector: Option<String>,
}

#[derive(Deserialize)]
struct RawBindings {
    #[serde(rename = "ParameterBinding", default)]
    bindings: Vec<RawBinding>,
}

#[derive(Deserialize)]
struct RawBinding {
    #[serde(rename = "@source")]
    source: Option<String>,
    #[serde(rename = "ParameterValues")]
    values: Option<RawValues>,
}

#[derive(Deserialize)]
struct RawValues {
    #[serde(rename = "ParameterSet", default)]
    sets: Vec<RawSet>,
}

#[derive(Deserialize)]
struct RawSet {
    #[serde(rename = "Parameters")]
    parameters: RawParameters,
}

#[derive(Deserialize)]
struct RawParameters {
    #[serde(rename = "Parameter", default)]
    parameters: Vec<RawParameter>,
}

#[derive(Deserialize)]
struct RawParameter {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "Real")]
    real: Option<RawTyped>,
    #[serde(rename = "Integer")]
    integer: Option<RawTyped>,
    #[serde(rename = "Boolean")]
    boolean: Option<RawTyped>,
    #[serde(rename = "String")]
    string: Option<RawTyped>,
}

impl RawParameter {
    /// The value's type and element, of the first type given.
    fn typed(&self) -> (&'static str, Option<&RawTyped>) {
        [
            ("Real", &self.real),
            ("Integer", &self.integer),
            ("Boolean", &self.boolean),
            ("String", &self.string),
        ]
        .into_iter()
        .find_map(|(ty, t)| t.as_ref().map(|t| (ty, Some(t))))
        .unwrap_or(("-", None))
    }
}

#[derive(Deserialize)]
struct RawTyped {
    #[serde(rename = "@value")]
    value: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
}

#[derive(Deserialize, Default)]
struct RawExperiment {
    #[serde(rename = "@startTime")]
    start_time: Option<f64>,
    #[serde(rename = "@stopTime")]
    stop_time: Option<f64>,
}

// The annotations' pass: only the elements on the way to the two tools' steps, every level a
// list, since another tool may repeat any element in its own annotation.

#[derive(Deserialize)]
struct RawAnnotatedSsd {
    #[serde(rename = "System")]
    system: Option<RawAnnotated>,
    #[serde(rename = "DefaultExperiment")]
    experiment: Option<RawAnnotated>,
}

#[derive(Deserialize)]
struct RawAnnotated {
    #[serde(rename = "Annotations")]
    annotations: Option<RawAnnotations>,
}

#[derive(Deserialize)]
struct RawAnnotations {
    #[serde(rename = "Annotation", default)]
    annotations: Vec<RawAnnotation>,
}

/// A tool's annotation, with the parts that give a step in the two tools' schemas read.
#[derive(Deserialize)]
struct RawAnnotation {
    #[serde(rename = "@type")]
    kind: Option<String>,
    /// OMSimulator's `oms:Annotations`.
    #[serde(rename = "Annotations", default)]
    oms: Vec<RawOms>,
    /// libcosim's `osp:Algorithm`.
    #[serde(rename = "Algorithm", default)]
    osp: Vec<RawOsp>,
}

#[derive(Deserialize)]
struct RawOms {
    #[serde(rename = "SimulationInformation", default)]
    information: Vec<RawOmsInformation>,
}

#[derive(Deserialize)]
struct RawOmsInformation {
    #[serde(rename = "FixedStepMaster", default)]
    masters: Vec<RawOmsMaster>,
}

#[derive(Deserialize)]
struct RawOmsMaster {
    #[serde(rename = "@stepSize")]
    step_size: Option<String>,
}

#[derive(Deserialize)]
struct RawOsp {
    #[serde(rename = "FixedStepAlgorithm", default)]
    fixed_steps: Vec<RawOspFixedStep>,
}

#[derive(Deserialize)]
struct RawOspFixedStep {
    #[serde(rename = "@baseStepSize")]
    base_step_size: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{pack, ssp};

    fn zip_of(path: &Path, entries: &[(&str, &[u8])]) {
        let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        for (name, bytes) in entries {
            zip.start_file(*name, zip::write::SimpleFileOptions::default())
                .unwrap();
            std::io::Write::write_all(&mut zip, bytes).unwrap();
        }
        zip.finish().unwrap();
    }

    #[test]
    fn reads_back_what_ghv_pack_writes() {
        let dir = tempfile::tempdir().unwrap();
        let (plant, controller) = (
            pack::PLANT.description().unwrap(),
            pack::CONTROLLER.description().unwrap(),
        );
        // A real FMU archive for the plant, a broken one for the controller.
        let p = dir.path().join("p.fmu");
        zip_of(&p, &[("modelDescription.xml", pack::PLANT.xml.as_bytes())]);
        let c = dir.path().join("c.fmu");
        std::fs::write(&c, b"no zip").unwrap();
        let case = ssp::PaperCase::new(&plant, &controller).unwrap();
        let ssd = read(&case.write(dir.path(), &p, &c).unwrap().persist().unwrap()).unwrap();
        assert_eq!(
            (ssd.name.as_str(), ssd.version.as_str()),
            ("PaperCase", "1.0")
        );
        assert_eq!(ssd.system, "ClosedLoop");
        assert_eq!((ssd.start_time, ssd.stop_time), (Some(0.0), Some(400.0)));
        let names: Vec<_> = ssd.components.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["ElasticGHV", "AdaptivePIF"]);
        assert_eq!(ssd.components[0].model.as_ref().unwrap().guid, plant.guid);
        let broken = ssd.components[1].model.as_ref().unwrap_err();
        assert!(
            broken.starts_with("resources/AdaptivePIF.fmu is not a readable FMU (zip) archive"),
            "{broken}"
        );
        let q = ssd.components[0].connectors.iter().find(|k| k.0 == "q");
        assert_eq!(
            q,
            Some(&("q".into(), "output".into(), Some("rad/s".into())))
        );
        assert_eq!(ssd.connections.len(), crate::connect::CONNECTIONS.len());
        assert_eq!(
            ssd.connections[0],
            Connection {
                start: (Some("ElasticGHV".into()), "V".into()),
                end: (Some("AdaptivePIF".into()), "V".into()),
            }
        );
        let values: Vec<_> = ssd
            .parameters
            .iter()
            .map(|p| (p.1.as_str(), p.3.as_str()))
            .collect();
        assert_eq!(values, [("V_ref", "3326"), ("h_ref", "33660")]);
        assert_eq!(ssd.parameters[0].0.as_deref(), Some("AdaptivePIF"));
        assert!(ssd.parameter_files.is_empty() && ssd.subsystems.is_empty());
        assert_eq!(
            ssd.steps.unwrap(),
            [
                ("OMSimulator's oms:FixedStepMaster", "0.01".to_string()),
                ("libcosim's osp:FixedStepAlgorithm", "0.01".to_string())
            ]
        );
    }

    #[test]
    fn other_tools_annotations_leave_the_system_readable_and_every_step_is_found() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.ssp");
        // Another tool's annotations with the names the two tools' own use, repeated or holding
        // text; OMSimulator's and libcosim's beside them, libcosim's twice.
        let ssd = br#"<ssd:SystemStructureDescription xmlns:ssd="s" xmlns:ssc="c" name="n" version="1.0">
            <ssd:System name="r">
              <ssd:Annotations>
                <ssc:Annotation type="com.vendor"><v:Annotations>
                  <v:SimulationInformation a="1"/><v:SimulationInformation a="2"/>
                </v:Annotations></ssc:Annotation>
                <ssc:Annotation type="org.openmodelica"><oms:Annotations><oms:SimulationInformation>
                  <oms:FixedStepMaster description="oms-ma" stepSize="0.02"/>
                </oms:SimulationInformation></oms:Annotations></ssc:Annotation>
              </ssd:Annotations>
            </ssd:System>
            <ssd:DefaultExperiment stopTime="1"><ssd:Annotations>
              <ssc:Annotation type="com.vendor"><v:Algorithm>fast</v:Algorithm></ssc:Annotation>
              <ssc:Annotation type="com.opensimulationplatform"><osp:Algorithm>
                <osp:FixedStepAlgorithm baseStepSize="0.01"/><osp:FixedStepAlgorithm baseStepSize="0.005"/>
              </osp:Algorithm></ssc:Annotation>
            </ssd:Annotations></ssd:DefaultExperiment>
            </ssd:SystemStructureDescription>"#;
        zip_of(&path, &[("SystemStructure.ssd", ssd)]);
        let system = read(&path).unwrap();
        assert_eq!(system.stop_time, Some(1.0));
        let steps: Vec<_> = system.steps.unwrap().into_iter().map(|s| s.1).collect();
        assert_eq!(steps, ["0.02", "0.01", "0.005"]);
    }

    #[test]
    fn a_broken_archive_or_description_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.ssp");
        zip_of(&path, &[("resources/a.fmu", b"-")]);
        let err = read(&path).unwrap_err().to_string();
        let inside = path.join("SystemStructure.ssd");
        assert!(
            err.ends_with(&format!("{}: not in the archive", inside.display())),
            "{err}"
        );
        zip_of(
            &path,
            &[("SystemStructure.ssd", b"<ssd:SystemStructureDescription")],
        );
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("SystemStructure.ssd is malformed"), "{err}");
        let no_source = br#"<ssd:SystemStructureDescription xmlns:ssd="s" name="n" version="1.0">
            <ssd:System name="r"><ssd:Elements><ssd:Component name="A"/></ssd:Elements></ssd:System>
            </ssd:SystemStructureDescription>"#;
        zip_of(&path, &[("SystemStructure.ssd", no_source)]);
        let err = read(&path).unwrap_err().to_string();
        assert!(err.ends_with("Component A's source is missing"), "{err}");
        std::fs::write(&path, b"plain text").unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("not a readable SSP (zip) archive"), "{err}");
    }
}
