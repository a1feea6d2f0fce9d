//! The view: a pure function of the [`App`], one module per panel.

mod caption;
mod charts;
mod footer;
mod goto;
mod header;
mod heatmap;
pub mod help;
mod params;
mod picker;
mod profiles;

use super::app::{App, Drawn, View};
use super::overlays::Overlay;
use super::theme::Palette;
use crate::model::units::num;
use crate::sim::AppliedChange;
use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Modifier;
use ratatui::text::Line;
use ratatui::widgets::{Block, Borders, Paragraph, Wrap};

/// From this width on (columns) the probe, the profiles and the heatmap show side by side.
pub(crate) const WIDE: u16 = 180;

/// From this width on (columns) two runs' heatmaps show side by side; below, stacked.
pub(crate) const SIDE_BY_SIDE: u16 = 160;

/// The lowest heatmap panel (rows) two runs' heatmaps are stacked at: its frame, 4 rows of
/// map, the time axis and the legend. Lower, one shows at a time (`c` swaps them).
pub(crate) const MIN_MAP_PANEL: u16 = 8;

/// Smallest usable terminal width, columns.
pub(crate) const MIN_WIDTH: u16 = 60;
/// Smallest usable terminal height, rows.
pub(crate) const MIN_HEIGHT: u16 = 16;

/// Draws the whole explorer and says what it drew.
pub fn render(app: &App, frame: &mut Frame) -> Drawn {
    let area = frame.area();
    let mut drawn = Drawn::default();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        too_small(frame, area);
        return drawn;
    }
    let a = areas(app, area);
    if let Some(bg) = app.screen.colors.painted_background() {
        frame.render_widget(
            Block::new().style(
                ratatui::style::Style::new().bg(bg).fg(app
                    .screen
                    .colors
                    .text(super::theme::foreground(app.screen.colors.theme))),
            ),
            area,
        );
    }
    header::render(app, frame, a.header, area.height);
    if let Some(probe) = a.probe {
        charts::render(app, frame, probe);
    }
    if let Some(profile) = a.profiles {
        profiles::render(app, frame, profile);
    }
    match (&app.compare, a.alternating) {
        // Room for one heatmap of two: A's or B's (`c`), the key on its frame.
        (Some(other), true) => {
            let (mut run, swap) = if app.display.show_compared {
                (heatmap::Run::compared(app, other), " c: A's heatmap ")
            } else {
                (heatmap::Run::main(app), " c: B's heatmap ")
            };
            run.swap = (!app.figure).then_some(swap);
            heatmap::render_run(app, &run, frame, a.heatmap);
        }
        _ => heatmap::render(app, frame, a.heatmap),
    }
    if let (Some(other_area), Some(other)) = (a.compared, &app.compare) {
        heatmap::render_run(app, &heatmap::Run::compared(app, other), frame, other_area);
    }
    if let Some(caption_area) = a.caption {
        caption::render(app, frame, caption_area);
    }
    if !app.figure {
        footer::render(app, frame, a.footer);
    }
    match &app.display.overlay {
        Overlay::None => drawn.heatmap_map = heatmap::map_area(a.heatmap),
        Overlay::Help(scroll) => drawn.help_end = help::render(app, *scroll, frame, area),
        Overlay::Params(ed) => params::render(app, ed, frame, area),
        Overlay::Picker(sel) => picker::render(app, *sel, frame, area),
        Overlay::GoTo(text) => goto::render(app, text, frame, area),
    }
    if app.ascii {
        asciify(frame.buffer_mut(), area);
    }
    drawn
}

