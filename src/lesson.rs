//! Lessons: a TOML file of scenes a lecturer prepares a class with. A scene is a preset
//! (or a what-if of one), the view and the heatmap's field, the day the run goes to and
//! pauses at, and a caption of a few paragraphs ([`paragraphs`]). `explore --lesson` steps
//! through them (`PageDown`/`>` next, `PageUp`/`<` previous), `snapshot --lesson FILE
//! --scene K` draws one headless. The lessons in `lessons/` are embedded in the binary and loadable by name.
//!
//! ```toml
//! title = "The isotropy front"
//!
//! [[scene]]
//! title = "Day 0: seeded"
//! preset = "static-ic1-kg2-csat"
//! field = "xi"
//! view = "probe"
//! day = 0
//! caption = "Cells are seeded evenly; the construct is isotropic everywhere."
//! ```
//!
//! A lesson is validated like a preset: every error names the file, the line and column,
//! and the key.

use crate::model::overrides::{self, Set};
use crate::model::params::ProtocolStep;
use crate::model::statement::{
    self, Claim, Place, Quantity, RunOf, Statement, StatementError, Verdict,
};
use crate::presets::{self, Preset, PresetError, line_column};
use crate::sim::Field;
use crate::study::statements;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// What the explorer's left panel shows in a scene (on wide screens both show, beside the
/// heatmap).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// The probe at x = L/2 over time.
    Probe,
    /// Profiles over x at the cursor's time.
    Profiles,
}

/// The lessons shipped in `lessons/`, embedded: (name, TOML text).
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "isotropy-front",
        include_str!("../lessons/isotropy-front.toml"),
    ),
    (
        "perfused-vs-static",
        include_str!("../lessons/perfused-vs-static.toml"),
    ),
    (
        "when-to-perfuse",
        include_str!("../lessons/when-to-perfuse.toml"),
    ),
];

/// The most rows a caption may take in the caption panel of an 80-column screen (78
/// columns inside its border, wrapped by words): the panel shows them all at 80×24.
pub(crate) const CAPTION_ROWS: usize = 6;
/// The width a caption is measured at for [`CAPTION_ROWS`]: an 80-column screen's caption
/// panel inside its border.
pub(crate) const CAPTION_WIDTH: u16 = 78;
/// The most characters a caption may have.
pub(crate) const CAPTION_CHARS: usize = 600;
/// The most scenes a lesson may have.
pub(crate) const MAX_SCENES: usize = 100;

/// A caption as the lesson file has it, as paragraphs: a blank line between two, the
/// lines of one joined by a space (a file may wrap its text where it likes); one line
/// each, without the spaces around them.
pub fn paragraphs(text: &str) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut current: Vec<&str> = Vec::new();
    for line in text.lines().map(str::trim).chain([""]) {
        if line.is_empty() {
            if !current.is_empty() {
                out.push(current.join(" "));
                current.clear();
            }
        } else {
            current.push(line);
        }
    }
    out.join("\n")
}

/// Rows the paragraphs of `text` (one a line) take wrapped by words at `width` columns, as
/// the explorer's caption panel wraps them (ratatui's word wrap with trimming, which a test
/// holds it to): words fill a row, one space apart, while they fit; a word wider than a row
/// is broken across rows; the spaces at a break are dropped. Widths are display widths.
/// Text of wide characters (CJK) can count a row more than ratatui draws (it fits a wide
/// word without its space at the end of a row): a caption is then refused a little early.
pub(crate) fn caption_rows(text: &str, width: u16) -> usize {
    use unicode_width::UnicodeWidthStr as _;
    let width = usize::from(width.max(1));
    let mut rows = 0;
    for line in text.lines() {
        // The row being filled: its width, or None before its first word.
        let mut filled: Option<usize> = None;
        rows += 1;
        for word in line.split_whitespace() {
            let w = word.width();
            match filled {
                Some(f) if f + 1 + w <= width => filled = Some(f + 1 + w),
                Some(_) => {
                    rows += 1;
                    filled = Some(0);
                    let (extra, rest) = broken(w, width);
                    rows += extra;
                    filled = filled.map(|_| rest);
                }
                None => {
                    let (extra, rest) = broken(w, width);
                    rows += extra;
                    filled = Some(rest);
                }
            }
        }
    }
    rows
}

/// A word of width `w` on rows of `width`: the rows it fills whole before its last
/// (a word wider than a row is broken across rows) and the width of that last one.
fn broken(w: usize, width: usize) -> (usize, usize) {
    if w <= width {
        (0, w)
    } else {
        let extra = (w - 1) / width;
        (extra, w - extra * width)
    }
}

/// A lesson: its title and its scenes, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Lesson {
    /// The lesson's name (a builtin's name, or the file stem).
    pub name: String,
    /// Its title, shown over every caption.
    pub title: String,
    /// The scenes, at least one.
    pub scenes: Vec<Scene>,
    /// The text it was read from (a share string carries a lesson file's whole).
    pub text: String,
}

