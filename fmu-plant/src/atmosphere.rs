//! U.S. Standard Atmosphere 1976 below 84.852 km geopotential (plant spec §3).

use crate::scalar::Scalar;

/// r0, the Earth radius of the geopotential conversion (m).
pub const R0_M: f64 = 6_356_766.0;
/// R, specific gas constant of air (J/(kg K)).
pub const R_AIR: f64 = 287.052_87;
/// γ, ratio of specific heats.
pub const GAMMA_AIR: f64 = 1.4;
/// g0 (m/s²).
pub const G0: f64 = 9.806_65;
/// Top of the table (geopotential m); above it the last layer is extended.
pub const TOP_GEOPOTENTIAL_M: f64 = 84_852.0;
/// The top of the table as a geometric altitude (m), ≈ 86 km: the plant trims below it (and
/// the controller takes measurements below it), as both FMUs' variable tables declare.
pub const TOP_ALTITUDE_M: f64 = R0_M * TOP_GEOPOTENTIAL_M / (R0_M - TOP_GEOPOTENTIAL_M);

/// One layer: base geopotential H_b (m), lapse rate L_b (K/m), base temperature T_b (K),
/// base pressure p_b (Pa).
struct Layer {
    h_base: f64,
    lapse: f64,
    t_base: f64,
    p_base: f64,
}

const LAYERS: [Layer; 7] = [
    Layer {
        h_base: 0.0,
        lapse: -6.5e-3,
        t_base: 288.15,
        p_base: 101_325.0,
    },
    Layer {
        h_base: 11_000.0,
        lapse: 0.0,
        t_base: 216.65,
        p_base: 22_632.06,
    },
    Layer {
        h_base: 20_000.0,
        lapse: 1.0e-3,
        t_base: 216.65,
        p_base: 5_474.889,
    },
    Layer {
        h_base: 32_000.0,
        lapse: 2.8e-3,
        t_base: 228.65,
        p_base: 868.0187,
    },
    Layer {
        h_base: 47_000.0,
        lapse: 0.0,
        t_base: 270.65,
        p_base: 110.9063,
    },
    Layer {
        h_base: 51_000.0,
        lapse: -2.8e-3,
        t_base: 270.65,
        p_base: 66.93887,
    },
    Layer {
        h_base: 71_000.0,
        lapse: -2.0e-3,
        t_base: 214.65,
        p_base: 3.956420,
    },
];

/// Air at one altitude.
#[derive(Debug, Clone, Copy)]
pub struct Air<S> {
    /// T (K).
    pub temperature: S,
    /// p (Pa).
    pub pressure: S,
    /// ρ (kg/m³).
    pub density: S,
    /// a (m/s).
    pub speed_of_sound: S,
}

/// H = r0 h/(r0 + h): geometric altitude h (m) to geopotential altitude (m).
pub fn geopotential<S: Scalar>(h_m: S) -> S {
    h_m * R0_M / (h_m + R0_M)
}

/// The atmosphere at geometric altitude `h_m`. Below sea level the first layer and above
/// [`TOP_GEOPOTENTIAL_M`] the last one are extended; callers that need the table's range check
/// it themselves.
pub fn air<S: Scalar>(h_m: S) -> Air<S> {
    let big_h = geopotential(h_m);
    let layer = LAYERS
        .iter()
        .rev()
        .find(|l| big_h.re() >= l.h_base)
        .unwrap_or(&LAYERS[0]);
    let dh = big_h - layer.h_base;
    let (temperature, pressure) = if layer.lapse == 0.0 {
        let t = S::from(layer.t_base);
        (
            t,
            (dh * (-G0 / (R_AIR * layer.t_base))).exp() * layer.p_base,
        )
    } else {
        let t = dh * layer.lapse + layer.t_base;
        let ratio = t / layer.t_base;
        (t, ratio.powf(-G0 / (R_AIR * layer.lapse)) * layer.p_base)
    };
    Air {
        temperature,
        pressure,
        density: pressure / (temperature * R_AIR),
        speed_of_sound: (temperature * (GAMMA_AIR * R_AIR)).sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Reference values of plant spec §3.
    #[test]
    fn thirty_kilometres() {
        let a = air(30_000.0);
        assert!(rel(a.density, 1.84102e-2) <= 1e-5, "rho {}", a.density);
        assert!(
            rel(a.speed_of_sound, 301.709) <= 1e-5,
            "a {}",
            a.speed_of_sound
        );
        assert!(rel(a.temperature, 226.509) <= 1e-5, "T {}", a.temperature);
    }

    #[test]
    fn end_of_manoeuvre() {
        let a = air(33_660.0);
        assert!(rel(a.density, 1.0429e-2) <= 5e-5, "rho {}", a.density);
        assert!(
            rel(a.speed_of_sound, 305.87) <= 2e-5,
            "a {}",
            a.speed_of_sound
        );
    }

    /// The tabulated base pressures make p continuous across every layer boundary.
    #[test]
    fn continuous_at_layer_bases() {
        for l in &LAYERS[1..] {
            let h = l.h_base * R0_M / (R0_M - l.h_base);
            let (below, above) = (air(h * (1.0 - 1e-12)), air(h * (1.0 + 1e-12)));
            assert!(
                rel(below.pressure, above.pressure) < 1e-5,
                "p at {}",
                l.h_base
            );
            assert!(
                rel(below.temperature, above.temperature) < 1e-9,
                "T at {}",
                l.h_base
            );
            assert!(rel(above.pressure, l.p_base) < 1e-9);
        }
    }

    #[test]
    fn sea_level() {
        let a = air(0.0);
        assert_eq!(a.pressure, 101_325.0);
        assert!(rel(a.density, 1.225) < 1e-4);
    }
}
