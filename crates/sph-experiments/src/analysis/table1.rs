//! Table 1 of the paper (FPM's maximum velocity at 10, 20 and 30 s) from the runs' records.

use crate::records::{
    Distribution, Provenance, RunReport, Table1, Table1Row, Table1Run, SCHEMA_VERSION,
};
use crate::setup::paper::{TABLE1_IRREGULAR, TABLE1_REGULAR};
use sph_core::scene::Layout;

/// Table 1 from the FPM runs given (lattice: the regular rows, mesh: the irregular ones), each
/// with the file that holds it.
pub fn table1(runs: &[(&RunReport, String)]) -> Table1 {
    let mut rows = Vec::new();
    let mut v0 = f64::NAN;
    for (r, _) in runs {
        v0 = r.case.v0;
        let (layout, paper) = match r.case.config.layout {
            Layout::Mesh(_) => (Distribution::Irregular, &TABLE1_IRREGULAR),
            _ => (Distribution::Regular, &TABLE1_REGULAR),
        };
        for &(t, paper_vmax, paper_error_pct) in paper {
            let vmax = r.sample_at(t).map(|s| s.vmax).filter(|v| v.is_finite());
            rows.push(Table1Row {
                t,
                layout,
                vmax,
                error_pct: vmax.map(|v| 100.0 * (v - r.case.v0) / r.case.v0),
                missing: if vmax.is_none() {
                    super::finding::lost(r)
                } else {
                    None
                },
                paper_vmax,
                paper_error_pct,
            });
        }
    }
    // The paper's order: by time, regular before irregular.
    rows.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.layout.cmp(&b.layout)));
    Table1 {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        v0,
        rows,
        runs: runs
            .iter()
            .map(|(r, file)| Table1Run {
                name: r.name.clone(),
                file: file.clone(),
                drift: r.drift.status,
                outcome: r.outcome.clone(),
                wall_s: r.perf.wall_s,
            })
            .collect(),
    }
}
