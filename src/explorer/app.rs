//! The explorer's state and its pure update function (The Elm Architecture): an
//! [`Event`] comes in, the state changes, [`Command`]s go out. No I/O, no clocks.

use super::event::{Command, Event, SimCommand, SimEvent, Speed};
use super::history::{self, Curves, History, Row, Series};
use super::keymap::{self, Action};
use super::overlays::{self, Edited, Editor, Overlay, Picked};
use super::theme::{ColorMode, Palette, Theme};
use super::worker::Worker;
use crate::lesson::Lesson;
use crate::model::overrides::{self, Set};
use crate::model::schema::{Access, Key};
use crate::model::units::{self, num};
use crate::model::{Params, protocol};
use crate::presets::{self, Preset};
use crate::sim::Field;
use crate::sim::{Snapshot, SolverError};
use crossterm::event::{KeyEvent, KeyEventKind, MouseEvent};
use std::path::PathBuf;

/// Where the run is.
#[derive(Debug, Clone, PartialEq)]
pub enum RunState {
    /// Running or paused (see [`App::paused`]).
    Active,
    /// Reached `time.end_days`.
    Finished,
    /// The solver gave up.
    Stopped(SolverError),
}

/// A line for the user in the header.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// The line shown.
    pub text: String,
    /// True for an error (shown in the error style).
    pub error: bool,
}

/// Start-up options of the app (the worker must be started with the same `paused` and speed).
#[derive(Debug, Clone)]
pub struct Options {
    /// What the terminal can show.
    pub colors: ColorMode,
    /// Dark or light background.
    pub theme: Theme,
    /// Draw everything in pure ASCII (fonts or terminals without Unicode).
    pub ascii: bool,
    /// A clean figure (`snapshot --figure`): no key bar, no run state or speed, no step or
    /// iteration counts, no messages: the preset, its changes, the time, the panels.
    pub figure: bool,
    /// Where `w` and `s` write.
    pub out_dir: PathBuf,
    /// Start paused.
    pub paused: bool,
    /// Index into [`Speed::LADDER`].
    pub speed_index: usize,
    /// Changes applied to every preset the session loads (`explore --set`), which makes
    /// each of them a what-if run.
    pub sets: Vec<Set>,
    /// A lesson to step through (`explore --lesson`): the app opens on scene `scene`.
    pub lesson: Option<Lesson>,
    /// The lesson's scene the app opens on (from 0).
    pub scene: usize,
    /// A preset to run beside every preset the session loads (`explore --compare`), with
    /// the session's `--set` changes too.
    pub compare: Option<Preset>,
    /// The mouse is captured from the start (`explore --mouse`; `M` switches it).
    pub mouse: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            colors: ColorMode::TrueColor,
            theme: Theme::Dark,
            ascii: false,
            figure: false,
            out_dir: PathBuf::from("poromix-explorer"),
            paused: false,
            speed_index: Speed::DEFAULT_INDEX,
            sets: Vec::new(),
            lesson: None,
            scene: 0,
            compare: None,
            mouse: false,
        }
    }
}

/// The run compared with the main one ([`App::compare`]): run beside it from t = 0, in
/// step with it.
#[derive(Debug, Clone, PartialEq)]
pub struct Compared {
    /// The preset as loaded.
    pub preset: Preset,
    /// The parameters it runs (the preset's with the session's `--set` changes).
    pub params: Params,
    /// What is remembered of it.
    pub history: History,
    /// Its newest time, days.
    pub latest_t: f64,
    /// Why its solver gave up, when it did.
    pub stopped: Option<SolverError>,
}

impl Compared {
    fn new(preset: Preset, sets: &[Set]) -> Self {
        let params = overrides::apply(&preset.params, sets).unwrap_or(preset.params.clone());
        Self {
            preset,
            params,
            history: History::default(),
            latest_t: 0.0,
            stopped: None,
        }
    }

    /// Its label: the preset's name, with the changes of a what-if.
    pub fn label(&self) -> String {
        let changes = changes_between(&self.preset.params, &self.params);
        if changes.is_empty() {
            self.preset.name.clone()
        } else {
            format!("{} ({})", self.preset.name, changes.join(", "))
        }
    }

    /// The view's value of `series` at the solver's probe at `t_days` (`None`: newest).
    pub fn value_at(&self, series: history::Series, t_days: Option<f64>) -> Option<f64> {
        let c = &self.history.curves;
        match t_days {
            Some(t) => c.value_at(series, t),
            None => c.values[Series::ALL.iter().position(|s| *s == series)?]
                .last()
                .copied(),
        }
    }
}

/// What `now` changes from `before`, in the screen's units, one key each
/// ([`Key::change`]).
pub fn changes_between(before: &Params, now: &Params) -> Vec<String> {
    let mut out = values_changed(before, now);
    // The protocol steps `now` has and `before` has not, each with what it changes then.
    let Ok(resolved) = protocol::resolve(now) else {
        return out;
    };
    for (k, step) in now.protocol.iter().enumerate() {
        if before.protocol.contains(step) {
            continue;
        }
        let prev = match k.checked_sub(1) {
            Some(j) => resolved[j].clone(),
            None => Params {
                protocol: Vec::new(),
                ..now.clone()
            },
        };
        let what = values_changed(&prev, &resolved[k]);
        if !what.is_empty() {
            out.push(format!("from day {}: {}", num(step.day), what.join(", ")));
        }
    }
    out
}

/// The keys' values `now` changes from `before` (the protocol aside).
fn values_changed(before: &Params, now: &Params) -> Vec<String> {
    Key::all().filter_map(|k| k.change(before, now)).collect()
}

/// A colour range that cannot be locked ([`App::lock_range`]): not `lo` < `hi`, both
/// finite.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "range [{}, {}]: the bottom must be below the top, both finite",
    num(*.lo),
    num(*.hi)
)]
pub struct BadRange {
    /// The bottom given.
    pub lo: f64,
    /// The top given.
    pub hi: f64,
}

/// A lesson being stepped through, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct LessonState {
    /// The lesson.
    pub lesson: Lesson,
    /// Index of the scene shown.
    pub scene: usize,
    /// Whether the scene's caption is shown: false while a question scene (`ask`) waits
    /// for `PageDown`, at t = 0, paused.
    pub revealed: bool,
}

/// A finished or abandoned run kept for comparison (`b`).
#[derive(Debug, Clone, PartialEq)]
pub struct Baseline {
    /// The run's name and the day it was kept at, for the header.
    pub label: String,
    /// The run's probe series up to then.
    pub curves: Curves,
    /// Some of its heatmap rows (at most [`BASELINE_ROWS`]), for ghost profiles.
    pub rows: Vec<Row>,
}

impl Baseline {
    /// The kept row nearest before `t_days` (the first one before it begins).
    pub fn row_at(&self, t_days: f64) -> Option<&Row> {
        history::row_at(&self.rows, t_days)
    }
}

pub use crate::lesson::View;

