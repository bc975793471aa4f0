//! The paper's closed loop (plant and controller FMUs, Jacobi, fixed step) through the
//! harness's import layer, one step at a time, so a test can save, restore and compare
//! mid-flight. It sets up the flight exactly as `ghv run` does (`harness/src/run.rs`).
//!
//! Included by the reliability test binaries with `#[path]`.
#![allow(dead_code)]

use ghv_harness::connect::{self, Wiring};
use ghv_harness::fmu::{Fmu, FmuError, FmuState, Instance, StepResult};
use ghv_harness::master::{self, OutputReader};
use ghv_harness::pack;
use std::path::Path;

/// The two FMUs packed from the libraries beside the test's CLI binary.
pub struct Fmus {
    pub plant: Fmu,
    pub controller: Fmu,
    _dir: tempfile::TempDir,
}

impl Fmus {
    pub fn pack() -> Fmus {
        let dir = tempfile::tempdir().unwrap();
        let exe = Path::new(env!("CARGO_BIN_EXE_ghv-under-test"));
        let open = |p: &pack::Packable| {
            let lib = exe.with_file_name(format!("lib{}.so", p.model_identifier));
            let fmu = p.write_fmu(&lib, dir.path()).unwrap();
            Fmu::open(&fmu).unwrap()
        };
        Fmus {
            plant: open(&pack::PLANT),
            controller: open(&pack::CONTROLLER),
            _dir: dir,
        }
    }
}

/// A flight of the robust controller (method 1) toward trim + (`dv`, `dh`).
pub struct Flight {
    pub plant: Instance,
    pub controller: Instance,
    wiring: Wiring,
    p_reader: OutputReader,
    c_reader: OutputReader,
    p_row: Vec<f64>,
    c_row: Vec<f64>,
    buf: Vec<f64>,
    pub step: f64,
    /// Steps taken.
    pub k: usize,
}

/// A snapshot of both FMUs and the master's own state at a communication point.
pub struct Snapshot {
    plant: FmuState,
    controller: FmuState,
    k: usize,
    p_row: Vec<f64>,
    c_row: Vec<f64>,
}

impl Flight {
    pub fn start(fmus: &Fmus, name: &str, dv: f64, dh: f64, step: f64) -> Flight {
        let wiring = connect::wire(&fmus.plant.description, &fmus.controller.description).unwrap();
        let mut p_reader = OutputReader::new(&fmus.plant.description);
        let mut c_reader = OutputReader::new(&fmus.controller.description);
        let (mut p_row, mut c_row, mut buf) = (Vec::new(), Vec::new(), Vec::new());

        let mut plant = fmus.plant.instantiate(&format!("plant-{name}")).unwrap();
        plant.setup_experiment(None, 0.0, None).unwrap();
        plant.enter_initialization_mode().unwrap();
        plant.exit_initialization_mode().unwrap();
        p_reader.read(&plant, &mut p_row).unwrap();
        let col = |n: &str| p_row[p_reader.column(n).unwrap()];
        let (v_cmd, h_cmd) = (col("V") + dv, col("h") + dh);

        let md = &fmus.controller.description;
        let mut controller = fmus
            .controller
            .instantiate(&format!("controller-{name}"))
            .unwrap();
        controller.setup_experiment(None, 0.0, None).unwrap();
        let (vr, value) = master::settable(md, "method", "1").unwrap();
        controller.set_value(vr, &value).unwrap();
        controller.enter_initialization_mode().unwrap();
        for (n, v) in [("V_ref", v_cmd), ("h_ref", h_cmd)] {
            let (vr, value) = master::settable(md, n, &v.to_string()).unwrap();
            controller.set_value(vr, &value).unwrap();
        }
        wiring.plant_to_controller.gather(&p_row, &mut buf);
        controller
            .set_real(&wiring.plant_to_controller.vrs, &buf)
            .unwrap();
        controller.exit_initialization_mode().unwrap();
        c_reader.read(&controller, &mut c_row).unwrap();
        wiring.controller_to_plant.gather(&c_row, &mut buf);
        plant
            .set_real(&wiring.controller_to_plant.vrs, &buf)
            .unwrap();
        Flight {
            plant,
            controller,
            wiring,
            p_reader,
            c_reader,
            p_row,
            c_row,
            buf,
            step,
            k: 0,
        }
    }

