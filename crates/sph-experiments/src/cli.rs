//! The `sphx` command line: parse, validate into a [`RunConfig`], dispatch. Exit codes:
//! 0 success (a run that drifted or diverged is a result, not a failure), 1 a runtime error
//! (I/O), 2 invalid input.

use crate::bench::{bench, scale, BenchReport};
use crate::progress::Progress;
use crate::report::write_json;
use crate::reproduce::{reproduce, Which};
use crate::search;
use clap::{Args, Parser, Subcommand, ValueEnum};
use sph_core::kernel::KernelKind;
use sph_core::physics::eos::Eos;
use sph_core::scene::{Layout, LayoutKind};
use sph_core::wall::{WallKind, WallTreatment};
use sph_core::{ConfigError, DensityModel, RunConfig, Scheme, Viscosity};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "sphx",
    version,
    about = "Reproduce Liu & Chang (2010): SPH, CSPM, KGC and FPM on periodic Poiseuille flow"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run one of the paper's reproductions and write its JSON and SVG files.
    Reproduce {
        /// fig2 (layouts), fig3 (SPH, lattice), fig5 (SPH, mesh), fig6 (FPM, lattice), fig7 and
        /// fig8 (FPM, mesh), table1 (FPM maximum velocity), or all of them with an index page.
        which: Which,
        /// Output directory [default: reports/<which>; reports for all].
        #[arg(long)]
        out: Option<PathBuf>,
        /// End time (s) [default: 30].
        #[arg(long)]
        t_end: Option<f64>,
        /// Write ParaView particle snapshots (.vtp, with a .pvd time index) every EVERY steps,
        /// and of the first and last state, into OUT/vtk/<run>/; the results are unchanged.
        #[arg(long, value_name = "EVERY", value_parser = parse_vtk_every)]
        vtk: Option<u64>,
        #[command(flatten)]
        opts: CaseOpts,
    },
    /// Search the paper's open choices (wall, wall offset, EOS, density model, dt) for
    /// conventional SPH on the lattice, and classify each run against the paper's Fig. 3.
    Search {
        /// Output directory.
        #[arg(long, default_value = "reports/search")]
        out: PathBuf,
        /// End time (s).
        #[arg(long, default_value_t = 30.0)]
        t_end: f64,
        /// Run only the grid points whose name contains this text (e.g. "morris").
        #[arg(long)]
        only: Option<String>,
        /// Hide the progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Linear stability along a run: eigenvalues of the rates' Jacobian in (v, rho) at the
    /// frozen positions, at the given times (the last is the run's end) [default case: FPM
    /// from the mesh].
    Spectrum {
        /// Times (s) at which to take the spectrum.
        #[arg(long, value_delimiter = ',', default_value = "0,5,10,15,17")]
        times: Vec<f64>,
        /// Output directory [default: reports/spectrum, or reports/spectrum-<option>-<value>...
        /// with options].
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        opts: CaseOpts,
    },
    /// Run a study file (experiments/*.toml): its members in parallel, each record written
    /// atomically to DIR/members/, then DIR/summary.json and DIR/index.html.
    Study {
        /// The study file.
        file: PathBuf,
        /// Output directory [default: reports/studies/<name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Members run at once, one per thread [default: the machine's cores].
        #[arg(long)]
        jobs: Option<usize>,
        /// Skip the members whose records are complete (verified); rerun the others.
        #[arg(long)]
        resume: bool,
        /// Run shard K of N (K/N, 1-based): every N-th member from the K-th.
        #[arg(long)]
        shard: Option<String>,
        /// End a member once its drift is confirmed.
        #[arg(long)]
        stop_on_drift: bool,
        /// List the members and the estimated wall time, and run nothing.
        #[arg(long)]
        dry_run: bool,
        /// Hide the progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Write DIR/summary.json and DIR/index.html from a study directory's member records (a
    /// partial or merged study too).
    Summarize { dir: PathBuf },
    /// Combine the member records of shard directories of one study into --out; refuses
    /// directories of different study definitions.
    Merge {
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Speed against error: every scheme at 10 x 20, 20 x 40 and 40 x 80 from the lattice, a
    /// jittered lattice and the mesh, timed alone; the convergence with dx on the lattice (with
    /// 80 x 160, short runs); FPM's error budget. Writes pareto.json, pareto.svg,
    /// convergence.svg and index.html.
    Pareto {
        /// Output directory.
        #[arg(long, default_value = "reports/pareto")]
        out: PathBuf,
        /// Horizon of the frontier and budget runs (s).
        #[arg(long, default_value_t = 1.0)]
        t_end: f64,
        /// Horizon of the convergence runs (s).
        #[arg(long, default_value_t = 0.1)]
        fine_t_end: f64,
        /// Leave out FPM's error budget.
        #[arg(long)]
        no_budget: bool,
        /// Runs at once, one thread each (1: every run timed alone) [default: the machine's
        /// cores].
        #[arg(long)]
        jobs: Option<usize>,
        /// Hide the progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Measure solver speed on the fig3 case, one thread, every scheme; with --scale, steps of
    /// the same scene refined up to 819 200 fluid particles.
    Bench {
        /// Also write the figures as JSON to this file.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Time steps per timed run.
        #[arg(long, default_value_t = 20_000)]
        steps: u64,
        /// Timed runs per scheme (the best is reported).
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Schemes to time.
        #[arg(
            long,
            value_enum,
            value_delimiter = ',',
            default_value = "sph,cspm,kgc,fpm"
        )]
        schemes: Vec<Scheme>,
        /// Also time the refined scenes (N = 800 to 819 200 fluid particles, h/dx fixed):
        /// seconds per step, particle-steps/s and peak memory per particle, with one thread and
        /// with all, for SPH and FPM.
        #[arg(long)]
        scale: bool,
        /// The largest refinement of --scale, as fluid particles.
        #[arg(long, default_value_t = 819_200)]
        scale_max: usize,
    },
    /// Check the report pages under DIR: every relative link and image resolves, no external
    /// request, and each page loads in headless Chromium with every image rendered and no
    /// script error. Exit 1 if a page fails, 3 if no browser is found.
    CheckPages(crate::pages::CheckPagesArgs),
}

/// Named setups (`--variant`); the other options apply on top.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum VariantArg {
    /// The paper as literally stated: one repulsive wall row, p = c^2 rho, continuity.
    Literal,
    /// The search's closest to the paper's Fig. 3 within its open choices: Morris walls,
    /// p = c^2 (rho - rho0), density summation (reports/search/search.md).
    MorrisOffsetSummation,
    /// The most accurate setup of FPM's error budget on the lattice that costs no more: the
    /// Wendland C4 kernel at h = 1.0 dx (support 2h as the cubic spline's, fewer neighbours than
    /// at the paper's 1.1 dx).
    #[value(name = "wendland-c4-h1")]
    WendlandC4H1,
}

