//! Heatmap of one field over (x, t): time grows to the right over [0, T_end], x = 0 (the
//! scaffold wall) at the bottom, x = L (the fluid interface) at the top. With colours each
//! cell holds two pixels (`▀`, upper in the foreground, lower in the background); without
//! colours one pixel per cell drawn with the ramp ` ░▒▓█`. ξ is drawn as what it is
//! remembered as, the anisotropic time share 1 − ξ of each column's interval, from the
//! isotropic colour through a light middle to the anisotropic one (without colours
//! `░▒▓█`, the densest anisotropic). The colours' ranges are [`super::super::scale`]'s.

use super::super::app::{App, Compared};
use super::super::history::{self, History};
use super::super::scale::{Basis, ColourScale, Mapping, Source};
use super::super::theme::{Palette, Ramp};
use crate::model::params::Kinematics;
use crate::model::params::Params;
use crate::model::units;
use crate::model::units::num;
use crate::sim::Field;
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
pub(crate) fn map_area(area: Rect) -> Option<Rect> {
    parts(area).map(|(_, map, _, _)| map)
}

/// A run the heatmap draws: the main one, or the compared one.
pub(crate) struct Run<'a> {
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
    /// The key that shows the other run's heatmap instead, on the frame's bottom edge, when
    /// only one of two has room.
    pub swap: Option<&'static str>,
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
            shared_with: app.shared_range(false),
            swap: None,
        }
    }

    /// The compared run ("B").
    pub fn compared(app: &'a App, other: &'a Compared) -> Self {
        Self {
            history: &other.history,
            params: &other.params,
            label: Some(format!("B: {}", other.label())),
            known: None,
            shared_with: app.shared_range(true),
            swap: None,
        }
    }
}

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    render_run(app, &Run::main(app), frame, area);
}

