//! `poromix converge PRESET [--days D] [--set k=v]...`: runs at N, 2N, 4N elements and at
//! Δt, Δt/2, Δt/4 and prints the observed orders log2(‖s_1 − s_2‖ / ‖s_2 − s_4‖) of φ_n and
//! c, at the probe (max norm over the coarse time grid) and as fields (max over the coarse
//! nodes at daily output times). A sequence with a run that stopped gets no order.

use super::{CliError, ConvergeArgs, EXIT_OK, EXIT_SOLVER, load_target, parallel_map, workers};
use crate::Params;
use crate::model::overrides;
use crate::study::runner::{self, RunOptions, RunOutcome, StudyError};
use crate::study::series::Series;

/// log2(e1/e2), the observed order of a refinement by 2.
pub fn order(e1: f64, e2: f64) -> f64 {
    (e1 / e2).log2()
}

/// Max difference of `b` and `c` at the first `n` coarse times (rows k·sb of `b`, k·sc of `c`).
pub fn diff_coarse(b: &[f64], c: &[f64], sb: usize, sc: usize, n: usize) -> f64 {
    (0..n)
        .filter_map(|k| Some((b.get(k * sb)? - c.get(k * sc)?).abs()))
        .fold(0.0, f64::max)
}

/// The largest O₂ cell Péclet number of each run of a sequence and, where it is above 1,
/// what that does to the order of c: MODEL.md §6.2's exponentially fitted flux tends to the
/// upwind one there, so c (and what it drives) converges at first order in h until
/// refinement brings Pe_h below ~1 (a property of the scheme, shown in `numerics::sg`'s
/// tests), not a failure of the run.
fn peclet_line(pe: [f64; 3]) -> String {
    let [a, b, c] = pe.map(|p| format!("{p:.3e}"));
    let mut line = format!("  O₂ cell Péclet number |v| h/D, largest over the run: {a}, {b}, {c}");
    if pe.iter().any(|&p| p > 1.0) {
        line.push_str(
            "\n    (above 1 the exponentially fitted flux tends to upwinding: c is first order in h there until Pe_h < 1)",
        );
    }
    line
}

/// Coarse times present in all three series.
fn common_rows(s: &[Vec<f64>], strides: [usize; 3]) -> usize {
    s.iter()
        .zip(strides)
        .map(|(v, st)| v.len().saturating_sub(1) / st.max(1) + usize::from(!v.is_empty()))
        .min()
        .unwrap_or(0)
}

/// One refinement sequence: three runs (indices into the five), the stride between
/// their probe rows at the common times and between their nodes at the common nodes.
struct Sequence {
    label: String,
    runs: [usize; 3],
    time_strides: [usize; 3],
    node_strides: [usize; 3],
    /// A refinement in h (the one the O₂ cell Péclet number speaks to).
    in_space: bool,
}

/// The probe line of `f` over three runs.
fn probe_line(
    label: &str,
    s: [&Series; 3],
    strides: [usize; 3],
    f: fn(&Series) -> Vec<f64>,
) -> String {
    let v: Vec<Vec<f64>> = s.iter().map(|r| f(r)).collect();
    let n = common_rows(&v, strides);
    if n < 2 {
        return format!("  {label:<4} probe (series too short to compare)");
    }
    let e1 = diff_coarse(&v[0], &v[1], strides[0], strides[1], n);
    let e2 = diff_coarse(&v[1], &v[2], strides[1], strides[2], n);
    orders_line(label, "probe", e1, e2)
}

/// Max over the common frames and the common nodes of |a − b| (nodes i·sa of `a` and
/// i·sb of `b`, i = 0..=`coarse`).
fn diff_fields(a: &[Vec<f64>], b: &[Vec<f64>], sa: usize, sb: usize, coarse: usize) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(fa, fb)| {
            (0..=coarse).filter_map(move |i| Some((fa.get(i * sa)? - fb.get(i * sb)?).abs()))
        })
        .fold(0.0, f64::max)
}

