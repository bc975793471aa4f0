//! `modelDescription/ElasticGHV.xml` is generated from the variable table and the start
//! values of a fresh instance, and docs/parameters.md's plant table from the same table; these
//! fail when a committed file is stale (regenerate with `GHV_BLESS=1`).

use std::path::Path;

use fmi2_export::testing::{assert_committed_parameter_table, assert_committed_xml};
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
