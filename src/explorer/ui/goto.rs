//! `g`: the "go to day" prompt.

use super::super::app::App;
use super::centered;
use crate::model::units::num;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph};

pub fn render(app: &App, text: &str, frame: &mut Frame, area: Rect) {
    let c = app.screen.colors;
    let popup = centered(area, 44, 5);
    let block = super::panel(c, crate::explorer::keymap::GOTO_KEYS.title());
    let lines = vec![
        Line::from(vec![
            Span::raw("day "),
            Span::styled(format!("{text}_"), c.key()),
        ]),
        Line::styled(
            format!(
                "0 to {}; the run goes there and pauses",
                num(app.params.time.end_days)
            ),
            c.dim(),
        ),
        Line::styled(
            format!("(run so far: to day {:.2})", app.latest_t()),
            c.dim(),
        ),
    ];
    frame.render_widget(Clear, popup);
    frame.render_widget(Paragraph::new(lines).block(block), popup);
}