/// The field line of `f` over three runs: max over the nodes of the coarsest mesh at the
/// common frame times (MODEL.md's field error).
fn field_line(
    label: &str,
    s: [&Series; 3],
    nodes: [usize; 3],
    f: fn(&Series) -> &Vec<Vec<f64>>,
) -> String {
    let frames = s.iter().map(|r| f(r).len()).min().unwrap_or(0);
    if frames < 2 {
        return format!("  {label:<4} field (too few common output times to compare)");
    }
    let coarse = (s[0].nodes.max(1) - 1) / nodes[0];
    let (a, b, c) = (&f(s[0])[..frames], &f(s[1])[..frames], &f(s[2])[..frames]);
    let e1 = diff_fields(a, b, nodes[0], nodes[1], coarse);
    let e2 = diff_fields(b, c, nodes[1], nodes[2], coarse);
    orders_line(label, "field", e1, e2)
}

fn orders_line(label: &str, kind: &str, e1: f64, e2: f64) -> String {
    let order = if e1 > 0.0 && e2 > 0.0 {
        format!("observed order {:.2}", order(e1, e2))
    } else {
        "no order (a difference is exactly 0)".to_string()
    };
    format!("  {label:<4} {kind:<5} ‖s1 − s2‖ = {e1:.3e}   ‖s2 − s4‖ = {e2:.3e}   {order}")
}

fn phi_n(s: &Series) -> Vec<f64> {
    s.fraction(0)
}

fn oxygen(s: &Series) -> Vec<f64> {
    s.c.clone()
}

fn phi_n_frames(s: &Series) -> &Vec<Vec<f64>> {
    &s.frames.phi_n
}

fn oxygen_frames(s: &Series) -> &Vec<Vec<f64>> {
    &s.frames.c
}

