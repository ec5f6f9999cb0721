//! XSPH velocity averaging (Monaghan 1989): zero for a uniform velocity, momentum-neutral, a
//! pull towards the neighbours' mean, and a run that uses it moves its particles differently.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sph_core::scene::Layout;
use sph_core::{RunConfig, System};

/// A run with XSPH on, so that its pair data carry the W the correction weighs by (a run
/// without a reader of W leaves it NaN).
fn jittered() -> System {
    let mut sys = System::new(RunConfig {
        layout: Layout::Jittered {
            amplitude: 0.3,
            seed: 3,
        },
        xsph: sph_core::terms::Xsph { eps: 0.3 },
        ..RunConfig::default()
    })
    .unwrap();
    sys.refresh_pairs();
    sys
}

fn correction(sys: &System, eps: f64) -> (Vec<f64>, Vec<f64>) {
    let nf = sys.p.n_fluid;
    let (mut x, mut y) = (vec![f64::NAN; nf], vec![f64::NAN; nf]);
    sph_core::terms::xsph::correction(&sys.p, &sys.nl, &sys.pairs, eps, &mut x, &mut y);
    (x, y)
}

#[test]
fn a_uniform_velocity_is_left_alone() {
    let mut sys = jittered();
    let nf = sys.p.n_fluid;
    sys.p.vx[..nf].fill(2.5e-5);
    sys.p.vy[..nf].fill(-1e-6);
    let (x, y) = correction(&sys, 0.3);
    assert!(x.iter().chain(&y).all(|&d| d == 0.0));
}

#[test]
fn the_correction_conserves_momentum_and_pulls_towards_the_neighbours() {
    let mut sys = jittered();
    let nf = sys.p.n_fluid;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for i in 0..nf {
        sys.p.vx[i] = 2.5e-5 * rng.random_range(-1.0..1.0);
        sys.p.vy[i] = 2.5e-5 * rng.random_range(-1.0..1.0);
        sys.p.rho[i] = 1000.0 * (1.0 + 0.01 * rng.random_range(-1.0..1.0));
    }
    let (x, y) = correction(&sys, 0.3);
    // The pair sum is antisymmetric: the fluid's momentum does not change.
    let (mut px, mut py, mut size) = (0.0, 0.0, 0.0);
    for i in 0..nf {
        let m = sys.p.mass[i];
        px += m * x[i];
        py += m * y[i];
        size += m * x[i].hypot(y[i]);
    }
    assert!(size > 0.0);
    assert!(px.hypot(py) / size < 1e-12, "net {:e}", px.hypot(py) / size);
    // A particle far faster than its neighbours is slowed, by eps times most of the gap.
    let k = nf / 2;
    sys.p.vx[..nf].fill(0.0);
    sys.p.vy[..nf].fill(0.0);
    sys.p.vx[k] = 1.0;
    let (x, y) = correction(&sys, 0.3);
    assert!(x[k] < -0.1 && x[k] > -0.3, "dv = {}", x[k]);
    assert_eq!(y[k], 0.0);
    // Its neighbours are pulled along, and nobody else.
    let near: Vec<usize> = (0..nf).filter(|&i| i != k && x[i] > 0.0).collect();
    assert!(near.len() >= 6, "{} neighbours pulled", near.len());
    assert!(x.iter().all(|d| (-0.3..=0.3).contains(d)));
}

#[test]
fn a_run_with_xsph_moves_differently_and_stays_healthy() {
    let run = |xsph: f64| {
        let mut sys = System::new(RunConfig {
            xsph: sph_core::terms::Xsph { eps: xsph },
            layout: Layout::Jittered {
                amplitude: 0.1,
                seed: 1,
            },
            ..RunConfig::default()
        })
        .unwrap();
        for _ in 0..2000 {
            sys.advance();
        }
        assert_eq!(sys.health, sph_core::system::Health::Ok, "xsph {xsph}");
        sys.p.y[..sys.p.n_fluid].to_vec()
    };
    let (off, on) = (run(0.0), run(0.3));
    let moved = off
        .iter()
        .zip(&on)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved > 1e-12, "XSPH changed no position ({moved:e} m)");
    let refused = System::new(RunConfig {
        xsph: sph_core::terms::Xsph { eps: 1.5 },
        ..RunConfig::default()
    });
    assert!(matches!(refused, Err(e) if e.field == "xsph"));
}
