//! The calibrated parameter set (plant spec §5): `fmu-plant/params.json`, a verbatim copy of
//! `shared/model/params.json`, is the only source of every model constant.

use crate::beam::{free_free_modes, MODES};
use serde::{Deserialize, Serialize};

/// The embedded parameter file.
pub const PARAMS_JSON: &str = include_str!("../params.json");

/// Every constant of eqs. (1)–(4), SI units. Field names follow the json keys (serde names are
/// exactly the keys), so a file with a missing or unknown key is rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// μ, gravitational parameter (m³/s²), eq. (1).
    pub mu: f64,
    /// R_E, Earth radius in r = h + R_E (m), eq. (1).
    #[serde(rename = "R_E")]
    pub r_e: f64,
    /// m, vehicle mass (kg).
    pub m: f64,
    /// I_y, pitch moment of inertia (kg m²), eq. (1).
    #[serde(rename = "Iyy")]
    pub iyy: f64,
    /// c̄, mean aerodynamic chord (m), eq. (2).
    pub cbar: f64,
    /// z_T, thrust moment arm (m).
    #[serde(rename = "zT")]
    pub z_t: f64,
    /// Beam length L (m), plant spec §4.
    #[serde(rename = "L_beam")]
    pub l_beam: f64,
    /// S, reference area (m²), eq. (2).
    #[serde(rename = "S")]
    pub s: f64,
    /// Reference Mach of ΔM = Ma − Mach_ref in C_L, C_D, C_T (plant spec §3).
    #[serde(rename = "Mach_ref")]
    pub mach_ref: f64,
    /// C_L0, lift coefficient at α = δ_e = ΔM = 0, eq. (2) (plant spec §3).
    #[serde(rename = "CL0")]
    pub cl0: f64,
    /// ∂C_L/∂α (1/rad).
    #[serde(rename = "CL_a")]
    pub cl_a: f64,
    /// ∂C_L/∂δ_e (1/rad).
    #[serde(rename = "CL_de")]
    pub cl_de: f64,
    /// ∂C_L/∂Ma (1/Mach).
    #[serde(rename = "CL_M")]
    pub cl_m: f64,
    /// C_D0, drag coefficient at α = δ_e = ΔM = 0, eq. (2).
    #[serde(rename = "CD0")]
    pub cd0: f64,
    /// C_Dα, ∂C_D/∂α (1/rad).
    #[serde(rename = "CD_a")]
    pub cd_a: f64,
    /// C_Dα2, the coefficient of α² in C_D (1/rad²).
    #[serde(rename = "CD_a2")]
    pub cd_a2: f64,
    /// C_Dδ, ∂C_D/∂δ_e (1/rad).
    #[serde(rename = "CD_de")]
    pub cd_de: f64,
    /// C_Dδ2, the coefficient of δ_e² in C_D (1/rad²).
    #[serde(rename = "CD_de2")]
    pub cd_de2: f64,
    /// C_DM, ∂C_D/∂Ma (1/Mach).
    #[serde(rename = "CD_M")]
    pub cd_m: f64,
    /// c1…c8 of the thrust coefficient (Parker β1…β8 / 34 000 lbf/ft).
    #[serde(rename = "CT_poly")]
    pub ct_poly: [f64; 8],
    /// k_T, scale of the throttle-dependent part of C_T.
    #[serde(rename = "k_T")]
    pub k_thrust: f64,
    /// C_TM, ∂C_T/∂Ma (1/Mach), eq. (2): with the thrust ∝ q̄ it sets the height mode.
    #[serde(rename = "CT_M")]
    pub ct_m: f64,
    /// C_M0, pitch-moment coefficient at α = δ_e = 0, eq. (2).
    #[serde(rename = "CM0")]
    pub cm0: f64,
    /// C_Mα, ∂C_M/∂α (1/rad): positive, the vehicle is statically unstable.
    #[serde(rename = "CM_a")]
    pub cm_a: f64,
    /// C_Mα2, the coefficient of α² in C_M (1/rad²).
    #[serde(rename = "CM_a2")]
    pub cm_a2: f64,
    /// C_Mδ, ∂C_M/∂δ_e (1/rad).
    #[serde(rename = "CM_de")]
    pub cm_de: f64,
    /// C_Pδ, hinge normal-force slope (1/rad, reference S).
    #[serde(rename = "C_Pde")]
    pub c_pde: f64,
    /// k_n, scale of τ_n on the beam's nose slopes.
    pub k_n: f64,
    /// k_t, scale of τ_t on the beam's tail slopes.
    pub k_t: f64,
    /// M_i / m.
    #[serde(rename = "Mgen_frac")]
    pub mgen_frac: f64,
    /// ω_i, in-vacuo modal frequencies (rad/s), eq. (3).
    pub omega: [f64; MODES],
    /// ζ_i, modal damping ratios, eq. (3).
    pub zeta: [f64; MODES],
}

