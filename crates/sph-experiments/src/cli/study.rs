//! `sphx study`, `sphx summarize`, `sphx merge` and `sphx pack`: run a study file, summarize
//! a study directory, merge shard directories, keep a directory's records in compact form.

use crate::analysis::summary::Summary;
use crate::study::{estimate, Study};
use clap::Args;
use sph_core::ConfigError;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct StudyArgs {
    /// The study file.
    pub file: PathBuf,
    /// Output directory [default: out/studies/<name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Members run at once, one per thread [default: the machine's cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Skip the members whose records are complete (verified) and from this build's physics;
    /// rerun the others.
    #[arg(long)]
    pub resume: bool,
    /// Run shard K of N (K/N, 1-based): every N-th member from the K-th.
    #[arg(long)]
    pub shard: Option<String>,
    /// End a member once its drift is confirmed.
    #[arg(long)]
    pub stop_on_drift: bool,
    /// List the members and the estimated wall time, and run nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Hide the progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// Run this member alone (its id, as the study's page and `--dry-run` list them): its
    /// record into DIR/members/ID.json, its figures and page into DIR/members/ID/.
    #[arg(long, value_name = "ID", conflicts_with_all = ["shard", "resume", "dry_run"])]
    pub only: Option<String>,
    /// If another process is writing to the output directory, wait for it to finish (or, if
    /// it is gone, for its lock's lease to run out: SPHX_LOCK_LEASE_S, 120 s unless set)
    /// instead of stopping at once.
    #[arg(long)]
    pub wait: bool,
}

#[derive(Args, Debug)]
pub struct SummarizeArgs {
    pub dir: PathBuf,
    /// Take the page's presentation (description, stage, comparisons, plots) from this study
    /// file, which must define the same members as DIR: a page changes without a rerun.
    #[arg(long, value_name = "FILE")]
    pub study: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    pub dirs: Vec<PathBuf>,
    #[arg(long)]
    pub out: PathBuf,
    /// Merge even if some member of the study has no record in the directories (nor in OUT),
    /// or one is recorded in two of them (the first directory's record is kept); the summary
    /// and the page then say the study is partial.
    #[arg(long)]
    pub partial: bool,
    /// If another process is writing to OUT, wait for it to finish instead of stopping.
    #[arg(long)]
    pub wait: bool,
}

#[derive(Args, Debug)]
pub struct PackArgs {
    pub dir: PathBuf,
    /// Write the lines compressed, as `DIR/members.jsonl.gz` (about a ninth of the size), and
    /// keep `summary.json` and `study.json` compressed too (`.json.gz`, read wherever the plain
    /// files are), for a study committed as a reference result or shard by shard.
    #[arg(long)]
    pub gzip: bool,
    /// If another process is writing to DIR, wait for it to finish instead of stopping.
    #[arg(long)]
    pub wait: bool,
}

/// Take `dir` for this process (one writer per study directory, held as a lease refreshed
/// while the lock lives), saying whom it waits for and which stale lock it replaced.
fn lock(dir: &std::path::Path, wait: bool) -> anyhow::Result<crate::study::DirLock> {
    let lock = crate::study::acquire(dir, wait, &|m| eprintln!("sphx: {m}"))?;
    if let Some(m) = lock.took_over_message() {
        eprintln!("sphx: {m}");
    }
    Ok(lock)
}

/// `DIR/summary.json` (the analysis) and `DIR/index.html` with its plots (the page).
pub fn summarize_dir(dir: &std::path::Path) -> anyhow::Result<Summary> {
    let s = crate::analysis::summary::summarize(dir)?;
    crate::output::summary_page::write(dir, &s)?;
    Ok(s)
}

