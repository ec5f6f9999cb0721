//! The drift verdicts of a results folder judged again from each record's own samples: every
//! run record and every study member's record (its file, or its line of `members.jsonl`). A
//! verdict is a function of the samples a record keeps, its criterion and its loss, so a
//! record judged by an older detector is brought up to this one without rerunning anything;
//! its samples' departures follow. Nothing but the verdict and the departures changes.

use super::dir::Source;
use super::verify::{collect, Holder};
use super::MemberRecord;
use crate::records::{read_json, write_json, RunReport};
use crate::run::rejudge;
use anyhow::Context;
use sph_core::diagnostics::DriftStatus;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One record's verdict before and after.
#[derive(Clone, Debug)]
pub struct Change {
    pub holder: String,
    pub before: String,
    pub after: String,
    pub status: DriftStatus,
    /// The summary or the status differs.
    pub changed: bool,
}

/// Judge every record under `root` again; with `write`, write each changed record back in
/// place, in its form. The changes in the records' fixed order.
pub fn rejudge_all(root: &Path, write: bool) -> anyhow::Result<Vec<Change>> {
    let found = collect(root)?;
    let mut out = Vec::new();
    let mut packed: BTreeMap<PathBuf, Vec<String>> = BTreeMap::new();
    for e in &found.entries {
        match &e.holder {
            Holder::File(p) => {
                let mut r: RunReport = read_json(p)?;
                let c = change(e.holder.to_string(), &mut r);
                if write && c.changed {
                    write_json(p, &r).with_context(|| format!("writing {}", p.display()))?;
                }
                out.push(c);
            }
            Holder::Member {
                from: Source::File(p),
                ..
            } => {
                let mut m: MemberRecord = read_json(p)?;
                let Some(r) = m.report.as_mut() else { continue };
                let c = change(e.holder.to_string(), r);
                if write && c.changed {
                    write_json(p, &m).with_context(|| format!("writing {}", p.display()))?;
                }
                out.push(c);
            }
            Holder::Member { dir, id, .. } => {
                packed.entry(dir.clone()).or_default().push(id.clone());
            }
        }
    }
    for (dir, ids) in packed {
        let gz = super::pack::packed_path(&dir)
            .is_some_and(|p| p.extension().is_some_and(|x| x == "gz"));
        let mut records: BTreeMap<String, MemberRecord> = super::read_packed(&dir)?
            .into_iter()
            .map(|(_, r)| (r.member.id.clone(), r))
            .collect();
        let mut any = false;
        for id in ids {
            let Some(r) = records.get_mut(&id).and_then(|m| m.report.as_mut()) else {
                continue;
            };
            let c = change(format!("{} (member {id})", dir.display()), r);
            any |= c.changed;
            out.push(c);
        }
        if write && any {
            super::write_packed_as(&dir, &records, gz)?;
        }
    }
    Ok(out)
}

fn change(holder: String, r: &mut RunReport) -> Change {
    let before = r.drift.summary.clone();
    let old = r.drift.clone();
    rejudge(r);
    // The trend and the criterion's sentence are left out of packed lines: not a change.
    let bare = |d: &sph_core::diagnostics::DriftVerdict| sph_core::diagnostics::DriftVerdict {
        trend: None,
        criterion_text: String::new(),
        ..d.clone()
    };
    Change {
        holder,
        changed: bare(&r.drift) != bare(&old),
        before,
        after: r.drift.summary.clone(),
        status: r.drift.status,
    }
}
