//! LU factorisation with partial pivoting of a square column-major matrix, in place (LAPACK's
//! xGETF2 scheme), real or complex: the determinant the sweeps' stopping test reads, the solves of
//! eq. (22), and the complex inverse iteration that gives M2's eigenvectors.

use nalgebra::DMatrix;

use super::SPECIALISED_STATES;
use crate::householder::Scalar;

/// A [`factor`]ed real matrix: its L and U, and the row pivots.
pub(crate) type Factored<'a> = (&'a DMatrix<f64>, &'a [usize]);

/// P A = L U of `a` (n × n), overwritten by L (unit diagonal, below) and U (on and above);
/// `pivots[k]` is the row swapped with row k at step k, the largest in |Re| + |Im| as LAPACK's
/// IxAMAX picks it (|·| for real entries). An exactly zero pivot is left in U (the matrix is
/// singular): the solves then refuse, [`determinant`] gives 0.
pub(crate) fn factor<T: Scalar>(a: &mut DMatrix<T>, pivots: &mut [usize]) {
    let n = a.nrows();
    debug_assert!(a.ncols() == n && pivots.len() >= n);
    // The controller's 9 × 9 with the size a constant (the same code, compiled twice).
    if n == SPECIALISED_STATES {
        factor_sized(a.as_mut_slice(), SPECIALISED_STATES, pivots);
    } else {
        factor_sized(a.as_mut_slice(), n, pivots);
    }
}

/// [`factor`] of the column-major n × n `data`; inlined, so that constant sizes unroll.
#[inline(always)]
pub(crate) fn factor_sized<T: Scalar>(data: &mut [T], n: usize, pivots: &mut [usize]) {
    for k in 0..n {
        let column = &data[k * n..(k + 1) * n];
        let p = (k..n)
            .max_by(|&i, &j| column[i].norm1().total_cmp(&column[j].norm1()))
            .unwrap_or(k);
        pivots[k] = p;
        if p != k {
            for c in 0..n {
                data.swap(c * n + k, c * n + p);
            }
        }
        let pivot = data[k * n + k];
        if pivot == T::zero() {
            continue;
        }
        // By the reciprocal, as LAPACK's xGETF2 scales, unless it would overflow.
        let below = &mut data[k * n + k + 1..(k + 1) * n];
        if pivot.modulus() >= f64::MIN_POSITIVE {
            let inverse = T::one() / pivot;
            below.iter_mut().for_each(|e| *e *= inverse);
        } else {
            below.iter_mut().for_each(|e| *e /= pivot);
        }
        let (done, rest) = data.split_at_mut((k + 1) * n);
        let l = &done[k * n + k + 1..];
        for col in rest.chunks_exact_mut(n) {
            let ukc = col[k];
            if ukc != T::zero() {
                for (e, &lk) in col[k + 1..].iter_mut().zip(l) {
                    *e -= lk * ukc;
                }
            }
        }
    }
}

/// det A from its [`factor`]ed form.
pub(crate) fn determinant(lu: &DMatrix<f64>, pivots: &[usize]) -> f64 {
    let n = lu.nrows();
    let swaps = (0..n).filter(|&k| pivots[k] != k).count();
    let product: f64 = (0..n).map(|k| lu[(k, k)]).product();
    if swaps % 2 == 0 {
        product
    } else {
        -product
    }
}

/// Whether a [`factor`]ed matrix is exactly singular.
pub(crate) fn has_zero_pivot<T: Scalar>(lu: &DMatrix<T>) -> bool {
    (0..lu.nrows()).any(|k| lu[(k, k)] == T::zero())
}

/// Solves A Y = B for the [`factor`]ed A, `b` holding the columns of B (n each) overwritten by Y;
/// false if U has a zero pivot. A = Pᵀ L U, so: v = P b, L w = v, U y = w.
pub(crate) fn solve<T: Scalar>(lu: &DMatrix<T>, pivots: &[usize], b: &mut [T]) -> bool {
    substitute::<T, false>(lu, pivots, b, false)
}

