//! A study directory on disk: `study.json` (the definition and its members),
//! `members/<id>.json` (one record per finished member), `sessions.json` (one entry per
//! invocation of the runner), and the merge of shard directories.

use super::file::{Member, Study};
use crate::records::{write_atomic, Provenance, RunReport};
use anyhow::{anyhow, bail, Context};
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The record format of a member.
pub const MEMBER_SCHEMA: u32 = 1;

/// A member's record, as written to `DIR/members/<id>.json`.
#[derive(Serialize)]
pub struct MemberRecord<'a> {
    pub schema_version: u32,
    /// The build that ran the member (its report carries the same).
    #[serde(flatten)]
    pub provenance: Provenance,
    pub study: &'a str,
    pub definition_hash: &'a str,
    pub member: &'a Member,
    pub stop_on_drift: bool,
    /// "finished" or "error".
    pub status: &'a str,
    pub error: Option<String>,
    pub report: Option<&'a RunReport>,
}

/// One invocation of a study's runner, appended to `DIR/sessions.json`: how long it took and
/// how much of that its members spent in the solver (their runs' own wall time).
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Session {
    /// The build that ran the session (empty in directories written before it was recorded).
    #[serde(default)]
    pub git_commit: String,
    /// Its physics fingerprint (empty in directories written before it was recorded).
    #[serde(default)]
    pub physics: String,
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

pub fn record_session(dir: &Path, s: &Session) -> anyhow::Result<()> {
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
/// `study.json`; refuses directories whose study definitions differ, or whose records come from
/// builds of different physics (fingerprints), before anything is written. Returns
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
    // The records to copy, all of one physics: shards run by builds whose trajectories differ
    // are not one study.
    let mut picked: Vec<(PathBuf, String)> = Vec::new();
    let mut physics: Option<(String, PathBuf)> = None;
    for d in dirs {
        for p in member_files(d) {
            let Ok(rec) = std::fs::read_to_string(&p) else {
                continue;
            };
            let Ok(v) = serde_json::from_str::<Value>(&rec) else {
                continue;
            };
            if v["definition_hash"] != hash.as_str() {
                continue;
            }
            let f = v["physics"].as_str().unwrap_or("none").to_string();
            match &physics {
                None => physics = Some((f, p.clone())),
                Some((first, at)) if *first != f => bail!(
                    "{}: written by a build of other physics (fingerprint {f}) than {} ({first}); rerun the shard with this build, or merge shards of one physics",
                    p.display(),
                    at.display()
                ),
                Some(_) => {}
            }
            picked.push((p, rec));
        }
    }
    let members = out.join("members");
    std::fs::create_dir_all(&members).with_context(|| format!("creating {}", members.display()))?;
    write_atomic(&out.join("study.json"), text.as_bytes())?;
    let runs: Vec<Session> = dirs.iter().flat_map(|d| sessions(d)).collect();
    write_sessions(out, &runs)?;
    let mut n = 0;
    for (p, rec) in picked {
        let target = members.join(p.file_name().expect("a file"));
        if !target.exists() {
            write_atomic(&target, rec.as_bytes())?;
            n += 1;
        }
    }
    Ok(n)
}
