//! How the heatmap's values become colours: each field's range, chosen so that it holds
//! still while a run grows, and the map over it.
//!
//! The ranges (in the screen's units; each field's rule is one arm of
//! [`default_mapping`]):
//! - the anisotropic share (1 − ξ): [0, 1];
//! - r/r̄: a log scale over [10⁻², 10²], centred on the threshold 1, one hue below it and
//!   another above; values at or below 10⁻² (r = 0 at t = 0) take the bottom colour;
//! - c: [0, c_ext];
//! - p: [−m, m], m the largest |p| so far rounded up to a 1-2-5 step ([`step_up`]);
//! - the fractions: [0, m], m the largest value so far rounded up to a 1-2-5 step;
//! - on a log scale (`l`), fractions and c: from the least value rounded down to a 1-2-5
//!   step to the top above.
//!
//! So a map recolours only when its range crosses a step, not on every frame. "So far" is
//! the whole run's range on a rerun of the same parameters ([`Source::known`]); a range
//! locked with `L` or by a lesson's scene ([`Source::locked`]) wins over every rule.

use super::theme::{Palette, Ramp};
use crate::model::params::Params;
use crate::model::units;
use crate::sim::Field;
use ratatui::style::Color;

/// `m` × 10^`e`, correctly rounded (a power of ten below 1 divides: 10⁻⁵ is 1e-5, not
/// 1.0000000000000001e-5).
fn times_ten_to(m: f64, e: i32) -> f64 {
    if e >= 0 {
        m * 10f64.powi(e)
    } else {
        m / 10f64.powi(-e)
    }
}

/// How far off a step a value may be and still be on it: the history keeps `f32`s, whose
/// 1e-2 is 0.0099999998.
const ON_STEP: f64 = 1e-6;

/// The smallest 1, 2 or 5 × 10^k at or above `v` > 0 (`v`'s step when it is within
/// 10⁻⁶ of one: the history keeps `f32`s); `v` as it is when not positive and finite.
pub fn step_up(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return v;
    }
    let e = v.log10().floor() as i32;
    [(1.0, e), (2.0, e), (5.0, e), (1.0, e + 1), (2.0, e + 1)]
        .into_iter()
        .map(|(m, e)| times_ten_to(m, e))
        .find(|&s| s >= v * (1.0 - ON_STEP))
        .unwrap_or(v)
}

/// The largest 1, 2 or 5 × 10^k at or below `v` > 0 (`v`'s step when it is within
/// 10⁻⁶ of one: the history keeps `f32`s); `v` as it is when not positive and finite.
pub(crate) fn step_down(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return v;
    }
    let e = v.log10().floor() as i32;
    [
        (2.0, e + 1),
        (1.0, e + 1),
        (5.0, e),
        (2.0, e),
        (1.0, e),
        (5.0, e - 1),
    ]
    .into_iter()
    .map(|(m, e)| times_ten_to(m, e))
    .find(|&s| s <= v * (1.0 + ON_STEP))
    .unwrap_or(v)
}

/// How a field's values become colours: its range, how it is mapped, and where the range
/// comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColourScale {
    /// The field.
    pub field: Field,
    /// The mapping.
    pub map: Mapping,
    /// Where the range comes from.
    pub basis: Basis,
    /// Values below this magnitude are 0 ([`units::noise_floor`]).
    pub floor: f64,
}

/// Where a [`ColourScale`]'s range comes from (what the legend says).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Basis {
    /// From the run so far, stepped: it moves only when a 1-2-5 step is crossed.
    SoFar,
    /// From a finished run of the same parameters, stepped: fixed from the start.
    WholeRun,
    /// The field's own fixed range (the share's [0, 1], r/r̄'s decades, c's [0, c_ext]).
    Fixed,
    /// Locked (`L`, a lesson's scene).
    Locked,
}

/// The mapping of a [`ColourScale`] (values in the model's units, as the history holds
/// them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mapping {
    /// The anisotropic time share in [0, 1]: isotropic colour at 0, anisotropic at 1, a
    /// light middle between.
    Share,
    /// Viridis from `lo` to `hi`.
    Linear {
        /// The bottom of the range.
        lo: f64,
        /// The top of the range.
        hi: f64,
    },
    /// Viridis on ln v from `lo` to `hi` (both > 0).
    Log {
        /// The bottom of the range.
        lo: f64,
        /// The top of the range.
        hi: f64,
    },
    /// Blue – white – red from −`m` to `m`, white at 0 (p).
    Diverging {
        /// The largest magnitude.
        m: f64,
    },
    /// Log from `lo` to `hi` with `mid` (the threshold) at the middle: one hue below it,
    /// another above; values at or below `lo` take the bottom colour (r).
    Threshold {
        /// The bottom of the range.
        lo: f64,
        /// The threshold, at the middle.
        mid: f64,
        /// The top of the range.
        hi: f64,
    },
    /// Nothing recorded yet, or every value below the noise floor.
    Flat,
}

