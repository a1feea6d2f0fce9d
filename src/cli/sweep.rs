//! `poromix sweep PRESET --vary key=v1,v2,... [--vary ...] --out DIR [--emit-jobs]`:
//! the Cartesian product of the values, run in parallel, one folder per combination
//! and DIR/index.csv of headline results.

use super::{CliError, EXIT_OK, EXIT_SOLVER, SweepArgs, load_target, parallel_map, workers};
use crate::artifacts;
use crate::artifacts::atomic::write_atomic;
use crate::artifacts::names::{INDEX_CSV, SWEEP_JSON, safe_name};
use crate::artifacts::summary::Summary;
use crate::model::overrides::{self, Set};
use crate::model::schema;
use crate::study::output::csv_field;
use crate::study::runner::{self, RunOptions};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// One `--vary`: a key and its values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Vary {
    /// Dotted key.
    pub key: String,
    /// The values as typed, in order.
    pub values: Vec<String>,
}

/// Parses `key=v1,v2,...`.
pub fn parse_vary(raw: &str) -> Result<Vary, CliError> {
    let Some((key, values)) = raw.split_once('=') else {
        return Err(CliError::input(format!(
            "--vary `{raw}`: expected KEY=V1,V2,..., e.g. cells.k_g=1e-7,1e-5"
        )));
    };
    let key = key.trim();
    if schema::doc(key).is_none() {
        // Let the --set machinery word the unknown-key error.
        overrides::apply(
            &crate::Params::default(),
            &[Set {
                key: key.to_string(),
                value: "0".into(),
            }],
        )?;
    }
    let values: Vec<String> = values
        .split(',')
        .map(|v| v.trim().to_string())
        .filter(|v| !v.is_empty())
        .collect();
    if values.is_empty() {
        return Err(CliError::input(format!("--vary `{raw}`: no values")));
    }
    // Each value is one TOML value (no newline, comment or control character), so that
    // `--emit-jobs` can never print a job over two lines.
    if let Some(bad) = values.iter().find(|v| overrides::toml_value(v).is_none()) {
        let allowed = schema::doc(key).map_or(String::new(), |d| d.allowed());
        return Err(CliError::input(format!(
            "--vary {key}: {} is not a TOML value (allowed: {allowed})",
            super::escape(bad)
        )));
    }
    Ok(Vary {
        key: key.to_string(),
        values,
    })
}

/// Every combination, as lists of sets (first `--vary` slowest).
pub fn combinations(varies: &[Vary]) -> Vec<Vec<Set>> {
    let mut out: Vec<Vec<Set>> = vec![Vec::new()];
    for v in varies {
        out = out
            .into_iter()
            .flat_map(|combo| {
                v.values.iter().map(move |value| {
                    let mut c = combo.clone();
                    c.push(Set {
                        key: v.key.clone(),
                        value: value.clone(),
                    });
                    c
                })
            })
            .collect();
    }
    out
}

/// Folder name of combination `i`.
pub fn folder(i: usize, combo: &[Set]) -> String {
    let parts: Vec<String> = combo.iter().map(Set::text).collect();
    safe_name(&format!("{i:03}_{}", parts.join("_")))
}

