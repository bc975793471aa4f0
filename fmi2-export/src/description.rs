//! `modelDescription.xml` written from a model's variable table and the start values of a
//! fresh instance, so the XML can never disagree with the code.

use std::fmt::Write as _;

use crate::logging::Category;
use crate::model::{Causality, Initial, Model, ModelError, Value, VarType, Variability, Variable};
use crate::rules;
use crate::units;

/// The complete FMI 2.0 `modelDescription.xml` of `M`.
pub fn model_description_xml<M: Model>() -> Result<String, ModelError> {
    let model = M::instantiate()?;
    description_xml(Some((guid::<M>()?, &model)))
}

/// The GUID of `M`, computed once per process: a UUID (RFC 9562 version 8, the layout for
/// custom hashes) from the SHA-256 of `M`'s model description without the GUID and the start
/// values. Any change of the contract — a variable, its reference, causality, range, unit,
/// description or dependencies, the capabilities, the version — changes it, so an XML and a
/// binary from different builds are refused together at `fmi2Instantiate`, and a serialized
/// state from another build at `fmi2DeSerializeFMUstate`. The start values are left out because
/// some are computed (the plant's trim): their last digits may differ between C libraries, and
/// the binary must accept its own XML on every machine it runs on.
pub fn guid<M: Model>() -> Result<&'static str, ModelError> {
    let cell = &M::info().guid.0;
    if cell.get().is_none() {
        let derived = uuid_text(&description_xml::<M>(None)?);
        // Another thread may have stored the same text meanwhile; either is the one.
        let _ = cell.set(derived);
    }
    Ok(cell
        .get()
        .and_then(|g| std::str::from_utf8(g).ok())
        .unwrap_or(""))
}

/// `{xxxxxxxx-xxxx-8xxx-yxxx-xxxxxxxxxxxx}` from the first 128 bits of SHA-256(`text`).
pub fn uuid_of(text: &str) -> String {
    String::from_utf8_lossy(&uuid_text(text)).into_owned()
}

/// [`uuid_of`] as bytes in place: the cell of a `static ModelInfo` keeps them without a heap
/// block, which would outlive an unloaded FMU library as a leak.
fn uuid_text(text: &str) -> [u8; GUID_LEN] {
    use sha2::{Digest, Sha256};
    const HEX: &[u8; 16] = b"0123456789abcdef";
    let digest = Sha256::digest(text.as_bytes());
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    b[6] = (b[6] & 0x0f) | 0x80;
    b[8] = (b[8] & 0x3f) | 0x80;
    let mut out = [b'-'; GUID_LEN];
    (out[0], out[GUID_LEN - 1]) = (b'{', b'}');
    // Hex digits of byte i land after the dashes that precede them (8-4-4-4-12 groups).
    let mut at = 1;
    for (i, byte) in b.iter().enumerate() {
        if matches!(i, 4 | 6 | 8 | 10) {
            at += 1;
        }
        out[at] = HEX[usize::from(byte >> 4)];
        out[at + 1] = HEX[usize::from(byte & 0x0f)];
        at += 2;
    }
    out
}

/// Length of `{` + 36-character UUID + `}`.
pub(crate) const GUID_LEN: usize = 38;

/// The copyright line of the workspace's MIT licence text, the one place it is written.
fn copyright() -> &'static str {
    include_str!("../../LICENSE-MIT")
        .lines()
        .find(|line| line.starts_with("Copyright"))
        .unwrap_or_default()
}

/// The description with its GUID and the start values of `model`, or with neither (the text
/// the GUID is derived from).
fn description_xml<M: Model>(full: Option<(&str, &M)>) -> Result<String, ModelError> {
    let (guid, model) = (full.map(|f| f.0), full.map(|f| f.1));
    let info = M::info();
    if let Some(why) = rules::table_violation(info.variables) {
        return Err(ModelError::new(why));
    }
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut root = vec![
        ("fmiVersion", "2.0".to_owned()),
        ("modelName", info.model_name.into()),
    ];
    root.extend(guid.map(|g| ("guid", g.to_owned())));
    root.extend([
        ("description", info.description.into()),
        // The workspace's authors, version and licence, which every crate of it shares, and
        // the copyright line of its licence text.
        ("author", env!("CARGO_PKG_AUTHORS").into()),
        ("version", env!("CARGO_PKG_VERSION").into()),
        ("copyright", copyright().into()),
        ("license", env!("CARGO_PKG_LICENSE").into()),
        ("generationTool", "ghv-fmi".into()),
        ("variableNamingConvention", "flat".into()),
        ("numberOfEventIndicators", "0".into()),
    ]);
    x.push_str(&open_tag("fmiModelDescription", &root, false));
    x.push('\n');
    write_co_simulation(&mut x, info.model_identifier);
    write_units(&mut x, info.variables)?;
    write_log_categories(&mut x);
    if let Some((start, stop, step)) = info.default_experiment {
        x.push_str("  ");
        x.push_str(&open_tag(
            "DefaultExperiment",
            &[
                ("startTime", real(start)?),
                ("stopTime", real(stop)?),
                ("stepSize", real(step)?),
            ],
            true,
        ));
        x.push('\n');
    }
    write_variables(&mut x, model, info.variables)?;
    write_structure(&mut x, info.variables);
    x.push_str("</fmiModelDescription>\n");
    Ok(x)
}

