//! The drift detector's benchmark page.

use crate::analysis::drift_bench::Bench;
use std::path::Path;

pub fn write(_dir: &Path, _b: &Bench) -> anyhow::Result<()> {
    Ok(())
}
