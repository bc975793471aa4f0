//! Gain design for the augmented system (eqs. 15–16) by pole assignment (eqs. 19–25,
//! controller-spec §4), always in design coordinates: A_s = D A_e D⁻¹, B_s = D B_e D_u⁻¹,
//! K = D_u⁻¹ K_s D.

use nalgebra::{DMatrix, DVector, SMatrix};
use num_complex::Complex64;
pub use pole_placement::WarmStart;
use pole_placement::{Design, Placer, PoleMatching, RobustOptions};
use serde::{Deserialize, Serialize};

use crate::coordinates::{rescale, AUGMENTED_SCALE, INPUT_SCALE};
use crate::steady_state::index_matrix;
use crate::{ControllerError, InputMatrix, StateMatrix};

/// The closed-loop poles of section VII, each complex pair with both members.
pub const PAPER_POLES: [Complex64; 9] = [
    Complex64::new(-0.1, 0.0),
    Complex64::new(-0.5, 0.0),
    Complex64::new(-1.0, 0.0),
    Complex64::new(-2.0, 0.0),
    Complex64::new(-2.0, -1.0),
    Complex64::new(-2.0, 1.0),
    Complex64::new(-3.0, 0.0),
    Complex64::new(-4.0, 0.0),
    Complex64::new(-5.0, 0.0),
];

/// Largest accepted closed-loop pole error, relative to |λ_requested| (controller-spec §4).
pub const POLE_TOLERANCE: f64 = 1e-2;

/// A_e (9×9) of eq. (16).
pub type AugmentedMatrix = SMatrix<f64, 9, 9>;
/// K = [K1 K2 K3] (2×9), Δv = −K e.
pub type Gain = SMatrix<f64, 2, 9>;

/// How the eigenvectors are chosen (the FMU's `method` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// M1: KNV / Tits–Yang robust assignment (as scipy's `place_poles(method='YT')`).
    Robust,
    /// M2: the rank-one ("cyclic") textbook design.
    RankOne,
    /// M2b: M1 stopped before its first sweep.
    Unoptimised,
}

impl Method {
    /// The FMU's integer code: 1 = M1, 2 = M2, 3 = M2b.
    pub fn from_code(code: i32) -> Option<Method> {
        match code {
            1 => Some(Method::Robust),
            2 => Some(Method::RankOne),
            3 => Some(Method::Unoptimised),
            _ => None,
        }
    }

    pub fn code(self) -> i32 {
        match self {
            Method::Robust => 1,
            Method::RankOne => 2,
            Method::Unoptimised => 3,
        }
    }
}

/// M2's free choices, in design coordinates (controller-spec §4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RankOneSettings {
    /// Integrator pre-gain: `K0[0,5]` = `K0[1,6]` = k0, all else zero.
    pub k0: f64,
    /// Input direction q (B_s q is the single input that is placed).
    pub q: [f64; 2],
}

impl Default for RankOneSettings {
    fn default() -> Self {
        RankOneSettings {
            k0: 0.1,
            q: [std::f64::consts::FRAC_1_SQRT_2; 2],
        }
    }
}

impl RankOneSettings {
    /// K0 (2×9) and q (2) as the placement takes them, into existing buffers so that a
    /// redesign allocates nothing.
    fn write(&self, k0: &mut DMatrix<f64>, q: &mut DVector<f64>) {
        k0.fill(0.0);
        k0[(0, 5)] = self.k0;
        k0[(1, 6)] = self.k0;
        q.copy_from_slice(&self.q);
    }
}

/// Where a robust design starts from.
#[derive(Debug, Clone, Copy)]
pub enum Start<'a> {
    /// The initial X of KNV and the full iteration: scipy's (30 sweeps on the paper's system),
    /// stopped where the sweeps no longer move the gain ([`RobustOptions::gain_rtol`]: 13).
    Cold,
    /// The X (and κ₂'s V) of the last accepted design and one sweep: the on-line redesign.
    Warm(WarmStart<'a>),
}

