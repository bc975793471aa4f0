//! Embeds the committed `modelDescription/*.xml` for `ghv pack`. A missing file (the FMU crates
//! generate them) becomes an empty embedded text, which `ghv pack` reports, instead of a build
//! failure of the whole harness. Lists the crates compiled into each FMU's library, with their
//! licence files, for the licences `ghv pack` puts in each `.fmu` (`src/licenses.rs`).
//! Compiles the FMU importer's C logger shim (`src/fmu/logger.c`): FMI 2.0's logger is
//! variadic, which stable Rust cannot define.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The FMI platforms `ghv pack` packs libraries of, with the Rust target each is built for:
/// the Linux build, and the Windows one `scripts/portable` cross-builds. A `ghv` built for
/// another target adds its own.
const PLATFORMS: [(&str, &str); 2] = [
    ("linux64", "x86_64-unknown-linux-gnu"),
    ("win64", "x86_64-pc-windows-gnu"),
];

/// The FMI 2.0 platform (§2.4) of a Rust target triple.
fn fmi_platform(triple: &str) -> &'static str {
    if triple.contains("windows") {
        "win64"
    } else if triple.contains("apple") {
        "darwin64"
    } else {
        "linux64"
    }
}

/// The cdylib package of each FMU, by the name of the list `src/licenses.rs` includes.
const FMU_PACKAGES: [(&str, &str); 2] = [
    ("ELASTIC_GHV", "elastic-ghv-fmu"),
    ("ADAPTIVE_PIF", "adaptive-pif-fmu"),
];

/// The file names a crate's licence texts go by, at its top or in a REUSE `LICENSES/` folder.
fn is_licence_file(name: &str) -> bool {
    let upper = name.to_ascii_uppercase();
    [
        "LICENSE",
        "LICENCE",
        "COPYING",
        "COPYRIGHT",
        "NOTICE",
        "UNLICENSE",
    ]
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

/// A crate's licence files: the one its manifest names (`license-file`), those at its top
/// and in `LICENSES/`, as (path in the crate, file).
fn licence_files(package: &Value, dir: &Path) -> Result<BTreeMap<String, PathBuf>, String> {
    let mut files = BTreeMap::new();
    if let Some(named) = package["license_file"].as_str() {
        files.insert(named.replace('\\', "/"), dir.join(named));
    }
    for (prefix, folder) in [("", dir.to_path_buf()), ("LICENSES/", dir.join("LICENSES"))] {
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue; // no LICENSES/ folder
        };
        for entry in entries {
            let entry = entry.map_err(|e| format!("{}: {e}", folder.display()))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if entry.path().is_file() && (!prefix.is_empty() || is_licence_file(&name)) {
                files.insert(format!("{prefix}{name}"), entry.path());
            }
        }
    }
    Ok(files)
}

