//! Linear stability of the semi-discrete scheme at a frozen particle configuration: the
//! Jacobian of the rates (dv/dt, drho/dt) with respect to the state (v_x, v_y, rho) of the fluid
//! particles, positions held fixed. A consistent but non-symmetric operator (FPM's gradient of a
//! gradient, eq. 22 applied twice) need not be dissipative on a disordered cloud: an eigenvalue
//! with a positive real part is a mode that grows in physical time, whatever dt.
//!
//! The eigenvalues are left to the caller (a dense eigensolver; `sphx spectrum` uses faer).

use crate::config::{ConfigError, DensityModel};
use crate::system::System;

/// The Jacobian, column-major, 3N x 3N for N fluid particles: state order v_x (N), v_y (N),
/// rho (N). Central differences with steps `dv` (m/s) and `drho` (kg/m^3); the viscous and
/// pressure terms are linear in the state up to the 1/rho factors, so the differences are
/// exact to rounding for v and second-order for rho.
///
/// Densities must be a state variable (the continuity equation): with density summation they
/// follow the positions and the probe would see no density columns; `ConfigError` then.
/// The system comes back with its state, counters and correction diagnostics as they were.
pub fn jacobian(sys: &mut System, dv: f64, drho: f64) -> Result<(usize, Vec<f64>), ConfigError> {
    if sys.cfg.density != DensityModel::Continuity {
        return Err(ConfigError {
            field: "density",
            value: sys.cfg.density.name().to_string(),
            allowed: "continuity (a linearisation in rho needs rho as a state)",
        });
    }
    let saved = sys.counters;
    // Positions are frozen: the kernel values once, then rates only.
    sys.refresh_pairs();
    let nf = sys.p.n_fluid;
    let n = 3 * nf;
    let mut jac = vec![0.0; n * n];
    for k in 0..n {
        let (field, i, step) = match k / nf {
            0 => (0, k, dv),
            1 => (1, k - nf, dv),
            _ => (2, k - 2 * nf, drho),
        };
        let eval = |delta: f64, sys: &mut System| {
            let slot = match field {
                0 => &mut sys.p.vx[i],
                1 => &mut sys.p.vy[i],
                _ => &mut sys.p.rho[i],
            };
            let saved = *slot;
            *slot = saved + delta;
            let r = sys.rates_at_frozen_pairs();
            let slot = match field {
                0 => &mut sys.p.vx[i],
                1 => &mut sys.p.vy[i],
                _ => &mut sys.p.rho[i],
            };
            *slot = saved;
            r
        };
        let plus = eval(step, sys);
        let minus = eval(-step, sys);
        let col = &mut jac[k * n..(k + 1) * n];
        for r in 0..nf {
            col[r] = (plus.0[r] - minus.0[r]) / (2.0 * step);
            col[nf + r] = (plus.1[r] - minus.1[r]) / (2.0 * step);
            col[2 * nf + r] = (plus.2[r] - minus.2[r]) / (2.0 * step);
        }
    }
    sys.counters = saved;
    // The last evaluation's diagnostics (conditioning, fallbacks) are those of the state.
    sys.rates_at_frozen_pairs();
    sys.counters = saved;
    Ok((n, jac))
}
