//! Constitutive laws of MODEL.md §2, one named function per equation.
//!
//! Species are ordered (n, v, q, ECM) everywhere: proliferating, synthesising and
//! quiescent cells, then extracellular matrix.

use super::params::{Cells, GrowthLawKind, Mechanics, Oxygen, Params};
use nalgebra::{Matrix4, Vector4};

/// Index of proliferating cells φ_n.
pub const N: usize = 0;
/// Index of synthesising cells φ_v.
pub(crate) const V: usize = 1;
/// Index of quiescent cells φ_q.
pub(crate) const Q: usize = 2;
/// Index of extracellular matrix φ_ECM.
pub(crate) const ECM: usize = 3;
/// Short names of the four solid phases, in index order.
pub(crate) const SPECIES: [&str; 4] = ["phi_n", "phi_v", "phi_q", "phi_ecm"];

/// Growth-strain law g_η(φ) (MODEL.md §2, **\[choice\]**).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GrowthLaw {
    /// g_n = g_v = g_q = g_ECM = g* (dimensionless), the default with g* = 4e-4.
    Constant {
        /// g*, dimensionless.
        g_star: f64,
    },
    /// No growth strain.
    None,
}

impl GrowthLaw {
    /// The law selected by `mechanics.growth_law` / `mechanics.g_star`.
    pub(crate) fn from_mechanics(m: &Mechanics) -> Self {
        match m.growth_law {
            GrowthLawKind::Constant => GrowthLaw::Constant { g_star: m.g_star },
            GrowthLawKind::None => GrowthLaw::None,
        }
    }

    /// Growth strains (g_n, g_v, g_q, g_ECM) at volume fractions φ.
    pub fn strains(&self, _phi: &Vector4<f64>) -> Vector4<f64> {
        match *self {
            GrowthLaw::Constant { g_star } => Vector4::repeat(g_star),
            GrowthLaw::None => Vector4::zeros(),
        }
    }
}

/// H_A = λ + 2μ, the P-wave (oedometric) modulus, dyne/cm².
pub fn oedometric_modulus(m: &Mechanics) -> f64 {
    m.lambda + 2.0 * m.mu
}

/// H_B = 3λ + 2μ, the growth-stress modulus, dyne/cm².
pub(crate) fn growth_modulus(m: &Mechanics) -> f64 {
    3.0 * m.lambda + 2.0 * m.mu
}

/// φ_s = φ_n + φ_v + φ_q + φ_ECM, solid fraction (MODEL.md §1, **\[choice\]**).
pub fn solid_fraction(phi: &Vector4<f64>) -> f64 {
    phi.sum()
}

/// Ψ(φ_fl) = φ_fl² / (1 − φ_fl), the permeability shape (MODEL.md §2).
pub(crate) fn permeability_shape(phi_fl: f64) -> f64 {
    phi_fl * phi_fl / (1.0 - phi_fl)
}

/// K(φ_fl) = K_ref Ψ(φ_fl), permeability in cm³ s/g (MODEL.md §2).
pub fn permeability(k_ref: f64, phi_fl: f64) -> f64 {
    k_ref * permeability_shape(phi_fl)
}

/// G = H_A φ_n g_n + H_B (φ_v g_v + φ_q g_q + φ_ECM g_ECM), growth stress, dyne/cm² (MODEL.md §2).
pub fn growth_stress(h_a: f64, h_b: f64, phi: &Vector4<f64>, g: &Vector4<f64>) -> f64 {
    h_a * phi[N] * g[N] + h_b * (phi[V] * g[V] + phi[Q] * g[Q] + phi[ECM] * g[ECM])
}

/// g_v φ_v + g_q φ_q + g_ECM φ_ECM: the growth strain of the cells that do not divide and of
/// the matrix, the bracket H_B multiplies in G (MODEL.md §2). Where nothing loads the
/// construct (T_b = 0, p ≈ 0) equilibrium gives H_A φ_s ∂u/∂x = G, so the isotropy
/// indicator r = |φ_s ∂u/∂x − g_n φ_n| is (H_B/H_A) times this: φ_n's own growth strain
/// cancels out of r.
pub fn non_dividing_growth_strain(phi: &Vector4<f64>, g: &Vector4<f64>) -> f64 {
    phi[V] * g[V] + phi[Q] * g[Q] + phi[ECM] * g[ECM]
}

