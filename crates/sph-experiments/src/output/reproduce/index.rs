//! `index.html` of a folder of every reproduction (`reports/index.html`): the paper's finding
//! answered run by run, every figure of [`REPRODUCTIONS`], Fig. 3 beside the calibration
//! study's nearest cells, Table 1 with its irregular rows under stabilisers, the variants, the
//! studies, the scenes and the Pareto study run into the same folder.

use super::{figure, Reproduction};
use crate::analysis::classify::error_at;
use crate::analysis::finding;
use crate::analysis::pareto::ParetoReport;
use crate::analysis::summary::Summary;
use crate::output::plot;
use crate::records::{read_json, write_atomic, Fig2, RunReport, Table1};
use crate::setup::paper::{Kind, Run, Which, REPRODUCTIONS};
use maud::{html, Markup};
use std::path::{Path, PathBuf};

/// The index of a results folder `out` that holds every reproduction (as `sphx reproduce all`
/// writes it), drawn from the records in it: a page linking every figure, with the runs'
/// verdicts, Table 1 and the studies, scenes and Pareto study run into the same folder.
pub fn write(out: &Path) -> anyhow::Result<()> {
    // A run whose record is missing or unreadable is named on the page, not drawn.
    let mut reports = Vec::new();
    let mut missing = Vec::new();
    for run in Run::ALL {
        let e = run.figure();
        match read_json::<RunReport>(&out.join(e.name).join(e.record)) {
            Ok(r) => reports.push(r),
            Err(_) => missing.push(format!("{}/{}", e.name, e.record)),
        }
    }
    let of = |k: Kind| REPRODUCTIONS.iter().find(|e| e.kind == k);
    let read = |e: &Reproduction| out.join(e.name).join(e.record);
    let fig2 = of(Kind::Layouts).and_then(|e| read_json::<Fig2>(&read(e)).ok());
    let table = of(Kind::Table).and_then(|e| read_json::<Table1>(&read(e)).ok());
    let html = index_html(&reports, &missing, fig2.as_ref(), table.as_ref(), out);
    write_atomic(&out.join("index.html"), html.as_bytes())?;
    Ok(())
}

