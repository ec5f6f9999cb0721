//! `DIR/members.jsonl`: a study directory's member records in compact form, small enough to
//! commit (the records of `members/` are not): one line per member, in member-id order, each a
//! [`MemberRecord`] whose report keeps only what the summary, the study page and the merge read
//! of it ([`PackedReport`]). `sphx pack DIR` writes it, `sphx merge` writes the merged
//! directory's; every reader of a study directory takes the members of `members/<id>.json`
//! and, for the ids without one, those of these lines ([`super::dir::read_records`]).

use super::record::MemberRecord;
use crate::records::{
    from_json_text, json_text, write_atomic, Case, Outcome, Perf, Replay, RunReport,
};
use anyhow::Context;
use serde::{Deserialize, Serialize};
use sph_core::diagnostics::{DriftVerdict, Sample};
use sph_core::integrate::StepLimits;
use sph_core::scene::LayoutStats;
use sph_core::RunConfig;
use std::collections::BTreeMap;
use std::path::Path;

/// The packed records' file in a study directory.
pub const PACKED_FILE: &str = "members.jsonl";

/// The same lines compressed (`sphx pack --gzip`): a ninth of the size, for a study committed
/// shard by shard. A directory holds one form or the other; each reader takes either.
pub const PACKED_GZ_FILE: &str = "members.jsonl.gz";

/// The packed file of `dir`, if it has one: the plain lines, else the compressed ones.
pub fn packed_path(dir: &Path) -> Option<std::path::PathBuf> {
    [PACKED_FILE, PACKED_GZ_FILE]
        .iter()
        .map(|f| dir.join(f))
        .find(|p| p.is_file())
}

/// A line of `members.jsonl`.
pub type PackedRecord = MemberRecord<PackedReport>;

/// A member's report as its packed line keeps it, under the same field paths as the full
/// report: its name; the case's v0, horizon and sample interval, and its configuration only
/// where it is not the member's (the study runs the member's); how it ended; every sample of
/// the record (the record grid, every `record_interval_s` and the last, on which the page's
/// error bands are drawn, the claim's L-inf bound is checked and the vortex's decay is
/// fitted) with the errors the summary reads; the drift verdict but for its trend and the
/// sentence of its criterion (which the criterion gives back); and the wall time. The report's
/// provenance is the record's (one process writes both).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PackedReport {
    pub schema_version: u32,
    pub name: String,
    pub case: PackedCase,
    pub outcome: Outcome,
    pub samples: Vec<PackedSample>,
    pub drift: DriftVerdict,
    pub perf: PackedPerf,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replay: Option<Replay>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PackedCase {
    pub v0: f64,
    pub t_end: f64,
    pub sample_interval: f64,
    /// Left out where it is the member's configuration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<RunConfig>,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct PackedPerf {
    pub wall_s: f64,
}

/// What the summary and the drift detector read of a sample: its time, the L-inf error (and
/// its largest since the previous kept sample), v_max, the RMS errors of the velocity and of
/// v_y (left out of lines packed before they were kept) and, for the vortex, the L1 error of
/// the speed.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct PackedSample {
    pub t: f64,
    pub linf_rel: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linf_max: Option<f64>,
    pub vmax: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_rel: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vy_rms_rel: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_rel: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l1_speed: Option<f64>,
}

