//! The headless command line: `list`, `check`, `run`, `reproduce`, `sweep`, `converge`,
//! `snapshot`, `steady`, `sensitivity`, `collect`.
//! `main.rs` parses [`Cli`] and hands every command but `explore` to [`dispatch`].
//!
//! Exit codes: 0 success, 1 the solver stopped early (or, for `check --lesson`, a lesson's
//! statement is false), 2 bad input (one-line message), 3 an output could not be written.

/// `println!` that ignores a closed stdout (e.g. `poromix reproduce | head`) instead of
/// panicking; the command goes on and still writes its files. Control characters other
/// than newline and tab are escaped ([`escape_lines`]), so no text from a file or an
/// argument reaches the terminal as an escape sequence.
macro_rules! say {
    () => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout());
    }};
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), "{}", $crate::cli::escape_lines(&format!($($arg)*)));
    }};
}

/// `print!` that ignores a closed stdout, with [`escape_lines`].
macro_rules! say_raw {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), "{}", $crate::cli::escape_lines(&format!($($arg)*)));
    }};
}

pub(crate) use {say, say_raw};

pub mod check;
pub mod collect;
pub mod converge;
#[cfg(feature = "tui")]
pub mod explore;
pub mod figure;
pub mod fit;
pub mod list;
pub mod progress;
pub mod reproduce;
pub mod run;
pub mod sensitivity;
#[cfg(feature = "tui")]
pub mod snapshot;
pub mod steady;
pub mod sweep;

use crate::presets::{self, Preset};
use clap::{Args, Parser, Subcommand};
use std::io::Write as _;
use std::process::ExitCode;

/// Exit code: success.
pub(crate) const EXIT_OK: u8 = 0;
/// Exit code: the solver stopped before the end time.
pub(crate) const EXIT_SOLVER: u8 = 1;
/// Exit code: bad input (parameters, files, arguments).
pub const EXIT_INPUT: u8 = 2;
/// Exit code: an output could not be written (a folder that is a file, a full disk, a
/// name too long, another run writing into the same folder).
pub(crate) const EXIT_IO: u8 = 3;

/// poromix: poroelastic mixture model of engineered cartilage growth.
#[derive(Debug, Parser)]
#[command(name = "poromix", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    /// The command; none opens the explorer on the default preset.
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
/// The commands.
pub enum Command {
    /// List the embedded presets with their descriptions.
    #[command(after_help = "Examples:
  poromix list
  poromix list | grep perfused")]
    List,
    /// Validate a preset or file and print its resolved parameters (TOML).
    Check(CheckArgs),
    /// Run a preset or file headless; write probe.csv, fields.csv and summary.json.
    Run(RunArgs),
    /// Run the 16 scenario presets and check the paper's claims (MODEL.md §7).
    Reproduce(ReproduceArgs),
    /// Run the Cartesian product of parameter values.
    Sweep(SweepArgs),
    /// Observed orders of convergence in h and Δt on the probe series.
    Converge(ConvergeArgs),
    /// Open the interactive explorer (the default when no command is given).
    #[cfg(feature = "tui")]
    Explore(explore::ExploreArgs),
    /// Draw the explorer's screen at a given day without a terminal, as SVG or text.
    #[cfg(feature = "tui")]
    Snapshot(snapshot::SnapshotArgs),
    /// Draw a figure of a run, a sweep or a preset for a paper or a slide (SVG, PDF, PNG).
    Figure(figure::FigureArgs),
    /// Fit free keys to measured data: estimates, intervals, correlations, residuals.
    Fit(fit::FitArgs),
    /// Homogeneous steady states of the well-mixed ODEs, their stability and branches.
    Steady(steady::SteadyArgs),
    /// Global sensitivity of the outcomes to parameters (Morris or Sobol indices).
    Sensitivity(sensitivity::SensitivityArgs),
    /// Merge the jobs of `sensitivity --emit-jobs` or `sweep --emit-jobs` run elsewhere.
    Collect(collect::CollectArgs),
    /// Print a shell completion script (bash, zsh or fish).
    Completions(CompletionsArgs),
}

/// Arguments of `completions`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix completions bash > ~/.local/share/bash-completion/completions/poromix
  poromix completions zsh > ~/.zfunc/_poromix      # a folder on $fpath
  poromix completions fish > ~/.config/fish/completions/poromix.fish")]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: CompletionShell,
}

