//! Every parameter of MODEL.md §4, grouped in the sections of the preset schema.
//!
//! The paper's values are the `Default`s. All quantities are CGS (cm, g, s, dyne);
//! the few user-facing exceptions (`time.dt_hours`, `time.end_days`) say their unit in
//! their name. The struct deserialises from TOML with `serde` (every section and key is
//! optional and falls back to its default; unknown keys are rejected), and
//! [`Params::validate`] rejects impossible values with the dotted key and the allowed range.

use serde::{Deserialize, Deserializer, Serialize};
use std::collections::BTreeMap;

/// Seconds per hour.
pub(crate) const SECONDS_PER_HOUR: f64 = 3600.0;
/// Seconds per day.
pub(crate) const SECONDS_PER_DAY: f64 = 86_400.0;

/// The largest `time.dt_hours` (about 114 years): keeps Δt in seconds and every time
/// derived from it finite.
pub const MAX_DT_HOURS: f64 = 1e6;
/// The largest `time.end_days`.
pub const MAX_END_DAYS: f64 = 1e8;

/// All model, scenario and solver parameters. The default is the paper's table (MODEL.md §4)
/// in the explorer's default scenario, `static-ic1-kg2-csat` (static culture, IC1, high
/// proliferation, c_ext = c_sat): a preset states only what differs from it.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// Geometry and mesh (`[domain]`).
    pub domain: Domain,
    /// Time step and end time (`[time]`).
    pub time: Time,
    /// The bioreactor: static or perfused (`[culture]`).
    pub culture: Culture,
    /// Initial cell and matrix fractions (`[initial]`).
    pub initial: Initial,
    /// Oxygen transport and uptake (`[oxygen]`).
    pub oxygen: Oxygen,
    /// Population kinetics (`[cells]`).
    pub cells: Cells,
    /// Stress, permeability and growth (`[mechanics]`).
    pub mechanics: Mechanics,
    /// The fixed point and the linear solver (`[solver]`).
    pub solver: Solver,
    /// Changes during the run (`[[protocol]]`, [`crate::model::protocol`]); none by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub protocol: Vec<ProtocolStep>,
}

/// `[domain]`: the 1D construct Ω = (0, L) and its uniform mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Domain {
    /// L, construct thickness, cm. **\[choice\]** the paper gives none; 0.1 cm.
    pub length_cm: f64,
    /// Number of uniform elements N (nodes 0..=N). **\[choice\]** 100.
    pub elements: usize,
}

impl Default for Domain {
    fn default() -> Self {
        Self {
            length_cm: 0.1,
            elements: 100,
        }
    }
}

/// `[time]`: time step, final time and the time discretisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Time {
    /// Δt, hours. **\[choice\]** 1 h.
    pub dt_hours: f64,
    /// T_end, days. **\[choice\]** 30 days.
    pub end_days: f64,
    /// The time discretisation, see [`TimeScheme`] (MODEL.md §11). Written to a summary
    /// only when it is not the default, so that backward-Euler outputs keep their bytes.
    #[serde(skip_serializing_if = "TimeScheme::is_euler")]
    pub scheme: TimeScheme,
}

impl Default for Time {
    fn default() -> Self {
        Self {
            dt_hours: 1.0,
            end_days: 30.0,
            scheme: TimeScheme::Euler,
        }
    }
}

/// How every time derivative is discretised (MODEL.md §11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TimeScheme {
    /// **\[choice, default\]** Backward Euler: (yⁿ⁺¹ − yⁿ)/Δt, first order.
    #[default]
    Euler,
    /// Variable-step BDF2: (a₀ yⁿ⁺¹ + a₁ yⁿ + a₂ yⁿ⁻¹)/Δtₙ with ω = Δtₙ/Δtₙ₋₁,
    /// a₀ = (1 + 2ω)/(1 + ω), a₁ = −(1 + ω), a₂ = ω²/(1 + ω); second order where the
    /// solution is smooth. The first step, the substep after a halving, the first step after
    /// a protocol step that changes Δt and the shortened last step are backward Euler.
    Bdf2,
}

