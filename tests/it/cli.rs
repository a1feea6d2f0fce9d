//! The command line, end to end: every command on tiny runs, and every kind of bad
//! input giving one line on stderr and exit code 2.

use super::common::poromix;
use predicates::prelude::*;
use std::path::Path;

/// Shortens any run to a quarter day on 10 elements.
const FAST: [&str; 4] = ["--set", "time.end_days=0.25", "--set", "domain.elements=10"];

/// Runs `args`, expects exit 2 and one error line on stderr containing every `needle`.
fn bad_input(args: &[&str], needles: &[&str]) {
    let out = poromix().args(args).output().expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {stderr}");
    assert!(lines[0].starts_with("poromix: error: "), "{stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "{args:?}: {n:?} missing in {stderr}");
    }
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn list_shows_every_preset_with_its_description() {
    poromix()
        .arg("list")
        .assert()
        .success()
        .stdout(predicate::str::contains("perfused-ic2-kg2-cthr"))
        .stdout(predicate::str::contains(
            "Static culture, initial condition IC1",
        ));
}

#[test]
fn check_prints_resolved_toml_that_parses_back() {
    let out = poromix()
        .args(["check", "static-ic1-kg2-csat", "--set", "time.dt_hours=0.5"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let v: toml::Table = toml::from_str(&text).expect("check prints TOML");
    assert_eq!(v["time"]["dt_hours"].as_float(), Some(0.5));
    assert_eq!(v["cells"]["k_g"].as_float(), Some(1e-5));
    assert_eq!(v["name"].as_str(), Some("static-ic1-kg2-csat"));
}

/// `check` says what a run will cost and refuses what is over the limits of `sim::cost`
/// (memory 1 GiB, compute 24 h), naming the estimate, the limit and what to lower.
#[test]
fn check_estimates_the_cost_and_refuses_what_is_over_the_limits() {
    poromix()
        .args(["check", "default"])
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "# cost: 101 nodes × 720 steps: about 0.273 MB of memory",
        ));
    bad_input(
        &["check", "default", "--set", "domain.elements=1000000"],
        &[
            "refused",
            "2.700 GB of memory (limit 1.074 GB)",
            "domain.elements",
        ],
    );
    bad_input(
        &[
            "check",
            "default",
            "--set",
            "domain.elements=1000",
            "--set",
            "time.end_days=400000",
        ],
        &["refused", "of compute (limit 24.0 h)", "time.end_days"],
    );
}

#[test]
fn check_explain_documents_every_key() {
    let out = poromix()
        .args(["check", "default", "--explain"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for d in poromix::model::schema::KEYS {
        assert!(text.contains(d.key), "{} missing", d.key);
        assert!(text.contains(&d.allowed()), "{} range missing", d.key);
    }
    assert!(text.contains("dyne/cm²"));
}

#[test]
fn run_writes_csvs_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    poromix()
        .args(["run", "static-ic1-kg1-csat", "--out"])
        .arg(&out)
        .args(FAST)
        .args([
            "--set",
            "mechanics.growth_law=none",
            "--field-every-hours",
            "3",
        ])
        .assert()
        .success()
        .stdout(predicate::str::contains("completed"));
    let probe = std::fs::read_to_string(out.join("probe.csv")).unwrap();
    assert_eq!(probe.lines().count(), 1 + 7);
    let fields = std::fs::read_to_string(out.join("fields.csv")).unwrap();
    assert_eq!(fields.lines().count(), 1 + 3 * 11);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["preset"], "static-ic1-kg1-csat");
    assert_eq!(s["completed"], true);
    assert_eq!(s["steps"], 6);
    assert_eq!(s["parameters"]["mechanics"]["growth_law"], "none");
    assert!(s["iterations"]["mean"].as_f64().unwrap() >= 1.0);
    assert!(s["iterations"]["max"].as_u64().unwrap() >= 1);
    assert_eq!(s["retried_steps"], 0);
    assert!(s["wall_seconds"].as_f64().unwrap() >= 0.0);
    let solver = s["solver_seconds"].as_f64().unwrap();
    assert!(solver > 0.0 && solver <= s["wall_seconds"].as_f64().unwrap());
    assert!(s["stop"].is_null());
    assert!(s["warnings"].is_array());
    // No temporary files left behind: the set in the folder, its lock beside it.
    assert_eq!(
        names(&out),
        [
            "datapackage.json",
            "fields.csv",
            "probe.csv",
            "summary.json"
        ]
    );
    assert!(names(dir.path()).contains(&".r.poromix-lock".to_string()));
}

/// The entries of `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

#[test]
fn output_folders_are_checked_before_computing_and_io_failures_exit_3() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("afile");
    std::fs::write(&file, "x").unwrap();
    // A month of computing is not started for a folder that cannot exist.
    let started = std::time::Instant::now();
    poromix()
        .args(["run", "static-ic1-kg1-csat", "--out"])
        .arg(file.join("results"))
        .args(["--set", "time.end_days=3000"])
        .assert()
        .code(3)
        .stderr(predicate::str::contains("cannot write to"));
    assert!(started.elapsed().as_secs_f64() < 20.0);
    poromix()
        .args(["run", "static-ic1-kg1-csat", "--out"])
        .arg(dir.path().join("n".repeat(300)))
        .assert()
        .code(3);
    // Nothing was written beside the file.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn fields_lie_on_step_indices_and_the_last_step_lands_on_the_end() {
    // Δt = 0.37 h for 1 day: 65 steps, the last one shortened; fields every
    // round(6/0.37) = 16 steps (5.92 h), every one of them written, and a warning says so.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    poromix()
        .args(["run", "static-ic1-kg1-csat", "--out"])
        .arg(&out)
        .args(["--set", "domain.elements=8", "--set", "time.end_days=1"])
        .args(["--set", "time.dt_hours=0.37"])
        .assert()
        .success()
        .stdout(predicate::str::contains("65 steps to day 1.00"));
    let fields = std::fs::read_to_string(out.join("fields.csv")).unwrap();
    let times: std::collections::BTreeSet<String> = fields
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    assert_eq!(times.len(), 5, "{times:?}"); // steps 0, 16, 32, 48, 64
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["t_days"], 1.0);
    assert_eq!(s["completed"], true);
    let warnings = s["warnings"].to_string();
    assert!(
        warnings.contains("fields every 16 steps (5.92 h)"),
        "{warnings}"
    );
    let probe = std::fs::read_to_string(out.join("probe.csv")).unwrap();
    assert!(probe.lines().last().unwrap().starts_with("1,"), "{probe}");
}

#[test]
fn control_characters_never_reach_the_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(
        dir.path(),
        "evil.toml",
        "name = \"x\\u001b]2;owned\\u0007\\u001b[2J\"\n[time]\nend_days = 0.125\n[domain]\nelements = 8\n",
    );
    let out = poromix()
        .args(["run", &f, "--out"])
        .arg(dir.path().join("r"))
        .assert()
        .success()
        .get_output()
        .clone();
    for stream in [&out.stdout, &out.stderr] {
        let text = String::from_utf8(stream.clone()).unwrap();
        assert!(
            !text.contains('\u{1b}') && !text.contains('\u{7}'),
            "{text:?}"
        );
    }
    assert!(
        String::from_utf8(out.stdout)
            .unwrap()
            .contains("x\\u{1b}]2;owned")
    );
    // --set and --vary take exactly one TOML value; a job never spans two lines.
    bad_input(
        &["run", "default", "--set", "domain.elements=5\n[x]"],
        &["is not a TOML value"],
    );
    bad_input(
        &["run", "default", "--set", "cells.k_g=1e-7 # c"],
        &["is not a TOML value"],
    );
    bad_input(
        &[
            "sweep",
            "default",
            "--vary",
            "cells.k_g=1e-7,1e-6\n[x]",
            "--out",
            "x",
            "--emit-jobs",
        ],
        &["--vary cells.k_g", "is not a TOML value"],
    );
    bad_input(
        &[
            "sweep",
            "default",
            "--vary",
            "cells.k_g=1e-7",
            "--vary",
            "cells.k_g=1e-6",
            "--out",
            "x",
        ],
        &["varied twice"],
    );
}

