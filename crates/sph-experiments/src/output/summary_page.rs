//! A study's page: `DIR/index.html` with its plots (`survival.svg`, `heatmap.svg`,
//! `bands.svg`) beside it, drawn from the summary [`crate::analysis::summary`] computed.

use super::plot;
use crate::analysis::finding::{cell_words, sig3, signed};
use crate::analysis::stats::{Interval, KaplanMeier, MedianTime};
use crate::analysis::summary::Heatmap;
use crate::analysis::summary::{
    Cell, Summary, VortexCell, BAND_CELLS, CHECKPOINTS_S, PAPER_ONSET_S,
};
use crate::records::write_atomic;
use crate::setup::Which;
use maud::html;
use std::path::Path;

/// Draw the plots and write the page into `dir`.
pub fn write(dir: &Path, s: &Summary) -> anyhow::Result<()> {
    plots(dir, s)?;
    write_atomic(&dir.join("index.html"), page(s, dir).as_bytes())?;
    Ok(())
}

/// The page's plots: survival curves per value of one axis (pooled over the others), a heat
/// map over two axes, and each cell's error band.
fn plots(dir: &Path, s: &Summary) -> anyhow::Result<()> {
    let name = s.study.as_str();
    let horizon = s.horizon_s;
    if let Some((axis, kms)) = &s.page.survival {
        let curves: Vec<(String, &KaplanMeier)> = kms
            .iter()
            .map(|(n, k)| {
                let value = n.split_once(" = ").map_or(n.as_str(), |(_, v)| v);
                (value_words(axis, value), k)
            })
            .collect();
        plot::survival_svg(
            &dir.join("survival.svg"),
            &format!(
                "{name}: drift onset by {} (Kaplan-Meier, 95 % band)",
                axis_words(axis)
            ),
            &curves,
            horizon,
        )?;
    }
    for (h, file) in s.page.heatmap.iter().map(|h| (h, "heatmap.svg")).chain(
        s.page
            .onset_heatmap
            .iter()
            .map(|h| (h, "heatmap-onset.svg")),
    ) {
        // Onsets on a log axis from 0.1 s to the horizon (not reached: beyond it); fractions
        // from 0 to 1.
        let (what, fmt, scale): (&str, Box<dyn Fn(f64) -> String>, plot::HeatScale) = if h.onset {
            (
                "median onset (s): drift or loss",
                Box::new(move |v| {
                    if v.is_infinite() {
                        format!("> {} s", plot::fmt_sig(horizon))
                    } else {
                        format!("{} s", sig3(v))
                    }
                }),
                onset_scale(h, horizon),
            )
        } else {
            (
                "fraction steady to the end",
                Box::new(|v| format!("{:.0} %", 100.0 * v)),
                plot::HeatScale {
                    lo: 0.0,
                    hi: 1.0,
                    log: false,
                },
            )
        };
        let words = |axis: &str, labels: &[String]| -> Vec<String> {
            labels.iter().map(|l| value_words(axis, l)).collect()
        };
        plot::heatmap_svg(
            &dir.join(file),
            &format!("{name}: {what}"),
            (&axis_words(&h.x_axis), &words(&h.x_axis, &h.x_labels)),
            (&axis_words(&h.y_axis), &words(&h.y_axis, &h.y_labels)),
            &h.values,
            &*fmt,
            scale,
        )?;
    }
    let mut shown: Vec<&Cell> = s.cells.iter().collect();
    let title = if shown.len() > BAND_CELLS {
        let at_1s = |c: &Cell| {
            c.linf
                .iter()
                .find(|q| (q.t - 1.0).abs() < 1e-9)
                .and_then(|q| q.median)
                .unwrap_or(f64::INFINITY)
        };
        shown.sort_by(|a, b| at_1s(a).total_cmp(&at_1s(b)));
        shown.truncate(BAND_CELLS);
        format!("{name}: L-inf error, median and 10-90 %, the {BAND_CELLS} cells lowest at 1 s")
    } else {
        format!("{name}: L-inf error, median and 10-90 % per cell")
    };
    // Each panel is named by what sets its cell apart; what all shown cells share goes in the
    // title once.
    let parts: Vec<Vec<&str>> = shown
        .iter()
        .map(|c| c.cell.split_whitespace().collect())
        .collect();
    let common: Vec<&str> = parts
        .first()
        .map(|first| {
            first
                .iter()
                .copied()
                .filter(|p| parts.iter().all(|q| q.contains(p)))
                .collect()
        })
        .unwrap_or_default();
    let bands: Vec<(String, plot::Band)> = shown
        .iter()
        .zip(&parts)
        .map(|(c, p)| {
            let own: Vec<&str> = p.iter().copied().filter(|x| !common.contains(x)).collect();
            let name = if own.is_empty() {
                c.cell.clone()
            } else {
                own.join(" ")
            };
            (crate::analysis::finding::cell_words(&name), c.band.clone())
        })
        .collect();
    let title = if common.is_empty() || shown.len() < 2 {
        title
    } else {
        format!(
            "{title}; all {}",
            crate::analysis::finding::cell_words(&common.join(" "))
        )
    };
    plot::bands_svg(&dir.join("bands.svg"), &title, &bands)?;
    Ok(())
}

