//! Runs that blow up are results: `run_case` reports them as diverged, with the samples up to
//! the blow-up, and does not panic.
//!
//! dt = 5e-3 s is ~50x the explicit viscous limit 0.125 h^2 / nu ~ 9.5e-5 s and ~3x the
//! acoustic limit 0.25 h / c ~ 1.5e-3 s: the viscous modes grow by O(10) per step and a
//! particle leaves the channel within a few steps (observed: SPH after 3 steps, FPM after 7).
//! dt = 1e-3 s (10x the viscous limit) takes a few tens of steps, which gives a longer series.

use sph_core::diagnostics::DriftStatus;
use sph_core::system::Health;
use sph_core::{RunConfig, Scheme};
use sph_experiments::records::Outcome;
use sph_experiments::run::Progress;
use sph_experiments::run::{run_case, CaseSpec};

fn check_diverged(name: &str, mut cfg: RunConfig, t_end: f64, sample_interval: f64) {
    // The state's stable step is not checked here, so that the blow-up reaches the checks of
    // finiteness and of the walls (with it, it ends sooner: see the forced cases below).
    cfg.limits.step_floor = 0.0;
    let limits = cfg.step_limits();
    assert!(
        cfg.dt > 5.0 * limits.viscous,
        "{name}: the case is meant to be unstable"
    );
    let mut spec = CaseSpec::new(name, cfg, t_end);
    spec.sample_interval = sample_interval;
    let r = run_case(&spec, &Progress::hidden())
        .expect("a valid configuration runs, even if it diverges");
    assert_eq!(
        r.drift.status,
        DriftStatus::Lost,
        "{name}: outcome {}, drift {:?}",
        r.outcome,
        r.drift
    );
    // The step's check caught it: not a panic, and a kind that a blow-up can take.
    let Outcome::Diverged(health) = r.outcome else {
        panic!("{name}: outcome {}", r.outcome)
    };
    assert!(
        matches!(health, Health::NonFinite { .. } | Health::Escaped { .. }),
        "{name}: {health:?}"
    );
    let div = r
        .drift
        .divergence
        .as_ref()
        .expect("a diverged run says how it diverged");
    let onset = div.t;
    assert!(
        onset.is_finite() && onset > 0.0 && onset < t_end,
        "{name}: divergence at {onset}"
    );
    assert_eq!(div.step, Some(r.perf.steps), "{name}: divergence step");
    assert!(
        div.particle.is_some_and(|p| p < r.case.n_fluid)
            && div.particle == health.particle()
            && div.kind == health.kind()
            && r.outcome.to_string() == div.reason,
        "{name}: {div:?}"
    );
    assert_eq!(
        r.drift.onset_s, None,
        "{name}: the flow never developed, so no drift onset can be judged"
    );
    assert!(
        r.drift.summary.starts_with("lost at"),
        "{}",
        r.drift.summary
    );
    // The run stopped at the divergence: fewer steps than planned, the time of the last step.
    let planned = (t_end / cfg.dt).round() as u64;
    assert!(
        r.perf.steps < planned,
        "{name}: {} of {planned} steps",
        r.perf.steps
    );
    assert!(
        (r.perf.steps as f64 * cfg.dt - onset).abs() < 1e-9,
        "{name}: onset {onset} vs steps {}",
        r.perf.steps
    );
    // Samples: from t = 0, in time order, on the sampling grid, and the last one at the divergence.
    let s = &r.samples;
    assert!(s.len() >= 2, "{name}: {} samples", s.len());
    assert_eq!(s[0].t, 0.0, "{name}");
    assert!(
        s.windows(2).all(|w| w[0].t < w[1].t),
        "{name}: samples out of order"
    );
    let last = s.last().unwrap();
    assert!(
        (last.t - onset).abs() < 1e-9,
        "{name}: last sample at {} but divergence at {onset}",
        last.t
    );
    let every = (sample_interval / cfg.dt).round() as u64;
    for x in &s[..s.len() - 1] {
        let k = (x.t / cfg.dt).round() as u64;
        assert_eq!(k % every, 0, "{name}: sample at {} off the grid", x.t);
    }
    assert_eq!(
        s.len() as u64 - 1,
        (r.perf.steps - 1) / every + 1,
        "{name}: a sample is missing before the divergence"
    );
    // The blow-up is visible in the last sample, not in the first.
    // From rest: the only error at t = 0 is the analytic series' own tail (< 1e-9 v0).
    assert!(
        s[0].linf_rel < 1e-9,
        "{name}: error {} at t = 0",
        s[0].linf_rel
    );
    // (Written so that NaN counts as unhealthy.)
    let healthy =
        last.linf_rel < 0.05 && last.vy_rms_rel < 0.05 && last.rho_max - last.rho_min < 1.0;
    assert!(!healthy, "{name}: last sample looks healthy: {last:?}");
    assert!(
        r.case.dt_exceeds.iter().any(|n| n == "viscous"),
        "{name}: the report must say which limits dt exceeds: {:?}",
        r.case.dt_exceeds
    );
}

#[test]
fn sph_with_a_huge_time_step_diverges_and_is_reported() {
    check_diverged(
        "sph-dt5e-3",
        RunConfig {
            dt: 5e-3,
            ..RunConfig::default()
        },
        1.0,
        0.1,
    );
}

#[test]
fn fpm_with_a_huge_time_step_diverges_and_is_reported() {
    check_diverged(
        "fpm-dt5e-3",
        RunConfig {
            scheme: Scheme::Fpm,
            dt: 5e-3,
            ..RunConfig::default()
        },
        1.0,
        0.1,
    );
    // Sampling every step: the whole series up to the blow-up.
    check_diverged(
        "fpm-dt1e-3",
        RunConfig {
            scheme: Scheme::Fpm,
            dt: 1e-3,
            ..RunConfig::default()
        },
        1.0,
        1e-3,
    );
}
