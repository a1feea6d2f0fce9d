//! Verification of the finite-strain kinematics of MODEL.md §9: the small-strain limit,
//! exact and ODE steady states, a large-strain consolidation's orders, the discrete
//! balances, agreement with small strain on the static presets, and convergence under
//! refinement on the perfused presets.

use super::common::scenario;
use poromix::model::laws;
use poromix::model::params::{GrowthLawKind, InitialIterate, Kinematics};
use poromix::numerics::ode::rk4;
use poromix::presets;
use poromix::{Params, Simulation, Snapshot};

/// A solid that neither grows nor dies nor switches: every rate 0, no growth strain, no
/// O₂ uptake, the isotropy switch out of reach.
fn inert(mut p: Params) -> Params {
    let k = &mut p.cells;
    (k.k_g, k.beta, k.k_apo, k.k_qui, k.k_deg, k.e) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    k.tau_m = 1e300;
    p.mechanics.growth_law = GrowthLawKind::None;
    p.mechanics.isotropy_threshold = 1e300;
    (p.oxygen.r_n, p.oxygen.r_v, p.oxygen.r_q) = (0.0, 0.0, 0.0);
    p
}

/// An inert, uniform solid (φ_s = 0.01 everywhere) with the given traction and inflow.
fn uniform_solid(n: usize, traction: f64, inflow: f64) -> Params {
    let mut p = inert(scenario("static-ic1-kg1-csat"));
    p.mechanics.kinematics = Kinematics::Finite;
    p.domain.elements = n;
    p.initial.decay_length_fraction = 1e12;
    (p.initial.a_n, p.initial.a_v, p.initial.a_q, p.initial.a_ecm) = (0.004, 0.002, 0.002, 0.002);
    p.culture.traction = traction;
    p.culture.inflow_velocity = inflow;
    p.solver.tol = 1e-13;
    p.solver.max_iter = 1000;
    // Diffusion of φ (not of ψ = J φ) moves solid where J is not uniform; keep it out of
    // the way of the exact mechanics.
    p.cells.diffusivity = 1e-20;
    p
}

/// Element stretches J_e = 1 + (u_{e+1} − u_e)/h of a finite-strain run (mesh in X).
fn stretches(s: &Snapshot) -> Vec<f64> {
    let h = s.x_material[1] - s.x_material[0];
    s.u.windows(2).map(|w| 1.0 + (w[1] - w[0]) / h).collect()
}

