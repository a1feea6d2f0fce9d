//! Every output file of every preset, a run with `--at` steps, a sweep, a sensitivity
//! study, `reproduce` (its report, figures and summaries) and `converge` (what it prints),
//! compared with a manifest of the same commands' files written by the binary of
//! an earlier commit (tests/fixtures/unchanged/manifest.txt, whose first line names it):
//! a change that should not change the numbers does not. Timing is left out: summary.json's
//! `wall_seconds` and `solver_seconds`, the line of SENSITIVITY.md that times the
//! invocation, REPORT.md's times and converge's seconds of compute; index.csv is compared as a set of rows (a parallel sweep writes them in the
//! order they finish).
//!
//! `POROMIX_BLESS=1 cargo test --test it unchanged` writes the manifest from the binary
//! under test; with `POROMIX_UNCHANGED_BIN=PATH` the commands run that binary instead (one
//! built at the commit to compare with), and `POROMIX_BLESS="poromix at COMMIT"` says so in
//! the manifest's first line. Bless only a change that is meant to change the
//! numbers, and say why in its commit.

use std::path::{Path, PathBuf};
use std::process::Command;

const MANIFEST: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/unchanged/manifest.txt"
);

/// The binary that writes the files: the one under test, or `POROMIX_UNCHANGED_BIN`.
fn binary() -> PathBuf {
    std::env::var_os("POROMIX_UNCHANGED_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_poromix")))
}

/// Runs `bin` with `args` in `dir` (the files' paths, which a report quotes, are relative);
/// returns what it printed.
fn run(bin: &Path, dir: &Path, args: &[&str]) -> Vec<u8> {
    let out = Command::new(bin)
        .current_dir(dir)
        .args(args)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// Runs the commands whose files the manifest lists, into `dir`.
fn write_outputs(bin: &Path, dir: &Path) {
    for preset in poromix::presets::scenario_names() {
        run(
            bin,
            dir,
            &["run", preset, "--out", &format!("run/{preset}")],
        );
    }
    run(
        bin,
        dir,
        &[
            "run",
            "default",
            "--out",
            "at",
            "--at",
            "7:culture.traction=1.0",
            "--at",
            "7:culture.inflow_velocity=5e-3",
            "--set",
            "time.end_days=12",
            "--set",
            "cells.k_g=1e-6",
        ],
    );
    run(
        bin,
        dir,
        &[
            "sweep",
            "default",
            "--vary",
            "cells.k_g=1e-7,1e-6,1e-5",
            "--vary",
            "culture.c_ext=6.4e-6,1.6e-6",
            "--set",
            "time.end_days=10",
            "--jobs",
            "2",
            "--out",
            "sweep",
        ],
    );
    run(
        bin,
        dir,
        &[
            "sensitivity",
            "static-ic1-kg2-csat",
            "--vary",
            "cells.k_g=1e-7:1e-5:log",
            "--vary",
            "cells.beta=5e-6:2e-5",
            "--vary",
            "protocol.1.day=2:6",
            "--at",
            "4:culture.traction=0.5",
            "--set",
            "time.end_days=8",
            "--method",
            "morris",
            "--samples",
            "4",
            "--jobs",
            "1",
            "--out",
            "sa",
        ],
    );
    run(
        bin,
        dir,
        &["reproduce", "--jobs", "2", "--out", "reproduce"],
    );
    std::fs::create_dir_all(dir.join("converge")).unwrap();
    let printed = run(
        bin,
        dir,
        &["converge", "perfused-ic1-kg1-csat", "--days", "2"],
    );
    std::fs::write(dir.join("converge/stdout.txt"), printed).unwrap();
}

/// `line` without the times that end in ` s` (`4.2 s (wall)`, `720 steps, 0.01 s.`,
/// `0.01 s of compute`): every number directly before ` s` becomes `T`.
fn untimed(line: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    while let Some(i) = rest.find(" s") {
        let after = rest[i + 2..].chars().next();
        let (head, tail) = rest.split_at(i);
        let number = head
            .rfind(|c: char| !(c.is_ascii_digit() || c == '.'))
            .map_or(0, |k| k + 1);
        if number < head.len() && !after.is_some_and(char::is_alphanumeric) {
            out.push_str(&head[..number]);
            out.push('T');
        } else {
            out.push_str(head);
        }
        out.push_str(" s");
        rest = &tail[2..];
    }
    out.push_str(rest);
    out
}

/// The bytes of `path` as compared: without timing, index.csv's rows in order.
fn compared(path: &Path) -> Vec<u8> {
    let bytes = std::fs::read(path).unwrap();
    let name = path.file_name().unwrap().to_string_lossy();
    match name.as_ref() {
        "summary.json" => {
            let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            let o = v.as_object_mut().unwrap();
            o.remove("wall_seconds");
            o.remove("solver_seconds");
            serde_json::to_vec_pretty(&v).unwrap()
        }
        "index.csv" => {
            let text = String::from_utf8(bytes).unwrap();
            let mut lines: Vec<&str> = text.lines().collect();
            lines[1..].sort_unstable();
            lines.join("\n").into_bytes()
        }
        "SENSITIVITY.md" => String::from_utf8(bytes)
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with("This invocation ran "))
            .collect::<Vec<_>>()
            .join("\n")
            .into_bytes(),
        "REPORT.md" | "stdout.txt" => String::from_utf8(bytes)
            .unwrap()
            .lines()
            .map(untimed)
            .collect::<Vec<_>>()
            .join("\n")
            .into_bytes(),
        _ => bytes,
    }
}