/// The parameters and calculated parameters of `M` as a Markdown table, in table order: name,
/// unit (with its display unit), the start value of a fresh instance to six significant digits
/// (a computed one may differ in its last digits between C libraries), the range a set
/// accepts, and the description.
pub fn parameter_table<M: Model>() -> Result<String, ModelError> {
    let model = M::instantiate()?;
    let mut t = String::from(
        "| name | kind | unit | start | range | meaning |\n|---|---|---|---|---|---|\n",
    );
    let parameters = M::info().variables.iter().filter(|v| {
        matches!(
            v.causality,
            Causality::Parameter | Causality::CalculatedParameter
        )
    });
    for v in parameters {
        let unit = match (v.unit, v.display_unit) {
            (Some(u), Some(d)) => format!("{u} (shown in {d})"),
            (Some(u), None) => u.to_owned(),
            _ => "–".to_owned(),
        };
        let (kind, start) = if v.causality == Causality::CalculatedParameter {
            ("calculated", "at initialisation".to_owned())
        } else {
            let start = match model.get(v.vr)? {
                Value::Real(x) => crate::logging::readable(x),
                Value::Integer(i) => i.to_string(),
                Value::Boolean(b) => b.to_string(),
            };
            (
                if v.variability == Variability::Tunable {
                    "tunable"
                } else {
                    "fixed"
                },
                start,
            )
        };
        let range = if v.min.is_some() || v.max.is_some() {
            rules::range_text(v)
        } else {
            "–".to_owned()
        };
        let _ = writeln!(
            t,
            "| `{}` | {kind} | {unit} | {start} | {range} | {} |",
            v.name,
            v.description.replace('|', "\\|")
        );
    }
    Ok(t)
}

fn write_co_simulation(x: &mut String, model_identifier: &str) {
    let flag = |b: bool| if b { "true" } else { "false" }.to_owned();
    x.push_str("  ");
    x.push_str(&open_tag(
        "CoSimulation",
        &[
            ("modelIdentifier", model_identifier.into()),
            ("needsExecutionTool", flag(false)),
            ("canHandleVariableCommunicationStepSize", flag(true)),
            ("canInterpolateInputs", flag(false)),
            ("maxOutputDerivativeOrder", "0".into()),
            ("canRunAsynchronuously", flag(false)),
            ("canBeInstantiatedOnlyOncePerProcess", flag(false)),
            ("canNotUseMemoryManagementFunctions", flag(true)),
            ("canGetAndSetFMUstate", flag(true)),
            ("canSerializeFMUstate", flag(true)),
            ("providesDirectionalDerivative", flag(false)),
        ],
        true,
    ));
    x.push('\n');
}

