//! The eigenvector freedom of eq. (21): B = [U0 U1][Z; 0] (eq. 23), and for each pole λ_j the
//! space S_j = null(U1ᵀ(A − λ_j I)) in which its eigenvector x_j must lie.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::dense::lanes::max_abs;
use crate::dense::lu;
use crate::dense::singular::singular_values_in_place;
use crate::dense::{Source, SPECIALISED_INPUTS, SPECIALISED_STATES};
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
    /// The B of the factors held: the on-line redesign's B is the same every time, so its
    /// factors are kept.
    source: Source,
    /// The rows of B that are exactly zero. When there are n − m of them, U1 spans exactly
    /// their unit vectors (the augmented system's B_e = [0; 0; I], eq. 16), so U1ᵀ(A − λI) and
    /// those rows of A − λI have the same null space.
    pub zero_rows: Vec<usize>,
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
            source: Source::with_size(n, m),
            zero_rows: Vec::with_capacity(n),
        }
    }

    /// Factors B (n × m, as sized) and requires full column rank (numpy's `matrix_rank` rule).
    pub fn factor(&mut self, b: &DMatrix<f64>) -> Result<(), PlaceError> {
        if self.source.is(b) {
            return Ok(());
        }
        self.source.forget();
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
        self.zero_rows.clear();
        self.zero_rows
            .extend((0..n).filter(|&r| b.row(r).iter().all(|&v| v == 0.0)));
        self.source.set(b);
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

/// Which orthonormal bases of the spaces S_j a design needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Bases {
    /// scipy's: the initial X is built from them, so that a cold design reproduces scipy's
    /// gain.
    Scipy,
    /// Any: a warm design only projects its X onto the spaces, and the updates depend on the
    /// spaces, not on their bases, so the cheapest exact construction serves ([`Structure`]).
    Any,
}

/// The shape of the PIF system (eq. 15–16) in the spaces' equations, when present. With Z the
/// rows of B that are zero and |Z| = n − m, S_j = null((A − λ_j I)[Z, :]). States e ∈ Z that
/// no row of Z reads (A[Z, e] = 0: the integrals e_I) then enter only their own row, as −λ x_e:
/// x_e = A[e, F] x_F / λ, F the other states, once x_F is in the null space of
/// (A − λI)[R, F], R = Z ∖ E. For the paper's system that is a 5 × 7 problem per pole instead
/// of 7 × 9, and no product with U1.
struct Structure {
    /// E, R and F, in ascending order, and F ∖ R (m states, the inputs' own).
    eliminated: Vec<usize>,
    rows: Vec<usize>,
    free: Vec<usize>,
    inputs: Vec<usize>,
    /// max |A[E, F]|: against it a pole is too small to divide by ([`Self::serves`]).
    coupling: f64,
    /// A[R, R] and A[R, F ∖ R] (column-major, |R| × |R| and |R| × m), gathered once per
    /// design for all the poles, and the Frobenius norm of A[R, F ∖ R].
    square: Vec<f64>,
    block: Vec<f64>,
    block_norm: f64,
    /// Rows E of A, one after the other (|E| × n): A[e, E] = 0 (an eliminated state reads no
    /// eliminated state, being a row of Z), so row e is A[e, F] padded with zeros.
    lift: Vec<f64>,
}

impl Structure {
    fn with_size(n: usize) -> Self {
        Structure {
            eliminated: Vec::with_capacity(n),
            rows: Vec::with_capacity(n),
            free: Vec::with_capacity(n),
            inputs: Vec::with_capacity(n),
            coupling: 0.0,
            square: Vec::with_capacity(n * n),
            block: Vec::with_capacity(n * n),
            block_norm: 0.0,
            lift: Vec::with_capacity(n * n),
        }
    }

