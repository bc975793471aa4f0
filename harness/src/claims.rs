//! The paper's claims (section VII, Figs. 5–13), each checked against the measured numbers.

use crate::master::shown_time;
use crate::summary::{high_pass_rms, percent_set, RunSummary, Trajectory, HF_CORNER_RAD_S};
use std::collections::BTreeMap;

/// Tracking error bound of the claim "small tracking errors", % of the commanded value.
pub const TRACKING_PCT: f64 = 1.0;
/// The scramjet's angle-of-attack window on α_eff, degrees (paper section VII: ±2°; plant
/// spec §9 puts the operating limit on α_eff).
pub const ALPHA_WINDOW_DEG: f64 = 2.0;
/// "Damped" elastic modes: the swing of η_i over the last [`TAIL_FRACTION`] of the time flown
/// is below this fraction of its swing over the whole flight.
pub const DAMPED_SWING_RATIO: f64 = 0.1;
pub const TAIL_FRACTION: f64 = 0.1;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Holds,
    Fails,
    /// The runs needed for it were not flown.
    NotMeasured,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    pub claim: &'static str,
    pub measured: String,
    pub verdict: Verdict,
}

/// A run's summary and trajectory, by label (`M1`, `M2`, …).
pub type Runs<'a> = BTreeMap<String, (RunSummary, &'a Trajectory)>;

fn verdict(ok: bool) -> Verdict {
    if ok {
        Verdict::Holds
    } else {
        Verdict::Fails
    }
}

/// max − min of the samples with t ≥ `from`.
fn swing(t: &[f64], x: &[f64], from: f64) -> f64 {
    let tail = t
        .iter()
        .zip(x)
        .filter(|(ti, _)| **ti >= from)
        .map(|(_, v)| *v);
    let (lo, hi) = tail.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if hi >= lo {
        hi - lo
    } else {
        0.0
    }
}

/// Swing of η_i over the final [`TAIL_FRACTION`] of the flight over its whole swing, i = 1…3
/// (NaN for a mode the trajectory lacks).
pub fn tail_swing_ratios(traj: &Trajectory) -> [f64; 3] {
    let t_end = traj.t.last().copied().unwrap_or(0.0);
    let from = t_end * (1.0 - TAIL_FRACTION);
    [1, 2, 3].map(|i| match traj.column(&format!("eta{i}")) {
        Some(eta) => {
            let all = swing(&traj.t, eta, f64::NEG_INFINITY);
            if all == 0.0 {
                0.0
            } else {
                swing(&traj.t, eta, from) / all
            }
        }
        None => f64::NAN,
    })
}

/// The maximum errors as shares of the commanded increments, where both are defined (a zero
/// increment has none): the stricter measure beside the claim's.
fn of_the_steps(s: &RunSummary) -> String {
    let (v, h) = (s.v_err_max_pct_of_step, s.h_err_max_pct_of_step);
    if v.is_finite() && h.is_finite() {
        format!(": {v:.2} %, {h:.2} % of the step")
    } else {
        String::new()
    }
}

fn tracking_pct(s: &RunSummary) -> f64 {
    s.v_err_max_pct_of_value.max(s.h_err_max_pct_of_value)
}

#[derive(Debug, Clone, Copy)]
enum Control {
    Throttle,
    Elevon,
}

/// High-pass RMS (as `summary.json`'s `throttle_hf_rms`, `elevon_hf_rms_deg`) of a command
/// over the samples with t ≤ `until`, on a grid of `step` (s).
fn hf_rms_until(traj: &Trajectory, control: Control, until: f64, step: f64) -> f64 {
    let n = traj.t.iter().take_while(|t| **t <= until).count();
    let (name, unit): (&str, fn(f64) -> f64) = match control {
        Control::Throttle => ("throttle_cmd", |x| x),
        Control::Elevon => ("elevon_cmd", f64::to_degrees),
    };
    let Some(u) = traj.column(name) else {
        return f64::NAN;
    };
    let u: Vec<f64> = u[..n].iter().map(|&x| unit(x)).collect();
    high_pass_rms(&u, step, HF_CORNER_RAD_S)
}

/// [`percent_set`] of the controller's `saturated` output over the points up to `until` (s).
fn saturated_pct_until(traj: &Trajectory, until: f64) -> Option<f64> {
    let n = traj.t.iter().take_while(|t| **t <= until).count();
    traj.column("saturated").map(|s| percent_set(&s[..n]))
}

