//! Particle approximations of the derivatives in eq. 11, as one strategy per file:
//! [`sph`] (conventional SPH, eq. 6-8 and 14) and [`fpm`] (Finite Particle Method, eq. 18-22).
//!
//! Both read the per-pair kernel values that [`Pairs::update`] computes once per step, and
//! write only their own particle's slots (gather, never scatter), so every sum is taken in the
//! neighbour list's fixed order.

pub mod fpm;
pub mod sph;

use crate::boundary::WallTreatment;
use crate::domain::Domain;
use crate::kernel::Kernel;
use crate::neighbours::{NeighbourList, NO_MIRROR};
use crate::particles::{Particles, Side};

/// Per-entry kernel data of the neighbour list, refreshed every step.
#[derive(Clone, Debug, Default)]
pub struct Pairs {
    /// x_i - x_j (minimum image) and y_i - y_j (m).
    pub dx: Vec<f64>,
    pub dy: Vec<f64>,
    /// W_ij with h_ij = (h_i + h_j) / 2.
    pub w: Vec<f64>,
    /// grad_i W_ij = (x_i - x_j) (1/r) dW/dr.
    pub gx: Vec<f64>,
    pub gy: Vec<f64>,
}

impl Pairs {
    /// Evaluate the kernel for every entry; each unordered pair is evaluated once and copied to
    /// its mirror entry with the antisymmetric parts negated.
    pub fn update<K: Kernel>(
        &mut self,
        kernel: K,
        nl: &NeighbourList,
        p: &Particles,
        domain: &Domain,
    ) {
        let m = nl.n_entries();
        for v in [
            &mut self.dx,
            &mut self.dy,
            &mut self.w,
            &mut self.gx,
            &mut self.gy,
        ] {
            v.resize(m, 0.0);
        }
        let (x, y, h) = (&p.x[..], &p.y[..], &p.h[..]);
        // With one smoothing length for all (the lattice), 1/h_ij is a constant.
        let uniform = h.iter().all(|&v| v == h[0]).then(|| 1.0 / h[0]);
        for i in 0..nl.n_rows() {
            let (xi, yi, hi) = (x[i], y[i], h[i]);
            for e in nl.row(i) {
                let j = nl.j[e] as usize;
                let mirror = nl.mirror[e];
                if j < i && mirror != NO_MIRROR {
                    continue; // filled from row j
                }
                let dx = domain.wrap_dx(xi - x[j]);
                let dy = yi - y[j];
                let r = (dx * dx + dy * dy).sqrt();
                let inv_h = uniform.unwrap_or_else(|| 2.0 / (hi + h[j]));
                let (w, f) = kernel.pair(r, inv_h);
                let (gx, gy) = (dx * f, dy * f);
                self.dx[e] = dx;
                self.dy[e] = dy;
                self.w[e] = w;
                self.gx[e] = gx;
                self.gy[e] = gy;
                if mirror != NO_MIRROR {
                    let me = mirror as usize;
                    self.dx[me] = -dx;
                    self.dy[me] = -dy;
                    self.w[me] = w;
                    self.gx[me] = -gx;
                    self.gy[me] = -gy;
                }
            }
        }
    }
}

/// How wall particles appear to a fluid particle in the sums.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WallView {
    pub treatment: WallTreatment,
    pub beta_max: f64,
    pub gap: f64,
}

impl WallView {
    /// Velocity of wall particle j as seen from particle i with velocity (vxi, vyi) at height yi.
    /// Repulsive walls are at rest; Morris walls carry v_j = (1 - beta) v_i (Morris eq. 27-28).
    #[inline(always)]
    pub fn velocity(&self, p: &Particles, i: usize, j: usize, vxi: f64, vyi: f64) -> (f64, f64) {
        match self.treatment {
            WallTreatment::Repulsive => (0.0, 0.0),
            WallTreatment::Morris => {
                if i >= p.n_fluid {
                    return (0.0, 0.0);
                }
                let di = match p.side[j] {
                    Some(Side::Bottom) => p.y[i],
                    _ => self.gap - p.y[i],
                };
                let beta = if di > 0.0 {
                    (1.0 + p.wall_depth[j] / di).min(self.beta_max)
                } else {
                    self.beta_max
                };
                ((1.0 - beta) * vxi, (1.0 - beta) * vyi)
            }
        }
    }
}
