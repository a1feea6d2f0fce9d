//! Global sensitivity of a run's [outcomes](crate::study::outcomes) to its parameters
//! (the paper's "Future perspectives": which parameters decide the culture's fate).
//!
//! A [`Design`] is the whole study: the base parameters, the varied [`Factor`]s with
//! their ranges, the method ([`Method::Sobol`]: Saltelli sampling, Saltelli's first-order
//! and Jansen's total estimators, optionally the second-order indices; [`Method::Morris`]:
//! elementary effects), the sample count and the seed. Its points
//! ([`Design::points`], from [`crate::study::gsa`]) are deterministic, so a design saved
//! as `design.json` is the same study on any machine: slices of its rows can run
//! elsewhere and be merged ([`Samples`]).
//!
//! `samples.csv` has one row per run (its row number, the parameter values, the
//! [outcomes](crate::study::outcomes::OUTCOMES), the time reached and the stop), appended
//! as runs finish; [`Samples::read`] keeps the complete rows of a killed study. From the
//! rows, [`indices`] computes every outcome's indices, [`indices_csv`], [`chart_svg`] and
//! [`markdown`] write them.

use crate::artifacts::{journal, rows};
use crate::model::Params;
use crate::model::schema;
use crate::study::gsa;
use crate::study::outcomes::{COMPLETED, OUTCOMES, Outcomes};
use crate::study::report::esc;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Read;

/// The study's method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Morris elementary effects: μ*, μ, σ over `samples` trajectories of d + 1 runs.
    Morris,
    /// Sobol first-order and total indices: `samples` base samples of d + 2 runs.
    Sobol,
}

impl Method {
    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Morris => "morris",
            Self::Sobol => "sobol",
        }
    }
}

/// One varied parameter: a number key of the schema and its range, uniform in the value
/// or (`log`) in its logarithm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Factor {
    /// Dotted key.
    pub key: String,
    /// Lower end of the range.
    pub lo: f64,
    /// Upper end of the range.
    pub hi: f64,
    /// Uniform in log(value) (both ends > 0).
    pub log: bool,
}

impl Factor {
    /// The value at u ∈ [0, 1] of the unit interval.
    pub fn value(&self, u: f64) -> f64 {
        // The ends exactly (the Morris grid reaches them).
        if u <= 0.0 {
            self.lo
        } else if u >= 1.0 {
            self.hi
        } else if self.log {
            (self.lo.ln() + u * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + u * (self.hi - self.lo)
        }
    }

    /// `KEY=LO:HI` or `KEY=LO:HI:log`, as typed.
    pub fn text(&self) -> String {
        format!(
            "{}={}:{}{}",
            self.key,
            self.lo,
            self.hi,
            if self.log { ":log" } else { "" }
        )
    }
}

/// Why a factor or a design is not usable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct DesignError(pub String);

/// Parses `KEY=LO:HI[:log|:lin]` ([`schema::parse_key_range`]: a number key, LO < HI, both
/// ends allowed with the rest of `base`).
pub fn parse_factor(raw: &str, base: &Params) -> Result<Factor, DesignError> {
    let r = schema::parse_key_range(raw, base, None)
        .map_err(|why| DesignError(format!("--vary {raw}: {why}")))?;
    Ok(Factor {
        key: r.doc.key.to_string(),
        lo: r.lo,
        hi: r.hi,
        log: r.log,
    })
}

/// Bootstrap resamples of every interval.
pub const BOOTSTRAP_RESAMPLES: usize = 1000;
/// Confidence of every interval.
pub const CONFIDENCE: f64 = 0.95;
/// Levels of the Morris grid.
pub const MORRIS_LEVELS: usize = 4;
/// A Sobol total index whose interval lies above this "matters"; one whose estimate is
/// above it but whose interval reaches below "may matter".
pub const SOBOL_MATTERS: f64 = 0.05;
/// A Sobol study whose widest S_T interval is wider than this is not converged: its
/// ranking is a guess (heavy-tailed or switching outcomes need more samples).
pub const SOBOL_WIDE: f64 = 0.5;
/// A Morris μ* at least this share of the largest μ* "matters".
pub const MORRIS_MATTERS: f64 = 0.1;
/// σ/μ* above this: the effect is non-linear or interacts with other parameters.
pub const MORRIS_NONLINEAR: f64 = 0.5;
/// The most runs a study may ask for (its points and rows are held in memory: a few hundred
/// bytes a run).
pub const MAX_RUNS: usize = 1_000_000;
/// The longest row of `samples.csv` read, bytes (a row is a few hundred; the stop message
/// is the longest part).
pub const MAX_ROW_BYTES: usize = 64 * 1024;

/// Version of `design.json`. 2: the outcome `xi_switches` became `aniso_share` and the
/// defaults became finite strain with lagged switches (MODEL.md §6.5, §9), so the rows of
/// a version-1 study are not comparable with new ones. 3: [`Design::second_order`] (a
/// version-2 design is a version-3 one without it, and is read as such).
pub const DESIGN_VERSION: u32 = 3;

/// The whole study, as saved in `design.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// Format version ([`DESIGN_VERSION`]).
    pub version: u32,
    /// The preset or file the study was made from (informative: [`Design::base`] holds
    /// its parameters, so a slice runs without it).
    pub target: String,
    /// The preset's name.
    pub preset: String,
    /// The `--set` overrides applied to the preset, as typed.
    pub sets: Vec<String>,
    /// The parameters every run starts from.
    pub base: Params,
    /// The varied parameters.
    pub factors: Vec<Factor>,
    /// Morris or Sobol.
    pub method: Method,
    /// Sobol only: the design has the `BA^(i)` rows too (N(2d + 2) runs) and the study
    /// estimates the second-order indices `S_ij`.
    #[serde(default)]
    pub second_order: bool,
    /// Sobol: base samples N (N(d + 2) runs); Morris: trajectories r (r(d + 1) runs).
    pub samples: usize,
    /// The seed of the points and of the bootstrap.
    pub seed: u64,
}

