//! Footer: the keys, laid out in whole entries (an entry never breaks across lines), and
//! `L locked` while the heatmap's range is locked.

use super::super::app::App;
use super::super::keymap::KEYMAP;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

/// The footer's (keys, label) pairs, from [`KEYMAP`], with `L locked` first when the
/// heatmap field's range is `locked`.
fn entries(locked: bool) -> impl Iterator<Item = (&'static str, &'static str)> {
    locked
        .then_some(("L", "locked"))
        .into_iter()
        .chain(KEYMAP.iter().filter_map(|b| b.footer))
}

/// True when the heatmap's field has a locked range.
fn locked(app: &App) -> bool {
    app.locked_range(app.field).is_some()
}

/// The entries of each line at `width`: as many whole entries per line as fit.
fn layout(width: u16, locked: bool) -> Vec<Vec<(&'static str, &'static str)>> {
    let width = usize::from(width.max(1));
    let mut lines: Vec<Vec<(&str, &str)>> = vec![Vec::new()];
    let mut used = 0;
    for (k, d) in entries(locked) {
        // "k d" plus two spaces before the next entry.
        let len = k.chars().count() + 1 + d.chars().count();
        let sep = if used == 0 { 0 } else { 2 };
        if used > 0 && used + sep + len > width {
            lines.push(Vec::new());
            used = 0;
        }
        used += if used == 0 { len } else { 2 + len };
        if let Some(l) = lines.last_mut() {
            l.push((k, d));
        }
    }
    lines
}

/// Rows the footer needs at `width` (at most 3; what does not fit is in the help).
pub fn height(app: &App, width: u16) -> u16 {
    layout(width, locked(app)).len().clamp(1, 3) as u16
}

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    let lines: Vec<Line> = layout(area.width, locked(app))
        .into_iter()
        .map(|entries| {
            let mut spans = Vec::new();
            for (i, (k, d)) in entries.into_iter().enumerate() {
                if i > 0 {
                    spans.push(Span::raw("  "));
                }
                spans.push(Span::styled(k, c.key()));
                spans.push(Span::styled(format!(" {d}"), c.dim()));
            }
            Line::from(spans)
        })
        .collect();
    frame.render_widget(Paragraph::new(lines), area);
}
