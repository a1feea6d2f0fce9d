//! Heatmap of one field over (x, t): time grows to the right over [0, T_end], x = 0 (the
//! scaffold wall) at the bottom, x = L (the fluid interface) at the top. With colours each
//! cell holds two pixels (`▀`, upper in the foreground, lower in the background); without
//! colours one pixel per cell drawn with the ramp ` ░▒▓█`. ξ is drawn as the anisotropic
//! time share of each column's interval, from the isotropic colour through a light middle
//! to the anisotropic one (without colours `█▓▒░`).

use super::super::app::{App, Compared};
use super::super::history::{self, Field, History};
use super::super::theme::{
    ColorMode, Palette, diverging, ramp, share_glyph, share_rgb, viridis, viridis_256,
};
use super::units;
use crate::explorer::numbers::num;
use crate::model::params::Kinematics;
use crate::model::params::Params;
use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

/// Width of the x-axis labels on the left.
const AXIS_W: u16 = 6;

/// The heatmap panel's parts in `area`: the x labels, the map, the time axis, the legend.
fn parts(area: Rect) -> Option<(Rect, Rect, Rect, Rect)> {
    let inner = ratatui::widgets::Block::bordered().inner(area);
    if inner.height < 4 || inner.width < AXIS_W + 8 {
        return None;
    }
    let [plot, axis, legend] = Layout::vertical([
        Constraint::Min(1),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(inner);
    let [labels, map] =
        Layout::horizontal([Constraint::Length(AXIS_W), Constraint::Min(0)]).areas(plot);
    Some((labels, map, axis, legend))
}

/// The map's cells in the heatmap panel `area`.
pub fn map_area(area: Rect) -> Option<Rect> {
    parts(area).map(|(_, map, _, _)| map)
}

/// A run the heatmap draws: the main one, or the compared one.
pub struct Run<'a> {
    /// What is remembered of it.
    pub history: &'a History,
    /// Its parameters.
    pub params: &'a Params,
    /// "A: name" / "B: name" when two runs are drawn.
    pub label: Option<String>,
    /// The range of the field over a finished run of the same parameters, if known.
    pub known: Option<(f32, f32)>,
    /// The other run's range of the field, for a shared scale.
    pub shared_with: Option<(f32, f32)>,
}

impl<'a> Run<'a> {
    /// The app's own run (labelled "A" when there is a compared one).
    pub fn main(app: &'a App) -> Self {
        Self {
            history: &app.history,
            params: &app.params,
            label: app.compare.as_ref().map(|_| {
                let mut name = app.preset.name.clone();
                if app.is_what_if() {
                    name.push_str(" (what-if)");
                }
                format!("A: {name}")
            }),
            known: app.known_range(app.field),
            shared_with: app
                .compare
                .as_ref()
                .filter(|_| !app.independent_scales)
                .and_then(|o| o.history.range(app.field)),
        }
    }

    /// The compared run ("B").
    pub fn compared(app: &'a App, other: &'a Compared) -> Self {
        Self {
            history: &other.history,
            params: &other.params,
            label: Some(format!("B: {}", other.label())),
            known: None,
            shared_with: Some(app.history.range(app.field))
                .flatten()
                .filter(|_| !app.independent_scales),
        }
    }
}

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    render_run(app, &Run::main(app), frame, area);
}

