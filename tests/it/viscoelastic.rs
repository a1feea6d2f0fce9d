//! The Kelvin–Voigt stress of `mechanics.viscosity` η: creep of a uniform solid under a
//! load step against its closed form, with either kinematics.

use poromix::model::laws;
use poromix::model::params::{GrowthLawKind, Kinematics};
use poromix::numerics::ode::rk4;
use poromix::presets;
use poromix::{Params, Simulation};

/// An inert, uniform solid (φ_s = 0.01) under traction `traction`, with a permeability so
/// large that the fluid offers no resistance (p ≈ 0), and viscosity η.
fn creeping_solid(kinematics: Kinematics, traction: f64, eta: f64, dt_hours: f64) -> Params {
    let mut p = presets::builtin("static-ic1-kg1-csat").unwrap().params;
    let k = &mut p.cells;
    (k.k_g, k.beta, k.k_apo, k.k_qui, k.k_deg, k.e) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    k.tau_m = 1e300;
    k.diffusivity = 1e-20;
    p.mechanics.growth_law = GrowthLawKind::None;
    p.mechanics.isotropy_threshold = 1e300;
    p.mechanics.kinematics = kinematics;
    p.mechanics.viscosity = eta;
    p.mechanics.k_ref = 1e6;
    (p.oxygen.r_n, p.oxygen.r_v, p.oxygen.r_q) = (0.0, 0.0, 0.0);
    p.domain.elements = 8;
    p.initial.decay_length_fraction = 1e12;
    (p.initial.a_n, p.initial.a_v, p.initial.a_q, p.initial.a_ecm) = (0.004, 0.002, 0.002, 0.002);
    p.culture.traction = traction;
    p.culture.inflow_velocity = 0.0;
    p.time.dt_hours = dt_hours;
    p.time.end_days = 1.0;
    p.solver.tol = 1e-13;
    p.solver.max_iter = 1000;
    p
}

/// H = H_A φ_s of the creeping solid, dyne/cm².
fn stiffness(p: &Params) -> f64 {
    laws::oedometric_modulus(&p.mechanics) * 0.01
}

/// The strain of every element (small strain ∂u/∂x, finite strain E = (J² − 1)/2) after
/// each step.
fn strain_history(p: &Params) -> Vec<(f64, Vec<f64>)> {
    let mut sim = Simulation::new(p.clone()).unwrap();
    let finite = p.mechanics.kinematics == Kinematics::Finite;
    let mut out = Vec::new();
    sim.run_to_end_with(|s| {
        let h = p.domain.length_cm / p.domain.elements as f64;
        let snap = s.snapshot();
        let strains = snap
            .u
            .windows(2)
            .map(|w| {
                let du = (w[1] - w[0]) / h;
                if finite {
                    laws::green_strain(1.0 + du)
                } else {
                    du
                }
            })
            .collect();
        out.push((s.time_s(), strains));
    })
    .unwrap();
    out
}

#[test]
fn small_strain_creep_follows_backward_euler_exactly_and_the_exponential_at_first_order() {
    // A small load: the small-strain solid thins as it stretches (φ_s ≈ φ_s⁰(1 − ε)),
    // which moves H by the relative amount ε ≈ 1e-5 here; the closed forms hold for a
    // constant H.
    let traction = 1e-3;
    let probe = creeping_solid(Kinematics::Small, traction, 0.0, 1.0);
    let h = stiffness(&probe);
    // Retardation time η/H = 6 h.
    let eta = h * 6.0 * 3600.0;
    let mut errors = Vec::new();
    for dt_hours in [1.0, 0.5, 0.25] {
        let p = creeping_solid(Kinematics::Small, traction, eta, dt_hours);
        let dt = dt_hours * 3600.0;
        let mut worst = 0.0_f64;
        for (n, (t, strains)) in strain_history(&p).iter().enumerate() {
            // (H + η/Δt) ε_{n+1} = T + (η/Δt) ε_n from ε_0 = 0.
            let discrete = traction / h * (1.0 - (1.0 + h * dt / eta).powi(-(n as i32 + 1)));
            let exact = traction / h * (1.0 - (-h * t / eta).exp());
            for &e in strains {
                assert!(
                    (e - discrete).abs() < 1e-4 * traction / h,
                    "Δt {dt_hours} h, step {n}: {e} vs {discrete}"
                );
                worst = worst.max((e - exact).abs());
            }
        }
        errors.push(worst);
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((0.9..1.1).contains(&order), "order {order}: {errors:?}");
    }
    // Without viscosity the solid takes its elastic strain at once.
    let elastic = strain_history(&creeping_solid(Kinematics::Small, traction, 0.0, 1.0));
    assert!((elastic[0].1[3] - traction / h).abs() < 1e-4 * traction / h);
}

#[test]
fn finite_strain_creep_converges_to_the_ode_of_its_green_strain() {
    // A load large enough for finite strain to matter: the elastic stretch is ≈ 1.9.
    let traction = 60.0;
    let probe = creeping_solid(Kinematics::Finite, traction, 0.0, 1.0);
    let a = stiffness(&probe);
    let eta = a * 6.0 * 3600.0;
    // η dE/dt = T − (a/2)(J − 1/J), J = √(2E + 1), by RK4 with small steps.
    let rate = |e: f64| {
        let j = (2.0 * e + 1.0).sqrt();
        (traction - 0.5 * a * (j - 1.0 / j)) / eta
    };
    let reference = |t_end: f64| rk4(rate, 0.0, t_end, 20_000);
    let mut errors = Vec::new();
    for dt_hours in [1.0, 0.5, 0.25] {
        let p = creeping_solid(Kinematics::Finite, traction, eta, dt_hours);
        let history = strain_history(&p);
        let (t, strains) = &history[(6.0 / dt_hours) as usize - 1];
        let exact = reference(*t);
        let worst = strains
            .iter()
            .map(|e| (e - exact).abs())
            .fold(0.0, f64::max);
        errors.push(worst);
        // Creep, not a jump: the strain grows step by step towards the elastic one.
        let e_el = laws::green_strain(laws::finite_stretch(traction, a));
        assert!(history.windows(2).all(|w| w[0].1[0] < w[1].1[0]));
        assert!(
            history[0].1[0] < 0.2 * e_el && exact < e_el,
            "{exact} vs {e_el}"
        );
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((0.9..1.1).contains(&order), "order {order}: {errors:?}");
    }
}
