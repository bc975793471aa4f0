//! The linearisation describes the nonlinear plant: a small elevon doublet from trim gives the
//! same 1 s response in the nonlinear model (RK4 at 1 ms) and in ẋ = A x + B u integrated
//! independently (RK4 at 0.1 ms), within 1 % of each state's peak excursion.

use ghv_plant::integrate::rk4_step;
use ghv_plant::state::{ELEVON, N_INPUT, N_STATE, STATE_NAMES};
use ghv_plant::{linearize::linearize, params::Params, trim::trim};
use nalgebra::{SMatrix, SVector};

const DOUBLET_RAD: f64 = 0.01 * std::f64::consts::PI / 180.0;
const DURATION_S: f64 = 1.0;
const STEP_S: f64 = 1e-3;
const LINEAR_SUBSTEPS: usize = 10;

/// +a for the first half, −a for the second: the step index decides, so both integrations
/// switch at the same instant.
fn doublet(step: usize, steps: usize) -> f64 {
    if 2 * step < steps {
        DOUBLET_RAD
    } else {
        -DOUBLET_RAD
    }
}

#[test]
fn elevon_doublet_matches_the_linear_model() {
    let p = Params::default();
    let t = trim(&p, 3026.0, 30_000.0, 0.0).unwrap();
    let (a, b) = linearize(&p, &t.x, &t.u);
    let steps = (DURATION_S / STEP_S).round() as usize;

    let mut x = t.x;
    let mut dx_lin = SVector::<f64, N_STATE>::zeros();
    let mut peak = [0.0_f64; N_STATE];
    let mut worst = [0.0_f64; N_STATE];
    for k in 0..steps {
        let mut u = t.u;
        u[ELEVON] += doublet(k, steps);
        x = rk4_step(&p, &x, &u, STEP_S);

        let mut du = SVector::<f64, N_INPUT>::zeros();
        du[ELEVON] = doublet(k, steps);
        let forcing = b * du;
        for _ in 0..LINEAR_SUBSTEPS {
            dx_lin = linear_rk4(&a, &forcing, &dx_lin, STEP_S / LINEAR_SUBSTEPS as f64);
        }
        for i in 0..N_STATE {
            peak[i] = peak[i].max(dx_lin[i].abs());
            worst[i] = worst[i].max((x[i] - t.x[i] - dx_lin[i]).abs());
        }
    }
    for i in 0..N_STATE {
        assert!(peak[i] > 0.0, "{} did not respond", STATE_NAMES[i]);
        let ratio = worst[i] / peak[i];
        assert!(
            ratio <= 0.01,
            "{}: nonlinear − linear = {:.2} % of the peak {:e}",
            STATE_NAMES[i],
            100.0 * ratio,
            peak[i]
        );
    }
}

fn linear_rk4(
    a: &SMatrix<f64, N_STATE, N_STATE>,
    forcing: &SVector<f64, N_STATE>,
    x: &SVector<f64, N_STATE>,
    dt: f64,
) -> SVector<f64, N_STATE> {
    let f = |x: &SVector<f64, N_STATE>| a * x + forcing;
    let k1 = f(x);
    let k2 = f(&(x + k1 * (0.5 * dt)));
    let k3 = f(&(x + k2 * (0.5 * dt)));
    let k4 = f(&(x + k3 * dt));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}
