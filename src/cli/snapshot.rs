//! `poromix snapshot PRESET|FILE [--day D] [--size WxH] [--field F] [--profiles] [--figure] [--ascii]
//! [--compare PRESET] [--set k=v]... | --lesson NAME --scene K ... --out FILE.svg|FILE.png|FILE.txt`: the explorer's screen at day D, drawn
//! by the same renderer without a terminal (so a user's CI can snapshot it too); a PNG is
//! the SVG rasterised with the embedded DejaVu Sans Mono (no system fonts needed).

use super::{CliError, SetArgs};
use clap::Args;

/// Arguments of `snapshot`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix snapshot default --day 12 --field c --profiles --figure --out day12.png
  poromix snapshot --lesson isotropy-front --scene 4 --reveal --figure --out scene4.svg
  poromix snapshot perfused-ic1-kg2-csat --compare static-ic1-kg2-csat --day 10 --out two.svg")]
pub struct SnapshotArgs {
    /// Preset name or TOML file (not with `--lesson`).
    #[arg(required_unless_present_any = ["lesson", "open"])]
    pub target: Option<String>,
    /// Draw a scene of a lesson (a builtin lesson's name or a lesson file): its preset,
    /// changes, view, field, day and caption.
    #[arg(long, value_name = "NAME|FILE", conflicts_with_all = ["target", "day", "field", "profiles", "compare"], requires = "scene")]
    pub lesson: Option<String>,
    /// The scene of `--lesson` to draw, from 1 (a question scene, `ask`: its question at
    /// t = 0).
    #[arg(long, value_name = "K", requires = "lesson")]
    pub scene: Option<usize>,
    /// Draw a question scene answered: at its day, with its caption (as `PageDown` shows it).
    #[arg(long, requires = "scene")]
    pub reveal: bool,
    /// Run a second preset beside it and draw both (two heatmaps; the `--set`s apply to both).
    #[arg(long, value_name = "PRESET|FILE")]
    pub compare: Option<String>,
    /// The day to draw [default: the end time].
    #[arg(long, allow_negative_numbers = true)]
    pub day: Option<f64>,
    /// Screen size in cells, WIDTHxHEIGHT.
    #[arg(long, default_value = "120x36", value_name = "WxH")]
    pub size: String,
    /// The heatmap's field [default: xi].
    #[arg(long, value_enum, ignore_case = true)]
    pub field: Option<crate::sim::Field>,
    /// Show the profiles over x instead of the probe over time (below 180 columns).
    #[arg(long)]
    pub profiles: bool,
    /// A clean figure for slides: the preset, its changes and the time as the title, the
    /// panels with their legends and axes; no key bar, run state, speed, step or iteration
    /// counts.
    #[arg(long)]
    pub figure: bool,
    /// The picture's background [default: dark].
    #[arg(long, value_enum, default_value = "dark")]
    pub theme: crate::explorer::Theme,
    /// Pure ASCII, as `explore --ascii` draws it (a `.txt` of it is plain ASCII).
    #[arg(long)]
    pub ascii: bool,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: SetArgs,
    /// The picture: FILE.svg (colours), FILE.png (colours, 2 px per SVG unit, in the
    /// embedded DejaVu Sans Mono), FILE.txt (characters, no colours), or `-`: the text to
    /// standard output.
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// Draw the screen a share string describes (the explorer's `y`): its preset and
    /// changes, lesson and scene, compared run, day, view, field, probe and locked ranges.
    #[arg(long, value_name = "STRING", conflicts_with_all = ["target", "lesson", "scene", "reveal", "compare", "day", "field", "profiles", "set", "at"])]
    pub open: Option<String>,
}

/// Exit 0 with the picture written; 1 when the run stopped before day D (the picture
/// shows the stop); 2 for bad input; 3 when the file cannot be written.
pub fn run(args: &SnapshotArgs) -> Result<u8, CliError> {
    use crate::explorer::{ColorMode, picture};

    // `-`: the text to standard output (a terminal that cannot run the explorer).
    let to_stdout = args.out.as_os_str() == "-";
    let format = if to_stdout {
        picture::Format::Text
    } else {
        picture::Format::from_path(&args.out).ok_or_else(|| {
            CliError::input(format!(
                "--out {}: the picture's name must end in .svg, .png or .txt, or be - (text to standard output)",
                args.out.display()
            ))
        })?
    };
    let (width, height) = parse_size(
        &args.size,
        crate::explorer::ui::MIN_WIDTH,
        crate::explorer::ui::MIN_HEIGHT,
    )?;
    let colors = if format == picture::Format::Text {
        ColorMode::NoColor
    } else {
        ColorMode::TrueColor
    };
    let (app, day) = match &args.open {
        Some(text) => {
            let o = super::explore::open_share(text)?;
            let mut app = crate::explorer::App::new(
                o.preset.clone(),
                crate::explorer::app::Options {
                    colors,
                    theme: args.theme,
                    sets: o.sets.clone(),
                    compare: o.compare.clone(),
                    lesson: o.lesson.as_ref().map(|(l, _, _)| l.clone()),
                    scene: o.lesson.as_ref().map_or(0, |(_, k, _)| *k),
                    paused: true,
                    ..Default::default()
                },
            );
            app.set_up_share(&o);
            // A broadcast made while its run ran names no day: its end.
            let day = o.share.t.unwrap_or(o.params.time.end_days);
            (picture::run_headless(app, day)?, day)
        }
        None => snapshot_app(args, colors)?,
    };
    draw(args, app, (format, to_stdout), (width, height), day)
}

