//! Eigen-decomposition of the small (m × m) Hermitian or real symmetric matrices of the sweeps
//! by cyclic Jacobi rotations, in place. Why Jacobi: it allocates nothing, is accurate to the
//! last bits for such sizes, and a 2 × 2 matrix (m = 2, the paper's case) takes one rotation.

use nalgebra::DMatrix;

use crate::householder::Scalar;
use crate::PlaceError;

/// Sweeps allowed before giving up; Jacobi converges quadratically, m ≤ a few dozen here.
const MAX_SWEEPS: usize = 50;

/// On return `a`'s diagonal holds the (real) eigenvalues and the columns of `vectors` (same
/// size) the orthonormal eigenvectors, in no particular order.
pub(crate) fn eigen_in_place<T: Scalar>(
    a: &mut DMatrix<T>,
    vectors: &mut DMatrix<T>,
) -> Result<(), PlaceError> {
    let m = a.nrows();
    if a.as_slice()
        .iter()
        .any(|v| !(v.real().is_finite() && v.imaginary().is_finite()))
    {
        return Err(PlaceError::Numerical(
            "non-finite matrix in an eigenproblem".into(),
        ));
    }
    vectors.fill_with_identity();
    let floor = (f64::EPSILON * a.norm()).powi(2);
    for _ in 0..MAX_SWEEPS {
        let off: f64 = (0..m)
            .flat_map(|q| (0..q).map(move |p| (p, q)))
            .map(|(p, q)| a[(p, q)].modulus_squared())
            .sum();
        if off <= floor {
            for i in 0..m {
                a[(i, i)] = T::from_real(a[(i, i)].real());
            }
            return Ok(());
        }
        for q in 1..m {
            for p in 0..q {
                rotate(a, vectors, p, q);
            }
        }
    }
    Err(PlaceError::Numerical(
        "Hermitian eigenproblem did not converge".into(),
    ))
}

/// The eigenvalues [l0, l1] and unit eigenvectors [v0, v1] of the 2 × 2 Hermitian
/// [[h00, h01], [h̄01, h11]], by the rotation [`rotate`] would apply (the same angle, and the
/// same eigenvalue for each vector), in closed form: with d = (h11 − h00)/2 and r = |h01|,
/// tan = sign(d) r / (|d| + √(d² + r²)) is [`schur_rotation`]'s, and the rotated diagonal is
/// (h00 + h11)/2 ∓ sign(d) √(d² + r²). One division and three square roots, none of them
/// waiting on a division, against four divisions in the rotation: the sweeps' 2 × 2
/// eigenproblems are latency-bound. No rotation when |h01| is below rounding of the matrix's
/// norm (which also keeps the squares below overflow).
#[inline(always)]
pub(crate) fn eigen_2x2<T: Scalar>(h00: f64, h01: T, h11: f64) -> ([f64; 2], [[T; 2]; 2]) {
    let off = h01.modulus_squared();
    let floor = f64::EPSILON * f64::EPSILON * (h00 * h00 + 2.0 * off + h11 * h11);
    if off <= floor || off == 0.0 {
        return ([h00, h11], [[T::one(), T::zero()], [T::zero(), T::one()]]);
    }
    let r = off.sqrt();
    let e = h01.unscale(r);
    let d = 0.5 * (h11 - h00);
    let h = (d * d + off).sqrt();
    let w = d.abs() + h;
    let inv = 1.0 / (w * w + off).sqrt();
    let (c, s) = (w * inv, r.copysign(d) * inv);
    let (mean, shift) = (0.5 * (h00 + h11), h.copysign(d));
    let (cr, sr) = (T::from_real(c), T::from_real(s));
    let e_bar = e.conjugate();
    (
        [mean - shift, mean + shift],
        [[cr, -(sr * e_bar)], [sr, cr * e_bar]],
    )
}

/// (cos, sin) of the real symmetric Schur rotation that zeroes the off-diagonal r > 0 of
/// [[app, r], [r, aqq]] (Golub–Van Loan 8.5.2), |t| = |tan| ≤ 1.
#[inline(always)]
fn schur_rotation(app: f64, aqq: f64, r: f64) -> (f64, f64) {
    let tau = (aqq - app) / (2.0 * r);
    // √(1 + τ²) would overflow only for |τ| beyond 1e154, where t = 1/(2τ) exactly.
    let t = if tau.abs() < 1e150 {
        1.0_f64.copysign(tau) / (tau.abs() + (1.0 + tau * tau).sqrt())
    } else {
        0.5 / tau
    };
    let c = 1.0 / (1.0 + t * t).sqrt();
    (c, t * c)
}

