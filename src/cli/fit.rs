//! `poromix fit PRESET --data FILE --free KEY=LO:HI[:log] [--free …] [--set …] [--at …]
//! [--profile-likelihood] --out DIR`: the free keys that best fit measured data, by
//! weighted least squares ([`crate::stats::fit`]), with their intervals, correlations and
//! residuals, written as one set: `fit.json`, `FIT.md`, `fit.svg` (the data over the fitted
//! model) and `best/` (the fitted run's folder).

use super::{CliError, FieldEveryArg, SetArgs, load_target};
use crate::artifacts::atomic::Staged;
use crate::artifacts::lock::Lock;
use crate::artifacts::{self, read_bounded};
use crate::model::measurements::{self, Measurement};
use crate::model::schema::{self, Key, Value};
use crate::model::statement::Place;
use crate::model::{Params, overrides};
use crate::plot::figure::Style;
use crate::report::{figures, fit as report};
use crate::stats::fit::{self, Free, Profile};
use crate::study::measured::{self, RunData};
use crate::study::runner::{self, RunOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  poromix fit default --data cells.csv --free cells.k_g=1e-6:2e-5:log --out out/fit
  poromix fit default --data cells.csv --free cells.k_g=1e-6:2e-5:log --free cells.k_q=1e-7:1e-5:log --profile-likelihood --out out/fit2")]
/// Arguments of `fit`.
pub struct FitArgs {
    /// Preset name or TOML file.
    pub target: String,
    /// The measurements: a CSV `day,where,quantity,value,sigma` (the book's data format).
    #[arg(long, value_name = "FILE")]
    pub data: PathBuf,
    /// A key to fit and its bounds, `KEY=LO:HI`, searched in its logarithm with `:log`
    /// (repeatable); the search starts from the preset's value, clamped into the bounds.
    #[arg(long = "free", value_name = "KEY=LO:HI[:log]", required = true)]
    pub free: Vec<String>,
    /// Also profile-likelihood intervals (each key along its range, the others refit).
    #[arg(long = "profile-likelihood")]
    pub profile_likelihood: bool,
    /// Output directory: fit.json, FIT.md, fit.svg and best/ (the fitted run).
    #[arg(long)]
    pub out: PathBuf,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: SetArgs,
    /// `--field-every-hours` (the field rows measurements away from the probe are read on).
    #[command(flatten)]
    pub fields: FieldEveryArg,
}

/// The largest data file read.
const MAX_DATA_BYTES: u64 = 16 << 20;

/// The free keys of `raw` (`KEY=LO:HI[:log]`) on `base`: real keys, each once.
fn free_keys(raw: &[String], base: &Params) -> Result<Vec<(Key, Free)>, CliError> {
    let mut out: Vec<(Key, Free)> = Vec::new();
    for r in raw {
        let range = schema::parse_key_range(r, base, None).map_err(|why| {
            CliError::input(format!("--free {r}: {why} (the form: KEY=LO:HI[:log])"))
        })?;
        let key = range.key;
        if !matches!(base.get(key), Value::Real(_)) {
            return Err(CliError::input(format!(
                "--free {r}: {} is a whole number; a fit moves real-valued keys",
                key.name()
            )));
        }
        if out.iter().any(|(k, _)| *k == key) {
            return Err(CliError::input(format!(
                "--free {r}: {} is free twice",
                key.name()
            )));
        }
        let start = base.get(key).number();
        out.push((
            key,
            Free {
                name: key.name().to_string(),
                lo: range.lo,
                hi: range.hi,
                log: range.log,
                start,
            },
        ));
    }
    Ok(out)
}

/// `base` with the free keys at `theta`, validated.
fn with_values(base: &Params, keys: &[Key], theta: &[f64]) -> Result<Params, String> {
    let mut p = base.clone();
    for (key, &v) in keys.iter().zip(theta) {
        p.set(*key, Value::Real(v))
            .map_err(|e| format!("{}: {e:?}", key.name()))?;
    }
    p.validate().map_err(|e| e.to_string())?;
    Ok(p)
}

/// Runs `params` into `dir` (the fitted run, kept) and reads it back; an error for a run
/// that stopped.
fn run_into(
    name: &str,
    params: Params,
    field_every_hours: f64,
    dir: &Path,
) -> Result<RunData, String> {
    let opts = RunOptions {
        field_every_hours,
        files: Some(dir.to_path_buf()),
        history: false,
    };
    let mut outcome =
        runner::execute_with(name, params, &opts, &mut []).map_err(|e| e.to_string())?;
    outcome
        .write(&artifacts::follow_out(dir), name, &[])
        .map_err(|e| e.to_string())?;
    if let Some(e) = &outcome.error {
        return Err(format!("the run stopped: {e}"));
    }
    RunData::read(dir).map_err(|e| e.to_string())
}

/// The weighted residuals (model − value)/σ of `data` on `run`.
fn residuals(run: &RunData, data: &[Measurement]) -> Result<Vec<f64>, String> {
    data.iter()
        .map(|m| {
            run.at(m)
                .map(|v| (v - m.value) / m.sigma)
                .ok_or_else(|| format!("line {}: day {} is outside the run", m.line, m.day))
        })
        .collect()
}

/// Fits, reports and writes the set: exit 0.
pub fn run(args: &FitArgs) -> Result<u8, CliError> {
    runner::check_field_every(args.fields.field_every_hours)?;
    let preset = load_target(&args.target)?;
    let sets = args.overrides.parse()?;
    let base = overrides::apply(&preset.params, &sets)?;
    let frees = free_keys(&args.free, &base)?;
    let keys: Vec<Key> = frees.iter().map(|(k, _)| *k).collect();
    let free: Vec<Free> = frees.into_iter().map(|(_, f)| f).collect();
    let data_name = args.data.display().to_string();
    let bytes = read_bounded(&args.data, MAX_DATA_BYTES)
        .map_err(|e| CliError::input(format!("--data {data_name}: {e}")))?;
    let text = String::from_utf8(bytes)
        .map_err(|_| CliError::input(format!("--data {data_name}: not UTF-8 text")))?;
    let data = measurements::parse(&text, &data_name, base.domain.length_cm)
        .map_err(|e| CliError::input(e.to_string()))?;
    let end = base.time.end_days;
    if let Some(m) = data.iter().find(|m| m.day > end) {
        return Err(CliError::input(format!(
            "{data_name}:{}: day {} is after the run's end, time.end_days = {end}",
            m.line, m.day
        )));
    }
    if data.len() < free.len() {
        return Err(CliError::input(format!(
            "{data_name}: {} measurements for {} free keys: a fit needs at least as many",
            data.len(),
            free.len()
        )));
    }
    let dir = artifacts::follow_out(&args.out);
    let io = |e: std::io::Error| CliError::io(&dir, e);
    let lock = Lock::beside(&dir).map_err(io)?;
    let set = Staged::create(&dir, &lock)
        .map_err(io)?
        .owning(&["fit.json", "FIT.md", "fit.svg", "best"]);
    // The fitted run's folder is made inside the stage: an interrupted fit leaves none of
    // it (the stage is removed), a finished one copies it into the set as `best/`.
    let scratch = set.path().join(".runs");
    std::fs::create_dir(&scratch).map_err(io)?;
    let counter = std::sync::atomic::AtomicUsize::new(0);
    let every = args.fields.field_every_hours;
    // Field rows only when a measurement is away from the probe.
    let fields = data.iter().any(|m| m.place != Place::Probe);
    let model = |theta: &[f64]| -> Result<Vec<f64>, String> {
        let params = with_values(&base, &keys, theta)?;
        counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let run = measured::run_in_memory(&preset.name, params, every, fields)?;
        residuals(&run, &data)
    };
    crate::cli::say!(
        "fit {} to {} measurements of {data_name}: {}",
        super::escape(&preset.name),
        data.len(),
        free.iter()
            .map(|f| format!(
                "{} in [{:e}, {:e}]{}",
                f.name,
                f.lo,
                f.hi,
                if f.log { " (log)" } else { "" }
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let started = std::time::Instant::now();
    // A model that fails (a run that stops) ends the fit with no result: nothing is
    // written (the staged set is dropped), and the exit code is the solver's.
    let stopped = |what: &str, e: fit::FitError| {
        let line = super::escape(&format!("{what} stopped, no result: {e}").replace('\n', " "));
        let _ = writeln!(std::io::stderr(), "poromix: error: {line}");
        super::EXIT_SOLVER
    };
    let best = match fit::fit(&model, &free) {
        Ok(best) => best,
        Err(e) => return Ok(stopped("the fit", e)),
    };
    let profiles: Option<Vec<Profile>> = if args.profile_likelihood {
        match fit::profile(&model, &free, &best) {
            Ok(p) => Some(p),
            Err(e) => return Ok(stopped("the profile", e)),
        }
    } else {
        None
    };
    let seconds = started.elapsed().as_secs_f64();
    // The fitted run, kept.
    let params = with_values(&base, &keys, &best.estimate).map_err(CliError::input)?;
    let best_dir = scratch.join("best");
    let run = run_into(&preset.name, params, every, &best_dir).map_err(CliError::input)?;
    let model_values: Vec<f64> = data.iter().map(|m| run.at(m).unwrap_or(f64::NAN)).collect();
    let warnings = report::warnings(&best);
    let doc = report::FitReport {
        preset: preset.name.clone(),
        data: data_name.clone(),
        overrides: args.overrides.texts(),
        free: free.clone(),
        fit: best.clone(),
        profile: profiles.clone(),
        residuals: report::residual_rows(&data, &model_values, &best.residuals),
        warnings: warnings.clone(),
        // Every run: the search's, the profiles', and the fitted one kept.
        runs: counter.load(std::sync::atomic::Ordering::Relaxed) + 1,
        seconds,
    };
    // The figure: the data over the fitted run (those of the first measurement's unit, if
    // the file mixes units).
    let unit = data[0].quantity.unit();
    let shown: Vec<Measurement> = data
        .iter()
        .filter(|m| m.quantity.unit() == unit)
        .cloned()
        .collect();
    let figure = figures::probe(&run, &[], &shown, &data_name)
        .map_err(|e| CliError::input(e.0))?
        .svg(Style::Paper { columns: 1 });
    let json = serde_json::to_string_pretty(&doc).map_err(|e| io(std::io::Error::other(e)))?;
    set.write("fit.json", format!("{json}\n").as_bytes())
        .map_err(io)?;
    set.write("FIT.md", report::markdown(&doc).as_bytes())
        .map_err(io)?;
    set.write("fit.svg", figure.as_bytes()).map_err(io)?;
    for entry in std::fs::read_dir(&best_dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if entry.file_type().map_err(io)?.is_file() && !name.starts_with('.') {
            let bytes = std::fs::read(entry.path()).map_err(io)?;
            set.write(&format!("best/{name}"), &bytes).map_err(io)?;
        }
    }
    std::fs::remove_dir_all(&scratch).map_err(io)?;
    set.commit().map_err(io)?;
    crate::cli::say_raw!("{}", report::table(&doc));
    for w in &warnings {
        crate::cli::say!("warning: {w}");
    }
    crate::cli::say!(
        "{} runs in {seconds:.2} s; wrote {}/{{fit.json, FIT.md, fit.svg, best/}}",
        doc.runs,
        dir.display()
    );
    Ok(super::EXIT_OK)
}