impl TimeScheme {
    /// True for [`TimeScheme::Euler`] (serde's `skip_serializing_if`).
    pub fn is_euler(&self) -> bool {
        *self == TimeScheme::Euler
    }
}

/// Sign convention of the boundary fluid flux V_b at x = L (MODEL.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InflowConvention {
    /// **\[choice, default\]** V(L) = −V_b: V_b is an inflow speed into the construct.
    Inflow,
    /// V(L) = +V_b: fluid leaves through x = L.
    Outflow,
}

/// `[culture]`: the bioreactor: loading and nutrient supply at x = L.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Culture {
    /// T_b, fluid traction on the construct at x = L, dyne/cm²: the paper's perfused
    /// culture 1.0 (100 mPa); default 0, the static culture of the default scenario.
    pub traction: f64,
    /// V_b, perfusion speed at x = L, cm/s: the paper's perfused culture 5e-3 (50 µm/s);
    /// default 0, the static culture of the default scenario.
    pub inflow_velocity: f64,
    /// Sign of V_b, see [`InflowConvention`].
    pub inflow_convention: InflowConvention,
    /// c_ext, O₂ concentration held at x = L, g/cm³ (default c_sat).
    pub c_ext: f64,
}

impl Default for Culture {
    fn default() -> Self {
        Self {
            traction: 0.0,
            inflow_velocity: 0.0,
            inflow_convention: InflowConvention::Inflow,
            c_ext: 6.4e-6,
        }
    }
}

/// `[initial]`: initial profiles φ_η = A_η e^{−x/L_d}, c = c₀ (MODEL.md §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// A_n, proliferating cells at x = 0 (IC1: 0.005, IC2: 0.05).
    pub a_n: f64,
    /// A_v, synthesising cells at x = 0 (IC1: 0.001, IC2: 0.01).
    pub a_v: f64,
    /// A_q, quiescent cells at x = 0 (IC1: 0.001, IC2: 0.01).
    pub a_q: f64,
    /// A_ECM, matrix at x = 0 (IC1: 0.001, IC2: 0.01).
    pub a_ecm: f64,
    /// L_d / L, decay length of the initial profiles as a fraction of L (MODEL.md: 1/5).
    pub decay_length_fraction: f64,
    /// c₀, initial O₂ concentration inside the construct, g/cm³.
    pub c0: f64,
}

impl Default for Initial {
    fn default() -> Self {
        Self {
            a_n: 0.005,
            a_v: 0.001,
            a_q: 0.001,
            a_ecm: 0.001,
            decay_length_fraction: 0.2,
            c0: 5e-6,
        }
    }
}

/// What the O₂ flux is at the scaffold wall x = 0 (MODEL.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OxygenWallFlux {
    /// **\[choice, default\]** zero *diffusive* flux: J_c = v_fl c, O₂ leaves with the fluid.
    Advective,
    /// zero *total* flux J_c = 0 (piles O₂ up when fluid leaves through x = 0).
    Closed,
}

/// How the O₂ flux between two nodes is discretised (MODEL.md §6.2, §6.8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum OxygenScheme {
    /// **\[default\]** Scharfetter–Gummel (§6.2): exact without reaction, first order in h
    /// wherever the cell Péclet number is large.
    #[default]
    Sg,
    /// **\[choice: beyond the paper\]** The complete flux (§6.8): the Scharfetter–Gummel flux
    /// plus the upwind node's share of the local source (mass, uptake, compression ∂v/∂x),
    /// with the nodal velocity at the wall; second order in h at every Péclet number.
    CompleteFlux,
}

impl OxygenScheme {
    /// True for [`OxygenScheme::Sg`] (serde's `skip_serializing_if`).
    pub fn is_sg(&self) -> bool {
        *self == OxygenScheme::Sg
    }
}

