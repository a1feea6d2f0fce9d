//! Every output folder of CSV files carries a `datapackage.json` that lists exactly its CSV
//! files, each resource's fields being the file's header, each field typed and described
//! and every number with its unit.

use super::common::poromix;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// Shortens any run to a quarter day on 10 elements.
const FAST: [&str; 4] = ["--set", "time.end_days=0.25", "--set", "domain.elements=10"];

/// The CSV files of `dir` with their headers.
fn headers(dir: &Path) -> BTreeMap<String, Vec<String>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".csv"))
        .map(|n| {
            let text = std::fs::read_to_string(dir.join(&n)).unwrap();
            let header = text.lines().next().unwrap_or_default();
            let cols = header.split(',').map(str::to_string).collect();
            (n, cols)
        })
        .collect()
}

/// Checks `dir/datapackage.json` against the folder's CSV files and returns its fields by
/// file and column.
pub(super) fn check(dir: &Path) -> BTreeMap<(String, String), Value> {
    let text = std::fs::read_to_string(dir.join("datapackage.json"))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let package: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(package["profile"], "tabular-data-package");
    assert!(
        package["name"]
            .as_str()
            .is_some_and(|n| n.chars().all(|c| c.is_ascii_lowercase() || c == '-'))
    );
    let mut listed = BTreeMap::new();
    let mut out = BTreeMap::new();
    for r in package["resources"].as_array().unwrap() {
        let path = r["path"].as_str().unwrap().to_string();
        assert_eq!(r["profile"], "tabular-data-resource", "{path}");
        assert_eq!(r["format"], "csv");
        assert_eq!(r["mediatype"], "text/csv");
        assert_eq!(r["encoding"], "utf-8");
        assert_eq!(r["schema"]["missingValues"], serde_json::json!([""]));
        let mut names = Vec::new();
        for f in r["schema"]["fields"].as_array().unwrap() {
            let name = f["name"].as_str().unwrap().to_string();
            let kind = f["type"].as_str().unwrap();
            assert!(
                ["number", "integer", "boolean", "string"].contains(&kind),
                "{path} {name}: {kind}"
            );
            let described = f["description"].as_str().unwrap_or_default();
            assert!(described.len() > 3, "{path} {name}: no description");
            if ["number", "integer"].contains(&kind) && !described.contains("the outcome's unit") {
                let unit = f["unit"].as_str().unwrap_or_default();
                assert!(
                    !unit.is_empty() && unit.is_ascii(),
                    "{path} {name}: unit {unit:?}"
                );
            }
            out.insert((path.clone(), name.clone()), f.clone());
            names.push(name);
        }
        listed.insert(path, names);
    }
    assert_eq!(listed, headers(dir), "{}", dir.display());
    out
}

fn unit(fields: &BTreeMap<(String, String), Value>, file: &str, column: &str) -> String {
    fields[&(file.to_string(), column.to_string())]["unit"]
        .as_str()
        .unwrap_or("none")
        .to_string()
}

#[test]
fn a_run_and_a_sweep_describe_their_columns() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    poromix()
        .args(["run", "static-ic1-kg1-csat", "--out"])
        .arg(&run)
        .args(FAST)
        .assert()
        .success();
    let f = check(&run);
    for (file, column, u) in [
        ("probe.csv", "t_days", "d"),
        ("probe.csv", "c", "g/cm^3"),
        ("probe.csv", "p", "dyne/cm^2"),
        ("probe.csv", "r", "1"),
        ("probe.csv", "phi_n", "1"),
        ("fields.csv", "x_cm", "cm"),
        ("fields.csv", "X_cm", "cm"),
    ] {
        assert_eq!(unit(&f, file, column), u, "{file} {column}");
    }
    let r = &f[&("probe.csv".into(), "r".into())];
    assert!(
        r["description"]
            .as_str()
            .unwrap()
            .contains("dimensionless strain")
    );
    assert_eq!(f[&("probe.csv".into(), "xi".into())]["type"], "integer");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["format_version"], 1);

    let sweep = dir.path().join("sweep");
    poromix()
        .args([
            "sweep",
            "static-ic1-kg1-csat",
            "--vary",
            "cells.k_g=1e-7,1e-6",
        ])
        .args(["--vary", "mechanics.growth_law=constant,none", "--out"])
        .arg(&sweep)
        .args(FAST)
        .assert()
        .success();
    let f = check(&sweep);
    assert_eq!(unit(&f, "index.csv", "cells.k_g"), "1/s");
    let key = &f[&("index.csv".into(), "cells.k_g".into())];
    assert_eq!(key["type"], "number");
    assert!(key["description"].as_str().unwrap().contains("cells.k_g"));
    let law = &f[&("index.csv".into(), "mechanics.growth_law".into())];
    assert_eq!(
        (law["type"].as_str(), law.get("unit")),
        (Some("string"), None)
    );
    assert_eq!(
        f[&("index.csv".into(), "completed".into())]["type"],
        "boolean"
    );
    assert_eq!(unit(&f, "index.csv", "peak_pressure"), "dyne/cm^2");
    let mut runs = 0;
    for e in std::fs::read_dir(&sweep).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            check(&p);
            runs += 1;
        }
    }
    assert_eq!(runs, 4);
}