fn h_a(p: &Params) -> f64 {
    laws::oedometric_modulus(&p.mechanics)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn small_loads_give_the_small_strain_result_with_a_difference_proportional_to_the_load() {
    // Traction and growth strain scaled together by `load`; one day of static culture.
    let run = |kin: Kinematics, load: f64| {
        let mut p = scenario("static-ic1-kg1-csat");
        p.mechanics.kinematics = kin;
        p.domain.elements = 20;
        p.time.end_days = 1.0;
        p.culture.traction = load;
        p.mechanics.g_star = 4e-4 * load;
        p.mechanics.isotropy_threshold = 1e300; // the same switch pattern in both
        let mut sim = Simulation::new(p).unwrap();
        sim.run_to_end().unwrap();
        sim.snapshot()
    };
    let mut rel = Vec::new();
    for load in [1e-2, 1e-3, 1e-4] {
        let (small, finite) = (run(Kinematics::Small, load), run(Kinematics::Finite, load));
        let scale = small.u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        rel.push(max_abs_diff(&small.u, &finite.u) / scale);
    }
    // The relative difference is first order in the load: ×10 smaller per decade.
    for w in rel.windows(2) {
        let ratio = w[0] / w[1];
        assert!((ratio - 10.0).abs() < 0.5, "{rel:?}");
    }
    assert!(rel[2] < 1e-4, "{rel:?}");
}

#[test]
fn uniform_solid_without_flow_reaches_the_exact_stretch() {
    for traction in [0.5, 30.0, 300.0] {
        let mut p = uniform_solid(10, traction, 0.0);
        p.time.end_days = 0.25;
        let phi_s0 = p.initial.a_n + p.initial.a_v + p.initial.a_q + p.initial.a_ecm;
        let mut sim = Simulation::new(p.clone()).unwrap();
        sim.run_to_end().unwrap();
        let s = sim.snapshot();
        let sv = traction / (h_a(&p) * phi_s0);
        let exact = sv + (sv * sv + 1.0).sqrt();
        for (e, j) in stretches(&s).iter().enumerate() {
            assert!(
                (j - exact).abs() < 1e-10 * exact,
                "T_b {traction}, element {e}: {j} vs {exact}"
            );
        }
        assert!(s.p.iter().all(|v| v.abs() < 1e-9 * traction), "{:?}", s.p);
        // ψ_s = J φ_s is what the solid keeps: φ_s = φ_s⁰/J.
        let phi_s = s.phi.iter().map(|v| v[3]).sum::<f64>();
        assert!((phi_s - phi_s0 / exact).abs() < 1e-10 * phi_s0, "{phi_s}");
    }
}

/// p(X) of the steady flow-through state: p' = V_b J(p)/K(1 − ψ_s/J(p)), p(0) = 0, with
/// J(p) the stretch carrying T_b + p; RK4 with many steps per element.
fn steady_pressure(p: &Params, psi_s: f64, x: &[f64]) -> Vec<f64> {
    let a = h_a(p) * psi_s;
    let rhs = |pr: f64| {
        let j = laws::finite_stretch(p.culture.traction + pr, a);
        p.culture.inflow_velocity * j / laws::permeability(p.mechanics.k_ref, 1.0 - psi_s / j)
    };
    let mut out = vec![0.0];
    let (mut pr, sub) = (0.0, 2000);
    for w in x.windows(2) {
        pr = rk4(rhs, pr, w[1] - w[0], sub);
        out.push(pr);
    }
    out
}

#[test]
fn steady_flow_through_a_stretched_solid_converges_at_second_order_in_h() {
    let mut errors = Vec::new();
    let mut largest_stretch = 0.0f64;
    for n in [10, 20, 40, 80] {
        let mut p = uniform_solid(n, 100.0, 0.2);
        p.time.end_days = 0.5;
        let psi_s = p.initial.a_n + p.initial.a_v + p.initial.a_q + p.initial.a_ecm;
        let mut sim = Simulation::new(p.clone()).unwrap();
        sim.run_to_end().unwrap();
        let s = sim.snapshot();
        largest_stretch = stretches(&s).iter().fold(largest_stretch, |m, &j| m.max(j));
        let exact = steady_pressure(&p, psi_s, &s.x_material);
        let scale = exact.last().unwrap().abs();
        errors.push(max_abs_diff(&s.p, &exact) / scale);
    }
    assert!(largest_stretch > 2.0, "{largest_stretch}");
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((order - 2.0).abs() < 0.15, "orders from errors {errors:?}");
    }
}

/// A load step on a uniform solid whose consolidation takes hours; strains above 1.
fn consolidation(n: usize, dt_hours: f64) -> Snapshot {
    let mut p = uniform_solid(n, 150.0, 0.0);
    p.mechanics.k_ref = 2e-10;
    p.solver.tol = 1e-12;
    p.time.dt_hours = dt_hours;
    p.time.end_days = 1.0 / 24.0;
    let mut sim = Simulation::new(p).unwrap();
    sim.run_to_end().unwrap();
    sim.snapshot()
}

