//! `sphx bench`: solver speed on the fig3 case, one thread, for every scheme, in the paper's
//! channel and in its wall-free twin (Kolmogorov flow: the same particles without walls); and with
//! `--scale`, a few steps of the same scene refined up to 819 200 fluid particles, with one
//! thread and with all.
//!
//! Reports fluid particle-steps per second and pair evaluations (neighbour-list entries
//! processed) per second, best of `repeats` timed runs after an untimed warm-up, with the CPU
//! model, the core count and the commit. The scale rows add seconds per step, the speed-up of
//! all threads over one, and the memory per particle: the run's own arrays counted exactly,
//! and the process's peak resident set (reset before each case) less what it held before.

use crate::records::Provenance;
use crate::setup::resolve::{resolve_strict, Override, SetupError};
use serde::Serialize;
use sph_core::scene::SceneKind;
use sph_core::{RunConfig, Scheme, System};
use std::time::Instant;

/// The speed of one scheme on one case.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Speed {
    pub scheme: Scheme,
    /// The scene timed (records from before scenes were timed apart: the channel).
    #[serde(default)]
    pub scene: SceneKind,
    pub particle_steps_per_s: f64,
    pub pair_evals_per_s: f64,
    pub steps: u64,
    pub n_fluid: usize,
    pub pairs_per_step: f64,
    pub wall_s: f64,
    /// Time per step over SPH's in the same scene, in the same sitting (1 for SPH; NaN if SPH
    /// was not timed).
    pub cost_vs_sph: f64,
}

pub use crate::records::Machine;

/// One refinement of the scene, timed.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct ScaleRow {
    pub scheme: Scheme,
    pub nx: usize,
    pub ny: usize,
    pub n_fluid: usize,
    pub dt: f64,
    pub steps: u64,
    /// One thread.
    pub s_per_step: f64,
    pub particle_steps_per_s: f64,
    /// All threads of the machine (the run splits its rows when large enough).
    pub threads: usize,
    pub s_per_step_all: f64,
    pub speedup: f64,
    /// Heap memory of the run's arrays over its fluid particles (bytes), counted exactly.
    pub heap_bytes_per_particle: f64,
    /// Peak resident memory of the process during the case, less what it held before, over the
    /// fluid particles (bytes): the operating system's view, an upper bound on the above plus
    /// the allocator's slack.
    pub peak_rss_bytes_per_particle: f64,
    /// The bytes a step reads and writes over its fluid particles, by the arrays each pass
    /// touches ([`sph_core::system::System::traffic_per_step`], a model: NaN in records from
    /// before it).
    #[serde(default = "nan")]
    pub bytes_per_particle_step: f64,
    /// That traffic at the measured speed, one thread and all (GB/s).
    #[serde(default = "nan")]
    pub gb_per_s: f64,
    #[serde(default = "nan")]
    pub gb_per_s_all: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// Members per hour: `threads` runs of the case at once, one per thread, each to the
/// horizon, as a study runs its members.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct MembersRow {
    pub scheme: Scheme,
    pub horizon_s: f64,
    pub steps: u64,
    pub threads: usize,
    /// The slowest of the runs (s).
    pub wall_s: f64,
    pub members_per_hour: f64,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct BenchReport {
    #[serde(flatten)]
    pub provenance: Provenance,
    pub machine: Machine,
    pub schemes: Vec<Speed>,
    pub scale: Vec<ScaleRow>,
    /// Members per hour of the paper's 30 s case (absent in records from before it).
    #[serde(default)]
    pub members: Vec<MembersRow>,
}

/// Run `threads` copies of `cfg` at once, one per thread, for `horizon` seconds of simulated
/// time each (a copy that is lost stops there): the rate at which a study on this machine
/// finishes members of this case. A study's member also samples its diagnostics every 0.1 s,
/// which costs 1-3 % beside the solver.
pub fn members_per_hour(
    cfg: RunConfig,
    threads: usize,
    horizon: f64,
) -> anyhow::Result<MembersRow> {
    let steps = (horizon / cfg.dt).round() as u64;
    System::new(cfg)?;
    let walls: Vec<f64> = std::thread::scope(|s| {
        let runs: Vec<_> = (0..threads.max(1))
            .map(|_| {
                s.spawn(move || {
                    let mut sys = System::new(cfg).expect("validated above");
                    let t0 = Instant::now();
                    for _ in 0..steps {
                        sys.advance();
                    }
                    t0.elapsed().as_secs_f64()
                })
            })
            .collect();
        runs.into_iter()
            .map(|r| r.join().expect("a member run panicked"))
            .collect()
    });
    let wall = walls.iter().copied().fold(0.0, f64::max).max(1e-12);
    Ok(MembersRow {
        scheme: cfg.scheme,
        horizon_s: horizon,
        steps,
        threads: threads.max(1),
        wall_s: wall,
        members_per_hour: threads.max(1) as f64 * 3600.0 / wall,
    })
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
            scheme: cfg.scheme,
            scene: cfg.scene.kind,
            particle_steps_per_s: (sys.step as f64 * sys.p.n_fluid as f64) / wall,
            pair_evals_per_s: sys.counters.pair_evals as f64 / wall,
            steps: sys.step,
            n_fluid: sys.p.n_fluid,
            pairs_per_step: sys.counters.pair_evals as f64 / sys.step.max(1) as f64,
            wall_s: wall,
            cost_vs_sph: f64::NAN,
        };
        if best
            .as_ref()
            .is_none_or(|b| s.particle_steps_per_s > b.particle_steps_per_s)
        {
            best = Some(s);
        }
    }
    Ok(best.expect("at least one repeat"))
}