/// One scene of a [`Lesson`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// A short heading.
    pub title: String,
    /// The preset it runs.
    pub preset: Preset,
    /// Changes to the preset (a what-if scene), as `--set` would give them.
    pub sets: Vec<Set>,
    /// The run it is compared with, if any (the compare view).
    pub compare: Option<Preset>,
    /// What the left panel shows.
    pub view: View,
    /// The heatmap's field.
    pub field: Field,
    /// The day the run goes to and pauses at (the first step at or after it).
    pub day: f64,
    /// What the lecturer says about it: a few lines.
    pub caption: String,
    /// A question put before the run is shown (predict, then reveal): the scene opens
    /// paused at t = 0 with it, and `PageDown` runs to the day and shows the caption.
    pub ask: Option<String>,
    /// The caption's statements about the run, checked by `poromix check --lesson`
    /// (`[[scene.expect]]`, [`crate::model::statement`]).
    pub expect: Vec<Statement>,
    /// The heatmap's colour ranges locked by the scene, per field, in the model's units
    /// (fractions, g/cm³, dyne/cm², r/r̄): the same map on every screen. `range = [lo, hi]`
    /// is the scene's field's; `range = { c = [lo, hi], phi_n = [lo, hi] }` names fields.
    pub range: Vec<(Field, (f64, f64))>,
}

/// The file's form.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LessonFile {
    #[serde(default)]
    title: String,
    #[serde(default)]
    scene: Vec<SceneFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    #[serde(default)]
    title: String,
    preset: Spanned<String>,
    #[serde(default)]
    set: Option<Spanned<toml::Table>>,
    #[serde(default)]
    compare: Option<Spanned<String>>,
    #[serde(default)]
    view: Option<Spanned<String>>,
    #[serde(default)]
    field: Option<Spanned<String>>,
    day: Spanned<f64>,
    caption: Spanned<String>,
    #[serde(default)]
    ask: Option<Spanned<String>>,
    #[serde(default)]
    protocol: Option<Spanned<Vec<ProtocolStep>>>,
    #[serde(default)]
    compare_protocol: Option<Spanned<Vec<ProtocolStep>>>,
    #[serde(default)]
    expect: Vec<ExpectFile>,
    #[serde(default)]
    range: Option<Spanned<toml::Value>>,
}

/// A `[[scene.expect]]` table: each value is read by hand, so that a wrong one is named by
/// its key with what is allowed.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExpectFile {
    what: Spanned<toml::Value>,
    #[serde(rename = "where", default)]
    place: Option<Spanned<toml::Value>>,
    from_day: Spanned<toml::Value>,
    to_day: Spanned<toml::Value>,
    is: Spanned<toml::Value>,
    #[serde(default)]
    value: Option<Spanned<toml::Value>>,
    #[serde(default)]
    run: Option<Spanned<toml::Value>>,
}

/// The names a scene's `field` takes (those of the CSV columns and `--field`).
pub(crate) const FIELD_NAMES: [(&str, Field); 9] = [
    ("xi", Field::Xi),
    ("r", Field::R),
    ("p", Field::P),
    ("c", Field::C),
    ("phi_n", Field::PhiN),
    ("phi_v", Field::PhiV),
    ("phi_q", Field::PhiQ),
    ("phi_ecm", Field::PhiEcm),
    ("growth", Field::Growth),
];

/// A field's name in a lesson file.
pub fn field_name(field: Field) -> &'static str {
    FIELD_NAMES
        .iter()
        .find(|(_, f)| *f == field)
        .map_or("xi", |(n, _)| n)
}

/// The embedded lesson `name`.
pub fn builtin(name: &str) -> Option<Lesson> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(n, text)| {
        parse(text, &format!("builtin:{n}"), None).expect("embedded lessons are valid")
    })
}

/// A builtin lesson by name, or else a lesson file by path (its presets may be files
/// next to it).
pub fn load(name_or_path: &str) -> Result<Lesson, PresetError> {
    if let Some(l) = builtin(name_or_path) {
        return Ok(l);
    }
    let path = Path::new(name_or_path);
    let text = presets::read_preset_file(path).map_err(|e| PresetError {
        source: name_or_path.to_string(),
        line: None,
        column: None,
        key: None,
        message: if name_or_path.ends_with(".toml") || name_or_path.contains('/') {
            format!("cannot read the lesson: {e}")
        } else {
            let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
            format!("no such lesson or file (the lessons: {})", names.join(", "))
        },
    })?;
    parse(&text, name_or_path, path.parent())
}

