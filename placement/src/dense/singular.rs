//! Singular values of a real matrix by one-sided (Hestenes) Jacobi: plane rotations of column
//! pairs until all columns are mutually orthogonal; the singular values are then the column
//! norms. A column-pivoted Householder QR first (Drmač–Veselić preconditioning) lets Jacobi work
//! on Rᵀ, whose columns are closer to orthogonal: on random 9×9, 5.8 sweeps and 142 rotations
//! instead of 7.1 and 185. [`singular_values_from`] starts instead from a guess of the right
//! singular vectors, those of the previous redesign's X, and then converges in about one sweep
//! of small rotations.
//!
//! Accuracy (Demmel–Veselić): with A = B D, D the diagonal of column norms, each singular value
//! has relative error O(ε·κ₂(B)), not merely O(ε)·σ_max as from bidiagonal QR, whatever the
//! column order. So the small singular values of column-graded matrices keep their leading
//! digits, which κ₂ = σ_max/σ_min needs. (For a matrix with unit columns, such as a normalised
//! eigenvector matrix X, κ₂(B) = κ₂(X) and σ_min is as accurate as X's entries determine it:
//! ε·κ₂(X) relative, the limit for any method.) A global power-of-two scaling (exact) keeps the
//! squared norms from overflowing.

use super::eigen::{mul_pow2, scale_to_unit};
use super::lanes::{add_scaled, dot, product, rotate};
use super::SPECIALISED_STATES;
use crate::PlaceError;

/// Sweeps over all column pairs before giving up; convergence is quadratic and small matrices
/// need well under 10 (LAPACK dgesvj allows 30).
const MAX_SWEEPS: usize = 30;

/// Singular values of the rows×cols (rows ≥ cols ≥ 1) column-major matrix a[..rows*cols] (destroyed), written to out[..cols] in descending order.
///
/// Allocates nothing on success; out[..cols] doubles as the scratch for the squared column
/// norms.
pub(crate) fn singular_values_in_place(
    a: &mut [f64],
    rows: usize,
    cols: usize,
    out: &mut [f64],
) -> Result<(), PlaceError> {
    if cols == 0 || rows < cols || a.len() < rows * cols || out.len() < cols {
        return Err(PlaceError::Shape(format!(
            "singular values of a {rows}x{cols} matrix (rows >= cols >= 1) from {} entries into {} outputs",
            a.len(),
            out.len()
        )));
    }
    let a = &mut a[..rows * cols];
    let out = &mut out[..cols];
    let Some(exponent) = scaled(a, out)? else {
        return Ok(());
    };
    // κ₂ of the controller's 9 × 9 X: with the size a constant there the loops unroll (the
    // same code, compiled twice; so in the entry points below).
    const N: usize = SPECIALISED_STATES;
    if (rows, cols) == (N, N) {
        solve(a, N, N, out)?;
    } else {
        solve(a, rows, cols, out)?;
    }
    unscaled_sorted(out, exponent);
    Ok(())
}

/// The entry points' start: `a` checked finite and scaled to unit by an exact power of two
/// (so that squared norms neither overflow nor underflow), the exponent returned; None, with
/// zeros in `out`, for a zero matrix.
fn scaled(a: &mut [f64], out: &mut [f64]) -> Result<Option<i32>, PlaceError> {
    if a.iter().any(|x| !x.is_finite()) {
        return Err(PlaceError::NonFinite("matrix"));
    }
    let exponent = scale_to_unit(a);
    if exponent.is_none() {
        out.fill(0.0);
    }
    Ok(exponent)
}

/// The entry points' end: the scaling of [`scaled`] undone, the values sorted descending.
fn unscaled_sorted(out: &mut [f64], exponent: i32) {
    for s in out.iter_mut() {
        *s = mul_pow2(*s, -exponent);
    }
    sort_descending(out);
}

