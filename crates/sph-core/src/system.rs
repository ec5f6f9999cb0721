//! The particle system of one run and its time step.
//!
//! The run's choices become code once, in [`System::new`]: the kernel ([`KernelKind::visit`])
//! picks the monomorphised pair pass; the scheme and the wall ([`Scheme::visit`],
//! [`crate::wall::WallTreatment::visit`], or [`NoWalls`] for a scene without walls) pick one
//! [`Solver`] of the [`crate::pipeline`]; the
//! optional physics ([`crate::terms`]) installs its rate terms, its velocity correction and its
//! post-steps. One step ([`System::advance`]):
//!
//! 1. rebuild the neighbour list if any particle moved more than skin / 2 since the last build;
//! 2. the pair pass: W and grad W at every entry ([`crate::pairs`]);
//! 3. the pipeline: density summation (if chosen), the wall's state, pass 1 (velocity gradient,
//!    density rate), stress (eq. 12-13), pass 2 (div sigma / rho);
//! 4. the scene's body force (if it has one) and the rate terms (repulsive wall force, Laplacian viscosity,
//!    delta-SPH);
//! 5. the velocity correction of the position update (XSPH), if any; leap-frog update of
//!    densities, velocities and positions, then the health check;
//! 6. post-steps (particle shifting), each followed by the health check again.

use crate::config::{ConfigError, DensityModel, RunConfig};
use crate::correction::{Correction, CorrectionVisitor, Scheme};
use crate::domain::Domain;
use crate::health::check;
pub use crate::health::{Health, Limits};
use crate::integrate::leapfrog::{self, HalfStep, StepRates};
use crate::kernel::{Kernel, KernelKind, KernelVisitor};
use crate::neighbours::{build_cell_list, NeighbourList, LANES};
use crate::pairs::Pairs;
use crate::particles::Particles;
use crate::physics::stress::VelocityGradient;
use crate::pipeline::{Buffers, Ctx, Imposed, Params, Rates, Solver};
use crate::scene::{fluid_layout, Scene};
use crate::terms::{Plan, PositionVelocity, PostCtx, PostStep, RateTerm, TermCtx, TermRates};
use crate::wall::{NoWalls, WallModel, WallSetup, WallTreatment, WallVisitor};
use std::marker::PhantomData;

/// Running totals of the work done, for the performance report.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    /// Neighbour-list entries processed per step, summed (directed pairs, skin included).
    pub pair_evals: u64,
    pub neighbour_builds: u64,
    /// Fluid particle-steps whose correction fell back to conventional SPH.
    pub fallbacks: u64,
}

/// Rows at and above which one run splits its passes across threads (when it has more than
/// one). Measured on two cores with every run split (`SPH_PARALLEL_MIN_ROWS=0 sphx bench
/// --scale`): no gain at 800 fluid particles (one task), 1.2-1.3 x at 3 200, 1.2-1.5 x at
/// 12 800, 1.7-2.0 x at 51 200.
/// The environment variable `SPH_PARALLEL_MIN_ROWS` overrides it, for that measurement; the
/// results are the same bits either way.
pub const PARALLEL_MIN_ROWS: usize = 2_500;

/// The threshold in force: [`PARALLEL_MIN_ROWS`] or the environment's (read once).
pub fn parallel_min_rows() -> usize {
    static N: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *N.get_or_init(|| {
        std::env::var("SPH_PARALLEL_MIN_ROWS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(PARALLEL_MIN_ROWS)
    })
}

/// The bytes a step reads and writes, per part ([`System::traffic_per_step`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Traffic {
    /// The pair pass: the list's indices, the pair data written, the packed positions.
    pub pairs: usize,
    /// Pass 1: the pair data, the packed velocities, volumes and masses, its outputs.
    pub pass1: usize,
    /// Pass 2: the pair data, the packed stresses, its output.
    pub pass2: usize,
    /// The per-particle loops: equation of state, packing, stress, body force, leap-frog and
    /// the checks.
    pub particles: usize,
}

