//! Where commands write: the output folder of the commands that write
//! several files, and the early check of a single output file.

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

/// Fails early, before any rendering or measuring, when `path` cannot be
/// written: it is a folder, or its folder does not exist. `what` names the
/// file in the message ("output file", "JSON file").
pub fn check_writable(path: &Path, what: &str) -> Result<()> {
    if path.is_dir() {
        bail!("{what} {} is a directory", path.display());
    }
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !parent.is_dir() {
        bail!(
            "cannot write {}: folder {} does not exist",
            path.display(),
            parent.display()
        );
    }
    Ok(())
}
