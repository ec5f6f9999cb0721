//! SVG figures: velocity profiles (the paper's Fig. 3), particle positions with optional
//! velocity vectors (Figs. 4 and 8) and errors against time.
//!
//! Plotters runs without a font engine: the SVG backend writes `<text>` elements and leaves the
//! glyphs to the viewer, so no system fonts are needed. Non-finite data are skipped, never
//! drawn; a series with no finite point at all is named in the caption.

use anyhow::{Context, Result};
use plotters::coord::combinators::{BindKeyPoints, WithKeyPoints};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use sph_core::diagnostics::{Profile, Sample, Snapshot};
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
    crate::records::write_atomic(path, group_shapes(&text).as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// The SVG text with each run of two or more consecutive shape lines (`<circle>`, `<rect>`,
/// `<polyline>`, `<line>`) of one tag and one style (every attribute but the geometry) written
/// more briefly, the same picture: filled dots of one radius, unfilled polylines and lines (a
/// grid's) as one `<path>`, other runs as one `<g>` carrying the style, the shapes keeping only
/// their geometry. A particle costs about 11 bytes instead of 85, a grid line 14 instead of 90.
pub fn group_shapes(svg: &str) -> String {
    // The geometry attributes of each tag grouped.
    fn geometry(tag: &str) -> Option<&'static [&'static str]> {
        match tag {
            "circle" => Some(&["cx", "cy", "r"]),
            "rect" => Some(&["x", "y", "width", "height"]),
            "polyline" => Some(&["points"]),
            "line" => Some(&["x1", "y1", "x2", "y2"]),
            _ => None,
        }
    }
    // (tag, geometry attributes, style attributes) of a one-line shape element, if every
    // attribute is a plain name="value" and all of the tag's geometry is there.
    fn split(line: &str) -> Option<(&str, String, String)> {
        let body = line.trim().strip_prefix('<')?.strip_suffix("/>")?;
        let (tag, mut rest) = body.split_once(' ')?;
        let names = geometry(tag)?;
        let (mut geo, mut style) = (Vec::new(), Vec::new());
        loop {
            rest = rest.trim_start();
            if rest.is_empty() {
                break;
            }
            let (name, after) = rest.split_once("=\"")?;
            if name.contains(|c: char| c.is_whitespace() || c == '"') {
                return None;
            }
            let (value, tail) = after.split_once('"')?;
            let attr = &rest[..name.len() + 2 + value.len() + 1];
            if names.contains(&name) {
                geo.push(attr);
            } else {
                style.push(attr);
            }
            rest = tail;
        }
        (geo.len() == names.len()).then(|| (tag, geo.join(" "), style.join(" ")))
    }
    // The value of attribute `name` in `attrs` (name="value" pairs separated by spaces).
    fn attr<'a>(attrs: &'a str, name: &str) -> Option<&'a str> {
        let k = attrs
            .match_indices(&format!("{name}=\""))
            .find(|(k, _)| *k == 0 || attrs.as_bytes()[k - 1] == b' ')?
            .0;
        let v = &attrs[k + name.len() + 2..];
        v.split_once('"').map(|(v, _)| v)
    }
    // A run as one <path>, where it draws the same: filled dots of one radius as zero-length
    // round-capped strokes of width 2r (SVG 1.1, 11.4: a zero-length subpath with round caps is
    // a disc); unfilled polylines as the subpaths of one path.
    fn as_path(tag: &str, style: &str, run: &[(&str, String)]) -> Option<String> {
        let other = |skip: &[&str]| -> String {
            style
                .split(" ")
                .filter(|a| !skip.iter().any(|k| a.starts_with(&format!("{k}=\""))))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let mut d = String::new();
        match tag {
            "circle" => {
                let fill = attr(style, "fill")?;
                if fill == "none" || attr(style, "stroke").is_some_and(|s| s != "none") {
                    return None;
                }
                let r = attr(&run[0].1, "r")?;
                for (_, geo) in run {
                    if attr(geo, "r")? != r {
                        return None;
                    }
                    d += &format!("M{} {}h0", attr(geo, "cx")?, attr(geo, "cy")?);
                }
                let width = 2.0 * r.parse::<f64>().ok()?;
                Some(format!(
                    "<path {} fill=\"none\" stroke=\"{fill}\" stroke-width=\"{width}\" stroke-linecap=\"round\" d=\"{d}\"/>\n",
                    other(&["fill", "stroke", "stroke-width"])
                ))
            }
            "polyline" => {
                if attr(style, "fill") != Some("none") {
                    return None;
                }
                for (_, geo) in run {
                    let pts: Vec<&str> = attr(geo, "points")?.split_whitespace().collect();
                    for (k, p) in pts.iter().enumerate() {
                        let (x, y) = p.split_once(',')?;
                        d += &format!("{}{x} {y}", if k == 0 { 'M' } else { 'L' });
                    }
                }
                Some(format!("<path {style} d=\"{d}\"/>\n"))
            }
            "line" => {
                if attr(style, "fill").is_some() {
                    return None;
                }
                for (_, geo) in run {
                    d += &format!(
                        "M{} {}L{} {}",
                        attr(geo, "x1")?,
                        attr(geo, "y1")?,
                        attr(geo, "x2")?,
                        attr(geo, "y2")?
                    );
                }
                Some(format!("<path {style} fill=\"none\" d=\"{d}\"/>\n"))
            }
            _ => None,
        }
    }
    let mut out = String::with_capacity(svg.len());
    // The current run: its (tag, style), its original lines and their geometry-only forms.
    let mut key: Option<(String, String)> = None;
    let mut run: Vec<(&str, String)> = Vec::new();
    let flush =
        |out: &mut String, key: &Option<(String, String)>, run: &mut Vec<(&str, String)>| {
            match (run.len(), key) {
                (0, _) => {}
                (1, _) | (_, None) => {
                    for (line, _) in run.iter() {
                        out.push_str(line);
                        out.push('\n');
                    }
                }
                (_, Some((tag, style))) => {
                    if let Some(path) = as_path(tag, style, run) {
                        out.push_str(&path);
                    } else {
                        out.push_str(&format!("<g {style}>\n"));
                        for (_, geo) in run.iter() {
                            out.push_str(&format!("<{tag} {geo}/>\n"));
                        }
                        out.push_str("</g>\n");
                    }
                }
            }
            run.clear();
        };
    for line in svg.lines() {
        match split(line) {
            Some((tag, geo, style)) => {
                let k = (tag.to_string(), style);
                if key.as_ref() != Some(&k) {
                    flush(&mut out, &key, &mut run);
                    key = Some(k);
                }
                run.push((line, geo));
            }
            None => {
                flush(&mut out, &key, &mut run);
                key = None;
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    flush(&mut out, &key, &mut run);
    out
}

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

/// Errors against time on a logarithmic axis.
///
/// Lines for `linf_rel` ("L∞ error / v0"), `rms_rel` ("RMS error / v0"), `vy_rms_rel`
/// ("RMS v_y / v0") and `disorder` ("NN-distance spread / dx"). Values that are zero,
/// negative or non-finite cannot sit on a log axis and break the line instead (the t = 0
/// sample is exactly 0). The range covers the data in whole decades, its lower end no
/// lower than 1e-8. `onset` adds a vertical dashed line "drift onset", `threshold` a
/// horizontal dotted line, the drift detector's departure tolerance.
pub fn errors_svg(
    path: &Path,
    title: &str,
    samples: &[Sample],
    onset: Option<f64>,
    threshold: Option<f64>,
) -> Result<()> {
    let series: [(&str, Field); 5] = [
        ("L∞ error / v0", |s| s.linf_rel),
        ("departure from the settled state / v0", |s| {
            s.departure.unwrap_or(f64::NAN)
        }),
        ("RMS error / v0", |s| s.rms_rel),
        ("RMS v_y / v0", |s| s.vy_rms_rel),
        ("NN-distance spread / dx", |s| s.disorder),
    ];
    time_series_svg(
        path,
        title,
        samples,
        &series,
        "relative error",
        onset,
        threshold,
    )
}

/// Consistency and disorder against time on a log axis, with the L-infinity error beside them,
/// so one can see the distribution and the discrete moments go before the velocity does: the
/// moment residuals of the plain SPH sums (|sum W V - 1| and |sum (x_j - x_i) W V| / h, means
/// over fluid particles: the maxima sit at the truncated wall rows and barely move), the
/// NN-distance spread, the RMS distance of the particles from the lattice rows, and, for corrected schemes (CSPM, KGC, FPM), the correction's condition number's 99th percentile / 1e3.
pub fn consistency_svg(
    path: &Path,
    title: &str,
    samples: &[Sample],
    onset: Option<f64>,
) -> Result<()> {
    let mut series: Vec<(&str, Field)> = vec![
        ("L∞ error / v0", |s| s.linf_rel),
        ("mean |Σ W V - 1|", |s| s.m0_mean),
        ("mean |Σ (x_j - x_i) W V| / h", |s| s.m1_mean),
        ("NN-distance spread / dx", |s| s.disorder),
        ("RMS distance from lattice rows / dx", |s| s.row_deviation),
    ];
    // Only an FPM run has moment matrices to report.
    if samples.iter().any(|s| s.cond_p99 > 0.0) {
        series.push(("correction cond p99 / 1e3", |s| s.cond_p99 / 1e3));
    }
    time_series_svg(
        path,
        title,
        samples,
        &series,
        "relative measure",
        onset,
        None,
    )
}

/// A sample field plotted against time.
type Field = fn(&Sample) -> f64;

/// Series of sample fields against time on a log axis, with an optional onset line and
/// threshold.
fn time_series_svg(
    path: &Path,
    title: &str,
    samples: &[Sample],
    series: &[(&str, Field)],
    y_desc: &str,
    onset: Option<f64>,
    threshold: Option<f64>,
) -> Result<()> {
    let onset = onset.filter(|t| t.is_finite());
    let threshold = threshold.filter(|v| v.is_finite() && *v > 0.0);

    let (mut ts, mut vs) = (Extent::EMPTY, Extent::EMPTY);
    for s in samples {
        ts.add(s.t);
        for (_, f) in series {
            let v = f(s);
            if v > 0.0 && s.t.is_finite() {
                vs.add(v);
            }
        }
    }
    if let Some(t) = onset {
        ts.add(t);
    }
    if let Some(v) = threshold {
        vs.add(v);
    }
    let (t0, t1) = ts.range(0.0, (0.0, 1.0));
    let (lo, hi) = log_range(&vs);

    let runs: Vec<Vec<Vec<Pt>>> = series
        .iter()
        .map(|(_, f)| stretches(samples.iter().map(|s| (s.t, f(s))), (lo, hi)))
        .collect();
    let mut missing = undrawn(series.iter().map(|(name, _)| *name), &runs);
    if samples.is_empty() {
        missing = vec!["no samples".to_owned()];
    }

    let root = canvas(path, (900, 560))?;
    let mut chart = log_chart(
        &root,
        Some(&caption(title, &missing)),
        (t0, t1),
        (lo, hi),
        y_desc,
    )?;

    for (i, ((name, _), runs)) in series.iter().zip(&runs).enumerate() {
        let style = colour(i).stroke_width(2);
        chart
            .draw_series(runs.iter().map(|r| PathElement::new(r.clone(), style)))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        chart.draw_series(lone_points(runs, colour(i)))?;
    }
    let dashed = |len: i32, gap: i32| {
        let style = BLACK.stroke_width(1);
        move |(x, y): (i32, i32)| DashedPathElement::new(vec![(x, y), (x + 20, y)], len, gap, style)
    };
    if let Some(t) = onset {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(t, lo), (t, hi)],
                8,
                5,
                BLACK.stroke_width(1),
            ))?
            .label(format!("drift onset (t = {} s)", fmt_sig(t)))
            .legend(dashed(8, 5));
    }
    if let Some(v) = threshold {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(t0, v), (t1, v)],
                2,
                4,
                BLACK.stroke_width(1),
            ))?
            .label(format!("departure tolerance ({})", fmt_sig(v)))
            .legend(dashed(2, 4));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, LABEL_SIZE))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    finish(root, path)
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

