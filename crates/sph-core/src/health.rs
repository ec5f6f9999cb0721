//! Whether a run is still physical: checked after every update of the positions (the time step,
//! and any post-step such as particle shifting), so that the first offending particle is named at
//! the step it goes wrong.

use crate::particles::Particles;

/// Whether the run is still physical.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Health {
    Ok,
    /// A position, velocity or density became NaN or infinite (fluid particle index).
    NonFinite {
        particle: usize,
    },
    /// A fluid particle crossed a wall plane.
    Escaped {
        particle: usize,
        y: f64,
    },
}

/// The first fluid particle (by index) whose state is non-finite or outside 0 <= y <= gap.
pub fn check(p: &Particles, gap: f64) -> Health {
    for i in 0..p.n_fluid {
        let (x, y) = (p.x[i], p.y[i]);
        if !(x.is_finite()
            && y.is_finite()
            && p.vx[i].is_finite()
            && p.vy[i].is_finite()
            && p.rho[i].is_finite())
        {
            return Health::NonFinite { particle: i };
        }
        if !(0.0..=gap).contains(&y) {
            return Health::Escaped { particle: i, y };
        }
    }
    Health::Ok
}
