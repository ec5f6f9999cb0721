//! The smoothing kernels, every one in `KernelKind::ALL` (turned into a type by
//! `KernelKind::visit`, so a new kernel is covered without editing this file), each at the
//! paper's h = 2.75e-5 m and at h = 1, so that a wrong power of h shows.
//!
//! Kernels: cubic spline (Monaghan & Lattanzio 1985), quintic spline (Morris, Fox & Zhu 1997),
//! Wendland C2 and C4 (Wendland 1995; 2-D constants of Dehnen & Aly 2012), Gaussian truncated
//! at 3h and renormalised (Monaghan 1992).
//!
//! What each test guards:
//! - `normalised_polar_quadrature`: int W dA = 1 to 1e-10 (eq. 2): the 2-D constant sigma, its
//!   power of h and the polynomial coefficients.
//! - `normalised_grid_sum`: the same, and the gradient moment, by a Cartesian midpoint sum of
//!   `w_and_grad_factor` (no radial symmetry assumed): sigma and grad W = x (1/r) dW/dr as the
//!   pair pass uses them.
//! - `gradient_moment_quadrature`: int x dW/dx dA = -1 (first-order consistency behind eq. 8;
//!   the Gaussian's value includes the boundary term of its jump): sign and scale of dW/dr.
//! - `compact_support_and_positive_inside`: W, dW/dr and `pair` vanish at and beyond
//!   SUPPORT h (eq. 5), W > 0 and dW/dr < 0 inside, W continuous at the cut (Gaussian: jumps
//!   by e^-9 W(0)): the value of SUPPORT and the cut-off comparisons.
//! - `dw_dr_matches_central_difference`: dW/dr is the derivative of W (sign, factor, power of h).
//! - `pair_matches_w_and_dw_dr_over_r`: the branch-free `pair` against `w` and `dw_dr`, and its
//!   finite r = 0 value against the limit of (1/r) dW/dr.
//! - `kernel_kind_names_support_w0_and_serde`: the run-time choice: names, support(), w0(),
//!   w_fn(), serde round trip.

use sph_core::kernel::{Kernel, KernelKind, KernelVisitor};
use sph_tests::simpson;
use std::f64::consts::PI;

const HS: [f64; 2] = [2.75e-5, 1.0];

/// Smoothing lengths for which SUPPORT h and 1/h are exact (powers of two; 2^-15 m is the
/// paper's scale), so that r = SUPPORT h lies exactly on the cut for every entry point.
const EXACT_HS: [f64; 2] = [1.0, 1.0 / 32768.0];

/// The trait's methods behind a vtable, so that one loop covers every kernel.
trait Dyn {
    /// `K::SUPPORT`, the associated constant.
    fn support_const(&self) -> f64;
    fn support(&self) -> f64;
    fn w(&self, r: f64, h: f64) -> f64;
    fn dw_dr(&self, r: f64, h: f64) -> f64;
    fn pair(&self, r: f64, inv_h: f64) -> (f64, f64);
    fn w_and_grad_factor(&self, r: f64, h: f64) -> (f64, f64);
}

impl<K: Kernel> Dyn for K {
    fn support_const(&self) -> f64 {
        K::SUPPORT
    }
    fn support(&self) -> f64 {
        Kernel::support(self)
    }
    fn w(&self, r: f64, h: f64) -> f64 {
        Kernel::w(self, r, h)
    }
    fn dw_dr(&self, r: f64, h: f64) -> f64 {
        Kernel::dw_dr(self, r, h)
    }
    fn pair(&self, r: f64, inv_h: f64) -> (f64, f64) {
        Kernel::pair(self, r, inv_h)
    }
    fn w_and_grad_factor(&self, r: f64, h: f64) -> (f64, f64) {
        Kernel::w_and_grad_factor(self, r, h)
    }
}

struct Erase;

