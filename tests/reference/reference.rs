//! Issue 4's independent reference simulation of the paper's case, the figures M1's flight is
//! held to both in plain Rust (`fmu-controller/tests/closed_loop.rs`) and through the FMUs in
//! `ghv run` (`tests/rust/paper_case.rs`), which include this file as a module.

const REFERENCE: &str = include_str!("paper-case-m1.json");

/// Asserts that every figure of the reference file is in `got` (by key) and within its
/// tolerance of the reference.
pub fn assert_matches_reference(got: &[(&str, f64)]) {
    let reference: serde_json::Value = serde_json::from_str(REFERENCE).unwrap();
    let figures = reference["figures"].as_array().unwrap();
    assert_eq!(figures.len(), got.len(), "figures of the reference file");
    for r in figures {
        let key = r["key"].as_str().unwrap();
        let (reference, tolerance) = (
            r["reference"].as_f64().unwrap(),
            r["tolerance"].as_f64().unwrap(),
        );
        let value = got
            .iter()
            .find(|(k, _)| *k == key)
            .unwrap_or_else(|| panic!("no {key}"))
            .1;
        assert!(
            (value - reference).abs() <= tolerance,
            "{}: {value}, reference {reference} ± {tolerance}",
            r["what"]
        );
    }
}
