//! The generated `modelDescription.xml` of the toy lag model, parsed back.

#[path = "common/lag.rs"]
mod lag;

use std::collections::HashMap;

use fmi2_export::description::model_description_xml;
use fmi2_export::testing::assert_committed_xml;
use fmi2_export::{Causality, Model, Value, Variable};
use lag::{Lag, INFO, VARIABLES};
use quick_xml::events::Event;
use quick_xml::Reader;

type Attrs = HashMap<String, String>;

/// Every element as (name, attributes), in document order.
fn elements(xml: &str) -> Vec<(String, Attrs)> {
    let mut reader = Reader::from_str(xml);
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        let key = String::from_utf8(a.key.as_ref().to_vec()).unwrap();
                        (key, a.unescape_value().unwrap().into_owned())
                    })
                    .collect();
                out.push((name, attrs));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

fn xml() -> String {
    let xml = model_description_xml::<Lag>().unwrap();
    // Left for checking with an external validator (FMPy) by hand.
    let _ = std::fs::write(
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("first_order_lag.xml"),
        &xml,
    );
    xml
}

/// `text` without every attribute that begins with `attr` (e.g. ` start="`).
fn without_attribute(text: &str, attr: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find(attr) {
        out.push_str(&rest[..at]);
        let value = &rest[at + attr.len()..];
        rest = &value[value.find('"').unwrap() + 1..];
    }
    out.push_str(rest);
    out
}

fn first<'a>(
    els: &'a [(String, HashMap<String, String>)],
    name: &str,
) -> &'a HashMap<String, String> {
    &els.iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no <{name}>"))
        .1
}

#[test]
fn root_and_capabilities() {
    let xml = xml();
    let els = elements(&xml);
    assert_eq!(els[0].0, "fmiModelDescription");
    let root = &els[0].1;
    assert_eq!(root["fmiVersion"], "2.0");
    assert_eq!(root["modelName"], INFO.model_name);
    let guid = fmi2_export::description::guid::<Lag>().unwrap();
    assert_eq!(root["guid"], guid);
    // The GUID is the hash of the description without it and without the start values.
    let without = xml.replace(&format!(" guid=\"{guid}\""), "");
    let starts = without_attribute(&without, " start=\"");
    assert_eq!(fmi2_export::description::uuid_of(&starts), guid);
    assert_eq!(root["generationTool"], "ghv-fmi");
    // Who made it and under which terms, as a vendor's tool shows them: the licence's own.
    let licence = include_str!("../../LICENSE-MIT");
    assert!(
        licence.contains(&format!("\n{}\n", root["copyright"])),
        "{root:?}"
    );
    assert!(root["copyright"].ends_with(&root["author"]), "{root:?}");
    assert_eq!(root["license"], "MIT OR Apache-2.0");
    assert_eq!(root["variableNamingConvention"], "flat");
    assert_eq!(root["numberOfEventIndicators"], "0");
    let cs = first(&els, "CoSimulation");
    assert_eq!(cs["modelIdentifier"], INFO.model_identifier);
    for (flag, value) in [
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canInterpolateInputs", "false"),
        ("maxOutputDerivativeOrder", "0"),
        ("providesDirectionalDerivative", "false"),
        ("canRunAsynchronuously", "false"),
        ("needsExecutionTool", "false"),
    ] {
        assert_eq!(cs[flag], value, "{flag}");
    }
    let (start, stop, step) = INFO.default_experiment.unwrap();
    let de = first(&els, "DefaultExperiment");
    assert_eq!(de["startTime"].parse::<f64>().unwrap(), start);
    assert_eq!(de["stopTime"].parse::<f64>().unwrap(), stop);
    assert_eq!(de["stepSize"].parse::<f64>().unwrap(), step);
    let categories: Vec<&str> = els
        .iter()
        .filter(|(n, _)| n == "Category")
        .map(|(_, a)| a["name"].as_str())
        .collect();
    assert_eq!(
        categories,
        [
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logAll"
        ]
    );
}

