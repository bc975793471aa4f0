//! `ghv trim` and `ghv linearize`: the paper's Table I (trim) and Table II (open-loop poles)
//! beside the plant model's values (the `ghv_plant` crate, initialised through the Rust face
//! of its FMI layer, no library loaded), with relative differences; and the rigid model A0, B0
//! at a trim, also as the controller's parameters. The plant's constants may be set by name,
//! as `ghv run --set-plant` sets them in the FMU.

use crate::connect::trim_copy_pairs;
use crate::master::{self, SimError};
use crate::model_description::{Causality, ModelDescription, ModelDescriptionError};
use crate::pack;
use fmi2_export::machine::Status;
use fmi2_export::slave::{value_type, Outcome, Slave};
use fmi2_export::{Model, ModelError, Value, VarType};
use ghv_plant::fmu::{Plant, VR_GAMMA0, VR_H0, VR_V0};
use ghv_plant::linearize::{self, EigenError};
use ghv_plant::params::Params;
use ghv_plant::state::{ALPHA, ELEVON, GAMMA, H, Q, THROTTLE, V};
use ghv_plant::trim::{Trim, TABLE_I};
use num_complex::Complex64;

/// The flight condition of Tables I and II (γ = 0), the plant crate's.
pub use ghv_plant::trim::{PAPER_GAMMA_RAD, PAPER_H_M, PAPER_V_MPS};

#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error(transparent)]
    Eigen(#[from] EigenError),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Description(#[from] ModelDescriptionError),
    #[error(transparent)]
    Set(#[from] SimError),
    #[error("--set-plant {0}: the flight condition is given by --V, --h and --gamma")]
    ConditionSet(String),
    #[error("--set-plant {0}: the trim solves for the plant's inputs, so they cannot be set")]
    InputSet(String),
    #[error("--set-plant {name}: {why}")]
    Refused { name: String, why: String },
    /// The plant FMU's initialisation at the condition refused: no trim there, or a value
    /// that came out non-finite.
    #[error("{0}")]
    Initialisation(String),
}

/// Where `ghv trim` and `ghv linearize` evaluate the plant: a flight condition (V m/s, h m,
/// flight-path angle γ rad) and the model constants with `--set-plant` applied.
#[derive(Debug, Clone, PartialEq)]
pub struct At {
    pub v_mps: f64,
    pub h_m: f64,
    pub gamma_rad: f64,
    /// (name, value text) of each `--set-plant`, in order.
    pub plant_sets: Vec<(String, String)>,
}

impl At {
    /// The paper's condition with the plant's own constants.
    pub fn paper() -> At {
        At::level(PAPER_V_MPS, PAPER_H_M)
    }

    /// Level flight at (V, h) with the plant's own constants.
    pub fn level(v_mps: f64, h_m: f64) -> At {
        At {
            v_mps,
            h_m,
            gamma_rad: PAPER_GAMMA_RAD,
            plant_sets: Vec::new(),
        }
    }
}

/// The plant model initialised at `at`, as its FMU initialises: `at`'s `--set-plant` values,
/// each resolved by name in the plant's model description and checked as the FMU checks a
/// set (type, declared range; a slip is named as `ghv run` names it), then the condition, and
/// the trim and rigid model computed and checked finite by the FMI layer. The condition has
/// options of its own, and the inputs are what a trim solves for.
fn configured(at: &At) -> Result<Plant, TableError> {
    let md = ModelDescription::parse(pack::PLANT.xml)?;
    let mut slave = Slave::<Plant>::new().map_err(ModelError::new)?;
    let refused = |o: Outcome| o.reason.unwrap_or_default();
    for (name, text) in &at.plant_sets {
        if ["V0", "h0", "gamma0"].contains(&name.as_str()) {
            return Err(TableError::ConditionSet(name.clone()));
        }
        let (vr, value) = master::settable(&md, name, text)?;
        if md
            .variable(name)
            .is_some_and(|v| v.causality == Causality::Input)
        {
            return Err(TableError::InputSet(name.clone()));
        }
        let value = match value {
            crate::value::Value::Real(x) => Value::Real(x),
            crate::value::Value::Integer(n) => Value::Integer(n),
            crate::value::Value::Boolean(b) => Value::Boolean(b),
            // The FMI layer takes no String values, and the plant declares none.
            crate::value::Value::String(_) => {
                return Err(TableError::Refused {
                    name: name.clone(),
                    why: "a String, which the plant has none of".into(),
                })
            }
        };
        let outcome = slave.set(&[vr], [value], Some(value_type(value)));
        if outcome.status != Status::Ok {
            return Err(TableError::Refused {
                name: name.clone(),
                why: refused(outcome),
            });
        }
    }
    let condition = [
        (VR_V0, at.v_mps),
        (VR_H0, at.h_m),
        (VR_GAMMA0, at.gamma_rad),
    ];
    let set = slave.set(
        &condition.map(|(vr, _)| vr),
        condition.map(|(_, x)| Value::Real(x)),
        Some(VarType::Real),
    );
    // A warning (a trim outside the calibrated envelope) is the tables' own note to make.
    let failed = |o: &Outcome| !matches!(o.status, Status::Ok | Status::Warning);
    for outcome in [set, slave.setup_experiment(0.0, None)] {
        if failed(&outcome) {
            return Err(TableError::Initialisation(refused(outcome)));
        }
    }
    for outcome in [slave.enter_initialization(), slave.exit_initialization()] {
        if failed(&outcome) {
            return Err(TableError::Initialisation(refused(outcome)));
        }
    }
    Ok(slave.model)
}

/// One line of a comparison: quantity, paper value, model value.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub quantity: &'static str,
    pub paper: f64,
    pub model: f64,
}

