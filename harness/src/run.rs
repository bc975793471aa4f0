//! `ghv run`: the paper's case flown by the plant and controller FMUs coupled through
//! [`crate::connect`], fixed-step Jacobi: at each communication point t_k = k·h both FMUs'
//! outputs are read, every input is set, then both step to t_{k+1}.

use crate::connect::{self, Wiring};
use crate::csv::{CsvError, CsvWriter};
use crate::fmu::{Fmu, FmuError, Instance, StepResult, Value};
use crate::master::{self, OutputReader, SimError, TimeGrid};
use crate::summary::{Case, Commands, Outcome, Trajectory};
use indicatif::ProgressBar;
use std::path::Path;
use std::time::Instant;

/// |α_r| beyond this is a lost vehicle, whatever the plant says (rad; 10°).
pub const ALPHA_LIMIT_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The controller's design method (its Integer parameter `method`, interfaces §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Method {
    /// Robust pole assignment (KNV/Tits–Yang).
    M1,
    /// Non-robust rank-one assignment.
    M2,
    /// KNV stopped before its first sweep.
    M2b,
}

impl Method {
    /// Name of its CSV file and `summary.json` entry.
    pub fn label(self) -> &'static str {
        match self {
            Method::M1 => "M1",
            Method::M2 => "M2",
            Method::M2b => "M2b",
        }
    }

    /// The controller's `method` parameter value.
    pub fn parameter(self) -> i32 {
        match self {
            Method::M1 => 1,
            Method::M2 => 2,
            Method::M2b => 3,
        }
    }

    /// `method` in `summary.json`.
    pub fn description(self) -> &'static str {
        match self {
            Method::M1 => "robust",
            Method::M2 => "rank-one",
            Method::M2b => "unoptimised",
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Fmu(#[from] FmuError),
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Connect(#[from] connect::ConnectError),
    #[error("the controller's `method` is chosen by --method, not by --set")]
    MethodSet,
    /// Failed before the flight's CSV was created (instantiation, parameters, initialisation).
    #[error(transparent)]
    Start(Box<RunError>),
}

/// One flown run.
pub struct Flight {
    pub method: Method,
    pub trajectory: Trajectory,
    pub outcome: Outcome,
    pub commands: Commands,
}

/// The two FMUs, checked against each other.
pub struct Pair<'a> {
    pub plant: &'a Fmu,
    pub controller: &'a Fmu,
    pub wiring: Wiring,
    plant_columns: OutputReader,
    controller_columns: OutputReader,
}

impl<'a> Pair<'a> {
    /// Checks the connections and that the controller has the `method`, `V_ref`, `h_ref` the
    /// case sets.
    pub fn new(plant: &'a Fmu, controller: &'a Fmu) -> Result<Self, RunError> {
        let wiring = connect::wire(&plant.description, &controller.description)?;
        for (name, text) in [("method", "1"), ("V_ref", "0"), ("h_ref", "0")] {
            master::settable(&controller.description, name, text)?;
        }
        let plant_columns = OutputReader::new(&plant.description);
        let controller_columns = OutputReader::new(&controller.description);
        plant_columns.warn_unrecorded(&plant.description.model_identifier);
        controller_columns.warn_unrecorded(&controller.description.model_identifier);
        Ok(Pair {
            plant,
            controller,
            wiring,
            plant_columns,
            controller_columns,
        })
    }

    /// The controller parameters `sets` (name, value text) resolved to value references and
    /// values: an unknown, unsettable or mistyped name, or `method` (which `--method` chooses),
    /// is an error before anything is flown or written.
    pub fn controller_assignments(
        &self,
        sets: &[(String, String)],
    ) -> Result<Vec<(u32, Value)>, RunError> {
        if sets.iter().any(|(name, _)| name == "method") {
            return Err(RunError::MethodSet);
        }
        sets.iter()
            .map(|(name, text)| Ok(master::settable(&self.controller.description, name, text)?))
            .collect()
    }

    /// Columns of a row after `t`: every plant output, then every controller output (a name the
    /// plant already uses gets the controller's model identifier as prefix).
    pub fn column_names(&self) -> Vec<String> {
        let mut names = self.plant_columns.names.clone();
        for n in &self.controller_columns.names {
            if names.contains(n) {
                names.push(format!(
                    "{}.{n}",
                    self.controller.description.model_identifier
                ));
            } else {
                names.push(n.clone());
            }
        }
        names
    }
}

fn plant_value(reader: &OutputReader, row: &[f64], name: &str) -> f64 {
    reader.column(name).map_or(f64::NAN, |c| row[c])
}

/// Flies `case` with `method` from the plant's trim at t = 0, writing every row to `csv` as it
/// goes. Losing control (a step that the plant or controller discards or fails, or
/// |α_r| > [`ALPHA_LIMIT_RAD`]) ends the flight with `lost_control` set; other failures
/// (setting up, reading outputs, writing) are errors.
pub fn fly(
    pair: &Pair,
    method: Method,
    case: &Case,
    sets: &[(String, String)],
    csv: &Path,
    progress: &ProgressBar,
) -> Result<Flight, RunError> {
    let started = Instant::now();
    let grid = TimeGrid::new(case.t_end, case.step)?;
    let mut p_reader = OutputReader::new(&pair.plant.description);
    let mut c_reader = OutputReader::new(&pair.controller.description);
    let Started {
        mut plant,
        mut controller,
        mut p_row,
        mut c_row,
        mut buf,
        commands,
    } = start(pair, method, case, sets, &mut p_reader, &mut c_reader)
        .map_err(|e| RunError::Start(Box::new(e)))?;
    let links = &pair.wiring;

    // Created once both FMUs are initialised: one that refuses its parameters leaves the
    // results of an earlier run as they were.
    let names = pair.column_names();
    let mut writer = CsvWriter::create(csv, "t", &names)?;
    let mut trajectory = Trajectory::new(names);
    let mut row = Vec::new();
    let mut record = |t: f64, p: &[f64], c: &[f64]| -> Result<(), CsvError> {
        row.clear();
        row.extend(p.iter().chain(c));
        trajectory.push(t, &row);
        writer.write_row(t, &row)
    };
    record(0.0, &p_row, &c_row)?;
    let alpha_col = p_reader.column("alpha");
    let mut lost_control = None;
    let mut t_reached = 0.0;
    progress.set_length(grid.n as u64);
    progress.set_position(0);
    for k in 0..grid.n {
        let (t, t_next) = (grid.t(k), grid.t(k + 1));
        master::check_interrupt(t)?;
        let h = t_next - t;
        let plant_step = plant.do_step(t, h);
        let controller_step = controller.do_step(t, h);
        if let Some(why) = step_failure("plant", t, plant_step)
            .or_else(|| step_failure("controller", t, controller_step))
        {
            lost_control = Some(why);
            break;
        }
        p_reader.read(&plant, &mut p_row)?;
        c_reader.read(&controller, &mut c_row)?;
        record(t_next, &p_row, &c_row)?;
        t_reached = t_next;
        if let Some(alpha) = alpha_col.map(|c| p_row[c]) {
            if alpha.abs() > ALPHA_LIMIT_RAD || !alpha.is_finite() {
                lost_control = Some(format!(
                    "|alpha| reached {:.2} deg, beyond the {:.0} deg limit, at t = {t_next} s",
                    alpha.abs().to_degrees(),
                    ALPHA_LIMIT_RAD.to_degrees()
                ));
                break;
            }
        }
        // An FMU refusing an input (fmi2Error, e.g. outside its declared range) ends the
        // flight like a failed step: it is the FMU's verdict on the state of the loop.
        links.plant_to_controller.gather(&p_row, &mut buf);
        let to_controller = controller.set_real(&links.plant_to_controller.vrs, &buf);
        links.controller_to_plant.gather(&c_row, &mut buf);
        let to_plant = plant.set_real(&links.controller_to_plant.vrs, &buf);
        if let Some(why) = input_refusal("plant", t_next, to_plant)
            .or_else(|| input_refusal("controller", t_next, to_controller))
        {
            lost_control = Some(why);
            break;
        }
        if k % 100 == 0 {
            progress.set_position(k as u64);
        }
    }
    progress.set_position(grid.n as u64);
    if lost_control.is_none() {
        plant.terminate()?;
        controller.terminate()?;
    }
    Ok(Flight {
        method,
        trajectory,
        outcome: Outcome {
            t_reached,
            lost_control,
            wall_s: started.elapsed().as_secs_f64(),
        },
        commands,
    })
}

/// Both FMUs of a flight instantiated, parameterised and initialised, with their first
/// outputs read and the controller's commands set: where a flight starts.
struct Started {
    plant: Instance,
    controller: Instance,
    p_row: Vec<f64>,
    c_row: Vec<f64>,
    /// Scratch for the connections.
    buf: Vec<f64>,
    commands: Commands,
}

fn start(
    pair: &Pair,
    method: Method,
    case: &Case,
    sets: &[(String, String)],
    p_reader: &mut OutputReader,
    c_reader: &mut OutputReader,
) -> Result<Started, RunError> {
    let mut plant = pair.plant.instantiate("plant")?;
    plant.setup_experiment(None, 0.0, Some(case.t_end))?;
    plant.enter_initialization_mode()?;
    plant.exit_initialization_mode()?;
    let (mut p_row, mut c_row, mut buf) = (Vec::new(), Vec::new(), Vec::new());
    p_reader.read(&plant, &mut p_row)?;
    // The plant starts at its trim; the commands are steps from there.
    let commands = Commands {
        v_cmd: plant_value(p_reader, &p_row, "V") + case.dv,
        h_cmd: plant_value(p_reader, &p_row, "h") + case.dh,
    };

    let cmd = &pair.controller.description;
    let mut controller = pair.controller.instantiate("controller")?;
    controller.setup_experiment(None, 0.0, Some(case.t_end))?;
    for (vr, value) in pair.controller_assignments(sets)? {
        controller.set_value(vr, &value)?;
    }
    let (vr, value) = master::settable(cmd, "method", &method.parameter().to_string())?;
    controller.set_value(vr, &value)?;
    controller.enter_initialization_mode()?;
    for (name, v) in [("V_ref", commands.v_cmd), ("h_ref", commands.h_cmd)] {
        let (vr, value) = master::settable(cmd, name, &v.to_string())?;
        controller.set_value(vr, &value)?;
    }
    let links = &pair.wiring;
    links.plant_to_controller.gather(&p_row, &mut buf);
    controller.set_real(&links.plant_to_controller.vrs, &buf)?;
    controller.exit_initialization_mode()?;
    c_reader.read(&controller, &mut c_row)?;
    links.controller_to_plant.gather(&c_row, &mut buf);
    plant.set_real(&links.controller_to_plant.vrs, &buf)?;
    Ok(Started {
        plant,
        controller,
        p_row,
        c_row,
        buf,
        commands,
    })
}

/// A sentence if a step did not complete.
fn step_failure(who: &str, t: f64, step: Result<StepResult, FmuError>) -> Option<String> {
    match step {
        Ok(StepResult::Completed) => None,
        Ok(StepResult::Discarded(reason)) => Some(format!(
            "the {who} discarded the step from t = {t} s: {reason}"
        )),
        Ok(StepResult::Ended { at }) => Some(format!(
            "the {who} ended the simulation at t = {at} s (fmi2Terminated)"
        )),
        Err(e) => Some(format!("the {who} failed the step from t = {t} s: {e}")),
    }
}

/// A sentence if an FMU refused the inputs set at `t`.
fn input_refusal(who: &str, t: f64, set: Result<(), FmuError>) -> Option<String> {
    set.err()
        .map(|e| format!("the {who} refused its inputs at t = {t} s: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_map_to_the_controller_parameter() {
        assert_eq!(
            [Method::M1, Method::M2, Method::M2b].map(|m| (m.label(), m.parameter())),
            [("M1", 1), ("M2", 2), ("M2b", 3)]
        );
        assert_eq!(Method::M1.description(), "robust");
    }

    #[test]
    fn step_failures_become_sentences() {
        assert_eq!(step_failure("plant", 1.0, Ok(StepResult::Completed)), None);
        let s = step_failure("plant", 2.5, Ok(StepResult::Discarded("V <= 0".into()))).unwrap();
        assert!(
            s.contains("plant") && s.contains("2.5") && s.contains("V <= 0"),
            "{s}"
        );
        let s = step_failure("controller", 3.0, Ok(StepResult::Ended { at: 3.004 })).unwrap();
        assert!(
            s.contains("controller") && s.contains("3.004") && s.contains("fmi2Terminated"),
            "{s}"
        );
    }
}