/// Zeroes a[p, q] by A ← Jᴴ A J, V ← V J with J = D R: D = diag(1, ē) on (p, q) makes the
/// entry real (a_pq = r e, |e| = 1), R the real symmetric Schur rotation (Golub–Van Loan 8.5.2).
fn rotate<T: Scalar>(a: &mut DMatrix<T>, v: &mut DMatrix<T>, p: usize, q: usize) {
    let apq = a[(p, q)];
    let r = apq.modulus();
    if r == 0.0 {
        return;
    }
    let e = apq.unscale(r);
    let (c, s) = schur_rotation(a[(p, p)].real(), a[(q, q)].real(), r);
    let (cr, sr) = (T::from_real(c), T::from_real(s));
    let columns = |mat: &mut DMatrix<T>| {
        for k in 0..mat.nrows() {
            let (xp, xq) = (mat[(k, p)], mat[(k, q)]);
            mat[(k, p)] = cr * xp - sr * e.conjugate() * xq;
            mat[(k, q)] = sr * xp + cr * e.conjugate() * xq;
        }
    };
    columns(a);
    columns(v);
    for k in 0..a.ncols() {
        let (xp, xq) = (a[(p, k)], a[(q, k)]);
        a[(p, k)] = cr * xp - sr * e * xq;
        a[(q, k)] = sr * xp + cr * e * xq;
    }
    a[(p, q)] = T::zero();
    a[(q, p)] = T::zero();
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    /// The scalar 2 × 2 path is the general rotation, entry for entry to rounding: real and
    /// complex, with an off-diagonal from dominant to below rounding.
    #[test]
    fn scalar_2x2_is_the_general_rotation() {
        fn compare<T: Scalar>(h00: f64, h01: T, h11: f64) {
            let (l, v) = eigen_2x2(h00, h01, h11);
            let mut a = DMatrix::from_column_slice(
                2,
                2,
                &[T::from_real(h00), h01.conjugate(), h01, T::from_real(h11)],
            );
            let mut vectors = DMatrix::<T>::identity(2, 2);
            if h01.modulus_squared() > (f64::EPSILON * a.norm()).powi(2) {
                rotate(&mut a, &mut vectors, 0, 1);
            }
            let near = |x: f64, y: f64| (x - y).abs() <= 4e-15 * (1.0 + x.abs().max(y.abs()));
            assert!(near(l[0], a[(0, 0)].real()) && near(l[1], a[(1, 1)].real()));
            for (c, col) in v.iter().enumerate() {
                for (r, e) in col.iter().enumerate() {
                    let g = vectors[(r, c)];
                    assert!(near(e.real(), g.real()) && near(e.imaginary(), g.imaginary()));
                }
            }
        }
        for k in 0..100 {
            let f = |j: usize| ((k * 5 + j * 11) as f64 * 0.29).sin() * (1 + k % 4) as f64;
            let scale = 10f64.powi(-(k as i32 % 20));
            compare(f(0), f(1) * scale, f(2));
            compare(f(0), Complex64::new(f(1), f(3)) * scale, f(2));
        }
        compare(1.0, 0.0, 1.0);
        compare(2.0, Complex64::new(0.0, 0.0), -1.0);
        compare(1.0, 1e-20, 1.0);
    }

    fn check<T: Scalar>(h: DMatrix<T>) {
        let m = h.nrows();
        let mut a = h.clone();
        let mut v = DMatrix::zeros(m, m);
        eigen_in_place(&mut a, &mut v).unwrap();
        let lambda = DMatrix::from_diagonal(&a.diagonal());
        let scale = h.norm().max(1.0);
        assert!((&h * &v - &v * lambda).norm() < 1e-14 * scale, "H V = V Λ");
        assert!((v.adjoint() * &v - DMatrix::identity(m, m)).norm() < 1e-14);
        assert!(a.diagonal().iter().all(|d| d.imaginary() == 0.0));
        // The eigenvalues agree with nalgebra's (sorted).
        let mut ours: Vec<f64> = a.diagonal().iter().map(|d| d.real()).collect();
        let mut theirs: Vec<f64> = h.symmetric_eigenvalues().iter().copied().collect();
        ours.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        for (o, t) in ours.iter().zip(&theirs) {
            assert!((o - t).abs() < 1e-13 * scale, "{ours:?} vs {theirs:?}");
        }
    }

    #[test]
    fn real_symmetric_matrices_of_several_sizes() {
        for m in 1..=6 {
            let b = DMatrix::from_fn(m, m, |r, c| ((2 * r + 3 * c) as f64 * 1.3).cos());
            check(&b + b.transpose());
        }
    }

    #[test]
    fn complex_hermitian_matrices_including_the_sweeps_rank_two_form() {
        for m in [2, 3, 5] {
            let b = DMatrix::from_fn(m, m, |r, c| {
                Complex64::new(
                    (r as f64 + 0.5 * c as f64).sin(),
                    (r * c) as f64 * 0.2 - 0.3,
                )
            });
            check(&b + b.adjoint());
            // a aᴴ − b bᴴ: the indefinite rank-2 matrices of the pair update.
            let x = b.column(0).into_owned();
            let y = b.column(1).into_owned();
            check(&x * x.adjoint() - &y * y.adjoint());
        }
    }

    #[test]
    fn a_diagonal_or_zero_matrix_needs_no_rotation_and_nan_is_an_error() {
        let mut a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![3.0, -1.0]));
        let mut v = DMatrix::zeros(2, 2);
        eigen_in_place(&mut a, &mut v).unwrap();
        assert_eq!(v, DMatrix::identity(2, 2));
        let mut z = DMatrix::<f64>::zeros(3, 3);
        let mut v = DMatrix::zeros(3, 3);
        eigen_in_place(&mut z, &mut v).unwrap();
        assert_eq!(z, DMatrix::zeros(3, 3));
        let mut bad = DMatrix::from_element(2, 2, f64::NAN);
        assert!(eigen_in_place(&mut bad, &mut v.columns(0, 2).into_owned()).is_err());
    }
}
