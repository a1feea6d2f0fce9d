//! How numbers are shown: each quantity in the unit a student reads (fractions in %, O₂
//! as a percentage of saturation, pressure in Pa, ξ's anisotropic time share in %), three
//! significant digits, and values below the solver's noise floor shown as 0.

use super::super::history::Field;
use crate::model::laws;
use crate::model::params::Params;

/// The factor from the model's value (CGS) to the shown one, and the shown unit.
pub fn scale(field: Field, params: &Params) -> (f64, &'static str) {
    match field {
        // The anisotropic time share (history::Field::Xi).
        Field::Xi | Field::PhiN | Field::PhiV | Field::PhiQ | Field::PhiEcm => (100.0, "%"),
        Field::C => (100.0 / params.oxygen.c_sat, "% sat"),
        // r as a multiple of the switch's threshold r̄: above 1 the node is anisotropic.
        Field::R => (1.0 / params.isotropy_threshold_strain(), ""),
        // 1 Pa = 10 dyne/cm².
        Field::P => (0.1, "Pa"),
    }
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
}
