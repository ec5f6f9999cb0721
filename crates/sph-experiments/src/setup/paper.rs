//! The paper's runs and the registry of its reproductions: the four cases behind every figure
//! and Table 1, the times each figure is drawn at, Table 1's published values (Liu & Chang
//! 2010, section 4), and [`REPRODUCTIONS`], one entry per figure or table naming its runs, its
//! record, its folder and what the paper shows. `sphx reproduce`, `sphx render`, the index, a
//! study file's `reproduction` and the tests iterate it; `output::reproduce` draws an entry by
//! its [`Kind`].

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

/// A reproduction's name (`fig3`: in a study file, on the command line and in `study.json`).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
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
    /// The figure that shows this run's profiles (Fig. 3, 5, 6 or 7): where its record is.
    pub fn figure(self) -> &'static Reproduction {
        REPRODUCTIONS
            .iter()
            .find(|e| e.kind == Kind::Profiles(self))
            .expect("every run has its figure in REPRODUCTIONS")
    }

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

impl Which {
    pub fn name(self) -> &'static str {
        self.entry().map_or("all", |e| e.name)
    }

    /// Its entry in [`REPRODUCTIONS`]; `None` for `all`, which is every entry.
    pub fn entry(self) -> Option<&'static Reproduction> {
        REPRODUCTIONS.iter().find(|e| e.which == self)
    }

    /// The entries this reproduction writes: its own, or every one for `all`.
    pub fn entries(self) -> Vec<&'static Reproduction> {
        REPRODUCTIONS
            .iter()
            .filter(|e| self == Which::All || e.which == self)
            .collect()
    }

    /// The runs this reproduction needs, each once, in the order of [`Run::ALL`].
    pub fn runs(self) -> Vec<Run> {
        let entries = self.entries();
        Run::ALL
            .into_iter()
            .filter(|r| entries.iter().any(|e| e.runs.contains(r)))
            .collect()
    }

    /// The run a study that names this reproduction starts from: a run's figure's, and
    /// Fig. 3's (the paper's finding) for any other.
    pub fn starting_run(self) -> Run {
        self.entry()
            .and_then(Reproduction::starting_run)
            .unwrap_or(Run::SphLattice)
    }

    /// What the reproduction asks, as its page's finding asks it.
    pub fn asks(self) -> &'static str {
        self.entry().map_or(ALL_ASKS, |e| e.asks)
    }

    /// The configurations the reproduction starts from: its runs', and Fig. 2's layouts.
    pub fn base_configs(self) -> Vec<RunConfig> {
        let mut v: Vec<RunConfig> = self.runs().iter().map(|r| r.config()).collect();
        if self.entries().iter().any(|e| e.kind == Kind::Layouts) {
            v.extend(FIG2_LAYOUTS.map(Run::config));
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

/// What a reproduction's record is, and so how it is computed and drawn (`output::reproduce`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The initial layouts of [`FIG2_LAYOUTS`], built again without a time step (`Fig2`).
    Layouts,
    /// One run's velocity profiles at the figure's times, its errors against time and its
    /// particles (`RunReport`, written as `<name>.json`; variants in `<name>-<options>/`).
    Profiles(Run),
    /// A run's particles and velocity vectors at its snapshot nearest [`FIG8_TIME`] (`Fig8`),
    /// beside that run's own record in its figure's folder.
    Vectors(Run),
    /// v_max at 10, 20 and 30 s of its runs against the paper's Table 1 (`Table1`), from the
    /// runs' own records (`table1-<run>.json`) or, written with `all`, from their figures'.
    Table,
}

/// One of the paper's figures or tables, as the harness reproduces it.
#[derive(Debug)]
pub struct Reproduction {
    pub which: Which,
    /// Its name, and its folder under an output root.
    pub name: &'static str,
    pub kind: Kind,
    /// The runs it needs.
    pub runs: &'static [Run],
    /// Its record in its folder.
    pub record: &'static str,
    /// Its heading on the index.
    pub title: &'static str,
    /// The paper's label ("Fig. 3").
    pub label: &'static str,
    /// What it shows, in a phrase ("conventional SPH from the lattice").
    pub about: &'static str,
    /// The figures of its folder that the index shows, in order.
    pub figures: &'static [&'static str],
    /// What the paper's figure shows (Liu & Chang 2010, Sec. 4).
    pub paper_says: &'static str,
    /// The question it answers, as its page's finding asks it.
    pub asks: &'static str,
}

