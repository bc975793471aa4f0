//! The `ghv` command line: argument parsing and the one-line error report.

use crate::csv::InputTable;
use crate::fmu::Fmu;
use crate::licenses;
use crate::master::{self, SimulateRequest, Simulation, TimeGrid};
use crate::pack;
use crate::paper::{self, RunRequest};
use crate::platform;
use crate::run::Method;
use crate::ssp;
use crate::summary::Case;
use crate::tables;
use crate::text::printable;
use clap::{Parser, Subcommand};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "ghv",
    version,
    about = "FMI 2.0 Co-Simulation master for the elastic hypersonic vehicle FMUs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate any single FMI 2.0 Co-Simulation FMU and write its outputs as CSV.
    Simulate {
        /// The .fmu archive.
        fmu: PathBuf,
        /// Set a parameter before initialisation or an input in Initialization Mode (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = assignment)]
        sets: Vec<(String, String)>,
        /// CSV with a time column then input columns by name (held between rows).
        #[arg(long)]
        input: Option<PathBuf>,
        /// Start time in seconds (default: the FMU's DefaultExperiment, else 0).
        #[arg(long, allow_negative_numbers = true)]
        start_time: Option<f64>,
        /// Stop time in seconds (default: the FMU's DefaultExperiment, else the start + 1).
        #[arg(long, visible_alias = "stop-time", allow_negative_numbers = true)]
        t_end: Option<f64>,
        /// Communication step in seconds (default: the FMU's DefaultExperiment, else 1/500 of
        /// the span).
        #[arg(long, allow_negative_numbers = true)]
        step: Option<f64>,
        /// Relative tolerance for the FMU's own solver, passed in fmi2SetupExperiment
        /// (default: the FMU's DefaultExperiment, else none).
        #[arg(long, allow_negative_numbers = true)]
        tolerance: Option<f64>,
        /// Variables to record, by name, comma-separated, repeatable (default: every output;
        /// any variable may be named, parameters and locals too); a comma inside a structured
        /// name's brackets or quotes belongs to the name (`A[1,2]`).
        #[arg(long)]
        record: Option<Vec<String>>,
        /// Result CSV (default: <model identifier>_out.csv).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Fly the paper's case (+dv, +dh from the plant's trim) with the plant and controller FMUs.
    Run {
        /// Design method: m1 (robust), m2 (rank-one), m2b (unoptimised KNV), both (M1 and M2)
        /// or all three.
        #[arg(long, value_enum, default_value = "both", ignore_case = true)]
        method: MethodArg,
        /// The plant's initial speed V0, m/s: it starts at its trim there, and the controller
        /// takes its trim point and initial model from the plant's trim values [default: the
        /// plant's own, 3026 for ElasticGHV]
        #[arg(long = "V0", allow_negative_numbers = true)]
        v0: Option<f64>,
        /// The plant's initial altitude h0, m (as --V0) [default: the plant's own, 30000 for
        /// ElasticGHV]
        #[arg(long = "h0", allow_negative_numbers = true)]
        h0: Option<f64>,
        /// Velocity command step, m/s (trim V + dv must be positive).
        #[arg(long, allow_negative_numbers = true, default_value_t = paper::DV_MPS)]
        dv: f64,
        /// Altitude command step, m (trim h + dh must be positive).
        #[arg(long, allow_negative_numbers = true, default_value_t = paper::DH_M)]
        dh: f64,
        /// Stop time, s.
        #[arg(
            long,
            visible_alias = "stop-time",
            allow_negative_numbers = true,
            default_value_t = paper::T_END_S
        )]
        t_end: f64,
        /// Communication step, s (one step of t_end if longer).
        #[arg(long, allow_negative_numbers = true, default_value_t = paper::STEP_S)]
        step: f64,
        /// Plant FMU (default: ElasticGHV packed from this build).
        #[arg(long)]
        plant: Option<PathBuf>,
        /// Controller FMU (default: AdaptivePIF packed from this build).
        #[arg(long)]
        controller: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "results/paper")]
        out: PathBuf,
        /// Set a controller parameter before initialisation (repeatable), e.g.
        /// `--set redesign_tolerance=1e-6`; it wins over the value taken from the plant's trim.
        /// `method` comes from `--method`, and the inputs (`V_ref`, `h_ref`, the measurements)
        /// are driven by the run, so neither can be set.
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = assignment)]
        sets: Vec<(String, String)>,
        /// Set a plant parameter before initialisation (repeatable), e.g. `--set-plant C_Pde=0`
        /// (no elevon hinge force: the bending modes unforced). The plant trims with it, and
        /// the controller takes that trim. V0, h0 come from --V0, --h0; the inputs are driven.
        #[arg(long = "set-plant", value_name = "NAME=VALUE", value_parser = assignment)]
        plant_sets: Vec<(String, String)>,
        /// Record these variables too, comma-separated (every output of both FMUs is always
        /// recorded), e.g. `--record A_hat_12,B_hat_12` for the controller's identified model;
        /// a name both FMUs have takes its model identifier as prefix (`AdaptivePIF.V`, the
        /// controller's measured V). Repeatable; a comma inside brackets or quotes belongs to
        /// the name, as for `ghv simulate`.
        #[arg(long, value_name = "NAMES")]
        record: Vec<String>,
    },
    /// The paper's Table I (trim) beside the plant model's trim.
    Trim {
        #[command(flatten)]
        at: Condition,
    },
    /// The paper's Table II (open-loop poles) beside the plant model's linearisation, and the
    /// rigid model A0, B0 there (the controller's initial model).
    Linearize {
        #[command(flatten)]
        at: Condition,
        /// Print only the controller's trim point and initial model at (V, h) as `name=value`
        /// lines, each usable as `ghv run --set`.
        #[arg(long)]
        controller_params: bool,
    },
    /// What an FMU's modelDescription.xml says: the model, its capabilities, its default
    /// experiment and every variable (nothing is loaded or run); for an SSP archive (.ssp),
    /// its components, connections and parameter values, and what does not fit its FMUs.
    Info {
        /// The .fmu (or .ssp) archive.
        fmu: PathBuf,
    },
    /// Write ElasticGHV.fmu, AdaptivePIF.fmu and PaperCase.ssp (both FMUs connected, with the
    /// paper's commands, for SSP tools).
    Pack {
        /// Output folder.
        #[arg(long, default_value = ".")]
        out: PathBuf,
        /// Folder of this platform's FMU libraries to pack (`libElasticGHV.so`,
        /// `libAdaptivePIF.so`; `ElasticGHV.dll`, `AdaptivePIF.dll` for ghv.exe), e.g. the
        /// portable build of `scripts/portable` [default: beside this ghv]
        #[arg(long, value_name = "DIR")]
        libs: Option<PathBuf>,
        /// Also pack the libraries built for another FMI platform, from the folder cargo put
        /// them in, e.g. `win64=target/x86_64-pc-windows-gnu/release` (`ElasticGHV.dll`,
        /// `AdaptivePIF.dll`); may be given once per platform
        #[arg(long, value_name = "PLATFORM=DIR", value_parser = platform_folder)]
        platform: Vec<(String, PathBuf)>,
        /// A licence or copyright file to carry in each FMU's
        /// `documentation/licenses/third-party/NAME/`, for what a library links that is no
        /// crate (e.g. the C runtime of a Windows build); may be given more than once
        #[arg(long, value_name = "NAME=FILE", value_parser = notice)]
        notice: Vec<licenses::Notice>,
    },
}