#[test]
fn preset_files_must_be_small_regular_files() {
    bad_input(&["check", "/dev/zero"], &["not a regular file"]);
    let dir = tempfile::tempdir().unwrap();
    bad_input(
        &["check", dir.path().to_str().unwrap()],
        &["not a regular file"],
    );
    let big = write(
        dir.path(),
        "big.toml",
        &format!("# {}\n", "x".repeat(2 << 20)),
    );
    bad_input(
        &["check", &big],
        &["more than the 1048576 a preset may have"],
    );
    #[cfg(unix)]
    {
        // A FIFO would block the read forever: it is refused without opening it.
        let fifo = dir.path().join("pipe.toml");
        assert!(
            std::process::Command::new("mkfifo")
                .arg(&fifo)
                .status()
                .unwrap()
                .success()
        );
        bad_input(&["check", fifo.to_str().unwrap()], &["not a regular file"]);
    }
}

#[test]
fn run_default_out_dir_is_out_preset_name() {
    let dir = tempfile::tempdir().unwrap();
    poromix()
        .current_dir(dir.path())
        .args(["run", "static-ic1-kg1-csat"])
        .args(FAST)
        .assert()
        .success();
    assert!(
        dir.path()
            .join("out/static-ic1-kg1-csat/summary.json")
            .is_file()
    );
}

#[test]
fn a_solver_stop_exits_1_and_still_writes_where_and_why() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stop");
    poromix()
        .args(["run", "static-ic1-kg2-csat", "--out"])
        .arg(&out)
        .args(FAST)
        .args([
            "--set",
            "solver.max_iter=1",
            "--set",
            "solver.max_halvings=0",
        ])
        .assert()
        .code(1)
        .stdout(predicate::str::contains("STOPPED"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["completed"], false);
    assert!(s["stop"]["t_days"].is_number());
    assert!(s["stop"]["x_cm"].is_number());
    assert!(s["stop"]["cause"].as_str().unwrap().contains("converge"));
    assert!(!s["warnings"].as_array().unwrap().is_empty());
    let probe = std::fs::read_to_string(out.join("probe.csv")).unwrap();
    assert_eq!(probe.lines().count(), 2, "header and t = 0");
}

#[test]
fn sweep_runs_the_product_and_indexes_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sw");
    poromix()
        .args([
            "sweep",
            "static-ic1-kg1-csat",
            "--vary",
            "cells.k_g=1e-7,1e-5",
        ])
        .args(["--vary", "mechanics.growth_law=constant,none", "--out"])
        .arg(&out)
        .args(FAST)
        .assert()
        .success();
    let index = std::fs::read_to_string(out.join("index.csv")).unwrap();
    let lines: Vec<&str> = index.lines().collect();
    assert_eq!(lines.len(), 5, "{index}");
    assert!(lines[0].starts_with("folder,cells.k_g,mechanics.growth_law,completed,"));
    assert!(lines[0].contains("anisotropy_onset_probe_days,peak_pressure"));
    let folder = lines[1].split(',').next().unwrap();
    assert!(out.join(folder).join("summary.json").is_file());
    assert!(out.join(folder).join("probe.csv").is_file());
    // A killed sweep (here: its last row never written) resumes where it stopped, and
    // index.csv ends with every combination once.
    let kept: Vec<&str> = lines[..4].to_vec();
    std::fs::write(out.join("index.csv"), kept.join("\n") + "\n").unwrap();
    let again = poromix()
        .args([
            "sweep",
            "static-ic1-kg1-csat",
            "--vary",
            "cells.k_g=1e-7,1e-5",
        ])
        .args(["--vary", "mechanics.growth_law=constant,none", "--out"])
        .arg(&out)
        .args(FAST)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(again).unwrap();
    assert!(
        text.contains("3 of 4 combinations already in index.csv"),
        "{text}"
    );
    let mut rows: Vec<String> = std::fs::read_to_string(out.join("index.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    rows.sort();
    assert_eq!(rows.len(), 4);
    rows.dedup();
    assert_eq!(rows.len(), 4);
    // Another sweep in the same folder is refused, with what differs.
    bad_input(
        &[
            "sweep",
            "static-ic1-kg1-csat",
            "--vary",
            "cells.k_g=1e-7",
            "--out",
            out.to_str().unwrap(),
        ],
        &["holds another sweep", "header"],
    );
    // So is a sweep of another preset with the same keys and values, and the rows of
    // another sweep in its index.
    let sweep = |preset: &'static str| {
        let mut a = vec!["sweep", preset, "--vary", "cells.k_g=1e-7,1e-5"];
        a.extend(["--vary", "mechanics.growth_law=constant,none", "--out"]);
        a.push(out.to_str().unwrap());
        a.extend(FAST);
        a
    };
    bad_input(
        &sweep("static-ic2-kg1-csat"),
        &[
            "holds another sweep",
            "preset: \"static-ic1-kg1-csat\" ≠ \"static-ic2-kg1-csat\"",
        ],
    );
    let index = std::fs::read_to_string(out.join("index.csv")).unwrap();
    let forged = index.replacen(lines[1].rsplit(',').next().unwrap(), "0123456789abcdef", 1);
    std::fs::write(out.join("index.csv"), forged).unwrap();
    bad_input(
        &sweep("static-ic1-kg1-csat"),
        &["is of sweep 0123456789abcdef, not of this sweep"],
    );
}

#[test]
fn sweep_emit_jobs_prints_run_commands() {
    let dir = tempfile::tempdir().unwrap();
    let out = poromix()
        .args([
            "sweep",
            "default",
            "--vary",
            "time.dt_hours=1,0.5,0.25",
            "--emit-jobs",
            "--out",
        ])
        .arg(dir.path().join("jobs"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 3);
    assert!(
        text.lines()
            .all(|l| l.starts_with("poromix run default --out "))
    );
    assert!(text.contains("--set time.dt_hours=0.25"));
    // Nothing runs: the folder holds only the plan `poromix collect` reads (and its lock).
    assert_eq!(
        names(&dir.path().join("jobs")),
        [".poromix.lock", "sweep.json"],
        "emit-jobs runs nothing"
    );
}

#[test]
fn reproduce_shortened_prints_every_claim_and_writes_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let o = poromix()
        .args(["reproduce", "--out"])
        .arg(&out)
        .args(FAST)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = String::from_utf8(o.stdout).unwrap();
    let claims: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("PASS claim") || l.starts_with("FAIL claim"))
        .collect();
    assert_eq!(claims.len(), 14, "{text}");
    assert!(claims.iter().all(|l| l.contains("[Fig")), "{text}");
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("| 14 |"));
    assert!(report.contains("figures/static-ic1-kg1-csat-probe.svg"));
    let svgs = std::fs::read_dir(out.join("figures")).unwrap().count();
    assert_eq!(
        svgs,
        16 * 4 + 2,
        "the scenarios' figures and the two viscosity figures"
    );
    assert!(report.contains("## Visco-elastic stress and the anisotropy/isotropy waves"));
    assert!(text.contains("viscosity    1.0e8: "), "{text}");
    let svg = std::fs::read_to_string(out.join("figures/perfused-ic1-kg1-csat-xi.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // The folder is one set, swapped in whole: the lock is beside it, nothing temporary is
    // left, and each run's summary is in runs/.
    assert_eq!(names(&out), ["REPORT.md", "figures", "runs"]);
    assert_eq!(names(dir.path()), [".rep.poromix-lock", "rep"]);
    assert_eq!(std::fs::read_dir(out.join("runs")).unwrap().count(), 16);
    assert!(out.join("runs/static-ic1-kg1-csat/summary.json").is_file());
}

/// `steady` writes its folder as one set: a second `steady` without `--continue` leaves no
/// `branches.csv` or `bifurcation.svg` of the first beside its new `states.csv`, and the
/// user's own files are kept.
#[test]
fn steady_replaces_its_whole_set_and_keeps_the_users_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("st");
    let steady = |extra: &[&str]| {
        poromix()
            .args(["steady", "static-ic1-kg2-csat", "--out"])
            .arg(&out)
            .args(extra)
            .assert()
            .code(0);
    };
    steady(&["--continue", "1e-7:1e-5:log"]);
    assert_eq!(
        names(&out),
        [
            "bifurcation.svg",
            "branches.csv",
            "datapackage.json",
            "states.csv"
        ]
    );
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    steady(&[]);
    assert_eq!(names(&out), ["datapackage.json", "notes.txt", "states.csv"]);
    assert_eq!(names(dir.path()), [".st.poromix-lock", "st"]);
}