/// Evaluates every claim on what was flown on a grid of `step` (s). The controls of M1 and M2
/// are compared over the time both flew: a flight lost early has no later samples to compare.
pub fn evaluate(runs: &Runs, step: f64) -> Vec<Claim> {
    let m1 = runs.get("M1");
    let m2 = runs.get("M2");
    let not_measured = |claim, needs: &str| Claim {
        claim,
        measured: format!("needs {needs}"),
        verdict: Verdict::NotMeasured,
    };
    let mut claims = Vec::new();

    let c = "M1 tracks V and h with error < 1 % of the commanded value";
    claims.push(match m1 {
        Some((s, _)) => Claim {
            claim: c,
            measured: format!(
                "V {:.3} %, h {:.3} % (max {:.1} m/s, {:.1} m against the filtered command{}){}",
                s.v_err_max_pct_of_value,
                s.h_err_max_pct_of_value,
                s.v_err_max,
                s.h_err_max,
                of_the_steps(s),
                if s.stable { "" } else { " (lost control)" }
            ),
            verdict: verdict(s.stable && tracking_pct(s) < TRACKING_PCT),
        },
        None => not_measured(c, "M1"),
    });

    let c = "M1 keeps the angle of attack alpha_eff within +/-2 deg";
    claims.push(match m1 {
        Some((s, _)) => match (s.alpha_eff_min_deg, s.alpha_eff_max_deg) {
            (Some(lo), Some(hi)) => Claim {
                claim: c,
                measured: format!(
                    "alpha_eff in [{lo:.3}, {hi:.3}] deg (alpha_r in [{:.3}, {:.3}] deg)",
                    s.alpha_min_deg, s.alpha_max_deg
                ),
                verdict: verdict(s.stable && lo.abs().max(hi.abs()) <= ALPHA_WINDOW_DEG),
            },
            _ => not_measured(c, "the plant's output alpha_eff"),
        },
        None => not_measured(c, "M1"),
    });

    for (c, control, unit) in [
        (
            "M1's throttle is smoother than M2's over the time both flew (5 rad/s high-pass RMS)",
            Control::Throttle,
            "",
        ),
        (
            "M1's elevon is smoother than M2's over the time both flew (5 rad/s high-pass RMS)",
            Control::Elevon,
            " deg",
        ),
    ] {
        claims.push(match (m1, m2) {
            (Some((a, ta)), Some((b, tb))) => {
                let window = a.t_reached.min(b.t_reached);
                let shown = shown_time(window, &[step]);
                let (ra, rb) = (
                    hf_rms_until(ta, control, window, step),
                    hf_rms_until(tb, control, window, step),
                );
                // A command held at its limit has no high-frequency content, so say how much of
                // the window each spent clipped: it is what the RMS cannot show.
                let clipped = |t: &Trajectory| {
                    saturated_pct_until(t, window).map_or(String::new(), |p| format!("{p:.0} %"))
                };
                let (sa, sb) = (clipped(ta), clipped(tb));
                let saturation = if sa.is_empty() || sb.is_empty() {
                    String::new()
                } else {
                    format!("; saturated {sa} vs {sb} of it")
                };
                Claim {
                    claim: c,
                    measured: format!("0-{shown} s: {ra:.3e} vs {rb:.3e}{unit}{saturation}"),
                    verdict: verdict(ra < rb),
                }
            }
            _ => not_measured(c, "M1 and M2"),
        });
    }

    let c = "M1 keeps the elastic modes damped: they settle (eta swing over the last 10 % < 10 % of its swing)";
    claims.push(match m1 {
        Some((s, traj)) => {
            let r = tail_swing_ratios(traj);
            Claim {
                claim: c,
                measured: format!("ratios {:.2e}, {:.2e}, {:.2e}", r[0], r[1], r[2]),
                verdict: verdict(s.stable && r.iter().all(|x| *x < DAMPED_SWING_RATIO)),
            }
        }
        None => not_measured(c, "M1"),
    });

    let c = "M2 does worse than M1 (larger tracking error, or loses control)";
    claims.push(match (m1, m2) {
        (Some((a, _)), Some((b, _))) => Claim {
            claim: c,
            measured: if b.stable {
                format!(
                    "max error {:.3} % (M2) vs {:.3} % (M1) of the commanded value",
                    tracking_pct(b),
                    tracking_pct(a)
                )
            } else {
                format!(
                    "M2 lost control at t = {} s",
                    shown_time(b.t_reached, &[step])
                )
            },
            verdict: verdict(!b.stable || tracking_pct(b) > tracking_pct(a)),
        },
        _ => not_measured(c, "M1 and M2"),
    });
    claims
}

