//! The run compared with the main one (`--compare`, a lesson's scene): run beside it, in
//! step, on a shared scale or each on its own.

use super::App;
use crate::explorer::event::Command;
use crate::explorer::history::{self, History, Series};
use crate::explorer::keymap::Action;
use crate::model::overrides::{self, Set};
use crate::model::schema::Key;
use crate::model::units::num;
use crate::model::{Params, protocol};
use crate::presets::Preset;
use crate::sim::SolverError;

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
    pub(super) fn new(preset: Preset, sets: &[Set]) -> Self {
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

impl App {
    /// The heatmap field's range of the other run on a shared scale (`None` on
    /// independent scales or without a compared run): the compared run's for this one,
    /// this run's for the compared one (`of_compared`).
    pub(crate) fn shared_range(&self, of_compared: bool) -> Option<(f32, f32)> {
        if self.display.independent_scales {
            return None;
        }
        let other = self.compare.as_ref()?;
        if of_compared {
            self.history.range(self.field)
        } else {
            other.history.range(self.field)
        }
    }

    /// The actions of this part (two runs: the heatmap shown, the scales); [`App::act`] sends it only these.
    pub(super) fn act_compare(&mut self, action: Action) -> Vec<Command> {
        match action {
            Action::SwapHeatmaps => {
                if self.compare.is_none() {
                    self.say("one run: c swaps the heatmaps of two (--compare)", false);
                } else {
                    self.display.show_compared = !self.display.show_compared;
                }
                Vec::new()
            }
            Action::ToggleScales => {
                self.display.independent_scales = !self.display.independent_scales;
                self.say(
                    if self.display.independent_scales {
                        "two runs on independent scales: each curve and heatmap on its own range"
                    } else {
                        "two runs on a shared scale"
                    },
                    false,
                );
                Vec::new()
            }
            _ => Vec::new(),
        }
    }
}
