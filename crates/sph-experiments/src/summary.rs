//! A study's summary, from the member records in a directory (a finished, partial or merged
//! study): per cell of the axes, the fractions stable, stable about a wrong state, drifting and
//! diverged with Wilson intervals, the drift onset as a Kaplan-Meier survival curve (members
//! still stable at the end of their record right-censored) with its median, and error quantiles
//! at chosen times. Written to `DIR/summary.json` and `DIR/index.html`.

use crate::report::{write_atomic, write_json};
use crate::stats::{
    kaplan_meier, quantile, wilson, Interval, KaplanMeier, MedianTime, Observation,
};
use anyhow::Context;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// Confidence level of every interval.
pub const CONFIDENCE: f64 = 0.95;

/// The verdict classes counted per cell.
pub const CLASSES: [&str; 5] = [
    "stable",
    "stable-wrong-state",
    "drifting",
    "diverged",
    "undetermined",
];

#[derive(Clone, Debug, Serialize)]
pub struct ErrorQuantiles {
    pub t: f64,
    /// Members whose record reaches t.
    pub n: usize,
    pub q10: Option<f64>,
    pub median: Option<f64>,
    pub q90: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    pub cell: String,
    pub values: Value,
    /// Members of the cell in the study, and those with a record.
    pub members: usize,
    pub recorded: usize,
    /// Members per verdict class, and those that ended in an error.
    pub counts: BTreeMap<String, usize>,
    pub errors: usize,
    /// Fraction of the judged members (all but undetermined and errors) in each class.
    pub fractions: BTreeMap<String, Interval>,
    /// Fraction accurate once developed (of the members whose accuracy was measured).
    pub accurate: Interval,
    /// Drift onset (or divergence, if no drift came first) as a survival curve.
    pub onset: KaplanMeier,
    pub median_onset: MedianTime,
    pub linf: Vec<ErrorQuantiles>,
    /// Members' wall time: total and mean (s).
    pub wall_s: f64,
    pub mean_wall_s: f64,
    pub member_ids: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub study: String,
    pub definition_hash: String,
    pub horizon_s: f64,
    pub members: usize,
    pub recorded: usize,
    pub cells: Vec<Cell>,
    /// Members per hour of one thread (the members' own wall times).
    pub members_per_thread_hour: f64,
}

