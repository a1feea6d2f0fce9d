//! The solution fields by name: what a heatmap, a lesson's scene and `snapshot --field`
//! show, with their short names and nodal values.

use super::Snapshot;

/// The fields a heatmap can show; the explorer's `h` cycles through them (`--field`, by the names of
/// the CSV columns).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Field {
    /// The anisotropic share 1 − ξ of the isotropy switch ξ (1 isotropic, 0 anisotropic):
    /// the anisotropic time share of each kept interval, 0 isotropic throughout, 1
    /// anisotropic throughout (`--field xi`, also `aniso`).
    #[cfg_attr(feature = "cli", value(alias = "ξ", alias = "aniso"))]
    Xi,
    /// The isotropy indicator r, shown as r/r̄ (r over its threshold): ξ turns anisotropic
    /// where r/r̄ > 1.
    R,
    /// The growth strain of the cells that do not divide and of the matrix,
    /// g·(φ_v + φ_q + φ_ECM), shown over r̄ like r: in static culture r/r̄ is
    /// H_B/H_A ≈ 2.17 times it ([`crate::model::laws::non_dividing_growth_strain`]).
    /// Remembered as φ_v + φ_q + φ_ECM; the growth laws give every species the same strain
    /// g (g* or 0), which the display scale applies.
    Growth,
    /// Pressure p, dyne/cm².
    P,
    /// O₂ concentration c, g/cm³.
    C,
    /// Proliferating cells φ_n.
    #[cfg_attr(feature = "cli", value(name = "phi_n"))]
    PhiN,
    /// Synthesising cells φ_v.
    #[cfg_attr(feature = "cli", value(name = "phi_v"))]
    PhiV,
    /// Quiescent cells φ_q.
    #[cfg_attr(feature = "cli", value(name = "phi_q"))]
    PhiQ,
    /// Extracellular matrix φ_ECM.
    #[cfg_attr(feature = "cli", value(name = "phi_ecm"))]
    PhiEcm,
}

/// How each field is shown ([`crate::model::units`]): fractions and ξ's share in %, c in
/// % sat, p in Pa, r and the growth strain over r̄.
impl From<Field> for crate::model::units::FieldUnit {
    fn from(field: Field) -> Self {
        use crate::model::units::FieldUnit;
        match field {
            Field::Xi | Field::PhiN | Field::PhiV | Field::PhiQ | Field::PhiEcm => {
                FieldUnit::Percent
            }
            Field::C => FieldUnit::Oxygen,
            Field::R => FieldUnit::OverIsotropyThreshold,
            Field::Growth => FieldUnit::GrowthOverIsotropyThreshold,
            Field::P => FieldUnit::Pressure,
        }
    }
}

impl Field {
    /// Every field, in the order `h` cycles through them.
    pub const ALL: [Field; 9] = [
        Field::Xi,
        Field::R,
        Field::P,
        Field::C,
        Field::PhiN,
        Field::PhiV,
        Field::PhiQ,
        Field::PhiEcm,
        Field::Growth,
    ];

    /// Position in [`Field::ALL`].
    pub fn index(self) -> usize {
        Field::ALL.iter().position(|f| *f == self).unwrap_or(0)
    }

    /// The next field (`forward`) or the previous one.
    pub fn cycle(self, forward: bool) -> Field {
        let n = Field::ALL.len();
        let i = self.index();
        Field::ALL[if forward {
            (i + 1) % n
        } else {
            (i + n - 1) % n
        }]
    }

    /// Short name (the share of ξ is named for what it is, 1 − ξ).
    pub fn label(self) -> &'static str {
        match self {
            Field::Xi => "1 − ξ",
            Field::R => "r/r̄",
            Field::Growth => "g*(φ_v+φ_q+φ_ECM)/r̄",
            Field::P => "p",
            Field::C => "c",
            Field::PhiN => "φ_n",
            Field::PhiV => "φ_v",
            Field::PhiQ => "φ_q",
            Field::PhiEcm => "φ_ECM",
        }
    }

    /// The name on screen, for what the heatmap draws: "anisotropic share (1 − ξ)" for
    /// ξ's share, [`Field::label`] for the others; with `ascii` the ASCII form
    /// ("aniso share", "r/rbar"; the Greek of the others is one Latin letter, drawn so by
    /// `--ascii`).
    pub fn name(self, ascii: bool) -> &'static str {
        match (self, ascii) {
            (Field::Xi, false) => "anisotropic share (1 − ξ)",
            (Field::Xi, true) => "aniso share",
            (Field::R, true) => "r/rbar",
            (f, _) => f.label(),
        }
    }

    /// The nodal values of `s`; for ξ the instantaneous 1 − ξ (the share of an empty
    /// interval: the explorer's history replaces it by the share since the last kept time).
    pub fn values(self, s: &Snapshot) -> Vec<f32> {
        let f = |v: &Vec<f64>| v.iter().map(|&x| x as f32).collect();
        match self {
            Field::Xi => s.xi.iter().map(|&x| 1.0 - f32::from(x)).collect(),
            Field::R => f(&s.r),
            Field::Growth => (0..s.phi[1].len())
                .map(|i| (s.phi[1][i] + s.phi[2][i] + s.phi[3][i]) as f32)
                .collect(),
            Field::P => f(&s.p),
            Field::C => f(&s.c),
            Field::PhiN => f(&s.phi[0]),
            Field::PhiV => f(&s.phi[1]),
            Field::PhiQ => f(&s.phi[2]),
            Field::PhiEcm => f(&s.phi[3]),
        }
    }
}
