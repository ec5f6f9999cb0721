//! The slow promises, as ignored tests (`just long-horizon`, `just million`): FPM on the lattice
//! to t = 300 s (3 million steps) stays stable with memory that does not grow per step, and one
//! run of 10^6 fluid particles takes a few steps and reports its memory per particle.

use sph_core::diagnostics::sample;
use sph_core::scene::Scene;
use sph_core::system::Health;
use sph_core::{RunConfig, Scheme, System};
use sph_experiments::analysis::bench::rss;
use std::time::Instant;

/// FPM with the paper's setup on the 20 x 40 lattice, dt = 1e-4 s, to 300 s: v_max stays within
/// 1 % of v0 at every 10 s, the solver's heap at 300 s is within 10 % of its size at 10 s (the
/// neighbour list's capacity settles), and the resident set grows by less than 1 MB over the
/// last 290 s.
#[test]
#[ignore = "about 5 minutes: `just long-horizon`"]
fn fpm_runs_300_s_on_the_lattice_with_memory_that_does_not_grow() {
    let cfg = RunConfig {
        scheme: Scheme::Fpm,
        ..RunConfig::default()
    };
    let mut sys = System::new(cfg).unwrap();
    let v0 = cfg.scene.v0();
    let steps_per_10s = (10.0 / cfg.dt).round() as u64;
    let t0 = Instant::now();
    let mut at_10 = None;
    let mut worst: f64 = 0.0;
    for k in 1..=30 {
        for _ in 0..steps_per_10s {
            sys.advance();
        }
        assert_eq!(sys.health, Health::Ok, "at {} s", sys.time());
        let s = sample(&sys);
        let err = (s.vmax - v0) / v0;
        worst = worst.max(err.abs());
        assert!(
            err.abs() < 0.01,
            "v_max {:.4} % off v0 at {} s",
            100.0 * err,
            sys.time()
        );
        let (now, peak) = rss();
        if k == 1 {
            at_10 = Some((sys.heap_bytes(), now));
        }
        println!(
            "t = {:>5.0} s: v_max {:+.4} % of v0, L-inf {:.4} %, heap {} B, resident {:.1} MB (peak {:.1} MB), {:.0} s of wall time",
            sys.time(),
            100.0 * err,
            100.0 * s.linf_rel,
            sys.heap_bytes(),
            now / 1e6,
            peak / 1e6,
            t0.elapsed().as_secs_f64()
        );
    }
    assert_eq!(sys.step, 30 * steps_per_10s);
    let (heap_10, rss_10) = at_10.unwrap();
    let (rss_300, peak) = rss();
    // The neighbour list's capacity may grow a little as the rows slide and a particle's count
    // of neighbours changes; what must not happen is growth with the steps.
    assert!(
        (sys.heap_bytes() as f64) < 1.1 * heap_10 as f64,
        "the solver's heap grew from {heap_10} B to {} B",
        sys.heap_bytes()
    );
    assert!(
        rss_300 - rss_10 < 1e6,
        "resident set grew by {:.0} B from 10 s to 300 s",
        rss_300 - rss_10
    );
    println!(
        "300 s of FPM in {:.0} s ({} steps); worst |v_max - v0| / v0 = {:.4} %; heap {heap_10} B; peak resident {:.1} MB",
        t0.elapsed().as_secs_f64(),
        sys.step,
        100.0 * worst,
        peak / 1e6
    );
}

/// 10^6 fluid particles (708 x 1416, the paper's channel refined 35.4 times) take three steps
/// of FPM on the available threads; the heap per particle and the peak resident set are
/// printed, and the heap stays under 4 kB per particle.
#[test]
#[ignore = "seconds, and about 1 GB: `just million`"]
fn a_million_fluid_particles_take_a_few_steps() {
    let base = RunConfig::default();
    let (nx, ny) = (708, 1416);
    let scene = Scene {
        nx,
        ny,
        width: base.scene.gap * nx as f64 / ny as f64,
        ..base.scene
    };
    let mut cfg = RunConfig {
        scene,
        scheme: Scheme::Fpm,
        ..base
    };
    cfg.dt = 0.9 * cfg.step_limits().min();
    let n = nx * ny;
    assert!(n >= 1_000_000);
    let t0 = Instant::now();
    let mut sys = System::new(cfg).unwrap();
    let built = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    for _ in 0..3 {
        sys.advance();
    }
    let per_step = t1.elapsed().as_secs_f64() / 3.0;
    assert_eq!(sys.health, Health::Ok);
    let heap = sys.heap_bytes() as f64 / n as f64;
    let (_, peak) = rss();
    println!(
        "{n} fluid particles ({} with the walls): built in {built:.1} s, {per_step:.2} s per step ({:.2e} particle-steps/s on {} threads), heap {heap:.0} B per particle ({:.2} GB), peak resident {:.0} B per particle ({:.2} GB)",
        sys.p.len(),
        n as f64 / per_step,
        rayon::current_num_threads(),
        heap * n as f64 / 1e9,
        peak / n as f64,
        peak / 1e9
    );
    assert!(heap < 4096.0, "heap {heap:.0} B per particle");
}
