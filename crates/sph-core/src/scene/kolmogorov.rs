//! Forced periodic shear (Kolmogorov flow): the paper's channel with its walls replaced by
//! periodicity in y. A body force f_x = F sin(k y), k = 2 pi / L, drives the fluid of a doubly
//! periodic box of height L from rest; the flow stays parallel (v_y = 0), so the momentum
//! equation reduces to du/dt = nu d2u/dy2 + F sin(k y) (Navier-Stokes; e.g. Fortuin 1960, and
//! the stability analysis of Meshalkin & Sinai 1961, which finds it stable below Re = sqrt(2)).

use super::poiseuille::Poiseuille;
use super::{Drive, Flow, ReferenceCase, Scene, SceneKind};
use crate::correction::Scheme;
use crate::error::ConfigError;
use crate::kernel::KernelKind;
use crate::physics::eos::Eos;
use std::f64::consts::PI;

/// The transient from rest, the exact solution of du/dt = nu u'' + F sin(k y), u(y, 0) = 0:
/// u(y, t) = F / (nu k^2) sin(k y) (1 - exp(-nu k^2 t)), with k = 2 pi / l.
pub fn analytic_vx(y: f64, t: f64, l: f64, nu: f64, f: f64) -> f64 {
    let k = 2.0 * PI / l;
    let rate = nu * k * k;
    f / rate * (k * y).sin() * (-(-rate * t).exp_m1())
}

/// The steady peak speed F / (nu k^2) = F L^2 / (4 pi^2 nu) (m/s).
pub fn peak(l: f64, nu: f64, f: f64) -> f64 {
    let k = 2.0 * PI / l;
    f / (nu * k * k)
}

/// The force amplitude F that gives a steady peak speed `v0`: F = nu k^2 v0 (m/s^2).
pub fn force_for_peak(l: f64, nu: f64, v0: f64) -> f64 {
    let k = 2.0 * PI / l;
    nu * k * k * v0
}

/// Forced periodic shear in the paper's box, periodic in y.
pub struct Kolmogorov;

impl Flow for Kolmogorov {
    fn words(&self) -> &'static str {
        "Kolmogorov flow"
    }

    /// The paper's box (L = 1e-3 m high, 5e-4 m wide: the flow does not depend on x, and the
    /// same 20 x 40 particles at the same dx make a step of each comparable), fluid and
    /// v0 = 2.5e-5 m/s, so F = 4 pi^2 nu v0 / L^2 = 9.87e-4 m/s^2.
    fn defaults(&self) -> Scene {
        let paper = Poiseuille.defaults();
        Scene {
            kind: SceneKind::Kolmogorov,
            body_force: force_for_peak(paper.gap, paper.nu, paper.v0()),
            ..paper
        }
    }

    fn has_walls(&self) -> bool {
        false
    }

    fn drive(&self) -> Drive {
        Drive::BodyForce { uniform: false }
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

    /// The steady peak F L^2 / (4 pi^2 nu).
    fn v0(&self, s: &Scene) -> f64 {
        peak(s.gap, s.nu, s.body_force)
    }

    fn amplitude(&self, s: &Scene, _t: f64) -> f64 {
        self.v0(s)
    }

    fn velocity(&self, s: &Scene, _x: f64, y: f64, t: f64) -> (f64, f64) {
        (analytic_vx(y, t, s.gap, s.nu, s.body_force), 0.0)
    }

    /// Uniform: the flow is parallel and the force has no pressure to balance.
    fn pressure(&self, _s: &Scene, _x: f64, _y: f64, _t: f64) -> f64 {
        0.0
    }

    /// F sin(2 pi y / L).
    fn force_at(&self, s: &Scene, y: f64) -> f64 {
        s.body_force * (2.0 * PI * y / s.gap).sin()
    }

    /// FPM, the paper's corrected scheme, to 30 s.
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

    fn check(&self, s: &Scene) -> Result<(), ConfigError> {
        super::at_rest(s)
    }
}