/// |model − paper| / |paper|, or `None` where the paper's value is 0 (no relative measure).
pub fn relative_difference(paper: f64, model: f64) -> Option<f64> {
    (paper != 0.0).then(|| (model - paper).abs() / paper.abs())
}

/// Table I of the paper (degrees where a person reads degrees) and the trim's values.
pub fn trim_rows(t: &Trim) -> Vec<Row> {
    let f = &t.forces;
    let row = |quantity, paper, model| Row {
        quantity,
        paper,
        model,
    };
    vec![
        row("V (m/s)", PAPER_V_MPS, t.x[V]),
        row("gamma (deg)", 0.0, t.x[GAMMA].to_degrees()),
        row("h (m)", PAPER_H_M, t.x[H]),
        row("alpha (deg)", TABLE_I.alpha_deg, t.x[ALPHA].to_degrees()),
        row("q (deg/s)", 0.0, t.x[Q].to_degrees()),
        row(
            "fore-body deformation (deg)",
            TABLE_I.fore_body_deformation_deg,
            f.fore_body_deformation.to_degrees(),
        ),
        row(
            "aft-body deformation (deg)",
            TABLE_I.aft_body_deformation_deg,
            f.aft_body_deformation.to_degrees(),
        ),
        row("throttle", TABLE_I.throttle, t.u[THROTTLE]),
        row("elevon (deg)", TABLE_I.elevon_deg, t.u[ELEVON].to_degrees()),
    ]
}

/// Table II of the paper: (mode, pole), upper half-plane member of each conjugate pair.
pub fn paper_poles() -> [(&'static str, Complex64); 7] {
    let c = Complex64::new;
    [
        ("rigid: height", c(-0.00036, 0.0)),
        ("rigid: phugoid", c(-5.27e-6, 0.03)),
        ("rigid: short period +", c(2.60, 0.0)),
        ("rigid: short period -", c(-2.72, 0.0)),
        ("elastic 1", c(-0.20, 20.6)),
        ("elastic 2", c(-0.59, 58.8)),
        ("elastic 3", c(-1.16, 116.0)),
    ]
}

/// Pairs each paper pole with the model pole nearest to it (each model pole used once, the
/// paper's in order); returns (mode, paper, model).
pub fn pair_poles(model: &[Complex64]) -> Vec<(&'static str, Complex64, Option<Complex64>)> {
    let mut free: Vec<Complex64> = model.iter().copied().filter(|l| l.im >= 0.0).collect();
    paper_poles()
        .into_iter()
        .map(|(mode, p)| {
            let nearest = free
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - p).norm().total_cmp(&(b.1 - p).norm()))
                .map(|(i, _)| i);
            (mode, p, nearest.map(|i| free.swap_remove(i)))
        })
        .collect()
}

