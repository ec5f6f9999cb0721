//! Running a study's members: in parallel, one per thread, each finished member's record
//! written atomically, `--resume` taking the verified records and rerunning the rest.

use super::dir::{
    read_records, record_session, thin, MemberRecord, Session, StudyHeader, MEMBER_SCHEMA,
};
use super::file::{Member, Study};
use crate::records::{json_text, read_json, write_atomic, write_json, Provenance};
use crate::run::{run_case, Progress};
use anyhow::Context;
use rayon::prelude::*;
use sph_core::{RunConfig, System};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    /// Run this member alone (by id).
    pub only: Option<String>,
    /// Record each member's profiles and snapshots at these times (profiles, snapshots) and
    /// return the full reports, for its figures.
    pub figures: Option<(Vec<f64>, Vec<f64>)>,
}

/// Is the record at `path` a complete one of this member, written by a build of this build's
/// physics (the same fingerprint)? Reads it back whole; the error says why not.
/// `stop_on_drift` must be the run's setting: a member ended early is not a finished one of a
/// study that runs to the horizon.
pub fn verify_record(
    path: &Path,
    study: &Study,
    m: &Member,
    stop_on_drift: bool,
) -> Result<(), String> {
    let r: MemberRecord = read_json(path).map_err(|e| format!("does not read ({e:#})"))?;
    verify(&r, study, m, stop_on_drift)
}

/// Is `r` a complete record of this member, written by a build of this build's physics (its
/// fingerprint, or else its replay hash replayed by this build)? [`verify_record`] for a
/// record read already (from its file or its line of
/// `members.jsonl`).
pub fn verify(
    r: &MemberRecord,
    study: &Study,
    m: &Member,
    stop_on_drift: bool,
) -> Result<(), String> {
    let ok = r.schema_version == MEMBER_SCHEMA
        && r.definition_hash == study.definition_hash
        && r.member.id == m.id
        && r.stop_on_drift == stop_on_drift
        && (r.status == "finished" && r.report.is_some() || r.status == "error");
    if !ok {
        return Err("is incomplete or from another study".into());
    }
    let physics = Provenance::current().physics;
    if r.provenance.physics != physics {
        let written = if r.provenance.physics.is_empty() {
            "none"
        } else {
            &r.provenance.physics
        };
        return match r.report.as_ref().and_then(crate::run::replay::replays_here) {
            Some(true) => Ok(()),
            Some(false) => Err(format!(
                "was written by a build of other physics (fingerprint {written}, this build's {physics}) and its replay hash does not replay here"
            )),
            None => Err(format!(
                "was written by a build of other physics (fingerprint {written}, this build's {physics}) and has no replay hash to check"
            )),
        };
    }
    Ok(())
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
            c.shifting.c
        );
        let rate = *measured.entry(key).or_insert_with(|| throughput(*c));
        let n = System::new(*c).map_or(0.0, |s| s.p.n_fluid as f64);
        total += (study.horizon_s / c.dt).round() * n / rate;
    }
    total / jobs.max(1) as f64
}

/// A member's record of its run: the report thinned to the study's record interval, or the
/// error that ended it.
pub fn member_record(
    study: &Study,
    m: &Member,
    stop_on_drift: bool,
    result: &Result<crate::records::RunReport, sph_core::ConfigError>,
) -> MemberRecord {
    let every = (study.record_interval_s / study.sample_interval_s).round() as u64;
    let (status, error, report) = match result {
        Ok(r) => {
            // As every member's record: samples only (a run for its figures recorded more).
            let mut kept = thin(r, study.sample_interval_s, every);
            kept.profiles.clear();
            kept.snapshots.clear();
            ("finished", None, Some(kept))
        }
        Err(e) => ("error", Some(e.to_string()), None),
    };
    MemberRecord {
        schema_version: MEMBER_SCHEMA,
        provenance: Provenance::current(),
        study: study.name.clone(),
        definition_hash: study.definition_hash.clone(),
        member: m.clone(),
        stop_on_drift,
        status: status.to_string(),
        error,
        report,
    }
}