impl KernelVisitor for Erase {
    type Output = Box<dyn Dyn>;
    fn visit<K: Kernel>(self, kernel: K) -> Box<dyn Dyn> {
        Box::new(kernel)
    }
}

/// Every kernel, as its kind and its methods.
fn kernels() -> impl Iterator<Item = (KernelKind, Box<dyn Dyn>)> {
    KernelKind::ALL
        .iter()
        .map(|&kind| (kind, kind.visit(Erase)))
}

/// What is known in closed form about a kernel's cut, stated per kernel so that a new kernel
/// must declare it (the match has no wildcard).
struct Cut {
    /// W just inside SUPPORT h over W(0): 0 for a kernel continuous at the cut.
    jump: f64,
    /// int x dW/dx dA with the derivative inside the support: -1 + pi (SUPPORT h)^2 W(SUPPORT h-)
    /// by parts, so -1 for a kernel continuous at the cut.
    moment: f64,
}

fn cut(kind: KernelKind) -> Cut {
    match kind {
        KernelKind::CubicSpline
        | KernelKind::QuinticSpline
        | KernelKind::WendlandC2
        | KernelKind::WendlandC4 => Cut {
            jump: 0.0,
            moment: -1.0,
        },
        // sigma = 1 / (pi h^2 (1 - e^-9)): the boundary term is pi 9 h^2 sigma e^-9.
        KernelKind::Gaussian => {
            let e9 = (-9.0f64).exp();
            Cut {
                jump: e9,
                moment: -1.0 + 9.0 * e9 / (1.0 - e9),
            }
        }
    }
}

/// Simpson panels per unit of q.
const PANELS: usize = 1000;

/// int_0^{SUPPORT h} g(r) dr by Simpson, split at r = h, 2h, ...: the splines' joints are at
/// q = 1 and 2, so every piece is a polynomial (or, for the Gaussian, analytic) and Simpson
/// converges as panel^4. The last node is 1e-14 of the support inside the cut, so that it takes
/// the limit from inside for a kernel that jumps there; the sliver left out is < 1e-16.
fn radial(g: impl Fn(f64) -> f64, support: f64, h: f64) -> f64 {
    let end = support * h * (1.0 - 1e-14);
    (0..support.ceil() as usize)
        .map(|k| {
            let a = k as f64 * h;
            simpson(&g, a, ((k + 1) as f64 * h).min(end), PANELS)
        })
        .sum()
}

#[test]
fn normalised_polar_quadrature() {
    // int W dA = 2 pi int_0^{SUPPORT h} r W dr. Simpson's error on these pieces (polynomials of
    // degree <= 9, or the analytic Gaussian; 1000 panels per unit of q) is ~ panel^4 max|g''''|
    // / 180, measured below 4e-13. Tolerance 1e-10: 250 times that, while a wrong constant or
    // power of h misses by far more (sigma off by 0.1% misses by 1e-3).
    for (kind, k) in kernels() {
        for h in HS {
            let integral = radial(|r| 2.0 * PI * r * k.w(r, h), k.support(), h);
            assert!(
                (integral - 1.0).abs() < 1e-10,
                "{kind}, h = {h}: int W dA = {integral}"
            );
        }
    }
}