/// The index's page from the four runs' records, Fig. 2's and Table 1's.
fn index_html(
    reports: &[RunReport],
    missing: &[String],
    fig2: Option<&Fig2>,
    table: Option<&Table1>,
    out: &Path,
) -> String {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.2} %", 100.0 * v));
    // The studies, if they have been run into the same folder.
    let studies: Vec<&str> = [
        "search/search.md",
        "search/search.json",
        "search/search.svg",
        "search/search-morrisvisc.svg",
        "spectrum/spectrum.json",
        "spectrum-scheme-kgc-layout-lattice/spectrum.json",
    ]
    .into_iter()
    .filter(|f| out.join(f).is_file())
    .collect();
    let closest = read_json::<RunReport>(&out.join("fig3-morris-offset-summation/fig3.json")).ok();
    let body = html! {
        h1 { "Particle distribution and numerical stability in SPH: reproduction" }
        (crate::output::page::finding(Which::All.asks(), index_answer(reports, closest.as_ref(), &html! { (holding(out)) (atlas(out)) })))
        @if let Some(r) = reports.first() {
            p {
                "Run by sphx " (r.provenance.crate_version) " at commit "
                code { (r.provenance.git_commit) } ". "
                (crate::output::page::drawn_by(&r.provenance, "the records"))
                "Every figure links to the JSON it was drawn from."
            }
        }
        h2 { "Runs" }
        @if !missing.is_empty() {
            p { "Not in this folder (no readable record): " (missing.join(", ")) "." }
        }
        table {
            tr {
                th { "run" } th { "configuration" } th { "outcome" } th { "drift" }
                th { "L-inf error at 0.1 s" } th { "at 1 s" } th { "at the end" }
                th { "wall time" }
            }
            @for r in reports {
                tr {
                    td { (r.name) }
                    td.l { (crate::setup::describe(&r.case.config)) }
                    td.l { (finding::ending(r)) }
                    td { (finding::drift_words(r)) }
                    td { (pct(error_at(r, 0.1))) }
                    td { (pct(error_at(r, 1.0))) }
                    td { (pct(r.samples.last().map(|s| s.linf_rel))) }
                    td { (format!("{:.0} s", r.perf.wall_s)) }
                }
            }
        }
        @if let Some(t) = table {
            h2 { "Table 1: FPM maximum velocity" }
            (super::table1::html_table(t))
            p {
                a href="table1/index.html" { "page" } " · "
                a href="table1/table1.json" { "table1.json" } " · "
                a href="table1/table1.md" { "table1.md" }
            }
            (table1_stabilisers(out))
        }
        @for e in REPRODUCTIONS.iter().filter(|e| !e.figures.is_empty()) {
            @let dir = e.name;
            h2 { (e.title) }
            p {
                a href=(format!("{dir}/index.html")) { "page, with captions and the case" } " · "
                a href=(format!("{dir}/{}", e.record)) { (e.record) }
            }
            @if e.kind == Kind::Layouts {
                @if let Some(f) = fig2 {
                    @for l in &f.layouts {
                        @let s = &l.stats;
                        @let dx = l.config.scene.dx();
                        p {
                            (l.config.layout.name()) ": " (s.n_fluid) " particles, min spacing "
                            (format!("{:.3}", s.min_spacing_rel)) " dx, nearest wall "
                            (s.min_wall_distance_rel.map_or("none".to_string(), |d| format!("{d:.3} dx"))) ", volumes "
                            (format!("{:.3}-{:.3}", s.volume_min / dx.powi(2), s.volume_max / dx.powi(2)))
                            " dx², h " (format!("{:.3}-{:.3}", s.h_min / dx, s.h_max / dx)) " dx"
                            @if let Some(a) = s.mesh_min_angle_deg {
                                ", smallest triangle angle " (format!("{a:.1}°"))
                            }
                        }
                    }
                }
            }
            @if e.which == Which::Fig3 { (fig3_sides(reports, out)) }
            @for f in e.figures {
                (figure(&format!("{dir}/{f}"), &index_caption(Some(e), f)))
            }
        }
        (choices_table(out))
        @if out.join("drift-detector").join("index.html").is_file() {
            h2 { "The drift verdict, validated" }
            p {
                "Every verdict on these pages (lost, frozen, wrong state, drifting, steady, too short) is the drift detector's, judged from each run's error against the exact solution. "
                a href="drift-detector/index.html" { "Its benchmark" }
                ": synthetic histories of every behaviour it must tell apart and committed records labelled from their error traces, with its false alarms, detections and delays ("
                code { "sphx drift-bench" } ")."
            }
        }
        @if !studies.is_empty() {
            h2 { "Studies" }
            p {
                "The search over the paper's open choices (" code { "sphx search" }
                "), and the linear stability (" code { "sphx spectrum" }
                ") of FPM from the mesh and of KGC on the lattice."
            }
            ul { @for f in &studies { li { a href=(f) { (f) } } } }
            @for f in studies.iter().filter(|f| f.ends_with(".svg")) {
                (figure(f, &index_caption(None, f)))
            }
        }
        (study_table(out))
        (crate::output::scene_page::scenes_section(out))
        (pareto_section(out))
    };
    crate::output::page::shell("Liu & Chang (2010) reproduction", body)
}

