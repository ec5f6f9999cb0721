//! Wall treatments: how the plates at y = 0 and y = l enter the sums. One module per treatment
//! holds everything of it: where its particles sit, the velocity and stress a fluid particle
//! sees of them, what they take from the fluid each step, and any extra force.
//!
//! - [`repulsive`], the paper's (section 3.3): one row of virtual particles on each wall plane,
//!   at rest, with their own stress, plus the Monaghan (1994) repulsive force.
//! - [`morris`], Morris, Fox & Zhu (1997): rows of fixed particles beyond each wall whose
//!   velocity, seen from a fluid particle, is the linear extrapolation that vanishes on the wall.
//! - [`adami`], Adami, Hu & Adams (2012): the generalised wall boundary condition; rows beyond the
//!   wall that take a pressure and a no-slip velocity from the fluid around them every step.
//!
//! A new treatment is a file here with its parameters (a [`Treatment`]) and its [`WallModel`],
//! a line in the table of `walls!` and its name in [`WallKind`]. A scene without walls runs
//! [`NoWalls`], whatever the configuration's `wall` says (which must then be the default).

pub mod adami;
pub mod morris;
pub mod repulsive;

use crate::error::ConfigError;
use crate::neighbours::NeighbourList;
use crate::pairs::Pairs;
use crate::particles::{Particles, Side};
use crate::physics::eos::Eos;
use crate::physics::stress::Stress;
use crate::scene::Scene;
use crate::terms::{RateTerm, WallVelocity};
use serde::{Deserialize, Serialize};

pub use adami::Adami;
pub use morris::{Morris, MorrisStress};
pub use repulsive::{Repulsion, Repulsive, RepulsiveStress};

crate::choice! {
    /// Which wall treatment a run uses (the command line's `--wall`).
    #[derive(Default)]
    pub enum WallKind {
        /// The paper's: one row of repulsive virtual particles per wall.
        #[default]
        Repulsive = "repulsive",
        /// Morris et al. (1997): fixed rows with extrapolated velocity.
        Morris = "morris",
        /// Adami, Hu & Adams (2012): generalised wall boundary condition.
        Adami = "adami",
    }
}

/// A wall treatment's parameters, as a run's configuration holds them: its rows, its
/// validation and the model it runs. A new treatment implements this in its own file and takes
/// one line in the table of [`walls!`] below (and its name in [`WallKind`]).
pub trait Treatment: Copy + Default {
    /// Its name in files and on the command line.
    const KIND: WallKind;
    /// The model it runs, what the fluid sees of it each step.
    type Model: WallModel;
    /// Depths of its rows of particles beyond each wall plane (m), for lattice spacing dx and
    /// a kernel reach (support times the largest h) of `reach`.
    fn depths(&self, dx: f64, reach: f64) -> Vec<f64>;
    /// Do its particles gather sums of their own (are they rows of the neighbour list)?
    fn walls_are_rows(&self) -> bool;
    /// Check its own parameters; the error names the field and its allowed range.
    fn validate(&self) -> Result<(), ConfigError>;
    /// Its model for one run.
    fn model(&self, setup: &WallSetup) -> Self::Model;
    /// The cut-off of a repulsive force (m), for a layout whose nearest fluid particle is
    /// `fluid_wall` from a wall plane; `None` for a treatment without one.
    fn repulsion_r0(&self, _fluid_wall: f64) -> Option<f64> {
        None
    }
}

/// The treatments: each line a variant of [`WallTreatment`] holding the parameters of its
/// [`Treatment`], and every dispatch over them (`of`, `kind`, `depths`, `walls_are_rows`,
/// `validate`, `repulsion_r0`, `visit`) generated from the one table.
macro_rules! walls {
    ($($variant:ident($params:ty)),* $(,)?) => {
        /// A wall treatment with its own parameters (in files: `kind = "repulsive"` and its
        /// fields).
        #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "kind", rename_all = "kebab-case")]
        pub enum WallTreatment {
            $($variant($params)),*
        }

        impl WallTreatment {
            /// The treatment of this kind with its default parameters.
            pub fn of(kind: WallKind) -> Self {
                match kind {
                    $(WallKind::$variant => WallTreatment::$variant(<$params>::default())),*
                }
            }

            pub fn kind(&self) -> WallKind {
                match self {
                    $(WallTreatment::$variant(_) => <$params as Treatment>::KIND),*
                }
            }

            /// See [`Treatment::depths`].
            pub fn depths(&self, dx: f64, reach: f64) -> Vec<f64> {
                match self {
                    $(WallTreatment::$variant(t) => t.depths(dx, reach)),*
                }
            }

            /// See [`Treatment::walls_are_rows`].
            pub fn walls_are_rows(&self) -> bool {
                match self {
                    $(WallTreatment::$variant(t) => t.walls_are_rows()),*
                }
            }

            /// See [`Treatment::validate`].
            pub fn validate(&self) -> Result<(), ConfigError> {
                match self {
                    $(WallTreatment::$variant(t) => t.validate()),*
                }
            }

            /// See [`Treatment::repulsion_r0`].
            pub fn repulsion_r0(&self, fluid_wall: f64) -> Option<f64> {
                match self {
                    $(WallTreatment::$variant(t) => t.repulsion_r0(fluid_wall)),*
                }
            }

            /// Call `v` with the treatment's [`WallModel`] as a type: the one place a wall
            /// choice becomes code.
            pub fn visit<V: WallVisitor>(&self, setup: &WallSetup, v: V) -> V::Output {
                match self {
                    $(WallTreatment::$variant(t) => v.visit(t.model(setup))),*
                }
            }
        }
    };
}

