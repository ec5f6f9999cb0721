//! The one classification of a run against the paper's Fig. 3 behaviour, shared by the search
//! and the study summaries.

use crate::records::RunReport;
use serde::Serialize;
use sph_core::diagnostics::DriftStatus;

/// How a run compares with the paper's Fig. 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Blew up (NaN or a particle through a wall) before the flow developed (1 s).
    DivergedEarly,
    /// L-inf error above 5 % of v0 at 1 s: wrong before any disorder (e.g. the frozen lattice).
    WrongFromStart,
    /// Accurate at 1 s, drift onset before 5 s. Here and below, a run that diverges with no
    /// drift onset before it counts its divergence as the onset.
    EarlyDrift,
    /// Accurate at 1 s, drift onset between 5 and 20 s: the paper's behaviour.
    PaperLike,
    /// Accurate at 1 s, drift onset after 20 s.
    LateDrift,
    /// Accurate at 1 s and no drift to the end.
    Accurate,
    /// Ended (healthy) before 1 s, or before the detector could judge the developed flow: too
    /// short to say.
    TooShort,
}

/// The early-accuracy bound at 1 s and the onset window of the paper's drift (s).
pub const EARLY_TOLERANCE: f64 = 0.05;
pub const PAPER_ONSET: (f64, f64) = (5.0, 20.0);

/// The L-inf error over v0 of the sample at time t, if the run got there.
pub fn error_at(r: &RunReport, t: f64) -> Option<f64> {
    r.sample_at(t).map(|s| s.linf_rel)
}

/// Classify one run.
pub fn classify(r: &RunReport) -> Verdict {
    let d = &r.drift;
    classify_parts(error_at(r, 1.0), d.status, d.onset_s, d.diverged_at_s())
}

/// Classify from the L-inf error at 1 s, the detector's status, its drift onset and the
/// divergence time. A run that diverges with no drift onset before it counts its divergence
/// as the onset.
pub fn classify_parts(
    error_1s: Option<f64>,
    status: DriftStatus,
    onset: Option<f64>,
    diverged: Option<f64>,
) -> Verdict {
    match (error_1s, onset.or(diverged), diverged) {
        (_, _, Some(t)) if t < 1.0 => Verdict::DivergedEarly,
        (None, _, Some(_)) => Verdict::DivergedEarly,
        (None, _, None) => Verdict::TooShort,
        (Some(e), _, _) if e.is_nan() || e > EARLY_TOLERANCE => Verdict::WrongFromStart,
        (_, Some(t), _) if t < PAPER_ONSET.0 => Verdict::EarlyDrift,
        (_, Some(t), _) if t <= PAPER_ONSET.1 => Verdict::PaperLike,
        (_, Some(_), _) => Verdict::LateDrift,
        (_, None, _) if status == DriftStatus::Undetermined => Verdict::TooShort,
        (_, None, _) => Verdict::Accurate,
    }
}
