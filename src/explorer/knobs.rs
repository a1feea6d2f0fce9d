//! The parameters the `e` panel can change, and how a key press changes each one.

use crate::model::params::Params;
use crate::schema;

/// How `←`/`→` change a value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Nudge {
    /// Divide / multiply by this factor (rates, coefficients). From 0, `→` goes to `seed`;
    /// `←` below `seed`/100 goes to 0.
    Factor {
        /// The factor, > 1.
        factor: f64,
        /// Where `→` goes from 0.
        seed: f64,
    },
    /// Subtract / add this step (fractions); never below `min`.
    Step {
        /// The step, in the parameter's units.
        step: f64,
        /// The lowest value.
        min: f64,
    },
}

/// One editable parameter: a key of [`schema::KEYS`] (where its units, range and field
/// are) and how the panel changes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knob {
    /// The dotted key, as in a preset file.
    pub key: &'static str,
    /// How `←`/`→` change it.
    pub nudge: Nudge,
}

const fn factor(key: &'static str, factor: f64, seed: f64) -> Knob {
    Knob {
        key,
        nudge: Nudge::Factor { factor, seed },
    }
}

const fn step(key: &'static str, step: f64, min: f64) -> Knob {
    Knob {
        key,
        nudge: Nudge::Step { step, min },
    }
}

/// Every editable parameter, in panel order.
pub const KNOBS: &[Knob] = &[
    step("time.end_days", 5.0, 0.0),
    factor("time.dt_hours", 2.0, 1.0),
    factor("domain.elements", 2.0, 100.0),
    factor("culture.traction", 1.5, 1.0),
    factor("culture.inflow_velocity", 1.5, 5e-3),
    factor("culture.c_ext", 2.0, 6.4e-6),
    step("initial.a_n", 0.005, 0.0),
    step("initial.a_v", 0.001, 0.0),
    step("initial.a_q", 0.001, 0.0),
    step("initial.a_ecm", 0.001, 0.0),
    factor("initial.c0", 2.0, 5e-6),
    factor("cells.k_g", 10.0, 1e-7),
    factor("cells.beta", 1.5, 1e-5),
    factor("cells.k_apo", 1.5, 3.858e-7),
    factor("cells.k_qui", 1.5, 3.858e-7),
    factor("cells.k_deg", 1.5, 7.7e-7),
    factor("cells.e", 1.5, 20.0),
    factor("cells.k_gag", 1.5, 8.61e-11),
    step("cells.phi_ecm_max", 0.01, 0.0),
    factor("oxygen.r_n", 1.5, 3.9e-8),
    factor("oxygen.r_v", 1.5, 3.9e-8),
    factor("oxygen.r_q", 1.5, 1e-8),
    factor("oxygen.k_half", 1.5, 3.2e-6),
    factor("oxygen.c_thr", 1.5, 1.6e-6),
    step("mechanics.g_star", 1e-4, -0.9),
    factor("mechanics.isotropy_threshold", 1.5, 0.1),
    factor("mechanics.k_ref", 1.5, 1.67e-5),
    factor("mechanics.mu", 1.5, 1.8248e3),
    factor("mechanics.lambda", 1.5, 5.1937e3),
];

/// `v` rounded to 6 significant digits, so that ×10 then ÷10 lands where it started.
fn round_sig(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    format!("{v:.5e}").parse().unwrap_or(v)
}

impl Knob {
    /// The declaration of the knob's key (every knob names a number key: tested).
    fn doc(&self) -> &'static schema::KeyDoc {
        schema::doc(self.key).expect("knobs name declared keys")
    }

    /// Units, for display.
    pub fn unit(&self) -> &'static str {
        self.doc().units
    }

    /// The current value in `p`.
    pub fn get(&self, p: &Params) -> f64 {
        self.doc().get(p).unwrap_or(f64::NAN)
    }

    /// Sets the value in `p` (rounded for whole-number parameters).
    pub fn set(&self, p: &mut Params, v: f64) {
        self.doc().set(p, v);
    }

    /// One `→` (`up`) or `←` press.
    pub fn nudge(&self, p: &mut Params, up: bool) {
        let v = self.get(p);
        let new = match self.nudge {
            Nudge::Factor { factor, seed } => {
                if v == 0.0 {
                    if up { seed } else { 0.0 }
                } else if up {
                    v * factor
                } else if v / factor < seed / 100.0 {
                    0.0
                } else {
                    v / factor
                }
            }
            Nudge::Step { step, min } => {
                let n = ((v / step).round() + if up { 1.0 } else { -1.0 }) * step;
                n.max(min)
            }
        };
        self.set(p, round_sig(new));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_knob_names_a_declared_number_key_once() {
        for (i, k) in KNOBS.iter().enumerate() {
            let d = schema::doc(k.key).unwrap_or_else(|| panic!("{} is not declared", k.key));
            assert!(
                matches!(d.access, schema::Access::Number { .. }),
                "{}",
                k.key
            );
            assert!(
                KNOBS[i + 1..].iter().all(|o| o.key != k.key),
                "{} twice",
                k.key
            );
        }
    }

    #[test]
    fn every_knob_reads_and_writes_its_parameter() {
        let p = Params::default();
        for k in KNOBS {
            let v = k.get(&p);
            assert!(v.is_finite(), "{}", k.key);
            let mut q = p.clone();
            k.set(&mut q, v + 1.0);
            assert_ne!(q, p, "{}", k.key);
        }
    }

    #[test]
    fn nudges_undo_and_fractions_step() {
        let mut p = Params::default();
        p.cells.k_g = 1e-7;
        let kg = KNOBS.iter().find(|k| k.key == "cells.k_g").unwrap();
        kg.nudge(&mut p, true);
        kg.nudge(&mut p, true);
        assert_eq!(p.cells.k_g, 1e-5);
        kg.nudge(&mut p, false);
        kg.nudge(&mut p, false);
        assert_eq!(p.cells.k_g, 1e-7);
        let an = KNOBS.iter().find(|k| k.key == "initial.a_n").unwrap();
        an.nudge(&mut p, true);
        assert_eq!(p.initial.a_n, 0.01);
        for _ in 0..5 {
            an.nudge(&mut p, false);
        }
        assert_eq!(p.initial.a_n, 0.0);
        let tb = KNOBS.iter().find(|k| k.key == "culture.traction").unwrap();
        p.culture.traction = 0.0;
        tb.nudge(&mut p, true);
        assert_eq!(p.culture.traction, 1.0);
    }
}
