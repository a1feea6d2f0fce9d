//! `poromix sweep PRESET --vary key=v1,v2,... [--vary ...] --out DIR [--emit-jobs]`:
//! the Cartesian product of the values, run in parallel, one folder per combination
//! and DIR/index.csv of headline results ([`crate::study::sweep`]); here the arguments are
//! parsed and the runs printed.

use super::{CliError, EXIT_OK, EXIT_SOLVER, SweepArgs, load_target, workers};
use crate::artifacts;
use crate::artifacts::names::{DATAPACKAGE_JSON, INDEX_CSV, SWEEP_JSON};
use crate::model::overrides::{self, Set};
use crate::model::schema;
use crate::study::outcomes::{OutcomeDays, TIMED};
use crate::study::runner;
use crate::study::sweep::{self as sw, PlannedRun, Sweep, SweepError, SweepPlan, Vary};
use std::fmt::Write as _;

/// `--outcome-days DAY,DAY,...` of `sweep` and `sensitivity`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct OutcomeDaysArg {
    /// Also give the probe's values on these days (e.g. `5,10,20`): one column `NAME@DAY`
    /// per day for each outcome with a value at a time (the fractions, c, p, u, r and the
    /// anisotropic share), linear between the two steps around the day, empty when the run
    /// stopped before it. Each day at most time.end_days.
    #[arg(
        long = "outcome-days",
        value_name = "DAY,DAY,...",
        allow_negative_numbers = true
    )]
    pub outcome_days: Option<String>,
}

impl OutcomeDaysArg {
    /// The days, parsed (none without the flag).
    pub fn parse(&self) -> Result<OutcomeDays, CliError> {
        match &self.outcome_days {
            None => Ok(OutcomeDays::default()),
            Some(raw) => OutcomeDays::parse(raw).map_err(CliError::input),
        }
    }
}

/// The forms of a sweep's `--vary`, for its messages.
const FORMS: &str = "KEY=V1,V2,... (e.g. cells.k_g=1e-7,1e-5) or KEY=LO:HI:N[:log] (N values from LO to HI, e.g. cells.k_g=1e-7:1e-5:5:log)";

/// Parses `key=v1,v2,...`, or `key=LO:HI:N[:log|:lin]` ([`range_values`]) checked against
/// `base` (the preset with the `--set`s) as `sensitivity` checks its ranges.
pub(crate) fn parse_vary(raw: &str, base: &crate::Params) -> Result<Vary, CliError> {
    let Some((key, values)) = raw.split_once('=') else {
        return Err(CliError::input(format!("--vary `{raw}`: expected {FORMS}")));
    };
    let key = key.trim();
    if values.contains(':') && !values.contains(',') {
        return Ok(Vary {
            key: key.to_string(),
            values: range_values(raw, key, values, base)?,
        });
    }
    if schema::doc(key).is_none() {
        // Let the --set machinery word the unknown-key error.
        overrides::apply(
            &crate::Params::default(),
            &[Set {
                key: key.to_string(),
                value: "0".into(),
                day: None,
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
            "--vary {key}: {} is not a TOML value (allowed: {allowed}; the forms: {FORMS})",
            super::escape(bad)
        )));
    }
    Ok(Vary {
        key: key.to_string(),
        values,
    })
}

