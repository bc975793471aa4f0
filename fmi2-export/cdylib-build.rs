//! Build script of both FMUs' shared libraries (their `package.build` points here): a library
//! exports the FMI 2.0 functions and nothing else. `export_fmu!` defines those in the cdylib
//! crate itself; `--exclude-libs,ALL` keeps the linker from exporting as well the
//! `#[unsafe(no_mangle)]` functions of the crates linked in as archives, such as fmi-sys's
//! `callback_log` (of its logger for importers, which an FMU never uses), which would otherwise
//! sit in the namespace of a master that loads FMUs with RTLD_GLOBAL.
fn main() {
    println!("cargo:rustc-cdylib-link-arg=-Wl,--exclude-libs,ALL");
}
