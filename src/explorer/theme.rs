//! Colours for truecolour, 256-colour and `NO_COLOR` terminals.

use ratatui::style::{Color, Modifier, Style};

/// What the terminal can show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorMode {
    /// 24-bit RGB.
    TrueColor,
    /// The xterm 256-colour palette.
    Ansi256,
    /// The 16 basic colours (the Linux console, `screen`): palette indices 0–15, which such a
    /// terminal shows as its own colours instead of approximating the 256-colour cube.
    Ansi16,
    /// No colours at all (`NO_COLOR`): glyphs and bold/reverse only.
    NoColor,
}

/// The colour depth asked for with `explore --colors` (instead of the environment's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum ColorDepth {
    /// The 16 basic colours.
    #[cfg_attr(feature = "cli", value(name = "16"))]
    Basic16,
    /// The xterm 256-colour palette.
    #[cfg_attr(feature = "cli", value(name = "256"))]
    Ansi256,
    /// 24-bit RGB.
    #[cfg_attr(feature = "cli", value(name = "truecolor"))]
    TrueColor,
}

impl From<ColorDepth> for ColorMode {
    fn from(d: ColorDepth) -> Self {
        match d {
            ColorDepth::Basic16 => ColorMode::Ansi16,
            ColorDepth::Ansi256 => ColorMode::Ansi256,
            ColorDepth::TrueColor => ColorMode::TrueColor,
        }
    }
}

impl ColorMode {
    /// From the environment: `NO_COLOR` (any non-empty value) or `TERM=dumb` wins, then
    /// `COLORTERM=truecolor|24bit`, then 16 colours where `TERM` names a terminal of 16
    /// (`linux`, `screen` and `tmux` without `256color`, `vt100`, `ansi`), else 256 colours.
    pub fn detect() -> Self {
        Self::from_env(
            std::env::var("TERM").ok().as_deref(),
            std::env::var("NO_COLOR").ok().as_deref(),
            std::env::var("COLORTERM").ok().as_deref(),
        )
    }

    /// [`ColorMode::detect`] on given values.
    pub fn from_env(term: Option<&str>, no_color: Option<&str>, colorterm: Option<&str>) -> Self {
        if term == Some("dumb") || no_color.is_some_and(|v| !v.is_empty()) {
            ColorMode::NoColor
        } else if colorterm.is_some_and(|v| {
            let v = v.to_ascii_lowercase();
            v == "truecolor" || v == "24bit"
        }) {
            ColorMode::TrueColor
        } else if term.is_some_and(|t| {
            let base = t.split(['-', '.']).next().unwrap_or(t);
            matches!(
                base,
                "linux" | "screen" | "tmux" | "vt100" | "vt220" | "ansi"
            ) && !t.contains("256color")
                && !t.contains("direct")
        }) {
            ColorMode::Ansi16
        } else {
            ColorMode::Ansi256
        }
    }

    /// True when colours may be used.
    pub fn has_color(self) -> bool {
        self != ColorMode::NoColor
    }

    /// An RGB colour in this mode (`Color::Reset` without colours).
    pub fn rgb(self, (r, g, b): (u8, u8, u8)) -> Color {
        match self {
            ColorMode::TrueColor => Color::Rgb(r, g, b),
            ColorMode::Ansi256 => Color::Indexed(xterm256(r, g, b)),
            ColorMode::Ansi16 => BASIC16[ansi16(r, g, b)].1,
            ColorMode::NoColor => Color::Reset,
        }
    }
}

/// The terminal's background: the colours of text are chosen to read on it (`--theme`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Theme {
    /// Light text on a dark background (the default).
    Dark,
    /// Dark text on a light background: every text colour is darkened to read on white.
    Light,
    /// For a projector: the explorer paints its own black background, every text at 7:1 or
    /// more (WCAG AAA), borders and labels near white, curves drawn heavier (half-block
    /// pixels instead of braille dots).
    Projector,
}

