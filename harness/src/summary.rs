//! The recorded trajectory of a run and the metrics of `summary.json` (interfaces §3).
//!
//! Definitions (all over the samples flown, t_0 … t_reached):
//! - `v_err_max` = max_k |V_k − V*_k| (m/s), `h_err_max` likewise with h, h* (m): errors
//!   against the filtered commands V*, h* (controller outputs `V_star`, `h_star`, eq. 33).
//! - `*_err_final`: the same difference at the last sample.
//! - `*_pct_of_step`: `*_err_max` / size of the commanded increment (|dv|, |dh|) × 100; null
//!   for a zero increment, which has no size to divide by.
//! - `*_pct_of_value`: `*_err_max` / commanded value (trim V + dv, trim h + dh) × 100.
//! - `alpha_min_deg`, `alpha_max_deg`: extremes of α_r (plant output `alpha`) in degrees.
//! - `alpha_eff_min_deg`, `alpha_eff_max_deg`: extremes of α_eff (plant output `alpha_eff`,
//!   eq. 4: α_r plus the elastic rotation), in degrees, the angle plant spec §9 bounds to ±2°;
//!   null for a plant without that output.
//! - `eta_max[i]` = max_k |η_i|, `eta_rms[i]` = √(mean_k η_i²) for the modal coordinates η1…η3.
//! - `eta_vibration_rms[i]`: RMS of η_i's [`vibration`] (m); null without the plant's `P`
//!   and the parameters of its hinge compliance.
//! - `throttle_hf_rms`, `elevon_hf_rms_deg`: [`high_pass_rms`] of the commands `throttle_cmd`
//!   (–) and `elevon_cmd` (in degrees) with ω_c = [`HF_CORNER_RAD_S`].
//! - `kappa_X_max`: max of the controller's `kappa_X` (eigenvector conditioning κ(X)).
//! - `designs`, `designs_rejected`: the controller's counters at the last sample;
//!   `designs_skipped` likewise (null for a controller without that output): due redesigns the
//!   controller skipped because its model had moved less than its `redesign_tolerance`.
//! - `theta_drift_final`: the controller's `theta_drift` at the last sample, how far its
//!   identified model has moved from the initial one (null for a controller without it).
//!
//! A metric whose samples include a non-finite value (NaN, ±∞) is NaN here and null in
//! `summary.json`: it is not computed over the finite samples only.
//!
//! Beside the runs, `summary.json` records the `case` flown, the `controller_parameters`
//! given with `ghv run --set` and the `plant_parameters` given with `--set-plant`, name →
//! value as the text given (an empty object for the FMU's defaults).

use serde::Serialize;
use std::collections::BTreeMap;

/// Corner of the high-pass filter s/(s + ω_c) that measures "oscillating controls" (rad/s).
pub const HF_CORNER_RAD_S: f64 = 5.0;

/// The outputs the metrics and the figures read; `ghv run` checks them before flying.
pub const REQUIRED_COLUMNS: [&str; 14] = [
    "V",
    "h",
    "V_star",
    "h_star",
    "alpha",
    "eta1",
    "eta2",
    "eta3",
    "throttle_cmd",
    "elevon_cmd",
    "kappa_X",
    "designs",
    "designs_rejected",
    "gamma",
];

/// Signals by name against time, column-wise.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    pub names: Vec<String>,
    pub t: Vec<f64>,
    pub columns: Vec<Vec<f64>>,
    /// The plant's quasi-static deflection of each mode per newton of hinge force,
    /// 1/(M_i ω_i²) (m/N, eq. 3 at rest), where the plant has those parameters: what
    /// [`vibration`] takes out of η_i.
    pub hinge_compliance: Option<[f64; 3]>,
    /// For each command column (the controller's output, by name), the `[min, max]` the plant
    /// declares for the input it drives, where it declares both: where a command is clipped.
    pub limits: Vec<(String, (f64, f64))>,
}

