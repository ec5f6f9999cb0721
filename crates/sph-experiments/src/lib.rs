//! # sph-experiments
//!
//! Everything around the solver: reproductions of the paper's figures and table, the benchmark,
//! SVG plots, JSON reports and progress display. Knows nothing of SPH sums; drives
//! [`sph_core`] through its run loop and observers.

pub mod bench;
pub mod cli;
pub mod pages;
pub mod pareto;
pub mod plot;
pub mod progress;
pub mod report;
pub mod reproduce;
pub mod runner;
pub mod search;
pub mod spectrum;
pub mod stats;
pub mod study;
pub mod summary;
pub mod vtk;
