//! The linearisation behind `sphx spectrum`: the Jacobian of the rates at frozen positions is
//! the derivative of the rates (checked against a direct difference along a random direction),
//! and on a small lattice at rest every mode decays.

use faer::Mat;
use rand::{Rng, SeedableRng};
use sph_core::diagnostics::spectrum::jacobian;
use sph_core::scene::Scene;
use sph_core::{RunConfig, Scheme, System};

fn small(scheme: Scheme) -> System {
    let scene = Scene {
        width: 10.0 * 2.5e-5,
        gap: 10.0 * 2.5e-5,
        nx: 10,
        ny: 10,
        ..Scene::default()
    };
    let mut sys = System::new(RunConfig {
        scene,
        scheme,
        ..RunConfig::default()
    })
    .unwrap();
    for _ in 0..50 {
        sys.advance();
    }
    sys
}

#[test]
fn the_jacobian_predicts_the_change_of_the_rates() {
    for scheme in [Scheme::Sph, Scheme::Fpm] {
        let mut sys = small(scheme);
        let v0 = sys.cfg.scene.v0();
        let drho = 1e-6 * sys.cfg.scene.rho0;
        let (counters, x, vx) = (sys.counters, sys.p.x.clone(), sys.p.vx.clone());
        let (n, jac) = jacobian(&mut sys, 1e-3 * v0, drho).unwrap();
        // The probe leaves the run as it found it.
        assert_eq!(sys.counters, counters);
        assert!(sys.p.x == x && sys.p.vx == vx);
        let nf = n / 3;
        let base = sys.evaluate_rates();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let dir: Vec<f64> = (0..n)
            .map(|k| {
                let scale = if k < 2 * nf { 1e-3 * v0 } else { 1e-6 * 1e3 };
                scale * rng.random_range(-1.0..1.0)
            })
            .collect();
        for i in 0..nf {
            sys.p.vx[i] += dir[i];
            sys.p.vy[i] += dir[nf + i];
            sys.p.rho[i] += dir[2 * nf + i];
        }
        let moved = sys.evaluate_rates();
        // Each block (a_x, a_y, drho/dt) against its own size: they differ in units.
        let mut worst = [0.0_f64; 3];
        let mut size = [0.0_f64; 3];
        for r in 0..n {
            let predicted: f64 = (0..n).map(|k| jac[k * n + r] * dir[k]).sum();
            let b = r / nf;
            let actual = match b {
                0 => moved.0[r] - base.0[r],
                1 => moved.1[r - nf] - base.1[r - nf],
                _ => moved.2[r - 2 * nf] - base.2[r - 2 * nf],
            };
            worst[b] = worst[b].max((predicted - actual).abs());
            size[b] = size[b].max(actual.abs());
        }
        for b in 0..3 {
            assert!(
                worst[b] < 1e-5 * size[b] && size[b] > 0.0,
                "{scheme:?}, block {b}: prediction off by {:e} of {:e}",
                worst[b],
                size[b]
            );
        }
    }
}

#[test]
fn every_mode_decays_on_a_small_lattice() {
    let mut sys = small(Scheme::Fpm);
    let v0 = sys.cfg.scene.v0();
    let drho = 1e-6 * sys.cfg.scene.rho0;
    let (n, jac) = jacobian(&mut sys, 1e-3 * v0, drho).unwrap();
    let m = Mat::from_fn(n, n, |r, c| jac[c * n + r]);
    let ev = m.eigenvalues().unwrap();
    let scale = ev.iter().map(|z| z.re.hypot(z.im)).fold(0.0, f64::max);
    let max_re = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    assert!(scale > 0.0);
    assert!(
        max_re <= 1e-9 * scale,
        "a growing mode on the lattice: Re = {max_re:e} (scale {scale:e})"
    );
}

#[test]
fn density_summation_cannot_be_linearised_in_rho() {
    let mut sys = System::new(RunConfig {
        density: sph_core::DensityModel::Summation,
        ..RunConfig::default()
    })
    .unwrap();
    assert_eq!(jacobian(&mut sys, 1e-9, 1e-3).unwrap_err().field, "density");
}