#[test]
fn units_have_si_base_units_and_degrees() {
    let els = elements(&xml());
    // unit name → (BaseUnit attributes, DisplayUnit attributes)
    let mut units: HashMap<String, (Attrs, Vec<Attrs>)> = HashMap::new();
    let mut current = String::new();
    for (name, attrs) in &els {
        match name.as_str() {
            "Unit" => {
                current = attrs["name"].clone();
                units.insert(current.clone(), (HashMap::new(), Vec::new()));
            }
            "BaseUnit" => units.get_mut(&current).unwrap().0 = attrs.clone(),
            "DisplayUnit" => units.get_mut(&current).unwrap().1.push(attrs.clone()),
            _ => {}
        }
    }
    let used: Vec<&str> = VARIABLES.iter().filter_map(|v| v.unit).collect();
    for u in &used {
        assert!(units.contains_key(*u), "unit {u} is not declared");
    }
    assert_eq!(units["s"].0["s"], "1");
    assert_eq!(units["1/s"].0["s"], "-1");
    assert_eq!(units["rad"].0["rad"], "1");
    let deg = &units["rad"].1[0];
    assert_eq!(deg["name"], "deg");
    assert_eq!(
        deg["factor"].parse::<f64>().unwrap(),
        180.0 / std::f64::consts::PI
    );
}

#[test]
fn variables_carry_exact_start_values_and_attributes() {
    let els = elements(&xml());
    let fresh = Lag::instantiate().unwrap();
    let scalars: Vec<usize> = (0..els.len())
        .filter(|&i| els[i].0 == "ScalarVariable")
        .collect();
    assert_eq!(scalars.len(), VARIABLES.len());
    for (&i, v) in scalars.iter().zip(VARIABLES) {
        let sv = &els[i].1;
        let (ty, attrs) = &els[i + 1];
        assert_eq!(sv["name"], v.name);
        assert_eq!(sv["valueReference"], v.vr.to_string());
        assert_eq!(sv["description"], v.description, "unescaped back");
        let start = attrs.get("start");
        let expected_start = !matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        );
        assert_eq!(start.is_some(), expected_start, "{}", v.name);
        if let Some(start) = start {
            match fresh.get(v.vr).unwrap() {
                Value::Real(x) => {
                    assert_eq!(ty, "Real");
                    assert_eq!(start.parse::<f64>().unwrap().to_bits(), x.to_bits());
                }
                Value::Integer(n) => {
                    assert_eq!(ty, "Integer");
                    assert_eq!(start.parse::<i32>().unwrap(), n);
                }
                Value::Boolean(b) => {
                    assert_eq!(ty, "Boolean");
                    assert_eq!(start.parse::<bool>().unwrap(), b);
                }
            }
        }
        assert_eq!(attrs.get("unit").map(String::as_str), v.unit);
        assert_eq!(attrs.get("displayUnit").map(String::as_str), v.display_unit);
        if let Some(lo) = v.min {
            assert_eq!(attrs["min"].parse::<f64>().unwrap(), lo, "{}", v.name);
        }
    }
}