/// Where the panels go on a screen of `area` (the one layout that drawing and the mouse
/// both use).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Areas {
    /// The header.
    pub header: Rect,
    /// The probe strips, when shown.
    pub probe: Option<Rect>,
    /// The profiles, when shown.
    pub profiles: Option<Rect>,
    /// The heatmap panel.
    pub heatmap: Rect,
    /// The compared run's heatmap panel, when there is one and it has room.
    pub compared: Option<Rect>,
    /// Two runs, room for one heatmap: [`Areas::heatmap`] shows A's or B's
    /// ([`ViewState::show_compared`](crate::explorer::app::ViewState::show_compared)).
    pub alternating: bool,
    /// A lesson's caption, when there is one.
    pub caption: Option<Rect>,
    /// The footer.
    pub footer: Rect,
}

/// The layout of [`render`].
pub(crate) fn areas(app: &App, area: Rect) -> Areas {
    let header_h = header::height(app, area.width, area.height);
    let footer_h = if app.figure {
        0
    } else {
        footer::height(app, area.width)
    };
    let caption_h = caption::height(app, area.width).min(area.height / 3);
    let [top, body, caption_area, bottom] = Layout::vertical([
        Constraint::Length(header_h),
        Constraint::Min(0),
        Constraint::Length(caption_h),
        Constraint::Length(footer_h),
    ])
    .areas(area);
    let (probe, profiles, heatmap) = if area.width >= WIDE {
        // Room for all three: the probe over time, the profiles over x, the heatmap.
        let [probe, profile, map] = Layout::horizontal([Constraint::Fill(1); 3]).areas(body);
        (Some(probe), Some(profile), map)
    } else {
        let charts_w = if area.width >= 140 {
            area.width * 2 / 5
        } else {
            area.width / 2
        };
        let [left, right] =
            Layout::horizontal([Constraint::Length(charts_w), Constraint::Min(0)]).areas(body);
        match app.view {
            View::Probe => (Some(left), None, right),
            View::Profiles => (None, Some(left), right),
        }
    };
    // Two runs: two heatmaps, side by side from [`SIDE_BY_SIDE`] columns, else stacked
    // where both have room, else one at a time.
    let alternating =
        app.compare.is_some() && area.width < SIDE_BY_SIDE && heatmap.height < 2 * MIN_MAP_PANEL;
    let (heatmap, compared) = if app.compare.is_some() && !alternating {
        let [a, b] = if area.width >= SIDE_BY_SIDE {
            Layout::horizontal([Constraint::Fill(1); 2]).areas(heatmap)
        } else {
            Layout::vertical([Constraint::Fill(1); 2]).areas(heatmap)
        };
        (a, Some(b))
    } else {
        (heatmap, None)
    };
    Areas {
        header: top,
        probe,
        profiles,
        heatmap,
        compared,
        alternating,
        caption: (caption_h > 0).then_some(caption_area),
        footer: bottom,
    }
}

/// `--ascii`: every cell in plain ASCII, for fonts and terminals without Unicode: braille
/// dots become `*`, box lines `+ - |`, shades ` .:#@`, a heatmap's half-block pixels its
/// lower pixel's colour (a space on it), arrows and marks `< > ^ v`, and each Greek letter
/// one Latin letter (φ f, β b, τ t, μ u, Δ D; the text of the panels has already said ξ as
/// `xi` and r̄ as `rbar`, [`ascii_text`]); a character [`ascii_of`] does not know `?` (a
/// test renders every screen to make sure none is left).
fn asciify(buf: &mut ratatui::buffer::Buffer, area: Rect) {
    for y in area.top()..area.bottom() {
        for x in area.left()..area.right() {
            let Some(cell) = buf.cell_mut((x, y)) else {
                continue;
            };
            if cell.symbol().is_ascii() {
                continue;
            }
            let mapped: String = cell
                .symbol()
                .chars()
                .filter(|c| !('\u{300}'..='\u{36f}').contains(c))
                .map(ascii_of)
                .take(1)
                .collect();
            if cell.symbol() == "▀" {
                // The lower pixel's colour stays as the cell's background.
                cell.set_symbol(" ");
            } else {
                cell.set_symbol(if mapped.is_empty() { " " } else { &mapped });
            }
        }
    }
}

