//! The vocabulary both FMUs write their variable tables in: const builders for a row
//! ([`input`], [`output`], [`local`], [`parameter`], [`calculated_parameter`] refined by chained
//! [`Row`] methods), the [`variable_table!`](crate::variable_table) macro that numbers the rows
//! and declares their value-reference consts from one list; a model's tests check the result
//! with `crate::testing` (feature `testing`).

use crate::model::{Causality, Initial, ValueRef, VarType, Variability, Variable};

/// A variable-table row still without its value reference: only
/// [`variable_table!`](crate::variable_table) (through [`Row::at`]) turns it into a
/// [`Variable`], so the number is written once, next to the const that names it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row(Variable);

const fn row(
    name: &'static str,
    ty: VarType,
    causality: Causality,
    variability: Variability,
    description: &'static str,
) -> Row {
    // vr 0 is replaced by `at`; a `Row` is never a variable before that.
    Row(Variable {
        ty,
        ..Variable::real(name, 0, causality, variability, description)
    })
}

/// A continuous input (refine with [`Row::discrete`]).
pub const fn input(name: &'static str, ty: VarType, description: &'static str) -> Row {
    row(
        name,
        ty,
        Causality::Input,
        Variability::Continuous,
        description,
    )
}

/// A continuous output (refine with [`Row::discrete`]).
pub const fn output(name: &'static str, ty: VarType, description: &'static str) -> Row {
    row(
        name,
        ty,
        Causality::Output,
        Variability::Continuous,
        description,
    )
}

/// A continuous local variable (refine with [`Row::discrete`]): the model's own, readable
/// for inspection, never set, and not listed among the outputs a master connects.
pub const fn local(name: &'static str, ty: VarType, description: &'static str) -> Row {
    row(
        name,
        ty,
        Causality::Local,
        Variability::Continuous,
        description,
    )
}

/// A fixed parameter, set only before initialisation ends (refine with [`Row::tunable`]).
pub const fn parameter(name: &'static str, ty: VarType, description: &'static str) -> Row {
    row(
        name,
        ty,
        Causality::Parameter,
        Variability::Fixed,
        description,
    )
}

/// A fixed parameter the model computes at initialisation.
pub const fn calculated_parameter(
    name: &'static str,
    ty: VarType,
    description: &'static str,
) -> Row {
    row(
        name,
        ty,
        Causality::CalculatedParameter,
        Variability::Fixed,
        description,
    )
}

impl Row {
    /// SI unit, e.g. `"m/s"`.
    pub const fn unit(self, unit: &'static str) -> Row {
        Row(Variable {
            unit: Some(unit),
            ..self.0
        })
    }

    /// SI unit where there is one (`None`: dimensionless), for rows built from a table.
    pub const fn unit_if(self, unit: Option<&'static str>) -> Row {
        Row(Variable { unit, ..self.0 })
    }

    /// The unit a person reads the value in, e.g. `"deg/s"` for `"rad/s"`.
    pub const fn display_unit(self, display_unit: &'static str) -> Row {
        Row(Variable {
            display_unit: Some(display_unit),
            ..self.0
        })
    }

    /// An angle: computed in `rad`, shown in `deg`.
    pub const fn angle(self) -> Row {
        self.unit("rad").display_unit("deg")
    }

    /// Inclusive lower bound, checked on every set.
    pub const fn min(self, min: f64) -> Row {
        Row(Variable {
            min: Some(min),
            ..self.0
        })
    }

    /// Inclusive upper bound, checked on every set.
    pub const fn max(self, max: f64) -> Row {
        Row(Variable {
            max: Some(max),
            ..self.0
        })
    }

    /// Inclusive range `[min, max]`, checked on every set.
    pub const fn range(self, min: f64, max: f64) -> Row {
        self.min(min).max(max)
    }

    /// Values above `min` only (`min` itself refused at set; the XML declares the nearest
    /// value above it, FMI 2.0's bounds being inclusive).
    pub const fn above(self, min: f64) -> Row {
        let Row(v) = self.min(min);
        Row(Variable {
            open: (true, v.open.1),
            ..v
        })
    }

    /// Values below `max` only (`max` itself refused at set).
    pub const fn below(self, max: f64) -> Row {
        let Row(v) = self.max(max);
        Row(Variable {
            open: (v.open.0, true),
            ..v
        })
    }

    /// For an input with a [`Row::range`]: a finite value beyond it is clipped to the nearer
    /// bound with `fmi2Warning`, as an actuator saturates, instead of refused.
    pub const fn saturating(self) -> Row {
        Row(Variable {
            saturates: true,
            ..self.0
        })
    }

    /// A physically positive quantity: 0 and below are refused.
    pub const fn positive(self) -> Row {
        self.above(0.0)
    }

