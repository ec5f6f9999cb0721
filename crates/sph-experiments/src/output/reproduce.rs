//! The reproductions' files: each run's JSON and figures (Fig. 2-8), Table 1, each
//! reproduction folder's `index.html` (figures with captions against the paper's, the case,
//! the drift criterion, the run, the machine, the commit), and `reports/index.html` over all
//! of them (with Fig. 3 beside the calibration study's nearest cells and Table 1's irregular
//! rows with stabilisers from `reports/studies/`).

use super::plot;
use crate::analysis::classify::error_at;
use crate::analysis::pareto::ParetoReport;
use crate::analysis::summary::Summary;
use crate::records::{
    esc, read_json, write_atomic, write_json, Provenance, RunReport, Table1, SCHEMA_VERSION,
};
use crate::setup::paper::{Run, Which, FIG8_TIME};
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

/// Write one run's JSON and figures as Fig. 3, 5, 6 or 7. The JSON leaves the particle
/// snapshots out (the positions figure draws them; `--vtk` writes them for ParaView); `slim`
/// also leaves out the per-particle profiles, keeps a sample a second and draws only the
/// profile and error figures: for variants kept beside the literal results.
pub fn write_figure(which: Which, r: &RunReport, out: &Path, slim: bool) -> anyhow::Result<()> {
    let scene = r.case.config.scene;
    let exact = move |y: f64, t: f64| scene.vx(y, t);
    let title = label(r);
    let stem = which.name();
    let json = out.join(format!("{stem}.json"));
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
    write_json(&json, &kept)?;
    plot::profiles_svg(
        &out.join(format!("{stem}.svg")),
        &format!("{title}: v_x across the channel"),
        &r.profiles,
        r.case.v0,
        scene.gap,
        &exact,
    )?;
    plot::errors_svg(
        &out.join("error.svg"),
        &format!("{title}: error against time"),
        &r.samples,
        r.drift.onset_s,
        Some(r.drift.criterion.departure_tol),
    )?;
    let pos = if which == Which::Fig3 {
        "fig4.svg".to_string()
    } else {
        format!("{stem}-positions.svg")
    };
    let mut figures: Vec<(String, String)> = vec![
        (format!("{stem}.svg"), profile_caption(which, r)),
        ("error.svg".into(), ERROR_CAPTION.into()),
    ];
    if !slim {
        figures.push((pos.clone(), positions_caption(which, r)));
        figures.push(("consistency.svg".into(), CONSISTENCY_CAPTION.into()));
    }
    write_atomic(
        &out.join("index.html"),
        run_page(which, r, &figures, &format!("{stem}.json")).as_bytes(),
    )?;
    if slim {
        return Ok(());
    }
    plot::positions_svg(
        &out.join(&pos),
        // Short: one panel (a short run) is narrow.
        &format!(
            "{} {}: positions",
            r.name,
            r.case.config.scheme.name().to_uppercase()
        ),
        &r.snapshots,
        scene.width,
        scene.gap,
        false,
    )?;
    plot::consistency_svg(
        &out.join("consistency.svg"),
        &format!("{title}: consistency and disorder"),
        &r.samples,
        r.drift.onset_s,
    )?;
    Ok(())
}

/// What the paper's figure for `which` shows (Liu & Chang 2010, Sec. 4).
/// Table 1's files in `d`: `table1.json`, `table1.md` and its page.
pub fn write_table1(t: &Table1, d: &Path) -> anyhow::Result<()> {
    write_json(&d.join("table1.json"), t)?;
    write_atomic(&d.join("table1.md"), table1_markdown(t).as_bytes())?;
    write_atomic(
        &d.join("index.html"),
        basic_page(
            "table1",
            paper_says(Which::Table1),
            &table1_html(t),
            &[],
            "table1.json",
        )
        .as_bytes(),
    )?;
    Ok(())
}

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

fn profile_caption(which: Which, r: &RunReport) -> String {
    let times: Vec<String> = r.profiles.iter().map(|p| plot::fmt_sig(p.t)).collect();
    format!(
        "v_x of every fluid particle against its height (dots) and the analytic series (open circles) at t = {} s. The paper's {}",
        times.join(", "),
        paper_says(which)
    )
}

