//! Small charts of the probe at x = L/2 over time: φ_n, φ_v, φ_q, φ_ECM, c, p, each with
//! its current value (at the time cursor, when there is one) and range; a baseline run is
//! drawn as a dim ghost under the live curve, and the cursor as a vertical line. Under
//! them a band of the probe's anisotropic time share, coloured as the ξ heatmap. The
//! strip drawing is shared with the profiles ([`super::profiles`]).

use super::super::app::App;
use super::super::history::{self, Field, Row, Series};
use super::super::theme::{ANISOTROPIC_RGB, Palette, SERIES_RGB, share_glyph, share_rgb};
use super::{fit, units};
use crate::model::params::Params;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, Paragraph};

/// (x, y) points of a curve.
pub(super) type Points = Vec<(f64, f64)>;

/// Width of the label column.
pub(super) const LABEL_W: u16 = 17;

/// One strip: a curve (and its baseline ghost) with a label column.
pub(super) struct Strip<'a> {
    /// Which quantity (its name and colour).
    pub series: Series,
    /// The value named in the label column.
    pub value: Option<f64>,
    /// The live points.
    pub live: &'a [(f64, f64)],
    /// The baseline's points (empty without a baseline).
    pub ghost: &'a [(f64, f64)],
    /// The horizontal axis' bounds.
    pub x_bounds: [f64; 2],
    /// A vertical line at this abscissa (the time cursor).
    pub marker: Option<f64>,
    /// A dim horizontal line at this value when the data reach it (c_thr on the c strip).
    pub level: Option<f64>,
}

/// The y margin around [lo, hi]: 4 %. ratatui rounds a point to the nearest dot row, and
/// with this margin the extremes are never exactly half-way between two rows (at 5 % they
/// are for 12 dot rows), so rounding-level changes of the data cannot move them.
fn margin(lo: f64, hi: f64) -> f64 {
    ((hi - lo) * 0.04)
        .max(hi.abs().max(lo.abs()) * 1e-9)
        .max(1e-300)
}

/// The label column's `max` and `min` lines.
fn range_lines(c: Palette, show: impl Fn(f64) -> String, lo: f64, hi: f64) -> [Line<'static>; 2] {
    [
        Line::styled(fit(&format!("max {}", show(hi)), 16), c.dim()),
        Line::styled(fit(&format!("min {}", show(lo)), 16), c.dim()),
    ]
}

/// The vertical cursor line at abscissa `t` over [lo, hi] padded by `pad`.
fn cursor_line(t: Option<f64>, lo: f64, hi: f64, pad: f64) -> Points {
    t.map(|t| vec![(t, lo - pad), (t, hi + pad)])
        .unwrap_or_default()
}

/// Draws `sets` into `plot` with the given bounds, and the cursor line when it has points.
fn draw_chart<'a>(
    c: Palette,
    mut sets: Vec<Dataset<'a>>,
    cursor: &'a [(f64, f64)],
    [x0, x1]: [f64; 2],
    (lo, hi, pad): (f64, f64, f64),
    frame: &mut Frame,
    plot: Rect,
) {
    if !cursor.is_empty() {
        sets.push(
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(c.cursor())
                .data(cursor),
        );
    }
    let chart = Chart::new(sets)
        .x_axis(Axis::default().bounds([x0, x1.max(x0 + 1e-9)]))
        .y_axis(Axis::default().bounds([lo - pad, hi + pad]));
    frame.render_widget(chart, plot);
}

