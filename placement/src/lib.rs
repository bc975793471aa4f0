//! State-feedback pole assignment (Yan, eqs. 19-27): find K with eig(A − B K) = the requested
//! poles, for any controllable (A, B) with n states and 1 ≤ m ≤ n inputs. Three designs:
//!
//! - [`place_robust`] (the paper's M1): Kautsky–Nichols–Van Dooren with the Tits–Yang update,
//!   as scipy's `place_poles(method='YT')`; its eigenvector matrix X is as well conditioned as
//!   the sweeps make it, so the poles are insensitive to errors in A, B and K (eq. 25).
//! - [`place_unoptimised`] (M2b): the same algorithm stopped before its first sweep.
//! - [`place_rank_one`] (M2): the textbook cyclic design K = K0 + q kᵀ (Ackermann on the single
//!   input b = B q of A − B K0), for comparison: it uses none of the eigenvector freedom.
//!
//! Conventions, for all three:
//! - The control law is u = −K x, K is m × n.
//! - `poles` holds n values, a complex pair with both members, which must be exact conjugates
//!   (`p` and `p.conj()`; they are paired by equality, as scipy pairs them). For M1 and M2b a
//!   pole may repeat at most rank(B) times; M2 places any multiplicity (see its docs).
//! - (A, B) must be controllable: an uncontrollable mode is an error even where its own
//!   value is among the requested poles.
//! - Units and coordinates are the caller's; scale the states so that no entry of A, B
//!   dominates by its unit (the paper's design coordinates) for the best conditioning.
//! - Bad input (wrong sizes, non-finite entries, an unpaired complex pole, a pole repeated too
//!   often for M1 and M2b, an uncontrollable pair) is a [`PlaceError`], never a panic.
//!
//! Where M1 departs from scipy: first, by default it also stops where the sweeps still to come
//! would move the gain by less than 1e-11 (relative; [`RobustOptions::gain_rtol`]), besides
//! scipy's rule on |det X| and its sweep limit. scipy's rule never fires on the paper's system
//! (|det X| stays below √ε), so scipy does all 30 sweeps, but its gain is stationary to rounding
//! from the 15th on: the stop comes after 13, 1.9× faster, with the gain of all 30 to 9.9e-12
//! (relative; the spec asks 1e-8 of scipy's). Over 2 881 random systems (n ≤ 9, m = 2, dense and
//! sparse) it stopped 287 designs early, each within 2.5e-11 of its full-iteration gain, about
//! what the saved sweeps' rounding moves it by; over 2 907 more with 2 to 4 inputs, n ≤ 12,
//! repeated and scaled poles, 321, each within 7.3e-11. The rate of convergence is taken as the
//! slower of the last two sweeps' (a single ratio was fooled where the iteration wanders at its
//! rounding floor, κ₂ ≈ 5·10⁸, and stopped 2.4e-9 away). The gain is watched through the X⁻¹ that
//! the sweeps track, at 6 % of a sweep's instructions; a warm design (one sweep) never runs the
//! watch: its estimate needs four sweeps. `gain_rtol = 0` is scipy's iteration to the sweep.
//!
//! Second, in a real pair's update whose two leading singular values scipy finds `allclose`
//! (|σ₁ − σ₂| ≤ 1e-8 + 1e-5 σ₂: equal to five digits, or both below about 1e-8, an update that
//! hardly moves X), scipy projects onto a plane that turns with the orientation of its QR basis of
//! the complement relative to the signs of the two columns, conventions of its arithmetic that
//! carry no meaning. This crate takes the complement from the tracked X⁻¹ (which is what makes a
//! sweep fast), whose orientation follows the columns instead, so there it makes another, equally
//! valid update: the poles are placed either way, and the next updates pull X back (reproducing
//! scipy would need its QR in every update). On the paper's system the branch never fires: over a
//! cold design and 20 warm ones on its initial model (1200 real updates) σ₁ − σ₂ stays at least
//! 3.8 times the tolerance (σ₁/σ₂ ≥ 1.43); in a deliberately wild adaptive run (`alpha_id` = 1.9,
//! raw regressor) it fired in 667 of about 18 000 updates, where one warm gain differed from
//! scipy's single sweep by 1 % to 230 %, the designs meeting again within about 5 steps.
//!
//! ```
//! use nalgebra::DMatrix;
//! use num_complex::Complex64;
//! use pole_placement::{eigenvalues, max_pole_error, place_robust, RobustOptions, WarmStart};
//!
//! // A chain of four integrators, two inputs.
//! let a = DMatrix::from_row_slice(4, 4, &[
//!     0.0, 1.0, 0.0, 0.0,
//!     0.0, 0.0, 1.0, 0.0,
//!     0.0, 0.0, 0.0, 1.0,
//!     0.0, 0.0, 0.0, 0.0,
//! ]);
//! let b = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
//! let pair = Complex64::new(-1.0, 2.0);
//! let poles = [Complex64::new(-3.0, 0.0), Complex64::new(-4.0, 0.0), pair, pair.conj()];
//!
//! let design = place_robust(&a, &b, &poles, &RobustOptions::default(), None)?;
//! let closed_loop = eigenvalues(&(&a - &b * &design.k))?;
//! assert!(max_pole_error(&closed_loop, &poles) < 1e-10);
//! println!("κ₂(X) = {:.3}, {} sweeps", design.kappa, design.sweeps);
//!
//! // On-line redesign: a nearby system, one sweep from the design before.
//! let a2 = &a * 1.01;
//! let one_sweep = RobustOptions { maxiter: 1, ..RobustOptions::default() };
//! let redesign = place_robust(&a2, &b, &poles, &one_sweep, Some(WarmStart::from(&design)))?;
//! assert!(max_pole_error(&eigenvalues(&(&a2 - &b * &redesign.k))?, &poles) < 1e-10);
//! # Ok::<(), pole_placement::PlaceError>(())
//! ```
//!
//! Designs in a loop go through one [`Placer`], which keeps its buffers: a design of the same
//! size as the one before, into the same [`Design`], allocates nothing.