/// The heatmap of `run`.
pub fn render_run(app: &App, run: &Run<'_>, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    let (_, unit) = units::scale(app.field, run.params);
    // ξ's share is said in the legend.
    // A figure has no key hints.
    let hint = if app.figure { "" } else { " · h: next field" };
    let title = format!(
        " {}(x, t){}{}{hint} ",
        app.field.label(),
        if unit.is_empty() || app.field == Field::Xi {
            String::new()
        } else {
            format!(" [{unit}]")
        },
        run.label
            .as_ref()
            .map_or(String::new(), |l| format!(" · {l}"))
    );
    let block = super::panel(c, title);
    frame.render_widget(block, area);
    let Some((labels, map, axis, legend)) = parts(area) else {
        return;
    };
    let length = run.params.domain.length_cm;
    // Finite strain (MODEL.md §9): the rows are material points X, not places x.
    let coord = if run.params.mechanics.kinematics == Kinematics::Finite {
        "X"
    } else {
        "x"
    };
    let mut ylabels = vec![Line::from(format!("{coord}={}", num(length)))];
    let mid = labels.height.saturating_sub(2) / 2;
    let named = labels.height >= 7;
    for r in 1..labels.height {
        ylabels.push(if r == mid.max(1) && labels.height >= 3 {
            Line::from(format!("{coord}, cm"))
        } else if r + 1 == labels.height {
            Line::from(format!("{coord}=0"))
        } else if named && r == 1 {
            Line::from("fluid")
        } else if named && r + 2 == labels.height {
            Line::from("wall")
        } else {
            Line::from("")
        });
    }
    frame.render_widget(Paragraph::new(ylabels).style(c.dim()), labels);
    let end = app.params.time.end_days;
    let axis_text = format!(
        "{:<w$}{}",
        "t, d",
        super::time_axis(end, axis.width.saturating_sub(AXIS_W)),
        w = usize::from(AXIS_W)
    );
    frame.render_widget(Paragraph::new(axis_text).style(c.dim()), axis);
    let scale = ColourScale::of_run(app, run);
    draw_map(
        run.history,
        app.field,
        &scale,
        end,
        c,
        frame.buffer_mut(),
        map,
    );
    let buf = frame.buffer_mut();
    // The time cursor: a mark on the time axis under its column.
    if let Some(t) = app.cursor
        && map.width > 0
    {
        let col = ((t / end.max(1e-12)) * f64::from(map.width)).floor();
        let col = (col.max(0.0) as u16).min(map.width - 1);
        // On a tick label, the label stays and is marked (reversed) instead of overwritten.
        if let Some(cell) = buf.cell_mut((map.x + col, axis.y)) {
            if cell.symbol() == " " {
                cell.set_symbol("▲").set_style(c.cursor());
            } else {
                cell.set_style(c.cursor().add_modifier(Modifier::REVERSED));
            }
        }
    }
    // Bookmarks (`m`): a mark on the time axis under their columns (a tick label there
    // stays, marked), the cursor's mark over them.
    if map.width > 0 {
        for &b in &app.bookmarks {
            let col = ((b / end.max(1e-12)) * f64::from(map.width)).floor();
            let col = (col.max(0.0) as u16).min(map.width - 1);
            if let Some(cell) = buf.cell_mut((map.x + col, axis.y))
                && cell.symbol() != "▲"
            {
                if cell.symbol() == " " {
                    cell.set_symbol("▴").set_style(c.key());
                } else {
                    cell.set_style(c.key().add_modifier(Modifier::REVERSED));
                }
            }
        }
    }
    // The protocol's changes: a mark on the time axis under their columns.
    super::mark_changes(
        &run.history.changes,
        c,
        buf,
        (map.x, axis.y, map.width),
        end,
    );
    // The probe's place: a mark beside the map (x = L/2 unless moved with ↑/↓).
    if map.height > 0 && labels.width > 0 {
        let frac = app.probe_fraction();
        let row = map.y + ((1.0 - frac) * f64::from(map.height - 1)).round() as u16;
        if let Some(cell) = buf.cell_mut((labels.x + labels.width - 1, row)) {
            cell.set_symbol("▸").set_style(c.cursor());
        }
    }
    frame.render_widget(
        Paragraph::new(legend_line(app, run, &scale, legend.width)),
        legend,
    );
}

/// How a field's values become colours: its range, and how it is mapped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColourScale {
    /// The field.
    pub field: Field,
    /// The mapping.
    pub map: Mapping,
    /// The range is the whole run's (a finished run of the same parameters), fixed from
    /// the start; otherwise it is the range so far and grows as the run goes.
    pub whole_run: bool,
    /// Values below this magnitude are 0 ([`units::noise_floor`]).
    pub floor: f64,
}

