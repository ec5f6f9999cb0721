//! The records of Fig. 2 and Fig. 8 computed: the initial layouts built again (they take no
//! time step) and a run's snapshot nearest 15 s with its largest velocities (Liu & Chang 2010,
//! Sec. 4, Fig. 2 and 8).

use crate::records::{Fig2, Fig2Layout, Fig8, Provenance, RunReport, SCHEMA_VERSION};
use crate::setup::paper::FIG8_TIME;
use sph_core::diagnostics::snapshot;
use sph_core::scene::{fluid_layout, layout_stats};
use sph_core::{RunConfig, System};

/// Fig. 8's "orderly velocity vectors parallel to the walls", as a number: the snapshot's
/// largest |v_y| at most this fraction of its largest |v_x|. The paper states none; 5 % is an
/// angle of about 3 degrees at the fastest particle.
pub const PARALLEL_VY_OVER_VX: f64 = 0.05;

/// The layouts of `configs` and their statistics, with each one's particles (wall rows
/// included, as `System::new` places them) for the figure.
pub fn fig2_layouts(configs: &[RunConfig]) -> anyhow::Result<Fig2> {
    let mut layouts = Vec::new();
    for c in configs {
        let sys = System::new(*c)?;
        let sites = fluid_layout(&c.scene, c.layout, c.h())?;
        layouts.push(Fig2Layout {
            config: *c,
            stats: layout_stats(&c.scene, c.layout, &sites),
            snapshot: snapshot(&sys),
        });
    }
    Ok(Fig2 {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        layouts,
    })
}

/// Fig. 8's record from the run `r` with its snapshots: the one nearest [`FIG8_TIME`], its
/// largest |v_x| and |v_y|.
pub fn fig8_of(r: &RunReport) -> Fig8 {
    let snap = r
        .snapshots
        .iter()
        .min_by(|a, b| (a.t - FIG8_TIME).abs().total_cmp(&(b.t - FIG8_TIME).abs()))
        .cloned();
    let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Fig8 {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        run: r.name.clone(),
        config: r.case.config,
        snapshot_t: snap.as_ref().map(|s| s.t),
        vx_max: snap.as_ref().map(|s| largest(&s.vx)),
        vy_max: snap.as_ref().map(|s| largest(&s.vy)),
        snapshot: snap,
    }
}

/// Whether Fig. 8's vectors are parallel to the walls by [`PARALLEL_VY_OVER_VX`]; `None` without
/// a snapshot.
pub fn parallel(f: &Fig8) -> Option<bool> {
    match (f.vx_max, f.vy_max) {
        (Some(vx), Some(vy)) => Some(vy <= PARALLEL_VY_OVER_VX * vx),
        _ => None,
    }
}
