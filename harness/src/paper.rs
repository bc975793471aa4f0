//! `ghv run`: the paper's case for the chosen methods, then `summary.json`, the figures and the
//! claims table.

use crate::claims;
use crate::fmu::Fmu;
use crate::master::TimeGrid;
use crate::pack;
use crate::plots;
use crate::run::{self, Assignments, Coupled, Flight, Method, Pair};
use crate::summary::{self, Case, RunSummary, Summary};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The paper's case (section VII): commands of +300 m/s and +3660 m from the trim, flown for
/// 400 s with a communication step of 10 ms (`ghv run`'s defaults, and `PaperCase.ssp`'s).
pub const DV_MPS: f64 = 300.0;
pub const DH_M: f64 = 3660.0;
pub const T_END_S: f64 = 400.0;
pub const STEP_S: f64 = 0.01;

pub struct RunRequest {
    pub methods: Vec<Method>,
    pub case: Case,
    pub plant: Option<PathBuf>,
    pub controller: Option<PathBuf>,
    /// Controller parameters set before initialisation (name, value as text).
    pub controller_sets: Vec<(String, String)>,
    /// Plant parameters set before initialisation (name, value as text).
    pub plant_sets: Vec<(String, String)>,
    /// Variables recorded beside every output ([`Pair::recording`]).
    pub record: Vec<String>,
    pub out: PathBuf,
}

/// Opens `given`, or packs this build's FMU into `tmp` and opens that.
fn open_fmu(given: Option<&Path>, packable: &pack::Packable, tmp: &Path) -> anyhow::Result<Fmu> {
    let path = match given {
        Some(p) => p.to_path_buf(),
        None => packable
            .pack_into(&pack::Extras::default(), tmp)?
            .persist()?,
    };
    Ok(Fmu::open(&path)?)
}

/// A wall time (s) to two significant figures, so that a short flight does not read as
/// taking no time ("0.043", not "0.0"), and a long one to a tenth of a second.
fn two_figures(seconds: f64) -> String {
    let decimals = if seconds > 0.0 {
        (1 - seconds.log10().floor() as i32).clamp(1, 4)
    } else {
        1
    };
    format!("{seconds:.*}", decimals as usize)
}

/// ghv's own result files in an output folder: every method's CSV, `summary.json` and the
/// figures. A run that starts writing removes those it will not rewrite, so that the folder
/// never mixes its results with an earlier run's; nothing else in the folder is touched.
fn own_files(dir: &Path) -> Vec<PathBuf> {
    [Method::M1, Method::M2, Method::M2b]
        .iter()
        .map(|m| csv_path(dir, *m))
        .chain(std::iter::once(dir.join(SUMMARY)))
        .chain(plots::FIGURES.iter().map(|f| dir.join(f.file)))
        .chain(std::iter::once(dir.join(plots::COMPARED.file)))
        .collect()
}

const SUMMARY: &str = "summary.json";

fn csv_path(dir: &Path, m: Method) -> PathBuf {
    dir.join(format!("{}.csv", m.label()))
}

