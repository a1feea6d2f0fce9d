//! `--outcome-days` of `sweep` and `sensitivity`: the probe's values on chosen days, one
//! column `NAME@DAY` a day, each the probe.csv value linear between the steps around it.

use super::common::poromix;
use std::collections::BTreeMap;
use std::path::Path;

/// Shortens any run to a quarter day on 10 elements.
const FAST: [&str; 4] = ["--set", "time.end_days=0.25", "--set", "domain.elements=10"];

/// A CSV file without quoted fields, as rows of column → text.
fn table(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "{l}");
            header
                .iter()
                .cloned()
                .zip(cells.iter().map(|c| c.to_string()))
                .collect()
        })
        .collect()
}

/// The probe.csv column `name` at `day`, linear between the rows around it.
fn probe_at(probe: &[BTreeMap<String, String>], name: &str, day: f64) -> Option<f64> {
    let num = |r: &BTreeMap<String, String>, k: &str| r[k].parse::<f64>().unwrap();
    probe.windows(2).find_map(|w| {
        let (t0, t1) = (num(&w[0], "t_days"), num(&w[1], "t_days"));
        (t0 <= day && day <= t1).then(|| {
            let (v0, v1) = (num(&w[0], name), num(&w[1], name));
            v0 + (day - t0) / (t1 - t0) * (v1 - v0)
        })
    })
}

fn sweep(out: &Path, days: &str, end: &str) -> assert_cmd::assert::Assert {
    poromix()
        .args([
            "sweep",
            "static-ic1-kg1-csat",
            "--vary",
            "cells.k_g=1e-7,1e-5",
        ])
        .args(["--set", "domain.elements=10", "--set", end])
        .args(["--outcome-days", days, "--out"])
        .arg(out)
        .assert()
}

#[test]
fn a_sweep_gives_the_probe_on_each_day_as_probe_csv_has_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sw");
    // Given out of order: written ascending, each day as typed.
    sweep(&out, "0.2,0.1,0.25", "time.end_days=0.25").success();
    let index = table(&out.join("index.csv"));
    assert_eq!(index.len(), 2);
    let text = std::fs::read_to_string(out.join("index.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("folder,cells.k_g,phi_n@0.1,phi_v@0.1,"),
        "{header}"
    );
    for name in [
        "phi_ecm@0.2",
        "c@0.25",
        "p@0.1",
        "u@0.2",
        "r@0.25",
        "aniso_share@0.1",
    ] {
        assert!(header.split(',').any(|c| c == name), "{name}: {header}");
    }
    // The outcomes of the whole run keep one column.
    for one in ["completed", "anisotropy_onset_probe_days", "peak_pressure"] {
        assert_eq!(header.split(',').filter(|c| c.starts_with(one)).count(), 1);
    }
    assert!(!header.contains("completed@") && !header.contains("onset_probe_days@"));
    for row in &index {
        let probe = table(&out.join(&row["folder"]).join("probe.csv"));
        for (day, text) in [(0.1, "0.1"), (0.2, "0.2"), (0.25, "0.25")] {
            for name in ["phi_n", "phi_q", "c", "p", "u", "r"] {
                let want = probe_at(&probe, name, day).unwrap();
                let got: f64 = row[&format!("{name}@{text}")].parse().unwrap();
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs().max(1e-300),
                    "{} {name}@{text}: {got} vs probe.csv {want}",
                    row["folder"]
                );
            }
        }
        // On the last day, the end values.
        assert_eq!(
            row["phi_n@0.25"].parse::<f64>(),
            row["phi_n"].parse::<f64>()
        );
    }
    // datapackage.json declares every column, the day in the description.
    let fields = super::datapackage::check(&out);
    let f = &fields[&("index.csv".to_string(), "phi_n@0.1".to_string())];
    assert_eq!(f["unit"], "1");
    assert!(
        f["description"]
            .as_str()
            .unwrap()
            .contains("φ_n at the probe on day 0.1"),
        "{f}"
    );
    assert_eq!(
        fields[&("index.csv".to_string(), "c@0.2".to_string())]["unit"],
        "g/cm^3"
    );
    // The days are the sweep's: the same folder with other days is refused, with what
    // differs; the same command resumes.
    let refused = sweep(&out, "0.1", "time.end_days=0.25").code(2);
    let stderr = String::from_utf8_lossy(&refused.get_output().stderr).into_owned();
    assert!(
        stderr.contains("holds another sweep") && stderr.contains("outcome_days"),
        "{stderr}"
    );
    sweep(&out, "0.2,0.1,0.25", "time.end_days=0.25").success();
}

