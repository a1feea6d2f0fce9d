//! The overlays drawn over the main view — the help, the parameter panel and the preset
//! picker — each with its state and its keys; [`super::ui`] draws them. A key in an overlay
//! gives the overlay's next state or what the app has to do ([`Picked`], [`Edited`]).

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
pub enum GoTo {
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
pub fn goto_key(mut text: String, key: &KeyEvent) -> GoTo {
    match key.code {
        KeyCode::Esc | KeyCode::Char('q') => GoTo::Close,
        KeyCode::Enter => GoTo::Go(text),
        KeyCode::Backspace => {
            text.pop();
            GoTo::Stay(text)
        }
        KeyCode::Char(ch)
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
pub fn help_key(scroll: u16, key: &KeyEvent, end: u16) -> Overlay {
    match key.code {
        KeyCode::Down | KeyCode::Char('j') => Overlay::Help(scroll.saturating_add(1).min(end)),
        KeyCode::Up | KeyCode::Char('k') => Overlay::Help(scroll.saturating_sub(1)),
        KeyCode::PageDown => Overlay::Help(scroll.saturating_add(10).min(end)),
        KeyCode::PageUp => Overlay::Help(scroll.saturating_sub(10)),
        KeyCode::End => Overlay::Help(end),
        KeyCode::Home => Overlay::Help(0),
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
pub fn picker_key(sel: usize, key: &KeyEvent, count: usize) -> Picked {
    let n = count.max(1);
    match key.code {
        KeyCode::Esc | KeyCode::Char('p') | KeyCode::Char('q') => Picked::Close,
        KeyCode::Enter => Picked::Load(sel),
        KeyCode::Up | KeyCode::Char('k') => Picked::Stay((sel + n - 1) % n),
        KeyCode::Down | KeyCode::Char('j') => Picked::Stay((sel + 1) % n),
        KeyCode::Home => Picked::Stay(0),
        KeyCode::End => Picked::Stay(n - 1),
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
        match key.code {
            KeyCode::Esc | KeyCode::Char('e') | KeyCode::Char('q') => return Edited::Close,
            KeyCode::Up | KeyCode::Char('k') => self.selected = (self.selected + n - 1) % n,
            KeyCode::Down | KeyCode::Char('j') => self.selected = (self.selected + 1) % n,
            KeyCode::Left | KeyCode::Char('h') | KeyCode::Right | KeyCode::Char('l') => {
                let up = matches!(key.code, KeyCode::Right | KeyCode::Char('l'));
                if let Some(k) = KNOBS.get(self.selected) {
                    self.stopped = k.nudge(&mut self.params, up).err();
                }
                self.error = refusal(&self.params);
            }
            KeyCode::Char('d') => {
                self.params = preset.clone();
                self.error = None;
            }
            KeyCode::Enter => {
                return match self.error.clone() {
                    Some(e) => Edited::Refused(self, e),
                    None => Edited::Apply(self),
                };
            }
            KeyCode::Char('a') => {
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