fn interval(i: &Interval) -> String {
    if i.estimate.is_nan() {
        "—".into()
    } else {
        format!(
            "{:.0} % [{:.0}, {:.0}]",
            100.0 * i.estimate,
            100.0 * i.low,
            100.0 * i.high
        )
    }
}

/// A time in seconds for a table: one decimal, or three significant figures under 0.1 s (an
/// early loss at 0.024 s is not "0.0").
fn time(t: Option<f64>) -> String {
    t.map_or("—".into(), |t| {
        if t != 0.0 && t.abs() < 0.1 {
            sig3(t)
        } else {
            format!("{t:.1}")
        }
    })
}

/// The study's page: the definition, the cells, the comparisons, the throughput and the plots
/// (the SVG files beside it), with nothing fetched from elsewhere.
fn page(s: &Summary, dir: &Path) -> String {
    let head = s.page.head.as_ref();
    let study = head.map(|h| &h.study);
    let pct = |v: Option<f64>| v.map_or("—".into(), |v| format!("{:.2} %", 100.0 * v));
    let definition = study.map(|st| {
        serde_json::to_string_pretty(&serde_json::json!({
            "reproduction": st.reproduction,
            "base": st.base,
            "axes": st.axes,
            "exclude": st.exclude,
            "seeds": st.seeds,
            "sample_interval_s": st.sample_interval_s,
            "record_interval_s": st.record_interval_s,
            "stop_on_drift": st.stop_on_drift,
            "drift": st.drift,
            "compare": st.compare,
            "plots": st.plots,
        }))
        .unwrap_or_default()
    });
    let left = "text-align:left";
    let has_claim = s.cells.iter().any(|c| c.claim.is_some());
    let tp = &s.throughput;
    // The member table's times: those the rows were kept at (the vortex's differ from the
    // channel's).
    let times: Vec<f64> = s
        .cells
        .iter()
        .flat_map(|c| c.member_rows.first())
        .map(|m| m.at.iter().map(|a| a.t).collect())
        .next()
        .unwrap_or_else(|| CHECKPOINTS_S.to_vec());
    let vortex = s.cells.iter().any(|c| c.vortex.is_some());
    // One member per cell: the cells' table would repeat the members' with intervals of n = 1.
    let one_each = s.cells.len() > 1 && s.cells.iter().all(|c| c.members == 1 && c.recorded == 1);
    let atlas = s.page.onset_heatmap.is_some() && s.page.heatmap.is_some();
    // The files the page links, in the form they are kept in (compressed in a committed study).
    let form = |f: &str| {
        crate::records::json_form(&dir.join(f))
            .file_name()
            .map_or(f.to_string(), |n| n.to_string_lossy().into_owned())
    };
    let (summary_file, study_file) = (form("summary.json"), form("study.json"));
    let body = html! {
        h1 { "Study " (s.study) }
        (super::page::finding_as(
            "Studied",
            study.map_or("", |st| st.description.as_str()),
            study_found(s),
        ))
        @if let (Some(frac), Some(_)) = (&s.page.heatmap, &s.page.onset_heatmap) {
            h2 { "Atlas" }
            (held_words(frac, s.horizon_s))
            div.atlas {
                @for f in ["heatmap.svg", "heatmap-onset.svg"] {
                    @if dir.join(f).is_file() {
                        a href=(f) { img src=(f) alt=(f); }
                    }
                }
            }
        }
        p {
            "Stage: " (study.map_or("—", |st| st.stage.as_str())) ". "
            (s.recorded) " of " (s.members) " members recorded; horizon " (s.horizon_s) " s; sphx "
            (head.map_or("", |h| h.provenance.crate_version.as_ref())) " at commit "
            code { (head.map_or("", |h| h.provenance.git_commit.as_ref())) }
            "; definition hash " code { (s.definition_hash) } ". "
            (format!("{:.0}", s.members_per_thread_hour))
            " members per thread-hour of their own run time."
        }
        @if !s.record_builds.is_empty() {
            p {
                "The member records come from "
                (if s.record_builds.len() == 1 { "one build" } else { "several builds" }) ": "
                @for (k, b) in s.record_builds.iter().enumerate() {
                    @if k > 0 { "; " }
                    "commit " code { (b.git_commit) } " (physics " code { (b.physics) } "): "
                    (b.members) " members"
                }
                "."
            }
        }
        @if s.cells.iter().any(|c| c.vortex.is_some()) {
            (vortex_table(s))
        }
        @if !s.comparisons.is_empty() {
            h2 { "Comparisons" }
            p {
                "Log-rank test of the onset (when a member that settled accurate left that state: its drift, or its loss when no drift came first; members steady to the end right-censored, frozen and wrong-state members left out) between two selections of members."
            }
            table {
                tr {
                    th { "comparison" } th { "a" } th { "b" } th { "members" }
                    th { "drifted: observed / expected" } th { "median onset a (s)" }
                    th { "median onset b (s)" } th { "chi-square" } th { "p" }
                    th { "lost: a / b (median s)" }
                }
                @for c in &s.comparisons {
                    tr {
                        td style=(left) { (c.name) }
                        td.l { (crate::analysis::finding::selector_words(&c.a)) }
                        td.l { (crate::analysis::finding::selector_words(&c.b)) }
                        td { (c.n[0]) " / " (c.n[1]) }
                        td {
                            (c.test.observed[0]) " / " (format!("{:.1}", c.test.expected[0])) ", "
                            (c.test.observed[1]) " / " (format!("{:.1}", c.test.expected[1]))
                        }
                        td { (median(&c.median_onset[0])) }
                        td { (median(&c.median_onset[1])) }
                        td { (format!("{:.2}", c.test.chi2)) }
                        td { (crate::analysis::finding::p_words(c.test.p_value)) }
                        td {
                            @if let Some(l) = &c.lost {
                                @for (k, x) in l.iter().enumerate() {
                                    @if k == 1 { " / " }
                                    (x.lost) " of " (x.finished)
                                    @if let Some(m) = x.median_s { " (" (time(Some(m))) ")" }
                                }
                            } @else { "—" }
                        }
                    }
                }
            }
        }
        @if !s.nearest_fig3.is_empty() {
            h2 { "Nearest the paper's Fig. 3" }
            p {
                "The cells of conventional SPH with eq. 14 (the method of the paper's Fig. 3), nearest first. The paper's Fig. 3: conventional SPH agrees with the analytic profile to about 1 s and has visibly left it by 10 s. Here: paper-like = settled on an accurate state (median L-inf over its settled window at most 5 % of v0) and left it (a drift onset, or a loss with no drift before it) in "
                (PAPER_ONSET_S.0) "-" (PAPER_ONSET_S.1)
                " s; distance = ln(L-inf median at 1 s / 5 %) where above 5 %, plus the log distance of the median onset from that window (0 inside)."
            }
            table {
                tr {
                    th { "cell" } th { "paper-like" } th { "L-inf median at 1 s" }
                    th { "median onset (s)" } th { "distance" }
                }
                @for n in &s.nearest_fig3 {
                    tr {
                        td style=(left) { (cell_words(&n.cell)) }
                        // No judged member (every one lost before it developed): no fraction.
                        td { (if n.paper_like.is_finite() { format!("{:.0} %", 100.0 * n.paper_like) } else { "—".to_string() }) }
                        td { (pct(n.linf_1s)) }
                        td { (time(n.median_onset)) }
                        td { (format!("{:.2}", n.distance)) }
                    }
                }
            }
        }
        h2 { "Plots" }
        @for (f, what) in captions(s) {
            @if dir.join(f).is_file() && !(atlas && f.starts_with("heatmap")) {
                figure {
                    a href=(f) { img src=(f) alt=(f) style="max-width:100%"; }
                    figcaption { (what) }
                }
            }
        }
        @if s.cells_without_records > 0 {
            p {
                (s.cells_without_records)
                " cells have no record yet (a shard, or an interrupted study: "
                code { "--resume" } " completes it) and are left out below."
            }
        }
        h2 { "Cells" }
        p {
            @if has_claim {
                "Table 1's claim: v_max within 1 % of v0 at 10, 20 and 30 s and the L-inf error within 2 % at every recorded second from 1 s to the end, the run not lost. "
            }
            "Member records are " code { "members/<id>.json" }
            " beside this page where the study was run (the committed reference results keep this page, "
            a href=(summary_file) { (summary_file) }
            " with every member at 1, 10, 20 and 30 s, " a href=(study_file) { (study_file) }
            @if dir.join("sessions.json").exists() {
                " and " a href="sessions.json" { "sessions.json" }
            } @else {
                "; no sessions.json: the study was stopped before it could record its session"
            }
            ")"
            @if let Some(f) = crate::study::packed_path(dir).and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned())) {
                "; in compact form, one line each with what this page reads of it, in "
                a href=(f) { (f) }
                " (" code { "sphx pack" } ")"
            }
            ". Fractions of the judged members with 95 % Wilson intervals. The onset is when a member that settled on an accurate state left it: its drift onset, or its loss when no drift came first; members still steady at the end of their record are right-censored, and frozen or wrong-state members, which never held an accurate state, are not in it (Kaplan-Meier median and its 95 % interval; — where not reached)."
        }
        @if one_each {
            p {
                "Each cell is one member (one seed, no repeats): the members table below is the cells' table."
            }
        } @else {
        details {
        summary { (s.cells.len()) " cells: the full table" }
        table.sortable {
            tr {
                th { "cell" } th { "members" } th { "lost" } th { "frozen" } th { "wrong state" }
                th { "drifting" } th { "steady" } th { "too short / error" } th { "settled accurate" }
                @if has_claim { th { "Table 1's claim held" } }
                th { "median onset (s)" } th { "L-inf median at 1 s" } th { "at the end" }
                th { "mean wall time" } th { "records" }
            }
            @for c in &s.cells {
                tr {
                    td style=(left) { (cell_words(&c.cell)) }
                    td { (c.recorded) " / " (c.members) }
                    @for k in &crate::analysis::summary::CLASSES[..5] {
                        td { (c.fraction(k).map_or("—".to_string(), interval)) }
                    }
                    td { (c.count("too-short")) " / " (c.errors) }
                    td { (interval(&c.accurate)) }
                    @if has_claim {
                        td {
                            @if let Some(cl) = &c.claim {
                                (cl.held) " of " (cl.n) " " (interval(&cl.interval))
                            } @else { "—" }
                        }
                    }
                    td {
                        (time(c.median_onset.estimate)) " [" (time(c.median_onset.low)) ", "
                        (time(c.median_onset.high)) "]"
                    }
                    td { (pct(c.linf.first().and_then(|q| q.median))) }
                    td { (pct(c.linf.last().and_then(|q| q.median))) }
                    td { (format!("{:.1} s", c.mean_wall_s)) }
                    td style=(left) { (c.member_ids.join(" ")) }
                }
            }
        }
        }
        }
        h2 { "Members" }
        details {
            summary {
                (s.cells.iter().map(|c| c.member_rows.len()).sum::<usize>())
                " members: each with its verdict, onset, loss and errors, and how to rerun one"
            }
            p {
                "Rerun one member, with its record and its figures: "
                code { "sphx study experiments/" (s.study) ".toml --only ID" }
                " (its page goes to " code { "out/studies/" (s.study) "/members/ID/" } ")."
            }
            table.sortable {
                tr {
                    th.l { "cell" } th.l { "id" } th { "seed" } th.l { "verdict" }
                    th { "onset (s)" } th { "lost at (s)" }
                    @if one_each && has_claim { th { "Table 1's claim" } }
                    @for t in &times { th { "L-inf at " (t) " s" } }
                    @if vortex {
                        @for t in &times { th { "L1 of the speed at " (t) " s" } }
                        th { "fitted decay (1/s)" }
                    }
                    th { "wall time" }
                }
                @for c in &s.cells {
                    @for m in &c.member_rows {
                        tr {
                            td.l { (cell_words(&c.cell)) }
                            td.l { code { (m.id) } }
                            td { (m.seed.map_or("—".to_string(), |x| x.to_string())) }
                            td.l { (crate::analysis::summary::current_name(&m.status).replace('-', " ")) }
                            td { (time(m.onset_s)) }
                            td {
                                (time(m.lost_s))
                                @if let Some(k) = &m.lost_kind {
                                    " (" (crate::analysis::finding::loss_words(k)) ")"
                                }
                            }
                            @if one_each && has_claim {
                                td.l {
                                    (c.claim.as_ref().map_or("—", |cl| if cl.held_by_all() { "held" } else { "not held" }))
                                }
                            }
                            @for &t in &times {
                                td {
                                    (pct(m.at.iter().find(|a| (a.t - t).abs() < 1e-9).and_then(|a| a.linf_rel)))
                                }
                            }
                            @if vortex {
                                @for &t in &times {
                                    td {
                                        (pct(m.at.iter().find(|a| (a.t - t).abs() < 1e-9).and_then(|a| a.l1_speed)))
                                    }
                                }
                                td {
                                    (m.vortex.as_ref().map_or("—".to_string(), |v| format!("{:.4} ({})", v.fitted_decay, signed(v.decay_error()))))
                                }
                            }
                            td { (m.wall_s.map_or("—".to_string(), |w| format!("{w:.1} s"))) }
                        }
                    }
                }
            }
        }
        @if !tp.sessions.is_empty() {
            h2 { "Throughput" }
            p {
                (tp.sessions.len()) " session(s), " (tp.members_run) " members run in "
                (format!("{:.0}", tp.wall_s)) " s of wall time: "
                (format!("{:.0}", tp.members_per_hour)) " members per hour on "
                (tp.sessions.iter().map(|x| x.jobs).max().unwrap_or(1))
                " thread(s); the members' runs took " (format!("{:.1}", 100.0 * tp.solver_share))
                " % of the thread time (the rest: the estimate before the start, record writing, threads idle at the end)."
            }
        }
        @if let Some(d) = &definition {
            h2 { "Definition" }
            details {
                summary { "The study as it was run (" a href=(study_file) { (study_file) } ")" }
                pre { (d) }
            }
        }
    };
    super::page::shell(&format!("study {}", s.study), body)
}

