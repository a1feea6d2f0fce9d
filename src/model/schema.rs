//! Every parameter declared once: its dotted key, units, meaning, typed range and where it
//! lives in [`Params`]. [`Params::validate`] checks the ranges from it, `poromix check
//! --explain` prints it, `--set` and `--vary` suggest keys and quote ranges from it, and the
//! explorer's parameter panel reads and writes through it. The tests below keep it in step
//! with `Params` (every key of the serialised defaults is declared and vice versa).

use crate::model::Params;
use crate::model::params::{
    Acceleration, GrowthLawKind, InflowConvention, InitialIterate, Kinematics, LinearSolver, Named,
    OxygenScheme, OxygenWallFlux, SwitchTiming, TimeScheme,
};
pub use crate::model::units::Unit;
use std::fmt;

/// How a key's value is read and written in [`Params`]: by its typed field, never
/// through a serialised form.
#[derive(Debug, Clone, Copy)]
pub enum Slot {
    /// A real number field.
    Real {
        /// Reads the value.
        get: fn(&Params) -> f64,
        /// Writes the value.
        set: fn(&mut Params, f64),
    },
    /// A whole-number field (a count).
    Count {
        /// Reads the value.
        get: fn(&Params) -> u64,
        /// Writes the value (within the key's range, which the type holds).
        set: fn(&mut Params, u64),
    },
    /// A named option ([`crate::model::params::Named`]).
    Choice {
        /// Its names, in declaration order.
        names: &'static [&'static str],
        /// Reads the name.
        get: fn(&Params) -> &'static str,
        /// Writes the option of a name; false (and nothing written) for another name.
        set: fn(&mut Params, &str) -> bool,
    },
}

/// Who may set a key, and when.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Access {
    /// Only before a run starts: a preset file, `--set`, a lesson scene's `set`, or the
    /// explorer's panel, which restarts the run with it (the mesh, the initial state, the
    /// end time, the model's form, the solver).
    File,
    /// Also during a run: a `[[protocol]]` step or `--at` (the culture, O₂ supply and
    /// uptake, the rates, the mechanics constants).
    Protocol,
    /// Also live: the explorer's panel changes it while the run goes on (`c` in the
    /// panel), besides a protocol step.
    Live,
}

/// The values a key allows: what [`Params::validate`] checks and `--explain` prints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// value > 0.
    Positive,
    /// value >= 0.
    NonNegative,
    /// 0 <= value < 1.
    Fraction,
    /// lo < value < hi.
    Open(f64, f64),
    /// lo < value <= hi.
    UpTo(f64, f64),
    /// A whole number in lo..=hi.
    Counts(u64, u64),
    /// A whole number >= lo.
    AtLeast(u64),
    /// One of the names, written `"a" | "b"`.
    Choices(&'static [&'static str]),
}