#[test]
fn times_are_left_out_and_nothing_else() {
    assert_eq!(
        untimed("Generated in 4.2 s (wall), 720 steps, 0.01 s. (5 runs, 0.01 s of compute)"),
        "Generated in T s (wall), 720 steps, T s. (5 runs, T s of compute)"
    );
    assert_eq!(
        untimed("φ_n 2 s1 − s2 is 3 steps"),
        "φ_n 2 s1 − s2 is 3 steps"
    );
}

/// Every file under `dir` but the locks (hidden files), in order, with a hash of what is
/// compared of it.
fn manifest(dir: &Path) -> Vec<String> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.file_name().unwrap().to_string_lossy().starts_with('.') {
                continue;
            }
            if p.is_dir() {
                walk(&p, out);
            } else {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(dir, &mut files);
    files.sort();
    files
        .iter()
        .map(|p| {
            let rel = p
                .strip_prefix(dir)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            format!("{}  {rel}", poromix::artifacts::identity(&compared(p)))
        })
        .collect()
}

#[test]
fn every_output_file_is_as_the_manifest_says() {
    let dir = tempfile::tempdir().unwrap();
    let bin = binary();
    write_outputs(&bin, dir.path());
    let now = manifest(dir.path());
    if let Some(bless) = std::env::var_os("POROMIX_BLESS") {
        // `POROMIX_BLESS=1`, or what wrote the files (e.g. `POROMIX_BLESS="poromix at 113d327"`).
        let from = match bless.to_string_lossy().as_ref() {
            "1" => "the binary under test".to_string(),
            said => said.to_string(),
        };
        let text = format!(
            "# written by tests/it/unchanged.rs from {from}\n{}\n",
            now.join("\n")
        );
        std::fs::write(MANIFEST, text).unwrap();
        return;
    }
    let expected: Vec<String> = std::fs::read_to_string(MANIFEST)
        .expect("the manifest (POROMIX_BLESS=1 writes it)")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_string)
        .collect();
    let differ: Vec<String> = expected
        .iter()
        .filter(|l| !now.contains(l))
        .map(|l| format!("expected {l}"))
        .chain(
            now.iter()
                .filter(|l| !expected.contains(l))
                .map(|l| format!("now      {l}")),
        )
        .collect();
    assert!(
        differ.is_empty(),
        "{} of {} files differ:\n{}",
        differ.len() / 2,
        expected.len(),
        differ.join("\n")
    );
    assert!(expected.len() > 80, "{} files", expected.len());
}
