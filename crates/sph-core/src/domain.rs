//! The computational domain: periodic in x over [0, width) ("periodic boundary conditions along
//! the flow", section 3.3 of the paper); in y either bounded by walls at y = 0 and y = gap (the
//! channel) or periodic over [0, gap) as well (the wall-free scenes).

use crate::scene::Scene;
use serde::Serialize;

/// The box of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Domain {
    /// Period in x (m).
    pub width: f64,
    /// Height (m): the plate gap l, walls at y = 0 and y = gap; or the period in y.
    pub gap: f64,
    /// Periodic in y (no walls)?
    pub periodic_y: bool,
}

/// The minimum image of `d` in [-period/2, period/2] (from within one period of it).
#[inline(always)]
fn image(d: f64, period: f64) -> f64 {
    let half = 0.5 * period;
    if d > half {
        d - period
    } else if d < -half {
        d + period
    } else {
        d
    }
}

/// `c` mapped back into [0, period) (from within one period of it).
#[inline(always)]
fn into_period(c: f64, period: f64) -> f64 {
    // c - period, c + period or c - 0, as selects.
    let t = if c >= period {
        period
    } else if c < 0.0 {
        -period
    } else {
        0.0
    };
    c - t
}

impl Domain {
    /// The domain of a scene: walls or periodic in y as the scene has them.
    pub fn of(scene: &Scene) -> Domain {
        Domain {
            width: scene.width,
            gap: scene.gap,
            periodic_y: !scene.has_walls(),
        }
    }

    /// Minimum-image x separation: the image of `dx` in [-width/2, width/2].
    #[inline(always)]
    pub fn wrap_dx(&self, dx: f64) -> f64 {
        image(dx, self.width)
    }

    /// Map an x coordinate back into [0, width) (from within one period of it).
    #[inline(always)]
    pub fn wrap_x(&self, x: f64) -> f64 {
        into_period(x, self.width)
    }

    /// The y separation as the domain sees it: the minimum image in [-gap/2, gap/2] when
    /// periodic in y, `dy` itself between walls.
    #[inline(always)]
    pub fn wrap_dy(&self, dy: f64) -> f64 {
        if self.periodic_y {
            image(dy, self.gap)
        } else {
            dy
        }
    }

    /// A y coordinate in the domain: mapped back into [0, gap) when periodic in y (from within
    /// one period of it), `y` itself between walls.
    #[inline(always)]
    pub fn wrap_y(&self, y: f64) -> f64 {
        if self.periodic_y {
            into_period(y, self.gap)
        } else {
            y
        }
    }
}
