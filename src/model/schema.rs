//! Every parameter declared once: its dotted key, units, meaning, typed range and where it
//! lives in [`Params`]. [`Params::validate`] checks the ranges from it, `poromix check
//! --explain` prints it, `--set` and `--vary` suggest keys and quote ranges from it, and the
//! explorer's parameter panel reads and writes through it. The tests below keep it in step
//! with `Params` (every key of the serialised defaults is declared and vice versa).

use crate::model::Params;

/// How a key's value is read and written, as a number (choices go through serde).
#[derive(Debug, Clone, Copy)]
pub enum Access {
    /// A number field (counts are rounded when set).
    Number {
        /// Reads the value.
        get: fn(&Params) -> f64,
        /// Writes the value.
        set: fn(&mut Params, f64),
    },
    /// A named option, checked when the preset is read.
    Choice,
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
    /// One of the quoted names, `"a" | "b"`.
    Choices(&'static str),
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
            Range::Choices(names) => names.into(),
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
    /// Units ("–" for dimensionless, "choice" for a named option).
    pub units: &'static str,
    /// What it is.
    pub meaning: &'static str,
    /// Allowed values of the key alone.
    pub range: Range,
    /// A constraint it shares with other keys, checked by [`Params::validate`] after the
    /// single-key ranges.
    pub also: Option<&'static str>,
    /// How to read and write it in [`Params`].
    pub access: Access,
}

impl KeyDoc {
    /// The allowed values in words, shared constraints included.
    pub fn allowed(&self) -> String {
        match self.also {
            Some(a) => format!("{}; {a}", self.range.text()),
            None => self.range.text(),
        }
    }

    /// The value in `p`, for a number key.
    pub fn get(&self, p: &Params) -> Option<f64> {
        match self.access {
            Access::Number { get, .. } => Some(get(p)),
            Access::Choice => None,
        }
    }

