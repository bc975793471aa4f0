//! M1 (robust) and M2b (unoptimised) designs: eigenvectors chosen in the spaces S_j (eq. 21),
//! gain by eq. (22).

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::gain::{gain_from_eigenvectors, kappa, real_lambda};
use crate::input::{check_finite, check_multiplicity, check_system, order_poles, OrderedPoles};
use crate::pole_spaces::{numerical_rank, InputBasis, PoleSpaces};
use crate::spectrum::{eigenvalues, sorted_poles};
use crate::tits_yang::{iterate, Outcome};
use crate::{Design, PlaceError, RobustOptions};

/// M1: Kautsky–Nichols–Van Dooren with the Tits–Yang update, as scipy's
/// `place_poles(a, b, poles, method='YT', rtol, maxiter)`.
///
/// `warm`, the X of a previous design on a nearby system (same poles), replaces the initial
/// eigenvectors: the sweeps project its columns onto the new spaces S_j, so `maxiter = 1` is a
/// one-sweep redesign. With m = 1 or m = n there is no freedom to optimise and no sweep is done.
pub fn place_robust(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex64],
    opts: &RobustOptions,
    warm: Option<&DMatrix<f64>>,
) -> Result<Design, PlaceError> {
    if opts.maxiter == 0 || opts.rtol.is_nan() || opts.rtol > 1.0 {
        return Err(PlaceError::Shape(format!(
            "options need maxiter ≥ 1 and rtol ≤ 1, got {opts:?}"
        )));
    }
    if let Some(w) = warm {
        if w.shape() != a.shape() {
            return Err(PlaceError::Shape(format!(
                "warm X is {}×{}, A is {}×{}",
                w.nrows(),
                w.ncols(),
                a.nrows(),
                a.ncols()
            )));
        }
        check_finite(w, "warm X")?;
    }
    design(a, b, poles, |spaces, x| {
        if let Some(w) = warm {
            x.copy_from(w);
        }
        iterate(spaces, x, opts)
    })
}

/// M2b: the robust design stopped before its first sweep (X = normalised sums of the S_j bases).
pub fn place_unoptimised(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex64],
) -> Result<Design, PlaceError> {
    design(a, b, poles, |_, _| {
        Ok(Outcome {
            sweeps: 0,
            converged: false,
        })
    })
}

/// The common frame: checks, spaces S_j, initial X, `improve` (the sweeps, or nothing), gain.
fn design(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex64],
    improve: impl FnOnce(&PoleSpaces, &mut DMatrix<f64>) -> Result<Outcome, PlaceError>,
) -> Result<Design, PlaceError> {
    check_system(a, b)?;
    let n = a.nrows();
    let ordered = order_poles(poles, n)?;
    let basis = InputBasis::new(b)?;
    check_multiplicity(&ordered, b.ncols())?;
    if b.ncols() == n {
        return square_input(a, b, &ordered);
    }
    let spaces = PoleSpaces::new(a, &basis, &ordered)?;
    let mut x = spaces.initial_x();
    let outcome = if b.ncols() > 1 {
        improve(&spaces, &mut x)?
    } else {
        Outcome {
            sweeps: 0,
            converged: true,
        }
    };
    let kappa = kappa(&x, ordered.real.len())?;
    if kappa * n as f64 * f64::EPSILON >= 1.0 {
        // Every x_j ⟂ a left eigenvector w with wᵀB = 0 (eq. 21): singular X flags such a mode.
        return Err(uncontrollable_mode(a, b)?
            .map_or_else(|| singular_x(kappa), PlaceError::Uncontrollable));
    }
    let k = gain_from_eigenvectors(a, &basis, &x, &real_lambda(&ordered))?;
    finish(a, b, k, x, kappa, outcome)
}

fn singular_x(kappa: f64) -> PlaceError {
    PlaceError::Numerical(format!("eigenvector matrix X is singular (κ₂ = {kappa:e})"))
}

/// An eigenvalue μ of A failing the PBH test, rank [A − μI, B] < n, if there is one.
fn uncontrollable_mode(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> Result<Option<Complex64>, PlaceError> {
    let n = a.nrows();
    let m = b.ncols();
    for mu in eigenvalues(a)? {
        let mut pbh = DMatrix::<Complex64>::zeros(n, n + m);
        pbh.columns_mut(0, n)
            .copy_from(&(a.map(|v| Complex64::new(v, 0.0)) - DMatrix::identity(n, n) * mu));
        pbh.columns_mut(n, m)
            .copy_from(&b.map(|v| Complex64::new(v, 0.0)));
        if numerical_rank(pbh)? < n {
            return Ok(Some(mu));
        }
    }
    Ok(None)
}

/// m = n: B is invertible, X = I is optimal (κ₂ = 1) and K = B⁻¹ (A − Λ_r).
fn square_input(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    ordered: &OrderedPoles,
) -> Result<Design, PlaceError> {
    let n = a.nrows();
    let k = b
        .clone()
        .lu()
        .solve(&(a - real_lambda(ordered)))
        .ok_or_else(|| PlaceError::Numerical("B is singular".into()))?;
    let outcome = Outcome {
        sweeps: 0,
        converged: true,
    };
    finish(a, b, k, DMatrix::identity(n, n), 1.0, outcome)
}

/// Checks K and fills in the achieved poles eig(A − B K).
fn finish(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: DMatrix<f64>,
    x: DMatrix<f64>,
    kappa: f64,
    outcome: Outcome,
) -> Result<Design, PlaceError> {
    if !k.iter().all(|v| v.is_finite()) {
        return Err(PlaceError::Numerical("gain is not finite".into()));
    }
    let poles = sorted_poles(eigenvalues(&(a - b * &k))?);
    Ok(Design {
        kappa,
        k,
        x,
        poles,
        sweeps: outcome.sweeps,
        converged: outcome.converged,
    })
}
