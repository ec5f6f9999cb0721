//! Panels on shared log-log axes: Pareto plots of cost against error, convergence plots.

use super::{
    canvas, caption, colour, finish, fmt_sig, headed_grid, legend_text, log_range, titled, Extent,
    Pt, Svg, CAPTION_SIZE, FONT, LABEL_SIZE, LIGHT_LINES, NEUTRAL, PAGE_FIGURE_WIDTH, TITLE_SIZE,
};
use anyhow::Result;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;

/// A marker shape of a log-log plot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    Cross,
}

/// One series of [`loglog_panels_svg`]: its points, a line through them (in the given order)
/// and/or a marker at each, in the i-th categorical colour (grey for `None`), named in the
/// legend if it has a name.
#[derive(Clone, Debug)]
pub struct LogLogSeries {
    pub name: Option<String>,
    pub points: Vec<Pt>,
    pub colour: Option<usize>,
    pub marker: Option<Marker>,
    pub line: bool,
    pub dashed: bool,
}

/// One panel of [`loglog_panels_svg`]: a caption, its series, and the points to ring (the
/// non-dominated ones of a Pareto plot).
#[derive(Clone, Debug)]
pub struct LogLogPanel {
    pub caption: String,
    pub series: Vec<LogLogSeries>,
    pub ringed: Vec<Pt>,
}

/// Panels side by side on log-log axes shared by all of them (a Pareto plot of cost against
/// error, or a convergence plot of error against dx). Points that are not positive and finite
/// are left out; a series left without points is named in its panel's caption. The x axis
/// spans `x_also` too (positive values), so that two figures of one set of runs share it.
pub fn loglog_panels_svg(
    path: &Path,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    panels: &[LogLogPanel],
    x_also: &[f64],
) -> Result<()> {
    let ok = |&(x, y): &Pt| x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0;
    let (mut xs, mut ys) = (Extent::EMPTY, Extent::EMPTY);
    for &x in x_also.iter().filter(|x| x.is_finite() && **x > 0.0) {
        xs.add(x);
    }
    for p in panels {
        for &(x, y) in p.series.iter().flat_map(|s| &s.points).filter(|p| ok(p)) {
            xs.add(x);
            ys.add(y);
        }
    }
    let (x0, x1) = log_range(&xs);
    let (y0, y1) = log_range(&ys);
    let n = panels.len().max(1);
    // One panel carries its own legend; several share one key above them, and fit the width
    // a page shows a figure at (PAGE_FIGURE_WIDTH), so that their text is read at its size.
    let shared = n > 1;
    let (root, areas) = if shared {
        let (root, head, areas) = headed_grid(path, title, PAGE_FIGURE_WIDTH, (70, 470), (n, n))?;
        draw_key(&head, &panels[0].series, 50)?;
        (root, areas)
    } else {
        let root = canvas(path, (560, 600))?;
        let areas = titled(&root, title, TITLE_SIZE)?.split_evenly((1, 1));
        (root, areas)
    };
    for (panel, area) in panels.iter().zip(areas) {
        let missing: Vec<String> = panel
            .series
            .iter()
            .filter(|s| !s.points.is_empty() && !s.points.iter().any(ok))
            .filter_map(|s| s.name.clone())
            .collect();
        let mut chart = ChartBuilder::on(&area)
            .margin(15)
            .caption(caption(&panel.caption, &missing), (FONT, CAPTION_SIZE))
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
        let f = |v: &f64| fmt_sig(*v);
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_label_formatter(&f)
            .y_label_formatter(&f)
            .label_style((FONT, LABEL_SIZE))
            .light_line_style(BLACK.mix(0.04))
            .max_light_lines(LIGHT_LINES)
            .draw()?;
        for s in &panel.series {
            let c = s.colour.map_or(NEUTRAL, colour);
            let pts: Vec<Pt> = s.points.iter().copied().filter(ok).collect();
            let style = c.stroke_width(2);
            let mut named = s.name.is_none();
            if s.line && pts.len() > 1 {
                let anno = if s.dashed {
                    chart.draw_series(std::iter::once(DashedPathElement::new(
                        pts.clone(),
                        6,
                        4,
                        style,
                    )))?
                } else {
                    chart.draw_series(std::iter::once(PathElement::new(pts.clone(), style)))?
                };
                if let (Some(name), None) = (&s.name, s.marker) {
                    anno.label(name.as_str())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                    named = true;
                }
            }
            // One draw per marker shape (each is its own element type), named in the legend
            // unless the line was.
            macro_rules! markers {
                ($make:expr) => {{
                    let anno = chart.draw_series(pts.iter().map(|&p| $make(p)))?;
                    if !named {
                        anno.label(s.name.clone().unwrap_or_default())
                            .legend(move |(x, y)| $make((x + 10, y)));
                    }
                }};
            }
            match s.marker {
                None => {}
                Some(Marker::Circle) => markers!(|p| Circle::new(p, 4, c.filled())),
                Some(Marker::Square) => markers!(
                    |p| EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], c.filled())
                ),
                Some(Marker::Triangle) => markers!(|p| TriangleMarker::new(p, 6, c.filled())),
                Some(Marker::Cross) => markers!(|p| Cross::new(p, 5, c.stroke_width(2))),
            }
        }
        chart.draw_series(
            panel
                .ringed
                .iter()
                .filter(|p| ok(p))
                .map(|&p| Circle::new(p, 9, BLACK.stroke_width(1))),
        )?;
        if !shared {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .label_font((FONT, LABEL_SIZE))
                .draw()?;
        }
    }
    finish(root, path)
}