fn write_units(x: &mut String, vars: &[Variable]) -> Result<(), ModelError> {
    let mut used: Vec<&str> = Vec::new();
    for u in vars.iter().filter_map(|v| v.unit) {
        if !used.contains(&u) {
            used.push(u);
        }
    }
    for v in vars {
        if let (Some(u), Some(d)) = (v.unit, v.display_unit) {
            if !units::display_units(u).iter().any(|(name, _)| *name == d) {
                return Err(ModelError::new(format!(
                    "variable {}: unit {u} has no display unit {d}",
                    v.name
                )));
            }
        }
    }
    if used.is_empty() {
        return Ok(());
    }
    x.push_str("  <UnitDefinitions>\n");
    for u in used {
        let base = units::parse(u).map_err(ModelError::new)?;
        x.push_str("    ");
        x.push_str(&open_tag("Unit", &[("name", u.into())], false));
        x.push_str("\n      ");
        let mut attrs: Vec<(&str, String)> = units::BASE_NAMES
            .iter()
            .zip(base.exponents)
            .filter(|(_, e)| *e != 0)
            .map(|(n, e)| (*n, e.to_string()))
            .collect();
        if base.factor != 1.0 {
            attrs.push(("factor", real(base.factor)?));
        }
        x.push_str(&open_tag("BaseUnit", &attrs, true));
        for &(name, factor) in units::display_units(u) {
            x.push_str("\n      ");
            x.push_str(&open_tag(
                "DisplayUnit",
                &[("name", name.into()), ("factor", real(factor)?)],
                true,
            ));
        }
        x.push_str("\n    </Unit>\n");
    }
    x.push_str("  </UnitDefinitions>\n");
    Ok(())
}

fn write_log_categories(x: &mut String) {
    x.push_str("  <LogCategories>\n");
    for c in Category::ALL {
        x.push_str("    ");
        x.push_str(&open_tag(
            "Category",
            &[
                ("name", c.name().into()),
                ("description", c.description().into()),
            ],
            true,
        ));
        x.push('\n');
    }
    x.push_str("  </LogCategories>\n");
}

