//! Footer: the keys.

use super::super::app::App;
use super::super::keymap::KEYMAP;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

/// The footer's (keys, label) pairs, from [`KEYMAP`].
fn entries() -> impl Iterator<Item = (&'static str, &'static str)> {
    KEYMAP.iter().filter_map(|b| b.footer)
}

fn text_len() -> usize {
    entries()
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
    for (k, d) in entries() {
        spans.push(Span::styled(k, c.key()));
        spans.push(Span::styled(format!(" {d}  "), c.dim()));
    }
    frame.render_widget(
        Paragraph::new(Line::from(spans)).wrap(Wrap { trim: true }),
        area,
    );
}
