//! `sph_experiments::analysis::stats` against published numbers: Wilson intervals, Kaplan-Meier and the
//! log-rank test on the Freireich et al. (1963) 6-MP leukaemia trial, R's type-7 quantiles.

use sph_experiments::analysis::stats::*;

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} ± {tol}"
    );
}

fn obs(events: &[f64], censored: &[f64]) -> Vec<Observation> {
    let e = events.iter().map(|&t| Observation { t, event: true });
    e.chain(censored.iter().map(|&t| Observation { t, event: false }))
        .collect()
}

/// Freireich et al. (1963), 6-MP arm: weeks in remission (`+` = censored).
fn six_mp() -> Vec<Observation> {
    obs(
        &[6., 6., 6., 7., 10., 13., 16., 22., 23.],
        &[6., 9., 10., 11., 17., 19., 20., 25., 32., 32., 34., 35.],
    )
}

/// Freireich et al. (1963), placebo arm: all relapsed.
fn placebo() -> Vec<Observation> {
    let t = [
        1., 1., 2., 2., 3., 4., 4., 5., 5., 8., 8., 8., 8., 11., 11., 12., 12., 15., 17., 22., 23.,
    ];
    obs(&t, &[])
}

#[test]
fn wilson_matches_published_intervals() {
    // Wilson (1927); values as tabulated by Newcombe (1998, Stat. Med. 17) / R's prop.test(correct = FALSE).
    let i = wilson(0, 10, 0.95);
    close(i.estimate, 0.0, 1e-12, "0/10 estimate");
    close(i.low, 0.0, 1e-4, "0/10 low");
    close(i.high, 0.2775, 1e-4, "0/10 high");
    let i = wilson(5, 10, 0.95);
    close(i.estimate, 0.5, 1e-12, "5/10 estimate");
    close(i.low, 0.2366, 1e-4, "5/10 low");
    close(i.high, 0.7634, 1e-4, "5/10 high");
    let i = wilson(10, 10, 0.95);
    close(i.low, 0.7225, 1e-4, "10/10 low");
    close(i.high, 1.0, 1e-12, "10/10 high");
}

#[test]
fn wilson_with_no_trials_is_uninformative() {
    let i = wilson(0, 0, 0.95);
    assert!(i.estimate.is_nan());
    assert_eq!((i.low, i.high), (0.0, 1.0));
}

#[test]
fn kaplan_meier_six_mp_matches_published_curve() {
    let km = kaplan_meier(&six_mp(), 0.95);
    assert_eq!((km.n, km.events, km.censored), (21, 9, 12));
    // Kalbfleisch & Prentice (1980); R survfit(conf.type = "log-log"): time, at risk, S,
    // Greenwood standard error, 95 % log(-log) band.
    let table = [
        (6., 21, 0.857, 0.0764, 0.620, 0.952),
        (7., 17, 0.807, 0.0869, 0.563, 0.923),
        (10., 15, 0.753, 0.0963, 0.503, 0.889),
        (13., 12, 0.690, 0.1068, 0.432, 0.849),
        (16., 11, 0.627, 0.1141, 0.368, 0.805),
        (22., 7, 0.538, 0.1282, 0.268, 0.747),
        (23., 6, 0.448, 0.1346, 0.188, 0.680),
    ];
    let z = 1.959_963_984_540_054;
    for (t, at_risk, s, se, low, high) in table {
        let step = km
            .steps
            .iter()
            .find(|st| st.t == t)
            .expect("a step at each event time");
        assert_eq!(step.at_risk, at_risk, "at risk at {t}");
        close(step.survival, s, 1e-3, &format!("S({t})"));
        close(km.survival_at(t), s, 1e-3, &format!("survival_at({t})"));
        assert!(
            0.0 <= step.low && step.low <= step.survival,
            "band low at {t}"
        );
        assert!(
            step.survival <= step.high && step.high <= 1.0,
            "band high at {t}"
        );
        close(step.low, low, 1e-3, &format!("band low at {t}"));
        close(step.high, high, 1e-3, &format!("band high at {t}"));
        // Greenwood's standard error of S, recovered from the log(-log) band half-width.
        let ln_s = step.survival.ln();
        let se_got = step.survival * ln_s.abs() * (step.low.ln() / ln_s).ln() / z;
        close(se_got, se, 1e-3, &format!("Greenwood se at {t}"));
    }
    // Right-continuous steps; censorings keep S and are their own steps.
    close(km.survival_at(5.9), 1.0, 0.0, "S before the first event");
    close(km.survival_at(6.5), 0.857, 1e-3, "S between events");
    close(km.survival_at(40.0), 0.448, 1e-3, "S after the last time");
    let nine = km
        .steps
        .iter()
        .find(|st| st.t == 9.0)
        .expect("censoring step at 9");
    assert_eq!((nine.at_risk, nine.events, nine.censored), (16, 0, 1));
    let six = &km.steps[0];
    assert_eq!((six.t, six.events, six.censored), (6.0, 3, 1));
    assert_eq!(km.steps.len(), 16, "distinct times");
}

