//! The drift detector: did the run settle on a correct state, and did it stay there?
//!
//! It watches the error against the exact solution, sample by sample: the L-infinity error
//! of the velocity over the scene's scale (v0, or the decaying vortex's current amplitude),
//! and where the record has them the RMS error and the RMS of v_y's error. The L-inf error
//! sees a handful of particles go wrong, which a band or a mean hides; the RMS error sees a
//! small coherent change of the whole profile under the L-inf error's particle noise. Each
//! watched series x(t) is judged on its own, and the earliest drift of any counts:
//!
//! - **Level**: a centred running median m(t) over the reference window's length (at least
//!   five samples), which follows a ramp without lag and ignores a spike.
//! - **Noise**: sigma, the run's own fluctuation before any drift: 1.4826 x the median of
//!   |x_k - the median of its window's other samples| (robust to a jump or a spike; a steady
//!   trend is not noise), measured from the developed time to the onset.
//! - **Tolerance**: `departure_tol` (an absolute floor, over the scale) plus `noise_z` sigma;
//!   the return band is `return_fraction` of it.
//! - **Settling**: the settled time t_s is the first time from `reference_from_s` after which
//!   the level never falls by more than the return band. Settling toward the exact solution,
//!   however slow, moves t_s later and is never drift; a run whose error is still falling at
//!   its end is "still settling".
//! - **Drift**: against the baseline b(t), the lowest level since t_s, the run drifts from the
//!   first time m - b exceeds the tolerance after which it never comes back within the return
//!   band (hysteresis: an excursion that returns is not drift), confirmed once it has held
//!   `persist_s`; a rise in the record's last `persist_s` is reported apart, unconfirmed. The
//!   direction is against the exact solution: only a growth of the error is drift.
//!
//! The method is a retrospective form of a one-sided change-point test (Page 1954's CUSUM
//! alarms on a mean's upward shift beyond an allowance k; here the allowance is the tolerance
//! and the reference follows the settling): see docs/drift-detector.md for the choice against
//! CUSUM, PELT (Killick et al. 2012) and Bayesian online change-point detection (Adams &
//! MacKay 2007).
//!
//! **Accuracy** is the median L-inf error over the reference window from t_s (its length is
//! `reference_to_s - reference_from_s`), accurate within `accuracy_tol`. **Frozen**: the
//! largest speed stays under `frozen_below` of the scale over that window (the flow never
//! developed).
//!
//! One verdict per run, the first that applies, in this order: lost (NaN, a particle out,
//! a limit; with its cause and any drift onset before it), frozen, wrong state (steady or not,
//! the settled state is not within `accuracy_tol`), drifting (onset, rate, size at the end),
//! steady (noting a late settling, a settling still under way, or an unconfirmed rise at the
//! end), too short (the record ends before `reference_to_s + persist_s`). Every verdict names
//! the time it holds to.
//!
//! Beside the verdict: the least-squares trend of the L-inf error after t_s with its 95 %
//! interval, widened for the samples' lag-1 autocorrelation (effective sample size
//! n (1 - r1) / (1 + r1); Santer et al. 2000, J. Geophys. Res. 105(D6)).

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

fn default_noise_z() -> f64 {
    3.0
}
fn is_default_noise_z(z: &f64) -> bool {
    *z == default_noise_z()
}
fn default_frozen_below() -> f64 {
    0.05
}
fn is_default_frozen_below(f: &f64) -> bool {
    *f == default_frozen_below()
}

/// Parameters of the criterion; every one is written into each verdict's `criterion_text`,
/// and into `criterion` where it is not its default (so that a study's member ids, which hash
/// the criterion, do not change when a parameter is added).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriftCriterion {
    /// The flow counts as developed from this time (s): the noise is measured from here.
    pub developed_s: f64,
    /// The earliest reference window (s); its length is also the level's smoothing window.
    /// The window moves later while the error is still settling.
    pub reference_from_s: f64,
    pub reference_to_s: f64,
    /// Accurate when the settled state's median L-inf error is at most this (over the scale).
    pub accuracy_tol: f64,
    /// The tolerance's absolute floor (over the scale), added to `noise_z` times the noise.
    pub departure_tol: f64,
    /// The return band, as a fraction of the tolerance.
    pub return_fraction: f64,
    /// How long a rise must hold for the onset to be confirmed (s).
    pub persist_s: f64,
    /// Two-sided confidence level of the trend's interval.
    pub trend_confidence: f64,
    /// A decaying flow (the Taylor-Green vortex): the errors are over the current amplitude
    /// U e^{bt}, not v0. Left out of the records of the steady flows.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub decaying: bool,
    /// The tolerance's noise multiple: tolerance = departure_tol + noise_z sigma.
    #[serde(
        default = "default_noise_z",
        skip_serializing_if = "is_default_noise_z"
    )]
    pub noise_z: f64,
    /// Frozen when the largest speed over the settled window stays under this (over the scale).
    #[serde(
        default = "default_frozen_below",
        skip_serializing_if = "is_default_frozen_below"
    )]
    pub frozen_below: f64,
}

