//! Studies: a TOML file names a base setup, axes combined as a product (with exclusions), seeds
//! per cell, the horizon, the sample interval and the drift criterion. Every member gets a
//! stable id from its resolved case; members run in parallel, one per thread, and each
//! finished member's record is written atomically into `DIR/members/<id>.json`, so a killed
//! study loses only the members in flight and `--resume` completes it.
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

use crate::progress::Progress;
use crate::report::{json_text, write_atomic, write_json, Provenance, RunReport};
use crate::reproduce::base_config;
use crate::runner::{run_case, CaseSpec};
use anyhow::{anyhow, bail, Context};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{json, Value};
use sph_core::diagnostics::DriftCriterion;
use sph_core::scene::Layout;
use sph_core::wall::{WallKind, WallTreatment};
use sph_core::{RunConfig, System};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Instant;

/// The most members one study may expand to (a million runs is years of one machine; shard a
/// larger design into several files).
pub const MAX_MEMBERS: usize = 1_000_000;

/// The record format of a member.
pub const MEMBER_SCHEMA: u32 = 1;

/// A study file that cannot be used: the file, the field, the value and what is allowed.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {field} = {value}: {allowed}")]
pub struct StudyError {
    pub file: String,
    pub field: String,
    pub value: String,
    pub allowed: String,
}

/// One member: a cell of the axes and a seed.
#[derive(Clone, Debug, Serialize)]
pub struct Member {
    /// Stable id: a hash of the resolved case (configuration, horizon, sampling, criterion).
    pub id: String,
    /// Position in the study's order (axes in the file's key order, then seeds).
    pub index: usize,
    /// The cell's axis values, and its label.
    pub values: BTreeMap<String, Value>,
    pub cell: String,
    /// The one-at-a-time change of this member ("base" when none, or when the study has none).
    pub variant: String,
    pub seed: u64,
    pub config: RunConfig,
}

/// A parsed and validated study.
#[derive(Clone, Debug, Serialize)]
pub struct Study {
    pub name: String,
    pub description: String,
    pub stage: String,
    pub reproduction: String,
    pub horizon_s: f64,
    pub sample_interval_s: f64,
    /// Interval of the samples kept in a member's record (s), a multiple of
    /// `sample_interval_s`: the drift is assessed on every sample, the record keeps these and
    /// the last.
    pub record_interval_s: f64,
    pub seeds: u64,
    /// End each member once its drift is confirmed (a screening stage); `--stop-on-drift`
    /// sets it too.
    pub stop_on_drift: bool,
    pub base: BTreeMap<String, Value>,
    pub axes: Vec<(String, Vec<Value>)>,
    /// Axes varied one at a time from the base (each value alone, the others at the base),
    /// in product with `axes`.
    pub one_at_a_time: Vec<(String, Vec<Value>)>,
    pub exclude: Vec<BTreeMap<String, Value>>,
    pub drift: DriftCriterion,
    /// Log-rank comparisons of the drift onset between two selections of members.
    pub compare: Vec<Compare>,
    /// Which axes the page's plots use.
    pub plots: Plots,
    /// Hash of everything above: shards of one study share it.
    pub definition_hash: String,
    pub members: Vec<Member>,
}

/// FNV-1a, 64 bits (Fowler, Noll & Vo): a stable hash of a canonical text.
fn fnv1a(text: &str) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

fn to_json(v: &toml::Value) -> Value {
    match v {
        toml::Value::String(s) => Value::String(s.clone()),
        toml::Value::Integer(i) => json!(i),
        toml::Value::Float(f) => serde_json::Number::from_f64(*f)
            .map(Value::Number)
            .unwrap_or(Value::String(f.to_string())),
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Datetime(d) => Value::String(d.to_string()),
        toml::Value::Array(a) => Value::Array(a.iter().map(to_json).collect()),
        toml::Value::Table(t) => Value::Object(
            t.iter()
                .map(|(k, v)| (k.clone(), to_json(v)))
                .collect::<serde_json::Map<_, _>>(),
        ),
    }
}

