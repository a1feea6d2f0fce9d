//! `poromix steady PRESET|FILE [--set k=v]... [--continue KEY=LO:HI[:log]] [--out DIR]`:
//! the homogeneous steady states of the well-mixed ODEs in each switch regime, their
//! eigenvalues, stability and self-consistency ([`crate::analysis`]); with
//! `--continue`, their branches over one parameter, `branches.csv` and `bifurcation.svg`.
//!
//! DIR is one set ([`Staged`], its lock beside it): its files are swapped in together, and a
//! `branches.csv` or `bifurcation.svg` of an earlier `--continue` goes with the old set.

use super::{CliError, EXIT_OK, load_target};
use crate::analysis as steady;
use crate::analysis::continuation::{self, Continuation, Event, Scale, Tracing};
use crate::artifacts::atomic::Staged;
use crate::artifacts::lock::Lock;
use crate::artifacts::names::{
    BIFURCATION_SVG, BRANCHES_CSV, DATAPACKAGE_JSON, STATES_CSV, safe_name,
};
use crate::model::overrides;
use crate::model::schema::{self, Range};
use crate::plot::format::short;
use crate::report::steady as report;
use clap::Args;
use std::io::Write as _;
use std::path::PathBuf;

/// Arguments of `steady`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  poromix steady static-ic1-kg2-csat        # every regime's states, out/steady/static-ic1-kg2-csat/states.csv
  poromix steady default --continue cells.k_g=1e-8:1e-4:log --out out/steady-kg
  poromix steady default --continue culture.c_ext=1e-6:6.4e-6 --set cells.k_g=1e-6")]
// States of fixed parameters: no protocol (refused with a reason when given).
#[command(mut_arg("at", |a| a.hide(true)))]
pub struct SteadyArgs {
    /// Preset name or TOML file.
    pub target: String,
    /// The `--set`s.
    #[command(flatten)]
    pub overrides: super::SetArgs,
    /// Trace the branches over one parameter, e.g. `cells.k_g=1e-8:1e-4:log`, or `LO:HI[:log]`
    /// for k_g (`:lin`, the default, for a linear range); writes branches.csv and
    /// bifurcation.svg.
    #[arg(long = "continue", value_name = "KEY=LO:HI[:log]")]
    pub continuation: Option<String>,
    /// Output directory [default: out/steady/NAME, the preset's name made safe].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn bad(raw: &str, why: impl std::fmt::Display) -> CliError {
    CliError::input(format!("--continue `{}`: {why}", super::escape(raw.trim())))
}

/// The key `--continue LO:HI[:log]` traces when it names none.
pub(crate) const DEFAULT_KEY: &str = "cells.k_g";

/// Parses `KEY=LO:HI[:log|:lin]`, or `LO:HI[:log|:lin]` for [`DEFAULT_KEY`]
/// ([`schema::parse_key_range`]); a whole-number key cannot be continued, nor a range
/// the model cannot follow ([`Continuation::check`]).
pub(crate) fn parse_continue(raw: &str, params: &crate::Params) -> Result<Continuation, CliError> {
    let r = schema::parse_key_range(raw, params, Some(DEFAULT_KEY)).map_err(|why| bad(raw, why))?;
    let key = r.key.name();
    if matches!(r.key.doc().range, Range::Counts(..) | Range::AtLeast(_)) {
        return Err(bad(
            raw,
            format!("`{key}` is a whole number and cannot be continued"),
        ));
    }
    let spec = Continuation {
        key: key.to_string(),
        lo: r.lo,
        hi: r.hi,
        scale: if r.log { Scale::Log } else { Scale::Linear },
    };
    spec.check(params).map_err(|why| bad(raw, why))?;
    Ok(spec)
}

fn write(set: &Staged, name: &str, text: &str) -> Result<PathBuf, CliError> {
    let path = set.target().join(name);
    set.write(name, text.as_bytes())
        .map_err(|e| CliError::io(&path, e))?;
    Ok(path)
}

