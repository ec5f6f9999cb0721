//! A study's summary, from the member records in a directory (a finished, partial or merged
//! study): per cell of the axes, the fraction of each drift verdict (lost, frozen, wrong state,
//! drifting, steady) with Wilson intervals; the time the members that settled on an accurate
//! state held it (to a drift onset or a loss) as a Kaplan-Meier survival curve (those still
//! steady at the end of their record right-censored; frozen and wrong-state members never held
//! one and are counted apart) with its median; and error quantiles at chosen times, a lost
//! member counting as beyond every error from its loss on. Written to `DIR/summary.json` and `DIR/index.html`.

use super::classify::Fig3Class;
use super::scene::Vortex;
use super::stats::{
    kaplan_meier, log_rank, Interval, KaplanMeier, LogRank, MedianTime, Observation,
};
use crate::records::{read_json, write_json, Provenance, RunReport};
use crate::study::{read_records, MemberEntry, MemberRecord, Session, Study, StudyHeader};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

mod cell;
mod claim;
mod page;
mod vortex;

pub use claim::{Claim, CLAIM_FROM_S, CLAIM_LINF, CLAIM_TIMES_S, CLAIM_VMAX};
pub use page::{axis_values, heat_label, heat_side};
pub use vortex::{Quantiles3, VortexCell, VORTEX_TIMES_S};

/// One group's error band: (t, q10, median, q90) on the sampling grid.
pub type Band = Vec<(f64, f64, f64, f64)>;

/// The error a lost member counts as in the error bands, from its loss on: beyond every
/// error (the plots draw it at the top of the axis).
pub const LOST_ERROR: f64 = f64::MAX;

/// Confidence level of every interval.
pub const CONFIDENCE: f64 = 0.95;

pub use super::classify::PAPER_ONSET as PAPER_ONSET_S;

/// The verdicts counted per cell, in the detector's order; the last, too short, is not judged.
pub const CLASSES: [&str; 6] = [
    "lost",
    "frozen",
    "wrong-state",
    "drifting",
    "steady",
    "too-short",
];

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct ErrorQuantiles {
    pub t: f64,
    /// Members whose record reaches t.
    pub n: usize,
    pub q10: Option<f64>,
    pub median: Option<f64>,
    pub q90: Option<f64>,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Cell {
    pub cell: String,
    pub values: Value,
    /// Members of the cell in the study, and those with a record.
    pub members: usize,
    pub recorded: usize,
    /// Members per verdict class, and those that ended in an error.
    pub counts: BTreeMap<String, usize>,
    pub errors: usize,
    /// Fraction of the judged members (all but too short and errors) in each verdict.
    pub fractions: BTreeMap<String, Interval>,
    /// The finished members by their verdict against the paper's Fig. 3
    /// ([`super::classify`], the rule the search uses); empty in summaries written before it.
    #[serde(default)]
    pub verdicts: BTreeMap<Fig3Class, usize>,
    /// Fraction settled accurate (of the members whose settled state was judged).
    pub accurate: Interval,
    /// Fraction with the paper's Fig. 3 behaviour (of the same members): settled accurate,
    /// then left that state (a drift onset, or a loss with none before it) in
    /// [`PAPER_ONSET_S`].
    pub paper_like: Interval,
    /// Whether every member is conventional SPH with eq. 14's viscous term, the method of the
    /// paper's Fig. 3 (only such cells are ranked against it).
    pub fig3_method: bool,
    /// The time on an accurate settled state (to a drift onset, or a loss if no drift came
    /// first) as a survival curve, over the members that held one ([`sph_core::diagnostics::DriftVerdict::held_steady`]).
    pub onset: KaplanMeier,
    pub median_onset: MedianTime,
    pub linf: Vec<ErrorQuantiles>,
    /// The L-inf error's 10 %, 50 % and 90 % quantiles on the sampling grid: (t, q10, median,
    /// q90).
    pub band: Band,
    /// Members' wall time: total and mean (s).
    pub wall_s: f64,
    pub mean_wall_s: f64,
    pub member_ids: Vec<String>,
    /// Each recorded member at a few times: what the reference results keep of the member
    /// records (which stay beside the study, not committed).
    pub member_rows: Vec<MemberRow>,
    /// The Taylor-Green vortex's figures over the cell's members; none for the other scenes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vortex: Option<VortexCell>,
    /// Table 1's claim member by member, for the paper's channel run to 30 s or longer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub claim: Option<Claim>,
}

/// A verdict's name in summaries written before the vocabulary was the detector's own.
fn older_name(verdict: &str) -> &'static str {
    match verdict {
        "steady" => "stable",
        "wrong-state" => "stable-wrong-state",
        "lost" => "diverged",
        "too-short" => "undetermined",
        _ => "",
    }
}

