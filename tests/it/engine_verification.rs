//! Verification of the engine against analytic solutions, an accurate ODE integration,
//! positivity, determinism and failure reporting.

#![allow(clippy::needless_range_loop)]

use super::common::scenario;
use poromix::model::laws;
use poromix::model::params::{
    Acceleration, GrowthLawKind, InitialIterate, Kinematics, LinearSolver, OxygenScheme,
    SwitchTiming, TimeScheme,
};
use poromix::numerics::Mesh;
use poromix::numerics::ode::rk4;
use poromix::numerics::poro::{
    BlockSystem, Condensed, PoroCoefficients, PoroLoads, PoroSolver, SparseLu,
};
use poromix::presets;
use poromix::sim::error::HINT_FINITE_STRAIN;
use poromix::sim::{Cause, Snapshot};
use poromix::{Params, Simulation};

/// The four scenarios the small-strain model cannot carry past their first hours (MODEL.md §8).
fn beyond_small_strain(name: &str) -> bool {
    name.starts_with("perfused-ic1")
}

/// Steady consolidation with V(L) = −V_b, constant K, stiffness a(x) = a₀ e^{x/ℓ}, no growth:
/// V ≡ −V_b, so p = V_b x / K and u' = (T_b + p)/a(x), which integrates in closed form.
/// The discrete steady state is a fixed point of the time step (uⁿ = u), reached by
/// stepping; its nodal error must fall like h².
#[test]
fn poroelastic_steady_state_converges_at_second_order_in_h() {
    let (len, a0, ell, k, tb, vb) = (0.1, 50.0, 0.04, 1e-3, 1.0, 5e-3);
    let exact_u = |x: f64| {
        // ∫₀ˣ (T_b + V_b s/K) e^{−s/ℓ} / a₀ ds
        let e = (-x / ell).exp();
        (tb * ell * (1.0 - e) + vb / k * (ell * ell - ell * (x + ell) * e)) / a0
    };
    for name in ["condensed", "sparse-lu"] {
        let mut errors = Vec::new();
        for n in [10usize, 20, 40, 80] {
            let mesh = Mesh::uniform(len, n);
            let mut coef = PoroCoefficients::zeros(n);
            for e in 0..n {
                let xm = (e as f64 + 0.5) * mesh.h;
                coef.stiffness[e] = a0 * (xm / ell).exp();
                coef.permeability[e] = k;
            }
            let mut u = vec![0.0; n + 1];
            let mut p = vec![0.0; n + 1];
            let mut sys = BlockSystem::zeros(n);
            let mut solver = match name {
                "condensed" => PoroSolver::Condensed(Condensed::new(n)),
                _ => PoroSolver::SparseLu(Box::new(SparseLu::new(n).unwrap())),
            };
            for _ in 0..200 {
                let u_old = u.clone();
                let loads = PoroLoads {
                    dt: 1e4,
                    traction: tb,
                    darcy_flux_at_l: -vb,
                    u_old: &u_old,
                };
                solver
                    .solve(&mut sys, &mesh, &coef, &loads, &mut u, &mut p)
                    .unwrap();
            }
            // Pressure is linear: exact at the nodes.
            for i in 0..=n {
                let x = mesh.x(i);
                assert!(
                    (p[i] - vb * x / k).abs() < 1e-9 * (vb * len / k),
                    "{name}: n={n} p[{i}]"
                );
            }
            let err = (0..=n)
                .map(|i| (u[i] - exact_u(mesh.x(i))).abs())
                .fold(0.0, f64::max);
            errors.push(err);
        }
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (order - 2.0).abs() < 0.1,
                "{name}: orders from errors {errors:?}"
            );
        }
    }
}

/// Uniform fields, no transport, switches that cannot flip: each node obeys the ODE
/// dφ/dt = P(φ, c) φ − C φ of MODEL.md §2. Compare with RK4 at a tiny step and observe
/// first order in Δt.
#[test]
fn populations_follow_the_ode_at_first_order_in_dt() {
    let base = || {
        let mut p = scenario("static-ic2-kg2-csat");
        p.domain.elements = 4;
        p.initial.decay_length_fraction = 1e12; // uniform φ
        p.mechanics.growth_law = GrowthLawKind::None; // u = p = 0: no solid motion
        p.oxygen.r_n = 0.0; // no uptake: c = c_ext everywhere
        p.oxygen.r_v = 0.0;
        p.oxygen.r_q = 0.0;
        p.initial.c0 = p.culture.c_ext;
        p.time.end_days = 4.0;
        p
    };
    let prm = base();
    let c = prm.culture.c_ext;
    let rhs = |phi: &nalgebra::Vector4<f64>| {
        let phi_fl = 1.0 - laws::solid_fraction(phi);
        let pm = laws::production_matrix(&prm.cells, phi, phi_fl, c, false);
        let cons =
            laws::consumption_diagonal(&prm.cells, false, laws::oxygen_switch(c, prm.oxygen.c_thr));
        pm * phi - cons.component_mul(phi)
    };
    let exact = rk4(
        |phi| rhs(&phi),
        laws::initial_fractions(&prm, 0.0),
        prm.end_seconds(),
        20_000,
    );
    let mut errors = Vec::new();
    for dt_hours in [4.0, 2.0, 1.0] {
        let mut p = base();
        p.time.dt_hours = dt_hours;
        p.solver.tol = 1e-12;
        let mut sim = Simulation::new(p).unwrap();
        sim.run_to_end().unwrap();
        let st = sim.state();
        let mut err = 0.0f64;
        for i in 0..=4 {
            assert!(!st.anisotropic[i] && st.u[i] == 0.0 && (st.c[i] - c).abs() < 1e-18);
            for k in 0..4 {
                err = err.max((st.phi[k][i] - exact[k]).abs() / exact.amax());
            }
        }
        errors.push(err);
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((order - 1.0).abs() < 0.1, "orders from errors {errors:?}");
    }
    assert!(errors[2] < 1e-2, "{errors:?}");
}

