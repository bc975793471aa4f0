//! Fixed-step stepping of FMI 2.0 Co-Simulation slaves: the communication grid, reading the
//! recorded variables into a row, setting parameters by name, and `ghv simulate` (one FMU, like
//! the standard's `fmusim`).

use crate::csv::{format_number, CsvError, CsvWriter, InputTable};
use crate::fmu::{Fmu, FmuError, Instance, StepResult};
use crate::model_description::{Causality, ModelDescription, ScalarVariable, VarType};
use crate::value::Value;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Fmu(#[from] FmuError),
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error("{model} has no variable {name}{hint}")]
    UnknownVariable {
        model: String,
        name: String,
        /// " (did you mean …?)" naming the closest variable, or empty.
        hint: String,
    },
    #[error(
        "{model}: {name} is {causality}, so it cannot be set (only parameters and inputs can)"
    )]
    NotSettable {
        model: String,
        name: String,
        causality: &'static str,
    },
    #[error(
        "{model}: {name} is not an input (it is {causality}), so an input column cannot drive it"
    )]
    NotAnInput {
        model: String,
        name: String,
        causality: &'static str,
    },
    #[error(
        "the first column is the time, but its header {name:?} names an input of {model} \
         (causality {causality}): is the time column missing?"
    )]
    TimeColumnNamesAnInput {
        model: String,
        name: String,
        causality: &'static str,
    },
    #[error("{model}: {text:?} is not a valid {ty:?} value for {name}")]
    BadValue {
        model: String,
        name: String,
        ty: VarType,
        text: String,
    },
    #[error(
        "{model}: {name} is a String input, which a column of numbers cannot drive (use --set)"
    )]
    TextInput { model: String, name: String },
    #[error("--set expects name=value, got {0:?}")]
    BadAssignment(String),
    #[error(
        "cannot step from t = {} s to the stop time {} s in steps of {} s: {problem}",
        format_number(*start),
        format_number(*t_end),
        format_number(*step)
    )]
    BadGrid {
        start: f64,
        t_end: f64,
        step: f64,
        problem: String,
    },
    #[error(
        "{model} takes only steps of one size (canHandleVariableCommunicationStepSize is not \
         true), but the stop time {t_end} s is not a whole number of {step} s steps"
    )]
    VariableStep {
        model: String,
        t_end: f64,
        step: f64,
    },
    #[error("interrupted at t = {} s", format_number(*t))]
    Interrupted {
        /// Rounded to the grid's resolution ([`TimeGrid::shown`]).
        t: f64,
    },
    #[error("--record has an empty name in its list: name the variables, comma-separated")]
    NothingToRecord,
    #[error("{}, line {line}: {value} is not a valid {ty:?} value for {model}'s input {name}", path.display())]
    BadCell {
        path: std::path::PathBuf,
        line: usize,
        model: String,
        name: String,
        ty: VarType,
        value: f64,
    },
    #[error(
        "{}, line {line}: {value} is outside {range}, the range {model} declares for its input {name}",
        path.display()
    )]
    CellOutOfRange {
        path: std::path::PathBuf,
        line: usize,
        model: String,
        name: String,
        value: f64,
        /// `[min, max]` as declared, with the unit.
        range: String,
    },
    /// A column of an input table that names no input of the FMU (line 1 is the header).
    #[error("{}, line 1: {source}", path.display())]
    BadColumn {
        path: std::path::PathBuf,
        source: Box<SimError>,
    },
    #[error("{instance} discarded the step at t = {} s: {reason}", format_number(*t))]
    Discarded {
        instance: String,
        /// Rounded to the grid's resolution ([`TimeGrid::shown`]).
        t: f64,
        reason: String,
    },
}

/// Communication points t_k = t_0 + k·h for k = 0…n, the last one clipped to `t_end`. Each
/// point is computed from k, never by accumulating h, so rounding does not drift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeGrid {
    /// t_0.
    pub start: f64,
    pub step: f64,
    pub t_end: f64,
    /// Number of steps.
    pub n: usize,
}

/// The name of `ghv simulate`'s time column, as FMPy and fmusim write it.
pub const TIME_COLUMN: &str = "time";

/// The absolute part of a grid's slack, in steps: a span within it of a whole number of steps
/// is that many steps (`tests/python/cosim.py`'s `time_grid` has the same rule).
const SLACK_STEPS: f64 = 1e-9;
/// The relative part, in units of ε·max(|t_0|, |t_end|), well above the few roundings a
/// computed t_k carries.
const SLACK_ROUNDINGS: f64 = 16.0;
/// The smallest step, in the same units: below it, consecutive computed points could be equal.
const MIN_STEP_ROUNDINGS: f64 = 8.0;

/// ε·max(|t_0|, |t_end|): the spacing of doubles (within a factor of 2) at the grid's largest
/// time, which bounds the rounding of each computed t_k, s.
fn rounding(start: f64, t_end: f64) -> f64 {
    f64::EPSILON * start.abs().max(t_end.abs())
}

/// The fewest decimals, up to 15, in which `x` is written to within 1e-6 of its last digit
/// (`0.01` → 2, `0.025` → 3, `3` → 0); `None` for a value with no short decimal form (1/3).
fn decimals(x: f64) -> Option<i32> {
    (0..=15).find(|&d| {
        let scaled = x * 10f64.powi(d);
        (scaled - scaled.round()).abs() <= 1e-6
    })
}

