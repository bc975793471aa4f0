//! The paper's case (400 s at 10 ms, M1, redesign every step) three ways:
//! - `paper_case_ghv_run`: `ghv run`'s own loop (`run::Coupled::start` and `run::fly`: FMI
//!   calls, the connected outputs read and set, every output read, CSV row written and
//!   trajectory kept each step);
//! - `paper_case_fmi_loop`: the same Jacobi loop through FMI with only the connected variables;
//! - `paper_case_direct`: that loop calling the two models' safe `Model` faces, no FMI.
//!
//! The last two make the same calls in the same order, so their difference is the FMI layer
//! (C ABI, argument checks, logging plumbing) on both sides.
//!
//! Needs the FMU libraries of a release build: run `cargo build --release --workspace` first.

use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, Criterion};
use fmi2_export::{Model, Value};
use ghv_controller::fmu::Controller;
use ghv_harness::connect::{Side, CONNECTIONS};
use ghv_harness::fmu::{Fmu, Instance, StepResult};
use ghv_harness::master::TimeGrid;
use ghv_harness::pack::{self, Packable};
use ghv_harness::platform::{cargo_library_name, HOST};
use ghv_harness::run::{self, Coupled, Method, Pair};
use ghv_harness::summary::Case;
use ghv_plant::fmu::Plant;

/// The paper's case as `ghv run` flies it by default: +300 m/s, +3660 m, 400 s at 10 ms.
const CASE: Case = Case {
    v0: None,
    h0: None,
    dv: 300.0,
    dh: 3660.0,
    t_end: 400.0,
    step: 0.01,
};

/// What the loop needs of one co-simulation slave, by value reference.
trait Slave {
    fn step(&mut self, t: f64, h: f64);
    fn read(&mut self, vrs: &[u32], out: &mut [f64]);
    fn write(&mut self, vrs: &[u32], values: &[f64]);
}

impl Slave for Instance {
    fn step(&mut self, t: f64, h: f64) {
        assert!(matches!(self.do_step(t, h), Ok(StepResult::Completed)));
    }
    fn read(&mut self, vrs: &[u32], out: &mut [f64]) {
        self.get_real(vrs, out).expect("fmi2GetReal");
    }
    fn write(&mut self, vrs: &[u32], values: &[f64]) {
        self.set_real(vrs, values).expect("fmi2SetReal");
    }
}

/// A model called through its `Model` face, as the export layer would but without it.
struct Direct<M>(M);

impl<M: Model> Slave for Direct<M> {
    fn step(&mut self, t: f64, h: f64) {
        self.0.do_step(t, h).expect("do_step");
    }
    fn read(&mut self, vrs: &[u32], out: &mut [f64]) {
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = match self.0.get(vr).expect("get") {
                Value::Real(x) => x,
                other => panic!("vr {vr}: {other:?}"),
            };
        }
    }
    fn write(&mut self, vrs: &[u32], values: &[f64]) {
        for (&vr, &v) in vrs.iter().zip(values) {
            self.0.set(vr, Value::Real(v)).expect("set");
        }
    }
}

/// Value references of the connections, (plant outputs, controller inputs, controller
/// outputs, plant inputs), from the models' own tables (the XML is generated from them).
struct Wires {
    p_out: Vec<u32>,
    c_in: Vec<u32>,
    c_out: Vec<u32>,
    p_in: Vec<u32>,
}

