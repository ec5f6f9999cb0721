//! `sphx pareto`: speed against error, measured on the same scene for every scheme.
//!
//! Each scheme (SPH eq. 14, CSPM, KGC, FPM eq. 22) runs the paper's Poiseuille scene at
//! 10 x 20, 20 x 40 and 40 x 80 fluid particles, from the lattice, a jittered lattice (a = 0.2 dx)
//! and the mesh-centroid layout, with h/dx and the physics unchanged and dt at 0.9 of the
//! explicit limits (Morris et al. 1997, eq. 16-18; at Re = 0.025 the viscous one, 0.125 h^2 / nu,
//! so dt / dx^2 is the same at every resolution). The runs go `jobs` at a time, one thread each,
//! the longest first; each case's memory is the heap its system holds.
//!
//! Beside the frontier: the convergence of the error with dx on the lattice from short runs
//! (adding 80 x 160), fitted by least squares (faer), and an error budget of FPM on the lattice,
//! one setting changed per row (wall treatment and its strength D, c, dt, h/dx, resolution).

use super::bench::Machine;
use crate::records::{Outcome, Provenance, RunReport, SCHEMA_VERSION};
use crate::run::{run_case, CaseSpec, Progress};
use crate::setup::resolve::{resolve_strict, Override};
use crate::setup::{Run, Variant};
use anyhow::Context;
use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use serde::Serialize;
use sph_core::kernel::KernelKind;
use sph_core::scene::LayoutKind;
use sph_core::wall::{WallKind, WallTreatment};
use sph_core::{ConfigError, RunConfig, Scheme, System};
use std::path::PathBuf;
use std::time::Instant;

/// The resolutions of the frontier (fluid particles across x and y).
pub const RESOLUTIONS: [(usize, usize); 3] = [(10, 20), (20, 40), (40, 80)];
/// The extra resolution of the convergence plot, run to [`ParetoOptions::fine_t_end`] only.
pub const FINE: (usize, usize) = (80, 160);
/// The schemes compared, in the order drawn.
pub const SCHEMES: [Scheme; 4] = [Scheme::Sph, Scheme::Cspm, Scheme::Kgc, Scheme::Fpm];
/// The jittered layout's amplitude (dx) and seed.
pub const JITTER: (f64, u64) = (0.2, 0);
/// dt as a fraction of the smallest explicit limit.
pub const DT_FRACTION: f64 = 0.9;

/// What `sphx pareto` runs.
#[derive(Clone, Debug)]
pub struct ParetoOptions {
    pub out: PathBuf,
    /// Horizon of the frontier runs and of the budget (s).
    pub t_end: f64,
    /// Horizon of the convergence runs (s).
    pub fine_t_end: f64,
    /// Leave out the runs of the error budget.
    pub no_budget: bool,
    /// Runs at once, one per thread (1: each run timed alone).
    pub jobs: usize,
}

impl ParetoOptions {
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.t_end.is_finite() && (0.01..=1e4).contains(&self.t_end)) {
            return Err(ConfigError {
                field: "t-end",
                value: self.t_end.to_string(),
                allowed: "0.01..=10000 s",
            });
        }
        if !(self.fine_t_end.is_finite() && (0.001..=self.t_end).contains(&self.fine_t_end)) {
            return Err(ConfigError {
                field: "fine-t-end",
                value: self.fine_t_end.to_string(),
                allowed: "0.001 s ..= t-end",
            });
        }
        if !(1..=256).contains(&self.jobs) {
            return Err(ConfigError {
                field: "jobs",
                value: self.jobs.to_string(),
                allowed: "1..=256",
            });
        }
        Ok(())
    }
}

/// The layouts of the frontier, in the order drawn.
pub const LAYOUTS: [LayoutKind; 3] = [LayoutKind::Lattice, LayoutKind::Jittered, LayoutKind::Mesh];

/// The paper's setup of `scheme` on `layout` at nx x ny, dt at [`DT_FRACTION`] of its limits.
pub fn case_config(scheme: Scheme, layout: LayoutKind, (nx, ny): (usize, usize)) -> RunConfig {
    let mut o = vec![
        Override::new("scheme", scheme.name()),
        Override::new("scene.nx", nx),
        Override::new("scene.ny", ny),
        Override::new("layout", layout.name()),
    ];
    if layout == LayoutKind::Jittered {
        o.push(Override::new("jitter", JITTER.0));
        o.push(Override::new("seed", JITTER.1));
    }
    o.push(Override::new("dt_factor", DT_FRACTION));
    resolve_strict(RunConfig::default(), &o).expect("the frontier's cases are valid")
}