impl Traffic {
    pub fn total(&self) -> usize {
        self.pairs + self.pass1 + self.pass2 + self.particles
    }
}

/// The kernel as the step uses it, monomorphised once.
#[derive(Clone, Copy)]
struct KernelFns {
    kind: KernelKind,
    pair_pass: fn(&mut Pairs, &NeighbourList, &Particles, &Domain, bool),
    w: fn(f64, f64) -> f64,
    /// W and (1/r) dW/dr at (r, h), for diagnostics that need grad W afresh.
    pair: fn(f64, f64) -> (f64, f64),
}

struct MakeKernel(KernelKind);

impl KernelVisitor for MakeKernel {
    type Output = KernelFns;
    fn visit<K: Kernel>(self, _: K) -> KernelFns {
        KernelFns {
            kind: self.0,
            pair_pass: |pairs, nl, p, d, par| pairs.update::<K>(nl, p, d, par),
            w: |r, h| K::default().w(r, h),
            pair: |r, h| K::default().w_and_grad_factor(r, h),
        }
    }
}

struct MakeRates<'a> {
    /// The scene's walls: a treatment and what it needs to know, or none.
    wall: Option<(&'a WallTreatment, WallSetup)>,
    n_rows: usize,
}

struct WithCorrection<C> {
    n_rows: usize,
    c: PhantomData<C>,
}

impl<C: Correction> WallVisitor for WithCorrection<C> {
    type Output = Box<dyn Rates>;
    fn visit<W: WallModel>(self, wall: W) -> Box<dyn Rates> {
        Box::new(Solver::<C, W>::new(wall, self.n_rows))
    }
}

impl CorrectionVisitor for MakeRates<'_> {
    type Output = Box<dyn Rates>;
    fn visit<C: Correction>(self) -> Box<dyn Rates> {
        let with = WithCorrection::<C> {
            n_rows: self.n_rows,
            c: PhantomData,
        };
        match self.wall {
            Some((treatment, setup)) => treatment.visit(&setup, with),
            None => with.visit(NoWalls),
        }
    }
}

/// One run's particles and solver state. `cfg` is the configuration the run was built from:
/// the run's choices are fixed in [`System::new`], and changing `cfg` afterwards changes nothing
/// but what the diagnostics read of it. The particle arrays are open to probes and tests, which
/// set states on purpose.
pub struct System {
    pub cfg: RunConfig,
    pub domain: Domain,
    pub p: Particles,
    pub nl: NeighbourList,
    pub pairs: Pairs,
    pub step: u64,
    pub health: Health,
    /// The bounds of a sane state the step checks beside finiteness and the walls.
    pub limits: Limits,
    pub counters: Counters,
    /// Fluid particles whose correction fell back to SPH in the last evaluation, and the first.
    last_fallbacks: (usize, usize),
    kernel: KernelFns,
    rates: Box<dyn Rates>,
    terms: Vec<Box<dyn RateTerm>>,
    bufs: Buffers,
    params: Params,
    half: HalfStep,
    /// W(0, h_i) of every particle.
    w0: Vec<f64>,
    /// The fluid's rates of the last evaluation: accelerations and density rates.
    ax: Vec<f64>,
    ay: Vec<f64>,
    drho: Vec<f64>,
    n_rows: usize,
    skin: f64,
    repulsion_r0: Option<f64>,
    /// The settings the step reads, frozen at construction like everything else of the run.
    dt: f64,
    position_velocity: Option<Box<dyn PositionVelocity>>,
    post_steps: Vec<Box<dyn PostStep>>,
    /// The velocity correction of the position update of the last step (XSPH, transport
    /// velocity).
    xsph_dv: (Vec<f64>, Vec<f64>),
    summed: bool,
    /// The scene as built (its body force acts every step).
    scene: Scene,
}

