//! Figures for papers and slides: a [`Chart`] (curves in the paper's line styles, measured
//! points with error bars, a legend, a colour bar for a family of curves) and a [`Map`] (a
//! field over two coordinates, with its colour bar or its classes), drawn as SVG in a
//! [`Style`]: a journal column (85 or 175 mm, serif at 8–9 pt) or a slide (sans-serif at
//! 20 pt). Sizes are physical: the document's user unit is the point (1/72 in) and its
//! width and height are in mm, so a PDF or a PNG of it ([`super::export`]) has the size a
//! journal asks for. Axis titles carry their units; a unit whose ticks would need an
//! exponent is scaled, its power of ten written in the title (`c (10⁻⁷ g/cm³)`).

use crate::plot::axes::{Axis, Scale};
use crate::plot::colour::{rgb, viridis};
use crate::plot::format;
use crate::plot::svg::{Font, SvgDocument, esc, finite};
use std::fmt::Write as _;

/// How a figure is sized and lettered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A journal figure, serif: one column (85 mm × 62 mm, text at 8 pt) or two (175 mm ×
    /// 85 mm, text at 9 pt).
    Paper {
        /// 1 or 2 (anything else is two).
        columns: u8,
    },
    /// A slide, sans-serif: 254 mm × 143 mm (16:9, 10 in wide), text at 20 pt, lines of
    /// 2.5 pt.
    Slide,
}

/// Points per mm.
const PT_PER_MM: f64 = 72.0 / 25.4;

/// The sizes of a style, in points.
#[derive(Debug, Clone, Copy)]
struct Metrics {
    /// Width and height, mm.
    mm: (f64, f64),
    /// Text size, pt.
    font: f64,
    /// Curve width, pt.
    line: f64,
    /// The font family list.
    family: &'static str,
}

impl Style {
    /// Its sizes.
    fn metrics(self) -> Metrics {
        match self {
            Style::Paper { columns: 1 } => Metrics {
                mm: (85.0, 62.0),
                font: 8.0,
                line: 1.0,
                family: "DejaVu Serif, serif",
            },
            Style::Paper { .. } => Metrics {
                mm: (175.0, 85.0),
                font: 9.0,
                line: 1.1,
                family: "DejaVu Serif, serif",
            },
            Style::Slide => Metrics {
                mm: (254.0, 143.0),
                font: 20.0,
                line: 2.5,
                family: "DejaVu Sans, sans-serif",
            },
        }
    }

    /// The width, mm.
    pub fn width_mm(self) -> f64 {
        self.metrics().mm.0
    }
}

/// The Okabe–Ito palette (Okabe & Ito 2008), told apart with every common form of colour
/// blindness: blue, vermillion, bluish green, reddish purple, orange, sky blue, black.
pub const PALETTE: [(u8, u8, u8); 7] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
];

/// A curve's line: the paper's per constituent (φ_n solid, φ_v dashed, φ_q dotted, φ_ECM
/// dash-dot), and a long dash for a fifth.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    /// ——
    Solid,
    /// – – –
    Dashed,
    /// · · ·
    Dotted,
    /// – · – ·
    DashDot,
    /// —— ——
    LongDash,
}

impl Dash {
    /// The line of the `k`-th curve of a figure (solid, dashed, dotted, dash-dot, long
    /// dash, then again).
    pub fn nth(k: usize) -> Self {
        [
            Dash::Solid,
            Dash::Dashed,
            Dash::Dotted,
            Dash::DashDot,
            Dash::LongDash,
        ][k % 5]
    }

    /// Its `stroke-dasharray` attribute for lines `w` pt wide (nothing for solid).
    fn attribute(self, w: f64) -> String {
        let pattern: &[f64] = match self {
            Dash::Solid => return String::new(),
            Dash::Dashed => &[4.0, 2.5],
            Dash::Dotted => &[1.0, 1.8],
            Dash::DashDot => &[5.0, 2.0, 1.0, 2.0],
            Dash::LongDash => &[9.0, 3.0],
        };
        let scaled: Vec<String> = pattern.iter().map(|d| format!("{:.2}", d * w)).collect();
        format!(" stroke-dasharray=\"{}\"", scaled.join(","))
    }
}

/// One curve of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Its legend entry (empty: none).
    pub label: String,
    /// (x, y) in data units; points not finite are left out (the line breaks there).
    pub points: Vec<(f64, f64)>,
    /// Its colour.
    pub colour: (u8, u8, u8),
    /// Its line.
    pub dash: Dash,
}

/// Measured values drawn as points with error bars (± σ).
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Its legend entry (empty: none).
    pub label: String,
    /// (x, y, σ) in data units.
    pub points: Vec<(f64, f64, f64)>,
    /// Its colour.
    pub colour: (u8, u8, u8),
}

/// A colour bar: viridis from `axis.lo` (purple) to `axis.hi` (yellow), ticked.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourBar {
    /// What the colours are, and their unit (`k_g`, `1/s`).
    pub title: (String, String),
    /// The values the colours span.
    pub axis: Axis,
}