fn positions_caption(which: Which, r: &RunReport) -> String {
    let times: Vec<String> = r.snapshots.iter().map(|p| plot::fmt_sig(p.t)).collect();
    let paper = match which {
        Which::Fig3 => "The paper's Fig. 4: the lattice at 1 s, disordered at 10 and 11.5 s, when the profile leaves the analytic one.",
        _ => "The paper shows no positions for this run (compare its Fig. 4 for SPH on the lattice).",
    };
    format!(
        "Fluid (dots) and wall (squares) particles at t = {} s. {paper}",
        times.join(", ")
    )
}

const ERROR_CAPTION: &str = "The L-inf and RMS error of v_x over v0 against time, the departure from the run's own developed state (what the drift detector watches), the RMS of v_y and the spread of nearest-neighbour distances; the vertical line is the drift onset, the horizontal one the detector's tolerance. The paper has no such plot: it reads the drift off profiles at chosen times.";

const CONSISTENCY_CAPTION: &str = "Mean zeroth- and first-moment residuals of the plain SPH sums, the disorder of the distribution and, for corrected schemes, the correction's condition number, beside the L-inf error: the distribution goes before the velocity. Not in the paper, whose Sec. 3 argues this link.";

/// The figure page of one run: what the paper shows and what this run gives, the figures with
/// captions, the case's parameters, the drift criterion, the run's time, the machine and the
/// commit.
fn run_page(which: Which, r: &RunReport, figures: &[(String, String)], json: &str) -> String {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.3} %", 100.0 * v));
    let title = format!("{} ({})", which.name(), r.name);
    let mut h = format!(
        "<p><a href=\"../index.html\">all reproductions</a></p>\n<h1>{0}: {1}</h1>\n",
        esc(&title),
        esc(&crate::setup::describe(&r.case.config))
    );
    h += "<h2>The paper and this run</h2>\n<table><tr><th></th><th style=\"text-align:left\">what it shows</th></tr>\n";
    h += &format!(
        "<tr><td>Liu &amp; Chang (2010)</td><td style=\"text-align:left\">{}</td></tr>\n",
        esc(paper_says(which))
    );
    let at: Vec<String> = [0.01, 0.1, 1.0, 10.0, 30.0]
        .iter()
        .filter(|&&t| t <= r.case.t_end + 1e-9)
        .map(|&t| format!("{} at {} s", pct(error_at(r, t)), plot::fmt_sig(t)))
        .collect();
    h += &format!(
        "<tr><td>this run</td><td style=\"text-align:left\">L-inf error of v<sub>x</sub> over v0: {}. Drift: {}. Outcome: {}.</td></tr>\n</table>\n",
        at.join(", "),
        esc(&r.drift.summary),
        esc(&r.outcome.to_string())
    );
    for (f, caption) in figures {
        h += &format!(
            "<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{0}\"></a><figcaption>{1}</figcaption></figure>\n",
            esc(f),
            esc(caption)
        );
    }
    let c = &r.case;
    h += &format!(
        "<h2>The case</h2>\n<p>{} fluid and {} wall particles, dx = {:.4e} m, h = {:.4e} m, c = {:.4e} m/s, dt = {:e} s (limits: acoustic {:.3e}, viscous {:.3e}, body force {:.3e} s{}), Re = {:.3}, v0 = {:.4e} m/s, to t = {} s, sampled every {} s. Rate terms: {}.</p>\n<pre>{}</pre>\n",
        c.n_fluid,
        c.n_wall,
        c.dx,
        c.h,
        c.sound_speed,
        c.config.dt,
        c.dt_limits.acoustic,
        c.dt_limits.viscous,
        c.dt_limits.force,
        if c.dt_exceeds.is_empty() {
            String::new()
        } else {
            format!("; dt exceeds the {} limit", c.dt_exceeds.join(" and "))
        },
        c.reynolds,
        c.v0,
        plot::fmt_sig(c.t_end),
        plot::fmt_sig(c.sample_interval),
        if c.terms.is_empty() {
            "none".to_string()
        } else {
            c.terms.join(", ")
        },
        esc(&serde_json::to_string_pretty(&c.config).unwrap_or_default())
    );
    let d = &r.drift.criterion;
    h += &format!(
        "<h2>The drift criterion</h2>\n<p>The flow counts as developed from {} s; its reference state is the median profile over {}-{} s, accurate if the median L-inf error there is at most {} % of v0. A drift is a departure from that state above {} % of v0 that holds for {} s and never falls back below {} of it.</p>\n",
        plot::fmt_sig(d.developed_s),
        plot::fmt_sig(d.reference_from_s),
        plot::fmt_sig(d.reference_to_s),
        plot::fmt_sig(100.0 * d.accuracy_tol),
        plot::fmt_sig(100.0 * d.departure_tol),
        plot::fmt_sig(d.persist_s),
        plot::fmt_sig(d.return_fraction)
    );
    let m = crate::analysis::bench::Machine::current();
    h += &format!(
        "<h2>The run</h2>\n<p>{} steps in {:.1} s of wall time ({:.3e} particle-steps/s, {:.3e} pair evaluations/s, {} thread(s), {} neighbour-list builds) on {} ({} logical CPUs, {}); sphx {} at commit <code>{}</code>. Every number: <a href=\"{}\">{}</a>.</p>\n",
        r.perf.steps,
        r.perf.wall_s,
        r.perf.particle_steps_per_s,
        r.perf.pair_evals_per_s,
        r.perf.threads,
        r.perf.neighbour_builds,
        esc(&m.cpu_model),
        m.cores,
        m.simd,
        esc(&r.provenance.crate_version),
        esc(&r.provenance.git_commit),
        esc(json),
        esc(json)
    );
    super::page::shell_html(&title, &h)
}

