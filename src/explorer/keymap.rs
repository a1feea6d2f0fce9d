//! The explorer's keys on its main screen: one table that the handler looks up and that the
//! footer, the help screen and the book's generated key table (docs/src/explorer.md) read.
//! Inside an overlay the overlay's own keys apply: one table each ([`HELP_KEYS`],
//! [`PICKER_KEYS`], [`PANEL_KEYS`], [`GOTO_KEYS`]) that its handler
//! ([`super::overlays`]) looks up and its title names.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// What a key does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Pause or resume the run.
    TogglePause,
    /// Take one step, pausing first.
    Step,
    /// Restart the run from t = 0.
    Restart,
    /// Load the previous preset.
    PreviousPreset,
    /// Load the next preset.
    NextPreset,
    /// Open the preset picker.
    PickPreset,
    /// One speed up [`Speed::LADDER`](super::event::Speed::LADDER).
    Faster,
    /// One speed down [`Speed::LADDER`](super::event::Speed::LADDER).
    Slower,
    /// Show the next heatmap field.
    NextField,
    /// Show the previous heatmap field.
    PreviousField,
    /// Switch the heatmap between a linear and a log colour scale.
    ToggleLog,
    /// Lock the heatmap field's colour range where it is (again: unlock it).
    LockRange,
    /// Move the time cursor back (from live: to just before the newest state).
    CursorBack,
    /// Move the time cursor forward (past the newest state: live again).
    CursorForward,
    /// Move the strips' probe towards the fluid (x = L).
    ProbeUp,
    /// Move the strips' probe towards the wall (x = 0).
    ProbeDown,
    /// Put the time cursor at t = 0.
    CursorStart,
    /// Back to live: the views follow the newest state.
    CursorLive,
    /// The four fractions on one axis / a strip each.
    ToggleSharedAxis,
    /// Switch between the dark and the light theme.
    ToggleTheme,
    /// Switch the left panel between the probe over time and the profiles over x.
    ToggleView,
    /// Open the parameter panel.
    EditParameters,
    /// Keep the run so far as the baseline.
    KeepBaseline,
    /// Drop the baseline.
    DropBaseline,
    /// Write the running parameters as a preset TOML file.
    WritePreset,
    /// Save the run so far as probe.csv and fields.csv.
    SaveRun,
    /// Write the screen as an SVG picture (colours included).
    Picture,
    /// Write the screen as a PNG picture.
    PicturePng,
    /// Open the help screen.
    Help,
    /// The lesson's next scene.
    NextScene,
    /// The lesson's previous scene (the first: again).
    PreviousScene,
    /// Ask for a day, then run to it and pause (or move the cursor to it).
    GoToDay,
    /// Mark the views' day on the time axis (or unmark it).
    Bookmark,
    /// Move the cursor to the next bookmark.
    NextBookmark,
    /// Two runs on a shared scale / each on its own.
    ToggleScales,
    /// Two runs where only one heatmap fits: show the other one (A / B).
    SwapHeatmaps,
    /// Capture the mouse (a click on the heatmap, the wheel) / leave it to the terminal.
    ToggleMouse,
    /// Show the screen as a share string and write it to a file.
    Share,
    /// Stop or resume following a broadcasting explorer (`explore --follow`).
    ToggleFollow,
    /// Quit (with something unsaved, a first `q` or Esc only warns).
    Quit,
    /// Suspend until `fg`.
    Suspend,
}

/// A key: its code, and whether it needs Ctrl (a Ctrl key acts in every overlay too).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    /// The key's code.
    pub code: KeyCode,
    /// True when the key needs Ctrl.
    pub ctrl: bool,
}

const fn key(c: char) -> Key {
    Key {
        code: KeyCode::Char(c),
        ctrl: false,
    }
}

const fn ctrl(c: char) -> Key {
    Key {
        code: KeyCode::Char(c),
        ctrl: true,
    }
}

const fn special(code: KeyCode) -> Key {
    Key { code, ctrl: false }
}

