//! The eigenvector iteration of the robust design: Kautsky–Nichols–Van Dooren with the
//! Tits–Yang rank-2 update (scipy's `place_poles(method='YT')`). Each update rotates a pair of
//! columns of X inside their spaces S_i, S_j towards the orthogonal complement of the other
//! columns, which increases |det X| of the column-normalised X and so lowers κ₂(X) (eq. 25).

use nalgebra::{DMatrix, DVector, DVectorView, SymmetricEigen, SVD};
use num_complex::Complex64;

use crate::householder::{factor, q_columns};
use crate::pole_spaces::PoleSpaces;
use crate::{PlaceError, RobustOptions};

/// Iteration cap of the small m × m SVD / Hermitian eigenproblems inside an update.
const SMALL_MAX_ITER: usize = 1000;

/// numpy's `allclose(a, b)` tolerances, which scipy's update uses for its branch decisions.
const ALLCLOSE_RTOL: f64 = 1e-5;
const ALLCLOSE_ATOL: f64 = 1e-8;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= ALLCLOSE_ATOL + ALLCLOSE_RTOL * b.abs()
}

fn near_zero<'a>(mut v: impl Iterator<Item = &'a f64>) -> bool {
    v.all(|e| e.abs() <= ALLCLOSE_ATOL)
}

/// How the iteration ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Outcome {
    pub sweeps: usize,
    pub converged: bool,
}

/// Runs sweeps on `x` (columns in the order of `spaces`) until the relative change of |det X|
/// over a sweep is below `opts.rtol` while |det X| exceeds √ε (the test of Tits–Yang p. 21,
/// as scipy applies it), or `opts.maxiter` sweeps are done.
pub(crate) fn iterate(
    spaces: &PoleSpaces,
    x: &mut DMatrix<f64>,
    opts: &RobustOptions,
) -> Result<Outcome, PlaceError> {
    let floor = f64::EPSILON.sqrt();
    let order = sweep_order(spaces.nb_real(), spaces.n);
    let mut ws = Workspace::new(spaces.n);
    for sweep in 1..=opts.maxiter {
        let det_before = x.determinant().abs();
        for &(i, j) in &order {
            if i == j {
                ws.knv0_update(&spaces.real[i], x, i);
            } else if i < spaces.nb_real() {
                ws.real_update(&spaces.real[i], &spaces.real[j], x, i, j)?;
            } else {
                let s = &spaces.pairs[(i - spaces.nb_real()) / 2];
                ws.pair_update(s, x, i, j)?;
            }
        }
        if !x.iter().all(|v| v.is_finite()) {
            return Err(PlaceError::Numerical(
                "eigenvector iteration diverged".into(),
            ));
        }
        let det_after = x.determinant().abs().max(floor);
        let change = ((det_after - det_before) / det_after).abs();
        if change < opts.rtol && det_after > floor {
            return Ok(Outcome {
                sweeps: sweep,
                converged: true,
            });
        }
    }
    Ok(Outcome {
        sweeps: opts.maxiter,
        converged: false,
    })
}

/// The column pairs (0-based) of one sweep, in the order of Tits & Yang (IEEE TAC 1996, p. 1442)
/// as scipy builds it: real poles paired so that few sweeps touch every pair, the complex pairs
/// revisited between the real stages; (0, 0) is a single-column KNV update, used when there is
/// exactly one real pole.
pub(crate) fn sweep_order(nb_real: usize, n: usize) -> Vec<(usize, usize)> {
    let hnb = nb_real / 2;
    let odd = nb_real % 2;
    let lone_real = nb_real == 1;
    // 1-based as in the paper; shifted at the end.
    let mut order: Vec<(usize, usize)> = Vec::new();
    if nb_real > 0 {
        order.push((nb_real, 1));
    }
    let complex: Vec<(usize, usize)> = (nb_real + 1..=n).step_by(2).map(|c| (c, c + 1)).collect();
    let complex_stage = |order: &mut Vec<(usize, usize)>| {
        if lone_real {
            order.push((1, 1));
        }
        order.extend_from_slice(&complex);
    };
    // Step 1.
    order.extend((1..hnb + odd).map(|p| (2 * p, 2 * p + 1)));
    order.extend_from_slice(&complex);
    order.extend((1..=hnb).map(|p| (2 * p - 1, 2 * p)));
    complex_stage(&mut order);
    // Step 2.
    for j in 2..hnb + odd {
        order.extend((1..=hnb).map(|i| (i, i + j)));
    }
    complex_stage(&mut order);
    for j in 2..hnb + odd {
        for i in hnb + 1..=nb_real {
            let k = if i + j > nb_real {
                i + j - nb_real
            } else {
                i + j
            };
            order.push((i, k));
        }
    }
    complex_stage(&mut order);
    // Step 3.
    order.extend((1..=hnb).map(|i| (i, i + hnb)));
    complex_stage(&mut order);
    order.into_iter().map(|(i, j)| (i - 1, j - 1)).collect()
}

