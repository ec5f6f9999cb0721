//! Smoothing kernels W(r, h) in two dimensions.
//!
//! A kernel is a small `Copy` value behind the [`Kernel`] trait; the solver is generic over it
//! and monomorphised once per kernel ([`KernelKind`] is the run-time choice, matched once at the
//! top of a run). Every kernel is normalised exactly in 2-D: the integral of W over the plane is 1
//! (paper eq. 2), it is even (eq. 4) and has compact support `support() * h` (eq. 5).

mod cubic_spline;
mod wendland_c2;

pub use cubic_spline::CubicSpline;
pub use wendland_c2::WendlandC2;

use serde::{Deserialize, Serialize};

/// A radially symmetric 2-D smoothing kernel.
pub trait Kernel: Copy + Send + Sync + 'static {
    /// Support radius in units of h: W = 0 for r >= support() h.
    fn support(&self) -> f64;
    /// W(r, h) in 1/m^2.
    fn w(&self, r: f64, h: f64) -> f64;
    /// dW/dr in 1/m^3.
    fn dw_dr(&self, r: f64, h: f64) -> f64;
    /// W and (1/r) dW/dr together (the latter finite at r = 0), for the pair loop:
    /// grad_i W_ij = (x_i - x_j) (1/r) dW/dr.
    fn w_and_grad_factor(&self, r: f64, h: f64) -> (f64, f64) {
        self.pair(r, 1.0 / h)
    }
    /// The same as [`Kernel::w_and_grad_factor`] from 1/h: the pair loop's form, which keeps
    /// divisions out of the hot loop.
    fn pair(&self, r: f64, inv_h: f64) -> (f64, f64);
}

/// The run-time choice of kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    /// Monaghan & Lattanzio (1985) M4 cubic spline, the paper's kernel.
    #[default]
    CubicSpline,
    /// Wendland (1995) C2, support 2h.
    WendlandC2,
}

impl KernelKind {
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::CubicSpline => "cubic-spline",
            KernelKind::WendlandC2 => "wendland-c2",
        }
    }
}