/// One ASCII character for `c` (what `--ascii` draws it as).
pub(crate) fn ascii_of(c: char) -> char {
    match c {
        // A barred letter's own letter (its combining mark is dropped before).
        c if c.is_ascii() => c,
        '\u{2800}' => ' ',
        '\u{2801}'..='\u{28ff}' => '*',
        '─' | '━' | '╌' | '┄' | '═' | '▔' | '▁' | '–' | '—' | '−' | '⁻' => {
            '-'
        }
        '┈' | '·' | '•' | '…' | '░' => '.',
        '│' | '┃' | '║' | '▕' | '▏' | '┤' | '├' | '‖' => '|',
        '┌' | '┐' | '└' | '┘' | '┬' | '┴' | '┼' | '╭' | '╮' | '╯' | '╰' => {
            '+'
        }
        '▒' => ':',
        '▓' | '■' | '▄' => '#',
        '█' => '@',
        '▲' | '▴' => '^',
        '◆' => '*',
        '●' => 'o',
        '▼' => 'v',
        '▸' | '▶' | '→' | '≥' | '»' => '>',
        '←' | '≤' | '«' => '<',
        '↑' => '^',
        '↓' => 'v',
        '✖' | '×' => 'x',
        '⚠' => '!',
        '≈' | '∼' => '~',
        '±' | '⁺' => '+',
        '÷' | '½' => '/',
        '∞' => '8',
        '§' => 'S',
        '∂' => 'd',
        'é' | 'è' => 'e',
        'φ' | 'Φ' => 'f',
        'ξ' => 'x',
        'Ξ' => 'X',
        'α' => 'a',
        'β' => 'b',
        'γ' => 'g',
        'Γ' => 'G',
        'δ' => 'd',
        'Δ' => 'D',
        'ε' => 'e',
        'ζ' => 'z',
        'η' => 'h',
        'θ' => 'q',
        'ι' => 'i',
        'κ' => 'k',
        'λ' => 'l',
        'Λ' => 'L',
        'μ' | 'µ' => 'u',
        'ν' => 'v',
        'π' => 'p',
        'ρ' => 'r',
        'σ' => 's',
        'Σ' => 'S',
        'τ' => 't',
        'υ' => 'u',
        'χ' => 'c',
        'ψ' => 'y',
        'Ψ' => 'Y',
        'ω' => 'w',
        'Ω' => 'W',
        '²' | '₂' => '2',
        '³' | '₃' => '3',
        '⁰' | '₀' => '0',
        '¹' | '₁' => '1',
        '⁴' => '4',
        '⁵' => '5',
        '⁶' => '6',
        '⁷' => '7',
        '⁸' => '8',
        '⁹' => '9',
        '⁽' => '(',
        '⁾' => ')',
        'ⁿ' => 'n',
        'ᵐ' => 'm',
        '√' => 'V',
        _ => '?',
    }
}

/// `s` with what one ASCII letter cannot say spelt out, for `--ascii` (the rest is left to
/// [`ascii_of`], cell by cell): ξ is `xi` (a lone `x` reads as the coordinate), a barred
/// letter `bar` after it (r̄ is `rbar`), ½ `1/2`, ∞ `inf`, ± `+-`.
pub(crate) fn ascii_text(s: &str) -> std::borrow::Cow<'_, str> {
    if s.is_ascii() {
        return std::borrow::Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        match c {
            'ξ' => out.push_str("xi"),
            '\u{304}' => out.push_str("bar"),
            '½' => out.push_str("1/2"),
            '∞' => out.push_str("inf"),
            '±' => out.push_str("+-"),
            c => out.push(c),
        }
    }
    std::borrow::Cow::Owned(out)
}

