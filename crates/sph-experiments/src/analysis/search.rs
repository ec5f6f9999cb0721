//! The scripted search over the choices the paper leaves open: conventional SPH on
//! the lattice, run long, for every combination of wall treatment (and wall-particle offset),
//! equation of state, density model and time step, each classified against the paper's
//! behaviour (accurate to about 1 s, drifting after about 10 s).
//!
//! Only leap-frog is searched over for the integrator: it is the one Liu & Liu's code uses and
//! the only one implemented; halving dt is the probe of time-integration error.

use super::classify::{classify, error_at, Fig3Class, PAPER_ONSET};
use crate::records::{Outcome, Provenance, SCHEMA_VERSION};
use crate::run::{run_ensemble, CaseSpec, Progress};
use crate::setup::resolve::{resolve_strict, Override, SetupError};
use serde::Serialize;
use sph_core::diagnostics::DriftCriterion;
use sph_core::physics::eos::Eos;
use sph_core::wall::WallKind;
use sph_core::{DensityModel, RunConfig, Viscosity};

/// One point of the search grid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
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

    /// The grid point as overrides for the one resolver.
    pub fn overrides(&self) -> Vec<Override> {
        vec![
            Override::new("wall", self.wall.name()),
            Override::new("wall.x_offset", self.wall_offset),
            Override::new("eos", self.eos.name()),
            Override::new("density", self.density.name()),
            Override::new("dt", self.dt),
            Override::new("viscosity", self.viscosity.name()),
        ]
    }

    /// The grid point on `base`.
    pub fn apply(&self, base: RunConfig) -> Result<RunConfig, SetupError> {
        resolve_strict(base, &self.overrides())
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
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct SearchRow {
    pub name: String,
    pub choice: Choice,
    pub verdict: Fig3Class,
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

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct SearchReport {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub t_end: f64,
    /// The accuracy tolerance of the developed flow (the drift criterion's `accuracy_tol`).
    pub early_tolerance: f64,
    pub paper_onset_window_s: (f64, f64),
    /// The paper-like runs within the paper's method (eq. 14 viscosity), if any.
    pub paper_like: Vec<String>,
    pub rows: Vec<SearchRow>,
}

/// Run the grid (`choices`) to `t_end` from `base` (the literal setup) and classify each run.
pub fn search(
    base: RunConfig,
    choices: &[Choice],
    t_end: f64,
    progress: &Progress,
) -> anyhow::Result<SearchReport> {
    let specs: Vec<CaseSpec> = choices
        .iter()
        .map(|c| {
            let mut s = CaseSpec::new(c.name(), c.apply(base)?, t_end);
            s.sample_interval = s.sample_interval.min(t_end);
            Ok(s)
        })
        .collect::<Result<_, SetupError>>()?;
    for s in &specs {
        s.validate()?;
    }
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
        early_tolerance: DriftCriterion::default().accuracy_tol,
        paper_onset_window_s: PAPER_ONSET,
        paper_like: rows
            .iter()
            .filter(|r| {
                r.verdict == Fig3Class::PaperLike && r.choice.viscosity == Viscosity::Stress
            })
            .map(|r| r.name.clone())
            .collect(),
        rows,
    };
    Ok(report)
}
