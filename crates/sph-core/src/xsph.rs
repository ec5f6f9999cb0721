//! XSPH velocity averaging in the position update (Monaghan 1989, J. Comput. Phys. 82, eq. 2.4):
//!
//! dx_i/dt = v_i + eps sum_j (m_j / rho_ij) (v_j - v_i) W_ij,  rho_ij = (rho_i + rho_j) / 2,
//!
//! summed over the fluid neighbours. A particle moves with a velocity nudged towards its
//! neighbours' mean, which smooths the particle motion without changing the momentum equation;
//! the pair sum is antisymmetric, so sum_i m_i dx_i/dt keeps the fluid's momentum. Liu & Liu's
//! textbook code (2003) uses eps = 0.3. Not in the paper; eps = 0 is off.

use crate::neighbours::NeighbourList;
use crate::pairs::Pairs;
use crate::particles::Particles;

/// The correction eps sum_j (m_j / rho_ij) (v_j - v_i) W_ij of every fluid particle, into
/// `(dvx, dvy)`, from the velocities and densities in `p` and the step's pair data. Each row
/// sums its entries in order (a gather): the same bits on any thread count.
pub fn correction(
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    eps: f64,
    dvx: &mut [f64],
    dvy: &mut [f64],
) {
    let nf = p.n_fluid;
    for i in 0..nf {
        let (vxi, vyi, rhoi) = (p.vx[i], p.vy[i], p.rho[i]);
        let (mut sx, mut sy) = (0.0, 0.0);
        for e in nl.row_split(i).0 {
            let j = nl.j[e] as usize;
            let k = p.mass[j] / (0.5 * (rhoi + p.rho[j])) * pairs.w[e];
            sx += k * (p.vx[j] - vxi);
            sy += k * (p.vy[j] - vyi);
        }
        dvx[i] = eps * sx;
        dvy[i] = eps * sy;
    }
}
