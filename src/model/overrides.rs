//! `--set section.key=value`: the value is TOML value syntax (a bare word is taken as
//! a string, so `mechanics.growth_law=none` works unquoted), converted to the key's type
//! by serialising the parameters to a TOML table, replacing the value at the dotted path
//! and deserialising back; the result is then validated.

use crate::model::Params;
use crate::model::schema;

/// A `--set` that cannot be applied: its text says which and why, in one line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct SetError(pub String);

impl SetError {
    fn new(message: impl Into<String>) -> Self {
        Self(message.into())
    }
}

/// A parsed `--set` (or `--at`): dotted key and raw value text, and for `--at` the day of
/// the protocol step it adds ([`crate::model::protocol`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Set {
    /// Dotted key, e.g. `time.dt_hours`.
    pub key: String,
    /// The value as typed.
    pub value: String,
    /// `--at DAY:…`: the value holds from the first step boundary at or after this day;
    /// `None` for a `--set` (from t = 0).
    pub day: Option<f64>,
}

impl Set {
    /// The `key=value` form, as given (`DAY:key=value` for an `--at`).
    pub fn text(&self) -> String {
        match self.day {
            Some(day) => format!("{day}:{}={}", self.key, self.value),
            None => format!("{}={}", self.key, self.value),
        }
    }

    /// The flag that gives it on a command line: `--set` or `--at`.
    pub fn flag(&self) -> &'static str {
        if self.day.is_some() { "--at" } else { "--set" }
    }
}

/// Splits `DAY:key=value` (an `--at`) at the first `:` and the first `=` after it.
pub fn parse_at(raw: &str) -> Result<Set, SetError> {
    let syntax = || {
        SetError::new(format!(
            "--at `{raw}`: expected DAY:KEY=VALUE, e.g. 7:culture.traction=1.0"
        ))
    };
    let (day, rest) = raw.split_once(':').ok_or_else(syntax)?;
    let day: f64 = day
        .trim()
        .parse()
        .ok()
        .filter(|d: &f64| d.is_finite())
        .ok_or_else(|| {
            SetError::new(format!(
                "--at `{raw}`: the day `{}` is not a finite number",
                day.trim()
            ))
        })?;
    let set = parse_set(rest).map_err(|_| syntax())?;
    Ok(Set {
        day: Some(day),
        ..set
    })
}

/// Parses every `--set` and then every `--at`.
pub fn parse_sets_and_ats(sets: &[String], ats: &[String]) -> Result<Vec<Set>, SetError> {
    let mut all = parse_sets(sets)?;
    for a in ats {
        all.push(parse_at(a)?);
    }
    Ok(all)
}

/// Splits `key=value` (at the first `=`).
pub fn parse_set(raw: &str) -> Result<Set, SetError> {
    let Some((key, value)) = raw.split_once('=') else {
        return Err(SetError::new(format!(
            "--set `{raw}`: expected KEY=VALUE, e.g. time.dt_hours=0.5"
        )));
    };
    let (key, value) = (key.trim(), value.trim());
    if key.is_empty() || value.is_empty() {
        return Err(SetError::new(format!(
            "--set `{raw}`: expected KEY=VALUE with a non-empty key and value"
        )));
    }
    Ok(Set {
        key: key.to_string(),
        value: value.to_string(),
        day: None,
    })
}

/// Parses every `--set`.
pub fn parse_sets(raw: &[String]) -> Result<Vec<Set>, SetError> {
    raw.iter().map(|r| parse_set(r)).collect()
}

fn unknown_key(key: &str) -> SetError {
    SetError::new(format!(
        "--set {key}: unknown key; {}",
        schema::unknown_key_hint(key)
    ))
}

/// The TOML value of `text`: exactly one TOML value (no comment, no second line, no
/// table after it), else a bare word (letters, digits, `-`, `_`, starting with a letter)
/// as a string. Anything with a control character is refused.
pub fn toml_value(text: &str) -> Option<toml::Value> {
    if text.chars().any(char::is_control) {
        return None;
    }
    if let Ok(v) = text.parse::<toml::Value>() {
        return Some(v);
    }
    // A word that starts like a number (`1e400`) is a number TOML cannot hold, not a string.
    let bare = text.starts_with(|c: char| c.is_ascii_alphabetic())
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    bare.then(|| toml::Value::String(text.to_string()))
}

/// `params` with every `set` applied, validated: a `--set` from t = 0, an `--at` as a
/// protocol step on its day (joining a step of that day if the protocol has one).
pub fn apply(params: &Params, sets: &[Set]) -> Result<Params, SetError> {
    if sets.is_empty() {
        return Ok(params.clone());
    }
    let (ats, sets): (Vec<&Set>, Vec<&Set>) = sets.iter().partition(|s| s.day.is_some());
    let sets: Vec<Set> = sets.into_iter().cloned().collect();
    let mut current = apply_now(params, &sets)?;
    for a in &ats {
        let day = a.day.unwrap_or_default();
        let value = toml_value(&a.value).ok_or_else(|| {
            let allowed = schema::doc(&a.key).map_or(String::new(), |d| d.allowed());
            SetError::new(format!(
                "--at {}: `{}` is not a TOML value (allowed: {allowed})",
                a.text(),
                a.value
            ))
        })?;
        if schema::doc(&a.key).is_none() {
            return Err(SetError::new(format!(
                "--at {}: unknown key; {}",
                a.text(),
                schema::unknown_key_hint(&a.key)
            )));
        }
        crate::model::protocol::add_step(&mut current.protocol, day, [(a.key.clone(), value)]);
    }
    if !ats.is_empty() {
        current.validate().map_err(|e| {
            let culprit = ats
                .iter()
                .rev()
                .find(|a| e.key().ends_with(&format!(".set.{}", a.key)))
                .or_else(|| {
                    // A day out of place: the --at of that day.
                    ats.iter().find(|a| {
                        e.key().ends_with(".day") && a.day.is_some_and(|d| d.to_string() == e.value)
                    })
                });
            match culprit {
                Some(a) => SetError::new(format!("--at {}: {e}", a.text())),
                None => SetError::new(format!("after --at: {e}")),
            }
        })?;
    }
    Ok(current)
}