/// Changes to a criterion over a scene's own ([`DriftCriterion::for_scene`]), in the
/// criterion's field names: a study file's `[drift]` and `sphx drift --set` (an unknown field
/// is refused by name; `decaying` is not among them, as it follows the scene).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriftChanges {
    pub developed_s: Option<f64>,
    pub reference_from_s: Option<f64>,
    pub reference_to_s: Option<f64>,
    pub accuracy_tol: Option<f64>,
    pub departure_tol: Option<f64>,
    pub return_fraction: Option<f64>,
    pub persist_s: Option<f64>,
    pub trend_confidence: Option<f64>,
    pub noise_z: Option<f64>,
    pub frozen_below: Option<f64>,
}

impl DriftChanges {
    /// `base` with these changes over it (not validated: [`DriftCriterion::validate`]).
    pub fn over(&self, base: DriftCriterion) -> DriftCriterion {
        DriftCriterion {
            developed_s: self.developed_s.unwrap_or(base.developed_s),
            reference_from_s: self.reference_from_s.unwrap_or(base.reference_from_s),
            reference_to_s: self.reference_to_s.unwrap_or(base.reference_to_s),
            accuracy_tol: self.accuracy_tol.unwrap_or(base.accuracy_tol),
            departure_tol: self.departure_tol.unwrap_or(base.departure_tol),
            return_fraction: self.return_fraction.unwrap_or(base.return_fraction),
            persist_s: self.persist_s.unwrap_or(base.persist_s),
            trend_confidence: self.trend_confidence.unwrap_or(base.trend_confidence),
            noise_z: self.noise_z.unwrap_or(base.noise_z),
            frozen_below: self.frozen_below.unwrap_or(base.frozen_below),
            decaying: base.decaying,
        }
    }

    /// Set the parameter `field` of [`DriftCriterion::FIELDS`] to `value`; `false` for another
    /// name.
    pub fn set(&mut self, field: &str, value: f64) -> bool {
        let slot = match field {
            "developed_s" => &mut self.developed_s,
            "reference_from_s" => &mut self.reference_from_s,
            "reference_to_s" => &mut self.reference_to_s,
            "accuracy_tol" => &mut self.accuracy_tol,
            "departure_tol" => &mut self.departure_tol,
            "return_fraction" => &mut self.return_fraction,
            "persist_s" => &mut self.persist_s,
            "trend_confidence" => &mut self.trend_confidence,
            "noise_z" => &mut self.noise_z,
            "frozen_below" => &mut self.frozen_below,
            _ => return false,
        };
        *slot = Some(value);
        true
    }
}

impl Default for DriftCriterion {
    fn default() -> Self {
        DriftCriterion {
            developed_s: 1.0,
            reference_from_s: 1.0,
            reference_to_s: 2.0,
            accuracy_tol: 0.05,
            departure_tol: 0.01,
            return_fraction: 0.5,
            persist_s: 2.0,
            trend_confidence: 0.95,
            decaying: false,
            noise_z: default_noise_z(),
            frozen_below: default_frozen_below(),
        }
    }
}

impl DriftCriterion {
    /// The parameters a study file or `sphx drift --set` may set (`decaying` follows the
    /// scene).
    pub const FIELDS: [&'static str; 10] = [
        "developed_s",
        "reference_from_s",
        "reference_to_s",
        "accuracy_tol",
        "departure_tol",
        "return_fraction",
        "persist_s",
        "trend_confidence",
        "noise_z",
        "frozen_below",
    ];

    /// The criterion for a scene. The steady flows share the default: developed by one
    /// viscous time l^2 / nu = 1 s of the paper's channel. The Taylor-Green vortex starts
    /// developed (its exact state) and decays with e-folding time 1 / |b| = Re / (8 pi^2) =
    /// 1.27 s at Re = 100, so it is judged early: its reference window is 0.2-0.5 s (after the
    /// weakly compressible start's acoustic waves, L / c = 0.1 s, have crossed the box twice),
    /// accurate within 5 % of the current amplitude, drifting once its error has grown by
    /// 2 % of the current amplitude past its noise for 0.3 s.
    pub fn for_scene(kind: crate::scene::SceneKind) -> DriftCriterion {
        if kind.decays() {
            DriftCriterion {
                developed_s: 0.2,
                reference_from_s: 0.2,
                reference_to_s: 0.5,
                accuracy_tol: 0.05,
                departure_tol: 0.02,
                return_fraction: 0.5,
                persist_s: 0.3,
                trend_confidence: 0.95,
                decaying: true,
                ..DriftCriterion::default()
            }
        } else {
            DriftCriterion::default()
        }
    }

    /// The length of the reference window, which is also the level's smoothing window (s).
    pub fn window_s(&self) -> f64 {
        self.reference_to_s - self.reference_from_s
    }

    /// The shortest record that can be judged (s).
    pub fn judged_from_s(&self) -> f64 {
        self.reference_to_s + self.persist_s
    }