/// [`singular_values_in_place`] of the square n × n `a` (destroyed), also leaving A's right
/// singular vectors in `v` (n × n), the start for a later [`singular_values_from`]; `order` (n)
/// is scratch. With A P = Q R and Jacobi turning Rᵀ into G = U′ Σ (orthogonal columns),
/// A = (Q W) Σ (P U′)ᵀ, so V = P U′: G's columns normalised, rows put back in A's column order.
/// (V = I if A is singular: a start only needs to be orthogonal.)
pub(crate) fn singular_values_with_vectors(
    a: &mut [f64],
    n: usize,
    v: &mut [f64],
    order: &mut [usize],
    out: &mut [f64],
) -> Result<(), PlaceError> {
    let nn = n * n;
    if n == 0 || a.len() < nn || v.len() < nn || order.len() < n || out.len() < n {
        return Err(PlaceError::Shape(format!(
            "singular vectors of a {n}x{n} matrix from {} entries into {} of V",
            a.len(),
            v.len()
        )));
    }
    let (a, v, order, out) = (&mut a[..nn], &mut v[..nn], &mut order[..n], &mut out[..n]);
    let Some(exponent) = scaled(a, out)? else {
        identity(v, n);
        return Ok(());
    };
    const N: usize = SPECIALISED_STATES;
    if n == N {
        solve_with_vectors(a, N, v, order, out)?;
    } else {
        solve_with_vectors(a, n, v, order, out)?;
    }
    unscaled_sorted(out, exponent);
    Ok(())
}

#[inline(always)]
fn solve_with_vectors(
    a: &mut [f64],
    n: usize,
    v: &mut [f64],
    order: &mut [usize],
    out: &mut [f64],
) -> Result<(), PlaceError> {
    order.iter_mut().enumerate().for_each(|(i, o)| *o = i);
    triangularise(a, n, n, order);
    let g = transpose_triangle(a, n, n);
    jacobi(g, n, out, &mut [])?;
    for (s, col) in out.iter_mut().zip(g.chunks_exact(n)) {
        *s = dot(col, col).sqrt();
    }
    if out.contains(&0.0) {
        identity(v, n);
        return Ok(());
    }
    for ((vc, col), &s) in v.chunks_exact_mut(n).zip(g.chunks_exact(n)).zip(out.iter()) {
        for (&row, &e) in order.iter().zip(col) {
            vc[row] = e / s;
        }
    }
    Ok(())
}

fn identity(v: &mut [f64], n: usize) {
    v.fill(0.0);
    v.iter_mut().step_by(n + 1).for_each(|d| *d = 1.0);
}

/// Singular values of the square n × n column-major `a` (destroyed), descending in out[..n], by
/// one-sided Jacobi on A V, where `v` (n × n, column-major) holds a guess of A's right singular
/// vectors and is left holding the converged ones. From the V of a nearby matrix (the previous
/// redesign's X) the columns of A V are nearly orthogonal and one sweep of small rotations
/// converges; from V = I this is plain one-sided Jacobi. V is re-orthonormalised first, so
/// that its rounding does not build up from call to call; `rotated` (n × n) is scratch.
/// Accuracy as [`singular_values_in_place`] (without its QR, which saves sweeps only).
pub(crate) fn singular_values_from(
    a: &mut [f64],
    n: usize,
    v: &mut [f64],
    rotated: &mut [f64],
    out: &mut [f64],
) -> Result<(), PlaceError> {
    let nn = n * n;
    if n == 0 || a.len() < nn || v.len() < nn || rotated.len() < nn || out.len() < n {
        return Err(PlaceError::Shape(format!(
            "singular values of a {n}x{n} matrix from {} entries, {} of V, into {} outputs",
            a.len(),
            v.len(),
            out.len()
        )));
    }
    let (a, v, rotated, out) = (
        &mut a[..nn],
        &mut v[..nn],
        &mut rotated[..nn],
        &mut out[..n],
    );
    if v.iter().any(|x| !x.is_finite()) {
        return Err(PlaceError::NonFinite("matrix"));
    }
    let Some(exponent) = scaled(a, out)? else {
        return Ok(());
    };
    const N: usize = SPECIALISED_STATES;
    if n == N {
        solve_from(a, N, v, rotated, out)?;
    } else {
        solve_from(a, n, v, rotated, out)?;
    }
    unscaled_sorted(out, exponent);
    Ok(())
}