/// An accepted design: the SI gain and its health figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainDesign {
    /// K in SI units (Δv = −K e).
    pub k: Gain,
    /// K_s in design coordinates.
    pub k_s: SMatrix<f64, 2, 9>,
    /// The design-coordinate eigenvector matrix X (a pair stored as [Re x, Im x]).
    pub x: DMatrix<f64>,
    /// κ₂(X), unit-norm columns.
    pub kappa: f64,
    /// The right singular vectors of X with unit columns: with `x`, where the next warm
    /// design starts (part of the controller's state, so that a restored state replays bit for
    /// bit).
    pub v: DMatrix<f64>,
    /// Eq. (25): min Re(−λ) / κ₂(X), 1/s.
    pub eq25_bound: f64,
    /// Largest closed-loop pole error found by the check, relative: the error of the computed
    /// eigenvalues, or the bound on it when the placement enclosed them.
    pub pole_error: f64,
}

impl GainDesign {
    /// A design to be filled by [`Designer::design`].
    pub fn empty() -> Self {
        GainDesign {
            x: DMatrix::zeros(9, 9),
            v: DMatrix::identity(9, 9),
            ..GainDesign::placeholder()
        }
    }

    /// [`Self::empty`] without X's and V's storage (allocates nothing): a stand-in while a design is
    /// being made.
    fn placeholder() -> Self {
        GainDesign {
            k: Gain::zeros(),
            k_s: SMatrix::zeros(),
            x: DMatrix::zeros(0, 0),
            kappa: f64::NAN,
            v: DMatrix::zeros(0, 0),
            eq25_bound: f64::NAN,
            pole_error: f64::NAN,
        }
    }
}

/// A_e and B_e of eq. (16) for e = [x̃; e_I; ũ].
pub fn augmented(a: &StateMatrix, b: &InputMatrix) -> (AugmentedMatrix, SMatrix<f64, 9, 2>) {
    let mut a_e = AugmentedMatrix::zeros();
    a_e.fixed_view_mut::<5, 5>(0, 0).copy_from(a);
    a_e.fixed_view_mut::<5, 2>(0, 7).copy_from(b);
    a_e.fixed_view_mut::<2, 5>(5, 0).copy_from(&index_matrix());
    let mut b_e = SMatrix::<f64, 9, 2>::zeros();
    b_e[(7, 0)] = 1.0;
    b_e[(8, 1)] = 1.0;
    (a_e, b_e)
}

/// (A_s, B_s): the augmented system in design coordinates, as the placement crate takes it.
pub fn design_system(a: &StateMatrix, b: &InputMatrix) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut a_s = DMatrix::zeros(9, 9);
    let mut b_s = DMatrix::zeros(9, 2);
    write_design_system(a, b, &mut a_s, &mut b_s);
    (a_s, b_s)
}

/// [`design_system`] into existing 9×9 and 9×2 matrices.
fn write_design_system(
    a: &StateMatrix,
    b: &InputMatrix,
    a_s: &mut DMatrix<f64>,
    b_s: &mut DMatrix<f64>,
) {
    let (a_e, b_e) = augmented(a, b);
    a_s.copy_from_slice(rescale(&a_e, &AUGMENTED_SCALE, &AUGMENTED_SCALE).as_slice());
    b_s.copy_from_slice(rescale(&b_e, &AUGMENTED_SCALE, &INPUT_SCALE).as_slice());
}

/// Design K for the model (A, B) by `method`, then check it (finite, and every closed-loop
/// eigenvalue of A_s − B_s K_s within [`POLE_TOLERANCE`] of its requested pole). Any failure
/// is an error, never a panic: the caller keeps its previous gain. Fresh buffers each call:
/// [`Designer`] reuses them.
pub fn design(
    method: Method,
    a: &StateMatrix,
    b: &InputMatrix,
    poles: &[Complex64],
    rank_one: &RankOneSettings,
    start: Start<'_>,
) -> Result<GainDesign, ControllerError> {
    let mut out = GainDesign::empty();
    let request = Request {
        method,
        poles,
        rank_one,
    };
    Designer::default().design(&request, a, b, start, &mut out)?;
    Ok(out)
}

/// What a design is asked for: the method, the poles and M2's free choices.
#[derive(Debug, Clone, Copy)]
pub struct Request<'a> {
    pub method: Method,
    pub poles: &'a [Complex64],
    pub rank_one: &'a RankOneSettings,
}

