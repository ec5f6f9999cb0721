//! The particle system of one run and its time step.
//!
//! One step (leap-frog, one rate evaluation):
//! 1. rebuild the neighbour list if any particle moved more than skin / 2 since the last build;
//! 2. evaluate the kernel once per listed pair ([`Pairs::update`], monomorphised per kernel);
//! 3. (density summation only) rho_i = sum_j m_j W_ij;
//! 4. pass 1, per row: velocity gradient and density rate (SPH eq. 14, or FPM eq. 22 after
//!    inverting the particle's moment matrix);
//! 5. stress per particle (eq. 12-13) from the equation of state and the velocity gradient;
//! 6. pass 2, per fluid particle: div sigma / rho (SPH eq. 14 or FPM eq. 22), the repulsive
//!    wall force, and the body force;
//! 7. leap-frog update of densities, velocities and positions, with a health check.
//! 8. (particle shifting only, beyond the paper) Xu et al. (2009) shift with velocity correction.

use crate::approx::{fpm, sph, Pairs, StressFields, WallView};
use crate::boundary::WallTreatment;
use crate::config::{ConfigError, DensityModel, RunConfig, Scheme, Viscosity};
use crate::domain::Domain;
use crate::integrate::leapfrog::{kick, HalfStep};
use crate::kernel::{CubicSpline, Kernel, KernelKind, WendlandC2};
use crate::neighbours::{build_cell_list, NeighbourList};
use crate::particles::Particles;
use crate::physics::stress::{newtonian, Stress, VelocityGradient};
use crate::physics::wall_force;
use crate::scene::poiseuille::fluid_layout;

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
}

/// Running totals of the work done, for the performance report.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    /// Neighbour-list entries processed by the pair passes (directed pairs, skin included).
    pub pair_evals: u64,
    pub neighbour_builds: u64,
    /// FPM particle-steps that fell back to conventional SPH.
    pub fpm_fallbacks: u64,
}

/// One run's particles and solver state.
pub struct System {
    pub cfg: RunConfig,
    pub domain: Domain,
    pub p: Particles,
    pub nl: NeighbourList,
    pub pairs: Pairs,
    pub step: u64,
    pub health: Health,
    pub counters: Counters,
    /// FPM: the scaled moment-matrix condition number of each row at the last step (0 for SPH
    /// and for rows that fell back: see `fpm_fell_back`).
    pub fpm_cond: Vec<f64>,
    pub fpm_fell_back: Vec<bool>,
    half: HalfStep,
    vol: Vec<f64>,
    grad: Vec<VelocityGradient>,
    stress: Vec<Stress>,
    s_rho2: Vec<Stress>,
    pres: Vec<f64>,
    inv: Vec<fpm::Inverse>,
    ax: Vec<f64>,
    ay: Vec<f64>,
    drho: Vec<f64>,
    /// SPH pair-sweep accumulators (per row; per fluid particle).
    acc1: Vec<[f64; 5]>,
    acc2: Vec<[f64; 2]>,
    n_rows: usize,
    c2: f64,
    mu: f64,
    skin: f64,
    r0: f64,
    w0: Vec<f64>,
}

