//! `sphx reproduce`: run one of the paper's reproductions (or all of them) and write its
//! JSON, SVG and HTML files.

use super::case_opts::{Applied, CaseOpts};
use crate::output::reproduce as page;
use crate::output::vtk::VtkOutput;
use crate::records::RunReport;
use crate::run::{run_ensemble_with, CaseSpec, Progress, Sink};
use crate::setup::paper::FIG2_LAYOUTS;
use crate::setup::{Run, SetupError, Which};
use anyhow::Context;
use clap::Args;
use sph_core::{ConfigError, RunConfig};
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// fig2 (layouts), fig3 (SPH, lattice), fig5 (SPH, mesh), fig6 (FPM, lattice), fig7 and
    /// fig8 (FPM, mesh), table1 (FPM maximum velocity), or all of them with an index page.
    pub which: Which,
    /// Output directory [default: out/<which>, or out/<which>-<options> with options; out for
    /// all; the root is $SPHX_OUT if set, as `just regenerate` sets it to reports].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// End time (s) [default: 30].
    #[arg(long)]
    pub t_end: Option<f64>,
    /// Write ParaView particle snapshots (.vtp, with a .pvd time index) every EVERY steps,
    /// and of the first and last state, into OUT/vtk/<run>/; the results are unchanged.
    #[arg(long, value_name = "EVERY", value_parser = parse_vtk_every)]
    pub vtk: Option<u64>,
    #[command(flatten)]
    pub opts: CaseOpts,
}

/// `--vtk EVERY`: a positive whole number of steps (clap names the option in its error, and
/// exits with code 2 as for any invalid argument).
fn parse_vtk_every(s: &str) -> Result<u64, String> {
    match s.parse::<u64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err("allowed: a whole number of steps, 1 or more".to_string()),
    }
}

pub fn run(a: ReproduceArgs) -> anyhow::Result<()> {
    let ReproduceArgs {
        which,
        out,
        t_end,
        vtk,
        opts,
    } = a;
    opts.check()?;
    if let (Some(every), []) = (vtk, which.runs().as_slice()) {
        return Err(ConfigError {
            field: "vtk",
            value: every.to_string(),
            allowed: "only with a reproduction that runs a case (not fig2)",
        }
        .into());
    }
    let t_end_given = t_end;
    let t_end = t_end.unwrap_or(which.default_t_end());
    let mut applied = Applied::default();
    for c in which.base_configs() {
        applied.0.extend(opts.apply(c)?.1 .0);
    }
    opts.refuse_unused(&applied)?;
    // A run with options (or another end time) writes beside the literal results, not over
    // them.
    let t_suffix = t_end_given.map(|t| format!("t-end-{t}"));
    let suffix = match (opts.suffix(), t_suffix) {
        (Some(a), Some(b)) => Some(format!("{a}-{b}")),
        (a, b) => a.or(b),
    };
    let root = super::out_root();
    let out = out.unwrap_or_else(|| match suffix {
        Some(suffix) => match which {
            Which::All => root.join(format!("all-{suffix}")),
            w => root.join(format!("{}-{suffix}", w.name())),
        },
        None => which.out_dir(&root),
    });
    let progress = Progress::new(opts.quiet);
    let adjust = |c: RunConfig| opts.apply(c).map(|r| r.0);
    let mut warned = Vec::new();
    for run in which.runs() {
        let cfg = adjust(run.config())?;
        // The paper's figures are of parallel flows (profiles of v_x across the gap).
        if cfg.scene.decays() {
            return Err(ConfigError {
                field: "scene",
                value: cfg.scene.kind.name().to_string(),
                allowed: "a parallel flow (poiseuille, kolmogorov, couette): the Taylor-Green vortex runs with sphx run --scene taylor-green",
            }
            .into());
        }
        let limits = cfg.step_limits();
        for name in limits.exceeded(cfg.dt) {
            if !warned.contains(&(name, cfg.dt)) {
                warned.push((name, cfg.dt));
                progress.println(&format!(
                    "sphx: warning: dt = {} s exceeds the {name} limit (acoustic {:.3e}, viscous {:.3e}, force {:.3e} s)",
                    cfg.dt, limits.acoustic, limits.viscous, limits.force
                ));
            }
        }
    }
    let start = std::time::Instant::now();
    let reports = reproduce(which, &adjust, t_end, &out, opts.slim, vtk, &progress)?;
    for r in &reports {
        println!("{}", summary(r));
    }
    println!(
        "{}: wrote {} in {:.1} s",
        which.name(),
        out.display(),
        start.elapsed().as_secs_f64()
    );
    // Last, the finding in words: each run's ending, verdict and errors.
    let found: Vec<String> = reports
        .iter()
        .map(|r| format!("{}: {}", r.name, crate::analysis::finding::run_brief(r)))
        .collect();
    if !found.is_empty() {
        println!("finding: {}.", found.join("; "));
    }
    Ok(())
}

