//! `time.scheme = "bdf2"` (MODEL.md §11): second order in Δt where the model is smooth,
//! positive and finite on every preset; backward Euler stays the default.

use super::common::scenario;
use poromix::model::params::{Params, TimeScheme};
use poromix::{Simulation, study};

/// Hourly probe rows (φ_n, φ_v, φ_q, φ_ECM, c, p) of `p` at Δt = `dt_hours`.
fn hourly_probe(mut p: Params, dt_hours: f64) -> Vec<[f64; 6]> {
    p.time.dt_hours = dt_hours;
    let per_hour = (1.0 / dt_hours).round() as u64;
    let mut sim = Simulation::new(p).unwrap();
    let mut rows = Vec::new();
    sim.run_to_end_with(|s| {
        if s.steps() % per_hour == 0 {
            let q = s.probe();
            rows.push([q.phi[0], q.phi[1], q.phi[2], q.phi[3], q.c, q.p]);
        }
    })
    .unwrap_or_else(|e| panic!("{e}"));
    rows
}

/// The observed orders log₂(d₁/d₂) and log₂(d₂/d₃) of the successive differences
/// d_j = max over the hours from `from` on of |y(Δt_j) − y(Δt_j/2)|, for Δt = 1, ½, ¼, ⅛ h,
/// per series.
fn orders(p: &Params, from: usize) -> [[f64; 2]; 6] {
    let dts = [1.0, 0.5, 0.25, 0.125];
    let runs = study::parallel_map(&dts, 2, |&dt| hourly_probe(p.clone(), dt));
    let diff = |a: &[[f64; 6]], b: &[[f64; 6]], k: usize| {
        a.iter()
            .zip(b)
            .skip(from)
            .map(|(x, y)| (x[k] - y[k]).abs())
            .fold(0.0f64, f64::max)
    };
    std::array::from_fn(|k| {
        let d: Vec<f64> = (0..3).map(|j| diff(&runs[j], &runs[j + 1], k)).collect();
        [(d[0] / d[1]).log2(), (d[1] / d[2]).log2()]
    })
}

const NAMES: [&str; 6] = ["phi_n", "phi_v", "phi_q", "phi_ecm", "c", "p"];

/// The CI order test (the whole table is `cargo bench --bench orders`): on
/// perfused-ic2-kg1-csat (anisotropic everywhere, no switch flips) BDF2's probe series
/// converge at order ≥ 1.8 in Δt from day 1 on, where backward Euler's converge at order
/// about 1. (Day 0 is the initial layer of the load applied to the unloaded state, §11.)
#[test]
fn bdf2_is_second_order_in_dt_on_a_perfused_preset() {
    let mut p = scenario("perfused-ic2-kg1-csat");
    p.domain.elements = 20;
    p.time.end_days = 3.0;
    let euler = orders(&p, 24);
    p.time.scheme = TimeScheme::Bdf2;
    let bdf2 = orders(&p, 24);
    for k in 0..6 {
        eprintln!("{}: euler {:?}, bdf2 {:?}", NAMES[k], euler[k], bdf2[k]);
        assert!(
            bdf2[k].iter().all(|&o| o >= 1.8),
            "{}: BDF2 orders {:?}",
            NAMES[k],
            bdf2[k]
        );
        assert!(
            (0.8..1.2).contains(&euler[k][1]),
            "{}: Euler orders {:?}",
            NAMES[k],
            euler[k]
        );
    }
}

/// The viscous rate η ∂E/∂t under finite strain differentiates the combined old Green
/// strain (not the strain of the combined displacement): with η = 3e8 on the smooth
/// static-ic1-kg1-csat (isotropic throughout) BDF2 is still second order, for either
/// kinematics.
#[test]
fn bdf2_is_second_order_with_a_viscous_solid() {
    for kinematics in ["finite", "small"] {
        let mut p = scenario("static-ic1-kg1-csat");
        p.domain.elements = 20;
        p.time.end_days = 3.0;
        p.mechanics.viscosity = 3e8;
        p.mechanics.kinematics = poromix::model::params::Named::named(kinematics).unwrap();
        p.time.scheme = TimeScheme::Bdf2;
        let o = orders(&p, 24);
        for k in 0..6 {
            assert!(
                o[k].iter().all(|&x| x >= 1.8),
                "{kinematics} {}: BDF2 orders {:?}",
                NAMES[k],
                o[k]
            );
        }
    }
}

