//! Statistics for ensemble studies of drift-onset times: binomial proportions, survival curves
//! of right-censored onset times, the two-sample log-rank test and empirical quantiles.
//!
//! Pure functions of their inputs; nothing here panics on empty or degenerate data. Confidence
//! levels are two-sided, in (0, 1) (e.g. 0.95); outside that range the bounds are NaN. Times
//! that are NaN are ignored.

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// Two-sided standard-normal critical value z with P(|Z| <= z) = `confidence`; NaN outside (0, 1).
fn z_two_sided(confidence: f64) -> f64 {
    if confidence > 0.0 && confidence < 1.0 {
        Normal::standard().inverse_cdf(0.5 + 0.5 * confidence)
    } else {
        f64::NAN
    }
}

/// An estimate with a two-sided confidence interval.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Interval {
    pub estimate: f64,
    pub low: f64,
    pub high: f64,
}

/// Wilson score interval for a binomial proportion (Wilson 1927, JASA 22): the estimate is
/// `successes / n`, the bounds are the roots of |p̂ - p| = z sqrt(p (1 - p) / n).
/// n = 0 -> estimate NaN, low 0, high 1. `successes` above `n` is clamped to `n`.
pub fn wilson(successes: usize, n: usize, confidence: f64) -> Interval {
    if n == 0 {
        return Interval {
            estimate: f64::NAN,
            low: 0.0,
            high: 1.0,
        };
    }
    let k = successes.min(n);
    let nf = n as f64;
    let p = k as f64 / nf;
    let z = z_two_sided(confidence);
    let z2n = z * z / nf;
    let centre = (p + 0.5 * z2n) / (1.0 + z2n);
    let half = z / (1.0 + z2n) * (p * (1.0 - p) / nf + 0.25 * z2n / nf).sqrt();
    // At k = 0 (k = n) the lower (upper) root is exactly 0 (1); avoid rounding noise there.
    let low = if k == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let high = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Interval {
        estimate: p,
        low,
        high,
    }
}

/// One observation: the time of the event (drift onset, s) or of censoring (the member was still
/// stable at the horizon, or ended without an event), and whether the event happened.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Observation {
    pub t: f64,
    pub event: bool,
}

/// One distinct time of a Kaplan-Meier curve: the risk set just before `t`, the events and
/// censorings at `t`, S(t) and its pointwise confidence band.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct KmStep {
    pub t: f64,
    pub at_risk: usize,
    pub events: usize,
    pub censored: usize,
    pub survival: f64,
    pub low: f64,
    pub high: f64,
}

/// A Kaplan-Meier survival curve; `n` counts the observations used (NaN times are dropped).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct KaplanMeier {
    pub n: usize,
    pub events: usize,
    pub censored: usize,
    pub confidence: f64,
    pub steps: Vec<KmStep>,
}

/// Median survival time and its confidence interval; `None` where not reached.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct MedianTime {
    pub estimate: Option<f64>,
    pub low: Option<f64>,
    pub high: Option<f64>,
}

/// Sorted (time, event) pairs without NaN times; at tied times events come first.
fn sorted_times(obs: &[Observation]) -> Vec<(f64, bool)> {
    let mut v: Vec<(f64, bool)> = obs
        .iter()
        .filter(|o| !o.t.is_nan())
        .map(|o| (o.t, o.event))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    v
}

/// Kaplan-Meier product-limit estimate (Kaplan & Meier 1958, JASA 53) with Greenwood's variance
/// (Greenwood 1926) and a pointwise band on the log(-log S) scale (Kalbfleisch & Prentice 1980):
/// S^exp(±z se), se = sqrt(Σ d/(r(r-d))) / |log S|. One step per distinct time, events and
/// censorings alike; an observation censored at t is in the risk set at t. While S = 1 the band
/// is [1, 1]; once S reaches 0 the variance is undefined and the band is [0, 0].
pub fn kaplan_meier(obs: &[Observation], confidence: f64) -> KaplanMeier {
    let times = sorted_times(obs);
    let n = times.len();
    let z = z_two_sided(confidence);
    let mut steps = Vec::new();
    let (mut at_risk, mut survival, mut greenwood) = (n, 1.0_f64, 0.0_f64);
    let (mut total_events, mut total_censored) = (0, 0);
    let mut i = 0;
    while i < n {
        let t = times[i].0;
        let (mut events, mut censored) = (0, 0);
        while i < n && times[i].0 == t {
            if times[i].1 {
                events += 1;
            } else {
                censored += 1;
            }
            i += 1;
        }
        if events > 0 {
            let (r, d) = (at_risk as f64, events as f64);
            survival *= 1.0 - d / r;
            if events < at_risk {
                greenwood += d / (r * (r - d));
            }
        }
        let (low, high) = if survival <= 0.0 {
            survival = 0.0;
            (0.0, 0.0)
        } else if survival >= 1.0 {
            (1.0, 1.0)
        } else {
            let se = greenwood.sqrt() / survival.ln().abs();
            (
                survival.powf((z * se).exp()),
                survival.powf((-z * se).exp()),
            )
        };
        steps.push(KmStep {
            t,
            at_risk,
            events,
            censored,
            survival,
            low,
            high,
        });
        at_risk -= events + censored;
        total_events += events;
        total_censored += censored;
    }
    KaplanMeier {
        n,
        events: total_events,
        censored: total_censored,
        confidence,
        steps,
    }
}

