//! M2: the textbook rank-one ("cyclic") design K = K0 + q kᵀ, with k the single-input gain
//! placing all n poles on (A1, b) = (A − B K0, B q). It uses none of the eigenvector freedom.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::gain::kappa;
use crate::householder::{factor, q_columns};
use crate::input::{check_finite, check_system, order_poles};
use crate::spectrum::{eigenvalues, eigenvector_matrix, sorted_poles};
use crate::{Design, PlaceError};

/// M2 (controller spec §4). k is Ackermann's gain computed on the controller-Hessenberg form
/// (H, β e₁) = (Tᵀ A1 T, Tᵀ b) with T orthogonal: there the controllability matrix is upper
/// triangular, so Ackermann's kᵀ = e_nᵀ C⁻¹ p(A1) reduces to e_nᵀ p(H) / (β ∏ h_{i+1,i}), which is
/// evaluated factor by factor with one division per degree to stay well scaled. X is the
/// eigenvector matrix of the closed loop A − B K.
pub fn place_rank_one(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex64],
    k0: &DMatrix<f64>,
    q: &DVector<f64>,
) -> Result<Design, PlaceError> {
    check_system(a, b)?;
    let (n, m) = b.shape();
    if k0.shape() != (m, n) || q.len() != m {
        return Err(PlaceError::Shape(format!(
            "K0 must be {m}×{n} and q of length {m}, got {}×{} and {}",
            k0.nrows(),
            k0.ncols(),
            q.len()
        )));
    }
    check_finite(k0, "K0")?;
    check_finite(&DMatrix::from_column_slice(m, 1, q.as_slice()), "q")?;
    let ordered = order_poles(poles, n)?;
    let a1 = a - b * k0;
    let b1 = b * q;
    if !a1.iter().chain(b1.iter()).all(|v| v.is_finite()) {
        return Err(PlaceError::Numerical("A − B K0 or B q overflows".into()));
    }
    let k = single_input_gain(&a1, &b1, &ordered.listed())?;
    let gain = k0 + q * k.transpose();
    let closed = a - b * &gain;
    let achieved = sorted_poles(eigenvalues(&closed)?);
    let x = eigenvector_matrix(&closed, &achieved)?;
    let nb_real = achieved.iter().filter(|p| p.im == 0.0).count();
    let kappa = kappa(&x, nb_real)?;
    if !kappa.is_finite() {
        return Err(PlaceError::Numerical(
            "closed loop is defective: X is singular".into(),
        ));
    }
    // `achieved` is what `finish` would compute again: eig(A − B K) of this gain, already
    // checked finite by `eigenvalues`.
    Ok(Design {
        k: gain,
        x,
        kappa,
        poles: achieved,
        sweeps: 0,
        converged: false,
    })
}

/// k with eig(A1 − b kᵀ) = `poles` (complex ones in conjugate pairs, Im < 0 member first).
fn single_input_gain(
    a1: &DMatrix<f64>,
    b: &DVector<f64>,
    poles: &[Complex64],
) -> Result<DVector<f64>, PlaceError> {
    let n = a1.nrows();
    let (t, h, beta) = controller_hessenberg(a1, b)?;
    // A zero β or subdiagonal splits off a block that b cannot reach.
    let tol = n as f64 * f64::EPSILON * a1.norm().max(b.norm());
    if beta.abs() <= tol {
        let ev = eigenvalues(a1)?;
        return Err(PlaceError::Uncontrollable(ev[0]));
    }
    if let Some(i) = (0..n - 1).find(|&i| h[(i + 1, i)].abs() <= tol) {
        let tail = h.view((i + 1, i + 1), (n - i - 1, n - i - 1)).into_owned();
        return Err(PlaceError::Uncontrollable(eigenvalues(&tail)?[0]));
    }
    // One divisor per degree of p: the subdiagonal from the bottom up, then β.
    let mut divisors = (0..n - 1).rev().map(|i| h[(i + 1, i)]).chain([beta]);
    let mut next_divisor = || divisors.next().unwrap_or(1.0);
    let mut r = DVector::zeros(n);
    r[n - 1] = 1.0;
    let mut idx = 0;
    while idx < poles.len() {
        let p = poles[idx];
        if p.im == 0.0 {
            // r ← r (H − λ I)
            r = (h.tr_mul(&r) - &r * p.re) / next_divisor();
            idx += 1;
        } else {
            // r ← r (H² − 2 Re λ H + |λ|² I), the real quadratic of the pair.
            let rh = h.tr_mul(&r);
            r = (h.tr_mul(&rh) - &rh * (2.0 * p.re) + &r * p.norm_sqr()) / next_divisor();
            r /= next_divisor();
            idx += 2;
        }
    }
    Ok(t * r)
}

/// Orthogonal T with Tᵀ b = β e₁ and Tᵀ A1 T upper Hessenberg: one reflector maps b to β e₁, then
/// Hessenberg reduction by reflectors that leave e₁ alone. Returns (T, H, β).
fn controller_hessenberg(
    a1: &DMatrix<f64>,
    b: &DVector<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>, f64), PlaceError> {
    let n = a1.nrows();
    let mut f = DMatrix::from_column_slice(n, 1, b.as_slice());
    let mut tau = Vec::new();
    factor(&mut f, &mut tau);
    let beta = f[(0, 0)];
    let mut t0 = DMatrix::zeros(n, n);
    q_columns(&f, &tau, 0, &mut t0);
    let rotated = t0.transpose() * a1 * &t0;
    if n == 1 {
        return Ok((t0, rotated, beta));
    }
    let hess = nalgebra::linalg::Hessenberg::new(rotated);
    let (th, h) = hess.unpack();
    if !h.iter().all(|v| v.is_finite()) {
        return Err(PlaceError::Numerical("Hessenberg reduction failed".into()));
    }
    Ok((t0 * th, h, beta))
}