/// A bound as a person writes it: `1e6`, not `1000000`, for large reals.
fn bound(v: f64) -> String {
    if v.abs() >= 1e4 {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

impl Range {
    /// Whether the finite number `v` is allowed.
    pub fn holds(&self, v: f64) -> bool {
        let whole = v.fract() == 0.0;
        match *self {
            Range::Positive => v > 0.0,
            Range::NonNegative => v >= 0.0,
            Range::Fraction => (0.0..1.0).contains(&v),
            Range::Open(lo, hi) => lo < v && v < hi,
            Range::UpTo(lo, hi) => lo < v && v <= hi,
            Range::Counts(lo, hi) => whole && lo as f64 <= v && v <= hi as f64,
            Range::AtLeast(lo) => whole && v >= lo as f64,
            Range::Choices(_) => true,
        }
    }

    /// The allowed values in words.
    pub fn text(&self) -> String {
        match *self {
            Range::Positive => "> 0".into(),
            Range::NonNegative => ">= 0".into(),
            Range::Fraction => "0 <= value < 1".into(),
            Range::Open(lo, hi) => format!("{} < value < {}", bound(lo), bound(hi)),
            Range::UpTo(lo, hi) => format!("{} < value <= {}", bound(lo), bound(hi)),
            Range::Counts(lo, hi) => format!("{lo}..={hi}"),
            Range::AtLeast(lo) => format!(">= {lo}"),
            Range::Choices(names) => names
                .iter()
                .map(|n| format!("\"{n}\""))
                .collect::<Vec<_>>()
                .join(" | "),
        }
    }

    /// Values just outside the range (for tests of whoever checks it).
    pub fn outside(&self) -> Vec<f64> {
        match *self {
            Range::Positive => vec![0.0, -1.0],
            Range::NonNegative => vec![-1e-30],
            Range::Fraction => vec![-0.1, 1.0],
            Range::Open(lo, hi) => vec![lo, hi],
            Range::UpTo(lo, hi) => vec![lo, hi * (1.0 + 1e-6)],
            Range::Counts(lo, hi) => {
                let mut v = vec![hi as f64 + 1.0];
                if lo > 0 {
                    v.push(lo as f64 - 1.0);
                }
                v
            }
            Range::AtLeast(lo) => vec![lo as f64 - 1.0],
            Range::Choices(_) => Vec::new(),
        }
    }
}

/// One parameter: its key, units, meaning, allowed values and where it lives in [`Params`].
/// Everything that names a parameter outside its struct field (validation, `--explain`,
/// `--set`, the explorer's panel) reads it from [`KEYS`].
#[derive(Debug, Clone, Copy)]
pub struct KeyDoc {
    /// Dotted key, `section.name`.
    pub key: &'static str,
    /// The CGS unit ([`Unit::cgs`] as a file writes it; [`Unit::shown`] on screen).
    pub unit: Unit,
    /// What it is.
    pub meaning: &'static str,
    /// Allowed values of the key alone.
    pub range: Range,
    /// A constraint it shares with other keys, checked by [`Params::validate`] after the
    /// single-key ranges.
    pub also: Option<&'static str>,
    /// How to read and write it in [`Params`].
    pub slot: Slot,
}

impl KeyDoc {
    /// The allowed values in words, shared constraints included.
    pub fn allowed(&self) -> String {
        match self.also {
            Some(a) => format!("{}; {a}", self.range.text()),
            None => self.range.text(),
        }
    }

    /// The value in `p`, for a number key (a count as a real); `None` for a named option.
    pub fn get(&self, p: &Params) -> Option<f64> {
        match self.slot {
            Slot::Real { get, .. } => Some(get(p)),
            Slot::Count { get, .. } => Some(get(p) as f64),
            Slot::Choice { .. } => None,
        }
    }

    /// Writes the real number `v` to a real key as it is, within the key's range or not;
    /// false (nothing written) for another kind of key. Only for the steady states'
    /// continuation ([`crate::analysis`]), whose corrector looks just past the range
    /// it traces: every value from a command, a file, a protocol or the panel goes through
    /// [`Params::set`].
    pub(crate) fn write_real_unchecked(&self, p: &mut Params, v: f64) -> bool {
        match self.slot {
            Slot::Real { set, .. } => {
                set(p, v);
                true
            }
            _ => false,
        }
    }

    /// Who may set the key, and when.
    pub fn access(&self) -> Access {
        let section = self.key.split_once('.').map_or(self.key, |(s, _)| s);
        let during_a_run = match self.key {
            "time.dt_hours" => true,
            // The explorer's panel restarts the run for these (a what-if from t = 0).
            "mechanics.kinematics" | "mechanics.growth_law" | "oxygen.scheme" => false,
            _ => matches!(section, "culture" | "oxygen" | "cells" | "mechanics"),
        };
        match (during_a_run, LIVE.contains(&self.key)) {
            (false, _) => Access::File,
            (true, false) => Access::Protocol,
            (true, true) => Access::Live,
        }
    }
}

/// The keys the explorer's panel changes live (`c`), all of which may change during a run
/// ([`Access::Live`]); the panel's other keys restart the run.
const LIVE: &[&str] = &[
    "time.dt_hours",
    "culture.traction",
    "culture.inflow_velocity",
    "culture.c_ext",
    "cells.k_g",
    "cells.beta",
    "cells.k_apo",
    "cells.k_qui",
    "cells.k_deg",
    "cells.e",
    "cells.k_gag",
    "cells.phi_ecm_max",
    "oxygen.r_n",
    "oxygen.r_v",
    "oxygen.r_q",
    "oxygen.k_half",
    "oxygen.c_thr",
    "mechanics.g_star",
    "mechanics.isotropy_threshold",
    "mechanics.k_ref",
    "mechanics.mu",
    "mechanics.lambda",
];

macro_rules! real {
    ($sec:ident . $name:ident, $unit:expr, $range:expr, $meaning:expr $(, also $also:expr)?) => {
        KeyDoc {
            key: concat!(stringify!($sec), ".", stringify!($name)),
            unit: $unit,
            meaning: $meaning,
            range: $range,
            also: also!($($also)?),
            slot: Slot::Real {
                get: |p: &Params| p.$sec.$name,
                set: |p: &mut Params, v: f64| p.$sec.$name = v,
            },
        }
    };
}

macro_rules! count {
    ($sec:ident . $name:ident : $ty:ty, $range:expr, $meaning:expr) => {
        KeyDoc {
            key: concat!(stringify!($sec), ".", stringify!($name)),
            unit: Unit::Dimensionless,
            meaning: $meaning,
            range: $range,
            also: None,
            slot: Slot::Count {
                get: |p: &Params| p.$sec.$name as u64,
                set: |p: &mut Params, v: u64| {
                    p.$sec.$name = <$ty>::try_from(v).unwrap_or(<$ty>::MAX)
                },
            },
        }
    };
}

macro_rules! choice {
    ($sec:ident . $name:ident : $ty:ty, $meaning:expr) => {
        KeyDoc {
            key: concat!(stringify!($sec), ".", stringify!($name)),
            unit: Unit::Choice,
            meaning: $meaning,
            range: Range::Choices(<$ty as Named>::NAMES),
            also: None,
            slot: Slot::Choice {
                names: <$ty as Named>::NAMES,
                get: |p: &Params| p.$sec.$name.name(),
                set: |p: &mut Params, name: &str| match <$ty as Named>::named(name) {
                    Some(v) => {
                        p.$sec.$name = v;
                        true
                    }
                    None => false,
                },
            },
        }
    };
}

macro_rules! also {
    () => {
        None
    };
    ($also:expr) => {
        Some($also)
    };
}

/// Every key of the schema, in file order.
pub const KEYS: &[KeyDoc] = &[
    real!(
        domain.length_cm,
        Unit::Centimetre,
        Range::Positive,
        "L, construct thickness"
    ),
    count!(domain.elements: usize, Range::Counts(2, 1_000_000), "N, number of uniform elements (nodes 0..=N)"),
    real!(
        time.dt_hours,
        Unit::Hour,
        Range::UpTo(0.0, 1e6),
        "Δt, time step (the last step is shortened to land on end_days)"
    ),
    real!(time.end_days, Unit::Day, Range::UpTo(0.0, 1e8), "T_end, final time", also "at most 1e7 steps of time.dt_hours"),
    choice!(
        time.scheme: TimeScheme,
        "time discretisation of every time derivative: backward Euler (first order), or variable-step BDF2 (second order where the solution is smooth; its first step, the substep after a halving, the step after a change of dt_hours and a shortened last step are Euler); MODEL.md §11"
    ),
    real!(
        culture.traction,
        Unit::DynePerSquareCentimetre,
        Range::NonNegative,
        "T_b, fluid traction on the construct at x = L (1.0 = 100 mPa)"
    ),
    real!(
        culture.inflow_velocity,
        Unit::CentimetrePerSecond,
        Range::NonNegative,
        "V_b, perfusion speed at x = L (5e-3 = 50 µm/s)"
    ),
    choice!(
        culture.inflow_convention: InflowConvention,
        "sign of V_b: inflow gives V(L) = −V_b, outflow V(L) = +V_b"
    ),
    real!(
        culture.c_ext,
        Unit::Oxygen,
        Range::NonNegative,
        "c_ext, O₂ concentration held at x = L"
    ),
    real!(initial.a_n, Unit::VolumeFraction, Range::Fraction, "A_n, proliferating cells at x = 0", also "a_n + a_v + a_q + a_ecm in (0, 1)"),
    real!(initial.a_v, Unit::VolumeFraction, Range::Fraction, "A_v, synthesising cells at x = 0", also "a_n + a_v + a_q + a_ecm in (0, 1)"),
    real!(initial.a_q, Unit::VolumeFraction, Range::Fraction, "A_q, quiescent cells at x = 0", also "a_n + a_v + a_q + a_ecm in (0, 1)"),
    real!(initial.a_ecm, Unit::VolumeFraction, Range::Fraction, "A_ECM, matrix at x = 0", also "a_n + a_v + a_q + a_ecm in (0, 1)"),
    real!(
        initial.decay_length_fraction,
        Unit::Dimensionless,
        Range::Positive,
        "L_d / L, decay length of the initial profiles A e^{−x/L_d}"
    ),
    real!(
        initial.c0,
        Unit::Oxygen,
        Range::NonNegative,
        "c₀, initial O₂ concentration inside the construct"
    ),
    real!(
        oxygen.c_sat,
        Unit::Saturation,
        Range::NonNegative,
        "c_sat, saturation concentration"
    ),
    real!(
        oxygen.c_thr,
        Unit::Oxygen,
        Range::NonNegative,
        "c_thr, hypoxia threshold (H_c = 0 below it)"
    ),
    real!(
        oxygen.c_apo,
        Unit::Oxygen,
        Range::NonNegative,
        "c_apo, apoptosis concentration (unused by the 1D equations)"
    ),
    real!(
        oxygen.k_eq,
        Unit::Dimensionless,
        Range::Positive,
        "K_eq, O₂ partition coefficient solid/fluid"
    ),
    real!(
        oxygen.d_solid,
        Unit::SquareCentimetrePerSecond,
        Range::Positive,
        "D_c,s, O₂ diffusivity in the solid"
    ),
    real!(
        oxygen.d_fluid,
        Unit::SquareCentimetrePerSecond,
        Range::Positive,
        "D_c,fl, O₂ diffusivity in the fluid"
    ),
    real!(
        oxygen.r_n,
        Unit::UptakeRate,
        Range::NonNegative,
        "R_n, O₂ uptake of proliferating cells"
    ),
    real!(
        oxygen.r_v,
        Unit::UptakeRate,
        Range::NonNegative,
        "R_v, O₂ uptake of synthesising cells"
    ),
    real!(
        oxygen.r_q,
        Unit::UptakeRate,
        Range::NonNegative,
        "R_q, O₂ uptake of quiescent cells"
    ),
    real!(
        oxygen.k_half,
        Unit::Oxygen,
        Range::Positive,
        "K_1/2, Michaelis–Menten half-saturation constant"
    ),
    choice!(
        oxygen.wall_flux: OxygenWallFlux,
        "O₂ flux at x = 0: advective (zero diffusive flux) or closed (zero total flux)"
    ),
    choice!(
        oxygen.scheme: OxygenScheme,
        "O₂ flux between nodes (a choice beyond the paper): sg (Scharfetter–Gummel, first order in h where the cell Péclet number is large) or complete-flux (adds the upwind node's share of the local source, with the nodal wall velocity: second order at every Péclet number); MODEL.md §6.8"
    ),
    real!(
        cells.k_g,
        Unit::PerSecond,
        Range::NonNegative,
        "k_g, proliferation rate (k_g1 = 1e-7, k_g2 = 1e-5)"
    ),
    real!(
        cells.k_g0,
        Unit::PerSecond,
        Range::NonNegative,
        "k_g0, reference proliferation rate (informative, unused)"
    ),
    real!(
        cells.beta,
        Unit::PerSecond,
        Range::NonNegative,
        "β, every transition rate β_{A→B}"
    ),
    real!(
        cells.tau_m,
        Unit::Second,
        Range::Positive,
        "τ_m, mitosis time"
    ),
    real!(
        cells.k_apo,
        Unit::PerSecond,
        Range::NonNegative,
        "k_apo, apoptosis rate"
    ),
    real!(
        cells.k_qui,
        Unit::PerSecond,
        Range::NonNegative,
        "k_qui, quiescence (hypoxia) loss rate"
    ),
    real!(
        cells.k_deg,
        Unit::PerSecond,
        Range::NonNegative,
        "k_deg, ECM degradation rate"
    ),
    real!(
        cells.e,
        Unit::Dimensionless,
        Range::NonNegative,
        "E, ECM production constant"
    ),
    real!(
        cells.k_gag,
        Unit::GagRate,
        Range::NonNegative,
        "k_GAG, GAG synthesis rate"
    ),
    real!(
        cells.k_sat,
        Unit::Oxygen,
        Range::NonNegative,
        "K_sat, proliferation half-saturation concentration"
    ),
    real!(
        cells.v_cell,
        Unit::CubicCentimetre,
        Range::Positive,
        "V_cell, volume of one cell"
    ),
    real!(
        cells.phi_ecm_max,
        Unit::VolumeFraction,
        Range::Positive,
        "φ_ECM,max, ECM fraction at which synthesis stops"
    ),
    real!(
        cells.diffusivity,
        Unit::SquareCentimetrePerSecond,
        Range::Positive,
        "D_η, diffusivity of every solid phase"
    ),
    real!(
        mechanics.lambda,
        Unit::DynePerSquareCentimetre,
        Range::NonNegative,
        "λ, Lamé's first parameter"
    ),
    real!(
        mechanics.mu,
        Unit::DynePerSquareCentimetre,
        Range::Positive,
        "μ, shear modulus"
    ),
    real!(
        mechanics.k_ref,
        Unit::Permeability,
        Range::Positive,
        "K_ref, reference permeability"
    ),
    real!(
        mechanics.mu_fluid,
        Unit::FluidViscosity,
        Range::NonNegative,
        "μ_fl, fluid viscosity (informative; K_ref includes it)"
    ),
    choice!(
        mechanics.growth_law: GrowthLawKind,
        "growth-strain law g_η: constant (g_η = g_star) or none (g_η = 0)"
    ),
    real!(
        mechanics.g_star,
        Unit::Dimensionless,
        Range::Open(-1.0, 1.0),
        "g*, growth strain per unit volume fraction (growth_law = \"constant\")"
    ),
    real!(
        mechanics.isotropy_threshold,
        Unit::DynePerSquareCentimetre,
        Range::NonNegative,
        "r̄ μ, stress threshold of the isotropy switch (0.1 = 10 mPa)"
    ),
    real!(
        mechanics.viscosity,
        Unit::DyneSecondPerSquareCentimetre,
        Range::NonNegative,
        "η, Kelvin–Voigt viscosity of the solid stress, T = H_A φ_s ε + η ∂ε/∂t − p − G (0 = the paper's elastic solid)"
    ),
    choice!(
        mechanics.kinematics: Kinematics,
        "finite-strain material form of MODEL.md §9 (default: every scenario reaches day 30) or small strain (the paper's model, MODEL.md §2)"
    ),
    real!(
        solver.tol,
        Unit::Dimensionless,
        Range::Open(0.0, 1.0),
        "relative increment at which the fixed point has converged"
    ),
    count!(solver.max_iter: usize, Range::Counts(1, 100_000), "most fixed-point iterations per step"),
    count!(solver.freeze_after: usize, Range::AtLeast(1), "iterations after which the switches H_r, H_c are frozen for the step (with solver.switch_timing = \"lagged\", the default, in the first step only: later steps hold the switches of their start)"),
    count!(solver.max_halvings: u32, Range::Counts(0, 30), "how often the adaptive substep may be halved: the smallest substep is dt / 2^max_halvings"),
    choice!(
        solver.linear: LinearSolver,
        "linear solver of the (u, p) system"
    ),
    choice!(
        solver.acceleration: Acceleration,
        "fixed-point acceleration: Anderson mixing of (c, phi), or the plain map of MODEL.md §6"
    ),
    count!(solver.anderson_depth: usize, Range::Counts(1, 50), "past iterates Anderson mixing uses"),
    choice!(
        solver.initial_iterate: InitialIterate,
        "where a step's iteration starts: extrapolated through the last accepted states (solver.extrapolation_order of them before the last), or the last state (MODEL.md §6, §6.6)"
    ),
    count!(solver.extrapolation_order: usize, Range::Counts(1, 3), "with solver.initial_iterate = \"extrapolated\": the order of the polynomial through the last accepted states a step starts from (1 = linear)"),
    choice!(
        solver.switch_timing: SwitchTiming,
        "when the switches H_r, H_c are evaluated: once per step from its start (lagged), or at every iterate (implicit, MODEL.md §6.4); MODEL.md §6.5"
    ),
];

/// Whether `key` may change during a run (in a protocol step or by the explorer's live
/// apply): its [`Access`] is [`Access::Protocol`] or [`Access::Live`]. The sections
/// `culture`, `oxygen`, `cells` and `mechanics` may, and `time.dt_hours`; `domain` (the
/// mesh), `initial` (the state at t = 0), `time.end_days`, `mechanics.kinematics` (small or
/// finite strain is a different model, MODEL.md §9), `mechanics.growth_law` (a different
/// law) and `solver` (the numerics of the whole run) may not. An unknown key may not.
pub fn may_change_during_run(key: &str) -> bool {
    doc(key).is_some_and(|d| d.access() != Access::File)
}

/// A key of the schema: the typed identity of one parameter, in [`KEYS`]' order. Made from
/// a dotted name with [`Key::parse`]; everything else about it (unit, range, access) is
/// its [`KeyDoc`]'s.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Key(u8);

/// `a == b`, in a constant.
const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

impl Key {
    /// The key named `name`, in a constant: a name the schema lacks does not compile
    /// (`const K: Key = Key::named("cells.k_g");`).
    pub const fn named(name: &str) -> Key {
        let mut i = 0;
        while i < KEYS.len() {
            if same(KEYS[i].key, name) {
                return Key(i as u8);
            }
            i += 1;
        }
        panic!("no such key in the schema")
    }

    /// The key named `name` (dotted, `section.name`), if the schema has it.
    pub fn parse(name: &str) -> Option<Key> {
        KEYS.iter()
            .position(|d| d.key == name)
            .and_then(|i| u8::try_from(i).ok())
            .map(Key)
    }

    /// Every key, in file order.
    pub fn all() -> impl Iterator<Item = Key> {
        (0..KEYS.len())
            .filter_map(|i| u8::try_from(i).ok())
            .map(Key)
    }

    /// Its declaration.
    pub fn doc(self) -> &'static KeyDoc {
        &KEYS[usize::from(self.0)]
    }

    /// The dotted name, as a preset writes it.
    pub fn name(self) -> &'static str {
        self.doc().key
    }

    /// The CGS unit.
    pub fn unit(self) -> Unit {
        self.doc().unit
    }

    /// Who may set it, and when.
    pub fn access(self) -> Access {
        self.doc().access()
    }
}

