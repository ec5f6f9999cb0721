//! Leap-frog time integration as in Liu & Liu (2003), section 4.4.3 and their code: densities
//! and velocities live at half steps, positions at whole steps, and the rates are evaluated once
//! per step at whole steps from a predicted state:
//!
//! - first step:   rho^{1/2} = rho^0 + dt/2 drho^0,  v^{1/2} = v^0 + dt/2 a^0
//! - later steps:  rho^{n+1/2} = rho^{n-1/2} + dt drho^n,  v^{n+1/2} = v^{n-1/2} + dt a^n
//! - positions:    x^{n+1} = x^n + dt (v^{n+1/2} + dv_xsph^n), the XSPH correction
//!   (Monaghan 1989) of the rates' state when chosen, as in Liu & Liu's code
//! - prediction of the whole-step state for the next rates (and for every diagnostic):
//!   rho^{n+1} = rho^{n+1/2} + dt/2 drho^n,  v^{n+1} = v^{n+1/2} + dt/2 a^n.
//!
//! The paper does not name its integrator; this is the one of Liu & Liu's code, and the only one
//! here.

use crate::domain::Domain;
use crate::particles::Particles;

/// Half-step state of the fluid particles.
#[derive(Clone, Debug, Default)]
pub struct HalfStep {
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub rho: Vec<f64>,
}

/// Kick of one quantity: `half` is q^{n-1/2} (or q^0 on the first step, `FIRST`), `whole`
/// becomes the predicted q^{n+1}.
#[inline(always)]
fn kick<const FIRST: bool>(half: &mut f64, whole: &mut f64, rate: f64, dt: f64) {
    if FIRST {
        *half = *whole + 0.5 * dt * rate;
    } else {
        *half += dt * rate;
    }
    *whole = *half + 0.5 * dt * rate;
}

/// The rates a step integrates, per fluid particle.
pub(crate) struct StepRates<'a> {
    pub drho: &'a [f64],
    pub ax: &'a [f64],
    pub ay: &'a [f64],
    /// XSPH's velocity correction of the position update, if chosen.
    pub xsph: Option<(&'a [f64], &'a [f64])>,
}

/// One leap-frog step of the fluid; densities are left alone when they come from summation.
pub(crate) fn step(
    p: &mut Particles,
    half: &mut HalfStep,
    r: &StepRates,
    dt: f64,
    first: bool,
    summed: bool,
    domain: &Domain,
) {
    crate::simd::wide(|| match (first, summed) {
        (true, false) => update::<true, false>(p, half, r, dt, domain),
        (true, true) => update::<true, true>(p, half, r, dt, domain),
        (false, false) => update::<false, false>(p, half, r, dt, domain),
        (false, true) => update::<false, true>(p, half, r, dt, domain),
    })
}

#[inline(always)]
fn update<const FIRST: bool, const SUMMED: bool>(
    p: &mut Particles,
    half: &mut HalfStep,
    r: &StepRates,
    dt: f64,
    domain: &Domain,
) {
    let nf = p.n_fluid;
    if !SUMMED {
        for ((h, w), &d) in half.rho[..nf]
            .iter_mut()
            .zip(&mut p.rho[..nf])
            .zip(&r.drho[..nf])
        {
            kick::<FIRST>(h, w, d, dt);
        }
    }
    for ((h, w), &a) in half.vx[..nf]
        .iter_mut()
        .zip(&mut p.vx[..nf])
        .zip(&r.ax[..nf])
    {
        kick::<FIRST>(h, w, a, dt);
    }
    for ((h, w), &a) in half.vy[..nf]
        .iter_mut()
        .zip(&mut p.vy[..nf])
        .zip(&r.ay[..nf])
    {
        kick::<FIRST>(h, w, a, dt);
    }
    match r.xsph {
        None => {
            for (x, &v) in p.x[..nf].iter_mut().zip(&half.vx[..nf]) {
                *x = domain.wrap_x(*x + dt * v);
            }
        }
        Some((dvx, _)) => {
            for ((x, &v), &d) in p.x[..nf].iter_mut().zip(&half.vx[..nf]).zip(&dvx[..nf]) {
                *x = domain.wrap_x(*x + dt * (v + d));
            }
        }
    }
    // A particle that moved more than a period in one step (a blow-up) is wrapped whole
    // periods back, so that every x stays in [0, width] for the neighbour search.
    let w = domain.width;
    if p.x[..nf].iter().any(|&x| !(0.0..=w).contains(&x)) {
        for x in &mut p.x[..nf] {
            if x.is_finite() && !(0.0..=w).contains(x) {
                *x = x.rem_euclid(w);
            }
        }
    }
    match r.xsph {
        None => {
            for (y, &v) in p.y[..nf].iter_mut().zip(&half.vy[..nf]) {
                *y += dt * v;
            }
        }
        Some((_, dvy)) => {
            for ((y, &v), &d) in p.y[..nf].iter_mut().zip(&half.vy[..nf]).zip(&dvy[..nf]) {
                *y += dt * (v + d);
            }
        }
    }
    if domain.periodic_y {
        // Periodic in y: back into [0, gap), whole periods for a blow-up as in x.
        let g = domain.gap;
        for y in &mut p.y[..nf] {
            *y = domain.wrap_y(*y);
            if y.is_finite() && !(0.0..=g).contains(y) {
                *y = y.rem_euclid(g);
            }
        }
    }
}
