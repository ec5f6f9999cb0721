//! The page of a single run of any scene (`sphx run`): its finding against the scene's exact
//! solution, its figures, the case, the drift criterion and the run's cost.

use super::page::{finding, shell};
use super::plot;
use crate::analysis::finding as words;
use crate::analysis::scene::{vortex, Vortex};
use crate::records::report::{write_atomic, RunReport};
use maud::{html, Markup};
use std::path::Path;

/// The record's file name in a run's folder.
pub const RECORD: &str = "run.json";

/// The question a run of this scene answers.
fn asked(r: &RunReport) -> String {
    let scene = r.case.config.scene;
    let what = crate::setup::describe(&r.case.config);
    if scene.decays() {
        format!(
            "Does {what} keep the Taylor-Green vortex to t = {} s: its peak speed decaying at the exact rate -8 pi^2 nu / L^2, its velocity field the exact one?",
            plot::fmt_sig(r.case.t_end)
        )
    } else {
        format!(
            "Does {what} reach and keep the scene's analytic profile to t = {} s?",
            plot::fmt_sig(r.case.t_end)
        )
    }
}

/// The vortex's figures in words.
pub fn vortex_brief(v: &Vortex) -> String {
    format!(
        "ln v_max falls at a fitted {:.4} 1/s over {}-{} s, against the exact {:.4} 1/s ({:+.1} %); the L1 error of the speed is {:.2} % at {}",
        -v.fitted_decay,
        plot::fmt_sig(v.fit_from_s),
        plot::fmt_sig(v.fit_to_s),
        -v.exact_decay,
        100.0 * v.decay_error(),
        100.0 * v.l1_speed_end,
        words::secs(v.end_s)
    )
}

fn found(r: &RunReport) -> Markup {
    match vortex(r) {
        Some(v) => html! {
            "The run " (words::ended(r)) "; " (vortex_brief(&v)) ". Drift: " (r.drift.summary) "."
        },
        None => {
            let brief = words::run_brief(r);
            let mut c = brief.chars();
            let first = c.next().map(|f| f.to_uppercase().collect::<String>());
            html! { (first.unwrap_or_default()) (c.as_str()) "." }
        }
    }
}

const VORTEX_DECAY_CAPTION: &str = "The largest particle speed against time (log scale), beside the exact amplitude U e^(bt), b = -8 pi^2 nu / L^2: a straight line of the exact slope is the viscous decay; a scheme's dissipation bends it down, noise lifts it.";
const VORTEX_ERROR_CAPTION: &str = "The L1 error of the speed (mean | |v| - |v_exact| | over mean |v_exact|), and the L-inf and RMS errors of the velocity vector over the current amplitude U e^(bt), against time (log scale).";
const PARALLEL_ERROR_CAPTION: &str = "The L-inf and RMS errors of v_x over v0, the departure from the developed state the drift detector watches (with its tolerance dotted), RMS v_y and the spread of nearest-neighbour distances, against time (log scale).";

/// Draw a run's figures and `index.html` into `out` from its record `r` as written. A slim
/// record (no profiles) has its profiles figure drawn from `run`, the run itself, when given;
/// from the record alone (`sphx render`) that figure is left as the run drew it.
pub fn draw(r: &RunReport, run: Option<&RunReport>, out: &Path) -> anyhow::Result<()> {
    let scene = r.case.config.scene;
    let title = format!("{} {}", r.name, r.case.config.scheme.name().to_uppercase());
    let mut figures: Vec<(&str, String)> = Vec::new();
    if scene.decays() {
        let lost = r.drift.divergence.as_ref().map_or(f64::INFINITY, |d| d.t);
        let healthy = || r.samples.iter().filter(move |s| s.t < lost);
        let series = vec![
            (
                "largest speed".to_string(),
                healthy().map(|s| (s.t, s.vmax)).collect(),
            ),
            (
                "exact amplitude U e^(bt)".to_string(),
                r.samples
                    .iter()
                    .map(|s| (s.t, scene.amplitude(s.t)))
                    .collect(),
            ),
        ];
        plot::runs_svg(
            &out.join("decay.svg"),
            &format!("{title}: decay of the peak speed"),
            "speed (m/s)",
            &series,
        )?;
        figures.push(("decay.svg", VORTEX_DECAY_CAPTION.into()));
        let errors = vec![
            (
                "L1 error of the speed".to_string(),
                healthy()
                    .map(|s| (s.t, s.l1_speed.unwrap_or(f64::NAN)))
                    .collect(),
            ),
            (
                "L∞ error / U e^(bt)".to_string(),
                healthy().map(|s| (s.t, s.linf_rel)).collect(),
            ),
            (
                "RMS error / U e^(bt)".to_string(),
                healthy().map(|s| (s.t, s.rms_rel)).collect(),
            ),
        ];
        plot::runs_svg(
            &out.join("error.svg"),
            &format!("{title}: error against time"),
            "relative error",
            &errors,
        )?;
        figures.push(("error.svg", VORTEX_ERROR_CAPTION.into()));
    } else {
        let exact = move |y: f64, t: f64| scene.vx(y, t);
        let profiles = [Some(r), run]
            .into_iter()
            .flatten()
            .find(|x| !x.profiles.is_empty());
        if let Some(p) = profiles {
            plot::profiles_svg(
                &out.join("profiles.svg"),
                &format!("{title}: v_x across the box"),
                &p.profiles,
                r.case.v0,
                scene.gap,
                &exact,
            )?;
        }
        figures.push((
            "profiles.svg",
            "v_x of every particle against height (filled) and the analytic solution (open), at each profile time.".into(),
        ));
        plot::errors_svg(
            &out.join("error.svg"),
            &format!("{title}: error against time"),
            &r.samples,
            r.drift.shown_onset_s(),
            Some(r.drift.criterion.departure_tol),
        )?;
        figures.push(("error.svg", PARALLEL_ERROR_CAPTION.into()));
    }
    write_atomic(&out.join("index.html"), page(r, &figures).as_bytes())?;
    Ok(())
}

