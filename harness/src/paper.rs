//! `ghv run`: the paper's case for the chosen methods, then `summary.json`, the figures and the
//! claims table.

use crate::claims;
use crate::fmu::Fmu;
use crate::master::TimeGrid;
use crate::pack;
use crate::plots;
use crate::run::{self, Flight, Method, Pair, RunError};
use crate::summary::{self, Case, RunSummary, Summary};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub struct RunRequest {
    pub methods: Vec<Method>,
    pub case: Case,
    pub plant: Option<PathBuf>,
    pub controller: Option<PathBuf>,
    /// Controller parameters set before initialisation (name, value as text).
    pub controller_sets: Vec<(String, String)>,
    pub out: PathBuf,
}

/// Opens `given`, or packs this build's FMU into `tmp` and opens that.
fn open_fmu(given: Option<&Path>, packable: &pack::Packable, tmp: &Path) -> anyhow::Result<Fmu> {
    let path = match given {
        Some(p) => p.to_path_buf(),
        None => packable.pack_into(tmp)?,
    };
    Ok(Fmu::open(&path)?)
}

/// Flies every method, writes `<out>/<M>.csv`, `summary.json` and the figures, and prints the
/// claims table on stdout.
pub fn run(req: &RunRequest) -> anyhow::Result<String> {
    let grid = TimeGrid::new(req.case.t_end, req.case.step)?;
    plots::init_font()?;
    let tmp = tempfile::tempdir().context("creating a temporary folder")?;
    let plant = open_fmu(req.plant.as_deref(), &pack::PLANT, tmp.path())?;
    let controller = open_fmu(req.controller.as_deref(), &pack::CONTROLLER, tmp.path())?;
    grid.check(&plant.description)?;
    grid.check(&controller.description)?;
    let pair = Pair::new(&plant, &controller)?;
    // Checked here too, so that a mistake leaves the results of an earlier run as they were.
    pair.controller_assignments(&req.controller_sets)?;
    let names = pair.column_names();
    if let Some(missing) = summary::REQUIRED_COLUMNS
        .iter()
        .find(|c| !names.iter().any(|n| n == *c))
    {
        anyhow::bail!("neither FMU has the output {missing}, which the summary needs");
    }
    std::fs::create_dir_all(&req.out)
        .with_context(|| format!("cannot create {}", req.out.display()))?;

    let mut flights: Vec<Flight> = Vec::new();
    for &m in &req.methods {
        let bar = ProgressBar::new(0).with_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% {elapsed} (eta {eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message(m.label());
        let csv = req.out.join(format!("{}.csv", m.label()));
        let flight = run::fly(&pair, m, &req.case, &req.controller_sets, &csv, &bar).map_err(
            |e| match e {
                // Before its CSV was created: an earlier run's file is as it was.
                RunError::Start(e) => {
                    anyhow::Error::new(*e).context(format!("starting {}", m.label()))
                }
                e => anyhow::Error::new(e).context(format!(
                    "flying {} (rows so far are in {})",
                    m.label(),
                    csv.display()
                )),
            },
        )?;
        bar.finish_and_clear();
        flights.push(flight);
    }

    let mut runs = BTreeMap::new();
    for f in &flights {
        let s = RunSummary::compute(
            f.method.description(),
            &f.trajectory,
            &req.case,
            &f.commands,
            &f.outcome,
        )?;
        runs.insert(f.method.label().to_string(), s);
    }
    let summary = Summary {
        case: req.case,
        controller_parameters: req.controller_sets.iter().cloned().collect(),
        runs,
    };
    let json_path = req.out.join("summary.json");
    let json = serde_json::to_string_pretty(&summary).context("serialising the summary")?;
    std::fs::write(&json_path, json + "\n")
        .with_context(|| format!("cannot write {}", json_path.display()))?;

    let labelled: Vec<(&str, &summary::Trajectory)> = flights
        .iter()
        .map(|f| (f.method.label(), &f.trajectory))
        .collect();
    plots::draw_all(&req.out, &labelled)?;

    let with_traj: claims::Runs = flights
        .iter()
        .filter_map(|f| {
            let label = f.method.label().to_string();
            summary
                .runs
                .get(&label)
                .map(|s| (label, (s.clone(), &f.trajectory)))
        })
        .collect();
    let mut report = String::new();
    for (label, s) in &summary.runs {
        match &s.lost_control {
            None => {
                report += &format!(
                    "{label}: flew to t = {} s in {:.1} s\n",
                    s.t_reached, s.wall_s
                )
            }
            Some(why) => report += &format!("{label}: lost control: {why}\n"),
        }
    }
    report += &claims::table(&claims::evaluate(&with_traj));
    report += &format!("results in {}\n", req.out.display());
    Ok(report)
}
