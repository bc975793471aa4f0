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

/// The value references docs/parameters.md's prose gives the plant's parameter groups ("Flight
/// condition and integration" 100–103, "Trim" 200–202, "Rigid model at the trim" 210–249 with
/// A0_ij at 210 + 5(i−1) + (j−1) and B0_ij at 240 + 2(i−1) + (j−1), "Model constants"
/// 300–342), which are written there by hand.
#[test]
fn parameter_groups_have_the_value_references_the_docs_give() {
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
