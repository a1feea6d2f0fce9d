//! Profiles over x at the cursor's time (live: the newest remembered state): φ_n, φ_v,
//! φ_q, φ_ECM, c, p from the wall (x = 0, left) to the fluid (x = L, right), each with its
//! value at the probe; a baseline's profile at the same time is drawn as a dim ghost.

use super::super::app::App;
use super::super::history::{self, Row, Series};
use super::charts::{Points, Strip, draw_strips, plot_left};
use crate::model::params::Kinematics;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::layout::{Constraint, Layout};
use ratatui::widgets::Paragraph;

/// (x, value) points of `series` in `row`, the nodes evenly spread over [0, `length`].
fn profile(row: &Row, series: Series, length: f64) -> Points {
    let values = &row.fields[series.field().index()];
    let last = values.len().saturating_sub(1).max(1) as f64;
    values
        .iter()
        .enumerate()
        .map(|(j, &v)| (j as f64 / last * length, f64::from(v)))
        .collect()
}

/// The value of a profile at `frac` of its length (the probe's node).
fn at(points: &[(f64, f64)], frac: f64) -> Option<f64> {
    let n = points.len();
    if n == 0 {
        return None;
    }
    let j = ((frac * (n - 1) as f64).round() as usize).min(n - 1);
    Some(points[j].1)
}

/// The profiles panel.
pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.screen.colors;
    let coord = if app.params.mechanics.kinematics == Kinematics::Finite {
        "X"
    } else {
        "x"
    };
    let title = match app.view_row() {
        Some(r) => {
            let long = format!(
                " profiles at t = {:.2} d · {coord}: wall 0 → fluid L ",
                r.t_days
            );
            if long.chars().count() + 2 <= usize::from(area.width) {
                long
            } else {
                format!(" profiles at t = {:.2} d ", r.t_days)
            }
        }
        None => " profiles ".to_string(),
    };
    let block = super::panel(c, title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let length = app.params.domain.length_cm;
    let t = app.view_t();
    let live_row = app.view_row();
    let ghost_row = app.display.baseline.as_ref().and_then(|b| b.row_at(t));
    let other_row = app
        .compare
        .as_ref()
        .and_then(|o| history::row_at(&o.history.rows, t));
    let data: Vec<(Points, Points, Points)> = Series::ALL
        .iter()
        .map(|&s| {
            let of = |r: Option<&Row>| r.map(|r| profile(r, s, length)).unwrap_or_default();
            (of(live_row), of(ghost_row), of(other_row))
        })
        .collect();
    // The probe's place, as a vertical line (x = L/2 unless moved with ↑/↓).
    let probe_x = app.probe_fraction() * length;
    let strips: Vec<Strip<'_>> = Series::ALL
        .iter()
        .zip(&data)
        .map(|(&series, (live, ghost, other))| Strip {
            series,
            value: at(live, app.probe_fraction()),
            live,
            ghost,
            ghost_value: at(ghost, app.probe_fraction()),
            other,
            other_value: at(other, app.probe_fraction()),
            x_bounds: [0.0, length],
            marker: Some(probe_x),
            level: super::charts::level(app, series),
            independent: app.display.independent_scales,
            ascii: app.ascii,
        })
        .collect();
    // A row where the probe panel has its share band, so both panels' strips line up.
    let [strips_area, _, axis] = Layout::vertical([
        Constraint::Min(0),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(inner);
    draw_strips(app, &strips, frame, strips_area);
    let left = plot_left(axis.width);
    if axis.width > left {
        let text = format!(
            "{:<w$}{}",
            format!("{coord}, cm"),
            super::axis(length, axis.width - left, "cm"),
            w = usize::from(left)
        );
        frame.render_widget(Paragraph::new(text).style(c.dim()), axis);
    }
}
