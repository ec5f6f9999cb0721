//! Wendland (1995) C2 kernel in 2-D, scaled to support 2h (Dehnen & Aly 2012, table 1).
//!
//! With q = r/h and sigma = 7 / (4 pi h^2):
//! W = sigma (1 - q/2)^4 (1 + 2 q) for 0 <= q < 2, and 0 beyond.

use super::{Kernel, Real};
use std::f64::consts::PI;

/// Wendland C2 with support 2h: positive Fourier transform, no pairing instability.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WendlandC2;

const SIGMA_2D: f64 = 7.0 / (4.0 * PI);

impl Kernel for WendlandC2 {
    const SUPPORT: f64 = 2.0;

    #[inline(always)]
    fn w(&self, r: f64, h: f64) -> f64 {
        let q = r * (1.0 / h);
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        SIGMA_2D / (h * h) * t * t * t * t * (1.0 + 2.0 * q)
    }

    #[inline(always)]
    fn dw_dr(&self, r: f64, h: f64) -> f64 {
        let q = r * (1.0 / h);
        if q >= 2.0 {
            return 0.0;
        }
        // d/dq [(1 - q/2)^4 (1 + 2q)] = -5 q (1 - q/2)^3
        let t = 1.0 - 0.5 * q;
        SIGMA_2D / (h * h * h) * (-5.0 * q * t * t * t)
    }

    #[inline(always)]
    fn pair_r<R: Real>(&self, r: R, inv_h: R) -> (R, R) {
        // t = 0 beyond the support, so both values vanish there without a branch.
        let q = r * inv_h;
        let t = (r.c(1.0) - r.c(0.5) * q).max0();
        let s = r.c(SIGMA_2D) * inv_h * inv_h;
        let t3 = t * t * t;
        (
            s * t3 * t * (r.c(1.0) + r.c(2.0) * q),
            s * inv_h * inv_h * (r.c(-5.0) * t3),
        )
    }
}