/// The key of [`loglog_panels_svg`]'s panels, in one row at height `y` of `head`: each named
/// series as its line or its marker, and its name.
fn draw_key(head: &Svg<'_>, series: &[LogLogSeries], y: i32) -> Result<()> {
    let mut x = 10;
    for s in series {
        let Some(name) = &s.name else { continue };
        let c = s.colour.map_or(NEUTRAL, colour);
        match s.marker {
            None if s.dashed => {
                head.draw(&DashedPathElement::new(
                    vec![(x, y), (x + 24, y)],
                    6,
                    4,
                    c.stroke_width(2),
                ))?;
            }
            None => {
                head.draw(&PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    c.stroke_width(2),
                ))?;
            }
            Some(Marker::Circle) => head.draw(&Circle::new((x + 12, y), 4, c.filled()))?,
            Some(Marker::Square) => head.draw(&Rectangle::new(
                [(x + 8, y - 4), (x + 16, y + 4)],
                c.filled(),
            ))?,
            Some(Marker::Triangle) => {
                head.draw(&TriangleMarker::new((x + 12, y), 6, c.filled()))?
            }
            Some(Marker::Cross) => head.draw(&Cross::new((x + 12, y), 5, c.stroke_width(2)))?,
        }
        head.draw(&Text::new(name.to_string(), (x + 30, y), legend_text()))?;
        x += 50 + 8 * name.chars().count() as i32;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{read_svg, text_lines};
    use super::*;

    /// A named series of five points along cost = 1e-3 / error, with a marker.
    fn series(name: &str, colour: usize, marker: Marker) -> LogLogSeries {
        LogLogSeries {
            name: Some(name.to_string()),
            points: (1..=5)
                .map(|k| (1e-4 * k as f64, 1e-3 / (1e-4 * k as f64)))
                .collect(),
            colour: Some(colour),
            marker: Some(marker),
            line: false,
            dashed: false,
        }
    }

    #[test]
    fn one_panel_has_its_legend_and_names_a_series_with_nothing_to_draw() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pareto.svg");
        let mut lost = series("lost runs", 2, Marker::Cross);
        lost.points = vec![(0.0, 1.0), (f64::NAN, 2.0), (1e-3, -1.0)];
        let panel = LogLogPanel {
            caption: "cost against error".to_string(),
            series: vec![series("SPH", 0, Marker::Circle), lost],
            ringed: vec![(1e-4, 10.0)],
        };
        loglog_panels_svg(&path, "Pareto", ("error", "cost"), &[panel], &[]).unwrap();
        let s = read_svg(&path);
        let text = text_lines(&s);
        assert!(text.contains(&"cost against error (no finite data: lost runs)".to_string()));
        assert!(text.contains(&"SPH".to_string()), "{text:?}");
        // The non-dominated point ringed.
        assert!(s.contains("r=\"9\""));
    }

    #[test]
    fn several_panels_share_one_key_above_them() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("panels.svg");
        let mut guide = series("", 0, Marker::Circle);
        (guide.name, guide.marker, guide.line) = (None, None, true);
        let named = vec![
            series("SPH", 0, Marker::Circle),
            series("FPM", 1, Marker::Square),
            guide,
        ];
        let panels: Vec<LogLogPanel> = ["lattice", "mesh"]
            .iter()
            .map(|c| LogLogPanel {
                caption: c.to_string(),
                series: named.clone(),
                ringed: vec![],
            })
            .collect();
        loglog_panels_svg(&path, "Two layouts", ("error", "cost"), &panels, &[]).unwrap();
        let s = read_svg(&path);
        assert!(s.contains(&format!("width=\"{PAGE_FIGURE_WIDTH}\"")));
        let text = text_lines(&s);
        for name in ["SPH", "FPM", "lattice", "mesh", "Two layouts"] {
            assert_eq!(
                text.iter().filter(|t| *t == name).count(),
                1,
                "{name}: {text:?}"
            );
        }
    }
}
