//! The driver `scripts/memcheck` runs under valgrind (issue 6, item 3): cycles of instantiate,
//! initialise, closed-loop steps (`ghv run`'s own loop), get/serialize/deserialize/set/free FMU
//! state, a snapshot left to its instance, a refused call and free, on both FMUs through the harness's importer, which calls
//! their C symbols. In `cargo test` it runs a few cycles (so the driver itself stays correct);
//! `GHV_MEMCHECK_CYCLES` sets the count.

use ghv_harness::fmu::Instance;
use ghv_system_tests::closed_loop::{Flight, Fmus};

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");
const STEP: f64 = 0.01;

/// Everything of an FMU state's life on `inst`, then a call it refuses.
fn state_cycle(inst: &mut Instance) {
    let s = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&s).unwrap();
    let copy = inst.de_serialize_fmu_state(&bytes).unwrap();
    inst.set_fmu_state(&copy).unwrap();
    inst.free_fmu_state(copy).unwrap();
    inst.free_fmu_state(s).unwrap();
    // A snapshot never handed back is freed with the instance, not leaked.
    drop(inst.get_fmu_state().unwrap());
    // A refused state allocates nothing; the refusal's log line is freed.
    assert!(inst
        .de_serialize_fmu_state(&bytes[..bytes.len() / 2])
        .is_err());
    assert!(inst.get_real(&[u32::MAX], &mut [0.0]).is_err());
}

fn cycle(fmus: &Fmus, steps: usize) {
    let mut flight = Flight::start(fmus, 300.0, 3660.0, STEP);
    flight.fly(steps);
    state_cycle(&mut flight.0.plant);
    state_cycle(&mut flight.0.controller);
}

#[test]
fn instantiate_step_state_free_cycles() {
    let cycles: usize = std::env::var("GHV_MEMCHECK_CYCLES")
        .map(|s| s.parse().expect("GHV_MEMCHECK_CYCLES is a number"))
        .unwrap_or(3);
    let fmus = Fmus::pack(GHV);
    for _ in 0..cycles {
        cycle(&fmus, 5);
    }
}