/// BDF2 is not positivity preserving by construction (wₙ₋₁ < 0), so a substep whose
/// result leaves c ≥ 0, φ ≥ 0 is rejected and halved, and the halved one is backward
/// Euler: every preset reaches day 30 at Δt = 1 h with every field finite, c ≥ 0 and
/// φ ≥ 0 at every step.
#[test]
fn bdf2_runs_every_preset_finite_and_non_negative() {
    let names: Vec<&str> = poromix::presets::scenario_names().collect();
    let bad = study::parallel_map(&names, 2, |&name| {
        let mut p = scenario(name);
        p.time.scheme = TimeScheme::Bdf2;
        let mut sim = Simulation::new(p).unwrap();
        let mut bad = Vec::new();
        let result = sim.run_to_end_with(|s| {
            let st = s.state();
            let finite = [&st.u, &st.p, &st.c]
                .into_iter()
                .chain(st.phi.iter())
                .all(|v| v.iter().all(|x| x.is_finite()));
            let non_negative = std::iter::once(&st.c)
                .chain(st.phi.iter())
                .all(|v| v.iter().all(|&x| x >= 0.0));
            if !(finite && non_negative) {
                bad.push(format!("{name} day {}", s.time_days()));
            }
        });
        if let Err(e) = result {
            bad.push(format!("{name}: {e}"));
        }
        let (euler, bdf2) = sim.substeps_by_scheme();
        if bdf2 == 0 || euler == 0 {
            bad.push(format!("{name}: {euler} Euler and {bdf2} BDF2 substeps"));
        }
        bad
    });
    let bad: Vec<String> = bad.into_iter().flatten().collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Backward Euler is the default, and a BDF2 run's summary says its scheme while an Euler
/// run's parameters are written as before (no `scheme` key: its outputs keep their bytes).
#[test]
fn euler_is_the_default_and_only_bdf2_is_written() {
    let p = Params::default();
    assert_eq!(p.time.scheme, TimeScheme::Euler);
    let json = serde_json::to_value(&p).unwrap();
    assert!(json["time"].get("scheme").is_none(), "{json}");
    let mut q = p.clone();
    q.time.scheme = TimeScheme::Bdf2;
    let json = serde_json::to_value(&q).unwrap();
    assert_eq!(json["time"]["scheme"], "bdf2");
    let back: Params = serde_json::from_value(json).unwrap();
    assert_eq!(back, q);
}

/// MODEL.md §11.2: with the defaults (no override) the 30-day anisotropic share at the probe
/// of `static-ic2-kg1-csat`, whose probe slides along r̄, is within 0.01 of the share at
/// Δt = ⅛ h, and so is the share at ¼ h (the preset runs at Δt = ½ h; at 1 h it was 0.011
/// off).
#[test]
fn the_default_share_on_the_sliding_preset_is_within_0_01_of_the_finest() {
    let share = |dt: Option<f64>| {
        let mut p = scenario("static-ic2-kg1-csat");
        if let Some(dt) = dt {
            p.time.dt_hours = dt;
        }
        let mut sim = Simulation::new(p).unwrap();
        sim.run_to_end().unwrap();
        sim.probe().anisotropic_days / sim.time_days()
    };
    let runs = study::parallel_map(&[None, Some(0.25), Some(0.125)], 2, |&dt| share(dt));
    let (default, quarter, eighth) = (runs[0], runs[1], runs[2]);
    eprintln!("shares: default {default:.4}, 1/4 h {quarter:.4}, 1/8 h {eighth:.4}");
    assert_eq!(scenario("static-ic2-kg1-csat").time.dt_hours, 0.5);
    assert!((default - eighth).abs() < 0.01, "{default} vs {eighth}");
    assert!((quarter - eighth).abs() < 0.01, "{quarter} vs {eighth}");
}
