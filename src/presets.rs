//! Presets: TOML files that state what differs from [`Params::default`] (the paper's table
//! in the default scenario), embedded in the binary so poromix works from any directory; a
//! path to any other TOML file works too.

use crate::model::params::{
    Cells, Culture, Domain, Initial, Mechanics, Oxygen, Params, Solver, Time,
};
use crate::model::schema::ParamError;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::Range;
use std::path::Path;

mod shape;

pub(crate) use shape::{key_at as shape_key_at, lesson_shape, wrong_shape};

/// The preset the explorer opens by default (the paper's transition to anisotropy): the
/// one whose file is empty, [`Params::default`] itself.
pub const DEFAULT_PRESET: &str = "static-ic1-kg2-csat";

/// Another name for [`DEFAULT_PRESET`]: `poromix run default` runs it (under its own name).
pub const DEFAULT_ALIAS: &str = "default";

/// Every embedded preset: (name, TOML text), in display order.
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "static-ic1-kg1-csat",
        include_str!("../presets/static-ic1-kg1-csat.toml"),
    ),
    (
        "static-ic1-kg1-cthr",
        include_str!("../presets/static-ic1-kg1-cthr.toml"),
    ),
    (
        "static-ic1-kg2-csat",
        include_str!("../presets/static-ic1-kg2-csat.toml"),
    ),
    (
        "static-ic1-kg2-cthr",
        include_str!("../presets/static-ic1-kg2-cthr.toml"),
    ),
    (
        "static-ic2-kg1-csat",
        include_str!("../presets/static-ic2-kg1-csat.toml"),
    ),
    (
        "static-ic2-kg1-cthr",
        include_str!("../presets/static-ic2-kg1-cthr.toml"),
    ),
    (
        "static-ic2-kg2-csat",
        include_str!("../presets/static-ic2-kg2-csat.toml"),
    ),
    (
        "static-ic2-kg2-cthr",
        include_str!("../presets/static-ic2-kg2-cthr.toml"),
    ),
    (
        "perfused-ic1-kg1-csat",
        include_str!("../presets/perfused-ic1-kg1-csat.toml"),
    ),
    (
        "perfused-ic1-kg1-cthr",
        include_str!("../presets/perfused-ic1-kg1-cthr.toml"),
    ),
    (
        "perfused-ic1-kg2-csat",
        include_str!("../presets/perfused-ic1-kg2-csat.toml"),
    ),
    (
        "perfused-ic1-kg2-cthr",
        include_str!("../presets/perfused-ic1-kg2-cthr.toml"),
    ),
    (
        "perfused-ic2-kg1-csat",
        include_str!("../presets/perfused-ic2-kg1-csat.toml"),
    ),
    (
        "perfused-ic2-kg1-cthr",
        include_str!("../presets/perfused-ic2-kg1-cthr.toml"),
    ),
    (
        "perfused-ic2-kg2-csat",
        include_str!("../presets/perfused-ic2-kg2-csat.toml"),
    ),
    (
        "perfused-ic2-kg2-cthr",
        include_str!("../presets/perfused-ic2-kg2-cthr.toml"),
    ),
];

/// The 16 scenarios of MODEL.md §5 (every builtin).
pub fn scenario_names() -> impl Iterator<Item = &'static str> {
    BUILTIN.iter().map(|(n, _)| *n)
}

/// A named parameter set with its description and the paper figures it corresponds to.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    /// Name (a builtin preset's name, or the file stem).
    pub name: String,
    /// One line saying what the scenario is.
    pub description: String,
    /// The paper's figures it corresponds to.
    pub figures: Vec<String>,
    /// The parameters.
    pub params: Params,
}

impl Preset {
    /// The preset as a TOML file that [`parse`] reads back to the same preset.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        let p = self.params.clone();
        toml::to_string(&PresetFile {
            name: self.name.clone(),
            description: self.description.clone(),
            figures: self.figures.clone(),
            domain: p.domain,
            time: p.time,
            culture: p.culture,
            initial: p.initial,
            oxygen: p.oxygen,
            cells: p.cells,
            mechanics: p.mechanics,
            solver: p.solver,
            protocol: p.protocol,
        })
    }
}

