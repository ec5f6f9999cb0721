//! # sph-core
//!
//! A two-dimensional SPH and FPM solver for the periodic Poiseuille flow of Liu & Chang (2010),
//! "Particle distribution and numerical stability in smoothed particle hydrodynamics method",
//! Acta Physica Sinica 59(6). Deterministic (each particle gathers over its own neighbours in a
//! fixed order), f64, SI units, and free of I/O: the experiments crate writes files.
//!
//! Flow of a run: [`config::RunConfig`] (validated) -> [`system::System::new`] (layout, walls,
//! neighbour list) -> [`run::run`] steps it, calling [`run::Observer`]s at sample steps ->
//! [`diagnostics`] measure errors, disorder and drift.

pub mod approx;
pub mod boundary;
pub mod config;
pub mod diagnostics;
pub mod domain;
pub mod integrate;
pub mod kernel;
pub mod neighbours;
pub mod particles;
pub mod physics;
pub mod run;
pub mod scene;
pub mod system;

pub use config::{ConfigError, DensityModel, RunConfig, Scheme, Viscosity};
pub use system::System;
