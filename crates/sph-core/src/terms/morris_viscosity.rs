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

use super::{Context, Optional, Plan, RateTerm, TermCtx, TermRates};
use crate::error::ConfigError;

crate::choice! {
    /// The `viscosity` field: how the viscous term is formed.
    #[derive(Default)]
    pub enum Viscosity {
        /// The paper's eq. 14: the viscous stress mu eps from the velocity gradients, then its
        /// divergence (two first-derivative sums).
        #[default]
        Stress = "stress",
        /// Morris, Fox & Zhu (1997) eq. 8: one Laplacian sum over pairs, as a rate term; the
        /// stress then carries the pressure only. Not the paper's method.
        Morris = "morris",
    }
}

impl Optional for Viscosity {
    fn field(&self) -> &'static str {
        "viscosity"
    }
    fn flag(&self) -> (&'static str, &'static str, &'static str) {
        (
            "viscosity",
            "FORM",
            "The viscous term: eq. 14's stress (the paper's) or Morris et al.'s (1997) Laplacian",
        )
    }
    fn choices(&self) -> Vec<&'static str> {
        Viscosity::ALL.iter().map(|v| v.name()).collect()
    }
    fn validate(&self, _: &Context) -> Result<(), ConfigError> {
        Ok(())
    }
    fn describe(&self) -> Option<String> {
        (*self != Viscosity::Stress).then(|| format!("{} viscosity", self.name()))
    }
    fn install(&self, cx: &Context, plan: &mut Plan) {
        if *self == Viscosity::Morris {
            // The stress then carries the pressure only, and so does what a wall shows (its
            // drag comes through its velocity in the viscous sum).
            plan.viscous_stress = false;
            plan.rate_terms
                .push(Box::new(MorrisViscosity { mu: cx.mu }));
        }
    }
}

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
