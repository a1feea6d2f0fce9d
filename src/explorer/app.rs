//! The explorer's state and its pure update function (The Elm Architecture): an
//! [`Event`] comes in, the state changes, [`Command`]s go out. No I/O, no clocks.
//!
//! The state is split by concern, each part in its own module with the functions that
//! change it: the run's control ([`Control`]: running, pausing, stepping, speed, the
//! worker's commands), what the screen shows ([`ViewState`], [`Screen`]: the cursor, the
//! probe, the overlays, the scales, the baseline), the parameter panel ([`Panel`]), the
//! lesson ([`LessonState`]) and the compared run ([`Compared`]). [`App::update`]
//! dispatches to them, and so does `act` for the keys' actions.

mod compare;
mod follow;
mod lesson;
mod panel;
mod run;
mod view;

pub use compare::{Compared, changes_between};
pub use follow::Following;
pub use lesson::LessonState;
pub use panel::Panel;
pub use run::Control;
pub use view::{BASELINE_ROWS, BadRange, Baseline, Drawn, KNOWN_RANGES, Screen, ViewState};

use super::event::{Command, Event, SimCommand, Speed};
use super::history::History;
use super::keymap::{self, Action};
use super::overlays::{self, Overlay};
use super::theme::{ColorMode, Palette, Theme};
use crate::lesson::Lesson;
use crate::model::Params;
use crate::model::overrides::{self, Set};
use crate::presets::{self, Preset};
use crate::sim::Field;
use crate::sim::{Snapshot, SolverError};
use crossterm::event::{KeyEvent, KeyEventKind};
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

pub use crate::lesson::View;

