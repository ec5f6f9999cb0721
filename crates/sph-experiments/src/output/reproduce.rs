//! The reproductions' files: each run's JSON and figures (Fig. 2-8), Table 1, each
//! reproduction folder's `index.html` (figures with captions against the paper's, the case,
//! the drift criterion, the run, the machine, the commit), and `reports/index.html` over all
//! of them (with Fig. 3 beside the calibration study's nearest cells and Table 1's irregular
//! rows with stabilisers from `reports/studies/`).

use super::plot;
use crate::analysis::classify::error_at;
use crate::analysis::finding;
use crate::analysis::pareto::ParetoReport;
use crate::analysis::summary::Summary;
use crate::records::{
    read_json, write_atomic, write_json, Provenance, RunReport, Table1, SCHEMA_VERSION,
};
use crate::setup::paper::{Run, Which, FIG8_TIME};
use maud::{html, Markup};
use serde::Serialize;
use sph_core::diagnostics::{snapshot, Snapshot};
use sph_core::scene::{fluid_layout, layout_stats, LayoutStats};
use sph_core::{RunConfig, System};
use std::path::{Path, PathBuf};

fn label(r: &RunReport) -> String {
    format!("{} {}", r.name, crate::setup::describe(&r.case.config))
}

/// The interval of the samples a `--slim` report keeps (its figures use them all).
pub const SLIM_RECORD_INTERVAL_S: f64 = 1.0;

/// The runs that explain Fig. 3's finding beside the literal one, as the committed results
/// hold them: (folder, its JSON, what the run is).
/// (folder, its JSON, a panel's name for the run, what the run is).
pub const FIG3_BESIDE: [(&str, &str, &str, &str); 3] = [
    (
        "fig3-morris-offset-summation",
        "fig3.json",
        "closest within the open choices",
        "the closest to Fig. 3 within the paper's open choices (Morris wall rows, offset EOS, density summation)",
    ),
    (
        "fig3-morris-offset-morrisvisc",
        "fig3.json",
        "with Morris's viscous term",
        "Morris wall rows and the offset EOS with Morris's Laplacian viscous term instead of eq. 14's (continuity density)",
    ),
    (
        "fig6",
        "fig6.json",
        "FPM from the lattice",
        "FPM from the lattice (Fig. 6)",
    ),
];

/// A run shown beside the literal Fig. 3, read from the committed results.
pub struct Beside {
    /// A panel's name for it, and what it is.
    pub short: &'static str,
    pub what: &'static str,
    /// Where it was read from, as the page names it.
    pub file: PathBuf,
    pub report: RunReport,
    /// Its page, relative to the Fig. 3 page, if that page sits among the committed results.
    pub link: Option<String>,
}

/// The runs of [`FIG3_BESIDE`] found under `reference` (the committed results); each is linked
/// when `out`, the Fig. 3 folder being written, is itself a folder of `reference`.
pub fn fig3_beside(reference: &Path, out: &Path) -> Vec<Beside> {
    let among = match (
        reference.canonicalize(),
        out.parent().map(Path::canonicalize),
    ) {
        (Ok(a), Some(Ok(b))) => a == b,
        _ => false,
    };
    FIG3_BESIDE
        .iter()
        .filter_map(|&(dir, file, short, what)| {
            let path = reference.join(dir).join(file);
            let report = read_json::<RunReport>(&path).ok()?;
            Some(Beside {
                short,
                what,
                file: path,
                report,
                link: among.then(|| format!("../{dir}/index.html")),
            })
        })
        .collect()
}

/// The runs beside the literal Fig. 3 written into `out`: those of the folder `out` is in,
/// linked, wherever it is and whatever it is called; for a folder without them (a user's
/// `out/`), those of `reference`, the committed results.
pub fn fig3_beside_here_or(reference: &Path, out: &Path) -> Vec<Beside> {
    let here = out
        .parent()
        .map(|p| fig3_beside(p, out))
        .unwrap_or_default();
    if here.is_empty() {
        fig3_beside(reference, out)
    } else {
        here
    }
}

/// Write one run's JSON and figures as Fig. 3, 5, 6 or 7. The JSON leaves the particle
/// snapshots out (the positions figure draws them; `--vtk` writes them for ParaView); `slim`
/// also leaves out the per-particle profiles, keeps a sample a second and draws only the
/// profile and error figures: for variants kept beside the literal results.
pub fn write_figure(
    which: Which,
    r: &RunReport,
    out: &Path,
    slim: bool,
    beside: &[Beside],
) -> anyhow::Result<()> {
    let mut kept = if slim {
        let interval = r.case.sample_interval;
        let every = (SLIM_RECORD_INTERVAL_S / interval).round().max(1.0) as u64;
        let mut thin = crate::study::thin(r, interval, every);
        thin.profiles.clear();
        thin
    } else {
        r.clone()
    };
    kept.snapshots.clear();
    write_json(&out.join(format!("{}.json", which.name())), &kept)?;
    draw_figure(which, &kept, Some(r), out, slim, beside)
}

/// The positions figure's file name in a run's folder.
pub fn positions_file(which: Which) -> String {
    if which == Which::Fig3 {
        "fig4.svg".to_string()
    } else {
        format!("{}-positions.svg", which.name())
    }
}

