//! The paper's claims (section VII, Figs. 5–13), each checked against the measured numbers.

use crate::master::shown_time;
use crate::summary::{
    high_pass, percent_set, rms, vibration, RunSummary, Trajectory, HF_CORNER_RAD_S,
};
use serde::Serialize;
use std::collections::BTreeMap;

/// Tracking error bound of the claim "small tracking errors", % of the commanded value.
pub const TRACKING_PCT: f64 = 1.0;
/// The scramjet's angle-of-attack window on α_eff, degrees (paper section VII: ±2°; plant
/// spec §9 puts the operating limit on α_eff).
pub const ALPHA_WINDOW_DEG: f64 = 2.0;
/// "Damped" elastic modes: the vibration of each η_i (the RMS of its [`vibration`], as
/// `eta_vibration_rms`) over the last [`TAIL_FRACTION`] of the time flown is below this fraction of its vibration
/// over the whole flight. A sustained or growing oscillation gives 1 or more.
pub const DAMPED_VIBRATION_RATIO: f64 = 0.1;
pub const TAIL_FRACTION: f64 = 0.1;
/// A command clipped to its actuator limit for more than this share (%) of the compared
/// window: a clipped command is smooth to the high-pass filter, so looking the smoother there
/// says nothing of oscillation.
pub const CLIPPED_PCT: f64 = 50.0;
/// A command within this fraction of its range from a limit is at the limit.
pub const AT_LIMIT: f64 = 1e-9;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Holds,
    Fails,
    /// The measure cannot decide it: the run that looks the smoother held its command at a
    /// limit for most of the window compared, or no elastic mode moved at all.
    Inconclusive,
    /// The runs needed for it were not flown.
    NotMeasured,
}

/// One row of the claims table, as `summary.json`'s `claims` records it.
#[derive(Debug, Clone, PartialEq, Serialize)]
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

/// The elastic vibration of mode i over the final [`TAIL_FRACTION`] of the flight over its
/// vibration over the whole flight, i = 1…3: RMS of the [`vibration`] over the tail over its
/// RMS over all samples; 0 for a mode that never vibrates, NaN where the vibration is not
/// known (the plant lacks `P` or the parameters of its hinge compliance).
pub fn tail_vibration_ratios(traj: &Trajectory) -> [f64; 3] {
    let t_end = traj.t.last().copied().unwrap_or(0.0);
    let from = t_end * (1.0 - TAIL_FRACTION);
    let tail = traj.t.iter().take_while(|t| **t < from).count();
    [1, 2, 3].map(|i| match vibration(traj, i, traj.t.len()) {
        Some(y) => {
            let all = rms(&y);
            if all == 0.0 {
                0.0
            } else {
                rms(&y[tail..]) / all
            }
        }
        None => f64::NAN,
    })
}

/// The number of samples with t ≤ `until` (s): the window two flights are compared over.
fn samples_until(traj: &Trajectory, until: f64) -> usize {
    traj.t.iter().take_while(|t| **t <= until).count()
}

/// RMS of each mode's [`vibration`] over the samples with t ≤ `until` (NaN where unknown).
fn vibration_rms_until(traj: &Trajectory, until: f64) -> [f64; 3] {
    let n = samples_until(traj, until);
    [1, 2, 3].map(|i| vibration(traj, i, n).map_or(f64::NAN, |v| rms(&v)))
}

/// A mode whose vibration RMS is at most this share of its largest |η_i| did not move: the
/// vibration is η_i less a quasi-static deflection of about its size, so a mode held at its
/// deflection (a flight holding its trim at the paper's 10 ms step) leaves rounding, 2e-16 to
/// 3e-15 of |η_i| on the paper's plant, and any manoeuvre far more (about 1e-4 in the paper's
/// case).
const STILL_SHARE: f64 = 1e-12;

