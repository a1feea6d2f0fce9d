//! Engine speed: the full 30-day default scenario (with small and with finite strain),
//! the flickering scenario with either switch timing (MODEL.md §6.5), the cost per node and
//! fixed-point iteration at three mesh sizes, one step at three mesh sizes, and the (u, p)
//! linear solve, condensed against faer's sparse LU, and a run with a protocol of 1 250 and
//! of 5 000 steps; and the O₂ flux schemes A/B (`oxygen.scheme`, MODEL.md §6.8) on a
//! perfused and a static run.
//!
//! Run with `cargo bench --bench engine`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use poromix::model::params::{Kinematics, OxygenScheme, SwitchTiming};
use poromix::numerics::Mesh;
use poromix::numerics::poro::{BlockSystem, Condensed, PoroCoefficients, PoroLoads, SparseLu};
use poromix::presets;
use poromix::{Params, Simulation};
use std::hint::black_box;

fn scenario(name: &str) -> Params {
    presets::builtin(name).expect("builtin preset").params
}

fn full_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("run_30_days");
    g.sample_size(20);
    // The default (finite strain, MODEL.md §9) and the paper's small strain on the same
    // static run: the cost of finite strain over small.
    for (kin, label) in [(Kinematics::Finite, "finite"), (Kinematics::Small, "small")] {
        g.bench_function(format!("static-ic1-kg1-csat/N=100/{label}"), |b| {
            b.iter(|| {
                let mut p = scenario("static-ic1-kg1-csat");
                p.mechanics.kinematics = kin;
                let mut sim = Simulation::new(p).unwrap();
                sim.run_to_end().unwrap();
                black_box(sim.probe())
            })
        });
    }
    g.sample_size(10);
    g.bench_function("static-ic1-kg1-csat/N=10000", |b| {
        b.iter(|| {
            let mut p = scenario("static-ic1-kg1-csat");
            p.domain.elements = 10_000;
            let mut sim = Simulation::new(p).unwrap();
            sim.run_to_end().unwrap();
            black_box(sim.probe())
        })
    });
    g.finish();
}

/// The scenario whose probe slides along the isotropy threshold, 30 days, with the switches
/// lagged (the default) or implicit (MODEL.md §6.5), with either kinematics: what holding
/// the switches over a step saves in iterations and time.
fn switch_timing(c: &mut Criterion) {
    let mut g = c.benchmark_group("switch_timing");
    g.sample_size(20);
    for (kin, k) in [(Kinematics::Finite, "finite"), (Kinematics::Small, "small")] {
        for (timing, t) in [
            (SwitchTiming::Lagged, "lagged"),
            (SwitchTiming::Implicit, "implicit"),
        ] {
            g.bench_function(format!("static-ic2-kg1-csat/{k}/{t}"), |b| {
                b.iter(|| {
                    let mut p = scenario("static-ic2-kg1-csat");
                    (p.mechanics.kinematics, p.solver.switch_timing) = (kin, timing);
                    let mut sim = Simulation::new(p).unwrap();
                    sim.run_to_end().unwrap();
                    black_box(sim.probe())
                })
            });
        }
    }
    g.finish();
}

/// The cost per node and fixed-point iteration of the default run (finite strain, lagged
/// switches) at N = 10², 10³, 10⁴: a 30-day run of `static-ic1-kg1-csat`, with the
/// throughput counted in node-iterations (Σ over the steps of their iterations, failed
/// attempts included, times N + 1), so that criterion's "thrpt" is node-iterations per
/// second; its inverse is the time per node and iteration. The counts are deterministic
/// (taken once, before timing).
fn per_node_iteration(c: &mut Criterion) {
    let mut g = c.benchmark_group("per_node_iteration");
    g.sample_size(10);
    for n in [100usize, 1_000, 10_000] {
        let params = || {
            let mut p = scenario("static-ic1-kg1-csat");
            p.domain.elements = n;
            p
        };
        let mut sim = Simulation::new(params()).unwrap();
        let mut iterations = 0u64;
        while !sim.is_finished() {
            iterations += sim.step().unwrap().total_iterations as u64;
        }
        g.throughput(Throughput::Elements(iterations * (n as u64 + 1)));
        g.bench_with_input(BenchmarkId::new("static-ic1-kg1-csat", n), &n, |b, _| {
            b.iter(|| {
                let mut sim = Simulation::new(params()).unwrap();
                sim.run_to_end().unwrap();
                black_box(sim.probe())
            })
        });
    }
    g.finish();
}

