//! The Pareto study's files: `pareto.json`, `pareto.svg` (cost against error per layout),
//! `pareto-lost.svg` (the runs lost before the horizon, at their loss time), `convergence.svg`
//! and `index.html`.

use super::plot::{self, LogLogPanel, LogLogSeries, Marker};
use crate::analysis::pareto::{ParetoReport, Row, JITTER, LAYOUTS, RESOLUTIONS, SCHEMES};
use crate::records::{write_atomic, write_json};
use anyhow::Context;
use maud::html;
use sph_core::scene::LayoutKind;
use sph_core::Scheme;
use std::path::Path;

fn marker(s: Scheme) -> Marker {
    match s {
        Scheme::Sph => Marker::Circle,
        Scheme::Cspm => Marker::Square,
        Scheme::Kgc => Marker::Triangle,
        Scheme::Fpm => Marker::Cross,
    }
}

fn scheme_index(s: Scheme) -> usize {
    SCHEMES.iter().position(|&x| x == s).unwrap_or(0)
}

/// The figure of the runs lost before the horizon.
const LOST_SVG: &str = "pareto-lost.svg";

/// A layout's panel caption.
fn layout_caption(layout: LayoutKind) -> String {
    match layout {
        LayoutKind::Jittered => format!("from the lattice jittered by up to {} dx", JITTER.0),
        _ => format!("from the {}", layout.name()),
    }
}

/// Key entries for the schemes' shapes (series without points of their own).
fn scheme_keys() -> impl Iterator<Item = LogLogSeries> {
    SCHEMES.into_iter().map(|s| LogLogSeries {
        name: Some(s.name().to_uppercase()),
        points: Vec::new(),
        colour: None,
        marker: Some(marker(s)),
        line: false,
        dashed: false,
    })
}

/// The figures, the JSON and the page.
pub fn write_outputs(r: &ParetoReport, out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;
    write_json(&out.join("pareto.json"), r)?;
    draw(r, out)
}

