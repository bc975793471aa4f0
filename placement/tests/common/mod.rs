//! Shared test systems: the paper-like augmented system in design coordinates, random systems,
//! and an independent characteristic polynomial.

#![allow(dead_code)] // each test binary uses its own subset

use nalgebra::DMatrix;
use num_bigint::BigInt;
use num_complex::Complex64;
use num_rational::BigRational;
use num_traits::{One, ToPrimitive, Zero};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Rigid 5-state model as printed in plant-spec §8 (x = [V, γ, h, α, q], u = [δ_T, δ_e]).
/// The plant's own linearisation differs slightly; these printed values are what the spec
/// states, so the tests use them.
pub fn printed_rigid_model() -> (DMatrix<f64>, DMatrix<f64>) {
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(5, 5, &[
        -3.76917e-04, -9.72842e+00,  2.49407e-06,  4.47664e+00, 0.0,
         2.12470e-06,  0.0,         -4.20777e-07,  8.37404e-02, 0.0,
         0.0,          3.02600e+03,  0.0,          0.0,         0.0,
        -2.12470e-06,  0.0,          4.20777e-07, -8.37404e-02, 1.0,
        -6.20281e-06,  0.0,          4.10442e-08,  7.12571e+00, 0.0,
    ]);
    #[rustfmt::skip]
    let b = DMatrix::from_row_slice(5, 2, &[
         2.40527e+01,  1.18664e+01,
         1.14036e-05,  1.35744e-02,
         0.0,          0.0,
        -1.14036e-05, -1.35744e-02,
         3.95828e-01, -2.32580e+00,
    ]);
    (a, b)
}

/// Controller-spec §3 augmentation A_e = [[A, 0, B], [H, 0, 0], [0, 0, 0]], B_e = [0; 0; I],
/// H picking V and h, then §4's design scaling: (D A_e D⁻¹, D B_e D_u⁻¹).
pub fn paper_design_system() -> (DMatrix<f64>, DMatrix<f64>) {
    let (a, b) = printed_rigid_model();
    let mut ae = DMatrix::zeros(9, 9);
    ae.view_mut((0, 0), (5, 5)).copy_from(&a);
    ae.view_mut((0, 7), (5, 2)).copy_from(&b);
    ae[(5, 0)] = 1.0;
    ae[(6, 2)] = 1.0;
    let mut be = DMatrix::zeros(9, 2);
    be[(7, 0)] = 1.0;
    be[(8, 1)] = 1.0;
    let deg = 180.0 / std::f64::consts::PI;
    let d = [1e-2, deg, 1e-3, deg, deg, 1e-2, 1e-3, 1.0, deg];
    let du = [1.0, deg];
    let as_ = DMatrix::from_fn(9, 9, |r, c| d[r] * ae[(r, c)] / d[c]);
    let bs = DMatrix::from_fn(9, 2, |r, c| d[r] * be[(r, c)] / du[c]);
    (as_, bs)
}

/// Section VII's closed-loop poles.
pub fn paper_poles() -> Vec<Complex64> {
    [-0.1, -0.5, -1.0, -2.0, -3.0, -4.0, -5.0]
        .iter()
        .map(|&r| Complex64::new(r, 0.0))
        .chain([Complex64::new(-2.0, 1.0), Complex64::new(-2.0, -1.0)])
        .collect()
}

/// M2's integrator pre-gain and input direction of controller-spec §4.
pub fn paper_rank_one_setup() -> (DMatrix<f64>, nalgebra::DVector<f64>) {
    let mut k0 = DMatrix::zeros(2, 9);
    k0[(0, 5)] = 0.1;
    k0[(1, 6)] = 0.1;
    let q = nalgebra::DVector::from_element(2, std::f64::consts::FRAC_1_SQRT_2);
    (k0, q)
}

/// A random system with n states, m inputs (entries ~ U(−1, 1)) and n stable poles, some in
/// conjugate pairs.
pub fn random_problem(
    rng: &mut ChaCha8Rng,
    n: usize,
    m: usize,
) -> (DMatrix<f64>, DMatrix<f64>, Vec<Complex64>) {
    let a = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    let b = DMatrix::from_fn(n, m, |_, _| rng.random_range(-1.0..1.0));
    let pairs = rng.random_range(0..=n / 2);
    let mut poles = Vec::with_capacity(n);
    for _ in 0..pairs {
        let p = Complex64::new(rng.random_range(-3.0..-0.2), rng.random_range(0.2..3.0));
        poles.extend([p, p.conj()]);
    }
    while poles.len() < n {
        poles.push(Complex64::new(rng.random_range(-5.0..-0.2), 0.0));
    }
    (a, b, poles)
}

