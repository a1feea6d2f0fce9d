//! `explore` (the default command): the interactive explorer over a running simulation,
//! its arguments and the checks made before the terminal is touched (feature `tui`).

use super::{CliError, SetArgs, fail, load_target};
use crate::presets;
use clap::Args;
use std::process::ExitCode;

/// Arguments of `explore` (the default: no target, no flags, when no command is given).
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix                                   # the explorer on the default preset
  poromix explore perfused-ic1-kg1-csat --theme light
  poromix explore my-preset.toml --set cells.k_g=1e-6 --ascii --mouse")]
pub struct ExploreArgs {
    /// Preset name or TOML file [default: the default preset].
    pub target: Option<String>,
    /// The terminal's background [default: from COLORFGBG, else dark].
    #[arg(long, value_enum)]
    pub theme: Option<crate::explorer::Theme>,
    /// Pure ASCII (fonts or terminals without Unicode): curves in `*`, box lines in
    /// `+ - |`, shades in ` .:#@`, Greek letters as Latin ones (φ f, ξ xi, r̄ rbar; the
    /// anisotropic share is `aniso share`).
    #[arg(long)]
    pub ascii: bool,
    /// Capture the mouse: a click on the heatmap moves the probe and the cursor, the wheel
    /// the cursor (off by default, so that the terminal selects and copies text; `M`
    /// switches it while it runs).
    #[arg(long, conflicts_with = "no_mouse")]
    pub mouse: bool,
    /// Leave the mouse to the terminal (the default; kept for the scripts that pass it).
    #[arg(long)]
    pub no_mouse: bool,
    /// Colours the terminal shows [default: from NO_COLOR, COLORTERM and TERM: 16 for
    /// `linux` and `screen`].
    #[arg(long, value_enum)]
    pub colors: Option<crate::explorer::ColorDepth>,
    /// The most frames a second drawn while the simulation runs (keys are drawn at once);
    /// fewer send fewer bytes over a slow link.
    #[arg(long, default_value_t = crate::explorer::DEFAULT_FPS, value_parser = clap::value_parser!(u32).range(1..=60))]
    pub fps: u32,
    /// Start paused at t = 0 (`space` starts the run): for a class, the screen is explained
    /// before anything moves.
    #[arg(long)]
    pub paused: bool,
    /// Step through a lesson: a builtin lesson's name (`isotropy-front`,
    /// `perfused-vs-static`) or a lesson TOML file; PgDn / PgUp change scenes.
    #[arg(long, value_name = "NAME|FILE", conflicts_with_all = ["target", "compare"])]
    pub lesson: Option<String>,
    /// Run a second preset beside it, in step, with two heatmaps and both runs in the
    /// strips (the `--set`s apply to both; not with `--lesson`, whose scenes bring their
    /// own `compare`).
    #[arg(long, value_name = "PRESET|FILE")]
    pub compare: Option<String>,
    /// Open the screen a share string describes (`y` shows one): its preset and changes,
    /// lesson and scene, compared run, day, view, field, probe and locked ranges.
    #[arg(long, value_name = "STRING", conflicts_with_all = ["target", "lesson", "compare", "follow", "set", "at"])]
    pub open: Option<String>,
    /// Rewrite FILE (atomically) with this screen's share string whenever it changes, for
    /// the explorers that follow it (`--follow FILE`; FILE may sit on a shared folder).
    #[arg(long, value_name = "FILE", conflicts_with = "follow")]
    pub broadcast: Option<std::path::PathBuf>,
    /// Follow the explorer that broadcasts to FILE (`--broadcast FILE`): each of its
    /// screens is applied here; `F` stops following (look around) and follows again.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["target", "lesson", "compare", "set", "at"])]
    pub follow: Option<std::path::PathBuf>,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: SetArgs,
}

impl Default for ExploreArgs {
    /// `poromix` alone: the default preset with the flags' defaults.
    fn default() -> Self {
        Self {
            target: None,
            theme: None,
            ascii: false,
            mouse: false,
            no_mouse: false,
            colors: None,
            fps: crate::explorer::DEFAULT_FPS,
            paused: false,
            lesson: None,
            compare: None,
            open: None,
            broadcast: None,
            follow: None,
            overrides: SetArgs::default(),
        }
    }
}