/// Buffers reused by every update of a design.
struct Workspace {
    /// X without the updated column(s), factored in place.
    rest: DMatrix<f64>,
    tau: Vec<f64>,
    /// Trailing columns of the full Q of `rest`: the complement the update aims at.
    q: DMatrix<f64>,
}

impl Workspace {
    fn new(n: usize) -> Self {
        Workspace {
            rest: DMatrix::zeros(n, n.saturating_sub(2)),
            tau: Vec::with_capacity(n),
            q: DMatrix::zeros(n, 2),
        }
    }

    /// Fills `q` with an orthonormal basis of the complement of the columns of X other than
    /// `skip` (the trailing columns of its full QR, as scipy takes them).
    fn complement(&mut self, x: &DMatrix<f64>, skip: &[usize]) {
        let n = x.nrows();
        let kept = n - skip.len();
        if self.rest.ncols() != kept {
            self.rest = DMatrix::zeros(n, kept);
            self.q = DMatrix::zeros(n, skip.len());
        }
        for (dst, src) in (0..n).filter(|c| !skip.contains(c)).enumerate() {
            self.rest.set_column(dst, &x.column(src));
        }
        factor(&mut self.rest, &mut self.tau);
        q_columns(&self.rest, &self.tau, kept, &mut self.q);
    }

    /// KNV's single-column update: x_j ← the projection onto S_j of the complement direction.
    fn knv0_update(&mut self, s: &DMatrix<f64>, x: &mut DMatrix<f64>, j: usize) {
        self.complement(x, &[j]);
        let y = s * (s.transpose() * self.q.column(0));
        if !near_zero(y.iter()) {
            x.set_column(j, &(&y / y.norm()));
        }
    }

    /// Tits–Yang §6.1 for two real poles: the best rank-2 rotation of (x_i, x_j) inside
    /// S_i × S_j, from the leading singular pair of S_iᵀ(u vᵀ − v uᵀ)S_j.
    fn real_update(
        &mut self,
        s_i: &DMatrix<f64>,
        s_j: &DMatrix<f64>,
        x: &mut DMatrix<f64>,
        i: usize,
        j: usize,
    ) -> Result<(), PlaceError> {
        self.complement(x, &[i, j]);
        let (u, v) = (self.q.column(0), self.q.column(1));
        let m = (s_i.transpose() * u) * (s_j.transpose() * v).transpose()
            - (s_i.transpose() * v) * (s_j.transpose() * u).transpose();
        let svd = SVD::try_new(m, true, true, f64::EPSILON, SMALL_MAX_ITER)
            .ok_or_else(|| PlaceError::Numerical("SVD in the real update".into()))?;
        let (mu, nu) = match (&svd.u, &svd.v_t) {
            (Some(mu), Some(nu_t)) => (mu, nu_t.transpose()),
            _ => return Err(PlaceError::Numerical("SVD without vectors".into())),
        };
        let sv = &svd.singular_values;
        let used = if close(sv[0], sv[1]) { 2 } else { 1 };
        let n = x.nrows();
        let mut w = DMatrix::zeros(2 * n, used);
        w.view_mut((0, 0), (n, used))
            .copy_from(&(s_i * mu.columns(0, used)));
        w.view_mut((n, 0), (n, used))
            .copy_from(&(s_j * nu.columns(0, used)));
        let mut pair = DVector::zeros(2 * n);
        pair.rows_mut(0, n).copy_from(&x.column(i));
        pair.rows_mut(n, n).copy_from(&x.column(j));
        let y = &w * (w.transpose() * &pair);
        let y = if near_zero(y.iter()) {
            w.column(0).into_owned()
        } else {
            &y * (std::f64::consts::SQRT_2 / y.norm())
        };
        x.set_column(i, &y.rows(0, n));
        x.set_column(j, &y.rows(n, n));
        Ok(())
    }

