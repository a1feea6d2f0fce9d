//! Profiles over x at the cursor's time (live: the newest remembered state): φ_n, φ_v,
//! φ_q, φ_ECM, c, p from the wall (x = 0, left) to the fluid (x = L, right), each with its
//! value at the probe; a baseline's profile at the same time is drawn as a dim ghost.

use super::super::app::App;
use super::super::history::{Row, Series};
use super::charts::{Points, Strip, draw_strips};
use crate::model::params::Kinematics;
use ratatui::Frame;
use ratatui::layout::Rect;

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

/// The value at the middle of a profile (the probe's place, x = L/2).
fn middle(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(points[n / 2].1),
        _ => Some(0.5 * (points[n / 2 - 1].1 + points[n / 2].1)),
    }
}

/// The profiles panel.
pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    let coord = if app.params.mechanics.kinematics == Kinematics::Finite {
        "X"
    } else {
        "x"
    };
    let title = match app.view_row() {
        Some(r) => format!(
            " profiles at t = {:.2} d · {coord}: wall 0 → fluid L ",
            r.t_days
        ),
        None => " profiles ".to_string(),
    };
    let block = super::panel(c, title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let length = app.params.domain.length_cm;
    let t = app.view_t();
    let live_row = app.view_row();
    let ghost_row = app.baseline.as_ref().and_then(|b| b.row_at(t));
    let data: Vec<(Points, Points)> = Series::ALL
        .iter()
        .map(|&s| {
            (
                live_row.map(|r| profile(r, s, length)).unwrap_or_default(),
                ghost_row.map(|r| profile(r, s, length)).unwrap_or_default(),
            )
        })
        .collect();
    let strips: Vec<Strip<'_>> = Series::ALL
        .iter()
        .zip(&data)
        .map(|(&series, (live, ghost))| Strip {
            series,
            value: middle(live),
            live,
            ghost,
            x_bounds: [0.0, length],
            marker: None,
            level: (series == Series::C).then_some(app.params.oxygen.c_thr),
        })
        .collect();
    draw_strips(app, &strips, frame, inner);
}