/// The steps of a map's colour bar: a map's cell takes the colour of its step, so that
/// neighbours of one step merge into one rectangle and the bar shows every colour used.
const BAR_STEPS: usize = 32;

impl ColourBar {
    /// The colour of `v`, continuous (for curves).
    pub fn colour(&self, v: f64) -> (u8, u8, u8) {
        viridis(self.axis.fraction(v) as f32)
    }

    /// The colour of `v`'s step of [`BAR_STEPS`] (for a map's cells, as the bar draws them).
    fn level_colour(&self, v: f64) -> (u8, u8, u8) {
        let f = self.axis.fraction(v);
        let q = if f.is_finite() {
            ((f * BAR_STEPS as f64).floor()).clamp(0.0, (BAR_STEPS - 1) as f64)
        } else {
            0.0
        };
        viridis(((q + 0.5) / BAR_STEPS as f64) as f32)
    }
}

/// A vertical line across the plot area at an abscissa, with a note (e.g. where a run
/// stopped).
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// The abscissa, data units.
    pub x: f64,
    /// The note beside it.
    pub note: String,
}

/// A chart: curves and measured points over two axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// The title above the plot area (none in a journal figure, whose caption is the title).
    pub title: Option<String>,
    /// The x axis' quantity and unit (`t`, `d`).
    pub x_title: (String, String),
    /// The y axis' quantity and unit.
    pub y_title: (String, String),
    /// The x axis.
    pub x: Axis,
    /// The y axis.
    pub y: Axis,
    /// The curves, drawn in order.
    pub curves: Vec<Curve>,
    /// The measured points, drawn over the curves.
    pub measured: Vec<Measured>,
    /// A colour bar right of the plot area (for curves coloured by a parameter).
    pub colour_bar: Option<ColourBar>,
    /// Vertical marks.
    pub marks: Vec<Mark>,
}

/// How a [`Map`] colours its values.
#[derive(Debug, Clone, PartialEq)]
pub enum Colouring {
    /// Continuously, on a colour bar.
    Bar(ColourBar),
    /// In classes: value k (rounded) takes class k's colour, named in a key.
    Classes(Vec<(String, (u8, u8, u8))>),
}

/// A field over two coordinates: rectangles of values.
#[derive(Debug, Clone, PartialEq)]
pub struct Map {
    /// The title above the plot area.
    pub title: Option<String>,
    /// The x axis' quantity and unit.
    pub x_title: (String, String),
    /// The y axis' quantity and unit.
    pub y_title: (String, String),
    /// The x axis.
    pub x: Axis,
    /// The y axis.
    pub y: Axis,
    /// Rectangles `[x0, x1, y0, y1, value]`, data units, row by row (a cell that starts
    /// where the previous one ends, in the same row and colour, is drawn as one with it).
    pub cells: Vec<[f64; 5]>,
    /// How values are coloured.
    pub colouring: Colouring,
    /// Measured values `(x, y, value)`, drawn as circles filled with their value's colour.
    pub measured: Vec<(f64, f64, f64)>,
    /// Vertical marks.
    pub marks: Vec<Mark>,
}

impl Colouring {
    /// ξ's two classes: anisotropic (ξ = 0) black, isotropic (ξ = 1) light grey.
    pub fn xi() -> Self {
        Colouring::Classes(vec![
            ("anisotropic, ξ = 0".into(), (0, 0, 0)),
            ("isotropic, ξ = 1".into(), (230, 230, 230)),
        ])
    }

    /// A bar titled `title` from the smallest to the largest finite value of `cells`
    /// ([`spanning`]); `None` when none is finite.
    pub fn bar_over(cells: &[[f64; 5]], title: (String, String)) -> Option<Self> {
        let (lo, hi) = cells
            .iter()
            .map(|c| c[4])
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        (lo <= hi).then(|| {
            Colouring::Bar(ColourBar {
                title,
                axis: spanning(lo, hi, Scale::Linear),
            })
        })
    }

    /// The colour of `v` (none for a value of no class).
    fn of(&self, v: f64) -> Option<(u8, u8, u8)> {
        match self {
            Colouring::Bar(b) => Some(b.level_colour(v)),
            Colouring::Classes(c) => {
                let k = v.round();
                (k >= 0.0 && (k as usize) < c.len()).then(|| c[k as usize].1)
            }
        }
    }
}

/// An axis from `lo` to `hi` (finite, lo ≤ hi) on `scale`; a single value is widened by
/// half its size each way on a linear axis (by 1e-300 for 0).
pub fn spanning(lo: f64, hi: f64, scale: Scale) -> Axis {
    if hi > lo {
        Axis { lo, hi, scale }
    } else {
        Axis::linear(
            lo - 0.5 * lo.abs().max(1e-300),
            hi + 0.5 * hi.abs().max(1e-300),
        )
    }
}

