//! Prints the paper's augmented system (eqs. 15–16) in design coordinates at the initial model,
//! with the requested poles, as JSON `{"a": 9×9, "b": 9×2, "poles": [[re, im], …]}` (rows of
//! matrices as arrays), for cross-checking the placement against scipy's `place_poles`.

use ghv_controller::defaults::initial_model;
use ghv_controller::design::{design_system, PAPER_POLES};
use nalgebra::DMatrix;

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let m = initial_model()?;
    let (a_s, b_s) = design_system(&m.a0, &m.b0);
    let poles: Vec<[f64; 2]> = PAPER_POLES.iter().map(|p| [p.re, p.im]).collect();
    let json = serde_json::json!({ "a": rows(&a_s), "b": rows(&b_s), "poles": poles });
    println!("{}", serde_json::to_string_pretty(&json)?);
    Ok(())
}