/// `t` (s) rounded to the decimals its grid is written in (the most any of `resolution`
/// needs), for messages: a computed point such as 635 · 0.01 = 6.3500000000000005 s is
/// shown as 6.35. Unchanged when a resolution has no short decimal form or the rounding would
/// lose more than it removes (beyond 2^52 after scaling).
pub fn shown_time(t: f64, resolution: &[f64]) -> f64 {
    let d = resolution
        .iter()
        .map(|&r| decimals(r))
        .try_fold(0, |most, d| d.map(|d| most.max(d)));
    match d {
        Some(d) if (t * 10f64.powi(d)).abs() < 2f64.powi(52) => {
            (t * 10f64.powi(d)).round() / 10f64.powi(d)
        }
        _ => t,
    }
}

impl TimeGrid {
    /// The grid from t = 0.
    pub fn new(t_end: f64, step: f64) -> Result<Self, SimError> {
        Self::starting(0.0, t_end, step)
    }

    /// The grid from `start` to `t_end` in steps of `step`. A span within the slack
    /// (1e-9 steps plus 16 roundings of the largest time) of a whole number of steps is that
    /// many steps; otherwise the last step is the shorter remainder, never shorter than the
    /// slack, so no step is empty. Refused: times that are not finite, a step that is not
    /// positive, a stop time not after the start, a span that overflows, and a step below
    /// 8 roundings (8·ε·max(|t_0|, |t_end|)), where the computed points would stop being
    /// strictly increasing. That bound also keeps n below 1/(4ε) ≈ 1.1e15, so the count fits
    /// and each k is exact as a double.
    pub fn starting(start: f64, t_end: f64, step: f64) -> Result<Self, SimError> {
        let bad = |problem: String| SimError::BadGrid {
            start,
            t_end,
            step,
            problem,
        };
        if !(start.is_finite() && t_end.is_finite() && step.is_finite()) {
            return Err(bad("the times and the step must be finite".into()));
        }
        // First: a step derived from the span (a default experiment's) is negative with it.
        if t_end <= start {
            return Err(bad("the stop time must be after the start".into()));
        }
        if step <= 0.0 {
            return Err(bad("the step must be positive".into()));
        }
        let span = t_end - start;
        if !span.is_finite() {
            return Err(bad("the span overflows a double".into()));
        }
        let rounding = rounding(start, t_end);
        if step < MIN_STEP_ROUNDINGS * rounding {
            return Err(bad(format!(
                "the step is below the time resolution there ({} s), so the communication \
                 points would not be distinct",
                format_number(MIN_STEP_ROUNDINGS * rounding)
            )));
        }
        let slack = SLACK_STEPS + SLACK_ROUNDINGS * rounding / step;
        let n = (span / step - slack).ceil().max(1.0) as usize;
        Ok(TimeGrid {
            start,
            step,
            t_end,
            n,
        })
    }

    /// The slack of [`Self::starting`] as a length, s.
    fn slack(&self) -> f64 {
        SLACK_STEPS * self.step + SLACK_ROUNDINGS * rounding(self.start, self.t_end)
    }

    /// Whether every step has one length: the last one is shorter when `t_end` is not a whole
    /// number of steps (a single step is `t_end` long).
    pub fn uniform(&self) -> bool {
        if self.n == 1 {
            return true;
        }
        let last = self.t_end - self.t(self.n - 1);
        (last - self.step).abs() <= self.slack()
    }

    /// Refuses a grid whose last step is shorter for an FMU that takes steps of one size only.
    pub fn check(&self, md: &ModelDescription) -> Result<(), SimError> {
        if md.variable_step || self.uniform() {
            return Ok(());
        }
        Err(SimError::VariableStep {
            model: md.model_name.clone(),
            t_end: self.t_end,
            step: self.step,
        })
    }

    /// `t` as messages show it: rounded to the decimals of the start, the step and the stop
    /// time ([`shown_time`]).
    pub fn shown(&self, t: f64) -> f64 {
        shown_time(t, &[self.start, self.step, self.t_end])
    }

    /// t_k.
    pub fn t(&self, k: usize) -> f64 {
        if k >= self.n {
            self.t_end
        } else {
            self.start + k as f64 * self.step
        }
    }
}

/// Reads the recorded variables of one instance (every output, in the model description's
/// order, unless chosen) as `f64`: Integer and Enumeration as their value, Boolean as 0/1;
/// String variables are left to [`TextReader`].
#[derive(Debug, Clone)]
pub struct OutputReader {
    pub names: Vec<String>,
    /// The String outputs, left out (a command that writes the columns says so, once).
    pub unrecorded: Vec<String>,
    /// For each column: its base type and position in that type's value-reference list.
    slots: Vec<(VarType, usize)>,
    real_vrs: Vec<u32>,
    int_vrs: Vec<u32>,
    bool_vrs: Vec<u32>,
    reals: Vec<f64>,
    ints: Vec<i32>,
    bools: Vec<bool>,
}

impl OutputReader {
    /// Every output of `md`.
    pub fn new(md: &ModelDescription) -> Self {
        Self::of(md.with_causality(Causality::Output))
    }