/// The shells `completions` writes a script for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CompletionShell {
    /// Bash.
    Bash,
    /// Zsh.
    Zsh,
    /// Fish.
    Fish,
}

/// Prints the completion script of `shell` for the whole command line.
fn completions(args: &CompletionsArgs) -> Result<u8, CliError> {
    use clap::CommandFactory as _;
    let shell = match args.shell {
        CompletionShell::Bash => clap_complete::Shell::Bash,
        CompletionShell::Zsh => clap_complete::Shell::Zsh,
        CompletionShell::Fish => clap_complete::Shell::Fish,
    };
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut Cli::command(), "poromix", &mut script);
    std::io::stdout()
        .write_all(&script)
        .map_err(|e| CliError::io(std::path::Path::new("stdout"), e))?;
    Ok(EXIT_OK)
}

/// `--set KEY=VALUE`, shared by every command that loads a preset.
#[derive(Debug, Default, Clone, Args)]
pub struct SetArgs {
    /// Override a parameter, e.g. `time.dt_hours=0.5` or `mechanics.growth_law=none`
    /// (repeatable; a sweep, a study or reproduce applies it to every run).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Change a parameter during the run: from the first step boundary at or after DAY,
    /// e.g. `7:culture.traction=1.0` (repeatable; a step of the preset's protocol,
    /// `[[protocol]]`; only the keys `check --explain` marks `during a run`).
    #[arg(long = "at", value_name = "DAY:KEY=VALUE")]
    pub at: Vec<String>,
}

impl SetArgs {
    /// The `--set`s, then the `--at`s, parsed.
    pub fn parse(&self) -> Result<Vec<crate::model::overrides::Set>, CliError> {
        Ok(crate::model::overrides::parse_sets_and_ats(
            &self.set, &self.at,
        )?)
    }

    /// Every `--set` and `--at` as typed (`key=value`, `DAY:key=value`): what a summary or
    /// a study records.
    pub(crate) fn texts(&self) -> Vec<String> {
        self.set.iter().chain(&self.at).cloned().collect()
    }

    /// The `--set`s and `--at`s as command-line words, quoted for a shell.
    pub fn shell_words(&self) -> String {
        let quote = sweep::shell_quote;
        let sets = self.set.iter().map(|s| format!(" --set {}", quote(s)));
        let ats = self.at.iter().map(|s| format!(" --at {}", quote(s)));
        sets.chain(ats).collect()
    }

    /// Refuses `--set` and `--at` with the lesson `lesson`, whose scenes set their values.
    pub(crate) fn refuse_with_lesson(&self, lesson: &str) -> Result<(), CliError> {
        if self.texts().is_empty() {
            Ok(())
        } else {
            Err(CliError::input(format!(
                "--set or --at with --lesson: the lesson {lesson} sets each scene's values itself"
            )))
        }
    }

    /// Refuses `--at` for a command whose result is not a run in time (`what`).
    pub(crate) fn refuse_at(&self, what: &str) -> Result<(), CliError> {
        match self.at.first() {
            Some(a) => Err(CliError::input(format!(
                "--at {a}: {what} does not take a protocol (parameters that change during a run)"
            ))),
            None => Ok(()),
        }
    }
}

/// `--jobs N`, shared by the commands that run many simulations.
#[derive(Debug, Default, Clone, Copy, Args)]
pub struct JobsArg {
    /// Worker threads [default: available cores].
    #[arg(long = "jobs")]
    pub jobs: Option<usize>,
}

/// `--field-every-hours H`, shared by the commands that write fields.csv.
#[derive(Debug, Clone, Copy, Args)]
pub struct FieldEveryArg {
    /// Hours between full-field rows of fields.csv.
    #[arg(
        long = "field-every-hours",
        default_value_t = 6.0,
        value_name = "H",
        allow_negative_numbers = true
    )]
    pub field_every_hours: f64,
}

#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix check default                     # the resolved parameters of the default preset, as TOML
  poromix check default --explain           # every key: units, meaning, default, allowed range
  poromix check --lesson isotropy-front     # run each scene, judge its statements (exit 1: one is false)")]
