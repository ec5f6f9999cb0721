//! The search's classification of a run against the paper's Fig. 3: accurate to 5 % at 1 s, and
//! a drift onset between 5 and 20 s.

use sph_core::diagnostics::DriftStatus::{self, *};
use sph_experiments::analysis::classify::{classify_parts, Verdict};

fn v(e1: Option<f64>, status: DriftStatus, onset: Option<f64>, div: Option<f64>) -> Verdict {
    classify_parts(e1, status, onset, div)
}

#[test]
fn every_verdict_from_its_defining_history() {
    let ok = Some(0.03);
    // Blew up before the flow developed, with or without a sample at 1 s.
    assert_eq!(v(None, Diverged, None, Some(0.03)), Verdict::DivergedEarly);
    assert_eq!(v(ok, Diverged, None, Some(0.99)), Verdict::DivergedEarly);
    // Ended healthy before 1 s, or before the detector could judge.
    assert_eq!(v(None, Undetermined, None, None), Verdict::TooShort);
    assert_eq!(v(ok, Undetermined, None, None), Verdict::TooShort);
    // Wrong at 1 s, whatever follows; NaN at 1 s is wrong too.
    assert_eq!(
        v(Some(0.051), StableWrongState, None, None),
        Verdict::WrongFromStart
    );
    assert_eq!(
        v(Some(0.75), Drifting, Some(7.0), None),
        Verdict::WrongFromStart
    );
    assert_eq!(
        v(Some(f64::NAN), Diverged, None, Some(3.0)),
        Verdict::WrongFromStart
    );
    // Accurate at 1 s: by the onset, the divergence counting as one when no drift came first.
    assert_eq!(
        v(Some(0.05), Drifting, Some(4.9), None),
        Verdict::EarlyDrift
    );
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
