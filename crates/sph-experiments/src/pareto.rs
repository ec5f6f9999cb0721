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

use crate::bench::Machine;
use crate::plot::{self, LogLogPanel, LogLogSeries, Marker};
use crate::progress::Progress;
use crate::report::{
    esc, write_atomic, write_json, Outcome, Provenance, RunReport, SCHEMA_VERSION,
};
use crate::runner::{run_case, CaseSpec};
use anyhow::Context;
use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use serde::Serialize;
use sph_core::kernel::KernelKind;
use sph_core::scene::{Layout, Poiseuille};
use sph_core::wall::{WallKind, WallTreatment};
use sph_core::{ConfigError, RunConfig, Scheme, System};
use std::path::{Path, PathBuf};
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

/// The layouts of the frontier.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ParetoLayout {
    Lattice,
    Jittered,
    Mesh,
}

impl ParetoLayout {
    pub const ALL: [ParetoLayout; 3] = [
        ParetoLayout::Lattice,
        ParetoLayout::Jittered,
        ParetoLayout::Mesh,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ParetoLayout::Lattice => "lattice",
            ParetoLayout::Jittered => "jittered",
            ParetoLayout::Mesh => "mesh",
        }
    }

    fn layout(self) -> Layout {
        match self {
            ParetoLayout::Lattice => Layout::Lattice,
            ParetoLayout::Jittered => Layout::Jittered {
                amplitude: JITTER.0,
                seed: JITTER.1,
            },
            ParetoLayout::Mesh => Layout::mesh(0),
        }
    }
}

/// The paper's setup of `scheme` on `layout` at nx x ny, dt at [`DT_FRACTION`] of its limits.
pub fn case_config(scheme: Scheme, layout: ParetoLayout, (nx, ny): (usize, usize)) -> RunConfig {
    let base = RunConfig::default();
    let mut c = RunConfig {
        scheme,
        layout: layout.layout(),
        scene: Poiseuille {
            nx,
            ny,
            ..base.scene
        },
        ..base
    };
    c.dt = DT_FRACTION * c.step_limits().min();
    c
}

/// One run of the frontier.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub scheme: Scheme,
    pub nx: usize,
    pub ny: usize,
    pub layout: ParetoLayout,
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
#[derive(Clone, Debug, Serialize)]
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
#[derive(Clone, Debug, Serialize)]
pub struct Fit {
    pub scheme: Scheme,
    /// The error measure fitted: `rms_rel` or `linf_rel`.
    pub measure: &'static str,
    pub order: f64,
    pub intercept: f64,
    /// Coefficient of determination of the fit in log-log.
    pub r2: f64,
    pub points: usize,
}

/// One row of FPM's error budget on the lattice.
#[derive(Clone, Debug, Serialize)]
pub struct BudgetRow {
    /// What is changed against the paper's setup ("paper setup" for none).
    pub change: String,
    /// The group it belongs to: wall, compressibility, dt, h/dx, kernel, resolution.
    pub group: &'static str,
    pub config: RunConfig,
    pub vmax_rel_end: Option<f64>,
    pub linf_rel_end: Option<f64>,
    pub rms_rel_end: Option<f64>,
    pub wall_s: f64,
    pub outcome: Outcome,
}

