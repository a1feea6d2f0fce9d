//! Share strings: a screen of the explorer as a short text that another explorer, or
//! `snapshot`, rebuilds exactly. The engine is deterministic (the same preset and changes
//! give the same bits), so a string carries what was chosen, never what was computed.
//!
//! A string is [`PREFIX`] and then the base64url (without padding) of the deflated TOML of
//! a [`Share`]: the preset (a builtin's name with the start of the SHA-256 of its text, or
//! a preset file's whole text, so that it opens anywhere), the session's `--set` / `--at`
//! changes, the what-ifs and the protocol, the compared run, the lesson and its scene, the
//! day and the cursor, the view, the field, the probe and the locked ranges. A string of
//! another format version, one whose builtin preset or lesson has changed since, or a
//! damaged one is refused with the reason ([`ShareError`]).

use super::event::Speed;
use crate::lesson::{self, FIELD_NAMES, Lesson};
use crate::model::Params;
use crate::model::overrides::{self, Set};
use crate::model::params::ProtocolStep;
use crate::model::schema::Key;
use crate::presets::{self, Preset};
use crate::sim::Field;
use base64::Engine as _;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The start of every share string of this format: `pmx`, the format's version, `:`.
pub const PREFIX: &str = "pmx1:";

/// The format version [`PREFIX`] names.
pub const VERSION: u32 = 1;

/// The hexadecimal digits of a builtin's SHA-256 a string carries (64 bits: enough to tell
/// that a builtin has changed, short enough for a string under 300 characters).
const SHA_DIGITS: usize = 16;

/// The most bytes a string's TOML may inflate to (a preset or lesson file is a few kB).
const MAX_TOML: usize = 1 << 20;

/// Why a share string cannot be opened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("share string: {0}")]
pub struct ShareError(pub String);

fn err(text: impl Into<String>) -> ShareError {
    ShareError(text.into())
}

/// A preset or a lesson as a string carries it: a builtin by its name and the start of the
/// SHA-256 of its text, or a file by its name and whole text.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// The builtin's name, or the file's (its stem).
    pub name: String,
    /// A builtin: the first hexadecimal digits of the SHA-256 of its text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sha: Option<String>,
    /// A file: its whole text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
}

/// A colour range locked on the heatmap (`L`), in the screen's units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Locked {
    /// The field, by its `--field` name.
    pub field: String,
    /// The range's bottom and top.
    pub lo: f64,
    /// The range's top.
    pub hi: f64,
}

