//! Wendland (1995) C4 kernel in 2-D, scaled to support 2h (Dehnen & Aly 2012, table 1, whose
//! 2-D constant for support H is 9 / (pi H^2)).
//!
//! With q = r/h, u = q/2 and sigma = 9 / (4 pi h^2):
//! W = sigma (1 - u)^6 (1 + 6 u + 35/3 u^2) for 0 <= u < 1, and 0 beyond;
//! dW/du = -sigma 56/3 u (1 + 5 u) (1 - u)^5.

use super::{Kernel, Real};
use std::f64::consts::PI;

/// Wendland C4 with support 2h: smoother than C2, wider in effect (Dehnen & Aly 2012 advise it
/// for more neighbours).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WendlandC4;

const SIGMA_2D: f64 = 9.0 / (4.0 * PI);

impl Kernel for WendlandC4 {
    const SUPPORT: f64 = 2.0;

    #[inline(always)]
    fn w(&self, r: f64, h: f64) -> f64 {
        let u = 0.5 * (r * (1.0 / h));
        if u >= 1.0 {
            return 0.0;
        }
        let t = 1.0 - u;
        let t2 = t * t;
        SIGMA_2D / (h * h) * t2 * t2 * t2 * (1.0 + 6.0 * u + 35.0 / 3.0 * u * u)
    }

    #[inline(always)]
    fn dw_dr(&self, r: f64, h: f64) -> f64 {
        let u = 0.5 * (r * (1.0 / h));
        if u >= 1.0 {
            return 0.0;
        }
        let t = 1.0 - u;
        let t2 = t * t;
        // dW/dr = (1 / 2h) dW/du
        -SIGMA_2D / (h * h * h) * 0.5 * 56.0 / 3.0 * u * (1.0 + 5.0 * u) * t2 * t2 * t
    }

    #[inline(always)]
    fn pair_r<R: Real>(&self, r: R, inv_h: R) -> (R, R) {
        let u = r.c(0.5) * r * inv_h;
        let t = (r.c(1.0) - u).max0();
        let t2 = t * t;
        let t5 = t2 * t2 * t;
        let s = r.c(SIGMA_2D) * inv_h * inv_h;
        // (1/r) dW/dr = (1 / (2h r)) dW/du, and u / r = 1 / (2h): -s 14/3 (1 + 5u) t^5 / h^2.
        (
            s * t5 * t * (r.c(1.0) + r.c(6.0) * u + r.c(35.0 / 3.0) * u * u),
            r.c(0.0) - s * inv_h * inv_h * r.c(14.0 / 3.0) * (r.c(1.0) + r.c(5.0) * u) * t5,
        )
    }
}
