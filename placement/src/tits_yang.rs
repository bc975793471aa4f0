//! The eigenvector iteration of the robust design: Kautsky–Nichols–Van Dooren with the
//! Tits–Yang rank-2 update (scipy's `place_poles(method='YT')`). Each update rotates a pair of
//! columns of X inside their spaces S_i, S_j towards the orthogonal complement of the other
//! columns, which increases |det X| of the column-normalised X and so lowers κ₂(X) (eq. 25).

use nalgebra::{DMatrix, DVector, DVectorView};
use num_complex::Complex64;

use crate::householder::{factor, q_columns};
use crate::pole_spaces::PoleSpaces;
use crate::spectrum::hermitian_eigen;
use crate::{PlaceError, RobustOptions};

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
    let m = spaces
        .real
        .first()
        .map_or_else(|| spaces.pairs[0].ncols(), |s| s.ncols());
    let mut ws = Workspace::new(spaces.n, m);
    let mut det_before = x.determinant().abs();
    for sweep in 1..=opts.maxiter {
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
        let det = x.determinant().abs();
        let det_after = det.max(floor);
        let change = ((det_after - det_before) / det_after).abs();
        if change < opts.rtol && det_after > floor {
            return Ok(Outcome {
                sweeps: sweep,
                converged: true,
            });
        }
        det_before = det;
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

/// Buffers reused by every update of a design, so that a sweep allocates only inside the small
/// m × m SVD / eigen solvers.
struct Workspace {
    /// X without the updated column(s), factored in place: [one column dropped, two dropped].
    rest: [DMatrix<f64>; 2],
    tau: Vec<f64>,
    /// Trailing columns of the full Q of `rest`: the complement the update aims at.
    q: [DMatrix<f64>; 2],
    /// Sᵀu-type projections (m) and the m × m matrix of an update.
    proj: [DVector<f64>; 4],
    small: DMatrix<f64>,
    /// The update's target directions (2n × up to 2 real, n × up to 2 complex), the stacked
    /// pair being moved, its coefficients on the directions, and the moved pair.
    w: DMatrix<f64>,
    wc: DMatrix<Complex64>,
    pair: DVector<f64>,
    pairc: DVector<Complex64>,
    coef: DVector<f64>,
    coefc: DVector<Complex64>,
    y: DVector<f64>,
    yc: DVector<Complex64>,
    u: DVector<Complex64>,
    projc: [DVector<Complex64>; 2],
    smallc: DMatrix<Complex64>,
}

impl Workspace {
    fn new(n: usize, m: usize) -> Self {
        let kept = |k: usize| n.saturating_sub(k);
        Workspace {
            rest: [DMatrix::zeros(n, kept(1)), DMatrix::zeros(n, kept(2))],
            tau: Vec::with_capacity(n),
            q: [DMatrix::zeros(n, 1), DMatrix::zeros(n, 2)],
            proj: std::array::from_fn(|_| DVector::zeros(m)),
            small: DMatrix::zeros(m, m),
            w: DMatrix::zeros(2 * n, 2),
            wc: DMatrix::zeros(n, 2),
            pair: DVector::zeros(2 * n),
            pairc: DVector::zeros(n),
            coef: DVector::zeros(2),
            coefc: DVector::zeros(2),
            y: DVector::zeros(2 * n),
            yc: DVector::zeros(n),
            u: DVector::zeros(n),
            projc: std::array::from_fn(|_| DVector::zeros(m)),
            smallc: DMatrix::zeros(m, m),
        }
    }

    /// An orthonormal basis (n × |skip|) of the complement of the columns of X other than
    /// `skip`: the trailing columns of their full QR, as scipy takes them.
    fn complement(&mut self, x: &DMatrix<f64>, skip: &[usize]) -> &DMatrix<f64> {
        let n = x.nrows();
        let slot = skip.len() - 1;
        let rest = &mut self.rest[slot];
        for (dst, src) in (0..n).filter(|c| !skip.contains(c)).enumerate() {
            rest.set_column(dst, &x.column(src));
        }
        factor(rest, &mut self.tau);
        q_columns(rest, &self.tau, n - skip.len(), &mut self.q[slot]);
        &self.q[slot]
    }

    /// KNV's single-column update: x_j ← the projection onto S_j of the complement direction.
    fn knv0_update(&mut self, s: &DMatrix<f64>, x: &mut DMatrix<f64>, j: usize) {
        let n = x.nrows();
        self.complement(x, &[j]);
        s.tr_mul_to(&self.q[0].column(0), &mut self.proj[0]);
        let mut y = self.y.rows_mut(0, n);
        y.gemv(1.0, s, &self.proj[0], 0.0);
        if !near_zero(y.iter()) {
            let norm = y.norm();
            x.column_mut(j).copy_from(&(y / norm));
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
        let n = x.nrows();
        self.complement(x, &[i, j]);
        let q = &self.q[1];
        let [ai, bi, aj, bj] = &mut self.proj;
        s_i.tr_mul_to(&q.column(0), ai);
        s_i.tr_mul_to(&q.column(1), bi);
        s_j.tr_mul_to(&q.column(0), aj);
        s_j.tr_mul_to(&q.column(1), bj);
        // S_iᵀ(u vᵀ − v uᵀ)S_j = (S_iᵀu)(S_jᵀv)ᵀ − (S_iᵀv)(S_jᵀu)ᵀ
        self.small.ger(1.0, ai, bj, 0.0);
        self.small.ger(-1.0, bi, aj, 1.0);
        let (mu, nu, sv) = leading_singular_pairs(&self.small)?;
        let used = if close(sv[0], sv[1]) { 2 } else { 1 };
        for k in 0..used {
            let mut col = self.w.column_mut(k);
            col.rows_mut(0, n).gemv(1.0, s_i, &mu.column(k), 0.0);
            col.rows_mut(n, n).gemv(1.0, s_j, &nu.column(k), 0.0);
        }
        self.pair.rows_mut(0, n).copy_from(&x.column(i));
        self.pair.rows_mut(n, n).copy_from(&x.column(j));
        let w = self.w.columns(0, used);
        let mut coef = self.coef.rows_mut(0, used);
        coef.gemv_tr(1.0, &w, &self.pair, 0.0);
        self.y.gemv(1.0, &w, &coef, 0.0);
        if near_zero(self.y.iter()) {
            self.y.copy_from(&w.column(0));
        } else {
            let scale = std::f64::consts::SQRT_2 / self.y.norm();
            self.y *= scale;
        }
        x.column_mut(i).copy_from(&self.y.rows(0, n));
        x.column_mut(j).copy_from(&self.y.rows(n, n));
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
        let one = Complex64::new(1.0, 0.0);
        let zero = Complex64::new(0.0, 0.0);
        self.complement(x, &[i, j]);
        let q = &self.q[1];
        set_complex(
            &mut self.u,
            q.column(0),
            q.column(1),
            std::f64::consts::SQRT_2,
        );
        let [a, b] = &mut self.projc;
        a.gemv_ad(one, s, &self.u, zero);
        self.pairc.zip_apply(&self.u, |c, v| *c = v.conj());
        b.gemv_ad(one, s, &self.pairc, zero);
        // Sᴴ(u uᴴ − ū uᵀ)S = a aᴴ − b bᴴ with a = Sᴴu, b = Sᴴū
        self.smallc.gerc(one, a, a, zero);
        self.smallc.gerc(-one, b, b, one);
        let eig = hermitian_eigen(self.smallc.clone())?;
        let magnitude = |k: usize| eig.eigenvalues[k].abs();
        let mut idx: Vec<usize> = (0..eig.eigenvalues.len()).collect();
        idx.sort_by(|&p, &q| magnitude(q).total_cmp(&magnitude(p)));
        let used = if close(magnitude(idx[0]), magnitude(idx[1])) {
            2
        } else {
            1
        };
        for (c, &k) in idx.iter().take(used).enumerate() {
            self.wc
                .column_mut(c)
                .gemv(one, s, &eig.eigenvectors.column(k), zero);
        }
        set_complex(&mut self.pairc, x.column(i), x.column(j), 1.0);
        let w = self.wc.columns(0, used);
        let mut coef = self.coefc.rows_mut(0, used);
        coef.gemv_ad(one, &w, &self.pairc, zero);
        self.yc.gemv(one, &w, &coef, zero);
        if self.yc.iter().all(|e| e.norm() <= ALLCLOSE_ATOL) {
            self.yc.copy_from(&w.column(0));
        } else {
            let norm = self.yc.norm();
            self.yc.unscale_mut(norm);
        }
        for r in 0..x.nrows() {
            x[(r, i)] = self.yc[r].re;
            x[(r, j)] = self.yc[r].im;
        }
        Ok(())
    }
}

/// (μ₁ μ₂, ν₁ ν₂, [σ₁, σ₂])
type SingularPairs = (DMatrix<f64>, DMatrix<f64>, [f64; 2]);

/// The two leading singular triplets (μ_k, ν_k, σ_k) of a small square M, from the symmetric
/// eigenproblem of MᵀM: ν_k its eigenvectors, σ_k = √λ_k, μ_k = M ν_k / σ_k. (nalgebra's SVD
/// returns inaccurate singular vectors for some rank-deficient 3 × 3 matrices, and M here has
/// rank ≤ 2.) A zero σ_k gets μ_k = ν_k, as LAPACK returns for a zero matrix.
fn leading_singular_pairs(m: &DMatrix<f64>) -> Result<SingularPairs, PlaceError> {
    let eig = hermitian_eigen(m.tr_mul(m))?;
    let mut idx: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    idx.sort_by(|&p, &q| eig.eigenvalues[q].total_cmp(&eig.eigenvalues[p]));
    let mut mu = DMatrix::zeros(m.nrows(), 2);
    let mut nu = DMatrix::zeros(m.ncols(), 2);
    let mut sv = [0.0; 2];
    for (k, &e) in idx.iter().take(2).enumerate() {
        let v = eig.eigenvectors.column(e);
        sv[k] = eig.eigenvalues[e].max(0.0).sqrt();
        nu.set_column(k, &v);
        if sv[k] > 0.0 {
            mu.set_column(k, &(m * v / sv[k]));
        } else {
            mu.set_column(k, &v);
        }
    }
    Ok((mu, nu, sv))
}

/// out ← scale · (re + i im)
fn set_complex(
    out: &mut DVector<Complex64>,
    re: DVectorView<f64>,
    im: DVectorView<f64>,
    scale: f64,
) {
    for ((o, &r), &i) in out.iter_mut().zip(re.iter()).zip(im.iter()) {
        *o = Complex64::new(scale * r, scale * i);
    }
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