/// A screen of the explorer as a share string holds it (its TOML form).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Share {
    /// The run's newest day (none while a broadcasting explorer runs: its followers run
    /// along instead of going to a day).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    /// The time cursor's day (none: live, the newest state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cursor: Option<f64>,
    /// The run was running (a broadcast): a follower runs too.
    #[serde(default, skip_serializing_if = "is_false")]
    pub running: bool,
    /// Index into [`Speed::LADDER`].
    pub speed: usize,
    /// The heatmap's field, by its `--field` name.
    pub field: String,
    /// The left panel shows the profiles (else the probe over time).
    #[serde(default, skip_serializing_if = "is_false")]
    pub profiles: bool,
    /// The strips' probe as a node of the remembered rows (none: the solver's, at L/2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probe: Option<usize>,
    /// The heatmap on a log scale.
    #[serde(default, skip_serializing_if = "is_false")]
    pub log: bool,
    /// The four fractions on one axis.
    #[serde(default, skip_serializing_if = "is_false")]
    pub shared_axis: bool,
    /// Two runs on independent scales.
    #[serde(default, skip_serializing_if = "is_false")]
    pub independent: bool,
    /// Two runs with room for one heatmap: B's shown.
    #[serde(default, skip_serializing_if = "is_false")]
    pub show_b: bool,
    /// The session's `--set` and `--at` changes, as typed (`KEY=VALUE`, `DAY:KEY=VALUE`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sets: Vec<String>,
    /// The what-ifs over the preset with those changes: `KEY=VALUE`, in the file's units,
    /// every digit kept.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub changes: Vec<String>,
    /// The lesson's scene shown, from 1 (0: no lesson).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub scene: usize,
    /// A question scene shown answered.
    #[serde(default, skip_serializing_if = "is_false")]
    pub revealed: bool,
    /// The line the header shows (a broadcast only: what the broadcaster's user last did,
    /// or an error), and whether it is an error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// [`Share::message`] is an error.
    #[serde(default, skip_serializing_if = "is_false")]
    pub error: bool,
    /// The colour ranges locked on the heatmap.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub locked: Vec<Locked>,
    /// The preset.
    pub preset: Source,
    /// The compared run's preset (the session's changes apply to it too).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compare: Option<Source>,
    /// The lesson stepped through.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lesson: Option<Source>,
    /// The run's protocol, when it is not the preset's with the changes (`a` adds steps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub protocol: Option<Vec<ProtocolStep>>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// A share string opened: the run, the lesson and the screen it describes, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Opened {
    /// The preset.
    pub preset: Preset,
    /// The session's changes.
    pub sets: Vec<Set>,
    /// The parameters the run runs (the preset's with the changes, the what-ifs and the
    /// protocol).
    pub params: Params,
    /// The compared run's preset.
    pub compare: Option<Preset>,
    /// The lesson, the index of its scene and whether a question scene is answered.
    pub lesson: Option<(Lesson, usize, bool)>,
    /// The screen: the day, the cursor, the view, the field, the probe, the ranges.
    pub share: Share,
    /// The field ([`Share::field`]).
    pub field: Field,
}

/// The first 16 hexadecimal digits (64 bits) of the SHA-256 of `text`.
pub fn sha_of(text: &str) -> String {
    let digest = Sha256::digest(text.as_bytes());
    digest
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect::<String>()
        .chars()
        .take(SHA_DIGITS)
        .collect()
}

/// `share` as a string: [`PREFIX`] and the base64url of its deflated TOML.
pub fn encode(share: &Share) -> String {
    let toml = toml::to_string(share).expect("a share serialises as TOML");
    let packed = miniz_oxide::deflate::compress_to_vec(toml.as_bytes(), 10);
    format!(
        "{PREFIX}{}",
        base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(packed)
    )
}

/// The [`Share`] a string holds; a string of another version or a damaged one is refused
/// with the reason.
pub fn decode(text: &str) -> Result<Share, ShareError> {
    let text = text.trim();
    let Some(rest) = text.strip_prefix("pmx") else {
        return Err(err(format!(
            "`{}` is not a share string (those start with {PREFIX})",
            shorten(text)
        )));
    };
    let Some((version, body)) = rest.split_once(':') else {
        return Err(err(format!(
            "no `:` after `pmx`: not a share string (those start with {PREFIX})"
        )));
    };
    match version.parse::<u32>() {
        Ok(VERSION) => {}
        Ok(v) => {
            return Err(err(format!(
                "a string of format version {v}: this poromix reads version {VERSION} ({PREFIX})"
            )));
        }
        Err(_) => {
            return Err(err(format!(
                "`pmx{}:` is not a format version (this poromix reads {PREFIX})",
                shorten(version)
            )));
        }
    }
    let packed = base64::engine::general_purpose::URL_SAFE_NO_PAD
        .decode(body)
        .map_err(|e| {
            err(format!(
                "damaged: {e} (a share string is letters, digits, - and _ after {PREFIX})"
            ))
        })?;
    let toml = miniz_oxide::inflate::decompress_to_vec_with_limit(&packed, MAX_TOML)
        .map_err(|_| err("damaged: its data does not unpack (cut short, or changed)"))?;
    let toml = String::from_utf8(toml).map_err(|_| err("damaged: its data is not text"))?;
    toml::from_str(&toml).map_err(|e| err(format!("damaged: {}", e.message())))
}

