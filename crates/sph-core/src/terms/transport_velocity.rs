//! The transport-velocity formulation of Adami, Hu & Adams (2013, J. Comput. Phys. 241):
//! particles move with a transport velocity that a constant background pressure p_b pushes
//! towards a uniform distribution, and the momentum equation carries the stress of the
//! difference between the two velocities.
//!
//! - Transport velocity (their eq. 8 and 13): ṽ_i = v_i + dt b_i, with
//!   b_i = -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad_i W_ij, V = m / rho. In the leap-frog update
//!   x^{n+1} = x^n + dt (v^{n+1/2} + dt b_i^n).
//! - Extra stress (their eq. 4 and 12): A = rho v (ṽ - v)^T, added to the momentum equation as
//!   a_i += (1 / m_i) sum_j (V_i^2 + V_j^2) (A_i + A_j) / 2 . grad_i W_ij, with ṽ - v = dt b of
//!   the current state. A wall particle moves neither way: its A is zero.
//!
//! The sums run over the fluid and the wall neighbours: on a uniform lattice continued by the
//! wall rows, sum_j grad_i W_ij vanishes and the transport velocity is the velocity. The walls
//! must therefore fill the kernel's support beyond the plates (Morris's or Adami's rows); with
//! the paper's single repulsive row the sum is one-sided and would push the first row onto the
//! plate, so it is refused. Adami et al. take p_b as the reference pressure p0 = rho0 c^2 (their
//! gamma = 1); the field is p_b in units of rho0 c^2.
//!
//! Adami et al. sum the density; with the continuity equation (the paper's) the density rate
//! stays -rho div v, the material rate, and the density's change along ṽ - v (of order
//! dt b . grad rho) is left out, as the particle shifting of [`super::shifting`] leaves it out.
//! Not in the paper; 0 is off.

use super::{Context, Optional, Plan, PositionVelocity, RateTerm, TermCtx, TermRates};
use crate::error::ConfigError;
use serde::{Deserialize, Serialize};

/// The `transport_velocity` field: the background pressure p_b in units of rho0 c^2 (Adami et
/// al. 2013 use 1); 0 is off.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct TransportVelocity {
    pub pb: f64,
}

impl TransportVelocity {
    /// Is it off (the default, left out of a written configuration)?
    pub fn is_off(&self) -> bool {
        self.pb == 0.0
    }
}

impl Optional for TransportVelocity {
    fn field(&self) -> &'static str {
        "transport_velocity"
    }
    fn flag(&self) -> (&'static str, &'static str, &'static str) {
        (
            "transport-velocity",
            "PB",
            "Background pressure of Adami, Hu & Adams's (2013) transport-velocity formulation, \
             in units of rho0 c^2 (0: off, the paper's; Adami et al.: 1); needs walls that fill \
             the kernel's support (morris or adami)",
        )
    }
    fn validate(&self, cx: &Context) -> Result<(), ConfigError> {
        ConfigError::check(
            self.pb.is_finite() && (0.0..=10.0).contains(&self.pb),
            "transport_velocity",
            self.pb,
            "0..=10 (p_b in units of rho0 c^2; Adami et al. 2013 use 1; 0 is off)",
        )?;
        if self.pb > 0.0 {
            ConfigError::check(
                cx.walls_fill_support,
                "transport_velocity",
                self.pb,
                "0 with walls that do not fill the kernel's support beyond the plates (the \
                 repulsive row): use wall morris or adami",
            )?;
        }
        Ok(())
    }
    fn describe(&self) -> Option<String> {
        (self.pb > 0.0).then(|| format!("transport velocity, p_b {} rho0 c^2", self.pb))
    }
    fn install(&self, cx: &Context, plan: &mut Plan) {
        if self.pb > 0.0 {
            let b = Background {
                pb: self.pb * cx.rho0 * cx.c * cx.c,
            };
            plan.position_velocity = Some(Box::new(b));
            plan.rate_terms.push(Box::new(ExtraStress { b, dt: cx.dt }));
        }
    }
}

/// The background pressure's push: p_b (Pa).
#[derive(Clone, Copy, Debug)]
pub struct Background {
    pub pb: f64,
}

impl Background {
    /// b_i = -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad_i W_ij of every fluid particle (m/s^2),
    /// into `(bx, by)`, over fluid and wall neighbours (Adami et al. 2013, eq. 13). Each row
    /// sums its entries in order: the same bits on any thread count.
    pub fn acceleration(&self, ctx: &TermCtx, bx: &mut [f64], by: &mut [f64]) {
        let (p, nl, pairs, vol) = (ctx.p, ctx.nl, ctx.pairs, ctx.vol);
        for i in 0..p.n_fluid {
            let vi2 = vol[i] * vol[i];
            let (mut sx, mut sy) = (0.0, 0.0);
            for e in nl.row(i) {
                let j = nl.j[e] as usize;
                let k = (vi2 + vol[j] * vol[j]) * pairs.f[e];
                sx += k * pairs.dx[e];
                sy += k * pairs.dy[e];
            }
            let s = -self.pb / p.mass[i];
            bx[i] = s * sx;
            by[i] = s * sy;
        }
    }
}

impl PositionVelocity for Background {
    fn name(&self) -> &'static str {
        "transport velocity (Adami, Hu & Adams 2013, eq. 13)"
    }
    fn correction(&self, ctx: &TermCtx, dt: f64, dvx: &mut [f64], dvy: &mut [f64]) {
        self.acceleration(ctx, dvx, dvy);
        for d in dvx.iter_mut().chain(dvy.iter_mut()) {
            *d *= dt;
        }
    }
}

/// The momentum equation's stress of the transport: A = rho v (ṽ - v)^T (Adami et al. 2013,
/// eq. 12), with ṽ - v = dt b of the current state.
struct ExtraStress {
    b: Background,
    dt: f64,
}

impl RateTerm for ExtraStress {
    fn name(&self) -> &'static str {
        "transport-velocity stress A (Adami, Hu & Adams 2013, eq. 12)"
    }
    fn add(&self, ctx: &TermCtx, out: &mut TermRates) {
        let (p, nl, pairs, vol) = (ctx.p, ctx.nl, ctx.pairs, ctx.vol);
        let nf = p.n_fluid;
        let (mut bx, mut by) = (vec![0.0; nf], vec![0.0; nf]);
        self.b.acceleration(ctx, &mut bx, &mut by);
        // A_i as [xx, xy, yx, yy]: A_ab = rho v_a dt b_b.
        let a: Vec<[f64; 4]> = (0..nf)
            .map(|i| {
                let (mx, my) = (p.rho[i] * p.vx[i], p.rho[i] * p.vy[i]);
                let (dx, dy) = (self.dt * bx[i], self.dt * by[i]);
                [mx * dx, mx * dy, my * dx, my * dy]
            })
            .collect();
        for i in 0..nf {
            let vi2 = vol[i] * vol[i];
            let ai = a[i];
            let (mut sx, mut sy) = (0.0, 0.0);
            for e in nl.row(i) {
                let j = nl.j[e] as usize;
                let aj = if j < nf { a[j] } else { [0.0; 4] };
                let k = 0.5 * (vi2 + vol[j] * vol[j]) * pairs.f[e];
                let (gx, gy) = (k * pairs.dx[e], k * pairs.dy[e]);
                sx += (ai[0] + aj[0]) * gx + (ai[1] + aj[1]) * gy;
                sy += (ai[2] + aj[2]) * gx + (ai[3] + aj[3]) * gy;
            }
            out.ax[i] += sx / p.mass[i];
            out.ay[i] += sy / p.mass[i];
        }
    }
}
