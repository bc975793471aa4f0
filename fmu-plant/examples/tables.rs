//! The paper's Tables I and II from this plant: `cargo run --release -p ghv-plant --example tables`.

use ghv_plant::state::{ALPHA, ELEVON, ETA, THROTTLE};
use ghv_plant::{linearize, params::Params, trim::trim};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let p = Params::default();
    let t = trim(&p, 3026.0, 30_000.0, 0.0)?;
    let f = &t.forces;
    println!(
        "Table I: trim at V = 3026 m/s, h = 30 000 m, gamma = 0 ({} Newton iterations)",
        t.iterations
    );
    println!("  alpha_r          {:>10.4} deg", t.x[ALPHA].to_degrees());
    println!("  throttle         {:>10.4}", t.u[THROTTLE]);
    println!("  elevon           {:>10.4} deg", t.u[ELEVON].to_degrees());
    println!(
        "  fore-body def.   {:>10.4} deg",
        f.fore_body_deformation.to_degrees()
    );
    println!(
        "  aft-body def.    {:>10.4} deg",
        f.aft_body_deformation.to_degrees()
    );
    println!("  alpha_eff        {:>10.4} deg", f.alpha_eff.to_degrees());
    println!("  elevon_eff       {:>10.4} deg", f.elevon_eff.to_degrees());
    println!("  eta              {:?} m", ETA.map(|i| t.x[i]));
    println!(
        "  Mach {:.4}  qbar {:.1} Pa  L {:.1} N  D {:.1} N  T {:.1} N  P {:.1} N",
        f.mach, f.qbar, f.lift, f.drag, f.thrust, f.hinge_force
    );

    let (a, _) = linearize::linearize(&p, &t.x, &t.u);
    let mut poles = linearize::eigenvalues(&a)?;
    poles.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    println!("Table II: open-loop poles of the 11-state linearisation");
    for l in &poles {
        println!("  {:>+12.6e} {:>+12.6e}i", l.re, l.im);
    }
    let (a5, b5) = linearize::rigid_model(&p, &t);
    println!("Rigid A (5x5, elastic states frozen):{a5:.5e}B:{b5:.5e}");
    Ok(())
}
