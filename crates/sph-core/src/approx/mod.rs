//! Particle approximations of the derivatives in eq. 11, as one strategy per file:
//! [`sph`] (conventional SPH, eq. 6-8 and 14) and [`fpm`] (Finite Particle Method, eq. 18-22).
//!
//! Both read the per-pair kernel values that [`Pairs::update`] computes once per step, and
//! write only their own particle's slots (gather, never scatter), so every sum is taken in the
//! neighbour list's fixed order.

pub mod fpm;
pub mod sph;

use crate::boundary::{WallStress, WallTreatment};
use crate::domain::Domain;
use crate::kernel::Kernel;
use crate::neighbours::{NeighbourList, NO_MIRROR};
use crate::particles::{Particles, Side};
use crate::physics::stress::{newtonian, Stress, VelocityGradient};

/// Per-entry kernel data of the neighbour list, refreshed every step.
#[derive(Clone, Debug, Default)]
pub struct Pairs {
    /// x_i - x_j (minimum image) and y_i - y_j (m). Filled only when the update was asked for
    /// the full set (FPM and the consistency probe); SPH needs the gradient alone.
    pub dx: Vec<f64>,
    pub dy: Vec<f64>,
    /// W_ij with h_ij = (h_i + h_j) / 2 (full set only).
    pub w: Vec<f64>,
    /// grad_i W_ij = (x_i - x_j) (1/r) dW/dr (full set only).
    pub gx: Vec<f64>,
    pub gy: Vec<f64>,
    /// grad_i W_ij per unordered pair k = (pair_i[k], pair_j[k]), in pair order: what the SPH
    /// pair sweeps read, sequentially.
    pub pgx: Vec<f64>,
    pub pgy: Vec<f64>,
}

impl Pairs {
    /// Evaluate the kernel once per unordered pair. `FULL` (FPM, the consistency probe) also
    /// fills the per-entry arrays, each pair copied to its mirror entry with the antisymmetric
    /// parts negated; otherwise (SPH) only the pair-order gradient is stored.
    pub fn update<K: Kernel, const FULL: bool>(
        &mut self,
        kernel: K,
        nl: &NeighbourList,
        p: &Particles,
        domain: &Domain,
    ) {
        let m = nl.n_entries();
        self.pgx.resize(nl.pair_i.len(), 0.0);
        self.pgy.resize(nl.pair_i.len(), 0.0);
        if FULL {
            for v in [
                &mut self.dx,
                &mut self.dy,
                &mut self.w,
                &mut self.gx,
                &mut self.gy,
            ] {
                v.resize(m, 0.0);
            }
        }
        let (x, y, h) = (&p.x[..], &p.y[..], &p.h[..]);
        let uniform = p.uniform_inv_h();
        for k in 0..nl.pair_i.len() {
            let (i, j) = (nl.pair_i[k] as usize, nl.pair_j[k] as usize);
            let dx = domain.wrap_dx(x[i] - x[j]);
            let dy = y[i] - y[j];
            let r2 = dx * dx + dy * dy;
            let inv_h = uniform.unwrap_or_else(|| 2.0 / (h[i] + h[j]));
            // Branch-free (the kernels are zero beyond their support): whether a pair in the
            // skin is inside the support is a coin toss the branch predictor would lose.
            let (w, f) = kernel.pair(r2.sqrt(), inv_h);
            let (gx, gy) = (dx * f, dy * f);
            self.pgx[k] = gx;
            self.pgy[k] = gy;
            if FULL {
                let e = nl.pair_fwd[k] as usize;
                self.gx[e] = gx;
                self.gy[e] = gy;
                self.dx[e] = dx;
                self.dy[e] = dy;
                self.w[e] = w;
                let me = nl.pair_rev[k];
                if me != NO_MIRROR {
                    let me = me as usize;
                    self.gx[me] = -gx;
                    self.gy[me] = -gy;
                    self.dx[me] = -dx;
                    self.dy[me] = -dy;
                    self.w[me] = w;
                }
            }
        }
    }
}