impl Design {
    /// Checks a design as a preset is checked, before anything is allocated for it: every
    /// factor a number key of the schema with a range allowed with the base parameters
    /// (LO < HI), no key twice, `samples` at least 2 (Sobol) or 1 (Morris) and at most
    /// [`MAX_RUNS`] runs in all, the second order only with Sobol.
    pub fn validate(&self) -> Result<(), DesignError> {
        if self.factors.is_empty() {
            return Err(DesignError("no factor is varied".into()));
        }
        for (i, f) in self.factors.iter().enumerate() {
            parse_factor(&f.text(), &self.base)?;
            if self.factors[..i].iter().any(|g| g.key == f.key) {
                return Err(DesignError(format!("{}: the key is varied twice", f.key)));
            }
        }
        if self.second_order && self.method == Method::Morris {
            return Err(DesignError(
                "second_order: only with the method sobol".into(),
            ));
        }
        let min = match self.method {
            Method::Sobol => 2,
            Method::Morris => 1,
        };
        // The factors are distinct keys of the schema, so the block is small.
        let rows = self.samples.checked_mul(self.block());
        if self.samples < min || rows.is_none_or(|r| r > MAX_RUNS) {
            return Err(DesignError(format!(
                "samples {}: out of range (allowed: {min}..; at most {MAX_RUNS} runs in all)",
                self.samples
            )));
        }
        Ok(())
    }

    /// The study's identity ([`crate::artifacts::identity`] of the design's JSON): every
    /// row of `samples.csv` and of a slice carries it, so that rows of another study, or
    /// of this one before its design was edited, are refused.
    pub fn identity(&self) -> String {
        crate::artifacts::identity(serde_json::to_string(self).unwrap_or_default().as_bytes())
    }

    /// Runs per block: d + 2 (Sobol: A, B and the d mixed rows; 2d + 2 with the second
    /// order's d more), d + 1 (a Morris trajectory).
    pub fn block(&self) -> usize {
        let d = self.factors.len();
        match self.method {
            Method::Sobol => gsa::saltelli_block(d, self.second_order),
            Method::Morris => d + 1,
        }
    }

    /// Number of runs.
    pub fn rows(&self) -> usize {
        self.samples * self.block()
    }

    /// The points in the unit cube, one per run, in row order.
    pub fn points(&self) -> Vec<Vec<f64>> {
        let d = self.factors.len();
        match self.method {
            Method::Sobol => gsa::saltelli_design(d, self.samples, self.second_order, self.seed),
            Method::Morris => gsa::morris_design(d, self.samples, MORRIS_LEVELS, self.seed),
        }
    }

    /// The parameters of a point, validated (a joint constraint can fail inside the box).
    pub fn params(&self, point: &[f64]) -> Result<Params, crate::model::params::ParamError> {
        let mut p = self.base.clone();
        for (f, &u) in self.factors.iter().zip(point) {
            if let Some(doc) = schema::doc(&f.key) {
                doc.set(&mut p, f.value(u));
            }
        }
        p.validate()?;
        Ok(p)
    }

    /// The factors' values in `params`, as run (counts rounded).
    pub fn values(&self, point: &[f64]) -> Vec<f64> {
        let mut p = self.base.clone();
        self.factors
            .iter()
            .zip(point)
            .map(|(f, &u)| match schema::doc(&f.key) {
                Some(doc) => {
                    doc.set(&mut p, f.value(u));
                    doc.get(&p).unwrap_or(f64::NAN)
                }
                None => f64::NAN,
            })
            .collect()
    }

    /// The rows of slice `i` of `k` (1-based): whole blocks, the slices together covering
    /// every row once.
    pub fn slice_rows(&self, i: usize, k: usize) -> std::ops::Range<usize> {
        let blocks = self.samples;
        let first = (i - 1) * blocks / k;
        let last = i * blocks / k;
        first * self.block()..last * self.block()
    }

    /// The columns of `samples.csv` ([`rows::sample_columns`]).
    pub fn columns(&self) -> Vec<String> {
        let keys: Vec<&str> = self.factors.iter().map(|f| f.key.as_str()).collect();
        let names: Vec<&str> = OUTCOMES.iter().map(|o| o.name).collect();
        rows::sample_columns(&keys, &names)
    }

    /// The header of `samples.csv`.
    pub fn header(&self) -> String {
        self.columns().join(",")
    }

    /// What `samples.csv` (or a slice) holds, as a [`journal`]: its columns, this study's
    /// identity, and at most twice the design's rows of at most [`MAX_ROW_BYTES`].
    pub fn journal(&self) -> journal::Layout {
        journal::Layout {
            columns: self.columns(),
            identity: self.identity(),
            bound: rows::Bound {
                row_bytes: MAX_ROW_BYTES,
                lines: self.rows().saturating_mul(2).saturating_add(1),
            },
        }
    }