/// The index's answer: the four runs of the paper's setup taken literally, each in a clause,
/// then the closest setup to Fig. 3 within the paper's open choices, if it was run.
fn index_answer(reports: &[RunReport], closest: Option<&RunReport>, holding: &Markup) -> Markup {
    fn name(r: &RunReport) -> String {
        Run::ALL
            .iter()
            .find(|run| run.name() == r.name)
            .map_or(r.name.clone(), |run| {
                let e = run.figure();
                format!("{} ({})", e.about, e.label)
            })
    }
    html! {
        "with the paper's setup taken literally,"
        ul {
            @for r in reports {
                li { strong { (name(r)) } ": " (finding::run_brief(r)) "." }
            }
            @if let Some(c) = closest {
                li {
                    "within the paper's open choices (its wall, EOS and density model), "
                    strong { "the closest to Fig. 3" } ", "
                    a href="fig3-morris-offset-summation/index.html" { (crate::setup::describe(&c.case.config)) }
                    ": " (finding::run_brief(c)) "."
                }
            }
            (holding)
        }
    }
}

/// The caption of a figure on the index, in a line: what it shows, the run's page has more.
fn index_caption(e: Option<&Reproduction>, f: &str) -> String {
    // At the head of the caption: "Conventional SPH from the lattice (Fig. 3)".
    let fig = |e: Option<&Reproduction>| {
        e.filter(|e| e.starting_run().is_some())
            .map_or("The run".to_string(), |e| {
                let mut s = format!("{} ({})", e.about, e.label);
                s[..1].make_ascii_uppercase();
                s
            })
    };
    match f {
        "fig2.svg" => "The paper's Fig. 2: the initial lattice and mesh-centroid layouts, wall particles as squares.".into(),
        "fig4.svg" => "The paper's Fig. 4: the particles of SPH from the lattice at the snapshot times.".into(),
        "fig8.svg" => "The paper's Fig. 8: the velocity vectors of FPM from the mesh.".into(),
        "error.svg" => format!("{}: the L-inf and RMS errors, the departure from the settled state, RMS v_y and the disorder against time.", fig(e)),
        "consistency.svg" => format!("{}: the moment residuals of the plain SPH sums and the disorder against time, beside the L-inf error.", fig(e)),
        "search/search.svg" => "The search over the paper's open choices, SPH from the lattice with eq. 14: each setup's L-inf error against time (capped at 10 v0).".into(),
        "search/search-morrisvisc.svg" => "The same setups with Morris's Laplacian viscosity in place of eq. 14's viscous stress.".into(),
        f if f.ends_with("-positions.svg") => format!("{}: the particles at the snapshot times (and at the loss, for a lost run).", fig(e)),
        f if f.ends_with(".svg") && e.is_some() => format!("{}: v_x across the channel at the paper's times, the particles (dots) against the analytic series (circles).", fig(e)),
        f => f.to_string(),
    }
}

/// The named setups that hold FPM on disordered particles, each with the study and cell of its
/// confirmation on ten meshes, and what it does in words.
const HOLDING: [(&str, &str, &str, &str); 1] = [(
    "irregular-stable",
    "disorder-survival-meshes",
    "base",
    "particle shifting kept off the plates, Morris's wall rows uncapped",
)];

/// The index's clause on what holds FPM on disordered particles: the claim of Table 1 over the
/// meshes of each holding variant's confirmation study, for those run into `out/studies/`.
fn holding(out: &Path) -> Markup {
    let worst = |x: Option<f64>| x.map_or("—".to_string(), finding::pct);
    let mut held = Vec::new();
    for (variant, study, cell, words) in HOLDING {
        let path = out.join("studies").join(study).join("summary.json");
        let Ok(summary) = read_json::<Summary>(&path) else {
            continue;
        };
        let found = summary.cells.iter().find(|c| c.cell == cell);
        if let Some((c, claim)) = found.and_then(|c| c.claim.as_ref().map(|k| (c, k))) {
            held.push((variant, study, words, claim.clone(), c.mean_wall_s));
        }
    }
    if held.is_empty() {
        return html! {};
    }
    html! {
        li {
            strong { "what holds FPM from the mesh" } ": Table 1's claim, "
            "v" sub { "max" } " within 1 % of v0 at 10, 20 and 30 s with the L-inf error within 2 % "
            "from 1 s, held "
            @for (k, (variant, study, words, claim, wall_s)) in held.iter().enumerate() {
                @if k > 0 { "; " }
                "with "
                a href=(format!("studies/{study}/index.html")) { code { "--variant " (variant) } }
                " (" (words) ") on "
                (finding::fraction_words(claim.held, claim.n, &claim.interval))
                " meshes (v" sub { "max" } " within " (worst(claim.worst_vmax)) ", L-inf within "
                (worst(claim.worst_linf)) ", " (format!("{wall_s:.0} s")) " a member)"
            }
            "."
        }
    }
}

