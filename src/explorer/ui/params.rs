//! `e`: the parameter panel of a what-if run. A row per knob: what the parameter is (the
//! schema's meaning, short), its value in the screen's units ([`crate::model::units`]) and, when
//! changed, the preset's; under the rows, the selected key as a preset file has it (key,
//! CGS value and unit, allowed range) and its whole meaning.

use super::super::app::App;
use super::super::knobs::{KNOBS, Knob};
use super::super::overlays::Editor;
use super::centered;
use crate::model::Params;
use crate::model::schema::{Key, Value};
use crate::model::units::{self, num};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Wrap};

/// Columns of a row's value (right-aligned) and unit; a longer unit (k_GAG's) runs on
/// into the room kept after it.
const VALUE_W: usize = 9;
const UNIT_W: usize = 9;
/// Columns kept after the unit on every row once a value differs from the preset's, for
/// ` preset VALUE`.
const PRESET_W: usize = 16;

/// Columns kept after the unit column: for ` preset VALUE` once a value differs, else for
/// the longest unit's overflow.
fn room_after(params: &Params, any_changed: bool) -> usize {
    let longest = KNOBS
        .iter()
        .map(|k| Span::raw(k.unit(params)).width())
        .max()
        .unwrap_or(0);
    if any_changed {
        PRESET_W
    } else {
        longest.saturating_sub(UNIT_W)
    }
}

/// What a key is, in a few words: its meaning without what is in parentheses, up to the
/// first `: ` or `; ` ("T_b, fluid traction on the construct at x = L").
pub(crate) fn short_meaning(meaning: &str) -> String {
    let mut out = String::new();
    let mut depth = 0usize;
    for ch in meaning.chars() {
        match ch {
            '(' => depth += 1,
            ')' => depth = depth.saturating_sub(1),
            _ if depth == 0 => out.push(ch),
            _ => {}
        }
    }
    let out = out.split_whitespace().collect::<Vec<_>>().join(" ");
    let cut = [": ", "; "]
        .iter()
        .filter_map(|s| out.find(s))
        .min()
        .unwrap_or(out.len());
    out[..cut].trim().to_string()
}

/// `s` padded with spaces to `w` columns on screen (a combining mark, as in r̄, takes
/// none).
fn pad(s: &str, w: usize) -> String {
    let n = Span::raw(s).width();
    format!("{s}{}", " ".repeat(w.saturating_sub(n)))
}

/// `s` cut to at most `w` columns on screen, with an ellipsis when cut.
fn fit_width(s: &str, w: usize) -> String {
    if Span::raw(s).width() <= w {
        return s.to_string();
    }
    let mut out = String::new();
    for ch in s.chars() {
        out.push(ch);
        if Span::raw(out.as_str()).width() > w.saturating_sub(1) {
            out.pop();
            break;
        }
    }
    if w > 0 {
        out.push('…');
    }
    out
}

/// A knob's row in `width` columns, its meaning cut to `meaning_w`.
fn row(k: &Knob, params: &Params, preset: &Params, width: usize, meaning_w: usize) -> String {
    let changed = k.differs(params, preset);
    let mark = if changed { "*" } else { " " };
    let meaning = pad(
        &fit_width(&short_meaning(k.doc().meaning), meaning_w),
        meaning_w,
    );
    let mut text = format!(
        "{mark} {meaning} {:>VALUE_W$} {}",
        k.text(params),
        pad(k.unit(params), UNIT_W)
    );
    if changed {
        // The preset's value in the same unit (that of the edited parameters).
        let (factor, _) = k.key.shown(params);
        let base = match preset.get(k.key) {
            Value::Choice(_) => k.text(preset),
            v => num(v.number() * factor),
        };
        text = format!("{text} preset {base}");
    }
    pad(&fit_width(&text, width), width)
}

/// The value of `key` in `p` as a preset file says it: `1.000e-5 1/s`, `"finite"`.
fn file_value(key: Key, p: &Params) -> String {
    match (p.get(key), key.unit().cgs_suffix()) {
        (Value::Choice(name), _) => format!("\"{name}\""),
        (v, "") => num(v.number()),
        (v, unit) => format!("{} {unit}", num(v.number())),
    }
}

/// The help under the rows: the selected key as a preset file has it, and its meaning.
fn about(app: &App, ed: &Editor) -> Vec<Line<'static>> {
    let c = app.screen.colors;
    let Some(k) = KNOBS.get(ed.selected) else {
        return Vec::new();
    };
    let d = k.doc();
    vec![
        Line::from(vec![
            Span::styled(d.key, c.key()),
            Span::styled(
                format!(
                    " = {} in a preset file · allowed {}",
                    file_value(k.key, &ed.params),
                    d.allowed()
                ),
                c.dim(),
            ),
        ]),
        Line::styled(units::plain(d.meaning), c.dim()),
    ]
}

