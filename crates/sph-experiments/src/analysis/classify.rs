//! The one classification of a run against the paper's Fig. 3 behaviour (Liu & Chang 2010,
//! Sec. 4.1: conventional SPH close to the analytic profile at about 1 s, visibly away from it
//! by 10 s), shared by the search and the study summaries.
//!
//! It is made from the drift detector's verdict alone ([`Facts::of`]): whether the developed
//! flow is accurate (the median L-inf error over the reference window, 1-2 s by default, within
//! the criterion's `accuracy_tol`, 5 % of v0), the drift onset, and the divergence, which counts
//! as the onset when no drift came first (as in the studies' survival curves, where either ends
//! a member's stable time).

use crate::records::RunReport;
use serde::Serialize;
use sph_core::diagnostics::{DriftStatus, DriftVerdict};

/// How a run compares with the paper's Fig. 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Blew up (NaN, a particle through a wall, a state out of bounds) before the flow
    /// developed: before 1 s, or before the detector could judge its accuracy.
    DivergedEarly,
    /// The developed flow is not accurate: wrong before any disorder (e.g. the frozen lattice).
    WrongFromStart,
    /// Accurate once developed, drift onset before 5 s.
    EarlyDrift,
    /// Accurate once developed, drift onset between 5 and 20 s: the paper's behaviour.
    PaperLike,
    /// Accurate once developed, drift onset after 20 s.
    LateDrift,
    /// Accurate once developed and no drift to the end.
    Accurate,
    /// Ended healthy before the detector could judge the developed flow: too short to say.
    TooShort,
}

impl Verdict {
    /// Every verdict, in the order above.
    pub const ALL: [Verdict; 7] = [
        Verdict::DivergedEarly,
        Verdict::WrongFromStart,
        Verdict::EarlyDrift,
        Verdict::PaperLike,
        Verdict::LateDrift,
        Verdict::Accurate,
        Verdict::TooShort,
    ];

    /// The developed flow's accuracy was judged (the run lived through the reference window).
    pub fn judged(self) -> bool {
        !matches!(self, Verdict::DivergedEarly | Verdict::TooShort)
    }

    /// Accurate once developed, whatever came after.
    pub fn accurate(self) -> bool {
        matches!(
            self,
            Verdict::EarlyDrift | Verdict::PaperLike | Verdict::LateDrift | Verdict::Accurate
        )
    }
}

/// The time (s) by which the flow counts as developed: a divergence before it is early.
pub const DEVELOPED_S: f64 = 1.0;
/// The drift onsets (s) of the paper's Fig. 3 behaviour: agreement to about 1 s, a visible
/// departure by 10 s (Liu & Chang 2010, Sec. 4.1), widened to 5-20 s.
pub const PAPER_ONSET: (f64, f64) = (5.0, 20.0);

/// What a verdict is made of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Facts {
    /// The developed flow within the accuracy tolerance; `None` where the detector could not
    /// judge it (the run ended before the reference window did).
    pub accurate: Option<bool>,
    pub status: DriftStatus,
    /// The drift onset (s), if any.
    pub onset_s: Option<f64>,
    /// The time of the divergence (s), if the run diverged.
    pub diverged_s: Option<f64>,
}

impl Facts {
    /// The facts of a detector's verdict.
    pub fn of(d: &DriftVerdict) -> Facts {
        Facts {
            accurate: d.accuracy.as_ref().map(|a| a.accurate),
            status: d.status,
            onset_s: d.onset_s,
            diverged_s: d.diverged_at_s(),
        }
    }
}

/// The verdict of the facts.
pub fn verdict(f: Facts) -> Verdict {
    match (f.accurate, f.onset_s.or(f.diverged_s), f.diverged_s) {
        (_, _, Some(t)) if t < DEVELOPED_S => Verdict::DivergedEarly,
        (None, _, Some(_)) => Verdict::DivergedEarly,
        (None, _, None) => Verdict::TooShort,
        (Some(false), _, _) => Verdict::WrongFromStart,
        (_, Some(t), _) if t < PAPER_ONSET.0 => Verdict::EarlyDrift,
        (_, Some(t), _) if t <= PAPER_ONSET.1 => Verdict::PaperLike,
        (_, Some(_), _) => Verdict::LateDrift,
        (_, None, _) if f.status == DriftStatus::Undetermined => Verdict::TooShort,
        (_, None, _) => Verdict::Accurate,
    }
}

/// The verdict of one run.
pub fn classify(r: &RunReport) -> Verdict {
    verdict(Facts::of(&r.drift))
}

/// The L-inf error over v0 of the sample at time t, if the run got there.
pub fn error_at(r: &RunReport, t: f64) -> Option<f64> {
    r.sample_at(t).map(|s| s.linf_rel)
}