/// The study that crosses every scheme with the walls, the stabilisers and the disorder.
const ATLAS: &str = "overnight";

/// The index's clause on the atlas, where it was run into `out/studies/`: Table 1's claim over
/// its members, scheme by scheme, and what the cells where it held on every member share.
fn atlas(out: &Path) -> Markup {
    let path = out.join("studies").join(ATLAS).join("summary.json");
    let Ok(s) = read_json::<Summary>(&path) else {
        return html! {};
    };
    // Scheme by scheme, in the study's order: the members judged by the claim and those held.
    let mut by: Vec<(String, usize, usize)> = Vec::new();
    for c in &s.cells {
        let (Some(cl), Some(scheme)) = (&c.claim, c.values.get("scheme").and_then(|v| v.as_str()))
        else {
            continue;
        };
        match by.iter_mut().find(|(k, ..)| k == scheme) {
            Some(e) => (e.1, e.2) = (e.1 + cl.held, e.2 + cl.n),
            None => by.push((scheme.to_string(), cl.held, cl.n)),
        }
    }
    let (held, n) = by.iter().fold((0, 0), |(h, n), e| (h + e.1, n + e.2));
    if n == 0 {
        return html! {};
    }
    let whole: Vec<&str> = s
        .cells
        .iter()
        .filter(|c| c.claim.as_ref().is_some_and(|cl| cl.held_by_all()))
        .map(|c| c.cell.as_str())
        .collect();
    let shared = finding::shared_parts(&whole);
    html! {
        li {
            strong { "across schemes, walls, stabilisers and disorder" } " (the "
            a href=(format!("studies/{ATLAS}/index.html")) { (ATLAS) } " atlas, "
            (s.members) " members of " (s.horizon_s) " s): Table 1's claim held on "
            (finding::fraction_words(held, n, &crate::analysis::stats::wilson(held, n, crate::analysis::summary::CONFIDENCE)))
            "; by scheme "
            @for (k, (scheme, h, m)) in by.iter().enumerate() {
                @if k > 0 { ", " }
                (scheme.to_uppercase()) " " (h) " of " (m)
            }
            @if !whole.is_empty() && !shared.is_empty() {
                "; the cells where it held all have " (shared.join(", "))
            }
            "."
        }
    }
}

/// The studies whose cells give Table 1's irregular rows with stabilisers, each with the name
/// its cells go by when it is not theirs: the screen of stabilisers, and the variant that holds.
const TABLE1_STUDIES: [(&str, Option<&str>); 3] = [
    ("fpm-mesh-survival", None),
    (
        "disorder-survival-meshes",
        Some("--variant irregular-stable"),
    ),
    ("disorder-survival-tvf", None),
];