/// A range [lo, hi] of `values` (finite ones) padded by 5 % on a linear axis, from 0 when
/// all are ≥ 0 and 0 is within half the range; `None` when nothing is finite.
pub fn range(values: impl IntoIterator<Item = f64>, log: bool) -> Option<Axis> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return None;
    }
    if log {
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            (lo / 2.0, hi * 2.0)
        };
        return Some(Axis {
            lo,
            hi,
            scale: Scale::Log,
        });
    }
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else if lo == 0.0 {
        (0.0, 1.0)
    } else {
        (lo - 0.5 * lo.abs(), hi + 0.5 * hi.abs())
    };
    let pad = 0.05 * (hi - lo);
    let lo = if lo >= 0.0 && lo <= 0.5 * (hi - lo) {
        0.0
    } else {
        lo - pad
    };
    Some(Axis::linear(lo, hi + pad))
}

/// The power of ten that writes an axis' ticks without exponents: 0 for ticks between
/// 0.01 and 10⁴, else the exponent of the largest |tick| (a multiple of 1).
fn power(axis: &Axis, ticks: &[f64]) -> i32 {
    if axis.scale == Scale::Log {
        return 0;
    }
    let m = ticks.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
    if m == 0.0 || (1e-2..1e4).contains(&m) {
        0
    } else {
        m.log10().floor() as i32
    }
}

/// `k` in superscript digits (`⁻⁷`).
fn superscript(k: i32) -> String {
    k.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d as usize - '0' as usize],
        })
        .collect()
}

/// An axis title: `quantity (unit)`, with `10ᵏ` before the unit when the ticks are
/// scaled, and no parentheses for a unit that is empty or `1`.
fn axis_title((quantity, unit): &(String, String), k: i32) -> String {
    let unit = if unit == "1" || unit == "–" {
        ""
    } else {
        unit.as_str()
    };
    match (k, unit.is_empty()) {
        (0, true) => quantity.clone(),
        (0, false) => format!("{quantity} ({unit})"),
        (k, true) => format!("{quantity} (×10{})", superscript(k)),
        (k, false) => format!("{quantity} (10{} {unit})", superscript(k)),
    }
}

/// A tick's label on an axis scaled by 10ᵏ; on a log axis `10ⁿ` for whole decades.
fn tick_label(axis: &Axis, v: f64, k: i32) -> String {
    if axis.scale == Scale::Log {
        let e = v.log10();
        let d = e.floor();
        let mantissa = (v / 10f64.powf(d) * 1e6).round() / 1e6;
        if mantissa == 1.0 || (e - e.round()).abs() < 1e-9 {
            return format!("10{}", superscript(e.round() as i32));
        }
        return format!("{}×10{}", format::tick(mantissa), superscript(d as i32));
    }
    let s = format::tick(v / 10f64.powi(k));
    s.replace('-', "−")
}

/// `text` escaped, with `_x` (letters or digits after an underscore) set as a subscript:
/// `φ_ECM` → φ with ECM lowered.
fn rich(text: &str, font: f64) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find('_') {
        let after = &rest[i + 1..];
        let len = after
            .char_indices()
            .find(|(_, c)| !c.is_alphanumeric())
            .map_or(after.len(), |(j, _)| j);
        if len == 0 {
            out.push_str(&esc(&rest[..=i]));
            rest = after;
            continue;
        }
        out.push_str(&esc(&rest[..i]));
        let _ = write!(
            out,
            "<tspan baseline-shift=\"-{:.2}\" font-size=\"{:.2}\">{}</tspan>",
            0.25 * font,
            0.72 * font,
            esc(&after[..len])
        );
        rest = &after[len..];
    }
    out.push_str(&esc(rest));
    out
}

/// The estimated width of `text` at `font` pt (DejaVu averages 0.6 em per character; a
/// subscript's characters count 0.72).
fn text_width(text: &str, font: f64) -> f64 {
    let mut w = 0.0;
    let mut sub = false;
    for c in text.chars() {
        if c == '_' {
            sub = true;
            continue;
        }
        if !c.is_alphanumeric() {
            sub = false;
        }
        w += if sub { 0.72 * 0.6 } else { 0.6 };
    }
    w * font
}

/// The plot area and the document of a figure, in pt.
struct Layout {
    doc: SvgDocument,
    m: Metrics,
    left: f64,
    top: f64,
    width: f64,
    height: f64,
}

impl Layout {
    /// A document in `style` whose plot area leaves room for the ticks of `y` (labels of
    /// up to `y_chars` characters), the axis titles, a title and `right` pt on the right.
    fn new(style: Style, title: Option<&str>, y_chars: usize, right: f64, above: f64) -> Self {
        let m = style.metrics();
        let (w, h) = (m.mm.0 * PT_PER_MM, m.mm.1 * PT_PER_MM);
        let f = m.font;
        let mut doc = SvgDocument::physical(
            m.mm,
            (w, h),
            Font {
                family: m.family,
                size: f as u32,
            },
        );
        let _ = writeln!(
            doc,
            "<rect width=\"{w:.2}\" height=\"{h:.2}\" fill=\"white\"/>"
        );
        let top = if let Some(t) = title {
            let _ = writeln!(
                doc,
                "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\" font-size=\"{:.2}\">{}</text>",
                w / 2.0,
                1.25 * f,
                1.1 * f,
                rich(t, 1.1 * f)
            );
            2.1 * f
        } else {
            0.9 * f
        } + above;
        let left = 2.0 * f + 0.6 * f * y_chars as f64 + 0.5 * f;
        let bottom = 3.0 * f;
        Self {
            doc,
            m,
            left,
            top,
            width: w - left - right - 0.8 * f,
            height: h - top - bottom,
        }
    }