fn fmt_rel(r: Option<f64>) -> String {
    r.map_or_else(|| "-".to_string(), |r| format!("{r:.2e}"))
}

/// Four decimals, or four significant digits in exponent form for tiny values (the phugoid's
/// damping).
fn fmt_num(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        format!("{x:.3e}")
    } else {
        format!("{x:.4}")
    }
}

/// Seven significant digits with a signed two-digit exponent, so that a column lines up.
fn fmt_sci(x: f64) -> String {
    let text = format!("{x:.6e}");
    match text.split_once('e').map(|(m, e)| (m, e.parse::<i32>())) {
        Some((mantissa, Ok(exponent))) => format!("{mantissa}e{exponent:+03}"),
        _ => text, // NaN, inf
    }
}

fn fmt_pole(l: Complex64) -> String {
    if l.im == 0.0 {
        fmt_num(l.re)
    } else {
        format!("{} +/- {}i", fmt_num(l.re), fmt_num(l.im))
    }
}

/// Notes when `at` is not the paper's condition, which `table` ("Table I") is for, or the
/// model's constants are not its own.
fn condition_note(table: &str, what: &str, at: &At) -> String {
    let mut out = String::new();
    let (v_mps, h_m, gamma) = (at.v_mps, at.h_m, at.gamma_rad);
    if (v_mps, h_m, gamma) != (PAPER_V_MPS, PAPER_H_M, PAPER_GAMMA_RAD) {
        let climbing = match gamma == PAPER_GAMMA_RAD {
            true => String::new(),
            false => format!(", gamma = {gamma} rad"),
        };
        out += &format!(
            "note: {table} is for V = {PAPER_V_MPS} m/s, h = {PAPER_H_M} m in level flight; this {what} is at V = {v_mps} m/s, h = {h_m} m{climbing}\n"
        );
    }
    if !at.plant_sets.is_empty() {
        let sets: Vec<String> = at
            .plant_sets
            .iter()
            .map(|(n, v)| format!("{n}={v}"))
            .collect();
        out += &format!(
            "note: with the plant constants {} (the paper's tables are for its own)\n",
            sets.join(", ")
        );
    }
    out
}

/// A note when the trim at (V, h) lies outside the model's calibrated envelope or its
/// aerodynamic fits (plant spec §9), in the words the plant FMU warns with when it starts there.
fn envelope_note(t: &Trim, h_m: f64) -> String {
    use ghv_plant::limits::{Condition, Excursions};
    let c = Condition {
        alpha_eff_rad: t.forces.alpha_eff,
        mach: t.forces.mach,
        h_m,
    };
    let outside = Excursions::of(&c);
    match outside.any() {
        true => format!(
            "note: outside what the model covers: {}\n",
            outside.describe(&c, "is outside")
        ),
        false => String::new(),
    }
}

/// The plant's constants at `at` and its trim there.
fn trim_at(at: &At) -> Result<(Params, Trim), TableError> {
    let plant = configured(at)?;
    Ok((plant.params().clone(), *plant.trim()))
}

/// `ghv trim`: the table as text.
pub fn trim_table(at: &At) -> Result<String, TableError> {
    let (_, t) = trim_at(at)?;
    let mut out = condition_note("Table I", "trim", at);
    out += &envelope_note(&t, at.h_m);
    out.push_str(&format!(
        "{:<30} {:>14} {:>14} {:>10}\n",
        "quantity", "paper", "model", "rel. diff"
    ));
    for r in trim_rows(&t) {
        out.push_str(&format!(
            "{:<30} {:>14.6} {:>14.6} {:>10}\n",
            r.quantity,
            r.paper,
            r.model,
            fmt_rel(relative_difference(r.paper, r.model))
        ));
    }
    out.push_str(&format!(
        "(trim residual {:.1e} after {} Newton iterations)\n",
        t.residual, t.iterations
    ));
    Ok(out)
}

