//! `poromix figure SOURCE --kind probe|profiles|kymograph|sweep [--fields …] [--show-days …]
//! [--data FILE] [--style paper|slide] [--columns 1|2] --out F.svg|F.pdf|F.png`: a figure of
//! a run's folder, a sweep's folder, or a preset (run first, into a temporary folder that is
//! removed), for a paper or a slide.

use super::{CliError, FieldEveryArg, SetArgs, load_target};
use crate::artifacts::{self, atomic::write_atomic};
use crate::model::measurements::{self, Measurement, Sum};
use crate::model::{overrides, schema};
use crate::plot::export;
use crate::plot::figure::Style;
use crate::report::figures::{self, FigureError};
use crate::study::measured::RunData;
use crate::study::runner::{self, RunOptions};
use std::path::{Path, PathBuf};

/// What a figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// Fields at the probe (X = L/2) over time.
    Probe,
    /// Fields over X on chosen days (`--show-days`).
    Profiles,
    /// One field over t and X (ξ by default).
    Kymograph,
    /// A sweep's (or a study's) runs, one curve per run coloured by the varied key.
    Sweep,
}

/// The figure's size and lettering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StyleArg {
    /// A journal figure: serif at 8–9 pt, one column (85 mm) or two (175 mm) wide.
    Paper,
    /// A slide: sans-serif at 20 pt, 254 × 143 mm (16:9).
    Slide,
}

#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  poromix run default --out out/run && poromix figure out/run --data measured.csv --out probe.pdf
  poromix figure out/kg --kind sweep --fields phi_ecm --style slide --out kg.png
  poromix figure default --kind kymograph --fields c --out c.svg    # runs the preset first")]
/// Arguments of `figure`.
pub struct FigureArgs {
    /// A run's folder (`poromix run --out`), a sweep's folder (`poromix sweep --out`) or a
    /// study's with its runs (`poromix sensitivity --keep-runs --out`), or a preset name or
    /// TOML file (run first, into a temporary folder that is removed).
    pub source: String,
    /// What the figure shows.
    #[arg(long, value_enum, default_value = "probe")]
    pub kind: Kind,
    /// The quantities: columns of probe.csv or sums of them, e.g. `phi_n+phi_v+phi_q`
    /// [default: the four fractions; a kymograph: xi; a sweep: phi_ecm].
    #[arg(long, value_delimiter = ',', value_name = "Q,Q,...")]
    pub fields: Vec<String>,
    /// The days a profiles figure shows (each the nearest field time) [default: four, from
    /// day 0 to the last].
    #[arg(long = "show-days", value_delimiter = ',', value_name = "D,D,...")]
    pub show_days: Vec<f64>,
    /// Measurements to draw over the model, with error bars: a CSV
    /// `day,where,quantity,value,sigma` (see the book's data format page).
    #[arg(long, value_name = "FILE")]
    pub data: Option<PathBuf>,
    /// A paper figure or a slide.
    #[arg(long, value_enum, default_value = "paper")]
    pub style: StyleArg,
    /// A paper figure's width: one column (85 mm) or two (175 mm).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
    pub columns: u8,
    /// The file: .svg, .pdf or .png.
    #[arg(long)]
    pub out: PathBuf,
    /// A PNG's resolution, pixels per inch (a paper figure of one column at 300 dpi is
    /// 1004 px wide).
    #[arg(long, default_value_t = 300.0, value_name = "DPI")]
    pub dpi: f32,
    /// The `--set`s (a preset SOURCE only).
    #[command(flatten)]
    pub overrides: SetArgs,
    /// `--field-every-hours` (a preset SOURCE only).
    #[command(flatten)]
    pub fields_every: FieldEveryArg,
}

/// The largest data file read.
const MAX_DATA_BYTES: u64 = 16 << 20;

/// The file formats, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Svg,
    Pdf,
    Png,
}

fn format_of(path: &Path) -> Result<Format, CliError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("pdf") => Ok(Format::Pdf),
        Some("png") => Ok(Format::Png),
        _ => Err(CliError::input(format!(
            "--out {}: the figure's file ends in .svg, .pdf or .png",
            path.display()
        ))),
    }
}

impl From<FigureError> for CliError {
    fn from(e: FigureError) -> Self {
        CliError::input(e.0)
    }
}

