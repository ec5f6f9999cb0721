//! The `sphx` command line: one file per command (its arguments, its execution, what it
//! prints). Exit codes: 0 success (a run that drifted or diverged is a result, not a failure),
//! 1 a runtime error (I/O), 2 invalid input (nothing ran, nothing was written).

pub mod bench;
pub mod case_opts;
pub mod drift;
pub mod drift_bench;
pub mod pareto;
pub mod rejudge;
pub mod render;
pub mod reproduce;
pub mod run;
pub mod search;
pub mod spectrum;
pub mod study;
pub mod verify;

pub use case_opts::CaseOpts;

use crate::setup::SetupError;
use clap::{Parser, Subcommand};
use sph_core::ConfigError;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Where a user's runs go unless told: `out/`, a folder git ignores, apart from the committed
/// reference results in `reports/`. The environment variable `SPHX_OUT` names another root
/// (`just regenerate` sets `SPHX_OUT=reports`); `--out` names the folder of one command.
pub const OUT_ROOT: &str = "out";

/// The committed reference results (`just regenerate` writes them), which the Fig. 3 page reads
/// the runs that explain its finding from.
pub const REFERENCE_ROOT: &str = "reports";

/// The output root: `SPHX_OUT`, or [`OUT_ROOT`].
pub fn out_root() -> PathBuf {
    std::env::var_os("SPHX_OUT")
        .filter(|v| !v.is_empty())
        .map_or_else(|| PathBuf::from(OUT_ROOT), PathBuf::from)
}

/// `<output root>/<rest>`.
pub fn default_out(rest: impl AsRef<Path>) -> PathBuf {
    out_root().join(rest)
}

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
    /// Run one of the paper's reproductions and write its JSON, SVG and HTML files.
    Reproduce(reproduce::ReproduceArgs),
    /// Run one case of any scene (--scene poiseuille, kolmogorov, taylor-green) with the
    /// options reproduce takes, and write its record, figures and page, its error against the
    /// scene's analytic solution.
    Run(run::RunArgs),
    /// Draw the pages and figures of a results folder again from its records, running
    /// nothing (the positions figures and the studies without member records stay as drawn).
    Render(render::RenderArgs),
    /// Search the paper's open choices (wall, wall offset, EOS, density model, dt) for
    /// conventional SPH on the lattice, and classify each run against the paper's Fig. 3.
    Search(search::SearchArgs),
    /// Linear stability along a run: eigenvalues of the rates' Jacobian in (v, rho) at the
    /// frozen positions, at the given times (the last is the run's end) [default case: FPM
    /// from the mesh].
    Spectrum(spectrum::SpectrumArgs),
    /// Run a study file (experiments/*.toml): its members in parallel, each record written
    /// atomically to DIR/members/, then DIR/summary.json and DIR/index.html.
    Study(study::StudyArgs),
    /// Write DIR/summary.json and DIR/index.html from a study directory's member records (a
    /// partial or merged study too).
    Summarize(study::SummarizeArgs),
    /// Combine the member records of shard directories of one study (members/*.json or
    /// members.jsonl) into --out, with its members.jsonl, and say how many of the study's
    /// members it now holds; refuses directories of different study definitions or records of
    /// different physics, and without --partial a merge that leaves a member without a record
    /// or finds one recorded twice.
    Merge(study::MergeArgs),
    /// Write DIR/members.jsonl: a study directory's member records in compact form, one line
    /// each, small enough to commit; every reader of the directory takes them as it takes
    /// members/*.json (which take precedence for the same member).
    Pack(study::PackArgs),
    /// Speed against error: every scheme at 10 x 20, 20 x 40 and 40 x 80 from the lattice, a
    /// jittered lattice and the mesh, timed alone; the convergence with dx on the lattice (with
    /// 80 x 160, short runs); FPM's error budget. Writes pareto.json, pareto.svg,
    /// convergence.svg and index.html.
    Pareto(pareto::ParetoArgs),
    /// Measure solver speed on the fig3 case, one thread, every scheme; with --scale, steps of
    /// the same scene refined up to 819 200 fluid particles.
    Bench(bench::BenchArgs),
    /// Replay every record of a results folder (reports by default) or --sample K of them: its
    /// first steps rerun from its stored configuration and the state compared to the bit with
    /// its replay hash. Exit 1 if any record does not stand; --backfill gives the records
    /// written before replay hashes theirs, once their first stored samples replay.
    Verify(verify::VerifyArgs),
    /// Judge every record's drift again from its own samples (reports by default) and list
    /// the verdicts that change; --write writes them into the records.
    Rejudge(rejudge::RejudgeArgs),
    /// The drift verdict of any code's run: a CSV time series with a header row (`t` in
    /// seconds and any of `linf_rel`, `rms_rel`, `vy_rms_rel`, `vmax` with --v0), judged by
    /// the harness's detector; --json prints the verdict and the numbers it rests on.
    Drift(drift::DriftArgs),
    /// The drift detector's labelled benchmark: synthetic histories of every behaviour it
    /// must tell apart and the committed records of experiments/drift/labels.toml, scored
    /// (false alarms, detection, delay) into bench.json and a page.
    DriftBench(drift_bench::DriftBenchArgs),
}

/// Why `sphx` stopped: the exit code and the message it prints on standard error.
#[derive(Debug)]
pub struct Failure {
    /// 2: the input was refused (nothing ran, nothing was written); 1: a run or a write failed.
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
        let refused = |m: String| Failure {
            code: 2,
            message: format!("sphx: error: {m}"),
        };
        if let Some(ce) = e.downcast_ref::<ConfigError>() {
            refused(ce.to_string())
        } else if let Some(se) = e.downcast_ref::<SetupError>() {
            refused(se.to_string())
        } else if let Some(se) = e.downcast_ref::<crate::study::StudyError>() {
            refused(se.to_string())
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

fn execute(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Reproduce(a) => reproduce::run(a),
        Command::Run(a) => run::run(a),
        Command::Render(a) => render::run(a),
        Command::Search(a) => search::run(a),
        Command::Spectrum(a) => spectrum::run(a),
        Command::Study(a) => study::run(a),
        Command::Summarize(a) => study::summarize(a),
        Command::Merge(a) => study::merge(a),
        Command::Pack(a) => study::pack(a),
        Command::Pareto(a) => pareto::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Verify(a) => verify::run(a),
        Command::Rejudge(a) => rejudge::run(a),
        Command::Drift(a) => drift::run(a),
        Command::DriftBench(a) => drift_bench::run(a),
    }
}

/// `dir` as the folder of records a command reads: refused unless it exists.
pub fn results_dir(dir: &Path) -> Result<(), ConfigError> {
    if dir.is_dir() {
        Ok(())
    } else {
        Err(ConfigError {
            field: "dir",
            value: dir.display().to_string(),
            allowed: "a results folder or a study directory that exists",
        })
    }
}

/// The number of jobs: the given one (>= 1), or the machine's cores.
pub fn jobs(given: Option<usize>) -> Result<usize, ConfigError> {
    match given {
        Some(0) => Err(ConfigError {
            field: "jobs",
            value: "0".into(),
            allowed: ">= 1",
        }),
        Some(n) => Ok(n),
        None => Ok(default_jobs()),
    }
}

/// Jobs when none are given: the machine's cores.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