/// A reproduction's page without a run of its own (Fig. 2, Fig. 8, Table 1): what the paper
/// shows, the body, the figures with captions, the commit and the machine.
fn basic_page(
    name: &str,
    paper: &str,
    body: &str,
    figures: &[(String, String)],
    json: &str,
) -> String {
    let p = Provenance::current();
    let m = crate::analysis::bench::Machine::current();
    let mut h = format!(
        "<p><a href=\"../index.html\">all reproductions</a></p>\n<h1>{0}</h1>\n<p>Liu &amp; Chang (2010), {1}</p>\n{2}",
        esc(name),
        esc(paper),
        body
    );
    for (f, caption) in figures {
        h += &format!(
            "<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{0}\"></a><figcaption>{1}</figcaption></figure>\n",
            esc(f),
            esc(caption)
        );
    }
    h += &format!(
        "<p>sphx {} at commit <code>{}</code>, on {} ({} logical CPUs). Every number: <a href=\"{}\">{}</a>.</p>\n",
        esc(&p.crate_version),
        esc(&p.git_commit),
        esc(&m.cpu_model),
        m.cores,
        esc(json),
        esc(json)
    );
    super::page::shell_html(name, &h)
}

/// Fig. 2's layout statistics as a table.
fn layout_table(f: &Fig2) -> String {
    let mut h = String::from("<table><tr><th>layout</th><th>fluid particles</th><th>min spacing (dx)</th><th>nearest wall (dx)</th><th>volumes (dx²)</th><th>h (dx)</th><th>smallest triangle angle</th></tr>\n");
    for l in &f.layouts {
        let s = &l.stats;
        let dx = l.config.scene.dx();
        h += &format!(
            "<tr><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}-{:.3}</td><td>{:.3}-{:.3}</td><td>{}</td></tr>\n",
            esc(&l.config.layout.name()),
            s.n_fluid,
            s.min_spacing_rel,
            s.min_wall_distance_rel,
            s.volume_min / dx.powi(2),
            s.volume_max / dx.powi(2),
            s.h_min / dx,
            s.h_max / dx,
            s.mesh_min_angle_deg
                .map_or("—".to_string(), |a| format!("{a:.1}°"))
        );
    }
    h + "</table>\n"
}

/// Table 1, the paper's values beside this reproduction's.
fn table1_html(t: &Table1) -> String {
    let mut h = String::from("<table><tr><th>t (s)</th><th>layout</th><th>v<sub>max</sub> (1e-5 m/s)</th><th>error (%)</th><th>paper v<sub>max</sub> (1e-5 m/s)</th><th>paper error (%)</th></tr>\n");
    for r in &t.rows {
        h += &format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.6}</td><td>{:.4}</td></tr>\n",
            r.t,
            r.layout,
            r.vmax.map_or("n/a".into(), |v| format!("{:.6}", v * 1e5)),
            r.error_pct.map_or("n/a".into(), |v| format!("{v:.4}")),
            r.paper_vmax * 1e5,
            r.paper_error_pct
        );
    }
    h + &format!(
        "</table>\n<p>v0 = {:.6e} m/s; error = (v<sub>max</sub> - v0) / v0.</p>\n",
        t.v0
    )
}