/// How a key is shown: in the screen's units ([`crate::model::units`]).
impl Key {
    /// The factor from the key's value (as a file gives it, CGS) to the one on screen, and
    /// the unit shown ([`Unit::shown`], the conversions of [`crate::model::units`]): the
    /// panel, its help line and the what-if line all read it.
    pub fn shown(self, params: &Params) -> (f64, &'static str) {
        self.unit().shown(params)
    }

    /// The key's value in `params` times `factor`, in the panel's number format
    /// ([`crate::model::units::num`]),
    /// or a named option's name.
    fn value_times(self, params: &Params, factor: f64) -> String {
        match params.get(self) {
            Value::Choice(name) => name.to_string(),
            v => crate::model::units::num(v.number() * factor),
        }
    }

    /// The value in `params` as the screen shows it, without its unit: in the unit of
    /// [`Self::shown`] and the panel's number format, or a named option's name.
    pub fn shown_value(self, params: &Params) -> String {
        self.value_times(params, self.shown(params).0)
    }

    /// The name the key goes by on screen: the symbol its meaning starts with (`k_g`,
    /// `T_b`, `φ_ECM,max`), or the last part of the key when the meaning has none
    /// (`kinematics`).
    pub fn symbol(self) -> &'static str {
        let key = self.name();
        let last = key.rsplit('.').next().unwrap_or(key);
        self.doc()
            .meaning
            .split_once(", ")
            .map(|(symbol, _)| symbol)
            .filter(|s| s.chars().count() <= 10 && !s.contains(' '))
            .unwrap_or(last)
    }

    /// What the what-if line says of the key changed from `was` to `now`, in the screen's
    /// units (those of `now`): `k_g 1.000e-5 → 1.000e-6 1/s`, `T_b 0 → 0.1 Pa`,
    /// `kinematics finite → small`; `None` when it did not change.
    pub fn change(self, was: &Params, now: &Params) -> Option<String> {
        if was.get(self) == now.get(self) {
            return None;
        }
        let (factor, unit) = self.shown(now);
        Some(format!(
            "{} {} → {}",
            self.symbol(),
            self.value_times(was, factor),
            crate::model::units::with_unit(self.value_times(now, factor), unit)
        ))
    }

    /// The same change as a preset file says it: its key, CGS values and the schema's
    /// unit (`culture.traction 1 → 1.5 dyne/cm²`), for the description of a written
    /// what-if, which sits above those very keys. [`crate::model::units::plain`] shows it
    /// in the screen's units.
    pub fn file_change(self, was: &Params, now: &Params) -> Option<String> {
        if was.get(self) == now.get(self) {
            return None;
        }
        Some(format!(
            "{self} {} → {}",
            self.value_times(was, 1.0),
            crate::model::units::with_unit(self.value_times(now, 1.0), self.unit().cgs_suffix())
        ))
    }
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl fmt::Debug for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Key({})", self.name())
    }
}

