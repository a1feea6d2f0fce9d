//! The parameters the `e` panel can change, and how a key press changes each one.

use crate::model::params::Params;
use crate::model::schema::{self, Key, SetErrorKind, Value};

/// How `←`/`→` change a value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Nudge {
    /// Divide / multiply by this factor (rates, coefficients), on the ladder
    /// `seed` × `factor`ⁿ down to its lowest rung, the first at or below `seed`/100 that
    /// the key allows ([`Knob::bottom`]): `←` from the lowest rung goes to 0 (where the key
    /// allows 0; else it stays) and `→` from 0 back to it, so that `←` and `→` undo each
    /// other everywhere. A value off the ladder (from a file) is multiplied and divided as
    /// it is.
    Factor {
        /// The factor, > 1.
        factor: f64,
        /// A rung of the ladder (the paper's value).
        seed: f64,
    },
    /// Subtract / add this step (fractions), on the multiples of `step` (a value off them
    /// moves by `step` as it is); never below `min`.
    Step {
        /// The step, in the parameter's units.
        step: f64,
        /// The lowest value.
        min: f64,
    },
    /// A named option: `→` the next of its names ([`schema::Range::Choices`]), `←` the
    /// previous one, round and round.
    Choice,
}

/// One editable parameter: a key of the schema (where its unit, range and field are) and
/// how the panel changes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knob {
    /// The key.
    pub key: Key,
    /// How `←`/`→` change it.
    pub nudge: Nudge,
}

const fn factor(key: &'static str, factor: f64, seed: f64) -> Knob {
    Knob {
        key: Key::named(key),
        nudge: Nudge::Factor { factor, seed },
    }
}

const fn step(key: &'static str, step: f64, min: f64) -> Knob {
    Knob {
        key: Key::named(key),
        nudge: Nudge::Step { step, min },
    }
}

