//! Operating limits of plant spec §9 and the bounds of a meaningful state (interfaces §1).

use fmi2_export::logging::readable;
use serde::{Deserialize, Serialize};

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

/// The ranges of the aerodynamic fits and of the calibration a flight condition is outside.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Excursions {
    pub alpha_eff: bool,
    pub mach: bool,
    pub altitude: bool,
}

/// Where a flight is, as the ranges of [`Excursions`] need it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition {
    pub alpha_eff_rad: f64,
    pub mach: f64,
    pub h_m: f64,
}

impl Excursions {
    /// The ranges `c` is outside.
    pub fn of(c: &Condition) -> Excursions {
        Excursions {
            alpha_eff: !within(c.alpha_eff_rad, ALPHA_EFF_FIT_RAD),
            mach: !within(c.mach, MACH_FIT),
            altitude: !within(c.h_m, H_FIT_M),
        }
    }

    /// Whether any range is flagged.
    pub fn any(self) -> bool {
        self != Excursions::default()
    }

    /// The ranges flagged here and not in `before`: those just left.
    pub fn since(self, before: Excursions) -> Excursions {
        Excursions {
            alpha_eff: self.alpha_eff && !before.alpha_eff,
            mach: self.mach && !before.mach,
            altitude: self.altitude && !before.altitude,
        }
    }

    /// `<value of c> <verb> <range>` for each range flagged here, joined by "; ".
    pub fn describe(self, c: &Condition, verb: &str) -> String {
        let mut said = Vec::new();
        if self.alpha_eff {
            said.push(format!(
                "alpha_eff = {:.3} deg {verb} the range of the aerodynamic fits ({} to {} deg)",
                c.alpha_eff_rad.to_degrees(),
                readable(ALPHA_EFF_FIT_RAD.0.to_degrees()),
                readable(ALPHA_EFF_FIT_RAD.1.to_degrees())
            ));
        }
        if self.mach {
            said.push(format!(
                "Mach = {:.3} {verb} the calibrated range ({} to {})",
                c.mach, MACH_FIT.0, MACH_FIT.1
            ));
        }
        if self.altitude {
            said.push(format!(
                "h = {} m {verb} the calibrated range ({} to {} m)",
                readable(c.h_m),
                readable(H_FIT_M.0),
                readable(H_FIT_M.1)
            ));
        }
        said.join("; ")
    }
}