    /// Check the parameters; the error names the field and its allowed range.
    pub fn validate(&self) -> Result<(), crate::error::ConfigError> {
        let bad = |field, value: f64, allowed| {
            Err(crate::error::ConfigError {
                field,
                value: value.to_string(),
                allowed,
            })
        };
        let c = self;
        if !(c.developed_s.is_finite() && c.developed_s >= 0.0) {
            return bad("drift.developed_s", c.developed_s, ">= 0 s");
        }
        if !(c.reference_from_s.is_finite() && c.reference_from_s >= c.developed_s) {
            return bad(
                "drift.reference_from_s",
                c.reference_from_s,
                ">= developed_s",
            );
        }
        if !(c.reference_to_s.is_finite() && c.reference_to_s > c.reference_from_s) {
            return bad(
                "drift.reference_to_s",
                c.reference_to_s,
                "> reference_from_s",
            );
        }
        if !(c.accuracy_tol.is_finite() && c.accuracy_tol > 0.0) {
            return bad("drift.accuracy_tol", c.accuracy_tol, "> 0");
        }
        if !(c.departure_tol.is_finite() && c.departure_tol > 0.0) {
            return bad("drift.departure_tol", c.departure_tol, "> 0");
        }
        if !(c.return_fraction.is_finite() && c.return_fraction > 0.0 && c.return_fraction <= 1.0) {
            return bad(
                "drift.return_fraction",
                c.return_fraction,
                "0 < return_fraction <= 1",
            );
        }
        if !(c.persist_s.is_finite() && c.persist_s >= 0.0) {
            return bad("drift.persist_s", c.persist_s, ">= 0 s");
        }
        if !(c.trend_confidence > 0.0 && c.trend_confidence < 1.0) {
            return bad("drift.trend_confidence", c.trend_confidence, "0 < c < 1");
        }
        if !(c.noise_z.is_finite() && c.noise_z >= 0.0) {
            return bad("drift.noise_z", c.noise_z, ">= 0");
        }
        if !(c.frozen_below.is_finite() && c.frozen_below >= 0.0 && c.frozen_below < 1.0) {
            return bad(
                "drift.frozen_below",
                c.frozen_below,
                "0 <= frozen_below < 1",
            );
        }
        Ok(())
    }

    pub fn describe(&self) -> String {
        let scale = if self.decaying {
            "the current amplitude U e^(bt)"
        } else {
            "v0"
        };
        format!(
            "errors against the exact solution over {scale} (L-inf; RMS, v_y and the banded error where kept); each error's level m: its running median over {} s; its noise sigma: 1.4826 x the median |x - the median of its window's other samples| from {} s to before any onset; settled from the first t >= {} s after which the L-inf level never falls by more than {} x its tolerance; accurate: median L-inf over the {} s from settling <= {}; frozen: largest speed < {} of the scale there; drift: an error's level rises above its lowest since settling by > {} + {} sigma and the run never returns within {} x that (confirmed after {} s); NaN, a particle out or a limit: lost",
            self.window_s(),
            self.developed_s,
            self.reference_from_s,
            self.return_fraction,
            self.window_s(),
            self.accuracy_tol,
            self.frozen_below,
            self.departure_tol,
            self.noise_z,
            self.return_fraction,
            self.persist_s
        )
    }
}

/// One sample of the record, as the detector reads it: every error is over the scene's
/// scale (v0, or the vortex's current amplitude).
#[derive(Clone, Debug, PartialEq)]
pub struct Watch {
    /// Time (s).
    pub t: f64,
    /// L-inf error of the velocity against the exact solution.
    pub linf_rel: f64,
    /// RMS error of the velocity, where the record keeps it.
    pub rms_rel: Option<f64>,
    /// RMS error of v_y, where the record keeps it.
    pub vy_rms_rel: Option<f64>,
    /// The largest speed, where the record keeps it (the frozen test).
    pub vmax_rel: Option<f64>,
    /// The banded error's largest growth from its reference-window mean, where the record
    /// keeps it ([`crate::diagnostics::BandWatch`]): a coherent change of the profile away
    /// from the exact solution that the L-inf error can miss.
    pub band_rel: Option<f64>,
}

impl Watch {
    /// A sample of the L-inf error alone.
    pub fn linf(t: f64, linf_rel: f64) -> Watch {
        Watch {
            t,
            linf_rel,
            rms_rel: None,
            vy_rms_rel: None,
            vmax_rel: None,
            band_rel: None,
        }
    }
}

crate::choice! {
    /// The detector's verdict on a run: one of these, the first that applies, in this order.
    pub enum DriftStatus {
        /// The run ended unhealthy: NaN, a particle out of the domain, a limit.
        #[serde(alias = "diverged")]
        Lost = "lost",
        /// The flow never developed: its largest speed stayed under `frozen_below`.
        Frozen = "frozen",
        /// The settled state is not within `accuracy_tol` of the exact solution.
        #[serde(alias = "stable-wrong-state")]
        WrongState = "wrong-state",
        /// Settled accurate, then the error rose past its tolerance and stayed.
        Drifting = "drifting",
        /// Settled accurate and stayed, to the end of the record.
        #[serde(alias = "stable")]
        Steady = "steady",
        /// The record ends before it can be judged.
        #[serde(alias = "undetermined")]
        TooShort = "too-short",
    }
}

