//! `ghv run`: the paper's case flown by the plant and controller FMUs coupled through
//! [`crate::connect`], fixed-step Jacobi. At each communication point t_k = k·h the connected
//! outputs of both FMUs and the row of t_k are read, and only then is every input set from
//! them (FMI 2.0 §4.2.4 allows no read after a set without a step between), so that outputs
//! with direct feedthrough (the plant's forces and moments, the controller's `V_err`,
//! `h_err`) show the inputs held over the step to t_k; then both FMUs step to t_{k+1}.

use crate::connect::{self, Links, Wiring};
use crate::csv::{CsvError, CsvWriter};
use crate::fmu::{Fmu, FmuError, Instance, StepResult};
use crate::master::{self, OutputReader, SimError, TimeGrid};
use crate::model_description::{Causality, ModelDescription, ScalarVariable, VarType};
use crate::summary::{Case, Commands, Outcome, Trajectory};
use crate::value::Value;
use indicatif::ProgressBar;
use std::path::Path;
use std::time::Instant;

/// The name of the result CSV's time column (interfaces §3).
pub const TIME_COLUMN: &str = "t";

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
    #[error("the controller's `method` is chosen by --method, not by --set or --set-plant")]
    MethodSet,
    #[error(
        "the controller has no variable {0}; the plant has: set it with --set-plant {0}=VALUE"
    )]
    PlantParameterSet(String),
    #[error("the plant has no variable {0}; the controller has: set it with --set {0}=VALUE")]
    ControllerParameterSet(String),
    #[error(
        "the plant's {0} is an input, which the controller drives, so --set-plant cannot set it"
    )]
    PlantInputSet(String),
    #[error(
        "the plant {plant} has an output {name}, which ghv run's summary and figures read from \
         the controller: its column would stand in the controller's place (rename the plant's)"
    )]
    ShadowsController { plant: String, name: &'static str },
    #[error("both FMUs have a variable {name}: record {plant}.{name} or {controller}.{name}")]
    RecordAmbiguous {
        name: String,
        plant: String,
        controller: String,
    },
    #[error("neither FMU has a variable {name}{hint}")]
    RecordUnknown {
        name: String,
        /// " (did you mean …?)" naming the closest variable of either FMU, or empty.
        hint: String,
    },
    #[error("{model} has no variable {name}{hint}")]
    RecordUnknownIn {
        model: String,
        name: String,
        /// The other FMU's variable of that name, or the closest name of either, or empty.
        hint: String,
    },
    #[error("{model}'s {name} is a String, which a CSV column of numbers cannot record")]
    RecordString { model: String, name: String },
    #[error("the plant's flight condition {0} is chosen by --{0}, not by --set-plant")]
    ConditionSet(&'static str),
    #[error(
        "the controller's {0} is an input, which ghv run drives itself (V_ref, h_ref from the \
         trim and --dv, --dh; the measurements from the plant), so --set cannot set it"
    )]
    InputSet(String),
    #[error(
        "the plant started at {what} = {start} {unit}, not at the {parameter} = {asked} {unit} \
         asked for{why}"
    )]
    Condition {
        what: &'static str,
        parameter: &'static str,
        start: f64,
        asked: f64,
        unit: &'static str,
        /// Empty, or why the plant could not be asked.
        why: String,
    },
    #[error(
        "the commanded {what} = trim {trim} + {step} = {value} {unit} is not a positive, \
         finite value{hint}"
    )]
    Command {
        what: &'static str,
        trim: f64,
        step: f64,
        value: f64,
        unit: &'static str,
        /// Empty, or what to change where the cause is the step's size.
        hint: &'static str,
    },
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
    /// The plant's trim values the controller's trim point and initial model take.
    pub trim_copies: Links,
    plant_columns: OutputReader,
    controller_columns: OutputReader,
}

impl<'a> Pair<'a> {
    /// Checks the connections and that the controller has the `method`, `V_ref`, `h_ref` the
    /// case sets.
    pub fn new(plant: &'a Fmu, controller: &'a Fmu) -> Result<Self, RunError> {
        let wiring = connect::wire(&plant.description, &controller.description)?;
        if let Some(name) = crate::summary::FROM_CONTROLLER
            .into_iter()
            .find(|n| plant.description.has_output(n))
        {
            return Err(RunError::ShadowsController {
                plant: plant.description.model_identifier.clone(),
                name,
            });
        }
        for (name, text) in [("method", "1"), ("V_ref", "0"), ("h_ref", "0")] {
            master::settable(&controller.description, name, text)?;
        }
        let plant_columns = OutputReader::new(&plant.description);
        let controller_columns = OutputReader::new(&controller.description);
        plant_columns.warn_unrecorded(&plant.description.model_identifier);
        controller_columns.warn_unrecorded(&controller.description.model_identifier);
        let trim_copies = connect::trim_copies(&plant.description, &controller.description);
        Ok(Pair {
            plant,
            controller,
            wiring,
            trim_copies,
            plant_columns,
            controller_columns,
        })
    }

