//! The parameter panel beyond its overlay ([`crate::explorer::overlays::Editor`]): what
//! its Enter and `a` do, and writing the running parameters as a preset (`w`).

use super::App;
use super::compare::changes_between;
use crate::explorer::event::{Command, SimCommand};
use crate::explorer::keymap::Action;
use crate::explorer::overlays::{Edited, Editor, Overlay};
use crate::model::overrides::{self, Set};
use crate::model::schema::{Access, Key};
use crate::model::units::num;
use crate::model::{Params, protocol};
use crate::presets::{self, Preset};
use crossterm::event::KeyEvent;

/// The parameter panel's state beyond the overlay.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// The parameter panel whose `a` (continue) waits for the worker's answer: reopened,
    /// with its edits, when the worker refuses.
    pub(super) continuing: Option<Box<Editor>>,
    /// The parameters last written with `w`.
    pub(super) written: Option<Params>,
}

impl App {
    pub(super) fn key_params(&mut self, key: KeyEvent, ed: Box<Editor>) -> Vec<Command> {
        match ed.key(&key, &self.preset.params) {
            Edited::Stay(ed) => self.display.overlay = Overlay::Params(ed),
            Edited::Close => {}
            Edited::Refused(ed, e) => {
                self.say(format!("cannot run these values: {e}"), true);
                self.display.overlay = Overlay::Params(ed);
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
                        self.display.overlay = Overlay::Params(ed);
                        return Vec::new();
                    }
                }
                params.protocol = ed.params.protocol.clone();
                if let Err(e) = params.validate() {
                    self.say(format!("cannot run these values: {e}"), true);
                    self.display.overlay = Overlay::Params(ed);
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
                    self.display.overlay = Overlay::Params(ed);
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
                    self.display.overlay = Overlay::Params(ed);
                    return Vec::new();
                }
                self.panel.continuing = Some(ed);
                return vec![Command::Sim(SimCommand::Continue(changed))];
            }
        }
        Vec::new()
    }

    pub(super) fn write_preset(&mut self) -> Vec<Command> {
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
    /// one beside a taken name, is put in by the loop: [`crate::explorer::event::WRITTEN_PRESET`]).
    pub(super) fn write_bookmarks(&mut self) -> Vec<Command> {
        if self.display.bookmarks.is_empty() {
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
            None => (
                crate::explorer::event::WRITTEN_PRESET.to_string(),
                Vec::new(),
            ),
        };
        let text = crate::lesson::bookmarks_to_toml(
            &format!("Bookmarks of {}", self.run_name()),
            &preset,
            &sets,
            self.field,
            self.view,
            &self.display.bookmarks,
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
        self.panel.written = Some(params.clone());
    }

    /// What quitting now would lose: an unwritten what-if (beyond the command line's
    /// `--set`, which the same command starts again), a baseline.
    pub(super) fn unsaved(&self) -> Option<&'static str> {
        let what_if = self.params != self.session_params()
            && self.panel.written.as_ref() != Some(&self.params);
        match (what_if, self.display.baseline.is_some()) {
            (true, true) => Some("a what-if run and a baseline"),
            (true, false) => Some("a what-if run"),
            (false, true) => Some("a baseline"),
            (false, false) => None,
        }
    }

    /// The actions of this part (the parameter panel and writing the preset); [`App::act`] sends it only these.
    pub(super) fn act_panel(&mut self, action: Action) -> Vec<Command> {
        match action {
            Action::EditParameters => {
                self.display.overlay = Overlay::Params(Box::new(Editor::new(self.in_force())));
                self.pause_for_overlay()
            }
            Action::WritePreset => {
                let mut cmds = self.write_preset();
                cmds.extend(self.write_bookmarks());
                cmds
            }
            _ => Vec::new(),
        }
    }
}
