//! The Taylor-Green vortex: the decaying array of vortices in a doubly periodic square box of
//! side L, the SPH literature's standard test of particle disorder (Adami, Hu & Adams 2013,
//! section 4.1; Ramachandran & Puri 2019, section 4.1). With k = 2 pi / L and the decay rate
//! b = -2 nu k^2 = -8 pi^2 nu / L^2 (-8 pi^2 / Re for L = U = 1), the exact solution of the
//! incompressible Navier-Stokes equations (Taylor & Green 1937) is
//!
//! - u = -U e^{bt} cos(k x) sin(k y),  v = U e^{bt} sin(k x) cos(k y),
//! - p = -rho0 U^2 e^{2bt} (cos(2 k x) + cos(2 k y)) / 4.
//!
//! The nonlinear terms balance the pressure gradient exactly, so the velocity decays by
//! viscosity alone; a scheme's error shows as a decay rate other than b and as a velocity field
//! that leaves the vortex shape.

use super::{Drive, Flow, ReferenceCase, Scene, SceneKind};
use crate::correction::Scheme;
use crate::error::ConfigError;
use crate::kernel::KernelKind;
use crate::physics::eos::Eos;
use std::f64::consts::PI;

/// The wavenumber k = 2 pi / L (1/m).
fn wavenumber(l: f64) -> f64 {
    2.0 * PI / l
}

/// The decay rate b = -8 pi^2 nu / L^2 of the velocity amplitude (1/s).
pub fn decay_rate(l: f64, nu: f64) -> f64 {
    let k = wavenumber(l);
    -2.0 * nu * k * k
}

/// The velocity amplitude U e^{bt} at time t (m/s).
pub fn amplitude(t: f64, l: f64, nu: f64, u0: f64) -> f64 {
    u0 * (decay_rate(l, nu) * t).exp()
}

/// The exact velocity (u, v) at (x, y) and time t (m/s).
pub fn velocity(x: f64, y: f64, t: f64, l: f64, nu: f64, u0: f64) -> (f64, f64) {
    let k = wavenumber(l);
    let a = amplitude(t, l, nu, u0);
    let (sx, cx) = (k * x).sin_cos();
    let (sy, cy) = (k * y).sin_cos();
    (-a * cx * sy, a * sx * cy)
}

/// The exact pressure at (x, y) and time t (Pa), of zero mean over the box.
pub fn pressure(x: f64, y: f64, t: f64, l: f64, nu: f64, u0: f64, rho0: f64) -> f64 {
    let k = wavenumber(l);
    let a = amplitude(t, l, nu, u0);
    -0.25 * rho0 * a * a * ((2.0 * k * x).cos() + (2.0 * k * y).cos())
}

/// The decaying vortex array of a doubly periodic square box.
pub struct TaylorGreen;

impl Flow for TaylorGreen {
    fn words(&self) -> &'static str {
        "the Taylor-Green vortex"
    }

    /// The standard parameters of Adami et al. (2013) and Ramachandran & Puri (2019): a unit
    /// box, rho0 = 1, U = 1, nu = 0.01 (Re = U L / nu = 100), 50 x 50 particles, no force.
    fn defaults(&self) -> Scene {
        Scene {
            kind: SceneKind::TaylorGreen,
            gap: 1.0,
            width: 1.0,
            rho0: 1.0,
            nu: 0.01,
            body_force: 0.0,
            nx: 50,
            ny: 50,
            u0: 1.0,
        }
    }

    fn has_walls(&self) -> bool {
        false
    }

    fn drive(&self) -> Drive {
        Drive::Decay
    }

    fn parallel(&self) -> bool {
        false
    }

    /// 2e-4 s is within the acoustic limit 0.25 h / c of 2.75e-4 s at 100 x 100 with
    /// h = 1.1 dx and c = 10 U (paper eq. 17), and half of it at 50 x 50.
    fn own_dt(&self) -> Option<f64> {
        Some(2e-4)
    }

    /// The particles move 2e-4 m = 0.01 h a step at U = 1 (against 1e-4 dx in the channel),
    /// so a 0.02 h skin would rebuild the list every step; at 0.2 h it was rebuilt every 19
    /// steps (measured: 528 builds in 10 000 steps of FPM with shifting).
    fn own_skin_ratio(&self) -> Option<f64> {
        Some(0.2)
    }

    /// The initial amplitude U.
    fn v0(&self, s: &Scene) -> f64 {
        s.u0
    }

    /// U e^{bt}.
    fn amplitude(&self, s: &Scene, t: f64) -> f64 {
        amplitude(t, s.gap, s.nu, s.u0)
    }

    fn velocity(&self, s: &Scene, x: f64, y: f64, t: f64) -> (f64, f64) {
        velocity(x, y, t, s.gap, s.nu, s.u0)
    }

    fn pressure(&self, s: &Scene, x: f64, y: f64, t: f64) -> f64 {
        pressure(x, y, t, s.gap, s.nu, s.u0, s.rho0)
    }

    fn force_at(&self, _s: &Scene, _y: f64) -> f64 {
        0.0
    }

    /// PySPH's example's setup (the quintic spline at h = dx, p = c^2 (rho - rho0)), with
    /// FPM and shifting C = 0.1, to the standard 2 s sampled every 0.02 s (the vortex changes
    /// on the time scale 1 / (k U) = 0.16 s).
    fn reference_case(&self) -> ReferenceCase {
        ReferenceCase {
            scheme: Scheme::Fpm,
            kernel: KernelKind::QuinticSpline,
            h_ratio: 1.0,
            eos: Eos::Offset,
            shifting: 0.1,
            horizon_s: 2.0,
            sample_interval_s: 0.02,
        }
    }

    /// One wavelength in a square box, unforced, moving.
    fn check(&self, s: &Scene) -> Result<(), ConfigError> {
        super::set_speed(
            s,
            "a speed in (0, 1e3] m/s (the vortex's initial amplitude U)",
        )?;
        ConfigError::check(
            (s.width - s.gap).abs() <= 1e-12 * s.gap,
            "scene.width",
            s.width,
            "equal to scene.gap: the Taylor-Green vortex fills a square box",
        )?;
        super::unforced(s, "0: the Taylor-Green vortex decays unforced")
    }
}
