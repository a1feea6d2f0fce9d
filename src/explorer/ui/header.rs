//! Header: preset, simulated time, step, iterations, run state, speed; then the solver's
//! reason for stopping, the last message or the preset's description.

use super::super::app::{App, RunState};
use super::num;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

/// The third line(s): (text, is_error).
fn detail(app: &App) -> (String, bool) {
    if let RunState::Stopped(e) = &app.run {
        // Rerunning a what-if that stopped stops again: point to the values instead.
        let hint = if app.is_what_if() {
            "e changes the values (d in the panel: the preset's), [ ] or p picks another preset"
        } else {
            "r restarts, e changes the parameters, [ ] or p picks another preset"
        };
        return (format!("{e} — {hint}"), true);
    }
    if let Some(m) = &app.message {
        return (m.text.clone(), m.error);
    }
    (app.preset.description.clone(), false)
}

/// Rows the header needs at `width`: two lines plus the detail, wrapped to at most 3.
pub fn height(app: &App, width: u16) -> u16 {
    let (text, _) = detail(app);
    let w = usize::from(width.max(1));
    let lines = text.chars().count().div_ceil(w).clamp(1, 3);
    2 + lines as u16
}

/// A part of a header line, and how much it matters (0 most: always shown).
struct Part {
    rank: u8,
    spans: Vec<Span<'static>>,
}

fn part(rank: u8, spans: Vec<Span<'static>>) -> Part {
    Part { rank, spans }
}

/// The parts that fit in `width` columns, most important first, in their own order and
/// separated by `│`: a narrow terminal drops the least important parts instead of
/// wrapping the line into the next.
fn fit_parts(parts: Vec<Part>, sep: &Span<'static>, width: u16) -> Line<'static> {
    let len = |p: &Part| {
        p.spans
            .iter()
            .map(|s| s.content.chars().count())
            .sum::<usize>()
    };
    let sep_len = sep.content.chars().count();
    let mut order: Vec<usize> = (0..parts.len()).collect();
    order.sort_by_key(|&i| parts[i].rank);
    let mut keep = vec![false; parts.len()];
    let mut used = 0;
    for i in order {
        let extra = len(&parts[i]) + if used == 0 { 0 } else { sep_len };
        if parts[i].rank == 0 || used + extra <= usize::from(width) {
            keep[i] = true;
            used += extra;
        }
    }
    let mut spans = Vec::new();
    for (p, _) in parts.into_iter().zip(&keep).filter(|(_, k)| **k) {
        if !spans.is_empty() {
            spans.push(sep.clone());
        }
        spans.extend(p.spans);
    }
    Line::from(spans)
}

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.colors;
    let bold = Style::new().add_modifier(Modifier::BOLD);
    let dim = c.dim();
    let sep = Span::styled(" │ ", dim);
    let (t, step, iters) = match &app.latest {
        Some(s) => (
            s.t_days,
            s.step,
            s.report
                .map_or("–".to_string(), |r| r.total_iterations.to_string()),
        ),
        None => (0.0, 0, "–".to_string()),
    };
    let mut name = vec![Span::styled(app.preset.name.clone(), bold)];
    if app.is_what_if() {
        name.push(Span::styled(" (what-if)", c.key()));
    }
    let mut l1 = vec![
        part(3, vec![Span::styled("poromix", c.key())]),
        part(0, name),
        part(
            0,
            vec![
                Span::raw("t = "),
                Span::styled(format!("{t:.2}"), bold),
                Span::raw(format!(" / {} days", num(app.params.time.end_days))),
            ],
        ),
        part(
            2,
            vec![Span::raw("step "), Span::styled(step.to_string(), bold)],
        ),
        part(4, vec![Span::raw("iterations "), Span::styled(iters, bold)]),
    ];
    // Finite strain: the construct's current length x(L) = L + u(L) (MODEL.md §9).
    if let Some(x_l) = app
        .latest
        .as_ref()
        .filter(|s| s.finite)
        .and_then(|s| s.x.last())
    {
        l1.push(part(
            1,
            vec![
                Span::raw("length "),
                Span::styled(format!("{x_l:.4}"), bold),
                Span::raw(" cm"),
            ],
        ));
    }
    let (mark, rgb) = match (&app.run, app.paused) {
        (RunState::Active, false) => ("▶", (120, 220, 120)),
        (RunState::Active, true) => ("‖", (240, 200, 80)),
        (RunState::Finished, _) => ("■", (90, 200, 240)),
        (RunState::Stopped(_), _) => ("✖", (255, 95, 95)),
    };
    let mut l2 = vec![
        part(
            0,
            vec![Span::styled(
                format!("{mark} {}", app.state_label()),
                c.fg(rgb).add_modifier(Modifier::BOLD),
            )],
        ),
        part(4, vec![Span::raw(app.speed().label())]),
        part(5, vec![Span::raw(format!("heatmap {}", app.field.label()))]),
    ];
    if let Some(t) = app.cursor {
        l2.push(part(
            1,
            vec![
                Span::styled(format!("cursor t = {t:.2} d"), c.cursor()),
                Span::styled(" (End: live)", dim),
            ],
        ));
    }
    if let Some(b) = &app.baseline {
        l2.push(part(
            3,
            vec![Span::styled(format!("baseline: {}", b.label), dim)],
        ));
    }
    // Outside the small-strain model (MODEL.md §8): a verdict that stays, the run goes on.
    if let Some(o) = app.latest.as_ref().and_then(|s| s.outside_model) {
        l2.push(part(
            0,
            vec![Span::styled(
                format!(
                    "⚠ outside small strain since day {:.1} (x = {:.4} cm)",
                    o.t_days, o.x_cm
                ),
                c.fg((240, 200, 80)).add_modifier(Modifier::BOLD),
            )],
        ));
    }
    let (text, is_error) = detail(app);
    let l3 = Span::styled(text, if is_error { c.error() } else { dim });
    let lines = vec![
        fit_parts(l1, &sep, area.width),
        fit_parts(l2, &sep, area.width),
        Line::from(l3),
    ];
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), area);
}