impl System {
    /// Validate `cfg` and lay out the particles.
    pub fn new(cfg: RunConfig) -> Result<System, ConfigError> {
        cfg.validate()?;
        let scene = cfg.scene;
        let h = cfg.h();
        let kappa = kernel_support(cfg.kernel);
        let mut p = Particles::default();
        let sites = fluid_layout(&scene, cfg.layout, h).map_err(|e| ConfigError {
            field: "layout",
            value: e.to_string(),
            allowed: "mesh parameters the refinement can meet",
        })?;
        for s in &sites {
            p.push(s.x, s.y, scene.rho0, scene.rho0 * s.volume, s.h, None);
        }
        // Wall rows cover the widest fluid support (the mesh's h varies).
        let h_fluid_max = sites.iter().fold(h, |m, s| m.max(s.h));
        cfg.wall.build(&scene, &mut p, h, kappa * h_fluid_max);
        let domain = Domain {
            width: scene.width,
            gap: scene.gap,
        };
        let n_rows = if cfg.wall.own_stress() {
            p.len()
        } else {
            p.n_fluid
        };
        let nf = p.n_fluid;
        let n = p.len();
        let c = cfg.sound_speed();
        // Repulsion cut-off: the initial distance between the first fluid row and the wall.
        let r0 = cfg.wall.repulsion.r0.unwrap_or_else(|| {
            let (lo, hi) = p.y[..nf]
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
                    (a.min(y), b.max(y))
                });
            lo.min(scene.gap - hi)
        });
        let w0 = p.h.iter().map(|&h| kernel_w0(cfg.kernel, h)).collect();
        let mut sys = System {
            cfg,
            domain,
            nl: NeighbourList::default(),
            pairs: Pairs::default(),
            step: 0,
            health: Health::Ok,
            counters: Counters::default(),
            fpm_cond: vec![0.0; n_rows],
            fpm_fell_back: vec![false; n_rows],
            half: HalfStep {
                vx: vec![0.0; nf],
                vy: vec![0.0; nf],
                rho: p.rho[..nf].to_vec(),
            },
            vol: vec![0.0; n],
            grad: vec![VelocityGradient::default(); n_rows],
            stress: vec![Stress::default(); n],
            s_rho2: vec![Stress::default(); n],
            pres: vec![0.0; n],
            inv: vec![[0.0; 9]; n_rows],
            ax: vec![0.0; nf],
            ay: vec![0.0; nf],
            drho: vec![0.0; nf],
            acc1: vec![[0.0; 5]; n_rows],
            acc2: vec![[0.0; 2]; nf],
            n_rows,
            c2: c * c,
            mu: scene.mu(),
            skin: cfg.skin_ratio * h,
            r0,
            w0,
            p,
        };
        // Wall stress: recomputed every step for walls that are rows (own stress); ghosts
        // (Morris) take theirs from the fluid particle that sees them.
        sys.rebuild_neighbours();
        Ok(sys)
    }

    /// Simulated time t = step dt (s).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.cfg.dt
    }

    /// Kernel support in units of h.
    pub fn kappa(&self) -> f64 {
        kernel_support(self.cfg.kernel)
    }

    /// The repulsion cut-off r0 in force (m).
    pub fn repulsion_r0(&self) -> f64 {
        self.r0
    }

    fn rebuild_neighbours(&mut self) {
        let kappa = self.kappa();
        build_cell_list(
            &mut self.nl,
            &self.p,
            &self.domain,
            self.n_rows,
            kappa,
            self.skin,
        );
        self.counters.neighbour_builds += 1;
    }

    /// Advance one time step. Does nothing once the run is unhealthy.
    pub fn advance(&mut self) {
        if self.health != Health::Ok {
            return;
        }
        if self.nl.needs_rebuild(&self.p, &self.domain) {
            self.rebuild_neighbours();
        }
        if self.cfg.scheme == Scheme::Fpm {
            // SPH evaluates its kernel inside its first pair sweep.
            self.update_pairs(true);
        }
        self.counters.pair_evals += self.nl.n_entries() as u64;
        self.rates();
        self.integrate();
        if self.cfg.shifting > 0.0 && self.health == Health::Ok {
            self.shift();
        }
        self.step += 1;
    }

    /// Rates of change at the current whole step: drho, a.
    fn rates(&mut self) {
        let nf = self.p.n_fluid;
        if self.cfg.density == DensityModel::Summation {
            let (p, d, nl) = (&mut self.p, &self.domain, &self.nl);
            let mut rho = std::mem::take(&mut p.rho);
            match self.cfg.kernel {
                KernelKind::CubicSpline => {
                    sph::density_by_pairs(CubicSpline, p, d, nl, &self.w0, &mut rho)
                }
                KernelKind::WendlandC2 => {
                    sph::density_by_pairs(WendlandC2, p, d, nl, &self.w0, &mut rho)
                }
            }
            p.rho = rho;
        }
        let p = &self.p;
        for (v, (m, r)) in self.vol.iter_mut().zip(p.mass.iter().zip(&p.rho)) {
            *v = m / r;
        }
        // With Morris's viscous term the stress carries the pressure only, and so does a ghost
        // wall's (its drag comes through its extrapolated velocity in the viscous sum).
        let morris_visc = self.cfg.viscosity == Viscosity::Morris;
        let stress_mu = if morris_visc { 0.0 } else { self.mu };
        let wall = WallView {
            treatment: self.cfg.wall.treatment,
            stress: self.cfg.wall.stress_model(),
            beta_max: self.cfg.wall.beta_max,
            gap: self.domain.gap,
            mu: stress_mu,
        };
        let fpm = self.cfg.scheme == Scheme::Fpm;
        let limit = self.cfg.fpm_cond_limit;
        // Pass 1: velocity gradients and density rates. SPH sweeps the unordered pairs once;
        // FPM gathers per row (its moment matrix is per row).
        if !fpm {
            let (nl, vol, d) = (&self.nl, &self.vol[..], &self.domain);
            let (pairs, acc) = (&mut self.pairs, &mut self.acc1);
            match self.cfg.kernel {
                KernelKind::CubicSpline => {
                    sph::gradients_by_pairs(CubicSpline, p, d, vol, nl, pairs, &wall, acc)
                }
                KernelKind::WendlandC2 => {
                    sph::gradients_by_pairs(WendlandC2, p, d, vol, nl, pairs, &wall, acc)
                }
            }
            for (i, a) in self.acc1.iter().enumerate() {
                self.grad[i] = VelocityGradient {
                    dvx_dx: a[0],
                    dvx_dy: a[1],
                    dvy_dx: a[2],
                    dvy_dy: a[3],
                };
                if i < nf {
                    self.drho[i] = a[4];
                }
            }
        }
        let (nl, pairs, vol) = (&self.nl, &self.pairs, &self.vol[..]);
        let fpm_rows = if fpm { self.n_rows } else { 0 };
        for i in 0..fpm_rows {
            let (g, dr) = match fpm::gradient_row(i, p, vol, self.w0[i], nl, pairs, &wall, limit) {
                Some((inv, cond, g, dr)) => {
                    self.inv[i] = inv;
                    self.fpm_cond[i] = cond;
                    self.fpm_fell_back[i] = false;
                    (g, dr)
                }
                None => {
                    // Documented fallback: conventional SPH for this particle and step.
                    self.fpm_cond[i] = f64::INFINITY;
                    self.fpm_fell_back[i] = true;
                    if i < nf {
                        self.counters.fpm_fallbacks += 1;
                    }
                    sph::gradient_row(i, p, vol, nl, pairs, &wall)
                }
            };
            self.grad[i] = g;
            if i < nf {
                self.drho[i] = dr;
            }
        }
        if self.cfg.density_diffusion > 0.0 {
            let (nl, vol, d) = (&self.nl, &self.vol[..], &self.domain);
            let delta_c = self.cfg.density_diffusion * self.c2.sqrt();
            let drho = &mut self.drho;
            match self.cfg.kernel {
                KernelKind::CubicSpline => {
                    sph::density_diffusion_by_pairs(CubicSpline, p, d, nl, vol, delta_c, drho)
                }
                KernelKind::WendlandC2 => {
                    sph::density_diffusion_by_pairs(WendlandC2, p, d, nl, vol, delta_c, drho)
                }
            }
        }
        // Stress, eq. 12-13; wall rows keep density rho0.
        let rho0 = self.cfg.scene.rho0;
        for i in 0..self.n_rows {
            let rho = if i < nf { p.rho[i] } else { rho0 };
            let pr = self.cfg.eos.pressure(rho, self.c2, rho0);
            let s = newtonian(&self.grad[i], pr, stress_mu);
            self.pres[i] = pr;
            self.stress[i] = s;
            let r2 = 1.0 / (rho * rho);
            self.s_rho2[i] = s.scaled(r2);
        }
        // Pass 2: momentum. Walls with their own stress read it; Morris ghosts take theirs from
        // the particle that sees them (boundary::WallStress).
        let sf = StressFields {
            stress: &self.stress,
            s_rho2: &self.s_rho2,
            pres: &self.pres,
        };
        let repulsion = (self.cfg.wall.treatment == WallTreatment::Repulsive)
            .then_some(self.cfg.wall.repulsion);
        let f = self.cfg.scene.body_force;
        if !fpm {
            sph::momentum_by_pairs(p, &sf, nl, pairs, &wall, &mut self.acc2);
            if morris_visc {
                let mu = self.mu;
                sph::morris_viscosity_by_pairs(
                    p,
                    &self.domain,
                    nl,
                    pairs,
                    &wall,
                    mu,
                    &mut self.acc2,
                );
            }
        }
        for i in 0..nf {
            let (sx, sy) = if !fpm {
                (self.acc2[i][0], self.acc2[i][1])
            } else if !self.fpm_fell_back[i] {
                fpm::momentum_row(i, &self.inv[i], p, vol, self.w0[i], &sf, nl, pairs, &wall)
            } else {
                sph::momentum_row(i, p, &sf, nl, pairs, &wall)
            };
            let (rx, ry) = repulsion.map_or((0.0, 0.0), |rep| {
                wall_force::row_acceleration(i, p, &self.domain, nl, &rep, self.r0)
            });
            self.ax[i] = sx + rx + f; // body force F along x, eq. 11
            self.ay[i] = sy + ry;
        }
    }

    /// Leap-frog update and health check.
    fn integrate(&mut self) {
        let dt = self.cfg.dt;
        let first = self.step == 0;
        let gap = self.domain.gap;
        let p = &mut self.p;
        let h = &mut self.half;
        let mut bad: Option<Health> = None;
        let summed = self.cfg.density == DensityModel::Summation;
        for i in 0..p.n_fluid {
            if !summed {
                kick(&mut h.rho[i], &mut p.rho[i], self.drho[i], dt, first);
            }
            kick(&mut h.vx[i], &mut p.vx[i], self.ax[i], dt, first);
            kick(&mut h.vy[i], &mut p.vy[i], self.ay[i], dt, first);
            let x = self.domain.wrap_x(p.x[i] + dt * h.vx[i]);
            let y = p.y[i] + dt * h.vy[i];
            p.x[i] = x;
            p.y[i] = y;
            if bad.is_none() {
                if !(x.is_finite()
                    && y.is_finite()
                    && p.vx[i].is_finite()
                    && p.vy[i].is_finite()
                    && p.rho[i].is_finite())
                {
                    bad = Some(Health::NonFinite { particle: i });
                } else if !(0.0..=gap).contains(&y) {
                    bad = Some(Health::Escaped { particle: i, y });
                }
            }
        }
        if let Some(b) = bad {
            self.health = b;
        }
    }

    /// Evaluate the rates of the current state without stepping, for linearisation probes
    /// ([`crate::diagnostics::spectrum`]): returns (a_x, a_y, drho/dt) of the fluid particles.
    pub fn evaluate_rates(&mut self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        self.refresh_pairs();
        self.rates_at_frozen_pairs()
    }

    /// [`System::evaluate_rates`] without refreshing the kernel values: for probes that change
    /// velocities or densities but not positions.
    pub(crate) fn rates_at_frozen_pairs(&mut self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        self.rates();
        (self.ax.clone(), self.ay.clone(), self.drho.clone())
    }

    /// Particle shifting after Xu, Stansby & Laurence (2009), eq. 21-22: each fluid particle
    /// moves by C alpha R_i, R_i = sum_j (rbar_i / r_ij)^2 e_ij over its neighbours (walls
    /// included), rbar_i their mean distance, alpha = v_max dt; its velocity (both leap-frog
    /// levels) is carried to the new position to first order with its velocity gradient.
    /// Not in the paper.
    fn shift(&mut self) {
        let p = &self.p;
        let nf = p.n_fluid;
        let kappa = self.kappa();
        let vmax = (0..nf).map(|i| p.vx[i].hypot(p.vy[i])).fold(0.0, f64::max);
        let alpha = self.cfg.shifting * vmax * self.cfg.dt;
        let mut moves = vec![(0.0, 0.0); nf];
        for (i, m) in moves.iter_mut().enumerate() {
            let near = |e: usize| {
                let j = self.nl.j[e] as usize;
                let dx = self.domain.wrap_dx(p.x[i] - p.x[j]);
                let dy = p.y[i] - p.y[j];
                let r = dx.hypot(dy);
                (r > 0.0 && r < kappa * 0.5 * (p.h[i] + p.h[j])).then_some((dx, dy, r))
            };
            let (mut sum, mut n) = (0.0, 0usize);
            for (_, _, r) in self.nl.row(i).filter_map(near) {
                sum += r;
                n += 1;
            }
            if n == 0 {
                continue;
            }
            let rbar = sum / n as f64;
            let (mut rx, mut ry) = (0.0, 0.0);
            for (dx, dy, r) in self.nl.row(i).filter_map(near) {
                let w = rbar * rbar / (r * r * r);
                rx += w * dx;
                ry += w * dy;
            }
            *m = (alpha * rx, alpha * ry);
        }
        let p = &mut self.p;
        for (i, &(sx, sy)) in moves.iter().enumerate() {
            let g = &self.grad[i];
            let (cx, cy) = (sx * g.dvx_dx + sy * g.dvx_dy, sx * g.dvy_dx + sy * g.dvy_dy);
            p.vx[i] += cx;
            p.vy[i] += cy;
            self.half.vx[i] += cx;
            self.half.vy[i] += cy;
            p.x[i] = self.domain.wrap_x(p.x[i] + sx);
            p.y[i] += sy;
        }
    }

    /// The last computed acceleration of the fluid particles (m/s^2).
    pub fn acceleration(&self) -> (&[f64], &[f64]) {
        (&self.ax, &self.ay)
    }

    /// The last computed velocity gradient of each row.
    pub fn velocity_gradients(&self) -> &[VelocityGradient] {
        &self.grad
    }
}

