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

// Both helpers are kept in line: called from two places, they were compiled out of line,
// which cost the warm design 12 % (its whole gain step is a few hundred operations).

/// (U0ᵀ X Λ)ᵀ into `placed_t` (n × m), through `u0_x` = U0ᵀ X (m × n): eq. (22) up to the
/// X⁻¹, Λ applied without forming it.
#[inline(always)]
fn placed_transposed(
    u0: &[f64],
    x: &DMatrix<f64>,
    poles: &OrderedPoles,
    u0_x: &mut DMatrix<f64>,
    placed_t: &mut DMatrix<f64>,
) {
    let m = u0_x.nrows();
    transposed_product(u0, x.as_slice(), x.nrows(), u0_x.as_mut_slice());
    for (j, &p) in poles.real.iter().enumerate() {
        for i in 0..m {
            placed_t[(j, i)] = u0_x[(i, j)] * p;
        }
    }
    for (pair, p) in poles.upper.iter().enumerate() {
        let c = poles.real.len() + 2 * pair;
        for i in 0..m {
            let (re, im) = (u0_x[(i, c)], u0_x[(i, c + 1)]);
            placed_t[(c, i)] = re * p.re - im * p.im;
            placed_t[(c + 1, i)] = re * p.im + im * p.re;
        }
    }
}

/// K = Z⁻¹ (`k` − `placed_t`ᵀ) in place, `k` holding U0ᵀ A (m × n) and `placed_t` the
/// (U0ᵀ X Λ X⁻¹)ᵀ of eq. (22); false if Z is singular.
#[inline(always)]
fn subtract_and_solve(k: &mut DMatrix<f64>, placed_t: &DMatrix<f64>, z: &DMatrix<f64>) -> bool {
    let (m, n) = k.shape();
    let placed_t = placed_t.as_slice();
    for (c, col) in k.as_mut_slice().chunks_exact_mut(m).enumerate() {
        for (i, e) in col.iter_mut().enumerate() {
            *e -= placed_t[i * n + c];
        }
    }
    z.solve_upper_triangular_mut(k)
}

/// The gain of eq. (22) after each sweep of a cold design, from the X⁻ᵀ that the sweeps keep
/// (no LU), to see how far the sweeps still move it: the stationarity stop of
/// [`crate::RobustOptions::gain_rtol`]. About 2 n² m multiply–adds: on the paper's system 3.9 k
/// instructions, 6 % of a sweep's (callgrind).
pub(crate) struct GainWatch {
    /// U0ᵀ A (m × n) of the design under way.
    u0_a: DMatrix<f64>,
    u0_x: DMatrix<f64>,
    /// (U0ᵀ X Λ)ᵀ (n × m).
    placed_t: DMatrix<f64>,
    /// X⁻ᵀ (U0ᵀ X Λ)ᵀ (n × m).
    applied: DMatrix<f64>,
    k: DMatrix<f64>,
    /// The K of the sweep before, if `has_before` (a sweep since [`GainWatch::start`]).
    before: DMatrix<f64>,
    has_before: bool,
    /// ‖K − K_before‖_F / ‖K‖_F of the sweep before the last and of the last, where known.
    changes: [Option<f64>; 2],
}

/// What the gain of eq. (22) is made of, besides X.
#[derive(Clone, Copy)]
pub(crate) struct GainInputs<'a> {
    pub a: &'a DMatrix<f64>,
    pub basis: &'a InputBasis,
    pub poles: &'a OrderedPoles,
}

impl GainWatch {
    pub fn with_size(n: usize, m: usize) -> Self {
        GainWatch {
            u0_a: DMatrix::zeros(m, n),
            u0_x: DMatrix::zeros(m, n),
            placed_t: DMatrix::zeros(n, m),
            applied: DMatrix::zeros(n, m),
            k: DMatrix::zeros(m, n),
            before: DMatrix::zeros(m, n),
            has_before: false,
            changes: [None; 2],
        }
    }

    /// A new design on `inputs`: no gain before.
    pub fn start(&mut self, inputs: GainInputs<'_>) {
        let n = inputs.a.nrows();
        transposed_product(
            inputs.basis.u0.as_slice(),
            inputs.a.as_slice(),
            n,
            self.u0_a.as_mut_slice(),
        );
        self.forget();
    }

    /// No gain before: the next changes start afresh, so that the rate ρ of
    /// [`GainWatch::still_to_come`] compares the changes of consecutive sweeps only.
    pub fn forget(&mut self) {
        self.has_before = false;
        self.changes = [None; 2];
    }