/// Whether no elastic mode moved over the samples with t ≤ `until` (false where unknown).
fn modes_still(traj: &Trajectory, until: f64) -> bool {
    let n = samples_until(traj, until);
    let rms = vibration_rms_until(traj, until);
    (1..=3).all(|i| {
        let largest = traj.column(&format!("eta{i}")).map_or(f64::NAN, |eta| {
            eta[..n].iter().fold(0.0, |m: f64, e| m.max(e.abs()))
        });
        rms[i - 1] <= STILL_SHARE * largest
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

/// High-pass RMS (as `summary.json`'s `_hf_rms` keys) of the column `name`, in the unit
/// `unit` gives, over the samples with t ≤ `until`, on a grid of `step` (s); NaN for a column
/// the trajectory lacks.
fn hf_rms_until(traj: &Trajectory, name: &str, unit: fn(f64) -> f64, until: f64, step: f64) -> f64 {
    let n = samples_until(traj, until);
    let Some(u) = traj.column(name) else {
        return f64::NAN;
    };
    let u: Vec<f64> = u[..n].iter().map(|&x| unit(x)).collect();
    rms(&high_pass(&u, step, HF_CORNER_RAD_S))
}

/// The share (%) of the points up to `until` (s) at which the command `name` sits at a limit
/// of the plant input it drives (to [`AT_LIMIT`] of the range: the controller's clip may
/// land an ulp inside); `None` where the plant declares no range.
fn clipped_pct_until(traj: &Trajectory, name: &str, until: f64) -> Option<f64> {
    let (lo, hi) = traj.limits_of(name)?;
    let u = traj.column(name)?;
    let n = samples_until(traj, until);
    let tol = AT_LIMIT * (hi - lo);
    let at: Vec<f64> = u[..n]
        .iter()
        .map(|&x| f64::from(u8::from(x <= lo + tol || x >= hi - tol)))
        .collect();
    Some(percent_set(&at))
}

/// Evaluates every claim on what was flown on a grid of `step` (s) to `t_end` (s). The controls
/// of M1 and M2 are compared over the time both flew: a flight lost early has no later samples
/// to compare, and one lost at t = 0 leaves none at all.
pub fn evaluate(runs: &Runs, step: f64, t_end: f64) -> Vec<Claim> {
    let (m1, m2) = (runs.get("M1"), runs.get("M2"));
    let both = m1.zip(m2);
    let resolution = [step, t_end];
    let compared = both.map(|(a, b)| Compared::new(a, b, &resolution));
    let degrees: fn(f64) -> f64 = f64::to_degrees;
    let as_is: fn(f64) -> f64 = |x| x;
    vec![
        tracking(m1),
        alpha_window(m1),
        smoother(
            "M1's throttle is smoother than M2's over the time both flew (5 rad/s high-pass RMS)",
            compared.as_ref(),
            ("throttle_cmd", as_is, ""),
            step,
        ),
        smoother(
            "M1's elevon is smoother than M2's over the time both flew (5 rad/s high-pass RMS)",
            compared.as_ref(),
            ("elevon_cmd", degrees, " deg"),
            step,
        ),
        damped(m1),
        modes_compared(compared.as_ref()),
        m2_worse(both, &resolution),
    ]
}

/// One flight: its summary and trajectory.
type Flight<'r, 't> = &'r (RunSummary, &'t Trajectory);

fn not_measured(claim: &'static str, needs: &str) -> Claim {
    Claim {
        claim,
        measured: format!("needs {needs}"),
        verdict: Verdict::NotMeasured,
    }
}

/// What the modal claims need of the plant.
const NEEDS_MODES: &str = "the plant's P, m, Mgen_frac and omega1-3";

/// M1's and M2's trajectories up to the end of the shorter flight, `window` (s), that time
/// as shown.
struct Compared<'t> {
    m1: &'t Trajectory,
    m2: &'t Trajectory,
    window: f64,
    shown: f64,
}

impl<'t> Compared<'t> {
    fn new((a, ta): Flight<'_, 't>, (b, tb): Flight<'_, 't>, resolution: &[f64]) -> Self {
        let window = a.t_reached.min(b.t_reached);
        Compared {
            m1: ta,
            m2: tb,
            window,
            shown: shown_time(window, resolution),
        }
    }

    /// The comparison, unless one of the two did not fly past t = 0 (a window without a step).
    fn over_time(compared: Option<&Self>) -> Result<&Self, &'static str> {
        match compared {
            None => Err("M1 and M2"),
            Some(w) if w.window <= 0.0 => Err("M1 and M2 both flying past t = 0"),
            Some(w) => Ok(w),
        }
    }
}

fn tracking(m1: Option<Flight>) -> Claim {
    let c = "M1 tracks V and h with error < 1 % of the commanded value";
    let Some((s, _)) = m1 else {
        return not_measured(c, "M1");
    };
    Claim {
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
    }
}

