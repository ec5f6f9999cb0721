//! The drift detector validated like an instrument: a labelled benchmark of synthetic
//! histories (every kind of behaviour it must tell apart, at several noise levels and at the
//! two sample spacings the records keep, 0.1 s and 1 s) and of committed run records, each
//! with its expected verdict; scored by the false-alarm rate on the histories that do not
//! drift, and by the detection rate and the delay on those that do.
//!
//! A synthetic history is the L-inf error e(t) over v0 of a channel run (and its largest
//! speed, for the freeze), with Gaussian noise of standard deviation sigma drawn from a fixed
//! seed. A drift's true time is when its noise-free rise from the steady level first reaches
//! `departure_tol + noise_z sigma` (1 % of v0 past three standard deviations of the noise, at
//! the default criterion): the delay is the reported onset less that time.

use crate::records::RunReport;
use serde::{Deserialize, Serialize};
use sph_core::diagnostics::{assess, Divergence, DriftCriterion, DriftStatus, Watch};

/// What a history is, and so what the detector should say of it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Expect {
    /// Must not be called drifting or lost: steady, settling, bounded oscillation.
    Steady,
    /// Must be called drifting, from about its true time.
    Drifting,
    /// Must be called lost.
    Lost,
    /// Must be called wrong state.
    WrongState,
    /// Must be called frozen.
    Frozen,
}

impl Expect {
    pub fn status(self) -> DriftStatus {
        match self {
            Expect::Steady => DriftStatus::Steady,
            Expect::Drifting => DriftStatus::Drifting,
            Expect::Lost => DriftStatus::Lost,
            Expect::WrongState => DriftStatus::WrongState,
            Expect::Frozen => DriftStatus::Frozen,
        }
    }
}

/// One labelled history.
#[derive(Clone, Debug)]
pub struct Labelled {
    pub family: &'static str,
    pub name: String,
    pub expect: Expect,
    /// The true onset (s) of a drift, a freeze or a jump: when it has moved past its band.
    pub truth_s: Option<f64>,
    /// When the drift begins (s): an onset before it is an alarm before there is anything to
    /// see, not a detection.
    pub start_s: Option<f64>,
    pub watch: Vec<Watch>,
    pub divergence: Option<Divergence>,
}

/// The detector's answer on one history, against its label.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Scored {
    pub family: String,
    pub name: String,
    pub spacing_s: f64,
    pub expect: Expect,
    pub status: DriftStatus,
    pub truth_s: Option<f64>,
    pub onset_s: Option<f64>,
    /// Reported onset less the true time (s).
    pub delay_s: Option<f64>,
    /// The status is the label's (and a drift's onset within the allowed delay).
    pub right: bool,
    pub summary: String,
}

/// A deterministic normal variate stream (splitmix64, Box-Muller).
struct Normal(u64);