#[test]
fn converge_prints_observed_orders() {
    poromix()
        .args(["converge", "static-ic1-kg1-csat", "--days", "0.125"])
        .args(["--set", "domain.elements=8"])
        .assert()
        .success()
        .stdout(predicate::str::contains("space: N = 8, 16, 32"))
        .stdout(predicate::str::contains(" probe ‖").count(4))
        .stdout(predicate::str::contains(" field ‖").count(4))
        .stdout(predicate::str::contains("observed order").count(12));
}

/// `converge` gives each space refinement's largest O₂ cell Péclet number, and says what a
/// value above 1 does to the order of c (the fitted flux tends to upwinding).
#[test]
fn converge_prints_the_oxygen_cell_peclet_number_and_what_it_means() {
    let text = |preset: &str| {
        let out = poromix()
            .args(["converge", preset, "--days", "0.25"])
            .args(["--set", "domain.elements=20"])
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        String::from_utf8(out).unwrap()
    };
    let numbers = |t: &str| -> Vec<f64> {
        let line = t.lines().find(|l| l.contains("cell Péclet")).unwrap();
        let list = line.split(": ").nth(1).unwrap();
        list.split(", ").map(|v| v.parse().unwrap()).collect()
    };
    let still = text("static-ic1-kg1-csat");
    assert_eq!(still.matches("cell Péclet").count(), 1, "{still}");
    assert!(numbers(&still).iter().all(|&p| p < 1e-3), "{still}");
    assert!(!still.contains("upwinding"), "{still}");
    // Perfused at N = 20: |v| h/D ≈ V_b (L/20)/D_c,fl ≈ 2.5 (with the finite-strain
    // default 3.3: in X the O₂ diffuses with D/J, and J > 1 near x = L), halving with h.
    let flow = text("perfused-ic2-kg1-csat");
    let pe = numbers(&flow);
    assert!(pe[0] > 2.0 && pe[0] < 3.5, "{flow}");
    assert!((pe[0] / pe[1] - 2.0).abs() < 0.05 && (pe[1] / pe[2] - 2.0).abs() < 0.05);
    assert!(flow.contains("upwinding: c is first order in h"), "{flow}");
}

/// The observed orders `converge` prints, in order (space φ_n probe, c probe, φ_n field,
/// c field, J(0), J(L), then the same in time).
fn observed_orders(text: &str) -> Vec<f64> {
    text.lines()
        .filter_map(|l| l.split("observed order ").nth(1))
        .map(|v| v.trim().parse().unwrap())
        .collect()
}

/// MODEL.md §9 on the perfused IC1 presets that small strain cannot run: every refinement
/// reaches day 30 and the fields converge at order ≥ 1.8 in h and ≥ 0.9 in Δt (N = 100,
/// 200, 400; Δt = 1, 1/2, 1/4 h; and N = 200, 400, 800 on the first).
#[test]
fn finite_strain_perfused_runs_converge_under_refinement() {
    for (preset, elements) in [
        ("perfused-ic1-kg1-csat", 100),
        ("perfused-ic1-kg1-csat", 200),
        ("perfused-ic1-kg1-cthr", 100),
        ("perfused-ic1-kg2-cthr", 100),
    ] {
        let out = poromix()
            .args(["converge", preset, "--days", "30"])
            .args(["--set", "mechanics.kinematics=finite"])
            .args(["--set", &format!("domain.elements={elements}")])
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let text = String::from_utf8(out).unwrap();
        let orders = observed_orders(&text);
        assert_eq!(orders.len(), 12, "{text}");
        // Fields (the probe lines of c in Δt are dominated by the first hour's transient).
        let (h, dt) = ([orders[2], orders[3]], [orders[8], orders[9]]);
        assert!(
            h.iter().all(|&o| o >= 1.8),
            "{preset} N = {elements}: h {h:?}\n{text}"
        );
        assert!(
            dt.iter().all(|&o| o >= 0.9),
            "{preset} N = {elements}: Δt {dt:?}\n{text}"
        );
    }
}

#[test]
fn converge_prints_no_order_for_a_sequence_with_a_stopped_run() {
    // Small strain on perfused IC1 stops within hours (MODEL.md §8): no order may be
    // printed from the part of the runs before the stop, and the exit code says so.
    let out = poromix()
        .args(["converge", "perfused-ic1-kg1-csat", "--days", "0.5"])
        .args(["--set", "mechanics.kinematics=small"])
        .assert()
        .code(1)
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert!(!text.contains("observed order"), "{text}");
    assert_eq!(
        text.matches("no order: a run of this sequence").count(),
        2,
        "{text}"
    );
    assert!(
        text.contains("run N = 100, Δt = 1 h stopped: solver stopped at t = "),
        "{text}"
    );
}

#[test]
fn explore_without_a_terminal_says_how_to_run_headless() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(
        dir.path(),
        "short.toml",
        "[time]\nend_days = 0.125\n[domain]\nelements = 8\n",
    );
    // Under the test harness stdin and stdout are pipes, not a terminal.
    // The hint names what was given, here the file's path (`poromix run short` would fail).
    bad_input(
        &["explore", &f],
        &[
            "needs an interactive terminal",
            &format!("poromix run {f}`"),
        ],
    );
    bad_input(
        &[],
        &["needs an interactive terminal", "static-ic1-kg2-csat"],
    );
    bad_input(&["explore", "no-such-preset"], &["no such preset"]);
}

// ------------------------------------------------------------------ bad input

#[test]
fn unknown_key_suggests_close_matches() {
    bad_input(
        &["run", "default", "--set", "time.dt_hour=1"],
        &["time.dt_hour", "unknown key", "`time.dt_hours`"],
    );
}

/// A value of the wrong shape in a preset or a lesson is named by its key (entries of an
/// array counted from 1) with the shape the key takes and what was found, not serde's bare
/// "invalid type" message.
#[test]
fn a_value_of_the_wrong_shape_names_its_key_and_the_shape() {
    let dir = tempfile::tempdir().unwrap();
    let presets = [
        (
            "[protocol]\nday = 7\nset = { \"cells.k_g\" = 1e-7 }\n",
            "`protocol`: `[[protocol]]`: an array of tables, one per step (`day = D`, `set = { \"section.key\" = value }`), not a table",
        ),
        (
            "protocol = { day = 7, set = { \"cells.k_g\" = 1e-7 } }\n",
            "`protocol`: `[[protocol]]`: an array of tables",
        ),
        (
            "[[protocol]]\nday = \"7\"\nset = {}\n",
            "`protocol.1.day`: a number of days, not the string \"7\"",
        ),
        ("name = 5\n", "`name`: text in quotes, not the number 5"),
    ];
    for (i, (text, says)) in presets.iter().enumerate() {
        let f = write(dir.path(), &format!("p{i}.toml"), text);
        bad_input(&["check", &f], &[says]);
    }
    let scene = |body: &str| {
        format!("title = \"t\"\n[[scene]]\ntitle = \"s\"\npreset = \"default\"\n{body}")
    };
    let lessons = [
        (
            "title = \"t\"\n[scene]\ntitle = \"s\"\npreset = \"default\"\nday = 1\ncaption = \"c\"\n"
                .to_string(),
            "`scene`: `[[scene]]`: an array of tables, one per scene, not a table",
        ),
        (
            scene("day = \"1\"\ncaption = \"c\"\n"),
            ":5:7: `scene.1.day`: a number of days, not the string \"1\"",
        ),
        (
            "title = 5\n[[scene]]\npreset = \"default\"\nday = 1\ncaption = \"c\"\n".to_string(),
            "`title`: text in quotes, not the number 5",
        ),
        (
            "title = \"t\"\nscene = 5\n".to_string(),
            "`scene`: `[[scene]]`: an array of tables, one per scene, not the number 5",
        ),
        (
            scene("day = 1\ncaption = 5\n"),
            "`scene.1.caption`: text in quotes, not the number 5",
        ),
        (
            scene("day = 1\ncaption = \"c\"\nprotocol = [{ day = \"x\", set = {} }]\n"),
            "`scene.1.protocol.1.day`: a number of days, not the string \"x\"",
        ),
        (
            scene("day = 1\ncaption = \"c\"\nbogus = 1\n"),
            "`scene.1.bogus`: unknown field `bogus`",
        ),
    ];
    for (i, (text, says)) in lessons.iter().enumerate() {
        let f = write(dir.path(), &format!("l{i}.toml"), text);
        bad_input(&["check", "--lesson", &f], &[says]);
    }
}

