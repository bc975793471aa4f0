//! The paper's case as a regression test: `ghv run` with no case options (+300 m/s, +3660 m
//! from the trim at Mach 10, 30 km, 400 s, 10 ms, M1 and M2) through both FMUs, checked against
//! the paper's claims (section VII) and the controller spec's M2 outcome.

use ghv_controller::defaults::initial_model;
use ghv_controller::design::{design, design_system, Method, RankOneSettings, Start, PAPER_POLES};
use ghv_system_tests::{read_csv, run_ghv};
use nalgebra::DMatrix;
use pole_placement::{eigenvalues, max_pole_error};

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");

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
    // gone (< 0.1 % of the step) at the end, |α_r| ≤ 2° throughout.
    assert_eq!(summary["runs"]["M1"]["stable"], true);
    assert_eq!(num("M1", "t_reached"), 400.0);
    assert!(num("M1", "v_err_max_pct_of_value") < 1.0);
    assert!(num("M1", "h_err_max_pct_of_value") < 1.0);
    assert!(num("M1", "v_err_final").abs() < 1e-3 * dv);
    assert!(num("M1", "h_err_final").abs() < 1e-3 * dh);
    assert!(num("M1", "alpha_min_deg") >= -2.0 && num("M1", "alpha_max_deg") <= 2.0);
    assert_eq!(num("M1", "designs_rejected"), 0.0);
    let (header, rows) = read_csv(&out.join("M1.csv"));
    assert_eq!(header[0], "t");
    assert_eq!(rows.len(), 40_001);

    // M2: lost (and reported so) or visibly rougher controls than M1.
    let m2_lost = summary["runs"]["M2"]["stable"] == false;
    if m2_lost {
        assert!(summary["runs"]["M2"]["lost_control"].is_string());
        assert!(num("M2", "t_reached") < 400.0);
    } else {
        assert!(num("M2", "elevon_hf_rms_deg") > num("M1", "elevon_hf_rms_deg"));
    }
    let (_, m2_rows) = read_csv(&out.join("M2.csv"));
    assert_eq!(
        *m2_rows.last().unwrap().first().unwrap(),
        num("M2", "t_reached")
    );
    assert!(out.join("fig05_velocity_altitude.png").is_file());
}

/// Both methods place the same nine poles on the rigid model (the initial A0, B0): they differ
/// only in the eigenvectors, which is the paper's comparison.
#[test]
fn m1_and_m2_place_the_same_poles_on_the_rigid_model() {
    let m = initial_model().unwrap();
    let (a_s, b_s) = design_system(&m.a0, &m.b0);
    let mut kappas = Vec::new();
    for method in [Method::Robust, Method::RankOne] {
        let d = design(
            method,
            &m.a0,
            &m.b0,
            &PAPER_POLES,
            &RankOneSettings::default(),
            Start::Cold,
        )
        .unwrap();
        let k_s = DMatrix::from_column_slice(2, 9, d.k_s.as_slice());
        let closed = eigenvalues(&(&a_s - &b_s * k_s)).unwrap();
        // M2's κ₂(X) ≈ 1e9 leaves its computed eigenvalues good to about 1e-6 only (spec §4).
        let err = max_pole_error(&closed, &PAPER_POLES);
        assert!(err < 1e-4, "{method:?}: closed-loop poles off by {err:e}");
        kappas.push(d.kappa);
    }
    assert!(kappas[1] > 100.0 * kappas[0], "κ₂: {kappas:?}");
}