/// A random sparse system (half of A's entries zero) whose B has one non-zero entry per input
/// in distinct rows, so n − m zero rows: the structure the warm designs exploit, with every mix
/// of states that the zero rows read or not. Its poles are stable, a pair among them from n = 4.
pub fn random_sparse_problem(
    rng: &mut ChaCha8Rng,
    n: usize,
    m: usize,
) -> (DMatrix<f64>, DMatrix<f64>, Vec<Complex64>) {
    let a = DMatrix::from_fn(n, n, |_, _| {
        if rng.random_bool(0.5) {
            rng.random_range(-2.0..2.0)
        } else {
            0.0
        }
    });
    let mut b = DMatrix::zeros(n, m);
    let mut rows: Vec<usize> = (0..n).collect();
    for c in 0..m {
        let r = rows.swap_remove(rng.random_range(0..rows.len()));
        b[(r, c)] = rng.random_range(0.5..2.0);
    }
    let mut poles = Vec::with_capacity(n);
    if n >= 4 {
        poles.extend([Complex64::new(-1.5, 0.7), Complex64::new(-1.5, -0.7)]);
    }
    while poles.len() < n {
        poles.push(Complex64::new(-0.3 - 0.45 * poles.len() as f64, 0.0));
    }
    (a, b, poles)
}

/// Coefficients c_0..c_n (c_n = 1) of det(sI − (A − B K)) for the floating-point A, B, K taken
/// as exact numbers: the true polynomial of the computed design, with no rounding of its own (a
/// rank-one gain puts 10⁶ entries in a few rows, which any floating-point evaluation would blur
/// at the 1e-9 level being checked).
pub fn closed_loop_char_poly(a: &DMatrix<f64>, b: &DMatrix<f64>, k: &DMatrix<f64>) -> Vec<f64> {
    faddeev_leverrier(a, b, k).0
}

/// The least relative error of each coefficient c_0..c_{n−1} of det(sI − (A − B K)) that any
/// f64 gain near K can have: the first-order change when every entry of K moves by its
/// rounding, ε |K_li|. With adj(sI − A_cl) = Σ_j M_j s^{n−j}, d det = tr(adj · B dK), so
/// |δc_{n−j}| ≤ ε Σ_il |(M_j B)_il| |K_li|, relative to |want_{n−j}|. It depends on the
/// system and the size of its gain only, not on how accurately K was computed.
pub fn char_poly_rounding_floor(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    want: &[f64],
) -> f64 {
    let n = a.nrows();
    let (_, adjugate) = faddeev_leverrier(a, b, k);
    adjugate
        .iter()
        .enumerate()
        .map(|(j, m)| {
            let mb = m * b;
            let sum: f64 = (0..n)
                .flat_map(|i| (0..b.ncols()).map(move |l| (i, l)))
                .map(|(i, l)| (mb[(i, l)] * k[(l, i)]).abs())
                .sum();
            f64::EPSILON * sum / want[n - 1 - j].abs()
        })
        .fold(0.0, f64::max)
}

