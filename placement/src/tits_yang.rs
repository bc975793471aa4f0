//! The eigenvector iteration of the robust design: Kautsky–Nichols–Van Dooren with the
//! Tits–Yang rank-2 update (scipy's `place_poles(method='YT')`). Each update rotates a pair of
//! columns of X inside their spaces S_i, S_j towards the orthogonal complement of the other
//! columns, which increases |det X| of the column-normalised X and so lowers κ₂(X) (eq. 25).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::dense::lanes::{
    add_scaled, dot, dot2, max_abs, mix, product, replace_scaled, subtract_two_scaled,
};
use crate::dense::{copy_matrix, hermitian, lu, Source, SPECIALISED_INPUTS, SPECIALISED_STATES};
use crate::gain::{GainInputs, GainWatch};
use crate::householder::{factor, q_columns};
use crate::pole_spaces::PoleSpaces;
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

/// The sizes of a sweep, n states and m inputs: compile-time constants for the size the
/// controller uses, so that the short loops over a column unroll and lose their bounds checks,
/// or run-time values for any other size. One source, two compilations.
pub(crate) trait Dim: Copy {
    fn n(self) -> usize;
    fn m(self) -> usize;
}

#[derive(Clone, Copy)]
pub(crate) struct Fixed<const N: usize, const M: usize>;

impl<const N: usize, const M: usize> Dim for Fixed<N, M> {
    #[inline(always)]
    fn n(self) -> usize {
        N
    }
    #[inline(always)]
    fn m(self) -> usize {
        M
    }
}

#[derive(Clone, Copy)]
pub(crate) struct Runtime(pub usize, pub usize);

impl Dim for Runtime {
    #[inline(always)]
    fn n(self) -> usize {
        self.0
    }
    #[inline(always)]
    fn m(self) -> usize {
        self.1
    }
}

/// How the iteration ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Outcome {
    pub sweeps: usize,
    pub converged: bool,
}

impl Sweeper {
    /// Runs sweeps on `x` (columns in the order of `spaces`) until the relative change of |det X|
    /// over a sweep is below `opts.rtol` while |det X| exceeds √ε (the test of Tits–Yang p. 21,
    /// as scipy applies it), the sweeps still to come would move the gain of eq. (22) on
    /// `inputs` by less than `opts.gain_rtol` ([`GainWatch::still_to_come`]), or
    /// `opts.maxiter` sweeps are done.
    pub fn iterate(
        &mut self,
        spaces: &PoleSpaces,
        x: &mut DMatrix<f64>,
        opts: &RobustOptions,
        inputs: GainInputs<'_>,
    ) -> Result<Outcome, PlaceError> {
        const N: usize = SPECIALISED_STATES;
        const M: usize = SPECIALISED_INPUTS;
        match (x.nrows(), self.small.nrows()) {
            (N, M) => self.sweeps(Fixed::<N, M>, spaces, x, opts, inputs),
            (n, m) => self.sweeps(Runtime(n, m), spaces, x, opts, inputs),
        }
    }