    /// For an output: the inputs (value references) it depends on directly, i.e. those that
    /// change it when set at a communication point without a step; `&[]` for none. Written as
    /// `dependencies` in `ModelStructure/Outputs`; a model's test checks it with
    /// `testing::check_dependencies`.
    pub const fn depends_on(self, inputs: &'static [ValueRef]) -> Row {
        Row(Variable {
            depends_on: Some(inputs),
            ..self.0
        })
    }

    /// An explicit `initial` attribute instead of the standard's default.
    pub const fn initial(self, initial: Initial) -> Row {
        Row(Variable {
            initial: Some(initial),
            ..self.0
        })
    }

    /// Settable between steps (a parameter).
    pub const fn tunable(self) -> Row {
        self.variability(Variability::Tunable)
    }

    /// Changes only at communication points (an input or output).
    pub const fn discrete(self) -> Row {
        self.variability(Variability::Discrete)
    }

    const fn variability(self, variability: Variability) -> Row {
        Row(Variable {
            variability,
            ..self.0
        })
    }

    /// The row as the variable with value reference `vr`.
    pub const fn at(self, vr: ValueRef) -> Variable {
        Variable { vr, ..self.0 }
    }
}

/// (row, column) of the entry of a row-major matrix with `columns` columns whose entries have
/// the consecutive value references `first` ..= `last`; `None` for a value reference outside.
pub fn matrix_index(
    vr: ValueRef,
    first: ValueRef,
    last: ValueRef,
    columns: usize,
) -> Option<(usize, usize)> {
    (first..=last).contains(&vr).then(|| {
        let offset = (vr - first) as usize;
        (offset / columns, offset % columns)
    })
}

