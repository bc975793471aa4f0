//! The export tests' toy lag model as an FMU shared library, so an external master (FMPy)
//! can load the symbols with the XML that `description` writes for it.

#[path = "../tests/common/lag.rs"]
mod lag;

fmi2_export::export_fmu!(lag::Lag);
