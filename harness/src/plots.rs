//! PNG figures mirroring the paper's Figs. 5–13: one file per figure, one column per run
//! (M1 and M2 side by side where the paper compares them), one row per panel; and the controls
//! of every run overlaid over the time all flew, the window their smoothness is compared over.
//!
//! Text is drawn with plotters' `ab_glyph` backend from a TrueType file read at run time
//! (no fontconfig/freetype at build time): `$GHV_FONT`, else DejaVu Sans from Debian's
//! `fonts-dejavu-core` (on Windows, Arial or Segoe UI from `%SystemRoot%\Fonts`).

use crate::summary::Trajectory;
use ghv_plant::limits;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Where the font is looked for when `GHV_FONT` is not set.
#[cfg(not(windows))]
fn font_candidates() -> Vec<PathBuf> {
    [
        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
        "/usr/share/fonts/TTF/DejaVuSans.ttf",
    ]
    .map(PathBuf::from)
    .into()
}

/// Where the font is looked for when `GHV_FONT` is not set: the system's fonts folder.
#[cfg(windows)]
fn font_candidates() -> Vec<PathBuf> {
    let root = std::env::var_os("SystemRoot").unwrap_or_else(|| r"C:\Windows".into());
    let fonts = PathBuf::from(root).join("Fonts");
    ["arial.ttf", "segoeui.ttf"].map(|f| fonts.join(f)).into()
}

/// What makes a font available where `font_candidates` looks.
const FONT_HINT: &str = if cfg!(windows) {
    "Arial or Segoe UI in the system's Fonts folder"
} else {
    "install fonts-dejavu-core"
};

const FONT: &str = "sans-serif";

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("no font for the figures: set GHV_FONT to a .ttf file, or {FONT_HINT} (tried {0})")]
    NoFont(String),
    #[error("{} is not a usable TrueType font", .0.display())]
    BadFont(PathBuf),
    #[error("cannot draw {}: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    #[error(
        "interrupted while drawing the figures: {} of them written, the CSVs and summary.json \
         complete",
        .0
    )]
    Interrupted(usize),
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// Loads and registers the font once per process; call before flying so that a missing font
/// is reported before minutes of simulation.
pub fn init_font() -> Result<(), PlotError> {
    // An empty GHV_FONT (`GHV_FONT= ghv run`) names no font: the defaults apply.
    let candidates: Vec<PathBuf> = match std::env::var_os("GHV_FONT") {
        Some(p) if !p.is_empty() => vec![PathBuf::from(p)],
        _ => font_candidates(),
    };
    let path = candidates.iter().find(|p| p.is_file()).ok_or_else(|| {
        PlotError::NoFont(
            candidates
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        )
    })?;
    let bytes = std::fs::read(path).map_err(|_| PlotError::BadFont(path.clone()))?;
    // plotters keeps registered fonts for the process's life, so the bytes must be 'static.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    for style in [FontStyle::Normal, FontStyle::Bold] {
        plotters::style::register_font(FONT, style, bytes)
            .map_err(|_| PlotError::BadFont(path.clone()))?;
    }
    Ok(())
}