    /// The controller parameters `sets` (name, value text) resolved to value references and
    /// values: an unknown, unsettable or mistyped name, `method` (which `--method` chooses) or
    /// an input (which the run drives: `V_ref`, `h_ref` and the measurements) is an error
    /// before anything is flown or written.
    pub fn controller_assignments(
        &self,
        sets: &[(String, String)],
    ) -> Result<Vec<(u32, Value)>, RunError> {
        let md = &self.controller.description;
        let plant = &self.plant.description;
        resolve(md, sets, |name| {
            if name == "method" {
                return Some(RunError::MethodSet);
            }
            let is = |md: &ModelDescription, c| md.variable(name).is_some_and(|v| v.causality == c);
            if md.variable(name).is_none() && is(plant, Causality::Parameter) {
                return Some(RunError::PlantParameterSet(name.to_owned()));
            }
            is(md, Causality::Input).then(|| RunError::InputSet(name.to_owned()))
        })
    }

    /// The plant parameters `sets` (name, value text) resolved as [`master::settable`] does:
    /// an input (which the controller drives) or the condition V0, h0 (which `--V0`, `--h0`
    /// choose) is an error before anything is flown or written.
    pub fn plant_assignments(
        &self,
        sets: &[(String, String)],
    ) -> Result<Vec<(u32, Value)>, RunError> {
        let md = &self.plant.description;
        let controller = &self.controller.description;
        resolve(md, sets, |name| {
            if let Some(c) = ["V0", "h0"].into_iter().find(|c| *c == name) {
                return Some(RunError::ConditionSet(c));
            }
            if name == "method" {
                return Some(RunError::MethodSet);
            }
            let in_controller = controller
                .variable(name)
                .is_some_and(|v| v.causality == Causality::Parameter);
            if md.variable(name).is_none() && in_controller {
                return Some(RunError::ControllerParameterSet(name.to_owned()));
            }
            md.variable(name)
                .is_some_and(|v| v.causality == Causality::Input)
                .then(|| RunError::PlantInputSet(name.to_owned()))
        })
    }

    /// The pair recording, beside every output, the variables `names` of either FMU (a local
    /// such as the controller's `A_hat_12`, a parameter, an input), each after its FMU's
    /// outputs: named as in its model description, or as `<model identifier>.<name>`, which
    /// a name both FMUs have needs (and its column keeps). An output, or a name given twice,
    /// is recorded once.
    pub fn recording(mut self, names: &[String]) -> Result<Self, RunError> {
        let fmus = [&self.plant.description, &self.controller.description];
        let mut extra: [Vec<&ScalarVariable>; 2] = [Vec::new(), Vec::new()];
        for name in names {
            // Blanks around a name are dropped, as in `ghv simulate --record`.
            let name = name.trim();
            if name.is_empty() {
                return Err(SimError::NothingToRecord.into());
            }
            let (side, v) = find_recorded(fmus, name)?;
            if v.ty == VarType::String {
                return Err(RunError::RecordString {
                    model: fmus[side].model_identifier.clone(),
                    name: v.name.clone(),
                });
            }
            if v.causality != Causality::Output && !extra[side].contains(&v) {
                extra[side].push(v);
            }
        }
        let [plant, controller] = extra.map(|vars| vars.into_iter());
        self.plant_columns =
            OutputReader::of(fmus[0].with_causality(Causality::Output).chain(plant));
        self.controller_columns =
            OutputReader::of(fmus[1].with_causality(Causality::Output).chain(controller));
        Ok(self)
    }

    /// Columns of a row after `t`: every plant output, then every controller output (a name the
    /// plant already uses gets the controller's model identifier as prefix, and so does a
    /// variable of either named `t`, the time column's name), each FMU's output followed by
    /// the variables [`Pair::recording`] added.
    pub fn column_names(&self) -> Vec<String> {
        let [p, c] = [&self.plant.description, &self.controller.description];
        let qualified = |md: &ModelDescription, n: &str| format!("{}.{n}", md.model_identifier);
        // An added variable of a name the other FMU has too was asked for with its prefix.
        let added_and_shared = |md: &ModelDescription, other: &ModelDescription, n: &str| {
            md.variable(n)
                .is_some_and(|v| v.causality != Causality::Output)
                && other.variable(n).is_some()
        };
        let mut names: Vec<String> = self
            .plant_columns
            .names
            .iter()
            .map(|n| {
                if n == TIME_COLUMN || added_and_shared(p, c, n) {
                    qualified(p, n)
                } else {
                    n.clone()
                }
            })
            .collect();
        for n in &self.controller_columns.names {
            if n == TIME_COLUMN || names.contains(n) || added_and_shared(c, p, n) {
                names.push(qualified(c, n));
            } else {
                names.push(n.clone());
            }
        }
        names
    }
}

