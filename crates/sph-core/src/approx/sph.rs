//! Conventional SPH (paper eq. 14; Liu & Liu 2003, eq. 4.31 and 4.58), one particle row at a
//! time:
//!
//! - velocity gradient: dv^b/dx^a |_i = sum_j V_j (v_j^b - v_i^b) dW_ij/dx_i^a, V_j = m_j / rho_j
//! - continuity:        D rho_i / Dt = sum_j m_j (v_i - v_j) . grad_i W_ij
//! - momentum:          D v_i^a / Dt = sum_j m_j (sigma_i^{ab}/rho_i^2 + sigma_j^{ab}/rho_j^2) dW_ij/dx_i^b
//!
//! (PAPER.md: the seed's leading minus sign and its sigma_j / rho_j are print errors.)

use super::{Pairs, StressFields, WallView};
use crate::domain::Domain;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::physics::stress::VelocityGradient;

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
    let (mut a, mut b, mut c, mut d, mut drho) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for e in nl.row(i) {
        let j = nl.j[e] as usize;
        // Fluid neighbours first, then walls (rows are sorted by j): a predictable branch.
        let (vxj, vyj) = wall.seen_velocity(p, i, j, vxi, vyi);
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
    f: &StressFields,
    nl: &NeighbourList,
    pairs: &Pairs,
    wall: &WallView,
) -> (f64, f64) {
    let si = f.s_rho2[i];
    let wall_start = nl.wall_start[i] as usize;
    let (mut ax, mut ay) = (0.0, 0.0);
    for e in nl.row(i) {
        let j = nl.j[e] as usize;
        let sj = if e < wall_start {
            f.s_rho2[j]
        } else {
            wall.wall_s_rho2(p, i, j, f.stress, f.s_rho2, f.pres)
        };
        let (gx, gy) = (pairs.gx[e], pairs.gy[e]);
        let m = p.mass[j];
        let (xx, xy, yy) = (si.xx + sj.xx, si.xy + sj.xy, si.yy + sj.yy);
        ax += m * (xx * gx + xy * gy);
        ay += m * (xy * gx + yy * gy);
    }
    (ax, ay)
}

/// One pair's separation x_i - x_j (periodic in x) and kernel at h_ij = (h_i + h_j) / 2
/// (or the uniform 1/h): (dx, dy, 1/h_ij, W, W'(r)/r). The pair sweeps share it.
#[inline(always)]
fn pair_terms<K: Kernel>(
    kernel: &K,
    p: &Particles,
    domain: &Domain,
    uniform: Option<f64>,
    (xi, yi, hi): (f64, f64, f64),
    j: usize,
) -> (f64, f64, f64, f64, f64) {
    let dx = domain.wrap_dx(xi - p.x[j]);
    let dy = yi - p.y[j];
    let inv_h = uniform.unwrap_or_else(|| 2.0 / (hi + p.h[j]));
    let (w, fr) = kernel.pair((dx * dx + dy * dy).sqrt(), inv_h);
    (dx, dy, inv_h, w, fr)
}

