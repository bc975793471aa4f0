//! `PaperCase.ssp`: the paper's closed loop as one SSP 1.0 archive (System Structure and
//! Parameterization, a Modelica Association standard beside FMI), for tools that load a system
//! of FMUs from a file instead of a script: both FMUs in `resources/`, and in
//! `SystemStructure.ssd` their inputs and outputs as connectors, the connections of
//! [`CONNECTIONS`], the paper's commands bound to the controller's `V_ref`, `h_ref`, the stop
//! time, and the step in the annotations OMSimulator and libcosim read. Everything in it comes
//! from the two model descriptions and those tables.

use crate::connect::{Side, CONNECTIONS, TRIM_RENAMED};
use crate::model_description::{
    Causality, ModelDescription, ScalarVariable, UnitDefinition, VarType, BASE_UNITS,
};
use crate::paper;
use crate::staged::Staged;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The archive `ghv pack` writes beside the two FMUs.
pub const FILE: &str = "PaperCase.ssp";

const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// OMSimulator's annotations: SSP 1.0 has no field for the communication step, and
/// OMSimulator reads it from its own (other tools skip annotations they do not know).
const OMS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";
/// The Open Simulation Platform's annotations, which its libcosim reads the step from.
const OSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";
/// The `type` of an `ssc:Annotation` holding OMSimulator's elements, as it writes them.
pub const OMS_ANNOTATION: &str = "org.openmodelica";
/// The `type` of an `ssc:Annotation` holding the OSP elements, as libcosim reads them.
pub const OSP_ANNOTATION: &str = "com.opensimulationplatform";

#[derive(Debug, thiserror::Error)]
pub enum SspError {
    #[error("{model} declares no start value for {name}, from which the paper's command is set")]
    NoStart { model: String, name: String },
    #[error("{model}'s {name} has the unit {unit}, which its UnitDefinitions do not define")]
    UndefinedUnit {
        model: String,
        name: String,
        unit: String,
    },
    #[error("{model} has no Real input {name}, to which the SSD binds the paper's command")]
    NoCommand { model: String, name: String },
    #[error(
        "the controller's {controller} starts at {controller_value}, the plant's {plant} at \
         {plant_value}: the SSD flies both FMUs at their defaults, so the controller's trim \
         point must be the plant's (README, \"Using the FMUs in another master\")"
    )]
    TrimMismatch {
        plant: &'static str,
        plant_value: f64,
        controller: &'static str,
        controller_value: f64,
    },
    #[error("both FMUs define the unit {0}, differently")]
    UnitClash(String),
    #[error("{model}'s {name} is of type {ty:?}, which this SSD writer does not describe")]
    Unsupported {
        model: String,
        name: String,
        ty: VarType,
    },
    #[error("cannot read {}: {source}", path.display())]
    Read { path: PathBuf, source: io::Error },
    #[error("cannot write {}: {source}", path.display())]
    Write { path: PathBuf, source: io::Error },
    #[error("cannot write {}: {source}", path.display())]
    Zip {
        path: PathBuf,
        source: zip::result::ZipError,
    },
}

/// The closed loop of the paper's case: the plant and controller and the commands it flies
/// (made by [`PaperCase::new`] only, which checks them).
pub struct PaperCase<'a> {
    plant: &'a ModelDescription,
    controller: &'a ModelDescription,
    /// `V_ref` = the plant's `V0` + [`paper::DV_MPS`], m/s.
    v_ref_mps: f64,
    /// `h_ref` = the plant's `h0` + [`paper::DH_M`], m.
    h_ref_m: f64,
}

/// The start value of `md`'s `name`, if it declares a finite one.
fn start(md: &ModelDescription, name: &str) -> Option<f64> {
    md.variable(name)
        .and_then(|v| v.start.as_deref())
        .and_then(|s| s.trim().parse::<f64>().ok())
        .filter(|x| x.is_finite())
}

