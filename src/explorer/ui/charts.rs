//! Small charts of the probe at x = L/2 over time: φ_n, φ_v, φ_q, φ_ECM, c, p, each with
//! its current value (at the time cursor, when there is one) and range; a baseline run is
//! drawn as a dim ghost under the live curve, and the cursor as a vertical line. Under
//! them a band of the probe's anisotropic time share, coloured as the ξ heatmap. The
//! strip drawing is shared with the profiles ([`super::profiles`]).

use super::super::app::App;
use super::super::history::{self, Row, Series};
use super::super::scale::step_up;
use super::super::theme::{ANISOTROPIC_RGB, Palette, Ramp, SERIES_RGB};
use super::fit;
use crate::model::params::Params;
use crate::model::units;
use crate::sim::Field;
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

/// Where the plots start in a panel `width` columns wide: after the label column and, when
/// the plots keep [`TICKS_MIN_PLOT`] columns beside it, the y-tick column. The strips, the
/// share band and the axes under them all start there, so their columns line up.
pub(super) fn plot_left(width: u16) -> u16 {
    if width >= LABEL_W + TICKS_W + TICKS_MIN_PLOT {
        LABEL_W + TICKS_W
    } else {
        LABEL_W
    }
}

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
    /// The baseline's value at the views' time (named in the label column).
    pub ghost_value: Option<f64>,
    /// The compared run's points (empty without one), drawn dashed.
    pub other: &'a [(f64, f64)],
    /// The compared run's value at the views' time.
    pub other_value: Option<f64>,
    /// The horizontal axis' bounds.
    pub x_bounds: [f64; 2],
    /// A vertical line at this abscissa (the time cursor).
    pub marker: Option<f64>,
    /// A dim horizontal line at this value when the data reach it (c_thr on the c strip,
    /// the switch's threshold on the r/r̄ strip), named in the label column.
    pub level: Option<f64>,
    /// The compared run on its own range (and its own ticks) instead of this one's.
    pub independent: bool,
    /// Names in ASCII ([`Series::name`]).
    pub ascii: bool,
}

/// The label column's name cell of `name`: six columns, or the name and a space when it
/// is longer (`r/rbar `), and the width left for the value beside it.
fn name_cell(name: &str) -> (String, usize) {
    let n = name.chars().count();
    if n >= 6 {
        (format!("{name} "), 16usize.saturating_sub(n + 1))
    } else {
        (format!("{name:<6}"), 10)
    }
}

/// The range a strip is drawn over, from the data's (`lo`, `hi`): a fraction's and
/// r/r̄'s from 0 (so that 0.035 % to 55.7 % and 4e-10 to 8e-3 do not look alike) up to
/// the data's largest rounded up to 1, 2 or 5 × 10^k (so that a growing curve is not
/// redrawn on a new scale, and its tick label changed, on every frame: only when it
/// crosses a step), and widened to take in the strip's level (c_thr, the switch's
/// threshold), which is then always drawn.
fn strip_range(series: Series, level: Option<f64>, (lo, hi): (f64, f64)) -> (f64, f64) {
    let from_zero = match series {
        Series::PhiN | Series::PhiV | Series::PhiQ | Series::PhiEcm | Series::R => true,
        Series::C | Series::P => false,
    };
    let (mut lo, mut hi) = if from_zero {
        (lo.min(0.0), step_up(hi).max(0.0))
    } else {
        (lo, hi)
    };
    if let Some(l) = level.filter(|l| l.is_finite()) {
        lo = lo.min(l);
        hi = hi.max(l);
    }
    (lo, hi)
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

/// How a curve is drawn besides its colour (the paper's solid, dashed, dotted and
/// dash-dot lines): the second cue for readers who do not tell the colours apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum LineStyle {
    /// A solid line.
    Solid,
    /// Dashes of 6 dots, gaps of 3.
    Dashed,
    /// A dot every 3.
    Dotted,
    /// A dash of 6, a gap of 2, a dot, a gap of 2.
    DashDot,
}

impl LineStyle {
    /// The styles of the four fractions φ_n, φ_v, φ_q, φ_ECM, as in the paper's figures.
    pub(super) const FRACTIONS: [LineStyle; 4] = [
        LineStyle::Solid,
        LineStyle::Dashed,
        LineStyle::Dotted,
        LineStyle::DashDot,
    ];

