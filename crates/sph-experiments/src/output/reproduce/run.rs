//! The page of one run as the paper's Fig. 3, 5, 6 or 7 (Liu & Chang 2010, Sec. 4): its
//! profiles at the figure's times, its errors and consistency against time, its particles, the
//! case, the drift verdict and the run; the literal Fig. 3 beside the committed runs that
//! explain it.

use super::{back, figure, label, Reproduction};
use crate::analysis::classify::error_at;
use crate::analysis::finding;
use crate::output::plot;
use crate::records::{read_json, write_atomic, write_json, RunReport};
use crate::setup::Which;
use maud::{html, Markup};
use std::path::{Path, PathBuf};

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
    e: &Reproduction,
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
    write_json(&out.join(e.record), &kept)?;
    draw_figure(e, &kept, Some(r), out, slim, beside)
}

/// Draw one run's figures and page (not its JSON) as Fig. 3, 5, 6 or 7, from its record `r`
/// as written: every number on the page and every curve against time is the record's. The
/// figures from data the record leaves out (the positions from the snapshots, and a slim
/// record's profiles) are drawn from `run`, the run itself, when it is given; from a record
/// read back (`sphx render`, `run` = `None`) they are left as the run drew them.
pub fn draw_figure(
    e: &Reproduction,
    r: &RunReport,
    run: Option<&RunReport>,
    out: &Path,
    slim: bool,
    beside: &[Beside],
) -> anyhow::Result<()> {
    let scene = r.case.config.scene;
    let exact = move |y: f64, t: f64| scene.vx(y, t);
    let title = label(r);
    let stem = e.name;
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
    let pos = e.positions_file();
    let mut figures: Vec<(String, String)> = vec![
        (format!("{stem}.svg"), profile_caption(e, r)),
        ("error.svg".into(), ERROR_CAPTION.into()),
    ];
    if !slim {
        figures.push((pos.clone(), positions_caption(e, r)));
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
        run_page(e, r, &figures, e.record, beside).as_bytes(),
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

/// The question a run's page answers: its reproduction's, and for a variant (a case other
/// than the paper's) the case it is asked of.
fn asked(e: &Reproduction, r: &RunReport) -> String {
    let literal = e.starting_run().map(|run| run.config());
    if literal == Some(r.case.config) {
        e.asks.to_string()
    } else {
        format!(
            "{} Asked here of a variant of the paper's case: {}.",
            e.asks,
            crate::setup::describe(&r.case.config)
        )
    }
}

fn profile_caption(e: &Reproduction, r: &RunReport) -> String {
    let (times, edge) = if r.profiles.is_empty() {
        // A slim record leaves the profiles out: their times are the planned ones the run
        // reached.
        (
            planned(e, r, |s| s.profile_times),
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
        e.paper_says
    )
}

/// The times of `e`'s plan (`pick`: its profile or snapshot times) that the run of `r`
/// reached, each once: what a record that leaves the data out was drawn at.
fn planned(
    e: &Reproduction,
    r: &RunReport,
    pick: impl Fn(crate::run::CaseSpec) -> Vec<f64>,
) -> Vec<f64> {
    let reached = r.samples.last().map_or(0.0, |s| s.t);
    let Some(run) = e.starting_run() else {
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
fn snapshot_times(e: &Reproduction, r: &RunReport) -> Vec<f64> {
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
    let mut times = planned(e, r, planned_at);
    // One snapshot per step: the loss at a planned time is that snapshot.
    times.dedup_by(|a, b| (*a - *b).abs() <= 0.5 * r.case.config.dt);
    times
}

fn positions_caption(e: &Reproduction, r: &RunReport) -> String {
    let all = snapshot_times(e, r);
    let lost = lost_at(r).filter(|l| {
        all.last()
            .is_some_and(|t| (t - l).abs() <= 0.5 * r.case.config.dt)
    });
    let times: Vec<String> = all.iter().map(|&t| plot::fmt_sig(t)).collect();
    let paper = if e.which == Which::Fig3 {
        "The paper's Fig. 4: the lattice at 1 s, disordered at 10 and 11.5 s, when the profile leaves the analytic one."
    } else {
        "The paper shows no positions for this run (compare its Fig. 4 for SPH on the lattice)."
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

/// The figure page of one run: what the paper shows and what this run gives, the figures with
/// captions, the case's parameters, the drift criterion, the run's time, the machine and the
/// commit.
fn run_page(
    e: &Reproduction,
    r: &RunReport,
    figures: &[(String, String)],
    json: &str,
    beside: &[Beside],
) -> String {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.3} %", 100.0 * v));
    let title = format!("{} ({})", e.name, r.name);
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
        (crate::output::page::finding(&asked(e, r), run_answer(r, beside)))
        @if !beside.is_empty() { (beside_section(r, beside)) }
        h2 { "The paper and this run" }
        table {
            tr { th {} th.l { "what it shows" } }
            tr { td { "Liu & Chang (2010)" } td.l { (e.paper_says) } }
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
            " at commit " code { (r.provenance.git_commit) } ". " (crate::output::page::drawn_by(&r.provenance, "its record"))
            "Every number: " a href=(json) { (json) } "."
        }
    };
    crate::output::page::shell(&title, body)
}