    /// Reads E, R, F off `a` and B's zero rows; false when B has not n − m of them.
    fn find(&mut self, a: &DMatrix<f64>, zero_rows: &[usize], m: usize) -> bool {
        let n = a.nrows();
        if zero_rows.len() != n - m {
            return false;
        }
        let unread = |c: usize| zero_rows.iter().all(|&r| a[(r, c)] == 0.0);
        self.eliminated.clear();
        self.eliminated
            .extend(zero_rows.iter().copied().filter(|&c| unread(c)));
        let eliminated = &self.eliminated;
        self.rows.clear();
        self.rows.extend(
            zero_rows
                .iter()
                .copied()
                .filter(|r| !eliminated.contains(r)),
        );
        self.free.clear();
        self.free.extend((0..n).filter(|c| !eliminated.contains(c)));
        let rows = &self.rows;
        self.inputs.clear();
        self.inputs
            .extend(self.free.iter().copied().filter(|f| !rows.contains(f)));
        // By columns, with plain loops (a flat_map does not extend a Vec in one piece).
        let gather = |out: &mut Vec<f64>, cols: &[usize]| {
            out.clear();
            for &c in cols {
                let column = &a.as_slice()[c * n..(c + 1) * n];
                out.extend(rows.iter().map(|&r| column[r]));
            }
        };
        gather(&mut self.square, rows);
        gather(&mut self.block, &self.inputs);
        self.block_norm = self.block.iter().map(|v| v * v).sum::<f64>().sqrt();
        self.lift.clear();
        for &e in eliminated {
            self.lift.extend(a.row(e).iter());
        }
        // max |A[E, F]|: the rows' E entries are zero.
        self.coupling = max_abs(&self.lift);
        true
    }

    /// Whether a pole of modulus `modulus` can be divided by: a pole near 0 against A[E, F]
    /// takes the general construction, whose rank decision sees the whole matrix.
    fn serves(&self, modulus: f64) -> bool {
        self.eliminated.is_empty()
            || (modulus > 0.0 && modulus > f64::EPSILON.sqrt() * self.coupling)
    }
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
    structure: Structure,
    scratch: ReducedScratch<f64>,
    scratch_c: ReducedScratch<Complex64>,
}

/// [`reduced_space`]'s buffers for one scalar type, sized for any structure of n states and m
/// inputs: a design allocates nothing.
struct ReducedScratch<T> {
    /// A[R, R] − λI, factored, and its pivots.
    square: Vec<T>,
    pivots: Vec<usize>,
    /// The reduced matrix (A − λI)[R, F]ᴴ of the QR construction.
    reduced: Vec<T>,
    /// The null space on F (QR), or Y = (A[R, R] − λI)⁻¹ A[R, F ∖ R] (elimination).
    null: Vec<T>,
    tau: Vec<T>,
}

