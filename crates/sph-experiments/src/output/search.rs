//! The search's files: `search.json`, `search.md` (a row per run) and `search.svg`,
//! `search-morrisvisc.svg` (the L-inf error of every run).

use super::plot;
use crate::analysis::search::SearchReport;
use crate::records::{write_atomic, write_json};
use anyhow::Context;
use sph_core::Viscosity;
use std::path::Path;

/// Write the search's files into `out`.
pub fn write(report: &SearchReport, out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;
    write_json(&out.join("search.json"), &report)?;
    write_atomic(&out.join("search.md"), markdown(report).as_bytes())?;
    // Two panels' worth: the paper's method, and the viscosity probe. Errors are capped at
    // 10 v0 so that a blow-up (to 1e30) does not flatten every other curve.
    for (file, title, viscosity) in [
        (
            "search.svg",
            "SPH from the lattice, the paper's eq. 14: L∞ error (capped at 10 v0)",
            Viscosity::Stress,
        ),
        (
            "search-morrisvisc.svg",
            "SPH from the lattice, Morris's viscous term: L∞ error (capped at 10 v0)",
            Viscosity::Morris,
        ),
    ] {
        let series: Vec<(String, Vec<(f64, f64)>)> = report
            .rows
            .iter()
            .filter(|r| r.choice.viscosity == viscosity)
            .map(|r| {
                let capped = r.series.iter().map(|&(t, e)| (t, e.min(10.0))).collect();
                (r.name.clone(), capped)
            })
            .collect();
        if !series.is_empty() {
            plot::runs_svg(&out.join(file), title, "L∞ error / v0", &series)?;
        }
    }
    Ok(())
}

/// The search as a Markdown table, one row per run.
pub fn markdown(r: &SearchReport) -> String {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.2}", 100.0 * v));
    let t = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
    let mut s = format!(
        "Conventional SPH from the lattice to {} s. Verdicts (the rule the studies use too): accurate means the developed flow's median L∞ error over 1-2 s is at most {} % of v0; paper-like means accurate and a drift onset (or, with no drift before it, a divergence) between {} and {} s.\n\n| run | wall | offset (dx) | EOS | density | dt (s) | viscosity | L∞ 0.1 s (%) | L∞ 1 s (%) | L∞ 10 s (%) | L∞ end (%) | drift onset (s) | diverged (s) | verdict | wall time (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        r.t_end,
        100.0 * r.early_tolerance,
        r.paper_onset_window_s.0,
        r.paper_onset_window_s.1
    );
    for row in &r.rows {
        let c = &row.choice;
        s += &format!(
            "| {} | {} | {} | {} | {} | {:e} | {} | {} | {} | {} | {} | {} | {} | {:?} | {:.0} |\n",
            row.name,
            c.wall.name(),
            c.wall_offset,
            c.eos.name(),
            c.density.name(),
            c.dt,
            c.viscosity.name(),
            pct(row.error_0_1),
            pct(row.error_1),
            pct(row.error_10),
            pct(row.error_end),
            t(row.drift_onset_s),
            t(row.diverged_at_s),
            row.verdict,
            row.wall_s
        );
    }
    s
}