pub fn render(app: &App, ed: &Editor, frame: &mut Frame, area: Rect) {
    let c = app.screen.colors;
    let popup = centered(
        area,
        area.width.saturating_sub(4).min(84),
        area.height.saturating_sub(2),
    );
    let block = super::panel(c, crate::explorer::keymap::PANEL_KEYS.title());
    let inner = block.inner(popup);
    frame.render_widget(Clear, popup);
    frame.render_widget(block, popup);
    if inner.height < 3 {
        return;
    }
    let about =
        Paragraph::new(super::ascii_lines(app.ascii, about(app, ed))).wrap(Wrap { trim: true });
    // The help takes what it needs, up to 4 rows (2 on a short screen), the rest is rows.
    let cap = if inner.height >= 18 { 4 } else { 2 };
    let about_h = about.line_count(inner.width).min(cap) as u16;
    let about_h = if inner.height >= 3 + about_h + 2 {
        about_h
    } else {
        0
    };
    let [list, help, status] = Layout::vertical([
        Constraint::Min(1),
        Constraint::Length(about_h),
        Constraint::Length(2),
    ])
    .areas(inner);
    let visible = usize::from(list.height);
    let first = ed
        .selected
        .saturating_sub(visible / 2)
        .min(KNOBS.len().saturating_sub(visible));
    let width = usize::from(list.width);
    // Once a value differs, every row keeps room for the preset's.
    let any_changed = KNOBS
        .iter()
        .any(|k| k.differs(&ed.params, &app.preset.params));
    let fixed = 2 + 1 + VALUE_W + 1 + UNIT_W + room_after(&ed.params, any_changed);
    let meaning_w = width.saturating_sub(fixed).max(12);
    let mut lines = Vec::new();
    for (i, k) in KNOBS.iter().enumerate().skip(first).take(visible) {
        let text = row(k, &ed.params, &app.preset.params, width, meaning_w);
        let style = if i == ed.selected {
            c.selected()
        } else if k.differs(&ed.params, &app.preset.params) {
            c.key()
        } else {
            ratatui::style::Style::new()
        };
        lines.push(Line::styled(text, style));
    }
    frame.render_widget(Paragraph::new(lines), list);
    frame.render_widget(about, help);
    let status_line = match (&ed.error, &ed.stopped) {
        (Some(e), _) => Line::styled(e.to_string(), c.error()),
        (None, Some(why)) => Line::styled(format!("stops here: {why}"), c.error()),
        (None, None) => idle_or_valid(app, ed),
    };
    frame.render_widget(
        Paragraph::new(status_line).wrap(Wrap { trim: true }),
        status,
    );
}

/// The status line when nothing is refused: the values in force, or valid edits and what
/// Enter and `a` do with them.
fn idle_or_valid(app: &App, ed: &Editor) -> Line<'static> {
    let c = app.screen.colors;
    if ed.params == ed.from {
        Line::styled(
            "the values in force now; change some, then Enter (restart) or a (continue)",
            c.dim(),
        )
    } else {
        {
            let changed = crate::model::protocol::changed_values(&ed.from, &ed.params);
            let fixed = changed
                .keys()
                .find(|k| k.access() == crate::model::schema::Access::File);
            let continuing = match fixed {
                Some(k) => format!(" · a: {} may not change during a run", k.symbol()),
                None => format!(
                    " · a continues from day {}",
                    num(app.latest.as_ref().map_or(0.0, |s| s.t_days))
                ),
            };
            Line::from(vec![
                Span::styled("valid", c.key()),
                Span::raw(" · Enter restarts from t = 0 with them"),
                Span::raw(continuing),
            ])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meanings_are_cut_to_what_the_key_is() {
        let short = |key: &str| short_meaning(crate::model::schema::doc(key).unwrap().meaning);
        assert_eq!(
            short("culture.traction"),
            "T_b, fluid traction on the construct at x = L"
        );
        assert_eq!(short("time.dt_hours"), "Δt, time step");
        assert_eq!(short("cells.k_qui"), "k_qui, quiescence loss rate");
        assert_eq!(
            short("solver.switch_timing"),
            "when the switches H_r, H_c are evaluated"
        );
        // Every knob has a few words.
        for k in KNOBS {
            let s = short_meaning(k.doc().meaning);
            assert!((3..=60).contains(&s.chars().count()), "{}: {s:?}", k.key);
        }
    }

    #[test]
    fn rows_fit_their_width_and_line_up() {
        let p = Params::default();
        let mut q = p.clone();
        q.cells.k_g = 1e-6;
        for width in [74, 82] {
            let meaning_w = width - (2 + 1 + VALUE_W + 1 + UNIT_W + PRESET_W);
            let rows: Vec<String> = KNOBS
                .iter()
                .map(|k| row(k, &q, &p, width, meaning_w))
                .collect();
            let value_end = 2 + meaning_w + 1 + VALUE_W;
            for (k, r) in KNOBS.iter().zip(&rows) {
                assert_eq!(Span::raw(r.as_str()).width(), width, "{r:?}");
                let cols: Vec<char> = r
                    .chars()
                    .filter(|c| !('\u{300}'..='\u{36f}').contains(c))
                    .collect();
                if k.nudge != crate::explorer::knobs::Nudge::Choice {
                    assert_eq!(cols[value_end], ' ', "{}: {r:?}", k.key);
                    assert_ne!(cols[value_end - 1], ' ', "{}: {r:?}", k.key);
                }
            }
            let kg = KNOBS
                .iter()
                .position(|k| k.key.name() == "cells.k_g")
                .unwrap();
            assert!(
                rows[kg].starts_with("* k_g, proliferation rate "),
                "{}",
                rows[kg]
            );
            assert!(
                rows[kg].contains(" 1.000e-6 1/s       preset 1.000e-5"),
                "{}",
                rows[kg]
            );
        }
    }
}