/// A member's verdict in today's name, from a summary of either vocabulary.
pub fn current_name(verdict: &str) -> &str {
    match verdict {
        "stable" => "steady",
        "stable-wrong-state" => "wrong-state",
        "diverged" => "lost",
        "undetermined" => "too-short",
        v => v,
    }
}

impl Cell {
    /// Members with this verdict (a name of [`CLASSES`]), read from an older summary too.
    pub fn count(&self, verdict: &str) -> usize {
        self.counts
            .get(verdict)
            .or_else(|| self.counts.get(older_name(verdict)))
            .copied()
            .unwrap_or(0)
    }

    /// The fraction of the judged members with this verdict, read from an older summary too.
    pub fn fraction(&self, verdict: &str) -> Option<&Interval> {
        self.fractions
            .get(verdict)
            .or_else(|| self.fractions.get(older_name(verdict)))
    }

    /// Was this summary written by an older detector (its verdicts in the older names)?
    pub fn older_verdicts(&self) -> bool {
        self.counts.contains_key("stable") || self.counts.contains_key("diverged")
    }
}

/// One member of a cell, in brief.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct MemberRow {
    pub id: String,
    /// The seed of its layout, if seeded.
    pub seed: Option<u64>,
    /// The drift verdict, or `error` for a run that ended in an error.
    pub status: String,
    /// The drift onset, or the divergence's time when no drift came first.
    pub onset_s: Option<f64>,
    /// When the run was lost (s) and how (the divergence's `kind`: `escaped`, `density`, ...),
    /// if it was (summaries from before this was kept: none).
    #[serde(default)]
    pub lost_s: Option<f64>,
    #[serde(default)]
    pub lost_kind: Option<String>,
    /// v0 of its scene (m/s), the scale of `vmax`.
    pub v0: Option<f64>,
    pub wall_s: Option<f64>,
    /// L-inf error over v0 and the largest fluid v_x (m/s) at [`CHECKPOINTS_S`] within the
    /// horizon, and at the horizon (for the vortex: at 1 s, [`VORTEX_TIMES_S`] and the
    /// horizon).
    pub at: Vec<Checkpoint>,
    /// The vortex's fitted decay and L1 error, for a Taylor-Green member.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vortex: Option<Vortex>,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Checkpoint {
    pub t: f64,
    pub linf_rel: Option<f64>,
    pub vmax: Option<f64>,
    /// The L1 error of the speed, for the vortex.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l1_speed: Option<f64>,
}

/// The times each member is kept at in the summary (s): the paper's Table 1 times and 1 s.
pub const CHECKPOINTS_S: [f64; 4] = [1.0, 10.0, 20.0, 30.0];

/// At most this many cells are drawn in the error-band plot (those with the lowest median
/// L-inf at 1 s); the table lists them all.
pub const BAND_CELLS: usize = 12;

