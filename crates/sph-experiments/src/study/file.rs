//! A study file: its schema, its validation (every message names the file, the field, the
//! value and the allowed range) and its design (the product of axes with exclusions and
//! seeds, stable member ids).

use crate::run::CaseSpec;
use crate::setup::paper::{Reproduction, Which, STARTING_NAMES};
use crate::setup::resolve::{
    label, resolve, toml_to_json as to_json, unused_error, Override, SetupError,
};
use anyhow::Context;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use sph_core::diagnostics::{DriftChanges, DriftCriterion};
use sph_core::RunConfig;
use std::collections::BTreeMap;
use std::path::Path;

/// The most members one study may expand to (a million runs is years of one machine; shard a
/// larger design into several files).
pub const MAX_MEMBERS: usize = 1_000_000;

/// A study file that cannot be used: the file, the field, the value and what is allowed.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {field} = {value}: {allowed}")]
pub struct StudyError {
    pub file: String,
    pub field: String,
    pub value: String,
    pub allowed: String,
}

/// What names a member within its study: its id, its place, its cell and its seed. This is
/// what `study.json` keeps of each member; the configuration it runs is in its record, and is
/// expanded again from the study file.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct MemberEntry {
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
}

/// One member: a cell of the axes and a seed, with the configuration it runs.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Member {
    #[serde(flatten)]
    pub entry: MemberEntry,
    pub config: RunConfig,
}

impl std::ops::Deref for Member {
    type Target = MemberEntry;
    fn deref(&self) -> &MemberEntry {
        &self.entry
    }
}

/// A parsed and validated study; as `study.json` keeps it, its members are [`MemberEntry`]s.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Study<M = Member> {
    pub name: String,
    pub description: String,
    pub stage: String,
    /// The figure whose run its members start from (fig3, fig5, fig6 or fig7).
    pub reproduction: Which,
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
    pub members: Vec<M>,
}

/// FNV-1a, 64 bits: a stable hash of a canonical text (the definition, a member's id).
fn fnv1a(text: &str) -> String {
    crate::records::fnv1a_hex(text.as_bytes())
}

/// A log-rank comparison: the members whose axis values match `a`, against those matching `b`.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Compare {
    pub name: String,
    pub a: BTreeMap<String, Value>,
    pub b: BTreeMap<String, Value>,
}

/// The axes of the page's plots: survival curves per value of `survival_by`, a heat map over
/// `heatmap` (two sides, each an axis or axes joined by '+', whose rows are then their values'
/// combinations that some member has) of `heatmap_value` (`stable_fraction`, `median_onset`,
/// or `both`: two maps).
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Plots {
    pub survival_by: Option<String>,
    pub heatmap: Option<(String, String)>,
    pub heatmap_value: String,
}

fn compares(
    docs: Vec<CompareDoc>,
    axes: &[String],
    file: &str,
) -> Result<Vec<Compare>, StudyError> {
    let err = |field: String, value: String, allowed: &str| StudyError {
        file: file.to_string(),
        field,
        value,
        allowed: allowed.to_string(),
    };
    let mut out = Vec::new();
    for (i, c) in docs.into_iter().enumerate() {
        let side = |k: &str, s: &toml::Table| -> Result<BTreeMap<String, Value>, StudyError> {
            if s.is_empty() {
                return Err(err(
                    format!("compare[{i}].{k}"),
                    "(missing or empty)".into(),
                    "a non-empty table of axis values, e.g. { scheme = \"sph\" }",
                ));
            }
            if let Some(key) = s
                .keys()
                .find(|key| !axes.contains(key) && *key != "variant")
            {
                return Err(err(
                    format!("compare[{i}].{k}.{key}"),
                    s[key].to_string(),
                    "the name of an axis, or variant (\"base\" or \"key=value\" of a one-at-a-time change)",
                ));
            }
            Ok(s.iter().map(|(k, v)| (k.clone(), to_json(v))).collect())
        };
        out.push(Compare {
            name: c
                .name
                .clone()
                .unwrap_or_else(|| format!("comparison {}", i + 1)),
            a: side("a", &c.a)?,
            b: side("b", &c.b)?,
        });
    }
    Ok(out)
}