impl<'a> PaperCase<'a> {
    /// The case from the plant's default flight condition (its `V0`, `h0` start values),
    /// refused unless the controller's default trim point is that condition's (every pair of
    /// [`TRIM_RENAMED`] whose both sides declare a start value) and it has the command inputs.
    pub fn new(
        plant: &'a ModelDescription,
        controller: &'a ModelDescription,
    ) -> Result<Self, SspError> {
        let condition = |name: &str| {
            start(plant, name).ok_or_else(|| SspError::NoStart {
                model: plant.model_identifier.clone(),
                name: name.to_string(),
            })
        };
        let case = PaperCase {
            plant,
            controller,
            v_ref_mps: condition("V0")? + paper::DV_MPS,
            h_ref_m: condition("h0")? + paper::DH_M,
        };
        for (p, c) in TRIM_RENAMED {
            if let (Some(plant_value), Some(controller_value)) =
                (start(plant, p), start(controller, c))
            {
                if plant_value != controller_value {
                    return Err(SspError::TrimMismatch {
                        plant: p,
                        plant_value,
                        controller: c,
                        controller_value,
                    });
                }
            }
        }
        for (name, _) in case.commands() {
            let real_input = controller
                .variable(name)
                .is_some_and(|v| v.causality == Causality::Input && v.ty == VarType::Real);
            if !real_input {
                return Err(SspError::NoCommand {
                    model: controller.model_identifier.clone(),
                    name: name.to_string(),
                });
            }
        }
        Ok(case)
    }

    /// The controller inputs the SSD binds, and their values.
    fn commands(&self) -> [(&'static str, f64); 2] {
        [("V_ref", self.v_ref_mps), ("h_ref", self.h_ref_m)]
    }

    /// The components in the order of [`Side`]: plant, then controller.
    fn components(&self) -> [(&'a ModelDescription, Side); 2] {
        [
            (self.plant, Side::Plant),
            (self.controller, Side::Controller),
        ]
    }

    /// Every unit a connector uses, once, from the FMU that defines it.
    fn units(&self) -> Result<Vec<&'a UnitDefinition>, SspError> {
        let mut units = Vec::new();
        for (md, side) in self.components() {
            add_units(&mut units, md, connectors(md, side))?;
        }
        Ok(units)
    }

    /// The units of the commands, which their parameter set must define itself (SSV §6.3.1).
    fn command_units(&self) -> Result<Vec<&'a UnitDefinition>, SspError> {
        let mut units = Vec::new();
        let md = self.controller;
        let commands = self.commands().map(|(name, _)| md.variable(name));
        add_units(&mut units, md, commands.into_iter().flatten())?;
        Ok(units)
    }

    /// The text of `SystemStructure.ssd`.
    pub fn system_structure(&self) -> Result<String, SspError> {
        for (md, side) in self.components() {
            if let Some(v) = connectors(md, side)
                .find(|v| !matches!(v.ty, VarType::Real | VarType::Integer | VarType::Boolean))
            {
                return Err(SspError::Unsupported {
                    model: md.model_identifier.clone(),
                    name: v.name.clone(),
                    ty: v.ty,
                });
            }
        }
        let units = [self.units()?, self.command_units()?];
        let mut x = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
        self.write_ssd(&mut x, &units)
            .expect("writing XML into memory does not fail");
        Ok(String::from_utf8(x.0.into_inner()).expect("the XML written is UTF-8") + "\n")
    }

