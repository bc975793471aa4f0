//! Small-disturbance linearisation of eqs. (1)–(4): the exact complex-step Jacobian (plant spec
//! §7) and the truncated rigid model of plant spec §8.

use crate::dynamics::derivatives;
use crate::params::Params;
use crate::state::{N_INPUT, N_RIGID, N_STATE};
use crate::trim::Trim;
use nalgebra::{DMatrix, SMatrix};
use num_complex::Complex64;

/// Imaginary step: far below rounding of any term, so the derivative is exact to working
/// precision and free of cancellation.
const COMPLEX_STEP: f64 = 1e-30;
/// Francis QR iterations allowed in [`eigenvalues`].
const SCHUR_MAX_ITERATIONS: usize = 10_000;

/// The 11-state A = ∂f/∂x, B = ∂f/∂u at (x, u).
pub fn linearize(
    p: &Params,
    x: &[f64; N_STATE],
    u: &[f64; N_INPUT],
) -> (
    SMatrix<f64, N_STATE, N_STATE>,
    SMatrix<f64, N_STATE, N_INPUT>,
) {
    let xc = x.map(Complex64::from);
    let uc = u.map(Complex64::from);
    let a = complex_step_jacobian(x, |xs| derivatives(p, xs, &uc));
    let b = complex_step_jacobian(u, |us| derivatives(p, &xc, us));
    (a, b)
}

/// ∂g/∂z at `z` by the complex step: column j is Im g(z + i h e_j) / h with h =
/// [`COMPLEX_STEP`], exact to working precision for any g analytic in z (the model's
/// equations, written over [`crate::scalar::Scalar`]).
pub(crate) fn complex_step_jacobian<const N: usize, const M: usize>(
    z: &[f64; N],
    g: impl Fn(&[Complex64; N]) -> [Complex64; M],
) -> SMatrix<f64, M, N> {
    let zc = z.map(Complex64::from);
    let mut jac = SMatrix::zeros();
    for j in 0..N {
        let mut stepped = zc;
        stepped[j].im = COMPLEX_STEP;
        for (i, r) in g(&stepped).iter().enumerate() {
            jac[(i, j)] = r.im / COMPLEX_STEP;
        }
    }
    jac
}

/// One entry of the rigid model's A0 (ẋ_i per x_j) or B0 (ẋ_i per u_j), as both FMUs name
/// it: the plant's calculated parameter and the controller's initial-model parameter share
/// name, description and SI unit, so a master that copies one to the other by name copies
/// like units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidEntry {
    /// `A0_ij` or `B0_ij`, i the row, j the column, 1-based.
    pub name: &'static str,
    /// Which derivative it is, e.g. `d(dV/dt)/dgamma`.
    pub derivative: &'static str,
    /// "rigid model at the trim: " and the derivative.
    pub description: &'static str,
    /// The SI unit of ẋ_i per unit of x_j or u_j; `None` where that is 1.
    pub unit: Option<&'static str>,
}

/// A [`RigidEntry`] from its name, derivative and unit, the description written once.
macro_rules! entry {
    ($name:literal, $derivative:literal, $unit:expr) => {
        RigidEntry {
            name: $name,
            derivative: $derivative,
            description: concat!("rigid model at the trim: ", $derivative),
            unit: $unit,
        }
    };
}

