//! What a value of a preset or lesson file should look like, said by its key: when serde
//! stops at a value of the wrong type, the error names the key (`scene.1.day`, the entries
//! of an array counted from 1) and the shape expected, with what was found
//! (`` `scene.1.day`: a number of days, not the string "1" ``).

use toml::de::{DeTable, DeValue};

/// The shape a key's value takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shape {
    /// Text in quotes.
    Text,
    /// A number (an integer or a float).
    Number,
    /// An array of texts.
    Texts,
    /// A table (`[name]` or `{ … }`).
    Table,
    /// An array of tables (`[[name]]`, or `[{ … }, …]`).
    Tables,
}

impl Shape {
    /// Whether `v` has this shape.
    fn fits(self, v: &DeValue) -> bool {
        match (self, v) {
            (Shape::Text, DeValue::String(_)) => true,
            (Shape::Number, DeValue::Integer(_) | DeValue::Float(_)) => true,
            (Shape::Table, DeValue::Table(_)) => true,
            (Shape::Texts, DeValue::Array(items)) => items
                .iter()
                .all(|i| matches!(i.get_ref(), DeValue::String(_))),
            (Shape::Tables, DeValue::Array(items)) => items
                .iter()
                .all(|i| matches!(i.get_ref(), DeValue::Table(_))),
            _ => false,
        }
    }
}

/// What a value is, in words: `the string "1"`, `the number 5`, `a table`.
fn found(v: &DeValue) -> String {
    match v {
        DeValue::String(s) => format!("the string {:?}", s.as_ref()),
        DeValue::Integer(i) => format!("the number {}", i.as_str()),
        DeValue::Float(x) => format!("the number {}", x.as_str()),
        DeValue::Boolean(b) => format!("{b}"),
        DeValue::Datetime(d) => format!("the date {d}"),
        DeValue::Array(_) => "an array".into(),
        DeValue::Table(_) => "a table".into(),
    }
}

/// The key path of the value holding byte `offset` of `text` (array entries counted from
/// 1), its pattern (entries as `K`: `scene.K.day`) and the value, innermost first; a
/// top-level table whose header line holds `offset` (`[protocol]` where `[[protocol]]` was
/// meant) counts as holding it.
fn value_at<'a>(
    text: &str,
    doc: &'a DeTable<'a>,
    offset: usize,
) -> Option<(String, String, &'a DeValue<'a>)> {
    /// Whether `v` holds `offset`: its span, or (an entry of `[[name]]` spans its header
    /// only) one of its keys or values.
    fn holds(v: &toml::Spanned<DeValue>, offset: usize) -> bool {
        v.span().contains(&offset)
            || match v.get_ref() {
                DeValue::Table(t) => t
                    .iter()
                    .any(|(k, inner)| k.span().contains(&offset) || holds(inner, offset)),
                DeValue::Array(items) => items.iter().any(|i| holds(i, offset)),
                _ => false,
            }
    }
    fn walk<'a>(
        v: &'a toml::Spanned<DeValue<'a>>,
        offset: usize,
        path: &mut Vec<String>,
        pattern: &mut Vec<String>,
    ) -> &'a DeValue<'a> {
        match v.get_ref() {
            DeValue::Table(t) => {
                for (k, inner) in t.iter() {
                    if k.span().contains(&offset) || holds(inner, offset) {
                        path.push(k.get_ref().to_string());
                        pattern.push(k.get_ref().to_string());
                        return walk(inner, offset, path, pattern);
                    }
                }
            }
            DeValue::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    if holds(item, offset) {
                        path.push((i + 1).to_string());
                        pattern.push("K".into());
                        return walk(item, offset, path, pattern);
                    }
                }
            }
            _ => {}
        }
        v.get_ref()
    }
    let line = |o: usize| text[..o.min(text.len())].matches('\n').count();
    for (k, v) in doc.iter() {
        if k.span().contains(&offset) || holds(v, offset) || line(k.span().start) == line(offset) {
            let (mut path, mut pattern) =
                (vec![k.get_ref().to_string()], vec![k.get_ref().to_string()]);
            let value = walk(v, offset, &mut path, &mut pattern);
            return Some((path.join("."), pattern.join("."), value));
        }
    }
    None
}