/// The plots' axes: each the name of an axis, or `variant` where the study has one-at-a-time
/// changes (`variants`).
fn plots(doc: PlotsDoc, axes: &[String], variants: bool, file: &str) -> Result<Plots, StudyError> {
    let err = |field: &str, value: String, allowed: &str| StudyError {
        file: file.to_string(),
        field: format!("plots.{field}"),
        value,
        allowed: allowed.to_string(),
    };
    let one = |s: &str| axes.iter().any(|a| a == s) || (s == "variant" && variants);
    let axis = |k: &str, s: String| -> Result<String, StudyError> {
        // A heat map's side may join axes with '+': its rows are their values' combinations.
        if one(&s) || (k == "heatmap" && s.contains('+') && s.split('+').all(one)) {
            Ok(s)
        } else {
            Err(err(
                k,
                format!("{s:?}"),
                if variants {
                    "the name of an axis, or variant (the base and each one-at-a-time change)"
                } else {
                    "the name of an axis"
                },
            ))
        }
    };
    Ok(Plots {
        survival_by: match doc.survival_by {
            Some(s) => Some(axis("survival_by", s)?),
            None => axes.first().cloned(),
        },
        heatmap: match doc.heatmap {
            Some((x, y)) => Some((axis("heatmap", x)?, axis("heatmap", y)?)),
            None => (axes.len() >= 2).then(|| (axes[0].clone(), axes[1].clone())),
        },
        heatmap_value: match doc.heatmap_value.as_deref() {
            None => "stable_fraction".into(),
            Some(s @ ("stable_fraction" | "median_onset" | "both")) => s.into(),
            Some(s) => {
                return Err(err(
                    "heatmap_value",
                    format!("{s:?}"),
                    "stable_fraction, median_onset or both",
                ))
            }
        },
    })
}

/// A member's configuration: the study's keys through the one resolver, then its seed (the
/// mesh's or the jitter's). Every key must take effect: D only on repulsive walls, and more
/// than one seed only on a seeded layout.
fn member_config(
    base: RunConfig,
    keys: &[Override],
    seed: u64,
    seeded: bool,
) -> Result<RunConfig, SetupError> {
    let r = resolve(base, keys)?;
    if r.unused.contains(&"wall_d") {
        return Err(unused_error("wall_d", keys));
    }
    if r.unused.contains(&"seed") && seeded {
        return Err(SetupError {
            field: "study.seeds".into(),
            value: (seed + 1).to_string(),
            allowed: "1 on the lattice, which has no seed: use layout = \"jittered\" with a small jitter, or the mesh".into(),
        });
    }
    Ok(r.config)
}

/// A study file as written, read by serde: every table's keys are the fields below (unknown
/// ones refused), the open tables (`[base]`, `[axes]`, `[one_at_a_time]`, `[[exclude]]`) keep
/// their keys in the file's order for [`StudyDoc::validate`] and the resolver.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyDoc {
    pub study: MetaDoc,
    pub base: toml::Table,
    pub axes: toml::Table,
    pub one_at_a_time: toml::Table,
    pub exclude: Vec<toml::Table>,
    /// `[drift]`: the criterion's own fields over the base scene's defaults.
    pub drift: DriftChanges,
    pub compare: Vec<CompareDoc>,
    pub plots: PlotsDoc,
}

/// `[study]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MetaDoc {
    pub name: String,
    pub description: String,
    pub stage: String,
    pub reproduction: Option<String>,
    pub horizon_s: Option<f64>,
    pub sample_interval_s: Option<f64>,
    pub record_interval_s: Option<f64>,
    pub seeds: Option<u64>,
    pub stop_on_drift: bool,
}