/// Draw one run's figures and page (not its JSON) as Fig. 3, 5, 6 or 7, from its record `r`
/// as written: every number on the page and every curve against time is the record's. The
/// figures from data the record leaves out (the positions from the snapshots, and a slim
/// record's profiles) are drawn from `run`, the run itself, when it is given; from a record
/// read back (`sphx render`, `run` = `None`) they are left as the run drew them.
pub fn draw_figure(
    which: Which,
    r: &RunReport,
    run: Option<&RunReport>,
    out: &Path,
    slim: bool,
    beside: &[Beside],
) -> anyhow::Result<()> {
    let scene = r.case.config.scene;
    let exact = move |y: f64, t: f64| scene.vx(y, t);
    let title = label(r);
    let stem = which.name();
    let profiles = if slim { run } else { run.or(Some(r)) };
    if let Some(p) = profiles {
        plot::profiles_svg(
            &out.join(format!("{stem}.svg")),
            &format!("{title}: v_x across the channel"),
            &p.profiles,
            r.case.v0,
            scene.gap,
            &exact,
        )?;
    }
    plot::errors_svg(
        &out.join("error.svg"),
        &format!("{title}: error against time"),
        &r.samples,
        r.drift.shown_onset_s(),
        Some(r.drift.tolerance.unwrap_or(r.drift.criterion.departure_tol)),
    )?;
    let pos = positions_file(which);
    let mut figures: Vec<(String, String)> = vec![
        (format!("{stem}.svg"), profile_caption(which, r)),
        ("error.svg".into(), ERROR_CAPTION.into()),
    ];
    if !slim {
        figures.push((pos.clone(), positions_caption(which, r)));
        figures.push(("consistency.svg".into(), CONSISTENCY_CAPTION.into()));
    }
    if !beside.is_empty() {
        let mut panels = vec![run_panel(r, "the literal setup")];
        panels.extend(beside.iter().map(|b| run_panel(&b.report, b.short)));
        plot::runs_panels_svg(
            &out.join(BESIDE_SVG),
            "SPH from the lattice: the literal setup and the runs that explain it",
            &panels,
            Some(r.drift.tolerance.unwrap_or(r.drift.criterion.departure_tol)),
        )?;
    }
    write_atomic(
        &out.join("index.html"),
        run_page(which, r, &figures, &format!("{stem}.json"), beside).as_bytes(),
    )?;
    if slim {
        return Ok(());
    }
    if let Some(run) = run {
        let lost_at = lost_at(r);
        let captions: Vec<String> = run
            .snapshots
            .iter()
            .map(|s| match lost_at {
                Some(l) if (s.t - l).abs() <= 0.5 * r.case.config.dt => {
                    format!("t = {} s: lost", plot::fmt_sig(s.t))
                }
                _ => format!("t = {} s", plot::fmt_sig(s.t)),
            })
            .collect();
        plot::positions_panels_svg(
            &out.join(&pos),
            // Short: one panel (a short run) is narrow.
            &format!(
                "{} {}: positions",
                r.name,
                r.case.config.scheme.name().to_uppercase()
            ),
            &run.snapshots,
            &captions,
            scene.width,
            scene.gap,
            false,
        )?;
    }
    plot::consistency_svg(
        &out.join("consistency.svg"),
        &format!("{title}: consistency and disorder"),
        &r.samples,
        r.drift.shown_onset_s(),
    )?;
    Ok(())
}

/// Table 1's files in `d`: `table1.json`, `table1.md` and its page.
pub fn write_table1(t: &Table1, d: &Path) -> anyhow::Result<()> {
    write_json(&d.join("table1.json"), t)?;
    draw_table1(t, d)
}

/// Table 1's `table1.md` and page (not its JSON).
pub fn draw_table1(t: &Table1, d: &Path) -> anyhow::Result<()> {
    write_atomic(&d.join("table1.md"), table1_markdown(t).as_bytes())?;
    write_atomic(
        &d.join("index.html"),
        basic_page(
            Which::Table1,
            paper_says(Which::Table1),
            html! { (table1_answer(t)) },
            table1_html(t),
            &[],
            "table1.json",
        )
        .as_bytes(),
    )?;
    Ok(())
}

/// What the paper's figure for `which` shows (Liu & Chang 2010, Sec. 4).
pub fn paper_says(which: Which) -> &'static str {
    match which {
        Which::Fig2 => "Fig. 2: (a) the regular 20 x 40 lattice; (b) 1040 particles at the centroids of a triangle mesh of the channel, the irregular distribution.",
        Which::Fig3 => "Fig. 3: conventional SPH from the regular lattice follows the analytic profile at 0.01, 0.1 and 1 s, and has clearly left it at 10, 10.5, 11 and 11.5 s.",
        Which::Fig5 => "Fig. 5: conventional SPH from the irregular distribution is wrong from the start (0.01, 0.1 and 1 s).",
        Which::Fig6 => "Fig. 6: FPM from the regular lattice agrees with the analytic profile at 0.01, 0.1 and 1 s; Table 1 has its v_max within 0.06 % of v0 to 30 s.",
        Which::Fig7 => "Fig. 7: FPM from the irregular distribution agrees with the analytic profile at 0.01, 0.1 and 1 s; Table 1 has its v_max within 1 % of v0 to 30 s.",
        Which::Fig8 => "Fig. 8: FPM from the irregular distribution at 15 s: orderly velocity vectors parallel to the walls.",
        Which::Table1 => "Table 1: FPM's maximum velocity at 10, 20 and 30 s on both distributions, within 0.06 % (regular) and 1 % (irregular) of v0.",
        Which::All => "",
    }
}

