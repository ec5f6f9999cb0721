//! The computational domain: periodic in x over [0, width), bounded by walls at y = 0 and
//! y = gap (section 3.3 of the paper: "periodic boundary conditions along the flow").

use serde::Serialize;

/// Periodic-in-x channel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Domain {
    /// Period in x (m).
    pub width: f64,
    /// Plate gap l (m): walls at y = 0 and y = gap.
    pub gap: f64,
}

impl Domain {
    /// Minimum-image x separation: the image of `dx` in [-width/2, width/2].
    #[inline(always)]
    pub fn wrap_dx(&self, dx: f64) -> f64 {
        let half = 0.5 * self.width;
        if dx > half {
            dx - self.width
        } else if dx < -half {
            dx + self.width
        } else {
            dx
        }
    }

    /// Map an x coordinate back into [0, width) (from within one period of it).
    #[inline(always)]
    pub fn wrap_x(&self, x: f64) -> f64 {
        // x - width, x + width or x - 0, as selects.
        let t = if x >= self.width {
            self.width
        } else if x < 0.0 {
            -self.width
        } else {
            0.0
        };
        x - t
    }
}
