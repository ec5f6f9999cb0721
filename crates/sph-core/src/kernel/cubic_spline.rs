//! Cubic B-spline (M4) kernel, Monaghan & Lattanzio (1985); Liu & Liu (2003) eq. 3.6.
//!
//! With q = r/h and sigma = 10 / (7 pi h^2) in 2-D:
//! W = sigma (1 - 3/2 q^2 + 3/4 q^3) for 0 <= q < 1,
//! W = sigma / 4 (2 - q)^3          for 1 <= q < 2, and 0 beyond.

use super::{Kernel, Real};
use std::f64::consts::PI;

/// The paper's kernel (section 3.3): cubic spline with support 2h.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CubicSpline;

const SIGMA_2D: f64 = 10.0 / (7.0 * PI);

impl Kernel for CubicSpline {
    const SUPPORT: f64 = 2.0;

    #[inline(always)]
    fn w(&self, r: f64, h: f64) -> f64 {
        let q = r * (1.0 / h);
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
        let q = r * (1.0 / h);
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
    fn pair_r<R: Real>(&self, r: R, inv_h: R) -> (R, R) {
        let q = r * inv_h;
        let s = r.c(SIGMA_2D) * inv_h * inv_h;
        let t = (r.c(2.0) - q).max0();
        let inner_w = s * (r.c(1.0) - r.c(1.5) * q * q + r.c(0.75) * q * q * q);
        let outer_w = s * r.c(0.25) * t * t * t;
        // (1/r) dW/dr: inner piece s / h^2 (-3 + 9/4 q), finite at r = 0; outer piece
        // -3/4 s t^2 / (h r), selected only for q >= 1 (r > 0).
        let inner_f = s * inv_h * inv_h * (r.c(-3.0) + r.c(2.25) * q);
        let outer_f = r.c(-0.75) * s * inv_h * t * t / r;
        let one = r.c(1.0);
        (
            R::select_lt(q, one, inner_w, outer_w),
            R::select_lt(q, one, inner_f, outer_f),
        )
    }
}