/// What one [`Coupled::step`] came to.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// The next communication point is reached; [`Coupled::row`] holds its values.
    Reached,
    /// Reached, but the vehicle is lost there (|α_r| > [`ALPHA_LIMIT_RAD`]); its row is one to
    /// record, the last of the flight.
    LostAt(String),
    /// Not reached: an FMU discarded or failed the step, a connected output came out
    /// non-finite, or an FMU refused its inputs. The FMUs hold no consistent point there, so
    /// the flight ends at the point before, whose row [`Coupled::row`] still holds.
    Lost(String),
}

/// The assignments that set a controller trim parameter ([`connect::TRIM_RENAMED`]) to another
/// value than the plant's trim it is copied from (`trim`, in the order of
/// [`Pair::trim_copies`]), as warnings. They are flown as asked, but the controller then
/// regulates about a point the plant is not at, which loses the vehicle within about a second
/// (README, "Using the FMUs in another master"): the usual cause is a unit (km for m) or a
/// condition meant for `--V0`, `--h0`. The rigid model's entries are left out: an initial
/// model other than the plant's is a fair experiment for an adaptive controller.
fn trim_overrides(pair: &Pair, trim: &[f64], assignments: &[(u32, Value)]) -> Vec<String> {
    let copies = &pair.trim_copies;
    assignments
        .iter()
        .filter_map(|(vr, value)| {
            let Value::Real(set) = *value else {
                return None;
            };
            let i = copies.vrs.iter().position(|v| v == vr)?;
            let from = copies.names[i].as_str();
            let (_, to) = connect::TRIM_RENAMED.iter().find(|(f, _)| *f == from)?;
            let plant = trim[i];
            if (set - plant).abs() <= CONDITION_TOLERANCE * plant.abs().max(set.abs()) {
                return None;
            }
            let unit = pair
                .plant
                .description
                .variable(from)
                .and_then(|v| v.unit.as_deref())
                .map_or(String::new(), |u| format!(" {u}"));
            // What moves the plant's trim value instead, so that the controller copies it.
            let instead = match from {
                "V0" | "h0" => "--V0 and --h0 choose another flight condition",
                "gamma0" => "--set-plant gamma0=VALUE chooses another flight-path angle",
                _ => "the plant trims it at its flight condition",
            };
            Some(format!(
                "--set {to}={set} is not the plant's trim ({from} = {plant}{unit}): the \
                 controller regulates about a point the plant does not fly at; without the \
                 --set it copies the plant's ({instead})"
            ))
        })
        .collect()
}

/// What the user set before initialisation: plant parameters (from
/// [`Pair::plant_assignments`]) and controller parameters (from [`Pair::controller_assignments`]).
#[derive(Debug, Clone, Default)]
pub struct Assignments {
    pub plant: Vec<(u32, Value)>,
    pub controller: Vec<(u32, Value)>,
}

/// A plant–controller pair started for one flight and stepped one communication point at a
/// time: the one closed loop of `ghv run`, which the tests drive too.
pub struct Coupled {
    pub plant: Instance,
    pub controller: Instance,
    pub commands: Commands,
    pub method: Method,
    pub grid: TimeGrid,
    wiring: Wiring,
    p_reader: OutputReader,
    c_reader: OutputReader,
    /// Connected values at the current point: plant outputs for the controller's inputs,
    /// controller outputs for the plant's.
    to_controller: Vec<f64>,
    to_plant: Vec<f64>,
    /// Index of α_r in `to_controller`.
    alpha: usize,
    p_row: Vec<f64>,
    c_row: Vec<f64>,
    row: Vec<f64>,
    k: usize,
    /// Wall time spent instantiating and initialising (s).
    pub start_s: f64,
    /// Warnings for the controller trim parameters the assignments set away from the plant's
    /// trim (see `trim_overrides`).
    pub trim_overrides: Vec<String>,
    /// The plant's [`Trajectory::hinge_compliance`], from its parameters.
    pub hinge_compliance: Option<[f64; 3]>,
    /// The [`Trajectory::limits`] of the commands, from the plant's declared input ranges.
    pub command_limits: Vec<(String, (f64, f64))>,
}

