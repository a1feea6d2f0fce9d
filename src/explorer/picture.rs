//! Pictures of the explorer's screen: the same renderer as the live view ([`super::ui`])
//! drawn into an off-screen buffer, written as SVG (colours included, for slides), as PNG
//! (that SVG rasterised with the embedded DejaVu Sans Mono, the same pixels on every
//! machine) or as plain text. The `x` key and `poromix snapshot` use it, and so can a
//! user's CI.

use super::app::{App, Options, RunState};
use super::event::{Event, Speed};
use super::theme::{ColorMode, Theme};
use super::ui;
use crate::plot::svg::{Font, SvgDocument};
use crate::presets::Preset;
use crate::sim::SetupError;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};
use std::fmt::Write as _;
use std::path::Path;

/// A cell's width and height in the SVG, px (a 14 px monospace font).
const CELL: (f64, f64) = (8.4, 17.0);

/// The screen picture's font: the embedded DejaVu Sans Mono, else a monospace one.
const SCREEN_FONT: Font = Font {
    family: "DejaVu Sans Mono, Menlo, Consolas, monospace",
    size: 14,
};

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

/// What [`headless`] draws: a preset with changes, a run compared with it, or a lesson's
/// scene (whose preset, changes and compared run these then are).
#[derive(Debug, Clone)]
pub struct Headless {
    /// The preset.
    pub preset: Preset,
    /// Its changes (a what-if, as `explore --set` makes one).
    pub sets: Vec<crate::model::overrides::Set>,
    /// The run compared with it, the same changes applied.
    pub compare: Option<Preset>,
    /// A lesson and the index of its scene drawn.
    pub lesson: Option<(crate::lesson::Lesson, usize)>,
    /// A question scene (`ask`) drawn answered: at its day with its caption, as
    /// `PageDown` shows it (else at t = 0 with the question).
    pub reveal: bool,
}

/// The explorer on `what` as it stands at day `day` (or at its end, or where its solver
/// stopped, whichever comes first), run headless with the same worker and app as the live
/// view, paused there. Draw it with [`render`].
pub fn headless(
    what: Headless,
    day: f64,
    colors: ColorMode,
    theme: Theme,
) -> Result<App, SetupError> {
    let Headless {
        preset,
        sets,
        compare,
        lesson,
        reveal,
    } = what;
    let (lesson, scene) = lesson.map_or((None, 0), |(l, k)| (Some(l), k));
    let mut app = App::new(
        preset,
        Options {
            colors,
            theme,
            sets,
            compare,
            lesson,
            scene,
            paused: true,
            ..Options::default()
        },
    );
    if reveal {
        app.reveal_scene();
    }
    run_headless(app, day)
}

/// `app` (made, not started: its worker is made here) run headless to its own day (a
/// scene's, a share string's) or else to `day`, as [`headless`] runs it, paused there.
pub fn run_headless(mut app: App, day: f64) -> Result<App, SetupError> {
    let day = app.run_to.unwrap_or(day);
    let mut worker = app.worker(true, Speed::Max)?;
    worker.handle(super::event::SimCommand::RunTo(day));
    app.run_to = Some(day);
    loop {
        for ev in worker.take_events() {
            app.update(Event::Sim(ev));
        }
        if !worker.is_active() || app.run != RunState::Active {
            break;
        }
        worker.advance();
    }
    for ev in worker.take_events() {
        app.update(Event::Sim(ev));
    }
    app.paused = true;
    app.message = None;
    Ok(app)
}

/// A picture's file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// [`to_svg`]: vector, colours included.
    Svg,
    /// [`to_png`] of the SVG at [`PNG_SCALE`]: pixels, colours included.
    Png,
    /// [`to_text`]: the characters, no colours.
    Text,
}

impl Format {
    /// The format a file's name asks for by its extension, `.svg`, `.png` or `.txt` in any
    /// case; `None` for any other or none.
    pub(crate) fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?;
        [
            ("svg", Format::Svg),
            ("png", Format::Png),
            ("txt", Format::Text),
        ]
        .into_iter()
        .find(|(e, _)| ext.eq_ignore_ascii_case(e))
        .map(|(_, f)| f)
    }
}

/// `buf` as a file of `format`: [`to_svg`], [`to_png`] of it at [`PNG_SCALE`], or
/// [`to_text`]. An error only for a PNG too large to draw (see [`to_png`]).
pub fn encode(buf: &Buffer, theme: Theme, format: Format) -> Result<Vec<u8>, PngError> {
    match format {
        Format::Svg => Ok(to_svg(buf, theme).into_bytes()),
        Format::Png => to_png(&to_svg(buf, theme), PNG_SCALE),
        Format::Text => Ok(to_text(buf).into_bytes()),
    }
}