/// The Taylor-Green cells by the field's measures: the peak speed's decay rate fitted over
/// each run against the exact one, and the L1 error of the speed.
fn vortex_table(s: &Summary) -> maud::Markup {
    let cells: Vec<(&Cell, &VortexCell)> = s
        .cells
        .iter()
        .filter_map(|c| c.vortex.as_ref().map(|v| (c, v)))
        .collect();
    let exact = cells.first().map_or(f64::NAN, |(_, v)| v.exact_decay);
    let times: Vec<f64> = cells
        .first()
        .map(|(_, v)| v.l1.iter().map(|x| x.0).collect())
        .unwrap_or_default();
    let pct = |v: Option<f64>| v.map_or("—".into(), |v| format!("{:.2} %", 100.0 * v));
    html! {
        h2 { "The vortex: decay rate and L1 error" }
        p {
            "Per cell: the decay rate of the peak speed, the least-squares slope of ln v_max over the run (for the members kept to the horizon; a lost run has no decay rate), against the exact "
            (format!("{exact:.4}")) " 1/s (-8 pi^2 / Re); and the L1 error of the speed over the current amplitude (PySPH's measure). With several members, the median and the range of the decay error, and the median L1 error of the members whose record reaches the time."
        }
        table.sortable {
            tr {
                th.l { "cell" } th { "fitted / finished" } th { "decay error" } th { "fitted over (s)" }
                @for t in &times { th { "L1 at " (t) " s" } }
                th { "lost" }
            }
            @for (c, v) in &cells {
                tr {
                    td.l { (cell_words(&c.cell)) }
                    td { (v.n) " / " (v.finished) }
                    td {
                        @if let Some(d) = &v.decay_error {
                            (signed(d.median))
                            @if v.n > 1 {
                                " [" (signed(d.min)) ", " (signed(d.max)) "]"
                            }
                        } @else { "—" }
                    }
                    td {
                        @if let Some((a, b)) = v.fit_span_s { (time(Some(a))) "-" (time(Some(b))) } @else { "—" }
                    }
                    @for (_, n, m) in &v.l1 {
                        td { (pct(*m)) @if v.n > 1 { " (" (n) ")" } }
                    }
                    td {
                        @if v.lost == 0 { "none" } @else {
                            (v.lost) " of " (v.finished) ", from " (v.first_lost_s.map_or("—".to_string(), sig3)) " s"
                        }
                    }
                }
            }
        }
    }
}