/// D_c(φ_fl) = D_c,fl (3k − 2φ_fl(k − 1)) / (3 + φ_fl(k − 1)), k = K_eq D_c,s/D_c,fl:
/// effective O₂ diffusivity, cm²/s (MODEL.md §2).
pub(crate) fn oxygen_diffusivity(o: &Oxygen, phi_fl: f64) -> f64 {
    let k = o.k_eq * o.d_solid / o.d_fluid;
    o.d_fluid * (3.0 * k - 2.0 * phi_fl * (k - 1.0)) / (3.0 + phi_fl * (k - 1.0))
}

/// r = |φ_s ∂u/∂x − g_n φ_n|, the isotropy indicator, dimensionless (paper Sect. 3); with
/// finite strain (MODEL.md §9) `du_dx` is the Green–Lagrange strain E of [`green_strain`].
pub fn isotropy_indicator(phi_s: f64, du_dx: f64, g_n: f64, phi_n: f64) -> f64 {
    (phi_s * du_dx - g_n * phi_n).abs()
}

/// J = s + √(s² + 1), s = `load`/`stiffness`: the one stretch J > 0 of an element whose
/// stress (H_A ψ_s/2)(J − 1/J) carries `load` = T_b + p̄_e + G_e (dyne/cm²), with
/// `stiffness` = H_A ψ_s (dyne/cm²) (MODEL.md §9, the (u, p) step). Evaluated without
/// cancellation for either sign of s: with t = √(s² + 1) + |s|, J = t for s ≥ 0 and
/// J = 1/t for s < 0. Branch-free (a select), so that loops over it vectorise.
#[inline(always)]
pub fn finite_stretch(load: f64, stiffness: f64) -> f64 {
    finite_stretch_and_stiffness(load, stiffness).0
}

/// ([`finite_stretch`], 1/[`finite_stretch_compliance`]) from one root: J and the element's
/// tangent stiffness d(load)/dJ = H_A ψ_s √(s² + 1)/J (dyne/cm²), the Newton-linearised
/// p system's element law of MODEL.md §9. With t = √(s² + 1) + |s|, J is t or 1/t and
/// 1/J the other, so the pair costs two divisions and one square root.
#[inline(always)]
pub(crate) fn finite_stretch_and_stiffness(load: f64, stiffness: f64) -> (f64, f64) {
    let s = load / stiffness;
    let root = (s * s + 1.0).sqrt();
    let t = root + s.abs();
    let inv = 1.0 / t;
    let (j, inv_j) = if s >= 0.0 { (t, inv) } else { (inv, t) };
    (j, stiffness * root * inv_j)
}

/// dJ/d(load) of [`finite_stretch`] at stretch `j`: J/(H_A ψ_s √(s² + 1)) =
/// 2J²/(H_A ψ_s (J² + 1)), cm²/dyne; the element compliance of the Newton-linearised
/// p system of MODEL.md §9.
#[inline(always)]
pub(crate) fn finite_stretch_compliance(j: f64, stiffness: f64) -> f64 {
    2.0 * j * j / (stiffness * (j * j + 1.0))
}

/// The stretch J > 0 of a visco-elastic element (MODEL.md §9 with the Kelvin–Voigt term of
/// `mechanics.viscosity`, backward Euler in time): the root of
/// (a/2)(J − 1/J) + (b/2)(J² − 1) = `load`, a = `stiffness` = H_A ψ_s and
/// b = `viscous` = η/Δt (dyne/cm²), where `load` = T_b + p̄_e + G_e + b Eⁿ already holds the old strain's share.
/// The left side grows strictly with J from −∞ to +∞, so the root is unique; it lies
/// between 1 and the elastic stretch [`finite_stretch`]`(load, a)`, where Newton's method
/// is safeguarded by bisection. With `viscous` = 0 it is [`finite_stretch`] exactly.
pub fn viscous_stretch(load: f64, stiffness: f64, viscous: f64) -> f64 {
    let elastic = finite_stretch(load, stiffness);
    if viscous == 0.0 || load == 0.0 {
        return elastic;
    }
    let residual = |j: f64| 0.5 * stiffness * (j - 1.0 / j) + 0.5 * viscous * (j * j - 1.0) - load;
    let (mut lo, mut hi) = if elastic > 1.0 {
        (1.0, elastic)
    } else {
        (elastic, 1.0)
    };
    let mut j = 0.5 * (lo + hi);
    for _ in 0..100 {
        let f = residual(j);
        if f == 0.0 {
            return j;
        }
        if f > 0.0 {
            hi = j;
        } else {
            lo = j;
        }
        let newton = j - f * viscous_stretch_compliance(j, stiffness, viscous);
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - j).abs() <= 4.0 * f64::EPSILON * j {
            return next;
        }
        j = next;
    }
    j
}

