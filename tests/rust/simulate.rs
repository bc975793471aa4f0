//! `ghv simulate` on the C lag FMU: the analytic solution, and every way an FMU can be broken.

use ghv_system_tests::{
    assert_one_error_line, build_hold, build_hold_typed, build_lag, build_lag_with_xml, info_of,
    read_csv, run_ghv, LagVariant, LAG_XML,
};
use std::path::{Path, PathBuf};

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");
const NO_ARGS: &[&str] = &[];

fn simulate<S: AsRef<str>>(fmu: &Path, out: &Path, extra: &[S]) -> std::process::Output {
    let mut args = vec!["simulate".to_string(), fmu.display().to_string()];
    args.extend(["--out".to_string(), out.display().to_string()]);
    args.extend(extra.iter().map(|s| s.as_ref().to_string()));
    run_ghv(GHV, args)
}

/// `fmu` simulated in steps of 0.1 s (to 0.3 s unless `extra` says `--t-end`) under the input
/// table `table` (CSV text, written beside the FMU); the command's output and the result
/// CSV's path.
fn simulate_with_input(fmu: &Path, table: &str, extra: &[&str]) -> (std::process::Output, PathBuf) {
    let dir = fmu.parent().unwrap();
    let input = dir.join("in.csv");
    std::fs::write(&input, table).unwrap();
    let out = dir.join("o.csv");
    let mut args = vec!["--input", input.to_str().unwrap(), "--step", "0.1"];
    args.extend(extra);
    if !extra.contains(&"--t-end") {
        args.extend(["--t-end", "0.3"]);
    }
    (simulate(fmu, &out, &args), out)
}

/// `--set name=value` for each pair.
fn sets(pairs: &[(&str, f64)]) -> Vec<String> {
    pairs
        .iter()
        .flat_map(|(name, v)| ["--set".to_string(), format!("{name}={v}")])
        .collect()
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
    let mut args = sets(&[("tau", tau), ("y0", y0)]);
    args.extend(
        [
            "--input",
            input.to_str().unwrap(),
            "--t-end",
            &t_end.to_string(),
        ]
        .map(String::from),
    );
    args.extend(["--step".to_string(), h.to_string()]);
    let r = simulate(
        &fmu,
        &out,
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["time", "y"]);
    assert_eq!(rows.len(), (t_end / h).round() as usize + 1);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], k as f64 * h, "communication points are k·h");
        let exact = analytic(row[0], tau, y0, &u);
        assert!(
            // The lag steps exactly under a held input and the switches lie on the grid:
            // only rounding separates it from the analytic solution.
            (row[1] - exact).abs() <= 1e-12,
            "t={} y={} exact={exact}",
            row[0],
            row[1]
        );
    }
}