/// Draws the figure and writes it (atomically): exit 0.
pub fn run(args: &FigureArgs) -> Result<u8, CliError> {
    let format = format_of(&args.out)?;
    if !(args.dpi.is_finite() && (24.0..=1200.0).contains(&args.dpi)) {
        return Err(CliError::input(format!(
            "--dpi {}: a PNG's resolution is 24 to 1200 pixels per inch",
            args.dpi
        )));
    }
    let fields = args
        .fields
        .iter()
        .map(|f| {
            Sum::parse(f).map_err(|bad| {
                let names: Vec<&str> = measurements::MEASURABLE.iter().map(|m| m.0).collect();
                CliError::input(format!(
                    "--fields {f}: `{bad}` is not one of {}, or a sum of them such as phi_n+phi_v+phi_q",
                    names.join(", ")
                ))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let source = Path::new(&args.source);
    let is_folder = source.is_dir();
    if is_folder && !(args.overrides.set.is_empty() && args.overrides.at.is_empty()) {
        return Err(CliError::input(format!(
            "--set and --at change a preset before it runs; {} is a folder of results",
            args.source
        )));
    }
    let style = match args.style {
        StyleArg::Paper => Style::Paper {
            columns: args.columns,
        },
        StyleArg::Slide => Style::Slide,
    };
    // A preset runs first, into a temporary folder that is removed.
    let mut _temporary = None;
    let folder: PathBuf = if is_folder {
        source.to_path_buf()
    } else {
        if args.kind == Kind::Sweep {
            return Err(CliError::input(format!(
                "--kind sweep draws a sweep's folder (`poromix sweep --out DIR`); {} is not a folder",
                args.source
            )));
        }
        let tmp = tempfile::Builder::new()
            .prefix(".poromix-tmp-figure-")
            .tempdir_in(".")
            .or_else(|_| tempfile::tempdir())
            .map_err(|e| CliError::io(Path::new("."), e))?;
        let dir = tmp.path().join("run");
        run_preset(args, &dir)?;
        _temporary = Some(tmp);
        dir
    };
    // Whether every run drawn reached its end.
    let mut completed = true;
    let svg = if args.kind == Kind::Sweep {
        let (chart, all) = sweep_figure(&folder, &fields, args)?;
        completed = all;
        chart.svg(style)
    } else {
        let run = RunData::read(&folder).map_err(|e| {
            CliError::input(format!(
                "{e} (SOURCE is a run's folder, a sweep's folder with --kind sweep, or a preset)"
            ))
        })?;
        let (data, data_path) = read_data(args, run.length_cm())?;
        if !run.summary.completed {
            completed = false;
            crate::cli::say!(
                "poromix: note: the run stopped before its end (day {:.2} of {}); the figure marks where",
                run.last_day(),
                run.summary.parameters.time.end_days
            );
        }
        match args.kind {
            Kind::Probe => {
                let fields = if fields.is_empty() && data.is_empty() {
                    figures::fractions()
                } else {
                    fields
                };
                figures::probe(&run, &fields, &data, &data_path)?.svg(style)
            }
            Kind::Profiles => {
                let fields = if fields.is_empty() {
                    figures::fractions()
                } else {
                    fields
                };
                figures::profiles(&run, &fields, &args.show_days, &data, &data_path)?.svg(style)
            }
            Kind::Kymograph => {
                let field = match fields.as_slice() {
                    [] => Sum::parse("xi").expect("xi is measurable"),
                    [one] => one.clone(),
                    _ => {
                        return Err(CliError::input(
                            "--kind kymograph draws one field: give one --fields",
                        ));
                    }
                };
                figures::kymograph(&run, &field, &data, &data_path)?.svg(style)
            }
            Kind::Sweep => unreachable!("drawn above"),
        }
    };
    let bytes = match format {
        Format::Svg => svg.into_bytes(),
        Format::Pdf => export::to_pdf(&svg).map_err(|e| CliError::input(e.to_string()))?,
        Format::Png => {
            // An SVG unit is a CSS pixel, 1/96 in.
            export::to_png(&svg, args.dpi / 96.0).map_err(|e| CliError::input(e.to_string()))?
        }
    };
    write_atomic(&args.out, &bytes).map_err(|e| CliError::io(&args.out, e))?;
    crate::cli::say!("wrote {}", args.out.display());
    // A figure of a run that stopped is drawn (its stop marked), and the exit code says so.
    Ok(if completed {
        super::EXIT_OK
    } else {
        super::EXIT_SOLVER
    })
}

/// Runs the preset SOURCE (with the `--set`s) into `dir`.
fn run_preset(args: &FigureArgs, dir: &Path) -> Result<(), CliError> {
    runner::check_field_every(args.fields_every.field_every_hours)?;
    let preset = load_target(&args.source)?;
    let sets = args.overrides.parse()?;
    let params = overrides::apply(&preset.params, &sets)?;
    let files = artifacts::follow_out(dir);
    let opts = RunOptions {
        field_every_hours: args.fields_every.field_every_hours,
        files: Some(files.clone()),
        history: false,
    };
    let mut outcome = runner::execute_with(&preset.name, params, &opts, &mut [])?;
    outcome.write(&files, &args.source, &args.overrides.texts())?;
    Ok(())
}

/// The `--data` file's measurements (none without it) and its name.
fn read_data(args: &FigureArgs, length_cm: f64) -> Result<(Vec<Measurement>, String), CliError> {
    let Some(path) = &args.data else {
        return Ok((Vec::new(), String::new()));
    };
    let name = path.display().to_string();
    let bytes = artifacts::read_bounded(path, MAX_DATA_BYTES)
        .map_err(|e| CliError::input(format!("--data {name}: {e}")))?;
    let text = String::from_utf8(bytes)
        .map_err(|_| CliError::input(format!("--data {name}: not UTF-8 text")))?;
    let data =
        measurements::parse(&text, &name, length_cm).map_err(|e| CliError::input(e.to_string()))?;
    Ok((data, name))
}

/// A sweep's figure: its `index.csv`'s runs, coloured by the first varied key; and
/// whether every run completed.
fn sweep_figure(
    dir: &Path,
    fields: &[Sum],
    args: &FigureArgs,
) -> Result<(crate::plot::figure::Chart, bool), CliError> {
    // A sweep's index.csv (`folder`, the keys, …), or a study's samples.csv (`run`, the
    // factors, …) with its runs kept (`--keep-runs`: runs/NNNNN/).
    let (table, lead, study) = if dir.join("index.csv").is_file() {
        (dir.join("index.csv"), "folder", false)
    } else {
        (dir.join("samples.csv"), "run", true)
    };
    let not_a_sweep = |why: String| {
        CliError::input(format!(
            "{}: not a sweep's or a study's folder ({why}); --kind sweep draws `poromix sweep --out DIR` or `poromix sensitivity --keep-runs --out DIR`",
            dir.display()
        ))
    };
    let bytes = artifacts::read_bounded(&table, MAX_DATA_BYTES)
        .map_err(|e| not_a_sweep(format!("no index.csv or samples.csv: {e}")))?;
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| not_a_sweep(e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    if header.first().map(String::as_str) != Some(lead) {
        return Err(not_a_sweep(format!("its first column is not `{lead}`")));
    }
    // The varied keys: the columns after the first that are keys of the schema.
    let keys: Vec<&String> = header[1..]
        .iter()
        .take_while(|h| schema::doc(h).is_some())
        .collect();
    let Some(key) = keys.first().map(|k| k.to_string()) else {
        return Err(not_a_sweep("it names no varied key".into()));
    };
    if study && !dir.join("runs").is_dir() {
        return Err(CliError::input(format!(
            "{}: a study keeps its runs only with `sensitivity --keep-runs`; this one has no runs/",
            dir.display()
        )));
    }
    let field = match fields {
        [] => Sum::parse("phi_ecm").expect("measurable"),
        [one] => one.clone(),
        _ => {
            return Err(CliError::input(
                "--kind sweep draws one field: give one --fields",
            ));
        }
    };
    let mut runs = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| not_a_sweep(e.to_string()))?;
        let (first, value) = (&rec[0], &rec[1]);
        let v: f64 = value.parse().map_err(|_| {
            CliError::input(format!(
                "{}: the varied key {key} is `{value}`, not a number: a sweep figure colours its runs by a number",
                table.display()
            ))
        })?;
        let folder = if study {
            let r: usize = first
                .parse()
                .map_err(|_| not_a_sweep(format!("run `{first}`")))?;
            dir.join("runs").join(format!("{r:05}"))
        } else {
            // The folder is the sweep's own name for a run: one plain component.
            if Path::new(first).components().count() != 1 || first.starts_with('.') {
                return Err(not_a_sweep(format!("run folder `{first}`")));
            }
            dir.join(first)
        };
        let run = RunData::read(&folder).map_err(|e| CliError::input(e.to_string()))?;
        runs.push((v, run));
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let length = runs.first().map_or(1.0, |(_, r)| r.length_cm());
    let (data, _) = read_data(args, length)?;
    let unit = schema::KEYS
        .iter()
        .find(|d| d.key == key)
        .map_or("", |d| d.unit.cgs());
    if keys.len() > 1 {
        crate::cli::say!(
            "poromix: note: {} keys vary; the figure colours its runs by the first, {key}",
            keys.len()
        );
    }
    let completed = runs.iter().all(|(_, r)| r.summary.completed);
    if !completed {
        crate::cli::say!(
            "poromix: note: {} of {} runs stopped before their end; the figure draws them grey and dotted",
            runs.iter().filter(|(_, r)| !r.summary.completed).count(),
            runs.len()
        );
    }
    Ok((figures::sweep(&runs, &key, unit, &field, &data)?, completed))
}
