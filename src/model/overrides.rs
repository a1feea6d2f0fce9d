//! `--set section.key=value` and `--at DAY:section.key=value`, and the same changes from a
//! lesson scene's `set`: the value is TOML value syntax (a bare word is taken as a string,
//! so `mechanics.growth_law=none` works unquoted), read as a value of the key's type
//! ([`Value::from_toml`]) and set on the parameters directly ([`Params::set`]); the result
//! is then validated. A key given twice is an error that names both.

use crate::model::Params;
use crate::model::schema::{Key, ParamError, SetErrorKind, Value};
use std::fmt;

/// Where a change of a parameter came from, for its errors.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// One `--set` or `--at` of the command line, as typed (`key=value`, `DAY:key=value`).
    Flag {
        /// `--set` or `--at`.
        flag: &'static str,
        /// The flag's value as typed.
        text: String,
    },
    /// The `--set`s (or `--at`s) together: a constraint that joins keys, none of which one
    /// flag alone gives.
    Flags(&'static str),
    /// Step K (from 1) of the protocol the command line's `--at`s join: a step of the
    /// preset's own that the `--at`s make invalid (a key of a file or a scene is located by
    /// its [`crate::presets::PresetError`]: file, line, column and dotted key).
    ProtocolStep(usize),
    /// Scene K (from 1) of a lesson.
    LessonScene(usize),
    /// The explorer's parameter panel.
    Panel,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::Flag { flag, text } => write!(f, "{flag} {text}"),
            Origin::Flags(flag) => write!(f, "after {flag}"),
            Origin::ProtocolStep(k) => write!(f, "protocol step {k}"),
            Origin::LessonScene(k) => write!(f, "scene {k}"),
            Origin::Panel => f.write_str("the panel"),
        }
    }
}

/// A change of a parameter that cannot be made: the key as given, where it came from, and
/// what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct SetError {
    /// The key as given (it may be no key of the schema); empty when the text had none.
    pub key: String,
    /// Where the change came from.
    pub origin: Origin,
    /// What is wrong.
    pub kind: SetErrorKind,
}

impl SetError {
    /// What is wrong, with the key where the kind's own words do not name it: the message
    /// without its origin (a lesson's error says where in its file instead).
    pub fn detail(&self) -> String {
        let names_its_key = matches!(
            self.kind,
            SetErrorKind::OutOfRange { .. }
                | SetErrorKind::UnknownName { .. }
                | SetErrorKind::NotDuringRun(_)
                | SetErrorKind::Twice(_)
                | SetErrorKind::Invalid(_)
                | SetErrorKind::Syntax(_)
                | SetErrorKind::NotADay(_)
        );
        if names_its_key || self.key.is_empty() {
            self.kind.to_string()
        } else {
            format!("`{}`: {}", self.key, self.kind)
        }
    }
}

impl fmt::Display for SetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.origin, &self.kind) {
            // Text that did not parse is quoted as typed.
            (Origin::Flag { flag, text }, SetErrorKind::Syntax(_) | SetErrorKind::NotADay(_)) => {
                write!(f, "{flag} `{text}`: {}", self.kind)
            }
            // A flag's text names the key.
            (Origin::Flag { .. }, kind) => write!(f, "{}: {kind}", self.origin),
            (origin, _) => write!(f, "{origin}: {}", self.detail()),
        }
    }
}

impl std::error::Error for SetError {}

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
    pub(crate) fn flag(&self) -> &'static str {
        if self.day.is_some() { "--at" } else { "--set" }
    }

    /// Its origin as a flag of the command line.
    fn origin(&self) -> Origin {
        Origin::Flag {
            flag: self.flag(),
            text: self.text(),
        }
    }

    /// The key, its value as TOML read it (what a protocol step keeps) and that value of
    /// the key's type.
    fn typed(&self) -> Result<(Key, toml::Value, Value), SetErrorKind> {
        let key =
            Key::parse(&self.key).ok_or_else(|| SetErrorKind::UnknownKey(self.key.clone()))?;
        let written = toml_value(&self.value).ok_or_else(|| SetErrorKind::NotAValue {
            key,
            text: self.value.clone(),
        })?;
        let value = Value::from_toml(key, &written)?;
        Ok((key, written, value))
    }
}

