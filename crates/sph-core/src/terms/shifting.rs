//! Particle shifting after Xu, Stansby & Laurence (2009), eq. 21-22, a step after the time
//! update: each fluid particle moves by C alpha R_i, R_i = sum_j (rbar_i / r_ij)^2 e_ij over its
//! neighbours within the support (walls included), rbar_i their mean distance, alpha = v_max dt;
//! its velocity (both leap-frog levels) is carried to the new position to first order with its
//! velocity gradient. Not in the paper. The health check runs again after it.

use super::{Context, Optional, Plan, PostCtx, PostStep};
use crate::domain::Domain;
use crate::error::ConfigError;
use crate::integrate::leapfrog::HalfStep;
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::physics::stress::VelocityGradient;
use serde::{Deserialize, Serialize};

/// The `shifting` field: C of Xu et al. (2009), who use 0.01-0.1 (a plain number in the
/// configuration); 0 is off.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Shifting {
    pub c: f64,
}

impl Optional for Shifting {
    fn field(&self) -> &'static str {
        "shifting"
    }
    fn flag(&self) -> (&'static str, &'static str, &'static str) {
        (
            "shifting",
            "C",
            "C of Xu et al. (2009) particle shifting (0: off, the paper's)",
        )
    }
    fn validate(&self, _: &Context) -> Result<(), ConfigError> {
        ConfigError::check(
            self.c.is_finite() && (0.0..=10.0).contains(&self.c),
            "shifting",
            self.c,
            "0..=10 (C of Xu et al. 2009; 0 is off)",
        )
    }
    fn describe(&self) -> Option<String> {
        (self.c > 0.0).then(|| format!("shifting {}", self.c))
    }
    fn install(&self, _: &Context, plan: &mut Plan) {
        if self.c > 0.0 {
            plan.post_steps.push(Box::new(*self));
        }
    }
}

impl PostStep for Shifting {
    fn name(&self) -> &'static str {
        "particle shifting (Xu, Stansby & Laurence 2009, eq. 21-22)"
    }
    fn apply(&self, cx: PostCtx) {
        shift(
            cx.p, cx.half, cx.nl, cx.domain, cx.grad, self.c, cx.kappa, cx.dt,
        );
    }
}

/// Shift the fluid particles with coefficient `c`, kernel support `kappa` (in h) and step `dt`,
/// using the velocity gradients `grad` of the step just taken.
#[allow(clippy::too_many_arguments)]
fn shift(
    p: &mut Particles,
    half: &mut HalfStep,
    nl: &NeighbourList,
    domain: &Domain,
    grad: &[VelocityGradient],
    c: f64,
    kappa: f64,
    dt: f64,
) {
    let nf = p.n_fluid;
    let vmax = (0..nf).map(|i| p.vx[i].hypot(p.vy[i])).fold(0.0, f64::max);
    let alpha = c * vmax * dt;
    let pp: &Particles = p;
    // One pass over each row collects its neighbours within the support (separation and
    // distance), the second weighs them: each distance is computed once.
    let mut near: Vec<(f64, f64, f64)> = Vec::with_capacity(64);
    let mut moves: Vec<(f64, f64)> = Vec::with_capacity(nf);
    for i in 0..nf {
        near.clear();
        let (xi, yi, hi) = (pp.x[i], pp.y[i], pp.h[i]);
        for e in nl.row(i) {
            let j = nl.j[e] as usize;
            let dx = domain.wrap_dx(xi - pp.x[j]);
            let dy = domain.wrap_dy(yi - pp.y[j]);
            let r = (dx * dx + dy * dy).sqrt();
            if r > 0.0 && r < kappa * 0.5 * (hi + pp.h[j]) {
                near.push((dx, dy, r));
            }
        }
        if near.is_empty() {
            moves.push((0.0, 0.0));
            continue;
        }
        let rbar = near.iter().map(|n| n.2).sum::<f64>() / near.len() as f64;
        let (mut rx, mut ry) = (0.0, 0.0);
        for &(dx, dy, r) in &near {
            let w = rbar * rbar / (r * r * r);
            rx += w * dx;
            ry += w * dy;
        }
        moves.push((alpha * rx, alpha * ry));
    }
    for (i, &(sx, sy)) in moves.iter().enumerate() {
        let g = &grad[i];
        let (cx, cy) = (sx * g.dvx_dx + sy * g.dvx_dy, sx * g.dvy_dx + sy * g.dvy_dy);
        p.vx[i] += cx;
        p.vy[i] += cy;
        half.vx[i] += cx;
        half.vy[i] += cy;
        p.x[i] = domain.wrap_x(p.x[i] + sx);
        p.y[i] = domain.wrap_y(p.y[i] + sy);
    }
}
