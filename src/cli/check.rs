//! `poromix check FILE|PRESET [--explain]`: validate, estimate the cost against the limits of
//! [`crate::sim::cost`], and print the resolved parameters. `poromix check --lesson
//! NAME|FILE`: run every scene of a lesson and judge its statements, one line each.

use super::{CheckArgs, CliError, EXIT_OK, EXIT_SOLVER, load_target};
use crate::model::overrides;
use crate::model::schema;
use crate::sim::cost;

/// Validates `args.target` (with any `--set`) and prints the resolved TOML.
pub fn run(args: &CheckArgs) -> Result<u8, CliError> {
    if let Some(lesson) = &args.lesson {
        return lesson_statements(lesson, args);
    }
    let target = args
        .target
        .as_deref()
        .unwrap_or(crate::presets::DEFAULT_PRESET);
    let preset = load_target(target)?;
    let sets = args.overrides.parse()?;
    let params = overrides::apply(&preset.params, &sets)?;
    let estimate = cost::estimate(&params);
    estimate
        .check_run()
        .map_err(|over| CliError::input(format!("{target}: refused: {over} ({estimate})")))?;
    let body = toml::to_string(&params)
        .map_err(|e| CliError::input(format!("cannot print the parameters: {e}")))?;
    crate::cli::say!("# {target}: valid");
    crate::cli::say!("# cost: {estimate}");
    let mut meta = toml::Table::new();
    meta.insert("name".into(), preset.name.clone().into());
    meta.insert("description".into(), preset.description.clone().into());
    meta.insert(
        "figures".into(),
        toml::Value::Array(preset.figures.iter().map(|f| f.clone().into()).collect()),
    );
    let meta = toml::to_string(&meta)
        .map_err(|e| CliError::input(format!("cannot print the parameters: {e}")))?;
    crate::cli::say!("{meta}");
    if !params.protocol.is_empty() {
        crate::cli::say!(
            "# protocol: {} steps, each from the first step boundary at or after its day",
            params.protocol.len()
        );
        let at = crate::model::protocol::boundaries(&params);
        for (k, (step, (t, n))) in params.protocol.iter().zip(at).enumerate() {
            let sets: Vec<String> = step.set.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            crate::cli::say!(
                "#   step {}: day {} (applied at day {t:.4}, after step {n}): {}",
                k + 1,
                step.day,
                sets.join(", ")
            );
        }
        crate::cli::say!();
    }
    crate::cli::say_raw!("{body}");
    if args.explain {
        crate::cli::say!();
        for line in schema::explain().lines() {
            crate::cli::say!("# {line}");
        }
    }
    Ok(EXIT_OK)
}

/// `check --lesson`: every scene run to its day, each statement judged: one line with the
/// statement in words, its verdict and the measured numbers. Exit 1 when one is false (or
/// a scene's run stopped), 2 for a lesson that cannot be read.
fn lesson_statements(name: &str, args: &CheckArgs) -> Result<u8, CliError> {
    let lesson = crate::lesson::load(name)?;
    args.overrides.refuse_with_lesson(&lesson.name)?;
    let checks = crate::lesson::check(&lesson, super::workers(None))?;
    let (mut true_, mut false_) = (0, 0);
    crate::cli::say!(
        "# {}: {} ({} scenes)",
        lesson.name,
        lesson.title,
        lesson.scenes.len()
    );
    for (scene, check) in lesson.scenes.iter().zip(&checks) {
        let compare = scene
            .compare
            .as_ref()
            .map_or(String::new(), |c| format!(" against {}", c.name));
        let title = if scene.title.is_empty() {
            String::new()
        } else {
            format!(" · {}", scene.title)
        };
        crate::cli::say!(
            "scene {}{title} ({}{compare}, day {})",
            check.number,
            scene.preset.name,
            scene.day
        );
        if check.verdicts.is_empty() {
            crate::cli::say!("  -      no statements: nothing in this caption is checked");
        }
        for (statement, verdict) in &check.verdicts {
            let word = if verdict.holds {
                true_ += 1;
                "true "
            } else {
                false_ += 1;
                "FALSE"
            };
            crate::cli::say!("  {word}  {statement}: {}", verdict.detail);
        }
    }
    crate::cli::say!(
        "# {} statements: {true_} true, {false_} false",
        true_ + false_
    );
    Ok(if false_ > 0 { EXIT_SOLVER } else { EXIT_OK })
}