/// Prints the steady states of every regime and the self-consistent set, writes
/// DIR/states.csv, and with `--continue` traces the branches and writes DIR/branches.csv and
/// DIR/bifurcation.svg.
pub fn run(args: &SteadyArgs) -> Result<u8, CliError> {
    let preset = load_target(&args.target)?;
    args.overrides
        .refuse_at("steady (states of fixed parameters)")?;
    let sets = args.overrides.parse()?;
    let params = overrides::apply(&preset.params, &sets)?;
    if !params.protocol.is_empty() {
        return Err(CliError::input(format!(
            "{}: the preset has a [[protocol]]; steady finds the states of fixed parameters (remove the protocol, or `--set` its values)",
            preset.name
        )));
    }
    let spec = args
        .continuation
        .as_deref()
        .map(|raw| parse_continue(raw, &params))
        .transpose()?;
    let dir = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("out")
            .join("steady")
            .join(safe_name(&preset.name))
    });
    let dir = crate::artifacts::follow_out(&dir);
    let io = |e: std::io::Error| CliError::io(&dir, e);
    let lock = Lock::beside(&dir).map_err(io)?;
    let set = Staged::create(&dir, &lock).map_err(io)?.owning(&[
        STATES_CSV,
        BRANCHES_CSV,
        BIFURCATION_SVG,
        DATAPACKAGE_JSON,
    ]);
    let name = super::escape(&preset.name);
    let analysis = steady::analyse(&params);
    crate::cli::say_raw!("{}", report::table(&name, &analysis));
    let mut written = vec![write(&set, STATES_CSV, &report::states_csv(&analysis))?];
    // The tables' units and meanings, in the same set.
    let package = crate::artifacts::schema::steady_package(spec.as_ref().map(|s| s.key.as_str()))
        .map_err(io)?;
    set.write(DATAPACKAGE_JSON, &package).map_err(io)?;
    if let Some(spec) = spec {
        let lo_sys = spec.system(&params, 0.0);
        let hi_sys = spec.system(&params, 1.0);
        crate::cli::say!();
        crate::cli::say!(
            "continuation in {} from {} to {} ({}), pseudo-arclength, every regime",
            spec.key,
            short(spec.lo),
            short(spec.hi),
            match spec.scale {
                Scale::Log => "log",
                Scale::Linear => "linear",
            }
        );
        if lo_sys == hi_sys {
            crate::cli::say!(
                "  note: {} does not enter the well-mixed ODEs: every branch is flat",
                spec.key
            );
        }
        let branches = continuation::continue_branches(&params, &spec, &Tracing::default());
        crate::cli::say_raw!("{}", report::events_text(&spec, &branches));
        for b in &branches {
            for (p, _) in b.events().filter(|(_, e)| *e == Event::Stuck) {
                let _ = writeln!(
                    std::io::stderr(),
                    "poromix: warning: branch {} ({}) could not be continued past {} = {} (a degenerate state, or the step budget ran out)",
                    b.id,
                    b.regime.label(),
                    spec.key,
                    short(p.value)
                );
            }
        }
        let own = schema::doc(&spec.key).and_then(|d| d.get(&params));
        written.push(write(
            &set,
            BRANCHES_CSV,
            &report::branches_csv(&spec, &branches),
        )?);
        written.push(write(
            &set,
            BIFURCATION_SVG,
            &report::bifurcation_svg(&name, &spec, &branches, own),
        )?);
    }
    set.commit().map_err(io)?;
    for p in written {
        crate::cli::say!("wrote {}", p.display());
    }
    Ok(EXIT_OK)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    #[test]
    fn continue_parses_and_names_the_flag_when_wrong() {
        let p = Params::default();
        let c = parse_continue("cells.k_g=1e-8:1e-4:log", &p).unwrap();
        assert_eq!((c.key.as_str(), c.lo, c.hi), ("cells.k_g", 1e-8, 1e-4));
        assert_eq!(c.scale, Scale::Log);
        assert_eq!(
            parse_continue("culture.c_ext=1e-6:6e-6", &p).unwrap().scale,
            Scale::Linear
        );
        let default = parse_continue("1e-8:1e-4:log", &p).unwrap();
        assert_eq!(
            (default.key.as_str(), default.scale),
            (DEFAULT_KEY, Scale::Log)
        );
        for (bad, needle) in [
            ("cells.k_g", "expected KEY=LO:HI"),
            ("cells.kg=1:2", "did you mean `cells.k_g`"),
            ("cells.k_g=1e-4:1e-8", "LO must be below HI"),
            ("cells.k_g=0:1e-4:log", "LO > 0"),
            ("cells.k_g=1e-8:x", "HI `x` is not a finite number"),
            ("cells.k_g=1e-8:1e-4:exp", "unknown spacing"),
            ("cells.k_g=1e-8:1e-4:log:2", "expected KEY=LO:HI"),
            ("cells.k_g=-1:1e-4", "out of range"),
            ("domain.elements=10:20", "whole number"),
            ("mechanics.growth_law=1:2", "named option"),
        ] {
            let e = parse_continue(bad, &p).unwrap_err();
            let text = e.to_string();
            assert!(text.starts_with("--continue"), "{bad}: {text}");
            assert!(text.contains(needle), "{bad}: {text}");
            assert_eq!(e.exit_code(), super::super::EXIT_INPUT);
        }
    }

    #[test]
    fn a_range_the_model_cannot_follow_is_refused_with_what_is_usable() {
        // At k_g = 1e300 the trivial state's eigenvalues overflow (and HI/LO = 1e600 is
        // not a number either): before, this traced 400 rows of NaN.
        let p = Params::default();
        let e = parse_continue("cells.k_g=1e-300:1e300:log", &p).unwrap_err();
        let text = e.to_string();
        assert_eq!(e.exit_code(), super::super::EXIT_INPUT);
        assert!(text.starts_with("--continue"), "{text}");
        assert!(text.contains("at cells.k_g = 1e300"), "{text}");
        let usable: f64 = text
            .rsplit("usable up to about ")
            .next()
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("{text}"));
        assert!((1e150..1e300).contains(&usable), "{text}");
        // Both ends usable, but the log range's HI/LO overflows.
        let e = parse_continue("cells.k_g=1e-300:1e100:log", &p).unwrap_err();
        assert!(
            e.to_string().contains("HI/LO overflows for cells.k_g"),
            "{e}"
        );
        // What the message offers is accepted.
        assert!(parse_continue(&format!("cells.k_g=1e-8:{}:log", usable / 2.0), &p).is_ok());
    }
}
