//! The paper's first two claims (MODEL.md §7), checked on full 30-day runs by the one claim
//! evaluator, `poromix::study::claims` (the same that `poromix reproduce` reports).

use poromix::presets;
use poromix::study::claims::{self, Runs};
use poromix::study::runner::{self, RunOptions};

/// The runs `names` recorded as `reproduce` records them.
fn runs(names: &[&str]) -> Runs {
    let opts = RunOptions {
        field_every_hours: 6.0,
        files: None,
        history: true,
    };
    names
        .iter()
        .map(|&name| {
            let params = presets::builtin(name).unwrap().params;
            let out = runner::execute(name, params, &opts).unwrap();
            assert!(out.completed(), "{name}: {:?}", out.error);
            (name.to_string(), out.series)
        })
        .collect()
}

fn assert_claim_passes(id: u8, runs: &Runs) {
    let r = claims::evaluate(runs)
        .into_iter()
        .find(|c| c.id == id)
        .unwrap();
    assert!(r.pass, "claim {id} ({}): {}", r.statement, r.measured);
    assert!(r.outside_model.is_empty());
}

/// Claim 1 (Figs. 2 top, 3 left): ξ = 1 everywhere at all times; φ_n decays to ~0;
/// φ_v peaks between day 5 and 15.
#[test]
fn claim_1_static_ic1_kg1_csat_stays_isotropic() {
    assert_claim_passes(1, &runs(&["static-ic1-kg1-csat"]));
}

/// Claim 2 (Figs. 2 bottom, 3 right): an anisotropic region appears between day 5 and 20,
/// after which φ_n rises by more than 10× and levels off by day 30; ECM stays small
/// relative to φ_n.
#[test]
fn claim_2_static_ic1_kg2_csat_turns_anisotropic() {
    assert_claim_passes(2, &runs(&["static-ic1-kg2-csat"]));
}