    /// The LU of X (factors and row pivots) at the end of the last [`Self::iterate`], which
    /// ends with one for its stopping test: the gain's solve can use it.
    pub fn lu_of_x(&self) -> lu::Factored<'_> {
        (&self.lu, &self.pivots)
    }

    fn sweeps<D: Dim>(
        &mut self,
        d: D,
        spaces: &PoleSpaces,
        x: &mut DMatrix<f64>,
        opts: &RobustOptions,
        inputs: GainInputs<'_>,
    ) -> Result<Outcome, PlaceError> {
        let floor = f64::EPSILON.sqrt();
        // The estimate needs the changes of three sweeps, so four sweeps, and a stop after the
        // last sweep saves nothing: a warm design (one sweep) never pays for the watch.
        let watching = opts.gain_rtol > 0.0 && opts.maxiter > 4;
        if watching {
            self.watch.start(inputs);
        }
        let shape = (spaces.nb_real(), spaces.n);
        if self.order_shape != Some(shape) {
            sweep_order(shape.0, shape.1, &mut self.order);
            self.order_shape = Some(shape);
        }
        self.split_pairs(spaces);
        let mut det_before = self.factor(x);
        self.invert();
        for sweep in 1..=opts.maxiter {
            let last = sweep == opts.maxiter;
            for at in 0..self.order.len() {
                let (i, j) = self.order[at];
                if i == j {
                    self.knv0_update(d, &spaces.real()[i], x, i);
                } else if i < spaces.nb_real() {
                    self.real_update(d, &spaces.real()[i], &spaces.real()[j], x, i, j)?;
                } else {
                    self.pair_update(d, x, (i - spaces.nb_real()) / 2, i, j)?;
                }
                // The last sweep ends with an LU of X (for the gain), not with X⁻ᵀ.
                if !(last && at + 1 == self.order.len()) {
                    self.track(d, i, j);
                }
            }
            if !x.as_slice().iter().all(|v| v.is_finite()) {
                return Err(PlaceError::Numerical(
                    "eigenvector iteration diverged".into(),
                ));
            }
            // Between sweeps the tracked X⁻ᵀ goes on, with |det X| by the determinant lemma,
            // as long as it stays an inverse of X to a few hundred roundings: an LU of X and
            // X⁻ᵀ afresh only when it does not (together a fifth of a sweep).
            let tracked = self.inverse_ok && !last && self.inverse_drift(d, x) <= INVERSE_DRIFT;
            let det = if tracked {
                self.tracked_det
            } else {
                self.factor(x)
            };
            let det_after = det.max(floor);
            let change = ((det_after - det_before) / det_after).abs();
            if change < opts.rtol && det_after > floor {
                // The gain's LU of this X (a bit compare when it has just been made).
                self.factor(x);
                return Ok(Outcome {
                    sweeps: sweep,
                    converged: true,
                });
            }
            if !last && !tracked {
                self.invert();
            }
            // The gain through the X⁻ᵀ just kept or made: no LU, 6 % of a sweep.
            if watching && !last {
                if !self.inverse_ok {
                    self.watch.forget();
                } else if self
                    .watch
                    .still_to_come(x, &self.inverse_t, inputs)
                    .is_some_and(|c| c < opts.gain_rtol)
                {
                    self.factor(x);
                    return Ok(Outcome {
                        sweeps: sweep,
                        converged: true,
                    });
                }
            }
            det_before = det;
        }
        Ok(Outcome {
            sweeps: opts.maxiter,
            converged: false,
        })
    }

    /// How far the tracked T = X⁻ᵀ is from an inverse of X, as the update reads it: the largest
    /// |x_lᵀ t_k − δ_lk| / ‖t_k‖ (the sine of the angle by which t_k misses the complement of
    /// the other columns, X's columns being unit vectors). A fresh inverse is at about n ε.
    fn inverse_drift(&self, d: impl Dim, x: &DMatrix<f64>) -> f64 {
        let n = d.n();
        let columns = x.as_slice().chunks_exact(n);
        let t = self.inverse_t.as_slice().chunks_exact(n);
        let mut drift = 0.0_f64;
        for (k, tk) in t.enumerate() {
            let worst = columns
                .clone()
                .enumerate()
                .map(|(l, xl)| (dot(xl, tk) - if l == k { 1.0 } else { 0.0 }).abs())
                .fold(0.0, f64::max);
            // NaN is no drift to trust: infinite.
            let off = worst / dot(tk, tk).sqrt();
            drift = drift.max(if off.is_nan() { f64::INFINITY } else { off });
        }
        drift
    }

    /// |det X| from an LU of X, kept for [`Self::invert`]. The LU held is reused when X is
    /// bit for bit the matrix it factors: a warm design starts from the X whose LU ended the
    /// design before.
    fn factor(&mut self, x: &DMatrix<f64>) -> f64 {
        if !self.lu_source.is(x) {
            copy_matrix(&mut self.lu, x);
            lu::factor(&mut self.lu, &mut self.pivots);
            self.lu_source.set(x);
        }
        self.tracked_det = lu::determinant(&self.lu, &self.pivots).abs();
        self.tracked_det
    }

    /// X⁻ᵀ afresh from the LU of [`Self::factor`] (rounding errors of the tracked inverse are
    /// dropped at every sweep). The inverse is marked unusable when the LU's pivots spread over
    /// more than [`INVERSE_PIVOT_RATIO`] (or X is singular, as repeated poles start).
    fn invert(&mut self) {
        let n = self.lu.nrows();
        let pivots = (0..n).map(|k| self.lu[(k, k)].abs());
        let (lo, hi) = pivots.fold((f64::INFINITY, 0.0_f64), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        });
        self.inverse_ok = lo > hi * INVERSE_PIVOT_RATIO
            && lu::inverse_transposed(&self.lu, &self.pivots, &mut self.inverse_t);
    }

    /// Keeps T = X⁻ᵀ for the columns i, j just changed by Δ (`self.delta`, as the update
    /// left it): with E = [e_i e_j], X' = X + Δ Eᵀ and by Sherman–Morrison–Woodbury
    /// X'⁻¹ = X⁻¹ − P C⁻¹ Eᵀ X⁻¹ with P = X⁻¹ Δ and C = I + Eᵀ P, i.e.
    /// T' = T − [t_i t_j] C⁻ᵀ Pᵀ: about 4n² flops instead of a QR of X without the two columns
    /// at each update. A nearly singular C (X' nearly singular) drops the inverse until the next
    /// sweep. Not called after the last sweep's last update, which the LU of X follows. (Leaving
    /// out the columns that no later update reads would save a tenth more, but the branches
    /// cost more than that.)
    fn track(&mut self, d: impl Dim, i: usize, j: usize) {
        if !self.inverse_ok {
            return;
        }
        let n = d.n();
        let cols: &[usize] = if i == j { &[i] } else { &[i, j] };
        let r = cols.len();
        let delta = self.delta.as_slice();
        if delta[..r * n].iter().all(|&d| d == 0.0) {
            return;
        }
        // P[k, c] = t_k · Δ_c (P = X⁻¹ Δ = Tᵀ Δ).
        let t = self.inverse_t.as_slice();
        let p = self.p.as_mut_slice();
        if r == 1 {
            for (pk, tk) in p[..n].iter_mut().zip(t.chunks_exact(n)) {
                *pk = dot(tk, &delta[..n]);
            }
        } else {
            let (d0, d1) = delta[..2 * n].split_at(n);
            let (p0, p1) = p.split_at_mut(n);
            for ((pk0, pk1), tk) in p0.iter_mut().zip(&mut p1[..n]).zip(t.chunks_exact(n)) {
                [*pk0, *pk1] = dot2(tk, d0, d1);
            }
        }
        // C = I + Eᵀ P (r × r) and C⁻ᵀ, written out for r ≤ 2.
        let c = |a: usize, b: usize| p[b * n + cols[a]] + if a == b { 1.0 } else { 0.0 };
        let (c_inv_t, det) = if r == 1 {
            let d = c(0, 0);
            ([[1.0 / d, 0.0], [0.0, 0.0]], d)
        } else {
            let d = c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0);
            (
                [[c(1, 1) / d, -c(1, 0) / d], [-c(0, 1) / d, c(0, 0) / d]],
                d,
            )
        };
        let largest = (0..r).map(|a| c(a, a).abs()).fold(1.0, f64::max);
        let scale = if r == 2 { largest * largest } else { largest };
        // NaN fails this test too.
        let usable = det.abs() > scale * INVERSE_PIVOT_RATIO;
        if !usable {
            self.inverse_ok = false;
            return;
        }
        // det X' = det X · det C (the matrix determinant lemma).
        self.tracked_det *= det.abs();
        // t_i, t_j before the update (they change with it); t_j = 0 when r = 1.
        let ti = &mut self.t_cols.as_mut_slice()[..2 * n];
        ti[n..].fill(0.0);
        for (a, &col) in cols.iter().enumerate() {
            ti[a * n..(a + 1) * n].copy_from_slice(&t[col * n..(col + 1) * n]);
        }
        // W = P C⁻¹ (rows k: the weights of t_i, t_j in column k of the update), P's second
        // column 0 when r = 1. Both of length n, so that with n a constant the loops below have
        // a known length.
        let (w0, w1) = p[..2 * n].split_at_mut(n);
        if r == 1 {
            w1.fill(0.0);
        }
        mix(w0, w1, c_inv_t);
        let (t0, t1) = ti.split_at(n);
        let columns = self.inverse_t.as_mut_slice().chunks_exact_mut(n);
        for ((col, &w0k), &w1k) in columns.zip(&*w0).zip(&*w1) {
            subtract_two_scaled(col, t0, &t1[..n], w0k, w1k);
        }
    }
}

