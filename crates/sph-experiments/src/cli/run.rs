//! `sphx run`: one case of any scene with the options `reproduce` takes, written as a record,
//! figures and a page, its error against the scene's analytic solution. `reproduce` stays the
//! paper's.

use super::case_opts::CaseOpts;
use crate::output::scene_page;
use crate::records::report::write_json;
use crate::run::{run_case, CaseSpec, Progress};
use clap::Args;
use sph_core::RunConfig;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct RunArgs {
    /// End time (s) [default: the scene's reference case's: 2 for the Taylor-Green vortex, its
    /// standard horizon; 30 for the steady scenes, the paper's].
    #[arg(long)]
    pub t_end: Option<f64>,
    /// Output directory [default: out/run-<scene>, or out/run-<scene>-<option>-<value>... with
    /// options].
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub opts: CaseOpts,
}

/// Profile times of a steady scene's run: the transient (0.1 s), a third of the horizon and
/// its end; three profiles keep a 30 s record of the 800-particle box near 120 kB.
fn profile_times(t_end: f64) -> Vec<f64> {
    // A third of the horizon to one significant figure (10 s of 30 s, 3 s of 10 s).
    let third = {
        let e = 10f64.powf((t_end / 3.0).log10().floor());
        (t_end / 3.0 / e).round() * e
    };
    let mut t: Vec<f64> = [0.1, third, t_end]
        .into_iter()
        .filter(|&t| t <= t_end + 1e-9)
        .collect();
    t.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    t
}

pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let RunArgs { t_end, out, opts } = a;
    opts.check()?;
    // The scene's reference case (the paper's SPH for the channel), then the options.
    let base = match opts.scene() {
        Some(kind) => RunConfig::default().with_scene(kind).with_reference_case(),
        None => RunConfig::default(),
    };
    let (cfg, applied) = opts.apply(base)?;
    opts.refuse_unused(&applied)?;
    let scene = cfg.scene;
    let case = scene.flow().reference_case();
    let t_end = t_end.unwrap_or(case.horizon_s);
    let name = format!("{}-{}", scene.kind.name(), cfg.scheme.name());
    let out = out.unwrap_or_else(|| {
        let stem = format!("run-{}", scene.kind.name());
        match opts.suffix() {
            Some(s) => super::default_out(format!("{stem}-{s}")),
            None => super::default_out(stem),
        }
    });
    let mut spec = CaseSpec::new(name, cfg, t_end);
    // The scene's own sampling; a short run or a long step samples at what it can: within
    // [dt, t_end].
    spec.sample_interval = case.sample_interval_s.min(t_end).max(cfg.dt);
    if scene.parallel() {
        spec.profile_times = profile_times(t_end);
    }
    spec.validate()?;
    let progress = Progress::new(opts.quiet);
    let start = std::time::Instant::now();
    let r = run_case(&spec, &progress)?;
    std::fs::create_dir_all(&out)?;
    // --slim: the record without its per-particle profiles; the figures are drawn from the run.
    let mut kept = r.clone();
    if opts.slim {
        kept.profiles.clear();
    }
    write_json(&out.join(scene_page::RECORD), &kept)?;
    scene_page::draw(&kept, Some(&r), &out)?;
    let found = match crate::analysis::scene::vortex(&r) {
        Some(v) => scene_page::vortex_brief(&v),
        None => crate::analysis::finding::run_brief(&r),
    };
    println!(
        "{}: {} to t = {:.2} s in {:.1} s ({:.2e} particle-steps/s); drift: {}",
        r.name,
        r.outcome,
        r.samples.last().map_or(0.0, |s| s.t),
        r.perf.wall_s,
        r.perf.particle_steps_per_s,
        r.drift.summary
    );
    println!(
        "run: wrote {} in {:.1} s",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    println!("finding: {}: {found}.", r.name);
    Ok(())
}