/// The pixels per SVG unit of [`encode`]'s PNG: 2, a cell of 16.8 × 34 px, text at 28 px,
/// so that a 120×36 screen is 2016 × 1224 px, sharp on a full-HD slide and still so on
/// a 4K one at half width.
pub const PNG_SCALE: f32 = 2.0;

/// Why a PNG was not drawn, and the PNG of an SVG: [`crate::plot::export`]'s, with the
/// embedded fonts (the explorer's text is DejaVu Sans Mono).
pub use crate::plot::export::{ExportError as PngError, PNG_MAX_PIXELS, to_png};

/// The characters of `buf`, one line per row, trailing spaces removed.
pub fn to_text(buf: &Buffer) -> String {
    let a = buf.area;
    let mut out = String::new();
    for y in a.y..a.y + a.height {
        let mut line = String::new();
        let mut x = a.x;
        while x < a.x + a.width {
            let symbol = buf[(x, y)].symbol();
            line.push_str(symbol);
            // A wide character (CJK, emoji) fills the next cell too: that cell is not text.
            let width = crate::plot::text::display_width(symbol).max(1);
            x = x.saturating_add(u16::try_from(width).unwrap_or(u16::MAX));
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// An RGB colour as `#rrggbb`.
pub fn hex((r, g, b): (u8, u8, u8)) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// The RGB of a terminal colour as `#rrggbb` (`default` for the terminal's own).
pub(crate) fn css_color(c: Color, default: &str) -> String {
    match c {
        Color::Rgb(r, g, b) => hex((r, g, b)),
        Color::Indexed(i) => hex(xterm_rgb(i)),
        Color::Reset => default.to_string(),
        named => super::theme::basic16_rgb(named).map_or_else(|| default.to_string(), hex),
    }
}

pub use super::theme::xterm_rgb;

/// The dots of a braille cell (U+2800 + bits), as (column, row) in its 2 × 4 grid.
fn braille_dots(sym: &str) -> Option<Vec<(u8, u8)>> {
    let mut chars = sym.chars();
    let c = chars.next()?;
    if chars.next().is_some() || !('\u{2800}'..='\u{28ff}').contains(&c) {
        return None;
    }
    let bits = u32::from(c) - 0x2800;
    // Unicode's order of the eight dots: 1 2 3 (left, top down), 4 5 6 (right), 7 8 (the
    // bottom row, left and right).
    const DOTS: [(u8, u8); 8] = [
        (0, 0),
        (0, 1),
        (0, 2),
        (1, 0),
        (1, 1),
        (1, 2),
        (0, 3),
        (1, 3),
    ];
    Some(
        DOTS.iter()
            .enumerate()
            .filter(|(k, _)| bits & (1 << k) != 0)
            .map(|(_, d)| *d)
            .collect(),
    )
}

/// `buf` as an SVG, drawn so that it reads in any viewer and font:
/// - each run of cells with one background colour is one rectangle;
/// - the curves (braille cells) are vector strokes: every dot joined to its neighbours in
///   the dot grid, one `<path>` per colour, so a curve is a line at any zoom and needs no
///   braille in the viewer's fonts;
/// - the half block `▀` (the heatmap's two pixels per cell) and the full block are
///   rectangles;
/// - each run of text in one style is one `<text>` stretched to its cells' width
///   (`textLength`), so columns stay aligned whatever monospace font draws it.
///
/// Bold text is bold, dim text is drawn at 60 % opacity, reversed cells swap colours. The
/// terminal's own colours are those of `theme` ([`super::theme::background`],
/// [`super::theme::foreground`]).
pub fn to_svg(buf: &Buffer, theme: Theme) -> String {
    let (background, foreground) = (
        hex(super::theme::background(theme)),
        hex(super::theme::foreground(theme)),
    );
    let (background, foreground) = (background.as_str(), foreground.as_str());
    let (cw, ch) = CELL;
    let a = buf.area;
    let (w, h) = (f64::from(a.width) * cw, f64::from(a.height) * ch);
    let mut out = SvgDocument::new(w, h, SCREEN_FONT);
    let _ = writeln!(
        out,
        "<rect width=\"100%\" height=\"100%\" fill=\"{background}\"/>"
    );
    let colours = |x: u16, y: u16| {
        let c = &buf[(a.x + x, a.y + y)];
        let (mut fg, mut bg) = (css_color(c.fg, foreground), css_color(c.bg, background));
        if c.modifier.contains(Modifier::REVERSED) {
            std::mem::swap(&mut fg, &mut bg);
        }
        (fg, bg)
    };
    // Dots of every curve, by colour, on the whole picture's dot grid.
    let mut dots: std::collections::BTreeMap<String, std::collections::BTreeSet<(u32, u32)>> =
        std::collections::BTreeMap::new();
    let mut shapes = String::new();
    let mut texts = String::new();
    for y in 0..a.height {
        let py = f64::from(y) * ch;
        // Backgrounds, one rectangle per run.
        let mut x = 0;
        while x < a.width {
            let bg = colours(x, y).1;
            let start = x;
            while x < a.width && colours(x, y).1 == bg {
                x += 1;
            }
            if bg != background {
                let _ = writeln!(
                    shapes,
                    "<rect x=\"{:.1}\" y=\"{py:.1}\" width=\"{:.1}\" height=\"{ch}\" fill=\"{bg}\"/>",
                    f64::from(start) * cw,
                    f64::from(x - start) * cw
                );
            }
        }
        // Blocks, curves, and text in runs of one style.
        let mut x = 0;
        while x < a.width {
            let c = &buf[(a.x + x, a.y + y)];
            let px = f64::from(x) * cw;
            let fg = colours(x, y).0;
            let sym = c.symbol();
            if let Some(cell_dots) = braille_dots(sym) {
                let set = dots.entry(fg).or_default();
                for (dx, dy) in cell_dots {
                    set.insert((
                        u32::from(x) * 2 + u32::from(dx),
                        u32::from(y) * 4 + u32::from(dy),
                    ));
                }
                x += 1;
                continue;
            }
            match sym {
                " " | "" => {
                    x += 1;
                    continue;
                }
                "▀" | "█" => {
                    let height = if sym == "▀" { ch / 2.0 } else { ch };
                    let _ = writeln!(
                        shapes,
                        "<rect x=\"{px:.1}\" y=\"{py:.1}\" width=\"{cw}\" height=\"{height:.1}\" fill=\"{fg}\"/>"
                    );
                    x += 1;
                    continue;
                }
                _ => {}
            }
            // A run: cells of text (not blank, not a block, not braille) in this style.
            let style = (fg.clone(), c.modifier);
            let start = x;
            let mut run = String::new();
            while x < a.width {
                let d = &buf[(a.x + x, a.y + y)];
                let s = d.symbol();
                let plain = !matches!(s, "▀" | "█") && braille_dots(s).is_none();
                if !plain || (colours(x, y).0, d.modifier) != style {
                    break;
                }
                run.push_str(s);
                // A wide character (CJK, emoji) fills the next cell too: that cell is not
                // text of the run.
                let width = crate::plot::text::display_width(s).max(1);
                x = x.saturating_add(u16::try_from(width).unwrap_or(1));
            }
            // Trailing blanks are not drawn (nor counted in the run's width).
            let kept = run.trim_end_matches(' ');
            let cells = usize::from(x - start) - (run.len() - kept.len());
            let esc = crate::plot::svg::esc(kept);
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
                texts,
                "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{}\"{bold}{dim} textLength=\"{:.1}\" lengthAdjust=\"spacingAndGlyphs\" xml:space=\"preserve\">{esc}</text>",
                f64::from(start) * cw,
                py + ch * 0.75,
                style.0,
                cells as f64 * cw
            );
        }
    }
    out.push_str("<g shape-rendering=\"crispEdges\">\n");
    out.push_str(&shapes);
    out.push_str("</g>\n");
    // Each dot joined to its right, lower-left, lower and lower-right neighbours: a curve
    // drawn in dots becomes one stroke; a lone dot a round cap.
    let (dw, dh) = (cw / 2.0, ch / 4.0);
    for (colour, set) in &dots {
        let mut d = String::new();
        let at = |(i, j): (u32, u32)| (f64::from(i) * dw + dw / 2.0, f64::from(j) * dh + dh / 2.0);
        for &(i, j) in set {
            let (x0, y0) = at((i, j));
            let mut joined = false;
            let has = |di: i64, dj: i64| {
                let (ni, nj) = (i64::from(i) + di, i64::from(j) + dj);
                ni >= 0 && set.contains(&(ni as u32, nj as u32))
            };
            for (di, dj) in [(1i64, 0i64), (-1, 1), (0, 1), (1, 1)] {
                // A diagonal only where no corner joins the two dots already (a staircase
                // of dots is one line, not a row of triangles).
                if di != 0 && dj != 0 && (has(di, 0) || has(0, dj)) {
                    continue;
                }
                if has(di, dj) {
                    let n = ((i64::from(i) + di) as u32, j + dj as u32);
                    let (x1, y1) = at(n);
                    let _ = write!(d, "M{x0:.1} {y0:.1}L{x1:.1} {y1:.1}");
                    joined = true;
                }
            }
            let isolated = !joined
                && ![(-1i64, 0i64), (1, -1), (0, -1), (-1, -1)]
                    .iter()
                    .any(|&(di, dj)| {
                        let (ni, nj) = (i64::from(i) + di, i64::from(j) + dj);
                        ni >= 0 && nj >= 0 && set.contains(&(ni as u32, nj as u32))
                    });
            if isolated {
                let _ = write!(d, "M{x0:.1} {y0:.1}h0");
            }
        }
        let _ = writeln!(
            out,
            "<path d=\"{d}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.6\" stroke-linecap=\"round\" stroke-linejoin=\"round\"/>"
        );
    }
    out.push_str(&texts);
    out.finish()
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
            svg.contains("font-weight=\"bold\" opacity=\"0.6\" textLength=\"8.4\""),
            "{svg}"
        );
        assert_eq!(to_text(&buf), "▀<a\n");
    }

    /// A wide character fills two cells and is written once; what XML does not allow is
    /// replaced, so the SVG (and the PNG drawn from it) is well formed.
    #[test]
    fn wide_characters_and_non_xml_characters_make_good_files() {
        let mut buf = Buffer::empty(Rect::new(0, 0, 10, 1));
        buf.set_string(0, 0, "培养🧫a\u{FFFE}", Style::new());
        assert_eq!(to_text(&buf), "培养🧫a\u{FFFE}\n");
        assert_eq!(
            crate::plot::text::display_width(to_text(&buf).trim_end()),
            8
        );
        let svg = to_svg(&buf, Theme::Dark);
        assert!(svg.contains(">培养🧫a\u{FFFD}</text>"), "{svg}");
        assert!(!svg.contains('\u{FFFE}'));
        #[cfg(feature = "png")]
        to_png(&svg, 1.0).expect("a well-formed SVG");
    }

    #[test]
    fn text_is_drawn_in_runs_and_curves_as_strokes() {
        let mut buf = Buffer::empty(Rect::new(0, 0, 8, 1));
        for (x, ch) in "φ_n 0.5".chars().enumerate() {
            buf[(x as u16, 0)].set_symbol(&ch.to_string());
        }
        // ⣀ (dots 7 and 8: the bottom row) next to ⠉ (dots 1 and 4: the top row).
        buf[(7, 0)]
            .set_symbol("\u{28c0}")
            .set_fg(Color::Rgb(255, 0, 0));
        let svg = to_svg(&buf, Theme::Dark);
        // One text element for the run, as wide as its 7 cells.
        assert_eq!(svg.matches("<text").count(), 1, "{svg}");
        assert!(svg.contains("textLength=\"58.8\""), "{svg}");
        assert!(svg.contains(">φ_n 0.5</text>"), "{svg}");
        // No braille character is left: the two bottom dots are one stroke.
        assert!(!svg.contains('\u{28c0}'), "{svg}");
        assert!(svg.contains("stroke=\"#ff0000\""), "{svg}");
        assert_eq!(svg.matches("<path").count(), 1, "{svg}");
        assert_eq!(braille_dots("\u{28c0}"), Some(vec![(0, 3), (1, 3)]));
        assert_eq!(braille_dots("\u{2809}"), Some(vec![(0, 0), (1, 0)]));
        assert_eq!(braille_dots("a"), None);
    }

    #[test]
    fn formats_are_known_by_their_extension_in_any_case() {
        let f = |p: &str| Format::from_path(Path::new(p));
        assert_eq!(f("a/b.svg"), Some(Format::Svg));
        assert_eq!(f("b.PNG"), Some(Format::Png));
        assert_eq!(f("b.Txt"), Some(Format::Text));
        assert_eq!(f("b.png.gz"), None);
        assert_eq!(f("png"), None);
        assert_eq!(f("b."), None);
    }

    /// The pixmap of a PNG.
    #[cfg(feature = "png")]
    fn decode(png: &[u8]) -> resvg::tiny_skia::Pixmap {
        resvg::tiny_skia::Pixmap::decode_png(png).expect("a PNG")
    }

    /// The RGB of the pixels of `pixmap` in the SVG units' rectangle `x0..x1` × `y0..y1`
    /// at `scale`.
    #[cfg(feature = "png")]
    fn pixels_in(
        pixmap: &resvg::tiny_skia::Pixmap,
        scale: f64,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
    ) -> Vec<(u8, u8, u8)> {
        let mut out = Vec::new();
        for y in (y0 * scale) as u32..(y1 * scale) as u32 {
            for x in (x0 * scale) as u32..(x1 * scale) as u32 {
                let p = pixmap.pixel(x, y).expect("inside");
                out.push((p.red(), p.green(), p.blue()));
            }
        }
        out
    }

    /// A header line of text above a braille curve.
    #[cfg(feature = "png")]
    fn screen() -> Buffer {
        let mut buf = Buffer::empty(Rect::new(0, 0, 12, 3));
        for (x, ch) in "ξ φ ≥ · → 1".chars().enumerate() {
            buf[(x as u16, 0)]
                .set_symbol(&ch.to_string())
                .set_fg(Color::Rgb(250, 200, 40));
        }
        for x in 0..12 {
            buf[(x, 2)]
                .set_symbol("\u{28c0}")
                .set_fg(Color::Rgb(0, 200, 255));
        }
        buf
    }

    #[cfg(feature = "png")]
    #[test]
    fn a_png_is_the_screen_at_its_scale_the_same_every_time() {
        let buf = screen();
        let png = encode(&buf, Theme::Dark, Format::Png).unwrap();
        let pixmap = decode(&png);
        // 12 × 3 cells of 8.4 × 17 units, at 2 px a unit.
        assert_eq!((pixmap.width(), pixmap.height()), (202, 102));
        assert_eq!(encode(&buf, Theme::Dark, Format::Png).unwrap(), png);
        let svg = to_svg(&buf, Theme::Dark);
        let big = decode(&to_png(&svg, 3.0).unwrap());
        assert_eq!((big.width(), big.height()), (302, 153));
        // The background is the theme's, the text and the curve are drawn in theirs.
        let (cw, ch) = CELL;
        let header = pixels_in(&pixmap, 2.0, (0.0, 12.0 * cw), (0.0, ch));
        let bg = super::super::theme::background(Theme::Dark);
        assert_eq!(header[0], bg);
        let text = header.iter().filter(|&&p| p == (250, 200, 40)).count();
        assert!(text > 100, "{text} text pixels");
        let strip = pixels_in(&pixmap, 2.0, (0.0, 12.0 * cw), (2.0 * ch, 3.0 * ch));
        let curve = strip.iter().filter(|&&p| p == (0, 200, 255)).count();
        assert!(curve > 100, "{curve} curve pixels");
        // Neither colour strays into the other's row, nor into the empty one between.
        assert!(!strip.contains(&(250, 200, 40)) && !header.contains(&(0, 200, 255)));
        let middle = pixels_in(&pixmap, 2.0, (0.0, 12.0 * cw), (ch, 2.0 * ch));
        assert!(middle.iter().all(|&p| p == bg));
        assert!(to_png("<svg", 2.0).is_err());
        assert!(to_png(&svg, 0.0).is_err());
        assert!(matches!(
            to_png(&svg, 1e4).unwrap_err(),
            PngError::TooLarge { .. }
        ));
    }

    /// A glyph of `text` (one character), regular or bold, as the pixels of a 20 × 20
    /// picture at scale 2.
    #[cfg(feature = "png")]
    fn glyph(text: &str, bold: bool) -> Vec<u8> {
        let weight = if bold { " font-weight=\"bold\"" } else { "" };
        let svg = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"20\" height=\"20\" font-family=\"Menlo, monospace\" font-size=\"14\"><text x=\"2\" y=\"15\"{weight}>{text}</text></svg>"
        );
        decode(&to_png(&svg, 2.0).unwrap()).data().to_vec()
    }

    /// The embedded fonts draw the explorer's characters (whatever the family asked for),
    /// none as the missing glyph's box.
    #[cfg(feature = "png")]
    #[test]
    fn the_embedded_font_has_the_explorers_characters() {
        for bold in [false, true] {
            // An unassigned code point: the font's missing glyph.
            let missing = glyph("\u{0378}", bold);
            let blank = glyph(" ", bold);
            for c in ["ξ", "φ", "≥", "·", "→", "←", "‖", "▸", "₂", "a"] {
                let g = glyph(c, bold);
                assert!(g != blank && g != missing, "{c} (bold: {bold})");
            }
        }
        assert_ne!(glyph("a", false), glyph("a", true));
    }
}