/// A name or description holding what XML does not allow (U+FFFE, U+FFFF: legal in TOML)
/// still gives well-formed pictures: the SVG of a snapshot and of `steady`'s bifurcation
/// diagram hold U+FFFD in its place, and the PNG is drawn.
#[test]
fn pictures_are_well_formed_whatever_the_names() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(
        dir.path(),
        "odd.toml",
        "name = \"odd\u{FFFE}name\"\ndescription = \"a \u{FFFF} description\"\n[time]\nend_days = 1\n",
    );
    let out = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    for picture in ["odd.svg", "odd.png"] {
        let o = poromix()
            .args(["snapshot", &f, "--size", "80x24", "--out", &out(picture)])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = poromix()
        .args([
            "steady",
            &f,
            "--continue",
            "cells.k_g=1e-8:1e-4:log",
            "--out",
            &out("steady"),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for svg in [out("odd.svg"), out("steady/bifurcation.svg")] {
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            !text.contains(['\u{FFFE}', '\u{FFFF}']),
            "{svg} holds a character XML does not allow"
        );
    }
    assert!(
        std::fs::read_to_string(out("odd.svg"))
            .unwrap()
            .contains('\u{FFFD}')
    );
}

/// `snapshot --out` onto a FIFO (or any file that is not a regular one) is refused and
/// the FIFO is left as it was, as `run` refuses it; the temporaries a killed snapshot left
/// beside its picture are removed by the next one.
#[test]
fn snapshots_respect_special_files_and_clean_up() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("screen.txt");
    let c = std::ffi::CString::new(fifo.to_string_lossy().as_bytes()).unwrap();
    // SAFETY: a valid C string and mode.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    let o = poromix()
        .args(["snapshot", "default", "--day", "0.1", "--out"])
        .arg(&fifo)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("is a FIFO, not a file"), "{stderr}");
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    // A killed snapshot's temporary: its process is gone and it is some minutes old.
    let mut gone = std::process::Command::new("true").spawn().unwrap();
    let pid = gone.id();
    gone.wait().unwrap();
    let stale = dir.path().join(format!(".poromix-tmp-screen.svg-{pid}-0"));
    std::fs::write(&stale, vec![0u8; 1000]).unwrap();
    let minutes_ago = std::time::SystemTime::now() - std::time::Duration::from_secs(600);
    std::fs::File::options()
        .write(true)
        .open(&stale)
        .unwrap()
        .set_modified(minutes_ago)
        .unwrap();
    let o = poromix()
        .args(["snapshot", "default", "--day", "0.1", "--out"])
        .arg(dir.path().join("screen.svg"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!stale.exists(), "the killed snapshot's temporary stays");
}

/// Snapshots of one screen written into one file at once: each succeeds, the file is one
/// whole snapshot, and no temporary is left.
#[test]
fn concurrent_snapshots_into_one_file_leave_one_whole_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("screen.txt");
    let children: Vec<_> = (0..4)
        .map(|_| {
            std::process::Command::new(env!("CARGO_BIN_EXE_poromix"))
                .args([
                    "snapshot", "default", "--day", "0.5", "--size", "80x24", "--out",
                ])
                .arg(&out)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let alone = dir.path().join("alone.txt");
    let o = poromix()
        .args([
            "snapshot", "default", "--day", "0.5", "--size", "80x24", "--out",
        ])
        .arg(&alone)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&alone).unwrap());
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| !n.starts_with(".poromix-tmp")),
        "{names:?}"
    );
}

/// Twenty thousand `--at`s make one protocol that `check` takes whole (each a step of its
/// own day) and counts.
#[test]
fn many_ats_make_one_protocol() {
    let ats: Vec<String> = (0..20_000)
        .flat_map(|i| {
            let k_g = if i % 2 == 0 { "1e-6" } else { "2e-6" };
            [
                "--at".to_string(),
                format!("{}:cells.k_g={k_g}", f64::from(i) * 1e-3),
            ]
        })
        .collect();
    let o = poromix()
        .args(["check", "default"])
        .args(&ats)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("# protocol: 20000 steps"),
        "{}",
        stdout.lines().take(4).collect::<Vec<_>>().join("\n")
    );
}

/// One value, one spelling: a key given twice in one table (a protocol step's `set`, quoted
/// dotted beside nested; a lesson scene's `set`) or by two `--set`s is refused, naming
/// both, whatever the two values are (earlier one of them was kept, silently).
#[test]
fn a_key_spelled_twice_is_refused_naming_both() {
    let dir = tempfile::tempdir().unwrap();
    let step = write(
        dir.path(),
        "twice.toml",
        "[[protocol]]\nday = 3\nset = { \"cells.k_g\" = 1e-6, cells = { k_g = 2e-6 } }\n",
    );
    bad_input(
        &["check", &step],
        &[
            "twice.toml:3:7",
            "`cells.k_g` is given twice, as cells.k_g and as \"cells.k_g\": give it once",
        ],
    );
    let lesson = write(
        dir.path(),
        "twice-lesson.toml",
        "title = \"t\"\n[[scene]]\ntitle = \"s\"\npreset = \"default\"\nday = 1\n\
         set = { \"cells.k_g\" = 1e-6, cells.k_g = 2e-6 }\ncaption = \"c\"\n",
    );
    bad_input(
        &["check", "--lesson", &lesson],
        &["twice-lesson.toml:6:7", "`cells.k_g` is given twice"],
    );
    bad_input(
        &[
            "run",
            "default",
            "--set",
            "cells.k_g=1e-6",
            "--set",
            "cells.k_g=2e-6",
        ],
        &[
            "--set cells.k_g=2e-6: `cells.k_g` is given twice, as --set cells.k_g=1e-6 and as --set cells.k_g=2e-6",
        ],
    );
    let out = dir.path().join("sweep").to_string_lossy().into_owned();
    bad_input(
        &[
            "sweep",
            "default",
            "--vary",
            "cells.k_g=1e-7,1e-6",
            "--set",
            "cells.k_g=1e-5",
            "--out",
            &out,
        ],
        &["--vary cells.k_g: the key is also given by --set cells.k_g=1e-5: give it once"],
    );
}

#[test]
fn wrong_type_is_rejected() {
    bad_input(
        &["run", "default", "--set", "domain.elements=many"],
        &["domain.elements", "wrong type", "2..=1000000"],
    );
}

#[test]
fn negative_rate_is_rejected() {
    bad_input(
        &["run", "default", "--set", "cells.k_apo=-1e-7"],
        &["cells.k_apo", ">= 0"],
    );
}

#[test]
fn non_positive_dt_is_rejected() {
    bad_input(
        &["run", "default", "--set", "time.dt_hours=0"],
        &["time.dt_hours", "0 < value <= 1e6"],
    );
    bad_input(
        &["check", "default", "--set", "time.dt_hours=-0.5"],
        &["time.dt_hours", "0 < value <= 1e6"],
    );
}

#[test]
fn too_few_elements_are_rejected() {
    bad_input(
        &["run", "default", "--set", "domain.elements=1"],
        &["domain.elements", "2..=1000000"],
    );
}

#[test]
fn initial_fractions_summing_to_one_are_rejected() {
    bad_input(
        &[
            "run",
            "default",
            "--set",
            "initial.a_n=0.5",
            "--set",
            "initial.a_v=0.5",
        ],
        &["a_n + a_v + a_q + a_ecm", "(0, 1)"],
    );
}

#[test]
fn negative_concentration_is_rejected() {
    bad_input(
        &["run", "default", "--set", "initial.c0=-1e-6"],
        &["initial.c0", ">= 0"],
    );
}

#[test]
fn non_positive_end_time_is_rejected() {
    bad_input(
        &["run", "default", "--set", "time.end_days=0"],
        &["time.end_days", "0 < value <= 1e8"],
    );
}

#[test]
fn missing_file_is_rejected() {
    bad_input(
        &["check", "/nonexistent/preset.toml"],
        &["/nonexistent/preset.toml", "cannot read"],
    );
}

