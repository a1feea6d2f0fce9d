//! What the screen shows of the run ([`ViewState`]: the cursor, the probe, the overlay,
//! the colour scales, the baseline, the bookmarks) and the screen itself ([`Screen`]),
//! with the actions that change them.

use super::App;
use crate::explorer::event::Command;
use crate::explorer::history::{self, Curves, Row};
use crate::explorer::keymap::Action;
use crate::explorer::overlays::Overlay;
use crate::explorer::theme::Palette;
use crate::lesson::View;
use crate::model::Params;
use crate::model::units::{self, num};
use crate::sim::Field;
use crossterm::event::MouseEvent;

/// What the screen shows of the run, beside the field and the left panel ([`App::field`],
/// [`App::view`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ViewState {
    /// The probe the strips show, as a node of the remembered rows (`None`: the solver's
    /// probe at x = L/2, recorded every step); ↑/↓ and a click on the heatmap move it.
    pub probe_row: Option<usize>,
    /// The time cursor, days; `None` is live (the newest state).
    pub cursor: Option<f64>,
    /// What is drawn over the main view.
    pub overlay: Overlay,
    /// The four fractions on one axis (the paper's Fig. 2) instead of a strip each.
    pub shared_axis: bool,
    /// The heatmap's colours on a log scale (fields whose values are all positive).
    pub log_scale: bool,
    /// The heatmap's colour ranges locked by field (`L`, [`App::lock_range`]), in the
    /// screen's units; a field not here has its default range ([`crate::explorer::scale`]).
    pub locked_ranges: Vec<(Field, (f64, f64))>,
    /// The range of every field over each finished run (its parameters and the ranges),
    /// newest last: a rerun of the same parameters colours with the whole run's range
    /// from its start.
    pub known_ranges: Vec<(Params, [(f32, f32); 9])>,
    /// The run kept for comparison with `b`, if any.
    pub baseline: Option<Baseline>,
    /// Days marked with `m` on the time axis (ascending); `w` writes them as a lesson.
    pub bookmarks: Vec<f64>,
    /// Two runs compared on independent scales (each its own range) instead of a shared one.
    pub independent_scales: bool,
    /// Two runs on a screen with room for one heatmap: B's is shown instead of A's (`c`).
    pub show_compared: bool,
    /// The share string `y` made, shown in the footer until the next key.
    pub share_shown: Option<String>,
}

impl Default for ViewState {
    fn default() -> Self {
        Self {
            probe_row: None,
            cursor: None,
            overlay: Overlay::None,
            shared_axis: false,
            log_scale: false,
            locked_ranges: Vec::new(),
            known_ranges: Vec::new(),
            baseline: None,
            bookmarks: Vec::new(),
            independent_scales: false,
            show_compared: false,
            share_shown: None,
        }
    }
}

/// The screen the app is drawn on.
#[derive(Debug, Clone, PartialEq)]
pub struct Screen {
    /// The screen's size, columns × rows (from the last resize, or the start).
    pub size: (u16, u16),
    /// What the last frame drew, reported back by the renderer (the app itself never
    /// lays out the screen).
    pub drawn: Drawn,
    /// What the terminal can show, on which background.
    pub colors: Palette,
    /// The mouse is captured (`M`): a click on the heatmap and the wheel act; off, the
    /// terminal selects and copies text.
    pub mouse: bool,
}

impl Screen {
    /// An 80 × 24 screen in `colors`, the mouse captured or not.
    pub(super) fn new(colors: Palette, mouse: bool) -> Self {
        Self {
            size: (80, 24),
            drawn: Drawn::default(),
            colors,
            mouse,
        }
    }
}

/// A colour range that cannot be locked ([`App::lock_range`]): not `lo` < `hi`, both
/// finite.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "range [{}, {}]: the bottom must be below the top, both finite",
    num(*.lo),
    num(*.hi)
)]
pub struct BadRange {
    /// The bottom given.
    pub lo: f64,
    /// The top given.
    pub hi: f64,
}

/// A finished or abandoned run kept for comparison (`b`).
#[derive(Debug, Clone, PartialEq)]
pub struct Baseline {
    /// The run's name and the day it was kept at, for the header.
    pub label: String,
    /// The run's probe series up to then.
    pub curves: Curves,
    /// Some of its heatmap rows (at most [`BASELINE_ROWS`]), for ghost profiles.
    pub rows: Vec<Row>,
}

impl Baseline {
    /// The kept row nearest before `t_days` (the first one before it begins).
    pub(crate) fn row_at(&self, t_days: f64) -> Option<&Row> {
        history::row_at(&self.rows, t_days)
    }
}

