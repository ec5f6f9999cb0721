//! The drift detector's benchmark page (`sphx drift-bench`): its finding against its goal,
//! a figure of one example history per family, the rates per sample spacing and per family,
//! the labelled records and the misses.

use super::page::{finding, shell};
use super::plot::{self, HistoryPanel};
use crate::analysis::drift_bench::{
    synthetic, Bench, Expect, Labelled, Rates, Scored, SEEDS, SIGMAS, SPACINGS, T_END,
};
use crate::analysis::stats::quantile;
use crate::records::write_atomic;
use maud::{html, Markup};
use sph_core::diagnostics::{assess, running_median, secs, sig3, DriftCriterion, DriftStatus};
use std::path::Path;

/// The figure of example histories.
const FIGURE: &str = "histories.svg";
/// The examples' spacing (s) and noise (standard deviation over v0): the run's own spacing,
/// and a noise level in the middle of the benchmark's.
const EXAMPLE_SPACING: f64 = 0.1;
const EXAMPLE_SIGMA: f64 = 0.002;

/// Write the figure and `index.html` into `dir`.
pub fn write(dir: &Path, b: &Bench) -> anyhow::Result<()> {
    figure(dir, &b.criterion)?;
    write_atomic(&dir.join("index.html"), page(b).as_bytes())?;
    Ok(())
}

/// The example of each family: its first history at the example noise, seed 0 (the steady
/// families' and the others' names carry the noise; the blow-up's too).
fn examples(c: &DriftCriterion) -> Vec<Labelled> {
    let tag = format!("sigma {EXAMPLE_SIGMA}");
    let mut out: Vec<Labelled> = Vec::new();
    for h in synthetic(EXAMPLE_SPACING, c) {
        let pick = match h.family {
            "settling" => h.name.starts_with("settling by 0.04 with tau 5 s"),
            "oscillation" => h.name.starts_with("oscillation of 0.02"),
            "slide" => h.name.starts_with("slide of 0.005"),
            "growth" => h.name.starts_with("exponential growth at 0.5"),
            "step" => h.name.starts_with("step of 0.02"),
            _ => true,
        };
        let noise = h.name.contains(&format!("{tag},")) || h.name.ends_with(&tag);
        let seed = !h.name.contains("seed") || h.name.ends_with("seed 0");
        if pick && noise && seed && !out.iter().any(|o| o.family == h.family) {
            out.push(h);
        }
    }
    out
}

/// One panel per family: the L-inf error from the developed time, its level and the alarm
/// line as the detector draws them, the true and the reported onset.
fn figure(dir: &Path, c: &DriftCriterion) -> anyhow::Result<()> {
    let panels: Vec<HistoryPanel> = examples(c)
        .iter()
        .map(|h| {
            let a = assess(&h.watch, c, h.divergence.clone());
            let v = &a.verdict;
            let from = h
                .watch
                .iter()
                .position(|w| w.t >= c.developed_s - 1e-9)
                .unwrap_or(0);
            let w = &h.watch[from..];
            let t: Vec<f64> = w.iter().map(|w| w.t).collect();
            let x: Vec<f64> = w.iter().map(|w| w.linf_rel).collect();
            // The level as the detector takes it: a centred running median over the
            // reference window's length, at least five samples.
            let half = ((c.window_s() / EXAMPLE_SPACING).round() as usize)
                .div_ceil(2)
                .max(2);
            let finite = x.iter().take_while(|x| x.is_finite()).count();
            let level = running_median(&x[..finite], half);
            let tol = v.tolerance.unwrap_or(f64::NAN);
            // The alarm line: the level's baseline (the level less its rise, the departure
            // times the tolerance) plus the tolerance.
            let alarm: Vec<(f64, f64)> = (0..finite)
                .map(|k| {
                    let d = a.departure[from + k];
                    (t[k], level[k] - d * tol + tol)
                })
                .collect();
            let verdict = match v.status {
                DriftStatus::Drifting => {
                    format!("drifting from {}", v.onset_s.map_or("?".into(), secs))
                }
                DriftStatus::Lost => format!(
                    "lost at {}{}",
                    v.diverged_at_s().map_or("?".into(), secs),
                    v.onset_s
                        .map(|o| format!(", after drifting from {}", secs(o)))
                        .unwrap_or_default()
                ),
                s => s.words().to_string(),
            };
            let truth = h
                .truth_s
                .map(|t| format!(" (true {})", secs(t)))
                .unwrap_or_default();
            HistoryPanel {
                title: format!("{}: called {verdict}{truth}", h.family),
                error: t.iter().copied().zip(x.iter().copied()).collect(),
                level: t.iter().copied().zip(level).collect(),
                alarm,
                truth: h.truth_s,
                onset: v.onset_s,
                lost: v.diverged_at_s(),
            }
        })
        .collect();
    plot::history_panels_svg(
        &dir.join(FIGURE),
        &format!(
            "One synthetic history per family, sampled every {} s, noise sigma {} of v0",
            EXAMPLE_SPACING, EXAMPLE_SIGMA
        ),
        &panels,
    )
}