/// An axis value as shown in cell names: strings bare, numbers as written.
pub fn label(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A log-rank comparison: the members whose axis values match `a`, against those matching `b`.
#[derive(Clone, Debug, Serialize)]
pub struct Compare {
    pub name: String,
    pub a: BTreeMap<String, Value>,
    pub b: BTreeMap<String, Value>,
}

/// The axes of the page's plots: survival curves per value of `survival_by`, a heat map over
/// `heatmap` (two axes) of `heatmap_value` (`stable_fraction` or `median_onset`).
#[derive(Clone, Debug, Serialize)]
pub struct Plots {
    pub survival_by: Option<String>,
    pub heatmap: Option<(String, String)>,
    pub heatmap_value: String,
}

fn compares(doc: &toml::Table, axes: &[String], file: &str) -> Result<Vec<Compare>, StudyError> {
    let err = |field: String, value: String, allowed: &str| StudyError {
        file: file.to_string(),
        field,
        value,
        allowed: allowed.to_string(),
    };
    let Some(v) = doc.get("compare") else {
        return Ok(Vec::new());
    };
    let toml::Value::Array(list) = v else {
        return Err(err(
            "compare".into(),
            v.to_string(),
            "an array of tables ([[compare]])",
        ));
    };
    let mut out = Vec::new();
    for (i, t) in list.iter().enumerate() {
        let toml::Value::Table(t) = t else {
            return Err(err(
                format!("compare[{i}]"),
                t.to_string(),
                "a table with name, a and b",
            ));
        };
        for k in t.keys() {
            if !["name", "a", "b"].contains(&k.as_str()) {
                return Err(err(
                    format!("compare[{i}].{k}"),
                    t[k].to_string(),
                    "name, a or b",
                ));
            }
        }
        let side = |k: &str| -> Result<BTreeMap<String, Value>, StudyError> {
            match t.get(k) {
                Some(toml::Value::Table(s)) if !s.is_empty() => {
                    for key in s.keys() {
                        if !axes.contains(key) && key != "variant" {
                            return Err(err(
                                format!("compare[{i}].{k}.{key}"),
                                s[key].to_string(),
                                "the name of an axis, or variant (\"base\" or \"key=value\" of a one-at-a-time change)",
                            ));
                        }
                    }
                    Ok(s.iter().map(|(k, v)| (k.clone(), to_json(v))).collect())
                }
                other => Err(err(
                    format!("compare[{i}].{k}"),
                    other.map_or("(missing)".into(), |v| v.to_string()),
                    "a non-empty table of axis values, e.g. { scheme = \"sph\" }",
                )),
            }
        };
        let name = match t.get("name") {
            Some(toml::Value::String(s)) => s.clone(),
            None => format!("comparison {}", i + 1),
            Some(v) => return Err(err(format!("compare[{i}].name"), v.to_string(), "a string")),
        };
        out.push(Compare {
            name,
            a: side("a")?,
            b: side("b")?,
        });
    }
    Ok(out)
}

fn plots(t: &toml::Table, axes: &[String], file: &str) -> Result<Plots, StudyError> {
    let err = |field: &str, value: String, allowed: &str| StudyError {
        file: file.to_string(),
        field: format!("plots.{field}"),
        value,
        allowed: allowed.to_string(),
    };
    let axis = |k: &str, v: &toml::Value| -> Result<String, StudyError> {
        match v {
            toml::Value::String(s) if axes.contains(s) => Ok(s.clone()),
            other => Err(err(k, other.to_string(), "the name of an axis")),
        }
    };
    let mut p = Plots {
        survival_by: axes.first().cloned(),
        heatmap: (axes.len() >= 2).then(|| (axes[0].clone(), axes[1].clone())),
        heatmap_value: "stable_fraction".into(),
    };
    for (k, v) in t {
        match k.as_str() {
            "survival_by" => p.survival_by = Some(axis(k, v)?),
            "heatmap" => match v {
                toml::Value::Array(a) if a.len() == 2 => {
                    p.heatmap = Some((axis(k, &a[0])?, axis(k, &a[1])?))
                }
                other => return Err(err(k, other.to_string(), "two axis names")),
            },
            "heatmap_value" => match v.as_str() {
                Some(s @ ("stable_fraction" | "median_onset")) => p.heatmap_value = s.into(),
                _ => return Err(err(k, v.to_string(), "stable_fraction or median_onset")),
            },
            _ => {
                return Err(err(
                    k,
                    v.to_string(),
                    "survival_by, heatmap or heatmap_value",
                ))
            }
        }
    }
    Ok(p)
}

/// Keys that are not configuration paths.
const SHORTHANDS: [&str; 6] = [
    "wall",
    "wall_d",
    "layout",
    "jitter",
    "sound_speed_factor",
    "dt_factor",
];

impl Study {
    /// Read and validate a study file: unknown keys, types, ranges and NaN are refused before
    /// anything runs, each with the file, the field, the value and the allowed range.
    pub fn load(path: &Path) -> anyhow::Result<Study> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Study::parse(&text, &path.display().to_string())
    }

    pub fn parse(text: &str, file: &str) -> anyhow::Result<Study> {
        let err = |field: &str, value: String, allowed: &str| StudyError {
            file: file.to_string(),
            field: field.to_string(),
            value,
            allowed: allowed.to_string(),
        };
        let doc: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            // Where the parser stopped: line and column (1-based), and the line as written.
            let at = e.span().map_or(0, |r| r.start).min(text.len());
            let before = text.get(..at).unwrap_or("");
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            let written = text.lines().nth(line - 1).unwrap_or("").trim();
            let written: String = written.chars().take(80).collect();
            err(
                &format!("(the file, line {line}, column {column})"),
                format!("{written:?}"),
                &format!("valid TOML: {}", e.message()),
            )
        })?;
        for k in doc.keys() {
            if ![
                "study",
                "base",
                "axes",
                "one_at_a_time",
                "exclude",
                "drift",
                "compare",
                "plots",
            ]
            .contains(&k.as_str())
            {
                return Err(err(
                    k,
                    "(table)".into(),
                    "one of [study], [base], [axes], [[exclude]], [drift], [[compare]], [plots]",
                )
                .into());
            }
        }
        let empty = toml::Table::new();
        let table = |k: &str| -> Result<&toml::Table, StudyError> {
            match doc.get(k) {
                None => Ok(&empty),
                Some(toml::Value::Table(t)) => Ok(t),
                Some(v) => Err(err(k, v.to_string(), "a table")),
            }
        };
        let meta = table("study")?;
        for k in meta.keys() {
            if ![
                "name",
                "description",
                "stage",
                "reproduction",
                "horizon_s",
                "sample_interval_s",
                "record_interval_s",
                "seeds",
                "stop_on_drift",
            ]
            .contains(&k.as_str())
            {
                return Err(err(
                    &format!("study.{k}"),
                    meta[k].to_string(),
                    "a known key: name, description, stage, reproduction, horizon_s, sample_interval_s, record_interval_s, seeds, stop_on_drift",
                )
                .into());
            }
        }
        let string = |k: &str, default: &str| -> Result<String, StudyError> {
            match meta.get(k) {
                None => Ok(default.to_string()),
                Some(toml::Value::String(s)) => Ok(s.clone()),
                Some(v) => Err(err(&format!("study.{k}"), v.to_string(), "a string")),
            }
        };
        let number = |k: &str, default: Option<f64>| -> Result<f64, StudyError> {
            match meta.get(k) {
                None => default
                    .ok_or_else(|| err(&format!("study.{k}"), "(missing)".into(), "required")),
                Some(toml::Value::Float(f)) => Ok(*f),
                Some(toml::Value::Integer(i)) => Ok(*i as f64),
                Some(v) => Err(err(&format!("study.{k}"), v.to_string(), "a number")),
            }
        };
        let name = string("name", "")?;
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(err(
                "study.name",
                format!("{name:?}"),
                "a non-empty name of letters, digits, - and _",
            )
            .into());
        }
        let reproduction = string("reproduction", "fig3")?;
        let base_cfg = base_config(&reproduction).ok_or_else(|| {
            err(
                "study.reproduction",
                reproduction.clone(),
                "fig3, fig5, fig6 or fig7",
            )
        })?;
        let horizon_s = number("horizon_s", None)?;
        if !(horizon_s.is_finite() && horizon_s > 0.0 && horizon_s <= 1e4) {
            return Err(err(
                "study.horizon_s",
                horizon_s.to_string(),
                "0 < horizon_s <= 10000 s",
            )
            .into());
        }
        let sample_interval_s = number("sample_interval_s", Some(0.1))?;
        if !(sample_interval_s.is_finite()
            && sample_interval_s > 0.0
            && sample_interval_s <= horizon_s)
        {
            return Err(err(
                "study.sample_interval_s",
                sample_interval_s.to_string(),
                "0 < sample_interval_s <= horizon_s",
            )
            .into());
        }
        let default_record =
            sample_interval_s * (horizon_s.min(1.0) / sample_interval_s).floor().max(1.0);
        let record_interval_s = number("record_interval_s", Some(default_record))?;
        let ratio = record_interval_s / sample_interval_s;
        if !(record_interval_s.is_finite()
            && ratio >= 1.0 - 1e-9
            && (ratio - ratio.round()).abs() < 1e-9
            && record_interval_s <= horizon_s)
        {
            return Err(err(
                "study.record_interval_s",
                record_interval_s.to_string(),
                "a whole multiple of sample_interval_s, at most horizon_s",
            )
            .into());
        }
        let seeds = number("seeds", Some(1.0))?;
        if !(seeds.fract() == 0.0 && (1.0..=10_000.0).contains(&seeds)) {
            return Err(err(
                "study.seeds",
                seeds.to_string(),
                "an integer, 1 <= seeds <= 10000",
            )
            .into());
        }
        let seeds = seeds as u64;
        let stop_on_drift = match meta.get("stop_on_drift") {
            None => false,
            Some(toml::Value::Boolean(b)) => *b,
            Some(v) => {
                return Err(err("study.stop_on_drift", v.to_string(), "true or false").into())
            }
        };
        let base: BTreeMap<String, Value> = table("base")?
            .iter()
            .map(|(k, v)| (k.clone(), to_json(v)))
            .collect();
        let mut axes = Vec::new();
        let mut one_at_a_time = Vec::new();
        for (name, list) in [("axes", &mut axes), ("one_at_a_time", &mut one_at_a_time)] {
            for (k, v) in table(name)? {
                match v {
                    toml::Value::Array(a) if !a.is_empty() => {
                        list.push((k.clone(), a.iter().map(to_json).collect::<Vec<_>>()))
                    }
                    other => {
                        return Err(err(
                            &format!("{name}.{k}"),
                            other.to_string(),
                            "a non-empty list of values",
                        )
                        .into())
                    }
                }
            }
        }
        if let Some((k, _)) = one_at_a_time
            .iter()
            .find(|(k, _)| axes.iter().any(|(a, _)| a == k))
        {
            return Err(err(
                &format!("one_at_a_time.{k}"),
                "(also in [axes])".into(),
                "a key in [axes] or in [one_at_a_time], not both",
            )
            .into());
        }
        let all_axes: Vec<(String, Vec<Value>)> =
            axes.iter().chain(&one_at_a_time).cloned().collect();
        let exclude: Vec<BTreeMap<String, Value>> = match doc.get("exclude") {
            None => Vec::new(),
            Some(toml::Value::Array(a)) => a
                .iter()
                .enumerate()
                .map(|(i, t)| match t {
                    toml::Value::Table(t) => {
                        for k in t.keys() {
                            if !all_axes.iter().any(|(a, _)| a == k) {
                                return Err(err(
                                    &format!("exclude[{i}].{k}"),
                                    t[k].to_string(),
                                    "the name of an axis",
                                ));
                            }
                        }
                        Ok(t.iter().map(|(k, v)| (k.clone(), to_json(v))).collect())
                    }
                    other => Err(err(
                        &format!("exclude[{i}]"),
                        other.to_string(),
                        "a table of axis values",
                    )),
                })
                .collect::<Result<_, _>>()?,
            Some(v) => {
                return Err(
                    err("exclude", v.to_string(), "an array of tables ([[exclude]])").into(),
                )
            }
        };
        // The drift criterion: the defaults, with the file's fields over them.
        let mut crit = serde_json::to_value(DriftCriterion::default())?;
        for (k, v) in table("drift")? {
            let obj = crit.as_object_mut().expect("a struct");
            if !obj.contains_key(k) {
                return Err(err(&format!("drift.{k}"), v.to_string(), "a field of the drift criterion (developed_s, reference_from_s, reference_to_s, accuracy_tol, departure_tol, persist_s, trend_confidence)").into());
            }
            if matches!(v, toml::Value::Float(f) if !f.is_finite()) {
                return Err(err(&format!("drift.{k}"), v.to_string(), "a finite number").into());
            }
            obj.insert(k.clone(), to_json(v));
        }
        let axes_names: Vec<String> = all_axes.iter().map(|(k, _)| k.clone()).collect();
        let drift: DriftCriterion = serde_json::from_value(crit.clone())
            .map_err(|e| err("drift", crit.to_string(), &format!("numbers ({e})")))?;
        drift
            .validate()
            .map_err(|e| err(e.field, e.value, e.allowed))?;
        let mut study = Study {
            name,
            description: string("description", "")?,
            stage: string("stage", "")?,
            reproduction,
            horizon_s,
            sample_interval_s,
            record_interval_s,
            seeds,
            stop_on_drift,
            base,
            axes,
            one_at_a_time,
            exclude,
            drift,
            compare: compares(&doc, &axes_names, file)?,
            plots: plots(table("plots")?, &axes_names, file)?,
            definition_hash: String::new(),
            members: Vec::new(),
        };
        // The members a study expands to, bounded before any is built: a product of axes
        // that no machine could run is refused, not allocated.
        let cells = study
            .axes
            .iter()
            .fold(1usize, |n, (_, v)| n.saturating_mul(v.len()));
        // One at a time: the base of those axes, then each value alone.
        let variants = match study.one_at_a_time.len() {
            0 => 1,
            _ => {
                1 + study
                    .one_at_a_time
                    .iter()
                    .map(|(_, v)| v.len())
                    .sum::<usize>()
            }
        };
        let count = cells
            .saturating_mul(variants)
            .saturating_mul(seeds as usize);
        if count > MAX_MEMBERS {
            return Err(err(
                "axes",
                format!("{count} members (the product of the axes, times the seeds)"),
                &format!("at most {MAX_MEMBERS} members"),
            )
            .into());
        }
        study.definition_hash = fnv1a(&serde_json::to_string(&study)?);
        study.members = study.expand(base_cfg, file)?;
        Ok(study)
    }

    /// The members: the product of the axes (the first axis slowest), less the exclusions,
    /// times the seeds; each resolved and validated.
    fn expand(&self, base_cfg: RunConfig, file: &str) -> anyhow::Result<Vec<Member>> {
        let mut cells: Vec<BTreeMap<String, Value>> = vec![BTreeMap::new()];
        for (k, values) in &self.axes {
            cells = cells
                .into_iter()
                .flat_map(|c| {
                    values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.insert(k.clone(), v.clone());
                        c
                    })
                })
                .collect();
        }
        // One at a time: the base of these axes, then each value alone.
        if !self.one_at_a_time.is_empty() {
            let mut variants: Vec<Option<(&String, &Value)>> = vec![None];
            for (k, values) in &self.one_at_a_time {
                variants.extend(values.iter().map(|v| Some((k, v))));
            }
            cells = cells
                .into_iter()
                .flat_map(|c| {
                    variants.iter().map(move |v| {
                        let mut c = c.clone();
                        if let Some((k, v)) = v {
                            c.insert((*k).clone(), (*v).clone());
                        }
                        c
                    })
                })
                .collect();
        }
        cells.retain(|c| {
            !self
                .exclude
                .iter()
                .any(|x| x.iter().all(|(k, v)| c.get(k) == Some(v)))
        });
        let mut members = Vec::new();
        for values in cells {
            let mut parts: Vec<String> = self
                .axes
                .iter()
                .chain(&self.one_at_a_time)
                .filter_map(|(k, _)| values.get(k).map(|v| format!("{k}={}", label(v))))
                .collect();
            if !self.one_at_a_time.is_empty()
                && !self
                    .one_at_a_time
                    .iter()
                    .any(|(k, _)| values.contains_key(k))
            {
                parts.push("base".into());
            }
            let variant = self
                .one_at_a_time
                .iter()
                .find_map(|(k, _)| values.get(k).map(|v| format!("{k}={}", label(v))))
                .unwrap_or_else(|| "base".into());
            let cell = if parts.is_empty() {
                "base".to_string()
            } else {
                parts.join(" ")
            };
            for seed in 0..self.seeds {
                let mut keys: Vec<(String, Value)> = self
                    .base
                    .iter()
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect();
                keys.extend(values.iter().map(|(k, v)| (k.clone(), v.clone())));
                let config = resolve(base_cfg, &keys, seed, self.seeds > 1).map_err(|mut e| {
                    e.file = file.to_string();
                    e.field = format!("{} (member {cell}, seed {seed})", e.field);
                    e
                })?;
                let id = fnv1a(&serde_json::to_string(&json!({
                    "config": config,
                    "horizon_s": self.horizon_s,
                    "sample_interval_s": self.sample_interval_s,
                    "drift": self.drift,
                }))?);
                let member = Member {
                    id,
                    index: members.len(),
                    values: values.clone(),
                    cell: cell.clone(),
                    variant: variant.clone(),
                    seed,
                    config,
                };
                // The member's run as it will be started: horizon, sampling and dt together.
                self.spec(&member, false)
                    .validate()
                    .map_err(|e| StudyError {
                        file: file.to_string(),
                        field: format!("{} (member {cell}, seed {seed})", e.field),
                        value: e.value.clone(),
                        allowed: e.allowed.to_string(),
                    })?;
                members.push(member);
            }
        }
        if members.is_empty() {
            return Err(StudyError {
                file: file.to_string(),
                field: "exclude".into(),
                value: "(every member excluded)".into(),
                allowed: "exclusions that leave at least one member".into(),
            }
            .into());
        }
        let mut ids: Vec<&str> = members.iter().map(|m| m.id.as_str()).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(StudyError {
                file: file.to_string(),
                field: "axes".into(),
                value: format!("two members with id {}", w[0]),
                allowed: "axes whose values all change the case (no repeated values, no axis without effect)".into(),
            }
            .into());
        }
        Ok(members)
    }

    /// The members of shard k of n (1-based): every n-th, from the k-th.
    pub fn shard(&self, k: usize, n: usize) -> Vec<&Member> {
        self.members
            .iter()
            .filter(|m| m.index % n == k - 1)
            .collect()
    }

    /// The case a member runs.
    pub fn spec(&self, m: &Member, stop_on_drift: bool) -> CaseSpec {
        let mut spec = CaseSpec::new(
            format!("{} seed {}", m.cell, m.seed),
            m.config,
            self.horizon_s,
        );
        spec.sample_interval = self.sample_interval_s;
        spec.drift = self.drift;
        spec.stop_on_drift = stop_on_drift;
        spec
    }
}