impl System {
    /// Validate `cfg`, lay out the particles and choose the code of the run.
    pub fn new(cfg: RunConfig) -> Result<System, ConfigError> {
        cfg.validate()?;
        let scene = cfg.scene;
        let h = cfg.h();
        let kernel = cfg.kernel.visit(MakeKernel(cfg.kernel));
        let kappa = cfg.kappa();
        let mut p = Particles::default();
        let sites = fluid_layout(&scene, cfg.layout, h).map_err(|e| ConfigError {
            field: "layout",
            value: e.to_string(),
            allowed: "mesh parameters the refinement can meet",
        })?;
        if scene.decays() {
            // Started from the exact solution at t = 0: its velocity, and the density whose
            // pressure is the exact one about the background (rho0 + p / c^2 under either
            // equation of state, eq. 15), with the mass that keeps each volume.
            let c2 = cfg.sound_speed().powi(2);
            for s in &sites {
                let rho = scene.rho0 + scene.pressure(s.x, s.y, 0.0) / c2;
                p.push(s.x, s.y, rho, rho * s.volume, s.h, None);
                let (u, v) = scene.velocity(s.x, s.y, 0.0);
                let i = p.n_fluid - 1;
                (p.vx[i], p.vy[i]) = (u, v);
            }
        } else {
            for s in &sites {
                p.push(s.x, s.y, scene.rho0, scene.rho0 * s.volume, s.h, None);
            }
        }
        // Wall rows cover the widest fluid support (the mesh's h varies).
        let h_fluid_max = sites.iter().fold(h, |m, s| m.max(s.h));
        let walls = scene.has_walls();
        if walls {
            cfg.wall.build(&scene, &mut p, h, kappa * h_fluid_max);
        }
        let domain = Domain::of(&scene);
        let (nf, n) = (p.n_fluid, p.len());
        let treatment = &cfg.wall.treatment;
        let n_rows = if treatment.walls_are_rows() { n } else { nf };
        let c = cfg.sound_speed();
        let mut plan = Plan::default();
        let cx = cfg.context();
        for t in cfg.optional() {
            t.install(&cx, &mut plan);
        }
        // A rate term that replaces the viscous stress leaves the stress the pressure only, and
        // so what a wall shows.
        let stress_mu = if plan.viscous_stress { scene.mu() } else { 0.0 };
        let fluid_wall = p.y[..nf]
            .iter()
            .fold(f64::INFINITY, |m, &y| m.min(y).min(scene.gap - y));
        let setup = WallSetup {
            gap: scene.gap,
            mu: stress_mu,
            rho0: scene.rho0,
            body_force: scene.body_force,
            top_velocity: scene.top_velocity(),
            eos: cfg.eos,
            c2: c * c,
            n_fluid: nf,
            n_wall: n - nf,
            fluid_wall_distance: fluid_wall,
        };
        let rates = cfg.scheme.visit(MakeRates {
            wall: walls.then_some((treatment, setup)),
            n_rows,
        });
        let mut terms = rates.wall().terms();
        terms.append(&mut plan.rate_terms);
        let repulsion_r0 = if walls {
            treatment.repulsion_r0(fluid_wall)
        } else {
            None
        };
        // The force acts over the listed pairs only: a cut-off beyond the smallest fluid-wall
        // listing radius would be cut short silently.
        let h_fluid_min = sites.iter().fold(h, |m, s| m.min(s.h));
        if let Some(r0) = repulsion_r0 {
            ConfigError::check(
                r0 <= kappa * 0.5 * (h_fluid_min + h),
                "wall.treatment.repulsion.r0",
                r0,
                "at most the kernel's reach kappa (h_fluid + h_wall) / 2",
            )?;
        }
        let w0 = p.h.iter().map(|&h| (kernel.w)(0.0, h)).collect();
        let params = Params {
            eos: cfg.eos,
            c2: c * c,
            rho0: scene.rho0,
            mu: stress_mu,
            cond_limit: cfg.cond_limit,
            summation: cfg.density == DensityModel::Summation,
            conservative_pressure: plan.conservative_pressure,
            parallel: false,
        };
        // W is computed only where something reads it; see `Pairs`.
        let values = params.summation
            || rates.reads_kernel_values()
            || terms.iter().any(|t| t.reads_kernel_values())
            || plan
                .position_velocity
                .as_ref()
                .is_some_and(|v| v.reads_kernel_values());
        let mut sys = System {
            cfg,
            domain,
            nl: NeighbourList::default(),
            pairs: Pairs::new(values),
            step: 0,
            health: Health::Ok,
            limits: cfg.limits,
            last_fallbacks: (0, 0),
            counters: Counters::default(),
            kernel,
            rates,
            terms,
            bufs: Buffers::new(n, n_rows, nf),
            params,
            half: HalfStep {
                vx: vec![0.0; nf],
                vy: vec![0.0; nf],
                rho: p.rho[..nf].to_vec(),
            },
            w0,
            ax: vec![0.0; nf],
            ay: vec![0.0; nf],
            drho: vec![0.0; nf],
            n_rows,
            skin: cfg.skin_ratio * h,
            repulsion_r0,
            dt: cfg.dt,
            position_velocity: plan.position_velocity,
            post_steps: plan.post_steps,
            xsph_dv: (Vec::new(), Vec::new()),
            summed: cfg.density == DensityModel::Summation,
            scene,
            p,
        };
        sys.rebuild_neighbours();
        Ok(sys)
    }

