//! Units: the CGS unit of every parameter and field, and the one set of conversions to
//! the units people read (%, % of c_sat, Pa, µm/s, days), used by every view and writer.
//!
//! Preset files, the schema and `check --explain` keep CGS, the file format
//! ([`Unit::cgs`]). On screen, volume fractions (and ξ's anisotropic time share) are in %,
//! O₂ concentrations in % of saturation (`% sat`, of `oxygen.c_sat`), stresses and
//! pressure in Pa (1 Pa = 10 dyne/cm²), speeds in µm/s, times in days and the time step in
//! hours ([`Unit::shown`], [`FieldUnit::scale`]). Rates stay in 1/s, as the paper and the
//! presets' descriptions give them (k_g = 1e-5 1/s): in 1/day every rate would differ from
//! the paper's tables. What has no plainer unit stays CGS (permeability cm³ s/g, O₂ uptake
//! g/(cm³ s), k_GAG). [`plain`] does the same in free text (a preset's description, a
//! key's meaning).

use crate::model::laws;
use crate::model::params::Params;

/// The CGS unit of a parameter, as the schema declares it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// A plain number (–).
    Dimensionless,
    /// A volume fraction (–), shown in %.
    VolumeFraction,
    /// A named option.
    Choice,
    /// cm.
    Centimetre,
    /// cm³.
    CubicCentimetre,
    /// s, shown in days.
    Second,
    /// h (the time step).
    Hour,
    /// days.
    Day,
    /// 1/s (rates).
    PerSecond,
    /// dyne/cm² (stresses, pressure, traction), shown in Pa.
    DynePerSquareCentimetre,
    /// dyne s/cm² (viscosity of the solid), shown in Pa s.
    DyneSecondPerSquareCentimetre,
    /// cm/s (speeds), shown in µm/s.
    CentimetrePerSecond,
    /// g/cm³ of dissolved O₂, shown in % of `oxygen.c_sat`.
    Oxygen,
    /// g/cm³ of the saturation concentration c_sat itself, shown in g/cm³: the
    /// reference of % sat.
    Saturation,
    /// cm²/s (diffusivities).
    SquareCentimetrePerSecond,
    /// g/(cm³ s) (O₂ uptake).
    UptakeRate,
    /// cm⁶/(cell s g) (GAG synthesis).
    GagRate,
    /// cm³ s/g (permeability).
    Permeability,
    /// g/(cm s) (fluid viscosity).
    FluidViscosity,
}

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
pub(crate) const SAT: &str = "% sat";

/// g/cm³ in % of `c_sat` (in g/cm³ when `c_sat` is not positive).
fn of_saturation(params: &Params) -> (f64, &'static str) {
    let c_sat = params.oxygen.c_sat;
    if c_sat > 0.0 && c_sat.is_finite() {
        (100.0 / c_sat, SAT)
    } else {
        (1.0, "g/cm³")
    }
}

impl Unit {
    /// The unit as preset files and `check --explain` write it ("–" for a plain number
    /// or a fraction, "choice" for a named option).
    pub const fn cgs(self) -> &'static str {
        match self {
            Unit::Dimensionless | Unit::VolumeFraction => "–",
            Unit::Choice => "choice",
            Unit::Centimetre => "cm",
            Unit::CubicCentimetre => "cm³",
            Unit::Second => "s",
            Unit::Hour => "h",
            Unit::Day => "days",
            Unit::PerSecond => "1/s",
            Unit::DynePerSquareCentimetre => "dyne/cm²",
            Unit::DyneSecondPerSquareCentimetre => "dyne s/cm²",
            Unit::CentimetrePerSecond => "cm/s",
            Unit::Oxygen | Unit::Saturation => "g/cm³",
            Unit::SquareCentimetrePerSecond => "cm²/s",
            Unit::UptakeRate => "g/(cm³ s)",
            Unit::GagRate => "cm⁶/(cell s g)",
            Unit::Permeability => "cm³ s/g",
            Unit::FluidViscosity => "g/(cm s)",
        }
    }

    /// The factor from a value in this unit (CGS, as a file gives it) to the one on
    /// screen, and the unit shown ("" for a plain number or a named option).
    pub fn shown(self, params: &Params) -> (f64, &'static str) {
        match self {
            Unit::VolumeFraction => PERCENT,
            Unit::Dimensionless | Unit::Choice => (1.0, ""),
            Unit::Oxygen => of_saturation(params),
            Unit::DynePerSquareCentimetre => PASCAL,
            Unit::DyneSecondPerSquareCentimetre => PASCAL_SECOND,
            Unit::CentimetrePerSecond => MICRONS_PER_SECOND,
            Unit::Second => DAYS,
            other => (1.0, other.cgs()),
        }
    }

    /// The CGS unit as a value's suffix: "" for a plain number, a fraction or a choice.
    pub fn cgs_suffix(self) -> &'static str {
        match self {
            Unit::Dimensionless | Unit::VolumeFraction | Unit::Choice => "",
            other => other.cgs(),
        }
    }
}