/// [`singular_values_from`] on the scaled, checked matrix, unsorted.
#[inline(always)]
fn solve_from(
    a: &[f64],
    n: usize,
    v: &mut [f64],
    rotated: &mut [f64],
    out: &mut [f64],
) -> Result<(), PlaceError> {
    orthonormalise(v, n);
    product(a, v, n, rotated);
    jacobi(rotated, n, out, v)?;
    for (s, col) in out.iter_mut().zip(rotated.chunks_exact(n)) {
        *s = dot(col, col).sqrt();
    }
    Ok(())
}

/// Modified Gram–Schmidt on the n columns (length n) of `v`, in place. Where a column is
/// (nearly) in the span of those before it, or zero, which a V from a real design never is,
/// V becomes I: a start only has to be orthogonal.
#[inline(always)]
fn orthonormalise(v: &mut [f64], n: usize) {
    for j in 0..n {
        let (done, rest) = v.split_at_mut(j * n);
        let col = &mut rest[..n];
        let before = sum_squares(col).sqrt();
        for basis in done.chunks_exact(n) {
            let d = dot(basis, col);
            add_scaled(col, basis, -d);
        }
        let after = sum_squares(col).sqrt();
        if after <= 1e-3 * before {
            identity(v, n);
            return;
        }
        let inv = 1.0 / after;
        col.iter_mut().for_each(|c| *c *= inv);
    }
}

/// The singular values of the scaled, checked matrix into `out`, unsorted.
#[inline(always)]
fn solve(a: &mut [f64], rows: usize, cols: usize, out: &mut [f64]) -> Result<(), PlaceError> {
    triangularise(a, rows, cols, &mut []);
    let a = transpose_triangle(a, rows, cols);
    jacobi(a, cols, out, &mut [])?;
    for (s, col) in out.iter_mut().zip(a.chunks_exact(cols)) {
        *s = dot(col, col).sqrt();
    }
    Ok(())
}

/// Householder QR with column pivoting, A P = Q R, R left in the upper triangle. Jacobi then
/// runs on Rᵀ (Drmač–Veselić preconditioning): its columns are already nearly orthogonal and
/// graded, so it needs about half the sweeps, and the pivoted QR keeps the singular values to
/// the same relative accuracy as Jacobi on A.
#[inline(always)]
fn triangularise(a: &mut [f64], rows: usize, cols: usize, order: &mut [usize]) {
    for k in 0..cols {
        let pivot = (k..cols)
            .map(|j| (j, sum_squares(&a[j * rows + k..(j + 1) * rows])))
            .fold((k, -1.0), |best, c| if c.1 > best.1 { c } else { best })
            .0;
        if pivot != k {
            let (head, tail) = a.split_at_mut(pivot * rows);
            head[k * rows..(k + 1) * rows].swap_with_slice(&mut tail[..rows]);
            if !order.is_empty() {
                order.swap(k, pivot);
            }
        }
        let (left, right) = a.split_at_mut((k + 1) * rows);
        let x = &mut left[k * rows + k..];
        let tail = sum_squares(&x[1..]);
        if tail == 0.0 {
            continue;
        }
        let norm = (x[0] * x[0] + tail).sqrt();
        let beta = -norm.copysign(x[0]);
        x[0] -= beta; // v = x − β e₁, and P = I − τ v vᵀ with τ = 2/vᵀv = 1/(‖x‖·|v₀|)
        let tau = 1.0 / (norm * x[0].abs());
        let v = &*x;
        for col in right.chunks_exact_mut(rows) {
            let c = &mut col[k..];
            let s = tau * dot(c, v);
            c.iter_mut().zip(v).for_each(|(ci, vi)| *ci -= s * vi);
        }
        x[0] = beta;
        x[1..].fill(0.0);
    }
}