/// A plotted quantity: a column, or the difference of two (tracking errors), times a scale.
#[derive(Debug, Clone, Copy)]
pub enum Signal {
    Column(&'static str),
    Difference(&'static str, &'static str),
}

#[derive(Debug, Clone, Copy)]
pub struct Series {
    pub signal: Signal,
    pub legend: &'static str,
    /// Factor from the FMU's SI value to the plotted unit (e.g. rad → deg).
    pub scale: f64,
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

const fn col(name: &'static str, legend: &'static str, scale: f64) -> Series {
    Series {
        signal: Signal::Column(name),
        legend,
        scale,
    }
}

#[derive(Debug, Clone, Copy)]
pub struct Panel {
    pub title: &'static str,
    pub unit: &'static str,
    pub series: &'static [Series],
    /// Limits drawn as dashed horizontal lines, in the plotted unit.
    pub limits: Limits,
}

/// Horizontal reference lines of a panel.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    pub values: &'static [f64],
    pub legend: &'static str,
    /// Whether the axes always show the lines (a window the claim is about), or only where
    /// the data reach them (an actuator limit that would otherwise squash the curves).
    pub always_shown: bool,
}

const NO_LIMITS: Limits = Limits {
    values: &[],
    legend: "",
    always_shown: false,
};

/// The throttle's and the elevon's travel (plant spec §9; the controller clips to them).
const THROTTLE_LIMITS: Limits = Limits {
    values: &[limits::THROTTLE_MIN, limits::THROTTLE_MAX],
    legend: "limit",
    always_shown: false,
};
const ELEVON_LIMITS: Limits = Limits {
    values: &[-limits::ELEVON_MAX_RAD * DEG, limits::ELEVON_MAX_RAD * DEG],
    legend: "limit",
    always_shown: false,
};
/// The ±2° window the angle-of-attack claim checks α_eff against (`claims::ALPHA_WINDOW_DEG`).
const ALPHA_WINDOW: Limits = Limits {
    values: &[
        -crate::claims::ALPHA_WINDOW_DEG,
        crate::claims::ALPHA_WINDOW_DEG,
    ],
    legend: "+/-2 deg",
    always_shown: true,
};

#[derive(Debug, Clone, Copy)]
pub struct Figure {
    pub file: &'static str,
    pub title: &'static str,
    pub panels: &'static [Panel],
}

/// The paper's Figs. 5–13 (Figs. 8/9, 10/11 and 12/13 are one comparison each).
pub const FIGURES: [Figure; 6] = [
    Figure {
        file: "fig05_velocity_altitude.png",
        title: "Fig. 5: velocity and altitude tracking",
        panels: &[
            Panel {
                title: "velocity",
                unit: "m/s",
                series: &[col("V", "V", 1.0), col("V_star", "V*", 1.0)],
                limits: NO_LIMITS,
            },
            Panel {
                title: "altitude",
                unit: "m",
                series: &[col("h", "h", 1.0), col("h_star", "h*", 1.0)],
                limits: NO_LIMITS,
            },
            Panel {
                title: "velocity error",
                unit: "m/s",
                series: &[Series {
                    signal: Signal::Difference("V", "V_star"),
                    legend: "V - V*",
                    scale: 1.0,
                }],
                limits: NO_LIMITS,
            },
            Panel {
                title: "altitude error",
                unit: "m",
                series: &[Series {
                    signal: Signal::Difference("h", "h_star"),
                    legend: "h - h*",
                    scale: 1.0,
                }],
                limits: NO_LIMITS,
            },
        ],
    },
    Figure {
        file: "fig06_elastic_deformation.png",
        title: "Fig. 6: elastic deformation of the fore-body and aft-body",
        panels: &[
            Panel {
                title: "fore-body",
                unit: "deg",
                series: &[col("fore_body_deformation", "fore", DEG)],
                limits: NO_LIMITS,
            },
            Panel {
                title: "aft-body",
                unit: "deg",
                series: &[col("aft_body_deformation", "aft", DEG)],
                limits: NO_LIMITS,
            },
        ],
    },
    Figure {
        file: "fig07_forces_moments.png",
        title: "Fig. 7: forces and moments",
        panels: &[
            Panel {
                title: "lift, drag, thrust",
                unit: "kN",
                series: &[
                    col("L", "L", 1e-3),
                    col("D", "D", 1e-3),
                    col("T", "T", 1e-3),
                ],
                limits: NO_LIMITS,
            },
            Panel {
                title: "pitching moment",
                unit: "MN m",
                series: &[col("My", "My", 1e-6)],
                limits: NO_LIMITS,
            },
        ],
    },
    Figure {
        file: "fig08_09_controls.png",
        title: "Figs. 8-9: controls",
        panels: &[
            Panel {
                title: "throttle",
                unit: "fraction of full (0 to 1)",
                series: &[col("throttle_cmd", "throttle", 1.0)],
                limits: THROTTLE_LIMITS,
            },
            Panel {
                title: "elevon",
                unit: "deg",
                series: &[col("elevon_cmd", "elevon", DEG)],
                limits: ELEVON_LIMITS,
            },
        ],
    },
    Figure {
        file: "fig10_11_gamma_alpha.png",
        title: "Figs. 10-11: flight-path angle and angle of attack",
        panels: &[
            Panel {
                title: "flight-path angle",
                unit: "deg",
                series: &[col("gamma", "gamma", DEG)],
                limits: NO_LIMITS,
            },
            Panel {
                title: "angle of attack",
                unit: "deg",
                series: &[
                    col("alpha_eff", "alpha_eff", DEG),
                    col("alpha", "alpha_r", DEG),
                ],
                limits: ALPHA_WINDOW,
            },
        ],
    },
    Figure {
        file: "fig12_13_modal.png",
        title: "Figs. 12-13: elastic modal coordinates",
        panels: &[
            Panel {
                title: "eta1",
                unit: "m",
                series: &[col("eta1", "eta1", 1.0)],
                limits: NO_LIMITS,
            },
            Panel {
                title: "eta2",
                unit: "m",
                series: &[col("eta2", "eta2", 1.0)],
                limits: NO_LIMITS,
            },
            Panel {
                title: "eta3",
                unit: "m",
                series: &[col("eta3", "eta3", 1.0)],
                limits: NO_LIMITS,
            },
        ],
    },
];

/// The series' samples as (t, value), or `None` if the trajectory lacks a column.
pub fn samples(traj: &Trajectory, s: &Series) -> Option<Vec<(f64, f64)>> {
    let values: Vec<f64> = match s.signal {
        Signal::Column(c) => traj.column(c)?.to_vec(),
        Signal::Difference(a, b) => {
            let (a, b) = (traj.column(a)?, traj.column(b)?);
            a.iter().zip(b).map(|(x, y)| x - y).collect()
        }
    };
    Some(
        traj.t
            .iter()
            .zip(values)
            .map(|(&t, v)| (t, v * s.scale))
            .collect(),
    )
}

/// Beyond this magnitude a figure's range is cut: the width of a wider one, or its padding,
/// would overflow to infinity, which the plotting library does not survive (it loops).
const Y_LIMIT: f64 = 1e300;

/// A y-range holding every finite value, padded 5 %, never empty, within ±[`Y_LIMIT`].
fn y_range(data: &[Vec<(f64, f64)>]) -> (f64, f64) {
    let (lo, hi) = data
        .iter()
        .flatten()
        .map(|p| p.1)
        .filter(|v| v.is_finite())
        .map(|v| v.clamp(-Y_LIMIT, Y_LIMIT))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-9)
    };
    (lo - pad, hi + pad)
}