/// Pass 1 for every row at once, over the unordered pairs: each pair's velocity difference
/// and kernel gradient are loaded once and added to both rows (grad_j W_ji = -grad_i W_ij).
/// The same sums as [`gradient_row`], in another fixed order. `acc` holds per row
/// [dvx/dx, dvx/dy, dvy/dx, dvy/dy, drho/dt]. Pairs come grouped by their first particle i,
/// whose sums stay in registers while its group is swept.
#[allow(clippy::too_many_arguments)]
pub(crate) fn gradients_by_pairs<K: Kernel>(
    kernel: K,
    p: &Particles,
    domain: &Domain,
    vol: &[f64],
    nl: &NeighbourList,
    pairs: &mut Pairs,
    wall: &WallView,
    acc: &mut [[f64; 5]],
) {
    // The kernel is evaluated in this sweep (SPH needs nothing else of a pair than grad W),
    // and its gradient kept in pair order for the momentum sweep.
    let np = nl.pair_i.len();
    pairs.pgx.resize(np, 0.0);
    pairs.pgy.resize(np, 0.0);
    let uniform = p.uniform_inv_h();
    let nf = p.n_fluid;
    acc.fill([0.0; 5]);
    // Rows of walls pair only with later walls: both at rest, nothing to add.
    for i in 0..nf.min(nl.n_rows()) {
        let ks = nl.pair_offsets[i] as usize..nl.pair_offsets[i + 1] as usize;
        let (vxi, vyi, vi, mi) = (p.vx[i], p.vy[i], vol[i], p.mass[i]);
        let (xi, yi, hi) = (p.x[i], p.y[i], p.h[i]);
        let mut a = [0.0; 5];
        let group = nl.pair_j[ks.clone()].iter().zip(&nl.pair_rev[ks.clone()]);
        let out = pairs.pgx[ks.clone()].iter_mut().zip(&mut pairs.pgy[ks]);
        for ((&j, &rev), (pgx, pgy)) in group.zip(out) {
            let j = j as usize;
            let (dx, dy, _, _, fr) = pair_terms(&kernel, p, domain, uniform, (xi, yi, hi), j);
            let (gx, gy) = (dx * fr, dy * fr);
            (*pgx, *pgy) = (gx, gy);
            // v_j as particle i sees it (a wall's depends on the treatment).
            let (vxj, vyj) = wall.seen_velocity(p, i, j, vxi, vyi);
            let (dvx, dvy) = (vxj - vxi, vyj - vyi);
            let (vj, mj) = (vol[j], p.mass[j]);
            a[0] += dvx * gx * vj;
            a[1] += dvx * gy * vj;
            a[2] += dvy * gx * vj;
            a[3] += dvy * gy * vj;
            a[4] -= mj * (dvx * gx + dvy * gy);
            if rev != super::NO_MIRROR {
                // Row j sees particle i as it is, and itself at rest if it is a wall.
                let (dvx, dvy) = if j < nf { (dvx, dvy) } else { (-vxi, -vyi) };
                let b = &mut acc[j];
                // (v_i - v_j) grad_j W = (v_j - v_i) grad_i W: the same products, weighed by V_i, m_i.
                b[0] += dvx * gx * vi;
                b[1] += dvx * gy * vi;
                b[2] += dvy * gx * vi;
                b[3] += dvy * gy * vi;
                b[4] -= mi * (dvx * gx + dvy * gy);
            }
        }
        for (t, v) in acc[i].iter_mut().zip(a) {
            *t += v;
        }
    }
}

/// Density by summation, rho_i = sum_j m_j W_ij (Monaghan 1992, eq. 2.6; self term included),
/// for every fluid particle, over the unordered pairs; walls and ghosts count with their mass.
pub(crate) fn density_by_pairs<K: Kernel>(
    kernel: K,
    p: &Particles,
    domain: &Domain,
    nl: &NeighbourList,
    w0: &[f64],
    rho: &mut [f64],
) {
    let nf = p.n_fluid;
    let uniform = p.uniform_inv_h();
    for i in 0..nf {
        rho[i] = p.mass[i] * w0[i];
    }
    for i in 0..nf.min(nl.n_rows()) {
        let ks = nl.pair_offsets[i] as usize..nl.pair_offsets[i + 1] as usize;
        let (xi, yi, hi, mi) = (p.x[i], p.y[i], p.h[i], p.mass[i]);
        let mut sum = 0.0;
        for &j in &nl.pair_j[ks] {
            let j = j as usize;
            let (_, _, _, w, _) = pair_terms(&kernel, p, domain, uniform, (xi, yi, hi), j);
            sum += p.mass[j] * w;
            if j < nf {
                rho[j] += mi * w;
            }
        }
        rho[i] += sum;
    }
}

/// Density diffusion of delta-SPH (Molteni & Colagrossi 2009, eq. 7), added to the density
/// rates of the fluid particles: drho_i/dt += delta h_ij c sum_j psi_ij . grad_i W_ij V_j with
/// psi_ij = 2 (rho_j - rho_i) (x_j - x_i) / |x_j - x_i|^2. A diffusion of rho at the particle
/// scale (rate ~ delta c / h); walls take part with their density. Not in the paper.
#[allow(clippy::too_many_arguments)]
pub(crate) fn density_diffusion_by_pairs<K: Kernel>(
    kernel: K,
    p: &Particles,
    domain: &Domain,
    nl: &NeighbourList,
    vol: &[f64],
    delta_c: f64,
    drho: &mut [f64],
) {
    let nf = p.n_fluid;
    let uniform = p.uniform_inv_h();
    for i in 0..nf.min(nl.n_rows()) {
        let ks = nl.pair_offsets[i] as usize..nl.pair_offsets[i + 1] as usize;
        let (xi, yi, hi, rhoi, vi) = (p.x[i], p.y[i], p.h[i], p.rho[i], vol[i]);
        let mut sum = 0.0;
        for &j in &nl.pair_j[ks] {
            let j = j as usize;
            let (_, _, inv_h, _, fr) = pair_terms(&kernel, p, domain, uniform, (xi, yi, hi), j);
            // psi_ij . grad_i W_ij = 2 (rho_j - rho_i) (-fr), fr = W'(r) / r.
            let k = 2.0 * delta_c / inv_h * (p.rho[j] - rhoi) * (-fr);
            sum += k * vol[j];
            if j < nf {
                drho[j] -= k * vi;
            }
        }
        drho[i] += sum;
    }
}