impl DriftStatus {
    /// The verdict in a reader's words ("wrong state", "too short").
    pub fn words(self) -> &'static str {
        match self {
            DriftStatus::Lost => "lost",
            DriftStatus::Frozen => "frozen",
            DriftStatus::WrongState => "wrong state",
            DriftStatus::Drifting => "drifting",
            DriftStatus::Steady => "steady",
            DriftStatus::TooShort => "too short",
        }
    }
}

/// How and when a run stopped unhealthy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    /// Time (s) and step of the unhealthy state.
    pub t: f64,
    pub step: Option<u64>,
    /// What went wrong, as a stable name: a [`crate::health::Health::kind`], "panicked", or
    /// "non-finite-record" (a non-finite value in the samples); empty in records written
    /// before it was recorded.
    #[serde(default)]
    pub kind: std::borrow::Cow<'static, str>,
    pub reason: String,
    /// The first offending fluid particle, if known.
    pub particle: Option<usize>,
}

/// The accuracy of the settled flow.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Accuracy {
    /// Median L-inf error over the reference window from the settled time.
    pub reference_median: f64,
    pub accurate: bool,
    /// Largest and last L-inf error from `developed_s` on.
    pub developed_max: f64,
    pub last: f64,
}

/// The least-squares trend of the L-inf error after settling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trend {
    /// Slope (scale per second) and its confidence interval.
    pub slope_per_s: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    /// Samples, and the effective number after the lag-1 autocorrelation.
    pub n: usize,
    pub n_eff: f64,
    /// Slope times the span of the fit (scale).
    pub rise: f64,
    /// The interval excludes zero on the rising side and the rise exceeds half the floor of
    /// the tolerance.
    pub rising: bool,
}

/// The numbers a drift rests on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriftRise {
    /// The watched series that drifted first: "linf", "rms" or "vy".
    pub channel: String,
    /// Least-squares slope of that series from the onset to the end (scale per second).
    pub rate_per_s: f64,
    /// Its level at the end above its baseline (scale).
    pub size_at_end: f64,
}

/// The detector's verdict on a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriftVerdict {
    pub status: DriftStatus,
    /// Confirmed drift onset (s), also kept when the run was lost later or is in a wrong state.
    pub onset_s: Option<f64>,
    /// Whether a rise was confirmed: Some(false) with `rising_from_s` for a rise in the
    /// record's last `persist_s`.
    pub onset_confirmed: Option<bool>,
    /// A rise past the tolerance in the record's last `persist_s`: not a drift verdict.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rising_from_s: Option<f64>,
    pub accuracy: Option<Accuracy>,
    /// Largest rise of the L-inf level above its baseline after settling (scale).
    pub max_departure: Option<f64>,
    pub trend: Option<Trend>,
    pub divergence: Option<Divergence>,
    pub criterion: DriftCriterion,
    pub criterion_text: String,
    /// Last sample time the verdict covers (s).
    pub assessed_until_s: f64,
    /// The settled time t_s (s): where the reference window starts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settled_s: Option<f64>,
    /// The error was still falling at the end: the settled state is the record's last.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub still_settling: bool,
    /// The L-inf error's noise sigma and its tolerance, departure_tol + noise_z sigma (scale).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// For a drift: its channel, rate and size at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rise: Option<DriftRise>,
    /// The verdict in words, e.g. "lost at 17.94 s (a particle left the channel), after
    /// drifting from 12.3 s".
    pub summary: String,
}

/// A percentage with three significant digits ("74.8 %", "0.279 %", "1053 %").
pub fn pct(x: f64) -> String {
    let p = 100.0 * x;
    if !p.is_finite() {
        return "n/a".into();
    }
    let digits = if p.abs() >= 100.0 {
        0
    } else {
        (2 - p.abs().log10().floor() as i32).clamp(0, 6) as usize
    };
    format!("{p:.digits$} %")
}

/// A time in seconds as the records round it ("17.94 s", "0.03 s", "30 s"); under 0.1 s it
/// keeps three figures ("0.025 s"), as the figures label it.
pub fn secs(t: f64) -> String {
    if t != 0.0 && t.abs() < 0.1 {
        return format!("{} s", sig3(t));
    }
    let s = format!("{t:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{s} s")
}

