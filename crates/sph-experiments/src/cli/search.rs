//! `sphx search`: the grid over the paper's open choices for conventional SPH on the lattice,
//! each run classified against the paper's Fig. 3.

use crate::analysis::search::{grid, search};
use crate::run::Progress;
use clap::Args;
use sph_core::{ConfigError, RunConfig};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SearchArgs {
    /// Output directory [default: out/search].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// End time (s).
    #[arg(long, default_value_t = 30.0)]
    pub t_end: f64,
    /// Run only the grid points whose name contains this text (e.g. "morris").
    #[arg(long)]
    pub only: Option<String>,
    /// Hide the progress bars.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(a: SearchArgs) -> anyhow::Result<()> {
    let out = a.out.unwrap_or_else(|| super::default_out("search"));
    let choices: Vec<_> = grid()
        .into_iter()
        .filter(|c| {
            a.only
                .as_ref()
                .is_none_or(|o| c.name().contains(o.as_str()))
        })
        .collect();
    if choices.is_empty() {
        return Err(ConfigError {
            field: "only",
            value: a.only.unwrap_or_default(),
            allowed: "text contained in a grid point's name (see search.md)",
        }
        .into());
    }
    let progress = Progress::new(a.quiet);
    let start = std::time::Instant::now();
    let r = search(RunConfig::default(), &choices, a.t_end, &progress)?;
    crate::output::search::write(&r, &out)?;
    for row in &r.rows {
        println!(
            "{}: {:?}; L-inf {} at 1 s, drift onset {}, {}",
            row.name,
            row.verdict,
            row.error_1
                .map_or("n/a".to_string(), |e| format!("{:.2} %", 100.0 * e)),
            row.drift_onset_s
                .map_or("none".to_string(), |t| format!("{t:.1} s")),
            row.outcome
        );
    }
    println!(
        "search: {} runs, paper-like: {:?}; wrote {} in {:.1} s",
        r.rows.len(),
        r.paper_like,
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