/// Some keys, what they do, and how the footer and the help screen name them.
#[derive(Debug)]
pub struct Binding {
    /// The keys as the help screen (and the book's key table) shows them, separated by two
    /// spaces.
    pub shown: &'static str,
    /// Each key with its action.
    pub keys: &'static [(Key, Action)],
    /// (keys, label) in the footer; `None` leaves the binding out of it.
    pub footer: Option<(&'static str, &'static str)>,
    /// The help screen's line.
    pub help: &'static str,
}

/// Every key of the main screen, in the order the footer and the help show them.
pub const KEYMAP: &[Binding] = &[
    Binding {
        shown: "space",
        keys: &[(key(' '), Action::TogglePause)],
        footer: Some(("space", "pause")),
        help: "pause / resume",
    },
    Binding {
        shown: "n",
        keys: &[(key('n'), Action::Step)],
        footer: Some(("n", "step")),
        help: "one step (pauses first)",
    },
    Binding {
        shown: "r",
        keys: &[(key('r'), Action::Restart)],
        footer: Some(("r", "reset")),
        help: "restart the run from t = 0",
    },
    Binding {
        shown: "[  ]",
        keys: &[
            (key('['), Action::PreviousPreset),
            (key(']'), Action::NextPreset),
        ],
        footer: Some(("[ ]", "preset")),
        help: "previous / next preset",
    },
    Binding {
        shown: "p",
        keys: &[(key('p'), Action::PickPreset)],
        footer: Some(("p", "pick")),
        help: "preset picker (↑/↓, Enter)",
    },
    Binding {
        shown: "+  -",
        keys: &[
            (key('+'), Action::Faster),
            (key('='), Action::Faster),
            (key('-'), Action::Slower),
            (key('_'), Action::Slower),
        ],
        footer: Some(("+ -", "speed")),
        help: "faster / slower (steps per second; the last is as fast as possible)",
    },
    Binding {
        shown: "h  H",
        keys: &[
            (key('h'), Action::NextField),
            (key('H'), Action::PreviousField),
        ],
        footer: Some(("h", "field")),
        help: "next / previous heatmap field: anisotropic share (1 − ξ), r/r̄, p, c, φ_n, φ_v, φ_q, φ_ECM, g*(φ_v+φ_q+φ_ECM)/r̄",
    },
    Binding {
        shown: "l",
        keys: &[(key('l'), Action::ToggleLog)],
        footer: Some(("l", "log")),
        help: "heatmap colours: linear / log (fields with positive values; p of both signs is blue–white–red, 0 white)",
    },
    Binding {
        shown: "L",
        keys: &[(key('L'), Action::LockRange)],
        footer: None,
        help: "lock the heatmap's colour range where it is (the legend and the footer say locked) / unlock it",
    },
    Binding {
        shown: "←  →  Home  End",
        keys: &[
            (special(KeyCode::Left), Action::CursorBack),
            (special(KeyCode::Right), Action::CursorForward),
            (special(KeyCode::Home), Action::CursorStart),
            (special(KeyCode::End), Action::CursorLive),
        ],
        footer: Some(("← →", "time")),
        help: "time cursor: back / forward 1/60 of the run, to t = 0, End back to live",
    },
    Binding {
        shown: "↑  ↓",
        keys: &[
            (special(KeyCode::Up), Action::ProbeUp),
            (special(KeyCode::Down), Action::ProbeDown),
        ],
        footer: None,
        help: "move the probe of the strips by L/20 towards the fluid / the wall (a click on the heatmap too)",
    },
    Binding {
        shown: "v",
        keys: &[(key('v'), Action::ToggleView)],
        footer: Some(("v", "profiles")),
        help: "left panel: the probe over time / profiles over x at the cursor",
    },
    Binding {
        shown: "a",
        keys: &[(key('a'), Action::ToggleSharedAxis)],
        footer: Some(("a", "axis")),
        help: "the four fractions on one axis with a legend (the paper's Fig. 2) / a strip each",
    },
    Binding {
        shown: "t",
        keys: &[(key('t'), Action::ToggleTheme)],
        footer: Some(("t", "theme")),
        help: "theme: dark / light / projector (black, 7:1 text, heavier curves; --theme at start, else COLORFGBG)",
    },
    Binding {
        shown: "e",
        keys: &[(key('e'), Action::EditParameters)],
        footer: Some(("e", "params")),
        help: "parameter panel: ↑/↓ choose, ←/→ change, d preset values, Enter restart, a continue from now",
    },
    Binding {
        shown: "b  B",
        keys: &[
            (key('b'), Action::KeepBaseline),
            (key('B'), Action::DropBaseline),
        ],
        footer: Some(("b", "baseline")),
        help: "keep the run so far as a dim baseline / drop it",
    },
    Binding {
        shown: "i",
        keys: &[(key('i'), Action::ToggleScales)],
        footer: None,
        help: "two runs (--compare): a shared scale / each curve and heatmap on its own range",
    },
    Binding {
        shown: "c",
        keys: &[(key('c'), Action::SwapHeatmaps)],
        footer: None,
        help: "two runs on a screen too low for both heatmaps: show A's / B's",
    },
    Binding {
        shown: "PgDn  >  PgUp  <",
        keys: &[
            (special(KeyCode::PageDown), Action::NextScene),
            (key('>'), Action::NextScene),
            (key('.'), Action::NextScene),
            (special(KeyCode::PageUp), Action::PreviousScene),
            (key('<'), Action::PreviousScene),
            (key(','), Action::PreviousScene),
        ],
        footer: None,
        help: "lesson (--lesson): next / previous scene; on a question scene PgDn first reveals the answer (a presenter's clicker sends PgDn / PgUp)",
    },
    Binding {
        shown: "g",
        keys: &[(key('g'), Action::GoToDay)],
        footer: Some(("g", "day")),
        help: "go to day: type a day, Enter runs there and pauses (a day already run: the cursor)",
    },
    Binding {
        shown: "m  '",
        keys: &[
            (key('m'), Action::Bookmark),
            (key('\''), Action::NextBookmark),
        ],
        footer: Some(("m '", "mark")),
        help: "bookmark the cursor's day on the time axis (again: remove) / jump to the next; w writes them as a lesson",
    },
    Binding {
        shown: "w",
        keys: &[(key('w'), Action::WritePreset)],
        footer: Some(("w", "preset")),
        help: "write the parameters as a preset TOML file (and the bookmarks as a lesson beside it)",
    },
    Binding {
        shown: "s",
        keys: &[(key('s'), Action::SaveRun)],
        footer: Some(("s", "csv")),
        help: "save the run so far as probe.csv and fields.csv",
    },
    Binding {
        shown: "x  X",
        keys: &[(key('x'), Action::Picture), (key('X'), Action::PicturePng)],
        footer: Some(("x", "svg")),
        help: "write the screen as an SVG picture / X: as a PNG (for slides)",
    },
    Binding {
        shown: "y",
        keys: &[(key('y'), Action::Share)],
        footer: None,
        help: "this screen as a share string (`explore --open` and `snapshot --open` rebuild it), shown and written to a file",
    },
    Binding {
        shown: "F",
        keys: &[(key('F'), Action::ToggleFollow)],
        footer: None,
        help: "stop / resume following the broadcasting explorer (`explore --follow FILE`)",
    },
    Binding {
        shown: "M",
        keys: &[(key('M'), Action::ToggleMouse)],
        footer: Some(("M", "mouse")),
        help: "mouse on (a click on the heatmap, the wheel) / off, the default: the terminal selects and copies text",
    },
    Binding {
        shown: "?",
        keys: &[
            (key('?'), Action::Help),
            (special(KeyCode::F(1)), Action::Help),
        ],
        footer: Some(("?", "help")),
        help: "this help (↑/↓ scroll)",
    },
    Binding {
        shown: "q  Esc  Ctrl-C",
        keys: &[
            (key('q'), Action::Quit),
            (special(KeyCode::Esc), Action::Quit),
            (ctrl('c'), Action::Quit),
        ],
        footer: Some(("q", "quit")),
        help: "quit",
    },
    Binding {
        shown: "Ctrl-Z",
        keys: &[(ctrl('z'), Action::Suspend)],
        footer: None,
        help: "suspend (fg resumes)",
    },
];

