//! The drift detector's labelled benchmark (`sphx drift-bench`): the synthetic histories at
//! both record spacings against the goal (no false alarm; every drift within 2 s of its true
//! time), the committed records against their labels (`experiments/drift/labels.toml`), and a
//! broken criterion that must be seen to fail.

use sph_core::diagnostics::{DriftCriterion, DriftStatus};
use sph_experiments::analysis::drift_bench::{
    run_synthetic, score_record, Expect, Rates, RecordLabel, MAX_DELAY_S,
};
use sph_experiments::records::{read_json, RunReport};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn at(rates: &[Rates], spacing_s: f64) -> &Rates {
    rates
        .iter()
        .find(|r| r.spacing_s == spacing_s)
        .unwrap_or_else(|| panic!("no rates at {spacing_s} s"))
}

/// The histories a rate counts that were not right, by name, for a failure's message.
fn wrong(h: &[sph_experiments::analysis::drift_bench::Scored], spacing_s: f64) -> Vec<String> {
    h.iter()
        .filter(|x| x.spacing_s == spacing_s && !x.right)
        .map(|x| format!("{} ({:?}): {}", x.name, x.truth_s, x.summary))
        .collect()
}

#[test]
fn sampled_every_tenth_of_a_second_no_false_alarm_and_every_drift_within_two_seconds() {
    let (rates, h) = run_synthetic(&DriftCriterion::default());
    let r = at(&rates, 0.1);
    // The set itself: a smaller one would pass more easily.
    assert_eq!((r.quiet, r.drifting, r.other), (96, 111, 28));
    assert_eq!(r.false_alarms, 0, "{:#?}", wrong(&h, 0.1));
    assert_eq!(r.detected, r.drifting, "{:#?}", wrong(&h, 0.1));
    assert_eq!(r.in_time, r.drifting, "{:#?}", wrong(&h, 0.1));
    assert!(r.max_delay_s.is_some_and(|d| d <= MAX_DELAY_S));
    assert_eq!(r.other_right, r.other, "{:#?}", wrong(&h, 0.1));
}

/// Measured: 0 false alarms of 96, 111 of 111 detected and 109 within 2 s (a 2 % step at 8 s
/// under noise 0.002 found at 15 s; a slide of 0.002 per s under noise 0.005 found 6.5 s
/// late).
#[test]
fn sampled_every_second_no_false_alarm_and_at_least_108_of_111_drifts_within_two_seconds() {
    let (rates, h) = run_synthetic(&DriftCriterion::default());
    let r = at(&rates, 1.0);
    assert_eq!((r.quiet, r.drifting, r.other), (96, 111, 28));
    assert_eq!(r.false_alarms, 0, "{:#?}", wrong(&h, 1.0));
    assert_eq!(r.detected, r.drifting, "{:#?}", wrong(&h, 1.0));
    assert!(
        r.in_time >= 108,
        "{} of 111: {:#?}",
        r.in_time,
        wrong(&h, 1.0)
    );
    assert_eq!(r.other_right, r.other, "{:#?}", wrong(&h, 1.0));
}

/// A criterion without its noise term and with a tolerance of 0.1 % of v0 under the noise of
/// the histories (up to 0.5 % of v0) calls quiet histories drifting (measured: 32 of 96 at
/// 0.1 s, 41 of 96 at 1 s): the benchmark sees a broken criterion.
#[test]
fn a_criterion_blind_to_the_noise_raises_false_alarms() {
    let broken = DriftCriterion {
        noise_z: 0.0,
        departure_tol: 0.001,
        ..DriftCriterion::default()
    };
    let (rates, h) = run_synthetic(&broken);
    for dt in [0.1, 1.0] {
        let r = at(&rates, dt);
        assert!(
            r.false_alarms >= 20,
            "{dt} s: {} false alarms of {}",
            r.false_alarms,
            r.quiet
        );
    }
    // The noiseless quiet histories stay quiet: the alarms are the noise's.
    assert!(h
        .iter()
        .filter(|x| x.expect == Expect::Steady && x.name.contains("sigma 0,"))
        .all(|x| x.status == DriftStatus::Steady));
}

/// The labels of `experiments/drift/labels.toml`, read by the command's own reader.
fn labelled() -> sph_experiments::analysis::drift_bench::Bench {
    sph_experiments::cli::drift_bench::bench(&root().join("experiments/drift/labels.toml"), &root())
        .unwrap()
}

#[test]
fn every_labelled_record_is_given_its_label() {
    let b = labelled();
    assert!(
        b.records.len() >= 12,
        "{} labelled records",
        b.records.len()
    );
    // Every verdict but too short is labelled at least once.
    for e in [
        Expect::Steady,
        Expect::Drifting,
        Expect::Lost,
        Expect::WrongState,
        Expect::Frozen,
    ] {
        assert!(b.records.iter().any(|r| r.expect == e), "no {e:?} record");
    }
    let wrong: Vec<String> = b
        .records
        .iter()
        .filter(|r| !r.right)
        .map(|r| {
            format!(
                "{}: labelled {:?} (onset in {:?}), called {}",
                r.record, r.expect, r.onset_window_s, r.summary
            )
        })
        .collect();
    assert!(wrong.is_empty(), "{wrong:#?}");
}

/// A label the record's trace contradicts is scored wrong: another verdict, or a drift's
/// window that misses its onset.
#[test]
fn a_wrong_label_is_scored_wrong() {
    let read = |p: &str| -> RunReport { read_json(&root().join(p)).unwrap() };
    let label = |record: &str, expect, onset_s| RecordLabel {
        record: record.into(),
        expect,
        onset_s,
        why: String::new(),
    };
    let steady = "reports/fig6/fig6.json";
    assert!(score_record(&label(steady, Expect::Steady, None), read(steady)).right);
    assert!(!score_record(&label(steady, Expect::Drifting, None), read(steady)).right);
    let drifting = "reports/scenes/kolmogorov/run.json";
    let s = score_record(
        &label(drifting, Expect::Drifting, Some([1.0, 5.0])),
        read(drifting),
    );
    assert_eq!(s.status, DriftStatus::Drifting);
    assert!(!s.right, "onset {:?} outside 1-5 s", s.onset_s);
}