    fn px(&self, axis: &Axis, v: f64) -> f64 {
        self.left + axis.fraction(v) * self.width
    }

    fn py(&self, axis: &Axis, v: f64) -> f64 {
        self.top + (1.0 - axis.fraction(v)) * self.height
    }

    /// The frame, the outward ticks with their labels and the axis titles.
    fn axes(&mut self, x: &Axis, y: &Axis, x_title: &(String, String), y_title: &(String, String)) {
        let f = self.m.font;
        let tick = 0.35 * f;
        let stroke = 0.06 * f;
        let (l, t, w, h) = (self.left, self.top, self.width, self.height);
        let _ = writeln!(
            self.doc,
            "<rect x=\"{l:.2}\" y=\"{t:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" fill=\"none\" stroke=\"black\" stroke-width=\"{stroke:.2}\"/>"
        );
        let xt = axis_ticks(x, (w / (4.5 * f)).clamp(3.0, 10.0) as usize);
        let kx = power(x, &xt);
        for &v in &xt {
            let px = self.px(x, v);
            let _ = writeln!(
                self.doc,
                "<line x1=\"{px:.2}\" y1=\"{:.2}\" x2=\"{px:.2}\" y2=\"{:.2}\" stroke=\"black\" stroke-width=\"{stroke:.2}\"/><text x=\"{px:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{}</text>",
                t + h,
                t + h + tick,
                t + h + tick + 0.95 * f,
                esc(&tick_label(x, v, kx))
            );
        }
        let yt = axis_ticks(y, (h / (2.5 * f)).clamp(2.0, 8.0) as usize);
        let ky = power(y, &yt);
        for &v in &yt {
            let py = self.py(y, v);
            let _ = writeln!(
                self.doc,
                "<line x1=\"{:.2}\" y1=\"{py:.2}\" x2=\"{l:.2}\" y2=\"{py:.2}\" stroke=\"black\" stroke-width=\"{stroke:.2}\"/><text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>",
                l - tick,
                l - tick - 0.2 * f,
                py + 0.35 * f,
                esc(&tick_label(y, v, ky))
            );
        }
        let _ = writeln!(
            self.doc,
            "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{}</text>",
            l + w / 2.0,
            t + h + tick + 2.25 * f,
            rich(&axis_title(x_title, kx), f)
        );
        let (yx, yy) = (0.9 * f, t + h / 2.0);
        let _ = writeln!(
            self.doc,
            "<text x=\"{yx:.2}\" y=\"{yy:.2}\" text-anchor=\"middle\" transform=\"rotate(-90 {yx:.2} {yy:.2})\">{}</text>",
            rich(&axis_title(y_title, ky), f)
        );
    }

    /// The vertical marks, in vermillion, their notes at the top.
    fn marks(&mut self, x: &Axis, marks: &[Mark]) {
        let f = self.m.font;
        for mk in marks {
            let px = self.px(x, mk.x);
            if !px.is_finite() || !(0.0..=1.0).contains(&x.fraction(mk.x)) {
                continue;
            }
            let (t, h) = (self.top, self.height);
            let anchor = if x.fraction(mk.x) > 0.6 {
                "end"
            } else {
                "start"
            };
            let dx = if anchor == "end" { -0.3 * f } else { 0.3 * f };
            let _ = writeln!(
                self.doc,
                "<line x1=\"{px:.2}\" y1=\"{t:.2}\" x2=\"{px:.2}\" y2=\"{:.2}\" stroke=\"{}\" stroke-width=\"{:.2}\" stroke-dasharray=\"{:.2},{:.2}\"/><text x=\"{:.2}\" y=\"{:.2}\" fill=\"{}\" text-anchor=\"{anchor}\">{}</text>",
                t + h,
                rgb(PALETTE[1]),
                0.08 * f,
                0.3 * f,
                0.3 * f,
                px + dx,
                t + 1.1 * f,
                rgb(PALETTE[1]),
                esc(&mk.note)
            );
        }
    }

