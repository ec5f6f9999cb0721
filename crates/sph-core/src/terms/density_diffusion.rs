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

use super::{Context, Optional, Plan, RateTerm, TermCtx, TermRates};
use crate::error::ConfigError;
use serde::{Deserialize, Serialize};

/// The `density_diffusion` field: delta (Molteni & Colagrossi use 0.1; a plain number in the
/// configuration); 0 is off. With the continuity equation only.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct DensityDiffusion {
    pub delta: f64,
}

impl Optional for DensityDiffusion {
    fn field(&self) -> &'static str {
        "density_diffusion"
    }
    fn flag(&self) -> (&'static str, &'static str, &'static str) {
        (
            "density-diffusion",
            "DELTA",
            "delta of delta-SPH density diffusion (0: off, the paper's; Molteni & Colagrossi: \
             0.1)",
        )
    }
    fn validate(&self, cx: &Context) -> Result<(), ConfigError> {
        let d = self.delta;
        ConfigError::check(
            d.is_finite() && (0.0..=1.0).contains(&d),
            "density_diffusion",
            d,
            "0..=1 (delta of delta-SPH; 0 is off)",
        )?;
        ConfigError::check(
            d == 0.0 || cx.continuity,
            "density_diffusion",
            d,
            "0 with density summation (it diffuses the continuity equation's density)",
        )
    }
    fn describe(&self) -> Option<String> {
        (self.delta > 0.0).then(|| format!("delta-SPH {}", self.delta))
    }
    fn install(&self, cx: &Context, plan: &mut Plan) {
        if self.delta > 0.0 {
            plan.rate_terms.push(Box::new(DensityDiffusionTerm {
                delta: self.delta,
                c: cx.c,
            }));
        }
    }
}

/// delta-SPH with coefficient delta (Molteni & Colagrossi use 0.1) and sound speed c (m/s).
pub struct DensityDiffusionTerm {
    pub delta: f64,
    pub c: f64,
}

impl RateTerm for DensityDiffusionTerm {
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
