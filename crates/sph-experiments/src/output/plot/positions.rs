//! Particle positions, with optional velocity vectors, after the paper's Figs. 2, 4 and 8.

use super::{
    canvas, caption, colour, finish, finite_pairs, fmt_sig, legend_text, tick_labels, titled,
    Extent, Pt, CAPTION_SIZE, FONT, LABEL_SIZE, NEUTRAL, TITLE_SIZE,
};
use anyhow::Result;
use plotters::prelude::*;
use sph_core::diagnostics::Snapshot;
use std::path::Path;

/// Particle positions, one panel per snapshot in a row, after the paper's Fig. 4 (and Fig. 8
/// with `arrows`).
///
/// Each panel shows x in `[0, width]` and y over `[0, gap]` widened to take in every wall
/// particle, at the physical aspect ratio (equal metres per pixel on both axes). Fluid
/// particles are filled circles, wall particles open squares in another colour; the panel
/// caption is "t = … s". With `arrows`, every fluid particle also carries its velocity
/// (vx, vy) as a short arrow; one scale serves all panels, the largest speed drawn 1.5
/// particle spacings (spacing taken as width/20) long, and the caption states it.
pub fn positions_svg(
    path: &Path,
    title: &str,
    snaps: &[Snapshot],
    width: f64,
    gap: f64,
    arrows: bool,
) -> Result<()> {
    let captions: Vec<String> = snaps
        .iter()
        .map(|s| format!("t = {} s", fmt_sig(s.t)))
        .collect();
    positions_panels_svg(path, title, snaps, &captions, width, gap, arrows)
}