    /// `units`: the connectors', then the commands'.
    fn write_ssd(&self, x: &mut Xml, units: &[Vec<&UnitDefinition>; 2]) -> io::Result<()> {
        let [units, command_units] = units;
        x.0.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
        let tool = format!("ghv {}", env!("CARGO_PKG_VERSION"));
        let description = format!(
            "Yan's adaptive pole assignment (M1) flying the elastic hypersonic vehicle \
             +{} m/s, +{} m from its trim (V_ref = {} m/s, h_ref = {} m); communication step \
             {} s",
            paper::DV_MPS,
            paper::DH_M,
            self.v_ref_mps,
            self.h_ref_m,
            paper::STEP_S
        );
        let root = "ssd:SystemStructureDescription";
        x.open(
            root,
            &[
                ("xmlns:ssd", SSD),
                ("xmlns:ssc", SSC),
                ("xmlns:ssv", SSV),
                ("xmlns:oms", OMS),
                ("xmlns:osp", OSP),
                ("version", "1.0"),
                ("name", "PaperCase"),
                ("generationTool", &tool),
                ("description", &description),
            ],
        )?;
        x.open("ssd:System", &[("name", "ClosedLoop")])?;
        x.open("ssd:Elements", &[])?;
        for (md, side) in self.components() {
            let source = format!("resources/{}.fmu", md.model_identifier);
            x.open(
                "ssd:Component",
                &[
                    ("name", &md.model_identifier),
                    ("type", "application/x-fmu-sharedlibrary"),
                    ("source", &source),
                    ("implementation", "CoSimulation"),
                ],
            )?;
            x.open("ssd:Connectors", &[])?;
            for v in connectors(md, side) {
                write_connector(x, v)?;
            }
            x.close("ssd:Connectors")?;
            if side == Side::Controller {
                self.write_commands(x, command_units)?;
            }
            x.close("ssd:Component")?;
        }
        x.close("ssd:Elements")?;
        x.open("ssd:Connections", &[])?;
        for (side, output, input) in CONNECTIONS {
            let (from, to) = match side {
                Side::Plant => (self.plant, self.controller),
                Side::Controller => (self.controller, self.plant),
            };
            x.empty(
                "ssd:Connection",
                &[
                    ("startElement", &from.model_identifier),
                    ("startConnector", output),
                    ("endElement", &to.model_identifier),
                    ("endConnector", input),
                ],
            )?;
        }
        x.close("ssd:Connections")?;
        // OMSimulator's fixed-step master at the paper's communication step, as its SSP
        // importer reads it: its `description` names the master, and a tolerance left out
        // would be read as 0 (these FMUs, fixed-step inside, ignore it).
        x.open("ssd:Annotations", &[])?;
        x.open("ssc:Annotation", &[("type", OMS_ANNOTATION)])?;
        x.open("oms:Annotations", &[])?;
        x.open("oms:SimulationInformation", &[])?;
        let step = paper::STEP_S.to_string();
        x.empty(
            "oms:FixedStepMaster",
            &[
                ("description", "oms-ma"),
                ("stepSize", &step),
                ("relativeTolerance", "1e-4"),
            ],
        )?;
        for name in [
            "oms:SimulationInformation",
            "oms:Annotations",
            "ssc:Annotation",
            "ssd:Annotations",
            "ssd:System",
        ] {
            x.close(name)?;
        }
        write_units(x, "ssd:Units", units)?;
        let stop = paper::T_END_S.to_string();
        x.open(
            "ssd:DefaultExperiment",
            &[("startTime", "0"), ("stopTime", &stop)],
        )?;
        // libcosim's fixed-step algorithm at the paper's step, where its SSP importer looks
        // for it; without one it has no step to run with.
        x.open("ssd:Annotations", &[])?;
        x.open("ssc:Annotation", &[("type", OSP_ANNOTATION)])?;
        x.open("osp:Algorithm", &[])?;
        x.empty("osp:FixedStepAlgorithm", &[("baseStepSize", &step)])?;
        for name in [
            "osp:Algorithm",
            "ssc:Annotation",
            "ssd:Annotations",
            "ssd:DefaultExperiment",
        ] {
            x.close(name)?;
        }
        x.close(root)
    }