/// The question a reproduction answers, as its page's finding asks it (Liu & Chang 2010,
/// Sec. 4).
pub fn asks(which: Which) -> &'static str {
    match which {
        Which::Fig2 => "What do the paper's two initial distributions look like, and how irregular is the mesh-centroid one?",
        Which::Fig3 => "Does conventional SPH from the regular lattice follow the analytic Poiseuille profile at about 1 s and then drift away from it by 10 s, as in the paper's Fig. 3?",
        Which::Fig5 => "Is conventional SPH from the irregular distribution wrong from the start, as in the paper's Fig. 5?",
        Which::Fig6 => "Does FPM from the regular lattice stay on the analytic profile to 30 s (the paper: v_max within 0.06 % of v0)?",
        Which::Fig7 => "Does FPM from the irregular distribution stay on the analytic profile to 30 s (the paper: v_max within 1 % of v0)?",
        Which::Fig8 => "Are FPM's velocity vectors from the irregular distribution orderly and parallel to the walls at 15 s, as in the paper's Fig. 8?",
        Which::Table1 => "Is FPM's maximum velocity within 0.06 % (regular lattice) and 1 % (irregular distribution) of v0 at 10, 20 and 30 s, as the paper's Table 1 has it?",
        Which::All => "Does conventional SPH on periodic Poiseuille flow drift away from the steady solution once its particles disorder, and start wrong from an irregular distribution, while FPM stays within 1 % to 30 s, as Liu & Chang (2010) found?",
    }
}

/// The question a run's page answers: its reproduction's, and for a variant (a case other
/// than the paper's) the case it is asked of.
fn asked(which: Which, r: &RunReport) -> String {
    let literal = which.runs().first().map(|run| run.config());
    if literal == Some(r.case.config) {
        asks(which).to_string()
    } else {
        format!(
            "{} Asked here of a variant of the paper's case: {}.",
            asks(which),
            crate::setup::describe(&r.case.config)
        )
    }
}

fn profile_caption(which: Which, r: &RunReport) -> String {
    let (times, edge) = if r.profiles.is_empty() {
        // A slim record leaves the profiles out: their times are the planned ones the run
        // reached.
        (
            planned(which, r, |s| s.profile_times),
            " Values beyond the v_x axis (which spans the analytic profiles) are drawn at its edge as triangles.".to_string(),
        )
    } else {
        let scene = r.case.config.scene;
        let axis = plot::profile_axis(&r.profiles, r.case.v0, scene.gap, &|y, t| scene.vx(y, t));
        let beyond = plot::profile_points_beyond(&r.profiles, axis);
        let total: usize = r.profiles.iter().map(|p| p.vx.len()).sum();
        let edge = if beyond > 0 {
            format!(
                " The v_x axis spans the analytic profiles; {beyond} of the {total} particle values lie beyond it and are drawn at its edge as triangles."
            )
        } else {
            String::new()
        };
        (r.profiles.iter().map(|p| p.t).collect(), edge)
    };
    let times: Vec<String> = times.iter().map(|&t| plot::fmt_sig(t)).collect();
    format!(
        "v_x of every fluid particle against its height (dots) and the analytic series (open circles of the same colour) at t = {} s.{edge} The paper's {}",
        times.join(", "),
        paper_says(which)
    )
}

/// The times of `which`'s plan (`pick`: its profile or snapshot times) that the run of `r`
/// reached, each once: what a record that leaves the data out was drawn at.
fn planned(
    which: Which,
    r: &RunReport,
    pick: impl Fn(crate::run::CaseSpec) -> Vec<f64>,
) -> Vec<f64> {
    let reached = r.samples.last().map_or(0.0, |s| s.t);
    let Some(&run) = which.runs().first() else {
        return Vec::new();
    };
    let mut times: Vec<f64> = pick(run.spec(r.case.config, r.case.t_end))
        .into_iter()
        .filter(|&t| t <= reached + 1e-9)
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    times
}

/// When a run that ended in an unhealthy state was lost (s): the time of the state the
/// recorder keeps beside the planned snapshots.
fn lost_at(r: &RunReport) -> Option<f64> {
    match r.outcome {
        crate::records::Outcome::Diverged(_) => r.drift.divergence.as_ref().map(|d| d.t),
        _ => None,
    }
}

/// The times of a run's snapshots: its own, or for a record read back (which leaves them out)
/// the planned ones the run reached, and the time it was lost at (the recorder keeps the state
/// a run is lost in when it plans snapshots).
fn snapshot_times(which: Which, r: &RunReport) -> Vec<f64> {
    if !r.snapshots.is_empty() {
        return r.snapshots.iter().map(|p| p.t).collect();
    }
    let planned_at = |s: crate::run::CaseSpec| {
        let mut t = s.snapshot_times.clone();
        if let (Some(l), false) = (lost_at(r), s.snapshot_times.is_empty()) {
            t.push(l);
        }
        t
    };
    let mut times = planned(which, r, planned_at);
    // One snapshot per step: the loss at a planned time is that snapshot.
    times.dedup_by(|a, b| (*a - *b).abs() <= 0.5 * r.case.config.dt);
    times
}

fn positions_caption(which: Which, r: &RunReport) -> String {
    let all = snapshot_times(which, r);
    let lost = lost_at(r).filter(|l| {
        all.last()
            .is_some_and(|t| (t - l).abs() <= 0.5 * r.case.config.dt)
    });
    let times: Vec<String> = all.iter().map(|&t| plot::fmt_sig(t)).collect();
    let paper = match which {
        Which::Fig3 => "The paper's Fig. 4: the lattice at 1 s, disordered at 10 and 11.5 s, when the profile leaves the analytic one.",
        _ => "The paper shows no positions for this run (compare its Fig. 4 for SPH on the lattice).",
    };
    if times.is_empty() {
        return format!(
            "No snapshot: the run {} before the first snapshot time. {paper}",
            finding::ended(r)
        );
    }
    let lost = lost.map_or(String::new(), |l| {
        format!(
            "; the panel at {} s is the state the run was lost in ({})",
            plot::fmt_sig(l),
            r.drift
                .divergence
                .as_ref()
                .map_or("", |d| finding::loss_words(&d.kind))
        )
    });
    format!(
        "Fluid (dots) and wall (squares) particles at t = {} s{lost}. {paper}",
        times.join(", ")
    )
}

