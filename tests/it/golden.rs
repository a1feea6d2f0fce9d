//! The outputs compared with golden copies (tests/fixtures/golden, first made at 2ba0940,
//! before the files' writers were rewritten): numbers equal to the bit, whatever their
//! spelling. `POROMIX_BLESS=1 cargo test --test it golden` writes the copies anew from the
//! binary under test (its README says how to review them).

use assert_cmd::Command;
use std::path::Path;

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/golden");

fn poromix(args: &[&str]) {
    let out = Command::cargo_bin("poromix")
        .expect("binary builds")
        .args(args)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Two cells agree when both are numbers of the same value (bit for bit) or the same text.
fn same_cell(a: &str, b: &str) -> bool {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) => x.to_bits() == y.to_bits(),
        _ => a == b,
    }
}

/// With `POROMIX_BLESS` set, `new` becomes the golden copy `golden`; then they compare.
fn bless(golden: &Path, new: &Path) {
    if std::env::var_os("POROMIX_BLESS").is_some() {
        std::fs::create_dir_all(golden.parent().unwrap()).unwrap();
        std::fs::copy(new, golden).unwrap();
    }
}

/// With `POROMIX_BLESS` set, the README's "Blessed from:" line names what wrote the copies
/// (`POROMIX_BLESS=1`: the binary under test; any other value is the name given).
fn bless_readme() {
    let Some(by) = std::env::var_os("POROMIX_BLESS") else {
        return;
    };
    let by = by.to_string_lossy();
    let by = if by == "1" {
        "the binary under test".to_string()
    } else {
        by.into_owned()
    };
    let path = Path::new(GOLDEN).join("README.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let text: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with("Blessed from:") {
                format!("Blessed from: {by}")
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(&path, text.join("\n") + "\n").unwrap();
}

fn compare_csv(golden: &Path, new: &Path) {
    bless(golden, new);
    let g = std::fs::read_to_string(golden).unwrap();
    let n = std::fs::read_to_string(new).unwrap();
    let (g, n): (Vec<&str>, Vec<&str>) = (g.lines().collect(), n.lines().collect());
    assert_eq!(g.len(), n.len(), "{}: row count", new.display());
    for (k, (gl, nl)) in g.iter().zip(&n).enumerate() {
        let (gc, nc): (Vec<&str>, Vec<&str>) = (gl.split(',').collect(), nl.split(',').collect());
        assert_eq!(gc.len(), nc.len(), "{}: line {}", new.display(), k + 1);
        for (a, b) in gc.iter().zip(&nc) {
            assert!(
                same_cell(a, b),
                "{} line {}: golden {a:?}, now {b:?}",
                new.display(),
                k + 1
            );
        }
    }
}

/// JSON values agree key by key (any order), numbers by value; timing fields are skipped.
fn same_json(path: &str, g: &serde_json::Value, n: &serde_json::Value) {
    use serde_json::Value;
    match (g, n) {
        (Value::Object(a), Value::Object(b)) => {
            let skip = |k: &String| k == "wall_seconds" || k == "solver_seconds";
            let ka: Vec<&String> = a.keys().filter(|k| !skip(k)).collect();
            let kb: Vec<&String> = b.keys().filter(|k| !skip(k)).collect();
            assert_eq!(ka, kb, "{path}: keys");
            for k in ka {
                same_json(&format!("{path}.{k}"), &a[k], &b[k]);
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            assert_eq!(a.len(), b.len(), "{path}: length");
            for (k, (x, y)) in a.iter().zip(b).enumerate() {
                same_json(&format!("{path}[{k}]"), x, y);
            }
        }
        (Value::Number(a), Value::Number(b)) => {
            assert_eq!(
                a.as_f64().map(f64::to_bits),
                b.as_f64().map(f64::to_bits),
                "{path}"
            );
        }
        _ => assert_eq!(g, n, "{path}"),
    }
}

fn compare_json(golden: &Path, new: &Path) {
    bless(golden, new);
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    same_json(&new.display().to_string(), &read(golden), &read(new));
}

#[test]
fn outputs_match_the_golden_copies() {
    let dir = tempfile::tempdir().unwrap();
    let d = |s: &str| dir.path().join(s).to_string_lossy().into_owned();
    let golden = Path::new(GOLDEN);
    bless_readme();
    for p in ["static-ic1-kg2-csat", "perfused-ic2-kg1-cthr"] {
        poromix(&["run", p, "--set", "time.end_days=1", "--out", &d(p)]);
        for f in ["probe.csv", "fields.csv"] {
            compare_csv(&golden.join(p).join(f), &dir.path().join(p).join(f));
        }
        let s = "summary.json";
        compare_json(&golden.join(p).join(s), &dir.path().join(p).join(s));
    }
    let fast = ["--set", "time.end_days=1", "--set", "domain.elements=10"];
    let mut sweep = vec![
        "sweep",
        "static-ic1-kg2-csat",
        "--vary",
        "cells.k_g=1e-6,1e-5",
    ];
    sweep.extend(fast);
    let out = d("sweep");
    sweep.extend(["--jobs", "1", "--out", &out]);
    poromix(&sweep);
    compare_csv(
        &golden.join("sweep/index.csv"),
        &dir.path().join("sweep/index.csv"),
    );
    let mut sens = vec![
        "sensitivity",
        "static-ic1-kg2-csat",
        "--vary",
        "cells.k_g=1e-6:1e-5:log",
        "--vary",
        "oxygen.r_n=1e-8:4e-8",
        "--method",
        "morris",
        "--samples",
        "4",
    ];
    sens.extend(fast);
    let out = d("sensitivity");
    sens.extend(["--out", &out]);
    poromix(&sens);
    let (g, n) = (golden.join("sensitivity"), dir.path().join("sensitivity"));
    compare_csv(&g.join("samples.csv"), &n.join("samples.csv"));
    // The report is one set in report/ since the golden copies were taken.
    compare_csv(&g.join("indices.csv"), &n.join("report/indices.csv"));
    compare_json(&g.join("design.json"), &n.join("design.json"));
}