/// The flight condition and plant constants `trim` and `linearize` take.
#[derive(clap::Args)]
struct Condition {
    /// Speed, m/s (`--V0`, as `ghv run` calls it, is another name).
    #[arg(
        long = "V",
        visible_alias = "V0",
        allow_negative_numbers = true,
        default_value_t = tables::PAPER_V_MPS
    )]
    v: f64,
    /// Altitude, m (`--h0` is another name).
    #[arg(
        long,
        visible_alias = "h0",
        allow_negative_numbers = true,
        default_value_t = tables::PAPER_H_M
    )]
    h: f64,
    /// Flight-path angle, rad (`--gamma0`, the plant's name, is another); 0 is level flight.
    #[arg(
        long,
        visible_alias = "gamma0",
        allow_negative_numbers = true,
        default_value_t = tables::PAPER_GAMMA_RAD
    )]
    gamma: f64,
    /// Set a plant constant first (repeatable), as `ghv run --set-plant` does, e.g.
    /// `--set-plant CM_a=4.5`: the trim and linearisation of the model so changed.
    #[arg(long = "set-plant", value_name = "NAME=VALUE", value_parser = assignment)]
    plant_sets: Vec<(String, String)>,
}

impl Condition {
    fn at(self) -> tables::At {
        tables::At {
            v_mps: self.v,
            h_m: self.h,
            gamma_rad: self.gamma,
            plant_sets: self.plant_sets,
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum MethodArg {
    M1,
    M2,
    M2b,
    Both,
    All,
}

impl MethodArg {
    fn methods(self) -> Vec<Method> {
        match self {
            MethodArg::M1 => vec![Method::M1],
            MethodArg::M2 => vec![Method::M2],
            MethodArg::M2b => vec![Method::M2b],
            MethodArg::Both => vec![Method::M1, Method::M2],
            MethodArg::All => vec![Method::M1, Method::M2, Method::M2b],
        }
    }
}

/// Runs the command line and turns any error into one line on stderr and exit status 1
/// (usage errors are clap's: its message and exit status 2). Log records are lines like the
/// errors, `ghv: warning: ...`, an FMU's warnings and errors among them
/// (`ghv: warning: <instance> at t = ... s: ...`); every FMU message, when `RUST_LOG` asks for
/// target `fmu`, is `fmu: <level>: <instance> [<category>] ...`.
pub fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn,fmu=off"))
        .format(|f, record| {
            let level = match record.level() {
                log::Level::Error => "error",
                log::Level::Warn => "warning",
                log::Level::Info => "info",
                log::Level::Debug => "debug",
                log::Level::Trace => "trace",
            };
            // An FMU's messages are told apart from the master's own.
            let source = if record.target() == "fmu" {
                "fmu"
            } else {
                "ghv"
            };
            let text = record.args().to_string();
            writeln!(f, "{source}: {level}: {}", printable(&text, LINE))
        })
        .init();
    let cli = Cli::parse();
    if let Err(e) = master::stop_on_signals() {
        log::warn!("cannot catch interrupts ({e}): an interrupted run leaves its temporary files");
    }
    let code = match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stops early (`ghv trim | head -1`) is not an error of the command.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ghv: error: {}", printable(&one_line(&e), LINE));
            ExitCode::FAILURE
        }
    };
    // Every FMU has gone but one whose binary stays loaded (a step left running in it).
    for path in crate::temporary::remove_all() {
        log::warn!(
            "cannot remove the temporary file or folder {}",
            path.display()
        );
    }
    code
}

