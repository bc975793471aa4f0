//! From eigenvectors to gain: eq. (22), and the conditioning κ₂(X) of eq. (25).

use nalgebra::DMatrix;

use crate::dense::lanes::transposed_product;
use crate::dense::singular::{singular_values_from, singular_values_with_vectors};
use crate::dense::{copy_matrix, lu};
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
    /// U0ᵀ X (m × n).
    u0_x: DMatrix<f64>,
    /// (U0ᵀ X Λ)ᵀ, then (U0ᵀ X Λ X⁻¹)ᵀ (n × m).
    placed_t: DMatrix<f64>,
    /// LU of X, or X with unit columns while κ₂ is computed.
    lu: DMatrix<f64>,
    pivots: Vec<usize>,
    singular: Vec<f64>,
    /// The start of κ₂'s Jacobi sweeps, then the right singular vectors of the X measured.
    v: DMatrix<f64>,
    rotated: DMatrix<f64>,
}

impl GainWorkspace {
    pub fn with_size(n: usize, m: usize) -> Self {
        GainWorkspace {
            u0_x: DMatrix::zeros(m, n),
            placed_t: DMatrix::zeros(n, m),
            lu: DMatrix::zeros(n, n),
            pivots: vec![0; n],
            singular: vec![0.0; n],
            v: DMatrix::identity(n, n),
            rotated: DMatrix::zeros(n, n),
        }
    }

    /// Eq. (22): K = Z⁻¹ U0ᵀ (A − X Λ X⁻¹), so that (A − B K) X = X Λ (eq. 20) whenever every
    /// column of X lies in its space S_j (eq. 21). Λ is the real block-diagonal form of
    /// [`real_lambda`], applied without forming it, and U0ᵀ is applied first, so that the solve
    /// with X has m right-hand sides, not n. `factored`: an LU of this X already made (the
    /// sweeps end with one). `k` is m × n; the LU of X is kept (see [`GainWorkspace::solve_x`]).
    pub fn gain(
        &mut self,
        a: &DMatrix<f64>,
        basis: &InputBasis,
        x: &DMatrix<f64>,
        factored: Option<lu::Factored<'_>>,
        poles: &OrderedPoles,
        k: &mut DMatrix<f64>,
    ) -> Result<(), PlaceError> {
        let singular = || PlaceError::Numerical("eigenvector matrix X is singular".into());
        let m = k.nrows();
        let n = x.nrows();
        let u0 = basis.u0.as_slice();
        transposed_product(u0, x.as_slice(), n, self.u0_x.as_mut_slice());
        // (U0ᵀ X Λ)ᵀ, row by row.
        for (j, &p) in poles.real.iter().enumerate() {
            for i in 0..m {
                self.placed_t[(j, i)] = self.u0_x[(i, j)] * p;
            }
        }
        for (pair, p) in poles.upper.iter().enumerate() {
            let c = poles.real.len() + 2 * pair;
            for i in 0..m {
                let (re, im) = (self.u0_x[(i, c)], self.u0_x[(i, c + 1)]);
                self.placed_t[(c, i)] = re * p.re - im * p.im;
                self.placed_t[(c + 1, i)] = re * p.im + im * p.re;
            }
        }
        // U0ᵀ X Λ X⁻¹ = (X⁻ᵀ (U0ᵀ X Λ)ᵀ)ᵀ, by one LU of X.
        match factored {
            Some((lu, pivots)) => {
                copy_matrix(&mut self.lu, lu);
                self.pivots.copy_from_slice(pivots);
            }
            None => {
                copy_matrix(&mut self.lu, x);
                lu::factor(&mut self.lu, &mut self.pivots);
            }
        }
        if !lu::solve_transposed(&self.lu, &self.pivots, self.placed_t.as_mut_slice()) {
            return Err(singular());
        }
        transposed_product(u0, a.as_slice(), n, k.as_mut_slice());
        let placed_t = self.placed_t.as_slice();
        for (c, col) in k.as_mut_slice().chunks_exact_mut(m).enumerate() {
            for (i, e) in col.iter_mut().enumerate() {
                *e -= placed_t[i * n + c];
            }
        }
        if !basis.z.solve_upper_triangular_mut(k) {
            return Err(PlaceError::Numerical("Z is singular".into()));
        }
        if k.as_slice().iter().all(|v| v.is_finite()) {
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
    /// complex matrix's singular values. +∞ for a singular X. `start`: right singular vectors
    /// of a nearby X (a warm redesign's one sweep moves X little, so one sweep of small
    /// rotations converges); otherwise QR-preconditioned Jacobi. Either way X's right singular
    /// vectors are left in [`GainWorkspace::singular_vectors`].
    pub fn kappa(
        &mut self,
        x: &DMatrix<f64>,
        nb_real: usize,
        start: Option<&DMatrix<f64>>,
    ) -> Result<f64, PlaceError> {
        let n = x.ncols();
        let xn = &mut self.lu;
        copy_matrix(xn, x);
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
        if !xn.as_slice().iter().all(|v| v.is_finite()) {
            return Ok(f64::INFINITY);
        }
        let singular = &mut self.singular;
        if let Some(v) = start {
            copy_matrix(&mut self.v, v);
            singular_values_from(
                xn.as_mut_slice(),
                n,
                self.v.as_mut_slice(),
                self.rotated.as_mut_slice(),
                singular,
            )?;
        } else {
            singular_values_with_vectors(
                xn.as_mut_slice(),
                n,
                self.v.as_mut_slice(),
                &mut self.pivots,
                singular,
            )?;
        }
        let (max, min) = (singular[0], singular[n - 1]);
        Ok(if min > 0.0 { max / min } else { f64::INFINITY })
    }

    /// The right singular vectors the last [`GainWorkspace::kappa`] found.
    pub fn singular_vectors(&self) -> &DMatrix<f64> {
        &self.v
    }
}
