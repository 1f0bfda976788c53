//! The output folder of the commands that write several files.

use std::fs;
use std::path::Path;

use anyhow::{bail, Context as _, Result};

/// Creates `dir` (and its parents) unless it exists; refuses a file.
pub fn prepare(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!("output folder {} is a file", dir.display());
    }
    fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output folder {}", dir.display()))
}
