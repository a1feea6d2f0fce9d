//! The preset schema in one table: every dotted key of [`Params`] with its units,
//! meaning and allowed range. `poromix check --explain` prints it; `--set` suggests
//! keys from it; the tests below keep it in step with `Params` (every key of the
//! serialised defaults is in the table and vice versa, and the ranges agree with
//! [`Params::validate`]).

use crate::model::Params;

/// Documentation of one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyDoc {
    /// Dotted key, `section.name`.
    pub key: &'static str,
    /// Units ("–" for dimensionless, "choice" for a named option).
    pub units: &'static str,
    /// What it is.
    pub meaning: &'static str,
    /// Allowed values, in the words of [`Params::validate`].
    pub allowed: &'static str,
}

const fn k(
    key: &'static str,
    units: &'static str,
    meaning: &'static str,
    allowed: &'static str,
) -> KeyDoc {
    KeyDoc {
        key,
        units,
        meaning,
        allowed,
    }
}

/// Every key of the schema, in file order.
pub const KEYS: &[KeyDoc] = &[
    k("domain.length_cm", "cm", "L, construct thickness", "> 0"),
    k(
        "domain.elements",
        "–",
        "N, number of uniform elements (nodes 0..=N)",
        "2..=1000000",
    ),
    k(
        "time.dt_hours",
        "h",
        "Δt, backward-Euler time step (the last step is shortened to land on end_days)",
        "0 < value <= 1e6",
    ),
    k(
        "time.end_days",
        "days",
        "T_end, final time",
        "0 < value <= 1e8, at most 1e7 steps of time.dt_hours",
    ),
    k(
        "culture.traction",
        "dyne/cm²",
        "T_b, fluid traction on the construct at x = L (1.0 = 100 mPa)",
        ">= 0",
    ),
    k(
        "culture.inflow_velocity",
        "cm/s",
        "V_b, perfusion speed at x = L (5e-3 = 50 µm/s)",
        ">= 0",
    ),
    k(
        "culture.inflow_convention",
        "choice",
        "sign of V_b: inflow gives V(L) = −V_b, outflow V(L) = +V_b",
        "\"inflow\" | \"outflow\"",
    ),
    k(
        "culture.c_ext",
        "g/cm³",
        "c_ext, O₂ concentration held at x = L",
        ">= 0",
    ),
    k(
        "initial.a_n",
        "–",
        "A_n, proliferating cells at x = 0",
        "0 <= value < 1; a_n + a_v + a_q + a_ecm in (0, 1)",
    ),
    k(
        "initial.a_v",
        "–",
        "A_v, synthesising cells at x = 0",
        "0 <= value < 1; a_n + a_v + a_q + a_ecm in (0, 1)",
    ),
    k(
        "initial.a_q",
        "–",
        "A_q, quiescent cells at x = 0",
        "0 <= value < 1; a_n + a_v + a_q + a_ecm in (0, 1)",
    ),
    k(
        "initial.a_ecm",
        "–",
        "A_ECM, matrix at x = 0",
        "0 <= value < 1; a_n + a_v + a_q + a_ecm in (0, 1)",
    ),
    k(
        "initial.decay_length_fraction",
        "–",
        "L_d / L, decay length of the initial profiles A e^{−x/L_d}",
        "> 0",
    ),
    k(
        "initial.c0",
        "g/cm³",
        "c₀, initial O₂ concentration inside the construct",
        ">= 0",
    ),
    k(
        "oxygen.c_sat",
        "g/cm³",
        "c_sat, saturation concentration",
        ">= 0",
    ),
    k(
        "oxygen.c_thr",
        "g/cm³",
        "c_thr, hypoxia threshold (H_c = 0 below it)",
        ">= 0",
    ),
    k(
        "oxygen.c_apo",
        "g/cm³",
        "c_apo, apoptosis concentration (unused by the 1D equations)",
        ">= 0",
    ),
    k(
        "oxygen.k_eq",
        "–",
        "K_eq, O₂ partition coefficient solid/fluid",
        "> 0",
    ),
    k(
        "oxygen.d_solid",
        "cm²/s",
        "D_c,s, O₂ diffusivity in the solid",
        "> 0",
    ),
    k(
        "oxygen.d_fluid",
        "cm²/s",
        "D_c,fl, O₂ diffusivity in the fluid",
        "> 0",
    ),
    k(
        "oxygen.r_n",
        "g/(cm³ s)",
        "R_n, O₂ uptake of proliferating cells",
        ">= 0",
    ),
    k(
        "oxygen.r_v",
        "g/(cm³ s)",
        "R_v, O₂ uptake of synthesising cells",
        ">= 0",
    ),
    k(
        "oxygen.r_q",
        "g/(cm³ s)",
        "R_q, O₂ uptake of quiescent cells",
        ">= 0",
    ),
    k(
        "oxygen.k_half",
        "g/cm³",
        "K_1/2, Michaelis–Menten half-saturation constant",
        "> 0",
    ),
    k(
        "oxygen.wall_flux",
        "choice",
        "O₂ flux at x = 0: advective (zero diffusive flux) or closed (zero total flux)",
        "\"advective\" | \"closed\"",
    ),
    k(
        "cells.k_g",
        "1/s",
        "k_g, proliferation rate (k_g1 = 1e-7, k_g2 = 1e-5)",
        ">= 0",
    ),
    k(
        "cells.k_g0",
        "1/s",
        "k_g0, reference proliferation rate (informative, unused)",
        ">= 0",
    ),
    k(
        "cells.beta",
        "1/s",
        "β, every transition rate β_{A→B}",
        ">= 0",
    ),
    k("cells.tau_m", "s", "τ_m, mitosis time", "> 0"),
    k("cells.k_apo", "1/s", "k_apo, apoptosis rate", ">= 0"),
    k(
        "cells.k_qui",
        "1/s",
        "k_qui, quiescence (hypoxia) loss rate",
        ">= 0",
    ),
    k("cells.k_deg", "1/s", "k_deg, ECM degradation rate", ">= 0"),
    k("cells.e", "–", "E, ECM production constant", ">= 0"),
    k(
        "cells.k_gag",
        "cm⁶/(cell s g)",
        "k_GAG, GAG synthesis rate",
        ">= 0",
    ),
    k(
        "cells.k_sat",
        "g/cm³",
        "K_sat, proliferation half-saturation concentration",
        ">= 0",
    ),
    k("cells.v_cell", "cm³", "V_cell, volume of one cell", "> 0"),
    k(
        "cells.phi_ecm_max",
        "–",
        "φ_ECM,max, ECM fraction at which synthesis stops",
        "> 0",
    ),
    k(
        "cells.diffusivity",
        "cm²/s",
        "D_η, diffusivity of every solid phase",
        "> 0",
    ),
    k(
        "mechanics.lambda",
        "dyne/cm²",
        "λ, Lamé's first parameter",
        ">= 0",
    ),
    k("mechanics.mu", "dyne/cm²", "μ, shear modulus", "> 0"),
    k(
        "mechanics.k_ref",
        "cm³ s/g",
        "K_ref, reference permeability",
        "> 0",
    ),
    k(
        "mechanics.mu_fluid",
        "g/(cm s)",
        "μ_fl, fluid viscosity (informative; K_ref includes it)",
        ">= 0",
    ),
    k(
        "mechanics.growth_law",
        "choice",
        "growth-strain law g_η: constant (g_η = g_star) or none (g_η = 0)",
        "\"constant\" | \"none\"",
    ),
    k(
        "mechanics.g_star",
        "–",
        "g*, growth strain per unit volume fraction (growth_law = \"constant\")",
        "-1 < value < 1",
    ),
    k(
        "mechanics.isotropy_threshold",
        "dyne/cm²",
        "r̄ μ, stress threshold of the isotropy switch (0.1 = 10 mPa)",
        ">= 0",
    ),
    k(
        "mechanics.kinematics",
        "choice",
        "small strain (the paper, MODEL.md §2) or the finite-strain material form of MODEL.md §9",
        "\"small\" | \"finite\"",
    ),
    k(
        "solver.tol",
        "–",
        "relative increment at which the fixed point has converged",
        "0 < value < 1",
    ),
    k(
        "solver.max_iter",
        "–",
        "most fixed-point iterations per step",
        "1..=100000",
    ),
    k(
        "solver.freeze_after",
        "–",
        "iterations after which the switches H_r, H_c are frozen for the step",
        ">= 1",
    ),
    k(
        "solver.max_halvings",
        "–",
        "how often the adaptive substep may be halved: the smallest substep is dt / 2^max_halvings",
        "0..=30",
    ),
    k(
        "solver.linear",
        "choice",
        "linear solver of the (u, p) system",
        "\"condensed\" | \"sparse-lu\"",
    ),
    k(
        "solver.acceleration",
        "choice",
        "fixed-point acceleration: Anderson mixing of (c, phi), or the plain map of MODEL.md §6",
        "\"anderson\" | \"none\"",
    ),
    k(
        "solver.anderson_depth",
        "–",
        "past iterates Anderson mixing uses",
        "1..=50",
    ),
];