/// One `[[compare]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CompareDoc {
    pub name: Option<String>,
    pub a: toml::Table,
    pub b: toml::Table,
}

/// `[plots]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlotsDoc {
    pub survival_by: Option<String>,
    pub heatmap: Option<(String, String)>,
    pub heatmap_value: Option<String>,
}

/// The ranges of `[study]`'s fields, as a refusal states them: one place for the check's
/// message and for what a value of the wrong type is told.
const NAME_ALLOWED: &str = "a non-empty name of letters, digits, - and _";
const HORIZON_ALLOWED: &str = "0 < horizon_s <= 10000 s";
const SAMPLE_ALLOWED: &str = "0 < sample_interval_s <= horizon_s";
const RECORD_ALLOWED: &str = "a whole multiple of sample_interval_s, at most horizon_s";
const SEEDS_ALLOWED: &str = "an integer, 1 <= seeds <= 10000";

/// What a field of the file allows, as its refusal says it (for a value of the wrong type and
/// for an unknown key, by the path serde reports).
fn allowed_at(path: &str) -> String {
    let last = path.rsplit('.').next().unwrap_or(path);
    match path {
        "" => "one of [study], [base], [axes], [one_at_a_time], [[exclude]], [drift], [[compare]], [plots]".into(),
        "study" | "base" | "axes" | "one_at_a_time" | "drift" | "plots" => "a table".into(),
        "exclude" => "an array of tables ([[exclude]])".into(),
        "compare" => "an array of tables ([[compare]]) with name, a and b".into(),
        "study.name" => format!("a string: {NAME_ALLOWED}"),
        "study.horizon_s" => format!("a number, {HORIZON_ALLOWED}"),
        "study.sample_interval_s" => format!("a number, {SAMPLE_ALLOWED}"),
        "study.record_interval_s" => format!("a number, {RECORD_ALLOWED}"),
        "study.seeds" => SEEDS_ALLOWED.into(),
        "study.stop_on_drift" => "true or false".into(),
        p if p.starts_with("study.") => "a string".into(),
        "plots.survival_by" => "the name of an axis".into(),
        "plots.heatmap" => "two axis names (a side may join axes with +)".into(),
        "plots.heatmap_value" => "stable_fraction, median_onset or both".into(),
        p if p.starts_with("compare[") && last == "name" => "a string".into(),
        p if p.starts_with("compare[") && (last == "a" || last == "b") => {
            "a non-empty table of axis values, e.g. { scheme = \"sph\" }".into()
        }
        p if p.starts_with("exclude[") => "a table of axis values".into(),
        _ => "a value of the field's type".into(),
    }
}

impl MetaDoc {
    const FIELDS: [&'static str; 9] = [
        "name",
        "description",
        "stage",
        "reproduction",
        "horizon_s",
        "sample_interval_s",
        "record_interval_s",
        "seeds",
        "stop_on_drift",
    ];
}

/// The value at a serde path (`study.seeds`, `compare[0].name`) of the parsed file, as written.
fn value_at(doc: &toml::Table, path: &str) -> Option<String> {
    let mut at: Option<&toml::Value> = None;
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, index) = match part.split_once('[') {
            Some((k, i)) => (k, i.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let table = match at {
            None => Some(doc),
            Some(toml::Value::Table(t)) => Some(t),
            _ => None,
        }?;
        at = table.get(key);
        if let Some(i) = index {
            at = at.and_then(|v| v.as_array()).and_then(|a| a.get(i));
        }
    }
    at.map(|v| v.to_string())
}

