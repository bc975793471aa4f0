//! `modelDescription/ElasticGHV.xml` is generated from the variable table and the start
//! values of a fresh instance, and docs/parameters.md's plant table from the same table; these
//! fail when a committed file is stale (regenerate with `GHV_BLESS=1`).

use std::path::Path;

use fmi2_export::testing::{assert_committed_parameter_table, assert_committed_xml};
use fmi2_export::{Causality, Model};
use ghv_plant::fmu::Plant;

#[test]
fn model_description_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/ElasticGHV.xml");
    assert_committed_xml::<Plant>(&path);
}

/// docs/parameters.md lists every parameter of the table, with its unit, start and range.
#[test]
fn parameter_table_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/parameters.md");
    assert_committed_parameter_table::<Plant>(&path, "ElasticGHV");
}

/// The value references docs/parameters.md's prose gives the plant's parameter groups, which
/// are written there by hand (the generated table has none): the text as this test reads it,
/// and the table's references as it says.
#[test]
fn parameter_groups_have_the_value_references_the_docs_give() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/parameters.md");
    let doc = std::fs::read_to_string(path).unwrap();
    for said in [
        "(value references 100–103)",
        "(calculated, 200–202)",
        "(calculated, 210–249): `A0_ij` (210 + 5(i−1) + (j−1)) and\n  `B0_ij` (240 + 2(i−1) + (j−1))",
        "(300–342, the values of `fmu-plant/params.json`)",
    ] {
        assert!(doc.contains(said), "docs/parameters.md no longer says {said:?}");
    }
    let info = Plant::info();
    let vr = |name: &str| info.variable(name).unwrap_or_else(|| panic!("{name}")).vr;
    let groups: [(&[&str], u32); 2] = [
        (&["V0", "h0", "gamma0", "max_step"], 100),
        (&["trim_throttle", "trim_elevon", "trim_alpha"], 200),
    ];
    for (names, first) in groups {
        for (k, name) in (first..).zip(names) {
            assert_eq!(vr(name), k, "{name}");
        }
    }
    for i in 1..=5 {
        for j in 1..=5 {
            assert_eq!(vr(&format!("A0_{i}{j}")), 210 + 5 * (i - 1) + (j - 1));
        }
        for j in 1..=2 {
            assert_eq!(vr(&format!("B0_{i}{j}")), 240 + 2 * (i - 1) + (j - 1));
        }
    }
    let parameters: Vec<u32> = info
        .variables
        .iter()
        .filter(|v| matches!(v.causality, Causality::Parameter))
        .map(|v| v.vr)
        .collect();
    let constants: Vec<u32> = (300..=342).collect();
    assert_eq!(parameters[..4], [100, 101, 102, 103]);
    assert_eq!(parameters[4..], constants[..]);
}