/// `[oxygen]`: dissolved O₂ transport and consumption.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Oxygen {
    /// c_sat, saturation concentration, g/cm³.
    pub c_sat: f64,
    /// c_thr, threshold below which cells turn quiescent-prone (H_c = 0), g/cm³.
    pub c_thr: f64,
    /// c_apo, apoptosis concentration, g/cm³ (in the paper's table; unused by the 1D equations).
    pub c_apo: f64,
    /// K_eq, O₂ partition coefficient solid/fluid, –.
    pub k_eq: f64,
    /// D_c,s, O₂ diffusivity in the solid, cm²/s.
    pub d_solid: f64,
    /// D_c,fl, O₂ diffusivity in the fluid, cm²/s.
    pub d_fluid: f64,
    /// R_n, O₂ uptake of proliferating cells, g/(cm³ s).
    pub r_n: f64,
    /// R_v, O₂ uptake of synthesising cells, g/(cm³ s).
    pub r_v: f64,
    /// R_q, O₂ uptake of quiescent cells, g/(cm³ s).
    pub r_q: f64,
    /// K_1/2, Michaelis–Menten half-saturation constant, g/cm³.
    pub k_half: f64,
    /// Flux condition at x = 0, see [`OxygenWallFlux`].
    pub wall_flux: OxygenWallFlux,
    /// The flux scheme, see [`OxygenScheme`] (MODEL.md §6.8). Written to a summary only
    /// when it is not the default, so that outputs of the default keep their bytes.
    #[serde(skip_serializing_if = "OxygenScheme::is_sg")]
    pub scheme: OxygenScheme,
}

impl Default for Oxygen {
    fn default() -> Self {
        Self {
            c_sat: 6.4e-6,
            c_thr: 1.6e-6,
            c_apo: 3.2e-7,
            k_eq: 0.1,
            d_solid: 0.75e-5,
            d_fluid: 1e-5,
            r_n: 3.9e-8,
            r_v: 3.9e-8,
            r_q: 1e-8,
            k_half: 3.2e-6,
            wall_flux: OxygenWallFlux::Advective,
            scheme: OxygenScheme::Sg,
        }
    }
}

/// `[cells]`: population kinetics (MODEL.md §2, matrices P and C).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Cells {
    /// k_g, proliferation rate, 1/s (k_g1 "low" = 1e-7, k_g2 "high" = 1e-5). Default k_g2,
    /// the default scenario's.
    pub k_g: f64,
    /// k_g0, the paper's reference proliferation rate, 1/s (informative; not used).
    pub k_g0: f64,
    /// β, every transition rate β_{A→B}, 1/s.
    pub beta: f64,
    /// τ_m, mitosis time, s.
    pub tau_m: f64,
    /// k_apo, apoptosis rate, 1/s.
    pub k_apo: f64,
    /// k_qui, quiescence (hypoxia) loss rate, 1/s.
    pub k_qui: f64,
    /// k_deg, ECM degradation rate, 1/s.
    pub k_deg: f64,
    /// E, ECM production constant, –.
    pub e: f64,
    /// k_GAG, GAG synthesis rate, cm⁶/(cell s g).
    pub k_gag: f64,
    /// K_sat, proliferation half-saturation concentration, g/cm³.
    pub k_sat: f64,
    /// V_cell, volume of one cell, cm³.
    pub v_cell: f64,
    /// φ_ECM,max, ECM fraction at which synthesis stops, –.
    pub phi_ecm_max: f64,
    /// D_η, diffusivity of every solid phase, cm²/s.
    pub diffusivity: f64,
}

impl Default for Cells {
    fn default() -> Self {
        Self {
            k_g: 1e-5,
            k_g0: 5.8e-6,
            beta: 1e-5,
            tau_m: 172_800.0,
            k_apo: 3.858e-7,
            k_qui: 3.858e-7,
            k_deg: 7.7e-7,
            e: 20.0,
            k_gag: 8.61e-11,
            k_sat: 1.927e-6,
            v_cell: 5.236e-10,
            phi_ecm_max: 0.1,
            diffusivity: 1e-9,
        }
    }
}

