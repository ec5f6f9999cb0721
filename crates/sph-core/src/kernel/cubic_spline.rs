//! Cubic B-spline (M4) kernel, Monaghan & Lattanzio (1985); Liu & Liu (2003) eq. 3.6.
//!
//! With q = r/h and sigma = 10 / (7 pi h^2) in 2-D:
//! W = sigma (1 - 3/2 q^2 + 3/4 q^3) for 0 <= q < 1,
//! W = sigma / 4 (2 - q)^3          for 1 <= q < 2, and 0 beyond.

use super::Kernel;
use std::f64::consts::PI;

/// The paper's kernel (section 3.3): cubic spline with support 2h.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CubicSpline;

const SIGMA_2D: f64 = 10.0 / (7.0 * PI);

impl Kernel for CubicSpline {
    #[inline(always)]
    fn support(&self) -> f64 {
        2.0
    }

    #[inline(always)]
    fn w(&self, r: f64, h: f64) -> f64 {
        let q = r / h;
        let s = SIGMA_2D / (h * h);
        if q < 1.0 {
            s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            s * 0.25 * t * t * t
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn dw_dr(&self, r: f64, h: f64) -> f64 {
        let q = r / h;
        let s = SIGMA_2D / (h * h * h);
        if q < 1.0 {
            s * (-3.0 * q + 2.25 * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            -s * 0.75 * t * t
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn w_and_grad_factor(&self, r: f64, h: f64) -> (f64, f64) {
        let inv_h = 1.0 / h;
        let q = r * inv_h;
        let s = SIGMA_2D * inv_h * inv_h;
        if q < 1.0 {
            // (1/r) dW/dr = s / h^2 (-3 + 9/4 q), finite at r = 0.
            let w = s * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
            let f = s * inv_h * inv_h * (-3.0 + 2.25 * q);
            (w, f)
        } else if q < 2.0 {
            let t = 2.0 - q;
            let w = s * 0.25 * t * t * t;
            let f = -s * inv_h * 0.75 * t * t / r;
            (w, f)
        } else {
            (0.0, 0.0)
        }
    }
}
