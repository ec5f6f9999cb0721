//! `sphx spectrum`: the linear stability of the semi-discrete scheme along a run. At each
//! requested time the run is paused, the Jacobian of the rates with respect to (v, rho) at the
//! frozen positions is formed ([`sph_core::diagnostics::spectrum::jacobian`]) and its
//! eigenvalues found with faer. A positive real part is a mode that grows in physical time
//! (independent of dt); its growth rate can be set against the error history of the run.

use crate::records::{write_json, Provenance, SCHEMA_VERSION};
use crate::run::Progress;
use anyhow::Context;
use faer::linalg::solvers::Eigen;
use faer::Mat;
use serde::Serialize;
use sph_core::diagnostics::{sample, spectrum::jacobian};
use sph_core::system::Health;
use sph_core::{ConfigError, RunConfig, System};
use std::path::Path;

/// The spectrum at one time.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct SpectrumAt {
    pub t: f64,
    /// L-inf error of v_x over v0 at t.
    pub linf_rel: f64,
    /// Largest real part of the eigenvalues (1/s).
    pub max_re: f64,
    /// Eigenvalues with real part above `tolerance` (growing modes).
    pub n_growing: usize,
    /// The eigenvalues with the five largest real parts, (re, im) in 1/s.
    pub top: Vec<(f64, f64)>,
    /// Most negative real part (1/s): the stiffest decay, for scale.
    pub min_re: f64,
    pub tolerance: f64,
    /// The fastest-growing mode's shape, if a mode grows.
    pub mode: Option<Mode>,
    pub wall_s: f64,
}

/// Where the fastest-growing eigenvector lives. Amplitudes are energy-like per particle:
/// |dv_x|^2 + |dv_y|^2 + (c / rho0)^2 |drho|^2.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Mode {
    pub growth_rate: f64,
    pub frequency: f64,
    /// Fraction of the amplitude in the velocities (the rest in the densities).
    pub velocity_fraction: f64,
    /// Effective number of particles carrying it, (sum a^2)^2 / sum a^4.
    pub participation: f64,
    /// The particle of largest amplitude: index, position over dx, h over dx.
    pub particle: usize,
    pub x_rel: f64,
    pub y_rel: f64,
    pub h_rel: f64,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct SpectrumReport {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub config: RunConfig,
    pub n_fluid: usize,
    /// Set if the run ended early (then later times are missing).
    pub outcome: String,
    pub times: Vec<SpectrumAt>,
}

/// Run `config` through `times` (s, ascending) and take the spectrum at each.
pub fn spectrum(
    config: RunConfig,
    times: &[f64],
    out: &Path,
    progress: &Progress,
) -> anyhow::Result<SpectrumReport> {
    let mut times = times.to_vec();
    times.sort_by(f64::total_cmp);
    if times
        .iter()
        .any(|t| !(t.is_finite() && (0.0..=1e4).contains(t)))
    {
        return Err(ConfigError {
            field: "times",
            value: format!("{times:?}"),
            allowed: "times in 0..=10000 s",
        }
        .into());
    }
    let mut sys = System::new(config)?;
    // Refuse what the probe cannot do before running to the first time.
    if config.density != sph_core::DensityModel::Continuity {
        return Err(ConfigError {
            field: "density",
            value: config.density.name().to_string(),
            allowed: "continuity (a linearisation in rho needs rho as a state)",
        }
        .into());
    }
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;
    let v0 = config.scene.v0();
    let end = times.last().map_or(0, |t| (t / config.dt).round() as u64);
    let bar = progress.bar("spectrum", end);
    let mut report = SpectrumReport {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        config,
        n_fluid: sys.p.n_fluid,
        outcome: "ok".to_string(),
        times: Vec::new(),
    };
    for &t in &times {
        let target = (t / config.dt).round() as u64;
        while sys.step < target && sys.health == Health::Ok {
            sys.advance();
            bar.set(sys.step);
        }
        if sys.health != Health::Ok {
            report.outcome = format!("{:?} at t = {:.3} s", sys.health, sys.time());
            break;
        }
        let start = std::time::Instant::now();
        let linf_rel = sample(&sys).linf_rel;
        let (n, jac) = jacobian(&mut sys, 1e-3 * v0, 1e-6 * config.scene.rho0)?;
        let m = Mat::from_fn(n, n, |r, c| jac[c * n + r]);
        let eig = Eigen::new_from_real(m.as_ref())
            .map_err(|e| anyhow::anyhow!("eigendecomposition at t = {t} s: {e:?}"))?;
        let raw: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let z = eig.S().column_vector()[k];
                (z.re, z.im)
            })
            .collect();
        let mut ev = raw.clone();
        ev.sort_by(|a, b| b.0.total_cmp(&a.0));
        let scale = ev.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max);
        let tolerance = 1e-9 * scale;
        let top = (0..n).max_by(|&a, &b| raw[a].0.total_cmp(&raw[b].0));
        let mode = top.filter(|&k| raw[k].0 > tolerance).map(|k| {
            let u = eig.U().col(k);
            let nf = n / 3;
            let c_rho = config.sound_speed() / config.scene.rho0;
            let amp: Vec<f64> = (0..nf)
                .map(|i| {
                    let (vx, vy, r) = (u[i], u[nf + i], u[2 * nf + i]);
                    vx.norm_sqr() + vy.norm_sqr() + c_rho * c_rho * r.norm_sqr()
                })
                .collect();
            let vel: f64 = (0..nf)
                .map(|i| u[i].norm_sqr() + u[nf + i].norm_sqr())
                .sum();
            let total: f64 = amp.iter().sum();
            let sq: f64 = amp.iter().map(|a| a * a).sum();
            let i = (0..nf)
                .max_by(|&a, &b| amp[a].total_cmp(&amp[b]))
                .unwrap_or(0);
            let dx = config.scene.dx();
            Mode {
                growth_rate: raw[k].0,
                frequency: raw[k].1,
                velocity_fraction: vel / total,
                participation: total * total / sq,
                particle: i,
                x_rel: sys.p.x[i] / dx,
                y_rel: sys.p.y[i] / dx,
                h_rel: sys.p.h[i] / dx,
            }
        });
        report.times.push(SpectrumAt {
            t: sys.time(),
            linf_rel,
            max_re: ev.first().map_or(f64::NAN, |z| z.0),
            n_growing: ev.iter().filter(|z| z.0 > tolerance).count(),
            top: ev.iter().take(5).cloned().collect(),
            min_re: ev.last().map_or(f64::NAN, |z| z.0),
            tolerance,
            mode,
            wall_s: start.elapsed().as_secs_f64(),
        });
        write_json(&out.join("spectrum.json"), &report)?;
    }
    bar.finish();
    write_json(&out.join("spectrum.json"), &report)?;
    Ok(report)
}