/// Growth-strain law g_η (MODEL.md §2, **\[choice\]**), as named in presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GrowthLawKind {
    /// g_n = g_v = g_q = g_ECM = `g_star` (default).
    Constant,
    /// No growth strain: g_η = 0.
    None,
}

/// Which form of the mechanics is solved (MODEL.md §2 and §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kinematics {
    /// The paper's small-strain model (MODEL.md §2, §6) on the fixed mesh x, one key away
    /// (`--set mechanics.kinematics=small`). Singular where the load exceeds what the
    /// thinning solid can carry (MODEL.md §8): the perfused IC1 scenarios leave it in their
    /// first hour and then stop.
    Small,
    /// **[choice: beyond the paper]** the Lagrangian, finite-strain form of MODEL.md §9 on
    /// the material mesh X, with the stress law σ = H_A φ_s (J² − 1)/2, which has exactly
    /// one equilibrium stretch J > 0 for every load; the default (MODEL.md §9): every one
    /// of the 16 scenarios reaches day 30 with it, and on the static presets it equals
    /// `small` to first order in the strain (≤ 1e-3).
    Finite,
}

/// `[mechanics]`: solid and fluid mechanics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mechanics {
    /// λ, Lamé's first parameter, dyne/cm².
    pub lambda: f64,
    /// μ, shear modulus, dyne/cm².
    pub mu: f64,
    /// K_ref, reference permeability, cm³ s/g.
    pub k_ref: f64,
    /// μ_fl, fluid viscosity, g/(cm s) (informative; K_ref already includes it).
    pub mu_fluid: f64,
    /// Growth-strain law, see [`GrowthLawKind`].
    pub growth_law: GrowthLawKind,
    /// g*, growth strain per unit volume fraction for `growth_law = "constant"`, –.
    pub g_star: f64,
    /// r̄ μ, the stress threshold of the isotropy switch, dyne/cm² (10 mPa = 0.1): r̄ = this / μ.
    pub isotropy_threshold: f64,
    /// Small or finite strain, see [`Kinematics`].
    pub kinematics: Kinematics,
    /// η, viscosity of a Kelvin–Voigt term in the solid stress, dyne·s/cm²
    /// (**\[choice: beyond the paper\]**, its "future perspectives"):
    /// T = H_A φ_s ∂u/∂x + η ∂/∂t(∂u/∂x) − p − G, with finite strain
    /// σ = H_A φ_s E + η ∂E/∂t − p − G. 0 (the
    /// default) is the paper's elastic solid. See [`super::laws::viscous_stretch`].
    pub viscosity: f64,
}

impl Default for Mechanics {
    fn default() -> Self {
        Self {
            lambda: 5.1937e3,
            mu: 1.8248e3,
            k_ref: 1.67e-5,
            mu_fluid: 1.002e-2,
            growth_law: GrowthLawKind::Constant,
            g_star: 4e-4,
            isotropy_threshold: 0.1,
            kinematics: Kinematics::Finite,
            viscosity: 0.0,
        }
    }
}

/// Which linear solver handles the (u, p) saddle-point system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LinearSolver {
    /// u eliminated exactly element by element, then a twisted elimination of the
    /// positive definite tridiagonal system left for p; O(N), no allocation (default).
    Condensed,
    /// faer's general sparse LU, symbolic factorisation reused across steps.
    SparseLu,
}

/// How successive fixed-point iterates are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Acceleration {
    /// The plain map of MODEL.md §6: U⁽ᵐ⁺¹⁾ = G(U⁽ᵐ⁾).
    None,
    /// Anderson mixing of (c, φ) over the last `solver.anderson_depth` iterates (default).
    /// Converges to the same fixed point, in far fewer iterations on the perfused presets.
    Anderson,
}

