//! The physics paths of a configuration: the code a run of it goes through, written as
//! requirements that the golden states (`tests/golden/`), whose hashes make the physics
//! fingerprint, must meet for the fingerprint to speak for a record of it.
//!
//! A configuration requires:
//! - each of its choices (`scheme=fpm`, `wall=morris`, `shifting=on`, ...) and the facts of the
//!   code that `System::new` chooses from them: whether the smoothing length is uniform or
//!   varies (`h`), and whether the kernel's value W is computed at all (`kernel-values`);
//! - each pair of choices where the code branches on both ([`INTERACTIONS`]: the correction is
//!   monomorphised per wall model, density summation goes through the scheme's value
//!   operator, each optional term reads the walls through the wall model, ...);
//! - each field it sets away from its scene's default (`set h_ratio`, `set
//!   wall.treatment.beta_max (morris)`), since a value can select code too (a smoothing length
//!   that changes the rows' lengths, a cap that is or is not reached).

use serde_json::Value;
use sph_core::scene::{Layout, LayoutKind};
use sph_core::terms::Optional;
use sph_core::{ConfigError, RunConfig, System};
use std::collections::BTreeSet;

/// The optional terms by field, in [`RunConfig::optional`]'s order, and the wall-aware form
/// of the shift.
const TERMS: [&str; 7] = [
    "viscosity",
    "pressure_gradient",
    "density_diffusion",
    "shifting",
    "shifting.wall_band",
    "xsph",
    "transport_velocity",
];

/// Pairs of axes where the code branches on both.
pub const INTERACTIONS: [(&str, &str); 12] = [
    ("scheme", "wall"),
    ("scheme", "h"),
    ("wall", "h"),
    ("scheme", "density"),
    ("wall", "density"),
    ("scheme", "scene"),
    ("scene", "wall"),
    ("kernel", "kernel-values"),
    ("kernel", "h"),
    ("scheme", "eos"),
    ("wall", "eos"),
    ("wall", "kernel-values"),
];

/// Fields that are axes of their own, or that vary between members without selecting code
/// (the layout's seed and amplitude), left out of the `set` requirements.
const NOT_SET: [&str; 13] = [
    "scheme",
    "kernel",
    "eos",
    "density",
    "layout",
    "viscosity",
    "pressure_gradient",
    "density_diffusion",
    "shifting",
    "xsph",
    "transport_velocity",
    "scene.kind",
    "wall.treatment.kind",
];

/// The axes of `cfg` and their values, the code's facts read from the system it builds.
pub fn axes(cfg: &RunConfig) -> Result<Vec<(&'static str, String)>, ConfigError> {
    let sys = System::new(*cfg)?;
    let doc = serde_json::to_value(cfg).expect("a configuration serializes");
    let mut out = vec![
        ("scene", cfg.scene.kind.name().to_string()),
        ("layout", cfg.layout.kind().name().to_string()),
        (
            "h",
            if sys.p.uniform_inv_h().is_some() {
                "uniform"
            } else {
                "variable"
            }
            .to_string(),
        ),
        ("scheme", cfg.scheme.name().to_string()),
        (
            "wall",
            if cfg.scene.has_walls() {
                cfg.wall.treatment.kind().name().to_string()
            } else {
                "none".to_string()
            },
        ),
        ("kernel", cfg.kernel.name().to_string()),
        (
            "kernel-values",
            if sys.pairs.has_values() {
                "computed"
            } else {
                "skipped"
            }
            .to_string(),
        ),
        ("eos", cfg.eos.name().to_string()),
        ("density", cfg.density.name().to_string()),
    ];
    for t in cfg.optional() {
        let field = t.field();
        let value = if t.choices().is_empty() {
            if t.describe().is_some() { "on" } else { "off" }.to_string()
        } else {
            match doc.get(field) {
                Some(Value::String(s)) => s.clone(),
                _ => t.choices().first().map_or("", |c| *c).to_string(),
            }
        };
        out.push((field, value));
    }
    let band = cfg.shifting.describe().is_some() && cfg.shifting.wall_band > 0.0;
    out.push((TERMS[4], if band { "on" } else { "off" }.to_string()));
    Ok(out)
}

/// The defaults of `cfg`'s scene and wall treatment (the paper's lattice layout): what a
/// field is set away from, here and in a study member's canonical id.
pub fn scene_and_wall_defaults(cfg: &RunConfig) -> RunConfig {
    let mut r = RunConfig::default().with_scene(cfg.scene.kind);
    r.wall = r.wall.with_kind(cfg.wall.treatment.kind());
    r
}

/// The default of `cfg`'s scene and wall treatment, with `cfg`'s own seeded layout: what a
/// field is set away from.
fn reference(cfg: &RunConfig) -> RunConfig {
    let mut r = scene_and_wall_defaults(cfg);
    r.layout = match cfg.layout.kind() {
        LayoutKind::Lattice => Layout::Lattice,
        _ => cfg.layout,
    };
    r
}

/// The leaves of `a` that differ from `b`'s, by dotted path (an array is one leaf).
fn differing(a: &Value, b: Option<&Value>, at: &str, out: &mut Vec<String>) {
    match a {
        Value::Object(m) => {
            for (k, v) in m {
                let path = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                differing(v, b.and_then(|b| b.get(k)), &path, out);
            }
        }
        _ if b != Some(a) => out.push(at.to_string()),
        _ => {}
    }
}

/// Every requirement of `cfg` (see the module's documentation).
pub fn requirements(cfg: &RunConfig) -> Result<BTreeSet<String>, ConfigError> {
    let axes = axes(cfg)?;
    let mut out: BTreeSet<String> = axes.iter().map(|(a, v)| format!("{a}={v}")).collect();
    let value = |name: &str| axes.iter().find(|(a, _)| *a == name).map(|(_, v)| v);
    let pairs = INTERACTIONS.iter().copied().chain(
        TERMS
            .iter()
            .flat_map(|&t| [("scheme", t), ("wall", t), ("scene", t)]),
    );
    for (a, b) in pairs {
        if let (Some(x), Some(y)) = (value(a), value(b)) {
            out.insert(format!("{a}={x} & {b}={y}"));
        }
    }
    let doc = serde_json::to_value(cfg).expect("a configuration serializes");
    let base = serde_json::to_value(reference(cfg)).expect("a configuration serializes");
    let mut set = Vec::new();
    differing(&doc, Some(&base), "", &mut set);
    let wall = cfg.wall.treatment.kind().name();
    for path in set {
        if NOT_SET
            .iter()
            .any(|n| path == *n || path.starts_with(&format!("{n}.")))
        {
            continue;
        }
        out.insert(if path.starts_with("wall.treatment.") {
            format!("set {path} ({wall})")
        } else {
            format!("set {path}")
        });
    }
    Ok(out)
}