/// Faddeev–LeVerrier in exact integers: (c_0..c_n of det(sI − A_cl), [M_1 … M_n] of
/// adj(sI − A_cl) = Σ_j M_j s^{n−j}, rounded to f64) for A_cl = A − B K with its f64 entries
/// taken as exact. Every f64 is m·2^e, so 2^s A_cl is an integer matrix, whose recursion runs in
/// integers with exact divisions.
fn faddeev_leverrier(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> (Vec<f64>, Vec<DMatrix<f64>>) {
    let n = a.nrows();
    // (mantissa, exponent) of each entry's terms: a_rc and −b_rl k_lc.
    let terms = |r: usize, c: usize| {
        let mut t = vec![dyadic(a[(r, c)])];
        for l in 0..b.ncols() {
            let ((mb, eb), (mk, ek)) = (dyadic(b[(r, l)]), dyadic(k[(l, c)]));
            t.push((-(mb * mk), eb + ek));
        }
        t
    };
    let all: Vec<Vec<(BigInt, i64)>> = (0..n * n).map(|i| terms(i / n, i % n)).collect();
    let shift = all
        .iter()
        .flatten()
        .map(|&(_, e)| -e)
        .max()
        .unwrap_or(0)
        .max(0);
    let closed = DMatrix::from_fn(n, n, |r, c| {
        all[r * n + c]
            .iter()
            .map(|(m, e)| m << ((e + shift) as usize))
            .sum::<BigInt>()
    });
    // x / 2^(s·p) as f64: Ã = 2^s A_cl scales c_{n−p} and M_{p+1} by 2^(s·p).
    let unscale = |x: &BigInt, p: usize| {
        BigRational::new(x.clone(), BigInt::one() << ((shift as usize) * p))
            .to_f64()
            .unwrap_or(f64::NAN)
    };
    // M_0 = 0, c_n = 1; M_j = Ã M_{j−1} + c_{n−j+1} I, c_{n−j} = −tr(Ã M_j)/j.
    let mut coeffs = vec![BigInt::zero(); n + 1];
    coeffs[n] = BigInt::one();
    let mut mj = DMatrix::from_element(n, n, BigInt::zero());
    let mut adjugate = Vec::with_capacity(n);
    for step in 1..=n {
        for i in 0..n {
            mj[(i, i)] += &coeffs[n - step + 1];
        }
        adjugate.push(mj.map(|x| unscale(&x, step - 1)));
        let prod = DMatrix::from_fn(n, n, |r, c| {
            (0..n)
                .map(|l| &closed[(r, l)] * &mj[(l, c)])
                .sum::<BigInt>()
        });
        let trace: BigInt = (0..n).map(|i| &prod[(i, i)]).sum();
        coeffs[n - step] = -trace / BigInt::from(step);
        mj = prod;
    }
    let coeffs = coeffs
        .iter()
        .enumerate()
        .map(|(i, c)| unscale(c, n - i))
        .collect();
    (coeffs, adjugate)
}

/// v = m · 2^e exactly.
fn dyadic(v: f64) -> (BigInt, i64) {
    let (mantissa, exponent, sign) = num_traits::float::FloatCore::integer_decode(v);
    (
        BigInt::from(sign) * BigInt::from(mantissa),
        i64::from(exponent),
    )
}

/// Coefficients of ∏ (s − λ_j), lowest degree first (real for conjugate-closed lists).
pub fn poly_from_roots(roots: &[Complex64]) -> Vec<f64> {
    let mut c = vec![Complex64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![Complex64::new(0.0, 0.0); c.len() + 1];
        for (d, &v) in c.iter().enumerate() {
            next[d + 1] += v;
            next[d] -= r * v;
        }
        c = next;
    }
    c.iter().map(|v| v.re).collect()
}

/// Largest coefficient error relative to the requested coefficient's size (all positive for
/// stable poles).
pub fn poly_rel_error(got: &[f64], want: &[f64]) -> f64 {
    if got.len() != want.len() {
        return f64::INFINITY;
    }
    got.iter()
        .zip(want)
        .map(|(g, w)| (g - w).abs() / w.abs())
        .fold(0.0, f64::max)
}

/// The real block-diagonal Λ for design poles in the crate's order (real ascending, pairs Im < 0
/// first): [[a, b], [−b, a]] with b = |Im| for each pair, X's pair columns being [Re x, Im x] of
/// the a + i|b| eigenvector.
pub fn real_block_lambda(poles: &[Complex64]) -> DMatrix<f64> {
    let n = poles.len();
    let mut l = DMatrix::zeros(n, n);
    let mut j = 0;
    while j < n {
        let p = poles[j];
        l[(j, j)] = p.re;
        if p.im != 0.0 {
            l[(j + 1, j + 1)] = p.re;
            l[(j, j + 1)] = p.im.abs();
            l[(j + 1, j)] = -p.im.abs();
            j += 1;
        }
        j += 1;
    }
    l
}

/// Eigenvalues of A − B K by nalgebra's real Schur decomposition: independent of the crate's
/// own QR kernel (`eigenvalues`) and of the poles a design reports (for an enclosed design
/// those are the centres of the enclosing discs, not eigenvalues).
pub fn closed_loop_eigenvalues(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Vec<Complex64> {
    (a - b * k).complex_eigenvalues().iter().copied().collect()
}