/// Apply study keys to a configuration, then the seed; refuses what does not apply.
pub fn resolve(
    base: RunConfig,
    keys: &[(String, Value)],
    seed: u64,
    seeded: bool,
) -> Result<RunConfig, StudyError> {
    let err = |field: &str, value: &Value, allowed: &str| StudyError {
        file: String::new(),
        field: field.to_string(),
        value: label(value),
        allowed: allowed.to_string(),
    };
    let num = |k: &str, v: &Value| -> Result<f64, StudyError> {
        v.as_f64().ok_or_else(|| err(k, v, "a number"))
    };
    // Configuration paths first, through the configuration's own serde form.
    let mut doc = serde_json::to_value(base).expect("a RunConfig serializes");
    for (k, v) in keys
        .iter()
        .filter(|(k, _)| !SHORTHANDS.contains(&k.as_str()))
    {
        let mut at = &mut doc;
        for part in k.split('.') {
            at = match at.as_object_mut().and_then(|o| o.get_mut(part)) {
                Some(x) => x,
                None => {
                    return Err(err(
                        k,
                        v,
                        "a field of the run configuration (its JSON path, e.g. scheme, h_ratio, scene.body_force) or one of wall, wall_d, layout, jitter, sound_speed_factor, dt_factor",
                    ))
                }
            };
        }
        *at = v.clone();
    }
    let mut cfg: RunConfig = serde_json::from_value(doc.clone()).map_err(|e| StudyError {
        file: String::new(),
        field: keys
            .iter()
            .filter(|(k, _)| !SHORTHANDS.contains(&k.as_str()))
            .map(|(k, _)| k.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        value: "(as given)".into(),
        allowed: format!("values of the configuration's types: {e}"),
    })?;
    let get = |name: &str| keys.iter().rev().find(|(k, _)| k == name).map(|(_, v)| v);
    if let Some(v) = get("layout") {
        cfg.layout = match v.as_str() {
            Some("lattice") => Layout::Lattice,
            Some("mesh") => Layout::mesh(0),
            Some("jittered") => Layout::Jittered {
                amplitude: 0.1,
                seed: 0,
            },
            _ => return Err(err("layout", v, "lattice, mesh or jittered")),
        };
    }
    if let Some(v) = get("jitter") {
        let a = num("jitter", v)?;
        match &mut cfg.layout {
            Layout::Jittered { amplitude, .. } => *amplitude = a,
            _ => return Err(err("jitter", v, "only with layout = \"jittered\"")),
        }
    }
    match &mut cfg.layout {
        Layout::Mesh(m) => m.seed = seed,
        Layout::Jittered { seed: s, .. } => *s = seed,
        Layout::Lattice if seeded => {
            return Err(err(
                "study.seeds",
                &json!(seed + 1),
                "1 on the lattice, which has no seed: use layout = \"jittered\" with a small jitter, or the mesh",
            ))
        }
        Layout::Lattice => {}
    }
    if let Some(v) = get("wall") {
        let kind = v
            .as_str()
            .and_then(|s| WallKind::from_str(s).ok())
            .ok_or_else(|| err("wall", v, "repulsive, morris or adami"))?;
        cfg.wall = cfg.wall.with_kind(kind);
    }
    if let Some(v) = get("wall_d") {
        let d = num("wall_d", v)?;
        match &mut cfg.wall.treatment {
            WallTreatment::Repulsive(r) => r.repulsion.d = d,
            _ => return Err(err("wall_d", v, "only with repulsive walls")),
        }
    }
    if let Some(v) = get("sound_speed_factor") {
        let f = num("sound_speed_factor", v)?;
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
        let f = num("dt_factor", v)?;
        if !(f.is_finite() && f > 0.0 && f <= 100.0) {
            return Err(err("dt_factor", v, "0 < dt_factor <= 100"));
        }
        cfg.dt = f * cfg.step_limits().min();
    }
    cfg.validate().map_err(|e| StudyError {
        file: String::new(),
        // The name the file used, where a shorthand set the field.
        field: match e.field {
            "layout.amplitude" if get("jitter").is_some() => "jitter (layout.amplitude)".into(),
            f => f.to_string(),
        },
        value: e.value,
        allowed: e.allowed.to_string(),
    })?;
    Ok(cfg)
}

/// How to run a study.
#[derive(Clone, Debug)]
pub struct RunOpts {
    pub out: PathBuf,
    pub jobs: usize,
    pub resume: bool,
    /// (k, n): run shard k of n.
    pub shard: Option<(usize, usize)>,
    pub stop_on_drift: bool,
    pub quiet: bool,
}

/// A member's record, as written to `DIR/members/<id>.json`.
#[derive(Serialize)]
struct MemberRecord<'a> {
    schema_version: u32,
    /// The build that ran the member (its report carries the same).
    #[serde(flatten)]
    provenance: Provenance,
    study: &'a str,
    definition_hash: &'a str,
    member: &'a Member,
    stop_on_drift: bool,
    /// "finished" or "error".
    status: &'a str,
    error: Option<String>,
    report: Option<&'a RunReport>,
}

