//! The drift detector on synthetic histories, one per behaviour it must tell apart. Times are
//! k / 10 (not k * 0.1) so that the sample at 7 s is exactly 7.0. A history is the L-inf error
//! e(t) over v0 alone unless a test says otherwise; its largest speed is v0 (the flow moves).

use sph_core::diagnostics::{assess, Assessment, Divergence, DriftCriterion, DriftStatus, Watch};

/// Samples every 0.1 s over [0, t_end] of the L-inf error e(t), the largest speed at v0.
fn history(t_end: f64, mut e: impl FnMut(f64) -> f64) -> Vec<Watch> {
    (0..=(t_end * 10.0).round() as usize)
        .map(|k| k as f64 / 10.0)
        .map(|t| Watch {
            vmax_rel: Some(1.0),
            ..Watch::linf(t, e(t))
        })
        .collect()
}

fn judge(h: &[Watch]) -> Assessment {
    assess(h, &DriftCriterion::default(), None)
}

/// A fixed LCG's noise, uniform in [-a, a].
fn noise(seed: u64, a: f64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * a
    }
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
            c.trend_confidence,
            c.noise_z,
            c.frozen_below
        ),
        (1.0, 1.0, 2.0, 0.05, 0.01, 0.5, 2.0, 0.95, 3.0, 0.05)
    );
    assert!(c.validate().is_ok());
    for (bad, field) in [
        (
            DriftCriterion {
                departure_tol: f64::NAN,
                ..c
            },
            "drift.departure_tol",
        ),
        (
            DriftCriterion {
                reference_to_s: 0.5,
                ..c
            },
            "drift.reference_to_s",
        ),
        (DriftCriterion { noise_z: -1.0, ..c }, "drift.noise_z"),
        (
            DriftCriterion {
                frozen_below: 1.5,
                ..c
            },
            "drift.frozen_below",
        ),
    ] {
        assert_eq!(bad.validate().unwrap_err().field, field);
    }
    // The parameters added since the criterion entered study member ids are written only
    // where they differ from their defaults, so those ids stand.
    let json = serde_json::to_string(&c).unwrap();
    assert!(
        !json.contains("noise_z") && !json.contains("frozen_below"),
        "{json}"
    );
    let set = serde_json::to_string(&DriftCriterion { noise_z: 2.0, ..c }).unwrap();
    assert!(set.contains("\"noise_z\":2.0"), "{set}");
    // Every parameter is in the verdict's sentence.
    let v = judge(&history(15.0, |_| 0.01)).verdict;
    assert_eq!(v.criterion, c);
    for part in ["0.01 + 3 sigma", "confirmed after 2 s", "<= 0.05", "< 0.05"] {
        assert!(
            v.criterion_text.contains(part),
            "{part}: {}",
            v.criterion_text
        );
    }
}

#[test]
fn a_flat_accurate_history_is_steady_to_its_end() {
    let a = judge(&history(15.0, |_| 0.01));
    let v = &a.verdict;
    assert_eq!(v.status, DriftStatus::Steady, "{v:?}");
    assert_eq!(
        (v.onset_s, v.onset_confirmed, v.rising_from_s),
        (None, None, None)
    );
    let acc = v.accuracy.as_ref().unwrap();
    assert_eq!((acc.reference_median, acc.accurate), (0.01, true));
    assert_eq!(
        (v.settled_s, v.noise, v.tolerance),
        (Some(1.0), Some(0.0), Some(0.01))
    );
    assert_eq!(v.summary, "steady to 15 s");
    // One departure per sample, none before the flow developed, zero after.
    assert_eq!(a.departure.len(), 151);
    assert!(a.departure[..10].iter().all(|d| d.is_nan()));
    assert!(a.departure[10..].iter().all(|&d| d == 0.0));
}

#[test]
fn a_large_settled_error_is_a_wrong_state_and_a_flow_at_rest_is_frozen() {
    let v = judge(&history(15.0, |t| if t < 0.95 { 0.8 } else { 0.14 })).verdict;
    assert_eq!(v.status, DriftStatus::WrongState, "{v:?}");
    assert!(
        v.summary.starts_with("wrong state to 15 s") && v.summary.contains("14.0 %"),
        "{}",
        v.summary
    );
    // Known once the reference window is, before a drift could be: 3 s is enough.
    let v = judge(&history(3.0, |_| 0.14)).verdict;
    assert_eq!(v.status, DriftStatus::WrongState, "{}", v.summary);
    // The literal lattice: the error of a flow that never moves is the whole profile.
    let frozen: Vec<Watch> = history(15.0, |t| 1.0 - (-t).exp())
        .into_iter()
        .map(|w| Watch {
            vmax_rel: Some(1e-6),
            ..w
        })
        .collect();
    let v = judge(&frozen).verdict;
    assert_eq!(v.status, DriftStatus::Frozen, "{}", v.summary);
    assert!(v.summary.starts_with("frozen to 15 s"), "{}", v.summary);
}