/// `ghv linearize`: Table II against the 11-state linearisation's eigenvalues at the trim at
/// `at`; then the rigid model A0, B0 there (plant spec §8), row by row.
pub fn linearize_table(at: &At) -> Result<String, TableError> {
    let (p, t) = trim_at(at)?;
    let (a, _) = linearize::linearize(&p, &t.x, &t.u);
    let poles = linearize::eigenvalues(&a)?;
    let mut out = condition_note("Table II", "linearisation", at);
    out += &envelope_note(&t, at.h_m);
    out.push_str(&format!(
        "{:<24} {:>26} {:>28} {:>10}\n",
        "mode", "paper", "model", "|dl|/|l|"
    ));
    for (mode, paper, model) in pair_poles(&poles) {
        let (m, rel) = match model {
            Some(m) => (
                fmt_pole(m),
                fmt_rel(Some((m - paper).norm() / paper.norm())),
            ),
            None => ("-".to_string(), "-".to_string()),
        };
        out.push_str(&format!(
            "{mode:<24} {:>26} {m:>28} {rel:>10}\n",
            fmt_pole(paper)
        ));
    }
    let (a0, b0) = linearize::rigid_model(&p, &t);
    out.push_str("\nrigid model (x = [V, gamma, h, alpha, q], u = [throttle, elevon], SI):\n");
    let lines = |name: &str, rows: Vec<String>| -> String {
        rows.iter()
            .enumerate()
            .map(|(i, row)| format!("{:<3}{row}\n", if i == 0 { name } else { "" }))
            .collect()
    };
    let row = |entries: &mut dyn Iterator<Item = &f64>| -> String {
        entries.map(|x| format!(" {:>13}", fmt_sci(*x))).collect()
    };
    out += &lines("A0", a0.row_iter().map(|r| row(&mut r.iter())).collect());
    out += &lines("B0", b0.row_iter().map(|r| row(&mut r.iter())).collect());
    Ok(out)
}