/// Read `dir/study.json` and the member records; write `summary.json` and `index.html`.
pub fn summarize(dir: &Path) -> anyhow::Result<Summary> {
    let head: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("study.json"))
            .with_context(|| format!("reading {}", dir.join("study.json").display()))?,
    )
    .context("study.json is not JSON")?;
    let study = &head["study"];
    let hash = study["definition_hash"].as_str().unwrap_or("").to_string();
    let horizon = study["horizon_s"].as_f64().unwrap_or(f64::NAN);
    let interval = study["sample_interval_s"].as_f64().unwrap_or(0.1);
    let mut records: BTreeMap<String, Value> = BTreeMap::new();
    if let Ok(entries) = std::fs::read_dir(dir.join("members")) {
        let mut paths: Vec<_> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            if p.extension().and_then(|e| e.to_str()) != Some("json") {
                continue;
            }
            let Ok(text) = std::fs::read_to_string(&p) else {
                continue;
            };
            let Ok(v) = serde_json::from_str::<Value>(&text) else {
                continue;
            };
            if v["definition_hash"] == hash.as_str() {
                if let Some(id) = v["member"]["id"].as_str() {
                    records.insert(id.to_string(), v);
                }
            }
        }
    }
    let members = study["members"].as_array().cloned().unwrap_or_default();
    let mut order: Vec<String> = Vec::new();
    let mut by_cell: BTreeMap<String, Vec<&Value>> = BTreeMap::new();
    for m in &members {
        let c = m["cell"].as_str().unwrap_or("").to_string();
        if !by_cell.contains_key(&c) {
            order.push(c.clone());
        }
        by_cell.entry(c).or_default().push(m);
    }
    let mut quantile_times = vec![1.0, 10.0, 30.0];
    quantile_times.retain(|&t| t < horizon - 1e-9);
    quantile_times.push(horizon);
    let (mut total_wall, mut finished) = (0.0, 0usize);
    let mut cells = Vec::new();
    for c in &order {
        let ms = &by_cell[c];
        let recs: Vec<&Value> = ms
            .iter()
            .filter_map(|m| m["id"].as_str().and_then(|id| records.get(id)))
            .collect();
        let mut counts: BTreeMap<String, usize> =
            CLASSES.iter().map(|k| (k.to_string(), 0)).collect();
        let mut errors = 0;
        let (mut acc_yes, mut acc_n) = (0, 0);
        let mut obs = Vec::new();
        let mut wall = 0.0;
        for r in &recs {
            if r["status"] != "finished" {
                errors += 1;
                continue;
            }
            let d = &r["report"]["drift"];
            let status = d["status"].as_str().unwrap_or("undetermined");
            *counts.entry(status.to_string()).or_insert(0) += 1;
            if let Some(a) = d["accuracy"]["accurate"].as_bool() {
                acc_n += 1;
                acc_yes += usize::from(a);
            }
            let w = r["report"]["perf"]["wall_s"].as_f64().unwrap_or(0.0);
            wall += w;
            total_wall += w;
            finished += 1;
            // The onset: the drift's, else the divergence's; censored at the record's end.
            let onset = d["onset_s"].as_f64().or(d["divergence"]["t"].as_f64());
            match (status, onset) {
                ("undetermined", _) => {}
                (_, Some(t)) => obs.push(Observation { t, event: true }),
                (_, None) => obs.push(Observation {
                    t: d["assessed_until_s"].as_f64().unwrap_or(horizon),
                    event: false,
                }),
            }
        }
        let judged: usize = counts
            .iter()
            .filter(|(k, _)| k.as_str() != "undetermined")
            .map(|(_, v)| v)
            .sum();
        let fractions = CLASSES[..4]
            .iter()
            .map(|k| (k.to_string(), wilson(counts[*k], judged, CONFIDENCE)))
            .collect();
        let km = kaplan_meier(&obs, CONFIDENCE);
        let linf = quantile_times
            .iter()
            .map(|&t| {
                let v: Vec<f64> = recs
                    .iter()
                    .filter_map(|r| {
                        // The sample nearest t, within half a sample interval (a member's
                        // samples fall on its own step grid).
                        r["report"]["samples"].as_array().and_then(|s| {
                            s.iter()
                                .filter_map(|x| Some((x["t"].as_f64()?, x)))
                                .filter(|(u, _)| (u - t).abs() <= 0.5 * interval + 1e-12)
                                .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
                                .map(|(_, x)| x["linf_rel"].as_f64().unwrap_or(f64::NAN))
                        })
                    })
                    .collect();
                ErrorQuantiles {
                    t,
                    n: v.len(),
                    q10: quantile(&v, 0.1),
                    median: quantile(&v, 0.5),
                    q90: quantile(&v, 0.9),
                }
            })
            .collect();
        let n_rec = recs.len();
        cells.push(Cell {
            cell: c.clone(),
            values: ms[0]["values"].clone(),
            members: ms.len(),
            recorded: n_rec,
            counts,
            errors,
            fractions,
            accurate: wilson(acc_yes, acc_n, CONFIDENCE),
            median_onset: km.median(),
            onset: km,
            linf,
            wall_s: wall,
            mean_wall_s: wall / (n_rec - errors).max(1) as f64,
            member_ids: ms
                .iter()
                .filter_map(|m| m["id"].as_str().map(str::to_string))
                .collect(),
        });
    }
    let summary = Summary {
        study: study["name"].as_str().unwrap_or("").to_string(),
        definition_hash: hash,
        horizon_s: horizon,
        members: members.len(),
        recorded: records.len(),
        cells,
        members_per_thread_hour: if total_wall > 0.0 {
            finished as f64 * 3600.0 / total_wall
        } else {
            f64::NAN
        },
    };
    write_json(&dir.join("summary.json"), &summary)?;
    write_atomic(&dir.join("index.html"), page(&head, &summary).as_bytes())?;
    Ok(summary)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn interval(i: &Interval) -> String {
    if i.estimate.is_nan() {
        "—".into()
    } else {
        format!(
            "{:.0} % [{:.0}, {:.0}]",
            100.0 * i.estimate,
            100.0 * i.low,
            100.0 * i.high
        )
    }
}

