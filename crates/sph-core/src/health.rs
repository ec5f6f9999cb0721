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
    // A vectorisable scan for any offender first; the search for the first one only then.
    let nf = p.n_fluid;
    let ok = |x: f64, y: f64, vx: f64, vy: f64, r: f64| {
        x.is_finite()
            && vx.is_finite()
            && vy.is_finite()
            && r.is_finite()
            && (0.0..=gap).contains(&y)
    };
    let all_ok = crate::simd::wide(|| {
        p.x[..nf]
            .iter()
            .zip(&p.y[..nf])
            .zip(p.vx[..nf].iter().zip(&p.vy[..nf]))
            .zip(&p.rho[..nf])
            .fold(true, |a, (((&x, &y), (&vx, &vy)), &r)| {
                a & ok(x, y, vx, vy, r)
            })
    });
    if all_ok {
        return Health::Ok;
    }
    for i in 0..nf {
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
