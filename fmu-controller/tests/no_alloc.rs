//! No heap allocation in a communication step of either FMU (issue 7): a counting global
//! allocator watches `do_step` of the plant and of the controller (every method, redesigning
//! every step as by default) over steps of the paper's case, after the first steps have sized
//! whatever the models keep.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use fmi2_export::{Model, StepOutcome, Value};
use ghv_controller::fmu::Controller;
use ghv_plant::fmu::Plant;

/// Counts the allocations of the current thread while it is armed (the test harness's own
/// threads allocate when they like).
struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the thread-locals may be gone while a thread is torn down.
    let _ = ARMED.try_with(|armed| {
        if armed.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> u64 {
    COUNT.with(|c| c.set(0));
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    COUNT.with(|c| c.get())
}

fn vr<M: Model>(name: &str) -> u32 {
    M::info()
        .variable(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

fn real<M: Model>(m: &M, name: &str) -> f64 {
    match m.get(vr::<M>(name)).unwrap() {
        Value::Real(x) => x,
        other => panic!("{name}: {other:?}"),
    }
}

/// Plant and controller coupled as `ghv run` couples them, flying the paper's step command
/// with `method`, redesigning every `redesign_every` steps, until `steps` are done or the plant
/// discards a step (M2 loses control early); `check` sees the allocations of each step's two
/// `do_step` calls. Returns the controller's count of accepted designs.
fn fly(
    method: i32,
    redesign_every: i32,
    steps: usize,
    mut check: impl FnMut(usize, u64, u64),
) -> i32 {
    let mut plant = Plant::instantiate().unwrap();
    plant.compute_initial_values().unwrap();
    let mut ctrl = Controller::instantiate().unwrap();
    ctrl.set(vr::<Controller>("method"), Value::Integer(method))
        .unwrap();
    ctrl.set(
        vr::<Controller>("redesign_every"),
        Value::Integer(redesign_every),
    )
    .unwrap();
    // The paper's command: +300 m/s, +3660 m from the trim.
    let v_ref = real(&plant, "V") + 300.0;
    let h_ref = real(&plant, "h") + 3660.0;
    ctrl.set(vr::<Controller>("V_ref"), Value::Real(v_ref))
        .unwrap();
    ctrl.set(vr::<Controller>("h_ref"), Value::Real(h_ref))
        .unwrap();
    ctrl.compute_initial_values().unwrap();
    let h = 0.01;
    for k in 0..steps {
        let t = k as f64 * h;
        let mut outcome = StepOutcome::Ok;
        let p = allocations(|| {
            outcome = plant.do_step(t, h).unwrap();
        });
        // A warning (a fit's range left) carries its message for the log: the one allowed
        // allocation, once per excursion. A discard ends the flight, as in `ghv run`.
        let p = match outcome {
            StepOutcome::Ok => p,
            StepOutcome::Warning(_) => 0,
            StepOutcome::Discard(_) | StepOutcome::End(_) => break,
        };
        let c = allocations(|| {
            ctrl.do_step(t, h).unwrap();
        });
        check(k, p, c);
        for name in ["V", "gamma", "h", "alpha", "q"] {
            ctrl.set(vr::<Controller>(name), Value::Real(real(&plant, name)))
                .unwrap();
        }
        for (out, input) in [("throttle_cmd", "throttle"), ("elevon_cmd", "elevon")] {
            plant
                .set(vr::<Plant>(input), Value::Real(real(&ctrl, out)))
                .unwrap();
        }
    }
    match ctrl.get(vr::<Controller>("designs")).unwrap() {
        Value::Integer(n) => n,
        other => panic!("designs: {other:?}"),
    }
}

const STEPS: usize = 300;

/// The shortest flight of the three methods (M2, lost at about 0.8 s) still checks this many
/// steps: a flight ended at once would check none.
const FEWEST_STEPS: i32 = 50;

#[test]
fn a_plant_step_allocates_nothing() {
    for method in [1, 2, 3] {
        let mut flown = 0;
        fly(method, 1, STEPS, |k, plant, _| {
            assert_eq!(plant, 0, "plant do_step at k = {k} allocated {plant} times");
            flown += 1;
        });
        assert!(
            flown > FEWEST_STEPS,
            "method {method} flew only {flown} steps"
        );
    }
}

/// Identification, PIF law and command filter: the controller's step between redesigns.
#[test]
fn a_controller_step_without_redesign_allocates_nothing() {
    let never = STEPS as i32 + 1;
    for method in [1, 2, 3] {
        let mut flown = 0;
        let designs = fly(method, never, STEPS, |k, _, controller| {
            assert_eq!(
                controller, 0,
                "controller do_step (method {method}) at k = {k} allocated {controller} times"
            );
            flown += 1;
        });
        assert_eq!(designs, 1, "only the initial design");
        assert!(
            flown > FEWEST_STEPS,
            "method {method} flew only {flown} steps"
        );
    }
}

/// The default, a redesign every step: M1 (warm one-sweep) and M2b (cold, no sweep) redesign in
/// the buffers the controller keeps.
#[test]
fn a_controller_step_with_redesign_allocates_nothing() {
    for method in [1, 3] {
        let designs = fly(method, 1, STEPS, |k, _, controller| {
            assert_eq!(
                controller, 0,
                "controller do_step (method {method}) at k = {k} allocated {controller} times"
            );
        });
        // M2b loses control after about 2.4 s (the flight ends there); each step flown redesigns.
        assert!(designs > 200, "method {method}: {designs} designs");
    }
}

/// M2's rank-one design (cold each step: controller-Hessenberg form, Ackermann, eigenvectors by
/// inverse iteration) redesigns in the placer's buffers too. M2 loses control at about 0.8 s and
/// the plant discards a step at about 1.1 s, so the flight is short: it must still have made
/// the initial design and one at every step k ≥ 1 flown (a rejected one would show here).
#[test]
fn an_m2_controller_step_with_redesign_allocates_nothing() {
    let mut flown = 0;
    let designs = fly(2, 1, STEPS, |k, _, controller| {
        assert_eq!(
            controller, 0,
            "controller do_step (M2) at k = {k} allocated {controller} times"
        );
        flown += 1;
    });
    assert!(flown > FEWEST_STEPS, "M2 flew only {flown} steps");
    assert_eq!(designs, flown, "M2: not a design per step flown");
}

/// The counter works: the test above could fail.
#[test]
fn the_counter_sees_an_allocation() {
    let n = allocations(|| drop(std::hint::black_box(vec![1u8; 16])));
    assert_eq!(n, 1);
}
