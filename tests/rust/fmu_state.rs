//! FMU state of both FMUs through the harness's import layer (issue 6, item 5): a snapshot of
//! the closed loop taken at t = 100 s replays 100 → 200 s bit for bit, whether restored in
//! place or serialized and deserialized into other instances; a truncated or corrupted
//! serialized state is refused with fmi2Error naming why, and a valid one still restores.

use ghv_system_tests::closed_loop::{first_difference, Flight, Fmus};

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");

/// The paper's commands (Section VII): +300 m/s and +3660 m from the trim, 10 ms steps.
const DV: f64 = 300.0;
const DH: f64 = 3660.0;
const STEP: f64 = 0.01;

fn steps(seconds: f64) -> usize {
    (seconds / STEP).round() as usize
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a 200 s closed-loop run: use --release")]
fn state_saved_at_100_s_replays_to_200_s_bit_identically() {
    let fmus = Fmus::pack(GHV);
    let mut flight = Flight::start(&fmus, DV, DH, STEP);
    flight.fly(steps(100.0));
    let snap = flight.save();
    let bytes = flight.serialize(&snap);
    let first = flight.fly(steps(100.0));
    assert!((flight.t() - 200.0).abs() < 1e-9, "t = {}", flight.t());

    flight.restore(&snap);
    let again = flight.fly(steps(100.0));
    assert_eq!(first_difference(&first, &again), None, "restored in place");
    flight.free(snap);

    // Other instances, flying another command, continue from the serialized snapshot.
    let mut other = Flight::start(&fmus, -DV, -DH, STEP);
    other.fly(10);
    let snap = other.deserialize(&bytes).unwrap();
    other.restore(&snap);
    let replay = other.fly(steps(100.0));
    assert_eq!(first_difference(&first, &replay), None, "deserialized");
    other.free(snap);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a closed-loop run: use --release")]
fn truncated_or_corrupted_serialized_state_is_refused() {
    let fmus = Fmus::pack(GHV);
    let mut flight = Flight::start(&fmus, DV, DH, STEP);
    flight.fly(50);
    let snap = flight.save();
    let good = flight.serialize(&snap);
    let expected = flight.fly(50);
    for plant_side in [true, false] {
        let bytes = if plant_side {
            &good.plant
        } else {
            &good.controller
        };
        let mut damaged: Vec<Vec<u8>> = (0..bytes.len())
            .step_by(7)
            .map(|n| bytes[..n].to_vec())
            .collect();
        for i in (0..bytes.len()).step_by(5) {
            let mut b = bytes.clone();
            b[i] ^= 0x5a;
            damaged.push(b);
        }
        let mut longer = bytes.clone();
        longer.push(0);
        damaged.push(longer);
        for bad in damaged {
            let mut s = good.clone();
            if plant_side {
                s.plant = bad;
            } else {
                s.controller = bad;
            }
            let err = flight
                .deserialize(&s)
                .err()
                .expect("damaged state accepted");
            let text = err.to_string();
            // The envelope's reason (truncated, checksum, length, magic) is the FMU's log line.
            let named = [
                "fmi2DeSerializeFMUstate",
                "fmi2Error",
                "serialized FMU state",
            ];
            assert!(named.iter().all(|n| text.contains(n)), "{text}");
        }
    }
    // fmi2Error is sticky, but restoring a valid state is the standard's way back.
    let snap2 = flight.deserialize(&good).unwrap();
    flight.restore(&snap2);
    assert_eq!(first_difference(&expected, &flight.fly(50)), None);
    flight.free(snap2);
    flight.free(snap);
}

#[test]
fn a_state_of_one_fmu_is_refused_by_the_other() {
    let fmus = Fmus::pack(GHV);
    let mut flight = Flight::start(&fmus, DV, DH, STEP);
    let snap = flight.save();
    let mut crossed = flight.serialize(&snap);
    std::mem::swap(&mut crossed.plant, &mut crossed.controller);
    let err = flight
        .deserialize(&crossed)
        .err()
        .expect("foreign state accepted");
    assert!(err.to_string().contains("belongs to model GUID"), "{err}");
    flight.free(snap);
}

#[test]
fn a_snapshot_serves_only_the_instance_that_made_it() {
    use ghv_harness::fmu::FmuError;
    let fmus = Fmus::pack(GHV);
    let mut a = Flight::start(&fmus, DV, DH, STEP);
    let mut b = Flight::start(&fmus, DV, DH, STEP);
    let snap = a.0.plant.get_fmu_state().unwrap();
    // The pointer is another component's: refused by the master, never passed to the FMU.
    let err = b.0.plant.set_fmu_state(&snap).unwrap_err();
    assert!(matches!(err, FmuError::ForeignState { .. }), "{err}");
    assert!(err.to_string().contains("plant"), "{err}");
    assert!(b.0.plant.serialize_fmu_state(&snap).is_err());
    let err = b.0.plant.free_fmu_state(snap).unwrap_err();
    assert!(matches!(err, FmuError::ForeignState { .. }), "{err}");
    // b is untouched: it flies on as a, which started alike and was asked nothing foreign;
    // a frees the snapshot it still tracks when it goes.
    let (rows_a, rows_b) = (a.fly(10), b.fly(10));
    assert_eq!(rows_b.len(), 10);
    assert_eq!(first_difference(&rows_a, &rows_b), None);
}

// ---- the same through the C API, for what a master of its own may do ----------------------

mod raw {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;
    use std::time::{Duration, Instant};

    use fmi2_export::machine::Status;
    use fmi2_export::{Causality, VarType};
    use ghv_system_tests::fmi::{status, FmuState, Kind, Raw, Vr};

    use super::STEP;

    /// Every Real output of `kind`.
    fn outputs(kind: Kind) -> Vec<Vr> {
        let vars = kind.info().variables.iter();
        vars.filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
            .map(|v| v.vr)
            .collect()
    }

    /// An initialised instance of `kind` from its library `api`, stepped `n` times from 0.
    fn flown(kind: Kind, api: &'static ghv_system_tests::fmi::Api, n: usize) -> Raw {
        let mut raw = Raw::new_in(kind, api, "state").expect("instantiates");
        raw.initialise(|_| {});
        fly(&mut raw, 0.0, n);
        raw
    }

    /// Every output after each of `n` steps from `t0`.
    fn fly(raw: &mut Raw, t0: f64, n: usize) -> Vec<Vec<f64>> {
        let vrs = outputs(raw.kind);
        (0..n)
            .map(|k| {
                let s = raw.do_step(t0 + k as f64 * STEP, STEP);
                assert_eq!(s, Some(Status::Ok), "{:?}", raw.sink.take());
                let (s, values) = raw.get_reals(&vrs);
                assert_eq!(s, Some(Status::Ok), "{:?}", raw.sink.take());
                values
            })
            .collect()
    }

    #[test]
    fn a_handle_from_another_copy_of_the_library_is_refused_and_its_bytes_are_taken() {
        for kind in Kind::BOTH {
            let mut a = flown(kind, kind.api(), 10);
            let state = a.get_fmu_state();
            // The second copy's table of states has never heard of this handle.
            let mut b = flown(kind, kind.second_copy(), 10);
            assert_eq!(b.set_fmu_state(state), Some(Status::Error));
            let lines = b.sink.take();
            assert!(
                lines
                    .iter()
                    .any(|l| l.message.contains("not a state this FMU made")),
                "{kind:?}: {lines:?}"
            );
            // Serialized, the same state moves between the copies.
            let bytes = a.serialize_fmu_state(state);
            let mut d = flown(kind, kind.second_copy(), 3);
            let mut moved: FmuState = std::ptr::null_mut();
            // SAFETY: live component, a buffer of `bytes.len()` bytes, a valid slot.
            let s = unsafe {
                (d.api().de_serialize_fmu_state)(d.c, bytes.as_ptr(), bytes.len(), &mut moved)
            };
            assert_eq!(status(s), Some(Status::Ok), "{:?}", d.sink.take());
            assert_eq!(d.set_fmu_state(moved), Some(Status::Ok));
            let t = 10.0 * STEP;
            assert_eq!(fly(&mut d, t, 20), fly(&mut a, t, 20), "{kind:?}");
            d.free_fmu_state(moved);
            a.free_fmu_state(state);
        }
    }

    #[test]
    fn one_state_set_into_instances_on_several_threads_replays_alike() {
        const THREADS: usize = 4;
        for kind in Kind::BOTH {
            let mut a = flown(kind, kind.api(), 10);
            let state = a.get_fmu_state();
            let t = 10.0 * STEP;
            let expected = fly(&mut a, t, 30);
            // A handle is a number the FMU looks up under its lock; any thread may pass it.
            let handle = state as usize;
            // A count rather than a barrier: a thread that fails before it makes the others
            // fail too instead of waiting for it for ever.
            let ready = Arc::new(AtomicUsize::new(0));
            let flights: Vec<_> = (0..THREADS)
                .map(|_| {
                    let ready = Arc::clone(&ready);
                    std::thread::spawn(move || {
                        let mut raw = flown(kind, kind.api(), 1);
                        ready.fetch_add(1, Ordering::SeqCst);
                        let since = Instant::now();
                        while ready.load(Ordering::SeqCst) < THREADS {
                            assert!(since.elapsed() < Duration::from_secs(60), "a thread failed");
                            std::hint::spin_loop();
                        }
                        assert_eq!(raw.set_fmu_state(handle as FmuState), Some(Status::Ok));
                        fly(&mut raw, t, 30)
                    })
                })
                .collect();
            for flight in flights {
                assert_eq!(flight.join().unwrap(), expected, "{kind:?}");
            }
            a.free_fmu_state(state);
        }
    }
}
