//! `sphx rejudge [DIR]`: every record's drift verdict judged again from its own samples, with
//! the verdicts that change listed and, with `--write`, written back in place.

use crate::study::rejudge::rejudge_all;
use clap::Args;
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct RejudgeArgs {
    /// The results folder, or one study directory.
    #[arg(default_value = "reports")]
    pub dir: PathBuf,
    /// Write the new verdicts into the records (each in its form; nothing else changes).
    #[arg(long)]
    pub write: bool,
    /// Print only the tally, not each changed record.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(a: RejudgeArgs) -> anyhow::Result<()> {
    super::results_dir(&a.dir)?;
    let changes = rejudge_all(&a.dir, a.write)?;
    let mut tally: BTreeMap<&str, usize> = BTreeMap::new();
    let mut changed = 0;
    for c in &changes {
        *tally.entry(c.status.name()).or_insert(0) += 1;
        if c.changed {
            changed += 1;
            if !a.quiet {
                println!("{}\n  was: {}\n  now: {}", c.holder, c.before, c.after);
            }
        }
    }
    let verdicts: Vec<String> = tally.iter().map(|(k, n)| format!("{n} {k}")).collect();
    println!(
        "{} records, {changed} verdicts changed{}; now {}",
        changes.len(),
        if a.write {
            " and written"
        } else {
            " (not written: --write)"
        },
        verdicts.join(", ")
    );
    Ok(())
}