impl VariantArg {
    pub fn apply(self, c: RunConfig) -> RunConfig {
        match self {
            VariantArg::Literal => c,
            VariantArg::MorrisOffsetSummation => search::Choice {
                wall: WallKind::Morris,
                wall_offset: 0.0,
                eos: Eos::Offset,
                density: DensityModel::Summation,
                dt: c.dt,
                viscosity: c.viscosity,
            }
            .apply(c),
            VariantArg::WendlandC4H1 => RunConfig {
                kernel: KernelKind::WendlandC4,
                h_ratio: 1.0,
                ..c
            },
        }
    }

    pub fn name(self) -> String {
        self.to_possible_value()
            .map_or(String::new(), |p| p.get_name().to_string())
    }
}

/// Options that change a reproduction's case; unset ones keep the reproduction's defaults. The
/// choices are the core's own enums, so their names are those of the JSON reports.
#[derive(Args, Debug, Clone, Default)]
pub struct CaseOpts {
    /// A named setup, applied before the other options [default: literal].
    #[arg(long, value_enum)]
    pub variant: Option<VariantArg>,
    /// The particle approximation (consistency correction).
    #[arg(long, value_enum)]
    pub scheme: Option<Scheme>,
    /// The wall treatment, with its default parameters.
    #[arg(long, value_enum)]
    pub wall: Option<WallKind>,
    #[arg(long, value_enum)]
    pub eos: Option<Eos>,
    #[arg(long, value_enum)]
    pub density: Option<DensityModel>,
    #[arg(long, value_enum)]
    pub viscosity: Option<Viscosity>,
    /// delta of delta-SPH density diffusion (0: off, the paper's; Molteni & Colagrossi: 0.1).
    #[arg(long)]
    pub density_diffusion: Option<f64>,
    /// C of Xu et al. (2009) particle shifting (0: off, the paper's).
    #[arg(long)]
    pub shifting: Option<f64>,
    /// eps of XSPH velocity averaging in the position update (Monaghan 1989; 0: off, the
    /// paper's; Liu & Liu's code: 0.3).
    #[arg(long)]
    pub xsph: Option<f64>,
    #[arg(long, value_enum)]
    pub kernel: Option<KernelKind>,
    /// Time step (s).
    #[arg(long)]
    pub dt: Option<f64>,
    /// h / dx of the lattice layouts and the walls (the mesh's fluid h is 2 sqrt(A / pi)).
    #[arg(long)]
    pub h_ratio: Option<f64>,
    /// Sound speed (m/s) [default: Morris's estimate, paper eq. 17].
    #[arg(long)]
    pub sound_speed: Option<f64>,
    /// Wall-particle x offset against the fluid columns, in units of dx.
    #[arg(long)]
    pub wall_offset: Option<f64>,
    /// Repulsive-force strength D (m^2/s^2); repulsive walls only.
    #[arg(long)]
    pub wall_d: Option<f64>,
    /// Initial layout [default: the reproduction's].
    #[arg(long, value_enum)]
    pub layout: Option<LayoutKind>,
    /// Seed of the mesh or of the jitter [default: 0]; refused where no run has a seeded layout.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Jitter amplitude, in units of dx (with --layout jittered) [default: 0.1].
    #[arg(long)]
    pub jitter: Option<f64>,
    /// Hide the progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// Write the runs' JSON without the per-particle profiles and snapshots (the figures are
    /// still drawn from them): for variants kept beside the literal results.
    #[arg(long)]
    pub slim: bool,
}

