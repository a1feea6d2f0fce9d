//! Pictures of the explorer's screen: the same renderer as the live view ([`super::ui`])
//! drawn into an off-screen buffer, written as SVG (colours included, for slides) or as
//! plain text. The `x` key and `poromix snapshot` use it, and so can a user's CI.

use super::app::{App, Options, RunState};
use super::event::{Event, Speed};
use super::history::Field;
use super::theme::{ColorMode, Theme};
use super::ui;
use super::worker::Worker;
use crate::presets::Preset;
use crate::sim::SetupError;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};
use std::fmt::Write as _;

/// A cell's width and height in the SVG, px (a 14 px monospace font).
const CELL: (f64, f64) = (8.4, 17.0);

/// The explorer's screen for `app` at `width`×`height` cells, off-screen.
pub fn render(app: &App, width: u16, height: u16) -> Buffer {
    let mut terminal = match Terminal::new(TestBackend::new(width, height)) {
        Ok(t) => t,
        // A test backend cannot fail to start; an empty picture if it ever does.
        Err(_) => return Buffer::empty(ratatui::layout::Rect::new(0, 0, width, height)),
    };
    let _ = terminal.draw(|f| {
        ui::render(app, f);
    });
    terminal.backend().buffer().clone()
}

/// The explorer on `preset` as it stands at day `day` (or at its end, or where its solver
/// stopped, whichever comes first), run headless with the same worker and app as the live
/// view, paused there, its heatmap on `field`. Draw it with [`render`].
pub fn headless(
    preset: Preset,
    day: f64,
    field: Field,
    colors: ColorMode,
    theme: Theme,
) -> Result<App, SetupError> {
    let mut worker = Worker::new(preset.params.clone(), false, Speed::Max)?;
    let mut app = App::new(
        preset,
        Options {
            colors,
            theme,
            ..Options::default()
        },
    );
    loop {
        for ev in worker.take_events() {
            app.update(Event::Sim(ev));
        }
        if !worker.is_active() || app.latest_t() >= day - 1e-9 || app.run != RunState::Active {
            break;
        }
        worker.advance();
    }
    app.paused = true;
    app.field = field;
    Ok(app)
}