/// The whole state of the explorer. `field`, `view`, `ascii`, `figure`, `run`, `run_to`,
/// `paused`, `message` and `lesson` are set from outside the app (the `snapshot`
/// command, pictures), so they stay here beside what every part reads: the preset, its
/// parameters and what is remembered of the run.
#[derive(Debug)]
pub struct App {
    /// The preset as loaded.
    pub preset: Preset,
    /// The parameters running now (differ from `preset.params` in a what-if run).
    pub params: Params,
    /// True while the run is paused.
    pub paused: bool,
    /// Where the run is.
    pub run: RunState,
    /// The day the run is running to and pauses at (a scene, "go to day"), if any.
    pub run_to: Option<f64>,
    /// The newest state of the current run (`None` until the worker sends one).
    pub latest: Option<Snapshot>,
    /// What is remembered of the current run.
    pub history: History,
    /// The field the heatmap shows.
    pub field: Field,
    /// What the left panel shows.
    pub view: View,
    /// The line shown in the header, if any.
    pub message: Option<Message>,
    /// Everything in pure ASCII.
    pub ascii: bool,
    /// Drawn as a clean figure ([`Options::figure`]).
    pub figure: bool,
    /// Where `w` and `s` write.
    pub out_dir: PathBuf,
    /// The run's control: presets, epoch, speed, quitting.
    pub control: Control,
    /// What the screen shows of the run: cursor, probe, overlay, scales, baseline,
    /// bookmarks.
    pub display: ViewState,
    /// The screen itself: size, what was drawn, colours, mouse.
    pub screen: Screen,
    /// The parameter panel's state beyond the overlay.
    pub panel: Panel,
    /// The lesson stepped through, if any.
    pub lesson: Option<LessonState>,
    /// The run compared with this one (`--compare`, a lesson's scene), if any.
    pub compare: Option<Compared>,
    /// The broadcasting explorer this one follows (`explore --follow`), if any.
    pub following: Option<Following>,
    dirty: bool,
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
            preset,
            params,
            paused: options.paused,
            run: RunState::Active,
            run_to: None,
            latest: None,
            history: History::default(),
            field: Field::Xi,
            view: View::Probe,
            message,
            ascii: options.ascii,
            figure: options.figure,
            out_dir: options.out_dir,
            control: Control::new(list, preset_index, options.sets, options.speed_index),
            display: ViewState::default(),
            screen: Screen::new(Palette::new(options.colors, options.theme), options.mouse),
            panel: Panel::default(),
            lesson: None,
            compare: None,
            following: None,
            dirty: true,
        };
        if let Some(c) = options.compare {
            app.compare = Some(Compared::new(c, &app.control.sets));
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
            app.control.epoch = 1;
        }
        app
    }

    /// Replaces the presets `[`, `]` and `p` choose from (the current preset is added to
    /// them when it is not one of them).
    pub fn with_presets(mut self, mut list: Vec<Preset>) -> Self {
        self.control.preset_index = match list.iter().position(|p| *p == self.preset) {
            Some(i) => i,
            None => {
                list.push(self.preset.clone());
                list.len() - 1
            }
        };
        self.control.presets = list;
        self
    }

    /// True once the user asked to quit (or the worker is gone).
    pub fn should_quit(&self) -> bool {
        self.control.quit
    }

    /// True when something changed since the last frame: the view must be redrawn.
    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// True (once) when something changed since the last call: the view must be redrawn.
    pub(crate) fn take_dirty(&mut self) -> bool {
        std::mem::replace(&mut self.dirty, false)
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
        if let Event::Delivered(_) = event {
            // The loop's business (when the next frame may go), not the screen's.
            return Vec::new();
        }
        self.dirty = true;
        match event {
            Event::Key(key) => self.key(key),
            Event::Mouse(m) => self.mouse(m),
            Event::Resize(w, h) => {
                self.screen.size = (w, h);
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
            Event::Shared(text) => self.shared(&text),
            Event::Delivered(_) => Vec::new(),
        }
    }

    fn quit_commands(&mut self) -> Vec<Command> {
        self.control.quit = true;
        vec![Command::Sim(SimCommand::Quit), Command::Quit]
    }

    fn key(&mut self, key: KeyEvent) -> Vec<Command> {
        if key.kind == KeyEventKind::Release {
            return Vec::new();
        }
        // A first `q` with something unsaved only warns; any other key disarms it.
        let armed = std::mem::take(&mut self.control.quit_armed);
        // A message stays until the next key on the main screen (which may say another).
        if self.display.overlay == Overlay::None {
            self.message = None;
            self.display.share_shown = None;
        }
        // Ctrl keys act everywhere, overlays included; Ctrl-C quits at once.
        match keymap::ctrl_action(&key) {
            Some(Action::Quit) => return self.quit_commands(),
            Some(action) => return self.act(action),
            None => {}
        }
        let pausing_overlay = matches!(self.display.overlay, Overlay::Help(_) | Overlay::Params(_));
        let mut cmds = self.key_in_overlay(key, armed);
        // Closing help or the panel resumes the run they paused.
        if pausing_overlay
            && self.display.overlay == Overlay::None
            && std::mem::take(&mut self.control.resume_on_close)
            && !self.control.quit
            && self.run == RunState::Active
        {
            self.paused = false;
            cmds.push(Command::Sim(SimCommand::Resume));
        }
        cmds
    }

    /// A key on the main screen or in the open overlay.
    fn key_in_overlay(&mut self, key: KeyEvent, armed: bool) -> Vec<Command> {
        match std::mem::replace(&mut self.display.overlay, Overlay::None) {
            Overlay::None => match keymap::action(&key) {
                Some(Action::Quit) => match self.unsaved() {
                    Some(what) if !armed => {
                        self.control.quit_armed = true;
                        let hint = if self.display.baseline.is_some() && !what.contains("what-if") {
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
                self.display.overlay = overlays::help_key(scroll, &key, self.screen.drawn.help_end);
                Vec::new()
            }
            Overlay::Picker(sel) => self.key_picker(key, sel),
            Overlay::GoTo(text) => match overlays::goto_key(text, &key) {
                overlays::GoTo::Stay(t) => {
                    self.display.overlay = Overlay::GoTo(t);
                    Vec::new()
                }
                overlays::GoTo::Close => Vec::new(),
                overlays::GoTo::Go(t) => self.go_to_day(&t),
            },
            Overlay::Params(ed) => self.key_params(key, ed),
        }
    }

    /// Does what a key of [`keymap::KEYMAP`] stands for: each concern's actions go to its
    /// part (its module: run, view, panel, lesson, compare).
    fn act(&mut self, action: Action) -> Vec<Command> {
        use Action as A;
        match action {
            A::Quit => self.quit_commands(),
            A::Suspend => vec![Command::Suspend],
            A::TogglePause
            | A::Step
            | A::Restart
            | A::PreviousPreset
            | A::NextPreset
            | A::PickPreset
            | A::Faster
            | A::Slower
            | A::GoToDay
            | A::SaveRun => self.act_run(action),
            A::NextField
            | A::PreviousField
            | A::CursorBack
            | A::CursorForward
            | A::ProbeUp
            | A::ProbeDown
            | A::CursorStart
            | A::CursorLive
            | A::ToggleLog
            | A::LockRange
            | A::ToggleSharedAxis
            | A::ToggleTheme
            | A::ToggleView
            | A::KeepBaseline
            | A::DropBaseline
            | A::Picture
            | A::PicturePng
            | A::Help
            | A::Bookmark
            | A::NextBookmark
            | A::ToggleMouse => self.act_view(action),
            A::EditParameters | A::WritePreset => self.act_panel(action),
            A::NextScene | A::PreviousScene => self.act_lesson(action),
            A::SwapHeatmaps | A::ToggleScales => self.act_compare(action),
            A::Share | A::ToggleFollow => self.act_follow(action),
        }
    }
}