/// `lines` through [`ascii_text`] when `ascii`, else as they are.
pub(crate) fn ascii_lines(ascii: bool, lines: Vec<Line<'static>>) -> Vec<Line<'static>> {
    if !ascii {
        return lines;
    }
    lines
        .into_iter()
        .map(|mut l| {
            for span in &mut l.spans {
                if !span.content.is_ascii() {
                    span.content = ascii_text(&span.content).into_owned().into();
                }
            }
            l
        })
        .collect()
}

fn too_small(frame: &mut Frame, area: Rect) {
    let text = vec![
        Line::from("poromix explorer"),
        Line::from(format!(
            "terminal too small: {}×{}, need at least {MIN_WIDTH}×{MIN_HEIGHT}",
            area.width, area.height
        )),
        Line::from("enlarge it, or press q to quit"),
    ];
    frame.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
}

/// A rectangle of at most `w`×`h` centred in `area`.
/// The bordered, titled frame every panel and popup is drawn in.
pub(crate) fn panel<'a>(c: Palette, title: impl Into<Line<'a>>) -> Block<'a> {
    Block::new()
        .borders(Borders::ALL)
        .border_style(c.border())
        .title(title)
}

pub(crate) fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(area.width);
    let h = h.min(area.height);
    Rect {
        x: area.x + (area.width - w) / 2,
        y: area.y + (area.height - h) / 2,
        width: w,
        height: h,
    }
}

/// The mark of a protocol change on a time axis ([`mark_changes`]).
pub(crate) const CHANGE_MARK: &str = "◆";

/// Marks a run's protocol `changes` (those that changed something) on the time axis whose
/// cells run from `x` over `width` columns of row `y`, for times 0..`end` days:
/// [`CHANGE_MARK`] under each change's column, or a tick label there marked; the cursor's
/// mark stays over it.
pub(crate) fn mark_changes(
    changes: &[AppliedChange],
    c: Palette,
    buf: &mut Buffer,
    (x, y, width): (u16, u16, u16),
    end: f64,
) {
    if width == 0 {
        return;
    }
    for a in changes.iter().filter(|a| a.changed) {
        let col = ((a.t_days / end.max(1e-12)) * f64::from(width)).floor();
        let col = (col.max(0.0) as u16).min(width - 1);
        if let Some(cell) = buf.cell_mut((x + col, y))
            && cell.symbol() != "▲"
        {
            if cell.symbol() == " " {
                cell.set_symbol(CHANGE_MARK).set_style(c.key());
            } else {
                cell.set_style(c.key().add_modifier(Modifier::REVERSED));
            }
        }
    }
}

/// A run's protocol `changes` that changed something, as a legend: `◆ day 7: T_b, V_b ·
/// day 12: k_g` (the keys by their symbols), `None` without one.
pub(crate) fn changes_legend(changes: &[AppliedChange]) -> Option<String> {
    let items: Vec<String> = changes
        .iter()
        .filter(|a| a.changed)
        .map(|a| {
            // In the order of a preset file.
            let mut keys: Vec<crate::model::schema::Key> = a
                .keys
                .iter()
                .filter_map(|k| crate::model::schema::Key::parse(k))
                .collect();
            keys.sort();
            let keys: Vec<&str> = keys.into_iter().map(|k| k.symbol()).collect();
            format!("day {}: {}", num(a.t_days), keys.join(", "))
        })
        .collect();
    (!items.is_empty()).then(|| format!("{CHANGE_MARK} {}", items.join(" · ")))
}

/// A time axis `width` cells wide over [0, `end_days`]: tick labels at a round step (1, 2,
/// 5, 10, … days, as many as fit with room between them), each centred on its column,
/// the last one with its unit (`30 d`). The probe strips and the heatmap use the same one.
pub fn time_axis(end_days: f64, width: u16) -> String {
    axis(end_days, width, "d")
}

