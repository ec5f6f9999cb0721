//! Plane Couette flow started from rest: the paper's channel, unforced, with the upper plate
//! set moving along x at V0 at t = 0 (Morris, Fox & Zhu 1997, section 4, beside their
//! Poiseuille flow).

use super::poiseuille::Poiseuille;
use super::{Drive, Flow, ReferenceCase, Scene, SceneKind};
use crate::correction::Scheme;
use crate::error::ConfigError;
use crate::kernel::KernelKind;
use crate::physics::eos::Eos;
use std::f64::consts::PI;

/// The transient Morris et al. (1997) compare with, the solution of the diffusion equation
/// u_t = nu u_yy with u(0, t) = 0, u(l, t) = V0, u(y, 0) = 0 by separation of variables:
/// v_x(y, t) = V0 y / l + sum_{n>=1} 2 V0 (-1)^n / (n pi) sin(n pi y / l) exp(-n^2 pi^2 nu t / l^2).
/// The series is summed until its terms fall below 1e-17 V0 (at most 200 000 terms); the plates'
/// values and the state at rest at t = 0 are set exactly.
pub fn analytic_vx(y: f64, t: f64, l: f64, nu: f64, v0: f64) -> f64 {
    if y <= 0.0 {
        return 0.0;
    }
    if y >= l {
        return v0;
    }
    if t <= 0.0 {
        return 0.0; // at rest between the plates; the series converges only as 1/n there
    }
    let decay = PI * PI * nu * t / (l * l);
    let mut sum = 0.0;
    for n in 1..200_000u32 {
        let k = n as f64;
        let env = 2.0 * v0 / (k * PI) * (-k * k * decay).exp();
        if env < 1e-17 * v0 {
            break;
        }
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        sum += sign * env * (k * PI * y / l).sin();
    }
    v0 * y / l + sum
}

/// Plane Couette flow from rest, in the paper's channel.
pub struct Couette;

impl Flow for Couette {
    fn words(&self) -> &'static str {
        "plane Couette flow"
    }

    /// The paper's box and fluid, unforced, the plate moving at the paper's v0 (the channel's
    /// centreline speed), so that Re is the channel's.
    fn defaults(&self) -> Scene {
        Scene {
            kind: SceneKind::Couette,
            body_force: 0.0,
            u0: 2.5e-5,
            ..Poiseuille.defaults()
        }
    }

    fn has_walls(&self) -> bool {
        true
    }

    fn drive(&self) -> Drive {
        Drive::Plate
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

    /// The plate's speed V0.
    fn v0(&self, s: &Scene) -> f64 {
        s.u0
    }

    fn amplitude(&self, s: &Scene, _t: f64) -> f64 {
        self.v0(s)
    }

    fn velocity(&self, s: &Scene, _x: f64, y: f64, t: f64) -> (f64, f64) {
        (analytic_vx(y, t, s.gap, s.nu, s.u0), 0.0)
    }

    /// Uniform: the plate drives the fluid by shear alone.
    fn pressure(&self, _s: &Scene, _x: f64, _y: f64, _t: f64) -> f64 {
        0.0
    }

    fn force_at(&self, _s: &Scene, _y: f64) -> f64 {
        0.0
    }

    /// FPM with Morris's rows (a plate the repulsive row cannot move), to 30 s.
    fn reference_case(&self) -> ReferenceCase {
        ReferenceCase {
            scheme: Scheme::Fpm,
            kernel: KernelKind::CubicSpline,
            h_ratio: 1.1,
            eos: Eos::Linear,
            shifting: 0.0,
            horizon_s: 30.0,
            sample_interval_s: 0.1,
        }
    }

    /// The upper plate moves; nothing else drives the fluid.
    fn check(&self, s: &Scene) -> Result<(), ConfigError> {
        super::set_speed(s, "a speed in (0, 1e3] m/s (the upper plate's V0)")?;
        super::unforced(s, "0: plane Couette flow is driven by its plate alone")
    }
}
