//! The particle approximation of the derivatives in eq. 11 as a policy over the pair weights.
//!
//! Every scheme reads the same sums of a row i over its neighbours j, with V_j = m_j / rho_j,
//! d = x_i - x_j and grad_i W_ij = d f_ij ([`crate::pairs`]):
//!
//! - the gradient sums  S(phi) = sum_j (phi_j - phi_i) V_j grad_i W_ij   (2 components);
//! - the value sums     T(phi) = sum_j (phi_j - phi_i) V_j W_ij          (FPM only);
//! - the moments of the distribution, [`Moments`]: A = sum_j V_j grad_i W_ij (x_j - x_i)^T
//!   (2 x 2, symmetric for a radial kernel) and, for FPM, the first row and column of eq. 22.
//!
//! A first-order Taylor expansion of phi about x_i gives S = A grad phi (+ the value coupling
//! of FPM), so a scheme is a choice of how to invert that relation: none (conventional SPH, eq. 14),
//! the diagonal of A (CSPM), A (KGC) or the whole 3 x 3 system (FPM, eq. 22). The scheme
//! turns a row's moments into an operator once per row and step ([`Correction::operator`]),
//! and applies it to every field the step differentiates: the velocity (pass 1: velocity gradient,
//! div v) and the stress (pass 2: div sigma). A row whose moments do not give a usable operator
//! (singular, or a condition number above the configured limit) falls back to conventional SPH for
//! that step, and is counted.
//!
//! Adding a scheme is one file here with a [`Correction`], one [`Scheme`] arm and its line in
//! [`Scheme::visit`].

pub mod cspm;
pub mod fpm;
pub mod kgc;
pub mod sph;

pub use cspm::Cspm;
pub use fpm::Fpm;
pub use kgc::Kgc;
pub use sph::Sph;

crate::choice! {
    /// The particle approximation of the derivatives (the command line's `--scheme`).
    #[derive(Default)]
    pub enum Scheme {
        /// Conventional SPH, paper eq. 14.
        #[default]
        Sph = "sph",
        /// Corrective SPH (Chen, Beraun & Carney 1999): normalised value, diagonally normalised
        /// gradient.
        Cspm = "cspm",
        /// Kernel gradient correction (Bonet & Lok 1999): grad W renormalised by a 2 x 2 matrix.
        Kgc = "kgc",
        /// Finite Particle Method, paper eq. 22 (Liu, Xie & Liu 2005).
        Fpm = "fpm",
    }
}

/// The moments of row i's distribution (with V_j, W_ij, grad_i W_ij of its entries).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    /// sum_j V_j W_ij, the self term included: the zeroth moment (eq. 6 with f = 1).
    pub m00: f64,
    /// sum_j V_j W_ij (x_j - x_i): the first row of eq. 22 beyond its first entry.
    pub m01: [f64; 2],
    /// sum_j V_j grad_i W_ij: the first column of eq. 22 below its first entry.
    pub m10: [f64; 2],
    /// A = sum_j V_j grad_i W_ij (x_j - x_i)^T as [xx, xy, yy] (A is symmetric).
    pub a: [f64; 3],
}

/// The moments of four rows (a group of the neighbour list), component by component: lane l is
/// row l's [`Moments`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments4 {
    pub m00: [f64; 4],
    pub m01: [[f64; 4]; 2],
    pub m10: [[f64; 4]; 2],
    pub a: [[f64; 4]; 3],
}

impl Moments4 {
    /// Row l's moments.
    #[inline(always)]
    pub fn row(&self, l: usize) -> Moments {
        Moments {
            m00: self.m00[l],
            m01: [self.m01[0][l], self.m01[1][l]],
            m10: [self.m10[0][l], self.m10[1][l]],
            a: [self.a[0][l], self.a[1][l], self.a[2][l]],
        }
    }
}

/// A consistency correction. The per-entry work is the same for all (see the module comment);
/// what differs is which moments they need and how they turn them into an operator.
pub trait Correction: Copy + Default + Send + Sync + 'static {
    const SCHEME: Scheme;
    /// Use eq. 14's own forms: the continuity equation with m_j and the momentum equation
    /// symmetric in i and j, instead of -rho div v and div sigma from corrected gradients.
    const SPH_FORMS: bool;
    /// Needs A.
    const A: bool;
    /// Needs A's off-diagonal entry (only CSPM does not).
    const A_XY: bool = true;
    /// Does density summation's value differ from the plain sum (CSPM, FPM)?
    const VALUE_CORRECTED: bool;
    /// Needs the value moments and value sums (the coupled 3 x 3 system).
    const VALUE: bool;
    /// What a row keeps of its operator from pass 1 to pass 2.
    type Op: Copy + Default + Send + Sync + std::fmt::Debug;
    /// The row's operator from its moments (`h` the row's smoothing length, for scaling), with
    /// its condition number; `None` when it is unusable (the row falls back to SPH).
    fn operator(m: &Moments, h: f64, cond_limit: f64) -> Option<(Self::Op, f64)>;
    /// [`Correction::operator`] of four rows at once, to the bit the same row by row; a scheme
    /// whose operator is costly computes it lane-wise, so that the compiler vectorises it.
    #[inline(always)]
    fn operators4(m: &Moments4, h: [f64; 4], cond_limit: f64) -> [Option<(Self::Op, f64)>; 4] {
        // Written out, not `array::from_fn`: a closure would be compiled apart from the pass's
        // instruction set.
        let op = |l: usize| Self::operator(&m.row(l), h[l], cond_limit);
        [op(0), op(1), op(2), op(3)]
    }
    /// grad phi from the value sum `t` (0 unless `VALUE`) and the gradient sums `s`.
    fn gradient(op: &Self::Op, t: f64, s: [f64; 2]) -> [f64; 2];
    /// phi_i from the plain sums b = (sum_j phi_j V_j W_ij with the self term,
    /// sum_j phi_j V_j grad_i W_ij): density summation's value.
    fn value(op: &Self::Op, m: &Moments, b: [f64; 3]) -> f64;
}

/// Something generic over the correction: [`Scheme::visit`] calls it.
pub trait CorrectionVisitor {
    type Output;
    fn visit<C: Correction>(self) -> Self::Output;
}

impl Scheme {
    /// Call `v` with this scheme's correction as a type: the one place a scheme becomes code.
    pub fn visit<V: CorrectionVisitor>(self, v: V) -> V::Output {
        match self {
            Scheme::Sph => v.visit::<Sph>(),
            Scheme::Cspm => v.visit::<Cspm>(),
            Scheme::Kgc => v.visit::<Kgc>(),
            Scheme::Fpm => v.visit::<Fpm>(),
        }
    }

    /// Does the scheme correct the kernel (and so report a condition number per row)?
    pub fn corrects(self) -> bool {
        self != Scheme::Sph
    }
}

/// The 1-norm of a row-major 3 x 3 matrix.
#[inline(always)]
pub(crate) fn norm1_3(a: &[f64; 9]) -> f64 {
    (0..3)
        .map(|c| a[c].abs() + a[3 + c].abs() + a[6 + c].abs())
        .fold(0.0, f64::max)
}