    /// Simulated time t = step dt (s).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// Kernel support in units of h.
    pub fn kappa(&self) -> f64 {
        self.kernel.kind.support()
    }

    /// W(r, h) of the run's kernel (for diagnostics off the hot path).
    pub fn kernel_w(&self, r: f64, h: f64) -> f64 {
        (self.kernel.w)(r, h)
    }

    /// W(r, h) and (1/r) dW/dr of the run's kernel, so that grad_i W_ij = (x_i - x_j) times
    /// the second (for diagnostics off the hot path; finite at r = 0).
    pub fn kernel_pair(&self, r: f64, h: f64) -> (f64, f64) {
        (self.kernel.pair)(r, h)
    }

    /// The repulsive wall's cut-off r0 in force (m), for repulsive walls.
    pub fn repulsion_r0(&self) -> Option<f64> {
        self.repulsion_r0
    }

    /// The scheme in force.
    pub fn scheme(&self) -> Scheme {
        self.rates.scheme()
    }

    /// The rate terms in force, by name.
    pub fn term_names(&self) -> Vec<&'static str> {
        self.terms.iter().map(|t| t.name()).collect()
    }

    /// Every piece of optional physics in force, by name: the rate terms, the velocity
    /// correction of the position update, the post-steps.
    pub fn optional_names(&self) -> Vec<&'static str> {
        let mut v = self.term_names();
        if self.params.conservative_pressure {
            v.push("conservative pressure gradient (Monaghan 1992, eq. 3.3)");
        }
        v.extend(self.position_velocity.iter().map(|t| t.name()));
        v.extend(self.post_steps.iter().map(|t| t.name()));
        v
    }

    /// Rows whose sums the solver evaluates (fluid, then walls that are rows).
    pub fn n_rows(&self) -> usize {
        self.n_rows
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

    /// Split the passes of this run across threads? Only for large runs, and never changing a
    /// result: every pass is a gather.
    fn parallel(&self) -> bool {
        self.n_rows >= parallel_min_rows() && rayon::current_num_threads() > 1
    }

    /// Rebuild the neighbour list if needed and recompute the pair data for the current
    /// positions (what a step does first).
    pub fn refresh_pairs(&mut self) {
        if self.nl.needs_rebuild(&self.p, &self.domain) {
            self.rebuild_neighbours();
        }
        let par = self.parallel();
        (self.kernel.pair_pass)(&mut self.pairs, &self.nl, &self.p, &self.domain, par);
    }

    /// Advance one time step. Does nothing once the run is unhealthy.
    pub fn advance(&mut self) {
        if self.health != Health::Ok {
            return;
        }
        self.refresh_pairs();
        self.counters.pair_evals += self.nl.n_entries() as u64;
        self.rates(&Imposed::default());
        if let Some(pv) = &self.position_velocity {
            let nf = self.p.n_fluid;
            self.xsph_dv.0.resize(nf, 0.0);
            self.xsph_dv.1.resize(nf, 0.0);
            let ctx = TermCtx {
                p: &self.p,
                nl: &self.nl,
                pairs: &self.pairs,
                vol: &self.bufs.vol,
                wall: self.rates.wall(),
            };
            pv.correction(&ctx, self.dt, &mut self.xsph_dv.0, &mut self.xsph_dv.1);
        }
        let rates = StepRates {
            drho: &self.drho,
            ax: &self.ax,
            ay: &self.ay,
            xsph: self
                .position_velocity
                .as_ref()
                .map(|_| (&self.xsph_dv.0[..], &self.xsph_dv.1[..])),
        };
        let first = self.step == 0;
        leapfrog::step(
            &mut self.p,
            &mut self.half,
            &rates,
            self.dt,
            first,
            self.summed,
            &self.domain,
        );
        self.health = check(&self.p, self.domain.gap);
        if self.health == Health::Ok {
            self.health = self.sanity();
        }
        let kappa = self.kappa();
        for post in &self.post_steps {
            if self.health != Health::Ok {
                break;
            }
            post.apply(PostCtx {
                p: &mut self.p,
                half: &mut self.half,
                nl: &self.nl,
                domain: &self.domain,
                grad: &self.bufs.grad,
                kappa,
                dt: self.dt,
            });
            self.health = check(&self.p, self.domain.gap);
        }
        self.step += 1;
    }

    /// The rates of the current state at the current pair data: the pipeline, the body force
    /// and the rate terms.
    fn rates(&mut self, imposed: &Imposed) {
        self.params.parallel = self.parallel();
        let cx = Ctx {
            p: &mut self.p,
            nl: &self.nl,
            pairs: &self.pairs,
            w0: &self.w0,
            params: self.params,
            bufs: &mut self.bufs,
        };
        self.rates.evaluate(cx, imposed);
        let nf = self.p.n_fluid;
        let scene = self.scene;
        let (ax, ay, div) = (&mut self.ax, &mut self.ay, &self.bufs.div);
        let ys = &self.p.y[..nf];
        crate::simd::for_chunks2(ax, ay, |s, ax, ay| {
            let r = s..s + ax.len();
            accelerations(ax, ay, &div[r.clone()], &ys[r], &scene)
        });
        self.drho.copy_from_slice(&self.bufs.drho[..nf]);
        let ctx = TermCtx {
            p: &self.p,
            nl: &self.nl,
            pairs: &self.pairs,
            vol: &self.bufs.vol,
            wall: self.rates.wall(),
        };
        let mut out = TermRates {
            drho: &mut self.drho,
            ax: &mut self.ax,
            ay: &mut self.ay,
        };
        for t in &self.terms {
            t.add(&ctx, &mut out);
        }
        if self.rates.scheme().corrects() {
            let fb = &self.bufs.fell_back[..nf];
            let count = fb.iter().map(|&b| b as usize).sum::<usize>();
            self.counters.fallbacks += count as u64;
            let first = if count > 0 {
                fb.iter().position(|&b| b).unwrap_or(0)
            } else {
                0
            };
            self.last_fallbacks = (count, first);
        }
    }

    /// The state's sanity beyond finiteness and the walls (after a step's update, before any
    /// post-step): the density band, the fallback rate of the step's evaluation, and the
    /// state's stable step against dt.
    fn sanity(&self) -> Health {
        let l = self.limits;
        let h = crate::health::density(&self.p, self.cfg.scene.rho0, l.density_band);
        if h != Health::Ok {
            return h;
        }
        let (count, first) = self.last_fallbacks;
        if count as f64 > l.max_fallback_fraction * self.p.n_fluid as f64 {
            return Health::Fallbacks {
                particle: first,
                count,
            };
        }
        crate::health::step(
            &self.p,
            &self.ax,
            &self.ay,
            self.params.c2.sqrt(),
            self.dt,
            l.step_floor,
        )
    }

    /// Evaluate the rates of the current state as a step would (pair data refreshed first),
    /// without stepping. Like a step's first half it sets what the evaluation derives from the
    /// state: the fluid's densities under density summation, the walls' density, pressure and
    /// (Adami) ghost velocities.
    pub fn evaluate(&mut self) {
        self.refresh_pairs();
        self.rates(&Imposed::default());
    }

    /// [`System::evaluate`] with fields imposed on the fluid in place of those the state
    /// implies: the consistency tests' entry to the path the step runs.
    pub fn evaluate_imposed(&mut self, imposed: &Imposed) {
        self.refresh_pairs();
        self.rates(imposed);
    }

    /// The velocity a step would add to each fluid particle's own in the position update
    /// (XSPH's correction, or dt b of the transport velocity), at the current state: the rates
    /// are evaluated first, as a step evaluates them. `None` for a run without one.
    pub fn position_velocity(&mut self) -> Option<(Vec<f64>, Vec<f64>)> {
        self.evaluate();
        let pv = self.position_velocity.as_ref()?;
        let nf = self.p.n_fluid;
        let (mut dvx, mut dvy) = (vec![0.0; nf], vec![0.0; nf]);
        let ctx = TermCtx {
            p: &self.p,
            nl: &self.nl,
            pairs: &self.pairs,
            vol: &self.bufs.vol,
            wall: self.rates.wall(),
        };
        pv.correction(&ctx, self.dt, &mut dvx, &mut dvy);
        Some((dvx, dvy))
    }

    /// Evaluate the rates of the current state without stepping, for linearisation probes
    /// ([`crate::diagnostics::spectrum`]): returns (a_x, a_y, drho/dt) of the fluid particles.
    pub fn evaluate_rates(&mut self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        self.evaluate();
        (self.ax.clone(), self.ay.clone(), self.drho.clone())
    }

    /// [`System::evaluate_rates`] without refreshing the pair data: for probes that change
    /// velocities or densities but not positions.
    pub(crate) fn rates_at_frozen_pairs(&mut self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        self.rates(&Imposed::default());
        (self.ax.clone(), self.ay.clone(), self.drho.clone())
    }

    /// The velocity gradient of every row at the last evaluation.
    pub fn velocity_gradients(&self) -> &[VelocityGradient] {
        &self.bufs.grad
    }

    /// div sigma / rho of every fluid row at the last evaluation (pass 2 alone).
    pub fn stress_divergence(&self) -> &[[f64; 2]] {
        &self.bufs.div
    }

    /// The fluid's accelerations at the last evaluation (m/s^2), every term included.
    pub fn acceleration(&self) -> (&[f64], &[f64]) {
        (&self.ax, &self.ay)
    }

    /// The fluid's density rates at the last evaluation (kg/m^3/s), every term included.
    pub fn density_rates(&self) -> &[f64] {
        &self.drho
    }

    /// The pressure of every particle at the last evaluation (Pa): the walls' as they show it.
    pub fn pressures(&self) -> &[f64] {
        &self.bufs.pres
    }

    /// Per row at the last evaluation: the correction's condition number (0 for SPH,
    /// infinity where it fell back; each scheme's own, see `RunConfig::cond_limit`).
    pub fn conditioning(&self) -> &[f64] {
        &self.bufs.cond
    }

    /// Per row at the last evaluation: did the correction fall back to SPH?
    pub fn fell_back(&self) -> &[bool] {
        &self.bufs.fell_back
    }

    /// Heap memory held by the run's arrays (bytes): particles, neighbour list, pair data and
    /// every per-step buffer, by their capacities.
    pub fn heap_bytes(&self) -> usize {
        self.p.heap_bytes()
            + self.nl.heap_bytes()
            + self.pairs.heap_bytes()
            + self.bufs.heap_bytes()
            + self.rates.heap_bytes()
            + [
                &self.half.vx,
                &self.half.vy,
                &self.half.rho,
                &self.w0,
                &self.ax,
                &self.ay,
                &self.drho,
                &self.xsph_dv.0,
                &self.xsph_dv.1,
            ]
            .iter()
            .map(|v| v.capacity() * 8)
            .sum::<usize>()
    }

    /// The bytes one step of the core pipeline reads and writes, by the arrays each pass
    /// touches, each counted once per pass (a gathered per-particle array once, as if every
    /// gather hit the cache after its first touch; stores without the write-allocate read).
    /// Not counted: the rate terms, post-steps and neighbour rebuilds. A model, for the
    /// bandwidth argument of a run split across cores: with no hardware counters in a virtual
    /// machine, the streamed bytes cannot be read off.
    pub fn traffic_per_step(&self) -> Traffic {
        let slots = self.nl.n_slots();
        let rows = self.n_rows;
        let n = self.p.len();
        let nf = self.p.n_fluid;
        let value = self.pairs.has_values();
        let corrected = self.rates.scheme().corrects();
        let copied = self.nl.copied_chunks().len() * LANES;
        // j (4), dx, dy, f (24) and W (8) when computed.
        let per_slot = 4 + 24 + if value { 8 } else { 0 };
        let pairs = slots * per_slot + copied * 4 + n * (24 + 32);
        // The corrected schemes' operators are written in pass 1 and read in pass 2.
        let op = self.rates.heap_bytes() / rows.max(1);
        let pass1 = slots * per_slot + n * 32 + rows * (32 + 8 + 8 + 1 + op);
        let pass2 = slots * per_slot + n * 32 + nf * 16 + if corrected { rows * op } else { 0 };
        // Pressure, volumes and pack1, stress and pack2 (per particle and row); then the body
        // force, leap-frog (13 arrays), the health scans (10) and the rebuild check (4).
        let particles = n * (8 + 8)
            + n * (32 + 8 + 32)
            + rows * (32 + 8 + 24)
            + rows * (24 + 24 + 32)
            + nf * 8 * (4 + 13 + 10 + 4);
        Traffic {
            pairs,
            pass1,
            pass2,
            particles,
        }
    }

    /// Velocity of wall particle j (j >= n_fluid) as row i sees it, at the last evaluation.
    pub fn wall_velocity_seen(&self, i: usize, j: usize) -> (f64, f64) {
        assert!(
            j >= self.p.n_fluid && j < self.p.len(),
            "{j} is not a wall particle"
        );
        let vi = if i < self.p.n_fluid {
            (self.p.vx[i], self.p.vy[i])
        } else {
            self.rates.wall().own_velocity(i)
        };
        self.rates.wall().velocity(&self.p, i, j, vi)
    }
}