/// Smallest accepted ratio of the smallest to the largest pivot (or of det C to its scale)
/// for the tracked X⁻¹; below it the plane of an update comes from a QR of X without the two
/// columns, as scipy computes it.
const INVERSE_PIVOT_RATIO: f64 = 1e-10;

/// Largest drift ([`Sweeper::inverse_drift`]) of the tracked X⁻ᵀ carried into the next sweep:
/// about a thousand times a fresh inverse's, and far below the 1e-8 to which the cold gain
/// reproduces scipy's.
const INVERSE_DRIFT: f64 = 1e-12;

/// Largest sin² of the angle between two rows of X⁻¹ at which the plane they span is taken
/// from the QR instead: the Gram determinant's relative rounding is about ε / sin².
const PARALLEL_ROWS: f64 = 1e-8;

/// The column pairs (0-based) of one sweep, in the order of Tits & Yang (IEEE TAC 1996, p. 1442)
/// as scipy builds it: real poles paired so that few sweeps touch every pair, the complex pairs
/// revisited between the real stages; (0, 0) is a single-column KNV update, used when there is
/// exactly one real pole.
pub(crate) fn sweep_order(nb_real: usize, n: usize, order: &mut Vec<(usize, usize)>) {
    let hnb = nb_real / 2;
    let odd = nb_real % 2;
    let lone_real = nb_real == 1;
    // 1-based as in the paper; shifted at the end.
    order.clear();
    if nb_real > 0 {
        order.push((nb_real, 1));
    }
    let complex = |order: &mut Vec<(usize, usize)>| {
        order.extend((nb_real + 1..=n).step_by(2).map(|c| (c, c + 1)));
    };
    let complex_stage = |order: &mut Vec<(usize, usize)>| {
        if lone_real {
            order.push((1, 1));
        }
        complex(order);
    };
    // Step 1.
    order.extend((1..hnb + odd).map(|p| (2 * p, 2 * p + 1)));
    complex(order);
    order.extend((1..=hnb).map(|p| (2 * p - 1, 2 * p)));
    complex_stage(order);
    // Step 2.
    for j in 2..hnb + odd {
        order.extend((1..=hnb).map(|i| (i, i + j)));
    }
    complex_stage(order);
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
    complex_stage(order);
    // Step 3.
    order.extend((1..=hnb).map(|i| (i, i + hnb)));
    complex_stage(order);
    for pair in order.iter_mut() {
        *pair = (pair.0 - 1, pair.1 - 1);
    }
}

/// The sweeps' buffers, reused by every update and from design to design: a sweep allocates
/// nothing.
pub(crate) struct Sweeper {
    order: Vec<(usize, usize)>,
    /// The (real poles, states) `order` was built for: the same for every redesign.
    order_shape: Option<(usize, usize)>,
    lu: DMatrix<f64>,
    /// The X that `lu` factors.
    lu_source: Source,
    pivots: Vec<usize>,
    /// X⁻ᵀ kept through a sweep while `inverse_ok`: its columns i, j (rows of X⁻¹) span the
    /// complement of the other columns of X.
    inverse_t: DMatrix<f64>,
    inverse_ok: bool,
    /// |det X|: from the last LU of X, then multiplied by each tracked update's |det C|.
    tracked_det: f64,
    /// Columns i, j of X⁻ᵀ before an update.
    t_cols: DMatrix<f64>,
    /// The change Δ of the updated columns (written by the update), and P = X⁻¹Δ.
    delta: DMatrix<f64>,
    p: DMatrix<f64>,
    /// X without the updated column(s), factored in place: [one column dropped, two dropped].
    rest: [DMatrix<f64>; 2],
    tau: Vec<f64>,
    /// Trailing columns of the full Q of `rest`: the complement the update aims at.
    q: [DMatrix<f64>; 2],
    /// Sᵀu-type projections (m) and the m × m matrix of an update.
    proj: [DVector<f64>; 4],
    small: DMatrix<f64>,
    /// The update's target directions (2n × up to 2) and the moved pair: stacked [x_i; x_j]
    /// for a real update, [Re; Im] for a complex one.
    w: DMatrix<f64>,
    y: DVector<f64>,
    /// The pairs' S split into real and imaginary parts ([`Sweeper::split_pairs`]).
    pair_parts: Vec<f64>,
    projc: [DVector<Complex64>; 2],
    smallc: DMatrix<Complex64>,
    /// The m × m eigenproblems: MᵀM and its eigenvectors, the Hermitian one's eigenvectors,
    /// and the two leading singular pairs (μ₁ μ₂, ν₁ ν₂) of M.
    gram: DMatrix<f64>,
    vectors: DMatrix<f64>,
    vectors_c: DMatrix<Complex64>,
    mu: DMatrix<f64>,
    nu: DMatrix<f64>,
    watch: GainWatch,
}

