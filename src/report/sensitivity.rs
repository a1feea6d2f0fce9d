//! The study's report: one chart per outcome ([`chart_svg`], [`chart2_svg`]) and
//! `SENSITIVITY.md` ([`markdown`]), written as one set, `DIR/report/` ([`write()`]).

use crate::artifacts::atomic::Staged;
use crate::artifacts::lock::Lock;
use crate::artifacts::names::{
    CHARTS_DIR, DATAPACKAGE_JSON, INDICES_CSV, INDICES2_CSV, REPORT_DIR, SENSITIVITY_MD,
};
use crate::artifacts::rows::{MorrisRow, PairRow, SobolRow};
use crate::artifacts::schema::{self, Table};
use crate::plot::axes::{self, Axis, TickStyle};
use crate::plot::svg::{Frame, esc};
use crate::stats::design::{
    BOOTSTRAP_RESAMPLES, CONFIDENCE, Design, MORRIS_MATTERS, MORRIS_NONLINEAR, Method,
    SOBOL_MATTERS, SOBOL_WIDE,
};
use crate::stats::indices::{FactorIndex, OutcomeIndices, indices, indices_csv, indices2_csv};
use crate::stats::runs::Timing;
use crate::stats::samples::Samples;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One outcome's second-order indices as an SVG bar chart: per pair of factors, `S_ij`
/// with its interval as a whisker; `None` without second-order indices.
pub fn chart2_svg(design: &Design, o: &OutcomeIndices) -> Option<String> {
    if o.second.is_empty() {
        return None;
    }
    let pairs = o.second.len();
    let f = Frame {
        width: (70.0 + 20.0 + 26.0 * pairs as f64).max(560.0),
        height: 360.0,
        left: 70.0,
        right: 20.0,
        top: 36.0,
        bottom: 120.0,
    };
    let (w, h, left, top) = (f.width, f.height, f.left, f.top);
    let (pw, ph) = (f.plot_width(), f.plot_height());
    let mut s = f.begin(&format!(
        "{}: second-order Sobol indices ({} runs)",
        o.outcome,
        design.rows()
    ));
    let ymin = o.second.iter().map(|p| p.lo).fold(0.0, f64::min).max(-0.5);
    let ymax = o
        .second
        .iter()
        .map(|p| p.hi)
        .fold(0.1_f64, f64::max)
        .min(1.0);
    let y_axis = Axis::linear(ymin, ymax);
    let py = |v: f64| f.y(y_axis.fraction(v.clamp(ymin, ymax)));
    f.outline(&mut s);
    axes::y_ticks(&mut s, &f, &y_axis, 5, TickStyle::Grid, |t| {
        format!("{t:.2}")
    });
    let y0 = py(0.0);
    let _ = writeln!(
        s,
        "<line x1=\"{left}\" y1=\"{y0:.1}\" x2=\"{:.1}\" y2=\"{y0:.1}\" stroke=\"black\"/>",
        left + pw
    );
    let slot = pw / pairs as f64;
    let bw = slot * 0.5;
    let short = |k: usize| {
        let key = &design.factors[k].key;
        key.rsplit('.').next().unwrap_or(key).to_string()
    };
    for (n, p) in o.second.iter().enumerate() {
        let x0 = left + n as f64 * slot + slot / 2.0;
        let y1 = py(p.value);
        let fill = if p.lo > SOBOL_MATTERS {
            "#b8433a"
        } else {
            "#4a7ab7"
        };
        let _ = writeln!(
            s,
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{bw:.1}\" height=\"{:.1}\" fill=\"{fill}\"/>",
            x0 - bw / 2.0,
            y0.min(y1),
            (y0 - y1).abs()
        );
        let (lo, hi) = (py(p.lo), py(p.hi));
        let _ = writeln!(
            s,
            "<line x1=\"{x0:.1}\" y1=\"{lo:.1}\" x2=\"{x0:.1}\" y2=\"{hi:.1}\" stroke=\"black\"/>\
             <line x1=\"{:.1}\" y1=\"{lo:.1}\" x2=\"{:.1}\" y2=\"{lo:.1}\" stroke=\"black\"/>\
             <line x1=\"{0:.1}\" y1=\"{hi:.1}\" x2=\"{1:.1}\" y2=\"{hi:.1}\" stroke=\"black\"/>",
            x0 - 4.0,
            x0 + 4.0
        );
        let ly = top + ph + 14.0;
        let _ = writeln!(
            s,
            "<text x=\"{x0:.1}\" y=\"{ly:.1}\" text-anchor=\"end\" transform=\"rotate(-50 {x0:.1} {ly:.1})\">{} × {}</text>",
            esc(&short(p.i)),
            esc(&short(p.j))
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\">{}</text>",
        w / 2.0,
        h - 8.0,
        esc(&format!(
            "bars: S_ij (red: the whole interval above {SOBOL_MATTERS}) · whiskers: 95 % bootstrap interval"
        ))
    );
    Some(s.finish())
}

/// One outcome's indices as an SVG bar chart: per factor, Sobol S_1 (filled) and S_T
/// (outlined) with their intervals as whiskers, or Morris μ* with its interval and σ as a
/// diamond.
pub fn chart_svg(design: &Design, o: &OutcomeIndices) -> String {
    let f = Frame {
        width: 560.0,
        height: 340.0,
        left: 70.0,
        right: 20.0,
        top: 36.0,
        bottom: 90.0,
    };
    let (w, h, left, top) = (f.width, f.height, f.left, f.top);
    let (pw, ph) = (f.plot_width(), f.plot_height());
    let mut s = f.begin(&format!(
        "{}: {} indices ({} runs)",
        o.outcome,
        design.method.name(),
        design.rows()
    ));
    if o.factors.is_empty() || o.variance == 0.0 {
        let why = if o.factors.is_empty() {
            "undefined in too many runs (stopped)"
        } else {
            "constant over the runs: no parameter changes it"
        };
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            w / 2.0,
            h / 2.0,
            esc(why)
        );
        return s.finish();
    }
    let bars: Vec<[f64; 3]> = o
        .factors
        .iter()
        .map(|ix| match ix {
            FactorIndex::Sobol(i) => [i.total_hi, i.first_hi, 0.0],
            FactorIndex::Morris(m) => [m.mu_star_hi, m.sigma, 0.0],
        })
        .collect();
    let (ymin, ymax) = match design.method {
        Method::Sobol => (
            0.0_f64.min(
                o.factors
                    .iter()
                    .map(|ix| match ix {
                        FactorIndex::Sobol(i) => i.first_lo.min(i.total_lo),
                        FactorIndex::Morris(_) => 0.0,
                    })
                    .fold(0.0, f64::min),
            ),
            bars.iter().map(|b| b[0].max(b[1])).fold(1.0_f64, f64::max),
        ),
        Method::Morris => (
            0.0,
            bars.iter()
                .map(|b| b[0].max(b[1]))
                .fold(0.0_f64, f64::max)
                .max(f64::MIN_POSITIVE)
                * 1.05,
        ),
    };
    let ymin = ymin.max(-0.5);
    let y_axis = Axis::linear(ymin, ymax);
    let py = |v: f64| f.y(y_axis.fraction(v.clamp(ymin, ymax)));
    f.outline(&mut s);
    let label = |t: f64| {
        if design.method == Method::Morris {
            format!("{t:.2e}")
        } else {
            format!("{t:.2}")
        }
    };
    axes::y_ticks(&mut s, &f, &y_axis, 5, TickStyle::Grid, label);
    if ymin < 0.0 {
        let _ = writeln!(
            s,
            "<line x1=\"{left}\" y1=\"{0:.1}\" x2=\"{1:.1}\" y2=\"{0:.1}\" stroke=\"black\"/>",
            py(0.0),
            left + pw
        );
    }
    let slot = pw / o.factors.len() as f64;
    let bw = slot * 0.3;
    let whisker = |s: &mut String, x: f64, lo: f64, hi: f64| {
        let _ = writeln!(
            s,
            "<line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"black\"/>\
             <line x1=\"{:.1}\" y1=\"{1:.1}\" x2=\"{:.1}\" y2=\"{1:.1}\" stroke=\"black\"/>\
             <line x1=\"{2:.1}\" y1=\"{0:.1}\" x2=\"{3:.1}\" y2=\"{0:.1}\" stroke=\"black\"/>",
            py(lo),
            py(hi),
            x - 4.0,
            x + 4.0
        );
    };
    for (j, (f, ix)) in design.factors.iter().zip(&o.factors).enumerate() {
        let x0 = left + j as f64 * slot + slot / 2.0;
        match ix {
            FactorIndex::Sobol(i) => {
                let (xa, xb) = (x0 - bw - 1.0, x0 + 1.0);
                let (y0, y1) = (py(0.0), py(i.first));
                let _ = writeln!(
                    s,
                    "<rect x=\"{xa:.1}\" y=\"{:.1}\" width=\"{bw:.1}\" height=\"{:.1}\" fill=\"#4a7ab7\"/>",
                    y0.min(y1),
                    (y0 - y1).abs()
                );
                whisker(&mut s, xa + bw / 2.0, i.first_lo, i.first_hi);
                let y1 = py(i.total);
                let _ = writeln!(
                    s,
                    "<rect x=\"{xb:.1}\" y=\"{:.1}\" width=\"{bw:.1}\" height=\"{:.1}\" fill=\"white\" stroke=\"#b8433a\" stroke-width=\"2\"/>",
                    y0.min(y1),
                    (y0 - y1).abs()
                );
                whisker(&mut s, xb + bw / 2.0, i.total_lo, i.total_hi);
            }
            FactorIndex::Morris(m) => {
                let xa = x0 - bw / 2.0;
                let (y0, y1) = (py(0.0), py(m.mu_star));
                let _ = writeln!(
                    s,
                    "<rect x=\"{xa:.1}\" y=\"{:.1}\" width=\"{bw:.1}\" height=\"{:.1}\" fill=\"#4a7ab7\"/>",
                    y1,
                    (y0 - y1).abs()
                );
                whisker(&mut s, x0, m.mu_star_lo, m.mu_star_hi);
                let ys = py(m.sigma);
                let _ = writeln!(
                    s,
                    "<path d=\"M {:.1} {ys:.1} l 5 -5 l 5 5 l -5 5 z\" fill=\"#b8433a\"/>",
                    x0 + bw / 2.0 + 4.0
                );
            }
        }
        let label = f.key.rsplit('.').next().unwrap_or(&f.key);
        let ly = top + ph + 14.0;
        let _ = writeln!(
            s,
            "<text x=\"{x0:.1}\" y=\"{ly:.1}\" text-anchor=\"end\" transform=\"rotate(-35 {x0:.1} {ly:.1})\">{}</text>",
            esc(label)
        );
    }
    let legend = match design.method {
        Method::Sobol => {
            "filled: first-order S_1 · outlined: total S_T · whiskers: 95 % bootstrap interval"
        }
        Method::Morris => "bars: μ* with its 95 % bootstrap interval · diamonds: σ",
    };
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\">{}</text>",
        w / 2.0,
        h - 8.0,
        esc(legend)
    );
    s.finish()
}

