//! Values of the FMI base types as `ghv` reads them from its command line (`--set`) and from
//! input CSV cells: plain text, no FMU involved.

use crate::model_description::VarType;

/// A value of one of the base types this master exchanges.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    /// Parses `text` as a value of base type `ty`, accepting what an input CSV cell may hold
    /// (see [`number`]): a finite Real; for Integer and Enumeration a whole number within
    /// `i32`, however written (`3`, `3.0`, `3e0`); for Boolean 0 or 1 or `true`/`false`. A
    /// String is the text exactly as given.
    pub fn parse(ty: VarType, text: &str) -> Option<Value> {
        if ty == VarType::String {
            return Some(Value::String(text.to_string()));
        }
        Value::of_number(ty, number(text.trim())?)
    }

    /// The value of base type `ty` that the number `x` stands for, if it is one: the rule of
    /// [`Self::parse`], for numbers already read (an input CSV's cells).
    pub fn of_number(ty: VarType, x: f64) -> Option<Value> {
        if !x.is_finite() {
            return None;
        }
        match ty {
            VarType::Real => Some(Value::Real(x)),
            VarType::Integer | VarType::Enumeration => {
                let whole =
                    x.fract() == 0.0 && (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&x);
                // Exact: a whole number within i32's range.
                whole.then_some(Value::Integer(x as i32))
            }
            VarType::Boolean => match x {
                0.0 => Some(Value::Boolean(false)),
                1.0 => Some(Value::Boolean(true)),
                _ => None,
            },
            VarType::String => None,
        }
    }
}

/// A number as `--set` and input CSV cells write it: decimal or exponent notation, or
/// `true`/`false` (any case, as FMPy and fmusim write Booleans) for 1 and 0.
pub fn number(text: &str) -> Option<f64> {
    if text.eq_ignore_ascii_case("true") {
        Some(1.0)
    } else if text.eq_ignore_ascii_case("false") {
        Some(0.0)
    } else {
        text.parse().ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_parse_by_type() {
        assert_eq!(Value::parse(VarType::Real, " 2.5"), Some(Value::Real(2.5)));
        assert_eq!(Value::parse(VarType::Real, "1e400"), None, "not finite");
        assert_eq!(Value::parse(VarType::Real, "nan"), None);
        assert_eq!(Value::parse(VarType::Integer, "3"), Some(Value::Integer(3)));
        assert_eq!(Value::parse(VarType::Integer, "3.5"), None);
        assert_eq!(
            Value::parse(VarType::Integer, "-3.0"),
            Some(Value::Integer(-3))
        );
        assert_eq!(
            Value::parse(VarType::Integer, "1e3"),
            Some(Value::Integer(1000))
        );
        assert_eq!(
            Value::parse(VarType::Integer, "-2147483648"),
            Some(Value::Integer(i32::MIN))
        );
        assert_eq!(Value::parse(VarType::Integer, "3e9"), None);
        assert_eq!(Value::parse(VarType::Integer, "2147483648"), None);
        assert_eq!(
            Value::parse(VarType::Boolean, "1"),
            Some(Value::Boolean(true))
        );
        assert_eq!(
            Value::parse(VarType::Boolean, "FALSE"),
            Some(Value::Boolean(false))
        );
        assert_eq!(Value::parse(VarType::Boolean, "yes"), None);
        assert_eq!(Value::parse(VarType::Boolean, "2"), None);
        assert_eq!(
            Value::parse(VarType::String, "  a, b  "),
            Some(Value::String("  a, b  ".into())),
            "a String is the text as given"
        );
    }
}