/// What a frame drew that input handling needs: the renderer returns it and the session
/// stores it in [`App::drawn`], so the app reads the last frame's layout instead of
/// computing it (as bottom does).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Drawn {
    /// The heatmap's (x, t) cells, when the main screen showed it (no overlay).
    pub heatmap_map: Option<ratatui::layout::Rect>,
    /// The help's largest useful scroll (its last line at the bottom), when it was shown.
    pub help_end: u16,
}

/// Finished runs whose ranges are remembered ([`App::known_ranges`]).
pub const KNOWN_RANGES: usize = 32;

/// Rows of the run a baseline keeps for its ghost profiles (evenly spread over its history).
pub const BASELINE_ROWS: usize = 256;

/// The whole state of the explorer.
#[derive(Debug)]
pub struct App {
    /// The presets `[`, `]` and `p` choose from.
    pub presets: Vec<Preset>,
    /// Index in [`Self::presets`] of the preset loaded.
    pub preset_index: usize,
    /// The preset as loaded.
    pub preset: Preset,
    /// The parameters running now (differ from `preset.params` in a what-if run).
    pub params: Params,
    /// The session's `--set` changes, applied to every preset it loads ([`Options::sets`]).
    pub sets: Vec<Set>,
    /// The current run's epoch: one more on every restart; news of older epochs is dropped.
    pub epoch: u64,
    /// True while the run is paused.
    pub paused: bool,
    /// Where the run is.
    pub run: RunState,
    /// Index into [`Speed::LADDER`].
    pub speed_index: usize,
    /// The newest state of the current run (`None` until the worker sends one).
    pub latest: Option<Snapshot>,
    /// What is remembered of the current run.
    pub history: History,
    /// The run kept for comparison with `b`, if any.
    pub baseline: Option<Baseline>,
    /// The field the heatmap shows.
    pub field: Field,
    /// The screen's size, columns × rows (from the last resize, or the start).
    pub size: (u16, u16),
    /// What the last frame drew, reported back by the renderer (the app itself never
    /// lays out the screen).
    pub drawn: Drawn,
    /// The four fractions on one axis (the paper's Fig. 2) instead of a strip each.
    pub shared_axis: bool,
    /// The heatmap's colours on a log scale (fields whose values are all positive).
    pub log_scale: bool,
    /// The heatmap's colour ranges locked by field (`L`, [`App::lock_range`]), in the
    /// screen's units; a field not here has its default range ([`super::scale`]).
    pub locked_ranges: Vec<(Field, (f64, f64))>,
    /// The range of every field over each finished run (its parameters and the ranges),
    /// newest last: a rerun of the same parameters colours with the whole run's range
    /// from its start.
    pub known_ranges: Vec<(Params, [(f32, f32); 9])>,
    /// The probe the strips show, as a node of the remembered rows (`None`: the solver's
    /// probe at x = L/2, recorded every step); ↑/↓ and a click on the heatmap move it.
    pub probe_row: Option<usize>,
    /// The time cursor, days; `None` is live (the newest state).
    pub cursor: Option<f64>,
    /// What the left panel shows.
    pub view: View,
    /// What is drawn over the main view.
    pub overlay: Overlay,
    /// The parameter panel whose `a` (continue) waits for the worker's answer: reopened,
    /// with its edits, when the worker refuses.
    continuing: Option<Box<Editor>>,
    /// The line shown in the header, if any.
    pub message: Option<Message>,
    /// What the terminal can show, on which background.
    pub colors: Palette,
    /// Everything in pure ASCII.
    pub ascii: bool,
    /// Drawn as a clean figure ([`Options::figure`]).
    pub figure: bool,
    /// Where `w` and `s` write.
    pub out_dir: PathBuf,
    /// The lesson stepped through, if any.
    pub lesson: Option<LessonState>,
    /// The run compared with this one (`--compare`, a lesson's scene), if any.
    pub compare: Option<Compared>,
    /// Two runs compared on independent scales (each its own range) instead of a shared one.
    pub independent_scales: bool,
    /// The day the run is running to and pauses at (a scene, "go to day"), if any.
    pub run_to: Option<f64>,
    /// Days marked with `m` on the time axis (ascending); `w` writes them as a lesson.
    pub bookmarks: Vec<f64>,
    /// The mouse is captured (`M`): a click on the heatmap and the wheel act; off, the
    /// terminal selects and copies text.
    pub mouse: bool,
    /// Two runs on a screen with room for one heatmap: B's is shown instead of A's (`c`).
    pub show_compared: bool,
    dirty: bool,
    quit: bool,
    /// `q` was pressed once with something unsaved: the next `q` quits.
    quit_armed: bool,
    /// Opening help or the panel paused a running run: closing it resumes.
    resume_on_close: bool,
    /// The parameters last written with `w`.
    written: Option<Params>,
    worker_gone: bool,
}

impl App {
    /// The app for `preset`, with every builtin preset to switch to.
    pub fn new(preset: Preset, options: Options) -> Self {
        let mut list: Vec<Preset> = presets::BUILTIN
            .iter()
            .filter_map(|(n, _)| presets::builtin(n))
            .collect();
        let preset_index = match list
            .iter()
            .position(|p| p.name == preset.name && p.params == preset.params)
        {
            Some(i) => i,
            None => {
                list.push(preset.clone());
                list.len() - 1
            }
        };
        let (params, message) = match overrides::apply(&preset.params, &options.sets) {
            Ok(p) => (p, None),
            Err(e) => (
                preset.params.clone(),
                Some(Message {
                    text: format!("{e}; {} runs without the --set changes", preset.name),
                    error: true,
                }),
            ),
        };
        let mut app = Self {
            presets: list,
            preset_index,
            params,
            sets: options.sets,
            preset,
            epoch: 0,
            paused: options.paused,
            run: RunState::Active,
            speed_index: options.speed_index.min(Speed::LADDER.len() - 1),
            latest: None,
            history: History::default(),
            baseline: None,
            field: Field::Xi,
            cursor: None,
            probe_row: None,
            view: View::Probe,
            size: (80, 24),
            drawn: Drawn::default(),
            shared_axis: false,
            log_scale: false,
            locked_ranges: Vec::new(),
            known_ranges: Vec::new(),
            overlay: Overlay::None,
            continuing: None,
            message,
            colors: Palette::new(options.colors, options.theme),
            ascii: options.ascii,
            figure: options.figure,
            out_dir: options.out_dir,
            lesson: None,
            compare: None,
            independent_scales: false,
            run_to: None,
            bookmarks: Vec::new(),
            mouse: options.mouse,
            show_compared: false,
            dirty: true,
            quit: false,
            quit_armed: false,
            resume_on_close: false,
            written: None,
            worker_gone: false,
        };
        if let Some(c) = options.compare {
            app.compare = Some(Compared::new(c, &app.sets));
        }
        if let Some(lesson) = options.lesson {
            let k = options.scene.min(lesson.scenes.len().saturating_sub(1));
            app.lesson = Some(LessonState {
                lesson,
                scene: k,
                revealed: false,
            });
            app.enter_scene(k);
        }
        // The opening's SetCompare restarts the worker once.
        if app.compare.is_some() {
            app.epoch = 1;
        }
        app
    }

