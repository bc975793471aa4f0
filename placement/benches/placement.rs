//! Design cost on the paper-like 9-state, 2-input system: cold M1 (by default, stopped where the
//! sweeps no longer move the gain: 13 sweeps; and scipy's iteration, all 30), warm one-sweep M1
//! (the online redesign), and M2. Targets: cold ≤ 100 µs, warm ≤ 20 µs.
//!
//! Each design is made in a reused `Placer`, as the controller makes them: its buffers, B's
//! factors and (warm) the singular vectors of the last X are kept from one design to the next.
//! The controller bench's `m1_design_*` time designs with fresh buffers.

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use pole_placement::{place_robust, Design, Placer, RobustOptions};

fn designs(c: &mut Criterion) {
    let (a, b) = common::paper_design_system();
    let poles = common::paper_poles();
    let cold_opts = RobustOptions::default();
    let scipy_iteration = RobustOptions {
        gain_rtol: 0.0,
        ..cold_opts
    };
    let warm_opts = RobustOptions {
        maxiter: 1,
        ..cold_opts
    };
    let cold = place_robust(&a, &b, &poles, &cold_opts, None).expect("cold design");
    let (k0, q) = common::paper_rank_one_setup();
    let (n, m) = b.shape();
    let mut placer = Placer::with_size(n, m);
    let mut out = Design::with_size(n, m);

    c.bench_function("m1_cold", |bench| {
        bench.iter(|| placer.robust(black_box(&a), &b, &poles, &cold_opts, None, &mut out))
    });
    c.bench_function("m1_cold_30_sweeps", |bench| {
        bench.iter(|| placer.robust(black_box(&a), &b, &poles, &scipy_iteration, None, &mut out))
    });
    c.bench_function("m1_warm_one_sweep", |bench| {
        bench.iter(|| {
            placer.robust(
                black_box(&a),
                &b,
                &poles,
                &warm_opts,
                Some((&cold).into()),
                &mut out,
            )
        })
    });
    c.bench_function("m2_rank_one", |bench| {
        bench.iter(|| placer.rank_one(black_box(&a), &b, &poles, &k0, &q, &mut out))
    });
}

criterion_group!(benches, designs);
criterion_main!(benches);