/// The study's answer: the headline, then one item per cell or comparison that answers it.
fn study_found(s: &Summary) -> maud::Markup {
    let (head, items) = crate::analysis::finding::study_answer(s);
    let older = s.cells.iter().any(|c| c.older_verdicts());
    // An atlas answers in sentences first: how each axis's members ended.
    let atlas = s.page.onset_heatmap.is_some() && s.page.heatmap.is_some();
    let plain = if atlas {
        crate::analysis::finding::atlas_sentences(s)
    } else {
        Vec::new()
    };
    html! {
        @if older {
            strong { "Judged by the previous drift detector" }
            " (a banded profile's departure from its 1-2 s mean, which called accurate and settling runs drifting): this study is kept as its summary, without the member records to judge again, and is to be rerun. Its verdicts below are that detector's, in today's words. "
        }
        (head)
        @if !plain.is_empty() {
            @for p in &plain { p { (p) "." } }
            details {
                summary { "The statistics: " (items.len()) " tests and cells" }
                ul { @for i in &items { li { (i) "." } } }
            }
        } @else if !items.is_empty() {
            ul { @for i in &items { li { (i) "." } } }
        }
    }
}

/// The atlas's cells that every member held to the horizon, named by column: a sentence, then
/// per column its rows (e.g. "jitter 0.1 (3 of 32): fpm, morris; fpm, adami; kgc, morris").
fn held_words(h: &Heatmap, horizon: f64) -> maud::Markup {
    let cols: Vec<(String, usize, String)> = h
        .x_labels
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let rows: Vec<&str> = h
                .y_labels
                .iter()
                .zip(&h.values)
                .filter(|(_, r)| r[i] == Some(1.0))
                .map(|(y, _)| y.as_str())
                .collect();
            let words = if rows.is_empty() {
                "none".to_string()
            } else {
                rows.join("; ")
            };
            (format!("{} {x}", axis_words(&h.x_axis)), rows.len(), words)
        })
        .collect();
    html! {
        p {
            "Steady to " (plot::fmt_sig(horizon)) " s in every member of the cell (settled accurate, no drift, not lost: the left map's 100 % cells), of "
            (h.y_labels.len()) " rows:"
        }
        ul {
            @for (col, n, rows) in &cols {
                li { b { (col) } " (" (n) "): " (rows) }
            }
        }
    }
}