/// What a key in an overlay does (each overlay's table says which keys do what).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OverlayAction {
    /// Up a line or a row.
    Up,
    /// Down a line or a row.
    Down,
    /// Up a page.
    PageUp,
    /// Down a page.
    PageDown,
    /// To the first line or row.
    First,
    /// To the last line or row.
    Last,
    /// The highlighted value down.
    Less,
    /// The highlighted value up.
    More,
    /// Back to the preset's values.
    Defaults,
    /// Enter: go, load, restart.
    Enter,
    /// Continue the run with the values from now.
    Continue,
    /// Delete the last character typed.
    Delete,
    /// Close the overlay.
    Close,
}

/// An overlay's keys, and how its title names them.
#[derive(Debug)]
pub struct OverlayKeys {
    /// The overlay's name, first in its title.
    pub name: &'static str,
    /// Each key with its action.
    pub keys: &'static [(KeyCode, OverlayAction)],
    /// The (keys, label) pairs its title shows, in order (a label may be empty).
    pub shown: &'static [(&'static str, &'static str)],
}

impl OverlayKeys {
    /// The action of the key `code` in this overlay, if it has one.
    pub(crate) fn action(&self, code: KeyCode) -> Option<OverlayAction> {
        self.keys.iter().find(|(k, _)| *k == code).map(|(_, a)| *a)
    }

