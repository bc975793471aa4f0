//! From eigenvectors to gain: eq. (22), and the conditioning κ₂(X) of eq. (25).

use nalgebra::DMatrix;

use crate::dense::lu;
use crate::dense::singular::singular_values_in_place;
use crate::input::OrderedPoles;
use crate::pole_spaces::InputBasis;
use crate::PlaceError;

/// Real block-diagonal Λ_r (n × n) matching X's columns: the real poles on the diagonal, and for
/// a pair stored as [Re x, Im x] with x the eigenvector of a + ib the block [[a, b], [−b, a]]
/// (A [Re x, Im x] = [Re x, Im x] Λ_block).
pub(crate) fn real_lambda(poles: &OrderedPoles) -> DMatrix<f64> {
    let n = poles.len();
    let mut l = DMatrix::zeros(n, n);
    for (j, &p) in poles.real.iter().enumerate() {
        l[(j, j)] = p;
    }
    for (k, p) in poles.upper.iter().enumerate() {
        let c = poles.real.len() + 2 * k;
        l[(c, c)] = p.re;
        l[(c + 1, c + 1)] = p.re;
        l[(c, c + 1)] = p.im;
        l[(c + 1, c)] = -p.im;
    }
    l
}

/// Buffers of eq. (22) and κ₂, reused from design to design.
pub(crate) struct GainWorkspace {
    /// X Λ, then (X Λ X⁻¹)ᵀ.
    closed_t: DMatrix<f64>,
    /// LU of X, then X with unit columns.
    lu: DMatrix<f64>,
    pivots: Vec<usize>,
    /// A − X Λ X⁻¹.
    rest: DMatrix<f64>,
    singular: Vec<f64>,
}

impl GainWorkspace {
    pub fn with_size(n: usize) -> Self {
        GainWorkspace {
            closed_t: DMatrix::zeros(n, n),
            lu: DMatrix::zeros(n, n),
            pivots: vec![0; n],
            rest: DMatrix::zeros(n, n),
            singular: vec![0.0; n],
        }
    }

    /// Eq. (22): K = Z⁻¹ U0ᵀ (A − X Λ X⁻¹), so that (A − B K) X = X Λ (eq. 20) whenever every
    /// column of X lies in its space S_j (eq. 21). Λ is the real block-diagonal form of
    /// [`real_lambda`], applied without forming it. `k` is m × n.
    pub fn gain(
        &mut self,
        a: &DMatrix<f64>,
        basis: &InputBasis,
        x: &DMatrix<f64>,
        poles: &OrderedPoles,
        k: &mut DMatrix<f64>,
    ) -> Result<(), PlaceError> {
        let singular = || PlaceError::Numerical("eigenvector matrix X is singular".into());
        let n = x.nrows();
        // (X Λ)ᵀ, row by row.
        for (j, &p) in poles.real.iter().enumerate() {
            for r in 0..n {
                self.closed_t[(j, r)] = x[(r, j)] * p;
            }
        }
        for (i, p) in poles.upper.iter().enumerate() {
            let c = poles.real.len() + 2 * i;
            for r in 0..n {
                let (re, im) = (x[(r, c)], x[(r, c + 1)]);
                self.closed_t[(c, r)] = re * p.re - im * p.im;
                self.closed_t[(c + 1, r)] = re * p.im + im * p.re;
            }
        }
        // X Λ X⁻¹ = (X⁻ᵀ (X Λ)ᵀ)ᵀ, by one LU of X.
        self.lu.copy_from(x);
        lu::factor(&mut self.lu, &mut self.pivots);
        if !lu::solve_transposed(&self.lu, &self.pivots, self.closed_t.as_mut_slice()) {
            return Err(singular());
        }
        for c in 0..n {
            for r in 0..n {
                self.rest[(r, c)] = a[(r, c)] - self.closed_t[(c, r)];
            }
        }
        basis.u0.tr_mul_to(&self.rest, k);
        if !basis.z.solve_upper_triangular_mut(k) {
            return Err(PlaceError::Numerical("Z is singular".into()));
        }
        if k.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(singular())
        }
    }

    /// Solves X Y = B, `cols` holding B's columns (n each) overwritten by Y, with the LU of X
    /// that the last [`GainWorkspace::gain`] left; false if X is singular.
    pub fn solve_x(&self, cols: &mut [f64]) -> bool {
        lu::solve(&self.lu, &self.pivots, cols)
    }

    /// κ₂ of X (its first `nb_real` columns real eigenvectors, then pairs) with every
    /// eigenvector scaled to unit norm. A pair's complex columns x̄, x relate to [Re x, Im x] by
    /// the unitary (1/√2)[[1, 1], [−i, i]], so scaling the two real columns by √2/‖x‖ gives the
    /// complex matrix's singular values. +∞ for a singular X.
    pub fn kappa(&mut self, x: &DMatrix<f64>, nb_real: usize) -> Result<f64, PlaceError> {
        self.lu.copy_from(x);
        kappa_in(&mut self.lu, nb_real, &mut self.singular)
    }
}

/// [`GainWorkspace::kappa`] of `xn` (overwritten), with `singular` (n) as scratch.
fn kappa_in(
    xn: &mut DMatrix<f64>,
    nb_real: usize,
    singular: &mut [f64],
) -> Result<f64, PlaceError> {
    let n = xn.ncols();
    for j in 0..nb_real {
        let norm = xn.column(j).norm();
        xn.column_mut(j).unscale_mut(norm);
    }
    for c in (nb_real..n).step_by(2) {
        let norm = (xn.column(c).norm_squared() + xn.column(c + 1).norm_squared()).sqrt();
        let scale = std::f64::consts::SQRT_2 / norm;
        xn.column_mut(c).scale_mut(scale);
        xn.column_mut(c + 1).scale_mut(scale);
    }
    if !xn.iter().all(|v| v.is_finite()) {
        return Ok(f64::INFINITY);
    }
    singular_values_in_place(xn.as_mut_slice(), n, n, singular)?;
    let (max, min) = (singular[0], singular[n - 1]);
    Ok(if min > 0.0 { max / min } else { f64::INFINITY })
}