/// Table 1's irregular rows with stabilisers, from the member rows of the summaries of
/// [`TABLE1_STUDIES`] in `out/studies/`: per cell, v_max at 10, 20 and 30 s on mesh seed 0, and in
/// how many of the cell's meshes |v_max - v0| / v0 stays within 1 % at all three times (the
/// paper's claim for FPM on the irregular layout), with its 95 % Wilson interval.
fn table1_stabilisers(out: &Path) -> Markup {
    struct Row {
        study: &'static str,
        cell: String,
        seed0: Vec<String>,
        held: usize,
        judged: usize,
        wall_s: f64,
    }
    let mut rows: Vec<Row> = Vec::new();
    for (study, name) in TABLE1_STUDIES {
        let dir = out.join("studies").join(study);
        let Ok(summary) = read_json::<Summary>(&dir.join("summary.json")) else {
            continue;
        };
        for c in &summary.cells {
            let mut row = Row {
                study,
                cell: name.map_or(c.cell.clone(), str::to_string),
                seed0: Vec::new(),
                held: 0,
                judged: 0,
                wall_s: c.mean_wall_s,
            };
            for m in &c.member_rows {
                let v0 = m.v0.unwrap_or(f64::NAN);
                let at: Vec<Option<f64>> = [10.0, 20.0, 30.0]
                    .iter()
                    .map(|&t| {
                        m.at.iter()
                            .find(|a| (a.t - t).abs() < 1e-9)
                            .and_then(|a| a.vmax)
                    })
                    .collect();
                row.judged += 1;
                row.held += usize::from(
                    at.iter()
                        .all(|v| v.is_some_and(|v| ((v - v0) / v0).abs() <= 0.01)),
                );
                if m.seed == Some(0) {
                    row.seed0 = at
                        .iter()
                        .map(|v| {
                            v.map_or("n/a".into(), |v| {
                                format!("{:.4} ({:+.2} %)", v * 1e5, 100.0 * (v - v0) / v0)
                            })
                        })
                        .collect();
                }
            }
            rows.push(row);
        }
    }
    if rows.is_empty() {
        return html! {};
    }
    html! {
        h3 {
            "Table 1, irregular layout, with stabilisers (studies "
            @for (k, (study, _)) in TABLE1_STUDIES.iter().enumerate() {
                @if k > 0 { " and " }
                a href=(format!("studies/{study}/index.html")) { (study) }
            }
            ")"
        }
        p {
            "v" sub { "max" } " (1e-5 m/s) and its error on mesh seed 0 (the paper's row is the "
            "cell without a stabiliser at c = 1 x Morris's estimate); the last column counts the "
            "meshes whose v" sub { "max" } " stays within 1 % of v0 at 10, 20 and 30 s."
        }
        table {
            tr {
                th { "study" } th { "cell" } th { "10 s" } th { "20 s" } th { "30 s" }
                th { "within 1 % at all three" } th { "mean wall time" }
            }
            @for r in &rows {
                @let w = crate::analysis::stats::wilson(r.held, r.judged, 0.95);
                tr {
                    td.l { (r.study) }
                    td.l { (r.cell) }
                    @for v in &r.seed0 { td { (v) } }
                    td {
                        (r.held) " / " (r.judged) " ["
                        (format!("{:.0}, {:.0} %", 100.0 * w.low, 100.0 * w.high)) "]"
                    }
                    td { (format!("{:.0} s", r.wall_s)) }
                }
            }
        }
    }
}