impl<T: Scalar> ReducedScratch<T> {
    fn with_size(n: usize, m: usize) -> Self {
        ReducedScratch {
            square: Vec::with_capacity(n * n),
            pivots: Vec::with_capacity(n),
            reduced: Vec::with_capacity(n * n),
            null: Vec::with_capacity(n * m),
            tau: Vec::with_capacity(n),
        }
    }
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
            structure: Structure::with_size(n),
            scratch: ReducedScratch::with_size(n, m),
            scratch_c: ReducedScratch::with_size(n, m),
        }
    }

    /// The spaces S_j, with `bases` as the design needs them. scipy's: the trailing m columns
    /// of the full QR of (A − λ_j I)ᵀ U1, with λ_j the Im < 0 member for a pair; since
    /// (A − λ̄ I)ᵀ = (A − λ I)ᴴ, that is the space of λ = a + ib. A rank defect of that matrix
    /// means λ_j is an uncontrollable mode (PBH test).
    pub fn compute(
        &mut self,
        a: &DMatrix<f64>,
        basis: &InputBasis,
        poles: &OrderedPoles,
        bases: Bases,
    ) -> Result<(), PlaceError> {
        // Sized for n real poles or n/2 pairs, and `poles` holds n.
        debug_assert!(poles.real.len() <= self.real.len() && poles.upper.len() <= self.pairs.len());
        self.nb_real = poles.real.len();
        self.nb_pairs = poles.upper.len();
        let m = basis.u0.ncols();
        let reduce = bases == Bases::Any && self.structure.find(a, &basis.zero_rows, m);
        let structure = &self.structure;
        let reduced = |modulus: f64| reduce && structure.serves(modulus);
        let general = poles.real.iter().any(|p| !reduced(p.abs()))
            || poles.upper.iter().any(|p| !reduced(p.norm()));
        if general {
            // (A − λI)ᵀ U1 = AᵀU1 − λ U1: one product for all the poles that need it.
            a.tr_mul_to(&basis.u1, &mut self.at_u1);
        }
        for (s, &p) in self.real.iter_mut().zip(&poles.real) {
            let pole = Complex64::new(p, 0.0);
            if reduced(p.abs()) {
                reduced_space(structure, a, p, &mut self.scratch, s, pole)?;
                continue;
            }
            self.shifted
                .zip_zip_apply(&self.at_u1, &basis.u1, |d, au, u| *d = au - u * p);
            kernel(&mut self.shifted, &mut self.tau, s, pole)?;
        }
        for (s, &p) in self.pairs.iter_mut().zip(&poles.upper) {
            if reduced(p.norm()) {
                reduced_space(structure, a, p, &mut self.scratch_c, s, p)?;
                continue;
            }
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
    let shape = p.shape();
    let (data, out) = (p.as_mut_slice(), out.as_mut_slice());
    match shape {
        (N, COLS) => kernel_sized(data, N, COLS, tau, out, pole),
        (n, cols) => kernel_sized(data, n, cols, tau, out, pole),
    }
}

#[inline(always)]
fn kernel_sized<T: Scalar>(
    data: &mut [T],
    n: usize,
    cols: usize,
    tau: &mut Vec<T>,
    out: &mut [T],
    pole: Complex64,
) -> Result<(), PlaceError> {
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

/// S = null(U1ᵀ(A − λI)) by [`Structure`]: x_F in the null space of (A − λI)[R, F], lifted by
/// x_E = A[E, F] x_F / λ and orthonormalised. That null space is, by elimination,
/// x_R = −(A[R, R] − λI)⁻¹ A[R, F ∖ R] x_{F∖R}: one |R| × |R| LU with m right-hand sides, where
/// the QR costs several times more. Elimination loses accuracy as A[R, R] − λI nears
/// singularity (λ near an eigenvalue of the plant's own A), by about
/// ρ = ‖A[R, R] − λI‖ ‖Y‖ / ‖A[R, F ∖ R]‖ (≥ 1, ≤ its condition number); beyond
/// [`ELIMINATION_LIMIT`] the null space comes from the full QR of (A − λI)[R, F]ᴴ, with the
/// rank decision of [`kernel`] (for λ ≠ 0 that matrix has the whole matrix's rank).
fn reduced_space<T: Scalar>(
    structure: &Structure,
    a: &DMatrix<f64>,
    lambda: T,
    scratch: &mut ReducedScratch<T>,
    out: &mut DMatrix<T>,
    pole: Complex64,
) -> Result<(), PlaceError> {
    // The controller's system: 5 × 5 eliminations (or 7 × 5 QRs) lifted to 9 × 2, compiled
    // twice as `kernel`.
    const N: usize = SPECIALISED_STATES;
    const M: usize = SPECIALISED_INPUTS;
    let sizes = (
        a.nrows(),
        structure.free.len(),
        structure.rows.len(),
        out.ncols(),
    );
    let args = (structure, a, lambda, scratch, out, pole);
    match sizes {
        (N, 7, 5, M) => reduced_space_sized(args, N, 7, 5, M),
        (n, nf, nr, m) => reduced_space_sized(args, n, nf, nr, m),
    }
}

/// Largest accepted loss factor ρ of the elimination in [`reduced_space`]: three digits of the
/// QR's accuracy.
const ELIMINATION_LIMIT: f64 = 1e3;

type ReducedArgs<'a, T> = (
    &'a Structure,
    &'a DMatrix<f64>,
    T,
    &'a mut ReducedScratch<T>,
    &'a mut DMatrix<T>,
    Complex64,
);

#[inline(always)]
fn reduced_space_sized<T: Scalar>(
    (structure, a, lambda, scratch, out, pole): ReducedArgs<'_, T>,
    n: usize,
    nf: usize,
    nr: usize,
    m: usize,
) -> Result<(), PlaceError> {
    let Structure {
        eliminated,
        rows,
        free,
        inputs,
        square: a_square,
        block,
        block_norm,
        lift,
        ..
    } = structure;
    let ReducedScratch {
        square,
        pivots,
        reduced,
        null,
        tau,
    } = scratch;
    // Within capacity: no allocation below.
    square.clear();
    square.extend(a_square[..nr * nr].iter().map(|&v| T::from_real(v)));
    for k in 0..nr {
        square[k * nr + k] -= lambda;
    }
    null.clear();
    null.extend(block[..nr * m].iter().map(|&v| T::from_real(v)));
    let norm = |v: &[T]| v.iter().map(|e| e.modulus_squared()).sum::<f64>().sqrt();
    let square_norm = norm(&square[..nr * nr]);
    pivots.clear();
    pivots.resize(nr, 0);
    lu::factor_sized(square, nr, pivots);
    let eliminated_ok = (0..nr).all(|k| square[k * nr + k] != T::zero()) && {
        lu::solve_sized(square, nr, pivots, null);
        // NaN fails this test too.
        square_norm * norm(&null[..nr * m]) <= ELIMINATION_LIMIT * block_norm
    };
    let out = &mut out.as_mut_slice()[..n * m];
    out.fill(T::zero());
    if eliminated_ok {
        // x_R = −Y, x_{F∖R} = I (R may be empty: every row of Z an integral's).
        for (c, o_c) in out.chunks_exact_mut(n).enumerate() {
            let y_c = &null[c * nr..(c + 1) * nr];
            for (&r, &y) in rows[..nr].iter().zip(y_c) {
                o_c[r] = -y;
            }
            o_c[inputs[c]] = T::one();
        }
    } else {
        // Column ri: the conjugate of row rows[ri] of A − λI, on F.
        let a = a.as_slice();
        reduced.clear();
        for &r in &rows[..nr] {
            reduced.extend(free[..nf].iter().map(|&f| {
                let shift = if r == f { lambda } else { T::zero() };
                (T::from_real(a[f * n + r]) - shift).conjugate()
            }));
        }
        null.clear();
        null.resize(nf * m, T::zero());
        kernel_sized(reduced, nf, nr, tau, null, pole)?;
        for (n_c, o_c) in null.chunks_exact(nf).zip(out.chunks_exact_mut(n)) {
            for (&f, &v) in free[..nf].iter().zip(n_c) {
                o_c[f] = v;
            }
        }
    }
    for o_c in out.chunks_exact_mut(n) {
        for (k, row) in lift.chunks_exact(n).enumerate() {
            let read = row
                .iter()
                .zip(&*o_c)
                .fold(T::zero(), |acc, (&a_ef, &x)| acc + x.scale(a_ef));
            o_c[eliminated[k]] = read / lambda;
        }
    }
    orthonormalise(out, n);
    Ok(())
}

/// Gram–Schmidt with one reorthogonalisation ("twice is enough": orthogonal to working
/// precision) on the columns (n each) of `cols`, in place. The lifted bases of
/// [`reduced_space`] hold an orthonormal x_F part (or the identity on F ∖ R), so their
/// singular values are ≥ 1: no column comes near zero, and a QR would only cost more.
#[inline(always)]
fn orthonormalise<T: Scalar>(cols: &mut [T], n: usize) {
    for c in 0..cols.len() / n {
        let (done, rest) = cols.split_at_mut(c * n);
        let col = &mut rest[..n];
        for _ in 0..2 {
            for q in done.chunks_exact(n) {
                let along = q
                    .iter()
                    .zip(&*col)
                    .fold(T::zero(), |acc, (&qk, &x)| acc + qk.conjugate() * x);
                for (x, &qk) in col.iter_mut().zip(q) {
                    *x -= qk * along;
                }
            }
        }
        let norm = col.iter().map(|e| e.modulus_squared()).sum::<f64>().sqrt();
        let inv = 1.0 / norm;
        col.iter_mut().for_each(|e| *e = e.scale(inv));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A PIF system of eq. (15–16) with random plant data: x (5), e_I (2), u (2);
    /// ẋ = A x + B u, ė_I = H x, u̇ = v, so B_e = [0; 0; I].
    fn pif(rng: &mut ChaCha8Rng) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut a = DMatrix::zeros(9, 9);
        let mut entry = || rng.random_range(-2.0..2.0);
        for r in 0..5 {
            for c in (0..5).chain(7..9) {
                a[(r, c)] = entry();
            }
        }
        for r in 5..7 {
            for c in 0..5 {
                a[(r, c)] = entry();
            }
        }
        let mut b = DMatrix::zeros(9, 2);
        b[(7, 0)] = 1.0;
        b[(8, 1)] = 57.3;
        (a, b)
    }

    /// ẋ₀ = rate · x₀ + (what it reads from states `columns..`).
    fn decouple_state_0(a: &mut DMatrix<f64>, columns: usize, rate: f64) {
        a.view_mut((0, 0), (1, columns)).fill(0.0);
        a[(0, 0)] = rate;
    }

    fn spaces(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        poles: &[Complex64],
        bases: Bases,
    ) -> Result<PoleSpaces, PlaceError> {
        let (n, m) = b.shape();
        let mut ordered = OrderedPoles::with_capacity(n);
        ordered.order(poles, n)?;
        let mut basis = InputBasis::with_size(n, m);
        basis.factor(b)?;
        let mut s = PoleSpaces::with_size(n, m);
        s.compute(a, &basis, &ordered, bases)?;
        Ok(s)
    }

    /// The spaces with any bases, then with scipy's.
    fn both_bases(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        poles: &[Complex64],
    ) -> (PoleSpaces, PoleSpaces) {
        let any = spaces(a, b, poles, Bases::Any).unwrap();
        (any, spaces(a, b, poles, Bases::Scipy).unwrap())
    }

    fn re(p: f64) -> Complex64 {
        Complex64::new(p, 0.0)
    }

    /// The projector S Sᴴ, which is all a warm design reads of a space.
    fn projector<T: Scalar>(s: &DMatrix<T>) -> DMatrix<T> {
        s * s.adjoint()
    }

    fn assert_same_spaces(any: &PoleSpaces, scipy: &PoleSpaces, m: usize) {
        let close = |d: f64| d < 1e-12;
        for (s, t) in any.real().iter().zip(scipy.real()) {
            assert!(close((s.tr_mul(s) - DMatrix::identity(m, m)).norm()));
            assert!(close((projector(s) - projector(t)).norm()));
        }
        for (s, t) in any.pairs().iter().zip(scipy.pairs()) {
            assert!(close((s.adjoint() * s - DMatrix::identity(m, m)).norm()));
            assert!(close((projector(s) - projector(t)).norm()));
        }
    }

    /// The structured construction spans scipy's spaces on PIF systems, for real poles, pairs
    /// and a pole at 0 (which it leaves to the general construction).
    #[test]
    fn structured_spaces_are_scipys_spaces() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        for trial in 0..40 {
            let (a, b) = pif(&mut rng);
            let mut poles: Vec<Complex64> = (1..=5).map(|k| re(-0.7 * k as f64)).collect();
            poles.extend([Complex64::new(-2.0, 1.0), Complex64::new(-2.0, -1.0)]);
            poles.extend(if trial % 2 == 0 {
                [re(-9.0), re(0.0)]
            } else {
                [Complex64::new(-1.0, 3.0), Complex64::new(-1.0, -3.0)]
            });
            let (any, scipy) = both_bases(&a, &b, &poles);
            assert_same_spaces(&any, &scipy, 2);
        }
    }

    /// A pole at an eigenvalue of the plant's own A (here −3.3, state 0 reading only itself
    /// among the states) makes A[R, R] − λI singular: the elimination gives way to the QR, and
    /// the spaces are still scipy's.
    #[test]
    fn a_pole_at_a_plant_eigenvalue_takes_the_qr() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let (mut a, b) = pif(&mut rng);
        decouple_state_0(&mut a, 5, -3.3);
        let mut poles: Vec<Complex64> = [-3.3, -1.0, -2.0, -4.0, -5.0, -6.0, -7.0].map(re).to_vec();
        poles.extend([Complex64::new(-2.0, 1.0), Complex64::new(-2.0, -1.0)]);
        let (any, scipy) = both_bases(&a, &b, &poles);
        assert_same_spaces(&any, &scipy, 2);
    }

    /// The reduction is exact: the structure found on the PIF system, and with B not of that
    /// form none, so both constructions are the same bits.
    #[test]
    fn the_structure_is_found_only_where_it_is() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (a, b) = pif(&mut rng);
        let mut s = Structure::with_size(9);
        assert!(s.find(&a, &[0, 1, 2, 3, 4, 5, 6], 2));
        assert_eq!(s.eliminated, [5, 6]);
        assert_eq!(s.rows, [0, 1, 2, 3, 4]);
        assert_eq!(s.free, [0, 1, 2, 3, 4, 7, 8]);
        assert_eq!(s.inputs, [7, 8]);
        assert!(!s.find(&a, &[0, 1, 2, 3, 4, 5], 2));
        let mut mixed = b.clone();
        mixed[(0, 0)] = 0.5;
        let poles: Vec<Complex64> = (1..=9).map(|k| re(-(k as f64))).collect();
        let (any, scipy) = both_bases(&a, &mixed, &poles);
        for (s, t) in any.real().iter().zip(scipy.real()) {
            assert!(s
                .iter()
                .zip(t.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }

    /// An uncontrollable mode of the plant is an uncontrollable pole of the reduced problem
    /// too: decouple state 0 (ẋ₀ = −3 x₀) and ask for −3.
    #[test]
    fn structured_spaces_report_an_uncontrollable_pole() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let (mut a, b) = pif(&mut rng);
        decouple_state_0(&mut a, 9, -3.0);
        let poles: Vec<Complex64> = (1..=9).map(|k| re(-(k as f64))).collect();
        for bases in [Bases::Any, Bases::Scipy] {
            assert!(matches!(
                spaces(&a, &b, &poles, bases),
                Err(PlaceError::Uncontrollable(p)) if p == re(-3.0)
            ));
        }
    }
}
