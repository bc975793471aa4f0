//! Embeds the committed `modelDescription/*.xml` for `ghv pack`. A missing file (the FMU crates
//! generate them) becomes an empty embedded text, which `ghv pack` reports, instead of a build
//! failure of the whole harness. Compiles the FMU importer's C logger shim
//! (`src/fmu/logger.c`): FMI 2.0's logger is variadic, which stable Rust cannot define.

use std::path::Path;

fn main() {
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    for name in ["ElasticGHV.xml", "AdaptivePIF.xml"] {
        let src = Path::new("../modelDescription").join(name);
        println!("cargo:rerun-if-changed={}", src.display());
        let text = std::fs::read_to_string(&src).unwrap_or_default();
        std::fs::write(Path::new(&out).join(name), text).expect("OUT_DIR is writable");
    }
    println!("cargo:rerun-if-changed=src/fmu/logger.c");
    cc::Build::new()
        .file("src/fmu/logger.c")
        .flag("-std=c11")
        .warnings_into_errors(true)
        .compile("ghv_fmi2_logger");
}
