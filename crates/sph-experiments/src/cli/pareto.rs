//! `sphx pareto`: speed against error for every scheme, resolution and layout; the convergence
//! with dx; FPM's error budget.

use crate::analysis::pareto::{pareto, ParetoOptions, ParetoReport};
use crate::output::plot::fmt_sig;
use crate::run::Progress;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ParetoArgs {
    /// Output directory [default: out/pareto].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Horizon of the frontier and budget runs (s).
    #[arg(long, default_value_t = 1.0)]
    pub t_end: f64,
    /// Horizon of the convergence runs (s).
    #[arg(long, default_value_t = 0.1)]
    pub fine_t_end: f64,
    /// Leave out FPM's error budget.
    #[arg(long)]
    pub no_budget: bool,
    /// Runs at once, one thread each (1: every run timed alone) [default: the machine's
    /// cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Hide the progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// Run nothing: draw the page and the figures again from a finished study's `pareto.json`
    /// (into its own folder unless `--out` says otherwise), keeping the record's provenance.
    #[arg(long, value_name = "PARETO_JSON", conflicts_with_all = ["t_end", "fine_t_end", "no_budget", "jobs"])]
    pub from: Option<PathBuf>,
}

pub fn run(a: ParetoArgs) -> anyhow::Result<()> {
    if let Some(file) = &a.from {
        let r: ParetoReport = crate::records::read_json(file)?;
        let out = a.out.clone().unwrap_or_else(|| {
            file.parent()
                .map_or_else(|| PathBuf::from("."), std::path::Path::to_path_buf)
        });
        std::fs::create_dir_all(&out)?;
        crate::output::pareto_page::write_outputs(&r, &out)?;
        println!(
            "pareto: drew {} from {} (commit {}), running nothing",
            out.display(),
            file.display(),
            r.provenance.git_commit
        );
        return Ok(());
    }
    let opts = ParetoOptions {
        out: a.out.unwrap_or_else(|| super::default_out("pareto")),
        t_end: a.t_end,
        fine_t_end: a.fine_t_end,
        no_budget: a.no_budget,
        jobs: a.jobs.unwrap_or_else(super::default_jobs),
    };
    opts.validate()?;
    let progress = Progress::new(a.quiet);
    let r = pareto(&opts, &progress)?;
    crate::output::pareto_page::write_outputs(&r, &opts.out)?;
    for x in r.rows.iter().filter(|x| x.non_dominated) {
        println!(
            "front ({}): {} {} x {}: {} s per simulated s, L-inf {:.3} % at {} s",
            x.layout.name(),
            x.scheme.name(),
            x.nx,
            x.ny,
            fmt_sig(x.wall_s_per_sim_s),
            100.0 * x.linf_rel_end.unwrap_or(f64::NAN),
            r.t_end
        );
    }
    for f in &r.fits {
        println!(
            "order ({} {}): {:.2} (r2 {:.3})",
            f.scheme.name(),
            f.measure,
            f.order,
            f.r2
        );
    }
    println!(
        "pareto: {} runs in {:.0} s; wrote {}",
        r.rows.len() + r.convergence.len() + r.budget.len(),
        r.wall_s,
        opts.out.display()
    );
    Ok(())
}
