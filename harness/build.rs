//! Embeds the committed `modelDescription/*.xml` for `ghv pack`. A missing file (the FMU crates
//! generate them) becomes an empty embedded text, which `ghv pack` reports, instead of a build
//! failure of the whole harness. Lists the crates compiled into each FMU's library, with their
//! licence files, for the licences `ghv pack` puts in each `.fmu` (`src/licenses.rs`).
//! Compiles the FMU importer's C logger shim (`src/fmu/logger.c`): FMI 2.0's logger is
//! variadic, which stable Rust cannot define.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The cdylib package of each FMU, by the name of the list `src/licenses.rs` includes.
const FMU_PACKAGES: [(&str, &str); 2] = [
    ("ELASTIC_GHV", "elastic-ghv-fmu"),
    ("ADAPTIVE_PIF", "adaptive-pif-fmu"),
];

/// The file names a crate's licence texts go by.
fn is_licence_file(name: &str) -> bool {
    let upper = name.to_ascii_uppercase();
    ["LICENSE", "LICENCE", "COPYING", "NOTICE", "UNLICENSE"]
        .iter()
        .any(|p| upper.starts_with(p))
}

/// Runs cargo with `args` on the workspace, offline and as locked: its stdout, or why not.
fn cargo(args: &[&str]) -> Result<String, String> {
    let cargo = std::env::var("CARGO").map_err(|e| format!("CARGO: {e}"))?;
    let dir = std::env::var("CARGO_MANIFEST_DIR").map_err(|e| e.to_string())?;
    let out = std::process::Command::new(cargo)
        .args(args)
        .args(["--offline", "--locked", "--manifest-path"])
        .arg(Path::new(&dir).join("../Cargo.toml"))
        .output()
        .map_err(|e| format!("cargo {}: {e}", args[0]))?;
    if !out.status.success() {
        return Err(format!(
            "cargo {}: {}",
            args[0],
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    String::from_utf8(out.stdout).map_err(|e| format!("cargo {}: {e}", args[0]))
}

/// The registry crates linked into each FMU library, as `cargo tree` resolves them for the
/// target (features as a build has them): normal dependencies, no proc-macro crates (compiled
/// for the build only) and none of the workspace's own (under the FMU's licence), each with
/// its licence files from `cargo metadata`'s manifest paths. Rust source for
/// `src/licenses.rs`, or why cargo could not say.
fn third_party_source() -> Result<String, String> {
    let target = std::env::var("TARGET").map_err(|e| format!("TARGET: {e}"))?;
    let meta = cargo(&["metadata", "--format-version", "1"])?;
    let meta: serde_json::Value =
        serde_json::from_str(&meta).map_err(|e| format!("cargo metadata: {e}"))?;
    let manifests: BTreeMap<(String, String), String> = meta["packages"]
        .as_array()
        .ok_or("cargo metadata: no packages")?
        .iter()
        .filter_map(|p| {
            let text = |k: &str| p[k].as_str().map(str::to_owned);
            Some(((text("name")?, text("version")?), text("manifest_path")?))
        })
        .collect();
    let mut source = String::new();
    for (list, package) in FMU_PACKAGES {
        let tree = cargo(&[
            "tree",
            "-p",
            package,
            "-e",
            "normal,no-proc-macro",
            "--target",
            &target,
            "--prefix",
            "none",
            "--format",
            "{p}|{l}",
        ])?;
        // "name vX.Y.Z|licence", a workspace crate with its path after the version, a
        // repeated one with " (*)" after the licence.
        let mut crates = BTreeSet::new();
        for line in tree.lines() {
            let line = line.trim_end_matches(" (*)");
            let Some((package, license)) = line.split_once('|') else {
                continue;
            };
            let mut words = package.split(' ');
            let (Some(name), Some(version), None) = (words.next(), words.next(), words.next())
            else {
                continue; // a workspace crate (or another source): no registry package
            };
            let version = version.trim_start_matches('v');
            crates.insert((name.to_owned(), version.to_owned(), license.to_owned()));
        }
        let mut rows = Vec::new();
        for (name, version, license) in crates {
            let manifest = manifests
                .get(&(name.clone(), version.clone()))
                .ok_or(format!("cargo metadata has no {name} {version}"))?;
            let dir = Path::new(manifest)
                .parent()
                .ok_or("a manifest without a folder")?;
            let mut files: Vec<String> = std::fs::read_dir(dir)
                .map_err(|e| format!("{}: {e}", dir.display()))?
                .filter_map(|e| e.ok())
                .filter(|e| e.path().is_file())
                .filter_map(|e| e.file_name().into_string().ok())
                .filter(|name| is_licence_file(name))
                .collect();
            files.sort();
            let files: Vec<String> = files
                .iter()
                .map(|f| {
                    let path = dir.join(f);
                    println!("cargo:rerun-if-changed={}", path.display());
                    format!("({f:?}, include_str!({:?}))", path.display().to_string())
                })
                .collect();
            rows.push(format!(
                "ThirdParty {{ name: {name:?}, version: {version:?}, license: {license:?}, \
                 files: &[{}] }}",
                files.join(", ")
            ));
        }
        source.push_str(&format!(
            "pub const {list}: &[ThirdParty] = &[\n    {}\n];\n",
            rows.join(",\n    ")
        ));
    }
    Ok(source)
}

fn main() {
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    for name in ["ElasticGHV.xml", "AdaptivePIF.xml"] {
        let src = Path::new("../modelDescription").join(name);
        println!("cargo:rerun-if-changed={}", src.display());
        let text = std::fs::read_to_string(&src).unwrap_or_default();
        std::fs::write(Path::new(&out).join(name), text).expect("OUT_DIR is writable");
    }
    println!("cargo:rerun-if-changed=../Cargo.lock");
    let third_party = third_party_source().unwrap_or_else(|why| {
        // Empty lists, which a test of `ghv pack` refuses: a build that cannot list them
        // still builds, and says why.
        println!("cargo:warning=the FMUs' third-party licences are not listed: {why}");
        FMU_PACKAGES
            .map(|(list, _)| format!("pub const {list}: &[ThirdParty] = &[];\n"))
            .concat()
    });
    std::fs::write(Path::new(&out).join("third_party.rs"), third_party)
        .expect("OUT_DIR is writable");
    println!("cargo:rerun-if-changed=src/fmu/logger.c");
    cc::Build::new()
        .file("src/fmu/logger.c")
        .flag("-std=c11")
        .warnings_into_errors(true)
        .compile("ghv_fmi2_logger");
}