impl Mapping {
    /// The range it maps, (bottom, top); `None` for [`Mapping::Flat`].
    pub fn range(self) -> Option<(f64, f64)> {
        match self {
            Mapping::Share => Some((0.0, 1.0)),
            Mapping::Linear { lo, hi } | Mapping::Log { lo, hi } => Some((lo, hi)),
            Mapping::Threshold { lo, hi, .. } => Some((lo, hi)),
            Mapping::Diverging { m } => Some((-m, m)),
            Mapping::Flat => None,
        }
    }

    /// The colour map it draws with.
    pub(crate) fn ramp(self) -> Ramp {
        match self {
            Mapping::Share => Ramp::Share,
            Mapping::Diverging { .. } => Ramp::Diverging,
            Mapping::Threshold { .. } => Ramp::Threshold,
            Mapping::Linear { .. } | Mapping::Log { .. } | Mapping::Flat => Ramp::Viridis,
        }
    }
}

/// The largest magnitude of `range`, 0 below the noise `floor`.
fn magnitude((lo, hi): (f64, f64), floor: f64) -> f64 {
    let m = lo.abs().max(hi.abs());
    if m < floor { 0.0 } else { m }
}

/// A fraction's mapping: [0, m] stepped, or on a log scale from the least value stepped
/// down; flat while everything is 0.
fn fraction(data: Option<(f64, f64)>, log: bool) -> Mapping {
    match data {
        Some((_, hi)) if hi <= 0.0 => Mapping::Flat,
        Some((lo, hi)) if log && lo > 0.0 => Mapping::Log {
            lo: step_down(lo),
            hi: step_up(hi).max(step_down(lo) * 2.0),
        },
        Some((_, hi)) => Mapping::Linear {
            lo: 0.0,
            hi: step_up(hi),
        },
        None => Mapping::Flat,
    }
}

/// Each field's default mapping over `data`, its range so far (model units, the floor
/// applied), and whether that range is the field's own fixed one. An arm per field: a new
/// field needs its own rule.
pub fn default_mapping(
    field: Field,
    params: &Params,
    data: Option<(f64, f64)>,
    log: bool,
) -> (Mapping, bool) {
    match field {
        Field::Xi => (Mapping::Share, true),
        Field::R => {
            let mid = params.isotropy_threshold_strain();
            (
                Mapping::Threshold {
                    lo: 1e-2 * mid,
                    mid,
                    hi: 1e2 * mid,
                },
                true,
            )
        }
        Field::C => {
            let c_ext = params.culture.c_ext;
            let top = data.map_or(0.0, |(_, hi)| hi);
            let (hi, fixed) = if top <= c_ext * (1.0 + ON_STEP) {
                (c_ext, true)
            } else {
                (step_up(top), false)
            };
            match data {
                _ if !(hi > 0.0 && hi.is_finite()) => (Mapping::Flat, false),
                Some((lo, _)) if log && lo > 0.0 && lo < hi => (
                    Mapping::Log {
                        lo: step_down(lo),
                        hi,
                    },
                    fixed,
                ),
                _ => (Mapping::Linear { lo: 0.0, hi }, fixed),
            }
        }
        Field::P => match data {
            Some((lo, hi)) if magnitude((lo, hi), 0.0) > 0.0 => (
                Mapping::Diverging {
                    m: step_up(magnitude((lo, hi), 0.0)),
                },
                false,
            ),
            _ => (Mapping::Flat, false),
        },
        Field::PhiN | Field::PhiV | Field::PhiQ | Field::PhiEcm => (fraction(data, log), false),
        // Kept as φ_v + φ_q + φ_ECM, shown times g/r̄: stepped as shown (like r/r̄, a plain
        // number), [0, m] or on a log scale.
        Field::Growth => {
            let f = units::scale(field, params).0;
            if !(f > 0.0 && f.is_finite()) {
                return (Mapping::Flat, false);
            }
            let shown = fraction(data.map(|(lo, hi)| (lo * f, hi * f)), log);
            let map = match shown {
                Mapping::Linear { lo, hi } => Mapping::Linear {
                    lo: lo / f,
                    hi: hi / f,
                },
                Mapping::Log { lo, hi } => Mapping::Log {
                    lo: lo / f,
                    hi: hi / f,
                },
                other => other,
            };
            (map, false)
        }
    }
}

