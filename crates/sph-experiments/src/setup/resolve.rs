//! The one resolver: a configuration plus a list of `field.path = value` overrides becomes a
//! validated [`RunConfig`]. The command line's options and `--set`, a study's `[base]` and axes,
//! the search's grid and the Pareto study's cases all go through [`resolve`], so a field is
//! reached by the same path everywhere and refused with the same message.
//!
//! A key is either a field of the run configuration by its path in the JSON reports
//! (`scheme`, `kernel`, `h_ratio`, `eos`, `density`, `viscosity`, `density_diffusion`,
//! `shifting`, `xsph`, `dt`, `scene.body_force`, `wall.x_offset`, `limits.density_band`, ...)
//! or one of the [`SHORTHANDS`]:
//!
//! | key | meaning |
//! |---|---|
//! | `scene` | a scene by name (`poiseuille`, `kolmogorov`, `taylor-green`) with its default box, fluid and forcing (and its own time step and neighbour skin, where it has them); applied before every other key, so that `scene.*` paths, `dt` and `skin_ratio` refine it |
//! | `wall` | a wall treatment by name, with its default parameters (keeps the wall geometry); applied after `scene` and before the paths, so that `wall.treatment.*` paths refine it |
//! | `wall_d` | D of the repulsive walls (m^2/s^2, Monaghan 1994); repulsive walls only |
//! | `shifting_wall_band` | `shifting.wall_band`: within this many dx of a plate the shift moves a particle along the plate only (Lind et al. 2012, at a free surface); with shifting on, on a scene with walls |
//! | `layout` | `lattice`, `mesh` (seed 0) or `jittered` (0.1 dx, seed 0) |
//! | `jitter` | the jittered layout's amplitude (dx) |
//! | `seed` | the seed of the mesh or of the jitter; the lattice has none |
//! | `sound_speed_factor` | c as a multiple of Morris's estimate (paper eq. 17) |
//! | `dt_factor` | dt as a multiple of the smallest of the step limits (acoustic, viscous, force) |
//!
//! `scene` is applied first, then `wall`; then the paths (in order; a later value of a key wins), then the
//! other shorthands in the order of the table, so that `dt_factor` sees every other change.

use serde_json::Value;
use sph_core::scene::{Layout, LayoutKind, SceneKind};
use sph_core::wall::{WallKind, WallTreatment};
use sph_core::RunConfig;
use std::str::FromStr;

/// Keys that are not configuration paths, in the order they are applied.
pub const SHORTHANDS: [&str; 9] = [
    "scene",
    "layout",
    "jitter",
    "seed",
    "wall",
    "wall_d",
    "shifting_wall_band",
    "sound_speed_factor",
    "dt_factor",
];

/// Shorthands that apply to some setups only ([`Resolved::unused`]): the caller decides whether
/// one that did not apply is an error (a study's member) or not (a command-line option given
/// for a reproduction with several runs, taken by those it applies to).
pub const SETUP_DEPENDENT: [&str; 2] = ["seed", "wall_d"];

/// One override: a key (a configuration path or a shorthand) and its value.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    pub key: String,
    pub value: Value,
}

impl Override {
    pub fn new(key: impl Into<String>, value: impl Into<Value>) -> Self {
        Override {
            key: key.into(),
            value: value.into(),
        }
    }

    /// `FIELD=VALUE` as the command line's `--set` takes it. VALUE is read as a TOML value
    /// (`1.0`, `40`, `true`, `"text"`, `{ kind = "mesh", seed = 3 }`); a bare word that is no
    /// TOML value is a string (`kernel=wendland-c4`), and `none` or `null` is the empty value
    /// of an optional field (`sound_speed=none`: Morris's estimate).
    pub fn parse(s: &str) -> Result<Override, SetupError> {
        let (key, text) = s.split_once('=').ok_or_else(|| SetupError {
            field: "set".into(),
            value: s.to_string(),
            allowed: "FIELD=VALUE, e.g. kernel=wendland-c4 or wall.x_offset=0.5".into(),
        })?;
        let (key, text) = (key.trim(), text.trim());
        if key.is_empty() {
            return Err(SetupError {
                field: "set".into(),
                value: s.to_string(),
                allowed: "FIELD=VALUE with a field name before the =".into(),
            });
        }
        let value = match text {
            "none" | "null" => Value::Null,
            _ => match toml::from_str::<toml::Table>(&format!("v = {text}")) {
                Ok(t) => t.get("v").map_or(Value::Null, toml_to_json),
                Err(_) => Value::String(text.to_string()),
            },
        };
        Ok(Override::new(key, value))
    }
}