/// Where the fixed-point iteration of a step starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialIterate {
    /// U⁽⁰⁾ = Uⁿ, as MODEL.md §6 writes it.
    Previous,
    /// U⁽⁰⁾ = Uⁿ + (Δt/Δtⁿ⁻¹)(Uⁿ − Uⁿ⁻¹), the linear extrapolation of the last two
    /// accepted states (default), c and φ each kept within [½, 2] of Uⁿ; Uⁿ on the first
    /// step and on every retry of a failed substep. It starts the same iteration closer to
    /// the same fixed point: about 15 % fewer iterations over a sensitivity study's box.
    Extrapolated,
}

/// When the Heaviside switches H_r (isotropy) and H_c (O₂) are evaluated within a step
/// (MODEL.md §6.5, **\[choice\]**).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SwitchTiming {
    /// H_r and H_c for step n → n+1 computed once from the last accepted state (rⁿ, cⁿ)
    /// and held for the whole step, all its substeps included (default). Each step is then
    /// a continuous fixed point with one solution, so the result does not depend on the
    /// solver's settings (start, mixing, `freeze_after`, halving). The first step of a run
    /// (all its substeps) stays implicit: the initial state has no strain, and a construct
    /// loaded at t = 0 is not isotropic for its first Δt.
    Lagged,
    /// The switches re-evaluated at every iterate and frozen after `solver.freeze_after`
    /// iterations (MODEL.md §6.4, the paper's Sect. 4.1 iteration as written): where
    /// r sits at r̄ a step may have several fixed points, and which one it lands on depends
    /// on the solver's settings. Kept for comparison with earlier results.
    Implicit,
}

/// `[solver]`: the fixed-point iteration of MODEL.md §6 and its safeguards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Solver {
    /// Relative increment below which the fixed point has converged. **\[choice\]** 1e-8.
    pub tol: f64,
    /// Most fixed-point iterations per step. **\[choice\]** 100.
    pub max_iter: usize,
    /// Iterations after which the switches H_r, H_c are frozen for the step. **\[choice\]** 10.
    /// With `switch_timing = "lagged"` (the default) it acts in the first step of a run
    /// only: every later step holds the switches of its start.
    pub freeze_after: usize,
    /// How many times the adaptive substep may be halved: the smallest substep is
    /// Δt / 2^max_halvings (1 h / 64 ≈ 56 s by default).
    pub max_halvings: u32,
    /// Linear solver of the (u, p) system, see [`LinearSolver`].
    pub linear: LinearSolver,
    /// Fixed-point acceleration, see [`Acceleration`].
    pub acceleration: Acceleration,
    /// Number of past iterates Anderson mixing uses.
    pub anderson_depth: usize,
    /// Where each step's iteration starts, see [`InitialIterate`].
    pub initial_iterate: InitialIterate,
    /// The order of the polynomial through the last accepted states that
    /// [`InitialIterate::Extrapolated`] starts from (1 = linear, 2, 3).
    pub extrapolation_order: usize,
    /// When the switches H_r, H_c are evaluated, see [`SwitchTiming`].
    pub switch_timing: SwitchTiming,
}

impl Default for Solver {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            max_iter: 100,
            freeze_after: 10,
            max_halvings: 6,
            linear: LinearSolver::Condensed,
            acceleration: Acceleration::Anderson,
            anderson_depth: 5,
            initial_iterate: InitialIterate::Extrapolated,
            extrapolation_order: 3,
            switch_timing: SwitchTiming::Lagged,
        }
    }
}

/// A named option of a preset (`"inflow"`, `"finite"`, …): its names as a preset file
/// writes them (serde's kebab-case names, tested to agree), in declaration order. The
/// schema reads and writes choice keys through it ([`crate::model::schema::Slot::Choice`]).
pub trait Named: Sized + Copy + 'static {
    /// Every name, in declaration order.
    const NAMES: &'static [&'static str];
    /// The option of each name, in the order of [`Self::NAMES`].
    const VALUES: &'static [Self];

    /// The name of this option.
    fn name(self) -> &'static str;

    /// The option named `name`, if it is one.
    fn named(name: &str) -> Option<Self> {
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| Self::VALUES[i])
    }
}

