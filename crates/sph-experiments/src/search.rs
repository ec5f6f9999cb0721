//! The scripted search over the choices the paper leaves open: conventional SPH on
//! the lattice, run long, for every combination of wall treatment (and wall-particle offset),
//! equation of state, density model and time step, each classified against the paper's
//! behaviour (accurate to about 1 s, drifting after about 10 s).
//!
//! Only leap-frog is searched over for the integrator: it is the one Liu & Liu's code uses and
//! the only one implemented; halving dt is the probe of time-integration error.

use crate::plot;
use crate::progress::Progress;
use crate::report::{write_atomic, write_json, Outcome, Provenance, RunReport, SCHEMA_VERSION};
use crate::runner::{run_ensemble, CaseSpec};
use anyhow::Context;
use serde::Serialize;
use sph_core::diagnostics::DriftStatus;
use sph_core::physics::eos::Eos;
use sph_core::wall::WallKind;
use sph_core::{DensityModel, RunConfig, Viscosity};
use std::path::Path;

/// How a run compares with the paper's Fig. 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Blew up (NaN or a particle through a wall) before the flow developed (1 s).
    DivergedEarly,
    /// L-inf error above 5 % of v0 at 1 s: wrong before any disorder (e.g. the frozen lattice).
    WrongFromStart,
    /// Accurate at 1 s, drift onset before 5 s. Here and below, a run that diverges with no
    /// drift onset before it counts its divergence as the onset.
    EarlyDrift,
    /// Accurate at 1 s, drift onset between 5 and 20 s: the paper's behaviour.
    PaperLike,
    /// Accurate at 1 s, drift onset after 20 s.
    LateDrift,
    /// Accurate at 1 s and no drift to the end.
    Accurate,
    /// Ended (healthy) before 1 s, or before the detector could judge the developed flow: too
    /// short to say.
    TooShort,
}

/// The early-accuracy bound at 1 s and the onset window of the paper's drift (s).
pub const EARLY_TOLERANCE: f64 = 0.05;
pub const PAPER_ONSET: (f64, f64) = (5.0, 20.0);

/// The L-inf error over v0 of the sample at time t, if the run got there.
pub fn error_at(r: &RunReport, t: f64) -> Option<f64> {
    r.sample_at(t).map(|s| s.linf_rel)
}

/// Classify one run.
pub fn classify(r: &RunReport) -> Verdict {
    let d = &r.drift;
    classify_parts(error_at(r, 1.0), d.status, d.onset_s, d.diverged_at_s())
}

/// Classify from the L-inf error at 1 s, the detector's status, its drift onset and the
/// divergence time. A run that diverges with no drift onset before it counts its divergence
/// as the onset.
pub fn classify_parts(
    error_1s: Option<f64>,
    status: DriftStatus,
    onset: Option<f64>,
    diverged: Option<f64>,
) -> Verdict {
    match (error_1s, onset.or(diverged), diverged) {
        (_, _, Some(t)) if t < 1.0 => Verdict::DivergedEarly,
        (None, _, Some(_)) => Verdict::DivergedEarly,
        (None, _, None) => Verdict::TooShort,
        (Some(e), _, _) if e.is_nan() || e > EARLY_TOLERANCE => Verdict::WrongFromStart,
        (_, Some(t), _) if t < PAPER_ONSET.0 => Verdict::EarlyDrift,
        (_, Some(t), _) if t <= PAPER_ONSET.1 => Verdict::PaperLike,
        (_, Some(_), _) => Verdict::LateDrift,
        (_, None, _) if status == DriftStatus::Undetermined => Verdict::TooShort,
        (_, None, _) => Verdict::Accurate,
    }
}

/// One point of the search grid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Choice {
    pub wall: WallKind,
    /// Wall-particle x offset against the fluid columns (dx).
    pub wall_offset: f64,
    pub eos: Eos,
    pub density: DensityModel,
    pub dt: f64,
    /// The viscous term: the paper's eq. 14 stress form, or Morris's Laplacian (a probe,
    /// outside the paper's method).
    pub viscosity: Viscosity,
}

impl Choice {
    pub fn name(&self) -> String {
        let wall = match self.wall {
            WallKind::Repulsive if self.wall_offset != 0.0 => {
                format!("repulsive{}", self.wall_offset)
            }
            w => w.name().to_string(),
        };
        let visc = match self.viscosity {
            Viscosity::Stress => "",
            Viscosity::Morris => "-morrisvisc",
        };
        format!(
            "{wall}-{}-{}-dt{:e}{visc}",
            self.eos.name(),
            self.density.name(),
            self.dt
        )
    }

    pub fn apply(&self, mut c: RunConfig) -> RunConfig {
        c.wall = c.wall.with_kind(self.wall);
        c.wall.x_offset = self.wall_offset;
        c.eos = self.eos;
        c.density = self.density;
        c.dt = self.dt;
        c.viscosity = self.viscosity;
        c
    }
}

