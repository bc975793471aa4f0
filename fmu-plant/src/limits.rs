//! Operating limits of plant spec §9 and the bounds of a meaningful state (interfaces §1).

const DEG: f64 = std::f64::consts::PI / 180.0;

/// δ_T ∈ [0, 1].
pub const THROTTLE_MIN: f64 = 0.0;
pub const THROTTLE_MAX: f64 = 1.0;
/// |δ_e,r| ≤ 20° (rad).
pub const ELEVON_MAX_RAD: f64 = 20.0 * DEG;
/// The aerodynamic fits are trusted for α_eff ∈ [−3°, +5°] (rad).
pub const ALPHA_EFF_FIT_RAD: (f64, f64) = (-3.0 * DEG, 5.0 * DEG);
/// The calibration holds for Mach 9 … 11.5 …
pub const MACH_FIT: (f64, f64) = (9.0, 11.5);
/// … and h = 28 … 36 km (m).
pub const H_FIT_M: (f64, f64) = (28_000.0, 36_000.0);
/// Beyond |α_r| = 30° the state is no longer a flight of this model (rad).
pub const ALPHA_MEANINGFUL_RAD: f64 = 30.0 * DEG;

/// Whether `value` lies in the closed range.
pub fn within(value: f64, (lo, hi): (f64, f64)) -> bool {
    (lo..=hi).contains(&value)
}