fn syntax(flag: &'static str, raw: &str, expected: &'static str) -> SetError {
    SetError {
        key: String::new(),
        origin: Origin::Flag {
            flag,
            text: raw.to_string(),
        },
        kind: SetErrorKind::Syntax(expected),
    }
}

/// Splits `DAY:key=value` (an `--at`) at the first `:` and the first `=` after it.
pub fn parse_at(raw: &str) -> Result<Set, SetError> {
    const FORM: &str = "DAY:KEY=VALUE, e.g. 7:culture.traction=1.0";
    let (day, rest) = raw
        .split_once(':')
        .ok_or_else(|| syntax("--at", raw, FORM))?;
    let day: f64 = day
        .trim()
        .parse()
        .ok()
        .filter(|d: &f64| d.is_finite())
        .ok_or_else(|| SetError {
            kind: SetErrorKind::NotADay(day.trim().to_string()),
            ..syntax("--at", raw, FORM)
        })?;
    let set = parse_set(rest).map_err(|_| syntax("--at", raw, FORM))?;
    Ok(Set {
        // -0 is the day 0 (one day, one spelling: `--at -0:…` beside `--at 0:…` is twice).
        day: Some(day + 0.0),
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
pub(crate) fn parse_set(raw: &str) -> Result<Set, SetError> {
    let Some((key, value)) = raw.split_once('=') else {
        return Err(syntax("--set", raw, "KEY=VALUE, e.g. time.dt_hours=0.5"));
    };
    let (key, value) = (key.trim(), value.trim());
    if key.is_empty() || value.is_empty() {
        return Err(syntax(
            "--set",
            raw,
            "KEY=VALUE with a non-empty key and value",
        ));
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

/// The TOML value of `text`: exactly one TOML value (no comment, no second line, no
/// table after it), else a bare word (letters, digits, `-`, `_`, starting with a letter)
/// as a string. Anything with a control character is refused.
pub(crate) fn toml_value(text: &str) -> Option<toml::Value> {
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

/// `params` with every `set` of the command line applied, validated: a `--set` from
/// t = 0, an `--at` as a protocol step on its day (joining a step of that day if the
/// protocol has one). A key given twice (by two `--set`s, or two `--at`s of one day) is an
/// error.
pub fn apply(params: &Params, sets: &[Set]) -> Result<Params, SetError> {
    apply_from(params, sets, Set::origin)
}

/// [`apply`] for the `set` table of lesson scene `scene` (from 1): its errors come from the
/// scene.
pub(crate) fn apply_for_scene(
    params: &Params,
    sets: &[Set],
    scene: usize,
) -> Result<Params, SetError> {
    apply_from(params, sets, |_| Origin::LessonScene(scene))
}

fn apply_from(
    params: &Params,
    sets: &[Set],
    origin: impl Fn(&Set) -> Origin,
) -> Result<Params, SetError> {
    let error = |s: &Set, kind: SetErrorKind| SetError {
        key: s.key.clone(),
        origin: origin(s),
        kind,
    };
    // Each key once per time (a `--set`, or an `--at` of one day); in linear time, for the
    // 1e5 `--at`s a protocol may have.
    let mut seen: std::collections::HashMap<(&str, Option<u64>), &Set> =
        std::collections::HashMap::with_capacity(sets.len());
    for s in sets {
        if let Some(first) = seen.insert((s.key.trim(), s.day.map(f64::to_bits)), s) {
            let spelled = |x: &Set| format!("{} {}", x.flag(), x.text());
            return Err(error(
                s,
                SetErrorKind::Twice(Box::new(crate::model::params::GivenTwice {
                    key: s.key.clone(),
                    first: spelled(first),
                    second: spelled(s),
                })),
            ));
        }
    }
    let mut current = params.clone();
    let (ats, sets): (Vec<&Set>, Vec<&Set>) = sets.iter().partition(|s| s.day.is_some());
    for s in &sets {
        let (key, _, value) = s.typed().map_err(|kind| error(s, kind))?;
        current.set(key, value).map_err(|kind| error(s, kind))?;
    }
    current.validate().map_err(|e| {
        let blame = |s: &&&Set| e.keys.contains(&s.key);
        match sets.iter().rev().find(blame) {
            Some(s) => error(s, SetErrorKind::Invalid(Box::new(e))),
            None => SetError {
                key: e.key().to_string(),
                origin: Origin::Flags("--set"),
                kind: SetErrorKind::Invalid(Box::new(e)),
            },
        }
    })?;
    if ats.is_empty() {
        return Ok(current);
    }
    for a in &ats {
        let (key, written, value) = a.typed().map_err(|kind| error(a, kind))?;
        // The value alone, as the step will set it (on a copy without the protocol, which
        // holds the steps so far: 1e5 `--at`s must not copy it 1e5 times).
        current
            .without_protocol()
            .set(key, value)
            .map_err(|kind| error(a, kind))?;
        if !crate::model::protocol::may_change_during_run(key.name()) {
            return Err(error(a, SetErrorKind::NotDuringRun(key)));
        }
        let day = a.day.unwrap_or_default();
        crate::model::protocol::add_step(
            &mut current.protocol,
            day,
            [(key.name().to_string(), written)],
        );
    }
    current.validate().map_err(|e| {
        // The --at of the step the error is in: the one of that step's day, the last if
        // several share it.
        let day = e
            .step
            .and_then(|k| current.protocol.get(k - 1))
            .map(|step| step.day);
        match (
            ats.iter().rev().find(|a| day.is_some() && a.day == day),
            e.step,
        ) {
            (Some(a), _) => error(a, SetErrorKind::Invalid(Box::new(e))),
            // A step of the preset's own.
            (None, Some(k)) => SetError {
                key: e.key().to_string(),
                origin: Origin::ProtocolStep(k),
                kind: SetErrorKind::Invalid(Box::new(e)),
            },
            (None, None) => SetError {
                key: e.key().to_string(),
                origin: Origin::Flags("--at"),
                kind: SetErrorKind::Invalid(Box::new(e)),
            },
        }
    })?;
    Ok(current)
}

impl From<ParamError> for SetErrorKind {
    fn from(e: ParamError) -> Self {
        SetErrorKind::Invalid(Box::new(e))
    }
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
        let said = |v: &[&str]| apply(&d, &sets(v)).unwrap_err().to_string();
        assert_eq!(
            said(&["time.dt_hour=1"]),
            "--set time.dt_hour=1: unknown key; did you mean `time.dt_hours` or `time.end_days`?"
        );
        assert_eq!(
            said(&["domain.elements=many"]),
            "--set domain.elements=many: wrong type: a whole number was expected, not \"many\" (allowed: 2..=1000000)"
        );
        assert_eq!(
            said(&["domain.elements=1"]),
            "--set domain.elements=1: `domain.elements` = 1 is out of range (allowed: 2..=1000000)"
        );
        let e = said(&["initial.a_n=0.5", "initial.a_v=0.5"]);
        assert!(
            e.starts_with("--set initial.a_v=0.5: `initial.a_n + a_v + a_q + a_ecm` = 1.00")
                && e.ends_with(" is out of range (allowed: a_n + a_v + a_q + a_ecm in (0, 1))"),
            "{e}"
        );
        assert_eq!(
            said(&["mechanics.growth_law=linear"]),
            "--set mechanics.growth_law=linear: `mechanics.growth_law` = \"linear\" is not one of its names (allowed: \"constant\" | \"none\")"
        );
        assert_eq!(
            parse_set("time.dt_hours").unwrap_err().to_string(),
            "--set `time.dt_hours`: expected KEY=VALUE, e.g. time.dt_hours=0.5"
        );
        assert!(parse_set("=1").is_err());
        assert_eq!(
            parse_at("x:cells.k_g=1").unwrap_err().to_string(),
            "--at `x:cells.k_g=1`: the day `x` is not a finite number"
        );
        let e = apply(&d, &sets(&["time=1"])).unwrap_err();
        assert_eq!(e.kind, SetErrorKind::UnknownKey("time".into()));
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
                matches!(e.kind, SetErrorKind::NotAValue { .. }),
                "{bad:?}: {e}"
            );
            assert!(e.to_string().contains("is not a TOML value"), "{e}");
        }
        assert_eq!(toml_value("1e-7"), Some(toml::Value::Float(1e-7)));
        assert_eq!(
            toml_value("\"a # b\""),
            Some(toml::Value::String("a # b".into()))
        );
        assert_eq!(toml_value("none"), Some(toml::Value::String("none".into())));
    }

    /// One value, one spelling: a key given twice is refused with both, whatever the values.
    #[test]
    fn a_key_given_twice_names_both() {
        let d = Params::default();
        let e = apply(&d, &sets(&["cells.k_g=1e-6", " cells.k_g =2e-6"])).unwrap_err();
        assert_eq!(
            e.to_string(),
            "--set cells.k_g=2e-6: `cells.k_g` is given twice, as --set cells.k_g=1e-6 and as --set cells.k_g=2e-6: give it once"
        );
        for pair in [
            ["7:cells.k_g=1e-6", "7.0:cells.k_g=1e-6"],
            ["0:cells.k_g=1e-6", "-0:cells.k_g=2e-6"],
        ] {
            let ats: Vec<Set> = pair.iter().map(|a| parse_at(a).unwrap()).collect();
            assert!(
                matches!(apply(&d, &ats).unwrap_err().kind, SetErrorKind::Twice(_)),
                "{pair:?}"
            );
        }
        // A --set and an --at of one key are two values at two times.
        let mut both = sets(&["cells.k_g=1e-6"]);
        both.push(parse_at("7:cells.k_g=1e-7").unwrap());
        let p = apply(&d, &both).unwrap();
        assert_eq!(p.cells.k_g, 1e-6);
        assert_eq!(p.protocol.len(), 1);
    }

    /// An `--at` that makes a step of the preset's own invalid is blamed on that step.
    #[test]
    fn a_step_the_ats_break_is_named() {
        let mut d = Params::default();
        crate::model::protocol::add_step(
            &mut d.protocol,
            20.0,
            [("cells.k_g".to_string(), toml::Value::Float(1e-7))],
        );
        // From day 1, Δt = 10 days: the boundaries are days 1, 11, 21 and the end, 30.
        let sets = [parse_at("1:time.dt_hours=240").unwrap()];
        assert_eq!(apply(&d, &sets).unwrap().protocol.len(), 2);
        // A step of the preset's at day 29.5 would meet its first boundary at day 31.
        crate::model::protocol::add_step(
            &mut d.protocol,
            29.5,
            [("cells.beta".to_string(), toml::Value::Float(1e-6))],
        );
        d.validate().unwrap();
        let e = apply(&d, &sets).unwrap_err();
        assert_eq!(e.origin, Origin::ProtocolStep(3), "{e}");
        assert!(e.to_string().starts_with("protocol step 3: "), "{e}");
        assert!(e.to_string().contains("would never apply"), "{e}");
    }

    /// An `--at` error names the `--at`, whatever is wrong with it.
    #[test]
    fn at_errors_name_the_flag() {
        let d = Params::default();
        let at = |a: &str| apply(&d, &[parse_at(a).unwrap()]).unwrap_err();
        let e = at("7:domain.elements=20");
        assert_eq!(
            e.origin,
            Origin::Flag {
                flag: "--at",
                text: "7:domain.elements=20".into()
            }
        );
        assert!(matches!(e.kind, SetErrorKind::NotDuringRun(_)), "{e}");
        let e = at("40:cells.k_g=1e-7");
        assert!(e.to_string().starts_with("--at 40:cells.k_g=1e-7: "), "{e}");
        assert!(e.to_string().contains("time.end_days"), "{e}");
        let e = at("7:cells.k_g=-1");
        assert!(matches!(e.kind, SetErrorKind::OutOfRange { .. }), "{e}");
    }
}
