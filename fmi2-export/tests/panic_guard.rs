//! A model that panics: the panic must become `fmi2Fatal` plus one log line, never unwind into
//! the C master, and leave an instance that only `fmi2FreeInstance` accepts.

mod common;

use common::*;
use fmi2_export::{
    Causality, Guid, Model, ModelError, ModelInfo, StepOutcome, Value, ValueRef, Variability,
    Variable,
};
use serde::{Deserialize, Serialize};

const OUT: ValueRef = 0;

static INFO: ModelInfo = ModelInfo {
    model_name: "Panicky",
    model_identifier: "panicky",
    guid: Guid::derived(),
    description: "Panics in every step",
    variables: &[Variable::real(
        "out",
        OUT,
        Causality::Output,
        Variability::Continuous,
        "Never computed",
    )],
    default_experiment: None,
};

#[derive(Clone, Serialize, Deserialize)]
struct Panicky;

impl Model for Panicky {
    fn info() -> &'static ModelInfo {
        &INFO
    }
    fn instantiate() -> Result<Self, ModelError> {
        Ok(Panicky)
    }
    fn compute_initial_values(&mut self) -> Result<(), ModelError> {
        Ok(())
    }
    fn get(&self, _: ValueRef) -> Result<Value, ModelError> {
        Ok(Value::Real(0.0))
    }
    fn set(&mut self, _: ValueRef, _: Value) -> Result<(), ModelError> {
        Ok(())
    }
    fn do_step(&mut self, _: f64, _: f64) -> Result<StepOutcome, ModelError> {
        let table: Vec<f64> = Vec::new();
        // An out-of-bounds index, the kind of bug the guard exists for.
        Ok(StepOutcome::Warning(format!(
            "{}",
            table[usize::from(table.is_empty())]
        )))
    }
}

fmi2_export::export_fmu!(Panicky);

#[test]
fn panic_in_do_step_is_fatal_and_then_only_free_is_accepted() {
    let s = Slave::new(fmi2_export::description::guid::<Panicky>().unwrap());
    s.initialise(0.0);
    s.expect(FATAL, s.step(0.0, 0.1), "fmi2DoStep", "panic");
    s.expect(ERROR, s.get_real(OUT).0, "fmi2GetReal", "state Fatal");
    s.expect(ERROR, unsafe { fmi2Reset(s.c) }, "fmi2Reset", "state Fatal");
    let mut saved = std::ptr::null_mut();
    let got = unsafe { fmi2GetFMUstate(s.c, &mut saved) };
    s.expect(ERROR, got, "fmi2GetFMUstate", "state Fatal");
    // Dropping the handle frees the instance, the one call a fatal instance accepts.
}
