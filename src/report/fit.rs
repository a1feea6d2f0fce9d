//! A fit's report: `fit.json` ([`FitReport`]), `FIT.md` ([`markdown`]) and the table the
//! command prints ([`table`]).

use crate::model::measurements::Measurement;
use crate::stats::fit::{Fit, Free, PROFILE_RISE, Profile};
use std::fmt::Write as _;

/// One measurement against the fitted model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ResidualRow {
    /// The data file's line.
    pub line: usize,
    /// Day.
    pub day: f64,
    /// Where (`probe`, `wall`, …, or X in cm).
    pub place: String,
    /// What (`phi_n+phi_v`).
    pub quantity: String,
    /// Measured.
    pub value: f64,
    /// Its standard deviation.
    pub sigma: f64,
    /// The fitted model there.
    pub model: f64,
    /// (model − value)/σ.
    pub residual: f64,
}

/// The rows of the residual table.
pub fn residual_rows(data: &[Measurement], model: &[f64], residuals: &[f64]) -> Vec<ResidualRow> {
    data.iter()
        .zip(model)
        .zip(residuals)
        .map(|((m, &v), &r)| ResidualRow {
            line: m.line,
            day: m.day,
            place: m.place.name(),
            quantity: m.quantity.name(),
            value: m.value,
            sigma: m.sigma,
            model: v,
            residual: r,
        })
        .collect()
}

/// `fit.json`: the whole fit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FitReport {
    /// The preset.
    pub preset: String,
    /// The data file as given.
    pub data: String,
    /// The `--set`s and `--at`s.
    pub overrides: Vec<String>,
    /// The free keys, their bounds and starts.
    pub free: Vec<Free>,
    /// The result.
    pub fit: Fit,
    /// The profile-likelihood intervals (`--profile-likelihood`).
    pub profile: Option<Vec<Profile>>,
    /// Every measurement against the fitted model.
    pub residuals: Vec<ResidualRow>,
    /// What the user should know: non-identifiable pairs, a rank-deficient Jacobian, an
    /// estimate at a bound, a search that did not converge.
    pub warnings: Vec<String>,
    /// Runs of the model, the fitted run kept in `best/` included.
    pub runs: usize,
    /// Wall time of the fit, s.
    pub seconds: f64,
}

/// The warnings of `f`: pairs with |correlation| > 0.95, a rank-deficient Jacobian, an
/// estimate at a bound, a search stopped at its iteration limit.
pub fn warnings(f: &Fit) -> Vec<String> {
    let mut out = Vec::new();
    for (i, j, r) in f.correlated_pairs() {
        out.push(format!(
            "{} and {} are correlated (r = {r:.3}): these data do not tell them apart; fix one, or add measurements that move them differently",
            f.names[i], f.names[j]
        ));
    }
    if f.rank < f.names.len() {
        out.push(format!(
            "the Jacobian has rank {} for {} free keys: some combination of them does not change the model at the data; no standard errors",
            f.rank,
            f.names.len()
        ));
    }
    for (k, at) in f.at_bound.iter().enumerate() {
        if *at {
            out.push(format!(
                "{} = {:e} is at its bound: the best value may lie outside; widen the range",
                f.names[k], f.estimate[k]
            ));
        }
    }
    if !f.converged {
        out.push(format!(
            "the search stopped after {} iterations without converging",
            f.iterations
        ));
    }
    out
}

/// χ²/dof (NaN without degrees of freedom).
fn chi2_per_dof(f: &Fit) -> f64 {
    if f.dof > 0 {
        f.chi2 / f.dof as f64
    } else {
        f64::NAN
    }
}

/// A number for a table.
fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4e}")
    } else {
        "–".into()
    }
}