/// Parses and validates lesson text; `source` names it in errors, `dir` is where preset
/// files it names are looked for (`None`: builtin presets only).
pub fn parse(text: &str, source: &str, dir: Option<&Path>) -> Result<Lesson, PresetError> {
    let error = |offset: Option<usize>, key: &str, message: String| {
        let (line, column) = offset.map(|o| line_column(text, o)).unzip();
        PresetError {
            source: source.to_string(),
            line,
            column,
            key: (!key.is_empty()).then(|| key.to_string()),
            message: if key.is_empty() {
                message
            } else {
                format!("`{key}`: {message}")
            },
        }
    };
    let file: LessonFile = toml::from_str(text).map_err(|e| {
        let at = e.span().map(|s| s.start);
        // A value of the wrong shape is named by its key with the shape it takes; any other
        // error by the key it is at, with what the reader said.
        match at.and_then(|o| presets::wrong_shape(text, o, presets::lesson_shape)) {
            Some((key, said)) => error(at, &key, said),
            None => error(
                at,
                &at.and_then(|o| presets::shape_key_at(text, o))
                    .unwrap_or_default(),
                e.message().trim().replace('\n', " "),
            ),
        }
    })?;
    if file.scene.is_empty() {
        return Err(error(
            None,
            "scene",
            "a lesson needs at least one [[scene]] (preset, day, caption)".into(),
        ));
    }
    if file.scene.len() > MAX_SCENES {
        return Err(error(
            None,
            "scene",
            format!(
                "{} scenes, more than the {MAX_SCENES} a lesson may have",
                file.scene.len()
            ),
        ));
    }
    let resolve = |name: &Spanned<String>, key: &str| -> Result<Preset, PresetError> {
        let at = Some(name.span().start);
        let by_name = presets::builtin(name.get_ref());
        match (by_name, dir) {
            (Some(p), _) => Ok(p),
            (None, Some(dir)) if name.get_ref().ends_with(".toml") => {
                presets::load(&dir.join(name.get_ref()).to_string_lossy())
                    .map_err(|e| error(at, key, e.to_string()))
            }
            (None, _) => Err(error(
                at,
                key,
                match presets::suggest_preset(name.get_ref()) {
                    Some(best) => format!(
                        "no preset `{}`; did you mean `{best}`? (`poromix list` shows them)",
                        name.get_ref()
                    ),
                    None => format!(
                        "no preset `{}` (a builtin name, or a .toml file next to the lesson)",
                        name.get_ref()
                    ),
                },
            )),
        }
    };
    let mut scenes = Vec::new();
    for (i, s) in file.scene.into_iter().enumerate() {
        let k = i + 1;
        let key = |name: &str| format!("scene.{k}.{name}");
        let mut preset = resolve(&s.preset, &key("preset"))?;
        let mut sets = Vec::new();
        if let Some(table) = &s.set {
            let at = Some(table.span().start);
            let flat = crate::model::params::flatten_dotted(table.get_ref().clone())
                .map_err(|e| error(at, &key("set"), e.to_string()))?;
            for (name, value) in flat {
                sets.push(Set {
                    key: name,
                    value: value.to_string(),
                    day: None,
                });
            }
            overrides::apply_for_scene(&preset.params, &sets, k)
                .map_err(|e| error(at, &key("set"), e.detail()))?;
        }
        // A protocol of the scene's own ([[protocol]]'s form): the preset's is replaced.
        let with_protocol = |preset: &mut Preset,
                             steps: &Option<Spanned<Vec<ProtocolStep>>>,
                             name: &str|
         -> Result<(), PresetError> {
            let Some(steps) = steps else {
                return Ok(());
            };
            preset.params.protocol = steps.get_ref().clone();
            // Named for its protocol: two runs of one preset told apart in the header.
            let days: Vec<String> = steps.get_ref().iter().map(|s| s.day.to_string()).collect();
            preset.name = format!("{} @ day {}", preset.name, days.join(", "));
            preset.params.validate().map_err(|e| {
                // `protocol.2.day` is this scene's `scene.K.NAME.2.day`.
                let at = match e.key().strip_prefix("protocol") {
                    Some(rest) => format!("{name}{rest}"),
                    None => name.to_string(),
                };
                error(Some(steps.span().start), &key(&at), e.to_string())
            })
        };
        with_protocol(&mut preset, &s.protocol, "protocol")?;
        let params = overrides::apply(&preset.params, &sets).unwrap_or(preset.params.clone());
        // Every scene must be one the explorer runs (its memory and per-step limits), as
        // `explore` checks a preset before the terminal is touched.
        if let Some(refused) = crate::sim::cost::refusal(&params) {
            return Err(error(
                Some(s.preset.span().start),
                &key("preset"),
                format!("the explorer will not run it: {refused}"),
            ));
        }
        let compare = match &s.compare {
            Some(name) => {
                let mut c = resolve(name, &key("compare"))?;
                with_protocol(&mut c, &s.compare_protocol, "compare_protocol")?;
                let cp = overrides::apply(&c.params, &sets).unwrap_or(c.params.clone());
                if let Some(refused) = crate::sim::cost::refusal(&cp) {
                    return Err(error(
                        Some(name.span().start),
                        &key("compare"),
                        format!("the explorer will not run it: {refused}"),
                    ));
                }
                Some(c)
            }
            None => {
                if let Some(p) = &s.compare_protocol {
                    return Err(error(
                        Some(p.span().start),
                        &key("compare_protocol"),
                        "a protocol for the compared run needs `compare = \"PRESET\"`".into(),
                    ));
                }
                None
            }
        };
        let view = match s.view.as_ref().map(|v| (v.get_ref().as_str(), v.span())) {
            None | Some(("probe", _)) => View::Probe,
            Some(("profiles", _)) => View::Profiles,
            Some((other, span)) => {
                return Err(error(
                    Some(span.start),
                    &key("view"),
                    format!("`{other}` is not a view (allowed: probe, profiles)"),
                ));
            }
        };
        let field = match &s.field {
            None => Field::Xi,
            Some(f) => FIELD_NAMES
                .iter()
                .find(|(n, _)| n == f.get_ref())
                .map(|(_, f)| *f)
                .ok_or_else(|| {
                    let names: Vec<&str> = FIELD_NAMES.iter().map(|(n, _)| *n).collect();
                    error(
                        Some(f.span().start),
                        &key("field"),
                        format!(
                            "`{}` is not a field (allowed: {})",
                            f.get_ref(),
                            names.join(", ")
                        ),
                    )
                })?,
        };
        let day = *s.day.get_ref();
        let end = params.time.end_days;
        if !(day.is_finite() && (0.0..=end).contains(&day)) {
            return Err(error(
                Some(s.day.span().start),
                &key("day"),
                format!("{day} is out of range (allowed: 0 ..= time.end_days = {end})"),
            ));
        }
        let text = |t: &Spanned<String>, name: &str| -> Result<String, PresetError> {
            let text = paragraphs(t.get_ref());
            // A question is shown after `Question: `.
            let shown = if name == "ask" {
                format!("Question: {text}")
            } else {
                text.clone()
            };
            let rows = caption_rows(&shown, CAPTION_WIDTH);
            if rows > CAPTION_ROWS || text.chars().count() > CAPTION_CHARS {
                return Err(error(
                    Some(t.span().start),
                    &key(name),
                    format!(
                        "{rows} rows at 80 columns, {} characters: a {name} has at most {CAPTION_ROWS} rows on an 80-column screen and {CAPTION_CHARS} characters (it is read from a projected screen)",
                        text.chars().count()
                    ),
                ));
            }
            Ok(text)
        };
        let caption = text(&s.caption, "caption")?;
        let ask = s.ask.as_ref().map(|a| text(a, "ask")).transpose()?;
        let mut expect = Vec::new();
        for (j, e) in s.expect.iter().enumerate() {
            let at = |name: &str| key(&format!("expect.{}.{name}", j + 1));
            let fail = |v: &Spanned<toml::Value>, name: &str, e: StatementError| {
                error(Some(v.span().start), &at(name), e.to_string())
            };
            let word = |v: &Spanned<toml::Value>, name: &str| -> Result<String, PresetError> {
                v.get_ref().as_str().map(str::to_string).ok_or_else(|| {
                    error(
                        Some(v.span().start),
                        &at(name),
                        format!(
                            "{} is not a string (expected a word in quotes)",
                            v.get_ref()
                        ),
                    )
                })
            };
            let number = |v: &Spanned<toml::Value>, name: &str| -> Result<f64, PresetError> {
                statement::number(v.get_ref()).ok_or_else(|| {
                    error(
                        Some(v.span().start),
                        &at(name),
                        format!("{} is not a number of days", v.get_ref()),
                    )
                })
            };
            let what =
                Quantity::parse(&word(&e.what, "what")?).map_err(|x| fail(&e.what, "what", x))?;
            let place = match &e.place {
                Some(p) => Place::parse(p.get_ref(), params.domain.length_cm)
                    .map_err(|x| fail(p, "where", x))?,
                None => Place::Probe,
            };
            let claim = Claim::parse(&word(&e.is, "is")?, e.value.as_ref().map(|v| v.get_ref()))
                .map_err(|x| fail(e.value.as_ref().unwrap_or(&e.is), "is", x))?;
            let (from_day, to_day) = (
                number(&e.from_day, "from_day")?,
                number(&e.to_day, "to_day")?,
            );
            statement::check_window(from_day, to_day, &claim, day).map_err(|x| {
                // Blamed on the end past the scene's day, else on the start.
                if to_day > day {
                    fail(&e.to_day, "to_day", x)
                } else {
                    fail(&e.from_day, "from_day", x)
                }
            })?;
            let run = match &e.run {
                Some(r) => RunOf::parse(&word(r, "run")?).map_err(|x| fail(r, "run", x))?,
                None => RunOf::Main,
            };
            if run == RunOf::Compare && compare.is_none() {
                let r = e.run.as_ref().unwrap_or(&e.what);
                return Err(error(
                    Some(r.span().start),
                    &at("run"),
                    "`run = \"compare\"` in a scene without `compare`".into(),
                ));
            }
            expect.push(Statement {
                what,
                place,
                from_day,
                to_day,
                claim,
                run,
            });
        }
        let interval = |v: &toml::Value, at: &str| {
            statement::interval(v).ok_or_else(|| {
                error(
                    Some(s.range.as_ref().map_or(0, |r| r.span().start)),
                    &key(at),
                    format!(
                        "{v} is not a range (expected [lo, hi], two numbers with lo < hi, in the field's model units)"
                    ),
                )
            })
        };
        let mut range = Vec::new();
        match s.range.as_ref().map(|r| r.get_ref()) {
            None => {}
            Some(toml::Value::Table(fields)) => {
                for (name, v) in fields {
                    let f = FIELD_NAMES
                        .iter()
                        .find(|(n, _)| n == name)
                        .map(|(_, f)| *f)
                        .ok_or_else(|| {
                            let names: Vec<&str> = FIELD_NAMES.iter().map(|(n, _)| *n).collect();
                            error(
                                s.range.as_ref().map(|r| r.span().start),
                                &key(&format!("range.{name}")),
                                format!("`{name}` is not a field (allowed: {})", names.join(", ")),
                            )
                        })?;
                    range.push((f, interval(v, &format!("range.{name}"))?));
                }
            }
            Some(v) => range.push((field, interval(v, "range")?)),
        }
        scenes.push(Scene {
            title: s.title.trim().to_string(),
            preset,
            sets,
            compare,
            view,
            field,
            day,
            caption,
            ask,
            expect,
            range,
        });
    }
    let name = if source.starts_with("builtin:") {
        source.trim_start_matches("builtin:").to_string()
    } else {
        Path::new(source)
            .file_stem()
            .map_or("lesson".into(), |s| s.to_string_lossy().into_owned())
    };
    Ok(Lesson {
        name,
        title: file.title.trim().to_string(),
        scenes,
        text: text.to_string(),
    })
}

