//! Eigenvalues with an iteration cap, eigenvectors for a given spectrum, and the pole error
//! used to accept a design.

use nalgebra::{DMatrix, DVector, SVD};
use num_complex::Complex64;

use crate::dense::eigen::eigenvalues_in_place;
use crate::dense::lu;
use crate::householder::Scalar;
use crate::PlaceError;

/// Iteration cap of the SVDs (n ≤ a few dozen here).
const SMALL_SOLVER_MAX_ITER: usize = 1000;

fn all_finite<T: Scalar>(m: &DMatrix<T>) -> bool {
    m.iter()
        .all(|v| v.real().is_finite() && v.imaginary().is_finite())
}

/// Singular values by nalgebra's SVD, iteration-capped, and an error instead of its panic on
/// non-finite input. (Only the values: its vectors are unreliable for some rank-deficient input.)
pub(crate) fn singular_values<T: Scalar>(m: DMatrix<T>) -> Result<DVector<f64>, PlaceError> {
    if !all_finite(&m) {
        return Err(PlaceError::Numerical("non-finite matrix in an SVD".into()));
    }
    SVD::try_new(m, false, false, f64::EPSILON, SMALL_SOLVER_MAX_ITER)
        .map(|svd| svd.singular_values)
        .ok_or_else(|| PlaceError::Numerical("SVD did not converge".into()))
}