/// The on-disk form: metadata plus the sections of [`Params`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetFile {
    /// Defaults to the file stem of the source when absent.
    #[serde(default)]
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    figures: Vec<String>,
    #[serde(default)]
    domain: Domain,
    #[serde(default)]
    time: Time,
    #[serde(default)]
    culture: Culture,
    #[serde(default)]
    initial: Initial,
    #[serde(default)]
    oxygen: Oxygen,
    #[serde(default)]
    cells: Cells,
    #[serde(default)]
    mechanics: Mechanics,
    #[serde(default)]
    solver: Solver,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    protocol: Vec<crate::model::protocol::ProtocolStep>,
}

/// A preset that could not be read, parsed or validated.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetError {
    /// The file (or `builtin:NAME`) the error is in.
    pub source: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// The dotted key at fault, when known.
    pub key: Option<String>,
    /// What is wrong, with the allowed range where there is one.
    pub message: String,
}

impl fmt::Display for PresetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source)?;
        if let (Some(l), Some(c)) = (self.line, self.column) {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for PresetError {}

/// 1-based (line, column) of byte `offset` in `text`.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before.len(), |p| before.len() - p - 1)
        + 1;
    (line, col)
}

/// Byte offset of `section.key` in `text`: the `key` line inside `[section]`, or a dotted
/// `section.key =` at top level, or the section header; `None` when the key is absent.
fn find_key(text: &str, dotted: &str) -> Option<usize> {
    let (section, key) = dotted.split_once('.')?;
    let key = key.split_whitespace().next().unwrap_or(key);
    let mut offset = 0;
    let mut current = String::new();
    let mut header = None;
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        let indent = line.len() - t.len();
        if let Some(rest) = t.strip_prefix('[') {
            current = rest.split(']').next().unwrap_or("").trim().to_string();
            if current == section {
                header = Some(offset + indent);
            }
        } else if let Some((lhs, _)) = t.split_once('=') {
            let lhs = lhs.trim();
            if (current == section && lhs == key)
                || (current.is_empty() && lhs == format!("{section}.{key}"))
            {
                return Some(offset + indent);
            }
        }
        offset += line.len();
    }
    header
}

/// (key span, value span) of the dotted key `section.key` in `text`, from the TOML
/// parser itself, so `[section]` tables, inline tables and dotted keys all work.
fn key_spans(text: &str, dotted: &str) -> Option<(Range<usize>, Range<usize>)> {
    let (section, key) = dotted.split_once('.')?;
    let doc = toml::de::DeTable::parse(text).ok()?;
    let (_, sec) = doc.get_ref().get_key_value(section)?;
    let toml::de::DeValue::Table(table) = sec.get_ref() else {
        return None;
    };
    let (k, v) = table.get_key_value(key)?;
    Some((k.span(), v.span()))
}

/// The dotted `section.key` whose key or value holds byte `offset`, if any.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    for (sk, sv) in doc.get_ref().iter() {
        if let toml::de::DeValue::Array(steps) = sv.get_ref()
            && sk.get_ref() == "protocol"
        {
            for (i, entry) in steps.iter().enumerate() {
                let toml::de::DeValue::Table(table) = entry.get_ref() else {
                    continue;
                };
                for (k, v) in table.iter() {
                    if k.span().contains(&offset) || v.span().contains(&offset) {
                        return Some(format!("protocol.{}.{}", i + 1, k.get_ref()));
                    }
                }
            }
            if sk.span().contains(&offset) || sv.span().contains(&offset) {
                return Some("protocol".into());
            }
        } else if let toml::de::DeValue::Table(table) = sv.get_ref() {
            for (k, v) in table.iter() {
                if k.span().contains(&offset) || v.span().contains(&offset) {
                    return Some(format!("{}.{}", sk.get_ref(), k.get_ref()));
                }
            }
        } else if sk.span().contains(&offset)
            || sv.span().contains(&offset)
            || line_column(text, sk.span().start).0 == line_column(text, offset).0
        {
            // A section written as something else (`[[time]]`, `time = 1`): the error
            // may point at its header rather than at the key itself.
            return Some(sk.get_ref().to_string());
        }
    }
    None
}