/// Arguments of `check`.
pub struct CheckArgs {
    /// Preset name or TOML file (not with `--lesson`).
    #[arg(required_unless_present = "lesson")]
    pub target: Option<String>,
    /// Check a lesson (a builtin lesson's name or a lesson file): run every scene to its day
    /// and judge each of its statements (`[[scene.expect]]`); exit 1 when one is false.
    #[arg(long, value_name = "NAME|FILE", conflicts_with_all = ["target", "explain"])]
    pub lesson: Option<String>,
    /// Print every key of the schema: units, meaning, default, allowed range.
    #[arg(long)]
    pub explain: bool,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: SetArgs,
}

#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix run static-ic1-kg2-csat           # files in out/static-ic1-kg2-csat
  poromix run perfused-ic1-kg1-csat --out out/perfused --field-every-hours 12
  poromix run default --set time.dt_hours=0.5 --set mechanics.growth_law=none")]
/// Arguments of `run`.
pub struct RunArgs {
    /// Preset name or TOML file.
    pub target: String,
    /// Output directory [default: out/NAME, the preset's name made safe].
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: SetArgs,
    /// `--field-every-hours`.
    #[command(flatten)]
    pub fields: FieldEveryArg,
}

#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix reproduce                         # out/reproduce/REPORT.md, figures/, runs/
  poromix reproduce --set mechanics.kinematics=small --out out/reproduce-small
  poromix reproduce --strict --jobs 2       # exit 1 when a claim fails")]
// The paper's scenarios as published: no protocol (refused with a reason when given).
#[command(mut_arg("at", |a| a.hide(true)))]
/// Arguments of `reproduce`.
pub struct ReproduceArgs {
    /// Output directory for REPORT.md and figures/.
    #[arg(long, default_value = "out/reproduce")]
    pub out: std::path::PathBuf,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: SetArgs,
    /// `--jobs`.
    #[command(flatten)]
    pub jobs: JobsArg,
    /// Exit 1 when any claim fails.
    #[arg(long)]
    pub strict: bool,
}

#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix sweep default --vary cells.k_g=1e-7,1e-6,1e-5 --out out/kg
  poromix sweep default --vary cells.k_g=1e-7,1e-5 --vary culture.c_ext=6.4e-6,1.6e-6 --out out/kg-c
  poromix sweep default --vary time.dt_hours=1,0.5 --out out/dt --emit-jobs | parallel && poromix collect out/dt")]
/// Arguments of `sweep`.
pub struct SweepArgs {
    /// Preset name or TOML file.
    pub target: String,
    /// A key and its values, e.g. `cells.k_g=1e-7,1e-6,1e-5`, or N values from LO to HI,
    /// `KEY=LO:HI:N`, evenly in their logarithm with `:log`, e.g. `cells.k_g=1e-7:1e-5:5:log`
    /// (repeatable: Cartesian product).
    #[arg(
        long = "vary",
        value_name = "KEY=V1,V2,...|KEY=LO:HI:N[:log]",
        required = true
    )]
    pub vary: Vec<String>,
    /// Output directory: one folder per combination plus index.csv.
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: SetArgs,
    /// Print one `poromix run ...` command per combination instead of running.
    #[arg(long)]
    pub emit_jobs: bool,
    /// `--outcome-days`.
    #[command(flatten)]
    pub outcome_days: sweep::OutcomeDaysArg,
    /// `--jobs`.
    #[command(flatten)]
    pub jobs: JobsArg,
    /// `--field-every-hours`.
    #[command(flatten)]
    pub fields: FieldEveryArg,
}

#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix converge static-ic1-kg1-csat      # N, 2N, 4N and Δt, Δt/2, Δt/4 over 5 days
  poromix converge perfused-ic2-kg1-csat --days 30 --set domain.elements=200")]
/// Arguments of `converge`.
pub struct ConvergeArgs {
    /// Preset name or TOML file.
    pub target: String,
    /// Simulated days of each run.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub days: f64,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: SetArgs,
}

