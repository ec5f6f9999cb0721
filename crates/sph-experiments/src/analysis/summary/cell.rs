//! One cell of a study summarized: its verdict counts and fractions, its onset survival, its
//! error quantiles and band, its members' rows, Table 1's claim and the vortex's figures.

use super::claim::claim;
use super::vortex::vortex_cell;
use super::{
    finished, observation, Cell, Checkpoint, ErrorQuantiles, MemberRow, CHECKPOINTS_S, CLASSES,
    CONFIDENCE, LOST_ERROR, VORTEX_TIMES_S,
};
use crate::analysis::classify::{fig3_class, Facts, Fig3Class};
use crate::analysis::scene::vortex;
use crate::analysis::stats::{kaplan_meier, quantile, wilson};
use crate::records::RunReport;
use crate::study::{MemberEntry, MemberRecord};
use sph_core::diagnostics::Sample;
use sph_core::scene::SceneKind;
use sph_core::{Scheme, Viscosity};
use std::collections::BTreeMap;

/// The times a cell is read at.
pub struct Times<'a> {
    /// The study's horizon (s).
    pub horizon: f64,
    /// The records' sample interval (s).
    pub interval: f64,
    /// Half a sample interval: a member's samples fall on its own step grid.
    pub tol: f64,
    /// The times of the error quantiles.
    pub quantiles: &'a [f64],
}

/// The cell `c` of the members `ms`, from those of their records in `records`; `None` where
/// none has one. Each finished member's wall time is added to `total_wall` and counted in
/// `finished_n`, in member order.
pub fn cell_of(
    c: &str,
    ms: &[&MemberEntry],
    records: &BTreeMap<String, MemberRecord>,
    at: &Times,
    total_wall: &mut f64,
    finished_n: &mut usize,
) -> anyhow::Result<Option<Cell>> {
    let (horizon, interval, tol) = (at.horizon, at.interval, at.tol);
    let recs: Vec<&MemberRecord> = ms.iter().filter_map(|m| records.get(&m.id)).collect();
    if recs.is_empty() {
        return Ok(None);
    }
    let mut counts: BTreeMap<String, usize> = CLASSES.iter().map(|k| (k.to_string(), 0)).collect();
    let mut errors = 0;
    let mut verdicts: BTreeMap<Fig3Class, usize> = BTreeMap::new();
    let (mut acc_yes, mut acc_n, mut paper) = (0, 0, 0);
    let mut obs = Vec::new();
    let mut wall = 0.0;
    for r in &recs {
        let Some(rep) = finished(r) else {
            errors += 1;
            continue;
        };
        let d = &rep.drift;
        *counts.entry(d.status.name().to_string()).or_insert(0) += 1;
        // Accurate and paper-like by the one rule the search uses too.
        let v = fig3_class(Facts::of(d));
        *verdicts.entry(v).or_insert(0) += 1;
        if v.judged() {
            acc_n += 1;
            acc_yes += usize::from(v.accurate());
            paper += usize::from(v == Fig3Class::PaperLike);
        }
        wall += rep.perf.wall_s;
        *total_wall += rep.perf.wall_s;
        *finished_n += 1;
        obs.extend(observation(r));
    }
    let judged: usize = counts
        .iter()
        .filter(|(k, _)| k.as_str() != "too-short")
        .map(|(_, v)| v)
        .sum();
    let fractions = CLASSES[..5]
        .iter()
        .map(|k| (k.to_string(), wilson(counts[*k], judged, CONFIDENCE)))
        .collect();
    let km = kaplan_meier(&obs, CONFIDENCE);
    let reports: Vec<&RunReport> = recs.iter().filter_map(|r| r.report.as_ref()).collect();
    let linf = at
        .quantiles
        .iter()
        .map(|&t| error_quantiles(&reports, t, tol))
        .collect();
    let band = band(&reports, horizon, interval, tol);
    let decaying = recs.iter().any(|r| r.member.config.scene.decays());
    let mut times: Vec<f64> = if decaying {
        [1.0].into_iter().chain(VORTEX_TIMES_S).collect()
    } else {
        CHECKPOINTS_S.to_vec()
    };
    times.retain(|&t| t < horizon - 1e-9);
    times.push(horizon);
    let member_rows = ms
        .iter()
        .filter_map(|m| Some(member_row(m, records.get(&m.id)?, &times, tol)))
        .collect();
    let n_rec = recs.len();
    let vortex = decaying.then(|| vortex_cell(&recs, horizon, tol)).flatten();
    Ok(Some(Cell {
        vortex,
        claim: claim(&recs, horizon, tol),
        member_rows,
        cell: c.to_string(),
        values: serde_json::to_value(&ms[0].values)?,
        members: ms.len(),
        recorded: n_rec,
        counts,
        errors,
        fractions,
        verdicts,
        accurate: wilson(acc_yes, acc_n, CONFIDENCE),
        paper_like: wilson(paper, acc_n, CONFIDENCE),
        fig3_method: recs.iter().all(|r| {
            let c = &r.member.config;
            c.scheme == Scheme::Sph
                && c.viscosity == Viscosity::Stress
                && c.scene.kind == SceneKind::Poiseuille
        }),
        median_onset: km.median(),
        onset: km,
        linf,
        band,
        wall_s: wall,
        mean_wall_s: wall / (n_rec - errors).max(1) as f64,
        member_ids: ms.iter().map(|m| m.id.clone()).collect(),
    }))
}