impl Normal {
    fn next_u(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u, v) = (self.next_u(), self.next_u());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// The horizon of the synthetic histories (s), as the paper's runs.
pub const T_END: f64 = 30.0;
/// The steady L-inf error of an accurate run (over v0).
pub const E0: f64 = 0.005;
/// The noise levels (standard deviation over v0).
pub const SIGMAS: [f64; 4] = [0.0, 0.0005, 0.002, 0.005];
/// Seeds per history.
pub const SEEDS: u64 = 3;
/// The largest onset delay allowed (s).
pub const MAX_DELAY_S: f64 = 2.0;

/// Samples of e(t) + 2 sigma (and the largest speed v(t), over v0) every `dt` over [0, T_END],
/// with the noise: the level lifted by two standard deviations keeps the noisy error
/// positive, as an L-inf error is, without folding the noise.
fn history(
    dt: f64,
    sigma: f64,
    seed: u64,
    e: &dyn Fn(f64) -> f64,
    speed: &dyn Fn(f64) -> f64,
) -> Vec<Watch> {
    let mut n = Normal(seed.wrapping_mul(0x2545f4914f6cdd1d) ^ 0x5851f42d4c957f2d);
    let steps = (T_END / dt).round() as usize;
    (0..=steps)
        .map(|k| {
            // k / m, not k * dt, so that whole seconds are exact.
            let t = k as f64 / (1.0 / dt).round();
            let x = (e(t) + 2.0 * sigma + sigma * n.next()).abs();
            Watch {
                vmax_rel: Some(speed(t)),
                ..Watch::linf(t, x)
            }
        })
        .collect()
}

/// The developed flow's start-up: the exact transient's error of a run that lags it, falling
/// from 1 at t = 0 to nothing by 1 s.
fn startup(t: f64) -> f64 {
    (-(t * 8.0)).exp()
}

/// Every synthetic labelled history at sample spacing `dt`, for the criterion `c`.
pub fn synthetic(dt: f64, c: &DriftCriterion) -> Vec<Labelled> {
    let mut out = Vec::new();
    let band = |sigma: f64| c.departure_tol + c.noise_z * sigma;
    let moving = |_t: f64| 1.0;
    for &sigma in &SIGMAS {
        for seed in 0..SEEDS {
            let mut add = |family: &'static str,
                           name: String,
                           expect: Expect,
                           truth: Option<(f64, f64)>,
                           e: &dyn Fn(f64) -> f64,
                           speed: &dyn Fn(f64) -> f64| {
                out.push(Labelled {
                    family,
                    name: format!("{name}, sigma {sigma}, seed {seed}"),
                    expect,
                    truth_s: truth.map(|t| t.1),
                    start_s: truth.map(|t| t.0),
                    watch: history(dt, sigma, seed, e, speed),
                    divergence: None,
                });
            };
            add(
                "steady",
                "steady".into(),
                Expect::Steady,
                None,
                &|t| E0 + startup(t),
                &moving,
            );
            for (a, tau) in [(0.04, 1.0), (0.04, 5.0), (0.03, 15.0), (0.15, 3.0)] {
                add(
                    "settling",
                    format!("settling by {a} with tau {tau} s"),
                    Expect::Steady,
                    None,
                    &move |t| E0 + startup(t) + a * (-(t - 1.0).max(0.0) / tau).exp(),
                    &moving,
                );
            }
            for (amp, period) in [(0.006, 2.0), (0.006, 10.0), (0.02, 5.0)] {
                add(
                    "oscillation",
                    format!("oscillation of {amp} every {period} s"),
                    Expect::Steady,
                    None,
                    &move |t| {
                        E0 + startup(t)
                            + amp * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * t / period).cos())
                    },
                    &moving,
                );
            }
            for (rate, t0) in [(0.002, 5.0), (0.005, 12.0), (0.02, 8.0), (0.1, 15.0)] {
                let truth = t0 + band(sigma) / rate;
                if truth + c.persist_s > T_END - 1.0 {
                    continue; // too slow to be seen in the record: not a label
                }
                add(
                    "slide",
                    format!("slide of {rate} per s from {t0} s"),
                    Expect::Drifting,
                    Some((t0, truth)),
                    &move |t| E0 + startup(t) + rate * (t - t0).max(0.0),
                    &moving,
                );
            }
            for g in [0.2, 0.5, 1.0] {
                // a e^{g (t - 2)} from 2 s, a = 1e-4: reaches the band at t_true.
                let a = 1e-4;
                let truth = 2.0 + (band(sigma) / a + 1.0).ln() / g;
                if truth + c.persist_s > T_END - 1.0 {
                    continue;
                }
                add(
                    "growth",
                    format!("exponential growth at {g} per s"),
                    Expect::Drifting,
                    Some((2.0, truth)),
                    &move |t| E0 + startup(t) + a * (((t - 2.0).max(0.0) * g).exp() - 1.0),
                    &moving,
                );
            }
            for (jump, t0) in [(0.02, 8.0), (0.1, 15.0)] {
                if jump < band(sigma) {
                    continue;
                }
                add(
                    "step",
                    format!("step of {jump} at {t0} s"),
                    Expect::Drifting,
                    Some((t0, t0)),
                    &move |t| E0 + startup(t) + if t >= t0 { jump } else { 0.0 },
                    &moving,
                );
            }
            // The flow stops at 10 s: its error climbs to the whole profile over one viscous
            // time, its largest speed falls to nothing.
            add(
                "freeze",
                "freeze at 10 s".into(),
                Expect::Drifting,
                // When the error has risen past the band: 1 - e^{-(t - 10)} = band.
                Some((10.0, 10.0 - (1.0 - band(sigma)).ln())),
                &|t| {
                    E0 + startup(t)
                        + if t > 10.0 {
                            1.0 - (-(t - 10.0)).exp()
                        } else {
                            0.0
                        }
                },
                &|t| {
                    if t > 10.0 {
                        (-(t - 10.0) * 3.0).exp()
                    } else {
                        1.0
                    }
                },
            );
            add(
                "wrong state",
                "a steady error of 10 %".into(),
                Expect::WrongState,
                None,
                &|t| 0.1 + startup(t),
                &moving,
            );
            add(
                "frozen",
                "never developed".into(),
                Expect::Frozen,
                None,
                &|_| 1.0,
                &|t| 1e-3 * (-t).exp(),
            );
        }
    }
    // A blow-up: growing, then a non-finite state at 14 s.
    for &sigma in &SIGMAS {
        let mut w = history(
            dt,
            sigma,
            7,
            &|t| E0 + startup(t) + 1e-4 * ((t - 2.0).max(0.0)).exp(),
            &|_| 1.0,
        );
        w.retain(|s| s.t <= 14.0 + 1e-9);
        if let Some(last) = w.last_mut() {
            last.linf_rel = f64::NAN;
        }
        out.push(Labelled {
            family: "blow-up",
            name: format!("blow-up at 14 s, sigma {sigma}"),
            expect: Expect::Lost,
            truth_s: None,
            start_s: None,
            watch: w,
            divergence: None,
        });
    }
    out
}

