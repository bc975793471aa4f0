//! The paper's case closed around the elastic plant model in plain Rust (no FMI): 10 ms
//! communication steps, 10 RK4 sub-steps of the plant per step, a +300 m/s / +3660 m command.
//! Reference behaviour (controller-spec §4 and issue 4): M1 tracks with max |V − V*| ≈ 10 m/s
//! and max |h − h*| ≈ 80 m over 400 s, α_r within about −0.2°…+1.2°, throttle peak ≈ 0.31,
//! elevon within about −7.9°…−3.4°;
//! M2 loses the vehicle at about 0.8 s, M2b (unoptimised) at about 2 s.
//!
//! This loop calls the models directly (no FMI, the plant integrated here); `ghv run` flies the
//! same case through both FMUs and `tests/rust/paper_case.rs` checks it against the same
//! expectations (M1's figures from the same file, `tests/reference/paper-case-m1.json`).

use ghv_controller::controller::{AdaptivePif, Settings, StepReport};
use ghv_controller::defaults::{initial_model, PAPER_GAMMA_RAD, PAPER_H_M, PAPER_V_MPS};
use ghv_controller::design::{design, Method, RankOneSettings, Start, PAPER_POLES};
use ghv_controller::State;
use ghv_plant::{integrate::rk4_step, params::Params, trim::trim};
use nalgebra::Vector2;

#[path = "../../tests/reference/reference.rs"]
mod reference;
use reference::assert_matches_reference;

const STEP_S: f64 = 0.01;
const SUBSTEPS: usize = 10;
/// The vehicle counts as lost beyond this |α_r| (interfaces.md §3).
const LOST_ALPHA_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// When M2 and M2b lose the vehicle (controller-spec §4: ≈ 0.8 s, about 2 s), and how far from
/// that a run may be (s).
const M2_LOST_S: (f64, f64) = (0.8, 0.15);
const M2B_LOST_S: (f64, f64) = (2.0, 0.3);

/// Asserts that `f` lost the vehicle within `tolerance` of `expected` (s).
fn assert_lost_at(f: &Flight, (expected, tolerance): (f64, f64)) {
    assert!(
        f.lost && (f.t_reached_s - expected).abs() <= tolerance,
        "lost: {}, at {} s; expected lost at {expected} ± {tolerance} s",
        f.lost,
        f.t_reached_s
    );
}

#[derive(Debug, Default)]
struct Flight {
    t_reached_s: f64,
    lost: bool,
    v_err_max: f64,
    h_err_max: f64,
    alpha_min_deg: f64,
    alpha_max_deg: f64,
    throttle_max: f64,
    elevon_min_deg: f64,
    elevon_max_deg: f64,
    designs: u32,
    rejected: u32,
    /// ‖Θ̂ − Θ0‖_F / ‖Θ0‖_F at the end.
    theta_change: f64,
    /// M1 only: the largest ‖K − K_cold‖_F / ‖K_cold‖_F, every [`COLD_CHECK_EVERY`] steps, of
    /// the warm-started gain in use against a cold design on the same Θ̂.
    warm_drift_max: f64,
}

/// Steps between the cold designs a robust flight's warm gain is compared with (5 s).
const COLD_CHECK_EVERY: usize = 500;