impl StudyDoc {
    /// Read the parsed TOML of `file` into its schema; a refusal names the field (its path in
    /// the file), the value as written and what the field allows.
    pub fn from_table(doc: toml::Table, file: &str) -> Result<StudyDoc, StudyError> {
        let value = toml::Value::Table(doc.clone());
        serde_path_to_error::deserialize(value).map_err(|e| {
            let mut path = e.path().to_string();
            let message = e.inner().to_string();
            // An unknown key: serde names it in the message; the path is its table's.
            let unknown = message
                .strip_prefix("unknown field `")
                .and_then(|m| m.split_once('`'))
                .map(|(k, _)| k.to_string());
            if let Some(k) = &unknown {
                if !path.ends_with(k.as_str()) {
                    path = match path.as_str() {
                        "." | "" => k.clone(),
                        p => format!("{p}.{k}"),
                    };
                }
            }
            let path = path.trim_start_matches('.').to_string();
            let allowed = match &unknown {
                None => allowed_at(&path),
                // An unknown key: what its table allows.
                Some(_) => match path.rsplit_once('.').map_or("", |(t, _)| t) {
                    "" => allowed_at(""),
                    "study" => format!("a known key: {}", MetaDoc::FIELDS.join(", ")),
                    "plots" => "survival_by, heatmap or heatmap_value".into(),
                    "drift" if unknown.as_deref() == Some("decaying") => {
                        "not a study's to set: it follows the base's scene".into()
                    }
                    "drift" => format!(
                        "a field of the drift criterion ({})",
                        DriftCriterion::FIELDS.join(", ")
                    ),
                    t if t.starts_with("compare[") => "name, a or b".into(),
                    _ => "a known key".into(),
                },
            };
            StudyError {
                file: file.to_string(),
                value: value_at(&doc, &path).unwrap_or_else(|| {
                    if unknown.is_some() {
                        "(table)".into()
                    } else {
                        "(as given)".into()
                    }
                }),
                field: path,
                allowed: format!("{allowed} ({message})"),
            }
        })
    }
}

