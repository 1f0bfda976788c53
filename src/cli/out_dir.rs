//! Where commands write: the output folder of the commands that write
//! several files, and the early check of a single output file.
//!
//! An output folder holds one run: each run lists the files it writes in
//! the folder's [`MANIFEST`], and the next run into the folder first
//! removes the files the previous one listed. So `report.html` and the
//! close-ups of an earlier `compare --html --highlight` do not stay beside
//! the renders of a later plain `compare`. Files shadelab did not write are
//! never removed: only names read from the manifest are, and only if they
//! are still plain files (not folders, not links).

use std::fs;
use std::path::{Component, Path, PathBuf};

use anyhow::{bail, Context as _, Result};

use shadelab::output::{temporary_path, write_bytes};

/// The file, in an output folder, listing what the last run wrote there.
pub const MANIFEST: &str = ".shadelab-files";

/// First line of the manifest.
const MANIFEST_HEADER: &str =
    "# Files shadelab wrote into this folder in its last run; the next run removes them first.";

/// Creates `dir` (and its parents) unless it exists; refuses a file, and a
/// folder that cannot be written.
pub fn prepare(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!("output folder {} is a file", dir.display());
    }
    fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output folder {}", dir.display()))?;
    probe(dir).with_context(|| format!("cannot write into output folder {}", dir.display()))
}

/// Creates and removes a temporary file in `dir`: the one sure test that
/// the folder can be written (permissions, a read-only file system).
fn probe(dir: &Path) -> std::io::Result<()> {
    let probe = temporary_path(&dir.join("probe"));
    fs::File::create(&probe)?;
    fs::remove_file(&probe)
}

/// Fails early, before any rendering or measuring, when `path` cannot be
/// written: it is a folder, its folder does not exist, or that folder
/// cannot be written. `what` names the file in the message ("output file",
/// "JSON file").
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
    probe(parent).with_context(|| {
        format!(
            "cannot write {what} {}: folder {} is not writable",
            path.display(),
            parent.display()
        )
    })
}

/// The names a manifest lists that are safe to remove: relative paths
/// made of plain names only (no `..`, no root), as shadelab writes them.
fn listed(dir: &Path) -> Vec<PathBuf> {
    // A manifest is a few kilobytes; anything else is not one.
    let access = shadelab::input::FileAccess {
        max_bytes: 1 << 20,
        ..Default::default()
    };
    let Ok(bytes) = shadelab::input::read_file(&dir.join(MANIFEST), &access) else {
        return Vec::new();
    };
    let text = String::from_utf8_lossy(&bytes);
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(PathBuf::from)
        .filter(|p| p.components().all(|c| matches!(c, Component::Normal(_))))
        .collect()
}

/// Starts a run into `dir`, which will hold `files` (paths relative to
/// it): removes what the previous run listed, then lists `files` before
/// any of them is written, so that even a run that fails half-way leaves
/// only files the next run will clear.
pub fn start_run(dir: &Path, files: &[String]) -> Result<()> {
    for old in listed(dir) {
        let path = dir.join(&old);
        // Every folder on the way must be a real folder inside `dir`: a
        // `panels` replaced by a link must not lead the removal elsewhere.
        let mut folder = dir.to_path_buf();
        let mut inside = true;
        if let Some(parent) = old.parent() {
            for part in parent.components() {
                folder.push(part);
                inside &= fs::symlink_metadata(&folder).is_ok_and(|m| m.file_type().is_dir());
            }
        }
        if inside && fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_file()) {
            fs::remove_file(&path)
                .with_context(|| format!("cannot remove {} of the previous run", path.display()))?;
        }
    }
    let mut text = String::from(MANIFEST_HEADER);
    text.push('\n');
    for file in files {
        text.push_str(file);
        text.push('\n');
    }
    write_bytes(&dir.join(MANIFEST), text.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_removes_only_what_the_last_run_listed() {
        let dir = std::env::temp_dir().join(format!("shadelab-out-dir-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("panels")).unwrap();
        start_run(&dir, &["a.png".into(), "panels/b.png".into()]).unwrap();
        for f in ["a.png", "panels/b.png", "mine.txt"] {
            fs::write(dir.join(f), b"x").unwrap();
        }
        // A folder of the run replaced by a link to the user's files is
        // not followed.
        let elsewhere = dir.join("elsewhere");
        fs::create_dir_all(&elsewhere).unwrap();
        fs::write(elsewhere.join("b.png"), b"user's").unwrap();
        fs::write(dir.join(MANIFEST), "linked/b.png\n").unwrap();
        std::os::unix::fs::symlink(&elsewhere, dir.join("linked")).unwrap();
        start_run(&dir, &["a.png".into(), "panels/b.png".into()]).unwrap();
        assert!(elsewhere.join("b.png").exists());
        // Nor a hostile manifest entry.
        let manifest = fs::read_to_string(dir.join(MANIFEST)).unwrap();
        fs::write(
            dir.join(MANIFEST),
            manifest + "../outside.txt\n/etc/passwd\n",
        )
        .unwrap();
        start_run(&dir, &["c.png".into()]).unwrap();
        assert!(!dir.join("a.png").exists());
        assert!(!dir.join("panels/b.png").exists());
        assert!(dir.join("mine.txt").exists());
        assert_eq!(listed(&dir), [PathBuf::from("c.png")]);
        fs::remove_dir_all(&dir).unwrap();
    }
}