/// [`solve`] with a [`factor_sized`] `f` known to have no zero pivot.
#[inline(always)]
pub(crate) fn solve_sized<T: Scalar>(f: &[T], n: usize, pivots: &[usize], b: &mut [T]) {
    in_blocks(&Substitutions::<T, false> { f, n, pivots }, n, b, false);
}

/// [`solve`] (TRANSPOSED false) or [`solve_transposed`]: refused at a zero pivot, and compiled
/// a second time for the controller's 9 × 9.
fn substitute<T: Scalar, const TRANSPOSED: bool>(
    lu: &DMatrix<T>,
    pivots: &[usize],
    b: &mut [T],
    identity: bool,
) -> bool
where
    for<'a> Substitutions<'a, T, TRANSPOSED>: Substitution<T>,
{
    if has_zero_pivot(lu) {
        return false;
    }
    let (f, n) = (lu.as_slice(), lu.nrows());
    // Two calls, so that the inlined body sees the constant in one of them.
    if n == SPECIALISED_STATES {
        const N: usize = SPECIALISED_STATES;
        in_blocks(
            &Substitutions::<T, TRANSPOSED> { f, n: N, pivots },
            N,
            b,
            identity,
        );
    } else {
        in_blocks(
            &Substitutions::<T, TRANSPOSED> { f, n, pivots },
            n,
            b,
            identity,
        );
    }
    true
}

/// A triangular solve that runs on C columns (n each, contiguous) at once. `first`: the
/// columns are zero above row `first` (the block of the identity that starts at column
/// `first`), or 0.
trait Substitution<T> {
    fn columns<const C: usize>(&self, cols: &mut [T], first: usize);
}

/// Runs `s` on the columns of `b` four, then two, then one at a time: the columns' chains of
/// dependent operations (a product and a sum per row) interleave, which a short solve's
/// latency needs more than anything; each column's arithmetic is the same as alone.
/// `identity`: b is the identity, so a block's columns are zero above its first column's index.
#[inline(always)]
fn in_blocks<T, S: Substitution<T>>(s: &S, n: usize, b: &mut [T], identity: bool) {
    if n == 0 {
        // Nothing to solve (and no block of 4 × 0 entries would ever exhaust `b`).
        return;
    }
    let mut rest = b;
    let mut column = 0;
    let first = |column: usize| if identity { column } else { 0 };
    while rest.len() >= 4 * n {
        let (block, tail) = rest.split_at_mut(4 * n);
        s.columns::<4>(block, first(column));
        rest = tail;
        column += 4;
    }
    if rest.len() >= 2 * n {
        let (block, tail) = rest.split_at_mut(2 * n);
        s.columns::<2>(block, first(column));
        rest = tail;
        column += 2;
    }
    if rest.len() >= n {
        s.columns::<1>(&mut rest[..n], first(column));
    }
}

/// The substitutions with a factored n × n `f`: of A (TRANSPOSED false) or of Aᵀ.
struct Substitutions<'a, T, const TRANSPOSED: bool> {
    f: &'a [T],
    n: usize,
    pivots: &'a [usize],
}