/// A median onset with its interval.
fn median(x: &MedianTime) -> String {
    format!("{} [{}, {}]", time(x.estimate), time(x.low), time(x.high))
}

/// The colour scale of a heat map of median onsets: log, from half the earliest onset shown
/// (at least 0.1 s) to the horizon, so that the cells' colours spread over the bar.
fn onset_scale(h: &Heatmap, horizon: f64) -> plot::HeatScale {
    let earliest = h
        .values
        .iter()
        .flatten()
        .flatten()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let hi = horizon.max(0.2);
    let lo = if earliest.is_finite() {
        (0.5 * earliest).clamp(0.1, 0.5 * hi)
    } else {
        0.1
    };
    plot::HeatScale { lo, hi, log: true }
}

/// A value of an axis in words: a variant as [`cell_words`] puts it ("shifting 0.1", "the
/// base setup"), another axis's value as it is.
fn value_words(axis: &str, value: &str) -> String {
    if axis == "variant" {
        cell_words(value)
    } else {
        value.to_string()
    }
}

/// An axis of a study file in words ("sound_speed_factor" -> "sound speed factor"; the
/// one-at-a-time variants -> "variant").
fn axis_words(axis: &str) -> String {
    axis.replace('_', " ")
}

/// The paper's setup a study's members start from, in words.
fn setup_words(reproduction: Option<Which>) -> String {
    match reproduction.and_then(Which::entry) {
        Some(e) if e.starting_run().is_some() => {
            format!("the paper's {} setup ({})", e.label, e.about)
        }
        _ => "the paper's channel".to_string(),
    }
}

