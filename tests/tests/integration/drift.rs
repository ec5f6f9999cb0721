//! The drift detector on synthetic error series. Times are k / 10 (not k * 0.1) so that the
//! sample at 7 s is exactly 7.0.

use sph_core::diagnostics::{assess, DriftCriterion, DriftStatus};

/// Samples every 0.1 s over [0, 15] s of the error `e(t)`.
fn series(e: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    (0..=150)
        .map(|k| k as f64 / 10.0)
        .map(|t| (t, e(t)))
        .collect()
}

fn crit() -> DriftCriterion {
    DriftCriterion::default()
}

#[test]
fn default_criterion_is_the_documented_one() {
    let c = crit();
    assert_eq!(
        (
            c.developed_s,
            c.baseline_from_s,
            c.baseline_to_s,
            c.floor,
            c.factor,
            c.persist_s
        ),
        (1.0, 1.0, 2.0, 0.05, 3.0, 0.5)
    );
    assert!(
        c.describe().contains("0.05") && c.describe().contains("0.5 s"),
        "{}",
        c.describe()
    );
}

#[test]
fn flat_series_is_stable() {
    let v = assess(&series(|_| 0.01), &crit(), None);
    assert_eq!(v.status, DriftStatus::Stable);
    assert_eq!(v.onset_s, None);
    assert_eq!(v.baseline_median, Some(0.01));
    // Threshold = max(floor 5 %, 3 x 1 %) = 5 %.
    assert_eq!(v.threshold, Some(0.05));
    assert_eq!(v.diverged_at_s, None);
    assert_eq!(v.assessed_until_s, 15.0);
}

#[test]
fn a_lasting_jump_is_drift_with_its_onset() {
    let v = assess(
        &series(|t| if t >= 7.0 { 0.2 } else { 0.01 }),
        &crit(),
        None,
    );
    assert_eq!(v.status, DriftStatus::Drifted, "{v:?}");
    assert_eq!(v.onset_s, Some(7.0));
    // A slow ramp through the threshold: onset at the first sample above 5 %.
    let v = assess(
        &series(|t| 0.01 * (1.0 + (t - 6.0).max(0.0) * 2.0)),
        &crit(),
        None,
    );
    assert_eq!(v.status, DriftStatus::Drifted, "{v:?}");
    let onset = v.onset_s.unwrap();
    assert!(
        (onset - 8.1).abs() < 1e-9,
        "ramp crosses 0.05 just after t = 8: onset {onset}"
    );
}

#[test]
fn a_single_spike_or_a_short_excursion_is_not_drift() {
    let v = assess(
        &series(|t| if t == 7.0 { 0.5 } else { 0.01 }),
        &crit(),
        None,
    );
    assert_eq!(v.status, DriftStatus::Stable, "one-sample spike: {v:?}");
    assert_eq!(v.onset_s, None);
    // Above for 0.4 s (< persist 0.5 s): not drift; for 0.5 s (7.0 ..= 7.5): drift.
    let v = assess(
        &series(|t| if (7.0..7.45).contains(&t) { 0.2 } else { 0.01 }),
        &crit(),
        None,
    );
    assert_eq!(v.status, DriftStatus::Stable, "0.4 s excursion: {v:?}");
    let v = assess(
        &series(|t| if (7.0..7.55).contains(&t) { 0.2 } else { 0.01 }),
        &crit(),
        None,
    );
    assert_eq!(v.status, DriftStatus::Drifted, "0.5 s excursion: {v:?}");
    assert_eq!(v.onset_s, Some(7.0));
    // A jump in the last 0.3 s cannot be confirmed as persistent within the samples.
    let v = assess(
        &series(|t| if t >= 14.75 { 0.2 } else { 0.01 }),
        &crit(),
        None,
    );
    assert_eq!(
        v.status,
        DriftStatus::Stable,
        "unconfirmed jump at the end: {v:?}"
    );
}

#[test]
fn start_up_errors_before_development_are_ignored() {
    // Large errors while the flow develops (t < 1 s) are the transient, not drift.
    let v = assess(
        &series(|t| if t < 0.95 { 0.8 } else { 0.01 }),
        &crit(),
        None,
    );
    assert_eq!(v.status, DriftStatus::Stable, "{v:?}");
}

#[test]
fn threshold_scales_with_the_baseline() {
    // Baseline 4 % over 1-2 s: threshold max(5 %, 12 %) = 12 %. A rise to 10 % is not drift,
    // a rise to 15 % is.
    let v = assess(
        &series(|t| if t < 7.0 { 0.04 } else { 0.10 }),
        &crit(),
        None,
    );
    assert_eq!(v.threshold, Some(3.0 * 0.04));
    assert_eq!(v.status, DriftStatus::Stable, "{v:?}");
    let v = assess(
        &series(|t| if t < 7.0 { 0.04 } else { 0.15 }),
        &crit(),
        None,
    );
    assert_eq!(v.status, DriftStatus::Drifted, "{v:?}");
    assert_eq!(v.onset_s, Some(7.0));
}

#[test]
fn divergence_is_diverged() {
    // Diverged at 3.3 s on an otherwise flat series: onset is the divergence.
    let s: Vec<(f64, f64)> = series(|_| 0.01)
        .into_iter()
        .filter(|p| p.0 <= 3.3)
        .collect();
    let v = assess(&s, &crit(), Some(3.3));
    assert_eq!(v.status, DriftStatus::Diverged);
    assert_eq!(v.onset_s, Some(3.3));
    assert_eq!(v.diverged_at_s, Some(3.3));
    // Diverged before the flow ever developed: no threshold, still diverged.
    let s: Vec<(f64, f64)> = series(|_| 0.01)
        .into_iter()
        .filter(|p| p.0 <= 0.5)
        .collect();
    let v = assess(&s, &crit(), Some(0.5));
    assert_eq!(v.status, DriftStatus::Diverged);
    assert_eq!(v.threshold, None);
    assert_eq!(v.onset_s, Some(0.5));
    // Drift first, divergence later: diverged, keeping the earlier drift onset.
    let s: Vec<(f64, f64)> = series(|t| if t >= 7.0 { 0.2 } else { 0.01 })
        .into_iter()
        .filter(|p| p.0 <= 9.0)
        .collect();
    let v = assess(&s, &crit(), Some(9.0));
    assert_eq!(v.status, DriftStatus::Diverged);
    assert_eq!(v.onset_s, Some(7.0));
    assert_eq!(v.diverged_at_s, Some(9.0));
}