    /// The overlay's title: its name, then each shown key with its label, ` · ` between.
    pub fn title(&self) -> String {
        let mut parts = vec![self.name.to_string()];
        parts.extend(self.shown.iter().map(|(keys, label)| {
            if label.is_empty() {
                keys.to_string()
            } else {
                format!("{keys} {label}")
            }
        }));
        format!(" {} ", parts.join(" · "))
    }
}

/// The help's keys (any other key closes it).
pub const HELP_KEYS: OverlayKeys = OverlayKeys {
    name: "help",
    keys: &[
        (KeyCode::Down, OverlayAction::Down),
        (KeyCode::Char('j'), OverlayAction::Down),
        (KeyCode::Up, OverlayAction::Up),
        (KeyCode::Char('k'), OverlayAction::Up),
        (KeyCode::PageDown, OverlayAction::PageDown),
        (KeyCode::PageUp, OverlayAction::PageUp),
        (KeyCode::End, OverlayAction::Last),
        (KeyCode::Home, OverlayAction::First),
    ],
    shown: &[("↑/↓", "scroll"), ("any other key", "closes")],
};

/// The preset picker's keys.
pub const PICKER_KEYS: OverlayKeys = OverlayKeys {
    name: "presets",
    keys: &[
        (KeyCode::Esc, OverlayAction::Close),
        (KeyCode::Char('p'), OverlayAction::Close),
        (KeyCode::Char('q'), OverlayAction::Close),
        (KeyCode::Enter, OverlayAction::Enter),
        (KeyCode::Up, OverlayAction::Up),
        (KeyCode::Char('k'), OverlayAction::Up),
        (KeyCode::Down, OverlayAction::Down),
        (KeyCode::Char('j'), OverlayAction::Down),
        (KeyCode::Home, OverlayAction::First),
        (KeyCode::End, OverlayAction::Last),
    ],
    shown: &[("↑/↓", "choose"), ("Enter", "load"), ("Esc", "cancel")],
};

/// The parameter panel's keys.
pub const PANEL_KEYS: OverlayKeys = OverlayKeys {
    name: "parameters",
    keys: &[
        (KeyCode::Esc, OverlayAction::Close),
        (KeyCode::Char('e'), OverlayAction::Close),
        (KeyCode::Char('q'), OverlayAction::Close),
        (KeyCode::Up, OverlayAction::Up),
        (KeyCode::Char('k'), OverlayAction::Up),
        (KeyCode::Down, OverlayAction::Down),
        (KeyCode::Char('j'), OverlayAction::Down),
        (KeyCode::Left, OverlayAction::Less),
        (KeyCode::Char('h'), OverlayAction::Less),
        (KeyCode::Right, OverlayAction::More),
        (KeyCode::Char('l'), OverlayAction::More),
        (KeyCode::Char('d'), OverlayAction::Defaults),
        (KeyCode::Enter, OverlayAction::Enter),
        (KeyCode::Char('a'), OverlayAction::Continue),
    ],
    shown: &[
        ("↑/↓", ""),
        ("←/→", "change"),
        ("d", "preset"),
        ("Enter", "restart"),
        ("a", "continue"),
    ],
};