    /// The `samples.csv` row of run `run` (with its newline): undefined outcomes are
    /// empty fields, the stop is on one line; the last is the study's identity `study`
    /// ([`Design::identity`]).
    pub fn row(
        &self,
        run: usize,
        values: &[f64],
        o: &Outcomes,
        stop: Option<&str>,
        study: &str,
    ) -> String {
        let tail = rows::SampleTail {
            t_days: o.t_days,
            stop: stop.unwrap_or("").replace(['\n', '\r'], " "),
            study: study.to_string(),
        };
        let line = rows::sample_line(run, values, &o.values, &tail).unwrap_or_default();
        String::from_utf8(line).unwrap_or_default()
    }
}

/// The complete rows of a study, by run number.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Samples {
    /// Outcomes of each run done.
    pub rows: BTreeMap<usize, Outcomes>,
    /// The text of the complete rows (each with its newline), by run number.
    pub lines: BTreeMap<usize, String>,
}

impl Samples {
    /// The complete rows of `src` (a `samples.csv` or a slice of one) for `design`:
    /// `Err` when its header or a row is another study's (the row's `study` is not
    /// [`Design::identity`]), or when it is not a samples file at all (a line longer than
    /// [`MAX_ROW_BYTES`], more lines than the design has runs: it is not read further). A
    /// partial last line (a killed study, even cut inside a character), a row that is not
    /// text, and rows outside the design are left out.
    pub fn read(design: &Design, src: impl Read) -> Result<Self, DesignError> {
        let layout = design.journal();
        let (records, _) = journal::read(src, &layout).map_err(|e| Self::refusal(design, e))?;
        Ok(Self::from_records(design, &records))
    }

    /// The rows of `records` (a journal's, [`Design::journal`]) that are rows of `design`:
    /// a run number within the design, numbers that parse, the completion defined.
    pub fn from_records(design: &Design, records: &[csv::ByteRecord]) -> Self {
        let d = design.factors.len();
        let mut out = Self::default();
        for rec in records {
            let fields = rows::texts(rec);
            let Ok(run) = fields[0].parse::<usize>() else {
                continue;
            };
            if run >= design.rows() || std::str::from_utf8(rec.as_slice()).is_err() {
                continue;
            }
            let mut values = [f64::NAN; OUTCOMES.len()];
            let mut ok = true;
            for (k, f) in fields[1 + d..1 + d + OUTCOMES.len()].iter().enumerate() {
                if f.is_empty() {
                    continue;
                }
                match f.parse::<f64>() {
                    Ok(v) => values[k] = v,
                    Err(_) => ok = false,
                }
            }
            let tail = rows::tail::<rows::SampleTail>(rec, 1 + d + OUTCOMES.len());
            let (Ok(tail), Ok(line)) = (tail, rows::record_line(rec)) else {
                continue;
            };
            if !ok || values[COMPLETED].is_nan() {
                continue;
            }
            out.rows.insert(
                run,
                Outcomes {
                    values,
                    t_days: tail.t_days,
                },
            );
            out.lines
                .insert(run, String::from_utf8_lossy(&line).into_owned());
        }
        out
    }

    /// A samples file of `design` refused, in words.
    pub fn refusal(design: &Design, e: rows::TableError) -> DesignError {
        use rows::TableError;
        DesignError(match e {
            TableError::LongLine { .. } => format!("{e}: not a samples file"),
            TableError::TooManyLines { max } => format!(
                "more than {max} lines for a study of {} runs: not this study's samples file",
                design.rows()
            ),
            TableError::Header { found, expected } => {
                format!("its header `{found}` is another study's (expected `{expected}`)")
            }
            TableError::Foreign {
                row,
                found,
                expected,
            } => format!(
                "run {row}'s row is of study {found}, and the design is study {expected}: the design was edited since the row was written, or the row belongs to another study"
            ),
            e => e.to_string(),
        })
    }

    /// The rows as a whole `samples.csv`, sorted by run.
    pub fn to_csv(&self, design: &Design) -> String {
        let header = rows::header_line(&design.columns()).unwrap_or_default();
        let mut s = String::from_utf8_lossy(&header).into_owned();
        for l in self.lines.values() {
            s.push_str(l);
        }
        s
    }

    /// Adds `other`'s rows (a slice's); a run in both must have the same row.
    pub fn merge(&mut self, other: Self) -> Result<(), DesignError> {
        for (run, line) in other.lines {
            if let Some(mine) = self.lines.get(&run)
                && *mine != line
            {
                return Err(DesignError(format!(
                    "run {run} has two different rows (`{}` and `{}`)",
                    mine.trim_end(),
                    line.trim_end()
                )));
            }
            if let Some(o) = other.rows.get(&run) {
                self.rows.insert(run, *o);
            }
            self.lines.insert(run, line);
        }
        Ok(())
    }

    /// The runs of `design` not done yet.
    pub fn missing(&self, design: &Design) -> Vec<usize> {
        (0..design.rows())
            .filter(|r| !self.rows.contains_key(r))
            .collect()
    }
}

/// One factor's indices for one outcome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FactorIndex {
    /// Sobol first-order and total indices with intervals.
    Sobol(gsa::SobolIndex),
    /// Morris μ*, μ, σ.
    Morris(gsa::MorrisIndex),
}

