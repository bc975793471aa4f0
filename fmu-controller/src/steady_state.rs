//! The steady-state map G of eqs. (7)–(9): for a constant index Δz*, the equilibrium
//! Δx* = G12 Δz*, Δu* = G22 Δz* of Δẋ = A Δx + B Δu, H Δx = Δz*.

use nalgebra::{SMatrix, SVD};
use serde::{Deserialize, Serialize};

use crate::coordinates::{rescale, REGRESSOR_SCALE, STATE_INDEX_SCALE};
use crate::{ControllerError, InputMatrix, StateMatrix};

/// Designability limit of controller-spec §5 on cond([[A, B], [H, 0]]) in design coordinates.
pub const MAX_CONDITION: f64 = 1e8;

/// H of eq. (6): Δz = [ΔV, Δh] = H Δx.
pub fn index_matrix() -> SMatrix<f64, 2, 5> {
    SMatrix::<f64, 2, 5>::from_fn(|i, j| {
        if (i, j) == (0, 0) || (i, j) == (1, 2) {
            1.0
        } else {
            0.0
        }
    })
}

/// G12 and G22 of eq. (8), the blocks the PIF law needs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// G12 (5×2): Δx* per Δz*.
    pub g12: SMatrix<f64, 5, 2>,
    /// G22 (2×2): Δu* per Δz*.
    pub g22: SMatrix<f64, 2, 2>,
}

/// [[A, B], [H, 0]] maps [Δx; Δu] to [Δẋ; Δz]: its rows scale like the state and the index,
/// its columns like the regressor.
const ROW_SCALE: [f64; 7] = STATE_INDEX_SCALE;
const COLUMN_SCALE: [f64; 7] = REGRESSOR_SCALE;

/// Singular value iterations before giving up (nalgebra would otherwise loop until converged).
const SVD_MAX_ITERATIONS: usize = 500;

impl SteadyState {
    /// G from (A, B), rejected (error) when [[A, B], [H, 0]] is not finite or its design-coordinate
    /// condition number reaches [`MAX_CONDITION`]. The inverse is taken in design coordinates,
    /// where the matrix is well scaled, and mapped back.
    ///
    /// cond₂ ≤ ‖M‖_F ‖M⁻¹‖_F (≤ 7 cond₂), and the inverse is needed anyway: when that bound is
    /// below the limit (it is ≈ 970 for the paper's initial model, against 1e8), so is cond₂,
    /// and the SVD, which costs more than the rest of G, is only made when the bound cannot
    /// tell.
    pub fn new(a: &StateMatrix, b: &InputMatrix) -> Result<Self, ControllerError> {
        let m_s = design_matrix(a, b)?;
        let g_s = m_s
            .try_inverse()
            .filter(|g| g.iter().all(|v| v.is_finite()));
        let bound = g_s.map_or(f64::INFINITY, |g| m_s.norm() * g.norm());
        // Finite factors (H ≠ 0, G checked), so the bound is a number or +∞.
        if bound >= MAX_CONDITION {
            let condition = condition_of(m_s)?;
            if condition.is_nan() || condition >= MAX_CONDITION {
                return Err(ControllerError::NotDesignable(format!(
                    "cond([[A, B], [H, 0]]) = {condition:.3e} in design coordinates (limit {MAX_CONDITION:.0e})"
                )));
            }
        }
        let g_s = g_s
            .ok_or_else(|| ControllerError::NotDesignable("[[A, B], [H, 0]] is singular".into()))?;
        // M = L⁻¹ M_s R with L, R the row and column scales, so G = M⁻¹ = R⁻¹ M_s⁻¹ L.
        let g = SMatrix::<f64, 7, 7>::from_fn(|i, j| g_s[(i, j)] * ROW_SCALE[j] / COLUMN_SCALE[i]);
        Ok(SteadyState {
            g12: g.fixed_view::<5, 2>(0, 5).into_owned(),
            g22: g.fixed_view::<2, 2>(5, 5).into_owned(),
        })
    }

    /// cond₂ of [[A, B], [H, 0]] in design coordinates, the number [`SteadyState::new`] holds
    /// below [`MAX_CONDITION`] (for the tests, which check the figure the spec states).
    #[cfg(test)]
    pub fn condition(a: &StateMatrix, b: &InputMatrix) -> Result<f64, ControllerError> {
        condition_of(design_matrix(a, b)?)
    }
}

