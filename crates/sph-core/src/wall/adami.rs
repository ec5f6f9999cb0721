//! Adami, Hu & Adams (2012), "A generalized wall boundary condition for smoothed particle
//! hydrodynamics", J. Comput. Phys. 231, 7057: rows of fixed particles beyond each wall, filling
//! the kernel support, that take their state from the fluid around them every step:
//!
//! - pressure (their eq. 27): p_w = (sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf)
//!   / sum_f W_wf, over the fluid neighbours f, with r_wf = x_w - x_f, g the body force
//!   (F along x here) and a_w = 0 for walls at rest; the body-force term makes the extrapolation
//!   exact for a pressure field in equilibrium with g (as PySPH's `SolidWallPressureBC`, with
//!   gx = F in its Poiseuille example). In this flow the pressure is uniform and F is balanced by
//!   the wall shear, so the term cancels only where a wall particle's fluid neighbours are
//!   symmetric in x (the lattice); on a disordered layout it adds rho F times their weighted
//!   mean x offset, of order rho F dx, to the wall pressure;
//! - density (eq. 28): the equation of state inverted at p_w;
//! - no-slip velocity (eq. 22-23): u_w = 2 u_wall - sum_f v_f W_wf / sum_f W_wf, with
//!   u_wall = 0 on a plate at rest and (V0, 0) on Couette flow's moving one; a fluid particle sees this velocity in every sum of pass 1 (velocity gradient
//!   and continuity), as PySPH's `SolidWallNoSlipBC` and `ContinuitySolid` do.
//!
//! In the stress form of eq. 14 the wall particles are rows: their viscous stress comes from
//! their own velocity-gradient sums over the ghost and fluid velocities, their pressure is p_w.
//! A wall particle with no fluid neighbour keeps rho0 and the rest pressure and is at rest.

use super::{filled_rows, StressFields, Treatment, WallKind, WallModel, WallPrep, WallSetup};
use crate::error::ConfigError;
use crate::particles::{Particles, Side};
use crate::physics::eos::Eos;
use crate::physics::stress::Stress;
use crate::terms::WallVelocity;
use serde::{Deserialize, Serialize};

/// Adami et al.'s generalised wall.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Adami {
    /// Rows per wall; `None`: enough to fill the kernel support.
    pub rows: Option<usize>,
}

impl Treatment for Adami {
    const KIND: WallKind = WallKind::Adami;
    type Model = AdamiModel;

    /// Rows at (k + 1/2) dx beyond each wall plane, as many as fill the kernel's reach.
    fn depths(&self, dx: f64, reach: f64) -> Vec<f64> {
        filled_rows(self.rows, dx, reach)
    }

    fn walls_are_rows(&self) -> bool {
        true
    }

    fn validate(&self) -> Result<(), ConfigError> {
        if let Some(rows) = self.rows {
            ConfigError::check(
                (1..=16).contains(&rows),
                "wall.treatment.rows",
                rows,
                "1..=16",
            )?;
        }
        Ok(())
    }

    fn model(&self, s: &WallSetup) -> AdamiModel {
        AdamiModel {
            n_fluid: s.n_fluid,
            ghost: vec![(0.0, 0.0); s.n_wall],
            body_force: s.body_force,
            top_velocity: s.top_velocity,
            eos: s.eos,
            c2: s.c2,
            rho0: s.rho0,
        }
    }
}

/// The generalised wall during a run: its ghost velocities.
pub struct AdamiModel {
    n_fluid: usize,
    /// u_w of every wall particle (m/s).
    ghost: Vec<(f64, f64)>,
    body_force: f64,
    /// The upper plate's velocity along x (m/s).
    top_velocity: f64,
    eos: Eos,
    c2: f64,
    rho0: f64,
}

impl WallModel for AdamiModel {
    fn reads_kernel_values(&self) -> bool {
        true // eq. 27-28 weight the fluid neighbours by W
    }
    fn prepare(&mut self, prep: &mut WallPrep) {
        let (p, nl, pairs) = (prep.p, prep.nl, prep.pairs);
        let nf = self.n_fluid;
        let g = self.body_force;
        for (k, ghost) in self.ghost.iter_mut().enumerate() {
            let w = nf + k;
            let (fluid, _) = nl.row_split(w);
            let (mut sw, mut su, mut sv, mut sp) = (0.0, 0.0, 0.0, 0.0);
            for e in fluid {
                let f = nl.j[e] as usize;
                let wk = pairs.w[e];
                sw += wk;
                su += p.vx[f] * wk;
                sv += p.vy[f] * wk;
                // eq. 27: p_f + rho_f g . r_wf, with g = (F, 0) and r_wf = x_w - x_f.
                sp += (prep.pres[f] + p.rho[f] * g * pairs.dx[e]) * wk;
            }
            let (pw, rho) = if sw > 0.0 {
                *ghost = (-su / sw, -sv / sw); // eq. 23 with u_wall = 0
                if self.top_velocity != 0.0 && p.side[w] == Some(Side::Top) {
                    ghost.0 += 2.0 * self.top_velocity; // eq. 23: 2 u_wall - the fluid's
                }
                let pw = sp / sw;
                (pw, self.eos.density(pw, self.c2, self.rho0)) // eq. 28
            } else {
                *ghost = (0.0, 0.0);
                (self.eos.pressure(self.rho0, self.c2, self.rho0), self.rho0)
            };
            prep.pres[w] = pw;
            prep.wall_rho[k] = rho;
        }
    }

    #[inline(always)]
    fn own_velocity(&self, i: usize) -> (f64, f64) {
        self.ghost[i - self.n_fluid]
    }

    #[inline(always)]
    fn stress(&self, _: &Particles, _: usize, j: usize, f: &StressFields) -> Stress {
        f.stress[j]
    }

    #[inline(always)]
    fn s_rho2(&self, _: &Particles, _: usize, j: usize, f: &StressFields) -> Stress {
        f.s_rho2[j]
    }

    /// The extrapolated pressure and density (eq. 27-28).
    #[inline(always)]
    fn pressure(&self, p: &Particles, _: usize, j: usize, f: &StressFields) -> (f64, f64) {
        (f.pres[j], p.rho[j])
    }
}

impl WallVelocity for AdamiModel {
    #[inline(always)]
    fn velocity(&self, _: &Particles, _: usize, j: usize, _: (f64, f64)) -> (f64, f64) {
        self.ghost[j - self.n_fluid]
    }
}