impl Study {
    /// The study as `study.json` keeps it: the definition, and each member by its entry only
    /// (the records carry the configurations; a thousand members' configurations would be a
    /// megabyte of repeats of the base).
    pub fn entries(&self) -> Study<MemberEntry> {
        // Field for field the same study: an entry is its member's written form without the
        // configuration, which the entry's reading skips.
        let written = serde_json::to_value(self).expect("a study serializes");
        serde_json::from_value(written).expect("a study's written form reads as its entries")
    }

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
        let parsed = StudyDoc::from_table(doc, file)?;
        let StudyDoc {
            study: meta,
            base,
            axes: axes_doc,
            one_at_a_time: one_doc,
            exclude: exclude_doc,
            drift: drift_doc,
            compare: compare_doc,
            plots: plots_doc,
        } = parsed;
        let name = meta.name;
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(err("study.name", format!("{name:?}"), NAME_ALLOWED).into());
        }
        let named = meta.reproduction.unwrap_or_else(|| "fig3".into());
        let (start, run) = Reproduction::starting(&named)
            .ok_or_else(|| err("study.reproduction", named.clone(), STARTING_NAMES))?;
        let reproduction = start.which;
        let base_cfg = run.config();
        let horizon_s = meta
            .horizon_s
            .ok_or_else(|| err("study.horizon_s", "(missing)".into(), "required"))?;
        if !(horizon_s.is_finite() && horizon_s > 0.0 && horizon_s <= 1e4) {
            return Err(err("study.horizon_s", horizon_s.to_string(), HORIZON_ALLOWED).into());
        }
        let sample_interval_s = meta.sample_interval_s.unwrap_or(0.1);
        if !(sample_interval_s.is_finite()
            && sample_interval_s > 0.0
            && sample_interval_s <= horizon_s)
        {
            return Err(err(
                "study.sample_interval_s",
                sample_interval_s.to_string(),
                SAMPLE_ALLOWED,
            )
            .into());
        }
        let default_record =
            sample_interval_s * (horizon_s.min(1.0) / sample_interval_s).floor().max(1.0);
        let record_interval_s = meta.record_interval_s.unwrap_or(default_record);
        let ratio = record_interval_s / sample_interval_s;
        if !(record_interval_s.is_finite()
            && ratio >= 1.0 - 1e-9
            && (ratio - ratio.round()).abs() < 1e-9
            && record_interval_s <= horizon_s)
        {
            return Err(err(
                "study.record_interval_s",
                record_interval_s.to_string(),
                RECORD_ALLOWED,
            )
            .into());
        }
        let seeds = meta.seeds.unwrap_or(1);
        if !(1..=10_000).contains(&seeds) {
            return Err(err("study.seeds", seeds.to_string(), SEEDS_ALLOWED).into());
        }
        let stop_on_drift = meta.stop_on_drift;
        let base: BTreeMap<String, Value> =
            base.iter().map(|(k, v)| (k.clone(), to_json(v))).collect();
        let mut axes = Vec::new();
        let mut one_at_a_time = Vec::new();
        for (name, table, list) in [
            ("axes", &axes_doc, &mut axes),
            ("one_at_a_time", &one_doc, &mut one_at_a_time),
        ] {
            for (k, v) in table {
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
        // The seeds are the study's own (`study.seeds`), not a key of the configuration.
        if let Some((section, v)) =
            base.get("seed")
                .map(|v| ("base", v.to_string()))
                .or_else(|| {
                    axes.iter()
                        .chain(&one_at_a_time)
                        .find(|(k, _)| k == "seed")
                        .map(|(_, v)| ("axes", Value::from(v.clone()).to_string()))
                })
        {
            return Err(err(
                &format!("{section}.seed"),
                v,
                "no seed key: study.seeds gives each cell seeds 0, 1, ...",
            )
            .into());
        }
        let all_axes: Vec<(String, Vec<Value>)> =
            axes.iter().chain(&one_at_a_time).cloned().collect();
        let mut exclude: Vec<BTreeMap<String, Value>> = Vec::new();
        for (i, t) in exclude_doc.iter().enumerate() {
            if let Some(k) = t.keys().find(|k| !all_axes.iter().any(|(a, _)| a == *k)) {
                return Err(err(
                    &format!("exclude[{i}].{k}"),
                    t[k].to_string(),
                    "the name of an axis",
                )
                .into());
            }
            exclude.push(t.iter().map(|(k, v)| (k.clone(), to_json(v))).collect());
        }
        // The drift criterion: the defaults of the base's scene, with the file's fields over
        // them.
        let base_scene = base
            .get("scene")
            .and_then(|v| v.as_str())
            .and_then(|k| k.parse::<sph_core::scene::SceneKind>().ok())
            .unwrap_or_default();
        let axes_names: Vec<String> = all_axes.iter().map(|(k, _)| k.clone()).collect();
        let drift = drift_doc.over(DriftCriterion::for_scene(base_scene));
        drift
            .validate()
            .map_err(|e| err(e.field, e.value, e.allowed))?;
        let has_variants = !one_at_a_time.is_empty();
        let mut study = Study {
            name,
            description: meta.description,
            stage: meta.stage,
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
            compare: compares(compare_doc, &axes_names, file)?,
            plots: plots(plots_doc, &axes_names, has_variants, file)?,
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
                let mut keys: Vec<Override> = self
                    .base
                    .iter()
                    .chain(values.iter())
                    .map(|(k, v)| Override::new(k.clone(), v.clone()))
                    .collect();
                keys.push(Override::new("seed", seed));
                let config = member_config(base_cfg, &keys, seed, self.seeds > 1).map_err(|e| {
                    StudyError {
                        file: file.to_string(),
                        field: format!("{} (member {cell}, seed {seed})", e.field),
                        value: e.value,
                        allowed: e.allowed,
                    }
                })?;
                let id = fnv1a(&serde_json::to_string(&super::id::canonical(
                    &config,
                    self.horizon_s,
                    self.sample_interval_s,
                    &self.drift,
                ))?);
                let member = Member {
                    entry: MemberEntry {
                        id,
                        index: members.len(),
                        values: values.clone(),
                        cell: cell.clone(),
                        variant: variant.clone(),
                        seed,
                    },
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