/// The grid: 3 walls (one repulsive row in line with the fluid columns or between them, or
/// Morris's rows) x 2 EOS x 2 density models x 2 time steps = 24 runs within the paper's open
/// choices, then the same walls, EOS and density models at dt = 1e-4 s with Morris's viscous
/// term in place of eq. 14's (12 runs): a probe of where the drift comes from.
pub fn grid() -> Vec<Choice> {
    let mut v = Vec::new();
    for viscosity in [Viscosity::Stress, Viscosity::Morris] {
        let dts: &[f64] = match viscosity {
            Viscosity::Stress => &[1e-4, 5e-5],
            Viscosity::Morris => &[1e-4],
        };
        v.extend(grid_at(viscosity, dts));
    }
    v
}

fn grid_at(viscosity: Viscosity, dts: &[f64]) -> Vec<Choice> {
    let mut v = Vec::new();
    for (wall, wall_offset) in [
        (WallKind::Repulsive, 0.0),
        (WallKind::Repulsive, 0.5),
        (WallKind::Morris, 0.0),
    ] {
        for eos in [Eos::Linear, Eos::Offset] {
            for density in [DensityModel::Continuity, DensityModel::Summation] {
                for &dt in dts {
                    v.push(Choice {
                        wall,
                        wall_offset,
                        eos,
                        density,
                        dt,
                        viscosity,
                    });
                }
            }
        }
    }
    v
}

/// One run of the search, summarised.
#[derive(Clone, Debug, Serialize)]
pub struct SearchRow {
    pub name: String,
    pub choice: Choice,
    pub verdict: Verdict,
    pub outcome: Outcome,
    /// L-inf error over v0 at 0.1, 1, 10 s and at the end (null: not reached).
    pub error_0_1: Option<f64>,
    pub error_1: Option<f64>,
    pub error_10: Option<f64>,
    pub error_end: Option<f64>,
    pub t_reached: f64,
    pub drift_onset_s: Option<f64>,
    pub diverged_at_s: Option<f64>,
    pub wall_s: f64,
    pub particle_steps_per_s: f64,
    /// (t, L-inf error / v0) at every sample.
    pub series: Vec<(f64, f64)>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SearchReport {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub t_end: f64,
    pub early_tolerance: f64,
    pub paper_onset_window_s: (f64, f64),
    /// The paper-like runs within the paper's method (eq. 14 viscosity), if any.
    pub paper_like: Vec<String>,
    pub rows: Vec<SearchRow>,
}

/// Run the grid (`choices`) to `t_end` from `base` (the literal setup) and write
/// search.json, search.md and search.svg into `out`.
pub fn search(
    base: RunConfig,
    choices: &[Choice],
    t_end: f64,
    out: &Path,
    progress: &Progress,
) -> anyhow::Result<SearchReport> {
    let specs: Vec<CaseSpec> = choices
        .iter()
        .map(|c| {
            let mut s = CaseSpec::new(c.name(), c.apply(base), t_end);
            s.sample_interval = s.sample_interval.min(t_end);
            s
        })
        .collect();
    for s in &specs {
        s.validate()?;
    }
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;
    let reports = run_ensemble(&specs, progress)?;
    let rows: Vec<SearchRow> = reports
        .iter()
        .zip(choices)
        .map(|(r, c)| SearchRow {
            name: r.name.clone(),
            choice: *c,
            verdict: classify(r),
            outcome: r.outcome.clone(),
            error_0_1: error_at(r, 0.1),
            error_1: error_at(r, 1.0),
            error_10: error_at(r, 10.0),
            error_end: error_at(r, t_end),
            t_reached: r.samples.last().map_or(0.0, |s| s.t),
            drift_onset_s: r.drift.onset_s,
            diverged_at_s: r.drift.diverged_at_s(),
            wall_s: r.perf.wall_s,
            particle_steps_per_s: r.perf.particle_steps_per_s,
            series: r.samples.iter().map(|s| (s.t, s.linf_rel)).collect(),
        })
        .collect();
    let report = SearchReport {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        t_end,
        early_tolerance: EARLY_TOLERANCE,
        paper_onset_window_s: PAPER_ONSET,
        paper_like: rows
            .iter()
            .filter(|r| r.verdict == Verdict::PaperLike && r.choice.viscosity == Viscosity::Stress)
            .map(|r| r.name.clone())
            .collect(),
        rows,
    };
    write_json(&out.join("search.json"), &report)?;
    write_atomic(&out.join("search.md"), markdown(&report).as_bytes())?;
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
    Ok(report)
}

/// The search as a Markdown table, one row per run.
pub fn markdown(r: &SearchReport) -> String {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.2}", 100.0 * v));
    let t = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
    let mut s = format!(
        "Conventional SPH from the lattice to {} s. Verdicts: accurate means L∞ error <= {} % of v0 at 1 s; paper-like means accurate and a drift onset between {} and {} s.\n\n| run | wall | offset (dx) | EOS | density | dt (s) | viscosity | L∞ 0.1 s (%) | L∞ 1 s (%) | L∞ 10 s (%) | L∞ end (%) | drift onset (s) | diverged (s) | verdict | wall time (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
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
