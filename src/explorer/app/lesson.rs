//! A lesson stepped through: its scenes, each setting up a run, and question scenes
//! that wait for their answer.

use super::App;
use super::compare::Compared;
use crate::explorer::event::{Command, SimCommand};
use crate::explorer::keymap::Action;
use crate::lesson::Lesson;
use crate::model::units;
use crate::presets::Preset;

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

impl App {
    /// Sets up scene `k` of the lesson (its preset, changes, compared run, view, field and
    /// day) without telling the worker: the caller restarts it.
    pub(super) fn enter_scene(&mut self, k: usize) {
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
        self.control.sets = scene.sets.clone();
        self.field = scene.field;
        self.view = scene.view;
        self.display.probe_row = None;
        self.display.cursor = None;
        self.compare = scene.compare.map(|p| Compared::new(p, &self.control.sets));
        self.control.preset_index =
            match self.control.presets.iter().position(|p| *p == scene.preset) {
                Some(i) => i,
                None => {
                    self.control.presets.push(scene.preset.clone());
                    self.control.presets.len() - 1
                }
            };
        self.preset = scene.preset;
        self.params = self.session_params();
        // The scene's colour range (model units, shown in the screen's), and no other lock:
        // a scene is set up exactly as the file has it.
        self.display.locked_ranges.clear();
        for (field, (lo, hi)) in scene.range {
            let f = units::scale(field, &self.params).0;
            let _ = self.lock_range(field, lo * f, hi * f);
        }
        self.paused = true;
        self.run_to = Some(day);
    }

    /// Shows the caption of a question scene waiting for it, and runs to the scene's day
    /// (the answer); `None` when the scene shows it already.
    pub(super) fn reveal(&mut self) -> Option<Vec<Command>> {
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
    pub(crate) fn reveal_scene(&mut self) {
        let _ = self.reveal();
    }

    /// Goes to scene `k` of the lesson: restarts the worker on it and runs to its day.
    pub(super) fn go_to_scene(&mut self, k: usize) -> Vec<Command> {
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

    /// The actions of this part (the lesson's scenes); [`App::act`] sends it only these.
    pub(super) fn act_lesson(&mut self, action: Action) -> Vec<Command> {
        match action {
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
            _ => Vec::new(),
        }
    }
}
