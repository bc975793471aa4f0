//! The FMI 2.0 rules on a variable's causality, variability and `initial` (standard §2.2.7):
//! which combinations exist, the default `initial`, whether a start value is written, and when
//! `fmi2Set*` may change the variable.

use crate::logging::{exact, readable};
use crate::machine::State;
use crate::model::{Causality, Initial, VarType, Variability, Variable};
use crate::units;

/// The `initial` a variable has once the standard's default is applied; `None` for inputs,
/// which have no `initial` but always a start value.
pub fn effective_initial(v: &Variable) -> Option<Initial> {
    if v.causality == Causality::Input {
        return None;
    }
    v.initial.or(Some(match (v.causality, v.variability) {
        (Causality::Parameter, _) | (_, Variability::Constant) => Initial::Exact,
        _ => Initial::Calculated,
    }))
}

/// Why a variable-table row breaks the standard, or `None` when it is well formed.
pub fn violation(v: &Variable) -> Option<String> {
    use Causality as C;
    use Variability as Va;
    let combination_ok = match v.causality {
        C::Parameter | C::CalculatedParameter => {
            matches!(v.variability, Va::Fixed | Va::Tunable)
        }
        C::Input => matches!(v.variability, Va::Discrete | Va::Continuous),
        C::Output => !matches!(v.variability, Va::Fixed | Va::Tunable),
        C::Local => true,
    };
    if !combination_ok {
        return Some(format!(
            "causality {:?} cannot have variability {:?}",
            v.causality, v.variability
        ));
    }
    if v.variability == Va::Continuous && v.ty != VarType::Real {
        return Some("only a Real can be continuous".to_owned());
    }
    let initial_ok = match (v.initial, v.causality, v.variability) {
        (None, _, _) => true,
        (Some(_), C::Input, _) => false,
        (Some(i), C::Parameter, _) | (Some(i), _, Va::Constant) => i == Initial::Exact,
        (Some(i), C::CalculatedParameter, _) | (Some(i), C::Local, Va::Fixed | Va::Tunable) => {
            i != Initial::Exact
        }
        (Some(_), _, _) => true,
    };
    if !initial_ok {
        return Some(format!(
            "initial {:?} is not allowed for causality {:?}, variability {:?}",
            v.initial, v.causality, v.variability
        ));
    }
    if v.ty == VarType::Boolean && (v.min.is_some() || v.max.is_some()) {
        return Some("a Boolean has no min/max".to_owned());
    }
    if v.ty != VarType::Real && (v.unit.is_some() || v.display_unit.is_some()) {
        return Some("only a Real has a unit".to_owned());
    }
    if v.display_unit.is_some() && v.unit.is_none() {
        return Some("a displayUnit needs a unit".to_owned());
    }
    for bound in [v.min, v.max].into_iter().flatten() {
        if !bound.is_finite() {
            return Some(format!("bound {bound} is not finite"));
        }
    }
    if let (Some(lo), Some(hi)) = (v.min, v.max) {
        if lo > hi || (lo == hi && (v.open.0 || v.open.1)) {
            return Some(format!("the range {} is empty", range_text(v)));
        }
    }
    if (v.open.0 && v.min.is_none()) || (v.open.1 && v.max.is_none()) {
        return Some("an excluded bound needs the bound".to_owned());
    }
    if let (Some(lo), Some(hi)) = declared_bounds(v) {
        if lo > hi {
            return Some(format!(
                "the range {} holds no value inclusive bounds can declare",
                range_text(v)
            ));
        }
    }
    let clip_ok = v.causality == C::Input
        && v.ty == VarType::Real
        && v.min.is_some()
        && v.max.is_some()
        && v.open == (false, false);
    if v.saturates && !clip_ok {
        return Some("only a Real input with an inclusive range can saturate".to_owned());
    }
    if v.depends_on.is_some() && v.causality != C::Output {
        return Some("only an output declares the inputs it depends on".to_owned());
    }
    None
}

/// The inclusive bounds the model description declares (FMI 2.0 §2.2.7: value ≥ min, value
/// ≤ max), so that every value in them is accepted, the ends too, which a sweep over
/// [min, max] takes: an excluded bound is declared as the nearest value inside it, the next
/// integer for an Integer, and an excluded 0 of a Real as the smallest normal number (not a
/// subnormal, which some parsers report as an underflow).
pub fn declared_bounds(v: &Variable) -> (Option<f64>, Option<f64>) {
    let inside = |b: f64, up: bool| match (v.ty, b == 0.0, up) {
        (VarType::Integer, _, true) => b + 1.0,
        (VarType::Integer, _, false) => b - 1.0,
        (_, true, true) => f64::MIN_POSITIVE,
        (_, true, false) => -f64::MIN_POSITIVE,
        (_, false, true) => b.next_up(),
        (_, false, false) => b.next_down(),
    };
    let (open_min, open_max) = v.open;
    (
        v.min.map(|lo| if open_min { inside(lo, true) } else { lo }),
        v.max
            .map(|hi| if open_max { inside(hi, false) } else { hi }),
    )
}

