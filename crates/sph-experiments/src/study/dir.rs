//! A study directory on disk: `study.json` (the definition and its members),
//! `members/<id>.json` (one record per finished member), `members.jsonl` (the records in
//! compact form, one line each: [`super::pack`]), `sessions.json` (one entry per invocation
//! of the runner), and the merge of shard directories.

use super::file::{MemberEntry, Study};
use super::pack::{read_packed, write_packed};
use crate::records::{from_json_text, write_atomic, Provenance, RunReport};
use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};
use sph_core::diagnostics::Sample;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use super::record::{MemberRecord, MEMBER_SCHEMA};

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
    let Ok(text) = std::fs::read_to_string(dir.join("sessions.json")) else {
        return Vec::new();
    };
    from_json_text::<SessionsFile>(&text)
        .map(|f| f.sessions)
        .or_else(|_| from_json_text::<Vec<Session>>(&text))
        .unwrap_or_default()
}

/// `DIR/sessions.json`: the sessions, under the provenance of the build writing the file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SessionsFile {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub sessions: Vec<Session>,
}

fn write_sessions(dir: &Path, sessions: &[Session]) -> anyhow::Result<()> {
    let file = SessionsFile {
        schema_version: MEMBER_SCHEMA,
        provenance: Provenance::current(),
        sessions: sessions.to_vec(),
    };
    write_atomic(
        &dir.join("sessions.json"),
        serde_json::to_string_pretty(&file)?.as_bytes(),
    )?;
    Ok(())
}

/// Write `DIR/sessions.json` as the sessions `earlier` (those recorded before this one began)
/// and `s`. A study writes it after each member with the session so far, so that one killed
/// midway keeps the time of the members it finished, and once more at the end.
pub fn record_session(dir: &Path, earlier: &[Session], s: &Session) -> anyhow::Result<()> {
    let mut all = earlier.to_vec();
    all.push(s.clone());
    write_sessions(dir, &all)
}

/// A member's report as its record keeps it: every `every`-th sample of the sampling grid (the
/// samples fall on the time step nearest each multiple of `interval`) and the last one, each
/// with the largest L-inf error since the one before (every sample of a member stopped on its
/// drift); its verdict judged on them.
pub fn thin(r: &RunReport, interval: f64, every: u64) -> RunReport {
    let n = r.samples.len();
    let mut out = r.clone();
    out.samples = Vec::new();
    // The largest L-inf error since the previous kept sample, kept with the next.
    let mut worst = f64::NEG_INFINITY;
    for (i, s) in r.samples.iter().enumerate() {
        worst = if s.linf_rel.is_nan() {
            f64::NAN
        } else {
            worst.max(s.linf_rel)
        };
        // A member stopped on its drift keeps every sample: its record's verdict is then
        // the one that stopped it.
        let kept = r.outcome == crate::records::Outcome::StoppedOnDrift
            || ((s.t / interval).round() as u64).is_multiple_of(every.max(1))
            || i + 1 == n;
        if kept {
            out.samples.push(Sample {
                linf_max: Some(worst),
                ..*s
            });
            worst = f64::NEG_INFINITY;
        }
    }
    // The verdict of the record as kept: judged again from these samples, so that a
    // record's verdict is always that of its own samples.
    crate::run::rejudge(&mut out);
    out
}

/// `DIR/study.json`: the definition and its members' entries, without their configurations
/// (each record carries its own) or records. A file written with the configurations reads as
/// well: they are skipped.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StudyHeader {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub study: Study<MemberEntry>,
}

impl StudyHeader {
    pub fn of(study: &Study) -> Self {
        StudyHeader {
            schema_version: MEMBER_SCHEMA,
            provenance: Provenance::current(),
            study: study.entries(),
        }
    }
}