#[test]
fn start_time_and_tolerance_reach_the_slave() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    let mut args = vec!["simulate".to_string(), fmu.display().to_string()];
    args.extend(sets(&[("tau", 0.5), ("y0", 2.0), ("end_at", 1.35)]));
    args.extend(
        [
            "--start-time",
            "1",
            "--t-end",
            "3",
            "--step",
            "0.1",
            "--tolerance",
            "1e-7",
            "--out",
            out.to_str().unwrap(),
        ]
        .map(String::from),
    );
    let r = std::process::Command::new(GHV)
        .args(&args)
        .env("RUST_LOG", "fmu=info")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    assert!(stderr.contains("relative tolerance 1e-07"), "{stderr}");
    let (_, rows) = read_csv(&out);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    // From t_0 = 1 on k·h, until the slave ends at its own clock's 1.35 s.
    assert_eq!(times, [1.0, 1.1, 1.2, 1.3, 1.35]);
    for row in &rows {
        let exact = analytic(row[0] - 1.0, 0.5, 2.0, &[(0.0, 0.0)]);
        assert!(
            (row[1] - exact).abs() <= 1e-12,
            "t = {}: {} vs {exact}",
            row[0],
            row[1]
        );
    }

    let r = simulate(&fmu, &out, &["--tolerance", "-1"]);
    assert_one_error_line(&r, &["tolerance", "-1"]);
    let r = simulate(&fmu, &out, &["--start-time", "2", "--t-end", "1"]);
    assert_one_error_line(&r, &["t = 2 s", "stop time 1 s", "after the start"]);
    // Steps the doubles near t_0 cannot tell apart, and a span that overflows.
    let r = simulate(
        &fmu,
        &out,
        &[
            "--start-time",
            "1e6",
            "--t-end",
            "1000000.5",
            "--step",
            "1e-11",
        ],
    );
    assert_one_error_line(&r, &["below the time resolution", "1e-11 s"]);
    let r = simulate(
        &fmu,
        &out,
        &[
            "--start-time",
            "-1e308",
            "--t-end",
            "1e308",
            "--step",
            "1e307",
        ],
    );
    assert_one_error_line(&r, &["overflows"]);
    // `--stop-time` is `--t-end`, as fmusim and FMPy users write it.
    let r = simulate(&fmu, &out, &["--stop-time", "0.05", "--step", "0.01"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (_, rows) = read_csv(&out);
    assert_eq!(rows.last().unwrap()[0], 0.05);
    assert_eq!(rows.len(), 6);
}

#[test]
fn info_reads_the_description_without_loading_anything() {
    let dir = tempfile::tempdir().unwrap();
    let with = build_lag(dir.path(), &LagVariant::default());
    let text = info_of(GHV, &with);
    assert!(text.contains("Model         Lag\n"), "{text}");
    assert!(text.contains("Platforms     linux64\n"), "{text}");
    assert!(text.contains("Variables (6)\n"), "{text}");
    assert!(text
        .lines()
        .any(|l| l.starts_with("end_at ") && l.contains("parameter")));

    let other = tempfile::tempdir().unwrap();
    let without = build_lag(
        other.path(),
        &LagVariant {
            omit_binary: true,
            ..Default::default()
        },
    );
    // No binary is needed to read the description.
    assert!(info_of(GHV, &without).contains("Platforms     none\n"));

    // A linux64 folder without the model's binary (the archive's Lag.so is not Other.so), and
    // a unit that comes from a declared type.
    let third = tempfile::tempdir().unwrap();
    let xml = LAG_XML
        .replace("modelIdentifier=\"Lag\"", "modelIdentifier=\"Other\"")
        .replace(
            "<UnitDefinitions>",
            "<UnitDefinitions><Unit name=\"m\"/>",
        )
        .replace(
            "<LogCategories>",
            "<TypeDefinitions><SimpleType name=\"Length\"><Real unit=\"m\" min=\"-5\"/></SimpleType></TypeDefinitions><LogCategories>",
        )
        .replace(
            "initial=\"calculated\">\n      <Real/>",
            "initial=\"calculated\">\n      <Real declaredType=\"Length\"/>",
        );
    let other_id = build_lag_with_xml(third.path(), xml);
    let text = info_of(GHV, &other_id);
    assert!(
        text.contains("Platforms     linux64 (no binaries/linux64/Other.so)\n"),
        "{text}"
    );
    let y: Vec<&str> = text
        .lines()
        .find(|l| l.starts_with("y "))
        .unwrap()
        .split_whitespace()
        .collect();
    assert_eq!(y[..6], ["y", "output", "Real", "-", "m", "-5"], "{text}");
    let r = simulate(&other_id, &third.path().join("o.csv"), NO_ARGS);
    assert_one_error_line(
        &r,
        &[
            "no binary binaries/linux64/Other.so",
            "its binaries: linux64 (no binaries/linux64/Other.so)",
        ],
    );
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

/// `--out` in folders that do not exist yet: they are made, as `ghv run --out` makes its own.
#[test]
fn the_result_files_missing_folders_are_made() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("deep/er/out.csv");
    let r = simulate(&fmu, &out, &["--t-end", "0.1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(read_csv(&out).1.len(), 11);
}

/// A DefaultExperiment that cannot be stepped is named as the FMU's, with the options that
/// override it; a grid wholly asked for on the command line is not.
#[test]
fn an_unsteppable_default_experiment_is_named_as_the_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML.replace("stepSize=\"0.01\"", "stepSize=\"-0.01\"");
    let fmu = build_lag_with_xml(dir.path(), xml);
    let out = dir.path().join("o.csv");
    let r = simulate(&fmu, &out, NO_ARGS);
    let from_fmu = "(startTime, stopTime, stepSize from the FMU's DefaultExperiment; \
                    --start-time, --t-end and --step override it)";
    assert_one_error_line(&r, &["the step must be positive", from_fmu]);
    let asked = ["--step", "-0.01", "--t-end", "1", "--start-time", "0"];
    let r = simulate(&fmu, &out, &asked);
    let line = assert_one_error_line(&r, &["the step must be positive"]);
    assert!(!line.contains("DefaultExperiment"), "{line}");
    let r = simulate(&fmu, &out, &["--step", "0.01"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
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
    let fmu = build_lag_with_xml(dir.path(), xml);
    let r = simulate(&fmu, &dir.path().join("o.csv"), &["--t-end", "0.1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}

#[test]
fn truncated_archive_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let bytes = std::fs::read(&fmu).unwrap();
    std::fs::write(&fmu, &bytes[..bytes.len() / 2]).unwrap();
    let r = simulate(&fmu, &dir.path().join("o.csv"), NO_ARGS);
    assert_one_error_line(&r, &["Lag.fmu", "zip"]);
}

#[test]
fn wrong_fmi_version_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"");
    let fmu = build_lag_with_xml(dir.path(), xml);
    let r = simulate(&fmu, &dir.path().join("o.csv"), NO_ARGS);
    assert_one_error_line(&r, &["fmiVersion=\"3.0\""]);
}

/// A model description that is no well-formed XML (cut short, a tag left open, text that is
/// no XML), in `simulate` and in `info`: one error line naming the file and saying so.
#[test]
fn malformed_xml_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let cut = &LAG_XML[..LAG_XML.find("<ModelVariables>").unwrap() + 30];
    let open_tag = LAG_XML.replacen("</ModelVariables>", "", 1);
    for xml in [cut.to_string(), open_tag, "not xml at all".to_string()] {
        let fmu = build_lag_with_xml(dir.path(), xml.clone());
        let r = simulate(&fmu, &dir.path().join("o.csv"), NO_ARGS);
        assert_one_error_line(&r, &["Lag.fmu", "malformed modelDescription.xml"]);
        let r = run_ghv(GHV, ["info".as_ref(), fmu.as_os_str()]);
        assert_one_error_line(&r, &["Lag.fmu", "malformed modelDescription.xml"]);
    }
}

#[test]
fn missing_required_attribute_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML.replace("name=\"y\" valueReference=\"1\"", "name=\"y\"");
    let fmu = build_lag_with_xml(dir.path(), xml);
    let r = simulate(&fmu, &dir.path().join("o.csv"), NO_ARGS);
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
    let r = simulate(&fmu, &dir.path().join("o.csv"), NO_ARGS);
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
    let r = simulate(&fmu, &dir.path().join("o.csv"), NO_ARGS);
    assert_one_error_line(&r, &["fmi2DoStep"]);
}

/// An output that comes out NaN or infinite is written as it is, and the user is told once
/// per column, at its first such row; the run goes on and succeeds.
#[test]
fn a_non_finite_output_is_written_and_told_once() {
    let dir = tempfile::tempdir().unwrap();
    let vars = [
        ("poison", "local", "Real", f64::NAN),
        ("y", "output", "Real", 1.0),
        ("z", "output", "Real", 2.0),
    ];
    let fmu = build_hold_typed(
        dir.path(),
        "Poisoned",
        -1.0,
        -1.0,
        &vars,
        &[("poison", "y")],
    );
    let out = dir.path().join("o.csv");
    let r = simulate(&fmu, &out, &["--t-end", "0.3", "--step", "0.1"]);
    assert!(r.status.success(), "{r:?}");
    let stderr = String::from_utf8_lossy(&r.stderr);
    let told: Vec<&str> = stderr.lines().filter(|l| l.contains("is NaN")).collect();
    assert_eq!(told.len(), 1, "{stderr}");
    assert!(told[0].contains("at t = 0.1 s: y is NaN"), "{stderr}");
    assert!(!stderr.contains(" z is"), "{stderr}");
    let (header, rows) = read_csv(&out);
    let y = header.iter().position(|h| h == "y").unwrap();
    assert_eq!(rows[0][y], 1.0);
    assert!(rows[1..].iter().all(|row| row[y].is_nan()), "{rows:?}");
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
    assert_one_error_line(
        &r,
        &["fmi2Error", "fail_at reached", "t = 0.5", "6 rows so far"],
    );
    let (_, rows) = read_csv(&out);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, (0..=5).map(|k| k as f64 * 0.1).collect::<Vec<_>>());
}

#[test]
fn a_slave_that_ends_the_simulation_ends_it_after_a_last_row_at_its_time() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    let (tau, y0, end_at) = (0.4, 1.0, 0.55);
    let mut args = sets(&[("tau", tau), ("y0", y0), ("end_at", end_at)]);
    args.extend(["--t-end", "2", "--step", "0.1"].map(String::from));
    let r = simulate(
        &fmu,
        &out,
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        r.status.success(),
        "a requested end is no failure: {stderr}"
    );
    assert!(
        stderr.contains("ended the simulation at t = 0.55 s") && stderr.contains("fmi2Terminated"),
        "the early end is reported: {stderr}"
    );
    let (_, rows) = read_csv(&out);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let mut expected: Vec<f64> = (0..=5).map(|k| k as f64 * 0.1).collect();
    expected.push(end_at);
    assert_eq!(
        times, expected,
        "the grid up to the end, then the time the slave reached"
    );
    let last = rows.last().unwrap();
    let exact = analytic(end_at, tau, y0, &[(0.0, 0.0)]);
    assert!(
        (last[1] - exact).abs() <= 1e-12,
        "y at the end {} vs {exact}",
        last[1]
    );
}