#[test]
fn a_flow_that_freezes_after_settling_accurate_is_drifting() {
    let h: Vec<Watch> = history(20.0, |t| {
        0.01 + if t > 8.0 {
            1.0 - (-(t - 8.0)).exp()
        } else {
            0.0
        }
    })
    .into_iter()
    .map(|w| Watch {
        vmax_rel: Some(if w.t > 8.0 {
            (-(w.t - 8.0) * 3.0).exp()
        } else {
            1.0
        }),
        ..w
    })
    .collect();
    let v = judge(&h).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{}", v.summary);
    // 1 - e^{-(t - 8)} passes 1 % at 8.01 s: the first sample after is 8.1 s.
    assert_eq!(v.onset_s, Some(8.1), "{}", v.summary);
}

#[test]
fn a_slow_slide_is_caught_once_it_has_moved_one_percent() {
    // 1 % to 2 s, then + 0.3 % of v0 per second: 1 % above its settled level after 3.33 s,
    // at 5.33 s; the first sample past it is 5.4 s.
    let e = |t: f64| 0.01 + 0.003 * (t - 2.0).max(0.0);
    let v = judge(&history(15.0, e)).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{v:?}");
    assert_eq!((v.onset_s, v.onset_confirmed), (Some(5.4), Some(true)));
    let r = v.rise.as_ref().unwrap();
    assert_eq!(r.channel, "linf");
    // At the end its level, the median of the last half-window (14.5-15 s, six samples: the
    // value at 14.75 s), is 3.825 % above its settled 1 %, risen over 9.6 s since the onset.
    assert!((r.size_at_end - 0.03825).abs() < 1e-12, "{r:?}");
    assert!((r.rate_per_s - 0.03825 / 9.6).abs() < 1e-12, "{r:?}");
    let tr = v.trend.as_ref().unwrap();
    assert!(tr.rising && (tr.slope_per_s - 0.003).abs() < 1e-3, "{tr:?}");
    assert!(
        v.summary.starts_with("drifting from 5.4 s"),
        "{}",
        v.summary
    );
    // Half the rate, for a shorter record: 0.75 % at 7 s, under the tolerance: steady.
    let slow = |t: f64| 0.01 + 0.0015 * (t - 2.0).max(0.0);
    let v = judge(&history(7.0, slow)).verdict;
    assert_eq!(v.status, DriftStatus::Steady, "{v:?}");
}

#[test]
fn settling_toward_the_exact_solution_is_not_drift_however_slow() {
    // Couette flow's way: 17.6 % at 1 s, falling with a 13 s time constant to 30 s.
    let v = judge(&history(30.0, |t| {
        0.03 + 0.146 * (-(t - 1.0).max(0.0) / 13.0).exp()
    }))
    .verdict;
    assert_ne!(v.status, DriftStatus::Drifting, "{}", v.summary);
    assert_eq!(v.onset_s, None);
    // Its settled time moves as late as the settling goes; judged on the record's last window.
    assert!(v.settled_s.unwrap() > 10.0, "{v:?}");
    // A fast settling into an accurate state: steady, settled from a later time.
    let v = judge(&history(20.0, |t| {
        0.01 + 0.1 * (-(t - 1.0).max(0.0) / 1.5).exp()
    }))
    .verdict;
    assert_eq!(v.status, DriftStatus::Steady, "{}", v.summary);
    assert!(v.settled_s.unwrap() > 2.0, "{v:?}");
    assert!(v.summary.contains("settled from"), "{}", v.summary);
}

#[test]
fn spikes_and_excursions_that_return_are_not_drift() {
    let v = judge(&history(15.0, |t| if t == 7.0 { 0.5 } else { 0.01 })).verdict;
    assert_eq!(v.status, DriftStatus::Steady, "one-sample spike: {v:?}");
    // Five seconds 19 % of v0 off, then back: an excursion, not a drift.
    let v = judge(&history(15.0, |t| {
        if (5.0..10.0).contains(&t) {
            0.2
        } else {
            0.01
        }
    }))
    .verdict;
    assert_eq!(v.status, DriftStatus::Steady, "5 s excursion: {v:?}");
    assert!((v.max_departure.unwrap() - 0.19).abs() < 1e-12);
    // ...but a rise past the tolerance that never falls back within the return band is, from
    // the first sample from which it held above the tolerance.
    let v = judge(&history(15.0, |t| {
        if t < 6.0 {
            0.01
        } else if t < 6.95 {
            0.03
        } else {
            0.027
        }
    }))
    .verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{v:?}");
    assert_eq!((v.onset_s, v.onset_confirmed), (Some(6.0), Some(true)));
}

