//! State-feedback pole assignment (Yan, eqs. 19-27): find K with eig(A − B K) = the requested
//! poles. Robust KNV/Tits–Yang (M1), its unoptimised start (M2b), and the rank-one design (M2).
//!
//! All functions work in whatever (design) coordinates the caller chooses; units are the
//! caller's. Poles are `Complex64`, a complex pair listed with both members.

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
    #[error("pole {} cannot be placed: (A, B) is uncontrollable there (PBH)", pole_text(*.0))]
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
    /// Eigenvector matrix X (n × n, real: a complex pair stored as [Re x, Im x]).
    pub x: DMatrix<f64>,
    /// κ₂(X): 2-norm condition number of X with each (complex) eigenvector scaled to unit norm.
    pub kappa: f64,
    /// The right singular vectors of that scaled X (n × n, orthogonal), as κ₂'s computation
    /// leaves them: with `x`, the start of the next warm design ([`WarmStart`]).
    pub v: DMatrix<f64>,
    /// Eigenvalues of A − B K: real ones ascending, then each pair with its Im < 0 member first
    /// (scipy's order; also the order of X's columns for M1, M2b). Computed from the gain by
    /// the QR algorithm, or, when `pole_bound` is Some, the centres of discs that enclose them.
    pub poles: Vec<Complex64>,
    /// Some(e) when `poles` are enclosed rather than computed (M1, M2b: Gershgorin's discs of
    /// X⁻¹ (A − B K) X, rounding bounded to first order): every eigenvalue of A − B K lies within
    /// e·|λ| of its requested pole λ (absolute for λ = 0), one per disc, e ≤ 10⁻³. None when
    /// the discs are wider or overlap (e.g. κ₂(X) ≳ 10⁷), and for M2: `poles` are then computed.
    pub pole_bound: Option<f64>,
    /// Sweeps of the KNV/Tits–Yang iteration done (0 for M2 and M2b, and for M1 when m = 1 or
    /// m = n, where there is no freedom to optimise).
    pub sweeps: usize,
    /// Whether the iteration's stopping rule fired (false after `maxiter` sweeps, and for M2 and
    /// M2b; true when m = 1 or m = n, whose X is already the only or the optimal choice).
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
/// the `Placer` did before: a restored simulation state replays bit for bit.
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
    pub rtol: f64,
    pub maxiter: usize,
}

impl Default for RobustOptions {
    fn default() -> Self {
        RobustOptions {
            rtol: 1e-3,
            maxiter: 30,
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
            "pole 1.97548e-16-2e0i cannot be placed: (A, B) is uncontrollable there (PBH)"
        );
        let e = PlaceError::RepeatedPole(Complex64::new(-3.0, 0.0), 2);
        assert_eq!(
            e.to_string(),
            "pole -3e0 is requested more than rank(B) = 2 times"
        );
    }
}