/// An override that cannot be used: the field (or shorthand), the value and what is allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("invalid {field} = {value}: allowed {allowed}")]
pub struct SetupError {
    pub field: String,
    pub value: String,
    pub allowed: String,
}

impl From<sph_core::ConfigError> for SetupError {
    fn from(e: sph_core::ConfigError) -> Self {
        SetupError {
            field: e.field.to_string(),
            value: e.value,
            allowed: e.allowed.to_string(),
        }
    }
}

/// A resolved configuration, and the setup-dependent shorthands that did not apply to it.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    pub config: RunConfig,
    /// Keys of [`SETUP_DEPENDENT`] given but without effect here (a seed on the lattice, D on
    /// walls that are not repulsive).
    pub unused: Vec<&'static str>,
}

/// A TOML value as JSON (strings, numbers, booleans, arrays, tables; a date as its text).
pub fn toml_to_json(v: &toml::Value) -> Value {
    match v {
        toml::Value::String(s) => Value::String(s.clone()),
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(f) => serde_json::Number::from_f64(*f)
            .map(Value::Number)
            .unwrap_or(Value::String(f.to_string())),
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Datetime(d) => Value::String(d.to_string()),
        toml::Value::Array(a) => Value::Array(a.iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => Value::Object(
            t.iter()
                .map(|(k, v)| (k.clone(), toml_to_json(v)))
                .collect::<serde_json::Map<_, _>>(),
        ),
    }
}

/// A value as shown in messages and cell names: strings bare, the rest as JSON.
pub fn label(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn err(field: &str, value: &Value, allowed: &str) -> SetupError {
    SetupError {
        field: field.to_string(),
        value: label(value),
        allowed: allowed.to_string(),
    }
}

/// The names of a choice, as a refusal lists them: "a, b or c".
fn names<'a>(all: impl Iterator<Item = &'a str>) -> String {
    let all: Vec<&str> = all.collect();
    match all.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => all.join(""),
    }
}

fn number(k: &str, v: &Value) -> Result<f64, SetupError> {
    v.as_f64().ok_or_else(|| err(k, v, "a number"))
}

const UNKNOWN: &str = "a field of the run configuration (its JSON path, e.g. scheme, h_ratio, \
     scene.body_force, wall.x_offset) or one of scene, layout, jitter, seed, wall, wall_d, \
     sound_speed_factor, dt_factor";

/// Set the configuration paths of `keys` in the JSON form `doc` of a configuration.
fn set_paths(doc: &mut Value, keys: &[&Override]) -> Result<(), SetupError> {
    // An optional piece at its default may be left out of the written form (so that the
    // configurations and ids written before it existed stay as they were); its field is still
    // a path.
    let optional = RunConfig::default().optional().map(|t| t.field());
    for o in keys {
        if optional.contains(&o.key.as_str()) {
            if let Some(m) = doc.as_object_mut() {
                m.entry(o.key.clone()).or_insert(Value::Null);
            }
        }
        let mut at = &mut *doc;
        for part in o.key.split('.') {
            at = at
                .as_object_mut()
                .and_then(|m| m.get_mut(part))
                .ok_or_else(|| err(&o.key, &o.value, UNKNOWN))?;
        }
        *at = o.value.clone();
    }
    Ok(())
}