// Plain safe Rust, as all the math of both FMUs: `unsafe` lives in the FMI layers alone.
#![forbid(unsafe_code)]

use nalgebra::DMatrix;
use num_complex::Complex64;

mod dense;
mod enclosure;
mod gain;
mod householder;
mod input;
mod pole_spaces;
mod rank_one;
mod robust;
mod spectrum;
mod tits_yang;

pub use rank_one::place_rank_one;
pub use robust::{place_robust, place_unoptimised, Placer};
pub use spectrum::{eigenvalues, max_pole_error, PoleMatching};

/// Why a design failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlaceError {
    #[error("wrong sizes: {0}")]
    Shape(String),
    #[error("bad options: {0}")]
    BadOptions(String),
    #[error("non-finite entry in {0}")]
    NonFinite(&'static str),
    #[error("pole {} is requested more than rank(B) = {} times", pole_text(*.0), .1)]
    RepeatedPole(Complex64, usize),
    /// An eigenvalue λ with rank [A − λI, B] < n of the pair the design places on ((A, B), or
    /// for M2 (A − B K0, B q), whose single input may reach fewer modes than B): a requested
    /// pole that falls on such a mode, or else the mode.
    #[error("the pair placed on is uncontrollable at {} (PBH: rank [A - lambda I, B] < n): no gain moves that mode", pole_text(*.0))]
    Uncontrollable(Complex64),
    #[error("complex poles must come in conjugate pairs: {}", pole_text(*.0))]
    UnpairedComplex(Complex64),
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// The result of a design, eq. (20): (A − B K) X = X Λ.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Gain K (m × n), u = −K x.
    pub k: DMatrix<f64>,
    /// Eigenvector matrix X (n × n, real), its columns in the order of `poles` for M1 and
    /// M2b: a complex pair a ± ib takes two columns [Re x, Im x], x the eigenvector of the
    /// member a + ib (b > 0), so that (A − B K) [Re x, Im x] = [Re x, Im x] [[a, b], [−b, a]].
    pub x: DMatrix<f64>,
    /// κ₂(X): 2-norm condition number of X with each (complex) eigenvector scaled to unit norm.
    pub kappa: f64,
    /// The right singular vectors of that scaled X (n × n, orthogonal), as κ₂'s computation
    /// leaves them: with `x`, the start of the next warm design ([`WarmStart`]).
    pub v: DMatrix<f64>,
    /// Eigenvalues of A − B K: real ones ascending, then each pair with its Im < 0 member first
    /// (scipy's order; also the order of X's columns for M1, M2b). Computed from the gain by
    /// the QR algorithm, or, when `pole_bound` is Some, the centres of discs that enclose them
    /// (the requested poles to rounding: to check a design independently, compute
    /// [`eigenvalues`] of A − B K).
    pub poles: Vec<Complex64>,
    /// Some(e) when `poles` are enclosed rather than computed (M1, M2b: Gershgorin's discs of
    /// X⁻¹ (A − B K) X, rounding bounded to first order): every eigenvalue of A − B K lies within
    /// e·|λ| of its requested pole λ (absolute for λ = 0), one per disc, e ≤ 10⁻³. None when
    /// the discs are wider or overlap (e.g. κ₂(X) ≳ 10⁷), and for M2: `poles` are then computed.
    pub pole_bound: Option<f64>,
    /// Sweeps of the KNV/Tits–Yang iteration done (0 for M2 and M2b, and for M1 when m = 1 or
    /// m = n, where there is no freedom to optimise).
    pub sweeps: usize,
    /// Whether a stopping rule fired, scipy's on |det X| or the gain's
    /// ([`RobustOptions::gain_rtol`]): false after `maxiter` sweeps, and for M2 and M2b; true
    /// when m = 1 or m = n, whose X is already the only or the optimal choice.
    pub converged: bool,
}

