//! The paper's claims (Section 5, Figs. 5–13), each checked against the measured numbers.

use crate::summary::{RunSummary, Trajectory};
use std::collections::BTreeMap;

/// Tracking error bound of the claim "small tracking errors", % of the commanded value.
pub const TRACKING_PCT: f64 = 1.0;
/// The scramjet's angle-of-attack window, degrees (paper §5: ±2°).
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

fn tracking_pct(s: &RunSummary) -> f64 {
    s.v_err_max_pct_of_value.max(s.h_err_max_pct_of_value)
}

/// Evaluates every claim on what was flown.
pub fn evaluate(runs: &Runs) -> Vec<Claim> {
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
                "V {:.3} %, h {:.3} %{}",
                s.v_err_max_pct_of_value,
                s.h_err_max_pct_of_value,
                if s.stable { "" } else { " (lost control)" }
            ),
            verdict: verdict(s.stable && tracking_pct(s) < TRACKING_PCT),
        },
        None => not_measured(c, "M1"),
    });

    let c = "M1 keeps the angle of attack within +/-2 deg";
    claims.push(match m1 {
        Some((s, _)) => Claim {
            claim: c,
            measured: format!(
                "alpha in [{:.3}, {:.3}] deg",
                s.alpha_min_deg, s.alpha_max_deg
            ),
            verdict: verdict(
                s.stable && s.alpha_min_deg.abs().max(s.alpha_max_deg.abs()) <= ALPHA_WINDOW_DEG,
            ),
        },
        None => not_measured(c, "M1"),
    });

    let c = "M1's controls are smoother than M2's (5 rad/s high-pass RMS)";
    claims.push(match (m1, m2) {
        (Some((a, _)), Some((b, _))) => Claim {
            claim: c,
            measured: format!(
                "throttle {:.3e} vs {:.3e}, elevon {:.3e} vs {:.3e} deg",
                a.throttle_hf_rms, b.throttle_hf_rms, a.elevon_hf_rms_deg, b.elevon_hf_rms_deg
            ),
            verdict: verdict(
                a.throttle_hf_rms < b.throttle_hf_rms && a.elevon_hf_rms_deg < b.elevon_hf_rms_deg,
            ),
        },
        _ => not_measured(c, "M1 and M2"),
    });

    let c = "M1 damps the elastic modes (eta swing over the last 10 % < 10 % of its swing)";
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
                format!("M2 lost control at t = {} s", b.t_reached)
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
            eta_max: [0.0; 3],
            eta_rms: [0.0; 3],
            throttle_hf_rms: hf,
            elevon_hf_rms_deg: hf,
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

    /// η_i = e^{−t/τ}·cos(ωt) (decaying) or cos(ωt) (not), sampled at 0.01 s for 10 s.
    fn modal(decay_tau: Option<f64>) -> Trajectory {
        let mut t = Trajectory::new(vec!["eta1".into(), "eta2".into(), "eta3".into()]);
        for k in 0..=1000 {
            let tk = k as f64 * 0.01;
            let env = decay_tau.map_or(1.0, |tau| (-tk / tau).exp());
            let v = env * (20.0 * tk).cos();
            t.push(tk, &[v, v, v]);
        }
        t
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
        let damped = modal(Some(1.0));
        let ringing = modal(None);
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), &damped));
        runs.insert("M2".into(), (summary(2.0, 3.0, 1e-2, true), &ringing));
        let claims = evaluate(&runs);
        assert_eq!(claims.len(), 5);
        assert!(
            claims.iter().all(|c| c.verdict == Verdict::Holds),
            "{claims:?}"
        );

        runs.insert("M1".into(), (summary(2.5, 2.5, 1e-1, true), &ringing));
        let claims = evaluate(&runs);
        assert!(
            claims.iter().all(|c| c.verdict == Verdict::Fails),
            "{claims:?}"
        );

        runs.remove("M2");
        let claims = evaluate(&runs);
        assert_eq!(claims[2].verdict, Verdict::NotMeasured);
        assert!(table(&claims).contains("n/a"));
    }

    #[test]
    fn m2_losing_control_counts_as_worse() {
        let damped = modal(Some(1.0));
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), &damped));
        runs.insert("M2".into(), (summary(0.1, 1.0, 1.0, false), &damped));
        let claims = evaluate(&runs);
        assert_eq!(claims[4].verdict, Verdict::Holds);
        assert!(claims[4].measured.contains("lost control"));
    }
}
