//! Optional physics, off by default (the paper's method has none of it). Each piece is one
//! field of [`crate::RunConfig`] whose type implements [`Optional`]: its parameters with their
//! validation and their words, and what it adds to a run. [`crate::RunConfig::optional`] lists
//! them, and that list is where the configuration's validation, [`crate::System::new`] (which
//! installs each into the step), the command line's named options and the reports' descriptions
//! all take them from. A piece adds one or more of:
//!
//! - a **rate term** (`RateTerm`), added to the density rates or the accelerations after pass 2,
//!   from the step's pair data, in gather form: [`morris_viscosity`], Morris, Fox & Zhu (1997)
//!   Laplacian viscous term (which replaces eq. 14's viscous stress when chosen);
//!   [`density_diffusion`], delta-SPH density diffusion (Molteni & Colagrossi 2009);
//! - a **velocity correction of the position update** (`PositionVelocity`): [`xsph`], Monaghan's
//!   (1989) XSPH; [`transport_velocity`], Adami, Hu & Adams's (2013) transport velocity (with
//!   its extra stress, a rate term);
//! - a **form of a pass** (a flag of `Plan`): [`pressure_gradient`], the corrected schemes'
//!   pressure gradient in Monaghan's (1992) conservative form;
//! - a **post-step** (`PostStep`), after the time update and its health check: [`shifting`], Xu
//!   et al. (2009) particle shifting.
//!
//! The repulsive wall force is a rate term too, but it belongs to its wall
//! ([`crate::wall::repulsive::RepulsiveForce`]). A new piece is a file here and its field in
//! `RunConfig` with its entry in `optional()`; neither `rates` nor `advance` has a branch for it.

pub mod density_diffusion;
pub mod morris_viscosity;
pub mod pressure_gradient;
pub mod shifting;
pub mod transport_velocity;
pub mod xsph;

use crate::neighbours::NeighbourList;
use crate::pairs::Pairs;
use crate::particles::Particles;

use crate::domain::Domain;
use crate::error::ConfigError;
use crate::integrate::leapfrog::HalfStep;
use crate::physics::stress::VelocityGradient;

pub use density_diffusion::{DensityDiffusion, DensityDiffusionTerm};
pub use morris_viscosity::{MorrisViscosity, Viscosity};
pub use pressure_gradient::PressureGradient;
pub use shifting::Shifting;
pub use transport_velocity::TransportVelocity;
pub use xsph::Xsph;

/// What a term reads.
pub struct TermCtx<'a> {
    pub p: &'a Particles,
    pub nl: &'a NeighbourList,
    pub pairs: &'a Pairs,
    /// V = m / rho of every particle.
    pub vol: &'a [f64],
    /// What the walls show (velocities), for terms that sum over wall neighbours.
    pub wall: &'a dyn WallVelocity,
}

/// What a term sees of the walls: the velocity of wall particle j as row i, moving with `vi`,
/// sees it (each wall treatment's own, [`crate::wall`]).
pub trait WallVelocity: Send + Sync {
    fn velocity(&self, p: &Particles, i: usize, j: usize, vi: (f64, f64)) -> (f64, f64);
}

/// The fluid's rates a term adds to.
pub struct TermRates<'a> {
    pub drho: &'a mut [f64],
    pub ax: &'a mut [f64],
    pub ay: &'a mut [f64],
}

/// An additive term of the rates.
pub trait RateTerm: Send + Sync {
    /// What it is, with its source.
    fn name(&self) -> &'static str;
    /// Add the term to `out` for every fluid particle.
    fn add(&self, ctx: &TermCtx, out: &mut TermRates);
    /// Does it read the kernel values W of the pair data (not only their gradients)?
    fn reads_kernel_values(&self) -> bool {
        false
    }
}

/// The velocity a particle moves with in the position update, beyond its own: written into
/// `(dvx, dvy)` for every fluid particle from the state and the step's pair data, for a step
/// of `dt`.
pub trait PositionVelocity: Send + Sync {
    fn name(&self) -> &'static str;
    fn correction(&self, ctx: &TermCtx, dt: f64, dvx: &mut [f64], dvy: &mut [f64]);
    /// Does it read the kernel values W of the pair data (not only their gradients)?
    fn reads_kernel_values(&self) -> bool {
        false
    }
}

/// What a post-step reads and moves.
pub struct PostCtx<'a> {
    pub p: &'a mut Particles,
    pub half: &'a mut HalfStep,
    pub nl: &'a NeighbourList,
    pub domain: &'a Domain,
    /// The velocity gradients of the step just taken.
    pub grad: &'a [VelocityGradient],
    /// Kernel support in units of h.
    pub kappa: f64,
    pub dt: f64,
}

/// A change of the state after the time update (the health check runs again after it).
pub trait PostStep: Send + Sync {
    fn name(&self) -> &'static str;
    fn apply(&self, ctx: PostCtx);
}

/// What an optional piece may need of the rest of the configuration to validate itself.
#[derive(Clone, Copy, Debug)]
pub struct Context {
    /// Densities from the continuity equation (not from summation).
    pub continuity: bool,
    /// Dynamic viscosity mu (Pa s).
    pub mu: f64,
    /// Sound speed c (m/s).
    pub c: f64,
    /// Particle spacing dx (m).
    pub dx: f64,
    /// Does the scene have walls?
    pub walls: bool,
    /// Is the scheme a corrected one (CSPM, KGC, FPM)?
    pub corrected: bool,
    /// Rest density rho0 (kg/m^3).
    pub rho0: f64,
    /// Time step dt (s).
    pub dt: f64,
    /// Do the wall rows fill the kernel's support beyond the plates (Morris's and Adami's
    /// rows; not the single repulsive row)? True without walls.
    pub walls_fill_support: bool,
}

/// What the optional physics adds to a run, collected by [`Optional::install`].
pub struct Plan {
    /// Rate terms, in the order they are added (after the wall's own).
    pub rate_terms: Vec<Box<dyn RateTerm>>,
    pub position_velocity: Option<Box<dyn PositionVelocity>>,
    pub post_steps: Vec<Box<dyn PostStep>>,
    /// Does the stress of eq. 12-13 carry the viscous part (false when a rate term replaces it)?
    pub viscous_stress: bool,
    /// Do the corrected schemes take the pressure's gradient in the conservative form of SPH
    /// (pass 2)?
    pub conservative_pressure: bool,
}

impl Default for Plan {
    fn default() -> Self {
        Plan {
            rate_terms: Vec::new(),
            position_velocity: None,
            post_steps: Vec::new(),
            viscous_stress: true,
            conservative_pressure: false,
        }
    }
}

/// One optional piece of physics as it is configured: the value of one `RunConfig` field.
pub trait Optional {
    /// The `RunConfig` field that holds it, which is also its path for `--set` and studies.
    fn field(&self) -> &'static str;
    /// The command line's named option (`--<flag> VALUE`), its value's name and its help.
    fn flag(&self) -> (&'static str, &'static str, &'static str);
    /// The names its value takes, for a choice (empty for a number).
    fn choices(&self) -> Vec<&'static str> {
        Vec::new()
    }
    /// Check its parameters (and their fit with the rest of the configuration).
    fn validate(&self, cx: &Context) -> Result<(), ConfigError>;
    /// In words, as a report's description lists it; `None` when off.
    fn describe(&self) -> Option<String>;
    /// Add what it contributes to the run's step (nothing when off).
    fn install(&self, cx: &Context, plan: &mut Plan);
}
