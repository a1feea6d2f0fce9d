//! Heatmap of one field over (x, t): time grows to the right over [0, T_end], x = 0 (the
//! scaffold wall) at the bottom, x = L (the fluid interface) at the top. With colours each
//! cell holds two pixels (`▀`, upper in the foreground, lower in the background); without
//! colours one pixel per cell drawn with the ramp ` ░▒▓█`.

use super::super::app::App;
use super::super::history::{Field, History};
use super::super::theme::{ANISOTROPIC_RGB, ColorMode, ISOTROPIC_RGB, ramp, viridis};
use super::num;
use crate::model::params::Kinematics;
use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

/// Width of the x-axis labels on the left.
const AXIS_W: u16 = 6;

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    let title = format!(
        " {}(x, t){} · h: next field ",
        app.field.label(),
        if app.field.unit().is_empty() {
            String::new()
        } else {
            format!(" [{}]", app.field.unit())
        }
    );
    let block = super::panel(c, title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    if inner.height < 4 || inner.width < AXIS_W + 8 {
        return;
    }
    let [plot, axis, legend] = Layout::vertical([
        Constraint::Min(1),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(inner);
    let [labels, map] =
        Layout::horizontal([Constraint::Length(AXIS_W), Constraint::Min(0)]).areas(plot);
    let length = app.params.domain.length_cm;
    // Finite strain (MODEL.md §9): the rows are material points X, not places x.
    let coord = if app.params.mechanics.kinematics == Kinematics::Finite {
        "X"
    } else {
        "x"
    };
    let mut ylabels = vec![Line::from(format!("{coord}={}", num(length)))];
    let mid = labels.height.saturating_sub(2) / 2;
    for r in 1..labels.height {
        ylabels.push(if r == mid.max(1) && labels.height >= 3 {
            Line::from(format!("{coord}, cm"))
        } else if r + 1 == labels.height {
            Line::from(format!("{coord}=0"))
        } else {
            Line::from("")
        });
    }
    frame.render_widget(Paragraph::new(ylabels).style(c.dim()), labels);
    let end = app.params.time.end_days;
    let left = "0".to_string();
    let right = format!("{} d", num(end));
    let middle = "t, days";
    let gap = usize::from(axis.width.saturating_sub(AXIS_W))
        .saturating_sub(left.len() + right.chars().count() + middle.len());
    let axis_text = format!(
        "{}{left}{}{middle}{}{right}",
        " ".repeat(usize::from(AXIS_W)),
        " ".repeat(gap / 2),
        " ".repeat(gap - gap / 2)
    );
    frame.render_widget(Paragraph::new(axis_text).style(c.dim()), axis);
    draw_map(&app.history, app.field, end, c, frame.buffer_mut(), map);
    let buf = frame.buffer_mut();
    // The time cursor: a mark on the time axis under its column.
    if let Some(t) = app.cursor
        && map.width > 0
    {
        let col = ((t / end.max(1e-12)) * f64::from(map.width)).floor();
        let col = (col.max(0.0) as u16).min(map.width - 1);
        if let Some(cell) = buf.cell_mut((map.x + col, axis.y)) {
            cell.set_symbol("▲").set_style(c.cursor());
        }
    }
    // The probe's place: a mark beside the map at x = L/2 (X = L/2 with finite strain).
    if map.height > 0 && labels.width > 0 {
        let row = map.y + (map.height - 1) / 2;
        if let Some(cell) = buf.cell_mut((labels.x + labels.width - 1, row)) {
            cell.set_symbol("▸").set_style(c.cursor());
        }
    }
    frame.render_widget(Paragraph::new(legend_line(app, legend.width)), legend);
}

/// Colour or glyph of a value (already normalised to [0, 1], or ξ itself).
fn pixel_rgb(field: Field, t: f32) -> (u8, u8, u8) {
    if field == Field::Xi {
        if t >= 0.5 {
            ISOTROPIC_RGB
        } else {
            ANISOTROPIC_RGB
        }
    } else {
        viridis(t)
    }
}

fn pixel_glyph(field: Field, t: f32) -> &'static str {
    if field == Field::Xi {
        if t >= 0.5 { "█" } else { "░" }
    } else {
        ramp(t)
    }
}

/// Paints the (x, t) map of `field` into `area` of `buf`.
pub fn draw_map(
    history: &History,
    field: Field,
    end_days: f64,
    colors: ColorMode,
    buf: &mut Buffer,
    area: Rect,
) {
    let Some(last) = history.rows.last() else {
        return;
    };
    if area.width == 0 || area.height == 0 {
        return;
    }
    let (lo, hi) = if field == Field::Xi {
        (0.0, 1.0)
    } else {
        history.range(field).unwrap_or((0.0, 1.0))
    };
    let norm = |v: f32| -> f32 {
        if field == Field::Xi {
            v
        } else if hi > lo {
            (v - lo) / (hi - lo)
        } else {
            0.5
        }
    };
    let fi = field.index();
    let per_cell: u16 = if colors.has_color() { 2 } else { 1 };
    let pixels = usize::from(area.height * per_cell);
    let width = f64::from(area.width);
    let end = end_days.max(1e-12);
    for col in 0..area.width {
        let t_lo = f64::from(col) * end / width;
        let t_hi = f64::from(col + 1) * end / width;
        if t_lo > last.t_days + 1e-9 {
            break;
        }
        let n_le = history.rows.partition_point(|r| r.t_days <= t_hi + 1e-9);
        let row = &history.rows[n_le.saturating_sub(1)];
        let values = &row.fields[fi];
        let nodes = values.len();
        if nodes == 0 {
            continue;
        }
        let sample = |j: usize| -> f32 {
            let frac = (j as f64 + 0.5) / pixels as f64;
            let i = ((frac * (nodes - 1) as f64).round() as usize).min(nodes - 1);
            norm(values[i])
        };
        for r in 0..area.height {
            // Pixel indices counted from the bottom (x = 0).
            let from_bottom = usize::from(area.height - 1 - r) * usize::from(per_cell);
            let Some(cell) = buf.cell_mut((area.x + col, area.y + r)) else {
                continue;
            };
            if colors.has_color() {
                let upper = colors.rgb(pixel_rgb(field, sample(from_bottom + 1)));
                let lower = colors.rgb(pixel_rgb(field, sample(from_bottom)));
                cell.set_symbol("▀").set_fg(upper).set_bg(lower);
            } else {
                cell.set_symbol(pixel_glyph(field, sample(from_bottom)));
            }
        }
    }
}

/// The colour legend with the field's range.
fn legend_line(app: &App, width: u16) -> Line<'static> {
    let c = app.colors;
    let field = app.field;
    let swatch = |rgb: (u8, u8, u8), glyph: &'static str| -> Span<'static> {
        if c.has_color() {
            Span::styled("██", Style::new().fg(c.rgb(rgb)))
        } else {
            Span::raw(glyph.repeat(2))
        }
    };
    let mut spans = vec![Span::raw(" ".repeat(usize::from(AXIS_W)))];
    if field == Field::Xi {
        let long = usize::from(width) >= usize::from(AXIS_W) + 36;
        spans.extend([
            swatch(ISOTROPIC_RGB, "█"),
            Span::raw(if long {
                " ξ=1 isotropic  "
            } else {
                " ξ=1 iso  "
            }),
            swatch(ANISOTROPIC_RGB, "░"),
            Span::raw(if long {
                " ξ=0 anisotropic"
            } else {
                " ξ=0 aniso"
            }),
        ]);
        return Line::from(spans);
    }
    let Some((lo, hi)) = app.history.range(field) else {
        spans.push(Span::styled("no data yet", c.dim()));
        return Line::from(spans);
    };
    let lo_s = num(f64::from(lo));
    let hi_s = num(f64::from(hi));
    let unit = if field.unit().is_empty() {
        String::new()
    } else {
        format!(" {}", field.unit())
    };
    let fixed = usize::from(AXIS_W) + lo_s.len() + hi_s.len() + unit.chars().count() + 4;
    let n = usize::from(width).saturating_sub(fixed).clamp(5, 24);
    spans.push(Span::raw(format!("{lo_s} ▕")));
    for k in 0..n {
        let t = k as f32 / (n - 1) as f32;
        if c.has_color() {
            spans.push(Span::styled(
                " ",
                Style::new().bg(c.rgb(viridis(t))).fg(Color::Reset),
            ));
        } else {
            spans.push(Span::raw(ramp(t)));
        }
    }
    spans.push(Span::raw(format!("▏ {hi_s}")));
    spans.push(Span::styled(unit, Style::new().add_modifier(Modifier::DIM)));
    Line::from(spans)
}
