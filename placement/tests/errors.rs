//! Bad input gives an error, never a panic.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use pole_placement::{
    eigenvalues, place_rank_one, place_robust, place_unoptimised, Design, PlaceError, Placer,
    RobustOptions, WarmStart,
};

fn re(v: f64) -> Complex64 {
    Complex64::new(v, 0.0)
}

fn robust(a: &DMatrix<f64>, b: &DMatrix<f64>, p: &[Complex64]) -> Result<(), PlaceError> {
    place_robust(a, b, p, &RobustOptions::default(), None).map(|_| ())
}

/// x₃ is reached by no input and has eigenvalue 3.
fn uncontrollable() -> (DMatrix<f64>, DMatrix<f64>) {
    let a = DMatrix::from_diagonal(&DVector::from_vec(vec![-1.0, 2.0, 3.0]));
    let b = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.5, 1.0, 0.0, 0.0]);
    (a, b)
}

#[test]
fn wrong_sizes() {
    let (a, b) = paper_design_system();
    let poles = paper_poles();
    let shape = |r: Result<(), PlaceError>| matches!(r, Err(PlaceError::Shape(_)));
    assert!(shape(robust(&a.columns(0, 8).into_owned(), &b, &poles)));
    assert!(shape(robust(&a, &b.rows(0, 8).into_owned(), &poles)));
    assert!(shape(robust(&a, &DMatrix::zeros(9, 0), &poles)));
    assert!(shape(robust(&a, &b, &poles[1..])));
    let opts = RobustOptions::default();
    let bad_warm = DMatrix::identity(8, 8);
    assert!(shape(
        place_robust(&a, &b, &poles, &opts, Some(WarmStart::from_x(&bad_warm))).map(|_| ())
    ));
    let x = DMatrix::identity(9, 9);
    let bad_v = WarmStart {
        x: &x,
        v: Some(&bad_warm),
    };
    assert!(shape(
        place_robust(&a, &b, &poles, &opts, Some(bad_v)).map(|_| ())
    ));
    let (k0, q) = paper_rank_one_setup();
    assert!(shape(
        place_rank_one(&a, &b, &poles, &k0.transpose(), &q).map(|_| ())
    ));
    assert!(shape(
        place_rank_one(&a, &b, &poles, &k0, &q.rows(0, 1).into_owned()).map(|_| ())
    ));
}

/// A placer sized for a system no design can have (no inputs, more inputs than states) is
/// made without its buffers, and its designs report the sizes as wrong.
#[test]
fn a_placer_for_impossible_sizes_refuses_the_designs() {
    let (a, b) = paper_design_system();
    let poles = paper_poles();
    for (n, m) in [(9, 0), (2, 3), (0, 0)] {
        let mut placer = Placer::with_size(n, m);
        let mut out = Design::empty();
        let wide = DMatrix::zeros(n, m);
        let square = DMatrix::zeros(n, n);
        let r = placer.robust(
            &square,
            &wide,
            &poles[..n],
            &RobustOptions::default(),
            None,
            &mut out,
        );
        assert!(matches!(r, Err(PlaceError::Shape(_))), "{n} × {m}: {r:?}");
        // The placer still serves a system of a possible size.
        let r = placer.robust(&a, &b, &poles, &RobustOptions::default(), None, &mut out);
        assert!(r.is_ok(), "{n} × {m}, then 9 × 2: {r:?}");
    }
}

#[test]
fn rank_deficient_input_matrix() {
    let (a, _) = paper_design_system();
    let b = DMatrix::from_fn(9, 2, |r, _| r as f64);
    assert!(matches!(
        robust(&a, &b, &paper_poles()),
        Err(PlaceError::Shape(_))
    ));
}

