//! The study's design: the varied [`Factor`]s, the [`Method`], the sample count and the
//! seed, saved as `design.json`, and its deterministic points.

use crate::artifacts::{journal, rows, schema as columns};
use crate::model::Params;
use crate::model::schema::{Key, ParamError, Value};
use crate::model::{protocol, schema};
use crate::stats::gsa;
use crate::study::outcomes::{OUTCOMES, OutcomeDays, Outcomes, TIMED};
use serde::{Deserialize, Serialize};

/// How many times [`Design::points`] generated the points of a design, by its seed: the
/// test that a study generates them a fixed number of times whatever its size.
/// The largest `design.json` read (the base parameters and the factors: a few kilobytes).
pub const MAX_DESIGN_BYTES: u64 = 1 << 20;

/// Why a saved design cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Unreadable {
        /// The file.
        path: std::path::PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// It is not a design.
    #[error("{}: not a poromix design: {reason}", path.display())]
    NotADesign {
        /// The file.
        path: std::path::PathBuf,
        /// What the parser said.
        reason: String,
    },
    /// A design of a version this poromix does not read.
    #[error(
        "{}: design version {found} (this poromix reads {DESIGN_VERSION}){}",
        path.display(),
        if *found < 2 { VERSION_1 } else { "" }
    )]
    Version {
        /// The file.
        path: std::path::PathBuf,
        /// Its version.
        found: u32,
    },
    /// Its base parameters are out of range.
    #[error("{}: base parameters: {source}", path.display())]
    Base {
        /// The file.
        path: std::path::PathBuf,
        /// The first bad key.
        source: Box<ParamError>,
    },
    /// Its factors, method or samples are refused ([`Design::validate`]).
    #[error("{}: {source}", path.display())]
    Invalid {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: DesignError,
    },
}

/// Why a version 1 design is refused.
const VERSION_1: &str = "; version 1 lacks the outcome `aniso_share` (it has `xi_switches`) and was run \
     with the small-strain, unlagged defaults, so its rows cannot be resumed or merged \
     with new ones: start the study again in a new folder (version 2 designs, which \
     lack only --second-order, are still read)";

impl Design {
    /// Reads a saved design (at most [`MAX_DESIGN_BYTES`]) and checks it
    /// ([`Design::validate`]). Version 2 lacks only `second_order` (read as false): the
    /// same study.
    pub fn load(path: &std::path::Path) -> Result<Self, LoadError> {
        let at = || path.to_path_buf();
        let text = crate::artifacts::read_text_bounded(path, MAX_DESIGN_BYTES)
            .map_err(|source| LoadError::Unreadable { path: at(), source })?;
        let mut d: Design = serde_json::from_str(&text).map_err(|e| LoadError::NotADesign {
            path: at(),
            reason: e.to_string(),
        })?;
        if d.version == 2 {
            d.version = DESIGN_VERSION;
        }
        if d.version != DESIGN_VERSION {
            return Err(LoadError::Version {
                path: at(),
                found: d.version,
            });
        }
        d.base.validate().map_err(|e| LoadError::Base {
            path: at(),
            source: Box::new(e),
        })?;
        d.validate()
            .map_err(|source| LoadError::Invalid { path: at(), source })?;
        Ok(d)
    }
}

#[cfg(test)]
pub(crate) static POINTS_GENERATED: std::sync::Mutex<std::collections::BTreeMap<u64, usize>> =
    std::sync::Mutex::new(std::collections::BTreeMap::new());

/// The study's method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Method {
    /// Morris elementary effects: μ*, μ, σ over `samples` trajectories of d + 1 runs.
    Morris,
    /// Sobol indices (Saltelli sampling; Saltelli's first-order and Jansen's total
    /// estimators): `samples` base samples of d + 2 runs.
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

