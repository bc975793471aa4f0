//! The uniform free-free Euler–Bernoulli beam behind eq. (3) (plant spec §4): the vehicle as a
//! thin beam from the nose (ξ = 0) to the elevon hinge at the tail (ξ = 1), modes normalised to
//! unit displacement at the hinge so that the generalized force of the hinge force P is P·1.

use std::sync::OnceLock;

/// Number of elastic modes of eq. (3).
pub const MODES: usize = 3;

/// The first three free-free modes, dimensionless (slopes are d φ̃/dξ; divide by the beam
/// length for rad/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeFreeModes {
    /// β_i L, the roots of cos β cosh β = 1.
    pub beta: [f64; MODES],
    /// σ_i = (cosh β − cos β)/(sinh β − sin β).
    pub sigma: [f64; MODES],
    /// φ̃_i'(0): hinge-normalised slope at the nose.
    pub nose_slope: [f64; MODES],
    /// φ̃_i'(1): hinge-normalised slope at the hinge.
    pub tail_slope: [f64; MODES],
}

/// The modes, computed once: they depend on no parameter.
pub fn free_free_modes() -> &'static FreeFreeModes {
    static MODES_CELL: OnceLock<FreeFreeModes> = OnceLock::new();
    MODES_CELL.get_or_init(compute_modes)
}

fn compute_modes() -> FreeFreeModes {
    let mut m = FreeFreeModes {
        beta: [0.0; MODES],
        sigma: [0.0; MODES],
        nose_slope: [0.0; MODES],
        tail_slope: [0.0; MODES],
    };
    for i in 0..MODES {
        let beta = frequency_root(i + 1);
        let sigma = (beta.cosh() - beta.cos()) / (beta.sinh() - beta.sin());
        let at_hinge = shape(beta, sigma, 1.0);
        m.beta[i] = beta;
        m.sigma[i] = sigma;
        m.nose_slope[i] = slope(beta, sigma, 0.0) / at_hinge;
        m.tail_slope[i] = slope(beta, sigma, 1.0) / at_hinge;
    }
    m
}

/// The n-th positive root of cos β cosh β = 1, written as cos β − 1/cosh β = 0 so that Newton
/// sees an O(1) function; the root lies just beside (n + ½)π.
fn frequency_root(n: usize) -> f64 {
    let mut beta = (n as f64 + 0.5) * std::f64::consts::PI;
    for _ in 0..50 {
        let g = beta.cos() - 1.0 / beta.cosh();
        let dg = -beta.sin() + beta.sinh() / (beta.cosh() * beta.cosh());
        let step = g / dg;
        beta -= step;
        if step.abs() <= 1e-15 * beta {
            break;
        }
    }
    beta
}

/// φ(ξ) = cosh βξ + cos βξ − σ (sinh βξ + sin βξ), not normalised.
pub fn shape(beta: f64, sigma: f64, xi: f64) -> f64 {
    let b = beta * xi;
    b.cosh() + b.cos() - sigma * (b.sinh() + b.sin())
}

/// dφ/dξ of [`shape`].
fn slope(beta: f64, sigma: f64, xi: f64) -> f64 {
    let b = beta * xi;
    beta * (b.sinh() - b.sin() - sigma * (b.cosh() + b.cos()))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Plant spec §4 quotes β_iL, and the slopes times L, to 7 and 5 significant digits.
    #[test]
    fn roots_and_slopes_match_the_spec() {
        let m = free_free_modes();
        let beta = [4.730041, 7.853205, 10.995608];
        let nose = [-4.6473, 7.8593, -10.9952];
        let tail = [4.6473, 7.8593, 10.9952];
        for i in 0..MODES {
            assert!((m.beta[i] - beta[i]).abs() < 1e-6, "beta {}", m.beta[i]);
            assert!(
                (m.nose_slope[i] - nose[i]).abs() < 1e-4,
                "nose {}",
                m.nose_slope[i]
            );
            assert!(
                (m.tail_slope[i] - tail[i]).abs() < 1e-4,
                "tail {}",
                m.tail_slope[i]
            );
            let residual = m.beta[i].cos() * m.beta[i].cosh() - 1.0;
            assert!(
                residual.abs() < 1e-9 * m.beta[i].cosh(),
                "residual {residual}"
            );
        }
    }

    /// ∫₀¹ φ̃² dξ is the generalized mass per unit mass (Simpson's rule, 2000 panels).
    pub(crate) fn generalized_mass_fraction(i: usize) -> f64 {
        let m = free_free_modes();
        let at_hinge = shape(m.beta[i], m.sigma[i], 1.0);
        let n = 2000;
        let h = 1.0 / n as f64;
        let f = |k: usize| (shape(m.beta[i], m.sigma[i], k as f64 * h) / at_hinge).powi(2);
        let inner: f64 = (1..n)
            .map(|k| if k % 2 == 1 { 4.0 } else { 2.0 } * f(k))
            .sum();
        (f(0) + inner + f(n)) * h / 3.0
    }

    #[test]
    fn modes_are_free_free() {
        // Free ends carry neither moment nor shear: φ'' = φ''' = 0 at both ends.
        let m = free_free_modes();
        for i in 0..MODES {
            let (b, s) = (m.beta[i], m.sigma[i]);
            for xi in [0.0_f64, 1.0] {
                let x = b * xi;
                let curvature = x.cosh() - x.cos() - s * (x.sinh() - x.sin());
                let shear = x.sinh() + x.sin() - s * (x.cosh() - x.cos());
                assert!(
                    curvature.abs() < 1e-9 * b.cosh(),
                    "φ'' at {xi}: {curvature}"
                );
                assert!(shear.abs() < 1e-9 * b.cosh(), "φ''' at {xi}: {shear}");
            }
        }
    }
}
