//! docs/parameters.md lists every parameter of the plant's variable table, with its unit,
//! start and range; this fails when it is stale (regenerate with `GHV_BLESS=1`).

use ghv_plant::fmu::Plant;
use std::path::Path;

#[test]
fn parameter_table_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/parameters.md");
    fmi2_export::description::assert_committed_parameter_table::<Plant>(&path, "ElasticGHV");
}