/// One step, averaged over the steps of the 30-day run (a finished run starts again).
fn one_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("one_step");
    for n in [100usize, 1_000, 10_000] {
        let fresh = || {
            let mut p = scenario("static-ic1-kg1-csat");
            p.domain.elements = n;
            Simulation::new(p).unwrap()
        };
        let mut sim = fresh();
        g.bench_with_input(BenchmarkId::new("static-ic1-kg1-csat", n), &n, |b, _| {
            b.iter(|| {
                if sim.is_finished() {
                    sim = fresh();
                }
                black_box(sim.step().unwrap())
            })
        });
    }
    g.finish();
}

fn poro_solvers(c: &mut Criterion) {
    let mut g = c.benchmark_group("poro_solve");
    for n in [100usize, 1_000, 10_000] {
        let mesh = Mesh::uniform(0.1, n);
        let mut coef = PoroCoefficients::zeros(n);
        for e in 0..n {
            let x = (e as f64 + 0.5) / n as f64;
            coef.stiffness[e] = 7e3 * 0.01 * (-5.0 * x).exp();
            coef.permeability[e] = 1.67e-5 * 2e4;
            coef.growth_stress[e] = 1e-3 * (-5.0 * x).exp();
        }
        let u_old = vec![0.0; n + 1];
        let loads = PoroLoads {
            dt: 3600.0,
            traction: 1.0,
            darcy_flux_at_l: -5e-3,
            u_old: &u_old,
        };
        // Every solver starts from the element coefficients: assembly is part of the cost.
        let (mut u, mut pr) = (vec![0.0; n + 1], vec![0.0; n + 1]);
        let mut condensed = Condensed::new(n);
        g.bench_with_input(BenchmarkId::new("condensed", n), &n, |b, _| {
            b.iter(|| {
                condensed
                    .solve(&mesh, black_box(&coef), &loads, &mut u, &mut pr)
                    .unwrap()
            })
        });
        let mut sys = BlockSystem::zeros(n);
        let mut lu = SparseLu::new(n).unwrap();
        g.bench_with_input(BenchmarkId::new("faer-sparse-lu", n), &n, |b, _| {
            b.iter(|| {
                sys.assemble(&mesh, black_box(&coef), &loads);
                lu.solve(&sys, &mut u, &mut pr).unwrap()
            })
        });
    }
    g.finish();
}

/// A protocol of many steps: 2 days at Δt = 0.005 h (9 600 steps) on 20 elements, with 1 250
/// and 5 000 protocol steps each changing k_g. A protocol's work per time step is constant,
/// so 4× the steps cost about 4× the protocol's time, not 16×.
fn protocol_steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("protocol_steps");
    g.sample_size(10);
    for steps in [1250usize, 5000] {
        let mut p = Params::default();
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
        g.bench_with_input(BenchmarkId::new("2-days/N=20", steps), &p, |b, p| {
            b.iter(|| {
                let mut sim = Simulation::new(p.clone()).unwrap();
                sim.run_to_end().unwrap();
                black_box(sim.probe())
            })
        });
    }
    g.finish();
}

/// 30 days of a perfused preset whose pores close (cell Péclet number ≈ 85) and of the
/// static default, N = 100, under either O₂ flux scheme: what the complete flux costs.
fn oxygen_scheme(c: &mut Criterion) {
    let mut g = c.benchmark_group("oxygen_scheme");
    g.sample_size(10);
    for preset in ["perfused-ic1-kg2-csat", "static-ic1-kg2-csat"] {
        for (scheme, label) in [
            (OxygenScheme::Sg, "sg"),
            (OxygenScheme::CompleteFlux, "complete-flux"),
        ] {
            g.bench_function(format!("{preset}/N=100/{label}"), |b| {
                b.iter(|| {
                    let mut p = scenario(preset);
                    p.oxygen.scheme = scheme;
                    let mut sim = Simulation::new(p).unwrap();
                    sim.run_to_end().unwrap();
                    black_box(sim.probe())
                })
            });
        }
    }
    g.finish();
}

criterion_group!(
    benches,
    full_runs,
    oxygen_scheme,
    protocol_steps,
    switch_timing,
    per_node_iteration,
    one_step,
    poro_solvers
);
criterion_main!(benches);
