//! The actuator limits and the ranges of the fits and the calibration (plant spec §9), which
//! the FMU warns about, and the bounds of a meaningful state (interfaces §1), at which it
//! ends the simulation (a discarded step with fmi2Terminated). Plant spec §9's operating limit |α_eff| ≤ 2° is a property of a flight,
//! not of the model: `ghv run`'s claims check and report it.

use fmi2_export::logging::{exact, readable};
use serde::{Deserialize, Serialize};

use crate::state::{ALPHA, H, N_STATE, STATE_NAMES, V};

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

/// Why `x` is no flight of this model (interfaces §1: V, h positive, |α_r| ≤ 30°, every
/// state finite), naming the variable and its value; `None` for a flight.
pub fn meaningless(x: &[f64; N_STATE]) -> Option<String> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Some(format!("{} = {} is not finite", STATE_NAMES[i], x[i]));
    }
    if x[V] <= 0.0 {
        return Some(format!("V = {} m/s is not positive", exact(x[V])));
    }
    if x[H] <= 0.0 {
        return Some(format!("h = {} m is not positive", exact(x[H])));
    }
    if x[ALPHA].abs() > ALPHA_MEANINGFUL_RAD {
        return Some(format!(
            "alpha = {} rad ({:.2} deg) is beyond ±30 deg",
            exact(x[ALPHA]),
            x[ALPHA].to_degrees()
        ));
    }
    None
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_meaningless_state_is_named_by_its_first_fault() {
        let mut x = [0.0; N_STATE];
        (x[V], x[H], x[ALPHA]) = (3026.0, 30_000.0, 29.9 * DEG);
        assert_eq!(meaningless(&x), None);
        for (k, value, why) in [
            (ALPHA, -30.1 * DEG, "alpha = -0.525"),
            (H, 0.0, "h = 0 m is not positive"),
            (V, -1.0, "V = -1 m/s is not positive"),
            (STATE_NAMES.len() - 1, f64::NAN, "= NaN is not finite"),
        ] {
            let mut bad = x;
            bad[k] = value;
            let said = meaningless(&bad).unwrap();
            assert!(said.contains(why), "{said}");
        }
    }
}
