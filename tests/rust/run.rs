//! `ghv pack` and `ghv run` on this project's two FMUs (built by `cargo build --release
//! --workspace`, which puts their libraries beside the CLI binary).

use ghv_plant::state::{ALPHA, ELEVON, ETA, GAMMA, H, Q, THROTTLE, V};
use ghv_system_tests::{
    assert_one_error_line, build_hold, build_lag, read_csv, run_ghv, LagVariant,
};
use std::path::Path;

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");

/// The keys of a run in `summary.json`, interfaces §3.
const RUN_KEYS: [&str; 25] = [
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
    "throttle_hf_rms",
    "elevon_hf_rms_deg",
    "kappa_X_max",
    "designs",
    "designs_rejected",
    "designs_skipped",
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
        }
    }
    assert_eq!(runs["M1"]["method"], "robust");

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

#[test]
fn run_with_an_unconnectable_fmu_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let lag = build_lag(dir.path(), &LagVariant::default());
    let (_, controller) = pack(&dir.path().join("fmus"));
    let r = run_ghv(
        GHV,
        [
            "run",
            "--t-end",
            "0.1",
            "--plant",
            lag.to_str().unwrap(),
            "--controller",
            controller.to_str().unwrap(),
            "--out",
            dir.path().join("o").to_str().unwrap(),
        ],
    );
    assert_one_error_line(&r, &["connection", "Lag has no variable V"]);
}

#[test]
fn plant_fmu_alone_holds_its_trim() {
    // With its inputs at their start values (the trim), the plant stays at 3026 m/s, 30 km.
    let dir = tempfile::tempdir().unwrap();
    let (plant, _) = pack(dir.path());
    let out = dir.path().join("plant.csv");
    let r = run_ghv(
        GHV,
        [
            "simulate",
            plant.to_str().unwrap(),
            "--t-end",
            "1",
            "--step",
            "0.01",
            "--out",
            out.to_str().unwrap(),
        ],
    );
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

/// A stand-in plant that holds the real plant's trim and fails or discards at a set time.
fn stand_in_plant(dir: &Path, fail_at: f64, discard_at: f64) -> std::path::PathBuf {
    let p = ghv_plant::params::Params::default();
    let t = ghv_plant::trim::trim(&p, 3026.0, 30_000.0, 0.0).unwrap();
    let out = |name, i: usize| (name, "output", t.x[i]);
    let vars = [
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
    ];
    build_hold(dir, "StandInPlant", fail_at, discard_at, &vars)
}

fn run_m1(
    dir: &Path,
    plant: &Path,
    controller: &Path,
    t_end: &str,
) -> (std::process::Output, serde_json::Value) {
    let out = dir.join("results");
    let r = run_ghv(
        GHV,
        [
            "run",
            "--method",
            "m1",
            "--t-end",
            t_end,
            "--step",
            "0.01",
            "--plant",
            plant.to_str().unwrap(),
            "--controller",
            controller.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let json = std::fs::read_to_string(out.join("summary.json"))
        .map(|s| serde_json::from_str(&s).unwrap())
        .unwrap_or(serde_json::Value::Null);
    (r, json)
}

#[test]
fn plant_discard_or_error_ends_the_run_as_lost_control_with_exit_0() {
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    for (fail_at, discard_at, status, why) in [
        (-1.0, 0.3, "discarded", "discard_at reached"),
        (0.2, -1.0, "failed", "fail_at reached"),
    ] {
        let case = tempfile::tempdir().unwrap();
        let plant = stand_in_plant(case.path(), fail_at, discard_at);
        let (r, json) = run_m1(case.path(), &plant, &controller, "1");
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let m1 = &json["runs"]["M1"];
        assert_eq!(m1["stable"], false);
        let t_fail = fail_at.max(discard_at);
        assert_eq!(m1["t_reached"].as_f64().unwrap(), t_fail);
        let sentence = m1["lost_control"].as_str().unwrap();
        assert!(
            sentence.contains("plant") && sentence.contains(status) && sentence.contains(why),
            "{sentence}"
        );
        let (_, rows) = read_csv(&case.path().join("results/M1.csv"));
        assert_eq!(rows.last().unwrap()[0], t_fail);
        assert!(String::from_utf8_lossy(&r.stdout).contains("lost control"));
    }
}

#[test]
fn stand_in_plant_held_at_trim_flies_to_the_end() {
    // The same stand-in without a failure: the run is stable and reaches t_end, so the
    // lost-control verdicts above come from the failures, not from the stand-in itself.
    let dir = tempfile::tempdir().unwrap();
    let (_, controller) = pack(&dir.path().join("fmus"));
    let plant = stand_in_plant(dir.path(), -1.0, -1.0);
    let (r, json) = run_m1(dir.path(), &plant, &controller, "0.5");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(json["runs"]["M1"]["stable"], true);
    assert_eq!(json["runs"]["M1"]["t_reached"], 0.5);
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
    assert!(std::fs::read(out.join("M1.csv")).unwrap() == before);
}
