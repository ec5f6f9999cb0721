//! Time integration and the explicit time-step limits.

pub(crate) mod leapfrog;
mod limits;

pub use leapfrog::TimeIntegrator;
pub use limits::StepLimits;
