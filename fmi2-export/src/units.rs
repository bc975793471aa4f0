//! Units for `UnitDefinitions`: a unit string such as `"m/s^2"` or `"kg*m^2"` reduced to the
//! exponents of the SI base units (and `rad`) that FMI 2.0's `BaseUnit` element carries.

use std::f64::consts::PI;

/// The `BaseUnit` attribute names, in the order of [`Base::exponents`].
pub const BASE_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// A unit as `factor · kg^e0 · m^e1 · … · rad^e7` (FMI 2.0 §2.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Base {
    pub exponents: [i32; 8],
    pub factor: f64,
}

impl Base {
    const fn of(exponents: [i32; 8], factor: f64) -> Base {
        Base { exponents, factor }
    }

    fn times(self, other: Base, power: i32) -> Base {
        let mut exponents = self.exponents;
        for (e, o) in exponents.iter_mut().zip(other.exponents) {
            *e += o * power;
        }
        Base::of(exponents, self.factor * other.factor.powi(power))
    }
}

/// The symbols a unit string may use. `Mach` is a ratio of speeds, dimensionless here.
fn symbol(s: &str) -> Option<Base> {
    let unit = |i: usize| {
        let mut e = [0; 8];
        e[i] = 1;
        Base::of(e, 1.0)
    };
    Some(match s {
        "1" | "Mach" => Base::of([0; 8], 1.0),
        "kg" => unit(0),
        "g" => Base::of(unit(0).exponents, 1e-3),
        "m" => unit(1),
        "s" => unit(2),
        "A" => unit(3),
        "K" => unit(4),
        "mol" => unit(5),
        "cd" => unit(6),
        "rad" => unit(7),
        "deg" => Base::of(unit(7).exponents, PI / 180.0),
        "Hz" => Base::of([0, 0, -1, 0, 0, 0, 0, 0], 1.0),
        "N" => Base::of([1, 1, -2, 0, 0, 0, 0, 0], 1.0),
        "Pa" => Base::of([1, -1, -2, 0, 0, 0, 0, 0], 1.0),
        "J" => Base::of([1, 2, -2, 0, 0, 0, 0, 0], 1.0),
        "W" => Base::of([1, 2, -3, 0, 0, 0, 0, 0], 1.0),
        _ => return None,
    })
}

/// Parses `a*b^2/c/d` (factors joined by `*`, `.` or spaces; each `/` divides by the factor
/// group after it).
pub fn parse(unit: &str) -> Result<Base, String> {
    let mut total = Base::of([0; 8], 1.0);
    for (i, group) in unit.split('/').enumerate() {
        let sign = if i == 0 { 1 } else { -1 };
        let factors: Vec<&str> = group
            .split(['*', '.', ' '])
            .filter(|f| !f.is_empty())
            .collect();
        if factors.is_empty() {
            return Err(format!("unit {unit:?} has an empty factor"));
        }
        for factor in factors {
            let (name, power) = match factor.split_once('^') {
                Some((n, p)) => (
                    n,
                    p.parse::<i32>()
                        .map_err(|_| format!("unit {unit:?}: bad exponent in {factor:?}"))?,
                ),
                None => (factor, 1),
            };
            let base =
                symbol(name).ok_or_else(|| format!("unit {unit:?}: unknown symbol {name:?}"))?;
            total = total.times(base, sign * power);
        }
    }
    Ok(total)
}

/// The display units declared for a unit: `(name, factor)` with display value = factor · value.
pub fn display_units(unit: &str) -> &'static [(&'static str, f64)] {
    const DEG: f64 = 180.0 / PI;
    match unit {
        "rad" => &[("deg", DEG)],
        "rad/s" => &[("deg/s", DEG)],
        _ => &[],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_units_reduce_to_base_exponents() {
        assert_eq!(parse("m/s^2").unwrap().exponents, [0, 1, -2, 0, 0, 0, 0, 0]);
        assert_eq!(parse("kg m^2").unwrap().exponents, [1, 2, 0, 0, 0, 0, 0, 0]);
        assert_eq!(parse("N*m").unwrap().exponents, [1, 2, -2, 0, 0, 0, 0, 0]);
        assert_eq!(
            parse("1/rad^2").unwrap().exponents,
            [0, 0, 0, 0, 0, 0, 0, -2]
        );
        assert_eq!(parse("rad/s").unwrap().exponents, [0, 0, -1, 0, 0, 0, 0, 1]);
        let deg = parse("deg").unwrap();
        assert!((deg.factor - PI / 180.0).abs() < 1e-18);
    }

    #[test]
    fn bad_units_are_errors() {
        assert!(parse("furlong").is_err());
        assert!(parse("m/").is_err());
        assert!(parse("m^x").is_err());
    }
}