fn fly(method: Method, t_end_s: f64) -> Flight {
    let p = Params::default();
    let mut x = trim(&p, PAPER_V_MPS, PAPER_H_M, PAPER_GAMMA_RAD).unwrap().x;
    let mut c = AdaptivePif::new(Settings {
        method,
        ..Settings::new(initial_model().unwrap())
    })
    .unwrap();
    let theta0 = *c.theta();
    let z_ref = c.filtered_command() + Vector2::new(300.0, 3660.0);
    let mut f = Flight {
        alpha_min_deg: f64::INFINITY,
        alpha_max_deg: f64::NEG_INFINITY,
        elevon_min_deg: f64::INFINITY,
        elevon_max_deg: f64::NEG_INFINITY,
        ..Flight::default()
    };
    let steps = (t_end_s / STEP_S).round() as usize;
    for k in 0..steps {
        let measured = State::from_fn(|i, _| x[i]);
        let (star, u) = (c.filtered_command(), c.command());
        f.v_err_max = f.v_err_max.max((x[0] - star[0]).abs());
        f.h_err_max = f.h_err_max.max((x[2] - star[1]).abs());
        f.alpha_min_deg = f.alpha_min_deg.min(x[3].to_degrees());
        f.alpha_max_deg = f.alpha_max_deg.max(x[3].to_degrees());
        f.throttle_max = f.throttle_max.max(u[0]);
        f.elevon_min_deg = f.elevon_min_deg.min(u[1].to_degrees());
        f.elevon_max_deg = f.elevon_max_deg.max(u[1].to_degrees());
        f.t_reached_s = k as f64 * STEP_S;
        if !x.iter().all(|v| v.is_finite()) || x[3].abs() > LOST_ALPHA_RAD {
            f.lost = true;
            break;
        }
        if c.step(&measured, &z_ref, STEP_S).unwrap() != StepReport::Done {
            f.lost = true;
            break;
        }
        // The gain in use was designed from the Θ̂ this very step identified (spec §3); at
        // k = 0 there is no redesign yet (the initial cold design is in use).
        if method == Method::Robust && k > 0 && k % COLD_CHECK_EVERY == 0 {
            let theta = c.theta();
            let (a, b) = (
                theta.fixed_view::<5, 5>(0, 0),
                theta.fixed_view::<5, 2>(0, 5),
            );
            let cold = design(
                Method::Robust,
                &a.into_owned(),
                &b.into_owned(),
                &PAPER_POLES,
                &RankOneSettings::default(),
                Start::Cold,
            )
            .unwrap();
            let drift = (c.design().k - cold.k).norm() / cold.k.norm();
            f.warm_drift_max = f.warm_drift_max.max(drift);
        }
        for _ in 0..SUBSTEPS {
            x = rk4_step(&p, &x, &[u[0], u[1]], STEP_S / SUBSTEPS as f64);
        }
    }
    f.designs = c.designs();
    f.rejected = c.designs_rejected();
    f.theta_change = (c.theta() - theta0).norm() / theta0.norm();
    eprintln!("{method:?}: {f:?}");
    f
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a 400 s closed-loop run: use --release")]
fn robust_design_tracks_the_paper_case_for_400_s() {
    let f = fly(Method::Robust, 400.0);
    assert!(!f.lost, "lost at {} s", f.t_reached_s);
    assert_matches_reference(&[
        ("v_err_max", f.v_err_max),
        ("h_err_max", f.h_err_max),
        ("alpha_min_deg", f.alpha_min_deg),
        ("alpha_max_deg", f.alpha_max_deg),
        ("throttle_max", f.throttle_max),
        ("elevon_min_deg", f.elevon_min_deg),
        ("elevon_max_deg", f.elevon_max_deg),
    ]);
    assert_eq!(f.rejected, 0);
    // Controller-spec §4: on the paper's case a warm one-sweep redesign every step stays within
    // 4e-6 (relative K) of a cold design (30 sweeps there; the stationarity stop's 13 give
    // the same gain to 1e-11).
    assert!(
        f.warm_drift_max > 0.0 && f.warm_drift_max < 4e-6,
        "warm against cold gain: {:.3e}",
        f.warm_drift_max
    );
    // Controller-spec §5: with α = 0.001 Θ̂ moves by well under 1 % over 400 s.
    assert!(
        f.theta_change > 0.0 && f.theta_change < 0.01,
        "Θ̂ moved {}",
        f.theta_change
    );
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a closed-loop run: use --release")]
fn rank_one_design_loses_the_vehicle_at_about_0_8_s() {
    assert_lost_at(&fly(Method::RankOne, 5.0), M2_LOST_S);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a closed-loop run: use --release")]
fn unoptimised_design_loses_the_vehicle_at_about_2_s() {
    assert_lost_at(&fly(Method::Unoptimised, 10.0), M2B_LOST_S);
}