/// The mapping of a [`ColourScale`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mapping {
    /// ξ as the anisotropic time share in [0, 1]: isotropic colour at 0, anisotropic at
    /// 1, a light middle between ([`share_rgb`]).
    Share,
    /// Viridis from `lo` to `hi`.
    Linear { lo: f64, hi: f64 },
    /// Viridis on ln v from `lo` to `hi` (both > 0).
    Log { lo: f64, hi: f64 },
    /// Blue – white – red from −`m` to `m`, white at 0 (p of both signs).
    Diverging { m: f64 },
    /// Nothing recorded yet, or every value below the noise floor.
    Flat,
}

impl ColourScale {
    /// The scale of the app's heatmap field: the whole run's range when a finished run of
    /// the same parameters is known, else the range so far; log when asked for and the
    /// values are positive; diverging for a pressure of both signs.
    #[cfg(test)]
    pub fn of(app: &App) -> Self {
        Self::of_run(app, &Run::main(app))
    }

    /// The scale of `run`'s heatmap (both runs' range on a shared scale).
    pub fn of_run(app: &App, run: &Run<'_>) -> Self {
        let field = app.field;
        let floor = units::noise_floor(field, run.params);
        let (range, whole_run) = match run.known {
            Some(r) => (Some(r), true),
            None => (run.history.range(field), false),
        };
        let range = match (range, run.shared_with) {
            (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
            (a, _) => a,
        };
        let map = match (field, range) {
            (Field::Xi, _) => Mapping::Share,
            (_, None) => Mapping::Flat,
            (_, Some((lo, hi))) => {
                let (lo, hi) = (f64::from(lo), f64::from(hi));
                let (lo, hi) = (
                    if lo.abs() < floor { 0.0 } else { lo },
                    if hi.abs() < floor { 0.0 } else { hi },
                );
                if lo == 0.0 && hi == 0.0 {
                    Mapping::Flat
                } else if field == Field::P && lo < 0.0 && hi > 0.0 {
                    Mapping::Diverging {
                        m: lo.abs().max(hi),
                    }
                } else if app.log_scale && lo > 0.0 && hi > lo {
                    Mapping::Log { lo, hi }
                } else {
                    Mapping::Linear { lo, hi }
                }
            }
        };
        Self {
            field,
            map,
            whole_run,
            floor,
        }
    }

    /// `v` in [0, 1] along the colour map.
    pub fn norm(&self, v: f32) -> f32 {
        let v = f64::from(v);
        let v = if v.abs() < self.floor { 0.0 } else { v };
        let t = match self.map {
            Mapping::Share => v,
            Mapping::Flat => 0.5,
            Mapping::Linear { lo, hi } => {
                if hi > lo {
                    (v - lo) / (hi - lo)
                } else {
                    0.5
                }
            }
            Mapping::Log { lo, hi } => (v.max(lo).ln() - lo.ln()) / (hi.ln() - lo.ln()),
            Mapping::Diverging { m } => 0.5 + 0.5 * v / m,
        };
        t.clamp(0.0, 1.0) as f32
    }

    /// The colour at `t` in [0, 1].
    pub fn rgb(&self, t: f32) -> (u8, u8, u8) {
        match self.map {
            Mapping::Share => share_rgb(t),
            Mapping::Diverging { .. } => diverging(t),
            _ => viridis(t),
        }
    }

    /// The terminal colour at `t` in `mode`: viridis in 256 colours from its own
    /// monotone table ([`viridis_256`]), everything else by the nearest colour.
    pub fn color(&self, palette: Palette, t: f32) -> Color {
        match (palette.mode, self.map) {
            (ColorMode::Ansi256, Mapping::Linear { .. } | Mapping::Log { .. } | Mapping::Flat) => {
                Color::Indexed(viridis_256(t))
            }
            _ => palette.rgb(self.rgb(t)),
        }
    }

    /// The colourless glyph at `t`.
    pub fn glyph(&self, t: f32) -> &'static str {
        match self.map {
            Mapping::Share => share_glyph(t),
            _ => ramp(t),
        }
    }
}

