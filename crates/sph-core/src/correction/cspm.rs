//! Corrective smoothed particle method, Chen, Beraun & Carney (1999), Int. J. Numer. Meth.
//! Engng 46, 231: a Taylor expansion of phi about x_i, multiplied by W_ij and by each component
//! of grad_i W_ij in turn, keeping only the diagonal terms:
//!
//! - value:    phi_i = sum_j phi_j V_j W_ij / sum_j V_j W_ij (the normalised function; used by
//!   density summation);
//! - gradient: dphi/dx^a |_i = sum_j (phi_j - phi_i) V_j dW_ij/dx^a
//!   / sum_j (x_j - x_i)^a V_j dW_ij/dx^a (no sum over a: the diagonally normalised gradient,
//!   S_a / A_aa).
//!
//! Reproduces exactly: a constant (value and gradient), and the gradient of a linear field where
//! the off-diagonal moment A_xy vanishes (a lattice away from walls, where the support is
//! symmetric). Elsewhere (a disordered support) it is first-order inexact: the neglected A_xy
//! couples the two derivatives.
//! Cost: two moments per row, two divisions; cheaper than KGC.
//! Conservation: the normaliser is row i's own, so the momentum pair term
//! m_i V_j (sigma_j - sigma_i) . grad W_ij / A_i is not antisymmetric in i and j: total
//! momentum is conserved only where A is the same on both sides (the uniform lattice interior).
//! Condition number: max(A_xx, A_yy) / min(A_xx, A_yy); a row with either diagonal moment not
//! positive, or above the limit, falls back to SPH.

use super::{Correction, Moments, Scheme};

#[derive(Clone, Copy, Debug, Default)]
pub struct Cspm;

/// 1 / A_xx and 1 / A_yy.
#[derive(Clone, Copy, Debug, Default)]
pub struct CspmOp {
    inv_axx: f64,
    inv_ayy: f64,
}

impl Correction for Cspm {
    const SCHEME: Scheme = Scheme::Cspm;
    const SPH_FORMS: bool = false;
    const VALUE_CORRECTED: bool = true;
    const A: bool = true;
    const A_XY: bool = false;
    const VALUE: bool = false;
    type Op = CspmOp;

    #[inline(always)]
    fn operator(m: &Moments, _: f64, cond_limit: f64) -> Option<(CspmOp, f64)> {
        let (axx, ayy) = (m.a[0], m.a[2]);
        if !(axx > 0.0 && ayy > 0.0 && axx.is_finite() && ayy.is_finite()) {
            return None;
        }
        let cond = axx.max(ayy) / axx.min(ayy);
        let (ix, iy) = (1.0 / axx, 1.0 / ayy);
        (cond <= cond_limit && ix.is_finite() && iy.is_finite()).then_some((
            CspmOp {
                inv_axx: ix,
                inv_ayy: iy,
            },
            cond,
        ))
    }

    #[inline(always)]
    fn gradient(op: &CspmOp, _: f64, s: [f64; 2]) -> [f64; 2] {
        [s[0] * op.inv_axx, s[1] * op.inv_ayy]
    }

    #[inline(always)]
    fn value(_: &CspmOp, m: &Moments, b: [f64; 3]) -> f64 {
        if m.m00 > 0.0 {
            b[0] / m.m00
        } else {
            b[0]
        }
    }
}