    /// A vertical colour bar right of the plot area, ticked on its right.
    fn colour_bar(&mut self, bar: &ColourBar) {
        let f = self.m.font;
        let (t, h) = (self.top, self.height);
        let bx = self.left + self.width + 1.2 * f;
        let bw = 0.9 * f;
        let n = BAR_STEPS;
        let _ = writeln!(self.doc, "<g shape-rendering=\"crispEdges\">");
        for q in 0..n {
            let y = t + h - (q + 1) as f64 * h / n as f64;
            let _ = writeln!(
                self.doc,
                "<rect x=\"{bx:.2}\" y=\"{y:.2}\" width=\"{bw:.2}\" height=\"{:.2}\" fill=\"{}\"/>",
                h / n as f64 + 0.05,
                rgb(viridis((q as f64 + 0.5) as f32 / n as f32))
            );
        }
        let _ = writeln!(self.doc, "</g>");
        let stroke = 0.06 * f;
        let _ = writeln!(
            self.doc,
            "<rect x=\"{bx:.2}\" y=\"{t:.2}\" width=\"{bw:.2}\" height=\"{h:.2}\" fill=\"none\" stroke=\"black\" stroke-width=\"{stroke:.2}\"/>"
        );
        let ticks = axis_ticks(&bar.axis, (h / (2.5 * f)).clamp(2.0, 6.0) as usize);
        let k = power(&bar.axis, &ticks);
        for &v in &ticks {
            let y = t + (1.0 - bar.axis.fraction(v)) * h;
            let _ = writeln!(
                self.doc,
                "<line x1=\"{:.2}\" y1=\"{y:.2}\" x2=\"{:.2}\" y2=\"{y:.2}\" stroke=\"black\" stroke-width=\"{stroke:.2}\"/><text x=\"{:.2}\" y=\"{:.2}\">{}</text>",
                bx + bw,
                bx + bw + 0.3 * f,
                bx + bw + 0.45 * f,
                y + 0.35 * f,
                esc(&tick_label(&bar.axis, v, k))
            );
        }
        let (tx, ty) = (
            bx + bw + 0.45 * f + 0.65 * f * tick_chars(&bar.axis) as f64 + 1.5 * f,
            t + h / 2.0,
        );
        let _ = writeln!(
            self.doc,
            "<text x=\"{tx:.2}\" y=\"{ty:.2}\" text-anchor=\"middle\" transform=\"rotate(-90 {tx:.2} {ty:.2})\">{}</text>",
            rich(&axis_title(&bar.title, k), f)
        );
    }

    /// A legend box inside the plot area, in whichever corner covers the fewest of
    /// `points` (screen positions).
    /// `outside`: right of the plot area instead, at its top.
    fn legend(&mut self, entries: &[LegendEntry], points: &[(f64, f64)], outside: bool) {
        if entries.is_empty() {
            return;
        }
        let f = self.m.font;
        let row = 1.25 * f;
        let sample = 2.4 * f;
        let w = legend_width(entries, f);
        let h = row * entries.len() as f64 + 0.4 * f;
        let inset = 0.4 * f;
        let beside = [(self.left + self.width + 0.6 * f, self.top)];
        let inside = [
            (self.left + self.width - w - inset, self.top + inset),
            (self.left + inset, self.top + inset),
            (
                self.left + self.width - w - inset,
                self.top + self.height - h - inset,
            ),
            (self.left + inset, self.top + self.height - h - inset),
        ];
        let covered = |(x, y): (f64, f64)| {
            points
                .iter()
                .filter(|(px, py)| (x..=x + w).contains(px) && (y..=y + h).contains(py))
                .count()
        };
        let corners: &[(f64, f64)] = if outside { &beside } else { &inside };
        let (x, y) = corners
            .iter()
            .copied()
            .min_by_key(|&c| covered(c))
            .unwrap_or(corners[0]);
        let _ = writeln!(
            self.doc,
            "<rect x=\"{x:.2}\" y=\"{y:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" fill=\"white\" fill-opacity=\"0.9\" stroke=\"#888\" stroke-width=\"{:.2}\"/>",
            0.05 * f
        );
        for (i, e) in entries.iter().enumerate() {
            let ly = y + 0.2 * f + row * (i as f64 + 0.5);
            let lx = x + 0.4 * f;
            match e.mark {
                EntryMark::Line(dash) => {
                    let _ = writeln!(
                        self.doc,
                        "<line x1=\"{lx:.2}\" y1=\"{ly:.2}\" x2=\"{:.2}\" y2=\"{ly:.2}\" stroke=\"{}\" stroke-width=\"{:.2}\"{}/>",
                        lx + sample,
                        rgb(e.colour),
                        self.m.line,
                        dash.attribute(self.m.line)
                    );
                }
                EntryMark::Point => {
                    self.point(lx + sample / 2.0, ly, 0.0, e.colour);
                }
            }
            let _ = writeln!(
                self.doc,
                "<text x=\"{:.2}\" y=\"{:.2}\">{}</text>",
                lx + sample + 0.4 * f,
                ly + 0.35 * f,
                rich(&e.label, f)
            );
        }
    }

    /// A measured point at (x, y) with an error bar `half` pt up and down.
    fn point(&mut self, x: f64, y: f64, half: f64, colour: (u8, u8, u8)) {
        let r = 0.28 * self.m.font;
        let s = 0.6 * self.m.line;
        let c = rgb(colour);
        if half > 0.0 {
            let _ = writeln!(
                self.doc,
                "<path d=\"M{x:.2},{:.2}V{:.2}M{:.2},{:.2}h{:.2}M{:.2},{:.2}h{:.2}\" stroke=\"{c}\" stroke-width=\"{s:.2}\" fill=\"none\"/>",
                y - half,
                y + half,
                x - r,
                y - half,
                2.0 * r,
                x - r,
                y + half,
                2.0 * r
            );
        }
        let _ = writeln!(
            self.doc,
            "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{r:.2}\" fill=\"white\" stroke=\"{c}\" stroke-width=\"{s:.2}\"/>"
        );
    }
}