/// The range a set accepts: `[lo, hi]` with `(`/`)` for an excluded bound and `inf` for a
/// missing one, each bound in six digits where those are the bound exactly, else in full (a
/// bound rounded to six digits could look like it holds a value the set refuses).
pub fn range_text(v: &Variable) -> String {
    scaled_range_text(v, 1.0, faithful)
}

/// A bound as [`readable`] writes it where that is the bound exactly, else every digit: a
/// refusal next to a bound must not show a rounded bound the value is inside of.
fn faithful(b: f64) -> String {
    let short = readable(b);
    if short.parse::<f64>() == Ok(b) {
        short
    } else {
        exact(b)
    }
}

/// [`range_text`] with each bound multiplied by `factor` (a display unit's), written by
/// `number`.
fn scaled_range_text(v: &Variable, factor: f64, number: fn(f64) -> String) -> String {
    let end =
        |b: Option<f64>, infinite: &str| b.map_or(infinite.to_owned(), |b| number(b * factor));
    format!(
        "{}{}, {}{}",
        if v.open.0 || v.min.is_none() {
            '('
        } else {
            '['
        },
        end(v.min, "-inf"),
        end(v.max, "inf"),
        if v.open.1 || v.max.is_none() {
            ')'
        } else {
            ']'
        },
    )
}

/// The range a set accepts for a refusal: [`range_text`], followed by the variable's unit
/// and, when it has a display unit, the range in that unit too, readably
/// (`[-0.3490658503988659, 0.3490658503988659] rad ([-20, 20] deg)`): a bound in rad says
/// little to someone who set an angle.
pub fn range_with_unit(v: &Variable) -> String {
    let range = range_text(v);
    let Some(unit) = v.unit else {
        return range;
    };
    let display = v.display_unit.and_then(|d| {
        units::display_units(unit)
            .iter()
            .find(|(name, _)| *name == d)
    });
    match display {
        Some((name, factor)) => {
            format!(
                "{range} {unit} ({} {name})",
                scaled_range_text(v, *factor, readable)
            )
        }
        None => format!("{range} {unit}"),
    }
}

/// Why a whole variable table breaks the standard (a bad row, or a repeated name or value
/// reference), or `None` when it is well formed.
pub fn table_violation(table: &[Variable]) -> Option<String> {
    if table.len() > usize::from(u16::MAX) {
        return Some(format!("{} variables, more than {}", table.len(), u16::MAX));
    }
    for (i, v) in table.iter().enumerate() {
        if let Some(why) = violation(v) {
            return Some(format!("variable {} (vr {}): {why}", v.name, v.vr));
        }
        if let Some(w) = table[..i].iter().find(|w| w.vr == v.vr || w.name == v.name) {
            return Some(format!(
                "variables {} (vr {}) and {} (vr {}) share a name or value reference",
                w.name, w.vr, v.name, v.vr
            ));
        }
        for &known in v.depends_on.unwrap_or_default() {
            if !table
                .iter()
                .any(|w| w.vr == known && w.causality == Causality::Input)
            {
                return Some(format!(
                    "output {} (vr {}) depends on vr {known}, which is no input",
                    v.name, v.vr
                ));
            }
        }
    }
    None
}

/// Whether the XML carries a start value: inputs, parameters and `initial` exact/approx.
pub fn has_start(v: &Variable) -> bool {
    matches!(
        effective_initial(v),
        None | Some(Initial::Exact | Initial::Approx)
    )
}

