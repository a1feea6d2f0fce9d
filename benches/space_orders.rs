//! The h-order table of MODEL.md §6.8 (not CI: `cargo bench --bench space_orders`): the
//! perfused presets at N = 100, 200, 400, 800, 1 600 and 3 200 under both O₂ flux schemes
//! (`oxygen.scheme`), 30 days (or `POROMIX_ORDER_DAYS`), Δt = 1 h.
//!
//! For each hourly series y — the probe's c and φ_n, and the O₂ end fluxes J(0) and J(L)
//! of the O₂ solve — the error of a run is e(N) = max over the hours of |y_N − y_3200| /
//! max |y_3200|, the N = 3 200 run of the same scheme being the reference, and the order
//! of a refinement log₂(e(N)/e(2N)) (biased up near the reference, as in `orders`). The
//! successive-difference order log₂(‖y_100 − y_200‖/‖y_200 − y_400‖) needs no reference
//! and is printed too. `POROMIX_ORDER_PRESETS=a,b` limits the presets,
//! `POROMIX_ORDER_SET="k=v …"` overrides keys on every run, `POROMIX_ORDER_MESHES=100,200,…`
//! sets the meshes (the last is the reference), `POROMIX_ORDER_FROM_HOUR=24` compares from
//! day 1 on (past the initial layer of the load applied at t = 0). The wall time of each
//! run is printed: the cost of the complete flux at the same N.

use poromix::Simulation;
use poromix::model::params::OxygenScheme;
use rayon::prelude::*;
use std::time::Instant;

/// Hourly rows (c, φ_n at the probe, J(0), J(L)) and the wall time.
struct Run {
    rows: Vec<[f64; 4]>,
    seconds: f64,
    stopped: Option<String>,
}

const SERIES: [&str; 4] = ["c", "φ_n", "J(0)", "J(L)"];

fn run(preset: &str, elements: usize, scheme: OxygenScheme, days: f64) -> Run {
    let mut p = poromix::presets::builtin(preset).unwrap().params;
    if let Ok(sets) = std::env::var("POROMIX_ORDER_SET") {
        let raw: Vec<String> = sets.split_whitespace().map(str::to_string).collect();
        let sets = poromix::model::overrides::parse_sets(&raw).unwrap();
        p = poromix::model::overrides::apply(&p, &sets).unwrap();
    }
    p.domain.elements = elements;
    p.time.end_days = days;
    p.oxygen.scheme = scheme;
    let per_hour = (1.0 / p.time.dt_hours).round().max(1.0) as u64;
    let start = Instant::now();
    let mut sim = Simulation::new(p).unwrap();
    let row = |s: &Simulation| {
        let pr = s.probe();
        let [j0, jl] = s.oxygen_end_fluxes();
        [pr.c, pr.phi[0], j0, jl]
    };
    let mut rows = vec![row(&sim)];
    let result = sim.run_to_end_with(|s| {
        if s.steps() % per_hour == 0 {
            rows.push(row(s));
        }
    });
    Run {
        rows,
        seconds: start.elapsed().as_secs_f64(),
        stopped: result.err().map(|e| e.to_string()),
    }
}

/// The first hour compared: 1 (J is 0 at t = 0), or `POROMIX_ORDER_FROM_HOUR`.
fn from_hour() -> usize {
    std::env::var("POROMIX_ORDER_FROM_HOUR")
        .ok()
        .and_then(|h| h.parse().ok())
        .unwrap_or(1)
        .max(1)
}

/// max_t |a − b| per series over the common hours from [`from_hour`] on.
fn distance(a: &Run, b: &Run) -> [f64; 4] {
    let mut d = [0.0f64; 4];
    for (ra, rb) in a.rows.iter().zip(&b.rows).skip(from_hour()) {
        for k in 0..4 {
            d[k] = d[k].max((ra[k] - rb[k]).abs());
        }
    }
    d
}

fn scale(r: &Run) -> [f64; 4] {
    let mut m = [0.0f64; 4];
    for row in r.rows.iter().skip(from_hour()) {
        for k in 0..4 {
            m[k] = m[k].max(row[k].abs());
        }
    }
    m
}

fn main() {
    let days: f64 = std::env::var("POROMIX_ORDER_DAYS")
        .ok()
        .and_then(|d| d.parse().ok())
        .unwrap_or(30.0);
    let meshes: Vec<usize> = std::env::var("POROMIX_ORDER_MESHES")
        .ok()
        .map(|m| m.split(',').map(|n| n.trim().parse().unwrap()).collect())
        .unwrap_or_else(|| vec![100, 200, 400, 800, 1600, 3200]);
    let presets: Vec<String> = match std::env::var("POROMIX_ORDER_PRESETS") {
        Ok(list) => list.split(',').map(str::to_string).collect(),
        Err(_) => poromix::presets::scenario_names()
            .filter(|n| n.starts_with("perfused-"))
            .map(str::to_string)
            .collect(),
    };
    let schemes = [
        (OxygenScheme::Sg, "sg"),
        (OxygenScheme::CompleteFlux, "complete-flux"),
    ];
    let (np, ns, nm) = (presets.len(), schemes.len(), meshes.len());
    let jobs: Vec<(usize, usize, usize)> = (0..np)
        .flat_map(|p| (0..ns).flat_map(move |s| (0..nm).map(move |m| (p, s, m))))
        .collect();
    let runs: Vec<Run> = jobs
        .par_iter()
        .map(|&(p, s, m)| run(&presets[p], meshes[m], schemes[s].0, days))
        .collect();
    let at = |p: usize, s: usize, m: usize| &runs[(p * schemes.len() + s) * meshes.len() + m];
    let reference = meshes.len() - 1;
    println!(
        "# h-orders over {days} days, reference N = {}",
        meshes[reference]
    );
    for (p, preset) in presets.iter().enumerate() {
        println!("\n## {preset}\n");
        for (s, (_, label)) in schemes.iter().enumerate() {
            let stopped: Vec<String> = (0..meshes.len())
                .filter_map(|m| {
                    at(p, s, m)
                        .stopped
                        .as_ref()
                        .map(|e| format!("N = {}: {e}", meshes[m]))
                })
                .collect();
            if !stopped.is_empty() {
                println!("{label}: stopped: {}", stopped.join("; "));
                continue;
            }
            let refr = at(p, s, reference);
            let sc = scale(refr);
            let times: Vec<String> = (0..meshes.len())
                .map(|m| format!("{:.2}", at(p, s, m).seconds))
                .collect();
            println!("{label}: wall s per N: {}", times.join(", "));
            for k in 0..4 {
                let errs: Vec<f64> = (0..reference)
                    .map(|m| distance(at(p, s, m), refr)[k] / sc[k])
                    .collect();
                let orders: Vec<String> = errs
                    .windows(2)
                    .map(|w| format!("{:.2}", (w[0] / w[1]).log2()))
                    .collect();
                let succ = if meshes.len() >= 3 {
                    let d1 = distance(at(p, s, 0), at(p, s, 1))[k];
                    let d2 = distance(at(p, s, 1), at(p, s, 2))[k];
                    format!("{:.2}", (d1 / d2).log2())
                } else {
                    "-".to_string()
                };
                let e: Vec<String> = errs.iter().map(|e| format!("{e:.1e}")).collect();
                println!(
                    "| {label} | {} | {} | {} | {succ} |",
                    SERIES[k],
                    e.join(" | "),
                    orders.join(" "),
                );
            }
        }
    }
}