/// The verdicts of one scene's statements ([`check`]).
#[derive(Debug, Clone)]
pub struct SceneCheck {
    /// The scene's number, from 1.
    pub number: usize,
    /// Each statement with its verdict, in the file's order.
    pub verdicts: Vec<(Statement, Verdict)>,
}

/// Runs every scene of `lesson` (and its compared run) to its day and judges its
/// statements, with `workers` threads: runs of the same parameters are run once, to the
/// latest day a scene needs. A run that cannot start is bad input.
pub fn check(lesson: &Lesson, workers: usize) -> Result<Vec<SceneCheck>, crate::sim::SetupError> {
    let params_of = |p: &Preset, sets: &[Set]| {
        overrides::apply(&p.params, sets).unwrap_or_else(|_| p.params.clone())
    };
    // Each scene's runs: (main, compare), as indices into `runs` (parameters, day).
    let mut runs: Vec<(crate::model::Params, f64)> = Vec::new();
    let mut index = |params: crate::model::Params, day: f64| match runs
        .iter()
        .position(|(p, _)| *p == params)
    {
        Some(i) => {
            runs[i].1 = runs[i].1.max(day);
            i
        }
        None => {
            runs.push((params, day));
            runs.len() - 1
        }
    };
    let scenes: Vec<(usize, Option<usize>)> = lesson
        .scenes
        .iter()
        .map(|s| {
            let main = index(params_of(&s.preset, &s.sets), s.day);
            let compare = s
                .compare
                .as_ref()
                .map(|c| index(params_of(c, &s.sets), s.day));
            (main, compare)
        })
        .collect();
    let recorded =
        crate::study::plan::Plan::new(runs, workers).map(|(p, day)| statements::record(p, *day));
    let recorded = recorded.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(lesson
        .scenes
        .iter()
        .zip(scenes)
        .enumerate()
        .map(|(k, (scene, (main, compare)))| {
            // The scene's screen is its runs at its day: one that stopped before it leaves
            // every statement of the scene false, whatever its window.
            let stopped = [Some(main), compare]
                .into_iter()
                .flatten()
                .filter_map(|r| recorded[r].stop.as_ref())
                .find(|stop| stop.t_days < scene.day - 1e-9);
            let verdicts = scene
                .expect
                .iter()
                .map(|st| {
                    let run = match (st.run, compare) {
                        (RunOf::Compare, Some(c)) => c,
                        _ => main,
                    };
                    let mut verdict = recorded[run].judge(st);
                    if let Some(stop) = stopped.filter(|_| verdict.holds) {
                        verdict.holds = false;
                        verdict.detail = format!(
                            "the run stopped on day {:.4} at x = {:.4} cm, before the scene's day {}: {}",
                            stop.t_days, stop.x_cm, scene.day, stop.cause
                        );
                    }
                    (st.clone(), verdict)
                })
                .collect();
            SceneCheck {
                number: k + 1,
                verdicts,
            }
        })
        .collect())
}