/// Eigenvalues of a real square matrix (balancing, Hessenberg form, Francis double-shift QR),
/// iteration-capped (an error, not a hang, if it does not converge). Real eigenvalues have Im
/// exactly 0, pairs are exact conjugates.
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex64>, PlaceError> {
    let n = m.nrows();
    if m.ncols() != n {
        return Err(PlaceError::Shape(format!(
            "eigenvalues of a {}×{} matrix",
            n,
            m.ncols()
        )));
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    crate::input::check_finite(m.as_slice(), "matrix")?;
    let mut work = m.clone();
    let mut out = vec![Complex64::new(0.0, 0.0); n];
    eigenvalues_in_place(work.as_mut_slice(), n, &mut out)?;
    Ok(out)
}

/// Largest relative error |λ_achieved − λ_requested| / |λ_requested| under the pairing of the two
/// lists that makes it smallest (a bottleneck assignment), so the check does not depend on the
/// order eigenvalues come out in. A requested pole at 0 is compared absolutely. Lists of different
/// length or with non-finite entries give +∞.
#[must_use]
pub fn max_pole_error(achieved: &[Complex64], requested: &[Complex64]) -> f64 {
    PoleMatching::default().max_error(achieved, requested)
}

/// The buffers of [`max_pole_error`], reused from call to call (no allocation once they have
/// held lists of the current length).
#[derive(Debug, Clone, Default)]
pub struct PoleMatching {
    /// cost[a·n + r]: relative error of achieved a against requested r.
    cost: Vec<f64>,
    levels: Vec<f64>,
    owner: Vec<Option<usize>>,
    seen: Vec<bool>,
}

impl PoleMatching {
    /// Room for lists of n poles.
    pub fn with_capacity(n: usize) -> Self {
        PoleMatching {
            cost: Vec::with_capacity(n * n),
            levels: Vec::with_capacity(n * n),
            owner: Vec::with_capacity(n),
            seen: Vec::with_capacity(n),
        }
    }

    /// [`max_pole_error`] in these buffers.
    #[must_use]
    pub fn max_error(&mut self, achieved: &[Complex64], requested: &[Complex64]) -> f64 {
        let n = requested.len();
        let finite = |p: &Complex64| p.re.is_finite() && p.im.is_finite();
        if achieved.len() != n || !achieved.iter().chain(requested).all(finite) {
            return f64::INFINITY;
        }
        self.cost.clear();
        for a in achieved {
            self.cost.extend(requested.iter().map(|r| {
                let scale = if r.norm() > 0.0 { r.norm() } else { 1.0 };
                (a - r).norm() / scale
            }));
        }
        self.levels.clear();
        self.levels.extend_from_slice(&self.cost);
        // Equal keys under total_cmp are equal bits, so an unstable sort gives the same list.
        self.levels.sort_unstable_by(f64::total_cmp);
        self.levels.dedup();
        // The smallest level admitting a perfect matching; the largest always does.
        let (mut lo, mut hi) = (0, self.levels.len().saturating_sub(1));
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.perfect_matching(n, self.levels[mid]) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        self.levels.get(lo).copied().unwrap_or(0.0)
    }

    /// Whether achieved and requested poles can be paired with every cost ≤ `limit` (Kuhn's
    /// augmenting paths).
    fn perfect_matching(&mut self, n: usize, limit: f64) -> bool {
        self.owner.clear();
        self.owner.resize(n, None);
        for row in 0..n {
            self.seen.clear();
            self.seen.resize(n, false);
            if !augment(row, n, &self.cost, limit, &mut self.seen, &mut self.owner) {
                return false;
            }
        }
        true
    }
}

fn augment(
    row: usize,
    n: usize,
    cost: &[f64],
    limit: f64,
    seen: &mut [bool],
    owner: &mut [Option<usize>],
) -> bool {
    for col in 0..n {
        if cost[row * n + col] <= limit && !seen[col] {
            seen[col] = true;
            if owner[col].is_none_or(|r| augment(r, n, cost, limit, seen, owner)) {
                owner[col] = Some(row);
                return true;
            }
        }
    }
    false
}

/// Orders poles as the designs list them: real ones ascending, then pairs (Im < 0 member first).
/// Eigenvalues from [`eigenvalues`] have exact-zero imaginary parts when real. Equal keys are
/// equal poles, so the unstable sort (which never allocates) gives the stable order.
pub(crate) fn sort_poles(poles: &mut [Complex64]) {
    let key = |p: &Complex64| (p.im != 0.0, p.re, -p.im.abs(), p.im > 0.0);
    poles.sort_unstable_by(|x, y| {
        let (kx, ky) = (key(x), key(y));
        kx.0.cmp(&ky.0)
            .then(kx.1.total_cmp(&ky.1))
            .then(kx.2.total_cmp(&ky.2))
            .then(kx.3.cmp(&ky.3))
    });
}

/// The buffers of [`Eigenvectors::matrix`], reused from design to design: real poles are
/// iterated in real arithmetic, pairs in complex.
pub(crate) struct Eigenvectors {
    real: InverseIteration<f64>,
    complex: InverseIteration<Complex64>,
    pivots: Vec<usize>,
}

impl Eigenvectors {
    pub fn with_size(n: usize) -> Self {
        Eigenvectors {
            real: InverseIteration::with_size(n),
            complex: InverseIteration::with_size(n),
            pivots: vec![0; n],
        }
    }

    /// Eigenvector matrix `x` of `m` for its eigenvalues `poles` (ordered as [`sort_poles`]
    /// gives them), stored real: a pair as [Re x, Im x] with x the unit eigenvector of its
    /// Im > 0 member. Each vector comes from inverse iteration with the computed eigenvalue.
    pub fn matrix(
        &mut self,
        m: &DMatrix<f64>,
        poles: &[Complex64],
        x: &mut DMatrix<f64>,
    ) -> Result<(), PlaceError> {
        debug_assert_eq!(poles.len(), m.nrows());
        let mut col = 0;
        while col < poles.len() {
            let p = poles[col];
            if p.im == 0.0 {
                let v = self.real.null_vector(m, p.re, &mut self.pivots)?;
                x.set_column(col, v);
                col += 1;
            } else {
                // The pair's members are adjacent (Im < 0 first).
                let v = self.complex.null_vector(m, p.conj(), &mut self.pivots)?;
                for (r, e) in v.iter().enumerate() {
                    x[(r, col)] = e.re;
                    x[(r, col + 1)] = e.im;
                }
                col += 2;
            }
        }
        Ok(())
    }
}

/// Inverse iteration in one scalar type: the LU of the shifted matrix and the iterate.
struct InverseIteration<T: Scalar> {
    lu: DMatrix<T>,
    v: DVector<T>,
}

impl<T: Scalar> InverseIteration<T> {
    fn with_size(n: usize) -> Self {
        InverseIteration {
            lu: DMatrix::zeros(n, n),
            v: DVector::zeros(n),
        }
    }

    /// The unit null vector of m − λI (λ a computed eigenvalue) by inverse iteration: each solve
    /// multiplies the eigenvector's component by 1/|λ error| and the others by 1/separation, so
    /// a few steps suffice.
    fn null_vector(
        &mut self,
        m: &DMatrix<f64>,
        lambda: T,
        pivots: &mut [usize],
    ) -> Result<&DVector<T>, PlaceError> {
        const STEPS: usize = 3;
        let n = m.nrows();
        self.shift(m, lambda, 0.0);
        // The scale of m, not of m − λI, whose diagonal may cancel to zero (all of it for
        // n = 1: a nudge of ε times that zero would make the first solve overflow).
        let scale = m
            .iter()
            .map(|v| v.abs())
            .fold(lambda.modulus(), f64::max)
            .max(f64::MIN_POSITIVE);
        lu::factor(&mut self.lu, pivots);
        // λ exact to the last bit makes a zero pivot: move off it by growing rounding-sized shifts.
        let mut nudge = f64::EPSILON * scale;
        while lu::has_zero_pivot(&self.lu) && nudge < 1e-6 * scale {
            self.shift(m, lambda, nudge);
            lu::factor(&mut self.lu, pivots);
            nudge *= 16.0;
        }
        self.v.fill(T::from_real(1.0 / (n as f64).sqrt()));
        for _ in 0..STEPS {
            if !lu::solve(&self.lu, pivots, self.v.as_mut_slice()) {
                return Err(PlaceError::Numerical(
                    "inverse iteration hit a singular pivot".into(),
                ));
            }
            let norm = self.v.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return Err(PlaceError::Numerical("inverse iteration diverged".into()));
            }
            self.v.unscale_mut(norm);
        }
        Ok(&self.v)
    }

    /// m − λI + nudge·I into `self.lu`.
    fn shift(&mut self, m: &DMatrix<f64>, lambda: T, nudge: f64) {
        for (s, &v) in self.lu.iter_mut().zip(m.iter()) {
            *s = T::from_real(v);
        }
        for i in 0..m.nrows() {
            self.lu[(i, i)] = self.lu[(i, i)] - lambda + T::from_real(nudge);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> Complex64 {
        Complex64::new(re, im)
    }

    #[test]
    fn eigenvalues_of_a_rotation_block_and_a_real_root() {
        let m = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.0, -2.0, -1.0, 0.0, 0.0, 0.0, -3.0]);
        let mut ev = eigenvalues(&m).unwrap();
        sort_poles(&mut ev);
        let want = [c(-3.0, 0.0), c(-1.0, -2.0), c(-1.0, 2.0)];
        assert!(max_pole_error(&ev, &want) < 1e-14, "{ev:?}");
    }

    #[test]
    fn eigenvalues_reject_bad_input() {
        assert!(matches!(
            eigenvalues(&DMatrix::zeros(2, 3)),
            Err(PlaceError::Shape(_))
        ));
        let mut m = DMatrix::<f64>::identity(2, 2);
        m[(0, 1)] = f64::NAN;
        assert!(matches!(eigenvalues(&m), Err(PlaceError::NonFinite(_))));
    }

    #[test]
    fn pole_error_pairs_optimally_not_greedily() {
        // Nearest-first pairing would match -1.05 with -1.0 and leave -0.9 for -1.1 (error 0.18).
        let requested = [c(-1.0, 0.0), c(-1.1, 0.0)];
        let achieved = [c(-1.05, 0.0), c(-0.9, 0.0)];
        let best = [(0.9f64 - 1.0).abs() / 1.0, (1.1f64 - 1.05).abs() / 1.1];
        let e = max_pole_error(&achieved, &requested);
        assert!((e - best[0].max(best[1])).abs() < 1e-15, "{e}");
    }

    #[test]
    fn pole_error_of_mismatched_lists_is_infinite() {
        assert_eq!(max_pole_error(&[c(1.0, 0.0)], &[]), f64::INFINITY);
        assert_eq!(
            max_pole_error(&[c(f64::NAN, 0.0)], &[c(1.0, 0.0)]),
            f64::INFINITY
        );
    }

    #[test]
    fn eigenvector_matrix_satisfies_the_real_block_equation() {
        let m = DMatrix::from_row_slice(3, 3, &[-3.0, 1.0, 0.5, 0.0, 0.0, 1.0, 0.0, -5.0, -2.0]);
        let mut poles = eigenvalues(&m).unwrap();
        sort_poles(&mut poles);
        let mut x = DMatrix::zeros(3, 3);
        Eigenvectors::with_size(3)
            .matrix(&m, &poles, &mut x)
            .unwrap();
        let mut lambda = DMatrix::zeros(3, 3);
        lambda[(0, 0)] = poles[0].re;
        let (a, b) = (poles[2].re, poles[2].im);
        lambda
            .view_mut((1, 1), (2, 2))
            .copy_from_slice(&[a, -b, b, a]);
        assert!(b > 0.0);
        assert!((&m * &x - &x * lambda).norm() < 1e-13 * x.norm());
    }
}
