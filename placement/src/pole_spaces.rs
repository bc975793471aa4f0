//! The eigenvector freedom of eq. (21): B = [U0 U1][Z; 0] (eq. 23), and for each pole λ_j the
//! space S_j = null(U1ᵀ(A − λ_j I)) in which its eigenvector x_j must lie.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::dense::singular::singular_values_in_place;
use crate::dense::{SPECIALISED_INPUTS, SPECIALISED_STATES};
use crate::householder::{factor, factor_sized, q_columns, q_columns_sized, Scalar};
use crate::input::OrderedPoles;
use crate::spectrum::singular_values;
use crate::PlaceError;

/// Full QR of B, eq. (23): U0 (n × m), U1 (n × (n − m)), Z (m × m, upper triangular), in
/// buffers reused from design to design.
pub(crate) struct InputBasis {
    pub u0: DMatrix<f64>,
    pub u1: DMatrix<f64>,
    pub z: DMatrix<f64>,
    factored: DMatrix<f64>,
    tau: Vec<f64>,
    u: DMatrix<f64>,
    singular: Vec<f64>,
    /// The B of the factors held (when `held`): the on-line redesign's B is the same every
    /// time, so its factors are kept.
    source: DMatrix<f64>,
    held: bool,
}

impl InputBasis {
    pub fn with_size(n: usize, m: usize) -> Self {
        InputBasis {
            u0: DMatrix::zeros(n, m),
            u1: DMatrix::zeros(n, n - m),
            z: DMatrix::zeros(m, m),
            factored: DMatrix::zeros(n, m),
            tau: Vec::with_capacity(m),
            u: DMatrix::zeros(n, n),
            singular: vec![0.0; m],
            source: DMatrix::zeros(n, m),
            held: false,
        }
    }

    /// Factors B (n × m, as sized) and requires full column rank (numpy's `matrix_rank` rule).
    pub fn factor(&mut self, b: &DMatrix<f64>) -> Result<(), PlaceError> {
        // Bit for bit: the reflectors' signs follow the sign of a zero.
        let same = || {
            self.source
                .iter()
                .zip(b.iter())
                .all(|(s, v)| s.to_bits() == v.to_bits())
        };
        if self.held && same() {
            return Ok(());
        }
        self.held = false;
        let (n, m) = b.shape();
        self.factored.copy_from(b);
        singular_values_in_place(self.factored.as_mut_slice(), n, m, &mut self.singular)?;
        let tol = self.singular[0] * n as f64 * f64::EPSILON;
        let rank = self.singular.iter().filter(|&&s| s > tol).count();
        if rank < m {
            return Err(PlaceError::Shape(format!(
                "B ({n}×{m}) has rank {rank}: full column rank needed"
            )));
        }
        self.factored.copy_from(b);
        factor(&mut self.factored, &mut self.tau);
        q_columns(&self.factored, &self.tau, 0, &mut self.u);
        self.u0.copy_from(&self.u.columns(0, m));
        self.u1.copy_from(&self.u.columns(m, n - m));
        self.z.fill(0.0);
        for c in 0..m {
            for r in 0..=c {
                self.z[(r, c)] = self.factored[(r, c)];
            }
        }
        self.source.copy_from(b);
        self.held = true;
        Ok(())
    }
}

/// Rank with numpy's `matrix_rank` threshold σ_max · max(rows, cols) · ε.
pub(crate) fn numerical_rank<T: Scalar>(m: DMatrix<T>) -> Result<usize, PlaceError> {
    let dim = m.nrows().max(m.ncols());
    let sv = singular_values(m)?;
    let tol = sv.max() * dim as f64 * f64::EPSILON;
    Ok(sv.iter().filter(|&&s| s > tol).count())
}

/// Orthonormal bases S_j (n × m) of the eigenvector spaces, one per real pole and one per pair,
/// kept (with their scratch) from design to design.
pub(crate) struct PoleSpaces {
    pub n: usize,
    /// The first `nb_real` are in use.
    real: Vec<DMatrix<f64>>,
    nb_real: usize,
    /// For the pair a ± ib: the space of the a + ib member; the first `nb_pairs` are in use.
    pairs: Vec<DMatrix<Complex64>>,
    nb_pairs: usize,
    at_u1: DMatrix<f64>,
    shifted: DMatrix<f64>,
    shifted_c: DMatrix<Complex64>,
    tau: Vec<f64>,
    tau_c: Vec<Complex64>,
    sum_c: DVector<Complex64>,
}

impl PoleSpaces {
    /// Room for n real poles or n/2 pairs: no later design of this size allocates.
    pub fn with_size(n: usize, m: usize) -> Self {
        PoleSpaces {
            n,
            real: (0..n).map(|_| DMatrix::zeros(n, m)).collect(),
            nb_real: 0,
            pairs: (0..n / 2).map(|_| DMatrix::zeros(n, m)).collect(),
            nb_pairs: 0,
            at_u1: DMatrix::zeros(n, n - m),
            shifted: DMatrix::zeros(n, n - m),
            shifted_c: DMatrix::zeros(n, n - m),
            tau: Vec::with_capacity(n),
            tau_c: Vec::with_capacity(n),
            sum_c: DVector::zeros(n),
        }
    }