const ERROR_CAPTION: &str = "The L-inf and RMS error of v_x over v0 against time, the run's departure from its settled state (the drift detector's measure: the largest rise of a watched error above its lowest since it settled, on the L-inf error's tolerance scale), the RMS of v_y and the spread of nearest-neighbour distances; the vertical line is the drift onset, the horizontal one the detector's tolerance. The paper has no such plot: it reads the drift off profiles at chosen times.";

const CONSISTENCY_CAPTION: &str = "Mean zeroth- and first-moment residuals of the plain SPH sums, the disorder of the distribution and, for corrected schemes, the correction's condition number, beside the L-inf error: the distribution goes before the velocity. Not in the paper, whose Sec. 3 argues this link.";

/// A figure that links to itself, with its caption.
fn figure(src: &str, caption: &str) -> Markup {
    html! {
        figure {
            a href=(src) { img src=(src) alt=(src); }
            figcaption { (caption) }
        }
    }
}

/// The link back to the index of all reproductions.
fn back() -> Markup {
    html! { p { a href="../index.html" { "all reproductions" } } }
}

/// The figure page of one run: what the paper shows and what this run gives, the figures with
/// captions, the case's parameters, the drift criterion, the run's time, the machine and the
/// commit.
/// The small multiples of the literal Fig. 3 run beside the runs that explain it.
const BESIDE_SVG: &str = "fig3-beside.svg";

/// A run's panel in the small multiples: its name, its verdict in brief, its samples.
fn run_panel<'a>(r: &'a RunReport, what: &str) -> plot::RunPanel<'a> {
    plot::RunPanel {
        title: format!("{what}: {}", finding::run_outline(r)),
        samples: &r.samples,
        onset: r.drift.shown_onset_s(),
        lost: r
            .drift
            .divergence
            .as_ref()
            .and_then(|d| finding::lost(r).map(|w| (d.t, w))),
    }
}

/// The section of the Fig. 3 page that puts the literal run beside the runs that explain it.
fn beside_section(r: &RunReport, beside: &[Beside]) -> Markup {
    let pct = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{:.3} %", 100.0 * v));
    html! {
        h2 { "The literal run beside the runs that explain it" }
        (figure(BESIDE_SVG, "L-inf error of v_x over v0 and each run's departure from its settled state (the drift detector's measure) against time, on shared axes; dashed: the drift onset, dotted: the literal run's tolerance, red: where a run was lost. The literal setup freezes; within the paper's open choices the closest setup settles accurate and then drifts, as Fig. 3 shows; Morris's viscous term and FPM stay steady."))
        table {
            tr {
                th.l { "run" } th { "at 1 s" } th { "at 10 s" } th { "at 30 s" }
                th.l { "verdict" } th.l { "from" }
            }
            tr {
                td.l { "the literal setup (this page)" }
                td { (pct(error_at(r, 1.0))) } td { (pct(error_at(r, 10.0))) }
                td { (pct(error_at(r, 30.0))) }
                td.l { (finding::run_state(r)) }
                td.l { "this run, commit " code { (r.provenance.git_commit) } }
            }
            @for b in beside {
                @let x = &b.report;
                tr {
                    td.l {
                        @if let Some(l) = &b.link { a href=(l) { (b.what) } } @else { (b.what) }
                    }
                    td { (pct(error_at(x, 1.0))) } td { (pct(error_at(x, 10.0))) }
                    td { (pct(error_at(x, 30.0))) }
                    td.l { (finding::run_state(x)) }
                    td.l {
                        code { (b.file.display().to_string()) } ", commit "
                        code { (x.provenance.git_commit) }
                    }
                }
            }
        }
    }
}

/// A run page's answer: the run itself, then each run beside it (Fig. 3's) in a list.
fn run_answer(r: &RunReport, beside: &[Beside]) -> Markup {
    html! {
        @if beside.is_empty() {
            (finding::run_answer(r))
        } @else {
            "the literal setup: " (finding::run_answer(r))
            " Beside it, from the committed results:"
            ul {
                @for b in beside {
                    li { strong { (b.what) } ": " (finding::run_brief(&b.report)) "." }
                }
            }
        }
    }
}