    /// Tits–Yang §6.2 for a complex pair stored as x_i = Re x, x_j = Im x: x is moved inside S
    /// along the dominant eigenvector of the Hermitian Sᴴ(u uᴴ − ū uᵀ)S, u = √2 (q₁ + i q₂).
    fn pair_update(
        &mut self,
        s: &DMatrix<Complex64>,
        x: &mut DMatrix<f64>,
        i: usize,
        j: usize,
    ) -> Result<(), PlaceError> {
        self.complement(x, &[i, j]);
        let u = complex_column(self.q.column(0), self.q.column(1), std::f64::consts::SQRT_2);
        let a = s.adjoint() * &u;
        let b = s.adjoint() * u.conjugate();
        let m = &a * a.adjoint() - &b * b.adjoint();
        let eig = SymmetricEigen::try_new(m, f64::EPSILON, SMALL_MAX_ITER)
            .ok_or_else(|| PlaceError::Numerical("eigenproblem in the complex update".into()))?;
        let mut idx: Vec<usize> = (0..eig.eigenvalues.len()).collect();
        idx.sort_by(|&p, &q| {
            eig.eigenvalues[q]
                .abs()
                .total_cmp(&eig.eigenvalues[p].abs())
        });
        let (e1, e2) = (eig.eigenvalues[idx[0]].abs(), eig.eigenvalues[idx[1]].abs());
        let used = if close(e1, e2) { 2 } else { 1 };
        let mut mu = DMatrix::zeros(s.ncols(), used);
        for (c, &k) in idx.iter().take(used).enumerate() {
            mu.set_column(c, &eig.eigenvectors.column(k));
        }
        let w = s * mu;
        let xc = complex_column(x.column(i), x.column(j), 1.0);
        let y = &w * (w.adjoint() * xc);
        let y = if y.iter().all(|e| e.norm() <= ALLCLOSE_ATOL) {
            w.column(0).into_owned()
        } else {
            &y / Complex64::new(y.norm(), 0.0)
        };
        x.set_column(i, &y.map(|e| e.re));
        x.set_column(j, &y.map(|e| e.im));
        Ok(())
    }
}

fn complex_column(re: DVectorView<f64>, im: DVectorView<f64>, scale: f64) -> DVector<Complex64> {
    re.zip_map(&im, |r, i| Complex64::new(scale * r, scale * i))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_order_visits_every_column_and_pairs_the_complex_columns() {
        // Seven real poles and one pair, as the paper's nine.
        let order = sweep_order(7, 9);
        assert_eq!(
            order[0],
            (6, 0),
            "the largest real pole is updated with the smallest first"
        );
        for c in 0..9 {
            assert!(
                order.iter().any(|&(i, j)| i == c || j == c),
                "column {c} never updated"
            );
        }
        assert!(order.iter().all(|&(i, j)| i != j && i < 9 && j < 9));
        assert!(order
            .iter()
            .all(|&(i, j)| (i < 7) == (j < 7) && (i < 7 || j == i + 1)));
    }

    #[test]
    fn a_lone_real_pole_gets_single_column_updates() {
        let order = sweep_order(1, 5);
        assert_eq!(order[0], (0, 0));
        assert!(order
            .iter()
            .all(|&(i, j)| (i, j) == (0, 0) || (j == i + 1 && i % 2 == 1)));
    }
}