/// Is the record at `path` a complete one of this member? Reads it back whole.
/// `stop_on_drift` must be the run's setting: a member ended early is not a finished one of a
/// study that runs to the horizon.
pub fn verify_record(
    path: &Path,
    study: &Study,
    m: &Member,
    stop_on_drift: bool,
) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let v: Value = serde_json::from_str(&text).map_err(|e| format!("not JSON ({e})"))?;
    let ok = v["schema_version"] == MEMBER_SCHEMA
        && v["definition_hash"] == study.definition_hash.as_str()
        && v["member"]["id"] == m.id.as_str()
        && v["stop_on_drift"] == stop_on_drift
        && (v["status"] == "finished" && v["report"]["drift"]["status"].is_string()
            || v["status"] == "error");
    if ok {
        Ok(())
    } else {
        Err("incomplete or from another study".into())
    }
}

/// Throughput of one member's case (fluid particle-steps per second), from a few hundred steps.
fn throughput(cfg: RunConfig) -> f64 {
    let Ok(mut sys) = System::new(cfg) else {
        return f64::NAN;
    };
    sys.advance();
    let t0 = Instant::now();
    let mut steps = 0u64;
    while steps < 2000 && (steps < 20 || t0.elapsed().as_secs_f64() < 0.15) {
        sys.advance();
        steps += 1;
    }
    steps as f64 * sys.p.n_fluid as f64 / t0.elapsed().as_secs_f64().max(1e-9)
}