    /// The paper's commands, inline in the controller's parameter binding, with the units
    /// they name. SSP applies a binding before the FMU's initialisation, where FMI 2.0 lets
    /// a master set variables with an `initial` attribute, which inputs have not: binding an
    /// input is a convention (OMSimulator and FMPy set it then, and these FMUs take it).
    fn write_commands(&self, x: &mut Xml, units: &[&UnitDefinition]) -> io::Result<()> {
        x.open("ssd:ParameterBindings", &[])?;
        x.open("ssd:ParameterBinding", &[])?;
        x.open("ssd:ParameterValues", &[])?;
        x.open(
            "ssv:ParameterSet",
            &[("version", "1.0"), ("name", "PaperCommands")],
        )?;
        x.open("ssv:Parameters", &[])?;
        for (name, value) in self.commands() {
            let value = value.to_string();
            let mut real = vec![("value", value.as_str())];
            if let Some(unit) = self
                .controller
                .variable(name)
                .and_then(|v| v.unit.as_deref())
            {
                real.push(("unit", unit));
            }
            x.open("ssv:Parameter", &[("name", name)])?;
            x.empty("ssv:Real", &real)?;
            x.close("ssv:Parameter")?;
        }
        x.close("ssv:Parameters")?;
        write_units(x, "ssv:Units", units)?;
        for name in [
            "ssv:ParameterSet",
            "ssd:ParameterValues",
            "ssd:ParameterBinding",
            "ssd:ParameterBindings",
        ] {
            x.close(name)?;
        }
        Ok(())
    }

    /// Stages `<dir>/PaperCase.ssp` holding the FMU archives `plant_fmu` and `controller_fmu`
    /// (those of this case's model descriptions).
    pub fn write(
        &self,
        dir: &Path,
        plant_fmu: &Path,
        controller_fmu: &Path,
    ) -> Result<Staged, SspError> {
        let ssd = self.system_structure()?;
        let path = dir.join(FILE);
        let write_err = |source| SspError::Write {
            path: path.clone(),
            source,
        };
        let zip_err = |source| SspError::Zip {
            path: path.clone(),
            source,
        };
        let mut fmus = Vec::new();
        for (md, fmu) in [(self.plant, plant_fmu), (self.controller, controller_fmu)] {
            let bytes = std::fs::read(fmu).map_err(|source| SspError::Read {
                path: fmu.to_path_buf(),
                source,
            })?;
            fmus.push((format!("resources/{}.fmu", md.model_identifier), bytes));
        }
        let mut staged = Staged::create(path.clone()).map_err(write_err)?;
        // In memory, then written at once, as `pack` writes an FMU (a writer on a file that
        // fails would also print its own complaint when dropped).
        let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let deflated = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        // An FMU is a zip archive already: stored as it is, it can be read without inflating.
        let stored = deflated.compression_method(zip::CompressionMethod::Stored);
        zip.start_file("SystemStructure.ssd", deflated)
            .map_err(zip_err)?;
        zip.write_all(ssd.as_bytes()).map_err(write_err)?;
        for (name, bytes) in fmus {
            zip.start_file(name, stored).map_err(zip_err)?;
            zip.write_all(&bytes).map_err(write_err)?;
        }
        let bytes = zip.finish().map_err(zip_err)?.into_inner();
        staged.file().write_all(&bytes).map_err(write_err)?;
        Ok(staged)
    }
}

/// Adds the definitions of the units of `variables` of `md` to `units`, once each.
fn add_units<'m>(
    units: &mut Vec<&'m UnitDefinition>,
    md: &'m ModelDescription,
    variables: impl Iterator<Item = &'m ScalarVariable>,
) -> Result<(), SspError> {
    for v in variables {
        let Some(name) = &v.unit else { continue };
        let unit = md.unit(name).ok_or_else(|| SspError::UndefinedUnit {
            model: md.model_identifier.clone(),
            name: v.name.clone(),
            unit: name.clone(),
        })?;
        match units.iter().find(|u| u.name == *name) {
            None => units.push(unit),
            Some(known) if *known == unit => {}
            Some(_) => return Err(SspError::UnitClash(name.clone())),
        }
    }
    Ok(())
}