/// The width of a legend box of `entries` at `font` pt.
fn legend_width(entries: &[LegendEntry], font: f64) -> f64 {
    2.4 * font
        + 0.9 * font
        + entries
            .iter()
            .map(|e| text_width(&e.label, font))
            .fold(0.0, f64::max)
}

/// A legend line.
struct LegendEntry {
    label: String,
    colour: (u8, u8, u8),
    mark: EntryMark,
}

/// What a legend line shows.
enum EntryMark {
    Line(Dash),
    Point,
}

/// The ticks of `axis` inside it, about `target` intervals; on a log axis of fewer than
/// four decades, 2 and 5 times each decade too.
fn axis_ticks(axis: &Axis, target: usize) -> Vec<f64> {
    let span = axis.hi - axis.lo;
    let mut ticks = axis.ticks(target);
    if axis.scale == Scale::Log && (axis.hi / axis.lo).log10() < 4.0 {
        let first = axis.lo.log10().floor() as i32;
        let last = axis.hi.log10().ceil() as i32;
        ticks = (first..=last)
            .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
            .collect();
    }
    ticks
        .into_iter()
        .filter(|&t| match axis.scale {
            Scale::Log => t >= axis.lo * (1.0 - 1e-9) && t <= axis.hi * (1.0 + 1e-9),
            Scale::Linear => t >= axis.lo - 1e-9 * span && t <= axis.hi + 1e-9 * span,
        })
        .collect()
}

/// The room a colour bar takes right of the plot area, with its ticks and title, pt.
fn bar_width(bar: &ColourBar, f: f64) -> f64 {
    1.2 * f + 0.9 * f + 0.45 * f + 0.65 * f * tick_chars(&bar.axis) as f64 + 1.9 * f
}

/// The characters of the widest tick label of `axis`.
fn tick_chars(axis: &Axis) -> usize {
    let ticks = axis_ticks(axis, 6);
    let k = power(axis, &ticks);
    ticks
        .iter()
        .map(|&v| tick_label(axis, v, k).chars().count())
        .max()
        .unwrap_or(1)
}

impl Chart {
    /// The chart as an SVG document in `style`.
    pub fn svg(&self, style: Style) -> String {
        let f = style.metrics().font;
        let mut entries: Vec<LegendEntry> = self
            .curves
            .iter()
            .filter(|c| !c.label.is_empty())
            .map(|c| LegendEntry {
                label: c.label.clone(),
                colour: c.colour,
                mark: EntryMark::Line(c.dash),
            })
            .collect();
        entries.extend(
            self.measured
                .iter()
                .filter(|m| !m.label.is_empty())
                .map(|m| LegendEntry {
                    label: m.label.clone(),
                    colour: m.colour,
                    mark: EntryMark::Point,
                }),
        );
        // More than five entries go right of the plot area, where they hide no curve.
        let outside = entries.len() > 5;
        let right = self.colour_bar.as_ref().map_or(0.0, |b| bar_width(b, f))
            + if outside {
                legend_width(&entries, f) + 0.6 * f
            } else {
                0.0
            };
        let mut lay = Layout::new(
            style,
            self.title.as_deref(),
            tick_chars(&self.y),
            right,
            0.0,
        );
        let line = lay.m.line;
        let (x, y) = (&self.x, &self.y);
        let mut screen = Vec::new();
        let _ = writeln!(
            lay.doc,
            "<clipPath id=\"plot\"><rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\"/></clipPath>\n<g clip-path=\"url(#plot)\">",
            lay.left, lay.top, lay.width, lay.height
        );
        for c in &self.curves {
            // Runs of finite points, each one polyline.
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for &(px, py) in &c.points {
                let p = (lay.px(x, px), lay.py(y, py));
                if finite(p) && finite((px, py)) {
                    if let Some(r) = runs.last_mut() {
                        r.push(p);
                    }
                } else if runs.last().is_some_and(|r| !r.is_empty()) {
                    runs.push(Vec::new());
                }
            }
            for run in runs.iter().filter(|r| !r.is_empty()) {
                let pts: Vec<String> = thin(run)
                    .iter()
                    .map(|(a, b)| format!("{a:.2},{b:.2}"))
                    .collect();
                let _ = writeln!(
                    lay.doc,
                    "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"{line:.2}\" stroke-linejoin=\"round\"{} points=\"{}\"/>",
                    rgb(c.colour),
                    c.dash.attribute(line),
                    pts.join(" ")
                );
                screen.extend(run.iter().step_by((run.len() / 200).max(1)));
            }
        }
        let _ = writeln!(lay.doc, "</g>");
        for m in &self.measured {
            for &(px, py, sigma) in &m.points {
                let (sx, sy) = (lay.px(x, px), lay.py(y, py));
                let half = (lay.py(y, py - sigma) - sy).abs();
                if finite((sx, sy)) {
                    let half = if half.is_finite() { half } else { 0.0 };
                    lay.point(sx, sy, half, m.colour);
                    screen.extend([(sx, sy), (sx, sy - half), (sx, sy + half)]);
                }
            }
        }
        lay.axes(x, y, &self.x_title, &self.y_title);
        lay.marks(x, &self.marks);
        if let Some(bar) = &self.colour_bar {
            lay.colour_bar(bar);
        }
        lay.legend(&entries, &screen, outside);
        lay.doc.finish()
    }
}

