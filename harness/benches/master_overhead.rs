//! The master's own cost per communication step, for `scripts/bench-master`: two instances of
//! an FMU whose step costs almost nothing (the C lag of `tests/c/lag.c`, given as
//! `GHV_LAG_FMU`), y of each connected to u of the other, stepped as `ghv run` steps its pair
//! (`run::Coupled::step`): both `fmi2DoStep`, the connected outputs read and checked finite,
//! every output read (`OutputReader`) for the row, then the inputs set.
//! Prints one line, `ghv_master_us_per_step <median over repeats>`.

use std::time::Instant;

use ghv_harness::fmu::{Fmu, Instance, StepResult};
use ghv_harness::master::{OutputReader, TimeGrid};

/// Steps per repeat and repeats (the median is printed).
const STEPS: usize = 100_000;
const REPEATS: usize = 11;
const STEP_S: f64 = 0.01;

fn started(fmu: &Fmu, name: &str, t_end: f64) -> Instance {
    let mut i = fmu.instantiate(name).expect("instantiate");
    i.setup_experiment(None, 0.0, Some(t_end)).expect("setup");
    i.enter_initialization_mode().expect("init");
    i.exit_initialization_mode().expect("init");
    i
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is taken.
    let Ok(path) = std::env::var("GHV_LAG_FMU") else {
        eprintln!("master_overhead: set GHV_LAG_FMU to the lag FMU (scripts/bench-master does)");
        return;
    };
    let fmu = Fmu::open(std::path::Path::new(&path)).expect("open lag FMU");
    let md = &fmu.description;
    let u = md.variable("u").expect("lag has u").value_reference;
    let y = md.variable("y").expect("lag has y").value_reference;
    let t_end = STEPS as f64 * STEP_S;
    let grid = TimeGrid::new(t_end, STEP_S).expect("grid");
    let mut per_step = Vec::with_capacity(REPEATS);
    for _ in 0..REPEATS {
        let mut a = started(&fmu, "a", t_end);
        let mut b = started(&fmu, "b", t_end);
        let (mut ra, mut rb) = (OutputReader::new(md), OutputReader::new(md));
        let (mut row_a, mut row_b) = (Vec::new(), Vec::new());
        let (mut ya, mut yb) = ([0.0], [0.0]);
        let begin = Instant::now();
        for k in 0..grid.n {
            let (t, t_next) = (grid.t(k), grid.t(k + 1));
            let (sa, sb) = (a.do_step(t, t_next - t), b.do_step(t, t_next - t));
            assert!(
                matches!(sa, Ok(StepResult::Completed)) && matches!(sb, Ok(StepResult::Completed))
            );
            a.get_real(&[y], &mut ya).expect("get a");
            b.get_real(&[y], &mut yb).expect("get b");
            assert!(ya[0].is_finite() && yb[0].is_finite());
            ra.read(&a, &mut row_a).expect("read a");
            rb.read(&b, &mut row_b).expect("read b");
            a.set_real(&[u], &yb).expect("set a");
            b.set_real(&[u], &ya).expect("set b");
        }
        per_step.push(begin.elapsed().as_secs_f64() / grid.n as f64);
    }
    per_step.sort_by(f64::total_cmp);
    println!("ghv_master_us_per_step {:.4}", per_step[REPEATS / 2] * 1e6);
}
