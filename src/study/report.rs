//! The `reproduce` report: SVG figures in the paper's style, written by hand, and a
//! Markdown page with the claim verdicts.
//!
//! - probe curves of the four fractions over time: solid φ_n, dashed φ_v, dotted φ_q,
//!   dash-dot φ_ECM;
//! - kymographs (t horizontal, x vertical) of ξ, p and c.

use crate::study::claims::ClaimResult;
use crate::study::series::{Frames, Series};
use std::fmt::Write as _;

pub(crate) const W: f64 = 520.0;
pub(crate) const H: f64 = 320.0;
pub(crate) const LEFT: f64 = 70.0;
pub(crate) const RIGHT: f64 = 20.0;
pub(crate) const TOP: f64 = 30.0;
pub(crate) const BOTTOM: f64 = 45.0;

/// Dash patterns of φ_n, φ_v, φ_q, φ_ECM (solid, dashed, dotted, dash-dot).
pub const DASHES: [&str; 4] = ["", "7,4", "1.5,3", "9,3,1.5,3"];
/// Legend labels of the fractions.
pub const LABELS: [&str; 4] = ["φ_n", "φ_v", "φ_q", "φ_ECM"];

/// `s` escaped for SVG text.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// "Nice" tick values covering [lo, hi].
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

/// A tick's label: plain for 0.01 … 10⁴, else `2.5e-7` (`1e-8`, not `1.0e-8`).
pub(crate) fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&v.abs()) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.1e}").replace(".0e", "e")
    }
}

/// The SVG attribute of a dash pattern of [`DASHES`] ("" for a solid line).
pub(crate) fn dasharray(dash: &str) -> String {
    if dash.is_empty() {
        String::new()
    } else {
        format!(" stroke-dasharray=\"{dash}\"")
    }
}

/// The figure's frame and title (W × H pixels, white background).
pub(crate) fn header(out: &mut String, title: &str) {
    let _ = write!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"serif\" font-size=\"12\">\n\
         <rect width=\"{W}\" height=\"{H}\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"13\">{}</text>\n",
        W / 2.0,
        esc(title)
    );
}

/// Axes box with ticks over the data ranges `x` and `y`, and the axis labels.
pub(crate) fn axes(out: &mut String, x: (f64, f64), y: (f64, f64), xlabel: &str, ylabel: &str) {
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let _ = writeln!(
        out,
        "<rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"black\"/>"
    );
    for t in ticks(x.0, x.1, 6) {
        let px = LEFT + (t - x.0) / (x.1 - x.0) * pw;
        let _ = writeln!(
            out,
            "<line x1=\"{px:.1}\" y1=\"{:.1}\" x2=\"{px:.1}\" y2=\"{:.1}\" stroke=\"black\"/><text x=\"{px:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            TOP + ph,
            TOP + ph - 5.0,
            TOP + ph + 15.0,
            fmt_tick(t)
        );
    }
    for t in ticks(y.0, y.1, 5) {
        let py = TOP + ph - (t - y.0) / (y.1 - y.0) * ph;
        let _ = writeln!(
            out,
            "<line x1=\"{LEFT}\" y1=\"{py:.1}\" x2=\"{:.1}\" y2=\"{py:.1}\" stroke=\"black\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            LEFT + 5.0,
            LEFT - 4.0,
            py + 4.0,
            fmt_tick(t)
        );
    }
    let _ = writeln!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n\
         <text x=\"14\" y=\"{:.1}\" text-anchor=\"middle\" transform=\"rotate(-90 14 {:.1})\">{}</text>",
        LEFT + pw / 2.0,
        H - 8.0,
        esc(xlabel),
        TOP + ph / 2.0,
        TOP + ph / 2.0,
        esc(ylabel)
    );
}