/// A log-rank comparison of the onset between two selections of members.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Comparison {
    pub name: String,
    pub a: Value,
    pub b: Value,
    pub n: [usize; 2],
    pub median_onset: [MedianTime; 2],
    pub test: LogRank,
    /// How many of each side's finished members were lost, and when (summaries from before
    /// this was kept: none).
    #[serde(default)]
    pub lost: Option<[Losses; 2]>,
}

/// The lost members of a selection: how many of its finished members, and the median and
/// range of their loss times (s).
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Losses {
    pub lost: usize,
    pub finished: usize,
    pub median_s: Option<f64>,
    pub range_s: Option<(f64, f64)>,
}

impl Losses {
    fn of(times: &[Option<f64>]) -> Losses {
        let mut t: Vec<f64> = times.iter().flatten().copied().collect();
        t.sort_by(f64::total_cmp);
        let median_s = match t.len() {
            0 => None,
            n if n % 2 == 1 => Some(t[n / 2]),
            n => Some(0.5 * (t[n / 2 - 1] + t[n / 2])),
        };
        Losses {
            lost: t.len(),
            finished: times.len(),
            median_s,
            range_s: t.first().zip(t.last()).map(|(a, b)| (*a, *b)),
        }
    }
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Summary {
    /// The build that wrote the summary, as every report names it.
    #[serde(flatten)]
    pub provenance: Provenance,
    pub study: String,
    pub definition_hash: String,
    pub horizon_s: f64,
    pub members: usize,
    pub recorded: usize,
    /// Some member has no record (`recorded < members`): a shard, an interrupted study, a
    /// merge with `--partial`. False in summaries written before it was recorded.
    #[serde(default)]
    pub partial: bool,
    /// The cells with a record; those without one (a shard's, an interrupted study's) are only
    /// counted.
    pub cells: Vec<Cell>,
    pub cells_without_records: usize,
    pub comparisons: Vec<Comparison>,
    /// Members per hour of one thread (the members' own wall times).
    pub members_per_thread_hour: f64,
    /// The runner's sessions (`sessions.json`) and what they add up to.
    pub throughput: Throughput,
    /// Cells of conventional SPH with eq. 14 nearest the paper's Fig. 3 behaviour, nearest
    /// first (at most 8; studies of the fig3 reproduction only): see [`fig3_distance`].
    pub nearest_fig3: Vec<Nearest>,
    /// The builds the member records come from (a resumed or merged study may hold several
    /// commits; one physics fingerprint means one set of trajectories). Empty in summaries
    /// written before it was recorded.
    #[serde(default)]
    pub record_builds: Vec<RecordBuild>,
    /// What the page draws and shows, computed here; not part of `summary.json`.
    #[serde(skip)]
    pub page: PageData,
}

/// The page's data besides the cells: the study file as `study.json` holds it, the survival
/// curves per value of the `survival_by` axis, and the heat map over two axes.
#[derive(Clone, Debug, Default)]
pub struct PageData {
    /// `study.json` whole (the definition and the build that wrote it).
    pub head: Option<StudyHeader>,
    /// (`axis = value`, its curve) per value of the axis, pooled over the others.
    pub survival: Option<(String, Vec<(String, KaplanMeier)>)>,
    pub heatmap: Option<Heatmap>,
    /// With `heatmap_value = "both"`: the median onsets over the same sides (`heatmap` then
    /// holds the stable fractions).
    pub onset_heatmap: Option<Heatmap>,
}

/// A heat map over two axes of the steady fraction or of the median onset.
#[derive(Clone, Debug)]
pub struct Heatmap {
    pub x_axis: String,
    pub x_labels: Vec<String>,
    pub y_axis: String,
    pub y_labels: Vec<String>,
    /// Rows by y, columns by x; `None` where no member has a record; a median onset not
    /// reached is +inf.
    pub values: Vec<Vec<Option<f64>>>,
    /// The median onset (s) if true, else the fraction of the judged members steady to the end.
    pub onset: bool,
}

/// A build that wrote some of a study's member records.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct RecordBuild {
    pub git_commit: String,
    /// Its physics fingerprint ("none" for records written before it was recorded).
    pub physics: String,
    pub members: usize,
}

