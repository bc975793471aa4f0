//! Other tools' text (FMU messages, model descriptions, SSDs, paths) made safe to print: a
//! terminal obeys an escape sequence in it (clear the screen, rewrite a line), and a line
//! break or tab inside a value breaks a report's rows and columns.

use std::borrow::Cow;

/// `text` with its control characters written as escapes (`\u{1b}`, `\r`, `\n`), but those
/// in `kept` (a tab, a line end where the text is lines).
pub fn printable<'a>(text: &'a str, kept: &[char]) -> Cow<'a, str> {
    let escaped = |c: char| c.is_control() && !kept.contains(&c);
    if !text.chars().any(escaped) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if escaped(c) {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_shown_escaped_but_those_kept() {
        let text = "a\tb\u{1b}[2J\r\u{9b}c\nd";
        assert_eq!(
            printable(text, &['\t', '\n']),
            "a\tb\\u{1b}[2J\\r\\u{9b}c\nd"
        );
        assert_eq!(printable(text, &['\t']), "a\tb\\u{1b}[2J\\r\\u{9b}c\\nd");
        assert_eq!(printable(text, &[]), "a\\tb\\u{1b}[2J\\r\\u{9b}c\\nd");
        assert!(matches!(
            printable("plain °, é\n", &['\n']),
            Cow::Borrowed(_)
        ));
    }
}