/// One run of the frontier.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Row {
    pub scheme: Scheme,
    pub nx: usize,
    pub ny: usize,
    pub layout: LayoutKind,
    pub kernel: String,
    pub h_ratio: f64,
    pub dt: f64,
    pub steps: u64,
    pub threads: usize,
    pub wall_s: f64,
    /// Wall time per simulated second: the cost of one second of flow.
    pub wall_s_per_sim_s: f64,
    pub particle_steps_per_s: f64,
    /// L-inf and RMS error of v_x over v0 at 1 s (if the horizon reaches it) and at the horizon.
    pub linf_rel_1s: Option<f64>,
    pub rms_rel_1s: Option<f64>,
    /// `None` when the run ended before the horizon: a run that blew up is never on the front.
    pub linf_rel_end: Option<f64>,
    pub rms_rel_end: Option<f64>,
    /// (v_max - v0) / v0 at the horizon.
    pub vmax_rel_end: Option<f64>,
    /// The last time sampled: the horizon, or the last sample before the run ended early (s).
    pub t_reached: f64,
    /// The drift detector's verdict and its summary.
    pub drift: String,
    pub drift_summary: String,
    pub outcome: Outcome,
    /// The heap the run holds: particles, neighbour list, pair data, per-step buffers (bytes).
    pub heap_bytes: f64,
    /// No other row of the same layout is both cheaper and more accurate (L-inf at the horizon).
    pub non_dominated: bool,
}

/// One run of the convergence study.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct ConvergenceRow {
    pub scheme: Scheme,
    pub nx: usize,
    pub ny: usize,
    pub dx: f64,
    pub dt: f64,
    pub t: f64,
    pub linf_rel: Option<f64>,
    pub rms_rel: Option<f64>,
    pub wall_s: f64,
}

/// The least-squares fit ln e = p ln dx + b of one scheme's errors.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Fit {
    pub scheme: Scheme,
    /// The error measure fitted: `rms_rel` or `linf_rel`.
    pub measure: crate::records::Text,
    pub order: f64,
    pub intercept: f64,
    /// Coefficient of determination of the fit in log-log.
    pub r2: f64,
    pub points: usize,
}

/// One row of FPM's error budget on the lattice.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct BudgetRow {
    /// What is changed against the paper's setup ("paper setup" for none).
    pub change: String,
    /// The group it belongs to: wall, compressibility, dt, h/dx, kernel, resolution.
    pub group: crate::records::Text,
    pub config: RunConfig,
    pub vmax_rel_end: Option<f64>,
    pub linf_rel_end: Option<f64>,
    pub rms_rel_end: Option<f64>,
    pub wall_s: f64,
    pub outcome: Outcome,
}

/// `pareto.json`.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct ParetoReport {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub machine: Machine,
    pub t_end: f64,
    pub fine_t_end: f64,
    pub dt_fraction: f64,
    /// Runs at once (each on one thread); the wall times are those of runs sharing the machine
    /// this way.
    pub jobs: usize,
    pub rows: Vec<Row>,
    pub convergence: Vec<ConvergenceRow>,
    pub fits: Vec<Fit>,
    pub budget: Vec<BudgetRow>,
    pub wall_s: f64,
}

/// The heap a run of `config` holds (bytes), whatever its horizon: particles, neighbour list,
/// pair data and per-step buffers by their capacities, after a few steps. Counted by the system
/// itself, so it does not depend on what the process ran before (a resident-set probe inside one
/// process reads the allocator's reuse of earlier runs' memory instead).
fn memory_of(config: RunConfig) -> anyhow::Result<f64> {
    let mut sys = System::new(config)?;
    for _ in 0..20 {
        sys.advance();
    }
    Ok(sys.heap_bytes() as f64)
}

fn spec(name: String, config: RunConfig, t_end: f64) -> CaseSpec {
    let mut s = CaseSpec::new(name, config, t_end);
    s.sample_interval = (0.1f64).min(t_end).max(config.dt);
    s
}

fn rel(r: &RunReport, v: f64) -> f64 {
    (v - r.case.v0) / r.case.v0
}