fn alpha_window(m1: Option<Flight>) -> Claim {
    let c = "M1 keeps the angle of attack alpha_eff within +/-2 deg";
    let Some((s, _)) = m1 else {
        return not_measured(c, "M1");
    };
    let (Some(lo), Some(hi)) = (s.alpha_eff_min_deg, s.alpha_eff_max_deg) else {
        return not_measured(c, "the plant's output alpha_eff");
    };
    // A non-finite sample makes the extremes NaN (null in summary.json): nothing to judge.
    if !(lo.is_finite() && hi.is_finite()) {
        return Claim {
            claim: c,
            measured: "alpha_eff is not finite (NaN or infinite) in the flight".into(),
            verdict: Verdict::Inconclusive,
        };
    }
    Claim {
        claim: c,
        measured: format!(
            "alpha_eff in [{lo:.3}, {hi:.3}] deg (alpha_r in [{:.3}, {:.3}] deg)",
            s.alpha_min_deg, s.alpha_max_deg
        ),
        verdict: verdict(s.stable && lo.abs().max(hi.abs()) <= ALPHA_WINDOW_DEG),
    }
}

/// The claim `c` that M1's command `name` (converted by `unit`, shown with `shown_unit`) is
/// smoother than M2's over the time both flew.
fn smoother(
    c: &'static str,
    compared: Option<&Compared>,
    (name, unit, shown_unit): (&str, fn(f64) -> f64, &str),
    step: f64,
) -> Claim {
    let w = match Compared::over_time(compared) {
        Ok(w) => w,
        Err(needs) => return not_measured(c, needs),
    };
    let (ra, rb) = (
        hf_rms_until(w.m1, name, unit, w.window, step),
        hf_rms_until(w.m2, name, unit, w.window, step),
    );
    // A command held at its limit has no high-frequency content, so say how much of the
    // window each spent there: it is what the RMS cannot show.
    let (pa, pb) = (
        clipped_pct_until(w.m1, name, w.window),
        clipped_pct_until(w.m2, name, w.window),
    );
    let saturation = match (pa, pb) {
        (Some(pa), Some(pb)) => format!("; at its limits {pa:.0} % vs {pb:.0} % of it"),
        _ => String::new(),
    };
    let clipped = |p: Option<f64>| p.is_some_and(|p| p > CLIPPED_PCT);
    let (smoother, smoother_clipped) = if ra < rb {
        ("M1", clipped(pa))
    } else {
        ("M2", clipped(pb))
    };
    let (verdict, why) = if smoother_clipped {
        (
            Verdict::Inconclusive,
            format!(" ({smoother}, the smoother, was clipped most of the time)"),
        )
    } else {
        (verdict(ra < rb), String::new())
    };
    Claim {
        claim: c,
        measured: format!(
            "0-{} s: {} vs {}{shown_unit}{saturation}{why}",
            w.shown,
            three_digits(ra),
            three_digits(rb)
        ),
        verdict,
    }
}

fn damped(m1: Option<Flight>) -> Claim {
    let c = "M1 keeps the elastic modes damped: their vibration dies out (RMS over the last \
             10 % < 10 % of the flight's)";
    let Some((s, traj)) = m1 else {
        return not_measured(c, "M1");
    };
    if traj.hinge_compliance.is_none() {
        return not_measured(c, NEEDS_MODES);
    }
    let r = tail_vibration_ratios(traj);
    let still = modes_still(traj, f64::INFINITY);
    Claim {
        claim: c,
        measured: format!(
            "ratios {:.2e}, {:.2e}, {:.2e}{}",
            r[0],
            r[1],
            r[2],
            if still { " (no mode moved)" } else { "" }
        ),
        // Modes that never moved (no hinge force, or a flight holding its trim) show no
        // damping: their ratio is 0 / 0, written 0, or of rounding. A flight that was lost
        // fails whatever its modes did.
        verdict: match (s.stable, still) {
            (false, _) => Verdict::Fails,
            (true, true) => Verdict::Inconclusive,
            (true, false) => verdict(r.iter().all(|x| *x < DAMPED_VIBRATION_RATIO)),
        },
    }
}

