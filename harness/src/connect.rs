//! The plant–controller connections by name (interfaces §2), checked against both model
//! descriptions before anything runs.

use crate::model_description::{Causality, ModelDescription, ScalarVariable, VarType};

/// Which of the two FMUs: the side a connection starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Plant,
    Controller,
}

/// `(source FMU, output name, input name on the other FMU)`.
pub const CONNECTIONS: [(Side, &str, &str); 7] = [
    (Side::Plant, "V", "V"),
    (Side::Plant, "gamma", "gamma"),
    (Side::Plant, "h", "h"),
    (Side::Plant, "alpha", "alpha"),
    (Side::Plant, "q", "q"),
    (Side::Controller, "throttle_cmd", "throttle"),
    (Side::Controller, "elevon_cmd", "elevon"),
];

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ConnectError {
    #[error("connection {link}: {model} has no variable {name}")]
    Unknown {
        link: String,
        model: String,
        name: String,
    },
    #[error("connection {link}: {model}'s {name} is {found}, expected {expected}")]
    WrongCausality {
        link: String,
        model: String,
        name: String,
        found: &'static str,
        expected: &'static str,
    },
    #[error("connection {link}: {model}'s {name} is {found:?}, expected Real")]
    WrongType {
        link: String,
        model: String,
        name: String,
        found: VarType,
    },
}

/// The controller parameters that take the plant's values at its trim under another name
/// (plant variable, controller parameter); the rigid model's entries `A0_ij`, `B0_ij` have the
/// same name on both, and q at trim is 0, the controller's default (README, "Using the FMUs
/// in another master").
pub const TRIM_RENAMED: [(&str, &str); 6] = [
    ("V0", "V_trim"),
    ("gamma0", "gamma_trim"),
    ("h0", "h_trim"),
    ("trim_alpha", "alpha_trim"),
    ("trim_throttle", "throttle_trim"),
    ("trim_elevon", "elevon_trim"),
];

/// One direction of the connections, resolved: for each link, the source's variable (name and
/// value reference) and the value reference of the destination's, so that one `fmi2GetReal`
/// and one `fmi2SetReal` carry them all.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Links {
    pub names: Vec<String>,
    pub src_vrs: Vec<u32>,
    pub vrs: Vec<u32>,
}

/// Both directions, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Wiring {
    pub plant_to_controller: Links,
    pub controller_to_plant: Links,
}

fn check_end(
    md: &ModelDescription,
    name: &str,
    expected: Causality,
    link: (&str, &str),
) -> Result<u32, ConnectError> {
    let link = format!("{} -> {}", link.0, link.1);
    let v = md.variable(name).ok_or_else(|| ConnectError::Unknown {
        link: link.clone(),
        model: md.model_name.clone(),
        name: name.to_string(),
    })?;
    if v.causality != expected {
        return Err(ConnectError::WrongCausality {
            link,
            model: md.model_name.clone(),
            name: name.to_string(),
            found: v.causality.as_str(),
            expected: expected.as_str(),
        });
    }
    if v.ty != VarType::Real {
        return Err(ConnectError::WrongType {
            link,
            model: md.model_name.clone(),
            name: name.to_string(),
            found: v.ty,
        });
    }
    Ok(v.value_reference)
}

/// Checks every connection (source is a Real output, destination a Real input) and resolves it.
pub fn wire(
    plant: &ModelDescription,
    controller: &ModelDescription,
) -> Result<Wiring, ConnectError> {
    let mut wiring = Wiring {
        plant_to_controller: Links::default(),
        controller_to_plant: Links::default(),
    };
    for (side, out_name, in_name) in CONNECTIONS {
        let (src, dst, links) = match side {
            Side::Plant => (plant, controller, &mut wiring.plant_to_controller),
            Side::Controller => (controller, plant, &mut wiring.controller_to_plant),
        };
        let label = (
            format!("{}.{out_name}", src.model_name),
            format!("{}.{in_name}", dst.model_name),
        );
        let label = (label.0.as_str(), label.1.as_str());
        let src_vr = check_end(src, out_name, Causality::Output, label)?;
        let vr = check_end(dst, in_name, Causality::Input, label)?;
        links.names.push(out_name.to_string());
        links.src_vrs.push(src_vr);
        links.vrs.push(vr);
    }
    Ok(wiring)
}

/// The controller's trim point and initial model from the plant's trim (names: the source's):
/// each pair of [`TRIM_RENAMED`], and each calculated parameter of the plant named like a
/// controller parameter, that both FMUs have as Real variables of those causalities. A pair the
/// FMUs lack is not copied: a stand-in plant flies at the controller's defaults.
pub fn trim_copies(plant: &ModelDescription, controller: &ModelDescription) -> Links {
    let mut links = Links::default();
    for (source, destination) in trim_copy_pairs(plant, controller) {
        links.names.push(source.name.clone());
        links.src_vrs.push(source.value_reference);
        links.vrs.push(destination.value_reference);
    }
    links
}

