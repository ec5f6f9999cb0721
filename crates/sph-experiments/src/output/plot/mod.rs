//! SVG figures with plotters, one file per kind: `series.rs` (errors, consistency and several
//! runs against time), `panels.rs` (small multiples of runs and of the detector's labelled
//! histories), `profile.rs` (velocity profiles, the paper's Fig. 3), `positions.rs` (particle
//! positions with optional velocity vectors, Figs. 2, 4 and 8), `survival.rs` (onset survival
//! and error bands of a study), `heatmap.rs` (a study's heat maps and their colour scale),
//! `loglog.rs` (log-log panels: Pareto and convergence plots) and `svg.rs` (plotters' SVG
//! written more briefly). This file holds what they share: fonts, palette, extents, ticks,
//! captions, the log-time chart, and the canvas and its finish.
//!
//! Plotters runs without a font engine: the SVG backend writes `<text>` elements and leaves the
//! glyphs to the viewer, so no system fonts are needed. Non-finite data are skipped, never
//! drawn; a series with no finite point at all is named in the caption.

#[cfg(test)]
mod fixtures;
mod heatmap;
mod loglog;
mod panels;
mod positions;
mod profile;
mod series;
mod survival;
mod svg;

pub use heatmap::{heatmap_svg, HeatScale};
pub use loglog::{loglog_panels_svg, LogLogPanel, LogLogSeries, Marker};
pub use panels::{history_panels_svg, runs_panels_svg, HistoryPanel, RunPanel};
pub use positions::{positions_panels_svg, positions_svg};
pub use profile::{profile_axis, profile_points_beyond, profiles_svg};
pub use series::{consistency_svg, errors_svg, runs_svg};
pub use survival::{bands_svg, survival_svg, Band};
pub use svg::group_shapes;

use anyhow::{Context, Result};
use plotters::coord::combinators::{BindKeyPoints, WithKeyPoints};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

const FONT: &str = "sans-serif";
/// Faint grid lines between two labelled ones: one, a guide for the eye (plotters draws up to ten,
/// a third of a figure's file, hardly seen at 4 % black).
const LIGHT_LINES: usize = 1;
const TITLE_SIZE: u32 = 22;
const CAPTION_SIZE: u32 = 18;
const LABEL_SIZE: u32 = 15;
/// A generous estimate of the sans-serif font's mean glyph width, relative to its size: what
/// a title or a legend column is sized by.
const GLYPH_W: f64 = 0.6;

/// Colour-blind-safe categorical colours (Okabe & Ito 2008, "Color universal design"), their
/// yellow last: it is the faintest on white.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// The grey of what no series colour belongs to (a shape-only legend entry, a guide line).
const NEUTRAL: RGBColor = RGBColor(110, 110, 110);

/// The i-th categorical colour, cycling.
fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

type Svg<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A chart of time against a log axis.
type LogChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, WithKeyPoints<LogCoord<f64>>>>;

/// The ticks of a log axis over `[lo, hi]`: labelled at each decade, and at 2 and 5 times it
/// where the axis spans two decades or less (a decaying amplitude from 1 to 0.2 gets 0.2, 0.5
/// and 1, not the lone 1 plotters' own points give); light lines at every multiple 1-9.
/// Exponents are whole numbers, so 0.1 is not lost to log10(0.1) = -0.99999....
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (a, b) = (lo.log10(), hi.log10());
    if !(a.is_finite() && b.is_finite() && b > a) {
        return (Vec::new(), Vec::new());
    }
    let inside = |v: &f64| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9);
    let (k0, k1) = ((a - 1e-9).floor() as i32, (b + 1e-9).ceil() as i32);
    let at = |mults: &[f64]| -> Vec<f64> {
        (k0..=k1)
            .flat_map(|k| mults.iter().map(move |m| m * 10f64.powi(k)))
            .filter(inside)
            .collect()
    };
    let bold: &[f64] = if b - a <= 2.0 + 1e-9 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let light: Vec<f64> = (1..10).map(f64::from).collect();
    (at(bold), at(&light))
}