/// Quotes `s` for a shell when needed, always on one line: text with a control character
/// (a newline in a path) is ANSI-C quoted (`$'…\x0a…'`, read by bash, zsh, ksh, busybox
/// and dash 0.5.12, and in POSIX.1-2024), so a job of `--emit-jobs` is never split.
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.=/+:,@%".contains(c))
    {
        s.to_string()
    } else if s.chars().any(char::is_control) {
        let mut q = String::from("$'");
        for c in s.chars() {
            match c {
                '\\' => q.push_str("\\\\"),
                '\'' => q.push_str("\\'"),
                c if c.is_control() => {
                    let mut buf = [0; 4];
                    for b in c.encode_utf8(&mut buf).bytes() {
                        let _ = write!(q, "\\x{b:02x}");
                    }
                }
                c => q.push(c),
            }
        }
        q.push('\'');
        q
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// Runs (or prints) the sweep.
pub fn run(args: &SweepArgs) -> Result<u8, CliError> {
    runner::check_field_every(args.field_every_hours)?;
    let preset = load_target(&args.target)?;
    let base = overrides::parse_sets(&args.set)?;
    let varies = args
        .vary
        .iter()
        .map(|v| parse_vary(v))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, v) in varies.iter().enumerate() {
        if varies[..i].iter().any(|w| w.key == v.key) {
            return Err(CliError::input(format!(
                "--vary {}: the key is varied twice (give all its values in one --vary)",
                v.key
            )));
        }
    }
    let combos = combinations(&varies);
    // Validate every combination before running any.
    let mut jobs = Vec::new();
    for (i, combo) in combos.iter().enumerate() {
        let all: Vec<Set> = base.iter().chain(combo.iter()).cloned().collect();
        let params = overrides::apply(&preset.params, &all)?;
        jobs.push((folder(i, combo), combo.clone(), all, params));
    }
    let header = index_header(&varies);
    let base_params = overrides::apply(&preset.params, &base)?;
    let plan = SweepPlan::new(
        &preset.name,
        &base_params,
        args.field_every_hours,
        header.clone(),
        jobs.iter()
            .map(|(name, combo, all, _)| PlannedRun {
                folder: name.clone(),
                values: combo.iter().map(|s| s.value.clone()).collect(),
                overrides: all.iter().map(Set::text).collect(),
            })
            .collect(),
    );
    // An --out that is a link to a folder is followed.
    let out = &artifacts::follow_out(&args.out);
    let _lock = super::lock_folder(out)?;
    // A folder of another sweep, or an index without its plan, is refused.
    super::save_or_check(
        &out.join(SWEEP_JSON),
        &plan,
        "sweep",
        SweepPlan::load,
        &[out.join(INDEX_CSV)],
    )?;
    if args.emit_jobs {
        for (name, _, all, _) in &jobs {
            let mut line = format!(
                "poromix run {} --out {} --field-every-hours {}",
                shell_quote(&args.target),
                shell_quote(&args.out.join(name).to_string_lossy()),
                args.field_every_hours
            );
            for s in all {
                let _ = write!(line, " --set {}", shell_quote(&s.text()));
            }
            crate::cli::say!("{line}");
        }
        return Ok(EXIT_OK);
    }

    let index_path = out.join(INDEX_CSV);
    let io = |e: std::io::Error| CliError::io(&index_path, e);
    // Resume: a row is appended only once its run's files are committed, so the folders
    // listed are done; the others (a killed sweep's) run again.
    let (done, mut previous_ok) = match std::fs::symlink_metadata(&index_path) {
        Ok(_) => {
            let text = artifacts::read_text_bounded(&index_path, plan.max_index_bytes())
                .map_err(|e| CliError::input(format!("{}: {e}", index_path.display())))?;
            let rows = plan.read_index(&text).map_err(|e| {
                CliError::input(format!(
                    "{}: {e}; choose another --out",
                    index_path.display()
                ))
            })?;
            let ok = rows.iter().all(|(_, c)| *c);
            (rows.into_iter().map(|(n, _)| n).collect::<Vec<_>>(), ok)
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            write_atomic(&index_path, format!("{header}\n").as_bytes()).map_err(io)?;
            (Vec::new(), true)
        }
        Err(e) => return Err(io(e)),
    };
    let todo: Vec<_> = jobs
        .iter()
        .filter(|(name, ..)| !done.contains(name))
        .collect();
    if !done.is_empty() {
        crate::cli::say!(
            "resuming {}: {} of {} combinations already in {INDEX_CSV}",
            args.out.display(),
            jobs.len() - todo.len(),
            jobs.len()
        );
    }
    let index = std::sync::Mutex::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&index_path)
            .map_err(io)?,
    );
    let results = parallel_map(&todo, workers(args.jobs), |(name, combo, all, params)| {
        let opts = RunOptions {
            field_every_hours: args.field_every_hours,
            files: Some(out.join(name)),
            history: false,
        };
        let mut outcome = runner::execute(&preset.name, params.clone(), &opts)?;
        let texts: Vec<String> = all.iter().map(Set::text).collect();
        outcome.write(&out.join(name), &args.target, &texts)?;
        let values: Vec<String> = combo.iter().map(|s| s.value.clone()).collect();
        let row = Headline::of(&outcome).row(name, &values, &plan.study);
        let mut file = index
            .lock()
            .map_err(|_| CliError::input("the index file's lock is poisoned"))?;
        file.write_all(row.as_bytes()).map_err(io)?;
        crate::cli::say!(
            "{name}: {}",
            match &outcome.error {
                None => format!(
                    "completed, φ_n {:.4e}",
                    outcome.series.phi.last().map_or(0.0, |p| p[0])
                ),
                Some(e) => format!("STOPPED: {e}"),
            }
        );
        Ok::<_, CliError>(outcome.completed())
    });
    for r in results {
        previous_ok &= r?;
    }
    crate::cli::say!("wrote {}", index_path.display());
    Ok(if previous_ok { EXIT_OK } else { EXIT_SOLVER })
}

