//! The dense kernels on 9×9 (the controller's state dimension) against nalgebra's `Schur` and
//! `SVD` on `DMatrix`. Targets: eigenvalues ≤ 3 µs, singular values ≤ 3 µs.
//!
//! The kernels are crate-private, so their module is compiled into this bench directly;
//! `crate::PlaceError` then resolves to the import below.

// Cargo builds harness-less benches with cfg(test), so the kernels' unit tests come along
// without a harness to run them: their helpers are unused here, and only here.
#[path = "../src/dense/mod.rs"]
#[allow(dead_code, unused_imports)]
mod dense;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, Schur, SVD};
use num_complex::Complex64;
use pole_placement::PlaceError; // crate::PlaceError for the included kernels
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 9;

/// A random 9×9 with entries in [−1, 1]: well conditioned with high probability, a mix of real
/// and complex eigenvalues.
fn random_matrix(seed: u64) -> DMatrix<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    DMatrix::from_fn(N, N, |_, _| rng.random_range(-1.0..1.0))
}

fn eigenvalues(c: &mut Criterion) {
    let m = random_matrix(1);
    let input: [f64; N * N] = m.as_slice().try_into().expect("9x9");
    c.bench_function("eigenvalues_9x9_dense", |bench| {
        bench.iter(|| {
            let mut a = black_box(input);
            let mut out = [Complex64::new(0.0, 0.0); N];
            dense::eigen::eigenvalues_in_place(&mut a, N, &mut out).map(|()| out)
        })
    });
    c.bench_function("eigenvalues_9x9_nalgebra_schur", |bench| {
        bench.iter(|| {
            Schur::try_new(black_box(&m).clone(), f64::EPSILON, 1000)
                .map(|s| s.complex_eigenvalues())
        })
    });
}

fn singular_values(c: &mut Criterion) {
    let m = random_matrix(2);
    let input: [f64; N * N] = m.as_slice().try_into().expect("9x9");
    c.bench_function("singular_values_9x9_dense", |bench| {
        bench.iter(|| {
            let mut a = black_box(input);
            let mut out = [0.0; N];
            dense::singular::singular_values_in_place(&mut a, N, N, &mut out).map(|()| out)
        })
    });
    c.bench_function("singular_values_9x9_nalgebra_svd", |bench| {
        bench.iter(|| {
            SVD::try_new(black_box(&m).clone(), false, false, f64::EPSILON, 1000)
                .map(|s| s.singular_values)
        })
    });
}

criterion_group!(benches, eigenvalues, singular_values);
criterion_main!(benches);
