//! `ghv pack` and `ghv run` on this project's two FMUs (built by `cargo build --release
//! --workspace`, which puts their libraries beside the CLI binary).

use ghv_plant::state::{ALPHA, ELEVON, ETA, GAMMA, H, Q, THROTTLE, V};
use ghv_system_tests::{
    assert_one_error_line, build_hold, build_hold_failing, build_hold_typed, build_hold_with,
    build_lag, info_of, read_csv, reals, run_ghv, LagVariant,
};
use std::path::Path;

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");

/// The keys of a run in `summary.json`, interfaces §3.
const RUN_KEYS: [&str; 29] = [
    "method",
    "v_err_max",
    "h_err_max",
    "v_err_final",
    "h_err_final",
    "v_err_max_pct_of_step",
    "h_err_max_pct_of_step",
    "v_err_max_pct_of_value",
    "h_err_max_pct_of_value",
    "alpha_min_deg",
    "alpha_max_deg",
    "alpha_eff_min_deg",
    "alpha_eff_max_deg",
    "eta_max",
    "eta_rms",
    "eta_vibration_rms",
    "throttle_hf_rms",
    "elevon_hf_rms_deg",
    "saturated_pct",
    "saturated_first_t",
    "kappa_X_max",
    "designs",
    "designs_rejected",
    "designs_skipped",
    "theta_drift_final",
    "stable",
    "t_reached",
    "lost_control",
    "wall_s",
];

fn pack(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let r = run_ghv(GHV, ["pack", "--out", dir.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    (dir.join("ElasticGHV.fmu"), dir.join("AdaptivePIF.fmu"))
}

#[test]
fn pack_writes_both_fmus_and_the_paper_case_holding_them() {
    let dir = tempfile::tempdir().unwrap();
    let r = run_ghv(GHV, ["pack", "--out", dir.path().to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let printed: Vec<std::path::PathBuf> = String::from_utf8(r.stdout)
        .unwrap()
        .lines()
        .map(Into::into)
        .collect();
    let names = ["ElasticGHV.fmu", "AdaptivePIF.fmu", "PaperCase.ssp"];
    assert_eq!(printed, names.map(|n| dir.path().join(n)));
    let ssp = std::fs::File::open(dir.path().join("PaperCase.ssp")).unwrap();
    let mut z = zip::ZipArchive::new(ssp).unwrap();
    for fmu in &names[..2] {
        let mut embedded = Vec::new();
        std::io::Read::read_to_end(
            &mut z.by_name(&format!("resources/{fmu}")).unwrap(),
            &mut embedded,
        )
        .unwrap();
        assert!(
            embedded == std::fs::read(dir.path().join(fmu)).unwrap(),
            "{fmu}"
        );
    }
    assert!(z.by_name("SystemStructure.ssd").is_ok());
    // ghv info describes it, with the FMUs it holds, and finds nothing amiss.
    let info = info_of(GHV, &dir.path().join("PaperCase.ssp"));
    for fmu in &names[..2] {
        let guid = info_of(GHV, &dir.path().join(fmu))
            .lines()
            .find_map(|l| l.strip_prefix("GUID").map(|g| g.trim().to_string()))
            .unwrap();
        assert!(info.contains(&guid), "{fmu} {guid}\n{info}");
    }
    let lines: Vec<&str> = info.lines().collect();
    for expected in [
        "Connections (7)",
        "AdaptivePIF.elevon_cmd -> ElasticGHV.elevon",
        "AdaptivePIF.V_ref  Real  3326   m/s",
        "Problems (0)",
    ] {
        assert!(lines.contains(&expected), "{expected:?} in\n{info}");
    }
}

/// A copy of the FMU archive `fmu` at `to` whose `modelDescription.xml` has `from` replaced by
/// `by` (which must occur).
fn with_description_edit(fmu: &Path, to: &Path, from: &str, by: &str) {
    let mut source = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut copy = zip::ZipWriter::new(std::fs::File::create(to).unwrap());
    for i in 0..source.len() {
        let mut entry = source.by_index(i).unwrap();
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut entry, &mut bytes).unwrap();
        if entry.name() == "modelDescription.xml" {
            let xml = String::from_utf8(bytes).unwrap();
            assert!(xml.contains(from), "{from}");
            bytes = xml.replace(from, by).into_bytes();
        }
        copy.start_file(entry.name(), zip::write::SimpleFileOptions::default())
            .unwrap();
        std::io::Write::write_all(&mut copy, &bytes).unwrap();
    }
    copy.finish().unwrap();
}

#[test]
fn an_fmu_allowing_one_instance_per_process_flies_one_method_per_run() {
    let p = packed();
    let once = p.dir.path().join("Once.fmu");
    let flag = "canBeInstantiatedOnlyOncePerProcess";
    with_description_edit(
        &p.controller,
        &once,
        &format!("{flag}=\"false\""),
        &format!("{flag}=\"true\""),
    );
    let info = info_of(GHV, &once);
    assert!(
        info.lines().any(|l| l == "Instances     one per process"),
        "{info}"
    );
    let (r, _) = run_in(&p.out, &p.plant, &once, &["--method", "both"]);
    assert_one_error_line(&r, &["AdaptivePIF declares ", flag, "--method m1"]);
    assert!(!p.out.exists(), "a refusal writes nothing");
    let (r, summary) = run_in(
        &p.out,
        &p.plant,
        &once,
        &["--method", "m1", "--t-end", "0.5"],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(summary["runs"]["M1"]["t_reached"], 0.5);
}

/// A temporary folder (deleted when dropped) with both FMUs packed into `fmus/`, and its
/// `results/` for a run's output.
struct Packed {
    dir: tempfile::TempDir,
    plant: std::path::PathBuf,
    controller: std::path::PathBuf,
    out: std::path::PathBuf,
}

fn packed() -> Packed {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller) = pack(&dir.path().join("fmus"));
    let out = dir.path().join("results");
    Packed {
        dir,
        plant,
        controller,
        out,
    }
}

impl Packed {
    /// `ghv run` of the packed FMUs into `out` with `args` ([`run_in`]).
    fn run(&self, args: &[&str]) -> (std::process::Output, serde_json::Value) {
        run_in(&self.out, &self.plant, &self.controller, args)
    }
}

/// Output names of an FMU's model description, in order.
fn outputs(fmu: &Path) -> Vec<String> {
    let z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap());
    let mut z = z.unwrap();
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut z.by_name("modelDescription.xml").unwrap(), &mut xml)
        .unwrap();
    let md = ghv_harness::model_description::ModelDescription::parse(&xml).unwrap();
    md.with_causality(ghv_harness::model_description::Causality::Output)
        .map(|v| v.name.clone())
        .collect()
}

#[test]
fn run_writes_csv_summary_figures_and_claims() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller) = pack(&dir.path().join("fmus"));
    let out = dir.path().join("results");
    let (t_end, step) = (2.0, 0.01);
    let r = run_ghv(
        GHV,
        [
            "run",
            "--t-end",
            &t_end.to_string(),
            "--step",
            &step.to_string(),
            "--plant",
            plant.to_str().unwrap(),
            "--controller",
            controller.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(stdout.contains("M1 tracks V and h"), "{stdout}");

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["case"]["dv"], 300.0);
    assert_eq!(json["case"]["dh"], 3660.0);
    assert_eq!(json["case"]["t_end"], t_end);
    assert_eq!(json["case"]["step"], step);
    let runs = json["runs"].as_object().unwrap();
    assert_eq!(runs.keys().collect::<Vec<_>>(), ["M1", "M2"]);
    // Both outcomes appear in 2 s: M1 flies, M2 is lost at about 0.8 s.
    assert_eq!(
        (&runs["M1"]["stable"], &runs["M2"]["stable"]),
        (&serde_json::json!(true), &serde_json::json!(false))
    );
    for (label, run) in runs {
        let mut keys: Vec<&str> = run
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        keys.sort();
        let mut want = RUN_KEYS.to_vec();
        want.sort();
        assert_eq!(keys, want, "{label}");
        let stable = run["stable"].as_bool().unwrap();
        assert_eq!(stable, run["lost_control"].is_null(), "{label}");
        let (_, rows) = read_csv(&out.join(format!("{label}.csv")));
        let t_last = rows.last().unwrap()[0];
        assert_eq!(run["t_reached"].as_f64().unwrap(), t_last, "{label}");
        if stable {
            assert_eq!(t_last, t_end);
            assert_eq!(rows.len(), (t_end / step).round() as usize + 1);
        } else {
            assert!(t_last < t_end, "{label}");
        }
    }
    assert_eq!(runs["M1"]["method"], "robust");
    // The claims table on stdout, claim for claim, is what summary.json records: the verdict
    // and the claim on one line, what was measured on the next.
    let claims = json["claims"].as_array().unwrap();
    assert_eq!(claims.len(), 7);
    let lines: Vec<&str> = stdout.lines().collect();
    for c in claims {
        let (claim, measured) = (
            c["claim"].as_str().unwrap(),
            c["measured"].as_str().unwrap(),
        );
        let verdict = match c["verdict"].as_str().unwrap() {
            "holds" => "holds",
            "fails" => "FAILS",
            "inconclusive" => "inconclusive",
            other => panic!("verdict {other}"),
        };
        let at = lines
            .iter()
            .position(|l| l.ends_with(claim))
            .unwrap_or_else(|| panic!("{claim} not in {stdout}"));
        assert_eq!(lines[at].strip_suffix(claim).unwrap().trim(), verdict);
        assert_eq!(lines[at + 1].trim(), measured);
    }
    // The plant has the parameters of its hinge compliance, so the vibration is known.
    assert!(runs["M1"]["eta_vibration_rms"]
        .as_array()
        .unwrap()
        .iter()
        .all(|v| v.as_f64().is_some_and(|v| v > 0.0)));

    let (header, _) = read_csv(&out.join("M1.csv"));
    let mut want = vec!["t".to_string()];
    want.extend(outputs(&plant));
    want.extend(outputs(&controller));
    assert_eq!(header, want);
    for fig in [
        "fig05_velocity_altitude.png",
        "fig08_09_controls.png",
        "fig12_13_modal.png",
    ] {
        assert!(out.join(fig).is_file(), "{fig}");
    }
}

