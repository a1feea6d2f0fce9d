//! Following a share string ([`crate::explorer::share`]): this screen as one, and the
//! screen one describes set up or followed (a broadcasting explorer's).

use super::compare::Compared;
use super::lesson::LessonState;
use super::{App, RunState};
use crate::explorer::event::{Command, SimCommand};
use crate::explorer::keymap::Action;
use crate::explorer::share::{self, Locked, Opened, Share};
use crate::lesson::{self, Lesson, View};
use crate::model::overrides::Set;
use crate::presets::Preset;
use std::path::PathBuf;

/// The broadcasting explorer this one follows (`explore --follow FILE`).
#[derive(Debug, Clone, PartialEq)]
pub struct Following {
    /// The file the broadcaster rewrites with its share string.
    pub file: PathBuf,
    /// Following (`F` pauses and resumes it): each new screen of the broadcaster is
    /// applied at once.
    pub on: bool,
    /// The broadcaster's newest share string read, applied or not.
    pub latest: Option<String>,
    /// The broadcaster's header line when it was last applied (shown again once a run to
    /// its day is over).
    pub message: Option<super::Message>,
}

impl App {
    /// This screen as a [`Share`]. `broadcast`: for followers, so the newest day is left
    /// out while the run runs (they run along), and the string changes only with what the
    /// user does.
    pub fn share(&self, broadcast: bool) -> Share {
        let base = self.session_params();
        let running = broadcast && !self.paused && self.run == RunState::Active;
        Share {
            t: (!running).then(|| self.latest_t()),
            cursor: self.display.cursor,
            running,
            speed: self.control.speed_index,
            field: lesson::field_name(self.field).to_string(),
            profiles: self.view == View::Profiles,
            probe: self.display.probe_row,
            log: self.display.log_scale,
            shared_axis: self.display.shared_axis,
            independent: self.display.independent_scales,
            show_b: self.display.show_compared,
            sets: self.control.sets.iter().map(Set::text).collect(),
            changes: share::changed_keys(&base, &self.params),
            message: self
                .message
                .as_ref()
                .filter(|_| broadcast)
                .map(|m| m.text.clone()),
            error: broadcast && self.message.as_ref().is_some_and(|m| m.error),
            scene: self.lesson.as_ref().map_or(0, |l| l.scene + 1),
            revealed: self.lesson.as_ref().is_some_and(|l| l.revealed),
            preset: share::preset_source(&self.preset),
            compare: self
                .compare
                .as_ref()
                .map(|c| share::preset_source(&c.preset)),
            lesson: self
                .lesson
                .as_ref()
                .map(|l| share::source(&l.lesson.name, l.lesson.text.clone(), lesson::BUILTIN)),
            protocol: (self.params.protocol != base.protocol).then(|| self.params.protocol.clone()),
            locked: self
                .display
                .locked_ranges
                .iter()
                .map(|(f, (lo, hi))| Locked {
                    field: lesson::field_name(*f).to_string(),
                    lo: *lo,
                    hi: *hi,
                })
                .collect(),
        }
    }

    /// Sets up the screen `o` describes (its run, lesson, view and day) without telling the
    /// worker: for an app whose worker is made after ([`App::worker`] then runs to the day).
    pub fn set_up_share(&mut self, o: &Opened) {
        self.lesson = o.lesson.as_ref().map(|(l, k, revealed)| LessonState {
            lesson: l.clone(),
            scene: *k,
            revealed: *revealed,
        });
        self.control.preset_index = match self.control.presets.iter().position(|p| *p == o.preset) {
            Some(i) => i,
            None => {
                self.control.presets.push(o.preset.clone());
                self.control.presets.len() - 1
            }
        };
        self.preset = o.preset.clone();
        self.control.sets.clone_from(&o.sets);
        self.params = o.params.clone();
        self.compare = o
            .compare
            .clone()
            .map(|p| Compared::new(p, &self.control.sets));
        self.share_view(o);
        match o.share.t {
            Some(t) => {
                self.paused = true;
                self.run_to = Some(t);
            }
            None => {
                self.paused = false;
                self.run_to = None;
            }
        }
    }

    /// The view of `o` (the field, the left panel, the probe, the scales, the cursor).
    fn share_view(&mut self, o: &Opened) {
        let s = &o.share;
        self.field = o.field;
        self.view = if s.profiles {
            View::Profiles
        } else {
            View::Probe
        };
        self.display.probe_row = s.probe;
        self.display.log_scale = s.log;
        self.display.shared_axis = s.shared_axis;
        self.display.independent_scales = s.independent;
        self.display.show_compared = s.show_b;
        self.display.cursor = s.cursor;
        self.display.locked_ranges = s
            .locked
            .iter()
            .filter_map(|l| Some((share::field_named(&l.field).ok()?, (l.lo, l.hi))))
            .collect();
        self.control.speed_index = s.speed;
    }