/// The documentation of `key`, if it is in the schema.
pub fn doc(key: &str) -> Option<&'static KeyDoc> {
    KEYS.iter().find(|d| d.key == key)
}

/// Keys of the schema closest to `key` (Jaro–Winkler, best first), for "did you mean".
pub fn suggest(key: &str) -> Vec<&'static str> {
    let mut scored: Vec<(f64, &'static str)> = KEYS
        .iter()
        .map(|d| {
            let last = d.key.rsplit('.').next().unwrap_or(d.key);
            let tail = key.rsplit('.').next().unwrap_or(key);
            let s = strsim::jaro_winkler(key, d.key).max(strsim::jaro_winkler(tail, last) - 0.02);
            (s, d.key)
        })
        .filter(|(s, _)| *s > 0.8)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    scored.into_iter().take(3).map(|(_, k)| k).collect()
}

/// The default of every key as TOML value text, from `Params::default()`.
pub fn defaults() -> Vec<(String, String)> {
    flatten(&Params::default())
}

/// Every leaf of `params` serialised: (dotted key, TOML value text), in file order.
pub fn flatten(params: &Params) -> Vec<(String, String)> {
    let mut out = Vec::new();
    if let Ok(toml::Value::Table(t)) = toml::Value::try_from(params) {
        for (section, v) in &t {
            if let toml::Value::Table(inner) = v {
                for (key, value) in inner {
                    out.push((format!("{section}.{key}"), value.to_string()));
                }
            }
        }
    }
    out
}

