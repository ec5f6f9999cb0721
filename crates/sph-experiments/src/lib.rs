//! # sph-experiments
//!
//! Everything around the solver: the paper's runs and named setups, running cases and studies,
//! their records, the analyses (verdicts, statistics, summaries, the Pareto study, the search,
//! the spectrum, the benchmark), and what readers see (HTML pages, SVG plots, ParaView files).
//! Knows nothing of SPH sums; drives [`sph_core`] through its run loop and observers.
//!
//! The layers, each importing only those below it:
//!
//! | layer | role |
//! |---|---|
//! | [`cli`] | the `sphx` commands: one file per command (its arguments, its execution, what it prints) |
//! | [`study`] | study files (schema, validation, design) and running a study's members |
//! | [`output`] | HTML pages, SVG plots and VTK files from records and analyses; runs no case |
//! | [`analysis`] | the one classification rule, statistics, summaries, Pareto, search, spectrum, bench; formats no HTML |
//! | [`setup`] | the paper's runs and figure times, the named variants, the one resolver |
//! | [`run`] | a case, the runner and the ensemble, progress |
//! | [`records`] | the report types (both ways through serde) and the study directory's on-disk format |
//!
//! The page checker, developer tooling that reads the pages the output layer writes, is a
//! crate of its own (`tools/check-pages`), no part of this library or of `sphx`.

pub mod analysis;
pub mod cli;
pub mod output;
pub mod records;
pub mod run;
pub mod setup;
pub mod study;