/// The plots of a study page, each with a caption written for this study: what its members
/// start from, which axis the curves split by and what they pool over, which statistic the
/// heat map shows over which axes, which cells the bands show.
fn captions(s: &Summary) -> Vec<(&'static str, String)> {
    let study = s.page.head.as_ref().map(|h| &h.study);
    let reproduction = study.map(|st| st.reproduction);
    // A base on another scene than the paper's channel starts from that scene, not the paper.
    let own_scene = study
        .and_then(|st| st.base.get("scene"))
        .and_then(|v| v.as_str())
        .filter(|k| *k != "poiseuille");
    let mut axes: Vec<String> = study
        .map(|st| st.axes.iter().map(|(a, _)| a.clone()).collect())
        .unwrap_or_default();
    if study.is_some_and(|st| !st.one_at_a_time.is_empty()) {
        axes.push("variant".into());
    }
    let others = |shown: &[&str]| -> String {
        let rest: Vec<String> = axes
            .iter()
            .filter(|a| !shown.contains(&a.as_str()))
            .map(|a| axis_words(a))
            .collect();
        if rest.is_empty() {
            "the seeds".into()
        } else {
            format!("the seeds and {}", rest.join(", "))
        }
    };
    let mut out = Vec::new();
    if let Some((axis, kms)) = &s.page.survival {
        let members: usize = kms.iter().map(|(_, k)| k.n).sum();
        // The paper's Fig. 3 is a member only where the study keeps its scheme and layout.
        let keeps_fig3 = study.is_some_and(|st| {
            let changed = |k: &str| {
                st.base.contains_key(k)
                    || st.axes.iter().chain(&st.one_at_a_time).any(|(a, _)| a == k)
            };
            !["scheme", "layout", "jitter", "scene"]
                .iter()
                .any(|k| changed(k))
        });
        let paper = if reproduction == Some(Which::Fig3) && keeps_fig3 {
            " The paper's Fig. 3 is one such member: its profile leaves the analytic one between 1 and 10 s."
        } else {
            ""
        };
        let base = study.map_or(String::new(), |st| {
            if st.base.is_empty() {
                String::new()
            } else {
                let set: Vec<String> = st
                    .base
                    .iter()
                    .map(|(k, v)| format!("{k} = {}", crate::setup::resolve::label(v)))
                    .collect();
                format!(", with {}", set.join(", "))
            }
        });
        out.push((
            "survival.svg",
            format!(
                "The fraction of the members that settled on an accurate state and still hold it, against time (Kaplan-Meier, with 95 % bands): a member leaves at its drift onset, or at its loss when no drift came first; one still steady at the {} s horizon is censored there; frozen and wrong-state members never held one and are not counted. One curve per {} ({} curves, {members} members, each pooled over {}). Members start from {}{base}.{paper}",
                plot::fmt_sig(s.horizon_s),
                axis_words(axis),
                kms.len(),
                others(&[axis.as_str()]),
                match own_scene {
                    Some(scene) => format!("the {scene} scene's own setup (its step and neighbour skin)"),
                    None => setup_words(reproduction),
                },
            ),
        ));
    }
    for (h, file) in s.page.heatmap.iter().map(|h| (h, "heatmap.svg")).chain(
        s.page
            .onset_heatmap
            .iter()
            .map(|h| (h, "heatmap-onset.svg")),
    ) {
        let what = if h.onset {
            format!(
                "the median onset of drift or loss (s, on a log scale from {} s to the {} s horizon; \"> {} s\" where more than half the members never drifted)",
                sig3(onset_scale(h, s.horizon_s).lo),
                plot::fmt_sig(s.horizon_s),
                plot::fmt_sig(s.horizon_s)
            )
        } else {
            "the fraction of the judged members steady to the end (0-100 %)".to_string()
        };
        let drawn = h.values.iter().flatten().filter(|v| v.is_some()).count();
        out.push((
            file,
            format!(
                "{} for each {} and {}, pooled over {}: {drawn} of {} cells hold records, each printed with its value; the bar beside it is the colour scale.",
                capitalised(&what),
                axis_words(&h.x_axis),
                axis_words(&h.y_axis),
                others(&[h.x_axis.as_str(), h.y_axis.as_str()]),
                h.x_labels.len() * h.y_labels.len(),
            ),
        ));
    }
    let shown = s.cells.len().min(BAND_CELLS);
    let error = if s.cells.iter().any(|c| c.vortex.is_some()) {
        "of the velocity over the current amplitude U e^(bt)"
    } else {
        "of v_x over v0"
    };
    let which = if s.cells.len() > BAND_CELLS {
        format!(
            "the {shown} of {} cells with the lowest median at 1 s",
            s.cells.len()
        )
    } else {
        format!("each of the {shown} cells")
    };
    out.push((
        "bands.svg",
        format!(
            "The L-inf error {error} against time for {which}: the median of its members (line) and their 10-90 % quantiles (shaded band). A lost member counts as beyond the top of the axis from its loss on, so the band is never the survivors' alone: the band reaches the top edge once a tenth of a cell's members are lost, and its median line ends once half are; errors above 1000 % are cut at the top edge."
        ),
    ));
    out
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or(String::new(), |f| {
        f.to_uppercase().collect::<String>() + c.as_str()
    })
}