impl Coupled {
    /// Instantiates and initialises both FMUs for `method` on `case`: the plant with the plant
    /// `assignments` at its trim at `case`'s V0, h0; the controller with the plant's trim
    /// values ([`Pair::trim_copies`], read in the plant's Initialization Mode), then the
    /// controller `assignments` (so the user's win), `method`, `V_ref` = trim V + dv,
    /// `h_ref` = trim h + dh and the plant's outputs; then the plant gets the controller's
    /// first commands and the row of t = 0 is read. A plant that did not start at V0, h0 (one
    /// without those parameters, at its own condition) or a commanded V or h that is not
    /// positive is refused here, before anything flies.
    pub fn start(
        pair: &Pair,
        method: Method,
        case: &Case,
        assignments: &Assignments,
    ) -> Result<Self, RunError> {
        let started = Instant::now();
        let grid = TimeGrid::new(case.t_end, case.step)?;
        let links = &pair.wiring;
        // Instance names carry the method, so that what an FMU logs during `both` says whose
        // flight it is in ("M2 plant at t = 0.59 s: ...").
        let label = method.label();
        let mut plant = pair.plant.instantiate(&format!("{label} plant"))?;
        plant.setup_experiment(None, 0.0, Some(case.t_end))?;
        for (vr, value) in &assignments.plant {
            plant.set_value(*vr, value)?;
        }
        let pmd = &pair.plant.description;
        // Only a condition asked for is set and checked: without one the plant flies at its
        // own (the paper's, for ElasticGHV), whatever plant it is.
        let condition = [("V", "V0", case.v0, "m/s"), ("h", "h0", case.h0, "m")];
        for (_, parameter, value, _) in condition {
            if let (Some(vr), Some(value)) = (real_parameter(pmd, parameter), value) {
                plant.set_real(&[vr], &[value])?;
            }
        }
        // The plant stays in Initialization Mode until it has the controller's first commands,
        // so that row 0 is read after both left it (FMI 2.0 §4.2.4 allows no read after a set
        // in a step's state without a step between).
        plant.enter_initialization_mode()?;
        // Calculated parameters are known from here on: the trim at the condition just set.
        let copies = &pair.trim_copies;
        let mut trim = vec![0.0; copies.src_vrs.len()];
        plant.get_real(&copies.src_vrs, &mut trim)?;
        let hinge_compliance = hinge_compliance(pmd, &mut plant)?;
        let mut to_controller = vec![0.0; links.plant_to_controller.src_vrs.len()];
        plant.get_real(&links.plant_to_controller.src_vrs, &mut to_controller)?;
        let connected = |name| {
            let i = links
                .plant_to_controller
                .names
                .iter()
                .position(|n| *n == name);
            // Every connection of `connect::CONNECTIONS` is resolved by `wire`.
            i.expect("V, h and alpha are connected")
        };
        for (what, parameter, asked, unit) in condition {
            let Some(asked) = asked else { continue };
            let start = to_controller[connected(what)];
            if (start - asked).abs() > CONDITION_TOLERANCE * asked.abs() {
                let why = match real_parameter(pmd, parameter) {
                    Some(_) => String::new(),
                    None => format!(": it has no Real parameter {parameter}"),
                };
                return Err(RunError::Condition {
                    what,
                    parameter,
                    start,
                    asked,
                    unit,
                    why,
                });
            }
        }
        // The plant starts at its trim; the commands are steps from there.
        let (v_trim, h_trim) = (to_controller[connected("V")], to_controller[connected("h")]);
        let commands = Commands {
            v_trim,
            h_trim,
            v_cmd: command("V", v_trim, case.dv, "m/s")?,
            h_cmd: command("h", h_trim, case.dh, "m")?,
        };

        let cmd = &pair.controller.description;
        let mut controller = pair
            .controller
            .instantiate(&format!("{label} controller"))?;
        controller.setup_experiment(None, 0.0, Some(case.t_end))?;
        controller.set_real(&copies.vrs, &trim)?;
        let trim_overrides = trim_overrides(pair, &trim, &assignments.controller);
        for (vr, value) in &assignments.controller {
            controller.set_value(*vr, value)?;
        }
        let (vr, value) = master::settable(cmd, "method", &method.parameter().to_string())?;
        controller.set_value(vr, &value)?;
        controller.enter_initialization_mode()?;
        for (name, v) in [("V_ref", commands.v_cmd), ("h_ref", commands.h_cmd)] {
            let (vr, value) = master::settable(cmd, name, &v.to_string())?;
            controller.set_value(vr, &value)?;
        }
        controller.set_real(&links.plant_to_controller.vrs, &to_controller)?;
        controller.exit_initialization_mode()?;
        let mut to_plant = vec![0.0; links.controller_to_plant.src_vrs.len()];
        controller.get_real(&links.controller_to_plant.src_vrs, &mut to_plant)?;
        plant.set_real(&links.controller_to_plant.vrs, &to_plant)?;
        plant.exit_initialization_mode()?;
        let mut c = Coupled {
            plant,
            controller,
            commands,
            method,
            grid,
            wiring: links.clone(),
            p_reader: pair.plant_columns.clone(),
            c_reader: pair.controller_columns.clone(),
            to_controller,
            to_plant,
            alpha: connected("alpha"),
            p_row: Vec::new(),
            c_row: Vec::new(),
            row: Vec::new(),
            k: 0,
            start_s: 0.0,
            trim_overrides,
            hinge_compliance,
            command_limits: command_limits(pmd),
        };
        c.read_row()?;
        c.start_s = started.elapsed().as_secs_f64();
        Ok(c)
    }

