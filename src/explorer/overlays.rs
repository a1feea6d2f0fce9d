//! The overlays drawn over the main view — the help, the parameter panel and the preset
//! picker — each with its state and its keys (from [`super::keymap`]); the UI draws them. A key in an overlay
//! gives the overlay's next state or what the app has to do ([`Picked`], [`Edited`]).

use super::keymap::{GOTO_KEYS, HELP_KEYS, OverlayAction, PANEL_KEYS, PICKER_KEYS};
use super::knobs::KNOBS;
use crate::model::Params;
use crate::model::schema::SetErrorKind;
use crate::sim::cost::{Refusal, refusal};
use crossterm::event::{KeyCode, KeyEvent};

/// What is drawn over the main view.
#[derive(Debug, Clone, PartialEq)]
pub enum Overlay {
    /// Nothing: the main view alone.
    None,
    /// `?`: scrolled by this many lines.
    Help(u16),
    /// `e`: the parameter panel.
    Params(Box<Editor>),
    /// `p`: the preset picker, with the highlighted preset.
    Picker(usize),
    /// `g`: "go to day", with the digits typed so far.
    GoTo(String),
}

/// What a key in "go to day" asks.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum GoTo {
    /// The prompt stays open with this text.
    Stay(String),
    /// The prompt closes.
    Close,
    /// Enter on this text: go there.
    Go(String),
}

/// The longest day a prompt takes, characters.
const GOTO_CHARS: usize = 12;

/// A key in the "go to day" prompt holding `text`: digits and one `.` are typed,
/// Backspace deletes, Enter goes, Esc closes.
pub(crate) fn goto_key(mut text: String, key: &KeyEvent) -> GoTo {
    match (GOTO_KEYS.action(key.code), key.code) {
        (Some(OverlayAction::Close), _) => GoTo::Close,
        (Some(OverlayAction::Enter), _) => GoTo::Go(text),
        (Some(OverlayAction::Delete), _) => {
            text.pop();
            GoTo::Stay(text)
        }
        (_, KeyCode::Char(ch))
            if (ch.is_ascii_digit() || (ch == '.' && !text.contains('.')))
                && text.len() < GOTO_CHARS =>
        {
            text.push(ch);
            GoTo::Stay(text)
        }
        _ => GoTo::Stay(text),
    }
}

/// The parameter panel: edited values not yet applied.
#[derive(Debug, Clone, PartialEq)]
pub struct Editor {
    /// The edited parameters.
    pub params: Params,
    /// The parameters the panel opened with (those in force at the time): what an edit
    /// changed is the difference from them (the keys whose values differ).
    pub from: Params,
    /// Highlighted row of [`KNOBS`].
    pub selected: usize,
    /// Why the edited values cannot run, if they cannot.
    pub error: Option<Refusal>,
    /// Why the last `←`/`→` changed nothing: the value is at the bound of its key.
    pub stopped: Option<SetErrorKind>,
}

impl Editor {
    /// The panel on `params`, with their refusal if the explorer will not run them.
    pub fn new(params: Params) -> Self {
        let error = refusal(&params);
        Self {
            from: params.clone(),
            params,
            selected: 0,
            error,
            stopped: None,
        }
    }
}

/// A key in the help scrolled by `scroll`, whose last useful scroll is `end`: the help
/// scrolled anew, or closed by any other key.
pub(crate) fn help_key(scroll: u16, key: &KeyEvent, end: u16) -> Overlay {
    match HELP_KEYS.action(key.code) {
        Some(OverlayAction::Down) => Overlay::Help(scroll.saturating_add(1).min(end)),
        Some(OverlayAction::Up) => Overlay::Help(scroll.saturating_sub(1)),
        Some(OverlayAction::PageDown) => Overlay::Help(scroll.saturating_add(10).min(end)),
        Some(OverlayAction::PageUp) => Overlay::Help(scroll.saturating_sub(10)),
        Some(OverlayAction::Last) => Overlay::Help(end),
        Some(OverlayAction::First) => Overlay::Help(0),
        _ => Overlay::None,
    }
}

/// What a key in the preset picker asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Picked {
    /// The picker stays open on this preset.
    Stay(usize),
    /// The picker closes.
    Close,
    /// Load this preset.
    Load(usize),
}

/// A key in the picker highlighting `sel` of `count` presets.
pub(crate) fn picker_key(sel: usize, key: &KeyEvent, count: usize) -> Picked {
    let n = count.max(1);
    match PICKER_KEYS.action(key.code) {
        Some(OverlayAction::Close) => Picked::Close,
        Some(OverlayAction::Enter) => Picked::Load(sel),
        Some(OverlayAction::Up) => Picked::Stay((sel + n - 1) % n),
        Some(OverlayAction::Down) => Picked::Stay((sel + 1) % n),
        Some(OverlayAction::First) => Picked::Stay(0),
        Some(OverlayAction::Last) => Picked::Stay(n - 1),
        _ => Picked::Stay(sel),
    }
}

/// What a key in the parameter panel asks.
#[derive(Debug, Clone, PartialEq)]
pub enum Edited {
    /// The panel stays open with these values.
    Stay(Box<Editor>),
    /// The panel closes, nothing applied.
    Close,
    /// Enter on values the explorer will not run: the panel stays, the reason is said.
    Refused(Box<Editor>, Refusal),
    /// Enter: run these values (restart from t = 0).
    Apply(Box<Editor>),
    /// `a`: continue the running simulation with these values from its current state (a
    /// protocol step at the current day).
    Continue(Box<Editor>),
}

impl Editor {
    /// A key in the panel; `d` brings back `preset` (the preset's own values).
    pub fn key(mut self: Box<Self>, key: &KeyEvent, preset: &Params) -> Edited {
        let n = KNOBS.len();
        self.stopped = None;
        match PANEL_KEYS.action(key.code) {
            Some(OverlayAction::Close) => return Edited::Close,
            Some(OverlayAction::Up) => self.selected = (self.selected + n - 1) % n,
            Some(OverlayAction::Down) => self.selected = (self.selected + 1) % n,
            Some(action @ (OverlayAction::Less | OverlayAction::More)) => {
                let up = action == OverlayAction::More;
                if let Some(k) = KNOBS.get(self.selected) {
                    self.stopped = k.nudge(&mut self.params, up).err();
                }
                self.error = refusal(&self.params);
            }
            Some(OverlayAction::Defaults) => {
                self.params = preset.clone();
                self.error = None;
            }
            Some(OverlayAction::Enter) => {
                return match self.error.clone() {
                    Some(e) => Edited::Refused(self, e),
                    None => Edited::Apply(self),
                };
            }
            Some(OverlayAction::Continue) => {
                return match self.error.clone() {
                    Some(e) => Edited::Refused(self, e),
                    None => Edited::Continue(self),
                };
            }
            _ => {}
        }
        Edited::Stay(self)
    }
}