    /// The non-String variables of `vars`, in their order (the String ones are `unrecorded`).
    pub fn of<'v>(vars: impl IntoIterator<Item = &'v ScalarVariable>) -> Self {
        let mut r = OutputReader {
            names: Vec::new(),
            unrecorded: Vec::new(),
            slots: Vec::new(),
            real_vrs: Vec::new(),
            int_vrs: Vec::new(),
            bool_vrs: Vec::new(),
            reals: Vec::new(),
            ints: Vec::new(),
            bools: Vec::new(),
        };
        for v in vars {
            let list = match v.ty {
                VarType::Real => &mut r.real_vrs,
                VarType::Integer | VarType::Enumeration => &mut r.int_vrs,
                VarType::Boolean => &mut r.bool_vrs,
                VarType::String => {
                    r.unrecorded.push(v.name.clone());
                    continue;
                }
            };
            r.slots.push((v.ty, list.len()));
            list.push(v.value_reference);
            r.names.push(v.name.clone());
        }
        r.reals = vec![0.0; r.real_vrs.len()];
        r.ints = vec![0; r.int_vrs.len()];
        r.bools = vec![false; r.bool_vrs.len()];
        r
    }

    /// Says once which outputs of `model` the rows leave out.
    pub fn warn_unrecorded(&self, model: &str) {
        if !self.unrecorded.is_empty() {
            log::warn!(
                "{model}: String outputs are not recorded: {}",
                self.unrecorded.join(", ")
            );
        }
    }

    /// Index of output `name` in a row.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The columns read by the call for base types `tys`, for messages.
    fn names_of(&self, tys: &[VarType]) -> Vec<&str> {
        self.names
            .iter()
            .zip(&self.slots)
            .filter(|(_, (ty, _))| tys.contains(ty))
            .map(|(n, _)| n.as_str())
            .collect()
    }

    /// Reads all outputs into `row` (resized to the number of columns); a failed call's error
    /// names the variables it asked for.
    pub fn read(&mut self, inst: &Instance, row: &mut Vec<f64>) -> Result<(), FmuError> {
        if !self.real_vrs.is_empty() {
            inst.get_real(&self.real_vrs, &mut self.reals)
                .map_err(|e| e.asking_for(&self.names_of(&[VarType::Real])))?;
        }
        if !self.int_vrs.is_empty() {
            inst.get_integer(&self.int_vrs, &mut self.ints)
                .map_err(|e| {
                    e.asking_for(&self.names_of(&[VarType::Integer, VarType::Enumeration]))
                })?;
        }
        if !self.bool_vrs.is_empty() {
            inst.get_boolean(&self.bool_vrs, &mut self.bools)
                .map_err(|e| e.asking_for(&self.names_of(&[VarType::Boolean])))?;
        }
        row.clear();
        row.extend(self.slots.iter().map(|&(ty, i)| match ty {
            VarType::Real => self.reals[i],
            VarType::Boolean => f64::from(u8::from(self.bools[i])),
            _ => f64::from(self.ints[i]),
        }));
        Ok(())
    }
}

/// Reads the recorded String variables of one instance: the columns `ghv simulate` writes
/// after the numbers of [`OutputReader`].
pub struct TextReader {
    pub names: Vec<String>,
    vrs: Vec<u32>,
    texts: Vec<String>,
}

impl TextReader {
    /// The String variables of `vars`, in their order.
    pub fn of<'v>(vars: impl IntoIterator<Item = &'v ScalarVariable>) -> Self {
        let (names, vrs): (Vec<String>, Vec<u32>) = vars
            .into_iter()
            .filter(|v| v.ty == VarType::String)
            .map(|v| (v.name.clone(), v.value_reference))
            .unzip();
        let texts = vec![String::new(); vrs.len()];
        TextReader { names, vrs, texts }
    }

    /// Reads the texts; they live until the next read.
    pub fn read(&mut self, inst: &Instance) -> Result<&[String], FmuError> {
        if !self.vrs.is_empty() {
            inst.get_string(&self.vrs, &mut self.texts).map_err(|e| {
                let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
                e.asking_for(&names)
            })?;
        }
        Ok(&self.texts)
    }
}

/// Splits `name=value` at the first `=`: the name trimmed, the value as written (a String
/// value is exactly the text after `=`; [`Value::parse`] trims numbers itself).
pub fn parse_assignment(text: &str) -> Result<(String, String), SimError> {
    text.split_once('=')
        .map(|(n, v)| (n.trim().to_string(), v.to_string()))
        .filter(|(n, _)| !n.is_empty())
        .ok_or_else(|| SimError::BadAssignment(text.to_string()))
}

/// When the first stopping signal came ([`stop_on_signals`]).
static FIRST_SIGNAL: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();

/// Signals within this time of the first count as the same request: `timeout` sends SIGTERM
/// to ghv and then to its process group, i.e. to ghv twice within microseconds.
const SAME_REQUEST: std::time::Duration = std::time::Duration::from_millis(500);

/// Makes SIGINT, SIGTERM and SIGHUP (on Windows, Ctrl-C and Ctrl-Break) ask the
/// stepping loops to stop (see [`check_interrupt`]), so that they return an error and every
/// instance and unpacked FMU folder is dropped as on any other error. A second signal, half a
/// second or more after the first, for a loop stuck inside an FMU, exits at once. A signal
/// the parent process ignores (SIGHUP under `nohup`) stays ignored, as the convention for
/// programs that catch signals has it.
pub fn stop_on_signals() -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let ignored = ignored_signals();
        let caught: Vec<i32> = [SIGINT, SIGTERM, SIGHUP]
            .into_iter()
            .filter(|s| !ignored.contains(s))
            .collect();
        let mut signals = signal_hook::iterator::Signals::new(&caught)?;
        // A thread of its own, not the signal handler, so it may print.
        std::thread::spawn(move || signals.forever().for_each(|_| on_signal()));
    }
    #[cfg(windows)]
    ctrlc::set_handler(on_signal).map_err(std::io::Error::other)?;
    Ok(())
}