/// dJ/d(load) of [`viscous_stretch`] at stretch `j`: 1/((a/2)(1 + 1/J²) + b J), cm²/dyne.
/// With `viscous` = 0 it is [`finite_stretch_compliance`].
#[inline]
pub(crate) fn viscous_stretch_compliance(j: f64, stiffness: f64, viscous: f64) -> f64 {
    if viscous == 0.0 {
        return finite_stretch_compliance(j, stiffness);
    }
    1.0 / (0.5 * stiffness * (1.0 + 1.0 / (j * j)) + viscous * j)
}

/// E = (J² − 1)/2, the Green–Lagrange strain of a stretch J (MODEL.md §9); ∂u/∂x to first order.
#[inline]
pub fn green_strain(j: f64) -> f64 {
    0.5 * (j - 1.0) * (j + 1.0)
}

/// H_r = 1 if r > r̄ (anisotropic) else 0; ξ = 1 − H_r (paper Sect. 3).
pub fn anisotropy_switch(r: f64, r_bar: f64) -> bool {
    r > r_bar
}

/// H_c = 1 if c > c_thr else 0 (MODEL.md §2, **\[choice\]**: quiescence losses act only below c_thr).
pub fn oxygen_switch(c: f64, c_thr: f64) -> bool {
    c > c_thr
}

/// (R_n φ_n + R_v φ_v + R_q φ_q) / (c + K_1/2): Michaelis–Menten O₂ uptake per unit c, 1/s
/// (MODEL.md §2, the σ of §6 step 2).
pub(crate) fn oxygen_uptake_rate(o: &Oxygen, phi: &Vector4<f64>, c: f64) -> f64 {
    (o.r_n * phi[N] + o.r_v * phi[V] + o.r_q * phi[Q]) / (c + o.k_half)
}

/// P_nn = φ_fl c/(K_sat + c) k_g: proliferation of φ_n, 1/s (MODEL.md §2, row n of P).
#[inline]
pub(crate) fn mitotic_rate(k: &Cells, phi_fl: f64, c: f64) -> f64 {
    phi_fl * c / (k.k_sat + c) * k.k_g
}

/// P_ECM,v = (c E k_GAG / V_cell) max(0, 1 − φ_ECM/φ_ECM,max): matrix secreted per unit
/// φ_v, 1/s (MODEL.md §2, row ECM of P).
#[inline]
pub(crate) fn matrix_synthesis_rate(k: &Cells, phi_ecm: f64, c: f64) -> f64 {
    // The per-step constants grouped so that a loop computes them once, not per node.
    c * (k.e * k.k_gag / k.v_cell) * (1.0 - phi_ecm * (1.0 / k.phi_ecm_max)).max(0.0)
}

/// The production matrix P (1/s) of MODEL.md §2, rows and columns ordered (n, v, q, ECM).
pub fn production_matrix(
    k: &Cells,
    phi: &Vector4<f64>,
    phi_fl: f64,
    c: f64,
    anisotropic: bool,
) -> Matrix4<f64> {
    let h_r = if anisotropic { 1.0 } else { 0.0 };
    let growth = mitotic_rate(k, phi_fl, c);
    let ecm = matrix_synthesis_rate(k, phi[ECM], c);
    let mut p = Matrix4::zeros();
    p[(N, N)] = growth;
    p[(N, Q)] = k.beta * h_r;
    p[(V, Q)] = k.beta * (1.0 - h_r);
    p[(Q, N)] = 1.0 / k.tau_m;
    p[(Q, V)] = k.beta * h_r;
    p[(ECM, V)] = ecm;
    p
}