/// The variables the SSD component of `side` shows as connectors: every output, and the
/// inputs a connection drives. The other inputs (`V_ref`, `h_ref`) are set by the parameter
/// binding alone: FMPy 0.3's `get_connections` pairs an unconnected input connector with the
/// source of the connection it looked at last.
fn connectors(md: &ModelDescription, side: Side) -> impl Iterator<Item = &ScalarVariable> {
    md.variables.iter().filter(move |v| match v.causality {
        Causality::Output => true,
        Causality::Input => CONNECTIONS
            .iter()
            .any(|(from, _, input)| *from != side && *input == v.name),
        _ => false,
    })
}

fn write_connector(x: &mut Xml, v: &ScalarVariable) -> io::Result<()> {
    let kind = match v.causality {
        Causality::Input => "input",
        _ => "output",
    };
    let mut attrs = vec![("name", v.name.as_str()), ("kind", kind)];
    if let Some(d) = &v.description {
        attrs.push(("description", d));
    }
    x.open("ssd:Connector", &attrs)?;
    match (v.ty, &v.unit) {
        (VarType::Integer, _) => x.empty("ssc:Integer", &[])?,
        (VarType::Boolean, _) => x.empty("ssc:Boolean", &[])?,
        (_, Some(unit)) => x.empty("ssc:Real", &[("unit", unit)])?,
        (_, None) => x.empty("ssc:Real", &[])?,
    }
    x.close("ssd:Connector")
}

/// `<element>` (`ssd:Units` or `ssv:Units`) holding `units`, unless there are none.
fn write_units(x: &mut Xml, element: &str, units: &[&UnitDefinition]) -> io::Result<()> {
    if units.is_empty() {
        return Ok(());
    }
    x.open(element, &[])?;
    for u in units {
        write_unit(x, u)?;
    }
    x.close(element)
}

fn write_unit(x: &mut Xml, u: &UnitDefinition) -> io::Result<()> {
    let exponents: Vec<(&str, String)> = BASE_UNITS
        .iter()
        .zip(u.exponents)
        .filter(|(_, e)| *e != 0)
        .map(|(b, e)| (*b, e.to_string()))
        .collect();
    let (factor, offset) = (u.factor.to_string(), u.offset.to_string());
    let mut attrs: Vec<(&str, &str)> = exponents.iter().map(|(b, e)| (*b, e.as_str())).collect();
    if u.factor != 1.0 {
        attrs.push(("factor", &factor));
    }
    if u.offset != 0.0 {
        attrs.push(("offset", &offset));
    }
    x.open("ssc:Unit", &[("name", &u.name)])?;
    x.empty("ssc:BaseUnit", &attrs)?;
    x.close("ssc:Unit")
}

/// Elements by name and attributes (escaped by quick-xml), indented.
struct Xml(Writer<Vec<u8>>);

impl Xml {
    fn open(&mut self, name: &str, attrs: &[(&str, &str)]) -> io::Result<()> {
        let start = BytesStart::new(name).with_attributes(attrs.iter().copied());
        self.0.write_event(Event::Start(start))
    }

    fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) -> io::Result<()> {
        let start = BytesStart::new(name).with_attributes(attrs.iter().copied());
        self.0.write_event(Event::Empty(start))
    }

    fn close(&mut self, name: &str) -> io::Result<()> {
        self.0.write_event(Event::End(BytesEnd::new(name)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pack;
    use std::collections::BTreeMap;

    /// Every element of `xml` as (path of element names from the root, attributes).
    fn elements(xml: &str) -> Vec<(String, BTreeMap<String, String>)> {
        let mut reader = quick_xml::Reader::from_str(xml);
        let (mut path, mut found) = (Vec::<String>::new(), Vec::new());
        let attrs = |e: &BytesStart| {
            e.attributes()
                .map(|a| {
                    let a = a.unwrap();
                    let key = String::from_utf8(a.key.as_ref().to_vec()).unwrap();
                    (key, a.unescape_value().unwrap().into_owned())
                })
                .collect::<BTreeMap<_, _>>()
        };
        loop {
            match reader.read_event().unwrap() {
                Event::Start(e) => {
                    path.push(String::from_utf8(e.name().as_ref().to_vec()).unwrap());
                    found.push((path.join("/"), attrs(&e)));
                }
                Event::Empty(e) => {
                    let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                    found.push((format!("{}/{name}", path.join("/")), attrs(&e)));
                }
                Event::End(_) => {
                    path.pop();
                }
                Event::Eof => return found,
                _ => {}
            }
        }
    }

    fn ours() -> (ModelDescription, ModelDescription) {
        (
            pack::PLANT.description().unwrap(),
            pack::CONTROLLER.description().unwrap(),
        )
    }

    fn with<'e>(
        found: &'e [(String, BTreeMap<String, String>)],
        path: &str,
    ) -> Vec<&'e BTreeMap<String, String>> {
        found
            .iter()
            .filter(|(p, _)| p == path)
            .map(|(_, a)| a)
            .collect()
    }

    /// [`elements`] of the SSD of this build's two FMUs.
    fn our_elements() -> Vec<(String, BTreeMap<String, String>)> {
        let (plant, controller) = ours();
        let case = PaperCase::new(&plant, &controller).unwrap();
        elements(&case.system_structure().unwrap())
    }

    const SYSTEM: &str = "ssd:SystemStructureDescription/ssd:System";

    #[test]
    fn the_system_wires_the_connections_between_the_two_components() {
        let found = our_elements();
        let components = with(&found, &format!("{SYSTEM}/ssd:Elements/ssd:Component"));
        let names: Vec<_> = components.iter().map(|c| c["name"].as_str()).collect();
        assert_eq!(names, ["ElasticGHV", "AdaptivePIF"]);
        assert_eq!(components[1]["source"], "resources/AdaptivePIF.fmu");
        let links: Vec<_> = with(&found, &format!("{SYSTEM}/ssd:Connections/ssd:Connection"))
            .iter()
            .map(|c| {
                [
                    "startElement",
                    "startConnector",
                    "endElement",
                    "endConnector",
                ]
                .map(|k| c[k].clone())
            })
            .collect();
        assert_eq!(links.len(), CONNECTIONS.len());
        assert!(links.contains(&["ElasticGHV", "alpha", "AdaptivePIF", "alpha"].map(String::from)));
        assert!(links
            .contains(&["AdaptivePIF", "elevon_cmd", "ElasticGHV", "elevon"].map(String::from)));
        let experiment = with(
            &found,
            "ssd:SystemStructureDescription/ssd:DefaultExperiment",
        );
        assert_eq!(experiment[0]["stopTime"], "400");
    }

    #[test]
    fn connectors_are_outputs_and_driven_inputs_with_their_units_defined() {
        let (plant, controller) = ours();
        let found = our_elements();
        let connector = format!("{SYSTEM}/ssd:Elements/ssd:Component/ssd:Connectors/ssd:Connector");
        let names: Vec<_> = with(&found, &connector)
            .iter()
            .map(|c| c["name"].clone())
            .collect();
        let outputs = plant.with_causality(Causality::Output).count()
            + controller.with_causality(Causality::Output).count();
        assert_eq!(names.len(), outputs + CONNECTIONS.len());
        for absent in ["V_ref", "h_ref"] {
            assert!(!names.iter().any(|n| n == absent), "{absent}");
        }
        let units: Vec<_> = with(&found, "ssd:SystemStructureDescription/ssd:Units/ssc:Unit")
            .iter()
            .map(|u| u["name"].clone())
            .collect();
        let used: Vec<_> = with(&found, &format!("{connector}/ssc:Real"))
            .iter()
            .filter_map(|r| r.get("unit").cloned())
            .collect();
        assert!(used.iter().any(|u| u == "rad/s"));
        for u in &used {
            assert!(units.contains(u), "{u} used but not defined");
        }
        for u in &units {
            assert!(used.contains(u), "{u} defined but not used");
        }
        let bases = with(
            &found,
            "ssd:SystemStructureDescription/ssd:Units/ssc:Unit/ssc:BaseUnit",
        );
        let newton_metre = bases[units.iter().position(|u| u == "N*m").unwrap()];
        let want: BTreeMap<String, String> = [("kg", "1"), ("m", "2"), ("s", "-2")]
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .into();
        assert_eq!(*newton_metre, want);
    }

    #[test]
    fn the_commands_are_the_plants_condition_plus_the_papers_steps() {
        let (plant, controller) = ours();
        let case = PaperCase::new(&plant, &controller).unwrap();
        assert_eq!((case.v_ref_mps, case.h_ref_m), (3326.0, 33660.0));
        let found = elements(&case.system_structure().unwrap());
        let parameter = "ssd:Elements/ssd:Component/ssd:ParameterBindings/ssd:ParameterBinding/\
                         ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/ssv:Parameter";
        let names: Vec<_> = with(&found, &format!("{SYSTEM}/{parameter}"))
            .iter()
            .map(|p| p["name"].clone())
            .collect();
        assert_eq!(names, ["V_ref", "h_ref"]);
        let values = with(&found, &format!("{SYSTEM}/{parameter}/ssv:Real"));
        assert_eq!(
            (values[0]["value"].as_str(), values[0]["unit"].as_str()),
            ("3326", "m/s")
        );
        assert_eq!(
            (values[1]["value"].as_str(), values[1]["unit"].as_str()),
            ("33660", "m")
        );

        let set_start = |md: &mut ModelDescription, name: &str, start: Option<&str>| {
            let v = md.variables.iter_mut().find(|v| v.name == name).unwrap();
            v.start = start.map(str::to_string);
        };
        let (mut plant, mut controller) = ours();
        set_start(&mut plant, "V0", Some("2900.5"));
        let err = PaperCase::new(&plant, &controller).err().unwrap();
        assert!(
            err.to_string().starts_with(
                "the controller's V_trim starts at 3026, the plant's V0 at 2900.5: the SSD flies"
            ),
            "{err}"
        );
        set_start(&mut controller, "V_trim", Some("2900.5"));
        assert_eq!(
            PaperCase::new(&plant, &controller).unwrap().v_ref_mps,
            3200.5
        );
        for start in [None, Some("inf")] {
            set_start(&mut plant, "h0", start);
            let err = PaperCase::new(&plant, &controller).err().unwrap();
            assert_eq!(
                err.to_string(),
                "ElasticGHV declares no start value for h0, from which the paper's command is set"
            );
        }
        let (plant, mut controller) = ours();
        let h_ref = controller.variables.iter_mut().find(|v| v.name == "h_ref");
        h_ref.unwrap().causality = Causality::Parameter;
        let err = PaperCase::new(&plant, &controller).err().unwrap();
        assert_eq!(
            err.to_string(),
            "AdaptivePIF has no Real input h_ref, to which the SSD binds the paper's command"
        );
    }

    #[test]
    fn the_command_units_are_defined_in_their_parameter_set_and_the_step_for_two_tools() {
        let found = our_elements();
        let set = format!(
            "{SYSTEM}/ssd:Elements/ssd:Component/ssd:ParameterBindings/ssd:ParameterBinding/\
             ssd:ParameterValues/ssv:ParameterSet"
        );
        let units: Vec<_> = with(&found, &format!("{set}/ssv:Units/ssc:Unit"))
            .iter()
            .map(|u| u["name"].clone())
            .collect();
        assert_eq!(units, ["m/s", "m"]);
        let master = format!(
            "{SYSTEM}/ssd:Annotations/ssc:Annotation/oms:Annotations/\
             oms:SimulationInformation/oms:FixedStepMaster"
        );
        let master = with(&found, &master);
        assert_eq!(master.len(), 1);
        let attrs = ["description", "stepSize", "relativeTolerance"].map(|k| master[0][k].as_str());
        assert_eq!(attrs, ["oms-ma", "0.01", "1e-4"]);
        let algorithm = "ssd:SystemStructureDescription/ssd:DefaultExperiment/ssd:Annotations/\
                         ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm";
        let algorithm = with(&found, algorithm);
        assert_eq!(algorithm.len(), 1);
        assert_eq!(algorithm[0]["baseStepSize"], "0.01");
    }

    /// Why the SSD of `plant` and `controller` cannot be written.
    fn refusal(plant: &ModelDescription, controller: &ModelDescription) -> String {
        let case = PaperCase::new(plant, controller).unwrap();
        case.system_structure().unwrap_err().to_string()
    }

    #[test]
    fn units_must_be_defined_and_agree_and_types_be_describable() {
        let (mut plant, controller) = ours();
        let q = plant.variables.iter_mut().find(|v| v.name == "q").unwrap();
        q.unit = Some("deg/s".into());
        assert_eq!(
            refusal(&plant, &controller),
            "ElasticGHV's q has the unit deg/s, which its UnitDefinitions do not define"
        );
        let (mut plant, controller) = ours();
        let rad = plant.units.iter_mut().find(|u| u.name == "rad").unwrap();
        rad.factor = 57.29577951308232;
        assert_eq!(
            refusal(&plant, &controller),
            "both FMUs define the unit rad, differently"
        );
        let (plant, mut controller) = ours();
        let cmd = controller.variables.iter_mut();
        cmd.filter(|v| v.name == "throttle_cmd")
            .for_each(|v| v.ty = VarType::String);
        assert_eq!(
            refusal(&plant, &controller),
            "AdaptivePIF's throttle_cmd is of type String, which this SSD writer does not describe"
        );
    }

    #[test]
    fn the_archive_holds_the_description_and_both_fmus_as_given() {
        let (plant, controller) = ours();
        let dir = tempfile::tempdir().unwrap();
        let (p, c) = (dir.path().join("p.fmu"), dir.path().join("c.fmu"));
        std::fs::write(&p, b"plant archive").unwrap();
        std::fs::write(&c, b"controller archive").unwrap();
        let case = PaperCase::new(&plant, &controller).unwrap();
        let path = case.write(dir.path(), &p, &c).unwrap().persist().unwrap();
        assert_eq!(path, dir.path().join(FILE));
        let mut z = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
        let mut read = |name: &str| {
            let mut entry = z.by_name(name).unwrap();
            let stored = entry.compression() == zip::CompressionMethod::Stored;
            let mut bytes = Vec::new();
            std::io::Read::read_to_end(&mut entry, &mut bytes).unwrap();
            (bytes, stored)
        };
        assert_eq!(
            read("resources/ElasticGHV.fmu"),
            (b"plant archive".to_vec(), true)
        );
        assert_eq!(
            read("resources/AdaptivePIF.fmu"),
            (b"controller archive".to_vec(), true)
        );
        let (ssd, _) = read("SystemStructure.ssd");
        assert_eq!(
            String::from_utf8(ssd).unwrap(),
            case.system_structure().unwrap()
        );
        assert_eq!(z.len(), 3);

        let missing = dir.path().join("none.fmu");
        let err = case.write(dir.path(), &missing, &c).unwrap_err();
        assert!(
            err.to_string().starts_with("cannot read ") && err.to_string().contains("none.fmu"),
            "{err}"
        );
    }
}