/// The signals this process was started with ignored, from Linux's `/proc/self/status`
/// (`SigIgn`, a hexadecimal mask with bit n − 1 for signal n, 128 bits on MIPS: its last 16
/// digits hold the three asked about); none where that cannot be read.
#[cfg(unix)]
fn ignored_signals() -> Vec<i32> {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|status| {
            let mask = status
                .lines()
                .find_map(|l| l.strip_prefix("SigIgn:"))?
                .trim();
            u64::from_str_radix(mask.get(mask.len().saturating_sub(16)..)?, 16).ok()
        })
        .map_or_else(Vec::new, |mask| {
            (1..=64).filter(|n| (mask >> (n - 1)) & 1 == 1).collect()
        })
}

fn on_signal() {
    let now = std::time::Instant::now();
    if !same_request(*FIRST_SIGNAL.get_or_init(|| now), now) {
        // The loop may be stuck in an FMU's call, its binary running: its folder is removed
        // where the system allows, as is an archive `ghv pack` is still writing.
        let left: Vec<String> = crate::temporary::remove_all()
            .iter()
            .map(|path| path.display().to_string())
            .collect();
        let left = match left.is_empty() {
            true => String::new(),
            false => format!(", leaving {}", left.join(", ")),
        };
        eprintln!("ghv: error: interrupted twice: exiting now{left}");
        std::process::exit(130);
    }
}

/// Whether a signal at `now` repeats the request of the first, at `first`.
fn same_request(first: std::time::Instant, now: std::time::Instant) -> bool {
    now.duration_since(first) < SAME_REQUEST
}

/// Whether a signal asked to stop ([`stop_on_signals`]).
pub fn interrupted() -> bool {
    FIRST_SIGNAL.get().is_some()
}

/// An error once a signal asked to stop, at communication point `t` (s) of `grid`.
pub fn check_interrupt(grid: &TimeGrid, t: f64) -> Result<(), SimError> {
    match interrupted() {
        true => Err(SimError::Interrupted { t: grid.shown(t) }),
        false => Ok(()),
    }
}

/// `name` is no variable of `md`: the error, with the closest name of a variable `among`
/// accepts when one is close enough to be a slip (`redesign_tolerence`, `v0`), case included.
pub fn unknown(
    md: &ModelDescription,
    name: &str,
    among: impl Fn(&ScalarVariable) -> bool,
) -> SimError {
    SimError::UnknownVariable {
        model: md.model_name.clone(),
        name: name.to_string(),
        hint: hint(closest(md, name, among)),
    }
}

/// Variables a master may set: parameters and inputs (what a `--set` can mean).
pub fn is_settable(v: &ScalarVariable) -> bool {
    matches!(v.causality, Causality::Parameter | Causality::Input)
}

/// Any variable (what `--record` can mean).
pub fn any_variable(_: &ScalarVariable) -> bool {
    true
}