    /// Sets a number key in `p` (counts rounded); choices are left alone.
    pub fn set(&self, p: &mut Params, v: f64) {
        if let Access::Number { set, .. } = self.access {
            set(p, v);
        }
    }
}

macro_rules! real {
    ($sec:ident . $name:ident, $units:expr, $range:expr, $meaning:expr $(, also $also:expr)?) => {
        KeyDoc {
            key: concat!(stringify!($sec), ".", stringify!($name)),
            units: $units,
            meaning: $meaning,
            range: $range,
            also: also!($($also)?),
            access: Access::Number {
                get: |p: &Params| p.$sec.$name,
                set: |p: &mut Params, v: f64| p.$sec.$name = v,
            },
        }
    };
}

macro_rules! count {
    ($sec:ident . $name:ident : $ty:ty, $units:expr, $range:expr, $meaning:expr) => {
        KeyDoc {
            key: concat!(stringify!($sec), ".", stringify!($name)),
            units: $units,
            meaning: $meaning,
            range: $range,
            also: None,
            access: Access::Number {
                get: |p: &Params| p.$sec.$name as f64,
                set: |p: &mut Params, v: f64| p.$sec.$name = v.round().clamp(0.0, 1e9) as $ty,
            },
        }
    };
}

macro_rules! choice {
    ($sec:ident . $name:ident, $meaning:expr, $names:expr) => {
        KeyDoc {
            key: concat!(stringify!($sec), ".", stringify!($name)),
            units: "choice",
            meaning: $meaning,
            range: Range::Choices($names),
            also: None,
            access: Access::Choice,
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
        "cm",
        Range::Positive,
        "L, construct thickness"
    ),
    count!(domain.elements: usize, "–", Range::Counts(2, 1_000_000), "N, number of uniform elements (nodes 0..=N)"),
    real!(
        time.dt_hours,
        "h",
        Range::UpTo(0.0, 1e6),
        "Δt, backward-Euler time step (the last step is shortened to land on end_days)"
    ),
    real!(time.end_days, "days", Range::UpTo(0.0, 1e8), "T_end, final time", also "at most 1e7 steps of time.dt_hours"),
    real!(
        culture.traction,
        "dyne/cm²",
        Range::NonNegative,
        "T_b, fluid traction on the construct at x = L (1.0 = 100 mPa)"
    ),
    real!(
        culture.inflow_velocity,
        "cm/s",
        Range::NonNegative,
        "V_b, perfusion speed at x = L (5e-3 = 50 µm/s)"
    ),
    choice!(
        culture.inflow_convention,
        "sign of V_b: inflow gives V(L) = −V_b, outflow V(L) = +V_b",
        "\"inflow\" | \"outflow\""
    ),
    real!(
        culture.c_ext,
        "g/cm³",
        Range::NonNegative,
        "c_ext, O₂ concentration held at x = L"
    ),
    real!(initial.a_n, "–", Range::Fraction, "A_n, proliferating cells at x = 0", also "a_n + a_v + a_q + a_ecm in (0, 1)"),
    real!(initial.a_v, "–", Range::Fraction, "A_v, synthesising cells at x = 0", also "a_n + a_v + a_q + a_ecm in (0, 1)"),
    real!(initial.a_q, "–", Range::Fraction, "A_q, quiescent cells at x = 0", also "a_n + a_v + a_q + a_ecm in (0, 1)"),
    real!(initial.a_ecm, "–", Range::Fraction, "A_ECM, matrix at x = 0", also "a_n + a_v + a_q + a_ecm in (0, 1)"),
    real!(
        initial.decay_length_fraction,
        "–",
        Range::Positive,
        "L_d / L, decay length of the initial profiles A e^{−x/L_d}"
    ),
    real!(
        initial.c0,
        "g/cm³",
        Range::NonNegative,
        "c₀, initial O₂ concentration inside the construct"
    ),
    real!(
        oxygen.c_sat,
        "g/cm³",
        Range::NonNegative,
        "c_sat, saturation concentration"
    ),
    real!(
        oxygen.c_thr,
        "g/cm³",
        Range::NonNegative,
        "c_thr, hypoxia threshold (H_c = 0 below it)"
    ),
    real!(
        oxygen.c_apo,
        "g/cm³",
        Range::NonNegative,
        "c_apo, apoptosis concentration (unused by the 1D equations)"
    ),
    real!(
        oxygen.k_eq,
        "–",
        Range::Positive,
        "K_eq, O₂ partition coefficient solid/fluid"
    ),
    real!(
        oxygen.d_solid,
        "cm²/s",
        Range::Positive,
        "D_c,s, O₂ diffusivity in the solid"
    ),
    real!(
        oxygen.d_fluid,
        "cm²/s",
        Range::Positive,
        "D_c,fl, O₂ diffusivity in the fluid"
    ),
    real!(
        oxygen.r_n,
        "g/(cm³ s)",
        Range::NonNegative,
        "R_n, O₂ uptake of proliferating cells"
    ),
    real!(
        oxygen.r_v,
        "g/(cm³ s)",
        Range::NonNegative,
        "R_v, O₂ uptake of synthesising cells"
    ),
    real!(
        oxygen.r_q,
        "g/(cm³ s)",
        Range::NonNegative,
        "R_q, O₂ uptake of quiescent cells"
    ),
    real!(
        oxygen.k_half,
        "g/cm³",
        Range::Positive,
        "K_1/2, Michaelis–Menten half-saturation constant"
    ),
    choice!(
        oxygen.wall_flux,
        "O₂ flux at x = 0: advective (zero diffusive flux) or closed (zero total flux)",
        "\"advective\" | \"closed\""
    ),
    real!(
        cells.k_g,
        "1/s",
        Range::NonNegative,
        "k_g, proliferation rate (k_g1 = 1e-7, k_g2 = 1e-5)"
    ),
    real!(
        cells.k_g0,
        "1/s",
        Range::NonNegative,
        "k_g0, reference proliferation rate (informative, unused)"
    ),
    real!(
        cells.beta,
        "1/s",
        Range::NonNegative,
        "β, every transition rate β_{A→B}"
    ),
    real!(cells.tau_m, "s", Range::Positive, "τ_m, mitosis time"),
    real!(
        cells.k_apo,
        "1/s",
        Range::NonNegative,
        "k_apo, apoptosis rate"
    ),
    real!(
        cells.k_qui,
        "1/s",
        Range::NonNegative,
        "k_qui, quiescence (hypoxia) loss rate"
    ),
    real!(
        cells.k_deg,
        "1/s",
        Range::NonNegative,
        "k_deg, ECM degradation rate"
    ),
    real!(
        cells.e,
        "–",
        Range::NonNegative,
        "E, ECM production constant"
    ),
    real!(
        cells.k_gag,
        "cm⁶/(cell s g)",
        Range::NonNegative,
        "k_GAG, GAG synthesis rate"
    ),
    real!(
        cells.k_sat,
        "g/cm³",
        Range::NonNegative,
        "K_sat, proliferation half-saturation concentration"
    ),
    real!(
        cells.v_cell,
        "cm³",
        Range::Positive,
        "V_cell, volume of one cell"
    ),
    real!(
        cells.phi_ecm_max,
        "–",
        Range::Positive,
        "φ_ECM,max, ECM fraction at which synthesis stops"
    ),
    real!(
        cells.diffusivity,
        "cm²/s",
        Range::Positive,
        "D_η, diffusivity of every solid phase"
    ),
    real!(
        mechanics.lambda,
        "dyne/cm²",
        Range::NonNegative,
        "λ, Lamé's first parameter"
    ),
    real!(
        mechanics.mu,
        "dyne/cm²",
        Range::Positive,
        "μ, shear modulus"
    ),
    real!(
        mechanics.k_ref,
        "cm³ s/g",
        Range::Positive,
        "K_ref, reference permeability"
    ),
    real!(
        mechanics.mu_fluid,
        "g/(cm s)",
        Range::NonNegative,
        "μ_fl, fluid viscosity (informative; K_ref includes it)"
    ),
    choice!(
        mechanics.growth_law,
        "growth-strain law g_η: constant (g_η = g_star) or none (g_η = 0)",
        "\"constant\" | \"none\""
    ),
    real!(
        mechanics.g_star,
        "–",
        Range::Open(-1.0, 1.0),
        "g*, growth strain per unit volume fraction (growth_law = \"constant\")"
    ),
    real!(
        mechanics.isotropy_threshold,
        "dyne/cm²",
        Range::NonNegative,
        "r̄ μ, stress threshold of the isotropy switch (0.1 = 10 mPa)"
    ),
    real!(
        mechanics.viscosity,
        "dyne s/cm²",
        Range::NonNegative,
        "η, Kelvin–Voigt viscosity of the solid stress, T = H_A φ_s ε + η ∂ε/∂t − p − G (0 = the paper's elastic solid)"
    ),
    choice!(
        mechanics.kinematics,
        "finite-strain material form of MODEL.md §9 (default: every scenario reaches day 30) or small strain (the paper's model, MODEL.md §2)",
        "\"finite\" | \"small\""
    ),
    real!(
        solver.tol,
        "–",
        Range::Open(0.0, 1.0),
        "relative increment at which the fixed point has converged"
    ),
    count!(solver.max_iter: usize, "–", Range::Counts(1, 100_000), "most fixed-point iterations per step"),
    count!(solver.freeze_after: usize, "–", Range::AtLeast(1), "iterations after which the switches H_r, H_c are frozen for the step (with solver.switch_timing = \"lagged\", the default, in the first step only: later steps hold the switches of their start)"),
    count!(solver.max_halvings: u32, "–", Range::Counts(0, 30), "how often the adaptive substep may be halved: the smallest substep is dt / 2^max_halvings"),
    choice!(
        solver.linear,
        "linear solver of the (u, p) system",
        "\"condensed\" | \"sparse-lu\""
    ),
    choice!(
        solver.acceleration,
        "fixed-point acceleration: Anderson mixing of (c, phi), or the plain map of MODEL.md §6",
        "\"anderson\" | \"none\""
    ),
    count!(solver.anderson_depth: usize, "–", Range::Counts(1, 50), "past iterates Anderson mixing uses"),
    choice!(
        solver.initial_iterate,
        "where a step's iteration starts: extrapolated through the last accepted states (solver.extrapolation_order of them before the last), or the last state (MODEL.md §6, §6.6)",
        "\"extrapolated\" | \"previous\""
    ),
    count!(solver.extrapolation_order: usize, "–", Range::Counts(1, 3), "with solver.initial_iterate = \"extrapolated\": the order of the polynomial through the last accepted states a step starts from (1 = linear)"),
    choice!(
        solver.switch_timing,
        "when the switches H_r, H_c are evaluated: once per step from its start (lagged), or at every iterate (implicit, MODEL.md §6.4); MODEL.md §6.5",
        "\"lagged\" | \"implicit\""
    ),
];

/// Whether `key` may change during a run (in a protocol step or by the explorer's live
/// apply). The sections `culture`, `oxygen`, `cells` and `mechanics` may, and
/// `time.dt_hours`; `domain` (the mesh), `initial` (the state at t = 0), `time.end_days`,
/// `mechanics.kinematics` (small or finite strain is a different model, MODEL.md §9),
/// `mechanics.growth_law` (a different law) and `solver` (the numerics of the whole run)
/// may not.
pub fn may_change_during_run(key: &str) -> bool {
    let section = key.split_once('.').map_or(key, |(s, _)| s);
    match key {
        "time.dt_hours" => true,
        "mechanics.kinematics" | "mechanics.growth_law" => false,
        _ => matches!(section, "culture" | "oxygen" | "cells" | "mechanics"),
    }
}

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

/// What to tell someone who typed the unknown key `key`: the closest keys, or where the
/// list of keys is.
pub fn unknown_key_hint(key: &str) -> String {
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
    /// The key's documentation.
    pub doc: &'static KeyDoc,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Spaced in log(value) (`:log`; both ends > 0).
    pub log: bool,
}

/// Parses `KEY=LO:HI[:log|:lin]` (`LO:HI[:log|:lin]` alone means `default_key`) and checks
/// it: a number key of the schema, finite LO < HI, LO > 0 for `:log`, and each end allowed,
/// for the key alone and with the rest of `base`. The error says why, without the flag.
pub fn parse_key_range(
    raw: &str,
    base: &Params,
    default_key: Option<&str>,
) -> Result<KeyRange, String> {
    const SYNTAX: &str = "expected KEY=LO:HI[:log|:lin], e.g. cells.k_g=1e-7:1e-5:log";
    let (key, range) = match (raw.split_once('='), default_key) {
        (Some((k, r)), _) => (k.trim(), r),
        (None, Some(k)) if raw.contains(':') => (k, raw),
        (None, _) => return Err(SYNTAX.into()),
    };
    if key.starts_with("protocol.") {
        return Err(format!(
            "`{key}` belongs to a protocol step: only `sensitivity --vary protocol.K.day` varies one"
        ));
    }
    let Some(doc) = doc(key) else {
        return Err(format!("unknown key; {}", unknown_key_hint(key)));
    };
    if matches!(doc.access, Access::Choice) {
        return Err(format!(
            "`{key}` is a named option ({}), not a number",
            doc.allowed()
        ));
    }
    let (lo, hi, log) = parse_range(range)?;
    for v in [lo, hi] {
        if !doc.range.holds(v) {
            return Err(format!(
                "{v} is out of range for {key} (allowed: {})",
                doc.allowed()
            ));
        }
        let mut p = base.clone();
        doc.set(&mut p, v);
        p.validate()
            .map_err(|e| format!("{key} = {v} with the other parameters: {e}"))?;
    }
    Ok(KeyRange { doc, lo, hi, log })
}

/// Parses `LO:HI[:log|:lin]`: finite LO < HI, and LO > 0 for `:log`; (LO, HI, log).
pub fn parse_range(range: &str) -> Result<(f64, f64, bool), String> {
    const SYNTAX: &str = "expected KEY=LO:HI[:log|:lin], e.g. cells.k_g=1e-7:1e-5:log";
    let parts: Vec<&str> = range.split(':').map(str::trim).collect();
    let log = match parts.as_slice() {
        [_, _] | [_, _, "lin"] => false,
        [_, _, "log"] => true,
        [_, _, other] => return Err(format!("unknown spacing `{other}` (allowed: log, lin)")),
        _ => return Err(SYNTAX.into()),
    };
    let number = |text: &str, what: &str| {
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{what} `{text}` is not a finite number"))
    };
    let (lo, hi) = (number(parts[0], "LO")?, number(parts[1], "HI")?);
    if lo >= hi {
        return Err(format!("LO must be below HI (LO = {lo}, HI = {hi})"));
    }
    if log && lo <= 0.0 {
        return Err(format!("a :log range needs LO > 0 (LO = {lo})"));
    }
    Ok((lo, hi, log))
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
            d.units,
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
/// comes from its declaration in [`KEYS`]; the constraints that join keys follow.
pub fn validate_keys(params: &Params) -> Result<(), ParamError> {
    for d in KEYS {
        if let Some(v) = d.get(params) {
            check(d.key, v, d.range.holds(v), &d.range.text())?;
        }
    }
    check(
        "time.end_days",
        params.time.end_days,
        params.time.end_days * 24.0 / params.time.dt_hours <= 1e7,
        "at most 1e7 steps of time.dt_hours",
    )?;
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
    pub fn keys_text(&self) -> String {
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

    /// Every declared range is what `validate` enforces: values just outside it are refused
    /// with the key and the range's words; every listed choice reads and validates.
    #[test]
    fn ranges_are_what_validate_enforces() {
        for d in KEYS {
            if let Range::Choices(names) = d.range {
                for choice in names.split(" | ") {
                    with(d.key, choice).validate().unwrap();
                }
                continue;
            }
            let good = Params::default();
            assert!(d.range.holds(d.get(&good).unwrap()), "{}: default", d.key);
            for v in d.range.outside() {
                let mut p = good.clone();
                d.set(&mut p, v);
                let e = p.validate().expect_err(d.key);
                assert_eq!(e.key(), d.key, "{}: {v} gave {e}", d.key);
                assert_eq!(e.allowed, d.range.text());
            }
            // Whatever the number, validate never passes a non-finite one.
            let mut p = good.clone();
            d.set(&mut p, f64::NAN);
            if d.get(&p).unwrap().is_nan() {
                assert_eq!(p.validate().unwrap_err().key(), d.key);
            }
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