/// The entries of A0 (x = [V, γ, h, α_r, q]) row by row, then those of B0 (u = [δ_T, δ_e,r]).
#[rustfmt::skip] // one entry a line reads as the table it is
pub const RIGID_ENTRIES: [RigidEntry; N_RIGID * (N_RIGID + N_INPUT)] = [
    entry!("A0_11", "d(dV/dt)/dV", Some("1/s")),
    entry!("A0_12", "d(dV/dt)/dgamma", Some("m/s^2/rad")),
    entry!("A0_13", "d(dV/dt)/dh", Some("1/s^2")),
    entry!("A0_14", "d(dV/dt)/dalpha", Some("m/s^2/rad")),
    entry!("A0_15", "d(dV/dt)/dq", Some("m/s/rad")),
    entry!("A0_21", "d(dgamma/dt)/dV", Some("rad/m")),
    entry!("A0_22", "d(dgamma/dt)/dgamma", Some("1/s")),
    entry!("A0_23", "d(dgamma/dt)/dh", Some("rad/m/s")),
    entry!("A0_24", "d(dgamma/dt)/dalpha", Some("1/s")),
    entry!("A0_25", "d(dgamma/dt)/dq", None),
    entry!("A0_31", "d(dh/dt)/dV", None),
    entry!("A0_32", "d(dh/dt)/dgamma", Some("m/s/rad")),
    entry!("A0_33", "d(dh/dt)/dh", Some("1/s")),
    entry!("A0_34", "d(dh/dt)/dalpha", Some("m/s/rad")),
    entry!("A0_35", "d(dh/dt)/dq", Some("m/rad")),
    entry!("A0_41", "d(dalpha/dt)/dV", Some("rad/m")),
    entry!("A0_42", "d(dalpha/dt)/dgamma", Some("1/s")),
    entry!("A0_43", "d(dalpha/dt)/dh", Some("rad/m/s")),
    entry!("A0_44", "d(dalpha/dt)/dalpha", Some("1/s")),
    entry!("A0_45", "d(dalpha/dt)/dq", None),
    entry!("A0_51", "d(dq/dt)/dV", Some("rad/m/s")),
    entry!("A0_52", "d(dq/dt)/dgamma", Some("1/s^2")),
    entry!("A0_53", "d(dq/dt)/dh", Some("rad/m/s^2")),
    entry!("A0_54", "d(dq/dt)/dalpha", Some("1/s^2")),
    entry!("A0_55", "d(dq/dt)/dq", Some("1/s")),
    entry!("B0_11", "d(dV/dt)/dthrottle", Some("m/s^2")),
    entry!("B0_12", "d(dV/dt)/delevon", Some("m/s^2/rad")),
    entry!("B0_21", "d(dgamma/dt)/dthrottle", Some("rad/s")),
    entry!("B0_22", "d(dgamma/dt)/delevon", Some("1/s")),
    entry!("B0_31", "d(dh/dt)/dthrottle", Some("m/s")),
    entry!("B0_32", "d(dh/dt)/delevon", Some("m/s/rad")),
    entry!("B0_41", "d(dalpha/dt)/dthrottle", Some("rad/s")),
    entry!("B0_42", "d(dalpha/dt)/delevon", Some("1/s")),
    entry!("B0_51", "d(dq/dt)/dthrottle", Some("rad/s^2")),
    entry!("B0_52", "d(dq/dt)/delevon", Some("1/s^2")),
];

/// (A, B) of the rigid model: 5×5 and 5×2, SI.
pub type RigidModel = (
    SMatrix<f64, N_RIGID, N_RIGID>,
    SMatrix<f64, N_RIGID, N_INPUT>,
);

/// The rigid model of plant spec §8: x = [V, γ, h, α_r, q], u = [δ_T, δ_e,r], elastic states
/// frozen at the trim (truncation, not residualisation).
pub fn rigid_model(p: &Params, t: &Trim) -> RigidModel {
    let (a, b) = linearize(p, &t.x, &t.u);
    (
        a.fixed_view::<N_RIGID, N_RIGID>(0, 0).into_owned(),
        b.fixed_view::<N_RIGID, N_INPUT>(0, 0).into_owned(),
    )
}

/// The QR iteration did not settle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("eigenvalues of a {0}x{0} matrix did not converge in {SCHUR_MAX_ITERATIONS} QR iterations")]
pub struct EigenError(pub usize);