/// The figures and the page (not the JSON).
pub fn draw(r: &ParetoReport, out: &Path) -> anyhow::Result<()> {
    // Every run's cost: the completed runs' figure and the lost runs' share their x axis.
    let costs: Vec<f64> = r.rows.iter().map(|x| x.wall_s_per_sim_s).collect();
    let panels: Vec<LogLogPanel> = LAYOUTS
        .iter()
        .map(|&layout| {
            let rows: Vec<&Row> = r.rows.iter().filter(|x| x.layout == layout).collect();
            let pt = |x: &Row| (x.wall_s_per_sim_s, x.linf_rel_end.unwrap_or(f64::NAN));
            let mut series = Vec::new();
            for (k, res) in RESOLUTIONS.iter().enumerate() {
                let mut pts: Vec<&Row> = rows
                    .iter()
                    .copied()
                    .filter(|x| (x.nx, x.ny) == *res)
                    .collect();
                pts.sort_by(|a, b| a.wall_s_per_sim_s.total_cmp(&b.wall_s_per_sim_s));
                series.push(LogLogSeries {
                    name: Some(format!("{} x {}", res.0, res.1)),
                    points: pts.iter().map(|x| pt(x)).collect(),
                    colour: Some(k),
                    marker: None,
                    line: true,
                    dashed: false,
                });
                for x in pts {
                    series.push(LogLogSeries {
                        name: None,
                        points: vec![pt(x)],
                        colour: Some(k),
                        marker: Some(marker(x.scheme)),
                        line: false,
                        dashed: false,
                    });
                }
            }
            series.extend(scheme_keys());
            LogLogPanel {
                caption: layout_caption(layout),
                series,
                ringed: rows
                    .iter()
                    .filter(|x| x.non_dominated)
                    .map(|x| pt(x))
                    .collect(),
            }
        })
        .collect();
    plot::loglog_panels_svg(
        &out.join("pareto.svg"),
        &format!(
            "Cost against error at t = {} s (ringed: not dominated)",
            plot::fmt_sig(r.t_end)
        ),
        (
            "wall time per simulated second (s)",
            "L-inf error of v_x / v0",
        ),
        &panels,
        &costs,
    )?;
    // The runs lost before the horizon, at the time they were lost: where the top figure has
    // no point for them.
    let lost_panels: Vec<LogLogPanel> = LAYOUTS
        .iter()
        .map(|&layout| {
            let all = r.rows.iter().filter(|x| x.layout == layout).count();
            let lost: Vec<&Row> = r
                .rows
                .iter()
                .filter(|x| x.layout == layout && x.linf_rel_end.is_none())
                .collect();
            let mut series = Vec::new();
            for (k, res) in RESOLUTIONS.iter().enumerate() {
                series.push(LogLogSeries {
                    name: Some(format!("{} x {}", res.0, res.1)),
                    points: Vec::new(),
                    colour: Some(k),
                    marker: None,
                    line: true,
                    dashed: false,
                });
                for x in lost.iter().filter(|x| (x.nx, x.ny) == *res) {
                    series.push(LogLogSeries {
                        name: None,
                        points: vec![(x.wall_s_per_sim_s, x.t_reached)],
                        colour: Some(k),
                        marker: Some(marker(x.scheme)),
                        line: false,
                        dashed: false,
                    });
                }
            }
            series.extend(scheme_keys());
            LogLogPanel {
                caption: format!("{}: {} of {all} lost", layout_caption(layout), lost.len()),
                series,
                ringed: Vec::new(),
            }
        })
        .collect();
    plot::loglog_panels_svg(
        &out.join(LOST_SVG),
        &format!(
            "The runs lost before t = {} s, at the time they were lost",
            plot::fmt_sig(r.t_end)
        ),
        ("wall time per simulated second (s)", "time lost (s)"),
        &lost_panels,
        &costs,
    )?;
    let mut series = Vec::new();
    // Every (dx, error) drawn, for the guides.
    let mut drawn: Vec<(f64, f64)> = Vec::new();
    for s in SCHEMES {
        let pts: Vec<(f64, f64)> = r
            .convergence
            .iter()
            .filter(|c| c.scheme == s)
            .filter_map(|c| Some((c.dx, c.rms_rel?)))
            .collect();
        drawn.extend(pts.iter().filter(|p| p.0 > 0.0 && p.1 > 0.0));
        let fit = r
            .fits
            .iter()
            .find(|f| f.scheme == s && f.measure == "rms_rel");
        series.push(LogLogSeries {
            name: Some(match fit {
                Some(f) => format!("{}: order {:.2}", s.name().to_uppercase(), f.order),
                None => s.name().to_uppercase(),
            }),
            points: pts.clone(),
            colour: Some(scheme_index(s)),
            marker: Some(marker(s)),
            line: true,
            dashed: false,
        });
        if let Some(f) = fit {
            series.push(LogLogSeries {
                name: None,
                points: pts
                    .iter()
                    .map(|&(x, _)| (x, (f.intercept + f.order * x.ln()).exp()))
                    .collect(),
                colour: Some(scheme_index(s)),
                marker: None,
                line: true,
                dashed: true,
            });
        }
    }
    // Guides: slopes 1 and 2 through the middle of the data.
    if !drawn.is_empty() {
        let x0 = drawn.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let x1 = drawn.iter().map(|p| p.0).fold(0.0, f64::max);
        // Through the geometric mean of the errors at the middle dx.
        let ymid = (drawn.iter().map(|p| p.1.ln()).sum::<f64>() / drawn.len() as f64).exp();
        let xm = (x0 * x1).sqrt();
        for (p, name) in [(1.0, "slope 1"), (2.0, "slope 2")] {
            series.push(LogLogSeries {
                name: Some(name.into()),
                points: [x0, x1]
                    .iter()
                    .map(|&x| (x, ymid * (x / xm).powf(p)))
                    .collect(),
                colour: None,
                marker: None,
                line: true,
                dashed: p == 2.0,
            });
        }
    }
    plot::loglog_panels_svg(
        &out.join("convergence.svg"),
        &format!(
            "RMS error at t = {} s against dx, lattice, dt / dx^2 fixed",
            plot::fmt_sig(r.fine_t_end)
        ),
        ("dx (m)", "RMS error of v_x / v0"),
        &[LogLogPanel {
            caption: "dashed: least-squares fit; grey: guides".into(),
            series,
            ringed: Vec::new(),
        }],
        &[],
    )?;
    write_atomic(&out.join("index.html"), page(r).as_bytes())?;
    Ok(())
}