impl Trajectory {
    pub fn new(names: Vec<String>) -> Self {
        let columns = vec![Vec::new(); names.len()];
        Trajectory {
            names,
            t: Vec::new(),
            columns,
            hinge_compliance: None,
            limits: Vec::new(),
        }
    }

    /// Appends the sample at `t`; `row` holds one value per name.
    pub fn push(&mut self, t: f64, row: &[f64]) {
        self.t.push(t);
        for (c, &v) in self.columns.iter_mut().zip(row) {
            c.push(v);
        }
    }

    /// The [`Trajectory::limits`] of the command column `name`, if known.
    pub fn limits_of(&self, name: &str) -> Option<(f64, f64)> {
        self.limits.iter().find(|(n, _)| n == name).map(|(_, l)| *l)
    }

    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }
}

/// The controller's outputs the summary, the claims and the figures read by name. Columns keep
/// the plant's names bare (a controller output of a name the plant has is prefixed), so a
/// plant output of one of these would be read in the controller's place: `ghv run` refuses
/// such a plant ([`crate::run::Pair::new`]).
pub const FROM_CONTROLLER: [&str; 10] = [
    "V_star",
    "h_star",
    "throttle_cmd",
    "elevon_cmd",
    "saturated",
    "kappa_X",
    "designs",
    "designs_rejected",
    "designs_skipped",
    "theta_drift",
];

#[derive(Debug, thiserror::Error, PartialEq)]
#[error("the run has no output {0}, which the summary needs")]
pub struct MissingColumn(pub String);

fn col<'a>(t: &'a Trajectory, name: &str) -> Result<&'a [f64], MissingColumn> {
    t.column(name)
        .ok_or_else(|| MissingColumn(name.to_string()))
}

/// `f(x)`, or NaN when a sample of `x` is not finite: `f64::max` and `f64::min` would skip a
/// NaN and report the other samples' extreme as if the run had been fine.
fn of_finite(x: &[f64], f: impl FnOnce(&[f64]) -> f64) -> f64 {
    if x.iter().all(|v| v.is_finite()) {
        f(x)
    } else {
        f64::NAN
    }
}

/// max_k |x_k| (0 for an empty signal; NaN if a sample is not finite).
pub fn max_abs(x: &[f64]) -> f64 {
    of_finite(x, |x| x.iter().map(|v| v.abs()).fold(0.0, f64::max))
}

