//! Total stress of a Newtonian fluid, paper eq. 12-13:
//! sigma^{ab} = -p delta^{ab} + mu eps^{ab},
//! eps^{ab} = dv^b/dx^a + dv^a/dx^b - (2/3) (div v) delta^{ab}.

/// Velocity gradient at a particle: g[a][b] = dv^b / dx^a, stored as
/// [dvx/dx, dvx/dy, dvy/dx, dvy/dy].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityGradient {
    pub dvx_dx: f64,
    pub dvx_dy: f64,
    pub dvy_dx: f64,
    pub dvy_dy: f64,
}

impl VelocityGradient {
    #[inline(always)]
    pub fn div(&self) -> f64 {
        self.dvx_dx + self.dvy_dy
    }
}

/// The three independent components of the symmetric 2-D stress tensor (Pa).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stress {
    pub xx: f64,
    pub xy: f64,
    pub yy: f64,
}

impl Stress {
    /// Every component times `k` (e.g. 1 / rho^2 for the SPH momentum sum).
    #[inline(always)]
    pub fn scaled(self, k: f64) -> Stress {
        Stress {
            xx: self.xx * k,
            xy: self.xy * k,
            yy: self.yy * k,
        }
    }
}

/// Eq. 12-13 for pressure `p` and dynamic viscosity `mu`.
#[inline(always)]
pub fn newtonian(g: &VelocityGradient, p: f64, mu: f64) -> Stress {
    let third = 2.0 / 3.0 * g.div();
    Stress {
        xx: -p + mu * (2.0 * g.dvx_dx - third),
        xy: mu * (g.dvy_dx + g.dvx_dy),
        yy: -p + mu * (2.0 * g.dvy_dy - third),
    }
}