fn page(r: &RunReport, figures: &[(&str, String)]) -> String {
    let c = &r.case;
    let title = format!("{} ({})", r.name, c.config.scene.kind.name());
    let machine = r.perf.machine.as_ref().map_or_else(
        || "a machine its record does not name".to_string(),
        |m| format!("{} ({} logical CPUs, {})", m.cpu_model, m.cores, m.simd),
    );
    let body = html! {
        p { a href="../../index.html" { "all results" } }
        h1 { "One run: " (crate::setup::describe(&c.config)) }
        (finding(&asked(r), found(r)))
        @for (f, caption) in figures {
            figure {
                img src=(f) alt=(caption);
                figcaption { (caption) }
            }
        }
        h2 { "The case" }
        p {
            (c.n_fluid) " fluid particles" @if c.n_wall > 0 { " and " (c.n_wall) " wall particles" }
            ", dx = " (format!("{:.4e}", c.dx)) " m, h = " (format!("{:.4e}", c.h))
            " m, c = " (format!("{:.4e}", c.sound_speed)) " m/s, dt = "
            (format!("{:e}", c.config.dt)) " s, Re = " (format!("{:.3}", c.reynolds))
            ", v0 = " (format!("{:.4e}", c.v0)) " m/s, to t = " (plot::fmt_sig(c.t_end))
            " s, sampled every " (plot::fmt_sig(c.sample_interval)) " s."
        }
        pre { (serde_json::to_string_pretty(&c.config).unwrap_or_default()) }
        h2 { "The drift criterion" }
        p { (r.drift.criterion_text) "." }
        h2 { "The run" }
        p {
            (r.perf.steps) " steps in " (format!("{:.1}", r.perf.wall_s)) " s of wall time ("
            (format!("{:.3e}", r.perf.particle_steps_per_s)) " particle-steps/s, "
            (r.perf.threads) " thread(s), " (r.perf.neighbour_builds)
            " neighbour-list builds) on " (machine) "; sphx " (r.provenance.crate_version)
            " at commit " code { (r.provenance.git_commit) } ". "
            (super::page::drawn_by(&r.provenance, "its record"))
            "Every number: " a href=(RECORD) { (RECORD) } "."
        }
    };
    shell(&title, body)
}

/// The reference runs of the scenes beyond the paper's channel (`reports/scenes/<name>/`,
/// written by `sphx run`), one row each with its finding; nothing when there are none.
pub fn scenes_section(out: &Path) -> Markup {
    let mut dirs: Vec<std::path::PathBuf> = std::fs::read_dir(out.join("scenes"))
        .map(|e| e.filter_map(|e| e.ok()).map(|e| e.path()).collect())
        .unwrap_or_default();
    dirs.sort();
    let runs: Vec<(String, RunReport)> = dirs
        .into_iter()
        .filter_map(|d| {
            let r = crate::records::read::read_json::<RunReport>(&d.join(RECORD)).ok()?;
            Some((d.file_name()?.to_str()?.to_string(), r))
        })
        .collect();
    if runs.is_empty() {
        return html! {};
    }
    html! {
        h2 { "Scenes beyond the channel" }
        p {
            "One reference run per scene, written with " code { "sphx run --scene <name>" }
            ", its error against the scene's exact solution."
        }
        table {
            tr { th { "scene" } th.l { "case" } th.l { "found" } th { "wall time" } }
            @for (name, r) in &runs {
                tr {
                    td.l { a href=(format!("scenes/{name}/index.html")) { (name) } }
                    td.l { (crate::setup::describe(&r.case.config)) }
                    td.l { (found(r)) }
                    td { (format!("{:.0} s", r.perf.wall_s)) }
                }
            }
        }
    }
}
