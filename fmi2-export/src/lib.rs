//! FMI 2.0 Co-Simulation export glue shared by both FMUs of ghv-fmi.

pub mod model;

pub use model::*;
