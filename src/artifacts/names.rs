//! The name of every file and folder poromix writes or reads, once.
//!
//! A run's folder holds [`RUN_SET`]; a sweep's folder [`SWEEP_JSON`], [`INDEX_CSV`] (with
//! its [`DATAPACKAGE_JSON`], as every folder of CSV files has) and one
//! run folder per combination; a sensitivity study's folder [`DESIGN_JSON`],
//! [`SAMPLES_CSV`] (or [`SLICES_DIR`]), the set [`REPORT_DIR`] ([`INDICES_CSV`],
//! [`INDICES2_CSV`], [`CHARTS_DIR`], [`SENSITIVITY_MD`]) and, with `--keep-runs`,
//! [`RUNS_DIR`]; `reproduce`'s folder, one set, [`REPORT_MD`], [`FIGURES_DIR`] and
//! [`RUNS_DIR`]; `steady`'s, one set, [`STATES_CSV`], [`BRANCHES_CSV`] and
//! [`BIFURCATION_SVG`]. The hidden names are poromix's own: the locks
//! ([`LOCK_FILE`], [`lock_beside`]) and the temporaries ([`TEMP_PREFIX`]).

/// A run's probe history: one row per step at the probe.
pub(crate) const PROBE_CSV: &str = "probe.csv";
/// A run's full fields: every node at every field time.
pub(crate) const FIELDS_CSV: &str = "fields.csv";
/// A run's summary ([`crate::artifacts::summary::Summary`]).
pub(crate) const SUMMARY_JSON: &str = "summary.json";
/// The Data Package beside the CSV files of a folder: their columns' units, meanings and
/// types ([`crate::artifacts::schema`]).
pub const DATAPACKAGE_JSON: &str = "datapackage.json";
/// The files of one run, committed together ([`crate::artifacts::atomic::Staged`]).
pub const RUN_SET: [&str; 4] = [PROBE_CSV, FIELDS_CSV, SUMMARY_JSON, DATAPACKAGE_JSON];

/// A sensitivity study's design.
pub const DESIGN_JSON: &str = "design.json";
/// A sensitivity study's rows, one per run.
pub const SAMPLES_CSV: &str = "samples.csv";
/// The folder of a study's slices (`sensitivity --design … --slice I/K`).
pub const SLICES_DIR: &str = "slices";
/// A study's report, committed as one set: [`INDICES_CSV`], [`INDICES2_CSV`],
/// [`CHARTS_DIR`] and [`SENSITIVITY_MD`].
pub const REPORT_DIR: &str = "report";
/// A study's first-order and total indices.
pub const INDICES_CSV: &str = "indices.csv";
/// A study's second-order indices.
pub const INDICES2_CSV: &str = "indices2.csv";
/// A study's charts, one SVG per outcome.
pub const CHARTS_DIR: &str = "charts";
/// A study's report.
pub const SENSITIVITY_MD: &str = "SENSITIVITY.md";
/// The run folders of a study (`--keep-runs`) or of `reproduce`.
pub const RUNS_DIR: &str = "runs";

/// A sweep's plan: what `collect`, a resume and a sweep into an old folder check.
pub const SWEEP_JSON: &str = "sweep.json";
/// A sweep's headline results, one row per combination.
pub const INDEX_CSV: &str = "index.csv";

/// `reproduce`'s report.
pub const REPORT_MD: &str = "REPORT.md";
/// `reproduce`'s figures.
pub const FIGURES_DIR: &str = "figures";
/// `reproduce`'s visco-elastic switching figure.
pub(crate) const VISCOSITY_SWITCHES_SVG: &str = "viscosity-switches.svg";
/// `reproduce`'s visco-elastic probe figure.
pub(crate) const VISCOSITY_PROBE_SVG: &str = "viscosity-probe.svg";

/// `steady`'s states of every regime.
pub const STATES_CSV: &str = "states.csv";
/// `steady --continue`'s branches.
pub const BRANCHES_CSV: &str = "branches.csv";
/// `steady --continue`'s diagram.
pub const BIFURCATION_SVG: &str = "bifurcation.svg";