/// Run `specs`, `jobs` at a time in a pool of their own, the costliest first (particles x
/// steps), each on one thread; the reports in the order of `specs`.
pub fn run_all(
    specs: &[CaseSpec],
    jobs: usize,
    progress: &Progress,
) -> anyhow::Result<Vec<RunReport>> {
    use rayon::prelude::*;
    let cost = |s: &CaseSpec| {
        let c = &s.config;
        (c.scene.nx * c.scene.ny) as f64 * s.t_end / c.dt
    };
    let mut order: Vec<usize> = (0..specs.len()).collect();
    order.sort_by(|&a, &b| cost(&specs[b]).total_cmp(&cost(&specs[a])));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("building the thread pool")?;
    let done: Vec<(usize, RunReport)> = pool.install(|| {
        order
            .par_iter()
            .with_max_len(1)
            .map(|&i| run_case(&specs[i], progress).map(|r| (i, r)))
            .collect::<Result<_, _>>()
    })?;
    let mut out: Vec<Option<RunReport>> = vec![None; specs.len()];
    for (i, r) in done {
        out[i] = Some(r);
    }
    Ok(out.into_iter().flatten().collect())
}

/// The frontier's cases, in layout, resolution, scheme order.
pub fn frontier_specs(t_end: f64) -> Vec<CaseSpec> {
    let mut v = Vec::new();
    for layout in LAYOUTS {
        for res in RESOLUTIONS {
            for scheme in SCHEMES {
                let cfg = case_config(scheme, layout, res);
                let name = format!("{}-{}-{}x{}", scheme.name(), layout.name(), res.0, res.1);
                v.push(spec(name, cfg, t_end));
            }
        }
    }
    v
}

/// A frontier row from its run and the heap its case holds.
pub fn row(layout: LayoutKind, r: &RunReport, heap: f64) -> Row {
    let cfg = r.case.config;
    let t_end = r.case.t_end;
    let last = r.samples.last();
    let wall = r.perf.wall_s;
    let sim = last.map_or(0.0, |s| s.t);
    let end = r.sample_at(t_end);
    Row {
        scheme: cfg.scheme,
        nx: cfg.scene.nx,
        ny: cfg.scene.ny,
        layout,
        kernel: cfg.kernel.name().to_string(),
        h_ratio: cfg.h_ratio,
        dt: cfg.dt,
        steps: r.perf.steps,
        threads: r.perf.threads,
        wall_s: wall,
        wall_s_per_sim_s: if sim > 0.0 { wall / sim } else { f64::NAN },
        particle_steps_per_s: r.perf.particle_steps_per_s,
        linf_rel_1s: (t_end >= 1.0)
            .then(|| r.sample_at(1.0).map(|s| s.linf_rel))
            .flatten(),
        rms_rel_1s: (t_end >= 1.0)
            .then(|| r.sample_at(1.0).map(|s| s.rms_rel))
            .flatten(),
        linf_rel_end: end.map(|s| s.linf_rel).filter(|v| v.is_finite()),
        rms_rel_end: end.map(|s| s.rms_rel).filter(|v| v.is_finite()),
        vmax_rel_end: end.map(|s| rel(r, s.vmax)).filter(|v| v.is_finite()),
        t_reached: sim,
        drift: format!("{:?}", r.drift.status).to_lowercase(),
        drift_summary: r.drift.summary.clone(),
        outcome: r.outcome.clone(),
        heap_bytes: heap,
        non_dominated: false,
    }
}

/// Mark the rows no other row of their layout dominates: another is at most as costly and at
/// most as wrong, and better in one of the two. A row without an error is never on the front.
pub fn mark_front(rows: &mut [Row]) {
    let key = |r: &Row| (r.wall_s_per_sim_s, r.linf_rel_end.unwrap_or(f64::NAN));
    let keys: Vec<(LayoutKind, f64, f64)> = rows
        .iter()
        .map(|r| {
            let (c, e) = key(r);
            (r.layout, c, e)
        })
        .collect();
    for (i, r) in rows.iter_mut().enumerate() {
        let (l, c, e) = keys[i];
        r.non_dominated = c.is_finite()
            && e.is_finite()
            && !keys.iter().enumerate().any(|(j, &(lj, cj, ej))| {
                j != i && lj == l && cj <= c && ej <= e && (cj < c || ej < e)
            });
    }
}