/// The variable of `md` that `among` accepts whose name is closest to `name` (Jaro–Winkler,
/// case ignored) if it is close enough to be a slip, with its score. `among` keeps a hint to
/// the kind of variable asked for: a mistyped `--set` name is not answered with an output.
pub fn closest<'m>(
    md: &'m ModelDescription,
    name: &str,
    among: impl Fn(&ScalarVariable) -> bool,
) -> Option<(f64, &'m ScalarVariable)> {
    md.variables
        .iter()
        .filter(|v| among(v))
        .map(|v| {
            (
                strsim::jaro_winkler(&name.to_lowercase(), &v.name.to_lowercase()),
                v,
            )
        })
        .filter(|(score, _)| *score >= 0.85)
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// " (did you mean …?)" for a [`closest`] variable, or empty.
pub fn hint(closest: Option<(f64, &ScalarVariable)>) -> String {
    closest.map_or(String::new(), |(_, v)| {
        format!(" (did you mean {}?)", v.name)
    })
}

/// Resolves `name` to a settable variable (parameter or input) and parses `text` for it.
pub fn settable(md: &ModelDescription, name: &str, text: &str) -> Result<(u32, Value), SimError> {
    let v = md
        .variable(name)
        .ok_or_else(|| unknown(md, name, is_settable))?;
    if !is_settable(v) {
        return Err(SimError::NotSettable {
            model: md.model_name.clone(),
            name: name.to_string(),
            causality: v.causality.as_str(),
        });
    }
    let value = Value::parse(v.ty, text).ok_or_else(|| SimError::BadValue {
        model: md.model_name.clone(),
        name: name.to_string(),
        ty: v.ty,
        text: text.to_string(),
    })?;
    Ok((v.value_reference, value))
}

/// The inputs of one base type an input table drives: their value references, the table
/// columns that feed them, and the buffer of one call.
struct Group<T> {
    vrs: Vec<u32>,
    cols: Vec<usize>,
    values: Vec<T>,
}

impl<T> Group<T> {
    fn new() -> Self {
        Group {
            vrs: Vec::new(),
            cols: Vec::new(),
            values: Vec::new(),
        }
    }

    fn push(&mut self, vr: u32, col: usize) {
        self.vrs.push(vr);
        self.cols.push(col);
    }

    /// The group's value references and its values in `row`, converted; `None` when empty.
    fn gather(&mut self, row: &[f64], convert: fn(f64) -> T) -> Option<(&[u32], &[T])> {
        if self.vrs.is_empty() {
            return None;
        }
        self.values.clear();
        self.values
            .extend(self.cols.iter().map(|&c| convert(row[c])));
        Some((&self.vrs, &self.values))
    }
}

/// The inputs an input table's columns drive, by base type.
struct InputColumns {
    reals: Group<f64>,
    ints: Group<i32>,
    bools: Group<bool>,
}

impl InputColumns {
    /// Resolves every column to an input and checks its values against the input's type by
    /// the rule of `--set` ([`Value::of_number`]): Integer and Enumeration columns hold whole
    /// numbers in `i32`'s range, Boolean columns 0 or 1 (or `true`/`false`); a String input
    /// cannot be driven from a table of numbers.
    fn new(md: &ModelDescription, table: &InputTable) -> Result<Self, SimError> {
        let mut c = InputColumns {
            reals: Group::new(),
            ints: Group::new(),
            bools: Group::new(),
        };
        let in_header = |source| SimError::BadColumn {
            path: table.path.clone(),
            source: Box::new(source),
        };
        // The time column is taken by its place, whatever its name; one named like an input
        // is a table without time, whose first input would be read as time.
        if let Some(v) = md
            .variable(&table.time_name)
            .filter(|v| v.causality == Causality::Input)
        {
            return Err(in_header(SimError::TimeColumnNamesAnInput {
                model: md.model_name.clone(),
                name: table.time_name.clone(),
                causality: v.causality.as_str(),
            }));
        }
        for (col, name) in table.names.iter().enumerate() {
            let v = md
                .variable(name)
                .ok_or_else(|| in_header(unknown(md, name, |v| v.causality == Causality::Input)))?;
            if v.causality != Causality::Input {
                return Err(in_header(SimError::NotAnInput {
                    model: md.model_name.clone(),
                    name: name.clone(),
                    causality: v.causality.as_str(),
                }));
            }
            // FMI 2.0 §2.2.7: a declared min/max bounds every value the master sets, so a
            // value outside is refused here, before anything runs, rather than by the FMU
            // (if at all) in the middle of the run.
            let (min, max) = v.bounds();
            if matches!(v.ty, VarType::Real | VarType::Integer) {
                let inside = |x: f64| min.is_none_or(|m| x >= m) && max.is_none_or(|m| x <= m);
                if let Some((line, value)) = table.misfit(col, inside) {
                    let shown = |b: &Option<String>, none: &str| {
                        b.clone().unwrap_or_else(|| none.to_string())
                    };
                    let unit = v.unit.as_deref().map_or(String::new(), |u| format!(" {u}"));
                    return Err(SimError::CellOutOfRange {
                        path: table.path.clone(),
                        line,
                        model: md.model_name.clone(),
                        name: name.clone(),
                        value,
                        range: format!(
                            "[{}, {}]{unit}",
                            shown(&v.min, "-inf"),
                            shown(&v.max, "inf")
                        ),
                    });
                }
            }
            let check = || match table.misfit(col, |x| Value::of_number(v.ty, x).is_some()) {
                Some((line, value)) => Err(SimError::BadCell {
                    path: table.path.clone(),
                    line,
                    model: md.model_name.clone(),
                    name: name.clone(),
                    ty: v.ty,
                    value,
                }),
                None => Ok(()),
            };
            let vr = v.value_reference;
            match v.ty {
                VarType::Real => c.reals.push(vr, col),
                VarType::Integer | VarType::Enumeration => {
                    check()?;
                    c.ints.push(vr, col);
                }
                VarType::Boolean => {
                    check()?;
                    c.bools.push(vr, col);
                }
                VarType::String => {
                    return Err(in_header(SimError::TextInput {
                        model: md.model_name.clone(),
                        name: name.clone(),
                    }))
                }
            }
        }
        Ok(c)
    }

    /// Sets the inputs from one row of the table (values checked by [`Self::new`]).
    fn apply(&mut self, inst: &mut Instance, row: &[f64]) -> Result<(), FmuError> {
        if let Some((vrs, values)) = self.reals.gather(row, |x| x) {
            inst.set_real(vrs, values)?;
        }
        if let Some((vrs, values)) = self.ints.gather(row, |x| x as i32) {
            inst.set_integer(vrs, values)?;
        }
        if let Some((vrs, values)) = self.bools.gather(row, |x| x != 0.0) {
            inst.set_boolean(vrs, values)?;
        }
        Ok(())
    }
}

/// What `ghv simulate` was asked to do.
pub struct SimulateRequest<'a> {
    pub sets: &'a [(String, String)],
    pub input: Option<&'a InputTable>,
    pub grid: TimeGrid,
    /// The relative tolerance for `fmi2SetupExperiment`, if one is asked for.
    pub tolerance: Option<f64>,
    /// The variables to record, by name (any causality); every output when `None`.
    pub record: Option<&'a [String]>,
}

/// A `ghv simulate` run that failed: why, and the rows it had written by then (0: the result
/// file was not created).
#[derive(Debug)]
pub struct Failed {
    pub error: SimError,
    pub rows: usize,
}

