//! The paper's reproductions: what each runs and what it writes.
//!
//! | name   | run                                   | writes                                          |
//! |--------|---------------------------------------|-------------------------------------------------|
//! | fig3   | SPH, lattice (the paper's setup)      | fig3.json, fig3.svg, fig4.svg, error.svg, consistency.svg |
//! | fig6   | FPM, lattice                          | fig6.json, fig6.svg, fig6-positions.svg, error.svg, consistency.svg |
//! | table1 | FPM, lattice, to 30 s                 | table1.json, table1.md, table1-run.json         |

use crate::plot;
use crate::progress::Progress;
use crate::report::{
    write_atomic, write_json, Provenance, RunReport, Table1, Table1Row, SCHEMA_VERSION,
};
use crate::runner::{run_case, CaseSpec};
use anyhow::Context;
use sph_core::{RunConfig, Scheme};
use std::path::Path;

/// Figure times of the paper's Fig. 3 (s).
pub const FIG3_TIMES: [f64; 7] = [0.01, 0.1, 1.0, 10.0, 10.5, 11.0, 11.5];
/// Fig. 4 snapshot times (s).
pub const FIG4_TIMES: [f64; 3] = [1.0, 10.0, 11.5];
/// Fig. 6 times (s).
pub const FIG6_TIMES: [f64; 3] = [0.01, 0.1, 1.0];

/// The paper's Table 1, regular rows: (t, vmax in m/s, error %).
pub const TABLE1_REGULAR: [(f64, f64, f64); 3] = [
    (10.0, 2.501360e-5, 0.0544),
    (20.0, 2.501400e-5, 0.0560),
    (30.0, 2.501320e-5, 0.0528),
];

/// A reproduction's name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Which {
    Fig3,
    Fig6,
    Table1,
}

impl Which {
    pub fn name(self) -> &'static str {
        match self {
            Which::Fig3 => "fig3",
            Which::Fig6 => "fig6",
            Which::Table1 => "table1",
        }
    }

    /// The configuration the reproduction runs unless told otherwise.
    pub fn default_config(self) -> RunConfig {
        match self {
            Which::Fig3 => RunConfig::default(),
            Which::Fig6 | Which::Table1 => RunConfig {
                scheme: Scheme::Fpm,
                ..RunConfig::default()
            },
        }
    }

    /// Default end time (s).
    pub fn default_t_end(self) -> f64 {
        30.0
    }
}

/// Run reproduction `which` with `config` to `t_end` and write its files into `out`.
pub fn reproduce(
    which: Which,
    config: RunConfig,
    t_end: f64,
    out: &Path,
    progress: &Progress,
) -> anyhow::Result<RunReport> {
    let mut spec = CaseSpec::new(which.name(), config, t_end);
    // Sample every 0.1 s, or at the end of a shorter run.
    spec.sample_interval = spec.sample_interval.min(t_end);
    match which {
        Which::Fig3 => {
            spec.profile_times = FIG3_TIMES.to_vec();
            spec.snapshot_times = FIG4_TIMES.to_vec();
        }
        Which::Fig6 => {
            spec.profile_times = FIG6_TIMES.to_vec();
            spec.snapshot_times = FIG4_TIMES.to_vec();
        }
        Which::Table1 => {
            spec.profile_times = TABLE1_REGULAR.iter().map(|r| r.0).collect();
        }
    }
    spec.validate()?;
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;
    let report = run_case(&spec, progress)?;
    write_run(which, &report, out)?;
    Ok(report)
}

fn label(r: &RunReport) -> String {
    let c = &r.case.config;
    format!(
        "{} {}, {} wall, {} EOS",
        r.name,
        c.scheme.name().to_uppercase(),
        c.wall.treatment.name(),
        c.eos.name()
    )
}

/// Write a finished run's JSON and figures.
pub fn write_run(which: Which, r: &RunReport, out: &Path) -> anyhow::Result<()> {
    let scene = r.case.config.scene;
    let exact = move |y: f64, t: f64| scene.vx(y, t);
    let title = label(r);
    match which {
        Which::Fig3 | Which::Fig6 => {
            let stem = which.name();
            write_json(&out.join(format!("{stem}.json")), r)?;
            plot::profiles_svg(
                &out.join(format!("{stem}.svg")),
                &format!("{title}: v_x across the channel"),
                &r.profiles,
                r.case.v0,
                scene.gap,
                &exact,
            )?;
            let pos = if which == Which::Fig3 {
                "fig4.svg".to_string()
            } else {
                format!("{stem}-positions.svg")
            };
            plot::positions_svg(
                &out.join(pos),
                // Short: one panel (a short run) is narrow.
                &format!(
                    "{} {}: positions",
                    r.name,
                    r.case.config.scheme.name().to_uppercase()
                ),
                &r.snapshots,
                scene.width,
                scene.gap,
                false,
            )?;
            plot::consistency_svg(
                &out.join("consistency.svg"),
                &format!("{title}: consistency and disorder"),
                &r.samples,
                r.drift.onset_s,
            )?;
            plot::errors_svg(
                &out.join("error.svg"),
                &format!("{title}: error against time"),
                &r.samples,
                r.drift.onset_s,
                r.drift.threshold,
            )?;
        }
        Which::Table1 => {
            write_json(&out.join("table1-run.json"), r)?;
            let table = table1(r);
            write_json(&out.join("table1.json"), &table)?;
            write_atomic(&out.join("table1.md"), table1_markdown(&table).as_bytes())?;
        }
    }
    Ok(())
}

/// Table 1's regular rows from an FPM lattice run.
pub fn table1(r: &RunReport) -> Table1 {
    let v0 = r.case.v0;
    let dt = r.case.config.dt;
    let rows = TABLE1_REGULAR
        .iter()
        .map(|&(t, paper_vmax, paper_error_pct)| {
            let s = r
                .samples
                .iter()
                .find(|s| (s.t / dt).round() == (t / dt).round());
            let vmax = s.map(|s| s.vmax).filter(|v| v.is_finite());
            Table1Row {
                t,
                layout: "regular",
                vmax,
                error_pct: vmax.map(|v| 100.0 * (v - v0) / v0),
                paper_vmax,
                paper_error_pct,
            }
        })
        .collect();
    Table1 {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        v0,
        rows,
        runs: vec![serde_json::json!({
            "name": r.name, "file": "table1-run.json", "drift": r.drift.status, "outcome": r.outcome, "wall_s": r.perf.wall_s
        })],
    }
}

fn table1_markdown(t: &Table1) -> String {
    let mut s = String::from("| t (s) | layout | vmax (1e-5 m/s) | error (%) | paper vmax (1e-5 m/s) | paper error (%) |\n|---|---|---|---|---|---|\n");
    for r in &t.rows {
        let f = |v: Option<f64>, scale: f64, d: usize| {
            v.map_or("n/a".to_string(), |v| format!("{:.*}", d, v * scale))
        };
        s += &format!(
            "| {} | {} | {} | {} | {:.6} | {:.4} |\n",
            r.t,
            r.layout,
            f(r.vmax, 1e5, 6),
            f(r.error_pct, 1.0, 4),
            r.paper_vmax * 1e5,
            r.paper_error_pct
        );
    }
    s
}