#[test]
fn normalised_grid_sum() {
    // Midpoint sum over [-SUPPORT h, SUPPORT h]^2 with cell h / 150. The kernels continuous at
    // the cut are C^2 or smoother there and vanish at the box edges, so the error is small
    // (measured <= 1.3e-10); for the Gaussian the cells cut by its jump at 3h dominate
    // (measured 2.2e-8 for the integral, 2.0e-7 for the moment). Tolerance 1e-6: 5 times the
    // worst, while a wrong sigma, power of h or grad factor misses by far more.
    for (kind, k) in kernels() {
        let cut = cut(kind);
        for h in HS {
            let s = k.support();
            let n = (300.0 * s) as usize;
            let cell = 2.0 * s * h / n as f64;
            let (mut sum, mut moment) = (0.0, 0.0);
            for a in 0..n {
                let x = -s * h + (a as f64 + 0.5) * cell;
                for b in 0..n {
                    let y = -s * h + (b as f64 + 0.5) * cell;
                    let (w, f) = k.w_and_grad_factor((x * x + y * y).sqrt(), h);
                    sum += w;
                    // dW/dx = x (1/r) dW/dr.
                    moment += x * x * f;
                }
            }
            let (sum, moment) = (sum * cell * cell, moment * cell * cell);
            assert!(
                (sum - 1.0).abs() < 1e-6,
                "{kind}, h = {h}: grid int W dA = {sum}"
            );
            assert!(
                (moment - cut.moment).abs() < 1e-6,
                "{kind}, h = {h}: grid int x dW/dx dA = {moment}, expected {}",
                cut.moment
            );
        }
    }
}

#[test]
fn gradient_moment_quadrature() {
    // int x dW/dx dA = int_0^{SUPPORT h} int_0^{2 pi} cos^2(t) W'(r) r^2 dt dr = pi int r^2 W' dr
    // = pi [r^2 W] - int W dA by parts: -1 when W vanishes at the cut, and
    // -1 + 9 e^-9 / (1 - e^-9) = -0.998889 for the truncated Gaussian (its jump). Same quadrature
    // and tolerance as the normalisation; a sign error in dW/dr gives +1.
    for (kind, k) in kernels() {
        let expected = cut(kind).moment;
        for h in HS {
            let m = PI * radial(|r| r * r * k.dw_dr(r, h), k.support(), h);
            assert!(
                (m - expected).abs() < 1e-10,
                "{kind}, h = {h}: int x dW/dx dA = {m}, expected {expected}"
            );
        }
    }
}

#[test]
fn compact_support_and_positive_inside() {
    for (kind, k) in kernels() {
        let (s, jump) = (k.support(), cut(kind).jump);
        for h in HS.into_iter().chain(EXACT_HS) {
            let w0 = k.w(0.0, h);
            let f0 = k.pair(0.0, 1.0 / h).1.abs();
            let exact = EXACT_HS.contains(&h);
            // Beyond the cut, and on it where SUPPORT h and 1/h are exact: exactly zero from
            // every entry point (W = 0 for r >= SUPPORT h, the comparison is inclusive).
            let mut outside = vec![s * h * (1.0 + 1e-12), 1.5 * s * h, 10.0 * s * h, 1e6 * h];
            if exact {
                outside.push(s * h);
            }
            for r in outside {
                assert_eq!(
                    (
                        k.w(r, h),
                        k.dw_dr(r, h),
                        k.pair(r, 1.0 / h),
                        k.w_and_grad_factor(r, h)
                    ),
                    (0.0, 0.0, (0.0, 0.0), (0.0, 0.0)),
                    "{kind}, h = {h}, r/h = {}: not zero outside the support",
                    r / h
                );
            }
            // Just inside: W > 0 from both entry points, and W / W(0) is the kernel's jump
            // (0 for a kernel continuous at the cut, where W ~ (1e-12)^3 W(0) or less).
            let r_in = s * h * (1.0 - 1e-12);
            let (w_in, dw_in) = (k.w(r_in, h), k.dw_dr(r_in, h));
            let (pw_in, pf_in) = k.pair(r_in, 1.0 / h);
            assert!(
                w_in > 0.0 && pw_in > 0.0,
                "{kind}, h = {h}: W = {w_in}, pair W = {pw_in} just inside the support"
            );
            assert!(
                (w_in / w0 - jump).abs() < 1e-9,
                "{kind}, h = {h}: W / W(0) = {} just inside the cut, expected {jump}",
                w_in / w0
            );
            // Where SUPPORT h is not exact (S = 3, h = 2.75e-5: the float S h is one ulp inside
            // the cut, and r / h and r * (1/h) round to opposite sides of S), the kernel at
            // r = S h is either its outside value 0 or its value just inside; for a kernel
            // continuous at the cut both are ~0.
            if !exact {
                let r = s * h;
                let either = |v: f64, inside: f64, scale: f64| {
                    v.abs() <= 1e-12 * scale
                        || (v - inside).abs() <= 1e-9 * inside.abs() + 1e-12 * scale
                };
                let (pw, pf) = k.pair(r, 1.0 / h);
                assert!(
                    either(k.w(r, h), w_in, w0)
                        && either(k.dw_dr(r, h), dw_in, f0 * h)
                        && either(pw, pw_in, w0)
                        && either(pf, pf_in, f0),
                    "{kind}, h = {h}: at r = SUPPORT h: W {}, dW/dr {}, pair ({pw}, {pf})",
                    k.w(r, h),
                    k.dw_dr(r, h)
                );
            }
            // Inside: W > 0 and decreasing.
            for i in 0..400 {
                let r = i as f64 / 400.0 * s * h;
                let (w, dw, pw) = (k.w(r, h), k.dw_dr(r, h), k.pair(r, 1.0 / h).0);
                assert!(
                    w > 0.0 && pw > 0.0,
                    "{kind}, h = {h}, r/h = {}: W = {w}, pair W = {pw} inside the support",
                    r / h
                );
                assert!(
                    i == 0 || dw < 0.0,
                    "{kind}, h = {h}, r/h = {}: dW/dr = {dw} inside the support",
                    r / h
                );
            }
        }
    }
}

