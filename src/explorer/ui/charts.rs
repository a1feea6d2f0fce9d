//! Small charts of the probe at x = L/2 over time: φ_n, φ_v, φ_q, φ_ECM, c, p, each with
//! its current value and range; a baseline run is drawn as a dim ghost under the live curve.

use super::super::app::App;
use super::super::history::Series;
use super::super::theme::SERIES_RGB;
use super::{fit, num};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, Paragraph};

/// Width of the label column.
const LABEL_W: u16 = 17;

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    let title = match &app.latest {
        Some(s) => format!(" probe x = {:.4} cm ", s.probe.x_cm),
        None => " probe x = L/2 ".to_string(),
    };
    let block = super::panel(c, title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    if inner.height == 0 || inner.width <= LABEL_W {
        return;
    }
    let rows = Layout::vertical([Constraint::Fill(1); 6]).split(inner);
    let end = app.params.time.end_days.max(
        app.baseline
            .as_ref()
            .and_then(|b| b.curves.t_days.last().copied())
            .unwrap_or(0.0),
    );
    for (k, series) in Series::ALL.iter().enumerate() {
        let row = rows[k];
        if row.height == 0 {
            continue;
        }
        let [label, plot] =
            Layout::horizontal([Constraint::Length(LABEL_W), Constraint::Min(0)]).areas(row);
        let live = app.history.curves.points(*series);
        let ghost = app
            .baseline
            .as_ref()
            .map(|b| b.curves.points(*series))
            .unwrap_or_default();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &(_, v) in live.iter().chain(&ghost) {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        let current = app.latest.as_ref().map(|s| series.probe(s));
        let style = c.fg(SERIES_RGB[k]);
        let mut text = vec![Line::from(vec![
            Span::styled(
                format!("{:<6}", series.label()),
                style.add_modifier(Modifier::BOLD),
            ),
            Span::raw(fit(&current.map_or("–".into(), num), 10)),
        ])];
        if lo <= hi {
            text.push(Line::styled(fit(&format!("max {}", num(hi)), 16), c.dim()));
            text.push(Line::styled(fit(&format!("min {}", num(lo)), 16), c.dim()));
        }
        frame.render_widget(Paragraph::new(text), label);
        if lo > hi {
            continue;
        }
        // A 4 % margin: ratatui rounds a point to the nearest dot row, and with this margin
        // the extremes are never exactly half-way between two rows (at 5 % they are for
        // 12 dot rows), so rounding-level changes of the data cannot move them.
        let pad = ((hi - lo) * 0.04)
            .max(hi.abs().max(lo.abs()) * 1e-9)
            .max(1e-300);
        let mut sets = Vec::new();
        if !ghost.is_empty() {
            let ghost_style = if c.has_color() {
                c.dim()
            } else {
                Style::new().add_modifier(Modifier::DIM)
            };
            sets.push(
                Dataset::default()
                    .marker(if c.has_color() {
                        Marker::Braille
                    } else {
                        Marker::Dot
                    })
                    .graph_type(GraphType::Line)
                    .style(ghost_style)
                    .data(&ghost),
            );
        }
        sets.push(
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(style)
                .data(&live),
        );
        let chart = Chart::new(sets)
            .x_axis(Axis::default().bounds([0.0, end.max(1e-9)]))
            .y_axis(Axis::default().bounds([lo - pad, hi + pad]));
        frame.render_widget(chart, plot);
    }
}