/// Wall time of the study's sessions against the members they ran.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Throughput {
    pub sessions: Vec<crate::study::Session>,
    pub wall_s: f64,
    pub members_run: usize,
    /// Members finished per hour of the sessions' wall time, on their threads.
    pub members_per_hour: f64,
    /// Members' run time over the sessions' thread time (wall time x jobs): the rest is the
    /// estimate, record writing and idle threads at the end.
    pub solver_share: f64,
}

impl Throughput {
    fn of(sessions: Vec<crate::study::Session>) -> Self {
        let wall_s: f64 = sessions.iter().map(|s| s.wall_s).sum();
        let thread_s: f64 = sessions.iter().map(|s| s.wall_s * s.jobs as f64).sum();
        let solver_s: f64 = sessions.iter().map(|s| s.solver_s).sum();
        let members_run = sessions.iter().map(|s| s.members_run).sum();
        Throughput {
            wall_s,
            members_run,
            members_per_hour: members_run as f64 * 3600.0 / wall_s,
            solver_share: solver_s / thread_s,
            sessions,
        }
    }
}

/// A cell and its distance from the paper's Fig. 3 behaviour.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Nearest {
    pub cell: String,
    pub paper_like: f64,
    pub linf_1s: Option<f64>,
    pub median_onset: Option<f64>,
    pub distance: f64,
}

/// How far a cell is from the paper's Fig. 3 (0 inside it): ln(L-inf median at 1 s / 5 %) where
/// above 5 %, plus the log distance of the median drift onset from [`PAPER_ONSET_S`] (a median
/// not reached counts as the horizon, or as the window's end if the horizon falls short of it).
pub fn fig3_distance(linf_1s: Option<f64>, median_onset: Option<f64>, horizon: f64) -> f64 {
    let acc = linf_1s.map_or(f64::INFINITY, |e| (e / 0.05).ln().max(0.0));
    let (lo, hi) = PAPER_ONSET_S;
    let t = median_onset.unwrap_or(horizon.max(hi));
    let onset = if t < lo {
        (lo / t).ln()
    } else if t > hi {
        (t / hi).ln()
    } else {
        0.0
    };
    acc + onset
}

/// The onset observation of a finished, judged record: the drift onset, else the divergence,
/// as an event; otherwise censored at the end of its record.
fn observation(r: &MemberRecord) -> Option<Observation> {
    let d = &finished(r)?.drift;
    match (d.status, d.left_steady_s()) {
        _ if !d.held_steady() => None,
        (_, Some(t)) => Some(Observation { t, event: true }),
        (_, None) => Some(Observation {
            t: d.assessed_until_s,
            event: false,
        }),
    }
}

/// The report of a record whose member finished.
fn finished(r: &MemberRecord) -> Option<&RunReport> {
    (r.status == "finished")
        .then_some(r.report.as_ref())
        .flatten()
}

/// Does a member's cell match every (axis, value) of `sel`? The key `variant` matches the
/// member's one-at-a-time change ("base" for none).
fn selects(member: &MemberEntry, sel: &BTreeMap<String, Value>) -> bool {
    sel.iter().all(|(k, v)| match k.as_str() {
        "variant" => v.as_str() == Some(member.variant.as_str()),
        _ => member.values.get(k) == Some(v),
    })
}

/// Read `dir/study.json` and the member records of its definition (from `members/` and
/// `members.jsonl`); write `summary.json`. The page and its plots are
/// [`crate::output::summary_page`]'s.
pub fn summarize(dir: &Path) -> anyhow::Result<Summary> {
    let head: StudyHeader = read_json(&dir.join("study.json"))?;
    let records: BTreeMap<String, MemberRecord> = read_records(dir, &head.study.definition_hash)?
        .into_iter()
        .map(|(id, f)| (id, f.record))
        .collect();
    let summary = summary_of(&head, &records, crate::study::sessions(dir))?;
    write_json(&dir.join("summary.json"), &summary)?;
    Ok(summary)
}

