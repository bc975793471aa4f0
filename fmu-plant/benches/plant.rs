//! Plant cost: the right-hand side of eqs. (1)–(4) at the paper's trim, and one 10 ms
//! communication step (the FMU's `do_step`, RK4 sub-steps of `max_step`) through the safe
//! `Model` face, i.e. without the C ABI.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fmi2_export::{Model, Value};
use ghv_plant::dynamics::derivatives;
use ghv_plant::fmu::Plant;
use ghv_plant::params::Params;
use ghv_plant::trim::trim;

/// A Real of the FMU by its variable name.
fn real(m: &Plant, name: &str) -> f64 {
    let v = Plant::info().variable(name).expect("variable");
    match m.get(v.vr).expect("get") {
        Value::Real(x) => x,
        other => panic!("{name}: {other:?}"),
    }
}

fn plant(c: &mut Criterion) {
    let mut fmu = Plant::instantiate().expect("instantiate");
    fmu.compute_initial_values().expect("initialise");
    // The FMU's default start, the paper's operating point (Mach 10, 30 km, level).
    let p = Params::default();
    let t = trim(&p, real(&fmu, "V0"), real(&fmu, "h0"), real(&fmu, "gamma0")).expect("trim");
    c.bench_function("plant_rhs", |b| {
        b.iter(|| derivatives(black_box(&p), black_box(&t.x), black_box(&t.u)))
    });

    let start = fmu.clone();
    c.bench_function("plant_do_step_10ms", |b| {
        b.iter_batched_ref(
            || start.clone(),
            |m| m.do_step(0.0, black_box(0.01)),
            criterion::BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, plant);
criterion_main!(benches);