/// The claims as a plain-text table.
pub fn table(claims: &[Claim]) -> String {
    let w0 = claims
        .iter()
        .map(|c| c.claim.len())
        .max()
        .unwrap_or(5)
        .max(5);
    let w1 = claims
        .iter()
        .map(|c| c.measured.len())
        .max()
        .unwrap_or(8)
        .max(8);
    let mut out = format!("{:<w0$}  {:<w1$}  verdict\n", "claim", "measured");
    out.push_str(&format!(
        "{}  {}  -------\n",
        "-".repeat(w0),
        "-".repeat(w1)
    ));
    for c in claims {
        let v = match c.verdict {
            Verdict::Holds => "holds",
            Verdict::Fails => "FAILS",
            Verdict::NotMeasured => "n/a",
        };
        out.push_str(&format!("{:<w0$}  {:<w1$}  {v}\n", c.claim, c.measured));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(pct: f64, alpha: f64, hf: f64, stable: bool) -> RunSummary {
        RunSummary {
            method: "robust",
            v_err_max: 0.0,
            h_err_max: 0.0,
            v_err_final: 0.0,
            h_err_final: 0.0,
            v_err_max_pct_of_step: 0.0,
            h_err_max_pct_of_step: 0.0,
            v_err_max_pct_of_value: pct,
            h_err_max_pct_of_value: pct / 2.0,
            alpha_min_deg: -alpha,
            alpha_max_deg: alpha,
            alpha_eff_min_deg: Some(-alpha),
            alpha_eff_max_deg: Some(alpha),
            eta_max: [0.0; 3],
            eta_rms: [0.0; 3],
            throttle_hf_rms: hf,
            elevon_hf_rms_deg: hf,
            saturated_pct: None,
            kappa_X_max: 1.0,
            designs: 0,
            designs_rejected: 0,
            designs_skipped: Some(0),
            stable,
            t_reached: 10.0,
            lost_control: (!stable).then(|| "lost".to_string()),
            wall_s: 0.0,
        }
    }

    /// η_i = e^{−t/τ}·cos(ωt) (decaying) or cos(ωt) (not), sampled at 0.01 s for 10 s, and
    /// controls oscillating at 30 rad/s with amplitude `control(t)`.
    fn flight(decay_tau: Option<f64>, control: impl Fn(f64) -> f64) -> Trajectory {
        let names = ["eta1", "eta2", "eta3", "throttle_cmd", "elevon_cmd"];
        let mut t = Trajectory::new(names.map(String::from).to_vec());
        for k in 0..=1000 {
            let tk = k as f64 * 0.01;
            let env = decay_tau.map_or(1.0, |tau| (-tk / tau).exp());
            let v = env * (20.0 * tk).cos();
            let u = control(tk) * (30.0 * tk).sin();
            t.push(tk, &[v, v, v, 0.1 + u, -0.1 + u]);
        }
        t
    }

    fn modal(decay_tau: Option<f64>) -> Trajectory {
        flight(decay_tau, |_| 0.0)
    }

    #[test]
    fn decaying_modes_are_damped_and_sustained_ones_are_not() {
        // With τ = 1 s the swing over the last second is ≤ 2·e^{−9}, far below 10 %.
        let r = tail_swing_ratios(&modal(Some(1.0)));
        assert!(r.iter().all(|x| *x <= 2.0 * (-9.0f64).exp()), "{r:?}");
        let r = tail_swing_ratios(&modal(None));
        assert!(r.iter().all(|x| (*x - 1.0).abs() < 1e-3), "{r:?}");
    }

    #[test]
    fn claims_follow_the_numbers() {
        let damped = flight(Some(1.0), |_| 1e-4);
        let ringing = flight(None, |_| 1e-2);
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), &damped));
        runs.insert("M2".into(), (summary(2.0, 3.0, 1e-2, true), &ringing));
        let claims = evaluate(&runs, 0.01);
        assert_eq!(claims.len(), 6);
        assert!(
            claims.iter().all(|c| c.verdict == Verdict::Holds),
            "{claims:?}"
        );

        runs.insert("M1".into(), (summary(2.5, 2.5, 1e-1, true), &ringing));
        runs.insert("M2".into(), (summary(2.0, 3.0, 1e-2, true), &damped));
        let claims = evaluate(&runs, 0.01);
        assert!(
            claims.iter().all(|c| c.verdict == Verdict::Fails),
            "{claims:?}"
        );

        runs.remove("M2");
        let claims = evaluate(&runs, 0.01);
        assert_eq!(claims[2].verdict, Verdict::NotMeasured);
        assert!(table(&claims).contains("n/a"));
    }

    /// The angle-of-attack claim is judged on α_eff, not α_r: α_r inside ±2° does not make it
    /// hold when α_eff leaves the window.
    #[test]
    fn the_angle_of_attack_claim_is_judged_on_alpha_eff() {
        let damped = modal(Some(1.0));
        let mut s = summary(0.5, 1.5, 1e-4, true);
        s.alpha_eff_max_deg = Some(2.3);
        let mut runs = Runs::new();
        runs.insert("M1".into(), (s.clone(), &damped));
        let c = &evaluate(&runs, 0.01)[1];
        assert_eq!(c.verdict, Verdict::Fails);
        assert!(
            c.measured.contains("alpha_eff in [-1.500, 2.300]"),
            "{}",
            c.measured
        );
        assert!(
            c.measured.contains("alpha_r in [-1.500, 1.500]"),
            "{}",
            c.measured
        );
        s.alpha_eff_max_deg = None;
        runs.insert("M1".into(), (s, &damped));
        assert_eq!(evaluate(&runs, 0.01)[1].verdict, Verdict::NotMeasured);
    }

    /// The controls are compared over the time both flew: M1 smooth for its first 2 s and
    /// rough after is smoother than an M2 lost at 2 s, whatever its whole-flight RMS says.
    #[test]
    fn controls_are_compared_over_the_common_window() {
        let m1 = flight(Some(1.0), |t| if t <= 2.0 { 1e-4 } else { 1.0 });
        let m2_full = flight(Some(1.0), |_| 1e-2);
        let m2 = Trajectory {
            t: m2_full.t[..=200].to_vec(),
            columns: m2_full.columns.iter().map(|c| c[..=200].to_vec()).collect(),
            names: m2_full.names.clone(),
        };
        let mut lost = summary(0.1, 1.0, 1e-2, false);
        lost.t_reached = 2.0;
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1.0, true), &m1));
        runs.insert("M2".into(), (lost, &m2));
        let claims = evaluate(&runs, 0.01);
        for c in &claims[2..4] {
            assert_eq!(c.verdict, Verdict::Holds, "{c:?}");
            assert!(c.measured.starts_with("0-2 s: "), "{}", c.measured);
        }
        // Over M1's whole flight its controls are the rougher.
        assert!(
            high_pass_rms(m1.column("throttle_cmd").unwrap(), 0.01, HF_CORNER_RAD_S)
                > high_pass_rms(m2.column("throttle_cmd").unwrap(), 0.01, HF_CORNER_RAD_S)
        );
    }

    /// The window's clipped share is reported beside the RMS it explains, per run.
    #[test]
    fn the_smoothness_claims_say_how_long_each_run_was_saturated() {
        let with_clip = |clipped_from: f64| {
            let mut t = flight(Some(1.0), |_| 1e-3);
            let flags =
                t.t.iter()
                    .map(|&tk| f64::from(tk >= clipped_from))
                    .collect();
            t.names.push("saturated".into());
            t.columns.push(flags);
            t
        };
        let (m1, m2) = (with_clip(f64::INFINITY), with_clip(7.5));
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-3, true), &m1));
        runs.insert("M2".into(), (summary(0.5, 1.5, 1e-3, true), &m2));
        let claims = evaluate(&runs, 0.01);
        for c in &claims[2..4] {
            // The 251 of the 1001 points from t = 7.5 s on: 25 %.
            assert!(
                c.measured.ends_with("; saturated 0 % vs 25 % of it"),
                "{}",
                c.measured
            );
        }
        assert_eq!(
            percent_set(m2.column("saturated").unwrap()),
            100.0 * 251.0 / 1001.0
        );
    }

    #[test]
    fn m2_losing_control_counts_as_worse() {
        let damped = modal(Some(1.0));
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), &damped));
        let mut lost = summary(0.1, 1.0, 1.0, false);
        // A point as computed, 3 · 0.1 s = 0.30000000000000004 s: shown at the resolution
        // of the 0.01 s step.
        lost.t_reached = 3.0 * 0.1;
        assert_ne!(lost.t_reached.to_string(), "0.3");
        runs.insert("M2".into(), (lost, &damped));
        let claims = evaluate(&runs, 0.01);
        assert_eq!(claims[5].verdict, Verdict::Holds);
        assert_eq!(claims[5].measured, "M2 lost control at t = 0.3 s");
        assert!(
            claims[2].measured.starts_with("0-0.3 s: "),
            "{}",
            claims[2].measured
        );
    }

    #[test]
    fn the_tracking_claim_gives_the_largest_errors_in_si() {
        let damped = modal(Some(1.0));
        let mut s = summary(0.305, 1.5, 1e-4, true);
        (s.v_err_max, s.h_err_max) = (10.14, 79.63);
        (s.v_err_max_pct_of_step, s.h_err_max_pct_of_step) = (3.38, 2.1757);
        let mut runs = Runs::from([("M1".to_string(), (s.clone(), &damped))]);
        assert_eq!(
            evaluate(&runs, 0.01)[0].measured,
            "V 0.305 %, h 0.152 % (max 10.1 m/s, 79.6 m against the filtered command: \
             3.38 %, 2.18 % of the step)"
        );
        // A zero increment has no share of the step (summary.json's null): none is shown.
        s.v_err_max_pct_of_step = f64::NAN;
        runs.insert("M1".into(), (s, &damped));
        assert_eq!(
            evaluate(&runs, 0.01)[0].measured,
            "V 0.305 %, h 0.152 % (max 10.1 m/s, 79.6 m against the filtered command)"
        );
    }
}