/// Max over the coarse nodes (every `stride`-th fine node) of |a − b|.
fn coarse_diff(a: &[f64], sa: usize, b: &[f64], sb: usize) -> f64 {
    (0..a.len().div_ceil(sa))
        .filter_map(|i| Some((a.get(i * sa)? - b.get(i * sb)?).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn large_strain_consolidation_converges_at_order_2_in_h_and_1_in_dt() {
    let runs: Vec<Snapshot> = [20, 40, 80]
        .iter()
        .map(|&n| consolidation(n, 0.1))
        .collect();
    let strain = stretches(&runs[2])
        .iter()
        .fold(0.0f64, |m, j| m.max(j - 1.0));
    assert!(strain >= 1.0, "largest strain {strain}");
    // Half-way: the pressure is still far from 0 and from uniform.
    let p_max = runs[2].p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(p_max > 10.0, "{p_max}");
    for (field, get) in [
        (
            "u",
            (|s: &Snapshot| s.u.clone()) as fn(&Snapshot) -> Vec<f64>,
        ),
        ("p", |s: &Snapshot| s.p.clone()),
    ] {
        let e1 = coarse_diff(&get(&runs[0]), 1, &get(&runs[1]), 2);
        let e2 = coarse_diff(&get(&runs[1]), 2, &get(&runs[2]), 4);
        let order = (e1 / e2).log2();
        assert!(
            (order - 2.0).abs() < 0.2,
            "{field} in h: {e1:e} {e2:e} → {order}"
        );
    }
    let runs: Vec<Snapshot> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&dt| consolidation(20, dt))
        .collect();
    for (field, get) in [
        (
            "u",
            (|s: &Snapshot| s.u.clone()) as fn(&Snapshot) -> Vec<f64>,
        ),
        ("p", |s: &Snapshot| s.p.clone()),
    ] {
        let e1 = max_abs_diff(&get(&runs[0]), &get(&runs[1]));
        let e2 = max_abs_diff(&get(&runs[1]), &get(&runs[2]));
        let order = (e1 / e2).log2();
        assert!(
            (order - 1.0).abs() < 0.15,
            "{field} in Δt: {e1:e} {e2:e} → {order}"
        );
    }
}

#[test]
fn solid_and_volume_balances_close_to_rounding() {
    // Perfused IC1 (stretches up to ~4 in the first hour), the reactions switched off:
    // Σ_i M_i(J) φ_η,i is what each phase has, and nothing crosses either end.
    let mut p = inert(scenario("perfused-ic1-kg1-csat"));
    p.mechanics.kinematics = Kinematics::Finite;
    p.time.end_days = 2.0;
    p.solver.tol = 1e-12;
    p.solver.max_iter = 1000;
    let mut sim = Simulation::new(p.clone()).unwrap();
    let contents = |s: &Snapshot| -> [f64; 4] {
        let j = stretches(s);
        let h = s.x_material[1] - s.x_material[0];
        let n = j.len();
        std::array::from_fn(|k| {
            (0..=n)
                .map(|i| {
                    let m = 0.5
                        * h
                        * (if i > 0 { j[i - 1] } else { 0.0 } + if i < n { j[i] } else { 0.0 });
                    m * s.phi[k][i]
                })
                .sum()
        })
    };
    let start = contents(&sim.snapshot());
    let mut largest = 0.0f64;
    let h = p.domain.length_cm / p.domain.elements as f64;
    let dt = p.dt_seconds();
    let mut before = sim.snapshot();
    let mut worst_volume = 0.0f64;
    sim.run_until(2.0, |s, r| {
        let snap = s.snapshot();
        largest = stretches(&snap).iter().fold(largest, |m, &j| m.max(j));
        let now = contents(&snap);
        for k in 0..4 {
            assert!(
                (now[k] - start[k]).abs() <= 1e-13 * start[k],
                "phase {k}: {} vs {}",
                now[k],
                start[k]
            );
        }
        // Volume: Σ_e h (J_e − J_eⁿ) = Δt (V_b + W_0) + (h/2)(J_0 − J_0ⁿ), the sum of the
        // Galerkin rows of every node but the Dirichlet one (W_0: the Darcy flux in element 0).
        if r.substeps == 1 {
            let (j, j_old) = (stretches(&snap), stretches(&before));
            let change: f64 = j.iter().zip(&j_old).map(|(a, b)| h * (a - b)).sum();
            let phi_fl0 = 1.0
                - (0..4)
                    .map(|k| 0.5 * (snap.phi[k][0] + snap.phi[k][1]))
                    .sum::<f64>();
            let w0 = -laws::permeability(p.mechanics.k_ref, phi_fl0) / j[0]
                * (snap.p[1] - snap.p[0])
                / h;
            let expected = dt * (p.culture.inflow_velocity + w0) + 0.5 * h * (j[0] - j_old[0]);
            worst_volume =
                worst_volume.max((change - expected).abs() / (dt * p.culture.inflow_velocity));
        }
        before = snap;
    })
    .unwrap();
    assert!(largest > 3.0, "largest stretch {largest}");
    assert!(
        worst_volume < 1e-8,
        "volume balance off by {worst_volume:e} of Δt V_b"
    );
}

/// Quadratic (three-node Lagrange) interpolation of `v`, nodal at increasing positions
/// `x`, at `at`: third order in h, so that the interpolation error (~1e-5 of the value on
/// these profiles) stays below the differences compared.
fn at_position(x: &[f64], v: &[f64], at: f64) -> f64 {
    let i = x.partition_point(|&xi| xi <= at).clamp(1, x.len() - 2);
    let (x0, x1, x2) = (x[i - 1], x[i], x[i + 1]);
    let l0 = (at - x1) * (at - x2) / ((x0 - x1) * (x0 - x2));
    let l1 = (at - x0) * (at - x2) / ((x1 - x0) * (x1 - x2));
    let l2 = (at - x0) * (at - x1) / ((x2 - x0) * (x2 - x1));
    l0 * v[i - 1] + l1 * v[i] + l2 * v[i + 1]
}

/// φ_n, φ_v, φ_q, φ_ECM and c at the current position x = L/2, every step of a 30-day run.
fn series_at_half(name: &str, kin: Kinematics, dt_hours: f64) -> Vec<[f64; 5]> {
    let mut p = scenario(name);
    p.mechanics.kinematics = kin;
    // The start of MODEL.md §6 in both runs: the extrapolated default can settle a switch
    // at its threshold a step apart in the two, which is the start's doing, not the
    // kinematics' (the README gives both comparisons).
    p.solver.initial_iterate = InitialIterate::Previous;
    p.time.dt_hours = dt_hours;
    let half = 0.5 * p.domain.length_cm;
    let mut sim = Simulation::new(p).unwrap();
    let mut rows: Vec<[f64; 5]> = Vec::new();
    sim.run_to_end_with(|s| {
        let snap = s.snapshot();
        let f = |v: &[f64]| at_position(&snap.x, v, half);
        rows.push([
            f(&snap.phi[0]),
            f(&snap.phi[1]),
            f(&snap.phi[2]),
            f(&snap.phi[3]),
            f(&snap.c),
        ]);
    })
    .unwrap();
    rows
}

/// The largest difference of each series relative to its maximum over the run, and which.
fn largest_relative_difference(
    a: &[[f64; 5]],
    b: &[[f64; 5]],
    stride_b: usize,
) -> (f64, &'static str) {
    let mut worst = (0.0f64, "");
    for (k, label) in ["phi_n", "phi_v", "phi_q", "phi_ecm", "c"]
        .into_iter()
        .enumerate()
    {
        let max = a.iter().fold(0.0f64, |m, r| m.max(r[k].abs()));
        let diff = a
            .iter()
            .zip(b.iter().skip(stride_b - 1).step_by(stride_b))
            .fold(0.0f64, |m, (x, y)| m.max((x[k] - y[k]).abs()));
        if diff / max > worst.0 {
            worst = (diff / max, label);
        }
    }
    worst
}

/// The two kinematics agree on the static presets at the same current position x = L/2
/// (their material probes differ by the ~1e-4 cm the probe moves, MODEL.md §9). Measured
/// with the default lagged switches (largest difference over φ_η and c relative to each
/// series' maximum): ≤ 6.1e-4 on the four presets without an anisotropic region, 1.6e-3
/// and 5.8e-3 (φ_v) on static-ic2-kg2-csat and static-ic1-kg2-csat, 3.9e-2 and 4.7e-2 on
/// static-ic2-kg2-cthr and static-ic2-kg1-csat, whose probe slides along the threshold.
/// Where an anisotropy front crosses the probe, lagged switches sample it once per step,
/// so a difference of 6e-4 in r that moves a node's switch by one step changes the tissue
/// by the order of Δt: on static-ic1-kg2-csat still below the time error of either model
/// (Δt = 1 h against ½ h: φ_v 4.9e-3 small, 8.4e-3 finite; c 1.4e-2 both).
#[test]
fn static_presets_agree_with_small_strain_at_the_same_place() {
    let mut too_far = Vec::new();
    for name in presets::scenario_names().filter(|n| n.starts_with("static")) {
        let small = series_at_half(name, Kinematics::Small, 1.0);
        let finite = series_at_half(name, Kinematics::Finite, 1.0);
        assert_eq!((small.len(), finite.len()), (720, 720));
        let (rel, label) = largest_relative_difference(&small, &finite, 1);
        eprintln!("{name}: {rel:.2e} ({label})");
        let bound = match name {
            "static-ic2-kg1-csat" | "static-ic2-kg2-cthr" => 0.06,
            "static-ic1-kg2-csat" | "static-ic2-kg2-csat" => 7e-3,
            _ => 1e-3,
        };
        if rel > bound {
            too_far.push(format!("{name}: {rel:.2e} ({label}) > {bound:e}"));
        }
    }
    assert!(too_far.is_empty(), "{}", too_far.join("; "));
}
