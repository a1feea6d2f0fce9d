//! What the terminal the explorer starts on can do, from the environment, before anything
//! is written to it: whether it can address the cursor at all (`TERM=dumb`, or a terminfo
//! entry without `cup`: [`refusal`]), and whether its locale's characters are UTF-8
//! ([`utf8_locale`]; else the explorer draws ASCII). The colours are
//! [`ColorMode::detect`](super::ColorMode::detect)'s.

use std::path::{Path, PathBuf};

/// Why the explorer cannot run on a terminal of type `term` (the value of `TERM`): `dumb`,
/// or a type whose terminfo entry has no cursor addressing (`cup`); `None` when it can, or
/// when no entry says (an unknown type is taken to be the ANSI terminal nearly every one
/// is). `entry` finds a type's compiled terminfo entry ([`terminfo_entry`]).
pub fn refusal(term: &str, entry: impl Fn(&str) -> Option<Vec<u8>>) -> Option<String> {
    if term == "dumb" {
        return Some("TERM=dumb cannot move the cursor".to_string());
    }
    let bytes = entry(term)?;
    match has_cursor_address(&bytes) {
        Some(false) => Some(format!(
            "TERM={term} cannot move the cursor (its terminfo entry has no cup)"
        )),
        _ => None,
    }
}

/// The `cup` (cursor address) string of a compiled terminfo entry: whether it has one,
/// `None` when the bytes are not such an entry. The format is term(5)'s: a header of six
/// little-endian 16-bit numbers (magic 0o432, or 0o1036 with 32-bit numbers; the sizes of
/// the names, the booleans, the numbers, the strings' offsets and their table), the
/// names, the booleans, a byte to an even offset, the numbers, then the offsets of the
/// strings, `cup` the eleventh (-1 or -2: absent).
pub fn has_cursor_address(bytes: &[u8]) -> Option<bool> {
    /// `cup`'s place among the strings (term(5), `cursor_address`).
    const CUP: usize = 10;
    let word = |i: usize| -> Option<i16> {
        Some(i16::from_le_bytes([
            *bytes.get(2 * i)?,
            *bytes.get(2 * i + 1)?,
        ]))
    };
    let number_size = match word(0)? {
        0o432 => 2,
        0o1036 => 4,
        _ => return None,
    };
    let size = |i: usize| usize::try_from(word(i)?).ok();
    let (names, bools, numbers, strings) = (size(1)?, size(2)?, size(3)?, size(4)?);
    if CUP >= strings {
        return Some(false);
    }
    let mut at = 12 + names + bools;
    at += at % 2;
    at += numbers * number_size + 2 * CUP;
    let offset = i16::from_le_bytes([*bytes.get(at)?, *bytes.get(at + 1)?]);
    Some(offset >= 0)
}

/// The compiled terminfo entry of `term`, where ncurses looks for it: `$TERMINFO`,
/// `~/.terminfo`, `$TERMINFO_DIRS` (an empty part: the system's places), `/etc/terminfo`,
/// `/lib/terminfo`, `/usr/share/terminfo`, `/usr/lib/terminfo`; each in a folder named by
/// the first letter or by its code in hex (macOS).
pub fn terminfo_entry(term: &str) -> Option<Vec<u8>> {
    let first = term.chars().next()?;
    if term.contains('/') || term.starts_with('.') {
        return None;
    }
    let env = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    let system = [
        "/etc/terminfo",
        "/lib/terminfo",
        "/usr/share/terminfo",
        "/usr/lib/terminfo",
    ];
    let mut dirs: Vec<PathBuf> = Vec::new();
    dirs.extend(env("TERMINFO").map(PathBuf::from));
    dirs.extend(env("HOME").map(|h| Path::new(&h).join(".terminfo")));
    if let Some(list) = env("TERMINFO_DIRS") {
        for part in std::env::split_paths(&list) {
            if part.as_os_str().is_empty() {
                dirs.extend(system.iter().map(PathBuf::from));
            } else {
                dirs.push(part);
            }
        }
    }
    dirs.extend(system.iter().map(PathBuf::from));
    dirs.iter().find_map(|d| {
        [first.to_string(), format!("{:x}", u32::from(first))]
            .iter()
            .find_map(|sub| std::fs::read(d.join(sub).join(term)).ok())
    })
}