/// Kernel support in units of h for a kernel choice.
pub fn kernel_support(kind: KernelKind) -> f64 {
    match kind {
        KernelKind::CubicSpline => CubicSpline.support(),
        KernelKind::WendlandC2 => WendlandC2.support(),
    }
}

/// W(0, h) for a kernel choice (the FPM self term).
fn kernel_w0(kind: KernelKind, h: f64) -> f64 {
    match kind {
        KernelKind::CubicSpline => CubicSpline.w(0.0, h),
        KernelKind::WendlandC2 => WendlandC2.w(0.0, h),
    }
}

/// A field's particle approximation at every row: (value, d/dx, d/dy).
pub type FieldApprox = Vec<(f64, f64, f64)>;

impl System {
    /// Recompute the per-pair kernel values for the current positions (what a step does first).
    pub fn refresh_pairs(&mut self) {
        if self.nl.needs_rebuild(&self.p, &self.domain) {
            self.rebuild_neighbours();
        }
        self.update_pairs(true);
    }

    /// The kernel choice is matched here, once per step; the pair loop is monomorphised.
    /// `full` also stores dx, dy and W per entry (FPM needs them; SPH only the gradient).
    fn update_pairs(&mut self, full: bool) {
        let (nl, p, d) = (&self.nl, &self.p, &self.domain);
        match (self.cfg.kernel, full) {
            (KernelKind::CubicSpline, true) => self.pairs.update::<_, true>(CubicSpline, nl, p, d),
            (KernelKind::CubicSpline, false) => {
                self.pairs.update::<_, false>(CubicSpline, nl, p, d)
            }
            (KernelKind::WendlandC2, true) => self.pairs.update::<_, true>(WendlandC2, nl, p, d),
            (KernelKind::WendlandC2, false) => self.pairs.update::<_, false>(WendlandC2, nl, p, d),
        }
    }