/// One varied parameter: a number key of the schema, or the day of a protocol step
/// (`protocol.K.day`), and its range, uniform in the value or (`log`) in its logarithm.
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
    if let Some((key, range)) = raw.split_once('=')
        && let Some(k) = key
            .trim()
            .strip_prefix("protocol.")
            .and_then(|rest| rest.strip_suffix(".day"))
    {
        // Any K: a step the protocol has, else said so (0, -1 and 2^64 are steps it has not).
        return match protocol::day_key_step(key.trim()) {
            Some(k) => parse_day_factor(raw, k, range, base),
            None => Err(DesignError(format!(
                "--vary {raw}: {}",
                no_such_step(k, base.protocol.len())
            ))),
        };
    }
    let r = schema::parse_key_range(raw, base, None).map_err(|why| {
        // A list of values, or a count of them: sweep's forms.
        let count = |r: &str| {
            r.split(':')
                .nth(2)
                .is_some_and(|n| n.trim().parse::<usize>().is_ok())
        };
        let sweep = raw.contains(',') || raw.split_once('=').is_some_and(|(_, r)| count(r));
        let hint = if sweep {
            " (KEY=V1,V2,... and KEY=LO:HI:N[:log] are sweep's forms; sensitivity samples a range, KEY=LO:HI[:log])"
        } else {
            ""
        };
        DesignError(format!("--vary {raw}: {why}{hint}"))
    })?;
    Ok(Factor {
        key: r.key.name().to_string(),
        lo: r.lo,
        hi: r.hi,
        log: r.log,
    })
}

/// Why `protocol.K.day` names no step of a protocol of `steps` steps (K as typed).
fn no_such_step(k: &str, steps: usize) -> String {
    format!(
        "the preset's protocol has {steps} step(s), numbered from 1, so there is no step {k} (add one with --at DAY:KEY=VALUE or [[protocol]])"
    )
}

/// `protocol.K.day=LO:HI[:log]`: the day step K of the base's protocol is due, varied
/// (e.g. the day perfusion starts); both ends must keep the steps in order and before
/// `time.end_days`, so every day between them does too.
fn parse_day_factor(
    raw: &str,
    k: usize,
    range: &str,
    base: &Params,
) -> Result<Factor, DesignError> {
    let bad = |why: String| DesignError(format!("--vary {raw}: {why}"));
    let (lo, hi, log) = schema::parse_range(range).map_err(|e| bad(e.to_string()))?;
    let steps = base.protocol.len();
    if k > steps {
        return Err(bad(no_such_step(&k.to_string(), steps)));
    }
    for v in [lo, hi] {
        let mut p = base.clone();
        set_factor(&mut p, &protocol::day_key(k), v)
            .and_then(|()| p.validate())
            .map_err(|e| bad(format!("day {v} with the other parameters: {e}")))?;
    }
    Ok(Factor {
        key: protocol::day_key(k),
        lo,
        hi,
        log,
    })
}

/// Sets the factor `key` of `p` to `v`: a number key of the schema (counts rounded,
/// through [`Params::set`]) or the day of a protocol step (`protocol.K.day`, which
/// [`Params::validate`] checks with the others). A value outside the key's own range is
/// the key's error (a factor's values lie within the range its ends were checked in).
fn set_factor(p: &mut Params, key: &str, v: f64) -> Result<(), ParamError> {
    if let Some(k) = protocol::day_key_step(key) {
        if let Some(step) = p.protocol.get_mut(k - 1) {
            step.day = v;
        }
        return Ok(());
    }
    let refused = |allowed: String| ParamError {
        keys: vec![key.to_string()],
        value: v.to_string(),
        allowed,
        why: None,
        step: None,
    };
    let Some(k) = Key::parse(key) else {
        return Err(refused(String::new()));
    };
    let value = Value::of_number(k, v).ok_or_else(|| refused(k.doc().allowed()))?;
    p.set(k, value).map_err(|_| refused(k.doc().allowed()))
}

/// The value of the factor `key` in `p`, as [`set_factor`] names it.
fn get_factor(p: &Params, key: &str) -> Option<f64> {
    match protocol::day_key_step(key) {
        Some(k) => p.protocol.get(k - 1).map(|s| s.day),
        None => schema::doc(key).and_then(|d| d.get(p)),
    }
}