/// How a field of the solution is shown: the unit of its values on screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldUnit {
    /// A volume fraction or a time share, in %.
    Percent,
    /// O₂, in % of `oxygen.c_sat`.
    Oxygen,
    /// The strain measure r as a multiple of the switch's threshold r̄ (above 1 the node
    /// is anisotropic).
    OverIsotropyThreshold,
    /// φ_v + φ_q + φ_ECM times their growth strain g, over r̄: on the scale of r/r̄.
    GrowthOverIsotropyThreshold,
    /// Pressure, in Pa.
    Pressure,
}

/// The growth strain g every species has under the growth law of `params` (g* for the
/// constant law, 0 for none: the laws give the four the same strain).
fn uniform_growth_strain(params: &Params) -> f64 {
    let law = crate::model::GrowthLaw::from_mechanics(&params.mechanics);
    law.strains(&nalgebra::Vector4::zeros())[laws::V]
}

impl FieldUnit {
    /// The factor from the model's value (CGS) to the shown one, and the shown unit.
    pub fn scale(self, params: &Params) -> (f64, &'static str) {
        match self {
            FieldUnit::Percent => PERCENT,
            FieldUnit::Oxygen => of_saturation(params),
            FieldUnit::OverIsotropyThreshold => (1.0 / params.isotropy_threshold_strain(), ""),
            FieldUnit::GrowthOverIsotropyThreshold => (
                uniform_growth_strain(params) / params.isotropy_threshold_strain(),
                "",
            ),
            FieldUnit::Pressure => PASCAL,
        }
    }

    /// The smallest |value| (CGS) that is not rounding: for p, `solver.tol` × H_A, the
    /// pressure of one tolerance of relative strain in a solid of stiffness H_A
    /// (9e-5 dyne/cm² with the paper's values; a static culture's p is ~1e-7 of noise, a
    /// perfused one's 1 to 1e4). Other fields have no floor.
    pub fn noise_floor(self, params: &Params) -> f64 {
        match self {
            FieldUnit::Pressure => params.solver.tol * laws::oedometric_modulus(&params.mechanics),
            _ => 0.0,
        }
    }
}

/// The factor from the model's value of `field` (CGS) to the shown one, and the shown
/// unit.
pub fn scale(field: impl Into<FieldUnit>, params: &Params) -> (f64, &'static str) {
    field.into().scale(params)
}

/// The smallest |value| of `field` that is not rounding ([`FieldUnit::noise_floor`]).
pub fn noise_floor(field: impl Into<FieldUnit>, params: &Params) -> f64 {
    field.into().noise_floor(params)
}

/// `v` with the noise floor applied: 0 when below it.
pub(crate) fn floored(field: impl Into<FieldUnit>, params: &Params, v: f64) -> f64 {
    if v.abs() < noise_floor(field, params) {
        0.0
    } else {
        v
    }
}

/// "0" for zero and Rust's own text for NaN and ±∞, the cases every number format here
/// shares; `None` for any other value.
pub(crate) fn special(v: f64) -> Option<String> {
    if v == 0.0 {
        Some("0".into())
    } else if !v.is_finite() {
        Some(format!("{v}"))
    } else {
        None
    }
}

