//! Shared helpers of the system tests: the C test FMU (a first-order lag, `tests/c/lag.c`)
//! built with gcc into `.fmu` variants, running the `ghv` CLI, the paper's closed loop
//! stepped through the harness ([`closed_loop`]) and raw C access to the FMU libraries
//! ([`fmi`]).

pub mod closed_loop;
pub mod fmi;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Panics, naming the newer file, when the FMU library `lib` (built beside the test binaries)
/// is older than a source it was compiled from. The system tests load the libraries of the
/// last `cargo build --release --workspace`, which `cargo test` does not redo (they are no
/// dependency of this crate, cargo cannot have one on a `cdylib`): after an edit they would
/// test the code before it and pass. The sources are those cargo's dep-info file beside the
/// library lists (`lib<id>.d`), so a file the library was not built from never counts. A
/// library not built yet is the caller's to report.
pub fn assert_library_current(lib: &Path) {
    let (Ok(built), Ok(info)) = (
        std::fs::metadata(lib).and_then(|m| m.modified()),
        std::fs::read_to_string(lib.with_extension("d")),
    ) else {
        return;
    };
    for source in dep_info_sources(&info) {
        let modified = std::fs::metadata(&source).and_then(|m| m.modified());
        let newer = match modified {
            Ok(t) if t > built => format!("older than {}", source.display()),
            Ok(_) => continue,
            Err(_) => format!("built from {}, which is gone", source.display()),
        };
        panic!(
            "{} is {newer}: run `cargo build --release --workspace` first, or the tests load \
             the FMU code before that edit",
            lib.display()
        );
    }
}

/// The prerequisites of the first rule of a Makefile-style dep-info text (`target: a b`), a
/// space inside a path written `\ `.
fn dep_info_sources(info: &str) -> Vec<PathBuf> {
    let Some(rule) = info.lines().find(|l| !l.trim().is_empty()) else {
        return Vec::new();
    };
    // The target ends at the first ": " (a Windows drive's colon has no space after it).
    let Some((_, prerequisites)) = rule.split_once(": ") else {
        return Vec::new();
    };
    let mut sources = Vec::new();
    let mut current = String::new();
    let mut chars = prerequisites.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&' ') => current.push(chars.next().unwrap()),
            ' ' => sources
                .extend((!current.is_empty()).then(|| PathBuf::from(std::mem::take(&mut current)))),
            c => current.push(c),
        }
    }
    sources.extend((!current.is_empty()).then(|| PathBuf::from(current)));
    sources
}

/// The C source and model description of the lag FMU.
pub const LAG_C: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/c/lag.c");
pub const LAG_XML: &str = include_str!("../c/lag.xml");

/// How a test wants the lag FMU built.
#[derive(Default)]
pub struct LagVariant {
    /// Leave `fmi2DoStep` out of the binary.
    pub omit_do_step: bool,
    /// Answer `fmi2LastSuccessfulTime` a second after the time the slave ended at.
    pub wrong_end_time: bool,
    /// Leave the binary out of the archive.
    pub omit_binary: bool,
    /// Replace the model description.
    pub xml: Option<String>,
}

/// Compiles the lag FMU with gcc and zips it into `<dir>/Lag.fmu`.
pub fn build_lag(dir: &Path, variant: &LagVariant) -> PathBuf {
    let defines: Vec<String> = [
        (variant.omit_do_step, "-DLAG_OMIT_DO_STEP"),
        (variant.wrong_end_time, "-DLAG_WRONG_END_TIME"),
    ]
    .iter()
    .filter(|(on, _)| *on)
    .map(|(_, d)| d.to_string())
    .collect();
    let xml = variant.xml.as_deref().unwrap_or(LAG_XML);
    compile_and_zip(dir, LAG_C, "Lag", &defines, xml, !variant.omit_binary, &[])
}

/// The lag FMU with `xml` for its model description, which must differ from the lag's own
/// (so that a replacement a test relies on cannot silently miss).
pub fn build_lag_with_xml(dir: &Path, xml: String) -> PathBuf {
    assert_ne!(xml, LAG_XML, "the model description is changed");
    build_lag(
        dir,
        &LagVariant {
            xml: Some(xml),
            ..Default::default()
        },
    )
}

