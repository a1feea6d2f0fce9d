//! Header: preset, simulated time, step, iterations, run state, speed; then the solver's
//! reason for stopping, the last message or the preset's description.

use super::super::app::{App, RunState};
use super::super::history::Series;
use super::super::theme::{ERROR_RGB, FINISHED_RGB, RUNNING_RGB, WARNING_RGB};
use crate::model::units;
use crate::model::units::num;
use crate::sim::Field;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

/// The lines under the first two: the preset's description in the screen's units (for a
/// what-if, what it changed first, and the description as the base's), then the solver's
/// stop or the last message; (text, is_error).
fn details(app: &App) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    let description = units::plain(&app.preset.description);
    let description = if app.is_what_if() {
        format!(
            "what-if: {} · base: {description}",
            app.changes().join(", ")
        )
    } else {
        description
    };
    // Two runs: the session's changes (`--set`, a scene's `set`) apply to both.
    let description = match &app.compare {
        Some(_) if !app.control.sets.is_empty() => {
            let sets: Vec<String> = app.control.sets.iter().map(|s| s.text()).collect();
            format!("{description} · {} apply to A and B", sets.join(", "))
        }
        _ => description,
    };
    out.push((description, false));
    if app.figure {
        // A figure says where its run stopped, but not the session's messages.
        if let RunState::Stopped(e) = &app.run {
            out.push((e.to_string(), true));
        }
        return out;
    }
    if let RunState::Stopped(e) = &app.run {
        // Rerunning a what-if that stopped stops again: point to the values instead.
        let hint = if app.is_what_if() {
            "e changes the values (d in the panel: the preset's), [ ] or p picks another preset"
        } else {
            "r restarts, e changes the parameters, [ ] or p picks another preset"
        };
        out.push((format!("{e} — {hint}"), true));
    } else if let Some(m) = &app.message {
        out.push((m.text.clone(), m.error));
    }
    out
}

/// Rows `text` takes at `width` (at least one), at most `cap`.
fn rows(text: &str, width: u16, cap: usize) -> usize {
    text.chars()
        .count()
        .div_ceil(usize::from(width.max(1)))
        .clamp(1, cap)
}

/// From this screen height on (rows) the description takes up to two rows and a message
/// up to three; below, one row each (cut with `…`), so that an 80×24 screen keeps its rows
/// for the panels.
pub(crate) const ROOMY: u16 = 30;

/// The most rows of the description (`i` = 0) and of the stop or message (`i` = 1) on a
/// screen `screen_h` rows high.
fn cap(i: usize, screen_h: u16) -> usize {
    match (i, screen_h >= ROOMY) {
        (0, true) => 2,
        (_, true) => 3,
        (_, false) => 1,
    }
}

/// Rows the header needs at `width` on a screen `screen_h` rows high: two lines, the
/// description and the stop or message ([`cap`] rows each).
pub fn height(app: &App, width: u16, screen_h: u16) -> u16 {
    let d = details(app);
    let mut n = 2;
    for (i, (text, _)) in d.iter().enumerate() {
        n += rows(text, width, cap(i, screen_h));
    }
    n as u16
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

/// The header in `area`, on a screen `screen_h` rows high ([`height`]).
pub fn render(app: &App, frame: &mut Frame, area: Rect, screen_h: u16) {
    let c = app.screen.colors;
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
        (RunState::Active, false) => ("▶", RUNNING_RGB),
        (RunState::Active, true) => ("‖", WARNING_RGB),
        (RunState::Finished, _) => ("■", FINISHED_RGB),
        (RunState::Stopped(_), _) => ("✖", ERROR_RGB),
    };
    let (mark, rgb, state) = match app.run_to {
        Some(day) if app.run == RunState::Active => {
            ("»", RUNNING_RGB, format!("running to day {}", num(day)))
        }
        _ => (mark, rgb, app.state_label().to_string()),
    };
    let mut l2 = vec![
        part(
            0,
            vec![Span::styled(
                format!("{mark} {state}"),
                c.fg(rgb).add_modifier(Modifier::BOLD),
            )],
        ),
        part(4, vec![Span::raw(app.speed().label())]),
        part(
            5,
            vec![Span::raw(format!("heatmap {}", app.field.name(app.ascii)))],
        ),
    ];
    // Following a broadcasting explorer (`explore --follow`): said beside the run's state.
    if let Some(f) = &app.following {
        let (text, rgb) = if f.on {
            ("following", RUNNING_RGB)
        } else {
            ("paused following (F)", WARNING_RGB)
        };
        l2.insert(
            1,
            part(
                0,
                vec![Span::styled(text, c.fg(rgb).add_modifier(Modifier::BOLD))],
            ),
        );
    }
    if app.figure {
        // The figure's title: the preset and the time (and the length), not the session's
        // internals (name of the program, step, iterations, run state, speed).
        l1.retain(|p| {
            !p.spans
                .first()
                .is_some_and(|s| ["poromix", "step ", "iterations "].contains(&&*s.content))
        });
        l2 = vec![part(
            0,
            vec![Span::raw(format!("heatmap {}", app.field.name(app.ascii)))],
        )];
    }
    if let Some(t) = app.display.cursor {
        l2.push(part(
            1,
            vec![
                Span::styled(format!("cursor t = {t:.2} d"), c.cursor()),
                Span::styled(" (End: live)", dim),
            ],
        ));
        // The probe's values there (the strips show them too); dropped first when narrow.
        let show = |s: Series| {
            app.probe_value(s).map_or("–".to_string(), |v| {
                units::show(s.field(), &app.params, v)
            })
        };
        let aniso = app.probe_share().map_or("–".to_string(), |v| {
            units::show(Field::Xi, &app.params, v)
        });
        l2.push(part(
            6,
            vec![Span::styled(
                format!(
                    "φ_n {} · c {} · p {} · aniso {aniso}",
                    show(Series::PhiN),
                    show(Series::C),
                    show(Series::P)
                ),
                c.cursor(),
            )],
        ));
    }
    if let Some(b) = &app.display.baseline {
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
                c.fg(WARNING_RGB).add_modifier(Modifier::BOLD),
            )],
        ));
    }
    let [first, rest] = Layout::vertical([Constraint::Length(2), Constraint::Min(0)]).areas(area);
    let lines = vec![
        fit_parts(l1, &sep, area.width),
        fit_parts(l2, &sep, area.width),
    ];
    frame.render_widget(Paragraph::new(lines), first);
    let d = details(app);
    let heights: Vec<Constraint> = d
        .iter()
        .enumerate()
        .map(|(i, (t, _))| Constraint::Length(rows(t, area.width, cap(i, screen_h)) as u16))
        .collect();
    let areas = Layout::vertical(heights).split(rest);
    for (i, ((text, is_error), a)) in d.into_iter().zip(areas.iter()).enumerate() {
        let style = if is_error { c.error() } else { dim };
        let text = if app.ascii {
            super::ascii_text(&text).into_owned()
        } else {
            text
        };
        // What does not fit its rows ends in `…`.
        let room = usize::from(area.width) * cap(i, screen_h);
        let text = super::fit(&text, room);
        frame.render_widget(
            Paragraph::new(Line::styled(text, style)).wrap(Wrap { trim: false }),
            *a,
        );
    }
}
