//! Scenes: only what this project needs, the periodic Poiseuille flow of the paper with its
//! analytic reference and its layouts.

pub mod mesh;
pub mod poiseuille;

pub use mesh::{MeshError, MeshParams, Triangle};
pub use poiseuille::{
    analytic_vx, fluid_layout, layout_stats, min_spacing, Layout, LayoutKind, LayoutStats,
    Poiseuille, Site,
};
