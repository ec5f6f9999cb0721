//! Small multiples of time series on shared axes: runs with their onsets and losses, and the
//! drift detector's labelled histories.

use super::series::Field;
use super::{
    colour, finish, fmt_sig, headed_grid, legend_text, log_chart, log_range, lone_points,
    stretches, Extent, LogChart, Pt, FONT, LABEL_SIZE, NEUTRAL, PAGE_FIGURE_WIDTH,
};
use anyhow::Result;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use sph_core::diagnostics::Sample;
use std::path::Path;

/// The lowest value on the axes of [`runs_panels_svg`] (relative to v0).
const PANEL_FLOOR: f64 = 1e-5;

/// One run in [`runs_panels_svg`]: its samples, its drift onset and, if it was lost, when and
/// why.
pub struct RunPanel<'a> {
    pub title: String,
    pub samples: &'a [Sample],
    pub onset: Option<f64>,
    /// (time, words) of the loss: "lost at 17.94 s (a particle through the wall)".
    pub lost: Option<(f64, String)>,
}

/// Small multiples on shared axes: per run, the L∞ error and the departure from its own
/// developed state (both over v0, log scale down to 1e-5, lower values on the axis) against
/// time, the drift onset as a dashed line
/// and a loss as a solid red line with its words inside the panel. Two panels a row, one key
/// for all under the title; `tolerance` (the detector's departure tolerance) is dotted in each.
pub fn runs_panels_svg(
    path: &Path,
    title: &str,
    panels: &[RunPanel<'_>],
    tolerance: Option<f64>,
) -> Result<()> {
    let series: [(&str, Field); 2] = [
        ("L∞ error / v0", |s| s.linf_rel),
        ("departure from the settled state / v0", |s| {
            s.departure.unwrap_or(f64::NAN)
        }),
    ];
    let (mut ts, mut vs) = (Extent::EMPTY, Extent::EMPTY);
    for p in panels {
        for s in p.samples.iter().filter(|s| s.t > 0.0) {
            ts.add(s.t);
            for (_, f) in &series {
                let v = f(s);
                if v > 0.0 {
                    vs.add(v);
                }
            }
        }
    }
    if let Some(v) = tolerance {
        vs.add(v);
    }
    ts.add(0.0);
    // A little room right of the last time, for its tick label.
    let (t0, t1) = ts.range(0.0, (0.0, 1.0));
    let t1 = t1 + 0.02 * (t1 - t0);
    // Down to 1e-5 of v0 at most: a steady run's departure falls to round-off, which would
    // squash the decades that matter; lower values are drawn on the axis.
    let (lo, hi) = log_range(&vs);
    let lo = lo.max(PANEL_FLOOR).min(hi / 10.0);
    let (root, head, areas) = headed_grid(path, title, 1200, (60, 380), (panels.len(), 2))?;
    // The key, once for every panel.
    let mut x = 10;
    let key_y = 44;
    for (i, (name, _)) in series.iter().enumerate() {
        let style = colour(i).stroke_width(2);
        head.draw(&PathElement::new(vec![(x, key_y), (x + 24, key_y)], style))?;
        head.draw(&Text::new(name.to_string(), (x + 30, key_y), legend_text()))?;
        x += 40 + 8 * name.chars().count() as i32;
    }
    head.draw(&DashedPathElement::new(
        vec![(x, key_y), (x + 24, key_y)],
        8,
        5,
        BLACK.stroke_width(1),
    ))?;
    head.draw(&Text::new("drift onset", (x + 30, key_y), legend_text()))?;
    x += 130;
    if let Some(v) = tolerance {
        head.draw(&DashedPathElement::new(
            vec![(x, key_y), (x + 24, key_y)],
            2,
            4,
            BLACK.stroke_width(1),
        ))?;
        head.draw(&Text::new(
            format!("departure tolerance ({})", fmt_sig(v)),
            (x + 30, key_y),
            legend_text(),
        ))?;
        x += 250;
    }
    head.draw(&PathElement::new(
        vec![(x, key_y), (x + 24, key_y)],
        RED.stroke_width(2),
    ))?;
    head.draw(&Text::new("run lost", (x + 30, key_y), legend_text()))?;

    for (p, area) in panels.iter().zip(areas) {
        let mut chart = log_chart(&area, Some(&p.title), (t0, t1), (lo, hi), "relative to v0")?;
        for (i, (_, f)) in series.iter().enumerate() {
            let runs = stretches(
                // From the first sample after the start, where the flow is at rest and both
                // measures are zero by construction.
                p.samples
                    .iter()
                    .filter(|s| s.t > 0.0)
                    .map(|s| (s.t, f(s)))
                    .map(|(t, v)| (t, if v > 0.0 { v.max(lo) } else { v })),
                (lo, hi),
            );
            let style = colour(i).stroke_width(2);
            chart.draw_series(runs.iter().map(|r| PathElement::new(r.clone(), style)))?;
            chart.draw_series(lone_points(&runs, colour(i)))?;
        }
        if let Some(t) = p.onset.filter(|t| t.is_finite()) {
            chart.draw_series(DashedLineSeries::new(
                vec![(t, lo), (t, hi)],
                8,
                5,
                BLACK.stroke_width(1),
            ))?;
        }
        if let Some(v) = tolerance {
            chart.draw_series(DashedLineSeries::new(
                vec![(t0, v), (t1, v)],
                2,
                4,
                BLACK.stroke_width(1),
            ))?;
        }
        if let Some((t, words)) = &p.lost {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(*t, lo), (*t, hi)],
                RED.stroke_width(2),
            )))?;
            // The words inside the panel, on the side of the line with room.
            let right = *t < 0.5 * (t0 + t1);
            let style = TextStyle::from((FONT, LABEL_SIZE).into_font())
                .color(&RED)
                .pos(Pos::new(
                    if right { HPos::Left } else { HPos::Right },
                    VPos::Top,
                ));
            let dx = if right { 6 } else { -6 };
            chart.draw_series(std::iter::once(
                EmptyElement::at((*t, hi)) + Text::new(words.clone(), (dx, 6), style),
            ))?;
        }
    }
    finish(root, path)
}

