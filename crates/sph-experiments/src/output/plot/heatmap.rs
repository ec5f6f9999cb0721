//! A heat map over two axes of a study, and its colour scale.

use super::{canvas, finish, legend_text, FONT, GLYPH_W, LABEL_SIZE, TITLE_SIZE};
use anyhow::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A heat map over two axes: one cell per (x, y) value pair, shaded on `scale` from light yellow
/// to dark purple ([`heat_colour`]) and labelled with its value, beside a colour bar; a cell
/// without a value is grey and says "no record".
pub fn heatmap_svg(
    path: &Path,
    title: &str,
    (x_name, x_labels): (&str, &[String]),
    (y_name, y_labels): (&str, &[String]),
    values: &[Vec<Option<f64>>],
    value_fmt: &dyn Fn(f64) -> String,
    scale: HeatScale,
) -> Result<()> {
    let (nx, ny) = (x_labels.len().max(1), y_labels.len().max(1));
    // Rows of 60 px; of 30 px where there are many (an atlas of combined axes), with room for
    // their longer labels.
    // Many rows: 640 px wide, to be shown two side by side at about that width.
    let (row, width, bar) = if ny > 8 {
        (30, 640, 90)
    } else {
        (60, 900, 110)
    };
    let longest = y_labels
        .iter()
        .map(|l| l.chars().count())
        .max()
        .unwrap_or(0);
    let y_area = (150.0_f64).max(GLYPH_W * LABEL_SIZE as f64 * longest as f64 + 40.0) as u32;
    let root = canvas(path, (width, 140 + row * ny as u32))?;
    let (plot_area, bar_area) = root.split_horizontally(width - bar);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(y_area)
        .caption(title, (FONT, TITLE_SIZE))
        .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)?;
    // A cell's label at its centre (k + 1/2), nothing at the edges.
    let at_centre = |labels: &[String], v: f64| {
        let k = (v - 0.5).round();
        if (v - 0.5 - k).abs() < 1e-6 && k >= 0.0 {
            labels.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let xl = |v: &f64| at_centre(x_labels, *v);
    let yl = |v: &f64| at_centre(y_labels, *v);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_name)
        .y_desc(y_name)
        .x_labels(2 * nx + 1)
        .y_labels(2 * ny + 1)
        .x_label_formatter(&xl)
        .y_label_formatter(&yl)
        .label_style((FONT, LABEL_SIZE))
        .draw()?;
    for (j, row) in values.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            let (x, y) = (i as f64, j as f64);
            let a = v.map(|v| scale.fraction(v));
            let fill = a.map_or(RGBColor(210, 210, 210), heat_colour);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x, y), (x + 1.0, y + 1.0)],
                fill.filled(),
            )))?;
            // The cell's white outline: the page checker (`just check-pages`) counts these as the drawn cells.
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x, y), (x + 1.0, y + 1.0)],
                WHITE.stroke_width(1),
            )))?;
            let text = v
                .filter(|v| !v.is_nan())
                .map_or("no record".into(), value_fmt);
            let dark = a.is_some_and(|a| a > 0.6);
            chart.draw_series(std::iter::once(Text::new(
                text,
                (x + 0.5, y + 0.5),
                TextStyle::from((FONT, LABEL_SIZE).into_font())
                    .color(if dark { &WHITE } else { &BLACK })
                    .pos(Pos::new(HPos::Center, VPos::Center)),
            )))?;
        }
    }
    // The colour bar, its ends and middle labelled in the values' own format.
    let (w, h) = bar_area.dim_in_pixel();
    let (top, bottom) = (60i32, h as i32 - 60);
    let (x0, x1) = (10i32, 34i32);
    let steps = 50;
    for k in 0..steps {
        let f0 = k as f64 / steps as f64;
        let y = |f: f64| bottom - ((bottom - top) as f64 * f).round() as i32;
        bar_area.draw(&Rectangle::new(
            [(x0, y(f0 + 1.0 / steps as f64)), (x1, y(f0))],
            heat_colour(f0 + 0.5 / steps as f64).filled(),
        ))?;
    }
    bar_area.draw(&Rectangle::new(
        [(x0, top), (x1, bottom)],
        BLACK.stroke_width(1),
    ))?;
    for f in [0.0, 0.5, 1.0] {
        let y = bottom - ((bottom - top) as f64 * f).round() as i32;
        bar_area.draw(&PathElement::new(
            vec![(x1, y), (x1 + 4, y)],
            BLACK.stroke_width(1),
        ))?;
        bar_area.draw(&Text::new(
            value_fmt(scale.value_at(f)),
            (x1 + 6, y),
            legend_text(),
        ))?;
    }
    let _ = w;
    finish(root, path)
}