    /// The current communication point's index k and time t_k.
    pub fn k(&self) -> usize {
        self.k
    }

    pub fn t(&self) -> f64 {
        self.grid.t(self.k)
    }

    /// Whether the stop time is reached.
    pub fn done(&self) -> bool {
        self.k >= self.grid.n
    }

    /// Every output of the plant then its recorded variables, then the controller's likewise,
    /// at the current point (columns [`Pair::column_names`]).
    pub fn row(&self) -> &[f64] {
        &self.row
    }

    fn read_row(&mut self) -> Result<(), FmuError> {
        self.p_reader.read(&self.plant, &mut self.p_row)?;
        self.c_reader.read(&self.controller, &mut self.c_row)?;
        self.row.clear();
        self.row.extend(self.p_row.iter().chain(&self.c_row));
        Ok(())
    }

    /// One Jacobi step from t_k to t_{k+1}: both FMUs step; their connected outputs and the
    /// row of t_{k+1} are read, and the connected outputs, if finite, set as the other's
    /// inputs for the next step (after the reads: FMI 2.0 §4.2.4 allows no read after a set
    /// without a step between, so an output with direct feedthrough shows the inputs held over
    /// the step that ended). Errors are failures to read outputs and an FMU's `fmi2Fatal`;
    /// what ends a flight is a [`Step`] (on [`Step::Lost`] by a refused input, the row read
    /// is of t_{k+1}, which the flight does not reach).
    pub fn step(&mut self) -> Result<Step, RunError> {
        let (t, t_next) = (self.grid.t(self.k), self.grid.t(self.k + 1));
        let h = t_next - t;
        let plant_step = unless_fatal(self.plant.do_step(t, h))?;
        let controller_step = unless_fatal(self.controller.do_step(t, h))?;
        let grid = &self.grid;
        if let Some(why) = step_failure("plant", grid, t, plant_step)
            .or_else(|| step_failure("controller", grid, t, controller_step))
        {
            return Ok(Step::Lost(why));
        }
        let (p2c, c2p) = (
            &self.wiring.plant_to_controller,
            &self.wiring.controller_to_plant,
        );
        self.plant.get_real(&p2c.src_vrs, &mut self.to_controller)?;
        self.controller.get_real(&c2p.src_vrs, &mut self.to_plant)?;
        if let Some(why) = non_finite("plant", p2c, &self.to_controller, grid, t_next)
            .or_else(|| non_finite("controller", c2p, &self.to_plant, grid, t_next))
        {
            return Ok(Step::Lost(why));
        }
        self.read_row()?;
        let (p2c, c2p) = (
            &self.wiring.plant_to_controller,
            &self.wiring.controller_to_plant,
        );
        // An FMU refusing an input (fmi2Error, e.g. outside its declared range) ends the
        // flight like a failed step: it is the FMU's verdict on the state of the loop.
        let to_controller = unless_fatal(self.controller.set_real(&p2c.vrs, &self.to_controller))?;
        let to_plant = unless_fatal(self.plant.set_real(&c2p.vrs, &self.to_plant))?;
        let grid = &self.grid;
        if let Some(why) = input_refusal("plant", grid, t_next, to_plant)
            .or_else(|| input_refusal("controller", grid, t_next, to_controller))
        {
            return Ok(Step::Lost(why));
        }
        self.k += 1;
        let alpha = self.to_controller[self.alpha];
        if alpha.abs() > ALPHA_LIMIT_RAD {
            return Ok(Step::LostAt(format!(
                "|alpha| reached {:.2} deg, beyond the {:.0} deg limit, at t = {} s",
                alpha.abs().to_degrees(),
                ALPHA_LIMIT_RAD.to_degrees(),
                self.grid.shown(t_next)
            )));
        }
        Ok(Step::Reached)
    }

