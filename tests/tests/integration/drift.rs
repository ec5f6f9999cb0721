//! The drift detector on synthetic histories, one per case it must tell apart. Times are k / 10
//! (not k * 0.1) so that the sample at 7 s is exactly 7.0. The profile of a history is 40
//! bands at 1 - e(t) (plus noise where stated), so that its departure from the 1-2 s mean is
//! |e(t) - mean of e over 1-2 s|.

use sph_core::diagnostics::{assess, Assessment, Divergence, DriftCriterion, DriftStatus, Watch};

const BANDS: usize = 40;

/// Samples every 0.1 s over [0, t_end] of the error e(t), v_y = 1e-3 v0 throughout.
fn history(t_end: f64, e: impl Fn(f64) -> f64) -> Vec<Watch> {
    (0..=(t_end * 10.0).round() as usize)
        .map(|k| k as f64 / 10.0)
        .map(|t| Watch {
            t,
            linf_rel: e(t),
            vy_rms_rel: 1e-3,
            profile: vec![1.0 - e(t); BANDS],
        })
        .collect()
}

fn judge(h: &[Watch]) -> Assessment {
    assess(h, &DriftCriterion::default(), None)
}

#[test]
fn the_default_criterion_is_the_documented_one_and_bad_values_are_named() {
    let c = DriftCriterion::default();
    assert_eq!(
        (
            c.developed_s,
            c.reference_from_s,
            c.reference_to_s,
            c.accuracy_tol,
            c.departure_tol,
            c.return_fraction,
            c.persist_s,
            c.trend_confidence
        ),
        (1.0, 1.0, 2.0, 0.05, 0.01, 0.5, 2.0, 0.95)
    );
    assert!(c.validate().is_ok());
    let bad = DriftCriterion {
        departure_tol: f64::NAN,
        ..c
    };
    let err = bad.validate().unwrap_err();
    assert_eq!(err.field, "drift.departure_tol", "{err}");
    let bad = DriftCriterion {
        reference_to_s: 0.5,
        ..c
    };
    assert_eq!(bad.validate().unwrap_err().field, "drift.reference_to_s");
    // Every parameter is written into the verdict.
    let v = judge(&history(15.0, |_| 0.01)).verdict;
    assert_eq!(v.criterion, c);
    assert!(v.criterion_text.contains("0.01 v0"), "{}", v.criterion_text);
}

#[test]
fn a_flat_accurate_history_is_stable() {
    let a = judge(&history(15.0, |_| 0.01));
    let v = &a.verdict;
    assert_eq!(v.status, DriftStatus::Stable, "{v:?}");
    assert_eq!((v.onset_s, v.onset_confirmed), (None, None));
    let acc = v.accuracy.as_ref().unwrap();
    assert_eq!((acc.reference_median, acc.accurate), (0.01, true));
    // (The reference mean of eleven equal values is that value to rounding.)
    assert!(v.max_departure.unwrap() < 1e-15, "{:?}", v.max_departure);
    assert!(!v.trend.as_ref().unwrap().rising);
    assert_eq!(v.assessed_until_s, 15.0);
    assert_eq!(v.summary, "stable");
    // One departure per sample, none before the flow developed.
    assert_eq!(a.departure.len(), 151);
    assert!(a.departure[..10].iter().all(|d| d.is_nan()));
    assert!(a.departure[10..].iter().all(|&d| d < 1e-15));
}

#[test]
fn a_large_flat_error_is_stable_about_a_wrong_state() {
    let v = judge(&history(15.0, |t| if t < 0.95 { 0.8 } else { 0.14 })).verdict;
    assert_eq!(v.status, DriftStatus::StableWrongState, "{v:?}");
    assert!(!v.accuracy.as_ref().unwrap().accurate);
    assert!(
        v.summary.contains("wrong state") && v.summary.contains("14.0 %"),
        "{}",
        v.summary
    );
}

#[test]
fn a_large_developed_error_does_not_lift_the_bar() {
    // 4.9 % over 1-2 s, then 14 % from 5 s on. A threshold scaled by the baseline (3 x 4.9 %)
    // would call this stable; the departure from the developed state is 9.1 % of v0.
    let v = judge(&history(15.0, |t| if t < 5.0 { 0.049 } else { 0.14 })).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{v:?}");
    assert_eq!((v.onset_s, v.onset_confirmed), (Some(5.0), Some(true)));
    assert!(
        v.accuracy.as_ref().unwrap().accurate,
        "accurate when developed"
    );
    // The same jump from a wrong developed state is a drift too, and says both.
    let v = judge(&history(15.0, |t| if t < 5.0 { 0.3 } else { 0.6 })).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{v:?}");
    assert!(v.summary.contains("drifting from 5.0 s") && v.summary.contains("wrong state"));
}

