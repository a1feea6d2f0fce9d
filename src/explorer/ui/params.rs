//! `e`: the parameter panel of a what-if run.

use super::super::app::App;
use super::super::knobs::KNOBS;
use super::super::overlays::Editor;
use super::{centered, fit};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Wrap};

pub fn render(app: &App, ed: &Editor, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    let popup = centered(
        area,
        area.width.saturating_sub(4).min(84),
        area.height.saturating_sub(2),
    );
    let block = super::panel(
        c,
        " parameters · ↑/↓ choose · ←/→ change · d preset values · Enter run · Esc cancel ",
    );
    let inner = block.inner(popup);
    frame.render_widget(Clear, popup);
    frame.render_widget(block, popup);
    if inner.height < 3 {
        return;
    }
    let [list, status] = Layout::vertical([Constraint::Min(1), Constraint::Length(2)]).areas(inner);
    let visible = usize::from(list.height);
    let first = ed
        .selected
        .saturating_sub(visible / 2)
        .min(KNOBS.len().saturating_sub(visible));
    let width = usize::from(list.width);
    let mut lines = Vec::new();
    for (i, k) in KNOBS.iter().enumerate().skip(first).take(visible) {
        let (v, base) = (k.text(&ed.params), k.text(&app.preset.params));
        let changed = k.differs(&ed.params, &app.preset.params);
        let mark = if changed { "*" } else { " " };
        let mut text = format!("{mark} {:<30} {v:>11} {:<15}", k.key, k.unit(&ed.params));
        if changed {
            text.push_str(&format!(" preset {base}"));
        }
        let text = format!("{:<width$}", fit(&text, width));
        let style = if i == ed.selected {
            c.selected()
        } else if changed {
            c.key()
        } else {
            ratatui::style::Style::new()
        };
        lines.push(Line::styled(text, style));
    }
    frame.render_widget(Paragraph::new(lines), list);
    let status_line = match &ed.error {
        Some(e) => Line::styled(e.to_string(), c.error()),
        None if ed.params == app.params => {
            Line::styled("the running values; change some, then Enter", c.dim())
        }
        None => Line::from(vec![
            Span::styled("valid", c.key()),
            Span::raw(" · Enter restarts from t = 0 with these values"),
        ]),
    };
    frame.render_widget(
        Paragraph::new(status_line).wrap(Wrap { trim: true }),
        status,
    );
}