impl Sweeper {
    pub fn with_size(n: usize, m: usize) -> Self {
        let kept = |k: usize| n.saturating_sub(k);
        Sweeper {
            order: Vec::with_capacity(4 * n * n),
            order_shape: None,
            lu: DMatrix::zeros(n, n),
            lu_source: Source::with_size(n, n),
            pivots: vec![0; n],
            inverse_t: DMatrix::zeros(n, n),
            inverse_ok: false,
            tracked_det: 0.0,
            t_cols: DMatrix::zeros(n, 2),
            delta: DMatrix::zeros(n, 2),
            p: DMatrix::zeros(n, 2),
            rest: [DMatrix::zeros(n, kept(1)), DMatrix::zeros(n, kept(2))],
            tau: Vec::with_capacity(n),
            q: [DMatrix::zeros(n, 1), DMatrix::zeros(n, 2)],
            proj: std::array::from_fn(|_| DVector::zeros(m)),
            small: DMatrix::zeros(m, m),
            w: DMatrix::zeros(2 * n, 2),
            y: DVector::zeros(2 * n),
            // At most n / 2 pairs of 2 n m parts each.
            pair_parts: Vec::with_capacity(n * n * m),
            projc: std::array::from_fn(|_| DVector::zeros(m)),
            smallc: DMatrix::zeros(m, m),
            gram: DMatrix::zeros(m, m),
            vectors: DMatrix::zeros(m, m),
            vectors_c: DMatrix::zeros(m, m),
            mu: DMatrix::zeros(m, 2),
            nu: DMatrix::zeros(m, 2),
            watch: GainWatch::with_size(n, m),
        }
    }

    /// A basis (n × |skip|) of the complement of the columns of X other than `skip`, into
    /// `self.q[|skip| − 1]`, and its area s: for two columns u, v,
    /// u vᵀ − v uᵀ = s (q₁ q₂ᵀ − q₂ q₁ᵀ) with (q₁, q₂) an orthonormal basis of the same plane and
    /// orientation. The updates use the complement only through that antisymmetric form (or,
    /// for one column, through the unit vector), so they take the basis and s as they come
    /// (all but scipy's two-direction branch of the real update, whose plane turns with the
    /// orientation: see the crate docs, "Where M1 departs from scipy"):
    /// rows `skip` of the tracked X⁻¹, which are orthogonal to every other column of X, as they
    /// stand (one column normalised), or, without a usable inverse, the trailing columns of the
    /// full QR of the other columns, as scipy takes them (s = 1).
    #[inline(always)]
    fn complement(&mut self, d: impl Dim, x: &DMatrix<f64>, skip: &[usize]) -> f64 {
        if self.inverse_ok {
            if let Some(area) = self.inverse_rows(d, skip) {
                return area;
            }
        }
        self.complement_by_qr(d, x, skip)
    }

    /// [`Self::complement`] without a usable inverse, out of line: the updates inline the
    /// common path.
    #[inline(never)]
    fn complement_by_qr(&mut self, d: impl Dim, x: &DMatrix<f64>, skip: &[usize]) -> f64 {
        let n = d.n();
        let slot = skip.len() - 1;
        let rest = &mut self.rest[slot];
        for (dst, src) in (0..n).filter(|c| !skip.contains(c)).enumerate() {
            rest.set_column(dst, &x.column(src));
        }
        factor(rest, &mut self.tau);
        q_columns(rest, &self.tau, n - skip.len(), &mut self.q[slot]);
        1.0
    }

    /// Rows `skip` of X⁻¹ (columns of X⁻ᵀ) into `self.q[|skip| − 1]`, one row normalised, and
    /// the area of two rows, √det of their Gram matrix: no orthonormalisation. None when two
    /// rows are too close to parallel (sin² of their angle ≤ [`PARALLEL_ROWS`]) for that
    /// determinant to be accurate, or a row is zero.
    #[inline(always)]
    fn inverse_rows(&mut self, d: impl Dim, skip: &[usize]) -> Option<f64> {
        let n = d.n();
        let t = self.inverse_t.as_slice();
        let q = self.q[skip.len() - 1].as_mut_slice();
        for (c, &row) in skip.iter().enumerate() {
            q[c * n..(c + 1) * n].copy_from_slice(&t[row * n..(row + 1) * n]);
        }
        let (u, v) = q.split_at_mut(n);
        let uu = dot(u, u);
        if skip.len() == 1 {
            let norm = uu.sqrt();
            if !(norm > 0.0 && norm.is_finite()) {
                return None;
            }
            u.iter_mut().for_each(|e| *e /= norm);
            return Some(1.0);
        }
        let v = &v[..n];
        let (uv, vv) = (dot(u, v), dot(v, v));
        let det = uu * vv - uv * uv;
        // NaN fails this test too.
        let apart = det > PARALLEL_ROWS * (uu * vv) && (uu * vv).is_finite();
        apart.then(|| det.sqrt())
    }

    /// KNV's single-column update: x_j ← the projection onto S_j of the complement direction.
    fn knv0_update(&mut self, d: impl Dim, s: &DMatrix<f64>, x: &mut DMatrix<f64>, j: usize) {
        let n = d.n();
        self.complement(d, x, &[j]);
        s.tr_mul_to(&self.q[0].column(0), &mut self.proj[0]);
        let mut y = self.y.rows_mut(0, n);
        y.gemv(1.0, s, &self.proj[0], 0.0);
        let delta = &mut self.delta.as_mut_slice()[..n];
        if near_zero(y.iter()) {
            delta.fill(0.0);
        } else {
            let norm = y.norm();
            y.unscale_mut(norm);
            replace_scaled(
                &mut x.as_mut_slice()[j * n..(j + 1) * n],
                &self.y.as_slice()[..n],
                1.0,
                delta,
            );
        }
    }