impl PackedReport {
    /// The packed form of `r`, a report of a member run with `config`.
    pub fn of(r: &RunReport, config: &RunConfig) -> PackedReport {
        // Every sample keeps the L1 column if one does (a missing value written as null, read
        // back as none), so that the samples stay one column per field.
        let l1 = r.samples.iter().any(|s| s.l1_speed.is_some());
        PackedReport {
            schema_version: r.schema_version,
            name: r.name.clone(),
            case: PackedCase {
                v0: r.case.v0,
                t_end: r.case.t_end,
                sample_interval: r.case.sample_interval,
                config: (r.case.config != *config).then_some(r.case.config),
            },
            outcome: r.outcome.clone(),
            samples: r
                .samples
                .iter()
                .map(|s| PackedSample {
                    t: s.t,
                    linf_rel: s.linf_rel,
                    linf_max: s.linf_max,
                    vmax: s.vmax,
                    rms_rel: s.rms_rel.is_finite().then_some(s.rms_rel),
                    vy_rms_rel: s.vy_rms_rel.is_finite().then_some(s.vy_rms_rel),
                    band_rel: s.band_rel,
                    l1_speed: l1.then(|| s.l1_speed.unwrap_or(f64::NAN)),
                })
                .collect(),
            drift: DriftVerdict {
                trend: None,
                criterion_text: String::new(),
                ..r.drift.clone()
            },
            perf: PackedPerf {
                wall_s: r.perf.wall_s,
            },
            replay: r.replay.clone(),
        }
    }
}

/// A member's record in packed form.
pub fn pack(r: &MemberRecord) -> PackedRecord {
    MemberRecord {
        schema_version: r.schema_version,
        provenance: r.provenance.clone(),
        study: r.study.clone(),
        definition_hash: r.definition_hash.clone(),
        member: r.member.clone(),
        stop_on_drift: r.stop_on_drift,
        status: r.status.clone(),
        error: r.error.clone(),
        report: r
            .report
            .as_ref()
            .map(|x| PackedReport::of(x, &r.member.config)),
    }
}

/// A packed record as a member record: what the line left out reads as NaN, zero or empty
/// (the criterion's sentence is its criterion's, the trend none), so that packing it again
/// gives the same line.
pub fn unpack(p: PackedRecord) -> MemberRecord {
    let report = p.report.map(|r| {
        let nan = f64::NAN;
        RunReport {
            schema_version: r.schema_version,
            name: r.name,
            provenance: p.provenance.clone(),
            case: Case {
                config: r.case.config.unwrap_or(p.member.config),
                t_end: r.case.t_end,
                sample_interval: r.case.sample_interval,
                sound_speed: nan,
                dt_limits: StepLimits {
                    acoustic: nan,
                    viscous: nan,
                    force: nan,
                },
                dt_exceeds: Vec::new(),
                v0: r.case.v0,
                reynolds: nan,
                dx: nan,
                h: nan,
                n_fluid: 0,
                n_wall: 0,
                repulsion_r0: None,
                terms: Vec::new(),
                layout: LayoutStats {
                    n_fluid: 0,
                    min_spacing: nan,
                    min_spacing_rel: nan,
                    min_wall_distance_rel: None,
                    volume_min: nan,
                    volume_max: nan,
                    h_min: nan,
                    h_max: nan,
                    volume_fraction: nan,
                    mesh_min_angle_deg: None,
                },
            },
            outcome: r.outcome,
            samples: r
                .samples
                .iter()
                .map(|s| Sample {
                    t: s.t,
                    linf_rel: s.linf_rel,
                    rms_rel: s.rms_rel.unwrap_or(nan),
                    vmax: s.vmax,
                    vy_rms_rel: s.vy_rms_rel.unwrap_or(nan),
                    rho_min: nan,
                    rho_max: nan,
                    disorder: nan,
                    nn_min_rel: nan,
                    row_deviation: nan,
                    m0_max: nan,
                    m0_mean: nan,
                    m1_max: nan,
                    m1_mean: nan,
                    cond_max: nan,
                    cond_p99: nan,
                    fell_back_now: 0,
                    fallbacks: 0,
                    l1_speed: s.l1_speed,
                    linf_max: s.linf_max,
                    band_rel: s.band_rel,
                    departure: None,
                })
                .collect(),
            profiles: Vec::new(),
            snapshots: Vec::new(),
            drift: DriftVerdict {
                criterion_text: r.drift.criterion.describe(),
                ..r.drift
            },
            perf: Perf {
                wall_s: r.perf.wall_s,
                steps: 0,
                particle_steps_per_s: nan,
                pair_evals_per_s: nan,
                neighbour_builds: 0,
                threads: 0,
                machine: None,
            },
            replay: r.replay,
        }
    });
    MemberRecord {
        schema_version: p.schema_version,
        provenance: p.provenance,
        study: p.study,
        definition_hash: p.definition_hash,
        member: p.member,
        stop_on_drift: p.stop_on_drift,
        status: p.status,
        error: p.error,
        report,
    }
}