walls! {
    Repulsive(Repulsive),
    Morris(Morris),
    Adami(Adami),
}

impl Default for WallTreatment {
    fn default() -> Self {
        WallTreatment::Repulsive(Repulsive::default())
    }
}

impl WallTreatment {
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }
}

/// Rows at depths (k + 1/2) dx, enough to cover every point within `reach` of the fluid (which
/// comes no closer to the wall than the wall plane itself), or `rows` of them.
pub(crate) fn filled_rows(rows: Option<usize>, dx: f64, reach: f64) -> Vec<f64> {
    let n = rows.unwrap_or_else(|| (reach / dx).ceil().max(1.0) as usize);
    (0..n).map(|k| (k as f64 + 0.5) * dx).collect()
}

/// Wall geometry and treatment; every open choice of the paper is a field.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallConfig {
    pub treatment: WallTreatment,
    /// x offset of the wall particles against the fluid columns, in units of dx
    /// (0 = in line with the columns, 0.5 = between them). Not given by the paper.
    pub x_offset: f64,
    /// Wall-particle spacing along the wall, in units of dx (1 = 20 particles per wall).
    pub spacing: f64,
}

impl Default for WallConfig {
    fn default() -> Self {
        WallConfig {
            treatment: WallTreatment::default(),
            x_offset: 0.0,
            spacing: 1.0,
        }
    }
}

impl WallConfig {
    /// The configuration with another treatment (its defaults), keeping the geometry.
    pub fn with_kind(self, kind: WallKind) -> Self {
        WallConfig {
            treatment: WallTreatment::of(kind),
            ..self
        }
    }

