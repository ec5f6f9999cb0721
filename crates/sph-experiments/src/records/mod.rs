//! What runs leave behind: the report types with their JSON form (compact, samples as
//! columns) both ways, provenance, and atomic writes.

pub mod paper;
pub mod read;
pub mod report;

pub use paper::{Fig2, Fig2Layout, Fig8};
pub use read::{from_json_text, read_json, read_text};
pub use report::*;
