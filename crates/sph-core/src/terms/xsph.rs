//! XSPH velocity averaging in the position update (Monaghan 1989, J. Comput. Phys. 82, eq. 2.4):
//!
//! dx_i/dt = v_i + eps sum_j (m_j / rho_ij) (v_j - v_i) W_ij,  rho_ij = (rho_i + rho_j) / 2,
//!
//! summed over the fluid neighbours. A particle moves with a velocity nudged towards its
//! neighbours' mean, which smooths the particle motion without changing the momentum equation;
//! the pair sum is antisymmetric, so sum_i m_i dx_i/dt keeps the fluid's momentum. Liu & Liu's
//! textbook code (2003) uses eps = 0.3. Not in the paper; eps = 0 is off.

use super::{Context, Optional, Plan, PositionVelocity, TermCtx};
use crate::error::ConfigError;
use crate::neighbours::NeighbourList;
use crate::pairs::Pairs;
use crate::particles::Particles;
use serde::{Deserialize, Serialize};

/// The `xsph` field: eps of the averaging (a plain number in the configuration); 0 is off.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Xsph {
    pub eps: f64,
}

impl Optional for Xsph {
    fn field(&self) -> &'static str {
        "xsph"
    }
    fn flag(&self) -> (&'static str, &'static str, &'static str) {
        (
            "xsph",
            "EPS",
            "eps of XSPH velocity averaging in the position update (Monaghan 1989; 0: off, the \
             paper's; Liu & Liu's code: 0.3)",
        )
    }
    fn validate(&self, _: &Context) -> Result<(), ConfigError> {
        ConfigError::check(
            self.eps.is_finite() && (0.0..=1.0).contains(&self.eps),
            "xsph",
            self.eps,
            "0..=1 (eps of Monaghan's XSPH; 0 is off)",
        )
    }
    fn describe(&self) -> Option<String> {
        (self.eps > 0.0).then(|| format!("XSPH {}", self.eps))
    }
    fn install(&self, _: &Context, plan: &mut Plan) {
        if self.eps > 0.0 {
            plan.position_velocity = Some(Box::new(*self));
        }
    }
}

impl PositionVelocity for Xsph {
    fn name(&self) -> &'static str {
        "XSPH velocity averaging (Monaghan 1989, eq. 2.4)"
    }
    fn correction(&self, ctx: &TermCtx, _dt: f64, dvx: &mut [f64], dvy: &mut [f64]) {
        correction(ctx.p, ctx.nl, ctx.pairs, self.eps, dvx, dvy);
    }
    fn reads_kernel_values(&self) -> bool {
        true // the average is weighted by W_ij
    }
}

/// The correction eps sum_j (m_j / rho_ij) (v_j - v_i) W_ij of every fluid particle, into
/// `(dvx, dvy)`, from the velocities and densities in `p` and the step's pair data. Each row
/// sums its entries in order (a gather): the same bits on any thread count.
pub fn correction(
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    eps: f64,
    dvx: &mut [f64],
    dvy: &mut [f64],
) {
    let nf = p.n_fluid;
    for i in 0..nf {
        let (vxi, vyi, rhoi) = (p.vx[i], p.vy[i], p.rho[i]);
        let (mut sx, mut sy) = (0.0, 0.0);
        for e in nl.row_split(i).0 {
            let j = nl.j[e] as usize;
            let k = p.mass[j] / (0.5 * (rhoi + p.rho[j])) * pairs.w[e];
            sx += k * (p.vx[j] - vxi);
            sy += k * (p.vy[j] - vyi);
        }
        dvx[i] = eps * sx;
        dvy[i] = eps * sy;
    }
}
