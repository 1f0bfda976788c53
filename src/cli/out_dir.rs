//! Where commands write: the output folder of the commands that write
//! several files, and the early check of a single output file.
//!
//! An output folder holds one run: each run lists the files it writes in
//! the folder's [`MANIFEST`], each with its [`Stamp`] (device, inode, size
//! and modification time) taken as it was written, and the next run into
//! the folder first removes the files the previous one listed. So
//! `report.html` and the close-ups of an earlier `compare --html
//! --highlight` do not stay beside the renders of a later plain `compare`.
//!
//! Files shadelab did not write are never removed: a listed file is
//! removed only if it is still the very file written (same stamp), it is
//! not one of the current run's inputs (`diff c/gouraud.png c/phong.png
//! --out-dir c` keeps both images it measures), and it is reached through
//! real folders only. Removal goes through the opened output folder
//! (`unlinkat`, see [`shadelab::folder`]), so a subfolder swapped for a
//! link while it runs leads nowhere else. A manifest that is not a regular
//! file of the folder (a link, a FIFO) is refused.

use std::ffi::OsStr;
use std::fs;
use std::io::{BufWriter, Read as _, Write as _};
use std::path::{Component, Path, PathBuf};

use anyhow::{bail, Context as _, Result};

use shadelab::folder::{Folder, Stamp};
use shadelab::output::{target_kind, temporary_name, write_in, OutputError, Target};

/// The file, in an output folder, listing what the last run wrote there.
pub const MANIFEST: &str = ".shadelab-files";

/// First line of the manifest.
const MANIFEST_HEADER: &str =
    "# Files shadelab wrote into this folder in its last run; the next run \
     removes them first, each only if it is still the file written (device, inode, size, mtime).";

/// Second line: the format of the entries that follow.
const MANIFEST_FORMAT: &str = "# format 2: DEV INO SIZE MTIME.NSEC NAME";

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

/// Creates the subfolder `name` of the output folder `dir` unless it
/// exists; refuses one that is a link or not a folder: the files meant for
/// it must not land in the folder a link points to.
pub fn prepare_sub(dir: &Path, name: &str) -> Result<()> {
    let sub = dir.join(name);
    let folder = Folder::open(dir)
        .with_context(|| format!("cannot open output folder {}", dir.display()))?;
    if let Some(m) = folder.metadata(OsStr::new(name))? {
        if !m.file_type().is_dir() {
            bail!(
                "{} is {}; shadelab writes only into real folders of the output folder",
                sub.display(),
                if m.file_type().is_symlink() {
                    "a symbolic link"
                } else {
                    "not a folder"
                }
            );
        }
    }
    folder
        .create_sub(OsStr::new(name))
        .with_context(|| format!("cannot create output folder {}", sub.display()))?;
    probe(&sub).with_context(|| format!("cannot write into output folder {}", sub.display()))
}

/// Fails, before any work, when a file the run will write into `dir`
/// exists and is neither a regular file nor a link (a FIFO, a device, a
/// folder), or lies below a subfolder that is a link: such a file is never
/// replaced.
pub fn check_planned(dir: &Path, planned: &[String]) -> Result<()> {
    let folder = Folder::open(dir)
        .with_context(|| format!("cannot open output folder {}", dir.display()))?;
    for name in planned {
        let shown = dir.join(name);
        let (sub, file) = match folder.walk(Path::new(name)) {
            Ok(found) => found,
            // A subfolder not made yet is made by the run.
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => bail!("cannot write {}: {e}", shown.display()),
        };
        let holder = sub.as_ref().unwrap_or(&folder);
        if let Some(m) = holder.metadata(file)? {
            let t = m.file_type();
            if !(t.is_file() || t.is_symlink()) {
                bail!(
                    "cannot write {}: it exists and is not a regular file; shadelab does not replace it",
                    shown.display()
                );
            }
        }
    }
    Ok(())
}

/// Creates (exclusively) and removes a temporary file in `dir`: the one
/// sure test that the folder can be written (permissions, a read-only file
/// system).
fn probe(dir: &Path) -> std::io::Result<()> {
    let folder = Folder::open(dir)?;
    let name = temporary_name(OsStr::new("probe"));
    folder.create_new(&name)?;
    folder.remove(&name)
}