/// v = P b, L w = v, U y = w, in place (the rows of P b are not ordered, so `first` serves
/// nothing here).
impl<T: Scalar> Substitution<T> for Substitutions<'_, T, false> {
    #[inline(always)]
    fn columns<const C: usize>(&self, cols: &mut [T], _first: usize) {
        let (f, n) = (self.f, self.n);
        let at = |c: usize, i: usize| c * n + i;
        for (k, &p) in self.pivots[..n].iter().enumerate() {
            for c in 0..C {
                cols.swap(at(c, k), at(c, p));
            }
        }
        for k in 0..n {
            let w: [T; C] = std::array::from_fn(|c| cols[at(c, k)]);
            for (i, &l) in (k + 1..n).zip(&f[k * n + k + 1..(k + 1) * n]) {
                for c in 0..C {
                    cols[at(c, i)] -= l * w[c];
                }
            }
        }
        for k in (0..n).rev() {
            // The reciprocal depends on U only, so it is off the columns' dependency chain,
            // where a division would sit on it (as in the factorisation's pivot column).
            let r = T::one() / f[k * n + k];
            let y: [T; C] = std::array::from_fn(|c| cols[at(c, k)] * r);
            for (c, &yc) in y.iter().enumerate() {
                cols[at(c, k)] = yc;
            }
            for (i, &u) in f[k * n..k * n + k].iter().enumerate() {
                for c in 0..C {
                    cols[at(c, i)] -= u * y[c];
                }
            }
        }
    }
}

/// Uᵀ w = b, Lᵀ v = w, y = Pᵀ v, in place. Uᵀ is lower triangular, so w is zero where b is
/// above row `first`: those rows and terms are skipped.
impl<T: Scalar> Substitution<T> for Substitutions<'_, T, true> {
    #[inline(always)]
    fn columns<const C: usize>(&self, cols: &mut [T], first: usize) {
        // A literal 0 in the common case, so that its loops keep their constant lengths.
        if first == 0 {
            self.transposed_from::<C>(cols, 0);
        } else {
            self.transposed_from::<C>(cols, first);
        }
    }
}

impl<T: Scalar> Substitutions<'_, T, true> {
    #[inline(always)]
    fn transposed_from<const C: usize>(&self, cols: &mut [T], first: usize) {
        let (f, n) = (self.f, self.n);
        let at = |c: usize, i: usize| c * n + i;
        for i in first..n {
            let mut s = [T::zero(); C];
            for (j, &fij) in (first..).zip(&f[i * n + first..i * n + i]) {
                for c in 0..C {
                    s[c] += fij * cols[at(c, j)];
                }
            }
            let r = T::one() / f[i * n + i];
            for c in 0..C {
                cols[at(c, i)] = (cols[at(c, i)] - s[c]) * r;
            }
        }
        for i in (0..n).rev() {
            let mut s = [T::zero(); C];
            for (j, &fij) in (i + 1..n).zip(&f[i * n + i + 1..(i + 1) * n]) {
                for c in 0..C {
                    s[c] += fij * cols[at(c, j)];
                }
            }
            for c in 0..C {
                cols[at(c, i)] -= s[c];
            }
        }
        for k in (0..n).rev() {
            for c in 0..C {
                cols.swap(at(c, k), at(c, self.pivots[k]));
            }
        }
    }
}

/// Solves Aᵀ Y = B for the [`factor`]ed A, `b` as in [`solve`]; false if U has a zero pivot.
/// Aᵀ = Uᵀ Lᵀ P, so: Uᵀ w = b, Lᵀ v = w, y = Pᵀ v.
pub(crate) fn solve_transposed<T: Scalar>(lu: &DMatrix<T>, pivots: &[usize], b: &mut [T]) -> bool {
    substitute::<T, true>(lu, pivots, b, false)
}