/// A value of a key, of the key's type: what [`Params::set`] takes and [`Params::get`]
/// gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A real number.
    Real(f64),
    /// A whole number (a count).
    Count(u64),
    /// A named option, one of the key's names.
    Choice(&'static str),
}

impl Value {
    /// The value as a number: a count as a real, NaN for a named option.
    pub fn number(self) -> f64 {
        match self {
            Value::Real(v) => v,
            Value::Count(n) => n as f64,
            Value::Choice(_) => f64::NAN,
        }
    }

    /// The value as a preset file writes it.
    pub fn to_toml(self) -> toml::Value {
        match self {
            Value::Real(v) => toml::Value::Float(v),
            Value::Count(n) => {
                i64::try_from(n).map_or(toml::Value::Float(n as f64), toml::Value::Integer)
            }
            Value::Choice(name) => toml::Value::String(name.to_string()),
        }
    }

    /// The number `v` as a value of `key`: a count rounded to the nearest whole number
    /// (negative and non-finite numbers are no count: `None`), a real as it is; `None` for
    /// a named option.
    pub(crate) fn of_number(key: Key, v: f64) -> Option<Value> {
        match key.doc().slot {
            Slot::Real { .. } => Some(Value::Real(v)),
            Slot::Count { .. } => {
                let n = v.round();
                (n.is_finite() && n >= 0.0 && n <= u64::MAX as f64)
                    .then_some(Value::Count(n as u64))
            }
            Slot::Choice { .. } => None,
        }
    }