/// One outcome's indices over every factor.
#[derive(Debug, Clone, PartialEq)]
pub struct OutcomeIndices {
    /// The outcome's name ([`OUTCOMES`]).
    pub outcome: &'static str,
    /// One per factor, in factor order; empty when the outcome is undefined in too many runs.
    pub factors: Vec<FactorIndex>,
    /// The second-order indices of every pair of factors (Sobol with
    /// [`Design::second_order`]; empty otherwise).
    pub second: Vec<gsa::SecondOrderIndex>,
    /// Runs in which the outcome is defined.
    pub defined_runs: usize,
    /// Blocks (Sobol) or effects (Morris, the fewest of any factor) the estimate used.
    pub used: usize,
    /// The outcome's variance over the runs (0: constant, no parameter changes it).
    pub variance: f64,
}

impl OutcomeIndices {
    /// The widest S_T interval when it is wider than [`SOBOL_WIDE`] (Sobol only): the
    /// estimates have not converged at this sample count.
    pub fn too_wide(&self) -> Option<f64> {
        let widest = self
            .factors
            .iter()
            .filter_map(|f| match f {
                FactorIndex::Sobol(i) => Some(i.total_hi - i.total_lo),
                FactorIndex::Morris(_) => None,
            })
            .fold(0.0_f64, f64::max);
        (widest > SOBOL_WIDE).then_some(widest)
    }

    /// The widest S_ij interval when it is wider than [`SOBOL_WIDE`]: the second-order
    /// estimates have not converged at this sample count.
    pub fn too_wide_second(&self) -> Option<f64> {
        let widest = self
            .second
            .iter()
            .map(|p| p.hi - p.lo)
            .fold(0.0_f64, f64::max);
        (widest > SOBOL_WIDE).then_some(widest)
    }

    /// The pairs that interact, most first ("cells.k_g × cells.tau_m (S_ij 0.12 [0.07,
    /// 0.18])"): the whole S_ij interval above [`SOBOL_MATTERS`]; the second list holds the
    /// pairs whose S_ij is above it but whose interval reaches below.
    pub fn interactions(&self, design: &Design) -> (Vec<String>, Vec<String>) {
        let mut strong: Vec<(f64, String)> = Vec::new();
        let mut weak: Vec<(f64, String)> = Vec::new();
        for p in &self.second {
            let text = format!(
                "{} × {} (S_ij {:.2} [{:.2}, {:.2}])",
                design.factors[p.i].key, design.factors[p.j].key, p.value, p.lo, p.hi
            );
            if p.lo > SOBOL_MATTERS {
                strong.push((p.value, text));
            } else if p.value > SOBOL_MATTERS {
                weak.push((p.value, text));
            }
        }
        let sort = |v: &mut Vec<(f64, String)>| {
            v.sort_by(|a, b| b.0.total_cmp(&a.0));
            v.drain(..).map(|(_, s)| s).collect::<Vec<_>>()
        };
        (sort(&mut strong), sort(&mut weak))
    }

    /// The factors that matter, most first, with the reason in words ("S_T 0.81
    /// [0.77, 0.85]"); the second list holds those that may matter (Sobol only).
    pub fn ranking(&self, design: &Design) -> (Vec<String>, Vec<String>) {
        let mut strong: Vec<(f64, String)> = Vec::new();
        let mut weak: Vec<(f64, String)> = Vec::new();
        let max_mu_star = self
            .factors
            .iter()
            .filter_map(|f| match f {
                FactorIndex::Morris(m) => Some(m.mu_star),
                FactorIndex::Sobol(_) => None,
            })
            .fold(0.0_f64, f64::max);
        for (f, ix) in design.factors.iter().zip(&self.factors) {
            match ix {
                FactorIndex::Sobol(s) => {
                    let text = format!(
                        "{} (S_T {:.2} [{:.2}, {:.2}], S_1 {:.2})",
                        f.key, s.total, s.total_lo, s.total_hi, s.first
                    );
                    if s.total_lo > SOBOL_MATTERS {
                        strong.push((s.total, text));
                    } else if s.total > SOBOL_MATTERS {
                        weak.push((s.total, text));
                    }
                }
                FactorIndex::Morris(m) => {
                    if max_mu_star > 0.0 && m.mu_star >= MORRIS_MATTERS * max_mu_star {
                        let shape = if m.sigma > MORRIS_NONLINEAR * m.mu_star {
                            ", non-linear or interacting"
                        } else {
                            ""
                        };
                        strong.push((
                            m.mu_star,
                            format!(
                                "{} (μ* {:.3e}, μ {:.3e}, σ {:.3e}{shape})",
                                f.key, m.mu_star, m.mu, m.sigma
                            ),
                        ));
                    }
                }
            }
        }
        let sort = |v: &mut Vec<(f64, String)>| {
            v.sort_by(|a, b| b.0.total_cmp(&a.0));
            v.drain(..).map(|(_, s)| s).collect::<Vec<_>>()
        };
        (sort(&mut strong), sort(&mut weak))
    }
}