fn write_variables<M: Model>(
    x: &mut String,
    model: Option<&M>,
    vars: &[Variable],
) -> Result<(), ModelError> {
    x.push_str("  <ModelVariables>\n");
    for (i, v) in vars.iter().enumerate() {
        let _ = writeln!(x, "    <!-- index {} -->", i + 1);
        let mut attrs = vec![
            ("name", v.name.to_owned()),
            ("valueReference", v.vr.to_string()),
            ("description", v.description.to_owned()),
            ("causality", causality(v.causality).into()),
            ("variability", variability(v.variability).into()),
        ];
        if let Some(init) = v.initial {
            attrs.push(("initial", initial(init).into()));
        }
        x.push_str("    ");
        x.push_str(&open_tag("ScalarVariable", &attrs, false));
        x.push_str("\n      ");
        x.push_str(&type_element(model, v)?);
        x.push_str("\n    </ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n");
    Ok(())
}

/// The `<Real>`/`<Integer>`/`<Boolean>` element: unit, range and the instance's start value
/// (if there is an instance).
fn type_element<M: Model>(model: Option<&M>, v: &Variable) -> Result<String, ModelError> {
    let mut attrs: Vec<(&str, String)> = Vec::new();
    if let Some(u) = v.unit {
        attrs.push(("unit", u.into()));
    }
    if let Some(d) = v.display_unit {
        attrs.push(("displayUnit", d.into()));
    }
    let bound = |b: f64| match v.ty {
        VarType::Integer => integer(b, v),
        _ => real(b),
    };
    let (min, max) = rules::declared_bounds(v);
    if let Some(lo) = min {
        attrs.push(("min", bound(lo)?));
    }
    if let Some(hi) = max {
        attrs.push(("max", bound(hi)?));
    }
    if let Some(model) = model.filter(|_| rules::has_start(v)) {
        let start = match (v.ty, model.get(v.vr)?) {
            (VarType::Real, Value::Real(r)) => {
                real(r).map_err(|e| ModelError::new(format!("start of {}: {e}", v.name)))?
            }
            (VarType::Integer, Value::Integer(i)) => i.to_string(),
            (VarType::Boolean, Value::Boolean(b)) => b.to_string(),
            (ty, value) => {
                return Err(ModelError::new(format!(
                    "start of {} is {value:?}, declared {ty:?}",
                    v.name
                )))
            }
        };
        attrs.push(("start", start));
    }
    let name = match v.ty {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
    };
    Ok(open_tag(name, &attrs, true))
}

fn write_structure(x: &mut String, vars: &[Variable]) {
    let indices = |keep: &dyn Fn(&Variable) -> bool| -> Vec<usize> {
        vars.iter()
            .enumerate()
            .filter(|(_, v)| keep(v))
            .map(|(i, _)| i + 1)
            .collect()
    };
    let outputs = indices(&|v| v.causality == Causality::Output);
    let initial_unknowns = indices(&|v| match v.causality {
        Causality::Output => matches!(
            rules::effective_initial(v),
            Some(Initial::Approx | Initial::Calculated)
        ),
        Causality::CalculatedParameter => true,
        _ => false,
    });
    x.push_str("  <ModelStructure>\n");
    for (element, list, with_dependencies) in [
        ("Outputs", outputs, true),
        ("InitialUnknowns", initial_unknowns, false),
    ] {
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(x, "    <{element}>");
        for i in list {
            let mut attrs = vec![("index", i.to_string())];
            if with_dependencies {
                attrs.extend(dependencies(vars, &vars[i - 1]));
            }
            let _ = writeln!(x, "      {}", open_tag("Unknown", &attrs, true));
        }
        let _ = writeln!(x, "    </{element}>");
    }
    x.push_str("  </ModelStructure>\n");
}

/// `dependencies` (the 1-based indices of the inputs an output depends on directly) and
/// `dependenciesKind`, when the table declares them. Every direct dependence is `dependent`:
/// nothing here promises more structure (linearity) than that.
fn dependencies(vars: &[Variable], output: &Variable) -> Vec<(&'static str, String)> {
    let Some(known) = output.depends_on else {
        return Vec::new();
    };
    let indices: Vec<String> = known
        .iter()
        .filter_map(|vr| vars.iter().position(|v| v.vr == *vr))
        .map(|i| (i + 1).to_string())
        .collect();
    let kinds = vec!["dependent"; indices.len()].join(" ");
    let mut attrs = vec![("dependencies", indices.join(" "))];
    if !indices.is_empty() {
        attrs.push(("dependenciesKind", kinds));
    }
    attrs
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

/// The shortest text that parses back to exactly `x` (Rust's float formatting is round-trip
/// exact); exponent notation outside a readable range.
pub fn real(x: f64) -> Result<String, ModelError> {
    if !x.is_finite() {
        return Err(ModelError::new(format!(
            "{x} cannot be written as an xs:double"
        )));
    }
    let a = x.abs();
    Ok(if a == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    })
}

fn integer(x: f64, v: &Variable) -> Result<String, ModelError> {
    if x.fract() != 0.0 || x < f64::from(i32::MIN) || x > f64::from(i32::MAX) {
        return Err(ModelError::new(format!(
            "bound {x} of Integer {} is not a 32-bit integer",
            v.name
        )));
    }
    Ok(format!("{}", x as i32))
}

/// `<name a="v" …>` (or `/>` when `empty`), with attribute values escaped.
fn open_tag(name: &str, attrs: &[(&str, String)], empty: bool) -> String {
    let mut s = format!("<{name}");
    for (k, v) in attrs {
        let _ = write!(s, " {k}=\"{}\"", escape(v));
    }
    s.push_str(if empty { "/>" } else { ">" });
    s
}

/// Escapes text for a double-quoted XML attribute; whitespace other than a space is written as
/// a character reference so parsers do not normalise it away.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' | '\r' | '\t' => {
                let _ = write!(out, "&#{};", ch as u32);
            }
            // Other control characters are not allowed in XML 1.0 at all.
            c if (c as u32) < 0x20 => {}
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_round_trip_exactly() {
        for x in [
            0.1,
            1.0 / 3.0,
            3326.0,
            -1e-12,
            6.02214076e23,
            398600441800000.0,
            -0.0,
        ] {
            let s = real(x).unwrap();
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
        assert!(real(f64::NAN).is_err());
    }

    #[test]
    fn uuids_are_version_8_and_follow_every_byte_of_the_text() {
        let a = uuid_of("<fmiModelDescription a=\"1\"/>");
        assert_eq!(a, uuid_of("<fmiModelDescription a=\"1\"/>"));
        assert_ne!(a, uuid_of("<fmiModelDescription a=\"2\"/>"));
        let groups: Vec<&str> = a.trim_matches(['{', '}']).split('-').collect();
        let lengths: Vec<usize> = groups.iter().map(|g| g.len()).collect();
        assert_eq!(lengths, [8, 4, 4, 4, 12], "{a}");
        assert!(groups[2].starts_with('8'), "version 8: {a}");
        assert!(
            matches!(groups[3].as_bytes()[0], b'8' | b'9' | b'a' | b'b'),
            "{a}"
        );
        assert!(a.chars().all(|c| "{}-0123456789abcdef".contains(c)), "{a}");
    }

    #[test]
    fn escaping_covers_markup_and_newlines() {
        assert_eq!(escape("a<b & \"c\"\n"), "a&lt;b &amp; &quot;c&quot;&#10;");
    }
}