/// At most ~800 of `run`'s points, evenly strided, the last kept.
fn thin(run: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let stride = (run.len() / 800).max(1);
    let mut out: Vec<(f64, f64)> = run.iter().copied().step_by(stride).collect();
    if let Some(&last) = run.last()
        && out.last() != Some(&last)
    {
        out.push(last);
    }
    out
}

impl Map {
    /// The map as an SVG document in `style`.
    pub fn svg(&self, style: Style) -> String {
        let f = style.metrics().font;
        // A bar right of the plot area; classes in a row above it.
        let (right, above) = match &self.colouring {
            Colouring::Bar(b) => (bar_width(b, f), 0.0),
            Colouring::Classes(_) => (0.0, 1.5 * f),
        };
        let mut lay = Layout::new(
            style,
            self.title.as_deref(),
            tick_chars(&self.y),
            right,
            above,
        );
        let (x, y) = (&self.x, &self.y);
        let _ = writeln!(lay.doc, "<g shape-rendering=\"crispEdges\">");
        // Neighbours along x of one colour (consecutive cells of one row) are one rectangle.
        let mut merged: Vec<([f64; 4], (u8, u8, u8))> = Vec::new();
        for &[x0, x1, y0, y1, v] in &self.cells {
            let Some(colour) = self.colouring.of(v) else {
                continue;
            };
            match merged.last_mut() {
                Some((r, c)) if *c == colour && r[1] == x0 && r[2] == y0 && r[3] == y1 => {
                    r[1] = x1;
                }
                _ => merged.push(([x0, x1, y0, y1], colour)),
            }
        }
        for ([x0, x1, y0, y1], colour) in merged {
            let (a, b) = (lay.px(x, x0), lay.px(x, x1.min(x.hi)));
            let (top, bottom) = (lay.py(y, y1.min(y.hi)), lay.py(y, y0.max(y.lo)));
            let (w, h) = (b - a, bottom - top);
            if [a, top, w, h].iter().all(|v| v.is_finite()) && w > 0.0 && h > 0.0 {
                // A hair wider and taller, so that no seam shows between neighbours.
                let _ = writeln!(
                    lay.doc,
                    "<rect x=\"{a:.2}\" y=\"{top:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\"/>",
                    w + 0.05,
                    h + 0.05,
                    rgb(colour)
                );
            }
        }
        let _ = writeln!(lay.doc, "</g>");
        // Measured values: circles filled with their value's colour, ringed in white and
        // black so that they show on any colour of the map.
        let r = 0.4 * f;
        for &(mx, my, v) in &self.measured {
            let (cx, cy) = (lay.px(x, mx), lay.py(y, my));
            if let (true, Some(colour)) = (finite((cx, cy)), self.colouring.of(v)) {
                let _ = writeln!(
                    lay.doc,
                    "<circle cx=\"{cx:.2}\" cy=\"{cy:.2}\" r=\"{:.2}\" fill=\"white\"/><circle cx=\"{cx:.2}\" cy=\"{cy:.2}\" r=\"{r:.2}\" fill=\"{}\" stroke=\"black\" stroke-width=\"{:.2}\"/>",
                    r + 0.12 * f,
                    rgb(colour),
                    0.08 * f
                );
            }
        }
        lay.axes(x, y, &self.x_title, &self.y_title);
        lay.marks(x, &self.marks);
        match &self.colouring {
            Colouring::Bar(b) => lay.colour_bar(b),
            Colouring::Classes(classes) => {
                let mut kx = lay.left;
                let ky = lay.top - 1.35 * f;
                for (name, colour) in classes {
                    let _ = writeln!(
                        lay.doc,
                        "<rect x=\"{kx:.2}\" y=\"{ky:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\" stroke=\"black\" stroke-width=\"{:.2}\"/><text x=\"{:.2}\" y=\"{:.2}\">{}</text>",
                        0.9 * f,
                        0.9 * f,
                        rgb(*colour),
                        0.06 * f,
                        kx + 1.3 * f,
                        ky + 0.8 * f,
                        rich(name, f)
                    );
                    kx += 1.3 * f + text_width(name, f) + 1.2 * f;
                }
            }
        }
        lay.doc.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        Chart {
            title: None,
            x_title: ("t".into(), "d".into()),
            y_title: ("c".into(), "g/cm³".into()),
            x: Axis::linear(0.0, 30.0),
            y: range([0.0, 2.1e-7], false).unwrap(),
            curves: vec![Curve {
                label: "φ_ECM".into(),
                points: vec![(0.0, 0.0), (10.0, f64::NAN), (20.0, 1e-7), (30.0, 2e-7)],
                colour: PALETTE[0],
                dash: Dash::DashDot,
            }],
            measured: vec![Measured {
                label: "measured".into(),
                points: vec![(15.0, 1e-7, 1e-8)],
                colour: PALETTE[1],
            }],
            colour_bar: None,
            marks: vec![Mark {
                x: 25.0,
                note: "solver stopped".into(),
            }],
        }
    }

