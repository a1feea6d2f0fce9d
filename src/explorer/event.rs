//! The messages of the explorer: [`Event`]s flow into the app (keys, resizes, news from
//! the simulation), [`Command`]s flow out of it (to the worker, or I/O for the loop).

use crate::model::params::Params;
use crate::presets::Preset;
use crate::sim::SetupError;
use crate::sim::{Snapshot, SolverError};
use crossterm::event::{KeyEvent, MouseEvent};
use std::path::PathBuf;

/// Everything the app reacts to.
#[derive(Debug, Clone)]
pub enum Event {
    /// A key press.
    Key(KeyEvent),
    /// A mouse click, drag or wheel (with mouse capture on).
    Mouse(MouseEvent),
    /// The terminal changed size (columns, rows).
    Resize(u16, u16),
    /// News from the simulation worker.
    Sim(SimEvent),
    /// The result of an I/O command the loop carried out (a line to show the user).
    Done(Result<String, Failure>),
    /// A signal that ends the program (SIGTERM, SIGHUP, SIGINT, SIGQUIT, SIGUSR1), or the
    /// terminal's input ending: quit, restoring the terminal.
    Terminate,
    /// Ctrl-Z or SIGTSTP: give the terminal back and stop until `fg`.
    Suspend,
    /// The followed file's new text (`explore --follow`): a broadcasting explorer's screen
    /// as a share string.
    Shared(String),
    /// The terminal has taken every frame up to this one (counted from 1): it answered a
    /// question asked after it ([`crate::explorer::link::Acks`]). `u64::MAX`: the terminal
    /// stopped answering, and frames no longer wait for answers.
    Delivered(u64),
}

impl Event {
    /// True for what the user did or asked (keys, the mouse, a resize, a command's result, a
    /// signal): drawn at once, while the worker's news waits for the next frame (`--fps`).
    pub(crate) fn is_input(&self) -> bool {
        !matches!(self, Event::Sim(_) | Event::Delivered(_))
    }
}

/// What the worker reports. Every event carries the epoch of the run it belongs to: the
/// epoch grows by one on every restart (reset, load, new parameters), so the app can drop
/// news of a run it has already replaced.
#[derive(Debug, Clone)]
pub enum SimEvent {
    /// New states, oldest first, since the last update (batched so that at most ~30
    /// updates a second reach the UI): the steps the UI's history keeps (its stride), those
    /// that applied protocol steps, and the newest state last. A restart sends the t = 0
    /// state.
    Update {
        /// The run's epoch.
        epoch: u64,
        /// The states, oldest first.
        snapshots: Vec<Snapshot>,
    },
    /// The run reached `time.end_days`.
    Finished {
        /// The run's epoch.
        epoch: u64,
    },
    /// The solver gave up; the state stays at the last accepted step.
    Stopped {
        /// The run's epoch.
        epoch: u64,
        /// Why the solver gave up.
        error: SolverError,
    },
    /// The parameters of a restart were refused; the worker restarted `running` instead.
    Invalid {
        /// The epoch of the restart.
        epoch: u64,
        /// Why the parameters were refused.
        error: SetupError,
        /// The parameters running instead (those of the run before).
        running: Box<Params>,
    },
    /// New states of the compared run ([`SimCommand::SetCompare`]), oldest first, and
    /// whether its solver gave up after them.
    Compare {
        /// The run's epoch (the main run's).
        epoch: u64,
        /// The states, oldest first.
        snapshots: Vec<Snapshot>,
        /// Why its solver gave up, when it did.
        stopped: Option<SolverError>,
    },
    /// The answer to a [`SimCommand::Continue`]: the parameters running now (the protocol
    /// with the new step) and the day of the step, or why the change was refused.
    Continued {
        /// The run's epoch.
        epoch: u64,
        /// The new parameters and the step's day, or the reason of a refusal.
        result: Result<(Box<Params>, f64), ContinueError>,
    },
    /// The result of a [`SimCommand::SaveRun`]: a line to show the user. Not tied to an
    /// epoch: the files were written (or not) whatever ran since.
    Saved(Result<String, Failure>),
    /// The worker thread ended (normally only after [`SimCommand::Quit`]).
    Gone,
}

/// Why a file was not written or a run not started, for the status line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Failure {
    /// A file (a preset, a lesson, a picture) could not be written.
    #[error("cannot write {}: {reason}", .path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// What the system (or the encoder) said.
        reason: String,
    },
    /// A run could not be saved.
    #[error("cannot save into {}: {reason}", .path.display())]
    Save {
        /// The folder.
        path: std::path::PathBuf,
        /// What the system said.
        reason: String,
    },
    /// The compared run's parameters were refused.
    #[error("the compared run cannot start: {0}")]
    CompareStart(crate::sim::SetupError),
    /// The terminal's mouse capture could not be switched (`M`).
    #[error("cannot switch the mouse: {0}")]
    Mouse(String),
}

/// Why a live change ([`SimCommand::Continue`]) was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContinueError {
    /// The run reached its end.
    #[error("the run is at its end: nothing to continue (Enter restarts with the values)")]
    AtTheEnd,
    /// The run stopped.
    #[error("the run stopped: nothing to continue (Enter restarts with the values)")]
    Stopped,
    /// The simulation refused the new protocol.
    #[error(transparent)]
    Refused(#[from] crate::sim::ProtocolError),
}

