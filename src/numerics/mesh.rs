//! Uniform mesh x_i = i h, i = 0..=N, of Ω = (0, L) (MODEL.md §6).

/// A uniform 1D mesh with `elements` elements [x_i, x_{i+1}].
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// L, cm.
    pub length: f64,
    /// N, number of elements.
    pub elements: usize,
    /// h = L/N, cm.
    pub h: f64,
}

impl Mesh {
    /// The uniform mesh of (0, `length`) with `elements` elements.
    pub fn uniform(length: f64, elements: usize) -> Self {
        Self {
            length,
            elements,
            h: length / elements as f64,
        }
    }

    /// Number of nodes, N + 1.
    pub fn nodes(&self) -> usize {
        self.elements + 1
    }

    /// x_i = i h, cm.
    pub fn x(&self, i: usize) -> f64 {
        if i == self.elements {
            self.length
        } else {
            i as f64 * self.h
        }
    }

    /// |M_i|, the length of the control volume of node i: h inside, h/2 at the ends.
    pub fn control_volume(&self, i: usize) -> f64 {
        if i == 0 || i == self.elements {
            0.5 * self.h
        } else {
            self.h
        }
    }

    /// The node nearest x = L/2 (the probe of MODEL.md §6); the lower one on a tie.
    pub fn probe_node(&self) -> usize {
        self.elements / 2
    }
}
