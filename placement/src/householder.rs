//! Householder QR with LAPACK's conventions (xGEQR2 reflectors, xUNG2R accumulation).
//!
//! Why our own: the robust design's initial eigenvectors are sums of null-space basis columns
//! (scipy takes them from LAPACK's full QR), so matching scipy's gain needs the same bases, not
//! just the same subspaces. nalgebra's QR picks other reflector signs.

use nalgebra::{ComplexField, DMatrix};

/// A real or complex scalar of double precision.
pub(crate) trait Scalar: ComplexField<RealField = f64> + Copy {}
impl<T: ComplexField<RealField = f64> + Copy> Scalar for T {}

/// Factors `a` (m × n) in place: on return its upper triangle is R, below the diagonal are the
/// reflector tails v[1..] (v[0] = 1 implied), and `tau[i]` is the factor of
/// H_i = I − τ_i v vᴴ, so that a = H_0 H_1 ⋯ H_{k−1} R with k = min(m, n).
pub(crate) fn factor<T: Scalar>(a: &mut DMatrix<T>, tau: &mut Vec<T>) {
    let (m, n) = a.shape();
    factor_sized(a.as_mut_slice(), m, n, tau);
}

/// [`factor`] of the column-major m × n `data`; inlined, so that a caller passing constant
/// sizes gets loops of known length.
#[inline(always)]
pub(crate) fn factor_sized<T: Scalar>(data: &mut [T], m: usize, n: usize, tau: &mut Vec<T>) {
    tau.clear();
    for i in 0..m.min(n) {
        let (head, rest) = data.split_at_mut((i + 1) * m);
        let v = &mut head[i * m + i..];
        let t = reflector(v);
        tau.push(t);
        if t == T::zero() {
            continue;
        }
        // Apply H_iᴴ = I − conj(τ) v vᴴ to the trailing columns.
        reflect_columns(&v[1..], t.conjugate(), rest, m, i);
    }
}

/// Applies [`reflect`] to rows `first..` of every column (length `m`) of `cols`, two columns at
/// a time: the two dot products are independent dependency chains, so interleaving them hides
/// the floating-point add latency that bounds one short dot product. Each column's arithmetic
/// is the same as alone, so the result is bit-identical.
#[inline(always)]
pub(crate) fn reflect_columns<T: Scalar>(
    tail: &[T],
    tau: T,
    cols: &mut [T],
    m: usize,
    first: usize,
) {
    let mut pairs = cols.chunks_exact_mut(2 * m);
    for pair in &mut pairs {
        let (a, b) = pair.split_at_mut(m);
        reflect_pair(tail, tau, &mut a[first..], &mut b[first..]);
    }
    for col in pairs.into_remainder().chunks_exact_mut(m) {
        reflect(tail, tau, &mut col[first..]);
    }
}

/// [`reflect`] on two vectors at once.
#[inline(always)]
fn reflect_pair<T: Scalar>(tail: &[T], tau: T, x: &mut [T], y: &mut [T]) {
    let mut sx = x[0];
    let mut sy = y[0];
    for ((v, ex), ey) in tail.iter().zip(&x[1..]).zip(&y[1..]) {
        let vc = v.conjugate();
        sx += vc * *ex;
        sy += vc * *ey;
    }
    let (sx, sy) = (sx * tau, sy * tau);
    x[0] -= sx;
    y[0] -= sy;
    for ((v, ex), ey) in tail.iter().zip(&mut x[1..]).zip(&mut y[1..]) {
        *ex -= *v * sx;
        *ey -= *v * sy;
    }
}

/// x ← (I − τ v vᴴ) x with v = [1; tail].
#[inline(always)]
fn reflect<T: Scalar>(tail: &[T], tau: T, x: &mut [T]) {
    let (x0, xs) = x.split_at_mut(1);
    let mut s = x0[0];
    for (v, e) in tail.iter().zip(xs.iter()) {
        s += v.conjugate() * *e;
    }
    let s = s * tau;
    x0[0] -= s;
    for (v, e) in tail.iter().zip(xs.iter_mut()) {
        *e -= *v * s;
    }
}

/// xLARFG on x = [α; tail]: maps it to [β; 0] with β real, β = −sign(Re α)·‖x‖, leaving the
/// reflector's tail in x[1..]; returns τ (0 when x is already [real; 0]).
#[inline(always)]
pub(crate) fn reflector<T: Scalar>(x: &mut [T]) -> T {
    let alpha = x[0];
    let tail_sq: f64 = x[1..].iter().map(|e| e.modulus_squared()).sum();
    if tail_sq == 0.0 && alpha.imaginary() == 0.0 && x[1..].iter().all(|e| *e == T::zero()) {
        return T::zero();
    }
    let norm_sq = tail_sq + alpha.modulus_squared();
    let norm = if norm_sq.is_normal() && norm_sq < f64::MAX / 2.0 {
        norm_sq.sqrt()
    } else {
        // Rescaled like xNRM2 when the squares underflow or overflow.
        let scale = x.iter().map(|e| e.modulus()).fold(0.0, f64::max);
        scale
            * x.iter()
                .map(|e| (e.modulus() / scale).powi(2))
                .sum::<f64>()
                .sqrt()
    };
    let beta = -norm.copysign(alpha.real());
    let beta_t = T::from_real(beta);
    let inv = T::one() / (alpha - beta_t);
    for e in &mut x[1..] {
        *e *= inv;
    }
    x[0] = beta_t;
    (beta_t - alpha) / beta_t
}