/// The span of a protocol key in `text` ([`crate::model::protocol`]'s names): the value of
/// `protocol.K.day`, the key of `protocol.K.set.KEY` (quoted or nested), or the `K`-th
/// `[[protocol]]` entry for `protocol.K`.
fn protocol_span(text: &str, dotted: &str) -> Option<Range<usize>> {
    use toml::de::DeValue;
    let rest = dotted.strip_prefix("protocol.")?;
    let (k, tail) = rest.split_once('.').unwrap_or((rest, ""));
    let k: usize = k.parse().ok()?;
    let doc = toml::de::DeTable::parse(text).ok()?;
    let (_, steps) = doc.get_ref().get_key_value("protocol")?;
    let DeValue::Array(steps) = steps.get_ref() else {
        return Some(steps.span());
    };
    let entry = steps.get(k.checked_sub(1)?)?;
    let DeValue::Table(table) = entry.get_ref() else {
        return Some(entry.span());
    };
    // The entry's own span is its first key (an array-of-tables header has none of its own).
    let whole = table
        .iter()
        .map(|(key, _)| key.span())
        .min_by_key(|s| s.start)
        .unwrap_or(entry.span());
    if tail == "day" {
        return Some(table.get_key_value("day").map_or(whole, |(_, v)| v.span()));
    }
    let Some(key) = tail.strip_prefix("set.") else {
        return Some(whole);
    };
    let Some((set_key, set)) = table.get_key_value("set") else {
        return Some(whole);
    };
    // `"culture.traction" = …`, else `culture.traction = …` (nested tables).
    let mut node = set;
    if let DeValue::Table(t) = set.get_ref()
        && let Some((found, _)) = t.get_key_value(key)
    {
        return Some(found.span());
    }
    let mut last = set_key.span();
    for part in key.split('.') {
        let DeValue::Table(t) = node.get_ref() else {
            break;
        };
        match t.get_key_value(part) {
            Some((found, v)) => {
                last = found.span();
                node = v;
            }
            None => break,
        }
    }
    Some(last)
}

/// Byte offset at which to report a problem with dotted key `dotted` (which may be a
/// sum like `initial.a_n + a_v + a_q + a_ecm`: the first term present in the text).
fn locate(text: &str, dotted: &str) -> Option<usize> {
    if dotted.starts_with("protocol.") {
        return protocol_span(text, dotted).map(|s| s.start);
    }
    let mut terms = dotted.split(" + ");
    let first = terms.next()?;
    let section = first.split_once('.').map(|(s, _)| s)?;
    let candidates: Vec<String> = std::iter::once(first.to_string())
        .chain(terms.map(|t| format!("{section}.{}", t.trim())))
        .collect();
    candidates
        .iter()
        .find_map(|k| key_spans(text, k).map(|(k, _)| k.start))
        .or_else(|| find_key(text, first))
}

/// The sections of a preset file.
const SECTIONS: [&str; 8] = [
    "domain",
    "time",
    "culture",
    "initial",
    "oxygen",
    "cells",
    "mechanics",
    "solver",
];

/// The keys of a preset file beside the sections: what it is, not parameters.
const METADATA: [&str; 3] = ["name", "description", "figures"];

