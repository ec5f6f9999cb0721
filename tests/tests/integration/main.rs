//! Integration tests of the workspace, one module per area.

mod analytic;
mod choices;
mod classify;
mod cli;
mod config;
mod consistency;
mod density;
mod determinism;
mod disorder;
mod divergence;
mod drift;
mod fpm_matrix;
mod health;
mod kernel;
mod layout;
mod neighbours;
mod pages;
mod pareto;
mod report;
mod spectrum;
mod stats;
mod study;
mod transient;
mod vtk;
mod walls;
mod xsph;