/// Every outcome's indices from the study's rows (all of them: the caller checks that
/// none is missing). An outcome undefined in a run (a stopped run) drops that run's block
/// (Sobol) or effects (Morris).
pub fn indices(design: &Design, samples: &Samples) -> Vec<OutcomeIndices> {
    let d = design.factors.len();
    let points = design.points();
    (0..OUTCOMES.len())
        .map(|k| {
            let y: Vec<f64> = (0..design.rows())
                .map(|r| samples.rows.get(&r).map_or(f64::NAN, |o| o.values[k]))
                .collect();
            let defined: Vec<f64> = y.iter().copied().filter(|v| v.is_finite()).collect();
            let variance = sample_variance(&defined);
            let mut out = OutcomeIndices {
                outcome: OUTCOMES[k].name,
                factors: Vec::new(),
                second: Vec::new(),
                defined_runs: defined.len(),
                used: 0,
                variance,
            };
            let seed = design.seed ^ (k as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            match design.method {
                Method::Sobol => {
                    if let Some(r) = gsa::sobol_indices(
                        &y,
                        d,
                        design.samples,
                        design.second_order,
                        BOOTSTRAP_RESAMPLES,
                        CONFIDENCE,
                        seed,
                    ) {
                        out.used = r.blocks_used;
                        out.factors = r.indices.into_iter().map(FactorIndex::Sobol).collect();
                        out.second = r.second;
                    }
                }
                Method::Morris => {
                    let m =
                        gsa::morris_indices(&points, &y, d, BOOTSTRAP_RESAMPLES, CONFIDENCE, seed);
                    out.used = m.iter().map(|m| m.effects).min().unwrap_or(0);
                    if out.used > 0 {
                        out.factors = m.into_iter().map(FactorIndex::Morris).collect();
                    }
                }
            }
            out
        })
        .collect()
}

/// The sample variance, from deviations about the first value (exactly 0 for a constant).
fn sample_variance(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let shifted: Vec<f64> = v.iter().map(|x| x - v[0]).collect();
    let mean = shifted.iter().sum::<f64>() / v.len() as f64;
    shifted.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64
}

/// `indices.csv`: one row per outcome and factor ([`rows::SobolRow`] or
/// [`rows::MorrisRow`], by the design's method).
pub fn indices_csv(design: &Design, all: &[OutcomeIndices]) -> String {
    let (mut sobol, mut morris) = (Vec::new(), Vec::new());
    for o in all {
        for (f, ix) in design.factors.iter().zip(&o.factors) {
            let (outcome, key) = (o.outcome.to_string(), f.key.clone());
            match ix {
                FactorIndex::Sobol(i) => sobol.push(rows::SobolRow {
                    outcome,
                    key,
                    first: i.first,
                    first_lo: i.first_lo,
                    first_hi: i.first_hi,
                    total: i.total,
                    total_lo: i.total_lo,
                    total_hi: i.total_hi,
                    blocks_used: o.used,
                    variance: o.variance,
                    first_sd: i.first_sd,
                    total_sd: i.total_sd,
                }),
                FactorIndex::Morris(m) => morris.push(rows::MorrisRow {
                    outcome,
                    key,
                    mu_star: m.mu_star,
                    mu_star_lo: m.mu_star_lo,
                    mu_star_hi: m.mu_star_hi,
                    mu: m.mu,
                    sigma: m.sigma,
                    effects: m.effects,
                    variance: o.variance,
                }),
            }
        }
    }
    match design.method {
        Method::Sobol => rows::table(&sobol),
        Method::Morris => rows::table(&morris),
    }
}

/// `indices2.csv` (Sobol with [`Design::second_order`]): one row per outcome and pair of
/// factors, `S_ij` with its interval ([`rows::PairRow`]).
pub fn indices2_csv(design: &Design, all: &[OutcomeIndices]) -> String {
    let pairs: Vec<rows::PairRow> = all
        .iter()
        .flat_map(|o| {
            o.second.iter().map(|p| rows::PairRow {
                outcome: o.outcome.to_string(),
                key_i: design.factors[p.i].key.clone(),
                key_j: design.factors[p.j].key.clone(),
                second: p.value,
                second_lo: p.lo,
                second_hi: p.hi,
                blocks_used: o.used,
            })
        })
        .collect();
    rows::table(&pairs)
}

/// One outcome's second-order indices as an SVG bar chart: per pair of factors, `S_ij`
/// with its interval as a whisker; `None` without second-order indices.
pub fn chart2_svg(design: &Design, o: &OutcomeIndices) -> Option<String> {
    if o.second.is_empty() {
        return None;
    }
    let pairs = o.second.len();
    let (left, right, top, bottom) = (70.0, 20.0, 36.0, 120.0);
    let w = (left + right + 26.0 * pairs as f64).max(560.0);
    let h = 360.0;
    let (pw, ph) = (w - left - right, h - top - bottom);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"serif\" font-size=\"12\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
    );
    let title = format!(
        "{}: second-order Sobol indices ({} runs)",
        o.outcome,
        design.rows()
    );
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"13\">{}</text>",
        w / 2.0,
        esc(&title)
    );
    let ymin = o.second.iter().map(|p| p.lo).fold(0.0, f64::min).max(-0.5);
    let ymax = o
        .second
        .iter()
        .map(|p| p.hi)
        .fold(0.1_f64, f64::max)
        .min(1.0);
    let py = |v: f64| top + ph - (v.clamp(ymin, ymax) - ymin) / (ymax - ymin) * ph;
    let _ = writeln!(
        s,
        "<rect x=\"{left}\" y=\"{top}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"black\"/>"
    );
    for t in crate::study::report::ticks(ymin, ymax, 5) {
        let y = py(t);
        let _ = writeln!(
            s,
            "<line x1=\"{left}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ccc\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{t:.2}</text>",
            left + pw,
            left - 4.0,
            y + 4.0
        );
    }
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
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\">{}</text>\n</svg>",
        w / 2.0,
        h - 8.0,
        esc(&format!(
            "bars: S_ij (red: the whole interval above {SOBOL_MATTERS}) · whiskers: 95 % bootstrap interval"
        ))
    );
    Some(s)
}