#[test]
fn kaplan_meier_six_mp_median() {
    // Median 23 weeks; the band's lower limit first reaches 0.5 at 13 (0.432; 0.503 at 10), the
    // upper never does (0.680 at 23): R gives median 23, 95 % CI [13, NA] with log-log.
    let m = kaplan_meier(&six_mp(), 0.95).median();
    assert_eq!(m.estimate, Some(23.0));
    assert_eq!(m.low, Some(13.0));
    assert_eq!(m.high, None);
}

#[test]
fn kaplan_meier_ignores_input_order() {
    let mut shuffled = six_mp();
    shuffled.reverse();
    shuffled.swap(0, 7);
    assert_eq!(kaplan_meier(&shuffled, 0.95), kaplan_meier(&six_mp(), 0.95));
}

#[test]
fn kaplan_meier_empty() {
    let km = kaplan_meier(&[], 0.95);
    assert_eq!((km.n, km.events, km.censored), (0, 0, 0));
    assert!(km.steps.is_empty());
    assert_eq!(km.survival_at(1.0), 1.0);
    assert_eq!(
        km.median(),
        MedianTime {
            estimate: None,
            low: None,
            high: None
        }
    );
}

#[test]
fn kaplan_meier_all_censored() {
    let km = kaplan_meier(&obs(&[], &[1.0, 2.0, 2.0, 3.0]), 0.95);
    assert_eq!((km.n, km.events, km.censored), (4, 0, 4));
    assert!(km
        .steps
        .iter()
        .all(|s| s.survival == 1.0 && s.low == 1.0 && s.high == 1.0));
    assert_eq!(
        km.median(),
        MedianTime {
            estimate: None,
            low: None,
            high: None
        }
    );
}

#[test]
fn kaplan_meier_more_than_half_censored_has_no_median() {
    // S = 1 - 1/4 = 0.75 after the only event, then everyone is censored.
    let km = kaplan_meier(&obs(&[1.0], &[2.0, 3.0, 4.0]), 0.95);
    close(km.survival_at(5.0), 0.75, 1e-12, "S");
    assert_eq!(km.median().estimate, None);
}

#[test]
fn kaplan_meier_all_events_at_one_time() {
    let km = kaplan_meier(&obs(&[2.0; 5], &[]), 0.95);
    assert_eq!(km.steps.len(), 1);
    let s = &km.steps[0];
    assert_eq!((s.at_risk, s.events, s.censored), (5, 5, 0));
    // S reaches 0: the Greenwood variance is undefined there, the band is [0, 0].
    assert_eq!((s.survival, s.low, s.high), (0.0, 0.0, 0.0));
    assert_eq!(km.survival_at(1.9), 1.0);
    assert_eq!(km.survival_at(2.0), 0.0);
    assert_eq!(
        km.median(),
        MedianTime {
            estimate: Some(2.0),
            low: Some(2.0),
            high: Some(2.0)
        }
    );
}