/// [`trim_copies`] as (plant variable, controller parameter) pairs.
pub fn trim_copy_pairs<'a>(
    plant: &'a ModelDescription,
    controller: &'a ModelDescription,
) -> Vec<(&'a ScalarVariable, &'a ScalarVariable)> {
    let same_name = plant
        .with_causality(Causality::CalculatedParameter)
        .map(|v| (v.name.as_str(), v.name.as_str()));
    TRIM_RENAMED
        .into_iter()
        .chain(same_name)
        .filter_map(|(from, to)| {
            let source = plant.variable(from).filter(|v| {
                v.ty == VarType::Real
                    && matches!(
                        v.causality,
                        Causality::Parameter | Causality::CalculatedParameter
                    )
            })?;
            let destination = controller
                .variable(to)
                .filter(|v| v.ty == VarType::Real && v.causality == Causality::Parameter)?;
            Some((source, destination))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn md(name: &str, vars: &[(&str, &str, &str)]) -> ModelDescription {
        let body: String = vars
            .iter()
            .enumerate()
            .map(|(i, (n, c, t))| {
                format!(r#"<ScalarVariable name="{n}" valueReference="{}" causality="{c}"><{t}/></ScalarVariable>"#, i + 10)
            })
            .collect();
        ModelDescription::parse(&format!(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="g"><CoSimulation modelIdentifier="{name}"/><ModelVariables>{body}</ModelVariables></fmiModelDescription>"#
        ))
        .unwrap()
    }

    fn plant(extra: &[(&'static str, &'static str, &'static str)]) -> ModelDescription {
        let mut v = vec![
            ("throttle", "input", "Real"),
            ("elevon", "input", "Real"),
            ("Mach", "output", "Real"),
        ];
        v.extend(["V", "gamma", "h", "alpha", "q"].map(|n| (n, "output", "Real")));
        v.extend_from_slice(extra);
        md("P", &v)
    }

    fn controller(cmd_type: &'static str) -> ModelDescription {
        let mut v: Vec<_> = ["V", "gamma", "h", "alpha", "q"]
            .map(|n| (n, "input", "Real"))
            .to_vec();
        v.push(("throttle_cmd", "output", "Real"));
        v.push(("elevon_cmd", "output", cmd_type));
        md("C", &v)
    }

    #[test]
    fn resolves_every_connection() {
        let w = wire(&plant(&[]), &controller("Real")).unwrap();
        // Value references are 10 + the position in the description: the plant's throttle,
        // elevon, Mach, V, gamma, h, alpha, q; the controller's V … q, throttle_cmd, elevon_cmd.
        let p2c = &w.plant_to_controller;
        assert_eq!(p2c.names, ["V", "gamma", "h", "alpha", "q"]);
        assert_eq!(p2c.src_vrs, [13, 14, 15, 16, 17]);
        assert_eq!(p2c.vrs, [10, 11, 12, 13, 14]);
        let c2p = &w.controller_to_plant;
        assert_eq!(c2p.names, ["throttle_cmd", "elevon_cmd"]);
        assert_eq!(
            (c2p.src_vrs.as_slice(), c2p.vrs.as_slice()),
            (&[15, 16][..], &[10, 11][..])
        );
    }

    #[test]
    fn trim_copies_take_renamed_and_same_named_calculated_parameters() {
        let p = plant(&[
            ("V0", "parameter", "Real"),
            ("trim_alpha", "calculatedParameter", "Real"),
            ("A0_12", "calculatedParameter", "Real"),
            ("B0_11", "calculatedParameter", "Real"),
            ("trim_elevon", "calculatedParameter", "Real"),
        ]);
        let mut vars: Vec<_> = ["V_trim", "h_trim", "alpha_trim", "A0_12", "B0_11"]
            .map(|n| (n, "parameter", "Real"))
            .to_vec();
        // Not copied: a controller output, and a parameter of another type.
        vars.push(("elevon_trim", "output", "Real"));
        vars[4].2 = "Integer";
        let c = md("C", &vars);
        let copies = trim_copies(&p, &c);
        // The plant's V0 … trim_elevon are at 18 … 22; the controller's parameters at 10 … 14.
        assert_eq!(copies.names, ["V0", "trim_alpha", "A0_12"]);
        assert_eq!(copies.src_vrs, [18, 19, 20]);
        assert_eq!(copies.vrs, [10, 12, 13]);
    }

    #[test]
    fn rejects_unknown_names_wrong_causality_and_type() {
        let e = wire(&md("P", &[("V", "output", "Real")]), &controller("Real")).unwrap_err();
        assert!(
            matches!(e, ConnectError::Unknown { ref name, .. } if name == "gamma"),
            "{e}"
        );
        let e = wire(&plant(&[]), &controller("Integer")).unwrap_err();
        assert!(
            matches!(e, ConnectError::WrongType { ref name, .. } if name == "elevon_cmd"),
            "{e}"
        );
        let mut c = controller("Real");
        c.variables[0].causality = Causality::Output;
        let e = wire(&plant(&[]), &c).unwrap_err();
        assert!(e.to_string().contains("expected input"), "{e}");
    }
}