/// The characters of `buf`, one line per row, trailing spaces removed.
pub fn to_text(buf: &Buffer) -> String {
    let a = buf.area;
    let mut out = String::new();
    for y in a.y..a.y + a.height {
        let mut line = String::new();
        for x in a.x..a.x + a.width {
            line.push_str(buf[(x, y)].symbol());
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// The RGB of a terminal colour as `#rrggbb` (`default` for the terminal's own).
pub fn css_color(c: Color, default: &str) -> String {
    let hex = |(r, g, b): (u8, u8, u8)| format!("#{r:02x}{g:02x}{b:02x}");
    match c {
        Color::Rgb(r, g, b) => hex((r, g, b)),
        Color::Indexed(i) => hex(xterm_rgb(i)),
        Color::Reset => default.to_string(),
        named => super::theme::basic16_rgb(named).map_or_else(|| default.to_string(), hex),
    }
}

/// The RGB of xterm's 256-colour palette entry `i`.
pub fn xterm_rgb(i: u8) -> (u8, u8, u8) {
    const LEVEL: [u8; 6] = [0, 95, 135, 175, 215, 255];
    match i {
        0..=15 => super::theme::BASIC16[usize::from(i)].0,
        16..=231 => {
            let k = i - 16;
            (
                LEVEL[usize::from(k / 36)],
                LEVEL[usize::from(k / 6 % 6)],
                LEVEL[usize::from(k % 6)],
            )
        }
        _ => {
            let v = 8 + 10 * (i - 232);
            (v, v, v)
        }
    }
}

/// `buf` as an SVG: a rectangle per coloured background, a text element per symbol, the
/// half block `▀` (the heatmap's two pixels per cell) and the full block as rectangles.
/// Bold text is bold, dim text is drawn at 60 % opacity, reversed cells swap colours. The
/// terminal's own colours are those of `theme` ([`super::theme::background`],
/// [`super::theme::foreground`]).
pub fn to_svg(buf: &Buffer, theme: Theme) -> String {
    let hex = |(r, g, b): (u8, u8, u8)| format!("#{r:02x}{g:02x}{b:02x}");
    let (background, foreground) = (
        hex(super::theme::background(theme)),
        hex(super::theme::foreground(theme)),
    );
    let (background, foreground) = (background.as_str(), foreground.as_str());
    let (cw, ch) = CELL;
    let a = buf.area;
    let (w, h) = (f64::from(a.width) * cw, f64::from(a.height) * ch);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"DejaVu Sans Mono, Menlo, Consolas, monospace\" font-size=\"14\" shape-rendering=\"crispEdges\">\n<rect width=\"100%\" height=\"100%\" fill=\"{background}\"/>\n"
    );
    for y in 0..a.height {
        for x in 0..a.width {
            let c = &buf[(a.x + x, a.y + y)];
            let (px, py) = (f64::from(x) * cw, f64::from(y) * ch);
            let (mut fg, mut bg) = (css_color(c.fg, foreground), css_color(c.bg, background));
            if c.modifier.contains(Modifier::REVERSED) {
                std::mem::swap(&mut fg, &mut bg);
            }
            if bg != background {
                let _ = writeln!(
                    out,
                    "<rect x=\"{px:.1}\" y=\"{py:.1}\" width=\"{cw}\" height=\"{ch}\" fill=\"{bg}\"/>"
                );
            }
            match c.symbol() {
                " " | "" => {}
                "▀" => {
                    let _ = writeln!(
                        out,
                        "<rect x=\"{px:.1}\" y=\"{py:.1}\" width=\"{cw}\" height=\"{:.1}\" fill=\"{fg}\"/>",
                        ch / 2.0
                    );
                }
                "█" => {
                    let _ = writeln!(
                        out,
                        "<rect x=\"{px:.1}\" y=\"{py:.1}\" width=\"{cw}\" height=\"{ch}\" fill=\"{fg}\"/>"
                    );
                }
                sym => {
                    let esc = sym
                        .replace('&', "&amp;")
                        .replace('<', "&lt;")
                        .replace('>', "&gt;");
                    let bold = if c.modifier.contains(Modifier::BOLD) {
                        " font-weight=\"bold\""
                    } else {
                        ""
                    };
                    let dim = if c.modifier.contains(Modifier::DIM) {
                        " opacity=\"0.6\""
                    } else {
                        ""
                    };
                    let _ = writeln!(
                        out,
                        "<text x=\"{px:.1}\" y=\"{:.1}\" fill=\"{fg}\"{bold}{dim}>{esc}</text>",
                        py + ch * 0.75
                    );
                }
            }
        }
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use ratatui::layout::Rect;
    use ratatui::style::Style;

    #[test]
    fn the_palette_is_xterms() {
        assert_eq!(xterm_rgb(16), (0, 0, 0));
        assert_eq!(xterm_rgb(196), (255, 0, 0));
        assert_eq!(xterm_rgb(231), (255, 255, 255));
        assert_eq!(xterm_rgb(232), (8, 8, 8));
        assert_eq!(xterm_rgb(255), (238, 238, 238));
        // The theme's conversion and this one agree on the cube's own colours.
        for i in 16..=231u8 {
            let (r, g, b) = xterm_rgb(i);
            assert_eq!(super::super::theme::xterm256(r, g, b), i);
        }
    }

    #[test]
    fn svg_keeps_colours_text_and_half_blocks() {
        let mut buf = Buffer::empty(Rect::new(0, 0, 3, 1));
        buf[(0, 0)]
            .set_symbol("▀")
            .set_fg(Color::Rgb(1, 2, 3))
            .set_bg(Color::Indexed(196));
        buf[(1, 0)].set_symbol("<");
        buf[(2, 0)]
            .set_symbol("a")
            .set_style(Style::new().add_modifier(Modifier::BOLD | Modifier::DIM));
        let svg = to_svg(&buf, Theme::Dark);
        assert!(svg.contains("fill=\"#ff0000\"/>"), "{svg}");
        assert!(svg.contains("height=\"8.5\" fill=\"#010203\""), "{svg}");
        assert!(svg.contains(">&lt;</text>"), "{svg}");
        assert!(
            svg.contains("font-weight=\"bold\" opacity=\"0.6\">a</text>"),
            "{svg}"
        );
        assert_eq!(to_text(&buf), "▀<a\n");
    }
}