/// Which of the options that apply to some setups only took effect on a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Applied {
    pub seed: bool,
    pub wall_d: bool,
}

impl Applied {
    pub fn or(self, o: Applied) -> Applied {
        Applied {
            seed: self.seed || o.seed,
            wall_d: self.wall_d || o.wall_d,
        }
    }
}

impl CaseOpts {
    /// Options that only make sense together.
    pub fn check(&self) -> Result<(), ConfigError> {
        if let Some(a) = self.jitter {
            if self.layout != Some(LayoutKind::Jittered) {
                return Err(ConfigError {
                    field: "jitter",
                    value: a.to_string(),
                    allowed: "only with --layout jittered",
                });
            }
            // The configuration's own range (layout.amplitude), under the option's name.
            if !(a.is_finite() && (0.0..=0.5).contains(&a)) {
                return Err(ConfigError {
                    field: "jitter",
                    value: a.to_string(),
                    allowed: "0..=0.5 (in units of dx)",
                });
            }
        }
        Ok(())
    }

    /// The options given, as a folder-name suffix (`morris-offset-summation`,
    /// `scheme-kgc-kernel-gaussian`, ...), or `None` for the literal setup.
    pub fn suffix(&self) -> Option<String> {
        let mut parts: Vec<String> = Vec::new();
        if let Some(v) = self.variant.filter(|&v| v != VariantArg::Literal) {
            parts.push(v.name());
        }
        let mut named = |key: &str, value: Option<String>| {
            if let Some(v) = value {
                parts.push(format!("{key}-{v}"));
            }
        };
        named("scheme", self.scheme.map(|v| v.to_string()));
        named("wall", self.wall.map(|v| v.to_string()));
        named("eos", self.eos.map(|v| v.to_string()));
        named("density", self.density.map(|v| v.to_string()));
        named("viscosity", self.viscosity.map(|v| v.to_string()));
        named(
            "density-diffusion",
            self.density_diffusion.map(|v| v.to_string()),
        );
        named("shifting", self.shifting.map(|v| v.to_string()));
        named("xsph", self.xsph.map(|v| v.to_string()));
        named("kernel", self.kernel.map(|v| v.to_string()));
        named("dt", self.dt.map(|v| v.to_string()));
        named("h-ratio", self.h_ratio.map(|v| v.to_string()));
        named("sound-speed", self.sound_speed.map(|v| v.to_string()));
        named("wall-offset", self.wall_offset.map(|v| v.to_string()));
        named("wall-d", self.wall_d.map(|v| v.to_string()));
        named("layout", self.layout.map(|v| v.to_string()));
        named("seed", self.seed.map(|v| v.to_string()));
        named("jitter", self.jitter.map(|v| v.to_string()));
        (!parts.is_empty()).then(|| parts.join("-"))
    }

