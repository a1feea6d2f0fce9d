//! The paper's first two claims (MODEL.md §7), checked on full 30-day runs.

use poromix::Simulation;
use poromix::presets;

struct Series {
    t: Vec<f64>,
    phi: Vec<[f64; 4]>,
    /// Number of anisotropic nodes at each step.
    anisotropic_nodes: Vec<usize>,
}

fn run(name: &str) -> Series {
    let mut sim = Simulation::new(presets::builtin(name).unwrap().params).unwrap();
    let mut s = Series {
        t: vec![0.0],
        phi: vec![sim.probe().phi],
        anisotropic_nodes: vec![0],
    };
    sim.run_to_end_with(|sim| {
        s.t.push(sim.time_days());
        s.phi.push(sim.probe().phi);
        s.anisotropic_nodes
            .push(sim.state().anisotropic.iter().filter(|a| **a).count());
    })
    .unwrap();
    assert!((s.t.last().unwrap() - 30.0).abs() < 1e-9);
    s
}

/// Claim 1 (Figs. 2 top, 3 left): ξ = 1 everywhere at all times; φ_n decays to ~0;
/// φ_v peaks between day 5 and 15.
#[test]
fn claim_1_static_ic1_kg1_csat_stays_isotropic() {
    let s = run("static-ic1-kg1-csat");
    assert!(s.anisotropic_nodes.iter().all(|&n| n == 0));
    let phi_n0 = s.phi[0][0];
    let phi_n_end = s.phi.last().unwrap()[0];
    assert!(phi_n_end < 1e-3 * phi_n0, "φ_n {phi_n0} → {phi_n_end}");
    let (k_peak, _) = s
        .phi
        .iter()
        .enumerate()
        .max_by(|a, b| a.1[1].total_cmp(&b.1[1]))
        .unwrap();
    let t_peak = s.t[k_peak];
    assert!((5.0..=15.0).contains(&t_peak), "φ_v peaks on day {t_peak}");
}

/// Claim 2 (Figs. 2 bottom, 3 right): an anisotropic region appears between day 5 and 20,
/// after which φ_n rises by more than 10× and levels off by day 30; ECM stays small
/// relative to φ_n.
#[test]
fn claim_2_static_ic1_kg2_csat_turns_anisotropic() {
    let s = run("static-ic1-kg2-csat");
    let k_onset = s.anisotropic_nodes.iter().position(|&n| n > 0).unwrap();
    let t_onset = s.t[k_onset];
    assert!((5.0..=20.0).contains(&t_onset), "onset on day {t_onset}");
    let at_onset = s.phi[k_onset][0];
    let end = s.phi.last().unwrap();
    assert!(end[0] > 10.0 * at_onset, "φ_n {at_onset} → {}", end[0]);
    // Levels off: the last two days change φ_n by under 5 % of its value.
    let two_days_before = s.phi[s.phi.len() - 49][0];
    assert!(
        (end[0] - two_days_before).abs() < 0.05 * end[0],
        "{two_days_before} → {}",
        end[0]
    );
    assert!(end[3] < 0.2 * end[0], "ECM {} vs φ_n {}", end[3], end[0]);
}
