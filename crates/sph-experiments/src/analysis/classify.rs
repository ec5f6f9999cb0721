//! The one classification of a run against the paper's Fig. 3 behaviour (Liu & Chang 2010,
//! Sec. 4.1: conventional SPH close to the analytic profile at about 1 s, visibly away from it
//! by 10 s), shared by the search and the study summaries.
//!
//! It refines the drift detector's verdict and nothing else ([`Facts::of`]): lost, frozen,
//! wrong state and too short are the verdict's own; a run that held an accurate settled
//! state is placed by when it left it (its drift onset, else the time it was lost): before
//! 5 s, within 5-20 s (the paper's behaviour), after 20 s, or not at all (steady).

use crate::records::RunReport;
use serde::Serialize;
use sph_core::diagnostics::{DriftStatus, DriftVerdict};

/// How a run compares with the paper's Fig. 3: the drift verdict, with the time a steady run
/// left its state placed against the paper's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fig3Class {
    /// Lost before it held an accurate settled state.
    #[serde(alias = "diverged-early")]
    Lost,
    /// Never developed (the literal lattice's pressure lock).
    Frozen,
    /// Settled on a state not within the accuracy tolerance (an older summary's
    /// "wrong-from-start" also counted the frozen).
    #[serde(alias = "wrong-from-start")]
    WrongState,
    /// Settled accurate, left it (drift or loss) before 5 s.
    #[serde(alias = "early-drift")]
    LeavesEarly,
    /// Settled accurate, left it between 5 and 20 s: the paper's behaviour.
    PaperLike,
    /// Settled accurate, left it after 20 s.
    #[serde(alias = "late-drift")]
    LeavesLate,
    /// Settled accurate and stayed to the end.
    #[serde(alias = "accurate")]
    Steady,
    /// Ended healthy before it could be judged.
    TooShort,
}

impl Fig3Class {
    /// Every class, in the order above.
    pub const ALL: [Fig3Class; 8] = [
        Fig3Class::Lost,
        Fig3Class::Frozen,
        Fig3Class::WrongState,
        Fig3Class::LeavesEarly,
        Fig3Class::PaperLike,
        Fig3Class::LeavesLate,
        Fig3Class::Steady,
        Fig3Class::TooShort,
    ];

    /// The settled state was judged.
    pub fn judged(self) -> bool {
        !matches!(self, Fig3Class::Lost | Fig3Class::TooShort)
    }

    /// Settled accurate, whatever came after.
    pub fn accurate(self) -> bool {
        matches!(
            self,
            Fig3Class::LeavesEarly
                | Fig3Class::PaperLike
                | Fig3Class::LeavesLate
                | Fig3Class::Steady
        )
    }

    /// The class's name in the records ("paper-like").
    pub fn name(self) -> &'static str {
        match self {
            Fig3Class::Lost => "lost",
            Fig3Class::Frozen => "frozen",
            Fig3Class::WrongState => "wrong-state",
            Fig3Class::LeavesEarly => "leaves-early",
            Fig3Class::PaperLike => "paper-like",
            Fig3Class::LeavesLate => "leaves-late",
            Fig3Class::Steady => "steady",
            Fig3Class::TooShort => "too-short",
        }
    }

    /// The class in a reader's words.
    pub fn words(self) -> String {
        let (a, b) = PAPER_ONSET;
        match self {
            Fig3Class::Lost => "lost before it settled".into(),
            Fig3Class::Frozen => "frozen".into(),
            Fig3Class::WrongState => "wrong state".into(),
            Fig3Class::LeavesEarly => format!("left its steady state before {a} s"),
            Fig3Class::PaperLike => format!("left its steady state at {a}-{b} s, as in Fig. 3"),
            Fig3Class::LeavesLate => format!("left its steady state after {b} s"),
            Fig3Class::Steady => "steady".into(),
            Fig3Class::TooShort => "too short".into(),
        }
    }
}

/// The drift onsets (s) of the paper's Fig. 3 behaviour: agreement to about 1 s, a visible
/// departure by 10 s (Liu & Chang 2010, Sec. 4.1), widened to 5-20 s.
pub const PAPER_ONSET: (f64, f64) = (5.0, 20.0);

/// What a class is made of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Facts {
    pub status: DriftStatus,
    /// The settled state within the accuracy tolerance; `None` where it was not judged.
    pub accurate: Option<bool>,
    /// When the run left its settled state: the drift onset, else the loss (s).
    pub left_s: Option<f64>,
}

impl Facts {
    /// The facts of a detector's verdict.
    pub fn of(d: &DriftVerdict) -> Facts {
        Facts {
            status: d.status,
            accurate: d.accurate(),
            left_s: d.left_steady_s(),
        }
    }
}

/// The class of the facts.
pub fn fig3_class(f: Facts) -> Fig3Class {
    let placed = |t: f64| {
        if t < PAPER_ONSET.0 {
            Fig3Class::LeavesEarly
        } else if t <= PAPER_ONSET.1 {
            Fig3Class::PaperLike
        } else {
            Fig3Class::LeavesLate
        }
    };
    match f.status {
        DriftStatus::Lost if f.accurate == Some(true) => placed(f.left_s.unwrap_or(f64::INFINITY)),
        DriftStatus::Lost => Fig3Class::Lost,
        DriftStatus::Frozen => Fig3Class::Frozen,
        DriftStatus::WrongState => Fig3Class::WrongState,
        DriftStatus::Drifting => placed(f.left_s.unwrap_or(f64::INFINITY)),
        DriftStatus::Steady => Fig3Class::Steady,
        DriftStatus::TooShort => Fig3Class::TooShort,
    }
}

/// The class of one run.
pub fn classify(r: &RunReport) -> Fig3Class {
    fig3_class(Facts::of(&r.drift))
}

/// The L-inf error over v0 of the sample at time t, if the run got there.
pub fn error_at(r: &RunReport, t: f64) -> Option<f64> {
    r.sample_at(t).map(|s| s.linf_rel)
}
