//! `summary.json`, typed: written by a run ([`crate::study::runner::RunOutcome::summary`])
//! and read back by `collect` through the same struct. Its fields are declared in
//! alphabetical order, the order `serde_json` gave the untyped object it replaces, so the
//! file is unchanged.

use crate::model::Params;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::path::Path;

/// The largest `summary.json` read (the parameters, the warnings: a few kilobytes).
pub const MAX_SUMMARY_BYTES: u64 = 1 << 20;

/// The version of `summary.json`'s layout that this poromix writes: 1, the first to say
/// it (a summary without `format_version` is of the layout before, read the same way).
pub const FORMAT_VERSION: u64 = 1;

/// A run's `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// First time the probe is anisotropic, days.
    pub anisotropy_onset_probe_days: Option<f64>,
    /// The run reached `time.end_days`.
    pub completed: bool,
    /// The probe's values at the last time (none before any step).
    pub final_probe: Option<FinalProbe>,
    /// The version of this file's layout: 1 (read as 0 from a summary written before it
    /// had one).
    #[serde(default)]
    pub format_version: u64,
    /// The fixed-point iterations per step.
    pub iterations: Iterations,
    /// The `--set` and `--at` overrides, as typed (`key=value`, `DAY:key=value`).
    pub overrides: Vec<String>,
    /// The parameters run (written with their keys sorted, as before).
    #[serde(serialize_with = "sorted")]
    pub parameters: Params,
    /// Largest |p| anywhere at any time, dyne/cm².
    #[serde(deserialize_with = "number")]
    pub peak_pressure: f64,
    /// The preset's (or file's) name.
    pub preset: String,
    /// The protocol steps applied, in order: the day each was due, the step and time it
    /// was applied at (the first step boundary at or after the day), the keys it set and
    /// whether it changed anything. Absent for a run without a protocol.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub protocol: Vec<crate::sim::AppliedChange>,
    /// Steps retried after a failed attempt.
    pub retried_steps: u64,
    /// Of the wall time, inside the solver's steps, s.
    #[serde(deserialize_with = "number")]
    pub solver_seconds: f64,
    /// The preset or file as given.
    pub source: String,
    /// Accepted steps.
    pub steps: u64,
    /// The solver's stop, if the run did not reach its end.
    pub stop: Option<Stop>,
    /// Time reached, days.
    #[serde(deserialize_with = "number")]
    pub t_days: f64,
    /// The verdict on the model.
    pub validity: Validity,
    /// Wall time of the run, s.
    #[serde(deserialize_with = "number")]
    pub wall_seconds: f64,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

impl Summary {
    /// Reads `path` (at most [`MAX_SUMMARY_BYTES`]).
    pub fn read(path: &Path) -> Result<Self, super::ReadError> {
        let text = super::read_text_bounded(path, MAX_SUMMARY_BYTES)
            .map_err(|e| super::ReadError::unreadable(path, &e))?;
        serde_json::from_str(&text).map_err(|e| super::ReadError::NotA {
            path: path.to_path_buf(),
            what: "summary",
            reason: e.to_string(),
        })
    }

    /// The text of `summary.json` (pretty, as before).
    pub(crate) fn to_json(&self) -> serde_json::Result<String> {
        serde_json::to_string_pretty(self)
    }
}

/// The final probe values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FinalProbe {
    /// O₂ concentration, g/cm³.
    #[serde(deserialize_with = "number")]
    pub c: f64,
    /// Pressure, dyne/cm².
    #[serde(deserialize_with = "number")]
    pub p: f64,
    /// φ_ECM.
    #[serde(deserialize_with = "number")]
    pub phi_ecm: f64,
    /// φ_n.
    #[serde(deserialize_with = "number")]
    pub phi_n: f64,
    /// φ_q.
    #[serde(deserialize_with = "number")]
    pub phi_q: f64,
    /// φ_v.
    #[serde(deserialize_with = "number")]
    pub phi_v: f64,
    /// The time, days.
    #[serde(deserialize_with = "number")]
    pub t_days: f64,
    /// The probe's switch (0 anisotropic, 1 isotropic).
    pub xi: u8,
}

/// Fixed-point iterations per step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Iterations {
    /// The most.
    pub max: usize,
    /// The mean.
    #[serde(deserialize_with = "number")]
    pub mean: f64,
}

/// Where and why the solver stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stop {
    /// The cause, in words.
    pub cause: String,
    /// The whole message.
    pub message: String,
    /// The node where the problem is largest.
    pub node: usize,
    /// Time of the last accepted state, days.
    #[serde(deserialize_with = "number")]
    pub t_days: f64,
    /// The node's position, cm.
    #[serde(deserialize_with = "number")]
    pub x_cm: f64,
}

/// `{"valid": true}`, or for a small-strain run that left its model the time, place and
/// reason (MODEL.md §8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Validity {
    /// Why not valid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The strain |∂u/∂x| there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strain: Option<f64>,
    /// Since when, days.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_days: Option<f64>,
    /// Inside the model all along.
    pub valid: bool,
    /// Where, cm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_cm: Option<f64>,
}

/// The parameters with their keys sorted at every level, as the untyped summary had them.
fn sorted<S: Serializer>(p: &Params, s: S) -> Result<S::Ok, S::Error> {
    serde_json::to_value(p)
        .map_err(serde::ser::Error::custom)?
        .serialize(s)
}

/// A number, or `null` (what `serde_json` writes for a non-finite one) as NaN.
fn number<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::runner::{self, RunOptions};

    /// What a run writes is what `collect` reads back, and its keys are sorted at every
    /// level (as the untyped summary had them).
    #[test]
    fn a_runs_summary_reads_back_as_written() {
        let mut p = crate::presets::builtin("static-ic1-kg1-csat")
            .unwrap()
            .params;
        p.domain.elements = 8;
        p.time.end_days = 0.25;
        let o = runner::execute("x", p, &RunOptions::default()).unwrap();
        let s = o.summary("x.toml", &["cells.k_g=1e-6".into()]);
        let text = s.to_json().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(crate::artifacts::names::SUMMARY_JSON);
        std::fs::write(&path, &text).unwrap();
        assert_eq!(Summary::read(&path).unwrap(), s);
        let keys: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("  \"") && !l.starts_with("   "))
            .map(|l| l.trim().split('"').nth(1).unwrap())
            .collect();
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        assert_eq!(keys, sorted);
        assert!(
            text.contains("\"validity\": {\n    \"valid\": true\n  }"),
            "{text}"
        );
        assert_eq!(s.format_version, FORMAT_VERSION);
        assert!(text.contains("\"format_version\": 1,"), "{text}");
        // A summary of before `format_version` reads, as version 0.
        let old: String = text
            .lines()
            .filter(|l| !l.contains("\"format_version\""))
            .map(|l| format!("{l}\n"))
            .collect();
        std::fs::write(&path, &old).unwrap();
        let read = Summary::read(&path).unwrap();
        assert_eq!(read.format_version, 0);
        assert_eq!(
            Summary {
                format_version: FORMAT_VERSION,
                ..read
            },
            s
        );
        std::fs::write(&path, "{}").unwrap();
        assert!(matches!(
            Summary::read(&path).unwrap_err(),
            super::super::ReadError::NotA {
                what: "summary",
                ..
            }
        ));
    }
}
