//! The paper's runs: the four cases behind every figure and Table 1, the times each figure is
//! drawn at, and Table 1's published values (Liu & Chang 2010, section 4).
//!
//! | name   | run          | writes (into `<out>/<name>/`)                                    |
//! |--------|--------------|------------------------------------------------------------------|
//! | fig2   | none (t = 0) | fig2.svg (both layouts), fig2.json (layout statistics)           |
//! | fig3   | sph-lattice  | fig3.json, fig3.svg, fig4.svg, error.svg, consistency.svg        |
//! | fig5   | sph-mesh     | fig5.json, fig5.svg, fig5-positions.svg, error.svg, consistency.svg |
//! | fig6   | fpm-lattice  | fig6.json, fig6.svg, fig6-positions.svg, error.svg, consistency.svg |
//! | fig7   | fpm-mesh     | fig7.json, fig7.svg, fig7-positions.svg, error.svg, consistency.svg |
//! | fig8   | fpm-mesh     | fig8.svg (positions and velocity vectors at 15 s), fig8.json     |
//! | table1 | fpm-lattice, fpm-mesh | table1.json, table1.md (+ the runs' JSON unless `all` wrote them) |
//! | all    | all four     | every directory above, and `index.html` beside them              |

use crate::run::CaseSpec;
use sph_core::scene::Layout;
use sph_core::{RunConfig, Scheme};
use std::path::{Path, PathBuf};

/// Figure times of the paper's Fig. 3 (s).
pub const FIG3_TIMES: [f64; 7] = [0.01, 0.1, 1.0, 10.0, 10.5, 11.0, 11.5];
/// Fig. 4 snapshot times (s).
pub const FIG4_TIMES: [f64; 3] = [1.0, 10.0, 11.5];
/// Fig. 5, 6 and 7 times (s).
pub const FIG6_TIMES: [f64; 3] = [0.01, 0.1, 1.0];
/// Fig. 8 snapshot time (s).
pub const FIG8_TIME: f64 = 15.0;

/// The paper's Table 1, regular rows: (t, vmax in m/s, error %).
pub const TABLE1_REGULAR: [(f64, f64, f64); 3] = [
    (10.0, 2.501360e-5, 0.0544),
    (20.0, 2.501400e-5, 0.0560),
    (30.0, 2.501320e-5, 0.0528),
];
/// The paper's Table 1, irregular rows.
pub const TABLE1_IRREGULAR: [(f64, f64, f64); 3] = [
    (10.0, 2.515600e-5, 0.6240),
    (20.0, 2.520722e-5, 0.8289),
    (30.0, 2.515600e-5, 0.6240),
];

/// A reproduction's name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Which {
    Fig2,
    Fig3,
    Fig5,
    Fig6,
    Fig7,
    Fig8,
    Table1,
    All,
}

/// The four runs behind the figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Run {
    SphLattice,
    SphMesh,
    FpmLattice,
    FpmMesh,
}

impl Run {
    pub const ALL: [Run; 4] = [Run::SphLattice, Run::SphMesh, Run::FpmLattice, Run::FpmMesh];

    pub fn name(self) -> &'static str {
        match self {
            Run::SphLattice => "sph-lattice",
            Run::SphMesh => "sph-mesh",
            Run::FpmLattice => "fpm-lattice",
            Run::FpmMesh => "fpm-mesh",
        }
    }

    /// The paper's setup for this run (mesh seed 0).
    pub fn config(self) -> RunConfig {
        let (scheme, layout) = match self {
            Run::SphLattice => (Scheme::Sph, Layout::Lattice),
            Run::SphMesh => (Scheme::Sph, Layout::mesh(0)),
            Run::FpmLattice => (Scheme::Fpm, Layout::Lattice),
            Run::FpmMesh => (Scheme::Fpm, Layout::mesh(0)),
        };
        RunConfig {
            scheme,
            layout,
            ..RunConfig::default()
        }
    }

    /// What to run and record: the times of every figure this run serves.
    pub fn spec(self, config: RunConfig, t_end: f64) -> CaseSpec {
        let mut spec = CaseSpec::new(self.name(), config, t_end);
        // Sample every 0.1 s, or at the end of a shorter run.
        spec.sample_interval = spec.sample_interval.min(t_end);
        let (profiles, snapshots): (&[f64], Vec<f64>) = match self {
            Run::SphLattice => (&FIG3_TIMES, FIG4_TIMES.to_vec()),
            Run::SphMesh => (&FIG6_TIMES, vec![0.1, 1.0, 10.0]),
            Run::FpmLattice => (&FIG6_TIMES, FIG4_TIMES.to_vec()),
            Run::FpmMesh => (&FIG6_TIMES, vec![1.0, FIG8_TIME.min(t_end), 30.0]),
        };
        spec.profile_times = profiles.to_vec();
        spec.snapshot_times = snapshots;
        spec
    }
}

/// A reproduction by the name a study file gives it (fig3, fig5, fig6, fig7), with its run.
pub fn reproduction(name: &str) -> Option<(Which, Run)> {
    Some(match name {
        "fig3" => (Which::Fig3, Run::SphLattice),
        "fig5" => (Which::Fig5, Run::SphMesh),
        "fig6" => (Which::Fig6, Run::FpmLattice),
        "fig7" => (Which::Fig7, Run::FpmMesh),
        _ => return None,
    })
}

/// The case a study starts from, by reproduction name: fig3 (SPH, lattice), fig5 (SPH, mesh),
/// fig6 (FPM, lattice) or fig7 (FPM, mesh).
pub fn base_config(name: &str) -> Option<RunConfig> {
    let run = match name {
        "fig3" => Run::SphLattice,
        "fig5" => Run::SphMesh,
        "fig6" => Run::FpmLattice,
        "fig7" => Run::FpmMesh,
        _ => return None,
    };
    Some(run.config())
}

impl Which {
    pub fn name(self) -> &'static str {
        match self {
            Which::Fig2 => "fig2",
            Which::Fig3 => "fig3",
            Which::Fig5 => "fig5",
            Which::Fig6 => "fig6",
            Which::Fig7 => "fig7",
            Which::Fig8 => "fig8",
            Which::Table1 => "table1",
            Which::All => "all",
        }
    }

    /// The runs this reproduction needs.
    pub fn runs(self) -> &'static [Run] {
        match self {
            Which::Fig2 => &[],
            Which::Fig3 => &[Run::SphLattice],
            Which::Fig5 => &[Run::SphMesh],
            Which::Fig6 => &[Run::FpmLattice],
            Which::Fig7 | Which::Fig8 => &[Run::FpmMesh],
            Which::Table1 => &[Run::FpmLattice, Run::FpmMesh],
            Which::All => &Run::ALL,
        }
    }

    /// The configurations the reproduction starts from: its runs', and Fig. 2's layouts.
    pub fn base_configs(self) -> Vec<RunConfig> {
        let mut v: Vec<RunConfig> = self.runs().iter().map(|r| r.config()).collect();
        if matches!(self, Which::Fig2 | Which::All) {
            v.extend([Run::SphLattice.config(), Run::SphMesh.config()]);
        }
        v
    }

    /// Where it writes under an output root: `<root>/<name>`, or the root itself for `all`.
    pub fn out_dir(self, root: &Path) -> PathBuf {
        match self {
            Which::All => root.to_path_buf(),
            w => root.join(w.name()),
        }
    }

    /// Default end time (s).
    pub fn default_t_end(self) -> f64 {
        30.0
    }
}