/// Score one labelled history.
pub fn score(h: &Labelled, c: &DriftCriterion, spacing_s: f64) -> Scored {
    let v = assess(&h.watch, c, h.divergence.clone()).verdict;
    let delay = match (h.truth_s, v.onset_s) {
        (Some(t), Some(o)) => Some(o - t),
        _ => None,
    };
    let early = matches!((h.start_s, v.onset_s), (Some(s), Some(o)) if o < s - 1e-9);
    let right = v.status == h.expect.status()
        && match h.expect {
            Expect::Drifting => !early && delay.is_some_and(|d| d <= MAX_DELAY_S + 1e-9),
            _ => true,
        };
    Scored {
        family: h.family.to_string(),
        name: h.name.clone(),
        spacing_s,
        expect: h.expect,
        status: v.status,
        truth_s: h.truth_s,
        onset_s: v.onset_s,
        delay_s: delay,
        right,
        summary: v.summary,
    }
}

/// A committed record's label: why, from its error trace.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordLabel {
    /// The record's path from the repository root.
    pub record: String,
    pub expect: Expect,
    /// For a drift: the window (s) its onset should fall in.
    #[serde(default)]
    pub onset_s: Option<[f64; 2]>,
    /// The label's reason, read from the record's error trace.
    pub why: String,
}

/// The labels file: `[[record]]` tables.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Labels {
    pub record: Vec<RecordLabel>,
}

/// The detector's answer on a committed record, against its label.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RecordScore {
    pub record: String,
    pub scene: String,
    pub expect: Expect,
    pub onset_window_s: Option<[f64; 2]>,
    pub why: String,
    pub status: DriftStatus,
    pub onset_s: Option<f64>,
    pub right: bool,
    pub summary: String,
}

