//! Velocity profiles against height, after the paper's Fig. 3, and their v_x axis.

use super::{
    canvas, caption, colour, finish, finite_pairs, fmt_sig, legend_text, tick_labels, titled,
    Extent, Pt, FONT, LABEL_SIZE, LIGHT_LINES, TITLE_SIZE,
};
use anyhow::Result;
use plotters::prelude::*;
use sph_core::diagnostics::Profile;
use std::path::Path;

/// The v_x axis of a profile figure, from the analytic profiles at the figure's times: their
/// range (with 0 and at least v0 in it) widened by 15 % of its span above and 5 % below, and
/// taken further to every simulated value within one span of it. A transient's outliers beyond
/// that (the literal setup's early zig-zag, ten times v0) would squash the profiles a figure is
/// about into a strip; they are drawn at the edge instead, and counted.
pub fn profile_axis(
    profiles: &[Profile],
    v0: f64,
    gap: f64,
    exact: &dyn Fn(f64, f64) -> f64,
) -> (f64, f64) {
    let mut ana = Extent::EMPTY;
    ana.add(0.0);
    if v0.is_finite() && v0 > 0.0 {
        ana.add(v0);
    }
    for p in profiles {
        for k in 0..=PROFILE_EXACT_POINTS {
            ana.add(exact(gap * k as f64 / PROFILE_EXACT_POINTS as f64, p.t));
        }
    }
    let (lo, hi) = ana.range(0.0, (0.0, 1.0));
    let span = hi - lo;
    let mut all = Extent::EMPTY;
    all.add(lo - 0.05 * span);
    all.add(hi + 0.15 * span);
    for p in profiles {
        for &v in &p.vx {
            if v >= lo - span && v <= hi + span {
                all.add(v);
            }
        }
    }
    let (a, b) = all.range(0.0, (0.0, 1.0));
    // A margin beyond the widest point kept, so that no dot sits on the frame.
    let m = 0.02 * (b - a);
    (
        a - if all.lo < lo - 0.05 * span { m } else { 0.0 },
        b + if all.hi > hi + 0.15 * span { m } else { 0.0 },
    )
}

/// How many finite simulated values of `profiles` lie outside `axis` (drawn at its edge).
pub fn profile_points_beyond(profiles: &[Profile], axis: (f64, f64)) -> usize {
    profiles
        .iter()
        .flat_map(|p| p.y.iter().zip(&p.vx))
        .filter(|(y, v)| y.is_finite() && v.is_finite() && (**v < axis.0 || **v > axis.1))
        .count()
}

/// Analytic points per profile (`PROFILE_EXACT_POINTS + 1` across the gap).
const PROFILE_EXACT_POINTS: usize = 20;

