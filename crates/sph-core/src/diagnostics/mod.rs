//! What a run is judged by: errors against the analytic profile, particle disorder, FPM
//! conditioning of the correction, and the drift detector. All are computed from a [`System`] at sample times.

pub mod consistency;
pub mod drift;
pub mod spectrum;

use crate::system::System;
use serde::{Deserialize, Serialize};

pub use drift::{
    assess, loss_words, pct, running_median, secs, sig3, Accuracy, Assessment, Divergence,
    DriftChanges, DriftCriterion, DriftRise, DriftStatus, DriftVerdict, Trend, Watch,
};

/// One diagnostic sample at time t. For the parallel flows (the channel, Kolmogorov flow) the
/// errors are of v_x against v_x(y, t), over v0; for the Taylor-Green vortex they are of the
/// velocity vector against the exact field, over the current amplitude U e^{bt}, `vmax` is the
/// largest speed |v| and `vy_rms_rel` the RMS error of v_y.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// max_i |v_x,i - v_x(y_i, t)| / v0 over fluid particles.
    pub linf_rel: f64,
    /// RMS of (v_x,i - v_x(y_i, t)) / v0.
    pub rms_rel: f64,
    /// max_i v_x,i (m/s).
    pub vmax: f64,
    /// RMS of v_y,i / v0.
    pub vy_rms_rel: f64,
    /// Density range over fluid particles (kg/m^3).
    pub rho_min: f64,
    pub rho_max: f64,
    /// Disorder: standard deviation of the nearest-neighbour distances, over dx (0 on the lattice).
    pub disorder: f64,
    /// Smallest nearest-neighbour distance over dx.
    pub nn_min_rel: f64,
    /// RMS distance of the fluid particles from the lattice rows, over dx (0 on the lattice,
    /// about 0.29 when the rows are gone).
    pub row_deviation: f64,
    /// Zeroth-order consistency residual |sum_j W_ij V_j - 1|: max and mean over fluid.
    pub m0_max: f64,
    pub m0_mean: f64,
    /// First-order residual |sum_j (x_j - x_i) W_ij V_j| / h: max and mean over fluid.
    pub m1_max: f64,
    pub m1_mean: f64,
    /// CSPM, KGC, FPM: the largest condition number of the correction over fluid rows at the
    /// last step (0 for SPH).
    pub cond_max: f64,
    /// Its 99th percentile.
    pub cond_p99: f64,
    /// Fluid particles whose correction fell back to SPH at the last step.
    pub fell_back_now: u64,
    /// Fluid particle-steps that fell back to SPH so far.
    pub fallbacks: u64,
    /// The Taylor-Green vortex only: the L1 error of the speed, mean_i ||v_i| - |v(x_i, t)|| /
    /// mean_i |v(x_i, t)|, as PySPH's Taylor-Green example (`examples/taylor_green.py`, the
    /// code of Ramachandran & Puri 2019) reports it. Left out of the records of the other scenes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l1_speed: Option<f64>,
    /// In a record thinned to fewer samples: the largest L-inf error over the samples the
    /// run took since the previous kept one, this one included (the claims are checked on
    /// it, so that an error between kept samples is not lost). Left out of unthinned records.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linf_max: Option<f64>,
    /// The parallel flows: the banded error's largest growth away from the exact solution
    /// since the reference window ([`BandWatch`]), over v0; from the window's end on, and
    /// left out of the records of the other scenes and of those written before it was kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_rel: Option<f64>,
    /// The run's departure from its settled state (over the scale) on the L-inf error's
    /// tolerance scale, set by the drift detector once the run is judged
    /// ([`drift::Assessment::departure`]); `None` before any error is watched.
    pub departure: Option<f64>,
}

