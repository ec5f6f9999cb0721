//! `sphx bench`: solver speed on the fig3 case, one thread, SPH and FPM.
//!
//! Reports fluid particle-steps per second and pair evaluations (neighbour-list entries
//! processed) per second, best of `repeats` timed runs after an untimed warm-up.

use serde::Serialize;
use sph_core::{RunConfig, Scheme, System};
use std::time::Instant;

/// The speed of one scheme.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Speed {
    pub particle_steps_per_s: f64,
    pub pair_evals_per_s: f64,
    pub steps: u64,
    pub n_fluid: usize,
    pub pairs_per_step: f64,
    pub wall_s: f64,
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct BenchReport {
    pub sph: Speed,
    pub fpm: Speed,
}

/// Time `steps` steps of `cfg` from rest, best of `repeats`.
pub fn measure(cfg: RunConfig, steps: u64, repeats: usize) -> anyhow::Result<Speed> {
    let mut best: Option<Speed> = None;
    {
        let mut warm = System::new(cfg)?;
        for _ in 0..steps.min(1000) {
            warm.advance();
        }
    }
    for _ in 0..repeats.max(1) {
        let mut sys = System::new(cfg)?;
        let t0 = Instant::now();
        for _ in 0..steps {
            sys.advance();
        }
        let wall = t0.elapsed().as_secs_f64().max(1e-12);
        let s = Speed {
            particle_steps_per_s: (sys.step as f64 * sys.p.n_fluid as f64) / wall,
            pair_evals_per_s: sys.counters.pair_evals as f64 / wall,
            steps: sys.step,
            n_fluid: sys.p.n_fluid,
            pairs_per_step: sys.counters.pair_evals as f64 / sys.step.max(1) as f64,
            wall_s: wall,
        };
        if best.is_none_or(|b| s.particle_steps_per_s > b.particle_steps_per_s) {
            best = Some(s);
        }
    }
    Ok(best.expect("at least one repeat"))
}

/// Both schemes on the fig3 case (`base` with the scheme swapped).
pub fn bench(base: RunConfig, steps: u64, repeats: usize) -> anyhow::Result<BenchReport> {
    Ok(BenchReport {
        sph: measure(
            RunConfig {
                scheme: Scheme::Sph,
                ..base
            },
            steps,
            repeats,
        )?,
        fpm: measure(
            RunConfig {
                scheme: Scheme::Fpm,
                ..base
            },
            steps,
            repeats,
        )?,
    })
}