    /// Tits–Yang §6.1 for two real poles: the best rank-2 rotation of (x_i, x_j) inside
    /// S_i × S_j, from the leading singular pair of S_iᵀ(u vᵀ − v uᵀ)S_j.
    fn real_update(
        &mut self,
        d: impl Dim,
        s_i: &DMatrix<f64>,
        s_j: &DMatrix<f64>,
        x: &mut DMatrix<f64>,
        i: usize,
        j: usize,
    ) -> Result<(), PlaceError> {
        let n = d.n();
        let area = self.complement(d, x, &[i, j]);
        let (u, v) = self.q[1].as_slice().split_at(n);
        let [ai, bi, aj, bj] = &mut self.proj;
        project(d, s_i, u, ai);
        project(d, s_i, v, bi);
        project(d, s_j, u, aj);
        project(d, s_j, v, bj);
        // S_iᵀ(q₁q₂ᵀ − q₂q₁ᵀ)S_j = M / s with M = (S_iᵀu)(S_jᵀv)ᵀ − (S_iᵀv)(S_jᵀu)ᵀ: M has
        // the same singular vectors, and its singular values are s times larger, so the
        // eigenproblem need not wait for the square root in s.
        let m = d.m();
        for (c, col) in self.small.as_mut_slice().chunks_exact_mut(m).enumerate() {
            for (r, e) in col.iter_mut().enumerate() {
                *e = ai[r] * bj[c] - bi[r] * aj[c];
            }
        }
        let sv = self.leading_singular_pairs()?.map(|s| s / area);
        let used = if close(sv[0], sv[1]) { 2 } else { 1 };
        // w_k = [S_i μ_k; S_j ν_k] (2n), the target directions; y = Σ (w_kᵀ [x_i; x_j]) w_k.
        let w = self.w.as_mut_slice();
        for k in 0..used {
            let (top, bottom) = w[2 * n * k..2 * n * (k + 1)].split_at_mut(n);
            product(s_i.as_slice(), self.mu.column(k).as_slice(), n, top);
            product(s_j.as_slice(), self.nu.column(k).as_slice(), n, bottom);
        }
        let xs = x.as_slice();
        let (xi, xj) = (&xs[i * n..(i + 1) * n], &xs[j * n..(j + 1) * n]);
        let coef = |wk: &[f64]| dot(&wk[..n], xi) + dot(&wk[n..], xj);
        // The new pair is `source` times `scale`.
        let (source, scale) = if used == 1 {
            // y = c w₁ entry by entry, scaled to norm √2: that is ±√2 w₁/‖w₁‖, whose scale
            // comes from w₁ alone and so runs beside the product c. y is near zero (every
            // |c w_e| ≤ atol) exactly when |c| max|w_e| ≤ atol: rounding is monotonic.
            let w1 = &w[..2 * n];
            let c = coef(w1);
            let largest = max_abs(w1);
            let scale = std::f64::consts::SQRT_2 / dot(w1, w1).sqrt();
            if c.abs() * largest <= ALLCLOSE_ATOL {
                (w1, 1.0)
            } else {
                (w1, scale.copysign(c))
            }
        } else {
            let y = &mut self.y.as_mut_slice()[..2 * n];
            y.fill(0.0);
            for wk in w.chunks_exact(2 * n).take(used) {
                let c = coef(wk);
                for (e, &v) in y.iter_mut().zip(wk) {
                    *e += c * v;
                }
            }
            if near_zero(y.iter()) {
                (&w[..2 * n], 1.0)
            } else {
                (&*y, std::f64::consts::SQRT_2 / dot(y, y).sqrt())
            }
        };
        let (xs, delta) = (x.as_mut_slice(), self.delta.as_mut_slice());
        let (delta_i, delta_j) = delta[..2 * n].split_at_mut(n);
        replace_scaled(&mut xs[i * n..(i + 1) * n], &source[..n], scale, delta_i);
        replace_scaled(&mut xs[j * n..(j + 1) * n], &source[n..], scale, delta_j);
        Ok(())
    }