/// The crates outside the workspace linked into each FMU library, as a workspace build
/// resolves them for the target (`cargo tree --workspace`, features unified as the scripts'
/// `cargo build --workspace` has them): normal dependencies, no proc-macro crates (compiled for
/// the build only), each with its licence files, copied into `out` (as UTF-8, lossily) so that
/// any file and path can be embedded. Rust source for `src/licenses.rs`, or why cargo could
/// not say.
fn third_party_source(out: &Path) -> Result<String, String> {
    let target = std::env::var("TARGET").map_err(|e| format!("TARGET: {e}"))?;
    // Each platform's own list: a crate one target needs (windows-link on Windows) is no part
    // of another's library. This build's target stands for its platform.
    let host = fmi_platform(&target);
    let mut targets: Vec<(&str, &str)> = PLATFORMS
        .into_iter()
        .map(|(platform, triple)| match platform == host {
            true => (platform, target.as_str()),
            false => (platform, triple),
        })
        .collect();
    if !targets.iter().any(|(platform, _)| *platform == host) {
        targets.push((host, target.as_str()));
    }
    let mut args = vec!["metadata", "--format-version", "1"];
    for (_, t) in &targets {
        args.extend(["--filter-platform", t]);
    }
    let meta = cargo(&args)?;
    let meta: Value = serde_json::from_str(&meta).map_err(|e| format!("cargo metadata: {e}"))?;
    let members: BTreeSet<&str> = meta["workspace_members"]
        .as_array()
        .ok_or("cargo metadata: no workspace members")?
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let mut by_name: BTreeMap<(&str, &str), Vec<&Value>> = BTreeMap::new();
    for p in meta["packages"]
        .as_array()
        .ok_or("cargo metadata: no packages")?
    {
        let (Some(id), Some(name), Some(version)) =
            (p["id"].as_str(), p["name"].as_str(), p["version"].as_str())
        else {
            continue;
        };
        if members.contains(id) {
            // A member's features decide what the FMUs link.
            println!(
                "cargo:rerun-if-changed={}",
                p["manifest_path"].as_str().unwrap_or("")
            );
        }
        by_name.entry((name, version)).or_default().push(p);
    }
    let root = Path::new(meta["workspace_root"].as_str().ok_or("no workspace root")?);
    // Only files that exist: one that does not would rerun this script at every build.
    for file in ["Cargo.toml", ".cargo/config.toml", ".cargo/config"] {
        let path = root.join(file);
        if path.exists() {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    }
    let mut trees = Vec::new();
    for (platform, triple) in &targets {
        let tree = cargo(&[
            "tree",
            "--workspace",
            "-e",
            "normal,no-proc-macro",
            "--target",
            triple,
            "--prefix",
            "depth",
            "--no-dedupe",
            "--format",
            "{p}|{l}",
        ])?;
        trees.push((*platform, tree));
    }
    let mut source = String::new();
    for (list, package) in FMU_PACKAGES {
        // Lines "<depth><name> v<version>[ (<source>)]|<licence>"; the package's own tree runs
        // from its line at depth 0 to the next member's. Each crate with the platforms it is
        // compiled into.
        let mut crates: BTreeMap<(&str, &str, &str), BTreeSet<&str>> = BTreeMap::new();
        for (platform, tree) in &trees {
            let mut inside = false;
            for line in tree.lines().filter(|l| !l.trim().is_empty()) {
                let depth_digits = line.bytes().take_while(u8::is_ascii_digit).count();
                let (depth, rest) = line.split_at(depth_digits);
                let Some((what, license)) = rest.split_once('|') else {
                    return Err(format!("cargo tree: unexpected line {line:?}"));
                };
                let mut words = what.splitn(3, ' ');
                let (name, version) = (words.next().unwrap_or(""), words.next().unwrap_or(""));
                if depth == "0" {
                    inside = name == package;
                } else if inside {
                    let key = (name, version.trim_start_matches('v'), license);
                    crates.entry(key).or_default().insert(*platform);
                }
            }
        }
        let mut rows = Vec::new();
        for ((name, version, license), platforms) in crates {
            let p = match by_name.get(&(name, version)).map(Vec::as_slice) {
                Some([p]) => *p,
                _ => {
                    return Err(format!(
                        "cargo metadata has not exactly one {name} {version}"
                    ))
                }
            };
            if members.contains(p["id"].as_str().unwrap_or("")) {
                continue; // under the FMU's own licence
            }
            let manifest = Path::new(p["manifest_path"].as_str().unwrap_or(""));
            let dir = manifest.parent().ok_or("a manifest without a folder")?;
            let mut files = Vec::new();
            for (in_crate, path) in licence_files(p, dir)? {
                let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
                let copy = out
                    .join("licences")
                    .join(format!("{name}-{version}"))
                    .join(&in_crate);
                std::fs::create_dir_all(copy.parent().unwrap_or(out))
                    .and_then(|()| {
                        std::fs::write(&copy, String::from_utf8_lossy(&bytes).as_bytes())
                    })
                    .map_err(|e| format!("{}: {e}", copy.display()))?;
                println!("cargo:rerun-if-changed={}", path.display());
                let copy = copy.to_str().ok_or("OUT_DIR is not UTF-8")?;
                files.push(format!("({in_crate:?}, include_str!({copy:?}))"));
            }
            rows.push(format!(
                "ThirdParty {{ name: {name:?}, version: {version:?}, license: {license:?}, \
                 files: &[{}], platforms: &{:?} }}",
                files.join(", "),
                platforms.iter().collect::<Vec<_>>()
            ));
        }
        if rows.is_empty() {
            return Err(format!("cargo tree lists no crates for {package}"));
        }
        source.push_str(&format!(
            "pub const {list}: &[ThirdParty] = &[\n    {}\n];\n",
            rows.join(",\n    ")
        ));
    }
    let listed: Vec<&str> = targets.iter().map(|(platform, _)| *platform).collect();
    source.push_str(&format!(
        "pub const PLATFORMS: &[&str] = &{listed:?};\npub const NOT_LISTED: Option<&str> = None;\n"
    ));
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
    let third_party = third_party_source(Path::new(&out)).unwrap_or_else(|why| {
        // A build that cannot list them still builds (`ghv run` flies without them) and says
        // why; `ghv pack` refuses to pack FMUs without them. A path that does not exist makes
        // cargo run this script again at the next build, which may then list them.
        println!("cargo:warning=the FMUs' third-party licences are not listed: {why}");
        println!("cargo:rerun-if-changed=retry-the-licence-listing");
        let empty =
            FMU_PACKAGES.map(|(list, _)| format!("pub const {list}: &[ThirdParty] = &[];\n"));
        format!(
            "{}pub const PLATFORMS: &[&str] = &[];\n\
             pub const NOT_LISTED: Option<&str> = Some({why:?});\n",
            empty.concat()
        )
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