/// P φ, the production rates (1/s) of MODEL.md §2: the product of [`production_matrix`]
/// with φ, its zero entries skipped (the same sums in the same order, so the same bits).
pub fn production_rates(
    k: &Cells,
    phi: &Vector4<f64>,
    phi_fl: f64,
    c: f64,
    anisotropic: bool,
) -> Vector4<f64> {
    let h_r = if anisotropic { 1.0 } else { 0.0 };
    let growth = mitotic_rate(k, phi_fl, c);
    let ecm = matrix_synthesis_rate(k, phi[ECM], c);
    Vector4::new(
        growth * phi[N] + k.beta * h_r * phi[Q],
        k.beta * (1.0 - h_r) * phi[Q],
        1.0 / k.tau_m * phi[N] + k.beta * h_r * phi[V],
        ecm * phi[V],
    )
}

/// The diagonal consumption matrix C (1/s) of MODEL.md §2, as the vector of its diagonal.
pub fn consumption_diagonal(k: &Cells, anisotropic: bool, oxygenated: bool) -> Vector4<f64> {
    let h_r = if anisotropic { 1.0 } else { 0.0 };
    let hypoxia = k.k_qui * if oxygenated { 0.0 } else { 1.0 };
    Vector4::new(
        1.0 / k.tau_m + hypoxia,
        k.beta * h_r + hypoxia + k.k_apo,
        k.beta * h_r + k.beta * (1.0 - h_r) + hypoxia + k.k_apo,
        k.k_deg,
    )
}