/// Rᵀ (cols×cols, lower triangular) packed at the front of `a`, from the R that
/// [`triangularise`] left in the upper triangle with leading dimension `rows`.
#[inline(always)]
fn transpose_triangle(a: &mut [f64], rows: usize, cols: usize) -> &mut [f64] {
    for j in 0..cols {
        a.copy_within(j * rows..j * rows + cols, j * cols);
    }
    let a = &mut a[..cols * cols];
    for j in 1..cols {
        for i in 0..j {
            a.swap(i + j * cols, j + i * cols);
        }
    }
    a
}

#[inline(always)]
fn sum_squares(x: &[f64]) -> f64 {
    dot(x, x)
}

/// Jacobi sweeps until no pair of columns is measurably non-orthogonal. `norms` holds the
/// squared column norms, refreshed every sweep and updated cheaply after each rotation. Every
/// rotation is applied to the columns of `companion` as well (V, when it is wanted; or empty).
#[inline(always)]
fn jacobi(
    a: &mut [f64],
    rows: usize,
    norms: &mut [f64],
    companion: &mut [f64],
) -> Result<(), PlaceError> {
    // Rounding leaves |cos ∠(a_p, a_q)| of order √rows·ε after exact orthogonality; a little
    // above that is the point where a further rotation changes nothing.
    let tol = f64::EPSILON * rows as f64;
    for _ in 0..MAX_SWEEPS {
        for (s, col) in norms.iter_mut().zip(a.chunks_exact(rows)) {
            *s = dot(col, col);
        }
        if !sweep(a, rows, norms, tol, companion) {
            return Ok(());
        }
    }
    Err(PlaceError::Numerical(format!(
        "one-sided Jacobi did not converge in {MAX_SWEEPS} sweeps"
    )))
}

/// One sweep over all column pairs (column-cyclic order), true if anything was rotated.
#[inline(always)]
fn sweep(a: &mut [f64], rows: usize, norms: &mut [f64], tol: f64, companion: &mut [f64]) -> bool {
    let mut rotated = false;
    let n = norms.len();
    for q in 1..n {
        let (head, tail) = a.split_at_mut(q * rows);
        let aq = &mut tail[..rows];
        for (p, ap) in head.chunks_exact_mut(rows).enumerate() {
            let Some((c, s)) = rotate_pair(ap, aq, norms, p, q, tol) else {
                continue;
            };
            rotated = true;
            if !companion.is_empty() {
                let (vh, vt) = companion.split_at_mut(q * n);
                rotate(&mut vh[p * n..(p + 1) * n], &mut vt[..n], c, s);
            }
        }
    }
    rotated
}

/// Rotates columns p and q to orthogonality if their cosine exceeds `tol`; the rotation
/// (cos, sin) if it did.
#[inline(always)]
fn rotate_pair(
    ap: &mut [f64],
    aq: &mut [f64],
    norms: &mut [f64],
    p: usize,
    q: usize,
    tol: f64,
) -> Option<(f64, f64)> {
    let (alpha, beta) = (norms[p], norms[q]);
    if alpha == 0.0 || beta == 0.0 {
        return None;
    }
    let gamma = dot(ap, aq);
    if negligible(gamma, alpha, beta, tol) {
        return None;
    }
    let (c, s) = rotation(alpha, beta, gamma);
    rotate(ap, aq, c, s);
    // The rotated Gram diagonal, exact in exact arithmetic and free of divisions; where it
    // cancels (a column shrinking by more than a quarter) the norm is recomputed, as the
    // threshold test relies on it.
    let cross = 2.0 * c * s * gamma;
    let (cc, ss) = (c * c, s * s);
    let (new_alpha, new_beta) = (
        cc * alpha - cross + ss * beta,
        ss * alpha + cross + cc * beta,
    );
    norms[p] = if new_alpha > 0.25 * alpha {
        new_alpha
    } else {
        dot(ap, ap)
    };
    norms[q] = if new_beta > 0.25 * beta {
        new_beta
    } else {
        dot(aq, aq)
    };
    Some((c, s))
}

