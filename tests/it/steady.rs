//! `poromix steady`: every stable steady state it prints is where a long integration of
//! the same ODEs ends, and the command line reads its flags, refuses bad ones and writes
//! its files.

use super::common::poromix;
use nalgebra::Vector4;
use poromix::Params;
use poromix::analysis::{self, Flow, Regime, Stability, SteadyState, WellMixed};
use poromix::model::laws;
use poromix::presets;

/// 2e8 s ≈ 6.3 years: dozens of the slowest relaxation times of the default scenario
/// (1/k_deg ≈ 1.3e6 s, the slowest oscillatory mode ~4e6 s) and long enough to grow from
/// the initial condition; see [`horizon`] for slower states.
const T_END: f64 = 2e8;
/// RK4 step, s: |λ| Δt ≤ 0.3 for the fastest rate (~3e-5 1/s), well inside RK4's stability
/// region (a steady state of the ODEs is a fixed point of the RK4 map for any step).
const DT: f64 = 1e4;

fn preset(name: &str) -> Params {
    presets::builtin(name).expect("preset").params
}

/// Deterministic numbers in [0, 1).
fn uniform(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// Starts near `s`: each fraction scaled by a factor in [0.7, 1.3], plus up to 10 % of the
/// state's size in every fraction (so zero fractions are perturbed too).
fn starts_near(s: &SteadyState, count: usize, seed: u64) -> Vec<Vector4<f64>> {
    let mut st = seed;
    let size = s.phi.amax().max(1e-4);
    (0..count)
        .map(|_| {
            Vector4::from_fn(|i, _| {
                s.phi[i] * (0.7 + 0.6 * uniform(&mut st)) + 0.1 * size * uniform(&mut st)
            })
        })
        .collect()
}

/// How long to integrate towards `s`: [`T_END`], or 40 of its slowest relaxation times
/// 1/|max Re λ| when that is longer.
fn horizon(s: &SteadyState) -> f64 {
    T_END.max(40.0 / s.max_real().abs())
}

fn close(a: &Vector4<f64>, b: &Vector4<f64>) -> bool {
    (a - b).amax() <= 1e-6 * b.amax() + 1e-12
}

/// The preset's initial fractions at x = 0 and x = L/2 (the probe).
fn initial(p: &Params) -> [Vector4<f64>; 2] {
    [
        laws::initial_fractions(p, 0.0),
        laws::initial_fractions(p, 0.5 * p.domain.length_cm),
    ]
}

/// For each regime: every stable state is where the regime's ODEs end from starts around it
/// and, when it is the regime's only stable state, from the preset's initial fractions.
fn every_stable_state_attracts(p: &Params) -> usize {
    let a = analysis::analyse(p);
    let mut checked = 0;
    for analysis::RegimeStates { regime, states, .. } in &a.regimes {
        let stable: Vec<&SteadyState> = states
            .iter()
            .filter(|s| s.stability == Stability::Stable)
            .collect();
        for s in &stable {
            for (k, start) in starts_near(s, 4, 17 + checked as u64)
                .into_iter()
                .enumerate()
            {
                let end =
                    analysis::integrate(&a.system, Flow::Fixed(*regime), start, horizon(s), DT);
                assert!(
                    close(&end, &s.phi),
                    "{regime:?} start {k} {start:?}: ended at {end:?}, printed {:?}",
                    s.phi
                );
            }
            checked += 1;
        }
        if let [only] = stable.as_slice() {
            for start in initial(p) {
                let end =
                    analysis::integrate(&a.system, Flow::Fixed(*regime), start, horizon(only), DT);
                assert!(
                    close(&end, &only.phi),
                    "{regime:?} from {start:?}: {end:?} vs {:?}",
                    only.phi
                );
            }
        }
    }
    checked
}

#[test]
fn stable_states_attract_in_every_regime_of_the_default_scenario() {
    let p = preset("static-ic1-kg2-csat");
    let a = analysis::analyse(&p);
    // Each regime has a stable state of its own here (the nontrivial one).
    for analysis::RegimeStates { regime, states, .. } in &a.regimes {
        assert!(
            states.iter().any(|s| s.stability == Stability::Stable),
            "{regime:?}: {states:?}"
        );
    }
    assert_eq!(every_stable_state_attracts(&p), 4);
}

#[test]
fn stable_states_attract_in_other_scenarios() {
    // Low proliferation: only the trivial state, stable in every regime; c_thr: H_c = 0.
    let mut checked = 0;
    for name in [
        "static-ic1-kg1-csat",
        "static-ic1-kg2-cthr",
        "static-ic2-kg1-cthr",
    ] {
        checked += every_stable_state_attracts(&preset(name));
    }
    assert!(checked >= 6, "{checked}");
}

#[test]
fn the_switched_system_ends_at_its_stable_self_consistent_states() {
    // k_g = 3e-6 is bistable: the trivial state (isotropic) and the large anisotropic one
    // are both stable and self-consistent.
    let mut p = preset("static-ic1-kg2-csat");
    p.cells.k_g = 3e-6;
    let a = analysis::analyse(&p);
    let sc: Vec<&SteadyState> = a
        .self_consistent()
        .filter(|s| s.stability == Stability::Stable)
        .collect();
    assert_eq!(sc.len(), 2, "{sc:?}");
    assert!(sc[0].is_trivial() && sc[1].regime.anisotropic);
    for (i, s) in sc.iter().enumerate() {
        for start in starts_near(s, 4, 99 + i as u64) {
            let end = analysis::integrate(&a.system, Flow::Switched, start, horizon(s), DT);
            assert!(close(&end, &s.phi), "{start:?}: {end:?} vs {:?}", s.phi);
        }
    }
    // At the default k_g the only stable self-consistent state is the anisotropic one, and
    // the switched system reaches it from the preset's initial fractions.
    let p = preset("static-ic1-kg2-csat");
    let a = analysis::analyse(&p);
    let sc: Vec<&SteadyState> = a
        .self_consistent()
        .filter(|s| s.stability == Stability::Stable)
        .collect();
    assert_eq!(sc.len(), 1);
    for start in initial(&p) {
        let end = analysis::integrate(&a.system, Flow::Switched, start, T_END, DT);
        assert!(close(&end, &sc[0].phi), "{end:?} vs {:?}", sc[0].phi);
    }
}

#[test]
fn perfusion_load_makes_every_state_anisotropic() {
    // T_b/H_A = 1.1e-4 > r̄ = 5.5e-5: even the trivial state implies H_r = 1.
    let a = analysis::analyse(&preset("perfused-ic1-kg1-csat"));
    let sys: &WellMixed = &a.system;
    assert!(sys.isotropy(&Vector4::zeros()) > sys.r_bar);
    assert!(
        a.self_consistent()
            .all(|s| s.regime == Regime::ALL[1] || s.regime == Regime::ALL[3])
    );
}

#[test]
fn help_describes_the_command() {
    let out = poromix().args(["steady", "--help"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in ["--continue", "KEY=LO:HI", "--set", "--out"] {
        assert!(text.contains(needle), "{needle}: {text}");
    }
}

#[test]
fn bad_continue_exits_2_naming_the_flag() {
    for bad in [
        "cells.k_g",
        "cells.k_g=1e-4:1e-8",
        "cells.k_g=0:1:log",
        "nope.key=1:2",
        "cells.k_g=a:b",
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = poromix()
            .args(["steady", "static-ic1-kg2-csat", "--continue", bad, "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {stderr}");
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{bad}: {stderr}");
        assert!(
            lines[0].starts_with("poromix: error: --continue"),
            "{bad}: {stderr}"
        );
        // Nothing was computed or written.
        assert!(out.stdout.is_empty(), "{bad}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "{bad}");
    }
}

#[test]
fn the_command_prints_the_table_and_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = poromix()
        .args([
            "steady",
            "static-ic1-kg2-csat",
            "--set",
            "cells.k_g=2e-5",
            "--continue",
            "cells.k_g=1e-8:1e-4:log",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for needle in [
        "regime H_r=0 H_c=1",
        "regime H_r=1 H_c=0",
        "self-consistent steady states",
        "stable",
    ] {
        assert!(stdout.contains(needle), "{needle}: {stdout}");
    }
    assert!(stdout.contains("boundary(trivial)"), "{stdout}");
    let csv = std::fs::read_to_string(dir.path().join("branches.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "branch,regime,cells.k_g,phi_n,phi_v,phi_q,phi_ecm,max_re_lambda,max_re_lambda_im,stable,self_consistent,event"
    );
    assert!(csv.lines().count() > 100);
    assert!(csv.lines().skip(1).all(|l| l.split(',').count() == 12));
    let svg = std::fs::read_to_string(dir.path().join("bifurcation.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("</svg>"));
    let states = std::fs::read_to_string(dir.path().join("states.csv")).unwrap();
    assert!(states.starts_with("regime,phi_n"));
    // --set reached the states: at k_g = 2e-5 the H_r = 1 H_c = 1 state has φ_fl below 2 %.
    let large = states
        .lines()
        .find(|l| l.starts_with("Hr1_Hc1") && !l.starts_with("Hr1_Hc1,0,"))
        .unwrap();
    let phi_fl: f64 = large.split(',').nth(5).unwrap().parse().unwrap();
    assert!(phi_fl < 0.02, "{large}");
}