    /// Refuse an option that took effect on none of the runs it was given for.
    pub fn refuse_unused(&self, applied: Applied) -> Result<(), ConfigError> {
        if let (Some(s), false) = (self.seed, applied.seed) {
            return Err(ConfigError {
                field: "seed",
                value: s.to_string(),
                allowed:
                    "only where a run has a seeded layout (mesh or jittered); the lattice has none",
            });
        }
        if let (Some(d), false) = (self.wall_d, applied.wall_d) {
            return Err(ConfigError {
                field: "wall-d",
                value: d.to_string(),
                allowed: "only with repulsive walls (--wall repulsive)",
            });
        }
        Ok(())
    }

    /// Apply the options to a reproduction's default configuration; says which of the
    /// setup-dependent options took effect.
    pub fn apply(&self, mut c: RunConfig) -> (RunConfig, Applied) {
        let mut used = Applied::default();
        if let Some(v) = self.variant {
            c = v.apply(c);
        }
        if let Some(s) = self.scheme {
            c.scheme = s;
        }
        let seed = self.seed.unwrap_or(0);
        match self.layout {
            Some(LayoutKind::Lattice) => c.layout = Layout::Lattice,
            Some(LayoutKind::Mesh) => c.layout = Layout::mesh(seed),
            Some(LayoutKind::Jittered) => {
                c.layout = Layout::Jittered {
                    amplitude: self.jitter.unwrap_or(0.1),
                    seed,
                }
            }
            None => match &mut c.layout {
                Layout::Lattice => {}
                Layout::Mesh(m) => m.seed = self.seed.unwrap_or(m.seed),
                Layout::Jittered { amplitude, seed: s } => {
                    *amplitude = self.jitter.unwrap_or(*amplitude);
                    *s = self.seed.unwrap_or(*s);
                }
            },
        }
        used.seed = self.seed.is_some() && c.layout.seed().is_some();
        if let Some(w) = self.wall {
            c.wall = c.wall.with_kind(w);
        }
        if let Some(e) = self.eos {
            c.eos = e;
        }
        if let Some(d) = self.density {
            c.density = d;
        }
        if let Some(v) = self.viscosity {
            c.viscosity = v;
        }
        if let Some(d) = self.density_diffusion {
            c.density_diffusion = d;
        }
        if let Some(v) = self.shifting {
            c.shifting = v;
        }
        if let Some(v) = self.xsph {
            c.xsph = v;
        }
        if let Some(k) = self.kernel {
            c.kernel = k;
        }
        if let Some(v) = self.dt {
            c.dt = v;
        }
        if let Some(v) = self.h_ratio {
            c.h_ratio = v;
        }
        if self.sound_speed.is_some() {
            c.sound_speed = self.sound_speed;
        }
        if let Some(v) = self.wall_offset {
            c.wall.x_offset = v;
        }
        if let (Some(d), WallTreatment::Repulsive(r)) = (self.wall_d, &mut c.wall.treatment) {
            r.repulsion.d = d;
            used.wall_d = true;
        }
        (c, used)
    }
}

/// Why `sphx` stopped: the exit code and the message it prints on standard error.
#[derive(Debug)]
pub struct Failure {
    /// 2: the input was refused (nothing ran, nothing was written); 1: a run or a write failed;
    /// the page check's own codes (1, 3) for `check-pages`.
    pub code: u8,
    pub message: String,
}

