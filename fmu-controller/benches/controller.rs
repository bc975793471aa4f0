//! Controller cost on the paper's augmented system (eqs. 15–16 around the initial model, in
//! design coordinates): one M1 design cold (13 sweeps, where the gain stops moving) and warm
//! (one sweep from the last X, the on-line redesign), one M2 design, each with the controller's acceptance check; and one
//! `do_step` of 10 ms of the controller FMU's safe `Model` face with the redesign it does every
//! step by default.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fmi2_export::Model;
use ghv_controller::defaults::initial_model;
use ghv_controller::design::{design, Method, RankOneSettings, Start, WarmStart, PAPER_POLES};
use ghv_controller::fmu::Controller;

fn designs(c: &mut Criterion) {
    let m = initial_model().expect("initial model");
    let (a, b) = (m.a0, m.b0);
    let m2 = RankOneSettings::default();
    let cold = design(Method::Robust, &a, &b, &PAPER_POLES, &m2, Start::Cold).expect("M1");
    c.bench_function("m1_design_cold", |bench| {
        bench.iter(|| {
            design(
                Method::Robust,
                black_box(&a),
                &b,
                &PAPER_POLES,
                &m2,
                Start::Cold,
            )
        })
    });
    c.bench_function("m1_design_warm", |bench| {
        bench.iter(|| {
            design(
                Method::Robust,
                black_box(&a),
                &b,
                &PAPER_POLES,
                &m2,
                Start::Warm(WarmStart {
                    x: &cold.x,
                    v: Some(&cold.v),
                }),
            )
        })
    });
    c.bench_function("m2_design", |bench| {
        bench.iter(|| {
            design(
                Method::RankOne,
                black_box(&a),
                &b,
                &PAPER_POLES,
                &m2,
                Start::Cold,
            )
        })
    });
}

/// One instance stepped on, as in a flight: its workspace carries what the previous redesign
/// left (B's factors, κ₂'s singular vectors). The inputs stay at trim, so the identified model
/// rests and each redesign's sweep moves X little, as in the paper's case.
fn do_step(c: &mut Criterion) {
    let mut fmu = Controller::instantiate().expect("instantiate");
    fmu.compute_initial_values().expect("initialise");
    // Step k = 0 never redesigns; from k = 1 every step does.
    fmu.do_step(0.0, 0.01).expect("first step");
    let mut steps = 1u32;
    c.bench_function("controller_do_step_10ms_m1_redesign", |bench| {
        bench.iter(|| {
            let t = f64::from(steps) * 0.01;
            steps += 1;
            fmu.do_step(t, black_box(0.01))
        })
    });
}

criterion_group!(benches, designs, do_step);
criterion_main!(benches);