/// How a `ghv simulate` run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Simulated {
    /// Rows written, the initial one included.
    pub rows: usize,
    /// When the slave ended the simulation before the stop time (`fmi2Terminated`): the time
    /// it reached, the last row's.
    pub ended_at: Option<f64>,
}

/// A `ghv simulate` run whose request is checked against the model description: every `--set`
/// resolves to a settable variable with a valid value and every input column to an input its
/// values fit. Nothing is instantiated and no file is touched until [`Self::run`], so a
/// mistake in the request leaves an earlier result file as it was.
pub struct Simulation<'a> {
    fmu: &'a Fmu,
    req: &'a SimulateRequest<'a>,
    /// `--set` of parameters, sent before initialisation, and of inputs, sent in
    /// Initialization Mode (FMI 2.0 §4.2.4: inputs have no `initial`, so not before).
    parameters: Vec<(u32, Value)>,
    input_values: Vec<(u32, Value)>,
    inputs: Option<InputColumns>,
    reader: OutputReader,
    texts: TextReader,
}

impl<'a> Simulation<'a> {
    pub fn new(fmu: &'a Fmu, req: &'a SimulateRequest<'a>) -> Result<Self, SimError> {
        let md = &fmu.description;
        let (mut parameters, mut input_values) = (Vec::new(), Vec::new());
        for (name, text) in req.sets {
            let assignment = settable(md, name, text)?;
            match md.variable(name).map(|v| v.causality) {
                Some(Causality::Input) => input_values.push(assignment),
                _ => parameters.push(assignment),
            }
        }
        let inputs = req
            .input
            .map(|table| InputColumns::new(md, table))
            .transpose()?;
        let recorded: Vec<&ScalarVariable> = match req.record {
            None => md.with_causality(Causality::Output).collect(),
            // Blanks around a name are dropped, as in `--set` and an input table's header.
            Some(names) if names.iter().any(|n| n.trim().is_empty()) => {
                return Err(SimError::NothingToRecord)
            }
            Some(names) => {
                let mut recorded: Vec<&ScalarVariable> = Vec::new();
                for name in names {
                    let name = name.trim();
                    let v = md
                        .variable(name)
                        .ok_or_else(|| unknown(md, name, any_variable))?;
                    // A name given twice is one column, as in `ghv run --record`.
                    if !recorded.iter().any(|r| r.name == v.name) {
                        recorded.push(v);
                    }
                }
                recorded
            }
        };
        Ok(Simulation {
            fmu,
            req,
            parameters,
            input_values,
            inputs,
            reader: OutputReader::of(recorded.iter().copied()),
            texts: TextReader::of(recorded),
        })
    }

    /// The columns of a row after `time`: the numbers of [`OutputReader`], then the texts of
    /// [`TextReader`]; a variable named `time` itself (the independent variable, when asked
    /// for) takes the model identifier as prefix, so that no header names two columns.
    pub fn columns(&self) -> Vec<String> {
        let md = &self.fmu.description;
        self.reader
            .names
            .iter()
            .chain(&self.texts.names)
            .map(|n| {
                if n == TIME_COLUMN {
                    format!("{}.{n}", md.model_identifier)
                } else {
                    n.clone()
                }
            })
            .collect()
    }

    /// Simulates the FMU on the request's grid, writing `time` and every output per
    /// communication point to a CSV at `out` (header [`Self::columns`]). The inputs of each
    /// point t_k (the table's row at or before it, held: zero-order hold) are set after its
    /// row is read (those of t_0 in Initialization Mode, before row 0) and held over the step
    /// from t_k: each row is what the step to its time left, so an output with direct
    /// feedthrough, or a recorded input, shows the inputs held over that step, as FMPy,
    /// fmusim and fmi-sim record (FMI 2.0 §4.2.4 allows no read after a set without a step
    /// between). A slave may end the simulation early (a discarded step with
    /// `fmi2Terminated`): the last row is then at the time it reached.
    /// The file is created once the FMU is initialised and its first row read, so an FMU that
    /// refuses its parameters or cannot answer leaves an earlier result as it was; after
    /// that, on an error the rows so far are in it. A signal ([`stop_on_signals`]) ends the
    /// run with [`SimError::Interrupted`] before the next step.
    // Windows' larger paths take the error past clippy's 128 bytes; it is returned once a run.
    #[cfg_attr(windows, allow(clippy::result_large_err))]
    pub fn run(mut self, out: &Path) -> Result<Simulated, Failed> {
        let mut rows = 0;
        self.steps(out, &mut rows)
            .map_err(|error| Failed { error, rows })
    }

