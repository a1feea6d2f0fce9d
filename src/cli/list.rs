//! `poromix list`: the embedded presets with their descriptions, the `default` alias, and
//! the embedded lessons.

use super::{CliError, EXIT_OK};
use crate::presets;

/// The listing text.
pub fn text() -> String {
    let mut out = String::new();
    let width = presets::BUILTIN
        .iter()
        .map(|(n, _)| n.len())
        .max()
        .unwrap_or(0);
    for (name, _) in presets::BUILTIN {
        if let Some(p) = presets::builtin(name) {
            out.push_str(&format!(
                "{name:<width$}  {} [{}]\n",
                p.description,
                p.figures.join(", ")
            ));
        }
    }
    out.push_str(&format!(
        "{:<width$}  = {} (what the explorer opens; every preset states what differs from it)\n",
        presets::DEFAULT_ALIAS,
        presets::DEFAULT_PRESET
    ));
    // A build without the explorer still checks a lesson's statements.
    out.push_str(if cfg!(feature = "tui") {
        "\nLessons (poromix explore --lesson NAME; PgDn / PgUp change scenes):\n"
    } else {
        "\nLessons (poromix check --lesson NAME judges their statements):\n"
    });
    for (name, _) in crate::lesson::BUILTIN {
        if let Some(l) = crate::lesson::builtin(name) {
            out.push_str(&format!(
                "{name:<width$}  {} ({} scenes)\n",
                l.title,
                l.scenes.len()
            ));
        }
    }
    out
}

/// Prints the listing.
pub fn run() -> Result<u8, CliError> {
    crate::cli::say_raw!("{}", text());
    Ok(EXIT_OK)
}

#[cfg(test)]
mod tests {
    #[test]
    fn lists_every_builtin() {
        let t = super::text();
        assert!(
            t.contains("isotropy-front") && t.contains("(7 scenes)"),
            "{t}"
        );
        let lessons = 2 + crate::lesson::BUILTIN.len();
        assert_eq!(
            t.lines().count(),
            crate::presets::BUILTIN.len() + 1 + lessons
        );
        assert!(t.contains("perfused-ic2-kg2-cthr"));
        assert!(
            t.contains("default                = static-ic1-kg2-csat"),
            "{t}"
        );
    }
}