/// Parse `args` and run. Help and version are printed here; a refusal or a failure is returned
/// with its exit code and its message.
pub fn try_main_with(args: impl IntoIterator<Item = std::ffi::OsString>) -> Result<(), Failure> {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) if e.use_stderr() => {
            return Err(Failure {
                code: 2,
                message: e.render().to_string().trim_end().to_string(),
            })
        }
        Err(e) => {
            let _ = e.print();
            return Ok(());
        }
    };
    execute(cli).map_err(|e| {
        if let Some(ce) = e.downcast_ref::<ConfigError>() {
            Failure {
                code: 2,
                message: format!("sphx: error: {ce}"),
            }
        } else if let Some(se) = e.downcast_ref::<crate::study::StudyError>() {
            Failure {
                code: 2,
                message: format!("sphx: error: {se}"),
            }
        } else if let Some(f) = e.downcast_ref::<crate::pages::CheckFailed>() {
            Failure {
                code: f.code,
                message: format!("sphx: {f}"),
            }
        } else {
            Failure {
                code: 1,
                message: format!("sphx: error: {e:#}"),
            }
        }
    })
}

/// Parse `args` and run; returns the process exit code.
pub fn main_with(args: impl IntoIterator<Item = std::ffi::OsString>) -> ExitCode {
    match try_main_with(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("{}", f.message);
            ExitCode::from(f.code)
        }
    }
}

/// `--vtk EVERY`: a positive whole number of steps (clap names the option in its error, and
/// exits with code 2 as for any invalid argument).
fn parse_vtk_every(s: &str) -> Result<u64, String> {
    match s.parse::<u64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err("allowed: a whole number of steps, 1 or more".to_string()),
    }
}