#[test]
fn slow_growth_from_one_percent_is_drift_and_a_rising_trend() {
    // 1 % to 2 s, then + 0.3 % of v0 per second: the departure passes 1 % at 5.33 s, long
    // before the error reaches a 5 % floor (at 15.3 s, after this record ends).
    let e = |t: f64| 0.01 + 0.003 * (t - 2.0).max(0.0);
    let v = judge(&history(15.0, e)).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{v:?}");
    assert_eq!(v.onset_s, Some(5.4));
    let tr = v.trend.as_ref().unwrap();
    assert!(tr.rising, "{tr:?}");
    assert!(
        tr.ci_low > 0.0 && (tr.slope_per_s - 0.003).abs() < 1e-12,
        "{tr:?}"
    );
    // Half that rate for a shorter record: the departure stays under 1 % (0.75 % at 7 s), the
    // verdict is stable, and the trend says rising.
    let slow = |t: f64| 0.01 + 0.0015 * (t - 2.0).max(0.0);
    let v = judge(&history(7.0, slow)).verdict;
    assert_eq!(v.status, DriftStatus::Stable, "{v:?}");
    assert!(v.trend.as_ref().unwrap().rising, "{:?}", v.trend);
}

#[test]
fn growth_in_the_last_window_is_reported_unconfirmed() {
    // Above from 14.8 s to the end (15.0 s): shorter than persist_s, but not hidden.
    let v = judge(&history(15.0, |t| if t >= 14.75 { 0.2 } else { 0.01 })).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{v:?}");
    assert_eq!((v.onset_s, v.onset_confirmed), (Some(14.8), Some(false)));
    assert!(v.summary.contains("unconfirmed"), "{}", v.summary);
    // A single last sample is not enough to report.
    let v = judge(&history(15.0, |t| if t >= 14.95 { 0.2 } else { 0.01 })).verdict;
    assert_eq!(v.status, DriftStatus::Stable, "{v:?}");
}

#[test]
fn spikes_and_excursions_that_return_are_not_drift() {
    let v = judge(&history(15.0, |t| if t == 7.0 { 0.5 } else { 0.01 })).verdict;
    assert_eq!(v.status, DriftStatus::Stable, "one-sample spike: {v:?}");
    // Five seconds at 20 % of v0 off, then back: an excursion, not a drift.
    let v = judge(&history(15.0, |t| {
        if (5.0..10.0).contains(&t) {
            0.2
        } else {
            0.01
        }
    }))
    .verdict;
    assert_eq!(v.status, DriftStatus::Stable, "5 s excursion: {v:?}");
    assert!((v.max_departure.unwrap() - 0.19).abs() < 1e-12);
    // Noise about the tolerance (departure 0.6-1.4 % of v0) that dips below the return level
    // (0.5 %) now and then is not drift either...
    let v = judge(&history(15.0, |t| {
        let k = (t * 10.0).round() as i64;
        0.01 + if t < 2.05 {
            0.0
        } else if k % 10 == 0 {
            0.004
        } else {
            0.006 + 0.008 * ((k % 7) as f64 / 6.0)
        }
    }))
    .verdict;
    assert_eq!(
        v.status,
        DriftStatus::Stable,
        "noise about the tolerance: {v:?}"
    );
    // ...but a departure that rises past 1 % and never falls back to 0.5 % is, from its first
    // crossing after the last return.
    let v = judge(&history(15.0, |t| {
        if t < 6.0 {
            0.01
        } else if t < 6.95 {
            0.023
        } else {
            0.017
        }
    }))
    .verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{v:?}");
    assert_eq!((v.onset_s, v.onset_confirmed), (Some(6.0), Some(true)));
}

#[test]
fn the_start_up_transient_is_not_drift() {
    let v = judge(&history(15.0, |t| if t < 0.95 { 0.8 } else { 0.01 })).verdict;
    assert_eq!(v.status, DriftStatus::Stable, "{v:?}");
}