/// One line per run: outcome, drift verdict, error, speed.
fn summary(r: &RunReport) -> String {
    let last = r.samples.last();
    format!(
        "{}: {} to t = {:.2} s in {:.1} s ({:.2e} particle-steps/s); drift: {}; final L-inf error {:.3} %, vmax {:.6e} m/s",
        r.name,
        r.outcome,
        last.map_or(0.0, |s| s.t),
        r.perf.wall_s,
        r.perf.particle_steps_per_s,
        r.drift.summary,
        last.map_or(f64::NAN, |s| 100.0 * s.linf_rel),
        last.map_or(f64::NAN, |s| s.vmax),
    )
}

/// Run reproduction `which` to `t_end`, each run's configuration passed through `adjust` (the
/// command line's options), and write its files into `out` (`slim`: the runs' JSON without
/// per-particle profiles and snapshots; `vtk`: ParaView snapshots every that many steps into
/// `out/vtk/<run>/`, see [`crate::output::vtk`]). Returns the runs' reports.
pub fn reproduce(
    which: Which,
    adjust: &dyn Fn(RunConfig) -> Result<RunConfig, SetupError>,
    t_end: f64,
    out: &Path,
    slim: bool,
    vtk: Option<u64>,
    progress: &Progress,
) -> anyhow::Result<Vec<RunReport>> {
    let runs = which.runs();
    let specs: Vec<CaseSpec> = runs
        .iter()
        .map(|r| Ok(r.spec(adjust(r.config())?, t_end)))
        .collect::<Result<_, SetupError>>()?;
    let sink = vtk.map(|every| VtkOutput::per_run(out.join("vtk"), every));
    for s in &specs {
        s.validate()?;
    }
    // Fig. 2's two layouts, only where they are drawn (a scene without walls has no mesh).
    let layouts = if which
        .entries()
        .iter()
        .any(|e| e.kind == page::Kind::Layouts)
    {
        let c = FIG2_LAYOUTS
            .iter()
            .map(|r| adjust(r.config()))
            .collect::<Result<Vec<_>, _>>()?;
        for c in &c {
            c.validate()?;
        }
        c
    } else {
        Vec::new()
    };
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;
    let reports = run_ensemble_with(&specs, progress, sink.as_ref().map(|s| s as &dyn Sink))?;
    let by_run: Vec<(Run, RunReport)> = runs.iter().copied().zip(reports.clone()).collect();
    let written = page::Written {
        out,
        all: which == Which::All,
        reports: &by_run,
        layouts: &layouts,
        slim,
        reference: Path::new(super::REFERENCE_ROOT),
    };
    // Each output is written on its own: one that fails (a full disk, a path that is not a
    // directory) is reported at the end, after every other has been written. Fig. 3 last: its
    // page reads Fig. 6's record beside it, this run's when both are written.
    let mut entries = which.entries();
    entries.sort_by_key(|e| e.which == Which::Fig3);
    let mut failures: Vec<String> = Vec::new();
    for e in entries {
        if let Err(err) = page::write(e, &written) {
            failures.push(format!("{}: {err:#}", e.name));
        }
    }
    if which == Which::All {
        if let Err(err) = page::index::write(out) {
            failures.push(format!("index.html: {err:#}"));
        }
    }
    if !failures.is_empty() {
        anyhow::bail!(
            "{} of the outputs could not be written (the others were): {}",
            failures.len(),
            failures.join("; ")
        );
    }
    if let Some(s) = &sink {
        s.check()?;
    }
    Ok(reports)
}
