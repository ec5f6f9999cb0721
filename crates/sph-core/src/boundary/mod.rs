//! Wall treatments: how the plates at y = 0 and y = l enter the sums.
//!
//! - [`WallTreatment::Repulsive`], the paper's (section 3.3, PAPER.md note 3): one row of
//!   virtual particles on each wall plane, at rest, in every sum with density rho0 and a stress
//!   from their own sums; plus the Monaghan (1994) repulsive force on fluid particles closer
//!   than r0.
//! - [`WallTreatment::Morris`], Morris, Fox & Zhu (1997): rows of fixed boundary particles
//!   beyond each wall, enough to fill the kernel support. Seen from fluid particle i at distance
//!   d_i from the wall, boundary particle j at depth d_j carries the extrapolated velocity
//!   v_j = -(d_j / d_i) v_i, i.e. v_i - v_j = beta v_i with beta = min(beta_max, 1 + d_j / d_i)
//!   (Morris eq. 27-28), so the velocity vanishes on the wall plane. In the stress form of the
//!   momentum equation (eq. 14) a boundary particle also needs a stress: by default the stress
//!   of that same extrapolated velocity field ([`WallStress::Extrapolated`]), with particle i's
//!   pressure and density, which completes the truncated kernel sums without a separate
//!   repulsive force. [`WallStress::Mirror`] (sigma_j = sigma_i) is the zero-gradient
//!   alternative; it halves the shear-stress gradient the first rows see.

use crate::particles::{Particles, Side};
use crate::physics::wall_force::Repulsion;
use crate::scene::Poiseuille;
use serde::{Deserialize, Serialize};

/// Which wall treatment a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum WallTreatment {
    /// The paper's: one row of repulsive virtual particles per wall.
    #[default]
    Repulsive,
    /// Morris et al. (1997): fixed boundary particles with extrapolated velocities.
    Morris,
}

impl WallTreatment {
    pub fn name(self) -> &'static str {
        match self {
            WallTreatment::Repulsive => "repulsive",
            WallTreatment::Morris => "morris",
        }
    }

    /// The wall stress model this treatment uses unless told otherwise.
    pub fn default_stress(self) -> WallStress {
        match self {
            WallTreatment::Repulsive => WallStress::Own,
            WallTreatment::Morris => WallStress::Extrapolated,
        }
    }
}

/// What stress a wall particle carries in the momentum sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallStress {
    /// Its own: pressure from rho0, viscous stress from its own velocity-gradient sums.
    Own,
    /// The fluid particle's that sees it (sigma_j / rho_j^2 = sigma_i / rho_i^2): a zero normal
    /// gradient of stress across the wall.
    Mirror,
    /// The stress of the extrapolated (ghost) velocity field seen from fluid particle i: the
    /// straight line through v_i at d_i and v_j = (1 - beta) v_i at depth d_j, whose only
    /// gradient is d v / d n = beta v_i / (d_i + d_j) along the wall normal; pressure p_i.
    Extrapolated,
}

/// Wall parameters; every open choice of the paper is a field.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallConfig {
    pub treatment: WallTreatment,
    /// x offset of the wall particles against the fluid columns, in units of dx
    /// (0 = in line with the columns, 0.5 = between them). Not given by the paper.
    pub x_offset: f64,
    /// Wall-particle spacing along the wall, in units of dx (1 = 20 particles per wall).
    pub spacing: f64,
    /// Rows per wall for [`WallTreatment::Morris`]; `None`: enough to fill the kernel support.
    pub rows: Option<usize>,
    /// Morris's cap on 1 + d_j / d_i.
    pub beta_max: f64,
    /// The repulsive force of [`WallTreatment::Repulsive`].
    pub repulsion: Repulsion,
    /// Wall stress model; `None`: the treatment's default (repulsive: own, Morris: extrapolated).
    pub stress: Option<WallStress>,
}

impl Default for WallConfig {
    fn default() -> Self {
        WallConfig {
            treatment: WallTreatment::Repulsive,
            x_offset: 0.0,
            spacing: 1.0,
            rows: None,
            beta_max: 1.5,
            repulsion: Repulsion::default(),
            stress: None,
        }
    }
}

impl WallConfig {
    /// The wall stress model in force.
    pub fn stress_model(&self) -> WallStress {
        self.stress.unwrap_or(self.treatment.default_stress())
    }

    /// Do wall particles carry the stress of their own sums?
    pub fn own_stress(&self) -> bool {
        self.stress_model() == WallStress::Own
    }

    /// The number of rows per wall this config produces, for a kernel reach `reach` (m).
    pub fn row_count(&self, dx: f64, reach: f64) -> usize {
        match self.treatment {
            WallTreatment::Repulsive => 1,
            WallTreatment::Morris => self.rows.unwrap_or_else(|| {
                // Rows at depth (k + 1/2) dx must cover every point within `reach` of the
                // fluid, which comes no closer to the wall than the wall plane itself.
                (reach / dx).ceil().max(1.0) as usize
            }),
        }
    }

    /// Depth of row k beyond the wall plane (m).
    fn row_depth(&self, k: usize, dx: f64) -> f64 {
        match self.treatment {
            WallTreatment::Repulsive => 0.0,
            WallTreatment::Morris => (k as f64 + 0.5) * dx,
        }
    }

    /// Append the wall particles of both plates to `p`.
    pub fn build(&self, scene: &Poiseuille, p: &mut Particles, h: f64, reach: f64) {
        let dx = scene.dx();
        let spacing = self.spacing * dx;
        let n_along = (scene.width / spacing).round().max(1.0) as usize;
        let spacing = scene.width / n_along as f64;
        let mass = scene.rho0 * spacing * dx;
        for side in [Side::Bottom, Side::Top] {
            for k in 0..self.row_count(dx, reach) {
                let depth = self.row_depth(k, dx);
                let y = match side {
                    Side::Bottom => -depth,
                    Side::Top => scene.gap + depth,
                };
                for c in 0..n_along {
                    let x = ((c as f64 + 0.5 + self.x_offset) * spacing).rem_euclid(scene.width);
                    p.push(x, y, scene.rho0, mass, h, Some((side, depth)));
                }
            }
        }
    }
}