/// One history of [`history_panels_svg`]: a watched error against time, the detector's view
/// of it, and the times to mark.
pub struct HistoryPanel {
    pub title: String,
    /// The error as sampled, (t, value over v0).
    pub error: Vec<Pt>,
    /// Its level, the detector's running median.
    pub level: Vec<Pt>,
    /// The alarm line: the level's lowest since settling plus the tolerance (NaN before the
    /// run settled, which breaks the line).
    pub alarm: Vec<Pt>,
    /// The true onset (s) of the history's drift.
    pub truth: Option<f64>,
    /// The onset the detector reported (s).
    pub onset: Option<f64>,
    /// When the run was lost (s).
    pub lost: Option<f64>,
}

/// Small multiples of labelled histories, two a row on one time axis: per panel the error
/// as sampled (thin), its level (thick), the alarm line (dotted), the true onset (grey) and
/// the reported one (dashed), and a loss (red). Each panel's log value axis is fitted to its
/// own data (its lines span decades from one panel to the next), at least a factor 5 tall.
pub fn history_panels_svg(path: &Path, title: &str, panels: &[HistoryPanel]) -> Result<()> {
    let ok = |&(t, v): &Pt| t.is_finite() && v.is_finite() && v > 0.0;
    let mut ts = Extent::EMPTY;
    for p in panels {
        for &(t, _) in p.error.iter().filter(|p| ok(p)) {
            ts.add(t);
        }
    }
    let (t0, t1) = ts.range(0.0, (0.0, 1.0));
    // Room right of the last time for its tick label.
    let t1 = t1 + 0.02 * (t1 - t0);
    let (root, head, areas) =
        headed_grid(path, title, PAGE_FIGURE_WIDTH, (70, 300), (panels.len(), 2))?;
    // The key, once for every panel.
    let key_y = 50;
    let thin = colour(0).mix(0.45).stroke_width(1);
    let thick = colour(0).stroke_width(3);
    let grey = NEUTRAL.stroke_width(2);
    // (name, style, dash): a solid line where the dash is None.
    type Entry<'a> = (&'a str, ShapeStyle, Option<(i32, i32)>);
    let entries: [Entry; 6] = [
        ("L∞ error / v0, sampled", thin, None),
        ("its level (running median)", thick, None),
        (
            "alarm: lowest level + tolerance",
            BLACK.stroke_width(2),
            Some((2, 4)),
        ),
        ("true onset", grey, None),
        ("reported onset", BLACK.stroke_width(1), Some((8, 5))),
        ("lost", RED.stroke_width(2), None),
    ];
    let mut x = 10;
    for (name, style, dash) in entries {
        let pts = vec![(x, key_y), (x + 24, key_y)];
        match dash {
            None => head.draw(&PathElement::new(pts, style))?,
            Some((len, gap)) => head.draw(&DashedPathElement::new(pts, len, gap, style))?,
        }
        head.draw(&Text::new(name.to_string(), (x + 30, key_y), legend_text()))?;
        x += 40 + (name.chars().count() as f64 * 0.56 * LABEL_SIZE as f64) as i32;
    }

    for (p, area) in panels.iter().zip(areas) {
        let mut vs = Extent::EMPTY;
        for &(_, v) in [&p.error, &p.level, &p.alarm]
            .into_iter()
            .flatten()
            .filter(|p| ok(p))
        {
            vs.add(v);
        }
        let (mut lo, mut hi) = if vs.is_empty() {
            (1e-3, 1.0)
        } else {
            (vs.lo / 1.3, vs.hi * 1.3)
        };
        if hi / lo < 5.0 {
            let mid = (hi * lo).sqrt();
            (lo, hi) = (mid / 5f64.sqrt(), mid * 5f64.sqrt());
        }
        let mut chart = log_chart(&area, Some(&p.title), (t0, t1), (lo, hi), "relative to v0")?;
        let draw = |chart: &mut LogChart<'_, '_>, pts: &[Pt], style: ShapeStyle| -> Result<()> {
            let runs = stretches(pts.iter().copied(), (lo, hi));
            chart.draw_series(runs.iter().map(|r| PathElement::new(r.clone(), style)))?;
            Ok(())
        };
        draw(&mut chart, &p.error, thin)?;
        draw(&mut chart, &p.level, thick)?;
        for r in stretches(p.alarm.iter().copied(), (lo, hi)) {
            chart.draw_series(DashedLineSeries::new(r, 2, 4, BLACK.stroke_width(2)))?;
        }
        let vertical = |t: f64| vec![(t, lo), (t, hi)];
        if let Some(t) = p.truth.filter(|t| t.is_finite()) {
            chart.draw_series(std::iter::once(PathElement::new(vertical(t), grey)))?;
        }
        if let Some(t) = p.onset.filter(|t| t.is_finite()) {
            chart.draw_series(DashedLineSeries::new(
                vertical(t),
                8,
                5,
                BLACK.stroke_width(1),
            ))?;
        }
        if let Some(t) = p.lost.filter(|t| t.is_finite()) {
            chart.draw_series(std::iter::once(PathElement::new(
                vertical(t),
                RED.stroke_width(2),
            )))?;
        }
    }
    finish(root, path)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{read_svg, sample, text_lines};
    use super::*;

    #[test]
    fn run_panels_two_a_row_under_one_key_with_a_loss_in_words() {
        let dir = tempfile::tempdir().unwrap();
        let samples: Vec<Sample> = (0..50)
            .map(|k| sample(0.2 * k as f64, 1e-4 * (0.3 * k as f64).exp()))
            .collect();
        let panels: Vec<RunPanel> = (0..3)
            .map(|k| RunPanel {
                title: format!("seed {k}"),
                samples: &samples,
                onset: Some(4.0),
                lost: (k == 1).then(|| (8.0, "lost at 8 s (a particle through the wall)".into())),
            })
            .collect();
        let path = dir.path().join("runs.svg");
        runs_panels_svg(&path, "Three seeds", &panels, Some(0.02)).unwrap();
        let s = read_svg(&path);
        // Three panels take two rows of 380 px under the 60 px head.
        assert!(s.contains("width=\"1200\" height=\"820\""), "{}", &s[..200]);
        let text = text_lines(&s);
        for t in [
            "Three seeds",
            "seed 0",
            "seed 2",
            "drift onset",
            "departure tolerance (0.02)",
            "run lost",
            "lost at 8 s (a particle through the wall)",
        ] {
            assert_eq!(text.iter().filter(|x| *x == t).count(), 1, "{t}: {text:?}");
        }
        // Without a tolerance, no key entry for it.
        runs_panels_svg(&path, "One seed", &panels[..1], None).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("width=\"1200\" height=\"440\""));
        assert!(!s.contains("departure tolerance"));
    }

    #[test]
    fn history_panels_have_the_six_key_entries_once() {
        let dir = tempfile::tempdir().unwrap();
        let line = |v: f64| {
            (0..30)
                .map(|k| (k as f64, v * (1.0 + 0.1 * k as f64)))
                .collect()
        };
        let panels: Vec<HistoryPanel> = (0..3)
            .map(|k| HistoryPanel {
                title: format!("slide {k}"),
                error: line(1e-3),
                level: line(1.1e-3),
                alarm: (0..30)
                    .map(|j| (j as f64, if j < 5 { f64::NAN } else { 3e-3 }))
                    .collect(),
                truth: Some(10.0),
                onset: Some(12.0),
                lost: (k == 2).then_some(25.0),
            })
            .collect();
        let path = dir.path().join("histories.svg");
        history_panels_svg(&path, "Histories", &panels).unwrap();
        let s = read_svg(&path);
        // Two rows of 300 px under the 70 px head, at the page's figure width.
        assert!(s.contains(&format!("width=\"{PAGE_FIGURE_WIDTH}\" height=\"670\"")));
        let text = text_lines(&s);
        for t in [
            "Histories",
            "slide 0",
            "slide 2",
            "L∞ error / v0, sampled",
            "its level (running median)",
            "alarm: lowest level + tolerance",
            "true onset",
            "reported onset",
            "lost",
        ] {
            assert_eq!(text.iter().filter(|x| *x == t).count(), 1, "{t}: {text:?}");
        }
    }
}