impl KaplanMeier {
    /// S(t), right-continuous step function; 1 before the first event, NaN for NaN `t`.
    pub fn survival_at(&self, t: f64) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        self.steps
            .iter()
            .take_while(|s| s.t <= t)
            .last()
            .map_or(1.0, |s| s.survival)
    }

    /// Median survival time, the first time with S <= 1/2, and its interval (Brookmeyer & Crowley
    /// 1982, Biometrics 38, applied to the pointwise band): from the first time the lower band is
    /// <= 1/2 to the first time the upper band is <= 1/2. `None` for any part not reached, e.g.
    /// the estimate when more than half are censored before S falls to 1/2. A curve flat at exactly
    /// 1/2 gives its first time (R's survfit would take the midpoint of the flat part).
    pub fn median(&self) -> MedianTime {
        let first =
            |f: &dyn Fn(&KmStep) -> f64| self.steps.iter().find(|s| f(s) <= 0.5).map(|s| s.t);
        MedianTime {
            estimate: first(&|s| s.survival),
            low: first(&|s| s.low),
            high: first(&|s| s.high),
        }
    }
}

/// Two-sample log-rank test (Mantel 1966; Peto & Peto 1972): chi-square with one degree of freedom.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct LogRank {
    pub chi2: f64,
    pub p_value: f64,
    pub observed: [usize; 2],
    pub expected: [f64; 2],
}

/// Two-sample log-rank test (Mantel 1966, Cancer Chemother. Rep. 50; Peto & Peto 1972, JRSS A
/// 135): at each distinct event time, expected events d·r_k/r and hypergeometric variance
/// d (r_a/r)(r_b/r)(r - d)/(r - 1); chi2 = (O_a - E_a)^2 / V, p from chi-square(1). Zero variance
/// (no events, or no time with both groups at risk and r > d) gives chi2 0, p 1.
pub fn log_rank(a: &[Observation], b: &[Observation]) -> LogRank {
    let mut all: Vec<(f64, bool, usize)> = Vec::new();
    for (g, obs) in [a, b].into_iter().enumerate() {
        all.extend(sorted_times(obs).into_iter().map(|(t, e)| (t, e, g)));
    }
    all.sort_by(|x, y| x.0.total_cmp(&y.0).then(y.1.cmp(&x.1)));
    let mut at_risk = [0usize; 2];
    for &(_, _, g) in &all {
        at_risk[g] += 1;
    }
    let (mut observed, mut expected, mut variance) = ([0usize; 2], [0.0_f64; 2], 0.0_f64);
    let mut i = 0;
    while i < all.len() {
        let t = all[i].0;
        let (mut d, mut leaving) = ([0usize; 2], [0usize; 2]);
        while i < all.len() && all[i].0 == t {
            let (_, event, g) = all[i];
            d[g] += usize::from(event);
            leaving[g] += 1;
            i += 1;
        }
        let dt = d[0] + d[1];
        let r = at_risk[0] + at_risk[1];
        if dt > 0 {
            let (df, rf) = (dt as f64, r as f64);
            for g in 0..2 {
                observed[g] += d[g];
                expected[g] += df * at_risk[g] as f64 / rf;
            }
            if r > 1 {
                let (pa, pb) = (at_risk[0] as f64 / rf, at_risk[1] as f64 / rf);
                variance += df * pa * pb * (rf - df) / (rf - 1.0);
            }
        }
        at_risk[0] -= leaving[0];
        at_risk[1] -= leaving[1];
    }
    let (chi2, p_value) = if variance > 0.0 {
        let chi2 = (observed[0] as f64 - expected[0]).powi(2) / variance;
        let p = ChiSquared::new(1.0).map_or(f64::NAN, |c| c.sf(chi2));
        (chi2, p)
    } else {
        (0.0, 1.0)
    };
    LogRank {
        chi2,
        p_value,
        observed,
        expected,
    }
}

/// Empirical quantile by linear interpolation between order statistics, x[h] with h = (n - 1) q
/// (Hyndman & Fan 1996, Am. Stat. 50, type 7; R's default). Non-finite values (NaN, ±inf) are
/// ignored; `None` if no finite values remain or `q` is not in [0, 1].
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    if !(0.0..=1.0).contains(&q) {
        return None;
    }
    let mut x: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if x.is_empty() {
        return None;
    }
    x.sort_by(f64::total_cmp);
    let h = (x.len() - 1) as f64 * q;
    let j = h.floor() as usize;
    let g = h - j as f64;
    Some(match x.get(j + 1) {
        Some(&next) if g > 0.0 => x[j] + g * (next - x[j]),
        _ => x[j],
    })
}