/// `SENSITIVITY.md`: the design, then for each outcome the parameters that matter, its
/// chart and its table.
pub fn markdown(
    design: &Design,
    samples: &Samples,
    all: &[OutcomeIndices],
    command: &str,
    timing: Option<Timing>,
) -> String {
    let mut s = String::from("# Sensitivity of the culture's outcomes\n\n");
    let completed = samples.rows.values().filter(|o| o.completed()).count();
    let _ = writeln!(
        s,
        "`{command}`\n\n\
         Preset `{}`{}; method **{}** ({}), {} samples, seed {}: **{} runs**, {completed} completed, {} stopped.\n",
        design.preset,
        if design.sets.is_empty() {
            String::new()
        } else {
            format!(" with {}", design.sets.join(", "))
        },
        design.method.name(),
        match design.method {
            Method::Sobol if design.second_order => {
                "Saltelli sampling with the BA rows; first-order indices by Saltelli et al. (2010), \
                 totals by Jansen (1999), second-order indices by Saltelli (2002), as SALib"
            }
            Method::Sobol => {
                "Saltelli sampling; first-order indices by Saltelli et al. (2010), totals by \
                 Jansen (1999), as SALib"
            }
            Method::Morris => "elementary effects on a 4-level grid",
        },
        design.samples,
        design.seed,
        design.rows(),
        design.rows() - completed
    );
    if let Some(t) = timing {
        let _ = writeln!(
            s,
            "This invocation ran {} runs in {:.2} s on {} threads; the runs themselves took {:.2} s \
             of thread time, so the study cost {:.2}× its runs' time per thread.\n",
            t.runs,
            t.wall_s,
            t.threads,
            t.runs_s,
            if t.runs_s > 0.0 {
                t.wall_s * t.threads as f64 / t.runs_s
            } else {
                0.0
            }
        );
    }
    s.push_str("| parameter | range | sampled |\n|---|---|---|\n");
    for f in &design.factors {
        let unit = crate::stats::design::factor_units(&f.key);
        let _ = writeln!(
            s,
            "| `{}` | {:e} … {:e} {unit} | {} |",
            f.key,
            f.lo,
            f.hi,
            if f.log { "uniform in log" } else { "uniform" }
        );
    }
    let _ = writeln!(
        s,
        "\nIntervals are {:.0} % bootstrap percentiles ({BOOTSTRAP_RESAMPLES} resamples). {}\n",
        CONFIDENCE * 100.0,
        match design.method {
            Method::Sobol => format!(
                "A parameter **matters** when its total index S_T has its whole interval above \
                 {SOBOL_MATTERS}; it **may matter** when S_T is above {SOBOL_MATTERS} but its \
                 interval reaches below. S_T − S_1 is the share it has through interactions.{}",
                if design.second_order {
                    format!(
                        " A pair **interacts** when its second-order index S_ij has its whole \
                         interval above {SOBOL_MATTERS}; an S_ij interval wider than {SOBOL_WIDE} \
                         marks the second order **not converged**."
                    )
                } else {
                    String::new()
                }
            ),
            Method::Morris => format!(
                "A parameter **matters** when its μ* is at least {MORRIS_MATTERS} of the largest \
                 μ* (effects are per unit of the sampled range); σ above {MORRIS_NONLINEAR} μ* \
                 marks a non-linear or interacting effect."
            ),
        }
    );
    for (o, (name, meaning)) in all.iter().zip(design.outcome_docs()) {
        let _ = writeln!(s, "## {name} — {meaning}\n");
        if o.factors.is_empty() {
            let _ = writeln!(
                s,
                "Undefined in too many runs ({} of {} define it): no indices.\n",
                o.defined_runs,
                design.rows()
            );
            continue;
        }
        if o.variance == 0.0 {
            let _ = writeln!(
                s,
                "Constant over the runs: no parameter in these ranges changes it.\n"
            );
            continue;
        }
        let (strong, weak) = o.ranking(design);
        if strong.is_empty() {
            s.push_str("No parameter matters on its own.");
        } else {
            let _ = write!(s, "Matters: {}.", joined(&strong));
        }
        if !weak.is_empty() {
            let _ = write!(s, " May matter: {}.", joined(&weak));
        }
        if let Some(w) = o.too_wide() {
            let _ = write!(
                s,
                " **Not converged:** an S_T interval is {w:.2} wide (wider than {SOBOL_WIDE}; \
                 S_T lies in [0, 1] in theory): the ranking is tentative. The intervals narrow as \
                 1/√N: run again with more `--samples`."
            );
        }
        if design.second_order {
            let (pairs, maybe) = o.interactions(design);
            if pairs.is_empty() {
                s.push_str(" No pair interacts on its own.");
            } else {
                let _ = write!(s, " Interacts: {}.", joined(&pairs));
            }
            if !maybe.is_empty() {
                let _ = write!(s, " May interact: {}.", joined(&maybe));
            }
            if let Some(w) = o.too_wide_second() {
                let _ = write!(
                    s,
                    " **Second order not converged:** an S_ij interval is {w:.2} wide (wider \
                     than {SOBOL_WIDE}): the interactions are tentative."
                );
            }
        }
        if o.defined_runs < design.rows() {
            let _ = write!(
                s,
                " ({} of {} runs define it; the estimate used {} {}.)",
                o.defined_runs,
                design.rows(),
                o.used,
                match design.method {
                    Method::Sobol => "complete blocks",
                    Method::Morris => "effects per parameter at least",
                }
            );
        }
        let _ = writeln!(s, "\n\n![{name}](charts/{name}.svg)\n");
        match design.method {
            Method::Sobol => {
                s.push_str("| parameter | S_1 | S_1 interval | S_T | S_T interval |\n|---|---|---|---|---|\n");
            }
            Method::Morris => {
                s.push_str("| parameter | μ* | μ* interval | μ | σ |\n|---|---|---|---|---|\n");
            }
        }
        for (f, ix) in design.factors.iter().zip(&o.factors) {
            let _ = match ix {
                FactorIndex::Sobol(i) => writeln!(
                    s,
                    "| `{}` | {:.3} | [{:.3}, {:.3}] | {:.3} | [{:.3}, {:.3}] |",
                    f.key, i.first, i.first_lo, i.first_hi, i.total, i.total_lo, i.total_hi
                ),
                FactorIndex::Morris(m) => writeln!(
                    s,
                    "| `{}` | {:.3e} | [{:.3e}, {:.3e}] | {:.3e} | {:.3e} |",
                    f.key, m.mu_star, m.mu_star_lo, m.mu_star_hi, m.mu, m.sigma
                ),
            };
        }
        if !o.second.is_empty() {
            let _ = writeln!(
                s,
                "\n![{name} pairs](charts/{name}-pairs.svg)\n\n| pair | S_ij | S_ij interval |\n|---|---|---|"
            );
            for p in &o.second {
                let _ = writeln!(
                    s,
                    "| `{}` × `{}` | {:.3} | [{:.3}, {:.3}] |",
                    design.factors[p.i].key, design.factors[p.j].key, p.value, p.lo, p.hi
                );
            }
        }
        s.push('\n');
    }
    s
}