    /// Continues from communication point `k` once both FMUs are restored to states saved
    /// there (`fmi2SetFMUstate`): the inputs set at `k` are part of those states, so `k` is
    /// the master's only state; the row is read again (with those inputs: an output with
    /// direct feedthrough may differ from the row first read at `k`, before they were set).
    pub fn resume_at(&mut self, k: usize) -> Result<(), FmuError> {
        self.k = k;
        self.read_row()
    }
}

/// How far (relative) a plant's V, h at t = 0 may be from the V0, h0 asked for: a trim that
/// is the condition asked for up to its own rounding.
const CONDITION_TOLERANCE: f64 = 1e-9;

/// `sets` (name, value text) as [`master::settable`] resolves them against `md`, unless
/// `refused` names why one of them is not for the user to set.
fn resolve(
    md: &ModelDescription,
    sets: &[(String, String)],
    refused: impl Fn(&str) -> Option<RunError>,
) -> Result<Vec<(u32, Value)>, RunError> {
    sets.iter()
        .map(|(name, text)| match refused(name) {
            Some(why) => Err(why),
            None => Ok(master::settable(md, name, text)?),
        })
        .collect()
}

/// The variable `name` names in the plant (0) or the controller (1): prefixed by one's model
/// identifier, or plain if only one of them has it.
fn find_recorded<'m>(
    fmus: [&'m ModelDescription; 2],
    name: &str,
) -> Result<(usize, &'m ScalarVariable), RunError> {
    // A variable's own name may hold a dot (`body.v`), so a prefix counts only when it is
    // one of the two model identifiers.
    if let Some((model, rest)) = name.split_once('.') {
        if let Some(side) = fmus.iter().position(|md| md.model_identifier == model) {
            let md = fmus[side];
            if rest.trim().is_empty() {
                return Err(SimError::NothingToRecord.into());
            }
            return match md.variable(rest) {
                Some(v) => Ok((side, v)),
                None => Err(RunError::RecordUnknownIn {
                    model: model.to_owned(),
                    name: rest.to_owned(),
                    hint: hint_over_both(fmus, side, rest),
                }),
            };
        }
    }
    match fmus.map(|md| md.variable(name)) {
        [Some(_), Some(_)] => Err(RunError::RecordAmbiguous {
            name: name.to_owned(),
            plant: fmus[0].model_identifier.clone(),
            controller: fmus[1].model_identifier.clone(),
        }),
        [Some(v), None] => Ok((0, v)),
        [None, Some(v)] => Ok((1, v)),
        [None, None] => {
            let near = fmus
                .iter()
                .filter_map(|md| master::closest(md, name, master::any_variable))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            Err(RunError::RecordUnknown {
                name: name.to_owned(),
                hint: master::hint(near),
            })
        }
    }
}

/// For `name`, which FMU `side` lacks: the other FMU's variable of that very name, as it must
/// be recorded, else the closest name of either FMU, prefixed as it was asked for.
fn hint_over_both(fmus: [&ModelDescription; 2], side: usize, name: &str) -> String {
    let other = fmus[1 - side];
    if other.variable(name).is_some() {
        return format!(
            " ({} has it: {}.{name})",
            other.model_identifier, other.model_identifier
        );
    }
    let prefixed = |md: &ModelDescription| {
        master::closest(md, name, master::any_variable)
            .map(|(score, v)| (score, format!("{}.{}", md.model_identifier, v.name)))
    };
    prefixed(fmus[side])
        .into_iter()
        .chain(prefixed(other))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map_or(String::new(), |(_, n)| format!(" (did you mean {n}?)"))
}

/// 1/(M_i ω_i²), i = 1…3 (m/N), from the plant's parameters `m`, `Mgen_frac` (M_i/m) and
/// `omega1`…`omega3` (eq. 3), as the instance holds them; `None` for a plant without them all.
fn hinge_compliance(
    md: &ModelDescription,
    plant: &mut Instance,
) -> Result<Option<[f64; 3]>, RunError> {
    let names = ["m", "Mgen_frac", "omega1", "omega2", "omega3"];
    let Some(vrs) = names
        .iter()
        .map(|n| real_parameter(md, n))
        .collect::<Option<Vec<u32>>>()
    else {
        return Ok(None);
    };
    let mut p = [0.0; 5];
    plant.get_real(&vrs, &mut p)?;
    let [m, fraction, omega @ ..] = p;
    Ok(Some(omega.map(|w| 1.0 / (fraction * m * w * w))))
}