/// The explorer `snapshot` draws when no share string is given: the target or the lesson's
/// scene, run to the day.
fn snapshot_app(
    args: &SnapshotArgs,
    colors: crate::explorer::ColorMode,
) -> Result<(crate::explorer::App, f64), CliError> {
    use super::load_target;
    use crate::explorer::app::View;
    use crate::explorer::picture;
    use crate::model::overrides;
    let (preset, sets, scene) = match (&args.lesson, args.scene) {
        (Some(name), Some(k)) => {
            let lesson = crate::lesson::load(name)?;
            let n = lesson.scenes.len();
            if !(1..=n).contains(&k) {
                return Err(CliError::input(format!(
                    "--scene {k}: out of range (allowed: 1 ..= {n}, the scenes of {})",
                    lesson.name
                )));
            }
            args.overrides.refuse_with_lesson(&lesson.name)?;
            let scene = lesson.scenes[k - 1].clone();
            let (p, s) = (scene.preset.clone(), scene.sets.clone());
            (p, s, Some((lesson, k - 1)))
        }
        _ => {
            let target = args
                .target
                .as_deref()
                .unwrap_or(crate::presets::DEFAULT_PRESET);
            (load_target(target)?, args.overrides.parse()?, None)
        }
    };
    let params = overrides::apply(&preset.params, &sets)?;
    let end = params.time.end_days;
    let day = match &scene {
        Some((l, k)) => l.scenes[*k].day,
        None => args.day.unwrap_or(end),
    };
    if !(day.is_finite() && (0.0..=end).contains(&day)) {
        return Err(CliError::input(format!(
            "--day {day}: out of range (allowed: 0 ..= time.end_days = {end})"
        )));
    }
    if let Some(refused) = crate::sim::cost::refusal(&params) {
        return Err(CliError::input(format!("{}: {refused}", preset.name)));
    }
    let compare = match (&scene, &args.compare) {
        (Some((l, k)), _) => l.scenes[*k].compare.clone(),
        (None, Some(c)) => Some(load_target(c)?),
        (None, None) => None,
    };
    if let Some(c) = &compare {
        let cp = overrides::apply(&c.params, &sets)
            .map_err(|e| CliError::input(format!("--compare {}: {e}", c.name)))?;
        if let Some(refused) = crate::sim::cost::refusal(&cp) {
            return Err(CliError::input(format!("--compare {}: {refused}", c.name)));
        }
    }
    let theme = args.theme;
    let field = args.field.unwrap_or(crate::sim::Field::Xi);
    let mut app = picture::headless(
        picture::Headless {
            preset,
            sets,
            compare,
            lesson: scene,
            reveal: args.reveal,
        },
        day,
        colors,
        theme,
    )?;
    if app.lesson.is_none() {
        app.field = field;
        if args.profiles {
            app.view = View::Profiles;
        }
    }
    Ok((app, day))
}

/// Draws `app` as `args` ask and writes it (or the text to standard output).
fn draw(
    args: &SnapshotArgs,
    mut app: crate::explorer::App,
    (format, to_stdout): (crate::explorer::picture::Format, bool),
    (width, height): (u16, u16),
    day: f64,
) -> Result<u8, CliError> {
    use crate::artifacts::atomic::write_atomic;
    use crate::explorer::app::RunState;
    use crate::explorer::picture;
    let theme = args.theme;
    app.figure = args.figure;
    app.ascii = args.ascii;
    let buf = picture::render(&app, width, height);
    let bytes = picture::encode(&buf, theme, format)
        .map_err(|e| CliError::input(format!("--out {}: {e}", args.out.display())))?;
    if to_stdout {
        use std::io::Write as _;
        let mut out = std::io::stdout().lock();
        out.write_all(&bytes)
            .and_then(|()| out.flush())
            .map_err(|e| CliError::io(&args.out, e))?;
        // The text alone on stdout; a stop is said on stderr (and by the exit code).
        if let RunState::Stopped(e) = &app.run {
            let _ = writeln!(
                std::io::stderr(),
                "the solver stopped at day {:.2}, before day {day}: {e}",
                app.latest_t()
            );
            return Ok(super::EXIT_SOLVER);
        }
        return Ok(super::EXIT_OK);
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| CliError::io(dir, e))?;
    }
    write_atomic(&args.out, &bytes).map_err(|e| CliError::io(&args.out, e))?;
    match &app.run {
        RunState::Stopped(e) => {
            crate::cli::say!(
                "wrote {} at day {:.2}: the solver stopped before day {day}: {e}",
                args.out.display(),
                app.latest_t()
            );
            Ok(super::EXIT_SOLVER)
        }
        _ => {
            crate::cli::say!("wrote {} at day {:.2}", args.out.display(), app.latest_t());
            Ok(super::EXIT_OK)
        }
    }
}

/// `WIDTHxHEIGHT`, from `min_w`×`min_h` (the explorer's smallest screen) to 1000×1000.
fn parse_size(text: &str, min_w: u16, min_h: u16) -> Result<(u16, u16), CliError> {
    let bad = || {
        CliError::input(format!(
            "--size {text}: expected WIDTHxHEIGHT, e.g. 120x36 (from {min_w}x{min_h} to 1000x1000)"
        ))
    };
    let (w, h) = text.split_once(['x', 'X', '×']).ok_or_else(bad)?;
    let (w, h): (u16, u16) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !(min_w..=1000).contains(&w) || !(min_h..=1000).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}