/// Ranked factors or pairs as one text, `; ` between them.
/// Why a study's report set could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Rows of the design are not in the samples yet (bad input: the study is to resume).
    #[error(
        "{}: {missing} of {rows} runs are missing (first: {first}); run the study again to resume",
        dir.display()
    )]
    Missing {
        /// The study's folder.
        dir: PathBuf,
        /// How many rows are missing.
        missing: usize,
        /// The design's rows.
        rows: usize,
        /// The first missing row.
        first: usize,
    },
    /// A file of the set could not be written, or an old one removed.
    #[error("cannot write to {}: {source}", path.display())]
    Io {
        /// The folder or file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
}

/// With every row done: the report set `dir/report/` (indices.csv, indices2.csv, charts/,
/// SENSITIVITY.md), committed as a whole ([`Staged`], under the study folder's `lock`);
/// then the report files an earlier poromix wrote beside samples.csv are removed, each
/// told to `removed` (with the report folder). Returns every outcome's indices.
pub fn write(
    dir: &Path,
    lock: &Lock,
    design: &Design,
    samples: &Samples,
    command: &str,
    timing: Option<Timing>,
    removed: impl Fn(&Path, &Path),
) -> Result<Vec<OutcomeIndices>, ReportError> {
    let missing = samples.missing(design);
    if !missing.is_empty() {
        return Err(ReportError::Missing {
            dir: dir.to_path_buf(),
            missing: missing.len(),
            rows: design.rows(),
            first: missing[0],
        });
    }
    let all = indices(design, samples);
    let report_dir = dir.join(REPORT_DIR);
    let io = |e: std::io::Error| ReportError::Io {
        path: report_dir.clone(),
        source: e,
    };
    let set = Staged::create(&report_dir, lock).map_err(io)?.owning(&[
        INDICES_CSV,
        INDICES2_CSV,
        CHARTS_DIR,
        SENSITIVITY_MD,
        DATAPACKAGE_JSON,
    ]);
    set.write(INDICES_CSV, indices_csv(design, &all).as_bytes())
        .map_err(io)?;
    set.write(DATAPACKAGE_JSON, &report_package(design).map_err(io)?)
        .map_err(io)?;
    for o in &all {
        let chart = format!("{CHARTS_DIR}/{}.svg", o.outcome);
        set.write(&chart, chart_svg(design, o).as_bytes())
            .map_err(io)?;
        if let Some(svg) = chart2_svg(design, o) {
            let chart = format!("{CHARTS_DIR}/{}-pairs.svg", o.outcome);
            set.write(&chart, svg.as_bytes()).map_err(io)?;
        }
    }
    if design.second_order {
        set.write(INDICES2_CSV, indices2_csv(design, &all).as_bytes())
            .map_err(io)?;
    }
    let md = markdown(design, samples, &all, command, timing);
    set.write(SENSITIVITY_MD, md.as_bytes()).map_err(io)?;
    set.commit().map_err(io)?;
    remove_the_old_layout(dir, &report_dir, removed)?;
    Ok(all)
}