/// The error chain on one line. Our errors show their cause in their own text (and also link it
/// as `source`), so a cause already quoted is not repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
    }
    line.replace('\n', " ")
}

/// Whether `e` is stdout's reader gone. A result file that is a pipe whose reader quit is
/// a result not written, an error like any other.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<StdoutError>()
            .is_some_and(|StdoutError(io)| io.kind() == io::ErrorKind::BrokenPipe)
    })
}

/// A failed write to stdout.
#[derive(Debug, thiserror::Error)]
#[error("cannot write to stdout: {0}")]
struct StdoutError(io::Error);

/// What a line of a log or an error keeps of other tools' text: its tabs.
const LINE: &[char] = &['\t'];
/// What a report keeps: tabs and line ends.
const LINES: &[char] = &['\t', '\n'];

/// Writes to stdout, returning the error `print!` would panic on.
fn say(text: &str) -> Result<(), StdoutError> {
    let mut out = io::stdout().lock();
    out.write_all(printable(text, LINES).as_bytes())
        .and_then(|()| out.flush())
        .map_err(StdoutError)
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate {
            fmu,
            sets,
            input,
            start_time,
            t_end,
            step,
            tolerance,
            record,
            out,
        } => simulate(
            fmu,
            &sets,
            input,
            Experiment {
                start_time,
                t_end,
                step,
                tolerance,
            },
            record.map(|r| name_list(&r)).as_deref(),
            out,
        ),
        Command::Run {
            method,
            v0,
            h0,
            dv,
            dh,
            t_end,
            step,
            plant,
            controller,
            out,
            sets,
            plant_sets,
            record,
        } => say(&paper::run(&RunRequest {
            record: name_list(&record),
            controller_sets: sets,
            plant_sets,
            methods: method.methods(),
            case: Case {
                v0,
                h0,
                dv,
                dh,
                t_end,
                step,
            },
            plant,
            controller,
            out: folder(out)?,
        })?)
        .map_err(Into::into),
        Command::Trim { at } => Ok(say(&tables::trim_table(&at.at())?)?),
        Command::Linearize {
            at,
            controller_params,
        } => Ok(say(&if controller_params {
            tables::controller_parameters(&at.at())?
        } else {
            tables::linearize_table(&at.at())?
        })?),
        Command::Info { fmu } => match crate::fmu::read_description(&fmu) {
            Err(crate::fmu::FmuError::SspNotFmu { .. }) => {
                Ok(say(&crate::info::system_report(&crate::ssd::read(&fmu)?))?)
            }
            read => {
                let (md, contents) = read?;
                Ok(say(&crate::info::report(&md, &contents))?)
            }
        },
        Command::Pack {
            out,
            libs,
            platform,
            notice,
        } => {
            let out = folder(out)?;
            // FMUs to hand on carry their crates' licences (`ghv run` flies its own without).
            pack::PLANT.check_licences()?;
            pack::CONTROLLER.check_licences()?;
            let extras = pack::Extras {
                platforms: platform,
                notices: notice,
            };
            let (plant, controller) = match &libs {
                Some(libs) => (
                    pack::PLANT.pack_from(libs, &extras, &out)?,
                    pack::CONTROLLER.pack_from(libs, &extras, &out)?,
                ),
                None => (
                    pack::PLANT.pack_into(&extras, &out)?,
                    pack::CONTROLLER.pack_into(&extras, &out)?,
                ),
            };
            let (plant_md, controller_md) =
                (pack::PLANT.description()?, pack::CONTROLLER.description()?);
            let ssp = ssp::PaperCase::new(&plant_md, &controller_md)?.write(
                &out,
                plant.path(),
                controller.path(),
            )?;
            // Renamed into place only now that all three are whole, and all three before
            // anything is printed: a pack that fails while writing leaves the folder as it
            // was, not one FMU of the two (only a rename itself failing could, which a
            // folder in the way of one would do: refused first).
            for staged in [&plant, &controller, &ssp] {
                staged.replaceable()?;
            }
            let mut written = Vec::new();
            for staged in [plant, controller, ssp] {
                written.push(staged.persist()?);
            }
            for path in written {
                say(&format!("{}\n", path.display()))?;
            }
            Ok(())
        }
    }
}