/// Runs `args`, expects exit 2 and one error line on stderr containing every `needle`.
fn bad_input(args: &[&str], needles: &[&str]) {
    let out = poromix().args(args).output().expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "{args:?}: {stderr} lacks {n}");
    }
}

#[test]
fn days_past_the_end_or_not_days_are_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sw");
    let out = out.to_str().unwrap();
    let sweep = |days: &'static str| {
        let mut a = vec!["sweep", "static-ic1-kg1-csat", "--vary", "cells.k_g=1e-7"];
        a.extend(FAST);
        a.extend(["--outcome-days", days, "--out", out]);
        a
    };
    bad_input(&sweep("0.1,0.5"), &["day 0.5", "past time.end_days = 0.25"]);
    bad_input(&sweep("-1"), &["`-1` is not a day"]);
    bad_input(&sweep("0.1,0.10"), &["twice"]);
    bad_input(&sweep("x"), &["`x` is not a day"]);
    assert!(!Path::new(out).join("index.csv").exists());
}

fn study(out: &Path, days: &str) -> assert_cmd::assert::Assert {
    poromix()
        .args(["sensitivity", "static-ic1-kg1-csat"])
        .args([
            "--vary",
            "cells.k_g=1e-7:1e-5:log",
            "--vary",
            "cells.beta=5e-6:2e-5",
        ])
        .args(["--method", "morris", "--samples", "1", "--jobs", "1"])
        .args(FAST)
        .args(["--outcome-days", days, "--out"])
        .arg(out)
        .assert()
}

#[test]
fn a_study_ranks_the_outcomes_on_each_day() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sa");
    study(&out, "0.25,0.1").success();
    let samples = table(&out.join("samples.csv"));
    assert_eq!(samples.len(), 3);
    for row in &samples {
        for name in ["phi_n@0.1", "c@0.25", "aniso_share@0.1", "completed"] {
            assert!(row.contains_key(name), "{name}");
        }
        assert!(!row.contains_key("completed@0.1"));
        // The last day is the end.
        assert_eq!(
            row["phi_n@0.25"].parse::<f64>(),
            row["phi_n"].parse::<f64>()
        );
        assert!(row["phi_n@0.1"].parse::<f64>().unwrap() > 0.0);
    }
    let report = std::fs::read_to_string(out.join("report/SENSITIVITY.md")).unwrap();
    assert!(
        report.contains("## phi_n@0.1 — φ_n at the probe on day 0.1"),
        "{report}"
    );
    assert!(report.contains("## c@0.25 — "), "{report}");
    assert!(out.join("report/charts/phi_n@0.1.svg").is_file());
    let indices = std::fs::read_to_string(out.join("report/indices.csv")).unwrap();
    for f in ["cells.k_g", "cells.beta"] {
        assert!(
            indices
                .lines()
                .any(|l| l.starts_with(&format!("phi_n@0.1,{f},"))),
            "{indices}"
        );
    }
    let fields = super::datapackage::check(&out);
    let f = &fields[&("samples.csv".to_string(), "p@0.1".to_string())];
    assert_eq!(f["unit"], "dyne/cm^2");
    // The days are the study's: other days in its folder are refused; a day past the end
    // is refused before anything runs.
    study(&out, "0.1").code(2);
    let fresh = dir.path().join("late");
    let late = study(&fresh, "0.1,1").code(2);
    let stderr = String::from_utf8_lossy(&late.get_output().stderr).into_owned();
    assert!(
        stderr.contains("day 1 is past time.end_days = 0.25"),
        "{stderr}"
    );
    assert!(!fresh.join("samples.csv").exists());
}