/// |cos ∠(a_p, a_q)| ≤ tol, i.e. |γ| ≤ tol·√(αβ), tested on squares (no square roots in the
/// common case) unless αβ could underflow.
fn negligible(gamma: f64, alpha: f64, beta: f64, tol: f64) -> bool {
    let ab = alpha * beta;
    if ab > 1e-250 {
        gamma * gamma <= tol * tol * ab
    } else {
        gamma.abs() <= tol * alpha.sqrt() * beta.sqrt()
    }
}

/// Rutishauser's rotation: t = tan θ, the smaller root of t² + 2ζt − 1 = 0 with
/// ζ = (β − α)/(2γ), diagonalises the 2×2 Gram matrix [[α, γ], [γ, β]] with |θ| ≤ π/4.
/// Returns (cos θ, sin θ). With d = β − α, g = ±2γ (sign of d), r = hypot(d, g), w = |d| + r:
/// cos θ = w/√(2rw), sin θ = g/√(2rw): two square roots and one division instead of the
/// textbook's four steps, as the square-root/divide unit bounds the whole sweep. Small angles
/// (g² < ε d², most rotations of the later sweeps) round to r = |d|, cos θ = 1, so there
/// sin θ = tan θ = g/(2|d|) exactly as the full formula would give. Tiny entries, whose
/// squares would underflow, take the textbook route through ζ.
fn rotation(alpha: f64, beta: f64, gamma: f64) -> (f64, f64) {
    let (d, g) = (beta - alpha, 2.0 * gamma);
    if d.abs() + g.abs() > 1e-140 {
        let g = g * 1.0f64.copysign(d);
        if g * g < f64::EPSILON * d * d {
            return (1.0, g / (2.0 * d.abs()));
        }
        let r = (d * d + g * g).sqrt();
        let w = d.abs() + r;
        let inv = 1.0 / (2.0 * r * w).sqrt();
        return (w * inv, g * inv);
    }
    let zeta = d / g;
    let t = if zeta.abs() > 1e150 {
        0.5 / zeta // ζ² would overflow; t ≈ 1/(2ζ) to full precision there
    } else {
        1.0f64.copysign(zeta) / (zeta.abs() + (1.0 + zeta * zeta).sqrt())
    };
    let c = 1.0 / (1.0 + t * t).sqrt();
    (c, c * t)
}