/// The estimates as a table (Markdown), with the profile intervals when there are any.
fn estimates(doc: &FitReport) -> String {
    let f = &doc.fit;
    let mut s = String::from(
        "| key | estimate | standard error | 95 % interval (Jacobian) | 95 % interval (profile) |\n|---|---|---|---|---|\n",
    );
    for k in 0..f.names.len() {
        let se = match (f.standard_error[k], f.log[k]) {
            (Some(e), true) => format!("{e:.2e} in log₁₀ (×{:.4})", 10f64.powf(e)),
            (Some(e), false) => num(e),
            (None, _) => "–".into(),
        };
        let jac = f.interval[k].map_or("–".into(), |(a, b)| format!("[{}, {}]", num(a), num(b)));
        let prof = doc.profile.as_ref().map_or("(not asked)".into(), |p| {
            let (a, b) = p[k].interval;
            let end =
                |v: Option<f64>, side: &str| v.map_or(format!("beyond the {side} bound"), num);
            format!("[{}, {}]", end(a, "lower"), end(b, "upper"))
        });
        let _ = writeln!(
            s,
            "| `{}` | {} | {se} | {jac} | {prof} |",
            f.names[k],
            num(f.estimate[k])
        );
    }
    s
}

/// The report the command prints.
pub fn table(doc: &FitReport) -> String {
    let f = &doc.fit;
    let mut s = estimates(doc);
    let _ = writeln!(
        s,
        "χ² = {:.4}, {} degrees of freedom, χ²/dof = {:.3}; {} iterations",
        f.chi2,
        f.dof,
        chi2_per_dof(f),
        f.iterations
    );
    s
}

/// `FIT.md`.
pub fn markdown(doc: &FitReport) -> String {
    let f = &doc.fit;
    let mut s = format!(
        "# Fit of {} to {}\n\n{} measurements, {} free key{}, weighted least squares (Levenberg–Marquardt within the bounds); {} runs in {:.2} s.\n",
        doc.preset,
        doc.data,
        doc.residuals.len(),
        f.names.len(),
        if f.names.len() == 1 { "" } else { "s" },
        doc.runs,
        doc.seconds
    );
    if !doc.overrides.is_empty() {
        let _ = writeln!(s, "\nOverrides: `{}`.", doc.overrides.join("`, `"));
    }
    s.push_str("\n## Estimates\n\n");
    s.push_str(&estimates(doc));
    let _ = writeln!(
        s,
        "\nThe Jacobian intervals are ± 1.96 standard errors from the unscaled covariance (JᵀJ)⁻¹ (σ are the measurements' standard deviations), in log₁₀ for a `:log` key; the profile intervals are where χ² with the other keys refit rises {PROFILE_RISE:.2} over its minimum.\n\nχ² = {:.4} with {} degrees of freedom: χ²/dof = {:.3} (about 1 when the model and the σ fit the data).",
        f.chi2,
        f.dof,
        chi2_per_dof(f)
    );
    if !doc.warnings.is_empty() {
        s.push_str("\n## Warnings\n\n");
        for w in &doc.warnings {
            let _ = writeln!(s, "- {w}");
        }
    }
    if f.names.len() > 1 {
        s.push_str("\n## Correlations\n\n|  |");
        for n in &f.names {
            let _ = write!(s, " `{n}` |");
        }
        s.push_str("\n|---|");
        s.push_str(&"---|".repeat(f.names.len()));
        s.push('\n');
        for (i, n) in f.names.iter().enumerate() {
            let _ = write!(s, "| `{n}` |");
            for j in 0..f.names.len() {
                let _ = write!(
                    s,
                    " {} |",
                    f.correlation[i][j].map_or("–".into(), |r| format!("{r:.3}"))
                );
            }
            s.push('\n');
        }
    }
    s.push_str("\n## Residuals\n\n| line | day | where | quantity | measured | σ | model | (model − measured)/σ |\n|---|---|---|---|---|---|---|---|\n");
    for r in &doc.residuals {
        let _ = writeln!(
            s,
            "| {} | {} | {} | `{}` | {} | {} | {} | {:.2} |",
            r.line,
            r.day,
            r.place,
            r.quantity,
            num(r.value),
            num(r.sigma),
            num(r.model),
            r.residual
        );
    }
    s.push_str("\n![the data over the fitted model](fit.svg)\n\n`best/` is the fitted run's folder: `poromix figure best --data DATA` draws it again, in any kind or style.\n");
    s
}