impl Theme {
    /// From `COLORFGBG` ("fg;bg", as rxvt, Konsole and others set it): a light background
    /// (7 or 9..=15) gives [`Theme::Light`]; otherwise, or unset, [`Theme::Dark`].
    pub fn detect() -> Self {
        Self::from_colorfgbg(std::env::var("COLORFGBG").ok().as_deref())
    }

    /// [`Theme::detect`] on a given value.
    pub fn from_colorfgbg(value: Option<&str>) -> Self {
        match value
            .and_then(|v| v.rsplit(';').next())
            .and_then(|bg| bg.trim().parse::<u8>().ok())
        {
            Some(7 | 9..=15) => Theme::Light,
            _ => Theme::Dark,
        }
    }

    /// The other one.
    pub fn toggled(self) -> Self {
        match self {
            Theme::Dark => Theme::Light,
            Theme::Light => Theme::Projector,
            Theme::Projector => Theme::Dark,
        }
    }

    /// The least contrast every text reaches on this theme's background.
    pub fn min_contrast(self) -> f64 {
        match self {
            Theme::Projector => PROJECTOR_CONTRAST,
            _ => MIN_CONTRAST,
        }
    }
}

/// `change(k)` for the least k in [0, 1] whose contrast against `bg` reaches `least`
/// (`change(0)` is the colour itself; the contrast grows with k), by bisection: 16
/// halvings, well under one step of 255.
fn least_change(
    bg: (u8, u8, u8),
    least: f64,
    change: impl Fn(f64) -> (u8, u8, u8),
) -> (u8, u8, u8) {
    if contrast(change(0.0), bg) >= least {
        return change(0.0);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..16 {
        let mid = 0.5 * (lo + hi);
        if contrast(change(mid), bg) >= least {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    change(hi)
}

/// The least contrast of any text on the projector theme: WCAG's AAA level.
pub const PROJECTOR_CONTRAST: f64 = 7.0;

/// What the explorer draws with: the terminal's colour depth and its theme.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Palette {
    /// The colour depth.
    pub mode: ColorMode,
    /// Dark or light background.
    pub theme: Theme,
}

impl Palette {
    /// A palette of `mode` on `theme`.
    pub fn new(mode: ColorMode, theme: Theme) -> Self {
        Self { mode, theme }
    }

    /// True when colours may be used.
    pub fn has_color(self) -> bool {
        self.mode.has_color()
    }

    /// An RGB fill colour (the heatmap's pixels, swatches): the same on either theme.
    pub fn rgb(self, rgb: (u8, u8, u8)) -> Color {
        self.mode.rgb(rgb)
    }

    /// A text colour: `rgb` on a dark background; on a light one, darkened (its hue kept)
    /// until it reads at [`MIN_CONTRAST`] against [`background`] (yellow hints and curves
    /// stay readable on white); on the projector's black, lightened until it reads at
    /// [`PROJECTOR_CONTRAST`].
    pub fn text_rgb(self, (r, g, b): (u8, u8, u8)) -> (u8, u8, u8) {
        let bg = background(self.theme);
        match self.theme {
            Theme::Dark => (r, g, b),
            // Darkening only raises the contrast on a light background.
            Theme::Light => least_change(bg, MIN_CONTRAST, |k| {
                let d = |v: u8| (f64::from(v) * (1.0 - k)).round() as u8;
                (d(r), d(g), d(b))
            }),
            // Lightening towards white only raises it on black.
            Theme::Projector => least_change(bg, PROJECTOR_CONTRAST, |k| {
                let m = |v: u8| (f64::from(v) + (255.0 - f64::from(v)) * k).round() as u8;
                (m(r), m(g), m(b))
            }),
        }
    }

    /// Every colour text is drawn in, by what it is, as [`Palette::fg`] draws it: what the
    /// contrast test reads (`rows` of a highlighted list are drawn on
    /// [`Palette::selected`]'s background, the rest on [`background`]).
    pub fn text_colours(self) -> Vec<(&'static str, (u8, u8, u8))> {
        let mut v = vec![
            ("text", foreground(self.theme)),
            ("dim", self.text_rgb(DIM_RGB[self.theme as usize])),
            ("cursor", self.text_rgb(CURSOR_RGB[self.theme as usize])),
            ("error", self.text_rgb(ERROR_RGB)),
            ("key", self.text_rgb(KEY_RGB)),
            ("warning", self.text_rgb(WARNING_RGB)),
            ("border and titles", BORDER_RGB[self.theme as usize]),
        ];
        let names = ["φ_n", "φ_v", "φ_q", "φ_ECM", "c", "p", "r/r̄"];
        for (name, rgb) in names.into_iter().zip(SERIES_RGB) {
            v.push((name, self.text_rgb(rgb)));
        }
        v
    }

    /// A foreground style, plain without colours.
    pub fn fg(self, rgb: (u8, u8, u8)) -> Style {
        if self.has_color() {
            Style::new().fg(self.rgb(self.text_rgb(rgb)))
        } else {
            Style::new()
        }
    }

    /// Style of secondary text.
    pub fn dim(self) -> Style {
        if self.has_color() {
            self.fg(DIM_RGB[self.theme as usize])
        } else {
            Style::new().add_modifier(Modifier::DIM)
        }
    }

    /// Style of the time cursor: a line on the charts, a mark on the heatmap's axis.
    pub fn cursor(self) -> Style {
        if self.has_color() {
            self.fg(CURSOR_RGB[self.theme as usize])
        } else {
            Style::new().add_modifier(Modifier::BOLD)
        }
    }

    /// Style of errors.
    pub fn error(self) -> Style {
        if self.has_color() {
            self.fg(ERROR_RGB).add_modifier(Modifier::BOLD)
        } else {
            Style::new().add_modifier(Modifier::BOLD)
        }
    }

    /// Style of key names in hints.
    pub fn key(self) -> Style {
        if self.has_color() {
            self.fg(KEY_RGB).add_modifier(Modifier::BOLD)
        } else {
            Style::new().add_modifier(Modifier::BOLD)
        }
    }

    /// Style of a highlighted list row.
    pub fn selected(self) -> Style {
        if self.has_color() {
            Style::new()
                .bg(self.rgb(SELECTED_RGB[self.theme as usize]))
                .add_modifier(Modifier::BOLD)
        } else {
            Style::new().add_modifier(Modifier::REVERSED)
        }
    }

    /// How curves are drawn: braille dots, or on a projector heavier half-block pixels.
    pub fn curve_marker(self) -> ratatui::symbols::Marker {
        if self.theme == Theme::Projector {
            ratatui::symbols::Marker::HalfBlock
        } else {
            ratatui::symbols::Marker::Braille
        }
    }

    /// The background the explorer paints itself (the projector's black), if any: other
    /// themes draw on the terminal's own.
    pub fn painted_background(self) -> Option<Color> {
        (self.theme == Theme::Projector && self.has_color())
            .then(|| self.rgb(background(Theme::Projector)))
    }

    /// Style of panel borders.
    pub fn border(self) -> Style {
        if self.has_color() {
            Style::new().fg(self.rgb(BORDER_RGB[self.theme as usize]))
        } else {
            Style::new()
        }
    }
}

/// The least contrast (WCAG 2's ratio of relative luminances) of any text against its
/// background, in either theme: the AA level for normal text.
pub const MIN_CONTRAST: f64 = 4.5;

/// The background each theme is drawn for: what the pictures (`x`, `snapshot`) fill, and
/// the colour of a usual dark or light terminal.
pub fn background(theme: Theme) -> (u8, u8, u8) {
    match theme {
        Theme::Dark => (0x1c, 0x1c, 0x24),
        Theme::Light => (0xfb, 0xfb, 0xf8),
        Theme::Projector => (0, 0, 0),
    }
}

/// The terminal's own text colour in each theme, as the pictures draw it.
pub fn foreground(theme: Theme) -> (u8, u8, u8) {
    match theme {
        Theme::Dark => (0xd0, 0xd0, 0xd0),
        Theme::Light => (0x20, 0x20, 0x20),
        Theme::Projector => (0xff, 0xff, 0xff),
    }
}

/// Secondary text, by theme (dark, light, projector): 5.4:1, 5.3:1 and 11.3:1.
const DIM_RGB: [(u8, u8, u8); 3] = [(145, 145, 145), (105, 105, 105), (190, 190, 190)];
/// The time cursor, by theme.
const CURSOR_RGB: [(u8, u8, u8); 3] = [(230, 230, 230), (30, 30, 30), (255, 255, 255)];
/// Panel borders and their titles, by theme (dark, light, projector): 5.1:1, 5.6:1 and
/// 12.1:1 (they were 2.9:1 and 2.8:1).
const BORDER_RGB: [(u8, u8, u8); 3] = [(140, 140, 160), (100, 100, 115), (195, 195, 215)];
/// A highlighted list row's background, by theme.
const SELECTED_RGB: [(u8, u8, u8); 3] = [(60, 60, 100), (200, 200, 235), (40, 40, 110)];
/// Errors.
const ERROR_RGB: (u8, u8, u8) = (255, 95, 95);
/// Key names in hints.
const KEY_RGB: (u8, u8, u8) = (255, 215, 95);
/// Warnings (outside the small-strain model).
pub const WARNING_RGB: (u8, u8, u8) = (240, 200, 80);

/// The relative luminance of an sRGB colour (WCAG 2).
pub fn luminance((r, g, b): (u8, u8, u8)) -> f64 {
    let lin = |v: u8| {
        let c = f64::from(v) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b)
}

/// WCAG 2's contrast ratio of two colours, from 1 (the same) to 21 (black on white).
pub fn contrast(a: (u8, u8, u8), b: (u8, u8, u8)) -> f64 {
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// The 16 basic colours as xterm draws them by default, with ratatui's name for each
/// (crossterm sends them as palette indices 0–15).
pub(crate) const BASIC16: [((u8, u8, u8), Color); 16] = [
    ((0, 0, 0), Color::Black),
    ((205, 0, 0), Color::Red),
    ((0, 205, 0), Color::Green),
    ((205, 205, 0), Color::Yellow),
    ((0, 0, 238), Color::Blue),
    ((205, 0, 205), Color::Magenta),
    ((0, 205, 205), Color::Cyan),
    ((229, 229, 229), Color::Gray),
    ((127, 127, 127), Color::DarkGray),
    ((255, 0, 0), Color::LightRed),
    ((0, 255, 0), Color::LightGreen),
    ((255, 255, 0), Color::LightYellow),
    ((92, 92, 255), Color::LightBlue),
    ((255, 0, 255), Color::LightMagenta),
    ((0, 255, 255), Color::LightCyan),
    ((255, 255, 255), Color::White),
];

/// The RGB xterm draws a basic colour with (`None` for any other colour).
pub fn basic16_rgb(c: Color) -> Option<(u8, u8, u8)> {
    BASIC16.iter().find(|(_, b)| *b == c).map(|(rgb, _)| *rgb)
}

/// The index (0–15) of the basic colour nearest `(r, g, b)`, as xterm draws the 16.
pub fn ansi16(r: u8, g: u8, b: u8) -> usize {
    let d = |(x, y, z): (u8, u8, u8)| {
        let sq = |a: u8, b: u8| (i32::from(a) - i32::from(b)).pow(2);
        sq(x, r) + sq(y, g) + sq(z, b)
    };
    (0..16).min_by_key(|&i| d(BASIC16[i].0)).unwrap_or(0)
}

/// The nearest xterm-256 colour (6×6×6 cube or grey ramp).
pub fn xterm256(r: u8, g: u8, b: u8) -> u8 {
    const LEVELS: [u8; 6] = [0, 95, 135, 175, 215, 255];
    let cube = |v: u8| -> u8 {
        let mut best = 0;
        for (i, l) in LEVELS.iter().enumerate() {
            if (i32::from(*l) - i32::from(v)).abs() < (i32::from(LEVELS[best]) - i32::from(v)).abs()
            {
                best = i;
            }
        }
        best as u8
    };
    let (ci, cj, ck) = (cube(r), cube(g), cube(b));
    let cube_rgb = (
        LEVELS[ci as usize],
        LEVELS[cj as usize],
        LEVELS[ck as usize],
    );
    let dist = |a: (u8, u8, u8)| {
        let d = |x: u8, y: u8| (i32::from(x) - i32::from(y)).pow(2);
        d(a.0, r) + d(a.1, g) + d(a.2, b)
    };
    let avg = (u32::from(r) + u32::from(g) + u32::from(b)) / 3;
    let grey_i = (avg.saturating_sub(3) / 10).min(23) as u8;
    let grey_v = 8 + 10 * grey_i;
    if dist((grey_v, grey_v, grey_v)) < dist(cube_rgb) {
        232 + grey_i
    } else {
        16 + 36 * ci + 6 * cj + ck
    }
}

/// Colours of the probe curves (φ_n, φ_v, φ_q, φ_ECM, c, p, r/r̄). The four fractions are
/// Okabe and Ito's colour-blind-safe orange, sky blue, bluish green and reddish purple
/// (under deuteranopia or protanopia they stay apart, where red, green and yellow all
/// turn yellow), with the paper's line styles as a second cue where they share an axis.
pub const SERIES_RGB: [(u8, u8, u8); 7] = [
    (230, 159, 0),
    (86, 180, 233),
    (0, 158, 115),
    (204, 121, 167),
    (240, 228, 66),
    (120, 150, 255),
    (210, 210, 210),
];

/// ξ = 1 (isotropic): an anisotropic share of 0.
pub const ISOTROPIC_RGB: (u8, u8, u8) = (60, 120, 200);
/// ξ = 0 (anisotropic): an anisotropic share of 1.
pub const ANISOTROPIC_RGB: (u8, u8, u8) = (240, 140, 40);
/// An anisotropic share of ½: a light grey between the two, so that a node whose switch
/// flips back and forth stands apart from both.
pub const HALF_SHARE_RGB: (u8, u8, u8) = (205, 200, 190);

/// The colour of an anisotropic time share `t` in [0, 1]: [`ISOTROPIC_RGB`] at 0,
/// [`HALF_SHARE_RGB`] at ½, [`ANISOTROPIC_RGB`] at 1, linear between.
pub fn share_rgb(t: f32) -> (u8, u8, u8) {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (a, b, f) = if t < 0.5 {
        (ISOTROPIC_RGB, HALF_SHARE_RGB, t * 2.0)
    } else {
        (HALF_SHARE_RGB, ANISOTROPIC_RGB, t * 2.0 - 1.0)
    };
    let lerp = |a: u8, b: u8| (f32::from(a) + (f32::from(b) - f32::from(a)) * f).round() as u8;
    (lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// The glyphs of anisotropic shares without colours: isotropic throughout, mostly
/// isotropic (share below ½), mostly anisotropic, anisotropic throughout.
pub const SHARE_RAMP: [&str; 4] = ["█", "▓", "▒", "░"];

/// The glyph of an anisotropic share `t` in [0, 1] ([`SHARE_RAMP`]; within 10⁻³ of 0 or 1
/// counts as throughout).
pub fn share_glyph(t: f32) -> &'static str {
    let t = if t.is_finite() { t } else { 0.0 };
    if t <= 1e-3 {
        SHARE_RAMP[0]
    } else if t >= 1.0 - 1e-3 {
        SHARE_RAMP[3]
    } else if t < 0.5 {
        SHARE_RAMP[1]
    } else {
        SHARE_RAMP[2]
    }
}

/// The colour map of the heatmaps is the figures' viridis, and so is its 256-colour form.
pub use crate::plot::colour::{viridis, viridis_256};

/// A diverging map for signed values (Moreland's cool–warm): blue at 0, a light grey at
/// ½ (the value 0), red at 1.
pub fn diverging(t: f32) -> (u8, u8, u8) {
    const ENDS: [(u8, u8, u8); 3] = [(59, 76, 192), (221, 221, 221), (180, 4, 38)];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let (a, b, f) = if t < 0.5 {
        (ENDS[0], ENDS[1], t * 2.0)
    } else {
        (ENDS[1], ENDS[2], t * 2.0 - 1.0)
    };
    let lerp = |a: u8, b: u8| (f32::from(a) + (f32::from(b) - f32::from(a)) * f).round() as u8;
    (lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// The glyph ramp for colourless heatmaps, lowest first.
pub const RAMP: [&str; 5] = [" ", "░", "▒", "▓", "█"];

/// The ramp glyph at `t` in [0, 1].
pub fn ramp(t: f32) -> &'static str {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    RAMP[((t * RAMP.len() as f32) as usize).min(RAMP.len() - 1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn env_detection() {
        assert_eq!(
            ColorMode::from_env(None, Some("1"), Some("truecolor")),
            ColorMode::NoColor
        );
        assert_eq!(
            ColorMode::from_env(None, Some(""), Some("truecolor")),
            ColorMode::TrueColor
        );
        assert_eq!(
            ColorMode::from_env(None, None, Some("24bit")),
            ColorMode::TrueColor
        );
        assert_eq!(ColorMode::from_env(None, None, None), ColorMode::Ansi256);
        // A dumb terminal gets no colour escapes, whatever else says.
        assert_eq!(
            ColorMode::from_env(Some("dumb"), None, Some("truecolor")),
            ColorMode::NoColor
        );
        // The Linux console and screen get the 16 basic colours; their 256-colour
        // variants and xterm 256.
        for (term, mode) in [
            ("linux", ColorMode::Ansi16),
            ("screen", ColorMode::Ansi16),
            ("screen.xterm-new", ColorMode::Ansi16),
            ("tmux", ColorMode::Ansi16),
            ("vt100", ColorMode::Ansi16),
            ("screen-256color", ColorMode::Ansi256),
            ("tmux-256color", ColorMode::Ansi256),
            ("xterm-256color", ColorMode::Ansi256),
            ("xterm", ColorMode::Ansi256),
        ] {
            assert_eq!(ColorMode::from_env(Some(term), None, None), mode, "{term}");
        }
        // COLORTERM says what the terminal emulator can do, whatever TERM a multiplexer set.
        assert_eq!(
            ColorMode::from_env(Some("screen"), None, Some("truecolor")),
            ColorMode::TrueColor
        );
    }

    /// Every text colour reads at 4.5:1 or more against its background, in both themes
    /// (the dark theme's borders, titles and dim labels were 2.9:1 and 4.4:1, the light
    /// theme's titles 2.8:1).
    #[test]
    fn every_text_colour_reads_at_the_least_contrast_in_both_themes() {
        assert!((contrast((0, 0, 0), (255, 255, 255)) - 21.0).abs() < 1e-9);
        for theme in [Theme::Dark, Theme::Light, Theme::Projector] {
            let p = Palette::new(ColorMode::TrueColor, theme);
            let bg = background(theme);
            let least = theme.min_contrast();
            for (what, rgb) in p.text_colours() {
                let c = contrast(rgb, bg);
                assert!(c >= least, "{theme:?} {what} {rgb:?}: {c:.2}:1");
            }
            let row = contrast(foreground(theme), SELECTED_RGB[theme as usize]);
            assert!(row >= least, "{theme:?} selected row: {row:.2}:1");
        }
        const { assert!(PROJECTOR_CONTRAST > MIN_CONTRAST) };
    }

    #[test]
    fn sixteen_colours_are_the_basic_codes_nearest_the_colour() {
        assert_eq!(ColorMode::Ansi16.rgb((0, 0, 0)), Color::Black);
        assert_eq!(ColorMode::Ansi16.rgb((250, 250, 250)), Color::White);
        assert_eq!(ColorMode::Ansi16.rgb((255, 95, 95)), Color::LightRed);
        assert_eq!(ColorMode::Ansi16.rgb((130, 130, 130)), Color::DarkGray);
        // Every colour maps to one of the 16 basic ones.
        for rgb in [(68, 1, 84), (253, 231, 37), (33, 145, 140), (100, 100, 120)] {
            let c = ColorMode::Ansi16.rgb(rgb);
            assert!(BASIC16.iter().any(|(_, b)| *b == c), "{rgb:?} → {c:?}");
        }
    }

    #[test]
    fn palette_ends() {
        assert_eq!(xterm256(0, 0, 0), 16);
        assert_eq!(xterm256(255, 255, 255), 231);
        assert_eq!(xterm256(255, 0, 0), 196);
        assert_eq!(viridis(0.0), (68, 1, 84));
        assert_eq!(viridis(1.0), (253, 231, 37));
        assert_eq!(ramp(0.0), " ");
        assert_eq!(ramp(1.0), "█");
    }

    #[test]
    fn colorfgbg_names_the_background_and_light_text_is_darkened() {
        assert_eq!(Theme::from_colorfgbg(None), Theme::Dark);
        assert_eq!(Theme::from_colorfgbg(Some("15;0")), Theme::Dark);
        assert_eq!(Theme::from_colorfgbg(Some("0;15")), Theme::Light);
        assert_eq!(Theme::from_colorfgbg(Some("0;default;7")), Theme::Light);
        assert_eq!(Theme::from_colorfgbg(Some("garbage")), Theme::Dark);
        let light = Palette::new(ColorMode::TrueColor, Theme::Light);
        // The key hints' yellow and every curve colour read on white, darkened no further
        // than they must be.
        for rgb in SERIES_RGB.iter().chain(&[KEY_RGB]) {
            let t = light.text_rgb(*rgb);
            let c = contrast(t, background(Theme::Light));
            assert!(
                (MIN_CONTRAST..MIN_CONTRAST + 0.3).contains(&c),
                "{rgb:?} → {t:?}: {c:.2}"
            );
        }
        // Dark text is left alone, and the dark theme changes nothing.
        assert_eq!(light.text_rgb((60, 60, 60)), (60, 60, 60));
        let dark = Palette::new(ColorMode::TrueColor, Theme::Dark);
        assert_eq!(dark.text_rgb((255, 215, 95)), (255, 215, 95));
    }

    #[test]
    fn the_256_colour_viridis_only_grows_in_luminance() {
        let lum = |i: u8| {
            let (r, g, b) = crate::explorer::picture::xterm_rgb(i);
            0.2126 * f64::from(r) + 0.7152 * f64::from(g) + 0.0722 * f64::from(b)
        };
        let mut last = -1.0;
        for k in 0..=200 {
            let l = lum(viridis_256(k as f32 / 200.0));
            assert!(l >= last, "t = {}: {l} after {last}", k as f32 / 200.0);
            last = l;
        }
        // The nearest-colour conversion of the same map does not (the band it fixes).
        let nearest: Vec<f64> = (0..=24)
            .map(|k| {
                let (r, g, b) = viridis(k as f32 / 24.0);
                lum(xterm256(r, g, b))
            })
            .collect();
        assert!(nearest.windows(2).any(|w| w[1] < w[0]));
    }
}