/// Morris, Fox & Zhu (1997) eq. 8, the viscous term as an SPH Laplacian, added to `acc`:
/// a_i += sum_j m_j (mu_i + mu_j) / (rho_i rho_j) (r_ij . grad_i W_ij) / (r_ij^2 + 0.01 h_ij^2)
/// (v_i - v_j). Symmetric in i and j (momentum-conserving) and dissipative on any distribution.
/// Walls contribute with the velocity they show the fluid particle ([`WallView::velocity`]); the
/// stress sweep must then carry no viscous part (`wall.mu` = 0), or the wall drag counts twice.
pub(crate) fn morris_viscosity_by_pairs(
    p: &Particles,
    domain: &Domain,
    nl: &NeighbourList,
    pairs: &Pairs,
    wall: &WallView,
    mu: f64,
    acc: &mut [[f64; 2]],
) {
    let nf = p.n_fluid;
    let two_mu = 2.0 * mu;
    for i in 0..nf.min(nl.n_rows()) {
        let ks = nl.pair_offsets[i] as usize..nl.pair_offsets[i + 1] as usize;
        let (xi, yi, hi, vxi, vyi) = (p.x[i], p.y[i], p.h[i], p.vx[i], p.vy[i]);
        let (mi, rhoi) = (p.mass[i], p.rho[i]);
        let (mut ax, mut ay) = (0.0, 0.0);
        for (&j, (&gx, &gy)) in nl.pair_j[ks.clone()]
            .iter()
            .zip(pairs.pgx[ks.clone()].iter().zip(&pairs.pgy[ks]))
        {
            let j = j as usize;
            let dx = domain.wrap_dx(xi - p.x[j]);
            let dy = yi - p.y[j];
            let hij = 0.5 * (hi + p.h[j]);
            let (vxj, vyj) = wall.seen_velocity(p, i, j, vxi, vyi);
            let k = two_mu / (rhoi * p.rho[j]) * (dx * gx + dy * gy)
                / (dx * dx + dy * dy + 0.01 * hij * hij);
            let (dvx, dvy) = (vxi - vxj, vyi - vyj);
            ax += p.mass[j] * k * dvx;
            ay += p.mass[j] * k * dvy;
            if j < nf {
                acc[j][0] -= mi * k * dvx;
                acc[j][1] -= mi * k * dvy;
            }
        }
        acc[i][0] += ax;
        acc[i][1] += ay;
    }
}

/// Pass 2 for every fluid particle at once, over the unordered pairs (momentum of eq. 14,
/// without the body force): the pair term m (s_i + s_j) . grad W is formed once and added to
/// i and, with the opposite gradient, to j. Walls do not move and take nothing.
pub(crate) fn momentum_by_pairs(
    p: &Particles,
    f: &StressFields,
    nl: &NeighbourList,
    pairs: &Pairs,
    wall: &WallView,
    acc: &mut [[f64; 2]],
) {
    let nf = p.n_fluid;
    let s_rho2 = f.s_rho2;
    acc.fill([0.0; 2]);
    // Pairs whose first particle is a wall are wall-wall pairs: nothing moves.
    for i in 0..nf.min(nl.n_rows()) {
        let ks = nl.pair_offsets[i] as usize..nl.pair_offsets[i + 1] as usize;
        let (si, mi) = (s_rho2[i], p.mass[i]);
        let (mut ax, mut ay) = (0.0, 0.0);
        for (&j, (&gx, &gy)) in nl.pair_j[ks.clone()]
            .iter()
            .zip(pairs.pgx[ks.clone()].iter().zip(&pairs.pgy[ks]))
        {
            let j = j as usize;
            let sj = if j < nf {
                s_rho2[j]
            } else {
                wall.wall_s_rho2(p, i, j, f.stress, s_rho2, f.pres)
            };
            let (xx, xy, yy) = (si.xx + sj.xx, si.xy + sj.xy, si.yy + sj.yy);
            let (tx, ty) = (xx * gx + xy * gy, xy * gx + yy * gy);
            let mj = p.mass[j];
            ax += mj * tx;
            ay += mj * ty;
            if j < nf {
                acc[j][0] -= mi * tx;
                acc[j][1] -= mi * ty;
            }
        }
        acc[i][0] += ax;
        acc[i][1] += ay;
    }
}