/// The parameter file's shape: each constant with its unit and provenance.
#[derive(Deserialize)]
struct ParamFile {
    parameters: serde_json::Map<String, serde_json::Value>,
}

#[derive(Deserialize)]
struct Entry {
    value: serde_json::Value,
}

/// A parameter file that does not describe a [`Params`], or describes one outside the model's
/// domain.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    #[error("parameter file: {0}")]
    Format(#[from] serde_json::Error),
    #[error("parameter file: {0}")]
    Domain(#[from] DomainError),
}

/// A constant outside the domain eqs. (1)–(4) are defined on ([`Params::check`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter {name} = {value:?} must be {must}")]
pub struct DomainError {
    /// The json key, with the entry's number for the arrays (`omega2`, `CT_c3`, as the FMU
    /// names them).
    pub name: String,
    pub value: f64,
    pub must: &'static str,
}

/// The constants that are positive by their meaning: mass, inertia, lengths, area, μ, R_E, the
/// reference Mach, the throttle scale, the modal mass fraction and frequencies.
const POSITIVE: [&str; 13] = [
    "mu",
    "R_E",
    "m",
    "Iyy",
    "cbar",
    "L_beam",
    "S",
    "Mach_ref",
    "k_T",
    "Mgen_frac",
    "omega1",
    "omega2",
    "omega3",
];

/// The damping ratios: 0 is an undamped mode, below it a mode that grows.
const NON_NEGATIVE: [&str; 3] = ["zeta1", "zeta2", "zeta3"];

impl Params {
    /// Reads a file shaped like `params.json` (`parameters.<key>.value`) and [`Self::check`]s
    /// it.
    pub fn from_json(text: &str) -> Result<Self, ParamsError> {
        let file: ParamFile = serde_json::from_str(text)?;
        let mut values = serde_json::Map::new();
        for (key, entry) in file.parameters {
            let entry: Entry = serde_json::from_value(entry)?;
            values.insert(key, entry.value);
        }
        let p: Params = serde_json::from_value(serde_json::Value::Object(values))?;
        p.check()?;
        Ok(p)
    }

    /// Whether every constant is in the domain the model is defined on, the one the FMU
    /// declares for its parameters: all finite; μ, R_E, m, I_y, c̄, L, S, Mach_ref, k_T,
    /// Mgen_frac and the modal frequencies above 0; the damping ratios not below it. A set
    /// outside it may still trim (a negative ζ changes neither the trim nor the rigid model)
    /// and then diverge, or give NaN, in every step; [`crate::trim`] refuses it first.
    pub fn check(&self) -> Result<(), DomainError> {
        for (name, value) in self.named_values() {
            let (must, inside) = if POSITIVE.contains(&name.as_str()) {
                ("finite and positive", value > 0.0)
            } else if NON_NEGATIVE.contains(&name.as_str()) {
                ("finite and not negative", value >= 0.0)
            } else {
                ("finite", true)
            };
            if !(value.is_finite() && inside) {
                return Err(DomainError { name, value, must });
            }
        }
        Ok(())
    }

    /// Every constant by its json key, arrays entry by entry under the FMU's names (`CT_c1`,
    /// `omega1`, …); a test holds the list to serde's keys, so that none is left out.
    pub(crate) fn named_values(&self) -> Vec<(String, f64)> {
        let scalars = [
            ("mu", self.mu),
            ("R_E", self.r_e),
            ("m", self.m),
            ("Iyy", self.iyy),
            ("cbar", self.cbar),
            ("zT", self.z_t),
            ("L_beam", self.l_beam),
            ("S", self.s),
            ("Mach_ref", self.mach_ref),
            ("CL0", self.cl0),
            ("CL_a", self.cl_a),
            ("CL_de", self.cl_de),
            ("CL_M", self.cl_m),
            ("CD0", self.cd0),
            ("CD_a", self.cd_a),
            ("CD_a2", self.cd_a2),
            ("CD_de", self.cd_de),
            ("CD_de2", self.cd_de2),
            ("CD_M", self.cd_m),
            ("k_T", self.k_thrust),
            ("CT_M", self.ct_m),
            ("CM0", self.cm0),
            ("CM_a", self.cm_a),
            ("CM_a2", self.cm_a2),
            ("CM_de", self.cm_de),
            ("C_Pde", self.c_pde),
            ("k_n", self.k_n),
            ("k_t", self.k_t),
            ("Mgen_frac", self.mgen_frac),
        ];
        let arrays: [(&str, &[f64]); 3] = [
            ("CT_c", &self.ct_poly),
            ("omega", &self.omega),
            ("zeta", &self.zeta),
        ];
        let mut out: Vec<(String, f64)> = scalars
            .iter()
            .map(|&(name, value)| (name.to_string(), value))
            .collect();
        for (stem, values) in arrays {
            out.extend(
                values
                    .iter()
                    .enumerate()
                    .map(|(i, &value)| (format!("{stem}{}", i + 1), value)),
            );
        }
        out
    }

    /// τ_n,i = k_n φ̃_i'(0) (rad/m), eq. (4).
    pub fn tau_n(&self) -> [f64; MODES] {
        let modes = free_free_modes();
        std::array::from_fn(|i| self.k_n * modes.nose_slope[i] / self.l_beam)
    }

    /// τ_t,i = −k_t φ̃_i'(L) (rad/m), eq. (4).
    pub fn tau_t(&self) -> [f64; MODES] {
        let modes = free_free_modes();
        std::array::from_fn(|i| -self.k_t * modes.tail_slope[i] / self.l_beam)
    }

    /// M_i = Mgen_frac · m (kg), eq. (3); the same for every mode of the uniform beam.
    pub fn modal_mass(&self) -> f64 {
        self.mgen_frac * self.m
    }
}

impl Default for Params {
    /// The embedded `params.json`.
    fn default() -> Self {
        // The embedded file is checked by `embedded_file_parses`; a failure here is a build
        // defect, not bad input.
        Params::from_json(PARAMS_JSON).expect("embedded params.json is a valid parameter file")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHARED: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/model/params.json"
    );

    #[test]
    fn embedded_file_parses() {
        let p = Params::from_json(PARAMS_JSON).unwrap();
        assert!(p.m > 0.0 && p.s > 0.0 && p.omega.iter().all(|w| *w > 0.0));
    }

    /// SHA-256 of shared/model/params.json, the calibrated parameter set of plant spec §5, as it
    /// was when fmu-plant/params.json was last copied from it.
    const SHARED_SHA256: &str = "b5b028652592691d1e2a5a22e072b53fe50ec76116b23ad14af2c791c870c52e";

    fn sha256_hex(text: &str) -> String {
        use sha2::{Digest, Sha256};
        Sha256::digest(text.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    /// Guards the calibrated copy: an edit of fmu-plant/params.json (a parameter retuned here,
    /// say) without the shared file and the spec's record being updated with it fails here, in
    /// CI too, where the shared file itself is not beside the checkout. A deliberate change of
    /// the shared set updates both files and this digest together.
    #[test]
    fn embedded_file_has_the_recorded_digest() {
        assert_eq!(sha256_hex(PARAMS_JSON), SHARED_SHA256);
    }

    #[test]
    #[ignore = "needs ../shared/model/params.json beside the checkout; scripts/test runs it where that file exists"]
    fn embedded_file_is_the_shared_one() {
        let shared =
            std::fs::read_to_string(SHARED).unwrap_or_else(|e| panic!("cannot read {SHARED}: {e}"));
        assert_eq!(
            shared, PARAMS_JSON,
            "fmu-plant/params.json differs from {SHARED}"
        );
        assert_eq!(sha256_hex(&shared), SHARED_SHA256, "{SHARED} changed");
    }

    /// The domain check reads every constant: its names are serde's keys, arrays entry by
    /// entry.
    #[test]
    fn the_domain_check_names_every_constant() {
        let p = Params::default();
        let serde_json::Value::Object(keys) = serde_json::to_value(&p).unwrap() else {
            panic!("Params is not a json object");
        };
        let mut expected: Vec<String> = Vec::new();
        for (key, value) in &keys {
            match value.as_array() {
                Some(entries) => {
                    let stem = if key == "CT_poly" { "CT_c" } else { key };
                    expected.extend((1..=entries.len()).map(|i| format!("{stem}{i}")));
                }
                None => expected.push(key.clone()),
            }
        }
        let mut named: Vec<String> = p.named_values().into_iter().map(|(n, _)| n).collect();
        expected.sort();
        named.sort();
        assert_eq!(named, expected);
    }

    /// A Monte Carlo draw that makes a damping ratio negative, a mass zero or a coefficient
    /// NaN is refused, naming it; so is a file holding one.
    #[test]
    fn constants_outside_the_domain_are_refused() {
        let d = Params::default();
        assert_eq!(d.check(), Ok(()));
        let cases = [
            (
                Params {
                    zeta: [d.zeta[0], -1e-3, d.zeta[2]],
                    ..d.clone()
                },
                "zeta2",
            ),
            (
                Params {
                    m: 0.0,
                    ..d.clone()
                },
                "m",
            ),
            (
                Params {
                    cm_a: f64::NAN,
                    ..d.clone()
                },
                "CM_a",
            ),
            (
                Params {
                    omega: [d.omega[0], d.omega[1], -40.0],
                    ..d.clone()
                },
                "omega3",
            ),
        ];
        for (p, name) in cases {
            assert_eq!(p.check().unwrap_err().name, name);
        }
        let mut file: serde_json::Value = serde_json::from_str(PARAMS_JSON).unwrap();
        file["parameters"]["zeta"]["value"][0] = serde_json::json!(-0.01);
        let err = Params::from_json(&file.to_string()).unwrap_err();
        assert!(
            matches!(err, ParamsError::Domain(ref e) if e.name == "zeta1"),
            "{err}"
        );
    }

    #[test]
    fn unknown_or_missing_keys_are_errors() {
        let mut file: serde_json::Value = serde_json::from_str(PARAMS_JSON).unwrap();
        let params = file["parameters"].as_object_mut().unwrap();
        let cl0 = params.remove("CL0").unwrap();
        let missing = file.to_string();
        assert!(Params::from_json(&missing).is_err());
        file["parameters"]["CL0"] = cl0.clone();
        file["parameters"]["CL_typo"] = cl0;
        assert!(Params::from_json(&file.to_string()).is_err());
        assert!(Params::from_json("{").is_err());
    }

    /// Plant spec §4 quotes τ_n, τ_t (rad/m, 5 digits) and M_i = m/4.
    #[test]
    fn derived_beam_quantities_match_the_spec() {
        let p = Params::default();
        let tau_n = [-0.15247, 0.25785, -0.36074];
        let tau_t = [-0.15443, -0.26117, -0.36537];
        for i in 0..MODES {
            assert!(
                (p.tau_n()[i] - tau_n[i]).abs() < 1e-5,
                "tau_n {:?}",
                p.tau_n()
            );
            assert!(
                (p.tau_t()[i] - tau_t[i]).abs() < 1e-5,
                "tau_t {:?}",
                p.tau_t()
            );
            let fraction = crate::beam::tests::generalized_mass_fraction(i);
            assert!((fraction - p.mgen_frac).abs() < 1e-9, "∫φ̃² = {fraction}");
        }
        assert!((p.modal_mass() - p.m / 4.0).abs() < 1e-9 * p.m);
    }

    #[test]
    fn serde_round_trip() {
        let p = Params::default();
        let text = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<Params>(&text).unwrap(), p);
    }
}