/// [`positions_svg`] with a caption of one's own per panel (Fig. 2: the two layouts).
pub fn positions_panels_svg(
    path: &Path,
    title: &str,
    snaps: &[Snapshot],
    captions: &[String],
    width: f64,
    gap: f64,
    arrows: bool,
) -> Result<()> {
    const PLOT_H: u32 = 560;
    const MARGIN: u32 = 10;
    const X_LAB: u32 = 40;
    const Y_LAB: u32 = 75;
    const PANEL_CAP: u32 = 30;
    const TITLE_H: u32 = 40;
    const LEGEND_H: u32 = 30;

    let spacing = if width.is_finite() && width > 0.0 {
        width / 20.0
    } else {
        1.0
    };
    let vmax = snaps
        .iter()
        .flat_map(|s| s.vx.iter().zip(&s.vy))
        .map(|(vx, vy)| vx.hypot(*vy))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let scale = if arrows && vmax > 0.0 {
        1.5 * spacing / vmax
    } else {
        0.0
    };
    // Each fluid particle with its velocity vector (already scaled to metres).
    let fluid: Vec<Vec<(Pt, Pt)>> = snaps
        .iter()
        .map(|s| {
            s.x.iter()
                .zip(&s.y)
                .enumerate()
                .filter(|(_, (x, y))| x.is_finite() && y.is_finite())
                .map(|(i, (&x, &y))| {
                    let v = (s.vx.get(i), s.vy.get(i));
                    let (dx, dy) = match v {
                        (Some(vx), Some(vy)) if vx.is_finite() && vy.is_finite() => {
                            (scale * vx, scale * vy)
                        }
                        _ => (0.0, 0.0),
                    };
                    ((x, y), (dx, dy))
                })
                .collect()
        })
        .collect();
    let walls: Vec<Vec<Pt>> = snaps
        .iter()
        .map(|s| finite_pairs(&s.wall_x, &s.wall_y))
        .collect();

    let (mut xs, mut ys) = (Extent::EMPTY, Extent::EMPTY);
    for (x, y) in [(0.0, 0.0), (width, gap)] {
        xs.add(x);
        ys.add(y);
    }
    for &((x, y), (dx, dy)) in fluid.iter().flatten() {
        xs.add(x);
        xs.add(x + dx);
        ys.add(y);
        ys.add(y + dy);
    }
    for &(x, y) in walls.iter().flatten() {
        xs.add(x);
        ys.add(y);
    }
    let xr = xs.range(0.0, (0.0, 1.0));
    let yr = ys.range(0.0, (0.0, 2.0));
    let (xr, yr) = (
        (xr.0 - 0.5 * spacing, xr.1 + 0.5 * spacing),
        (yr.0 - 0.5 * spacing, yr.1 + 0.5 * spacing),
    );

    let mut missing: Vec<String> = snaps
        .iter()
        .zip(&fluid)
        .filter(|(_, f)| f.is_empty())
        .map(|(s, _)| format!("t = {} s", fmt_sig(s.t)))
        .collect();
    if snaps.is_empty() {
        missing.push("no snapshots".to_owned());
    }

    let aspect = (xr.1 - xr.0) / (yr.1 - yr.0);
    let plot_w = (PLOT_H as f64 * aspect).round().clamp(80.0, 2000.0) as u32;
    let panel_w = plot_w + Y_LAB + 2 * MARGIN;
    let panel_h = PLOT_H + X_LAB + PANEL_CAP + 2 * MARGIN;
    let n = snaps.len().max(1);
    let size = ((n as u32 * panel_w).max(420), TITLE_H + panel_h + LEGEND_H);

    let root = canvas(path, size)?;
    let body = titled(&root, &caption(title, &missing), TITLE_SIZE)?;
    let (body, strip) = body.split_vertically(body.dim_in_pixel().1.saturating_sub(LEGEND_H));
    let fluid_colour = colour(0);
    let wall_colour = colour(1);
    for (k, ((fl, wl), panel)) in fluid
        .iter()
        .zip(&walls)
        .zip(body.split_evenly((1, n)))
        .enumerate()
    {
        let cap = captions.get(k).map_or("", |c| c.as_str());
        let area = panel
            .margin(MARGIN, MARGIN, MARGIN, MARGIN)
            .titled(cap, (FONT, CAPTION_SIZE))?;
        // Widen one range so that metres per pixel are the same on both axes.
        let (w, h) = area.dim_in_pixel();
        let pw = w.saturating_sub(Y_LAB).max(1) as f64;
        let ph = h.saturating_sub(X_LAB).max(1) as f64;
        let px_per_m = (pw / (xr.1 - xr.0)).min(ph / (yr.1 - yr.0));
        let widen = |(lo, hi): (f64, f64), pixels: f64| {
            let (mid, half) = (0.5 * (lo + hi), 0.5 * pixels / px_per_m);
            (mid - half, mid + half)
        };
        let (cx, cy) = (widen(xr, pw), widen(yr, ph));
        let mut chart = ChartBuilder::on(&area)
            .x_label_area_size(X_LAB)
            .y_label_area_size(Y_LAB)
            .build_cartesian_2d(cx.0..cx.1, cy.0..cy.1)?;
        let (xf, yf) = (tick_labels(cx.0, cx.1), tick_labels(cy.0, cy.1));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(3)
            .y_labels(8)
            .x_desc("x (m)")
            .y_desc("y (m)")
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style((FONT, LABEL_SIZE))
            .draw()?;

        // Dots about 0.6 spacings across; smaller under arrows so these stay visible.
        let r_max = if arrows { 3.0 } else { 5.0 };
        let r = (0.3 * spacing * px_per_m).clamp(1.0, r_max).round() as i32;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(0.0, 0.0), (width, gap)],
            NEUTRAL.mix(0.6).stroke_width(1),
        )))?;
        chart.draw_series(wl.iter().map(|&p| {
            EmptyElement::at(p) + Rectangle::new([(-r, -r), (r, r)], wall_colour.stroke_width(1))
        }))?;
        chart.draw_series(
            fl.iter()
                .map(|&(p, _)| Circle::new(p, r, fluid_colour.filled())),
        )?;
        if arrows {
            chart.draw_series(
                fl.iter()
                    .filter_map(|&(p, d)| arrow(p, d))
                    .flatten()
                    .map(|pts| PathElement::new(pts, BLACK.stroke_width(1))),
            )?;
        }
    }

    // Shared legend below the panels.
    let text = legend_text();
    let y = (LEGEND_H / 2) as i32;
    let mut x = (MARGIN + Y_LAB) as i32;
    strip.draw(&Circle::new((x, y), 4, fluid_colour.filled()))?;
    strip.draw(&Text::new("fluid", (x + 10, y), text.clone()))?;
    x += 80;
    strip.draw(&Rectangle::new(
        [(x - 4, y - 4), (x + 4, y + 4)],
        wall_colour.stroke_width(1),
    ))?;
    strip.draw(&Text::new("wall", (x + 10, y), text.clone()))?;
    if arrows {
        x += 80;
        strip.draw(&PathElement::new(
            vec![(x - 4, y), (x + 16, y)],
            BLACK.stroke_width(1),
        ))?;
        strip.draw(&PathElement::new(
            vec![(x + 11, y - 3), (x + 16, y), (x + 11, y + 3)],
            BLACK.stroke_width(1),
        ))?;
        let note = if vmax > 0.0 {
            format!(
                "velocity (longest = {} m/s, drawn 1.5 spacings)",
                fmt_sig(vmax)
            )
        } else {
            "velocity (all zero)".to_owned()
        };
        strip.draw(&Text::new(note, (x + 24, y), text))?;
    }
    finish(root, path)
}

