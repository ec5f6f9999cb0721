//! Fig. 8: FPM's particles and velocity vectors from the mesh at 15 s (Liu & Chang 2010,
//! Sec. 4.2): its figure, drawn with the snapshot, and its page, drawn from its record.

use super::{basic_page, Reproduction};
use crate::analysis::figures::{fig8_of, parallel};
use crate::analysis::finding;
use crate::output::plot;
use crate::records::{write_atomic, write_json, Fig8, RunReport};
use crate::setup::paper::FIG8_TIME;
use maud::html;
use std::path::Path;

/// Fig. 8's answer: the snapshot's time, or how the run was lost before 15 s, and how far its
/// velocities are from parallel to the walls (the largest |v_y| against the largest |v_x|).
fn answer(r: &RunReport, f: &Fig8) -> String {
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
        if parallel(f) == Some(true) {
            "so the vectors are parallel to the walls"
        } else {
            "so the vectors are not parallel to the walls"
        }
    )
}

/// Fig. 8's record, figure and page from the run `r` (FPM from the mesh) with its snapshots.
pub fn write(e: &Reproduction, r: &RunReport, out: &Path) -> anyhow::Result<()> {
    let f = fig8_of(r);
    let scene = r.case.config.scene;
    plot::positions_svg(
        &out.join("fig8.svg"),
        &format!("{} FPM: velocity vectors", r.name),
        f.snapshot.as_slice(),
        scene.width,
        scene.gap,
        true,
    )?;
    write_json(&out.join(e.record), &f)?;
    draw_page(e, r, &f, out)
}

/// Fig. 8's page from its record `f` and its run's `r` (the figure is drawn with the record).
pub fn draw_page(e: &Reproduction, r: &RunReport, f: &Fig8, out: &Path) -> anyhow::Result<()> {
    write_atomic(
        &out.join("index.html"),
        basic_page(
            e,
            html! { (answer(r, f)) },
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
        )
        .as_bytes(),
    )?;
    Ok(())
}
