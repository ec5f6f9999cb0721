//! Report types: what a reproduction writes as JSON. Serialize-only, with a schema version.

use serde::Serialize;
use sph_core::diagnostics::{DriftVerdict, Profile, Sample, Snapshot};
use sph_core::integrate::StepLimits;
use sph_core::scene::LayoutStats;
use sph_core::RunConfig;
use std::path::Path;

/// Bumped whenever a field changes meaning or disappears.
pub const SCHEMA_VERSION: u32 = 3;

/// Crate version and git commit of the code that produced a report.
#[derive(Clone, Debug, Serialize)]
pub struct Provenance {
    pub crate_version: &'static str,
    pub git_commit: &'static str,
}

impl Provenance {
    pub fn current() -> Self {
        Provenance {
            crate_version: env!("CARGO_PKG_VERSION"),
            git_commit: env!("SPHX_GIT_COMMIT"),
        }
    }
}

/// Every parameter of a run and the quantities derived from them.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    pub config: RunConfig,
    pub t_end: f64,
    pub sample_interval: f64,
    /// Sound speed in force (m/s).
    pub sound_speed: f64,
    pub dt_limits: StepLimits,
    /// Names of the limits dt exceeds.
    pub dt_exceeds: Vec<&'static str>,
    pub v0: f64,
    pub reynolds: f64,
    pub dx: f64,
    /// h of the lattice layouts and of the walls (m); a mesh's fluid h range is in `layout`.
    pub h: f64,
    pub n_fluid: usize,
    pub n_wall: usize,
    /// Repulsive-force cut-off in force (m), for repulsive walls.
    pub repulsion_r0: Option<f64>,
    /// The rate terms in force beyond pass 2 (the repulsive force, Laplacian viscosity,
    /// delta-SPH), by name and source.
    pub terms: Vec<&'static str>,
    /// The initial layout: spacing, volumes, smoothing lengths, mesh quality.
    pub layout: LayoutStats,
}

/// Speed of a run.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Perf {
    pub wall_s: f64,
    pub steps: u64,
    /// Fluid particle-steps per second.
    pub particle_steps_per_s: f64,
    /// Neighbour-list entries processed per second (directed pairs, skin included).
    pub pair_evals_per_s: f64,
    pub neighbour_builds: u64,
    pub threads: usize,
}

/// One run, as written to `<name>.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    pub schema_version: u32,
    pub name: String,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub case: Case,
    /// "ok", or how the run ended early.
    pub outcome: String,
    pub samples: Vec<Sample>,
    pub profiles: Vec<Profile>,
    pub snapshots: Vec<Snapshot>,
    pub drift: DriftVerdict,
    pub perf: Perf,
}

impl RunReport {
    /// The sample taken at time t (the same time step), if the run got there.
    pub fn sample_at(&self, t: f64) -> Option<&Sample> {
        let dt = self.case.config.dt;
        self.samples
            .iter()
            .find(|s| (s.t / dt).round() == (t / dt).round())
    }
}

/// One row of Table 1.
#[derive(Clone, Debug, Serialize)]
pub struct Table1Row {
    pub t: f64,
    pub layout: &'static str,
    /// Our maximum velocity (m/s), or null if the run did not reach t.
    pub vmax: Option<f64>,
    /// (vmax - v0) / v0 in percent.
    pub error_pct: Option<f64>,
    pub paper_vmax: f64,
    pub paper_error_pct: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Table1 {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub v0: f64,
    pub rows: Vec<Table1Row>,
    /// The runs behind the rows: name, drift status, wall time.
    pub runs: Vec<serde_json::Value>,
}

/// Write `contents` to `path` through a temporary file and a rename, so that an interrupted
/// write never leaves a truncated file behind.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, contents)?;
    std::fs::rename(&tmp, path)
}

/// Text escaped for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Serialize to pretty JSON and write atomically. Non-finite floats become null.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    write_atomic(path, text.as_bytes())?;
    Ok(())
}
