//! The `ElasticGHV` FMU's shared library (`binaries/linux64/ElasticGHV.so`): every FMI 2.0
//! Co-Simulation symbol, exported for [`ghv_plant::fmu::Plant`] by the export layer.
// The library must be named by the FMU's modelIdentifier, which is not snake case.
#![allow(non_snake_case)]

fmi2_export::export_fmu!(ghv_plant::fmu::Plant);
