//! How numbers are shown: one set of units for every screen (the strips, the heatmap, the
//! header, the parameter panel, help), three significant digits on the strips, and values
//! below the solver's noise floor shown as 0.
//!
//! The units on screen: volume fractions (and ξ's anisotropic time share) in %, O₂
//! concentrations in % of saturation (`% sat`, of `oxygen.c_sat`), stresses and pressure in
//! Pa (1 Pa = 10 dyne/cm²), speeds in µm/s, times in days and the time step in hours.
//! Rates stay in 1/s, as the paper and the presets' descriptions give them
//! (k_g = 1e-5 1/s): in 1/day every rate would differ from the paper's tables. What has no
//! plainer unit stays CGS (permeability cm³ s/g, O₂ uptake g/(cm³ s), k_GAG). Preset files,
//! the schema and `check --explain` keep CGS, the file format: [`key_scale`] is the one
//! map from a key's file value to the screen's, [`plain`] does the same in free text (a
//! preset's description, a key's meaning), [`scale`] for the fields.

use super::super::history::Field;
use crate::explorer::numbers::num;
use crate::model::laws;
use crate::model::params::Params;
use crate::model::schema::{self, Range};

/// Fractions in %.
const PERCENT: (f64, &str) = (100.0, "%");
/// dyne/cm² in Pa: 1 Pa = 10 dyne/cm².
const PASCAL: (f64, &str) = (0.1, "Pa");
/// dyne s/cm² in Pa s.
const PASCAL_SECOND: (f64, &str) = (0.1, "Pa s");
/// cm/s in µm/s.
const MICRONS_PER_SECOND: (f64, &str) = (1e4, "µm/s");
/// s in days (times other than the time step, e.g. τ_m).
const DAYS: (f64, &str) = (1.0 / 86_400.0, "days");

/// The unit of O₂ on screen: % of the saturation concentration `oxygen.c_sat`.
pub const SAT: &str = "% sat";

/// g/cm³ in % of `c_sat` (in g/cm³ when `c_sat` is not positive).
fn of_saturation(params: &Params) -> (f64, &'static str) {
    let c_sat = params.oxygen.c_sat;
    if c_sat > 0.0 && c_sat.is_finite() {
        (100.0 / c_sat, SAT)
    } else {
        (1.0, "g/cm³")
    }
}

/// The growth strain g every species has under the growth law of `params` (g* for the
/// constant law, 0 for none: the laws give the four the same strain).
fn uniform_growth_strain(params: &Params) -> f64 {
    let law = crate::model::GrowthLaw::from_mechanics(&params.mechanics);
    law.strains(&nalgebra::Vector4::zeros())[crate::model::laws::V]
}

/// The factor from the model's value (CGS) to the shown one, and the shown unit.
pub fn scale(field: Field, params: &Params) -> (f64, &'static str) {
    match field {
        // The anisotropic time share (history::Field::Xi).
        Field::Xi | Field::PhiN | Field::PhiV | Field::PhiQ | Field::PhiEcm => PERCENT,
        Field::C => of_saturation(params),
        // r as a multiple of the switch's threshold r̄: above 1 the node is anisotropic.
        Field::R => (1.0 / params.isotropy_threshold_strain(), ""),
        // φ_v + φ_q + φ_ECM times their growth strain g, over r̄: on the scale of r/r̄.
        Field::Growth => (
            uniform_growth_strain(params) / params.isotropy_threshold_strain(),
            "",
        ),
        Field::P => PASCAL,
    }
}

/// The factor from the value of the preset key `key` (as a file gives it, CGS) to the one
/// on screen, and the unit shown ("" for a plain number, a named option or an unknown
/// key). The one place that says in which unit a parameter is shown: the panel, its help
/// line and the what-if line all read it.
pub fn key_scale(key: &str, params: &Params) -> (f64, &'static str) {
    let Some(d) = schema::doc(key) else {
        return (1.0, "");
    };
    match (key, d.units) {
        // The reference of % sat stays in g/cm³.
        ("oxygen.c_sat", units) => (1.0, units),
        // A volume fraction declared positive (it may not be 0) rather than a fraction.
        ("cells.phi_ecm_max", _) => PERCENT,
        (_, "–") if d.range == Range::Fraction => PERCENT,
        (_, "–" | "choice") => (1.0, ""),
        (_, "g/cm³") => of_saturation(params),
        (_, "dyne/cm²") => PASCAL,
        (_, "dyne s/cm²") => PASCAL_SECOND,
        (_, "cm/s") => MICRONS_PER_SECOND,
        (_, "s") => DAYS,
        (_, units) => (1.0, units),
    }
}

