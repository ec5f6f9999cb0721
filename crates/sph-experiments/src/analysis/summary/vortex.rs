//! A Taylor-Green cell's figures: its members' fitted decay rates against the exact one, the
//! speed's L1 error at chosen times, and its losses.

use super::finished;
use crate::analysis::scene::{vortex, Vortex};
use crate::analysis::stats::quantile;
use crate::records::RunReport;
use crate::study::MemberRecord;
use serde::Serialize;

/// A cell of Taylor-Green members by the field's two measures: the decay rate of the peak
/// speed fitted over each run ([`Vortex`]) and the L1 error of the speed at 2 s and at the
/// horizon.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct VortexCell {
    /// Members with a fit (kept to the horizon, three or more samples), of those finished.
    pub n: usize,
    pub finished: usize,
    /// The exact rate -8 pi^2 nu / L^2 (1/s).
    pub exact_decay: f64,
    /// Fitted over exact, less 1: the median and the range over the fitted members (none
    /// where every member was lost).
    pub decay_error: Option<Quantiles3>,
    /// The span of the members' fits (s): the earliest start and the latest end.
    pub fit_span_s: Option<(f64, f64)>,
    /// The L1 error of the speed at each of [`VORTEX_TIMES_S`] within the horizon and at the
    /// horizon: (t, members whose record reaches t, their median).
    pub l1: Vec<(f64, usize, Option<f64>)>,
    /// Members lost (a divergence) and the earliest loss (s).
    pub lost: usize,
    pub first_lost_s: Option<f64>,
}

/// A median with the range it comes from.
#[derive(Clone, Copy, Debug, Serialize, serde::Deserialize)]
pub struct Quantiles3 {
    pub min: f64,
    pub median: f64,
    pub max: f64,
}

/// The times a Taylor-Green cell's L1 error is kept at (s), besides the horizon: the 2 s of
/// the transport-velocity and EDAC papers' tables.
pub const VORTEX_TIMES_S: [f64; 1] = [2.0];

/// A Taylor-Green cell's figures from its finished members' records; `None` where none
/// finished. The decay rate is fitted for the members kept to the horizon only: a run lost
/// within the first moments leaves a fit over its last, blown-up samples, not a decay rate.
pub(super) fn vortex_cell(recs: &[&MemberRecord], horizon: f64, tol: f64) -> Option<VortexCell> {
    let reports: Vec<&RunReport> = recs.iter().filter_map(|r| finished(r)).collect();
    if reports.is_empty() {
        return None;
    }
    let losses: Vec<f64> = reports
        .iter()
        .filter_map(|r| r.drift.divergence.as_ref().map(|d| d.t))
        .collect();
    let fits: Vec<Vortex> = reports
        .iter()
        .filter(|r| r.drift.divergence.is_none())
        .filter_map(|r| vortex(r))
        .collect();
    let errs: Vec<f64> = fits.iter().map(Vortex::decay_error).collect();
    let mut times: Vec<f64> = VORTEX_TIMES_S
        .into_iter()
        .filter(|&t| t < horizon - 1e-9)
        .collect();
    times.push(horizon);
    let l1 = times
        .into_iter()
        .map(|t| {
            let v: Vec<f64> = reports
                .iter()
                .filter_map(|r| r.sample_reached(t, tol).and_then(|s| s.l1_speed))
                .collect();
            (t, v.len(), quantile(&v, 0.5))
        })
        .collect();
    let scene = reports[0].case.config.scene;
    Some(VortexCell {
        n: fits.len(),
        finished: reports.len(),
        exact_decay: sph_core::scene::taylor_green::decay_rate(scene.gap, scene.nu),
        decay_error: quantile(&errs, 0.5).map(|median| Quantiles3 {
            min: errs.iter().copied().fold(f64::INFINITY, f64::min),
            median,
            max: errs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }),
        fit_span_s: (!fits.is_empty()).then(|| {
            (
                fits.iter()
                    .map(|f| f.fit_from_s)
                    .fold(f64::INFINITY, f64::min),
                fits.iter()
                    .map(|f| f.fit_to_s)
                    .fold(f64::NEG_INFINITY, f64::max),
            )
        }),
        l1,
        lost: losses.len(),
        first_lost_s: losses.iter().copied().reduce(f64::min),
    })
}