#[test]
fn an_end_time_outside_the_step_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let variant = LagVariant {
        wrong_end_time: true,
        ..Default::default()
    };
    let fmu = build_lag(dir.path(), &variant);
    let r = simulate(
        &fmu,
        &dir.path().join("o.csv"),
        &["--set", "end_at=0.55", "--step", "0.1"],
    );
    assert_one_error_line(
        &r,
        &["fmi2LastSuccessfulTime", "1.55 s", "outside the step"],
    );
}

#[test]
fn a_fixed_step_slave_gets_no_shorter_last_step() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML.replace(
        "canHandleVariableCommunicationStepSize=\"true\"",
        "canHandleVariableCommunicationStepSize=\"false\"",
    );
    let fmu = build_lag_with_xml(dir.path(), xml);
    let out = dir.path().join("o.csv");
    let r = simulate(&fmu, &out, &["--t-end", "1.05", "--step", "0.1"]);
    assert_one_error_line(
        &r,
        &["canHandleVariableCommunicationStepSize", "1.05 s", "0.1 s"],
    );
    let r = simulate(&fmu, &out, &["--t-end", "1", "--step", "0.1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(read_csv(&out).1.len(), 11);
}

/// A variable named `time`, the time column's name, is written with the model identifier as
/// prefix, so that the header never names two columns alike.
#[test]
fn a_variable_named_time_does_not_repeat_the_time_column() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_hold(
        dir.path(),
        "Clock",
        -1.0,
        -1.0,
        &[("time", "output", 3.0), ("y", "output", 1.0)],
    );
    let out = dir.path().join("o.csv");
    let r = simulate(&fmu, &out, &["--t-end", "0.2", "--step", "0.1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["time", "Clock.time", "y"]);
    assert_eq!(rows.iter().map(|r| r[1]).collect::<Vec<_>>(), [3.0; 3]);
}

/// Each row is what the step to its time left, as in `ghv run`, FMPy and fmusim: the input
/// table's value at t_k is set after the row of t_k is read (FMI 2.0 §4.2.4 allows no read
/// after a set without a step between), those of t_0 in Initialization Mode, before row 0. So
/// a recorded input shows the value held over the step that ended, as does an output the
/// slave updates in a step.
#[test]
fn each_row_shows_the_inputs_held_over_the_step_to_it() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_hold_typed(
        dir.path(),
        "Rows",
        -1.0,
        -1.0,
        &[
            ("x", "input", "Real", 0.0),
            ("x_out", "output", "Real", 0.0),
        ],
        &[("x", "x_out")],
    );
    let table = "time,x\n0,1\n0.1,2\n0.2,3\n0.3,4\n";
    let (r, out) = simulate_with_input(&fmu, table, &["--record", "x,x_out"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["time", "x", "x_out"]);
    let columns: Vec<[f64; 2]> = rows.iter().map(|r| [r[1], r[2]]).collect();
    assert_eq!(
        columns,
        [[1.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]],
        "x as held over the step to the row (t_0's from Initialization Mode); x_out its copy"
    );
}

#[test]
fn input_columns_drive_integer_and_boolean_inputs_by_their_type() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_hold_typed(
        dir.path(),
        "Typed",
        -1.0,
        -1.0,
        &[
            ("x", "input", "Real", 0.0),
            ("n", "input", "Integer", 0.0),
            ("b", "input", "Boolean", 0.0),
            ("x_out", "output", "Real", 0.0),
            ("n_out", "output", "Integer", 0.0),
            ("b_out", "output", "Boolean", 0.0),
            ("s", "input", "String", 0.0),
        ],
        &[("x", "x_out"), ("n", "n_out"), ("b", "b_out")],
    );
    let table = "time,n,b,x\n0,-7,false,0.25\n0.3,2147483647,true,-1.5\n0.6,3,0,2\n";
    let (r, out) = simulate_with_input(&fmu, table, &["--t-end", "1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["time", "x_out", "n_out", "b_out"]);
    // The outputs show, after each step, the inputs held over it (set at its start).
    for row in &rows[1..] {
        let held = ((row[0] - 0.1) / 0.1).round() * 0.1;
        let expected = match held {
            h if h < 0.3 - 1e-9 => [0.25, -7.0, 0.0],
            h if h < 0.6 - 1e-9 => [-1.5, 2_147_483_647.0, 1.0],
            _ => [2.0, 3.0, 0.0],
        };
        assert_eq!(row[1..], expected, "t = {}", row[0]);
    }

    for (column, value) in [("n", "2.5"), ("n", "3e9"), ("b", "2")] {
        let table = format!("time,{column}\n0,0\n0.1,{value}\n");
        let (r, _) = simulate_with_input(&fmu, &table, NO_ARGS);
        let kind = if column == "n" { "Integer" } else { "Boolean" };
        assert_one_error_line(&r, &[column, kind, "not a valid", "in.csv, line 3"]);
    }

    // Whole numbers however written, the same from the table and from --set.
    let (r, out) = simulate_with_input(&fmu, "time,n,b\n0,1.0,1.0\n0.1,1e3,0e0\n", NO_ARGS);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let n_out: Vec<f64> = read_csv(&out).1.iter().map(|r| r[2]).collect();
    assert_eq!(n_out, [0.0, 1.0, 1000.0, 1000.0]);
    for (set, expected) in [
        ("n=1e3", Some(1000.0)),
        ("n= -2.0 ", Some(-2.0)),
        ("n=3e9", None),
        ("n=1.5", None),
    ] {
        let (r, out) = simulate_with_input(&fmu, "time,x\n0,0\n", &["--set", set]);
        match expected {
            Some(v) => {
                assert!(
                    r.status.success(),
                    "{set}: {}",
                    String::from_utf8_lossy(&r.stderr)
                );
                assert_eq!(read_csv(&out).1[1][2], v, "{set}");
            }
            None => {
                assert_one_error_line(&r, &["not a valid Integer value for n"]);
            }
        }
    }
    let (r, _) = simulate_with_input(&fmu, "time,s\n0,1\n", NO_ARGS);
    assert_one_error_line(&r, &["s is a String input", "--set"]);
}

#[test]
fn string_outputs_and_names_with_commas_are_quoted_columns() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_hold_typed(
        dir.path(),
        "Texts",
        -1.0,
        -1.0,
        &[
            ("x", "input", "Real", 0.0),
            ("label", "output", "String", 0.0),
            ("a[1,2]", "output", "Real", 0.0),
            ("greeting", "parameter", "String", 0.0),
            ("echo", "output", "String", 0.0),
        ],
        &[("x", "label"), ("x", "a[1,2]"), ("greeting", "echo")],
    );
    let (r, out) = simulate_with_input(
        &fmu,
        "time,x\n0,1.5\n0.2,-3\n",
        // A String value is the text after `=` exactly, blanks included.
        &["--set", "greeting=  say \"hi\", then go "],
    );
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    assert!(!stderr.contains("not recorded"), "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // The numbers first, then the texts; RFC 4180 quoting where a field holds a comma or quote.
    assert_eq!(
        lines,
        [
            "time,\"a[1,2]\",label,echo",
            "0,0,\"v = 0, \"\"held\"\"\",\"v = 0, \"\"held\"\"\"",
            "0.1,1.5,\"v = 1.5, \"\"held\"\"\",\"  say \"\"hi\"\", then go \"",
            "0.2,1.5,\"v = 1.5, \"\"held\"\"\",\"  say \"\"hi\"\", then go \"",
            "0.3,-3,\"v = -3, \"\"held\"\"\",\"  say \"\"hi\"\", then go \"",
        ]
    );
}

/// FMI 2.0 §4.2.4: an input has no `initial`, so a master may set it only from
/// `fmi2EnterInitializationMode` on; the hold FMU refuses one earlier, as a strict slave may.
/// `--set` of an input reaches it there, and of a parameter before.
#[test]
fn set_sends_an_input_in_initialization_mode() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_hold_typed(
        dir.path(),
        "Strict",
        -1.0,
        -1.0,
        &[("u", "input", "Real", 0.0), ("y", "output", "Real", 0.0)],
        &[("u", "y")],
    );
    let out = dir.path().join("o.csv");
    let args = [
        "--set",
        "u=3",
        "--set",
        "fail_at=5",
        "--t-end",
        "0.2",
        "--step",
        "0.1",
    ];
    let r = simulate(&fmu, &out, &args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (_, rows) = read_csv(&out);
    assert_eq!(
        rows.iter().map(|r| r[1]).collect::<Vec<_>>(),
        [0.0, 3.0, 3.0]
    );
}

#[test]
fn record_names_the_columns_of_any_causality() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    // A name given twice is one column.
    let args = [
        "--record",
        "tau, y ,u,tau",
        "--set",
        "tau=0.5",
        "--set",
        "u=2",
        "--t-end",
        "0.2",
    ];
    let r = simulate(&fmu, &out, &args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["time", "tau", "y", "u"]);
    for row in &rows {
        let exact = analytic(row[0], 0.5, 0.0, &[(0.0, 2.0)]);
        assert_eq!((row[1], row[3]), (0.5, 2.0), "t = {}", row[0]);
        assert!((row[2] - exact).abs() <= 1e-12, "t = {}", row[0]);
    }
    let r = simulate(&fmu, &out, &["--record", "y, nope"]);
    assert_one_error_line(&r, &["no variable nope"]);
    let r = simulate(&fmu, &out, &["--record", "y, "]);
    assert_one_error_line(&r, &["--record has an empty name"]);
    assert_eq!(
        read_csv(&out).0,
        ["time", "tau", "y", "u"],
        "the result before is kept"
    );
}

#[test]
fn an_fmu_that_refuses_to_initialise_leaves_an_earlier_result() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    std::fs::write(&out, "time,y\n0,1\n").unwrap();
    let r = simulate(&fmu, &out, &["--set", "tau=-1"]);
    let line = assert_one_error_line(
        &r,
        &[
            "fmi2ExitInitializationMode",
            "tau must be positive",
            "no rows are kept",
        ],
    );
    assert!(!line.contains("rows so far"), "{line}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "time,y\n0,1\n");
}

#[test]
fn an_fmu_that_cannot_answer_its_first_read_leaves_an_earlier_result() {
    let dir = tempfile::tempdir().unwrap();
    // y at a value reference the slave does not have: its fmi2GetReal fails.
    let xml = LAG_XML.replace(
        "name=\"y\" valueReference=\"1\"",
        "name=\"y\" valueReference=\"9\"",
    );
    let fmu = build_lag_with_xml(dir.path(), xml);
    let out = dir.path().join("o.csv");
    std::fs::write(&out, "time,y\n0,1\n").unwrap();
    let r = simulate(&fmu, &out, NO_ARGS);
    assert_one_error_line(
        &r,
        &["fmi2GetReal of y returned fmi2Error", "no rows are kept"],
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "time,y\n0,1\n");
}

#[test]
fn a_failure_after_one_row_says_one_row() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    let r = simulate(&fmu, &out, &["--set", "fail_at=0"]);
    assert_one_error_line(&r, &["(1 row so far is in", "fail_at reached"]);
    assert_eq!(read_csv(&out).1.len(), 1);
}

#[test]
fn unwritable_output_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    // A folder in the path that is a file: no folder can be made there, even by root.
    std::fs::write(dir.path().join("a-file"), "").unwrap();
    let out = dir.path().join("a-file/o.csv");
    let r = simulate(&fmu, &out, NO_ARGS);
    assert_one_error_line(&r, &["cannot write", "a-file/o.csv"]);
}

