//! Gaussian kernel (Gingold & Monaghan 1977; Monaghan 1992 eq. 2.5), truncated at 3h and
//! renormalised over the truncated disc.
//!
//! With q = r/h: W = sigma exp(-q^2) for q < 3, 0 beyond, and
//! sigma = 1 / (pi h^2 (1 - e^-9)), so that the integral of W over the disc of radius 3h is 1.
//! W jumps by sigma e^-9 (1.2e-4 of W(0)) at the cut. Its gradient moment
//! int x dW/dx dA is therefore not -1 but -1 + 9 e^-9 / (1 - e^-9) = -0.99889: the divergence
//! theorem's boundary term of the jump.

use super::{Kernel, Real};
use std::f64::consts::PI;

/// The Gaussian with support 3h.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gaussian;

/// exp(-9): the kernel's value at the cut relative to W(0).
pub(crate) const CUT: f64 = 1.234_098_040_866_795_6e-4;
const SIGMA_2D: f64 = 1.0 / (PI * (1.0 - CUT));

impl Kernel for Gaussian {
    const SUPPORT: f64 = 3.0;

    #[inline(always)]
    fn w(&self, r: f64, h: f64) -> f64 {
        let q = r * (1.0 / h);
        if q >= 3.0 {
            return 0.0;
        }
        SIGMA_2D / (h * h) * (-q * q).exp()
    }

    #[inline(always)]
    fn dw_dr(&self, r: f64, h: f64) -> f64 {
        let q = r * (1.0 / h);
        if q >= 3.0 {
            return 0.0;
        }
        -2.0 * q * SIGMA_2D / (h * h * h) * (-q * q).exp()
    }

    #[inline(always)]
    fn pair_r<R: Real>(&self, r: R, inv_h: R) -> (R, R) {
        let q = r * inv_h;
        let s = r.c(SIGMA_2D) * inv_h * inv_h;
        let e = R::select_lt(q, r.c(3.0), (r.c(0.0) - q * q).exp(), r.c(0.0));
        // (1/r) dW/dr = -2 s e / h^2, finite at r = 0.
        (s * e, r.c(-2.0) * s * inv_h * inv_h * e)
    }
}
