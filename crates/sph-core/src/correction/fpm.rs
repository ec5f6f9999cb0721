//! Finite Particle Method (paper eq. 18-22; Liu, Xie & Liu 2005; Liu & Liu 2006).
//!
//! Expanding phi to first order about x_i and taking the particle approximation with the basis
//! functions W_ij, dW_ij/dx and dW_ij/dy gives one 3 x 3 system per particle (eq. 22):
//!
//! ```text
//! | sum W V     sum x_ji W V     sum y_ji W V   | | phi_i   |   | sum phi_j W V   |
//! | sum W_x V   sum x_ji W_x V   sum y_ji W_x V | | phi_x,i | = | sum phi_j W_x V |
//! | sum W_y V   sum x_ji W_y V   sum y_ji W_y V | | phi_y,i |   | sum phi_j W_y V |
//! ```
//!
//! with x_ji = x_j - x_i, the sums over j including i itself. The lower right 2 x 2 block is
//! A. The matrix is the same for every field, so it is inverted once per particle and step and
//! applied to v_x, v_y (pass 1) and to sigma_xx, sigma_xy, sigma_yy (pass 2); subtracting phi_i
//! times the first column turns the right-hand side into the difference sums (T, S), which give
//! the same derivatives with less cancellation.
//!
//! Reproduces exactly: any linear field and its gradient, on any distribution with a
//! non-singular matrix (first-order consistent, second-order accurate); density summation then
//! reproduces a linear density field too.
//! Cost: eight moments per row and a 3 x 3 inverse; the value sums add one sum per field.
//! Conservation: the operator is row i's, so the momentum equation is not antisymmetric in i and
//! j: total momentum is conserved only where the matrix is the same on both sides (the uniform
//! lattice interior).
//! The system is inverted in scaled form (rows 2-3 times h, columns 2-3 divided by h), whose
//! entries are O(1) on any layout; its 1-norm condition number is the one reported and limited.

use super::{norm1_3, Correction, Moments, Moments4, Scheme};

#[derive(Clone, Copy, Debug, Default)]
pub struct Fpm;

/// The inverse of eq. 22's matrix, in physical units, row-major.
#[derive(Clone, Copy, Debug, Default)]
pub struct FpmOp {
    inv: [f64; 9],
}

/// Invert a 3 x 3 matrix (row-major) by cofactors; returns the inverse and the 1-norm
/// condition number, or `None` when the determinant vanishes or is not finite.
#[inline(always)]
pub fn invert3(m: &[f64; 9]) -> Option<([f64; 9], f64)> {
    let c00 = m[4] * m[8] - m[5] * m[7];
    let c01 = m[5] * m[6] - m[3] * m[8];
    let c02 = m[3] * m[7] - m[4] * m[6];
    let det = m[0] * c00 + m[1] * c01 + m[2] * c02;
    if !(det.is_finite() && det != 0.0) {
        return None;
    }
    let r = 1.0 / det;
    let inv = [
        c00 * r,
        (m[2] * m[7] - m[1] * m[8]) * r,
        (m[1] * m[5] - m[2] * m[4]) * r,
        c01 * r,
        (m[0] * m[8] - m[2] * m[6]) * r,
        (m[2] * m[3] - m[0] * m[5]) * r,
        c02 * r,
        (m[1] * m[6] - m[0] * m[7]) * r,
        (m[0] * m[4] - m[1] * m[3]) * r,
    ];
    let cond = norm1_3(m) * norm1_3(&inv);
    (cond.is_finite() && inv.iter().all(|v| v.is_finite())).then_some((inv, cond))
}

/// Four lanes, element by element: the same IEEE operations as on each alone.
type F4 = [f64; 4];

#[inline(always)]
fn mul4(a: F4, b: F4) -> F4 {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]]
}

#[inline(always)]
fn add4(a: F4, b: F4) -> F4 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

#[inline(always)]
fn sub4(a: F4, b: F4) -> F4 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

/// [`norm1_3`] of four matrices.
#[inline(always)]
fn norm1_3x4(a: &[F4; 9]) -> F4 {
    let col = |c: usize| {
        let abs = |v: F4| v.map(f64::abs);
        add4(add4(abs(a[c]), abs(a[3 + c])), abs(a[6 + c]))
    };
    let (s0, s1, s2) = (col(0), col(1), col(2));
    let n = |l: usize| 0.0_f64.max(s0[l]).max(s1[l]).max(s2[l]);
    [n(0), n(1), n(2), n(3)]
}