/// The first 40 characters of `text`, for a message.
fn shorten(text: &str) -> String {
    let mut s: String = text.chars().take(40).collect();
    if text.chars().count() > 40 {
        s.push('…');
    }
    s
}

/// The field called `name` (a `--field` name).
pub(crate) fn field_named(name: &str) -> Result<Field, ShareError> {
    FIELD_NAMES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, f)| *f)
        .ok_or_else(|| {
            let names: Vec<&str> = FIELD_NAMES.iter().map(|(n, _)| *n).collect();
            err(format!(
                "`field`: \"{name}\" is not a field (allowed: {})",
                names.join(", ")
            ))
        })
}

/// The builtin text `name` of `builtins`, checked against the string's `sha`.
fn builtin_text<'a>(
    what: &str,
    name: &str,
    sha: &str,
    builtins: &'a [(&'a str, &'a str)],
) -> Result<&'a str, ShareError> {
    let Some((_, text)) = builtins.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = builtins.iter().map(|(n, _)| *n).collect();
        return Err(err(format!(
            "it names the builtin {what} {name}, which this poromix does not have (its {what}s: {})",
            names.join(", ")
        )));
    };
    let here = sha_of(text);
    if here != sha {
        return Err(err(format!(
            "the builtin {what} {name} has changed since the string was made (the SHA-256 of its text starts {here} here, {sha} in the string): open it with the poromix that made it"
        )));
    }
    Ok(text)
}

/// Refuses a name or line with a control character: it would reach the terminal as one.
fn printable<'a>(what: &str, text: &'a str) -> Result<&'a str, ShareError> {
    if text.chars().any(char::is_control) {
        return Err(err(format!(
            "damaged: its {what} holds a control character"
        )));
    }
    Ok(text)
}

/// The preset `src` carries.
fn preset_of(src: &Source) -> Result<Preset, ShareError> {
    printable("preset's name", &src.name)?;
    match (&src.sha, &src.text) {
        (Some(sha), None) => {
            let text = builtin_text("preset", &src.name, sha, presets::BUILTIN)?;
            presets::parse(text, &format!("builtin:{}", src.name)).map_err(|e| err(e.to_string()))
        }
        (None, Some(text)) => {
            let mut p = presets::parse(text, &format!("share string: preset {}", src.name))
                .map_err(|e| err(e.to_string()))?;
            printable("preset's description", &p.description)?;
            p.name.clone_from(&src.name);
            Ok(p)
        }
        _ => Err(err(format!(
            "damaged: the preset {} has neither a builtin's SHA-256 nor a file's text",
            src.name
        ))),
    }
}

/// The lesson `src` carries (a file's presets must be builtins: the string carries the
/// lesson's text, not the files beside it).
fn lesson_of(src: &Source) -> Result<Lesson, ShareError> {
    printable("lesson's name", &src.name)?;
    match (&src.sha, &src.text) {
        (Some(sha), None) => {
            let text = builtin_text("lesson", &src.name, sha, lesson::BUILTIN)?;
            lesson::parse(text, &format!("builtin:{}", src.name), None)
                .map_err(|e| err(e.to_string()))
        }
        (None, Some(text)) => {
            let mut l = lesson::parse(text, &format!("share string: lesson {}", src.name), None)
                .map_err(|e| err(e.to_string()))?;
            // What the screen shows of it: no control character but the lines' breaks.
            printable("lesson's title", &l.title)?;
            for scene in &l.scenes {
                printable("scene's title", &scene.title)?;
                for text in std::iter::once(&scene.caption).chain(&scene.ask) {
                    printable("scene's caption", &text.replace('\n', " "))?;
                }
                printable("scene preset's description", &scene.preset.description)?;
            }
            l.name.clone_from(&src.name);
            Ok(l)
        }
        _ => Err(err(format!(
            "damaged: the lesson {} has neither a builtin's SHA-256 nor a file's text",
            src.name
        ))),
    }
}