    /// The worker this app starts with: [`Self::params`] at t = 0, `paused` or not, at
    /// `speed`, told what it must know before the session starts (the compared run, the day
    /// the first scene runs to), so that its epoch and the app's agree.
    pub fn worker(&self, paused: bool, speed: Speed) -> Result<Worker, crate::sim::SetupError> {
        let mut worker = Worker::new(self.params.clone(), paused, speed)?;
        for cmd in self.opening() {
            worker.handle(cmd);
        }
        Ok(worker)
    }

    /// What the worker must be told before the session starts: the compared run, and the
    /// day the first scene runs to.
    fn opening(&self) -> Vec<SimCommand> {
        let mut cmds = Vec::new();
        if let Some(c) = &self.compare {
            cmds.push(SimCommand::SetCompare(Some(Box::new(c.params.clone()))));
        }
        if let Some(day) = self.run_to {
            cmds.push(SimCommand::RunTo(day));
        }
        cmds
    }

    /// Sets up scene `k` of the lesson (its preset, changes, compared run, view, field and
    /// day) without telling the worker: the caller restarts it.
    fn enter_scene(&mut self, k: usize) {
        let Some(state) = &mut self.lesson else {
            return;
        };
        let Some(scene) = state.lesson.scenes.get(k).cloned() else {
            return;
        };
        state.scene = k;
        // A question scene waits at t = 0 for its answer.
        state.revealed = scene.ask.is_none();
        let day = if state.revealed { scene.day } else { 0.0 };
        self.sets = scene.sets.clone();
        self.field = scene.field;
        self.view = scene.view;
        self.probe_row = None;
        self.cursor = None;
        self.compare = scene.compare.map(|p| Compared::new(p, &self.sets));
        self.preset_index = match self.presets.iter().position(|p| *p == scene.preset) {
            Some(i) => i,
            None => {
                self.presets.push(scene.preset.clone());
                self.presets.len() - 1
            }
        };
        self.preset = scene.preset;
        self.params = self.session_params();
        // The scene's colour range (model units, shown in the screen's), and no other lock:
        // a scene is set up exactly as the file has it.
        self.locked_ranges.clear();
        for (field, (lo, hi)) in scene.range {
            let f = units::scale(field, &self.params).0;
            let _ = self.lock_range(field, lo * f, hi * f);
        }
        self.paused = true;
        self.run_to = Some(day);
    }

    /// Shows the caption of a question scene waiting for it, and runs to the scene's day
    /// (the answer); `None` when the scene shows it already.
    fn reveal(&mut self) -> Option<Vec<Command>> {
        let state = self.lesson.as_mut().filter(|l| !l.revealed)?;
        state.revealed = true;
        let day = state.lesson.scenes.get(state.scene)?.day;
        self.paused = true;
        self.run_to = Some(day);
        self.dirty = true;
        Some(vec![Command::Sim(SimCommand::RunTo(day))])
    }

    /// A question scene answered, for a picture (`snapshot --reveal`): its caption shown
    /// and the run going to its day, as `PageDown` does. Call before the worker starts
    /// ([`Self::worker`]).
    pub fn reveal_scene(&mut self) {
        let _ = self.reveal();
    }

    /// Goes to scene `k` of the lesson: restarts the worker on it and runs to its day.
    fn go_to_scene(&mut self, k: usize) -> Vec<Command> {
        let Some(count) = self.lesson.as_ref().map(|l| l.lesson.scenes.len()) else {
            self.say(
                "no lesson: explore --lesson NAME|FILE steps through one",
                false,
            );
            return Vec::new();
        };
        if k >= count {
            return Vec::new();
        }
        self.enter_scene(k);
        let day = self.run_to.unwrap_or(0.0);
        let mut cmds = self.restart(SimCommand::SetCompare(
            self.compare.as_ref().map(|c| Box::new(c.params.clone())),
        ));
        let running = Preset {
            params: self.params.clone(),
            ..self.preset.clone()
        };
        cmds.extend(self.restart(SimCommand::Load(Box::new(running))));
        self.paused = true;
        self.run_to = Some(day);
        cmds.push(Command::Sim(SimCommand::RunTo(day)));
        cmds
    }

    /// Runs to `day` and pauses there (or, for a day already run, moves the cursor to it).
    fn go_to_day(&mut self, text: &str) -> Vec<Command> {
        let end = self.params.time.end_days;
        let day = match text.parse::<f64>() {
            Ok(d) if d.is_finite() && (0.0..=end).contains(&d) => d,
            _ => {
                self.say(
                    format!("go to day: `{text}` is not a day from 0 to {}", num(end)),
                    true,
                );
                return Vec::new();
            }
        };
        if day <= self.latest_t() + 1e-9 {
            self.cursor = (day < self.latest_t() - 1e-9).then_some(day);
            self.say(format!("cursor at day {}", num(day)), false);
            return Vec::new();
        }
        if self.run != RunState::Active {
            self.say(
                format!("the run is {}: r restarts it", self.state_label()),
                false,
            );
            return Vec::new();
        }
        self.cursor = None;
        self.paused = true;
        self.run_to = Some(day);
        self.say(format!("running to day {} (then paused)", num(day)), false);
        vec![Command::Sim(SimCommand::RunTo(day))]
    }

    /// Marks the views' time on the time axis, or unmarks a mark within half a cursor step.
    fn toggle_bookmark(&mut self) {
        let t = (self.view_t() * 100.0).round() / 100.0;
        let near = self.cursor_step() / 2.0;
        if let Some(i) = self.bookmarks.iter().position(|b| (b - t).abs() <= near) {
            self.bookmarks.remove(i);
            self.say(format!("bookmark at day {} removed", num(t)), false);
        } else {
            self.bookmarks.push(t);
            self.bookmarks.sort_by(f64::total_cmp);
            self.say(
                format!(
                    "bookmark at day {} (' jumps between them; w writes them as a lesson)",
                    num(t)
                ),
                false,
            );
        }
    }

    /// Moves the cursor to the next bookmark after the views' time (the first after the last).
    fn next_bookmark(&mut self) {
        let t = self.view_t();
        let Some(&b) = self
            .bookmarks
            .iter()
            .find(|&&b| b > t + 1e-9)
            .or(self.bookmarks.first())
        else {
            self.say("no bookmarks: m marks the cursor's day", false);
            return;
        };
        if b <= self.latest_t() + 1e-9 {
            self.cursor = (b < self.latest_t() - 1e-9).then_some(b);
        } else {
            self.say(
                format!("bookmark day {} is not run yet: g goes there", num(b)),
                false,
            );
        }
    }

