//! The analytic transient of Morris et al. (1997), eq. 21, as implemented by
//! `scene::analytic_vx` and `Poiseuille::vx`: its limits, its symmetry, and the momentum
//! equation it solves.

use sph_core::scene::{analytic_vx, Scene};
use std::f64::consts::PI;

const L: f64 = 1e-3;
const NU: f64 = 1e-6;
const F: f64 = 2e-4;
const V0: f64 = 2.5e-5;

fn heights(n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |k| L * k as f64 / n as f64)
}

#[test]
fn starts_from_rest() {
    // At t = 0 the series must cancel the parabola. Its terms are 32 v0 / (pi^3 k^3) (odd k),
    // summed to k = 39999 at most; the tail beyond is below 1.03 v0 sum_{k > 4e4} 1/k^3
    // ~ 1.03 v0 / (4 * 4e4^2) ~ 2e-10 v0, and the rounding of 2e4 terms of size <= v0 adds
    // ~1e-12 v0. Tolerance 1e-9 v0; a missing factor or a wrong sign in a term errs by O(v0).
    for y in heights(200) {
        let v = analytic_vx(y, 0.0, L, NU, F);
        assert!(v.abs() < 1e-9 * V0, "v_x(y = {y}, t = 0) = {v}");
    }
}

#[test]
fn steady_parabola_at_large_time() {
    // At t = 10 s the slowest mode has decayed by exp(-pi^2 10) ~ 1e-43: only the parabola
    // remains, to rounding (1e-12 relative leaves room for a few ulps).
    for y in heights(200).skip(1).take(199) {
        let exact = F / (2.0 * NU) * y * (L - y);
        let v = analytic_vx(y, 10.0, L, NU, F);
        assert!(
            (v - exact).abs() <= 1e-12 * exact,
            "y = {y}: {v} vs {exact}"
        );
    }
    // Walls: no slip at every time.
    for t in [0.0, 0.01, 0.1, 1.0, 10.0] {
        for y in [0.0, L] {
            let v = analytic_vx(y, t, L, NU, F);
            assert!(v.abs() < 1e-12 * V0, "wall y = {y}, t = {t}: {v}");
        }
    }
    let centre = analytic_vx(0.5 * L, 10.0, L, NU, F);
    assert!(
        (centre - V0).abs() <= 1e-12 * V0,
        "centreline at 10 s: {centre}, v0 = {V0}"
    );
    // Other parameters: the same law, F / (2 nu) y (l - y), so the parameters are not swapped.
    let (l, nu, f) = (2.0, 0.5, 3.0);
    for y in [0.1, 0.7, 1.0, 1.9] {
        let exact = f / (2.0 * nu) * y * (l - y);
        let v = analytic_vx(y, 1e3, l, nu, f);
        assert!(
            (v - exact).abs() <= 1e-12 * exact,
            "l = 2: y = {y}: {v} vs {exact}"
        );
    }
}

#[test]
fn scene_defaults_and_wrapper() {
    let s = Scene::default();
    assert_eq!((s.gap, s.nu, s.body_force), (L, NU, F));
    assert!((s.v0() - V0).abs() <= 1e-15 * V0, "v0 = {}", s.v0());
    assert!(
        (s.reynolds() - 2.5e-2).abs() <= 1e-12,
        "Re = {}",
        s.reynolds()
    );
    assert!((s.dx() - 2.5e-5).abs() <= 1e-18, "dx = {}", s.dx());
    // The scene's solution solves the scene's problem: the momentum equation of the flow,
    // dv/dt = nu d2v/dy2 + F, no slip at both plates, rest at t = 0 and v0 on the centreline
    // once steady. Checked on its own terms, not against the series it is built from, so a
    // parameter passed in the wrong place (nu for F, l for dx) fails here.
    pde_residual_is_small(|y, t| s.vx(y, t), s.gap, s.nu, s.body_force);
    for t in [0.0, 0.01, 0.5] {
        assert!(s.vx(0.0, t).abs() < 1e-12 * V0 && s.vx(s.gap, t).abs() < 1e-12 * V0);
    }
    assert!(s.vx(0.3 * L, 0.0).abs() < 1e-9 * V0);
    assert!((s.vx(0.5 * L, 20.0) - s.v0()).abs() < 1e-12 * V0);
}