/// The speed-against-error study (`sphx pareto` into `out/pareto/`), if run: its front rows.
fn pareto_section(out: &Path) -> String {
    let Ok(v) = read_json::<ParetoReport>(&out.join("pareto").join("pareto.json")) else {
        return String::new();
    };
    let mut h = format!(
        "<h2>Speed against error</h2>\n<p>Every scheme at 10 x 20, 20 x 40 and 40 x 80 from three layouts, to {} s (<code>sphx pareto</code>): the runs no other run of their layout beats in both cost and error. The <a href=\"pareto/index.html\">page</a> has every run, the convergence orders and FPM's error budget.</p>\n<a href=\"pareto/index.html\"><img src=\"pareto/pareto.svg\" alt=\"Pareto plot\"></a>\n<table><tr><th>layout</th><th>scheme</th><th>nx x ny</th><th>wall s per simulated s</th><th>L-inf at the end</th></tr>\n",
        plot::fmt_sig(v.t_end)
    );
    for r in v.rows.iter().filter(|r| r.non_dominated) {
        h += &format!(
            "<tr><td>{}</td><td>{}</td><td>{} x {}</td><td>{}</td><td>{}</td></tr>\n",
            esc(r.layout.name()),
            esc(&r.scheme.name().to_uppercase()),
            r.nx,
            r.ny,
            if r.wall_s_per_sim_s.is_finite() {
                plot::fmt_sig(r.wall_s_per_sim_s)
            } else {
                "—".into()
            },
            r.linf_rel_end
                .map_or("—".into(), |e| format!("{:.3} %", 100.0 * e))
        );
    }
    h + "</table>\n"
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
    /// Drawn in `fig8.svg`, not written (particle data goes to `--vtk`).
    #[serde(skip)]
    pub snapshot: Option<Snapshot>,
}

pub fn write_fig8(r: &RunReport, out: &Path) -> anyhow::Result<()> {
    let snap = r
        .snapshots
        .iter()
        .min_by(|a, b| (a.t - FIG8_TIME).abs().total_cmp(&(b.t - FIG8_TIME).abs()))
        .cloned();
    let scene = r.case.config.scene;
    plot::positions_svg(
        &out.join("fig8.svg"),
        &format!("{} FPM: velocity vectors", r.name),
        snap.as_slice(),
        scene.width,
        scene.gap,
        true,
    )?;
    write_atomic(
        &out.join("index.html"),
        basic_page(
            "fig8",
            paper_says(Which::Fig8),
            &format!(
                "<p>{}: {}; the snapshot at t = {} s.</p>\n",
                esc(&r.name),
                esc(&crate::setup::describe(&r.case.config)),
                snap.as_ref().map_or("—".to_string(), |s| plot::fmt_sig(s.t))
            ),
            &[(
                "fig8.svg".into(),
                "Fluid particles (dots) with their velocity vectors (scaled to 1.5 wall spacings at the largest speed) and the wall particles (squares), at the snapshot nearest 15 s. The paper's Fig. 8 shows the same for its FPM run: orderly vectors parallel to the walls.".into(),
            )],
            "fig8.json",
        )
        .as_bytes(),
    )?;
    write_json(
        &out.join("fig8.json"),
        &Fig8 {
            schema_version: SCHEMA_VERSION,
            provenance: Provenance::current(),
            run: r.name.clone(),
            config: r.case.config,
            snapshot_t: snap.as_ref().map(|s| s.t),
            snapshot: snap,
        },
    )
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

pub fn write_fig2(configs: &[RunConfig], out: &Path) -> anyhow::Result<Fig2> {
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
    let captions: Vec<String> = layouts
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
    let snaps: Vec<Snapshot> = layouts.iter().map(|l| l.snapshot.clone()).collect();
    let scene = configs[0].scene;
    plot::positions_panels_svg(
        &out.join("fig2.svg"),
        "Initial layouts, wall particles as squares",
        &snaps,
        &captions,
        scene.width,
        scene.gap,
        false,
    )?;
    let fig = Fig2 {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        layouts,
    };
    write_json(&out.join("fig2.json"), &fig)?;
    write_atomic(
        &out.join("index.html"),
        basic_page(
            "fig2",
            paper_says(Which::Fig2),
            &layout_table(&fig),
            &[(
                "fig2.svg".into(),
                "The two initial distributions: (a) the lattice, (b) one particle at the centroid of each triangle of a seeded quality mesh (volume = area, h = the diameter of the circle of that area); wall particles as squares. The paper's Fig. 2 shows the same two, its mesh with 1040 triangles.".into(),
            )],
            "fig2.json",
        )
        .as_bytes(),
    )?;
    Ok(fig)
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
            f(r.vmax, 1e5, 6),
            f(r.error_pct, 1.0, 4),
            r.paper_vmax * 1e5,
            r.paper_error_pct
        );
    }
    s
}