/// The convergence cases: every scheme on the lattice at every resolution and [`FINE`], to
/// `t_end`.
pub fn convergence_specs(t_end: f64) -> Vec<CaseSpec> {
    let mut v = Vec::new();
    for scheme in SCHEMES {
        for res in RESOLUTIONS.into_iter().chain([FINE]) {
            let cfg = case_config(scheme, LayoutKind::Lattice, res);
            let name = format!("{}-lattice-{}x{}-convergence", scheme.name(), res.0, res.1);
            v.push(spec(name, cfg, t_end));
        }
    }
    v
}

/// A convergence row from its run: the errors at its last sample.
pub fn convergence_row(r: &RunReport) -> ConvergenceRow {
    let cfg = r.case.config;
    let last = r.samples.last();
    ConvergenceRow {
        scheme: cfg.scheme,
        nx: cfg.scene.nx,
        ny: cfg.scene.ny,
        dx: cfg.scene.dx(),
        dt: cfg.dt,
        t: last.map_or(f64::NAN, |s| s.t),
        linf_rel: last.map(|s| s.linf_rel).filter(|v| v.is_finite()),
        rms_rel: last.map(|s| s.rms_rel).filter(|v| v.is_finite()),
        wall_s: r.perf.wall_s,
    }
}

/// Least-squares fit of ln y = p ln x + b (faer's QR) over the positive finite points: (p, b,
/// r^2). `None` with fewer than two points.
pub fn fit_order(points: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite() && *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let a = Mat::from_fn(pts.len(), 2, |i, j| if j == 0 { pts[i].0 } else { 1.0 });
    let b = Mat::from_fn(pts.len(), 1, |i, _| pts[i].1);
    let x = a.qr().solve_lstsq(&b);
    let (p, c) = (x[(0, 0)], x[(1, 0)]);
    let mean = pts.iter().map(|q| q.1).sum::<f64>() / pts.len() as f64;
    let ss_tot: f64 = pts.iter().map(|q| (q.1 - mean).powi(2)).sum();
    let ss_res: f64 = pts.iter().map(|q| (q.1 - (p * q.0 + c)).powi(2)).sum();
    let r2 = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        1.0
    };
    Some((p, c, r2))
}

/// The fits of every scheme's RMS and L-inf errors against dx.
pub fn fits(rows: &[ConvergenceRow]) -> Vec<Fit> {
    let mut out = Vec::new();
    for scheme in SCHEMES {
        for (measure, get) in [
            (
                "rms_rel",
                (|r: &ConvergenceRow| r.rms_rel) as fn(&ConvergenceRow) -> _,
            ),
            ("linf_rel", |r: &ConvergenceRow| r.linf_rel),
        ] {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.scheme == scheme)
                .filter_map(|r| Some((r.dx, get(r)?)))
                .collect();
            if let Some((order, intercept, r2)) = fit_order(&pts) {
                out.push(Fit {
                    scheme,
                    measure: measure.into(),
                    order,
                    intercept,
                    r2,
                    points: pts.len(),
                });
            }
        }
    }
    out
}