/// `ghv linearize --controller-params`: the controller's trim point and initial model from the
/// plant FMU's own model at its trim at (V, h), as `name=value` lines for `ghv run --set`,
/// copied by the rule `ghv run` follows ([`crate::connect::trim_copy_pairs`] on the two
/// packed model descriptions). Values are written in full, to round-trip exactly.
pub fn controller_parameters(at: &At) -> Result<String, TableError> {
    let plant_md = ModelDescription::parse(pack::PLANT.xml)?;
    let controller_md = ModelDescription::parse(pack::CONTROLLER.xml)?;
    let plant = configured(at)?;
    let mut out = String::new();
    for (source, destination) in trim_copy_pairs(&plant_md, &controller_md) {
        if let Value::Real(x) = plant.get(source.value_reference)? {
            out.push_str(&format!("{}={x}\n", destination.name));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ghv_plant::trim::trim;

    /// A condition outside the calibrated envelope says so; the paper's does not.
    #[test]
    fn the_trim_table_notes_a_condition_outside_the_calibration() {
        let note = "note: outside what the model covers: ";
        assert!(!trim_table(&At::paper()).unwrap().contains(note));
        let t = trim_table(&At::level(2000.0, 20_000.0)).unwrap();
        let line = t
            .lines()
            .find(|l| l.starts_with(note))
            .unwrap_or_else(|| panic!("{t}"));
        assert!(
            line.contains("Mach = 6.778 is outside the calibrated range (9 to 11.5)"),
            "{line}"
        );
        assert!(
            line.contains("h = 20000 m is outside the calibrated range (28000 to 36000 m)"),
            "{line}"
        );
    }

    #[test]
    fn relative_difference_skips_zero_references() {
        assert_eq!(relative_difference(0.0, 1.0), None);
        assert_eq!(relative_difference(2.0, 2.5), Some(0.25));
        assert_eq!(relative_difference(-4.0, -3.0), Some(0.25));
    }

    #[test]
    fn poles_pair_with_their_nearest_model_pole_once() {
        let paper = paper_poles();
        // The model poles: the paper's, perturbed, with conjugates, in scrambled order.
        let mut model: Vec<Complex64> = paper
            .iter()
            .flat_map(|(_, p)| {
                let q = p * 1.01;
                if q.im == 0.0 {
                    vec![q]
                } else {
                    vec![q, q.conj()]
                }
            })
            .collect();
        model.reverse();
        let pairs = pair_poles(&model);
        assert_eq!(pairs.len(), paper.len());
        for ((_, p, m), (_, want)) in pairs.iter().zip(paper) {
            assert_eq!(*p, want);
            assert_eq!(m.unwrap(), want * 1.01);
        }
    }

    #[test]
    fn tables_reproduce_the_specs_stated_agreement() {
        // The rows `ghv trim` prints carry the trim's values in the table's units, each beside
        // its Table I entry (the trim itself meets them to 2.1e-10: trim.rs); §7: elastic poles
        // and short period within 1 %, the phugoid the known exception.
        let t = trim(&Params::default(), PAPER_V_MPS, PAPER_H_M, PAPER_GAMMA_RAD).unwrap();
        for r in trim_rows(&t) {
            match relative_difference(r.paper, r.model) {
                Some(d) => assert!(d < 1e-9, "{}: {} vs {}", r.quantity, r.model, r.paper),
                None => assert!(r.model.abs() < 1e-9, "{}: {}", r.quantity, r.model),
            }
        }
        let (a, _) = linearize::linearize(&Params::default(), &t.x, &t.u);
        let poles = linearize::eigenvalues(&a).unwrap();
        for (mode, paper, model) in pair_poles(&poles) {
            let rel = (model.unwrap() - paper).norm() / paper.norm();
            let bound = if mode.contains("phugoid") { 0.3 } else { 0.01 };
            assert!(rel < bound, "{mode}: {rel}");
        }
        assert!(linearize_table(&At::paper()).unwrap().contains("elastic 3"));
        assert!(trim_table(&At::level(3026.0, 30_000.0))
            .unwrap()
            .contains("elevon"));
        let e = trim_table(&At::level(-1.0, 30_000.0))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("value -1 for V0 (vr 100) is outside (0, inf) m/s"),
            "{e}"
        );
    }

    /// The rigid model printed row by row is the plant's at the trim asked for.
    #[test]
    fn linearize_prints_the_rigid_model_at_the_condition_asked() {
        let p = Params::default();
        let (a0, b0) = linearize::rigid_model(&p, &trim(&p, 3100.0, 31_000.0, 0.0).unwrap());
        let text = linearize_table(&At::level(3100.0, 31_000.0)).unwrap();
        assert!(
            text.starts_with("note: Table II is for V = 3026 m/s"),
            "{text}"
        );
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip_while(|l| !l.starts_with("A0"))
            .map(|l| {
                l.trim_start_matches(['A', 'B', '0'])
                    .split_whitespace()
                    .map(|x| x.parse().unwrap())
                    .collect()
            })
            .collect();
        assert_eq!(rows.len(), 10, "{text}");
        for i in 0..5 {
            for j in 0..5 {
                let want = a0[(i, j)];
                assert!(
                    (rows[i][j] - want).abs() <= 1e-6 * want.abs(),
                    "A0[{i},{j}]"
                );
            }
            for j in 0..2 {
                let want = b0[(i, j)];
                assert!(
                    (rows[5 + i][j] - want).abs() <= 1e-6 * want.abs(),
                    "B0[{i},{j}]"
                );
            }
        }
    }

    /// `--set-plant` changes the model the tables are of: the trim at the paper's condition
    /// with a stiffer pitch moment is that of the model with it (computed here from the
    /// constants directly), said in a note; a climb angle moves γ. A name the plant lacks is
    /// a slip named as `ghv run` names it, the condition and the inputs have their own say,
    /// and a value the plant FMU refuses is refused here too.
    #[test]
    fn plant_constants_and_the_climb_angle_reach_the_tables() {
        let with = |sets: &[(&str, &str)], gamma_rad| At {
            gamma_rad,
            plant_sets: sets
                .iter()
                .map(|(n, v)| (n.to_string(), v.to_string()))
                .collect(),
            ..At::paper()
        };
        let p = Params {
            cm_a: 4.5,
            ..Params::default()
        };
        let t = trim(&p, PAPER_V_MPS, PAPER_H_M, 0.0).unwrap();
        let text = trim_table(&with(&[("CM_a", "4.5")], 0.0)).unwrap();
        assert!(
            text.starts_with("note: with the plant constants CM_a=4.5"),
            "{text}"
        );
        // The model column of the elevon row: the moment balance is what CM_a moves.
        let elevon = |text: &str| {
            let line = text.lines().find(|l| l.starts_with("elevon")).unwrap();
            line.split_whitespace().nth(3).unwrap().to_string()
        };
        assert_eq!(elevon(&text), format!("{:.6}", t.u[ELEVON].to_degrees()));
        assert_ne!(elevon(&text), elevon(&trim_table(&At::paper()).unwrap()));

        let climb = trim_table(&with(&[], 0.01)).unwrap();
        assert!(climb.contains("gamma = 0.01 rad"), "{climb}");
        let gamma = climb.lines().find(|l| l.starts_with("gamma")).unwrap();
        assert!(
            gamma.contains(&format!("{:.6}", 0.01f64.to_degrees())),
            "{gamma}"
        );

        for (set, said) in [
            (("CM_aa", "4.5"), "did you mean CM_a?"),
            (("h0", "31000"), "--V, --h and --gamma"),
            (
                ("throttle", "0.2"),
                "the trim solves for the plant's inputs",
            ),
            (("m", "-1"), "--set-plant m: "),
            // In its range, but A0 comes out NaN: refused as the FMU's initialisation does.
            (("R_E", "1e120"), "A0_21 (vr 215) is NaN"),
        ] {
            let e = linearize_table(&with(&[set], 0.0)).unwrap_err().to_string();
            assert!(e.contains(said), "{set:?}: {e}");
        }
    }

    /// Every line is `name=value` for a controller parameter, the value exact: the trim point
    /// and all 35 entries of A0, B0 at the trim asked for.
    #[test]
    fn controller_parameters_are_the_controllers_names_with_the_plants_values() {
        let p = Params::default();
        let t = trim(&p, 3100.0, 31_000.0, 0.0).unwrap();
        let (a0, b0) = linearize::rigid_model(&p, &t);
        let text = controller_parameters(&At::level(3100.0, 31_000.0)).unwrap();
        let lines: Vec<(&str, f64)> = text
            .lines()
            .map(|l| {
                let (name, value) = l.split_once('=').unwrap();
                (name, value.parse().unwrap())
            })
            .collect();
        assert_eq!(lines.len(), 6 + 35, "{text}");
        for (name, _) in &lines {
            let v = ghv_controller::fmu::Controller::info().variable(name);
            assert!(
                v.is_some_and(|v| v.causality == fmi2_export::Causality::Parameter),
                "{name} is no controller parameter"
            );
        }
        let value = |name: &str| lines.iter().find(|(n, _)| *n == name).unwrap().1;
        assert_eq!(value("V_trim"), 3100.0);
        assert_eq!(value("h_trim"), 31_000.0);
        assert_eq!(value("alpha_trim"), t.x[ALPHA]);
        assert_eq!(value("throttle_trim"), t.u[THROTTLE]);
        assert_eq!(value("elevon_trim"), t.u[ELEVON]);
        assert_eq!(value("A0_32"), a0[(2, 1)]);
        assert_eq!(value("A0_14"), a0[(0, 3)]);
        assert_eq!(value("B0_52"), b0[(4, 1)]);
        assert!(controller_parameters(&At::level(300.0, 31_000.0)).is_err());
    }
}