/// Run the study's members (those of a shard, or the one of `only`) into `opts.out`; with
/// `figures`, each member also records profiles and snapshots at those times, and the full
/// reports are returned for the figures.
pub fn run(study: &Study, opts: &RunOpts) -> anyhow::Result<Vec<crate::records::RunReport>> {
    let members: Vec<&Member> = match (&opts.only, opts.shard) {
        (Some(id), _) => study.members.iter().filter(|m| &m.id == id).collect(),
        (None, Some((k, n))) => study.shard(k, n),
        (None, None) => study.members.iter().collect(),
    };
    let reports = std::sync::Mutex::new(Vec::new());
    let dir = opts.out.join("members");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    write_json(&opts.out.join("study.json"), &StudyHeader::of(study))?;
    let progress = Progress::new(opts.quiet);
    // The records held already, from `members/` or `members.jsonl` (a file over a line).
    let held = if opts.resume {
        read_records(&opts.out, &study.definition_hash)?
    } else {
        BTreeMap::new()
    };
    let mut pending = Vec::new();
    for m in &members {
        let path = dir.join(format!("{}.json", m.id));
        if opts.resume {
            let stop = opts.stop_on_drift || study.stop_on_drift;
            let checked = match held.get(&m.id) {
                Some(f) => Some((f.from.to_string(), verify(&f.record, study, m, stop))),
                // A file that does not read, or of another definition, says why it is rerun.
                None if path.exists() => Some((
                    path.display().to_string(),
                    verify_record(&path, study, m, stop),
                )),
                None => None,
            };
            match checked {
                Some((_, Ok(()))) => continue,
                Some((from, Err(why))) => progress.println(&format!(
                    "{}: record {from} {why}; running it again",
                    study.name
                )),
                None => {}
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
    let earlier = super::dir::sessions(&opts.out);
    let session_at = |members_run: usize, wall_s: f64, solver_s: f64| Session {
        git_commit: Provenance::current().git_commit.to_string(),
        physics: Provenance::current().physics.to_string(),
        shard: opts.shard.map(|(k, n)| format!("{k}/{n}")),
        jobs: opts.jobs.max(1),
        members_run,
        wall_s,
        solver_s,
    };
    // The members finished and their solver time so far, written to sessions.json after each.
    let so_far = std::sync::Mutex::new((0usize, 0.0f64));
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
                let stop = opts.stop_on_drift || study.stop_on_drift;
                let mut spec = study.spec(m, stop);
                if let Some((profiles, snapshots)) = &opts.figures {
                    spec.profile_times = profiles.clone();
                    spec.snapshot_times = snapshots.clone();
                }
                let result = run_case(&spec, &progress);
                let rec = member_record(study, m, stop, &result);
                let error = rec.error.clone();
                if let (Some(_), Ok(r)) = (&opts.figures, &result) {
                    reports
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push(r.clone());
                }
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
                    Ok(()) => {
                        let mut done = so_far.lock().unwrap_or_else(|e| e.into_inner());
                        (done.0, done.1) = (done.0 + 1, done.1 + solver_s);
                        let now = session_at(done.0, started.elapsed().as_secs_f64(), done.1);
                        // A session file that cannot be written does not stop the members;
                        // the one written at the end reports the failure.
                        let _ = record_session(&opts.out, &earlier, &now);
                        (solver_s, error.map(|e| format!("{}: {e}", m.id)), false)
                    }
                }
            })
            .collect()
    });
    overall.finish();
    let session = session_at(
        pending.len(),
        started.elapsed().as_secs_f64(),
        // From 0.0: an empty sum of f64 is -0.0, which would print as "-0 s".
        outcomes.iter().fold(0.0, |t, o| t + o.0),
    );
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
        let _ = record_session(&opts.out, &earlier, &session);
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
    record_session(&opts.out, &earlier, &session)?;
    let failures: Vec<String> = outcomes.into_iter().filter_map(|o| o.1).collect();
    if !failures.is_empty() {
        progress.println(&format!(
            "{}: {} members ended in an error (recorded): {}",
            study.name,
            failures.len(),
            failures.join("; ")
        ));
    }
    Ok(reports.into_inner().unwrap_or_else(|e| e.into_inner()))
}