    /// The TOML value `v` as a value of `key`: a real from a float or an integer, a count
    /// from a non-negative integer, a named option from one of its names.
    pub fn from_toml(key: Key, v: &toml::Value) -> Result<Value, SetErrorKind> {
        let wrong = |expected: &'static str| SetErrorKind::WrongType {
            key,
            expected,
            found: Box::new(v.clone()),
        };
        match (key.doc().slot, v) {
            (Slot::Real { .. }, toml::Value::Float(x)) => Ok(Value::Real(*x)),
            (Slot::Real { .. }, toml::Value::Integer(i)) => Ok(Value::Real(*i as f64)),
            (Slot::Real { .. }, _) => Err(wrong("a number")),
            (Slot::Count { .. }, toml::Value::Integer(i)) => u64::try_from(*i)
                .map(Value::Count)
                .map_err(|_| wrong("a whole number >= 0")),
            (Slot::Count { .. }, _) => Err(wrong("a whole number")),
            (Slot::Choice { names, .. }, toml::Value::String(name)) => names
                .iter()
                .find(|n| *n == name)
                .map(|n| Value::Choice(n))
                .ok_or_else(|| SetErrorKind::UnknownName {
                    key,
                    name: name.clone(),
                }),
            (Slot::Choice { .. }, _) => Err(wrong("a name in quotes")),
        }
    }

    /// The value as a person would write it: a number with an exponent when very large or
    /// very small, a count whole, a name in quotes.
    pub fn text(self) -> String {
        match self {
            Value::Real(v) => short_number(v),
            Value::Count(n) => n.to_string(),
            Value::Choice(name) => format!("\"{name}\""),
        }
    }
}

/// What is wrong with setting one key (the key and where it was set are a
/// [`crate::model::overrides::SetError`]'s).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetErrorKind {
    /// Text that is not of the form `KEY=VALUE` (`DAY:KEY=VALUE` for an `--at`).
    #[error("expected {0}")]
    Syntax(&'static str),
    /// An `--at` whose day is not a finite number.
    #[error("the day `{0}` is not a finite number")]
    NotADay(String),
    /// The schema has no such key.
    #[error("unknown key; {}", unknown_key_hint(.0))]
    UnknownKey(String),
    /// The text is not one TOML value.
    #[error("`{text}` is not a TOML value (allowed: {})", .key.doc().allowed())]
    NotAValue {
        /// The key.
        key: Key,
        /// The text as typed.
        text: String,
    },
    /// A value of another type than the key's.
    #[error("wrong type: {expected} was expected, not {found} (allowed: {})", .key.doc().allowed())]
    WrongType {
        /// The key.
        key: Key,
        /// What the key takes.
        expected: &'static str,
        /// What was given.
        found: Box<toml::Value>,
    },
    /// A value outside the key's own range.
    #[error("`{key}` = {value} is out of range (allowed: {})", .key.doc().range.text())]
    OutOfRange {
        /// The key.
        key: Key,
        /// The value, as a person writes it.
        value: String,
    },
    /// A name that is not one of a named option's.
    #[error("`{key}` = \"{name}\" is not one of its names (allowed: {})", .key.doc().allowed())]
    UnknownName {
        /// The key.
        key: Key,
        /// The name given.
        name: String,
    },
    /// A key that may not change during a run, in a protocol step or a live apply.
    #[error(
        "`{0}` may not change during a run (the keys that may: culture, oxygen, cells, mechanics constants and time.dt_hours; `poromix check --explain` marks them)"
    )]
    NotDuringRun(Key),
    /// Two spellings of one key in one table (or two flags of one key).
    #[error(transparent)]
    Twice(Box<crate::model::params::GivenTwice>),
    /// The values together break a constraint (of keys jointly, or of a protocol).
    #[error("{0}")]
    Invalid(Box<ParamError>),
}

impl Params {
    /// The value of `key`.
    pub fn get(&self, key: Key) -> Value {
        match key.doc().slot {
            Slot::Real { get, .. } => Value::Real(get(self)),
            Slot::Count { get, .. } => Value::Count(get(self)),
            Slot::Choice { get, .. } => Value::Choice(get(self)),
        }
    }

    /// Sets `key` to `value`, directly on its field: the one setter behind `--set`, `--at`,
    /// `[[protocol]]` steps, lesson scenes, the explorer's panel, sweeps and sensitivity
    /// factors. The value must have the key's type and lie in the key's own range (a
    /// finite number); the constraints that join keys are [`Params::validate`]'s, once all
    /// values are set. Nothing is written on an error.
    pub fn set(&mut self, key: Key, value: Value) -> Result<(), SetErrorKind> {
        let d = key.doc();
        let out_of_range = || SetErrorKind::OutOfRange {
            key,
            value: value.text(),
        };
        match (d.slot, value) {
            (Slot::Real { set, .. }, Value::Real(v)) => {
                if !(v.is_finite() && d.range.holds(v)) {
                    return Err(out_of_range());
                }
                set(self, v);
            }
            (Slot::Count { set, .. }, Value::Count(n)) => {
                if !d.range.holds(n as f64) {
                    return Err(out_of_range());
                }
                set(self, n);
            }
            (Slot::Choice { set, .. }, Value::Choice(name)) => {
                if !set(self, name) {
                    return Err(SetErrorKind::UnknownName {
                        key,
                        name: name.to_string(),
                    });
                }
            }
            (_, value) => {
                return Err(SetErrorKind::WrongType {
                    key,
                    expected: match d.slot {
                        Slot::Real { .. } => "a number",
                        Slot::Count { .. } => "a whole number",
                        Slot::Choice { .. } => "a name in quotes",
                    },
                    found: Box::new(value.to_toml()),
                });
            }
        }
        Ok(())
    }
}