/// A point in data coordinates.
type Pt = (f64, f64);

/// Running bounds of the finite values seen; empty until the first one.
#[derive(Clone, Copy, Debug)]
struct Extent {
    lo: f64,
    hi: f64,
}

impl Extent {
    const EMPTY: Extent = Extent {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }

    fn is_empty(&self) -> bool {
        self.lo > self.hi
    }

    /// `[lo - pad*span, hi + pad*span]`, always finite and of positive length (`fallback` if
    /// nothing was seen).
    fn range(&self, pad: f64, fallback: (f64, f64)) -> (f64, f64) {
        // Far beyond any physical value, yet spans and paddings cannot overflow.
        const BIG: f64 = 1e300;
        let (lo, hi) = if self.is_empty() {
            fallback
        } else {
            (self.lo.clamp(-BIG, BIG), self.hi.clamp(-BIG, BIG))
        };
        let span = hi - lo;
        if span > 0.0 {
            (lo - pad * span, hi + pad * span)
        } else {
            let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            (lo - d, hi + d)
        }
    }
}

/// The finite `(x, y)` pairs of two parallel slices.
fn finite_pairs(x: &[f64], y: &[f64]) -> Vec<Pt> {
    x.iter()
        .zip(y)
        .map(|(&a, &b)| (a, b))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect()
}

/// `title`, followed by the names of the series that had nothing finite to draw.
fn caption(title: &str, missing: &[String]) -> String {
    if missing.is_empty() {
        title.to_owned()
    } else {
        format!("{title} (no finite data: {})", missing.join(", "))
    }
}

/// A title that fits `width` px: `text` at `size`, or smaller (down to [`LABEL_SIZE`]) where
/// it would run past the figure's edges, and cut with an ellipsis where even that is too wide.
/// The width is estimated at [`GLYPH_W`] per character.
fn fit_title(text: &str, size: u32, width: u32) -> (String, u32) {
    let room = width.saturating_sub(20) as f64;
    let n = text.chars().count() as f64;
    let fits = |s: u32| n * GLYPH_W * s as f64 <= room;
    let mut s = size;
    while s > LABEL_SIZE.min(size) && !fits(s) {
        s -= 1;
    }
    if fits(s) {
        return (text.to_owned(), s);
    }
    let keep = (room / (GLYPH_W * s as f64)).floor() as usize;
    let cut: String = text.chars().take(keep.saturating_sub(1)).collect();
    (format!("{}…", cut.trim_end()), s)
}

/// `area` with `text` as its title, fitted to its width ([`fit_title`]); the area below it.
fn titled<'a>(area: &Svg<'a>, text: &str, size: u32) -> Result<Svg<'a>> {
    let (text, size) = fit_title(text, size, area.dim_in_pixel().0);
    Ok(area.titled(&text, (FONT, size))?)
}

/// Drops trailing zeros (and a trailing point) from a decimal mantissa.
fn trim_decimal(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// `area` with `text` as its title: on one line at `size` where it fits, else at 13 (10.5 px as
/// drawn) on as many lines as it needs, broken after its commas (a panel's cell label: "wall
/// repulsive, shifting wall band 0.0, density diffusion 0.0"); the area below it.
fn titled_wrapped<'a>(area: &Svg<'a>, text: &str, size: u32) -> Result<Svg<'a>> {
    let room = area.dim_in_pixel().0.saturating_sub(20) as f64;
    let fits = |t: &str, s: u32| t.chars().count() as f64 * GLYPH_W * s as f64 <= room;
    if fits(text, size) {
        return titled(area, text, size);
    }
    let s = size.min(13);
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for part in text.split(", ") {
        let longer = if line.is_empty() {
            part.to_string()
        } else {
            format!("{line}, {part}")
        };
        if line.is_empty() || fits(&format!("{longer},"), s) {
            line = longer;
        } else {
            lines.push(format!("{line},"));
            line = part.to_string();
        }
    }
    lines.push(line);
    let mut below = area.clone();
    for l in &lines {
        below = titled(&below, l, s)?;
    }
    Ok(below)
}