fn rate(r: &Rates) -> String {
    format!(
        "{} false alarms on the {} quiet histories and {} of {} drifts caught within {} of their true time",
        r.false_alarms,
        r.quiet,
        r.in_time,
        r.drifting,
        secs(crate::analysis::drift_bench::MAX_DELAY_S)
    )
}

fn delays(r: &Rates) -> String {
    match (r.median_delay_s, r.max_delay_s) {
        (Some(m), Some(x)) => format!("median delay {}, largest {}", secs(m), secs(x)),
        _ => "no delay measured".into(),
    }
}

/// A fraction as a percentage to three figures, without trailing zeros ("1 %", "0.5 %").
fn percent(x: f64) -> String {
    format!("{} %", sig3(100.0 * x))
}

fn opt_secs(t: Option<f64>) -> String {
    t.map_or("—".into(), secs)
}

/// Per family: its label, histories, and at each spacing those right and the delays of the
/// drifts detected.
struct Family {
    name: String,
    expect: Expect,
    n: usize,
    right: Vec<usize>,
    delay: Vec<(Option<f64>, Option<f64>)>,
}

fn families(h: &[Scored]) -> Vec<Family> {
    let mut names: Vec<&str> = Vec::new();
    for x in h {
        if !names.contains(&x.family.as_str()) {
            names.push(&x.family);
        }
    }
    names
        .iter()
        .map(|&name| {
            let of = |dt: f64| -> Vec<&Scored> {
                h.iter()
                    .filter(|x| x.family == name && x.spacing_s == dt)
                    .collect()
            };
            let first = of(SPACINGS[0]);
            Family {
                name: name.to_string(),
                expect: first[0].expect,
                n: first.len(),
                right: SPACINGS
                    .iter()
                    .map(|&dt| of(dt).iter().filter(|x| x.right).count())
                    .collect(),
                delay: SPACINGS
                    .iter()
                    .map(|&dt| {
                        let d: Vec<f64> = of(dt)
                            .iter()
                            .filter(|x| x.status == DriftStatus::Drifting)
                            .filter_map(|x| x.delay_s)
                            .collect();
                        (quantile(&d, 0.5), d.iter().copied().reduce(f64::max))
                    })
                    .collect(),
            }
        })
        .collect()
}

fn expect_words(e: Expect) -> &'static str {
    e.status().words()
}

fn found(b: &Bench) -> Markup {
    let right = b.records.iter().filter(|r| r.right).count();
    let goal_met = |r: &Rates| r.false_alarms == 0 && r.in_time == r.drifting;
    let met: Vec<String> = b
        .rates
        .iter()
        .filter(|r| goal_met(r))
        .map(|r| secs(r.spacing_s))
        .collect();
    let others: (usize, usize) = b
        .rates
        .iter()
        .fold((0, 0), |a, r| (a.0 + r.other_right, a.1 + r.other));
    html! {
        ul {
            @for r in &b.rates {
                li {
                    "Sampled every " (secs(r.spacing_s)) ": " (rate(r)) " (" (delays(r)) ")"
                    @if r.detected > r.in_time {
                        "; " (r.detected - r.in_time) " more caught late (listed below)"
                    }
                    @if r.drifting > r.detected {
                        "; " (r.drifting - r.detected) " missed"
                    }
                    "."
                }
            }
            li {
                "The other labels (wrong state, frozen, lost): " (others.0) " of " (others.1)
                " histories right. The labelled run records: " (right) " of "
                (b.records.len()) " right"
                @for (k, r) in b.records.iter().filter(|r| !r.right).enumerate() {
                    (if k == 0 { "; wrong: " } else { "; " })
                    code { (r.record) } " (labelled " (expect_words(r.expect))
                    @if let Some([a, z]) = r.onset_window_s {
                        " from " (sig3(a)) "-" (secs(z))
                    }
                    ", called " (r.summary) ")"
                }
                "."
            }
        }
        p {
            "The goal: no false alarm, and every drift caught within "
            (secs(b.max_delay_s)) " of its true time (when it has moved "
            (percent(b.criterion.departure_tol)) " of v0 past " (b.criterion.noise_z)
            " standard deviations of its noise). "
            @match met.len() {
                0 => { "It is met at neither spacing." }
                n if n == b.rates.len() => { "It is met at both spacings." }
                _ => { "It is met at " (met.join(" and ")) " spacing only." }
            }
        }
    }
}

