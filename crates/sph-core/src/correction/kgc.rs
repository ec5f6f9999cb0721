//! Kernel gradient correction, Bonet & Lok (1999), Comput. Methods Appl. Mech. Engrg 180, 97,
//! section 3: the kernel gradient renormalised by the 2 x 2 matrix
//! L_i = A_i^-1, A_i = sum_j V_j grad_i W_ij (x_j - x_i)^T, and used in the difference form:
//!
//! grad phi |_i = L_i sum_j (phi_j - phi_i) V_j grad_i W_ij.
//!
//! Reproduces exactly: the gradient of any linear field, on any distribution with a non-singular
//! A (first-order consistent gradient). Values are not corrected: density summation stays
//! sum_j m_j W_ij.
//! Cost: three moments per row and a 2 x 2 inverse; about the gradient sums of SPH plus 40 %.
//! Conservation: L_i belongs to row i, so the momentum pair term m_i V_j (sigma_j - sigma_i) .
//! L_i grad W_ij is not antisymmetric in i and j: total momentum is conserved only where L is
//! the same on both sides (the uniform lattice interior).
//! Condition number: the 1-norm condition number of A.

use super::{Correction, Moments, Scheme};

#[derive(Clone, Copy, Debug, Default)]
pub struct Kgc;

/// L = A^-1 as [xx, xy, yy] (symmetric).
#[derive(Clone, Copy, Debug, Default)]
pub struct KgcOp {
    l: [f64; 3],
}

impl Correction for Kgc {
    const SCHEME: Scheme = Scheme::Kgc;
    const SPH_FORMS: bool = false;
    const VALUE_CORRECTED: bool = false;
    const A: bool = true;
    const VALUE: bool = false;
    type Op = KgcOp;

    #[inline(always)]
    fn operator(m: &Moments, _: f64, cond_limit: f64) -> Option<(KgcOp, f64)> {
        let [xx, xy, yy] = m.a;
        let det = xx * yy - xy * xy;
        if !(det.is_finite() && det != 0.0) {
            return None;
        }
        let r = 1.0 / det;
        let l = [yy * r, -xy * r, xx * r];
        let norm = |a: f64, b: f64, c: f64| (a.abs() + b.abs()).max(b.abs() + c.abs());
        let cond = norm(xx, xy, yy) * norm(l[0], l[1], l[2]);
        let finite = l.iter().all(|v| v.is_finite());
        (finite && cond.is_finite() && cond <= cond_limit).then_some((KgcOp { l }, cond))
    }

    #[inline(always)]
    fn gradient(op: &KgcOp, _: f64, s: [f64; 2]) -> [f64; 2] {
        let [xx, xy, yy] = op.l;
        [xx * s[0] + xy * s[1], xy * s[0] + yy * s[1]]
    }

    #[inline(always)]
    fn value(_: &KgcOp, _: &Moments, b: [f64; 3]) -> f64 {
        b[0]
    }
}
