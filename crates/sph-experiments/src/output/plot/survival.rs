//! A study's onset survival curves and its error bands.

use super::{
    canvas, caption, colour, finish, fmt_sig, legend_text, log_range, lone_points, stretches,
    tick_labels, titled, titled_wrapped, Extent, Pt, Svg, FONT, LABEL_SIZE, LIGHT_LINES,
    TITLE_SIZE,
};
use anyhow::Result;
use plotters::prelude::*;
use std::path::Path;

/// Survival curves of the drift onset: for each group, the Kaplan-Meier step function S(t)
/// (solid) over its pointwise 95 % band (shaded, same colour), over `[0, horizon]`, the legend
/// right of the plot. A group with no step stays at S = 1 to the horizon (every member
/// censored).
pub fn survival_svg(
    path: &Path,
    title: &str,
    curves: &[(String, &crate::analysis::stats::KaplanMeier)],
    horizon: f64,
) -> Result<()> {
    let t1 = if horizon.is_finite() && horizon > 0.0 {
        horizon
    } else {
        1.0
    };
    let labels: Vec<String> = curves
        .iter()
        .map(|(name, km)| format!("{name} ({} members, {} drifted)", km.n, km.events))
        .collect();
    let legend_w = legend_width(labels.iter().map(String::as_str));
    let root = canvas(path, (760 + legend_w, 560))?;
    let body = titled(&root, title, TITLE_SIZE)?;
    let (plot, legend) = body.split_horizontally(760);
    let mut chart = ChartBuilder::on(&plot)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t1, 0.0..1.05)?;
    let tf = tick_labels(0.0, t1);
    chart
        .configure_mesh()
        .x_desc("drift onset t (s)")
        .y_desc("fraction not yet drifted")
        .x_label_formatter(&tf)
        .label_style((FONT, LABEL_SIZE))
        .light_line_style(BLACK.mix(0.04))
        .max_light_lines(LIGHT_LINES)
        .draw()?;
    // A right-continuous step function through (t, value) changes, from (0, 1).
    let steps = |vals: &[(f64, f64)]| {
        let mut pts = vec![(0.0, 1.0)];
        let mut last = 1.0;
        for &(t, v) in vals {
            if t.is_finite() && v.is_finite() {
                pts.push((t.min(t1), last));
                pts.push((t.min(t1), v));
                last = v;
            }
        }
        pts.push((t1, last));
        pts
    };
    for (i, (_, km)) in curves.iter().enumerate() {
        let c = colour(i);
        let lo: Vec<(f64, f64)> = km.steps.iter().map(|k| (k.t, k.low)).collect();
        let hi: Vec<(f64, f64)> = km.steps.iter().map(|k| (k.t, k.high)).collect();
        // The band: the upper steps, then the lower ones back.
        let mut band = steps(&hi);
        band.extend(steps(&lo).into_iter().rev());
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.15).filled())))?;
    }
    for (i, (_, km)) in curves.iter().enumerate() {
        let s: Vec<(f64, f64)> = km.steps.iter().map(|k| (k.t, k.survival)).collect();
        chart.draw_series(std::iter::once(PathElement::new(
            steps(&s),
            colour(i).stroke_width(2),
        )))?;
    }
    draw_legend(&legend, &labels)?;
    finish(root, path)
}

/// The width (px) of a legend column holding `labels`.
fn legend_width<'a>(labels: impl Iterator<Item = &'a str>) -> u32 {
    let n = labels.map(|l| l.chars().count()).max().unwrap_or(0);
    let text_w = (n as f64 * 0.56 * LABEL_SIZE as f64).ceil() as u32;
    30 + 30 + text_w
}

/// A legend column: a line of the i-th colour and its label per row.
fn draw_legend(area: &Svg<'_>, labels: &[String]) -> Result<()> {
    for (row, label) in labels.iter().enumerate() {
        let y = 30 + row as i32 * 24;
        area.draw(&PathElement::new(
            vec![(10, y), (34, y)],
            colour(row).stroke_width(3),
        ))?;
        area.draw(&Text::new(label.as_str(), (40, y), legend_text()))?;
    }
    Ok(())
}

pub use crate::analysis::summary::Band;

