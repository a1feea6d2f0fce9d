//! Culture protocols (parameters that change during a run): a no-op step changes no bit, a
//! run equals the plain one before its first step, the static-then-perfused protocol does
//! what the model says, and the same protocol given in a preset, with `--at` and live in the
//! explorer writes the same probe.csv.

use crate::common::{poromix, scenario};
use poromix::model::protocol::ProtocolStep;
use poromix::{Params, Simulation, Snapshot};

/// Static culture, then the paper's perfusion (T_b = 100 mPa, V_b = 50 µm/s) from day 7.
const STATIC_THEN_PERFUSED: &str = r#"name = "static-then-perfused"
description = "Static culture (static-ic1-kg2-csat) for 7 days, then perfused (T_b = 100 mPa, V_b = 50 um/s)"

[[protocol]]
day = 7
set = { "culture.traction" = 1.0, "culture.inflow_velocity" = 5e-3 }
"#;

fn step(day: f64, set: &[(&str, f64)]) -> ProtocolStep {
    ProtocolStep {
        day,
        set: set
            .iter()
            .map(|(k, v)| (k.to_string(), toml::Value::Float(*v)))
            .collect(),
    }
}

fn with_protocol(mut p: Params, steps: Vec<ProtocolStep>) -> Params {
    p.protocol = steps;
    p
}

/// Every snapshot of a run to `days`, without the record of protocol changes (so two runs
/// compare on their fields alone).
fn snapshots(p: Params, days: f64) -> Vec<Snapshot> {
    let mut sim = Simulation::new(p).unwrap();
    let mut out = vec![sim.snapshot()];
    sim.run_until(days, |s, _| {
        let mut snap = s.snapshot();
        snap.changes.clear();
        out.push(snap);
    })
    .unwrap();
    out
}

fn assert_same_bits(a: &[Snapshot], b: &[Snapshot], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: step counts");
    for (x, y) in a.iter().zip(b) {
        // Snapshot's f64 fields compared as bits (PartialEq would also pass -0 == 0).
        let bits = |s: &Snapshot| {
            let mut v: Vec<u64> = [&s.u, &s.p, &s.c, &s.r, &s.phi_fl, &s.anisotropic_days]
                .iter()
                .flat_map(|f| f.iter().map(|x| x.to_bits()))
                .collect();
            v.extend(s.phi.iter().flatten().map(|x| x.to_bits()));
            v.push(s.t_days.to_bits());
            v
        };
        assert!(
            bits(x) == bits(y) && x.xi == y.xi,
            "{what}: differs at day {}",
            x.t_days
        );
    }
}

#[test]
fn a_step_that_changes_nothing_leaves_every_bit_as_without_it() {
    let base = scenario("static-ic1-kg2-csat");
    // T_b is 0 already, k_g is already 1e-5: the step sets both to what they are.
    let noop = with_protocol(
        base.clone(),
        vec![step(
            3.0,
            &[("culture.traction", 0.0), ("cells.k_g", base.cells.k_g)],
        )],
    );
    assert_same_bits(
        &snapshots(base, 8.0),
        &snapshots(noop.clone(), 8.0),
        "no-op",
    );
    // It is recorded as applied, and as having changed nothing.
    let mut sim = Simulation::new(noop).unwrap();
    sim.run_until(4.0, |_, _| {}).unwrap();
    let applied = sim.applied_changes();
    assert_eq!(applied.len(), 1);
    assert!(!applied[0].changed);
    assert_eq!((applied[0].step, applied[0].t_days), (72, 3.0));
}