/// The summary of a study from its definition, its member records by id (those of its
/// definition) and its sessions.
pub fn summary_of(
    head: &StudyHeader,
    records: &BTreeMap<String, MemberRecord>,
    sessions: Vec<Session>,
) -> anyhow::Result<Summary> {
    let study = &head.study;
    let hash = study.definition_hash.clone();
    let horizon = study.horizon_s;
    // The records keep a sample every record_interval_s.
    let interval = study.record_interval_s;
    let mut builds: BTreeMap<(String, String), usize> = BTreeMap::new();
    for r in records.values() {
        let physics = if r.provenance.physics.is_empty() {
            "none".to_string()
        } else {
            r.provenance.physics.to_string()
        };
        *builds
            .entry((r.provenance.git_commit.to_string(), physics))
            .or_insert(0) += 1;
    }
    let members = &study.members;
    let mut order: Vec<&str> = Vec::new();
    let mut by_cell: BTreeMap<&str, Vec<&MemberEntry>> = BTreeMap::new();
    for m in members {
        if !by_cell.contains_key(m.cell.as_str()) {
            order.push(&m.cell);
        }
        by_cell.entry(&m.cell).or_default().push(m);
    }
    let mut quantile_times = vec![1.0, 10.0, 30.0];
    quantile_times.retain(|&t| t < horizon - 1e-9);
    quantile_times.push(horizon);
    // The sample nearest t, within half a sample interval (a member's samples fall on its own
    // step grid).
    let tol = 0.5 * interval + 1e-12;
    let (mut total_wall, mut finished_n) = (0.0, 0usize);
    let mut cells_without_records = 0;
    let mut cells = Vec::new();
    let at = cell::Times {
        horizon,
        interval,
        tol,
        quantiles: &quantile_times,
    };
    for c in &order {
        match cell::cell_of(
            c,
            &by_cell[c],
            records,
            &at,
            &mut total_wall,
            &mut finished_n,
        )? {
            Some(cell) => cells.push(cell),
            // A shard's or an interrupted study's: counted, not tabulated.
            None => cells_without_records += 1,
        }
    }
    // Observations of the members a selection picks.
    let pick = |sel: &BTreeMap<String, Value>| -> Vec<Observation> {
        members
            .iter()
            .filter(|m| selects(m, sel))
            .filter_map(|m| records.get(&m.id))
            .filter_map(observation)
            .collect()
    };
    // The loss time (or none) of each finished member a selection picks.
    let lost = |sel: &BTreeMap<String, Value>| -> Losses {
        let times: Vec<Option<f64>> = members
            .iter()
            .filter(|m| selects(m, sel))
            .filter_map(|m| records.get(&m.id))
            .filter_map(finished)
            .map(|r| r.drift.divergence.as_ref().map(|d| d.t))
            .collect();
        Losses::of(&times)
    };
    let comparisons = comparisons(study, &pick, &lost)?;
    // Members steady to the end of their record, and those judged, of a selection.
    let steady = |sel: &BTreeMap<String, Value>| -> (usize, usize) {
        let ds: Vec<&sph_core::diagnostics::DriftVerdict> = members
            .iter()
            .filter(|m| selects(m, sel))
            .filter_map(|m| records.get(&m.id))
            .filter_map(finished)
            .map(|r| &r.drift)
            .filter(|d| d.status != sph_core::diagnostics::DriftStatus::TooShort)
            .collect();
        let held = ds
            .iter()
            .filter(|d| d.status == sph_core::diagnostics::DriftStatus::Steady)
            .count();
        (held, ds.len())
    };
    let page = page::page_data(head, &pick, &steady);
    let nearest_fig3 = nearest_fig3(study, &cells, horizon);
    let summary = Summary {
        provenance: Provenance::current(),
        study: study.name.clone(),
        definition_hash: hash,
        horizon_s: horizon,
        members: members.len(),
        recorded: records.len(),
        partial: records.len() < members.len(),
        cells,
        cells_without_records,
        comparisons,
        members_per_thread_hour: if total_wall > 0.0 {
            finished_n as f64 * 3600.0 / total_wall
        } else {
            f64::NAN
        },
        throughput: Throughput::of(sessions),
        nearest_fig3,
        record_builds: builds
            .into_iter()
            .map(|((git_commit, physics), members)| RecordBuild {
                git_commit,
                physics,
                members,
            })
            .collect(),
        page,
    };
    Ok(summary)
}

