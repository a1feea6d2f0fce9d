//! Property tests: random valid parameter sets never make the solver panic or emit NaN,
//! and arbitrary preset text never makes the parser panic.

use poromix::model::params::{Acceleration, GrowthLawKind};
use poromix::presets;
use poromix::{Params, Simulation};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

/// A log-uniform factor in [1/span, span].
fn factor(span: f64) -> impl Strategy<Value = f64> {
    (-1.0f64..1.0).prop_map(move |u| span.powf(u))
}

prop_compose! {
    fn valid_params()(
        perfused in any::<bool>(),
        elements in 4usize..40,
        dt_hours in prop_oneof![Just(0.5), Just(1.0), Just(2.0), Just(6.0)],
        a_n in 1e-4f64..0.1, a_v in 0.0f64..0.05, a_q in 0.0f64..0.05, a_ecm in 0.0f64..0.05,
        c_ext in 1e-7f64..1e-5,
        c0 in 1e-7f64..1e-5,
        k_g in 1e-8f64..2e-5,
        rates in factor(10.0),
        uptake in factor(10.0),
        stiffness in factor(10.0),
        permeability in factor(100.0),
        traction in 0.0f64..3.0,
        inflow in 0.0f64..2e-2,
        g_star in 0.0f64..1e-3,
        growth_none in any::<bool>(),
        plain in any::<bool>(),
    ) -> Params {
        let mut p = Params::default();
        p.domain.elements = elements;
        p.time.dt_hours = dt_hours;
        p.time.end_days = 2.0;
        p.initial.a_n = a_n;
        p.initial.a_v = a_v;
        p.initial.a_q = a_q;
        p.initial.a_ecm = a_ecm;
        p.initial.c0 = c0;
        p.culture.c_ext = c_ext;
        p.culture.traction = if perfused { traction } else { 0.0 };
        p.culture.inflow_velocity = if perfused { inflow } else { 0.0 };
        p.cells.k_g = k_g;
        p.cells.beta *= rates;
        p.cells.k_apo *= rates;
        p.cells.k_qui *= rates;
        p.cells.k_deg *= rates;
        p.oxygen.r_n *= uptake;
        p.oxygen.r_v *= uptake;
        p.oxygen.r_q *= uptake;
        p.mechanics.lambda *= stiffness;
        p.mechanics.mu *= stiffness;
        p.mechanics.k_ref *= permeability;
        p.mechanics.g_star = g_star;
        if growth_none {
            p.mechanics.growth_law = GrowthLawKind::None;
        }
        if plain {
            p.solver.acceleration = Acceleration::None;
        }
        p
    }
}

proptest! {
    // The failures found before are kept beside this file (robustness.proptest-regressions):
    // the default would look in tests/proptest-regressions/ now that tests/it has a main.rs.
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions"
        ))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn the_solver_completes_or_stops_with_a_typed_error(p in valid_params()) {
        p.validate().unwrap();
        let mut sim = Simulation::new(p).unwrap();
        let result = sim.run_to_end_with(|s| {
            let snap = s.snapshot();
            for v in snap.u.iter().chain(&snap.p).chain(&snap.c).chain(snap.phi.iter().flatten()) {
                assert!(v.is_finite());
            }
            assert!(snap.c.iter().chain(snap.phi.iter().flatten()).all(|&v| v >= 0.0));
        });
        match result {
            Ok(()) => prop_assert!(sim.is_finished()),
            Err(e) => {
                let text = e.to_string();
                prop_assert!(text.contains("days") && text.contains("cm"), "{}", text);
                prop_assert!(!text.contains("NaN"), "{}", text);
            }
        }
    }

    #[test]
    fn arbitrary_text_never_panics_the_preset_parser(text in "\\PC{0,200}") {
        let _ = presets::parse(&text, "fuzz.toml");
    }

    #[test]
    fn mutated_presets_parse_or_fail_with_a_location(
        base in 0usize..presets::BUILTIN.len(),
        at in 0usize..400,
        insert in prop_oneof![
            Just("\n[time]\ndt_hours = -1\n".to_string()),
            Just("\nbogus = 1\n".to_string()),
            Just("= \"".to_string()),
            Just("\n[domain]\nelements = 1.5\n".to_string()),
            Just("]]".to_string()),
            "[a-z_.=\\[\\] 0-9\"\\n-]{0,12}",
        ],
    ) {
        let (_, text) = presets::BUILTIN[base];
        let mut cut = at.min(text.len());
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        let mutated = format!("{}{}{}", &text[..cut], insert, &text[cut..]);
        if let Err(e) = presets::parse(&mutated, "mutated.toml") {
            prop_assert!(e.to_string().starts_with("mutated.toml"), "{}", e);
            prop_assert!(!e.message.is_empty());
        }
    }
}
