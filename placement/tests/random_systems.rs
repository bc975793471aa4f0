//! Many random controllable systems (fixed seeds): every design places its poles.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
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
        // M1's eigenvectors are well conditioned (κ₂ ≤ 5·10⁵ here), so the closed loop has the
        // requested eigenvalues to near rounding (measured worst 2e-9); 1e-8 catches a gain
        // that is wrong anywhere near the spec's 1e-2 acceptance.
        let err = max_pole_error(&closed_loop_eigenvalues(&a, &b, &d.k), &poles);
        assert!(
            err < 1e-8,
            "trial {trial} (n = {n}): closed-loop eigenvalues off by {err:e}"
        );
        // The sweep count and κ₂ against scipy's: tests/python/test_placement_scipy.py.
        assert!(d.kappa >= 1.0 && d.kappa.is_finite());
    }
}

/// The stationarity stop (`gain_rtol`) ends the sweeps where the gain has stopped moving: the
/// gain is then the one that scipy's iteration, all its sweeps done, would give, to about the
/// rounding that those sweeps add (measured worst 2.5e-11 over 2 881 random systems, dense and
/// sparse, 287 of them stopped early; 9.9e-12 on the paper's system).
#[test]
fn the_stationarity_stop_keeps_the_gain_of_all_the_sweeps() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let scipy_iteration = RobustOptions {
        gain_rtol: 0.0,
        ..RobustOptions::default()
    };
    let (mut stopped, mut saved) = (0, 0);
    for trial in 0..400 {
        let (a, b, poles) = if trial % 3 == 2 {
            let n = rng.random_range(4..=9);
            random_sparse_problem(&mut rng, n, 2)
        } else {
            let n = rng.random_range(3..=9);
            random_problem(&mut rng, n, 2)
        };
        let Ok(full) = place_robust(&a, &b, &poles, &scipy_iteration, None) else {
            continue;
        };
        let d = place_robust(&a, &b, &poles, &RobustOptions::default(), None)
            .unwrap_or_else(|e| panic!("trial {trial}: {e}"));
        assert!(d.sweeps <= full.sweeps, "trial {trial}");
        if d.sweeps < full.sweeps {
            assert!(d.converged, "trial {trial}");
            stopped += 1;
            saved += full.sweeps - d.sweeps;
        }
        let rel = (&d.k - &full.k).norm() / full.k.norm();
        assert!(
            rel < 1e-10,
            "trial {trial}: stopped after {} of {} sweeps, gain off by {rel:e}",
            d.sweeps,
            full.sweeps
        );
    }
    // The stop fires where scipy's rule does not (43 systems, 534 sweeps saved, with this seed).
    assert!(
        stopped >= 10 && saved >= 100,
        "{stopped} stopped, {saved} sweeps saved"
    );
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
/// Controller-spec §4's acceptance of a design: every closed-loop eigenvalue within 1e-2 of its
/// requested pole, relative to |λ_requested|.
const EIG_RTOL: f64 = 1e-2;

/// Bauer–Fike radius of rounding: a change of A − B K by its own rounding, ε ‖A − B K‖ (the
/// Frobenius norm, ≥ ‖·‖₂), may move an eigenvalue by κ₂(X) times that, relative here to the
/// smallest requested |λ|. Where this exceeds [`EIG_RTOL`], not even the exact design rounded
/// to f64 is guaranteed to pass the spec's check, so the check cannot be asked of that system.
/// The limit is fixed by κ₂ and the gain's size before any eigenvalue is computed, not by the
/// error found. Here it excludes 3 of 60, κ₂ ≥ 2·10⁹ (the paper's M2 has 10⁹), one of them
/// 3e-2 off; a scipy-generated system with κ₂ = 4.4·10¹⁰ was found 1.44e-2 off.
fn rounding_radius(kappa: f64, closed: &DMatrix<f64>, poles: &[Complex64]) -> f64 {
    let smallest = poles.iter().map(|p| p.norm()).fold(f64::INFINITY, f64::min);
    kappa * f64::EPSILON * closed.norm() / smallest
}