/// Eigenvalues of a square matrix (e.g. the poles of Table II), by an iteration-capped real
/// Schur decomposition; conjugate pairs are both listed.
pub fn eigenvalues<const N: usize>(m: &SMatrix<f64, N, N>) -> Result<Vec<Complex64>, EigenError> {
    let dynamic = DMatrix::from_column_slice(N, N, m.as_slice());
    let schur = nalgebra::Schur::try_new(dynamic, f64::EPSILON, SCHUR_MAX_ITERATIONS)
        .ok_or(EigenError(N))?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trim::trim;

    fn paper_trim(p: &Params) -> Trim {
        trim(p, 3026.0, 30_000.0, 0.0).unwrap()
    }

    /// Pairs each reference value with the nearest unused computed one; returns the largest
    /// |Δλ|/|λ|.
    fn worst_relative_error(got: &[Complex64], want: &[Complex64]) -> f64 {
        assert_eq!(got.len(), want.len());
        let mut free: Vec<Complex64> = got.to_vec();
        want.iter().fold(0.0, |worst: f64, w| {
            let (k, d) = free
                .iter()
                .enumerate()
                .map(|(k, g)| (k, (g - w).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            free.swap_remove(k);
            worst.max(d / w.norm())
        })
    }

    fn with_conjugates(poles: &[(f64, f64)]) -> Vec<Complex64> {
        poles
            .iter()
            .flat_map(|&(re, im)| {
                let l = Complex64::new(re, im);
                if im == 0.0 {
                    vec![l]
                } else {
                    vec![l, l.conj()]
                }
            })
            .collect()
    }

    /// A number as plant spec quotes it, and half a unit of its last digit: "−9.46e-7" is
    /// −9.46e-7 ± 0.005e-7, "20.600" is 20.600 ± 0.0005, "0" an exact zero.
    fn quoted(text: &str) -> (f64, f64) {
        let (mantissa, exponent) = text.split_once('e').unwrap_or((text, "0"));
        let decimals = mantissa.split_once('.').map_or(0, |(_, f)| f.len());
        let exponent: i32 = exponent.parse().unwrap();
        let half_unit = if mantissa.trim_start_matches(['-', '0', '.']).is_empty() {
            0.0
        } else {
            0.5 * 10f64.powi(exponent - decimals as i32)
        };
        (text.parse().unwrap(), half_unit)
    }

    /// Plant spec §7, column "this model": each pole's real and imaginary parts to the digits
    /// quoted (a relative |Δλ|/|λ| would let the phugoid's real part, 4 digits below its
    /// imaginary part, change sign); and every mode but the +2.62 short-period one stable.
    #[test]
    fn open_loop_poles_match_the_spec() {
        let p = Params::default();
        let t = paper_trim(&p);
        let (a, _) = linearize(&p, &t.x, &t.u);
        // (mode, Re, Im of the Im ≥ 0 member)
        let spec = [
            ("height", "-0.00036004", "0"),
            ("phugoid", "-9.46e-7", "0.03681"),
            ("short period (unstable)", "2.6180", "0"),
            ("short period", "-2.7001", "0"),
            ("elastic 1", "-0.1990", "20.600"),
            ("elastic 2", "-0.5901", "58.800"),
            ("elastic 3", "-1.1600", "116.00"),
        ];
        let got = eigenvalues(&a).unwrap();
        // One pole per real mode, two per pair (exact conjugates of a real matrix).
        let count: usize = spec.iter().map(|m| if m.2 == "0" { 1 } else { 2 }).sum();
        assert_eq!(got.len(), count);
        for (mode, re, im) in spec {
            let ((re, d_re), (im, d_im)) = (quoted(re), quoted(im));
            let pole = got
                .iter()
                .filter(|g| g.im >= 0.0)
                .min_by(|x, y| {
                    let d = |g: &Complex64| (g - Complex64::new(re, im)).norm();
                    d(x).total_cmp(&d(y))
                })
                .unwrap();
            assert!(
                (pole.re - re).abs() <= d_re && (pole.im - im).abs() <= d_im,
                "{mode}: {pole} is not {re} ± {d_re} + ({im} ± {d_im}) i"
            );
            // Issue 2's measure besides: the quoted digits allow the phugoid's 0.03681 i
            // 1.4e-4 relative.
            let spec_pole = Complex64::new(re, im);
            let relative = (pole - spec_pole).norm() / spec_pole.norm();
            assert!(
                relative <= 1e-4,
                "{mode}: {pole} is {relative:e} from {spec_pole}"
            );
            assert!(
                mode.ends_with("(unstable)") || pole.re < 0.0,
                "{mode}: {pole}"
            );
        }
    }

    /// Plant spec §8: every quoted entry to its 6 digits; quoted zeros stay zero.
    #[test]
    fn rigid_model_matches_the_spec() {
        let p = Params::default();
        let (a, b) = rigid_model(&p, &paper_trim(&p));
        let a_spec = SMatrix::<f64, 5, 5>::from_row_slice(&[
            -3.76917e-04,
            -9.72842e+00,
            2.49407e-06,
            4.47664e+00,
            0.0, //
            2.12470e-06,
            0.0,
            -4.20777e-07,
            8.37404e-02,
            0.0, //
            0.0,
            3.02600e+03,
            0.0,
            0.0,
            0.0, //
            -2.12470e-06,
            0.0,
            4.20777e-07,
            -8.37404e-02,
            1.0, //
            -6.20281e-06,
            0.0,
            4.10442e-08,
            7.12571e+00,
            0.0,
        ]);
        let b_spec = SMatrix::<f64, 5, 2>::from_row_slice(&[
            2.40527e+01,
            1.18664e+01, //
            1.14036e-05,
            1.35744e-02, //
            0.0,
            0.0, //
            -1.14036e-05,
            -1.35744e-02, //
            3.95828e-01,
            -2.32580e+00,
        ]);
        let check = |got: &[f64], want: &[f64], name: &str| {
            let scale = want.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
            for (k, (g, w)) in got.iter().zip(want).enumerate() {
                if *w == 0.0 {
                    assert!(g.abs() <= 1e-12 * scale, "{name}[{k}] = {g}, spec 0");
                } else {
                    assert!(((g - w) / w).abs() <= 1e-4, "{name}[{k}] = {g}, spec {w}");
                }
            }
        };
        check(a.as_slice(), a_spec.as_slice(), "A");
        check(b.as_slice(), b_spec.as_slice(), "B");

        let rigid_poles = with_conjugates(&[
            (2.6279, 0.0),
            (-2.7116, 0.0),
            (-1.70e-5, 0.0360),
            (-3.542e-4, 0.0),
        ]);
        let err = worst_relative_error(&eigenvalues(&a).unwrap(), &rigid_poles);
        assert!(err <= 1e-3, "rigid poles off by {err:e}");
    }

    /// The complex step against central differences of the same right-hand side.
    #[test]
    fn jacobian_agrees_with_finite_differences() {
        let p = Params::default();
        let t = paper_trim(&p);
        let mut x = t.x;
        x[crate::state::ALPHA] += 0.01; // away from trim, where more terms are non-zero
        x[crate::state::GAMMA] += 0.01;
        let (a, _) = linearize(&p, &x, &t.u);
        for j in 0..N_STATE {
            let dxj = 1e-6 * x[j].abs().max(1e-3);
            let (mut xp, mut xm) = (x, x);
            xp[j] += dxj;
            xm[j] -= dxj;
            let (fp, fm) = (derivatives(&p, &xp, &t.u), derivatives(&p, &xm, &t.u));
            for i in 0..N_STATE {
                let fd = (fp[i] - fm[i]) / (2.0 * dxj);
                let tol = 1e-5 * a.column(j).amax().max(a.row(i).amax());
                assert!(
                    (fd - a[(i, j)]).abs() <= tol,
                    "A[{i},{j}] = {} vs fd {fd}",
                    a[(i, j)]
                );
            }
        }
    }

    #[test]
    fn eigenvalues_of_a_rotation() {
        let m = SMatrix::<f64, 2, 2>::new(0.0, -2.0, 2.0, 0.0);
        let l = eigenvalues(&m).unwrap();
        assert_eq!(
            worst_relative_error(&l, &with_conjugates(&[(0.0, 2.0)])),
            0.0
        );
    }
}