/// Estimated wall time (s) of the members on `jobs` threads, from a throughput measured once
/// per distinct (scheme, kernel, layout, walls, h/dx); an upper bound with --stop-on-drift.
pub fn estimate(study: &Study, members: &[&Member], jobs: usize) -> f64 {
    let mut measured: BTreeMap<String, f64> = BTreeMap::new();
    let mut total = 0.0;
    for m in members {
        let c = &m.config;
        let key = format!(
            "{}/{}/{}/{}/{}/{}",
            c.scheme,
            c.kernel,
            c.layout.name(),
            c.wall.treatment.kind(),
            c.h_ratio,
            c.shifting
        );
        let rate = *measured.entry(key).or_insert_with(|| throughput(*c));
        let n = System::new(*c).map_or(0.0, |s| s.p.n_fluid as f64);
        total += (study.horizon_s / c.dt).round() * n / rate;
    }
    total / jobs.max(1) as f64
}

/// Run the study's members (or those of a shard) into `opts.out`; the summary follows.
pub fn run(study: &Study, opts: &RunOpts) -> anyhow::Result<()> {
    let members: Vec<&Member> = match opts.shard {
        Some((k, n)) => study.shard(k, n),
        None => study.members.iter().collect(),
    };
    let dir = opts.out.join("members");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    write_json(&opts.out.join("study.json"), &StudyHeader::of(study))?;
    let progress = Progress::new(opts.quiet);
    let mut pending = Vec::new();
    for m in &members {
        let path = dir.join(format!("{}.json", m.id));
        if opts.resume && path.exists() {
            match verify_record(&path, study, m, opts.stop_on_drift || study.stop_on_drift) {
                Ok(()) => continue,
                Err(why) => progress.println(&format!(
                    "{}: record {} {why}; running it again",
                    study.name,
                    path.display()
                )),
            }
        }
        pending.push(*m);
    }
    let est = estimate(study, &pending, opts.jobs);
    progress.println(&format!(
        "{}: {} members ({} to run, {} done), {} jobs, estimated {:.0} s",
        study.name,
        members.len(),
        pending.len(),
        members.len() - pending.len(),
        opts.jobs,
        est
    ));
    let overall = progress.overall(&study.name, pending.len() as u64);
    let started = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()?;
    // A record that cannot be written (a full disk, a path that is not writable) stops the
    // study: the members not started are left for `--resume`, the records written are kept.
    let write_failed = std::sync::atomic::AtomicBool::new(false);
    let outcomes: Vec<(f64, Option<String>, bool)> = pool.install(|| {
        pending
            .par_iter()
            .map(|m| {
                if write_failed.load(std::sync::atomic::Ordering::SeqCst) {
                    return (0.0, None, false);
                }
                let spec = study.spec(m, opts.stop_on_drift || study.stop_on_drift);
                let result = run_case(&spec, &progress);
                let every = (study.record_interval_s / study.sample_interval_s).round() as u64;
                let thinned = result
                    .as_ref()
                    .ok()
                    .map(|r| thin(r, study.sample_interval_s, every));
                let (status, error) = match &result {
                    Ok(_) => ("finished", None),
                    Err(e) => ("error", Some(e.to_string())),
                };
                let rec = MemberRecord {
                    schema_version: MEMBER_SCHEMA,
                    provenance: Provenance::current(),
                    study: &study.name,
                    definition_hash: &study.definition_hash,
                    member: m,
                    stop_on_drift: opts.stop_on_drift || study.stop_on_drift,
                    status,
                    error: error.clone(),
                    report: thinned.as_ref(),
                };
                let path = dir.join(format!("{}.json", m.id));
                let written = json_text(&rec)
                    .and_then(|t| write_atomic(&path, t.as_bytes()).map_err(Into::into));
                overall.inc();
                let line = match &result {
                    Ok(r) => format!(
                        "{} [{}]: {}; {:.0} s",
                        spec.name, m.id, r.drift.summary, r.perf.wall_s
                    ),
                    Err(e) => format!("{} [{}]: error: {e}", spec.name, m.id),
                };
                progress.println(&line);
                let solver_s = result.as_ref().map_or(0.0, |r| r.perf.wall_s);
                match written {
                    Err(e) => {
                        write_failed.store(true, std::sync::atomic::Ordering::SeqCst);
                        let msg = format!("writing {}: {e:#}", path.display());
                        (solver_s, Some(msg), true)
                    }
                    Ok(()) => (solver_s, error.map(|e| format!("{}: {e}", m.id)), false),
                }
            })
            .collect()
    });
    overall.finish();
    let session = Session {
        git_commit: Provenance::current().git_commit.to_string(),
        shard: opts.shard.map(|(k, n)| format!("{k}/{n}")),
        jobs: opts.jobs.max(1),
        members_run: pending.len(),
        wall_s: started.elapsed().as_secs_f64(),
        solver_s: outcomes.iter().map(|o| o.0).sum(),
    };
    let write_errors: Vec<&String> = outcomes
        .iter()
        .filter(|o| o.2)
        .filter_map(|o| o.1.as_ref())
        .collect();
    if !write_errors.is_empty() {
        let kept = std::fs::read_dir(&dir).map_or(0, |d| {
            d.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "json"))
            })
            .count()
        });
        let _ = record_session(&opts.out, &session);
        anyhow::bail!(
            "study {} stopped: {} ({} member records in {} are kept; `--resume` runs the rest once the output can be written)",
            study.name,
            write_errors
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join("; "),
            kept,
            dir.display()
        );
    }
    record_session(&opts.out, &session)?;
    let failures: Vec<String> = outcomes.into_iter().filter_map(|o| o.1).collect();
    crate::summary::summarize(&opts.out).context("summarizing the study")?;
    if !failures.is_empty() {
        progress.println(&format!(
            "{}: {} members ended in an error (recorded): {}",
            study.name,
            failures.len(),
            failures.join("; ")
        ));
    }
    Ok(())
}