/// max |dv/dt - nu d2v/dy2 - F| / F over interior heights and times from 0.005 to 1 s,
/// by central differences (steps 1e-3 l and 1e-4 t: truncation and rounding near 1e-6 F).
/// A wrong decay rate, amplitude or sign in the series leaves a residual of order F.
fn pde_residual_is_small(v: impl Fn(f64, f64) -> f64, l: f64, nu: f64, f: f64) {
    let mut worst: f64 = 0.0;
    for t in [0.005, 0.02, 0.1, 0.3, 1.0] {
        let (dy, dt) = (1e-3 * l, 1e-4 * t);
        for k in 1..20 {
            let y = l * k as f64 / 20.0;
            let d2 = (v(y + dy, t) - 2.0 * v(y, t) + v(y - dy, t)) / (dy * dy);
            let dvdt = (v(y, t + dt) - v(y, t - dt)) / (2.0 * dt);
            worst = worst.max((dvdt - nu * d2 - f).abs() / f);
        }
    }
    assert!(worst < 1e-4, "momentum residual {worst:e} F");
}

#[test]
fn the_series_solves_the_momentum_equation() {
    pde_residual_is_small(|y, t| analytic_vx(y, t, L, NU, F), L, NU, F);
    // Other parameters, so none is fixed inside the series.
    let (l, nu, f) = (2.0, 0.5, 3.0);
    pde_residual_is_small(|y, t| analytic_vx(y, t, l, nu, f), l, nu, f);
}

#[test]
fn symmetric_about_the_centreline_and_monotone_in_time() {
    for t in [0.003, 0.05, 0.2, 1.0] {
        for y in heights(40) {
            let (a, b) = (analytic_vx(y, t, L, NU, F), analytic_vx(L - y, t, L, NU, F));
            assert!(
                (a - b).abs() < 1e-12 * V0,
                "t = {t}: v_x({y}) = {a} but v_x(l - y) = {b}"
            );
        }
    }
    // The flow accelerates from rest towards the parabola everywhere.
    let mut prev = 0.0;
    for k in 1..=50 {
        let t = 0.02 * k as f64;
        let v = analytic_vx(0.5 * L, t, L, NU, F);
        assert!(
            v > prev && v < V0,
            "centreline not increasing towards v0 at t = {t}: {v}"
        );
        prev = v;
    }
}

#[test]
fn first_mode_decays_on_the_viscous_time_scale() {
    // The deficit at the centreline is sum_k 32 v0 / (pi^3 k^3) sin(k pi / 2) exp(-k^2 t / tau)
    // over odd k, tau = l^2 / (nu pi^2). At t = tau the first mode has decayed by 1/e and the
    // next (k = 3, sign -) is smaller by exp(-8) / 27 ~ 1.2e-5, so the deficit equals the
    // first-mode value 32 v0 / (pi^3 e) to within 2e-5 relative; a time scale off by any
    // factor (e.g. pi^2 nu t / l^2 mistyped as nu t / l^2) misses by far more.
    let tau = L * L / NU / (PI * PI);
    let amp = 32.0 * V0 / (PI * PI * PI);
    let deficit = |t: f64| F / (2.0 * NU) * 0.25 * L * L - analytic_vx(0.5 * L, t, L, NU, F);
    let first = amp * (-1.0_f64).exp();
    let d = deficit(tau);
    assert!(
        (d / first - 1.0).abs() < 2e-5,
        "deficit at tau: {d}, first mode {first}, ratio {}",
        d / first
    );
    // With the next two modes the three-term sum is exact to exp(-48) ~ 1e-21: 1e-9 relative.
    let three = amp * ((-1.0_f64).exp() - (-9.0_f64).exp() / 27.0 + (-25.0_f64).exp() / 125.0);
    assert!(
        (d / three - 1.0).abs() < 1e-9,
        "deficit at tau: {d}, three modes {three}"
    );
    // And the decay rate: from tau to 2 tau the deficit drops by 1/e (to 2e-5 relative, as above).
    let ratio = deficit(2.0 * tau) / d;
    assert!(
        (ratio * 1.0_f64.exp() - 1.0).abs() < 2e-5,
        "deficit(2 tau) / deficit(tau) = {ratio}, expected 1/e"
    );
}
