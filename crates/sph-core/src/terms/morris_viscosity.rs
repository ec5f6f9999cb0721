//! Morris, Fox & Zhu (1997) eq. 8, the viscous term as an SPH Laplacian:
//!
//! a_i += sum_j m_j (mu_i + mu_j) / (rho_i rho_j) (r_ij . grad_i W_ij) / (r_ij^2 + 0.01 h_ij^2)
//! (v_i - v_j).
//!
//! Symmetric in i and j (momentum-conserving) and dissipative on any distribution. Not the
//! paper's method: a probe of whether the drift lives in eq. 14's viscous operator, which forms
//! the viscous force as an SPH divergence of SPH velocity gradients. Walls contribute with the
//! velocity they show the fluid particle; the stress then carries the pressure only, or the wall
//! drag counts twice.

use super::{RateTerm, TermCtx, TermRates};

/// The Laplacian viscous term with dynamic viscosity `mu` (Pa s).
pub struct MorrisViscosity {
    pub mu: f64,
}

impl RateTerm for MorrisViscosity {
    fn name(&self) -> &'static str {
        "Laplacian viscosity (Morris, Fox & Zhu 1997, eq. 8)"
    }

    fn add(&self, ctx: &TermCtx, out: &mut TermRates) {
        let (p, nl, pairs) = (ctx.p, ctx.nl, ctx.pairs);
        let two_mu = 2.0 * self.mu;
        for i in 0..p.n_fluid {
            let (vxi, vyi, rhoi, hi) = (p.vx[i], p.vy[i], p.rho[i], p.h[i]);
            let (mut ax, mut ay) = (0.0, 0.0);
            for e in nl.row(i) {
                let j = nl.j[e] as usize;
                let (dx, dy, f) = (pairs.dx[e], pairs.dy[e], pairs.f[e]);
                let hij = 0.5 * (hi + p.h[j]);
                let r2 = dx * dx + dy * dy;
                let (vxj, vyj) = if j < p.n_fluid {
                    (p.vx[j], p.vy[j])
                } else {
                    ctx.wall.velocity(p, i, j, (vxi, vyi))
                };
                // r . grad_i W = r^2 f.
                let k = two_mu / (rhoi * p.rho[j]) * r2 * f / (r2 + 0.01 * hij * hij);
                ax += p.mass[j] * k * (vxi - vxj);
                ay += p.mass[j] * k * (vyi - vyj);
            }
            out.ax[i] += ax;
            out.ay[i] += ay;
        }
    }
}
