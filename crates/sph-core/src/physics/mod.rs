//! The physical closures of the scene, one small file each: the equation of state and the
//! Newtonian stress. The particle approximations of the continuity and momentum equations live
//! in [`crate::pipeline`] and [`crate::correction`]; wall forces in [`crate::wall`].

pub mod eos;
pub mod stress;
