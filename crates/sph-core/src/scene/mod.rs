//! Scenes: only what this project needs, the periodic Poiseuille flow of the paper with its
//! analytic reference and its layouts.

pub mod poiseuille;

pub use poiseuille::{analytic_vx, Layout, Poiseuille};