/// Probe fractions over time, one line style per fraction.
pub fn probe_svg(s: &Series) -> String {
    let mut out = String::new();
    header(
        &mut out,
        &format!("{}: volume fractions at x = L/2", s.name),
    );
    let t_end = s.end_days.max(s.last_t()).max(1e-9);
    let y_max = s
        .phi
        .iter()
        .flat_map(|p| p.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let y_max = if y_max > 0.0 { y_max * 1.05 } else { 1.0 };
    axes(
        &mut out,
        (0.0, t_end),
        (0.0, y_max),
        "t (days)",
        "volume fraction",
    );
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let mut legend = format!(
        "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"88\" height=\"66\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#999\"/>\n",
        W - RIGHT - 100.0,
        TOP + 4.0
    );
    // At most ~600 points per curve.
    let stride = (s.t.len() / 600).max(1);
    for (eta, dash) in DASHES.iter().enumerate() {
        let mut pts = String::new();
        for i in (0..s.t.len())
            .step_by(stride)
            .chain(s.t.len().checked_sub(1))
        {
            let px = LEFT + s.t[i] / t_end * pw;
            let py = TOP + ph - s.phi[i][eta] / y_max * ph;
            if px.is_finite() && py.is_finite() {
                let _ = write!(pts, "{px:.1},{py:.1} ");
            }
        }
        let dasharray = dasharray(dash);
        let _ = writeln!(
            out,
            "<polyline fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"{dasharray} points=\"{}\"/>",
            pts.trim_end()
        );
        let ly = TOP + 14.0 + 16.0 * eta as f64;
        let lx = W - RIGHT - 95.0;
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
        let px = LEFT + stop.t_days / t_end * pw;
        let _ = writeln!(
            out,
            "<line x1=\"{px:.1}\" y1=\"{TOP}\" x2=\"{px:.1}\" y2=\"{:.1}\" stroke=\"red\" stroke-dasharray=\"2,2\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"red\">solver stopped</text>",
            TOP + ph,
            px + 3.0,
            TOP + 12.0
        );
    }
    out.push_str("</svg>\n");
    out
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

/// Colour of `v` in [0, 1] on a viridis-like ramp.
fn ramp(v: f64) -> (u8, u8, u8) {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = v * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Levels of the colour scale (runs of equal level are merged into one rectangle).
const LEVELS: f64 = 24.0;

/// A kymograph of `field`: time horizontal, x vertical (x = 0, the wall, at the bottom).
pub fn kymograph_svg(name: &str, frames: &Frames, field: Field, end_days: f64) -> String {
    let mut out = String::new();
    let (title, unit) = match field {
        Field::Xi => ("ξ (white: isotropic ξ = 1, black: anisotropic ξ = 0)", ""),
        Field::Pressure => ("pressure p", "dyne/cm²"),
        Field::Oxygen => ("O₂ concentration c", "g/cm³"),
    };
    header(&mut out, &format!("{name}: {title}"));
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
    let (pw, ph) = (W - LEFT - RIGHT - 60.0, H - TOP - BOTTOM);
    // Cell edges in time: frame k covers [t_k, t_{k+1}).
    let tx = |t: f64| LEFT + t / t_end * pw;
    let xy = |x: f64| TOP + ph - x / l * ph;
    let color = |v: f64| -> (u8, u8, u8) {
        if field == Field::Xi {
            if v >= 0.5 { (255, 255, 255) } else { (0, 0, 0) }
        } else {
            ramp(((v - lo) / (hi - lo) * LEVELS).floor() / (LEVELS - 1.0))
        }
    };
    let level = |v: f64| -> i64 {
        if field == Field::Xi {
            i64::from(v >= 0.5)
        } else {
            ((v - lo) / (hi - lo) * LEVELS).floor() as i64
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
                let (r, g, b) = color(values[k][i]);
                let _ = writeln!(
                    out,
                    "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"rgb({r},{g},{b})\"/>",
                    tx(t0),
                    xy(x1),
                    (tx(t1.min(t_end)) - tx(t0)).max(0.1),
                    (xy(x0) - xy(x1)).max(0.1)
                );
                k = j;
            }
        }
    }
    out.push_str("</g>\n");
    let pw_full = W - LEFT - RIGHT - 60.0;
    let _ = writeln!(
        out,
        "<rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{pw_full}\" height=\"{ph}\" fill=\"none\" stroke=\"black\"/>"
    );
    for t in ticks(0.0, t_end, 6) {
        let px = tx(t);
        let _ = writeln!(
            out,
            "<line x1=\"{px:.1}\" y1=\"{:.1}\" x2=\"{px:.1}\" y2=\"{:.1}\" stroke=\"black\"/><text x=\"{px:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            TOP + ph,
            TOP + ph + 4.0,
            TOP + ph + 16.0,
            fmt_tick(t)
        );
    }
    for x in ticks(0.0, l, 4) {
        let py = xy(x);
        let _ = writeln!(
            out,
            "<line x1=\"{:.1}\" y1=\"{py:.1}\" x2=\"{LEFT}\" y2=\"{py:.1}\" stroke=\"black\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            LEFT - 4.0,
            LEFT - 6.0,
            py + 4.0,
            fmt_tick(x)
        );
    }
    let _ = writeln!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">t (days)</text>\n\
         <text x=\"14\" y=\"{:.1}\" text-anchor=\"middle\" transform=\"rotate(-90 14 {:.1})\">x (cm)</text>",
        LEFT + pw / 2.0,
        H - 8.0,
        TOP + ph / 2.0,
        TOP + ph / 2.0
    );
    if field != Field::Xi {
        // Colour bar.
        let bx = LEFT + pw_full + 15.0;
        let n = LEVELS as usize;
        for q in 0..n {
            let (r, g, b) = ramp(q as f64 / (LEVELS - 1.0));
            let y = TOP + ph - (q + 1) as f64 * ph / LEVELS;
            let _ = writeln!(
                out,
                "<rect x=\"{bx:.1}\" y=\"{y:.2}\" width=\"12\" height=\"{:.2}\" fill=\"rgb({r},{g},{b})\"/>",
                ph / LEVELS + 0.3
            );
        }
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>\n<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>\n<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>",
            bx - 6.0,
            TOP - 4.0,
            esc(&format!("{hi:.2e}")),
            bx - 6.0,
            TOP + ph + 12.0,
            esc(&format!("{lo:.2e}")),
            bx - 6.0,
            TOP + ph + 24.0,
            esc(unit)
        );
    }
    out.push_str("</svg>\n");
    out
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

    #[test]
    fn ticks_are_round() {
        assert_eq!(
            ticks(0.0, 30.0, 6),
            vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
        );
        let t = ticks(0.0, 0.1, 4);
        assert_eq!(t.len(), 5);
        assert!((t[3] - 0.075).abs() < 1e-12);
        assert_eq!(fmt_tick(2.5e-6), "2.5e-6");
    }
}
