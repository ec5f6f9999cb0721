//! Whether a run is still physical: checked after every update of the positions (the time step,
//! and any post-step such as particle shifting), so that the first offending particle is named at
//! the step it goes wrong.

use crate::particles::Particles;
use serde::{Deserialize, Serialize};

/// Whether the run is still physical.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Health {
    Ok,
    /// A position, velocity or density became NaN or infinite (fluid particle index).
    NonFinite {
        particle: usize,
    },
    /// A fluid particle crossed a wall plane.
    Escaped {
        particle: usize,
        y: f64,
    },
    /// A fluid density left the band of [`Limits::density_band`] (rho / rho0): the flow is no
    /// longer weakly compressible (Monaghan 1994 keeps rho within about 1 % of rho0).
    Density {
        particle: usize,
        rho_rel: f64,
    },
    /// A corrected scheme (CSPM, KGC, FPM) fell back to conventional SPH at more than
    /// [`Limits::max_fallback_fraction`] of the fluid in one step: the run is no longer the
    /// scheme it names (`particle`: the first that fell back).
    Fallbacks {
        particle: usize,
        count: usize,
    },
    /// The state's own stable step (Monaghan 1992: 0.25 h / (c + |v|) and 0.25 sqrt(h / |a|))
    /// fell below [`Limits::step_floor`] times the run's fixed dt: the step is no longer
    /// stable for the state (`particle`: the one that sets the limit).
    StepCollapse {
        particle: usize,
        limit: f64,
        dt: f64,
    },
}

impl Health {
    /// A stable name of what went wrong, for records and tests.
    pub fn kind(&self) -> &'static str {
        match self {
            Health::Ok => "ok",
            Health::NonFinite { .. } => "non-finite",
            Health::Escaped { .. } => "escaped",
            Health::Density { .. } => "density",
            Health::Fallbacks { .. } => "fallbacks",
            Health::StepCollapse { .. } => "step-collapse",
        }
    }

    /// The first offending fluid particle.
    pub fn particle(&self) -> Option<usize> {
        match *self {
            Health::Ok => None,
            Health::NonFinite { particle }
            | Health::Escaped { particle, .. }
            | Health::Density { particle, .. }
            | Health::Fallbacks { particle, .. }
            | Health::StepCollapse { particle, .. } => Some(particle),
        }
    }
}

impl std::fmt::Display for Health {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Health::Ok => write!(f, "ok"),
            Health::NonFinite { particle } => {
                write!(f, "non-finite state at fluid particle {particle}")
            }
            Health::Escaped { particle, y } => {
                write!(f, "fluid particle {particle} crossed a wall (y = {y:.6e} m)")
            }
            Health::Density { particle, rho_rel } => write!(
                f,
                "density out of band at fluid particle {particle} (rho / rho0 = {rho_rel:.4})"
            ),
            Health::Fallbacks { particle, count } => write!(
                f,
                "the correction fell back to SPH at {count} fluid particles in one step (first: {particle})"
            ),
            Health::StepCollapse {
                particle,
                limit,
                dt,
            } => write!(
                f,
                "the stable step fell to {limit:.3e} s at fluid particle {particle}, below the floor for dt = {dt:.3e} s"
            ),
        }
    }
}

/// A health read back from its sentence (as [`std::fmt::Display`] writes it, in the records'
/// `outcome`), with its numbers at the printed precision.
impl std::str::FromStr for Health {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        fn num<T: std::str::FromStr>(t: &str, s: &str) -> Result<T, String> {
            t.trim()
                .parse()
                .map_err(|_| format!("not a health sentence: {s:?}"))
        }
        let bad = || format!("not a health sentence: {s:?}");
        if s == "ok" {
            return Ok(Health::Ok);
        }
        if let Some(p) = s.strip_prefix("non-finite state at fluid particle ") {
            return Ok(Health::NonFinite {
                particle: num(p, s)?,
            });
        }
        if let Some(rest) = s.strip_prefix("fluid particle ") {
            let (p, y) = rest
                .strip_suffix(" m)")
                .and_then(|r| r.split_once(" crossed a wall (y = "))
                .ok_or_else(bad)?;
            return Ok(Health::Escaped {
                particle: num(p, s)?,
                y: num(y, s)?,
            });
        }
        if let Some(rest) = s.strip_prefix("density out of band at fluid particle ") {
            let (p, r) = rest
                .strip_suffix(')')
                .and_then(|r| r.split_once(" (rho / rho0 = "))
                .ok_or_else(bad)?;
            return Ok(Health::Density {
                particle: num(p, s)?,
                rho_rel: num(r, s)?,
            });
        }
        if let Some(rest) = s.strip_prefix("the correction fell back to SPH at ") {
            let (count, p) = rest
                .strip_suffix(')')
                .and_then(|r| r.split_once(" fluid particles in one step (first: "))
                .ok_or_else(bad)?;
            return Ok(Health::Fallbacks {
                particle: num(p, s)?,
                count: num(count, s)?,
            });
        }
        if let Some(rest) = s.strip_prefix("the stable step fell to ") {
            let (limit, rest) = rest.split_once(" s at fluid particle ").ok_or_else(bad)?;
            let (p, dt) = rest
                .strip_suffix(" s")
                .and_then(|r| r.split_once(", below the floor for dt = "))
                .ok_or_else(bad)?;
            return Ok(Health::StepCollapse {
                particle: num(p, s)?,
                limit: num(limit, s)?,
                dt: num(dt, s)?,
            });
        }
        Err(bad())
    }
}