/// [[A, B], [H, 0]] in design coordinates, refused when not finite.
fn design_matrix(a: &StateMatrix, b: &InputMatrix) -> Result<SMatrix<f64, 7, 7>, ControllerError> {
    let mut m = SMatrix::<f64, 7, 7>::zeros();
    m.fixed_view_mut::<5, 5>(0, 0).copy_from(a);
    m.fixed_view_mut::<5, 2>(0, 5).copy_from(b);
    m.fixed_view_mut::<2, 5>(5, 0).copy_from(&index_matrix());
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ControllerError::NotDesignable(
            "[[A, B], [H, 0]] has a non-finite entry".into(),
        ));
    }
    Ok(rescale(&m, &ROW_SCALE, &COLUMN_SCALE))
}

fn condition_of(m_s: SMatrix<f64, 7, 7>) -> Result<f64, ControllerError> {
    SVD::try_new_unordered(m_s, false, false, f64::EPSILON, SVD_MAX_ITERATIONS)
        .map(|svd| {
            let s = svd.singular_values;
            s.max() / s.min()
        })
        .ok_or_else(|| ControllerError::NotDesignable("SVD did not converge".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coordinates::{INPUT_SCALE, STATE_SCALE};
    use nalgebra::Vector2;

    /// A model that is well scaled in design units, given in SI.
    fn toy() -> (StateMatrix, InputMatrix) {
        let a = StateMatrix::from_fn(|i, j| {
            if i == j {
                -1.0 - i as f64
            } else if j == i + 1 {
                0.3
            } else {
                0.0
            }
        });
        let b = InputMatrix::from_fn(|i, j| if i == j || i == j + 3 { 1.0 } else { 0.1 });
        let inv = |s: &[f64]| -> Vec<f64> { s.iter().map(|v| 1.0 / v).collect() };
        let sx: [f64; 5] = inv(&STATE_SCALE).try_into().unwrap();
        let su: [f64; 2] = inv(&INPUT_SCALE).try_into().unwrap();
        (rescale(&a, &sx, &sx), rescale(&b, &sx, &su))
    }

    #[test]
    fn g_gives_an_equilibrium_with_the_commanded_index() {
        let (a, b) = toy();
        let g = SteadyState::new(&a, &b).unwrap();
        let dz = Vector2::new(300.0, 3660.0);
        let dx = g.g12 * dz;
        let du = g.g22 * dz;
        let residual = a * dx + b * du;
        assert!(residual.norm() < 1e-9 * dz.norm(), "ẋ* = {residual}");
        let z = index_matrix() * dx;
        assert!((z - dz).norm() < 1e-9 * dz.norm());
    }

    /// The Frobenius bound only short-cuts the SVD: along a family of models growing singular,
    /// G is accepted exactly when cond₂ is below the limit, including models whose bound is
    /// past the limit while cond₂ is not.
    #[test]
    fn acceptance_follows_cond2_wherever_the_bound_lies() {
        let (a, b0) = toy();
        let mut settled_by_svd = 0;
        for k in 0..80 {
            let eps = 10f64.powf(-k as f64 / 4.0);
            let mut b = b0;
            let second = b0.column(0) + b0.column(1) * eps;
            b.set_column(1, &second);
            let condition = SteadyState::condition(&a, &b).unwrap();
            let accepted = SteadyState::new(&a, &b).is_ok();
            assert_eq!(
                accepted,
                condition < MAX_CONDITION,
                "ε = {eps:e}, cond {condition:e}"
            );
            let m_s = design_matrix(&a, &b).unwrap();
            let bound = m_s
                .try_inverse()
                .map_or(f64::INFINITY, |g| m_s.norm() * g.norm());
            if accepted && bound >= MAX_CONDITION {
                settled_by_svd += 1;
            }
        }
        assert!(settled_by_svd > 0, "no model between the bound and cond₂");
    }

    #[test]
    fn singular_and_non_finite_models_are_rejected() {
        let (a, mut b) = toy();
        let zero_b = InputMatrix::zeros();
        assert!(matches!(
            SteadyState::new(&a, &zero_b),
            Err(ControllerError::NotDesignable(_))
        ));
        b[(0, 0)] = f64::NAN;
        assert!(SteadyState::new(&a, &b).is_err());
    }
}

#[cfg(test)]
mod initial_model_tests {
    use super::*;
    use crate::defaults::initial_model;

    /// Controller-spec §5: cond([[A0, B0], [H, 0]]) ≈ 830 in design coordinates.
    #[test]
    fn initial_model_is_designable_with_the_stated_condition() {
        let m = initial_model().unwrap();
        assert!(SteadyState::new(&m.a0, &m.b0).is_ok());
        let condition = SteadyState::condition(&m.a0, &m.b0).unwrap();
        assert!(
            (condition / 830.0 - 1.0).abs() < 0.05,
            "cond = {condition:.1}"
        );
    }
}
