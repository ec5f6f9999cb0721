//! The one classification of a run against the paper's Fig. 3 (the search's and the study
//! summaries'): the drift verdict, with the time a run that settled accurate left that state
//! (its drift onset, else its loss) placed against the paper's 5-20 s.

use sph_core::diagnostics::DriftStatus::{self, *};
use sph_experiments::analysis::classify::{fig3_class, Facts, Fig3Class};

fn v(accurate: Option<bool>, status: DriftStatus, left: Option<f64>) -> Fig3Class {
    fig3_class(Facts {
        status,
        accurate,
        left_s: left,
    })
}

#[test]
fn every_class_from_its_defining_verdict() {
    let ok = Some(true);
    let wrong = Some(false);
    // Lost before its settled state was judged, or lost from a wrong one.
    assert_eq!(v(None, Lost, Some(0.03)), Fig3Class::Lost);
    assert_eq!(v(wrong, Lost, Some(3.0)), Fig3Class::Lost);
    // The verdict's own classes.
    assert_eq!(v(None, TooShort, None), Fig3Class::TooShort);
    assert_eq!(v(wrong, Frozen, None), Fig3Class::Frozen);
    assert_eq!(v(wrong, WrongState, Some(7.0)), Fig3Class::WrongState);
    assert_eq!(v(ok, Steady, None), Fig3Class::Steady);
    // Settled accurate, then left: by when, a loss counting as the leaving when no drift
    // came first, an earlier drift deciding over a later loss.
    assert_eq!(v(ok, Drifting, Some(4.9)), Fig3Class::LeavesEarly);
    assert_eq!(v(ok, Lost, Some(3.0)), Fig3Class::LeavesEarly);
    assert_eq!(v(ok, Drifting, Some(5.0)), Fig3Class::PaperLike);
    assert_eq!(v(ok, Drifting, Some(20.0)), Fig3Class::PaperLike);
    assert_eq!(v(ok, Lost, Some(12.0)), Fig3Class::PaperLike);
    assert_eq!(v(ok, Drifting, Some(20.1)), Fig3Class::LeavesLate);
    assert_eq!(v(ok, Lost, Some(25.0)), Fig3Class::LeavesLate);
}

#[test]
fn judged_and_accurate_partition_the_classes() {
    for x in Fig3Class::ALL {
        // Accurate only where judged; judged but not accurate only for frozen and wrong state.
        assert!(!x.accurate() || x.judged(), "{x:?}");
        assert_eq!(
            x.judged() && !x.accurate(),
            matches!(x, Fig3Class::WrongState | Fig3Class::Frozen),
            "{x:?}"
        );
    }
    assert_eq!(Fig3Class::ALL.iter().filter(|x| x.judged()).count(), 6);
}

#[test]
fn an_older_summary_classes_read_in_today_names() {
    for (old, new) in [
        ("diverged-early", Fig3Class::Lost),
        ("wrong-from-start", Fig3Class::WrongState),
        ("early-drift", Fig3Class::LeavesEarly),
        ("late-drift", Fig3Class::LeavesLate),
        ("accurate", Fig3Class::Steady),
    ] {
        let got: Fig3Class = serde_json::from_str(&format!("\"{old}\"")).unwrap();
        assert_eq!(got, new, "{old}");
    }
    for (old, new) in [
        ("stable", Steady),
        ("stable-wrong-state", WrongState),
        ("diverged", Lost),
        ("undetermined", TooShort),
    ] {
        let got: DriftStatus = serde_json::from_str(&format!("\"{old}\"")).unwrap();
        assert_eq!(got, new, "{old}");
    }
}