/// The budget's setups: the paper's FPM on the lattice at 20 x 40 (dt 1e-4 s), then one change
/// per row (the last kernel row, two: the named variant that the budget finds most accurate at
/// no more cost), each through the one resolver.
pub fn budget_configs() -> Vec<(String, &'static str, RunConfig)> {
    let base = Run::FpmLattice.config();
    let with = |o: Vec<Override>| resolve_strict(base, &o).expect("the budget's cases are valid");
    let mut v = vec![("paper setup".to_string(), "reference", base)];
    let d0 = match base.wall.treatment {
        WallTreatment::Repulsive(r) => r.repulsion.d,
        _ => f64::NAN,
    };
    v.push((
        format!("repulsive D x 0.1 ({:e})", 0.1 * d0),
        "wall",
        with(vec![Override::new("wall_d", 0.1 * d0)]),
    ));
    v.push((
        "repulsive D = 0 (no wall force)".into(),
        "wall",
        with(vec![Override::new("wall_d", 0.0)]),
    ));
    for kind in [WallKind::Morris, WallKind::Adami] {
        v.push((
            format!("{} walls", kind.name()),
            "wall",
            with(vec![Override::new("wall", kind.name())]),
        ));
    }
    for k in [2.0, 4.0] {
        v.push((
            format!("c x {k}"),
            "compressibility",
            with(vec![Override::new("sound_speed_factor", k)]),
        ));
    }
    for dt in [5e-5, 2.5e-5] {
        v.push((
            format!("dt = {dt:e} s"),
            "dt",
            with(vec![Override::new("dt", dt)]),
        ));
    }
    for h in [0.9, 1.0, 1.2, 1.3, 1.5] {
        v.push((
            format!("h = {h} dx"),
            "h/dx",
            with(vec![Override::new("h_ratio", h)]),
        ));
    }
    for (name, kernel) in [
        ("Wendland C2 kernel", KernelKind::WendlandC2),
        ("Wendland C4 kernel", KernelKind::WendlandC4),
    ] {
        v.push((
            name.into(),
            "kernel",
            with(vec![Override::new("kernel", kernel.name())]),
        ));
    }
    v.push((
        "Wendland C4 kernel, h = 1.0 dx (--variant wendland-c4-h1)".into(),
        "kernel",
        Variant::WendlandC4H1
            .config(base)
            .expect("the named setup is valid"),
    ));
    for res in [(10, 20), (40, 80)] {
        let at = |extra: Vec<Override>| {
            let mut o = vec![
                Override::new("scene.nx", res.0),
                Override::new("scene.ny", res.1),
            ];
            o.extend(extra);
            with(o)
        };
        // The paper's dt, or less where the finer scene's limits ask for it.
        let dt = base
            .dt
            .min(DT_FRACTION * at(Vec::new()).step_limits().min());
        let c = at(vec![Override::new("dt", dt)]);
        v.push((
            format!("{} x {} (dt {:.2e} s)", res.0, res.1, c.dt),
            "resolution",
            c,
        ));
    }
    v
}

/// A budget row from its run.
pub fn budget_row(change: String, group: &'static str, r: &RunReport) -> BudgetRow {
    // The horizon's sample: a run that ended early has no error at the horizon.
    let last = r.sample_at(r.case.t_end);
    BudgetRow {
        change,
        group: group.into(),
        config: r.case.config,
        vmax_rel_end: last.map(|s| rel(r, s.vmax)).filter(|v| v.is_finite()),
        linf_rel_end: last.map(|s| s.linf_rel).filter(|v| v.is_finite()),
        rms_rel_end: last.map(|s| s.rms_rel).filter(|v| v.is_finite()),
        wall_s: r.perf.wall_s,
        outcome: r.outcome.clone(),
    }
}

/// Run everything; [`crate::output::pareto_page`] writes `pareto.json`, `pareto.svg`,
/// `convergence.svg` and `index.html`.
pub fn pareto(opts: &ParetoOptions, progress: &Progress) -> anyhow::Result<ParetoReport> {
    opts.validate()?;
    let start = Instant::now();
    let front = frontier_specs(opts.t_end);
    let conv = convergence_specs(opts.fine_t_end);
    let budget: Vec<(String, &'static str, RunConfig)> = if opts.no_budget {
        Vec::new()
    } else {
        budget_configs()
    };
    let mut specs: Vec<CaseSpec> = front.iter().chain(&conv).cloned().collect();
    specs.extend(
        budget
            .iter()
            .enumerate()
            .map(|(k, (_, _, c))| spec(format!("fpm-budget-{k}"), *c, opts.t_end)),
    );
    for s in &specs {
        s.validate()?;
    }
    let reports = run_all(&specs, opts.jobs, progress)?;
    let (fr, rest) = reports.split_at(front.len());
    let (cr, br) = rest.split_at(conv.len());
    let mut rows = Vec::new();
    for (k, r) in fr.iter().enumerate() {
        let layout = LAYOUTS[k / (RESOLUTIONS.len() * SCHEMES.len())];
        rows.push(row(layout, r, memory_of(r.case.config)?));
    }
    mark_front(&mut rows);
    let convergence: Vec<ConvergenceRow> = cr.iter().map(convergence_row).collect();
    let fits = fits(&convergence);
    let budget = budget
        .into_iter()
        .zip(br)
        .map(|((change, group, _), r)| budget_row(change, group, r))
        .collect();
    let report = ParetoReport {
        schema_version: SCHEMA_VERSION,
        provenance: Provenance::current(),
        machine: Machine::current(),
        t_end: opts.t_end,
        fine_t_end: opts.fine_t_end,
        dt_fraction: DT_FRACTION,
        jobs: opts.jobs,
        rows,
        convergence,
        fits,
        budget,
        wall_s: start.elapsed().as_secs_f64(),
    };
    Ok(report)
}