/// One invocation of a study's runner, appended to `DIR/sessions.json`: how long it took and
/// how much of that its members spent in the solver (their runs' own wall time).
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Session {
    /// The build that ran the session (empty in directories written before it was recorded).
    #[serde(default)]
    pub git_commit: String,
    /// `K/N` for a shard.
    pub shard: Option<String>,
    pub jobs: usize,
    pub members_run: usize,
    /// Wall time of the session's member runs (s), the progress view and record writes included.
    pub wall_s: f64,
    /// Sum of the members' run wall times (s).
    pub solver_s: f64,
}

/// The sessions recorded in `dir` (none if there is no readable `sessions.json`).
/// Reads both forms: `{..., "sessions": [...]}` and an older bare list.
pub fn sessions(dir: &Path) -> Vec<Session> {
    let Some(v) = std::fs::read_to_string(dir.join("sessions.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
    else {
        return Vec::new();
    };
    let list = if v.is_array() {
        v
    } else {
        v["sessions"].clone()
    };
    serde_json::from_value(list).unwrap_or_default()
}

/// `DIR/sessions.json`: the sessions, under the provenance of the build writing the file.
#[derive(Serialize)]
struct SessionsFile<'a> {
    schema_version: u32,
    #[serde(flatten)]
    provenance: Provenance,
    sessions: &'a [Session],
}

fn write_sessions(dir: &Path, sessions: &[Session]) -> anyhow::Result<()> {
    let file = SessionsFile {
        schema_version: MEMBER_SCHEMA,
        provenance: Provenance::current(),
        sessions,
    };
    write_atomic(
        &dir.join("sessions.json"),
        serde_json::to_string_pretty(&file)?.as_bytes(),
    )?;
    Ok(())
}

fn record_session(dir: &Path, s: &Session) -> anyhow::Result<()> {
    let mut all = sessions(dir);
    all.push(s.clone());
    write_sessions(dir, &all)
}

/// A member's report as its record keeps it: every `every`-th sample of the sampling grid (the
/// samples fall on the time step nearest each multiple of `interval`) and the last one; the
/// assessment in `drift` was made on all of them.
pub fn thin(r: &RunReport, interval: f64, every: u64) -> RunReport {
    let n = r.samples.len();
    let mut out = r.clone();
    out.samples = r
        .samples
        .iter()
        .enumerate()
        .filter(|(i, s)| {
            ((s.t / interval).round() as u64).is_multiple_of(every.max(1)) || i + 1 == n
        })
        .map(|(_, s)| *s)
        .collect();
    out
}

/// `DIR/study.json`: the definition and its members, without their records.
#[derive(Serialize)]
pub struct StudyHeader<'a> {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub study: &'a Study,
}