#[test]
fn before_its_first_step_a_protocol_run_is_the_plain_run_bit_for_bit() {
    let base = scenario("static-ic1-kg2-csat");
    let protocol = with_protocol(
        base.clone(),
        vec![step(
            7.0,
            &[("culture.traction", 1.0), ("culture.inflow_velocity", 5e-3)],
        )],
    );
    let plain = snapshots(base, 7.0);
    let stepped = snapshots(protocol.clone(), 7.5);
    // Day 7 itself (step 168) is the last state of the old parameters.
    assert_eq!(plain.last().unwrap().step, 168);
    assert_same_bits(&plain, &stepped[..plain.len()], "before day 7");
    assert_ne!(
        plain.last().unwrap().p,
        stepped[plain.len()].p,
        "the load step moves p"
    );
    // The snapshot of the first step after the change says what changed, and when.
    let mut sim = Simulation::new(protocol).unwrap();
    let mut seen = Vec::new();
    sim.run_until(7.1, |s, _| {
        let snap = s.snapshot();
        if !snap.changes.is_empty() {
            seen.push((snap.step, snap.changes));
        }
    })
    .unwrap();
    assert_eq!(seen.len(), 1);
    let (step, changes) = &seen[0];
    assert_eq!(*step, 169);
    assert_eq!(changes[0].t_days, 7.0);
    assert_eq!(
        changes[0].keys,
        ["culture.inflow_velocity", "culture.traction"]
    );
}

#[test]
fn a_step_is_applied_at_the_first_step_boundary_at_or_after_its_day() {
    // Δt = 1 h: a step due at day 7.01 (7 d 0.24 h) applies at 7 d 1 h, after step 169.
    let base = scenario("static-ic1-kg2-csat");
    let p = with_protocol(base, vec![step(7.01, &[("cells.k_g", 1e-6)])]);
    let mut sim = Simulation::new(p.clone()).unwrap();
    sim.run_until(8.0, |_, _| {}).unwrap();
    let a = &sim.applied_changes()[0];
    assert_eq!(a.step, 169);
    assert_eq!(a.t_days, 169.0 / 24.0);
    // `check` says the same before the run.
    assert_eq!(
        poromix::model::protocol::boundaries(&p),
        vec![(169.0 / 24.0, 169)]
    );
}

#[test]
fn a_new_time_step_starts_a_new_grid_at_its_boundary_and_still_lands_on_the_end() {
    let mut base = scenario("static-ic1-kg1-csat");
    base.time.end_days = 3.0;
    // Δt 1 h to day 1, then 0.5 h, then 2 h from day 2.25.
    let p = with_protocol(
        base,
        vec![
            step(1.0, &[("time.dt_hours", 0.5)]),
            step(2.25, &[("time.dt_hours", 2.0)]),
        ],
    );
    let mut sim = Simulation::new(p.clone()).unwrap();
    let mut times = vec![0.0];
    sim.run_to_end_with(|s| times.push(s.time_days() * 24.0))
        .unwrap();
    let hours: Vec<f64> = (0..=24)
        .map(f64::from)
        .chain((1..=60).map(|k| 24.0 + 0.5 * f64::from(k)))
        .chain((1..=9).map(|k| 54.0 + 2.0 * f64::from(k)))
        .collect();
    assert_eq!(times.len(), hours.len(), "{times:?}");
    for (t, h) in times.iter().zip(&hours) {
        assert!((t - h).abs() < 1e-9, "{t} h, expected {h} h");
    }
    assert_eq!(sim.time_days(), 3.0);
    assert!(sim.is_finished());
    assert_eq!(sim.total_steps(), 24 + 60 + 9);
    let at: Vec<u64> = sim.applied_changes().iter().map(|a| a.step).collect();
    assert_eq!(at, [24, 84]);
    assert_eq!(
        poromix::model::protocol::boundaries(&p)
            .iter()
            .map(|b| b.1)
            .collect::<Vec<_>>(),
        at
    );
}

/// The node fields of `fields.csv` at time `t_days` (rows of x, in order).
fn field_rows(csv: &str, t_days: f64) -> Vec<Vec<String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let t = header.iter().position(|h| *h == "t_days").unwrap();
    lines
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
        .filter(|r| (r[t].parse::<f64>().unwrap() - t_days).abs() < 1e-9)
        .collect()
}