fn run_page(
    which: Which,
    r: &RunReport,
    figures: &[(String, String)],
    json: &str,
    beside: &[Beside],
) -> String {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.3} %", 100.0 * v));
    let title = format!("{} ({})", which.name(), r.name);
    // The times the record has a sample at, and "n/a" at those the run did not reach (a
    // slim record, which keeps a sample a second, has none at 0.01 and 0.1 s).
    let reached = r.samples.last().map_or(0.0, |s| s.t);
    let at: Vec<String> = [0.01, 0.1, 1.0, 10.0, 30.0]
        .iter()
        .filter(|&&t| t <= r.case.t_end + 1e-9)
        .filter(|&&t| t > reached + 1e-9 || error_at(r, t).is_some())
        .map(|&t| format!("{} at {} s", pct(error_at(r, t)), plot::fmt_sig(t)))
        .collect();
    let c = &r.case;
    let limits = format!(
        "acoustic {:.3e}, viscous {:.3e}, body force {:.3e} s{}",
        c.dt_limits.acoustic,
        c.dt_limits.viscous,
        c.dt_limits.force,
        if c.dt_exceeds.is_empty() {
            String::new()
        } else {
            format!("; dt exceeds the {} limit", c.dt_exceeds.join(" and "))
        }
    );
    let terms = if c.terms.is_empty() {
        "none".to_string()
    } else {
        c.terms.join(", ")
    };
    let d = &r.drift.criterion;
    let machine = r.perf.machine.as_ref().map_or_else(
        || "a machine its record does not name".to_string(),
        |m| format!("{} ({} logical CPUs, {})", m.cpu_model, m.cores, m.simd),
    );
    let body = html! {
        (back())
        h1 { (title) ": " (crate::setup::describe(&r.case.config)) }
        (super::page::finding(&asked(which, r), run_answer(r, beside)))
        @if !beside.is_empty() { (beside_section(r, beside)) }
        h2 { "The paper and this run" }
        table {
            tr { th {} th.l { "what it shows" } }
            tr { td { "Liu & Chang (2010)" } td.l { (paper_says(which)) } }
            tr {
                td { "this run" }
                td.l {
                    "L-inf error of v" sub { "x" } " over v0: " (at.join(", "))
                    // A lost run's ending says when; the detector's summary would say it
                    // again, rounded to 0.01 s.
                    @match r.drift.divergence.as_ref().map(|d| d.t) {
                        Some(t) => {
                            @if let Some(o) = r.drift.onset_s.filter(|o| *o < t) {
                                ". It drifted from " (finding::secs(o))
                            }
                        }
                        None => { ". Drift: " (r.drift.summary) }
                    }
                    ". The run " (finding::ended(r)) "."
                }
            }
        }
        @for (f, caption) in figures { (figure(f, caption)) }
        h2 { "The case" }
        p {
            (c.n_fluid) " fluid and " (c.n_wall) " wall particles, dx = "
            (format!("{:.4e}", c.dx)) " m, h = " (format!("{:.4e}", c.h)) " m, c = "
            (format!("{:.4e}", c.sound_speed)) " m/s, dt = " (format!("{:e}", c.config.dt))
            " s (limits: " (limits) "), Re = " (format!("{:.3}", c.reynolds)) ", v0 = "
            (format!("{:.4e}", c.v0)) " m/s, to t = " (plot::fmt_sig(c.t_end))
            " s, sampled every " (plot::fmt_sig(c.sample_interval)) " s. Rate terms: "
            (terms) "."
        }
        pre { (serde_json::to_string_pretty(&c.config).unwrap_or_default()) }
        h2 { "The drift verdict" }
        p {
            (r.drift.summary) ". "
            @if let (Some(ts), Some(noise), Some(tol)) = (r.drift.settled_s, r.drift.noise, r.drift.tolerance) {
                "The error settled from " (finding::secs(ts)) "; the L-inf error's noise is "
                (finding::pct(noise)) " of v0 and its tolerance " (finding::pct(tol))
                " (" (finding::pct(d.departure_tol)) " + " (plot::fmt_sig(d.noise_z)) " x the noise). "
            }
            "The criterion: " (r.drift.criterion_text) "."
        }
        h2 { "The run" }
        p {
            (r.perf.steps) " steps in " (format!("{:.1}", r.perf.wall_s)) " s of wall time ("
            (format!("{:.3e}", r.perf.particle_steps_per_s)) " particle-steps/s, "
            (format!("{:.3e}", r.perf.pair_evals_per_s)) " pair evaluations/s, "
            (r.perf.threads) " thread(s), " (r.perf.neighbour_builds)
            " neighbour-list builds) on " (machine) "; sphx " (r.provenance.crate_version)
            " at commit " code { (r.provenance.git_commit) } ". " (super::page::drawn_by(&r.provenance, "its record"))
            "Every number: " a href=(json) { (json) } "."
        }
    };
    super::page::shell(&title, body)
}

/// A reproduction's page without a run of its own (Fig. 2, Fig. 8, Table 1): what the paper
/// shows, the body, the figures with captions, the commit and the machine.
fn basic_page(
    which: Which,
    paper: &str,
    found: Markup,
    body: Markup,
    figures: &[(String, String)],
    json: &str,
) -> String {
    let p = Provenance::current();
    let m = crate::analysis::bench::Machine::current();
    let name = which.name();
    let page = html! {
        (back())
        h1 { (name) }
        (super::page::finding(asks(which), found))
        p { "Liu & Chang (2010), " (paper) }
        (body)
        @for (f, caption) in figures { (figure(f, caption)) }
        p {
            "sphx " (p.crate_version) " at commit " code { (p.git_commit) } ", on "
            (m.cpu_model) " (" (m.cores) " logical CPUs). Every number: "
            a href=(json) { (json) } "."
        }
    };
    super::page::shell(name, page)
}

/// Fig. 2's layout statistics as a table.
fn layout_table(f: &Fig2) -> Markup {
    html! {
        table {
            tr {
                th { "layout" } th { "fluid particles" } th { "min spacing (dx)" }
                th { "nearest wall (dx)" } th { "volumes (dx²)" } th { "h (dx)" }
                th { "smallest triangle angle" }
            }
            @for l in &f.layouts {
                @let s = &l.stats;
                @let dx = l.config.scene.dx();
                tr {
                    td { (l.config.layout.name()) }
                    td { (s.n_fluid) }
                    td { (format!("{:.3}", s.min_spacing_rel)) }
                    td { (s.min_wall_distance_rel.map_or("no walls".to_string(), |d| format!("{d:.3}"))) }
                    td { (format!("{:.3}-{:.3}", s.volume_min / dx.powi(2), s.volume_max / dx.powi(2))) }
                    td { (format!("{:.3}-{:.3}", s.h_min / dx, s.h_max / dx)) }
                    td { (s.mesh_min_angle_deg.map_or("—".to_string(), |a| format!("{a:.1}°"))) }
                }
            }
        }
    }
}