/// The documentation of `key`, if it is in the schema.
pub fn doc(key: &str) -> Option<&'static KeyDoc> {
    KEYS.iter().find(|d| d.key == key)
}

/// Keys of the schema closest to `key` (Jaro–Winkler, best first), for "did you mean".
pub(crate) fn suggest(key: &str) -> Vec<&'static str> {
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

/// What to tell someone who typed the unknown key `key`: the closest keys, or where the
/// list of keys is.
pub(crate) fn unknown_key_hint(key: &str) -> String {
    let near = suggest(key);
    if near.is_empty() {
        "see `poromix check default --explain` for every key".to_string()
    } else {
        format!(
            "did you mean {}?",
            near.iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(" or ")
        )
    }
}

/// A range of one number key, typed `KEY=LO:HI`, `KEY=LO:HI:log` or `KEY=LO:HI:lin` on the
/// command line (`sensitivity --vary`, `steady --continue`).
#[derive(Debug, Clone)]
pub struct KeyRange {
    /// The key.
    pub key: Key,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Spaced in log(value) (`:log`; both ends > 0).
    pub log: bool,
}

/// Why a `KEY=LO:HI[:log|:lin]` range is not usable (said without the flag).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RangeError {
    /// Not of the form.
    #[error("expected KEY=LO:HI[:log|:lin], e.g. cells.k_g=1e-7:1e-5:log")]
    Syntax,
    /// A spacing other than `log` or `lin`.
    #[error("unknown spacing `{0}` (allowed: log, lin)")]
    Spacing(String),
    /// An end that is not a finite number.
    #[error("{end} `{text}` is not a finite number")]
    NotANumber {
        /// `LO` or `HI`.
        end: &'static str,
        /// The text given.
        text: String,
    },
    /// LO >= HI.
    #[error("LO must be below HI (LO = {lo}, HI = {hi})")]
    Reversed {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// A `:log` range with LO <= 0.
    #[error("a :log range needs LO > 0 (LO = {0})")]
    LogNeedsPositive(f64),
    /// A key of a protocol step other than its day.
    #[error(
        "`{0}` belongs to a protocol step: only `sensitivity --vary protocol.K.day` varies one"
    )]
    ProtocolKey(String),
    /// A key the schema lacks.
    #[error("unknown key; {}", unknown_key_hint(.0))]
    UnknownKey(String),
    /// A named option, which has no range.
    #[error("`{0}` is a named option ({allowed}), not a number", allowed = .0.doc().allowed())]
    NamedOption(Key),
    /// An end outside the key's own range.
    #[error("{value} is out of range for {key} (allowed: {})", .key.doc().allowed())]
    OutOfRange {
        /// The key.
        key: Key,
        /// The end.
        value: f64,
    },
    /// An end the rest of the parameters do not allow.
    #[error("{key} = {value} with the other parameters: {error}")]
    WithTheOthers {
        /// The key.
        key: Key,
        /// The end.
        value: f64,
        /// What validation says.
        error: ParamError,
    },
}

/// Parses `KEY=LO:HI[:log|:lin]` (`LO:HI[:log|:lin]` alone means `default_key`) and checks
/// it: a number key of the schema, finite LO < HI, LO > 0 for `:log`, and each end allowed,
/// for the key alone and with the rest of `base`.
pub fn parse_key_range(
    raw: &str,
    base: &Params,
    default_key: Option<&str>,
) -> Result<KeyRange, RangeError> {
    let (name, range) = match (raw.split_once('='), default_key) {
        (Some((k, r)), _) => (k.trim(), r),
        (None, Some(k)) if raw.contains(':') => (k, raw),
        (None, _) => return Err(RangeError::Syntax),
    };
    if name.starts_with("protocol.") {
        return Err(RangeError::ProtocolKey(name.to_string()));
    }
    let Some(key) = Key::parse(name) else {
        return Err(RangeError::UnknownKey(name.to_string()));
    };
    if matches!(key.doc().slot, Slot::Choice { .. }) {
        return Err(RangeError::NamedOption(key));
    }
    let (lo, hi, log) = parse_range(range)?;
    for v in [lo, hi] {
        if !key.doc().range.holds(v) {
            return Err(RangeError::OutOfRange { key, value: v });
        }
        let mut p = base.clone();
        Value::of_number(key, v)
            .ok_or(RangeError::OutOfRange { key, value: v })
            .and_then(|value| {
                p.set(key, value)
                    .map_err(|_| RangeError::OutOfRange { key, value: v })
            })?;
        p.validate().map_err(|error| RangeError::WithTheOthers {
            key,
            value: v,
            error,
        })?;
    }
    Ok(KeyRange { key, lo, hi, log })
}

/// Parses `LO:HI[:log|:lin]`: finite LO < HI, and LO > 0 for `:log`; (LO, HI, log).
pub(crate) fn parse_range(range: &str) -> Result<(f64, f64, bool), RangeError> {
    let parts: Vec<&str> = range.split(':').map(str::trim).collect();
    let log = match parts.as_slice() {
        [_, _] | [_, _, "lin"] => false,
        [_, _, "log"] => true,
        [_, _, other] => return Err(RangeError::Spacing(other.to_string())),
        _ => return Err(RangeError::Syntax),
    };
    let number = |text: &str, end: &'static str| {
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| RangeError::NotANumber {
                end,
                text: text.to_string(),
            })
    };
    let (lo, hi) = (number(parts[0], "LO")?, number(parts[1], "HI")?);
    if lo >= hi {
        return Err(RangeError::Reversed { lo, hi });
    }
    if log && lo <= 0.0 {
        return Err(RangeError::LogNeedsPositive(lo));
    }
    Ok((lo, hi, log))
}

/// The default of every key as TOML value text, from `Params::default()`.
pub fn defaults() -> Vec<(String, String)> {
    flatten(&Params::default())
}

/// Every leaf of `params` serialised: (dotted key, TOML value text), in file order. A key
/// that serialisation leaves out at its default (`time.scheme`, written only when it is
/// not backward Euler) is put in after the key before it in [`KEYS`], so that every
/// parameter set gives the same keys in the same order.
pub fn flatten(params: &Params) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    if let Ok(toml::Value::Table(t)) = toml::Value::try_from(params) {
        for (section, v) in &t {
            if let toml::Value::Table(inner) = v {
                for (key, value) in inner {
                    out.push((format!("{section}.{key}"), value.to_string()));
                }
            }
        }
    }
    for (j, doc) in KEYS.iter().enumerate() {
        if out.iter().any(|(k, _)| k == doc.key) {
            continue;
        }
        let after = j
            .checked_sub(1)
            .and_then(|b| out.iter().position(|(k, _)| k == KEYS[b].key))
            .map_or(0, |i| i + 1);
        let value = params.get(Key::named(doc.key)).to_toml().to_string();
        out.insert(after, (doc.key.to_string(), value));
    }
    out
}