    /// Replaces the presets `[`, `]` and `p` choose from (the current preset is added to
    /// them when it is not one of them).
    pub fn with_presets(mut self, mut list: Vec<Preset>) -> Self {
        self.preset_index = match list.iter().position(|p| *p == self.preset) {
            Some(i) => i,
            None => {
                list.push(self.preset.clone());
                list.len() - 1
            }
        };
        self.presets = list;
        self
    }

    /// The speed the worker runs at.
    pub fn speed(&self) -> Speed {
        Speed::LADDER[self.speed_index.min(Speed::LADDER.len() - 1)]
    }

    /// True when the running parameters differ from the preset's.
    pub fn is_what_if(&self) -> bool {
        self.params != self.preset.params
    }

    /// Name of the run: the preset's, with `-whatif` for edited parameters.
    pub fn run_name(&self) -> String {
        if self.is_what_if() {
            format!("{}-whatif", self.preset.name)
        } else {
            self.preset.name.clone()
        }
    }

    /// The run's name as a file or folder name inside [`Self::out_dir`]: [`Self::run_name`]
    /// made safe by [`crate::artifacts::names::safe_name`], so that a preset named `../Cargo` or `/etc/x`
    /// cannot make `w` or `s` write outside the folder.
    pub fn file_stem(&self) -> String {
        crate::artifacts::names::safe_name(&self.run_name())
    }

    /// True once the user asked to quit (or the worker is gone).
    pub fn should_quit(&self) -> bool {
        self.quit
    }

    /// True when the worker thread ended without being asked to.
    pub fn worker_gone(&self) -> bool {
        self.worker_gone
    }

    /// True when something changed since the last frame: the view must be redrawn.
    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// True (once) when something changed since the last call: the view must be redrawn.
    pub fn take_dirty(&mut self) -> bool {
        std::mem::replace(&mut self.dirty, false)
    }