const fn choice(key: &'static str) -> Knob {
    Knob {
        key: Key::named(key),
        nudge: Nudge::Choice,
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
    choice("mechanics.kinematics"),
    choice("solver.switch_timing"),
    choice("time.scheme"),
    choice("oxygen.scheme"),
];

/// `v` rounded to 6 significant digits, so that ×10 then ÷10 lands where it started.
fn round_sig(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    format!("{v:.5e}").parse().unwrap_or(v)
}

impl Knob {
    /// The declaration of the knob's key.
    pub fn doc(&self) -> &'static schema::KeyDoc {
        self.key.doc()
    }

    /// The unit the value is shown in ([`Key::shown`]); "" for a plain number or a named
    /// option.
    pub fn unit(&self, p: &Params) -> &'static str {
        self.key.shown(p).1
    }

    /// The names of a named option, in the schema's order (none for a number).
    pub fn names(&self) -> &'static [&'static str] {
        match self.doc().slot {
            schema::Slot::Choice { names, .. } => names,
            _ => &[],
        }
    }

    /// The current value in `p` (NaN for a named option: see [`Self::text`]).
    pub fn get(&self, p: &Params) -> f64 {
        p.get(self.key).number()
    }

    /// The value in `p` as shown: a number in the unit of [`Self::unit`], or a named
    /// option's name.
    pub fn text(&self, p: &Params) -> String {
        self.key.shown_value(p)
    }

    /// True when the value differs between `p` and `q`.
    pub fn differs(&self, p: &Params, q: &Params) -> bool {
        match self.nudge {
            Nudge::Choice => self.text(p) != self.text(q),
            _ => self.get(p) != self.get(q),
        }
    }

    /// Sets the value in `p` (rounded for whole-number parameters) through the one
    /// setter, [`Params::set`]. A value outside the key's own range is refused, `p` left
    /// as it is (what the keys allow together, the panel says after the edit, from
    /// [`Params::validate`]).
    pub fn set(&self, p: &mut Params, v: f64) -> Result<(), SetErrorKind> {
        let value = Value::of_number(self.key, v).ok_or(SetErrorKind::OutOfRange {
            key: self.key,
            value: v.to_string(),
        })?;
        p.set(self.key, value)
    }

    /// `v` as `p` would hold it once set: rounded to 6 significant digits, and to a whole
    /// number for a count.
    fn stored(&self, p: &Params, v: f64) -> f64 {
        let mut q = p.clone();
        match self.set(&mut q, round_sig(v)) {
            Ok(()) => self.get(&q),
            Err(_) => v,
        }
    }

    /// The lowest rung of a factor's ladder, as an index n of `seed` × `factor`ⁿ: the
    /// first at or below `seed`/100 (1e-9 for k_g, seed 1e-7 and ×10), or above it the
    /// first the key allows (2 for `domain.elements`). `None` for other knobs.
    fn bottom_rung(&self) -> Option<i32> {
        match self.nudge {
            Nudge::Factor { factor, seed } => {
                let lowest = -(100f64.ln() / factor.ln()).ceil() as i32;
                // The first rung from there up that the key allows (`domain.elements`: 2).
                let allowed = |n: &i32| {
                    Value::of_number(self.key, round_sig(seed * factor.powi(*n)))
                        .is_some_and(|v| self.doc().range.holds(v.number()))
                };
                (lowest..=0).find(allowed).or(Some(lowest))
            }
            _ => None,
        }
    }

    /// Rung `n` of a factor's ladder, as `p` holds it.
    fn rung(&self, p: &Params, n: i32) -> f64 {
        match self.nudge {
            Nudge::Factor { factor, seed } => self.stored(p, seed * factor.powi(n)),
            _ => f64::NAN,
        }
    }

    /// The index of the rung `v` is on, if it is on the ladder.
    fn rung_of(&self, p: &Params, v: f64) -> Option<i32> {
        let (Nudge::Factor { factor, seed }, Some(bottom)) = (self.nudge, self.bottom_rung())
        else {
            return None;
        };
        if v <= 0.0 || !v.is_finite() {
            return None;
        }
        let n = ((v / seed).ln() / factor.ln()).round() as i32;
        (n >= bottom && self.rung(p, n) == v).then_some(n)
    }

    /// The lowest value `←` leaves for the floor (0, or a step's `min`) and `→` comes
    /// back to: a factor's lowest rung, a step's `min` + `step`. `None` for a named
    /// option.
    pub fn bottom(&self, p: &Params) -> Option<f64> {
        match self.nudge {
            Nudge::Factor { .. } => self.bottom_rung().map(|n| self.rung(p, n)),
            Nudge::Step { step, min } => Some(self.stored(p, min + step)),
            Nudge::Choice => None,
        }
    }

    /// The value `←` stops at: 0 for a factor, `min` for a step, when the key allows it;
    /// `None` for a named option and for a key that does not (`←` then stops at the
    /// bottom, [`Self::bottom`]).
    pub fn floor(&self) -> Option<f64> {
        let floor = match self.nudge {
            Nudge::Factor { .. } => 0.0,
            Nudge::Step { min, .. } => min,
            Nudge::Choice => return None,
        };
        self.doc().range.holds(floor).then_some(floor)
    }

    /// One `→` (`up`) or `←` press. `←` and `→` undo each other, except where `←` stops
    /// at the floor (0, or a step's `min`), and from a value off the ladder (or the steps)
    /// that `←` takes to the floor: `→` goes back to the bottom ([`Self::bottom`]) then.
    /// A press that would leave the key's own range changes nothing and says why: the
    /// value stops at its bound.
    pub fn nudge(&self, p: &mut Params, up: bool) -> Result<(), SetErrorKind> {
        let v = self.get(p);
        let new = match self.nudge {
            Nudge::Factor { factor, .. } => {
                let bottom = self.bottom(p).unwrap_or(0.0);
                match (self.rung_of(p, v), up) {
                    (_, true) if v <= 0.0 => bottom,
                    (_, false) if v <= 0.0 => v,
                    (Some(n), true) => self.rung(p, n + 1),
                    (Some(n), false) if n > self.bottom_rung().unwrap_or(n) => self.rung(p, n - 1),
                    (Some(_), false) => 0.0,
                    (None, true) => v * factor,
                    // Off the ladder: below the lowest rung is 0.
                    (None, false) if v / factor < bottom => 0.0,
                    (None, false) => v / factor,
                }
            }
            Nudge::Step { step, min } => {
                let n = (v / step).round();
                let on_grid = (v - n * step).abs() <= 1e-9 * step;
                let sign = if up { 1.0 } else { -1.0 };
                let next = if on_grid {
                    (n + sign) * step
                } else {
                    v + sign * step
                };
                next.max(min)
            }
            Nudge::Choice => {
                let names = self.names();
                let now = p.get(self.key);
                let i = names.iter().position(|n| Value::Choice(n) == now);
                let n = names.len().max(1);
                let next = match (i, up) {
                    (Some(i), true) => (i + 1) % n,
                    (Some(i), false) => (i + n - 1) % n,
                    (None, _) => 0,
                };
                return match names.get(next) {
                    Some(name) => p.set(self.key, Value::Choice(name)),
                    None => Ok(()),
                };
            }
        };
        if new == v {
            return Ok(());
        }
        self.set(p, round_sig(new))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_knob_names_a_declared_key_of_its_kind_once() {
        for (i, k) in KNOBS.iter().enumerate() {
            let d = k.key.doc();
            let choice = k.nudge == Nudge::Choice;
            assert_eq!(
                matches!(d.slot, schema::Slot::Choice { .. }),
                choice,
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
            if k.nudge == Nudge::Choice {
                let mut q = p.clone();
                k.nudge(&mut q, true).unwrap();
                assert_ne!(q, p, "{}", k.key);
                assert_ne!(k.text(&q), k.text(&p), "{}", k.key);
                continue;
            }
            let v = k.get(&p);
            assert!(v.is_finite(), "{}", k.key);
            let mut q = p.clone();
            let w = if v == 0.0 { 1e-3 } else { v / 2.0 };
            k.set(&mut q, w).unwrap();
            assert_ne!(q, p, "{}", k.key);
            // Outside the key's own range nothing is set.
            for bad in k.doc().range.outside() {
                let mut r = p.clone();
                assert!(k.set(&mut r, bad).is_err(), "{} = {bad}", k.key);
                assert_eq!(r, p, "{}", k.key);
            }
        }
    }

    /// The keys the schema calls live are the panel's keys that may change during a run.
    #[test]
    fn the_live_keys_are_the_knobs_that_may_change_during_a_run() {
        use crate::model::schema::Access;
        for key in Key::all() {
            let knob = KNOBS.iter().any(|k| k.key == key);
            assert_eq!(
                key.access() == Access::Live,
                knob && key.access() != Access::File,
                "{key}"
            );
        }
    }

    #[test]
    fn nudges_undo_and_fractions_step() {
        let mut p = Params::default();
        p.cells.k_g = 1e-7;
        let kg = KNOBS.iter().find(|k| k.key.name() == "cells.k_g").unwrap();
        kg.nudge(&mut p, true).unwrap();
        kg.nudge(&mut p, true).unwrap();
        assert_eq!(p.cells.k_g, 1e-5);
        kg.nudge(&mut p, false).unwrap();
        kg.nudge(&mut p, false).unwrap();
        assert_eq!(p.cells.k_g, 1e-7);
        let an = KNOBS
            .iter()
            .find(|k| k.key.name() == "initial.a_n")
            .unwrap();
        an.nudge(&mut p, true).unwrap();
        assert_eq!(p.initial.a_n, 0.01);
        for _ in 0..5 {
            an.nudge(&mut p, false).unwrap();
        }
        assert_eq!(p.initial.a_n, 0.0);
        let tb = KNOBS
            .iter()
            .find(|k| k.key.name() == "culture.traction")
            .unwrap();
        p.culture.traction = 0.0;
        tb.nudge(&mut p, true).unwrap();
        // The lowest rung, 1/1.5¹² dyne/cm²; twelve more → reach the seed.
        assert_eq!(p.culture.traction, 7.70735e-3);
        for _ in 0..12 {
            tb.nudge(&mut p, true).unwrap();
        }
        assert_eq!(p.culture.traction, 1.0);
    }

    /// `k_g`: 1e-7 ← 1e-8 ← 1e-9 ← 0 and back the same way (it went 1e-9 → 0 → 1e-7).
    #[test]
    fn the_k_g_ladder_comes_back_the_way_it_went() {
        let kg = KNOBS.iter().find(|k| k.key.name() == "cells.k_g").unwrap();
        let mut p = Params::default();
        p.cells.k_g = 1e-7;
        let mut down = Vec::new();
        for _ in 0..4 {
            kg.nudge(&mut p, false).unwrap();
            down.push(p.cells.k_g);
        }
        assert_eq!(down, [1e-8, 1e-9, 0.0, 0.0]);
        let mut up = Vec::new();
        for _ in 0..3 {
            kg.nudge(&mut p, true).unwrap();
            up.push(p.cells.k_g);
        }
        assert_eq!(up, [1e-9, 1e-8, 1e-7]);
        assert_eq!(kg.bottom(&p), Some(1e-9));
    }

    /// `→` after `←` and `←` after `→` return to the start, for every knob: from its value
    /// in every builtin preset and in the defaults, from the lowest value above the floor
    /// ([`Knob::bottom`]), and (`→` then `←`) from the floor itself.
    #[test]
    fn left_and_right_undo_each_other_for_every_knob() {
        let mut starts: Vec<(String, Params)> = crate::presets::BUILTIN
            .iter()
            .map(|(n, _)| (n.to_string(), crate::presets::builtin(n).unwrap().params))
            .collect();
        starts.push(("defaults".into(), Params::default()));
        let after = |k: &Knob, p: &Params, presses: [bool; 2]| {
            let mut q = p.clone();
            for up in presses {
                let _ = k.nudge(&mut q, up);
            }
            q
        };
        for k in KNOBS {
            let mut cases = Vec::new();
            for (name, p) in &starts {
                cases.push((format!("{name}'s value"), p.clone()));
                if let Some(b) = k.bottom(p) {
                    let mut q = p.clone();
                    k.set(&mut q, b).unwrap();
                    cases.push((format!("the bottom {b} in {name}"), q.clone()));
                    // From the floor `←` stays; `→` then `←` comes back. A key that
                    // allows no floor stays at the bottom.
                    let mut floor = q.clone();
                    let _ = k.nudge(&mut floor, false);
                    if k.floor().is_none() {
                        assert_eq!(floor, q, "{}: ← from the bottom", k.key);
                        continue;
                    }
                    assert_ne!(floor, q, "{}: ← from the bottom", k.key);
                    assert_eq!(after(k, &floor, [true, false]), floor, "{}", k.key);
                    assert_eq!(after(k, &floor, [false, false]), floor, "{}", k.key);
                }
            }
            for (from, p) in cases {
                let mut left = p.clone();
                let _ = k.nudge(&mut left, false);
                for presses in [[false, true], [true, false]] {
                    if !presses[0] && left == p {
                        // At the floor (or the bottom, when the key allows no floor) `←`
                        // stays: only `→` then `←` comes back.
                        let stop = k.floor().or_else(|| k.bottom(&p));
                        assert_eq!(Some(k.get(&p)), stop, "{} from {from}", k.key);
                        continue;
                    }
                    let q = after(k, &p, presses);
                    assert_eq!(k.text(&q), k.text(&p), "{} from {from}, {presses:?}", k.key);
                    assert_eq!(q, p, "{} from {from}, {presses:?}", k.key);
                }
            }
        }
    }

    #[test]
    fn choices_cycle_through_their_names() {
        use crate::model::params::{Kinematics, OxygenScheme, SwitchTiming, TimeScheme};
        let mut p = Params::default();
        let kin = KNOBS
            .iter()
            .find(|k| k.key.name() == "mechanics.kinematics")
            .unwrap();
        assert_eq!(kin.names(), ["finite", "small"]);
        assert_eq!(kin.unit(&p), "");
        assert_eq!(kin.text(&p), "finite");
        kin.nudge(&mut p, true).unwrap();
        assert_eq!(p.mechanics.kinematics, Kinematics::Small);
        assert_eq!(kin.text(&p), "small");
        kin.nudge(&mut p, true).unwrap();
        assert_eq!(p.mechanics.kinematics, Kinematics::Finite);
        kin.nudge(&mut p, false).unwrap();
        assert_eq!(p.mechanics.kinematics, Kinematics::Small);
        let timing = KNOBS
            .iter()
            .find(|k| k.key.name() == "solver.switch_timing")
            .unwrap();
        assert_eq!(timing.text(&p), "lagged");
        timing.nudge(&mut p, false).unwrap();
        assert_eq!(p.solver.switch_timing, SwitchTiming::Implicit);
        let scheme = KNOBS
            .iter()
            .find(|k| k.key.name() == "time.scheme")
            .unwrap();
        assert_eq!(scheme.names(), ["euler", "bdf2"]);
        assert_eq!(scheme.text(&p), "euler");
        scheme.nudge(&mut p, true).unwrap();
        assert_eq!(p.time.scheme, TimeScheme::Bdf2);
        let flux = KNOBS
            .iter()
            .find(|k| k.key.name() == "oxygen.scheme")
            .unwrap();
        assert_eq!(flux.names(), ["sg", "complete-flux"]);
        assert_eq!(flux.text(&p), "sg");
        flux.nudge(&mut p, true).unwrap();
        assert_eq!(p.oxygen.scheme, OxygenScheme::CompleteFlux);
        // Everything else is left as it was.
        let mut back = p.clone();
        back.mechanics.kinematics = Kinematics::Finite;
        back.solver.switch_timing = SwitchTiming::Lagged;
        back.time.scheme = TimeScheme::Euler;
        back.oxygen.scheme = OxygenScheme::Sg;
        assert_eq!(back, Params::default());
    }
}
