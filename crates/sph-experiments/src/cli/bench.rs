//! `sphx bench`: solver speed on the fig3 case, one thread, every scheme, in each scene; with `--scale`, the
//! same scene refined up to 819 200 fluid particles on one thread and on all.

use crate::analysis::bench::{bench, members_per_hour, scale, BenchReport};
use crate::records::write_json;
use clap::Args;
use sph_core::scene::SceneKind;
use sph_core::{ConfigError, RunConfig, Scheme};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Also write the figures as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Time steps per timed run.
    #[arg(long, default_value_t = 20_000)]
    pub steps: u64,
    /// Timed runs per scheme (the best is reported).
    #[arg(long, default_value_t = 3)]
    pub repeats: usize,
    /// Schemes to time.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "sph,cspm,kgc,fpm"
    )]
    pub schemes: Vec<Scheme>,
    /// Scenes to time, each from its defaults: the paper's channel, the same particles without
    /// walls (Kolmogorov flow) and with a moving plate between Morris's rows (Couette flow).
    /// The Taylor-Green vortex is left out by default: with the fig3 case's kernel and h and no
    /// shifting, the corrected schemes are lost by 0.14 s (about 680 steps), and the rest of
    /// the timing would be of a stopped run.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "poiseuille,kolmogorov,couette"
    )]
    pub scenes: Vec<SceneKind>,
    /// Also time the refined scenes (N = 800 to 819 200 fluid particles, h/dx fixed):
    /// seconds per step, particle-steps/s and peak memory per particle, with one thread and
    /// with all, for SPH and FPM.
    #[arg(long)]
    pub scale: bool,
    /// The largest refinement of --scale, as fluid particles.
    #[arg(long, default_value_t = 819_200)]
    pub scale_max: usize,
    /// Members per hour: the paper's case with SPH (Fig. 3) and with FPM (Fig. 6), one run per
    /// thread on every thread at once, each to this simulated time (s); 0 skips it.
    #[arg(long, default_value_t = 30.0)]
    pub member_horizon: f64,
}

pub fn run(a: BenchArgs) -> anyhow::Result<()> {
    let BenchArgs {
        json,
        steps,
        repeats,
        schemes,
        scenes,
        scale: with_scale,
        scale_max,
        member_horizon,
    } = a;
    if !(0.0..=1000.0).contains(&member_horizon) {
        return Err(ConfigError {
            field: "member-horizon",
            value: member_horizon.to_string(),
            allowed: "0..=1000 s of simulated time (0 skips members per hour)",
        }
        .into());
    }
    if steps == 0 || steps > 10_000_000 {
        return Err(ConfigError {
            field: "steps",
            value: steps.to_string(),
            allowed: "1..=10000000",
        }
        .into());
    }
    if !(1..=100).contains(&repeats) {
        return Err(ConfigError {
            field: "repeats",
            value: repeats.to_string(),
            allowed: "1..=100",
        }
        .into());
    }
    if !(800..=3_276_800).contains(&scale_max) {
        return Err(ConfigError {
            field: "scale-max",
            value: scale_max.to_string(),
            allowed: "800..=3276800 fluid particles",
        }
        .into());
    }
    let mut r: BenchReport = bench(RunConfig::default(), &scenes, &schemes, steps, repeats)?;
    for s in &r.schemes {
        println!(
            "{} ({}): {:.3e} particle-steps/s, {:.3e} pair evaluations/s ({} fluid particles, {:.0} pairs/step, {} steps in {:.2} s, 1 thread; {:.2} x SPH's time per step)",
            s.scheme, s.scene, s.particle_steps_per_s, s.pair_evals_per_s, s.n_fluid, s.pairs_per_step, s.steps, s.wall_s, s.cost_vs_sph
        );
    }
    if member_horizon > 0.0 {
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
        for scheme in [Scheme::Sph, Scheme::Fpm] {
            let cfg = crate::setup::resolve_strict(
                RunConfig::default(),
                &[crate::setup::Override::new("scheme", scheme.name())],
            )?;
            let m = members_per_hour(cfg, threads, member_horizon)?;
            println!(
                "members per hour, the paper's case with {} to {} s: {:.0} ({} at once, one per thread; the slowest took {:.1} s)",
                m.scheme, m.horizon_s, m.members_per_hour, m.threads, m.wall_s
            );
            r.members.push(m);
        }
    }
    if with_scale {
        r.scale = scale(RunConfig::default(), scale_max, &|line| println!("{line}"))?;
    }
    if let Some(path) = json {
        write_json(&path, &r)?;
    }
    Ok(())
}