#[test]
fn unknown_or_unsettable_variables_are_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    // A result from before: a mistake in the request must leave it as it was.
    std::fs::write(&out, "time,y\n0,1\n").unwrap();
    assert_one_error_line(&simulate(&fmu, &out, &["--set", "gain=2"]), &["gain"]);
    assert_one_error_line(&simulate(&fmu, &out, &["--set", "y=2"]), &["y is output"]);
    assert_one_error_line(&simulate(&fmu, &out, &["--set", "tau=x"]), &["tau"]);
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "time,y\n0,1\n").unwrap();
    let r = simulate(&fmu, &out, &["--input", input.to_str().unwrap()]);
    let line = assert_one_error_line(&r, &["y is not an input"]);
    assert!(!line.contains("rows so far"), "{line}");
    // A table without its time column would fly its first input as time (with one input,
    // a table that names it twice).
    std::fs::write(&input, "u,u\n0,0\n1,1\n").unwrap();
    let r = simulate(&fmu, &out, &["--input", input.to_str().unwrap()]);
    assert_one_error_line(
        &r,
        &[
            "in.csv, line 1: ",
            "\"u\" names an input",
            "time column missing",
        ],
    );
    // Any other name is the time's, as FMPy and fmusim read the first column.
    std::fs::write(&input, "t [s],u\n0,1\n").unwrap();
    let r = simulate(
        &fmu,
        &dir.path().join("o2.csv"),
        &["--input", input.to_str().unwrap()],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_one_error_line(
        &simulate(&dir.path().join("none.fmu"), &out, NO_ARGS),
        &["none.fmu"],
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "time,y\n0,1\n");
}