/// The `N` values of `LO:HI:N[:log|:lin]` (`raw` is the whole `--vary`, `key` its key):
/// evenly spaced from LO to HI, both included, or evenly in their logarithm with `:log`
/// (`1e-7:1e-5:3:log` is 1e-7, 1e-6, 1e-5); whole numbers for a count key (each once).
/// LO and HI are checked as `sensitivity` checks its ranges.
fn range_values(
    raw: &str,
    key: &str,
    values: &str,
    base: &crate::Params,
) -> Result<Vec<String>, CliError> {
    let bad = |why: String| CliError::input(format!("--vary {raw}: {why}"));
    let parts: Vec<&str> = values.split(':').map(str::trim).collect();
    let (range, n) = match parts.as_slice() {
        [lo, hi, n] => (format!("{lo}:{hi}"), *n),
        [lo, hi, n, spacing] => (format!("{lo}:{hi}:{spacing}"), *n),
        [_, _] => {
            return Err(bad(format!(
                "a range needs the number of values, KEY=LO:HI:N[:log] (LO:HI[:log] alone is sensitivity's form; the forms: {FORMS})"
            )));
        }
        _ => return Err(bad(format!("expected {FORMS}"))),
    };
    let n: usize = n
        .parse()
        .ok()
        .filter(|n| (2..=10_000).contains(n))
        .ok_or_else(|| bad(format!("N `{n}` is not a whole number from 2 to 10000")))?;
    let r = schema::parse_key_range(&format!("{key}={range}"), base, None)
        .map_err(|why| bad(why.to_string()))?;
    let count = matches!(base.get(r.key), schema::Value::Count(_));
    let mut out: Vec<String> = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 / (n - 1) as f64;
        let v = match i {
            0 => r.lo,
            _ if i == n - 1 => r.hi,
            _ if r.log => 10f64.powf(r.lo.log10() + t * (r.hi.log10() - r.lo.log10())),
            _ => r.lo + t * (r.hi - r.lo),
        };
        let text = if count {
            format!("{}", v.round())
        } else {
            schema::Value::Real(v).text()
        };
        if out.contains(&text) {
            return Err(bad(format!(
                "{n} values give {text} twice (a count key takes whole numbers): give fewer"
            )));
        }
        out.push(text);
    }
    Ok(out)
}

