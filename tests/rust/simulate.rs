//! `ghv simulate` on the C lag FMU: the analytic solution, and every way an FMU can be broken.

use ghv_system_tests::{assert_one_error_line, build_lag, read_csv, run_ghv, LagVariant, LAG_XML};
use std::path::Path;

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");

fn simulate(fmu: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["simulate".to_string(), fmu.display().to_string()];
    args.extend(["--out".to_string(), out.display().to_string()]);
    args.extend(extra.iter().map(|s| s.to_string()));
    run_ghv(GHV, args)
}

/// y(t) of y' = (u − y)/τ from y(0) = y0 under a piecewise-constant u given as (t_i, u_i).
fn analytic(t: f64, tau: f64, y0: f64, u: &[(f64, f64)]) -> f64 {
    let mut y = y0;
    for (i, &(ti, ui)) in u.iter().enumerate() {
        let t_next = u.get(i + 1).map_or(f64::INFINITY, |&(tn, _)| tn);
        if t <= ti {
            break;
        }
        let dt = t.min(t_next) - ti;
        y = ui + (y - ui) * (-dt / tau).exp();
    }
    y
}

#[test]
fn lag_follows_its_analytic_solution_under_held_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let (tau, y0) = (0.3, 0.5);
    let u = [(0.0, 1.0), (0.5, -2.0), (0.73, 0.25)];
    let input = dir.path().join("u.csv");
    let text: String = std::iter::once("time,u\n".to_string())
        .chain(u.iter().map(|(t, v)| format!("{t},{v}\n")))
        .collect();
    std::fs::write(&input, text).unwrap();
    let out = dir.path().join("out.csv");
    let (t_end, h) = (1.2f64, 0.01f64);
    let r = simulate(
        &fmu,
        &out,
        &[
            "--set",
            &format!("tau={tau}"),
            "--set",
            &format!("y0={y0}"),
            "--input",
            input.to_str().unwrap(),
            "--t-end",
            &t_end.to_string(),
            "--step",
            &h.to_string(),
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["time", "y"]);
    assert_eq!(rows.len(), (t_end / h).round() as usize + 1);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], k as f64 * h, "communication points are k·h");
        let exact = analytic(row[0], tau, y0, &u);
        assert!(
            (row[1] - exact).abs() <= 1e-6,
            "t={} y={} exact={exact}",
            row[0],
            row[1]
        );
    }
}

#[test]
fn default_experiment_sets_the_grid() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("out.csv");
    let r = simulate(&fmu, &out, &["--set", "y0=1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (_, rows) = read_csv(&out);
    // lag.xml: stopTime 2, stepSize 0.01; u = 0 so y = e^(−t/τ) with τ = 1.
    assert_eq!(rows.len(), 201);
    let last = rows.last().unwrap();
    assert_eq!(last[0], 2.0);
    assert!((last[1] - (-2.0f64).exp()).abs() < 1e-12);
}

#[test]
fn unknown_extra_elements_and_attributes_are_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML
        .replace(
            "<ModelVariables>",
            "<FutureThing level=\"3\"><Deep/></FutureThing>\n  <ModelVariables>",
        )
        .replace("name=\"u\"", "name=\"u\" vendorHint=\"fast\"");
    assert_ne!(xml, LAG_XML);
    let fmu = build_lag(
        dir.path(),
        &LagVariant {
            xml: Some(xml),
            ..Default::default()
        },
    );
    let r = simulate(&fmu, &dir.path().join("o.csv"), &["--t-end", "0.1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}

#[test]
fn truncated_archive_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let bytes = std::fs::read(&fmu).unwrap();
    std::fs::write(&fmu, &bytes[..bytes.len() / 2]).unwrap();
    let r = simulate(&fmu, &dir.path().join("o.csv"), &[]);
    assert_one_error_line(&r, &["Lag.fmu", "zip"]);
}

#[test]
fn wrong_fmi_version_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"");
    let fmu = build_lag(
        dir.path(),
        &LagVariant {
            xml: Some(xml),
            ..Default::default()
        },
    );
    let r = simulate(&fmu, &dir.path().join("o.csv"), &[]);
    assert_one_error_line(&r, &["fmiVersion=\"3.0\""]);
}

#[test]
fn missing_required_attribute_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML.replace("name=\"y\" valueReference=\"1\"", "name=\"y\"");
    assert_ne!(xml, LAG_XML);
    let fmu = build_lag(
        dir.path(),
        &LagVariant {
            xml: Some(xml),
            ..Default::default()
        },
    );
    let r = simulate(&fmu, &dir.path().join("o.csv"), &[]);
    assert_one_error_line(&r, &["valueReference", "\"y\""]);
}

#[test]
fn missing_binary_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(
        dir.path(),
        &LagVariant {
            omit_binary: true,
            ..Default::default()
        },
    );
    let r = simulate(&fmu, &dir.path().join("o.csv"), &[]);
    assert_one_error_line(&r, &["binaries/linux64/Lag.so"]);
}

#[test]
fn missing_symbol_is_one_error_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(
        dir.path(),
        &LagVariant {
            omit_do_step: true,
            ..Default::default()
        },
    );
    let r = simulate(&fmu, &dir.path().join("o.csv"), &[]);
    assert_one_error_line(&r, &["fmi2DoStep"]);
}

#[test]
fn error_status_mid_run_keeps_the_rows_computed_before_it() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    let r = simulate(
        &fmu,
        &out,
        &["--set", "fail_at=0.5", "--set", "y0=1", "--step", "0.1"],
    );
    assert_one_error_line(&r, &["fmi2Error", "fail_at reached", "t = 0.5"]);
    let (_, rows) = read_csv(&out);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, (0..=5).map(|k| k as f64 * 0.1).collect::<Vec<_>>());
}

#[test]
fn unwritable_output_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("no-such-dir/o.csv");
    let r = simulate(&fmu, &out, &[]);
    assert_one_error_line(&r, &["cannot write", "no-such-dir/o.csv"]);
}

#[test]
fn unknown_or_unsettable_variables_are_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    assert_one_error_line(&simulate(&fmu, &out, &["--set", "gain=2"]), &["gain"]);
    assert_one_error_line(&simulate(&fmu, &out, &["--set", "y=2"]), &["y is output"]);
    assert_one_error_line(&simulate(&fmu, &out, &["--set", "tau=x"]), &["tau"]);
    assert_one_error_line(
        &simulate(&dir.path().join("none.fmu"), &out, &[]),
        &["none.fmu"],
    );
}
