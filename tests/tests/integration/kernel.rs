//! The smoothing kernels: normalisation, derivative, gradient factor, compact support and the
//! gradient moment, for every kernel and at two very different smoothing lengths (the paper's
//! h = 2.75e-5 m and h = 1), so that a wrong power of h in a normalisation shows.

use sph_core::kernel::{CubicSpline, Kernel, WendlandC2};
use sph_tests::simpson;
use std::f64::consts::PI;

const HS: [f64; 2] = [2.75e-5, 1.0];

/// Everything a kernel says at (r, h): (W, dW/dr, w_and_grad_factor, support).
type Eval = (f64, f64, (f64, f64), f64);
type KernelFn = Box<dyn Fn(f64, f64) -> Eval>;

fn kernels() -> Vec<(&'static str, KernelFn)> {
    fn wrap<K: Kernel>(k: K) -> KernelFn {
        Box::new(move |r, h| {
            (
                k.w(r, h),
                k.dw_dr(r, h),
                k.w_and_grad_factor(r, h),
                k.support(),
            )
        })
    }
    vec![
        ("cubic spline", wrap(CubicSpline)),
        ("Wendland C2", wrap(WendlandC2)),
    ]
}

/// Radial integral over [0, 2h] split at r = h: both kernels are polynomials on [0, h] and on
/// [h, 2h] (the cubic spline changes formula at q = 1), so Simpson on each piece converges at
/// h^4 with no kink inside a panel. The integrands r W (degree <= 6) are integrated to ~1e-14
/// with 400 panels per piece.
fn radial(f: impl Fn(f64) -> f64, h: f64) -> f64 {
    simpson(&f, 0.0, h, 400) + simpson(&f, h, 2.0 * h, 400)
}

#[test]
fn support_is_two_h_for_both_kernels() {
    for (name, k) in kernels() {
        assert_eq!(k(0.5, 1.0).3, 2.0, "{name}: support()");
    }
}

#[test]
fn normalised_in_two_dimensions_polar() {
    // Integral of W over the plane = 2 pi int_0^{2h} r W(r) dr. Tolerance 1e-10: the quadrature
    // error is ~1e-14 (see `radial`); a wrong 2-D constant (e.g. the 1-D or 3-D sigma) misses
    // by tens of percent.
    for (name, k) in kernels() {
        for h in HS {
            let integral = radial(|r| 2.0 * PI * r * k(r, h).0, h);
            assert!(
                (integral - 1.0).abs() < 1e-10,
                "{name}, h = {h}: int W dA = {integral}"
            );
        }
    }
}

#[test]
fn normalised_in_two_dimensions_grid() {
    // An independent check that does not assume radial symmetry of the quadrature: midpoint rule
    // on a 600 x 600 grid over [-2h, 2h]^2. W is C2 (cubic spline, also at q = 2) or C4
    // (Wendland), so the midpoint error is O(cell^2) times the integral of the Laplacian of W,
    // which vanishes for a compactly supported W; observed error < 1e-8, tolerance 1e-6.
    let n = 600;
    for (name, k) in kernels() {
        for h in HS {
            let cell = 4.0 * h / n as f64;
            let mut sum = 0.0;
            let mut moment = 0.0;
            for a in 0..n {
                let x = -2.0 * h + (a as f64 + 0.5) * cell;
                for b in 0..n {
                    let y = -2.0 * h + (b as f64 + 0.5) * cell;
                    let r = (x * x + y * y).sqrt();
                    let (w, f) = k(r, h).2;
                    sum += w;
                    // dW/dx = x (1/r) dW/dr: the gradient moment int x dW/dx dA = -1.
                    moment += x * x * f;
                }
            }
            let (sum, moment) = (sum * cell * cell, moment * cell * cell);
            assert!(
                (sum - 1.0).abs() < 1e-6,
                "{name}, h = {h}: grid int W dA = {sum}"
            );
            assert!(
                (moment + 1.0).abs() < 1e-6,
                "{name}, h = {h}: grid int x dW/dx dA = {moment}"
            );
        }
    }
}

#[test]
fn gradient_moment_is_minus_one() {
    // int x dW/dx dA = int_0^{2h} int_0^{2pi} r cos(t) cos(t) W'(r) r dt dr = pi int r^2 W'(r) dr,
    // which is -int W dA = -1 by parts (W(2h) = 0). This is the continuous first-order
    // consistency condition behind eq. 8. The integrand r^2 W' is polynomial on each piece, so
    // the same 1e-10 tolerance as the normalisation applies.
    for (name, k) in kernels() {
        for h in HS {
            let m = PI * radial(|r| r * r * k(r, h).1, h);
            assert!(
                (m + 1.0).abs() < 1e-10,
                "{name}, h = {h}: int x dW/dx dA = {m}"
            );
        }
    }
}

