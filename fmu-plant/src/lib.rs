//! The elastic hypersonic vehicle of Yan, eqs. (1)-(4), calibrated per the project's plant
//! specification (`../shared/model/plant-spec.md`, beside the repository; `docs/parameters.md`
//! lists the parameters).
//!
//! Trim and linearise at the paper's initial condition (Tables I and II):
//!
//! ```
//! use ghv_plant::{linearize, params::Params, trim::trim};
//!
//! let p = Params::default();
//! let t = trim(&p, 3026.0, 30_000.0, 0.0)?;
//! println!("alpha_r = {:.4} deg, throttle = {:.4}", t.x[3].to_degrees(), t.u[0]);
//! let (a, b) = linearize::linearize(&p, &t.x, &t.u);
//! let poles = linearize::eigenvalues(&a)?;
//! assert!(poles.iter().any(|l| l.re > 2.0)); // the statically unstable short period
//! let (a5, b5) = linearize::rigid_model(&p, &t);
//! assert_eq!((a5.nrows(), b5.ncols()), (5, 2));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// The math is plain safe Rust: the FMI face's `unsafe` lives in fmi2-export alone.
#![forbid(unsafe_code)]

pub mod aero;
pub mod atmosphere;
pub mod beam;
pub mod dynamics;
pub mod fmu;
pub mod integrate;
pub mod limits;
pub mod linearize;
pub mod params;
pub mod scalar;
pub mod state;
pub mod trim;