/// A number to three significant digits without a unit: 19.2, 0.0597, 10.
pub fn sig3(t: f64) -> String {
    if t == 0.0 || !t.is_finite() {
        return format!("{t}");
    }
    let digits = (2 - t.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{t:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// What ended a lost run, in a reader's words, from its divergence's stable kind.
pub fn loss_words(kind: &str) -> &'static str {
    match kind {
        "escaped" => "a particle through the wall",
        "non-finite" => "a non-finite state",
        "density" => "the density out of its band",
        "fallbacks" => "the correction failing at many particles",
        "step-collapse" => "the stable time step collapsing",
        "panicked" => "the solver panicked",
        "non-finite-record" => "a non-finite value in the record",
        _ => "an unphysical state",
    }
}

impl DriftVerdict {
    /// The verdict in words.
    fn describe(&self) -> String {
        let to = secs(self.assessed_until_s);
        let scale = if self.criterion.decaying {
            "the current amplitude"
        } else {
            "v0"
        };
        let settled = match (self.settled_s, self.still_settling) {
            (_, true) => self
                .accuracy
                .as_ref()
                .map(|a| format!(", still settling at the end (L-inf {})", pct(a.last)))
                .unwrap_or_default(),
            // Later than the first reference window by more than a sample's rounding.
            (Some(s), false)
                if s > self.criterion.reference_from_s + 0.05 * self.criterion.window_s() =>
            {
                format!(", settled from {}", secs(s))
            }
            _ => String::new(),
        };
        let rising = self
            .rising_from_s
            .map(|r| {
                format!(
                    "; rising from {} (unconfirmed: the record ends within {})",
                    secs(r),
                    secs(self.criterion.persist_s)
                )
            })
            .unwrap_or_default();
        let drift_words = |o: f64| match &self.rise {
            Some(r) => format!(
                "drifting from {} ({}{} of {scale} per s; {} above its settled level at {to})",
                secs(o),
                if r.rate_per_s >= 0.0 { "+" } else { "" },
                pct(r.rate_per_s),
                pct(r.size_at_end)
            ),
            None => format!("drifting from {}", secs(o)),
        };
        match self.status {
            DriftStatus::Lost => {
                let d = self.divergence.as_ref();
                let t = d.map_or(f64::NAN, |d| d.t);
                let cause = d.map_or("", |d| loss_words(&d.kind));
                match self.onset_s {
                    Some(o) if o < t => {
                        format!(
                            "lost at {} ({cause}), after drifting from {}",
                            secs(t),
                            secs(o)
                        )
                    }
                    _ => format!("lost at {} ({cause})", secs(t)),
                }
            }
            DriftStatus::Frozen => format!(
                "frozen to {to}: the largest speed stayed under {} of {scale}",
                pct(self.criterion.frozen_below)
            ),
            DriftStatus::WrongState => {
                let a = self.accuracy.as_ref();
                format!(
                    "wrong state to {to}: L-inf {} once settled{settled}",
                    pct(a.map_or(f64::NAN, |a| a.reference_median))
                )
            }
            DriftStatus::Drifting => {
                format!("{}{settled}", drift_words(self.onset_s.unwrap_or(f64::NAN)))
            }
            DriftStatus::Steady => format!("steady to {to}{settled}{rising}"),
            DriftStatus::TooShort => format!("too short to judge (the record ends at {to})"),
        }
    }

    /// The divergence time, if the run was lost.
    pub fn diverged_at_s(&self) -> Option<f64> {
        self.divergence.as_ref().map(|d| d.t)
    }

    /// The settled state's accuracy, if it was measured.
    pub fn accurate(&self) -> Option<bool> {
        self.accuracy.as_ref().map(|a| a.accurate)
    }

    /// When the run stopped being a correct steady solution: its drift onset, else the time it
    /// was lost; `None` if it held to the end (see [`DriftVerdict::held_steady`] for the runs
    /// this time means something for).
    pub fn left_steady_s(&self) -> Option<f64> {
        self.onset_s.or(self.diverged_at_s())
    }

    /// The drift onset a reader is shown: a frozen or wrong-state run's error may rise too,
    /// but it never held an accurate state to drift from, so it has none.
    pub fn shown_onset_s(&self) -> Option<f64> {
        self.onset_s.filter(|_| self.held_steady())
    }

    /// Whether the run's time as a correct solution is an observation of a survival curve:
    /// drifting or steady (it settled accurate), or lost (its time ends at its loss, or at a
    /// drift before it, however early). Frozen, wrong-state and too-short runs are not: they
    /// never held an accurate state, and an onset for them would be pinned to the reference
    /// window's edge.
    pub fn held_steady(&self) -> bool {
        matches!(
            self.status,
            DriftStatus::Drifting | DriftStatus::Steady | DriftStatus::Lost
        )
    }
}

/// The verdict and the departure of every sample (over the scale): the largest rise of a
/// watched error above its lowest since it settled, each over its own tolerance, times the
/// L-inf error's tolerance (the verdict's `tolerance`), so that it crosses that tolerance
/// where the run crosses its threshold; NaN before any error is watched.
#[derive(Clone, Debug, PartialEq)]
pub struct Assessment {
    pub verdict: DriftVerdict,
    pub departure: Vec<f64>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

fn finite(w: &Watch) -> bool {
    w.t.is_finite()
        && w.linf_rel.is_finite()
        && w.rms_rel.is_none_or(f64::is_finite)
        && w.vy_rms_rel.is_none_or(f64::is_finite)
        && w.band_rel.is_none_or(f64::is_finite)
}

/// Centred running median over `half` samples each side, truncated at the ends.
pub fn running_median(x: &[f64], half: usize) -> Vec<f64> {
    (0..x.len())
        .map(|k| {
            let (a, b) = (k.saturating_sub(half), (k + half + 1).min(x.len()));
            median(x[a..b].to_vec()).unwrap()
        })
        .collect()
}

/// Least-squares slope of (t, d) with its interval, widened for lag-1 autocorrelation.
fn trend(pts: &[(f64, f64)], c: &DriftCriterion) -> Option<Trend> {
    let n = pts.len();
    if n < 4 {
        return None;
    }
    let nf = n as f64;
    let tm = pts.iter().map(|p| p.0).sum::<f64>() / nf;
    let dm = pts.iter().map(|p| p.1).sum::<f64>() / nf;
    let stt = pts.iter().map(|p| (p.0 - tm) * (p.0 - tm)).sum::<f64>();
    if stt <= 0.0 {
        return None;
    }
    let slope = pts.iter().map(|p| (p.0 - tm) * (p.1 - dm)).sum::<f64>() / stt;
    let res: Vec<f64> = pts.iter().map(|p| p.1 - dm - slope * (p.0 - tm)).collect();
    let ss = res.iter().map(|r| r * r).sum::<f64>();
    let r1 = if ss > 0.0 {
        (res.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / ss).clamp(-0.99, 0.99)
    } else {
        0.0
    };
    // Santer et al. (2000) eq. 6: n_eff = n (1 - r1) / (1 + r1), at least 3 (one degree of
    // freedom left).
    let n_eff = (nf * (1.0 - r1) / (1.0 + r1)).clamp(3.0, nf);
    let se = (ss / (n_eff - 2.0) / stt).sqrt();
    let q = StudentsT::new(0.0, 1.0, n_eff - 2.0)
        .map(|t| t.inverse_cdf(0.5 + 0.5 * c.trend_confidence))
        .unwrap_or(f64::INFINITY);
    let (lo, hi) = (slope - q * se, slope + q * se);
    let rise = slope * (pts[n - 1].0 - pts[0].0);
    Some(Trend {
        slope_per_s: slope,
        ci_low: lo,
        ci_high: hi,
        n,
        n_eff,
        rise,
        rising: lo > 0.0 && rise > 0.5 * c.departure_tol,
    })
}

/// One watched series over the developed samples from its first, `k0`.
struct Channel {
    name: &'static str,
    k0: usize,
    x: Vec<f64>,
    level: Vec<f64>,
    half: usize,
    noise: f64,
    tolerance: f64,
    back: f64,
    /// The level's rise above the lowest it has been since it stopped falling (NaN before).
    rise: Vec<f64>,
}

/// The half-width (samples) of the level's window: the reference window's length, at least
/// five samples (a median of fewer follows single spikes).
fn half_window(t: &[f64], c: &DriftCriterion) -> usize {
    let spacing = median(t.windows(2).map(|w| w[1] - w[0]).collect()).unwrap_or(c.window_s());
    (((c.window_s() / spacing.max(1e-12)).round() as usize).div_ceil(2)).max(2)
}

/// The noise of samples `a..b` of a series: 1.4826 x the median absolute residual of each
/// sample from the median of its window's other samples (leaving the sample out keeps the
/// estimate from shrinking where the window holds few samples; the centred window follows a
/// slide, so a steady trend is not noise).
fn noise_of(x: &[f64], half: usize, a: usize, b: usize) -> f64 {
    let n = x.len();
    let r: Vec<f64> = (a..b)
        .filter_map(|k| {
            let others: Vec<f64> = (k.saturating_sub(half)..(k + half + 1).min(n))
                .filter(|&j| j != k)
                .map(|j| x[j])
                .collect();
            median(others).map(|m| (x[k] - m).abs())
        })
        .collect();
    1.4826 * median(r).unwrap_or(0.0)
}

/// The first sample from `from` at which the level has stopped falling: it falls by no
/// more than `back` over the following `persist_s` (the end of the record if sooner).
fn settles(t: &[f64], level: &[f64], from: usize, back: f64, c: &DriftCriterion) -> usize {
    let n = level.len();
    (from..n)
        .find(|&a| {
            let low = (a..n)
                .take_while(|&k| t[k] <= t[a] + c.persist_s + 1e-9)
                .map(|k| level[k])
                .fold(f64::INFINITY, f64::min);
            level[a] - low <= back + 1e-9
        })
        .unwrap_or(n - 1)
}

impl Channel {
    fn new(name: &'static str, k0: usize, t: &[f64], x: Vec<f64>, c: &DriftCriterion) -> Channel {
        let half = half_window(t, c);
        let level = running_median(&x, half);
        Channel {
            name,
            k0,
            x,
            level,
            half,
            noise: 0.0,
            tolerance: c.departure_tol,
            back: c.return_fraction * c.departure_tol,
            rise: Vec::new(),
        }
    }

    /// Measure the noise over the channel's samples before `end` (an index of the developed
    /// samples, the onset found; the record's length for none), then its tolerance and its
    /// rise from `from` on.
    fn judge(&mut self, t: &[f64], c: &DriftCriterion, from: usize, end: usize) {
        let n = self.x.len();
        let from = from.saturating_sub(self.k0).min(n - 1);
        let raw = end.saturating_sub(self.k0).min(n);
        let cut = raw.saturating_sub(self.half);
        // Before an onset: the samples whose windows end before it; fewer than three (a run
        // that left its state at once) leave no noise to measure, and the floor alone.
        self.noise = if raw == n {
            noise_of(&self.x, self.half, from, n)
        } else if cut >= from + 3 {
            noise_of(&self.x, self.half, from, cut)
        } else {
            0.0
        };
        self.tolerance = c.departure_tol + c.noise_z * self.noise;
        self.back = c.return_fraction * self.tolerance;
        let start = settles(t, &self.level, from, self.back, c);
        self.rise = vec![f64::NAN; n];
        let mut base = f64::INFINITY;
        for k in start..n {
            base = base.min(self.level[k]);
            self.rise[k] = self.level[k] - base;
        }
    }

    /// The rise at developed sample k over the tolerance (NaN where the channel has none).
    fn departure(&self, k: usize) -> f64 {
        k.checked_sub(self.k0)
            .and_then(|j| self.rise.get(j))
            .map_or(f64::NAN, |r| r / self.tolerance)
    }
}

/// The departure of the run at each developed sample: the largest rise of a watched series
/// over its own tolerance (1 is the tolerance); NaN before any series is watched.
fn departures(channels: &[Channel], n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            channels
                .iter()
                .map(|ch| ch.departure(k))
                .filter(|d| d.is_finite())
                .reduce(f64::max)
                .unwrap_or(f64::NAN)
        })
        .collect()
}

/// The onset in the departures: after the last sample back within the return band, the
/// first from which the departure stays above the tolerance for persist_s (a crossing that
/// falls back under the tolerance, though not into the return band, is noise, not the
/// start); confirmed if it held `persist_s`, else (from two samples on) unconfirmed.
fn onset(t: &[f64], d: &[f64], c: &DriftCriterion) -> Option<(usize, bool)> {
    let eps = 1e-9;
    let n = d.len();
    let watched = d.iter().position(|x| x.is_finite())?;
    let last_return = (watched..n)
        .rev()
        .find(|&k| d[k] <= c.return_fraction + eps);
    let first = last_return.map_or(watched, |k| k + 1);
    let holds = |k: usize| {
        (k..n)
            .take_while(|&j| t[j] <= t[k] + c.persist_s + eps)
            .all(|j| d[j] > 1.0)
    };
    let k = (first..n).find(|&k| d[k] > 1.0 && holds(k))?;
    if t[n - 1] - t[k] >= c.persist_s - eps {
        Some((k, true))
    } else if n - 1 > k {
        Some((k, false))
    } else {
        None
    }
}

/// Judge the watched series together from developed sample `from` on. The noise that sets
/// each tolerance is measured before the onset (a drift's own growth is not noise): over the
/// whole record first, then again over the samples before the onset found, until it stands.
fn judge_all(
    t: &[f64],
    channels: &mut [Channel],
    c: &DriftCriterion,
    from: usize,
) -> (Vec<f64>, Option<(usize, bool)>) {
    let n = t.len();
    let mut end = n;
    let mut found = None;
    // Each pass moves the end of the noise's samples earlier, or stops; a record has few.
    for _ in 0..n {
        for ch in channels.iter_mut() {
            let tk = &t[ch.k0..];
            ch.judge(tk, c, from, end);
        }
        let d = departures(channels, n);
        let o = onset(t, &d, c);
        let next = o.map_or(n, |(k, _)| k);
        if next == end || o == found {
            return (d, o);
        }
        found = o;
        end = next;
    }
    (departures(channels, n), found)
}

/// Judge a run from its samples, in time order. `divergence` says how the run stopped
/// unhealthy, if it did.
pub fn assess(track: &[Watch], c: &DriftCriterion, divergence: Option<Divergence>) -> Assessment {
    let eps = 1e-9;
    let len = track.len();
    let until = track.last().map_or(0.0, |s| s.t);
    // A non-finite value in the record is a loss at its sample.
    let bad = track.iter().position(|w| !finite(w));
    let divergence = divergence.or_else(|| {
        bad.map(|k| Divergence {
            t: track[k].t,
            step: None,
            kind: "non-finite-record".into(),
            reason: "non-finite value in the record".into(),
            particle: None,
        })
    });
    let track = &track[..bad.unwrap_or(track.len())];
    let mut departure = vec![f64::NAN; len];
    let mut verdict = DriftVerdict {
        status: DriftStatus::TooShort,
        onset_s: None,
        onset_confirmed: None,
        rising_from_s: None,
        accuracy: None,
        max_departure: None,
        trend: None,
        divergence: None,
        criterion: *c,
        criterion_text: c.describe(),
        assessed_until_s: until,
        settled_s: None,
        still_settling: false,
        noise: None,
        tolerance: None,
        rise: None,
        summary: String::new(),
    };
    let developed: Vec<usize> = (0..track.len())
        .filter(|&k| track[k].t >= c.developed_s - eps)
        .collect();
    let reached_ref = track.last().is_some_and(|w| w.t >= c.reference_to_s - eps);
    if reached_ref && developed.len() >= 2 {
        let t: Vec<f64> = developed.iter().map(|&k| track[k].t).collect();
        let n = t.len();
        let from = t
            .iter()
            .position(|&s| s >= c.reference_from_s - eps)
            .unwrap_or(0);
        let linf: Vec<f64> = developed.iter().map(|&k| track[k].linf_rel).collect();
        // Each watched series over the developed samples that have it (the band departure
        // exists from the end of the reference window on): its first sample and its values.
        let mut channels: Vec<Channel> = Vec::new();
        type Get = fn(&Watch) -> Option<f64>;
        let getters: [(&'static str, Get); 4] = [
            ("linf", |w| Some(w.linf_rel)),
            ("rms", |w| w.rms_rel),
            ("vy", |w| w.vy_rms_rel),
            ("band", |w| w.band_rel),
        ];
        for (name, get) in getters {
            let Some(k0) = developed.iter().position(|&k| get(&track[k]).is_some()) else {
                continue;
            };
            let x: Option<Vec<f64>> = developed[k0..].iter().map(|&k| get(&track[k])).collect();
            if let Some(x) = x.filter(|x| x.len() >= 2) {
                channels.push(Channel::new(name, k0, &t[k0..], x, c));
            }
        }
        let (d, found) = judge_all(&t, &mut channels, c, from);
        let mut before = n;
        match found {
            Some((k, true)) => {
                let o = t[k];
                verdict.onset_s = Some(o);
                verdict.onset_confirmed = Some(true);
                before = k;
                // The series that crossed first, its mean rate since the onset (the rise at
                // the end over the time it took) and its rise at the end.
                let ch = channels
                    .iter()
                    .max_by(|a, b| a.departure(k).total_cmp(&b.departure(k)))
                    .unwrap();
                let end_rise = ch.rise[ch.rise.len() - 1];
                verdict.rise = Some(DriftRise {
                    channel: ch.name.to_string(),
                    rate_per_s: end_rise / (t[n - 1] - o).max(1e-12),
                    size_at_end: end_rise,
                });
            }
            Some((k, false)) => {
                verdict.rising_from_s = Some(t[k]);
                verdict.onset_confirmed = Some(false);
            }
            None => {}
        }
        // The settled state: the first time from reference_from_s after which the L-inf
        // level never falls by more than its return band, before any drift; the accuracy is
        // that of one window from there, or of the last window if the run settles later.
        let main = &channels[0];
        let low_end = before.max(from + 1).min(n);
        let mut low = main.level[..low_end].to_vec();
        for k in (0..low.len().saturating_sub(1)).rev() {
            low[k] = low[k].min(low[k + 1]);
        }
        let settled = (from..low_end)
            .find(|&k| main.level[k] - low[k] <= main.back + eps)
            .unwrap_or(low_end - 1);
        let ts = t[settled];
        let end = t[low_end - 1];
        let still = before == n && settled > from && ts + c.persist_s > until + eps;
        let win_from = if ts + c.window_s() > end + eps {
            (end - c.window_s()).max(t[from])
        } else {
            ts
        };
        let in_win: Vec<usize> = (0..n)
            .filter(|&k| t[k] >= win_from - eps && t[k] <= win_from + c.window_s() + eps)
            .collect();
        let reference_median = median(in_win.iter().map(|&k| linf[k]).collect()).unwrap();
        let speed = |ks: &[usize]| {
            median(
                ks.iter()
                    .filter_map(|&k| track[developed[k]].vmax_rel)
                    .collect(),
            )
        };
        // Frozen: at rest over the settled window, or, never accurate, at rest at the end.
        let last_win: Vec<usize> = (0..n)
            .filter(|&k| t[k] >= until - c.window_s() - eps)
            .collect();
        let at_rest = |v: Option<f64>| v.is_some_and(|v| v.abs() < c.frozen_below);
        let inaccurate = reference_median > c.accuracy_tol;
        let frozen = at_rest(speed(&in_win)) || (inaccurate && at_rest(speed(&last_win)));
        verdict.accuracy = Some(Accuracy {
            reference_median,
            accurate: !inaccurate,
            developed_max: linf.iter().cloned().fold(0.0, f64::max),
            last: linf[n - 1],
        });
        verdict.settled_s = Some(ts);
        verdict.still_settling = still;
        verdict.noise = Some(main.noise);
        verdict.tolerance = Some(main.tolerance);
        // On the L-inf error's scale: it crosses the verdict's tolerance where the run's
        // departure crosses its threshold.
        for k in 0..n {
            departure[developed[k]] = d[k] * main.tolerance;
        }
        verdict.max_departure = main
            .rise
            .iter()
            .cloned()
            .filter(|d| d.is_finite())
            .reduce(f64::max);
        let after: Vec<(f64, f64)> = (settled..n).map(|k| (t[k], linf[k])).collect();
        verdict.trend = trend(&after, c);
        // The state's accuracy is known once the reference window is; a drift needs
        // persist_s more.
        let judged = until >= c.judged_from_s() - eps;
        verdict.status = if frozen {
            DriftStatus::Frozen
        } else if inaccurate {
            DriftStatus::WrongState
        } else if !judged {
            DriftStatus::TooShort
        } else if verdict.onset_s.is_some() {
            DriftStatus::Drifting
        } else {
            DriftStatus::Steady
        };
    }
    if let Some(d) = divergence {
        verdict.status = DriftStatus::Lost;
        verdict.divergence = Some(d);
    }
    verdict.summary = verdict.describe();
    Assessment { verdict, departure }
}