/// The name a named option `key` has in `params` (through serde, as a preset file says
/// it); `None` for a number key.
pub fn choice_name(params: &Params, key: &str) -> Option<String> {
    let (section, name) = key.split_once('.')?;
    let table = toml::Table::try_from(params).ok()?;
    let value = table.get(section)?.as_table()?.get(name)?;
    value.as_str().map(str::to_string)
}

/// `key`'s value in `params` times `factor`, in the panel's number format, or the name of
/// a named option.
fn value_times(key: &str, params: &Params, factor: f64) -> String {
    match schema::doc(key).and_then(|d| d.get(params)) {
        Some(v) => num(v * factor),
        None => choice_name(params, key).unwrap_or_default(),
    }
}

/// The value of `key` in `params` as the screen shows it, without its unit: in the unit
/// of [`key_scale`] and the panel's number format ([`num`]: `1.000e-5`, `0.1`, `182.48`),
/// or a named option's name.
pub fn key_value(key: &str, params: &Params) -> String {
    value_times(key, params, key_scale(key, params).0)
}

/// `number unit`, or the number alone for a plain one.
fn with_unit(value: String, unit: &str) -> String {
    if unit.is_empty() {
        value
    } else {
        format!("{value} {unit}")
    }
}

/// The name a key goes by on screen: the symbol its meaning starts with (`k_g`, `T_b`,
/// `φ_ECM,max`), or the last part of the key when the meaning has none
/// (`kinematics`).
pub fn key_name(key: &str) -> &str {
    let last = key.rsplit('.').next().unwrap_or(key);
    schema::doc(key)
        .and_then(|d| d.meaning.split_once(", "))
        .map(|(symbol, _)| symbol)
        .filter(|s| s.chars().count() <= 10 && !s.contains(' '))
        .unwrap_or(last)
}

/// True when `key` differs between `a` and `b`.
fn differs(key: &str, a: &Params, b: &Params) -> bool {
    match schema::doc(key).map(|d| (d.get(a), d.get(b))) {
        Some((Some(x), Some(y))) => x != y,
        _ => choice_name(a, key) != choice_name(b, key),
    }
}

/// What the what-if line says of `key` changed from `was` to `now`, in the screen's units
/// (those of `now`): `k_g 1.000e-5 → 1.000e-6 1/s`, `T_b 0 → 0.1 Pa`,
/// `kinematics finite → small`; `None` when it did not change.
pub fn change(key: &str, was: &Params, now: &Params) -> Option<String> {
    if !differs(key, was, now) {
        return None;
    }
    let (factor, unit) = key_scale(key, now);
    Some(format!(
        "{} {} → {}",
        key_name(key),
        value_times(key, was, factor),
        with_unit(value_times(key, now, factor), unit)
    ))
}

/// The same change as a preset file says it: its key, CGS values and the schema's unit
/// (`culture.traction 1 → 1.5 dyne/cm²`), for the description of a written what-if,
/// which sits above those very keys. [`plain`] shows it in the screen's units.
pub fn file_change(key: &str, was: &Params, now: &Params) -> Option<String> {
    if !differs(key, was, now) {
        return None;
    }
    let unit = schema::doc(key).map_or("", |d| d.units);
    let unit = if matches!(unit, "–" | "choice") {
        ""
    } else {
        unit
    };
    Some(format!(
        "{key} {} → {}",
        value_times(key, was, 1.0),
        with_unit(value_times(key, now, 1.0), unit)
    ))
}

