//! Optional physics as additive rate terms: each adds its contribution to the density rates or
//! the accelerations of the fluid after pass 2, from the step's pair data, in gather form. A run
//! holds a list of them ([`crate::System`] builds it from the configuration and the wall), so a
//! new term is a file here and a line where the list is built; `rates` has no branch for it.
//!
//! - [`morris_viscosity`]: Morris, Fox & Zhu (1997) Laplacian viscous term (replaces eq. 14's
//!   viscous stress when chosen);
//! - [`density_diffusion`]: delta-SPH density diffusion (Molteni & Colagrossi 2009);
//! - the repulsive wall force lives with its wall, [`crate::wall::repulsive::RepulsiveForce`].

pub mod density_diffusion;
pub mod morris_viscosity;

use crate::neighbours::NeighbourList;
use crate::pairs::Pairs;
use crate::particles::Particles;

pub use density_diffusion::DensityDiffusion;
pub use morris_viscosity::MorrisViscosity;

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
}
