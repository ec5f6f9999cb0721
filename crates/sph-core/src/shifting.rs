//! Particle shifting after Xu, Stansby & Laurence (2009), eq. 21-22, a step after the time
//! update: each fluid particle moves by C alpha R_i, R_i = sum_j (rbar_i / r_ij)^2 e_ij over its
//! neighbours within the support (walls included), rbar_i their mean distance, alpha = v_max dt;
//! its velocity (both leap-frog levels) is carried to the new position to first order with its
//! velocity gradient. Not in the paper. The health check runs again after it.

use crate::domain::Domain;
use crate::integrate::leapfrog::HalfStep;
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::physics::stress::VelocityGradient;

/// Shift the fluid particles with coefficient `c`, kernel support `kappa` (in h) and step `dt`,
/// using the velocity gradients `grad` of the step just taken.
#[allow(clippy::too_many_arguments)]
pub(crate) fn shift(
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
            let dy = yi - pp.y[j];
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
        p.y[i] += sy;
    }
}
