//! Smoothing kernels W(r, h) in two dimensions.
//!
//! A kernel is a small `Copy` value behind the [`Kernel`] trait. The run-time choice
//! [`KernelKind`] becomes a type exactly once, in [`KernelKind::visit`]; everything downstream
//! (the pair pass, the self term) is generic and monomorphised per kernel. Adding a kernel is one
//! file here and one arm of the [`KernelKind`] list.
//!
//! Every kernel is normalised exactly in 2-D: the integral of W over the plane is 1 (paper
//! eq. 2), it is even (eq. 4) and has compact support `SUPPORT * h` (eq. 5).

mod cubic_spline;
mod gaussian;
mod quintic_spline;
mod wendland_c2;
mod wendland_c4;

pub use cubic_spline::CubicSpline;
pub use gaussian::Gaussian;
pub use quintic_spline::QuinticSpline;
pub use wendland_c2::WendlandC2;
pub use wendland_c4::WendlandC4;

pub use crate::simd::Real;

/// A radially symmetric 2-D smoothing kernel.
pub trait Kernel: Copy + Send + Sync + Default + 'static {
    /// Support radius in units of h: W = 0 for r >= SUPPORT h.
    const SUPPORT: f64;
    /// Support radius in units of h (the constant, for callers holding a value).
    #[inline(always)]
    fn support(&self) -> f64 {
        Self::SUPPORT
    }
    /// W(r, h) in 1/m^2.
    fn w(&self, r: f64, h: f64) -> f64;
    /// dW/dr in 1/m^3.
    fn dw_dr(&self, r: f64, h: f64) -> f64;
    /// W and (1/r) dW/dr together at distance `r` for 1/h = `inv_h`, on one value or on four
    /// lanes; the second is finite at r = 0, so that grad_i W_ij = (x_i - x_j) (1/r) dW/dr
    /// holds for every pair. Branch-free (both pieces of a piecewise kernel are evaluated and
    /// one is selected), so that the pair pass runs on lanes with the same bits as on one value.
    fn pair_r<R: Real>(&self, r: R, inv_h: R) -> (R, R);
    /// [`Kernel::pair_r`] on one value.
    #[inline(always)]
    fn pair(&self, r: f64, inv_h: f64) -> (f64, f64) {
        self.pair_r(r, inv_h)
    }
    /// [`Kernel::pair`] from h.
    #[inline(always)]
    fn w_and_grad_factor(&self, r: f64, h: f64) -> (f64, f64) {
        self.pair(r, 1.0 / h)
    }
}

crate::choice! {
    /// The run-time choice of kernel.
    #[derive(Default)]
    pub enum KernelKind {
        /// Monaghan & Lattanzio (1985) M4 cubic spline, support 2h: the paper's kernel.
        #[default]
        CubicSpline = "cubic-spline",
        /// Morris, Fox & Zhu (1997) quintic spline, support 3h.
        QuinticSpline = "quintic-spline",
        /// Wendland (1995) C2, support 2h.
        WendlandC2 = "wendland-c2",
        /// Wendland (1995) C4, support 2h.
        WendlandC4 = "wendland-c4",
        /// Gaussian exp(-q^2) truncated at 3h and renormalised (Monaghan 1992).
        Gaussian = "gaussian",
    }
}

/// Something generic over the kernel: [`KernelKind::visit`] calls it with the chosen type.
pub trait KernelVisitor {
    type Output;
    fn visit<K: Kernel>(self, kernel: K) -> Self::Output;
}

impl KernelKind {
    /// Call `v` with this kernel as a type: the one place a kernel choice is matched.
    pub fn visit<V: KernelVisitor>(self, v: V) -> V::Output {
        match self {
            KernelKind::CubicSpline => v.visit(CubicSpline),
            KernelKind::QuinticSpline => v.visit(QuinticSpline),
            KernelKind::WendlandC2 => v.visit(WendlandC2),
            KernelKind::WendlandC4 => v.visit(WendlandC4),
            KernelKind::Gaussian => v.visit(Gaussian),
        }
    }

    /// Support radius in units of h.
    pub fn support(self) -> f64 {
        struct Support;
        impl KernelVisitor for Support {
            type Output = f64;
            fn visit<K: Kernel>(self, _: K) -> f64 {
                K::SUPPORT
            }
        }
        self.visit(Support)
    }

    /// The kernel's W(r, h) as a plain function (for diagnostics off the hot path).
    pub fn w_fn(self) -> fn(f64, f64) -> f64 {
        struct WFn;
        impl KernelVisitor for WFn {
            type Output = fn(f64, f64) -> f64;
            fn visit<K: Kernel>(self, _: K) -> Self::Output {
                |r, h| K::default().w(r, h)
            }
        }
        self.visit(WFn)
    }

    /// W(0, h): the self term of the density sum and of the FPM moment matrix.
    pub fn w0(self, h: f64) -> f64 {
        (self.w_fn())(0.0, h)
    }
}