/// Fig. 6's case run with another scheme, kernel or wall (`reports/fig6-<option>-<value>/`, as
/// `just fig6-choices` writes them), if any are in `out`: one row per run, from its JSON.
fn choices_table(out: &Path) -> String {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(out)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("fig6-"))
                        && p.join("fig6.json").is_file()
                })
                .collect()
        })
        .unwrap_or_default();
    dirs.sort();
    if dirs.is_empty() {
        return String::new();
    }
    let mut h = String::from(
        "<h2>Fig. 6's case with other schemes, kernels and walls</h2>\n<p>The lattice, the paper's EOS and density model; one choice changed per row (<code>just fig6-choices</code>). L-inf error of v_x over v0.</p>\n<table><tr><th>run</th><th>scheme</th><th>kernel</th><th>wall</th><th>at 1 s</th><th>at 10 s</th><th>at 30 s</th><th>verdict</th><th>wall time</th></tr>\n",
    );
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.3} %", 100.0 * v));
    for d in dirs {
        let Ok(r) = read_json::<RunReport>(&d.join("fig6.json")) else {
            continue;
        };
        let c = &r.case.config;
        let at = |t: f64| r.sample_near(t, 1e-9).map(|s| s.linf_rel);
        let d_name = d.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let verdict = r.drift.summary.clone();
        h += &format!(
            "<tr><td style=\"text-align:left\"><a href=\"{0}/fig6.json\">{0}</a></td><td>{1}</td><td>{2}</td><td>{3}</td><td>{4}</td><td>{5}</td><td>{6}</td><td>{7}</td><td>{8:.0} s</td></tr>\n",
            esc(d_name),
            esc(c.scheme.name()),
            esc(c.kernel.name()),
            esc(c.wall.treatment.name()),
            pct(at(1.0)),
            pct(at(10.0)),
            pct(at(30.0)),
            esc(&verdict),
            r.perf.wall_s
        );
    }
    h += "</table>\n";
    h
}