/// The preset `explore` opens (the default one when none is given) and its `--set`
/// changes, checked as `run` checks them (same messages, exit 2) and against the
/// explorer's limits ([`crate::sim::cost::refusal`]), before the terminal is touched.
pub fn explore_preset(args: &ExploreArgs) -> Result<crate::explorer::Opening, CliError> {
    use crate::model::overrides;
    // A share string (`--open`), or the followed file's at the start (none yet, or one
    // that does not open: the default preset until a good one comes).
    let opened = match (&args.open, &args.follow) {
        (Some(text), _) => Some(open_share(text)?),
        (None, Some(file)) => std::fs::read_to_string(file)
            .ok()
            .and_then(|text| crate::explorer::share::open_text(&text).ok())
            .filter(|o| crate::sim::cost::refusal(&o.params).is_none()),
        (None, None) => None,
    };
    if let Some(o) = opened {
        return Ok(crate::explorer::Opening {
            preset: o.preset.clone(),
            sets: o.sets.clone(),
            lesson: o.lesson.as_ref().map(|(l, _, _)| l.clone()),
            compare: o.compare.clone(),
            scene: o.lesson.as_ref().map_or(0, |(_, k, _)| *k),
            share: Some(o),
            broadcast: args.broadcast.clone(),
            follow: args.follow.clone(),
        });
    }
    let lesson = match &args.lesson {
        Some(l) => Some(crate::lesson::load(l)?),
        None => None,
    };
    let preset = match &lesson {
        Some(l) => l.scenes[0].preset.clone(),
        None => load_target(args.target.as_deref().unwrap_or(presets::DEFAULT_PRESET))?,
    };
    let sets = match &lesson {
        Some(l) => {
            args.overrides.refuse_with_lesson(&l.name)?;
            l.scenes[0].sets.clone()
        }
        None => args.overrides.parse()?,
    };
    let params = overrides::apply(&preset.params, &sets)?;
    if let Some(refused) = crate::sim::cost::refusal(&params) {
        return Err(CliError::input(format!("{}: {refused}", preset.name)));
    }
    let compare = match &args.compare {
        Some(c) => {
            let other = load_target(c)?;
            let cp = overrides::apply(&other.params, &sets)
                .map_err(|e| CliError::input(format!("--compare {}: {e}", other.name)))?;
            if let Some(refused) = crate::sim::cost::refusal(&cp) {
                return Err(CliError::input(format!(
                    "--compare {}: {refused}",
                    other.name
                )));
            }
            Some(other)
        }
        None => None,
    };
    Ok(crate::explorer::Opening {
        preset,
        sets,
        lesson,
        compare,
        scene: 0,
        share: None,
        broadcast: args.broadcast.clone(),
        follow: args.follow.clone(),
    })
}

/// The screen a share string describes (`--open`), refused with the reason (exit 2) when it
/// is damaged, of another version, or names a builtin that has changed, and checked against
/// the explorer's limits.
pub fn open_share(text: &str) -> Result<crate::explorer::share::Opened, CliError> {
    let o = crate::explorer::share::open_text(text)
        .map_err(|e| CliError::input(format!("--open: {e}")))?;
    if let Some(refused) = crate::sim::cost::refusal(&o.params) {
        return Err(CliError::input(format!(
            "--open: {}: {refused}",
            o.preset.name
        )));
    }
    if let Some(c) = &o.compare {
        let cp = crate::model::overrides::apply(&c.params, &o.sets)
            .map_err(|e| CliError::input(format!("--open: the compared run {}: {e}", c.name)))?;
        if let Some(refused) = crate::sim::cost::refusal(&cp) {
            return Err(CliError::input(format!(
                "--open: the compared run {}: {refused}",
                c.name
            )));
        }
    }
    Ok(o)
}

/// `explore` (and no command): the interactive explorer over a running simulation of the
/// preset of [`explore_preset`], its `--set` changes applied to every preset it loads.
pub fn explore(args: &ExploreArgs) -> ExitCode {
    use std::io::IsTerminal as _;
    let opening = match explore_preset(args) {
        Ok(found) => found,
        Err(e) => return fail(&e),
    };
    if !(std::io::stdin().is_terminal() && std::io::stdout().is_terminal()) {
        let target = args.target.as_deref().unwrap_or(presets::DEFAULT_PRESET);
        return fail(&CliError::input(format!(
            "the explorer needs an interactive terminal; for a headless run use `poromix run {target}`"
        )));
    }
    // A terminal that cannot address the cursor gets one line, before any control code.
    let term = std::env::var("TERM").unwrap_or_default();
    if let Some(why) = crate::explorer::term::refusal(&term, crate::explorer::term::terminfo_entry)
    {
        let target = args.target.as_deref().unwrap_or(presets::DEFAULT_PRESET);
        return fail(&CliError::input(format!(
            "{why}, which the explorer needs; for its screen as text use `poromix snapshot {target} --out F.txt` (or `--out -`), for a headless run `poromix run {target}`"
        )));
    }
    let launch = crate::explorer::Launch {
        theme: args.theme,
        colors: args.colors.map(Into::into),
        ascii: args.ascii,
        mouse: args.mouse,
        fps: args.fps,
        paused: args.paused,
    };
    match crate::explorer::run(opening, &launch) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&CliError::Explorer(e.to_string())),
    }
}
