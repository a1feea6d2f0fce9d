//! Colours for truecolour, 256-colour and `NO_COLOR` terminals.

use ratatui::style::{Color, Modifier, Style};

/// What the terminal can show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorMode {
    /// 24-bit RGB.
    TrueColor,
    /// The xterm 256-colour palette.
    Ansi256,
    /// The 16 basic colours (the Linux console, `screen`): named colours, written as SGR
    /// 30–37 / 90–97 ([`super::sgr::Basic16`]), which such a terminal shows as its own
    /// colours; every text colour is one of them chosen to read on its background
    /// ([`Palette::text`]), every heatmap ramp one of its own ([`Ramp::basic16`]).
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
    pub(crate) fn from_env(
        term: Option<&str>,
        no_color: Option<&str>,
        colorterm: Option<&str>,
    ) -> Self {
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
    pub(crate) fn has_color(self) -> bool {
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
    pub(crate) fn from_colorfgbg(value: Option<&str>) -> Self {
        match value
            .and_then(|v| v.rsplit(';').next())
            .and_then(|bg| bg.trim().parse::<u8>().ok())
        {
            Some(7 | 9..=15) => Theme::Light,
            _ => Theme::Dark,
        }
    }

    /// The other one.
    pub(crate) fn toggled(self) -> Self {
        match self {
            Theme::Dark => Theme::Light,
            Theme::Light => Theme::Projector,
            Theme::Projector => Theme::Dark,
        }
    }

    /// The least contrast every text reaches on this theme's background.
    pub(crate) fn min_contrast(self) -> f64 {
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
    pub(crate) fn has_color(self) -> bool {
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

    /// Every colour text is drawn in, by what it is, as the terminal shows it in this
    /// palette's mode (the RGB of what is written: [`shown`]): what the contrast test reads
    /// against [`Palette::background_rgb`]. "text" is the body text: the terminal's own
    /// foreground ([`Palette::foreground_rgb`]).
    pub fn text_colours(self) -> Vec<(&'static str, (u8, u8, u8))> {
        let t = self.theme as usize;
        let mut v = vec![
            ("text", self.foreground_rgb()),
            ("dim", self.text_shown(DIM_RGB[t])),
            ("cursor", self.text_shown(CURSOR_RGB[t])),
            ("error", self.text_shown(ERROR_RGB)),
            ("key", self.text_shown(KEY_RGB)),
            ("warning", self.text_shown(WARNING_RGB)),
            ("border and titles", self.text_shown(BORDER_RGB[t])),
        ];
        let names = ["φ_n", "φ_v", "φ_q", "φ_ECM", "c", "p", "r/r̄"];
        for (name, rgb) in names.into_iter().zip(SERIES_RGB) {
            v.push((name, self.text_shown(rgb)));
        }
        v.push(("aniso", self.text_shown(ANISOTROPIC_RGB)));
        for (name, rgb) in RUN_STATE_RGB {
            v.push((name, self.text_shown(rgb)));
        }
        v
    }

    /// The RGB the terminal shows for text of colour `rgb` ([`Palette::text`]).
    fn text_shown(self, rgb: (u8, u8, u8)) -> (u8, u8, u8) {
        shown(self.text(rgb), self.foreground_rgb())
    }

    /// The colour text of `rgb` is written in: on truecolour [`Palette::text_rgb`]; on 256
    /// colours the nearest entry of the palette's cube and grey ramp that reads at the
    /// theme's least contrast against the background as written
    /// ([`Palette::background_rgb`]); on 16 colours the basic colour chosen for what the
    /// colour is (the curves, keys, errors, dim text: each kept apart from the others
    /// where the 16 allow, φ_n and c in different hues), else the nearest that reads;
    /// without colours the terminal's own.
    pub fn text(self, rgb: (u8, u8, u8)) -> Color {
        let least = self.theme.min_contrast();
        match self.mode {
            ColorMode::TrueColor => {
                let (r, g, b) = self.text_rgb(rgb);
                Color::Rgb(r, g, b)
            }
            ColorMode::Ansi256 => Color::Indexed(readable_256(
                self.text_rgb(rgb),
                self.background_rgb(),
                least,
            )),
            ColorMode::Ansi16 => role16(self.theme, rgb)
                .unwrap_or_else(|| readable_16(rgb, self.background_rgb(), least)),
            ColorMode::NoColor => Color::Reset,
        }
    }

    /// The background text is read against, as the terminal shows it: the theme's (a dark
    /// or light terminal's own, the projector's painted black as written); on 16 colours
    /// the terminal's own is one of them: black for the dark theme, white for the light.
    pub fn background_rgb(self) -> (u8, u8, u8) {
        match (self.mode, self.theme) {
            (ColorMode::Ansi16, Theme::Light) => (255, 255, 255),
            (ColorMode::Ansi16, _) => (0, 0, 0),
            (_, Theme::Projector) => shown(self.rgb(background(Theme::Projector)), (0, 0, 0)),
            (_, theme) => background(theme),
        }
    }

    /// The body text's colour as the terminal shows it: the terminal's own foreground (the
    /// theme's, [`foreground`]; on 16 colours the nearest of them), or on the projector
    /// the white the explorer paints, as written.
    pub fn foreground_rgb(self) -> (u8, u8, u8) {
        match (self.mode, self.theme) {
            (ColorMode::NoColor, theme) => foreground(theme),
            (_, Theme::Projector) => {
                let least = self.theme.min_contrast();
                let fg = foreground(Theme::Projector);
                match self.mode {
                    ColorMode::Ansi16 => shown(readable_16(fg, (0, 0, 0), least), fg),
                    _ => shown(self.rgb(fg), fg),
                }
            }
            (ColorMode::Ansi16, theme) => {
                let (r, g, b) = foreground(theme);
                BASIC16[ansi16(r, g, b)].0
            }
            (_, theme) => foreground(theme),
        }
    }

    /// The contrast of the body text on a highlighted row ([`Palette::selected`]), as
    /// written.
    pub fn selected_contrast(self) -> f64 {
        let bg = self
            .selected()
            .bg
            .map_or(self.background_rgb(), |c| shown(c, self.background_rgb()));
        contrast(self.foreground_rgb(), bg)
    }

    /// A foreground style, plain without colours.
    pub fn fg(self, rgb: (u8, u8, u8)) -> Style {
        if self.has_color() {
            Style::new().fg(self.text(rgb))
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
        if self.mode == ColorMode::Ansi16 {
            // A grey row under black text on white; blue under light text elsewhere.
            let bg = match self.theme {
                Theme::Light => Color::Gray,
                _ => Color::Blue,
            };
            Style::new().bg(bg).add_modifier(Modifier::BOLD)
        } else if self.has_color() {
            Style::new()
                .bg(self.rgb(SELECTED_RGB[self.theme as usize]))
                .add_modifier(Modifier::BOLD)
        } else {
            Style::new().add_modifier(Modifier::REVERSED)
        }
    }

    /// How curves are drawn: braille dots, or on a projector heavier half-block pixels.
    pub(crate) fn curve_marker(self) -> ratatui::symbols::Marker {
        if self.theme == Theme::Projector {
            ratatui::symbols::Marker::HalfBlock
        } else {
            ratatui::symbols::Marker::Braille
        }
    }

    /// The background the explorer paints itself (the projector's black), if any: other
    /// themes draw on the terminal's own.
    pub(crate) fn painted_background(self) -> Option<Color> {
        (self.theme == Theme::Projector && self.has_color())
            .then(|| self.rgb(background(Theme::Projector)))
    }

    /// Style of panel borders.
    pub(crate) fn border(self) -> Style {
        if self.has_color() {
            Style::new().fg(self.text(BORDER_RGB[self.theme as usize]))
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
pub(crate) const ERROR_RGB: (u8, u8, u8) = (255, 95, 95);
/// Key names in hints.
const KEY_RGB: (u8, u8, u8) = (255, 215, 95);
/// Warnings (outside the small-strain model).
pub(crate) const WARNING_RGB: (u8, u8, u8) = (240, 200, 80);

/// The header's mark of a running run.
pub(crate) const RUNNING_RGB: (u8, u8, u8) = (120, 220, 120);
/// The header's mark of a finished run.
pub(crate) const FINISHED_RGB: (u8, u8, u8) = (90, 200, 240);
/// The header's run states that have a colour of their own (paused is drawn as a warning,
/// stopped as an error).
const RUN_STATE_RGB: [(&str, (u8, u8, u8)); 2] =
    [("running", RUNNING_RGB), ("finished", FINISHED_RGB)];

/// The RGB a terminal shows for the colour `c` as the explorer writes it: RGB as it is, a
/// 256-colour index as xterm's palette ([`xterm_rgb`]), a named colour as xterm's default
/// 16, and `default` for the terminal's own (`Reset`).
pub fn shown(c: Color, default: (u8, u8, u8)) -> (u8, u8, u8) {
    match c {
        Color::Rgb(r, g, b) => (r, g, b),
        Color::Indexed(i) => xterm_rgb(i),
        Color::Reset => default,
        named => basic16_rgb(named).unwrap_or(default),
    }
}

/// The relative luminance of each entry of xterm's 256-colour palette, computed once.
fn palette_luminance() -> &'static [f64; 256] {
    static L: std::sync::OnceLock<[f64; 256]> = std::sync::OnceLock::new();
    L.get_or_init(|| std::array::from_fn(|i| luminance(xterm_rgb(i as u8))))
}

/// The squared RGB distance of two colours.
fn distance((r, g, b): (u8, u8, u8), (x, y, z): (u8, u8, u8)) -> i32 {
    let d = |a: u8, b: u8| (i32::from(a) - i32::from(b)).pow(2);
    d(r, x) + d(g, y) + d(b, z)
}

/// The entry of xterm's cube and grey ramp (16–255; 0–15 are the terminal's own) nearest
/// `rgb` among those that read at `least` against `bg`.
fn readable_256(rgb: (u8, u8, u8), bg: (u8, u8, u8), least: f64) -> u8 {
    let lb = luminance(bg);
    let lum = palette_luminance();
    (16..=255u8)
        .filter(|&i| {
            let l = lum[usize::from(i)];
            (l.max(lb) + 0.05) / (l.min(lb) + 0.05) >= least
        })
        .min_by_key(|&i| distance(xterm_rgb(i), rgb))
        .unwrap_or(if lb > 0.18 { 16 } else { 231 })
}

/// The basic colour nearest `rgb` among those that read at `least` against `bg`.
fn readable_16(rgb: (u8, u8, u8), bg: (u8, u8, u8), least: f64) -> Color {
    BASIC16
        .iter()
        .filter(|(c, _)| contrast(*c, bg) >= least)
        .min_by_key(|(c, _)| distance(*c, rgb))
        .map_or(Color::Reset, |(_, named)| *named)
}

/// The basic colour of each text colour by what it is, on 16 colours, for the dark, light
/// and projector themes (each reads on black, white and black at the theme's least
/// contrast; the test checks it). Where a hue cannot read (no grey, green or yellow reads
/// on white, no red or purple at 7:1 on black) the nearest that does stands in.
fn role16(theme: Theme, rgb: (u8, u8, u8)) -> Option<Color> {
    use Color::{
        Black, Blue, Cyan, DarkGray, Gray, LightBlue, LightCyan, LightGreen, LightMagenta,
        LightRed, LightYellow, Magenta, Red, White, Yellow,
    };
    let t = theme as usize;
    let roles: [((u8, u8, u8), [Color; 3]); 15] = [
        (DIM_RGB[t], [DarkGray, Black, Gray]),
        (CURSOR_RGB[t], [White, Black, White]),
        (BORDER_RGB[t], [DarkGray, Black, Gray]),
        (ERROR_RGB, [LightRed, Red, Yellow]),
        (KEY_RGB, [LightYellow, Blue, LightYellow]),
        (WARNING_RGB, [Yellow, Red, Yellow]),
        (RUNNING_RGB, [LightGreen, Blue, LightGreen]),
        (FINISHED_RGB, [LightCyan, Blue, LightCyan]),
        // φ_n, φ_v, φ_q, φ_ECM, c, p, r/r̄: φ_n and c never one hue (both came out yellow).
        (SERIES_RGB[0], [LightRed, Red, Yellow]),
        (SERIES_RGB[1], [LightCyan, Blue, LightCyan]),
        (SERIES_RGB[2], [LightGreen, Black, LightGreen]),
        (SERIES_RGB[3], [LightMagenta, Magenta, Gray]),
        (SERIES_RGB[4], [LightYellow, LightBlue, White]),
        (SERIES_RGB[5], [Cyan, Blue, Cyan]),
        (SERIES_RGB[6], [Gray, Black, Gray]),
    ];
    roles.iter().find(|(r, _)| *r == rgb).map(|(_, c)| c[t])
}

/// The RGB of xterm's 256-colour palette entry `i`.
pub fn xterm_rgb(i: u8) -> (u8, u8, u8) {
    const LEVEL: [u8; 6] = [0, 95, 135, 175, 215, 255];
    match i {
        0..=15 => BASIC16[usize::from(i)].0,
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

/// The relative luminance of an sRGB colour (WCAG 2).
pub(crate) fn luminance((r, g, b): (u8, u8, u8)) -> f64 {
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
pub(crate) fn ansi16(r: u8, g: u8, b: u8) -> usize {
    let d = |(x, y, z): (u8, u8, u8)| {
        let sq = |a: u8, b: u8| (i32::from(a) - i32::from(b)).pow(2);
        sq(x, r) + sq(y, g) + sq(z, b)
    };
    (0..16).min_by_key(|&i| d(BASIC16[i].0)).unwrap_or(0)
}

/// The nearest xterm-256 colour (6×6×6 cube or grey ramp).
pub(crate) fn xterm256(r: u8, g: u8, b: u8) -> u8 {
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
pub(crate) const SERIES_RGB: [(u8, u8, u8); 7] = [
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
    two_halves(
        t,
        (ISOTROPIC_RGB, HALF_SHARE_RGB),
        (HALF_SHARE_RGB, ANISOTROPIC_RGB),
    )
}

/// A ramp of two halves: linear from `low.0` to `low.1` over t in [0, ½), from `high.0` to
/// `high.1` over [½, 1] (`t` clamped, 0 when it is not finite).
fn two_halves(t: f32, low: (Rgb, Rgb), high: (Rgb, Rgb)) -> Rgb {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let ((a, b), f) = if t < 0.5 {
        (low, t * 2.0)
    } else {
        (high, t * 2.0 - 1.0)
    };
    let lerp = |a: u8, b: u8| (f32::from(a) + (f32::from(b) - f32::from(a)) * f).round() as u8;
    (lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// An RGB colour.
type Rgb = (u8, u8, u8);

/// The glyphs of anisotropic shares without colours, in the colour ramp's direction (the
/// sparsest glyph at a share of 0, the densest at 1, as [`RAMP`] runs from low to high):
/// isotropic throughout, mostly isotropic (share below ½), mostly anisotropic, anisotropic
/// throughout.
pub(crate) const SHARE_RAMP: [&str; 4] = ["░", "▒", "▓", "█"];

/// The glyph of an anisotropic share `t` in [0, 1] ([`SHARE_RAMP`]; within 10⁻³ of 0 or 1
/// counts as throughout).
pub(crate) fn share_glyph(t: f32) -> &'static str {
    SHARE_RAMP[share_level(t)]
}

/// The level of [`SHARE_RAMP`] of a share `t`.
fn share_level(t: f32) -> usize {
    let t = if t.is_finite() { t } else { 0.0 };
    if t <= 1e-3 {
        0
    } else if t >= 1.0 - 1e-3 {
        3
    } else if t < 0.5 {
        1
    } else {
        2
    }
}

/// The deepest isotropic colour of the r/r̄ map, at r/r̄ ≤ 10⁻².
const THRESHOLD_LOW: (u8, u8, u8) = (25, 55, 125);
/// The r/r̄ map just below the threshold.
const THRESHOLD_BELOW: (u8, u8, u8) = (150, 190, 235);
/// The r/r̄ map just above the threshold.
const THRESHOLD_ABOVE: (u8, u8, u8) = (250, 200, 140);
/// The deepest anisotropic colour of the r/r̄ map, at r/r̄ ≥ 10².
const THRESHOLD_HIGH: (u8, u8, u8) = (185, 80, 0);

/// The colour of r/r̄ at `t` in [0, 1] of a log scale centred on the threshold (t = ½):
/// below it one hue (the isotropic blue, lightening towards the threshold), above it
/// another (the anisotropic orange, deepening away from it), so that which side of the
/// switch a node is on reads at a glance.
pub fn threshold_rgb(t: f32) -> (u8, u8, u8) {
    two_halves(
        t,
        (THRESHOLD_LOW, THRESHOLD_BELOW),
        (THRESHOLD_ABOVE, THRESHOLD_HIGH),
    )
}

/// The bands of the 256-colour forms of the ramps with a light middle.
const BANDS: usize = 32;

/// The 256-colour forms of the diverging, share and threshold ramps, [`BANDS`] bands each
/// (computed once): from the middle outwards, each band's colour is the palette entry
/// (16–255) nearest the ramp at the band's centre among those no lighter than the band
/// before it, so that each side darkens away from the middle as the RGB ramp does (the
/// plain nearest entries do not: the share's blue side lightened and darkened again).
fn bands_256() -> &'static [[u8; BANDS]; 3] {
    static TABLES: std::sync::OnceLock<[[u8; BANDS]; 3]> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let lum = palette_luminance();
        [Ramp::Diverging, Ramp::Share, Ramp::Threshold].map(|ramp| {
            let mut table = [0u8; BANDS];
            let half = BANDS / 2;
            let sides: [Vec<usize>; 2] = [(0..half).rev().collect(), (half..BANDS).collect()];
            for side in sides {
                let mut lightest = f64::INFINITY;
                for k in side {
                    let rgb = ramp.rgb((k as f32 + 0.5) / BANDS as f32);
                    let i = (16..=255u8)
                        .filter(|&i| lum[usize::from(i)] <= lightest)
                        .min_by_key(|&i| distance(xterm_rgb(i), rgb))
                        .unwrap_or(16);
                    lightest = lum[usize::from(i)];
                    table[k] = i;
                }
            }
            table
        })
    })
}

/// The heatmaps' colour maps, each with its 256-colour, 16-colour and glyph forms, all
/// running in one direction (from the map's low end to its high end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ramp {
    /// Viridis, dark purple to yellow, its luminance growing ([`viridis`]).
    Viridis = 0,
    /// Blue, light grey at the middle, red ([`diverging`]).
    Diverging,
    /// The anisotropic share: the isotropic colour, a light middle, the anisotropic one
    /// ([`share_rgb`]).
    Share,
    /// r/r̄: one hue below the threshold at the middle, another above ([`threshold_rgb`]).
    Threshold,
}

impl Ramp {
    /// The RGB at `t` in [0, 1].
    pub fn rgb(self, t: f32) -> (u8, u8, u8) {
        match self {
            Ramp::Viridis => viridis(t),
            Ramp::Diverging => diverging(t),
            Ramp::Share => share_rgb(t),
            Ramp::Threshold => threshold_rgb(t),
        }
    }

    /// The colour at `t` written in `mode`: RGB; on 256 colours viridis from its own
    /// monotone table ([`viridis_256`]), the others in 32 bands of the nearest palette
    /// entries that keep their lightness; on 16 colours
    /// [`Ramp::basic16`]; `Reset` without colours.
    pub fn color(self, mode: ColorMode, t: f32) -> Color {
        match mode {
            ColorMode::TrueColor => {
                let (r, g, b) = self.rgb(truecolor_level(t));
                Color::Rgb(r, g, b)
            }
            ColorMode::Ansi256 => match self {
                Ramp::Viridis => Color::Indexed(viridis_256(t)),
                Ramp::Diverging | Ramp::Share | Ramp::Threshold => {
                    let table = &bands_256()[self as usize - 1];
                    let t = if t.is_finite() {
                        t.clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    Color::Indexed(table[((t * BANDS as f32) as usize).min(BANDS - 1)])
                }
            },
            ColorMode::Ansi16 => self.basic16(t),
            ColorMode::NoColor => Color::Reset,
        }
    }

    /// The basic colour at `t` in [0, 1]: a few steps of the 16 that keep the map's
    /// direction and lightness (viridis: blue to yellow, the luminance growing; the others
    /// lightest at their middle, darkening towards both ends, with the truecolour map's
    /// hue on each side).
    pub fn basic16(self, t: f32) -> Color {
        use Color::{Blue, Cyan, Gray, LightBlue, LightGreen, LightRed, LightYellow, Red, Yellow};
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let step =
            |steps: &[Color]| steps[((t * steps.len() as f32) as usize).min(steps.len() - 1)];
        match self {
            Ramp::Viridis => step(&[Blue, LightBlue, Cyan, LightGreen, LightYellow]),
            Ramp::Diverging => step(&[Blue, LightBlue, Gray, LightRed, Red]),
            Ramp::Share => [Blue, LightBlue, Yellow, LightRed][share_level(t)],
            Ramp::Threshold => step(&[Blue, LightBlue, Yellow, LightRed]),
        }
    }

    /// The glyph at `t` without colours: [`share_glyph`] for the share, [`ramp`] else.
    pub(crate) fn glyph(self, t: f32) -> &'static str {
        match self {
            Ramp::Share => share_glyph(t),
            _ => ramp(t),
        }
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
pub(crate) const RAMP: [&str; 5] = [" ", "░", "▒", "▓", "█"];

/// The levels a map's truecolour ramp is drawn in: twice the 256-colour mode's 32 bands
/// (steps of 1/64 of the range), so that a cell whose value moves a little keeps its
/// colour and is not sent again, and neighbours of one colour share its code (a map of a
/// colour per cell sent 7.8 kB/s at 120×36 for φ_n, 6.5 kB/s in 64 levels:
/// `cargo bench --bench link`).
pub(crate) const TRUECOLOR_LEVELS: f32 = 2.0 * BANDS as f32;

/// `t` in [0, 1] at the nearest of [`TRUECOLOR_LEVELS`] (as it is when not finite).
fn truecolor_level(t: f32) -> f32 {
    if t.is_finite() {
        (t.clamp(0.0, 1.0) * TRUECOLOR_LEVELS).round() / TRUECOLOR_LEVELS
    } else {
        t
    }
}

/// The ramp glyph at `t` in [0, 1].
pub(crate) fn ramp(t: f32) -> &'static str {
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

    /// The colour modes that write colours.
    const MODES: [ColorMode; 3] = [ColorMode::TrueColor, ColorMode::Ansi256, ColorMode::Ansi16];

    /// Every text colour, as the terminal shows what is written in each mode, reads at
    /// 4.5:1 or more against the background as written, in every theme, and at 7:1 on the
    /// projector (the light theme's text was 3.64:1 on 256 colours, the projector's 6.94:1,
    /// when the RGB was checked instead of what is written).
    #[test]
    fn every_text_colour_as_written_reads_at_the_least_contrast() {
        assert!((contrast((0, 0, 0), (255, 255, 255)) - 21.0).abs() < 1e-9);
        for mode in MODES {
            for theme in [Theme::Dark, Theme::Light, Theme::Projector] {
                let p = Palette::new(mode, theme);
                let bg = p.background_rgb();
                let least = theme.min_contrast();
                for (what, rgb) in p.text_colours() {
                    let c = contrast(rgb, bg);
                    assert!(c >= least, "{mode:?} {theme:?} {what} {rgb:?}: {c:.2}:1");
                }
                let row = p.selected_contrast();
                assert!(row >= least, "{mode:?} {theme:?} selected row: {row:.2}:1");
            }
        }
        const { assert!(PROJECTOR_CONTRAST > MIN_CONTRAST) };
    }

    /// What the text colours are written as: RGB on truecolour, the cube or grey ramp on
    /// 256 colours (never 0–15, which the terminal redefines), named colours on 16.
    #[test]
    fn text_is_written_in_the_modes_own_colours() {
        for theme in [Theme::Dark, Theme::Light, Theme::Projector] {
            for (mode, ok) in [
                (
                    ColorMode::TrueColor,
                    (|c| matches!(c, Color::Rgb(..))) as fn(Color) -> bool,
                ),
                (ColorMode::Ansi256, |c| {
                    matches!(c, Color::Indexed(16..=255))
                }),
                (ColorMode::Ansi16, |c| basic16_rgb(c).is_some()),
            ] {
                let p = Palette::new(mode, theme);
                for rgb in SERIES_RGB.iter().chain(&[KEY_RGB, ERROR_RGB, WARNING_RGB]) {
                    let c = p.text(*rgb);
                    assert!(ok(c), "{mode:?} {theme:?} {rgb:?}: {c:?}");
                }
            }
        }
    }

    /// On 16 colours φ_n and c are two hues, in every theme (both were yellow), and so are
    /// the four fractions on the dark theme.
    #[test]
    fn sixteen_colour_curves_keep_phi_n_and_c_apart() {
        for theme in [Theme::Dark, Theme::Light, Theme::Projector] {
            let p = Palette::new(ColorMode::Ansi16, theme);
            let (n, c) = (p.text(SERIES_RGB[0]), p.text(SERIES_RGB[4]));
            let yellows = [Color::Yellow, Color::LightYellow];
            assert!(
                n != c && !(yellows.contains(&n) && yellows.contains(&c)),
                "{theme:?}: {n:?} {c:?}"
            );
        }
        let dark = Palette::new(ColorMode::Ansi16, Theme::Dark);
        let fractions: Vec<Color> = SERIES_RGB[..4].iter().map(|&c| dark.text(c)).collect();
        for (i, a) in fractions.iter().enumerate() {
            assert!(!fractions[i + 1..].contains(a), "{fractions:?}");
        }
    }

    /// The luminance of what `ramp` writes at `t` in `mode`.
    fn written_luminance(ramp: Ramp, mode: ColorMode, t: f32) -> f64 {
        luminance(shown(ramp.color(mode, t), (0, 0, 0)))
    }

    /// Every ramp keeps its lightness in every mode: viridis only grows; the others grow
    /// to their light middle and shrink after it (each side one way), to the rounding of
    /// the truecolour channels (a share's red rounds up a step where its green rounds
    /// down: 5e-4 of luminance).
    #[test]
    fn the_ramps_stay_monotone_in_lightness_in_every_mode() {
        const ROUNDING: f64 = 2e-3;
        let ts: Vec<f32> = (0..=200).map(|k| k as f32 / 200.0).collect();
        for mode in MODES {
            for ramp in [Ramp::Viridis, Ramp::Diverging, Ramp::Share, Ramp::Threshold] {
                let l: Vec<f64> = ts
                    .iter()
                    .map(|&t| written_luminance(ramp, mode, t))
                    .collect();
                let (rise, fall) = match ramp {
                    Ramp::Viridis => (&l[..], &l[l.len() - 1..]),
                    _ => l.split_at(l.len() / 2),
                };
                assert!(
                    rise.windows(2).all(|w| w[1] >= w[0] - ROUNDING),
                    "{mode:?} {ramp:?} rises: {rise:?}"
                );
                assert!(
                    fall.windows(2).all(|w| w[1] <= w[0] + ROUNDING),
                    "{mode:?} {ramp:?} falls: {fall:?}"
                );
            }
        }
    }

    /// The glyph ramps run the colour ramps' way: from the sparsest glyph at the low end
    /// to the densest at the high end (the share's ran the other way), and so do their
    /// ASCII forms.
    #[test]
    fn the_glyph_ramps_run_the_colour_ramps_way() {
        let density = |g: &str| [" ", "░", "▒", "▓", "█"].iter().position(|r| *r == g);
        let ascii = |g: &str| {
            let c = crate::explorer::ui::ascii_of(g.chars().next().unwrap_or(' '));
            " .:#@".find(if g == " " { ' ' } else { c })
        };
        for ramp in [Ramp::Viridis, Ramp::Diverging, Ramp::Share, Ramp::Threshold] {
            let glyphs: Vec<&str> = (0..=20).map(|k| ramp.glyph(k as f32 / 20.0)).collect();
            for w in glyphs.windows(2) {
                assert!(density(w[1]) >= density(w[0]), "{ramp:?}: {glyphs:?}");
                assert!(ascii(w[1]) >= ascii(w[0]), "{ramp:?}: {glyphs:?}");
            }
            assert!(density(glyphs[0]) < density(glyphs[20]), "{ramp:?}");
        }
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