impl<'a> StudyHeader<'a> {
    pub fn of(study: &'a Study) -> Self {
        StudyHeader {
            schema_version: MEMBER_SCHEMA,
            provenance: Provenance::current(),
            study,
        }
    }
}

/// The member record files of a study directory (`DIR/members/*.json`), in name order; none if
/// the folder is missing.
pub fn member_files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir.join("members")) else {
        return Vec::new();
    };
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("json"))
        .collect();
    paths.sort();
    paths
}

/// Copy the member records of shard directories of one study into `out`, with its
/// `study.json`, and summarize; refuses directories whose study definitions differ. Returns
/// the number of records.
pub fn merge(dirs: &[PathBuf], out: &Path) -> anyhow::Result<usize> {
    if dirs.is_empty() {
        bail!("merge: no directories given");
    }
    let mut head: Option<(String, String)> = None;
    for d in dirs {
        let path = d.join("study.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let v: Value = serde_json::from_str(&text)
            .with_context(|| format!("{} is not JSON", path.display()))?;
        let hash = v["study"]["definition_hash"]
            .as_str()
            .ok_or_else(|| anyhow!("{}: no definition_hash", path.display()))?
            .to_string();
        match &head {
            None => head = Some((hash, text)),
            Some((h, _)) if *h != hash => bail!(
                "{}: another study definition (hash {hash}, the first directory's is {h}); shards of one study share it",
                d.display()
            ),
            Some(_) => {}
        }
    }
    let (hash, text) = head.expect("one directory at least");
    let members = out.join("members");
    std::fs::create_dir_all(&members).with_context(|| format!("creating {}", members.display()))?;
    write_atomic(&out.join("study.json"), text.as_bytes())?;
    let runs: Vec<Session> = dirs.iter().flat_map(|d| sessions(d)).collect();
    write_sessions(out, &runs)?;
    let mut n = 0;
    for d in dirs {
        for p in member_files(d) {
            let Ok(rec) = std::fs::read_to_string(&p) else {
                continue;
            };
            let ok = serde_json::from_str::<Value>(&rec)
                .is_ok_and(|v| v["definition_hash"] == hash.as_str());
            let target = members.join(p.file_name().expect("a file"));
            if ok && !target.exists() {
                write_atomic(&target, rec.as_bytes())?;
                n += 1;
            }
        }
    }
    crate::summary::summarize(out)?;
    Ok(n)
}