/// Score a committed record (as it is judged from its own samples).
pub fn score_record(label: &RecordLabel, mut r: RunReport) -> RecordScore {
    crate::run::rejudge(&mut r);
    let v = &r.drift;
    let in_window = match (label.onset_s, v.left_steady_s()) {
        (Some([a, b]), Some(o)) => o >= a - 1e-9 && o <= b + 1e-9,
        (Some(_), None) => false,
        (None, _) => true,
    };
    RecordScore {
        record: label.record.clone(),
        scene: r.case.config.scene.kind.name().to_string(),
        expect: label.expect,
        onset_window_s: label.onset_s,
        why: label.why.clone(),
        status: v.status,
        onset_s: v.left_steady_s(),
        right: v.status == label.expect.status() && in_window,
        summary: v.summary.clone(),
    }
}

/// The rates of a set of scored histories.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Rates {
    pub spacing_s: f64,
    /// Histories that must not drift, and those called drifting or lost.
    pub quiet: usize,
    pub false_alarms: usize,
    /// Drifting histories, those called drifting, and those within the allowed delay.
    pub drifting: usize,
    pub detected: usize,
    pub in_time: usize,
    /// The onset delay (s) over the detected: median and largest; the earliest (a negative
    /// delay is an onset before the true time).
    pub median_delay_s: Option<f64>,
    pub max_delay_s: Option<f64>,
    pub min_delay_s: Option<f64>,
    /// The other labels (lost, wrong state, frozen): histories and those right.
    pub other: usize,
    pub other_right: usize,
}

pub fn rates(scored: &[Scored], spacing_s: f64) -> Rates {
    let s: Vec<&Scored> = scored.iter().filter(|x| x.spacing_s == spacing_s).collect();
    let quiet: Vec<&&Scored> = s.iter().filter(|x| x.expect == Expect::Steady).collect();
    let drifting: Vec<&&Scored> = s.iter().filter(|x| x.expect == Expect::Drifting).collect();
    let other: Vec<&&Scored> = s
        .iter()
        .filter(|x| !matches!(x.expect, Expect::Steady | Expect::Drifting))
        .collect();
    let mut delays: Vec<f64> = drifting
        .iter()
        .filter(|x| x.status == DriftStatus::Drifting)
        .filter_map(|x| x.delay_s)
        .collect();
    delays.sort_by(f64::total_cmp);
    Rates {
        spacing_s,
        quiet: quiet.len(),
        false_alarms: quiet
            .iter()
            .filter(|x| matches!(x.status, DriftStatus::Drifting | DriftStatus::Lost))
            .count(),
        drifting: drifting.len(),
        detected: drifting
            .iter()
            .filter(|x| x.status == DriftStatus::Drifting)
            .count(),
        in_time: drifting.iter().filter(|x| x.right).count(),
        median_delay_s: super::stats::quantile(&delays, 0.5),
        max_delay_s: delays.last().copied(),
        min_delay_s: delays.first().copied(),
        other: other.len(),
        other_right: other.iter().filter(|x| x.right).count(),
    }
}

/// The whole benchmark: every synthetic history at both spacings, and the labelled records.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Bench {
    /// The build that scored it (the detector is its code; the records it scores are
    /// judged again by it).
    #[serde(flatten)]
    pub provenance: crate::records::Provenance,
    pub criterion: DriftCriterion,
    pub max_delay_s: f64,
    pub rates: Vec<Rates>,
    pub histories: Vec<Scored>,
    pub records: Vec<RecordScore>,
}

/// The sample spacings of the records (s): a run's own, and a study member's record.
pub const SPACINGS: [f64; 2] = [0.1, 1.0];

/// Run the synthetic part of the benchmark.
pub fn run_synthetic(c: &DriftCriterion) -> (Vec<Rates>, Vec<Scored>) {
    let mut scored = Vec::new();
    for dt in SPACINGS {
        for h in synthetic(dt, c) {
            scored.push(score(&h, c, dt));
        }
    }
    let rates = SPACINGS.iter().map(|&dt| rates(&scored, dt)).collect();
    (rates, scored)
}
