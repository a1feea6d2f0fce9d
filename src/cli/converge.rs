//! `poromix converge PRESET [--days D] [--set k=v]...`: runs at N, 2N, 4N elements and at
//! Δt, Δt/2, Δt/4 and prints the observed orders of φ_n and c at the probe and as fields
//! ([`crate::study::converge`]), and of the O₂ end fluxes J(0) and J(L) (MODEL.md §6.8);
//! `--set time.scheme=bdf2` measures BDF2 (MODEL.md §11), `--set oxygen.scheme=complete-flux`
//! the complete flux (§6.8). A sequence with a run that stopped gets no order.

use super::{CliError, ConvergeArgs, EXIT_OK, EXIT_SOLVER, load_target, workers};
use crate::model::overrides;
use crate::model::params::OxygenScheme;
use crate::study::converge::{self, Comparison, ConvergeReport, Norm};

/// The largest O₂ cell Péclet number of each run of a sequence and, where it is above 1
/// under `oxygen.scheme = "sg"`, what that does to the order of c: MODEL.md §6.2's
/// exponentially fitted flux tends to the
/// upwind one there, so c (and what it drives) converges at first order in h until
/// refinement brings Pe_h below ~1 (a property of the scheme, shown in `numerics::sg`'s
/// tests), not a failure of the run.
fn peclet_line(pe: [f64; 3], scheme: OxygenScheme) -> String {
    let [a, b, c] = pe.map(|p| format!("{p:.3e}"));
    let mut line = format!("  O₂ cell Péclet number |v| h/D, largest over the run: {a}, {b}, {c}");
    // The complete flux (MODEL.md §6.8) is second order at every Péclet number.
    if scheme == OxygenScheme::Sg && pe.iter().any(|&p| p > 1.0) {
        line.push_str(
            "\n    (above 1 the exponentially fitted flux tends to upwinding: c is first order in h there until Pe_h < 1)",
        );
    }
    line
}

/// The line of one comparison.
fn comparison_line(c: &Comparison) -> String {
    let (label, kind) = (c.variable.label(), c.norm.name());
    let Some([e1, e2]) = c.differences else {
        return match c.norm {
            Norm::Probe => format!("  {label:<4} probe (series too short to compare)"),
            Norm::Field => {
                format!("  {label:<4} field (too few common output times to compare)")
            }
            Norm::Flux => format!("  {label:<4} flux  (series too short to compare)"),
        };
    };
    let order = match c.order() {
        Some(o) => format!("observed order {o:.2}"),
        None => "no order (a difference is exactly 0)".to_string(),
    };
    format!("  {label:<4} {kind:<5} ‖s1 − s2‖ = {e1:.3e}   ‖s2 − s4‖ = {e2:.3e}   {order}")
}

/// Prints `r` (a study of `days` days with the O₂ flux `scheme`).
fn print(r: &ConvergeReport, days: f64, scheme: OxygenScheme) {
    for seq in &r.sequences {
        crate::cli::say!("{}", seq.label);
        if !seq.stopped.is_empty() {
            for s in &seq.stopped {
                crate::cli::say!(
                    "  run N = {}, Δt = {} h stopped: {}",
                    s.elements,
                    s.dt_hours,
                    s.error
                );
            }
            crate::cli::say!("  no order: a run of this sequence did not reach day {days}");
            continue;
        }
        for c in &seq.comparisons {
            crate::cli::say!("{}", comparison_line(c));
        }
        if let Some(pe) = seq.peclet {
            crate::cli::say!("{}", peclet_line(pe, scheme));
        }
    }
    crate::cli::say!("({} runs, {:.2} s of compute)", r.runs, r.wall_s);
}

/// Runs the five refinements and prints the orders. A sequence with a run that stopped
/// prints which run stopped, when and why, and no order; the exit code is then 1.
pub fn run(args: &ConvergeArgs) -> Result<u8, CliError> {
    if !(args.days.is_finite() && args.days > 0.0) {
        return Err(CliError::input(format!(
            "--days {}: out of range (allowed: > 0)",
            args.days
        )));
    }
    let preset = load_target(&args.target)?;
    let sets = args.overrides.parse()?;
    let mut base = overrides::apply(&preset.params, &sets)?;
    if let Some(k) = base
        .protocol
        .iter()
        .position(|s| s.set.contains_key("time.dt_hours"))
    {
        return Err(CliError::input(format!(
            "protocol step {} sets time.dt_hours: converge refines Δt itself (leave Δt out of the protocol)",
            k + 1
        )));
    }
    base.time.end_days = args.days;
    base.validate()
        .map_err(|e| CliError::input(format!("--days: {e}")))?;
    let report = converge::converge(&preset.name, &base, workers(None))?;
    let kinematics = match base.mechanics.kinematics {
        crate::model::params::Kinematics::Small => "small strain, probe node at x = L/2",
        crate::model::params::Kinematics::Finite => "finite strain, probe at X = L/2",
    };
    let timing = match base.solver.switch_timing {
        crate::model::params::SwitchTiming::Lagged => "lagged switches",
        crate::model::params::SwitchTiming::Implicit => "implicit switches",
    };
    // Backward Euler, the default, is not named (the printout keeps its text).
    let timing = match base.time.scheme {
        crate::model::params::TimeScheme::Euler => timing.to_string(),
        crate::model::params::TimeScheme::Bdf2 => format!("{timing}, BDF2 in time"),
    };
    // Scharfetter–Gummel, the default, is not named either.
    let timing = match base.oxygen.scheme {
        OxygenScheme::Sg => timing,
        OxygenScheme::CompleteFlux => format!("{timing}, complete-flux O₂"),
    };
    let (n, dt) = (report.elements, report.dt_hours);
    crate::cli::say!(
        "converge {} over {} days ({kinematics}, {timing}; probe: max over the Δt = {dt} h grid; field: max over the N = {n} nodes every {} h)",
        super::escape(&preset.name),
        args.days,
        report.frame_hours
    );
    if n % 2 == 1 {
        crate::cli::say!("  note: N = {n} is odd, so the probe node moves between refinements");
    }
    print(&report, args.days, base.oxygen.scheme);
    Ok(if report.stopped() {
        EXIT_SOLVER
    } else {
        EXIT_OK
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::converge::Variable;

    #[test]
    fn lines_say_the_order_or_why_there_is_none() {
        let c = |differences| Comparison {
            variable: Variable::Oxygen,
            norm: Norm::Field,
            differences,
        };
        assert!(comparison_line(&c(Some([0.0, 1.0]))).contains("no order"));
        assert!(comparison_line(&c(Some([4.0, 1.0]))).ends_with("observed order 2.00"));
        assert!(comparison_line(&c(None)).contains("too few common output times"));
    }
}
