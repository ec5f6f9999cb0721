//! Finite Particle Method (paper eq. 18-22; Liu, Xie & Liu 2005; Liu & Liu 2006).
//!
//! Expanding f to first order about x_i and taking the particle approximation with the basis
//! functions W_ij, dW_ij/dx and dW_ij/dy gives one 3 x 3 system per particle (eq. 22):
//!
//! ```text
//! | sum W V     sum x_ji W V     sum y_ji W V   | | f_i    |   | sum f_j W V   |
//! | sum W_x V   sum x_ji W_x V   sum y_ji W_x V | | f_x,i  | = | sum f_j W_x V |
//! | sum W_y V   sum x_ji W_y V   sum y_ji W_y V | | f_y,i  |   | sum f_j W_y V |
//! ```
//!
//! with x_ji = x_j - x_i, the sums over j including i itself. Its solution reproduces any linear
//! field and its gradient exactly, on any distribution. The matrix is the same for every field,
//! so it is inverted once per particle and step and applied to v_x, v_y (pass 1: velocity
//! gradient, div v) and to sigma_xx, sigma_xy, sigma_yy (pass 2: div sigma).
//!
//! The system is solved in scaled form (rows 2-3 times h, columns 2-3 divided by h), whose
//! entries are O(1) on any layout; its 1-norm condition number decides the fallback: a particle
//! whose scaled matrix is singular or has a condition number above the configured limit uses
//! conventional SPH for that step, and is counted.

use super::{Pairs, StressFields, WallView};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::physics::stress::VelocityGradient;

/// The inverse of a particle's scaled moment matrix, row-major.
pub(crate) type Inverse = [f64; 9];

/// Invert a 3 x 3 matrix (row-major) by cofactors; returns the inverse and the 1-norm
/// condition number, or `None` when the determinant vanishes or is not finite.
#[inline(always)]
pub fn invert3(m: &[f64; 9]) -> Option<(Inverse, f64)> {
    let c00 = m[4] * m[8] - m[5] * m[7];
    let c01 = m[5] * m[6] - m[3] * m[8];
    let c02 = m[3] * m[7] - m[4] * m[6];
    let det = m[0] * c00 + m[1] * c01 + m[2] * c02;
    if !(det.is_finite() && det != 0.0) {
        return None;
    }
    let r = 1.0 / det;
    let inv = [
        c00 * r,
        (m[2] * m[7] - m[1] * m[8]) * r,
        (m[1] * m[5] - m[2] * m[4]) * r,
        c01 * r,
        (m[0] * m[8] - m[2] * m[6]) * r,
        (m[2] * m[3] - m[0] * m[5]) * r,
        c02 * r,
        (m[1] * m[6] - m[0] * m[7]) * r,
        (m[0] * m[4] - m[1] * m[3]) * r,
    ];
    let norm1 = |a: &[f64; 9]| -> f64 {
        (0..3)
            .map(|c| a[c].abs() + a[3 + c].abs() + a[6 + c].abs())
            .fold(0.0, f64::max)
    };
    let cond = norm1(m) * norm1(&inv);
    cond.is_finite().then_some((inv, cond))
}

/// One neighbour's contribution to the scaled moment matrix: rows are the basis functions
/// (W V, h W_x V, h W_y V), columns (1, x_ji / h, y_ji / h).
#[inline(always)]
fn add_moments(m: &mut [f64; 9], basis: [f64; 3], xr: f64, yr: f64) {
    for (row, b) in m.chunks_exact_mut(3).zip(basis) {
        row[0] += b;
        row[1] += xr * b;
        row[2] += yr * b;
    }
}

/// The scaled moment matrix of row `i` (eq. 22, left-hand side).
#[inline(always)]
pub(crate) fn moment_matrix(
    i: usize,
    p: &Particles,
    vol: &[f64],
    w0: f64,
    nl: &NeighbourList,
    pairs: &Pairs,
) -> [f64; 9] {
    let h = p.h[i];
    let inv_h = 1.0 / h;
    let mut m = [0.0; 9];
    m[0] = w0 * vol[i]; // self term: x_ii = 0, grad W_ii = 0
    for e in nl.row(i) {
        let j = nl.j[e] as usize;
        let v = vol[j];
        let (wv, gxv, gyv) = (pairs.w[e] * v, pairs.gx[e] * v * h, pairs.gy[e] * v * h);
        let (xr, yr) = (-pairs.dx[e] * inv_h, -pairs.dy[e] * inv_h);
        add_moments(&mut m, [wv, gxv, gyv], xr, yr);
    }
    m
}