/// The session's changes as typed (`KEY=VALUE` or `DAY:KEY=VALUE`).
fn sets_of(texts: &[String]) -> Result<Vec<Set>, ShareError> {
    texts
        .iter()
        .map(|t| {
            let is_at = t.split_once('=').is_some_and(|(k, _)| k.contains(':'));
            if is_at {
                overrides::parse_at(t)
            } else {
                overrides::parse_set(t)
            }
            .map_err(|e| err(e.to_string()))
        })
        .collect()
}

/// Opens `share`: its preset, lesson and compared run found and checked, its parameters
/// made, its screen checked.
pub fn open(share: Share) -> Result<Opened, ShareError> {
    if let Some(m) = &share.message {
        printable("header line", m)?;
    }
    let preset = preset_of(&share.preset)?;
    let sets = sets_of(&share.sets)?;
    let lesson = match &share.lesson {
        Some(src) => {
            let l = lesson_of(src)?;
            let n = l.scenes.len();
            if !(1..=n).contains(&share.scene) {
                return Err(err(format!(
                    "`scene` {}: out of range (allowed: 1 ..= {n}, the scenes of {})",
                    share.scene, l.name
                )));
            }
            Some((l, share.scene - 1, share.revealed))
        }
        None => None,
    };
    let compare = share.compare.as_ref().map(preset_of).transpose()?;
    let base = overrides::apply(&preset.params, &sets).map_err(|e| err(e.to_string()))?;
    let changes = sets_of(&share.changes)?;
    let mut params = overrides::apply(&base, &changes).map_err(|e| err(e.to_string()))?;
    if let Some(steps) = &share.protocol {
        params.protocol.clone_from(steps);
    }
    params.validate().map_err(|e| err(e.to_string()))?;
    let field = field_named(&share.field)?;
    if share.speed >= Speed::LADDER.len() {
        return Err(err(format!(
            "`speed` {}: out of range (allowed: 0 ..= {})",
            share.speed,
            Speed::LADDER.len() - 1
        )));
    }
    let end = params.time.end_days;
    for (what, day) in [("t", share.t), ("cursor", share.cursor)] {
        if let Some(d) = day
            && !(d.is_finite() && (0.0..=end).contains(&d))
        {
            return Err(err(format!(
                "`{what}` {d}: out of range (allowed: 0 ..= time.end_days = {end})"
            )));
        }
    }
    // The probe is a node of the remembered rows (at most HISTORY_ROW_NODES of them).
    let nodes = (params.domain.elements + 1).min(crate::sim::cost::HISTORY_ROW_NODES);
    if let Some(j) = share.probe
        && j >= nodes
    {
        return Err(err(format!(
            "`probe` {j}: out of range (allowed: 0 ..= {}, the nodes the explorer keeps)",
            nodes - 1
        )));
    }
    for l in &share.locked {
        field_named(&l.field)?;
        if !(l.lo.is_finite() && l.hi.is_finite() && l.lo < l.hi) {
            return Err(err(format!(
                "`locked` {}: {} to {} is not a range (the bottom below the top)",
                l.field, l.lo, l.hi
            )));
        }
    }
    Ok(Opened {
        preset,
        sets,
        params,
        compare,
        lesson,
        share,
        field,
    })
}

/// A share string's [`Share`], opened ([`decode`], then [`open`]).
pub fn open_text(text: &str) -> Result<Opened, ShareError> {
    open(decode(text)?)
}

/// How `src` is carried: by name and SHA-256 when it is the builtin `name` of `builtins`
/// unchanged, else by its `text`.
pub(crate) fn source(name: &str, text: String, builtins: &[(&str, &str)]) -> Source {
    match builtins.iter().find(|(n, t)| *n == name && *t == text) {
        Some((_, t)) => Source {
            name: name.to_string(),
            sha: Some(sha_of(t)),
            text: None,
        },
        None => Source {
            name: name.to_string(),
            sha: None,
            text: Some(text),
        },
    }
}