/// The lock inside a folder that is written file by file and never swapped (a sweep's or
/// a study's folder).
pub const LOCK_FILE: &str = ".poromix.lock";
/// How the lock beside a file or a swapped folder `NAME` ends: `.NAME.poromix-lock`.
pub(crate) const LOCK_SUFFIX: &str = ".poromix-lock";
/// How every temporary poromix makes begins: `.poromix-tmp-NAME-…` beside its target
/// `NAME` (the next command into that folder removes stale ones).
pub const TEMP_PREFIX: &str = ".poromix-tmp-";
/// How the previous set of a folder `NAME` set aside during a commit begins (where the
/// file system cannot exchange two folders): `.poromix-old-NAME-…`.
pub(crate) const OLD_PREFIX: &str = ".poromix-old-";

/// The name of the lock beside `name`.
pub fn lock_beside(name: &str) -> String {
    format!(".{name}{LOCK_SUFFIX}")
}

/// The file of slice `i` of `k` in [`SLICES_DIR`].
pub fn slice_name(i: usize, k: usize) -> String {
    format!("slice-{i:04}-of-{k:04}.csv")
}

/// The slice `(i, k)` a file name names, if it is one.
pub fn parse_slice_name(name: &str) -> Option<(usize, usize)> {
    let (i, k) = name
        .strip_prefix("slice-")?
        .strip_suffix(".csv")?
        .split_once("-of-")?;
    let (i, k) = (i.parse().ok()?, k.parse().ok()?);
    (slice_name(i, k) == name).then_some((i, k))
}

/// The longest file or folder name [`safe_name`] returns, in bytes (well under the 255 of
/// common file systems, with room for suffixes such as `-whatif-step720.toml`).
pub const MAX_NAME_BYTES: usize = 100;

/// A name that is safe as one path component inside an output folder, for a preset name
/// or any other text a user controls: ASCII letters, digits and `-_.=+` are kept, every
/// other character (`/`, `\`, control characters, non-ASCII) becomes `_`, a leading `.`
/// (`..`, hidden files) gets the prefix `run`, and the result is cut to
/// [`MAX_NAME_BYTES`]. So `dir.join(safe_name(name))` always stays inside `dir`.
pub fn safe_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.=+".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let mut s = if s.is_empty() || s.starts_with('.') {
        format!("run{s}")
    } else {
        s
    };
    // Only ASCII is left, so every byte is a character boundary.
    s.truncate(MAX_NAME_BYTES);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn safe_names_stay_inside_their_folder() {
        assert_eq!(safe_name("a/b c"), "a_b_c");
        assert_eq!(safe_name(".."), "run..");
        assert_eq!(safe_name("../Cargo"), "run.._Cargo");
        assert_eq!(safe_name("/etc/passwd"), "_etc_passwd");
        assert_eq!(safe_name("cells.k_g=1e-5"), "cells.k_g=1e-5");
        assert_eq!(safe_name("a\u{1b}]2;x\u{7}\n\0b"), "a__2_x___b");
        assert_eq!(safe_name("é"), "_");
        assert_eq!(safe_name(""), "run");
        let long = safe_name(&"x".repeat(300));
        assert_eq!(long.len(), MAX_NAME_BYTES);
        let dir = Path::new("out");
        for evil in [
            "../Cargo",
            "/abs/path",
            "..",
            "a/../../b",
            "\u{0}",
            &"y".repeat(300),
        ] {
            let joined = dir.join(safe_name(evil));
            assert_eq!(joined.parent(), Some(dir), "{evil:?} escapes: {joined:?}");
            assert_eq!(joined.components().count(), 2, "{evil:?}: {joined:?}");
        }
    }

    #[test]
    fn slice_names_round_trip() {
        assert_eq!(slice_name(3, 12), "slice-0003-of-0012.csv");
        assert_eq!(parse_slice_name("slice-0003-of-0012.csv"), Some((3, 12)));
        assert_eq!(parse_slice_name("slice-3-of-12.csv"), None);
    }
}