/// The heatmap of `run`.
pub(crate) fn render_run(app: &App, run: &Run<'_>, frame: &mut Frame, area: Rect) {
    let c = app.screen.colors;
    let (_, unit) = units::scale(app.field, run.params);
    // The share is named for what it draws, 1 − ξ (its unit is said in the legend); where
    // that and the run's label do not fit, by its symbol; the key hint where it fits.
    let title_of = |name: &str| {
        format!(
            " {}{}{}",
            if app.field == Field::Xi {
                name.to_string()
            } else {
                format!("{name}(x, t)")
            },
            if unit.is_empty() || app.field == Field::Xi {
                String::new()
            } else {
                format!(" [{unit}]")
            },
            run.label
                .as_ref()
                .map_or(String::new(), |l| format!(" · {l}"))
        )
    };
    let room = usize::from(area.width).saturating_sub(3);
    let full = title_of(app.field.name(app.ascii));
    let title = if full.chars().count() <= room || app.ascii {
        full
    } else {
        title_of(app.field.label())
    };
    let hint = " · h: next field";
    let title = if app.figure || title.chars().count() + hint.chars().count() > room {
        format!("{title} ")
    } else {
        format!("{title}{hint} ")
    };
    let mut block = super::panel(c, title);
    if let Some(swap) = run.swap {
        block = block.title_bottom(Line::styled(swap, c.key()).right_aligned());
    }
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
    let scale = ColourScale::new(&Source {
        field: app.field,
        params: run.params,
        so_far: run.history.range(app.field),
        known: run.known,
        shared_with: run.shared_with,
        log_scale: app.display.log_scale,
        locked: app.locked_range(app.field),
    });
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
    if let Some(t) = app.display.cursor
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
        for &b in &app.display.bookmarks {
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

/// Paints the (x, t) map of `field` into `area` of `buf`, coloured by `scale`: each column
/// shows the first row of its span (the state when its interval starts, so that a column
/// is sent to the terminal once), or for ξ the time-weighted mean share of the rows whose
/// intervals make it up ([`history::times_in`], [`history::mean_share`]).
pub(crate) fn draw_map(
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
            // Every column its first state, the newest one too: a column is drawn once, when
            // its interval starts, and not again while it fills or when it is over.
            let first = times.partition_point(|&t| t < t_lo - 1e-9);
            &history.rows[first.min(times.len() - 1)].fields[fi]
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
    let c = app.screen.colors;
    let field = app.field;
    let mut spans = vec![Span::raw(" ".repeat(usize::from(AXIS_W)))];
    if field == Field::Xi {
        spans.extend(share_legend(
            c,
            app.ascii,
            usize::from(width).saturating_sub(usize::from(AXIS_W)),
        ));
        return Line::from(spans);
    }
    let params = run.params;
    let show = |v: f64| units::show(field, params, v);
    let (lo_s, hi_s) = match scale.map {
        // The share has its own legend, above.
        Mapping::Share => return Line::from(spans),
        Mapping::Flat => {
            let text = if run.history.rows.is_empty() {
                "no data yet".to_string()
            } else {
                format!(
                    "0 everywhere (|{}| < {} is rounding)",
                    field.name(app.ascii),
                    show(scale.floor.max(f64::MIN_POSITIVE) * 1.0001)
                )
            };
            spans.push(Span::styled(text, c.dim()));
            return Line::from(spans);
        }
        Mapping::Linear { lo, hi }
        | Mapping::Log { lo, hi }
        | Mapping::Threshold { lo, hi, .. } => (show(lo), show(hi)),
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
    let basis = match scale.basis {
        Basis::SoFar => "so far",
        Basis::WholeRun => "whole run",
        Basis::Fixed => "fixed",
        Basis::Locked => "locked",
    };
    let how = match scale.map {
        Mapping::Log { .. } => format!(" log, {basis}"),
        Mapping::Diverging { .. } => format!(" 0 white, {basis}"),
        // The switch's threshold is the middle, where the hue changes.
        Mapping::Threshold { mid, .. } => format!(" log, switch at {}, {basis}", show(mid)),
        Mapping::Linear { .. } | Mapping::Share | Mapping::Flat => format!(" {basis}"),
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
            spans.push(Span::raw(scale.glyph(t)));
        }
    }
    spans.push(Span::raw(format!("▏ {hi_s}")));
    spans.push(Span::styled(
        format!("{how}{shared}"),
        Style::new().add_modifier(Modifier::DIM),
    ));
    Line::from(spans)
}

/// The wordings of the share's legend, longest first: what the colours are, how many
/// gradient cells, and what the ends mean.
const SHARE_WORDINGS: [(&str, usize, &str); 7] = [
    ("anisotropic share (1 − ξ) of each interval", 8, MEANING),
    ("anisotropic share (1 − ξ)", 6, MEANING),
    (
        "anisotropic share (1 − ξ) of each interval",
        6,
        SHORT_MEANING,
    ),
    ("anisotropic share (1 − ξ)", 6, SHORT_MEANING),
    ("anisotropic share (1 − ξ)", 6, ""),
    ("aniso share (1 − ξ)", 5, ""),
    ("aniso share", 4, ""),
];

/// What the share's ends mean, in full (MODEL.md: ξ = 0, anisotropic, turns quiescent
/// cells proliferating; ξ = 1, isotropic, synthesising).
const MEANING: &str =
    " · 0: isotropic (ξ=1), cells make matrix; 1: anisotropic (ξ=0), cells proliferate";

/// What the share's ends mean, short.
const SHORT_MEANING: &str = " · 0: cells make matrix, 1: cells proliferate";

/// The share's legend in the longest wording of [`SHARE_WORDINGS`] that fits in `room`
/// columns: `anisotropic share (1 − ξ) 0▕gradient▏1 · what the ends mean`. In ASCII the
/// share is `aniso share` and ξ `xi`.
fn share_legend(c: Palette, ascii: bool, room: usize) -> Vec<Span<'static>> {
    let wording = |(lead, n, words): (&str, usize, &str)| {
        if ascii {
            (
                "aniso share".to_string(),
                n,
                super::ascii_text(words).into_owned(),
            )
        } else {
            (lead.to_string(), n, words.to_string())
        }
    };
    let fits = |(lead, n, words): &(String, usize, String)| {
        lead.chars().count() + n + words.chars().count() + 5 <= room
    };
    let (lead, n, words) = SHARE_WORDINGS
        .iter()
        .copied()
        .map(wording)
        .find(fits)
        .unwrap_or_else(|| wording(SHARE_WORDINGS[SHARE_WORDINGS.len() - 1]));
    let mut spans = vec![Span::raw(format!("{lead} 0▕"))];
    for k in 0..n {
        let t = k as f32 / (n - 1) as f32;
        spans.push(if c.has_color() {
            Span::styled(
                " ",
                Style::new()
                    .bg(Ramp::Share.color(c.mode, t))
                    .fg(Color::Reset),
            )
        } else {
            Span::raw(Ramp::Share.glyph(t))
        });
    }
    spans.push(Span::raw("▏1"));
    if !words.is_empty() {
        spans.push(Span::styled(words, c.dim()));
    }
    spans
}