/// The colour scale of a heat map: values from `lo` to `hi`, linear or logarithmic; a value
/// beyond `hi` (an onset never reached, as +inf) takes the top colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeatScale {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl HeatScale {
    /// Where `v` falls on the scale, 0 to 1.
    pub fn fraction(&self, v: f64) -> f64 {
        let f = if self.log {
            (v.max(self.lo).ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        if v == f64::INFINITY {
            1.0
        } else if f.is_finite() {
            f.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// The value at fraction `f` of the scale.
    pub fn value_at(&self, f: f64) -> f64 {
        if self.log {
            (self.lo.ln() + f * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + f * (self.hi - self.lo)
        }
    }
}

/// A sequential colour from light yellow (0) through green and blue to dark purple (1): viridis
/// reversed (van der Walt & Smith's colour map for matplotlib 2.0, even in lightness, readable in
/// grey and to colour-blind readers), from colorous's 256-colour table.
fn heat_colour(f: f64) -> RGBColor {
    let c = colorous::VIRIDIS.eval_continuous(1.0 - f.clamp(0.0, 1.0));
    RGBColor(c.r, c.g, c.b)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{read_svg, text_lines};
    use super::*;

    /// `c` as plotters writes a fill.
    fn fill(c: RGBColor) -> String {
        format!("fill=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2)
    }

    #[test]
    fn the_scale_runs_from_viridis_yellow_to_its_purple_darkening_all_the_way() {
        // matplotlib's viridis at 1, 0.5 and 0: #FDE725, #21918C and #440154.
        let near = |c: RGBColor, (r, g, b): (u8, u8, u8)| {
            c.0.abs_diff(r) <= 2 && c.1.abs_diff(g) <= 2 && c.2.abs_diff(b) <= 2
        };
        assert!(
            near(heat_colour(0.0), (253, 231, 37)),
            "{:?}",
            heat_colour(0.0)
        );
        assert!(
            near(heat_colour(0.5), (33, 145, 140)),
            "{:?}",
            heat_colour(0.5)
        );
        assert!(
            near(heat_colour(1.0), (68, 1, 84)),
            "{:?}",
            heat_colour(1.0)
        );
        // Darker at every step (Rec. 709 luma), so that the map reads in grey as well.
        let luma = |c: RGBColor| 0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64;
        for k in 0..20 {
            let (a, b) = (
                heat_colour(k as f64 / 20.0),
                heat_colour((k + 1) as f64 / 20.0),
            );
            assert!(luma(b) < luma(a), "{a:?} then {b:?}");
        }
        assert_eq!(heat_colour(-1.0), heat_colour(0.0));
        assert_eq!(heat_colour(2.0), heat_colour(1.0));
    }

    #[test]
    fn a_heat_map_draws_one_outlined_cell_per_pair_and_names_a_missing_value() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("heat.svg");
        let xs: Vec<String> = ["a", "b", "c"].map(String::from).to_vec();
        let ys: Vec<String> = ["p", "q"].map(String::from).to_vec();
        let values = [
            vec![Some(0.0), Some(0.5), Some(1.0)],
            vec![Some(0.25), None, Some(f64::NAN)],
        ];
        let fmt = |v: f64| format!("{:.0} %", 100.0 * v);
        let scale = HeatScale {
            lo: 0.0,
            hi: 1.0,
            log: false,
        };
        heatmap_svg(
            &path,
            "steady",
            ("x", &xs),
            ("y", &ys),
            &values,
            &fmt,
            scale,
        )
        .unwrap();
        let s = read_svg(&path);
        // the page checker (`just check-pages`) counts the cells by their white outlines: one each, kept apart.
        let outlines = s
            .lines()
            .filter(|l| l.starts_with("<rect") && l.contains("fill=\"none\" stroke=\"#FFFFFF\""))
            .count();
        assert_eq!(outlines, 6);
        // The extremes in the scale's end colours, the missing value grey.
        for c in [heat_colour(0.0), heat_colour(1.0), RGBColor(210, 210, 210)] {
            assert!(s.contains(&fill(c)), "no {}", fill(c));
        }
        let text = text_lines(&s);
        assert_eq!(text.iter().filter(|t| *t == "no record").count(), 2);
        // Each value in its cell, and the bar's ends and middle in the same format.
        for label in ["0 %", "25 %", "50 %", "100 %"] {
            assert!(text.iter().filter(|t| *t == label).count() >= 1, "{label}");
        }
        assert_eq!(text.iter().filter(|t| *t == "100 %").count(), 2);
    }
}