#[test]
fn dw_dr_matches_central_difference() {
    // Central difference with step eps = 1e-5 h: truncation ~ eps^2 W''' ~ 1e-10 and round-off
    // ~ 1e-16 W / eps ~ 1e-11, both relative to max |dW/dr| ~ W(0) / h; tolerance 1e-8 of that
    // scale. A wrong factor or sign in dW/dr errs by O(1) of the scale.
    for (name, k) in kernels() {
        for h in HS {
            let eps = 1e-5 * h;
            let scale = (0..=200)
                .map(|i| k(i as f64 * 0.01 * h, h).1.abs())
                .fold(0.0, f64::max);
            assert!(scale > 0.0);
            for i in 1..200 {
                // Points through [0, 2h), including q = 1 (the cubic spline's joint) and 2h - eps.
                let r = (i as f64 * 0.01 * h).min(2.0 * h - 2.0 * eps);
                let fd = (k(r + eps, h).0 - k(r - eps, h).0) / (2.0 * eps);
                let d = k(r, h).1;
                assert!(
                    (fd - d).abs() < 1e-8 * scale,
                    "{name}, h = {h}, r/h = {}: dW/dr = {d}, finite difference {fd}",
                    r / h
                );
            }
        }
    }
}

#[test]
fn grad_factor_is_dw_dr_over_r_and_finite_at_zero() {
    for (name, k) in kernels() {
        for h in HS {
            for i in 1..400 {
                let r = i as f64 * 0.005 * h;
                let (w, dw, (w2, f), _) = k(r, h);
                // Same formulas rearranged: agreement to a few ulps; 1e-12 relative.
                assert!(
                    (w2 - w).abs() <= 1e-12 * w.abs(),
                    "{name}, h = {h}, r/h = {}: W {w} vs {w2}",
                    r / h
                );
                let expect = dw / r;
                assert!(
                    (f - expect).abs() <= 1e-12 * expect.abs(),
                    "{name}, h = {h}, r/h = {}: (1/r) dW/dr {f} vs {expect}",
                    r / h
                );
            }
            // At r = 0 the factor is the finite limit of W'(r) / r (W' vanishes linearly):
            // compare with r = 1e-7 h, where the O(r/h) change of W'/r is ~1e-7 relative.
            let (w0, f0) = k(0.0, h).2;
            assert!(
                w0.is_finite() && w0 > 0.0 && f0.is_finite() && f0 < 0.0,
                "{name}: at r = 0: W {w0}, factor {f0}"
            );
            let r = 1e-7 * h;
            let lim = k(r, h).1 / r;
            assert!(
                (f0 - lim).abs() <= 1e-6 * lim.abs(),
                "{name}, h = {h}: factor at 0 {f0} vs limit {lim}"
            );
            assert_eq!(w0, k(0.0, h).0, "{name}: W(0) from both entry points");
        }
    }
}

#[test]
fn zero_beyond_support_and_positive_inside() {
    for (name, k) in kernels() {
        for h in HS {
            for r in [2.0 * h, 2.0 * h * (1.0 + 1e-12), 2.5 * h, 10.0 * h, 1e6 * h] {
                let (w, dw, (w2, f), _) = k(r, h);
                assert_eq!(
                    (w, dw, w2, f),
                    (0.0, 0.0, 0.0, 0.0),
                    "{name}, h = {h}, r/h = {}",
                    r / h
                );
            }
            for i in 0..200 {
                let r = i as f64 * 0.01 * h;
                let (w, dw, _, _) = k(r, h);
                assert!(
                    w > 0.0,
                    "{name}, h = {h}, r/h = {}: W = {w} must be positive inside the support",
                    r / h
                );
                assert!(
                    dw <= 0.0,
                    "{name}, h = {h}, r/h = {}: W must not increase with r (dW/dr = {dw})",
                    r / h
                );
            }
            // Continuity at the edge of the support: W just inside is tiny (it vanishes as (2 - q)^3).
            let inside = k(2.0 * h * (1.0 - 1e-4), h).0;
            assert!(
                inside < 1e-10 * k(0.0, h).0,
                "{name}: W jumps at the support edge ({inside})"
            );
        }
    }
}