/// Hours between the compared field profiles: daily, or the whole run when shorter.
fn frame_hours(days: f64) -> f64 {
    (24.0 * days).min(24.0)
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
    let sets = overrides::parse_sets(&args.set)?;
    let mut base = overrides::apply(&preset.params, &sets)?;
    base.time.end_days = args.days;
    base.validate()
        .map_err(|e| CliError::input(format!("--days: {e}")))?;
    let n = base.domain.elements;
    let dt = base.time.dt_hours;
    let variant = |elements: usize, dt_hours: f64| -> Result<Params, CliError> {
        let mut p = base.clone();
        p.domain.elements = elements;
        p.time.dt_hours = dt_hours;
        p.validate()
            .map_err(|e| CliError::input(format!("refinement: {e}")))?;
        Ok(p)
    };
    let jobs = vec![
        variant(n, dt)?,
        variant(2 * n, dt)?,
        variant(4 * n, dt)?,
        variant(n, dt / 2.0)?,
        variant(n, dt / 4.0)?,
    ];
    let opts = RunOptions {
        field_every_hours: frame_hours(args.days),
        files: None,
        history: true,
    };
    let out: Vec<Result<RunOutcome, StudyError>> = parallel_map(&jobs, workers(None), |p| {
        runner::execute(&preset.name, p.clone(), &opts)
    });
    let mut runs = Vec::new();
    for r in out {
        runs.push(r?);
    }
    let kinematics = match base.mechanics.kinematics {
        crate::model::params::Kinematics::Small => "small strain, probe node at x = L/2",
        crate::model::params::Kinematics::Finite => "finite strain, probe at X = L/2",
    };
    let timing = match base.solver.switch_timing {
        crate::model::params::SwitchTiming::Lagged => "lagged switches",
        crate::model::params::SwitchTiming::Implicit => "implicit switches",
    };
    crate::cli::say!(
        "converge {} over {} days ({kinematics}, {timing}; probe: max over the Δt = {dt} h grid; field: max over the N = {n} nodes every {} h)",
        super::escape(&preset.name),
        args.days,
        frame_hours(args.days)
    );
    if n % 2 == 1 {
        crate::cli::say!("  note: N = {n} is odd, so the probe node moves between refinements");
    }
    let sequences = [
        Sequence {
            label: format!("space: N = {n}, {}, {} (Δt = {dt} h)", 2 * n, 4 * n),
            runs: [0, 1, 2],
            time_strides: [1, 1, 1],
            node_strides: [1, 2, 4],
            in_space: true,
        },
        Sequence {
            label: format!("time: Δt = {dt}, {}, {} h (N = {n})", dt / 2.0, dt / 4.0),
            runs: [0, 3, 4],
            time_strides: [1, 2, 4],
            node_strides: [1, 1, 1],
            in_space: false,
        },
    ];
    let mut stopped = false;
    for seq in &sequences {
        crate::cli::say!("{}", seq.label);
        let failed: Vec<&RunOutcome> = seq
            .runs
            .iter()
            .map(|&i| &runs[i])
            .filter(|r| r.error.is_some())
            .collect();
        if !failed.is_empty() {
            stopped = true;
            for r in failed {
                let e = r
                    .error
                    .as_ref()
                    .map(ToString::to_string)
                    .unwrap_or_default();
                crate::cli::say!(
                    "  run N = {}, Δt = {} h stopped: {e}",
                    r.params.domain.elements,
                    r.params.time.dt_hours
                );
            }
            crate::cli::say!(
                "  no order: a run of this sequence did not reach day {}",
                args.days
            );
            continue;
        }
        let s = seq.runs.map(|i| &runs[i].series);
        crate::cli::say!("{}", probe_line("φ_n", s, seq.time_strides, phi_n));
        crate::cli::say!("{}", probe_line("c", s, seq.time_strides, oxygen));
        crate::cli::say!("{}", field_line("φ_n", s, seq.node_strides, phi_n_frames));
        crate::cli::say!("{}", field_line("c", s, seq.node_strides, oxygen_frames));
        if seq.in_space {
            let pe = seq.runs.map(|i| runs[i].max_oxygen_peclet);
            crate::cli::say!("{}", peclet_line(pe));
        }
    }
    let wall: f64 = runs.iter().map(|r| r.wall_s).sum();
    crate::cli::say!("({} runs, {wall:.2} s of compute)", runs.len());
    Ok(if stopped { EXIT_SOLVER } else { EXIT_OK })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_of_synthetic_refinements() {
        // s_h = exact + C h^2 at every time: order 2 in both comparisons.
        let exact: Vec<f64> = (0..=10).map(|k| k as f64).collect();
        let with = |h: f64, stride: usize| -> Vec<f64> {
            (0..=10 * stride)
                .map(|k| k as f64 / stride as f64 + h * h)
                .collect()
        };
        let (a, b, c) = (with(1.0, 1), with(0.5, 2), with(0.25, 4));
        let n = common_rows(&[a.clone(), b.clone(), c.clone()], [1, 2, 4]);
        assert_eq!(n, exact.len());
        let e1 = diff_coarse(&a, &b, 1, 2, n);
        let e2 = diff_coarse(&b, &c, 2, 4, n);
        assert!((order(e1, e2) - 2.0).abs() < 1e-12);
        assert_eq!(common_rows(&[a, vec![0.0], c], [1, 2, 4]), 1);
    }

    #[test]
    fn field_differences_compare_the_coarse_nodes() {
        // Profiles x² + C h² on N = 2, 4, 8: node i of the coarse mesh is node 2i, 4i.
        let prof = |n: usize, c: f64| -> Vec<Vec<f64>> {
            (0..3)
                .map(|k| {
                    (0..=n)
                        .map(|i| (i as f64 / n as f64).powi(2) + k as f64 + c / (n * n) as f64)
                        .collect()
                })
                .collect()
        };
        let (a, b, c) = (prof(2, 1.0), prof(4, 1.0), prof(8, 1.0));
        let e1 = diff_fields(&a, &b, 1, 2, 2);
        let e2 = diff_fields(&b, &c, 2, 4, 2);
        assert!((order(e1, e2) - 2.0).abs() < 1e-12, "{e1} {e2}");
        assert!(orders_line("c", "field", 0.0, 1.0).contains("no order"));
    }
}
