//! The unknowns at one time level (MODEL.md §1): u, p, c, the four fractions, the isotropy
//! indicator r and the two switches, and the initial state of MODEL.md §3.

use crate::model::laws;
use crate::model::params::Params;
use crate::numerics::Mesh;
use nalgebra::Vector4;

/// The unknowns at one time level, with the derived indicator and switches.
#[derive(Debug, PartialEq, Default)]
pub struct State {
    /// Displacement u, cm.
    pub u: Vec<f64>,
    /// Pressure p, dyne/cm².
    pub p: Vec<f64>,
    /// O₂ concentration c, g/cm³.
    pub c: Vec<f64>,
    /// Volume fractions (φ_n, φ_v, φ_q, φ_ECM), one vector per species.
    pub phi: [Vec<f64>; 4],
    /// Nodal isotropy indicator r.
    pub r: Vec<f64>,
    /// H_r per node (true: anisotropic).
    pub anisotropic: Vec<bool>,
    /// H_c per node (true: c > c_thr).
    pub oxygenated: Vec<bool>,
}

impl Clone for State {
    fn clone(&self) -> Self {
        let mut copy = Self::default();
        copy.clone_from(self);
        copy
    }

    /// Field by field, reusing the storage (a derived `clone_from` would allocate). The
    /// exhaustive destructuring makes a new field a compile error here.
    fn clone_from(&mut self, source: &Self) {
        let Self {
            u,
            p,
            c,
            phi,
            r,
            anisotropic,
            oxygenated,
        } = source;
        self.u.clone_from(u);
        self.p.clone_from(p);
        self.c.clone_from(c);
        for (mine, theirs) in self.phi.iter_mut().zip(phi) {
            mine.clone_from(theirs);
        }
        self.r.clone_from(r);
        self.anisotropic.clone_from(anisotropic);
        self.oxygenated.clone_from(oxygenated);
    }
}

impl State {
    /// The initial state of MODEL.md §3, with r and the switches of the initial fields.
    pub fn initial(params: &Params, mesh: &Mesh) -> Self {
        let n = mesh.nodes();
        let mut phi: [Vec<f64>; 4] = Default::default();
        for (i, x) in (0..n).map(|i| (i, mesh.x(i))) {
            let f = laws::initial_fractions(params, x);
            for (k, species) in phi.iter_mut().enumerate() {
                if i == 0 {
                    species.resize(n, 0.0);
                }
                species[i] = f[k];
            }
        }
        let mut c = vec![params.initial.c0; n];
        c[n - 1] = params.culture.c_ext;
        let oxygenated = c
            .iter()
            .map(|&ci| laws::oxygen_switch(ci, params.oxygen.c_thr))
            .collect();
        Self {
            u: vec![0.0; n],
            p: vec![0.0; n],
            c,
            phi,
            r: vec![0.0; n],
            anisotropic: vec![false; n],
            oxygenated,
        }
    }

    /// φ = (φ_n, φ_v, φ_q, φ_ECM) at node i.
    #[inline]
    pub(crate) fn phi_at(&self, i: usize) -> Vector4<f64> {
        Vector4::new(
            self.phi[0][i],
            self.phi[1][i],
            self.phi[2][i],
            self.phi[3][i],
        )
    }

    /// φ_fl = 1 − φ_s at node i.
    #[inline]
    pub(crate) fn fluid_fraction(&self, i: usize) -> f64 {
        1.0 - laws::solid_fraction(&self.phi_at(i))
    }
}