impl Reproduction {
    /// The entry whose results a folder holds, by the folder's name: its own (`fig3`), or for a
    /// run's figure a variant's (`fig3-morris-offset-summation`).
    pub fn of_folder(name: &str) -> Option<&'static Reproduction> {
        REPRODUCTIONS.iter().find(|e| {
            e.name == name
                || (matches!(e.kind, Kind::Profiles(_))
                    && name
                        .strip_prefix(e.name)
                        .is_some_and(|r| r.starts_with('-')))
        })
    }

    /// The entry a study's members start from, by the name its file gives (a run's figure),
    /// with its run.
    pub fn starting(name: &str) -> Option<(&'static Reproduction, Run)> {
        REPRODUCTIONS
            .iter()
            .filter(|e| e.name == name)
            .find_map(|e| e.starting_run().map(|r| (e, r)))
    }

    /// The run a study can start from: that of a run's figure.
    pub fn starting_run(&self) -> Option<Run> {
        match self.kind {
            Kind::Profiles(run) => Some(run),
            Kind::Layouts | Kind::Vectors(_) | Kind::Table => None,
        }
    }

    /// The positions figure's file name in a run's folder (Fig. 3's is the paper's Fig. 4).
    pub fn positions_file(&self) -> String {
        if self.which == Which::Fig3 {
            "fig4.svg".to_string()
        } else {
            format!("{}-positions.svg", self.name)
        }
    }
}

/// The names a study file's `reproduction` may give: [`Reproduction::starting`]'s (a test holds
/// the two together).
pub const STARTING_NAMES: &str = "fig3, fig5, fig6 or fig7";

/// Fig. 2's two layouts: the runs whose initial distributions it draws (lattice, then mesh).
pub const FIG2_LAYOUTS: [Run; 2] = [Run::SphLattice, Run::SphMesh];

/// What `all` asks: the paper's finding as a whole.
const ALL_ASKS: &str = "Does conventional SPH on periodic Poiseuille flow drift away from the steady solution once its particles disorder, and start wrong from an irregular distribution, while FPM stays within 1 % to 30 s, as Liu & Chang (2010) found?";

