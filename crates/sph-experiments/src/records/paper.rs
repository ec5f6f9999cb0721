//! The records of the paper's figures that are not one run's report: Fig. 2's layouts and
//! Fig. 8's snapshot (Liu & Chang 2010, Sec. 4). Table 1's is in [`super::report`].

use super::report::Provenance;
use serde::Serialize;
use sph_core::diagnostics::Snapshot;
use sph_core::scene::LayoutStats;
use sph_core::RunConfig;

/// Fig. 8: the snapshot nearest 15 s, with velocity vectors.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Fig8 {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The run the snapshot comes from.
    pub run: String,
    pub config: RunConfig,
    /// The time of the snapshot drawn.
    pub snapshot_t: Option<f64>,
    /// The snapshot's largest |v_x| and |v_y| (m/s), what the page's answer compares; `None`
    /// without a snapshot, and in records written before they were recorded.
    #[serde(default)]
    pub vx_max: Option<f64>,
    #[serde(default)]
    pub vy_max: Option<f64>,
    /// Drawn in `fig8.svg`, not written (particle data goes to `--vtk`).
    #[serde(skip)]
    pub snapshot: Option<Snapshot>,
}

/// Fig. 2: the two initial layouts and their statistics.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Fig2 {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    /// Lattice, then mesh.
    pub layouts: Vec<Fig2Layout>,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Fig2Layout {
    pub config: RunConfig,
    pub stats: LayoutStats,
    /// Drawn in `fig2.svg`, not written (particle data goes to `--vtk`).
    #[serde(skip)]
    pub snapshot: Snapshot,
}