/// An empty `GHV_FONT` names no font, so the figures take the default one; a `GHV_FONT` that
/// is no file is refused before anything flies, naming it.
#[test]
fn an_empty_font_variable_falls_back_to_the_default_font() {
    let p = packed();
    let args = [
        "run",
        "--method",
        "m1",
        "--t-end",
        "0.05",
        "--plant",
        p.plant.to_str().unwrap(),
        "--controller",
        p.controller.to_str().unwrap(),
        "--out",
        p.out.to_str().unwrap(),
    ];
    let with_font = |font: &str| {
        std::process::Command::new(GHV)
            .args(args)
            .env("GHV_FONT", font)
            .output()
            .unwrap()
    };
    let r = with_font("");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(p.out.join("fig05_velocity_altitude.png").is_file());
    let missing = p.dir.path().join("no-such-font.ttf");
    let r = with_font(missing.to_str().unwrap());
    assert_one_error_line(&r, &["no font", "no-such-font.ttf"]);
}

/// `ghv info` on a packed FMU points to the documentation page the pack put in it; an FMU
/// without one says none.
#[test]
fn packed_fmus_show_their_documentation_in_info() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller) = pack(&dir.path().join("fmus"));
    for fmu in [&plant, &controller] {
        let text = info_of(GHV, fmu);
        assert!(
            text.contains("Documentation documentation/index.html\n"),
            "{text}"
        );
    }
    let lag = build_lag(dir.path(), &LagVariant::default());
    assert!(info_of(GHV, &lag).contains("Documentation none\n"));
}

