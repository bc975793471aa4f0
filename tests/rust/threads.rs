//! Instances and threads (issue 6, item 4): 16 closed loops (a plant and a controller
//! instance each), every one toward a different command, stepped from 16 threads at once,
//! give trajectories bit-identical to the same loops flown one after another, and to all 16
//! interleaved step by step on one thread; so no two instances share state.

use ghv_system_tests::closed_loop::{first_difference, Flight, Fmus};

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");

const LOOPS: usize = 16;
const STEP: f64 = 0.01;
/// 3 s: through the command filter's fast transient and many online redesigns.
const STEPS: usize = 300;

/// Loop j's command: a fraction (j + 1)/16 of the paper's (+300 m/s, +3660 m).
fn command(j: usize) -> (f64, f64) {
    let f = (j + 1) as f64 / LOOPS as f64;
    (300.0 * f, 3660.0 * f)
}

fn start(fmus: &Fmus, j: usize) -> Flight {
    let (dv, dh) = command(j);
    Flight::start(fmus, dv, dh, STEP)
}

#[test]
#[cfg_attr(debug_assertions, ignore = "48 closed-loop runs: use --release")]
fn sixteen_threads_match_serial_and_interleaved_runs_bit_for_bit() {
    let fmus = Fmus::pack(GHV);
    let serial: Vec<Vec<Vec<f64>>> = (0..LOOPS).map(|j| start(&fmus, j).fly(STEPS)).collect();

    let threaded: Vec<Vec<Vec<f64>>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..LOOPS)
            .map(|j| {
                let fmus = &fmus;
                s.spawn(move || start(fmus, j).fly(STEPS))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });

    let mut flights: Vec<Flight> = (0..LOOPS).map(|j| start(&fmus, j)).collect();
    let mut interleaved = vec![Vec::new(); LOOPS];
    for _ in 0..STEPS {
        for (f, rows) in flights.iter_mut().zip(&mut interleaved) {
            rows.push(f.advance());
        }
    }

    for j in 0..LOOPS {
        assert_eq!(
            first_difference(&serial[j], &threaded[j]),
            None,
            "loop {j} threaded"
        );
        assert_eq!(
            first_difference(&serial[j], &interleaved[j]),
            None,
            "loop {j} interleaved"
        );
    }
    // The loops really differ, so equality above is not that of identical runs.
    assert_ne!(first_difference(&serial[0], &serial[1]), None);
}