/// `path` as an output folder: refused when it is an existing file, which creating the folder
/// would report only as "File exists".
fn folder(path: PathBuf) -> anyhow::Result<PathBuf> {
    if path.exists() && !path.is_dir() {
        anyhow::bail!("{} is a file, not a folder", path.display());
    }
    Ok(path)
}

/// Refuses a result path that is one of the command's own inputs (the FMU or the input table),
/// which writing the result would destroy.
fn not_an_input(out: &Path, inputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    if !out.exists() {
        return Ok(()); // Not there yet, so none of the inputs.
    }
    for (what, input) in inputs {
        if same_file(out, input) {
            anyhow::bail!(
                "--out {} is the {what}; writing the result there would destroy it",
                out.display()
            );
        }
    }
    Ok(())
}

/// `--set NAME=VALUE`: split at the first `=`, a usage error (clap's) when it has none.
fn assignment(arg: &str) -> Result<(String, String), String> {
    master::parse_assignment(arg).map_err(|_| "expected NAME=VALUE".to_owned())
}

/// `--platform PLATFORM=DIR`: an FMI 2.0 platform (§2.4) and a folder.
fn platform_folder(arg: &str) -> Result<(String, PathBuf), String> {
    let (name, dir) = arg
        .split_once('=')
        .ok_or("expected PLATFORM=DIR, e.g. win64=target/x86_64-pc-windows-gnu/release")?;
    if !platform::ALL.contains(&name) {
        return Err(format!(
            "{name:?} is no FMI 2.0 platform (one of {})",
            platform::ALL.join(", ")
        ));
    }
    if dir.is_empty() {
        return Err(format!("{name}= names no folder"));
    }
    Ok((name.to_owned(), PathBuf::from(dir)))
}