/// Initial volume fractions at x: φ_η = A_η e^{−x/L_d}, L_d = `decay_length_fraction` · L (MODEL.md §3).
pub fn initial_fractions(p: &Params, x: f64) -> Vector4<f64> {
    let i = &p.initial;
    let ld = i.decay_length_fraction * p.domain.length_cm;
    Vector4::new(i.a_n, i.a_v, i.a_q, i.a_ecm) * (-x / ld).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permeability_grows_with_porosity() {
        let k = 1.67e-5;
        assert!(permeability(k, 0.9) > permeability(k, 0.5));
        assert!((permeability(k, 0.5) - k * 0.5).abs() < 1e-20);
    }

    #[test]
    fn oxygen_diffusivity_limits() {
        let o = Oxygen::default();
        // Pure fluid: D_c,fl. Pure solid: K_eq D_c,s.
        assert!((oxygen_diffusivity(&o, 1.0) - o.d_fluid).abs() < 1e-18);
        assert!((oxygen_diffusivity(&o, 0.0) - o.k_eq * o.d_solid).abs() < 1e-18);
    }

    #[test]
    fn transitions_conserve_cells_except_births_deaths_and_matrix() {
        // With no growth, no apoptosis, no hypoxia and no mitosis, the cell transitions
        // only move volume between species: columns of P − C sum to zero over cells.
        let k = Cells {
            k_g: 0.0,
            k_apo: 0.0,
            k_qui: 0.0,
            tau_m: f64::INFINITY,
            e: 0.0,
            ..Cells::default()
        };
        let phi = Vector4::new(0.1, 0.1, 0.1, 0.01);
        for aniso in [false, true] {
            let p = production_matrix(&k, &phi, 0.7, 5e-6, aniso);
            let c = consumption_diagonal(&k, aniso, true);
            let rate = p * phi - c.component_mul(&phi);
            let cells = rate[N] + rate[V] + rate[Q];
            assert!(cells.abs() < 1e-18, "{aniso}: {cells}");
        }
    }

    #[test]
    fn production_rates_are_the_matrix_product_bit_for_bit() {
        let k = Cells::default();
        for (i, aniso) in [(0, false), (1, true), (2, false), (3, true)] {
            let s = 1.0 + i as f64;
            let phi = Vector4::new(0.013 * s, 0.0071 / s, 0.0029 * s, 0.093 / s);
            let (phi_fl, c) = (1.0 - phi.sum(), 1.7e-6 * s);
            assert_eq!(
                production_rates(&k, &phi, phi_fl, c, aniso),
                production_matrix(&k, &phi, phi_fl, c, aniso) * phi,
                "{i}"
            );
        }
    }

    #[test]
    fn switches() {
        assert!(anisotropy_switch(2.0, 1.0));
        assert!(!anisotropy_switch(1.0, 1.0));
        assert!(!oxygen_switch(1e-6, 1.6e-6));
        assert!(isotropy_indicator(0.01, 0.0, 4e-4, 0.005) > 0.0);
    }

    #[test]
    fn viscous_stretch_solves_its_equation_and_its_compliance_is_the_derivative() {
        for &(a, b) in &[(1.0, 0.5), (88.0, 1e3), (88.0, 1e-3), (2.0, 50.0)] {
            for &load in &[-50.0, -0.3, 1e-7, 0.4, 30.0, 3e3] {
                let j = viscous_stretch(load, a, b);
                let lhs = 0.5 * a * (j - 1.0 / j) + 0.5 * b * (j * j - 1.0);
                assert!(
                    j > 0.0 && (lhs - load).abs() < 1e-12 * load.abs().max(a),
                    "{a} {b} {load}: {j}"
                );
                let dl = 1e-6 * load.abs().max(a);
                let fd = (viscous_stretch(load + dl, a, b) - viscous_stretch(load - dl, a, b))
                    / (2.0 * dl);
                let exact = viscous_stretch_compliance(j, a, b);
                assert!(
                    (fd - exact).abs() < 1e-6 * exact,
                    "{a} {b} {load}: {fd} vs {exact}"
                );
            }
        }
        // Without viscosity it is the elastic stretch, to the bit.
        for &load in &[-3.0, 0.0, 0.7, 40.0] {
            assert_eq!(viscous_stretch(load, 2.0, 0.0), finite_stretch(load, 2.0));
            let j = finite_stretch(load, 2.0);
            assert_eq!(
                viscous_stretch_compliance(j, 2.0, 0.0),
                finite_stretch_compliance(j, 2.0)
            );
        }
    }

    #[test]
    fn finite_stretch_carries_its_load_and_its_compliance_is_the_derivative() {
        for stiffness in [1e-3, 0.37, 88.0] {
            for load in [
                -1e6, -30.0, -1.0, -1e-3, -1e-12, 0.0, 1e-12, 1e-3, 1.0, 30.0, 1e6,
            ] {
                let j = finite_stretch(load, stiffness);
                assert!(j > 0.0 && j.is_finite(), "{load} {stiffness}: {j}");
                // The stress (H_A ψ_s/2)(J − 1/J) equals the load to rounding.
                let stress = 0.5 * stiffness * (j - 1.0 / j);
                assert!(
                    (stress - load).abs() <= 1e-12 * load.abs().max(stiffness),
                    "{load} {stiffness}: {stress}"
                );
                // Central difference of J against the closed-form compliance.
                let dl = 1e-6 * load.abs().max(stiffness);
                let fd = (finite_stretch(load + dl, stiffness)
                    - finite_stretch(load - dl, stiffness))
                    / (2.0 * dl);
                let exact = finite_stretch_compliance(j, stiffness);
                assert!(
                    (fd - exact).abs() <= 1e-6 * exact,
                    "{load} {stiffness}: {fd} vs {exact}"
                );
                // The pair from one root: the same J, the inverse of the compliance.
                let (j2, tangent) = finite_stretch_and_stiffness(load, stiffness);
                assert_eq!(j2, j);
                assert!(
                    (tangent * exact - 1.0).abs() <= 1e-14,
                    "{load} {stiffness}: {tangent} vs 1/{exact}"
                );
            }
        }
        // Small loads: J − 1 = s + s²/2 + O(s⁴), s = load/stiffness: to first order the
        // small-strain law H_A φ_s ∂u/∂x = load.
        let j = finite_stretch(1e-6, 2.0);
        assert!(((j - 1.0) - (5e-7 + 1.25e-13)).abs() < 1e-15);
        assert_eq!(green_strain(1.0), 0.0);
        assert!((green_strain(3.0) - 4.0).abs() < 1e-15);
    }
}