/// For each command the controller sends, the plant's declared `[min, max]` of the input it
/// drives, where the plant declares both.
fn command_limits(md: &ModelDescription) -> Vec<(String, (f64, f64))> {
    connect::CONNECTIONS
        .iter()
        .filter(|(side, ..)| *side == connect::Side::Controller)
        .filter_map(|(_, command, input)| {
            let (min, max) = md.variable(input)?.bounds();
            Some((command.to_string(), (min?, max?)))
        })
        .collect()
}

/// The value reference of `md`'s Real parameter `name`, if it has one.
fn real_parameter(md: &ModelDescription, name: &str) -> Option<u32> {
    md.variable(name)
        .filter(|v| v.causality == Causality::Parameter && v.ty == VarType::Real)
        .map(|v| v.value_reference)
}

/// trim + step, refused unless positive and finite (`what`: "V" or "h").
fn command(what: &'static str, trim: f64, step: f64, unit: &'static str) -> Result<f64, RunError> {
    let value = trim + step;
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        // Only a finite decrease below zero is cured by a smaller one; an infinite step or a
        // trim that is no number is not.
        let decrease = trim.is_finite() && trim > 0.0 && step.is_finite() && step < 0.0;
        Err(RunError::Command {
            what,
            trim,
            step,
            value,
            unit,
            hint: if decrease {
                ": choose a smaller decrease"
            } else {
                ""
            },
        })
    }
}

/// A sentence naming the first connected output of `who` that is not finite at point `t`
/// of `grid`. Messages show the points as the grid is written (6.35 s, not
/// 6.3500000000000005 s), rounded only when there is a sentence to write.
fn non_finite(who: &str, links: &Links, values: &[f64], grid: &TimeGrid, t: f64) -> Option<String> {
    let i = values.iter().position(|v| !v.is_finite())?;
    Some(format!(
        "the {who}'s output {} is {} at t = {} s",
        links.names[i],
        values[i],
        grid.shown(t)
    ))
}

/// A flight that failed (an error, not a loss of control) and the rows it had written by then
/// (0: its CSV was not created).
#[derive(Debug)]
pub struct Failed {
    pub error: RunError,
    pub rows: usize,
}

/// Flies a started pair to the end of its grid, writing every row to `csv` as it goes (the
/// file is created here, so a pair that failed to start left an earlier one as it was).
/// Losing control (see [`Step`]) ends the flight with `lost_control` set; other failures
/// (reading outputs, writing) are errors.
// Windows' larger paths take the error past clippy's 128 bytes; it is returned once a flight.
#[cfg_attr(windows, allow(clippy::result_large_err))]
pub fn fly(
    mut c: Coupled,
    names: Vec<String>,
    csv: &Path,
    progress: &ProgressBar,
) -> Result<Flight, Failed> {
    let started = Instant::now();
    let mut rows = 0;
    let mut writer = CsvWriter::create(csv, TIME_COLUMN, &names).map_err(|e| Failed {
        error: e.into(),
        rows,
    })?;
    let mut trajectory = Trajectory::new(names);
    trajectory.hinge_compliance = c.hinge_compliance;
    trajectory.limits = c.command_limits.clone();
    let mut record = |c: &Coupled, rows: &mut usize| -> Result<(), RunError> {
        trajectory.push(c.t(), c.row());
        writer.write_row(c.t(), c.row())?;
        *rows += 1;
        Ok(())
    };
    let mut lost_control = None;
    let n = c.grid.n as u64;
    progress.set_length(n);
    progress.set_position(0);
    let flown = (|| -> Result<(), RunError> {
        record(&c, &mut rows)?;
        while !c.done() {
            master::check_interrupt(&c.grid, c.t())?;
            match c.step()? {
                Step::Reached => record(&c, &mut rows)?,
                Step::LostAt(why) => {
                    record(&c, &mut rows)?;
                    lost_control = Some(why);
                }
                Step::Lost(why) => lost_control = Some(why),
            }
            if lost_control.is_some() {
                break;
            }
            if c.k().is_multiple_of(100) {
                progress.set_position(c.k() as u64);
            }
        }
        progress.set_position(n);
        if lost_control.is_none() {
            c.plant.terminate()?;
            c.controller.terminate()?;
        }
        Ok(())
    })();
    flown.map_err(|error| Failed { error, rows })?;
    Ok(Flight {
        method: c.method,
        outcome: Outcome {
            t_reached: c.t(),
            lost_control,
            wall_s: c.start_s + started.elapsed().as_secs_f64(),
        },
        commands: c.commands,
        trajectory,
    })
}

