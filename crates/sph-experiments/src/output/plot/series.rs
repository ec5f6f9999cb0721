//! Sample fields against time on a log axis: one run's errors and its consistency, and several
//! runs' errors on one chart.

use super::{
    canvas, caption, colour, finish, fmt_sig, legend_text, log_chart, log_range, lone_points,
    stretches, titled, undrawn, Extent, Pt, FONT, GLYPH_W, LABEL_SIZE, PALETTE, TITLE_SIZE,
};
use anyhow::Result;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use sph_core::diagnostics::Sample;
use std::path::Path;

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
pub(super) type Field = fn(&Sample) -> f64;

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

#[cfg(test)]
mod tests {
    use super::super::fixtures::{read_svg, sample};
    use super::*;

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
}