/// The dash (length, gap) of the i-th series: none for the first ten, whose colours are all
/// different, then another dash for each further ten that repeats them.
fn dash(i: usize) -> Option<(i32, i32)> {
    const DASHES: [(i32, i32); 3] = [(8, 5), (2, 4), (14, 4)];
    match i / PALETTE.len() {
        0 => None,
        k => Some(DASHES[(k - 1) % DASHES.len()]),
    }
}

/// A line through `pts` in the i-th series' colour and [`dash`].
fn draw_line<C: CoordTranslate>(
    area: &DrawingArea<SVGBackend<'_>, C>,
    pts: &[C::From],
    i: usize,
) -> Result<()>
where
    C::From: Clone,
{
    let style = colour(i).stroke_width(2);
    match dash(i) {
        None => area.draw(&PathElement::new(pts.to_vec(), style))?,
        Some((len, gap)) => area.draw(&DashedPathElement::new(
            pts.iter().cloned(),
            len,
            gap,
            style,
        ))?,
    }
    Ok(())
}

/// Several runs' L-infinity error against time on one log axis (a parameter study): one line
/// per run, coloured from the palette (and dashed after the 10th so lines stay distinguishable),
/// each named in a legend; a run whose series has no finite positive point is named in the caption
/// as missing, like the other plots do. `series` is (label, Vec<(t, value)>).
///
/// The axes are those of [`errors_svg`]: values that are zero, negative or non-finite break
/// the line, and the value range covers the data in whole decades down to 1e-8 at the lowest.
/// The time axis spans every finite time given. The legend is a column right of the plot, one
/// row per drawn run; the canvas grows taller to fit it (about 40 runs stay readable).
pub fn runs_svg(
    path: &Path,
    title: &str,
    y_desc: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<()> {
    const PLOT_W: u32 = 900;
    const PLOT_H: u32 = 560;
    const TITLE_H: u32 = 40;
    const MARGIN: u32 = 15;
    const ROW_H: u32 = 20;
    const SAMPLE_W: i32 = 30;
    const TEXT_GAP: i32 = 8;

    let (mut ts, mut vs) = (Extent::EMPTY, Extent::EMPTY);
    for &(t, v) in series.iter().flat_map(|(_, pts)| pts) {
        ts.add(t);
        if v > 0.0 && t.is_finite() {
            vs.add(v);
        }
    }
    let (t0, t1) = ts.range(0.0, (0.0, 1.0));
    let (lo, hi) = log_range(&vs);

    let lines: Vec<Vec<Vec<Pt>>> = series
        .iter()
        .map(|(_, pts)| stretches(pts.iter().copied(), (lo, hi)))
        .collect();
    let mut missing = undrawn(series.iter().map(|(name, _)| name.as_str()), &lines);
    if series.is_empty() {
        missing = vec!["no runs".to_owned()];
    }
    let drawn: Vec<usize> = (0..series.len())
        .filter(|&i| !lines[i].is_empty())
        .collect();

    let legend_w = drawn
        .iter()
        .map(|&i| series[i].0.chars().count())
        .max()
        .map_or(0, |n| {
            let text_w = (n as f64 * GLYPH_W * LABEL_SIZE as f64).ceil() as u32;
            2 * MARGIN + (SAMPLE_W + TEXT_GAP) as u32 + text_w
        });
    let legend_h = TITLE_H + 2 * MARGIN + drawn.len() as u32 * ROW_H;
    let root = canvas(path, (PLOT_W + legend_w, PLOT_H.max(legend_h)))?;
    let body = titled(&root, &caption(title, &missing), TITLE_SIZE)?;
    let (plot, legend) = body.split_horizontally(PLOT_W);
    let mut chart = log_chart(&plot, None, (t0, t1), (lo, hi), y_desc)?;

    for (i, runs) in lines.iter().enumerate() {
        for run in runs {
            draw_line(chart.plotting_area(), run, i)?;
        }
        chart.draw_series(lone_points(runs, colour(i)))?;
    }
    let text = legend_text();
    let x = MARGIN as i32;
    for (row, &i) in drawn.iter().enumerate() {
        let y = (MARGIN + row as u32 * ROW_H + ROW_H / 2) as i32;
        draw_line(&legend, &[(x, y), (x + SAMPLE_W, y)], i)?;
        legend.draw(&Text::new(
            series[i].0.as_str(),
            (x + SAMPLE_W + TEXT_GAP, y),
            text.clone(),
        ))?;
    }
    finish(root, path)
}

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
/// the axis), four panels a row, each titled with its group.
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

/// A heat map over two axes: one cell per (x, y) value pair, shaded from white (0) to dark blue
/// (`vmax`) and labelled with its value; a cell without a value is grey and says "n/a".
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
            // The cell's white outline: `sphx check-pages` counts these as the drawn cells.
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

/// A sequential colour from light yellow (0) through green to dark blue (1), after viridis
/// (readable in grey and to colour-blind readers).
fn heat_colour(f: f64) -> RGBColor {
    const STOPS: [(f64, (u8, u8, u8)); 5] = [
        (0.0, (253, 231, 37)),
        (0.25, (94, 201, 98)),
        (0.5, (33, 145, 140)),
        (0.75, (59, 82, 139)),
        (1.0, (68, 1, 84)),
    ];
    let f = f.clamp(0.0, 1.0);
    let k = STOPS
        .iter()
        .rposition(|(x, _)| *x <= f)
        .unwrap_or(0)
        .min(STOPS.len() - 2);
    let ((fa, a), (fb, b)) = (STOPS[k], STOPS[k + 1]);
    let t = (f - fa) / (fb - fa);
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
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

    use super::*;

    const GAP: f64 = 1e-3;
    const WIDTH: f64 = 0.5e-3;
    const V0: f64 = 1.25e-5;

    /// Steady Poiseuille profile, growing in time like 1 - exp(-t).
    fn exact(y: f64, t: f64) -> f64 {
        4.0 * V0 * y * (GAP - y) / (GAP * GAP) * (1.0 - (-t).exp())
    }

    fn read_svg(path: &Path) -> String {
        let s = std::fs::read_to_string(path).expect("svg written");
        assert!(
            s.starts_with("<svg") || s.starts_with("<?xml"),
            "{}",
            &s[..80]
        );
        assert!(s.trim_end().ends_with("</svg>"));
        s
    }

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

    fn sample(t: f64, e: f64) -> Sample {
        Sample {
            t,
            linf_rel: 3.0 * e,
            rms_rel: e,
            vmax: V0,
            vy_rms_rel: 0.1 * e,
            rho_min: 999.0,
            rho_max: 1001.0,
            disorder: 0.5 * e,
            nn_min_rel: 0.9,
            row_deviation: 0.2 * e,
            m0_max: 0.3,
            m0_mean: 0.05,
            m1_max: 0.2 * e,
            m1_mean: 0.02 * e,
            cond_max: 0.0,
            cond_p99: 0.0,
            fell_back_now: 0,
            fallbacks: 0,
            l1_speed: None,
            linf_max: None,
            band_rel: None,
            departure: Some(0.2 * e),
        }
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

    #[test]
    fn errors_plot() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("errors.svg");
        let mut samples: Vec<Sample> = (0..50)
            .map(|k| sample(0.2 * k as f64, 1e-4 * (0.3 * k as f64).exp()))
            .collect();
        samples[10].rms_rel = f64::NAN;
        samples[20].linf_rel = f64::INFINITY;
        samples[30].disorder = -1.0;
        errors_svg(&path, "Error history", &samples, Some(6.0), Some(0.05)).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("Error history"));
        assert!(s.contains("L∞ error / v0"));
        assert!(s.contains("drift onset"));
        assert!(s.contains("departure tolerance"));
        assert!(s.contains("departure from the settled state"));
        assert!(s.contains("t (s)"));
    }

    #[test]
    fn consistency_plot() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("consistency.svg");
        let samples: Vec<Sample> = (0..50)
            .map(|k| sample(0.2 * k as f64, 1e-4 * (0.3 * k as f64).exp()))
            .collect();
        consistency_svg(&path, "Consistency history", &samples, Some(6.0)).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("Consistency history"));
        assert!(s.contains("W V - 1"));
        assert!(s.contains("lattice rows"));
        assert!(s.contains("drift onset"));
        // An SPH run (condition number 0) has no conditioning series at all.
        assert!(!s.contains("correction cond") && !s.contains("no finite data"));
    }

    #[test]
    fn errors_plot_all_nan_and_empty() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nan.svg");
        let samples: Vec<Sample> = (0..5).map(|k| sample(k as f64, f64::NAN)).collect();
        errors_svg(&path, "NaN run", &samples, Some(f64::NAN), Some(0.1)).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("no finite data: L∞ error / v0"));
        let path = dir.path().join("empty.svg");
        errors_svg(&path, "nothing", &[], None, None).unwrap();
        assert!(read_svg(&path).contains("no samples"));
    }

    /// One run's error history: exponential growth from `e0`, from t = 0 where it is exactly 0.
    fn run(e0: f64) -> Vec<(f64, f64)> {
        (0..50)
            .map(|k| {
                let t = 0.2 * k as f64;
                (t, if k == 0 { 0.0 } else { e0 * (0.3 * t).exp() })
            })
            .collect()
    }

    #[test]
    fn runs_plot() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.svg");
        let mut holey = run(1e-3);
        holey[10].1 = f64::NAN;
        holey[20].1 = -1.0;
        holey[30].0 = f64::INFINITY;
        let nan: Vec<(f64, f64)> = (0..20).map(|k| (k as f64, f64::NAN)).collect();
        let series = [
            ("dx = 50 µm".to_owned(), run(1e-5)),
            ("dx = 25 µm (blown up)".to_owned(), nan),
            ("dx = 12.5 µm".to_owned(), holey),
        ];
        runs_svg(&path, "Resolution study", "L∞ error / v0", &series).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("Resolution study"));
        assert!(s.contains("dx = 50 µm"));
        assert!(s.contains("dx = 12.5 µm"));
        assert!(s.contains("no finite data: dx = 25 µm (blown up)"));
        assert!(s.contains("L∞ error / v0"));
        assert!(s.contains("t (s)"));
    }

    #[test]
    fn runs_plot_many_and_empty() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("many.svg");
        let series: Vec<(String, Vec<(f64, f64)>)> = (0..40)
            .map(|k| (format!("run {k}"), run(1e-6 * (k + 1) as f64)))
            .collect();
        runs_svg(&path, "Forty runs", "L∞ error / v0", &series).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("run 0") && s.contains("run 39"));
        assert!(!s.contains("no finite data"));
        // Solid while the colours last, then another dash for each further round of them.
        let n = PALETTE.len();
        assert_eq!(dash(n - 1), None);
        assert_ne!(dash(n), None);
        assert_ne!(dash(n), dash(2 * n));

        let path = dir.path().join("empty.svg");
        runs_svg(&path, "nothing", "L∞ error / v0", &[]).unwrap();
        let s = read_svg(&path);
        assert!(s.contains("nothing (no finite data: no runs)"));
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
    let n = panels.len().max(1) as u32;
    // One panel carries its own legend; several share one key above them, and fit the width
    // a page shows a figure at (PAGE_FIGURE_WIDTH), so that their text is read at its size.
    let shared = n > 1;
    let (root, body) = if shared {
        let root = canvas(path, (PAGE_FIGURE_WIDTH, 540))?;
        let (head, body) = root.split_vertically(70);
        head.draw(&Text::new(
            title.to_string(),
            (10, 8),
            (FONT, TITLE_SIZE).into_font(),
        ))?;
        draw_key(&head, &panels[0].series, 50)?;
        (root, body)
    } else {
        let root = canvas(path, (560, 600))?;
        let body = titled(&root, title, TITLE_SIZE)?;
        (root, body)
    };
    for (panel, area) in panels.iter().zip(body.split_evenly((1, n as usize))) {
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

/// The width (px) a page shows a figure at, at most: the page's text column, less the
/// figure's margins. A figure drawn wider is scaled down, and its text with it.
pub const PAGE_FIGURE_WIDTH: u32 = 1170;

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
    let cols = 2usize;
    let rows = panels.len().div_ceil(cols).max(1);
    let root = canvas(path, (1200, 60 + 380 * rows as u32))?;
    let (head, body) = root.split_vertically(60);
    head.draw(&Text::new(
        title.to_string(),
        (10, 8),
        (FONT, TITLE_SIZE).into_font(),
    ))?;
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

    for (p, area) in panels.iter().zip(body.split_evenly((rows, cols))) {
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
    let cols = 2usize;
    let rows = panels.len().div_ceil(cols).max(1);
    let root = canvas(path, (PAGE_FIGURE_WIDTH, 70 + 300 * rows as u32))?;
    let (head, body) = root.split_vertically(70);
    head.draw(&Text::new(
        title.to_string(),
        (10, 8),
        (FONT, TITLE_SIZE).into_font(),
    ))?;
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

    for (p, area) in panels.iter().zip(body.split_evenly((rows, cols))) {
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
