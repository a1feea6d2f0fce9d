//! The run's control: running, pausing, stepping, its speed, the presets it loads, the
//! worker's commands and the news the worker sends back.

use super::compare::changes_between;
use super::view::KNOWN_RANGES;
use super::{App, RunState};
use crate::explorer::event::{Command, SimCommand, SimEvent, Speed};
use crate::explorer::history::History;
use crate::explorer::keymap::Action;
use crate::explorer::overlays::{self, Overlay, Picked};
use crate::explorer::worker::Worker;
use crate::model::overrides::{self, Set};
use crate::model::units::num;
use crate::model::{Params, protocol};
use crate::presets::Preset;
use crossterm::event::KeyEvent;

/// The run's control: which preset runs and how, and the worker's epoch.
#[derive(Debug, Clone, PartialEq)]
pub struct Control {
    /// The presets `[`, `]` and `p` choose from.
    pub presets: Vec<Preset>,
    /// Index in [`Self::presets`] of the preset loaded.
    pub preset_index: usize,
    /// The session's `--set` changes, applied to every preset it loads
    /// ([`super::Options::sets`]).
    pub sets: Vec<Set>,
    /// The current run's epoch: one more on every restart; news of older epochs is dropped.
    pub epoch: u64,
    /// Index into [`Speed::LADDER`].
    pub speed_index: usize,
    /// Opening help or the panel paused a running run: closing it resumes.
    pub(super) resume_on_close: bool,
    pub(super) quit: bool,
    /// `q` was pressed once with something unsaved: the next `q` quits.
    pub(super) quit_armed: bool,
    pub(super) worker_gone: bool,
}

impl Control {
    /// Control of a run of `presets[preset_index]` with `sets`, at speed `speed_index`.
    pub(super) fn new(
        presets: Vec<Preset>,
        preset_index: usize,
        sets: Vec<Set>,
        speed_index: usize,
    ) -> Self {
        Self {
            presets,
            preset_index,
            sets,
            epoch: 0,
            speed_index: speed_index.min(Speed::LADDER.len() - 1),
            resume_on_close: false,
            quit: false,
            quit_armed: false,
            worker_gone: false,
        }
    }
}

impl App {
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
    pub(super) fn opening(&self) -> Vec<SimCommand> {
        let mut cmds = Vec::new();
        if let Some(c) = &self.compare {
            cmds.push(SimCommand::SetCompare(Some(Box::new(c.params.clone()))));
        }
        if let Some(day) = self.run_to {
            cmds.push(SimCommand::RunTo(day));
        }
        cmds
    }

    /// Runs to `day` and pauses there (or, for a day already run, moves the cursor to it).
    pub(super) fn go_to_day(&mut self, text: &str) -> Vec<Command> {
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
            self.display.cursor = (day < self.latest_t() - 1e-9).then_some(day);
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
        self.display.cursor = None;
        self.paused = true;
        self.run_to = Some(day);
        self.say(format!("running to day {} (then paused)", num(day)), false);
        vec![Command::Sim(SimCommand::RunTo(day))]
    }

