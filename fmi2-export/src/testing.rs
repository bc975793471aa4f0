//! Checks for a model crate's own tests (feature `testing`, which a model enables for its
//! dev-dependency on this crate): the variable table, the start values and the declared
//! dependencies against the model, and the committed model description and parameter table
//! against what the table generates. No FMU library calls them (a build of the workspace's
//! tests compiles them into the crate all of it shares, unused there).

use std::path::Path;

use crate::description::{model_description_xml, parameter_table};
use crate::machine::Status;
use crate::model::{Causality, Model, Value, ValueRef, VarType, Variable};
use crate::rules;
use crate::slave::Slave;

/// Why `table` is no valid FMI 2.0 variable table: a row whose causality, variability and
/// `initial` do not combine (which decides whether it has a start value), a bad unit or range,
/// or a name or value reference used twice. For a model's unit test.
pub fn check_table(table: &[Variable]) -> Result<(), String> {
    match rules::table_violation(table) {
        Some(why) => Err(why),
        None => Ok(()),
    }
}

/// Why a fresh instance of `M` has a start value the export layer itself would refuse to set
/// (wrong type, not finite, outside the row's range) or the model refuses to take back. For a
/// model's unit test: the XML writer only checks that the start values can be written.
pub fn check_start_values<M: Model>() -> Result<(), String> {
    let mut slave = Slave::<M>::new()?;
    for v in M::info().variables.iter().filter(|v| rules::has_start(v)) {
        let mut start = Value::Boolean(false);
        slave.get(&[v.vr], Some(v.ty), |_, value| {
            start = value;
            Ok(())
        })?;
        if let Some(why) = slave.set(&[v.vr], [start], Some(v.ty)).reason {
            return Err(format!("start value {start:?} of {}: {why}", v.name));
        }
    }
    Ok(())
}

/// Why the outputs' declared direct dependencies ([`Row::depends_on`](crate::table::Row::depends_on)) disagree with the
/// model `M`. A fresh instance is initialised at t = 0 and stepped once over `h`; then each
/// input in `deltas` (every input of the table, Real) is moved by its delta at that
/// communication point and back. An output that moves must be declared dependent on the input,
/// and one declared dependent (explicitly or by the standard's default) must move. For a
/// model's unit test, so that the declaration cannot drift from the code.
pub fn check_dependencies<M: Model>(h: f64, deltas: &[(ValueRef, f64)]) -> Result<(), String> {
    let vars = M::info().variables;
    if let Some(v) = vars
        .iter()
        .find(|v| v.causality == Causality::Input && !deltas.iter().any(|d| d.0 == v.vr))
    {
        return Err(format!("input {} (vr {}) has no delta", v.name, v.vr));
    }
    let mut slave = Slave::<M>::new()?;
    for outcome in [
        slave.setup_experiment(0.0, None),
        slave.enter_initialization(),
        slave.exit_initialization(),
        slave.do_step(0.0, h),
    ] {
        if let Some(why) = outcome.reason.filter(|_| outcome.status > Status::Warning) {
            return Err(why);
        }
    }
    let outputs: Vec<&Variable> = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    let read = |slave: &mut Slave<M>, v: &Variable| -> Result<Value, String> {
        let mut value = Value::Boolean(false);
        slave.get(&[v.vr], Some(v.ty), |_, x| {
            value = x;
            Ok(())
        })?;
        Ok(value)
    };
    let base = outputs
        .iter()
        .map(|v| read(&mut slave, v))
        .collect::<Result<Vec<_>, _>>()?;
    for &(input, delta) in deltas {
        let Some(iv) = vars.iter().find(|v| v.vr == input) else {
            return Err(format!("vr {input} is no variable"));
        };
        let Value::Real(before) = read(&mut slave, iv)? else {
            return Err(format!("input {} is not a Real", iv.name));
        };
        for x in [before + delta, before] {
            if let Some(why) = slave
                .set(&[input], [Value::Real(x)], Some(VarType::Real))
                .reason
            {
                return Err(why);
            }
            let restored = x == before;
            for (v, was) in outputs.iter().zip(&base) {
                let moves = read(&mut slave, v)? != *was;
                let declared = v.depends_on.is_none_or(|d| d.contains(&input));
                if restored && moves {
                    return Err(format!(
                        "output {} does not return with {}",
                        v.name, iv.name
                    ));
                }
                if !restored && moves != declared {
                    return Err(format!(
                        "output {} {} when input {} moves by {delta}, but declares {}",
                        v.name,
                        if moves { "moves" } else { "stays" },
                        iv.name,
                        if declared { "a dependence" } else { "none" },
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Test helper: the committed file at `path` must equal the generated XML; with
/// `GHV_BLESS=1` the file is rewritten instead. Panics (fails the test) on a mismatch.
pub fn assert_committed_xml<M: Model>(path: &Path) {
    let generated = model_description_xml::<M>()
        .unwrap_or_else(|e| panic!("cannot generate the model description: {e}"));
    assert_committed(path, |_| generated);
}

/// Test helper: in the Markdown file at `path`, the lines between `<!-- generated: NAME -->`
/// and `<!-- end generated: NAME -->` must be [`parameter_table`] of `M`; with `GHV_BLESS=1`
/// they are rewritten instead. Panics (fails the test) on a mismatch or a missing marker.
pub fn assert_committed_parameter_table<M: Model>(path: &Path, name: &str) {
    let table = parameter_table::<M>()
        .unwrap_or_else(|e| panic!("cannot generate the parameter table: {e}"));
    let (begin, end) = (
        format!("<!-- generated: {name} -->\n"),
        format!("<!-- end generated: {name} -->"),
    );
    assert_committed(path, |committed| {
        let from = committed
            .find(&begin)
            .map(|i| i + begin.len())
            .unwrap_or_else(|| panic!("{} has no line {begin:?}", path.display()));
        let to = committed[from..]
            .find(&end)
            .map(|i| from + i)
            .unwrap_or_else(|| panic!("{} has no line {end:?}", path.display()));
        format!("{}{table}{}", &committed[..from], &committed[to..])
    });
}

/// The committed file at `path` must equal `generate(committed text)`; with `GHV_BLESS=1` it
/// is rewritten to that instead.
fn assert_committed(path: &Path, generate: impl FnOnce(&str) -> String) {
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    let generated = generate(&committed);
    if std::env::var("GHV_BLESS").as_deref() == Ok("1") {
        std::fs::write(path, &generated)
            .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
        return;
    }
    if committed.is_empty() {
        panic!("cannot read {}", path.display());
    }
    if committed != generated {
        let line = committed
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| committed.lines().count().min(generated.lines().count()));
        panic!(
            "{} is stale (first difference at line {}); regenerate with GHV_BLESS=1",
            path.display(),
            line + 1
        );
    }
}
