//! Time integration (leap-frog) and the explicit time-step limits.

pub(crate) mod leapfrog;
mod limits;

pub use limits::StepLimits;