#[test]
fn a_file_that_is_not_toml_is_rejected_with_its_position() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "junk.toml", "[time]\nthis is not toml\n");
    bad_input(&["check", &f], &[&format!("{f}:2:")]);
}

#[test]
fn unknown_preset_gets_a_suggestion() {
    bad_input(
        &["run", "static-ic1-kg1-cstat"],
        &["no such preset", "static-ic1-kg1-csat"],
    );
}

#[test]
fn set_without_equals_is_rejected() {
    bad_input(
        &["run", "default", "--set", "time.dt_hours"],
        &["KEY=VALUE"],
    );
}

#[test]
fn file_errors_show_file_line_column_key_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(
        dir.path(),
        "bad.toml",
        "name = \"bad\"\n\n[time]\n# dt_hours = 1\n  dt_hours = -1.0\n",
    );
    bad_input(
        &["check", &f],
        &[&format!("{f}:5:3:"), "`time.dt_hours`", "0 < value <= 1e6"],
    );
    let g = write(dir.path(), "type.toml", "[domain]\nelements = 2.5\n");
    bad_input(
        &["run", &g],
        &[&format!("{g}:2:"), "`domain.elements`", "2..=1000000"],
    );
    let h = write(dir.path(), "sum.toml", "[initial]\na_n = 0.5\na_q = 0.6\n");
    bad_input(
        &["run", &h],
        &[&format!("{h}:2:1:"), "a_n + a_v + a_q + a_ecm"],
    );
    let k = write(dir.path(), "key.toml", "[cells]\nk_apoo = 1.0\n");
    bad_input(
        &["check", &k],
        &[
            &format!("{k}:2:1:"),
            "cells.k_apoo",
            "did you mean `cells.k_apo`",
        ],
    );
}

#[test]
fn bad_command_line_values_are_rejected() {
    bad_input(
        &["run", "default", "--field-every-hours", "0"],
        &["--field-every-hours", "> 0"],
    );
    bad_input(&["converge", "default", "--days", "-1"], &["--days", "> 0"]);
    bad_input(
        &[
            "sweep",
            "default",
            "--vary",
            "cells.kg=1",
            "--out",
            "/tmp/x",
        ],
        &["unknown key", "cells.k_g"],
    );
}

/// `snapshot --ascii`: the explorer's ASCII screen, headless: plain ASCII, the share
/// named `aniso share`, r/r̄ `r/rbar`, and no `?` but the help key's.
#[test]
fn snapshot_ascii_draws_the_ascii_screen() {
    let dir = tempfile::tempdir().unwrap();
    for field in ["xi", "r"] {
        let txt = dir.path().join(format!("{field}.txt"));
        poromix()
            .args(["snapshot", "static-ic1-kg2-csat", "--day", "12", "--ascii"])
            .args(["--field", field])
            .arg("--out")
            .arg(&txt)
            .assert()
            .success();
        let screen = std::fs::read_to_string(&txt).unwrap();
        assert!(screen.is_ascii(), "{screen}");
        assert_eq!(screen.matches('?').count(), 1, "{screen}");
        assert!(screen.contains("? help"), "{screen}");
        assert!(screen.contains("r/rbar"), "{screen}");
        let title = if field == "xi" {
            "aniso share"
        } else {
            "r/rbar(x, t)"
        };
        assert!(screen.contains(title), "{screen}");
        assert!(!screen.contains("x(x, t)"), "{screen}");
    }
}

#[test]
fn snapshot_draws_the_explorer_at_a_day_as_text_or_svg() {
    let dir = tempfile::tempdir().unwrap();
    let txt = dir.path().join("day12.txt");
    poromix()
        .args([
            "snapshot",
            "static-ic1-kg2-csat",
            "--day",
            "12",
            "--size",
            "100x30",
        ])
        .arg("--out")
        .arg(&txt)
        .assert()
        .success()
        .stdout(predicate::str::contains("at day 12.00"));
    let screen = std::fs::read_to_string(&txt).unwrap();
    assert_eq!(screen.lines().count(), 30);
    // Cells, not characters: r̄ is an r and a combining macron in one cell.
    let cells = |l: &str| {
        l.chars()
            .filter(|c| !('\u{300}'..='\u{36f}').contains(c))
            .count()
    };
    assert!(screen.lines().all(|l| cells(l) <= 100));
    assert!(
        screen.contains("t = 12.00 / 30 days") && screen.contains("‖ paused"),
        "{screen}"
    );
    // No colours in text: the heatmap of the anisotropic share is drawn with glyphs, the
    // graded middle included, and its legend says what it is.
    assert!(
        screen.contains("anisotropic share (1 − ξ)")
            && screen.contains('░')
            && screen.contains('▓'),
        "{screen}"
    );
    // The same run in the explorer's profile view, as SVG, with another field.
    let svg = dir.path().join("pics/p.svg");
    poromix()
        .args([
            "snapshot",
            "static-ic1-kg2-csat",
            "--day",
            "3",
            "--field",
            "c",
            "--profiles",
        ])
        .arg("--out")
        .arg(&svg)
        .assert()
        .success();
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg ") && svg_text.ends_with("</svg>\n"));
    assert!(svg_text.contains(">φ_n<") && svg_text.contains("fill=\"#"));
    let same = dir.path().join("p.txt");
    poromix()
        .args([
            "snapshot",
            "static-ic1-kg2-csat",
            "--day",
            "3",
            "--field",
            "c",
            "--profiles",
        ])
        .arg("--out")
        .arg(&same)
        .assert()
        .success();
    let screen = std::fs::read_to_string(&same).unwrap();
    assert!(
        screen.contains("profiles at t = 3.00 d") && screen.contains("c(x, t)"),
        "{screen}"
    );
    // A run that stops: the picture shows the stop, the exit code says it.
    let stop = dir.path().join("stop.txt");
    poromix()
        .args([
            "snapshot",
            "perfused-ic1-kg1-csat",
            "--set",
            "mechanics.kinematics=small",
        ])
        .arg("--out")
        .arg(&stop)
        .assert()
        .code(1)
        .stdout(predicate::str::contains("the solver stopped before day 30"));
    assert!(
        std::fs::read_to_string(&stop)
            .unwrap()
            .contains("✖ stopped")
    );
    bad_input(
        &["snapshot", "default", "--out", "x.gif"],
        &["--out x.gif", ".svg, .png or .txt"],
    );
    bad_input(
        &["snapshot", "default", "--size", "40x10", "--out", "x.svg"],
        &["--size 40x10", "from 60x16"],
    );
    bad_input(
        &["snapshot", "default", "--day", "31", "--out", "x.svg"],
        &["--day 31", "time.end_days = 30"],
    );
    // The field is clap's value enum: its error lists the possible values.
    poromix()
        .args(["snapshot", "default", "--field", "q", "--out", "x.svg"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "invalid value 'q' for '--field <FIELD>'",
        ))
        .stderr(predicate::str::contains("phi_ecm"));
}

/// `snapshot --out F.png` (in any case) writes the SVG of the same screen rasterised at
/// 2 px per unit: 16.8 × 34 px a cell.
#[test]
fn snapshot_draws_a_png() {
    let dir = tempfile::tempdir().unwrap();
    let (png, svg) = (dir.path().join("pics/s.PNG"), dir.path().join("s.svg"));
    for out in [&png, &svg] {
        poromix()
            .args([
                "snapshot",
                "static-ic1-kg2-csat",
                "--day",
                "3",
                "--size",
                "100x30",
            ])
            .arg("--out")
            .arg(out)
            .assert()
            .success()
            .stdout(predicate::str::contains("at day 3.00"));
    }
    let bytes = std::fs::read(&png).unwrap();
    let pixmap = resvg::tiny_skia::Pixmap::decode_png(&bytes).unwrap();
    assert_eq!((pixmap.width(), pixmap.height()), (1680, 1020));
    let svg = std::fs::read_to_string(&svg).unwrap();
    let scale = poromix::explorer::picture::PNG_SCALE;
    assert_eq!(
        poromix::explorer::picture::to_png(&svg, scale).unwrap(),
        bytes
    );
    // The background is the dark theme's, and there is more than one colour on it.
    let first = pixmap.pixel(0, pixmap.height() - 1).unwrap();
    assert_eq!(
        (first.red(), first.green(), first.blue()),
        poromix::explorer::theme::background(poromix::explorer::Theme::Dark)
    );
    let colours: std::collections::BTreeSet<_> = pixmap
        .pixels()
        .iter()
        .map(|p| (p.red(), p.green(), p.blue()))
        .collect();
    assert!(colours.len() > 50, "{} colours", colours.len());
}