/// A number to 4 significant figures, plainly in [1e-2, 1e4) and as `1.25e-5` outside.
pub fn fmt_sig(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        trim_decimal(&format!("{v:.decimals$}")).to_owned()
    } else {
        let s = format!("{v:.3e}");
        let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{exp}", trim_decimal(mantissa))
    }
}

/// Tick labels for a linear axis over `[lo, hi]`: one notation along the whole axis,
/// scientific for very small or large magnitudes, and round-off near zero shown as "0".
fn tick_labels(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let span = hi - lo;
    let magnitude = lo.abs().max(hi.abs());
    let scientific = !(1e-2..1e4).contains(&magnitude);
    let decimals = (2 - span.log10().floor() as i32).clamp(0, 12) as usize;
    move |&v| {
        if v.abs() < 1e-9 * span {
            "0".to_owned()
        } else if scientific {
            let s = format!("{v:.3e}");
            let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
            format!("{}e{exp}", trim_decimal(mantissa))
        } else {
            trim_decimal(&format!("{v:.decimals$}")).to_owned()
        }
    }
}

/// A white SVG canvas of `size` pixels writing to `path`.
fn canvas(path: &Path, size: (u32, u32)) -> Result<Svg<'_>> {
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE)?;
    Ok(root)
}

/// Legend text, left-aligned and vertically centred on its anchor.
fn legend_text() -> TextStyle<'static> {
    TextStyle::from((FONT, LABEL_SIZE).into_font()).pos(Pos::new(HPos::Left, VPos::Center))
}

/// Writes the finished canvas to its file.
fn finish(root: Svg<'_>, path: &Path) -> Result<()> {
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    drop(root);
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    crate::records::write_atomic(path, svg::group_shapes(&text).as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// A canvas of `width` px for `n` panels, `cols` a row and `panel_h` px tall each, under a head
/// of `head_h` px with `title` at its top left: the canvas, the head (where a shared key goes)
/// and the panels' areas, row by row.
fn headed_grid<'a>(
    path: &'a Path,
    title: &str,
    width: u32,
    (head_h, panel_h): (u32, u32),
    (n, cols): (usize, usize),
) -> Result<(Svg<'a>, Svg<'a>, Vec<Svg<'a>>)> {
    let rows = n.div_ceil(cols).max(1);
    let root = canvas(path, (width, head_h + panel_h * rows as u32))?;
    let (head, body) = root.split_vertically(head_h);
    head.draw(&Text::new(
        title.to_string(),
        (10, 8),
        (FONT, TITLE_SIZE).into_font(),
    ))?;
    let panels = body.split_evenly((rows, cols));
    Ok((root, head, panels))
}

/// The log axis for the positive values `vs`: their range in whole decades, its lower end no
/// lower than 1e-8 and at least one decade long; `[1e-8, 1]` if there are none.
fn log_range(vs: &Extent) -> (f64, f64) {
    if vs.is_empty() {
        (1e-8, 1.0)
    } else {
        let lo = 10f64.powf(vs.lo.log10().floor()).max(1e-8);
        let hi = 10f64.powf(vs.hi.log10().ceil().min(300.0));
        (lo, hi.max(10.0 * lo))
    }
}

/// The consecutive points drawable on the value axis `[lo, hi]` (at a finite time), one line
/// per unbroken stretch.
fn stretches(points: impl IntoIterator<Item = Pt>, (lo, hi): (f64, f64)) -> Vec<Vec<Pt>> {
    let mut lines: Vec<Vec<Pt>> = vec![Vec::new()];
    for (t, v) in points {
        if t.is_finite() && (lo..=hi).contains(&v) {
            lines.last_mut().unwrap().push((t, v));
        } else if !lines.last().unwrap().is_empty() {
            lines.push(Vec::new());
        }
    }
    lines.retain(|l| !l.is_empty());
    lines
}

/// The names of the series that have no line to draw.
fn undrawn<'a>(names: impl IntoIterator<Item = &'a str>, lines: &[Vec<Vec<Pt>>]) -> Vec<String> {
    names
        .into_iter()
        .zip(lines)
        .filter(|(_, l)| l.is_empty())
        .map(|(name, _)| name.to_owned())
        .collect()
}