/// Implements [`Named`] for an enum from its variants and their names.
macro_rules! named {
    ($ty:ident { $($name:literal => $variant:ident),+ $(,)? }) => {
        impl Named for $ty {
            const NAMES: &'static [&'static str] = &[$($name),+];
            const VALUES: &'static [Self] = &[$($ty::$variant),+];
            fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }
    };
}

named!(InflowConvention { "inflow" => Inflow, "outflow" => Outflow });
named!(OxygenWallFlux { "advective" => Advective, "closed" => Closed });
named!(OxygenScheme { "sg" => Sg, "complete-flux" => CompleteFlux });
named!(GrowthLawKind { "constant" => Constant, "none" => None });
named!(Kinematics { "finite" => Finite, "small" => Small });
named!(LinearSolver { "condensed" => Condensed, "sparse-lu" => SparseLu });
named!(Acceleration { "anderson" => Anderson, "none" => None });
named!(InitialIterate { "extrapolated" => Extrapolated, "previous" => Previous });
named!(SwitchTiming { "lagged" => Lagged, "implicit" => Implicit });
named!(TimeScheme { "euler" => Euler, "bdf2" => Bdf2 });

/// One step of a protocol: from the first step boundary at or after `day`, the keys of
/// `set` take their values (the others keep theirs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProtocolStep {
    /// The day the change is due, days from t = 0 (0 <= day < `time.end_days`).
    pub day: f64,
    /// The changed keys (dotted, e.g. `culture.traction`) and their values. A preset may
    /// write them quoted (`"culture.traction" = 1.0`) or as nested tables
    /// (`culture.traction = 1.0`); both read as the dotted key.
    #[serde(deserialize_with = "dotted_keys")]
    pub set: BTreeMap<String, toml::Value>,
}

impl ProtocolStep {
    /// The step as `DAY:key=value,key=value` (the `--at` form, one per key joined by `,`).
    pub fn text(&self) -> String {
        let sets: Vec<String> = self.set.iter().map(|(k, v)| format!("{k}={v}")).collect();
        format!("{}:{}", self.day, sets.join(","))
    }
}

/// The `set` table with nested tables flattened into dotted keys; one key spelled twice
/// (`"cells.k_g" = 1e-6` beside `cells = { k_g = 2e-6 }`) is an error that names both
/// spellings.
fn dotted_keys<'de, D: Deserializer<'de>>(d: D) -> Result<BTreeMap<String, toml::Value>, D::Error> {
    let table = toml::Table::deserialize(d)?;
    flatten_dotted(table).map_err(serde::de::Error::custom)
}

/// One key given twice in one table, by two spellings.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{key}` is given twice, as {first} and as {second}: give it once")]
pub struct GivenTwice {
    /// The key.
    pub key: String,
    /// The first spelling.
    pub first: String,
    /// The second spelling.
    pub second: String,
}

/// A table of changes (a protocol step's or a lesson scene's `set`) as dotted keys and
/// values: nested tables (`cells = { k_g = 1e-6 }`, `cells.k_g = 1e-6`) and quoted dotted
/// keys (`"cells.k_g" = 1e-6`) alike. A key spelled twice is refused.
pub(crate) fn flatten_dotted(
    table: toml::Table,
) -> Result<BTreeMap<String, toml::Value>, GivenTwice> {
    /// The spelling of a path of table keys: each part quoted when it holds a dot.
    fn spelling(path: &[String]) -> String {
        path.iter()
            .map(|p| {
                if p.contains('.') {
                    format!("\"{p}\"")
                } else {
                    p.clone()
                }
            })
            .collect::<Vec<_>>()
            .join(".")
    }
    fn walk(
        path: &mut Vec<String>,
        table: toml::Table,
        out: &mut BTreeMap<String, (toml::Value, String)>,
    ) -> Result<(), GivenTwice> {
        for (k, v) in table {
            path.push(k);
            match v {
                toml::Value::Table(inner) => walk(path, inner, out)?,
                other => {
                    let key = path.join(".");
                    let spelled = spelling(path);
                    if let Some((_, first)) = out.get(&key) {
                        return Err(GivenTwice {
                            key,
                            first: first.clone(),
                            second: spelled,
                        });
                    }
                    out.insert(key, (other, spelled));
                }
            }
            path.pop();
        }
        Ok(())
    }
    let mut out = BTreeMap::new();
    walk(&mut Vec::new(), table, &mut out)?;
    Ok(out.into_iter().map(|(k, (v, _))| (k, v)).collect())
}

