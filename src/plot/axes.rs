//! Axes: the one tick algorithm ([`ticks`]: round steps of 1, 2, 2.5 or 5 × 10ᵏ), on a
//! linear or a logarithmic [`Axis`] (whose ticks are the whole decades among the ticks of
//! log₁₀), and the ticks and labels drawn on a [`Frame`].

use crate::plot::format;
use crate::plot::svg::{Frame, esc};
use std::fmt::Write as _;

/// Round tick values covering [lo, hi], about `target` intervals apart: multiples of the
/// smallest step 1, 2, 2.5, 5 or 10 × 10ᵏ at least (hi − lo)/target. Just `[lo]` for an
/// empty or non-finite range.
pub fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if hi <= lo || !lo.is_finite() || !hi.is_finite() {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// How an axis maps its values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linearly.
    Linear,
    /// Logarithmically (both ends > 0).
    Log,
}

/// One axis: the values from `lo` to `hi` on a scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// The value at the axis' start.
    pub lo: f64,
    /// The value at its end (> lo).
    pub hi: f64,
    /// Linear or logarithmic.
    pub scale: Scale,
}

impl Axis {
    /// A linear axis over [lo, hi].
    pub fn linear(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            scale: Scale::Linear,
        }
    }

    /// Where `v` lies along the axis: 0 at lo, 1 at hi.
    pub(crate) fn fraction(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log => (v / self.lo).ln() / (self.hi / self.lo).ln(),
        }
    }

    /// About `target` intervals of ticks ([`ticks`]); on a log axis the whole decades among
    /// the ticks of log₁₀ v, or the linear ticks when fewer than two decades lie inside.
    pub fn ticks(&self, target: usize) -> Vec<f64> {
        if self.scale == Scale::Log {
            let decades: Vec<f64> = ticks(self.lo.log10(), self.hi.log10(), target)
                .into_iter()
                .filter(|e| e.fract() == 0.0)
                .map(|e| 10f64.powi(e as i32))
                .collect();
            if decades.len() >= 2 {
                return decades;
            }
        }
        ticks(self.lo, self.hi, target)
    }
}

/// How ticks are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TickStyle {
    /// A 5 px mark inside the plot area.
    Inward,
    /// A grey line across the plot area (y only; x ticks are drawn inward).
    Grid,
}

/// The x axis' ticks along the bottom of `frame`, drawn inward, labelled by `label`.
pub(crate) fn x_ticks(
    out: &mut String,
    frame: &Frame,
    axis: &Axis,
    target: usize,
    label: impl Fn(f64) -> String,
) {
    let bottom = frame.top + frame.plot_height();
    let (mark, text) = (bottom - 5.0, bottom + 15.0);
    for t in axis.ticks(target) {
        let px = frame.x(axis.fraction(t));
        if !px.is_finite() {
            continue;
        }
        let _ = writeln!(
            out,
            "<line x1=\"{px:.1}\" y1=\"{bottom:.1}\" x2=\"{px:.1}\" y2=\"{mark:.1}\" stroke=\"black\"/><text x=\"{px:.1}\" y=\"{text:.1}\" text-anchor=\"middle\">{}</text>",
            esc(&label(t))
        );
    }
}

/// The y axis' ticks along the left of `frame`, labelled by `label`.
pub(crate) fn y_ticks(
    out: &mut String,
    frame: &Frame,
    axis: &Axis,
    target: usize,
    style: TickStyle,
    label: impl Fn(f64) -> String,
) {
    let left = frame.left;
    for t in axis.ticks(target) {
        let py = frame.y(axis.fraction(t));
        if !py.is_finite() {
            continue;
        }
        let (line, text_x) = match style {
            TickStyle::Inward => (
                format!(
                    "x1=\"{left}\" y1=\"{py:.1}\" x2=\"{:.1}\" y2=\"{py:.1}\" stroke=\"black\"",
                    left + 5.0
                ),
                left - 4.0,
            ),
            TickStyle::Grid => (
                format!(
                    "x1=\"{left}\" y1=\"{py:.1}\" x2=\"{:.1}\" y2=\"{py:.1}\" stroke=\"#ccc\"",
                    left + frame.plot_width()
                ),
                left - 4.0,
            ),
        };
        let _ = writeln!(
            out,
            "<line {line}/><text x=\"{text_x:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            py + 4.0,
            esc(&label(t))
        );
    }
}

/// The axis labels: `xlabel` centred below the plot area, `ylabel` turned along its left.
pub(crate) fn labels(out: &mut String, frame: &Frame, xlabel: &str, ylabel: &str) {
    let mid = frame.top + frame.plot_height() / 2.0;
    let _ = writeln!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n\
         <text x=\"14\" y=\"{mid:.1}\" text-anchor=\"middle\" transform=\"rotate(-90 14 {mid:.1})\">{}</text>",
        frame.left + frame.plot_width() / 2.0,
        frame.height - 8.0,
        esc(xlabel),
        esc(ylabel)
    );
}

/// The plot area's outline, inward ticks on both axes (about 6 along x, 5 along y,
/// labelled by [`format::tick`]) and the axis labels.
pub fn draw(out: &mut String, frame: &Frame, x: &Axis, y: &Axis, xlabel: &str, ylabel: &str) {
    frame.outline(out);
    x_ticks(out, frame, x, 6, format::tick);
    y_ticks(out, frame, y, 5, TickStyle::Inward, format::tick);
    labels(out, frame, xlabel, ylabel);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        assert_eq!(
            ticks(0.0, 30.0, 6),
            vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
        );
        let t = ticks(0.0, 0.1, 4);
        assert_eq!(t.len(), 5);
        assert!((t[3] - 0.075).abs() < 1e-12);
        assert_eq!(ticks(1.0, f64::NAN, 5), vec![1.0]);
    }

    #[test]
    fn a_log_axis_ticks_whole_decades() {
        let a = Axis {
            lo: 1e-8,
            hi: 1e-4,
            scale: Scale::Log,
        };
        let t = a.ticks(8);
        assert_eq!(t.len(), 5);
        assert!(
            t.iter()
                .zip(-8..=-4)
                .all(|(v, e)| (v / 10f64.powi(e) - 1.0).abs() < 1e-12)
        );
        assert!((a.fraction(1e-6) - 0.5).abs() < 1e-12);
        // Less than two decades: the linear ticks.
        let narrow = Axis {
            lo: 2.0,
            hi: 30.0,
            scale: Scale::Log,
        };
        assert_eq!(narrow.ticks(6), ticks(2.0, 30.0, 6));
        // Wide ranges: every few decades.
        let wide = Axis {
            lo: 1e-30,
            hi: 1e30,
            scale: Scale::Log,
        };
        assert!(wide.ticks(8).len() <= 9);
    }
}