/// True when the locale's characters are UTF-8: the first set of `LC_ALL`, `LC_CTYPE` and
/// `LANG` (as the C library reads them) names a UTF-8 code set (`C.UTF-8`,
/// `en_GB.utf8`). `C`, `POSIX`, a locale without a code set (`en_US`, ISO 8859-1) or none
/// set at all (POSIX's `C`) are not: the explorer then draws ASCII.
pub fn utf8_locale(lc_all: Option<&str>, lc_ctype: Option<&str>, lang: Option<&str>) -> bool {
    let Some(locale) = [lc_all, lc_ctype, lang]
        .into_iter()
        .flatten()
        .find(|v| !v.is_empty())
    else {
        return false;
    };
    let codeset = locale
        .split_once('.')
        .map_or("", |(_, rest)| rest.split('@').next().unwrap_or(""));
    let codeset = codeset.to_ascii_lowercase().replace('-', "");
    codeset == "utf8"
}

/// [`utf8_locale`] of this process's environment.
pub(crate) fn utf8_environment() -> bool {
    let var = |k: &str| std::env::var(k).ok();
    utf8_locale(
        var("LC_ALL").as_deref(),
        var("LC_CTYPE").as_deref(),
        var("LANG").as_deref(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A compiled terminfo entry with the names `names`, no booleans, one number, and
    /// `cup` as its eleventh string when `cup` (else fewer strings, or `cup` absent).
    fn entry(names: &str, strings: usize, cup: bool, wide: bool) -> Vec<u8> {
        let magic: i16 = if wide { 0o1036 } else { 0o432 };
        let mut b = Vec::new();
        let table = b"\x1b[%i%p1%d;%p2%dH\0";
        for w in [
            magic,
            names.len() as i16 + 1,
            1,
            1,
            strings as i16,
            table.len() as i16,
        ] {
            b.extend_from_slice(&w.to_le_bytes());
        }
        b.extend_from_slice(names.as_bytes());
        b.push(0);
        b.push(1); // one boolean
        if b.len() % 2 == 1 {
            b.push(0);
        }
        if wide {
            b.extend_from_slice(&80i32.to_le_bytes());
        } else {
            b.extend_from_slice(&80i16.to_le_bytes());
        }
        for i in 0..strings {
            let off: i16 = if i == 10 && cup { 0 } else { -1 };
            b.extend_from_slice(&off.to_le_bytes());
        }
        b.extend_from_slice(table);
        b
    }

    #[test]
    fn cursor_addressing_is_read_from_the_terminfo_entry() {
        for wide in [false, true] {
            // Names of odd and even length: the pad byte before the numbers.
            for names in ["vt100|dec vt100", "xterm|xterm"] {
                assert_eq!(
                    has_cursor_address(&entry(names, 20, true, wide)),
                    Some(true)
                );
                assert_eq!(
                    has_cursor_address(&entry(names, 20, false, wide)),
                    Some(false)
                );
                assert_eq!(
                    has_cursor_address(&entry(names, 5, false, wide)),
                    Some(false)
                );
            }
        }
        assert_eq!(has_cursor_address(b"not terminfo"), None);
        assert_eq!(has_cursor_address(&entry("x", 20, true, false)[..20]), None);
    }

    #[test]
    fn dumb_and_terminals_without_cup_are_refused() {
        let none = |_: &str| None;
        assert!(refusal("dumb", none).unwrap().contains("TERM=dumb"));
        assert_eq!(refusal("xterm-256color", none), None);
        let glass = |_: &str| Some(entry("glass|a glass tty", 20, false, false));
        assert!(refusal("glass", glass).unwrap().contains("no cup"));
        let vt = |_: &str| Some(entry("vt100|dec vt100", 20, true, false));
        assert_eq!(refusal("vt100", vt), None);
    }

    #[test]
    fn only_a_utf8_code_set_is_utf8() {
        assert!(utf8_locale(None, None, Some("C.UTF-8")));
        assert!(utf8_locale(None, None, Some("en_GB.utf8")));
        assert!(utf8_locale(None, Some("de_DE.UTF-8@euro"), Some("C")));
        for lang in ["C", "POSIX", "en_US", "en_US.ISO-8859-1", ""] {
            assert!(!utf8_locale(None, None, Some(lang)), "{lang}");
        }
        assert!(!utf8_locale(None, None, None));
        // LC_ALL wins over LANG, whichever way.
        assert!(!utf8_locale(Some("POSIX"), None, Some("C.UTF-8")));
        assert!(!utf8_locale(Some("C"), None, Some("en_US.UTF-8")));
        assert!(utf8_locale(Some("C.UTF-8"), None, Some("C")));
        // An empty LC_ALL is not set.
        assert!(utf8_locale(Some(""), None, Some("C.UTF-8")));
    }
}
