//! The parameters the `e` panel can change, and how a key press changes each one.

use crate::model::params::Params;

/// How `←`/`→` change a value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Nudge {
    /// Divide / multiply by this factor (rates, coefficients). From 0, `→` goes to `seed`;
    /// `←` below `seed`/100 goes to 0.
    Factor { factor: f64, seed: f64 },
    /// Subtract / add this step (fractions); never below `min`.
    Step { step: f64, min: f64 },
}

/// One editable parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knob {
    /// The dotted key, as in a preset file.
    pub key: &'static str,
    /// Unit, for display.
    pub unit: &'static str,
    pub nudge: Nudge,
}

const fn factor(key: &'static str, unit: &'static str, factor: f64, seed: f64) -> Knob {
    Knob {
        key,
        unit,
        nudge: Nudge::Factor { factor, seed },
    }
}

const fn step(key: &'static str, unit: &'static str, step: f64, min: f64) -> Knob {
    Knob {
        key,
        unit,
        nudge: Nudge::Step { step, min },
    }
}

/// Every editable parameter, in panel order.
pub const KNOBS: &[Knob] = &[
    step("time.end_days", "days", 5.0, 0.0),
    factor("time.dt_hours", "h", 2.0, 1.0),
    factor("domain.elements", "", 2.0, 100.0),
    factor("culture.traction", "dyne/cm²", 1.5, 1.0),
    factor("culture.inflow_velocity", "cm/s", 1.5, 5e-3),
    factor("culture.c_ext", "g/cm³", 2.0, 6.4e-6),
    step("initial.a_n", "–", 0.005, 0.0),
    step("initial.a_v", "–", 0.001, 0.0),
    step("initial.a_q", "–", 0.001, 0.0),
    step("initial.a_ecm", "–", 0.001, 0.0),
    factor("initial.c0", "g/cm³", 2.0, 5e-6),
    factor("cells.k_g", "1/s", 10.0, 1e-7),
    factor("cells.beta", "1/s", 1.5, 1e-5),
    factor("cells.k_apo", "1/s", 1.5, 3.858e-7),
    factor("cells.k_qui", "1/s", 1.5, 3.858e-7),
    factor("cells.k_deg", "1/s", 1.5, 7.7e-7),
    factor("cells.e", "–", 1.5, 20.0),
    factor("cells.k_gag", "cm⁶/(cell s g)", 1.5, 8.61e-11),
    step("cells.phi_ecm_max", "–", 0.01, 0.0),
    factor("oxygen.r_n", "g/(cm³ s)", 1.5, 3.9e-8),
    factor("oxygen.r_v", "g/(cm³ s)", 1.5, 3.9e-8),
    factor("oxygen.r_q", "g/(cm³ s)", 1.5, 1e-8),
    factor("oxygen.k_half", "g/cm³", 1.5, 3.2e-6),
    factor("oxygen.c_thr", "g/cm³", 1.5, 1.6e-6),
    step("mechanics.g_star", "–", 1e-4, -0.9),
    factor("mechanics.isotropy_threshold", "dyne/cm²", 1.5, 0.1),
    factor("mechanics.k_ref", "cm³ s/g", 1.5, 1.67e-5),
    factor("mechanics.mu", "dyne/cm²", 1.5, 1.8248e3),
    factor("mechanics.lambda", "dyne/cm²", 1.5, 5.1937e3),
];

/// A mutable view of the f64 parameter called `key`.
fn slot<'a>(p: &'a mut Params, key: &str) -> Option<&'a mut f64> {
    Some(match key {
        "time.end_days" => &mut p.time.end_days,
        "time.dt_hours" => &mut p.time.dt_hours,
        "culture.traction" => &mut p.culture.traction,
        "culture.inflow_velocity" => &mut p.culture.inflow_velocity,
        "culture.c_ext" => &mut p.culture.c_ext,
        "initial.a_n" => &mut p.initial.a_n,
        "initial.a_v" => &mut p.initial.a_v,
        "initial.a_q" => &mut p.initial.a_q,
        "initial.a_ecm" => &mut p.initial.a_ecm,
        "initial.c0" => &mut p.initial.c0,
        "cells.k_g" => &mut p.cells.k_g,
        "cells.beta" => &mut p.cells.beta,
        "cells.k_apo" => &mut p.cells.k_apo,
        "cells.k_qui" => &mut p.cells.k_qui,
        "cells.k_deg" => &mut p.cells.k_deg,
        "cells.e" => &mut p.cells.e,
        "cells.k_gag" => &mut p.cells.k_gag,
        "cells.phi_ecm_max" => &mut p.cells.phi_ecm_max,
        "oxygen.r_n" => &mut p.oxygen.r_n,
        "oxygen.r_v" => &mut p.oxygen.r_v,
        "oxygen.r_q" => &mut p.oxygen.r_q,
        "oxygen.k_half" => &mut p.oxygen.k_half,
        "oxygen.c_thr" => &mut p.oxygen.c_thr,
        "mechanics.g_star" => &mut p.mechanics.g_star,
        "mechanics.isotropy_threshold" => &mut p.mechanics.isotropy_threshold,
        "mechanics.k_ref" => &mut p.mechanics.k_ref,
        "mechanics.mu" => &mut p.mechanics.mu,
        "mechanics.lambda" => &mut p.mechanics.lambda,
        _ => return None,
    })
}

/// `v` rounded to 6 significant digits, so that ×10 then ÷10 lands where it started.
fn round_sig(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    format!("{v:.5e}").parse().unwrap_or(v)
}

impl Knob {
    /// The current value in `p`.
    pub fn get(&self, p: &Params) -> f64 {
        if self.key == "domain.elements" {
            return p.domain.elements as f64;
        }
        let mut q = p.clone();
        slot(&mut q, self.key).map_or(f64::NAN, |v| *v)
    }

    /// Sets the value in `p` (rounded for integer parameters).
    pub fn set(&self, p: &mut Params, v: f64) {
        if self.key == "domain.elements" {
            p.domain.elements = v.round().clamp(0.0, 1e9) as usize;
        } else if let Some(s) = slot(p, self.key) {
            *s = v;
        }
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