/// The per-particle stress of the current step: sigma, sigma / rho^2 and the pressure.
pub(crate) struct StressFields<'a> {
    pub stress: &'a [Stress],
    pub s_rho2: &'a [Stress],
    pub pres: &'a [f64],
}

/// How wall particles appear to a fluid particle in the sums.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WallView {
    pub treatment: WallTreatment,
    pub stress: WallStress,
    pub beta_max: f64,
    pub gap: f64,
    /// Dynamic viscosity (Pa s), for the extrapolated wall stress.
    pub mu: f64,
}

impl WallView {
    /// Morris's beta for fluid particle i and wall particle j, and the normal sign (+1 for the
    /// bottom wall, whose normal into the fluid is +y; -1 for the top).
    #[inline(always)]
    fn beta(&self, p: &Particles, i: usize, j: usize) -> (f64, f64, f64) {
        let (di, sign) = match p.side[j] {
            Some(Side::Bottom) => (p.y[i], 1.0),
            _ => (self.gap - p.y[i], -1.0),
        };
        let dj = p.wall_depth[j];
        let beta = if di > 0.0 {
            (1.0 + dj / di).min(self.beta_max)
        } else {
            self.beta_max
        };
        (beta, di.max(0.0) + dj, sign)
    }

    /// Stress of wall particle j as fluid particle i (stress `si`, pressure `pi`) sees it, for
    /// the models other than [`WallStress::Own`].
    #[inline(always)]
    pub fn ghost_stress(&self, p: &Particles, i: usize, j: usize, si: Stress, pi: f64) -> Stress {
        match self.stress {
            WallStress::Own | WallStress::Mirror => si,
            WallStress::Extrapolated => {
                let (beta, span, sign) = self.beta(p, i, j);
                let k = if span > 0.0 { sign * beta / span } else { 0.0 };
                let g = VelocityGradient {
                    dvx_dx: 0.0,
                    dvx_dy: k * p.vx[i],
                    dvy_dx: 0.0,
                    dvy_dy: k * p.vy[i],
                };
                newtonian(&g, pi, self.mu)
            }
        }
    }

    /// sigma_j of wall particle j as fluid particle i sees it (`stress` and `pres` per particle).
    #[inline(always)]
    pub fn wall_stress(
        &self,
        p: &Particles,
        i: usize,
        j: usize,
        stress: &[Stress],
        pres: &[f64],
    ) -> Stress {
        if self.stress == WallStress::Own {
            stress[j]
        } else {
            self.ghost_stress(p, i, j, stress[i], pres[i])
        }
    }

    /// sigma_j / rho_j^2 of wall particle j as fluid particle i sees it (the SPH form); ghosts
    /// take particle i's density.
    #[inline(always)]
    pub fn wall_s_rho2(
        &self,
        p: &Particles,
        i: usize,
        j: usize,
        stress: &[Stress],
        s_rho2: &[Stress],
        pres: &[f64],
    ) -> Stress {
        if self.stress == WallStress::Own {
            s_rho2[j]
        } else {
            let s = self.ghost_stress(p, i, j, stress[i], pres[i]);
            let r2 = 1.0 / (p.rho[i] * p.rho[i]);
            s.scaled(r2)
        }
    }

    /// Velocity of neighbour j as particle i (velocity (vxi, vyi)) sees it: its own for a fluid
    /// particle, the treatment's for a wall particle.
    #[inline(always)]
    pub fn seen_velocity(
        &self,
        p: &Particles,
        i: usize,
        j: usize,
        vxi: f64,
        vyi: f64,
    ) -> (f64, f64) {
        if j < p.n_fluid {
            (p.vx[j], p.vy[j])
        } else {
            self.velocity(p, i, j, vxi, vyi)
        }
    }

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
                let (beta, _, _) = self.beta(p, i, j);
                ((1.0 - beta) * vxi, (1.0 - beta) * vyi)
            }
        }
    }
}