/// A plain page linking every figure, with the runs' verdicts and Table 1.
pub fn index_html(
    reports: &[RunReport],
    fig2: Option<&Fig2>,
    table: Option<&Table1>,
    out: &Path,
) -> String {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.2} %", 100.0 * v));
    let mut h = String::from(
        "<h1>Particle distribution and numerical stability in SPH: reproduction</h1>\n",
    );
    if let Some(r) = reports.first() {
        h += &format!(
            "<p>Generated by sphx {} at commit <code>{}</code>. Every figure links to the JSON it was drawn from.</p>\n",
            esc(&r.provenance.crate_version),
            esc(&r.provenance.git_commit)
        );
    }
    h += "<h2>Runs</h2>\n<table><tr><th>run</th><th>configuration</th><th>outcome</th><th>drift</th><th>L-inf error at 0.1 s</th><th>at 1 s</th><th>at the end</th><th>wall time</th></tr>\n";
    for r in reports {
        let drift = &r.drift.summary;
        h += &format!(
            "<tr><td>{}</td><td style=\"text-align:left\">{}</td><td style=\"text-align:left\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.0} s</td></tr>\n",
            esc(&r.name),
            esc(&crate::setup::describe(&r.case.config)),
            esc(&r.outcome.to_string()),
            esc(drift),
            pct(error_at(r, 0.1)),
            pct(error_at(r, 1.0)),
            pct(r.samples.last().map(|s| s.linf_rel)),
            r.perf.wall_s
        );
    }
    h += "</table>\n";
    if let Some(t) = table {
        h += "<h2>Table 1: FPM maximum velocity</h2>\n";
        h += &table1_html(t);
        h += "<p><a href=\"table1/index.html\">page</a> · <a href=\"table1/table1.json\">table1.json</a> · <a href=\"table1/table1.md\">table1.md</a></p>\n";
        h += &table1_stabilisers(out);
    }
    let figs: [(&str, &str, &[&str]); 7] = [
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
        ("table1", "", &[]),
    ];
    for (dir, title, files) in figs {
        if files.is_empty() {
            continue;
        }
        h += &format!(
            "<h2>{}</h2>\n<p><a href=\"{dir}/index.html\">page, with captions and the case</a> · <a href=\"{dir}/{dir}.json\">{dir}.json</a></p>\n",
            esc(title)
        );
        if dir == "fig2" {
            if let Some(f) = fig2 {
                for l in &f.layouts {
                    let s = &l.stats;
                    h += &format!(
                        "<p>{}: {} particles, min spacing {:.3} dx, nearest wall {:.3} dx, volumes {:.3}-{:.3} dx², h {:.3}-{:.3} dx{}</p>\n",
                        esc(&l.config.layout.name()),
                        s.n_fluid,
                        s.min_spacing_rel,
                        s.min_wall_distance_rel,
                        s.volume_min / l.config.scene.dx().powi(2),
                        s.volume_max / l.config.scene.dx().powi(2),
                        s.h_min / l.config.scene.dx(),
                        s.h_max / l.config.scene.dx(),
                        s.mesh_min_angle_deg
                            .map_or(String::new(), |a| format!(", smallest triangle angle {a:.1}°"))
                    );
                }
            }
        }
        if dir == "fig3" {
            h += &fig3_sides(reports, out);
        }
        for f in files {
            h += &format!("<a href=\"{dir}/{f}\"><img src=\"{dir}/{f}\" alt=\"{dir} {f}\"></a>\n");
        }
    }
    h += &choices_table(out);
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
    if !studies.is_empty() {
        h += "<h2>Studies</h2>\n<p>The search over the paper's open choices (<code>sphx search</code>), and the linear stability (<code>sphx spectrum</code>) of FPM from the mesh and of KGC on the lattice.</p>\n<ul>\n";
        for f in &studies {
            h += &format!("<li><a href=\"{f}\">{f}</a></li>\n");
        }
        h += "</ul>\n";
        for f in studies.iter().filter(|f| f.ends_with(".svg")) {
            h += &format!("<a href=\"{f}\"><img src=\"{f}\" alt=\"{f}\"></a>\n");
        }
    }
    h += &study_table(out);
    h += &pareto_section(out);
    super::page::shell_html("Liu & Chang (2010) reproduction", &h)
}

/// Table 1's irregular rows with stabilisers, from the member rows of the summary of the study
/// `out/studies/fpm-mesh-survival/`: per cell, v_max at 10, 20 and 30 s on mesh seed 0, and in
/// how many of the cell's meshes |v_max - v0| / v0 stays within 1 % at all three times (the
/// paper's claim for FPM on the irregular layout), with its 95 % Wilson interval.
fn table1_stabilisers(out: &Path) -> String {
    let dir = out.join("studies").join("fpm-mesh-survival");
    let Ok(summary) = read_json::<Summary>(&dir.join("summary.json")) else {
        return String::new();
    };
    let mut h = String::from("<h3>Table 1, irregular layout, with stabilisers (study <a href=\"studies/fpm-mesh-survival/index.html\">fpm-mesh-survival</a>)</h3>\n<p>v<sub>max</sub> (1e-5 m/s) and its error on mesh seed 0 (the paper's row is the cell without a stabiliser at c = 1 x Morris's estimate); the last column counts the meshes whose v<sub>max</sub> stays within 1 % of v0 at 10, 20 and 30 s.</p>\n<table><tr><th>cell</th><th>10 s</th><th>20 s</th><th>30 s</th><th>within 1 % at all three</th><th>mean wall time</th></tr>\n");
    for c in &summary.cells {
        let mut held = 0;
        let mut judged = 0;
        let mut seed0 = String::new();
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
            judged += 1;
            held += usize::from(
                at.iter()
                    .all(|v| v.is_some_and(|v| ((v - v0) / v0).abs() <= 0.01)),
            );
            if m.seed == Some(0) {
                seed0 = at
                    .iter()
                    .map(|v| {
                        format!(
                            "<td>{}</td>",
                            v.map_or("n/a".into(), |v| format!(
                                "{:.4} ({:+.2} %)",
                                v * 1e5,
                                100.0 * (v - v0) / v0
                            ))
                        )
                    })
                    .collect();
            }
        }
        let w = crate::analysis::stats::wilson(held, judged, 0.95);
        h += &format!(
            "<tr><td style=\"text-align:left\">{}</td>{}<td>{held} / {judged} [{:.0}, {:.0} %]</td><td>{:.0} s</td></tr>\n",
            esc(&c.cell),
            seed0,
            100.0 * w.low,
            100.0 * w.high,
            c.mean_wall_s
        );
    }
    h + "</table>\n"
}

