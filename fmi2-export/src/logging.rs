//! Log categories (`LogCategories` in the XML), the filter `fmi2SetDebugLogging` controls, and the
//! message text handed to the master's logger.

use crate::machine::Status;

/// The log categories this crate declares in every `modelDescription.xml`: the standardized
/// names of FMI 2.0 §2.2.4 for the statuses it returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// Calls that returned `fmi2Warning`.
    Warning,
    /// Calls that returned `fmi2Discard`.
    Discard,
    /// Calls that returned `fmi2Error`: always logged.
    Error,
    /// Calls that returned `fmi2Fatal`: always logged.
    Fatal,
    /// Everything; enabling it enables every category.
    All,
}

impl Category {
    pub const ALL: [Category; 5] = [
        Category::Warning,
        Category::Discard,
        Category::Error,
        Category::Fatal,
        Category::All,
    ];

    pub const fn name(self) -> &'static str {
        match self {
            Category::Warning => "logStatusWarning",
            Category::Discard => "logStatusDiscard",
            Category::Error => "logStatusError",
            Category::Fatal => "logStatusFatal",
            Category::All => "logAll",
        }
    }

    /// The name as the C string handed to the logger.
    pub const fn c_name(self) -> &'static std::ffi::CStr {
        match self {
            Category::Warning => c"logStatusWarning",
            Category::Discard => c"logStatusDiscard",
            Category::Error => c"logStatusError",
            Category::Fatal => c"logStatusFatal",
            Category::All => c"logAll",
        }
    }

    pub const fn description(self) -> &'static str {
        match self {
            Category::Warning => {
                "Calls that return fmi2Warning, with the reason; on from instantiation"
            }
            Category::Discard => "Calls that return fmi2Discard, with the reason",
            Category::Error => "Calls that return fmi2Error, with the reason; always logged",
            Category::Fatal => {
                "Calls that return fmi2Fatal (an internal fault), with the reason; always logged"
            }
            Category::All => "All messages; enabling it enables every category",
        }
    }

    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The category of a message explaining a call's `status`.
    pub fn of(status: Status) -> Category {
        match status {
            Status::Warning => Category::Warning,
            Status::Discard => Category::Discard,
            Status::Error => Category::Error,
            Status::Fatal => Category::Fatal,
            Status::Ok => Category::All,
        }
    }

    /// Whether no `loggingOn` or `fmi2SetDebugLogging` can silence it: a master must always
    /// learn why a call failed.
    pub const fn always_on(self) -> bool {
        matches!(self, Category::Error | Category::Fatal)
    }

    const fn index(self) -> usize {
        self as usize
    }
}

/// Which categories reach the logger.
///
/// Errors and fatal errors always do. Warnings do from instantiation whatever `loggingOn`
/// says: FMI 2.0 §2.1.3 has the logger called for every `fmi2Warning` (and for `fmi2Discard`
/// only in debug mode), and a master that gets a warning without a message cannot tell the
/// user why; only an explicit `fmi2SetDebugLogging(false, ...)` switches them off. The others
/// follow `loggingOn` (the FMI layer writes a discarded `fmi2Set*` past the filter: nothing
/// repeats its reason); `fmi2SetDebugLogging(on, 0, _)` sets every category to `on`; with
/// categories listed and `on = true` exactly those are on (`logAll` means all), warnings kept
/// as they were unless listed; with `on = false` the listed ones are switched off and the rest
/// kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Filter {
    enabled: [bool; 5],
}

impl Filter {
    pub fn at_instantiation(logging_on: bool) -> Filter {
        let mut enabled = [logging_on; 5];
        enabled[Category::Warning.index()] = true;
        Filter { enabled }
    }

    pub fn enabled(&self, c: Category) -> bool {
        c.always_on() || self.enabled[c.index()]
    }

    /// Applies `fmi2SetDebugLogging` for the categories it knows and returns the names it does
    /// not know (a category another tool's master asks for, e.g. `logEvents`).
    pub fn apply<'a>(&mut self, on: bool, categories: &[&'a str]) -> Vec<&'a str> {
        let (known, unknown): (Vec<_>, Vec<_>) = categories
            .iter()
            .map(|&name| Category::from_name(name).ok_or(name))
            .partition(Result::is_ok);
        let known: Vec<Category> = known.into_iter().flatten().collect();
        if categories.is_empty() || known.contains(&Category::All) {
            self.enabled = [on; 5];
        } else {
            if on {
                // Asking for some categories silences the other debug ones, but not warnings:
                // a master asking for more logging must not lose what it had.
                let warnings = self.enabled[Category::Warning.index()];
                self.enabled = [false; 5];
                self.enabled[Category::Warning.index()] = warnings;
            }
            for c in known {
                self.enabled[c.index()] = on;
            }
        }
        unknown.into_iter().filter_map(Result::err).collect()
    }
}