/// Apply a scaled inverse to the scaled right-hand side (b0, h b1, h b2): returns the
/// derivatives (f_x, f_y) in physical units.
#[inline(always)]
fn derivatives(inv: &Inverse, b: [f64; 3], h: f64) -> (f64, f64) {
    let fx = inv[3] * b[0] + inv[4] * b[1] + inv[5] * b[2];
    let fy = inv[6] * b[0] + inv[7] * b[1] + inv[8] * b[2];
    (fx / h, fy / h)
}

/// Pass 1 of row `i` in one sweep over its neighbours: the scaled moment matrix and the
/// right-hand sides for v_x and v_y (eq. 22), then the inverse, the velocity gradient and the
/// density rate (continuity D rho / Dt = -rho div v, eq. 11). `None` when the matrix is
/// singular or its condition number exceeds `cond_limit`: the caller falls back to SPH.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn gradient_row(
    i: usize,
    p: &Particles,
    vol: &[f64],
    w0: f64,
    nl: &NeighbourList,
    pairs: &Pairs,
    wall: &WallView,
    cond_limit: f64,
) -> Option<(Inverse, f64, VelocityGradient, f64)> {
    let h = p.h[i];
    let inv_h = 1.0 / h;
    let (vxi, vyi) = (p.vx[i], p.vy[i]);
    let s = w0 * vol[i]; // self term: x_ii = 0, grad W_ii = 0
    let mut m = [0.0; 9];
    m[0] = s;
    let mut bx = [vxi * s, 0.0, 0.0];
    let mut by = [vyi * s, 0.0, 0.0];
    for e in nl.row(i) {
        let j = nl.j[e] as usize;
        let (vxj, vyj) = wall.seen_velocity(p, i, j, vxi, vyi);
        let v = vol[j];
        let (wv, gxv, gyv) = (pairs.w[e] * v, pairs.gx[e] * v * h, pairs.gy[e] * v * h);
        let (xr, yr) = (-pairs.dx[e] * inv_h, -pairs.dy[e] * inv_h);
        add_moments(&mut m, [wv, gxv, gyv], xr, yr);
        bx[0] += vxj * wv;
        bx[1] += vxj * gxv;
        bx[2] += vxj * gyv;
        by[0] += vyj * wv;
        by[1] += vyj * gxv;
        by[2] += vyj * gyv;
    }
    let (inv, cond) = invert3(&m).filter(|&(_, c)| c <= cond_limit)?;
    let (dvx_dx, dvx_dy) = derivatives(&inv, bx, h);
    let (dvy_dx, dvy_dy) = derivatives(&inv, by, h);
    let g = VelocityGradient {
        dvx_dx,
        dvx_dy,
        dvy_dx,
        dvy_dy,
    };
    Some((inv, cond, g, -p.rho[i] * g.div()))
}

/// Pass 2: div sigma / rho of fluid row `i` (eq. 22 applied to the stress components).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn momentum_row(
    i: usize,
    inv: &Inverse,
    p: &Particles,
    vol: &[f64],
    w0: f64,
    f: &StressFields,
    nl: &NeighbourList,
    pairs: &Pairs,
    wall: &WallView,
) -> (f64, f64) {
    let h = p.h[i];
    let stress = f.stress;
    let si = stress[i];
    let s = w0 * vol[i];
    let mut bxx = [si.xx * s, 0.0, 0.0];
    let mut bxy = [si.xy * s, 0.0, 0.0];
    let mut byy = [si.yy * s, 0.0, 0.0];
    let wall_start = nl.wall_start[i] as usize;
    for e in nl.row(i) {
        let j = nl.j[e] as usize;
        let sj = if e < wall_start {
            stress[j]
        } else {
            wall.wall_stress(p, i, j, stress, f.pres)
        };
        let v = vol[j];
        let (wv, gxv, gyv) = (pairs.w[e] * v, pairs.gx[e] * v * h, pairs.gy[e] * v * h);
        bxx[0] += sj.xx * wv;
        bxx[1] += sj.xx * gxv;
        bxx[2] += sj.xx * gyv;
        bxy[0] += sj.xy * wv;
        bxy[1] += sj.xy * gxv;
        bxy[2] += sj.xy * gyv;
        byy[0] += sj.yy * wv;
        byy[1] += sj.yy * gxv;
        byy[2] += sj.yy * gyv;
    }
    let (dxx_dx, _) = derivatives(inv, bxx, h);
    let (dxy_dx, dxy_dy) = derivatives(inv, bxy, h);
    let (_, dyy_dy) = derivatives(inv, byy, h);
    let rho = p.rho[i];
    ((dxx_dx + dxy_dy) / rho, (dxy_dx + dyy_dy) / rho)
}