/// Builds `source` with gcc into a shared library and zips it with `xml` and `resources`
/// (name under `resources/`, content) into `<dir>/<id>.fmu`.
fn compile_and_zip(
    dir: &Path,
    source: &str,
    identifier: &str,
    defines: &[String],
    xml: &str,
    with_binary: bool,
    resources: &[(&str, &str)],
) -> PathBuf {
    let so = dir.join(format!("{identifier}.so"));
    let out = Command::new("gcc")
        .args([
            "-shared",
            "-fPIC",
            "-O2",
            "-Wall",
            "-Werror",
            "-Wno-unused-parameter",
            "-o",
        ])
        .arg(&so)
        .arg(source)
        .args(defines)
        .arg("-lm")
        .output()
        .expect("gcc runs");
    assert!(
        out.status.success(),
        "gcc failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );

    let fmu = dir.join(format!("{identifier}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    if with_binary {
        zip.start_file(format!("binaries/linux64/{identifier}.so"), opts)
            .unwrap();
        zip.write_all(&std::fs::read(&so).unwrap()).unwrap();
    }
    for (name, content) in resources {
        zip.start_file(format!("resources/{name}"), opts).unwrap();
        zip.write_all(content.as_bytes()).unwrap();
    }
    zip.finish().unwrap();
    fmu
}

/// The chatty FMU of `tests/c/chatty.c`: it logs printf-style messages with arguments and
/// reads its output `gain` from `resources/gain.txt` at every step.
pub const CHATTY_C: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/c/chatty.c");

/// Builds `<dir>/Chatty.fmu` with `gain` as the text of its `resources/gain.txt`.
pub fn build_chatty(dir: &Path, gain: &str) -> PathBuf {
    let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="Chatty" guid="chatty-1">
  <CoSimulation modelIdentifier="Chatty" canHandleVariableCommunicationStepSize="true"/>
  <LogCategories><Category name="logAll"/><Category name="logStatusError"/></LogCategories>
  <ModelVariables>
    <ScalarVariable name="gain" valueReference="0" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="pad" valueReference="1" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
</fmiModelDescription>
"#;
    compile_and_zip(
        dir,
        CHATTY_C,
        "Chatty",
        &[],
        xml,
        true,
        &[("gain.txt", gain)],
    )
}

/// The stand-in FMU of `tests/c/hold.c`, whose variables hold their values.
pub const HOLD_C: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/c/hold.c");

/// Builds a hold FMU `<dir>/<identifier>.fmu` with Real variables `(name, causality, start)`
/// after its parameters `fail_at` and `discard_at` (value references 0 and 1, in seconds;
/// negative = never).
pub fn build_hold(
    dir: &Path,
    identifier: &str,
    fail_at: f64,
    discard_at: f64,
    vars: &[(&str, &str, f64)],
) -> PathBuf {
    build_hold_typed(dir, identifier, fail_at, discard_at, &reals(vars), &[])
}

/// A hold FMU variable: name, causality, base type (`Real`, `Integer` or `Boolean`), start.
pub type HoldVariable<'a> = (&'a str, &'a str, &'a str, f64);

/// Real hold variables from `(name, causality, start)`.
pub fn reals<'a>(vars: &[(&'a str, &'a str, f64)]) -> Vec<HoldVariable<'a>> {
    vars.iter()
        .map(|&(name, causality, start)| (name, causality, "Real", start))
        .collect()
}

/// [`build_hold`] with typed variables, and `copies` (from, to) by name: after each step the
/// slave copies variable `from` to `to`, so that an output can show what an input was set to.
pub fn build_hold_typed(
    dir: &Path,
    identifier: &str,
    fail_at: f64,
    discard_at: f64,
    vars: &[HoldVariable],
    copies: &[(&str, &str)],
) -> PathBuf {
    build_hold_with(
        dir,
        identifier,
        (fail_at, "ERROR"),
        discard_at,
        vars,
        copies,
    )
}

/// [`build_hold`] whose steps from `fail_at` on return `status` (`"FATAL"`, after which the
/// FMU aborts the process on any call; `"PENDING"`, a step that runs on for two
/// `fmi2GetStatus` questions; `"STUCK"`, one `fmi2GetStatus` cannot report on, to be
/// cancelled; `"UNCANCELLABLE"`, one `fmi2GetStatus` cannot report on and `fmi2CancelStep`
/// cannot cancel; `"BLOCK"`, a step that does not return for 30 s; `"WAITING"`, a step pending
/// until it is cancelled; `"WARNING"`, a step done but answered `fmi2Warning` with nothing
/// logged; or `"REFUSE_INPUTS"`, every step done but, once the slave's time has reached
/// `fail_at`, every set of an input refused; `"FATAL_FREE_STATE"`, steps failing as by default
/// and `fmi2FreeFMUstate` answering `fmi2Fatal`; `"FIXED_ADDRESSES"`, one instance and one
/// snapshot at a time, always at the same address; see `tests/c/hold.c`), with `copies` as for
/// [`build_hold_typed`].
pub fn build_hold_failing(
    dir: &Path,
    identifier: &str,
    (fail_at, status): (f64, &str),
    vars: &[(&str, &str, f64)],
    copies: &[(&str, &str)],
) -> PathBuf {
    build_hold_with(
        dir,
        identifier,
        (fail_at, status),
        -1.0,
        &reals(vars),
        copies,
    )
}

/// [`build_hold_failing`] that also discards its steps from `discard_at` on, with typed
/// variables.
pub fn build_hold_with(
    dir: &Path,
    identifier: &str,
    (fail_at, fail_status): (f64, &str),
    discard_at: f64,
    vars: &[HoldVariable],
    copies: &[(&str, &str)],
) -> PathBuf {
    let guid = format!("hold-{identifier}");
    let all: Vec<HoldVariable> = [
        ("fail_at", "parameter", "Real", fail_at),
        ("discard_at", "parameter", "Real", discard_at),
    ]
    .into_iter()
    .chain(vars.iter().copied())
    .collect();
    let scalars: String = all
        .iter()
        .enumerate()
        .map(|(vr, (name, causality, ty, start))| {
            let variability = match (*causality, *ty) {
                ("parameter", _) => "fixed",
                (_, "Real") => "continuous",
                _ => "discrete",
            };
            // FMI 2.0 lets only inputs and parameters carry a start value here.
            let start = match (*causality, *ty) {
                ("output", _) => String::new(),
                (_, "Boolean") => format!(" start=\"{}\"", *start != 0.0),
                (_, "Integer") => format!(" start=\"{}\"", *start as i32),
                _ => format!(" start=\"{start:?}\""),
            };
            format!(
                "    <ScalarVariable name=\"{name}\" valueReference=\"{vr}\" causality=\"{causality}\" variability=\"{variability}\"><{ty}{start}/></ScalarVariable>\n"
            )
        })
        .collect();
    let xml = format!(
        "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{identifier}\" guid=\"{guid}\">\n  <CoSimulation modelIdentifier=\"{identifier}\" canGetAndSetFMUstate=\"true\"/>\n  <ModelVariables>\n{scalars}  </ModelVariables>\n  <ModelStructure/>\n</fmiModelDescription>\n"
    );
    let vr = |name: &str| {
        all.iter()
            .position(|v| v.0 == name)
            .unwrap_or_else(|| panic!("no hold variable {name}"))
    };
    // C has no NaN literal; gcc's builtin is a constant expression.
    let starts: Vec<String> = all
        .iter()
        .map(|v| match v.3 {
            x if x.is_nan() => "__builtin_nan(\"\")".to_string(),
            x => format!("{x:?}"),
        })
        .collect();
    let mut defines = vec![
        format!("-DHOLD_START={{{}}}", starts.join(",")),
        format!("-DHOLD_GUID=\"{guid}\""),
        format!("-DHOLD_FAIL_STATUS={fail_status}"),
    ];
    let inputs: Vec<String> = all
        .iter()
        .enumerate()
        .filter(|(_, v)| v.1 == "input")
        .map(|(vr, _)| vr.to_string())
        .collect();
    if !inputs.is_empty() {
        defines.push(format!("-DHOLD_INPUTS={{{}}}", inputs.join(",")));
    }
    if !copies.is_empty() {
        let pairs: Vec<String> = copies
            .iter()
            .map(|(from, to)| format!("{},{}", vr(from), vr(to)))
            .collect();
        defines.push(format!("-DHOLD_COPY={{{}}}", pairs.join(",")));
    }
    compile_and_zip(dir, HOLD_C, identifier, &defines, &xml, true, &[])
}

/// Runs the CLI binary `bin` with `args` (FMU log lines silenced unless RUST_LOG asks).
///
/// A binary a test has just copied can be refused with ETXTBSY for a moment: a child that
/// another test thread forks meanwhile holds the copy's open file until it execs. That is
/// retried; every other failure to start is a test failure.
pub fn run_ghv<I, S>(bin: &str, args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    run_ghv_with(bin, args, &[])
}

/// [`run_ghv`] with the variables `env` set in its environment.
pub fn run_ghv_with<I, S>(bin: &str, args: I, env: &[(&str, &std::ffi::OsStr)]) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let args: Vec<std::ffi::OsString> = args.into_iter().map(|a| a.as_ref().into()).collect();
    // The commands that pack the project's FMUs from the libraries beside the binary (a run
    // given both FMUs packs none).
    let given = |flag: &str| {
        let with_value = format!("{flag}=");
        args.iter()
            .filter_map(|a| a.to_str())
            .any(|a| a == flag || a.starts_with(&with_value))
    };
    let packs = args.first().is_some_and(|c| c == "pack")
        || (args.first().is_some_and(|c| c == "run")
            && !(given("--plant") && given("--controller")));
    if packs {
        use ghv_harness::{pack, platform};
        for fmu in [&pack::PLANT, &pack::CONTROLLER] {
            let name = platform::cargo_library_name(platform::HOST, fmu.model_identifier);
            assert_library_current(&Path::new(bin).with_file_name(name));
        }
    }
    let mut tries = 0;
    loop {
        let mut command = Command::new(bin);
        command.args(&args).envs(env.iter().copied());
        match command.output() {
            Err(e) if e.kind() == std::io::ErrorKind::ExecutableFileBusy && tries < 50 => {
                tries += 1;
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            r => return r.expect("the ghv binary runs"),
        }
    }
}

/// `ghv info` (of the CLI binary `bin`) on `fmu`, which must succeed: its report.
pub fn info_of(bin: &str, fmu: &Path) -> String {
    let r = run_ghv(bin, ["info".as_ref(), fmu.as_os_str()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    String::from_utf8_lossy(&r.stdout).into_owned()
}

/// Asserts that a command failed with exactly one `ghv: error:` line on stderr, containing
/// every one of `needles`; returns that line.
pub fn assert_one_error_line(out: &Output, needles: &[&str]) -> String {
    assert!(
        !out.status.success(),
        "expected failure, got {:?}",
        out.status
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one stderr line, got: {stderr}");
    assert!(lines[0].starts_with("ghv: error: "), "{}", lines[0]);
    for n in needles {
        assert!(lines[0].contains(n), "{:?} not in {:?}", n, lines[0]);
    }
    lines[0].to_string()
}

/// A CSV file as its header names and rows of numbers.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dep_info_lists_the_first_rules_sources_with_escaped_spaces() {
        let info = "/t/libX.so: /a/b.rs /a/my\\ dir/c.rs ../../LICENSE\n\n/a/b.rs:\n";
        assert_eq!(
            dep_info_sources(info),
            ["/a/b.rs", "/a/my dir/c.rs", "../../LICENSE"].map(PathBuf::from)
        );
        assert!(dep_info_sources("").is_empty());
    }
}
