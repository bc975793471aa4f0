//! `ghv`: an FMI 2.0 Co-Simulation master for the two FMUs of ghv-fmi (and any other FMI 2.0
//! CS FMU for the platform it runs on: `linux64`, `win64`), with the paper's case, its
//! metrics, figures and claims.

#![deny(unsafe_code)]

pub mod claims;
pub mod cli;
pub mod connect;
pub mod csv;
pub mod documentation;
// Calling an FMU's C functions is the only unsafe code of the master, kept in `fmu`.
#[allow(unsafe_code)]
pub mod fmu;
pub mod info;
pub mod licenses;
pub mod master;
pub mod model_description;
pub mod pack;
pub mod paper;
pub mod platform;
pub mod plots;
pub mod run;
pub mod ssd;
pub mod ssp;
pub mod staged;
pub mod summary;
pub mod tables;
mod temporary;
pub mod text;
pub mod value;
