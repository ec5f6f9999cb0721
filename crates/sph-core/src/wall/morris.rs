//! Morris, Fox & Zhu (1997), section 3.3: rows of fixed boundary particles beyond each wall,
//! enough to fill the kernel support. Seen from fluid particle i at distance d_i from the wall,
//! boundary particle j at depth d_j carries the extrapolated velocity v_j = -(d_j / d_i) v_i,
//! i.e. v_i - v_j = beta v_i with beta = min(beta_max, 1 + d_j / d_i) (Morris eq. 27-28), so the
//! velocity vanishes on the wall plane. A moving plate (Couette flow's upper one, at V_w)
//! extrapolates the velocity relative to it: v_j = V_w - (d_j / d_i) (v_i - V_w), so that the
//! fluid meets V_w on the wall plane.
//!
//! In the stress form of the momentum equation (paper eq. 14) a boundary particle also needs a
//! stress: by default the stress of that same extrapolated velocity field
//! ([`MorrisStress::Extrapolated`]), with particle i's pressure and density, which completes the
//! truncated kernel sums without a separate repulsive force. [`MorrisStress::Mirror`]
//! (sigma_j = sigma_i) is the zero-gradient alternative; it halves the shear-stress gradient the
//! first rows see. The boundary particles are not rows: what they show depends on who looks.

use super::{filled_rows, StressFields, Treatment, WallKind, WallModel, WallPrep, WallSetup};
use crate::error::ConfigError;
use crate::particles::{Particles, Side};
use crate::physics::stress::{newtonian, Stress, VelocityGradient};
use crate::terms::WallVelocity;
use serde::{Deserialize, Serialize};

crate::choice! {
    /// The stress a Morris boundary particle shows fluid particle i.
    #[derive(Default)]
    pub enum MorrisStress {
        /// The stress of the extrapolated velocity field, with p_i.
        #[default]
        Extrapolated = "extrapolated",
        /// sigma_i itself.
        Mirror = "mirror",
    }
}

/// Morris et al.'s boundary particles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Morris {
    /// Rows per wall; `None`: enough to fill the kernel support.
    pub rows: Option<usize>,
    /// Morris's cap on 1 + d_j / d_i.
    pub beta_max: f64,
    pub stress: MorrisStress,
}

impl Default for Morris {
    fn default() -> Self {
        Morris {
            rows: None,
            beta_max: 1.5,
            stress: MorrisStress::Extrapolated,
        }
    }
}

impl Treatment for Morris {
    const KIND: WallKind = WallKind::Morris;
    type Model = MorrisModel;

    /// Rows at (k + 1/2) dx beyond each wall plane, as many as fill the kernel's reach.
    fn depths(&self, dx: f64, reach: f64) -> Vec<f64> {
        filled_rows(self.rows, dx, reach)
    }

    fn walls_are_rows(&self) -> bool {
        false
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
        ConfigError::check(
            self.beta_max.is_finite() && (1.0..=10.0).contains(&self.beta_max),
            "wall.treatment.beta_max",
            self.beta_max,
            "1..=10",
        )
    }

    fn model(&self, s: &WallSetup) -> MorrisModel {
        MorrisModel {
            beta_max: self.beta_max,
            mirror: self.stress == MorrisStress::Mirror,
            gap: s.gap,
            mu: s.mu,
            rho0: s.rho0,
            rest_pressure: s.eos.pressure(s.rho0, s.c2, s.rho0),
            top_velocity: s.top_velocity,
        }
    }
}

/// Morris's boundary during a run.
pub struct MorrisModel {
    beta_max: f64,
    mirror: bool,
    gap: f64,
    mu: f64,
    rho0: f64,
    rest_pressure: f64,
    /// The upper plate's velocity along x (m/s).
    top_velocity: f64,
}

impl MorrisModel {
    /// The velocity along x of the plate boundary particle j belongs to.
    #[inline(always)]
    fn plate_velocity(&self, p: &Particles, j: usize) -> f64 {
        match p.side[j] {
            Some(Side::Bottom) => 0.0,
            _ => self.top_velocity,
        }
    }

    /// beta for fluid particle i and boundary particle j, the distance d_i + d_j, and the sign
    /// of the wall normal into the fluid (+1 bottom, -1 top).
    #[inline(always)]
    pub fn beta(&self, p: &Particles, i: usize, j: usize) -> (f64, f64, f64) {
        let (di, sign) = match p.side[j] {
            Some(Side::Bottom) => (p.y[i], 1.0),
            _ => (self.gap - p.y[i], -1.0),
        };
        let dj = p.wall_depth[j];
        let beta = if di > 0.0 {
            (1.0 + dj / di).min(self.beta_max)
        } else {
            self.beta_max
        };
        (beta, di.max(0.0) + dj, sign)
    }

    /// The stress of the extrapolated velocity field seen from fluid particle i: the straight
    /// line through v_i at d_i and v_j = V_w + (1 - beta) (v_i - V_w) at depth d_j (V_w the
    /// plate's velocity, 0 at rest), whose only gradient is dv/dn = beta (v_i - V_w) / (d_i + d_j)
    /// along the wall normal; pressure p_i.
    #[inline(always)]
    fn ghost(&self, p: &Particles, i: usize, j: usize, f: &StressFields) -> Stress {
        if self.mirror {
            return f.stress[i];
        }
        let (beta, span, sign) = self.beta(p, i, j);
        let k = if span > 0.0 { sign * beta / span } else { 0.0 };
        let g = VelocityGradient {
            dvx_dx: 0.0,
            dvx_dy: k * (p.vx[i] - self.plate_velocity(p, j)),
            dvy_dx: 0.0,
            dvy_dy: k * p.vy[i],
        };
        newtonian(&g, f.pres[i], self.mu)
    }
}

impl WallModel for MorrisModel {
    fn prepare(&mut self, prep: &mut WallPrep) {
        let nf = prep.p.n_fluid;
        prep.wall_rho.fill(self.rho0);
        prep.pres[nf..].fill(self.rest_pressure);
    }

    #[inline(always)]
    fn own_velocity(&self, _: usize) -> (f64, f64) {
        (0.0, 0.0)
    }

    #[inline(always)]
    fn stress(&self, p: &Particles, i: usize, j: usize, f: &StressFields) -> Stress {
        self.ghost(p, i, j, f)
    }

    /// Ghosts take particle i's density.
    #[inline(always)]
    fn s_rho2(&self, p: &Particles, i: usize, j: usize, f: &StressFields) -> Stress {
        if self.mirror {
            return f.s_rho2[i];
        }
        let r = p.rho[i];
        self.ghost(p, i, j, f).scaled(1.0 / (r * r))
    }

    /// Ghosts take particle i's pressure and density, in either stress.
    #[inline(always)]
    fn pressure(&self, p: &Particles, i: usize, _: usize, f: &StressFields) -> (f64, f64) {
        (f.pres[i], p.rho[i])
    }
}

impl WallVelocity for MorrisModel {
    #[inline(always)]
    fn velocity(&self, p: &Particles, i: usize, j: usize, vi: (f64, f64)) -> (f64, f64) {
        if i >= p.n_fluid {
            return (0.0, 0.0);
        }
        let (beta, _, _) = self.beta(p, i, j);
        let vw = self.plate_velocity(p, j);
        if vw == 0.0 {
            // A plate at rest: the same bits as the form without it.
            return ((1.0 - beta) * vi.0, (1.0 - beta) * vi.1);
        }
        (vw + (1.0 - beta) * (vi.0 - vw), (1.0 - beta) * vi.1)
    }
}