/// Whether `fmi2Set*` may change the variable in `state` (the footnotes of the §4.2.4 table):
/// before initialisation anything with a start value that is not constant; in initialisation
/// mode `initial = exact` and inputs; between steps only inputs and tunable parameters.
pub fn settable(v: &Variable, state: State) -> bool {
    if v.variability == Variability::Constant {
        return false;
    }
    let initial = effective_initial(v);
    match state {
        State::Instantiated => has_start(v),
        State::InitializationMode => matches!(initial, None | Some(Initial::Exact)),
        State::StepComplete => {
            v.causality == Causality::Input
                || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const fn var(causality: Causality, variability: Variability) -> Variable {
        Variable::real("x", 0, causality, variability, "")
    }

    /// The declared bounds are inclusive and inside what a set accepts: an excluded bound
    /// moves to the nearest value inside, which a set accepts, and 0 to the smallest normal.
    #[test]
    fn excluded_bounds_are_declared_as_the_nearest_value_inside() {
        let ranged = |ty, lo, hi, open| Variable {
            ty,
            min: Some(lo),
            max: Some(hi),
            open,
            ..var(Causality::Parameter, Variability::Fixed)
        };
        let gain = ranged(VarType::Real, 0.0, 2.0, (true, true));
        let (lo, hi) = declared_bounds(&gain);
        assert_eq!(
            (lo, hi),
            (Some(f64::MIN_POSITIVE), Some(2.0_f64.next_down()))
        );
        let closed = ranged(VarType::Real, -1.5, 86_000.0, (false, false));
        assert_eq!(declared_bounds(&closed), (Some(-1.5), Some(86_000.0)));
        let below = ranged(VarType::Real, -3.0, -1e-3, (true, true));
        assert_eq!(
            declared_bounds(&below),
            (Some((-3.0_f64).next_up()), Some((-1e-3_f64).next_down()))
        );
        let upper_zero = ranged(VarType::Real, -1.0, 0.0, (false, true));
        assert_eq!(declared_bounds(&upper_zero).1, Some(-f64::MIN_POSITIVE));
        let count = ranged(VarType::Integer, 0.0, 10.0, (true, true));
        assert_eq!(declared_bounds(&count), (Some(1.0), Some(9.0)));
        // Ranges with no value between their excluded bounds cannot be declared.
        for empty in [
            ranged(VarType::Integer, 0.0, 1.0, (true, true)),
            ranged(VarType::Real, 1.0, 1.0_f64.next_up(), (true, true)),
        ] {
            let why = violation(&empty).unwrap();
            assert!(why.contains("holds no value"), "{why}");
        }
        assert_eq!(
            violation(&ranged(VarType::Integer, 0.0, 2.0, (true, true))),
            None
        );
    }

    #[test]
    fn ranges_in_messages_carry_the_unit_and_the_display_unit() {
        let angle = Variable {
            unit: Some("rad"),
            display_unit: Some("deg"),
            min: Some(-20f64.to_radians()),
            max: Some(20f64.to_radians()),
            ..var(Causality::Input, Variability::Continuous)
        };
        assert_eq!(
            range_with_unit(&angle),
            "[-0.3490658503988659, 0.3490658503988659] rad ([-20, 20] deg)"
        );
        assert_eq!(
            range_text(&angle),
            "[-0.3490658503988659, 0.3490658503988659]"
        );
        let speed = Variable {
            unit: Some("m/s"),
            min: Some(0.0),
            open: (true, false),
            ..var(Causality::Parameter, Variability::Fixed)
        };
        assert_eq!(range_with_unit(&speed), "(0, inf) m/s");
        let ratio = Variable {
            min: Some(0.0),
            max: Some(1.0),
            ..var(Causality::Input, Variability::Continuous)
        };
        assert_eq!(range_with_unit(&ratio), "[0, 1]");
    }

    #[test]
    fn defaults_follow_the_standard() {
        let p = var(Causality::Parameter, Variability::Fixed);
        assert_eq!(effective_initial(&p), Some(Initial::Exact));
        let cp = var(Causality::CalculatedParameter, Variability::Fixed);
        assert_eq!(effective_initial(&cp), Some(Initial::Calculated));
        assert!(!has_start(&cp));
        let out = var(Causality::Output, Variability::Continuous);
        assert_eq!(effective_initial(&out), Some(Initial::Calculated));
        let input = var(Causality::Input, Variability::Continuous);
        assert!(has_start(&input));
    }

    #[test]
    fn fixed_parameter_is_settable_only_before_initialisation_ends() {
        let p = var(Causality::Parameter, Variability::Fixed);
        assert!(settable(&p, State::Instantiated));
        assert!(settable(&p, State::InitializationMode));
        assert!(!settable(&p, State::StepComplete));
        let t = var(Causality::Parameter, Variability::Tunable);
        assert!(settable(&t, State::StepComplete));
        let out = var(Causality::Output, Variability::Continuous);
        assert!(!settable(&out, State::Instantiated));
        let approx = Variable {
            initial: Some(Initial::Approx),
            ..var(Causality::Local, Variability::Continuous)
        };
        assert!(settable(&approx, State::Instantiated));
        assert!(!settable(&approx, State::InitializationMode));
    }

    #[test]
    fn repeated_value_reference_is_named() {
        let a = var(Causality::Output, Variability::Continuous);
        let b = Variable { name: "y", ..a };
        let why = table_violation(&[a, b]).unwrap();
        assert!(why.contains("x") && why.contains("y"), "{why}");
        let c = Variable { vr: 1, ..b };
        assert_eq!(table_violation(&[a, c]), None);
    }

    #[test]
    fn illegal_combinations_are_named() {
        assert!(violation(&var(Causality::Input, Variability::Fixed)).is_some());
        assert!(violation(&var(Causality::Output, Variability::Tunable)).is_some());
        let bad_initial = Variable {
            initial: Some(Initial::Exact),
            ..var(Causality::CalculatedParameter, Variability::Fixed)
        };
        assert!(violation(&bad_initial).is_some());
        assert!(violation(&var(Causality::Output, Variability::Continuous)).is_none());
    }

    /// Each attribute rule on its own: a Boolean with only one bound, an Integer with only a
    /// unit, an excluded bound that is missing.
    #[test]
    fn each_attribute_rule_holds_alone() {
        let input = var(Causality::Input, Variability::Discrete);
        for (v, why) in [
            (
                Variable {
                    ty: VarType::Boolean,
                    min: Some(0.0),
                    ..input
                },
                "a Boolean has no min/max",
            ),
            (
                Variable {
                    ty: VarType::Boolean,
                    max: Some(1.0),
                    ..input
                },
                "a Boolean has no min/max",
            ),
            (
                Variable {
                    ty: VarType::Integer,
                    unit: Some("m"),
                    ..input
                },
                "only a Real has a unit",
            ),
            (
                Variable {
                    min: Some(0.0),
                    open: (false, true),
                    ..input
                },
                "an excluded bound needs the bound",
            ),
            (
                Variable {
                    max: Some(0.0),
                    open: (true, false),
                    ..input
                },
                "an excluded bound needs the bound",
            ),
        ] {
            assert_eq!(violation(&v).as_deref(), Some(why), "{v:?}");
        }
        // Saturating needs both bounds, inclusive, on an input.
        let saturating = |max, open, causality| {
            let variability = match causality {
                Causality::Input => Variability::Continuous,
                _ => Variability::Fixed,
            };
            Variable {
                min: Some(0.0),
                max,
                open,
                saturates: true,
                ..var(causality, variability)
            }
        };
        let why = Some("only a Real input with an inclusive range can saturate");
        for v in [
            saturating(None, (false, false), Causality::Input),
            saturating(Some(1.0), (true, false), Causality::Input),
            saturating(Some(1.0), (false, false), Causality::Parameter),
        ] {
            assert_eq!(violation(&v).as_deref(), why, "{v:?}");
        }
        let ok = saturating(Some(1.0), (false, false), Causality::Input);
        assert_eq!(violation(&ok), None);
    }

    /// A range is empty when its bounds cross, or meet at a bound that is excluded; a single
    /// point with both bounds included is a valid (if fixed) range.
    #[test]
    fn empty_ranges_are_refused_and_a_single_point_is_not() {
        let input = var(Causality::Input, Variability::Continuous);
        let ranged = |lo, hi, open| Variable {
            min: Some(lo),
            max: Some(hi),
            open,
            ..input
        };
        assert_eq!(
            violation(&ranged(1.0, 0.0, (false, false))).as_deref(),
            Some("the range [1, 0] is empty")
        );
        assert_eq!(violation(&ranged(1.0, 1.0, (false, false))), None);
        for open in [(true, false), (false, true)] {
            let why = violation(&ranged(1.0, 1.0, open)).unwrap();
            assert!(why.ends_with("is empty"), "{why}");
        }
        assert_eq!(violation(&ranged(0.0, 1.0, (true, true))), None);
    }

    /// An output may depend on inputs only: a dependency on a parameter, or on another output,
    /// is refused even when an input exists beside it.
    #[test]
    fn an_output_depends_on_inputs_only() {
        let input = Variable {
            vr: 1,
            name: "u",
            ..var(Causality::Input, Variability::Continuous)
        };
        let parameter = Variable {
            vr: 2,
            name: "p",
            ..var(Causality::Parameter, Variability::Fixed)
        };
        let output = |on: &'static [crate::model::ValueRef]| Variable {
            vr: 3,
            name: "y",
            depends_on: Some(on),
            ..var(Causality::Output, Variability::Continuous)
        };
        assert_eq!(table_violation(&[input, parameter, output(&[1])]), None);
        let why = table_violation(&[input, parameter, output(&[2])]).unwrap();
        assert!(why.ends_with("depends on vr 2, which is no input"), "{why}");
        let why = table_violation(&[input, parameter, output(&[3])]).unwrap();
        assert!(why.ends_with("depends on vr 3, which is no input"), "{why}");
    }

    /// The slave indexes a table by u16: a longer one is refused before anything else.
    #[test]
    fn a_table_longer_than_u16_indexes_is_refused() {
        let long = vec![var(Causality::Local, Variability::Continuous); usize::from(u16::MAX) + 1];
        let why = table_violation(&long).unwrap();
        assert_eq!(why, "65536 variables, more than 65535");
    }
}
