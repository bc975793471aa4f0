//! M2: the textbook rank-one ("cyclic") design K = K0 + q kᵀ, with k the single-input gain
//! placing all n poles on (A1, b) = (A − B K0, B q). It uses none of the eigenvector freedom.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::householder::{apply_q, reflect_columns, reflector};
use crate::input::{check_finite, check_system, OrderedPoles};
use crate::robust::{closed_loop, closed_loop_poles};
use crate::spectrum::{eigenvalues, Eigenvectors};
use crate::{Design, PlaceError, Placer};

/// M2: K = K0 + q kᵀ. `k0` (m × n) is a fixed gain applied first and `q` (m) the direction in
/// input space that the single-input design drives: K0 makes (A − B K0, B q) controllable where
/// (A, B) needs more than one input for it (the controller spec's K0 feeds each integral to its
/// own input), and any q with B q ≠ 0 serves otherwise. A repeated pole is placed as any other,
/// by the characteristic polynomial; the cyclic closed loop has one eigenvector for it (it is
/// defective there), so its computed eigenvalues split around the pole (by 9e-6, relative, for
/// a double pole on the paper's system), and where they do not split far enough for inverse
/// iteration to tell their eigenvectors apart, X is singular and the design is refused as
/// [`PlaceError::Numerical`].
///
/// k is Ackermann's gain computed on the controller-Hessenberg form
/// (H, β e₁) = (Tᵀ A1 T, Tᵀ b) with T orthogonal: there the controllability matrix is upper
/// triangular, so Ackermann's kᵀ = e_nᵀ C⁻¹ p(A1) reduces to e_nᵀ p(H) / (β ∏ h_{i+1,i}), which is
/// evaluated factor by factor with one division per degree to stay well scaled. X is the
/// eigenvector matrix of the closed loop A − B K.
pub fn place_rank_one(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex64],
    k0: &DMatrix<f64>,
    q: &DVector<f64>,
) -> Result<Design, PlaceError> {
    let mut out = Design::empty();
    Placer::default().rank_one(a, b, poles, k0, q, &mut out)?;
    Ok(out)
}

impl Placer {
    /// [`place_rank_one`] into `out`.
    pub fn rank_one(
        &mut self,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        poles: &[Complex64],
        k0: &DMatrix<f64>,
        q: &DVector<f64>,
        out: &mut Design,
    ) -> Result<(), PlaceError> {
        check_system(a, b)?;
        let (n, m) = b.shape();
        check_free_choices(k0, q, n, m)?;
        let w = self.buffers(n, m);
        w.ordered.order(poles, n)?;
        out.fit(n, m);
        w.rank_one.gain(a, b, k0, q, &w.ordered, &mut out.k)?;
        closed_loop_poles(a, b, &mut w.closed, out)?;
        closed_loop(a, b, &out.k, &mut w.closed);
        w.rank_one
            .eigenvectors
            .matrix(&w.closed, &out.poles, &mut out.x)?;
        let nb_real = out.poles.iter().filter(|p| p.im == 0.0).count();
        out.kappa = w.gain.kappa(&out.x, nb_real, None)?;
        out.v.copy_from(w.gain.singular_vectors());
        if !out.kappa.is_finite() {
            return Err(PlaceError::Numerical(
                "closed loop is defective: X is singular".into(),
            ));
        }
        out.sweeps = 0;
        out.converged = false;
        Ok(())
    }
}

/// K0 must be m × n and q of length m, both finite.
fn check_free_choices(
    k0: &DMatrix<f64>,
    q: &DVector<f64>,
    n: usize,
    m: usize,
) -> Result<(), PlaceError> {
    if k0.shape() != (m, n) || q.len() != m {
        return Err(PlaceError::Shape(format!(
            "K0 must be {m}×{n} and q of length {m}, got {}×{} and {}",
            k0.nrows(),
            k0.ncols(),
            q.len()
        )));
    }
    check_finite(k0.as_slice(), "K0")?;
    check_finite(q.as_slice(), "q")
}

/// The buffers of an M2 design for n states, kept in a [`Placer`].
pub(crate) struct RankOneWorkspace {
    /// A1 = A − B K0, reduced in place to H = Tᵀ A1 T.
    h: DMatrix<f64>,
    /// T = P_0 P_1 ⋯ P_{n−1} as Householder reflectors stored the way `householder::factor`
    /// stores them: P_j = I − τ_j v vᵀ acts on rows j.., its v[1..] in column j below the
    /// diagonal. Column 0 holds b = B q until P_0 is made from it.
    reflectors: DMatrix<f64>,
    tau: Vec<f64>,
    /// Ackermann's row vector r (as a column), then k = T r.
    r: DVector<f64>,
    /// r H and r H², the products of one factor of p(H).
    rh: DVector<f64>,
    rhh: DVector<f64>,
    eigenvectors: Eigenvectors,
}

impl RankOneWorkspace {
    pub fn with_size(n: usize) -> Self {
        RankOneWorkspace {
            h: DMatrix::zeros(n, n),
            reflectors: DMatrix::zeros(n, n),
            tau: vec![0.0; n],
            r: DVector::zeros(n),
            rh: DVector::zeros(n),
            rhh: DVector::zeros(n),
            eigenvectors: Eigenvectors::with_size(n),
        }
    }

