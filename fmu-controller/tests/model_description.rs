//! `modelDescription/AdaptivePIF.xml` is generated from the variable table and the start
//! values of a fresh instance; this fails when the committed file is stale
//! (regenerate with `GHV_BLESS=1`).

use std::path::Path;

use fmi2_export::description::assert_committed_xml;
use ghv_controller::fmu::Controller;

#[test]
fn model_description_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/AdaptivePIF.xml");
    assert_committed_xml::<Controller>(&path);
}