/// The mapping of a range locked at (`lo`, `hi`) (model units) for `field`: the field's
/// own kind of map over it (the share's is always [0, 1]).
fn locked_mapping(field: Field, params: &Params, (lo, hi): (f64, f64), log: bool) -> Mapping {
    match field {
        Field::Xi => Mapping::Share,
        Field::R => {
            let mid = params.isotropy_threshold_strain();
            if lo > 0.0 && lo < mid && mid < hi {
                Mapping::Threshold { lo, mid, hi }
            } else {
                Mapping::Linear { lo, hi }
            }
        }
        Field::P if lo < 0.0 && hi > 0.0 => Mapping::Diverging {
            m: lo.abs().max(hi),
        },
        Field::P
        | Field::C
        | Field::PhiN
        | Field::PhiV
        | Field::PhiQ
        | Field::PhiEcm
        | Field::Growth => {
            if log && lo > 0.0 {
                Mapping::Log { lo, hi }
            } else {
                Mapping::Linear { lo, hi }
            }
        }
    }
}

/// What a [`ColourScale`] is made of: the field, the run's parameters and ranges, and the
/// view's choices.
#[derive(Debug, Clone, Copy)]
pub struct Source<'a> {
    /// The field.
    pub field: Field,
    /// The run's parameters (c_ext, r̄, the noise floor, the screen's units).
    pub params: &'a Params,
    /// The field's range over the run so far (model units), if any.
    pub so_far: Option<(f32, f32)>,
    /// Its range over a finished run of the same parameters, if known.
    pub known: Option<(f32, f32)>,
    /// The other run's range, on a scale shared with it.
    pub shared_with: Option<(f32, f32)>,
    /// A log scale asked for (`l`).
    pub log_scale: bool,
    /// A range locked for the field (`L`, a lesson), in the screen's units.
    pub locked: Option<(f64, f64)>,
}