fn time(t: Option<f64>) -> String {
    t.map_or("—".into(), |t| format!("{t:.1}"))
}

/// The self-contained page: the definition, the table of cells, links to every record.
fn page(head: &Value, s: &Summary) -> String {
    let study = &head["study"];
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>study {0}</title>\n<style>body{{font-family:sans-serif;max-width:80em;margin:2em auto;padding:0 1em}}table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:.2em .5em;text-align:right}}th{{background:#eee}}pre{{background:#f6f6f6;padding:.5em}}</style></head><body>\n<h1>Study {0}</h1>\n<p>{1}</p>\n",
        esc(&s.study),
        esc(study["description"].as_str().unwrap_or(""))
    );
    h += &format!(
        "<p>Stage: {}. {} of {} members recorded; horizon {} s; sphx {} at commit <code>{}</code>; definition hash <code>{}</code>. {:.0} members per thread-hour.</p>\n",
        esc(study["stage"].as_str().unwrap_or("—")),
        s.recorded,
        s.members,
        s.horizon_s,
        esc(head["crate_version"].as_str().unwrap_or("")),
        esc(head["git_commit"].as_str().unwrap_or("")),
        esc(&s.definition_hash),
        s.members_per_thread_hour
    );
    let def = serde_json::json!({
        "reproduction": study["reproduction"],
        "base": study["base"],
        "axes": study["axes"],
        "exclude": study["exclude"],
        "seeds": study["seeds"],
        "sample_interval_s": study["sample_interval_s"],
        "drift": study["drift"],
    });
    h += &format!(
        "<h2>Definition</h2>\n<pre>{}</pre>\n",
        esc(&serde_json::to_string_pretty(&def).unwrap_or_default())
    );
    h += "<h2>Cells</h2>\n<p>Fractions of the judged members with 95 % Wilson intervals; the onset is the drift's, or the divergence's when no drift came first, with members still stable right-censored (Kaplan-Meier median and its 95 % interval; — where not reached).</p>\n<table><tr><th>cell</th><th>members</th><th>stable</th><th>stable, wrong state</th><th>drifting</th><th>diverged</th><th>undetermined / error</th><th>accurate</th><th>median onset (s)</th><th>L-inf median at 1 s</th><th>at the end</th><th>mean wall time</th><th>records</th></tr>\n";
    for c in &s.cells {
        let pct = |v: Option<f64>| v.map_or("—".into(), |v| format!("{:.2} %", 100.0 * v));
        let links: Vec<String> = c
            .member_ids
            .iter()
            .map(|id| format!("<a href=\"members/{0}.json\">{0}</a>", esc(id)))
            .collect();
        h += &format!(
            "<tr><td style=\"text-align:left\">{}</td><td>{} / {}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} / {}</td><td>{}</td><td>{} [{}, {}]</td><td>{}</td><td>{}</td><td>{:.0} s</td><td style=\"text-align:left\">{}</td></tr>\n",
            esc(&c.cell),
            c.recorded,
            c.members,
            interval(&c.fractions["stable"]),
            interval(&c.fractions["stable-wrong-state"]),
            interval(&c.fractions["drifting"]),
            interval(&c.fractions["diverged"]),
            c.counts["undetermined"],
            c.errors,
            interval(&c.accurate),
            time(c.median_onset.estimate),
            time(c.median_onset.low),
            time(c.median_onset.high),
            pct(c.linf.first().and_then(|q| q.median)),
            pct(c.linf.last().and_then(|q| q.median)),
            c.mean_wall_s,
            links.join(" ")
        );
    }
    h += "</table>\n</body></html>\n";
    h
}
