//! `poromix converge PRESET [--days D]`: runs at N, 2N, 4N elements and at Δt, Δt/2, Δt/4
//! and prints the observed orders log2(‖s_1 − s_2‖ / ‖s_2 − s_4‖) of the probe φ_n and c
//! series (max norm over the coarse time grid).

use super::runner::{self, RunOptions, RunOutcome};
use super::{
    CliError, ConvergeArgs, EXIT_OK, EXIT_SOLVER, load_target, overrides, parallel_map, workers,
};
use crate::Params;
use crate::series::Series;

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

/// Coarse times present in all three series.
fn common_rows(s: &[Vec<f64>], strides: [usize; 3]) -> usize {
    s.iter()
        .zip(strides)
        .map(|(v, st)| v.len().saturating_sub(1) / st.max(1) + usize::from(!v.is_empty()))
        .min()
        .unwrap_or(0)
}

fn line(
    label: &str,
    runs: [&Series; 3],
    strides: [usize; 3],
    f: fn(&Series) -> Vec<f64>,
) -> String {
    let s: Vec<Vec<f64>> = runs.iter().map(|r| f(r)).collect();
    let n = common_rows(&s, strides);
    if n < 2 {
        return format!("  {label:<4} (series too short to compare)");
    }
    let e1 = diff_coarse(&s[0], &s[1], strides[0], strides[1], n);
    let e2 = diff_coarse(&s[1], &s[2], strides[1], strides[2], n);
    format!(
        "  {label:<4} ‖s1 − s2‖ = {e1:.3e}   ‖s2 − s4‖ = {e2:.3e}   observed order {:.2}",
        order(e1, e2)
    )
}

fn phi_n(s: &Series) -> Vec<f64> {
    s.fraction(0)
}

fn oxygen(s: &Series) -> Vec<f64> {
    s.c.clone()
}

/// Runs the five refinements and prints the orders.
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
        field_every_hours: 24.0 * args.days,
        csv: false,
        progress: false,
    };
    let out: Vec<Result<RunOutcome, CliError>> = parallel_map(&jobs, workers(None), |p| {
        runner::execute(&preset.name, p.clone(), &opts)
    });
    let mut runs = Vec::new();
    for r in out {
        runs.push(r?);
    }
    crate::say!(
        "converge {} over {} days (probe node at x = L/2, max norm over the Δt = {dt} h grid)",
        preset.name,
        args.days
    );
    if n % 2 == 1 {
        crate::say!("  note: N = {n} is odd, so the probe node moves between refinements");
    }
    let mut stopped = false;
    for r in &runs {
        if let Some(e) = &r.error {
            stopped = true;
            crate::say!(
                "  run N = {}, Δt = {} h: {e}",
                r.params.domain.elements,
                r.params.time.dt_hours
            );
        }
    }
    let s: Vec<&Series> = runs.iter().map(|r| &r.series).collect();
    crate::say!("space: N = {n}, {}, {} (Δt = {dt} h)", 2 * n, 4 * n);
    crate::say!("{}", line("φ_n", [s[0], s[1], s[2]], [1, 1, 1], phi_n));
    crate::say!("{}", line("c", [s[0], s[1], s[2]], [1, 1, 1], oxygen));
    crate::say!("time: Δt = {dt}, {}, {} h (N = {n})", dt / 2.0, dt / 4.0);
    crate::say!("{}", line("φ_n", [s[0], s[3], s[4]], [1, 2, 4], phi_n));
    crate::say!("{}", line("c", [s[0], s[3], s[4]], [1, 2, 4], oxygen));
    let wall: f64 = runs.iter().map(|r| r.wall_s).sum();
    crate::say!("({} runs, {wall:.2} s of compute)", runs.len());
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
}
