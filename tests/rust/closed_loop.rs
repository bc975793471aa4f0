//! The paper's closed loop (plant and controller FMUs, Jacobi, fixed step) flown one step at a
//! time by `ghv run`'s own loop (`ghv_harness::run::Coupled`), so a test can save, restore and
//! compare mid-flight.

use ghv_harness::fmu::{Fmu, FmuError, FmuState};
use ghv_harness::pack;
use ghv_harness::platform::{cargo_library_name, HOST};
use ghv_harness::run::{Coupled, Method, Pair, Step};
use ghv_harness::summary::Case;
use std::path::Path;

/// The grid the test flights are on: the paper's 400 s (a test flies part of it).
pub const T_END_S: f64 = 400.0;

/// The two FMUs packed from the libraries beside the `ghv` binary `ghv_bin` of this build.
pub struct Fmus {
    pub plant: Fmu,
    pub controller: Fmu,
    _dir: tempfile::TempDir,
}

impl Fmus {
    pub fn pack(ghv_bin: &str) -> Fmus {
        let dir = tempfile::tempdir().unwrap();
        let exe = Path::new(ghv_bin);
        let open = |p: &pack::Packable| {
            let lib = exe.with_file_name(cargo_library_name(HOST, p.model_identifier));
            crate::assert_library_current(&lib);
            let fmu = p.write_fmu(&lib, dir.path()).unwrap();
            Fmu::open(&fmu).unwrap()
        };
        Fmus {
            plant: open(&pack::PLANT),
            controller: open(&pack::CONTROLLER),
            _dir: dir,
        }
    }

    pub fn pair(&self) -> Pair<'_> {
        Pair::new(&self.plant, &self.controller).unwrap()
    }
}

/// A flight of the robust controller (M1) toward trim + (`dv`, `dh`).
pub struct Flight(pub Coupled);

/// A snapshot of both FMUs (their inputs included) and the master's communication point.
pub struct Snapshot {
    plant: FmuState,
    controller: FmuState,
    k: usize,
}

/// A [`Snapshot`] serialized.
#[derive(Clone)]
pub struct Serialized {
    pub plant: Vec<u8>,
    pub controller: Vec<u8>,
    k: usize,
}

impl Flight {
    pub fn start(fmus: &Fmus, dv: f64, dh: f64, step: f64) -> Flight {
        let case = Case {
            v0: None,
            h0: None,
            dv,
            dh,
            t_end: T_END_S,
            step,
        };
        Flight(Coupled::start(&fmus.pair(), Method::M1, &case, &Default::default()).unwrap())
    }

    pub fn t(&self) -> f64 {
        self.0.t()
    }

    /// One Jacobi step, which must reach the next point; the row of every plant and controller
    /// output there.
    pub fn advance(&mut self) -> Vec<f64> {
        let t = self.t();
        assert_eq!(self.0.step().unwrap(), Step::Reached, "step from t = {t} s");
        self.0.row().to_vec()
    }

    /// `n` steps; their rows.
    pub fn fly(&mut self, n: usize) -> Vec<Vec<f64>> {
        (0..n).map(|_| self.advance()).collect()
    }

    pub fn save(&mut self) -> Snapshot {
        Snapshot {
            plant: self.0.plant.get_fmu_state().unwrap(),
            controller: self.0.controller.get_fmu_state().unwrap(),
            k: self.0.k(),
        }
    }

    /// Continues from `s`.
    pub fn restore(&mut self, s: &Snapshot) {
        self.0.plant.set_fmu_state(&s.plant).unwrap();
        self.0.controller.set_fmu_state(&s.controller).unwrap();
        self.0.resume_at(s.k).unwrap();
    }

    pub fn serialize(&self, s: &Snapshot) -> Serialized {
        Serialized {
            plant: self.0.plant.serialize_fmu_state(&s.plant).unwrap(),
            controller: self
                .0
                .controller
                .serialize_fmu_state(&s.controller)
                .unwrap(),
            k: s.k,
        }
    }

    /// A snapshot of these instances from serialized bytes.
    pub fn deserialize(&mut self, s: &Serialized) -> Result<Snapshot, FmuError> {
        let plant = self.0.plant.de_serialize_fmu_state(&s.plant)?;
        let controller = match self.0.controller.de_serialize_fmu_state(&s.controller) {
            Ok(c) => c,
            Err(e) => {
                self.0.plant.free_fmu_state(plant)?;
                return Err(e);
            }
        };
        Ok(Snapshot {
            plant,
            controller,
            k: s.k,
        })
    }

    pub fn free(&mut self, s: Snapshot) {
        self.0.plant.free_fmu_state(s.plant).unwrap();
        self.0.controller.free_fmu_state(s.controller).unwrap();
    }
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