/// c ≥ 0 and φ ≥ 0 at every node and step through the first days of all 16 scenarios.
#[test]
fn every_scenario_stays_positive_through_the_first_days() {
    for name in presets::scenario_names() {
        let p = scenario(name);
        let steps = (3.0 * 24.0 / p.time.dt_hours).round() as usize;
        let mut sim = Simulation::new(p).unwrap();
        let mut checked = 0;
        sim.run_until(3.0, |s, _| {
            let st = s.state();
            assert!(st.c.iter().all(|&c| c >= 0.0 && c.is_finite()), "{name}: c");
            for phi in &st.phi {
                assert!(
                    phi.iter().all(|&f| f >= 0.0 && f.is_finite()),
                    "{name}: phi"
                );
            }
            checked += 1;
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(checked, steps, "{name}");
    }
}

/// `days` of `name` (made runnable) with the switches frozen after the first iteration,
/// tolerance 1e-11 and no halving (the same Δt in every variant, or an error), after
/// `vary`: the states and the fixed-point iterations. Frozen switches make every variant
/// iterate the same continuous map (with floating switches a discontinuous map may have
/// several fixed points, one per switch pattern).
fn frozen_switch_run(name: &str, days: f64, vary: impl Fn(&mut Params)) -> (Snapshot, usize) {
    let mut p = scenario(name);
    vary(&mut p);
    p.solver.max_iter = 2000;
    p.solver.freeze_after = 1;
    p.solver.tol = 1e-11;
    p.solver.max_halvings = 0;
    p.time.end_days = days;
    let mut sim = Simulation::new(p).unwrap();
    let mut iterations = 0;
    sim.run_until(days, |_, r| iterations += r.total_iterations)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    (sim.snapshot(), iterations)
}

/// Asserts that two runs reached the same states: c, u and each φ within 1e-7 of the
/// first run's maximum, and the same switches.
fn assert_same_states(name: &str, a: &Snapshot, b: &Snapshot) {
    let worst = |x: &[f64], y: &[f64]| {
        let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs() / scale)
            .fold(0.0, f64::max)
    };
    let mut fields = vec![("c", worst(&a.c, &b.c)), ("u", worst(&a.u, &b.u))];
    for k in 0..4 {
        fields.push(("phi", worst(&a.phi[k], &b.phi[k])));
    }
    for (field, rel) in fields {
        assert!(rel <= 1e-7, "{name}: {field} differs by {rel:.1e}");
    }
    assert_eq!(a.xi, b.xi, "{name}");
}

/// Anderson mixing changes the path, not the answer: where the plain map converges the
/// two agree to the tolerance, in no more iterations.
#[test]
fn anderson_mixing_reaches_the_plain_fixed_point() {
    for name in [
        "static-ic1-kg2-csat",
        "static-ic2-kg1-csat",
        "perfused-ic1-kg1-csat",
    ] {
        let run = |acc: Acceleration| frozen_switch_run(name, 1.0, |p| p.solver.acceleration = acc);
        let (plain, it_plain) = run(Acceleration::None);
        let (mixed, it_mixed) = run(Acceleration::Anderson);
        assert_same_states(name, &plain, &mixed);
        assert!(it_mixed <= it_plain, "{name}: {it_mixed} vs {it_plain}");
        eprintln!("{name}: plain {it_plain} iterations, Anderson {it_mixed}");
    }
}

/// The extrapolated start (`solver.initial_iterate`, the default) changes where each
/// step's iteration begins, not where it ends: both starts reach the same states to the
/// tolerance over days of steps, switches included.
#[test]
fn extrapolated_start_reaches_the_same_fixed_point() {
    for name in [
        "static-ic1-kg2-csat",
        "static-ic2-kg1-csat",
        "perfused-ic2-kg1-csat",
        "perfused-ic1-kg1-csat",
    ] {
        let run = |start: InitialIterate| {
            frozen_switch_run(name, 2.0, |p| p.solver.initial_iterate = start).0
        };
        let plain = run(InitialIterate::Previous);
        let extrapolated = run(InitialIterate::Extrapolated);
        assert_same_states(name, &plain, &extrapolated);
    }
}

/// What the extrapolated start is for: with the default solver settings, 30 days of three
/// presets take fewer fixed-point iterations the higher the order of the start, and the
/// default (cubic) start at most half as many as U⁽⁰⁾ = Uⁿ (measured: 11 076 from Uⁿ,
/// 9 188 linear, 6 523 quadratic, 4 470 cubic).
#[test]
fn extrapolated_start_saves_iterations() {
    let total = |start: InitialIterate, order: usize| {
        let mut iterations = 0;
        for name in [
            "static-ic1-kg1-csat",
            "static-ic1-kg2-csat",
            "perfused-ic2-kg1-csat",
        ] {
            let mut p = scenario(name);
            p.solver.initial_iterate = start;
            p.solver.extrapolation_order = order;
            let mut sim = Simulation::new(p).unwrap();
            sim.run_until(30.0, |_, r| iterations += r.total_iterations)
                .unwrap_or_else(|e| panic!("{name} {start:?} {order}: {e}"));
        }
        iterations
    };
    let plain = total(InitialIterate::Previous, 1);
    let orders: Vec<usize> = (1..=3)
        .map(|k| total(InitialIterate::Extrapolated, k))
        .collect();
    eprintln!("U(0) = U^n: {plain} iterations, extrapolated of order 1, 2, 3: {orders:?}");
    assert!(10 * orders[0] <= 9 * plain, "{orders:?} vs {plain}");
    assert!(orders[1] < orders[0] && orders[2] < orders[1], "{orders:?}");
    assert_eq!(Params::default().solver.extrapolation_order, 3);
    assert!(2 * orders[2] <= plain, "{orders:?} vs {plain}");
}

/// Once a substep has needed the persistent mixing, the next ones start with it: where the
/// pores close on `perfused-ic2-kg2-csat` (after day 20), a stretch of hard steps pays for
/// one failed attempt, not one per step (measured: 1 step retried; 195 when every substep
/// started with the cautious mixing), and each halving still follows a failed attempt with
/// each mixing.
#[test]
fn a_run_that_needed_the_persistent_mixing_starts_with_it() {
    let mut sim = Simulation::new(scenario("perfused-ic2-kg2-csat")).unwrap();
    let mut retried = 0;
    sim.run_until(30.0, |_, r| {
        retried += u32::from(r.failed_attempts > 0);
        assert!(r.failed_attempts >= 2 * r.halvings);
    })
    .unwrap();
    assert!(retried <= 5, "{retried} steps retried");
}

/// The condensed (u, p) solver and faer's sparse LU of the full block system drive the
/// whole simulation to the same states: their differences stay at rounding level over
/// days of coupled fixed points, switches included.
#[test]
fn both_linear_solvers_give_the_same_run() {
    for name in ["static-ic1-kg2-csat", "perfused-ic2-kg2-csat"] {
        let run = |linear: LinearSolver| {
            let mut p = scenario(name);
            p.solver.linear = linear;
            let mut sim = Simulation::new(p).unwrap();
            sim.run_until(5.0, |_, _| {})
                .unwrap_or_else(|e| panic!("{name} {linear:?}: {e}"));
            sim.snapshot()
        };
        let (a, b) = (run(LinearSolver::Condensed), run(LinearSolver::SparseLu));
        let worst = |x: &[f64], y: &[f64]| {
            let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            x.iter()
                .zip(y)
                .map(|(v, w)| (v - w).abs() / scale)
                .fold(0.0, f64::max)
        };
        for (field, x, y) in [("u", &a.u, &b.u), ("p", &a.p, &b.p), ("c", &a.c, &b.c)] {
            assert!(worst(x, y) <= 1e-9, "{name} {field}: {}", worst(x, y));
        }
        for k in 0..4 {
            assert!(worst(&a.phi[k], &b.phi[k]) <= 1e-9, "{name} phi {k}");
        }
        assert_eq!(a.xi, b.xi, "{name}");
    }
}

#[test]
fn same_parameters_same_bits() {
    let run = || {
        let mut sim = Simulation::new(scenario("perfused-ic2-kg2-csat")).unwrap();
        sim.run_until(2.0, |_, _| {}).unwrap();
        sim.snapshot()
    };
    assert_eq!(run(), run());
}

#[test]
fn a_step_that_cannot_converge_stops_with_time_place_and_cause() {
    let mut p = scenario("static-ic1-kg2-csat");
    p.solver.max_iter = 1;
    p.solver.max_halvings = 2;
    let mut sim = Simulation::new(p).unwrap();
    let e = sim.step().unwrap_err();
    assert_eq!(e.t_days, 0.0);
    assert!(
        matches!(e.cause, Cause::NotConverged { iterations: 1, .. }),
        "{e}"
    );
    assert!(e.node <= 100);
    let text = e.to_string();
    assert!(
        text.contains("t = 0.0000 days") && text.contains("did not converge"),
        "{text}"
    );
    // The state is left at the last accepted time.
    assert_eq!(sim.steps(), 0);
}

/// A run that stops keeps the anisotropic time of its last accepted state: the substeps of
/// the failed step that were accepted before it failed are not counted (the state is left
/// at the last output time). Perfused IC1 under small strain is anisotropic everywhere from
/// the first step and stops within hours (at 4 h with Δt = 1 h): with Δt = 3 h its second
/// step accepts substeps past 3 h before it fails.
#[test]
fn a_stopped_run_counts_the_anisotropic_time_of_its_accepted_steps_only() {
    let mut p = scenario("perfused-ic1-kg1-csat");
    p.mechanics.kinematics = Kinematics::Small;
    p.time.dt_hours = 3.0;
    let mut sim = Simulation::new(p).unwrap();
    let e = sim
        .run_to_end()
        .expect_err("small strain stops on perfused IC1");
    let s = sim.snapshot();
    assert_eq!(s.t_days, e.t_days);
    assert!(s.t_days > 0.0);
    for (i, &a) in s.anisotropic_days.iter().enumerate() {
        assert!(
            (a - s.t_days).abs() <= 1e-12,
            "node {i}: anisotropic for {a} days of {}",
            s.t_days
        );
    }
}

#[test]
fn step_halving_rescues_steps_and_keeps_the_output_grid() {
    // With lagged switches no step of this scenario takes more than 6 iterations; five
    // are too few for some full hours but enough for their halves.
    let mut p = scenario("static-ic1-kg2-csat");
    p.solver.max_iter = 5;
    let mut sim = Simulation::new(p).unwrap();
    let mut halved = 0;
    let mut grew_back = false;
    let mut times = Vec::new();
    sim.run_until(16.0, |s, r| {
        assert!(r.converged && r.iterations <= 5);
        if r.halvings > 0 {
            assert!(r.substeps > 1);
        }
        // Each halving follows a failed cautious and a failed persistent attempt.
        assert!(r.failed_attempts >= 2 * r.halvings);
        assert_eq!(r.substeps > 1, r.min_dt_s < 3600.0);
        if r.halvings > 0 {
            halved += 1;
        } else if halved > 0 && r.substeps == 1 {
            grew_back = true;
        }
        times.push(s.time_days());
    })
    .unwrap();
    assert!(halved > 0);
    assert!(grew_back, "the substep never grew back to Δt");
    for (k, t) in times.iter().enumerate() {
        assert!((t - (k + 1) as f64 / 24.0).abs() < 1e-12);
    }
}

#[test]
fn small_strain_runs_outside_their_model_carry_a_verdict_that_stays() {
    let mut p = scenario("perfused-ic1-kg1-csat");
    p.mechanics.kinematics = Kinematics::Small;
    let mut sim = Simulation::new(p.clone()).unwrap();
    assert!(sim.snapshot().outside_model.is_none());
    sim.step().unwrap();
    let s = sim.snapshot();
    // T_b/(H_A φ_s) with φ_s ≈ 5e-5 near x = L: order-one strain there (MODEL.md §8).
    assert!(s.max_strain > 1.0, "{}", s.max_strain);
    let verdict = s.outside_model.expect("a verdict");
    assert!(verdict.x_cm > 0.05 && verdict.strain >= 1.0, "{verdict:?}");
    assert!((verdict.t_days - 1.0 / 24.0).abs() < 1e-12);
    assert!(verdict.message().contains("outside the small-strain model"));
    // It stays, with its first time and place, whatever the strain does later (the run
    // itself stops within hours: MODEL.md §8).
    for _ in 0..3 {
        sim.step().unwrap();
        assert_eq!(sim.snapshot().outside_model, Some(verdict));
    }
    // The finite form is never outside its model; static runs never leave small strain.
    p.mechanics.kinematics = Kinematics::Finite;
    let mut fin = Simulation::new(p).unwrap();
    fin.step().unwrap();
    assert!(fin.snapshot().outside_model.is_none());
    let mut st = Simulation::new(scenario("static-ic1-kg1-csat")).unwrap();
    for _ in 0..48 {
        st.step().unwrap();
    }
    assert!(st.snapshot().outside_model.is_none());
}

#[test]
fn a_construct_whose_cells_all_die_stops_with_a_named_cause() {
    // No proliferation, fast death and degradation: the solid decays to nothing.
    let mut p = scenario("static-ic1-kg1-csat");
    p.domain.elements = 8;
    p.cells.k_g = 0.0;
    p.cells.k_apo = 1e-3;
    p.cells.k_deg = 1e-3;
    p.cells.tau_m = 10.0;
    p.cells.beta = 1e-3;
    p.time.end_days = 2000.0;
    p.time.dt_hours = 24.0;
    let mut sim = Simulation::new(p).unwrap();
    match sim.run_to_end() {
        Ok(()) => assert!(sim.is_finished()),
        Err(e) => assert!(
            matches!(e.cause, Cause::SolidVanished) && e.to_string().contains("solid vanished"),
            "{e}"
        ),
    }
}

/// Every scenario of MODEL.md §5 runs to day 30 with the defaults (finite strain, lagged
/// switches; the perfused k_g2 c_sat ones through the permeability collapse of MODEL.md
/// §8, thanks to mixing and adaptive substeps); with small strain the four perfused IC1
/// ones stop within a day, with a named cause, after being marked outside the model, and
/// their message says which setting is valid there.
#[test]
fn every_scenario_reaches_day_30() {
    for name in presets::scenario_names() {
        let params = scenario(name);
        assert_eq!(params.mechanics.kinematics, Kinematics::Finite, "{name}");
        assert_eq!(params.solver.switch_timing, SwitchTiming::Lagged, "{name}");
        let mut sim = Simulation::new(params).unwrap();
        sim.run_to_end().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            sim.is_finished() && (sim.time_days() - 30.0).abs() < 1e-9,
            "{name}"
        );
        if beyond_small_strain(name) {
            let mut p = scenario(name);
            p.mechanics.kinematics = Kinematics::Small;
            let mut small = Simulation::new(p).unwrap();
            let e = small.run_to_end().expect_err(name);
            assert!(e.t_days < 1.0, "{name}: {e}");
            assert!(small.outside_model().is_some(), "{name}");
            assert_eq!(e.hint, Some(HINT_FINITE_STRAIN), "{name}: {e}");
            assert!(
                e.to_string().contains("--set mechanics.kinematics=finite"),
                "{e}"
            );
        }
    }
}