/// One outcome's indices as an SVG bar chart: per factor, Sobol S_1 (filled) and S_T
/// (outlined) with their intervals as whiskers, or Morris μ* with its interval and σ as a
/// diamond.
pub fn chart_svg(design: &Design, o: &OutcomeIndices) -> String {
    let (w, h) = (560.0, 340.0);
    let (left, right, top, bottom) = (70.0, 20.0, 36.0, 90.0);
    let (pw, ph) = (w - left - right, h - top - bottom);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"serif\" font-size=\"12\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
    );
    let title = format!(
        "{}: {} indices ({} runs)",
        o.outcome,
        design.method.name(),
        design.rows()
    );
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"13\">{}</text>",
        w / 2.0,
        esc(&title)
    );
    if o.factors.is_empty() || o.variance == 0.0 {
        let why = if o.factors.is_empty() {
            "undefined in too many runs (stopped)"
        } else {
            "constant over the runs: no parameter changes it"
        };
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n</svg>",
            w / 2.0,
            h / 2.0,
            esc(why)
        );
        return s;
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
    let py = |v: f64| top + ph - (v.clamp(ymin, ymax) - ymin) / (ymax - ymin) * ph;
    let _ = writeln!(
        s,
        "<rect x=\"{left}\" y=\"{top}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"black\"/>"
    );
    for t in crate::study::report::ticks(ymin, ymax, 5) {
        let y = py(t);
        let label = if design.method == Method::Morris {
            format!("{t:.2e}")
        } else {
            format!("{t:.2}")
        };
        let _ = writeln!(
            s,
            "<line x1=\"{left}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ccc\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{label}</text>",
            left + pw,
            left - 4.0,
            y + 4.0
        );
    }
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
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\">{}</text>\n</svg>",
        w / 2.0,
        h - 8.0,
        esc(legend)
    );
    s
}