/// A quarter-day preset on 8 elements in `dir/file`, named `name` (TOML string text).
fn short_preset(dir: &Path, file: &str, name: &str) -> String {
    let text = format!("name = \"{name}\"\n[time]\nend_days = 0.25\n[domain]\nelements = 8\n");
    write(dir, file, &text)
}

/// `poromix run static-ic1-kg1-csat --out OUT`, shortened, which must succeed.
fn run_fast(out: &Path) {
    poromix()
        .args(["run", "static-ic1-kg1-csat", "--out"])
        .arg(out)
        .args(FAST)
        .assert()
        .success();
}

/// The path of the poromix binary, for commands run by hand (a shell, a signal).
const BIN: &str = env!("CARGO_BIN_EXE_poromix");

/// SIGTERM, SIGINT or SIGHUP on a long run removes its staged set (nothing temporary is
/// left beside the folder); after SIGKILL, which no handler sees, the next command into the
/// folder removes the stale stage.
#[cfg(unix)]
#[test]
fn a_signal_removes_the_commands_temporaries_and_the_next_command_the_stale_ones() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let stage = dir.path().join(".poromix-tmp-run");
    let start = || {
        let child = std::process::Command::new(BIN)
            .args(["run", "static-ic1-kg1-csat", "--out"])
            .arg(&out)
            .args(["--set", "time.end_days=3000"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        while !stage.join("probe.csv").exists() {
            assert!(t0.elapsed().as_secs() < 60, "no stage appeared");
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        std::thread::sleep(std::time::Duration::from_millis(300));
        child
    };
    let temporaries = || -> Vec<String> {
        names(dir.path())
            .into_iter()
            .filter(|n| n.starts_with(".poromix-tmp") || n.starts_with(".poromix-old"))
            .collect()
    };
    for (sig, number) in [("TERM", 15), ("INT", 2), ("HUP", 1)] {
        let mut child = start();
        let kill = std::process::Command::new("kill")
            .args([format!("-{sig}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(number), "SIG{sig}: {status:?}");
        assert_eq!(temporaries(), Vec::<String>::new(), "SIG{sig}");
        assert!(!out.exists(), "SIG{sig}");
    }
    let mut child = start();
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(temporaries(), [".poromix-tmp-run"]);
    run_fast(&out);
    assert_eq!(temporaries(), Vec::<String>::new());
    assert_eq!(
        names(&out),
        [
            "datapackage.json",
            "fields.csv",
            "probe.csv",
            "summary.json"
        ]
    );
}

/// A run, a sweep or a study into a folder another command holds exits 3 and says so; a
/// lock planted as a link is not followed.
#[test]
fn a_command_into_a_locked_folder_exits_3() {
    use poromix::artifacts::lock::Lock;
    let refused = |args: &[&str], out: &Path, needle: &str| {
        poromix()
            .args(args)
            .arg("--out")
            .arg(out)
            .args(FAST)
            .assert()
            .code(3)
            .stderr(predicate::str::contains(needle));
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let held = Lock::beside(&out).unwrap();
    let busy = "another poromix command is writing into";
    let run = ["run", "static-ic1-kg1-csat"];
    refused(&run, &out, busy);
    drop(held);
    let sweep = dir.path().join("sweep");
    let _held = Lock::inside(&sweep).unwrap();
    refused(
        &["sweep", "static-ic1-kg1-csat", "--vary", "cells.k_g=1e-7"],
        &sweep,
        busy,
    );
    // `reproduce` and `steady` swap their folder as a whole, so their lock is beside it.
    for (args, name) in [
        (&["reproduce"][..], "rep"),
        (&["steady", "static-ic1-kg1-csat"][..], "st"),
    ] {
        let out = dir.path().join(name);
        let _held = Lock::beside(&out).unwrap();
        refused(args, &out, busy);
    }
    let study = [
        "sensitivity",
        "static-ic1-kg1-csat",
        "--vary",
        "cells.k_g=1e-7:1e-5",
    ];
    refused(&[&study[..], &["--samples", "2"]].concat(), &sweep, busy);
    #[cfg(unix)]
    {
        let precious = dir.path().join("precious");
        std::fs::write(&precious, "keep").unwrap();
        std::os::unix::fs::symlink(&precious, dir.path().join(".planted.poromix-lock")).unwrap();
        refused(&run, &dir.path().join("planted"), "symbolic link");
        assert_eq!(std::fs::read_to_string(&precious).unwrap(), "keep");
    }
}

/// An `--out` that is a link to a folder is the user's choice and is followed; a run over
/// an old folder keeps the user's other files in it.
#[cfg(unix)]
#[test]
fn an_out_that_is_a_link_is_followed_and_other_files_are_kept() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real");
    std::fs::create_dir(&real).unwrap();
    std::fs::write(real.join("notes.txt"), "mine").unwrap();
    let link = dir.path().join("link");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    run_fast(&link);
    run_fast(&link);
    assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
    assert_eq!(
        names(&real),
        [
            "datapackage.json",
            "fields.csv",
            "notes.txt",
            "probe.csv",
            "summary.json"
        ]
    );
    assert_eq!(
        std::fs::read_to_string(real.join("notes.txt")).unwrap(),
        "mine"
    );
}

/// A job line of `--emit-jobs` is one line whatever the paths hold (a newline in `--out`
/// or in the preset's path), and a shell runs it as printed.
#[test]
fn emit_jobs_lines_are_one_shell_line_whatever_the_paths_hold() {
    let dir = tempfile::tempdir().unwrap();
    let preset = short_preset(dir.path(), "p\nq.toml", "evil");
    let out = dir.path().join("a\nb");
    let o = poromix()
        .args([
            "sweep",
            &preset,
            "--vary",
            "cells.k_g=1e-7,1e-5",
            "--emit-jobs",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    let job = lines[0].strip_prefix("poromix ").unwrap();
    let ran = std::process::Command::new("bash")
        .args(["-c", &format!("'{BIN}' {job}")])
        .output()
        .unwrap();
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    assert!(
        out.join("000_cells.k_g=1e-7")
            .join("summary.json")
            .is_file()
    );
    let o = poromix()
        .args([
            "sensitivity",
            &preset,
            "--vary",
            "cells.k_g=1e-7:1e-5",
            "--samples",
            "2",
        ])
        .args(["--emit-jobs", "2", "--out"])
        .arg(dir.path().join("s\nt"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8(o.stdout).unwrap().lines().count(), 2);
}

/// `converge` prints a preset name's newline and tab escaped, not raw.
#[test]
fn converge_prints_no_raw_control_characters_of_a_preset_name() {
    let dir = tempfile::tempdir().unwrap();
    let preset = short_preset(dir.path(), "p.toml", "a\\nb\\tc");
    let o = poromix()
        .args(["converge", &preset, "--days", "0.125"])
        .output()
        .unwrap();
    let text = String::from_utf8(o.stdout).unwrap();
    let first = text.lines().next().unwrap();
    assert!(first.starts_with("converge a\\nb\\tc over"), "{text}");
    assert!(!text.contains('\t'), "{text}");
}

/// `reproduce` exits 3, as every command does, on an output it cannot write.
#[test]
fn reproduce_exits_3_on_an_output_it_cannot_write() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("afile");
    std::fs::write(&file, "x").unwrap();
    poromix()
        .args(["reproduce", "--out"])
        .arg(file.join("rep"))
        .args(["--set", "time.end_days=0.25", "--set", "domain.elements=8"])
        .assert()
        .code(3)
        .stderr(predicate::str::contains("cannot write to"));
}

/// The explorer's `s` never overwrites an earlier save of the same name and step, and a
/// save into a folder another explorer is saving into is refused with a message.
#[test]
fn explorer_saves_never_overwrite_and_refuse_a_folder_in_use() {
    use poromix::explorer::event::{SimCommand, SimEvent};
    use poromix::explorer::worker::Worker;
    let dir = tempfile::tempdir().unwrap();
    let mut p = poromix::presets::builtin("static-ic1-kg1-csat")
        .unwrap()
        .params;
    p.domain.elements = 8;
    let mut w = Worker::new(p, true, poromix::explorer::event::Speed::Max).unwrap();
    let save = |w: &mut Worker| -> Result<String, poromix::explorer::event::Failure> {
        w.handle(SimCommand::SaveRun {
            out_dir: dir.path().to_path_buf(),
            stem: "x".into(),
            preset: "static-ic1-kg1-csat".into(),
            overrides: Vec::new(),
        });
        w.take_events()
            .into_iter()
            .find_map(|e| match e {
                SimEvent::Saved(r) => Some(r),
                _ => None,
            })
            .unwrap()
    };
    let first = save(&mut w).unwrap();
    assert!(first.ends_with("x-step0"), "{first}");
    let second = save(&mut w).unwrap();
    assert!(second.ends_with("x-step0-2"), "{second}");
    let _busy = poromix::artifacts::lock::Lock::beside(&dir.path().join("x-step0-3")).unwrap();
    let refused = save(&mut w).unwrap_err().to_string();
    assert!(
        refused.contains("another poromix command is writing into"),
        "{refused}"
    );
    assert_eq!(
        names(&dir.path().join("x-step0")),
        [
            "datapackage.json",
            "fields.csv",
            "probe.csv",
            "summary.json"
        ]
    );
}

/// A run's set is committed by exchanging its folder, so `--out .` (the folder the command
/// runs in) is refused with exit 3 and what to give instead, and nothing in it is touched;
/// a subfolder works.
#[test]
fn a_run_into_the_folder_it_runs_in_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
    poromix()
        .current_dir(dir.path())
        .args([
            "run",
            "static-ic1-kg1-csat",
            "--set",
            "time.end_days=0.25",
            "--out",
            ".",
        ])
        .assert()
        .code(3)
        .stderr(predicate::str::contains(
            "is the folder this command runs in",
        ))
        .stderr(predicate::str::contains("give --out a folder of its own"));
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["notes.txt"]);
    poromix()
        .current_dir(dir.path())
        .args([
            "run",
            "static-ic1-kg1-csat",
            "--set",
            "time.end_days=0.25",
            "--out",
            "run",
        ])
        .assert()
        .success();
    assert!(dir.path().join("run/summary.json").is_file());
}

/// Every command that writes exits 3 when its output cannot be written (here: a folder
/// below a plain file), with the path in its one line of error.
#[test]
fn every_command_exits_3_on_an_output_it_cannot_write() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("plain-file");
    std::fs::write(&file, "not a folder").unwrap();
    let under = file.join("out");
    let under = under.to_str().unwrap();
    let fast = ["--set", "time.end_days=0.25", "--set", "domain.elements=10"];
    let commands: [Vec<&str>; 6] = [
        vec!["run", "static-ic1-kg1-csat", "--out", under],
        vec![
            "sweep",
            "static-ic1-kg1-csat",
            "--vary",
            "cells.k_g=1e-7",
            "--out",
            under,
        ],
        vec![
            "sensitivity",
            "static-ic1-kg1-csat",
            "--vary",
            "cells.k_g=1e-7:1e-6:log",
            "--method",
            "morris",
            "--samples",
            "2",
            "--out",
            under,
        ],
        vec!["reproduce", "--out", under],
        vec!["steady", "static-ic1-kg1-csat", "--out", under],
        vec!["snapshot", "static-ic1-kg1-csat", "--day", "0", "--out"],
    ];
    let svg = format!("{under}.svg");
    for mut args in commands {
        if args[0] == "snapshot" {
            args.push(&svg);
        } else if args[0] != "steady" {
            args.extend(fast);
        }
        let out = poromix().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{args:?}: {stderr}");
        assert!(stderr.contains("plain-file"), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// Every command's `--help` has a one-line description in the root help and two or three
/// examples, each a `poromix` command line.
#[test]
fn every_command_has_a_short_description_and_examples() {
    use clap::CommandFactory as _;
    let root = poromix::cli::Cli::command();
    let help = poromix().arg("--help").output().unwrap();
    let help = String::from_utf8(help.stdout).unwrap();
    for sub in root.get_subcommands() {
        let name = sub.get_name();
        let about = sub.get_about().map(|a| a.to_string()).unwrap_or_default();
        assert!(
            !about.is_empty() && !about.contains('\n'),
            "{name}: {about:?}"
        );
        assert!(
            help.contains(&format!("  {name}")),
            "root help lacks {name}:\n{help}"
        );
        let after = sub
            .get_after_help()
            .map(|a| a.to_string())
            .unwrap_or_default();
        let examples = after
            .lines()
            .filter(|l| l.trim_start().starts_with("poromix"))
            .count();
        assert!(
            after.starts_with("Examples:") && (2..=3).contains(&examples),
            "{name}: {after:?}"
        );
        let out = poromix().args([name, "--help"]).output().unwrap();
        assert!(out.status.success(), "{name} --help");
        assert!(String::from_utf8_lossy(&out.stdout).contains("Examples:"));
    }
}

/// `completions` prints a script each shell accepts the start of.
#[test]
fn completions_print_a_script_for_each_shell() {
    for (shell, needle) in [
        ("bash", "complete -F _poromix"),
        ("zsh", "#compdef poromix"),
        ("fish", "complete -c poromix"),
    ] {
        let out = poromix().args(["completions", shell]).output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{shell}");
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(
            text.contains(needle),
            "{shell}: {}",
            &text[..text.len().min(300)]
        );
        assert!(text.contains("sensitivity"), "{shell}");
    }
    poromix().args(["completions", "tcsh"]).assert().code(2);
}

/// `poromix` alone opens the explorer exactly as `poromix explore` does (the same flags'
/// defaults, `--fps` among them).
#[test]
fn the_bare_command_is_explore_with_its_defaults() {
    use clap::Parser as _;
    let parsed = poromix::cli::Cli::try_parse_from(["poromix", "explore"]).unwrap();
    let Some(poromix::cli::Command::Explore(args)) = parsed.command else {
        unreachable!("parsed as explore")
    };
    assert_eq!(
        format!("{args:?}"),
        format!("{:?}", poromix::cli::explore::ExploreArgs::default())
    );
    assert_eq!(args.fps, poromix::explorer::DEFAULT_FPS);
}

/// `snapshot --figure` draws a clean figure: the preset and the time as its title, the
/// panels, and none of the session's internals (key bar, run state, speed, step,
/// iterations); the same picture without it has them.
#[test]
fn a_figure_has_a_title_and_panels_but_no_session_internals() {
    let dir = tempfile::tempdir().unwrap();
    let draw = |figure: bool| {
        let out = dir.path().join(format!("f{figure}.txt"));
        let mut cmd = poromix();
        cmd.args([
            "snapshot",
            "static-ic1-kg2-csat",
            "--day",
            "2",
            "--size",
            "150x36",
        ])
        .args(["--set", "domain.elements=20", "--set", "cells.k_g=2e-6"])
        .arg("--out")
        .arg(&out);
        if figure {
            cmd.arg("--figure");
        }
        cmd.assert().success();
        std::fs::read_to_string(out).unwrap()
    };
    let (plain, figure) = (draw(false), draw(true));
    for internal in [
        "step ",
        "iterations ",
        "steps/s",
        "q quit",
        "poromix │",
        "paused",
    ] {
        assert!(plain.contains(internal), "{internal}:\n{plain}");
        assert!(!figure.contains(internal), "{internal}:\n{figure}");
    }
    for title in [
        "static-ic1-kg2-csat (what-if)",
        "t = 2.00 / 30 days",
        "k_g 1.000e-5 → 2.000e-6 1/s",
        "φ_n",
    ] {
        assert!(figure.contains(title), "{title}:\n{figure}");
    }
}

/// `snapshot --lesson NAME --scene K`: the scene's preset, view, field, day and caption,
/// headless; its bad input is an error with exit 2.
#[test]
fn snapshot_draws_a_lesson_scene_and_refuses_a_scene_it_does_not_have() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene.txt");
    poromix()
        .args(["snapshot", "--lesson", "isotropy-front", "--scene", "2"])
        .args(["--size", "120x36", "--set", "domain.elements=20"])
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--set or --at with --lesson: the lesson isotropy-front sets each scene's values itself",
        ));
    poromix()
        .args(["snapshot", "--lesson", "isotropy-front", "--scene", "2"])
        .args(["--size", "120x36", "--at", "3:cells.k_g=1e-6"])
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--set or --at with --lesson"));
    poromix()
        .args(["snapshot", "--lesson", "isotropy-front", "--scene", "2"])
        .args(["--size", "120x36", "--figure"])
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("at day 6.00"));
    let screen = std::fs::read_to_string(&out).unwrap();
    assert!(
        screen
            .contains("The isotropy front (static culture) · scene 2/7 · Cells spread and divide")
            && screen.contains("φ_n(x, t)")
            && screen.contains("Proliferating cells divide while oxygen is plentiful")
            && !screen.contains("PgDn next")
            && !screen.contains("h: next field"),
        "{screen}"
    );
    poromix()
        .args(["snapshot", "--lesson", "isotropy-front", "--scene", "9"])
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--scene 9: out of range (allowed: 1 ..= 7, the scenes of isotropy-front)",
        ));
    poromix()
        .args(["snapshot", "--lesson", "isotropy-front"])
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "title = \"x\"\n[[scene]]\npreset = \"default\"\nday = 31\ncaption = \"c\"\n",
    )
    .unwrap();
    poromix()
        .args(["snapshot", "--scene", "1", "--lesson"])
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{}:4:7: `scene.1.day`: 31 is out of range (allowed: 0 ..= time.end_days = 30)",
            bad.display()
        )));
}