/// Apply `overrides` to `base` and validate the result; see the module's table for the keys.
pub fn resolve(base: RunConfig, overrides: &[Override]) -> Result<Resolved, SetupError> {
    let mut base = base;
    if let Some(o) = overrides.iter().rev().find(|o| o.key == "scene") {
        let kind = o
            .value
            .as_str()
            .and_then(|s| SceneKind::from_str(s).ok())
            .ok_or_else(|| {
                err(
                    "scene",
                    &o.value,
                    &names(SceneKind::ALL.iter().map(|k| k.name())),
                )
            })?;
        base = base.with_scene(kind);
    }
    // The wall treatment by name comes before the paths too, so that a path into its
    // parameters (`wall.treatment.beta_max`) sets the treatment named.
    if let Some(o) = overrides.iter().rev().find(|o| o.key == "wall") {
        let v = &o.value;
        let kind = v
            .as_str()
            .and_then(|s| WallKind::from_str(s).ok())
            .ok_or_else(|| err("wall", v, &names(WallKind::ALL.iter().map(|k| k.name()))))?;
        base.wall = base.wall.with_kind(kind);
    }
    let paths: Vec<&Override> = overrides
        .iter()
        .filter(|o| !SHORTHANDS.contains(&o.key.as_str()))
        .collect();
    let base_doc = serde_json::to_value(base).expect("a RunConfig serializes");
    let mut doc = base_doc.clone();
    set_paths(&mut doc, &paths)?;
    let mut cfg: RunConfig = match serde_json::from_value(doc) {
        Ok(c) => c,
        Err(e) => {
            // Name the override whose value does not fit its field's type: the first that
            // fails alone on the base, or all of them if only their combination does.
            let culprit = paths.iter().find(|o| {
                let mut d = base_doc.clone();
                set_paths(&mut d, &[o]).is_ok() && serde_json::from_value::<RunConfig>(d).is_err()
            });
            return Err(match culprit {
                Some(o) => err(
                    &o.key,
                    &o.value,
                    &format!("a value of the field's type ({e})"),
                ),
                None => SetupError {
                    field: paths
                        .iter()
                        .map(|o| o.key.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                    value: "(together)".into(),
                    allowed: format!("values of the configuration's types: {e}"),
                },
            });
        }
    };
    let get = |name: &str| {
        overrides
            .iter()
            .rev()
            .find(|o| o.key == name)
            .map(|o| &o.value)
    };
    let mut unused = Vec::new();
    if let Some(v) = get("layout") {
        cfg.layout = match v.as_str().and_then(|s| LayoutKind::from_str(s).ok()) {
            Some(LayoutKind::Lattice) => Layout::Lattice,
            Some(LayoutKind::Mesh) => Layout::mesh(0),
            Some(LayoutKind::Jittered) => Layout::Jittered {
                amplitude: 0.1,
                seed: 0,
            },
            None => {
                return Err(err(
                    "layout",
                    v,
                    &names(LayoutKind::ALL.iter().map(|k| k.name())),
                ))
            }
        };
    }
    if let Some(v) = get("jitter") {
        let a = number("jitter", v)?;
        match &mut cfg.layout {
            Layout::Jittered { amplitude, .. } => *amplitude = a,
            _ => return Err(err("jitter", v, "only with layout = jittered")),
        }
    }
    if let Some(v) = get("seed") {
        let seed = v
            .as_u64()
            .ok_or_else(|| err("seed", v, "a whole number >= 0"))?;
        match &mut cfg.layout {
            Layout::Mesh(m) => m.seed = seed,
            Layout::Jittered { seed: s, .. } => *s = seed,
            Layout::Lattice => unused.push("seed"),
        }
    }
    if let Some(v) = get("wall_d") {
        let d = number("wall_d", v)?;
        match &mut cfg.wall.treatment {
            WallTreatment::Repulsive(r) => r.repulsion.d = d,
            _ => unused.push("wall_d"),
        }
    }
    if let Some(v) = get("shifting_wall_band") {
        cfg.shifting.wall_band = number("shifting_wall_band", v)?;
    }
    if let Some(v) = get("sound_speed_factor") {
        let f = number("sound_speed_factor", v)?;
        if !(f.is_finite() && f > 0.0) {
            return Err(err("sound_speed_factor", v, "> 0"));
        }
        let morris = RunConfig {
            sound_speed: None,
            ..cfg
        }
        .sound_speed();
        cfg.sound_speed = Some(f * morris);
    }
    if let Some(v) = get("dt_factor") {
        let f = number("dt_factor", v)?;
        if !(f.is_finite() && f > 0.0 && f <= 100.0) {
            return Err(err("dt_factor", v, "0 < dt_factor <= 100"));
        }
        cfg.dt = f * cfg.step_limits().min();
    }
    cfg.validate().map_err(|e| SetupError {
        // The name the caller used, where a shorthand set the field.
        field: match e.field {
            "layout.amplitude" if get("jitter").is_some() => "jitter (layout.amplitude)".into(),
            "shifting.wall_band" if get("shifting_wall_band").is_some() => {
                "shifting_wall_band (shifting.wall_band)".into()
            }
            f => f.to_string(),
        },
        value: e.value,
        allowed: e.allowed.to_string(),
    })?;
    Ok(Resolved {
        config: cfg,
        unused,
    })
}

/// [`resolve`] for a caller that takes no setup-dependent key without effect: each is refused.
pub fn resolve_strict(base: RunConfig, overrides: &[Override]) -> Result<RunConfig, SetupError> {
    let r = resolve(base, overrides)?;
    match r.unused.first() {
        None => Ok(r.config),
        Some(&key) => Err(unused_error(key, overrides)),
    }
}

/// The refusal of a setup-dependent key of `overrides` that took no effect.
pub fn unused_error(key: &str, overrides: &[Override]) -> SetupError {
    let v = overrides
        .iter()
        .rev()
        .find(|o| o.key == key)
        .map_or(Value::Null, |o| o.value.clone());
    err(
        key,
        &v,
        match key {
            "seed" => "only where the layout is seeded (mesh or jittered); the lattice has none",
            _ => "only with repulsive walls (wall = repulsive)",
        },
    )
}