    fn steps(&mut self, out: &Path, rows: &mut usize) -> Result<Simulated, SimError> {
        let (md, grid) = (&self.fmu.description, self.req.grid);
        let columns = self.columns();
        let mut inst = self.fmu.instantiate(&md.model_identifier)?;
        inst.setup_experiment(self.req.tolerance, grid.start, Some(grid.t_end))?;
        for (vr, value) in &self.parameters {
            inst.set_value(*vr, value)?;
        }
        inst.enter_initialization_mode()?;
        for (vr, value) in &self.input_values {
            inst.set_value(*vr, value)?;
        }
        let table = self.req.input;
        let mut apply_inputs = |inst: &mut Instance, t: f64| -> Result<(), FmuError> {
            match (&mut self.inputs, table) {
                (Some(columns), Some(table)) => columns.apply(inst, table.at(t)),
                _ => Ok(()),
            }
        };
        apply_inputs(&mut inst, grid.start)?;
        inst.exit_initialization_mode()?;
        let (reader, texts) = (&mut self.reader, &mut self.texts);
        let mut row = Vec::new();
        reader.read(&inst, &mut row)?;
        let first_texts = texts.read(&inst)?;
        let mut out = CsvWriter::create(out, TIME_COLUMN, &columns)?;
        let mut non_finite = NonFinite::default();
        non_finite.tell(inst.name(), grid.shown(grid.start), &reader.names, &row);
        out.write_row_with_text(grid.start, &row, first_texts)?;
        *rows = 1;
        let mut record = |inst: &Instance, t: f64| -> Result<(), SimError> {
            reader.read(inst, &mut row)?;
            non_finite.tell(inst.name(), grid.shown(t), &reader.names, &row);
            Ok(out.write_row_with_text(t, &row, texts.read(inst)?)?)
        };
        for k in 0..grid.n {
            let (t, t_next) = (grid.t(k), grid.t(k + 1));
            check_interrupt(&grid, t)?;
            // The inputs of t are set after its row was read, for the step from t (those of
            // t_0 in Initialization Mode): FMI 2.0 §4.2.4 allows no fmi2Get after an fmi2Set
            // without a step between.
            if k > 0 {
                apply_inputs(&mut inst, t)?;
            }
            match inst.do_step(t, t_next - t)? {
                StepResult::Completed => {}
                StepResult::Discarded(reason) => {
                    return Err(SimError::Discarded {
                        instance: inst.name().to_string(),
                        t: grid.shown(t),
                        reason,
                    })
                }
                StepResult::Ended { at, .. } => {
                    if at > t {
                        record(&inst, at)?;
                        *rows += 1;
                    }
                    inst.terminate()?;
                    return Ok(Simulated {
                        rows: *rows,
                        ended_at: Some(at),
                    });
                }
            }
            record(&inst, t_next)?;
            *rows += 1;
        }
        inst.terminate()?;
        Ok(Simulated {
            rows: *rows,
            ended_at: None,
        })
    }
}

/// The columns already told to have come out NaN or infinite: a value the FMU returns is
/// written as it is (a result file says what the model did), and the user is told once per
/// column, at its first such row, rather than finding it in the file.
#[derive(Default)]
struct NonFinite {
    told: Vec<bool>,
}