/// A tick label: the value to 6 significant digits, without the trailing zeros and ".0" that
/// plotters' own labels carry (a tick at 0.1 + 0.2 reads 0.3).
fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".to_owned();
    }
    let decimals = (5 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let text = format!("{v:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        &text
    };
    match text {
        "-0" => "0".to_owned(),
        t => t.to_owned(),
    }
}

/// One curve of a panel: its legend and its samples (t, value), in the panel's unit.
type Curve = (String, Vec<(f64, f64)>);

/// Draws one panel into `cell`: the curves over 0..`t_max`, the panel's limit lines, and a
/// legend where there is more than one line to tell apart.
fn draw_cell(
    cell: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    caption: &str,
    panel: &Panel,
    curves: Vec<Curve>,
    t_max: f64,
) -> Result<(), String> {
    let limits = &panel.limits;
    let mut ranged: Vec<Vec<(f64, f64)>> = curves.iter().map(|(_, d)| d.clone()).collect();
    if limits.always_shown {
        ranged.push(limits.values.iter().map(|&v| (0.0, v)).collect());
    }
    let (lo, hi) = y_range(&ranged);
    let mut chart = ChartBuilder::on(cell)
        .caption(caption, (FONT, 16))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..t_max, lo..hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(panel.unit)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style((FONT, 12))
        .draw()
        .map_err(|e| e.to_string())?;
    let n_curves = curves.len();
    let mut legends = n_curves;
    for (j, (legend, d)) in curves.into_iter().enumerate() {
        let color = Palette99::pick(j).to_rgba();
        chart
            .draw_series(LineSeries::new(
                d.into_iter().filter(|p| p.1.is_finite()),
                color,
            ))
            .map_err(|e| e.to_string())?
            .label(legend)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
    }
    let shown: Vec<f64> = limits
        .values
        .iter()
        .copied()
        .filter(|v| (lo..=hi).contains(v))
        .collect();
    for (k, &v) in shown.iter().enumerate() {
        let line = chart
            .draw_series(DashedLineSeries::new(
                [(0.0, v), (t_max, v)],
                6,
                4,
                BLACK.mix(0.6).stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
        if k == 0 {
            legends += 1;
            line.label(limits.legend)
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.mix(0.6)));
        }
    }
    // A single curve is named by the panel's title; a legend would only hide it.
    if legends > 1 {
        let lines = shown.iter().map(|&v| vec![(0.0, v), (t_max, v)]);
        let drawn: Vec<Vec<(f64, f64)>> = ranged.into_iter().take(n_curves).chain(lines).collect();
        chart
            .configure_series_labels()
            .position(legend_place(&drawn, (0.0, t_max), (lo, hi)))
            .label_font((FONT, 12))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Where the legend hides least: of the nine places plotters offers (lower right first among
/// equals, then the other corners, then the edges' middles and the centre), the one whose box
/// (40 % of the width, 35 % of the height) the fewest cells that `lines` pass through fall in,
/// on a 40 × 40 grid of the plot. Cells, not samples, so that a limit line drawn from end to
/// end weighs as much as a curve of 40 000 samples along it.
fn legend_place(
    lines: &[Vec<(f64, f64)>],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> SeriesLabelPosition {
    use SeriesLabelPosition as P;
    const N: usize = 40;
    let mut occupied = [[false; N]; N];
    let cell = |x: f64, y: f64| {
        let at = |v: f64, lo: f64, hi: f64| ((v - lo) / (hi - lo) * N as f64).floor();
        let (i, j) = (at(x, x0, x1), at(y, y0, y1));
        let inside = |k: f64| (0.0..N as f64).contains(&k);
        (inside(i) && inside(j)).then_some((i as usize, j as usize))
    };
    for line in lines {
        for ab in line.windows(2) {
            let ((xa, ya), (xb, yb)) = (ab[0], ab[1]);
            if !(xa.is_finite() && ya.is_finite() && xb.is_finite() && yb.is_finite()) {
                continue;
            }
            // Two samples per cell crossed, so that no cell on the segment is skipped.
            let span = ((xb - xa) / (x1 - x0))
                .abs()
                .max(((yb - ya) / (y1 - y0)).abs());
            let n = (2.0 * span * N as f64).ceil().clamp(1.0, 4.0 * N as f64) as usize;
            for k in 0..=n {
                let f = k as f64 / n as f64;
                if let Some((i, j)) = cell(xa + f * (xb - xa), ya + f * (yb - ya)) {
                    occupied[i][j] = true;
                }
            }
        }
    }
    let (w, h) = ((N * 2 / 5) as i64, (N * 7 / 20) as i64);
    let n = N as i64;
    let (left, centre_x, right) = (0, (n - w) / 2, n - w);
    let (bottom, middle_y, top) = (0, (n - h) / 2, n - h);
    let places = [
        (P::LowerRight, right, bottom),
        (P::UpperRight, right, top),
        (P::LowerLeft, left, bottom),
        (P::UpperLeft, left, top),
        (P::MiddleRight, right, middle_y),
        (P::MiddleLeft, left, middle_y),
        (P::UpperMiddle, centre_x, top),
        (P::LowerMiddle, centre_x, bottom),
        (P::MiddleMiddle, centre_x, middle_y),
    ];
    let covered = |i0: i64, j0: i64| {
        (i0..i0 + w)
            .flat_map(|i| (j0..j0 + h).map(move |j| (i as usize, j as usize)))
            .filter(|&(i, j)| occupied[i][j])
            .count()
    };
    places
        .into_iter()
        .min_by_key(|&(_, i0, j0)| covered(i0, j0))
        .map_or(P::LowerRight, |(place, _, _)| place)
}

/// Draws a figure of `panels` in `columns` columns, one cell per (panel, column) row by row,
/// each drawn by `cell`, into `path`, and returns it.
fn draw_grid(
    path: PathBuf,
    title: &str,
    panels: usize,
    columns: usize,
    mut cell: impl FnMut(
        usize,
        usize,
        &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    ) -> Result<(), String>,
) -> Result<PathBuf, PlotError> {
    let size = (640 * columns as u32, 40 + 280 * panels as u32);
    let mut pixels = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    // Drawn into memory, so that writing the file is one plain io::Error.
    let drawn = (|| {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root.titled(title, (FONT, 22)).map_err(|e| e.to_string())?;
        let cells = root.split_evenly((panels, columns));
        for (i, area) in cells.iter().enumerate() {
            cell(i / columns, i % columns, area)?;
        }
        root.present().map_err(|e| e.to_string())
    })();
    drawn.map_err(|message| PlotError::Draw {
        path: path.clone(),
        message,
    })?;
    write_png(&path, &pixels, size)?;
    Ok(path)
}

/// The time a run flew to (s), or `None` if it has no sample after t = 0.
fn flown_until(traj: &Trajectory) -> Option<f64> {
    traj.t.last().copied().filter(|t| *t > 0.0)
}

/// The panels of `fig` of which some run recorded a series.
fn recorded<'f>(fig: &'f Figure, runs: &[(&str, &Trajectory)]) -> Vec<&'f Panel> {
    fig.panels
        .iter()
        .filter(|p| {
            runs.iter()
                .any(|(_, t)| p.series.iter().any(|s| samples(t, s).is_some()))
        })
        .collect()
}

/// Draws `fig` for `runs` (label, trajectory) into `dir`; panels whose columns no run has are
/// left out. Returns the file written, or `None` if nothing of it was recorded.
pub fn draw(
    dir: &Path,
    fig: &Figure,
    runs: &[(&str, &Trajectory)],
) -> Result<Option<PathBuf>, PlotError> {
    let panels = recorded(fig, runs);
    if panels.is_empty() || runs.is_empty() {
        return Ok(None);
    }
    let path = draw_grid(
        dir.join(fig.file),
        fig.title,
        panels.len(),
        runs.len(),
        |row, column, area| {
            let (panel, (label, traj)) = (panels[row], runs[column]);
            let curves = panel
                .series
                .iter()
                .filter_map(|s| samples(traj, s).map(|d| (s.legend.to_owned(), d)))
                .collect();
            let caption = format!("{label}: {}", panel.title);
            // A run without a sample after t = 0 gets an axis of 1 s.
            let t_max = flown_until(traj).unwrap_or(1.0);
            draw_cell(area, &caption, panel, curves, t_max)
        },
    )?;
    Ok(Some(path))
}

/// The controls of every run overlaid, over the time all of them flew: the window the
/// claims compare their smoothness over, which side-by-side columns of different lengths
/// hide (M2 is lost at 0.79 s of a 400 s flight).
pub const COMPARED: Figure = Figure {
    file: "fig08_09_controls_compared.png",
    title: "Figs. 8-9 compared: controls over the time every run flew",
    panels: FIGURES[3].panels,
};

/// Draws [`COMPARED`] for `runs` (label, trajectory) into `dir`: one column, each run one
/// curve up to the shortest run's last sample. `None` for fewer than two runs, a run with no
/// sample after t = 0 (no time all flew), or no run with the controls.
pub fn draw_compared(
    dir: &Path,
    runs: &[(&str, &Trajectory)],
) -> Result<Option<PathBuf>, PlotError> {
    let panels = recorded(&COMPARED, runs);
    let Some(until) = common_window(runs) else {
        return Ok(None);
    };
    if panels.is_empty() || runs.len() < 2 {
        return Ok(None);
    }
    let path = draw_grid(
        dir.join(COMPARED.file),
        COMPARED.title,
        panels.len(),
        1,
        |row, _, area| {
            let panel = panels[row];
            let curves = overlaid(runs, &panel.series[0], until);
            let caption = format!("{} to t = {} s", panel.title, tick(until));
            draw_cell(area, &caption, panel, curves, until)
        },
    )?;
    Ok(Some(path))
}

/// The time every run flew to (s): the shortest run's; `None` if one flew no time at all.
fn common_window(runs: &[(&str, &Trajectory)]) -> Option<f64> {
    runs.iter()
        .map(|(_, t)| flown_until(t))
        .collect::<Option<Vec<f64>>>()
        .map(|ends| ends.into_iter().fold(f64::INFINITY, f64::min))
}

/// `series` of every run that has it, named by the run's label, up to `until` (s).
fn overlaid(runs: &[(&str, &Trajectory)], series: &Series, until: f64) -> Vec<Curve> {
    runs.iter()
        .filter_map(|(label, traj)| {
            let d = samples(traj, series)?;
            Some((
                label.to_string(),
                d.into_iter().take_while(|p| p.0 <= until).collect(),
            ))
        })
        .collect()
}

/// Encodes RGB `pixels` of `size` as PNG into `path`.
fn write_png(path: &Path, pixels: &[u8], size: (u32, u32)) -> Result<(), PlotError> {
    use image::ImageEncoder;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(pixels, size.0, size.1, image::ColorType::Rgb8)
        .map_err(|e| PlotError::Draw {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    std::fs::write(path, png).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Every figure of [`FIGURES`] for `runs`, and [`COMPARED`] for two or more; returns the
/// files written. `stop` is asked before each figure (a signal, [`crate::master::interrupted`]):
/// the figures take most of a second after the flights, too long to ignore a Ctrl-C.
pub fn draw_all(
    dir: &Path,
    runs: &[(&str, &Trajectory)],
    stop: &dyn Fn() -> bool,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    let check = |written: &Vec<PathBuf>| match stop() {
        true => Err(PlotError::Interrupted(written.len())),
        false => Ok(()),
    };
    for fig in &FIGURES {
        check(&written)?;
        written.extend(draw(dir, fig, runs)?);
    }
    check(&written)?;
    written.extend(draw_compared(dir, runs)?);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `ghv run` refuses a plant output that would stand in a controller output the figures
    /// read: so each such output must be on the list it checks.
    #[test]
    fn the_controller_outputs_the_figures_read_are_on_the_checked_list() {
        use crate::model_description::ModelDescription;
        let controller = ModelDescription::parse(crate::pack::CONTROLLER.xml).unwrap();
        let mut read = 0;
        for series in FIGURES.iter().flat_map(|f| f.panels).flat_map(|p| p.series) {
            let names = match series.signal {
                Signal::Column(c) => vec![c],
                Signal::Difference(a, b) => vec![a, b],
            };
            for name in names {
                if controller.has_output(name) {
                    assert!(crate::summary::FROM_CONTROLLER.contains(&name), "{name}");
                    read += 1;
                }
            }
        }
        assert!(
            read >= 4,
            "the commands and the filtered references: {read}"
        );
    }

    #[test]
    fn differences_and_scales() {
        let mut t = Trajectory::new(vec!["V".into(), "V_star".into()]);
        t.push(0.0, &[10.0, 8.0]);
        t.push(1.0, &[11.0, 11.5]);
        let s = Series {
            signal: Signal::Difference("V", "V_star"),
            legend: "",
            scale: 2.0,
        };
        assert_eq!(samples(&t, &s).unwrap(), [(0.0, 4.0), (1.0, -1.0)]);
        assert!(samples(&t, &col("h", "", 1.0)).is_none());
    }

    #[test]
    fn ticks_read_as_numbers_are_written() {
        for (v, text) in [
            (0.0, "0"),
            (2_000_000.0, "2000000"),
            (0.1 + 0.2, "0.3"),
            (-7.885, "-7.885"),
            (0.063, "0.063"),
            (1.5e-5, "0.000015"),
            (-1e-13, "0"),
            (400.0, "400"),
        ] {
            assert_eq!(tick(v), text, "{v}");
        }
    }

    #[test]
    fn y_range_is_never_empty() {
        assert_eq!(y_range(&[]), (-1.0, 1.0));
        let (lo, hi) = y_range(&[vec![(0.0, 2.0), (1.0, 2.0)]]);
        assert!(lo < 2.0 && hi > 2.0);
        let (lo, hi) = y_range(&[vec![(0.0, 0.0), (1.0, 10.0), (2.0, f64::NAN)]]);
        assert_eq!((lo, hi), (-0.5, 10.5));
        // Values whose span overflows: a finite range, cut at the limit.
        let (lo, hi) = y_range(&[vec![(0.0, 1.7e308), (1.0, -1.7e308)]]);
        assert!(lo.is_finite() && hi.is_finite() && lo < -Y_LIMIT && hi > Y_LIMIT);
        assert!(hi < 2.0 * Y_LIMIT, "{hi}");
    }

    #[test]
    fn draws_a_png_for_recorded_columns_only() {
        init_font().expect("a font: install fonts-dejavu-core or set GHV_FONT");
        let mut t = Trajectory::new(vec!["gamma".into(), "alpha".into()]);
        for k in 0..100 {
            let x = k as f64 * 0.1;
            t.push(x, &[0.01 * x.sin(), 0.02 * x.cos()]);
        }
        let dir = tempfile::tempdir().unwrap();
        // A stop asked for draws nothing more.
        let e = draw_all(dir.path(), &[("M1", &t)], &|| true).unwrap_err();
        assert!(matches!(e, PlotError::Interrupted(0)), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        let files = draw_all(dir.path(), &[("M1", &t), ("M2", &t)], &|| false).unwrap();
        assert_eq!(files, [dir.path().join("fig10_11_gamma_alpha.png")]);
        let bytes = std::fs::read(&files[0]).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");

        // A figure path that is a folder is a plain sentence, not the encoder's Debug text.
        std::fs::remove_file(&files[0]).unwrap();
        std::fs::create_dir(&files[0]).unwrap();
        let e = draw_all(dir.path(), &[("M1", &t)], &|| false)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("cannot write ") && e.contains("fig10_11_gamma_alpha.png: "),
            "{e}"
        );
        assert!(!e.contains("Error(") && !e.contains("Os {"), "{e}");
    }

    /// The compared figure overlays every run up to the shortest one's end, in one column;
    /// a single run has nothing to compare.
    #[test]
    fn compared_controls_overlay_the_runs_over_the_time_all_flew() {
        init_font().expect("a font: install fonts-dejavu-core or set GHV_FONT");
        let names = vec!["throttle_cmd".into(), "elevon_cmd".into()];
        let (mut long, mut short) = (Trajectory::new(names.clone()), Trajectory::new(names));
        for k in 0..=100 {
            let t = k as f64 * 0.01;
            long.push(t, &[0.1 + 0.01 * t, 0.01]);
            if k <= 40 {
                short.push(t, &[0.2, -0.01 * t]);
            }
        }
        let runs = [("M1", &long), ("M2 (lost control at t = 0.4 s)", &short)];
        let until = common_window(&runs).unwrap();
        assert_eq!(until, 0.4);
        let curves = overlaid(&runs, &FIGURES[3].panels[1].series[0], until);
        assert_eq!(curves.len(), 2);
        assert_eq!(curves[0].0, "M1");
        assert_eq!(curves[0].1.len(), 41);
        assert_eq!(curves[1].1.last(), Some(&(0.4, -0.004 * DEG)));

        let dir = tempfile::tempdir().unwrap();
        let file = draw_compared(dir.path(), &runs).unwrap().unwrap();
        assert_eq!(file, dir.path().join(COMPARED.file));
        let png = image::open(&file).unwrap();
        assert_eq!((png.width(), png.height()), (640, 40 + 2 * 280));
        assert_eq!(draw_compared(dir.path(), &runs[..1]).unwrap(), None);
        // A run that flew no time leaves no window to compare over.
        let mut unflown = Trajectory::new(vec!["throttle_cmd".into(), "elevon_cmd".into()]);
        unflown.push(0.0, &[0.1, 0.0]);
        let with_unflown = [runs[0], ("M2", &unflown)];
        assert_eq!(common_window(&with_unflown), None);
        assert_eq!(draw_compared(dir.path(), &with_unflown).unwrap(), None);
        let files = draw_all(dir.path(), &runs, &|| false).unwrap();
        assert!(files.contains(&file) && files.contains(&dir.path().join(FIGURES[3].file)));
    }

    #[test]
    fn the_legend_goes_where_the_lines_are_not() {
        use SeriesLabelPosition as P;
        let (x, y) = ((0.0, 10.0), (0.0, 1.0));
        assert_eq!(legend_place(&[], x, y), P::LowerRight);
        // A rising line crosses the lower left and upper right only.
        let rising = vec![(0.0, 0.0), (10.0, 1.0)];
        assert_eq!(
            legend_place(std::slice::from_ref(&rising), x, y),
            P::LowerRight
        );
        // A limit along the bottom, two samples end to end, weighs as a curve: upper left.
        let floor = vec![(0.0, 0.02), (10.0, 0.02)];
        assert_eq!(legend_place(&[rising, floor.clone()], x, y), P::UpperLeft);
        // A densely sampled curve along the top and the limit along the bottom leave the
        // middle of the right-hand edge.
        let top: Vec<(f64, f64)> = (0..=40_000).map(|k| (k as f64 / 4000.0, 0.97)).collect();
        let drop = vec![(0.5, 0.97), (0.6, 0.02)];
        assert_eq!(legend_place(&[top, drop, floor], x, y), P::MiddleRight);
    }

    #[test]
    fn modal_coordinates_are_plotted_in_metres() {
        let fig = FIGURES
            .iter()
            .find(|f| f.file == "fig12_13_modal.png")
            .unwrap();
        assert!(fig.panels.iter().all(|p| p.unit == "m"));
    }
}
