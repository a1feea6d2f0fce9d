//! The `reproduce` report: SVG figures in the paper's style (drawn through
//! [`crate::plot`]), and a Markdown page with the claim verdicts
//! ([`super::reproduction`] writes them).
//!
//! - probe curves of the four fractions over time: solid φ_n, dashed φ_v, dotted φ_q,
//!   dash-dot φ_ECM;
//! - kymographs (t horizontal, x vertical) of ξ, p and c.

use crate::model::units::Unit;
use crate::plot::axes::{self, Axis, TickStyle};
use crate::plot::colour::{rgb, viridis};
use crate::plot::format;
use crate::plot::svg::{self, Frame, dasharray, esc};
use crate::study::claims::ClaimResult;
use crate::study::series::{Frames, Series};
use std::fmt::Write as _;

/// The frame of the report's figures: 520 × 320 px.
pub(crate) const FRAME: Frame = Frame {
    width: 520.0,
    height: 320.0,
    left: 70.0,
    right: 20.0,
    top: 30.0,
    bottom: 45.0,
};

/// Dash patterns of φ_n, φ_v, φ_q, φ_ECM (solid, dashed, dotted, dash-dot).
pub(crate) const DASHES: [&str; 4] = ["", "7,4", "1.5,3", "9,3,1.5,3"];
/// Legend labels of the fractions.
pub(crate) const LABELS: [&str; 4] = ["φ_n", "φ_v", "φ_q", "φ_ECM"];

/// Probe fractions over time, one line style per fraction.
pub fn probe_svg(s: &Series) -> String {
    let f = FRAME;
    let mut out = f.begin(&format!("{}: volume fractions at x = L/2", s.name));
    let t_end = s.end_days.max(s.last_t()).max(1e-9);
    let y_max = s
        .phi
        .iter()
        .flat_map(|p| p.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let y_max = if y_max > 0.0 { y_max * 1.05 } else { 1.0 };
    axes::draw(
        &mut out,
        &f,
        &Axis::linear(0.0, t_end),
        &Axis::linear(0.0, y_max),
        "t (days)",
        "volume fraction",
    );
    let (right, top) = (f.width - f.right, f.top);
    let mut legend = format!(
        "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"88\" height=\"66\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#999\"/>\n",
        right - 100.0,
        top + 4.0
    );
    // At most ~600 points per curve.
    let stride = (s.t.len() / 600).max(1);
    for (eta, dash) in DASHES.iter().enumerate() {
        let pts = svg::points(
            (0..s.t.len())
                .step_by(stride)
                .chain(s.t.len().checked_sub(1))
                .map(|i| (f.x(s.t[i] / t_end), f.y(s.phi[i][eta] / y_max))),
        );
        let dasharray = dasharray(dash);
        let _ = writeln!(
            out,
            "<polyline fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"{dasharray} points=\"{pts}\"/>"
        );
        let ly = top + 14.0 + 16.0 * eta as f64;
        let lx = right - 95.0;
        let _ = writeln!(
            legend,
            "<line x1=\"{lx}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"black\" stroke-width=\"1.5\"{dasharray}/><text x=\"{}\" y=\"{}\">{}</text>",
            lx + 30.0,
            lx + 36.0,
            ly + 4.0,
            LABELS[eta]
        );
    }
    out.push_str(&legend);
    if let Some(stop) = &s.stop {
        let px = f.x(stop.t_days / t_end);
        if px.is_finite() {
            let _ = writeln!(
                out,
                "<line x1=\"{px:.1}\" y1=\"{top}\" x2=\"{px:.1}\" y2=\"{:.1}\" stroke=\"red\" stroke-dasharray=\"2,2\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"red\">solver stopped</text>",
                top + f.plot_height(),
                px + 3.0,
                top + 12.0
            );
        }
    }
    out.finish()
}

/// Which field a kymograph shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// The isotropy indicator ξ (1 isotropic, 0 anisotropic).
    Xi,
    /// The pressure p, dyne/cm².
    Pressure,
    /// The O₂ concentration c, g/cm³.
    Oxygen,
}

/// Levels of the colour scale (runs of equal level are merged into one rectangle).
const LEVELS: f64 = 24.0;