/// The shaft and head of an arrow from `p` along `d` (data coordinates at equal scale on both
/// axes), or `None` for a zero vector.
fn arrow(p: Pt, d: Pt) -> Option<[Vec<Pt>; 2]> {
    let len = d.0.hypot(d.1);
    if len == 0.0 || !len.is_finite() {
        return None;
    }
    let tip = (p.0 + d.0, p.1 + d.1);
    let (ux, uy) = (-d.0 / len, -d.1 / len);
    let head = 0.3 * len;
    let (s, c) = 25f64.to_radians().sin_cos();
    let barb = |s: f64| {
        (
            tip.0 + head * (c * ux - s * uy),
            tip.1 + head * (s * ux + c * uy),
        )
    };
    Some([vec![p, tip], vec![barb(s), tip, barb(-s)]])
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{exact, read_svg, GAP, V0, WIDTH};
    use super::*;

    fn snapshot(t: f64) -> Snapshot {
        let dx = WIDTH / 20.0;
        let mut s = Snapshot {
            t,
            x: vec![],
            y: vec![],
            vx: vec![],
            vy: vec![],
            wall_x: vec![],
            wall_y: vec![],
        };
        for i in 0..20 {
            let x = (i as f64 + 0.5) * dx;
            for j in 0..40 {
                let y = (j as f64 + 0.5) * dx;
                s.x.push(x);
                s.y.push(y);
                s.vx.push(exact(y, t));
                s.vy.push(0.05 * V0 * (i as f64).cos());
            }
            for j in 1..=3 {
                s.wall_x.push(x);
                s.wall_y.push(-(j as f64 - 0.5) * dx);
                s.wall_x.push(x);
                s.wall_y.push(GAP + (j as f64 - 0.5) * dx);
            }
        }
        s
    }

    #[test]
    fn positions_plot() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("positions.svg");
        let mut bad = snapshot(5.0);
        bad.x[0] = f64::NAN;
        bad.vx[7] = f64::INFINITY;
        let snaps = [snapshot(1.0), bad];
        positions_svg(&path, "Particle positions", &snaps, WIDTH, GAP, false).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("Particle positions"));
        assert!(s.contains("t = 1 s"));
        assert!(s.contains("wall"));

        let path = dir.path().join("arrows.svg");
        positions_svg(&path, "Velocity vectors", &snaps, WIDTH, GAP, true).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("Velocity vectors"));
        assert!(s.contains("velocity (longest"));
    }

    #[test]
    fn positions_plot_all_nan_and_empty() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nan.svg");
        let mut s = snapshot(1.0);
        s.x.iter_mut().for_each(|v| *v = f64::NAN);
        s.vx.iter_mut().for_each(|v| *v = f64::NAN);
        positions_svg(&path, "blown up", &[s], WIDTH, GAP, true).unwrap();
        assert!(read_svg(&path).contains("no finite data: t = 1 s"));
        let path = dir.path().join("empty.svg");
        positions_svg(&path, "none", &[], WIDTH, GAP, true).unwrap();
        assert!(read_svg(&path).contains("no snapshots"));
    }
}