    /// t_k of the current communication point.
    pub fn t(&self) -> f64 {
        self.k as f64 * self.step
    }

    /// One Jacobi step; the row of every plant and controller output after it.
    pub fn advance(&mut self) -> Vec<f64> {
        let (t, h) = (self.t(), self.step);
        for (who, s) in [
            ("plant", self.plant.do_step(t, h)),
            ("controller", self.controller.do_step(t, h)),
        ] {
            assert_eq!(s.unwrap(), StepResult::Completed, "{who} at t = {t} s");
        }
        self.k += 1;
        self.p_reader.read(&self.plant, &mut self.p_row).unwrap();
        self.c_reader
            .read(&self.controller, &mut self.c_row)
            .unwrap();
        self.connect();
        self.p_row.iter().chain(&self.c_row).copied().collect()
    }

    fn connect(&mut self) {
        let w = &self.wiring;
        w.plant_to_controller.gather(&self.p_row, &mut self.buf);
        self.controller
            .set_real(&w.plant_to_controller.vrs, &self.buf)
            .unwrap();
        w.controller_to_plant.gather(&self.c_row, &mut self.buf);
        self.plant
            .set_real(&w.controller_to_plant.vrs, &self.buf)
            .unwrap();
    }

    /// `n` steps; their rows.
    pub fn fly(&mut self, n: usize) -> Vec<Vec<f64>> {
        (0..n).map(|_| self.advance()).collect()
    }

    pub fn save(&mut self) -> Snapshot {
        Snapshot {
            plant: self.plant.get_fmu_state().unwrap(),
            controller: self.controller.get_fmu_state().unwrap(),
            k: self.k,
            p_row: self.p_row.clone(),
            c_row: self.c_row.clone(),
        }
    }

    /// Continues from `s`: both FMUs' states and the master's time and last outputs.
    pub fn restore(&mut self, s: &Snapshot) {
        self.plant.set_fmu_state(&s.plant).unwrap();
        self.controller.set_fmu_state(&s.controller).unwrap();
        self.k = s.k;
        self.p_row.clone_from(&s.p_row);
        self.c_row.clone_from(&s.c_row);
    }

    /// `s` as bytes (both FMUs' serialized states) beside the master's part.
    pub fn serialize(&self, s: &Snapshot) -> Serialized {
        Serialized {
            plant: self.plant.serialize_fmu_state(&s.plant).unwrap(),
            controller: self.controller.serialize_fmu_state(&s.controller).unwrap(),
            k: s.k,
            p_row: s.p_row.clone(),
            c_row: s.c_row.clone(),
        }
    }

    /// A snapshot of these instances from serialized bytes.
    pub fn deserialize(&mut self, s: &Serialized) -> Result<Snapshot, FmuError> {
        let plant = self.plant.de_serialize_fmu_state(&s.plant)?;
        let controller = match self.controller.de_serialize_fmu_state(&s.controller) {
            Ok(c) => c,
            Err(e) => {
                self.plant.free_fmu_state(plant)?;
                return Err(e);
            }
        };
        Ok(Snapshot {
            plant,
            controller,
            k: s.k,
            p_row: s.p_row.clone(),
            c_row: s.c_row.clone(),
        })
    }

    pub fn free(&mut self, s: Snapshot) {
        self.plant.free_fmu_state(s.plant).unwrap();
        self.controller.free_fmu_state(s.controller).unwrap();
    }
}

/// A [`Snapshot`] serialized.
#[derive(Clone)]
pub struct Serialized {
    pub plant: Vec<u8>,
    pub controller: Vec<u8>,
    k: usize,
    p_row: Vec<f64>,
    c_row: Vec<f64>,
}

/// Rows compared bit for bit: the first differing step and column, if any.
pub fn first_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> Option<(usize, usize)> {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).enumerate().find_map(|(k, (ra, rb))| {
        assert_eq!(ra.len(), rb.len());
        ra.iter()
            .zip(rb)
            .position(|(x, y)| x.to_bits() != y.to_bits())
            .map(|c| (k, c))
    })
}