/// [`apply`] for `--set`s alone (every one from t = 0).
fn apply_now(params: &Params, sets: &[Set]) -> Result<Params, SetError> {
    if sets.is_empty() {
        return Ok(params.clone());
    }
    let mut table = toml::Table::try_from(params)
        .map_err(|e| SetError::new(format!("cannot serialise the parameters: {e}")))?;
    let mut current = params.clone();
    for s in sets {
        let Some(doc) = schema::doc(&s.key) else {
            return Err(unknown_key(&s.key));
        };
        let (section, name) = s.key.split_once('.').ok_or_else(|| unknown_key(&s.key))?;
        let value = toml_value(&s.value).ok_or_else(|| {
            SetError::new(format!(
                "--set {}: `{}` is not a TOML value (allowed: {})",
                s.key,
                s.value,
                doc.allowed()
            ))
        })?;
        let sec = table
            .get_mut(section)
            .and_then(|v| v.as_table_mut())
            .ok_or_else(|| unknown_key(&s.key))?;
        if !sec.contains_key(name) {
            return Err(unknown_key(&s.key));
        }
        sec.insert(name.to_string(), value);
        current = table.clone().try_into().map_err(|e: toml::de::Error| {
            SetError::new(format!(
                "--set {}: wrong type: {} (allowed: {})",
                s.text(),
                e.message().trim().replace('\n', " "),
                doc.allowed()
            ))
        })?;
    }
    current.validate().map_err(|e| {
        let culprit = sets
            .iter()
            .rev()
            .find(|s| e.keys.contains(&s.key))
            .or_else(|| {
                let sec = e.key().split('.').next().unwrap_or("");
                sets.iter()
                    .rev()
                    .find(|s| s.key.starts_with(&format!("{sec}.")))
            });
        match culprit {
            Some(s) => SetError::new(format!("--set {}: {e}", s.text())),
            None => SetError::new(format!("after --set: {e}")),
        }
    })?;
    Ok(current)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::GrowthLawKind;

    fn sets(v: &[&str]) -> Vec<Set> {
        v.iter().map(|s| parse_set(s).unwrap()).collect()
    }

    #[test]
    fn values_take_the_key_type() {
        let p = apply(
            &Params::default(),
            &sets(&[
                "time.dt_hours=0.5",
                "domain.elements=20",
                "mechanics.growth_law=none",
                "culture.inflow_convention=\"outflow\"",
                "time.end_days=2",
            ]),
        )
        .unwrap();
        assert_eq!(p.time.dt_hours, 0.5);
        assert_eq!(p.time.end_days, 2.0);
        assert_eq!(p.domain.elements, 20);
        assert_eq!(p.mechanics.growth_law, GrowthLawKind::None);
    }

    #[test]
    fn errors_are_one_line_and_helpful() {
        let d = Params::default();
        let e = apply(&d, &sets(&["time.dt_hour=1"])).unwrap_err();
        assert!(e.to_string().contains("`time.dt_hours`"), "{e}");
        let e = apply(&d, &sets(&["domain.elements=many"])).unwrap_err();
        assert!(e.to_string().contains("wrong type"), "{e}");
        let e = apply(&d, &sets(&["domain.elements=1"])).unwrap_err();
        assert!(e.to_string().contains("2..=1000000"), "{e}");
        let e = apply(&d, &sets(&["initial.a_n=0.5", "initial.a_v=0.5"])).unwrap_err();
        assert!(e.to_string().contains("a_n + a_v + a_q + a_ecm"), "{e}");
        let e = apply(&d, &sets(&["mechanics.growth_law=linear"])).unwrap_err();
        assert!(e.to_string().contains("\"constant\" | \"none\""), "{e}");
        assert!(parse_set("time.dt_hours").is_err());
        assert!(parse_set("=1").is_err());
        let e = apply(&d, &sets(&["time=1"])).unwrap_err();
        assert!(e.to_string().contains("unknown key"), "{e}");
        assert!(!e.to_string().contains('\n'));
    }

    #[test]
    fn a_value_is_exactly_one_toml_value() {
        let d = Params::default();
        for bad in [
            "domain.elements=5\n[x]",
            "cells.k_g=1e-7 # c",
            "time.dt_hours=1e400",
            "time.dt_hours=1 2",
            "mechanics.growth_law=none\u{1b}[2J",
        ] {
            let e = apply(&d, &sets(&[bad])).unwrap_err();
            assert!(
                e.to_string().contains("is not a TOML value"),
                "{bad:?}: {e}"
            );
        }
        assert_eq!(toml_value("1e-7"), Some(toml::Value::Float(1e-7)));
        assert_eq!(
            toml_value("\"a # b\""),
            Some(toml::Value::String("a # b".into()))
        );
        assert_eq!(toml_value("none"), Some(toml::Value::String("none".into())));
    }
}