/// Take a sample of the current state.
pub fn sample(sys: &System) -> Sample {
    let p = &sys.p;
    let nf = p.n_fluid;
    let scene = &sys.cfg.scene;
    let t = sys.time();
    let v0 = scene.v0();
    let (mut linf, mut sq, mut vmax, mut vy2) = (0.0_f64, 0.0, f64::NEG_INFINITY, 0.0);
    let (mut rho_min, mut rho_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut l1_speed = None;
    let scale = if scene.parallel() {
        for i in 0..nf {
            let e = p.vx[i] - scene.vx(p.y[i], t);
            linf = linf.max(e.abs());
            sq += e * e;
            vmax = vmax.max(p.vx[i]);
            vy2 += p.vy[i] * p.vy[i];
        }
        v0
    } else {
        let (mut l1, mut speed_sum) = (0.0, 0.0);
        for i in 0..nf {
            let (u, v) = scene.velocity(p.x[i], p.y[i], t);
            let (ex, ey) = (p.vx[i] - u, p.vy[i] - v);
            let e2 = ex * ex + ey * ey;
            linf = linf.max(e2.sqrt());
            sq += e2;
            let speed = p.vx[i].hypot(p.vy[i]);
            vmax = vmax.max(speed);
            vy2 += ey * ey;
            let exact = u.hypot(v);
            l1 += (speed - exact).abs();
            speed_sum += exact;
        }
        l1_speed = Some(l1 / speed_sum);
        scene.amplitude(t)
    };
    for i in 0..nf {
        rho_min = rho_min.min(p.rho[i]);
        rho_max = rho_max.max(p.rho[i]);
    }
    let n = nf as f64;
    let nn = nearest_neighbour_distances(sys);
    let dx = scene.dx();
    let mean = nn.iter().sum::<f64>() / n;
    let var = nn.iter().map(|d| (d - mean) * (d - mean)).sum::<f64>() / n;
    let corrected = sys.scheme().corrects();
    let (cond_max, cond_p99) = if corrected {
        max_and_p99(&sys.conditioning()[..nf])
    } else {
        (0.0, 0.0)
    };
    let moments = consistency::moments(sys);
    // A NaN anywhere must show as NaN, not vanish in a max().
    let any_nan = p.vx[..nf].iter().any(|v| !v.is_finite())
        || (!scene.parallel() && p.vy[..nf].iter().any(|v| !v.is_finite()));
    Sample {
        t,
        linf_rel: if any_nan { f64::NAN } else { linf / scale },
        rms_rel: (sq / n).sqrt() / scale,
        vmax,
        vy_rms_rel: (vy2 / n).sqrt() / scale,
        rho_min,
        rho_max,
        disorder: var.sqrt() / dx,
        nn_min_rel: nn.iter().cloned().fold(f64::INFINITY, f64::min) / dx,
        row_deviation: consistency::row_deviation(sys),
        m0_max: moments.m0_max,
        m0_mean: moments.m0_mean,
        m1_max: moments.m1_max,
        m1_mean: moments.m1_mean,
        cond_max,
        cond_p99,
        fell_back_now: sys.fell_back()[..nf].iter().filter(|&&b| b).count() as u64,
        fallbacks: sys.counters.fallbacks,
        l1_speed,
        linf_max: None,
        band_rel: None,
        departure: None,
    }
}

/// The banded error of a parallel flow: in each of `ny` equal bands of y across the box (one
/// per lattice row), the mean of v_x,i - v_x(y_i, t) over the band's fluid particles, over v0
/// (NaN for an empty band; a particle outside the gap counts in the band at its edge). Each
/// particle is compared with the exact solution at its own height, so a band whose particles
/// move across it does not change its error by moving: what changes it is the flow. `None`
/// for a flow that is not parallel.
pub fn banded_error(sys: &System) -> Option<Vec<f64>> {
    let p = &sys.p;
    let scene = &sys.cfg.scene;
    if !scene.parallel() {
        return None;
    }
    let t = sys.time();
    let bands = scene.ny.max(1);
    let (mut sum, mut count) = (vec![0.0; bands], vec![0usize; bands]);
    for i in 0..p.n_fluid {
        let b = ((p.y[i] / scene.gap * bands as f64).floor().max(0.0) as usize).min(bands - 1);
        sum[b] += p.vx[i] - scene.vx(p.y[i], t);
        count[b] += 1;
    }
    let v0 = scene.v0();
    Some(
        sum.iter()
            .zip(&count)
            .map(|(&s, &c)| if c > 0 { s / c as f64 / v0 } else { f64::NAN })
            .collect(),
    )
}

/// What the drift detector watches of the banded error along a run: its mean in each band
/// over the criterion's reference window, then at each sample from the window's end the
/// largest growth of a band's error magnitude away from it, max_b (|B_b(t)| - |B_b,ref|). A
/// coherent change of the profile shows here though it moves the L-inf error (one particle's)
/// by less; a profile settling toward the exact solution gives a negative growth, never a
/// drift.
#[derive(Clone, Debug)]
pub struct BandWatch {
    from: f64,
    to: f64,
    sum: Vec<f64>,
    count: Vec<usize>,
    samples: usize,
    reference: Option<Vec<f64>>,
}

impl BandWatch {
    pub fn new(c: &drift::DriftCriterion) -> BandWatch {
        BandWatch {
            from: c.reference_from_s,
            to: c.reference_to_s,
            sum: Vec::new(),
            count: Vec::new(),
            samples: 0,
            reference: None,
        }
    }

    /// The growth at this sample (none before the window's end, or for a flow that is not
    /// parallel); call at every sample, in time order.
    pub fn observe(&mut self, sys: &System) -> Option<f64> {
        let eps = 1e-9;
        let t = sys.time();
        let b = banded_error(sys)?;
        if t >= self.from - eps && t <= self.to + eps && self.reference.is_none() {
            self.sum.resize(b.len(), 0.0);
            self.count.resize(b.len(), 0);
            for (k, &v) in b.iter().enumerate() {
                if v.is_finite() {
                    self.sum[k] += v;
                    self.count[k] += 1;
                }
            }
            self.samples += 1;
        }
        if t < self.to - eps {
            return None;
        }
        if self.reference.is_none() {
            // A band empty at some sample of the window is not compared.
            let r = (0..self.sum.len())
                .map(|k| {
                    if self.count[k] == self.samples && self.samples > 0 {
                        self.sum[k] / self.samples as f64
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            self.reference = Some(r);
        }
        // A band emptied since is not compared (a non-finite velocity shows in the L-inf
        // error, which every record keeps).
        let r = self.reference.as_ref()?;
        let growth = b
            .iter()
            .zip(r)
            .filter(|(v, r)| r.is_finite() && v.is_finite())
            .map(|(v, r)| v.abs() - r.abs())
            .fold(f64::NEG_INFINITY, f64::max);
        growth.is_finite().then_some(growth)
    }
}

/// Largest value and 99th percentile (nearest rank) of a set of condition numbers.
fn max_and_p99(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let k = ((0.99 * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1;
    (s[s.len() - 1], s[k])
}

/// Distance from each fluid particle to its nearest fluid neighbour (m), at the current
/// positions, from the neighbour list (its radius far exceeds any nearest-neighbour distance).
pub fn nearest_neighbour_distances(sys: &System) -> Vec<f64> {
    let p = &sys.p;
    (0..p.n_fluid)
        .map(|i| {
            let (fluid, _) = sys.nl.row_split(i);
            fluid
                .map(|e| {
                    let j = sys.nl.j[e] as usize;
                    let dx = sys.domain.wrap_dx(p.x[i] - p.x[j]);
                    let dy = sys.domain.wrap_dy(p.y[i] - p.y[j]);
                    (dx * dx + dy * dy).sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// A velocity profile at one time: every fluid particle's height, v_x and the analytic v_x.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    pub t: f64,
    pub y: Vec<f64>,
    pub vx: Vec<f64>,
    /// The analytic solution at each y (Morris et al. 1997, eq. 21), for the plots; not written to reports, where
    /// it is a function of `y` and `t`.
    #[serde(skip)]
    pub vx_exact: Vec<f64>,
}

/// The current profile.
pub fn profile(sys: &System) -> Profile {
    let p = &sys.p;
    let nf = p.n_fluid;
    let t = sys.time();
    Profile {
        t,
        y: p.y[..nf].to_vec(),
        vx: p.vx[..nf].to_vec(),
        vx_exact: p.y[..nf].iter().map(|&y| sys.cfg.scene.vx(y, t)).collect(),
    }
}

/// Particle positions at one time, fluid and wall apart.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub t: f64,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub wall_x: Vec<f64>,
    pub wall_y: Vec<f64>,
}

/// The current positions.
pub fn snapshot(sys: &System) -> Snapshot {
    let p = &sys.p;
    let nf = p.n_fluid;
    Snapshot {
        t: sys.time(),
        x: p.x[..nf].to_vec(),
        y: p.y[..nf].to_vec(),
        vx: p.vx[..nf].to_vec(),
        vy: p.vy[..nf].to_vec(),
        wall_x: p.x[nf..].to_vec(),
        wall_y: p.y[nf..].to_vec(),
    }
}