/// How fast the worker advances while running.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// At most this many steps per (wall-clock) second.
    StepsPerSecond(f64),
    /// As fast as the solver goes (the UI still gets at most ~30 updates a second).
    Max,
}

impl Speed {
    /// The speeds `+` and `-` move along.
    pub const LADDER: [Speed; 10] = [
        Speed::StepsPerSecond(1.0),
        Speed::StepsPerSecond(3.0),
        Speed::StepsPerSecond(6.0),
        Speed::StepsPerSecond(12.0),
        Speed::StepsPerSecond(24.0),
        Speed::StepsPerSecond(48.0),
        Speed::StepsPerSecond(96.0),
        Speed::StepsPerSecond(240.0),
        Speed::StepsPerSecond(600.0),
        Speed::Max,
    ];
    /// Index of the default speed in [`Speed::LADDER`] (24 steps/s: one day a second at Δt = 1 h).
    pub const DEFAULT_INDEX: usize = 4;

    /// "24 steps/s" or "max".
    pub fn label(&self) -> String {
        match self {
            Speed::StepsPerSecond(s) if *s == 1.0 => "1 step/s".to_string(),
            Speed::StepsPerSecond(s) => format!("{s} steps/s"),
            Speed::Max => "max speed".to_string(),
        }
    }
}

/// Commands to the simulation worker.
#[derive(Debug, Clone)]
pub enum SimCommand {
    /// Stop advancing (the worker then sleeps on its command channel).
    Pause,
    /// Advance again at the current speed.
    Resume,
    /// Take this many steps now (used while paused).
    Step(u32),
    /// Restart the current parameters from t = 0.
    Reset,
    /// Restart from t = 0 with a preset.
    Load(Box<Preset>),
    /// Restart from t = 0 with these parameters (a what-if run).
    SetParams(Box<Params>),
    /// Continue the running simulation from its current state with these keys changed
    /// (the panel's `a`): recorded as a protocol step at the current day
    /// ([`crate::model::protocol`]), so a restart, `w` and `s` keep it; no restart. The
    /// answer is [`SimEvent::Continued`].
    Continue(std::collections::BTreeMap<crate::model::schema::Key, crate::model::schema::Value>),
    /// Change the speed.
    SetSpeed(Speed),
    /// Run (as fast as the solver goes, whatever the speed) to the first step at or after
    /// this day, then pause there: a lesson's scene, "go to day". Pause, Resume and every
    /// restart cancel it.
    RunTo(f64),
    /// Run these parameters beside the main run, from t = 0 in step with it (`--compare`),
    /// or stop running a second run (`None`). Both restart.
    SetCompare(Option<Box<Params>>),
    /// Write the run recorded so far (probe.csv, fields.csv and summary.json, which lists
    /// the protocol as applied) into `out_dir/STEM-stepN`, N the worker's last step; the
    /// answer is [`SimEvent::Saved`].
    SaveRun {
        /// The folder to write into.
        out_dir: PathBuf,
        /// The start of the new folder's name (the run's file stem).
        stem: String,
        /// The preset's name, for the summary.
        preset: String,
        /// The session's `--set` and `--at` changes as typed, for the summary.
        overrides: Vec<String>,
    },
    /// End the worker.
    Quit,
}

/// In a [`Command::WriteLesson`] text, the place of the name of the preset file the
/// [`Command::WriteFile`] before it wrote (a free name when the one asked for was taken).
pub(crate) const WRITTEN_PRESET: &str = "@written-preset@";

/// What the app asks for in response to an event. `update` does no I/O itself: the loop
/// carries these out and reports I/O results back as [`Event::Done`].
#[derive(Debug, Clone)]
pub enum Command {
    /// Send to the worker.
    Sim(SimCommand),
    /// Write `text` (the preset TOML file of `params`) atomically to `path`, or beside it
    /// under a free name when `path` is taken: nothing is overwritten.
    WriteFile {
        /// Where to write.
        path: PathBuf,
        /// The preset TOML text.
        text: String,
        /// The parameters the preset holds (recorded as written once it is).
        params: Box<Params>,
    },
    /// Write `text` (the screen's share string) atomically to `path`, or beside it under a
    /// free name.
    WriteShare {
        /// Where to write.
        path: PathBuf,
        /// The share string.
        text: String,
    },
    /// Write `text` (a lesson file of the run's bookmarks) atomically to `path`, or beside
    /// it under a free name.
    WriteLesson {
        /// Where to write.
        path: PathBuf,
        /// The lesson TOML text.
        text: String,
    },
    /// Write the screen as it is now to `path`, as the picture its extension names (SVG,
    /// PNG or text; SVG for any other), or beside it under a free name: nothing is
    /// overwritten.
    Picture {
        /// Where.
        path: PathBuf,
    },
    /// Suspend like any full-screen program: the loop restores the terminal, stops, and
    /// takes the terminal again on `fg`.
    Suspend,
    /// Capture the mouse (true) or leave it to the terminal (false).
    Mouse(bool),
    /// Leave the explorer.
    Quit,
}
