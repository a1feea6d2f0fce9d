//! Footer: the keys, laid out in whole entries (an entry never breaks across lines), on at
//! most [`MAX_LINES`] lines; `L locked` while the heatmap's range is locked, and the
//! mouse's state (`M mouse off`) always. What does not fit is left out from the end, and
//! `?` then says `all keys`: the help lists every key.

use super::super::app::App;
use super::super::keymap::KEYMAP;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

/// The most lines the footer takes.
pub(crate) const MAX_LINES: usize = 2;

/// Entries shown whatever the width: the mouse's state, help and quit.
const PINNED: [&str; 3] = ["M", "?", "q"];

/// The footer's (keys, label) pairs, from [`KEYMAP`], with `L locked` first when the
/// heatmap field's range is `locked`, and the mouse's label its state.
fn entries(locked: bool, mouse: bool) -> Vec<(&'static str, &'static str)> {
    locked
        .then_some(("L", "locked"))
        .into_iter()
        .chain(
            KEYMAP
                .iter()
                .filter_map(|b| b.footer)
                .map(|(k, d)| match k {
                    "M" if mouse => (k, "mouse on"),
                    "M" => (k, "mouse off"),
                    _ => (k, d),
                }),
        )
        .collect()
}

/// The entries of each line at `width`: as many whole entries per line as fit.
fn wrap(
    width: usize,
    entries: &[(&'static str, &'static str)],
) -> Vec<Vec<(&'static str, &'static str)>> {
    let mut lines: Vec<Vec<(&str, &str)>> = vec![Vec::new()];
    let mut used = 0;
    for &(k, d) in entries {
        // "k d" plus two spaces before the next entry.
        let len = k.chars().count() + 1 + d.chars().count();
        if used > 0 && used + 2 + len > width {
            lines.push(Vec::new());
            used = 0;
        }
        used += if used == 0 { len } else { 2 + len };
        if let Some(l) = lines.last_mut() {
            l.push((k, d));
        }
    }
    lines
}

/// The lines at `width`: every entry when they fit in [`MAX_LINES`], else the first ones
/// that fit with the [`PINNED`] ones, `?` saying `all keys`.
fn layout(width: u16, locked: bool, mouse: bool) -> Vec<Vec<(&'static str, &'static str)>> {
    let width = usize::from(width.max(1));
    let mut all = entries(locked, mouse);
    let lines = wrap(width, &all);
    if lines.len() <= MAX_LINES {
        return lines;
    }
    for e in all.iter_mut().filter(|e| e.0 == "?") {
        e.1 = "all keys";
    }
    while let Some(i) = all.iter().rposition(|e| !PINNED.contains(&e.0)) {
        all.remove(i);
        let lines = wrap(width, &all);
        if lines.len() <= MAX_LINES {
            return lines;
        }
    }
    wrap(width, &all)
}

/// True when the heatmap's field has a locked range.
fn locked(app: &App) -> bool {
    app.locked_range(app.field).is_some()
}

/// The most lines a share string takes in the footer (`y`); a longer one (a preset file's
/// whole text) ends in `…`, and its file has it whole.
pub(crate) const SHARE_LINES: usize = 4;

/// The share string `text` in lines of `width` characters (it is ASCII), at most
/// [`SHARE_LINES`], the last ending in `…` when it is cut.
fn share_lines(text: &str, width: u16) -> Vec<String> {
    let width = usize::from(width.max(2));
    let chars: Vec<char> = text.chars().collect();
    let mut lines: Vec<String> = chars.chunks(width).map(|c| c.iter().collect()).collect();
    if lines.len() > SHARE_LINES {
        lines.truncate(SHARE_LINES);
        if let Some(last) = lines.last_mut() {
            last.pop();
            last.push('…');
        }
    }
    lines
}

/// Rows the footer needs at `width` (at most [`MAX_LINES`], or [`SHARE_LINES`] while it
/// shows a share string).
pub fn height(app: &App, width: u16) -> u16 {
    if let Some(text) = &app.display.share_shown {
        return share_lines(text, width).len().clamp(1, SHARE_LINES) as u16;
    }
    layout(width, locked(app), app.screen.mouse)
        .len()
        .clamp(1, MAX_LINES) as u16
}

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let c = app.screen.colors;
    if let Some(text) = &app.display.share_shown {
        let lines: Vec<Line> = share_lines(text, area.width)
            .into_iter()
            .map(|l| Line::from(Span::styled(l, c.key())))
            .collect();
        frame.render_widget(Paragraph::new(lines), area);
        return;
    }
    let lines: Vec<Line> = layout(area.width, locked(app), app.screen.mouse)
        .into_iter()
        .map(|entries| {
            let mut spans = Vec::new();
            for (i, (k, d)) in entries.into_iter().enumerate() {
                if i > 0 {
                    spans.push(Span::raw("  "));
                }
                spans.push(Span::styled(k, c.key()));
                spans.push(Span::styled(format!(" {d}"), c.dim()));
            }
            Line::from(spans)
        })
        .collect();
    frame.render_widget(Paragraph::new(lines), area);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_80_columns_two_lines_show_the_mouse_and_point_to_every_key() {
        for locked in [false, true] {
            for mouse in [false, true] {
                let lines = layout(80, locked, mouse);
                assert!(lines.len() <= MAX_LINES, "{lines:?}");
                let shown: Vec<_> = lines.concat();
                let state = if mouse { "mouse on" } else { "mouse off" };
                assert!(shown.contains(&("M", state)), "{shown:?}");
                assert!(shown.iter().any(|e| e.0 == "q"), "{shown:?}");
                // Something left out: `?` says that the help has every key.
                let all = entries(locked, mouse).len();
                let help = shown.iter().find(|e| e.0 == "?").expect("? shown");
                assert_eq!(help.1 == "all keys", shown.len() < all, "{shown:?}");
                for l in &lines {
                    let w: usize = l
                        .iter()
                        .map(|(k, d)| k.chars().count() + 1 + d.chars().count())
                        .sum::<usize>()
                        + 2 * (l.len() - 1);
                    assert!(w <= 80, "{l:?}");
                }
            }
        }
        // A share string: whole lines of the width, at most four, the last cut with `…`.
        let text = format!("pmx1:{}", "a".repeat(200));
        let lines = share_lines(&text, 80);
        assert_eq!(
            lines.iter().map(String::len).collect::<Vec<_>>(),
            [80, 80, 45]
        );
        assert_eq!(lines.concat(), text);
        let long = share_lines(&"b".repeat(1000), 80);
        assert_eq!(long.len(), SHARE_LINES);
        assert!(long[3].ends_with('…') && long[3].chars().count() == 80);
        // Wide: everything, one line.
        let wide = layout(300, false, false);
        assert_eq!(wide.len(), 1);
        assert!(wide[0].contains(&("?", "help")));
    }
}
