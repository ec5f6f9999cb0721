//! Conventional SPH (paper eq. 14; Liu & Liu 2003, eq. 4.31 and 4.58), one particle row at a
//! time:
//!
//! - velocity gradient: dv^b/dx^a |_i = sum_j V_j (v_j^b - v_i^b) dW_ij/dx_i^a, V_j = m_j / rho_j
//! - continuity:        D rho_i / Dt = sum_j m_j (v_i - v_j) . grad_i W_ij
//! - momentum:          D v_i^a / Dt = sum_j m_j (sigma_i^{ab}/rho_i^2 + sigma_j^{ab}/rho_j^2) dW_ij/dx_i^b
//!
//! (PAPER.md: the seed's leading minus sign and its sigma_j / rho_j are print errors.)

use super::{Pairs, WallView};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::physics::stress::{Stress, VelocityGradient};

/// Velocity gradient and density rate of row `i`.
#[inline(always)]
pub(crate) fn gradient_row(
    i: usize,
    p: &Particles,
    vol: &[f64],
    nl: &NeighbourList,
    pairs: &Pairs,
    wall: &WallView,
) -> (VelocityGradient, f64) {
    let (vxi, vyi) = (p.vx[i], p.vy[i]);
    let wall_start = nl.wall_start[i] as usize;
    let (mut a, mut b, mut c, mut d, mut drho) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for e in nl.row(i) {
        let j = nl.j[e] as usize;
        // Fluid neighbours first, then walls (rows are sorted by j): a predictable branch.
        let (vxj, vyj) = if e < wall_start {
            (p.vx[j], p.vy[j])
        } else {
            wall.velocity(p, i, j, vxi, vyi)
        };
        let (dvx, dvy) = (vxj - vxi, vyj - vyi);
        let (gx, gy) = (pairs.gx[e], pairs.gy[e]);
        let v = vol[j];
        a += dvx * gx * v;
        b += dvx * gy * v;
        c += dvy * gx * v;
        d += dvy * gy * v;
        drho -= p.mass[j] * (dvx * gx + dvy * gy);
    }
    (
        VelocityGradient {
            dvx_dx: a,
            dvx_dy: b,
            dvy_dx: c,
            dvy_dy: d,
        },
        drho,
    )
}

/// Acceleration of fluid row `i` from the stress divergence (without the body force).
#[inline(always)]
pub(crate) fn momentum_row(
    i: usize,
    p: &Particles,
    s_rho2: &[Stress],
    nl: &NeighbourList,
    pairs: &Pairs,
    wall_own_stress: bool,
) -> (f64, f64) {
    let si = s_rho2[i];
    let wall_start = nl.wall_start[i] as usize;
    let (mut ax, mut ay) = (0.0, 0.0);
    for e in nl.row(i) {
        let j = nl.j[e] as usize;
        let sj = if e < wall_start || wall_own_stress {
            s_rho2[j]
        } else {
            si
        };
        let (gx, gy) = (pairs.gx[e], pairs.gy[e]);
        let m = p.mass[j];
        let (xx, xy, yy) = (si.xx + sj.xx, si.xy + sj.xy, si.yy + sj.yy);
        ax += m * (xx * gx + xy * gy);
        ay += m * (xy * gx + yy * gy);
    }
    (ax, ay)
}
