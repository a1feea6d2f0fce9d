//! What `poromix steady` prints and writes: the table of steady states, `states.csv`,
//! `branches.csv`, the events as text and the bifurcation diagram.

use crate::analysis::continuation::{Branch, BranchPoint, Continuation, Event, Scale};
use crate::analysis::states::{
    Analysis, MAX_DEGENERATE, Regime, RegimeStates, Stability, ZERO_EIGENVALUE_TOL,
};
use crate::artifacts::rows;
use crate::model::laws::N;
use crate::model::params::Kinematics;
use crate::plot::axes::{self, Axis, TickStyle};
use crate::plot::format::{self, short};
use crate::plot::svg::{self, Frame, esc};
use nalgebra::Complex;
use std::fmt::Write as _;

/// `branches.csv`: one row per branch point ([`rows::branch_columns`],
/// [`rows::BranchTail`]).
pub fn branches_csv(spec: &Continuation, branches: &[Branch]) -> String {
    let mut out = rows::header_line(&rows::branch_columns(&spec.key)).unwrap_or_default();
    for b in branches {
        for p in &b.points {
            let tail = rows::BranchTail {
                phi_n: p.phi[0],
                phi_v: p.phi[1],
                phi_q: p.phi[2],
                phi_ecm: p.phi[3],
                max_re_lambda: p.leading.re,
                max_re_lambda_im: p.leading.im,
                stable: p.stability.word().to_string(),
                self_consistent: p.self_consistent,
                event: p.event.map(|e| e.tag()).unwrap_or_default(),
            };
            // Writing into memory fails only for a row that is not one record.
            out.extend(
                rows::branch_line(b.id, &b.regime.tag(), p.value, &tail).unwrap_or_default(),
            );
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// `states.csv`: one row per steady state of [`analyse`](crate::analysis::states::analyse)
/// ([`rows::StateRow`]).
pub fn states_csv(a: &Analysis) -> String {
    let mut table = Vec::new();
    for RegimeStates { regime, states, .. } in &a.regimes {
        for s in states {
            let l = &s.eigenvalues;
            table.push(rows::StateRow {
                regime: regime.tag(),
                phi_n: s.phi[0],
                phi_v: s.phi[1],
                phi_q: s.phi[2],
                phi_ecm: s.phi[3],
                phi_fl: s.phi_fl(),
                r: s.r,
                r_bar: a.system.r_bar,
                lambda1_re: l[0].re,
                lambda1_im: l[0].im,
                lambda2_re: l[1].re,
                lambda2_im: l[1].im,
                lambda3_re: l[2].re,
                lambda3_im: l[2].im,
                lambda4_re: l[3].re,
                lambda4_im: l[3].im,
                stable: s.stability.word().to_string(),
                self_consistent: s.self_consistent,
            });
        }
    }
    rows::table(&table)
}

/// The eigenvalues as text: real ones as numbers, a complex pair once as `a±bi`.
pub(crate) fn eigenvalues_text(l: &[Complex<f64>; 4]) -> String {
    let scale = l.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mut parts = Vec::new();
    let mut skip = false;
    for (i, z) in l.iter().enumerate() {
        if skip {
            skip = false;
            continue;
        }
        if z.im.abs() <= 1e-12 * scale || !z.im.is_finite() {
            parts.push(short(z.re));
        } else {
            parts.push(format!("{}±{:.4e}i", short(z.re), z.im.abs()));
            // The conjugate is next (same real part).
            skip = l
                .get(i + 1)
                .is_some_and(|w| (w.im + z.im).abs() <= 1e-9 * scale);
        }
    }
    parts.join(", ")
}

/// The printed table of [`analyse`](crate::analysis::states::analyse)'s result: every regime's states with their fractions,
/// eigenvalues, stability and self-consistency, then the self-consistent set.
pub fn table(name: &str, a: &Analysis) -> String {
    let sys = &a.system;
    let mut out = String::new();
    let kin = match sys.kinematics {
        Kinematics::Small => "small strain",
        Kinematics::Finite => "finite strain",
    };
    let _ = writeln!(
        out,
        "steady {name}: homogeneous steady states of the well-mixed ODEs (uniform fields, no transport)"
    );
    let _ = writeln!(
        out,
        "  c = c_ext = {:.4e} g/cm³ ({} c_thr = {:.4e}: H_c = {}); T_b = {} dyne/cm², p = 0; {kin}",
        sys.c_ext,
        if sys.implied_oxygenation() { ">" } else { "<=" },
        sys.c_thr,
        u8::from(sys.implied_oxygenation()),
        sys.traction
    );
    let _ = writeln!(
        out,
        "  r = |(T_b + G)/H_A − g_n φ_n| against r̄ = {:.4e}; eigenvalues in 1/s; zero means |Re λ| <= {:.1e}",
        sys.r_bar,
        ZERO_EIGENVALUE_TOL * sys.rate_scale()
    );
    for RegimeStates {
        regime,
        states,
        more_degenerate,
    } in &a.regimes
    {
        let _ = writeln!(out);
        let _ = writeln!(out, "regime {} ({})", regime.label(), regime.words());
        let _ = writeln!(
            out,
            // "r/r̄" has a combining macron: 4 chars, 3 columns wide.
            "  {:>2}  {:<11} {:<11} {:<11} {:<11} {:<11} {:<12} {:<9} self-consistent",
            "#", "phi_n", "phi_v", "phi_q", "phi_ecm", "phi_fl", "r/r̄", "stability"
        );
        for (i, s) in states.iter().enumerate() {
            let _ = writeln!(
                out,
                "  {:>2}  {:<11} {:<11} {:<11} {:<11} {:<11} {:<11} {:<9} {}",
                i + 1,
                short(s.phi[0]),
                short(s.phi[1]),
                short(s.phi[2]),
                short(s.phi[3]),
                short(s.phi_fl()),
                short(s.r / sys.r_bar),
                s.stability.word(),
                if s.self_consistent { "yes" } else { "no" }
            );
            let _ = writeln!(
                out,
                "      λ: {}{}",
                eigenvalues_text(&s.eigenvalues),
                if s.degenerate {
                    "  (a zero eigenvalue: not an isolated state)"
                } else {
                    ""
                }
            );
        }
        if *more_degenerate > 0 {
            let _ = writeln!(
                out,
                "  … and {more_degenerate} more states with a zero eigenvalue: a continuum of steady states (k_deg = 0 or k_apo = 0?); only {MAX_DEGENERATE} shown"
            );
        }
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "self-consistent steady states (the regime their own r and c_ext imply; states on r = r̄ are not searched)"
    );
    let mut any = false;
    for RegimeStates { regime, states, .. } in &a.regimes {
        for (i, s) in states.iter().enumerate().filter(|(_, s)| s.self_consistent) {
            any = true;
            let _ = writeln!(
                out,
                "  {} #{}: φ = ({}, {}, {}, {}), {}, max Re λ = {}",
                regime.label(),
                i + 1,
                short(s.phi[0]),
                short(s.phi[1]),
                short(s.phi[2]),
                short(s.phi[3]),
                s.stability.word(),
                short(s.max_real())
            );
        }
    }
    if !any {
        let _ = writeln!(out, "  none");
    }
    out
}

/// The branches' events as text lines, one per event.
pub fn events_text(spec: &Continuation, branches: &[Branch]) -> String {
    let mut out = String::new();
    for b in branches {
        let first = &b.points[0];
        let last = &b.points[b.points.len() - 1];
        let _ = writeln!(
            out,
            "branch {} ({}{}): {} {} → {}, {} points, {} → {}",
            b.id,
            b.regime.label(),
            if b.trivial { ", trivial" } else { "" },
            spec.key,
            short(first.value),
            short(last.value),
            b.points.len(),
            first.stability.word(),
            last.stability.word()
        );
        for (p, e) in b.events() {
            let _ = writeln!(
                out,
                "    {:<18} at {} = {}: φ_n = {}, max Re λ = {}{}",
                e.tag(),
                spec.key,
                short(p.value),
                short(p.phi[N]),
                short(p.leading.re),
                if p.leading.im.abs() > 0.0 {
                    format!(" ± {:.3e}i", p.leading.im.abs())
                } else {
                    String::new()
                }
            );
        }
    }
    out
}

/// Colours of the regimes, in the order of [`Regime::ALL`].
const COLOURS: [&str; 4] = ["#1f6fb4", "#c62828", "#2e8b3e", "#7e57c2"];

fn colour(r: Regime) -> &'static str {
    let i = Regime::ALL.iter().position(|&x| x == r).unwrap_or(0);
    COLOURS[i]
}

/// The bifurcation diagram: steady φ_n against the parameter (log axis for a log range),
/// stable solid, unstable dashed, marginal dotted; one colour per regime; thick where the
/// state is self-consistent, thin and pale where it is not; folds ○, Hopf ◇, branch points
/// □, switching events ▲. Only the branches that are self-consistent somewhere are drawn
/// (all of them when none is); `branches.csv` holds every branch. `preset_value` marks the
/// preset's own value with a grey line.
pub fn bifurcation_svg(
    name: &str,
    spec: &Continuation,
    branches: &[Branch],
    preset_value: Option<f64>,
) -> String {
    let f = Frame {
        width: 720.0,
        height: 420.0,
        left: 70.0,
        right: 190.0,
        top: 34.0,
        bottom: 48.0,
    };
    let shown: Vec<&Branch> = if branches.iter().any(Branch::ever_self_consistent) {
        branches
            .iter()
            .filter(|b| b.ever_self_consistent())
            .collect()
    } else {
        branches.iter().collect()
    };
    let y_max = shown
        .iter()
        .flat_map(|b| b.points.iter().map(|p| p.phi[N]))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let y_max = if y_max > 0.0 { y_max * 1.08 } else { 1.0 };
    // A little room below 0, so that the trivial branch stands clear of the frame.
    let y_min = -0.03 * y_max;
    let x_axis = Axis {
        lo: spec.lo,
        hi: spec.hi,
        scale: match spec.scale {
            Scale::Linear => axes::Scale::Linear,
            Scale::Log => axes::Scale::Log,
        },
    };
    let y_axis = Axis::linear(y_min, y_max);
    let px = |s: f64| f.x(s.clamp(0.0, 1.0));
    let py = |v: f64| f.y(y_axis.fraction(v).clamp(0.0, 1.0));
    let mut out = f.begin(&format!(
        "{name}: steady φ_n against {} (well-mixed limit)",
        spec.key
    ));
    f.outline(&mut out);
    // Decades (about 8 intervals) on a log axis, about 6 round steps on a linear one.
    let x_target = match spec.scale {
        Scale::Log => 8,
        Scale::Linear => 6,
    };
    axes::x_ticks(&mut out, &f, &x_axis, x_target, format::tick);
    axes::y_ticks(&mut out, &f, &y_axis, 5, TickStyle::Inward, format::tick);
    let scale_word = match spec.scale {
        Scale::Log => " (log scale)",
        Scale::Linear => "",
    };
    axes::labels(
        &mut out,
        &f,
        &format!("{}{scale_word}", spec.key),
        "steady φ_n",
    );
    let (top, bottom) = (f.top, f.top + f.plot_height());
    if let Some(v) = preset_value.filter(|v| (spec.lo..=spec.hi).contains(v)) {
        let x = px(spec.coordinate(v));
        if x.is_finite() {
            let _ = writeln!(
                out,
                "<line x1=\"{x:.1}\" y1=\"{top}\" x2=\"{x:.1}\" y2=\"{bottom:.1}\" stroke=\"#999\" stroke-dasharray=\"2,3\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"#777\" font-size=\"10\">preset</text>",
                x + 3.0,
                top + 11.0
            );
        }
    }
    // Curves: runs of segments of equal style.
    let style = |p: &BranchPoint| (p.stability, p.self_consistent);
    for b in &shown {
        let pts = &b.points;
        let mut i = 0;
        while i + 1 < pts.len() {
            // A segment takes the style of its end that is not an event point.
            let seg = |k: usize| {
                if pts[k].event.is_some() && k + 1 < pts.len() {
                    style(&pts[k + 1])
                } else {
                    style(&pts[k])
                }
            };
            let st = seg(i);
            let mut j = i + 1;
            while j + 1 < pts.len() && seg(j) == st {
                j += 1;
            }
            let line = svg::points(pts[i..=j].iter().map(|p| (px(p.s), py(p.phi[N]))));
            let dash = match st.0 {
                Stability::Stable => "",
                Stability::Unstable => " stroke-dasharray=\"7,4\"",
                _ => " stroke-dasharray=\"1.5,3\"",
            };
            let (width, opacity) = if st.1 { (2.2, 1.0) } else { (1.0, 0.4) };
            let _ = writeln!(
                out,
                "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"{width}\" stroke-opacity=\"{opacity}\"{dash} points=\"{line}\"/>",
                colour(b.regime),
            );
            i = j;
        }
        for (p, e) in b.events() {
            let (x, y) = (px(p.s), py(p.phi[N]));
            if !svg::finite((x, y)) {
                continue;
            }
            let c = colour(b.regime);
            let mark = match e {
                Event::Fold => format!(
                    "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4.5\" fill=\"white\" stroke=\"{c}\" stroke-width=\"1.5\"/>"
                ),
                Event::Hopf => format!(
                    "<polygon points=\"{x:.1},{:.1} {:.1},{y:.1} {x:.1},{:.1} {:.1},{y:.1}\" fill=\"white\" stroke=\"{c}\" stroke-width=\"1.5\"/>",
                    y - 5.0,
                    x + 5.0,
                    y + 5.0,
                    x - 5.0
                ),
                Event::Branch => format!(
                    "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"8\" height=\"8\" fill=\"white\" stroke=\"{c}\" stroke-width=\"1.5\"/>",
                    x - 4.0,
                    y - 4.0
                ),
                Event::SwitchAnisotropy | Event::SwitchOxygen => format!(
                    "<polygon points=\"{x:.1},{:.1} {:.1},{:.1} {:.1},{:.1}\" fill=\"{c}\"/>",
                    y - 5.0,
                    x + 4.5,
                    y + 3.5,
                    x - 4.5,
                    y + 3.5
                ),
                _ => String::new(),
            };
            if !mark.is_empty() {
                let _ = writeln!(out, "{mark}");
            }
        }
    }
    // Legend: one row per regime shown, then the line styles and the markers.
    let lx = f.width - f.right + 14.0;
    let cx = lx + 13.0;
    let mut rows: Vec<(String, String)> = Vec::new();
    let mut regimes: Vec<Regime> = Vec::new();
    for b in &shown {
        if !regimes.contains(&b.regime) {
            regimes.push(b.regime);
        }
    }
    let line = |colour: &str, dash: &str, w: f64, o: f64| {
        format!(
            "<line x1=\"{lx}\" y1=\"0\" x2=\"{}\" y2=\"0\" stroke=\"{colour}\" stroke-width=\"{w}\" stroke-opacity=\"{o}\"{dash}/>",
            lx + 26.0
        )
    };
    for r in regimes {
        rows.push((line(colour(r), "", 2.2, 1.0), r.label()));
    }
    rows.push((line("black", "", 2.2, 1.0), "stable".into()));
    rows.push((
        line("black", " stroke-dasharray=\"7,4\"", 2.2, 1.0),
        "unstable".into(),
    ));
    rows.push((line("black", "", 1.0, 0.4), "not self-consistent".into()));
    rows.push((
        format!("<circle cx=\"{cx}\" cy=\"0\" r=\"4.5\" fill=\"white\" stroke=\"black\" stroke-width=\"1.5\"/>"),
        "fold".into(),
    ));
    rows.push((
        format!(
            "<rect x=\"{}\" y=\"-4\" width=\"8\" height=\"8\" fill=\"white\" stroke=\"black\" stroke-width=\"1.5\"/>",
            cx - 4.0
        ),
        "branch point".into(),
    ));
    rows.push((
        format!(
            "<polygon points=\"{cx},-5 {},0 {cx},5 {},0\" fill=\"white\" stroke=\"black\" stroke-width=\"1.5\"/>",
            cx + 5.0,
            cx - 5.0
        ),
        "Hopf".into(),
    ));
    rows.push((
        format!(
            "<polygon points=\"{cx},-5 {},3.5 {},3.5\" fill=\"black\"/>",
            cx + 4.5,
            cx - 4.5
        ),
        "switch: r = r̄, c = c_thr".into(),
    ));
    for (k, (svg, text)) in rows.iter().enumerate() {
        let y = top + 8.0 + 17.0 * k as f64;
        let _ = writeln!(
            out,
            "<g transform=\"translate(0 {y:.1})\">{svg}<text x=\"{:.1}\" y=\"4\" font-size=\"11\">{}</text></g>",
            lx + 32.0,
            esc(text)
        );
    }
    out.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector4;

    #[test]
    fn the_diagram_leaves_out_points_that_are_not_finite() {
        let spec = Continuation {
            key: "cells.k_g".into(),
            lo: 1e-8,
            hi: 1e-4,
            scale: Scale::Log,
        };
        let point = |s: f64, phi_n: f64, event: Option<Event>| BranchPoint {
            value: spec.value(s),
            s,
            phi: Vector4::new(phi_n, 0.0, 0.0, 0.0),
            leading: Complex::new(-1.0, 0.0),
            stability: Stability::Stable,
            self_consistent: true,
            r_margin: 1.0,
            event,
        };
        let branch = Branch {
            id: 1,
            regime: Regime::ALL[0],
            trivial: false,
            points: vec![
                point(0.0, 0.1, None),
                point(f64::NAN, f64::NAN, Some(Event::Fold)),
                point(0.5, f64::INFINITY, Some(Event::Hopf)),
                point(1.0, 0.2, None),
            ],
        };
        let svg = bifurcation_svg("toy", &spec, &[branch], Some(1e-6));
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
        assert!(svg.contains("points=\"70.0,"));
        // No fold marker (its point is NaN); the Hopf point is clamped to the frame.
        assert!(!svg.contains("r=\"4.5\" fill=\"white\" stroke=\"#1f6fb4\""));
    }
}