/// (min_k x_k, max_k x_k) (NaN if a sample is not finite or there is none).
pub fn extremes(x: &[f64]) -> (f64, f64) {
    if x.is_empty() || !x.iter().all(|v| v.is_finite()) {
        return (f64::NAN, f64::NAN);
    }
    x.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

/// max_k |x_k − r_k| (0 for empty signals; NaN if a sample of either is not finite).
pub fn max_abs_error(x: &[f64], r: &[f64]) -> f64 {
    if !(x.iter().chain(r).all(|v| v.is_finite())) {
        return f64::NAN;
    }
    x.iter()
        .zip(r)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// √(mean x²) (0 for an empty signal). Squares of finite samples beyond about 1e154 overflow:
/// those are summed scaled by the largest, so that only a sample that is no finite number
/// makes the RMS infinite or NaN.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let n = x.len() as f64;
    let sum: f64 = x.iter().map(|v| v * v).sum();
    if sum.is_finite() || !x.iter().all(|v| v.is_finite()) {
        return (sum / n).sqrt();
    }
    let largest = x.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
    largest * (x.iter().map(|v| (v / largest).powi(2)).sum::<f64>() / n).sqrt()
}

/// RMS of u through the high-pass s/(s + ω_c), discretised exactly for an input held over each
/// step `dt` (zero-order hold): y = u − x with the low-pass state
/// x_{k+1} = e^{−ω_c dt} x_k + (1 − e^{−ω_c dt}) u_k, started at rest on the first sample
/// (x_0 = u_0), so a constant trim value contributes nothing.
pub fn high_pass_rms(u: &[f64], dt: f64, corner_rad_s: f64) -> f64 {
    rms(&high_pass(u, dt, corner_rad_s))
}

/// The elastic vibration of mode i = 1…3 over the first `n` samples (m): η_i less its
/// quasi-static deflection P/(M_i ω_i²), the deflection at which eq. (3)'s spring balances the
/// hinge force P of the same sample (its row's: the sample's state, the elevon held over the
/// step to it). That deflection follows the flight condition and the
/// elevon (over seconds, and from the trim's on); what is left is the bending modes' own
/// motion. `None` without the plant's `P`, `eta{i}` or [`Trajectory::hinge_compliance`].
pub fn vibration(traj: &Trajectory, i: usize, n: usize) -> Option<Vec<f64>> {
    let c = traj.hinge_compliance?[i - 1];
    let (eta, p) = (traj.column(&format!("eta{i}"))?, traj.column("P")?);
    Some(eta[..n].iter().zip(p).map(|(e, p)| e - c * p).collect())
}

/// The output y_k of the high-pass of [`high_pass_rms`], one per sample of u.
pub fn high_pass(u: &[f64], dt: f64, corner_rad_s: f64) -> Vec<f64> {
    let Some(&u0) = u.first() else {
        return Vec::new();
    };
    let a = (-corner_rad_s * dt).exp();
    let mut x = u0;
    u.iter()
        .map(|&uk| {
            let y = uk - x;
            x = a * x + (1.0 - a) * uk;
            y
        })
        .collect()
}

/// The case, as in `summary.json`: the plant's flight condition V0 (m/s), h0 (m) (asked for,
/// or `None`: the plant's own; `summary.json` records the condition flown), the commanded
/// increments dv (m/s), dh (m) from its trim there, stop time and communication step (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Case {
    #[serde(rename = "V0")]
    pub v0: Option<f64>,
    pub h0: Option<f64>,
    pub dv: f64,
    pub dh: f64,
    pub t_end: f64,
    pub step: f64,
}

impl Case {
    /// The case as flown on `grid`: a step longer than `t_end` is flown as one step of `t_end`,
    /// so that is the step `summary.json` reports (and the high-pass filter holds samples for).
    pub fn flown(&self, grid: &crate::master::TimeGrid) -> Case {
        Case {
            step: if grid.n == 1 { grid.t_end } else { grid.step },
            ..*self
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub t_reached: f64,
    /// Why control was lost, if it was.
    pub lost_control: Option<String>,
    pub wall_s: f64,
}

/// One run's entry of `summary.json`, keys exactly as interfaces §3.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct RunSummary {
    pub method: &'static str,
    pub v_err_max: f64,
    pub h_err_max: f64,
    pub v_err_final: f64,
    pub h_err_final: f64,
    pub v_err_max_pct_of_step: f64,
    pub h_err_max_pct_of_step: f64,
    pub v_err_max_pct_of_value: f64,
    pub h_err_max_pct_of_value: f64,
    pub alpha_min_deg: f64,
    pub alpha_max_deg: f64,
    pub alpha_eff_min_deg: Option<f64>,
    pub alpha_eff_max_deg: Option<f64>,
    pub eta_max: [f64; 3],
    pub eta_rms: [f64; 3],
    pub eta_vibration_rms: [Option<f64>; 3],
    pub throttle_hf_rms: f64,
    pub elevon_hf_rms_deg: f64,
    /// Share of the recorded points, %, at which the controller clipped a command to an
    /// actuator limit (its `saturated` output); `None` for a controller without that output.
    pub saturated_pct: Option<f64>,
    /// t (s) of the first recorded point at which the `saturated` output is set: when the
    /// controller first clipped a command (before a lost flight, M1 stabilising the short
    /// period with the throttle too, typically where the loss began); `None` when it never
    /// is, or for a controller without that output.
    pub saturated_first_t: Option<f64>,
    pub kappa_X_max: f64,
    pub designs: i64,
    pub designs_rejected: i64,
    pub designs_skipped: Option<i64>,
    pub theta_drift_final: Option<f64>,
    pub stable: bool,
    pub t_reached: f64,
    pub lost_control: Option<String>,
    pub wall_s: f64,
}

/// The whole `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub case: Case,
    /// The controller parameters `ghv run --set` gave (empty: the FMU's defaults).
    pub controller_parameters: BTreeMap<String, String>,
    /// The plant parameters `ghv run --set-plant` gave (empty: the FMU's defaults).
    pub plant_parameters: BTreeMap<String, String>,
    pub runs: BTreeMap<String, RunSummary>,
    /// The paper's claims judged on these runs: the table `ghv run` prints.
    pub claims: Vec<crate::claims::Claim>,
}