    /// Sizes are the style's in mm; the unit of small values goes into the title; a
    /// curve breaks where it is not finite; subscripts are lowered.
    #[test]
    fn a_chart_is_sized_ticked_and_titled_with_its_units() {
        let svg = chart().svg(Style::Paper { columns: 1 });
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert!(svg.contains("width=\"85mm\" height=\"62mm\""), "{svg}");
        assert!(svg.contains("font-size=\"8\""));
        assert!(svg.contains("c (10⁻⁷ g/cm³)"), "{svg}");
        assert!(svg.contains("t (d)"));
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        assert_eq!(
            svg.matches("<polyline").count(),
            2,
            "the NaN breaks the curve"
        );
        assert!(svg.contains(">ECM</tspan>"));
        assert!(svg.contains("stroke-dasharray"));
        assert!(svg.contains("solver stopped"));
        assert_eq!(
            svg.matches("<circle").count(),
            2,
            "the point and its legend entry"
        );
        let slide = chart().svg(Style::Slide);
        assert!(slide.contains("width=\"254mm\"") && slide.contains("font-size=\"20\""));
        assert!(slide.contains("sans-serif"));
        let two = chart().svg(Style::Paper { columns: 2 });
        assert!(two.contains("width=\"175mm\""));
    }

    #[test]
    fn titles_ticks_and_ranges() {
        assert_eq!(superscript(-7), "⁻⁷");
        assert_eq!(axis_title(&("φ".into(), "1".into()), 0), "φ");
        assert_eq!(
            axis_title(&("p".into(), "dyne/cm²".into()), 3),
            "p (10³ dyne/cm²)"
        );
        let a = range([0.1, 0.9], false).unwrap();
        assert_eq!(a.lo, 0.0);
        assert!((a.hi - 0.94).abs() < 1e-12);
        let neg = range([-3.0, -1.0], false).unwrap();
        assert!(neg.lo < -3.0 && neg.hi > -1.0);
        assert!(range([f64::NAN], false).is_none());
        let log = range([1e-6, 1e-5], true).unwrap();
        assert_eq!((log.lo, log.hi, log.scale), (1e-6, 1e-5, Scale::Log));
        assert_eq!(tick_label(&log, 1e-6, 0), "10⁻⁶");
        assert_eq!(tick_label(&log, 2e-6, 0), "2×10⁻⁶");
        assert_eq!(axis_ticks(&log, 6).len(), 4, "1, 2, 5 × 10⁻⁶ and 10⁻⁵");
        assert_eq!(tick_label(&Axis::linear(-1.0, 1.0), -0.5, 0), "−0.5");
        assert_eq!(rich("a_b c", 10.0).matches("<tspan").count(), 1);
        assert_eq!(rich("a_ b", 10.0), "a_ b");
    }

    /// A map colours its cells on its bar or by class, and leaves out a class it lacks.
    #[test]
    fn a_map_colours_by_bar_or_by_class() {
        let bar = ColourBar {
            title: ("p".into(), "dyne/cm²".into()),
            axis: Axis::linear(0.0, 10.0),
        };
        let mut map = Map {
            title: Some("p".into()),
            x_title: ("t".into(), "d".into()),
            y_title: ("X".into(), "cm".into()),
            x: Axis::linear(0.0, 1.0),
            y: Axis::linear(0.0, 1.0),
            cells: vec![[0.0, 0.5, 0.0, 1.0, 0.0], [0.5, 1.0, 0.0, 1.0, 10.0]],
            colouring: Colouring::Bar(bar),
            measured: vec![(0.25, 0.5, 10.0)],
            marks: vec![],
        };
        let svg = map.svg(Style::Paper { columns: 2 });
        // The cells take the colours of the bar's lowest and highest steps.
        let steps = ColourBar {
            title: (String::new(), String::new()),
            axis: Axis::linear(0.0, 10.0),
        };
        let (low, high) = (rgb(steps.level_colour(0.0)), rgb(steps.level_colour(10.0)));
        assert_eq!(low, rgb(viridis(0.5 / 32.0)));
        assert!(
            svg.contains(&format!("fill=\"{low}\"")) && svg.contains(&format!("fill=\"{high}\""))
        );
        assert!(svg.contains(">p (dyne/cm²)<"), "{svg}");
        // The measured value 10 is drawn in the bar's top colour over the cell of 0.
        assert_eq!(svg.matches(&format!("fill=\"{high}\" stroke")).count(), 1);
        map.colouring = Colouring::Classes(vec![("isotropic".into(), (255, 255, 255))]);
        let svg = map.svg(Style::Slide);
        assert_eq!(svg.matches("fill=\"rgb(255,255,255)\"").count(), 2, "{svg}");
        assert!(svg.contains(">isotropic<"));
    }
}