/// `--notice NAME=FILE`: the file read now, carried under NAME.
fn notice(arg: &str) -> Result<licenses::Notice, String> {
    let (name, file) = arg.split_once('=').ok_or("expected NAME=FILE")?;
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_.+".contains(c);
    if name.is_empty() || name.starts_with('.') || !name.chars().all(plain) {
        return Err(format!(
            "{name:?} is no folder name (letters, digits, - _ . +, not starting with .)"
        ));
    }
    let path = Path::new(file);
    let text = std::fs::read(path).map_err(|e| format!("{file}: {e}"))?;
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| format!("{file} names no file"))?;
    Ok(licenses::Notice {
        name: name.to_owned(),
        file_name,
        text: String::from_utf8_lossy(&text).into_owned(),
    })
}

/// Whether two paths name one file. On Unix compared as files (device and inode), so that
/// another name of it (a `..` detour, a symbolic or a hard link) is caught too; from their
/// metadata, since opening a path to compare could block (a named pipe).
#[cfg(unix)]
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => (a.dev(), a.ino()) == (b.dev(), b.ino()),
        _ => false,
    }
}

/// Whether two paths name one file: elsewhere their canonical paths are compared (a `..`
/// detour and a symbolic link are caught; another hard link of the file is not).
#[cfg(not(unix))]
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// The experiment asked for on the command line; what it leaves open comes from the FMU's
/// `DefaultExperiment`.
struct Experiment {
    start_time: Option<f64>,
    t_end: Option<f64>,
    step: Option<f64>,
    tolerance: Option<f64>,
}

/// The variable names of `--record` values: each split at its commas, but not at a comma
/// inside the brackets, the parentheses or a quoted identifier of an FMI 2.0 structured name
/// (§2.2.9: `A[1,2]`, `der(x,2)`, `'x,y'.z`, with `\'` an escaped quote), which belongs to the
/// name. A quote opens a quoted identifier only where an identifier starts (at the start of a
/// name, after a `.` or `der(`), so a flat name with a `'` in it is split as any other.
fn name_list(values: &[String]) -> Vec<String> {
    let mut names = Vec::new();
    for value in values {
        let (mut depth, mut quoted, mut escaped) = (0_usize, false, false);
        let mut name = String::new();
        for c in value.chars() {
            let at_identifier = name.is_empty() || name.ends_with(['.', '(']);
            match c {
                _ if escaped => escaped = false,
                '\\' if quoted => escaped = true,
                '\'' if quoted => quoted = false,
                '\'' if at_identifier => quoted = true,
                _ if quoted => {}
                '[' | '(' => depth += 1,
                ']' | ')' => depth = depth.saturating_sub(1),
                ',' if depth == 0 => {
                    names.push(std::mem::take(&mut name));
                    continue;
                }
                _ => {}
            }
            name.push(c);
        }
        names.push(name);
    }
    names
}