/// The `datapackage.json` of `report/`: `indices.csv` (Sobol or Morris) and, with
/// [`Design::second_order`], `indices2.csv`.
pub fn report_package(design: &Design) -> std::io::Result<Vec<u8>> {
    let mut tables = vec![Table {
        path: INDICES_CSV,
        fields: match design.method {
            Method::Sobol => schema::fields::<SobolRow>(),
            Method::Morris => schema::fields::<MorrisRow>(),
        },
    }];
    if design.second_order {
        tables.push(Table {
            path: INDICES2_CSV,
            fields: schema::fields::<PairRow>(),
        });
    }
    schema::package_json(
        "poromix-sensitivity-report",
        "A poromix sensitivity study's indices",
        &tables,
    )
}

/// The report files an earlier poromix wrote beside samples.csv (before the report became
/// one set in report/), removed once the new set is in: they are derived from the same rows
/// and left there they would read as this study's.
fn remove_the_old_layout(
    dir: &Path,
    report_dir: &Path,
    removed: impl Fn(&Path, &Path),
) -> Result<(), ReportError> {
    for name in [INDICES_CSV, INDICES2_CSV, SENSITIVITY_MD, CHARTS_DIR] {
        let path = dir.join(name);
        let gone = match std::fs::symlink_metadata(&path) {
            Ok(m) if m.is_dir() => std::fs::remove_dir_all(&path),
            Ok(_) => std::fs::remove_file(&path),
            Err(_) => continue,
        };
        gone.map_err(|e| ReportError::Io {
            path: path.clone(),
            source: e,
        })?;
        removed(&path, report_dir);
    }
    Ok(())
}

fn joined(v: &[crate::stats::indices::Ranked]) -> String {
    v.iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}