/// The commanded values the percentages divide by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Commands {
    /// The plant's V (m/s) and h (m) at t = 0, its trim.
    pub v_trim: f64,
    pub h_trim: f64,
    /// Trim V + dv (m/s) and trim h + dh (m).
    pub v_cmd: f64,
    pub h_cmd: f64,
}

/// Percentage of the samples of a Boolean column (0/1) that are set; NaN for none.
pub fn percent_set(x: &[f64]) -> f64 {
    100.0 * x.iter().filter(|b| **b != 0.0).count() as f64 / x.len() as f64
}

fn last(x: &[f64]) -> f64 {
    x.last().copied().unwrap_or(f64::NAN)
}

impl RunSummary {
    pub fn compute(
        method: &'static str,
        traj: &Trajectory,
        case: &Case,
        cmd: &Commands,
        outcome: &Outcome,
    ) -> Result<Self, MissingColumn> {
        let (v, vs, h, hs) = (
            col(traj, "V")?,
            col(traj, "V_star")?,
            col(traj, "h")?,
            col(traj, "h_star")?,
        );
        let (alpha_min, alpha_max) = extremes(col(traj, "alpha")?);
        let alpha_eff = traj.column("alpha_eff").map(extremes);
        let mut eta_max = [0.0; 3];
        let mut eta_rms = [0.0; 3];
        let mut eta_vibration_rms = [None; 3];
        for i in 0..3 {
            let eta = col(traj, &format!("eta{}", i + 1))?;
            eta_max[i] = max_abs(eta);
            eta_rms[i] = rms(eta);
            eta_vibration_rms[i] = vibration(traj, i + 1, eta.len()).map(|v| rms(&v));
        }
        let elevon_deg: Vec<f64> = col(traj, "elevon_cmd")?
            .iter()
            .map(|e| e.to_degrees())
            .collect();
        let (v_err_max, h_err_max) = (max_abs_error(v, vs), max_abs_error(h, hs));
        Ok(RunSummary {
            method,
            v_err_max,
            h_err_max,
            v_err_final: (last(v) - last(vs)).abs(),
            h_err_final: (last(h) - last(hs)).abs(),
            v_err_max_pct_of_step: 100.0 * v_err_max / case.dv.abs(),
            h_err_max_pct_of_step: 100.0 * h_err_max / case.dh.abs(),
            v_err_max_pct_of_value: 100.0 * v_err_max / cmd.v_cmd,
            h_err_max_pct_of_value: 100.0 * h_err_max / cmd.h_cmd,
            alpha_min_deg: alpha_min.to_degrees(),
            alpha_max_deg: alpha_max.to_degrees(),
            alpha_eff_min_deg: alpha_eff.map(|(lo, _)| lo.to_degrees()),
            alpha_eff_max_deg: alpha_eff.map(|(_, hi)| hi.to_degrees()),
            eta_max,
            eta_rms,
            eta_vibration_rms,
            throttle_hf_rms: high_pass_rms(col(traj, "throttle_cmd")?, case.step, HF_CORNER_RAD_S),
            elevon_hf_rms_deg: high_pass_rms(&elevon_deg, case.step, HF_CORNER_RAD_S),
            saturated_pct: traj.column("saturated").map(percent_set),
            saturated_first_t: traj
                .column("saturated")
                .and_then(|s| s.iter().position(|b| *b != 0.0))
                .map(|k| traj.t[k]),
            kappa_X_max: extremes(col(traj, "kappa_X")?).1,
            designs: last(col(traj, "designs")?) as i64,
            designs_rejected: last(col(traj, "designs_rejected")?) as i64,
            designs_skipped: col(traj, "designs_skipped").ok().map(|c| last(c) as i64),
            theta_drift_final: traj.column("theta_drift").map(last),
            stable: outcome.lost_control.is_none(),
            t_reached: outcome.t_reached,
            lost_control: outcome.lost_control.clone(),
            wall_s: outcome.wall_s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn high_pass_of_a_constant_is_zero() {
        assert_eq!(high_pass_rms(&[0.3; 100], 0.01, 5.0), 0.0);
        assert_eq!(high_pass_rms(&[], 0.01, 5.0), 0.0);
    }

    #[test]
    fn high_pass_of_a_held_step_decays_exactly() {
        // u = 0 for k < m, A after: y_k = A e^{−ω_c (k−m) dt} for k ≥ m, so
        // Σ y² = A² (1 − r^J)/(1 − r) with r = e^{−2 ω_c dt} and J samples from the step on.
        let (dt, wc, a_step, m, n) = (0.01f64, 5.0f64, 2.0f64, 30usize, 400usize);
        let u: Vec<f64> = (0..n).map(|k| if k < m { 0.0 } else { a_step }).collect();
        let r = (-2.0 * wc * dt).exp();
        let j = (n - m) as i32;
        let expected = (a_step * a_step * (1.0 - r.powi(j)) / (1.0 - r) / n as f64).sqrt();
        let got = high_pass_rms(&u, dt, wc);
        assert!(
            (got - expected).abs() < 1e-12 * expected,
            "{got} vs {expected}"
        );
    }

    #[test]
    fn high_pass_of_sinusoids_follows_the_filter_gain() {
        // RMS of sin(ωt) through s/(s + ω_c) is |jω/(jω + ω_c)|/√2 once the start transient is
        // negligible; sampled finely (ω dt ≤ 0.01) the zero-order hold changes it little.
        for (w, dt, n) in [(100.0f64, 1e-4, 200_000), (0.5, 1e-3, 200_000)] {
            let u: Vec<f64> = (0..n).map(|k| (w * k as f64 * dt).sin()).collect();
            let gain = w / (w * w + HF_CORNER_RAD_S * HF_CORNER_RAD_S).sqrt();
            let got = high_pass_rms(&u, dt, HF_CORNER_RAD_S);
            assert!(
                (got / (gain / 2f64.sqrt()) - 1.0).abs() < 0.01,
                "ω={w}: {got}"
            );
        }
    }

    #[test]
    fn rms_and_max_error() {
        assert_eq!(rms(&[3.0, -3.0]), 3.0);
        assert_eq!(rms(&[]), 0.0);
        // Finite samples whose squares overflow still have a finite RMS.
        assert_eq!(rms(&[1e300, -1e300]), 1e300);
        let r = rms(&[3e200, 0.0, -3e200, 0.0]);
        assert!((r / (3e200 / 2f64.sqrt()) - 1.0).abs() < 1e-15, "{r:e}");
        assert!(rms(&[1e300, f64::NAN]).is_nan());
        assert_eq!(rms(&[1e300, f64::INFINITY]), f64::INFINITY);
        assert_eq!(max_abs_error(&[1.0, 5.0, 2.0], &[1.5, 2.0, 2.0]), 3.0);
    }

    /// The list `ghv run` checks plants against holds the controller's outputs among the
    /// required columns and the optional ones read here, all of them outputs of the
    /// committed controller and none an output of the committed plant.
    #[test]
    fn the_columns_read_from_the_controller_are_its_outputs() {
        use crate::model_description::ModelDescription;
        let md = |xml| ModelDescription::parse(xml).unwrap();
        let (plant, controller) = (md(crate::pack::PLANT.xml), md(crate::pack::CONTROLLER.xml));
        let output = |md: &ModelDescription, n: &str| md.has_output(n);
        for name in FROM_CONTROLLER {
            assert!(output(&controller, name), "{name}");
            assert!(!output(&plant, name), "{name}");
        }
        for name in REQUIRED_COLUMNS {
            assert_eq!(
                output(&controller, name),
                FROM_CONTROLLER.contains(&name),
                "{name}"
            );
        }
        for name in ["saturated", "designs_skipped", "theta_drift"] {
            assert!(FROM_CONTROLLER.contains(&name), "{name}, read as optional");
        }
    }

    fn synthetic() -> (Trajectory, Case, Commands) {
        let names: Vec<String> = REQUIRED_COLUMNS.iter().map(|s| s.to_string()).collect();
        let mut t = Trajectory::new(names.clone());
        let case = Case {
            v0: Some(crate::tables::PAPER_V_MPS),
            h0: Some(crate::tables::PAPER_H_M),
            dv: 300.0,
            dh: 3660.0,
            t_end: 1.0,
            step: 0.1,
        };
        for k in 0..=10 {
            let tk = k as f64 * case.step;
            let row: Vec<f64> = names
                .iter()
                .map(|n| match n.as_str() {
                    "V" => 3000.0 + 3.0 * tk,
                    "V_star" => 3000.0 + 2.0 * tk,
                    "h" => 30000.0 - tk,
                    "h_star" => 30000.0,
                    "alpha" => (0.5 - tk).to_radians(),
                    "eta1" => -2.0 * tk,
                    "eta2" | "eta3" => 1.0,
                    "elevon_cmd" | "throttle_cmd" | "gamma" => 0.1,
                    "kappa_X" => {
                        if k == 4 {
                            f64::INFINITY
                        } else {
                            tk
                        }
                    }
                    "designs" => k as f64,
                    _ => 0.0,
                })
                .collect();
            t.push(tk, &row);
        }
        (
            t,
            case,
            Commands {
                v_trim: 3000.0,
                h_trim: 30000.0,
                v_cmd: 3300.0,
                h_cmd: 33660.0,
            },
        )
    }

    /// A flight that kept control up to `t_reached` (s).
    fn flown_to(t_reached: f64) -> Outcome {
        Outcome {
            t_reached,
            lost_control: None,
            wall_s: 0.0,
        }
    }

    #[test]
    fn summary_of_a_synthetic_trajectory() {
        let (t, case, cmd) = synthetic();
        let outcome = Outcome {
            t_reached: 1.0,
            lost_control: None,
            wall_s: 0.5,
        };
        let s = RunSummary::compute("robust", &t, &case, &cmd, &outcome).unwrap();
        assert!((s.v_err_max - 1.0).abs() < 1e-9);
        assert!((s.v_err_final - 1.0).abs() < 1e-9);
        assert!((s.h_err_max - 1.0).abs() < 1e-9);
        assert!((s.v_err_max_pct_of_step - 100.0 / 300.0).abs() < 1e-9);
        assert!((s.v_err_max_pct_of_value - 100.0 / 3300.0).abs() < 1e-9);
        assert!((s.h_err_max_pct_of_value - 100.0 / 33660.0).abs() < 1e-9);
        assert!((s.alpha_min_deg + 0.5).abs() < 1e-9 && (s.alpha_max_deg - 0.5).abs() < 1e-9);
        assert_eq!(s.eta_max, [2.0, 1.0, 1.0]);
        let eta1_rms =
            (4.0 * (0..=10).map(|k| (k as f64 * 0.1).powi(2)).sum::<f64>() / 11.0).sqrt();
        assert!((s.eta_rms[0] - eta1_rms).abs() < 1e-12);
        assert_eq!(s.throttle_hf_rms, 0.0);
        // κ(X) = ∞ at one sample: the maximum is not that of the other samples.
        assert!(s.kappa_X_max.is_nan());
        assert_eq!((s.alpha_eff_min_deg, s.alpha_eff_max_deg), (None, None));
        assert_eq!((s.designs, s.designs_rejected), (10, 0));
        assert!(s.stable && s.lost_control.is_none());
        let json = serde_json::to_value(&s).unwrap();
        assert!(json["kappa_X_max"].is_null() && json["lost_control"].is_null());
        assert!(json["alpha_eff_min_deg"].is_null());
    }

    /// One non-finite sample makes every metric over it NaN (null in JSON) alike, maxima and
    /// extremes included, instead of their being taken over the other samples.
    #[test]
    fn a_non_finite_sample_makes_its_metrics_null() {
        let (mut t, case, cmd) = synthetic();
        let col = |t: &Trajectory, n: &str| t.names.iter().position(|x| x == n).unwrap();
        let (v, eta1, alpha) = (col(&t, "V"), col(&t, "eta1"), col(&t, "alpha"));
        t.columns[v][5] = f64::NAN;
        t.columns[eta1][3] = f64::NAN;
        t.columns[alpha][7] = f64::NEG_INFINITY;
        let outcome = flown_to(1.0);
        let s = RunSummary::compute("robust", &t, &case, &cmd, &outcome).unwrap();
        let json = serde_json::to_value(&s).unwrap();
        for key in [
            "v_err_max",
            "v_err_max_pct_of_step",
            "v_err_max_pct_of_value",
            "alpha_min_deg",
            "alpha_max_deg",
        ] {
            assert!(json[key].is_null(), "{key}: {}", json[key]);
        }
        assert!(json["eta_max"][0].is_null() && json["eta_rms"][0].is_null());
        // The other samples and columns are still measured.
        assert!((s.v_err_final - 1.0).abs() < 1e-9 && (s.h_err_max - 1.0).abs() < 1e-9);
        assert_eq!(s.eta_max[1], 1.0);
    }

    #[test]
    fn a_zero_increment_has_no_percentage_of_step() {
        let (t, mut case, cmd) = synthetic();
        case.dv = 0.0;
        let outcome = flown_to(1.0);
        let s = RunSummary::compute("robust", &t, &case, &cmd, &outcome).unwrap();
        let json = serde_json::to_value(&s).unwrap();
        assert!(json["v_err_max_pct_of_step"].is_null());
        assert!(json["v_err_max_pct_of_value"].is_number());
    }

    #[test]
    fn a_step_longer_than_the_flight_is_reported_as_flown() {
        let case = Case {
            v0: Some(crate::tables::PAPER_V_MPS),
            h0: Some(crate::tables::PAPER_H_M),
            dv: 1.0,
            dh: 1.0,
            t_end: 0.05,
            step: 0.1,
        };
        let grid = crate::master::TimeGrid::new(case.t_end, case.step).unwrap();
        assert_eq!(case.flown(&grid).step, 0.05);
        let grid = crate::master::TimeGrid::new(1.0, 0.1).unwrap();
        assert_eq!(case.flown(&grid).step, 0.1);
    }

    #[test]
    fn missing_column_is_an_error() {
        let (mut t, case, cmd) = synthetic();
        t.names[2] = "other".into();
        let outcome = flown_to(1.0);
        let e = RunSummary::compute("robust", &t, &case, &cmd, &outcome).unwrap_err();
        assert_eq!(e, MissingColumn("V_star".into()));
    }
}
