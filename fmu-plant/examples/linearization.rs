//! Prints the plant's trim at the paper's point (V = 3026 m/s, h = 30 000 m, γ = 0) and its
//! 11-state linearisation there (plant spec §7) as JSON `{"states": [names], "x": [...],
//! "u": [throttle, elevon (rad)], "a": 11×11, "b": 11×2}` (matrices as arrays of rows), for
//! the FMPy tests to compare the FMU with ẋ = A Δx + B Δu.

use ghv_plant::state::STATE_NAMES;
use ghv_plant::trim::{trim, PAPER_GAMMA_RAD, PAPER_H_M, PAPER_V_MPS};
use ghv_plant::{linearize::linearize, params::Params};
use nalgebra::SMatrix;

fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let p = Params::default();
    let t = trim(&p, PAPER_V_MPS, PAPER_H_M, PAPER_GAMMA_RAD)?;
    let (a, b) = linearize(&p, &t.x, &t.u);
    let json = serde_json::json!({
        "states": STATE_NAMES,
        "x": t.x.as_slice(),
        "u": t.u.as_slice(),
        "a": rows(&a),
        "b": rows(&b),
    });
    println!("{}", serde_json::to_string_pretty(&json)?);
    Ok(())
}
