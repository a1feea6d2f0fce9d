//! Footer: the keys.

use super::super::app::App;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

/// (key, what it does).
pub const KEYS: &[(&str, &str)] = &[
    ("space", "pause"),
    ("n", "step"),
    ("r", "reset"),
    ("[ ]", "preset"),
    ("p", "pick"),
    ("+ -", "speed"),
    ("h", "field"),
    ("e", "params"),
    ("b", "baseline"),
    ("w", "write preset"),
    ("s", "save csv"),
    ("?", "help"),
    ("q", "quit"),
];

fn text_len() -> usize {
    KEYS.iter()
        .map(|(k, d)| k.chars().count() + d.len() + 3)
        .sum()
}

/// Rows the footer needs at `width`.
pub fn height(width: u16) -> u16 {
    let usable = usize::from(width.saturating_sub(8)).max(1);
    text_len().div_ceil(usable).clamp(1, 3) as u16
}

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    let mut spans = Vec::new();
    for (k, d) in KEYS {
        spans.push(Span::styled(*k, c.key()));
        spans.push(Span::styled(format!(" {d}  "), c.dim()));
    }
    frame.render_widget(
        Paragraph::new(Line::from(spans)).wrap(Wrap { trim: true }),
        area,
    );
}