#[test]
fn non_finite_entries() {
    let (a, b) = paper_design_system();
    let poles = paper_poles();
    let mut bad_a = a.clone();
    bad_a[(3, 4)] = f64::NAN;
    assert_eq!(robust(&bad_a, &b, &poles), Err(PlaceError::NonFinite("A")));
    let mut bad_b = b.clone();
    bad_b[(7, 0)] = f64::INFINITY;
    assert_eq!(robust(&a, &bad_b, &poles), Err(PlaceError::NonFinite("B")));
    let mut bad_poles = poles.clone();
    bad_poles[0] = re(f64::NAN);
    assert_eq!(
        robust(&a, &b, &bad_poles),
        Err(PlaceError::NonFinite("poles"))
    );
    let mut warm = DMatrix::identity(9, 9);
    warm[(0, 0)] = f64::NAN;
    let r = place_robust(
        &a,
        &b,
        &poles,
        &RobustOptions::default(),
        Some(WarmStart::from_x(&warm)),
    );
    assert_eq!(r.map(|_| ()), Err(PlaceError::NonFinite("warm X")));
    let good_x = DMatrix::identity(9, 9);
    let nan_v = WarmStart {
        x: &good_x,
        v: Some(&warm),
    };
    let r = place_robust(&a, &b, &poles, &RobustOptions::default(), Some(nan_v));
    assert_eq!(r.map(|_| ()), Err(PlaceError::NonFinite("warm V")));
    let (mut k0, q) = paper_rank_one_setup();
    k0[(0, 0)] = f64::NAN;
    let r = place_rank_one(&a, &b, &poles, &k0, &q).map(|_| ());
    assert_eq!(r, Err(PlaceError::NonFinite("K0")));
}

#[test]
fn pole_repeated_more_than_rank_b_times() {
    let (a, b) = paper_design_system();
    let mut poles = paper_poles();
    poles[1] = poles[0];
    poles[2] = poles[0];
    assert_eq!(
        robust(&a, &b, &poles),
        Err(PlaceError::RepeatedPole(poles[0], 2))
    );
    // Twice is allowed with two inputs.
    poles[2] = re(-7.0);
    assert_eq!(robust(&a, &b, &poles), Ok(()));
}

#[test]
fn unpaired_complex_pole() {
    let (a, b) = paper_design_system();
    let mut poles = paper_poles();
    let lonely = Complex64::new(-3.0, 0.5);
    poles[4] = lonely;
    assert_eq!(
        robust(&a, &b, &poles),
        Err(PlaceError::UnpairedComplex(lonely))
    );
    assert!(matches!(
        place_unoptimised(&a, &b, &poles),
        Err(PlaceError::UnpairedComplex(_))
    ));
}

#[test]
fn uncontrollable_mode_requested_or_not() {
    let (a, b) = uncontrollable();
    // Requesting the mode itself: the rank decision on U1ᵀ(A − λI) catches it.
    let at_mode = [re(3.0), re(-1.0), re(-2.0)];
    assert_eq!(
        robust(&a, &b, &at_mode),
        Err(PlaceError::Uncontrollable(re(3.0)))
    );
    // Elsewhere: X comes out singular and the PBH test names the mode.
    let elsewhere = [re(-1.0), re(-2.0), re(-3.0)];
    assert_eq!(
        robust(&a, &b, &elsewhere),
        Err(PlaceError::Uncontrollable(re(3.0)))
    );
    let q = DVector::from_vec(vec![1.0, 1.0]);
    let r = place_rank_one(&a, &b, &elsewhere, &DMatrix::zeros(2, 3), &q).map(|_| ());
    assert!(matches!(r, Err(PlaceError::Uncontrollable(p)) if (p - re(3.0)).norm() < 1e-12));
}

#[test]
fn rank_one_direction_that_misses_a_mode() {
    // q selects input 1 only, which does not reach x₁.
    let a = DMatrix::from_diagonal(&DVector::from_vec(vec![-1.0, 2.0]));
    let b = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
    let q = DVector::from_vec(vec![0.0, 1.0]);
    let r = place_rank_one(&a, &b, &[re(-1.5), re(-2.0)], &DMatrix::zeros(2, 2), &q);
    assert_eq!(r.map(|_| ()), Err(PlaceError::Uncontrollable(re(-1.0))));
}