    /// The particle approximation of a field given at every particle, at every row, by the
    /// plain SPH sums (eq. 6 and 8, self term included) or by FPM (eq. 22). Used by the
    /// consistency diagnostics and tests. Call [`System::refresh_pairs`] first.
    pub fn approximate(&self, f: &[f64], scheme: Scheme) -> FieldApprox {
        let p = &self.p;
        let vol: Vec<f64> = p.mass.iter().zip(&p.rho).map(|(m, r)| m / r).collect();
        (0..self.n_rows)
            .map(|i| {
                let h = p.h[i];
                let mut b = [f[i] * self.w0[i] * vol[i], 0.0, 0.0];
                for e in self.nl.row(i) {
                    let j = self.nl.j[e] as usize;
                    let v = vol[j];
                    b[0] += f[j] * self.pairs.w[e] * v;
                    b[1] += f[j] * self.pairs.gx[e] * v;
                    b[2] += f[j] * self.pairs.gy[e] * v;
                }
                match scheme {
                    Scheme::Sph => (b[0], b[1], b[2]),
                    Scheme::Fpm => {
                        let m = fpm::moment_matrix(i, p, &vol, self.w0[i], &self.nl, &self.pairs);
                        match fpm::invert3(&m) {
                            Some((inv, _)) => {
                                let bs = [b[0], b[1] * h, b[2] * h];
                                let dot = |r: usize| {
                                    inv[3 * r] * bs[0]
                                        + inv[3 * r + 1] * bs[1]
                                        + inv[3 * r + 2] * bs[2]
                                };
                                (dot(0), dot(1) / h, dot(2) / h)
                            }
                            None => (f64::NAN, f64::NAN, f64::NAN),
                        }
                    }
                }
            })
            .collect()
    }

    /// Row i's scaled FPM moment matrix (eq. 22, row-major) at the current positions and
    /// densities. Call [`System::refresh_pairs`] first.
    pub fn moment_matrix(&self, i: usize) -> [f64; 9] {
        let p = &self.p;
        let vol: Vec<f64> = p.mass.iter().zip(&p.rho).map(|(m, r)| m / r).collect();
        fpm::moment_matrix(i, p, &vol, self.w0[i], &self.nl, &self.pairs)
    }

    /// Rows whose sums the solver evaluates (fluid, then walls with their own stress).
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }
}
