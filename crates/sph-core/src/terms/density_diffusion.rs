//! Density diffusion of delta-SPH (Molteni & Colagrossi 2009, eq. 7), added to the density
//! rates of the fluid particles:
//!
//! drho_i/dt += delta h_ij c sum_j psi_ij . grad_i W_ij V_j,
//! psi_ij = 2 (rho_j - rho_i) (x_j - x_i) / |x_j - x_i|^2,
//!
//! so psi_ij . grad_i W_ij = -2 (rho_j - rho_i) f_ij with grad_i W_ij = (x_i - x_j) f_ij. A
//! diffusion of rho at the particle scale (rate ~ delta c / h); walls take part with their
//! density. Antisymmetric in i and j for equal volumes, so it conserves sum_i V_i rho_i. Not in
//! the paper.

use super::{RateTerm, TermCtx, TermRates};

/// delta-SPH with coefficient delta (Molteni & Colagrossi use 0.1) and sound speed c (m/s).
pub struct DensityDiffusion {
    pub delta: f64,
    pub c: f64,
}

impl RateTerm for DensityDiffusion {
    fn name(&self) -> &'static str {
        "delta-SPH density diffusion (Molteni & Colagrossi 2009, eq. 7)"
    }

    fn add(&self, ctx: &TermCtx, out: &mut TermRates) {
        let (p, nl, pairs) = (ctx.p, ctx.nl, ctx.pairs);
        let k = 2.0 * self.delta * self.c;
        for i in 0..p.n_fluid {
            let (rhoi, hi) = (p.rho[i], p.h[i]);
            let mut sum = 0.0;
            for e in nl.row(i) {
                let j = nl.j[e] as usize;
                let hij = 0.5 * (hi + p.h[j]);
                sum += k * hij * (p.rho[j] - rhoi) * (-pairs.f[e]) * ctx.vol[j];
            }
            out.drho[i] += sum;
        }
    }
}