    /// S_j as scipy forms it: the trailing m columns of the full QR of (A − λ_j I)ᵀ U1, with λ_j
    /// the Im < 0 member for a pair; since (A − λ̄ I)ᵀ = (A − λ I)ᴴ, that is the space of λ = a + ib.
    /// A rank defect of that matrix means λ_j is an uncontrollable mode (PBH test).
    pub fn compute(
        &mut self,
        a: &DMatrix<f64>,
        basis: &InputBasis,
        poles: &OrderedPoles,
    ) -> Result<(), PlaceError> {
        // (A − λI)ᵀ U1 = AᵀU1 − λ U1: one product for all poles.
        a.tr_mul_to(&basis.u1, &mut self.at_u1);
        // Sized for n real poles or n/2 pairs, and `poles` holds n.
        debug_assert!(poles.real.len() <= self.real.len() && poles.upper.len() <= self.pairs.len());
        self.nb_real = poles.real.len();
        self.nb_pairs = poles.upper.len();
        for (s, &p) in self.real.iter_mut().zip(&poles.real) {
            self.shifted
                .zip_zip_apply(&self.at_u1, &basis.u1, |d, au, u| *d = au - u * p);
            kernel(&mut self.shifted, &mut self.tau, s, Complex64::new(p, 0.0))?;
        }
        for (s, &p) in self.pairs.iter_mut().zip(&poles.upper) {
            let lower = p.conj();
            self.shifted_c
                .zip_zip_apply(&self.at_u1, &basis.u1, |d, au, u| {
                    *d = Complex64::new(au, 0.0) - lower * u;
                });
            kernel(&mut self.shifted_c, &mut self.tau_c, s, p)?;
        }
        Ok(())
    }

    /// Number of real poles: X's leading columns; the pairs' columns follow.
    pub fn nb_real(&self) -> usize {
        self.nb_real
    }

    pub fn real(&self) -> &[DMatrix<f64>] {
        &self.real[..self.nb_real]
    }

    pub fn pairs(&self) -> &[DMatrix<Complex64>] {
        &self.pairs[..self.nb_pairs]
    }

    /// Step 4 of the spec: x_j = normalised sum of the columns of S_j; a pair stored [Re x, Im x].
    pub fn initial_x(&mut self, x: &mut DMatrix<f64>) {
        for (j, s) in self.real[..self.nb_real].iter().enumerate() {
            let mut col = x.column_mut(j);
            col.fill(0.0);
            for c in s.column_iter() {
                col += c;
            }
            let norm = col.norm();
            col.unscale_mut(norm);
        }
        let sum = &mut self.sum_c;
        for (k, s) in self.pairs[..self.nb_pairs].iter().enumerate() {
            let first = self.nb_real + 2 * k;
            sum.fill(Complex64::new(0.0, 0.0));
            for c in s.column_iter() {
                *sum += c;
            }
            let norm = Complex64::new(sum.norm(), 0.0);
            for (r, v) in sum.iter().enumerate() {
                let v = v / norm;
                x[(r, first)] = v.re;
                x[(r, first + 1)] = v.im;
            }
        }
    }
}

/// Orthonormal basis `out` (n × m) of the complement of range(p), p being n × (n − m), from its
/// full QR (p is overwritten). The rank decision reads R's diagonal: σ_min(p) ≤ min |r_ii|, so a
/// negligible r_ii proves a rank defect; a defect the unpivoted QR misses still shows later as a
/// singular X, which the design then traces by the PBH test.
fn kernel<T: Scalar>(
    p: &mut DMatrix<T>,
    tau: &mut Vec<T>,
    out: &mut DMatrix<T>,
    pole: Complex64,
) -> Result<(), PlaceError> {
    // The controller's 9 × 7: with the sizes constants the short loops unroll (the same code,
    // compiled twice).
    const N: usize = SPECIALISED_STATES;
    const COLS: usize = SPECIALISED_STATES - SPECIALISED_INPUTS;
    match p.shape() {
        (N, COLS) => kernel_sized(p, N, COLS, tau, out, pole),
        (n, cols) => kernel_sized(p, n, cols, tau, out, pole),
    }
}

#[inline(always)]
fn kernel_sized<T: Scalar>(
    p: &mut DMatrix<T>,
    n: usize,
    cols: usize,
    tau: &mut Vec<T>,
    out: &mut DMatrix<T>,
    pole: Complex64,
) -> Result<(), PlaceError> {
    let data = p.as_mut_slice();
    factor_sized(data, n, cols, tau);
    let largest = (0..cols)
        .map(|i| data[i * n + i].modulus())
        .fold(0.0, f64::max);
    let tol = largest * n as f64 * f64::EPSILON;
    if (0..cols).any(|i| data[i * n + i].modulus() <= tol) {
        return Err(PlaceError::Uncontrollable(pole));
    }
    q_columns_sized(data, n, tau, cols, out);
    Ok(())
}