pub fn run(a: StudyArgs) -> anyhow::Result<()> {
    let shard = a
        .shard
        .as_deref()
        .map(crate::study::dir::parse_shard)
        .transpose()?;
    let jobs = super::jobs(a.jobs)?;
    let study = Study::load(&a.file)?;
    let out = a
        .out
        .unwrap_or_else(|| super::default_out("studies").join(&study.name));
    if a.dry_run {
        let members: Vec<_> = match shard {
            Some((k, n)) => study.shard(k, n),
            None => study.members.iter().collect(),
        };
        for m in &members {
            println!("{} {:>5} {} seed {}", m.id, m.index, m.cell, m.seed);
        }
        println!(
            "{}: {} members, estimated {:.0} s on {jobs} jobs (measured throughput; an upper bound with --stop-on-drift)",
            study.name,
            members.len(),
            estimate(&study, &members, jobs)
        );
        return Ok(());
    }
    // One member alone, with the figures of its reproduction.
    let figures = match &a.only {
        None => None,
        Some(id) => {
            if !study.members.iter().any(|m| &m.id == id) {
                return Err(ConfigError {
                    field: "only",
                    value: id.clone(),
                    allowed: "the id of one of the study's members (sphx study FILE --dry-run lists them)",
                }
                .into());
            }
            let run = study.reproduction.starting_run();
            let spec = run.spec(sph_core::RunConfig::default(), study.horizon_s);
            Some((spec.profile_times, spec.snapshot_times))
        }
    };
    let _lock = lock(&out, a.wait)?;
    let start = std::time::Instant::now();
    let ran = crate::study::run(
        &study,
        &crate::study::RunOpts {
            out: out.clone(),
            jobs,
            resume: a.resume,
            shard,
            stop_on_drift: a.stop_on_drift,
            quiet: a.quiet,
            only: a.only.clone(),
            figures,
        },
    );
    let reports = ran?;
    if let Some(id) = &a.only {
        let e = study.reproduction.starting_run().figure();
        let dir = out.join("members").join(id);
        std::fs::create_dir_all(&dir)?;
        for r in &reports {
            crate::output::reproduce::run::write_figure(e, r, &dir, false, &[])?;
        }
        println!(
            "{}: member {id}: {}; wrote {}/index.html",
            study.name,
            reports
                .first()
                .map_or("ended in an error (see its record)".to_string(), |r| {
                    crate::analysis::finding::run_brief(r)
                }),
            dir.display()
        );
    }
    summarize_dir(&out).map_err(|e| e.context("summarizing the study"))?;
    println!(
        "{}: wrote {} in {:.1} s",
        study.name,
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

pub fn summarize(a: SummarizeArgs) -> anyhow::Result<()> {
    if let Some(file) = &a.study {
        crate::study::restyle(&a.dir, file)?;
    }
    let s = summarize_dir(&a.dir)?;
    println!(
        "{}: {}, {} cells; wrote {}",
        s.study,
        crate::analysis::finding::recorded_words(&s),
        s.cells.len(),
        crate::records::json_form(&a.dir.join("summary.json")).display()
    );
    Ok(())
}

pub fn merge(a: MergeArgs) -> anyhow::Result<()> {
    let existed = a.out.exists();
    let held = lock(&a.out, a.wait)?;
    let merged = match crate::study::merge(&a.dirs, &a.out, a.partial) {
        Ok(m) => m,
        Err(e) => {
            // A refused merge leaves no directory it created (remove_dir takes only an empty one).
            drop(held);
            if !existed {
                let _ = std::fs::remove_dir(&a.out);
            }
            return Err(e);
        }
    };
    summarize_dir(&a.out)?;
    let mut said = format!(
        "merged {} of {} members into {}",
        merged.recorded,
        merged.members,
        a.out.display()
    );
    if merged.new != merged.recorded {
        said.push_str(&format!(", {} of them new to it", merged.new));
    }
    if merged.partial() {
        said.push_str(" (partial)");
    }
    println!("{said}");
    Ok(())
}

/// `sphx pack DIR`: every member record of the directory's definition (from `members/` and an
/// earlier `members.jsonl`) into `DIR/members.jsonl`, once the summary computed from the
/// packed records is found the same as the one from the records themselves.
pub fn pack(a: PackArgs) -> anyhow::Result<()> {
    use crate::analysis::summary::summary_of;
    use crate::study::{read_records, MemberRecord, StudyHeader, PACKED_FILE};
    use std::collections::BTreeMap;
    let head: StudyHeader = crate::records::read_json(&a.dir.join("study.json"))?;
    let _lock = lock(&a.dir, a.wait)?;
    let records: BTreeMap<String, MemberRecord> =
        read_records(&a.dir, &head.study.definition_hash)?
            .into_iter()
            .map(|(id, f)| (id, f.record))
            .collect();
    let text = crate::study::pack::packed_text(&records)?;
    let unpacked: BTreeMap<String, MemberRecord> =
        crate::study::pack::parse_packed(&text, &a.dir.join(PACKED_FILE))?
            .into_iter()
            .map(|(_, r)| (r.member.id.clone(), r))
            .collect();
    let sessions = crate::study::sessions(&a.dir);
    let (full, packed) = (
        format!("{:?}", summary_of(&head, &records, sessions.clone())?),
        format!("{:?}", summary_of(&head, &unpacked, sessions)?),
    );
    if full != packed {
        let at = full
            .bytes()
            .zip(packed.bytes())
            .position(|(x, y)| x != y)
            .unwrap_or(full.len().min(packed.len()));
        let near = |s: &str| {
            let (mut lo, mut hi) = (at.saturating_sub(80), (at + 80).min(s.len()));
            while !s.is_char_boundary(lo) {
                lo -= 1;
            }
            while !s.is_char_boundary(hi) {
                hi += 1;
            }
            s[lo..hi].to_string()
        };
        anyhow::bail!(
            "{}: the packed records would change the summary (a field it reads is not kept); nothing written. From the records: ...{}...; packed: ...{}...",
            a.dir.display(),
            near(&full),
            near(&packed)
        );
    }
    let bytes = crate::study::write_packed_as(&a.dir, &records, a.gzip)?;
    // The summary and the definition in the same form, and the page again to link them.
    for f in ["summary.json", "study.json"] {
        crate::records::set_json_form(&a.dir.join(f), a.gzip)?;
    }
    summarize_dir(&a.dir)?;
    println!(
        "packed {} member records into {} ({bytes} bytes, {} per member)",
        records.len(),
        a.dir
            .join(if a.gzip {
                crate::study::PACKED_GZ_FILE
            } else {
                PACKED_FILE
            })
            .display(),
        bytes / records.len().max(1)
    );
    Ok(())
}
