//! The paper's wall (section 3.3; Liu & Liu 2003, section 4.4.8): one row of virtual particles on
//! each wall plane, at rest, in every sum with density rho0; by default with a stress of their
//! own (pressure from rho0, viscous stress from their own velocity-gradient sums), and the
//! Monaghan (1994) repulsive force on fluid particles closer than r0:
//!
//! a_i += D ((r0/r)^n1 - (r0/r)^n2) (x_i - x_j) / r^2 for r < r0, and 0 otherwise
//! (Liu & Liu 2003, eq. 4.93; n1 = 12, n2 = 4, and the book's code uses D = 1e-2).

use super::{StressFields, Treatment, WallKind, WallModel, WallPrep, WallSetup};
use crate::error::ConfigError;
use crate::particles::Particles;
use crate::physics::stress::Stress;
use crate::terms::{RateTerm, TermCtx, TermRates, WallVelocity};
use serde::{Deserialize, Serialize};

crate::choice! {
    /// The stress a repulsive wall particle carries in the momentum sums.
    #[derive(Default)]
    pub enum RepulsiveStress {
        /// Its own: pressure from rho0, viscous stress from its own sums (it is a row).
        #[default]
        Own = "own",
        /// The fluid particle's that sees it: a zero normal gradient of stress across the wall.
        Mirror = "mirror",
    }
}

/// Parameters of the Lennard-Jones-like wall force.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Repulsion {
    /// Strength D (m^2/s^2); the book's code uses 1e-2.
    pub d: f64,
    /// Repulsive exponent n1 (12 in the book).
    pub n1: i32,
    /// Attractive exponent n2 (4 in the book).
    pub n2: i32,
    /// Cut-off r0 (m). `None`: the initial distance between the first fluid row and the wall.
    pub r0: Option<f64>,
}

impl Default for Repulsion {
    fn default() -> Self {
        Repulsion {
            d: 1e-2,
            n1: 12,
            n2: 4,
            r0: None,
        }
    }
}

/// Acceleration factor k such that a_i += k (x_i - x_j), for a pair at distance r.
#[inline(always)]
pub fn factor(r: f64, r0: f64, d: f64, n1: i32, n2: i32) -> f64 {
    if r < r0 && r > 0.0 {
        let q = r0 / r;
        d * (q.powi(n1) - q.powi(n2)) / (r * r)
    } else {
        0.0
    }
}

/// The paper's wall treatment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Repulsive {
    pub repulsion: Repulsion,
    pub stress: RepulsiveStress,
}

impl Repulsive {
    /// The cut-off in force for a layout whose nearest fluid particle is `fluid_wall` from a
    /// wall plane (m).
    pub fn r0(&self, fluid_wall: f64) -> f64 {
        self.repulsion.r0.unwrap_or(fluid_wall)
    }
}

impl Treatment for Repulsive {
    const KIND: WallKind = WallKind::Repulsive;
    type Model = RepulsiveModel;

    /// One row on each wall plane.
    fn depths(&self, _dx: f64, _reach: f64) -> Vec<f64> {
        vec![0.0]
    }

    fn walls_are_rows(&self) -> bool {
        self.stress == RepulsiveStress::Own
    }

    fn repulsion_r0(&self, fluid_wall: f64) -> Option<f64> {
        Some(self.r0(fluid_wall))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        let r = &self.repulsion;
        ConfigError::check(
            r.d.is_finite() && r.d >= 0.0,
            "wall.treatment.repulsion.d",
            r.d,
            "a finite value >= 0 m^2/s^2",
        )?;
        ConfigError::check(
            (1..=24).contains(&r.n1),
            "wall.treatment.repulsion.n1",
            r.n1,
            "1..=24",
        )?;
        ConfigError::check(
            (0..r.n1).contains(&r.n2),
            "wall.treatment.repulsion.n2",
            r.n2,
            "0..n1",
        )?;
        if let Some(r0) = r.r0 {
            ConfigError::check(
                r0.is_finite() && r0 > 0.0,
                "wall.treatment.repulsion.r0",
                r0,
                "a finite length > 0 m",
            )?;
        }
        Ok(())
    }

    fn model(&self, s: &WallSetup) -> RepulsiveModel {
        RepulsiveModel {
            own: self.stress == RepulsiveStress::Own,
            repulsion: self.repulsion,
            r0: self.r0(s.fluid_wall_distance),
            rest_pressure: s.eos.pressure(s.rho0, s.c2, s.rho0),
            rho0: s.rho0,
        }
    }
}

/// The repulsive wall during a run.
pub struct RepulsiveModel {
    own: bool,
    repulsion: Repulsion,
    r0: f64,
    rest_pressure: f64,
    rho0: f64,
}

impl WallModel for RepulsiveModel {
    fn prepare(&mut self, prep: &mut WallPrep) {
        let nf = prep.p.n_fluid;
        prep.wall_rho.fill(self.rho0);
        prep.pres[nf..].fill(self.rest_pressure);
    }

    #[inline(always)]
    fn own_velocity(&self, _: usize) -> (f64, f64) {
        (0.0, 0.0)
    }

    /// The wall particles rest, and the particle set holds their zero velocities (nothing
    /// moves a wall particle; a scene with a moving plate refuses this treatment).
    fn shows_own_velocity(&self) -> bool {
        true
    }

    /// With their own stress the walls are rows and show it (`stress`, `s_rho2`).
    fn shows_own_stress(&self) -> bool {
        self.own
    }

    #[inline(always)]
    fn stress(&self, _: &Particles, i: usize, j: usize, f: &StressFields) -> Stress {
        if self.own {
            f.stress[j]
        } else {
            f.stress[i]
        }
    }

    #[inline(always)]
    fn s_rho2(&self, _: &Particles, i: usize, j: usize, f: &StressFields) -> Stress {
        if self.own {
            f.s_rho2[j]
        } else {
            f.s_rho2[i]
        }
    }

    #[inline(always)]
    fn pressure(&self, p: &Particles, i: usize, j: usize, f: &StressFields) -> (f64, f64) {
        let k = if self.own { j } else { i };
        (f.pres[k], p.rho[k])
    }

    fn terms(&self) -> Vec<Box<dyn RateTerm>> {
        vec![Box::new(RepulsiveForce {
            repulsion: self.repulsion,
            r0: self.r0,
        })]
    }
}

impl WallVelocity for RepulsiveModel {
    #[inline(always)]
    fn velocity(&self, _: &Particles, _: usize, _: usize, _: (f64, f64)) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// The Monaghan (1994) force of the wall particles on the fluid, a rate term.
pub struct RepulsiveForce {
    pub repulsion: Repulsion,
    pub r0: f64,
}

impl RateTerm for RepulsiveForce {
    fn name(&self) -> &'static str {
        "repulsive wall force (Monaghan 1994)"
    }

    fn add(&self, ctx: &TermCtx, out: &mut TermRates) {
        let (nl, pairs) = (ctx.nl, ctx.pairs);
        let rep = &self.repulsion;
        for &i in nl.wall_rows() {
            let i = i as usize;
            let (_, walls) = nl.row_split(i);
            let (mut ax, mut ay) = (0.0, 0.0);
            for e in walls {
                let (dx, dy) = (pairs.dx[e], pairs.dy[e]);
                let k = factor((dx * dx + dy * dy).sqrt(), self.r0, rep.d, rep.n1, rep.n2);
                ax += k * dx;
                ay += k * dy;
            }
            out.ax[i] += ax;
            out.ay[i] += ay;
        }
    }
}