    /// "running", "paused", "finished" or "stopped by solver".
    pub fn state_label(&self) -> &'static str {
        match (&self.run, self.paused) {
            (RunState::Active, false) => "running",
            (RunState::Active, true) => "paused",
            (RunState::Finished, _) => "finished",
            (RunState::Stopped(_), _) => "stopped by solver",
        }
    }

    fn say(&mut self, text: impl Into<String>, error: bool) {
        self.message = Some(Message {
            text: text.into(),
            error,
        });
    }

    /// The heart of the explorer: one event in, the commands it calls for out.
    pub fn update(&mut self, event: Event) -> Vec<Command> {
        if let Event::Mouse(m) = &event
            && m.kind == crossterm::event::MouseEventKind::Moved
        {
            return Vec::new();
        }
        self.dirty = true;
        match event {
            Event::Key(key) => self.key(key),
            Event::Mouse(m) => self.mouse(m),
            Event::Resize(w, h) => {
                self.size = (w, h);
                Vec::new()
            }
            Event::Sim(ev) => {
                self.sim(ev);
                Vec::new()
            }
            Event::Done(Ok(text)) => {
                self.say(text, false);
                Vec::new()
            }
            Event::Done(Err(failure)) => {
                self.say(failure.to_string(), true);
                Vec::new()
            }
            Event::Terminate => self.quit_commands(),
            Event::Suspend => vec![Command::Suspend],
        }
    }

    fn sim(&mut self, ev: SimEvent) {
        match ev {
            SimEvent::Update { epoch, snapshots } if epoch == self.epoch => {
                for s in &snapshots {
                    self.history.push(s);
                }
                if let Some(last) = snapshots.into_iter().last() {
                    if self.run_to.is_some_and(|d| last.t_days >= d - 1e-9) {
                        self.run_to = None;
                        // "running to day …" is done.
                        if self.message.as_ref().is_some_and(|m| !m.error) {
                            self.message = None;
                        }
                    }
                    self.latest = Some(last);
                }
            }
            SimEvent::Compare {
                epoch,
                snapshots,
                stopped,
            } if epoch == self.epoch => {
                if let Some(c) = &mut self.compare {
                    for s in &snapshots {
                        c.history.push(s);
                    }
                    if let Some(last) = snapshots.last() {
                        c.latest_t = last.t_days;
                    }
                    if stopped.is_some() {
                        c.stopped = stopped;
                    }
                }
            }
            SimEvent::Finished { epoch } if epoch == self.epoch => {
                self.run = RunState::Finished;
                self.run_to = None;
                // What was said while it ran is old news now.
                if self.message.as_ref().is_some_and(|m| !m.error) {
                    self.message = None;
                }
                self.known_ranges.retain(|(p, _)| *p != self.params);
                self.known_ranges
                    .push((self.params.clone(), self.history.ranges));
                if self.known_ranges.len() > KNOWN_RANGES {
                    self.known_ranges.remove(0);
                }
            }
            SimEvent::Stopped { epoch, error } if epoch == self.epoch => {
                self.run = RunState::Stopped(error);
                self.run_to = None;
                self.message = None;
            }
            SimEvent::Invalid {
                epoch,
                error,
                running,
            } if epoch == self.epoch => {
                self.params = *running;
                self.say(format!("parameters refused: {error}"), true);
            }
            SimEvent::Continued { epoch, result } if epoch == self.epoch => match result {
                Ok((params, day)) => {
                    self.continuing = None;
                    let before = self.in_force();
                    self.params = *params;
                    let k = self.params.protocol.partition_point(|s| s.day < day) + 1;
                    let after = protocol::resolve(&self.params)
                        .ok()
                        .and_then(|r| r.get(k - 1).cloned())
                        .unwrap_or_else(|| self.params.clone());
                    self.say(
                        format!(
                            "continued from day {} with {} (protocol step {k}: w writes it, r replays it)",
                            num(day),
                            changes_between(&before, &after).join(", ")
                        ),
                        false,
                    );
                }
                Err(why) => {
                    self.say(format!("cannot continue: {why}"), true);
                    // The panel comes back with the edits, as a refused key keeps them
                    // (unless something else was opened meanwhile).
                    if let Some(ed) = self.continuing.take()
                        && matches!(self.overlay, Overlay::None)
                    {
                        self.overlay = Overlay::Params(ed);
                    }
                }
            },
            SimEvent::Saved(Ok(text)) => self.say(text, false),
            SimEvent::Saved(Err(failure)) => self.say(failure.to_string(), true),
            SimEvent::Gone => {
                if !self.quit {
                    self.worker_gone = true;
                }
                self.quit = true;
            }
            _ => {} // news of a replaced run
        }
    }

    /// The range of `field` over a finished run of the running parameters, if one is known.
    pub fn known_range(&self, field: Field) -> Option<(f32, f32)> {
        self.known_ranges
            .iter()
            .rev()
            .find(|(p, _)| *p == self.params)
            .map(|(_, r)| r[field.index()])
            .filter(|r| r.0 <= r.1)
    }

    /// Locks the heatmap's colour range of `field` at [`lo`, `hi`], in the screen's units
    /// (what the legend shows: % for fractions, % sat for c, Pa for p, r/r̄ for r; the
    /// share's map is always [0, 1]), for every run until unlocked: what a lesson's scene
    /// or `L` sets. An error, changing nothing, unless `lo` < `hi`, both finite.
    pub fn lock_range(&mut self, field: Field, lo: f64, hi: f64) -> Result<(), BadRange> {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(BadRange { lo, hi });
        }
        self.unlock_range(field);
        self.locked_ranges.push((field, (lo, hi)));
        Ok(())
    }

    /// Unlocks the heatmap's colour range of `field` (back to its default).
    pub fn unlock_range(&mut self, field: Field) {
        self.locked_ranges.retain(|(f, _)| *f != field);
    }

    /// The range of `field` locked with [`App::lock_range`], in the screen's units.
    pub fn locked_range(&self, field: Field) -> Option<(f64, f64)> {
        self.locked_ranges
            .iter()
            .find(|(f, _)| *f == field)
            .map(|(_, r)| *r)
    }

    /// The colour scale of this run's heatmap ([`super::scale`]).
    pub fn colour_scale(&self) -> super::scale::ColourScale {
        super::scale::ColourScale::new(&super::scale::Source {
            field: self.field,
            params: &self.params,
            so_far: self.history.range(self.field),
            known: self.known_range(self.field),
            shared_with: self.shared_range(false),
            log_scale: self.log_scale,
            locked: self.locked_range(self.field),
        })
    }

    /// The heatmap field's range of the other run on a shared scale (`None` on
    /// independent scales or without a compared run): the compared run's for this one,
    /// this run's for the compared one (`of_compared`).
    pub fn shared_range(&self, of_compared: bool) -> Option<(f32, f32)> {
        if self.independent_scales {
            return None;
        }
        let other = self.compare.as_ref()?;
        if of_compared {
            self.history.range(self.field)
        } else {
            other.history.range(self.field)
        }
    }

    /// `L`: locks the shown field's colour range where it is, or unlocks a locked one.
    fn toggle_lock(&mut self) {
        let field = self.field;
        let name = field.name(false);
        if self.locked_range(field).is_some() {
            self.unlock_range(field);
            self.say(format!("heatmap {name}: range unlocked"), false);
            return;
        }
        if field == Field::Xi {
            self.say(format!("heatmap {name}: its range is always 0 to 1"), false);
            return;
        }
        let scale = self.colour_scale();
        match scale.map.range() {
            Some((lo, hi)) => {
                let f = units::scale(field, &self.params).0;
                if self.lock_range(field, lo * f, hi * f).is_ok() {
                    let show = |v: f64| units::show(field, &self.params, v);
                    let text = format!(
                        "heatmap {name}: range locked at {} to {} (L unlocks)",
                        show(lo),
                        show(hi)
                    );
                    self.say(text, false);
                }
            }
            None => self.say(format!("heatmap {name}: no range to lock yet"), false),
        }
    }

    /// The value of `series` that the strips show: at the solver's probe (recorded every
    /// step) at the cursor's time or live, or at a moved probe's node in the remembered
    /// row of the views' time.
    pub fn probe_value(&self, series: history::Series) -> Option<f64> {
        match (self.probe_row, self.cursor) {
            (Some(j), _) => self
                .view_row()
                .and_then(|r| r.fields[series.field().index()].get(j))
                .map(|&v| f64::from(v)),
            (None, Some(t)) => self.history.curves.value_at(series, t),
            (None, None) => self.latest.as_ref().map(|s| series.probe(s)),
        }
    }

    /// The probe's anisotropic time share that the strips show (in [0, 1], 1 anisotropic):
    /// that of the kept interval ending at the views' time (live: the newest), at the
    /// solver's probe or at a moved probe's node.
    pub fn probe_share(&self) -> Option<f64> {
        match (self.probe_row, self.cursor) {
            (Some(j), _) => self
                .view_row()
                .and_then(|r| r.fields[Field::Xi.index()].get(j))
                .map(|&v| f64::from(v)),
            (None, Some(t)) => self.history.curves.share_at(t),
            (None, None) => self.history.curves.share.last().copied(),
        }
    }

    /// Nodes of the remembered rows (0 before any).
    pub fn row_nodes(&self) -> usize {
        self.history.rows.last().map_or(0, |r| r.fields[0].len())
    }

    /// Where the strips' probe is, as a fraction of L (½ for the solver's probe).
    pub fn probe_fraction(&self) -> f64 {
        match self.probe_row {
            Some(j) => j as f64 / self.row_nodes().saturating_sub(1).max(1) as f64,
            None => 0.5,
        }
    }

    /// Moves the strips' probe by `steps` twentieths of L (up: towards the fluid).
    fn move_probe(&mut self, steps: i64) {
        let n = self.row_nodes();
        if n < 2 {
            return;
        }
        let last = (n - 1) as i64;
        let from = self.probe_row.map_or(last / 2, |j| j as i64);
        let step = (last / 20).max(1);
        self.probe_row = Some((from + steps * step).clamp(0, last) as usize);
    }

    /// A mouse event on the main screen: a click (or drag) on the heatmap moves the probe to
    /// that place and the cursor to that time; the wheel moves the cursor.
    fn mouse(&mut self, ev: MouseEvent) -> Vec<Command> {
        use crossterm::event::{MouseButton, MouseEventKind};
        if self.overlay != Overlay::None {
            return Vec::new();
        }
        match ev.kind {
            MouseEventKind::ScrollUp => self.act(Action::CursorForward),
            MouseEventKind::ScrollDown => self.act(Action::CursorBack),
            MouseEventKind::Down(MouseButton::Left) | MouseEventKind::Drag(MouseButton::Left) => {
                let Some(map) = self.drawn.heatmap_map else {
                    return Vec::new();
                };
                let inside = (map.left()..map.right()).contains(&ev.column)
                    && (map.top()..map.bottom()).contains(&ev.row);
                if !inside || self.history.rows.is_empty() {
                    return Vec::new();
                }
                let n = self.row_nodes();
                let frac_x = 1.0 - (f64::from(ev.row - map.y) + 0.5) / f64::from(map.height);
                self.probe_row = Some(((frac_x * (n - 1) as f64).round() as usize).min(n - 1));
                let t = (f64::from(ev.column - map.x) + 0.5) / f64::from(map.width)
                    * self.params.time.end_days;
                self.cursor = (t < self.latest_t()).then_some(t);
                Vec::new()
            }
            _ => Vec::new(),
        }
    }

    /// The newest state's time, days (0 before any).
    pub fn latest_t(&self) -> f64 {
        self.latest.as_ref().map_or(0.0, |s| s.t_days)
    }

    /// How far ←/→ move the cursor: 1/60 of the run, days (half a day for 30 days: 60
    /// presses cross an 80-column screen's heatmap once).
    pub fn cursor_step(&self) -> f64 {
        self.params.time.end_days / 60.0
    }

    /// The time the views show: the cursor's, or the newest state's when live.
    pub fn view_t(&self) -> f64 {
        self.cursor.unwrap_or_else(|| self.latest_t())
    }

    /// The remembered row the views show (the nearest before the cursor), if any.
    pub fn view_row(&self) -> Option<&Row> {
        history::row_at(&self.history.rows, self.view_t())
    }

    /// Starts a new epoch: forget the old run (but keep the baseline).
    fn restart(&mut self, cmd: SimCommand) -> Vec<Command> {
        self.epoch += 1;
        self.cursor = None;
        self.history = History::default();
        self.latest = None;
        self.run = RunState::Active;
        self.run_to = None;
        if let Some(c) = &mut self.compare {
            c.history = History::default();
            c.latest_t = 0.0;
            c.stopped = None;
        }
        vec![Command::Sim(cmd)]
    }

    /// Loads preset `index` with the session's `--set` changes (without them, said as an
    /// error, when they do not apply to it).
    fn load(&mut self, index: usize) -> Vec<Command> {
        let Some(p) = self.presets.get(index).cloned() else {
            return Vec::new();
        };
        self.preset_index = index;
        self.preset = p.clone();
        match overrides::apply(&p.params, &self.sets) {
            Ok(params) => {
                self.params = params;
                self.say(format!("loaded preset {}", p.name), false);
            }
            Err(e) => {
                self.params = p.params.clone();
                self.say(
                    format!("{e}; loaded preset {} without the --set changes", p.name),
                    true,
                );
            }
        }
        let running = Preset {
            params: self.params.clone(),
            ..p
        };
        self.restart(SimCommand::Load(Box::new(running)))
    }

    /// The parameters in force at the newest state: [`Self::params`] with the protocol
    /// steps applied so far (the protocol itself kept).
    pub fn in_force(&self) -> Params {
        let applied = self.history.changes.len();
        match applied
            .checked_sub(1)
            .and_then(|k| protocol::resolve(&self.params).ok()?.get(k).cloned())
        {
            Some(now) => Params {
                protocol: self.params.protocol.clone(),
                ..now
            },
            None => self.params.clone(),
        }
    }

    /// The parameters the session starts a preset with: the preset's with the `--set`
    /// changes (the preset's alone when they do not apply).
    pub fn session_params(&self) -> Params {
        overrides::apply(&self.preset.params, &self.sets)
            .unwrap_or_else(|_| self.preset.params.clone())
    }

    fn quit_commands(&mut self) -> Vec<Command> {
        self.quit = true;
        vec![Command::Sim(SimCommand::Quit), Command::Quit]
    }

    fn key(&mut self, key: KeyEvent) -> Vec<Command> {
        if key.kind == KeyEventKind::Release {
            return Vec::new();
        }
        // A first `q` with something unsaved only warns; any other key disarms it.
        let armed = std::mem::take(&mut self.quit_armed);
        // A message stays until the next key on the main screen (which may say another).
        if self.overlay == Overlay::None {
            self.message = None;
        }
        // Ctrl keys act everywhere, overlays included; Ctrl-C quits at once.
        match keymap::ctrl_action(&key) {
            Some(Action::Quit) => return self.quit_commands(),
            Some(action) => return self.act(action),
            None => {}
        }
        let pausing_overlay = matches!(self.overlay, Overlay::Help(_) | Overlay::Params(_));
        let mut cmds = self.key_in_overlay(key, armed);
        // Closing help or the panel resumes the run they paused.
        if pausing_overlay
            && self.overlay == Overlay::None
            && std::mem::take(&mut self.resume_on_close)
            && !self.quit
            && self.run == RunState::Active
        {
            self.paused = false;
            cmds.push(Command::Sim(SimCommand::Resume));
        }
        cmds
    }

    /// Pauses a running run while help or the panel is open (see `resume_on_close`).
    fn pause_for_overlay(&mut self) -> Vec<Command> {
        if self.paused || self.run != RunState::Active {
            return Vec::new();
        }
        self.paused = true;
        self.resume_on_close = true;
        vec![Command::Sim(SimCommand::Pause)]
    }

    /// A key on the main screen or in the open overlay.
    fn key_in_overlay(&mut self, key: KeyEvent, armed: bool) -> Vec<Command> {
        match std::mem::replace(&mut self.overlay, Overlay::None) {
            Overlay::None => match keymap::action(&key) {
                Some(Action::Quit) => match self.unsaved() {
                    Some(what) if !armed => {
                        self.quit_armed = true;
                        let hint = if self.baseline.is_some() && !what.contains("what-if") {
                            ""
                        } else {
                            " (w writes the what-if as a preset)"
                        };
                        self.say(format!("quitting loses {what}: q again quits{hint}"), false);
                        Vec::new()
                    }
                    _ => self.quit_commands(),
                },
                Some(action) => self.act(action),
                None => {
                    self.dirty = false;
                    Vec::new()
                }
            },
            // Every overlay closes on q and Esc, without quitting.
            Overlay::Help(scroll) => {
                // It stops at its last line (as the last frame drew it).
                self.overlay = overlays::help_key(scroll, &key, self.drawn.help_end);
                Vec::new()
            }
            Overlay::Picker(sel) => self.key_picker(key, sel),
            Overlay::GoTo(text) => match overlays::goto_key(text, &key) {
                overlays::GoTo::Stay(t) => {
                    self.overlay = Overlay::GoTo(t);
                    Vec::new()
                }
                overlays::GoTo::Close => Vec::new(),
                overlays::GoTo::Go(t) => self.go_to_day(&t),
            },
            Overlay::Params(ed) => self.key_params(key, ed),
        }
    }

    /// Does what a key of [`keymap::KEYMAP`] stands for.
    fn act(&mut self, action: Action) -> Vec<Command> {
        match action {
            Action::Quit => self.quit_commands(),
            Action::Suspend => vec![Command::Suspend],
            Action::TogglePause => {
                if self.run != RunState::Active {
                    self.say(
                        format!("the run is {}: r restarts it", self.state_label()),
                        false,
                    );
                    return Vec::new();
                }
                // Pressed while running to a day: stop there, paused.
                self.paused = !self.paused || self.run_to.is_some();
                self.run_to = None;
                vec![Command::Sim(if self.paused {
                    SimCommand::Pause
                } else {
                    SimCommand::Resume
                })]
            }
            Action::Step => {
                if self.run != RunState::Active {
                    self.say(
                        format!("the run is {}: r restarts it", self.state_label()),
                        false,
                    );
                    return Vec::new();
                }
                let mut cmds = Vec::new();
                if !self.paused {
                    self.paused = true;
                    cmds.push(Command::Sim(SimCommand::Pause));
                }
                cmds.push(Command::Sim(SimCommand::Step(1)));
                cmds
            }
            Action::Restart => {
                self.say("restarted from t = 0", false);
                self.restart(SimCommand::Reset)
            }
            Action::PreviousPreset => {
                let n = self.presets.len();
                self.load((self.preset_index + n - 1) % n.max(1))
            }
            Action::NextPreset => {
                let n = self.presets.len();
                self.load((self.preset_index + 1) % n.max(1))
            }
            Action::PickPreset => {
                self.overlay = Overlay::Picker(self.preset_index);
                Vec::new()
            }
            Action::Faster => self.change_speed(true),
            Action::Slower => self.change_speed(false),
            Action::NextField => {
                self.field = self.field.cycle(true);
                Vec::new()
            }
            Action::PreviousField => {
                self.field = self.field.cycle(false);
                Vec::new()
            }
            Action::CursorBack => {
                let step = self.cursor_step();
                let t = self.cursor.unwrap_or_else(|| self.latest_t());
                self.cursor = Some((t - step).max(0.0));
                Vec::new()
            }
            Action::CursorForward => {
                if let Some(t) = self.cursor {
                    let next = t + self.cursor_step();
                    self.cursor = (next < self.latest_t() - 1e-9).then_some(next);
                }
                Vec::new()
            }
            Action::ProbeUp => {
                self.move_probe(1);
                Vec::new()
            }
            Action::ProbeDown => {
                self.move_probe(-1);
                Vec::new()
            }
            Action::CursorStart => {
                self.cursor = Some(0.0);
                Vec::new()
            }
            Action::CursorLive => {
                self.cursor = None;
                Vec::new()
            }
            Action::ToggleLog => {
                self.log_scale = !self.log_scale;
                let what = if self.log_scale {
                    "heatmap colours on a log scale (fields whose values are all positive: c, φ)"
                } else {
                    "heatmap colours on a linear scale"
                };
                self.say(what, false);
                Vec::new()
            }
            Action::LockRange => {
                self.toggle_lock();
                Vec::new()
            }
            Action::ToggleSharedAxis => {
                self.shared_axis = !self.shared_axis;
                Vec::new()
            }
            Action::ToggleTheme => {
                self.colors.theme = self.colors.theme.toggled();
                Vec::new()
            }
            Action::ToggleView => {
                self.view = match self.view {
                    View::Probe => View::Profiles,
                    View::Profiles => View::Probe,
                };
                Vec::new()
            }
            Action::EditParameters => {
                self.overlay = Overlay::Params(Box::new(Editor::new(self.in_force())));
                self.pause_for_overlay()
            }
            Action::KeepBaseline => {
                if self.history.curves.is_empty() {
                    self.say("nothing to keep yet", false);
                } else {
                    let t = self.latest.as_ref().map_or(0.0, |s| s.t_days);
                    let label = format!("{} to day {t:.1}", self.run_name());
                    self.say(format!("baseline: {label}"), false);
                    let rows = &self.history.rows;
                    let every = rows.len().div_ceil(BASELINE_ROWS).max(1);
                    let mut kept: Vec<Row> = rows.iter().step_by(every).cloned().collect();
                    if let Some(last) = rows.last()
                        && kept.last() != Some(last)
                    {
                        kept.push(last.clone());
                    }
                    self.baseline = Some(Baseline {
                        label,
                        curves: self.history.curves.clone(),
                        rows: kept,
                    });
                }
                Vec::new()
            }
            Action::DropBaseline => {
                self.baseline = None;
                self.say("baseline cleared", false);
                Vec::new()
            }
            Action::WritePreset => {
                let mut cmds = self.write_preset();
                cmds.extend(self.write_bookmarks());
                cmds
            }
            Action::Picture | Action::PicturePng => {
                let ext = if action == Action::Picture {
                    "svg"
                } else {
                    "png"
                };
                let name = format!("{}-day{:.1}.{ext}", self.file_stem(), self.view_t());
                vec![Command::Picture {
                    path: self.out_dir.join(name),
                }]
            }
            Action::SaveRun => vec![Command::Sim(SimCommand::SaveRun {
                out_dir: self.out_dir.clone(),
                stem: self.file_stem(),
                preset: self.preset.name.clone(),
                overrides: self.sets.iter().map(Set::text).collect(),
            })],
            Action::Help => {
                self.overlay = Overlay::Help(0);
                self.pause_for_overlay()
            }
            Action::NextScene => match self.reveal() {
                Some(cmds) => cmds,
                None => {
                    let k = self.lesson.as_ref().map_or(0, |l| l.scene + 1);
                    self.go_to_scene(k)
                }
            },
            Action::PreviousScene => match self.lesson.as_ref().map(|l| l.scene) {
                Some(k) if k > 0 => self.go_to_scene(k - 1),
                Some(k) => self.go_to_scene(k),
                None => self.go_to_scene(0),
            },
            Action::GoToDay => {
                self.overlay = Overlay::GoTo(String::new());
                Vec::new()
            }
            Action::Bookmark => {
                self.toggle_bookmark();
                Vec::new()
            }
            Action::NextBookmark => {
                self.next_bookmark();
                Vec::new()
            }
            Action::ToggleMouse => {
                self.mouse = !self.mouse;
                self.say(
                    if self.mouse {
                        "mouse on: a click on the heatmap moves the probe and the cursor, the wheel the cursor (M: off, for the terminal's selection)"
                    } else {
                        "mouse off: the terminal selects and copies text (M: on)"
                    },
                    false,
                );
                vec![Command::Mouse(self.mouse)]
            }
            Action::SwapHeatmaps => {
                if self.compare.is_none() {
                    self.say("one run: c swaps the heatmaps of two (--compare)", false);
                } else {
                    self.show_compared = !self.show_compared;
                }
                Vec::new()
            }
            Action::ToggleScales => {
                self.independent_scales = !self.independent_scales;
                self.say(
                    if self.independent_scales {
                        "two runs on independent scales: each curve and heatmap on its own range"
                    } else {
                        "two runs on a shared scale"
                    },
                    false,
                );
                Vec::new()
            }
        }
    }

    fn change_speed(&mut self, up: bool) -> Vec<Command> {
        let max = Speed::LADDER.len() - 1;
        self.speed_index = if up {
            (self.speed_index + 1).min(max)
        } else {
            self.speed_index.saturating_sub(1)
        };
        vec![Command::Sim(SimCommand::SetSpeed(self.speed()))]
    }

    fn write_preset(&mut self) -> Vec<Command> {
        let name = self.run_name();
        // A what-if is not the base's run: none of the paper's figures, and a description
        // of what changed, in the file's own keys and units (CGS, like the values under
        // it), without the base's description (whose values it changed; the name says
        // the base).
        let (description, figures) = if self.is_what_if() {
            let file_changes = |was: &Params, now: &Params| -> Vec<String> {
                Key::all().filter_map(|k| k.file_change(was, now)).collect()
            };
            let mut changes = file_changes(&self.preset.params, &self.params);
            // The protocol steps the preset has not, with what each changes then.
            if let Ok(resolved) = protocol::resolve(&self.params) {
                let mut before = Params {
                    protocol: Vec::new(),
                    ..self.params.clone()
                };
                for (step, after) in self.params.protocol.iter().zip(&resolved) {
                    if !self.preset.params.protocol.contains(step) {
                        let what = file_changes(&before, after);
                        if !what.is_empty() {
                            changes.push(format!("from day {}: {}", step.day, what.join(", ")));
                        }
                    }
                    before = after.clone();
                }
            }
            (
                format!("What-if from {}: {}", self.preset.name, changes.join(", ")),
                Vec::new(),
            )
        } else {
            (self.preset.description.clone(), self.preset.figures.clone())
        };
        let preset = Preset {
            name: name.clone(),
            description,
            figures,
            params: self.params.clone(),
        };
        match preset.to_toml() {
            Ok(text) => vec![Command::WriteFile {
                path: self.out_dir.join(format!("{}.toml", self.file_stem())),
                text,
                params: Box::new(self.params.clone()),
            }],
            Err(e) => {
                self.say(format!("cannot write the preset: {e}"), true);
                Vec::new()
            }
        }
    }

    /// With bookmarks, a lesson of one scene per bookmark beside the preset `w` writes:
    /// each scene runs the builtin preset with the run's changes (as a `set` table) or,
    /// for a preset from a file, the preset file `w` writes (its name, which may be a free
    /// one beside a taken name, is put in by the loop: [`super::event::WRITTEN_PRESET`]).
    fn write_bookmarks(&mut self) -> Vec<Command> {
        if self.bookmarks.is_empty() {
            return Vec::new();
        }
        // A lesson's `set` table holds values from t = 0: a run with a protocol of its own
        // is named by the preset file `w` writes, which holds the protocol.
        let builtin = presets::builtin(&self.preset.name)
            .filter(|p| *p == self.preset && p.params.protocol == self.params.protocol);
        let (preset, sets) = match builtin {
            Some(p) => {
                let was = crate::model::schema::flatten(&p.params);
                let sets = crate::model::schema::flatten(&self.params)
                    .into_iter()
                    .zip(was)
                    .filter(|((_, n), (_, w))| n != w)
                    .map(|((key, value), _)| Set {
                        key,
                        value,
                        day: None,
                    })
                    .collect();
                (p.name, sets)
            }
            None => (super::event::WRITTEN_PRESET.to_string(), Vec::new()),
        };
        let text = crate::lesson::bookmarks_to_toml(
            &format!("Bookmarks of {}", self.run_name()),
            &preset,
            &sets,
            self.field,
            self.view,
            &self.bookmarks,
        );
        vec![Command::WriteLesson {
            path: self
                .out_dir
                .join(format!("{}-lesson.toml", self.file_stem())),
            text,
        }]
    }

    /// What the running parameters change from the preset's, in the screen's units and
    /// the panel's number format, one key each: `k_g 1.000e-5 → 1.000e-6 1/s`
    /// ([`Key::change`]), in the order of a preset file.
    pub fn changes(&self) -> Vec<String> {
        changes_between(&self.preset.params, &self.params)
    }

    /// Records that `params` were written as a preset (they are no longer unsaved).
    pub fn written(&mut self, params: &Params) {
        self.written = Some(params.clone());
    }

    /// What quitting now would lose: an unwritten what-if (beyond the command line's
    /// `--set`, which the same command starts again), a baseline.
    fn unsaved(&self) -> Option<&'static str> {
        let what_if =
            self.params != self.session_params() && self.written.as_ref() != Some(&self.params);
        match (what_if, self.baseline.is_some()) {
            (true, true) => Some("a what-if run and a baseline"),
            (true, false) => Some("a what-if run"),
            (false, true) => Some("a baseline"),
            (false, false) => None,
        }
    }

    fn key_picker(&mut self, key: KeyEvent, sel: usize) -> Vec<Command> {
        match overlays::picker_key(sel, &key, self.presets.len()) {
            Picked::Stay(sel) => self.overlay = Overlay::Picker(sel),
            Picked::Close => {}
            Picked::Load(i) => return self.load(i),
        }
        Vec::new()
    }

    fn key_params(&mut self, key: KeyEvent, ed: Box<Editor>) -> Vec<Command> {
        match ed.key(&key, &self.preset.params) {
            Edited::Stay(ed) => self.overlay = Overlay::Params(ed),
            Edited::Close => {}
            Edited::Refused(ed, e) => {
                self.say(format!("cannot run these values: {e}"), true);
                self.overlay = Overlay::Params(ed);
            }
            Edited::Apply(ed) => {
                // The edit's changes go to the values at t = 0; the protocol stays (the
                // preset's own with `d`).
                let changed = protocol::changed_values(&ed.from, &ed.params);
                let mut params = self.params.clone();
                for (&key, &value) in &changed {
                    if let Err(kind) = params.set(key, value) {
                        let e = overrides::SetError {
                            key: key.name().to_string(),
                            origin: overrides::Origin::Panel,
                            kind,
                        };
                        self.say(format!("cannot run these values: {}", e.detail()), true);
                        self.overlay = Overlay::Params(ed);
                        return Vec::new();
                    }
                }
                params.protocol = ed.params.protocol.clone();
                if let Err(e) = params.validate() {
                    self.say(format!("cannot run these values: {e}"), true);
                    self.overlay = Overlay::Params(ed);
                    return Vec::new();
                }
                self.params = params.clone();
                let started = if self.is_what_if() {
                    "what-if run started with the edited parameters"
                } else {
                    "restarted with the preset's parameters"
                };
                // An edited key that a protocol step sets again later takes that value then.
                let again: Vec<String> = params
                    .protocol
                    .iter()
                    .enumerate()
                    .filter_map(|(k, step)| {
                        let keys: Vec<&str> = step
                            .set
                            .keys()
                            .filter_map(|name| Key::parse(name))
                            .filter(|key| changed.contains_key(key))
                            .map(Key::symbol)
                            .collect();
                        (!keys.is_empty()).then(|| {
                            format!(
                                "protocol step {} (day {}) sets {} again",
                                k + 1,
                                num(step.day),
                                keys.join(", ")
                            )
                        })
                    })
                    .collect();
                if again.is_empty() {
                    self.say(started, false);
                } else {
                    self.say(format!("{started}; {}", again.join("; ")), false);
                }
                return self.restart(SimCommand::SetParams(Box::new(params)));
            }
            Edited::Continue(ed) => {
                let changed = protocol::changed_values(&ed.from, &ed.params);
                if changed.is_empty() {
                    self.say("no value changed: nothing to continue with", true);
                    self.overlay = Overlay::Params(ed);
                    return Vec::new();
                }
                if let Some(key) = changed.keys().find(|k| k.access() == Access::File) {
                    self.say(
                        format!(
                            "{} ({key}) may not change during a run: Enter restarts with it",
                            key.symbol()
                        ),
                        true,
                    );
                    self.overlay = Overlay::Params(ed);
                    return Vec::new();
                }
                self.continuing = Some(ed);
                return vec![Command::Sim(SimCommand::Continue(changed))];
            }
        }
        Vec::new()
    }
}