#[test]
fn overflowing_gain_is_a_numerical_failure() {
    // Poles of 1e200 need a gain of 1e200/‖B‖, beyond f64 for ‖B‖ = 1e-120.
    let (a, b) = paper_design_system();
    let far: Vec<Complex64> = paper_poles().iter().map(|p| p * 1e200).collect();
    let r = robust(&a, &(b * 1e-120), &far);
    assert!(matches!(r, Err(PlaceError::Numerical(_))), "{r:?}");
}

#[test]
fn eigenvalues_of_non_finite_or_non_square_matrices() {
    assert!(matches!(
        eigenvalues(&DMatrix::zeros(3, 2)),
        Err(PlaceError::Shape(_))
    ));
    let m = DMatrix::from_element(2, 2, f64::INFINITY);
    assert!(matches!(eigenvalues(&m), Err(PlaceError::NonFinite(_))));
}

#[test]
fn extreme_magnitudes_give_results_or_errors_never_panics() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
    let opts = RobustOptions::default();
    let (mut designed, mut solved) = (0, 0);
    for _ in 0..200 {
        let n = rng.random_range(1..=6);
        let m = rng.random_range(1..=n);
        let mut wild = |_: usize, _: usize| {
            let exponent = rng.random_range(-300.0..300.0);
            rng.random_range(-1.0..1.0) * 10f64.powf(exponent)
        };
        let a = DMatrix::from_fn(n, n, &mut wild);
        let b = DMatrix::from_fn(n, m, &mut wild);
        let k0 = DMatrix::from_fn(m, n, &mut wild);
        let poles: Vec<Complex64> = (0..n).map(|i| re(-1.0 - i as f64)).collect();
        let q = DVector::from_element(m, 1.0);
        // Each call must return, Ok or Err (a panic fails the test), and an Ok is a design
        // whose every figure is a number: a silent NaN or infinity would pass for a gain.
        for (method, design) in [
            ("M1", place_robust(&a, &b, &poles, &opts, None)),
            ("M2b", place_unoptimised(&a, &b, &poles)),
            ("M2", place_rank_one(&a, &b, &poles, &k0, &q)),
        ] {
            if let Ok(d) = design {
                designed += 1;
                let finite = |m: &DMatrix<f64>| m.iter().all(|v| v.is_finite());
                assert!(
                    finite(&d.k) && finite(&d.x) && finite(&d.v),
                    "{method}: {d:?}"
                );
                assert!(
                    d.kappa >= 1.0 && d.kappa.is_finite(),
                    "{method}: κ₂ {}",
                    d.kappa
                );
                assert!(
                    d.poles.len() == n && d.poles.iter().all(|p| p.is_finite()),
                    "{method}: {:?}",
                    d.poles
                );
                assert!(d.pole_bound.is_none_or(|e| e <= 1e-3), "{method}");
            }
        }
        if let Ok(values) = eigenvalues(&a) {
            solved += 1;
            assert!(values.len() == n && values.iter().all(|v| v.is_finite()));
        }
    }
    // Some of these systems are designable (66 designs with this seed), and some spectra
    // computable: the checks above ran.
    assert!(designed > 10, "{designed}");
    assert!(solved > 10, "{solved}");
}

#[test]
fn options_outside_their_domain_are_refused_as_options() {
    let (a, b) = paper_design_system();
    let poles = paper_poles();
    let opts = RobustOptions::default();
    for bad in [
        RobustOptions { maxiter: 0, ..opts },
        RobustOptions {
            rtol: f64::NAN,
            ..opts
        },
        RobustOptions { rtol: 2.0, ..opts },
        RobustOptions {
            gain_rtol: f64::NAN,
            ..opts
        },
        RobustOptions {
            gain_rtol: -1e-11,
            ..opts
        },
    ] {
        assert!(
            matches!(
                place_robust(&a, &b, &poles, &bad, None),
                Err(PlaceError::BadOptions(_))
            ),
            "{bad:?}"
        );
    }
}