    /// Tits–Yang §6.2 for a complex pair stored as x_i = Re x, x_j = Im x: x is moved inside S
    /// along the dominant eigenvector of the Hermitian Sᴴ(u uᴴ − ū uᵀ)S, u = √2 (q₁ + i q₂).
    /// `pair`: the index of S among the pairs, whose real and imaginary parts
    /// [`Self::split_pairs`] laid out, so that the n-long loops run on real lanes as the real
    /// update's do.
    fn pair_update(
        &mut self,
        d: impl Dim,
        x: &mut DMatrix<f64>,
        pair: usize,
        i: usize,
        j: usize,
    ) -> Result<(), PlaceError> {
        let (n, m) = (d.n(), d.m());
        let area = self.complement(d, x, &[i, j]);
        let (t1, t2) = self.q[1].as_slice().split_at(n);
        let t2 = &t2[..n];
        // S = P + iQ, its columns P_c and Q_c n long.
        let parts = &self.pair_parts[2 * n * m * pair..2 * n * m * (pair + 1)];
        let (p, q) = parts.split_at(n * m);
        fn column(s: &[f64], n: usize, c: usize) -> &[f64] {
            &s[c * n..(c + 1) * n]
        }
        // a = Sᴴt₁, b = Sᴴt₂ for the real complement basis (t₁, t₂): Sᴴt = Pᵀt − i Qᵀt.
        let [a, b] = &mut self.projc;
        for c in 0..m {
            let [ap, aq] = dot2(t1, column(p, n, c), column(q, n, c));
            let [bp, bq] = dot2(t2, column(p, n, c), column(q, n, c));
            a[c] = Complex64::new(ap, -aq);
            b[c] = Complex64::new(bp, -bq);
        }
        // With u = √2 (q₁ + i q₂): u uᴴ − ū uᵀ = −4i (q₁q₂ᵀ − q₂q₁ᵀ) = (−4i / s)(t₁t₂ᵀ − t₂t₁ᵀ),
        // so Sᴴ(u uᴴ − ū uᵀ)S = H / s with H = −4i (a bᴴ − b aᴴ): the same eigenvectors, the
        // eigenvalues s times larger, so that the eigenproblem need not wait for s's square root.
        let factor = Complex64::new(0.0, -4.0);
        for (c, col) in self.smallc.as_mut_slice().chunks_exact_mut(m).enumerate() {
            for (r, e) in col.iter_mut().enumerate() {
                *e = factor * (a[r] * b[c].conj() - b[r] * a[c].conj());
            }
        }
        // The two leading eigenpairs, by magnitude; for m = 2 in scalars (the general code's
        // one rotation, [`hermitian::eigen_2x2`], without its matrices).
        let two: [Complex64; 4];
        let (values, vectors): ([f64; 2], [&[Complex64]; 2]) = if m == 2 {
            let [h00, _, h01, h11] =
                <[Complex64; 4]>::try_from(self.smallc.as_slice()).expect("2 × 2");
            if !(h00.re.is_finite() && h11.re.is_finite() && h01.is_finite()) {
                return Err(PlaceError::Numerical(
                    "non-finite matrix in an eigenproblem".into(),
                ));
            }
            let ([l0, l1], [v0, v1]) = hermitian::eigen_2x2(h00.re, h01, h11.re);
            two = [v0[0], v0[1], v1[0], v1[1]];
            let (first, second) = two.split_at(2);
            // The larger first, the earlier among equals (as `leading_two`).
            if l1.abs() > l0.abs() {
                ([l1, l0], [second, first])
            } else {
                ([l0, l1], [first, second])
            }
        } else {
            hermitian::eigen_in_place(&mut self.smallc, &mut self.vectors_c)?;
            let idx = leading_two(m, |k| self.smallc[(k, k)].re.abs());
            let vectors = self.vectors_c.as_slice();
            (
                idx.map(|k| self.smallc[(k, k)].re),
                idx.map(|k| &vectors[k * m..(k + 1) * m]),
            )
        };
        let magnitude = values.map(|l| l.abs() / area);
        let used = if close(magnitude[0], magnitude[1]) {
            2
        } else {
            1
        };
        // w_k = S v_k, the target directions, as [Re w_k; Im w_k] (2n each):
        // Re w = Σ_c P_c Re v_c − Q_c Im v_c, Im w = Σ_c P_c Im v_c + Q_c Re v_c.
        let w = self.w.as_mut_slice();
        for (k, v) in vectors.iter().take(used).enumerate() {
            let (w_re, w_im) = w[2 * n * k..2 * n * (k + 1)].split_at_mut(n);
            w_re.fill(0.0);
            w_im.fill(0.0);
            for (c, vc) in v.iter().enumerate() {
                add_scaled(w_re, column(p, n, c), vc.re);
                add_scaled(w_re, column(q, n, c), -vc.im);
                add_scaled(w_im, column(p, n, c), vc.im);
                add_scaled(w_im, column(q, n, c), vc.re);
            }
        }
        // y = Σ (w_kᴴ x) w_k with x = x_i + i x_j, normalised: wᴴx = (Re w · x_i + Im w · x_j)
        // + i (Re w · x_j − Im w · x_i).
        let xs = x.as_slice();
        let (xi, xj) = (&xs[i * n..(i + 1) * n], &xs[j * n..(j + 1) * n]);
        let coef = move |wk: &[f64]| {
            let (w_re, w_im) = wk.split_at(n);
            let [ir, ii] = dot2(xi, w_re, &w_im[..n]);
            let [jr, ji] = dot2(xj, w_re, &w_im[..n]);
            Complex64::new(ir + ji, jr - ii)
        };
        let y = &mut self.y.as_mut_slice()[..2 * n];
        let (y_re, y_im) = y.split_at_mut(n);
        if used == 1 {
            // y = c w₁ entry by entry, normalised: (c / |c|) w₁ / ‖w₁‖, whose norm ‖w₁‖² comes
            // from w₁ alone and so runs beside the product c. y is near zero (every
            // |c w_e| ≤ atol) exactly when |c|² max |w_e|² ≤ atol².
            let (w_re, w_im) = w[..2 * n].split_at(n);
            let c = coef(&w[..2 * n]);
            let largest = w_re
                .iter()
                .zip(w_im)
                .map(|(re, im)| re * re + im * im)
                .fold(0.0, f64::max);
            let norm_sqr = dot(w_re, w_re) + dot(w_im, w_im);
            let c_sqr = c.norm_sqr();
            if c_sqr * largest <= ALLCLOSE_ATOL * ALLCLOSE_ATOL {
                y_re.copy_from_slice(w_re);
                y_im.copy_from_slice(w_im);
            } else {
                let c = c / (c_sqr * norm_sqr).sqrt();
                for (((yr, yi), &re), &im) in
                    y_re.iter_mut().zip(y_im.iter_mut()).zip(w_re).zip(w_im)
                {
                    *yr = c.re * re - c.im * im;
                    *yi = c.re * im + c.im * re;
                }
            }
        } else {
            y_re.fill(0.0);
            y_im.fill(0.0);
            for wk in w.chunks_exact(2 * n).take(used) {
                let c = coef(wk);
                let (w_re, w_im) = wk.split_at(n);
                add_scaled(y_re, w_re, c.re);
                add_scaled(y_re, w_im, -c.im);
                add_scaled(y_im, w_im, c.re);
                add_scaled(y_im, w_re, c.im);
            }
            // |y_e| ≤ atol on squares: no hypot per entry.
            let squares = y_re
                .iter()
                .zip(y_im.iter())
                .map(|(re, im)| re * re + im * im);
            if squares.clone().all(|e| e <= ALLCLOSE_ATOL * ALLCLOSE_ATOL) {
                y.copy_from_slice(&w[..2 * n]);
            } else {
                let inv = 1.0 / squares.sum::<f64>().sqrt();
                y.iter_mut().for_each(|e| *e *= inv);
            }
        }
        let (xs, delta) = (x.as_mut_slice(), self.delta.as_mut_slice());
        let (delta_i, delta_j) = delta[..2 * n].split_at_mut(n);
        replace_scaled(&mut xs[i * n..(i + 1) * n], &y[..n], 1.0, delta_i);
        replace_scaled(&mut xs[j * n..(j + 1) * n], &y[n..], 1.0, delta_j);
        Ok(())
    }

    /// The real and imaginary parts of every pair's S (n × m complex), [P; Q] column by
    /// column, into `pair_parts` (once a design: every update of the pair reads them).
    fn split_pairs(&mut self, spaces: &PoleSpaces) {
        self.pair_parts.clear();
        for s in spaces.pairs() {
            self.pair_parts.extend(s.iter().map(|e| e.re));
            self.pair_parts.extend(s.iter().map(|e| e.im));
        }
    }
}