/// The binaries in the packed FMUs export the FMI 2.0 Co-Simulation functions, every one
/// (the set a master resolves at load) and nothing else: no symbol of a linked-in crate leaks
/// into a master's namespace.
#[test]
fn packed_fmu_binaries_export_exactly_the_fmi2_functions() {
    use object::{Object, ObjectSymbol};
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller) = pack(&dir.path().join("fmus"));
    let wanted: std::collections::BTreeSet<&str> =
        ghv_harness::fmu::REQUIRED_SYMBOLS.into_iter().collect();
    for (fmu, id) in [(&plant, "ElasticGHV"), (&controller, "AdaptivePIF")] {
        let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
        let mut so = Vec::new();
        std::io::Read::read_to_end(
            &mut z.by_name(&format!("binaries/linux64/{id}.so")).unwrap(),
            &mut so,
        )
        .unwrap();
        let elf = object::File::parse(&*so).unwrap();
        let exported: std::collections::BTreeSet<&str> = elf
            .dynamic_symbols()
            .filter(|s| s.is_definition() && s.is_global())
            .map(|s| s.name().unwrap())
            .collect();
        assert_eq!(exported, wanted, "{id}");
    }
}

#[test]
fn run_with_an_unconnectable_fmu_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let lag = build_lag(dir.path(), &LagVariant::default());
    let (_, controller) = pack(&dir.path().join("fmus"));
    let (r, _) = run_in(
        &dir.path().join("o"),
        &lag,
        &controller,
        &["--t-end", "0.1"],
    );
    assert_one_error_line(&r, &["connection", "Lag has no variable V"]);
}