/// Parses and validates preset text; `source` names it in errors.
pub fn parse(text: &str, source: &str) -> Result<Preset, PresetError> {
    let file: PresetFile = toml::from_str(text).map_err(|e| {
        let (line, column) = match e.span() {
            Some(s) => {
                let (l, c) = line_column(text, s.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        let shaped = e
            .span()
            .and_then(|s| shape::wrong_shape(text, s.start, shape::preset_shape));
        let key = match &shaped {
            Some((k, _)) => Some(k.clone()),
            None => e.span().and_then(|s| key_at(text, s.start)),
        };
        let mut message = e.message().trim().replace('\n', " ");
        if let Some((k, said)) = &shaped {
            message = format!("`{k}`: {said}");
        } else if let Some(k) = key.as_deref().filter(|k| k.starts_with("protocol")) {
            message = format!(
                "`{k}`: {message} (a step is `[[protocol]]` with `day = D` and `set = {{ \"section.key\" = value }}`)"
            );
        } else if let Some(doc) = key.as_deref().and_then(crate::model::schema::doc) {
            message = format!("`{}`: {message} (allowed: {})", doc.key, doc.allowed());
        } else if let Some(section) = key.as_deref().filter(|k| SECTIONS.contains(k)) {
            message = format!(
                "`{section}`: {message}: [{section}] is a table of keys (write `[{section}]`, not `[[{section}]]` or a value)"
            );
        } else if let Some(k) = key
            .as_deref()
            .filter(|k| !METADATA.contains(k) && crate::model::schema::doc(k).is_none())
        {
            // Neither a key of the schema, a section nor the file's own: an unknown key.
            let near = crate::model::schema::suggest(k);
            message = match near.first() {
                Some(best) => format!("unknown key `{k}`; did you mean `{best}`?"),
                None => format!("unknown key `{k}` ({message})"),
            };
        }
        PresetError {
            source: source.to_string(),
            line,
            column,
            key,
            message,
        }
    })?;
    let params = Params {
        domain: file.domain,
        time: file.time,
        culture: file.culture,
        initial: file.initial,
        oxygen: file.oxygen,
        cells: file.cells,
        mechanics: file.mechanics,
        solver: file.solver,
        protocol: file.protocol,
    };
    params
        .validate()
        .map_err(|e| validation_error(text, source, &e))?;
    let name = if file.name.is_empty() {
        let stem = Path::new(source)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned());
        stem.unwrap_or_else(|| "preset".into())
    } else {
        file.name
    };
    Ok(Preset {
        name,
        description: file.description,
        figures: file.figures,
        params,
    })
}

/// A [`ParamError`] located in the preset text.
pub(crate) fn validation_error(text: &str, source: &str, e: &ParamError) -> PresetError {
    let pos = locate(text, &e.keys_text()).map(|o| line_column(text, o));
    PresetError {
        source: source.to_string(),
        line: pos.map(|p| p.0),
        column: pos.map(|p| p.1),
        key: Some(e.keys_text()),
        message: e.to_string(),
    }
}

/// The embedded preset called `name` ([`DEFAULT_ALIAS`] gives [`DEFAULT_PRESET`]).
pub fn builtin(name: &str) -> Option<Preset> {
    let name = if name == DEFAULT_ALIAS {
        DEFAULT_PRESET
    } else {
        name
    };
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| parse(text, &format!("builtin:{n}")).expect("embedded presets are valid"))
}

/// The builtin name closest to `name`, when one is close.
pub(crate) fn suggest_preset(name: &str) -> Option<&'static str> {
    BUILTIN
        .iter()
        .map(|(n, _)| (strsim::jaro_winkler(name, n), *n))
        .filter(|(s, _)| *s > 0.75)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, n)| n)
}

/// The largest preset file read, bytes (a preset is a few hundred bytes; this refuses
/// `/dev/zero`-like inputs before they fill the memory).
pub(crate) const MAX_PRESET_BYTES: u64 = 1 << 20;

/// The text of a preset file: a regular file (not a FIFO, a device or a folder, which
/// could block or never end) of at most [`MAX_PRESET_BYTES`], in UTF-8.
pub(crate) fn read_preset_file(path: &Path) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind, Read};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "not a regular file (a preset must be a TOML file)",
        ));
    }
    if meta.len() > MAX_PRESET_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!(
                "{} bytes, more than the {MAX_PRESET_BYTES} a preset may have",
                meta.len()
            ),
        ));
    }
    let mut text = String::new();
    // The file may grow between the check and the read: read one byte more than allowed.
    std::fs::File::open(path)?
        .take(MAX_PRESET_BYTES + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > MAX_PRESET_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "the file grew past the size limit",
        ));
    }
    Ok(text)
}