/// The text of `members.jsonl` for these records: one packed record a line, in the map's
/// (member-id) order.
pub fn packed_text(records: &BTreeMap<String, MemberRecord>) -> anyhow::Result<String> {
    let mut text = String::new();
    for r in records.values() {
        text.push_str(&json_text(&pack(r))?);
        text.push('\n');
    }
    Ok(text)
}

/// Write `DIR/members.jsonl` from these records, atomically; returns its size in bytes.
pub fn write_packed(dir: &Path, records: &BTreeMap<String, MemberRecord>) -> anyhow::Result<usize> {
    write_packed_as(dir, records, false)
}

/// [`write_packed`], compressed into `DIR/members.jsonl.gz` when `gzip` (the header without a
/// time stamp, so that the same records give the same bytes); the other form, if there was
/// one, is removed.
pub fn write_packed_as(
    dir: &Path,
    records: &BTreeMap<String, MemberRecord>,
    gzip: bool,
) -> anyhow::Result<usize> {
    let text = packed_text(records)?;
    let (name, other) = if gzip {
        (PACKED_GZ_FILE, PACKED_FILE)
    } else {
        (PACKED_FILE, PACKED_GZ_FILE)
    };
    let bytes = if gzip {
        crate::records::gzip_bytes(text.as_bytes())?
    } else {
        text.into_bytes()
    };
    let path = dir.join(name);
    write_atomic(&path, &bytes).with_context(|| format!("writing {}", path.display()))?;
    let stale = dir.join(other);
    if stale.is_file() {
        std::fs::remove_file(&stale).with_context(|| format!("removing {}", stale.display()))?;
    }
    Ok(bytes.len())
}

/// The records of `DIR/members.jsonl` (none if there is none) with their line numbers (from
/// 1), read back as member records ([`unpack`]). The file is written whole, so a line that
/// does not read is damage (an edit, a merge conflict), not a member cut short: an error
/// naming the file and the line, as is a second line of one member.
pub fn read_packed(dir: &Path) -> anyhow::Result<Vec<(usize, MemberRecord)>> {
    let Some(path) = packed_path(dir) else {
        return Ok(Vec::new());
    };
    let text = if path.extension().is_some_and(|e| e == "gz") {
        crate::records::read::gunzip_text(&path)?
    } else {
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?
    };
    parse_packed(&text, &path)
}

/// [`read_packed`] of the text of `path`.
pub fn parse_packed(text: &str, path: &Path) -> anyhow::Result<Vec<(usize, MemberRecord)>> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let n = k + 1;
        if line.trim().is_empty() {
            continue;
        }
        let p = from_json_text::<PackedRecord>(line).map_err(|e| {
            // serde_json places a syntax error within the line's own text ("at line 1
            // column 57"): the column is what locates it here.
            let mut what = e.to_string();
            if e.line() > 0 {
                if let Some(at) = what.rfind(" at line ") {
                    what.truncate(at);
                }
                what = format!("{what} at column {}", e.column());
            }
            anyhow::anyhow!("{}:{n}: not a packed member record: {what}", path.display())
        })?;
        if let Some(first) = seen.insert(p.member.id.clone(), n) {
            anyhow::bail!(
                "{}:{n}: a second record of member {} (the first is line {first})",
                path.display(),
                p.member.id
            );
        }
        out.push((n, unpack(p)));
    }
    Ok(out)
}