/// A⁻ᵀ into `out` (n × n) for the [`factor`]ed A: [`solve_transposed`] on the identity,
/// without the zeros above each column's unit (a quarter of the work); false if U has a zero
/// pivot.
pub(crate) fn inverse_transposed(
    lu: &DMatrix<f64>,
    pivots: &[usize],
    out: &mut DMatrix<f64>,
) -> bool {
    out.fill_with_identity();
    substitute::<f64, true>(lu, pivots, out.as_mut_slice(), true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;
    use num_complex::Complex64;

    fn sample(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |r, c| {
            ((3 * r + 5 * c + 1) as f64 * 0.7).sin() + (r == c) as u8 as f64 * 0.1
        })
    }

    #[test]
    fn determinant_matches_nalgebra_and_sees_row_swaps() {
        for n in 1..=9 {
            let a = sample(n);
            let mut lu = a.clone();
            let mut piv = [0; 9];
            factor(&mut lu, &mut piv);
            let want = a.determinant();
            assert!(
                (determinant(&lu, &piv) - want).abs() <= 1e-13 * want.abs().max(1.0),
                "n = {n}"
            );
        }
    }

    #[test]
    fn transposed_solve_inverts() {
        let a = sample(7);
        let y0 = DMatrix::from_fn(7, 3, |r, c| (r as f64 - c as f64) * 0.3);
        let mut b = a.transpose() * &y0;
        let mut lu = a.clone();
        let mut piv = [0; 7];
        factor(&mut lu, &mut piv);
        assert!(solve_transposed(&lu, &piv, b.as_mut_slice()));
        assert!((b - y0).norm() < 1e-12);
    }

    /// The inverse that skips the identity's zeros is the full transposed solve on the
    /// identity, value for value (block starts at 0, 4, 8 and the odd remainders covered), and
    /// refuses a singular matrix.
    #[test]
    fn transposed_inverse_is_the_solve_on_the_identity() {
        for n in [1, 2, 3, 5, 7, 9, 11] {
            let mut lu = sample(n);
            let mut piv = vec![0; n];
            factor(&mut lu, &mut piv);
            let mut full = DMatrix::<f64>::identity(n, n);
            assert!(solve_transposed(&lu, &piv, full.as_mut_slice()));
            let mut skipped = DMatrix::from_element(n, n, f64::NAN);
            assert!(inverse_transposed(&lu, &piv, &mut skipped));
            assert_eq!(skipped, full, "n = {n}");
            assert!((sample(n).transpose() * &skipped - DMatrix::identity(n, n)).norm() < 1e-12);
        }
        let mut singular = sample(4);
        singular.column_mut(1).fill(0.0);
        let mut piv = [0; 4];
        factor(&mut singular, &mut piv);
        assert!(!inverse_transposed(
            &singular,
            &piv,
            &mut DMatrix::zeros(4, 4)
        ));
    }

    #[test]
    fn solve_inverts_real_and_complex_matrices() {
        let a = sample(6);
        let y0 = DMatrix::from_fn(6, 2, |r, c| (r as f64 + 1.0) * 0.4 - c as f64);
        let mut b = &a * &y0;
        let mut lu = a.clone();
        let mut piv = [0; 6];
        factor(&mut lu, &mut piv);
        assert!(solve(&lu, &piv, b.as_mut_slice()));
        assert!((b - y0).norm() < 1e-12);
        // Complex: the shifted matrices of inverse iteration, A − λ I with λ off the real axis.
        let lambda = Complex64::new(-0.3, 1.7);
        let ac = a.map(|v| Complex64::new(v, 0.0)) - DMatrix::identity(6, 6) * lambda;
        let y0 = DVector::from_fn(6, |r, _| Complex64::new(r as f64 - 2.0, 0.5 * r as f64));
        let mut b = &ac * &y0;
        let mut lu = ac.clone();
        factor(&mut lu, &mut piv);
        assert!(solve(&lu, &piv, b.as_mut_slice()));
        assert!((b - &y0).norm() < 1e-12 * y0.norm());
        let mut bt = ac.transpose() * &y0;
        assert!(solve_transposed(&lu, &piv, bt.as_mut_slice()));
        assert!((bt - y0).norm() < 1e-12);
    }

    #[test]
    fn a_singular_matrix_has_zero_determinant_and_no_solve() {
        let mut a = sample(4);
        a.column_mut(2).fill(0.0);
        let mut piv = [0; 4];
        factor(&mut a, &mut piv);
        let mut b = DMatrix::from_element(4, 1, 1.0);
        assert_eq!(determinant(&a, &piv), 0.0);
        assert!(!solve_transposed(&a, &piv, b.as_mut_slice()));
        assert!(!solve(&a, &piv, b.as_mut_slice()));
    }
}