/// Declares a model's value references and its variable table from one list: each row
/// `CONST = vr => builder;` becomes `pub const CONST: ValueRef = vr;` and the entry
/// `builder.at(CONST)` of the `pub static` table named in the header, in list order (the order
/// of `modelDescription.xml`).
///
/// ```
/// use fmi2_export::table::{input, output};
/// use fmi2_export::VarType::Real;
///
/// fmi2_export::variable_table! {
///     /// The variables of a lag.
///     pub static VARIABLES;
///     U = 0 => input("u", Real, "input u").range(-1.0, 1.0);
///     Y = 1 => output("y", Real, "output y").unit("m");
/// }
///
/// assert_eq!((VARIABLES[1].name, VARIABLES[1].vr), ("y", Y));
/// assert_eq!(fmi2_export::testing::check_table(VARIABLES), Ok(()));
/// ```
#[macro_export]
macro_rules! variable_table {
    (
        $(#[$table_attr:meta])*
        pub static $table:ident;
        $( $(#[$attr:meta])* $name:ident = $vr:literal => $row:expr; )*
    ) => {
        $( $(#[$attr])* pub const $name: $crate::ValueRef = $vr; )*
        $(#[$table_attr])*
        pub static $table: &[$crate::Variable] = &[ $( $crate::table::Row::at($row, $name) ),* ];
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VarType::{Boolean, Integer, Real};
    use crate::testing::{check_start_values, check_table};

    crate::variable_table! {
        /// A table using every builder.
        pub static TABLE;
        /// A documented row.
        SPEED = 3 => input("speed", Real, "speed").unit("m/s").min(0.0);
        ANGLE = 7 => output("angle", Real, "angle").angle().discrete();
        RATE = 8 => output("rate", Real, "rate").unit("rad/s").display_unit("deg/s");
        COUNT = 1 => parameter("count", Integer, "count").range(1.0, 9.0).initial(Initial::Exact);
        GAIN = 2 => parameter("gain", Real, "gain").tunable();
        FLAG = 20 => calculated_parameter("flag", Boolean, "flag");
    }

    #[test]
    fn macro_declares_each_vr_once_and_injects_it_in_list_order() {
        let declared = [SPEED, ANGLE, RATE, COUNT, GAIN, FLAG];
        let rows: Vec<ValueRef> = TABLE.iter().map(|v| v.vr).collect();
        assert_eq!(rows, declared);
        assert_eq!(declared, [3, 7, 8, 1, 2, 20]);
        let names: Vec<&str> = TABLE.iter().map(|v| v.name).collect();
        assert_eq!(names, ["speed", "angle", "rate", "count", "gain", "flag"]);
        assert_eq!(check_table(TABLE), Ok(()));
    }

    #[test]
    fn matrix_entries_are_numbered_row_major() {
        // A 2×3 matrix at value references 10 … 15.
        let at = |vr| matrix_index(vr, 10, 15, 3);
        assert_eq!(
            [at(10), at(12), at(13), at(15)],
            [(0, 0), (0, 2), (1, 0), (1, 2)].map(Some)
        );
        assert_eq!((at(9), at(16)), (None, None));
    }

    #[test]
    fn builders_set_causality_variability_and_nothing_else() {
        let cases = [
            (
                input as fn(_, _, _) -> Row,
                Causality::Input,
                Variability::Continuous,
            ),
            (output, Causality::Output, Variability::Continuous),
            (local, Causality::Local, Variability::Continuous),
            (parameter, Causality::Parameter, Variability::Fixed),
            (
                calculated_parameter,
                Causality::CalculatedParameter,
                Variability::Fixed,
            ),
        ];
        for (build, causality, variability) in cases {
            let v = build("x", Integer, "d").at(5);
            let expected = Variable {
                ty: Integer,
                causality,
                variability,
                ..Variable::real("x", 5, causality, variability, "d")
            };
            assert_eq!(v, expected);
        }
    }

    #[test]
    fn chained_methods_set_their_attribute() {
        let speed = TABLE[0];
        assert_eq!(
            (speed.unit, speed.min, speed.max),
            (Some("m/s"), Some(0.0), None)
        );
        let angle = TABLE[1];
        assert_eq!(
            (angle.unit, angle.display_unit, angle.variability),
            (Some("rad"), Some("deg"), Variability::Discrete)
        );
        assert_eq!(
            (TABLE[2].unit, TABLE[2].display_unit),
            (Some("rad/s"), Some("deg/s"))
        );
        let count = TABLE[3];
        assert_eq!(
            (count.min, count.max, count.initial),
            (Some(1.0), Some(9.0), Some(Initial::Exact))
        );
        assert_eq!(TABLE[4].variability, Variability::Tunable);
        assert_eq!(TABLE[5].initial, None);
    }

    mod repeated {
        use super::*;
        crate::variable_table! {
            pub static TABLE;
            A = 4 => output("a", Real, "a");
            B = 4 => output("b", Real, "b");
            C = 5 => output("a", Real, "c");
        }
    }

    #[test]
    fn repeated_value_reference_or_name_is_caught() {
        let why = check_table(repeated::TABLE).unwrap_err();
        assert!(
            why.contains("a (vr 4)") && why.contains("b (vr 4)"),
            "{why}"
        );
        let same_name = [repeated::TABLE[0], repeated::TABLE[2]];
        let why = check_table(&same_name).unwrap_err();
        assert!(
            why.contains("a (vr 4)") && why.contains("a (vr 5)"),
            "{why}"
        );
        assert_eq!(check_table(&repeated::TABLE[1..]), Ok(()));
    }

    #[test]
    fn start_value_rules_are_checked_per_row() {
        let exact_calculated = calculated_parameter("p", Real, "p")
            .initial(Initial::Exact)
            .at(1);
        assert!(check_table(&[exact_calculated]).is_err());
        let exact_input = input("u", Real, "u").initial(Initial::Exact).at(1);
        assert!(check_table(&[exact_input]).is_err());
        let continuous_flag = output("f", Boolean, "f").at(1);
        assert!(check_table(&[continuous_flag]).is_err());
        assert!(check_table(&[output("f", Boolean, "f").discrete().at(1)]).is_ok());
    }

    /// A one-parameter model whose start value is whatever `START` holds.
    mod start {
        use super::*;
        use crate::model::{Guid, Model, ModelError, ModelInfo, StepOutcome, Value};
        use serde::{Deserialize, Serialize};

        crate::variable_table! {
            pub static TABLE;
            K = 0 => parameter("k", Real, "k").range(0.0, 1.0);
        }

        #[derive(Clone, Serialize, Deserialize)]
        pub struct Ranged<const START_PERCENT: i32>(f64);

        impl<const START_PERCENT: i32> Model for Ranged<START_PERCENT> {
            fn info() -> &'static ModelInfo {
                static INFO: ModelInfo = ModelInfo {
                    model_name: "ranged",
                    model_identifier: "ranged",
                    guid: Guid::derived(),
                    description: "",
                    variables: TABLE,
                    default_experiment: None,
                };
                &INFO
            }
            fn instantiate() -> Result<Self, ModelError> {
                Ok(Ranged(f64::from(START_PERCENT) / 100.0))
            }
            fn compute_initial_values(&mut self) -> Result<(), ModelError> {
                Ok(())
            }
            fn get(&self, _: ValueRef) -> Result<Value, ModelError> {
                Ok(Value::Real(self.0))
            }
            fn set(&mut self, _: ValueRef, value: Value) -> Result<(), ModelError> {
                match value {
                    Value::Real(x) => {
                        self.0 = x;
                        Ok(())
                    }
                    _ => Err(ModelError::new("not a Real")),
                }
            }
            fn do_step(&mut self, _: f64, _: f64) -> Result<StepOutcome, ModelError> {
                Ok(StepOutcome::Ok)
            }
        }
    }

    #[test]
    fn start_value_outside_its_range_is_caught() {
        assert_eq!(check_start_values::<start::Ranged<50>>(), Ok(()));
        let why = check_start_values::<start::Ranged<150>>().unwrap_err();
        assert!(
            why.contains("of k") && why.contains("outside [0, 1]"),
            "{why}"
        );
    }
}
