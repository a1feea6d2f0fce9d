//! SVG documents written out as PNG (rasterised by resvg, feature `png`) or PDF (converted
//! by svg2pdf, feature `pdf`), both through one SVG parser (usvg) and the fonts embedded in
//! the program: DejaVu Sans, Serif and Sans Mono (assets/fonts/, licence in
//! assets/fonts/LICENSE-DejaVu.txt). No system font is looked at, so a file is the same on
//! every machine, a bare server included. `serif` is DejaVu Serif, `sans-serif` DejaVu Sans,
//! `monospace` DejaVu Sans Mono, and a family none of them is falls back to DejaVu Serif;
//! a character a face lacks is drawn from another face that has it.

/// The most pixels [`to_png`] draws: 2²⁶ (67 million, 256 MiB of RGBA), e.g. a 480×120
/// screen at scale 2; a 1000×1000 one would take 2.3 GB.
pub const PNG_MAX_PIXELS: u64 = 1 << 26;

/// Why a PNG or a PDF was not made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// A scale that is not a positive finite number.
    #[error("PNG scale {0}: must be positive")]
    Scale(f32),
    /// A scale too large for the picture's size.
    #[error("PNG scale {0}: too large")]
    ScaleTooLarge(f32),
    /// More pixels than [`PNG_MAX_PIXELS`].
    #[error(
        "a PNG of {width} × {height} px is too large (at most {PNG_MAX_PIXELS} pixels): draw a smaller screen, or an SVG"
    )]
    TooLarge {
        /// Width, px.
        width: u32,
        /// Height, px.
        height: u32,
    },
    /// The rasteriser could not make a canvas of the size.
    #[error("a PNG of {width} × {height} px cannot be drawn")]
    NoCanvas {
        /// Width, px.
        width: u32,
        /// Height, px.
        height: u32,
    },
    /// The SVG did not parse, or the PNG or PDF did not encode (what the library said).
    #[error("{0}")]
    Library(String),
    /// This build has no rasteriser or no PDF writer.
    #[error("this build writes no {0} (built without the feature `{1}`): write FILE.svg")]
    NotBuilt(&'static str, &'static str),
}

/// The fonts embedded in the program, with the family each is.
#[cfg(any(feature = "png", feature = "pdf"))]
const FONTS: [&[u8]; 4] = [
    include_bytes!("../../assets/fonts/DejaVuSansMono.ttf"),
    include_bytes!("../../assets/fonts/DejaVuSansMono-Bold.ttf"),
    include_bytes!("../../assets/fonts/DejaVuSans.ttf"),
    include_bytes!("../../assets/fonts/DejaVuSerif.ttf"),
];

/// `svg` parsed, its text laid out in the embedded fonts.
#[cfg(any(feature = "png", feature = "pdf"))]
fn parse(svg: &str) -> Result<usvg::Tree, ExportError> {
    let mut db = usvg::fontdb::Database::new();
    for face in FONTS {
        db.load_font_data(face.to_vec());
    }
    db.set_serif_family("DejaVu Serif");
    db.set_sans_serif_family("DejaVu Sans");
    db.set_monospace_family("DejaVu Sans Mono");
    let options = usvg::Options {
        font_family: "DejaVu Serif".to_string(),
        fontdb: std::sync::Arc::new(db),
        ..usvg::Options::default()
    };
    usvg::Tree::from_str(svg, &options).map_err(|e| ExportError::Library(e.to_string()))
}

#[cfg(feature = "png")]
use resvg::usvg;
#[cfg(all(feature = "pdf", not(feature = "png")))]
use svg2pdf::usvg;

