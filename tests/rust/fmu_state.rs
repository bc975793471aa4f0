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
    // b is untouched and flies on; a frees the snapshot it still tracks when it goes.
    b.fly(10);
    a.fly(10);
}