crate::simd::dispatched! {
    fn accelerations<>(ax: &mut [f64], ay: &mut [f64], div: &[[f64; 2]], ys: &[f64], scene: &Scene)
        => accelerations_for
}

/// a = div sigma / rho plus the scene's body force.
#[inline(always)]
fn accelerations_for<L: crate::simd::Lanes>(
    _: L,
    ax: &mut [f64],
    ay: &mut [f64],
    div: &[[f64; 2]],
    ys: &[f64],
    scene: &Scene,
) {
    let n = ax.len();
    let (ay, div, ys) = (&mut ay[..n], &div[..n], &ys[..n]);
    if !scene.forced() {
        for ((x, y), d) in ax.iter_mut().zip(ay.iter_mut()).zip(div) {
            *x = d[0];
            *y = d[1];
        }
    } else if scene.uniform_force() {
        let f = scene.body_force;
        for ((x, y), d) in ax.iter_mut().zip(ay.iter_mut()).zip(div) {
            *x = d[0] + f; // body force F along x, eq. 11
            *y = d[1];
        }
    } else {
        // The body force at each particle's height (Kolmogorov flow: F sin(2 pi y / L)).
        for (((x, y), d), &yi) in ax.iter_mut().zip(ay.iter_mut()).zip(div).zip(ys) {
            *x = d[0] + scene.force_at(yi);
            *y = d[1];
        }
    }
}