/// A ghv copied away from its build has no FMU libraries beside it: `pack` says what to do,
/// and `run` flies FMUs given with --plant and --controller.
#[test]
fn a_copied_ghv_says_how_to_get_fmus_and_runs_given_ones() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller) = pack(dir.path());
    let copy = dir.path().join("bin/ghv");
    std::fs::create_dir_all(copy.parent().unwrap()).unwrap();
    std::fs::copy(GHV, &copy).unwrap();
    let copy = copy.to_str().unwrap();
    let r = run_ghv(
        copy,
        ["pack", "--out", dir.path().join("p").to_str().unwrap()],
    );
    assert_one_error_line(
        &r,
        &[
            "libElasticGHV.so not found",
            "target/release/ghv",
            "--libs DIR",
            "--plant and --controller",
        ],
    );
    // Told where the libraries are (as scripts/portable tells it), it packs the same FMUs.
    let nowhere = dir.path().join("none");
    let r = run_ghv(copy, ["pack", "--libs", nowhere.to_str().unwrap()]);
    assert_one_error_line(
        &r,
        &["none/libElasticGHV.so not found in the folder --libs gives"],
    );
    let libs = Path::new(GHV).parent().unwrap().to_str().unwrap();
    let p = dir.path().join("p");
    let r = run_ghv(copy, ["pack", "--libs", libs, "--out", p.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for fmu in ["ElasticGHV.fmu", "AdaptivePIF.fmu"] {
        assert!(
            std::fs::read(p.join(fmu)).unwrap() == std::fs::read(dir.path().join(fmu)).unwrap(),
            "{fmu}"
        );
    }
    let out = dir.path().join("r");
    let (plant, controller) = (plant.to_str().unwrap(), controller.to_str().unwrap());
    let mut args = vec!["run", "--method", "m1", "--t-end", "0.05", "--plant", plant];
    args.extend(["--controller", controller, "--out", out.to_str().unwrap()]);
    let r = run_ghv(copy, args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(out.join("M1.csv").is_file());
}

/// A pack that fails on the second FMU (its library missing from --libs) writes nothing: not
/// the first FMU alone, nor temporary files.
#[test]
fn a_failed_pack_leaves_the_folder_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let libs = dir.path().join("libs");
    std::fs::create_dir_all(&libs).unwrap();
    let plant_lib = Path::new(GHV).parent().unwrap().join("libElasticGHV.so");
    std::fs::copy(plant_lib, libs.join("libElasticGHV.so")).unwrap();
    let out = dir.path().join("out");
    let r = run_ghv(
        GHV,
        [
            "pack",
            "--libs",
            libs.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_one_error_line(
        &r,
        &["libAdaptivePIF.so not found in the folder --libs gives"],
    );
    let left: Vec<_> = std::fs::read_dir(&out)
        .map(|d| d.map(|e| e.unwrap().file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "{left:?}");

    // A folder where the second FMU goes: refused before the first is renamed into place.
    let blocked = dir.path().join("blocked");
    std::fs::create_dir_all(blocked.join("AdaptivePIF.fmu")).unwrap();
    let r = run_ghv(GHV, ["pack", "--out", blocked.to_str().unwrap()]);
    assert_one_error_line(&r, &["AdaptivePIF.fmu", "a folder is in the way"]);
    let mut left: Vec<_> = std::fs::read_dir(&blocked)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    left.sort();
    assert_eq!(left, ["AdaptivePIF.fmu"], "only the folder");
}

/// The plant FMU packed into `dir` and run alone by `ghv simulate` with `args`: the command's
/// output and the result CSV.
fn simulate_plant(dir: &Path, args: &[&str]) -> (std::process::Output, std::path::PathBuf) {
    let (plant, _) = pack(dir);
    let out = dir.join("plant.csv");
    let mut all = vec![
        "simulate",
        plant.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    all.extend(args);
    (run_ghv(GHV, all), out)
}

/// The plant's warning on leaving its fits' range (interfaces §1: fmi2Warning, once per
/// excursion) is shown by default, with the time of the step that left it.
#[test]
fn the_plant_warns_once_when_it_starts_outside_the_calibrated_range() {
    let dir = tempfile::tempdir().unwrap();
    // Trimmed at 2600 m/s, 30 km: Mach 8.6, below the fits' Mach 9. Said at the start, once:
    // the steps that stay outside say nothing more.
    let (r, _) = simulate_plant(dir.path(), &["--set", "V0=2600", "--t-end", "0.05"]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "once per excursion: {stderr}");
    assert!(
        lines[0].starts_with(
            "ghv: warning: ElasticGHV at t = 0 s: fmi2ExitInitializationMode: the trim at \
             V0 = 2600 m/s"
        ) && lines[0].contains("Mach = 8.618 is outside the calibrated range (9 to 11.5)"),
        "{stderr}"
    );
}

#[test]
fn plant_fmu_alone_holds_its_trim() {
    // With its inputs at their start values (the trim), the plant stays at 3026 m/s, 30 km.
    let dir = tempfile::tempdir().unwrap();
    let (r, out) = simulate_plant(dir.path(), &["--t-end", "1", "--step", "0.01"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (header, rows) = read_csv(&out);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let (v, h) = (col("V"), col("h"));
    let first = &rows[0];
    for row in &rows {
        assert!(
            (row[v] - first[v]).abs() < 1e-6 * first[v],
            "V drifts at t={}",
            row[0]
        );
        assert!(
            (row[h] - first[h]).abs() < 1e-6 * first[h],
            "h drifts at t={}",
            row[0]
        );
    }
}

/// The stand-in plant's variables: the real plant's trim, held.
fn stand_in_variables() -> Vec<(&'static str, &'static str, f64)> {
    let p = ghv_plant::params::Params::default();
    let t = ghv_plant::trim::trim(&p, 3026.0, 30_000.0, 0.0).unwrap();
    let out = |name, i: usize| (name, "output", t.x[i]);
    vec![
        ("throttle", "input", t.u[THROTTLE]),
        ("elevon", "input", t.u[ELEVON]),
        out("V", V),
        out("gamma", GAMMA),
        out("h", H),
        out("alpha", ALPHA),
        out("q", Q),
        out("eta1", ETA[0]),
        out("eta2", ETA[1]),
        out("eta3", ETA[2]),
    ]
}

/// A stand-in plant that holds the real plant's trim and from set times on fails its steps
/// as `status` says (`tests/c/hold.c`) or discards them.
fn stand_in_plant(
    dir: &Path,
    (fail_at, status): (f64, &str),
    discard_at: f64,
) -> std::path::PathBuf {
    let vars = reals(&stand_in_variables());
    let fail = (fail_at, status);
    build_hold_with(dir, "StandInPlant", fail, discard_at, &vars, &[])
}

/// The stand-in plant whose outputs `poisoned` turn NaN after the first step (each copies a
/// local variable that holds NaN).
fn nan_plant(dir: &Path, poisoned: &[&str]) -> std::path::PathBuf {
    let mut vars = reals(&stand_in_variables());
    vars.push(("poison", "local", "Real", f64::NAN));
    let copies: Vec<(&str, &str)> = poisoned.iter().map(|&n| ("poison", n)).collect();
    build_hold_typed(dir, "NanPlant", -1.0, -1.0, &vars, &copies)
}

fn run_m1(
    dir: &Path,
    plant: &Path,
    controller: &Path,
    t_end: &str,
) -> (std::process::Output, serde_json::Value) {
    run_in(
        &dir.join("results"),
        plant,
        controller,
        &["--method", "m1", "--t-end", t_end, "--step", "0.01"],
    )
}

/// `ghv run` of `plant` and `controller` into `out` with `args`; its `summary.json` (null if
/// none was written).
fn run_in(
    out: &Path,
    plant: &Path,
    controller: &Path,
    args: &[&str],
) -> (std::process::Output, serde_json::Value) {
    let mut all = vec![
        "run",
        "--plant",
        plant.to_str().unwrap(),
        "--controller",
        controller.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    let r = run_ghv(GHV, all);
    let json = std::fs::read_to_string(out.join("summary.json"))
        .map(|s| serde_json::from_str(&s).unwrap())
        .unwrap_or(serde_json::Value::Null);
    (r, json)
}

/// Every file of a folder with its bytes, to tell whether a command left it as it was.
fn contents(dir: &Path) -> Vec<(std::path::PathBuf, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect();
    files.sort();
    files
}

/// Each row is what the step to its time left, read before the inputs of that time are set
/// (FMI 2.0 §4.2.4 allows no read after a set without a step between): the controller's
/// `V_err`, `h_err` (direct feedthrough of its inputs V, h) are the measurement held over the
/// step that ended, the previous row's V, h, minus this row's V*, h*; in row 0, after
/// Initialization Mode, the measurement of t = 0.
#[test]
fn each_row_holds_what_the_step_to_it_left() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller) = pack(&dir.path().join("fmus"));
    let (r, _) = run_in(
        &dir.path().join("real"),
        &plant,
        &controller,
        &["--method", "m1", "--t-end", "0.5"],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (header, rows) = read_csv(&dir.path().join("real/M1.csv"));
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    for (k, row) in rows.iter().enumerate() {
        let measured = &rows[k.saturating_sub(1)];
        for (err, x, star) in [("V_err", "V", "V_star"), ("h_err", "h", "h_star")] {
            assert_eq!(
                row[col(err)],
                measured[col(x)] - row[col(star)],
                "{err} at t = {}",
                row[0]
            );
        }
    }
    // The errors do change, so the equality above is not that of zeros, and the measurement
    // does move, so it is not that of the row's own V either.
    assert!(rows.iter().any(|r| r[col("V_err")] != 0.0));
    assert!(rows.windows(2).any(|w| w[0][col("V")] != w[1][col("V")]));
}

/// A non-finite connected output ends the flight at the time before with a sentence naming
/// it; a non-finite output that is not connected makes its metrics null, not 0.
#[test]
fn non_finite_outputs_end_the_flight_or_make_metrics_null() {
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    for (poisoned, name) in [(&["alpha"][..], "alpha"), (&["V", "eta1"][..], "V")] {
        let case = tempfile::tempdir().unwrap();
        let plant = nan_plant(case.path(), poisoned);
        let (r, json) = run_m1(case.path(), &plant, &controller, "0.05");
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let m1 = &json["runs"]["M1"];
        assert_eq!(m1["stable"], false);
        assert_eq!(m1["t_reached"], 0.0);
        assert_eq!(
            m1["lost_control"],
            format!("the plant's output {name} is NaN at t = 0.01 s")
        );
    }
    // eta1 alone: not connected, so the flight goes on; its metrics are null.
    let case = tempfile::tempdir().unwrap();
    let plant = nan_plant(case.path(), &["eta1"]);
    let (r, json) = run_m1(case.path(), &plant, &controller, "0.05");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m1 = &json["runs"]["M1"];
    assert_eq!(m1["stable"], true);
    assert!(
        m1["eta_max"][0].is_null() && m1["eta_rms"][0].is_null(),
        "{m1}"
    );
    let eta2 = stand_in_variables()
        .into_iter()
        .find(|v| v.0 == "eta2")
        .unwrap()
        .2;
    assert_eq!(m1["eta_max"][1].as_f64(), Some(eta2.abs()));
}

/// Packs the FMUs into `dir` and flies a short `both` run into `<dir>/results`: the folder of
/// an earlier run for the next command. Returns (plant, controller, folder).
fn earlier_run(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf, std::path::PathBuf) {
    let (plant, controller) = pack(&dir.join("fmus"));
    let out = dir.join("results");
    let (r, _) = run_in(&out, &plant, &controller, &["--t-end", "0.1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    (plant, controller, out)
}

/// Mistakes that only the plant's trim reveals (a commanded V or h that is not positive) and
/// --set of what the run drives are refused before anything is written.
#[test]
fn meaningless_commands_and_driven_inputs_are_refused_before_flying() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller, out) = earlier_run(dir.path());
    let before = contents(&out);
    for (args, needles) in [
        (
            &["--dv", "-4000"][..],
            &[
                "starting M1",
                "commanded V",
                "-4000",
                "choose a smaller decrease",
            ][..],
        ),
        (&["--dv", "inf"][..], &["commanded V", "= inf m/s"][..]),
        (&["--dv", "-3026"][..], &["commanded V", "positive"][..]),
        (&["--dh", "-30000"][..], &["commanded h"][..]),
        (
            &["--set", "V_ref=3500"][..],
            &["V_ref", "input", "--set"][..],
        ),
        (&["--set", "alpha=0.1"][..], &["alpha", "input"][..]),
    ] {
        let mut all = vec!["--t-end", "0.1"];
        all.extend_from_slice(args);
        let (r, _) = run_in(&out, &plant, &controller, &all);
        assert_one_error_line(&r, needles);
        assert!(contents(&out) == before, "{args:?} changed the folder");
        // No smaller decrease cures an infinite increase.
        if args == ["--dv", "inf"] {
            assert!(!String::from_utf8_lossy(&r.stderr).contains("decrease"));
        }
    }
    // A zero increment flies; its percentage of the step is null, of the value a number.
    let (r, json) = run_in(&out, &plant, &controller, &["--t-end", "0.1", "--dv", "0"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m1 = &json["runs"]["M1"];
    assert!(m1["v_err_max_pct_of_step"].is_null(), "{m1}");
    assert!(m1["v_err_max_pct_of_value"].is_number(), "{m1}");
    assert!(m1["h_err_max_pct_of_step"].is_number(), "{m1}");
}

/// Every method's FMUs are started before anything is written: M2 refusing a parameter in a
/// `both` run leaves the folder of the run before exactly as it was.
#[test]
fn a_method_that_refuses_to_start_leaves_the_folder_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller, out) = earlier_run(dir.path());
    let before = contents(&out);
    let (r, _) = run_in(
        &out,
        &plant,
        &controller,
        &["--t-end", "0.2", "--set", "m2_k0=0"],
    );
    assert_one_error_line(
        &r,
        &["starting M2", "initial design failed", "uncontrollable at"],
    );
    assert!(contents(&out) == before);

    // A result file that is a folder: refused before anything is removed or written.
    std::fs::create_dir(out.join("M2.csv.tmp")).unwrap();
    std::fs::remove_file(out.join("M2.csv")).unwrap();
    std::fs::rename(out.join("M2.csv.tmp"), out.join("M2.csv")).unwrap();
    let before = contents(&out);
    let (r, _) = run_in(&out, &plant, &controller, &["--t-end", "0.2"]);
    let line = assert_one_error_line(&r, &["M2.csv", "folder"]);
    assert!(!line.contains("rows so far"), "{line}");
    assert!(contents(&out) == before);
}

/// A run over the folder of an earlier one replaces ghv's own result files: the CSVs of
/// methods it does not fly go, anything else stays.
#[test]
fn a_run_removes_the_results_of_methods_it_does_not_fly() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller, out) = earlier_run(dir.path());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let (r, json) = run_in(
        &out,
        &plant,
        &controller,
        &["--t-end", "0.1", "--method", "m2b"],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(!out.join("M1.csv").exists() && !out.join("M2.csv").exists());
    assert!(out.join("M2b.csv").is_file());
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    let runs: Vec<&String> = json["runs"].as_object().unwrap().keys().collect();
    assert_eq!(runs, ["M2b"]);
}

/// `--method all` flies M1, M2 and M2b, and judges the claims on M1 and M2 as `both` does.
#[test]
fn method_all_flies_the_three_designs() {
    let p = packed();
    let (r, json) = p.run(&["--t-end", "0.5", "--method", "All"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let runs: Vec<&String> = json["runs"].as_object().unwrap().keys().collect();
    assert_eq!(runs, ["M1", "M2", "M2b"]);
    assert_eq!(json["runs"]["M2b"]["method"], "unoptimised");
    for label in runs {
        assert!(p.out.join(format!("{label}.csv")).is_file(), "{label}");
    }
    let both_out = p.dir.path().join("both");
    let args = ["--t-end", "0.5", "--method", "both"];
    let (_, both) = run_in(&both_out, &p.plant, &p.controller, &args);
    assert_eq!(json["claims"], both["claims"]);
    let measured = |c: &serde_json::Value| c["verdict"] != "not_measured";
    assert!(json["claims"].as_array().unwrap().iter().all(measured));
}

/// README, "Known deviations and limits": from the paper's trim M1 loses the commands whose
/// transient holds the throttle at a limit (M1 stabilises the short period with the throttle
/// too), and flies those that clip it briefly or not at all. Each pair is a step inside and
/// one outside the bounds of the README's table; all of those losses come within 25 s. The
/// bounds were bisected with `ghv run` itself (no independent source has them): the pairs pin
/// the documented envelope against regressions. What is checked independently of them is the
/// reason, below: a lost flight held the throttle at its limit, a flown one did not for long.
#[test]
fn m1_loses_the_commands_whose_throttle_clips_and_flies_those_inside() {
    let p = packed();
    for (dv, dh, flies) in [
        ("-80", "0", true),
        ("-90", "0", false),
        ("1300", "0", true),
        ("1400", "0", false),
        ("0", "-1200", true),
        ("0", "-1300", false),
        ("0", "5500", true),
        ("0", "6000", false),
    ] {
        let (dv_arg, dh_arg) = (format!("--dv={dv}"), format!("--dh={dh}"));
        let (r, json) = p.run(&["--method", "m1", &dv_arg, &dh_arg, "--t-end", "40"]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let m1 = &json["runs"]["M1"];
        assert_eq!(
            m1["lost_control"].is_null(),
            flies,
            "dv {dv}, dh {dh}: {m1}"
        );
        let (header, rows) = read_csv(&p.out.join("M1.csv"));
        let throttle = header.iter().position(|h| h == "throttle_cmd").unwrap();
        let saturated = header.iter().position(|h| h == "saturated").unwrap();
        let at_limit = |row: &Vec<f64>| row[throttle] == 0.0 || row[throttle] == 1.0;
        let last = rows.last().unwrap();
        if flies {
            assert_eq!(last[0], 40.0, "dv {dv}, dh {dh}");
            let clipped = m1["saturated_pct"].as_f64().unwrap();
            assert!(clipped < 1.0, "dv {dv}, dh {dh}: clipped {clipped} %");
            continue;
        }
        assert!(at_limit(last), "dv {dv}, dh {dh}: {}", last[throttle]);
        // Where the clipping began, in summary.json and on the lost flight's line.
        let first = rows.iter().position(|row| row[saturated] != 0.0).unwrap();
        assert!(first > 0 && rows[first..].iter().all(|row| row[saturated] != 0.0));
        assert_eq!(m1["saturated_first_t"], rows[first][0], "dv {dv}, dh {dh}");
        let stdout = String::from_utf8_lossy(&r.stdout);
        let shown: f64 = stdout
            .split_once("a command first at its actuator limit at t = ")
            .and_then(|(_, rest)| rest.split_once(" s)"))
            .and_then(|(t, _)| t.parse().ok())
            .unwrap_or_else(|| panic!("{stdout}"));
        assert!((shown - rows[first][0]).abs() < 1e-9, "{stdout}");
    }
}

/// A step longer than the flight is flown as one step of t_end, and reported so.
#[test]
fn summary_reports_the_step_flown() {
    let p = packed();
    let (r, json) = p.run(&["--method", "m1", "--t-end", "0.05", "--step", "0.1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(json["case"]["step"], 0.05);
    let (_, rows) = read_csv(&p.out.join("M1.csv"));
    assert_eq!(rows.iter().map(|r| r[0]).collect::<Vec<_>>(), [0.0, 0.05]);
}

/// A plant that discards or fails a step, or refuses its inputs (as an FMU refuses a value
/// outside its range), ends the flight as lost control, the sentence naming the plant and its
/// reason; exit 0. Inputs refused at t_{k+1} end it at t_k, the last row (harness/README.md:
/// the two FMUs hold no consistent point at t_{k+1}).
#[test]
fn plant_discard_error_or_refusal_ends_the_run_as_lost_control_with_exit_0() {
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    for (fail, discard_at, t_reached, said) in [
        ((-1.0, "ERROR"), 0.3, 0.3, "plant discarded the step"),
        ((0.2, "ERROR"), -1.0, 0.2, "plant failed the step"),
        (
            (0.3, "REFUSE_INPUTS"),
            -1.0,
            0.29,
            "plant refused its inputs at t = 0.3 s",
        ),
    ] {
        let case = tempfile::tempdir().unwrap();
        let plant = stand_in_plant(case.path(), fail, discard_at);
        let (r, json) = run_m1(case.path(), &plant, &controller, "1");
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let m1 = &json["runs"]["M1"];
        assert_eq!(m1["stable"], false);
        assert_eq!(m1["t_reached"].as_f64().unwrap(), t_reached);
        let sentence = m1["lost_control"].as_str().unwrap();
        let why = ["discard_at reached", "fail_at reached"][usize::from(discard_at < 0.0)];
        assert!(
            sentence.contains(said) && sentence.contains(why),
            "{sentence}"
        );
        let (_, rows) = read_csv(&case.path().join("results/M1.csv"));
        assert_eq!(rows.last().unwrap()[0], t_reached);
        assert_eq!(rows.len(), (t_reached * 100.0).round() as usize + 1);
        assert!(String::from_utf8_lossy(&r.stdout).contains("lost control"));
    }
}

/// A plant answering `fmi2Fatal` is a broken FMU, not a lost flight, and no other method can
/// fly it (FMI 2.0 §2.1.3): `ghv run` ends with its error, exit 1 and not a signal (the
/// stand-in aborts the process on any call after its fatal step, `fmi2FreeInstance` too).
#[test]
fn a_fatal_plant_ends_the_run_with_its_error() {
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    let vars = stand_in_variables();
    let plant = build_hold_failing(dir.path(), "FatalPlant", (0.05, "FATAL"), &vars, &[]);
    let args = ["--method", "both", "--t-end", "0.2", "--step", "0.01"];
    let (r, _) = run_in(&dir.path().join("results"), &plant, &controller, &args);
    assert_eq!(r.status.code(), Some(1), "{r:?}");
    assert_one_error_line(&r, &["M1 plant", "returned fmi2Fatal", "fail_at reached"]);
}

#[test]
fn stand_in_plant_held_at_trim_flies_to_the_end() {
    // The same stand-in without a failure: the run is stable and reaches t_end, so the
    // lost-control verdicts above come from the failures, not from the stand-in itself.
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    let plant = stand_in_plant(dir.path(), (-1.0, "ERROR"), -1.0);
    let (r, json) = run_m1(dir.path(), &plant, &controller, "0.5");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(json["runs"]["M1"]["stable"], true);
    assert_eq!(json["runs"]["M1"]["t_reached"], 0.5);
}

/// A plant with an output named as a controller output the summary reads (`V_star`, the
/// filtered command) would have its column read as the controller's, and the tracking claim
/// judged on it: refused before anything is flown or written.
#[test]
fn a_plant_output_in_the_place_of_a_controller_output_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    let mut vars = reals(&stand_in_variables());
    vars.push(("V_star", "output", "Real", 7.0));
    let plant = build_hold_typed(dir.path(), "ShadowPlant", -1.0, -1.0, &vars, &[]);
    let out = dir.path().join("results");
    let (r, json) = run_in(
        &out,
        &plant,
        &controller,
        &["--method", "m1", "--t-end", "0.1"],
    );
    assert_eq!(r.status.code(), Some(1), "{r:?}");
    assert_one_error_line(
        &r,
        &["ShadowPlant has an output V_star", "from the controller"],
    );
    assert!(json.is_null());
    assert!(!out.join("M1.csv").exists());
}

/// Without `--V0`/`--h0` any plant flies at its own condition, even one off the paper's and
/// without those parameters, and `summary.json` records the condition flown.
#[test]
fn a_plant_flies_at_its_own_condition_when_none_is_asked() {
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    let mut vars = stand_in_variables();
    let v = vars.iter_mut().find(|(name, ..)| *name == "V").unwrap();
    v.2 += 0.5;
    let plant = build_hold(dir.path(), "OffPlant", -1.0, -1.0, &vars);
    let (r, json) = run_m1(dir.path(), &plant, &controller, "0.5");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(json["runs"]["M1"]["t_reached"], 0.5);
    assert_eq!(json["case"]["V0"], 3026.5);
    assert_eq!(json["case"]["h0"], 30_000.0);
}

/// A plant output named `t`, the time column's name, takes the plant's model identifier as
/// prefix, as a name both FMUs have does: no header names two columns alike.
#[test]
fn a_variable_named_like_the_time_column_is_prefixed() {
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    let mut vars = stand_in_variables();
    vars.push(("t", "output", 7.0));
    let plant = build_hold(dir.path(), "TimedPlant", -1.0, -1.0, &vars);
    let (r, _) = run_m1(dir.path(), &plant, &controller, "0.05");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (names, rows) = read_csv(&dir.path().join("results").join("M1.csv"));
    assert_eq!(names.iter().filter(|n| *n == "t").count(), 1, "{names:?}");
    let col = names.iter().position(|n| n == "TimedPlant.t").unwrap();
    assert!(rows.iter().all(|row| row[col] == 7.0));
    assert_eq!(rows.last().unwrap()[0], 0.05);
}

/// A plant without the parameters V0, h0 flies only at its own condition: asking another is
/// refused before anything is written, naming the parameter it lacks.
#[test]
fn another_condition_for_a_plant_without_v0_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    let plant = stand_in_plant(dir.path(), (-1.0, "ERROR"), -1.0);
    let out = dir.path().join("results");
    let (r, json) = run_in(
        &out,
        &plant,
        &controller,
        &["--method", "m1", "--V0", "3100"],
    );
    assert_one_error_line(
        &r,
        &[
            "started at V = 3026 m/s",
            "V0 = 3100 m/s",
            "no Real parameter V0",
        ],
    );
    assert_eq!(json, serde_json::Value::Null);
    assert!(!out.join("M1.csv").exists());
}

/// `ghv run --set` reaches the controller and is recorded; a huge `redesign_tolerance` skips
/// every due redesign, so the flight keeps its initial gain.
#[test]
fn run_sets_controller_parameters_and_records_them() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller) = pack(&dir.path().join("fmus"));
    let out = dir.path().join("results");
    let fmus = [
        "--plant",
        plant.to_str().unwrap(),
        "--controller",
        controller.to_str().unwrap(),
    ];
    let run = |extra: &[&str], out: &Path| {
        let mut args = vec!["run", "--method", "m1", "--t-end", "1", "--out"];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(&fmus);
        args.extend_from_slice(extra);
        run_ghv(GHV, args)
    };
    let r = run(&["--set", "redesign_tolerance=1e9"], &out);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["controller_parameters"]["redesign_tolerance"], "1e9");
    let m1 = &json["runs"]["M1"];
    // 100 steps, a redesign due at k = 1 … 99 (the outputs at t = 1 s follow step k = 99).
    assert_eq!(
        (m1["designs"].as_i64(), m1["designs_skipped"].as_i64()),
        (Some(1), Some(99))
    );

    let r = run(&[], &dir.path().join("defaults"));
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("defaults/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(json["controller_parameters"], serde_json::json!({}));
    assert_eq!(json["runs"]["M1"]["designs_skipped"].as_i64(), Some(0));

    // A mistake is found before anything is flown: the results of the run before stay.
    let before = std::fs::read(out.join("M1.csv")).unwrap();
    let refused = run(&["--set", "method=2"], &out);
    assert_one_error_line(&refused, &["--method"]);
    let unknown = run(&["--set", "no_such_parameter=1"], &out);
    assert_one_error_line(&unknown, &["no_such_parameter"]);
    let mistyped = run(&["--set", "redesign_every=x"], &out);
    assert_one_error_line(&mistyped, &["redesign_every"]);
    // Refused by the FMU itself (outside its range): still before the CSV is created.
    let out_of_range = run(&["--set", "alpha_id=-1"], &out);
    let line = assert_one_error_line(&out_of_range, &["starting M1", "alpha_id"]);
    assert!(!line.contains("rows so far"), "{line}");
    // A slip names the parameter meant, never a variable no --set can set (the output
    // `alpha` is closer to `alpha_di` than `alpha_id` is); a parameter of one FMU given to
    // the other's option names the right option.
    let slip = run(&["--set", "redesign_tolerence=1e-6"], &out);
    assert_one_error_line(&slip, &["did you mean redesign_tolerance?"]);
    let slip = run(&["--set-plant", "alpha_di=0.01"], &out);
    let line = assert_one_error_line(&slip, &["ElasticGHV has no variable alpha_di"]);
    assert!(!line.contains("did you mean alpha?"), "{line}");
    let plant_side = run(&["--set", "C_Pde=0"], &out);
    assert_one_error_line(&plant_side, &["--set-plant C_Pde=VALUE"]);
    let controller_side = run(&["--set-plant", "alpha_id=0.01"], &out);
    assert_one_error_line(&controller_side, &["--set alpha_id=VALUE"]);
    let method = run(&["--set-plant", "method=2"], &out);
    assert_one_error_line(&method, &["chosen by --method"]);
    // A plant constant no design copes with: the failure names the constant set.
    let undesignable = run(&["--set-plant", "Iyy=1e-300"], &out);
    assert_one_error_line(
        &undesignable,
        &[
            "starting M1 with --set-plant Iyy=1e-300",
            "initial design failed",
        ],
    );
    for (set, needle) in [("V0=3100", "--V0"), ("throttle=0.1", "is an input")] {
        let refused = run(&["--set-plant", set], &out);
        assert_one_error_line(&refused, &[needle]);
    }
    assert!(std::fs::read(out.join("M1.csv")).unwrap() == before);
}

/// `--set-plant` sets a plant parameter before the plant trims: without the hinge force
/// (`C_Pde = 0`) nothing forces the bending modes, so from their trim at rest they never
/// move, and summary.json records the setting.
#[test]
fn run_sets_plant_parameters_and_records_them() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, controller) = pack(&dir.path().join("fmus"));
    let out = dir.path().join("results");
    let mut args: Vec<&str> = "run --method M1 --t-end 2 --set-plant C_Pde=0"
        .split(' ')
        .collect();
    for (option, path) in [
        ("--plant", &plant),
        ("--controller", &controller),
        ("--out", &out),
    ] {
        args.extend([option, path.to_str().unwrap()]);
    }
    let r = run_ghv(GHV, args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["plant_parameters"], serde_json::json!({"C_Pde": "0"}));
    let m1 = &json["runs"]["M1"];
    assert_eq!(m1["stable"], true);
    for key in ["eta_max", "eta_vibration_rms"] {
        assert_eq!(m1[key], serde_json::json!([0.0, 0.0, 0.0]), "{key}");
    }
}

/// `--record` adds variables of either FMU after that FMU's outputs: the controller's
/// identified model (locals A_hat_ij, starting at A0_ij and moving as it learns), its measured
/// V (prefixed, as the plant has a V too: the plant's V of the row before, held over the step
/// that ended, as the row is read before the inputs are set), a plant parameter; an output
/// asked for is not repeated.
/// A name that is ambiguous, unknown or empty is refused before anything is flown.
#[test]
fn run_records_the_variables_asked_for_beside_every_output() {
    let p = packed();
    let asked = "A_hat_12,AdaptivePIF.V,designs,AdaptivePIF.A0_12,omega1,A_hat_12";
    let (r, json) = p.run(&["--method", "m1", "--t-end", "2", "--record", asked]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (names, rows) = read_csv(&p.out.join("M1.csv"));
    let mut want = vec!["t".to_owned()];
    want.extend(outputs(&p.plant));
    want.push("omega1".into());
    want.extend(outputs(&p.controller));
    want.extend(["A_hat_12", "AdaptivePIF.V", "AdaptivePIF.A0_12"].map(String::from));
    assert_eq!(names, want);
    let col = |name: &str| names.iter().position(|n| n == name).unwrap();
    let (a_hat, a0) = (col("A_hat_12"), col("AdaptivePIF.A0_12"));
    assert_eq!(rows[0][a_hat], rows[0][a0]);
    let last = rows.last().unwrap();
    assert!(last[a_hat] != last[a0], "A_hat_12 never moved");
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(
            row[col("AdaptivePIF.V")],
            rows[k.saturating_sub(1)][col("V")]
        );
        assert_eq!(row[col("omega1")], rows[0][col("omega1")]);
        assert_eq!(row[a0], rows[0][a0]);
    }
    assert!(rows[0][col("omega1")] > 0.0);
    // The drift the summary reports is the last row's.
    let drift = json["runs"]["M1"]["theta_drift_final"].as_f64().unwrap();
    assert_eq!(drift, last[col("theta_drift")]);
    assert!(drift > 0.0, "{drift}");

    let before = contents(&p.out);
    for (record, needles) in [
        ("V", &["both FMUs", "ElasticGHV.V", "AdaptivePIF.V"][..]),
        ("A0_12", &["both FMUs", "AdaptivePIF.A0_12"][..]),
        ("A_hat_21,B_hat_6", &["neither FMU", "B_hat_6"][..]),
        ("theta_drfit", &["did you mean theta_drift?"][..]),
        (
            "ElasticGHV.A_hat_12",
            &["ElasticGHV has no variable A_hat_12 (AdaptivePIF has it: AdaptivePIF.A_hat_12)"][..],
        ),
        (
            "AdaptivePIF.theta_drfit",
            &["did you mean AdaptivePIF.theta_drift?"][..],
        ),
        ("ElasticGHV.", &["empty name"][..]),
        ("A_hat_12,", &["empty name"][..]),
    ] {
        let (r, _) = p.run(&["--method", "m1", "--t-end", "0.1", "--record", record]);
        assert_one_error_line(&r, needles);
        assert!(
            contents(&p.out) == before,
            "--record {record} changed the folder"
        );
    }
}
