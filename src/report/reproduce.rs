//! The `reproduce` report: SVG figures in the paper's style (drawn through
//! [`crate::plot`]), and a Markdown page with the claim verdicts
//! ([`super::reproduction`] writes them).
//!
//! - probe curves of the four fractions over time: solid φ_n, dashed φ_v, dotted φ_q,
//!   dash-dot φ_ECM;
//! - kymographs (t horizontal, x vertical) of ξ, p and c.

use crate::model::units::Unit;
use crate::plot::axes::Axis;
use crate::plot::figure::{
    Chart, ColourBar, Colouring, Curve, Dash, Map, Mark, PALETTE, Style, range,
};
use crate::plot::svg::Frame;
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
/// The style of the report's figures: a two-column journal figure (175 mm, serif at 9 pt).
const STYLE: Style = Style::Paper { columns: 2 };

/// Probe fractions over time, one line style per fraction (solid φ_n, dashed φ_v, dotted
/// φ_q, dash-dot φ_ECM), drawn as `poromix figure` draws a run's probe.
pub fn probe_svg(s: &Series) -> String {
    let t_end = s.end_days.max(s.last_t()).max(1e-9);
    let names = ["φ_n", "φ_v", "φ_q", "φ_ECM"];
    let curves: Vec<Curve> = (0..4)
        .map(|eta| Curve {
            label: names[eta].to_string(),
            points: s.t.iter().zip(&s.phi).map(|(t, p)| (*t, p[eta])).collect(),
            colour: PALETTE[eta],
            dash: Dash::nth(eta),
        })
        .collect();
    let y = range(
        curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)),
        false,
    )
    .unwrap_or(Axis::linear(0.0, 1.0));
    Chart {
        title: Some(format!("{}: volume fractions at x = L/2", s.name)),
        x_title: ("t".into(), "d".into()),
        y_title: ("volume fraction".into(), "1".into()),
        x: Axis::linear(0.0, t_end),
        y,
        curves,
        measured: Vec::new(),
        colour_bar: None,
        marks: s
            .stop
            .iter()
            .map(|stop| Mark {
                x: stop.t_days,
                note: format!("solver stopped, day {:.2}", stop.t_days),
            })
            .collect(),
    }
    .svg(STYLE)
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

/// A kymograph of `field`: time horizontal, x vertical (x = 0, the wall, at the bottom),
/// drawn as `poromix figure --kind kymograph` draws a run's: ξ in its two classes, p and c
/// on a colour bar.
pub(crate) fn kymograph_svg(name: &str, frames: &Frames, field: Field, end_days: f64) -> String {
    let (title, symbol, unit) = match field {
        Field::Xi => ("ξ", "ξ", ""),
        Field::Pressure => ("pressure p", "p", Unit::DynePerSquareCentimetre.cgs()),
        Field::Oxygen => ("O₂ concentration c", "c", Unit::Oxygen.cgs()),
    };
    let values: Vec<Vec<f64>> = match field {
        Field::Xi => frames
            .xi
            .iter()
            .map(|r| r.iter().map(|&v| f64::from(v)).collect())
            .collect(),
        Field::Pressure => frames.p.clone(),
        Field::Oxygen => frames.c.clone(),
    };
    let nt = frames.t.len();
    let l = frames.x.last().copied().unwrap_or(1.0);
    let t_end = end_days
        .max(frames.t.last().copied().unwrap_or(0.0))
        .max(1e-9);
    // Row by row (node by node), so that equal colours along t merge.
    let mut cells = Vec::new();
    for (i, &x) in frames.x.iter().enumerate() {
        let lo = if i == 0 {
            0.0
        } else {
            0.5 * (x + frames.x[i - 1])
        };
        let hi = frames.x.get(i + 1).map_or(x, |n| 0.5 * (x + n));
        for (k, row) in values.iter().enumerate() {
            let t0 = frames.t[k];
            let t1 = if k + 1 < nt {
                frames.t[k + 1]
            } else if k > 0 {
                t0 + (t0 - frames.t[k - 1])
            } else {
                t_end
            };
            if let Some(&v) = row.get(i) {
                cells.push([t0, t1.min(t_end), lo, hi, v]);
            }
        }
    }
    let colouring = if field == Field::Xi {
        Colouring::xi()
    } else {
        Colouring::bar_over(&cells, (symbol.to_string(), unit.to_string())).unwrap_or(
            Colouring::Bar(ColourBar {
                title: (symbol.to_string(), unit.to_string()),
                axis: Axis::linear(0.0, 1.0),
            }),
        )
    };
    Map {
        title: Some(format!("{name}: {title}")),
        x_title: ("t".into(), "d".into()),
        y_title: ("x".into(), "cm".into()),
        x: Axis::linear(0.0, t_end),
        y: Axis::linear(0.0, if l > 0.0 { l } else { 1.0 }),
        cells,
        colouring,
        measured: Vec::new(),
        marks: Vec::new(),
    }
    .svg(STYLE)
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
        // Solid, and three dash patterns.
        let dashes: std::collections::BTreeSet<&str> = svg
            .split("stroke-dasharray=\"")
            .skip(1)
            .map(|rest| rest.split('"').next().unwrap())
            .collect();
        assert_eq!(dashes.len(), 3, "{dashes:?}");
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
        // Node 0: one isotropic run; node 1: isotropic then anisotropic; node 2: one
        // anisotropic run; and the key's two swatches.
        assert_eq!(xi.matches("fill=\"rgb(").count(), 4 + 2, "{xi}");
        let c = kymograph_svg("demo", &s.frames, Field::Oxygen, 2.0);
        assert!(!c.contains("NaN") && !c.contains("inf"));
        let p = kymograph_svg("demo", &s.frames, Field::Pressure, 2.0);
        assert!(p.contains("dyne/cm²"));
        let empty = kymograph_svg("demo", &Frames::default(), Field::Pressure, 2.0);
        assert!(empty.ends_with("</svg>\n"));
    }
}