/// Fig. 3 three ways: the paper's description, the literal setup's run, and the conventional
/// SPH cells of the studies (`out/studies/*/summary.json`, `nearest_fig3`) nearest the paper.
fn fig3_sides(reports: &[RunReport], out: &Path) -> Markup {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.2} %", 100.0 * v));
    let summaries = study_summaries(out);
    let found = summaries.iter().any(|(_, v)| !v.nearest_fig3.is_empty());
    html! {
        h3 { "The paper, the literal setup and the calibration" }
        table {
            tr { th {} th { "setup" } th { "L-inf at 1 s" } th { "drift onset" } th { "at 30 s" } }
            tr {
                td.l { "the paper (Sec. 4.1, Fig. 3)" }
                td.l {
                    "conventional SPH, eq. 14, repulsive wall row; EOS, density model, c and wall "
                    "offset not all stated"
                }
                td { "close to the analytic profile" }
                td { "departs between 1 s and 10 s, clearly by 10-11.5 s" }
                td { "not shown (disordered particles)" }
            }
            @if let Some(r) = reports.iter().find(|r| r.name == Run::SphLattice.name()) {
                tr {
                    td.l { "literal (this page's Fig. 3)" }
                    td.l { (crate::setup::describe(&r.case.config)) }
                    td { (pct(error_at(r, 1.0))) }
                    td { (r.drift.shown_onset_s().map_or("none".to_string(), |t| format!("{t:.1} s"))) }
                    td { (finding::drift_words(r)) }
                }
            }
            @for (name, v) in &summaries {
                @for n in v.nearest_fig3.iter().take(3) {
                    tr {
                        td.l {
                            "study " a href=(format!("studies/{name}/index.html")) { (name) }
                            ", a nearest cell"
                        }
                        td.l { (n.cell) }
                        td { (pct(n.linf_1s)) " (median)" }
                        td {
                            (n.median_onset.map_or("not reached".to_string(), |t| format!("{} s", plot::fmt_sig(t))))
                            " (median)"
                        }
                        td {
                            "paper-like in "
                            (format!("{:.0}", 100.0 * if n.paper_like.is_nan() { 0.0 } else { n.paper_like }))
                            " % of the cell's members (distance "
                            @if n.distance.is_finite() { (format!("{:.2}", n.distance)) }
                            @else { "not measured" }
                            ")"
                        }
                    }
                }
            }
        }
        @if !found {
            p {
                "No calibration study in " code { "studies/" } " yet ("
                code { "sphx study experiments/fig3-calibration.toml" } ")."
            }
        }
    }
}

/// The studies run into `out/studies/` (`sphx study`) that have a readable `summary.json`:
/// (folder name, summary), in name order.
fn study_summaries(out: &Path) -> Vec<(String, Summary)> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(out.join("studies"))
        .map(|e| e.filter_map(|e| e.ok()).map(|e| e.path()).collect())
        .unwrap_or_default();
    dirs.sort();
    dirs.into_iter()
        .filter_map(|d| {
            let v = read_json::<Summary>(&d.join("summary.json")).ok()?;
            Some((d.file_name()?.to_str()?.to_string(), v))
        })
        .collect()
}

/// The studies run into `out/studies/` (`sphx study`), one row each from its summary.
fn study_table(out: &Path) -> Markup {
    let studies = study_summaries(out);
    if studies.is_empty() {
        return html! {};
    }
    html! {
        h2 { "Study files" }
        p {
            "Ensembles run with " code { "sphx study experiments/<name>.toml" }
            "; each page gives the verdict fractions with Wilson intervals, the onset survival "
            "curves, the log-rank comparisons and every member's record."
        }
        table {
            tr {
                th { "study" } th { "members recorded" } th { "cells" } th { "comparisons" }
                th { "wall time" } th { "members per hour" } th { "time in the solver" }
            }
            @for (name, v) in &studies {
                tr {
                    td.l { a href=(format!("studies/{name}/index.html")) { (name) } }
                    td { (v.recorded) " / " (v.members) }
                    td { (v.cells.len()) }
                    td { (v.comparisons.len()) }
                    @let tp = &v.throughput;
                    // A study whose sessions were not recorded has no time to show.
                    @if tp.wall_s > 0.0 && tp.members_per_hour.is_finite() {
                        td { (format!("{:.0} s", tp.wall_s)) }
                        td { (format!("{:.0}", tp.members_per_hour)) }
                        td { (format!("{:.0} %", 100.0 * tp.solver_share)) }
                    } @else {
                        td { "—" } td { "—" } td { "—" }
                    }
                }
            }
        }
    }
}