/// A failed command: what to print ([`std::fmt::Display`]) and which exit code
/// ([`CliError::exit_code`]).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: a flag, a value, a key (exit 2).
    #[error("{0}")]
    Input(String),
    /// A preset that cannot be read (exit 2).
    #[error(transparent)]
    Preset(#[from] presets::PresetError),
    /// A simulation that cannot start: out-of-range parameters (exit 2) or a linear
    /// solver that cannot be set up (exit 1).
    #[error(transparent)]
    Setup(#[from] crate::sim::SetupError),
    /// An output folder or file that cannot be written (exit 3).
    #[error("cannot write to {}: {source}", path.display())]
    Io {
        /// The folder or file.
        path: std::path::PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The explorer failed while it ran (exit 1).
    #[cfg(feature = "tui")]
    #[error("{0}")]
    Explorer(String),
}

/// A study's errors keep their meaning: a bad option is bad input, an output is an output.
impl From<crate::model::overrides::SetError> for CliError {
    fn from(e: crate::model::overrides::SetError) -> Self {
        Self::Input(e.to_string())
    }
}

impl From<crate::study::runner::StudyError> for CliError {
    fn from(e: crate::study::runner::StudyError) -> Self {
        use crate::study::runner::StudyError;
        match e {
            StudyError::Option(m) => Self::Input(m),
            StudyError::Setup(e) => Self::Setup(e),
            StudyError::Io { path, source } => Self::Io { path, source },
        }
    }
}

impl CliError {
    /// Bad input: exit 2.
    pub fn input(message: impl Into<String>) -> Self {
        Self::Input(message.into())
    }

    /// An output folder or file that cannot be written: exit 3.
    pub fn io(path: &std::path::Path, e: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source: e,
        }
    }

    /// The process exit code: 2 bad input, 1 the solver, 3 an output.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Input(_) | Self::Preset(_) => EXIT_INPUT,
            Self::Setup(crate::sim::SetupError::Invalid(_)) => EXIT_INPUT,
            Self::Setup(crate::sim::SetupError::LinearSolver { .. }) => EXIT_SOLVER,
            #[cfg(feature = "tui")]
            Self::Explorer(_) => EXIT_SOLVER,
            Self::Io { .. } => EXIT_IO,
        }
    }
}

/// Takes the lock of a folder a command writes file by file ([`Lock::folder`](crate::artifacts::lock::Lock::folder)).
pub(crate) fn lock_folder(dir: &std::path::Path) -> Result<crate::artifacts::lock::Lock, CliError> {
    crate::artifacts::lock::Lock::folder(dir).map_err(|e| CliError::io(dir, e))
}

/// [`crate::artifacts::save_or_check`], its refusals bad input (exit 2).
pub fn save_or_check<T: serde::Serialize + PartialEq>(
    path: &std::path::Path,
    value: &T,
    what: &str,
    load: impl Fn(&std::path::Path) -> Result<T, CliError>,
    orphans: &[std::path::PathBuf],
) -> Result<(), CliError> {
    use crate::artifacts::SaveError;
    crate::artifacts::save_or_check(path, value, what, load, orphans).map_err(|e| match e {
        SaveError::Load(e) => e,
        SaveError::Differs { .. } | SaveError::Orphan { .. } => CliError::input(e.to_string()),
        SaveError::Io { path, source } => CliError::io(&path, source),
    })
}

/// Loads a builtin preset or a file, as a bad-input error on failure.
pub(crate) fn load_target(target: &str) -> Result<Preset, CliError> {
    Ok(presets::load(target)?)
}

/// Prints `e` as one line on stderr and returns its exit code.
pub fn fail(e: &CliError) -> ExitCode {
    let one_line = escape(&e.to_string().replace('\n', " "));
    let _ = writeln!(std::io::stderr(), "poromix: error: {one_line}");
    ExitCode::from(e.exit_code())
}

/// Runs every command except `explore` (which handles its signals itself), removing the
/// command's temporaries on SIGINT, SIGTERM or SIGHUP.
pub fn dispatch(command: Command) -> ExitCode {
    #[cfg(feature = "tui")]
    if let Command::Explore(a) = &command {
        return explore::explore(a);
    }
    clean_up_on_signals();
    let result = match command {
        Command::List => list::run(),
        Command::Check(a) => check::run(&a),
        Command::Run(a) => run::run(&a),
        Command::Reproduce(a) => reproduce::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Converge(a) => converge::run(&a),
        #[cfg(feature = "tui")]
        Command::Snapshot(a) => snapshot::run(&a),
        Command::Figure(a) => figure::run(&a),
        Command::Fit(a) => fit::run(&a),
        Command::Steady(a) => steady::run(&a),
        Command::Sensitivity(a) => sensitivity::run(&a),
        Command::Collect(a) => collect::run(&a),
        Command::Completions(a) => completions(&a),
        #[cfg(feature = "tui")]
        Command::Explore(_) => unreachable!("explore returned above"),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => fail(&e),
    }
}

