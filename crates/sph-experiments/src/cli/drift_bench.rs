//! `sphx drift-bench`: the drift detector's labelled benchmark (synthetic histories at both
//! record spacings, and the committed records of `experiments/drift/labels.toml`), scored and
//! written as `detector-bench.json`, its figure and its page.

use crate::analysis::drift_bench::{run_synthetic, score_record, Bench, Labels, MAX_DELAY_S};
use crate::records::{read_json, write_json, RunReport};
use anyhow::Context;
use clap::Args;
use sph_core::diagnostics::DriftCriterion;
use std::path::PathBuf;

/// The benchmark's record, beside its page.
pub const BENCH_FILE: &str = "detector-bench.json";

#[derive(Args, Debug)]
pub struct DriftBenchArgs {
    /// The labels of committed records.
    #[arg(long, default_value = "experiments/drift/labels.toml")]
    pub labels: PathBuf,
    /// Output directory [default: <output root>/drift-detector].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The benchmark: the synthetic histories and the labelled records (their paths from `root`,
/// the repository root).
pub fn bench(labels: &std::path::Path, root: &std::path::Path) -> anyhow::Result<Bench> {
    let c = DriftCriterion::default();
    let (rates, histories) = run_synthetic(&c);
    let text =
        std::fs::read_to_string(labels).with_context(|| format!("reading {}", labels.display()))?;
    let l: Labels = toml::from_str(&text).with_context(|| format!("{}", labels.display()))?;
    let mut records = Vec::new();
    for label in &l.record {
        let r: RunReport = read_json(&root.join(&label.record))
            .with_context(|| format!("the labelled record {}", label.record))?;
        records.push(score_record(label, r));
    }
    Ok(Bench {
        provenance: crate::records::Provenance::current(),
        criterion: c,
        max_delay_s: MAX_DELAY_S,
        rates,
        histories,
        records,
    })
}

pub fn run(a: DriftBenchArgs) -> anyhow::Result<()> {
    let b = bench(&a.labels, std::path::Path::new("."))?;
    let out = a
        .out
        .unwrap_or_else(|| super::default_out("drift-detector"));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    write_json(&out.join(BENCH_FILE), &b)?;
    crate::output::drift_page::write(&out, &b)?;
    for r in &b.rates {
        println!(
            "spacing {} s: false alarms {} of {}; drifts detected {} of {}, within {} s {}; delay median {:?} s, max {:?} s; other labels {} of {} right",
            r.spacing_s, r.false_alarms, r.quiet, r.detected, r.drifting, b.max_delay_s, r.in_time,
            r.median_delay_s, r.max_delay_s, r.other_right, r.other
        );
    }
    let right = b.records.iter().filter(|r| r.right).count();
    println!("records: {right} of {} labelled right", b.records.len());
    for r in b.records.iter().filter(|r| !r.right) {
        println!(
            "  WRONG {}: expected {:?}, {}",
            r.record, r.expect, r.summary
        );
    }
    for h in b.histories.iter().filter(|h| !h.right) {
        println!(
            "  WRONG {} ({} s): expected {:?}, truth {:?}, {}",
            h.name, h.spacing_s, h.expect, h.truth_s, h.summary
        );
    }
    println!("wrote {}", out.join("index.html").display());
    Ok(())
}
