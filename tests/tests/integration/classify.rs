//! The one classification of a run against the paper's Fig. 3 (the search's and the study
//! summaries'): accurate once developed, then a drift onset between 5 and 20 s, a divergence
//! counting as the onset when no drift came first.

use sph_core::diagnostics::DriftStatus::{self, *};
use sph_experiments::analysis::classify::{verdict, Facts, Verdict};

fn v(accurate: Option<bool>, status: DriftStatus, onset: Option<f64>, div: Option<f64>) -> Verdict {
    verdict(Facts {
        accurate,
        status,
        onset_s: onset,
        diverged_s: div,
    })
}

#[test]
fn every_verdict_from_its_defining_history() {
    let ok = Some(true);
    let wrong = Some(false);
    // Blew up before the flow developed, with or without a judged accuracy.
    assert_eq!(v(None, Diverged, None, Some(0.03)), Verdict::DivergedEarly);
    assert_eq!(v(ok, Diverged, None, Some(0.99)), Verdict::DivergedEarly);
    assert_eq!(v(None, Diverged, None, Some(1.5)), Verdict::DivergedEarly);
    // Ended healthy before the detector could judge.
    assert_eq!(v(None, Undetermined, None, None), Verdict::TooShort);
    assert_eq!(v(ok, Undetermined, None, None), Verdict::TooShort);
    // Not accurate once developed, whatever follows.
    assert_eq!(
        v(wrong, StableWrongState, None, None),
        Verdict::WrongFromStart
    );
    assert_eq!(v(wrong, Drifting, Some(7.0), None), Verdict::WrongFromStart);
    assert_eq!(v(wrong, Diverged, None, Some(3.0)), Verdict::WrongFromStart);
    // Accurate: by the onset, the divergence counting as one when no drift came first.
    assert_eq!(v(ok, Drifting, Some(4.9), None), Verdict::EarlyDrift);
    assert_eq!(v(ok, Diverged, None, Some(3.0)), Verdict::EarlyDrift);
    assert_eq!(v(ok, Drifting, Some(5.0), None), Verdict::PaperLike);
    assert_eq!(v(ok, Drifting, Some(20.0), None), Verdict::PaperLike);
    // An earlier drift decides, not the later divergence.
    assert_eq!(v(ok, Diverged, Some(8.0), Some(25.0)), Verdict::PaperLike);
    assert_eq!(v(ok, Diverged, None, Some(12.0)), Verdict::PaperLike);
    assert_eq!(v(ok, Drifting, Some(20.1), None), Verdict::LateDrift);
    assert_eq!(v(ok, Diverged, None, Some(25.0)), Verdict::LateDrift);
    assert_eq!(v(ok, Stable, None, None), Verdict::Accurate);
}

#[test]
fn judged_and_accurate_partition_the_verdicts() {
    for x in Verdict::ALL {
        // Accurate only where judged; judged but not accurate only for the wrong state.
        assert!(!x.accurate() || x.judged(), "{x:?}");
        assert_eq!(
            x.judged() && !x.accurate(),
            x == Verdict::WrongFromStart,
            "{x:?}"
        );
    }
    assert_eq!(Verdict::ALL.iter().filter(|x| x.judged()).count(), 5);
}
