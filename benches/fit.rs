//! The cost of a fit (not CI: `cargo bench --bench fit`): `poromix fit` of two keys of the
//! default preset (30 days) to the synthetic cells of docs/src/figures/cells.csv, five
//! times in a row on every core; the wall time of each, their median, and the runs. The
//! goal: a 2-parameter fit of a 30-day preset within 5 s on 2 cores.

use clap::Parser as _;
use poromix::cli::{Cli, Command};
use std::time::Instant;

fn main() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/src/figures/cells.csv");
    let out = tempfile::tempdir().unwrap();
    let mut seconds = Vec::new();
    for k in 0..5 {
        let dir = out.path().join(format!("fit{k}"));
        let cli = Cli::try_parse_from([
            "poromix",
            "fit",
            "default",
            "--data",
            data,
            "--free",
            "cells.k_g=1e-6:2e-5:log",
            "--free",
            "cells.k_apo=1e-8:1e-5:log",
            "--out",
            dir.to_str().unwrap(),
        ])
        .unwrap();
        let Some(Command::Fit(args)) = cli.command else {
            unreachable!("a fit")
        };
        let start = Instant::now();
        let code = poromix::cli::fit::run(&args).unwrap();
        let s = start.elapsed().as_secs_f64();
        assert_eq!(code, 0);
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("fit.json")).unwrap()).unwrap();
        println!(
            "fit {k}: {s:.2} s, {} runs, {} threads",
            report["runs"],
            rayon::current_num_threads()
        );
        seconds.push(s);
    }
    seconds.sort_by(f64::total_cmp);
    println!("median {:.2} s (goal: within 5 s on 2 cores)", seconds[2]);
}