    /// The speed the worker runs at.
    pub fn speed(&self) -> Speed {
        Speed::LADDER[self.control.speed_index.min(Speed::LADDER.len() - 1)]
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

    /// True when the worker thread ended without being asked to.
    pub fn worker_gone(&self) -> bool {
        self.control.worker_gone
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

    pub(super) fn sim(&mut self, ev: SimEvent) {
        match ev {
            SimEvent::Update { epoch, snapshots } if epoch == self.control.epoch => {
                for s in &snapshots {
                    self.history.push(s);
                }
                if let Some(last) = snapshots.into_iter().last() {
                    if self.run_to.is_some_and(|d| last.t_days >= d - 1e-9) {
                        self.run_to = None;
                        // "running to day …" is done (a follower shows the broadcaster's
                        // line again: it went to the day, the broadcaster was there).
                        if self.message.as_ref().is_some_and(|m| !m.error) {
                            self.message = self
                                .following
                                .as_ref()
                                .filter(|f| f.on)
                                .and_then(|f| f.message.clone());
                        }
                    }
                    self.latest = Some(last);
                }
            }
            SimEvent::Compare {
                epoch,
                snapshots,
                stopped,
            } if epoch == self.control.epoch => {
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
            SimEvent::Finished { epoch } if epoch == self.control.epoch => {
                self.run = RunState::Finished;
                self.run_to = None;
                // What was said while it ran is old news now.
                if self.message.as_ref().is_some_and(|m| !m.error) {
                    self.message = None;
                }
                self.display.known_ranges.retain(|(p, _)| *p != self.params);
                self.display
                    .known_ranges
                    .push((self.params.clone(), self.history.ranges));
                if self.display.known_ranges.len() > KNOWN_RANGES {
                    self.display.known_ranges.remove(0);
                }
            }
            SimEvent::Stopped { epoch, error } if epoch == self.control.epoch => {
                self.run = RunState::Stopped(error);
                self.run_to = None;
                self.message = None;
            }
            SimEvent::Invalid {
                epoch,
                error,
                running,
            } if epoch == self.control.epoch => {
                self.params = *running;
                self.say(format!("parameters refused: {error}"), true);
            }
            SimEvent::Continued { epoch, result } if epoch == self.control.epoch => match result {
                Ok((params, day)) => {
                    self.panel.continuing = None;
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
                    if let Some(ed) = self.panel.continuing.take()
                        && matches!(self.display.overlay, Overlay::None)
                    {
                        self.display.overlay = Overlay::Params(ed);
                    }
                }
            },
            SimEvent::Saved(Ok(text)) => self.say(text, false),
            SimEvent::Saved(Err(failure)) => self.say(failure.to_string(), true),
            SimEvent::Gone => {
                if !self.control.quit {
                    self.control.worker_gone = true;
                }
                self.control.quit = true;
            }
            _ => {} // news of a replaced run
        }
    }

    /// Starts a new epoch: forget the old run (but keep the baseline).
    pub(super) fn restart(&mut self, cmd: SimCommand) -> Vec<Command> {
        self.control.epoch += 1;
        self.display.cursor = None;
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
    pub(super) fn load(&mut self, index: usize) -> Vec<Command> {
        let Some(p) = self.control.presets.get(index).cloned() else {
            return Vec::new();
        };
        self.control.preset_index = index;
        self.preset = p.clone();
        match overrides::apply(&p.params, &self.control.sets) {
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
    pub(crate) fn session_params(&self) -> Params {
        overrides::apply(&self.preset.params, &self.control.sets)
            .unwrap_or_else(|_| self.preset.params.clone())
    }

    pub(super) fn change_speed(&mut self, up: bool) -> Vec<Command> {
        let max = Speed::LADDER.len() - 1;
        self.control.speed_index = if up {
            (self.control.speed_index + 1).min(max)
        } else {
            self.control.speed_index.saturating_sub(1)
        };
        vec![Command::Sim(SimCommand::SetSpeed(self.speed()))]
    }

    pub(super) fn key_picker(&mut self, key: KeyEvent, sel: usize) -> Vec<Command> {
        match overlays::picker_key(sel, &key, self.control.presets.len()) {
            Picked::Stay(sel) => self.display.overlay = Overlay::Picker(sel),
            Picked::Close => {}
            Picked::Load(i) => return self.load(i),
        }
        Vec::new()
    }

    /// Pauses a running run while help or the panel is open (see `resume_on_close`).
    pub(super) fn pause_for_overlay(&mut self) -> Vec<Command> {
        if self.paused || self.run != RunState::Active {
            return Vec::new();
        }
        self.paused = true;
        self.control.resume_on_close = true;
        vec![Command::Sim(SimCommand::Pause)]
    }

    /// The newest state's time, days (0 before any).
    pub fn latest_t(&self) -> f64 {
        self.latest.as_ref().map_or(0.0, |s| s.t_days)
    }

    /// The actions of this part (running, pausing, stepping, speed, presets, going to a day, saving the run); [`App::act`] sends it only these.
    pub(super) fn act_run(&mut self, action: Action) -> Vec<Command> {
        match action {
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
                let n = self.control.presets.len();
                self.load((self.control.preset_index + n - 1) % n.max(1))
            }
            Action::NextPreset => {
                let n = self.control.presets.len();
                self.load((self.control.preset_index + 1) % n.max(1))
            }
            Action::PickPreset => {
                self.display.overlay = Overlay::Picker(self.control.preset_index);
                Vec::new()
            }
            Action::Faster => self.change_speed(true),
            Action::Slower => self.change_speed(false),
            Action::SaveRun => vec![Command::Sim(SimCommand::SaveRun {
                out_dir: self.out_dir.clone(),
                stem: self.file_stem(),
                preset: self.preset.name.clone(),
                overrides: self.control.sets.iter().map(Set::text).collect(),
            })],
            Action::GoToDay => {
                self.display.overlay = Overlay::GoTo(String::new());
                Vec::new()
            }
            _ => Vec::new(),
        }
    }
}