/// A kymograph of `field`: time horizontal, x vertical (x = 0, the wall, at the bottom).
pub(crate) fn kymograph_svg(name: &str, frames: &Frames, field: Field, end_days: f64) -> String {
    let (title, unit) = match field {
        Field::Xi => ("ξ (white: isotropic ξ = 1, black: anisotropic ξ = 0)", ""),
        Field::Pressure => ("pressure p", Unit::DynePerSquareCentimetre.cgs()),
        Field::Oxygen => ("O₂ concentration c", Unit::Oxygen.cgs()),
    };
    // The plot area leaves 60 px on the right for the colour bar.
    let f = Frame {
        right: FRAME.right + 60.0,
        ..FRAME
    };
    let mut out = f.begin(&format!("{name}: {title}"));
    out.push_str("<g shape-rendering=\"crispEdges\">\n");
    let nt = frames.t.len();
    let nx = frames.x.len();
    let l = frames.x.last().copied().unwrap_or(1.0);
    let t_end = end_days
        .max(frames.t.last().copied().unwrap_or(0.0))
        .max(1e-9);
    let values: Vec<Vec<f64>> = match field {
        Field::Xi => frames
            .xi
            .iter()
            .map(|r| r.iter().map(|&v| f64::from(v)).collect())
            .collect(),
        Field::Pressure => frames.p.clone(),
        Field::Oxygen => frames.c.clone(),
    };
    let finite = values.iter().flatten().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (lo, hi) = if field == Field::Xi {
        (0.0, 1.0)
    } else if lo < hi {
        (lo, hi)
    } else {
        (lo.min(0.0), lo.max(0.0) + 1e-30)
    };
    let (time, space) = (Axis::linear(0.0, t_end), Axis::linear(0.0, l));
    // Cell edges in time: frame k covers [t_k, t_{k+1}).
    let tx = |t: f64| f.x(time.fraction(t));
    let xy = |x: f64| f.y(space.fraction(x));
    let level = |v: f64| -> i64 {
        if field == Field::Xi {
            i64::from(v >= 0.5)
        } else {
            ((v - lo) / (hi - lo) * LEVELS).floor() as i64
        }
    };
    let color = |v: f64| -> (u8, u8, u8) {
        if field == Field::Xi {
            if v >= 0.5 { (255, 255, 255) } else { (0, 0, 0) }
        } else {
            level_colour(level(v) as f64)
        }
    };
    // At most ~60 rows: every `stride`-th node.
    let stride = nx.div_ceil(60).max(1);
    if nt > 0 && nx > 1 {
        for i in (0..nx).step_by(stride) {
            let half = 0.5 * stride as f64 * (frames.x[1] - frames.x[0]);
            let x0 = (frames.x[i] - half).max(0.0);
            let x1 = (frames.x[i] + half).min(l);
            let mut k = 0;
            while k < nt {
                let lev = level(values[k][i]);
                let mut j = k + 1;
                while j < nt && level(values[j][i]) == lev {
                    j += 1;
                }
                let t0 = frames.t[k];
                let t1 = if j < nt {
                    frames.t[j]
                } else if nt > 1 {
                    frames.t[nt - 1] + (frames.t[nt - 1] - frames.t[nt - 2])
                } else {
                    t_end
                };
                let (x, y) = (tx(t0), xy(x1));
                let (w, h) = ((tx(t1.min(t_end)) - x).max(0.1), (xy(x0) - y).max(0.1));
                if [x, y, w, h].iter().all(|v| v.is_finite()) {
                    let _ = writeln!(
                        out,
                        "<rect x=\"{x:.2}\" y=\"{y:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" fill=\"{}\"/>",
                        rgb(color(values[k][i]))
                    );
                }
                k = j;
            }
        }
    }
    out.push_str("</g>\n");
    f.outline(&mut out);
    axes::x_ticks(&mut out, &f, &time, 6, TickStyle::Outward, format::tick);
    axes::y_ticks(&mut out, &f, &space, 4, TickStyle::Outward, format::tick);
    axes::labels(&mut out, &f, "t (days)", "x (cm)");
    if field != Field::Xi {
        // Colour bar.
        let (top, ph) = (f.top, f.plot_height());
        let bx = f.x(1.0) + 15.0;
        for q in 0..LEVELS as usize {
            let y = top + ph - (q + 1) as f64 * ph / LEVELS;
            let _ = writeln!(
                out,
                "<rect x=\"{bx:.1}\" y=\"{y:.2}\" width=\"12\" height=\"{:.2}\" fill=\"{}\"/>",
                ph / LEVELS + 0.3,
                rgb(level_colour(q as f64))
            );
        }
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>\n<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>\n<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>",
            bx - 6.0,
            top - 4.0,
            esc(&format!("{hi:.2e}")),
            bx - 6.0,
            top + ph + 12.0,
            esc(&format!("{lo:.2e}")),
            bx - 6.0,
            top + ph + 24.0,
            esc(unit)
        );
    }
    out.finish()
}

/// The colour of level `q` of [`LEVELS`] (0 lowest): viridis at q/(LEVELS − 1).
fn level_colour(q: f64) -> (u8, u8, u8) {
    viridis((q / (LEVELS - 1.0)) as f32)
}