/// [`invert3`] of four matrices, lane for lane: the inverses, determinants and 1-norm
/// condition numbers, to be tested lane by lane as `invert3` tests them.
#[inline(always)]
fn invert3x4(m: &[F4; 9]) -> ([F4; 9], F4, F4) {
    let c00 = sub4(mul4(m[4], m[8]), mul4(m[5], m[7]));
    let c01 = sub4(mul4(m[5], m[6]), mul4(m[3], m[8]));
    let c02 = sub4(mul4(m[3], m[7]), mul4(m[4], m[6]));
    let det = add4(add4(mul4(m[0], c00), mul4(m[1], c01)), mul4(m[2], c02));
    let r = det.map(|d| 1.0 / d);
    let inv = [
        mul4(c00, r),
        mul4(sub4(mul4(m[2], m[7]), mul4(m[1], m[8])), r),
        mul4(sub4(mul4(m[1], m[5]), mul4(m[2], m[4])), r),
        mul4(c01, r),
        mul4(sub4(mul4(m[0], m[8]), mul4(m[2], m[6])), r),
        mul4(sub4(mul4(m[2], m[3]), mul4(m[0], m[5])), r),
        mul4(c02, r),
        mul4(sub4(mul4(m[1], m[6]), mul4(m[0], m[7])), r),
        mul4(sub4(mul4(m[0], m[4]), mul4(m[1], m[3])), r),
    ];
    let cond = mul4(norm1_3x4(m), norm1_3x4(&inv));
    (inv, det, cond)
}

/// Row i's scaled moment matrix (eq. 22, left-hand side; rows 2-3 times h, columns 2-3 over h),
/// row-major.
pub fn scaled_matrix(m: &Moments, h: f64) -> [f64; 9] {
    let ih = 1.0 / h;
    [
        m.m00,
        m.m01[0] * ih,
        m.m01[1] * ih,
        m.m10[0] * h,
        m.a[0],
        m.a[1],
        m.m10[1] * h,
        m.a[1],
        m.a[2],
    ]
}

impl Correction for Fpm {
    const SCHEME: Scheme = Scheme::Fpm;
    const SPH_FORMS: bool = false;
    const VALUE_CORRECTED: bool = true;
    const A: bool = true;
    const VALUE: bool = true;
    type Op = FpmOp;

    #[inline(always)]
    fn operator(m: &Moments, h: f64, cond_limit: f64) -> Option<(FpmOp, f64)> {
        let (s, cond) = invert3(&scaled_matrix(m, h)).filter(|&(_, c)| c <= cond_limit)?;
        // Back to physical units: M^-1 = D_c S^-1 D_r with D_c = diag(1, 1/h, 1/h) and
        // D_r = diag(1, h, h).
        let ih = 1.0 / h;
        let inv = [
            s[0],
            s[1] * h,
            s[2] * h,
            s[3] * ih,
            s[4],
            s[5],
            s[6] * ih,
            s[7],
            s[8],
        ];
        // A near-singular matrix can give an infinite or NaN entry that the norm misses.
        inv.iter()
            .all(|v| v.is_finite())
            .then_some((FpmOp { inv }, cond))
    }

    #[inline(always)]
    fn operators4(m: &Moments4, h: F4, cond_limit: f64) -> [Option<(FpmOp, f64)>; 4] {
        // As `operator` row by row: the scaled matrix, its inverse, the tests, the units.
        let ih = h.map(|h| 1.0 / h);
        let scaled = [
            m.m00,
            mul4(m.m01[0], ih),
            mul4(m.m01[1], ih),
            mul4(m.m10[0], h),
            m.a[0],
            m.a[1],
            mul4(m.m10[1], h),
            m.a[1],
            m.a[2],
        ];
        let (s, det, cond) = invert3x4(&scaled);
        // (Loops, not closures: a closure here would be compiled apart from the caller's
        // instruction set.)
        let mut out = [None; 4];
        for (l, o) in out.iter_mut().enumerate() {
            let (d, c) = (det[l], cond[l]);
            let mut usable = d.is_finite() && d != 0.0 && c.is_finite() && c <= cond_limit;
            for row in &s {
                usable &= row[l].is_finite();
            }
            if !usable {
                continue;
            }
            let (h, ih) = (h[l], ih[l]);
            let inv = [
                s[0][l],
                s[1][l] * h,
                s[2][l] * h,
                s[3][l] * ih,
                s[4][l],
                s[5][l],
                s[6][l] * ih,
                s[7][l],
                s[8][l],
            ];
            if inv.iter().all(|v| v.is_finite()) {
                *o = Some((FpmOp { inv }, c));
            }
        }
        out
    }

    #[inline(always)]
    fn gradient(op: &FpmOp, t: f64, s: [f64; 2]) -> [f64; 2] {
        let m = &op.inv;
        [
            m[3] * t + m[4] * s[0] + m[5] * s[1],
            m[6] * t + m[7] * s[0] + m[8] * s[1],
        ]
    }

    #[inline(always)]
    fn value(op: &FpmOp, _: &Moments, b: [f64; 3]) -> f64 {
        let m = &op.inv;
        m[0] * b[0] + m[1] * b[1] + m[2] * b[2]
    }
}