/// `pareto.json`.
#[derive(Clone, Debug, Serialize)]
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
    for layout in ParetoLayout::ALL {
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
pub fn row(layout: ParetoLayout, r: &RunReport, heap: f64) -> Row {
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
    let keys: Vec<(ParetoLayout, f64, f64)> = rows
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
            let cfg = case_config(scheme, ParetoLayout::Lattice, res);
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
                    measure,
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
/// no more cost).
pub fn budget_configs() -> Vec<(String, &'static str, RunConfig)> {
    let base = crate::reproduce::Run::FpmLattice.config();
    let mut v = vec![("paper setup".to_string(), "reference", base)];
    let with_d = |d: f64| {
        let mut c = base;
        if let WallTreatment::Repulsive(ref mut r) = c.wall.treatment {
            r.repulsion.d = d;
        }
        c
    };
    let d0 = match base.wall.treatment {
        WallTreatment::Repulsive(r) => r.repulsion.d,
        _ => f64::NAN,
    };
    v.push((
        format!("repulsive D x 0.1 ({:e})", 0.1 * d0),
        "wall",
        with_d(0.1 * d0),
    ));
    v.push((
        "repulsive D = 0 (no wall force)".into(),
        "wall",
        with_d(0.0),
    ));
    for kind in [WallKind::Morris, WallKind::Adami] {
        v.push((
            format!("{} walls", kind.name()),
            "wall",
            RunConfig {
                wall: base.wall.with_kind(kind),
                ..base
            },
        ));
    }
    for k in [2.0, 4.0] {
        v.push((
            format!("c x {k}"),
            "compressibility",
            RunConfig {
                sound_speed: Some(k * base.sound_speed()),
                ..base
            },
        ));
    }
    for dt in [5e-5, 2.5e-5] {
        v.push((format!("dt = {dt:e} s"), "dt", RunConfig { dt, ..base }));
    }
    for h in [0.9, 1.0, 1.2, 1.3, 1.5] {
        v.push((
            format!("h = {h} dx"),
            "h/dx",
            RunConfig { h_ratio: h, ..base },
        ));
    }
    v.push((
        "Wendland C2 kernel".into(),
        "kernel",
        RunConfig {
            kernel: KernelKind::WendlandC2,
            ..base
        },
    ));
    v.push((
        "Wendland C4 kernel".into(),
        "kernel",
        RunConfig {
            kernel: KernelKind::WendlandC4,
            ..base
        },
    ));
    v.push((
        "Wendland C4 kernel, h = 1.0 dx (--variant wendland-c4-h1)".into(),
        "kernel",
        crate::cli::VariantArg::WendlandC4H1.apply(base),
    ));
    for res in [(10, 20), (40, 80)] {
        let mut c = RunConfig {
            scene: Poiseuille {
                nx: res.0,
                ny: res.1,
                ..base.scene
            },
            ..base
        };
        c.dt = base.dt.min(DT_FRACTION * c.step_limits().min());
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
        group,
        config: r.case.config,
        vmax_rel_end: last.map(|s| rel(r, s.vmax)).filter(|v| v.is_finite()),
        linf_rel_end: last.map(|s| s.linf_rel).filter(|v| v.is_finite()),
        rms_rel_end: last.map(|s| s.rms_rel).filter(|v| v.is_finite()),
        wall_s: r.perf.wall_s,
        outcome: r.outcome.clone(),
    }
}

/// Run everything and write `pareto.json`, `pareto.svg`, `convergence.svg` and `index.html`
/// into `opts.out`.
pub fn pareto(opts: &ParetoOptions, progress: &Progress) -> anyhow::Result<ParetoReport> {
    opts.validate()?;
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating output directory {}", opts.out.display()))?;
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
        let layout = ParetoLayout::ALL[k / (RESOLUTIONS.len() * SCHEMES.len())];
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
    write_outputs(&report, &opts.out)?;
    Ok(report)
}

fn marker(s: Scheme) -> Marker {
    match s {
        Scheme::Sph => Marker::Circle,
        Scheme::Cspm => Marker::Square,
        Scheme::Kgc => Marker::Triangle,
        Scheme::Fpm => Marker::Cross,
    }
}

fn scheme_index(s: Scheme) -> usize {
    SCHEMES.iter().position(|&x| x == s).unwrap_or(0)
}

/// The figures, the JSON and the page.
pub fn write_outputs(r: &ParetoReport, out: &Path) -> anyhow::Result<()> {
    write_json(&out.join("pareto.json"), r)?;
    let panels: Vec<LogLogPanel> = ParetoLayout::ALL
        .iter()
        .map(|&layout| {
            let rows: Vec<&Row> = r.rows.iter().filter(|x| x.layout == layout).collect();
            let pt = |x: &Row| (x.wall_s_per_sim_s, x.linf_rel_end.unwrap_or(f64::NAN));
            let mut series = Vec::new();
            for (k, res) in RESOLUTIONS.iter().enumerate() {
                let mut pts: Vec<&Row> = rows
                    .iter()
                    .copied()
                    .filter(|x| (x.nx, x.ny) == *res)
                    .collect();
                pts.sort_by(|a, b| a.wall_s_per_sim_s.total_cmp(&b.wall_s_per_sim_s));
                series.push(LogLogSeries {
                    name: Some(format!("{} x {}", res.0, res.1)),
                    points: pts.iter().map(|x| pt(x)).collect(),
                    colour: Some(k),
                    marker: None,
                    line: true,
                    dashed: false,
                });
                for x in pts {
                    series.push(LogLogSeries {
                        name: None,
                        points: vec![pt(x)],
                        colour: Some(k),
                        marker: Some(marker(x.scheme)),
                        line: false,
                        dashed: false,
                    });
                }
            }
            for s in SCHEMES {
                // Legend entries for the shapes (no points of their own).
                series.push(LogLogSeries {
                    name: Some(s.name().to_uppercase()),
                    points: Vec::new(),
                    colour: None,
                    marker: Some(marker(s)),
                    line: false,
                    dashed: false,
                });
            }
            LogLogPanel {
                caption: match layout {
                    ParetoLayout::Jittered => {
                        format!("from the lattice jittered by up to {} dx", JITTER.0)
                    }
                    _ => format!("from the {}", layout.name()),
                },
                series,
                ringed: rows
                    .iter()
                    .filter(|x| x.non_dominated)
                    .map(|x| pt(x))
                    .collect(),
            }
        })
        .collect();
    plot::loglog_panels_svg(
        &out.join("pareto.svg"),
        &format!(
            "Cost against error at t = {} s (ringed: not dominated)",
            plot::fmt_sig(r.t_end)
        ),
        (
            "wall time per simulated second (s)",
            "L-inf error of v_x / v0",
        ),
        &panels,
    )?;
    let mut series = Vec::new();
    // Every (dx, error) drawn, for the guides.
    let mut drawn: Vec<(f64, f64)> = Vec::new();
    for s in SCHEMES {
        let pts: Vec<(f64, f64)> = r
            .convergence
            .iter()
            .filter(|c| c.scheme == s)
            .filter_map(|c| Some((c.dx, c.rms_rel?)))
            .collect();
        drawn.extend(pts.iter().filter(|p| p.0 > 0.0 && p.1 > 0.0));
        let fit = r
            .fits
            .iter()
            .find(|f| f.scheme == s && f.measure == "rms_rel");
        series.push(LogLogSeries {
            name: Some(match fit {
                Some(f) => format!("{}: order {:.2}", s.name().to_uppercase(), f.order),
                None => s.name().to_uppercase(),
            }),
            points: pts.clone(),
            colour: Some(scheme_index(s)),
            marker: Some(marker(s)),
            line: true,
            dashed: false,
        });
        if let Some(f) = fit {
            series.push(LogLogSeries {
                name: None,
                points: pts
                    .iter()
                    .map(|&(x, _)| (x, (f.intercept + f.order * x.ln()).exp()))
                    .collect(),
                colour: Some(scheme_index(s)),
                marker: None,
                line: true,
                dashed: true,
            });
        }
    }
    // Guides: slopes 1 and 2 through the middle of the data.
    if !drawn.is_empty() {
        let x0 = drawn.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let x1 = drawn.iter().map(|p| p.0).fold(0.0, f64::max);
        // Through the geometric mean of the errors at the middle dx.
        let ymid = (drawn.iter().map(|p| p.1.ln()).sum::<f64>() / drawn.len() as f64).exp();
        let xm = (x0 * x1).sqrt();
        for (p, name) in [(1.0, "slope 1"), (2.0, "slope 2")] {
            series.push(LogLogSeries {
                name: Some(name.into()),
                points: [x0, x1]
                    .iter()
                    .map(|&x| (x, ymid * (x / xm).powf(p)))
                    .collect(),
                colour: None,
                marker: None,
                line: true,
                dashed: p == 2.0,
            });
        }
    }
    plot::loglog_panels_svg(
        &out.join("convergence.svg"),
        &format!(
            "RMS error at t = {} s against dx, lattice, dt / dx^2 fixed",
            plot::fmt_sig(r.fine_t_end)
        ),
        ("dx (m)", "RMS error of v_x / v0"),
        &[LogLogPanel {
            caption: "dashed: least-squares fit; grey: guides".into(),
            series,
            ringed: Vec::new(),
        }],
    )?;
    write_atomic(&out.join("index.html"), page(r).as_bytes())?;
    Ok(())
}

fn pct(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| format!("{:.3} %", 100.0 * v))
}

/// The page: the frontier with its table, the convergence with its fits, the budget.
fn page(r: &ParetoReport) -> String {
    let mut h = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>Speed against error</title>\n<style>body{font-family:sans-serif;max-width:80em;margin:2em auto;padding:0 1em}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:.2em .5em;text-align:right}th{background:#eee}img{max-width:100%;border:1px solid #ddd}figcaption{color:#333;margin:.3em 0 1em}</style></head><body>\n<p><a href=\"../index.html\">all reproductions</a></p>\n<h1>Speed against error: SPH, CSPM, KGC and FPM on the paper's Poiseuille flow</h1>\n",
    );
    h += &format!(
        "<p>sphx {} at commit <code>{}</code>, on {} ({} threads, {}); {} runs in {:.0} s. The scene of Liu &amp; Chang (2010), Sec. 4 (l = 1 mm, nu = 1e-6 m<sup>2</sup>/s, F = 2e-4 m/s<sup>2</sup>, Re = 0.025), h = 1.1 dx, the cubic spline, repulsive wall rows; dt = {} of the explicit limits (viscous at every resolution, so dt / dx<sup>2</sup> is fixed). Horizon {} s (the flow is steady to 5e-5 by 1 s); convergence runs to {} s.</p>\n",
        esc(r.provenance.crate_version),
        esc(r.provenance.git_commit),
        esc(&r.machine.cpu_model),
        r.machine.cores,
        r.machine.simd,
        r.rows.len() + r.convergence.len() + r.budget.len(),
        r.wall_s,
        r.dt_fraction,
        plot::fmt_sig(r.t_end),
        plot::fmt_sig(r.fine_t_end)
    );
    h += "<figure><a href=\"pareto.svg\"><img src=\"pareto.svg\" alt=\"Pareto plot\"></a><figcaption>Wall time per simulated second against the L-inf error of v<sub>x</sub> over v0 at the horizon, one panel per layout; colour = resolution, shape = scheme (circle SPH, square CSPM, triangle KGC, cross FPM); ringed: no other run of the layout is both cheaper and more accurate. The paper has no such figure: it compares SPH and FPM at one resolution (Figs. 3-7).</figcaption></figure>\n";
    h += "<h2>The runs</h2>\n<table><tr><th>layout</th><th>scheme</th><th>nx x ny</th><th>dt (s)</th><th>threads</th><th>wall s per sim. s</th><th>particle-steps/s</th><th>L-inf at 1 s</th><th>RMS at 1 s</th><th>L-inf at end</th><th>RMS at end</th><th>(v<sub>max</sub> - v0) / v0</th><th>drift</th><th>heap</th><th>front</th></tr>\n";
    for x in &r.rows {
        h += &format!(
            "<tr><td>{}</td><td>{}</td><td>{} x {}</td><td>{:.2e}</td><td>{}</td><td>{}</td><td>{:.2e}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td title=\"{}\">{}</td><td>{:.1} MB</td><td>{}</td></tr>\n",
            x.layout.name(),
            x.scheme.name().to_uppercase(),
            x.nx,
            x.ny,
            x.dt,
            x.threads,
            plot::fmt_sig(x.wall_s_per_sim_s),
            x.particle_steps_per_s,
            pct(x.linf_rel_1s),
            pct(x.rms_rel_1s),
            match x.linf_rel_end {
                None if x.t_reached < r.t_end => format!(
                    "<span title=\"{}\">lost at {} s</span>",
                    esc(&x.outcome.to_string()),
                    plot::fmt_sig(x.t_reached)
                ),
                v => pct(v),
            },
            pct(x.rms_rel_end),
            pct(x.vmax_rel_end),
            esc(&x.drift_summary),
            esc(&x.drift),
            x.heap_bytes / 1e6,
            if x.non_dominated { "yes" } else { "" }
        );
    }
    h += "</table>\n";
    h += &format!("<h2>Convergence on the lattice</h2>\n<figure><a href=\"convergence.svg\"><img src=\"convergence.svg\" alt=\"convergence plot\"></a><figcaption>RMS error of v<sub>x</sub> over v0 at t = {} s (the transient, against the analytic series) against dx, with the least-squares fit of ln e on ln dx per scheme (faer) and guides of slope 1 and 2. dt is 0.9 of the viscous limit at every dx, so dt / dx<sup>2</sup> is fixed and the time-step error falls with the spatial one; the budget below shows dt's own share. The paper gives no convergence study.</figcaption></figure>\n<table><tr><th>scheme</th><th>measure</th><th>fitted order</th><th>r<sup>2</sup></th><th>points</th></tr>\n", plot::fmt_sig(r.fine_t_end));
    for f in &r.fits {
        h += &format!(
            "<tr><td>{}</td><td>{}</td><td>{:.2}</td><td>{:.3}</td><td>{}</td></tr>\n",
            f.scheme.name().to_uppercase(),
            f.measure,
            f.order,
            f.r2,
            f.points
        );
    }
    h += "</table>\n<table><tr><th>scheme</th><th>nx x ny</th><th>dx (m)</th><th>dt (s)</th><th>L-inf</th><th>RMS</th><th>wall time</th></tr>\n";
    for c in &r.convergence {
        h += &format!(
            "<tr><td>{}</td><td>{} x {}</td><td>{:.3e}</td><td>{:.2e}</td><td>{}</td><td>{}</td><td>{:.1} s</td></tr>\n",
            c.scheme.name().to_uppercase(),
            c.nx,
            c.ny,
            c.dx,
            c.dt,
            pct(c.linf_rel),
            pct(c.rms_rel),
            c.wall_s
        );
    }
    h += "</table>\n";
    if !r.budget.is_empty() {
        h += &format!("<h2>FPM on the lattice: what its error is made of</h2>\n<p>The paper's FPM setup at 20 x 40 (Table 1, regular rows: v<sub>max</sub> 0.053-0.056 % above v0), one setting changed per row, each run to {} s.</p>\n<table><tr><th>group</th><th>change</th><th>(v<sub>max</sub> - v0) / v0</th><th>L-inf</th><th>RMS</th><th>wall time</th><th>outcome</th></tr>\n", plot::fmt_sig(r.t_end));
        for b in &r.budget {
            h += &format!(
                "<tr><td>{}</td><td style=\"text-align:left\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1} s</td><td style=\"text-align:left\">{}</td></tr>\n",
                b.group,
                esc(&b.change),
                pct(b.vmax_rel_end),
                pct(b.linf_rel_end),
                pct(b.rms_rel_end),
                b.wall_s,
                esc(&b.outcome.to_string())
            );
        }
        h += "</table>\n";
    }
    h += "<p><a href=\"pareto.json\">pareto.json</a> holds every number on this page.</p>\n</body></html>\n";
    h
}
