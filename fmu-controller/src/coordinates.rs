//! Design coordinates of controller-spec §4: every design and every conditioning test works on
//! a system scaled to "engineering" units, V in 100 m/s, γ, α in deg, h in km, q in deg/s,
//! throttle unscaled, elevon in deg, so that the numbers compared are of one order.

use std::f64::consts::PI;

use nalgebra::SMatrix;

const DEG_PER_RAD: f64 = 180.0 / PI;

/// Scale of Δx = [ΔV, Δγ, Δh, Δα, Δq] (SI → design units).
pub const STATE_SCALE: [f64; 5] = [1e-2, DEG_PER_RAD, 1e-3, DEG_PER_RAD, DEG_PER_RAD];
/// Scale of the index Δz = [ΔV, Δh] and of e_I (per second): 100 m/s and km.
pub const INDEX_SCALE: [f64; 2] = [1e-2, 1e-3];
/// D_u of §4: scale of Δu = [Δδ_T, Δδ_e].
pub const INPUT_SCALE: [f64; 2] = [1.0, DEG_PER_RAD];
/// Scale of [Δx; Δz]: the state and the index, as e_I's prefix and the rows of eq. (7).
pub const STATE_INDEX_SCALE: [f64; 7] = join(STATE_SCALE, INDEX_SCALE);
/// D of §4: scale of the augmented state e = [x̃; e_I; ũ] (eq. 16).
pub const AUGMENTED_SCALE: [f64; 9] = join(STATE_INDEX_SCALE, INPUT_SCALE);
/// S of §5: scale of the regressor φ = [Δx; Δu] (also the columns of eq. 7).
pub const REGRESSOR_SCALE: [f64; 7] = join(STATE_SCALE, INPUT_SCALE);

/// `a` followed by `b` (N = A + B), so that each scale vector is written once.
const fn join<const A: usize, const B: usize, const N: usize>(
    a: [f64; A],
    b: [f64; B],
) -> [f64; N] {
    assert!(A + B == N);
    let mut out = [0.0; N];
    let mut i = 0;
    while i < N {
        out[i] = if i < A { a[i] } else { b[i - A] };
        i += 1;
    }
    out
}

/// diag(l) M diag(r)⁻¹: a linear map written in SI, re-expressed in design units (rows scaled
/// like their outputs, columns unscaled like their inputs).
pub fn rescale<const R: usize, const C: usize>(
    m: &SMatrix<f64, R, C>,
    l: &[f64; R],
    r: &[f64; C],
) -> SMatrix<f64, R, C> {
    SMatrix::from_fn(|i, j| l[i] * m[(i, j)] / r[j])
}