/// What a finished study took.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timing {
    /// Wall time of the study (this invocation), s.
    pub wall_s: f64,
    /// Sum of its runs' own wall times, s.
    pub runs_s: f64,
    /// Runs it carried out (the others were already in `samples.csv`).
    pub runs: usize,
    /// Worker threads.
    pub threads: usize,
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
        let unit = schema::doc(&f.key).map_or("", |d| d.units);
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
    for (o, doc) in all.iter().zip(OUTCOMES.iter()) {
        let _ = writeln!(s, "## {} — {}\n", doc.name, doc.meaning);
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
            let _ = write!(s, "Matters: {}.", strong.join("; "));
        }
        if !weak.is_empty() {
            let _ = write!(s, " May matter: {}.", weak.join("; "));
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
                let _ = write!(s, " Interacts: {}.", pairs.join("; "));
            }
            if !maybe.is_empty() {
                let _ = write!(s, " May interact: {}.", maybe.join("; "));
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
        let _ = writeln!(s, "\n\n![{}](charts/{}.svg)\n", doc.name, doc.name);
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
                "\n![{0} pairs](charts/{0}-pairs.svg)\n\n| pair | S_ij | S_ij interval |\n|---|---|---|",
                doc.name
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

#[cfg(test)]
mod tests {
    use super::*;

    fn design(method: Method, samples: usize) -> Design {
        Design {
            version: DESIGN_VERSION,
            target: "static-ic1-kg1-csat".into(),
            preset: "static-ic1-kg1-csat".into(),
            sets: vec![],
            base: Params::default(),
            factors: vec![
                parse_factor("cells.k_g=1e-7:1e-5:log", &Params::default()).unwrap(),
                parse_factor("cells.beta=5e-6:2e-5", &Params::default()).unwrap(),
            ],
            method,
            second_order: false,
            samples,
            seed: 7,
        }
    }

    #[test]
    fn factors_are_checked_against_the_schema() {
        let p = Params::default();
        let f = parse_factor("cells.k_g=1e-7:1e-5:log", &p).unwrap();
        assert!((f.value(0.5) - 1e-6).abs() < 1e-18);
        assert_eq!(f.value(0.0), 1e-7);
        let lin = parse_factor("cells.beta = 1:3:lin", &p).unwrap();
        assert_eq!(lin.value(0.25), 1.5);
        for (bad, says) in [
            ("cells.k_gg=1:2", "`cells.k_g`"),
            ("cells.k_g=2:1", "must be below"),
            ("cells.k_g=0:1:log", "LO > 0"),
            ("cells.k_g=1:2:exp", "unknown spacing"),
            ("cells.k_g=x:2", "not a finite number"),
            ("cells.k_g", "expected KEY=LO:HI"),
            ("initial.a_n=0.5:1.5", "out of range"),
            ("mechanics.growth_law=1:2", "named option"),
            ("initial.a_n=0.1:0.999", "with the other parameters"),
        ] {
            let e = parse_factor(bad, &p).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
            assert!(e.starts_with(&format!("--vary {bad}")), "{e}");
        }
    }

    #[test]
    fn design_rows_slices_and_values() {
        let d = design(Method::Sobol, 10);
        assert_eq!(d.rows(), 40);
        let points = d.points();
        assert_eq!(points.len(), 40);
        let mut covered = Vec::new();
        for i in 1..=3 {
            let r = d.slice_rows(i, 3);
            assert_eq!(r.start % d.block(), 0);
            covered.extend(r);
        }
        assert_eq!(covered, (0..40).collect::<Vec<_>>());
        let v = d.values(&points[0]);
        let p = d.params(&points[0]).unwrap();
        assert_eq!(v, vec![p.cells.k_g, p.cells.beta]);
        assert!((1e-7..=1e-5).contains(&v[0]) && (5e-6..=2e-5).contains(&v[1]));
        let m = design(Method::Morris, 4);
        assert_eq!(m.rows(), 12);
        assert_eq!(m.points().len(), 12);
        // design.json keeps every bit.
        let json = serde_json::to_string(&d).unwrap();
        let back: Design = serde_json::from_str(&json).unwrap();
        assert_eq!(back, d);
        assert_eq!(back.points(), points);
    }

    #[test]
    fn samples_survive_a_killed_write_and_merge() {
        let d = design(Method::Sobol, 2);
        let id = d.identity();
        let mut o = Outcomes::not_run();
        o.values = [0.5; OUTCOMES.len()];
        o.values[COMPLETED] = 1.0;
        o.values[5] = f64::NAN;
        o.t_days = 30.0;
        let mut text = format!("{}\n", d.header());
        text.push_str(&d.row(0, &[1e-6, 1e-5], &o, None, &id));
        text.push_str(&d.row(
            3,
            &[1e-6, 1e-5],
            &Outcomes::not_run(),
            Some("solver stopped, at x"),
            &id,
        ));
        let cut = d.row(5, &[1e-6, 1e-5], &o, None, &id);
        text.push_str(&cut[..cut.len() / 2]);
        let s = Samples::read(&d, text.as_bytes()).unwrap();
        assert_eq!(s.rows.keys().copied().collect::<Vec<_>>(), vec![0, 3]);
        assert!(s.rows[&0].values[5].is_nan());
        assert_eq!(s.rows[&0].values[0], 0.5);
        assert!(!s.rows[&3].completed());
        assert_eq!(s.missing(&d).len(), 6);
        // (NaN ≠ NaN: compare the rows' text.)
        assert_eq!(
            Samples::read(&d, s.to_csv(&d).as_bytes()).unwrap().lines,
            s.lines
        );
        let one = format!("{}\n{}", d.header(), d.row(1, &[1e-6, 1e-5], &o, None, &id));
        let mut other = Samples::read(&d, one.as_bytes()).unwrap();
        let mut merged = s.clone();
        merged.merge(other.clone()).unwrap();
        assert_eq!(merged.rows.len(), 3);
        other.lines.insert(0, "0,changed\n".into());
        assert!(merged.merge(other).is_err());
        assert!(Samples::read(&d, "run,other\n".as_bytes()).is_err());
    }

    /// A file cut inside a multi-byte character keeps its complete rows; a row of another
    /// study (another seed) is refused, saying so; a file that is no samples file (one
    /// endless line, as /dev/zero) is refused after one row's bytes.
    #[test]
    fn samples_of_another_study_or_no_study_are_refused() {
        let d = design(Method::Sobol, 2);
        let id = d.identity();
        let o = Outcomes::not_run();
        let mut text = format!("{}\n", d.header());
        text.push_str(&d.row(0, &[1e-6, 1e-5], &o, Some("stopped at φ"), &id));
        let cut = d.row(1, &[1e-6, 1e-5], &o, Some("stopped at φ"), &id);
        text.push_str(&cut);
        let bytes = text.as_bytes();
        // Cut inside the two bytes of the last φ.
        let cut_at = bytes.len() - cut.len() + cut.find('φ').unwrap() + 1;
        let s = Samples::read(&d, &bytes[..cut_at]).unwrap();
        assert_eq!(s.rows.keys().copied().collect::<Vec<_>>(), vec![0]);
        let mut other = d.clone();
        other.seed += 1;
        assert_ne!(other.identity(), id);
        let e = Samples::read(&other, bytes).unwrap_err();
        assert!(e.0.contains(&format!("is of study {id}")), "{e}");
        let zeros = std::io::repeat(0).take(1 << 40);
        let e = Samples::read(&d, zeros).unwrap_err();
        assert!(e.0.contains("not a samples file"), "{e}");
        #[cfg(unix)]
        {
            let zero = std::fs::File::open("/dev/zero").unwrap();
            assert!(Samples::read(&d, zero).is_err());
        }
    }

    /// A tampered design.json is refused before anything is allocated: a huge or too small
    /// `samples`, an unknown or inverted factor, a key twice.
    #[test]
    fn tampered_designs_are_refused() {
        let d = design(Method::Sobol, 2);
        d.validate().unwrap();
        for (samples, ok) in [
            (1, false),
            (1_000_000_000, false),
            (usize::MAX, false),
            (4, true),
        ] {
            let t = Design {
                samples,
                ..d.clone()
            };
            assert_eq!(t.validate().is_ok(), ok, "{samples}");
        }
        let mut t = d.clone();
        t.factors[0].key = "cells.k_gg".into();
        assert!(t.validate().unwrap_err().0.contains("cells.k_gg"));
        let mut t = d.clone();
        (t.factors[0].lo, t.factors[0].hi) = (t.factors[0].hi, t.factors[0].lo);
        assert!(t.validate().is_err());
        let mut t = d.clone();
        t.factors[1] = t.factors[0].clone();
        assert!(t.validate().unwrap_err().0.contains("twice"));
        let t = Design {
            second_order: true,
            method: Method::Morris,
            ..d.clone()
        };
        assert!(t.validate().is_err());
        let t = Design {
            factors: Vec::new(),
            ..d
        };
        assert!(t.validate().is_err());
    }

    #[test]
    fn indices_of_a_study_rank_its_parameters() {
        // Outcomes made up from the points: phi_n depends on k_g only.
        let d = design(Method::Sobol, 256);
        let mut s = Samples::default();
        for (r, p) in d.points().iter().enumerate() {
            let mut o = Outcomes::not_run();
            o.values = [1.0; OUTCOMES.len()];
            o.values[0] = (3.0 * p[0]).sin();
            o.t_days = 30.0;
            s.rows.insert(r, o);
        }
        let all = indices(&d, &s);
        let (strong, weak) = all[0].ranking(&d);
        assert_eq!(strong.len(), 1, "{strong:?} {weak:?}");
        assert!(strong[0].starts_with("cells.k_g"));
        assert_eq!(all[1].variance, 0.0);
        assert_eq!(sample_variance(&[1.0 / 24.0; 5]), 0.0);
        assert!((sample_variance(&[1.0, 2.0, 3.0]) - 1.0).abs() < 1e-15);
        let md = markdown(&d, &s, &all, "poromix sensitivity …", None);
        assert!(md.contains("Matters: cells.k_g"));
        assert!(md.contains("Constant over the runs"));
        let svg = chart_svg(&d, &all[0]);
        assert!(svg.contains("<rect") && svg.ends_with("</svg>\n"));
        let csv = indices_csv(&d, &all);
        assert_eq!(csv.lines().count(), 1 + OUTCOMES.len() * 2);
        assert_eq!(all[0].too_wide(), None);
        // A heavy-tailed outcome on few samples: said to be unconverged.
        let d = design(Method::Sobol, 16);
        let mut s = Samples::default();
        for (r, p) in d.points().iter().enumerate() {
            let mut o = Outcomes::not_run();
            o.values = [1.0; OUTCOMES.len()];
            o.values[0] = (25.0 * p[0] * p[1]).exp();
            s.rows.insert(r, o);
        }
        let all = indices(&d, &s);
        assert!(all[0].too_wide().is_some(), "{:?}", all[0]);
        assert!(markdown(&d, &s, &all, "c", None).contains("**Not converged:**"));
        assert!(indices2_csv(&d, &all).lines().count() == 1 && chart2_svg(&d, &all[0]).is_none());
    }

    #[test]
    fn a_second_order_study_names_its_interacting_pairs() {
        // phi_n = k_g-coordinate × beta-coordinate (S_12 = 1/7 of the variance, S_1 = S_2 =
        // 3/7); phi_v = the k_g coordinate alone (no interaction).
        // (The second-order estimator is the noisiest: at N = 512 its interval is 0.28 wide.)
        let mut d = design(Method::Sobol, 4096);
        d.second_order = true;
        assert_eq!(d.block(), 6);
        assert_eq!(d.rows(), 4096 * 6);
        let mut s = Samples::default();
        for (r, p) in d.points().iter().enumerate() {
            let mut o = Outcomes::not_run();
            o.values = [1.0; OUTCOMES.len()];
            o.values[0] = p[0] * p[1];
            o.values[1] = p[0];
            s.rows.insert(r, o);
        }
        let all = indices(&d, &s);
        assert_eq!(all[0].second.len(), 1);
        let p = all[0].second[0];
        assert!((p.value - 1.0 / 7.0).abs() < 0.05, "{p:?}");
        let (pairs, _) = all[0].interactions(&d);
        assert_eq!(pairs.len(), 1, "{pairs:?} {:?}", all[0].second);
        assert!(pairs[0].starts_with("cells.k_g × cells.beta"), "{pairs:?}");
        assert!(all[1].interactions(&d).0.is_empty());
        assert_eq!(all[0].too_wide_second(), None);
        let csv = indices2_csv(&d, &all);
        assert!(csv.starts_with("outcome,key_i,key_j,second,"));
        assert_eq!(csv.lines().count(), 1 + OUTCOMES.len());
        let svg = chart2_svg(&d, &all[0]).expect("a chart");
        assert!(svg.contains("k_g × beta") && svg.ends_with("</svg>\n"));
        let md = markdown(&d, &s, &all, "c", None);
        assert!(md.contains("Interacts: cells.k_g × cells.beta"), "{md}");
        assert!(md.contains("charts/phi_n-pairs.svg"));
        // The design round-trips, and a version-2 file (no second_order) reads as first order.
        let text = serde_json::to_string(&d).unwrap();
        assert_eq!(serde_json::from_str::<Design>(&text).unwrap(), d);
        let old = text.replace(",\"second_order\":true", "");
        assert!(!serde_json::from_str::<Design>(&old).unwrap().second_order);
    }
}