impl ColourScale {
    /// The scale of `src`: its locked range if any, else the field's rule
    /// ([`default_mapping`]) over the whole run's range when known (a finished run of the
    /// same parameters), else over the range so far, the other run's included on a
    /// shared scale.
    pub fn new(src: &Source<'_>) -> Self {
        let (field, params) = (src.field, src.params);
        let floor = units::noise_floor(field, params);
        if let Some((lo, hi)) = src.locked {
            let f = units::scale(field, params).0;
            return Self {
                field,
                map: locked_mapping(field, params, (lo / f, hi / f), src.log_scale),
                basis: Basis::Locked,
                floor,
            };
        }
        let (range, whole_run) = match src.known {
            Some(r) => (Some(r), true),
            None => (src.so_far, false),
        };
        let range = match (range, src.shared_with) {
            (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
            (a, _) => a,
        };
        let data = range.map(|(lo, hi)| {
            let f = |v: f32| {
                let v = f64::from(v);
                if v.abs() < floor { 0.0 } else { v }
            };
            (f(lo), f(hi))
        });
        let (map, fixed) = default_mapping(field, params, data, src.log_scale);
        let basis = match (fixed, whole_run) {
            (true, _) => Basis::Fixed,
            (false, true) => Basis::WholeRun,
            (false, false) => Basis::SoFar,
        };
        Self {
            field,
            map,
            basis,
            floor,
        }
    }

    /// `v` in [0, 1] along the colour map.
    pub fn norm(&self, v: f32) -> f32 {
        let v = f64::from(v);
        let v = if v.abs() < self.floor { 0.0 } else { v };
        let t = match self.map {
            Mapping::Share => v,
            Mapping::Flat => 0.5,
            Mapping::Linear { lo, hi } => {
                if hi > lo {
                    (v - lo) / (hi - lo)
                } else {
                    0.5
                }
            }
            Mapping::Log { lo, hi } => (v.max(lo).ln() - lo.ln()) / (hi.ln() - lo.ln()),
            Mapping::Threshold { lo, mid, hi } => {
                let v = v.max(lo).min(hi);
                if v <= mid {
                    0.5 * (v.ln() - lo.ln()) / (mid.ln() - lo.ln())
                } else {
                    0.5 + 0.5 * (v.ln() - mid.ln()) / (hi.ln() - mid.ln())
                }
            }
            Mapping::Diverging { m } => 0.5 + 0.5 * v / m,
        };
        if t.is_nan() {
            0.0
        } else {
            t.clamp(0.0, 1.0) as f32
        }
    }

    /// The colour at `t` in [0, 1].
    pub fn rgb(&self, t: f32) -> (u8, u8, u8) {
        self.map.ramp().rgb(t)
    }

    /// The terminal colour at `t` in the palette's mode ([`Ramp::color`]).
    pub fn color(&self, palette: Palette, t: f32) -> Color {
        self.map.ramp().color(palette.mode, t)
    }

    /// The colourless glyph at `t` ([`Ramp::glyph`]).
    pub(crate) fn glyph(&self, t: f32) -> &'static str {
        self.map.ramp().glyph(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;

    /// The scale of `field` whose range so far is `range`, in the static preset.
    fn scale(field: Field, range: (f32, f32)) -> ColourScale {
        scale_with(field, Some(range), |_| {})
    }

    /// The same, `change` applied to its source.
    fn scale_with(
        field: Field,
        range: Option<(f32, f32)>,
        change: impl FnOnce(&mut Source<'_>),
    ) -> ColourScale {
        let params = presets::builtin("static-ic1-kg2-csat").unwrap().params;
        let mut src = Source {
            field,
            params: &params,
            so_far: range,
            known: None,
            shared_with: None,
            log_scale: false,
            locked: None,
        };
        change(&mut src);
        ColourScale::new(&src)
    }

    fn params() -> Params {
        presets::builtin("static-ic1-kg2-csat").unwrap().params
    }

    #[test]
    fn steps_are_1_2_5_times_a_power_of_ten() {
        for (v, up, down) in [
            (0.7, 1.0, 0.5),
            (1.0, 1.0, 1.0),
            (1.3, 2.0, 1.0),
            (2.0, 2.0, 2.0),
            (3.2, 5.0, 2.0),
            (5.01, 10.0, 5.0),
            (9.9, 10.0, 5.0),
            (5.57e-1, 1.0, 0.5),
            (3.5e-4, 5e-4, 2e-4),
            (8e-3, 1e-2, 5e-3),
        ] {
            assert!((step_up(v) - up).abs() < 1e-12 * up, "{v}: {}", step_up(v));
            assert!((step_down(v) - down).abs() < 1e-12 * down, "{v}");
        }
        // What an f32 keeps of a step is the step.
        assert_eq!(step_up(f64::from(1e-2_f32)), 1e-2);
        assert_eq!(step_down(f64::from(1e-8_f32)), 1e-8);
        assert_eq!(step_up(0.0), 0.0);
        assert!(step_up(f64::NAN).is_nan());
    }

    #[test]
    fn a_fraction_starts_at_0_and_moves_only_at_a_step() {
        let s = scale(Field::PhiN, (0.004, 0.0061));
        assert_eq!(s.map, Mapping::Linear { lo: 0.0, hi: 0.01 });
        assert_eq!(s.basis, Basis::SoFar);
        // Growing within the step: the same map.
        assert_eq!(scale(Field::PhiN, (0.004, 0.0099)).map, s.map);
        // Past it: the next step.
        let past = scale(Field::PhiN, (0.004, 0.0101)).map;
        assert_eq!(past, Mapping::Linear { lo: 0.0, hi: 0.02 });
        // Nothing yet, or nothing but 0: flat.
        assert_eq!(scale_with(Field::PhiQ, None, |_| {}).map, Mapping::Flat);
        assert_eq!(scale(Field::PhiQ, (0.0, 0.0)).map, Mapping::Flat);
    }

    #[test]
    fn pressure_is_diverging_over_a_stepped_magnitude() {
        let s = scale(Field::P, (-2.0, 1.0));
        assert_eq!(s.map, Mapping::Diverging { m: 2.0 });
        assert_eq!(s.norm(0.0), 0.5);
        assert_eq!(s.norm(-2.0), 0.0);
        assert_eq!(s.norm(1.0), 0.75);
        assert_eq!(s.rgb(0.5), (221, 221, 221));
        assert_eq!(s.rgb(0.0), (59, 76, 192));
        // One sign only: still [−m, m], white at 0.
        assert_eq!(
            scale(Field::P, (0.5, 3.0)).map,
            Mapping::Diverging { m: 5.0 }
        );
    }

    #[test]
    fn rounding_level_pressure_is_zero_everywhere() {
        // A static culture's p: ±1e-7 dyne/cm², under the floor tol × H_A ≈ 9e-5.
        let s = scale(Field::P, (-1.2e-7, 4e-9));
        assert_eq!(s.map, Mapping::Flat);
        assert_eq!(s.norm(1e-7), 0.5);
        // Just above the floor it is a pressure.
        let s = scale(Field::P, (-1e-3, 2e-3));
        assert_eq!(s.map, Mapping::Diverging { m: 2e-3 });
    }

    #[test]
    fn c_is_drawn_from_0_to_c_ext_whatever_the_run_so_far() {
        let c_ext = params().culture.c_ext;
        let s = scale(Field::C, (6.3e-6, 6.4e-6));
        assert_eq!(s.map, Mapping::Linear { lo: 0.0, hi: c_ext });
        assert_eq!(s.basis, Basis::Fixed);
        // Nothing yet: the same.
        assert_eq!(scale_with(Field::C, None, |_| {}).map, s.map);
    }

    #[test]
    fn r_is_log_over_four_decades_centred_on_the_threshold() {
        let rbar = params().isotropy_threshold_strain();
        let s = scale(Field::R, (0.0, 0.0));
        assert_eq!(s.basis, Basis::Fixed);
        assert_eq!(s.norm(0.0), 0.0, "r = 0 at t = 0: the bottom colour");
        assert!(s.norm((1e-2 * rbar) as f32) < 1e-6);
        assert!((s.norm(rbar as f32) - 0.5).abs() < 1e-4);
        assert!((s.norm((10.0 * rbar) as f32) - 0.75).abs() < 1e-4);
        assert!((s.norm((0.1 * rbar) as f32) - 0.25).abs() < 1e-4);
        assert_eq!(s.norm((1e3 * rbar) as f32), 1.0);
        // One hue below the threshold, another above.
        let (b, o) = (s.rgb(0.49), s.rgb(0.51));
        assert!(b.2 > b.0 && o.0 > o.2, "{b:?} {o:?}");
    }

    #[test]
    fn log_scale_spreads_decades_and_needs_positive_values() {
        let s = scale_with(Field::PhiV, Some((1e-8, 1e-5)), |s| s.log_scale = true);
        assert_eq!(s.map, Mapping::Log { lo: 1e-8, hi: 1e-5 });
        // A decade per third of the map.
        assert!((s.norm(1e-7) - 1.0 / 3.0).abs() < 1e-3, "{}", s.norm(1e-7));
        // With a zero in the range it stays linear.
        let s = scale_with(Field::PhiN, Some((0.0, 0.3)), |s| s.log_scale = true);
        assert!(matches!(s.map, Mapping::Linear { .. }));
    }

    #[test]
    fn a_finished_run_fixes_the_range_of_its_reruns() {
        let s = scale_with(Field::PhiEcm, Some((0.0, 2.0e-2)), |s| {
            s.known = Some((0.0, 0.31));
        });
        assert_eq!(s.basis, Basis::WholeRun);
        assert_eq!(s.map, Mapping::Linear { lo: 0.0, hi: 0.5 });
        // A shared scale takes in the other run's range.
        let s = scale_with(Field::PhiEcm, Some((0.0, 2.0e-2)), |s| {
            s.shared_with = Some((0.0, 0.07));
        });
        assert_eq!(s.map, Mapping::Linear { lo: 0.0, hi: 0.1 });
    }

    #[test]
    fn a_locked_range_wins_in_the_screens_units() {
        // 0 to 20 %: 0 to 0.2.
        let s = scale_with(Field::PhiN, Some((0.0, 0.3)), |s| {
            s.locked = Some((0.0, 20.0));
        });
        assert_eq!(s.basis, Basis::Locked);
        let Mapping::Linear { lo, hi } = s.map else {
            panic!("{:?}", s.map)
        };
        assert!(lo == 0.0 && (hi - 0.2).abs() < 1e-12);
        // p of both signs stays diverging; r/r̄ around its threshold stays two hues.
        let s = scale_with(Field::P, None, |s| s.locked = Some((-5.0, 5.0)));
        assert_eq!(s.map, Mapping::Diverging { m: 50.0 });
        let s = scale_with(Field::R, None, |s| s.locked = Some((0.1, 10.0)));
        assert!(matches!(s.map, Mapping::Threshold { .. }), "{:?}", s.map);
    }
}