/// Fails early, before any rendering or measuring, when `path` cannot be
/// written: it is a folder, a block device or a socket, its folder does
/// not exist, or that folder cannot be written. A character device or a
/// FIFO (`/dev/null`, `/dev/stdout`) is written in place and passes.
/// `what` names the file in the message ("output file", "JSON file").
pub fn check_writable(path: &Path, what: &str) -> Result<()> {
    if path.is_dir() {
        bail!("{what} {} is a directory", path.display());
    }
    match target_kind(path) {
        Ok(Target::InPlace) => return Ok(()),
        Ok(Target::Replace) => {}
        Err(e) => bail!("cannot write {what} {}: {e}", path.display()),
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

/// One file of a manifest: its name relative to the folder and its stamp.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Entry {
    name: PathBuf,
    stamp: Stamp,
}

impl Entry {
    fn line(&self) -> String {
        let s = &self.stamp;
        format!(
            "{} {} {} {}.{:09} {}\n",
            s.dev,
            s.ino,
            s.size,
            s.mtime,
            s.mtime_nsec,
            self.name.display()
        )
    }

    fn parse(line: &str) -> Option<Entry> {
        let mut parts = line.splitn(5, ' ');
        let dev = parts.next()?.parse().ok()?;
        let ino = parts.next()?.parse().ok()?;
        let size = parts.next()?.parse().ok()?;
        let (mtime, nsec) = parts.next()?.split_once('.')?;
        let name = PathBuf::from(parts.next()?);
        safe_name(&name).then_some(Entry {
            name,
            stamp: Stamp {
                dev,
                ino,
                size,
                mtime: mtime.parse().ok()?,
                mtime_nsec: nsec.parse().ok()?,
            },
        })
    }
}

/// A name shadelab could have written: plain names only (no `..`, no
/// root), none hidden (shadelab writes no hidden file but the manifest,
/// and `.git/config` is no output).
fn safe_name(name: &Path) -> bool {
    name.components().count() > 0
        && name.components().all(|c| match c {
            Component::Normal(n) => !n.to_string_lossy().starts_with('.'),
            _ => false,
        })
}

/// The entries of the manifest in `folder`: none when there is no
/// manifest or it is of an older format (whose names carry no stamp, so
/// nothing of it is removed); an error when it is not a regular file.
fn listed(folder: &Folder) -> Result<Vec<Entry>> {
    let shown = folder.path().join(MANIFEST);
    let file = match folder.metadata(OsStr::new(MANIFEST))? {
        None => return Ok(Vec::new()),
        Some(m) if m.file_type().is_file() => folder
            .open_regular(OsStr::new(MANIFEST))
            .with_context(|| format!("cannot read {}", shown.display()))?,
        Some(_) => bail!(
            "{} is not a regular file (a link?); shadelab neither follows nor replaces it: \
             remove it, or choose another --out-dir",
            shown.display()
        ),
    };
    // A manifest is a few kilobytes; anything longer is not one.
    let mut bytes = Vec::new();
    file.take(1 << 20)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", shown.display()))?;
    let text = String::from_utf8_lossy(&bytes);
    if !text.lines().any(|l| l == MANIFEST_FORMAT) {
        return Ok(Vec::new());
    }
    Ok(text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(Entry::parse)
        .collect())
}

/// The inputs of the run: their device and inode.
pub type Inputs = Vec<(u64, u64)>;

/// An output folder during a run: every file the run writes there goes
/// through [`OutDir::write`], which writes it atomically, records its stamp
/// and rewrites the manifest, so that even a run that fails half-way
/// leaves a manifest listing exactly the files it wrote.
pub struct OutDir {
    folder: Folder,
    /// The names the run may write, as the guard checked them.
    planned: Vec<String>,
    /// What the manifest lists: the files written so far, and those of the
    /// previous run kept because they are this run's inputs.
    entries: Vec<Entry>,
}

/// Starts a run into `dir`, which will hold `planned` (paths relative to
/// it, the names the guard checked against the run's inputs): removes
/// what the previous run listed and is still as it wrote it, except the
/// run's `inputs`, then writes a manifest of what is kept.
pub fn start_run(dir: &Path, planned: &[String], inputs: &Inputs) -> Result<OutDir> {
    let folder = Folder::open(dir)
        .with_context(|| format!("cannot open output folder {}", dir.display()))?;
    let mut kept = Vec::new();
    for old in listed(&folder)? {
        if inputs.contains(&(old.stamp.dev, old.stamp.ino)) {
            // Still the file written, and read by this run: it stays, and
            // stays listed for a later run to remove.
            kept.push(old);
            continue;
        }
        // Every folder on the way must be a real folder inside `dir`.
        let Ok((sub, name)) = folder.walk(&old.name) else {
            continue;
        };
        let holder = sub.as_ref().unwrap_or(&folder);
        let same = holder
            .metadata(name)
            .ok()
            .flatten()
            .is_some_and(|m| m.file_type().is_file() && Stamp::of(&m) == old.stamp);
        if same {
            holder.remove(name).with_context(|| {
                format!(
                    "cannot remove {} of the previous run",
                    dir.join(&old.name).display()
                )
            })?;
        }
    }
    let mut run = OutDir {
        folder,
        planned: planned.to_vec(),
        entries: kept,
    };
    run.write_manifest()?;
    Ok(run)
}

impl OutDir {
    /// The path of `name` in the folder, for messages.
    pub fn path(&self, name: &str) -> PathBuf {
        self.folder.path().join(name)
    }

    /// Writes `name` (one of the planned names) atomically through
    /// `write`, then lists it with its stamp.
    pub fn write(
        &mut self,
        name: &str,
        write: impl FnOnce(&mut BufWriter<fs::File>) -> Result<(), OutputError>,
    ) -> Result<()> {
        if !self.planned.iter().any(|p| p == name) {
            // A code path writing a file the guard did not check.
            bail!(
                "internal error: {} is not among the files this run checked before writing",
                self.path(name).display()
            );
        }
        let relative = Path::new(name);
        let (sub, file) = self
            .folder
            .walk(relative)
            .with_context(|| format!("cannot write {}", self.path(name).display()))?;
        let holder = sub.as_ref().unwrap_or(&self.folder);
        let stamp = write_in(holder, file, &self.path(name), write)?;
        self.entries.retain(|e| e.name != relative);
        self.entries.push(Entry {
            name: relative.to_path_buf(),
            stamp,
        });
        self.write_manifest()
    }

    /// Writes `bytes` to `name` (see [`OutDir::write`]).
    pub fn write_bytes(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let path = self.path(name);
        self.write(name, |w| {
            w.write_all(bytes)
                .map_err(|source| OutputError::Io { path, source })
        })
    }

    /// Writes an RGBA image as a PNG to `name`, encoded from the image's
    /// own pixels (no copy of them).
    pub fn save_rgba(&mut self, name: &str, image: &shadelab::compare::RgbaImage) -> Result<()> {
        let path = self.path(name);
        self.write(name, |w| {
            shadelab::output::encode_rgba_png_into(w, image.width(), image.height(), image.as_raw())
                .map_err(|source| OutputError::Encode { path, source })
        })
    }

    /// Writes an RGB image as an opaque RGBA PNG to `name`, widened to RGBA
    /// a band of rows at a time as it is encoded.
    pub fn save_rgb(&mut self, name: &str, image: &shadelab::compare::RgbImage) -> Result<()> {
        let path = self.path(name);
        self.write(name, |w| {
            shadelab::output::encode_rgb_as_rgba_png_into(
                w,
                image.width(),
                image.height(),
                image.as_raw(),
            )
            .map_err(|source| OutputError::Encode { path, source })
        })
    }

    fn write_manifest(&mut self) -> Result<()> {
        let mut text = format!("{MANIFEST_HEADER}\n{MANIFEST_FORMAT}\n");
        for entry in &self.entries {
            text.push_str(&entry.line());
        }
        let shown = self.folder.path().join(MANIFEST);
        write_in(&self.folder, OsStr::new(MANIFEST), &shown, |w| {
            w.write_all(text.as_bytes())
                .map_err(|source| OutputError::Io {
                    path: shown.clone(),
                    source,
                })
        })?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("shadelab-out-dir-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("panels")).unwrap();
        dir
    }

    fn planned() -> Vec<String> {
        vec!["a.png".into(), "panels/b.png".into()]
    }

    fn entries(dir: &Path) -> Vec<PathBuf> {
        listed(&Folder::open(dir).unwrap())
            .unwrap()
            .into_iter()
            .map(|e| e.name)
            .collect()
    }

    #[test]
    fn a_run_removes_only_what_the_last_run_wrote() {
        let dir = scratch("own");
        let mut run = start_run(&dir, &planned(), &Vec::new()).unwrap();
        run.write_bytes("a.png", b"a").unwrap();
        run.write_bytes("panels/b.png", b"b").unwrap();
        assert!(run.write_bytes("other.png", b"x").is_err(), "not planned");
        assert_eq!(
            entries(&dir),
            [PathBuf::from("a.png"), PathBuf::from("panels/b.png")]
        );
        fs::write(dir.join("mine.txt"), b"user's").unwrap();
        start_run(&dir, &["c.png".into()], &Vec::new()).unwrap();
        assert!(!dir.join("a.png").exists());
        assert!(!dir.join("panels/b.png").exists());
        assert!(dir.join("mine.txt").exists());
        assert!(entries(&dir).is_empty());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_file_changed_since_or_an_input_stays() {
        let dir = scratch("changed");
        let mut run = start_run(&dir, &planned(), &Vec::new()).unwrap();
        run.write_bytes("a.png", b"a").unwrap();
        run.write_bytes("panels/b.png", b"b").unwrap();
        // The user replaced a.png with a file of their own.
        fs::remove_file(dir.join("a.png")).unwrap();
        fs::write(dir.join("a.png"), b"A").unwrap();
        // panels/b.png is an input of the next run.
        let b = fs::metadata(dir.join("panels/b.png")).unwrap();
        use std::os::unix::fs::MetadataExt as _;
        start_run(&dir, &["c.png".into()], &vec![(b.dev(), b.ino())]).unwrap();
        assert_eq!(fs::read(dir.join("a.png")).unwrap(), b"A");
        assert_eq!(fs::read(dir.join("panels/b.png")).unwrap(), b"b");
        // The input stays listed, the replaced file does not.
        assert_eq!(entries(&dir), [PathBuf::from("panels/b.png")]);
        start_run(&dir, &[], &Vec::new()).unwrap();
        assert!(!dir.join("panels/b.png").exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_hand_made_or_linked_manifest_removes_nothing() {
        let dir = scratch("hostile");
        for f in ["mine.txt", "panels/b.png"] {
            fs::write(dir.join(f), b"user's").unwrap();
        }
        fs::create_dir_all(dir.join(".git")).unwrap();
        fs::write(dir.join(".git/config"), b"user's").unwrap();
        // Names without stamps (the old format, or hand-written), hostile
        // names, and a stamp copied from the user's file for a hidden one.
        use std::os::unix::fs::MetadataExt as _;
        let m = fs::metadata(dir.join(".git/config")).unwrap();
        let forged = format!(
            "{MANIFEST_FORMAT}\n{} {} {} {}.{:09} .git/config\n0 0 0 0.0 ../outside.txt\n",
            m.dev(),
            m.ino(),
            m.size(),
            m.mtime(),
            m.mtime_nsec()
        );
        for manifest in [
            "mine.txt\npanels/b.png\n".to_string(),
            "/etc/passwd\n../x\n".to_string(),
            forged,
        ] {
            fs::write(dir.join(MANIFEST), manifest).unwrap();
            start_run(&dir, &[], &Vec::new()).unwrap();
            for f in ["mine.txt", "panels/b.png", ".git/config"] {
                assert!(dir.join(f).exists(), "{f}");
            }
        }
        // A manifest that is a link is refused, and the file it points to
        // left as it is.
        let elsewhere = dir.join("elsewhere.txt");
        fs::write(&elsewhere, b"user's").unwrap();
        fs::remove_file(dir.join(MANIFEST)).unwrap();
        std::os::unix::fs::symlink(&elsewhere, dir.join(MANIFEST)).unwrap();
        let e = start_run(&dir, &[], &Vec::new()).err().unwrap().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        assert_eq!(fs::read(&elsewhere).unwrap(), b"user's");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_folder_swapped_for_a_link_during_removal_leads_nowhere() {
        // The race, run for a bounded time: while runs remove the files of
        // the previous one, `panels` flips between the real folder and a
        // link to a folder holding hard links to the very same files (so
        // their stamps match). Removal through the opened folder never
        // removes a name in `elsewhere`.
        let dir = scratch("race");
        let elsewhere = dir.join("elsewhere");
        fs::create_dir_all(&elsewhere).unwrap();
        let names: Vec<String> = (0..40).map(|i| format!("panels/p{i}.png")).collect();
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let swapper = {
            let (dir, stop) = (dir.clone(), stop.clone());
            std::thread::spawn(move || {
                let mut swaps = 0u64;
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    if fs::rename(dir.join("panels"), dir.join("real")).is_ok() {
                        let _ = std::os::unix::fs::symlink("elsewhere", dir.join("panels"));
                        std::thread::yield_now();
                        let _ = fs::remove_file(dir.join("panels"));
                        let _ = fs::rename(dir.join("real"), dir.join("panels"));
                        swaps += 1;
                    }
                    std::thread::yield_now();
                }
                swaps
            })
        };
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
        let mut runs = 0;
        let listing = |d: &Path| -> Vec<std::ffi::OsString> {
            let mut v: Vec<_> = fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name())
                .collect();
            v.sort();
            v
        };
        while std::time::Instant::now() < deadline {
            let before = listing(&elsewhere);
            let started = start_run(&dir, &names, &Vec::new());
            // Names in `elsewhere` are only ever made by this loop; a run
            // must never remove one.
            assert_eq!(listing(&elsewhere), before, "run {runs}");
            let Ok(mut run) = started else {
                continue;
            };
            for name in &names {
                if run.write_bytes(name, b"panel").is_ok() {
                    // The same file under the other folder's name.
                    let file = Path::new(name).file_name().unwrap();
                    let _ = fs::remove_file(elsewhere.join(file));
                    let _ = fs::hard_link(dir.join(name), elsewhere.join(file)).or_else(|_| {
                        fs::hard_link(dir.join("real").join(file), elsewhere.join(file))
                    });
                }
            }
            runs += 1;
        }
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        let swaps = swapper.join().unwrap();
        assert!(runs > 0 && swaps > 0, "{runs} runs, {swaps} swaps");
        fs::remove_dir_all(&dir).unwrap();
    }
}
