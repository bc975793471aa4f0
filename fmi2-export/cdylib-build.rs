//! Build script of both FMUs' shared libraries (their `package.build` points here): a library
//! exports the FMI 2.0 functions and nothing else. `export_fmu!` defines those in the cdylib
//! crate itself; the other `#[unsafe(no_mangle)]` functions of the crates linked in, such as
//! fmi-sys's `callback_log` (of its logger for importers, which an FMU never uses), would
//! otherwise sit in the namespace of a master that loads FMUs with RTLD_GLOBAL. GNU ld keeps
//! them local with `--exclude-libs,ALL` (rustc's own version script lists them, and GNU ld
//! takes its side); the lld of `zig cc` (`scripts/portable`) has no `--exclude-libs` but lets a
//! version script of only `fmi2*` decide, so both are given where each is understood.
fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").is_ok_and(|os| os == "windows") {
        // A DLL's symbols live in its own namespace, whatever a master loads: nothing to keep
        // local. (Its exports are rustc's list, `callback_log` included, which the PE linker
        // takes as given.)
        return;
    }
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    let script = std::path::Path::new(&out).join("fmi2-exports.map");
    std::fs::write(&script, "{\n  global: fmi2*;\n  local: *;\n};\n").expect("OUT_DIR is writable");
    println!(
        "cargo:rustc-cdylib-link-arg=-Wl,--version-script={}",
        script.display()
    );
    // cargo-zigbuild links through a `zigcc-<target>.sh` wrapper it sets as the linker.
    println!("cargo:rerun-if-env-changed=RUSTC_LINKER");
    let zig = std::env::var("RUSTC_LINKER").is_ok_and(|l| l.contains("zigcc"));
    if !zig {
        println!("cargo:rustc-cdylib-link-arg=-Wl,--exclude-libs,ALL");
    }
}