/// The header of a sweep's `index.csv`.
fn index_header(varies: &[Vary]) -> String {
    let mut header = String::from("folder");
    for v in varies {
        let _ = write!(header, ",{}", v.key);
    }
    header.push_str(
        ",completed,t_days,phi_n,phi_v,phi_q,phi_ecm,anisotropy_onset_probe_days,peak_pressure,stop,sweep",
    );
    header
}

/// Version of `sweep.json`. 2: the plan's identity, the preset, the base parameters'
/// identity, the field spacing and each run's overrides (what a resume and `collect` check).
pub const PLAN_VERSION: u32 = 2;

/// The largest `sweep.json` read.
pub const MAX_PLAN_BYTES: u64 = 64 << 20;

/// What every sweep saves as `DIR/sweep.json`: what `poromix collect DIR` needs to build
/// `index.csv` from the folders, and what a resume or a sweep into an old folder compares.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepPlan {
    /// Format version ([`PLAN_VERSION`]).
    pub version: u32,
    /// The plan's identity ([`SweepPlan::identity`]), the last field of every `index.csv`
    /// row.
    pub study: String,
    /// The preset's name.
    pub preset: String,
    /// The identity of the parameters every combination starts from (the preset with the
    /// `--set` overrides).
    pub base: String,
    /// Hours between full-field rows.
    pub field_every_hours: f64,
    /// The header of `index.csv`.
    pub header: String,
    /// Every run's folder (under DIR), its varied values and all its overrides.
    pub folders: Vec<PlannedRun>,
}

/// One run of a [`SweepPlan`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlannedRun {
    /// Its folder under DIR.
    pub folder: String,
    /// The values of the varied keys, as typed.
    pub values: Vec<String>,
    /// Every `--set` of the run (the fixed ones, then the varied), as its `summary.json`
    /// lists them.
    pub overrides: Vec<String>,
}

impl SweepPlan {
    /// The plan of a sweep of `preset` from `base`, its identity filled in.
    pub fn new(
        preset: &str,
        base: &crate::Params,
        field_every_hours: f64,
        header: String,
        folders: Vec<PlannedRun>,
    ) -> Self {
        let mut plan = Self {
            version: PLAN_VERSION,
            study: String::new(),
            preset: preset.to_string(),
            base: artifacts::identity(serde_json::to_string(base).unwrap_or_default().as_bytes()),
            field_every_hours,
            header,
            folders,
        };
        plan.study = plan.identity();
        plan
    }

    /// The identity of everything but [`SweepPlan::study`].
    pub fn identity(&self) -> String {
        let bare = Self {
            study: String::new(),
            ..self.clone()
        };
        artifacts::identity(serde_json::to_string(&bare).unwrap_or_default().as_bytes())
    }

    /// Reads `path`, refusing another version and an edited plan.
    pub fn load(path: &Path) -> Result<Self, CliError> {
        let text = artifacts::read_text_bounded(path, MAX_PLAN_BYTES)
            .map_err(|e| CliError::input(format!("cannot read {}: {e}", path.display())))?;
        let version = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v["version"].as_u64());
        if version.is_some_and(|v| v != u64::from(PLAN_VERSION)) {
            return Err(CliError::input(format!(
                "{}: sweep plan version {} (this poromix reads {PLAN_VERSION}, whose plans carry the identity that keeps other sweeps' results out): run the sweep again in a new folder",
                path.display(),
                version.unwrap_or_default()
            )));
        }
        let plan: Self = serde_json::from_str(&text).map_err(|e| {
            CliError::input(format!("{}: not a poromix sweep plan: {e}", path.display()))
        })?;
        if plan.identity() != plan.study {
            return Err(CliError::input(format!(
                "{}: the plan was edited (its identity {} is not that of what it holds)",
                path.display(),
                plan.study
            )));
        }
        Ok(plan)
    }

    /// The largest `index.csv` of this plan read (64 KiB a row).
    pub fn max_index_bytes(&self) -> u64 {
        (self.folders.len() as u64 + 1) * (64 << 10)
    }

    /// The folders listed in an `index.csv` of this plan and whether each completed;
    /// `Err` when its header or a row is another sweep's. A partial last line (a killed
    /// sweep) is left out.
    pub fn read_index(&self, text: &str) -> Result<Vec<(String, bool)>, String> {
        if text.lines().next() != Some(self.header.as_str()) {
            return Err(format!(
                "it belongs to another sweep (its header is not `{}`)",
                self.header
            ));
        }
        let keys = self.header.split(',').count() - 11;
        let mut rows = Vec::new();
        for l in text.split_inclusive('\n').skip(1) {
            let Some(l) = l.strip_suffix('\n') else {
                continue;
            };
            let mut f = l.split(',');
            let (Some(name), Some(completed)) = (f.next(), f.nth(keys)) else {
                continue;
            };
            let study = l.rsplit(',').next().unwrap_or("");
            if study != self.study {
                return Err(format!(
                    "the row of {name} is of sweep {study}, not of this sweep {}",
                    self.study
                ));
            }
            rows.push((name.to_string(), completed == "true"));
        }
        Ok(rows)
    }
}

