//! The records of a results folder, each replayed: every run record (`*.json`, a reproduction's
//! or a scene's) and every member record of every study directory (`members/<id>.json` or its
//! line of `members.jsonl`), rerun from its own stored configuration for the steps of its replay
//! hash and compared to the bit. A record written before replay hashes existed has its first
//! stored samples checked against a rerun instead, and with `backfill` is given its hash if they
//! agree. What cannot be replayed (a study kept as its summary alone, an aggregate such as the
//! search's table) is listed, not passed over in silence.

use super::dir::{read_records, Source, StudyHeader};
use crate::records::{
    from_json_text, json_form, read_json, read_text, write_text, Provenance, Replay, RunReport,
    REPLAY_STEPS,
};
use crate::run::replay::{check_samples, replay, Kept, SampleDiffers};
use anyhow::Context;
use rayon::prelude::*;
use sph_core::diagnostics::Sample;
use sph_core::RunConfig;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where a record is kept.
#[derive(Clone, Debug, PartialEq)]
pub enum Holder {
    /// A run record's file (its plain name; the compressed form is read where it is the one
    /// there).
    File(PathBuf),
    /// A study member's record, in the study directory `dir`.
    Member {
        dir: PathBuf,
        id: String,
        from: Source,
    },
}

impl std::fmt::Display for Holder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Holder::File(p) => write!(f, "{}", p.display()),
            Holder::Member { from, id, .. } => write!(f, "{from} (member {id})"),
        }
    }
}

/// A record to replay: what it keeps of its run.
#[derive(Clone, Debug)]
pub struct Entry {
    pub holder: Holder,
    /// The run's name.
    pub name: String,
    pub config: RunConfig,
    pub t_end: f64,
    pub replay: Option<Replay>,
    pub samples: Vec<Sample>,
    pub kept: Kept,
}

impl Entry {
    fn of(holder: Holder, r: &RunReport, kept: Kept) -> Entry {
        Entry {
            holder,
            name: r.name.clone(),
            config: r.case.config,
            t_end: r.case.t_end,
            replay: r.replay.clone(),
            samples: r.samples.clone(),
            kept,
        }
    }

    /// The step a run of this record took its replay hash at (unless it was lost before).
    pub fn replay_step(&self) -> u64 {
        REPLAY_STEPS.min((self.t_end / self.config.dt).round() as u64)
    }
}

/// The records under a folder, in a fixed order, and what was found there that has none.
#[derive(Clone, Debug, Default)]
pub struct Found {
    pub entries: Vec<Entry>,
    /// A sentence each for what was not replayed, and why.
    pub not_replayed: Vec<String>,
}

/// Is `dir` a study directory (its definition is there, plain or compressed)?
fn is_study(dir: &Path) -> bool {
    json_form(&dir.join("study.json")).is_file()
}

/// A JSON file's plain name (`a.json` for `a.json.gz`), if it is a JSON file.
fn json_name(p: &Path) -> Option<PathBuf> {
    let name = p.file_name()?.to_str()?;
    if let Some(plain) = name.strip_suffix(".gz") {
        plain.ends_with(".json").then(|| p.with_file_name(plain))
    } else {
        name.ends_with(".json").then(|| p.to_path_buf())
    }
}

