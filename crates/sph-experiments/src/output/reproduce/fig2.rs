//! Fig. 2: the paper's two initial distributions, the lattice and the mesh centroids (Liu &
//! Chang 2010, Sec. 4): their figure, their statistics and the page.

use super::{basic_page, Reproduction};
use crate::analysis::figures::fig2_layouts;
use crate::output::plot;
use crate::records::{write_atomic, write_json, Fig2};
use maud::{html, Markup};
use sph_core::diagnostics::Snapshot;
use sph_core::RunConfig;
use std::path::Path;

/// Fig. 2's record, figure and page: the layouts of `configs` (lattice, then mesh), built
/// again (they take no time step).
pub fn write(e: &Reproduction, configs: &[RunConfig], out: &Path) -> anyhow::Result<()> {
    let fig = fig2_layouts(configs)?;
    write_json(&out.join(e.record), &fig)?;
    draw(e, &fig, out)
}

/// Fig. 2's figure and page (not its JSON).
pub fn draw(e: &Reproduction, fig: &Fig2, out: &Path) -> anyhow::Result<()> {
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
            e,
            html! { (answer(fig)) },
            layout_table(fig),
            &[(
                "fig2.svg".into(),
                "The two initial distributions: (a) the lattice, (b) one particle at the centroid of each triangle of a seeded quality mesh (volume = area, h = the diameter of the circle of that area); wall particles as squares. The paper's Fig. 2 shows the same two, its mesh with 1040 triangles.".into(),
            )],
        )
        .as_bytes(),
    )?;
    Ok(())
}

/// Fig. 2's answer: each layout's particle count, closest spacing and spread of volumes.
fn answer(f: &Fig2) -> String {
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
