//! Embeds the committed `modelDescription/*.xml` for `ghv pack`. A missing file (the FMU crates
//! generate them) becomes an empty embedded text, which `ghv pack` reports, instead of a build
//! failure of the whole harness.

use std::path::Path;

fn main() {
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    for name in ["ElasticGHV.xml", "AdaptivePIF.xml"] {
        let src = Path::new("../modelDescription").join(name);
        println!("cargo:rerun-if-changed={}", src.display());
        let text = std::fs::read_to_string(&src).unwrap_or_default();
        std::fs::write(Path::new(&out).join(name), text).expect("OUT_DIR is writable");
    }
}