/// A sentence if the step from point `t` of `grid` did not complete.
fn step_failure(
    who: &str,
    grid: &TimeGrid,
    t: f64,
    step: Result<StepResult, FmuError>,
) -> Option<String> {
    match step {
        Ok(StepResult::Completed) => None,
        Ok(StepResult::Discarded(reason)) => Some(format!(
            "the {who} discarded the step from t = {} s: {reason}",
            grid.shown(t)
        )),
        Ok(StepResult::Ended { at, reason }) => Some(format!(
            "the {who} ended the simulation at t = {at} s (fmi2Terminated){}",
            reason.map_or(String::new(), |why| format!(": {why}"))
        )),
        Err(e) => Some(format!(
            "the {who} failed the step from t = {} s: {e}",
            grid.shown(t)
        )),
    }
}

/// A call's result, unless the FMU answered `fmi2Fatal`: that is no verdict on the flight
/// but a broken FMU, which no method can fly any more (FMI 2.0 §2.1.3), so the run ends
/// with it as its error.
fn unless_fatal<T>(result: Result<T, FmuError>) -> Result<Result<T, FmuError>, FmuError> {
    match result {
        Err(e) if e.is_fatal() => Err(e),
        other => Ok(other),
    }
}

/// A sentence if an FMU refused the inputs set at point `t` of `grid`.
fn input_refusal(who: &str, grid: &TimeGrid, t: f64, set: Result<(), FmuError>) -> Option<String> {
    set.err().map(|e| {
        format!(
            "the {who} refused its inputs at t = {} s: {e}",
            grid.shown(t)
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The master names the controller's codes without linking the controller (it flies any
    /// controller FMU): they must be the codes the controller itself decodes.
    #[test]
    fn methods_map_to_the_controller_parameter() {
        use ghv_controller::design::Method as Design;
        // Labels and summary.json's `method` as interfaces §2–3 name them.
        for (m, design, label, description) in [
            (Method::M1, Design::Robust, "M1", "robust"),
            (Method::M2, Design::RankOne, "M2", "rank-one"),
            (Method::M2b, Design::Unoptimised, "M2b", "unoptimised"),
        ] {
            assert_eq!(m.parameter(), design.code(), "{label}");
            assert_eq!(Design::from_code(m.parameter()), Some(design));
            assert_eq!((m.label(), m.description()), (label, description));
        }
    }

    #[test]
    fn step_failures_become_sentences() {
        let grid = TimeGrid::new(10.0, 0.5).unwrap();
        assert_eq!(
            step_failure("plant", &grid, 1.0, Ok(StepResult::Completed)),
            None
        );
        let discarded = Ok(StepResult::Discarded("V <= 0".into()));
        let s = step_failure("plant", &grid, 2.5, discarded).unwrap();
        assert!(
            s.contains("plant") && s.contains("2.5") && s.contains("V <= 0"),
            "{s}"
        );
        let ended = Ok(StepResult::Ended {
            at: 3.004,
            reason: Some("the vehicle is lost".into()),
        });
        let s = step_failure("controller", &grid, 3.0, ended).unwrap();
        assert!(
            s.contains("controller")
                && s.contains("3.004")
                && s.contains("fmi2Terminated): the vehicle is lost"),
            "{s}"
        );
    }

    #[test]
    fn commands_must_be_positive_and_finite() {
        assert_eq!(command("V", 3026.0, 300.0, "m/s").unwrap(), 3326.0);
        for step in [-3026.0, -4000.0, f64::NAN, f64::INFINITY] {
            let e = command("V", 3026.0, step, "m/s").unwrap_err().to_string();
            assert!(e.contains("commanded V") && e.contains("positive"), "{e}");
        }
    }

    #[test]
    fn a_non_finite_connected_output_is_named_with_its_time() {
        let links = Links {
            names: vec!["V".into(), "alpha".into()],
            src_vrs: vec![1, 2],
            vrs: vec![3, 4],
        };
        let grid = TimeGrid::new(10.0, 0.5).unwrap();
        assert_eq!(non_finite("plant", &links, &[1.0, 2.0], &grid, 0.5), None);
        assert_eq!(
            non_finite("plant", &links, &[1.0, f64::NAN], &grid, 0.5).unwrap(),
            "the plant's output alpha is NaN at t = 0.5 s"
        );
    }
}