impl Design {
    /// A design of no size, to be filled by a [`Placer`].
    pub fn empty() -> Self {
        Design {
            k: DMatrix::zeros(0, 0),
            x: DMatrix::zeros(0, 0),
            kappa: f64::NAN,
            v: DMatrix::zeros(0, 0),
            poles: Vec::new(),
            pole_bound: None,
            sweeps: 0,
            converged: false,
        }
    }

    /// A design of n states and m inputs, its entries yet to be filled by a [`Placer`].
    pub fn with_size(n: usize, m: usize) -> Self {
        let mut d = Design::empty();
        d.fit(n, m);
        d
    }

    /// Sizes the buffers for n states and m inputs (allocating only when they change).
    pub(crate) fn fit(&mut self, n: usize, m: usize) {
        if self.k.shape() != (m, n) {
            self.k = DMatrix::zeros(m, n);
        }
        if self.x.shape() != (n, n) {
            self.x = DMatrix::zeros(n, n);
        }
        if self.v.shape() != (n, n) {
            self.v = DMatrix::identity(n, n);
        }
        self.poles.resize(n, Complex64::new(0.0, 0.0));
    }
}

/// Where a warm robust design (the on-line redesign) starts: the eigenvectors X of a design on
/// a nearby system with the same poles, which replace the initial ones, and optionally that
/// design's `v`, from which κ₂'s Jacobi sweeps start (one sweep of small rotations instead of
/// about six from scratch). A design depends on its inputs only, these included, never on what
/// the `Placer` did before: a restored simulation state replays bit for bit. With one input
/// there is nothing to start from (each eigenvector is fixed by its pole) and it is not used.
#[derive(Debug, Clone, Copy)]
pub struct WarmStart<'a> {
    pub x: &'a DMatrix<f64>,
    pub v: Option<&'a DMatrix<f64>>,
}

impl<'a> WarmStart<'a> {
    /// From X alone (κ₂ then starts from scratch).
    pub fn from_x(x: &'a DMatrix<f64>) -> Self {
        WarmStart { x, v: None }
    }
}

impl<'a> From<&'a Design> for WarmStart<'a> {
    fn from(d: &'a Design) -> Self {
        WarmStart {
            x: &d.x,
            v: Some(&d.v),
        }
    }
}

/// Options of the robust (M1) design, defaults as scipy's `place_poles(method='YT')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustOptions {
    /// Stop after a sweep that changed |det X| by less than this, relative, while |det X| is
    /// above √ε (scipy's rule; ≤ 1, 1e-3 by default).
    pub rtol: f64,
    /// Most sweeps to do (≥ 1, 30 by default; 1 for a warm on-line redesign).
    pub maxiter: usize,
    /// Stop once the sweeps still to come would move the gain K of eq. (22) by less than this,
    /// relative in the Frobenius norm, as the last three sweeps' changes extrapolate (≥ 0; 1e-11
    /// by default, 0 for scipy's iteration to the sweep): the sweeps converge linearly near
    /// their fixed point, so K is then where the rest of `maxiter` would take it, to about this
    /// accuracy. Where scipy's rule never fires, as on the paper's system, scipy's 30 sweeps
    /// give its gain to rounding after 15; see the crate documentation, "Where M1 departs from
    /// scipy".
    pub gain_rtol: f64,
}

impl Default for RobustOptions {
    fn default() -> Self {
        RobustOptions {
            rtol: 1e-3,
            maxiter: 30,
            gain_rtol: 1e-11,
        }
    }
}

/// A pole for a message, each part to six significant digits in exponent form
/// (`-3e0`, `1.97548e-16+2e0i`): `Complex64`'s own display writes every digit of a round-off
/// residue such as 0.00000000000000019754801901326952.
fn pole_text(p: Complex64) -> String {
    let six = |x: f64| format!("{x:.5e}").parse::<f64>().unwrap_or(x);
    if p.im == 0.0 {
        format!("{:e}", six(p.re))
    } else {
        format!("{:e}{:+e}i", six(p.re), six(p.im))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poles_in_messages_are_short() {
        let e = PlaceError::Uncontrollable(Complex64::new(1.9754801901326952e-16, -2.0));
        assert_eq!(
            e.to_string(),
            "the pair placed on is uncontrollable at 1.97548e-16-2e0i (PBH: rank [A - lambda I, B] \
             < n): no gain moves that mode"
        );
        let e = PlaceError::RepeatedPole(Complex64::new(-3.0, 0.0), 2);
        assert_eq!(
            e.to_string(),
            "pole -3e0 is requested more than rank(B) = 2 times"
        );
    }
}