/// Table 1's answer in words: each layout's errors at 10, 20 and 30 s against the paper's
/// bound, or how its run was lost.
pub fn table1_answer(t: &Table1) -> String {
    use crate::records::Distribution;
    let mut parts = Vec::new();
    for (layout, bound) in [
        (Distribution::Regular, 0.06),
        (Distribution::Irregular, 1.0),
    ] {
        let rows: Vec<_> = t.rows.iter().filter(|r| r.layout == layout).collect();
        if rows.is_empty() {
            continue;
        }
        let at: Vec<String> = rows
            .iter()
            .filter_map(|r| r.error_pct.map(|e| format!("{e:+.3} % at {} s", r.t)))
            .collect();
        let within = rows
            .iter()
            .all(|r| r.error_pct.is_some_and(|e| e.abs() <= bound));
        let lost = rows.iter().find_map(|r| r.missing.clone());
        let verdict = match (within, &lost) {
            (true, _) => format!("within the paper's {bound} %"),
            (false, Some(l)) => format!("{l}, so not within the paper's {bound} % to 30 s"),
            (false, None) => format!("outside the paper's {bound} %"),
        };
        parts.push(format!(
            "{layout}: v_max error {}; {verdict}",
            if at.is_empty() {
                "none".to_string()
            } else {
                at.join(", ")
            }
        ));
    }
    format!("{}.", parts.join(". "))
}