/// Insertion sort: n ≤ a few dozen, and no allocation.
fn sort_descending(x: &mut [f64]) {
    for i in 1..x.len() {
        let mut j = i;
        while j > 0 && x[j - 1] < x[j] {
            x.swap(j - 1, j);
            j -= 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, SVD};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn svals(m: &DMatrix<f64>) -> Result<Vec<f64>, PlaceError> {
        let mut a = m.as_slice().to_vec();
        let mut out = vec![f64::NAN; m.ncols()];
        singular_values_in_place(&mut a, m.nrows(), m.ncols(), &mut out).map(|()| out)
    }

    fn random_orthogonal(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0))
            .qr()
            .q()
    }

    #[test]
    fn random_matrices_match_nalgebra_svd() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x05ee_d5fd);
        let mut worst = 0.0f64;
        for trial in 0..300 {
            let cols = 1 + trial % 12;
            let rows = rng.random_range(cols..=12);
            let m = DMatrix::from_fn(rows, cols, |_, _| {
                rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-2..=2))
            });
            let mut want: Vec<f64> = SVD::try_new(m.clone(), false, false, f64::EPSILON, 1000)
                .expect("nalgebra SVD")
                .singular_values
                .iter()
                .copied()
                .collect();
            want.sort_by(|x, y| y.total_cmp(x));
            let got = svals(&m).expect("singular values");
            assert!(
                got.windows(2).all(|w| w[0] >= w[1]),
                "not descending: {got:?}"
            );
            let err = got
                .iter()
                .zip(&want)
                .map(|(g, w)| (g - w).abs())
                .fold(0.0, f64::max)
                / want[0];
            assert!(
                err <= 1e-12,
                "trial {trial} {rows}x{cols}: {err:e}\n{got:?}\n{want:?}"
            );
            worst = worst.max(err);
        }
        assert!(
            worst > 0.0,
            "suspiciously exact: the comparison may be vacuous"
        );
    }

    fn svals_from(m: &DMatrix<f64>, v: &mut DMatrix<f64>) -> Result<Vec<f64>, PlaceError> {
        let n = m.ncols();
        let mut a = m.as_slice().to_vec();
        let mut rotated = vec![0.0; n * n];
        let mut out = vec![f64::NAN; n];
        singular_values_from(&mut a, n, v.as_mut_slice(), &mut rotated, &mut out).map(|()| out)
    }

    fn relative_gap(got: &[f64], want: &[f64]) -> f64 {
        got.iter()
            .zip(want)
            .map(|(g, w)| ((g - w) / w).abs())
            .fold(0.0, f64::max)
    }

    /// From V = I, from the V of the previous matrix of a slowly moving sequence (the warm
    /// redesign's case), and from a V that is not quite orthogonal (re-orthonormalised), the
    /// values equal those of the QR-preconditioned kernel, and the V left behind makes A V's
    /// columns orthogonal.
    #[test]
    fn values_from_a_guess_of_v_match_the_preconditioned_kernel() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x0005_1c0d);
        for n in [2, 5, 9] {
            let mut m = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
            let mut v = DMatrix::identity(n, n);
            for step in 0..20 {
                let want = svals(&m).expect("preconditioned");
                let got = svals_from(&m, &mut v).expect("from V");
                assert!(got.windows(2).all(|w| w[0] >= w[1]), "{got:?}");
                let gap = relative_gap(&got, &want);
                assert!(gap < 1e-12, "n = {n}, step {step}: {gap:e}");
                let av = &m * &v;
                let gram = av.transpose() * &av;
                let off: f64 = (0..n)
                    .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
                    .map(|(i, j)| gram[(i, j)].abs() / (gram[(i, i)] * gram[(j, j)]).sqrt())
                    .fold(0.0, f64::max);
                assert!(off < 1e-13, "n = {n}, step {step}: cos {off:e}");
                m += DMatrix::from_fn(n, n, |_, _| 1e-4 * rng.random_range(-1.0..1.0));
            }
            v += DMatrix::from_fn(n, n, |_, _| 1e-3 * rng.random_range(-1.0..1.0));
            let gap = relative_gap(&svals_from(&m, &mut v).unwrap(), &svals(&m).unwrap());
            assert!(gap < 1e-12, "n = {n}, perturbed V: {gap:e}");
            // Not a start at all (equal columns): the sweeps start from I instead.
            let mut degenerate = DMatrix::from_element(n, n, 1.0);
            let got = svals_from(&m, &mut degenerate).unwrap();
            let gap = relative_gap(&got, &svals(&m).unwrap());
            assert!(gap < 1e-12, "n = {n}, degenerate V: {gap:e}");
        }
    }

    /// The preconditioned kernel's V: A V has orthogonal columns whose norms are the singular
    /// values, which are those of the kernel without vectors, bit for bit.
    #[test]
    fn vectors_of_the_preconditioned_kernel_diagonalise_the_gram_matrix() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x00ec_7025);
        for n in [1, 4, 9] {
            let m = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
            let mut a = m.as_slice().to_vec();
            let mut v = DMatrix::<f64>::zeros(n, n);
            let mut order = vec![0; n];
            let mut got = vec![0.0; n];
            singular_values_with_vectors(&mut a, n, v.as_mut_slice(), &mut order, &mut got)
                .expect("with vectors");
            let want = svals(&m).unwrap();
            assert!(got
                .iter()
                .zip(&want)
                .all(|(g, w)| g.to_bits() == w.to_bits()));
            let av = &m * &v;
            let mut norms: Vec<f64> = av.column_iter().map(|c| c.norm()).collect();
            norms.sort_by(|x, y| y.total_cmp(x));
            assert!(relative_gap(&norms, &want) < 1e-13, "n = {n}");
            let gram = v.transpose() * &v;
            assert!((gram - DMatrix::identity(n, n)).norm() < 1e-13, "n = {n}");
        }
    }

    #[test]
    fn values_from_a_guess_refuse_bad_input() {
        let m = DMatrix::<f64>::identity(3, 3);
        let mut short = DMatrix::<f64>::identity(2, 2);
        assert!(matches!(
            svals_from(&m, &mut short),
            Err(PlaceError::Shape(_))
        ));
        let mut nan = DMatrix::<f64>::identity(3, 3);
        nan[(1, 2)] = f64::NAN;
        assert!(matches!(
            svals_from(&m, &mut nan),
            Err(PlaceError::NonFinite(_))
        ));
    }

    /// A = U Σ Vᵀ P with σ from 1 down to 1e-12, V a product of adjacent-plane rotations whose
    /// sines are at most σ_{k+1}/σ_k, and P a random column permutation. Then A = B D with
    /// κ₂(B) small, so the σ are determined to high relative accuracy by A's entries (a V mixing
    /// all columns freely would leave σ_min determined only to ε·σ_max by any algorithm), while
    /// A's columns are far from orthogonal. The permutation defeats bidiagonal QR (nalgebra's
    /// SVD is off by ~1e-7 relative in σ_min here), not Jacobi.
    fn graded_known(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> (DMatrix<f64>, Vec<f64>) {
        let sigma: Vec<f64> = (0..cols)
            .map(|k| 10f64.powf(-12.0 * k as f64 / (cols - 1).max(1) as f64))
            .collect();
        let u = random_orthogonal(rng, rows).columns(0, cols).into_owned();
        let mut vt = DMatrix::<f64>::identity(cols, cols);
        for _ in 0..3 {
            for k in 0..cols - 1 {
                let s = rng.random_range(-1.0..1.0) * sigma[k + 1] / sigma[k];
                let c = (1.0 - s * s).sqrt();
                let mut g = DMatrix::<f64>::identity(cols, cols);
                g[(k, k)] = c;
                g[(k + 1, k + 1)] = c;
                g[(k, k + 1)] = s;
                g[(k + 1, k)] = -s;
                vt = g * vt;
            }
        }
        let a = u * DMatrix::from_diagonal(&DVector::from_vec(sigma.clone())) * vt;
        let mut perm: Vec<usize> = (0..cols).collect();
        for i in (1..cols).rev() {
            perm.swap(i, rng.random_range(0..=i));
        }
        (DMatrix::from_fn(rows, cols, |i, j| a[(i, perm[j])]), sigma)
    }

    #[test]
    fn graded_known_singular_values_to_high_relative_accuracy() {
        let mut rng = ChaCha8Rng::seed_from_u64(53);
        for (rows, cols) in [(9, 9), (12, 9), (12, 12), (5, 3)] {
            for _ in 0..10 {
                let (a, sigma) = graded_known(&mut rng, rows, cols);
                // The columns are genuinely coupled: Jacobi has real work to do.
                let gram = a.transpose() * &a;
                let coupled = (0..cols).any(|i| {
                    (0..i).any(|j| gram[(i, j)].abs() > 0.1 * (gram[(i, i)] * gram[(j, j)]).sqrt())
                });
                assert!(coupled, "columns nearly orthogonal already");
                let got = svals(&a).expect("singular values");
                for (g, s) in got.iter().zip(&sigma) {
                    assert!(
                        (g - s).abs() <= 1e-8 * s,
                        "{rows}x{cols}: {g:e} vs {s:e}\n{got:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn ill_conditioned_generic_matrix_gives_kappa_to_backward_stable_accuracy() {
        // With a freely mixing V the rounding of A itself moves σ_min by ~ε·σ_max; κ₂ is then
        // right to ~ε·κ₂ relative, which is what any backward stable method achieves.
        let mut rng = ChaCha8Rng::seed_from_u64(59);
        let n = 9;
        let sigma: Vec<f64> = (0..n).map(|k| 10f64.powf(-10.0 * k as f64 / 8.0)).collect();
        let a = random_orthogonal(&mut rng, n)
            * DMatrix::from_diagonal(&DVector::from_vec(sigma.clone()))
            * random_orthogonal(&mut rng, n);
        let got = svals(&a).expect("singular values");
        let kappa = got[0] / got[n - 1];
        assert!((kappa / 1e10 - 1.0).abs() <= 1e-4, "{kappa:e}");
        for (g, s) in got.iter().zip(&sigma) {
            assert!((g - s).abs() <= 1e-14, "{g:e} vs {s:e}");
        }
    }

    #[test]
    fn duplicate_column_gives_zero_smallest_value() {
        let mut rng = ChaCha8Rng::seed_from_u64(61);
        let mut m = DMatrix::from_fn(9, 9, |_, _| rng.random_range(-1.0..1.0));
        let c = m.column(2).into_owned();
        m.set_column(6, &c);
        let got = svals(&m).expect("singular values");
        assert!(got.iter().all(|s| s.is_finite()), "{got:?}");
        assert!(got[8] <= 1e-15 * got[0], "{got:?}");
        assert!(
            got[7] > 1e-3 * got[0],
            "only one value should vanish: {got:?}"
        );
    }

    #[test]
    fn zero_column_and_zero_matrix_give_exact_zeros() {
        let mut rng = ChaCha8Rng::seed_from_u64(67);
        let mut m = DMatrix::from_fn(7, 4, |_, _| rng.random_range(-1.0..1.0));
        m.set_column(1, &DVector::zeros(7));
        let got = svals(&m).expect("singular values");
        assert_eq!(got[3], 0.0, "{got:?}");
        assert!(got[2] > 0.0);
        assert_eq!(svals(&DMatrix::zeros(5, 3)), Ok(vec![0.0; 3]));
    }

    #[test]
    fn single_column_gives_its_norm() {
        let mut rng = ChaCha8Rng::seed_from_u64(71);
        for rows in [1, 2, 9, 12] {
            let m = DMatrix::from_fn(rows, 1, |_, _| rng.random_range(-3.0..3.0));
            let got = svals(&m).expect("singular values");
            let want = m.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!(
                (got[0] - want).abs() <= 4.0 * f64::EPSILON * want,
                "{got:?} vs {want}"
            );
        }
    }

    #[test]
    fn extreme_scales_neither_overflow_nor_underflow() {
        let mut rng = ChaCha8Rng::seed_from_u64(73);
        let m = DMatrix::from_fn(6, 4, |_, _| rng.random_range(-1.0..1.0));
        let base = svals(&m).expect("singular values");
        for scale in [1e300, 1e-300] {
            let got = svals(&(&m * scale)).expect("singular values");
            for (g, b) in got.iter().zip(&base) {
                assert!(
                    (g / scale - b).abs() <= 1e-13 * b,
                    "{scale:e}: {g:e} vs {b:e}"
                );
            }
        }
    }

    #[test]
    fn non_finite_input_is_rejected() {
        for bad in [f64::NAN, f64::INFINITY] {
            let mut m = DMatrix::<f64>::identity(4, 3);
            m[(3, 2)] = bad;
            assert_eq!(svals(&m), Err(PlaceError::NonFinite("matrix")));
        }
    }

    #[test]
    fn bad_shapes_are_rejected() {
        let shape = |a: &mut [f64], r, c, out: &mut [f64]| {
            matches!(
                singular_values_in_place(a, r, c, out),
                Err(PlaceError::Shape(_))
            )
        };
        assert!(shape(&mut [0.0; 6], 2, 3, &mut [0.0; 3]), "rows < cols");
        assert!(shape(&mut [0.0; 5], 3, 2, &mut [0.0; 2]), "short matrix");
        assert!(shape(&mut [0.0; 6], 3, 2, &mut [0.0; 1]), "short output");
        assert!(shape(&mut [], 0, 0, &mut []), "no columns");
    }
}