impl Params {
    /// The parameters without their protocol, each section cloned (the protocol, which may
    /// hold many steps, is not).
    pub(crate) fn without_protocol(&self) -> Params {
        Params {
            domain: self.domain.clone(),
            time: self.time.clone(),
            culture: self.culture.clone(),
            initial: self.initial.clone(),
            oxygen: self.oxygen.clone(),
            cells: self.cells.clone(),
            mechanics: self.mechanics.clone(),
            solver: self.solver.clone(),
            protocol: Vec::new(),
        }
    }

    /// Δt in seconds.
    pub fn dt_seconds(&self) -> f64 {
        self.time.dt_hours * SECONDS_PER_HOUR
    }

    /// T_end in seconds.
    pub fn end_seconds(&self) -> f64 {
        self.time.end_days * SECONDS_PER_DAY
    }

    /// V(L), the Darcy flux at x = L in cm/s, with the sign of [`InflowConvention`].
    pub(crate) fn darcy_flux_at_interface(&self) -> f64 {
        match self.culture.inflow_convention {
            InflowConvention::Inflow => -self.culture.inflow_velocity,
            InflowConvention::Outflow => self.culture.inflow_velocity,
        }
    }

    /// The model choices a result depends on, for reports and headers: the kinematics
    /// (MODEL.md §2/§9) and the switch timing (§6.5), e.g.
    /// `finite strain (mechanics.kinematics = "finite"), lagged switches (solver.switch_timing = "lagged")`.
    pub(crate) fn model_summary(&self) -> String {
        let kinematics = match self.mechanics.kinematics {
            Kinematics::Finite => "finite strain (mechanics.kinematics = \"finite\")",
            Kinematics::Small => "small strain (mechanics.kinematics = \"small\")",
        };
        let timing = match self.solver.switch_timing {
            SwitchTiming::Lagged => "lagged switches (solver.switch_timing = \"lagged\")",
            SwitchTiming::Implicit => "implicit switches (solver.switch_timing = \"implicit\")",
        };
        match self.time.scheme {
            // Backward Euler, the default, is not named (reports keep their text).
            TimeScheme::Euler => format!("{kinematics}, {timing}"),
            TimeScheme::Bdf2 => {
                format!("{kinematics}, {timing}, BDF2 in time (time.scheme = \"bdf2\")")
            }
        }
    }

    /// r̄ = (isotropy threshold)/μ, the dimensionless threshold of the isotropy switch.
    pub fn isotropy_threshold_strain(&self) -> f64 {
        self.mechanics.isotropy_threshold / self.mechanics.mu
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_the_paper_table() {
        let p = Params::default();
        p.validate().unwrap();
        assert_eq!(p.cells.beta, 1e-5);
        // The default scenario: static, IC1, k_g2, c_sat.
        assert_eq!((p.culture.traction, p.culture.inflow_velocity), (0.0, 0.0));
        assert_eq!((p.initial.a_n, p.initial.a_v), (0.005, 0.001));
        assert_eq!(p.cells.k_g, 1e-5);
        assert_eq!(p.culture.c_ext, p.oxygen.c_sat);
        assert_eq!(p.mechanics.lambda, 5.1937e3);
        assert!((p.isotropy_threshold_strain() - 0.1 / 1.8248e3).abs() < 1e-18);
    }
}