#[test]
fn a_study_its_report_and_steady_describe_their_columns() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("sa");
    poromix()
        .args(["sensitivity", "static-ic1-kg1-csat"])
        .args(["--vary", "cells.k_g=1e-7:1e-6:log", "--method", "morris"])
        .args(["--samples", "2", "--out"])
        .arg(&study)
        .args(FAST)
        .assert()
        .success();
    let f = check(&study);
    assert_eq!(unit(&f, "samples.csv", "cells.k_g"), "1/s");
    assert_eq!(unit(&f, "samples.csv", "c"), "g/cm^3");
    assert_eq!(unit(&f, "samples.csv", "anisotropy_onset_days"), "d");
    assert_eq!(unit(&f, "samples.csv", "completed"), "1");
    assert_eq!(f[&("samples.csv".into(), "run".into())]["type"], "integer");
    let f = check(&study.join("report"));
    assert!(f.contains_key(&("indices.csv".into(), "mu_star".into())));

    let steady = dir.path().join("st");
    poromix()
        .args([
            "steady",
            "static-ic1-kg2-csat",
            "--continue",
            "1e-7:1e-5:log",
            "--out",
        ])
        .arg(&steady)
        .assert()
        .code(0);
    let f = check(&steady);
    assert_eq!(unit(&f, "branches.csv", "cells.k_g"), "1/s");
    let flag = &f[&("states.csv".into(), "self_consistent".into())];
    assert_eq!(flag["type"], "boolean");
    assert_eq!(flag["trueValues"], serde_json::json!(["yes"]));
    assert_eq!(unit(&f, "states.csv", "lambda1_re"), "1/s");
    // Without --continue, no branches.csv and none in the package.
    poromix()
        .args(["steady", "static-ic1-kg2-csat", "--out"])
        .arg(&steady)
        .assert()
        .code(0);
    assert_eq!(
        check(&steady)
            .keys()
            .filter(|(p, _)| p == "branches.csv")
            .count(),
        0
    );
}

/// `collect` of a sweep's jobs writes the sweep's package beside the `index.csv` it builds,
/// and reads summaries of before `format_version` (an older poromix's runs).
#[test]
fn collect_writes_the_package_and_reads_summaries_without_a_format_version() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("jobs");
    let out = poromix()
        .args([
            "sweep",
            "static-ic1-kg1-csat",
            "--vary",
            "cells.k_g=1e-7,1e-6",
        ])
        .args(["--emit-jobs", "--out"])
        .arg(&sweep)
        .args(FAST)
        .output()
        .unwrap();
    assert!(out.status.success());
    // Nothing ran: no index.csv yet, so no package of it.
    assert!(!sweep.join("datapackage.json").exists());
    let jobs = String::from_utf8(out.stdout).unwrap();
    for line in jobs.lines() {
        let words = shell_words(line);
        assert_eq!(words[0], "poromix");
        poromix().args(&words[1..]).assert().success();
    }
    for e in std::fs::read_dir(&sweep).unwrap() {
        let run = e.unwrap().path();
        if run.is_dir() {
            let path = run.join("summary.json");
            let mut s: serde_json::Map<String, Value> =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            assert_eq!(s.remove("format_version"), Some(Value::from(1)));
            std::fs::write(&path, serde_json::to_string_pretty(&s).unwrap()).unwrap();
        }
    }
    poromix().arg("collect").arg(&sweep).assert().success();
    let index = std::fs::read_to_string(sweep.join("index.csv")).unwrap();
    assert_eq!(index.lines().count(), 3, "{index}");
    let f = check(&sweep);
    assert_eq!(unit(&f, "index.csv", "cells.k_g"), "1/s");
}

/// The words of a line `--emit-jobs` prints (plain words or `'…'`-quoted ones).
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut word, mut quoted, mut any) = (Vec::new(), String::new(), false, false);
    for c in line.chars() {
        match c {
            '\'' => {
                quoted = !quoted;
                any = true;
            }
            ' ' if !quoted => {
                if any || !word.is_empty() {
                    words.push(std::mem::take(&mut word));
                }
                any = false;
            }
            c => word.push(c),
        }
    }
    if any || !word.is_empty() {
        words.push(word);
    }
    words
}
