//! Analyses of runs and studies: computed from records, written by [`crate::output`].

pub mod bench;
pub mod classify;
pub mod drift_bench;
pub mod figures;
pub mod finding;
pub mod pareto;
pub mod scene;
pub mod search;
pub mod spectrum;
pub mod stats;
pub mod summary;
pub mod table1;