/// `svg` rasterised as a PNG, `scale` pixels per SVG unit (the picture is its `width` ×
/// `height` times `scale`, rounded). An error for SVG that does not parse, a `scale` that
/// is not positive, or a picture over [`PNG_MAX_PIXELS`].
#[cfg(feature = "png")]
pub fn to_png(svg: &str, scale: f32) -> Result<Vec<u8>, ExportError> {
    use resvg::tiny_skia;
    if !(scale.is_finite() && scale > 0.0) {
        return Err(ExportError::Scale(scale));
    }
    let tree = parse(svg)?;
    let px = |side: f32| {
        let v = (side * scale).round().max(1.0);
        (v.is_finite() && v <= u32::MAX as f32)
            .then_some(v as u32)
            .ok_or(ExportError::ScaleTooLarge(scale))
    };
    let (width, height) = (px(tree.size().width())?, px(tree.size().height())?);
    if u64::from(width) * u64::from(height) > PNG_MAX_PIXELS {
        return Err(ExportError::TooLarge { width, height });
    }
    let mut pixmap =
        tiny_skia::Pixmap::new(width, height).ok_or(ExportError::NoCanvas { width, height })?;
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| ExportError::Library(e.to_string()))
}

/// This build draws no PNG.
#[cfg(not(feature = "png"))]
pub fn to_png(_svg: &str, _scale: f32) -> Result<Vec<u8>, ExportError> {
    Err(ExportError::NotBuilt("PNG", "png"))
}

/// `svg` as a one-page PDF of its size (an SVG unit is a CSS pixel, 1/96 in), the text
/// kept as text in the embedded fonts (subset).
#[cfg(feature = "pdf")]
pub fn to_pdf(svg: &str) -> Result<Vec<u8>, ExportError> {
    let tree = parse(svg)?;
    svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions { dpi: 96.0 },
    )
    .map_err(|e| ExportError::Library(e.to_string()))
}

/// This build writes no PDF.
#[cfg(not(feature = "pdf"))]
pub fn to_pdf(_svg: &str) -> Result<Vec<u8>, ExportError> {
    Err(ExportError::NotBuilt("PDF", "pdf"))
}

#[cfg(all(test, any(feature = "png", feature = "pdf")))]
mod tests {
    use super::*;

    /// A text in `family` as PNG pixels.
    #[cfg(feature = "png")]
    fn drawn(family: &str, text: &str) -> Vec<u8> {
        let svg = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"60\" height=\"20\" font-family=\"{family}\" font-size=\"14\"><text x=\"2\" y=\"15\">{text}</text></svg>"
        );
        to_png(&svg, 2.0).unwrap()
    }

    /// The three generic families are three different embedded faces, an unknown family is
    /// the serif one, and Greek is drawn in each (not as the missing glyph).
    #[cfg(feature = "png")]
    #[test]
    fn each_generic_family_is_an_embedded_face() {
        let serif = drawn("serif", "Rag φ");
        let sans = drawn("sans-serif", "Rag φ");
        let mono = drawn("monospace", "Rag φ");
        assert!(serif != sans && sans != mono && serif != mono);
        assert_eq!(drawn("No Such Font", "Rag φ"), serif);
        assert_eq!(drawn("DejaVu Sans", "Rag φ"), sans);
        let missing = drawn("serif", "\u{0378}");
        let blank = drawn("serif", " ");
        for c in ["ξ", "φ", "₂", "²", "μ", "–"] {
            for family in ["serif", "sans-serif"] {
                let g = drawn(family, c);
                assert!(g != blank && g != missing, "{c} in {family}");
            }
        }
        assert!(to_png("<svg", 2.0).is_err());
        assert_eq!(to_png("", 0.0).unwrap_err(), ExportError::Scale(0.0));
    }

    /// A PDF is one page of the SVG's size (in points: 96 px = 72 pt) with its text in an
    /// embedded font.
    #[cfg(feature = "pdf")]
    #[test]
    fn a_pdf_is_one_page_with_the_fonts_embedded() {
        let svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"192\" height=\"96\" font-family=\"serif\" font-size=\"12\"><text x=\"10\" y=\"40\">φ_n (t)</text></svg>";
        let pdf = to_pdf(svg).unwrap();
        let text = String::from_utf8_lossy(&pdf);
        assert!(text.starts_with("%PDF-"));
        assert!(text.contains("/MediaBox [0 0 144 72]"), "{}", &text[..400]);
        assert!(text.contains("DejaVuSerif"));
        assert!(text.contains("/FontFile2"));
        assert!(to_pdf("<svg").is_err());
    }
}