/// The buffers of [`design`], reused from design to design: a redesign by any method allocates
/// nothing (issue 7). They carry no state from one design to the next, so a clone starts with
/// fresh buffers and any two compare equal.
pub struct Designer {
    placer: Placer,
    a_s: DMatrix<f64>,
    b_s: DMatrix<f64>,
    /// M2's K0 and q, from the request's [`RankOneSettings`].
    k0: DMatrix<f64>,
    q: DVector<f64>,
    placed: Design,
    matching: PoleMatching,
    spare: GainDesign,
}

/// Sized for the augmented system (9 states, 2 inputs): no design allocates.
impl Default for Designer {
    fn default() -> Self {
        Designer {
            placer: Placer::with_size(9, 2),
            a_s: DMatrix::zeros(9, 9),
            b_s: DMatrix::zeros(9, 2),
            k0: DMatrix::zeros(2, 9),
            q: DVector::zeros(2),
            placed: Design::with_size(9, 2),
            matching: PoleMatching::with_capacity(9),
            spare: GainDesign::empty(),
        }
    }
}

impl Clone for Designer {
    fn clone(&self) -> Self {
        Designer::default()
    }
}

impl std::fmt::Debug for Designer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Designer { .. }")
    }
}

impl Designer {
    /// The on-line redesign: M1 warm-started from `in_use` (M2, M2b cold), and `in_use`
    /// replaced by the new design if it passes the check; on an error `in_use` is untouched.
    pub fn redesign(
        &mut self,
        request: &Request<'_>,
        a: &StateMatrix,
        b: &InputMatrix,
        in_use: &mut GainDesign,
    ) -> Result<(), ControllerError> {
        let mut spare = std::mem::replace(&mut self.spare, GainDesign::placeholder());
        let start = match request.method {
            Method::Robust => Start::Warm(WarmStart {
                x: &in_use.x,
                v: Some(&in_use.v),
            }),
            Method::RankOne | Method::Unoptimised => Start::Cold,
        };
        let result = self.design(request, a, b, start, &mut spare);
        if result.is_ok() {
            std::mem::swap(&mut spare, in_use);
        }
        self.spare = spare;
        result
    }

    /// [`design`] into `out` (left unspecified on an error).
    pub fn design(
        &mut self,
        request: &Request<'_>,
        a: &StateMatrix,
        b: &InputMatrix,
        start: Start<'_>,
        out: &mut GainDesign,
    ) -> Result<(), ControllerError> {
        let Request {
            method,
            poles,
            rank_one,
        } = *request;
        write_design_system(a, b, &mut self.a_s, &mut self.b_s);
        let (a_s, b_s) = (&self.a_s, &self.b_s);
        let placed = &mut self.placed;
        match method {
            Method::Robust => match start {
                Start::Cold => {
                    let opts = RobustOptions::default();
                    self.placer.robust(a_s, b_s, poles, &opts, None, placed)?
                }
                Start::Warm(warm) => {
                    let opts = RobustOptions {
                        maxiter: 1,
                        ..RobustOptions::default()
                    };
                    self.placer
                        .robust(a_s, b_s, poles, &opts, Some(warm), placed)?
                }
            },
            Method::Unoptimised => self.placer.unoptimised(a_s, b_s, poles, placed)?,
            Method::RankOne => {
                rank_one.write(&mut self.k0, &mut self.q);
                self.placer
                    .rank_one(a_s, b_s, poles, &self.k0, &self.q, placed)?
            }
        };
        check(poles, placed, &mut self.matching, out)
    }
}