#[test]
fn noisy_but_stationary_is_stable() {
    // Each band and v_y jitter by up to +-0.4 % of v0 about a 2 % error (a fixed LCG).
    let mut state = 12345u64;
    let mut noise = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.008
    };
    let h: Vec<Watch> = (0..=300)
        .map(|k| k as f64 / 10.0)
        .map(|t| Watch {
            t,
            linf_rel: 0.02 + noise().abs(),
            vy_rms_rel: 0.01 + noise(),
            profile: (0..BANDS).map(|_| 0.98 + noise()).collect(),
        })
        .collect();
    let v = judge(&h).verdict;
    assert_eq!(v.status, DriftStatus::Stable, "{v:?}");
    let d = v.max_departure.unwrap();
    assert!(d > 0.004 && d < 0.01, "departure {d}");
    assert!(!v.trend.as_ref().unwrap().rising, "{:?}", v.trend);
}

#[test]
fn a_change_in_v_y_alone_is_drift() {
    // The profile holds; the cross-channel velocity grows from 0.1 % to 5 % of v0 at 8 s.
    let h: Vec<Watch> = history(15.0, |_| 0.01)
        .into_iter()
        .map(|w| Watch {
            vy_rms_rel: if w.t >= 8.0 { 0.05 } else { 1e-3 },
            ..w
        })
        .collect();
    let v = judge(&h).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{v:?}");
    assert_eq!(v.onset_s, Some(8.0));
}

#[test]
fn nan_in_the_record_is_divergence() {
    for field in ["linf", "vy"] {
        let h: Vec<Watch> = history(15.0, |_| 0.01)
            .into_iter()
            .map(|w| {
                let bad = w.t >= 6.0;
                Watch {
                    linf_rel: if bad && field == "linf" {
                        f64::NAN
                    } else {
                        w.linf_rel
                    },
                    vy_rms_rel: if bad && field == "vy" {
                        f64::NAN
                    } else {
                        w.vy_rms_rel
                    },
                    ..w
                }
            })
            .collect();
        let a = judge(&h);
        let v = &a.verdict;
        assert_eq!(v.status, DriftStatus::Diverged, "{field}: {v:?}");
        let d = v.divergence.as_ref().unwrap();
        assert_eq!((d.t, d.step, d.particle), (6.0, None, None), "{field}");
        assert_eq!(v.onset_s, None, "{field}: stable up to the NaN");
        assert_eq!(a.departure.len(), h.len());
        assert!(a.departure[60..].iter().all(|d| d.is_nan()));
    }
}

#[test]
fn too_short_is_undetermined() {
    // Ends inside the reference window, or before persist_s (2 s) after it.
    for t_end in [0.5, 1.5, 2.3, 3.9] {
        let v = judge(&history(t_end, |_| 0.01)).verdict;
        assert_eq!(v.status, DriftStatus::Undetermined, "{t_end} s: {v:?}");
        assert!(v.summary.starts_with("undetermined"), "{}", v.summary);
    }
    let v = judge(&history(4.0, |_| 0.01)).verdict;
    assert_eq!(v.status, DriftStatus::Stable, "4 s: {v:?}");
}

#[test]
fn divergence_keeps_an_earlier_drift_onset() {
    let div = |t: f64| Divergence {
        t,
        step: Some((t * 1e4).round() as u64),
        kind: "escaped".into(),
        reason: "fluid particle 7 crossed a wall".into(),
        particle: Some(7),
    };
    let c = DriftCriterion::default();
    // Drift from 7 s, a particle through the wall at 9 s.
    let v = assess(
        &history(9.0, |t| if t >= 7.0 { 0.2 } else { 0.01 }),
        &c,
        Some(div(9.0)),
    )
    .verdict;
    assert_eq!(v.status, DriftStatus::Diverged);
    assert_eq!(v.onset_s, Some(7.0));
    assert_eq!(v.divergence, Some(div(9.0)));
    assert_eq!(v.summary, "diverged at 9.00 s, after drifting from 7.0 s");
    // Diverged at 3.3 s on a flat history: no drift before it.
    let v = assess(&history(3.3, |_| 0.01), &c, Some(div(3.3))).verdict;
    assert_eq!((v.status, v.onset_s), (DriftStatus::Diverged, None));
    assert!(v.accuracy.as_ref().unwrap().accurate);
    // Before the flow developed: no accuracy, no onset, still diverged.
    let v = assess(&history(0.5, |_| 0.01), &c, Some(div(0.5))).verdict;
    assert_eq!(v.status, DriftStatus::Diverged);
    assert_eq!((v.onset_s, v.accuracy.is_none()), (None, true));
    assert_eq!(v.summary, "diverged at 0.50 s");
}