/// `text` (a preset's description, a key's meaning) with its pressures and speeds in the
/// screen's units: `100 mPa` → `0.1 Pa`, `1 → 1.5 dyne/cm²` → `0.1 → 0.15 Pa`,
/// `50 um/s` → `50 µm/s`, `5e-3 cm/s` → `50 µm/s`; everything else as it is.
pub fn plain(text: &str) -> String {
    const UNITS: [(&str, f64, &str); 5] = [
        ("mPa", 1e-3, "Pa"),
        ("dyne/cm²", 0.1, "Pa"),
        ("dyne/cm2", 0.1, "Pa"),
        ("um/s", 1.0, "µm/s"),
        ("cm/s", 1e4, "µm/s"),
    ];
    // A word that is a number, with what comes before it (an opening parenthesis).
    fn number(word: &str) -> Option<(&str, f64)> {
        let at = word.find(|c: char| c.is_ascii_digit() || c == '-' || c == '.')?;
        let (lead, n) = word.split_at(at);
        if !lead.chars().all(|c| "([".contains(c)) {
            return None;
        }
        n.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(|v| (lead, v))
    }
    let mut words: Vec<String> = text.split(' ').map(str::to_string).collect();
    for i in 1..words.len() {
        // The unit ends where punctuation starts: `mPa),`, `um/s.`, `mPa)/μ`.
        let end = words[i]
            .find([',', ';', ':', ')', ']'])
            .unwrap_or(words[i].len());
        let core = words[i][..end].trim_end_matches('.');
        let tail = words[i][core.len()..].to_string();
        let Some(&(_, factor, unit)) = UNITS.iter().find(|(u, _, _)| *u == core) else {
            continue;
        };
        let mut numbers = vec![i - 1];
        // `a → b unit`: both ends are in the unit.
        if i >= 3 && words[i - 2] == "→" {
            numbers.push(i - 3);
        }
        let parsed: Vec<_> = numbers
            .iter()
            .map(|&j| number(&words[j]).map(|(lead, v)| (j, lead.to_string(), v)))
            .collect();
        if parsed.first().is_none_or(|p| p.is_none()) {
            continue;
        }
        for (j, lead, v) in parsed.into_iter().flatten() {
            words[j] = format!("{lead}{}", num(v * factor));
        }
        words[i] = format!("{unit}{tail}");
    }
    words.join(" ")
}

/// The smallest |value| (CGS) that is not rounding: for p, `solver.tol` × H_A, the
/// pressure of one tolerance of relative strain in a solid of stiffness H_A
/// (9e-5 dyne/cm² with the paper's values; a static culture's p is ~1e-7 of noise, a
/// perfused one's 1 to 1e4). Other fields have no floor.
pub fn noise_floor(field: Field, params: &Params) -> f64 {
    match field {
        Field::P => params.solver.tol * laws::oedometric_modulus(&params.mechanics),
        _ => 0.0,
    }
}

/// `v` with the noise floor applied: 0 when below it.
pub fn floored(field: Field, params: &Params, v: f64) -> f64 {
    if v.abs() < noise_floor(field, params) {
        0.0
    } else {
        v
    }
}