/// The bounds of a sane state beyond finiteness and the walls. The defaults end only runs that
/// are already failing: no run of this harness's studies that did not blow up left 0.2-5 rho0
/// (the lowest, SPH with the Wendland C2 kernel, reaches 0.43 rho0: a wrong state that the
/// drift detector reports, not a blow-up), none fell back, and the step stays within its
/// limits. A study may tighten them to end its members sooner.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Allowed rho / rho0 (inclusive).
    pub density_band: (f64, f64),
    /// Largest fraction of the fluid that may fall back to SPH in one step.
    pub max_fallback_fraction: f64,
    /// The state's stable step must stay at least this fraction of dt.
    pub step_floor: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            density_band: (0.2, 5.0),
            max_fallback_fraction: 0.1,
            step_floor: 0.1,
        }
    }
}

/// The first fluid particle (by index) whose state is non-finite or outside 0 <= y <= gap.
pub fn check(p: &Particles, gap: f64) -> Health {
    // A vectorisable scan for any offender first; the search for the first one only then.
    let nf = p.n_fluid;
    let all_ok = crate::simd::all_ranges(nf, |r| {
        all_sound(
            &p.x[r.clone()],
            &p.y[r.clone()],
            &p.vx[r.clone()],
            &p.vy[r.clone()],
            &p.rho[r],
            gap,
        )
    });
    if all_ok {
        return Health::Ok;
    }
    for i in 0..nf {
        let (x, y) = (p.x[i], p.y[i]);
        if !(x.is_finite()
            && y.is_finite()
            && p.vx[i].is_finite()
            && p.vy[i].is_finite()
            && p.rho[i].is_finite())
        {
            return Health::NonFinite { particle: i };
        }
        if !(0.0..=gap).contains(&y) {
            return Health::Escaped { particle: i, y };
        }
    }
    Health::Ok
}

crate::simd::dispatched! {
    fn all_sound<>(x: &[f64], y: &[f64], vx: &[f64], vy: &[f64], rho: &[f64], gap: f64) -> bool
        => all_sound_for
}

/// Is every particle's state finite and 0 <= y <= gap? No early exit, so that it vectorises.
#[inline(always)]
fn all_sound_for<L: crate::simd::Lanes>(
    _: L,
    x: &[f64],
    y: &[f64],
    vx: &[f64],
    vy: &[f64],
    rho: &[f64],
    gap: f64,
) -> bool {
    let n = x.len();
    let (y, vx, vy, rho) = (&y[..n], &vx[..n], &vy[..n], &rho[..n]);
    x.iter()
        .zip(y)
        .zip(vx.iter().zip(vy))
        .zip(rho)
        .fold(true, |a, (((&x, &y), (&vx, &vy)), &r)| {
            a & x.is_finite()
                & vx.is_finite()
                & vy.is_finite()
                & r.is_finite()
                & (y >= 0.0)
                & (y <= gap)
        })
}

crate::simd::dispatched! {
    fn all_within<>(rho: &[f64], lo: f64, hi: f64) -> bool => all_within_for
}

/// Is every density within [lo, hi]? No early exit.
#[inline(always)]
fn all_within_for<L: crate::simd::Lanes>(_: L, rho: &[f64], lo: f64, hi: f64) -> bool {
    rho.iter().fold(true, |a, &r| a & (r >= lo) & (r <= hi))
}