/// The error of a value of the wrong shape at byte `offset` of `text`: its key and a
/// message naming the shape `expected` gives for the key's pattern (`scene.K.day`), and
/// what was found. `None` when the value there has the shape (the error is another one)
/// or the key has none in `expected`.
pub(crate) fn wrong_shape(
    text: &str,
    offset: usize,
    expected: fn(&str) -> Option<(Shape, &'static str)>,
) -> Option<(String, String)> {
    let doc = DeTable::parse(text).ok()?;
    let (path, pattern, value) = value_at(text, doc.get_ref(), offset)?;
    let (shape, words) = expected(&pattern)?;
    (!shape.fits(value)).then(|| (path, format!("{words}, not {}", found(value))))
}

/// The key path (array entries counted from 1) of the value holding byte `offset` of
/// `text`, for errors that are not of a shape.
pub(crate) fn key_at(text: &str, offset: usize) -> Option<String> {
    let doc = DeTable::parse(text).ok()?;
    value_at(text, doc.get_ref(), offset).map(|(path, _, _)| path)
}

/// The shapes of a preset file's own keys (the sections' keys are the schema's).
pub(crate) fn preset_shape(pattern: &str) -> Option<(Shape, &'static str)> {
    Some(match pattern {
        "name" | "description" => (Shape::Text, "text in quotes"),
        "figures" => (Shape::Texts, "an array of texts, e.g. [\"Fig. 2\"]"),
        "protocol" => (
            Shape::Tables,
            "`[[protocol]]`: an array of tables, one per step (`day = D`, `set = { \"section.key\" = value }`)",
        ),
        _ => return step_shape(pattern.strip_prefix("protocol.")?),
    })
}

/// The shapes of a protocol step's keys, `K`, `K.day`, `K.set`.
fn step_shape(pattern: &str) -> Option<(Shape, &'static str)> {
    Some(match pattern {
        "K" => (
            Shape::Table,
            "a table, one step: `day = D`, `set = { \"section.key\" = value }`",
        ),
        "K.day" => (Shape::Number, "a number of days"),
        "K.set" => (
            Shape::Table,
            "a table of keys and values, e.g. `{ \"culture.traction\" = 1.0 }`",
        ),
        _ => return None,
    })
}

/// The shapes of a lesson file's keys.
pub(crate) fn lesson_shape(pattern: &str) -> Option<(Shape, &'static str)> {
    Some(match pattern {
        "title" => (Shape::Text, "text in quotes"),
        "scene" => (
            Shape::Tables,
            "`[[scene]]`: an array of tables, one per scene",
        ),
        "scene.K" => (Shape::Table, "a table, one scene"),
        "scene.K.title" | "scene.K.preset" | "scene.K.compare" | "scene.K.view"
        | "scene.K.field" | "scene.K.caption" | "scene.K.ask" => (Shape::Text, "text in quotes"),
        "scene.K.day" => (Shape::Number, "a number of days"),
        "scene.K.set" => (
            Shape::Table,
            "a table of keys and values, e.g. `{ \"cells.k_g\" = 1e-6 }`",
        ),
        "scene.K.protocol" | "scene.K.compare_protocol" => (
            Shape::Tables,
            "an array of steps, e.g. `[{ day = 3, set = { \"culture.traction\" = 1.0 } }]`",
        ),
        "scene.K.expect" => (
            Shape::Tables,
            "`[[scene.expect]]`: an array of tables, one per statement",
        ),
        "scene.K.expect.K" => (Shape::Table, "a table, one statement"),
        _ => {
            let step = pattern
                .strip_prefix("scene.K.protocol.")
                .or_else(|| pattern.strip_prefix("scene.K.compare_protocol."))?;
            return step_shape(step);
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_key_and_the_shape_are_named() {
        let text = "title = \"t\"\n[[scene]]\nday = \"1\"\n";
        let at = text.find("\"1\"").unwrap();
        assert_eq!(
            wrong_shape(text, at, lesson_shape),
            Some((
                "scene.1.day".into(),
                "a number of days, not the string \"1\"".into()
            ))
        );
        // A value of the right shape is some other error.
        let text = "title = \"t\"\n[[scene]]\nday = 1\n";
        assert_eq!(
            wrong_shape(text, text.find('1').unwrap(), lesson_shape),
            None
        );
        // `[protocol]` for `[[protocol]]`: the header's line.
        let text = "[protocol]\nday = 7\n";
        let (key, message) = wrong_shape(text, 0, preset_shape).unwrap();
        assert_eq!(key, "protocol");
        assert!(
            message.starts_with("`[[protocol]]`: an array of tables"),
            "{message}"
        );
        assert!(message.ends_with("not a table"), "{message}");
    }
}