/// A lesson file with one scene per bookmark of a run (`w` with bookmarks): each runs
/// `preset` with `sets` to the bookmark's day, on `field` and `view`, its caption to be
/// written.
pub fn bookmarks_to_toml(
    title: &str,
    preset: &str,
    sets: &[Set],
    field: Field,
    view: View,
    days: &[f64],
) -> String {
    let mut out = format!(
        "# Written by the poromix explorer from the bookmarks of a run: one scene per\n# bookmark. Write the captions, then `poromix explore --lesson THIS-FILE`.\ntitle = {}\n",
        toml::Value::String(title.to_string())
    );
    let set_line = if sets.is_empty() {
        String::new()
    } else {
        let parts: Vec<String> = sets
            .iter()
            .map(|s| {
                let value = overrides::toml_value(&s.value)
                    .map_or_else(|| s.value.clone(), |v| v.to_string());
                format!("{} = {value}", toml::Value::String(s.key.clone()))
            })
            .collect();
        format!("set = {{ {} }}\n", parts.join(", "))
    };
    for (i, day) in days.iter().enumerate() {
        out.push_str(&format!(
            "\n[[scene]]\ntitle = \"Day {}\"\npreset = {}\n{set_line}view = \"{}\"\nfield = \"{}\"\nday = {day:?}\ncaption = \"\"\"\nBookmark {} of the run.\n\"\"\"\n",
            crate::model::units::num(*day),
            toml::Value::String(preset.to_string()),
            match view {
                View::Probe => "probe",
                View::Profiles => "profiles",
            },
            field_name(field),
            i + 1,
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ratatui's word wrap, which the caption panel draws with.
    #[cfg(feature = "tui")]
    fn ratatui_rows(text: &str, width: u16) -> usize {
        let lines: Vec<ratatui::text::Line> = text.lines().map(ratatui::text::Line::from).collect();
        ratatui::widgets::Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: true })
            .line_count(width)
    }

    #[cfg(feature = "tui")]
    #[test]
    fn caption_rows_are_those_the_panel_draws() {
        for (name, _) in BUILTIN {
            for s in builtin(name).unwrap().scenes {
                for text in [
                    Some(s.caption.clone()),
                    s.ask.map(|a| format!("Question: {a}")),
                ]
                .into_iter()
                .flatten()
                {
                    for width in [20, 40, 60, CAPTION_WIDTH, 120] {
                        assert_eq!(
                            caption_rows(&text, width),
                            ratatui_rows(&text, width),
                            "{name} at {width}: {text}"
                        );
                    }
                }
            }
        }
    }

    #[cfg(feature = "tui")]
    proptest::proptest! {
        /// Words of every width (wider than a row too, Greek and symbols), one space apart,
        /// in paragraphs, as [`paragraphs`] gives them.
        #[test]
        fn caption_rows_match_the_panel_on_any_words(
            paras in proptest::collection::vec(
                proptest::collection::vec("[a-z]{1,12}|[a-z]{20,45}|[φξµ²₂]{1,6}|[0-9.,;:%()/−-]{1,4}", 0..30),
                1..4,
            ),
            width in 5u16..100,
        ) {
            let text: Vec<String> = paras.iter().map(|p| p.join(" ")).collect();
            let text = text.join("\n");
            proptest::prop_assert_eq!(caption_rows(&text, width), ratatui_rows(&text, width), "{:?} at {}", text, width);
        }
    }

    #[test]
    fn every_builtin_lesson_is_valid_and_every_scene_states_something_checked() {
        for (name, _) in BUILTIN {
            let l = builtin(name).unwrap();
            assert_eq!(l.name, *name);
            assert!(l.scenes.len() >= 3, "{name}");
            assert!(!l.title.is_empty(), "{name}");
            for (k, s) in l.scenes.iter().enumerate() {
                assert!(!s.caption.is_empty() && !s.title.is_empty(), "{name}");
                assert!(
                    !s.expect.is_empty(),
                    "{name}: scene {} has no statement",
                    k + 1
                );
            }
        }
    }

    /// The lessons a class is shown teach only what their runs show: every statement of
    /// every builtin lesson holds (what `poromix check --lesson NAME` prints).
    #[test]
    fn every_statement_of_every_builtin_lesson_holds() {
        for (name, _) in BUILTIN {
            let lesson = builtin(name).unwrap();
            let checks = check(&lesson, 2).unwrap();
            let mut n = 0;
            for c in &checks {
                for (st, v) in &c.verdicts {
                    n += 1;
                    assert!(v.holds, "{name}, scene {}: {st}: {}", c.number, v.detail);
                }
            }
            assert!(n >= 2 * lesson.scenes.len(), "{name}: {n} statements");
        }
    }

    /// A lesson of one scene of `static-ic1-kg2-csat` to `day`, with `expect` tables.
    fn with_expect(day: f64, expect: &str) -> String {
        format!(
            "title = \"t\"\n[[scene]]\npreset = \"static-ic1-kg2-csat\"\nday = {day}\ncaption = \"c\"\n{expect}"
        )
    }

    #[test]
    fn a_false_statement_is_false_with_its_numbers() {
        // φ_ECM at the wall falls from day 11 (the front has passed): "rising" is false.
        let text = with_expect(
            14.0,
            "[[scene.expect]]\nwhat = \"phi_ecm\"\nwhere = \"wall\"\nfrom_day = 11\nto_day = 14\nis = \"rising\"\n",
        );
        let lesson = parse(&text, "f.toml", None).unwrap();
        let checks = check(&lesson, 1).unwrap();
        let (st, v) = &checks[0].verdicts[0];
        assert!(!v.holds);
        assert_eq!(
            st.words(),
            "φ_ECM at the wall (X = 0) rises from day 11 to day 14"
        );
        assert!(v.detail.contains("it does not rise"), "{}", v.detail);
        let (from, to) = (v.first.unwrap(), v.last.unwrap());
        assert_eq!((from.0, to.0), (11.0, 14.0));
        assert!(to.1 < from.1, "{v:?}");
    }

    /// A scene whose run stops (here at its first step: one iteration allowed, no halving)
    /// makes its statements false, with the stop's day, place and cause.
    #[test]
    fn a_run_that_stops_makes_its_statements_false_with_the_stop() {
        let text = "title = \"t\"\n[[scene]]\npreset = \"static-ic1-kg2-csat\"\nset = { \"solver.max_iter\" = 1, \"solver.tol\" = 1e-14, \"solver.max_halvings\" = 0 }\nday = 2\ncaption = \"c\"\n[[scene.expect]]\nwhat = \"phi_n\"\nfrom_day = 0\nto_day = 0\nis = \"above\"\nvalue = 0\n";
        let lesson = parse(text, "stop.toml", None).unwrap();
        let (_, v) = &check(&lesson, 1).unwrap()[0].verdicts[0];
        assert!(!v.holds);
        assert!(
            v.detail
                .starts_with("the run stopped on day 0.0000 at x = ")
                && v.detail
                    .contains("before the scene's day 2: fixed point did not converge"),
            "{}",
            v.detail
        );
    }

    #[test]
    fn a_scene_locks_its_field_s_range_or_the_fields_it_names() {
        let scene = |range: &str| {
            format!(
                "title = \"t\"\n[[scene]]\npreset = \"default\"\nfield = \"c\"\nday = 4\ncaption = \"c\"\nrange = {range}\n"
            )
        };
        let l = parse(&scene("[0, 6.4e-6]"), "r.toml", None).unwrap();
        assert_eq!(l.scenes[0].range, [(Field::C, (0.0, 6.4e-6))]);
        let l = parse(&scene("{ phi_n = [0, 0.01], xi = [0, 1] }"), "r.toml", None).unwrap();
        assert_eq!(
            l.scenes[0].range,
            [(Field::PhiN, (0.0, 0.01)), (Field::Xi, (0.0, 1.0))]
        );
        let e = err(&scene("[1, 0]"));
        assert!(
            e.contains(":7:9: `scene.1.range`: [1, 0] is not a range (expected [lo, hi]"),
            "{e}"
        );
        let e = err(&scene("{ phi = [0, 1] }"));
        assert!(
            e.contains("`scene.1.range.phi`: `phi` is not a field (allowed: xi, r, p"),
            "{e}"
        );
        let e = err(&scene("{ c = 3 }"));
        assert!(e.contains("`scene.1.range.c`: 3 is not a range"), "{e}");
    }

    #[test]
    fn bad_statements_name_the_scene_the_statement_and_the_key() {
        let e = |expect: &str| err(&with_expect(10.0, &format!("[[scene.expect]]\n{expect}")));
        let full = |what: &str, place: &str, is: &str| {
            format!("what = {what}\nwhere = {place}\nfrom_day = 1\nto_day = 2\nis = {is}\n")
        };
        let m = e(&full("\"phi\"", "\"probe\"", "\"rising\""));
        assert!(
            m.starts_with(
                "bad.toml:7:8: `scene.1.expect.1.what`: `phi` is not a quantity (allowed: \"phi_n\""
            ),
            "{m}"
        );
        let m = e(&full("\"c\"", "0.5", "\"rising\""));
        assert!(
            m.contains(":8:9: `scene.1.expect.1.where`: 0.5 is not a place"),
            "{m}"
        );
        assert!(m.contains("0 ..= L = 0.1)"), "{m}");
        let m = e(&full("\"c\"", "\"wall\"", "\"up\""));
        assert!(
            m.contains("`scene.1.expect.1.is`: `up` is not a claim"),
            "{m}"
        );
        let m = e(&(full("\"c\"", "\"wall\"", "\"above\"")));
        assert!(
            m.contains("`scene.1.expect.1.is`: `is = \"above\"` needs a `value`"),
            "{m}"
        );
        let m = e(&(full("\"c\"", "\"wall\"", "\"between\"") + "value = [2, 1]\n"));
        assert!(
            m.contains("[2, 1] is not a value for `is = \"between\"`"),
            "{m}"
        );
        let m = e(&full("5", "\"wall\"", "\"rising\""));
        assert!(
            m.contains("`scene.1.expect.1.what`: 5 is not a string"),
            "{m}"
        );
        let m = e("what = \"c\"\nfrom_day = 1\nto_day = 12\nis = \"rising\"\n");
        assert!(
            m.contains(
                "`scene.1.expect.1.to_day`: days 1 to 12 are outside the scene (allowed: 0 ..= 10"
            ),
            "{m}"
        );
        let m = e("what = \"c\"\nfrom_day = \"1\"\nto_day = 2\nis = \"rising\"\n");
        assert!(
            m.contains("`scene.1.expect.1.from_day`: \"1\" is not a number of days"),
            "{m}"
        );
        let m = e("what = \"c\"\nrun = \"compare\"\nfrom_day = 1\nto_day = 2\nis = \"rising\"\n");
        assert!(
            m.contains("`scene.1.expect.1.run`: `run = \"compare\"` in a scene without `compare`"),
            "{m}"
        );
        let m = e("what = \"c\"\nwhen = 3\nfrom_day = 1\nto_day = 2\nis = \"rising\"\n");
        assert!(m.contains("unknown field `when`"), "{m}");
        // A scene's protocol is checked as a preset's, named by the scene.
        let m = err(
            "title = \"t\"\n[[scene]]\npreset = \"default\"\nday = 4\ncaption = \"c\"\nprotocol = [{ day = 40, set = { \"culture.traction\" = 1.0 } }]\n",
        );
        assert!(m.contains(":6:12: `scene.1.protocol.1.day`"), "{m}");
        let m = err(
            "title = \"t\"\n[[scene]]\npreset = \"default\"\nday = 4\ncaption = \"c\"\ncompare_protocol = [{ day = 2, set = { \"culture.traction\" = 1.0 } }]\n",
        );
        assert!(
            m.contains(
                "`scene.1.compare_protocol`: a protocol for the compared run needs `compare"
            ),
            "{m}"
        );
    }

    fn err(text: &str) -> String {
        parse(text, "bad.toml", None).unwrap_err().to_string()
    }

    #[test]
    fn bad_lessons_name_the_file_the_line_and_the_key() {
        let scene = |body: &str| format!("title = \"t\"\n[[scene]]\n{body}\ncaption = \"c\"\n");
        assert_eq!(
            err("title = \"t\"\n"),
            "bad.toml: `scene`: a lesson needs at least one [[scene]] (preset, day, caption)"
        );
        let e = err(&scene("preset = \"static-ic1-kg2-csat\"\nday = 40"));
        assert!(e.starts_with("bad.toml:4:7: `scene.1.day`: 40 is out of range (allowed: 0 ..= time.end_days = 30)"), "{e}");
        let e = err(&scene("preset = \"static-ic1-kg2-cst\"\nday = 4"));
        assert!(e.starts_with("bad.toml:3:10: `scene.1.preset`: no preset `static-ic1-kg2-cst`; did you mean `static-ic1-kg2-csat`?"), "{e}");
        let e = err(&scene("preset = \"default\"\nday = 4\nfield = \"q\""));
        assert!(
            e.starts_with(
                "bad.toml:5:9: `scene.1.field`: `q` is not a field (allowed: xi, r, p, c"
            ),
            "{e}"
        );
        let e = err(&scene("preset = \"default\"\nday = 4\nview = \"map\""));
        assert!(
            e.contains(":5:8: `scene.1.view`: `map` is not a view"),
            "{e}"
        );
        let e = err(&scene(
            "preset = \"default\"\nday = 4\nset = { \"cells.k_g\" = -1 }",
        ));
        assert!(
            e.contains(":5:7: `scene.1.set`: `cells.k_g` = -1 is out of range (allowed: >= 0)"),
            "{e}"
        );
        let e = err(&scene(
            "preset = \"default\"\nday = 4\nset = { \"cells.kg\" = 1 }",
        ));
        assert!(e.contains("unknown key"), "{e}");
        // A scene the explorer will not run (a mesh over its memory limit).
        let e = err(&scene(
            "preset = \"default\"\nday = 4\nset = { \"domain.elements\" = 1000000 }",
        ));
        assert!(
            e.starts_with(
                "bad.toml:3:10: `scene.1.preset`: the explorer will not run it: too costly"
            ),
            "{e}"
        );
        let e = err(&scene("preset = \"default\"\nday = 4\nzoom = 2"));
        assert!(
            e.starts_with("bad.toml:5:1: `scene.1.zoom`: unknown field `zoom`"),
            "{e}"
        );
        // Seven paragraphs of a line each: seven rows.
        let long = "a line\n\n".repeat(CAPTION_ROWS + 1);
        let e = err(&format!(
            "title = \"t\"\n[[scene]]\npreset = \"default\"\nday = 4\ncaption = \"\"\"\n{long}\"\"\"\n"
        ));
        assert!(e.contains("`scene.1.caption`: 7 rows at 80 columns"), "{e}");
        // The same lines without blank lines between them: one paragraph, one row.
        let one = "a line\n".repeat(CAPTION_ROWS + 1);
        let lesson = parse(
            &format!("title = \"t\"\n[[scene]]\npreset = \"default\"\nday = 4\ncaption = \"\"\"\n{one}\"\"\"\n"),
            "ok.toml",
            None,
        )
        .unwrap();
        assert_eq!(
            lesson.scenes[0].caption,
            ["a line"; CAPTION_ROWS + 1].join(" ")
        );
        let e = err("[[scene]]\nday = 4\ncaption = \"c\"\n");
        assert!(e.contains("missing field `preset`"), "{e}");
    }

    #[test]
    fn a_scene_with_changes_applies_them_and_a_file_preset_is_found_next_to_the_lesson() {
        let dir = tempfile::tempdir().unwrap();
        let preset = presets::builtin("default").unwrap();
        let mut p = preset.clone();
        p.name = "mine".into();
        std::fs::write(dir.path().join("mine.toml"), p.to_toml().unwrap()).unwrap();
        let text = "title = \"t\"\n[[scene]]\ntitle = \"a\"\npreset = \"mine.toml\"\nset = { \"cells.k_g\" = 1e-6, \"mechanics.kinematics\" = \"small\" }\nday = 3.5\nview = \"profiles\"\nfield = \"c\"\ncaption = \"x\"\n";
        let path = dir.path().join("l.toml");
        std::fs::write(&path, text).unwrap();
        let l = load(&path.to_string_lossy()).unwrap();
        assert_eq!(l.name, "l");
        let s = &l.scenes[0];
        assert_eq!(s.preset.name, "mine");
        assert_eq!(
            (s.view, s.field, s.day, s.sets.len()),
            (View::Profiles, Field::C, 3.5, 2)
        );
        let params = overrides::apply(&s.preset.params, &s.sets).unwrap();
        assert_eq!(params.cells.k_g, 1e-6);
    }

    #[test]
    fn bookmarks_become_a_lesson_that_reads_back() {
        let sets = vec![Set {
            key: "cells.k_g".into(),
            value: "1e-6".into(),
            day: None,
        }];
        let text = bookmarks_to_toml(
            "my run",
            "static-ic1-kg2-csat",
            &sets,
            Field::C,
            View::Profiles,
            &[2.5, 9.0],
        );
        let l = parse(&text, "b.toml", None).unwrap();
        assert_eq!(l.title, "my run");
        let days: Vec<f64> = l.scenes.iter().map(|s| s.day).collect();
        assert_eq!(days, [2.5, 9.0]);
        let params = overrides::apply(&l.scenes[1].preset.params, &l.scenes[1].sets).unwrap();
        assert_eq!(params.cells.k_g, 1e-6);
        assert_eq!(
            (l.scenes[0].field, l.scenes[0].view),
            (Field::C, View::Profiles)
        );
    }
}