/// One preset's line in the report.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// Preset name.
    pub name: String,
    /// Its description.
    pub description: String,
    /// The paper's figures it corresponds to.
    pub figures: Vec<String>,
    /// Accepted steps.
    pub steps: u64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// What the user should know about the run.
    pub warnings: Vec<String>,
}

/// The Markdown report; figure files are `figures/<name>-{probe,xi,p,c}.svg`.
pub fn markdown(
    claims: &[ClaimResult],
    runs: &[(&Series, &RunInfo)],
    command: &str,
    model: &str,
    wall_s: f64,
) -> String {
    let mut md = String::new();
    let passed = claims.iter().filter(|c| c.pass).count();
    let _ = writeln!(
        md,
        "# poromix: reproduction of the paper's claims\n\n\
         Generated by `{command}` in {wall_s:.1} s (wall), with {model}. The claims are those of\n\
         MODEL.md §7, evaluated from the recorded runs by `src/study/claims.rs` (probe at x = L/2,\n\
         ξ over the whole domain). **{passed} of {} claims pass.**\n",
        claims.len()
    );
    md.push_str("| # | verdict | figure | claim | measured |\n|---|---|---|---|---|\n");
    for c in claims {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            c.id,
            if c.pass { "PASS" } else { "**FAIL**" },
            c.figure,
            c.statement.replace('|', "\\|"),
            c.measured_with_validity().replace('|', "\\|")
        );
    }
    md.push_str(
        "\n## Runs\n\nProbe curves: solid φ_n, dashed φ_v, dotted φ_q, dash-dot φ_ECM. \
         Kymographs: time horizontal, x vertical (x = 0, the scaffold wall, at the bottom).\n",
    );
    for (s, info) in runs {
        let status = match &s.stop {
            Some(stop) => format!(
                "**stopped** at day {:.2}, x = {:.4} cm (node {}): {}",
                stop.t_days, stop.x_cm, stop.node, stop.cause
            ),
            None if s.completed() => format!("completed to day {:.2}", s.last_t()),
            None => format!("ended at day {:.2}", s.last_t()),
        };
        let _ = writeln!(
            md,
            "\n### {}\n\n{} (paper: {}).\n\n{}; {} steps, {:.2} s.\n",
            s.name,
            info.description,
            info.figures.join(", "),
            status,
            info.steps,
            info.wall_s
        );
        for w in &info.warnings {
            let _ = writeln!(md, "- warning: {w}");
        }
        if !info.warnings.is_empty() {
            md.push('\n');
        }
        for kind in ["probe", "xi", "p", "c"] {
            let _ = writeln!(md, "![{} {kind}](figures/{}-{kind}.svg)", s.name, s.name);
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::series::Stop;

    fn series() -> Series {
        let mut s = Series::new(
            "demo",
            2.0,
            1.0,
            crate::study::output::FieldGrid::new(6.0, 1.0),
        );
        s.nodes = 3;
        s.frames.x = vec![0.0, 0.05, 0.1];
        for i in 0..=8 {
            let t = i as f64 * 0.25;
            s.t.push(t);
            s.phi.push([0.01 * t, 0.005, 0.002, 0.001]);
            s.frames.t.push(t);
            s.frames.xi.push(vec![1, u8::from(i < 4), 0]);
            s.frames.p.push(vec![0.0, t, 2.0 * t]);
            s.frames.c.push(vec![1.0, 1.0, 1.0]);
        }
        s
    }

    #[test]
    fn probe_figure_has_four_styled_curves_and_marks_a_stop() {
        let mut s = series();
        let svg = probe_svg(&s);
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<polyline").count(), 4);
        for d in &DASHES[1..] {
            assert!(svg.contains(&format!("stroke-dasharray=\"{d}\"")));
        }
        assert!(!svg.contains("NaN"));
        s.stop = Some(Stop {
            t_days: 1.0,
            x_cm: 0.1,
            node: 2,
            cause: "x".into(),
        });
        assert!(probe_svg(&s).contains("solver stopped"));
    }

    #[test]
    fn kymographs_merge_runs_and_survive_constant_fields() {
        let s = series();
        let xi = kymograph_svg("demo", &s.frames, Field::Xi, 2.0);
        // Node 0: one white run; node 1: white then black; node 2: one black run.
        assert_eq!(xi.matches("fill=\"rgb(").count(), 4);
        let c = kymograph_svg("demo", &s.frames, Field::Oxygen, 2.0);
        assert!(!c.contains("NaN") && !c.contains("inf"));
        let p = kymograph_svg("demo", &s.frames, Field::Pressure, 2.0);
        assert!(p.contains("dyne/cm²"));
        let empty = kymograph_svg("demo", &Frames::default(), Field::Pressure, 2.0);
        assert!(empty.ends_with("</svg>\n"));
    }
}