/// Writes columns `first..m` of the full Q = H_0 ⋯ H_{k−1} of a [`factor`]ed matrix into `out`
/// (m × (m − first)), applying the reflectors to those unit columns.
pub(crate) fn q_columns<T: Scalar>(
    factored: &DMatrix<T>,
    tau: &[T],
    first: usize,
    out: &mut DMatrix<T>,
) {
    q_columns_sized(
        factored.as_slice(),
        factored.nrows(),
        tau,
        first,
        out.as_mut_slice(),
    );
}

/// [`q_columns`] of a factored column-major `f` with m rows, into the column-major `out`
/// (m × (m − first)); inlined like [`factor_sized`].
#[inline(always)]
pub(crate) fn q_columns_sized<T: Scalar>(
    f: &[T],
    m: usize,
    tau: &[T],
    first: usize,
    out: &mut [T],
) {
    out.fill(T::zero());
    for c in 0..m - first {
        out[c * m + first + c] = T::one();
    }
    apply_q_sized(f, m, tau, out);
}

/// Each column (length m) of `cols` ← Q · column, Q = H_0 ⋯ H_{k−1} of a [`factor`]ed matrix
/// (or of reflectors stored the same way), from the last reflector back.
pub(crate) fn apply_q<T: Scalar>(factored: &DMatrix<T>, tau: &[T], cols: &mut [T]) {
    apply_q_sized(factored.as_slice(), factored.nrows(), tau, cols);
}

#[inline(always)]
pub(crate) fn apply_q_sized<T: Scalar>(f: &[T], m: usize, tau: &[T], cols: &mut [T]) {
    for (i, &t) in tau.iter().enumerate().rev() {
        if t == T::zero() {
            continue;
        }
        let tail = &f[i * m + i + 1..(i + 1) * m];
        reflect_columns(tail, t, cols, m, i);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    fn full_qr<T: Scalar>(a: &DMatrix<T>) -> (DMatrix<T>, DMatrix<T>) {
        let mut f = a.clone();
        let mut tau = Vec::new();
        factor(&mut f, &mut tau);
        let m = a.nrows();
        let mut q = DMatrix::zeros(m, m);
        q_columns(&f, &tau, 0, &mut q);
        (q, f.upper_triangle())
    }

    /// The last `count` columns of the full Q of `a` (an orthonormal basis of the orthogonal
    /// complement of range(a) when a has full column rank and count = m − n).
    fn trailing_q<T: Scalar>(a: &DMatrix<T>, count: usize) -> DMatrix<T> {
        let mut f = a.clone();
        let mut tau = Vec::new();
        factor(&mut f, &mut tau);
        let m = a.nrows();
        let mut out = DMatrix::zeros(m, count);
        q_columns(&f, &tau, m - count, &mut out);
        out
    }

    #[test]
    fn real_qr_reconstructs_with_orthogonal_q_and_lapack_signs() {
        let a = DMatrix::from_fn(5, 3, |r, c| {
            ((r * 7 + c * 3) % 5) as f64 - 1.5 + 0.1 * c as f64
        });
        let (q, r) = full_qr(&a);
        assert!((&q * &r - &a).norm() < 1e-14 * a.norm());
        assert!((q.transpose() * &q - DMatrix::identity(5, 5)).norm() < 1e-14);
        // LAPACK: R's diagonal has the sign opposite to the pivot it replaced (β = −sign(α)‖x‖).
        assert!(r[(0, 0)] * a[(0, 0)] < 0.0);
    }

    #[test]
    fn complex_qr_reconstructs_with_unitary_q_and_real_diagonal() {
        let a = DMatrix::from_fn(4, 2, |r, c| {
            Complex64::new(r as f64 - c as f64, (r * c) as f64 + 0.5)
        });
        let (q, r) = full_qr(&a);
        assert!((&q * &r - &a).norm() < 1e-14 * a.norm());
        assert!((q.adjoint() * &q - DMatrix::identity(4, 4)).norm() < 1e-14);
        assert!((0..2).all(|i| r[(i, i)].im == 0.0));
    }

    #[test]
    fn columns_reflected_in_pairs_match_one_at_a_time_bit_for_bit() {
        let m = 5;
        let tail: Vec<Complex64> = (0..m - 2)
            .map(|k| Complex64::new(0.3 * k as f64 - 0.4, 0.1 + 0.2 * k as f64))
            .collect();
        let tau = Complex64::new(1.3, -0.2);
        // Three columns: one pair and the odd one left over.
        let cols: Vec<Complex64> = (0..3 * m)
            .map(|k| Complex64::new((k as f64 * 0.9).sin(), (k as f64 * 0.4).cos()))
            .collect();
        let mut paired = cols.clone();
        reflect_columns(&tail, tau, &mut paired, m, 1);
        let mut single = cols;
        for col in single.chunks_exact_mut(m) {
            reflect(&tail, tau, &mut col[1..]);
        }
        assert!(paired
            .iter()
            .zip(&single)
            .all(|(p, s)| p.re.to_bits() == s.re.to_bits() && p.im.to_bits() == s.im.to_bits()));
    }

    #[test]
    fn trailing_columns_are_orthogonal_to_the_range() {
        let a = DMatrix::from_fn(6, 4, |r, c| ((r + 2 * c) as f64).sin());
        let s = trailing_q(&a, 2);
        assert!((s.transpose() * &a).norm() < 1e-14 * a.norm());
        assert!((s.transpose() * &s - DMatrix::identity(2, 2)).norm() < 1e-14);
    }
}
