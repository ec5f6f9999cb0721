//! Forced periodic shear (Kolmogorov flow): the paper's channel with its walls replaced by
//! periodicity in y. A body force f_x = F sin(k y), k = 2 pi / L, drives the fluid of a doubly
//! periodic box of height L from rest; the flow stays parallel (v_y = 0), so the momentum
//! equation reduces to du/dt = nu d2u/dy2 + F sin(k y) (Navier-Stokes; e.g. Fortuin 1960, and
//! the stability analysis of Meshalkin & Sinai 1961, which finds it stable below Re = sqrt(2)).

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