fn pct(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| format!("{:.3} %", 100.0 * v))
}

/// The page: the frontier with its table, the convergence with its fits, the budget.
fn page(r: &ParetoReport) -> String {
    let body = html! {
        p { a href="../index.html" { "all reproductions" } }
        h1 { "Speed against error: SPH, CSPM, KGC and FPM on the paper's Poiseuille flow" }
        (super::page::finding(
            "What does each scheme's accuracy cost, from each layout and at each resolution, and which runs no other beats in both?",
            {
                let (head, items) = crate::analysis::finding::pareto_answer(r);
                html! { (head) ul { @for i in &items { li { (i) "." } } } }
            },
        ))
        p {
            "sphx " (r.provenance.crate_version) " at commit " code { (r.provenance.git_commit) }
            ", on " (r.machine.cpu_model) " (" (r.machine.cores) " threads, " (r.machine.simd)
            "); " (r.rows.len() + r.convergence.len() + r.budget.len()) " runs in "
            (format!("{:.0}", r.wall_s)) " s. " (super::page::drawn_by(&r.provenance, "its records")) "The scene of Liu & Chang (2010), Sec. 4 (l = 1 mm, "
            "nu = 1e-6 m" sup { "2" } "/s, F = 2e-4 m/s" sup { "2" } ", Re = 0.025), h = 1.1 dx, "
            "the cubic spline, repulsive wall rows; dt = " (r.dt_fraction)
            " of the explicit limits (viscous at every resolution, so dt / dx" sup { "2" }
            " is fixed). Horizon " (plot::fmt_sig(r.t_end))
            " s (the flow is steady to 5e-5 by 1 s); convergence runs to "
            (plot::fmt_sig(r.fine_t_end)) " s."
        }
        figure {
            a href="pareto.svg" { img src="pareto.svg" alt="Pareto plot"; }
            figcaption {
                "Wall time per simulated second against the L-inf error of v" sub { "x" }
                " over v0 at the horizon, one panel per layout; colour = resolution, shape = "
                "scheme (circle SPH, square CSPM, triangle KGC, cross FPM); ringed: no other run "
                "of the layout is both cheaper and more accurate. The paper has no such figure: "
                "it compares SPH and FPM at one resolution (Figs. 3-7)."
            }
        }
        figure {
            a href=(LOST_SVG) { img src=(LOST_SVG) alt="lost runs"; }
            figcaption {
                "The runs that ended before the horizon, which the figure above cannot place: "
                "the time each was lost (its last sample) against its cost, per layout, in the "
                "same colours and shapes. A run lost within the first second never developed; "
                "one lost late drifted first (the table below has each run's drift verdict)."
            }
        }
        h2 { "The runs" }
        @if r.rows.iter().any(|x| crate::analysis::summary::current_name(&x.drift) != x.drift) {
            p {
                "The drift column is the previous drift detector's verdict, in today's words (its "
                "words on hover): pareto.json keeps no samples to judge again, and the study is to be "
                "rerun (" code { "just regenerate" } ")."
            }
        }
        table {
            tr {
                th { "layout" } th { "scheme" } th { "nx x ny" } th { "dt (s)" } th { "threads" }
                th { "wall s per sim. s" } th { "particle-steps/s" } th { "L-inf at 1 s" }
                th { "RMS at 1 s" } th { "L-inf at end" } th { "RMS at end" }
                th { "(v" sub { "max" } " - v0) / v0" } th { "drift" } th { "heap" }
                th { "front" }
            }
            @for x in &r.rows {
                tr {
                    td { (x.layout.name()) }
                    td { (x.scheme.name().to_uppercase()) }
                    td { (x.nx) " x " (x.ny) }
                    td { (format!("{:.2e}", x.dt)) }
                    td { (x.threads) }
                    td { (plot::fmt_sig(x.wall_s_per_sim_s)) }
                    td { (format!("{:.2e}", x.particle_steps_per_s)) }
                    td { (pct(x.linf_rel_1s)) }
                    td { (pct(x.rms_rel_1s)) }
                    td {
                        @match x.linf_rel_end {
                            None if x.t_reached < r.t_end => {
                                span title=(x.outcome.to_string()) {
                                    "lost at " (plot::fmt_sig(x.t_reached)) " s"
                                }
                            }
                            v => { (pct(v)) }
                        }
                    }
                    td { (pct(x.rms_rel_end)) }
                    td { (pct(x.vmax_rel_end)) }
                    td title=(x.drift_summary) { (crate::analysis::summary::current_name(&x.drift).replace('-', " ")) }
                    td { (format!("{:.1} MB", x.heap_bytes / 1e6)) }
                    td { @if x.non_dominated { "yes" } }
                }
            }
        }
        h2 { "Convergence on the lattice" }
        figure {
            a href="convergence.svg" { img src="convergence.svg" alt="convergence plot"; }
            figcaption {
                "RMS error of v" sub { "x" } " over v0 at t = " (plot::fmt_sig(r.fine_t_end))
                " s (the transient, against the analytic series) against dx, with the "
                "least-squares fit of ln e on ln dx per scheme (faer) and guides of slope 1 and "
                "2. dt is 0.9 of the viscous limit at every dx, so dt / dx" sup { "2" }
                " is fixed and the time-step error falls with the spatial one; the budget below "
                "shows dt's own share. The paper gives no convergence study."
            }
        }
        table {
            tr {
                th { "scheme" } th { "measure" } th { "fitted order" } th { "r" sup { "2" } }
                th { "points" }
            }
            @for f in &r.fits {
                tr {
                    td { (f.scheme.name().to_uppercase()) }
                    td { (f.measure) }
                    td { (format!("{:.2}", f.order)) }
                    td { (format!("{:.3}", f.r2)) }
                    td { (f.points) }
                }
            }
        }
        table {
            tr {
                th { "scheme" } th { "nx x ny" } th { "dx (m)" } th { "dt (s)" } th { "L-inf" }
                th { "RMS" } th { "wall time" }
            }
            @for c in &r.convergence {
                tr {
                    td { (c.scheme.name().to_uppercase()) }
                    td { (c.nx) " x " (c.ny) }
                    td { (format!("{:.3e}", c.dx)) }
                    td { (format!("{:.2e}", c.dt)) }
                    td { (pct(c.linf_rel)) }
                    td { (pct(c.rms_rel)) }
                    td { (format!("{:.1} s", c.wall_s)) }
                }
            }
        }
        @if !r.budget.is_empty() {
            h2 { "FPM on the lattice: what its error is made of" }
            p {
                "The paper's FPM setup at 20 x 40 (Table 1, regular rows: v" sub { "max" }
                " 0.053-0.056 % above v0), one setting changed per row, each run to "
                (plot::fmt_sig(r.t_end)) " s."
            }
            table {
                tr {
                    th { "group" } th { "change" } th { "(v" sub { "max" } " - v0) / v0" }
                    th { "L-inf" } th { "RMS" } th { "wall time" } th { "outcome" }
                }
                @for b in &r.budget {
                    tr {
                        td { (b.group) }
                        td.l { (b.change) }
                        td { (pct(b.vmax_rel_end)) }
                        td { (pct(b.linf_rel_end)) }
                        td { (pct(b.rms_rel_end)) }
                        td { (format!("{:.1} s", b.wall_s)) }
                        td.l { (b.outcome.to_string()) }
                    }
                }
            }
        }
        p { a href="pareto.json" { "pareto.json" } " holds every number on this page." }
    };
    super::page::shell("Speed against error", body)
}