#[test]
fn model_structure_lists_outputs_and_initial_unknowns() {
    let xml = xml();
    let section = |name: &str| -> Vec<usize> {
        let body = xml.split(&format!("<{name}>")).nth(1).unwrap();
        let body = body.split(&format!("</{name}>")).next().unwrap();
        elements(body)
            .iter()
            .map(|(_, a)| a["index"].parse().unwrap())
            .collect()
    };
    let index_of = |pick: &dyn Fn(Causality) -> bool| -> Vec<usize> {
        VARIABLES
            .iter()
            .enumerate()
            .filter(|(_, v)| pick(v.causality))
            .map(|(i, _)| i + 1)
            .collect()
    };
    assert_eq!(section("Outputs"), index_of(&|c| c == Causality::Output));
    let unknowns = section("InitialUnknowns");
    assert_eq!(
        unknowns,
        index_of(&|c| matches!(c, Causality::Output | Causality::CalculatedParameter))
    );
    assert!(unknowns.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn outputs_carry_their_declared_direct_dependencies() {
    let xml = xml();
    let body = xml.split("<Outputs>").nth(1).unwrap();
    let body = body.split("</Outputs>").next().unwrap();
    let index = |vr| 1 + VARIABLES.iter().position(|v| v.vr == vr).unwrap();
    let mut seen = 0;
    for (_, a) in elements(body) {
        let v = &VARIABLES[a["index"].parse::<usize>().unwrap() - 1];
        let declared = v
            .depends_on
            .expect("the lag declares every output's inputs");
        let expected: Vec<String> = declared.iter().map(|&vr| index(vr).to_string()).collect();
        assert_eq!(a["dependencies"], expected.join(" "), "{}", v.name);
        match declared.len() {
            0 => assert!(!a.contains_key("dependenciesKind"), "{}", v.name),
            n => assert_eq!(a["dependenciesKind"], vec!["dependent"; n].join(" ")),
        }
        seen += 1;
    }
    assert_eq!(seen, 3);
    assert!(xml.contains(&format!(
        "<Unknown index=\"{}\" dependencies=\"{}\" dependenciesKind=\"dependent\"/>",
        index(lag::TARGET),
        index(lag::U)
    )));
}

#[test]
fn declared_dependencies_match_the_model() {
    assert_eq!(
        fmi2_export::testing::check_dependencies::<Lag>(0.1, &[(lag::U, 0.5)]),
        Ok(())
    );
}

#[test]
fn committed_file_check_detects_staleness() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("committed_lag.xml");
    std::fs::write(&path, xml()).unwrap();
    assert_committed_xml::<Lag>(&path);
    std::fs::write(&path, xml().replace("2.0", "2.1")).unwrap();
    let stale = std::panic::catch_unwind(|| assert_committed_xml::<Lag>(&path));
    if std::env::var("GHV_BLESS").as_deref() != Ok("1") {
        assert!(stale.is_err(), "a changed file must fail the check");
    }
}

#[test]
fn the_parameter_table_lists_every_parameter_with_unit_start_and_range() {
    let table = fmi2_export::description::parameter_table::<Lag>().unwrap();
    let rows: Vec<&str> = table.lines().skip(2).collect();
    let parameters: Vec<&Variable> = VARIABLES
        .iter()
        .filter(|v| {
            matches!(
                v.causality,
                Causality::Parameter | Causality::CalculatedParameter
            )
        })
        .collect();
    assert_eq!(rows.len(), parameters.len(), "{table}");
    for (row, v) in rows.iter().zip(&parameters) {
        assert!(row.starts_with(&format!("| `{}` |", v.name)), "{row}");
    }
    assert!(
        table.contains("| `tau` | fixed | s | 2 | [1e-6, inf) | Time constant τ |"),
        "{table}"
    );
    assert!(table.contains("| `k` | tunable | – |"), "{table}");
}

#[test]
fn a_generated_section_is_checked_between_its_markers() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("lag_parameters.md");
    let table = fmi2_export::description::parameter_table::<Lag>().unwrap();
    let doc = |body: &str| {
        format!(
            "# Lag\n\nprose\n<!-- generated: Lag -->\n{body}<!-- end generated: Lag -->\nmore\n"
        )
    };
    std::fs::write(&path, doc(&table)).unwrap();
    fmi2_export::testing::assert_committed_parameter_table::<Lag>(&path, "Lag");
    std::fs::write(&path, doc(&table.replace("`tau`", "`tau2`"))).unwrap();
    let stale = std::panic::catch_unwind(|| {
        fmi2_export::testing::assert_committed_parameter_table::<Lag>(&path, "Lag")
    });
    if std::env::var("GHV_BLESS").as_deref() != Ok("1") {
        assert!(stale.is_err(), "a changed table must fail the check");
    }
}