/// An axis `width` cells wide over [0, `end`] with round tick labels, the last one with
/// `unit` ([`time_axis`] with days; the profiles' x in cm).
pub fn axis(end: f64, width: u16, unit: &str) -> String {
    let end_days = end;
    let w = usize::from(width);
    let mut cells = vec![' '; w];
    if w < 4 || end_days.is_nan() || end_days <= 0.0 {
        return cells.into_iter().collect();
    }
    // Days: from a quarter day; otherwise 1, 2, 5 times a power of ten around the end's.
    let steps: Vec<f64> = if unit == "d" {
        vec![
            0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0,
        ]
    } else {
        let decade = 10f64.powf(end_days.log10().floor() - 2.0);
        (0..6)
            .flat_map(|k| [1.0, 2.0, 5.0].map(|m| m * decade * 10f64.powi(k)))
            .collect()
    };
    let label_w = num(end_days).chars().count() + 4;
    let fits = |step: f64| (end_days / step).floor() * label_w as f64 <= w as f64;
    let step = steps.iter().copied().find(|&s| fits(s)).unwrap_or(end_days);
    let col = |t: f64| ((t / end_days) * (w - 1) as f64).round() as usize;
    let mut k = 0.0;
    while k * step <= end_days * (1.0 + 1e-9) {
        let t = k * step;
        let last = t + step > end_days * (1.0 + 1e-9);
        let label = if last && (end_days - t).abs() < 1e-9 * end_days.max(1.0) {
            format!("{} {unit}", num(t))
        } else {
            num(t)
        };
        let n = label.chars().count();
        let start = col(t).saturating_sub(n / 2).min(w.saturating_sub(n));
        if cells[start..start + n].iter().all(|&c| c == ' ')
            && (start == 0 || cells[start - 1] == ' ')
            && (start + n >= w || cells[start + n] == ' ')
        {
            for (i, ch) in label.chars().enumerate() {
                cells[start + i] = ch;
            }
        }
        k += 1.0;
    }
    // The end, with its unit, when the step does not land on it.
    let end_label = format!("{} {unit}", num(end_days));
    let n = end_label.chars().count();
    if !cells
        .iter()
        .collect::<String>()
        .contains(&format!(" {unit}"))
        && w > n
    {
        let start = w - n;
        for c in cells[start.saturating_sub(1)..].iter_mut() {
            *c = ' ';
        }
        for (i, ch) in end_label.chars().enumerate() {
            cells[start + i] = ch;
        }
    }
    cells.into_iter().collect()
}

/// `s` cut to at most `n` columns (with an ellipsis when cut; a CJK character or an emoji
/// takes two, [`crate::plot::text::display_width`]).
pub(crate) fn fit(s: &str, n: usize) -> String {
    use crate::plot::text::display_width;
    if display_width(s) <= n {
        s.to_string()
    } else if n == 0 {
        String::new()
    } else {
        let mut t = String::new();
        for c in s.chars() {
            let mut next = t.clone();
            next.push(c);
            if display_width(&next) > n - 1 {
                break;
            }
            t = next;
        }
        t.push('…');
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_axes_put_round_ticks_where_they_belong() {
        let a = time_axis(30.0, 61);
        assert_eq!(a.chars().count(), 61);
        assert!(a.starts_with("0 "), "{a:?}");
        assert!(a.trim_end().ends_with("30 d"), "{a:?}");
        // 5-day ticks on 61 columns: day 15 is at column 30.
        let col = a.find("15").unwrap();
        assert!((29..=30).contains(&col), "{a:?}");
        // Narrow: fewer ticks, never overlapping.
        let n = time_axis(30.0, 20);
        assert_eq!(n.chars().count(), 20);
        assert!(
            n.trim_end().ends_with("30 d") && n.starts_with('0'),
            "{n:?}"
        );
        // A run that does not end on a tick still shows its end.
        let odd = time_axis(7.5, 40);
        assert!(odd.trim_end().ends_with("7.5 d"), "{odd:?}");
    }
}
