//! Text that every writer puts out: the characters XML allows ([`xml_safe`], for every SVG)
//! and the columns a text takes on a terminal ([`display_width`], East Asian Width: a CJK
//! character or an emoji takes two).

use unicode_width::UnicodeWidthStr;

/// Whether XML 1.0 allows `c` in a document: tab, newline, carriage return, and
/// U+0020–U+D7FF, U+E000–U+FFFD, U+10000 and above (not U+FFFE, U+FFFF, nor the other
/// control characters).
fn xml_allows(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}' | '\u{10000}'..)
}

/// `s` with every character XML does not allow replaced by U+FFFD, so that any name or
/// description (TOML allows U+FFFE and U+FFFF) makes a well-formed document.
pub fn xml_safe(s: &str) -> String {
    s.chars()
        .map(|c| if xml_allows(c) { c } else { '\u{FFFD}' })
        .collect()
}

/// The columns `s` takes on a terminal.
pub fn display_width(s: &str) -> usize {
    s.width()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_what_xml_allows_is_kept() {
        assert_eq!(
            xml_safe("a\u{FFFE}b\u{FFFF}c\u{1}"),
            "a\u{FFFD}b\u{FFFD}c\u{FFFD}"
        );
        assert_eq!(xml_safe("ok é 培 🧫\t"), "ok é 培 🧫\t");
    }

    #[test]
    fn wide_characters_take_two_columns() {
        assert_eq!(display_width("培养基"), 6);
        assert_eq!(display_width("🧫"), 2);
        assert_eq!(display_width("r̄ μ"), 3);
    }
}
