//! What runs leave behind: the report types with their JSON form (compact, samples as
//! columns), provenance, and atomic writes.

pub mod report;

pub use report::*;
