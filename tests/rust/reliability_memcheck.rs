//! The driver `scripts/memcheck` runs under valgrind (issue 6, item 3): cycles of instantiate,
//! initialise, closed-loop steps, get/serialize/deserialize/set/free FMU state, a refused call
//! and free, on both FMUs through their C symbols. In `cargo test` it runs a few cycles (so the
//! driver itself stays correct); `GHV_MEMCHECK_CYCLES` sets the count.

#[path = "reliability_fmi.rs"]
mod fmi;

use fmi::{Kind, Raw};
use fmi2_export::machine::Status;

const STEP: f64 = 0.01;

fn cycle(steps: usize) {
    let names = ["V", "gamma", "h", "alpha", "q"];
    let p_out: Vec<u32> = names.iter().map(|n| Kind::Plant.vr(n)).collect();
    let c_in: Vec<u32> = names.iter().map(|n| Kind::Controller.vr(n)).collect();
    let c_out = ["throttle_cmd", "elevon_cmd"].map(|n| Kind::Controller.vr(n));
    let p_in = ["throttle", "elevon"].map(|n| Kind::Plant.vr(n));

    let mut p = Raw::new(Kind::Plant, "plant").unwrap();
    p.initialise(|_| {});
    let (_, x) = p.get_reals(&p_out);
    let mut c = Raw::new(Kind::Controller, "controller").unwrap();
    c.initialise(|c| assert_eq!(c.set_reals(&c_in, &x), Some(Status::Ok)));
    for k in 0..steps {
        let t = k as f64 * STEP;
        assert_eq!(p.do_step(t, STEP), Some(Status::Ok));
        assert_eq!(c.do_step(t, STEP), Some(Status::Ok));
        let (_, x) = p.get_reals(&p_out);
        let (_, u) = c.get_reals(&c_out);
        assert_eq!(c.set_reals(&c_in, &x), Some(Status::Ok));
        assert_eq!(p.set_reals(&p_in, &u), Some(Status::Ok));
    }
    for r in [&mut p, &mut c] {
        let s = r.get_fmu_state();
        let bytes = r.serialize(s);
        let copy = r.de_serialize(&bytes).unwrap();
        assert_eq!(r.set_fmu_state(copy), Some(Status::Ok));
        // A refused state allocates nothing; the refusal's log line is freed.
        assert_eq!(
            r.de_serialize(&bytes[..bytes.len() / 2]),
            Err(Some(Status::Error))
        );
        r.free_fmu_state(copy);
        r.free_fmu_state(s);
        assert_eq!(r.get_reals(&[u32::MAX]).0, Some(Status::Error));
        r.sink.take();
    }
}

#[test]
fn instantiate_step_state_free_cycles() {
    let cycles: usize = std::env::var("GHV_MEMCHECK_CYCLES")
        .map(|s| s.parse().expect("GHV_MEMCHECK_CYCLES is a number"))
        .unwrap_or(3);
    for _ in 0..cycles {
        cycle(5);
    }
}