#[test]
fn dw_dr_matches_central_difference() {
    // Central difference with step eps = 1e-5 h at 400 points in (0, SUPPORT h), skipping any
    // within 10 eps of an integer q (the joints, where W'' or W jumps). Truncation
    // ~ eps^2 W''' / 6 ~ 1e-10 and round-off ~ 1e-16 W(0) / eps ~ 1e-11, both relative to the
    // scale max |dW/dr| ~ W(0) / h (measured <= 2.6e-10): tolerance 1e-8 of that scale. A wrong
    // sign, factor or power of h errs by O(1) of the scale. W'(0) = 0 for an even, smooth kernel.
    for (kind, k) in kernels() {
        let s = k.support();
        for h in HS {
            let eps = 1e-5 * h;
            let scale = (0..=1000)
                .map(|i| k.dw_dr(i as f64 / 1000.0 * s * h, h).abs())
                .fold(0.0, f64::max);
            assert!(scale > 0.0, "{kind}: dW/dr vanishes");
            assert!(
                k.dw_dr(0.0, h).abs() <= 1e-12 * scale,
                "{kind}, h = {h}: dW/dr(0) = {}",
                k.dw_dr(0.0, h)
            );
            let mut checked = 0;
            for i in 0..400 {
                let q = (i as f64 + 0.5) / 400.0 * s;
                if (q - q.round()).abs() < 10.0 * eps / h {
                    continue;
                }
                let r = q * h;
                let fd = (k.w(r + eps, h) - k.w(r - eps, h)) / (2.0 * eps);
                let d = k.dw_dr(r, h);
                assert!(
                    (fd - d).abs() < 1e-8 * scale,
                    "{kind}, h = {h}, r/h = {q}: dW/dr = {d}, central difference {fd}"
                );
                checked += 1;
            }
            assert!(checked > 390);
        }
    }
}

