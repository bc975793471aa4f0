//! The eigenvector freedom of eq. (21): B = [U0 U1][Z; 0] (eq. 23), and for each pole λ_j the
//! space S_j = null(U1ᵀ(A − λ_j I)) in which its eigenvector x_j must lie.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::householder::{factor, q_columns, Scalar};
use crate::input::OrderedPoles;
use crate::spectrum::singular_values;
use crate::PlaceError;

/// Full QR of B, eq. (23): U0 (n × m), U1 (n × (n − m)), Z (m × m, upper triangular).
pub(crate) struct InputBasis {
    pub u0: DMatrix<f64>,
    pub u1: DMatrix<f64>,
    pub z: DMatrix<f64>,
}

impl InputBasis {
    /// Factors B (n × m, 1 ≤ m ≤ n) and requires full column rank.
    pub fn new(b: &DMatrix<f64>) -> Result<Self, PlaceError> {
        let (n, m) = b.shape();
        let rank = numerical_rank(b.clone())?;
        if rank < m {
            return Err(PlaceError::Shape(format!(
                "B ({n}×{m}) has rank {rank}: full column rank needed"
            )));
        }
        let mut f = b.clone();
        let mut tau = Vec::new();
        factor(&mut f, &mut tau);
        let mut u = DMatrix::zeros(n, n);
        q_columns(&f, &tau, 0, &mut u);
        Ok(InputBasis {
            u0: u.columns(0, m).into_owned(),
            u1: u.columns(m, n - m).into_owned(),
            z: f.view((0, 0), (m, m)).upper_triangle(),
        })
    }
}

/// Rank with numpy's `matrix_rank` threshold σ_max · max(rows, cols) · ε.
pub(crate) fn numerical_rank<T: Scalar>(m: DMatrix<T>) -> Result<usize, PlaceError> {
    let dim = m.nrows().max(m.ncols());
    let sv = singular_values(m)?;
    let tol = sv.max() * dim as f64 * f64::EPSILON;
    Ok(sv.iter().filter(|&&s| s > tol).count())
}

/// Orthonormal bases S_j (n × m) of the eigenvector spaces, one per real pole and one per pair.
pub(crate) struct PoleSpaces {
    pub n: usize,
    pub real: Vec<DMatrix<f64>>,
    /// For the pair a ± ib: the space of the a + ib member.
    pub pairs: Vec<DMatrix<Complex64>>,
}

impl PoleSpaces {
    /// S_j as scipy forms it: the trailing m columns of the full QR of (A − λ_j I)ᵀ U1, with λ_j
    /// the Im < 0 member for a pair; since (A − λ̄ I)ᵀ = (A − λ I)ᴴ, that is the space of λ = a + ib.
    /// A rank defect of that matrix means λ_j is an uncontrollable mode (PBH test).
    pub fn new(
        a: &DMatrix<f64>,
        basis: &InputBasis,
        poles: &OrderedPoles,
    ) -> Result<Self, PlaceError> {
        // (A − λI)ᵀ U1 = AᵀU1 − λ U1: one product for all poles.
        let at_u1 = a.tr_mul(&basis.u1);
        let real = poles
            .real
            .iter()
            .map(|&p| kernel(&at_u1 - &basis.u1 * p, Complex64::new(p, 0.0)))
            .collect::<Result<_, _>>()?;
        let at_u1_c = at_u1.map(|v| Complex64::new(v, 0.0));
        let u1_c = basis.u1.map(|v| Complex64::new(v, 0.0));
        let pairs = poles
            .upper
            .iter()
            .map(|&p| kernel(&at_u1_c - &u1_c * p.conj(), p))
            .collect::<Result<_, _>>()?;
        Ok(PoleSpaces {
            n: a.nrows(),
            real,
            pairs,
        })
    }

    /// Number of real poles: X's leading columns; the pairs' columns follow.
    pub fn nb_real(&self) -> usize {
        self.real.len()
    }

    /// Step 4 of the spec: x_j = normalised sum of the columns of S_j; a pair stored [Re x, Im x].
    pub fn initial_x(&self) -> DMatrix<f64> {
        let mut x = DMatrix::zeros(self.n, self.n);
        for (j, s) in self.real.iter().enumerate() {
            let sum = s.column_sum();
            x.set_column(j, &(&sum / sum.norm()));
        }
        for (k, s) in self.pairs.iter().enumerate() {
            let sum = s.column_sum();
            let sum = &sum / Complex64::new(sum.norm(), 0.0);
            let col = self.nb_real() + 2 * k;
            x.set_column(col, &sum.map(|v| v.re));
            x.set_column(col + 1, &sum.map(|v| v.im));
        }
        x
    }
}

/// Orthonormal basis of the complement of range(p), p being n × (n − m), from its full QR. The
/// rank decision reads R's diagonal: σ_min(p) ≤ min |r_ii|, so a negligible r_ii proves a rank
/// defect; a defect the unpivoted QR misses still shows later as a singular X, which the design
/// then traces by the PBH test.
fn kernel<T: Scalar>(mut p: DMatrix<T>, pole: Complex64) -> Result<DMatrix<T>, PlaceError> {
    let (n, cols) = p.shape();
    let mut tau = Vec::with_capacity(cols);
    factor(&mut p, &mut tau);
    let diag: Vec<f64> = (0..cols).map(|i| p[(i, i)].modulus()).collect();
    let tol = diag.iter().copied().fold(0.0, f64::max) * n as f64 * f64::EPSILON;
    if diag.iter().any(|&d| d <= tol) {
        return Err(PlaceError::Uncontrollable(pole));
    }
    let mut s = DMatrix::zeros(n, n - cols);
    q_columns(&p, &tau, cols, &mut s);
    Ok(s)
}
