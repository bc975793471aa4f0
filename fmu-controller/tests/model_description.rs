//! `modelDescription/AdaptivePIF.xml` is generated from the variable table and the start
//! values of a fresh instance, and docs/parameters.md's controller table from the same table;
//! these fail when a committed file is stale (regenerate with `GHV_BLESS=1`).

use std::path::Path;

use fmi2_export::testing::{assert_committed_parameter_table, assert_committed_xml};
use fmi2_export::Model;
use ghv_controller::fmu::Controller;

#[test]
fn model_description_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/AdaptivePIF.xml");
    assert_committed_xml::<Controller>(&path);
}

/// docs/parameters.md lists every parameter of the table, with its unit, start and range.
#[test]
fn parameter_table_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/parameters.md");
    assert_committed_parameter_table::<Controller>(&path, "AdaptivePIF");
}

/// The value references docs/parameters.md's prose gives the initial model, written there by
/// hand (the generated table has none): the text as this test reads it, and the table's
/// references as it says.
#[test]
fn initial_model_has_the_value_references_the_docs_give() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/parameters.md");
    let doc = std::fs::read_to_string(path).unwrap();
    let said = "(value references: `A0_ij` = 100 + 5(i−1) + (j−1), `B0_ij` = 200 + 2(i−1) + (j−1))";
    assert!(
        doc.contains(said),
        "docs/parameters.md no longer says {said:?}"
    );
    let vr = |name: &str| {
        Controller::info()
            .variable(name)
            .unwrap_or_else(|| panic!("{name}"))
            .vr
    };
    for i in 1..=5 {
        for j in 1..=5 {
            assert_eq!(vr(&format!("A0_{i}{j}")), 100 + 5 * (i - 1) + (j - 1));
        }
        for j in 1..=2 {
            assert_eq!(vr(&format!("B0_{i}{j}")), 200 + 2 * (i - 1) + (j - 1));
        }
    }
}
