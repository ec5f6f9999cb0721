//! Studies: a TOML file names a base setup, axes combined as a product (with exclusions), seeds
//! per cell, the horizon, the sample interval and the drift criterion. Every member gets a
//! stable id from its resolved case; members run in parallel, one per thread, and each
//! finished member's record is written atomically into `DIR/members/<id>.json`, so a killed
//! study loses only the members in flight and `--resume` completes it. `sphx pack DIR` keeps
//! the records in compact form, one line each, in `DIR/members.jsonl` ([`pack`]), which can be
//! committed: a study run over several sessions keeps its finished members there.
//!
//! A study file:
//!
//! ```toml
//! [study]
//! name = "quick"
//! description = "what the study asks"
//! reproduction = "fig3"      # the case it starts from: fig3, fig5, fig6 or fig7
//! horizon_s = 3.0
//! sample_interval_s = 0.1
//! record_interval_s = 1.0    # samples kept in each member's record (default: about 1 s)
//! seeds = 2                  # per cell: the mesh's or the jitter's seed 0, 1, ...
//! stage = "screen"           # free text, shown on the page
//!
//! [base]                     # applied to the reproduction's case, the same keys as [axes]
//! layout = "jittered"
//! jitter = 0.01
//!
//! [axes]                     # each a list; the members are their product
//! scheme = ["sph", "fpm"]
//! dt_factor = [0.5, 0.9]
//!
//! [one_at_a_time]            # each value alone from the base, in product with [axes]
//! kernel = ["wendland-c2"]
//! h_ratio = [1.3, 1.5]
//!
//! [[exclude]]                # combinations left out
//! scheme = "fpm"
//! dt_factor = 0.9
//!
//! [drift]                    # DriftCriterion fields; the others keep their defaults
//! departure_tol = 0.01
//!
//! [[compare]]                # a log-rank test of the onset between two selections
//! name = "SPH against FPM"
//! a = { scheme = "sph" }
//! b = { scheme = "fpm" }
//!
//! [plots]                    # survival curves per value of one axis; a heat map over two
//! survival_by = "scheme"
//! heatmap = ["scheme", "dt_factor"]
//! heatmap_value = "stable_fraction"   # or "median_onset"
//! ```
//!
//! Keys of `[base]`, `[axes]` and `[[exclude]]`: any field of the run configuration by its
//! dotted path in the JSON reports (`scheme`, `kernel`, `h_ratio`, `eos`, `density`,
//! `viscosity`, `density_diffusion`, `shifting`, `dt`, `scene.body_force`, `wall.x_offset`,
//! ...), and these shorthands: `wall` (a treatment by name, with its default parameters),
//! `wall_d` (D of the repulsive walls), `layout` (`lattice`, `mesh`, `jittered`), `jitter`
//! (amplitude in dx), `sound_speed_factor` (times Morris's estimate, paper eq. 17) and
//! `dt_factor` (times the smallest of the step limits). What a study does not name keeps the
//! reproduction's value.

pub mod dir;
pub mod file;
pub mod id;
pub mod lock;
pub mod pack;
pub mod record;
pub mod rejudge;
pub mod run;
pub mod verify;

pub use dir::{
    has_records, member_files, merge, read_records, restyle, sessions, thin, Found, MemberRecord,
    Merged, Session, SessionsFile, Source, StudyHeader, MEMBER_SCHEMA,
};
pub use file::{Compare, Member, MemberEntry, Plots, Study, StudyError, MAX_MEMBERS};
pub use lock::{acquire, DirLock, Holder, InUse, LOCK_FILE};
pub use pack::{
    packed_path, read_packed, write_packed, write_packed_as, PackedRecord, PackedReport,
    PACKED_FILE, PACKED_GZ_FILE,
};
pub use run::{estimate, run, verify, verify_record, RunOpts};
