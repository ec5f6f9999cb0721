//! `sphx drift FILE`: the harness's drift verdict for a run of any code. FILE is a CSV time
//! series with a header row naming its columns: `t` (s) and the L-inf error `linf_rel` (over
//! the reference speed), and any of `rms_rel`, `vy_rms_rel`, `band_rel` (the same scale),
//! `vmax_rel`, or `vmax` (m/s, with `--v0`). A non-finite value counts as the run lost at its sample.

use anyhow::Context;
use clap::Args;
use sph_core::diagnostics::{assess, DriftChanges, DriftCriterion, Watch};
use sph_core::scene::SceneKind;
use sph_core::ConfigError;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct DriftArgs {
    /// The CSV file.
    pub file: PathBuf,
    /// The reference speed (m/s) that `vmax` is divided by (the channel's v0 = F l^2 / (8 nu)).
    #[arg(long)]
    pub v0: Option<f64>,
    /// The scene whose criterion judges the series: the steady flows share one; the
    /// Taylor-Green vortex's is its own (errors over the current amplitude).
    #[arg(long, default_value = "poiseuille")]
    pub scene: SceneKind,
    /// A criterion parameter, FIELD=VALUE (for example departure_tol=0.02); repeatable.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// Print the verdict as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The criterion of the scene with the `--set` fields over it, validated.
fn criterion(a: &DriftArgs) -> anyhow::Result<DriftCriterion> {
    let mut changes = DriftChanges::default();
    for s in &a.set {
        let (k, x) = s.split_once('=').ok_or_else(|| ConfigError {
            field: "set",
            value: s.clone(),
            allowed: "FIELD=VALUE with FIELD a drift criterion parameter",
        })?;
        let x: f64 = x.trim().parse().map_err(|_| ConfigError {
            field: "set",
            value: s.clone(),
            allowed: "a number as VALUE",
        })?;
        if !changes.set(k.trim(), x) {
            return Err(ConfigError {
                field: "set",
                value: s.clone(),
                allowed: "developed_s, reference_from_s, reference_to_s, accuracy_tol, departure_tol, return_fraction, persist_s, trend_confidence, noise_z or frozen_below",
            }
            .into());
        }
    }
    let c = changes.over(DriftCriterion::for_scene(a.scene));
    c.validate()?;
    Ok(c)
}

/// The series of a CSV file as the detector reads it.
pub fn read_series(file: &std::path::Path, v0: Option<f64>) -> anyhow::Result<Vec<Watch>> {
    let bad = |value: String, allowed: &'static str| ConfigError {
        field: "FILE",
        value,
        allowed,
    };
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(file)
        .with_context(|| format!("reading {}", file.display()))?;
    let head: Vec<String> = rd.headers()?.iter().map(str::to_string).collect();
    let col = |name: &str| head.iter().position(|h| h == name);
    let (Some(t), Some(linf)) = (col("t"), col("linf_rel")) else {
        return Err(bad(
            format!("{} (columns: {})", file.display(), head.join(", ")),
            "a header row with `t` and `linf_rel` columns",
        )
        .into());
    };
    let (rms, vy, vmax_rel, vmax) = (
        col("rms_rel"),
        col("vy_rms_rel"),
        col("vmax_rel"),
        col("vmax"),
    );
    let band = col("band_rel");
    if vmax.is_some() && vmax_rel.is_none() {
        match v0 {
            Some(v) if v.is_finite() && v > 0.0 => {}
            _ => {
                return Err(ConfigError {
                    field: "v0",
                    value: v0.map_or("(none)".into(), |v| v.to_string()),
                    allowed: "a reference speed > 0 m/s, to divide the `vmax` column by",
                }
                .into())
            }
        }
    }
    let mut out: Vec<Watch> = Vec::new();
    for (i, row) in rd.records().enumerate() {
        let row = row.with_context(|| format!("{}: row {}", file.display(), i + 2))?;
        let num = |k: usize| -> anyhow::Result<f64> {
            let s = row.get(k).unwrap_or("");
            // NaN and inf are what a code writes for a run that blew up: read, then judged lost.
            s.parse::<f64>().map_err(|_| {
                bad(
                    format!(
                        "{}: row {}, column `{}`: {s:?}",
                        file.display(),
                        i + 2,
                        head[k]
                    ),
                    "a number in every cell",
                )
                .into()
            })
        };
        let w = Watch {
            t: num(t)?,
            linf_rel: num(linf)?,
            rms_rel: rms.map(num).transpose()?,
            vy_rms_rel: vy.map(num).transpose()?,
            vmax_rel: match (vmax_rel, vmax) {
                (Some(k), _) => Some(num(k)?),
                (None, Some(k)) => Some(num(k)? / v0.unwrap_or(f64::NAN)),
                _ => None,
            },
            band_rel: band.map(num).transpose()?,
        };
        if let Some(p) = out.last() {
            if w.t.partial_cmp(&p.t) != Some(std::cmp::Ordering::Greater) {
                return Err(bad(
                    format!(
                        "{}: row {}, t = {} after {}",
                        file.display(),
                        i + 2,
                        w.t,
                        p.t
                    ),
                    "times that increase row by row",
                )
                .into());
            }
        }
        out.push(w);
    }
    if out.len() < 2 {
        return Err(bad(file.display().to_string(), "at least two rows of samples").into());
    }
    Ok(out)
}

pub fn run(a: DriftArgs) -> anyhow::Result<()> {
    let c = criterion(&a)?;
    let series = read_series(&a.file, a.v0)?;
    let v = assess(&series, &c, None).verdict;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("{}: {}", a.file.display(), v.summary);
    println!(
        "  samples: {} from {} to {} s",
        series.len(),
        series[0].t,
        v.assessed_until_s
    );
    let scale = if c.decaying {
        "of the current amplitude"
    } else {
        "of v0"
    };
    if let (Some(s), Some(acc)) = (v.settled_s, &v.accuracy) {
        println!(
            "  settled from {s} s: median L-inf error {:.3} % {scale} (accurate within {} %)",
            100.0 * acc.reference_median,
            100.0 * c.accuracy_tol
        );
    }
    if let (Some(n), Some(tol)) = (v.noise, v.tolerance) {
        println!(
            "  L-inf noise sigma {:.3} %; tolerance {:.3} % above its lowest level since settling",
            100.0 * n,
            100.0 * tol
        );
    }
    if let Some(r) = &v.rise {
        println!(
            "  drift in `{}`: {:+.3} % per s, {:.3} % above its settled level at the end",
            r.channel,
            100.0 * r.rate_per_s,
            100.0 * r.size_at_end
        );
    }
    println!("  criterion: {}", v.criterion_text);
    Ok(())
}