/// Fig. 3 three ways: the paper's description, the literal setup's run, and the conventional
/// SPH cells of the studies (`out/studies/*/summary.json`, `nearest_fig3`) nearest the paper.
fn fig3_sides(reports: &[RunReport], out: &Path) -> String {
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.2} %", 100.0 * v));
    let mut h = String::from("<h3>The paper, the literal setup and the calibration</h3>\n<table><tr><th></th><th>setup</th><th>L-inf at 1 s</th><th>drift onset</th><th>at 30 s</th></tr>\n");
    h += "<tr><td style=\"text-align:left\">the paper (Sec. 4.1, Fig. 3)</td><td style=\"text-align:left\">conventional SPH, eq. 14, repulsive wall row; EOS, density model, c and wall offset not all stated</td><td>close to the analytic profile</td><td>departs between 1 s and 10 s, clearly by 10-11.5 s</td><td>not shown (disordered particles)</td></tr>\n";
    if let Some(r) = reports.iter().find(|r| r.name == Run::SphLattice.name()) {
        h += &format!(
            "<tr><td style=\"text-align:left\">literal (this page's Fig. 3)</td><td style=\"text-align:left\">{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&crate::setup::describe(&r.case.config)),
            pct(error_at(r, 1.0)),
            r.drift
                .onset_s
                .map_or("none".to_string(), |t| format!("{t:.1} s")),
            esc(&r.drift.summary)
        );
    }
    let mut found = false;
    for (name, v) in study_summaries(out) {
        let name = name.as_str();
        for n in v.nearest_fig3.iter().take(3) {
            found = true;
            h += &format!(
                "<tr><td style=\"text-align:left\">study <a href=\"studies/{0}/index.html\">{0}</a>, a nearest cell</td><td style=\"text-align:left\">{1}</td><td>{2} (median)</td><td>{3} (median)</td><td>paper-like in {4:.0} % of the cell's members (distance {5})</td></tr>\n",
                esc(name),
                esc(&n.cell),
                pct(n.linf_1s),
                n.median_onset
                    .map_or("not reached".to_string(), |t| format!("{} s", super::plot::fmt_sig(t))),
                100.0 * if n.paper_like.is_nan() { 0.0 } else { n.paper_like },
                if n.distance.is_finite() {
                    format!("{:.2}", n.distance)
                } else {
                    "not measured".to_string()
                }
            );
        }
    }
    h += "</table>\n";
    if !found {
        h += "<p>No calibration study in <code>studies/</code> yet (<code>sphx study experiments/fig3-calibration.toml</code>).</p>\n";
    }
    h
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
fn study_table(out: &Path) -> String {
    let mut rows = String::new();
    for (name, v) in study_summaries(out) {
        rows += &format!(
            "<tr><td style=\"text-align:left\"><a href=\"studies/{0}/index.html\">{0}</a></td><td>{1} / {2}</td><td>{3}</td><td>{4}</td><td>{5:.0} s</td><td>{6:.0}</td><td>{7:.0} %</td></tr>\n",
            esc(&name),
            v.recorded,
            v.members,
            v.cells.len(),
            v.comparisons.len(),
            v.throughput.wall_s,
            v.throughput.members_per_hour,
            100.0 * v.throughput.solver_share,
        );
    }
    if rows.is_empty() {
        return rows;
    }
    format!("<h2>Study files</h2>\n<p>Ensembles run with <code>sphx study experiments/&lt;name&gt;.toml</code>; each page gives the verdict fractions with Wilson intervals, the onset survival curves, the log-rank comparisons and every member's record.</p>\n<table><tr><th>study</th><th>members recorded</th><th>cells</th><th>comparisons</th><th>wall time</th><th>members per hour</th><th>time in the solver</th></tr>\n{rows}</table>\n")
}