/// What a frame drew that input handling needs: the renderer returns it and the session
/// stores it in [`Screen::drawn`], so the app reads the last frame's layout instead of
/// computing it (as bottom does).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Drawn {
    /// The heatmap's (x, t) cells, when the main screen showed it (no overlay).
    pub heatmap_map: Option<ratatui::layout::Rect>,
    /// The help's largest useful scroll (its last line at the bottom), when it was shown.
    pub help_end: u16,
}

/// Finished runs whose ranges are remembered ([`ViewState::known_ranges`]).
pub const KNOWN_RANGES: usize = 32;

/// Rows of the run a baseline keeps for its ghost profiles (evenly spread over its history).
pub const BASELINE_ROWS: usize = 256;

impl App {
    /// The range of `field` over a finished run of the running parameters, if one is known.
    pub(crate) fn known_range(&self, field: Field) -> Option<(f32, f32)> {
        self.display
            .known_ranges
            .iter()
            .rev()
            .find(|(p, _)| *p == self.params)
            .map(|(_, r)| r[field.index()])
            .filter(|r| r.0 <= r.1)
    }

    /// Locks the heatmap's colour range of `field` at [`lo`, `hi`], in the screen's units
    /// (what the legend shows: % for fractions, % sat for c, Pa for p, r/r̄ for r; the
    /// share's map is always [0, 1]), for every run until unlocked: what a lesson's scene
    /// or `L` sets. An error, changing nothing, unless `lo` < `hi`, both finite.
    pub fn lock_range(&mut self, field: Field, lo: f64, hi: f64) -> Result<(), BadRange> {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(BadRange { lo, hi });
        }
        self.unlock_range(field);
        self.display.locked_ranges.push((field, (lo, hi)));
        Ok(())
    }

    /// Unlocks the heatmap's colour range of `field` (back to its default).
    pub fn unlock_range(&mut self, field: Field) {
        self.display.locked_ranges.retain(|(f, _)| *f != field);
    }

    /// The range of `field` locked with [`App::lock_range`], in the screen's units.
    pub fn locked_range(&self, field: Field) -> Option<(f64, f64)> {
        self.display
            .locked_ranges
            .iter()
            .find(|(f, _)| *f == field)
            .map(|(_, r)| *r)
    }

    /// The colour scale of this run's heatmap ([`crate::explorer::scale`]).
    pub(crate) fn colour_scale(&self) -> crate::explorer::scale::ColourScale {
        crate::explorer::scale::ColourScale::new(&crate::explorer::scale::Source {
            field: self.field,
            params: &self.params,
            so_far: self.history.range(self.field),
            known: self.known_range(self.field),
            shared_with: self.shared_range(false),
            log_scale: self.display.log_scale,
            locked: self.locked_range(self.field),
        })
    }

    /// `L`: locks the shown field's colour range where it is, or unlocks a locked one.
    pub(super) fn toggle_lock(&mut self) {
        let field = self.field;
        let name = field.name(false);
        if self.locked_range(field).is_some() {
            self.unlock_range(field);
            self.say(format!("heatmap {name}: range unlocked"), false);
            return;
        }
        if field == Field::Xi {
            self.say(format!("heatmap {name}: its range is always 0 to 1"), false);
            return;
        }
        let scale = self.colour_scale();
        match scale.map.range() {
            Some((lo, hi)) => {
                let f = units::scale(field, &self.params).0;
                if self.lock_range(field, lo * f, hi * f).is_ok() {
                    let show = |v: f64| units::show(field, &self.params, v);
                    let text = format!(
                        "heatmap {name}: range locked at {} to {} (L unlocks)",
                        show(lo),
                        show(hi)
                    );
                    self.say(text, false);
                }
            }
            None => self.say(format!("heatmap {name}: no range to lock yet"), false),
        }
    }

    /// The value of `series` that the strips show: at the solver's probe (recorded every
    /// step) at the cursor's time or live, or at a moved probe's node in the remembered
    /// row of the views' time.
    pub(crate) fn probe_value(&self, series: history::Series) -> Option<f64> {
        match (self.display.probe_row, self.display.cursor) {
            (Some(j), _) => self
                .view_row()
                .and_then(|r| r.fields[series.field().index()].get(j))
                .map(|&v| f64::from(v)),
            (None, Some(t)) => self.history.curves.value_at(series, t),
            (None, None) => self.latest.as_ref().map(|s| series.probe(s)),
        }
    }

    /// The probe's anisotropic time share that the strips show (in [0, 1], 1 anisotropic):
    /// that of the kept interval ending at the views' time (live: the newest), at the
    /// solver's probe or at a moved probe's node.
    pub fn probe_share(&self) -> Option<f64> {
        match (self.display.probe_row, self.display.cursor) {
            (Some(j), _) => self
                .view_row()
                .and_then(|r| r.fields[Field::Xi.index()].get(j))
                .map(|&v| f64::from(v)),
            (None, Some(t)) => self.history.curves.share_at(t),
            (None, None) => self.history.curves.share.last().copied(),
        }
    }

    /// Nodes of the remembered rows (0 before any).
    pub(crate) fn row_nodes(&self) -> usize {
        self.history.rows.last().map_or(0, |r| r.fields[0].len())
    }

    /// Where the strips' probe is, as a fraction of L (½ for the solver's probe).
    pub(crate) fn probe_fraction(&self) -> f64 {
        match self.display.probe_row {
            Some(j) => j as f64 / self.row_nodes().saturating_sub(1).max(1) as f64,
            None => 0.5,
        }
    }

    /// Moves the strips' probe by `steps` twentieths of L (up: towards the fluid).
    pub(super) fn move_probe(&mut self, steps: i64) {
        let n = self.row_nodes();
        if n < 2 {
            return;
        }
        let last = (n - 1) as i64;
        let from = self.display.probe_row.map_or(last / 2, |j| j as i64);
        let step = (last / 20).max(1);
        self.display.probe_row = Some((from + steps * step).clamp(0, last) as usize);
    }

    /// A mouse event on the main screen: a click (or drag) on the heatmap moves the probe to
    /// that place and the cursor to that time; the wheel moves the cursor.
    pub(super) fn mouse(&mut self, ev: MouseEvent) -> Vec<Command> {
        use crossterm::event::{MouseButton, MouseEventKind};
        if self.display.overlay != Overlay::None {
            return Vec::new();
        }
        match ev.kind {
            MouseEventKind::ScrollUp => self.act(Action::CursorForward),
            MouseEventKind::ScrollDown => self.act(Action::CursorBack),
            MouseEventKind::Down(MouseButton::Left) | MouseEventKind::Drag(MouseButton::Left) => {
                let Some(map) = self.screen.drawn.heatmap_map else {
                    return Vec::new();
                };
                let inside = (map.left()..map.right()).contains(&ev.column)
                    && (map.top()..map.bottom()).contains(&ev.row);
                if !inside || self.history.rows.is_empty() {
                    return Vec::new();
                }
                let n = self.row_nodes();
                let frac_x = 1.0 - (f64::from(ev.row - map.y) + 0.5) / f64::from(map.height);
                self.display.probe_row =
                    Some(((frac_x * (n - 1) as f64).round() as usize).min(n - 1));
                let t = (f64::from(ev.column - map.x) + 0.5) / f64::from(map.width)
                    * self.params.time.end_days;
                self.display.cursor = (t < self.latest_t()).then_some(t);
                Vec::new()
            }
            _ => Vec::new(),
        }
    }

    /// How far ←/→ move the cursor: 1/60 of the run, days (half a day for 30 days: 60
    /// presses cross an 80-column screen's heatmap once).
    pub(crate) fn cursor_step(&self) -> f64 {
        self.params.time.end_days / 60.0
    }

    /// The time the views show: the cursor's, or the newest state's when live.
    pub(crate) fn view_t(&self) -> f64 {
        self.display.cursor.unwrap_or_else(|| self.latest_t())
    }

    /// The remembered row the views show (the nearest before the cursor), if any.
    pub fn view_row(&self) -> Option<&Row> {
        history::row_at(&self.history.rows, self.view_t())
    }

    /// Marks the views' time on the time axis, or unmarks a mark within half a cursor step.
    pub(super) fn toggle_bookmark(&mut self) {
        let t = (self.view_t() * 100.0).round() / 100.0;
        let near = self.cursor_step() / 2.0;
        if let Some(i) = self
            .display
            .bookmarks
            .iter()
            .position(|b| (b - t).abs() <= near)
        {
            self.display.bookmarks.remove(i);
            self.say(format!("bookmark at day {} removed", num(t)), false);
        } else {
            self.display.bookmarks.push(t);
            self.display.bookmarks.sort_by(f64::total_cmp);
            self.say(
                format!(
                    "bookmark at day {} (' jumps between them; w writes them as a lesson)",
                    num(t)
                ),
                false,
            );
        }
    }

    /// Moves the cursor to the next bookmark after the views' time (the first after the last).
    pub(super) fn next_bookmark(&mut self) {
        let t = self.view_t();
        let Some(&b) = self
            .display
            .bookmarks
            .iter()
            .find(|&&b| b > t + 1e-9)
            .or(self.display.bookmarks.first())
        else {
            self.say("no bookmarks: m marks the cursor's day", false);
            return;
        };
        if b <= self.latest_t() + 1e-9 {
            self.display.cursor = (b < self.latest_t() - 1e-9).then_some(b);
        } else {
            self.say(
                format!("bookmark day {} is not run yet: g goes there", num(b)),
                false,
            );
        }
    }

    /// The actions of this part (the field, the cursor and the probe, the scales, the
    /// baseline, bookmarks, pictures, help, the mouse); [`App::act`] sends it only these.
    pub(super) fn act_view(&mut self, action: Action) -> Vec<Command> {
        match action {
            Action::Picture | Action::PicturePng => {
                let ext = if action == Action::Picture {
                    "svg"
                } else {
                    "png"
                };
                let name = format!("{}-day{:.1}.{ext}", self.file_stem(), self.view_t());
                vec![Command::Picture {
                    path: self.out_dir.join(name),
                }]
            }
            Action::Help => {
                self.display.overlay = Overlay::Help(0);
                self.pause_for_overlay()
            }
            Action::ToggleMouse => {
                self.screen.mouse = !self.screen.mouse;
                self.say(
                    if self.screen.mouse {
                        "mouse on: a click on the heatmap moves the probe and the cursor, the wheel the cursor (M: off, for the terminal's selection)"
                    } else {
                        "mouse off: the terminal selects and copies text (M: on)"
                    },
                    false,
                );
                vec![Command::Mouse(self.screen.mouse)]
            }
            _ => {
                self.change_view(action);
                Vec::new()
            }
        }
    }

    /// The actions of this part that change only what is shown (no command).
    fn change_view(&mut self, action: Action) {
        match action {
            Action::NextField => self.field = self.field.cycle(true),
            Action::PreviousField => self.field = self.field.cycle(false),
            Action::CursorBack => {
                let step = self.cursor_step();
                let t = self.display.cursor.unwrap_or_else(|| self.latest_t());
                self.display.cursor = Some((t - step).max(0.0));
            }
            Action::CursorForward => {
                if let Some(t) = self.display.cursor {
                    let next = t + self.cursor_step();
                    self.display.cursor = (next < self.latest_t() - 1e-9).then_some(next);
                }
            }
            Action::ProbeUp => self.move_probe(1),
            Action::ProbeDown => self.move_probe(-1),
            Action::CursorStart => self.display.cursor = Some(0.0),
            Action::CursorLive => self.display.cursor = None,
            Action::ToggleLog => {
                self.display.log_scale = !self.display.log_scale;
                let what = if self.display.log_scale {
                    "heatmap colours on a log scale (fields whose values are all positive: c, φ)"
                } else {
                    "heatmap colours on a linear scale"
                };
                self.say(what, false);
            }
            Action::LockRange => self.toggle_lock(),
            Action::ToggleSharedAxis => self.display.shared_axis = !self.display.shared_axis,
            Action::ToggleTheme => self.screen.colors.theme = self.screen.colors.theme.toggled(),
            Action::ToggleView => {
                self.view = match self.view {
                    View::Probe => View::Profiles,
                    View::Profiles => View::Probe,
                };
            }
            Action::KeepBaseline => self.keep_baseline(),
            Action::DropBaseline => {
                self.display.baseline = None;
                self.say("baseline cleared", false);
            }
            Action::Bookmark => self.toggle_bookmark(),
            Action::NextBookmark => self.next_bookmark(),
            _ => {}
        }
    }

    /// `b`: keeps the run so far as the baseline (its curves, and some of its rows).
    fn keep_baseline(&mut self) {
        if self.history.curves.is_empty() {
            self.say("nothing to keep yet", false);
            return;
        }
        let t = self.latest.as_ref().map_or(0.0, |s| s.t_days);
        let label = format!("{} to day {t:.1}", self.run_name());
        self.say(format!("baseline: {label}"), false);
        let rows = &self.history.rows;
        let every = rows.len().div_ceil(BASELINE_ROWS).max(1);
        let mut kept: Vec<Row> = rows.iter().step_by(every).cloned().collect();
        if let Some(last) = rows.last()
            && kept.last() != Some(last)
        {
            kept.push(last.clone());
        }
        self.display.baseline = Some(Baseline {
            label,
            curves: self.history.curves.clone(),
            rows: kept,
        });
    }
}
