//! # sph-core
//!
//! A two-dimensional SPH solver for the periodic Poiseuille flow of Liu & Chang (2010),
//! "Particle distribution and numerical stability in smoothed particle hydrodynamics method",
//! Acta Physica Sinica 59(6), and for its wall-free twin, Kolmogorov flow ([`scene`]), with the
//! consistency corrections a user chooses between (conventional SPH, CSPM, KGC and the paper's
//! FPM), five kernels and three wall treatments.
//! Deterministic (every pass is a gather in a fixed order, so splitting rows across threads
//! changes no bit), f64, SI units, and free of I/O: the experiments crate writes files.
//!
//! Flow of a run: [`config::RunConfig`] (validated) -> [`system::System::new`] (layout, walls,
//! the run's code chosen once) -> [`run::run`] steps it, calling [`run::Observer`]s at sample
//! steps -> [`diagnostics`] measure errors, disorder and drift.

pub mod choice;
pub mod config;
pub mod correction;
pub mod diagnostics;
pub mod domain;
pub mod error;
pub mod health;
pub mod integrate;
pub mod kernel;
pub mod neighbours;
pub mod pairs;
pub mod particles;
pub mod physics;
pub mod pipeline;
pub mod run;
pub mod scene;
pub mod simd;
pub mod system;
pub mod terms;
pub mod wall;

pub use config::{ConfigError, DensityModel, RunConfig, Viscosity};
pub use correction::Scheme;
pub use system::System;