#[test]
fn rank_one_design_places_the_characteristic_polynomial_and_poles_of_random_systems() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let q = DVector::from_element(2, std::f64::consts::FRAC_1_SQRT_2);
    let (mut within_spec, mut eig_checked) = (0, 0);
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
        // The coefficients are evaluated exactly from the f64 gain. A poorly controllable
        // random (A1, b) needs a gain so large that merely rounding it to f64 moves them past
        // the spec's 1e-9: there the rounding floor, a bound computed from the system and the
        // gain's size (not from the design's error), is the tolerance instead.
        let want = poly_from_roots(&poles);
        let err = poly_rel_error(&closed_loop_char_poly(&a, &b, &d.k), &want);
        let floor = char_poly_rounding_floor(&a, &b, &d.k, &want);
        assert!(
            err < CHAR_POLY_RTOL.max(floor),
            "trial {trial} (n = {n}): characteristic polynomial off by {err:e}, rounding floor {floor:e}"
        );
        if floor < CHAR_POLY_RTOL {
            within_spec += 1;
        }
        if rounding_radius(d.kappa, &closed, &poles) > EIG_RTOL {
            continue;
        }
        eig_checked += 1;
        let err = max_pole_error(&closed_loop_eigenvalues(&a, &b, &d.k), &poles);
        assert!(
            err < EIG_RTOL,
            "trial {trial} (n = {n}, κ₂ {:e}): closed-loop eigenvalues off by {err:e}",
            d.kappa
        );
    }
    // The floor and the exclusion are for the rare near-defective design, not most of them.
    assert!(
        within_spec * 10 >= SYSTEMS * 9,
        "{within_spec}/{SYSTEMS} held to 1e-9"
    );
    assert!(
        eig_checked * 10 >= SYSTEMS * 9,
        "eigenvalues checked on {eig_checked}/{SYSTEMS} systems only"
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

/// With one input each eigenvector is fixed by its pole: a warm start from another system's
/// design cannot change the design, which equals the cold one and places the poles.
#[test]
fn a_warm_start_with_one_input_gives_the_cold_design() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for n in [2, 4, 7] {
        let m = 1;
        let (a, b, poles) = random_problem(&mut rng, n, m);
        let (other_a, other_b, _) = random_problem(&mut rng, n, m);
        let opts = RobustOptions::default();
        let before = place_robust(&other_a, &other_b, &poles, &opts, None).expect("before");
        let cold = place_robust(&a, &b, &poles, &opts, None).expect("cold");
        let warm =
            place_robust(&a, &b, &poles, &opts, Some(WarmStart::from(&before))).expect("warm");
        let err = max_pole_error(&closed_loop_eigenvalues(&a, &b, &warm.k), &poles);
        assert!(err < 1e-8, "m = {m}: warm design off by {err:e}");
        assert!(
            (&warm.k - &cold.k).norm() <= 1e-12 * cold.k.norm(),
            "m = {m}: warm gain {} against cold {}",
            warm.k,
            cold.k
        );
    }
}