/// Paints the (x, t) map of `field` into `area` of `buf`, coloured by `scale`: each column
/// shows the newest row of its span, or for ξ the time-weighted mean share of the rows
/// whose intervals make it up ([`history::times_in`], [`history::mean_share`]).
pub fn draw_map(
    history: &History,
    field: Field,
    scale: &ColourScale,
    end_days: f64,
    colors: Palette,
    buf: &mut Buffer,
    area: Rect,
) {
    let Some(last) = history.rows.last() else {
        return;
    };
    if area.width == 0 || area.height == 0 {
        return;
    }
    let fi = field.index();
    let per_cell: u16 = if colors.has_color() { 2 } else { 1 };
    let pixels = usize::from(area.height * per_cell);
    let width = f64::from(area.width);
    let end = end_days.max(1e-12);
    let times: Vec<f64> = history.rows.iter().map(|r| r.t_days).collect();
    let mut shares: Vec<f32> = Vec::new();
    for col in 0..area.width {
        let t_lo = f64::from(col) * end / width;
        let t_hi = f64::from(col + 1) * end / width;
        if t_lo > last.t_days + 1e-9 {
            break;
        }
        let values = if field == Field::Xi {
            let span = history::times_in(&times, t_lo, t_hi);
            let rows = &history.rows;
            let n = rows[span.start].fields[fi].len();
            shares.clear();
            shares.extend((0..n).map(|i| {
                let at = |j: usize| rows[j].fields[fi].get(i).map_or(0.0, |&v| f64::from(v));
                history::mean_share(&times, span.clone(), at).unwrap_or(0.0) as f32
            }));
            &shares
        } else {
            let n_le = times.partition_point(|&t| t <= t_hi + 1e-9);
            &history.rows[n_le.saturating_sub(1)].fields[fi]
        };
        let nodes = values.len();
        if nodes == 0 {
            continue;
        }
        let sample = |j: usize| -> f32 {
            let frac = (j as f64 + 0.5) / pixels as f64;
            let i = ((frac * (nodes - 1) as f64).round() as usize).min(nodes - 1);
            scale.norm(values[i])
        };
        for r in 0..area.height {
            // Pixel indices counted from the bottom (x = 0).
            let from_bottom = usize::from(area.height - 1 - r) * usize::from(per_cell);
            let Some(cell) = buf.cell_mut((area.x + col, area.y + r)) else {
                continue;
            };
            if colors.has_color() {
                let upper = scale.color(colors, sample(from_bottom + 1));
                let lower = scale.color(colors, sample(from_bottom));
                cell.set_symbol("▀").set_fg(upper).set_bg(lower);
            } else {
                cell.set_symbol(scale.glyph(sample(from_bottom)));
            }
        }
    }
}