impl NonFinite {
    /// Tells of each column of `row` (named `names`) that is not finite for the first time,
    /// at the row of time `shown` (s, as the grid writes it).
    fn tell(&mut self, instance: &str, shown: f64, names: &[String], row: &[f64]) {
        self.told.resize(row.len(), false);
        for ((told, &x), name) in self.told.iter_mut().zip(row).zip(names) {
            if !x.is_finite() && !*told {
                *told = true;
                log::warn!(
                    "{instance} at t = {} s: {name} is {x}, written as such (told once per \
                     column)",
                    format_number(shown)
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signals_within_half_a_second_of_the_first_are_one_request() {
        let first = std::time::Instant::now();
        let after = |ms| first + std::time::Duration::from_millis(ms);
        assert!(same_request(first, first));
        assert!(same_request(first, after(499)));
        assert!(!same_request(first, after(500)));
        assert!(!same_request(first, after(5000)));
    }

    #[test]
    fn grid_points_are_multiples_of_the_step() {
        let g = TimeGrid::new(400.0, 0.01).unwrap();
        assert_eq!(g.n, 40_000);
        assert_eq!(g.t(12_345), 12_345.0 * 0.01);
        assert_eq!(g.t(g.n), 400.0);
        assert!(g.uniform());
        let g = TimeGrid::new(1.05, 0.1).unwrap();
        assert_eq!(g.n, 11);
        assert_eq!(g.t(11), 1.05);
        assert!(!g.uniform());
        assert!(TimeGrid::new(0.3, 0.1).unwrap().uniform());
        assert!(
            TimeGrid::new(0.05, 0.1).unwrap().uniform(),
            "one step, of t_end"
        );
        assert!(TimeGrid::new(1.0, 0.0).is_err());
        assert!(TimeGrid::new(f64::NAN, 0.1).is_err());
        let g = TimeGrid::starting(2.0, 3.0, 0.25).unwrap();
        assert_eq!((g.n, g.t(0), g.t(3), g.t(4)), (4, 2.0, 2.75, 3.0));
        assert!(g.uniform());
        assert!(TimeGrid::starting(1.0, 1.0, 0.1).is_err());
        assert!(TimeGrid::starting(f64::NAN, 1.0, 0.1).is_err());
    }

    /// Every step of `g` has positive length and the points increase strictly, checked on
    /// the points themselves, as the master computes them.
    fn assert_strictly_increasing(g: &TimeGrid) {
        for k in 0..g.n {
            assert!(
                g.t(k + 1) > g.t(k),
                "t({}) = {} >= t({k}) = {}",
                k + 1,
                g.t(k + 1),
                g.t(k)
            );
        }
    }

    #[test]
    fn messages_show_grid_points_at_the_grid_resolution() {
        let g = TimeGrid::new(400.0, 0.01).unwrap();
        assert_eq!(g.t(635), 6.3500000000000005);
        assert_eq!(format_number(g.shown(g.t(635))), "6.35");
        assert_eq!(format_number(g.shown(g.t(12_096))), "120.96");
        let e = SimError::Interrupted {
            t: g.shown(g.t(12_096)),
        };
        assert_eq!(e.to_string(), "interrupted at t = 120.96 s");
        // A start or stop time with more decimals than the step keeps them.
        let g = TimeGrid::starting(0.005, 1.0, 0.1).unwrap();
        assert_eq!(format_number(g.shown(g.t(3))), "0.305");
        // A step with no short decimal form leaves the point as computed.
        assert_eq!(shown_time(2.0 / 3.0, &[1.0 / 3.0]), 2.0 / 3.0);
        assert_eq!(decimals(0.025), Some(3));
        assert_eq!(decimals(3.0), Some(0));
    }

    #[test]
    fn long_spans_get_no_empty_last_step() {
        // A whole number of steps whose ratio rounds above it: an absolute slack of 1e-9
        // steps gave a 987654322nd step of length 0.
        let g = TimeGrid::new(9876543.21, 0.01).unwrap();
        assert_eq!(g.n, 987_654_321);
        assert!(g.t(g.n) - g.t(g.n - 1) > 0.0);
        assert!(g.uniform());
        // Near the end of a long span, late in a grid that is not whole.
        let g = TimeGrid::starting(1e6, 1e6 + 1000.05, 0.1).unwrap();
        assert_eq!(g.n, 10_001);
        assert!(!g.uniform());
        for k in g.n - 3..g.n {
            assert!(g.t(k + 1) > g.t(k));
        }
        let g = TimeGrid::starting(-3.0, 3.0, 0.3).unwrap();
        assert_eq!(g.n, 20);
        assert_strictly_increasing(&g);
        assert!(g.uniform());
    }

    #[test]
    fn grids_the_doubles_cannot_hold_are_refused() {
        let problem =
            |start: f64, t_end: f64, step: f64| match TimeGrid::starting(start, t_end, step) {
                Err(SimError::BadGrid { problem, .. }) => problem,
                other => panic!("{start} {t_end} {step}: {other:?}"),
            };
        assert!(problem(-1e308, 1e308, 1e307).contains("overflows"));
        assert!(problem(1e6, 1000000.5, 1e-11).contains("below the time resolution"));
        assert!(problem(1.0, 1.0000000000000002, 1e-20).contains("below the time resolution"));
        assert!(problem(0.0, 1.0, 0.0).contains("positive"));
        assert!(problem(0.0, f64::INFINITY, 0.1).contains("finite"));
        assert!(problem(1.0, 0.5, 0.1).contains("after the start"));
        // The message names no option: `ghv run` has no start time to set.
        let e = TimeGrid::new(1.0, 0.0).unwrap_err().to_string();
        assert_eq!(e, "cannot step from t = 0 s to the stop time 1 s in steps of 0 s: the step must be positive");
        // Just above the resolution the points still increase strictly.
        let g = TimeGrid::starting(1e6, 1e6 + 1e-6, 1.9e-9).unwrap();
        assert_strictly_increasing(&g);
        assert!(g.n > 500);
    }

    #[test]
    fn assignments_split_at_the_first_equals() {
        assert_eq!(
            parse_assignment("tau = 0.3").unwrap(),
            ("tau".to_string(), " 0.3".to_string())
        );
        assert_eq!(
            parse_assignment("s=  a = b  ").unwrap(),
            ("s".to_string(), "  a = b  ".to_string()),
            "the value is the text after the first ="
        );
        assert!(parse_assignment("tau").is_err());
        assert!(parse_assignment("=1").is_err());
    }

    fn md() -> ModelDescription {
        ModelDescription::parse(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
            <CoSimulation modelIdentifier="M"/>
            <ModelVariables>
              <ScalarVariable name="p" valueReference="1" causality="parameter" variability="fixed"><Integer start="1"/></ScalarVariable>
              <ScalarVariable name="y" valueReference="2" causality="output"><Real/></ScalarVariable>
              <ScalarVariable name="b" valueReference="3" causality="output"><Boolean/></ScalarVariable>
            </ModelVariables></fmiModelDescription>"#,
        )
        .unwrap()
    }

    #[test]
    fn only_parameters_and_inputs_are_settable() {
        let md = md();
        assert_eq!(settable(&md, "p", "4").unwrap(), (1, Value::Integer(4)));
        assert!(matches!(
            settable(&md, "p", "x"),
            Err(SimError::BadValue { .. })
        ));
        assert!(matches!(
            settable(&md, "y", "1"),
            Err(SimError::NotSettable { .. })
        ));
        assert!(matches!(
            settable(&md, "zz", "1"),
            Err(SimError::UnknownVariable { .. })
        ));
        // A slip of a letter or of case names the variable meant; a name far from all does not.
        let e = settable(&md, "P", "1").unwrap_err().to_string();
        assert!(e.ends_with("has no variable P (did you mean p?)"), "{e}");
        let e = settable(&md, "zz", "1").unwrap_err().to_string();
        assert!(e.ends_with("has no variable zz"), "{e}");
    }

    #[test]
    fn output_reader_lists_outputs_in_order() {
        let r = OutputReader::new(&md());
        assert_eq!(r.names, ["y", "b"]);
        assert!(r.unrecorded.is_empty());
        assert_eq!(r.column("b"), Some(1));
    }
}