/// A builtin preset by name, or else a TOML file by path.
pub fn load(name_or_path: &str) -> Result<Preset, PresetError> {
    if let Some(p) = builtin(name_or_path) {
        return Ok(p);
    }
    let path = Path::new(name_or_path);
    let looks_like_path = name_or_path.ends_with(".toml") || name_or_path.contains('/');
    match read_preset_file(path) {
        Ok(text) => parse(&text, name_or_path),
        Err(e) => Err(PresetError {
            source: name_or_path.to_string(),
            line: None,
            column: None,
            key: None,
            message: if looks_like_path {
                format!("cannot read the file: {e}")
            } else {
                match suggest_preset(name_or_path) {
                    Some(best) => format!(
                        "no such preset or file; did you mean `{best}`? (`poromix list` shows them all)"
                    ),
                    None => "no such preset or file (`poromix list` shows the presets)".into(),
                }
            },
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn to_toml_round_trips_every_builtin() {
        for (name, _) in BUILTIN {
            let p = builtin(name).unwrap();
            let text = p.to_toml().unwrap();
            assert_eq!(parse(&text, "round-trip.toml").unwrap(), p, "{name}");
        }
    }

    #[test]
    fn every_builtin_parses_and_is_named_after_its_file() {
        for (name, _) in BUILTIN {
            let p = builtin(name).unwrap();
            assert_eq!(p.name, *name);
            assert!(!p.figures.is_empty());
        }
        assert_eq!(scenario_names().count(), 16);
    }

    #[test]
    fn scenarios_differ_from_defaults_as_named() {
        let p = builtin("perfused-ic2-kg2-cthr").unwrap().params;
        assert_eq!(p.culture.traction, 1.0);
        assert_eq!(p.initial.a_n, 0.05);
        assert_eq!(p.cells.k_g, 1e-5);
        assert_eq!(p.culture.c_ext, p.oxygen.c_thr);
        let s = builtin("static-ic1-kg1-csat").unwrap().params;
        assert_eq!(s.culture.inflow_velocity, 0.0);
        assert_eq!(s.culture.c_ext, s.oxygen.c_sat);
        // `default` is an alias, and the default preset is the default parameters.
        assert_eq!(builtin("default"), builtin(DEFAULT_PRESET));
        assert_eq!(builtin(DEFAULT_PRESET).unwrap().params, Params::default());
    }

    #[test]
    fn errors_have_line_column_and_key() {
        let e = parse("name = \"x\"\n[time]\ndt_hour = 1\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.column), (Some(3), Some(1)), "{e}");
        assert!(e.message.contains("dt_hour"), "{e}");
        assert!(e.message.contains("did you mean `time.dt_hours`"), "{e}");

        let e = parse("name = \"x\"\n[time]\n  dt_hours = -1.0\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.column), (Some(3), Some(3)), "{e}");
        assert_eq!(e.key.as_deref(), Some("time.dt_hours"));
        assert!(e.to_string().starts_with("f.toml:3:3: "), "{e}");

        let e = parse("name = \"x\"\n[domain]\nelements = \"many\"\n", "f.toml").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert_eq!(e.key.as_deref(), Some("domain.elements"));
        assert!(e.message.contains("2..=1000000"), "{e}");
    }

    #[test]
    fn range_errors_are_located_in_every_toml_form() {
        // Inline table.
        let e = parse(
            "name = \"x\"\ntime = { end_days = 3, dt_hours = 0 }\n",
            "f.toml",
        )
        .unwrap_err();
        assert_eq!((e.line, e.column), (Some(2), Some(24)), "{e}");
        // A section written as an array of tables or as a value names the section.
        for text in ["[[time]]\n", "time = 3\n"] {
            let e = parse(text, "f.toml").unwrap_err();
            assert_eq!(e.key.as_deref(), Some("time"), "{e}");
            assert!(e.message.contains("[time] is a table of keys"), "{e}");
        }
        // Dotted key at top level.
        let e = parse("time.dt_hours = -2\n", "f.toml").unwrap_err();
        assert_eq!(e.line, Some(1), "{e}");
        assert!(e.message.contains("0 < value <= 1e6"), "{e}");
        // A sum: the first of its terms present in the file.
        let e = parse("[initial]\n# note\na_v = 0.6\na_q = 0.6\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.column), (Some(3), Some(1)), "{e}");
        // A comment that mentions the key does not fool the locator.
        let e = parse("[cells]\n# k_apo = 1\n\nk_apo = -1.0\n", "f.toml").unwrap_err();
        assert_eq!(e.line, Some(4), "{e}");
    }

    #[test]
    fn a_protocol_reads_in_both_key_forms_and_round_trips() {
        let quoted = "[[protocol]]\nday = 7\nset = { \"culture.traction\" = 1.0, \"culture.inflow_velocity\" = 5e-3 }\n";
        let nested = "[[protocol]]\nday = 7\n[protocol.set]\nculture.traction = 1.0\nculture.inflow_velocity = 5e-3\n";
        let a = parse(quoted, "a.toml").unwrap();
        let b = parse(nested, "a.toml").unwrap();
        assert_eq!(a.params, b.params);
        assert_eq!(a.params.protocol.len(), 1);
        assert_eq!(a.params.protocol[0].set.len(), 2);
        let text = a.to_toml().unwrap();
        assert_eq!(parse(&text, "a.toml").unwrap(), a, "{text}");
    }

    #[test]
    fn every_bad_protocol_is_refused_at_its_line_and_column_with_its_key() {
        let step = |day: &str, set: &str| format!("[[protocol]]\nday = {day}\nset = {{ {set} }}\n");
        let two = |a: &str, b: &str| format!("{a}{b}");
        // (preset text, line, column, key, what the message says)
        let cases: Vec<(String, usize, usize, &str, &str)> = vec![
            // A day beyond time.end_days.
            (
                step("31", "\"cells.k_g\" = 1e-7"),
                2,
                7,
                "protocol.1.day",
                "0 <= day < time.end_days = 30",
            ),
            (
                step("-1", "\"cells.k_g\" = 1e-7"),
                2,
                7,
                "protocol.1.day",
                "0 <= day",
            ),
            // Unsorted, then repeated days.
            (
                two(
                    &step("9", "\"cells.k_g\" = 1e-7"),
                    &step("7", "\"cells.beta\" = 1e-6"),
                ),
                5,
                7,
                "protocol.2.day",
                "after the day of step 1 (9)",
            ),
            (
                two(
                    &step("7", "\"cells.k_g\" = 1e-7"),
                    &step("7", "\"cells.beta\" = 1e-6"),
                ),
                5,
                7,
                "protocol.2.day",
                "one per day",
            ),
            // Keys that may not change during a run.
            (
                step("7", "\"domain.elements\" = 200"),
                3,
                9,
                "protocol.1.set.domain.elements",
                "may not change during a run",
            ),
            (
                step("7", "\"mechanics.kinematics\" = \"small\""),
                3,
                9,
                "protocol.1.set.mechanics.kinematics",
                "may not change",
            ),
            (
                step("7", "\"initial.a_n\" = 0.01"),
                3,
                9,
                "protocol.1.set.initial.a_n",
                "may not change",
            ),
            (
                step("7", "\"time.end_days\" = 40"),
                3,
                9,
                "protocol.1.set.time.end_days",
                "may not change",
            ),
            (
                step("7", "\"solver.tol\" = 1e-6"),
                3,
                9,
                "protocol.1.set.solver.tol",
                "may not change",
            ),
            // Unknown keys, with a suggestion.
            (
                step("7", "\"culture.tracton\" = 1.0"),
                3,
                9,
                "protocol.1.set.culture.tracton",
                "culture.traction",
            ),
            // Values out of range or of the wrong type.
            (
                step("7", "\"culture.traction\" = -1.0"),
                3,
                9,
                "protocol.1.set.culture.traction",
                ">= 0",
            ),
            (
                step("7", "\"cells.k_g\" = \"fast\""),
                3,
                9,
                "protocol.1.set.cells.k_g",
                "wrong type",
            ),
            (
                step("7", "\"time.dt_hours\" = 0"),
                3,
                9,
                "protocol.1.set.time.dt_hours",
                "0 < value <= 1e6",
            ),
            // A step that leaves the set inconsistent (too many steps after a Δt change).
            (
                step("7", "\"time.dt_hours\" = 1e-5"),
                2,
                1,
                "protocol.1",
                "more than the 1e7 a run may",
            ),
            // A step that changes nothing.
            (
                "[[protocol]]\nday = 7\nset = {}\n".into(),
                2,
                1,
                "protocol.1",
                "at least one key",
            ),
            // The form of a step.
            (
                "[[protocol]]\nday = \"seven\"\nset = { \"cells.k_g\" = 1e-7 }\n".into(),
                2,
                7,
                "protocol.1.day",
                "a number of days, not the string \"seven\"",
            ),
            (
                "[[protocol]]\ndays = 7\nset = { \"cells.k_g\" = 1e-7 }\n".into(),
                2,
                1,
                "protocol.1.days",
                "unknown field",
            ),
            (
                "[[protocol]]\nset = { \"cells.k_g\" = 1e-7 }\n".into(),
                1,
                1,
                "protocol",
                "missing field `day`",
            ),
        ];
        for (text, line, column, key, says) in cases {
            let e = parse(&text, "p.toml").unwrap_err();
            assert_eq!(e.key.as_deref(), Some(key), "{text}\n{e}");
            assert_eq!(
                (e.line, e.column),
                (Some(line), Some(column)),
                "{text}\n{e}"
            );
            assert!(e.message.contains(says), "{text}\n{e}");
            assert!(
                e.to_string()
                    .starts_with(&format!("p.toml:{line}:{column}: ")),
                "{e}"
            );
        }
    }

    #[test]
    fn names_default_to_the_file_stem_and_unknown_presets_get_a_suggestion() {
        let p = parse("[time]\nend_days = 1\n", "dir/my-run.toml").unwrap();
        assert_eq!(p.name, "my-run");
        let e = load("static-ic1-kg1-cstat").unwrap_err();
        assert!(e.message.contains("static-ic1-kg1-csat"), "{e}");
    }
}