fn modes_compared(compared: Option<&Compared>) -> Claim {
    let c = "M1's elastic modes vibrate less than M2's over the time both flew (vibration RMS)";
    let w = match Compared::over_time(compared) {
        Ok(w) => w,
        Err(needs) => return not_measured(c, needs),
    };
    if w.m1.hinge_compliance.is_none() || w.m2.hinge_compliance.is_none() {
        return not_measured(c, NEEDS_MODES);
    }
    let (va, vb) = (
        vibration_rms_until(w.m1, w.window),
        vibration_rms_until(w.m2, w.window),
    );
    let list = |v: [f64; 3]| format!("{:.2e}, {:.2e}, {:.2e}", v[0], v[1], v[2]);
    let still = modes_still(w.m1, w.window) && modes_still(w.m2, w.window);
    Claim {
        claim: c,
        measured: format!(
            "0-{} s: {} m vs {} m{}",
            w.shown,
            list(va),
            list(vb),
            if still { " (no mode moved)" } else { "" }
        ),
        // Modes that never moved (no hinge force, or flights holding their trim) cannot show
        // which design damps them.
        verdict: match still {
            true => Verdict::Inconclusive,
            false => verdict(va.iter().zip(&vb).all(|(a, b)| a < b)),
        },
    }
}

fn m2_worse(both: Option<(Flight, Flight)>, resolution: &[f64]) -> Claim {
    let c = "M2 does worse than M1 (larger tracking error, or loses control first)";
    let Some(((a, _), (b, _))) = both else {
        return not_measured(c, "M1 and M2");
    };
    let lost_at = |s: &RunSummary| shown_time(s.t_reached, resolution);
    let (measured, worse) = match (a.stable, b.stable) {
        (true, true) => (
            format!(
                "max error {:.3} % (M2) vs {:.3} % (M1) of the commanded value",
                tracking_pct(b),
                tracking_pct(a)
            ),
            tracking_pct(b) > tracking_pct(a),
        ),
        (true, false) => (format!("M2 lost control at t = {} s", lost_at(b)), true),
        (false, true) => (
            format!("M1 lost control at t = {} s, M2 did not", lost_at(a)),
            false,
        ),
        (false, false) => (
            format!(
                "M2 lost control at t = {} s, M1 at t = {} s",
                lost_at(b),
                lost_at(a)
            ),
            b.t_reached < a.t_reached,
        ),
    };
    Claim {
        claim: c,
        measured,
        verdict: verdict(worse),
    }
}

