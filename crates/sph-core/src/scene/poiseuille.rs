//! Periodic Poiseuille flow between plates at y = 0 and y = l, driven by a body force F along x
//! (paper section 3.3; Morris, Fox & Zhu 1997, section 4.1).

use super::{Drive, Flow, ReferenceCase, Scene, SceneKind};
use crate::correction::Scheme;
use crate::error::ConfigError;
use crate::kernel::KernelKind;
use crate::physics::eos::Eos;
use std::f64::consts::PI;

/// Transient Poiseuille profile, Morris et al. (1997) eq. 21:
/// v_x(y, t) = F/(2 nu) y (l - y)
///           - sum_{n>=0} 4 F l^2 / (nu pi^3 (2n+1)^3) sin(pi y (2n+1) / l) exp(-(2n+1)^2 pi^2 nu t / l^2).
/// The series is summed until its terms fall below 1e-17 of the steady centreline speed
/// (at most 20 000 terms, which at t = 0 leaves a tail below 1e-9 of it).
pub fn analytic_vx(y: f64, t: f64, l: f64, nu: f64, f: f64) -> f64 {
    let steady = f / (2.0 * nu) * y * (l - y);
    let v0 = f * l * l / (8.0 * nu);
    let amp = 4.0 * f * l * l / (nu * PI * PI * PI);
    let decay = PI * PI * nu * t / (l * l);
    let mut sum = 0.0;
    for n in 0..20_000u32 {
        let k = (2 * n + 1) as f64;
        let env = amp / (k * k * k) * (-k * k * decay).exp();
        if env < 1e-17 * v0 {
            break;
        }
        sum += env * (PI * y * k / l).sin();
    }
    steady - sum
}

/// The paper's scene (section 3.3).
pub struct Poiseuille;

impl Flow for Poiseuille {
    fn words(&self) -> &'static str {
        "the paper's Poiseuille channel"
    }

    /// The paper's box, fluid and resolution, with F = 2e-4 m/s^2 (the paper, section 3.3,
    /// prints 2e-2, which contradicts its own v0 = F l^2 / (8 nu) = 2.5e-5 m/s and
    /// Re = 2.5e-2; 2e-4 is Morris et al.'s 1997 value, consistent with both).
    fn defaults(&self) -> Scene {
        Scene {
            kind: SceneKind::Poiseuille,
            gap: 1e-3,
            width: 5e-4,
            rho0: 1e3,
            nu: 1e-6,
            body_force: 2e-4,
            nx: 20,
            ny: 40,
            u0: 0.0,
        }
    }

    fn has_walls(&self) -> bool {
        true
    }

    fn drive(&self) -> Drive {
        Drive::BodyForce { uniform: true }
    }

    fn parallel(&self) -> bool {
        true
    }

    fn own_dt(&self) -> Option<f64> {
        None
    }

    fn own_skin_ratio(&self) -> Option<f64> {
        None
    }

    /// The steady centreline speed F l^2 / (8 nu).
    fn v0(&self, s: &Scene) -> f64 {
        s.body_force * s.gap * s.gap / (8.0 * s.nu)
    }

    fn amplitude(&self, s: &Scene, _t: f64) -> f64 {
        self.v0(s)
    }

    fn velocity(&self, s: &Scene, _x: f64, y: f64, t: f64) -> (f64, f64) {
        (analytic_vx(y, t, s.gap, s.nu, s.body_force), 0.0)
    }

    /// Uniform: the force balances the walls' shear, not a pressure gradient.
    fn pressure(&self, _s: &Scene, _x: f64, _y: f64, _t: f64) -> f64 {
        0.0
    }

    fn force_at(&self, s: &Scene, _y: f64) -> f64 {
        s.body_force
    }

    /// The paper's conventional SPH to its 30 s (Fig. 3).
    fn reference_case(&self) -> ReferenceCase {
        ReferenceCase {
            scheme: Scheme::Sph,
            kernel: KernelKind::CubicSpline,
            h_ratio: 1.1,
            eos: Eos::Linear,
            shifting: 0.0,
            horizon_s: 30.0,
            sample_interval_s: 0.1,
        }
    }

    fn check(&self, s: &Scene) -> Result<(), ConfigError> {
        super::at_rest(s)
    }
}