    /// (drawn, length in braille dots) of one period.
    fn pattern(self) -> &'static [(bool, f64)] {
        match self {
            LineStyle::Solid => &[(true, 1.0)],
            LineStyle::Dashed => &[(true, 6.0), (false, 3.0)],
            LineStyle::Dotted => &[(true, 0.01), (false, 3.0)],
            LineStyle::DashDot => &[(true, 6.0), (false, 2.0), (true, 0.01), (false, 2.0)],
        }
    }

    /// A short sample of the style for a legend.
    pub(super) fn sample(self) -> &'static str {
        match self {
            LineStyle::Solid => "──",
            LineStyle::Dashed => "╌╌",
            LineStyle::Dotted => "┈┈",
            LineStyle::DashDot => "─·",
        }
    }
}

/// The drawn pieces of the polyline `points` in `style`, the dashes measured along the
/// curve in braille dots of `plot` (2 × 4 a cell) over the bounds `x` and `y`: each piece
/// a polyline of its own.
pub(super) fn styled(
    points: &[(f64, f64)],
    style: LineStyle,
    [x0, x1]: [f64; 2],
    [y0, y1]: [f64; 2],
    plot: Rect,
) -> Vec<Points> {
    if style == LineStyle::Solid || points.len() < 2 {
        return vec![points.to_vec()];
    }
    let (sx, sy) = (
        f64::from(plot.width) * 2.0 / (x1 - x0).max(1e-300),
        f64::from(plot.height) * 4.0 / (y1 - y0).max(1e-300),
    );
    let pattern = style.pattern();
    let (mut k, mut left) = (0, pattern[0].1);
    let mut pieces: Vec<Points> = Vec::new();
    let mut current: Points = vec![points[0]];
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (((b.0 - a.0) * sx).powi(2) + ((b.1 - a.1) * sy).powi(2)).sqrt();
        if !len.is_finite() {
            continue;
        }
        let mut done = 0.0;
        while len - done > left {
            done += left;
            let f = done / len.max(1e-300);
            let p = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
            if pattern[k].0 {
                current.push(p);
                pieces.push(std::mem::take(&mut current));
            } else {
                current = vec![p];
            }
            k = (k + 1) % pattern.len();
            left = pattern[k].1;
        }
        left -= len - done;
        if pattern[k].0 {
            current.push(b);
        }
    }
    if pattern[k].0 && current.len() > 1 {
        pieces.push(current);
    }
    // A dot is a piece of (almost) no length: two points one dot apart at most.
    pieces.retain(|p| !p.is_empty());
    for p in &mut pieces {
        if p.len() == 1 {
            p.push(p[0]);
        }
    }
    pieces
}

/// Datasets drawing each piece of `pieces` as a line in `style_of`'s style.
fn line_sets<'a>(
    pieces: &'a [Points],
    style: Style,
    marker: Marker,
) -> impl Iterator<Item = Dataset<'a>> {
    pieces.iter().map(move |p| {
        Dataset::default()
            .marker(marker)
            .graph_type(GraphType::Line)
            .style(style)
            .data(p)
    })
}

/// The label column's y ticks at `height` rows: the range's top on the first row and its
/// bottom on the last, right-aligned against the plot with a tick mark (`┤`), in the
/// strip's unit. Fewer than 2 rows: none.
fn y_ticks(show: impl Fn(f64) -> String, lo: f64, hi: f64, height: u16) -> (String, String) {
    if height < 2 {
        return (String::new(), String::new());
    }
    let w = usize::from(LABEL_W) - 1;
    (
        format!("{:>w$}┤", fit(&show(hi), w)),
        format!("{:>w$}┤", fit(&show(lo), w)),
    )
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
    let mut chart = Chart::new(sets)
        .x_axis(Axis::default().bounds([x0, x1.max(x0 + 1e-9)]))
        .y_axis(Axis::default().bounds([lo - pad, hi + pad]));
    // The chart's canvas clears to its style's background (the terminal's without one).
    if let Some(bg) = c.painted_background() {
        chart = chart.style(Style::new().bg(bg));
    }
    frame.render_widget(chart, plot);
}