/// How a preset is carried: a builtin by name when it is one unchanged, else its TOML.
pub(crate) fn preset_source(p: &Preset) -> Source {
    if presets::builtin(&p.name).is_some_and(|b| b == *p)
        && let Some((_, text)) = presets::BUILTIN.iter().find(|(n, _)| *n == p.name)
    {
        return source(&p.name, (*text).to_string(), presets::BUILTIN);
    }
    Source {
        name: p.name.clone(),
        sha: None,
        text: Some(p.to_toml().expect("a preset serialises as TOML")),
    }
}

/// The keys whose values `now` changes from `before`, as `KEY=VALUE` in the file's units
/// with every digit (the protocol aside).
pub(crate) fn changed_keys(before: &Params, now: &Params) -> Vec<String> {
    Key::all()
        .filter(|&k| before.get(k) != now.get(k))
        .map(|k| format!("{}={}", k.name(), now.get(k).text()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::explorer::app::{App, Options};
    use crate::lesson::View;
    use proptest::prelude::*;

    fn app_of(name: &str) -> App {
        App::new(presets::builtin(name).unwrap(), Options::default())
    }

    #[test]
    fn a_builtin_screen_with_a_change_fits_in_300_characters_and_opens_as_it_was() {
        let mut app = app_of("static-ic1-kg2-csat");
        app.params.cells.k_g = 2.5e-6;
        app.field = Field::PhiN;
        app.view = View::Profiles;
        app.display.cursor = Some(3.25);
        app.lock_range(Field::PhiN, 0.0, 20.0).unwrap();
        let share = app.share(false);
        let text = encode(&share);
        assert!(
            text.starts_with(PREFIX) && text.len() < 300,
            "{} chars: {text}",
            text.len()
        );
        let o = open_text(&text).unwrap();
        assert_eq!(o.share, share);
        assert_eq!(o.params, app.params);
        assert_eq!(o.preset, app.preset);
        let mut other = app_of("perfused-ic2-kg1-cthr");
        other.set_up_share(&o);
        assert_eq!(other.share(false), share, "the same screen again");
        assert_eq!((other.field, other.view), (Field::PhiN, View::Profiles));
        assert_eq!(other.run_to, Some(0.0));
    }

    #[test]
    fn a_lesson_scene_a_compared_run_and_a_file_preset_travel_whole() {
        let lesson = lesson::builtin("perfused-vs-static").unwrap();
        let mut app = App::new(
            lesson.scenes[0].preset.clone(),
            Options {
                lesson: Some(lesson),
                scene: 1,
                ..Options::default()
            },
        );
        let share = app.share(false);
        assert_eq!(share.scene, 2);
        let o = open_text(&encode(&share)).unwrap();
        assert_eq!(
            o.lesson.as_ref().map(|(l, k, _)| (l.name.as_str(), *k)),
            Some(("perfused-vs-static", 1))
        );
        assert_eq!(o.compare, app.compare.as_ref().map(|c| c.preset.clone()));
        assert_eq!(o.params, app.params);
        // A preset that is no builtin: its whole text, its name kept.
        app.preset.name = "my-preset".into();
        app.preset.params.cells.k_g = 3e-6;
        app.params = app.session_params();
        let s = app.share(false);
        assert!(s.preset.text.is_some() && s.preset.sha.is_none());
        let o = open_text(&encode(&s)).unwrap();
        assert_eq!(o.preset, app.preset);
        assert_eq!(o.params, app.params);
    }

    #[test]
    fn a_protocol_added_while_running_travels_with_every_digit() {
        let mut app = app_of("static-ic1-kg1-csat");
        let mut set = std::collections::BTreeMap::new();
        set.insert(
            "culture.c_ext".to_string(),
            toml::Value::Float(1.0 / 3.0 * 1e-5),
        );
        app.params.protocol.push(ProtocolStep { day: 7.125, set });
        let o = open_text(&encode(&app.share(false))).unwrap();
        assert_eq!(o.params, app.params);
    }

    #[test]
    fn other_versions_changed_builtins_and_damage_are_refused_with_the_reason() {
        let app = app_of("static-ic1-kg2-csat");
        let good = encode(&app.share(false));
        let e = decode(&good.replacen("pmx1:", "pmx2:", 1)).unwrap_err();
        assert!(e.to_string().contains("format version 2"), "{e}");
        let e = decode("hello").unwrap_err();
        assert!(e.to_string().contains("not a share string"), "{e}");
        let e = decode("pmx1:!!!").unwrap_err();
        assert!(e.to_string().contains("damaged"), "{e}");
        let mut cut = good.clone();
        cut.truncate(good.len() - 6);
        assert!(decode(&cut).is_err());
        let mut changed = app.share(false);
        changed.preset.sha = Some("0123456789abcdef".into());
        let e = open_text(&encode(&changed)).unwrap_err();
        assert!(
            e.to_string()
                .contains("has changed since the string was made"),
            "{e}"
        );
        changed.preset = Source {
            name: "no-such-preset".into(),
            sha: Some("0".into()),
            text: None,
        };
        let e = open_text(&encode(&changed)).unwrap_err();
        assert!(e.to_string().contains("does not have"), "{e}");
        let mut late = app.share(false);
        late.t = Some(1e9);
        let e = open_text(&encode(&late)).unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        let mut far = app.share(false);
        far.probe = Some(101);
        let e = open_text(&encode(&far)).unwrap_err();
        assert!(e.to_string().contains("`probe` 101: out of range"), "{e}");
        far.probe = Some(100);
        assert!(open_text(&encode(&far)).is_ok());
        // Nothing that would reach the terminal as a control sequence.
        let mut hostile = app.share(true);
        hostile.message = Some("hi \x1b[2J".into());
        let e = open_text(&encode(&hostile)).unwrap_err();
        assert!(e.to_string().contains("control character"), "{e}");
        let mut hostile = app.share(false);
        hostile.preset.name = "a\x07".into();
        assert!(open_text(&encode(&hostile)).is_err());
        // A lesson file whose title holds an escape (TOML's \u001b).
        let text = lesson::BUILTIN[0]
            .1
            .replacen("title = \"", "title = \"\\u001b[2J", 1);
        assert!(
            lesson::parse(&text, "x.toml", None).is_ok(),
            "the file itself reads"
        );
        let mut hostile = app.share(false);
        hostile.lesson = Some(Source {
            name: "x".into(),
            sha: None,
            text: Some(text),
        });
        hostile.scene = 1;
        let e = open_text(&encode(&hostile)).unwrap_err();
        assert!(e.to_string().contains("control character"), "{e}");
    }

    proptest! {
        /// Random bytes, random text after the prefix, and a good string with one
        /// character changed: an error or a screen, never a panic.
        #[test]
        fn no_string_makes_it_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400), at in 0usize..200, c in any::<char>()) {
            let _ = open_text(&String::from_utf8_lossy(&bytes));
            let body = base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(&bytes);
            let _ = open_text(&format!("{PREFIX}{body}"));
            let packed = miniz_oxide::deflate::compress_to_vec(&bytes, 6);
            let _ = open_text(&format!("{PREFIX}{}", base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(packed)));
            let good = encode(&app_of("static-ic1-kg2-csat").share(false));
            let mut chars: Vec<char> = good.chars().collect();
            let i = at % chars.len();
            chars[i] = c;
            let _ = open_text(&chars.into_iter().collect::<String>());
        }
    }
}