/// Warm one-sweep redesigns on sparse systems whose B has n − m zero rows (the structure the
/// warm spaces exploit, here also with zero rows that read only states no zero row reads, so
/// that no row is left to eliminate, as in a chain of integrators): from the cold design of a
/// 1 % different A, every redesign places the poles.
#[test]
fn warm_redesigns_of_sparse_structured_systems_place_the_poles() {
    let mut rng = ChaCha8Rng::seed_from_u64(78);
    let one_sweep = RobustOptions {
        maxiter: 1,
        ..RobustOptions::default()
    };
    let mut designed = 0;
    for trial in 0..200 {
        let n = rng.random_range(2..=9);
        let m = rng.random_range(1..n.min(4));
        let (a, b, poles) = random_sparse_problem(&mut rng, n, m);
        let before = a.map(|v| v * 1.01);
        let Ok(cold) = place_robust(&before, &b, &poles, &RobustOptions::default(), None) else {
            // Uncontrollable draws: half of A is zero.
            continue;
        };
        let warm = place_robust(&a, &b, &poles, &one_sweep, Some(WarmStart::from(&cold)))
            .unwrap_or_else(|e| panic!("trial {trial} (n = {n}, m = {m}): {e}"));
        // Sparse draws are often poorly conditioned (κ₂ up to 10⁶ and more): the eigenvalues
        // of even an exact gain rounded to f64 move by up to the rounding radius.
        let radius = rounding_radius(warm.kappa, &(&a - &b * &warm.k), &poles);
        if radius > 1e-4 {
            continue;
        }
        let err = max_pole_error(&closed_loop_eigenvalues(&a, &b, &warm.k), &poles);
        assert!(
            err < 1e-8_f64.max(10.0 * radius),
            "trial {trial} (n = {n}, m = {m}, κ₂ {:e}): poles off by {err:e}",
            warm.kappa
        );
        designed += 1;
    }
    assert!(designed >= 100, "only {designed} of 200 systems checked");
}

/// The smallest system, ẋ = 2x + 3u with the pole −1: every method finds K = 1.
#[test]
fn scalar_systems_are_placed_by_every_method() {
    let a = DMatrix::from_element(1, 1, 2.0);
    let b = DMatrix::from_element(1, 1, 3.0);
    let pole = [Complex64::new(-1.0, 0.0)];
    let designs = [
        place_robust(&a, &b, &pole, &RobustOptions::default(), None),
        place_unoptimised(&a, &b, &pole),
        place_rank_one(
            &a,
            &b,
            &pole,
            &DMatrix::zeros(1, 1),
            &DVector::from_element(1, 1.0),
        ),
    ];
    for (method, d) in designs.into_iter().enumerate() {
        let d = d.unwrap_or_else(|e| panic!("method {method}: {e}"));
        assert!(
            (d.k[(0, 0)] - 1.0).abs() < 1e-15,
            "method {method}: {}",
            d.k
        );
        assert_eq!(
            d.x.abs(),
            DMatrix::from_element(1, 1, 1.0),
            "method {method}"
        );
        assert_eq!(d.kappa, 1.0, "method {method}");
    }
}

/// A pole repeated as often as there are inputs, on systems whose A is large against the poles
/// (entries to 100): M1 places it, and the closed loop's eigenvalues, a multiple one small
/// against ‖A − B K‖ among them, are computed (the QR iteration deflates such a block once it
/// stagnates at the rounding level).
#[test]
fn robust_designs_place_a_pole_repeated_rank_b_times_on_large_systems() {
    let mut rng = ChaCha8Rng::seed_from_u64(43);
    let mut checked = 0;
    for trial in 0..100 {
        let n = rng.random_range(5..=9);
        let m = rng.random_range(2..=4);
        let (a, b, mut poles) = random_problem(&mut rng, n, m);
        let a = a * 100.0;
        let repeated = Complex64::new(-0.3, 0.0);
        let reals: Vec<usize> = (0..n).filter(|&i| poles[i].im == 0.0).take(m).collect();
        if reals.len() < m {
            continue;
        }
        for i in reals {
            poles[i] = repeated;
        }
        let d = place_robust(&a, &b, &poles, &RobustOptions::default(), None)
            .unwrap_or_else(|e| panic!("trial {trial} (n = {n}, m = {m}): {e}"));
        let closed = eigenvalues(&(&a - &b * &d.k))
            .unwrap_or_else(|e| panic!("trial {trial} (n = {n}, m = {m}): {e}"));
        let err = max_pole_error(&closed, &poles);
        let radius = rounding_radius(d.kappa, &(&a - &b * &d.k), &poles);
        assert!(
            err < 1e-8_f64.max(10.0 * radius),
            "trial {trial} (n = {n}, m = {m}, κ₂ {:e}): poles off by {err:e}",
            d.kappa
        );
        checked += 1;
    }
    assert!(
        checked >= 40,
        "only {checked} of 100 systems had m real poles to repeat"
    );
}