    /// Follows `o` (a broadcasting explorer's screen): its run restarted when it is another
    /// run, then its view, its day (run to, or the cursor) or its running.
    pub(crate) fn follow_share(&mut self, o: &Opened) -> Vec<Command> {
        let lesson_at = |l: &Option<(Lesson, usize, bool)>| {
            l.as_ref().map(|(l, k, r)| (l.name.clone(), *k, *r))
        };
        let same_run = self.preset == o.preset
            && self.control.sets == o.sets
            && self.params == o.params
            && self.compare.as_ref().map(|c| &c.preset) == o.compare.as_ref()
            && lesson_at(
                &self
                    .lesson
                    .as_ref()
                    .map(|l| (l.lesson.clone(), l.scene, l.revealed)),
            ) == lesson_at(&o.lesson);
        let speed = self.control.speed_index;
        let mut cmds = Vec::new();
        if same_run {
            self.share_view(o);
        } else {
            self.set_up_share(o);
            cmds.extend(self.restart(SimCommand::SetCompare(
                self.compare.as_ref().map(|c| Box::new(c.params.clone())),
            )));
            let running = Preset {
                params: self.params.clone(),
                ..self.preset.clone()
            };
            cmds.extend(self.restart(SimCommand::Load(Box::new(running))));
            // A restart forgets the cursor.
            self.display.cursor = o.share.cursor;
        }
        if self.control.speed_index != speed || !same_run {
            cmds.push(Command::Sim(SimCommand::SetSpeed(self.speed())));
        }
        match o.share.t {
            None => {
                self.paused = false;
                self.run_to = None;
                cmds.push(Command::Sim(SimCommand::Resume));
            }
            Some(t) if t > self.latest_t() + 1e-9 || !same_run => {
                self.paused = true;
                self.run_to = Some(t);
                cmds.push(Command::Sim(SimCommand::RunTo(t)));
            }
            Some(t) => {
                // At or past the day already: paused, the cursor there when past it.
                self.paused = true;
                self.run_to = None;
                if t < self.latest_t() - 1e-9 && o.share.cursor.is_none() {
                    self.display.cursor = Some(t);
                }
                cmds.push(Command::Sim(SimCommand::Pause));
            }
        }
        cmds
    }

    /// The followed file's new text: the broadcaster's screen, applied at once while
    /// following, kept for `F` otherwise.
    pub(super) fn shared(&mut self, text: &str) -> Vec<Command> {
        let Some(f) = &mut self.following else {
            return Vec::new();
        };
        let text = text.trim();
        if text.is_empty() || f.latest.as_deref() == Some(text) {
            return Vec::new();
        }
        f.latest = Some(text.to_string());
        if f.on {
            self.apply_followed()
        } else {
            Vec::new()
        }
    }

    /// The broadcaster's newest screen, applied (an error said, not fatal: the next one
    /// may open).
    fn apply_followed(&mut self) -> Vec<Command> {
        let Some(f) = &self.following else {
            return Vec::new();
        };
        let Some(text) = f.latest.clone() else {
            return Vec::new();
        };
        let file = f.file.display().to_string();
        match share::open_text(&text) {
            Ok(o) => match crate::sim::cost::refusal(&o.params) {
                Some(refused) => {
                    self.say(format!("following {file}: {refused}"), true);
                    Vec::new()
                }
                None => {
                    let cmds = self.follow_share(&o);
                    // The screen as the broadcaster's, its message too.
                    self.message = o.share.message.clone().map(|text| super::Message {
                        text,
                        error: o.share.error,
                    });
                    if let Some(f) = &mut self.following {
                        f.message.clone_from(&self.message);
                    }
                    cmds
                }
            },
            Err(e) => {
                self.say(format!("following {file}: {e}"), true);
                Vec::new()
            }
        }
    }

    /// The actions of this part: `y` (the screen as a share string) and `F` (following).
    pub(super) fn act_follow(&mut self, action: Action) -> Vec<Command> {
        match action {
            Action::Share => {
                let text = share::encode(&self.share(false));
                self.display.share_shown = Some(text.clone());
                let name = format!("{}-day{:.1}.share.txt", self.file_stem(), self.view_t());
                vec![Command::WriteShare {
                    path: self.out_dir.join(name),
                    text,
                }]
            }
            Action::ToggleFollow => {
                let Some(f) = &mut self.following else {
                    self.say(
                        "not following: explore --follow FILE follows an explorer started with --broadcast FILE",
                        false,
                    );
                    return Vec::new();
                };
                f.on = !f.on;
                if f.on {
                    match self.apply_followed() {
                        cmds if self.message.is_none() => {
                            self.say("following again (F: look around on your own)", false);
                            cmds
                        }
                        cmds => cmds,
                    }
                } else {
                    self.say("paused following: look around; F follows again", false);
                    Vec::new()
                }
            }
            _ => Vec::new(),
        }
    }
}
