//! Pole assignment as a filter: a JSON problem on stdin, the design as JSON on stdout.
//! Used by the scipy cross-check (tests/python/test_placement_scipy.py).
//!
//! In:  {"a": [[..]], "b": [[..]], "poles": [[re, im], ..], "method": "robust" | "unoptimised" |
//!       "rank_one", "k0": [[..]]?, "q": [..]?, "maxiter": 30?, "gain_rtol": 1e-11?,
//!       "warm": [[..]]?, "warm_v": [[..]]?, "repeat": n?}
//! Out: {"k": [[..]], "x": [[..]], "v": [[..]], "kappa": f, "poles": [[re, im], ..],
//!       "sweeps": n, "converged": b}
//! `gain_rtol` 0 is scipy's iteration to the sweep (no stationarity stop). `warm` and `warm_v`
//! are the "x" and "v" of an earlier robust design, as in the on-line redesign; `repeat` (robust
//! only, default 1) makes the design that many times in one `Placer`, each warm from the one
//! before, as the controller's redesigns on a model at rest (for profiling the state a flight's
//! workspace is in).

use std::io::Read;
use std::process::ExitCode;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use pole_placement::{
    place_rank_one, place_unoptimised, Design, PlaceError, Placer, RobustOptions, WarmStart,
};
use serde::{Deserialize, Serialize};

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum Method {
    Robust,
    Unoptimised,
    RankOne,
}

#[derive(Deserialize)]
struct Problem {
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    poles: Vec<[f64; 2]>,
    method: Method,
    k0: Option<Vec<Vec<f64>>>,
    q: Option<Vec<f64>>,
    maxiter: Option<usize>,
    gain_rtol: Option<f64>,
    warm: Option<Vec<Vec<f64>>>,
    warm_v: Option<Vec<Vec<f64>>>,
    repeat: Option<usize>,
}

#[derive(Serialize)]
struct Answer {
    k: Vec<Vec<f64>>,
    x: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    kappa: f64,
    poles: Vec<[f64; 2]>,
    sweeps: usize,
    converged: bool,
}

fn matrix(rows: &[Vec<f64>], name: &str) -> Result<DMatrix<f64>, String> {
    let ncols = rows.first().map_or(0, Vec::len);
    if rows.iter().any(|r| r.len() != ncols) {
        return Err(format!("{name}: rows of different length"));
    }
    Ok(DMatrix::from_fn(rows.len(), ncols, |r, c| rows[r][c]))
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn solve(p: &Problem) -> Result<Design, String> {
    let a = matrix(&p.a, "a")?;
    let b = matrix(&p.b, "b")?;
    let poles: Vec<Complex64> = p
        .poles
        .iter()
        .map(|&[re, im]| Complex64::new(re, im))
        .collect();
    let err = |e: PlaceError| e.to_string();
    match p.method {
        Method::Robust => {
            let defaults = RobustOptions::default();
            let opts = RobustOptions {
                maxiter: p.maxiter.unwrap_or(defaults.maxiter),
                gain_rtol: p.gain_rtol.unwrap_or(defaults.gain_rtol),
                ..defaults
            };
            let warm_x = p.warm.as_deref().map(|w| matrix(w, "warm")).transpose()?;
            let warm_v = p
                .warm_v
                .as_deref()
                .map(|w| matrix(w, "warm_v"))
                .transpose()?;
            let mut placer = Placer::default();
            let mut design = Design::empty();
            let mut previous: Option<Design> = None;
            for _ in 0..p.repeat.unwrap_or(1).max(1) {
                let start = match (&previous, &warm_x) {
                    (Some(d), _) => Some(WarmStart::from(d)),
                    (None, Some(x)) => Some(WarmStart {
                        x,
                        v: warm_v.as_ref(),
                    }),
                    (None, None) => None,
                };
                placer
                    .robust(&a, &b, &poles, &opts, start, &mut design)
                    .map_err(err)?;
                previous = Some(design.clone());
            }
            Ok(design)
        }
        Method::Unoptimised => place_unoptimised(&a, &b, &poles).map_err(err),
        Method::RankOne => {
            let k0 = matrix(p.k0.as_deref().ok_or("rank_one needs k0")?, "k0")?;
            let q = DVector::from_vec(p.q.clone().ok_or("rank_one needs q")?);
            place_rank_one(&a, &b, &poles, &k0, &q).map_err(err)
        }
    }
}

fn main() -> ExitCode {
    let mut input = String::new();
    let problem: Result<Problem, String> = std::io::stdin()
        .read_to_string(&mut input)
        .map_err(|e| e.to_string())
        .and_then(|_| serde_json::from_str(&input).map_err(|e| e.to_string()));
    let design = problem.and_then(|p| solve(&p));
    match design {
        Ok(d) => {
            let answer = Answer {
                k: rows(&d.k),
                x: rows(&d.x),
                v: rows(&d.v),
                kappa: d.kappa,
                poles: d.poles.iter().map(|p| [p.re, p.im]).collect(),
                sweeps: d.sweeps,
                converged: d.converged,
            };
            match serde_json::to_string(&answer) {
                Ok(s) => {
                    println!("{s}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("place_json: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Err(e) => {
            eprintln!("place_json: {e}");
            ExitCode::FAILURE
        }
    }
}