/// A marker on each stretch of a single point, which makes no line.
fn lone_points(lines: &[Vec<Pt>], c: RGBColor) -> impl Iterator<Item = Circle<Pt, i32>> + '_ {
    lines
        .iter()
        .filter(|l| l.len() == 1)
        .map(move |l| Circle::new(l[0], 3, c.filled()))
}

/// A chart of time `t` (s) against a log axis `v` on `area`, its mesh drawn, under `caption`
/// if there is one.
fn log_chart<'c, 'b>(
    area: &Svg<'b>,
    caption: Option<&str>,
    (t0, t1): (f64, f64),
    (lo, hi): (f64, f64),
    y_desc: &str,
) -> Result<LogChart<'c, 'b>> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70);
    if let Some(c) = caption {
        let (c, size) = fit_title(c, TITLE_SIZE, area.dim_in_pixel().0);
        builder.caption(c, (FONT, size));
    }
    let (bold, light) = log_ticks(lo, hi);
    let mut chart = builder.build_cartesian_2d(
        t0..t1,
        (lo..hi)
            .log_scale()
            .with_key_points(bold)
            .with_light_points(light),
    )?;
    let tf = tick_labels(t0, t1);
    let vf = |v: &f64| fmt_sig(*v);
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_desc)
        .x_label_formatter(&tf)
        .y_label_formatter(&vf)
        .label_style((FONT, LABEL_SIZE))
        .light_line_style(BLACK.mix(0.04))
        .max_light_lines(LIGHT_LINES)
        .draw()?;
    Ok(chart)
}

/// The width (px) a page shows a figure at, at most: the page's text column, less the
/// figure's margins. A figure drawn wider is scaled down, and its text with it.
pub const PAGE_FIGURE_WIDTH: u32 = 1170;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_axis_of_one_or_two_decades_is_labelled_at_1_2_and_5() {
        // One decade: 0.1, 0.2, 0.5 and 1, with 0.1 kept despite log10(0.1) > -1 in floats.
        let (bold, light) = super::log_ticks(0.1, 1.0);
        let close = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x / y - 1.0).abs() < 1e-12)
        };
        assert!(close(&bold, &[0.1, 0.2, 0.5, 1.0]), "{bold:?}");
        assert_eq!(light.len(), 10, "0.1-0.9 and 1: {light:?}");
        // Four decades: the decades alone.
        let (bold, _) = super::log_ticks(1e-4, 1.0);
        assert!(close(&bold, &[1e-4, 1e-3, 1e-2, 1e-1, 1.0]), "{bold:?}");
        // No range, no ticks.
        assert!(super::log_ticks(1.0, 1.0).0.is_empty());
    }

    #[test]
    fn number_formats() {
        assert_eq!(fmt_sig(0.01), "0.01");
        assert_eq!(fmt_sig(0.010000000000000002), "0.01");
        assert_eq!(fmt_sig(1.0), "1");
        assert_eq!(fmt_sig(22.5), "22.5");
        assert_eq!(fmt_sig(1.25e-5), "1.25e-5");
        assert_eq!(fmt_sig(0.0), "0");
        let f = tick_labels(0.0, 1e-3);
        assert_eq!(f(&2e-4), "2e-4");
        assert_eq!(f(&1e-25), "0");
        let f = tick_labels(0.0, 10.0);
        assert_eq!(f(&2.5), "2.5");
    }
}