fn page(b: &Bench) -> String {
    let fams = families(&b.histories);
    let misses: Vec<&Scored> = b.histories.iter().filter(|h| !h.right).collect();
    let earliest = b
        .histories
        .iter()
        .filter(|h| h.status == DriftStatus::Drifting && h.delay_s.is_some_and(|d| d < 0.0))
        .min_by(|a, z| a.delay_s.unwrap().total_cmp(&z.delay_s.unwrap()));
    let body = html! {
        p { a href="../index.html" { "all results" } }
        h1 { "The drift detector's benchmark" }
        (finding(
            "Does the drift detector stay quiet on error histories that do not drift, catch those that do soon after their true onset, at the two sample spacings of the records (0.1 s, 1 s), and give committed run records the verdicts read from their error traces?",
            found(b),
        ))
        figure {
            a href=(FIGURE) { img src=(FIGURE) alt="example histories"; }
            figcaption {
                "One history of each family at " (secs(EXAMPLE_SPACING)) " spacing and noise "
                "sigma " (EXAMPLE_SIGMA) " of v0, from " (secs(b.criterion.developed_s))
                " (the flow counts as developed; the detector reads nothing earlier): the L-inf "
                "error as sampled (thin), its level, the running median over "
                (secs(b.criterion.window_s())) " (thick), and the alarm line, the level's lowest "
                "since the run settled plus the tolerance (dotted, from the settled time). "
                "Grey: the true onset; dashed: the onset reported; red: the run lost. Each "
                "panel's value axis is fitted to its own data."
            }
        }
        h2 { "What was run" }
        p {
            "Synthetic histories of the L-inf error over v0 of a channel run (" (secs(T_END))
            " long, steady level 0.5 % of v0, a start-up transient gone by 1 s), each with white "
            "Gaussian noise of standard deviation " (SIGMAS.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", "))
            " of v0 and " (SEEDS) " seeds, sampled every 0.1 s (a run's own record) and every "
            "1 s (a study member's record). Quiet (must not be called drifting or lost): steady, "
            "settling toward the exact solution (by 3-15 % of v0, time constants 1-15 s), "
            "bounded oscillation (0.6-2 % of v0, periods 2-10 s). Drifting: a slide (0.002-0.1 "
            "of v0 per s), exponential growth (0.2-1 per s), a step (2 % or 10 %), the flow "
            "stopping at 10 s. Others: a steady error of 10 % (wrong state), a flow that never "
            "developed (frozen), a blow-up to a non-finite value at 14 s (lost). A drift's true "
            "time is when its noise-free rise first reaches " (percent(b.criterion.departure_tol))
            " of v0 plus " (b.criterion.noise_z) " sigma; a drift too slow to reach it "
            (secs(b.criterion.persist_s + 1.0)) " before the end is left out. The criterion is "
            "the default for every run: " (b.criterion.describe()) "."
        }
        h2 { "Rates per sample spacing" }
        table {
            tr {
                th { "spacing" } th { "quiet histories" } th { "false alarms" }
                th { "drifting histories" } th { "detected" }
                th { "within " (secs(b.max_delay_s)) } th { "delay median" }
                th { "delay largest" } th { "delay smallest" } th { "other labels right" }
            }
            @for r in &b.rates {
                tr {
                    td { (secs(r.spacing_s)) }
                    td { (r.quiet) }
                    td { (r.false_alarms) }
                    td { (r.drifting) }
                    td { (r.detected) }
                    td { (r.in_time) }
                    td { (opt_secs(r.median_delay_s)) }
                    td { (opt_secs(r.max_delay_s)) }
                    td { (opt_secs(r.min_delay_s)) }
                    td { (r.other_right) " of " (r.other) }
                }
            }
        }
        p {
            "The delay is the onset reported less the true time, over the drifts called drifting. "
            "A negative one is an onset reported before the true time, on a drift already under "
            "way: the true time is set by the noise's true sigma, the tolerance by the sigma the "
            "detector measures from the record, and the level, a centred median, sees half a "
            "window ahead."
            @if let Some(e) = earliest {
                " The earliest: " (e.family) ", " (e.name) ", sampled every " (secs(e.spacing_s))
                ", reported from " (opt_secs(e.onset_s)) " against a true time of "
                (opt_secs(e.truth_s)) "."
            }
        }
        h2 { "Per family" }
        table {
            tr {
                th.l { "family" } th.l { "label" } th { "histories per spacing" }
                @for dt in SPACINGS {
                    th { "right at " (secs(dt)) } th { "delay median / largest at " (secs(dt)) }
                }
            }
            @for f in &fams {
                tr {
                    td.l { (f.name) }
                    td.l { (expect_words(f.expect)) }
                    td { (f.n) }
                    @for (k, _) in SPACINGS.iter().enumerate() {
                        td { (f.right[k]) }
                        td {
                            @match f.delay[k] {
                                (Some(m), Some(x)) => { (secs(m)) " / " (secs(x)) }
                                _ => { "—" }
                            }
                        }
                    }
                }
            }
        }
        h2 { "Labelled run records" }
        p {
            "Committed records of this harness, each labelled by eye from its own error trace "
            "(the L-inf, RMS and v_y errors and the largest speed, once a second; "
            code { "experiments/drift/labels.toml" } "), then judged again from its samples by "
            "the detector. A drift's label holds a window its onset must fall in (a loss after "
            "a drift: the drift's onset)."
        }
        table {
            tr {
                th.l { "record" } th.l { "scene" } th.l { "label" } th.l { "why" }
                th.l { "the detector" } th { "right" }
            }
            @for r in &b.records {
                tr {
                    td.l { code { (r.record) } }
                    td.l { (r.scene) }
                    td.l {
                        (expect_words(r.expect))
                        @if let Some([a, z]) = r.onset_window_s {
                            ", onset in " (sig3(a)) "-" (secs(z))
                        }
                    }
                    td.l { (r.why) }
                    td.l { (r.summary) }
                    td { @if r.right { "yes" } @else { strong { "no" } } }
                }
            }
        }
        h2 { "The misses" }
        @if misses.is_empty() {
            p { "None: every synthetic history was given its label's verdict in time." }
        } @else {
            table {
                tr {
                    th.l { "history" } th { "spacing" } th.l { "label" } th { "true time" }
                    th { "onset reported" } th.l { "the detector" }
                }
                @for h in &misses {
                    tr {
                        td.l { (h.family) ": " (h.name) }
                        td { (secs(h.spacing_s)) }
                        td.l { (expect_words(h.expect)) }
                        td { (opt_secs(h.truth_s)) }
                        td { (opt_secs(h.onset_s)) }
                        td.l { (h.summary) }
                    }
                }
            }
        }
        h2 { "What the benchmark does not show" }
        ul {
            li {
                "The synthetic noise is white and Gaussian. A run's own error is neither: it is "
                "correlated from sample to sample and has spikes (a particle passing a wall row). "
                "The robust noise measure and the running median are meant for that, but the "
                "rates above are measured on white noise only."
            }
            li {
                "Each synthetic history is one error channel, the L-inf error (with the largest "
                "speed for the freeze). A run is judged on several (L-inf, RMS, v_y, the banded "
                "error), the earliest drift of any counting; the joint judgement is tried only on "
                "the " (b.records.len()) " labelled records."
            }
            li {
                "The records are few and were labelled by one reader; their onset windows are "
                "as wide as the trace, sampled once a second, allows. The families are the "
                "behaviours this harness's runs show; another code's runs may show others."
            }
        }
        p { a href="detector-bench.json" { "detector-bench.json" } " holds every number on this page." }
    };
    shell("The drift detector's benchmark", body)
}