fn simulate(
    path: PathBuf,
    sets: &[(String, String)],
    input: Option<PathBuf>,
    asked: Experiment,
    record: Option<&[String]>,
    out: Option<PathBuf>,
) -> anyhow::Result<()> {
    let input_table = input.as_deref().map(InputTable::read).transpose()?;
    let fmu = Fmu::open(&path)?;
    let de = fmu.description.default_experiment.unwrap_or_default();
    let start = asked.start_time.or(de.start_time).unwrap_or(0.0);
    let t_end = asked.t_end.or(de.stop_time).unwrap_or(start + 1.0);
    let step = asked
        .step
        .or(de.step_size)
        .unwrap_or((t_end - start) / 500.0);
    let tolerance = asked.tolerance.or(de.tolerance);
    if let Some(t) = tolerance.filter(|t| !(t.is_finite() && *t > 0.0)) {
        anyhow::bail!("the tolerance must be finite and positive, got {t}");
    }
    // A grid that cannot be stepped may be the FMU's own DefaultExperiment: say so.
    let from_fmu: Vec<&str> = [
        (
            "startTime",
            asked.start_time.is_none() && de.start_time.is_some(),
        ),
        ("stopTime", asked.t_end.is_none() && de.stop_time.is_some()),
        ("stepSize", asked.step.is_none() && de.step_size.is_some()),
    ]
    .iter()
    .filter(|(_, taken)| *taken)
    .map(|(name, _)| *name)
    .collect();
    let grid = TimeGrid::starting(start, t_end, step).map_err(|e| match from_fmu.as_slice() {
        [] => anyhow::Error::new(e),
        taken => anyhow::anyhow!(
            "{e} ({} from the FMU's DefaultExperiment; --start-time, --t-end and --step \
             override it)",
            taken.join(", ")
        ),
    })?;
    grid.check(&fmu.description)?;
    let out = out
        .unwrap_or_else(|| PathBuf::from(format!("{}_out.csv", fmu.description.model_identifier)));
    let mut inputs = vec![("FMU", path.as_path())];
    inputs.extend(input.as_deref().map(|p| ("input file", p)));
    not_an_input(&out, &inputs)?;
    let req = SimulateRequest {
        sets,
        input: input_table.as_ref(),
        grid,
        tolerance,
        record,
    };
    let done = Simulation::new(&fmu, &req)?.run(&out).map_err(|failed| {
        let kept = match failed.rows {
            0 => format!(" (no rows are kept: {} is as it was)", out.display()),
            1 => format!(" (1 row so far is in {})", out.display()),
            n => format!(" ({n} rows so far are in {})", out.display()),
        };
        anyhow::Error::new(failed.error).context(format!("simulating {}{kept}", path.display()))
    })?;
    if let Some(at) = done.ended_at {
        log::warn!(
            "{} ended the simulation at t = {at} s, before the stop time {t_end} s (fmi2Terminated)",
            fmu.description.model_identifier
        );
    }
    let rows = match done.rows {
        1 => "1 row".to_string(),
        n => format!("{n} rows"),
    };
    log::info!("{rows} written to {}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_lists_split_at_commas_outside_structured_names() {
        let values = |v: &[&str]| name_list(&v.iter().map(|s| s.to_string()).collect::<Vec<_>>());
        assert_eq!(values(&["a,b", "c"]), ["a", "b", "c"]);
        assert_eq!(values(&["A[1,2],x"]), ["A[1,2]", "x"]);
        assert_eq!(values(&["m.A[1,2].b[3,4]"]), ["m.A[1,2].b[3,4]"]);
        assert_eq!(values(&[r"'x,y'.z,w"]), [r"'x,y'.z", "w"]);
        // An escaped quote does not end the quoted identifier.
        assert_eq!(values(&[r"'a\',b',c"]), [r"'a\',b'", "c"]);
        assert_eq!(values(&["der(x,2),der(y)"]), ["der(x,2)", "der(y)"]);
        assert_eq!(values(&["der(m.A[1,2]),z"]), ["der(m.A[1,2])", "z"]);
        // A quote inside a flat name is no quoted identifier.
        assert_eq!(values(&["x',y"]), ["x'", "y"]);
        assert_eq!(values(&["der('a,b'),c"]), ["der('a,b')", "c"]);
        // An empty piece stays, to be refused as no variable.
        assert_eq!(values(&["a,,b"]), ["a", "", "b"]);
    }

    #[derive(Debug, thiserror::Error)]
    #[error("cannot read x.fmu: {source}")]
    struct Quoting {
        source: io::Error,
    }

    #[test]
    fn pack_takes_platform_folders_and_notices() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("copyright");
        std::fs::write(&file, "notice text").unwrap();
        let notice_arg = format!("mingw-w64-runtime={}", file.display());
        let cli = Cli::try_parse_from([
            "ghv",
            "pack",
            "--platform",
            "win64=dlls",
            "--notice",
            notice_arg.as_str(),
        ])
        .unwrap();
        let Command::Pack {
            platform,
            notice: notices,
            ..
        } = cli.command
        else {
            panic!("not pack");
        };
        assert_eq!(platform, [("win64".to_owned(), PathBuf::from("dlls"))]);
        assert_eq!(
            (notices[0].name.as_str(), notices[0].file_name.as_str()),
            ("mingw-w64-runtime", "copyright")
        );
        assert_eq!(notices[0].text, "notice text");
        for bad in ["win64", "windows=dlls", "=dlls", "win64="] {
            assert!(platform_folder(bad).is_err(), "{bad}");
        }
        for bad in ["copyright".to_owned(), format!("../x={}", file.display())] {
            assert!(notice(&bad).is_err(), "{bad}");
        }
        let missing = dir.path().join("none");
        let e = notice(&format!("n={}", missing.display())).unwrap_err();
        assert!(e.contains("none"), "{e}");
    }

    /// The names users carry over from one command to another: `ghv run`'s --V0, --h0 on
    /// trim and linearize, and the method as the docs write it (M1).
    #[test]
    fn names_carry_over_between_commands() {
        let cli = Cli::try_parse_from(["ghv", "trim", "--V0", "3100", "--h0", "31000"]).unwrap();
        assert!(
            matches!(cli.command, Command::Trim { at: Condition { v, h, .. } } if (v, h) == (3100.0, 31_000.0))
        );
        let cli = Cli::try_parse_from(["ghv", "linearize", "--V0", "3100"]).unwrap();
        assert!(
            matches!(cli.command, Command::Linearize { at: Condition { v, .. }, .. } if v == 3100.0)
        );
        let cli = Cli::try_parse_from(["ghv", "run", "--method", "M2B"]).unwrap();
        assert!(matches!(
            cli.command,
            Command::Run {
                method: MethodArg::M2b,
                ..
            }
        ));
    }

    #[test]
    fn numbers_may_be_negative() {
        let cli = Cli::try_parse_from(["ghv", "run", "--dv", "-50", "--dh", "-500"]).unwrap();
        assert!(matches!(cli.command, Command::Run { dv, dh, .. } if dv == -50.0 && dh == -500.0));
        let cli = Cli::try_parse_from(["ghv", "run", "--stop-time", "20"]).unwrap();
        assert!(matches!(cli.command, Command::Run { t_end, .. } if t_end == 20.0));
        let args = [
            "ghv",
            "simulate",
            "x.fmu",
            "--start-time",
            "-1",
            "--t-end",
            "-0.5",
        ];
        let cli = Cli::try_parse_from(args).unwrap();
        assert!(matches!(
            cli.command,
            Command::Simulate { start_time: Some(s), t_end: Some(e), .. } if s == -1.0 && e == -0.5
        ));
    }

    #[test]
    fn a_quoted_cause_is_not_repeated_but_context_is_kept() {
        let e = anyhow::Error::new(Quoting {
            source: io::Error::other("no EOCD\nfound"),
        })
        .context("opening the plant");
        assert_eq!(
            one_line(&e),
            "opening the plant: cannot read x.fmu: no EOCD found"
        );
    }
}