/// A value outside an input's declared range, and a column that names no input, are refused
/// before anything runs, by the file and line of the mistake.
#[test]
fn input_table_values_outside_the_declared_range_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML.replace(
        "causality=\"input\" variability=\"continuous\">\n      <Real start=\"0\"/>",
        "causality=\"input\" variability=\"continuous\">\n      <Real start=\"0\" min=\"-1\" max=\"2\"/>",
    );
    let fmu = build_lag_with_xml(dir.path(), xml);
    let (r, out) = simulate_with_input(&fmu, "time,u\n0,-1\n0.5,2\n", NO_ARGS);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    std::fs::write(&out, "kept\n").unwrap();
    for (table, line, value) in [
        ("time,u\n0,0\n0.5,2.5\n", 3, "2.5"),
        ("time,u\n0,-1.5\n", 2, "-1.5"),
    ] {
        let (r, _) = simulate_with_input(&fmu, table, NO_ARGS);
        let shown = assert_one_error_line(
            &r,
            &[
                &format!("in.csv, line {line}: {value} is outside [-1, 2]"),
                "input u",
            ],
        );
        assert!(
            !shown.contains("rows so far"),
            "before anything runs: {shown}"
        );
    }
    let (r, _) = simulate_with_input(&fmu, "time,uu\n0,0\n", NO_ARGS);
    assert_one_error_line(&r, &["in.csv, line 1: ", "has no variable uu"]);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "kept\n");
}