/// Give the study directory `dir` the presentation of the study file `file` (its description,
/// stage, comparisons and plots), keeping what its records were run under: the members (by
/// id, in order), the horizon, the sampling, the drift criterion and the definition hash the
/// records carry. `study.json` is rewritten with its provenance unchanged. Refused, naming
/// the first part that differs, if the file defines other members.
pub fn restyle(dir: &Path, file: &Path) -> anyhow::Result<()> {
    let path = dir.join("study.json");
    let mut head: StudyHeader = crate::records::read_json(&path)?;
    let new = Study::load(file)?;
    let old = &head.study;
    let json = |c: &sph_core::diagnostics::DriftCriterion| serde_json::to_string(c).ok();
    let differs = [
        ("name", old.name != new.name),
        ("reproduction", old.reproduction != new.reproduction),
        ("horizon_s", old.horizon_s != new.horizon_s),
        (
            "sample_interval_s",
            old.sample_interval_s != new.sample_interval_s,
        ),
        (
            "record_interval_s",
            old.record_interval_s != new.record_interval_s,
        ),
        ("seeds", old.seeds != new.seeds),
        ("stop_on_drift", old.stop_on_drift != new.stop_on_drift),
        ("drift", json(&old.drift) != json(&new.drift)),
        (
            "members",
            old.members
                .iter()
                .map(|m| &m.id)
                .ne(new.members.iter().map(|m| &m.id)),
        ),
    ]
    .into_iter()
    .find(|(_, d)| *d);
    if let Some((field, _)) = differs {
        return Err(sph_core::ConfigError {
            field: "study",
            value: format!(
                "{} (its {field} differs from {})",
                file.display(),
                path.display()
            ),
            allowed: "a study file with the same members, horizon, sampling and drift criterion as the directory's study.json",
        }
        .into());
    }
    head.study.description = new.description;
    head.study.stage = new.stage;
    head.study.compare = new.compare;
    head.study.plots = new.plots;
    crate::records::write_json(&path, &head)?;
    Ok(())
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

/// Where a member's record was read from: its file, or a line (from 1) of `members.jsonl`.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    File(PathBuf),
    Line(PathBuf, usize),
}

impl std::fmt::Display for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::File(p) => write!(f, "{}", p.display()),
            Source::Line(p, n) => write!(f, "{}:{n}", p.display()),
        }
    }
}

/// A member's record and where it was read from.
#[derive(Clone, Debug)]
pub struct Found {
    pub record: MemberRecord,
    pub from: Source,
}

/// Does `dir` hold member records in either form (`members/` or `members.jsonl`)?
pub fn has_records(dir: &Path) -> bool {
    dir.join("members").is_dir() || super::pack::packed_path(dir).is_some()
}

/// The member records of definition `hash` in `dir`, by member id: each `members/<id>.json`
/// that reads, and for the other ids their line of `members.jsonl`, so that a full record
/// takes precedence over the packed one of the same member. A record file that does not read
/// (cut short by a kill) is passed over, left to `--resume`; a line of `members.jsonl` that
/// does not read is an error naming the file and the line ([`read_packed`]). Records of
/// another definition are left out.
pub fn read_records(dir: &Path, hash: &str) -> anyhow::Result<BTreeMap<String, Found>> {
    let mut found = BTreeMap::new();
    for p in member_files(dir) {
        let Ok(text) = std::fs::read_to_string(&p) else {
            continue;
        };
        let Ok(record) = from_json_text::<MemberRecord>(&text) else {
            continue;
        };
        if record.definition_hash == hash {
            found.insert(
                record.member.id.clone(),
                Found {
                    record,
                    from: Source::File(p),
                },
            );
        }
    }
    let path = super::pack::packed_path(dir).unwrap_or_default();
    for (line, record) in read_packed(dir)? {
        if record.definition_hash == hash && !found.contains_key(&record.member.id) {
            found.insert(
                record.member.id.clone(),
                Found {
                    record,
                    from: Source::Line(path.clone(), line),
                },
            );
        }
    }
    Ok(found)
}

/// The physics a record is of: its fingerprint ("none" for records written before it was
/// recorded), or this build's where its replay hash replays on this build (the fingerprint
/// changes with the golden states; the replay shows the record's own path).
fn fingerprint(r: &MemberRecord) -> String {
    let current = Provenance::current().physics;
    match r.provenance.physics.as_ref() {
        p if p == current => p.to_string(),
        _ if r.report.as_ref().and_then(crate::run::replay::replays_here) == Some(true) => {
            current.to_string()
        }
        "" => "none".to_string(),
        p => p.to_string(),
    }
}

/// What a merge did: the study's members, those the merged directory holds a record of, and
/// how many of those records are new to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Merged {
    pub members: usize,
    pub recorded: usize,
    pub new: usize,
}

impl Merged {
    /// Some member of the study has no record in the merged directory.
    pub fn partial(&self) -> bool {
        self.recorded < self.members
    }
}

/// How many ids of a refusal are named before "and N more".
const NAMED_IDS: usize = 3;

