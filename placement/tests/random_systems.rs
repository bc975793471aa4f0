//! Many random controllable systems (fixed seeds): every design places its poles.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use pole_placement::{
    eigenvalues, max_pole_error, place_rank_one, place_robust, place_unoptimised, Design, Placer,
    RobustOptions, WarmStart,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SYSTEMS: usize = 60;

#[test]
fn robust_design_places_the_poles_of_random_systems() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    for trial in 0..SYSTEMS {
        let n = rng.random_range(3..=9);
        let (a, b, poles) = random_problem(&mut rng, n, 2);
        let d = place_robust(&a, &b, &poles, &RobustOptions::default(), None)
            .unwrap_or_else(|e| panic!("trial {trial}: {e}"));
        let err = max_pole_error(&d.poles, &poles);
        assert!(err < 1e-8, "trial {trial} (n = {n}): pole error {err}");
        assert!(d.kappa >= 1.0 && d.kappa.is_finite());
        assert!(d.sweeps >= 1 && d.sweeps <= 30);
    }
}

/// A reused Placer keeps buffers and the factors of the last B, yet a design depends on its
/// inputs only: designs in it, cold and warm, on systems that change B, keep it, and come back
/// to an earlier one, equal designs in fresh Placers bit for bit (what a restored simulation
/// state needs to replay).
#[test]
fn a_reused_placer_designs_as_a_fresh_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let n = 7;
    let problems: Vec<_> = (0..4).map(|_| random_problem(&mut rng, n, 2)).collect();
    let mut placer = Placer::with_size(n, 2);
    let mut reused = Design::with_size(n, 2);
    let one_sweep = RobustOptions {
        maxiter: 1,
        ..RobustOptions::default()
    };
    let same = |x: &DMatrix<f64>, y: &DMatrix<f64>| {
        x.iter()
            .zip(y.iter())
            .all(|(u, v)| u.to_bits() == v.to_bits())
    };
    let mut last: Option<Design> = None;
    // B changes, stays (A changes), returns; every other design is warm from the last one.
    let sequence = [(0, 0), (1, 1), (1, 2), (3, 3), (0, 0), (0, 2)];
    for (step, &(ab, poles)) in sequence.iter().enumerate() {
        let (a, _, _) = &problems[poles];
        let (_, b, p) = &problems[ab];
        let (opts, warm) = match &last {
            Some(d) if step % 2 == 1 => (one_sweep, Some(WarmStart::from(d))),
            _ => (RobustOptions::default(), None),
        };
        let fresh = place_robust(a, b, p, &opts, warm).expect("fresh");
        placer
            .robust(a, b, p, &opts, warm, &mut reused)
            .expect("reused");
        assert!(
            same(&fresh.k, &reused.k) && same(&fresh.x, &reused.x),
            "step {step}"
        );
        assert!(same(&fresh.v, &reused.v), "step {step}");
        assert_eq!(fresh.kappa.to_bits(), reused.kappa.to_bits(), "step {step}");
        last = Some(fresh);
    }
}

/// Where a design reports its poles as enclosed, the eigenvalues of A − B K, computed afresh by
/// the QR algorithm, lie within the bound of the requested poles (the enclosure is sound), and
/// the enclosure is used on most of these well-conditioned systems (it is not a dead branch).
#[test]
fn enclosed_poles_hold_the_closed_loop_eigenvalues_of_random_systems() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut enclosed = 0;
    for trial in 0..SYSTEMS {
        let n = rng.random_range(3..=9);
        let (a, b, poles) = random_problem(&mut rng, n, 2);
        let designs = [
            place_robust(&a, &b, &poles, &RobustOptions::default(), None),
            place_unoptimised(&a, &b, &poles),
        ];
        for d in designs {
            let d = d.unwrap_or_else(|e| panic!("trial {trial}: {e}"));
            let Some(bound) = d.pole_bound else { continue };
            enclosed += 1;
            assert!(bound <= 1e-3, "trial {trial}: bound {bound}");
            let direct = eigenvalues(&(&a - &b * &d.k)).expect("eigenvalues");
            let err = max_pole_error(&direct, &poles);
            assert!(
                err <= bound,
                "trial {trial}: error {err:e} beyond the bound {bound:e}"
            );
            // The centres are as good as the computed eigenvalues.
            assert!(max_pole_error(&d.poles, &poles) < 1e-8, "trial {trial}");
        }
    }
    assert!(
        enclosed > SYSTEMS,
        "only {enclosed} of {} designs enclosed",
        2 * SYSTEMS
    );
}

/// Spec tolerance on the characteristic polynomial's coefficients.
const CHAR_POLY_RTOL: f64 = 1e-9;

#[test]
fn rank_one_design_places_the_characteristic_polynomial_of_random_systems() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let q = DVector::from_element(2, std::f64::consts::FRAC_1_SQRT_2);
    let mut within_spec = 0;
    for trial in 0..SYSTEMS {
        let n = rng.random_range(2..=9);
        let (a, b, poles) = random_problem(&mut rng, n, 2);
        let k0 = DMatrix::from_fn(2, n, |_, _| rng.random_range(-0.1..0.1));
        let d = place_rank_one(&a, &b, &poles, &k0, &q)
            .unwrap_or_else(|e| panic!("trial {trial}: {e}"));
        // X must be the closed loop's eigenvector matrix, wherever that is well defined: beyond
        // κ₂ ≈ 1e8 the loop is close to defective and its eigenvectors are ill-determined.
        let closed = &a - &b * &d.k;
        let residual = (&closed * &d.x - &d.x * real_block_lambda(&d.poles)).norm();
        assert!(
            d.kappa > 1e8 || residual < 1e-9 * closed.norm() * d.x.norm(),
            "trial {trial}: X is not the eigenvector matrix (residual {residual:e}, κ {:e})",
            d.kappa
        );
        let want = poly_from_roots(&poles);
        let err = poly_rel_error(&closed_loop_char_poly(&a, &b, &d.k), &want);
        if err < CHAR_POLY_RTOL {
            within_spec += 1;
            continue;
        }
        // A poorly controllable random (A1, b) needs a large k whose mere rounding to f64
        // moves the coefficients past 1e-9: measure that floor by rounding-sized changes of K.
        let floor = (0..2)
            .map(|_| {
                let kp =
                    d.k.map(|v| v * (1.0 + f64::EPSILON * rng.random_range(-1.0..1.0)));
                poly_rel_error(&closed_loop_char_poly(&a, &b, &kp), &want)
            })
            .fold(0.0, f64::max);
        assert!(
            err < CHAR_POLY_RTOL.max(10.0 * floor),
            "trial {trial} (n = {n}): characteristic polynomial off by {err:e}, rounding floor {floor:e}"
        );
    }
    // Most random systems are well enough conditioned for the spec's tolerance itself.
    assert!(
        within_spec * 10 >= SYSTEMS * 9,
        "{within_spec}/{SYSTEMS} within 1e-9"
    );
}

#[test]
fn single_input_and_full_input_systems_need_no_sweeps() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for m in [1, 4] {
        let (a, b, poles) = random_problem(&mut rng, 4, m);
        let d = place_robust(&a, &b, &poles, &RobustOptions::default(), None).expect("design");
        assert_eq!(d.sweeps, 0);
        assert!(max_pole_error(&d.poles, &poles) < 1e-8);
        if m == 4 {
            assert!((d.kappa - 1.0).abs() < 1e-12);
        }
    }
}