#[test]
fn a_rise_in_the_last_two_seconds_is_reported_unconfirmed_not_as_a_drift() {
    let v = judge(&history(15.0, |t| if t >= 14.25 { 0.2 } else { 0.01 })).verdict;
    assert_eq!(v.status, DriftStatus::Steady, "{v:?}");
    assert_eq!((v.onset_s, v.onset_confirmed), (None, Some(false)));
    assert!(v.rising_from_s.is_some_and(|t| t > 14.0), "{v:?}");
    assert!(v.summary.contains("unconfirmed"), "{}", v.summary);
}

#[test]
fn the_tolerance_scales_with_the_run_own_noise() {
    // Noise of +-0.5 % of v0 about 1 %: a 1.5 % step at 8 s is within the noise-scaled
    // tolerance (1 % + 3 sigma), a 5 % one is not.
    let noisy = |jump: f64| {
        let mut n = noise(12345, 0.005);
        history(20.0, move |t| {
            0.02 + n() + if t >= 8.0 { jump } else { 0.0 }
        })
    };
    let v = judge(&noisy(0.015)).verdict;
    assert_eq!(v.status, DriftStatus::Steady, "{}", v.summary);
    let sigma = v.noise.unwrap();
    // Uniform noise of half-width a has sigma a / sqrt 3 = 0.29 %.
    assert!(sigma > 0.002 && sigma < 0.0045, "sigma {sigma}");
    assert!((v.tolerance.unwrap() - (0.01 + 3.0 * sigma)).abs() < 1e-15);
    let v = judge(&noisy(0.05)).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{}", v.summary);
    assert!((v.onset_s.unwrap() - 8.0).abs() <= 0.3, "{}", v.summary);
    // The noise is measured before the onset: the same record's noise is not the step's.
    assert!(v.noise.unwrap() < 0.0045, "{:?}", v.noise);
    // Without the noise's share and with a tenth of the floor, the same noise is a false
    // alarm: the scaling is what keeps it steady.
    let strict = DriftCriterion {
        noise_z: 0.0,
        departure_tol: 0.001,
        ..DriftCriterion::default()
    };
    let v = assess(&noisy(0.0), &strict, None).verdict;
    assert_ne!(v.status, DriftStatus::Steady, "{}", v.summary);
}

#[test]
fn a_change_in_v_y_alone_is_drift() {
    // The L-inf error of v_x holds; the RMS error of v_y grows from 0.1 % to 5 % at 8 s.
    let h: Vec<Watch> = history(15.0, |_| 0.01)
        .into_iter()
        .map(|w| Watch {
            vy_rms_rel: Some(if w.t >= 8.0 { 0.05 } else { 1e-3 }),
            ..w
        })
        .collect();
    let v = judge(&h).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{v:?}");
    assert_eq!(v.onset_s, Some(8.0));
    assert_eq!(v.rise.as_ref().unwrap().channel, "vy");
}

#[test]
fn a_departure_handed_between_the_watched_errors_stays_one_drift() {
    // A mode that moves the flow: v_y's error grows past the tolerance at 10 s, then falls
    // back as the L-inf error takes over from 12 s. Each alone returns within its band at
    // some time; together the run never does, and the drift is from 10 s.
    let h: Vec<Watch> = history(25.0, |t| 0.01 + if t >= 12.0 { 0.03 } else { 0.0 })
        .into_iter()
        .map(|w| Watch {
            vy_rms_rel: Some(if (10.0..14.0).contains(&w.t) {
                0.03
            } else {
                1e-3
            }),
            ..w
        })
        .collect();
    let v = judge(&h).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{}", v.summary);
    assert_eq!(v.onset_s, Some(10.0), "{}", v.summary);
    // The banded error's growth is watched the same way; a band settling toward the exact
    // solution (a negative growth) is not drift.
    let settling: Vec<Watch> = history(20.0, |_| 0.01)
        .into_iter()
        .map(|w| Watch {
            band_rel: (w.t >= 2.0).then(|| -0.001 * (w.t - 2.0)),
            ..w
        })
        .collect();
    assert_eq!(judge(&settling).verdict.status, DriftStatus::Steady);
    let growing: Vec<Watch> = history(20.0, |_| 0.01)
        .into_iter()
        .map(|w| Watch {
            band_rel: (w.t >= 2.0).then_some(if w.t >= 9.0 { 0.02 } else { 0.0 }),
            ..w
        })
        .collect();
    let v = judge(&growing).verdict;
    assert_eq!(
        (v.status, v.onset_s),
        (DriftStatus::Drifting, Some(9.0)),
        "{}",
        v.summary
    );
    assert_eq!(v.rise.as_ref().unwrap().channel, "band");
}