/// Every record under `root` (a study directory, or a folder holding run records and study
/// directories at any depth).
pub fn collect(root: &Path) -> anyhow::Result<Found> {
    let mut found = Found::default();
    let mut dirs = vec![root.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        if is_study(&dir) {
            study_records(&dir, &mut found)?;
            continue;
        }
        let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
            .with_context(|| format!("reading {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        names.sort();
        let mut seen = std::collections::BTreeSet::new();
        for p in names {
            if p.is_dir() {
                dirs.push(p);
                continue;
            }
            let Some(plain) = json_name(&p) else {
                continue;
            };
            if !seen.insert(plain.clone()) {
                continue;
            }
            let text = read_text(&plain)?;
            let v: serde_json::Value = serde_json::from_str(&text)
                .with_context(|| format!("{} is not JSON", p.display()))?;
            if v.get("case").and_then(|c| c.get("config")).is_some() && v.get("samples").is_some() {
                let r: RunReport = from_json_text(&text)
                    .with_context(|| format!("{} is not a run record", p.display()))?;
                found
                    .entries
                    .push(Entry::of(Holder::File(plain), &r, Kept::Full));
            } else if v.get("physics").is_some() {
                found.not_replayed.push(format!(
                    "{}: results gathered from runs (no run record of its own to replay)",
                    plain.display()
                ));
            }
        }
    }
    found.entries.sort_by_key(|e| e.holder.to_string());
    found.not_replayed.sort();
    Ok(found)
}

fn study_records(dir: &Path, found: &mut Found) -> anyhow::Result<()> {
    let head: StudyHeader = read_json(&dir.join("study.json"))?;
    let records = read_records(dir, &head.study.definition_hash)?;
    let n = head.study.members.len();
    if records.is_empty() {
        found.not_replayed.push(format!(
            "{}: a study of {n} members kept as its summary, without member records",
            dir.display()
        ));
    }
    let mut errors = 0;
    for (id, f) in records {
        let kept = match f.from {
            Source::File(_) => Kept::Full,
            Source::Line(..) => Kept::Packed,
        };
        match &f.record.report {
            Some(r) => found.entries.push(Entry::of(
                Holder::Member {
                    dir: dir.to_path_buf(),
                    id,
                    from: f.from,
                },
                r,
                kept,
            )),
            None => errors += 1,
        }
    }
    if errors > 0 {
        found.not_replayed.push(format!(
            "{}: {errors} members recorded as errors (refused configurations: no run to replay)",
            dir.display()
        ));
    }
    Ok(())
}

/// What the replay of one record found.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// The replayed state is the recorded one, to the bit.
    Matches,
    /// It is not.
    Differs { recorded: Replay, replayed: Replay },
    /// No replay hash, and its stored samples are what its configuration gives: the hash to
    /// record.
    Backfilled(Replay),
    /// No replay hash, and checked.
    SamplesAgree,
    /// Its stored configuration does not give its stored samples.
    SamplesDiffer(SampleDiffers),
    /// No replay hash (and none sought).
    NoHash,
    /// The replay could not run.
    Failed(String),
}

impl Verdict {
    /// Does the record stand?
    pub fn holds(&self) -> bool {
        matches!(
            self,
            Verdict::Matches | Verdict::Backfilled(_) | Verdict::SamplesAgree
        )
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Verdict::Matches => write!(f, "matches"),
            Verdict::Differs { recorded, replayed } => {
                if recorded.steps != replayed.steps {
                    write!(
                        f,
                        "DIFFERS: recorded to step {}, replayed to step {}",
                        recorded.steps, replayed.steps
                    )
                } else {
                    write!(
                        f,
                        "DIFFERS: the state after {} steps hashes to {}, the record says {}",
                        recorded.steps, replayed.state, recorded.state
                    )
                }
            }
            Verdict::Backfilled(r) => write!(
                f,
                "its first samples replay; replay hash {} after {} steps recorded",
                r.state, r.steps
            ),
            Verdict::SamplesAgree => write!(f, "no replay hash; its first samples replay"),
            Verdict::SamplesDiffer(d) => write!(f, "DIFFERS: {d}"),
            Verdict::NoHash => write!(
                f,
                "NO REPLAY HASH (written before they were recorded: `sphx verify --backfill` checks its samples and records one)"
            ),
            Verdict::Failed(m) => write!(f, "FAILED: {m}"),
        }
    }
}

/// How to treat a record without a replay hash.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Missing {
    /// Say so (a failure).
    Report,
    /// Check its stored samples.
    Check,
    /// Check them and, if they agree, give it its hash.
    Backfill,
}

