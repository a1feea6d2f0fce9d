//! `p`: pick a preset.

use super::super::app::App;
use super::{centered, fit};
use crate::model::units;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::Line;
use ratatui::widgets::{Clear, Paragraph, Wrap};

pub fn render(app: &App, sel: usize, frame: &mut Frame, area: Rect) {
    let c = app.screen.colors;
    let n = app.control.presets.len();
    let popup = centered(
        area,
        area.width.saturating_sub(4).min(80),
        (n as u16 + 6).min(area.height.saturating_sub(2)),
    );
    let block = super::panel(c, crate::explorer::keymap::PICKER_KEYS.title());
    let inner = block.inner(popup);
    frame.render_widget(Clear, popup);
    frame.render_widget(block, popup);
    if inner.height < 3 {
        return;
    }
    let [list, about] = Layout::vertical([Constraint::Min(1), Constraint::Length(3)]).areas(inner);
    let visible = usize::from(list.height);
    let first = sel
        .saturating_sub(visible / 2)
        .min(n.saturating_sub(visible));
    let width = usize::from(list.width);
    let lines: Vec<Line> = app
        .control
        .presets
        .iter()
        .enumerate()
        .skip(first)
        .take(visible)
        .map(|(i, p)| {
            let current = if i == app.control.preset_index {
                "●"
            } else {
                " "
            };
            let text = format!("{current} {}", p.name);
            let text = format!("{:<width$}", fit(&text, width));
            Line::styled(text, if i == sel { c.selected() } else { Style::new() })
        })
        .collect();
    frame.render_widget(Paragraph::new(lines), list);
    if let Some(p) = app.control.presets.get(sel) {
        let text = units::plain(&p.description);
        let text = if p.figures.is_empty() {
            text
        } else {
            format!("{text} ({})", p.figures.join(", "))
        };
        frame.render_widget(
            Paragraph::new(text)
                .style(c.dim())
                .wrap(Wrap { trim: true }),
            about,
        );
    }
}