#[test]
fn nan_in_the_record_is_a_loss() {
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
                    vy_rms_rel: Some(if bad && field == "vy" { f64::NAN } else { 1e-3 }),
                    ..w
                }
            })
            .collect();
        let a = judge(&h);
        let v = &a.verdict;
        assert_eq!(v.status, DriftStatus::Lost, "{field}: {v:?}");
        let d = v.divergence.as_ref().unwrap();
        assert_eq!((d.t, d.step, d.particle), (6.0, None, None), "{field}");
        assert_eq!(v.onset_s, None, "{field}: steady up to the NaN");
        assert_eq!(a.departure.len(), h.len());
        assert!(a.departure[60..].iter().all(|d| d.is_nan()));
        assert!(v.summary.starts_with("lost at 6 s"), "{}", v.summary);
    }
}

#[test]
fn too_short_to_judge_a_drift_is_said_so() {
    // Ends inside the reference window, or before persist_s (2 s) after it.
    for t_end in [0.5, 1.5, 2.3, 3.9] {
        let v = judge(&history(t_end, |_| 0.01)).verdict;
        assert_eq!(v.status, DriftStatus::TooShort, "{t_end} s: {v:?}");
        assert!(v.summary.starts_with("too short"), "{}", v.summary);
    }
    let v = judge(&history(4.0, |_| 0.01)).verdict;
    assert_eq!(v.status, DriftStatus::Steady, "4 s: {v:?}");
    assert_eq!(v.summary, "steady to 4 s");
}

#[test]
fn a_loss_keeps_an_earlier_drift_onset_and_says_its_cause() {
    let div = |t: f64| Divergence {
        t,
        step: Some((t * 1e4).round() as u64),
        kind: "escaped".into(),
        reason: "fluid particle 7 crossed a wall".into(),
        particle: Some(7),
    };
    let c = DriftCriterion::default();
    // Drift from 7 s, a particle through the wall at 11 s.
    let v = assess(
        &history(11.0, |t| if t >= 7.0 { 0.2 } else { 0.01 }),
        &c,
        Some(div(11.0)),
    )
    .verdict;
    assert_eq!(v.status, DriftStatus::Lost);
    assert_eq!(v.onset_s, Some(7.0));
    assert_eq!(v.left_steady_s(), Some(7.0));
    assert_eq!(
        v.summary,
        "lost at 11 s (a particle through the wall), after drifting from 7 s"
    );
    // Lost with no drift before: the loss is when it left.
    let v = assess(&history(11.0, |_| 0.01), &c, Some(div(11.0))).verdict;
    assert_eq!((v.onset_s, v.left_steady_s()), (None, Some(11.0)));
    assert!(v.held_steady());
    assert_eq!(v.summary, "lost at 11 s (a particle through the wall)");
}

/// A study file's `[drift]` and `sphx drift --set` change a criterion by its own field names:
/// every parameter of `DriftCriterion::FIELDS`, and not `decaying`, which follows the scene.
#[test]
fn every_parameter_and_only_those_can_be_changed_by_name() {
    use sph_core::diagnostics::{DriftChanges, DriftCriterion};
    let base = DriftCriterion::for_scene(sph_core::scene::SceneKind::TaylorGreen);
    assert!(base.decaying);
    assert_eq!(DriftChanges::default().over(base), base);
    for (k, f) in DriftCriterion::FIELDS.iter().enumerate() {
        let x = 100.0 + k as f64;
        let mut c = DriftChanges::default();
        assert!(c.set(f, x), "{f}");
        let changed = c.over(base);
        assert!(changed.decaying, "{f}");
        assert_eq!(serde_json::to_value(changed).unwrap()[f], x, "{f}");
        // The serde form (a study file's) takes the same name.
        let doc = serde_json::json!({ *f: x });
        assert_eq!(
            serde_json::from_value::<DriftChanges>(doc).unwrap(),
            c,
            "{f}"
        );
    }
    assert!(!DriftChanges::default().set("decaying", 1.0));
    let doc = serde_json::json!({ "decaying": true });
    assert!(serde_json::from_value::<DriftChanges>(doc).is_err());
}