/// Draws the six strips of a panel: the four fractions on one axis when the app asks for
/// it ([`render_strips_shared`]), else a strip each ([`render_strips`]).
pub(super) fn draw_strips(app: &App, strips: &[Strip<'_>], frame: &mut Frame, area: Rect) {
    if app.shared_axis {
        let baseline = app.baseline.is_some();
        render_strips_shared(app.colors, &app.params, strips, baseline, frame, area);
    } else {
        render_strips(app.colors, &app.params, strips, frame, area);
    }
}

/// The four fractions on one axis (the paper's Fig. 2): one chart, each fraction in its
/// colour (and, without colours, its own marker), the label column a legend with each
/// value, and a line for the dim ghosts when there is a `baseline`.
fn render_shared(
    c: Palette,
    params: &Params,
    strips: &[Strip<'_>],
    baseline: bool,
    frame: &mut Frame,
    row: Rect,
) {
    let [label, plot] =
        Layout::horizontal([Constraint::Length(LABEL_W), Constraint::Min(0)]).areas(row);
    const MARKERS: [Marker; 4] = [Marker::Braille, Marker::Dot, Marker::Block, Marker::Bar];
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in strips {
        for &(_, v) in s.live.iter().chain(s.ghost) {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    let mut text = Vec::new();
    for (k, s) in strips.iter().enumerate() {
        let field = s.series.field();
        let value = s
            .value
            .map_or("–".into(), |v| units::show(field, params, v));
        let mark = if c.has_color() {
            "─".to_string()
        } else {
            ["⠒", "•", "█", "▄"][k].to_string()
        };
        text.push(Line::from(vec![
            Span::styled(format!("{mark} "), c.fg(SERIES_RGB[k])),
            Span::styled(
                format!("{:<6}", s.series.label()),
                c.fg(SERIES_RGB[k]).add_modifier(Modifier::BOLD),
            ),
            Span::raw(fit(&value, 9)),
        ]));
    }
    if lo <= hi {
        let show = |v| units::show(strips[0].series.field(), params, v);
        text.extend(range_lines(c, show, lo, hi));
    }
    if baseline {
        text.push(Line::styled("dim: baseline", c.dim()));
    }
    frame.render_widget(Paragraph::new(text), label);
    if lo > hi {
        return;
    }
    let pad = margin(lo, hi);
    let mut sets = Vec::new();
    for s in strips {
        if !s.ghost.is_empty() {
            sets.push(
                Dataset::default()
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(c.dim())
                    .data(s.ghost),
            );
        }
    }
    for (k, s) in strips.iter().enumerate() {
        sets.push(
            Dataset::default()
                .marker(if c.has_color() {
                    Marker::Braille
                } else {
                    MARKERS[k]
                })
                .graph_type(GraphType::Line)
                .style(c.fg(SERIES_RGB[k]))
                .data(s.live),
        );
    }
    let cursor = cursor_line(strips[0].marker, lo, hi, pad);
    draw_chart(
        c,
        sets,
        &cursor,
        strips[0].x_bounds,
        (lo, hi, pad),
        frame,
        plot,
    );
}

/// Draws the six strips of `strips` stacked in `inner`; with `shared`, the four fractions
/// on one axis ([`render_shared`]) above c and p.
fn render_strips_shared(
    c: Palette,
    params: &Params,
    strips: &[Strip<'_>],
    baseline: bool,
    frame: &mut Frame,
    inner: Rect,
) {
    if inner.height == 0 || inner.width <= LABEL_W || strips.len() != 6 {
        return;
    }
    let rows = Layout::vertical([
        Constraint::Fill(4),
        Constraint::Fill(1),
        Constraint::Fill(1),
    ])
    .split(inner);
    render_shared(c, params, &strips[..4], baseline, frame, rows[0]);
    for (strip, &row) in strips[4..].iter().zip(rows[1..].iter()) {
        if row.height > 0 {
            render_strip(c, params, strip, frame, row);
        }
    }
}

/// Draws the six strips of `strips` stacked in `inner`.
fn render_strips(
    c: Palette,
    params: &Params,
    strips: &[Strip<'_>],
    frame: &mut Frame,
    inner: Rect,
) {
    if inner.height == 0 || inner.width <= LABEL_W {
        return;
    }
    let rows = Layout::vertical(vec![Constraint::Fill(1); strips.len()]).split(inner);
    for (strip, &row) in strips.iter().zip(rows.iter()) {
        if row.height > 0 {
            render_strip(c, params, strip, frame, row);
        }
    }
}

fn render_strip(c: Palette, params: &Params, strip: &Strip<'_>, frame: &mut Frame, row: Rect) {
    let [label, plot] =
        Layout::horizontal([Constraint::Length(LABEL_W), Constraint::Min(0)]).areas(row);
    let field = strip.series.field();
    // Noise below the floor is drawn (and said) as 0.
    let floor = |pts: &[(f64, f64)]| -> Points {
        pts.iter()
            .map(|&(x, v)| (x, units::floored(field, params, v)))
            .collect()
    };
    let (live, ghost) = (floor(strip.live), floor(strip.ghost));
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(_, v) in live.iter().chain(&ghost) {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let k = Series::ALL
        .iter()
        .position(|s| *s == strip.series)
        .unwrap_or(0);
    let style = c.fg(SERIES_RGB[k]);
    let mut text = vec![Line::from(vec![
        Span::styled(
            format!("{:<6}", strip.series.label()),
            style.add_modifier(Modifier::BOLD),
        ),
        Span::raw(fit(
            &strip
                .value
                .map_or("–".into(), |v| units::show(field, params, v)),
            11,
        )),
    ])];
    if lo <= hi {
        let show = |v| units::show(field, params, v);
        text.extend(range_lines(c, show, lo, hi));
    }
    frame.render_widget(Paragraph::new(text), label);
    if lo > hi {
        return;
    }
    let pad = margin(lo, hi);
    let mut sets = Vec::new();
    let level_line: Vec<(f64, f64)> = strip
        .level
        .filter(|&l| lo <= l && l <= hi)
        .map(|l| vec![(strip.x_bounds[0], l), (strip.x_bounds[1], l)])
        .unwrap_or_default();
    if !level_line.is_empty() {
        sets.push(
            Dataset::default()
                .marker(Marker::Dot)
                .graph_type(GraphType::Line)
                .style(c.dim())
                .data(&level_line),
        );
    }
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
    let cursor = cursor_line(strip.marker, lo, hi, pad);
    draw_chart(c, sets, &cursor, strip.x_bounds, (lo, hi, pad), frame, plot);
}

/// The probe panel.
pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    let title = match (app.probe_row, &app.latest) {
        (Some(_), _) => format!(
            " probe x = {:.4} cm · ↑/↓ moves ",
            app.probe_fraction() * app.params.domain.length_cm
        ),
        (None, Some(s)) => format!(" probe x = {:.4} cm ", s.probe.x_cm),
        (None, None) => " probe x = L/2 ".to_string(),
    };
    let block = super::panel(c, title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let end = app.params.time.end_days.max(
        app.baseline
            .as_ref()
            .and_then(|b| b.curves.t_days.last().copied())
            .unwrap_or(0.0),
    );
    // The solver's probe is recorded at every step; a moved one is read from the
    // remembered rows (the heatmap's), at the same node of the baseline's rows.
    let at_node = |rows: &[Row], s: Series, j: usize| -> Points {
        let f = s.field().index();
        rows.iter()
            .filter_map(|r| r.fields[f].get(j).map(|&v| (r.t_days, f64::from(v))))
            .collect()
    };
    let data: Vec<(Points, Points)> = Series::ALL
        .iter()
        .map(|&s| match app.probe_row {
            None => (
                app.history.curves.points(s),
                app.baseline
                    .as_ref()
                    .map(|b| b.curves.points(s))
                    .unwrap_or_default(),
            ),
            Some(j) => (
                at_node(&app.history.rows, s, j),
                app.baseline
                    .as_ref()
                    .map(|b| at_node(&b.rows, s, j))
                    .unwrap_or_default(),
            ),
        })
        .collect();
    let strips: Vec<Strip<'_>> = Series::ALL
        .iter()
        .zip(&data)
        .map(|(&series, (live, ghost))| Strip {
            series,
            value: app.probe_value(series),
            live,
            ghost,
            x_bounds: [0.0, end],
            marker: app.cursor,
            level: (series == Series::C).then_some(app.params.oxygen.c_thr),
        })
        .collect();
    // The share band and the time axis under the strips, the same ticks as the heatmap's.
    let [strips_area, band, axis] = Layout::vertical([
        Constraint::Min(0),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(inner);
    draw_strips(app, &strips, frame, strips_area);
    share_band(app, end, frame, band);
    if axis.width > LABEL_W {
        let text = format!(
            "{:<w$}{}",
            "t, days",
            super::time_axis(end, axis.width - LABEL_W),
            w = usize::from(LABEL_W)
        );
        frame.render_widget(Paragraph::new(text).style(c.dim()), axis);
    }
}

/// The probe's anisotropic time share over time, one cell per column: the label column
/// with the share the strips' values are read at ([`App::probe_share`]), then each
/// column's time-weighted share ([`history::mean_share`]) in the ξ heatmap's colours (its
/// glyphs without colours); the cursor's column is marked.
fn share_band(app: &App, end: f64, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    if area.width <= LABEL_W || area.height == 0 {
        return;
    }
    let [label, band] =
        Layout::horizontal([Constraint::Length(LABEL_W), Constraint::Min(0)]).areas(area);
    let value = app
        .probe_share()
        .map_or("–".into(), |v| units::show(Field::Xi, &app.params, v));
    let text = Line::from(vec![
        Span::styled(
            format!("{:<6}", "aniso"),
            c.fg(ANISOTROPIC_RGB).add_modifier(Modifier::BOLD),
        ),
        Span::raw(fit(&value, 11)),
    ]);
    frame.render_widget(Paragraph::new(text), label);
    // The solver's probe has its own series; a moved one is read from the rows.
    let (times, shares): (Vec<f64>, Vec<f64>) = match app.probe_row {
        None => (
            app.history.curves.t_days.clone(),
            app.history.curves.share.clone(),
        ),
        Some(j) => app
            .history
            .rows
            .iter()
            .filter_map(|r| {
                let v = r.fields[Field::Xi.index()].get(j)?;
                Some((r.t_days, f64::from(*v)))
            })
            .unzip(),
    };
    let Some(&last) = times.last() else {
        return;
    };
    let width = f64::from(band.width);
    let end = end.max(1e-12);
    let cursor_col = app
        .cursor
        .map(|t| ((t / end * width).floor().max(0.0) as u16).min(band.width - 1));
    let buf = frame.buffer_mut();
    for col in 0..band.width {
        let (t_lo, t_hi) = (
            f64::from(col) * end / width,
            f64::from(col + 1) * end / width,
        );
        if t_lo > last + 1e-9 {
            break;
        }
        let span = history::times_in(&times, t_lo, t_hi);
        let Some(share) = history::mean_share(&times, span, |i| shares[i]) else {
            continue;
        };
        let Some(cell) = buf.cell_mut((band.x + col, band.y)) else {
            continue;
        };
        let t = share as f32;
        if c.has_color() {
            cell.set_symbol(" ").set_bg(c.rgb(share_rgb(t)));
        } else {
            cell.set_symbol(share_glyph(t));
        }
        if cursor_col == Some(col) {
            cell.set_symbol("│").set_style(c.cursor());
        }
    }
}