/// Draws the six strips of a panel: the four fractions on one axis when the app asks for
/// it ([`render_strips_shared`]), else a strip each ([`render_strips`]).
/// Where the strips do not all have a row, the last row says which are hidden and what
/// shows them ([`hidden_line`]).
pub(super) fn draw_strips(app: &App, strips: &[Strip<'_>], frame: &mut Frame, area: Rect) {
    // Rows each way needs: a strip each, or a row for the fractions' chart and one for
    // each of the rest.
    let needed = if app.display.shared_axis { 4 } else { 7 };
    let rows = usize::from(area.height);
    if rows < needed.min(strips.len()) && rows > 0 {
        let [shown, note] =
            Layout::vertical([Constraint::Min(0), Constraint::Length(1)]).areas(area);
        // A strip a row, the last ones hidden.
        let keep = rows - 1;
        render_strips(
            app.screen.colors,
            &app.params,
            &strips[..keep.min(strips.len())],
            frame,
            shown,
        );
        let hidden: Vec<&str> = strips[keep.min(strips.len())..]
            .iter()
            .map(|s| s.series.name(app.ascii))
            .collect();
        let text = hidden_line(&hidden, !app.display.shared_axis && rows >= 4);
        frame.render_widget(
            Paragraph::new(fit(&text, usize::from(note.width))).style(app.screen.colors.key()),
            note,
        );
        return;
    }
    if app.display.shared_axis {
        let baseline = app.display.baseline.is_some();
        render_strips_shared(
            app.screen.colors,
            &app.params,
            strips,
            baseline,
            frame,
            area,
        );
    } else {
        render_strips(app.screen.colors, &app.params, strips, frame, area);
    }
}

/// The line that says which strips are `hidden` for want of rows, and what shows them:
/// `a` (the four fractions on one axis, three rows fewer) when `one_axis_fits`, else a
/// taller screen.
fn hidden_line(hidden: &[&str], one_axis_fits: bool) -> String {
    let how = if one_axis_fits {
        "a shows all"
    } else {
        "a taller screen shows all"
    };
    format!("{} hidden · {how}", hidden.join(", "))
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
    let [label, tick_col, plot] = Layout::horizontal([
        Constraint::Length(LABEL_W),
        Constraint::Length(plot_left(row.width) - LABEL_W),
        Constraint::Min(0),
    ])
    .areas(row);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in strips {
        for &(_, v) in s.live.iter().chain(s.ghost) {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    // Fractions, from 0.
    if lo <= hi {
        (lo, hi) = strip_range(strips[0].series, None, (lo, hi));
    }
    let mut text = Vec::new();
    for (k, s) in strips.iter().enumerate() {
        let field = s.series.field();
        let value = s
            .value
            .map_or("–".into(), |v| units::show(field, params, v));
        // The paper's line styles, so the fractions differ without their colours too.
        let mark = LineStyle::FRACTIONS[k].sample();
        text.push(Line::from(vec![
            Span::styled(format!("{mark} "), c.fg(SERIES_RGB[k])),
            Span::styled(
                format!("{:<6}", s.series.name(s.ascii)),
                c.fg(SERIES_RGB[k]).add_modifier(Modifier::BOLD),
            ),
            Span::raw(fit(&value, 9)),
        ]));
    }
    if lo <= hi && tick_col.width == 0 {
        let show = |v| units::show(strips[0].series.field(), params, v);
        text.extend(range_lines(c, show, lo, hi));
    }
    if lo <= hi && tick_col.width > 0 {
        draw_ticks(
            c,
            params,
            strips[0].series.field(),
            (lo, hi),
            false,
            frame,
            tick_col,
        );
    }
    if baseline {
        text.push(Line::styled("dim: baseline", c.dim()));
    }
    if strips.iter().any(|s| !s.other.is_empty()) {
        text.push(Line::styled("run B: a, a strip each", c.dim()));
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
    let y_bounds = [lo - pad, hi + pad];
    let pieces: Vec<Vec<Points>> = strips
        .iter()
        .enumerate()
        .map(|(k, s)| styled(s.live, LineStyle::FRACTIONS[k], s.x_bounds, y_bounds, plot))
        .collect();
    for (k, p) in pieces.iter().enumerate() {
        sets.extend(line_sets(p, c.fg(SERIES_RGB[k]), c.curve_marker()));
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
    if inner.height == 0 || inner.width <= LABEL_W || strips.len() != Series::ALL.len() {
        return;
    }
    let rows = Layout::vertical([
        Constraint::Fill(4),
        Constraint::Fill(1),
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

/// Width of the y-tick column between the label column and the plot, when there is room.
const TICKS_W: u16 = 8;

/// The narrowest plot beside which the y ticks are drawn.
const TICKS_MIN_PLOT: u16 = 30;

/// The label column of a strip: its name and value, the compared run's and the
/// baseline's values, the level (a threshold), without a tick column the range, and the
/// compared run's own range where it has no ticks of its own (`other_ticks`).
fn label_lines(
    c: Palette,
    params: &Params,
    strip: &Strip<'_>,
    style: Style,
    (range, ticks): (Option<(f64, f64)>, bool),
    other_ticks: Option<(f64, f64)>,
) -> Vec<Line<'static>> {
    let field = strip.series.field();
    let show = |v: f64| units::show(field, params, v);
    let (name, room) = name_cell(strip.series.name(strip.ascii));
    let mut text = vec![Line::from(vec![
        Span::styled(name, style.add_modifier(Modifier::BOLD)),
        // 10 of the 11 columns: a space before the plot ("c 100.0 % sat" ran into it).
        Span::raw(fit(&strip.value.map_or("–".into(), show), room)),
    ])];
    if !strip.other.is_empty() {
        text.push(Line::from(vec![
            Span::styled(format!("{} B ", LineStyle::Dashed.sample()), style),
            Span::raw(fit(&strip.other_value.map_or("–".into(), show), 11)),
        ]));
    }
    if !strip.ghost.is_empty() {
        text.push(Line::styled(
            fit(
                &format!("base {}", strip.ghost_value.map_or("–".into(), show)),
                16,
            ),
            c.dim(),
        ));
    }
    if let Some(level) = strip.level {
        let name = if strip.series == Series::R {
            "switch"
        } else {
            "c_thr"
        };
        text.push(Line::styled(
            fit(&format!("{name} {}", show(level)), 16),
            c.dim(),
        ));
    }
    if let (Some((lo, hi)), false) = (range, ticks) {
        text.extend(range_lines(c, show, lo, hi));
    }
    if let Some((lo, hi)) = other_ticks {
        text.push(Line::styled(
            fit(&format!("B max {}", show(hi)), 16),
            c.dim(),
        ));
        text.push(Line::styled(
            fit(&format!("B min {}", show(lo)), 16),
            c.dim(),
        ));
    }
    text
}

/// The y ticks of the range (`lo`, `hi`) of `field` in `col`: the top row and the bottom
/// one (none in a strip of one row), against the plot on their right (`┤`), or with
/// `right` on their left (`├`: the compared run's own ticks on an independent scale).
fn draw_ticks(
    c: Palette,
    params: &Params,
    field: Field,
    (lo, hi): (f64, f64),
    right: bool,
    frame: &mut Frame,
    col: Rect,
) {
    if col.height < 2 {
        return;
    }
    let (f, _) = units::scale(field, params);
    let w = usize::from(col.width);
    let short = |v: f64| tick_label(v * f, w);
    let (top, bottom) = if right {
        (format!("├{}", short(hi)), format!("├{}", short(lo)))
    } else {
        y_ticks(short, lo, hi, col.height)
    };
    let cut = |t: &str| {
        if right { fit(t, w) } else { fit_left(t, w) }
    };
    let mut lines = vec![Line::styled(cut(&top), c.dim())];
    for _ in 2..col.height {
        lines.push(Line::from(""));
    }
    lines.push(Line::styled(cut(&bottom), c.dim()));
    frame.render_widget(Paragraph::new(lines), col);
}

fn render_strip(c: Palette, params: &Params, strip: &Strip<'_>, frame: &mut Frame, row: Rect) {
    let [label, tick_col, plot] = Layout::horizontal([
        Constraint::Length(LABEL_W),
        Constraint::Length(plot_left(row.width) - LABEL_W),
        Constraint::Min(0),
    ])
    .areas(row);
    let ticks = tick_col.width > 0 && row.height >= 2;
    let field = strip.series.field();
    // Noise below the floor is drawn (and said) as 0.
    let floor = |pts: &[(f64, f64)]| -> Points {
        pts.iter()
            .map(|&(x, v)| (x, units::floored(field, params, v)))
            .collect()
    };
    let (live, ghost, other) = (floor(strip.live), floor(strip.ghost), floor(strip.other));
    let range_of = |pts: &[&Points]| {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &(_, v) in pts.iter().flat_map(|p| p.iter()) {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        (lo <= hi).then(|| strip_range(strip.series, strip.level, (lo, hi)))
    };
    // Independent scales: the compared run is drawn over this run's range from its own,
    // with its own ticks (on the plot's right, or in the label column).
    let (range, other, theirs) = if strip.independent && !other.is_empty() {
        let own = range_of(&[&live, &ghost]);
        let theirs = range_of(&[&other]);
        let mapped = match (own, theirs) {
            (Some((lo, hi)), Some((olo, ohi))) => other
                .iter()
                .map(|&(x, v)| {
                    let f = if ohi > olo {
                        (v - olo) / (ohi - olo)
                    } else {
                        0.5
                    };
                    (x, lo + f * (hi - lo))
                })
                .collect(),
            _ => other,
        };
        (own.or(theirs), mapped, own.and(theirs))
    } else {
        (range_of(&[&live, &ghost, &other]), other, None)
    };
    // Room for the compared run's ticks on the right of the plot.
    let right_ticks = theirs.is_some() && ticks && plot.width >= TICKS_W + TICKS_MIN_PLOT;
    let [plot, right_col] = if right_ticks {
        Layout::horizontal([Constraint::Min(0), Constraint::Length(TICKS_W)]).areas(plot)
    } else {
        [plot, Rect::default()]
    };
    let k = Series::ALL
        .iter()
        .position(|s| *s == strip.series)
        .unwrap_or(0);
    let style = c.fg(SERIES_RGB[k]);
    let in_label = theirs.filter(|_| !right_ticks);
    let text = label_lines(c, params, strip, style, (range, ticks), in_label);
    frame.render_widget(Paragraph::new(text), label);
    let Some((lo, hi)) = range else {
        return;
    };
    if ticks {
        draw_ticks(c, params, field, (lo, hi), false, frame, tick_col);
    }
    if let (Some(t), true) = (theirs, right_ticks) {
        draw_ticks(c, params, field, t, true, frame, right_col);
    }
    let pad = margin(lo, hi);
    let y_bounds = [lo - pad, hi + pad];
    let mut sets = Vec::new();
    // The level (c_thr, the switch's threshold), inside the range ([`strip_range`]).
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
    let dashes = styled(&other, LineStyle::Dashed, strip.x_bounds, y_bounds, plot);
    if !other.is_empty() {
        sets.extend(line_sets(&dashes, style, c.curve_marker()));
    }
    sets.push(
        Dataset::default()
            .marker(c.curve_marker())
            .graph_type(GraphType::Line)
            .style(style)
            .data(&live),
    );
    let cursor = cursor_line(strip.marker, lo, hi, pad);
    draw_chart(c, sets, &cursor, strip.x_bounds, (lo, hi, pad), frame, plot);
}

/// A tick label of `v` for a column `w` wide: three digits, or fewer where they do not fit
/// beside the `┤` (6.1e-10, not .14e-10).
fn tick_label(v: f64, w: usize) -> String {
    [units::sig3(v), format!("{v:.1e}"), format!("{v:.0e}")]
        .into_iter()
        .find(|t| t.chars().count() < w)
        .unwrap_or_else(|| units::sig3(v))
}

/// `s` cut to `n` characters keeping its end (a right-aligned tick label).
fn fit_left(s: &str, n: usize) -> String {
    let count = s.chars().count();
    if count <= n {
        s.to_string()
    } else {
        s.chars().skip(count - n).collect()
    }
}

/// The level a strip marks: c_thr on the c strip, the switch's threshold r̄ on the r/r̄ one.
pub(super) fn level(app: &App, series: Series) -> Option<f64> {
    match series {
        Series::C => Some(app.params.oxygen.c_thr),
        Series::R => Some(app.params.isotropy_threshold_strain()),
        _ => None,
    }
}

/// The probe panel.
pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.screen.colors;
    let title = match (app.display.probe_row, &app.latest) {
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
        app.display
            .baseline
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
    let at_t = app.display.cursor;
    let data: Vec<(Points, Points, Points)> = Series::ALL
        .iter()
        .map(|&s| match app.display.probe_row {
            None => (
                app.history.curves.points(s),
                app.display
                    .baseline
                    .as_ref()
                    .map(|b| b.curves.points(s))
                    .unwrap_or_default(),
                app.compare
                    .as_ref()
                    .map(|o| o.history.curves.points(s))
                    .unwrap_or_default(),
            ),
            Some(j) => (
                at_node(&app.history.rows, s, j),
                app.display
                    .baseline
                    .as_ref()
                    .map(|b| at_node(&b.rows, s, j))
                    .unwrap_or_default(),
                app.compare
                    .as_ref()
                    .map(|o| at_node(&o.history.rows, s, j))
                    .unwrap_or_default(),
            ),
        })
        .collect();
    let value_of = |pts: &Points| -> Option<f64> {
        let t = at_t.unwrap_or(f64::INFINITY);
        let n = pts.partition_point(|p| p.0 <= t + 1e-9);
        pts.get(n.checked_sub(1)?).map(|p| p.1)
    };
    let strips: Vec<Strip<'_>> = Series::ALL
        .iter()
        .zip(&data)
        .map(|(&series, (live, ghost, other))| Strip {
            series,
            value: app.probe_value(series),
            live,
            ghost,
            ghost_value: value_of(ghost),
            other,
            other_value: value_of(other),
            x_bounds: [0.0, end],
            marker: app.display.cursor,
            level: level(app, series),
            independent: app.display.independent_scales,
            ascii: app.ascii,
        })
        .collect();
    // The share band and the time axis under the strips, the same ticks as the heatmap's,
    // and under them the protocol's changes, when the run has any.
    let legend = super::changes_legend(&app.history.changes);
    let [strips_area, band, axis, changes] = Layout::vertical([
        Constraint::Min(0),
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Length(u16::from(legend.is_some())),
    ])
    .areas(inner);
    draw_strips(app, &strips, frame, strips_area);
    share_band(app, end, frame, band);
    let left = plot_left(axis.width);
    if axis.width > left {
        let text = format!(
            "{:<w$}{}",
            "t, days",
            super::time_axis(end, axis.width - left),
            w = usize::from(left)
        );
        frame.render_widget(Paragraph::new(text).style(c.dim()), axis);
        super::mark_changes(
            &app.history.changes,
            c,
            frame.buffer_mut(),
            (axis.x + left, axis.y, axis.width - left),
            end,
        );
    }
    if let Some(text) = legend {
        frame.render_widget(
            Paragraph::new(fit(&text, usize::from(changes.width))).style(c.key()),
            changes,
        );
    }
}

/// The probe's anisotropic time share over time, one cell per column: the label column
/// with the share the strips' values are read at ([`App::probe_share`]), then each
/// column's time-weighted share ([`history::mean_share`]) in the ξ heatmap's colours (its
/// glyphs without colours); the cursor's column is marked.
fn share_band(app: &App, end: f64, frame: &mut Frame, area: Rect) {
    let c = app.screen.colors;
    let left = plot_left(area.width);
    if area.width <= left || area.height == 0 {
        return;
    }
    let [label, _, band] = Layout::horizontal([
        Constraint::Length(LABEL_W),
        Constraint::Length(left - LABEL_W),
        Constraint::Min(0),
    ])
    .areas(area);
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
    let (times, shares): (Vec<f64>, Vec<f64>) = match app.display.probe_row {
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
        .display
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
            cell.set_symbol(" ").set_bg(Ramp::Share.color(c.mode, t));
        } else {
            cell.set_symbol(Ramp::Share.glyph(t));
        }
        if cursor_col == Some(col) {
            cell.set_symbol("│").set_style(c.cursor());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tick_too_wide_for_its_column_has_fewer_digits() {
        assert_eq!(tick_label(6.14e-10, TICKS_W.into()), "6.1e-10");
        assert_eq!(tick_label(0.151, TICKS_W.into()), "0.151");
        assert_eq!(tick_label(6.14e-10, 6), "6e-10");
    }

    #[test]
    fn fraction_strips_start_at_0_and_every_strip_takes_in_its_threshold() {
        // 0.035 % to 55.7 % and 4e-10 to 8e-3: both from 0.
        // Up to the step above: 55.7 % to 1, 0.8 % (a step) to itself.
        assert_eq!(strip_range(Series::PhiN, None, (3.5e-4, 0.557)), (0.0, 1.0));
        assert_eq!(strip_range(Series::PhiV, None, (4e-10, 8e-3)), (0.0, 1e-2));
        assert_eq!(strip_range(Series::PhiQ, None, (4e-10, 5e-3)), (0.0, 5e-3));
        // r/r̄ early in a run, below its threshold (r in the model's units): up to it.
        assert_eq!(strip_range(Series::R, Some(1e-4), (0.0, 2e-5)), (0.0, 1e-4));
        assert_eq!(
            strip_range(Series::R, Some(1e-4), (0.0, 1.3e-4)),
            (0.0, 2e-4)
        );
        // c above c_thr: down to it; p as it is.
        assert_eq!(
            strip_range(Series::C, Some(1.6e-6), (5e-6, 6.4e-6)),
            (1.6e-6, 6.4e-6)
        );
        assert_eq!(strip_range(Series::P, None, (-2.0, -1.0)), (-2.0, -1.0));
    }
}