/// On SIGINT, SIGTERM or SIGHUP, removes every temporary of the running command
/// ([`crate::artifacts::atomic::remove_temporaries`]: a run's staged set, a half-written
/// file) and then dies of the signal as it would have. Without a handler thread (none can be
/// started) the signals keep their default action.
fn clean_up_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    let _ = std::thread::Builder::new()
        .name("poromix-cleanup".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                crate::artifacts::atomic::remove_temporaries();
                let _ = signal_hook::low_level::emulate_default_handler(sig);
            }
        });
}

/// No command in a build without the explorer (feature `tui` off): the commands it has, on
/// stderr, and exit 2, as for any other missing argument.
#[cfg(not(feature = "tui"))]
pub fn no_command() -> ExitCode {
    use clap::CommandFactory as _;
    let help = Cli::command().render_help();
    let _ = writeln!(
        std::io::stderr(),
        "poromix: this build has no explorer (built without the `tui` feature); give a command\n\n{help}"
    );
    ExitCode::from(EXIT_INPUT)
}

/// The most worker threads `--jobs` may ask for.
pub(crate) const MAX_JOBS: usize = 256;

/// Worker threads: `jobs` or the available cores, in 1..=[`MAX_JOBS`].
pub(crate) fn workers(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()))
        .clamp(1, MAX_JOBS)
}

/// `text` with every control character escaped (`\n`, `\u{1b}`, …), safe to print to
/// a terminal on one line: a preset name or value can neither retitle nor clear it.
pub(crate) fn escape(text: &str) -> String {
    escape_except(text, &[])
}

/// [`escape`], keeping newlines and tabs (for multi-line output such as `check`'s TOML).
pub(crate) fn escape_lines(text: &str) -> String {
    escape_except(text, &['\n', '\t'])
}

fn escape_except(text: &str, keep: &[char]) -> String {
    if !text.chars().any(|c| c.is_control() && !keep.contains(&c)) {
        return text.to_string();
    }
    text.chars()
        .map(|c| {
            if c.is_control() && !keep.contains(&c) {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn workers_are_capped_and_names_escaped() {
        assert_eq!(workers(Some(100_000)), MAX_JOBS);
        assert_eq!(workers(Some(0)), 1);
        assert_eq!(
            escape("a\u{1b}]2;x\u{7}\n\0b"),
            "a\\u{1b}]2;x\\u{7}\\n\\u{0}b"
        );
        assert_eq!(escape("static-ic1 φ"), "static-ic1 φ");
        assert_eq!(escape_lines("a\n\tb\u{1b}[2J"), "a\n\tb\\u{1b}[2J");
    }

    #[test]
    fn cli_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }

    #[test]
    fn every_error_has_its_exit_code() {
        use crate::model::params::LinearSolver;
        use crate::model::schema::ParamError;
        use crate::sim::{Cause, SetupError};
        let invalid = ParamError {
            keys: vec!["time.dt_hours".into()],
            value: "0".into(),
            allowed: "> 0".into(),
            why: None,
            step: None,
        };
        let cases = [
            (CliError::input("bad flag"), EXIT_INPUT),
            (
                presets::load("no-such-preset").unwrap_err().into(),
                EXIT_INPUT,
            ),
            (SetupError::Invalid(invalid).into(), EXIT_INPUT),
            (
                SetupError::LinearSolver {
                    solver: LinearSolver::SparseLu,
                    cause: Cause::Singular {
                        detail: "zero pivot".into(),
                    },
                }
                .into(),
                EXIT_SOLVER,
            ),
            (
                CliError::io(
                    std::path::Path::new("out/x"),
                    std::io::Error::other("disk full"),
                ),
                EXIT_IO,
            ),
            #[cfg(feature = "tui")]
            (CliError::Explorer("terminal gone".into()), EXIT_SOLVER),
        ];
        for (e, code) in cases {
            assert_eq!(e.exit_code(), code, "{e}");
        }
        let e = CliError::io(
            std::path::Path::new("out/x"),
            std::io::Error::other("disk full"),
        );
        assert_eq!(e.to_string(), "cannot write to out/x: disk full");
    }
}
