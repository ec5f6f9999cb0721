//! The drift detector: when does a developed flow leave its steady state?
//!
//! Criterion (defaults): the flow has developed by t = 1 s (one viscous time l^2/nu: the slowest
//! transient mode has decayed to exp(-pi^2) = 5e-5 of its start). The threshold is
//! max(5 %, 3 x the median L-infinity error over 1-2 s), the developed state's own level; onset
//! is the first sample time t >= 1 s at which the L-infinity error exceeds the threshold and
//! stays above it for 0.5 s. A run that stopped unhealthy (NaN, a particle through a wall) is
//! "diverged" at its last time. A run can be stable about a wrong state (a flow that froze):
//! `accurate_when_developed` says whether the baseline itself is within the 5 % floor.

use serde::{Deserialize, Serialize};

/// Parameters of the criterion.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriftCriterion {
    /// The flow counts as developed from this time (s).
    pub developed_s: f64,
    /// Window of the baseline median (s).
    pub baseline_from_s: f64,
    pub baseline_to_s: f64,
    /// Threshold floor (relative error).
    pub floor: f64,
    /// Threshold factor on the baseline median.
    pub factor: f64,
    /// How long the error must stay above the threshold (s).
    pub persist_s: f64,
}

impl Default for DriftCriterion {
    fn default() -> Self {
        DriftCriterion {
            developed_s: 1.0,
            baseline_from_s: 1.0,
            baseline_to_s: 2.0,
            floor: 0.05,
            factor: 3.0,
            persist_s: 0.5,
        }
    }
}

impl DriftCriterion {
    pub fn describe(&self) -> String {
        format!(
            "onset = first t >= {} s at which linf_rel > max({}, {} x median(linf_rel over {}-{} s)) and stays above for {} s; NaN or a particle through a wall = diverged",
            self.developed_s, self.floor, self.factor, self.baseline_from_s, self.baseline_to_s, self.persist_s
        )
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DriftStatus {
    Stable,
    Drifted,
    Diverged,
}

/// The detector's verdict on a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DriftVerdict {
    pub status: DriftStatus,
    /// Drift onset or divergence time (s).
    pub onset_s: Option<f64>,
    /// The threshold in force (relative error); `None` if the run never developed.
    pub threshold: Option<f64>,
    /// Median L-infinity error over the baseline window.
    pub baseline_median: Option<f64>,
    /// Did the developed flow agree with the analytic one (baseline median <= floor)? A run can
    /// be "stable" about a wrong state: this says whether the state it holds is right.
    pub accurate_when_developed: Option<bool>,
    pub criterion: String,
    /// Time the run stopped unhealthy (s), if it did.
    pub diverged_at_s: Option<f64>,
    /// Last sample time the verdict covers (s).
    pub assessed_until_s: f64,
}

/// Strictly above the threshold (a NaN error is not).
fn exceeds(e: f64, th: f64) -> bool {
    e > th
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Judge a run from its (t, linf_rel) samples, in time order. `diverged_at` is the time the
/// run stopped unhealthy, if it did.
pub fn assess(
    samples: &[(f64, f64)],
    c: &DriftCriterion,
    diverged_at: Option<f64>,
) -> DriftVerdict {
    let until = samples.last().map_or(0.0, |s| s.0);
    let eps = 1e-9;
    let developed: Vec<(f64, f64)> = samples
        .iter()
        .cloned()
        .filter(|s| s.0 >= c.developed_s - eps)
        .collect();
    let mut base: Vec<f64> = developed
        .iter()
        .filter(|s| s.0 <= c.baseline_to_s + eps && s.0 >= c.baseline_from_s - eps)
        .map(|s| s.1)
        .collect();
    if base.is_empty() {
        base = developed.iter().map(|s| s.1).collect();
    }
    let baseline = median(base.into_iter().filter(|v| v.is_finite()).collect());
    let threshold = baseline.map(|m| c.floor.max(c.factor * m));
    let mut verdict = DriftVerdict {
        status: DriftStatus::Stable,
        onset_s: None,
        threshold,
        baseline_median: baseline,
        accurate_when_developed: baseline.map(|m| m <= c.floor),
        criterion: c.describe(),
        diverged_at_s: diverged_at,
        assessed_until_s: until,
    };
    if let Some(th) = threshold {
        'outer: for (k, &(t, e)) in developed.iter().enumerate() {
            if !exceeds(e, th) {
                continue;
            }
            // The error must stay above for persist_s, within the samples we have.
            if developed.last().is_none_or(|l| l.0 < t + c.persist_s - eps) {
                break;
            }
            for &(t2, e2) in &developed[k..] {
                if t2 > t + c.persist_s + eps {
                    break;
                }
                if !exceeds(e2, th) {
                    continue 'outer;
                }
            }
            verdict.status = DriftStatus::Drifted;
            verdict.onset_s = Some(t);
            break;
        }
    }
    if let Some(td) = diverged_at {
        // Keep an earlier drift onset; otherwise the divergence is the onset.
        verdict.status = DriftStatus::Diverged;
        verdict.onset_s = Some(verdict.onset_s.unwrap_or(td));
    }
    verdict
}