/// `x` to three significant digits, in plain decimals from 0.001 to 9999 (`0.0284`, `4.37`),
/// in exponent notation beyond (`1.23e-5`).
fn three_digits(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if (1e-3..1e4).contains(&x.abs()) {
        let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}

/// The claims as plain text for a terminal: each claim on a line after its verdict, what was
/// measured indented below it (one row of claim, measured and verdict side by side ran past
/// 200 columns).
pub fn table(claims: &[Claim]) -> String {
    let mut out = String::from("verdict       claim\n                measured\n");
    for c in claims {
        let v = match c.verdict {
            Verdict::Holds => "holds",
            Verdict::Fails => "FAILS",
            Verdict::Inconclusive => "inconclusive",
            Verdict::NotMeasured => "n/a",
        };
        out.push_str(&format!(
            "{v:<12}  {}\n                {}\n",
            c.claim, c.measured
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::high_pass_rms;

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
            eta_vibration_rms: [None; 3],
            throttle_hf_rms: hf,
            elevon_hf_rms_deg: hf,
            saturated_pct: None,
            saturated_first_t: None,
            kappa_X_max: 1.0,
            designs: 0,
            designs_rejected: 0,
            designs_skipped: Some(0),
            theta_drift_final: Some(0.0),
            stable,
            t_reached: 10.0,
            lost_control: (!stable).then(|| "lost".to_string()),
            wall_s: 0.0,
        }
    }

    /// The compliance 1/(M_i ω_i²) of the fixtures' modes (m/N).
    const COMPLIANCE: f64 = 1e-6;

    /// η_i = COMPLIANCE·P + e^{−t/τ}·cos(ωt) (decaying) or + cos(ωt) (not), under a hinge force
    /// P growing from 10 kN at 1 kN/s, sampled at 0.01 s for 10 s, and controls oscillating at
    /// 30 rad/s with amplitude `control(t)`.
    fn flight(decay_tau: Option<f64>, control: impl Fn(f64) -> f64) -> Trajectory {
        let names = ["eta1", "eta2", "eta3", "P", "throttle_cmd", "elevon_cmd"];
        let mut t = Trajectory::new(names.map(String::from).to_vec());
        t.hinge_compliance = Some([COMPLIANCE; 3]);
        for k in 0..=1000 {
            let tk = k as f64 * 0.01;
            let p = 1e4 + 1e3 * tk;
            let env = decay_tau.map_or(1.0, |tau| (-tk / tau).exp());
            let v = COMPLIANCE * p + env * (20.0 * tk).cos();
            let u = control(tk) * (30.0 * tk).sin();
            t.push(tk, &[v, v, v, p, 0.1 + u, -0.1 + u]);
        }
        t.limits = vec![
            ("throttle_cmd".into(), (0.0, 1.0)),
            ("elevon_cmd".into(), (-0.35, 0.35)),
        ];
        t
    }

    fn modal(decay_tau: Option<f64>) -> Trajectory {
        flight(decay_tau, |_| 0.0)
    }

    #[test]
    fn decaying_modes_are_damped_and_sustained_ones_are_not() {
        // With τ = 1 s the vibration's RMS over the last second is about 5.7e-5, over the
        // whole 10 s about √(τ/(4·10 s)) = 0.16: a ratio near 3.6e-4.
        let r = tail_vibration_ratios(&modal(Some(1.0)));
        assert!(r.iter().all(|x| *x > 1e-4 && *x < 1e-3), "{r:?}");
        // A sustained oscillation vibrates as much at the end as throughout.
        let r = tail_vibration_ratios(&modal(None));
        assert!(r.iter().all(|x| (*x - 1.0).abs() < 0.05), "{r:?}");
    }

    /// The quasi-static deflection, however it moves with the hinge force, is not vibration;
    /// without the plant's compliance the vibration is not known and the claims say so.
    #[test]
    fn a_deflection_that_follows_the_hinge_force_is_not_vibration() {
        let mut t = Trajectory::new(["eta1", "eta2", "eta3", "P"].map(String::from).to_vec());
        t.hinge_compliance = Some([COMPLIANCE, 2.0 * COMPLIANCE, 3.0 * COMPLIANCE]);
        for k in 0..=1000 {
            let tk = k as f64 * 0.01;
            let p = 1e4 * (1.0 + (0.5 * tk).sin() + 0.1 * tk * tk);
            let [a, b, c] = [1.0, 2.0, 3.0].map(|i| i * COMPLIANCE * p);
            t.push(tk, &[a, b, c, p]);
        }
        assert_eq!(tail_vibration_ratios(&t), [0.0; 3]);
        // A high-pass filter would take the sweep of that deflection for motion.
        let once = high_pass(t.column("eta1").unwrap(), 0.01, HF_CORNER_RAD_S);
        assert!(rms(&once[900..]) > 1e-4, "{}", rms(&once[900..]));

        t.hinge_compliance = None;
        assert!(tail_vibration_ratios(&t).iter().all(|r| r.is_nan()));
        let runs = Runs::from([
            ("M1".to_string(), (summary(0.5, 1.5, 1e-4, true), &t)),
            ("M2".to_string(), (summary(0.5, 1.5, 1e-4, true), &t)),
        ]);
        let claims = evaluate(&runs, 0.01, 10.0);
        for c in &claims[4..6] {
            assert_eq!(c.verdict, Verdict::NotMeasured, "{c:?}");
            assert_eq!(c.measured, "needs the plant's P, m, Mgen_frac and omega1-3");
        }
    }

    #[test]
    fn claims_follow_the_numbers() {
        let damped = flight(Some(1.0), |_| 1e-4);
        let ringing = flight(None, |_| 1e-2);
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), &damped));
        runs.insert("M2".into(), (summary(2.0, 3.0, 1e-2, true), &ringing));
        let claims = evaluate(&runs, 0.01, 10.0);
        assert_eq!(claims.len(), 7);
        assert!(
            claims.iter().all(|c| c.verdict == Verdict::Holds),
            "{claims:?}"
        );

        runs.insert("M1".into(), (summary(2.5, 2.5, 1e-1, true), &ringing));
        runs.insert("M2".into(), (summary(2.0, 3.0, 1e-2, true), &damped));
        let claims = evaluate(&runs, 0.01, 10.0);
        assert!(
            claims.iter().all(|c| c.verdict == Verdict::Fails),
            "{claims:?}"
        );

        runs.remove("M2");
        let claims = evaluate(&runs, 0.01, 10.0);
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
        let c = &evaluate(&runs, 0.01, 10.0)[1];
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
        for unknown in [f64::NAN, f64::INFINITY] {
            s.alpha_eff_max_deg = Some(unknown);
            runs.insert("M1".into(), (s.clone(), &damped));
            let c = &evaluate(&runs, 0.01, 10.0)[1];
            assert_eq!(c.verdict, Verdict::Inconclusive, "{unknown}");
            assert!(c.measured.contains("not finite"), "{}", c.measured);
        }
        s.alpha_eff_max_deg = None;
        runs.insert("M1".into(), (s, &damped));
        assert_eq!(evaluate(&runs, 0.01, 10.0)[1].verdict, Verdict::NotMeasured);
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
            hinge_compliance: m2_full.hinge_compliance,
            limits: m2_full.limits.clone(),
        };
        let mut lost = summary(0.1, 1.0, 1e-2, false);
        lost.t_reached = 2.0;
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1.0, true), &m1));
        runs.insert("M2".into(), (lost, &m2));
        let claims = evaluate(&runs, 0.01, 10.0);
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

    /// A flight lost at t = 0 leaves no time to compare the controls or modes over: those
    /// claims are not measured, not decided on empty samples. A window ending at a stop time
    /// off the step's grid is shown to the stop time's decimals.
    #[test]
    fn no_window_is_no_comparison_and_a_window_shows_its_end() {
        let m1 = flight(Some(1.0), |_| 1e-4);
        let m2 = flight(None, |_| 1e-2);
        let at = |t_reached: f64, stable: bool| {
            let mut s = summary(0.5, 1.5, 1e-4, stable);
            s.t_reached = t_reached;
            s
        };
        let mut runs = Runs::new();
        runs.insert("M1".into(), (at(0.0, false), &m1));
        runs.insert("M2".into(), (at(0.0, false), &m2));
        let claims = evaluate(&runs, 0.01, 10.0);
        for c in [&claims[2], &claims[3], &claims[5]] {
            assert_eq!(c.verdict, Verdict::NotMeasured, "{c:?}");
            assert_eq!(c.measured, "needs M1 and M2 both flying past t = 0");
        }
        // One lost at t = 0 is enough.
        runs.insert("M1".into(), (at(10.0, true), &m1));
        let claims = evaluate(&runs, 0.01, 10.0);
        for c in [&claims[2], &claims[3], &claims[5]] {
            assert_eq!(c.verdict, Verdict::NotMeasured, "{c:?}");
        }
        assert_eq!(claims[6].verdict, Verdict::Holds, "M2 lost first");
        runs.insert("M1".into(), (at(9.995, true), &m1));
        runs.insert("M2".into(), (at(9.995, true), &m2));
        let claims = evaluate(&runs, 0.01, 9.995);
        for c in [&claims[2], &claims[3], &claims[5]] {
            assert!(c.measured.starts_with("0-9.995 s: "), "{}", c.measured);
        }
    }

    /// A damped [`flight`] with controls of `amplitude`, their upper limits their largest
    /// value, and held there from `clipped_from` (s) on, as a clip holds them.
    fn with_clip(amplitude: f64, clipped_from: f64) -> Trajectory {
        let mut t = flight(Some(1.0), move |_| amplitude);
        for name in ["throttle_cmd", "elevon_cmd"] {
            let at = t.names.iter().position(|n| n == name).unwrap();
            let u = &mut t.columns[at];
            let hi = u.iter().copied().fold(f64::MIN, f64::max);
            for (x, tk) in u.iter_mut().zip(&t.t) {
                if *tk >= clipped_from {
                    *x = hi;
                }
            }
            t.limits.retain(|(n, _)| n != name);
            t.limits.push((name.to_string(), (hi - 1.0, hi)));
        }
        t
    }

    /// The window's clipped share of each command is reported beside the RMS it explains,
    /// per run.
    #[test]
    fn the_smoothness_claims_say_how_long_each_command_was_at_its_limits() {
        let (m1, m2) = (with_clip(1e-3, f64::INFINITY), with_clip(1e-3, 7.5));
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-3, true), &m1));
        runs.insert("M2".into(), (summary(0.5, 1.5, 1e-3, true), &m2));
        let claims = evaluate(&runs, 0.01, 10.0);
        for (c, name) in claims[2..4].iter().zip(["throttle_cmd", "elevon_cmd"]) {
            // The 251 of the 1001 points from t = 7.5 s on, and the maximum before: 25 %.
            assert!(
                c.measured.ends_with("; at its limits 0 % vs 25 % of it"),
                "{}",
                c.measured
            );
            let pct = clipped_pct_until(&m2, name, f64::INFINITY).unwrap();
            assert!((pct - 100.0 * 252.0 / 1001.0).abs() < 1e-9, "{name}: {pct}");
        }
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
        let claims = evaluate(&runs, 0.01, 10.0);
        assert_eq!(claims[6].verdict, Verdict::Holds);
        assert_eq!(claims[6].measured, "M2 lost control at t = 0.3 s");
        assert!(
            claims[2].measured.starts_with("0-0.3 s: "),
            "{}",
            claims[2].measured
        );
    }

    /// Losing control is worse only if it comes first: an M1 lost earlier than M2, or lost
    /// while M2 flies on, does not make M2 the worse.
    #[test]
    fn m2_is_worse_only_if_it_loses_control_first() {
        let damped = modal(Some(1.0));
        let lost_at = |t: f64| {
            let mut s = summary(0.1, 1.0, 1e-4, false);
            s.t_reached = t;
            s
        };
        let judge = |m1: RunSummary, m2: RunSummary| {
            let runs = Runs::from([
                ("M1".to_string(), (m1, &damped)),
                ("M2".to_string(), (m2, &damped)),
            ]);
            evaluate(&runs, 0.01, 10.0).swap_remove(6)
        };
        let c = judge(lost_at(2.0), lost_at(5.0));
        assert_eq!(c.verdict, Verdict::Fails);
        assert_eq!(c.measured, "M2 lost control at t = 5 s, M1 at t = 2 s");
        let c = judge(lost_at(5.0), lost_at(2.0));
        assert_eq!(c.verdict, Verdict::Holds);
        let c = judge(lost_at(2.0), summary(0.5, 1.0, 1e-4, true));
        assert_eq!(c.verdict, Verdict::Fails);
        assert_eq!(c.measured, "M1 lost control at t = 2 s, M2 did not");
    }

    /// A command held at its limit is smooth to the high-pass: where the run that looks the
    /// smoother was clipped for most of the window, the smoothness claim is not decided either
    /// way; where the rougher one was, the comparison stands.
    #[test]
    fn a_smoother_command_that_was_clipped_most_of_the_time_decides_nothing() {
        let rough = with_clip(1e-2, f64::INFINITY);
        let smooth_but_clipped = with_clip(1e-4, 4.0);
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-2, true), &rough));
        runs.insert(
            "M2".into(),
            (summary(0.5, 1.5, 1e-4, true), &smooth_but_clipped),
        );
        let claims = evaluate(&runs, 0.01, 10.0);
        for c in &claims[2..4] {
            assert_eq!(c.verdict, Verdict::Inconclusive, "{c:?}");
            assert!(
                c.measured
                    .ends_with("; at its limits 0 % vs 60 % of it (M2, the smoother, was clipped most of the time)"),
                "{}",
                c.measured
            );
        }
        assert!(table(&claims).contains("inconclusive"));
        // The same clipping on the rougher run leaves the verdict to the numbers.
        let rough_and_clipped = with_clip(1e-2, 4.0);
        let smooth = with_clip(1e-4, f64::INFINITY);
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), &smooth));
        runs.insert(
            "M2".into(),
            (summary(0.5, 1.5, 1e-2, true), &rough_and_clipped),
        );
        for c in &evaluate(&runs, 0.01, 10.0)[2..4] {
            assert_eq!(c.verdict, Verdict::Holds, "{c:?}");
        }
    }

    #[test]
    fn measured_numbers_have_three_digits() {
        for (x, text) in [
            (2.843e-2, "0.0284"),
            (4.372, "4.37"),
            (0.2393, "0.239"),
            (123.45, "123"),
            (1.234e-5, "1.23e-5"),
            (0.0, "0"),
        ] {
            assert_eq!(three_digits(x), text);
        }
    }

    /// The modes are compared over the window both flew, per mode, in metres.
    #[test]
    fn the_modes_of_m1_and_m2_are_compared_by_their_vibration() {
        let (damped, ringing) = (modal(Some(1.0)), modal(None));
        let mut runs = Runs::new();
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), &damped));
        runs.insert("M2".into(), (summary(0.5, 1.5, 1e-4, true), &ringing));
        let c = &evaluate(&runs, 0.01, 10.0)[5];
        assert_eq!(c.verdict, Verdict::Holds, "{c:?}");
        let m = |t: &Trajectory| rms(&vibration(t, 1, t.t.len()).unwrap());
        let (a, b) = (m(&damped), m(&ringing));
        assert!(a < b / 3.0, "{a} vs {b}");
        assert_eq!(
            c.measured,
            format!("0-10 s: {a:.2e}, {a:.2e}, {a:.2e} m vs {b:.2e}, {b:.2e}, {b:.2e} m")
        );
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), &ringing));
        runs.insert("M2".into(), (summary(0.5, 1.5, 1e-4, true), &damped));
        assert_eq!(evaluate(&runs, 0.01, 10.0)[5].verdict, Verdict::Fails);
        // Modes at rest in both runs decide nothing.
        let mut still = Trajectory::new(["eta1", "eta2", "eta3", "P"].map(String::from).to_vec());
        still.hinge_compliance = Some([COMPLIANCE; 3]);
        for k in 0..=100 {
            still.push(k as f64 * 0.01, &[0.0; 4]);
        }
        runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), &still));
        runs.insert("M2".into(), (summary(0.5, 1.5, 1e-4, true), &still));
        // Nor do they show M1 damping them (their ratios are 0 / 0).
        for c in &evaluate(&runs, 0.01, 10.0)[4..6] {
            assert_eq!(c.verdict, Verdict::Inconclusive, "{c:?}");
            assert!(c.measured.ends_with(" (no mode moved)"), "{}", c.measured);
        }
    }

    /// A flight that holds its trim leaves its modes at their deflection up to rounding (a
    /// few ε of η): no mode moved, whatever the ratios of that rounding are; a vibration of
    /// 1e-9 of η, far below any manoeuvre's, is motion.
    #[test]
    fn modes_held_at_their_deflection_up_to_rounding_did_not_move() {
        let held = |wobble: f64| {
            let mut t = Trajectory::new(["eta1", "eta2", "eta3", "P"].map(String::from).to_vec());
            t.hinge_compliance = Some([COMPLIANCE; 3]);
            let p = -7.2e4;
            for k in 0..=1000 {
                let eta = COMPLIANCE * p * (1.0 + wobble * (k as f64).sin());
                t.push(k as f64 * 0.01, &[eta, eta, eta, p]);
            }
            t
        };
        let (rounding, moving) = (held(4.0 * f64::EPSILON), held(1e-9));
        for (t, still) in [(&rounding, true), (&moving, false)] {
            let mut runs = Runs::new();
            runs.insert("M1".into(), (summary(0.5, 1.5, 1e-4, true), t));
            runs.insert("M2".into(), (summary(0.5, 1.5, 1e-4, true), t));
            for c in &evaluate(&runs, 0.01, 10.0)[4..6] {
                // Sustained either way: where it moved, neither claim holds.
                let expected = [Verdict::Fails, Verdict::Inconclusive][usize::from(still)];
                assert_eq!(c.verdict, expected, "{c:?}");
                assert_eq!(c.measured.ends_with(" (no mode moved)"), still, "{c:?}");
            }
        }
    }

    #[test]
    fn the_tracking_claim_gives_the_largest_errors_in_si() {
        let damped = modal(Some(1.0));
        let mut s = summary(0.305, 1.5, 1e-4, true);
        (s.v_err_max, s.h_err_max) = (10.14, 79.63);
        (s.v_err_max_pct_of_step, s.h_err_max_pct_of_step) = (3.38, 2.1757);
        let mut runs = Runs::from([("M1".to_string(), (s.clone(), &damped))]);
        assert_eq!(
            evaluate(&runs, 0.01, 10.0)[0].measured,
            "V 0.305 %, h 0.152 % (max 10.1 m/s, 79.6 m against the filtered command: \
             3.38 %, 2.18 % of the step)"
        );
        // A zero increment has no share of the step (summary.json's null): none is shown.
        s.v_err_max_pct_of_step = f64::NAN;
        runs.insert("M1".into(), (s, &damped));
        assert_eq!(
            evaluate(&runs, 0.01, 10.0)[0].measured,
            "V 0.305 %, h 0.152 % (max 10.1 m/s, 79.6 m against the filtered command)"
        );
    }
}