/// A number in few characters: plain when moderate, else scientific (the parameter
/// panel's format: `1.000e-5`, `0.1`, `182.48`).
pub(crate) fn num(v: f64) -> String {
    if let Some(s) = special(v) {
        return s;
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// Three significant digits: plain between 0.01 and 10⁴, else scientific.
pub(crate) fn sig3(v: f64) -> String {
    if let Some(s) = special(v) {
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
pub fn show(field: impl Into<FieldUnit>, params: &Params, v: f64) -> String {
    let field = field.into();
    let (factor, unit) = scale(field, params);
    with_unit(sig3(floored(field, params, v) * factor), unit)
}

/// `number unit`, or the number alone for a plain one.
pub(crate) fn with_unit(value: String, unit: &str) -> String {
    if unit.is_empty() {
        value
    } else {
        format!("{value} {unit}")
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::schema::Key;

    fn key(name: &str) -> Key {
        Key::parse(name).unwrap()
    }

    #[test]
    fn three_digits_in_the_readers_units() {
        let p = Params::default();
        assert_eq!(show(FieldUnit::Percent, &p, 7.294e-3), "0.729 %");
        assert_eq!(show(FieldUnit::Percent, &p, 0.0482), "4.82 %");
        assert_eq!(show(FieldUnit::Percent, &p, 8.208e-5), "8.21e-3 %");
        assert_eq!(show(FieldUnit::Oxygen, &p, 6.17e-6), "96.4 % sat");
        assert_eq!(show(FieldUnit::Pressure, &p, 3021.7787), "302 Pa");
        assert_eq!(show(FieldUnit::Pressure, &p, 12.0), "1.20 Pa");
        // Noise is 0, a real pressure is not.
        assert_eq!(show(FieldUnit::Pressure, &p, -2.769e-16), "0 Pa");
        assert_eq!(show(FieldUnit::Pressure, &p, 1.24e-7), "0 Pa");
        assert_eq!(show(FieldUnit::Pressure, &p, 0.5), "0.0500 Pa");
        assert_eq!(show(FieldUnit::Percent, &p, 0.25), "25.0 %");
        assert_eq!(sig3(123456.0), "1.23e5");
        assert_eq!(sig3(-0.01234), "-0.0123");
        assert_eq!(num(1e-5), "1.000e-5");
        assert_eq!(num(182.48), "182.48");
        assert_eq!(num(0.0), "0");
    }

    /// Every screen's units for the keys: the strips' (%, % sat, Pa), µm/s, days and hours.
    #[test]
    fn keys_are_shown_in_the_strips_units() {
        let p = Params::default();
        let shown = |name: &str| {
            let k = key(name);
            format!("{} {}", k.shown_value(&p), k.shown(&p).1)
                .trim()
                .to_string()
        };
        assert_eq!(key("culture.traction").shown(&p), (0.1, "Pa"));
        assert_eq!(key("culture.inflow_velocity").shown(&p), (1e4, "µm/s"));
        assert_eq!(key("culture.c_ext").shown(&p).1, SAT);
        assert_eq!(
            key("culture.c_ext").shown(&p).1,
            FieldUnit::Oxygen.scale(&p).1
        );
        assert_eq!(
            key("mechanics.mu").shown(&p).1,
            FieldUnit::Pressure.scale(&p).1
        );
        assert_eq!(
            key("initial.a_n").shown(&p).1,
            FieldUnit::Percent.scale(&p).1
        );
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
        assert_eq!(key("culture.inflow_velocity").shown_value(&q), "50");
        // Without a saturation to refer to, O₂ stays in g/cm³.
        q.oxygen.c_sat = 0.0;
        assert_eq!(key("culture.c_ext").shown(&q), (1.0, "g/cm³"));
        assert_eq!(FieldUnit::Oxygen.scale(&q), (1.0, "g/cm³"));
        // Every key has a unit on screen, and a number key a finite factor.
        for k in Key::all() {
            let (f, _) = k.shown(&p);
            assert!(f.is_finite() && f > 0.0, "{k}");
            assert!(!k.shown_value(&p).is_empty(), "{k}");
        }
    }

    #[test]
    fn changes_say_symbol_values_and_unit() {
        let was = Params::default();
        let mut now = was.clone();
        now.cells.k_g = 1e-6;
        now.culture.traction = 1.5;
        now.mechanics.kinematics = crate::model::params::Kinematics::Small;
        let said = |f: fn(Key, &Params, &Params) -> Option<String>| -> Vec<String> {
            Key::all().filter_map(|k| f(k, &was, &now)).collect()
        };
        assert_eq!(
            said(Key::change),
            [
                "T_b 0 → 0.15 Pa",
                "k_g 1.000e-5 → 1.000e-6 1/s",
                "kinematics finite → small"
            ]
        );
        assert_eq!(
            said(Key::file_change),
            [
                "culture.traction 0 → 1.5 dyne/cm²",
                "cells.k_g 1.000e-5 → 1.000e-6 1/s",
                "mechanics.kinematics finite → small"
            ]
        );
        // The file's text, on screen, is in the screen's units.
        assert_eq!(
            plain(&said(Key::file_change).join(", ")),
            "culture.traction 0 → 0.15 Pa, cells.k_g 1.000e-5 → 1.000e-6 1/s, \
             mechanics.kinematics finite → small"
        );
        assert_eq!(key("cells.k_g").change(&was, &was), None);
        assert_eq!(key("cells.phi_ecm_max").symbol(), "φ_ECM,max");
        assert_eq!(
            key("mechanics.isotropy_threshold").symbol(),
            "isotropy_threshold"
        );
        assert_eq!(key("solver.tol").symbol(), "tol");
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
