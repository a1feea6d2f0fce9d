//! The pool of a [`Plan`](poromix::study::plan::Plan): a small sweep, 8 runs of
//! `static-ic1-kg1-csat` over 3 days (k_g from 1e-7 to 1e-5), each writing its folder and
//! its row of `index.csv`, made
//!
//! - `plan`: by [`Sweep::run`], through the plan and its pool (rayon);
//! - `hand`: by the hand-written pool the plan replaced (each worker thread taking the next
//!   run from an atomic counter, results in order; kept here as the baseline), each run
//!   doing the same work (the run, its files, its row appended to the index).
//!
//! Both on the available cores, each in a fresh folder. Run with `cargo bench --bench sweep`
//! (the machine's speed drifts: run it more than once, and compare medians of the same
//! invocation).

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use poromix::artifacts::journal::Journal;
use poromix::artifacts::lock::Lock;
use poromix::artifacts::names::INDEX_CSV;
use poromix::presets;
use poromix::study::runner::{self, RunOptions};
use poromix::study::sweep::{self, Headline, PlannedRun, Sweep, SweepPlan, Vary};
use std::hint::black_box;
use std::path::Path;

const PRESET: &str = "static-ic1-kg1-csat";

/// The sweep: 8 values of k_g, 3 days each.
fn sweep() -> Sweep {
    let mut base = presets::builtin(PRESET).expect("builtin preset").params;
    base.time.end_days = 3.0;
    let varies = [Vary {
        key: "cells.k_g".into(),
        values: [
            "1e-7", "2e-7", "4e-7", "8e-7", "1.6e-6", "3.2e-6", "6.4e-6", "1e-5",
        ]
        .map(String::from)
        .to_vec(),
    }];
    let (mut folders, mut params) = (Vec::new(), Vec::new());
    for (i, combo) in sweep::combinations(&varies).iter().enumerate() {
        let mut p = base.clone();
        p.cells.k_g = combo[0].1.parse().expect("a number");
        folders.push(PlannedRun {
            folder: sweep::folder(i, combo),
            values: vec![combo[0].1.clone()],
            overrides: vec![format!("cells.k_g={}", combo[0].1)],
        });
        params.push(p);
    }
    Sweep {
        preset: PRESET.into(),
        target: PRESET.into(),
        plan: SweepPlan::new(
            PRESET,
            &base,
            6.0,
            &["cells.k_g".into()],
            &poromix::study::outcomes::OutcomeDays::default(),
            folders,
        ),
        params,
    }
}

/// The hand-written pool: `threads` scoped workers taking the next item from an atomic
/// counter; results in input order.
fn hand_map<T: Sync, R: Send>(items: &[T], threads: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.min(items.len()).max(1) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= items.len() {
                        break;
                    }
                    let r = f(&items[i]);
                    results.lock().expect("no worker panics")[i] = Some(r);
                }
            });
        }
    });
    results
        .into_inner()
        .expect("no worker panics")
        .into_iter()
        .flatten()
        .collect()
}

/// The sweep's runs through the hand-written pool, each as [`Sweep::run`] makes it.
fn by_hand(s: &Sweep, out: &Path, threads: usize) -> usize {
    let _lock = Lock::inside(out).expect("lock");
    let (journal, _) = Journal::open(&out.join(INDEX_CSV), &s.plan.journal()).expect("index");
    let runs: Vec<usize> = (0..s.params.len()).collect();
    hand_map(&runs, threads, |&i| {
        let run = &s.plan.folders[i];
        let dir = out.join(&run.folder);
        let opts = RunOptions {
            field_every_hours: s.plan.field_every_hours,
            files: Some(dir.clone()),
            history: false,
        };
        let mut o = runner::execute(&s.preset, s.params[i].clone(), &opts).expect("run");
        o.write(&dir, &s.target, &run.overrides).expect("files");
        let line = Headline::of(&o)
            .line(&run.folder, &run.values, &s.plan.study)
            .expect("row");
        journal.append(&line).expect("append");
        o.completed()
    })
    .into_iter()
    .filter(|&c| c)
    .count()
}

/// The sweep through its plan.
fn by_plan(s: &Sweep, out: &Path, threads: usize) -> usize {
    let lock = Lock::inside(out).expect("lock");
    let index = s.open(out, lock, threads).expect("index");
    let report = s.run(out, &index, |_, _| {}).expect("sweep");
    report.ran.iter().filter(|r| r.headline.completed).count()
}

fn pools(c: &mut Criterion) {
    let s = sweep();
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let mut g = c.benchmark_group("sweep_8_runs_3_days");
    g.sample_size(10);
    let fresh = || tempfile::tempdir().expect("temporary folder");
    g.bench_function("plan", |b| {
        b.iter_batched_ref(
            fresh,
            |dir| black_box(by_plan(&s, dir.path(), threads)),
            BatchSize::PerIteration,
        )
    });
    g.bench_function("hand", |b| {
        b.iter_batched_ref(
            fresh,
            |dir| black_box(by_hand(&s, dir.path(), threads)),
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group!(benches, pools);
criterion_main!(benches);