/// Merge the member records of shard directories of one study into `out`, with its
/// `study.json`: each full record copied into `out/members/`, and every record of `out`
/// afterwards packed into `out/members.jsonl` (a shard may hold its records in either form).
/// A record `out` holds already stays. Refuses, before anything is written, directories whose
/// study definitions differ or whose records come from builds of different physics
/// (fingerprints); and unless `partial`, a merge that leaves some member of the study without
/// a record, or that finds a member recorded in two of `dirs` (with `partial`, the first
/// directory's record is kept).
pub fn merge(dirs: &[PathBuf], out: &Path, partial: bool) -> anyhow::Result<Merged> {
    if dirs.is_empty() {
        bail!("merge: no directories given");
    }
    let mut head: Option<(StudyHeader, String)> = None;
    for d in dirs {
        let path = d.join("study.json");
        let text = crate::records::read_text(&path)?;
        let study: StudyHeader = from_json_text(&text)
            .with_context(|| format!("{} is not a study definition", path.display()))?;
        let hash = &study.study.definition_hash;
        match &head {
            None => head = Some((study, text)),
            Some((h, _)) if h.study.definition_hash != *hash => bail!(
                "{}: another study definition (hash {hash}, the first directory's is {}); shards of one study share it",
                d.display(),
                h.study.definition_hash
            ),
            Some(_) => {}
        }
    }
    let (study, text) = head.expect("one directory at least");
    let hash = study.study.definition_hash.clone();
    // The records to copy, all of one physics: shards run by builds whose trajectories differ
    // are not one study.
    let mut picked: BTreeMap<String, Found> = BTreeMap::new();
    // The directories (by their place in `dirs`) that record each member.
    let mut found_in: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    let mut physics: Option<(String, Source)> = None;
    for (k, d) in dirs.iter().enumerate() {
        for (id, f) in read_records(d, &hash)? {
            let fp = fingerprint(&f.record);
            match &physics {
                None => physics = Some((fp, f.from.clone())),
                Some((first, at)) if *first != fp => bail!(
                    "{}: written by a build of other physics (fingerprint {fp}) than {at} ({first}); rerun the shard with this build, or merge shards of one physics",
                    f.from
                ),
                Some(_) => {}
            }
            found_in.entry(id.clone()).or_default().push(k);
            picked.entry(id).or_insert(f);
        }
    }
    let held = read_records(out, &hash)?;
    if !partial {
        coverage(dirs, out, &study.study.members, &found_in, &held)?;
    }
    // The full records' text as written, to copy byte for byte.
    let mut copies: Vec<(PathBuf, String)> = Vec::new();
    let mut n = 0;
    for (id, f) in &picked {
        if held.contains_key(id) {
            continue;
        }
        match &f.from {
            Source::File(p) => {
                let target = out.join("members").join(p.file_name().expect("a file"));
                if !target.exists() {
                    let rec = std::fs::read_to_string(p)
                        .with_context(|| format!("reading {}", p.display()))?;
                    copies.push((target, rec));
                    n += 1;
                }
            }
            Source::Line(..) => n += 1,
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    crate::records::write_text(&out.join("study.json"), &text)?;
    let runs: Vec<Session> = dirs.iter().flat_map(|d| sessions(d)).collect();
    write_sessions(out, &runs)?;
    if !copies.is_empty() {
        let members = out.join("members");
        std::fs::create_dir_all(&members)
            .with_context(|| format!("creating {}", members.display()))?;
    }
    for (target, rec) in copies {
        write_atomic(&target, rec.as_bytes())?;
    }
    let mut all: BTreeMap<String, MemberRecord> =
        picked.into_iter().map(|(id, f)| (id, f.record)).collect();
    all.extend(held.into_iter().map(|(id, f)| (id, f.record)));
    write_packed(out, &all)?;
    let members = &study.study.members;
    Ok(Merged {
        members: members.len(),
        recorded: members.iter().filter(|m| all.contains_key(&m.id)).count(),
        new: n,
    })
}

/// Does the merge of `dirs` into `out` record every member of the study once? Refused,
/// naming what is wrong, if some member has a record in none of `dirs` nor in `out` (with the
/// shards that look missing, where the directories' sessions name their shards), or if some
/// member is recorded in two of `dirs` (with the first two directories that share members).
fn coverage(
    dirs: &[PathBuf],
    out: &Path,
    members: &[MemberEntry],
    found_in: &BTreeMap<String, Vec<usize>>,
    held: &BTreeMap<String, Found>,
) -> Result<(), sph_core::ConfigError> {
    let mut wrong = Vec::new();
    let missing: Vec<&MemberEntry> = members
        .iter()
        .filter(|m| !found_in.contains_key(&m.id) && !held.contains_key(&m.id))
        .collect();
    if !missing.is_empty() {
        let mut ids: Vec<&str> = missing
            .iter()
            .take(NAMED_IDS)
            .map(|m| m.id.as_str())
            .collect();
        let more = format!("and {} more", missing.len().saturating_sub(NAMED_IDS));
        if missing.len() > NAMED_IDS {
            ids.push(&more);
        }
        let mut said = format!(
            "{} of the study's {} members have no record in them{}: {}",
            missing.len(),
            members.len(),
            if held.is_empty() {
                String::new()
            } else {
                format!(" nor in {}", out.display())
            },
            ids.join(", ")
        );
        let ran: Vec<(usize, usize)> = dirs
            .iter()
            .flat_map(|d| sessions(d))
            .filter_map(|s| parse_shard(s.shard.as_deref()?).ok())
            .collect();
        if let Some(shards) = missing_shards(&missing, &ran) {
            said.push_str(&format!("; {shards}"));
        }
        wrong.push(said);
    }
    // Members recorded in more than one directory, by the first pair of directories that
    // share them.
    let mut pairs: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    for ks in found_in.values() {
        if ks.len() > 1 {
            *pairs.entry((ks[0], ks[1])).or_insert(0) += 1;
        }
    }
    if let Some((&(a, b), &n)) = pairs.iter().next() {
        let twice: usize = pairs.values().sum();
        let same = std::fs::canonicalize(&dirs[a]).ok() == std::fs::canonicalize(&dirs[b]).ok();
        let mut said = format!(
            "{n} members are recorded in both {} and {}{}",
            dirs[a].display(),
            dirs[b].display(),
            if same {
                " (one directory given twice)"
            } else {
                ""
            }
        );
        if twice > n {
            said.push_str(&format!(
                " ({twice} members in all are recorded in more than one directory)"
            ));
        }
        wrong.push(said);
    }
    if wrong.is_empty() {
        return Ok(());
    }
    let given: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    Err(sph_core::ConfigError {
        field: "dirs",
        value: format!("{} ({})", given.join(" "), wrong.join("; ")),
        allowed: "directories that record each member of the study once (every shard of one --shard K/N, each once), or --partial to merge them anyway (a member recorded twice keeps the first directory's record)",
    })
}

/// `K/N` as `--shard` takes it and a session records it: 1 <= K <= N.
pub fn parse_shard(s: &str) -> Result<(usize, usize), sph_core::ConfigError> {
    let bad = || sph_core::ConfigError {
        field: "shard",
        value: s.to_string(),
        allowed: "K/N with 1 <= K <= N, e.g. 2/4",
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if k >= 1 && k <= n {
        Ok((k, n))
    } else {
        Err(bad())
    }
}

/// The shards the `missing` members belong to, for each shard count N the directories'
/// sessions ran (`ran`, their K/N): shard K of N runs the members whose index is K - 1 modulo
/// N ([`super::file::Study::shard`]). Those no session ran look missing; those one ran did not
/// record all their members. `None` if no session ran a shard.
fn missing_shards(missing: &[&MemberEntry], ran: &[(usize, usize)]) -> Option<String> {
    let counts: std::collections::BTreeSet<usize> =
        ran.iter().map(|&(_, n)| n).filter(|&n| n > 0).collect();
    let mut said = Vec::new();
    for n in counts {
        let of: std::collections::BTreeSet<usize> =
            missing.iter().map(|m| m.index % n + 1).collect();
        let (unrun, short): (Vec<usize>, Vec<usize>) =
            of.into_iter().partition(|k| !ran.contains(&(*k, n)));
        let list = |ks: &[usize]| {
            ks.iter()
                .map(|k| format!("{k}/{n}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        if !unrun.is_empty() {
            let had: std::collections::BTreeSet<usize> =
                ran.iter().filter(|r| r.1 == n).map(|r| r.0).collect();
            let had: Vec<usize> = had.into_iter().collect();
            let (word, verb) = if unrun.len() == 1 {
                ("shard", "looks")
            } else {
                ("shards", "look")
            };
            said.push(format!(
                "{word} {} {verb} missing (the directories' sessions ran {})",
                list(&unrun),
                list(&had)
            ));
        }
        if !short.is_empty() {
            let (word, its) = if short.len() == 1 {
                ("shard", "its")
            } else {
                ("shards", "their")
            };
            said.push(format!(
                "{word} {} ran but did not record all {its} members (--resume completes them)",
                list(&short)
            ));
        }
    }
    (!said.is_empty()).then(|| said.join("; "))
}
