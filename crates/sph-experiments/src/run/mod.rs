//! Running cases: one case with its recorder and progress bar, ensembles in parallel, and the
//! sinks (output that watches a run besides its record, such as ParaView snapshots), and the
//! replay of a record's first steps.

pub mod case;
pub mod progress;
pub mod replay;

pub use case::{
    judge, rejudge, run_case, run_case_with, run_ensemble, run_ensemble_with, watch_of, CaseSpec,
    Sink, SinkRun, MAX_STEPS,
};
pub use progress::Progress;
