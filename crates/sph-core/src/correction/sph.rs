//! Conventional SPH, the paper's eq. 14 (Liu & Liu 2003, eq. 4.31 and 4.58): no correction.
//!
//! - velocity gradient: dv^b/dx^a |_i = sum_j V_j (v_j^b - v_i^b) dW_ij/dx_i^a (the gradient
//!   sums S as they are);
//! - continuity:        D rho_i / Dt = sum_j m_j (v_i - v_j) . grad_i W_ij;
//! - momentum:          D v_i^a / Dt = sum_j m_j (sigma_i^ab / rho_i^2 + sigma_j^ab / rho_j^2)
//!   dW_ij/dx_i^b. (Eq. 14 as printed has a leading minus sign and sigma_j / rho_j; both are
//!   print errors: the pressure part must push particles apart.)
//! - density summation: rho_i = sum_j m_j W_ij (Monaghan 1992, eq. 2.6).
//!
//! Reproduces exactly: the gradient of a constant (the difference form), nothing else in
//! general; on a disordered or truncated support the sums miss the zeroth and first moments.
//! Cost: the least; no moments, no solve.
//! Conservation: the momentum pair term m_i m_j (s_i + s_j) . grad_i W_ij is antisymmetric in
//! i and j (grad_j W_ji = -grad_i W_ij), so the fluid's total momentum changes only through the
//! walls and the body force, to rounding.

use super::{Correction, Moments, Scheme};

#[derive(Clone, Copy, Debug, Default)]
pub struct Sph;

impl Correction for Sph {
    const SCHEME: Scheme = Scheme::Sph;
    const SPH_FORMS: bool = true;
    const VALUE_CORRECTED: bool = false;
    const A: bool = false;
    const VALUE: bool = false;
    type Op = ();

    #[inline(always)]
    fn operator(_: &Moments, _: f64, _: f64) -> Option<((), f64)> {
        Some(((), 0.0))
    }

    #[inline(always)]
    fn gradient(_: &(), _: f64, s: [f64; 2]) -> [f64; 2] {
        s
    }

    #[inline(always)]
    fn value(_: &(), _: &Moments, b: [f64; 3]) -> f64 {
        b[0]
    }
}
