//! The one SVG toolkit of the figures: the document writer, the figure's frame and its
//! elements ([`svg`]), the
//! axes with their ticks ([`axes`]), the colour map ([`colour`], which the explorer's
//! heatmaps read too), the numbers' formats ([`format`](mod@format)) and the text every
//! writer puts out ([`text`]: what XML allows, display width). The `reproduce` report, the
//! steady states' bifurcation diagram, the sensitivity charts and the viscosity figures
//! draw through it; the explorer's screen picture is a document of it too.

pub mod axes;
pub mod colour;
pub mod export;
pub mod figure;
pub mod format;
pub mod svg;
pub mod text;