    /// Append the wall particles of both plates to `p`, with smoothing length `h`, for a
    /// kernel reach `reach` (m).
    pub fn build(&self, scene: &Scene, p: &mut Particles, h: f64, reach: f64) {
        let dx = scene.dx();
        let n_along = (scene.width / (self.spacing * dx)).round().max(1.0) as usize;
        let spacing = scene.width / n_along as f64;
        let mass = scene.rho0 * spacing * dx;
        let depths = self.treatment.depths(dx, reach);
        for side in [Side::Bottom, Side::Top] {
            for &depth in &depths {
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

/// What a wall model needs to know of the run when it is made.
#[derive(Clone, Copy, Debug)]
pub struct WallSetup {
    /// Plate gap l (m).
    pub gap: f64,
    /// Dynamic viscosity of the stress the wall shows (Pa s; 0 when the viscous term is a
    /// separate Laplacian).
    pub mu: f64,
    pub rho0: f64,
    /// Body force along x (m/s^2).
    pub body_force: f64,
    /// The upper plate's velocity along x (m/s; Couette flow's V0, else 0); the lower plate is
    /// at rest.
    pub top_velocity: f64,
    pub eos: Eos,
    /// Sound speed squared (m^2/s^2).
    pub c2: f64,
    /// Index of the first wall particle.
    pub n_fluid: usize,
    /// Number of wall particles.
    pub n_wall: usize,
    /// The smallest initial distance from a fluid particle to a wall plane (m).
    pub fluid_wall_distance: f64,
}

/// The per-particle stress of the current step: sigma, sigma / rho^2 and the pressure, over all
/// particles (the wall slots hold what walls that are rows computed for themselves).
pub struct StressFields<'a> {
    pub stress: &'a [Stress],
    pub s_rho2: &'a [Stress],
    pub pres: &'a [f64],
}

/// What a wall model may read and set before pass 1 of a step: the fluid's state and pressure
/// are current (the pressure from the equation of state, or imposed by a test); `wall_rho` and
/// the wall slots of `pres` are the wall's to fill.
pub struct WallPrep<'a> {
    pub p: &'a Particles,
    pub nl: &'a NeighbourList,
    pub pairs: &'a Pairs,
    /// Density of the wall particles (kg/m^3), indexed from 0 = the first wall particle.
    pub wall_rho: &'a mut [f64],
    /// Pressure of every particle (Pa): the fluid's from the equation of state.
    pub pres: &'a mut [f64],
}

/// A wall treatment as the solver sees it. Monomorphised in the pass loops; the optional rate
/// terms see it as `dyn WallModel`.
pub trait WallModel: WallVelocity + Send + Sync + 'static {
    /// Are there wall particles at all? `false` for [`NoWalls`] only: a constant of the type,
    /// so the passes monomorphised over it compile without their wall branches.
    #[inline(always)]
    fn present() -> bool
    where
        Self: Sized,
    {
        true
    }
    /// Before pass 1: set the wall particles' density and pressure (and any state of the
    /// model's own) from the fluid.
    fn prepare(&mut self, prep: &mut WallPrep);
    /// Does `prepare` read the kernel values W of the pair data? (Without them the pair pass
    /// skips W.)
    fn reads_kernel_values(&self) -> bool {
        false
    }
    // The velocity of wall particle j as row i sees it: the supertrait [`WallVelocity`], which
    // the rate terms read.
    /// Velocity of wall particle i when it is a row itself.
    fn own_velocity(&self, i: usize) -> (f64, f64);
    /// Does every wall particle show every row the velocity the particle set holds for it?
    /// Then pass 1 reads the walls' velocities from its packed records, as the fluid's.
    fn shows_own_velocity(&self) -> bool {
        false
    }
    /// Is every wall particle a row that shows every fluid row its own sigma and
    /// sigma / rho^2? Then pass 2 reads them, with the walls' masses and volumes, from its
    /// packed records, as the fluid's.
    fn shows_own_stress(&self) -> bool {
        false
    }
    /// sigma_j of wall particle j as fluid row i sees it.
    fn stress(&self, p: &Particles, i: usize, j: usize, f: &StressFields) -> Stress;
    /// sigma_j / rho_j^2 of wall particle j as fluid row i sees it (eq. 14's form).
    fn s_rho2(&self, p: &Particles, i: usize, j: usize, f: &StressFields) -> Stress;
    /// (p_j, rho_j) of wall particle j as fluid row i sees it: the pressure within
    /// [`WallModel::stress`] and the density within [`WallModel::s_rho2`].
    fn pressure(&self, p: &Particles, i: usize, j: usize, f: &StressFields) -> (f64, f64);
    /// Extra rate terms the treatment brings (the repulsive force).
    fn terms(&self) -> Vec<Box<dyn RateTerm>> {
        Vec::new()
    }
}

/// Something generic over the wall model: [`WallTreatment::visit`] calls it.
pub trait WallVisitor {
    type Output;
    fn visit<W: WallModel>(self, wall: W) -> Self::Output;
}

/// The wall model of a scene without walls (periodic in y): no particles, no state, no terms.
/// Its passes are compiled with [`WallModel::present`] false, so no wall code runs in them.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoWalls;

impl WallVelocity for NoWalls {
    fn velocity(&self, _: &Particles, i: usize, j: usize, _: (f64, f64)) -> (f64, f64) {
        unreachable!("row {i} lists particle {j} as a wall in a scene without walls")
    }
}

impl WallModel for NoWalls {
    #[inline(always)]
    fn present() -> bool {
        false
    }

    fn prepare(&mut self, _: &mut WallPrep) {}

    fn own_velocity(&self, i: usize) -> (f64, f64) {
        unreachable!("row {i} is a wall row in a scene without walls")
    }

    fn stress(&self, _: &Particles, i: usize, j: usize, _: &StressFields) -> Stress {
        unreachable!("row {i} lists particle {j} as a wall in a scene without walls")
    }

    fn s_rho2(&self, _: &Particles, i: usize, j: usize, _: &StressFields) -> Stress {
        unreachable!("row {i} lists particle {j} as a wall in a scene without walls")
    }

    fn pressure(&self, _: &Particles, i: usize, j: usize, _: &StressFields) -> (f64, f64) {
        unreachable!("row {i} lists particle {j} as a wall in a scene without walls")
    }
}
