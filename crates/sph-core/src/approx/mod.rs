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
    /// x_i - x_j (minimum image) and y_i - y_j (m). Filled only when the update was asked for
    /// the full set (FPM and the consistency probe); SPH needs the gradient alone.
    pub dx: Vec<f64>,
    pub dy: Vec<f64>,
    /// W_ij with h_ij = (h_i + h_j) / 2 (full set only).
    pub w: Vec<f64>,
    /// grad_i W_ij = (x_i - x_j) (1/r) dW/dr.
    pub gx: Vec<f64>,
    pub gy: Vec<f64>,
}

impl Pairs {
    /// Evaluate the kernel for every entry: each unordered pair once, copied to its mirror
    /// entry with the antisymmetric parts negated. `FULL` also stores dx, dy and W.
    pub fn update<K: Kernel, const FULL: bool>(
        &mut self,
        kernel: K,
        nl: &NeighbourList,
        p: &Particles,
        domain: &Domain,
    ) {
        let m = nl.n_entries();
        self.gx.resize(m, 0.0);
        self.gy.resize(m, 0.0);
        if FULL {
            for v in [&mut self.dx, &mut self.dy, &mut self.w] {
                v.resize(m, 0.0);
            }
        }
        let (x, y, h) = (&p.x[..], &p.y[..], &p.h[..]);
        // With one smoothing length for all (the lattice), 1/h_ij is a constant.
        let uniform = h.iter().all(|&v| v == h[0]).then(|| 1.0 / h[0]);
        let kappa2 = kernel.support() * kernel.support();
        for k in 0..nl.pair_i.len() {
            let (i, j) = (nl.pair_i[k] as usize, nl.pair_j[k] as usize);
            let dx = domain.wrap_dx(x[i] - x[j]);
            let dy = y[i] - y[j];
            let r2 = dx * dx + dy * dy;
            let inv_h = uniform.unwrap_or_else(|| 2.0 / (h[i] + h[j]));
            // Entries in the skin, beyond the support, cost no square root.
            let (w, f) = if r2 * inv_h * inv_h < kappa2 {
                kernel.pair(r2.sqrt(), inv_h)
            } else {
                (0.0, 0.0)
            };
            let (gx, gy) = (dx * f, dy * f);
            let e = nl.pair_fwd[k] as usize;
            self.gx[e] = gx;
            self.gy[e] = gy;
            if FULL {
                self.dx[e] = dx;
                self.dy[e] = dy;
                self.w[e] = w;
            }
            let me = nl.pair_rev[k];
            if me != NO_MIRROR {
                let me = me as usize;
                self.gx[me] = -gx;
                self.gy[me] = -gy;
                if FULL {
                    self.dx[me] = -dx;
                    self.dy[me] = -dy;
                    self.w[me] = w;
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
