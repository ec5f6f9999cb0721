//! Particle consistency and disorder, measured on the current distribution (paper section 2.2):
//!
//! - zeroth-order residual |sum_j W_ij V_j - 1| (the discrete normalisation, eq. 2 / eq. 6 with
//!   f = 1), and first-order residual |sum_j (x_j - x_i) W_ij V_j| / h (the discrete symmetry
//!   condition, eq. 4), both with the self term, over the fluid particles;
//! - per fluid particle ([`per_particle`], for snapshots): the same two residuals, and those of
//!   the run's scheme (its value and gradient operators applied to a constant and to linear
//!   fields, with its fallback to SPH) with the condition number of its matrix;
//! - how far the particles have left the rows of the regular lattice: what a reader of the
//!   paper's Fig. 4 sees as "the lattice has broken up". Rows are the right reference for this
//!   flow: in laminar shear of a lattice the rows slide past each other, so neighbour counts
//!   (coordination numbers) change without any disorder, while every particle keeps its row.

use crate::correction::{Correction, CorrectionVisitor, Moments as RowMoments, Sph};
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
            let dy = sys.domain.wrap_dy(p.y[j] - p.y[i]);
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

/// The consistency of every fluid particle at the current positions (index i = fluid particle
/// i), all dimensionless. The plain sums are SPH's (paper eq. 6 and eq. 4 as in [`moments`]);
/// the scheme's residuals are those of the operators a step applies to row i: the
/// correction's ([`Correction::value`], [`Correction::gradient`]) where its matrix is usable,
/// conventional SPH where the row falls back (singular, or conditioned beyond
/// `RunConfig::cond_limit`). A first-order consistent operator reproduces a constant and a
/// linear field exactly, so each residual is 0 for it up to rounding (FPM: value and gradient;
/// KGC: gradient; CSPM: value, and the gradient where A_xy = 0).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParticleConsistency {
    /// sum_j V_j W_ij - 1, the self term included (signed; eq. 6 with f = 1).
    pub kernel_sum: Vec<f64>,
    /// |sum_j (x_j - x_i) V_j W_ij| / h_i (eq. 4).
    pub first_moment: Vec<f64>,
    /// The scheme's value of f = 1 at x_i, minus 1 (signed).
    pub value_0: Vec<f64>,
    /// |the scheme's value of f = x - x_i, and of f = y - y_i, at x_i| / h_i (the exact
    /// values are 0).
    pub value_1: Vec<f64>,
    /// || G - I ||_F with G the scheme's gradient of the linear fields (x, y) at x_i (G_ab =
    /// d x_a / d x_b; the exact G is the identity).
    pub gradient_1: Vec<f64>,
    /// The condition number of the scheme's matrix (FPM: the 3 x 3 of eq. 22, scaled; KGC:
    /// A; CSPM: A_xx / A_yy or its inverse), infinity where it is singular; NaN for SPH,
    /// which has none.
    pub condition: Vec<f64>,
    /// The row falls back to conventional SPH.
    pub fell_back: Vec<bool>,
}

/// [`ParticleConsistency`] of the fluid particles at the current positions and densities, with
/// the kernel evaluated afresh over the neighbour list (as [`moments`]; the step's pair data
/// are those of the positions before it) and V_j = m_j / rho_j. Off the step: a snapshot's
/// cost is one more pass over the pairs.
pub fn per_particle(sys: &System) -> ParticleConsistency {
    let p = &sys.p;
    let nf = p.n_fluid;
    let rows: Vec<RowMoments> = (0..nf)
        .map(|i| {
            let (w0, _) = sys.kernel_pair(0.0, p.h[i]);
            let mut m = RowMoments {
                m00: w0 * p.mass[i] / p.rho[i],
                ..RowMoments::default()
            };
            for &j in sys.nl.neighbours(i) {
                let j = j as usize;
                // d = x_i - x_j, as the pair data hold it: grad_i W_ij = d f.
                let dx = sys.domain.wrap_dx(p.x[i] - p.x[j]);
                let dy = sys.domain.wrap_dy(p.y[i] - p.y[j]);
                let (w, f) = sys.kernel_pair((dx * dx + dy * dy).sqrt(), 0.5 * (p.h[i] + p.h[j]));
                let v = p.mass[j] / p.rho[j];
                let (om, gx, gy) = (v * w, v * f * dx, v * f * dy);
                m.m00 += om;
                m.m01[0] -= om * dx;
                m.m01[1] -= om * dy;
                m.m10[0] += gx;
                m.m10[1] += gy;
                m.a[0] -= gx * dx;
                m.a[1] -= gx * dy;
                m.a[2] -= gy * dy;
            }
            m
        })
        .collect();
    struct Residuals<'a> {
        sys: &'a System,
        rows: &'a [RowMoments],
    }
    impl CorrectionVisitor for Residuals<'_> {
        type Output = ParticleConsistency;
        fn visit<C: Correction>(self) -> ParticleConsistency {
            let (p, limit) = (&self.sys.p, self.sys.cfg.cond_limit);
            let corrects = C::SCHEME.corrects();
            let mut out = ParticleConsistency::default();
            for (i, m) in self.rows.iter().enumerate() {
                let h = p.h[i];
                // The plain sums of a constant (b for f = 1) and of the linear fields
                // f = x - x_i, y - y_i: (sum_j f_j V_j W_ij, sum_j f_j V_j grad_i W_ij); the
                // difference sums of the linear fields are T = m01 and S = the rows of A.
                let b1 = [m.m00, m.m10[0], m.m10[1]];
                let bx = [m.m01[0], m.a[0], m.a[1]];
                let by = [m.m01[1], m.a[1], m.a[2]];
                let (sx, sy) = ([m.a[0], m.a[1]], [m.a[1], m.a[2]]);
                let op = C::operator(m, h, limit);
                let (v1, vx, vy, gx, gy) = match &op {
                    Some((op, _)) => (
                        C::value(op, m, b1),
                        C::value(op, m, bx),
                        C::value(op, m, by),
                        C::gradient(op, m.m01[0], sx),
                        C::gradient(op, m.m01[1], sy),
                    ),
                    None => (
                        Sph::value(&(), m, b1),
                        Sph::value(&(), m, bx),
                        Sph::value(&(), m, by),
                        Sph::gradient(&(), m.m01[0], sx),
                        Sph::gradient(&(), m.m01[1], sy),
                    ),
                };
                let g = [gx[0] - 1.0, gx[1], gy[0], gy[1] - 1.0];
                out.kernel_sum.push(m.m00 - 1.0);
                out.first_moment.push(m.m01[0].hypot(m.m01[1]) / h);
                out.value_0.push(v1 - 1.0);
                out.value_1.push(vx.hypot(vy) / h);
                out.gradient_1
                    .push(g.iter().map(|v| v * v).sum::<f64>().sqrt());
                out.condition.push(if corrects {
                    C::operator(m, h, f64::INFINITY).map_or(f64::INFINITY, |(_, c)| c)
                } else {
                    f64::NAN
                });
                out.fell_back.push(op.is_none());
            }
            out
        }
    }
    sys.scheme().visit(Residuals { sys, rows: &rows })
}