impl Sweeper {
    /// The two leading singular triplets (μ_k, ν_k, σ_k) of the small square M = `self.small`,
    /// from the symmetric eigenproblem of MᵀM: ν_k its eigenvectors, σ_k = √λ_k,
    /// μ_k = M ν_k / σ_k, into `self.mu`, `self.nu`; returns [σ₁, σ₂]. (M has rank ≤ 2, and the
    /// singular vectors of such rank-deficient matrices are where SVD codes differ most.) A zero
    /// σ_k gets μ_k = ν_k, as LAPACK returns for a zero matrix.
    #[inline(always)]
    fn leading_singular_pairs(&mut self) -> Result<[f64; 2], PlaceError> {
        let m = self.small.nrows();
        if m == 2 {
            self.singular_pairs_2x2()
        } else {
            self.general_singular_pairs()
        }
    }

    /// [`Self::leading_singular_pairs`] for any m.
    #[inline(never)]
    fn general_singular_pairs(&mut self) -> Result<[f64; 2], PlaceError> {
        let m = self.small.nrows();
        let small = self.small.as_slice();
        for (c, col) in self.gram.as_mut_slice().chunks_exact_mut(m).enumerate() {
            for (r, e) in col.iter_mut().enumerate() {
                *e = dot(&small[r * m..(r + 1) * m], &small[c * m..(c + 1) * m]);
            }
        }
        hermitian::eigen_in_place(&mut self.gram, &mut self.vectors)?;
        let idx = leading_two(m, |k| self.gram[(k, k)]);
        let mut sv = [0.0; 2];
        for (k, &e) in idx.iter().enumerate() {
            sv[k] = self.gram[(e, e)].max(0.0).sqrt();
            let v = &self.vectors.as_slice()[e * m..(e + 1) * m];
            self.nu.as_mut_slice()[k * m..(k + 1) * m].copy_from_slice(v);
            let mu = &mut self.mu.as_mut_slice()[k * m..(k + 1) * m];
            if sv[k] > 0.0 {
                product(self.small.as_slice(), v, m, mu);
                mu.iter_mut().for_each(|e| *e /= sv[k]);
            } else {
                mu.copy_from_slice(v);
            }
        }
        Ok(sv)
    }
}

impl Sweeper {
    /// [`Self::leading_singular_pairs`] for m = 2 (the paper's case) in scalars: the same
    /// Gram matrix, its one Jacobi rotation ([`hermitian::eigen_2x2`], as the general path
    /// takes it), the same choice and scaling of the vectors, without the general code's
    /// matrices, loops and index checks (a fifth of an update's instructions).
    #[inline(always)]
    fn singular_pairs_2x2(&mut self) -> Result<[f64; 2], PlaceError> {
        let [a, c, b, d] = <[f64; 4]>::try_from(self.small.as_slice()).expect("2 × 2");
        // MᵀM = [[g00, g01], [g01, g11]].
        let (g00, g01, g11) = (a * a + c * c, a * b + c * d, b * b + d * d);
        if ![g00, g01, g11].iter().all(|g| g.is_finite()) {
            return Err(PlaceError::Numerical(
                "non-finite matrix in an eigenproblem".into(),
            ));
        }
        let ([l0, l1], [v0, v1]) = hermitian::eigen_2x2(g00, g01, g11);
        // The larger first, the earlier among equals (as `leading_two`).
        let order = if l1 > l0 {
            [(l1, v1), (l0, v0)]
        } else {
            [(l0, v0), (l1, v1)]
        };
        let mut sv = [0.0; 2];
        for (k, (l, v)) in order.into_iter().enumerate() {
            sv[k] = l.max(0.0).sqrt();
            self.nu.as_mut_slice()[2 * k..2 * k + 2].copy_from_slice(&v);
            let mu = &mut self.mu.as_mut_slice()[2 * k..2 * k + 2];
            if sv[k] > 0.0 {
                let inv = 1.0 / sv[k];
                mu[0] = (a * v[0] + b * v[1]) * inv;
                mu[1] = (c * v[0] + d * v[1]) * inv;
            } else {
                mu.copy_from_slice(&v);
            }
        }
        Ok(sv)
    }
}

/// The indices of the largest and second largest of key(0..m), m ≥ 2, the earlier one first
/// among equals.
#[inline]
fn leading_two(m: usize, key: impl Fn(usize) -> f64) -> [usize; 2] {
    let best = |skip: Option<usize>| {
        (0..m)
            .filter(|&k| Some(k) != skip)
            .reduce(|p, q| if key(q) > key(p) { q } else { p })
            .unwrap_or(0)
    };
    let first = best(None);
    [first, best(Some(first))]
}