/// The units of the factor `key`.
pub fn factor_units(key: &str) -> &'static str {
    match protocol::day_key_step(key) {
        Some(_) => crate::model::units::Unit::Day.cgs(),
        None => schema::doc(key).map_or("", |d| d.unit.cgs()),
    }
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
    /// The days of `--outcome-days`, as given (ascending): each [`TIMED`] quantity is an
    /// outcome `NAME@DAY` a day too. Absent when none, so that a design without them, and
    /// its identity, are what they were.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outcome_days: Vec<String>,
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
        #[cfg(test)]
        if let Ok(mut counts) = POINTS_GENERATED.lock() {
            *counts.entry(self.seed).or_default() += 1;
        }
        let d = self.factors.len();
        match self.method {
            Method::Sobol => gsa::saltelli_design(d, self.samples, self.second_order, self.seed),
            Method::Morris => gsa::morris_design(d, self.samples, MORRIS_LEVELS, self.seed),
        }
    }

    /// The parameters of a point, validated (a joint constraint can fail inside the box).
    pub fn params(&self, point: &[f64]) -> Result<Params, crate::model::schema::ParamError> {
        let mut p = self.base.clone();
        for (f, &u) in self.factors.iter().zip(point) {
            set_factor(&mut p, &f.key, f.value(u))?;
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
            .map(|(f, &u)| match set_factor(&mut p, &f.key, f.value(u)) {
                Ok(()) => get_factor(&p, &f.key).unwrap_or(f64::NAN),
                Err(_) => f64::NAN,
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

    /// The days of [`Design::outcome_days`], parsed (a saved design's were checked when
    /// it was made; one that no longer parses has none).
    pub fn days(&self) -> OutcomeDays {
        OutcomeDays::parse(&self.outcome_days.join(",")).unwrap_or_default()
    }

    /// The per-day outcomes' names, `NAME@DAY` ([`OutcomeDays::columns`] of [`TIMED`]).
    pub fn day_outcomes(&self) -> Vec<String> {
        let names: Vec<&str> = TIMED.iter().map(|o| o.name).collect();
        if self.outcome_days.is_empty() {
            return Vec::new();
        }
        self.days().columns(&names)
    }

    /// Every outcome the study ranks, in column order, with its meaning: [`OUTCOMES`], then
    /// the per-day ones ("φ_n at the probe on day 10").
    pub fn outcome_docs(&self) -> Vec<(String, String)> {
        let names: Vec<&str> = TIMED.iter().map(|o| o.name).collect();
        OUTCOMES
            .iter()
            .map(|o| (o.name.to_string(), o.meaning.to_string()))
            .chain(
                self.days()
                    .fields(&names)
                    .into_iter()
                    .map(|f| (f.name, f.description)),
            )
            .collect()
    }

    /// The columns of `samples.csv` ([`rows::sample_columns`]).
    pub fn columns(&self) -> Vec<String> {
        let keys: Vec<&str> = self.factors.iter().map(|f| f.key.as_str()).collect();
        let days = self.day_outcomes();
        let names: Vec<&str> = OUTCOMES
            .iter()
            .map(|o| o.name)
            .chain(days.iter().map(String::as_str))
            .collect();
        rows::sample_columns(&keys, &names)
    }

    /// The header of `samples.csv`.
    pub fn header(&self) -> String {
        self.columns().join(",")
    }

    /// The columns of `samples.csv` with their units and meanings: a factor's from the
    /// parameter schema (a number, as `{:e}` writes every factor's value), an outcome's from
    /// its declaration ([`OUTCOMES`]).
    pub fn fields(&self) -> Vec<columns::Field> {
        let mut out = columns::fields_of(columns::SAMPLE_LEAD);
        out.extend(self.factors.iter().map(|f| columns::Field {
            kind: columns::Kind::Number.table_schema(),
            ..columns::Field::key(&f.key, "the run's value of this factor")
        }));
        out.extend(OUTCOMES.iter().map(|o| o.field()));
        let names: Vec<&str> = TIMED.iter().map(|o| o.name).collect();
        out.extend(self.days().fields(&names));
        out.extend(columns::fields::<rows::SampleTail>());
        out
    }

    /// The `datapackage.json` of the study's folder: `samples.csv`.
    pub fn package(&self) -> std::io::Result<Vec<u8>> {
        columns::package_json(
            "poromix-sensitivity",
            "A poromix sensitivity study",
            &[columns::Table {
                path: crate::artifacts::names::SAMPLES_CSV,
                fields: self.fields(),
            }],
        )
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
    /// ([`Design::identity`]). `at_days` are the per-day outcomes ([`Design::day_outcomes`]).
    pub fn row(
        &self,
        run: usize,
        values: &[f64],
        o: &Outcomes,
        at_days: &[f64],
        stop: Option<&str>,
        study: &str,
    ) -> String {
        let tail = rows::SampleTail {
            t_days: o.t_days,
            stop: stop.unwrap_or("").replace(['\n', '\r'], " "),
            study: study.to_string(),
        };
        let outcomes: Vec<f64> = o.values().iter().chain(at_days).copied().collect();
        let line = rows::sample_line(run, values, &outcomes, &tail).unwrap_or_default();
        String::from_utf8(line).unwrap_or_default()
    }
}
