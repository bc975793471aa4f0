//! Another flight condition: the plant's V0, h0 moved off the paper's, and the controller's
//! trim point and initial model taken from the plant's trim values (README, "Using the FMUs in
//! another master"), as `ghv run --V0 --h0` does.

use fmi2_export::{Model, Value};
use ghv_controller::fmu::Controller;
use ghv_harness::connect::{trim_copies, TRIM_RENAMED};
use ghv_harness::model_description::ModelDescription;
use ghv_harness::pack;
use ghv_plant::fmu::{Plant, VR_H0, VR_V0};
use ghv_system_tests::{read_csv, run_ghv};
use std::path::Path;

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");

/// (V0 m/s, h0 m): 74 m/s faster and 1 km higher than the paper's.
const CONDITION: (f64, f64) = (3100.0, 31_000.0);

fn summary_of(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn real(value: Value) -> f64 {
    match value {
        Value::Real(x) => x,
        other => panic!("{other:?}"),
    }
}

/// The copies `ghv run` makes, resolved on the committed model descriptions.
fn copies() -> ghv_harness::connect::Links {
    let plant = ModelDescription::parse(pack::PLANT.xml).unwrap();
    let controller = ModelDescription::parse(pack::CONTROLLER.xml).unwrap();
    trim_copies(&plant, &controller)
}

/// Controller-spec §1: the controller's defaults are the plant's trim and linearisation at
/// the paper's condition, so copying them there changes nothing; every trim value (but q, 0
/// at any trim) and all 35 entries of A0, B0 are copied. Both sides come from `ghv_plant`'s
/// trim and linearisation, so this checks the wiring (names, value references, the copy
/// list); the values against the spec's are checked in `fmu-controller/src/defaults.rs`.
#[test]
fn controller_defaults_are_the_plants_trim_values_at_the_papers_condition() {
    let links = copies();
    assert_eq!(
        links.names.len(),
        TRIM_RENAMED.len() + 35,
        "{:?}",
        links.names
    );
    let mut plant = Plant::instantiate().unwrap();
    plant.compute_initial_values().unwrap();
    let controller = Controller::instantiate().unwrap();
    for ((name, from), to) in links.names.iter().zip(&links.src_vrs).zip(&links.vrs) {
        let (p, c) = (plant.get(*from).unwrap(), controller.get(*to).unwrap());
        assert_eq!(real(p), real(c), "{name}");
    }
    // At another condition the same copies move the controller's model.
    let mut there = Plant::instantiate().unwrap();
    there.set(VR_V0, Value::Real(CONDITION.0)).unwrap();
    there.set(VR_H0, Value::Real(CONDITION.1)).unwrap();
    there.compute_initial_values().unwrap();
    let moved = links
        .src_vrs
        .iter()
        .filter(|vr| real(there.get(**vr).unwrap()) != real(plant.get(**vr).unwrap()))
        .count();
    assert!(
        moved > 20,
        "only {moved} copied values depend on the condition"
    );
}

/// `ghv run --V0 3100 --h0 31000` (the paper's steps, 200 s): M1 keeps control and tracks as
/// at the paper's condition (errors < 1 % of the commanded value, gone at the end), from the
/// controller's trim at the plant's.
#[test]
#[cfg_attr(debug_assertions, ignore = "a 200 s flight: use --release")]
fn another_condition_is_flown_under_control_and_tracked() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("condition");
    let (v0, h0) = CONDITION;
    let r = run_ghv(
        GHV,
        [
            "run",
            "--method",
            "m1",
            "--V0",
            &v0.to_string(),
            "--h0",
            &h0.to_string(),
            "--t-end",
            "200",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    assert!(!stderr.contains("not the plant's trim"), "{stderr}");
    let summary = summary_of(&out);
    let case = &summary["case"];
    assert_eq!(
        (case["V0"].as_f64(), case["h0"].as_f64()),
        (Some(v0), Some(h0))
    );
    let (dv, dh) = (case["dv"].as_f64().unwrap(), case["dh"].as_f64().unwrap());
    let m1 = &summary["runs"]["M1"];
    let num = |key: &str| m1[key].as_f64().unwrap();
    assert_eq!(m1["stable"], true, "{m1}");
    assert_eq!(num("t_reached"), 200.0);
    assert!(num("v_err_max_pct_of_value") < 1.0, "{m1}");
    assert!(num("h_err_max_pct_of_value") < 1.0, "{m1}");
    assert!(num("v_err_final").abs() < 1e-3 * dv, "{m1}");
    assert!(num("h_err_final").abs() < 1e-3 * dh, "{m1}");
    assert!(num("alpha_eff_min_deg") >= -2.0 && num("alpha_eff_max_deg") <= 2.0);
    assert_eq!(num("designs_rejected"), 0.0);
    let (header, rows) = read_csv(&out.join("M1.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (first, last) = (&rows[0], rows.last().unwrap());
    assert_eq!((first[col("V")], first[col("h")]), (v0, h0), "plant trim");
    assert_eq!(
        (first[col("V_star")], first[col("h_star")]),
        (v0, h0),
        "controller trim"
    );
    assert!((last[col("V")] - (v0 + dv)).abs() < 0.01 * dv);
    assert!((last[col("h")] - (h0 + dh)).abs() < 0.01 * dh);
}

/// The paper's trim point and model (`ghv linearize --controller-params` at its defaults)
/// forced with `--set` at the other condition: `--set` wins over the copies, and without the
/// plant's values the vehicle is lost within 2 s, as the reviewer saw in FMPy.
#[test]
#[cfg_attr(debug_assertions, ignore = "a closed-loop run: use --release")]
fn the_papers_controller_parameters_at_another_condition_lose_the_vehicle() {
    let params = run_ghv(GHV, ["linearize", "--controller-params"]);
    assert!(params.status.success());
    let lines = String::from_utf8(params.stdout).unwrap();
    assert!(lines.lines().any(|l| l == "V_trim=3026"), "{lines}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stale");
    let (v0, h0) = CONDITION;
    let mut args = vec![
        "run".to_string(),
        "--method=m1".into(),
        format!("--V0={v0}"),
        format!("--h0={h0}"),
        "--t-end=10".into(),
        format!("--out={}", out.display()),
    ];
    args.extend(lines.lines().map(|l| format!("--set={l}")));
    let r = run_ghv(GHV, &args);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    // Flown as asked, but said, once for each trim value the plant does not share.
    // Each names what moves the plant's trim instead.
    for (set, plant, instead) in [
        ("V_trim=3026", format!("V0 = {v0} m/s"), "--V0 and --h0"),
        ("h_trim=30000", format!("h0 = {h0} m"), "--V0 and --h0"),
        (
            "alpha_trim=",
            "trim_alpha = ".to_string(),
            "at its flight condition",
        ),
    ] {
        let warning = format!("warning: --set {set}");
        let lines: Vec<_> = stderr.lines().filter(|l| l.contains(&warning)).collect();
        assert_eq!(lines.len(), 1, "{warning}: {stderr}");
        let said = format!("is not the plant's trim ({plant}");
        assert!(
            lines[0].contains(&said) && lines[0].contains(instead),
            "{}",
            lines[0]
        );
    }
    assert!(
        !stderr.contains("--set gamma_trim="),
        "0 at both conditions: {stderr}"
    );
    let summary = summary_of(&out);
    assert_eq!(summary["controller_parameters"]["V_trim"], "3026");
    let m1 = &summary["runs"]["M1"];
    assert_eq!(m1["stable"], false, "{m1}");
    assert!(m1["t_reached"].as_f64().unwrap() < 2.0, "{m1}");
}

/// A flight-path angle the controller is told to ignore: the warning names the plant's
/// `gamma0` as what moves the controller's copy, not `--V0`/`--h0`.
#[test]
#[cfg_attr(debug_assertions, ignore = "a closed-loop run: use --release")]
fn a_trim_angle_set_against_the_plants_names_gamma0() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gamma");
    let r = run_ghv(
        GHV,
        [
            "run",
            "--method=m1",
            "--t-end=0.1",
            "--set-plant=gamma0=0.0005",
            "--set=gamma_trim=0",
            &*format!("--out={}", out.display()),
        ],
    );
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    let line = stderr
        .lines()
        .find(|l| {
            l.contains("warning: --set gamma_trim=0 is not the plant's trim (gamma0 = 0.0005")
        })
        .unwrap_or_else(|| panic!("{stderr}"));
    assert!(line.contains("--set-plant gamma0=VALUE chooses"), "{line}");
    assert!(!line.contains("--V0"), "{line}");
}