/// The `--explain` text: one block per key.
pub fn explain() -> String {
    let defaults = defaults();
    let mut s = String::from(
        "Every key of a preset (TOML, [section] then name = value; all optional). The default\n\
         is the paper's value in the default scenario, static-ic1-kg2-csat, except where the\n\
         paper leaves a gap (MODEL.md's [choice]s) and for two keys beyond the paper:\n\
         mechanics.kinematics = \"finite\" (the paper's model is \"small\", MODEL.md §9) and\n\
         solver.switch_timing = \"lagged\" (the paper's iteration is \"implicit\", MODEL.md §6.5).\n\
         Units are CGS unless the name says otherwise. Keys marked `during a run` may also\n\
         change in a [[protocol]] step (or with --at DAY:key=value) from a day on.\n\n",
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
        let during = if may_change_during_run(d.key) {
            "  during a run"
        } else {
            ""
        };
        s.push_str(&format!(
            "  {}  [{}]  default {}  allowed {}{during}\n      {}\n",
            d.key,
            d.unit.cgs(),
            default,
            d.allowed(),
            d.meaning
        ));
    }
    s.push_str(
        "[[protocol]]  (repeatable: one table per step, in order of day)\n  \
         day  [days]  allowed 0 <= day < time.end_days, after the step before\n      \
         the step applies at the first step boundary at or after this day (the time grid is not shifted)\n  \
         set  [table]  allowed keys marked `during a run`, each in its range\n      \
         the changed keys and their values, e.g. set = { \"culture.traction\" = 1.0 }\n",
    );
    s
}

/// A parameter outside its allowed range.
///
/// A constraint that joins keys (the initial fractions' sum) names all of them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.text())]
pub struct ParamError {
    /// The dotted keys as written in a preset, e.g. `["time.dt_hours"]`; more than one when
    /// the constraint joins keys.
    pub keys: Vec<String>,
    /// The offending value, as text.
    pub value: String,
    /// The allowed range, e.g. `> 0`.
    pub allowed: String,
    /// What is wrong when it is not a value out of its range (a key that may not change
    /// during a run, an unknown key): said in place of "out of range".
    pub why: Option<String>,
    /// The step of the protocol (from 1) the error is in, when it is a step's (its day, a
    /// key it sets, or what it breaks).
    pub step: Option<usize>,
}

fn check(key: &str, value: f64, ok: bool, allowed: &str) -> Result<(), ParamError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ParamError {
            keys: vec![key.to_string()],
            value: short_number(value),
            allowed: allowed.to_string(),
            why: None,
            step: None,
        })
    }
}

/// `value` as a person would write it: plain for ordinary magnitudes, with an exponent for
/// very large or very small ones (`1e306`, not 307 digits).
fn short_number(value: f64) -> String {
    let a = value.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e15).contains(&a) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

/// Rejects impossible values of the keys (the protocol aside: [`Params::validate`] checks
/// both): the first offending key, its value and its allowed range. Each key's own range
/// comes from its declaration in [`KEYS`]; the constraints that join keys follow. The
/// number of steps is checked by [`crate::model::protocol::validate`], which counts each Δt
/// of the protocol from where it starts.
pub(crate) fn validate_keys(params: &Params) -> Result<(), ParamError> {
    for d in KEYS {
        if let Some(v) = d.get(params) {
            check(d.key, v, d.range.holds(v), &d.range.text())?;
        }
    }
    let i = &params.initial;
    let sum = i.a_n + i.a_v + i.a_q + i.a_ecm;
    check(
        "initial.a_n",
        sum,
        sum > 0.0 && sum < 1.0,
        "a_n + a_v + a_q + a_ecm in (0, 1)",
    )
    .map_err(|e| ParamError {
        keys: ["a_n", "a_v", "a_q", "a_ecm"]
            .map(|k| format!("initial.{k}"))
            .to_vec(),
        ..e
    })?;
    Ok(())
}

/// The most steps a run may take.
pub(crate) const MAX_STEPS: f64 = 1e7;

/// Refuses a run of more than [`MAX_STEPS`] steps of `time.dt_hours` to `time.end_days`
/// (without a protocol that changes Δt, which [`crate::model::protocol::validate`] counts
/// segment by segment).
pub(crate) fn check_step_count(params: &Params) -> Result<(), ParamError> {
    check(
        "time.end_days",
        params.time.end_days,
        params.time.end_days * 24.0 / params.time.dt_hours <= MAX_STEPS,
        "at most 1e7 steps of time.dt_hours",
    )
}

impl ParamError {
    /// The message: "`key` = value is out of range (allowed: …)", or with [`Self::why`]
    /// "`key` = value: why".
    pub fn text(&self) -> String {
        match &self.why {
            Some(why) => format!("`{}` = {}: {why}", self.keys_text(), self.value),
            None => format!(
                "`{}` = {} is out of range (allowed: {})",
                self.keys_text(),
                self.value,
                self.allowed
            ),
        }
    }

    /// The first key, where a preset's error is located.
    pub fn key(&self) -> &str {
        self.keys.first().map_or("", String::as_str)
    }

    /// The keys as one text: `time.dt_hours`, or `initial.a_n + a_v + a_q + a_ecm` for keys
    /// of one section.
    pub(crate) fn keys_text(&self) -> String {
        let section = |k: &str| k.split_once('.').map_or("", |(s, _)| s).to_string();
        let first = self.key();
        let mut text = first.to_string();
        for k in self.keys.iter().skip(1) {
            let shown = match k.split_once('.') {
                Some((s, name)) if s == section(first) => name,
                _ => k.as_str(),
            };
            text.push_str(" + ");
            text.push_str(shown);
        }
        text
    }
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