/// The registry: every figure and table of the paper the harness reproduces, in the order the
/// index shows them.
pub static REPRODUCTIONS: [Reproduction; 7] = [
    Reproduction {
        which: Which::Fig2,
        name: "fig2",
        title: "Fig. 2: initial layouts",
        kind: Kind::Layouts,
        runs: &[],
        record: "fig2.json",
        label: "Fig. 2",
        about: "initial layouts",
        figures: &["fig2.svg"],
        paper_says: "Fig. 2: (a) the regular 20 x 40 lattice; (b) 1040 particles at the centroids of a triangle mesh of the channel, the irregular distribution.",
        asks: "What do the paper's two initial distributions look like, and how irregular is the mesh-centroid one?",
    },
    Reproduction {
        which: Which::Fig3,
        name: "fig3",
        title: "Fig. 3 and 4: SPH from the lattice",
        kind: Kind::Profiles(Run::SphLattice),
        runs: &[Run::SphLattice],
        record: "fig3.json",
        label: "Fig. 3",
        about: "conventional SPH from the lattice",
        figures: &["fig3.svg", "fig4.svg", "error.svg", "consistency.svg"],
        paper_says: "Fig. 3: conventional SPH from the regular lattice follows the analytic profile at 0.01, 0.1 and 1 s, and has clearly left it at 10, 10.5, 11 and 11.5 s.",
        asks: "Does conventional SPH from the regular lattice follow the analytic Poiseuille profile at about 1 s and then drift away from it by 10 s, as in the paper's Fig. 3?",
    },
    Reproduction {
        which: Which::Fig5,
        name: "fig5",
        title: "Fig. 5: SPH from the mesh-centroid layout",
        kind: Kind::Profiles(Run::SphMesh),
        runs: &[Run::SphMesh],
        record: "fig5.json",
        label: "Fig. 5",
        about: "conventional SPH from the mesh",
        figures: &["fig5.svg", "fig5-positions.svg", "error.svg", "consistency.svg"],
        paper_says: "Fig. 5: conventional SPH from the irregular distribution is wrong from the start (0.01, 0.1 and 1 s).",
        asks: "Is conventional SPH from the irregular distribution wrong from the start, as in the paper's Fig. 5?",
    },
    Reproduction {
        which: Which::Fig6,
        name: "fig6",
        title: "Fig. 6: FPM from the lattice",
        kind: Kind::Profiles(Run::FpmLattice),
        runs: &[Run::FpmLattice],
        record: "fig6.json",
        label: "Fig. 6",
        about: "FPM from the lattice",
        figures: &["fig6.svg", "fig6-positions.svg", "error.svg", "consistency.svg"],
        paper_says: "Fig. 6: FPM from the regular lattice agrees with the analytic profile at 0.01, 0.1 and 1 s; Table 1 has its v_max within 0.06 % of v0 to 30 s.",
        asks: "Does FPM from the regular lattice stay on the analytic profile to 30 s (the paper: v_max within 0.06 % of v0)?",
    },
    Reproduction {
        which: Which::Fig7,
        name: "fig7",
        title: "Fig. 7: FPM from the mesh-centroid layout",
        kind: Kind::Profiles(Run::FpmMesh),
        runs: &[Run::FpmMesh],
        record: "fig7.json",
        label: "Fig. 7",
        about: "FPM from the mesh",
        figures: &["fig7.svg", "fig7-positions.svg", "error.svg", "consistency.svg"],
        paper_says: "Fig. 7: FPM from the irregular distribution agrees with the analytic profile at 0.01, 0.1 and 1 s; Table 1 has its v_max within 1 % of v0 to 30 s.",
        asks: "Does FPM from the irregular distribution stay on the analytic profile to 30 s (the paper: v_max within 1 % of v0)?",
    },
    Reproduction {
        which: Which::Fig8,
        name: "fig8",
        title: "Fig. 8: FPM from the mesh-centroid layout, velocity vectors at 15 s (or the run's last snapshot before)",
        kind: Kind::Vectors(Run::FpmMesh),
        runs: &[Run::FpmMesh],
        record: "fig8.json",
        label: "Fig. 8",
        about: "FPM's velocity vectors from the mesh at 15 s",
        figures: &["fig8.svg"],
        paper_says: "Fig. 8: FPM from the irregular distribution at 15 s: orderly velocity vectors parallel to the walls.",
        asks: "Are FPM's velocity vectors from the irregular distribution orderly and parallel to the walls at 15 s, as in the paper's Fig. 8?",
    },
    Reproduction {
        which: Which::Table1,
        name: "table1",
        title: "Table 1: FPM maximum velocity",
        kind: Kind::Table,
        runs: &[Run::FpmLattice, Run::FpmMesh],
        record: "table1.json",
        label: "Table 1",
        about: "FPM maximum velocity",
        figures: &[],
        paper_says: "Table 1: FPM's maximum velocity at 10, 20 and 30 s on both distributions, within 0.06 % (regular) and 1 % (irregular) of v0.",
        asks: "Is FPM's maximum velocity within 0.06 % (regular lattice) and 1 % (irregular distribution) of v0 at 10, 20 and 30 s, as the paper's Table 1 has it?",
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn every_name_but_all_has_one_entry_and_every_run_one_figure() {
        for w in Which::value_variants() {
            let n = REPRODUCTIONS.iter().filter(|e| e.which == *w).count();
            assert_eq!(n, usize::from(*w != Which::All), "{w:?}");
        }
        for run in Run::ALL {
            let figures: Vec<_> = REPRODUCTIONS
                .iter()
                .filter(|e| e.kind == Kind::Profiles(run))
                .collect();
            assert_eq!(figures.len(), 1, "{run:?}");
            assert_eq!(figures[0].runs, &[run]);
        }
        let mut names: Vec<_> = REPRODUCTIONS.iter().map(|e| e.name).collect();
        names.dedup();
        assert_eq!(names.len(), REPRODUCTIONS.len());
    }

    #[test]
    fn a_study_starts_from_a_runs_figure_as_its_refusal_lists_them() {
        let starting: Vec<&str> = REPRODUCTIONS
            .iter()
            .filter(|e| Reproduction::starting(e.name).is_some())
            .map(|e| e.name)
            .collect();
        assert_eq!(starting, ["fig3", "fig5", "fig6", "fig7"]);
        let (last, rest) = starting.split_last().unwrap();
        assert_eq!(STARTING_NAMES, format!("{} or {last}", rest.join(", ")));
        assert!(Reproduction::starting("fig8").is_none());
        assert_eq!(Which::Table1.starting_run(), Run::SphLattice);
        assert_eq!(Which::Fig7.starting_run(), Run::FpmMesh);
    }

    #[test]
    fn a_folder_is_its_entrys_or_a_variant_of_a_runs_figure() {
        let of = |n: &str| Reproduction::of_folder(n).map(|e| e.name);
        assert_eq!(of("fig3"), Some("fig3"));
        assert_eq!(of("fig3-morris-offset-summation"), Some("fig3"));
        assert_eq!(of("fig6-kernel-wendland-c2"), Some("fig6"));
        assert_eq!(of("table1"), Some("table1"));
        assert_eq!(of("fig8-t-end-3"), None);
        assert_eq!(of("fig30"), None);
        assert_eq!(of("studies"), None);
    }

    #[test]
    fn all_runs_each_run_once_and_draws_fig2_from_the_two_layouts() {
        assert_eq!(Which::All.runs(), Run::ALL);
        assert_eq!(Which::Table1.runs(), [Run::FpmLattice, Run::FpmMesh]);
        assert_eq!(Which::Fig8.runs(), [Run::FpmMesh]);
        assert!(Which::Fig2.runs().is_empty());
        assert_eq!(Which::Fig2.base_configs().len(), 2);
        assert_eq!(Which::All.base_configs().len(), 6);
    }
}