fn vr<M: Model>(name: &str) -> u32 {
    M::info()
        .variable(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

fn wires() -> Wires {
    let mut w = Wires {
        p_out: vec![],
        c_in: vec![],
        c_out: vec![],
        p_in: vec![],
    };
    for (from, out, input) in CONNECTIONS {
        match from {
            Side::Plant => {
                w.p_out.push(vr::<Plant>(out));
                w.c_in.push(vr::<Controller>(input));
            }
            Side::Controller => {
                w.c_out.push(vr::<Controller>(out));
                w.p_in.push(vr::<Plant>(input));
            }
        }
    }
    w
}

/// The Jacobi loop of `ghv run` (harness README, "Master scheme") over initialised slaves.
fn fly(plant: &mut impl Slave, controller: &mut impl Slave, w: &Wires) -> f64 {
    let grid = TimeGrid::new(CASE.t_end, CASE.step).expect("grid");
    let mut to_c = vec![0.0; w.c_in.len()];
    let mut to_p = vec![0.0; w.p_in.len()];
    for k in 0..grid.n {
        let (t, t_next) = (grid.t(k), grid.t(k + 1));
        plant.step(t, t_next - t);
        controller.step(t, t_next - t);
        plant.read(&w.p_out, &mut to_c);
        controller.read(&w.c_out, &mut to_p);
        controller.write(&w.c_in, &to_c);
        plant.write(&w.p_in, &to_p);
    }
    to_c[0]
}

/// Both models initialised as `ghv run` does: plant first; the controller gets method,
/// V_ref, h_ref and the plant's outputs; then the plant gets the first commands.
fn direct_pair(w: &Wires) -> (Direct<Plant>, Direct<Controller>) {
    let mut plant = Direct(Plant::instantiate().expect("plant"));
    plant.0.compute_initial_values().expect("plant init");
    let mut controller = Direct(Controller::instantiate().expect("controller"));
    let mut y = vec![0.0; w.p_out.len()];
    plant.read(&w.p_out, &mut y);
    controller
        .0
        .set(
            vr::<Controller>("method"),
            Value::Integer(Method::M1.parameter()),
        )
        .expect("method");
    controller.write(
        &[vr::<Controller>("V_ref"), vr::<Controller>("h_ref")],
        &[y[0] + CASE.dv, y[2] + CASE.dh],
    );
    controller.write(&w.c_in, &y);
    controller
        .0
        .compute_initial_values()
        .expect("controller init");
    let mut u = vec![0.0; w.p_in.len()];
    controller.read(&w.c_out, &mut u);
    plant.write(&w.p_in, &u);
    (plant, controller)
}

/// The same initialisation through FMI.
fn fmi_pair(plant_fmu: &Fmu, controller_fmu: &Fmu, w: &Wires) -> (Instance, Instance) {
    let mut plant = plant_fmu.instantiate("plant").expect("plant");
    plant
        .setup_experiment(None, 0.0, Some(CASE.t_end))
        .expect("setup");
    plant.enter_initialization_mode().expect("init");
    plant.exit_initialization_mode().expect("init");
    let mut y = vec![0.0; w.p_out.len()];
    plant.read(&w.p_out, &mut y);
    let mut controller = controller_fmu
        .instantiate("controller")
        .expect("controller");
    controller
        .setup_experiment(None, 0.0, Some(CASE.t_end))
        .expect("setup");
    controller
        .set_integer(&[vr::<Controller>("method")], &[Method::M1.parameter()])
        .expect("method");
    controller.enter_initialization_mode().expect("init");
    controller.write(
        &[vr::<Controller>("V_ref"), vr::<Controller>("h_ref")],
        &[y[0] + CASE.dv, y[2] + CASE.dh],
    );
    controller.write(&w.c_in, &y);
    controller.exit_initialization_mode().expect("init");
    let mut u = vec![0.0; w.p_in.len()];
    controller.read(&w.c_out, &mut u);
    plant.write(&w.p_in, &u);
    (plant, controller)
}

/// Packs this build's FMU: its library sits in the release folder above the bench binary.
fn packed(p: &Packable, dir: &Path) -> Fmu {
    let exe = std::env::current_exe().expect("bench path");
    let release: PathBuf = exe
        .ancestors()
        .nth(2)
        .expect("target/release")
        .to_path_buf();
    let lib = release.join(cargo_library_name(HOST, p.model_identifier));
    let path = p
        .write_fmu(&lib, dir)
        .unwrap_or_else(|e| panic!("{e} (run `cargo build --release --workspace` first)"));
    Fmu::open(&path).expect("open FMU")
}

fn paper_case(c: &mut Criterion) {
    let w = wires();
    let tmp = tempfile::tempdir().expect("temporary folder");
    let plant_fmu = packed(&pack::PLANT, tmp.path());
    let controller_fmu = packed(&pack::CONTROLLER, tmp.path());
    let pair = Pair::new(&plant_fmu, &controller_fmu).expect("pair");
    let csv = tmp.path().join("M1.csv");
    let bar = indicatif::ProgressBar::hidden();

    // The direct and FMI loops must fly the same flight.
    let (mut p, mut q) = direct_pair(&w);
    let direct_v = fly(&mut p, &mut q, &w);
    let (mut p, mut q) = fmi_pair(&plant_fmu, &controller_fmu, &w);
    let fmi_v = fly(&mut p, &mut q, &w);
    assert_eq!(
        direct_v.to_bits(),
        fmi_v.to_bits(),
        "direct and FMI flights differ"
    );

    let mut g = c.benchmark_group("paper_case_400s_m1");
    g.sample_size(10);
    g.bench_function("paper_case_ghv_run", |b| {
        b.iter(|| {
            let started =
                Coupled::start(&pair, Method::M1, &CASE, &Default::default()).expect("start");
            let f = run::fly(started, pair.column_names(), &csv, &bar).expect("flight");
            assert!(f.outcome.lost_control.is_none());
        })
    });
    g.bench_function("paper_case_fmi_loop", |b| {
        b.iter_batched(
            || fmi_pair(&plant_fmu, &controller_fmu, &w),
            |(mut p, mut q)| fly(&mut p, &mut q, &w),
            criterion::BatchSize::PerIteration,
        )
    });
    g.bench_function("paper_case_direct", |b| {
        b.iter_batched(
            || direct_pair(&w),
            |(mut p, mut q)| fly(&mut p, &mut q, &w),
            criterion::BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group!(benches, paper_case);
criterion_main!(benches);
