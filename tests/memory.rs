//! A run's memory is flat in its length: the peak of the bytes it holds, counted by an
//! allocator that keeps a tally per thread, is the same for 100 days and for 400; and a
//! protocol's work per time step is constant: the allocations of a run grow with its
//! protocol's steps in proportion, not with their square. The allocator is the global one of
//! this test binary, which holds nothing else (no other test runs under it); its tallies are
//! per thread all the same, so the harness's own threads do not count.

use poromix::study::runner::{self, RunOptions};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting the bytes live on each thread and their peak.
struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count(delta: isize) {
    if delta > 0 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    }
    // try_with: a thread's last frees can come after its locals are gone.
    let _ = LIVE.try_with(|l| {
        let now = l.get() + delta;
        l.set(now);
        let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
    });
}

// SAFETY: every call forwards to the system allocator unchanged; only tallies are added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(layout.size() as isize);
        // SAFETY: the caller's contract is passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        count(-(layout.size() as isize));
        // SAFETY: the caller's contract is passed on.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count(new_size as isize - layout.size() as isize);
        // SAFETY: the caller's contract is passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The peak of bytes held above the start while `run` runs `end_days` of a 10-element
/// preset into a folder without the history, as `poromix run` does.
fn peak_bytes(end_days: f64) -> isize {
    let dir = tempfile::tempdir().unwrap();
    let mut p = poromix::presets::builtin("static-ic1-kg2-csat")
        .unwrap()
        .params;
    p.domain.elements = 10;
    p.time.end_days = end_days;
    let opts = RunOptions {
        files: Some(dir.path().join("run")),
        history: false,
        ..RunOptions::default()
    };
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    let outcome = runner::execute("static-ic1-kg2-csat", p, &opts).unwrap();
    assert!(outcome.completed());
    let peak = PEAK.with(Cell::get) - base;
    drop(outcome);
    peak
}

#[test]
fn a_runs_memory_does_not_grow_with_its_length() {
    // Both runs fill the CSV buffer (1 MB, drained to the files when full) many times.
    let short = peak_bytes(100.0);
    let long = peak_bytes(400.0);
    // 7 200 more steps: the 8 bytes a step that a per-step list of iteration counts
    // would keep (58 kB, 96 kB with its doubling) are well above this margin.
    assert!(
        long - short < 16 * 1024,
        "peak {short} B for 100 days, {long} B for 400 days"
    );
}

/// The allocations of running (not setting up) 2 days at Δt = 0.005 h (9 600 steps) on 20
/// elements with a protocol of `steps` steps, each changing k_g.
fn allocations_of_a_run(steps: usize) -> u64 {
    let mut p = poromix::Params::default();
    p.domain.elements = 20;
    p.time.end_days = 2.0;
    p.time.dt_hours = 0.005;
    for i in 0..steps {
        let k_g = if i % 2 == 0 { 2e-6 } else { 1e-6 };
        p.protocol.push(poromix::model::params::ProtocolStep {
            day: 2.0 * i as f64 / steps as f64,
            set: [("cells.k_g".to_string(), toml::Value::Float(k_g))]
                .into_iter()
                .collect(),
        });
    }
    let mut sim = poromix::Simulation::new(p).unwrap();
    let before = ALLOCATIONS.with(Cell::get);
    sim.run_to_end().unwrap();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn a_protocols_work_per_time_step_is_constant() {
    let plain = allocations_of_a_run(0);
    let (a, b) = (allocations_of_a_run(1250), allocations_of_a_run(5000));
    // 4× the steps: at most 5× the protocol's allocations (a copy of the protocol at each
    // step applied made it 16×).
    let (da, db) = (a.saturating_sub(plain), b.saturating_sub(plain));
    assert!(
        db <= 5 * da.max(1),
        "allocations: {plain} plain, {a} with 1 250 steps, {b} with 5 000"
    );
}
