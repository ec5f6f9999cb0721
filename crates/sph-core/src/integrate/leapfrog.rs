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
/// Element-wise, so a large run splits it across threads ([`crate::simd::split_elements`])
/// with the same bits.
pub(crate) fn step(
    p: &mut Particles,
    half: &mut HalfStep,
    r: &StepRates,
    dt: f64,
    first: bool,
    summed: bool,
    domain: &Domain,
) {
    let nf = p.n_fluid;
    let whole = Chunk {
        rho: &mut p.rho[..nf],
        vx: &mut p.vx[..nf],
        vy: &mut p.vy[..nf],
        x: &mut p.x[..nf],
        y: &mut p.y[..nf],
        h_rho: &mut half.rho[..nf],
        h_vx: &mut half.vx[..nf],
        h_vy: &mut half.vy[..nf],
        drho: &r.drho[..nf],
        ax: &r.ax[..nf],
        ay: &r.ay[..nf],
        xsph: r.xsph.map(|(a, b)| (&a[..nf], &b[..nf])),
    };
    let run = |c: Chunk| update_any(c, dt, domain, first, summed);
    if crate::simd::split_elements(nf) {
        use rayon::prelude::*;
        whole
            .split(crate::simd::element_chunk())
            .into_par_iter()
            .for_each(run);
    } else {
        run(whole);
    }
}

/// The fluid's arrays over a range of particles.
struct Chunk<'a> {
    rho: &'a mut [f64],
    vx: &'a mut [f64],
    vy: &'a mut [f64],
    x: &'a mut [f64],
    y: &'a mut [f64],
    h_rho: &'a mut [f64],
    h_vx: &'a mut [f64],
    h_vy: &'a mut [f64],
    drho: &'a [f64],
    ax: &'a [f64],
    ay: &'a [f64],
    xsph: Option<(&'a [f64], &'a [f64])>,
}

impl<'a> Chunk<'a> {
    /// Cut into pieces of `len` particles (the last shorter).
    fn split(mut self, len: usize) -> Vec<Chunk<'a>> {
        let mut out = Vec::new();
        while self.rho.len() > len {
            let (a, b) = self.split_at(len);
            out.push(a);
            self = b;
        }
        out.push(self);
        out
    }

    fn split_at(self, k: usize) -> (Chunk<'a>, Chunk<'a>) {
        let (rho, rho2) = self.rho.split_at_mut(k);
        let (vx, vx2) = self.vx.split_at_mut(k);
        let (vy, vy2) = self.vy.split_at_mut(k);
        let (x, x2) = self.x.split_at_mut(k);
        let (y, y2) = self.y.split_at_mut(k);
        let (h_rho, h_rho2) = self.h_rho.split_at_mut(k);
        let (h_vx, h_vx2) = self.h_vx.split_at_mut(k);
        let (h_vy, h_vy2) = self.h_vy.split_at_mut(k);
        let (drho, drho2) = self.drho.split_at(k);
        let (ax, ax2) = self.ax.split_at(k);
        let (ay, ay2) = self.ay.split_at(k);
        let (xs, xs2) = match self.xsph {
            Some((a, b)) => {
                let ((a1, a2), (b1, b2)) = (a.split_at(k), b.split_at(k));
                (Some((a1, b1)), Some((a2, b2)))
            }
            None => (None, None),
        };
        (
            Chunk {
                rho,
                vx,
                vy,
                x,
                y,
                h_rho,
                h_vx,
                h_vy,
                drho,
                ax,
                ay,
                xsph: xs,
            },
            Chunk {
                rho: rho2,
                vx: vx2,
                vy: vy2,
                x: x2,
                y: y2,
                h_rho: h_rho2,
                h_vx: h_vx2,
                h_vy: h_vy2,
                drho: drho2,
                ax: ax2,
                ay: ay2,
                xsph: xs2,
            },
        )
    }
}

crate::simd::dispatched! {
    fn update_any<>(c: Chunk, dt: f64, domain: &Domain, first: bool, summed: bool) => update_for
}

/// [`update`] for the step's kind, its loops compiled for the backend's instruction set.
#[inline(always)]
fn update_for<L: crate::simd::Lanes>(
    _: L,
    c: Chunk,
    dt: f64,
    domain: &Domain,
    first: bool,
    summed: bool,
) {
    match (first, summed) {
        (true, false) => update::<true, false>(c, dt, domain),
        (true, true) => update::<true, true>(c, dt, domain),
        (false, false) => update::<false, false>(c, dt, domain),
        (false, true) => update::<false, true>(c, dt, domain),
    }
}

#[inline(always)]
fn update<const FIRST: bool, const SUMMED: bool>(c: Chunk, dt: f64, domain: &Domain) {
    if !SUMMED {
        for ((h, w), &d) in c.h_rho.iter_mut().zip(c.rho.iter_mut()).zip(c.drho) {
            kick::<FIRST>(h, w, d, dt);
        }
    }
    for ((h, w), &a) in c.h_vx.iter_mut().zip(c.vx.iter_mut()).zip(c.ax) {
        kick::<FIRST>(h, w, a, dt);
    }
    for ((h, w), &a) in c.h_vy.iter_mut().zip(c.vy.iter_mut()).zip(c.ay) {
        kick::<FIRST>(h, w, a, dt);
    }
    match c.xsph {
        None => {
            for (x, &v) in c.x.iter_mut().zip(c.h_vx.iter()) {
                *x = domain.wrap_x(*x + dt * v);
            }
        }
        Some((dvx, _)) => {
            for ((x, &v), &d) in c.x.iter_mut().zip(c.h_vx.iter()).zip(dvx) {
                *x = domain.wrap_x(*x + dt * (v + d));
            }
        }
    }
    // A particle that moved more than a period in one step (a blow-up) is wrapped whole
    // periods back, so that every x stays in [0, width] for the neighbour search.
    let w = domain.width;
    if c.x.iter().any(|&x| !(0.0..=w).contains(&x)) {
        for x in c.x.iter_mut() {
            if x.is_finite() && !(0.0..=w).contains(x) {
                *x = x.rem_euclid(w);
            }
        }
    }
    match c.xsph {
        None => {
            for (y, &v) in c.y.iter_mut().zip(c.h_vy.iter()) {
                *y += dt * v;
            }
        }
        Some((_, dvy)) => {
            for ((y, &v), &d) in c.y.iter_mut().zip(c.h_vy.iter()).zip(dvy) {
                *y += dt * (v + d);
            }
        }
    }
    if domain.periodic_y {
        // Periodic in y: back into [0, gap), whole periods for a blow-up as in x.
        let g = domain.gap;
        for y in c.y.iter_mut() {
            *y = domain.wrap_y(*y);
            if y.is_finite() && !(0.0..=g).contains(y) {
                *y = y.rem_euclid(g);
            }
        }
    }
}