/// Fig. 6's case run with another scheme, kernel or wall (`reports/fig6-<option>-<value>/`, as
/// `just fig6-choices` writes them), if any are in `out`: one row per run, from its JSON.
fn choices_table(out: &Path) -> Markup {
    // Every variant folder beside the literal results: `fig3-*`, `fig5-*`, `fig6-*`, `fig7-*`,
    // each with its run's JSON.
    let mut runs: Vec<(&Reproduction, String, RunReport)> = Vec::new();
    for w in REPRODUCTIONS.iter().filter(|e| e.starting_run().is_some()) {
        let mut dirs: Vec<PathBuf> = std::fs::read_dir(out)
            .map(|rd| {
                rd.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| {
                        p.file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| n.starts_with(&format!("{}-", w.name)))
                            && p.join(w.record).is_file()
                    })
                    .collect()
            })
            .unwrap_or_default();
        dirs.sort();
        for d in dirs {
            let Ok(r) = read_json::<RunReport>(&d.join(w.record)) else {
                continue;
            };
            if let Some(name) = d.file_name().and_then(|n| n.to_str()) {
                runs.push((w, name.to_string(), r));
            }
        }
    }
    if runs.is_empty() {
        return html! {};
    }
    let pct = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{:.3} %", 100.0 * v));
    html! {
        h2 { "The paper's runs with other choices" }
        p {
            "One or a few choices changed against the literal setup per row ("
            code { "just fig6-choices" } ", " code { "just fig3-matrix" }
            ", the search's closest to Fig. 3 and the stabilisers); each links to its page. "
            "L-inf error of v" sub { "x" } " over v0."
        }
        table {
            tr {
                th.l { "run" } th.l { "setup" } th { "at 1 s" } th { "at 10 s" } th { "at 30 s" }
                th.l { "verdict" } th { "wall time" }
            }
            @for (w, name, r) in &runs {
                @let at = |t: f64| r.sample_near(t, 1e-9).map(|s| s.linf_rel);
                tr {
                    td.l { a href=(format!("{name}/index.html")) { (name) } }
                    td.l { (w.name) ": " (crate::setup::describe(&r.case.config)) }
                    td { (pct(at(1.0))) }
                    td { (pct(at(10.0))) }
                    td { (pct(at(30.0))) }
                    td.l { (finding::run_state(r)) }
                    td { (format!("{:.0} s", r.perf.wall_s)) }
                }
            }
        }
    }
}

/// The speed-against-error study (`sphx pareto` into `out/pareto/`), if run: its front rows.
fn pareto_section(out: &Path) -> Markup {
    let Ok(v) = read_json::<ParetoReport>(&out.join("pareto").join("pareto.json")) else {
        return html! {};
    };
    html! {
        h2 { "Speed against error" }
        p {
            "Every scheme at 10 x 20, 20 x 40 and 40 x 80 from three layouts, to "
            (plot::fmt_sig(v.t_end)) " s (" code { "sphx pareto" } "): the runs no other run "
            "of their layout beats in both cost and error. The "
            a href="pareto/index.html" { "page" }
            " has every run, the convergence orders and FPM's error budget."
        }
        figure {
            a href="pareto/index.html" { img src="pareto/pareto.svg" alt="Pareto plot"; }
            figcaption {
                "Wall time per simulated second against the L-inf error at the horizon, one panel per layout, a line per resolution and a shape per scheme; ringed: on the layout's front. A lost run has no point here: the page draws it at its loss time."
            }
        }
        table {
            tr {
                th { "layout" } th { "scheme" } th { "nx x ny" } th { "wall s per simulated s" }
                th { "L-inf at the end" }
            }
            @for r in v.rows.iter().filter(|r| r.non_dominated) {
                tr {
                    td { (r.layout.name()) }
                    td { (r.scheme.name().to_uppercase()) }
                    td { (r.nx) " x " (r.ny) }
                    td {
                        @if r.wall_s_per_sim_s.is_finite() { (plot::fmt_sig(r.wall_s_per_sim_s)) }
                        @else { "—" }
                    }
                    td { (r.linf_rel_end.map_or("—".into(), |e| format!("{:.3} %", 100.0 * e))) }
                }
            }
        }
    }
}