/// Flies every method, writes `<out>/<M>.csv`, `summary.json` and the figures, and returns the
/// report `ghv run` prints: how far each method flew and the claims table. Every check, and
/// the start (instantiation and initialisation) of every method's pair of FMUs, comes before
/// anything is written, so a refusal leaves the output folder as it was.
pub fn run(req: &RunRequest) -> anyhow::Result<String> {
    let grid = TimeGrid::new(req.case.t_end, req.case.step)?;
    plots::init_font()?;
    let tmp = tempfile::tempdir()
        .map(crate::temporary::TempFolder::new)
        .context("creating a temporary folder")?;
    let plant = open_fmu(req.plant.as_deref(), &pack::PLANT, tmp.path())?;
    let controller = open_fmu(req.controller.as_deref(), &pack::CONTROLLER, tmp.path())?;
    grid.check(&plant.description)?;
    grid.check(&controller.description)?;
    // Every method's pair is started before any flies (so that a refusal writes nothing).
    if req.methods.len() > 1 {
        if let Some(once) = [&plant, &controller]
            .into_iter()
            .find(|f| f.description.once_per_process)
        {
            anyhow::bail!(
                "{} declares canBeInstantiatedOnlyOncePerProcess, and ghv run holds one \
                 instance per method flown: fly one method per run (--method m1, m2 or m2b)",
                once.description.model_identifier
            );
        }
    }
    let pair = Pair::new(&plant, &controller)?.recording(&req.record)?;
    let assignments = Assignments {
        plant: pair.plant_assignments(&req.plant_sets)?,
        controller: pair.controller_assignments(&req.controller_sets)?,
    };
    let names = pair.column_names();
    if let Some(missing) = summary::REQUIRED_COLUMNS
        .iter()
        .find(|c| !names.iter().any(|n| n == *c))
    {
        anyhow::bail!("neither FMU has the output {missing}, which the summary needs");
    }
    let case = req.case.flown(&grid);
    // A plant constant set is often what a controller then cannot design for: say it, unless
    // a controller parameter was set too, which may as well be the cause.
    let with_sets = match (req.plant_sets.as_slice(), req.controller_sets.is_empty()) {
        ([], _) | (_, false) => String::new(),
        (sets, true) => {
            let sets: Vec<String> = sets.iter().map(|(n, v)| format!("{n}={v}")).collect();
            format!(
                " with --set-plant {} (the controller takes its trim and A0, B0 from that plant)",
                sets.join(", ")
            )
        }
    };
    let started = req
        .methods
        .iter()
        .map(|&m| {
            Coupled::start(&pair, m, &case, &assignments)
                .with_context(|| format!("starting {}{with_sets}", m.label()))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    // Every method's controller gets the same assignments over the same trim: said once.
    for warning in started.first().map_or(&[][..], |c| &c.trim_overrides) {
        log::warn!("{warning}");
    }

    std::fs::create_dir_all(&req.out)
        .with_context(|| format!("cannot create {}", req.out.display()))?;
    let own = own_files(&req.out);
    // Checked before any is removed, so that this refusal too leaves the folder as it was.
    if let Some(dir) = own.iter().find(|f| f.is_dir()) {
        anyhow::bail!(
            "{} is a folder, where ghv run writes one of its result files",
            dir.display()
        );
    }
    for f in own {
        match std::fs::remove_file(&f) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(anyhow::Error::new(e)
                    .context(format!("cannot remove the earlier {}", f.display())))
            }
            _ => {}
        }
    }
    let started_at = started.first().map(|c| c.commands);
    let mut flights: Vec<Flight> = Vec::new();
    for coupled in started {
        let m = coupled.method;
        let bar = ProgressBar::new(0).with_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% {elapsed} (eta {eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message(m.label());
        let csv = csv_path(&req.out, m);
        let flight = run::fly(coupled, names.clone(), &csv, &bar).map_err(|failed| {
            let kept = match failed.rows {
                0 => String::new(),
                _ => format!(" (rows so far are in {})", csv.display()),
            };
            anyhow::Error::new(failed.error).context(format!("flying {}{kept}", m.label()))
        })?;
        bar.finish_and_clear();
        flights.push(flight);
    }

    let mut runs = BTreeMap::new();
    for f in &flights {
        let s = RunSummary::compute(
            f.method.description(),
            &f.trajectory,
            &case,
            &f.commands,
            &f.outcome,
        )?;
        runs.insert(f.method.label().to_string(), s);
    }
    let with_traj: claims::Runs = flights
        .iter()
        .filter_map(|f| {
            let label = f.method.label().to_string();
            runs.get(&label)
                .map(|s| (label, (s.clone(), &f.trajectory)))
        })
        .collect();
    let claims = claims::evaluate(&with_traj, case.step, case.t_end);
    let summary = Summary {
        // The condition flown (every method starts the same plant the same way).
        case: Case {
            v0: started_at.map(|c| c.v_trim),
            h0: started_at.map(|c| c.h_trim),
            ..case
        },
        controller_parameters: req.controller_sets.iter().cloned().collect(),
        plant_parameters: req.plant_sets.iter().cloned().collect(),
        runs,
        claims,
    };
    let json_path = req.out.join(SUMMARY);
    let json = serde_json::to_string_pretty(&summary).context("serialising the summary")?;
    std::fs::write(&json_path, json + "\n")
        .with_context(|| format!("cannot write {}", json_path.display()))?;

    // A lost run's panels say so in their captions: its column ends early.
    let labels: Vec<String> = flights
        .iter()
        .map(|f| match f.outcome.lost_control {
            None => f.method.label().to_owned(),
            Some(_) => format!(
                "{} (lost control at t = {} s)",
                f.method.label(),
                crate::master::shown_time(f.outcome.t_reached, &[case.step, case.t_end])
            ),
        })
        .collect();
    let labelled: Vec<(&str, &summary::Trajectory)> = labels
        .iter()
        .zip(&flights)
        .map(|(label, f)| (label.as_str(), &f.trajectory))
        .collect();
    plots::draw_all(&req.out, &labelled, &crate::master::interrupted)?;

    let mut report = String::new();
    for (label, s) in &summary.runs {
        match &s.lost_control {
            None => {
                report += &format!(
                    "{label}: flew to t = {} s in {} s\n",
                    crate::master::shown_time(s.t_reached, &[case.step, case.t_end]),
                    two_figures(s.wall_s)
                )
            }
            Some(why) => {
                report += &format!("{label}: lost control: {why}");
                if let Some(t) = s.saturated_first_t {
                    report += &format!(
                        " (a command first at its actuator limit at t = {} s)",
                        crate::master::shown_time(t, &[case.step, case.t_end])
                    );
                }
                report += "\n";
            }
        }
    }
    report += &claims::table(&summary.claims);
    report += &format!("results in {}\n", req.out.display());
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::two_figures;

    #[test]
    fn wall_times_keep_two_significant_figures() {
        for (seconds, shown) in [
            (0.0432, "0.043"),
            (0.65, "0.65"),
            (0.004_56, "0.0046"),
            (5.94, "5.9"),
            (21.26, "21.3"),
            (0.0, "0.0"),
        ] {
            assert_eq!(two_figures(seconds), shown, "{seconds}");
        }
    }
}
