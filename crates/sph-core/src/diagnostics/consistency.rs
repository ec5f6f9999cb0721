//! Particle consistency and disorder, measured on the current distribution (paper section 2.2):
//!
//! - zeroth-order residual |sum_j W_ij V_j - 1| (the discrete normalisation, eq. 2 / eq. 6 with
//!   f = 1), and first-order residual |sum_j (x_j - x_i) W_ij V_j| / h (the discrete symmetry
//!   condition, eq. 4), both with the self term, over the fluid particles;
//! - the fraction of fluid particles whose coordination number, the count of neighbours within
//!   1.2 dx (between the square lattice's first shell at dx and its second at sqrt(2) dx: 4 in
//!   the interior), differs from the lattice's at the same height: what a reader of the paper's
//!   Fig. 4 sees as "the lattice has broken up". (A count over the whole kernel support would
//!   saturate at once: with h = 1.1 dx the sqrt(5) dx ring sits 0.04 dx outside the support.)

use crate::kernel::{CubicSpline, Kernel, KernelKind, WendlandC2};
use crate::system::System;

/// Moment residuals over the fluid particles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    pub m0_max: f64,
    pub m0_mean: f64,
    pub m1_max: f64,
    pub m1_mean: f64,
}

/// The zeroth- and first-order moment residuals of the plain SPH sums at the current positions.
pub fn moments(sys: &System) -> Moments {
    match sys.cfg.kernel {
        KernelKind::CubicSpline => moments_with(sys, CubicSpline),
        KernelKind::WendlandC2 => moments_with(sys, WendlandC2),
    }
}

fn moments_with<K: Kernel>(sys: &System, kernel: K) -> Moments {
    let p = &sys.p;
    let nf = p.n_fluid;
    let mut m = Moments::default();
    for i in 0..nf {
        let (mut s0, mut sx, mut sy) = (kernel.w(0.0, p.h[i]) * p.mass[i] / p.rho[i], 0.0, 0.0);
        for &j in sys.nl.neighbours(i) {
            let j = j as usize;
            let dx = sys.domain.wrap_dx(p.x[j] - p.x[i]);
            let dy = p.y[j] - p.y[i];
            let wv = kernel.w((dx * dx + dy * dy).sqrt(), 0.5 * (p.h[i] + p.h[j])) * p.mass[j]
                / p.rho[j];
            s0 += wv;
            sx += dx * wv;
            sy += dy * wv;
        }
        let r0 = (s0 - 1.0).abs();
        let r1 = (sx * sx + sy * sy).sqrt() / p.h[i];
        m.m0_max = m.m0_max.max(r0);
        m.m1_max = m.m1_max.max(r1);
        m.m0_mean += r0;
        m.m1_mean += r1;
    }
    m.m0_mean /= nf as f64;
    m.m1_mean /= nf as f64;
    m
}

/// Radius of the first coordination shell, in units of dx.
pub const SHELL: f64 = 1.2;

/// Coordination number of each fluid particle: particles (fluid or wall) closer than
/// [`SHELL`] dx.
pub fn coordination(sys: &System) -> Vec<u32> {
    let p = &sys.p;
    let rc = SHELL * sys.cfg.scene.dx();
    (0..p.n_fluid)
        .map(|i| {
            sys.nl
                .neighbours(i)
                .iter()
                .filter(|&&j| {
                    let j = j as usize;
                    let dx = sys.domain.wrap_dx(p.x[i] - p.x[j]);
                    let dy = p.y[i] - p.y[j];
                    dx * dx + dy * dy < rc * rc
                })
                .count() as u32
        })
        .collect()
}

/// The fraction of fluid particles whose coordination number differs from `lattice[row]`, the
/// number on the regular lattice in the lattice row at the particle's height.
pub fn coordination_changed(sys: &System, lattice: &[u32]) -> f64 {
    if lattice.is_empty() {
        return 0.0;
    }
    let dx = sys.cfg.scene.dx();
    let counts = coordination(sys);
    let changed = counts
        .iter()
        .zip(&sys.p.y[..sys.p.n_fluid])
        .filter(|&(&c, &y)| {
            let row = ((y / dx).floor().max(0.0) as usize).min(lattice.len() - 1);
            c != lattice[row]
        })
        .count();
    changed as f64 / sys.p.n_fluid.max(1) as f64
}