/// The 10 %, 50 % and 90 % quantiles of the L-inf error at `t` over the reports that reached it.
fn error_quantiles(reports: &[&RunReport], t: f64, tol: f64) -> ErrorQuantiles {
    let v: Vec<f64> = reports
        .iter()
        .filter_map(|r| r.sample_reached(t, tol).map(|s| s.linf_rel))
        .collect();
    ErrorQuantiles {
        t,
        n: v.len(),
        q10: quantile(&v, 0.1),
        median: quantile(&v, 0.5),
        q90: quantile(&v, 0.9),
    }
}

/// The L-inf error's band at every record sample to the horizon: (t, 10 %, 50 %, 90 %). A member
/// lost by t counts as beyond every error from its loss on ([`LOST_ERROR`]), so that the band is
/// never the survivors' alone: a quantile the lost reach is drawn at the top of the axis. A
/// member whose record ended healthy before t is left out.
fn band(reports: &[&RunReport], horizon: f64, interval: f64, tol: f64) -> super::Band {
    let steps = (horizon / interval).round().max(0.0) as usize;
    (0..=steps)
        .filter_map(|k| {
            let t = k as f64 * interval;
            let v: Vec<f64> = reports
                .iter()
                .filter_map(|r| match r.sample_near(t, tol) {
                    Some(s) => Some(s.linf_rel),
                    None => r
                        .drift
                        .diverged_at_s()
                        .filter(|&d| d <= t + tol)
                        .map(|_| LOST_ERROR),
                })
                .collect();
            Some((
                t,
                quantile(&v, 0.1)?,
                quantile(&v, 0.5)?,
                quantile(&v, 0.9)?,
            ))
        })
        .collect()
}

/// One member's row: its verdict, onset, loss, speed and errors at the checkpoint `times`.
fn member_row(m: &MemberEntry, r: &MemberRecord, times: &[f64], tol: f64) -> MemberRow {
    let rep = r.report.as_ref();
    let drift = rep.map(|x| &x.drift);
    let at = |f: fn(&Sample) -> f64, t: f64| rep.and_then(|x| x.sample_reached(t, tol)).map(f);
    MemberRow {
        id: m.id.clone(),
        seed: Some(m.seed),
        status: match (r.status.as_str(), drift) {
            ("finished", Some(d)) => d.status.name().to_string(),
            ("finished", None) => "too-short".to_string(),
            _ => "error".to_string(),
        },
        onset_s: drift
            .filter(|d| d.held_steady())
            .and_then(|d| d.left_steady_s()),
        lost_s: drift.and_then(|d| d.divergence.as_ref().map(|x| x.t)),
        lost_kind: drift.and_then(|d| d.divergence.as_ref().map(|x| x.kind.to_string())),
        v0: rep.map(|x| x.case.v0),
        wall_s: rep.map(|x| x.perf.wall_s),
        at: times
            .iter()
            .map(|&t| Checkpoint {
                t,
                linf_rel: at(|s| s.linf_rel, t),
                vmax: at(|s| s.vmax, t),
                l1_speed: rep
                    .and_then(|x| x.sample_reached(t, tol))
                    .and_then(|s| s.l1_speed),
            })
            .collect(),
        vortex: rep.filter(|_| r.status == "finished").and_then(vortex),
    }
}
