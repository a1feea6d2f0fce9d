//! The Δt-order table of MODEL.md §11 (not CI: `cargo bench --bench orders`): every
//! builtin preset at Δt = 1, ½, ¼ and ⅛ h under both time schemes, 30 days (or
//! `POROMIX_ORDER_DAYS`), and the 30-day anisotropic time share at the probe.
//!
//! For each probe series y (φ_n, φ_v, φ_q, φ_ECM, c, p) the error of a run is
//! e(Δt) = max over the 1 h grid of |y_Δt − y_⅛| / max |y_⅛|, the ⅛ h run being the
//! reference; the orders are p₁ = log₂(e(1)/e(½)) and p₂ = log₂(e(½)/e(¼)). (A reference
//! at ⅛ h biases them up: a scheme of exact order q gives p₁ = log₂((1 − 8^−q)/(2^−q − 8^−q)),
//! 1.22 for q = 1 and 2.07 for q = 2, and p₂ = log₂((2^−q − 8^−q)/(4^−q − 8^−q)), 1.58 and
//! 2.32.) The successive differences d₁ = ‖y_1 − y_½‖, d₂ = ‖y_½ − y_¼‖, d₃ = ‖y_¼ − y_⅛‖
//! give the unbiased orders s₁ = log₂(d₁/d₂), s₂ = log₂(d₂/d₃), printed too.
//!
//! Each is printed over the whole run (`all`) and from day 1 on (`day1+`, past the initial
//! layer of a load applied at t = 0 to the unloaded state, MODEL.md §11).
//! `POROMIX_ORDER_PRESETS=a,b` limits the presets, `POROMIX_ORDER_SET="k=v …"` overrides
//! keys on every run; the output is one line per preset,
//! scheme, window and series, then the share table.

use poromix::Simulation;
use poromix::model::params::TimeScheme;
use std::time::Instant;

/// Hourly probe rows (φ_n, φ_v, φ_q, φ_ECM, c, p), the 30-day share, and the wall time.
struct Run {
    rows: Vec<[f64; 6]>,
    share: f64,
    seconds: f64,
    stopped: Option<String>,
}

fn run(preset: &str, dt_hours: f64, scheme: TimeScheme, days: f64) -> Run {
    let mut p = poromix::presets::builtin(preset).unwrap().params;
    // `POROMIX_ORDER_SET="key=value key=value"`: overrides on every run (a what-if).
    if let Ok(sets) = std::env::var("POROMIX_ORDER_SET") {
        let raw: Vec<String> = sets.split_whitespace().map(str::to_string).collect();
        let sets = poromix::model::overrides::parse_sets(&raw).unwrap();
        p = poromix::model::overrides::apply(&p, &sets).unwrap();
    }
    p.time.dt_hours = dt_hours;
    p.time.end_days = days;
    p.time.scheme = scheme;
    let start = Instant::now();
    let mut sim = Simulation::new(p).unwrap();
    let per_hour = (1.0 / dt_hours).round() as u64;
    let mut rows = Vec::new();
    let row = |s: &Simulation| {
        let pr = s.probe();
        [pr.phi[0], pr.phi[1], pr.phi[2], pr.phi[3], pr.c, pr.p]
    };
    rows.push(row(&sim));
    let result = sim.run_to_end_with(|s| {
        if s.steps() % per_hour == 0 {
            rows.push(row(s));
        }
    });
    let probe = sim.probe();
    Run {
        rows,
        share: probe.anisotropic_days / sim.time_days(),
        seconds: start.elapsed().as_secs_f64(),
        stopped: result.err().map(|e| e.to_string()),
    }
}

/// max_t |a − b| over the common hours from hour `from` on, per series.
fn distance(a: &Run, b: &Run, from: usize) -> [f64; 6] {
    let mut d = [0.0f64; 6];
    for (ra, rb) in a.rows.iter().zip(&b.rows).skip(from) {
        for k in 0..6 {
            d[k] = d[k].max((ra[k] - rb[k]).abs());
        }
    }
    d
}

fn main() {
    let days: f64 = std::env::var("POROMIX_ORDER_DAYS")
        .ok()
        .and_then(|d| d.parse().ok())
        .unwrap_or(30.0);
    let only = std::env::var("POROMIX_ORDER_PRESETS").ok();
    let presets: Vec<&str> = poromix::presets::scenario_names()
        .filter(|n| only.as_ref().is_none_or(|o| o.split(',').any(|x| x == *n)))
        .collect();
    let dts = [1.0, 0.5, 0.25, 0.125];
    let names = ["phi_n", "phi_v", "phi_q", "phi_ecm", "c", "p"];
    println!(
        "orders over {days} days; e against the 1/8 h run (p1, p2), successive differences (s1, s2)"
    );
    println!("preset scheme window series e(1) e(1/2) e(1/4) p1 p2 s1 s2");
    let mut shares = Vec::new();
    for preset in &presets {
        for scheme in [TimeScheme::Euler, TimeScheme::Bdf2] {
            let runs: Vec<Run> = dts
                .iter()
                .map(|&dt| run(preset, dt, scheme, days))
                .collect();
            let tag = if scheme == TimeScheme::Euler {
                "euler"
            } else {
                "bdf2"
            };
            shares.push((
                preset.to_string(),
                tag,
                runs.iter().map(|r| r.share).collect::<Vec<_>>(),
                runs.iter().map(|r| r.seconds).collect::<Vec<_>>(),
            ));
            if let Some((dt, why)) = dts
                .iter()
                .zip(&runs)
                .find_map(|(dt, r)| r.stopped.as_ref().map(|w| (dt, w)))
            {
                println!("{preset} {tag} stopped at dt = {dt} h: {why}");
                continue;
            }
            let reference = &runs[3];
            let scale: Vec<f64> = (0..6)
                .map(|k| reference.rows.iter().fold(0.0f64, |m, r| m.max(r[k].abs())))
                .collect();
            // Over the whole run, and from day 1 on (past the initial layer of MODEL.md §11).
            for (window, from) in [("all", 0), ("day1+", 24)] {
                let e: Vec<[f64; 6]> = runs[..3]
                    .iter()
                    .map(|r| distance(r, reference, from))
                    .collect();
                let d: Vec<[f64; 6]> = (0..3)
                    .map(|j| distance(&runs[j], &runs[j + 1], from))
                    .collect();
                for k in 0..6 {
                    let rel = |v: f64| v / scale[k];
                    let order = |a: f64, b: f64| (a / b).log2();
                    println!(
                        "{preset} {tag} {window} {} {:.3e} {:.3e} {:.3e} {:.2} {:.2} {:.2} {:.2}",
                        names[k],
                        rel(e[0][k]),
                        rel(e[1][k]),
                        rel(e[2][k]),
                        order(e[0][k], e[1][k]),
                        order(e[1][k], e[2][k]),
                        order(d[0][k], d[1][k]),
                        order(d[1][k], d[2][k]),
                    );
                }
            }
        }
    }
    println!("share: preset scheme share(1) share(1/2) share(1/4) share(1/8) | seconds(1 .. 1/8)");
    for (preset, tag, s, t) in shares {
        println!(
            "share {preset} {tag} {:.4} {:.4} {:.4} {:.4} | {:.2} {:.2} {:.2} {:.2}",
            s[0], s[1], s[2], s[3], t[0], t[1], t[2], t[3]
        );
    }
}
