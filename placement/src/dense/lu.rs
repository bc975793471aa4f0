//! LU factorisation with partial pivoting of a square column-major matrix, in place (LAPACK's
//! xGETF2 scheme): the determinant the sweeps' stopping test reads and the solves of eq. (22).

use nalgebra::DMatrix;

/// P A = L U of `a` (n × n), overwritten by L (unit diagonal, below) and U (on and above);
/// `pivots[k]` is the row swapped with row k at step k. An exactly zero pivot is left in U (the
/// matrix is singular): [`solve_transposed`] then refuses, [`determinant`] gives 0.
pub(crate) fn factor(a: &mut DMatrix<f64>, pivots: &mut [usize]) {
    let n = a.nrows();
    debug_assert!(a.ncols() == n && pivots.len() >= n);
    let data = a.as_mut_slice();
    for k in 0..n {
        let column = &data[k * n..(k + 1) * n];
        let p = (k..n)
            .max_by(|&i, &j| column[i].abs().total_cmp(&column[j].abs()))
            .unwrap_or(k);
        pivots[k] = p;
        if p != k {
            for c in 0..n {
                data.swap(c * n + k, c * n + p);
            }
        }
        let pivot = data[k * n + k];
        if pivot == 0.0 {
            continue;
        }
        for e in &mut data[k * n + k + 1..(k + 1) * n] {
            *e /= pivot;
        }
        let (done, rest) = data.split_at_mut((k + 1) * n);
        let l = &done[k * n + k + 1..];
        for col in rest.chunks_exact_mut(n) {
            let ukc = col[k];
            if ukc != 0.0 {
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

/// Solves Aᵀ Y = B for the [`factor`]ed A, B (n × r) overwritten by Y; false if U has a zero
/// pivot. Aᵀ = Uᵀ Lᵀ P, so: Uᵀ w = b, Lᵀ v = w, y = Pᵀ v.
pub(crate) fn solve_transposed(lu: &DMatrix<f64>, pivots: &[usize], b: &mut DMatrix<f64>) -> bool {
    let n = lu.nrows();
    if (0..n).any(|k| lu[(k, k)] == 0.0) {
        return false;
    }
    let f = lu.as_slice();
    for col in b.as_mut_slice().chunks_exact_mut(n) {
        for i in 0..n {
            let u = &f[i * n..i * n + i];
            let s: f64 = u.iter().zip(&col[..i]).map(|(a, b)| a * b).sum();
            col[i] = (col[i] - s) / f[i * n + i];
        }
        for i in (0..n).rev() {
            let l = &f[i * n + i + 1..(i + 1) * n];
            let s: f64 = l.iter().zip(&col[i + 1..]).map(|(a, b)| a * b).sum();
            col[i] -= s;
        }
        for k in (0..n).rev() {
            col.swap(k, pivots[k]);
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert!(solve_transposed(&lu, &piv, &mut b));
        assert!((b - y0).norm() < 1e-12);
    }

    #[test]
    fn a_singular_matrix_has_zero_determinant_and_no_solve() {
        let mut a = sample(4);
        a.column_mut(2).fill(0.0);
        let mut piv = [0; 4];
        factor(&mut a, &mut piv);
        let mut b = DMatrix::from_element(4, 1, 1.0);
        assert_eq!(determinant(&a, &piv), 0.0);
        assert!(!solve_transposed(&a, &piv, &mut b));
    }
}