/// Replay one record.
pub fn check(e: &Entry, missing: Missing) -> Verdict {
    match &e.replay {
        Some(recorded) => match replay(e.config, recorded.steps) {
            Ok(got) if got.steps == recorded.steps && got.state == recorded.state => {
                Verdict::Matches
            }
            Ok(got) => Verdict::Differs {
                recorded: recorded.clone(),
                replayed: got,
            },
            Err(m) => Verdict::Failed(m),
        },
        None if missing == Missing::Report => Verdict::NoHash,
        None => match check_samples(e.config, &e.samples, e.kept, e.replay_step()) {
            Ok(Ok(r)) if missing == Missing::Backfill => Verdict::Backfilled(Replay {
                by: Some(Provenance::current()),
                ..r
            }),
            Ok(Ok(_)) => Verdict::SamplesAgree,
            Ok(Err(d)) => Verdict::SamplesDiffer(d),
            Err(m) => Verdict::Failed(m),
        },
    }
}

/// `k` of `n` indices spread evenly from the first: the fixed sample of `--sample K`.
pub fn spread(n: usize, k: usize) -> Vec<usize> {
    if k >= n {
        return (0..n).collect();
    }
    (0..k).map(|i| i * n / k).collect()
}

/// Replay `entries` on the current rayon pool, calling `done` after each (progress); the
/// verdicts in the entries' order.
pub fn check_all(entries: &[Entry], missing: Missing, done: &(dyn Fn() + Sync)) -> Vec<Verdict> {
    entries
        .par_iter()
        .map(|e| {
            let v = check(e, missing);
            done();
            v
        })
        .collect()
}

/// `replay` set in the JSON object at `path` within the document `v` (the top level, or the
/// member record's `report`).
fn set_replay(v: &mut serde_json::Value, path: &[&str], r: &Replay) -> anyhow::Result<()> {
    let mut at = v;
    for k in path {
        at = at
            .get_mut(*k)
            .ok_or_else(|| anyhow::anyhow!("no `{k}` object to hold the replay hash"))?;
    }
    let obj = at
        .as_object_mut()
        .ok_or_else(|| anyhow::anyhow!("not an object"))?;
    obj.insert("replay".into(), serde_json::to_value(r)?);
    Ok(())
}

/// Write the backfilled hashes into their records, in place and in the form each is kept
/// (a file rewritten with nothing else changed: the records are written sorted and compact,
/// and every number reads back as the f64 written; a study's packed lines rewritten whole, in
/// their form). Returns the number of records written.
pub fn write_backfilled(entries: &[Entry], verdicts: &[Verdict]) -> anyhow::Result<usize> {
    let mut packed: BTreeMap<PathBuf, BTreeMap<String, Replay>> = BTreeMap::new();
    let mut n = 0;
    for (e, v) in entries.iter().zip(verdicts) {
        let Verdict::Backfilled(r) = v else {
            continue;
        };
        let (file, path): (&Path, &[&str]) = match &e.holder {
            Holder::File(p) => (p, &[]),
            Holder::Member {
                from: Source::File(p),
                ..
            } => (p, &["report"]),
            Holder::Member {
                dir,
                id,
                from: Source::Line(..),
            } => {
                packed
                    .entry(dir.clone())
                    .or_default()
                    .insert(id.clone(), r.clone());
                continue;
            }
        };
        let mut doc: serde_json::Value = serde_json::from_str(&read_text(file)?)?;
        set_replay(&mut doc, path, r).with_context(|| format!("{}", file.display()))?;
        write_text(file, &serde_json::to_string(&doc)?)?;
        n += 1;
    }
    for (dir, hashes) in packed {
        let gz = super::pack::packed_path(&dir)
            .is_some_and(|p| p.extension().is_some_and(|x| x == "gz"));
        let mut records: BTreeMap<String, super::MemberRecord> = super::read_packed(&dir)?
            .into_iter()
            .map(|(_, r)| (r.member.id.clone(), r))
            .collect();
        for (id, r) in hashes {
            if let Some(report) = records.get_mut(&id).and_then(|m| m.report.as_mut()) {
                report.replay = Some(r);
                n += 1;
            }
        }
        super::write_packed_as(&dir, &records, gz)?;
    }
    Ok(n)
}