    /// How much the sweeps still to come would move the gain (relative, Frobenius norm), for X
    /// after a sweep, `inverse_t` = X⁻ᵀ: the changes of the last three sweeps extrapolated as a
    /// geometric series ([`geometric_tail`]), the iteration's linear rate near its fixed point.
    /// `None` until three changes are known, and while they do not shrink.
    pub fn still_to_come(
        &mut self,
        x: &DMatrix<f64>,
        inverse_t: &DMatrix<f64>,
        inputs: GainInputs<'_>,
    ) -> Option<f64> {
        let change = self.change(x, inverse_t, inputs);
        let [older, before] = self.changes;
        self.changes = [before, change];
        geometric_tail(change?, [older?, before?])
    }

    /// ‖K − K_before‖_F / ‖K‖_F for the gain K of `x`, with `inverse_t` = X⁻ᵀ, against the
    /// gain of the last call since [`GainWatch::start`]; `None` at the first call, or when K
    /// is not finite (which the design's own gain then reports).
    fn change(
        &mut self,
        x: &DMatrix<f64>,
        inverse_t: &DMatrix<f64>,
        inputs: GainInputs<'_>,
    ) -> Option<f64> {
        let u0 = inputs.basis.u0.as_slice();
        placed_transposed(u0, x, inputs.poles, &mut self.u0_x, &mut self.placed_t);
        self.applied.gemm(1.0, inverse_t, &self.placed_t, 0.0);
        copy_matrix(&mut self.k, &self.u0_a);
        let solved = subtract_and_solve(&mut self.k, &self.applied, &inputs.basis.z);
        let norm = self.k.norm();
        if !(solved && norm.is_finite()) {
            self.has_before = false;
            return None;
        }
        let change = self
            .has_before
            .then(|| self.k.metric_distance(&self.before) / norm);
        std::mem::swap(&mut self.k, &mut self.before);
        self.has_before = true;
        change
    }
}

/// c ρ / (1 − ρ): what changes shrinking by ρ a sweep add up to after the last one, c, with ρ
/// the larger of the last two ratios of the changes `before` (older first) and c; `None`
/// unless both shrink (0 once a sweep changed nothing). Two ratios, not one: where the
/// iteration wanders at its rounding floor instead of converging (κ₂ ≈ 10⁸ and more), one
/// change may happen to be far smaller than the one before, and would promise a tail of
/// nothing.
fn geometric_tail(c: f64, before: [f64; 2]) -> Option<f64> {
    if c == 0.0 {
        return Some(0.0);
    }
    let rate = (before[1] / before[0]).max(c / before[1]);
    (rate < 1.0).then(|| c * rate / (1.0 - rate))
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
        let n = x.nrows();
        let u0 = basis.u0.as_slice();
        placed_transposed(u0, x, poles, &mut self.u0_x, &mut self.placed_t);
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
        if !subtract_and_solve(k, &self.placed_t, &basis.z) {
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

#[cfg(test)]
mod tests {
    use super::geometric_tail;

    #[test]
    fn the_tail_of_shrinking_changes_is_their_geometric_sum() {
        // 1e-9, 1e-10, then 1e-11: ρ = 0.1, what is left 1e-12 + 1e-13 + … = 1e-12 / 0.9.
        let tail = geometric_tail(1e-11, [1e-9, 1e-10]).unwrap();
        assert!((tail - 1e-12 / 0.9).abs() < 1e-24, "{tail:e}");
        // The slower of the two rates counts: 1e-9, 5e-10 (ρ = 0.5), 1e-11.
        let tail = geometric_tail(1e-11, [1e-9, 5e-10]).unwrap();
        assert!((tail - 1e-11).abs() < 1e-24, "{tail:e}");
        assert_eq!(geometric_tail(0.0, [1e-9, 1e-10]), Some(0.0));
        assert_eq!(geometric_tail(0.0, [0.0, 0.0]), Some(0.0));
        // Changes that do not both shrink promise nothing: among them a wander at the
        // rounding floor whose last step happens to be small (6e-9, 8.2e-9, 1.4e-10).
        for (c, before) in [
            (1e-11, [1e-9, 1e-11]),
            (2e-11, [1e-9, 1e-11]),
            (1e-11, [1e-9, 0.0]),
            (1e-11, [0.0, 1e-10]),
            (1.4e-10, [6e-9, 8.2e-9]),
        ] {
            assert_eq!(geometric_tail(c, before), None, "{c:e} after {before:?}");
        }
    }
}