crate::simd::dispatched! {
    fn all_steps_fine<>(ax: &[f64], ay: &[f64], h: &[f64], vx: &[f64], vy: &[f64], c: f64, s: f64)
        -> bool => all_steps_fine_for
}

/// Is every particle's stable step at least s? Squared forms, no roots: 0.25 sqrt(h / a) < s
/// <=> a > h / (16 s^2), and 0.25 h / (c + v) < s <=> (c + v) > h / (4 s), compared as
/// squares of v + c. No early exit.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn all_steps_fine_for<L: crate::simd::Lanes>(
    _: L,
    ax: &[f64],
    ay: &[f64],
    h: &[f64],
    vx: &[f64],
    vy: &[f64],
    c: f64,
    s: f64,
) -> bool {
    let n = ax.len();
    let (ay, h, vx, vy) = (&ay[..n], &h[..n], &vx[..n], &vy[..n]);
    ax.iter().zip(ay).zip(h.iter().zip(vx.iter().zip(vy))).fold(
        true,
        |ok, ((&ax, &ay), (&h, (&vx, &vy)))| {
            let a2 = ax * ax + ay * ay;
            let bound_a = h / (16.0 * s * s);
            let v2 = vx * vx + vy * vy;
            let bound_v = h / (4.0 * s) - c;
            ok & (a2 <= bound_a * bound_a) & (bound_v > 0.0) & (v2 <= bound_v * bound_v)
        },
    )
}

/// The first fluid particle (by index) whose density is outside `band` times `rho0`.
pub fn density(p: &Particles, rho0: f64, band: (f64, f64)) -> Health {
    let (lo, hi) = (band.0 * rho0, band.1 * rho0);
    let nf = p.n_fluid;
    let inside = crate::simd::all_ranges(nf, |r| all_within(&p.rho[r], lo, hi));
    if inside {
        return Health::Ok;
    }
    match p.rho[..nf].iter().position(|&r| !(lo..=hi).contains(&r)) {
        Some(i) => Health::Density {
            particle: i,
            rho_rel: p.rho[i] / rho0,
        },
        None => Health::Ok,
    }
}

/// The state's stable step (Monaghan 1992): min over the fluid of 0.25 h / (c + |v|) and
/// 0.25 sqrt(h / |a|); `Ok` while it is at least `floor` dt.
pub fn step(p: &Particles, ax: &[f64], ay: &[f64], c: f64, dt: f64, floor: f64) -> Health {
    let nf = p.n_fluid;
    let limit_at = |i: usize| {
        let v = p.vx[i].hypot(p.vy[i]);
        let a = ax[i].hypot(ay[i]);
        let acoustic = 0.25 * p.h[i] / (c + v);
        let force = if a > 0.0 {
            0.25 * (p.h[i] / a).sqrt()
        } else {
            f64::INFINITY
        };
        acoustic.min(force)
    };
    let s = floor * dt;
    let fine = crate::simd::all_ranges(nf, |r| {
        all_steps_fine(
            &ax[r.clone()],
            &ay[r.clone()],
            &p.h[r.clone()],
            &p.vx[r.clone()],
            &p.vy[r],
            c,
            s,
        )
    });
    if fine {
        return Health::Ok;
    }
    match (0..nf).find(|&i| limit_at(i) < s) {
        Some(i) => Health::StepCollapse {
            particle: i,
            limit: limit_at(i),
            dt,
        },
        None => Health::Ok,
    }
}

impl Limits {
    /// Check every field against its allowed range.
    pub fn validate(&self) -> Result<(), crate::error::ConfigError> {
        let (lo, hi) = self.density_band;
        crate::error::ConfigError::check(
            lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < 1.0 && hi > 1.0 && hi <= 100.0,
            "limits.density_band",
            format!("[{lo}, {hi}]"),
            "[lo, hi] with 0 < lo < 1 < hi <= 100 (rho / rho0)",
        )?;
        crate::error::ConfigError::check(
            (0.0..=1.0).contains(&self.max_fallback_fraction),
            "limits.max_fallback_fraction",
            self.max_fallback_fraction,
            "0..=1 (of the fluid, in one step)",
        )?;
        crate::error::ConfigError::check(
            (0.0..=100.0).contains(&self.step_floor),
            "limits.step_floor",
            self.step_floor,
            "0..=100 (the state's stable step over dt; 0 is off)",
        )
    }
}