#[test]
fn kaplan_meier_tied_event_and_censoring() {
    // At t = 1 the censored member is still at risk: S = 1 - 1/3, not 1 - 1/2.
    let km = kaplan_meier(&obs(&[1.0, 2.0], &[1.0]), 0.95);
    let s = &km.steps[0];
    assert_eq!((s.at_risk, s.events, s.censored), (3, 1, 1));
    close(s.survival, 2.0 / 3.0, 1e-12, "S(1)");
    assert_eq!(km.survival_at(2.0), 0.0);
}

#[test]
fn log_rank_six_mp_vs_placebo() {
    // Freireich data: chi2 = 16.79 on 1 df, p = 4.17e-5 (Kalbfleisch & Prentice; R survdiff);
    // observed 9 and 21, expected 19.25 and 10.75.
    let lr = log_rank(&six_mp(), &placebo());
    close(lr.chi2, 16.79, 0.01, "chi2");
    close(lr.p_value, 4.17e-5, 0.05e-5, "p");
    assert_eq!(lr.observed, [9, 21]);
    close(lr.expected[0], 19.25, 0.01, "E(6-MP)");
    close(lr.expected[1], 10.75, 0.01, "E(placebo)");
    // Symmetric in the groups.
    let rev = log_rank(&placebo(), &six_mp());
    close(rev.chi2, lr.chi2, 1e-9, "chi2 swapped");
    assert_eq!(rev.observed, [21, 9]);
}

#[test]
fn log_rank_zero_variance() {
    let none = log_rank(&[], &[]);
    assert_eq!((none.chi2, none.p_value, none.observed), (0.0, 1.0, [0, 0]));
    let censored = log_rank(&obs(&[], &[1.0, 2.0]), &obs(&[], &[3.0]));
    assert_eq!((censored.chi2, censored.p_value), (0.0, 1.0));
    // Both at risk at t = 1 and both fail there: r = d, no information.
    let tied = log_rank(&obs(&[1.0], &[]), &obs(&[1.0], &[]));
    assert_eq!((tied.chi2, tied.p_value, tied.observed), (0.0, 1.0, [1, 1]));
    // One group empty: never two groups at risk.
    let one = log_rank(&six_mp(), &[]);
    assert_eq!((one.chi2, one.p_value), (0.0, 1.0));
}

#[test]
fn quantile_matches_r_type_7() {
    // x = c(3, 1, 4, 1, 5, 9, 2, 6); sorted 1 1 2 3 4 5 6 9, h = 7 q:
    // quantile(x, c(0, .1, .25, .5, .75, .9, 1)) = 1, 1, 1.75, 3.5, 5.25, 6.9, 9.
    let x = [3.0, 1.0, 4.0, 1.0, f64::NAN, 5.0, 9.0, 2.0, 6.0];
    let want = [
        (0.0, 1.0),
        (0.1, 1.0),
        (0.25, 1.75),
        (0.5, 3.5),
        (0.75, 5.25),
        (0.9, 6.9),
        (1.0, 9.0),
    ];
    for (q, v) in want {
        close(
            quantile(&x, q).expect("finite values"),
            v,
            1e-12,
            &format!("q = {q}"),
        );
    }
    // Odd length: median is the middle order statistic; one value: itself.
    close(
        quantile(&[5.0, 1.0, 3.0], 0.5).unwrap(),
        3.0,
        0.0,
        "median of 3",
    );
    close(quantile(&[2.5], 0.3).unwrap(), 2.5, 0.0, "single value");
}

#[test]
fn quantile_edge_cases() {
    assert_eq!(quantile(&[], 0.5), None);
    assert_eq!(quantile(&[f64::NAN, f64::NAN], 0.5), None);
    assert_eq!(quantile(&[1.0, 2.0], -0.1), None);
    assert_eq!(quantile(&[1.0, 2.0], 1.1), None);
    assert_eq!(quantile(&[1.0, 2.0], f64::NAN), None);
}
