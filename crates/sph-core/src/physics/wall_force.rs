//! Repulsive boundary force of the virtual wall particles (Monaghan 1994; Liu & Liu 2003,
//! eq. 4.93), PAPER.md note 3:
//! a_i += D ((r0/r)^n1 - (r0/r)^n2) (x_i - x_j) / r^2 for r < r0, and 0 otherwise.

use crate::domain::Domain;
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use serde::{Deserialize, Serialize};

/// Parameters of the Lennard-Jones-like wall force.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Repulsion {
    /// Strength D (m^2/s^2); the book's code uses 1e-2.
    pub d: f64,
    /// Repulsive exponent n1 (12 in the book).
    pub n1: i32,
    /// Attractive exponent n2 (4 in the book).
    pub n2: i32,
    /// Cut-off r0 (m). `None`: the initial distance between the first fluid row and the wall.
    pub r0: Option<f64>,
}

impl Default for Repulsion {
    fn default() -> Self {
        Repulsion {
            d: 1e-2,
            n1: 12,
            n2: 4,
            r0: None,
        }
    }
}

/// Acceleration factor f such that a_i += f (x_i - x_j), for a pair at distance r.
#[inline(always)]
pub fn factor(r: f64, r0: f64, d: f64, n1: i32, n2: i32) -> f64 {
    if r < r0 && r > 0.0 {
        let q = r0 / r;
        d * (q.powi(n1) - q.powi(n2)) / (r * r)
    } else {
        0.0
    }
}

/// The repulsive acceleration on fluid row `i` from its wall neighbours, for cut-off `r0`.
#[inline(always)]
pub(crate) fn row_acceleration(
    i: usize,
    p: &Particles,
    domain: &Domain,
    nl: &NeighbourList,
    rep: &Repulsion,
    r0: f64,
) -> (f64, f64) {
    let (_, walls) = nl.row_split(i);
    let (mut ax, mut ay) = (0.0, 0.0);
    for e in walls {
        let j = nl.j[e] as usize;
        let (dx, dy) = (domain.wrap_dx(p.x[i] - p.x[j]), p.y[i] - p.y[j]);
        let f = factor((dx * dx + dy * dy).sqrt(), r0, rep.d, rep.n1, rep.n2);
        ax += f * dx;
        ay += f * dy;
    }
    (ax, ay)
}
