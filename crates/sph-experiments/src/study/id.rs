//! What a member's id is the hash of: a canonical form of what it runs (its configuration,
//! horizon, sampling and drift criterion), so that adding a field with its default to the
//! configuration or the criterion changes no study's ids.
//!
//! The form is the JSON of the four, with every leaf on one of [`ID_PATHS`] kept as written and
//! every other leaf (a field added since those paths were listed) left out while it equals its
//! value in the default setup of the same scene, wall treatment and layout. The listed paths
//! are every leaf the configuration and the criterion could be written with when ids were first
//! given (all scenes, wall treatments, layouts and optional terms), so every id given then is
//! the hash of the same text now.

use serde_json::{json, Map, Value};
use sph_core::diagnostics::DriftCriterion;
use sph_core::scene::Layout;
use sph_core::RunConfig;

/// The leaves a member's id always covers (dotted paths into the canonical form).
pub const ID_PATHS: &[&str] = &[
    "config.cond_limit",
    "config.delta",
    "config.density",
    "config.density_diffusion",
    "config.dt",
    "config.eos",
    "config.h_ratio",
    "config.kernel",
    "config.layout.amplitude",
    "config.layout.h_factor",
    "config.layout.kind",
    "config.layout.max_area",
    "config.layout.min_angle_deg",
    "config.layout.seed",
    "config.layout.seed_points",
    "config.limits.density_band",
    "config.limits.max_fallback_fraction",
    "config.limits.step_floor",
    "config.pressure_gradient",
    "config.scene.body_force",
    "config.scene.gap",
    "config.scene.kind",
    "config.scene.nu",
    "config.scene.nx",
    "config.scene.ny",
    "config.scene.rho0",
    "config.scene.u0",
    "config.scene.width",
    "config.scheme",
    "config.shifting",
    "config.shifting.c",
    "config.shifting.wall_band",
    "config.skin_ratio",
    "config.sound_speed",
    "config.transport_velocity",
    "config.viscosity",
    "config.wall.spacing",
    "config.wall.treatment.beta_max",
    "config.wall.treatment.kind",
    "config.wall.treatment.repulsion.d",
    "config.wall.treatment.repulsion.n1",
    "config.wall.treatment.repulsion.n2",
    "config.wall.treatment.repulsion.r0",
    "config.wall.treatment.rows",
    "config.wall.treatment.stress",
    "config.wall.x_offset",
    "config.xsph",
    "drift.accuracy_tol",
    "drift.decaying",
    "drift.departure_tol",
    "drift.developed_s",
    "drift.frozen_below",
    "drift.noise_z",
    "drift.persist_s",
    "drift.reference_from_s",
    "drift.reference_to_s",
    "drift.return_fraction",
    "drift.trend_confidence",
    "horizon_s",
    "sample_interval_s",
];

/// The default setup of `cfg`'s scene, wall treatment and layout kind: what a field added
/// since [`ID_PATHS`] is compared with.
fn reference(cfg: &RunConfig) -> RunConfig {
    let mut r = crate::setup::paths::scene_and_wall_defaults(cfg);
    r.layout = match cfg.layout {
        Layout::Lattice => Layout::Lattice,
        Layout::Jittered { .. } => Layout::Jittered {
            amplitude: 0.1,
            seed: 0,
        },
        Layout::Mesh(_) => Layout::mesh(0),
    };
    r
}

/// The canonical form of a member's run, the text its id hashes.
pub fn canonical(
    config: &RunConfig,
    horizon_s: f64,
    sample_interval_s: f64,
    drift: &DriftCriterion,
) -> Value {
    let of = |c: &RunConfig, d: &DriftCriterion| {
        json!({
            "config": c,
            "horizon_s": horizon_s,
            "sample_interval_s": sample_interval_s,
            "drift": d,
        })
    };
    let full = of(config, drift);
    let base = of(
        &reference(config),
        &DriftCriterion::for_scene(config.scene.kind),
    );
    prune(full, Some(&base), "").unwrap_or(Value::Object(Map::new()))
}

/// `v` without the leaves off [`ID_PATHS`] that equal `base`'s; an object left empty by that
/// goes too. `None`: nothing of `v` is kept.
pub fn prune(v: Value, base: Option<&Value>, at: &str) -> Option<Value> {
    match v {
        Value::Object(m) => {
            let mut kept = Map::new();
            for (k, x) in m {
                let path = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                if let Some(x) = prune(x, base.and_then(|b| b.get(&k)), &path) {
                    kept.insert(k, x);
                }
            }
            let listed = ID_PATHS
                .iter()
                .any(|p| *p == at || p.starts_with(&format!("{at}.")));
            (!kept.is_empty() || listed || at.is_empty()).then_some(Value::Object(kept))
        }
        leaf => {
            let listed = ID_PATHS.contains(&at);
            (listed || base != Some(&leaf)).then_some(leaf)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field added to the configuration after the paths were listed: left out of the id at
    /// its default, part of it otherwise; a listed leaf is kept at its default.
    #[test]
    fn a_field_added_at_its_default_leaves_the_id_alone() {
        let base = json!({"config": {"scheme": "sph", "future": {"gain": 0.0}}});
        let at_default = json!({"config": {"scheme": "sph", "future": {"gain": 0.0}}});
        assert_eq!(
            prune(at_default, Some(&base), ""),
            Some(json!({"config": {"scheme": "sph"}}))
        );
        let set = json!({"config": {"scheme": "sph", "future": {"gain": 0.5}}});
        assert_eq!(prune(set.clone(), Some(&base), ""), Some(set));
    }

    /// The canonical form of today's default is its full JSON: nothing listed is left out.
    #[test]
    fn every_leaf_of_a_default_member_is_listed() {
        let cfg = RunConfig::default();
        let d = DriftCriterion::default();
        let full = json!({"config": cfg, "horizon_s": 30.0, "sample_interval_s": 0.1, "drift": d});
        assert_eq!(canonical(&cfg, 30.0, 0.1, &d), full);
    }
}
