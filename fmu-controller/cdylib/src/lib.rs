//! The `AdaptivePIF` FMU's shared library (`binaries/linux64/AdaptivePIF.so`): every FMI 2.0
//! Co-Simulation symbol, exported for [`ghv_controller::fmu::Controller`] by the export layer.

fmi2_export::export_fmu!(ghv_controller::fmu::Controller);
