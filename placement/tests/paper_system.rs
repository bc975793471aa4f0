//! The three designs on the paper-like augmented system (controller spec §3–§4).

mod common;

use common::*;
use nalgebra::DMatrix;
use pole_placement::{
    eigenvalues, max_pole_error, place_rank_one, place_robust, place_unoptimised, Design,
    RobustOptions,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn cold(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Design {
    place_robust(a, b, &paper_poles(), &RobustOptions::default(), None).expect("M1 design")
}

/// scipy's iteration to the sweep: no stationarity stop.
fn scipy_iteration() -> RobustOptions {
    RobustOptions {
        gain_rtol: 0.0,
        ..RobustOptions::default()
    }
}

/// Spec §4 reference values on the plant's initial model (the printed A0 differs slightly),
/// and how far a design may be from each: the rounding of the quoted digits. 3.08·10⁴ is
/// good to ±0.005·10⁴ (0.16 %), taken as ±0.5 %; 5.7·10³ to ±0.05·10³ (0.9 %), taken as ±1 %.
const REFERENCE_KAPPA_M1: (f64, f64) = (3.08e4, 0.005);
const REFERENCE_GAIN_NORM_M1: (f64, f64) = (5.7e3, 0.01);

/// |value / reference − 1| within the reference's relative tolerance.
fn near((reference, rtol): (f64, f64), value: f64) -> bool {
    (value / reference - 1.0).abs() <= rtol
}

#[test]
fn m1_places_the_poles_with_the_reference_conditioning() {
    let (a, b) = paper_design_system();
    let d = cold(&a, &b);
    assert!(
        max_pole_error(&d.poles, &paper_poles()) < 1e-8,
        "{:?}",
        d.poles
    );
    assert!(near(REFERENCE_KAPPA_M1, d.kappa), "κ₂ = {}", d.kappa);
    let gain_norm = d.k.clone().svd(false, false).singular_values.max();
    assert!(near(REFERENCE_GAIN_NORM_M1, gain_norm), "‖K‖ = {gain_norm}");
    // The spec: |det X| stays below √ε, so scipy's stopping test never fires and its
    // iteration is 30 sweeps; the gain stops moving long before.
    let scipy = place_robust(&a, &b, &paper_poles(), &scipy_iteration(), None).expect("M1");
    assert_eq!((scipy.sweeps, scipy.converged), (30, false));
    assert!(d.converged && d.sweeps < 20, "{} sweeps", d.sweeps);
    // Measured 9.9e-12: what the 17 sweeps it saves would still have changed.
    let rel = (&d.k - &scipy.k).norm() / scipy.k.norm();
    assert!(
        rel < 1e-10,
        "stopped {} sweeps early, gain off by {rel:e}",
        30 - d.sweeps
    );
    assert!((d.kappa / scipy.kappa - 1.0).abs() < 1e-10);
}

#[test]
fn m1_eigenvectors_satisfy_the_design_equation_with_the_pair_sign() {
    // eq. (20) in real form: (A − B K) X = X Λ_r, Λ_r's pair block [[a, b], [−b, a]], b = +1.
    let (a, b) = paper_design_system();
    let d = cold(&a, &b);
    let lambda = real_block_lambda(&d.poles);
    let closed = &a - &b * &d.k;
    let residual = (&closed * &d.x - &d.x * &lambda).norm();
    assert!(
        residual < 1e-9 * closed.norm() * d.x.norm(),
        "residual {residual}"
    );
}

#[test]
fn m2b_is_the_unswept_start_and_about_ten_times_worse() {
    let (a, b) = paper_design_system();
    let m1 = cold(&a, &b);
    let m2b = place_unoptimised(&a, &b, &paper_poles()).expect("M2b design");
    assert_eq!(m2b.sweeps, 0);
    assert!(max_pole_error(&m2b.poles, &paper_poles()) < 1e-8);
    let ratio = m2b.kappa / m1.kappa;
    // "κ₂(X) ≈ 3·10⁵, ten times M1's" (controller-spec §4).
    assert!((8.0..12.0).contains(&ratio), "κ ratio {ratio}");
}

#[test]
fn m2_places_the_characteristic_polynomial_but_is_far_less_robust() {
    let (a, b) = paper_design_system();
    let (k0, q) = paper_rank_one_setup();
    let m1 = cold(&a, &b);
    let m2 = place_rank_one(&a, &b, &paper_poles(), &k0, &q).expect("M2 design");
    let closed = &a - &b * &m2.k;
    let got = closed_loop_char_poly(&a, &b, &m2.k);
    let err = poly_rel_error(&got, &poly_from_roots(&paper_poles()));
    assert!(err < 1e-9, "characteristic polynomial off by {err}");
    assert!(max_pole_error(&m2.poles, &paper_poles()) < 1e-2);
    assert!(
        m2.kappa >= 100.0 * m1.kappa,
        "κ₂: M2 {} vs M1 {}",
        m2.kappa,
        m1.kappa
    );
    // X is the closed loop's eigenvector matrix.
    let residual = (&closed * &m2.x - &m2.x * real_block_lambda(&m2.poles)).norm();
    assert!(
        residual < 1e-6 * closed.norm() * m2.x.norm(),
        "residual {residual}"
    );
}

/// Every entry of the matrix times (1 + 1 % · U(−1, 1)).
fn perturbed(m: &DMatrix<f64>, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
    m.map(|v| v * (1.0 + 0.01 * rng.random_range(-1.0..1.0)))
}

/// Issue 3: after a 1 % change of A, B a warm-started M1 "converges in ≤ 2 sweeps to within 1 %
/// of the cold design's κ₂(X) or better". The stopping test never fires on this system, warm or
/// cold (controller-spec §4), so "converges" can only mean κ₂: scipy's iteration goes all 30
/// sweeps unconverged, and 2 sweeps reach within 1 % of the cold κ₂ and of the warm 30-sweep one.
#[test]
fn warm_start_after_a_one_percent_change_recovers_the_cold_conditioning_in_two_sweeps() {
    let (a, b) = paper_design_system();
    let before = cold(&a, &b);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (a2, b2) = (perturbed(&a, &mut rng), perturbed(&b, &mut rng));
    let reference = cold(&a2, &b2);
    let warm_from = |opts: RobustOptions| {
        place_robust(&a2, &b2, &paper_poles(), &opts, Some((&before).into())).expect("warm")
    };
    let full = warm_from(scipy_iteration());
    assert_eq!((full.sweeps, full.converged), (30, false));
    let warm = warm_from(RobustOptions {
        maxiter: 2,
        ..RobustOptions::default()
    });
    assert_eq!(warm.sweeps, 2);
    let err = max_pole_error(&closed_loop_eigenvalues(&a2, &b2, &warm.k), &paper_poles());
    assert!(err < 1e-8, "closed-loop eigenvalues off by {err:e}");
    for target in [reference.kappa, full.kappa] {
        assert!(
            warm.kappa <= 1.01 * target,
            "warm κ₂ {} after 2 sweeps vs {target}",
            warm.kappa
        );
    }
}

#[test]
fn one_sweep_redesign_from_its_own_x_stays_at_the_cold_design() {
    let (a, b) = paper_design_system();
    let d = cold(&a, &b);
    let opts = RobustOptions {
        maxiter: 1,
        ..RobustOptions::default()
    };
    let again = place_robust(&a, &b, &paper_poles(), &opts, Some((&d).into())).expect("warm");
    assert_eq!(again.sweeps, 1);
    let rel = (&again.k - &d.k).norm() / d.k.norm();
    // The cold design is at a fixed point of the sweep to within its last-sweep change.
    assert!(rel < 1e-6, "relative gain change {rel}");
}

#[test]
fn reported_poles_are_the_closed_loop_eigenvalues() {
    let (a, b) = paper_design_system();
    let d = cold(&a, &b);
    let direct = eigenvalues(&(&a - &b * &d.k)).expect("eigenvalues");
    assert!(max_pole_error(&direct, &d.poles) < 1e-12);
    // M1 encloses them (κ₂ = 3·10⁴): the bound holds the eigenvalues and is far inside the
    // controller's 1e-2.
    let bound = d.pole_bound.expect("M1 poles enclosed");
    assert!(
        max_pole_error(&direct, &paper_poles()) <= bound && bound < 1e-3,
        "{bound}"
    );
    // M2b (κ₂ = 3·10⁵) is beyond the enclosure's reach: its poles are computed, from K.
    let m2b = place_unoptimised(&a, &b, &paper_poles()).expect("M2b");
    assert_eq!(m2b.pole_bound, None);
    let direct = eigenvalues(&(&a - &b * &m2b.k)).expect("eigenvalues");
    assert!(max_pole_error(&direct, &m2b.poles) < 1e-12);
}

/// A pole repeated rank(B) = 2 times starts X with two equal columns (the same S_j): the sweeps
/// must separate them although X⁻¹ does not exist at the start (the updates then take their
/// planes from a QR, as scipy does).
#[test]
fn m1_places_a_pole_repeated_as_often_as_there_are_inputs() {
    let (a, b) = paper_design_system();
    let mut poles = paper_poles();
    let doubled = poles[0];
    let slot = poles
        .iter()
        .position(|p| p.im == 0.0 && *p != doubled)
        .unwrap();
    poles[slot] = doubled;
    let d = place_robust(&a, &b, &poles, &RobustOptions::default(), None).expect("M1 design");
    assert!(d.kappa.is_finite() && d.kappa < 1e8, "κ₂ = {}", d.kappa);
    // A double eigenvalue moves by √(rounding) under perturbation at worst.
    assert!(max_pole_error(&d.poles, &poles) < 1e-6, "{:?}", d.poles);
    // (A − B K) X = X Λ with Λ in X's column order: real poles ascending, then the pair.
    let mut order: Vec<_> = poles.iter().filter(|p| p.im == 0.0).copied().collect();
    order.sort_by(|p, q| p.re.total_cmp(&q.re));
    order.extend(
        poles
            .iter()
            .filter(|p| p.im < 0.0)
            .flat_map(|p| [*p, p.conj()]),
    );
    let residual = (&a - &b * &d.k) * &d.x - &d.x * real_block_lambda(&order);
    assert!(residual.norm() < 1e-8 * d.x.norm() * a.norm(), "{residual}");
}

/// M2 takes a repeated pole as Ackermann's formula does, by the characteristic polynomial; the
/// cyclic closed loop is then defective there (one eigenvector for the double eigenvalue), so
/// its computed eigenvalues split around it (9e-6, relative), well within the spec's 1e-2.
#[test]
fn m2_places_a_repeated_pole_by_its_characteristic_polynomial() {
    let (a, b) = paper_design_system();
    let (k0, q) = paper_rank_one_setup();
    let mut poles = paper_poles();
    poles[1] = poles[0];
    let m2 = place_rank_one(&a, &b, &poles, &k0, &q).expect("M2 design");
    let err = poly_rel_error(
        &closed_loop_char_poly(&a, &b, &m2.k),
        &poly_from_roots(&poles),
    );
    assert!(err < 1e-9, "characteristic polynomial off by {err}");
    let split = max_pole_error(&m2.poles, &poles);
    assert!(split < 1e-4, "computed eigenvalues off by {split:e}");
}