/// v_x against height at each profile time, after the paper's Fig. 3: the particles (filled
/// dots) and the analytic series (open circles of the same colour), one colour per time. The
/// v_x axis is [`profile_axis`]; values beyond it are drawn at its edge as triangles (pointing
/// the way they went) and counted in the title. The legend sits beside the plot, off the data.
pub fn profiles_svg(
    path: &Path,
    title: &str,
    profiles: &[Profile],
    v0: f64,
    gap: f64,
    exact: &dyn Fn(f64, f64) -> f64,
) -> Result<()> {
    let sim: Vec<Vec<Pt>> = profiles.iter().map(|p| finite_pairs(&p.y, &p.vx)).collect();
    let analytic: Vec<Vec<Pt>> = profiles
        .iter()
        .map(|p| {
            let ys: Vec<f64> = (0..=PROFILE_EXACT_POINTS)
                .map(|k| gap * k as f64 / PROFILE_EXACT_POINTS as f64)
                .collect();
            let vs: Vec<f64> = ys.iter().map(|&y| exact(y, p.t)).collect();
            finite_pairs(&ys, &vs)
        })
        .collect();

    let mut ys = Extent::EMPTY;
    ys.add(0.0);
    ys.add(gap);
    for &(y, _) in sim.iter().chain(&analytic).flatten() {
        ys.add(y);
    }
    let (x0, x1) = ys.range(0.02, (0.0, 1.0));
    let (y0, y1) = profile_axis(profiles, v0, gap, exact);
    let beyond = profile_points_beyond(profiles, (y0, y1));

    let labels: Vec<String> = profiles
        .iter()
        .map(|p| format!("t = {} s", fmt_sig(p.t)))
        .collect();
    let mut missing: Vec<String> = labels
        .iter()
        .zip(&sim)
        .filter(|(_, pts)| pts.is_empty())
        .map(|(l, _)| l.clone())
        .collect();
    if profiles.is_empty() {
        missing.push("no profiles".to_owned());
    }
    // The count of values beyond the axis is the page's caption's (a title that long is
    // cut off at the figure's edges); the key names the triangles.
    let title = caption(title, &missing);

    const LEGEND_W: u32 = 150;
    let root = canvas(path, (900, 620))?;
    let root = titled(&root, &title, TITLE_SIZE)?;
    let (plot_area, legend_area) = root.split_horizontally(900 - LEGEND_W);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (xf, yf) = (tick_labels(x0, x1), tick_labels(y0, y1));
    chart
        .configure_mesh()
        .x_desc("y (m)")
        .y_desc("v_x (m/s)")
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style((FONT, LABEL_SIZE))
        .light_line_style(BLACK.mix(0.04))
        .max_light_lines(LIGHT_LINES)
        .draw()?;

    for i in 0..profiles.len() {
        let c = colour(i);
        // One marker per pixel and series: the particles of a lattice row (and the analytic
        // values at their heights) land on the same pixel, and a second marker there would be
        // invisible.
        let mut seen = std::collections::HashSet::new();
        let (inside, outside): (Vec<Pt>, Vec<Pt>) =
            sim[i].iter().copied().partition(|p| p.1 >= y0 && p.1 <= y1);
        let dots: Vec<Pt> = inside
            .into_iter()
            .filter(|p| seen.insert(chart.backend_coord(p)))
            .collect();
        seen.clear();
        let edges: Vec<(Pt, bool)> = outside
            .into_iter()
            .map(|(y, v)| ((y, if v > y1 { y1 } else { y0 }), v > y1))
            .filter(|(p, _)| seen.insert(chart.backend_coord(p)))
            .collect();
        seen.clear();
        let rings: Vec<Pt> = analytic[i]
            .iter()
            .copied()
            .filter(|p| seen.insert(chart.backend_coord(p)))
            .collect();
        chart.draw_series(dots.into_iter().map(|p| Circle::new(p, 2, c.filled())))?;
        chart.draw_series(edges.into_iter().map(|(p, up)| {
            let tip = if up { -7 } else { 7 };
            EmptyElement::at(p) + Polygon::new(vec![(-5, 0), (5, 0), (0, tip)], c.filled())
        }))?;
        chart.draw_series(
            rings
                .into_iter()
                .map(|p| Circle::new(p, 5, c.stroke_width(1))),
        )?;
    }
    // The legend: each time's colour with its dot and ring, then what the shapes mean.
    let row = 24;
    for (i, label) in labels.iter().enumerate() {
        let y = 30 + row * i as i32;
        let c = colour(i);
        legend_area.draw(&Circle::new((12, y), 3, c.filled()))?;
        legend_area.draw(&Circle::new((26, y), 5, c.stroke_width(1)))?;
        legend_area.draw(&Text::new(label.as_str(), (40, y), legend_text()))?;
    }
    if !profiles.is_empty() {
        let y = 30 + row * profiles.len() as i32 + row / 2;
        let keys = [
            "filled: particles",
            "open: analytic",
            "triangle: beyond the axis",
        ];
        for (k, key) in keys.iter().take(if beyond > 0 { 3 } else { 2 }).enumerate() {
            legend_area.draw(&Text::new(*key, (6, y + row * k as i32), legend_text()))?;
        }
    }
    drop(chart);
    drop(plot_area);
    drop(legend_area);
    finish(root, path)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{exact, read_svg, GAP, V0};
    use super::*;

    fn profile(t: f64) -> Profile {
        let y: Vec<f64> = (0..40).map(|k| (k as f64 + 0.5) * GAP / 40.0).collect();
        let vx_exact: Vec<f64> = y.iter().map(|&y| exact(y, t)).collect();
        // Particles at the same height scatter a little.
        let vx = vx_exact
            .iter()
            .enumerate()
            .map(|(k, v)| v * (1.0 + 0.02 * (k as f64).sin()))
            .collect();
        Profile { t, y, vx, vx_exact }
    }

    #[test]
    fn profiles_plot() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("profiles.svg");
        let mut bad = profile(0.5);
        bad.vx[3] = f64::NAN;
        bad.y[5] = f64::INFINITY;
        let mut nan = profile(2.0);
        nan.vx.iter_mut().for_each(|v| *v = f64::NAN);
        let profiles = [profile(0.01), bad, profile(1.0), nan];
        profiles_svg(&path, "Poiseuille profiles", &profiles, V0, GAP, &exact).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("Poiseuille profiles"));
        assert!(s.contains("t = 0.01 s"));
        assert!(s.contains("no finite data: t = 2 s"));
        assert!(s.contains("v_x (m/s)"));
    }

    #[test]
    fn profiles_plot_drifting_and_empty() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("drift.svg");
        let mut p = profile(1.0);
        p.vx.iter_mut().for_each(|v| *v *= 40.0);
        profiles_svg(&path, "drift", &[p], V0, GAP, &exact).unwrap();
        assert!(read_svg(&path).contains("drift"));
        let path = dir.path().join("empty.svg");
        profiles_svg(&path, "empty", &[], f64::NAN, GAP, &|_, _| f64::NAN).unwrap();
        assert!(read_svg(&path).contains("no profiles"));
    }

    #[test]
    fn profile_axis_keeps_the_profiles_and_counts_a_transient_outlier() {
        let steady = profile(1.0);
        let axis = profile_axis(std::slice::from_ref(&steady), V0, GAP, &exact);
        assert!(
            axis.0 <= 0.0 && axis.1 >= V0 && axis.1 < 1.3 * V0,
            "{axis:?}"
        );
        assert_eq!(
            profile_points_beyond(std::slice::from_ref(&steady), axis),
            0
        );
        // One particle ten times v0 (the literal setup's early zig-zag): left at the edge.
        let mut wild = profile(0.1);
        wild.vx[2] = 10.0 * V0;
        let both = [wild.clone(), steady];
        let axis = profile_axis(&both, V0, GAP, &exact);
        assert!(axis.1 < 1.3 * V0, "{axis:?}");
        assert_eq!(profile_points_beyond(&both, axis), 1);
        // Within one span of the analytic range, a value widens the axis instead.
        wild.vx[2] = 1.6 * V0;
        let axis = profile_axis(&[wild.clone()], V0, GAP, &exact);
        assert!(axis.1 > 1.6 * V0, "{axis:?}");
        assert_eq!(profile_points_beyond(&[wild], axis), 0);
    }
}