/// A number for a log line exactly as given (the shortest text that reads back to the same
/// double), in exponent notation only far from 1: `{}` writes 1e300 with 301 digits and the
/// smallest subnormal with 324 (`1` → `1`, `0.9999999999999999` stays, `1e300`, `5e-324`).
pub fn exact(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A number for a log line: six significant digits at most, trailing zeros dropped, exponent
/// notation only far from 1 (`-3.0000000000000004` → `-3`, `1e0` → `1`, `1.2e-7` stays).
pub fn readable(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() || a == 0.0 {
        return format!("{x}");
    }
    if (1e-4..1e6).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        let text = format!("{x:.decimals$}");
        let text = if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.')
        } else {
            &text
        };
        return text.to_owned();
    }
    let text = format!("{x:.5e}");
    let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
    let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
    format!("{mantissa}e{exponent}")
}

/// The text given to the logger as its `message`: the function's C name, then the reason.
/// `%` becomes "percent" because a C master may pass `message` to printf as a format, `#`
/// is written `##` because FMI 2.0 §2.1.5 reserves it for variable references (`#r12#`),
/// and NUL bytes are dropped because the text must be a C string.
pub fn message(function: &str, reason: &str) -> String {
    format!("{function}: {reason}")
        .replace('%', " percent")
        .replace('#', "##")
        .replace('\0', "")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_numbers_are_short_far_from_one_and_read_back() {
        for (x, text) in [
            (1.0, "1"),
            (0.9999999999999999, "0.9999999999999999"),
            (-0.01, "-0.01"),
            (1e300, "1e300"),
            (-1.5e-300, "-1.5e-300"),
            (5e-324, "5e-324"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(exact(x), text);
            if x.is_finite() {
                assert_eq!(text.parse::<f64>().unwrap(), x);
            }
        }
    }

    #[test]
    fn errors_and_warnings_are_on_even_without_logging() {
        let f = Filter::at_instantiation(false);
        assert!(f.enabled(Category::Error) && f.enabled(Category::Fatal));
        assert!(f.enabled(Category::Warning));
        assert!(!f.enabled(Category::Discard));
        assert!(!f.enabled(Category::All));
        let mut f = f;
        for asked in [&["logStatusDiscard"][..], &["logEvents"]] {
            f.apply(true, asked);
            assert!(
                f.enabled(Category::Warning),
                "asking for {asked:?} keeps warnings"
            );
        }
        assert!(
            !f.enabled(Category::Discard),
            "only what the last call listed"
        );
        f.apply(true, &["logStatusDiscard"]);
        assert!(f.enabled(Category::Discard));
        assert!(f.apply(false, &["logStatusWarning"]).is_empty());
        assert!(
            !f.enabled(Category::Warning),
            "a master may still silence warnings"
        );
        assert!(f.enabled(Category::Error));
    }

    #[test]
    fn listed_categories_are_exactly_the_enabled_ones_but_errors_stay_on() {
        let mut f = Filter::at_instantiation(true);
        assert!(f.apply(true, &["logStatusWarning"]).is_empty());
        assert!(f.enabled(Category::Warning));
        assert!(!f.enabled(Category::Discard));
        assert!(f.enabled(Category::Error), "errors are always on");
        assert!(f.apply(false, &[]).is_empty());
        assert!(!f.enabled(Category::Warning));
        assert!(f.enabled(Category::Fatal), "fatal errors are always on");
        assert!(f.apply(true, &["logAll"]).is_empty());
        assert!(Category::ALL.iter().all(|&c| f.enabled(c)));
        assert!(f
            .apply(false, &["logStatusError", "logStatusDiscard"])
            .is_empty());
        assert!(f.enabled(Category::Error));
        assert!(!f.enabled(Category::Discard));
        assert!(f.enabled(Category::Warning));
    }

    #[test]
    fn unknown_categories_are_returned_and_the_known_ones_applied() {
        let mut f = Filter::at_instantiation(false);
        let unknown = f.apply(true, &["logEvents", "logStatusDiscard", "logStatusPending"]);
        assert_eq!(unknown, ["logEvents", "logStatusPending"]);
        assert!(f.enabled(Category::Discard));
        assert!(
            f.enabled(Category::Warning),
            "on from instantiation, and not listed off"
        );
        assert!(!f.enabled(Category::All));
    }

    #[test]
    fn c_names_match_names() {
        for c in Category::ALL {
            assert_eq!(c.c_name().to_str().unwrap(), c.name());
            assert_eq!(Category::from_name(c.name()), Some(c));
        }
    }

    #[test]
    fn message_has_no_percent_sign_nul_or_lone_hash() {
        let m = message("fmi2DoStep", "error of 5% \0x in #r1# of category #2");
        assert_eq!(
            m,
            "fmi2DoStep: error of 5 percent x in ##r1## of category ##2"
        );
    }

    #[test]
    fn numbers_read_as_a_person_writes_them() {
        for (x, text) in [
            (-3.0000000000000004, "-3"),
            (1e0, "1"),
            (5.0, "5"),
            (0.3490658503988659, "0.349066"),
            (-20.000000000000004, "-20"),
            (30_000.0, "30000"),
            (3026.123456, "3026.12"),
            (1.25e-7, "1.25e-7"),
            (6.02214076e23, "6.02214e23"),
            (0.0, "0"),
        ] {
            assert_eq!(readable(x), text, "{x}");
        }
    }
}
