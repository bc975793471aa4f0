//! From eigenvectors to gain: eq. (22), and the conditioning κ₂(X) of eq. (25).

use nalgebra::DMatrix;

use crate::input::OrderedPoles;
use crate::pole_spaces::InputBasis;
use crate::spectrum::singular_values;
use crate::PlaceError;

/// Real block-diagonal Λ_r (n × n) matching X's columns: the real poles on the diagonal, and for
/// a pair stored as [Re x, Im x] with x the eigenvector of a + ib the block [[a, b], [−b, a]]
/// (A [Re x, Im x] = [Re x, Im x] Λ_block).
pub(crate) fn real_lambda(poles: &OrderedPoles) -> DMatrix<f64> {
    let n = poles.len();
    let mut l = DMatrix::zeros(n, n);
    for (j, &p) in poles.real.iter().enumerate() {
        l[(j, j)] = p;
    }
    for (k, p) in poles.upper.iter().enumerate() {
        let c = poles.real.len() + 2 * k;
        l[(c, c)] = p.re;
        l[(c + 1, c + 1)] = p.re;
        l[(c, c + 1)] = p.im;
        l[(c + 1, c)] = -p.im;
    }
    l
}

/// Eq. (22): K = Z⁻¹ U0ᵀ (A − X Λ X⁻¹), so that (A − B K) X = X Λ (eq. 20) whenever every column
/// of X lies in its space S_j (eq. 21).
pub(crate) fn gain_from_eigenvectors(
    a: &DMatrix<f64>,
    basis: &InputBasis,
    x: &DMatrix<f64>,
    lambda: &DMatrix<f64>,
) -> Result<DMatrix<f64>, PlaceError> {
    let singular = || PlaceError::Numerical("eigenvector matrix X is singular".into());
    // X Λ X⁻¹ = (X⁻ᵀ (X Λ)ᵀ)ᵀ, by one LU of Xᵀ.
    let closed = x
        .transpose()
        .lu()
        .solve(&(x * lambda).transpose())
        .ok_or_else(singular)?
        .transpose();
    let k = basis
        .z
        .solve_upper_triangular(&(basis.u0.transpose() * (a - closed)))
        .ok_or_else(|| PlaceError::Numerical("Z is singular".into()))?;
    if k.iter().all(|v| v.is_finite()) {
        Ok(k)
    } else {
        Err(singular())
    }
}

/// κ₂ of X with every eigenvector scaled to unit norm. A pair's complex columns x̄, x relate to
/// [Re x, Im x] by the unitary (1/√2)[[1, 1], [−i, i]], so scaling the two real columns by
/// √2/‖x‖ gives the complex matrix's singular values. +∞ for a singular X.
pub(crate) fn kappa(x: &DMatrix<f64>, nb_real: usize) -> Result<f64, PlaceError> {
    let mut xn = x.clone();
    for j in 0..nb_real {
        let norm = xn.column(j).norm();
        xn.column_mut(j).unscale_mut(norm);
    }
    for c in (nb_real..x.ncols()).step_by(2) {
        let norm = (xn.column(c).norm_squared() + xn.column(c + 1).norm_squared()).sqrt();
        let scale = std::f64::consts::SQRT_2 / norm;
        xn.column_mut(c).scale_mut(scale);
        xn.column_mut(c + 1).scale_mut(scale);
    }
    let sv = singular_values(xn)?;
    let (max, min) = (sv.max(), sv.min());
    Ok(if min > 0.0 { max / min } else { f64::INFINITY })
}
