//! An SVG document ([`SvgDocument`], the one writer of every SVG poromix writes) and a
//! figure in it: its frame (size, margins, background and title), text escaping, dash
//! patterns and point lists. Points with a coordinate that is not finite are never
//! written: [`points`] leaves them out and [`finite`] tells a caller drawing a marker.

use std::fmt::Write as _;

/// `s` escaped for SVG text and attributes, with what XML does not allow replaced
/// ([`super::text::xml_safe`]): every SVG poromix writes is well formed.
pub(crate) fn esc(s: &str) -> String {
    super::text::xml_safe(s)
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The SVG attribute of a dash pattern such as `7,4` (nothing for "", a solid line).
pub(crate) fn dasharray(dash: &str) -> String {
    if dash.is_empty() {
        String::new()
    } else {
        format!(" stroke-dasharray=\"{dash}\"")
    }
}

/// Whether both coordinates of a point are finite (only such points are drawn).
pub fn finite((x, y): (f64, f64)) -> bool {
    x.is_finite() && y.is_finite()
}

/// The `points` attribute of a polyline, `x,y x,y …` with one decimal; the points with a
/// coordinate that is not finite are left out.
pub fn points(pts: impl IntoIterator<Item = (f64, f64)>) -> String {
    let mut out = String::new();
    for (x, y) in pts.into_iter().filter(|&p| finite(p)) {
        if !out.is_empty() {
            out.push(' ');
        }
        let _ = write!(out, "{x:.1},{y:.1}");
    }
    out
}

/// The font of a document's text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Font {
    /// The CSS font family list.
    pub family: &'static str,
    /// The size, px.
    pub size: u32,
}

/// The font of every report figure.
pub const FIGURE_FONT: Font = Font {
    family: "serif",
    size: 12,
};

/// An SVG document, written as text: [`SvgDocument::new`] opens its `svg` element, the
/// content is appended to it as to a `String` (it dereferences to one), and
/// [`SvgDocument::finish`] closes it. Every SVG poromix writes (the report figures, the
/// charts, the explorer's screen picture) is one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SvgDocument {
    text: String,
}

impl SvgDocument {
    /// A document of `width` × `height` px (its view box the same) whose text is in `font`.
    pub fn new(width: f64, height: f64, font: Font) -> Self {
        let (w, h) = (width, height);
        Self {
            text: format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"{}\" font-size=\"{}\">\n",
                font.family, font.size
            ),
        }
    }

    /// A document `mm.0` × `mm.1` mm wide and high whose user unit is the point: its view
    /// box `pt.0` × `pt.1` (the same size in pt), its text in `font` (size in pt).
    pub fn physical(mm: (f64, f64), pt: (f64, f64), font: Font) -> Self {
        Self {
            text: format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}mm\" height=\"{}mm\" viewBox=\"0 0 {:.2} {:.2}\" font-family=\"{}\" font-size=\"{}\">\n",
                mm.0, mm.1, pt.0, pt.1, font.family, font.size
            ),
        }
    }

    /// Closes the document: its text.
    pub fn finish(mut self) -> String {
        self.text.push_str("</svg>\n");
        self.text
    }
}

/// The document's text so far, appended to as a `String`.
impl std::ops::Deref for SvgDocument {
    type Target = String;

    fn deref(&self) -> &String {
        &self.text
    }
}

/// The document's text so far, appended to as a `String`.
impl std::ops::DerefMut for SvgDocument {
    fn deref_mut(&mut self) -> &mut String {
        &mut self.text
    }
}

/// A figure of `width` × `height` pixels whose plot area lies inside the margins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Width, px.
    pub width: f64,
    /// Height, px.
    pub height: f64,
    /// Margin left of the plot area, px.
    pub left: f64,
    /// Margin right of it, px.
    pub right: f64,
    /// Margin above it, px.
    pub top: f64,
    /// Margin below it, px.
    pub bottom: f64,
}

impl Frame {
    /// The plot area's width, px.
    pub(crate) fn plot_width(&self) -> f64 {
        self.width - self.left - self.right
    }

    /// The plot area's height, px.
    pub(crate) fn plot_height(&self) -> f64 {
        self.height - self.top - self.bottom
    }

    /// The abscissa, px, of the fraction `f` of the plot area's width (0 at its left side).
    pub fn x(&self, f: f64) -> f64 {
        self.left + f * self.plot_width()
    }

    /// The ordinate, px, of the fraction `f` of the plot area's height (0 at its bottom).
    pub fn y(&self, f: f64) -> f64 {
        self.top + self.plot_height() - f * self.plot_height()
    }

    /// Opens the figure: its document ([`FIGURE_FONT`]), a white background and `title`
    /// centred on top; [`SvgDocument::finish`] closes it.
    pub fn begin(&self, title: &str) -> SvgDocument {
        let (w, h) = (self.width, self.height);
        let mut doc = SvgDocument::new(w, h, FIGURE_FONT);
        let _ = write!(
            doc,
            "<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n\
             <text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"13\">{}</text>\n",
            w / 2.0,
            esc(title)
        );
        doc
    }

    /// The plot area's outline.
    pub(crate) fn outline(&self, out: &mut String) {
        let _ = writeln!(
            out,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
            self.left,
            self.top,
            self.plot_width(),
            self.plot_height()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_leave_out_what_is_not_finite() {
        let p = points([
            (1.0, 2.0),
            (f64::NAN, 1.0),
            (3.0, f64::INFINITY),
            (4.04, 5.06),
        ]);
        assert_eq!(p, "1.0,2.0 4.0,5.1");
        assert_eq!(points([(f64::NAN, 0.0)]), "");
        assert_eq!(esc("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        assert_eq!(dasharray(""), "");
        assert_eq!(dasharray("7,4"), " stroke-dasharray=\"7,4\"");
    }

    #[test]
    fn a_frame_maps_fractions_to_its_plot_area() {
        let f = Frame {
            width: 520.0,
            height: 320.0,
            left: 70.0,
            right: 20.0,
            top: 30.0,
            bottom: 45.0,
        };
        assert_eq!((f.x(0.0), f.x(1.0)), (70.0, 500.0));
        assert_eq!((f.y(0.0), f.y(1.0)), (275.0, 30.0));
        let mut s = f.begin("a & b");
        f.outline(&mut s);
        let s = s.finish();
        assert!(s.starts_with("<svg") && s.contains("a &amp; b") && s.ends_with("</svg>\n"));
    }
}