/// The log-rank comparisons of the study file, each side's members picked by `pick` (their
/// onset observations) and `lost` (their losses).
fn comparisons<M>(
    study: &Study<M>,
    pick: &dyn Fn(&BTreeMap<String, Value>) -> Vec<Observation>,
    lost: &dyn Fn(&BTreeMap<String, Value>) -> Losses,
) -> anyhow::Result<Vec<Comparison>> {
    study
        .compare
        .iter()
        .map(|c| {
            let (a, b) = (pick(&c.a), pick(&c.b));
            Ok(Comparison {
                name: c.name.clone(),
                a: serde_json::to_value(&c.a)?,
                b: serde_json::to_value(&c.b)?,
                n: [a.len(), b.len()],
                median_onset: [
                    kaplan_meier(&a, CONFIDENCE).median(),
                    kaplan_meier(&b, CONFIDENCE).median(),
                ],
                test: log_rank(&a, &b),
                lost: Some([lost(&c.a), lost(&c.b)]),
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()
}

/// The cells nearest the paper's Fig. 3 (a study of the fig3 reproduction's, the cells of its
/// method only), the most paper-like first, then by [`fig3_distance`]; at most 8.
fn nearest_fig3<M>(study: &Study<M>, cells: &[Cell], horizon: f64) -> Vec<Nearest> {
    let mut nearest_fig3: Vec<Nearest> = if study.reproduction == crate::setup::Which::Fig3 {
        cells
            .iter()
            .filter(|c| c.fig3_method)
            .map(|c| {
                let linf_1s = c
                    .linf
                    .iter()
                    .find(|q| (q.t - 1.0).abs() < 1e-9)
                    .and_then(|q| q.median);
                Nearest {
                    cell: c.cell.clone(),
                    paper_like: c.paper_like.estimate,
                    linf_1s,
                    median_onset: c.median_onset.estimate,
                    distance: fig3_distance(linf_1s, c.median_onset.estimate, horizon),
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    let like = |x: f64| if x.is_nan() { 0.0 } else { x };
    nearest_fig3.sort_by(|a, b| {
        like(b.paper_like)
            .total_cmp(&like(a.paper_like))
            .then(a.distance.total_cmp(&b.distance))
    });
    nearest_fig3.truncate(8);
    nearest_fig3
}

#[cfg(test)]
mod tests {
    use super::Losses;

    #[test]
    fn losses_count_the_lost_and_take_the_median_and_range_of_their_times() {
        let l = Losses::of(&[Some(3.0), None, Some(1.0), Some(2.0), None]);
        assert_eq!((l.lost, l.finished), (3, 5));
        assert_eq!(l.median_s, Some(2.0));
        assert_eq!(l.range_s, Some((1.0, 3.0)));
        // An even count: the middle two's mean.
        let l = Losses::of(&[Some(4.0), Some(1.0), Some(2.0), Some(10.0)]);
        assert_eq!(l.median_s, Some(3.0));
        let none = Losses::of(&[None, None]);
        assert_eq!(
            (none.lost, none.finished, none.median_s, none.range_s),
            (0, 2, None, None)
        );
    }
}