    /// Every declared range is what the setter and `validate` enforce: values just
    /// outside it are refused by [`Params::set`] (nothing written) and, read from a file,
    /// by `validate` with the key and the range's words; every name of a choice sets,
    /// validates and is serde's name of the same option.
    #[test]
    fn ranges_are_what_the_setter_and_validate_enforce() {
        let good = Params::default();
        for key in Key::all() {
            let d = key.doc();
            if let Slot::Choice { names, .. } = d.slot {
                for name in names {
                    let mut p = good.clone();
                    p.set(key, Value::Choice(name)).unwrap();
                    p.validate().unwrap();
                    assert_eq!(with(d.key, &format!("\"{name}\"")), p, "{key}");
                    assert_eq!(p.get(key), Value::Choice(name));
                }
                assert!(matches!(
                    good.clone().set(key, Value::Choice("no-such-name")),
                    Err(SetErrorKind::UnknownName { .. })
                ));
                continue;
            }
            assert!(d.range.holds(d.get(&good).unwrap()), "{key}: default");
            for v in d.range.outside() {
                let mut p = good.clone();
                if let Some(value) = Value::of_number(key, v) {
                    let e = p.set(key, value).expect_err(d.key);
                    assert!(matches!(e, SetErrorKind::OutOfRange { .. }), "{key}: {e}");
                }
                assert_eq!(p, good, "{key}: {v} was written");
                if matches!(d.slot, Slot::Count { .. }) && v < 0.0 {
                    continue; // no file holds a negative count: serde refuses it
                }
                let text = match d.slot {
                    Slot::Count { .. } => format!("{}", v as u64),
                    _ => format!("{v:?}"),
                };
                let e = with(d.key, &text).validate().expect_err(d.key);
                assert_eq!(e.key(), d.key, "{}: {v} gave {e}", d.key);
                assert_eq!(e.allowed, d.range.text());
            }
            // Whatever the number, neither passes a non-finite one.
            if let Slot::Real { .. } = d.slot {
                let mut p = good.clone();
                assert!(p.set(key, Value::Real(f64::NAN)).is_err(), "{key}");
                assert_eq!(with(d.key, "nan").validate().unwrap_err().key(), d.key);
            }
        }
    }

    /// A key's value round-trips through the setter, and a value of another type is
    /// refused with the type it takes.
    #[test]
    fn the_setter_takes_values_of_the_keys_type() {
        let mut p = Params::default();
        let elements = Key::named("domain.elements");
        p.set(elements, Value::Count(20)).unwrap();
        assert_eq!((p.domain.elements, p.get(elements)), (20, Value::Count(20)));
        let e = p.set(elements, Value::Real(20.0)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "wrong type: a whole number was expected, not 20.0 (allowed: 2..=1000000)"
        );
        let k_g = Key::named("cells.k_g");
        assert_eq!(
            Value::from_toml(k_g, &toml::Value::Integer(1)),
            Ok(Value::Real(1.0))
        );
        assert!(matches!(
            Value::from_toml(elements, &toml::Value::Integer(-3)),
            Err(SetErrorKind::WrongType { .. })
        ));
        assert_eq!(Key::parse("cells.k_g"), Some(k_g));
        assert_eq!(Key::parse("cells.kg"), None);
        assert_eq!(Key::all().count(), KEYS.len());
        assert!(Key::all().all(|k| Key::parse(k.name()) == Some(k)));
    }

    /// The access of a key is what a protocol step allows.
    #[test]
    fn access_says_who_may_set_a_key() {
        assert_eq!(Key::named("domain.elements").access(), Access::File);
        assert_eq!(Key::named("solver.tol").access(), Access::File);
        assert_eq!(Key::named("mechanics.kinematics").access(), Access::File);
        assert_eq!(Key::named("oxygen.d_solid").access(), Access::Protocol);
        assert_eq!(Key::named("cells.k_g").access(), Access::Live);
        assert_eq!(Key::named("time.dt_hours").access(), Access::Live);
        // Every key named live is a key that may change during a run.
        for name in LIVE {
            assert_eq!(
                Key::parse(name).map(Key::access),
                Some(Access::Live),
                "{name}"
            );
        }
    }

    #[test]
    fn ranges_read_as_before() {
        let text = |key: &str| doc(key).unwrap().allowed();
        assert_eq!(text("time.dt_hours"), "0 < value <= 1e6");
        assert_eq!(
            text("time.end_days"),
            "0 < value <= 1e8; at most 1e7 steps of time.dt_hours"
        );
        assert_eq!(
            text("initial.a_n"),
            "0 <= value < 1; a_n + a_v + a_q + a_ecm in (0, 1)"
        );
        assert_eq!(text("mechanics.g_star"), "-1 < value < 1");
        assert_eq!(text("domain.elements"), "2..=1000000");
        assert_eq!(text("solver.freeze_after"), ">= 1");
        assert_eq!(text("mechanics.kinematics"), "\"finite\" | \"small\"");
    }

    #[test]
    fn suggestions_find_near_misses() {
        assert_eq!(suggest("time.dt_hour").first(), Some(&"time.dt_hours"));
        assert_eq!(suggest("dt_hours").first(), Some(&"time.dt_hours"));
        assert!(suggest("zzzzzz").is_empty());
        assert!(explain().contains("mechanics.growth_law"));
    }

    #[test]
    fn impossible_values_name_key_and_range() {
        let mut p = Params::default();
        p.time.dt_hours = 0.0;
        let e = p.validate().unwrap_err();
        assert_eq!(e.key(), "time.dt_hours");
        assert_eq!(e.allowed, "0 < value <= 1e6");

        let mut p = Params::default();
        p.domain.elements = 1;
        assert_eq!(p.validate().unwrap_err().key(), "domain.elements");

        let mut p = Params::default();
        p.cells.k_apo = -1.0;
        assert_eq!(p.validate().unwrap_err().key(), "cells.k_apo");

        let mut p = Params::default();
        p.initial.a_n = 0.5;
        p.initial.a_v = 0.5;
        let e = p.validate().unwrap_err();
        assert!(e.keys.iter().any(|k| k == "initial.a_v"), "{e}");

        let mut p = Params::default();
        p.initial.c0 = -1e-6;
        assert_eq!(p.validate().unwrap_err().key(), "initial.c0");

        let mut p = Params::default();
        p.mechanics.mu = f64::NAN;
        assert_eq!(p.validate().unwrap_err().key(), "mechanics.mu");

        // Huge steps and ends are refused with a readable value, so that Δt in seconds and
        // every time derived from it stay finite.
        let mut p = Params::default();
        p.time.dt_hours = 1e306;
        let e = p.validate().unwrap_err();
        assert_eq!((e.key(), e.value.as_str()), ("time.dt_hours", "1e306"));
        let mut p = Params::default();
        p.time.end_days = 1e9;
        assert_eq!(p.validate().unwrap_err().key(), "time.end_days");
    }

    #[test]
    fn a_joint_constraint_names_every_key() {
        let mut p = Params::default();
        p.initial.a_n = 0.5;
        p.initial.a_v = 0.5;
        let e = p.validate().unwrap_err();
        assert_eq!(
            e.keys,
            ["initial.a_n", "initial.a_v", "initial.a_q", "initial.a_ecm"]
        );
        assert!(
            e.to_string()
                .starts_with("`initial.a_n + a_v + a_q + a_ecm` = "),
            "{e}"
        );
    }
}