/// The last step is shortened to land on `time.end_days`: a run never overshoots its end
/// and still says it completed (Δt = 1000 h for 1 day; 1.01 days of 1 h; 32 h steps).
#[test]
fn the_last_step_lands_on_the_end_time() {
    for (dt_hours, end_days, steps) in [
        (1000.0, 1.0, 1),
        (1.0, 1.01, 25),
        (32.0, 3.0, 3),
        (1.0, 1.0, 24),
    ] {
        let mut p = scenario("static-ic1-kg1-csat");
        p.domain.elements = 10;
        (p.time.dt_hours, p.time.end_days) = (dt_hours, end_days);
        let mut sim = Simulation::new(p).unwrap();
        let mut times = Vec::new();
        sim.run_until(f64::INFINITY, |s, _| times.push(s.time_days()))
            .unwrap();
        assert!(sim.is_finished());
        assert_eq!(sim.steps(), steps, "Δt {dt_hours} h, {end_days} d");
        assert_eq!(sim.time_days(), end_days, "Δt {dt_hours} h");
        assert!(times.windows(2).all(|w| w[1] > w[0]));
        // Stepping a finished run does nothing.
        sim.run_to_end().unwrap();
        assert_eq!(sim.steps(), steps);
    }
}

/// The probe series of one 30-day run: (φ_n, φ_v, φ_q, φ_ECM, c, p, u) at every step, the
/// probe's anisotropic time share over the run, and the fixed-point iterations.
fn probe_series(p: Params) -> ([Vec<f64>; 7], f64, usize) {
    let mut series: [Vec<f64>; 7] = Default::default();
    let mut iterations = 0;
    let mut sim = Simulation::new(p).unwrap();
    sim.run_to_end_with(|s| {
        let q = s.probe();
        for (v, x) in series
            .iter_mut()
            .zip([q.phi[0], q.phi[1], q.phi[2], q.phi[3], q.c, q.p, q.u])
        {
            v.push(x);
        }
        iterations += s.last_report().map_or(0, |r| r.total_iterations);
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let probe = sim.probe();
    (series, probe.anisotropic_days / sim.time_days(), iterations)
}

const PROBE_NAMES: [&str; 7] = ["phi_n", "phi_v", "phi_q", "phi_ecm", "c", "p", "u"];

/// max_t |a − b| / max_t |a| of each probe series (on the same step grid).
fn series_differences(a: &[Vec<f64>; 7], b: &[Vec<f64>; 7]) -> [f64; 7] {
    std::array::from_fn(|k| {
        assert_eq!(a[k].len(), b[k].len());
        let scale = a[k].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        a[k].iter()
            .zip(&b[k])
            .map(|(x, y)| (x - y).abs() / scale)
            .fold(0.0, f64::max)
    })
}

/// MODEL.md §6.5: with lagged switches each step is one continuous fixed point, so the
/// tissue does not depend on how the solver reaches it. At tol 1e-11 the default run
/// (Anderson mixing, extrapolated start), the plain map from U⁽⁰⁾ = Uⁿ and the sparse-LU
/// (u, p) solver give probe series within 1e-6 of each series' maximum, on the three
/// presets whose switch sits at its threshold, with either kinematics, and under either
/// time scheme (`time.scheme = "bdf2"`, MODEL.md §11, keeps its previous level whatever the
/// start and the mixing). With implicit switches the same change of settings moves the
/// flickering presets by more than 1e-3 (docs/src/verification.md gives every number; this
/// test prints them).
#[test]
fn lagged_switches_make_the_tissue_independent_of_the_solver_settings() {
    let cases: Vec<(&str, Kinematics)> = [
        "static-ic2-kg1-csat",
        "static-ic1-kg2-csat",
        "static-ic2-kg2-cthr",
    ]
    .into_iter()
    .flat_map(|n| [(n, Kinematics::Finite), (n, Kinematics::Small)])
    .collect();
    let results = poromix::study::parallel_map(&cases, 2, |&(name, kin)| {
        let base = |timing: SwitchTiming| {
            let mut p = scenario(name);
            p.mechanics.kinematics = kin;
            p.solver.switch_timing = timing;
            p.solver.tol = 1e-11;
            p.solver.max_iter = 2000;
            p
        };
        let plain = |timing| {
            let mut p = base(timing);
            p.solver.initial_iterate = InitialIterate::Previous;
            p.solver.acceleration = Acceleration::None;
            p
        };
        let sparse = {
            let mut p = base(SwitchTiming::Lagged);
            p.solver.linear = LinearSolver::SparseLu;
            p
        };
        let bdf2 = |mut p: Params| {
            p.time.scheme = TimeScheme::Bdf2;
            p
        };
        let (d, _, _) = probe_series(base(SwitchTiming::Lagged));
        let (q, _, _) = probe_series(plain(SwitchTiming::Lagged));
        let (d2, _, _) = probe_series(bdf2(base(SwitchTiming::Lagged)));
        let (q2, _, _) = probe_series(bdf2(plain(SwitchTiming::Lagged)));
        let (l2, _, _) = probe_series(bdf2(sparse.clone()));
        let (l, _, _) = probe_series(sparse);
        let (di, _, _) = probe_series(base(SwitchTiming::Implicit));
        let (qi, _, _) = probe_series(plain(SwitchTiming::Implicit));
        (
            name,
            kin,
            [
                series_differences(&d, &q),
                series_differences(&d, &l),
                series_differences(&d2, &q2),
                series_differences(&d2, &l2),
            ],
            series_differences(&di, &qi),
        )
    });
    let mut failures = Vec::new();
    let mut implicit_worst: f64 = 0.0;
    for (name, kin, [plain, sparse, plain2, sparse2], implicit) in &results {
        let fmt = |d: &[f64; 7]| {
            PROBE_NAMES
                .iter()
                .zip(d)
                .map(|(n, v)| format!("{n} {v:.1e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        eprintln!(
            "{name} {kin:?}\n  lagged, plain map from U^n: {}\n  lagged, sparse LU: {}\n  lagged, BDF2, plain map from U^n: {}\n  lagged, BDF2, sparse LU: {}\n  implicit, plain map from U^n: {}",
            fmt(plain),
            fmt(sparse),
            fmt(plain2),
            fmt(sparse2),
            fmt(implicit)
        );
        for (what, d) in [
            ("plain map", plain),
            ("sparse LU", sparse),
            ("BDF2 plain map", plain2),
            ("BDF2 sparse LU", sparse2),
        ] {
            for (n, v) in PROBE_NAMES.iter().zip(d) {
                if *v > 1e-6 {
                    failures.push(format!("{name} {kin:?} {what}: {n} differs by {v:.1e}"));
                }
            }
        }
        if name.starts_with("static-ic2") {
            implicit_worst = implicit_worst.max(implicit[..5].iter().copied().fold(0.0, f64::max));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The same comparison is able to see a difference: implicit switches move the tissue.
    assert!(implicit_worst > 1e-3, "implicit: {implicit_worst:.1e}");
}

/// The first step of a run is implicit even with lagged switches (MODEL.md §6.5): a
/// perfused construct is anisotropic during its first hour, though its initial state has
/// no strain (r⁰ = 0, ξ⁰ = 1). Lagging the first step would leave it isotropic for that hour.
#[test]
fn the_first_step_is_implicit_under_lagged_switches() {
    let p = scenario("perfused-ic2-kg1-cthr");
    assert_eq!(p.solver.switch_timing, SwitchTiming::Lagged);
    let mut sim = Simulation::new(p).unwrap();
    assert!(sim.snapshot().xi.iter().all(|&x| x == 1));
    sim.step().unwrap();
    let s = sim.snapshot();
    for (i, &a) in s.anisotropic_days.iter().enumerate() {
        assert!(
            (a - 1.0 / 24.0).abs() < 1e-15,
            "node {i}: {a} days anisotropic"
        );
    }
}

/// Lagged switches are held over a whole step, all its substeps included: where a step is
/// halved, each node's anisotropic time still grows by Δt times the ξ written at the
/// step's start (the first step, which is implicit, excepted).
#[test]
fn a_halved_step_holds_the_switches_of_its_start() {
    let mut p = scenario("static-ic2-kg1-csat");
    // Too few iterations for some full steps (they take up to 6), enough for halves.
    p.solver.max_iter = 5;
    p.time.end_days = 12.0;
    let mut sim = Simulation::new(p).unwrap();
    let mut before = sim.snapshot();
    let (mut halved, mut mismatches) = (0, 0);
    sim.run_to_end_with(|s| {
        let now = s.snapshot();
        let report = now.report.unwrap();
        if now.step > 1 {
            halved += usize::from(report.substeps > 1);
            let dt = now.t_days - before.t_days;
            for i in 0..now.xi.len() {
                let grew = now.anisotropic_days[i] - before.anisotropic_days[i];
                let held = if before.xi[i] == 0 { dt } else { 0.0 };
                if (grew - held).abs() > 1e-12 {
                    mismatches += 1;
                }
            }
        }
        before = now;
    })
    .unwrap();
    assert!(halved > 0, "no step was halved: the test tests nothing");
    assert_eq!(mismatches, 0);
}

/// Δt convergence on the two presets whose probe slides along the threshold
/// (MODEL.md §6.5): with lagged switches the switching is a first-order sampling of the
/// sliding motion, so the probe differences between Δt = ½, ¼ and ⅛ h fall at order
/// ≥ 0.8 for φ_n and φ_q, and the probe's 30-day anisotropic share moves by less than 0.01.
/// (From Δt = 1 h the finite-strain default is not yet asymptotic on both: the share of
/// static-ic2-kg1-csat is 0.178 at 1 h against 0.166–0.168 below, the sliding motion
/// sampled coarsely, and static-ic2-kg2-cthr's differences 1 → ½ h are smaller than
/// ½ → ¼ h, its probe's anisotropy onset rounded to the step grid with a sign that changes
/// with Δt; docs/src/verification.md gives the numbers.)
#[test]
fn flickering_presets_converge_in_dt_with_lagged_switches() {
    let jobs: Vec<(&str, f64)> = ["static-ic2-kg1-csat", "static-ic2-kg2-cthr"]
        .into_iter()
        .flat_map(|n| [(n, 0.5), (n, 0.25), (n, 0.125)])
        .collect();
    let runs = poromix::study::parallel_map(&jobs, 2, |&(name, dt)| {
        let mut p = scenario(name);
        p.time.dt_hours = dt;
        probe_series(p)
    });
    for (k, name) in ["static-ic2-kg1-csat", "static-ic2-kg2-cthr"]
        .iter()
        .enumerate()
    {
        let [coarse, mid, fine] = [&runs[3 * k], &runs[3 * k + 1], &runs[3 * k + 2]];
        // Every series on the hourly grid.
        let hourly = |s: &[Vec<f64>; 7], per_hour: usize| -> [Vec<f64>; 7] {
            std::array::from_fn(|j| {
                s[j].iter()
                    .skip(per_hour - 1)
                    .step_by(per_hour)
                    .copied()
                    .collect()
            })
        };
        let (a, b, c) = (hourly(&coarse.0, 2), hourly(&mid.0, 4), hourly(&fine.0, 8));
        let (d1, d2) = (series_differences(&a, &b), series_differences(&b, &c));
        for j in [0, 2] {
            let order = (d1[j] / d2[j]).log2();
            eprintln!(
                "{name} {}: differences {:.2e}, {:.2e}, order {order:.2}",
                PROBE_NAMES[j], d1[j], d2[j]
            );
            assert!(order >= 0.8, "{name} {}: order {order:.2}", PROBE_NAMES[j]);
        }
        let shares = [coarse.1, mid.1, fine.1];
        eprintln!("{name}: 30-day probe anisotropic share {shares:?}");
        for x in shares {
            for y in shares {
                assert!((x - y).abs() < 0.01, "{name}: shares {shares:?}");
            }
        }
    }
}

/// Speed work changes the solve, not the model: at `solver.tol = 1e-11` the daily probe
/// series (φ, c, p, u) of all 16 presets agree with those of the engine as issue 20 left it
/// (commit de93bdd, `tests/fixtures/engine-de93bdd`) to 1e-6 of each series' maximum
/// (measured: at most 1.2e-10, p of `static-ic1-kg2-csat`).
#[test]
fn the_faster_engine_solves_the_same_model() {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/engine-de93bdd");
    let names: Vec<&str> = presets::scenario_names().collect();
    assert_eq!(names.len(), 16);
    for name in names {
        let text = std::fs::read_to_string(dir.join(format!("{name}.csv"))).unwrap();
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 31, "{name}");
        let mut p = scenario(name);
        p.solver.tol = 1e-11;
        // The fixture was made at Δt = 1 h (static-ic2-kg1-csat's default is ½ h since
        // MODEL.md §11).
        p.time.dt_hours = 1.0;
        let mut sim = Simulation::new(p).unwrap();
        let mut ours = vec![probe_row(&sim)];
        sim.run_until(30.0, |s, _| {
            let t = s.time_days();
            if (t - t.round()).abs() < 1e-9 {
                ours.push(probe_row(s));
            }
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(ours.len(), 31, "{name}");
        for col in 1..8 {
            let scale = rows.iter().map(|r| r[col].abs()).fold(0.0, f64::max);
            let worst = rows
                .iter()
                .zip(&ours)
                .map(|(a, b)| (a[col] - b[col]).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-6 * scale,
                "{name}, column {col}: {worst:e} against a maximum of {scale:e}"
            );
        }
    }
}

/// t_days, φ_n, φ_v, φ_q, φ_ECM, c, p, u at the probe, as `probe.csv` writes them.
fn probe_row(s: &Simulation) -> Vec<f64> {
    let p = s.probe();
    vec![
        s.time_days(),
        p.phi[0],
        p.phi[1],
        p.phi[2],
        p.phi[3],
        p.c,
        p.p,
        p.u,
    ]
}

/// Hourly probe c and the O₂ end fluxes J(0), J(L) of the O₂ solve of `preset` at N
/// elements under `scheme`, over `days` days.
fn oxygen_series(preset: &str, n: usize, scheme: OxygenScheme, days: f64) -> [Vec<f64>; 3] {
    let mut p = scenario(preset);
    p.domain.elements = n;
    p.time.end_days = days;
    p.oxygen.scheme = scheme;
    let mut sim = Simulation::new(p).unwrap();
    let mut out: [Vec<f64>; 3] = Default::default();
    sim.run_to_end_with(|s| {
        let [j0, jl] = s.oxygen_end_fluxes();
        for (v, x) in out.iter_mut().zip([s.probe().c, j0, jl]) {
            v.push(x);
        }
    })
    .unwrap_or_else(|e| panic!("{preset} N = {n}: {e}"));
    out
}

/// The issue this scheme answers (MODEL.md §6.8): on perfused-ic1-kg2-csat the pores close
/// late in the culture and the O₂ cell Péclet number near the wall reaches 85 at N = 100.
/// Over 30 days, N = 100, 200, 400, the probe's c converges at order 0.98 under
/// Scharfetter–Gummel and ≥ 1.8 under the complete flux (measured 2.23), and so do the
/// end fluxes J(0) and J(L) of the O₂ solve (measured 1.96; Scharfetter–Gummel 1.29).
#[test]
fn complete_flux_makes_the_perfused_oxygen_second_order_in_h() {
    let preset = "perfused-ic1-kg2-csat";
    let jobs: Vec<(OxygenScheme, usize)> = [OxygenScheme::Sg, OxygenScheme::CompleteFlux]
        .into_iter()
        .flat_map(|s| [100, 200, 400].map(|n| (s, n)))
        .collect();
    let runs = poromix::study::parallel_map(&jobs, 2, |&(s, n)| oxygen_series(preset, n, s, 30.0));
    let orders = |r: &[[Vec<f64>; 3]]| -> [f64; 3] {
        std::array::from_fn(|k| {
            let d = |a: &[f64], b: &[f64]| {
                a.iter()
                    .zip(b)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max)
            };
            (d(&r[0][k], &r[1][k]) / d(&r[1][k], &r[2][k])).log2()
        })
    };
    let (sg, cf) = (orders(&runs[..3]), orders(&runs[3..]));
    eprintln!("h-orders of c, J(0), J(L): sg {sg:.2?}, complete flux {cf:.2?}");
    assert!(sg[0] < 1.2, "sg c {sg:?}");
    for (k, what) in ["c", "J(0)", "J(L)"].iter().enumerate() {
        assert!(cf[k] >= 1.8, "complete flux {what}: {cf:?}");
    }
}

/// The settings independence of MODEL.md §6.6 holds for the complete flux too: lagged
/// switches, the default run against the plain map from Uⁿ and against the sparse-LU
/// (u, p) solver, at most 1e-6 of each probe series' maximum, on the static presets of
/// that test (both kinematics) and over 20 days on the perfused preset whose O₂ Péclet
/// number is large.
#[test]
fn complete_flux_keeps_the_tissue_independent_of_the_solver_settings() {
    let cases: Vec<(&str, Kinematics)> = [
        "static-ic2-kg1-csat",
        "static-ic1-kg2-csat",
        "static-ic2-kg2-cthr",
    ]
    .into_iter()
    .flat_map(|n| [(n, Kinematics::Finite), (n, Kinematics::Small)])
    .chain([("perfused-ic1-kg2-csat", Kinematics::Finite)])
    .collect();
    let results = poromix::study::parallel_map(&cases, 2, |&(name, kin)| {
        let base = || {
            let mut p = scenario(name);
            p.mechanics.kinematics = kin;
            p.oxygen.scheme = OxygenScheme::CompleteFlux;
            p.solver.tol = 1e-11;
            p.solver.max_iter = 2000;
            if name.starts_with("perfused") {
                // The plain map stops near day 25 there, as it does with Scharfetter–Gummel
                // (the permeability collapse of MODEL.md §8).
                p.time.end_days = 20.0;
            }
            p
        };
        let mut plain = base();
        plain.solver.initial_iterate = InitialIterate::Previous;
        plain.solver.acceleration = Acceleration::None;
        let mut sparse = base();
        sparse.solver.linear = LinearSolver::SparseLu;
        let (d, _, _) = probe_series(base());
        let (q, _, _) = probe_series(plain);
        let (l, _, _) = probe_series(sparse);
        (
            name,
            kin,
            series_differences(&d, &q),
            series_differences(&d, &l),
        )
    });
    let mut failures = Vec::new();
    for (name, kin, plain, sparse) in &results {
        let fmt = |d: &[f64; 7]| d.map(|v| format!("{v:.1e}")).join(", ");
        eprintln!(
            "{name} {kin:?} complete flux: plain map {}; sparse LU {}",
            fmt(plain),
            fmt(sparse)
        );
        for (what, d) in [("plain map", plain), ("sparse LU", sparse)] {
            for (n, v) in PROBE_NAMES.iter().zip(d) {
                if *v > 1e-6 {
                    failures.push(format!("{name} {kin:?} {what}: {n} differs by {v:.1e}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
