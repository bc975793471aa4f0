//! The paper's case as a regression test: `ghv run` with no case options (+300 m/s, +3660 m
//! from the trim at Mach 10, 30 km, 400 s, 10 ms, M1 and M2) through both FMUs, checked against
//! the paper's claims (section VII) and the controller spec's M2 outcome.

use ghv_system_tests::{read_csv, run_ghv};

#[path = "../reference/reference.rs"]
mod reference;
use reference::assert_matches_reference;

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");

/// When M2 and M2b lose the vehicle (controller-spec §4: ≈ 0.8 s, about 2 s), and how far from
/// that a run may be (s).
const M2_LOST_S: (f64, f64) = (0.8, 0.15);
const M2B_LOST_S: (f64, f64) = (2.0, 0.3);

/// Asserts that `run` of `summary` lost control (and says why) within `tolerance` of
/// `expected` (s), its CSV ending there.
fn assert_lost_at(
    summary: &serde_json::Value,
    out: &std::path::Path,
    run: &str,
    (expected, tolerance): (f64, f64),
) {
    let r = &summary["runs"][run];
    assert_eq!(r["stable"], false, "{run}: {r}");
    assert!(r["lost_control"].is_string(), "{run}: {r}");
    let t = r["t_reached"].as_f64().unwrap();
    assert!(
        (t - expected).abs() <= tolerance,
        "{run} lost at {t} s; expected {expected} ± {tolerance} s"
    );
    let (_, rows) = read_csv(&out.join(format!("{run}.csv")));
    assert_eq!(rows.last().unwrap()[0], t);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a 400 s flight: use --release")]
fn paper_case_holds_the_papers_claims() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper");
    let r = run_ghv(GHV, ["run", "--out", out.to_str().unwrap()]);
    // Losing M2 is an outcome of the run, not an error of the command.
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let case = &summary["case"];
    let (dv, dh) = (case["dv"].as_f64().unwrap(), case["dh"].as_f64().unwrap());
    assert_eq!(
        (dv, dh, case["t_end"].as_f64().unwrap()),
        (300.0, 3660.0, 400.0)
    );
    let num = |run: &str, key: &str| summary["runs"][run][key].as_f64().unwrap();

    // M1: stable for the whole flight, tracking error < 1 % of the commanded value, errors
    // gone (< 0.1 % of the step) at the end; α_r within ±2° throughout (issue 4) and so is
    // α_eff, the angle plant spec §9 bounds.
    assert_eq!(summary["runs"]["M1"]["stable"], true);
    assert_eq!(num("M1", "t_reached"), 400.0);
    assert!(num("M1", "v_err_max_pct_of_value") < 1.0);
    assert!(num("M1", "h_err_max_pct_of_value") < 1.0);
    assert!(num("M1", "v_err_final").abs() < 1e-3 * dv);
    assert!(num("M1", "h_err_final").abs() < 1e-3 * dh);
    for (min, max) in [
        ("alpha_min_deg", "alpha_max_deg"),
        ("alpha_eff_min_deg", "alpha_eff_max_deg"),
    ] {
        let (lo, hi) = (num("M1", min), num("M1", max));
        assert!(lo >= -2.0 && hi <= 2.0, "{min} {lo}, {max} {hi}");
    }
    assert_eq!(num("M1", "designs_rejected"), 0.0);
    let (header, rows) = read_csv(&out.join("M1.csv"));
    assert_eq!(header[0], "t");
    assert_eq!(rows.len(), 40_001);
    // The flight through the FMUs against the independent reference, as the plain-Rust loop
    // of fmu-controller/tests/closed_loop.rs is: a fault on the FMU path alone shows here.
    let column = |name: &str| {
        let j = header.iter().position(|h| h == name).unwrap();
        rows.iter().map(move |r| r[j])
    };
    let elevon_deg = || column("elevon_cmd").map(f64::to_degrees);
    assert_matches_reference(&[
        ("v_err_max", num("M1", "v_err_max")),
        ("h_err_max", num("M1", "h_err_max")),
        ("alpha_min_deg", num("M1", "alpha_min_deg")),
        ("alpha_max_deg", num("M1", "alpha_max_deg")),
        (
            "throttle_max",
            column("throttle_cmd").fold(f64::MIN, f64::max),
        ),
        ("elevon_min_deg", elevon_deg().fold(f64::MAX, f64::min)),
        ("elevon_max_deg", elevon_deg().fold(f64::MIN, f64::max)),
    ]);

    // M2: lost, and reported so, at about 0.8 s.
    assert_lost_at(&summary, &out, "M2", M2_LOST_S);

    // The claims table: every claim the paper makes holds but the throttle's smoothness,
    // which the 0.79 s both flew cannot decide (M2's throttle sits at its limit).
    let verdicts: Vec<(&str, &str)> = summary["claims"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["claim"].as_str().unwrap(), c["verdict"].as_str().unwrap()))
        .collect();
    assert_eq!(verdicts.len(), 7);
    for (claim, verdict) in &verdicts {
        let expected = if claim.starts_with("M1's throttle") {
            "inconclusive"
        } else {
            "holds"
        };
        assert_eq!(*verdict, expected, "{claim}");
    }
    assert!(out.join("fig05_velocity_altitude.png").is_file());
    // On its way M2's plant leaves the aerodynamic fits, and the warning says whose flight it
    // is in; M1's never does.
    let stderr = String::from_utf8_lossy(&r.stderr);
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("left the range"))
        .collect();
    assert_eq!(warnings.len(), 1, "{stderr}");
    assert!(
        warnings[0].starts_with("ghv: warning: M2 plant at t = "),
        "{stderr}"
    );
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a closed-loop run: use --release")]
fn unoptimised_design_loses_the_vehicle_at_about_2_s() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m2b");
    let r = run_ghv(
        GHV,
        [
            "run",
            "--method",
            "m2b",
            "--t-end",
            "10",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_lost_at(&summary, &out, "M2b", M2B_LOST_S);
}
