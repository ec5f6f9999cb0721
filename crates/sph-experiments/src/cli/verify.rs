//! `sphx verify [DIR]`: replay every record of a results folder (or `--sample K` of them) and
//! say of each whether this build computes what it says; exit 1 if any does not.

use crate::run::Progress;
use crate::study::verify::{check_all, collect, spread, write_backfilled, Missing, Verdict};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// The results folder, or one study directory.
    #[arg(default_value = "reports")]
    pub dir: PathBuf,
    /// Replay K records, spread evenly over them in their fixed order, instead of all.
    #[arg(long, value_name = "K")]
    pub sample: Option<usize>,
    /// Records without a replay hash (written before they were recorded): check their first
    /// stored samples against a rerun of their stored configuration and, where they agree,
    /// write the hash into the record (nothing else in it changes).
    #[arg(long)]
    pub backfill: bool,
    /// Records replayed at once [default: the machine's cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print only the records that do not stand, and the tally.
    #[arg(long)]
    pub quiet: bool,
}

/// The failure of a verification: some record does not stand.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Unverified(pub String);

pub fn run(a: VerifyArgs) -> anyhow::Result<()> {
    let jobs = super::jobs(a.jobs)?;
    if a.sample == Some(0) {
        return Err(sph_core::ConfigError {
            field: "sample",
            value: "0".into(),
            allowed: "K >= 1 records",
        }
        .into());
    }
    super::results_dir(&a.dir)?;
    let found = collect(&a.dir)?;
    let all = found.entries.len();
    let entries: Vec<_> = match a.sample {
        Some(k) => spread(all, k)
            .into_iter()
            .map(|i| found.entries[i].clone())
            .collect(),
        None => found.entries.clone(),
    };
    let progress = Progress::new(a.quiet);
    let overall = progress.overall("verify", entries.len() as u64);
    let missing = if a.backfill {
        Missing::Backfill
    } else {
        Missing::Report
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let verdicts = pool.install(|| check_all(&entries, missing, &|| overall.inc()));
    overall.finish();
    let mut tally: std::collections::BTreeMap<&str, usize> = Default::default();
    for (e, v) in entries.iter().zip(&verdicts) {
        let key = match v {
            Verdict::Matches => "match",
            Verdict::Backfilled(_) | Verdict::SamplesAgree => "backfilled",
            Verdict::NoHash => "without a replay hash",
            Verdict::Failed(_) => "failed to replay",
            _ => "differ",
        };
        *tally.entry(key).or_default() += 1;
        if !a.quiet || !v.holds() {
            println!("{}: {} ({})", e.holder, v, e.name);
        }
    }
    let written = if a.backfill {
        write_backfilled(&entries, &verdicts)?
    } else {
        0
    };
    for n in &found.not_replayed {
        println!("not replayed: {n}");
    }
    let parts: Vec<String> = tally.iter().map(|(k, n)| format!("{n} {k}")).collect();
    let of = match a.sample {
        Some(_) => format!(" (a fixed sample of {all})"),
        None => String::new(),
    };
    println!(
        "{}: {} records replayed{of}: {}{}",
        a.dir.display(),
        entries.len(),
        if parts.is_empty() {
            "none".to_string()
        } else {
            parts.join(", ")
        },
        if written > 0 {
            format!("; {written} replay hashes written")
        } else {
            String::new()
        }
    );
    let bad = verdicts.iter().filter(|v| !v.holds()).count();
    if bad > 0 {
        return Err(Unverified(format!(
            "{bad} of {} records replayed do not stand (listed above)",
            entries.len()
        ))
        .into());
    }
    Ok(())
}