/// `snapshot A --compare B`: two heatmaps, both runs in the strips.
#[test]
fn snapshot_draws_two_runs_compared() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("two.txt");
    poromix()
        .args([
            "snapshot",
            "perfused-ic1-kg2-csat",
            "--compare",
            "static-ic1-kg2-csat",
        ])
        .args([
            "--day",
            "2",
            "--size",
            "120x40",
            "--set",
            "domain.elements=20",
        ])
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let screen = std::fs::read_to_string(&out).unwrap();
    assert!(
        screen.contains("A: perfused-ic1-kg2-csat")
            && screen.contains("B: static-ic1-kg2-csat (N 100 → 20)")
            && screen.contains("╌╌ B")
            && screen.contains("domain.elements=20 apply to A and B"),
        "{screen}"
    );
    poromix()
        .args([
            "snapshot",
            "default",
            "--compare",
            "no-such-preset",
            "--out",
        ])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no-such-preset"));
}

/// `check --lesson` runs each scene and prints one line per statement with its verdict and
/// numbers: exit 0 when all hold, 1 when one is false (its line shows the measured values),
/// 2 for a lesson that cannot be read.
#[test]
fn check_lesson_judges_each_statement_and_exits_by_its_verdicts() {
    let out = poromix()
        .args(["check", "--lesson", "isotropy-front"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(
        stdout.contains("scene 3 · What strains the tissue"),
        "{stdout}"
    );
    assert!(
        stdout.contains(
            "  true   r/(g*(φ_v + φ_q + φ_ECM)) at its largest over X stays in [2.17, 2.18] from day 1 to day 9: "
        ),
        "{stdout}"
    );
    assert!(!stdout.contains("FALSE"), "{stdout}");
    let dir = tempfile::tempdir().unwrap();
    // The old caption's "matrix production stops" at day 12, said of the probe: false, as
    // φ_ECM there still rises to day 13.
    let lesson = write(
        dir.path(),
        "false.toml",
        "title = \"t\"\n[[scene]]\ntitle = \"front\"\npreset = \"static-ic1-kg2-csat\"\nday = 13\ncaption = \"Matrix production stops.\"\n\n[[scene.expect]]\nwhat = \"phi_ecm\"\nwhere = \"probe\"\nfrom_day = 12\nto_day = 13\nis = \"falling\"\n",
    );
    let out = poromix()
        .args(["check", "--lesson", &lesson])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let line = stdout
        .lines()
        .find(|l| l.contains("FALSE"))
        .unwrap_or_default();
    assert!(
        line.starts_with("  FALSE  φ_ECM at the probe (X = L/2) falls from day 12 to day 13: 0.04823 → 0.05004: it does not fall"),
        "{stdout}"
    );
    assert!(
        stdout.ends_with("# 1 statements: 0 true, 1 false\n"),
        "{stdout}"
    );
    let bad = write(
        dir.path(),
        "bad.toml",
        "title = \"t\"\n[[scene]]\npreset = \"static-ic1-kg2-csat\"\nday = 3\ncaption = \"c\"\n[[scene.expect]]\nwhat = \"phi_n\"\nwhere = \"middle\"\nfrom_day = 0\nto_day = 3\nis = \"rising\"\n",
    );
    bad_input(
        &["check", "--lesson", &bad],
        &[
            "bad.toml:8:9: `scene.1.expect.1.where`: \"middle\" is not a place (allowed: \"probe\", \"wall\", \"fluid\", \"max\", \"min\", \"mean\", or a reference position X in cm",
        ],
    );
    bad_input(
        &[
            "check",
            "--lesson",
            "isotropy-front",
            "--set",
            "cells.k_g=1e-6",
        ],
        &["--set or --at with --lesson"],
    );
}

/// A lesson's scenes bring their own compared runs: `explore --lesson … --compare` is
/// refused (exit 2), as `snapshot` refuses it.
#[test]
fn explore_refuses_compare_with_a_lesson() {
    let out = poromix()
        .args([
            "explore",
            "--lesson",
            "isotropy-front",
            "--compare",
            "default",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("'--lesson <NAME|FILE>' cannot be used with '--compare <PRESET|FILE>'"),
        "{stderr}"
    );
}

/// `snapshot --open` draws the screen a share string describes: the same text as the
/// snapshot of the same preset, changes, day, field and view; and the same string gives
/// the same picture twice.
#[test]
fn snapshot_open_draws_the_screen_of_a_share_string() {
    use poromix::explorer::app::{App, Options, View};
    use poromix::explorer::share;
    use poromix::sim::Field;
    let mut app = App::new(
        poromix::presets::builtin("static-ic1-kg2-csat").unwrap(),
        Options::default(),
    );
    app.params.cells.k_g = 2e-6;
    app.field = Field::PhiN;
    app.view = View::Profiles;
    let mut s = app.share(false);
    s.t = Some(7.5);
    let text = share::encode(&s);
    assert!(text.len() < 300, "{text}");
    let draw = |args: &[&str]| {
        let out = poromix()
            .args(["snapshot", "--size", "80x24", "--out", "-"])
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let opened = draw(&["--open", &text]);
    let by_hand = draw(&[
        "static-ic1-kg2-csat",
        "--set",
        "cells.k_g=2e-6",
        "--day",
        "7.5",
        "--field",
        "phi_n",
        "--profiles",
    ]);
    assert_eq!(opened, by_hand);
    assert!(opened.contains("t = 7.50 / 30 days"), "{opened}");
    assert_eq!(draw(&["--open", &text]), opened);
}

/// A damaged share string, one of another version and one whose builtin has changed are
/// refused with exit 2 and the reason, by `snapshot --open` and `explore --open` alike
/// (before the terminal is touched).
#[test]
fn damaged_share_strings_are_refused_with_exit_2() {
    let good = {
        use poromix::explorer::app::{App, Options};
        let app = App::new(
            poromix::presets::builtin("static-ic1-kg2-csat").unwrap(),
            Options::default(),
        );
        poromix::explorer::share::encode(&app.share(false))
    };
    let mut truncated = good.clone();
    truncated.truncate(good.len() - 5);
    let mut changed = good.clone().into_bytes();
    let k = changed.len() / 2;
    changed[k] = if changed[k] == b'A' { b'B' } else { b'A' };
    let changed = String::from_utf8(changed).unwrap();
    for (bad, says) in [
        ("hello", "not a share string"),
        ("pmx9:AAAA", "format version 9"),
        ("pmx1:***", "damaged"),
        (truncated.as_str(), "share string"),
        (changed.as_str(), "share string"),
    ] {
        for cmd in [
            vec!["snapshot", "--open", bad, "--out", "-"],
            vec!["explore", "--open", bad],
        ] {
            poromix().args(&cmd).assert().code(2).stderr(
                predicate::str::contains("--open: share string")
                    .and(predicate::str::contains(says)),
            );
        }
    }
}