/// Parse `K/N` with 1 <= K <= N.
fn parse_shard(s: &str) -> Result<(usize, usize), ConfigError> {
    let bad = || ConfigError {
        field: "shard",
        value: s.to_string(),
        allowed: "K/N with 1 <= K <= N, e.g. 2/4",
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if k >= 1 && k <= n {
        Ok((k, n))
    } else {
        Err(bad())
    }
}

fn execute(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Study {
            file,
            out,
            jobs,
            resume,
            shard,
            stop_on_drift,
            dry_run,
            quiet,
        } => {
            let shard = shard.as_deref().map(parse_shard).transpose()?;
            if jobs == Some(0) {
                return Err(ConfigError {
                    field: "jobs",
                    value: "0".into(),
                    allowed: ">= 1",
                }
                .into());
            }
            let study = crate::study::Study::load(&file)?;
            let jobs =
                jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let out = out.unwrap_or_else(|| PathBuf::from("reports/studies").join(&study.name));
            if dry_run {
                let members: Vec<_> = match shard {
                    Some((k, n)) => study.shard(k, n),
                    None => study.members.iter().collect(),
                };
                for m in &members {
                    println!("{} {:>5} {} seed {}", m.id, m.index, m.cell, m.seed);
                }
                println!(
                    "{}: {} members, estimated {:.0} s on {jobs} jobs (measured throughput; an upper bound with --stop-on-drift)",
                    study.name,
                    members.len(),
                    crate::study::estimate(&study, &members, jobs)
                );
                return Ok(());
            }
            let start = std::time::Instant::now();
            crate::study::run(
                &study,
                &crate::study::RunOpts {
                    out: out.clone(),
                    jobs,
                    resume,
                    shard,
                    stop_on_drift,
                    quiet,
                },
            )?;
            println!(
                "{}: wrote {} in {:.1} s",
                study.name,
                out.display(),
                start.elapsed().as_secs_f64()
            );
            Ok(())
        }
        Command::Summarize { dir } => {
            let s = crate::summary::summarize(&dir)?;
            println!(
                "{}: {} of {} members recorded, {} cells; wrote {}",
                s.study,
                s.recorded,
                s.members,
                s.cells.len(),
                dir.join("summary.json").display()
            );
            Ok(())
        }
        Command::CheckPages(args) => crate::pages::command(&args),
        Command::Merge { dirs, out } => {
            let n = crate::study::merge(&dirs, &out)?;
            println!("merged {n} member records into {}", out.display());
            Ok(())
        }
        Command::Reproduce {
            which,
            out,
            t_end,
            vtk,
            opts,
        } => {
            opts.check()?;
            if let (Some(every), []) = (vtk, which.runs()) {
                return Err(ConfigError {
                    field: "vtk",
                    value: every.to_string(),
                    allowed: "only with a reproduction that runs a case (not fig2)",
                }
                .into());
            }
            let t_end_given = t_end;
            let t_end = t_end.unwrap_or(which.default_t_end());
            let applied = which
                .base_configs()
                .into_iter()
                .fold(Applied::default(), |a, c| a.or(opts.apply(c).1));
            opts.refuse_unused(applied)?;
            // A run with options (or another end time) writes beside the literal results, not
            // over them.
            let t_suffix = t_end_given.map(|t| format!("t-end-{t}"));
            let suffix = match (opts.suffix(), t_suffix) {
                (Some(a), Some(b)) => Some(format!("{a}-{b}")),
                (a, b) => a.or(b),
            };
            let out = out.unwrap_or_else(|| match suffix {
                Some(suffix) => match which {
                    Which::All => PathBuf::from("reports").join(format!("all-{suffix}")),
                    w => PathBuf::from("reports").join(format!("{}-{suffix}", w.name())),
                },
                None => which.default_out(),
            });
            let progress = Progress::new(opts.quiet);
            let adjust = |c: RunConfig| opts.apply(c).0;
            let mut warned = Vec::new();
            for run in which.runs() {
                let cfg = adjust(run.config());
                let limits = cfg.step_limits();
                for name in limits.exceeded(cfg.dt) {
                    if !warned.contains(&(name, cfg.dt)) {
                        warned.push((name, cfg.dt));
                        progress.println(&format!(
                            "sphx: warning: dt = {} s exceeds the {name} limit (acoustic {:.3e}, viscous {:.3e}, force {:.3e} s)",
                            cfg.dt, limits.acoustic, limits.viscous, limits.force
                        ));
                    }
                }
            }
            let start = std::time::Instant::now();
            let reports = reproduce(which, &adjust, t_end, &out, opts.slim, vtk, &progress)?;
            for r in &reports {
                println!("{}", summary(r));
            }
            println!(
                "{}: wrote {} in {:.1} s",
                which.name(),
                out.display(),
                start.elapsed().as_secs_f64()
            );
            Ok(())
        }
        Command::Search {
            out,
            t_end,
            only,
            quiet,
        } => {
            let choices: Vec<_> = search::grid()
                .into_iter()
                .filter(|c| only.as_ref().is_none_or(|o| c.name().contains(o.as_str())))
                .collect();
            if choices.is_empty() {
                return Err(ConfigError {
                    field: "only",
                    value: only.unwrap_or_default(),
                    allowed: "text contained in a grid point's name (see search.md)",
                }
                .into());
            }
            let progress = Progress::new(quiet);
            let start = std::time::Instant::now();
            let r = search::search(RunConfig::default(), &choices, t_end, &out, &progress)?;
            for row in &r.rows {
                println!(
                    "{}: {:?}; L-inf {} at 1 s, drift onset {}, {}",
                    row.name,
                    row.verdict,
                    row.error_1
                        .map_or("n/a".to_string(), |e| format!("{:.2} %", 100.0 * e)),
                    row.drift_onset_s
                        .map_or("none".to_string(), |t| format!("{t:.1} s")),
                    row.outcome
                );
            }
            println!(
                "search: {} runs, paper-like: {:?}; wrote {} in {:.1} s",
                r.rows.len(),
                r.paper_like,
                out.display(),
                start.elapsed().as_secs_f64()
            );
            Ok(())
        }
        Command::Spectrum { times, out, opts } => {
            opts.check()?;
            let base = crate::reproduce::Run::FpmMesh.config();
            let (cfg, applied) = opts.apply(base);
            opts.refuse_unused(applied)?;
            let out = out.unwrap_or_else(|| match opts.suffix() {
                Some(suffix) => PathBuf::from("reports").join(format!("spectrum-{suffix}")),
                None => PathBuf::from("reports/spectrum"),
            });
            let progress = Progress::new(opts.quiet);
            let r = crate::spectrum::spectrum(cfg, &times, &out, &progress)?;
            for s in &r.times {
                println!(
                    "t = {:.2} s: L-inf {:.2} %, max Re(lambda) = {:.4e} 1/s, {} growing modes (tolerance {:.1e}), min Re {:.3e} 1/s",
                    s.t,
                    100.0 * s.linf_rel,
                    s.max_re,
                    s.n_growing,
                    s.tolerance,
                    s.min_re
                );
                if let Some(m) = &s.mode {
                    println!(
                        "    fastest mode: growth {:.3} 1/s, frequency {:.3} rad/s, {:.0} % in velocity, carried by ~{:.1} particles, largest at particle {} (x {:.2} dx, y {:.2} dx, h {:.2} dx)",
                        m.growth_rate,
                        m.frequency,
                        100.0 * m.velocity_fraction,
                        m.participation,
                        m.particle,
                        m.x_rel,
                        m.y_rel,
                        m.h_rel
                    );
                }
            }
            println!("spectrum: {}; wrote {}", r.outcome, out.display());
            Ok(())
        }
        Command::Pareto {
            out,
            t_end,
            fine_t_end,
            no_budget,
            jobs,
            quiet,
        } => {
            let opts = crate::pareto::ParetoOptions {
                out,
                t_end,
                fine_t_end,
                no_budget,
                jobs: jobs
                    .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
            };
            opts.validate()?;
            let progress = Progress::new(quiet);
            let r = crate::pareto::pareto(&opts, &progress)?;
            for x in r.rows.iter().filter(|x| x.non_dominated) {
                println!(
                    "front ({}): {} {} x {}: {} s per simulated s, L-inf {:.3} % at {} s",
                    x.layout.name(),
                    x.scheme.name(),
                    x.nx,
                    x.ny,
                    crate::plot::fmt_sig(x.wall_s_per_sim_s),
                    100.0 * x.linf_rel_end.unwrap_or(f64::NAN),
                    r.t_end
                );
            }
            for f in &r.fits {
                println!(
                    "order ({} {}): {:.2} (r2 {:.3})",
                    f.scheme.name(),
                    f.measure,
                    f.order,
                    f.r2
                );
            }
            println!(
                "pareto: {} runs in {:.0} s; wrote {}",
                r.rows.len() + r.convergence.len() + r.budget.len(),
                r.wall_s,
                opts.out.display()
            );
            Ok(())
        }
        Command::Bench {
            json,
            steps,
            repeats,
            schemes,
            scale: with_scale,
            scale_max,
        } => {
            if steps == 0 || steps > 10_000_000 {
                return Err(ConfigError {
                    field: "steps",
                    value: steps.to_string(),
                    allowed: "1..=10000000",
                }
                .into());
            }
            if !(1..=100).contains(&repeats) {
                return Err(ConfigError {
                    field: "repeats",
                    value: repeats.to_string(),
                    allowed: "1..=100",
                }
                .into());
            }
            if !(800..=3_276_800).contains(&scale_max) {
                return Err(ConfigError {
                    field: "scale-max",
                    value: scale_max.to_string(),
                    allowed: "800..=3276800 fluid particles",
                }
                .into());
            }
            let mut r: BenchReport = bench(RunConfig::default(), &schemes, steps, repeats)?;
            for s in &r.schemes {
                println!(
                    "{}: {:.3e} particle-steps/s, {:.3e} pair evaluations/s ({} fluid particles, {:.0} pairs/step, {} steps in {:.2} s, 1 thread; {:.2} x SPH's time per step)",
                    s.scheme, s.particle_steps_per_s, s.pair_evals_per_s, s.n_fluid, s.pairs_per_step, s.steps, s.wall_s, s.cost_vs_sph
                );
            }
            if with_scale {
                r.scale = scale(RunConfig::default(), scale_max, &|line| println!("{line}"))?;
            }
            if let Some(path) = json {
                write_json(&path, &r)?;
            }
            Ok(())
        }
    }
}

/// One line per run: outcome, drift verdict, error, speed.
fn summary(r: &crate::report::RunReport) -> String {
    let last = r.samples.last();
    format!(
        "{}: {} to t = {:.2} s in {:.1} s ({:.2e} particle-steps/s); drift: {}; final L-inf error {:.3} %, vmax {:.6e} m/s",
        r.name,
        r.outcome,
        last.map_or(0.0, |s| s.t),
        r.perf.wall_s,
        r.perf.particle_steps_per_s,
        r.drift.summary,
        last.map_or(f64::NAN, |s| 100.0 * s.linf_rel),
        last.map_or(f64::NAN, |s| s.vmax),
    )
}