/// out ← Sᵀ u for S (n × m) and u (n), by plain dot products.
#[inline(always)]
fn project(d: impl Dim, s: &DMatrix<f64>, u: &[f64], out: &mut DVector<f64>) {
    let (n, s) = (d.n(), s.as_slice());
    for (c, o) in out.as_mut_slice()[..d.m()].iter_mut().enumerate() {
        *o = dot(&s[c * n..(c + 1) * n], &u[..n]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar 2 × 2 path gives what the general one gives for m = 2: the same singular
    /// values and the same vectors, signs included (the update's fallback uses them).
    #[test]
    fn scalar_2x2_singular_pairs_match_the_general_code() {
        let mut sweeper = Sweeper::with_size(4, 2);
        let cases: Vec<[f64; 4]> = (0..200)
            .map(|k| {
                let f = |j: usize| ((k * 7 + j * 3) as f64 * 0.37).sin() * (1 + k % 5) as f64;
                [f(0), f(1), f(2), f(3)]
            })
            .chain([
                [0.0; 4],
                [1.0, 0.0, 0.0, 1.0],
                [2.0, 0.0, 0.0, 2.0],
                [1.0, 2.0, 2.0, 4.0],
                [0.0, 0.0, 0.0, 3.0],
                [1e-160, 0.0, 0.0, 1e-160],
            ])
            .collect();
        for m in cases {
            sweeper.small.as_mut_slice().copy_from_slice(&m);
            let fast = sweeper.singular_pairs_2x2().expect("2 × 2");
            let (mu, nu) = (sweeper.mu.clone(), sweeper.nu.clone());
            let general = sweeper.general_singular_pairs().expect("general");
            let near = |x: f64, y: f64| (x - y).abs() <= 1e-14 * (1.0 + x.abs().max(y.abs()));
            assert!(
                near(fast[0], general[0]) && near(fast[1], general[1]),
                "{m:?}"
            );
            assert!(
                mu.iter().zip(sweeper.mu.iter()).all(|(x, y)| near(*x, *y)),
                "{m:?}"
            );
            assert!(
                nu.iter().zip(sweeper.nu.iter()).all(|(x, y)| near(*x, *y)),
                "{m:?}"
            );
        }
        sweeper.small[(0, 1)] = f64::NAN;
        assert!(sweeper.singular_pairs_2x2().is_err());
    }

    #[test]
    fn paper_order_visits_every_column_and_pairs_the_complex_columns() {
        // Seven real poles and one pair, as the paper's nine.
        let mut order = Vec::new();
        sweep_order(7, 9, &mut order);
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

    /// The plane an update aims at is the same whether it comes from the tracked X⁻¹ or from a
    /// QR of X without the updated columns, and the tracked inverse stays X⁻¹ across updates.
    #[test]
    fn tracked_inverse_gives_the_qr_complement_and_stays_the_inverse() {
        let n = 6;
        let mut x = DMatrix::from_fn(n, n, |r, c| {
            ((r * 5 + c * 3) as f64 * 0.37).sin() + (r == c) as u8 as f64
        });
        let mut sw = Sweeper::with_size(n, 2);
        sw.factor(&x);
        sw.invert();
        assert!(sw.inverse_ok);
        for (i, j) in [(0, 3), (4, 1), (2, 2), (5, 0)] {
            let before = x.clone();
            x[(1, i)] += 0.3;
            x[(4, j)] -= 0.2;
            sw.delta.set_column(0, &(x.column(i) - before.column(i)));
            sw.delta.set_column(1, &(x.column(j) - before.column(j)));
            sw.track(Runtime(n, 2), i, j);
            assert!(sw.inverse_ok);
            assert!((sw.inverse_t.transpose() * &x - DMatrix::identity(n, n)).norm() < 1e-12);
            let det = x.determinant().abs();
            assert!(
                (sw.tracked_det - det).abs() < 1e-12 * det,
                "{} vs {det}",
                sw.tracked_det
            );
            assert!(sw.inverse_drift(Runtime(n, 2), &x) <= INVERSE_DRIFT);
            let skip: &[usize] = if i == j { &[i] } else { &[i, j] };
            // What an update reads: the projector q qᵀ of one column, the antisymmetric
            // (u vᵀ − v uᵀ) / s of two, up to the orientation of the plane.
            let form = |sw: &mut Sweeper| {
                let area = sw.complement(Runtime(n, 2), &x, skip);
                let q = &sw.q[skip.len() - 1];
                if skip.len() == 1 {
                    assert_eq!(area, 1.0);
                    q * q.transpose()
                } else {
                    let (u, v) = (q.column(0), q.column(1));
                    (u * v.transpose() - v * u.transpose()) / area
                }
            };
            let from_inverse = form(&mut sw);
            sw.inverse_ok = false;
            let from_qr = form(&mut sw);
            sw.inverse_ok = true;
            assert!(
                (&from_inverse - &from_qr).norm() < 1e-12
                    || (&from_inverse + &from_qr).norm() < 1e-12
            );
            assert!(from_qr.norm() > 0.5);
        }
        // A tracked inverse that has drifted is told apart from one that has not.
        sw.inverse_t[(2, 3)] += 1e-9;
        assert!(sw.inverse_drift(Runtime(n, 2), &x) > INVERSE_DRIFT);
        sw.inverse_t[(2, 3)] = f64::NAN;
        assert!(sw.inverse_drift(Runtime(n, 2), &x) > INVERSE_DRIFT);
    }

    /// The size dispatch compiles one source twice: both must give the same bits.
    #[test]
    fn the_fixed_and_run_time_sizes_sweep_identically() {
        use crate::input::OrderedPoles;
        use crate::pole_spaces::{Bases, InputBasis};
        let a = DMatrix::from_fn(9, 9, |r, c| ((r * 7 + c * 3) as f64 * 0.41).sin());
        let b = DMatrix::from_fn(9, 2, |r, c| ((r + 5 * c) as f64 * 0.7).cos());
        let poles: Vec<Complex64> = (1..=7)
            .map(|p| Complex64::new(-f64::from(p), 0.0))
            .chain([Complex64::new(-1.0, 1.0), Complex64::new(-1.0, -1.0)])
            .collect();
        let mut ordered = OrderedPoles::with_capacity(9);
        ordered.order(&poles, 9).unwrap();
        let mut basis = InputBasis::with_size(9, 2);
        basis.factor(&b).unwrap();
        let mut spaces = PoleSpaces::with_size(9, 2);
        spaces.compute(&a, &basis, &ordered, Bases::Scipy).unwrap();
        let mut start = DMatrix::zeros(9, 9);
        spaces.initial_x(&mut start);
        let opts = RobustOptions {
            maxiter: 5,
            ..RobustOptions::default()
        };
        let inputs = GainInputs {
            a: &a,
            basis: &basis,
            poles: &ordered,
        };
        let (mut fixed, mut run_time) = (start.clone(), start.clone());
        let fixed_outcome = Sweeper::with_size(9, 2)
            .sweeps(Fixed::<9, 2>, &spaces, &mut fixed, &opts, inputs)
            .unwrap();
        let run_time_outcome = Sweeper::with_size(9, 2)
            .sweeps(Runtime(9, 2), &spaces, &mut run_time, &opts, inputs)
            .unwrap();
        assert_eq!(fixed_outcome, run_time_outcome);
        assert_ne!(fixed, start, "the sweeps moved X");
        assert!(fixed
            .iter()
            .zip(&run_time)
            .all(|(f, r)| f.to_bits() == r.to_bits()));
    }

    #[test]
    fn a_lone_real_pole_gets_single_column_updates() {
        let mut order = Vec::new();
        sweep_order(1, 5, &mut order);
        assert_eq!(order[0], (0, 0));
        assert!(order
            .iter()
            .all(|&(i, j)| (i, j) == (0, 0) || (j == i + 1 && i % 2 == 1)));
    }
}