/// A run's headline results: one `index.csv` row, from the run itself or from the
/// `summary.json` it wrote (a run made elsewhere).
#[derive(Debug, Clone, PartialEq)]
pub struct Headline {
    /// Reached time.end_days.
    pub completed: bool,
    /// Time reached, days.
    pub t_days: f64,
    /// Final probe fractions.
    pub phi: [f64; 4],
    /// First time the probe is anisotropic, days.
    pub onset: Option<f64>,
    /// Largest |p|, dyne/cm².
    pub peak_pressure: f64,
    /// The solver's stop, in words ("" when completed).
    pub stop: String,
}

impl Headline {
    /// From a run just made.
    pub fn of(o: &runner::RunOutcome) -> Self {
        let s = &o.series;
        Self {
            completed: o.completed(),
            t_days: s.last_t(),
            phi: s.phi.last().copied().unwrap_or_default(),
            onset: s.probe_anisotropy_onset(),
            peak_pressure: o.peak_pressure(),
            stop: o.error.as_ref().map_or(String::new(), |e| e.to_string()),
        }
    }

    /// From a run's `summary.json` ([`runner::RunOutcome::summary`]).
    pub fn from_summary(s: &Summary) -> Self {
        let phi = s
            .final_probe
            .map_or([f64::NAN; 4], |f| [f.phi_n, f.phi_v, f.phi_q, f.phi_ecm]);
        Self {
            completed: s.completed,
            t_days: s.t_days,
            phi,
            onset: s.anisotropy_onset_probe_days,
            peak_pressure: s.peak_pressure,
            stop: s.stop.as_ref().map_or(String::new(), |e| e.message.clone()),
        }
    }

    /// The `index.csv` row (with its newline), the sweep's identity `study` last.
    pub fn row(&self, name: &str, values: &[String], study: &str) -> String {
        let mut row = name.to_string();
        for v in values {
            let _ = write!(row, ",{}", csv_field(v));
        }
        let _ = writeln!(
            row,
            ",{},{},{:e},{:e},{:e},{:e},{},{:e},{},{}",
            self.completed,
            self.t_days,
            self.phi[0],
            self.phi[1],
            self.phi[2],
            self.phi[3],
            self.onset.map_or(String::new(), |t| t.to_string()),
            self.peak_pressure,
            csv_field(&self.stop),
            study
        );
        row
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_and_names() {
        let v = vec![
            parse_vary("cells.k_g=1e-7,1e-5").unwrap(),
            parse_vary("time.dt_hours=1, 0.5 ,0.25").unwrap(),
        ];
        let c = combinations(&v);
        assert_eq!(c.len(), 6);
        assert_eq!(c[1][1].value, "0.5");
        assert_eq!(folder(1, &c[1]), "001_cells.k_g=1e-7_time.dt_hours=0.5");
        assert!(
            parse_vary("cells.k_gg=1")
                .unwrap_err()
                .to_string()
                .contains("cells.k_g")
        );
        assert!(parse_vary("cells.k_g=").is_err());
        let e = parse_vary("cells.k_g=1e-7,1e-5\n[x]").unwrap_err();
        let text = e.to_string();
        assert!(text.starts_with("--vary cells.k_g: "), "{e:?}");
        assert!(text.contains("\\n[x]") && !text.contains('\n'), "{e:?}");
        assert!(parse_vary("cells.k_g=1e-7 # c").is_err());
        assert!(parse_vary("cells.k_g").is_err());
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("x=\"y\""), "'x=\"y\"'");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
    }
}
