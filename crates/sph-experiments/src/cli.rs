//! The `sphx` command line: parse, validate into a [`RunConfig`], dispatch. Exit codes:
//! 0 success (a run that drifted or diverged is a result, not a failure), 1 a runtime error
//! (I/O), 2 invalid input.

use crate::bench::bench;
use crate::progress::Progress;
use crate::report::write_json;
use crate::reproduce::{reproduce, Which};
use clap::{Args, Parser, Subcommand, ValueEnum};
use sph_core::boundary::WallTreatment;
use sph_core::kernel::KernelKind;
use sph_core::physics::eos::Eos;
use sph_core::{ConfigError, RunConfig, Scheme};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "sphx",
    version,
    about = "Reproduce Liu & Chang (2010): SPH and FPM on periodic Poiseuille flow"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run one of the paper's reproductions and write its JSON and SVG files.
    Reproduce {
        /// fig3 (SPH, lattice), fig6 (FPM, lattice) or table1 (FPM maximum velocity).
        which: Which,
        /// Output directory [default: reports/<which>].
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        opts: CaseOpts,
    },
    /// Measure solver speed on the fig3 case, one thread, SPH and FPM.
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
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SchemeArg {
    Sph,
    Fpm,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum WallArg {
    /// The paper's: one row of repulsive virtual particles per wall.
    Repulsive,
    /// Morris et al. (1997): fixed boundary particles, extrapolated velocities.
    Morris,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EosArg {
    /// p = c^2 rho (the paper's eq. 15).
    Linear,
    /// p = c^2 (rho - rho0).
    Offset,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum KernelArg {
    CubicSpline,
    WendlandC2,
}

/// Options that change a reproduction's case; unset ones keep the reproduction's defaults.
#[derive(Args, Debug, Clone, Default)]
pub struct CaseOpts {
    /// End time (s) [default: 30].
    #[arg(long)]
    pub t_end: Option<f64>,
    #[arg(long, value_enum)]
    pub scheme: Option<SchemeArg>,
    #[arg(long, value_enum)]
    pub wall: Option<WallArg>,
    #[arg(long, value_enum)]
    pub eos: Option<EosArg>,
    #[arg(long, value_enum)]
    pub kernel: Option<KernelArg>,
    /// Time step (s).
    #[arg(long)]
    pub dt: Option<f64>,
    /// h / dx.
    #[arg(long)]
    pub h_ratio: Option<f64>,
    /// Sound speed (m/s) [default: Morris's estimate, paper eq. 17].
    #[arg(long)]
    pub sound_speed: Option<f64>,
    /// Wall-particle x offset against the fluid columns, in units of dx.
    #[arg(long)]
    pub wall_offset: Option<f64>,
    /// Repulsive-force strength D (m^2/s^2).
    #[arg(long)]
    pub wall_d: Option<f64>,
    /// Hide the progress bars.
    #[arg(long)]
    pub quiet: bool,
}

impl CaseOpts {
    /// Apply the options to a reproduction's default configuration.
    pub fn apply(&self, mut c: RunConfig) -> RunConfig {
        if let Some(s) = self.scheme {
            c.scheme = match s {
                SchemeArg::Sph => Scheme::Sph,
                SchemeArg::Fpm => Scheme::Fpm,
            };
        }
        if let Some(w) = self.wall {
            c.wall.treatment = match w {
                WallArg::Repulsive => WallTreatment::Repulsive,
                WallArg::Morris => WallTreatment::Morris,
            };
        }
        if let Some(e) = self.eos {
            c.eos = match e {
                EosArg::Linear => Eos::Linear,
                EosArg::Offset => Eos::Offset,
            };
        }
        if let Some(k) = self.kernel {
            c.kernel = match k {
                KernelArg::CubicSpline => KernelKind::CubicSpline,
                KernelArg::WendlandC2 => KernelKind::WendlandC2,
            };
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
        if let Some(v) = self.wall_d {
            c.wall.repulsion.d = v;
        }
        c
    }
}

/// Parse `args` and run; returns the process exit code.
pub fn main_with(args: impl IntoIterator<Item = std::ffi::OsString>) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match execute(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(ce) = e.downcast_ref::<ConfigError>() {
                eprintln!("sphx: error: {ce}");
                ExitCode::from(2)
            } else {
                eprintln!("sphx: error: {e:#}");
                ExitCode::from(1)
            }
        }
    }
}

fn execute(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Reproduce { which, out, opts } => {
            let cfg = opts.apply(which.default_config());
            let t_end = opts.t_end.unwrap_or(which.default_t_end());
            let out = out.unwrap_or_else(|| PathBuf::from("reports").join(which.name()));
            let progress = Progress::new(opts.quiet);
            let limits = cfg.step_limits();
            for name in limits.exceeded(cfg.dt) {
                progress.println(&format!(
                    "sphx: warning: dt = {} s exceeds the {name} limit (acoustic {:.3e}, viscous {:.3e}, force {:.3e} s)",
                    cfg.dt, limits.acoustic, limits.viscous, limits.force
                ));
            }
            let r = reproduce(which, cfg, t_end, &out, &progress)?;
            let last = r.samples.last();
            println!(
                "{}: {} to t = {:.2} s in {:.1} s ({:.2e} particle-steps/s); drift: {:?}{}{}; final L-inf error {:.3} %, vmax {:.6e} m/s; wrote {}",
                r.name,
                r.outcome,
                last.map_or(0.0, |s| s.t),
                r.perf.wall_s,
                r.perf.particle_steps_per_s,
                r.drift.status,
                match (r.drift.onset_s, r.drift.diverged_at_s) {
                    (Some(o), Some(d)) if o < d => format!(" at {d:.2} s, after drifting from {o:.1} s"),
                    (_, Some(d)) => format!(" at {d:.2} s"),
                    (Some(o), None) => format!(" from {o:.1} s"),
                    (None, None) => String::new(),
                },
                match r.drift.accurate_when_developed {
                    Some(false) => format!(" (about a wrong state: median L-inf error {:.1} % in the developed flow)", 100.0 * r.drift.baseline_median.unwrap_or(f64::NAN)),
                    _ => String::new(),
                },
                last.map_or(f64::NAN, |s| 100.0 * s.linf_rel),
                last.map_or(f64::NAN, |s| s.vmax),
                out.display()
            );
            Ok(())
        }
        Command::Bench {
            json,
            steps,
            repeats,
        } => {
            if steps == 0 || steps > 10_000_000 {
                return Err(ConfigError {
                    field: "steps",
                    value: steps.to_string(),
                    allowed: "1..=10000000",
                }
                .into());
            }
            let r = bench(RunConfig::default(), steps, repeats)?;
            for (name, s) in [("sph", r.sph), ("fpm", r.fpm)] {
                println!(
                    "{name}: {:.3e} particle-steps/s, {:.3e} pair evaluations/s ({} fluid particles, {:.0} pairs/step, {} steps in {:.2} s, 1 thread)",
                    s.particle_steps_per_s, s.pair_evals_per_s, s.n_fluid, s.pairs_per_step, s.steps, s.wall_s
                );
            }
            if let Some(path) = json {
                write_json(&path, &r)?;
            }
            Ok(())
        }
    }
}