#[test]
fn static_then_perfused_at_day_7_turns_every_node_anisotropic_within_a_day_and_the_o2_falls() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("static-then-perfused.toml");
    std::fs::write(&preset, STATIC_THEN_PERFUSED).unwrap();
    let out = dir.path().join("run");
    poromix()
        .args(["run", preset.to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--field-every-hours", "1"])
        .assert()
        .success();
    let fields = std::fs::read_to_string(out.join("fields.csv")).unwrap();
    let header: Vec<&str> = fields.lines().next().unwrap().split(',').collect();
    let (xi, c) = (
        header.iter().position(|h| *h == "xi").unwrap(),
        header.iter().position(|h| *h == "c").unwrap(),
    );
    let anisotropic = |t: f64| {
        let rows = field_rows(&fields, t);
        assert!(!rows.is_empty(), "no fields at day {t}");
        rows.iter().filter(|r| r[xi] == "0").count() as f64 / rows.len() as f64
    };
    // Static culture: isotropic everywhere until day 7.
    assert_eq!(anisotropic(7.0), 0.0);
    // Perfused: the whole construct anisotropic before day 8.
    let first_all = (169..=192)
        .map(|h| f64::from(h) / 24.0)
        .find(|&t| anisotropic(t) == 1.0)
        .expect("every node anisotropic within a day of day 7");
    assert!(first_all <= 8.0, "{first_all}");
    // And it stays so, while the O₂ at the wall (x = 0, the first row; c = c_ext is held
    // at x = L) keeps falling, to 0.59 of c_ext by day 30.
    let c_ext = scenario("static-ic1-kg2-csat").culture.c_ext;
    let wall_c = |t: f64| {
        let rows = field_rows(&fields, t);
        rows[0][c].parse::<f64>().unwrap() / c_ext
    };
    let mut previous = wall_c(8.0);
    for day in 9..=30 {
        assert_eq!(anisotropic(f64::from(day)), 1.0, "day {day}");
        // Falling day by day, but for a pause near day 20 (+3e-4 from day 19 to 20).
        let now = wall_c(f64::from(day));
        assert!(now < previous + 1e-3, "day {day}: {now} after {previous}");
        previous = now;
    }
    assert!(
        (previous - 0.59).abs() < 0.01,
        "c/c_ext at the wall, day 30: {previous}"
    );
    // summary.json lists the step as applied.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let applied = &summary["protocol"];
    assert_eq!(applied.as_array().unwrap().len(), 1, "{applied}");
    assert_eq!(applied[0]["step"], 168);
    assert_eq!(applied[0]["t_days"], 7.0);
    assert_eq!(applied[0]["changed"], true);
}

#[test]
fn the_same_protocol_in_a_preset_and_with_at_writes_the_same_files() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("static-then-perfused.toml");
    std::fs::write(&preset, STATIC_THEN_PERFUSED).unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    poromix()
        .args(["run", preset.to_str().unwrap(), "--out"])
        .arg(&a)
        .assert()
        .success();
    poromix()
        .args([
            "run",
            "static-ic1-kg2-csat",
            "--at",
            "7:culture.traction=1.0",
            "--at",
            "7:culture.inflow_velocity=5e-3",
            "--out",
        ])
        .arg(&b)
        .assert()
        .success();
    for f in ["probe.csv", "fields.csv"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn the_command_line_takes_at_prints_the_protocol_and_refuses_bad_steps_with_exit_2() {
    // `check` says where each step applies; `--explain` marks the keys that may change.
    let out = poromix()
        .args([
            "check",
            "static-ic1-kg2-csat",
            "--at",
            "7.01:cells.k_g=1e-6",
            "--at",
            "7.01:cells.beta=2e-5",
        ])
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(
        text.contains("#   step 1: day 7.01 (applied at day 7.0417, after step 169): cells.beta = 0.00002, cells.k_g = 0.000001"),
        "{text}"
    );
    assert!(text.contains("[[protocol]]"), "{text}");
    let out = poromix()
        .args(["check", "default", "--explain"])
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let marked = |key: &str| {
        text.lines()
            .find(|l| l.contains(&format!("  {key}  ")))
            .unwrap()
            .ends_with("during a run")
    };
    assert!(marked("culture.traction") && marked("time.dt_hours"));
    assert!(!marked("domain.elements") && !marked("mechanics.kinematics"));
    // Bad steps: exit 2, one line naming the --at and the key.
    for (at, says) in [
        ("40:cells.k_g=1e-7", "`protocol.1.day` = 40"),
        ("7:domain.elements=20", "may not change during a run"),
        ("x:cells.k_g=1", "the day `x` is not a finite number"),
        ("7cells.k_g=1", "expected DAY:KEY=VALUE"),
        ("7:cells.k_g=-1", ">= 0"),
        ("7:cells.kg=1", "did you mean `cells.k_g`"),
    ] {
        let out = poromix()
            .args(["run", "default", "--at", at, "--out", "/nonexistent/never"])
            .assert()
            .code(2);
        let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        assert!(err.contains(says), "{at}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    for command in ["reproduce", "steady"] {
        let mut args = vec![command];
        if command == "steady" {
            args.push("default");
        }
        let out = poromix()
            .args(&args)
            .args(["--at", "7:cells.k_g=1e-6"])
            .assert()
            .code(2);
        let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        assert!(err.contains("does not take a protocol"), "{err}");
    }
}

#[test]
fn a_sweep_carries_the_at_into_every_run_and_its_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let out = poromix()
        .args([
            "sweep",
            "static-ic1-kg1-csat",
            "--set",
            "time.end_days=2",
            "--set",
            "domain.elements=10",
            "--at",
            "1:culture.traction=1.0",
            "--vary",
            "cells.k_g=1e-7,1e-6",
            "--emit-jobs",
            "--out",
        ])
        .arg(dir.path().join("sw"))
        .assert()
        .success();
    let jobs = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert_eq!(jobs.lines().count(), 2);
    assert!(
        jobs.lines()
            .all(|l| l.contains(" --at 1:culture.traction=1.0")),
        "{jobs}"
    );
    // Run as emitted: each run's summary has the step as applied.
    for line in jobs.lines() {
        let words: Vec<String> = shell_words(line);
        poromix().args(&words[1..]).assert().success();
        let at = words.iter().position(|w| w == "--out").unwrap();
        let folder = std::path::PathBuf::from(&words[at + 1]);
        let summary =
            poromix::artifacts::summary::Summary::read(&folder.join("summary.json")).unwrap();
        assert_eq!(summary.protocol.len(), 1);
        assert_eq!(summary.protocol[0].step, 24);
    }
    // `collect` takes the runs as the sweep's own (their overrides as planned).
    poromix()
        .arg("collect")
        .arg(dir.path().join("sw"))
        .assert()
        .success();
    let index = std::fs::read_to_string(dir.path().join("sw/index.csv")).unwrap();
    assert_eq!(index.lines().count(), 3, "{index}");
}

/// The words of a shell line as `sweep --emit-jobs` quotes them (single quotes only).
fn shell_words(line: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut quoted = false;
    for ch in line.chars() {
        match ch {
            '\'' => quoted = !quoted,
            ' ' if !quoted => {
                if !word.is_empty() {
                    words.push(std::mem::take(&mut word));
                }
            }
            c => word.push(c),
        }
    }
    if !word.is_empty() {
        words.push(word);
    }
    words
}

#[test]
fn snapshot_draws_a_protocol_run_with_its_mark_and_whole_ticks() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stp.txt");
    poromix()
        .args([
            "snapshot",
            "static-ic1-kg2-csat",
            "--at",
            "7:culture.traction=1.0",
            "--at",
            "7:culture.inflow_velocity=5e-3",
            "--day",
            "30",
            "--figure",
            "--size",
            "120x36",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("◆ day 7: T_b, V_b"), "{text}");
    assert!(
        text.contains("what-if: from day 7: T_b 0 → 0.1 Pa, V_b 0 → 50 µm/s"),
        "{text}"
    );
    // The ticks on both time axes.
    assert_eq!(text.matches('◆').count(), 3, "{text}");
    // The fractions' strips start at 0 (a tick too wide for its column is shortened, not
    // cut: `charts::tests`).
    assert!(text.contains(" 0┤"), "{text}");
    for line in text.lines() {
        for tick in line.split('┤').rev().skip(1) {
            let word = tick.rsplit(' ').next().unwrap_or("");
            assert!(!word.starts_with('.'), "a cut tick `{word}` in\n{line}");
        }
    }
}