/// Table 1, the paper's values beside this reproduction's.
fn table1_html(t: &Table1) -> Markup {
    html! {
        table {
            tr {
                th { "t (s)" } th { "layout" } th { "v" sub { "max" } " (1e-5 m/s)" }
                th { "error (%)" } th { "paper v" sub { "max" } " (1e-5 m/s)" }
                th { "paper error (%)" }
            }
            @for r in &t.rows {
                tr {
                    td { (r.t) }
                    td { (r.layout) }
                    td {
                        @match (r.vmax, &r.missing) {
                            (Some(v), _) => (format!("{:.6}", v * 1e5)),
                            (None, Some(why)) => (format!("n/a: {why}")),
                            (None, None) => "n/a",
                        }
                    }
                    td { (r.error_pct.map_or("n/a".into(), |v| format!("{v:.4}"))) }
                    td { (format!("{:.6}", r.paper_vmax * 1e5)) }
                    td { (format!("{:.4}", r.paper_error_pct)) }
                }
            }
        }
        p {
            "v0 = " (format!("{:.6e}", t.v0)) " m/s; error = (v" sub { "max" } " - v0) / v0."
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

/// Fig. 8: the snapshot nearest 15 s, with velocity vectors.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Fig8 {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The run the snapshot comes from.
    pub run: String,
    pub config: RunConfig,
    /// The time of the snapshot drawn.
    pub snapshot_t: Option<f64>,
    /// The snapshot's largest |v_x| and |v_y| (m/s), what the page's answer compares; `None`
    /// without a snapshot, and in records written before they were recorded.
    #[serde(default)]
    pub vx_max: Option<f64>,
    #[serde(default)]
    pub vy_max: Option<f64>,
    /// Drawn in `fig8.svg`, not written (particle data goes to `--vtk`).
    #[serde(skip)]
    pub snapshot: Option<Snapshot>,
}

/// Fig. 8's answer: the snapshot's time, or how the run was lost before 15 s, and how far its
/// velocities are from parallel to the walls (the largest |v_y| against the largest |v_x|).
fn fig8_answer(r: &RunReport, f: &Fig8) -> String {
    let (Some(t), Some(vx), Some(vy)) = (f.snapshot_t, f.vx_max, f.vy_max) else {
        return format!("no snapshot: the run {}.", finding::ended(r));
    };
    let when = if (t - FIG8_TIME).abs() > 1e-6 {
        format!(
            "the last snapshot before 15 s is at {} s, because the run {}",
            plot::fmt_sig(t),
            finding::ended(r)
        )
    } else {
        "the snapshot at 15 s".to_string()
    };
    format!(
        "{when}; its largest |v_y| is {} of its largest |v_x| ({vx:.3e} m/s), {}.",
        finding::pct(if vx > 0.0 { vy / vx } else { f64::NAN }),
        if vy <= 0.05 * vx {
            "so the vectors are parallel to the walls"
        } else {
            "so the vectors are not parallel to the walls"
        }
    )
}

/// Fig. 8's record, figure and page from the run `r` (FPM from the mesh) with its snapshots.
pub fn write_fig8(r: &RunReport, out: &Path) -> anyhow::Result<()> {
    let snap = r
        .snapshots
        .iter()
        .min_by(|a, b| (a.t - FIG8_TIME).abs().total_cmp(&(b.t - FIG8_TIME).abs()))
        .cloned();
    let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scene = r.case.config.scene;
    plot::positions_svg(
        &out.join("fig8.svg"),
        &format!("{} FPM: velocity vectors", r.name),
        snap.as_slice(),
        scene.width,
        scene.gap,
        true,
    )?;
    let f = Fig8 {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        run: r.name.clone(),
        config: r.case.config,
        snapshot_t: snap.as_ref().map(|s| s.t),
        vx_max: snap.as_ref().map(|s| largest(&s.vx)),
        vy_max: snap.as_ref().map(|s| largest(&s.vy)),
        snapshot: snap,
    };
    write_json(&out.join("fig8.json"), &f)?;
    draw_fig8_page(r, &f, out)
}

/// Fig. 8's page from its record `f` and its run's `r` (the figure is drawn with the record).
pub fn draw_fig8_page(r: &RunReport, f: &Fig8, out: &Path) -> anyhow::Result<()> {
    write_atomic(
        &out.join("index.html"),
        basic_page(
            Which::Fig8,
            paper_says(Which::Fig8),
            html! { (fig8_answer(r, f)) },
            html! {
                p {
                    (r.name) ": " (crate::setup::describe(&r.case.config)) "; the snapshot at t = "
                    (f.snapshot_t.map_or("—".to_string(), plot::fmt_sig)) " s."
                }
            },
            &[(
                "fig8.svg".into(),
                "Fluid particles (dots) with their velocity vectors (scaled to 1.5 wall spacings at the largest speed) and the wall particles (squares), at the snapshot nearest 15 s. The paper's Fig. 8 shows the same for its FPM run: orderly vectors parallel to the walls.".into(),
            )],
            "fig8.json",
        )
        .as_bytes(),
    )?;
    Ok(())
}

/// Fig. 2: the two initial layouts and their statistics.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Fig2 {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    /// Lattice, then mesh.
    pub layouts: Vec<Fig2Layout>,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Fig2Layout {
    pub config: RunConfig,
    pub stats: LayoutStats,
    /// Drawn in `fig2.svg`, not written (particle data goes to `--vtk`).
    #[serde(skip)]
    pub snapshot: Snapshot,
}

/// Fig. 2's record, figure and page: the layouts of `configs` (lattice, then mesh), built
/// again (they take no time step).
pub fn write_fig2(configs: &[RunConfig], out: &Path) -> anyhow::Result<Fig2> {
    let fig = fig2_layouts(configs)?;
    write_json(&out.join("fig2.json"), &fig)?;
    draw_fig2(&fig, out)?;
    Ok(fig)
}

/// The layouts of `configs` and their statistics.
pub fn fig2_layouts(configs: &[RunConfig]) -> anyhow::Result<Fig2> {
    let mut layouts = Vec::new();
    for c in configs {
        let sys = System::new(*c)?;
        let sites = fluid_layout(&c.scene, c.layout, c.h())?;
        layouts.push(Fig2Layout {
            config: *c,
            stats: layout_stats(&c.scene, c.layout, &sites),
            snapshot: snapshot(&sys),
        });
    }
    Ok(Fig2 {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        layouts,
    })
}

/// Fig. 2's figure and page (not its JSON).
pub fn draw_fig2(fig: &Fig2, out: &Path) -> anyhow::Result<()> {
    let captions: Vec<String> = fig
        .layouts
        .iter()
        .zip(["(a)", "(b)"])
        .map(|(l, tag)| {
            format!(
                "{tag} {}: {} particles, min spacing {:.2} dx",
                l.config.layout.name(),
                l.stats.n_fluid,
                l.stats.min_spacing_rel
            )
        })
        .collect();
    let snaps: Vec<Snapshot> = fig.layouts.iter().map(|l| l.snapshot.clone()).collect();
    let Some(scene) = fig.layouts.first().map(|l| l.config.scene) else {
        anyhow::bail!("fig2: no layouts to draw");
    };
    plot::positions_panels_svg(
        &out.join("fig2.svg"),
        "Initial layouts, wall particles as squares",
        &snaps,
        &captions,
        scene.width,
        scene.gap,
        false,
    )?;
    write_atomic(
        &out.join("index.html"),
        basic_page(
            Which::Fig2,
            paper_says(Which::Fig2),
            html! { (fig2_answer(fig)) },
            layout_table(fig),
            &[(
                "fig2.svg".into(),
                "The two initial distributions: (a) the lattice, (b) one particle at the centroid of each triangle of a seeded quality mesh (volume = area, h = the diameter of the circle of that area); wall particles as squares. The paper's Fig. 2 shows the same two, its mesh with 1040 triangles.".into(),
            )],
            "fig2.json",
        )
        .as_bytes(),
    )?;
    Ok(())
}

/// Fig. 2's answer: each layout's particle count, closest spacing and spread of volumes.
fn fig2_answer(f: &Fig2) -> String {
    let parts: Vec<String> = f
        .layouts
        .iter()
        .map(|l| {
            let s = &l.stats;
            let dx2 = l.config.scene.dx().powi(2);
            let angle = s
                .mesh_min_angle_deg
                .map_or(String::new(), |a| format!(", smallest triangle angle {a:.1}°"));
            format!(
                "the {} has {} fluid particles, closest pair {:.3} dx apart, volumes {:.3}-{:.3} dx²{angle}",
                l.config.layout.name(),
                s.n_fluid,
                s.min_spacing_rel,
                s.volume_min / dx2,
                s.volume_max / dx2
            )
        })
        .collect();
    let mut text = parts.join("; ");
    if let Some(c) = text.get_mut(0..1) {
        c.make_ascii_uppercase();
    }
    format!("{text}.")
}

fn table1_markdown(t: &Table1) -> String {
    let mut s = String::from("| t (s) | layout | vmax (1e-5 m/s) | error (%) | paper vmax (1e-5 m/s) | paper error (%) |\n|---|---|---|---|---|---|\n");
    for r in &t.rows {
        let f = |v: Option<f64>, scale: f64, d: usize| {
            v.map_or("n/a".to_string(), |v| format!("{:.*}", d, v * scale))
        };
        s += &format!(
            "| {} | {} | {} | {} | {:.6} | {:.4} |\n",
            r.t,
            r.layout,
            match (&r.missing, r.vmax) {
                (Some(why), None) => format!("n/a: {why}"),
                _ => f(r.vmax, 1e5, 6),
            },
            f(r.error_pct, 1.0, 4),
            r.paper_vmax * 1e5,
            r.paper_error_pct
        );
    }
    s
}

/// Fig. 6's case run with another scheme, kernel or wall (`reports/fig6-<option>-<value>/`, as
/// `just fig6-choices` writes them), if any are in `out`: one row per run, from its JSON.
fn choices_table(out: &Path) -> Markup {
    // Every variant folder beside the literal results: `fig3-*`, `fig5-*`, `fig6-*`, `fig7-*`,
    // each with its run's JSON.
    let figures = [Which::Fig3, Which::Fig5, Which::Fig6, Which::Fig7];
    let mut runs: Vec<(Which, String, RunReport)> = Vec::new();
    for w in figures {
        let mut dirs: Vec<PathBuf> = std::fs::read_dir(out)
            .map(|rd| {
                rd.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| {
                        p.file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| n.starts_with(&format!("{}-", w.name())))
                            && p.join(format!("{}.json", w.name())).is_file()
                    })
                    .collect()
            })
            .unwrap_or_default();
        dirs.sort();
        for d in dirs {
            let Ok(r) = read_json::<RunReport>(&d.join(format!("{}.json", w.name()))) else {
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
                    td.l { (w.name()) ": " (crate::setup::describe(&r.case.config)) }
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

/// A plain page linking every figure, with the runs' verdicts and Table 1.
pub fn index_html(
    reports: &[RunReport],
    fig2: Option<&Fig2>,
    table: Option<&Table1>,
    out: &Path,
) -> String {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.2} %", 100.0 * v));
    let figs: [(&str, &str, &[&str]); 6] = [
        ("fig2", "Fig. 2: initial layouts", &["fig2.svg"]),
        (
            "fig3",
            "Fig. 3 and 4: SPH from the lattice",
            &["fig3.svg", "fig4.svg", "error.svg", "consistency.svg"],
        ),
        (
            "fig5",
            "Fig. 5: SPH from the mesh-centroid layout",
            &[
                "fig5.svg",
                "fig5-positions.svg",
                "error.svg",
                "consistency.svg",
            ],
        ),
        (
            "fig6",
            "Fig. 6: FPM from the lattice",
            &[
                "fig6.svg",
                "fig6-positions.svg",
                "error.svg",
                "consistency.svg",
            ],
        ),
        (
            "fig7",
            "Fig. 7: FPM from the mesh-centroid layout",
            &[
                "fig7.svg",
                "fig7-positions.svg",
                "error.svg",
                "consistency.svg",
            ],
        ),
        (
            "fig8",
            "Fig. 8: FPM from the mesh-centroid layout, velocity vectors at 15 s (or the run's last snapshot before)",
            &["fig8.svg"],
        ),
    ];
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
        (super::page::finding(asks(Which::All), index_answer(reports, closest.as_ref(), &html! { (holding(out)) (atlas(out)) })))
        @if let Some(r) = reports.first() {
            p {
                "Run by sphx " (r.provenance.crate_version) " at commit "
                code { (r.provenance.git_commit) } ". "
                (super::page::drawn_by(&r.provenance, "the records"))
                "Every figure links to the JSON it was drawn from."
            }
        }
        h2 { "Runs" }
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
            (table1_html(t))
            p {
                a href="table1/index.html" { "page" } " · "
                a href="table1/table1.json" { "table1.json" } " · "
                a href="table1/table1.md" { "table1.md" }
            }
            (table1_stabilisers(out))
        }
        @for (dir, title, files) in figs {
            h2 { (title) }
            p {
                a href=(format!("{dir}/index.html")) { "page, with captions and the case" } " · "
                a href=(format!("{dir}/{dir}.json")) { (dir) ".json" }
            }
            @if dir == "fig2" {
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
            @if dir == "fig3" { (fig3_sides(reports, out)) }
            @for f in files {
                (figure(&format!("{dir}/{f}"), &index_caption(dir, f)))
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
                (figure(f, &index_caption("", f)))
            }
        }
        (study_table(out))
        (super::scene_page::scenes_section(out))
        (pareto_section(out))
    };
    super::page::shell("Liu & Chang (2010) reproduction", body)
}

/// The caption of a figure on the index, in a line: what it shows, the run's page has more.
fn index_caption(dir: &str, f: &str) -> String {
    let fig = |d: &str| match d {
        "fig3" => "SPH from the lattice (Fig. 3)",
        "fig5" => "SPH from the mesh (Fig. 5)",
        "fig6" => "FPM from the lattice (Fig. 6)",
        "fig7" => "FPM from the mesh (Fig. 7)",
        _ => "the run",
    };
    match f {
        "fig2.svg" => "The paper's Fig. 2: the initial lattice and mesh-centroid layouts, wall particles as squares.".into(),
        "fig4.svg" => "The paper's Fig. 4: the particles of SPH from the lattice at the snapshot times.".into(),
        "fig8.svg" => "The paper's Fig. 8: the velocity vectors of FPM from the mesh.".into(),
        "error.svg" => format!("{}: the L-inf and RMS errors, the departure from the settled state, RMS v_y and the disorder against time.", fig(dir)),
        "consistency.svg" => format!("{}: the moment residuals of the plain SPH sums and the disorder against time, beside the L-inf error.", fig(dir)),
        "search/search.svg" => "The search over the paper's open choices, SPH from the lattice with eq. 14: each setup's L-inf error against time (capped at 10 v0).".into(),
        "search/search-morrisvisc.svg" => "The same setups with Morris's Laplacian viscosity in place of eq. 14's viscous stress.".into(),
        f if f.ends_with("-positions.svg") => format!("{}: the particles at the snapshot times (and at the loss, for a lost run).", fig(dir)),
        f if f.ends_with(".svg") && !dir.is_empty() => format!("{}: v_x across the channel at the paper's times, the particles (dots) against the analytic series (circles).", fig(dir)),
        f => f.to_string(),
    }
}

/// The index's answer: the four runs of the paper's setup taken literally, each in a clause,
/// then the closest setup to Fig. 3 within the paper's open choices, if it was run.
fn index_answer(reports: &[RunReport], closest: Option<&RunReport>, holding: &Markup) -> Markup {
    fn name(r: &RunReport) -> &str {
        match r.name.as_str() {
            "sph-lattice" => "conventional SPH from the lattice (Fig. 3)",
            "sph-mesh" => "SPH from the mesh (Fig. 5)",
            "fpm-lattice" => "FPM from the lattice (Fig. 6)",
            "fpm-mesh" => "FPM from the mesh (Fig. 7)",
            other => other,
        }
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
