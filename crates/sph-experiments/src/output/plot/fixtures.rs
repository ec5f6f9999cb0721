//! What the figures' tests share: a channel's sizes, its analytic profile, a sample of a run
//! and the check that a figure was written whole.

use sph_core::diagnostics::Sample;
use std::path::Path;

pub(super) const GAP: f64 = 1e-3;
pub(super) const WIDTH: f64 = 0.5e-3;
pub(super) const V0: f64 = 1.25e-5;

/// Steady Poiseuille profile, growing in time like 1 - exp(-t).
pub(super) fn exact(y: f64, t: f64) -> f64 {
    4.0 * V0 * y * (GAP - y) / (GAP * GAP) * (1.0 - (-t).exp())
}

/// The figure at `path`, checked to be a whole SVG document.
pub(super) fn read_svg(path: &Path) -> String {
    let s = std::fs::read_to_string(path).expect("svg written");
    assert!(
        s.starts_with("<svg") || s.starts_with("<?xml"),
        "{}",
        &s[..80]
    );
    assert!(s.trim_end().ends_with("</svg>"));
    s
}

/// The text of the figure's `<text>` elements, one entry each (plotters writes it on a line of
/// its own).
pub(super) fn text_lines(svg: &str) -> Vec<String> {
    let lines: Vec<&str> = svg.lines().collect();
    lines
        .windows(2)
        .filter(|w| w[0].starts_with("<text"))
        .map(|w| w[1].trim().to_string())
        .collect()
}

/// A sample at `t` whose errors and disorder scale with `e`.
pub(super) fn sample(t: f64, e: f64) -> Sample {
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