/// Three significant digits: plain between 0.01 and 10⁴, else scientific.
pub fn sig3(v: f64) -> String {
    if let Some(s) = crate::explorer::numbers::special(v) {
        return s;
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

/// The shown text of `v` (CGS) of `field`: floored, scaled, three digits and the unit.
pub fn show(field: Field, params: &Params, v: f64) -> String {
    let (factor, unit) = scale(field, params);
    let n = sig3(floored(field, params, v) * factor);
    if unit.is_empty() {
        n
    } else {
        format!("{n} {unit}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_digits_in_the_readers_units() {
        let p = Params::default();
        assert_eq!(show(Field::PhiN, &p, 7.294e-3), "0.729 %");
        assert_eq!(show(Field::PhiEcm, &p, 0.0482), "4.82 %");
        assert_eq!(show(Field::PhiV, &p, 8.208e-5), "8.21e-3 %");
        assert_eq!(show(Field::C, &p, 6.17e-6), "96.4 % sat");
        assert_eq!(show(Field::P, &p, 3021.7787), "302 Pa");
        assert_eq!(show(Field::P, &p, 12.0), "1.20 Pa");
        // Noise is 0, a real pressure is not.
        assert_eq!(show(Field::P, &p, -2.769e-16), "0 Pa");
        assert_eq!(show(Field::P, &p, 1.24e-7), "0 Pa");
        assert_eq!(show(Field::P, &p, 0.5), "0.0500 Pa");
        assert_eq!(show(Field::Xi, &p, 0.25), "25.0 %");
        assert_eq!(sig3(123456.0), "1.23e5");
        assert_eq!(sig3(-0.01234), "-0.0123");
    }

    /// Every screen's units for the keys: the strips' (%, % sat, Pa), µm/s, days and hours.
    #[test]
    fn keys_are_shown_in_the_strips_units() {
        let p = Params::default();
        let shown = |key: &str| {
            let (_, unit) = key_scale(key, &p);
            format!("{} {unit}", key_value(key, &p)).trim().to_string()
        };
        assert_eq!(key_scale("culture.traction", &p), (0.1, "Pa"));
        assert_eq!(key_scale("culture.inflow_velocity", &p), (1e4, "µm/s"));
        assert_eq!(key_scale("culture.c_ext", &p).1, SAT);
        assert_eq!(key_scale("culture.c_ext", &p).1, scale(Field::C, &p).1);
        assert_eq!(key_scale("mechanics.mu", &p).1, scale(Field::P, &p).1);
        assert_eq!(key_scale("initial.a_n", &p).1, scale(Field::PhiN, &p).1);
        assert_eq!(shown("culture.c_ext"), "100 % sat");
        assert_eq!(shown("oxygen.c_thr"), "25 % sat");
        assert_eq!(shown("oxygen.c_sat"), "6.400e-6 g/cm³");
        assert_eq!(shown("initial.a_n"), "0.5 %");
        assert_eq!(shown("cells.phi_ecm_max"), "10 %");
        assert_eq!(shown("mechanics.isotropy_threshold"), "0.01 Pa");
        assert_eq!(shown("mechanics.mu"), "182.48 Pa");
        assert_eq!(shown("time.end_days"), "30 days");
        assert_eq!(shown("time.dt_hours"), "1 h");
        assert_eq!(shown("cells.tau_m"), "2 days");
        assert_eq!(shown("cells.k_g"), "1.000e-5 1/s");
        assert_eq!(shown("cells.e"), "20");
        assert_eq!(shown("domain.elements"), "100");
        assert_eq!(shown("mechanics.k_ref"), "1.670e-5 cm³ s/g");
        assert_eq!(shown("mechanics.kinematics"), "finite");
        let mut q = p.clone();
        q.culture.inflow_velocity = 5e-3;
        assert_eq!(key_value("culture.inflow_velocity", &q), "50");
        // Without a saturation to refer to, O₂ stays in g/cm³.
        q.oxygen.c_sat = 0.0;
        assert_eq!(key_scale("culture.c_ext", &q), (1.0, "g/cm³"));
        assert_eq!(scale(Field::C, &q), (1.0, "g/cm³"));
        // Every key has a unit on screen, and a number key a finite factor.
        for d in schema::KEYS {
            let (f, _) = key_scale(d.key, &p);
            assert!(f.is_finite() && f > 0.0, "{}", d.key);
            assert!(!key_value(d.key, &p).is_empty(), "{}", d.key);
        }
    }

    #[test]
    fn changes_say_symbol_values_and_unit() {
        let was = Params::default();
        let mut now = was.clone();
        now.cells.k_g = 1e-6;
        now.culture.traction = 1.5;
        now.mechanics.kinematics = crate::model::params::Kinematics::Small;
        let said = |f: fn(&str, &Params, &Params) -> Option<String>| -> Vec<String> {
            schema::KEYS
                .iter()
                .filter_map(|d| f(d.key, &was, &now))
                .collect()
        };
        assert_eq!(
            said(change),
            [
                "T_b 0 → 0.15 Pa",
                "k_g 1.000e-5 → 1.000e-6 1/s",
                "kinematics finite → small"
            ]
        );
        assert_eq!(
            said(file_change),
            [
                "culture.traction 0 → 1.5 dyne/cm²",
                "cells.k_g 1.000e-5 → 1.000e-6 1/s",
                "mechanics.kinematics finite → small"
            ]
        );
        // The file's text, on screen, is in the screen's units.
        assert_eq!(
            plain(&said(file_change).join(", ")),
            "culture.traction 0 → 0.15 Pa, cells.k_g 1.000e-5 → 1.000e-6 1/s, \
             mechanics.kinematics finite → small"
        );
        assert_eq!(change("cells.k_g", &was, &was), None);
        assert_eq!(key_name("cells.phi_ecm_max"), "φ_ECM,max");
        assert_eq!(
            key_name("mechanics.isotropy_threshold"),
            "isotropy_threshold"
        );
        assert_eq!(key_name("solver.tol"), "tol");
    }

    #[test]
    fn free_text_is_put_in_the_screens_units() {
        assert_eq!(
            plain("Perfused culture (T_b = 100 mPa, V_b = 50 um/s), initial condition IC1"),
            "Perfused culture (T_b = 0.1 Pa, V_b = 50 µm/s), initial condition IC1"
        );
        assert_eq!(
            plain("T_b, fluid traction on the construct at x = L (1.0 = 100 mPa)"),
            "T_b, fluid traction on the construct at x = L (1.0 = 0.1 Pa)"
        );
        assert_eq!(plain("speed 5e-3 cm/s."), "speed 50 µm/s.");
        assert_eq!(plain("(10 mPa)/μ"), "(0.01 Pa)/μ");
        // Words that are not a number before a unit are left alone.
        assert_eq!(plain("in mPa, or x mPa"), "in mPa, or x mPa");
        assert_eq!(plain("k_g = 1e-5 1/s"), "k_g = 1e-5 1/s");
    }
}