fn check(
    poles: &[Complex64],
    placed: &Design,
    matching: &mut PoleMatching,
    out: &mut GainDesign,
) -> Result<(), ControllerError> {
    if placed.k.shape() != (2, 9) || placed.x.shape() != (9, 9) {
        return Err(ControllerError::Rejected(format!(
            "gain has shape {:?}, expected (2, 9)",
            placed.k.shape()
        )));
    }
    if placed.k.iter().any(|v| !v.is_finite()) || !placed.kappa.is_finite() {
        return Err(ControllerError::Rejected(
            "gain or κ₂(X) is not finite".into(),
        ));
    }
    // `placed.poles` is eig(A_s − B_s K_s) of this very gain (the placement computes it from
    // K, not from X), so a second eigen-decomposition would give the same list. When the
    // placement enclosed the eigenvalues instead, its bound pairs every one with its pole.
    let pole_error = placed
        .pole_bound
        .unwrap_or_else(|| matching.max_error(&placed.poles, poles));
    if pole_error.is_nan() || pole_error > POLE_TOLERANCE {
        return Err(ControllerError::Rejected(format!(
            "closed-loop pole error {pole_error:.3e} (relative) exceeds {POLE_TOLERANCE:.0e}"
        )));
    }
    out.k_s = SMatrix::<f64, 2, 9>::from_fn(|i, j| placed.k[(i, j)]);
    out.k =
        SMatrix::<f64, 2, 9>::from_fn(|i, j| out.k_s[(i, j)] * AUGMENTED_SCALE[j] / INPUT_SCALE[i]);
    let slowest = poles.iter().map(|p| -p.re).fold(f64::INFINITY, f64::min);
    out.kappa = placed.kappa;
    out.eq25_bound = slowest / placed.kappa;
    if out.x.shape() != (9, 9) {
        out.x = DMatrix::zeros(9, 9);
    }
    out.x.copy_from(&placed.x);
    if out.v.shape() != (9, 9) {
        out.v = DMatrix::zeros(9, 9);
    }
    out.v.copy_from(&placed.v);
    out.pole_error = pole_error;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::defaults::initial_model;
    use nalgebra::SVD;
    use pole_placement::{eigenvalues, max_pole_error};

    const METHODS: [Method; 3] = [Method::Robust, Method::RankOne, Method::Unoptimised];

    fn initial() -> (StateMatrix, InputMatrix) {
        let m = initial_model().unwrap();
        (m.a0, m.b0)
    }

    fn cold(method: Method) -> GainDesign {
        let (a, b) = initial();
        design(
            method,
            &a,
            &b,
            &PAPER_POLES,
            &RankOneSettings::default(),
            Start::Cold,
        )
        .unwrap()
    }

    fn spectral_norm(m: &SMatrix<f64, 2, 9>) -> f64 {
        SVD::new(*m, false, false).singular_values.max()
    }

    fn relative(a: &Gain, b: &Gain) -> f64 {
        (a - b).norm() / b.norm()
    }

    /// Controller-spec §4: on the initial model M1 gives κ₂(X) = 3.08e4 and ‖K_s‖₂ = 5.7e3, to
    /// the rounding of the quoted digits: ±0.16 % for κ₂ (taken as ±0.5 %), ±0.9 % for ‖K_s‖₂
    /// (taken as ±1 %).
    #[test]
    fn robust_design_matches_the_reference_values() {
        let d = cold(Method::Robust);
        assert!(
            (d.kappa / 3.08e4 - 1.0).abs() <= 0.005,
            "κ₂(X) = {:.4e}",
            d.kappa
        );
        let ks = spectral_norm(&d.k_s);
        eprintln!("M1: κ₂(X) = {:.5e}, ‖K_s‖₂ = {ks:.5e}", d.kappa);
        assert!((ks / 5.7e3 - 1.0).abs() <= 0.01, "‖K_s‖₂ = {ks:.4e}");
        assert!((d.eq25_bound - 0.1 / d.kappa).abs() < 1e-18);
    }

    /// M2: κ₂ ≈ 1e9 (order of magnitude) and gains ≈ 250× M1's; M2b: κ₂ ≈ 3e5, ten times M1's.
    #[test]
    fn non_robust_designs_are_as_ill_conditioned_as_the_spec_says() {
        let m1 = cold(Method::Robust);
        let m2 = cold(Method::RankOne);
        let m2b = cold(Method::Unoptimised);
        eprintln!(
            "κ₂(X): M1 {:.4e}, M2 {:.4e}, M2b {:.4e}",
            m1.kappa, m2.kappa, m2b.kappa
        );
        // The spec's figures to the digit it quotes them with.
        assert!(
            (m2.kappa.log10() - 9.0).abs() < 0.3,
            "M2 κ₂(X) = {:.3e}",
            m2.kappa
        );
        let gain_ratio = spectral_norm(&m2.k_s) / spectral_norm(&m1.k_s);
        eprintln!("M2/M1 gain ratio {gain_ratio:.1}");
        assert!(
            (200.0..300.0).contains(&gain_ratio),
            "M2/M1 gain ratio {gain_ratio:.1}"
        );
        assert!(
            (2.5e5..3.5e5).contains(&m2b.kappa),
            "M2b κ₂(X) = {:.3e}",
            m2b.kappa
        );
        // Issue 3: on the paper's system M2's κ₂(X) is at least 100× M1's.
        assert!(
            m2.kappa >= 100.0 * m1.kappa,
            "κ₂: M1 {}, M2 {}",
            m1.kappa,
            m2.kappa
        );
        let kappa_ratio = m2b.kappa / m1.kappa;
        assert!(
            (8.0..12.0).contains(&kappa_ratio),
            "M2b/M1 κ ratio {kappa_ratio:.2}"
        );
    }

    /// K = D_u⁻¹ K_s D: every method's SI gain places the requested poles on the SI augmented
    /// system, by eigenvalues computed here rather than the design's own acceptance figure.
    #[test]
    fn every_methods_si_gain_places_the_requested_poles() {
        let (a, b) = initial();
        let (a_e, b_e) = augmented(&a, &b);
        for method in METHODS {
            let d = cold(method);
            let closed = a_e - b_e * d.k;
            let poles = eigenvalues(&DMatrix::from_column_slice(9, 9, closed.as_slice())).unwrap();
            let err = max_pole_error(&poles, &PAPER_POLES);
            eprintln!("{method:?}: SI closed-loop pole error {err:.2e}");
            // M2's eigenvectors (κ₂ ≈ 1e9) leave its computed eigenvalues good to only about
            // 1e-4 in SI coordinates (1.9e-5 measured; its characteristic polynomial is checked
            // to 1e-9 by the placement crate's tests); M1's and M2b's (κ₂ ≤ 3e5) to near
            // rounding (1.8e-13 and 1.9e-12 measured).
            let tolerance = if method == Method::RankOne {
                1e-4
            } else {
                1e-8
            };
            assert!(err < tolerance, "{method:?}: pole error {err:.3e}");
        }
    }

    /// Controller-spec §4: a warm one-sweep redesign, repeated, stays within 4e-6 (relative K)
    /// of the cold design on the initial model.
    #[test]
    fn warm_one_sweep_redesign_stays_near_the_cold_design() {
        let (a, b) = initial();
        let cold = cold(Method::Robust);
        let mut last = cold.clone();
        let mut worst: f64 = 0.0;
        for _ in 0..50 {
            last = design(
                Method::Robust,
                &a,
                &b,
                &PAPER_POLES,
                &RankOneSettings::default(),
                Start::Warm(WarmStart {
                    x: &last.x,
                    v: Some(&last.v),
                }),
            )
            .unwrap();
            let drift = relative(&last.k, &cold.k);
            worst = worst.max(drift);
            assert!(drift < 4e-6, "relative K drift {drift:.3e}");
        }
        eprintln!("warm one-sweep redesigns: worst relative K drift {worst:.3e}");
    }

    #[test]
    fn bad_inputs_are_errors_for_every_method() {
        let (a, b) = initial();
        let m2 = RankOneSettings::default();
        let mut nan_a = a;
        nan_a[(0, 1)] = f64::NAN;
        let repeated = [Complex64::new(-1.0, 0.0); 9];
        let unpaired = {
            let mut p = PAPER_POLES;
            p[5] = Complex64::new(-2.0, 2.0);
            p
        };
        let cases: [(&str, StateMatrix, InputMatrix, &[Complex64]); 5] = [
            ("NaN in A", nan_a, b, &PAPER_POLES),
            (
                "uncontrollable (B = 0)",
                a,
                InputMatrix::zeros(),
                &PAPER_POLES,
            ),
            ("repeated poles", a, b, &repeated),
            ("wrong number of poles", a, b, &PAPER_POLES[..8]),
            ("unpaired complex pole", a, b, &unpaired),
        ];
        for method in METHODS {
            for (what, a, b, poles) in &cases {
                let result = design(method, a, b, poles, &m2, Start::Cold);
                assert!(result.is_err(), "{method:?}, {what}: {result:?}");
            }
        }
        let zero_q = RankOneSettings {
            q: [0.0, 0.0],
            ..m2
        };
        assert!(design(Method::RankOne, &a, &b, &PAPER_POLES, &zero_q, Start::Cold).is_err());
        let wrong_warm = DMatrix::<f64>::zeros(3, 3);
        assert!(design(
            Method::Robust,
            &a,
            &b,
            &PAPER_POLES,
            &m2,
            Start::Warm(WarmStart::from_x(&wrong_warm))
        )
        .is_err());
    }
}
