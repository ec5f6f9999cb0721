//! Particle consistency and disorder, measured on the current distribution (paper section 2.2):
//!
//! - zeroth-order residual |sum_j W_ij V_j - 1| (the discrete normalisation, eq. 2 / eq. 6 with
//!   f = 1), and first-order residual |sum_j (x_j - x_i) W_ij V_j| / h (the discrete symmetry
//!   condition, eq. 4), both with the self term, over the fluid particles;
//! - how far the particles have left the rows of the regular lattice: what a reader of the
//!   paper's Fig. 4 sees as "the lattice has broken up". Rows are the right reference for this
//!   flow: in laminar shear of a lattice the rows slide past each other, so neighbour counts
//!   (coordination numbers) change without any disorder, while every particle keeps its row.

use crate::system::System;

/// Moment residuals over the fluid particles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    pub m0_max: f64,
    pub m0_mean: f64,
    pub m1_max: f64,
    pub m1_mean: f64,
}

/// The zeroth- and first-order moment residuals of the plain SPH sums at the current positions
/// (the kernel evaluated afresh: the step's pair data are those of the positions before it).
pub fn moments(sys: &System) -> Moments {
    let p = &sys.p;
    let nf = p.n_fluid;
    let mut m = Moments::default();
    for i in 0..nf {
        let (mut s0, mut sx, mut sy) = (sys.kernel_w(0.0, p.h[i]) * p.mass[i] / p.rho[i], 0.0, 0.0);
        for &j in sys.nl.neighbours(i) {
            let j = j as usize;
            let dx = sys.domain.wrap_dx(p.x[j] - p.x[i]);
            let dy = p.y[j] - p.y[i];
            let wv = sys.kernel_w((dx * dx + dy * dy).sqrt(), 0.5 * (p.h[i] + p.h[j])) * p.mass[j]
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

/// RMS distance of the fluid particles from the nearest row of the regular lattice,
/// y_k = (k + 1/2) dx, over dx: 0 on the lattice and in laminar flow of it (rows slide past
/// each other, but stay rows), about 1/sqrt(12) = 0.29 once the rows are gone.
pub fn row_deviation(sys: &System) -> f64 {
    let p = &sys.p;
    let dx = sys.cfg.scene.dx();
    let rows = sys.cfg.scene.ny as f64;
    let sum: f64 = p.y[..p.n_fluid]
        .iter()
        .map(|&y| {
            let k = (y / dx - 0.5).round().clamp(0.0, rows - 1.0);
            let d = y / dx - (k + 0.5);
            d * d
        })
        .sum();
    (sum / p.n_fluid.max(1) as f64).sqrt()
}
