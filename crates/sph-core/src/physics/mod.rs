//! The physical terms of the scene, one small file per term: the equation of state, the viscous
//! stress, and the repulsive wall force. The particle approximations of the continuity and
//! momentum equations live in [`crate::approx`].

pub mod eos;
pub mod stress;
pub mod wall_force;