/// The schemes on the fig3 case (`base` with the scheme swapped) in each scene (its default
/// box, fluid and forcing, and its own walls, step and skin where it has them: the channels and
/// Kolmogorov flow have the same particle count and dx), one thread.
pub fn bench(
    base: RunConfig,
    scenes: &[SceneKind],
    schemes: &[Scheme],
    steps: u64,
    repeats: usize,
) -> anyhow::Result<BenchReport> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut out = Vec::new();
    for &kind in scenes {
        for &scheme in schemes {
            let cfg = resolve_strict(
                base,
                &[
                    Override::new("scene", kind.name()),
                    Override::new("scheme", scheme.name()),
                ],
            )?;
            out.push(pool.install(|| measure(cfg, steps, repeats))?);
        }
    }
    let sph = |kind: SceneKind| {
        out.iter()
            .find(|s| s.scheme == Scheme::Sph && s.scene == kind)
            .map(|s| s.particle_steps_per_s)
    };
    let costs: Vec<f64> = out
        .iter()
        .map(|s| sph(s.scene).map_or(f64::NAN, |v| v / s.particle_steps_per_s))
        .collect();
    for (s, c) in out.iter_mut().zip(costs) {
        s.cost_vs_sph = c;
    }
    Ok(BenchReport {
        provenance: Provenance::current(),
        machine: Machine::current(),
        schemes: out,
        scale: Vec::new(),
        members: Vec::new(),
    })
}

/// Resident memory of this process (bytes): the current value and the peak since the last reset.
pub fn rss() -> (f64, f64) {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        s.lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok())
            .map_or(f64::NAN, |kb| kb * 1024.0)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// Reset the peak resident set to the current one (Linux: clear_refs 5).
fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// The fig3 scene refined k times (nx, ny doubled each time), dt scaled with its limits (the
/// viscous one, as dx^2): the paper's 1e-4 s at k = 0, so that the first row is the case the
/// plain bench times, and the same fraction of the limit at every refinement.
pub fn refined(base: RunConfig, k: u32, scheme: Scheme) -> Result<RunConfig, SetupError> {
    let s = base.scene;
    let with = |extra: &[Override]| {
        let mut o = vec![
            Override::new("scheme", scheme.name()),
            Override::new("scene.nx", s.nx << k),
            Override::new("scene.ny", s.ny << k),
        ];
        o.extend_from_slice(extra);
        resolve_strict(base, &o)
    };
    let coarse = resolve_strict(base, &[Override::new("scheme", scheme.name())])?;
    let ratio = with(&[])?.step_limits().min() / coarse.step_limits().min();
    with(&[Override::new("dt", base.dt * ratio)])
}

/// Steps of SPH and FPM on the refinements of `base` up to `max` fluid particles.
pub fn scale(base: RunConfig, max: usize, log: &dyn Fn(&str)) -> anyhow::Result<Vec<ScaleRow>> {
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let all = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let mut rows = Vec::new();
    for scheme in [Scheme::Sph, Scheme::Fpm] {
        for k in 0..8 {
            let cfg = refined(base, k, scheme)?;
            let n = cfg.scene.nx * cfg.scene.ny;
            if n > max {
                break;
            }
            // About 2 s of work per timing at ~1e7 particle-steps/s.
            let steps = (20_000_000 / n).clamp(3, 5000) as u64;
            let time = |pool: &rayon::ThreadPool| -> anyhow::Result<(f64, f64, f64, f64)> {
                pool.install(|| {
                    let (before, _) = rss();
                    reset_peak();
                    let mut sys = System::new(cfg)?;
                    sys.advance(); // the first step allocates the pair data
                    let t0 = Instant::now();
                    for _ in 0..steps {
                        sys.advance();
                    }
                    let el = t0.elapsed().as_secs_f64() / steps as f64;
                    let (_, peak) = rss();
                    let heap = sys.heap_bytes() as f64 / n as f64;
                    let traffic = sys.traffic_per_step().total() as f64 / n as f64;
                    Ok((el, heap, (peak - before).max(0.0) / n as f64, traffic))
                })
            };
            let (s1, heap, rss_pp, traffic) = time(&one)?;
            let (sa, _, _, _) = time(&all)?;
            let row = ScaleRow {
                scheme,
                nx: cfg.scene.nx,
                ny: cfg.scene.ny,
                n_fluid: n,
                dt: cfg.dt,
                steps,
                s_per_step: s1,
                particle_steps_per_s: n as f64 / s1,
                threads,
                s_per_step_all: sa,
                speedup: s1 / sa,
                heap_bytes_per_particle: heap,
                peak_rss_bytes_per_particle: rss_pp,
                bytes_per_particle_step: traffic,
                gb_per_s: traffic * n as f64 / s1 / 1e9,
                gb_per_s_all: traffic * n as f64 / sa / 1e9,
            };
            log(&format!(
                "scale {}: N = {:>7} ({} x {}): {:.3e} s/step, {:.3e} particle-steps/s, {} threads {:.3e} s/step ({:.2} x), heap {:.0} bytes/particle (peak resident {:.0}), {:.0} bytes/particle-step streamed: {:.1} GB/s, {:.1} GB/s on {} threads",
                row.scheme, row.n_fluid, row.nx, row.ny, row.s_per_step, row.particle_steps_per_s, row.threads, row.s_per_step_all, row.speedup, row.heap_bytes_per_particle, row.peak_rss_bytes_per_particle, row.bytes_per_particle_step, row.gb_per_s, row.gb_per_s_all, row.threads
            ));
            rows.push(row);
        }
    }
    Ok(rows)
}