/// The L∞ error's median (line) and 10-90 % band (shaded) against time, one small panel per
/// group on shared log axes fitted to the data (down to 1e-4 of v0 at most, lower values on
/// the axis), three panels a row, each titled with its group.
pub fn bands_svg(path: &Path, title: &str, bands: &[(String, Band)]) -> Result<()> {
    let (mut ts, mut vs) = (Extent::EMPTY, Extent::EMPTY);
    for (_, b) in bands {
        for &(t, a, m, c) in b {
            ts.add(t);
            for v in [a, m, c] {
                if v > 0.0 {
                    vs.add(v);
                }
            }
        }
    }
    let (t0, t1) = ts.range(0.0, (0.0, 1.0));
    let t1 = t1 + 0.02 * (t1 - t0);
    // Up to 1000 % at most: a lost run's last samples would otherwise stretch the axis by
    // decades and flatten every other band.
    let (lo, hi) = log_range(&vs);
    let hi = hi.min(10.0);
    let lo = lo.max(1e-4).min(hi / 10.0);
    // Three panels a row: room for a cell's label on two lines of readable text.
    let cols = bands.len().clamp(1, 3);
    let rows = bands.len().div_ceil(cols).max(1);
    let (w, h) = (1200u32, 50 + 300 * rows as u32);
    let root = canvas(path, (w, h))?;
    let missing: Vec<String> = if vs.is_empty() {
        vec!["no samples".into()]
    } else {
        Vec::new()
    };
    let body = titled(&root, &caption(title, &missing), TITLE_SIZE)?;
    let clamp = |v: f64| if v > 0.0 { v.max(lo) } else { v };
    for (i, ((name, b), area)) in bands
        .iter()
        .zip(body.split_evenly((rows, cols)))
        .enumerate()
    {
        let _ = i;
        let area = titled_wrapped(&area, name, LABEL_SIZE)?;
        let mut chart = ChartBuilder::on(&area)
            .margin(8)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(t0..t1, (lo..hi).log_scale())?;
        let tf = tick_labels(t0, t1);
        let vf = |v: &f64| fmt_sig(*v);
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .x_labels(4)
            .y_labels(5)
            .x_label_formatter(&tf)
            .y_label_formatter(&vf)
            .label_style((FONT, LABEL_SIZE))
            .light_line_style(BLACK.mix(0.04))
            .max_light_lines(LIGHT_LINES)
            .draw()?;
        let c = colour(0);
        // The band over each unbroken stretch of finite quantiles.
        let mut stretch: Vec<(f64, f64, f64)> = Vec::new();
        let mut bands_drawn = Vec::new();
        // From the first time after the start, where the flow is at rest and the error zero
        // by construction.
        let b: Vec<_> = b.iter().copied().filter(|x| x.0 > 0.0).collect();
        for &(t, q10, _, q90) in &b {
            if t.is_finite() && q10 > 0.0 && q90 > 0.0 {
                stretch.push((t, clamp(q10).min(hi), clamp(q90).min(hi)));
            } else if !stretch.is_empty() {
                bands_drawn.push(std::mem::take(&mut stretch));
            }
        }
        if !stretch.is_empty() {
            bands_drawn.push(stretch);
        }
        for st in bands_drawn.iter().filter(|s| s.len() > 1) {
            let mut poly: Vec<Pt> = st.iter().map(|&(t, _, q90)| (t, q90)).collect();
            poly.extend(st.iter().rev().map(|&(t, q10, _)| (t, q10)));
            chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.25).filled())))?;
        }
        let median = stretches(b.iter().map(|x| (x.0, clamp(x.2))), (lo, hi));
        chart.draw_series(
            median
                .iter()
                .map(|r| PathElement::new(r.clone(), c.stroke_width(2))),
        )?;
        chart.draw_series(lone_points(&median, c))?;
    }
    finish(root, path)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{read_svg, text_lines};
    use super::*;
    use crate::analysis::stats::{kaplan_meier, Observation};

    #[test]
    fn survival_curves_carry_their_counts_and_a_band_each() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("survival.svg");
        // Six members drifting at 2, 4, ... s, every third censored; a second group of three.
        let obs: Vec<Observation> = (1..=6)
            .map(|k| Observation {
                t: 2.0 * k as f64,
                event: k % 3 != 0,
            })
            .collect();
        let (all, few) = (kaplan_meier(&obs, 0.95), kaplan_meier(&obs[..3], 0.95));
        let curves = [("lattice".to_string(), &all), ("mesh".to_string(), &few)];
        survival_svg(&path, "Onset", &curves, 30.0).unwrap();
        let s = read_svg(&path);
        let text = text_lines(&s);
        assert!(
            text.contains(&"lattice (6 members, 4 drifted)".to_string()),
            "{text:?}"
        );
        assert!(
            text.contains(&"mesh (3 members, 2 drifted)".to_string()),
            "{text:?}"
        );
        // Each group's 95 % band, shaded in its colour.
        assert_eq!(
            s.lines()
                .filter(|l| l.starts_with("<polygon") && l.contains("opacity=\"0.15\""))
                .count(),
            2
        );
    }

    /// A band of quantiles growing linearly from `e` at t = 0.
    fn band(e: f64) -> Band {
        (0..40)
            .map(|k| {
                let t = 0.5 * k as f64;
                (t, e * (1.0 + t), 2.0 * e * (1.0 + t), 4.0 * e * (1.0 + t))
            })
            .collect()
    }

    #[test]
    fn bands_wrap_a_long_cell_label_after_its_commas_and_say_when_empty() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bands.svg");
        let label = "scheme fpm, wall repulsive, shifting wall band 0.0, density diffusion 0.0";
        // Three panels a row, 400 px each: too narrow for the label on one line.
        let bands = [
            ("short".to_string(), band(1e-3)),
            (label.to_string(), band(1e-2)),
            ("third".to_string(), band(1e-4)),
        ];
        bands_svg(&path, "Error bands", &bands).unwrap();
        let s = read_svg(&path);
        let text = text_lines(&s);
        // The long label on lines broken after commas, nothing lost.
        let k = text
            .iter()
            .position(|t| t.starts_with("scheme fpm"))
            .unwrap();
        let lines: Vec<&String> = text[k..].iter().take_while(|t| t.ends_with(',')).collect();
        assert!(!lines.is_empty(), "not wrapped: {text:?}");
        let mut joined: Vec<&str> = lines.iter().map(|t| t.as_str()).collect();
        joined.push(&text[k + lines.len()]);
        assert_eq!(joined.join(" "), label);
        assert!(text.contains(&"short".to_string()));
        // One shaded band a panel.
        assert_eq!(
            s.lines()
                .filter(|l| l.starts_with("<polygon") && l.contains("opacity=\"0.25\""))
                .count(),
            3
        );
        assert!(!s.contains("no samples"));

        let path = dir.path().join("empty.svg");
        bands_svg(&path, "Error bands", &[]).unwrap();
        assert!(read_svg(&path).contains("Error bands (no finite data: no samples)"));
    }
}
