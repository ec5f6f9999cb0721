//! Explicit stability limits on dt for weakly compressible SPH (Morris et al. 1997, eq. 16-18;
//! Monaghan 1992): acoustic 0.25 h / c, viscous 0.125 h^2 / nu, body force 0.25 sqrt(h / |F|).

use serde::{Deserialize, Serialize};

/// The three limits (s) and the smallest of them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepLimits {
    pub acoustic: f64,
    pub viscous: f64,
    pub force: f64,
}

impl StepLimits {
    pub fn new(h: f64, c: f64, nu: f64, body_force: f64) -> Self {
        StepLimits {
            acoustic: 0.25 * h / c,
            viscous: 0.125 * h * h / nu,
            force: if body_force > 0.0 {
                0.25 * (h / body_force).sqrt()
            } else {
                f64::INFINITY
            },
        }
    }

    pub fn min(&self) -> f64 {
        self.acoustic.min(self.viscous).min(self.force)
    }

    /// The names of the limits `dt` exceeds (a warning, not a refusal: the paper's 1e-4 s is
    /// just above the viscous limit).
    pub fn exceeded(&self, dt: f64) -> Vec<&'static str> {
        let mut v = Vec::new();
        if dt > self.acoustic {
            v.push("acoustic");
        }
        if dt > self.viscous {
            v.push("viscous");
        }
        if dt > self.force {
            v.push("force");
        }
        v
    }
}