/// The `--explain` text: one block per key.
pub fn explain() -> String {
    let defaults = defaults();
    let mut s = String::from(
        "Every key of a preset (TOML, [section] then name = value; all optional, the default\n\
         is the paper's value). Units are CGS unless the name says otherwise.\n\n",
    );
    let mut section = "";
    for d in KEYS {
        let sec = d.key.split('.').next().unwrap_or("");
        if sec != section {
            s.push_str(&format!("[{sec}]\n"));
            section = sec;
        }
        let default = defaults
            .iter()
            .find(|(k, _)| k == d.key)
            .map_or("?", |(_, v)| v.as_str());
        s.push_str(&format!(
            "  {}  [{}]  default {}  allowed {}\n      {}\n",
            d.key, d.units, default, d.allowed, d.meaning
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    #[test]
    fn table_and_params_have_the_same_keys() {
        let from_params: BTreeSet<String> = defaults().into_iter().map(|(k, _)| k).collect();
        let from_table: BTreeSet<String> = KEYS.iter().map(|d| d.key.to_string()).collect();
        assert_eq!(KEYS.len(), from_table.len(), "duplicate keys in KEYS");
        let missing: Vec<_> = from_params.difference(&from_table).collect();
        let extra: Vec<_> = from_table.difference(&from_params).collect();
        assert!(
            missing.is_empty(),
            "keys of Params missing in KEYS: {missing:?}"
        );
        assert!(
            extra.is_empty(),
            "keys in KEYS that Params lacks: {extra:?}"
        );
    }

    /// Sets `key` to the TOML value `value` in the defaults.
    fn with(key: &str, value: &str) -> Params {
        let mut t = toml::Table::try_from(Params::default()).unwrap();
        let (sec, name) = key.split_once('.').unwrap();
        let v: toml::Table = toml::from_str(&format!("v = {value}")).unwrap();
        t[sec]
            .as_table_mut()
            .unwrap()
            .insert(name.into(), v["v"].clone());
        t.try_into().unwrap()
    }

    #[test]
    fn ranges_agree_with_validate() {
        for d in KEYS {
            let bad: &[&str] = match d.allowed.split(',').next().unwrap().trim() {
                "> 0" => &["0.0", "-1.0"],
                "0 < value <= 1e6" => &["0.0", "1.000001e6"],
                "0 < value <= 1e8" => &["0.0", "1.000001e8"],
                ">= 0" => &["-1e-30"],
                "0 < value < 1" => &["0.0", "1.0"],
                "-1 < value < 1" => &["1.0", "-1.0"],
                "2..=1000000" => &["1", "1000001"],
                "1..=100000" => &["0", "100001"],
                ">= 1" => &["0"],
                "0..=30" => &["31"],
                "1..=50" => &["0", "51"],
                s if s.starts_with("0 <= value < 1") => &["1.0", "-0.1"],
                s if s.starts_with('"') => {
                    // Every listed choice deserialises and validates.
                    for choice in d.allowed.split(" | ") {
                        with(d.key, choice).validate().unwrap();
                    }
                    &[]
                }
                other => panic!("{}: no check for allowed range {other:?}", d.key),
            };
            for v in bad {
                let e = with(d.key, v).validate().expect_err(d.key);
                assert!(e.key.starts_with(d.key), "{}: {v} gave {e}", d.key);
            }
        }
    }

    #[test]
    fn suggestions_find_near_misses() {
        assert_eq!(suggest("time.dt_hour").first(), Some(&"time.dt_hours"));
        assert_eq!(suggest("dt_hours").first(), Some(&"time.dt_hours"));
        assert!(suggest("zzzzzz").is_empty());
        assert!(explain().contains("mechanics.growth_law"));
    }
}
