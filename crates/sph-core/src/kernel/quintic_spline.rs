//! Quintic spline kernel, Morris, Fox & Zhu (1997) eq. 6; Liu & Liu (2003) eq. 3.8.
//!
//! With q = r/h and sigma = 7 / (478 pi h^2) in 2-D, and t_k = max(k - q, 0):
//! W = sigma (t_3^5 - 6 t_2^5 + 15 t_1^5), support 3h.
//! dW/dq = -5 sigma (t_3^4 - 6 t_2^4 + 15 t_1^4); on q < 1 this is
//! sigma (-120 q + 120 q^3 - 50 q^4), so (1/q) dW/dq = sigma (-120 + 120 q^2 - 50 q^3) is finite
//! at r = 0.

use super::{Kernel, Real};
use std::f64::consts::PI;

/// The quintic spline with support 3h: closer to a Gaussian than the cubic spline, and the
/// kernel of Morris et al.'s Poiseuille runs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuinticSpline;

const SIGMA_2D: f64 = 7.0 / (478.0 * PI);

#[inline(always)]
fn p5<R: Real>(t: R) -> R {
    let t2 = t * t;
    t2 * t2 * t
}

#[inline(always)]
fn p4<R: Real>(t: R) -> R {
    let t2 = t * t;
    t2 * t2
}

impl Kernel for QuinticSpline {
    const SUPPORT: f64 = 3.0;

    #[inline(always)]
    fn w(&self, r: f64, h: f64) -> f64 {
        let q = r * (1.0 / h);
        if q >= 3.0 {
            return 0.0;
        }
        let (t3, t2, t1) = (3.0 - q, (2.0 - q).max(0.0), (1.0 - q).max(0.0));
        SIGMA_2D / (h * h) * (p5(t3) - 6.0 * p5(t2) + 15.0 * p5(t1))
    }

    #[inline(always)]
    fn dw_dr(&self, r: f64, h: f64) -> f64 {
        let q = r * (1.0 / h);
        if q >= 3.0 {
            return 0.0;
        }
        let (t3, t2, t1) = (3.0 - q, (2.0 - q).max(0.0), (1.0 - q).max(0.0));
        -5.0 * SIGMA_2D / (h * h * h) * (p4(t3) - 6.0 * p4(t2) + 15.0 * p4(t1))
    }

    #[inline(always)]
    fn pair_r<R: Real>(&self, r: R, inv_h: R) -> (R, R) {
        let q = r * inv_h;
        let (t3, t2, t1) = (
            (r.c(3.0) - q).max0(),
            (r.c(2.0) - q).max0(),
            (r.c(1.0) - q).max0(),
        );
        let s = r.c(SIGMA_2D) * inv_h * inv_h;
        let w = s * (p5(t3) - r.c(6.0) * p5(t2) + r.c(15.0) * p5(t1));
        // (1/r) dW/dr = (1 / (h^2 q)) dW/dq: the polynomial form on q < 1 (finite at r = 0),
        // the general form divided by q beyond (q >= 1, no division by zero there).
        let inner_f =
            s * inv_h * inv_h * (r.c(-120.0) + r.c(120.0) * q * q - r.c(50.0) * q * q * q);
        let outer_f = r.c(-5.0) * s * inv_h * (p4(t3) - r.c(6.0) * p4(t2)) / r;
        (w, R::select_lt(q, r.c(1.0), inner_f, outer_f))
    }
}
