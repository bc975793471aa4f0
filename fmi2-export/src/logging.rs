//! Log categories (`LogCategories` in the XML), the filter `fmi2SetDebugLogging` controls, and the
//! message text handed to the master's logger.

use crate::machine::Status;

/// The log categories this crate declares in every `modelDescription.xml`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// Calls that returned `fmi2Error` or `fmi2Fatal`.
    Error,
    /// Calls that returned `fmi2Warning` or `fmi2Discard`.
    Warning,
    /// Everything else (informational messages of successful calls).
    All,
}

impl Category {
    pub const ALL: [Category; 3] = [Category::Error, Category::Warning, Category::All];

    pub const fn name(self) -> &'static str {
        match self {
            Category::Error => "logStatusError",
            Category::Warning => "logStatusWarning",
            Category::All => "logAll",
        }
    }

    /// The name as the C string handed to the logger.
    pub const fn c_name(self) -> &'static std::ffi::CStr {
        match self {
            Category::Error => c"logStatusError",
            Category::Warning => c"logStatusWarning",
            Category::All => c"logAll",
        }
    }

    pub const fn description(self) -> &'static str {
        match self {
            Category::Error => "Calls that return fmi2Error or fmi2Fatal, with the reason",
            Category::Warning => "Calls that return fmi2Warning or fmi2Discard, with the reason",
            Category::All => "All messages; enabling it enables every category",
        }
    }

    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The category of a message explaining a call's `status`.
    pub fn of(status: Status) -> Category {
        match status {
            Status::Error | Status::Fatal => Category::Error,
            Status::Warning | Status::Discard => Category::Warning,
            Status::Ok => Category::All,
        }
    }

    const fn index(self) -> usize {
        self as usize
    }
}

/// Which categories reach the logger.
///
/// At instantiation errors are always on (a master should learn why a call failed even without
/// debug logging) and the others follow `loggingOn`. `fmi2SetDebugLogging(on, 0, _)` sets every
/// category to `on`; with categories listed and `on = true` exactly those are on (`logAll` means
/// all); with `on = false` the listed ones are switched off and the rest kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Filter {
    enabled: [bool; 3],
}

impl Filter {
    pub fn at_instantiation(logging_on: bool) -> Filter {
        let mut enabled = [logging_on; 3];
        enabled[Category::Error.index()] = true;
        Filter { enabled }
    }

    pub fn enabled(&self, c: Category) -> bool {
        self.enabled[c.index()]
    }

    /// Applies `fmi2SetDebugLogging`; an unknown category name is returned and nothing changes.
    pub fn apply<'a>(&mut self, on: bool, categories: &[&'a str]) -> Result<(), &'a str> {
        let parsed = categories
            .iter()
            .map(|&name| Category::from_name(name).ok_or(name))
            .collect::<Result<Vec<_>, _>>()?;
        if parsed.is_empty() || parsed.contains(&Category::All) {
            self.enabled = [on; 3];
            return Ok(());
        }
        if on {
            self.enabled = [false; 3];
        }
        for c in parsed {
            self.enabled[c.index()] = on;
        }
        Ok(())
    }
}

/// The text given to the logger as its `message`: the function's C name, then the reason.
/// `%` becomes "percent" because a C master may pass `message` to printf as a format, and NUL
/// bytes are dropped because the text must be a C string.
pub fn message(function: &str, reason: &str) -> String {
    format!("{function}: {reason}")
        .replace('%', " percent")
        .replace('\0', "")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_are_on_even_without_logging() {
        let f = Filter::at_instantiation(false);
        assert!(f.enabled(Category::Error));
        assert!(!f.enabled(Category::Warning));
        assert!(!f.enabled(Category::All));
    }

    #[test]
    fn listed_categories_are_exactly_the_enabled_ones() {
        let mut f = Filter::at_instantiation(true);
        f.apply(true, &["logStatusWarning"]).unwrap();
        assert!(f.enabled(Category::Warning));
        assert!(!f.enabled(Category::Error));
        f.apply(false, &[]).unwrap();
        assert!(!f.enabled(Category::Warning));
        f.apply(true, &["logAll"]).unwrap();
        assert!(Category::ALL.iter().all(|&c| f.enabled(c)));
        f.apply(false, &["logStatusError"]).unwrap();
        assert!(!f.enabled(Category::Error));
        assert!(f.enabled(Category::Warning));
    }

    #[test]
    fn unknown_category_changes_nothing() {
        let mut f = Filter::at_instantiation(true);
        let before = f;
        assert_eq!(f.apply(false, &["logAll", "logBogus"]), Err("logBogus"));
        assert_eq!(f, before);
    }

    #[test]
    fn c_names_match_names() {
        for c in Category::ALL {
            assert_eq!(c.c_name().to_str().unwrap(), c.name());
        }
    }

    #[test]
    fn message_has_no_percent_sign() {
        let m = message("fmi2DoStep", "error of 5% \0x");
        assert!(!m.contains('%'));
        assert!(!m.contains('\0'));
        assert!(m.starts_with("fmi2DoStep: "));
    }
}