/// The colour legend with the field's range.
fn legend_line(app: &App, run: &Run<'_>, scale: &ColourScale, width: u16) -> Line<'static> {
    let c = app.colors;
    let field = app.field;
    let mut spans = vec![Span::raw(" ".repeat(usize::from(AXIS_W)))];
    if field == Field::Xi {
        spans.extend(share_legend(
            c,
            usize::from(width).saturating_sub(usize::from(AXIS_W)),
        ));
        return Line::from(spans);
    }
    let params = run.params;
    let show = |v: f64| units::show(field, params, v);
    let (lo_s, hi_s) = match scale.map {
        // ξ has its own legend, above.
        Mapping::Share => return Line::from(spans),
        Mapping::Flat => {
            let text = if run.history.rows.is_empty() {
                "no data yet".to_string()
            } else {
                format!(
                    "0 everywhere (|{}| < {} is rounding)",
                    field.label(),
                    show(scale.floor.max(f64::MIN_POSITIVE) * 1.0001)
                )
            };
            spans.push(Span::styled(text, c.dim()));
            return Line::from(spans);
        }
        Mapping::Linear { lo, hi } | Mapping::Log { lo, hi } => (show(lo), show(hi)),
        Mapping::Diverging { m } => (show(-m), show(m)),
    };
    let mut shared = if run.shared_with.is_some() {
        ", both runs".to_string()
    } else {
        String::new()
    };
    // O₂: the threshold c_thr below which cells are lost, named where it fits.
    if field == Field::C {
        let thr = format!(" · c_thr {}", show(params.oxygen.c_thr));
        let base = usize::from(AXIS_W) + lo_s.chars().count() + hi_s.chars().count() + 4 + 5;
        if base + 16 + shared.chars().count() + thr.chars().count() <= usize::from(width) {
            shared.push_str(&thr);
        }
    }
    // A log bar's middle is the geometric mean, not the mean: say its value, where it fits
    // beside a bar of 5 cells.
    if let Mapping::Log { lo, hi } = scale.map {
        let mid = format!(", mid {}", show((lo * hi).sqrt()));
        let base = usize::from(AXIS_W) + lo_s.chars().count() + hi_s.chars().count() + 4 + 5;
        let words = 16 + shared.chars().count() + mid.chars().count();
        if base + words <= usize::from(width) {
            shared.push_str(&mid);
        }
    }
    let how = match (scale.map, scale.whole_run) {
        (Mapping::Log { .. }, true) => " log, whole run",
        (Mapping::Log { .. }, false) => " log, so far",
        (Mapping::Diverging { .. }, true) => " 0 white, whole run",
        (Mapping::Diverging { .. }, false) => " 0 white, so far",
        (_, true) => " whole run",
        (_, false) => " so far",
    };
    let fixed = usize::from(AXIS_W)
        + lo_s.chars().count()
        + hi_s.chars().count()
        + how.chars().count()
        + shared.chars().count()
        + 4;
    let n = usize::from(width).saturating_sub(fixed).clamp(5, 24);
    spans.push(Span::raw(format!("{lo_s} ▕")));
    for k in 0..n {
        let t = k as f32 / (n - 1) as f32;
        if c.has_color() {
            spans.push(Span::styled(
                " ",
                Style::new().bg(scale.color(c, t)).fg(Color::Reset),
            ));
        } else {
            spans.push(Span::raw(ramp(t)));
        }
    }
    spans.push(Span::raw(format!("▏ {hi_s}")));
    spans.push(Span::styled(
        format!("{how}{shared}"),
        Style::new().add_modifier(Modifier::DIM),
    ));
    Line::from(spans)
}

/// The wordings of the ξ legend, longest first: what the colours are, how many gradient
/// cells, and what ξ means.
const SHARE_WORDINGS: [(&str, usize, &str); 8] = [
    ("share of the interval anisotropic", 8, MEANING),
    ("share anisotropic", 6, MEANING),
    (
        "share of the interval anisotropic",
        6,
        " · ξ=0: cells proliferate, ξ=1: make matrix",
    ),
    (
        "share anisotropic",
        6,
        " · ξ=0: cells proliferate, ξ=1: make matrix",
    ),
    ("share of the interval anisotropic", 6, ""),
    ("share anisotropic", 6, ""),
    ("aniso share", 5, ""),
    ("aniso", 4, ""),
];

/// What ξ means, in full (MODEL.md: H_r = 1 turns quiescent cells proliferating, H_r = 0
/// synthesising).
const MEANING: &str = " · ξ=0 anisotropic: cells proliferate; ξ=1 isotropic: cells make matrix";

/// The ξ legend in the longest wording of [`SHARE_WORDINGS`] that fits in `room` columns:
/// `share of the interval anisotropic 0▕gradient▏1 · what ξ means`.
fn share_legend(c: Palette, room: usize) -> Vec<Span<'static>> {
    let fits = |(lead, n, words): &(&str, usize, &str)| {
        lead.chars().count() + n + words.chars().count() + 5 <= room
    };
    let (lead, n, words) = SHARE_WORDINGS
        .iter()
        .copied()
        .find(|w| fits(w))
        .unwrap_or(SHARE_WORDINGS[SHARE_WORDINGS.len() - 1]);
    let mut spans = vec![Span::raw(format!("{lead} 0▕"))];
    for k in 0..n {
        let t = k as f32 / (n - 1) as f32;
        spans.push(if c.has_color() {
            Span::styled(" ", Style::new().bg(c.rgb(share_rgb(t))).fg(Color::Reset))
        } else {
            Span::raw(share_glyph(t))
        });
    }
    spans.push(Span::raw("▏1"));
    if !words.is_empty() {
        spans.push(Span::styled(words, c.dim()));
    }
    spans
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::explorer::Options;
    use crate::presets;

    fn app(field: Field, range: (f32, f32)) -> App {
        let mut a = App::new(
            presets::builtin("static-ic1-kg2-csat").unwrap(),
            Options::default(),
        );
        a.field = field;
        a.history.ranges[field.index()] = range;
        a
    }

    #[test]
    fn pressure_of_both_signs_is_diverging_with_zero_in_the_middle() {
        let s = ColourScale::of(&app(Field::P, (-2.0, 1.0)));
        assert_eq!(s.map, Mapping::Diverging { m: 2.0 });
        assert_eq!(s.norm(0.0), 0.5);
        assert_eq!(s.norm(-2.0), 0.0);
        assert_eq!(s.norm(1.0), 0.75);
        assert_eq!(s.rgb(0.5), (221, 221, 221));
        assert_eq!(s.rgb(0.0), (59, 76, 192));
        // One sign only: viridis over the range.
        let s = ColourScale::of(&app(Field::P, (0.5, 3.0)));
        assert_eq!(s.map, Mapping::Linear { lo: 0.5, hi: 3.0 });
    }

    #[test]
    fn rounding_level_pressure_is_zero_everywhere() {
        // A static culture's p: ±1e-7 dyne/cm², under the floor tol × H_A ≈ 9e-5.
        let s = ColourScale::of(&app(Field::P, (-1.2e-7, 4e-9)));
        assert_eq!(s.map, Mapping::Flat);
        assert_eq!(s.norm(1e-7), 0.5);
        // Just above the floor it is a pressure.
        let s = ColourScale::of(&app(Field::P, (-1e-3, 2e-3)));
        assert!(matches!(s.map, Mapping::Diverging { .. }));
    }

    #[test]
    fn log_scale_spreads_decades_and_needs_positive_values() {
        let mut a = app(Field::C, (1e-8, 1e-5));
        a.log_scale = true;
        let s = ColourScale::of(&a);
        assert!(matches!(s.map, Mapping::Log { .. }));
        assert!(s.norm(1e-8).abs() < 1e-6);
        assert!((s.norm(1e-5) - 1.0).abs() < 1e-6);
        // A decade per third of the map.
        assert!((s.norm(1e-7) - 1.0 / 3.0).abs() < 1e-3, "{}", s.norm(1e-7));
        // With a zero in the range it stays linear.
        let mut a = app(Field::PhiN, (0.0, 0.3));
        a.log_scale = true;
        assert!(matches!(ColourScale::of(&a).map, Mapping::Linear { .. }));
    }

    #[test]
    fn a_finished_run_fixes_the_range_of_its_reruns() {
        let mut a = app(Field::C, (1.0e-6, 2.0e-6));
        assert!(!ColourScale::of(&a).whole_run);
        let mut whole = a.history.ranges;
        whole[Field::C.index()] = (5e-7, 6.4e-6);
        a.known_ranges.push((a.params.clone(), whole));
        let s = ColourScale::of(&a);
        assert!(s.whole_run);
        assert_eq!(
            s.map,
            Mapping::Linear {
                lo: f64::from(5e-7_f32),
                hi: f64::from(6.4e-6_f32)
            }
        );
        // Other parameters: the range so far again.
        a.params.cells.k_g *= 2.0;
        assert!(!ColourScale::of(&a).whole_run);
    }
}