    /// K = K0 + q kᵀ into `gain` (m × n), k placing `poles` on (A1, b).
    fn gain(
        &mut self,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        k0: &DMatrix<f64>,
        q: &DVector<f64>,
        poles: &OrderedPoles,
        gain: &mut DMatrix<f64>,
    ) -> Result<(), PlaceError> {
        self.h.copy_from(a);
        self.h.gemm(-1.0, b, k0, 1.0);
        let mut b1 = self.reflectors.column_mut(0);
        b1.gemv(1.0, b, q, 0.0);
        if !self.h.iter().chain(b1.iter()).all(|v| v.is_finite()) {
            return Err(PlaceError::Numerical("A − B K0 or B q overflows".into()));
        }
        self.single_input_gain(poles)?;
        gain.copy_from(k0);
        gain.ger(1.0, q, &self.r, 1.0);
        Ok(())
    }

    /// k (in `self.r`) with eig(A1 − b kᵀ) = `poles`.
    fn single_input_gain(&mut self, poles: &OrderedPoles) -> Result<(), PlaceError> {
        let n = self.h.nrows();
        let tol = n as f64 * f64::EPSILON * self.h.norm().max(self.reflectors.column(0).norm());
        let beta = self.controller_hessenberg()?;
        // A zero β or subdiagonal splits off a block that b cannot reach.
        if beta.abs() <= tol {
            return Err(PlaceError::Uncontrollable(eigenvalues(&self.h)?[0]));
        }
        if let Some(i) = (0..n - 1).find(|&i| self.h[(i + 1, i)].abs() <= tol) {
            let tail = self.h.view((i + 1, i + 1), (n - i - 1, n - i - 1));
            return Err(PlaceError::Uncontrollable(
                eigenvalues(&tail.into_owned())?[0],
            ));
        }
        self.ackermann(poles, beta);
        apply_q(&self.reflectors, &self.tau, self.r.as_mut_slice());
        Ok(())
    }

    /// Reduces A1 (in `self.h`) to H = Tᵀ A1 T with Tᵀ b = β e₁ and H upper Hessenberg, and
    /// returns β: P_0 maps b to β e₁, then each P_j (j ≥ 1) zeroes column j − 1 below the
    /// subdiagonal and leaves e₁ alone (P_{n−1}, of one entry, is the identity).
    fn controller_hessenberg(&mut self) -> Result<f64, PlaceError> {
        let n = self.h.nrows();
        for j in 0..n {
            if j > 0 {
                let x = self.h.view((j, j - 1), (n - j, 1));
                self.reflectors.view_mut((j, j), (n - j, 1)).copy_from(&x);
            }
            let v = &mut self.reflectors.as_mut_slice()[j * n + j..(j + 1) * n];
            let tau = reflector(v);
            self.tau[j] = tau;
            if j > 0 {
                let column = &mut self.h.as_mut_slice()[(j - 1) * n + j..j * n];
                column[0] = v[0];
                column[1..].fill(0.0);
            }
            if tau != 0.0 {
                reflect_both_sides(&mut self.h, &v[1..], tau, j);
            }
        }
        if !self.h.iter().all(|v| v.is_finite()) {
            return Err(PlaceError::Numerical("Hessenberg reduction failed".into()));
        }
        Ok(self.reflectors[(0, 0)])
    }

    /// r = e_nᵀ p(H) / (β ∏ h_{i+1,i}) into `self.r`, one factor of p at a time (a pair's real
    /// quadratic as one), each followed by one divisor per degree: the subdiagonal from the
    /// bottom up, then β.
    fn ackermann(&mut self, poles: &OrderedPoles, beta: f64) {
        let n = self.h.nrows();
        let h = &self.h;
        let mut divisors = (0..n - 1).rev().map(|i| h[(i + 1, i)]).chain([beta]);
        let mut next_divisor = || divisors.next().unwrap_or(1.0);
        let (r, rh, rhh) = (&mut self.r, &mut self.rh, &mut self.rhh);
        r.fill(0.0);
        r[n - 1] = 1.0;
        for &p in &poles.real {
            // r ← r (H − λ I)
            h.tr_mul_to(r, rh);
            let d = next_divisor();
            for (ri, &rhi) in r.iter_mut().zip(rh.iter()) {
                *ri = (rhi - *ri * p) / d;
            }
        }
        for p in &poles.upper {
            // r ← r (H² − 2 Re λ H + |λ|² I), the real quadratic of the pair.
            h.tr_mul_to(r, rh);
            h.tr_mul_to(rh, rhh);
            let (d1, d2) = (next_divisor(), next_divisor());
            let (twice_re, norm_sqr) = (2.0 * p.re, p.norm_sqr());
            for ((ri, &rhi), &rhhi) in r.iter_mut().zip(rh.iter()).zip(rhh.iter()) {
                *ri = (rhhi - rhi * twice_re + *ri * norm_sqr) / d1 / d2;
            }
        }
    }
}

/// H ← P H P for the symmetric reflector P = I − τ v vᵀ acting on rows (and columns) `first..`,
/// v = [1; tail]: columns of H from the left, then columns of Hᵀ (its rows) from the right.
fn reflect_both_sides(h: &mut DMatrix<f64>, tail: &[f64], tau: f64, first: usize) {
    let n = h.nrows();
    reflect_columns(tail, tau, &mut h.as_mut_slice()[first * n..], n, first);
    h.transpose_mut();
    reflect_columns(tail, tau, h.as_mut_slice(), n, first);
    h.transpose_mut();
}