#[test]
fn pair_matches_w_and_dw_dr_over_r() {
    for (kind, k) in kernels() {
        let s = k.support();
        for h in HS {
            let inv_h = 1.0 / h;
            // r > 0: a grid of step 0.005 h, which includes the joints q = 1, 2 (where `pair`
            // selects between two pieces), and points approaching the cut. The same formulas
            // rearranged: agreement to a few ulps, 1e-12 relative. Near the cut q = r / h and
            // r * (1/h) differ by an ulp or two of q, which W ~ (S - q)^k (k <= 6) amplifies by
            // k / (S - q): hence the added 1e-14 / (1 - q/S), 4 times that bound.
            let n = (s / 0.005).round() as usize;
            let near_cut = (3..=9).map(|j| s * h * (1.0 - 10f64.powi(-j)));
            for r in (1..n).map(|i| i as f64 * 0.005 * h).chain(near_cut) {
                let rel = 1e-12 + 1e-14 / (1.0 - r / (s * h));
                let (w, f) = k.pair(r, inv_h);
                assert_eq!((w, f), k.w_and_grad_factor(r, h));
                let (w_ref, f_ref) = (k.w(r, h), k.dw_dr(r, h) / r);
                assert!(
                    (w - w_ref).abs() <= rel * w_ref.abs(),
                    "{kind}, h = {h}, r/h = {}: pair W {w} vs w {w_ref}",
                    r / h
                );
                assert!(
                    (f - f_ref).abs() <= rel * f_ref.abs(),
                    "{kind}, h = {h}, r/h = {}: pair (1/r) dW/dr {f} vs {f_ref}",
                    r / h
                );
            }
            // r = 0: W(0) and the finite limit of W'(r) / r (W' vanishes linearly). Compared
            // with r = 1e-6 h, where W'/r differs from its limit by at most 1.5 q (Wendland C2's
            // (1 - q/2)^3 is the steepest): tolerance 1e-5 relative; a wrong factor, sign or
            // power of h at r = 0 errs by O(1).
            let (w0, f0) = k.pair(0.0, inv_h);
            let r = 1e-6 * h;
            let lim = k.dw_dr(r, h) / r;
            assert!(
                f0.is_finite() && f0 < 0.0 && (f0 - lim).abs() <= 1e-5 * lim.abs(),
                "{kind}, h = {h}: pair factor at r = 0 is {f0}, limit of (1/r) dW/dr {lim}"
            );
            assert!(
                (w0 - k.w(0.0, h)).abs() <= 1e-12 * w0,
                "{kind}, h = {h}: pair W(0) {w0} vs w {}",
                k.w(0.0, h)
            );
        }
    }
}

#[test]
fn kernel_kind_names_support_w0_and_serde() {
    assert!(!KernelKind::ALL.is_empty());
    let mut names: Vec<&str> = KernelKind::ALL.iter().map(|k| k.name()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(
        names.len(),
        KernelKind::ALL.len(),
        "kernel names not unique"
    );
    for (kind, k) in kernels() {
        let name = kind.name();
        // kebab-case: lower-case words of letters and digits joined by single hyphens.
        assert!(
            name.split('-').all(|word| {
                word.starts_with(|c: char| c.is_ascii_lowercase())
                    && word
                        .chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit())
            }),
            "{name:?} is not kebab-case"
        );
        assert_eq!(kind.to_string(), name);
        assert_eq!(name.parse::<KernelKind>(), Ok(kind));
        assert_eq!(kind.support(), k.support_const(), "{name}: support()");
        assert_eq!(k.support(), k.support_const(), "{name}: Kernel::support()");
        for h in HS {
            assert_eq!(kind.w0(h), k.w(0.0, h), "{name}, h = {h}: w0");
            for q in [0.0, 0.3, 1.0, 1.7, 2.5] {
                assert_eq!((kind.w_fn())(q * h, h), k.w(q * h, h), "{name}: w_fn");
            }
        }
        let json = serde_json::to_string(&kind).expect("serialise");
        assert_eq!(json, format!("\"{name}\""), "serde name of {kind:?}");
        let back: KernelKind = serde_json::from_str(&json).expect("deserialise");
        assert_eq!(back, kind);
    }
    assert!(serde_json::from_str::<KernelKind>("\"no-such-kernel\"").is_err());
}
