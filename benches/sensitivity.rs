//! The cost of a sensitivity study against the cost of its runs: a Sobol study of 8
//! parameters with 256 base samples (2 560 runs of 30 days) on a static preset, timed
//! end to end through `poromix sensitivity` (its samples.csv, indices, charts and
//! report included), then the same 2 560 parameter sets run bare (`Simulation::run_to_end`,
//! no observer, no file) on the same threads. The goal: the study in half the time of the
//! engine issue 20 left (about 23 s on the development machine's good days), and a
//! study/bare ratio of at most 1.05.
//!
//! A timed benchmark (one study takes seconds, too long for criterion's samples):
//! `cargo bench --bench sensitivity` runs study and bare in turn, `POROMIX_BENCH_ROUNDS`
//! times (default 3; the machine's speed drifts, so each ratio is of a pair run back to
//! back), and prints every pair, the median times and the median ratio.
//! `POROMIX_BENCH_PRESET` picks another preset (default `static-ic1-kg1-csat`).

use clap::Parser;
use poromix::cli::{Cli, Command};
use poromix::stats::{Design, Method, parse_factor};
use std::time::Instant;

/// The 8 factors: k_g between the paper's k_g1 and k_g2, the other rates within a factor 2
/// of the paper's (uniform in log), the growth strain and the external O₂ (c_thr … c_sat)
/// uniform.
const VARY: [&str; 8] = [
    "cells.k_g=1e-7:1e-5:log",
    "cells.beta=5e-6:2e-5:log",
    "cells.tau_m=86400:345600:log",
    "cells.k_apo=1.9e-7:7.7e-7:log",
    "cells.k_qui=1.9e-7:7.7e-7:log",
    "cells.k_deg=3.9e-7:1.5e-6:log",
    "mechanics.g_star=2e-4:8e-4",
    "culture.c_ext=1.6e-6:6.4e-6",
];

fn main() {
    let preset =
        std::env::var("POROMIX_BENCH_PRESET").unwrap_or_else(|_| "static-ic1-kg1-csat".into());
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let out = tempfile::tempdir().expect("temporary folder");
    let dir = out.path().join("study");
    let mut argv = vec![
        "poromix".to_string(),
        "sensitivity".into(),
        preset.clone(),
        "--method".into(),
        "sobol".into(),
        "--samples".into(),
        "256".into(),
        "--out".into(),
        dir.to_string_lossy().into_owned(),
    ];
    for v in VARY {
        argv.push("--vary".into());
        argv.push(v.into());
    }
    let Ok(Cli {
        command: Some(Command::Sensitivity(args)),
    }) = Cli::try_parse_from(&argv)
    else {
        panic!("bad benchmark arguments");
    };
    let rounds: usize = std::env::var("POROMIX_BENCH_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(3);
    let base = poromix::presets::load(&preset).expect("preset").params;
    let design = Design {
        version: poromix::stats::DESIGN_VERSION,
        target: preset.clone(),
        preset: preset.clone(),
        sets: Vec::new(),
        factors: VARY
            .iter()
            .map(|v| parse_factor(v, &base).expect("factor"))
            .collect(),
        base,
        method: Method::Sobol,
        second_order: false,
        samples: 256,
        seed: 1,
        outcome_days: Vec::new(),
    };
    let points = design.points();
    let (mut studies, mut bares, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for round in 1..=rounds {
        // A fresh folder each round: a study into its own earlier folder would resume.
        let _ = std::fs::remove_dir_all(&dir);
        let start = Instant::now();
        let code = poromix::cli::sensitivity::run(&args).expect("the study runs");
        let study_s = start.elapsed().as_secs_f64();
        assert_eq!(code, 0);
        // The same runs, bare.
        let start = Instant::now();
        let runs = poromix::study::parallel_map(&points, threads, |p| {
            let params = design.params(p).expect("valid");
            let mut sim = poromix::Simulation::new(params).expect("starts");
            sim.run_to_end().is_ok()
        });
        let bare_s = start.elapsed().as_secs_f64();
        let completed = runs.iter().filter(|&&ok| ok).count();
        println!(
            "round {round}: study {study_s:.2} s, the same {} runs bare {bare_s:.2} s ({completed} completed): study/bare = {:.3}",
            points.len(),
            study_s / bare_s
        );
        studies.push(study_s);
        bares.push(bare_s);
        ratios.push(study_s / bare_s);
    }
    println!(
        "sensitivity/sobol-8x256/{preset}: study {:.2} s, the same {} runs bare {:.2} s on {threads} threads (medians of {rounds} rounds): study/bare = {:.3}",
        median(&mut studies),
        points.len(),
        median(&mut bares),
        median(&mut ratios)
    );
}

/// The median (the upper one of an even count).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