/// The "go to day" prompt's keys (digits and one `.` are typed).
pub const GOTO_KEYS: OverlayKeys = OverlayKeys {
    name: "go to day",
    keys: &[
        (KeyCode::Esc, OverlayAction::Close),
        (KeyCode::Char('q'), OverlayAction::Close),
        (KeyCode::Enter, OverlayAction::Enter),
        (KeyCode::Backspace, OverlayAction::Delete),
    ],
    shown: &[("Enter", "go"), ("Esc", "cancel")],
};

fn bound() -> impl Iterator<Item = &'static (Key, Action)> {
    KEYMAP.iter().flat_map(|b| b.keys.iter())
}

/// The action of a Ctrl key (these act everywhere, overlays included).
pub(crate) fn ctrl_action(ev: &KeyEvent) -> Option<Action> {
    if !ev.modifiers.contains(KeyModifiers::CONTROL) {
        return None;
    }
    bound()
        .find(|(k, _)| k.ctrl && k.code == ev.code)
        .map(|(_, a)| *a)
}

/// The action of `ev` on the main screen: a Ctrl binding, or else the key's own binding
/// whatever the modifiers (Shift gives `H` and `B`).
pub(crate) fn action(ev: &KeyEvent) -> Option<Action> {
    ctrl_action(ev).or_else(|| {
        bound()
            .find(|(k, _)| !k.ctrl && k.code == ev.code)
            .map(|(_, a)| *a)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_is_bound_once() {
        let keys: Vec<Key> = bound().map(|(k, _)| *k).collect();
        for (i, k) in keys.iter().enumerate() {
            assert!(!keys[i + 1..].contains(k), "{k:?} bound twice");
        }
    }

    #[test]
    fn each_overlay_binds_a_key_once_and_titles_name_its_keys() {
        for o in [&HELP_KEYS, &PICKER_KEYS, &PANEL_KEYS, &GOTO_KEYS] {
            for (i, (k, _)) in o.keys.iter().enumerate() {
                assert!(!o.keys[i + 1..].iter().any(|(j, _)| j == k), "{k:?}");
            }
        }
        assert_eq!(
            PANEL_KEYS.title(),
            " parameters · ↑/↓ · ←/→ change · d preset · Enter restart · a continue "
        );
        assert_eq!(GOTO_KEYS.title(), " go to day · Enter go · Esc cancel ");
        assert_eq!(
            PICKER_KEYS.action(KeyCode::Char('j')),
            Some(OverlayAction::Down)
        );
    }

    #[test]
    fn keys_find_their_actions() {
        let ev = |code, modifiers| KeyEvent::new(code, modifiers);
        let none = KeyModifiers::NONE;
        assert_eq!(
            action(&ev(KeyCode::Char(' '), none)),
            Some(Action::TogglePause)
        );
        assert_eq!(
            action(&ev(KeyCode::Char('H'), KeyModifiers::SHIFT)),
            Some(Action::PreviousField)
        );
        assert_eq!(
            action(&ev(KeyCode::Char('c'), KeyModifiers::CONTROL)),
            Some(Action::Quit)
        );
        assert_eq!(
            ctrl_action(&ev(KeyCode::Char('z'), KeyModifiers::CONTROL)),
            Some(Action::Suspend)
        );
        assert_eq!(ctrl_action(&ev(KeyCode::Char('z'), none)), None);
        assert_eq!(action(&ev(KeyCode::Char('j'), none)), None);
        assert_eq!(action(&ev(KeyCode::F(1), none)), Some(Action::Help));
    }
}