/// Quotes `s` for a shell when needed, always on one line: text with a control character
/// (a newline in a path) is ANSI-C quoted (`$'…\x0a…'`, read by bash, zsh, ksh, busybox
/// and dash 0.5.12, and in POSIX.1-2024), so a job of `--emit-jobs` is never split.
pub(crate) fn shell_quote(s: &str) -> String {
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

/// A sweep's error as the command line's: a foreign index is bad input, a run's error keeps
/// its meaning.
fn cli_error(e: SweepError) -> CliError {
    match e {
        SweepError::Index { .. } => CliError::input(e.to_string()),
        SweepError::Run(e) => e.into(),
    }
}

/// Runs (or prints) the sweep ([`crate::study::sweep`]) and prints each run as it ends.
pub fn run(args: &SweepArgs) -> Result<u8, CliError> {
    runner::check_field_every(args.fields.field_every_hours)?;
    let preset = load_target(&args.target)?;
    let days = args.outcome_days.parse()?;
    if args.emit_jobs && !days.is_empty() {
        return Err(CliError::input(
            "--outcome-days: not with --emit-jobs (collect builds index.csv from each run's summary, which holds no per-day values): run the sweep itself",
        ));
    }
    let base = args.overrides.parse()?;
    let base_params = overrides::apply(&preset.params, &base)?;
    let varies = args
        .vary
        .iter()
        .map(|v| parse_vary(v, &base_params))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, v) in varies.iter().enumerate() {
        if varies[..i].iter().any(|w| w.key == v.key) {
            return Err(CliError::input(format!(
                "--vary {}: the key is varied twice (give all its values in one --vary)",
                v.key
            )));
        }
        // One value, one spelling: a varied key is not also set.
        if let Some(s) = base.iter().find(|s| s.day.is_none() && s.key == v.key) {
            return Err(CliError::input(format!(
                "--vary {}: the key is also given by --set {}: give it once",
                v.key,
                s.text()
            )));
        }
    }
    // Validate every combination before running any.
    let (mut folders, mut params, mut sets) = (Vec::new(), Vec::new(), Vec::new());
    for (i, combo) in sw::combinations(&varies).iter().enumerate() {
        let varied = combo.iter().map(|(key, value)| Set {
            key: key.clone(),
            value: value.clone(),
            day: None,
        });
        // The --set changes (fixed, then varied), then the --at steps: the order in which
        // `run` records them in its summary (what `collect` compares).
        let (ats, fixed): (Vec<&Set>, Vec<&Set>) = base.iter().partition(|s| s.day.is_some());
        let all: Vec<Set> = fixed
            .into_iter()
            .cloned()
            .chain(varied)
            .chain(ats.into_iter().cloned())
            .collect();
        let p = overrides::apply(&preset.params, &all)?;
        days.check_end(p.time.end_days).map_err(CliError::input)?;
        params.push(p);
        folders.push(PlannedRun {
            folder: sw::folder(i, combo),
            values: combo.iter().map(|(_, v)| v.clone()).collect(),
            overrides: all.iter().map(Set::text).collect(),
        });
        sets.push(all);
    }
    let base_params = overrides::apply(&preset.params, &base)?;
    let keys: Vec<String> = varies.iter().map(|v| v.key.clone()).collect();
    let sweep = Sweep {
        plan: SweepPlan::new(
            &preset.name,
            &base_params,
            args.fields.field_every_hours,
            &keys,
            &days,
            folders,
        ),
        preset: preset.name,
        target: args.target.clone(),
        params,
    };
    // An --out that is a link to a folder is followed.
    let out = &artifacts::follow_out(&args.out);
    let lock = super::lock_folder(out)?;
    // A folder of another sweep, or an index without its plan, is refused.
    super::save_or_check(
        &out.join(SWEEP_JSON),
        &sweep.plan,
        "sweep",
        |p| SweepPlan::load(p).map_err(|e| CliError::input(e.to_string())),
        &[out.join(INDEX_CSV)],
    )?;
    if args.emit_jobs {
        for (run, all) in sweep.plan.folders.iter().zip(&sets) {
            let mut line = format!(
                "poromix run {} --out {} --field-every-hours {}",
                shell_quote(&args.target),
                shell_quote(&args.out.join(&run.folder).to_string_lossy()),
                args.fields.field_every_hours
            );
            for s in all {
                let _ = write!(line, " {} {}", s.flag(), shell_quote(&s.text()));
            }
            crate::cli::say!("{line}");
        }
        return Ok(EXIT_OK);
    }
    let index = sweep
        .open(out, lock, workers(args.jobs.jobs))
        .map_err(cli_error)?;
    // The units and meanings of index.csv's columns, beside it.
    let package = out.join(DATAPACKAGE_JSON);
    let names: Vec<&str> = TIMED.iter().map(|o| o.name).collect();
    crate::artifacts::schema::sweep_package(&keys, days.fields(&names))
        .and_then(|text| crate::artifacts::atomic::write_atomic(&package, &text))
        .map_err(|e| CliError::io(&package, e))?;
    if !index.done.is_empty() {
        let total = sweep.plan.folders.len();
        crate::cli::say!(
            "resuming {}: {} of {total} combinations already in {INDEX_CSV}",
            args.out.display(),
            total - index.todo()
        );
    }
    let report = sweep
        .run(out, &index, |name, outcome| {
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
        })
        .map_err(cli_error)?;
    crate::cli::say!("wrote {}", report.index.display());
    Ok(if report.completed {
        EXIT_OK
    } else {
        EXIT_SOLVER
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_range_gives_n_values_evenly_or_evenly_in_their_logarithm() {
        let base = crate::Params::default();
        let v = |raw: &str| parse_vary(raw, &base).map(|v| v.values);
        assert_eq!(
            v("cells.k_g=1e-7:1e-5:3:log").unwrap(),
            ["1e-7", "1e-6", "1e-5"]
        );
        assert_eq!(
            v("time.dt_hours=0.25:1:4").unwrap(),
            ["0.25", "0.5", "0.75", "1"]
        );
        assert_eq!(
            v("domain.elements=50:200:4").unwrap(),
            ["50", "100", "150", "200"]
        );
        // Sensitivity's form, without N: the forms are named.
        let e = v("cells.k_g=1e-6:1e-5").unwrap_err().to_string();
        assert!(
            e.contains("needs the number of values") && e.contains("LO:HI:N"),
            "{e}"
        );
        let e = v("cells.k_g=1e-6:1e-5:1").unwrap_err().to_string();
        assert!(e.contains("from 2 to 10000"), "{e}");
        let e = v("cells.k_g=0:1e-5:3:log").unwrap_err().to_string();
        assert!(e.contains("LO > 0"), "{e}");
        let e = v("domain.elements=10:11:5").unwrap_err().to_string();
        assert!(e.contains("twice"), "{e}");
        let e = v("cells.k_g=1e-6;1e-5").unwrap_err().to_string();
        assert!(e.contains("LO:HI:N"), "{e}");
    }

    #[test]
    fn values_are_parsed_and_quoted() {
        let parse_vary = |raw: &str| parse_vary(raw, &crate::Params::default());
        let v = parse_vary("time.dt_hours=1, 0.5 ,0.25").unwrap();
        assert_eq!(v.values, ["1", "0.5", "0.25"]);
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
    }
}
