//! Writing images to disk without ever leaving a partial file behind.

use std::ffi::{OsStr, OsString};
use std::fs;
use std::io::{self, BufWriter, Write};
use std::os::unix::fs::OpenOptionsExt as _;
use std::path::{Path, PathBuf};

use crate::folder::{random_u64, Folder, Stamp};
use crate::pixels::Image;

/// Why an image could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Creating, writing or renaming the file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file that was being written.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// PNG encoding failed.
    #[error("cannot encode {path} as PNG: {source}")]
    Encode {
        /// The file that was being written.
        path: PathBuf,
        /// The cause.
        source: image::ImageError,
    },
    /// Encoding an animated image (APNG or GIF) failed.
    #[error("cannot encode {path} as {format}: {source}")]
    EncodeAnimation {
        /// The file that was being written.
        path: PathBuf,
        /// `APNG` or `GIF`.
        format: &'static str,
        /// The encoder's error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl From<OutputError> for crate::error::Error {
    fn from(error: OutputError) -> Self {
        use crate::error::Error;
        match error {
            OutputError::Io { path, source } => Error::io(path, source),
            OutputError::Encode { ref path, .. }
            | OutputError::EncodeAnimation { ref path, .. } => Error::Io {
                path: path.clone(),
                source: Box::new(error),
            },
        }
    }
}

pub use crate::pixels::png::{
    encode_png, encode_png_into, encode_rgb_as_rgba_png_into, encode_rgba_png_into,
};

/// Encodes `image` as an RGBA8 PNG and writes it to `path` atomically (see
/// [`write_atomically`]).
pub fn write_png(path: &Path, image: &Image) -> Result<(), OutputError> {
    write_atomically(path, |writer| {
        encode_png_into(writer, image).map_err(|source| OutputError::Encode {
            path: path.to_path_buf(),
            source,
        })
    })
}

impl Image {
    /// Writes the image as an RGBA8 PNG file, atomically: `path` is either
    /// left as it was or holds the whole new file, never part of one.
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<(), crate::error::Error> {
        self.check_size()?;
        Ok(write_png(path.as_ref(), self)?)
    }
}

/// Writes `bytes` (an HTML page, a CSV table, an SVG plot) to `path`
/// atomically (see [`write_atomically`]).
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomically(path, |writer| {
        writer.write_all(bytes).map_err(|source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        })
    })
}

/// Runs `write` on a temporary file in the same folder as `path` and renames
/// it over `path` only once it is complete; on any failure the temporary
/// file is removed, so `path` is either the old file or the complete new
/// one. The file is not synced to disk: that protects against a power cut,
/// not against shadelab failing, and it would cost an animation's frames
/// tens of milliseconds each.
///
/// A target that is a character device or a FIFO (`/dev/null`,
/// `/dev/stdout`, a pipe, a link to one) is written in place, never
/// replaced; a block device, a socket or a folder is refused (see
/// [`target_kind`]).
///
/// While it exists the temporary file is listed, so that
/// [`remove_temporary_files`] can delete it when the process is
/// interrupted.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let io_error = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    match target_kind(path).map_err(io_error)? {
        Target::InPlace => {
            // No O_CREAT: the node exists; no O_TRUNC: a device or pipe
            // has nothing to truncate. The open waits for a FIFO's reader,
            // as a shell's redirection does.
            let file = fs::OpenOptions::new()
                .write(true)
                .custom_flags(libc::O_NOCTTY | libc::O_CLOEXEC)
                .open(path)
                .map_err(io_error)?;
            let mut writer = BufWriter::new(file);
            write(&mut writer)?;
            writer.into_inner().map_err(|e| io_error(e.into_error()))?;
            Ok(())
        }
        Target::Replace => {
            let (folder, name) = Folder::parent_of(path).map_err(io_error)?;
            write_in(&folder, name, path, write).map(|_| ())
        }
    }
}

/// How a target is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// A regular file, a link to one, or nothing yet: written to a
    /// temporary file renamed over it.
    Replace,
    /// A character device or a FIFO: written into, never replaced.
    InPlace,
}

/// How `path` would be written, or why it cannot be: a block device or a
/// socket is refused (a block device written in place would
/// be a disk overwritten; replaced, a node of the system lost).
pub fn target_kind(path: &Path) -> io::Result<Target> {
    use std::os::unix::fs::FileTypeExt as _;
    let metadata = match fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Target::Replace),
        // A dangling link, a folder that cannot be searched: let the write
        // itself say what is wrong.
        Err(_) => return Ok(Target::Replace),
    };
    let t = metadata.file_type();
    // A folder: the rename fails and says so (commands refuse a folder
    // before any work, see the out-dir checks).
    if t.is_file() || t.is_dir() {
        Ok(Target::Replace)
    } else if t.is_char_device() || t.is_fifo() {
        Ok(Target::InPlace)
    } else {
        let what = if t.is_block_device() {
            "a block device"
        } else if t.is_socket() {
            "a socket"
        } else {
            "not a regular file"
        };
        Err(io::Error::other(format!(
            "it is {what}; shadelab writes only regular files, character devices and FIFOs"
        )))
    }
}

/// [`write_atomically`] into `folder` (an opened folder, see
/// [`crate::folder`]): the temporary file is created there exclusively
/// (`O_CREAT | O_EXCL | O_NOFOLLOW`, an unpredictable name), so a link
/// planted in advance cannot redirect the write, and renamed over `name`
/// in the same folder. A `name` that exists and is a device, a FIFO or a
/// socket is refused, not replaced. Returns the stamp of the file
/// written, as the manifest of an output folder records it. `shown` is
/// the path named in messages.
pub fn write_in(
    folder: &Folder,
    name: &OsStr,
    shown: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> Result<(), OutputError>,
) -> Result<Stamp, OutputError> {
    let io_error = |source| OutputError::Io {
        path: shown.to_path_buf(),
        source,
    };
    if let Some(existing) = folder.metadata(name).map_err(io_error)? {
        let t = existing.file_type();
        // A folder is let through: renaming a file over it fails, and the
        // system's error says why.
        if !(t.is_file() || t.is_symlink() || t.is_dir()) {
            return Err(io_error(io::Error::other(
                "it exists and is not a regular file; shadelab does not replace it",
            )));
        }
    }
    let (file, temporary) = create_temporary(folder, name).map_err(io_error)?;
    let result = (|| {
        let mut writer = BufWriter::new(file);
        write(&mut writer)?;
        let file = writer.into_inner().map_err(|e| io_error(e.into_error()))?;
        let stamp = Stamp::of(&file.metadata().map_err(io_error)?);
        rename_temporary(folder, &temporary, name).map_err(io_error)?;
        Ok(stamp)
    })();
    if result.is_err() {
        let mut list = temporaries();
        let _ = folder.remove(&temporary);
        list.retain(|t| *t != folder.path().join(&temporary));
    }
    result
}

/// The temporary files of atomic writes in progress. Creating, renaming
/// and removing one happens with the list locked, so that whoever holds it
/// (see [`remove_temporary_files`]) sees every temporary file that exists.
static TEMPORARIES: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn temporaries() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the list was held leaves it as it was: still usable.
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner())
}

/// Creates `.NAME.tmp-RANDOM` in `folder` exclusively; a name taken
/// (planted, or another writer's) is passed over for a new one.
fn create_temporary(folder: &Folder, name: &OsStr) -> io::Result<(fs::File, OsString)> {
    let mut tries = 0;
    loop {
        let temporary = temporary_name(name);
        let mut list = temporaries();
        match folder.create_new(&temporary) {
            Ok(file) => {
                list.push(folder.path().join(&temporary));
                return Ok((file, temporary));
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && tries < 16 => tries += 1,
            Err(e) => return Err(e),
        }
    }
}

fn rename_temporary(folder: &Folder, temporary: &OsStr, name: &OsStr) -> io::Result<()> {
    let mut list = temporaries();
    folder.rename(temporary, name)?;
    let path = folder.path().join(temporary);
    list.retain(|t| *t != path);
    Ok(())
}

/// Holds the list of temporary files, emptied: while it lives no atomic
/// write creates or renames a file.
pub struct TemporariesRemoved {
    _list: std::sync::MutexGuard<'static, Vec<PathBuf>>,
}

/// Removes the temporary file of every atomic write in progress and stops
/// all further ones, for a process about to exit on a signal or a closed
/// output: the files already renamed into place are complete and stay. The
/// writes resume when the returned guard is dropped.
pub fn remove_temporary_files() -> TemporariesRemoved {
    let mut list = temporaries();
    for temporary in list.drain(..) {
        let _ = fs::remove_file(temporary);
    }
    for folder in folders().drain(..) {
        let _ = fs::remove_dir_all(folder);
    }
    TemporariesRemoved { _list: list }
}

/// Scratch folders that live only as long as a command (`bench
/// --targets`' images), removed by [`remove_temporary_files`] too.
static FOLDERS: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn folders() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    FOLDERS.lock().unwrap_or_else(|e| e.into_inner())
}

/// Lists a scratch folder for removal if the process is interrupted.
pub fn register_temporary_folder(path: &Path) {
    folders().push(path.to_path_buf());
}

/// Takes a scratch folder off the list (its owner removes it).
pub fn forget_temporary_folder(path: &Path) {
    folders().retain(|f| f != path);
}

/// `.NAME.tmp-RANDOM`: hidden, meant for the target's own folder (so the
/// rename is atomic), and unpredictable (64 bits from the kernel), so that
/// nobody can plant a link at the next name, and threads writing the same
/// file (encoder workers, tests sharing a cache) never share one.
pub fn temporary_name(name: &OsStr) -> OsString {
    let mut temporary = OsString::from(".");
    temporary.push(if name.is_empty() {
        OsStr::new("image")
    } else {
        name
    });
    temporary.push(format!(".tmp-{:016x}", random_u64()));
    temporary
}

/// Writes PNGs on worker threads, so that a batch's encoding overlaps the
/// rendering of the frames after it. At most `2 x workers` images wait in
/// its queue: a slow disk slows the renderer down instead of filling memory.
///
/// Images are numbered in the order they are queued. When one cannot be
/// written (a full disk), no later one is written, and those already
/// written after it are removed: a frame sequence that fails is complete up
/// to the first failure and has no gaps.
pub struct PngWriterPool {
    sender: Option<std::sync::mpsc::SyncSender<(u64, PathBuf, Image)>>,
    workers: Vec<std::thread::JoinHandle<()>>,
    state: std::sync::Arc<std::sync::Mutex<PoolState>>,
    queued: std::cell::Cell<u64>,
}

/// What the workers have done.
#[derive(Default)]
struct PoolState {
    /// The earliest image that could not be written, and why.
    failure: Option<(u64, OutputError)>,
    /// The images written.
    written: Vec<(u64, PathBuf)>,
}

fn lock_state(state: &std::sync::Mutex<PoolState>) -> std::sync::MutexGuard<'_, PoolState> {
    state.lock().unwrap_or_else(|e| e.into_inner())
}

impl PngWriterPool {
    /// Starts `workers` threads (at least one).
    pub fn new(workers: usize) -> Self {
        let workers = workers.max(1);
        let (sender, receiver) =
            std::sync::mpsc::sync_channel::<(u64, PathBuf, Image)>(2 * workers);
        let receiver = std::sync::Arc::new(std::sync::Mutex::new(receiver));
        let state = std::sync::Arc::new(std::sync::Mutex::new(PoolState::default()));
        let workers = (0..workers)
            .map(|_| {
                let receiver = std::sync::Arc::clone(&receiver);
                let state = std::sync::Arc::clone(&state);
                std::thread::spawn(move || loop {
                    // The lock is held only while taking a job, not while
                    // encoding it. A poisoned lock means another worker
                    // panicked; stop taking work.
                    let job = match receiver.lock() {
                        Ok(r) => r.recv(),
                        Err(_) => return,
                    };
                    let Ok((number, path, image)) = job else {
                        return;
                    };
                    let failed_before =
                        |s: &PoolState| s.failure.as_ref().is_some_and(|(f, _)| *f < number);
                    if failed_before(&lock_state(&state)) {
                        continue;
                    }
                    let result = write_png(&path, &image);
                    let mut s = lock_state(&state);
                    match result {
                        Ok(()) => s.written.push((number, path)),
                        Err(error) if !failed_before(&s) => s.failure = Some((number, error)),
                        Err(_) => {}
                    }
                })
            })
            .collect();
        PngWriterPool {
            sender: Some(sender),
            workers,
            state,
            queued: std::cell::Cell::new(0),
        }
    }

    /// Queues `image` to be written to `path`; blocks while the queue is
    /// full. Fails once an image could not be written: the error itself
    /// comes from [`PngWriterPool::finish`].
    pub fn write(&self, path: PathBuf, image: Image) -> Result<(), OutputError> {
        let stopped = || OutputError::Io {
            path: path.clone(),
            source: io::Error::other("not written: an earlier image could not be written"),
        };
        if lock_state(&self.state).failure.is_some() {
            return Err(stopped());
        }
        let number = self.queued.get();
        self.queued.set(number + 1);
        let Some(sender) = self.sender.as_ref() else {
            return Err(stopped());
        };
        sender
            .send((number, path.clone(), image))
            .map_err(|_| stopped())
    }

    /// Waits for every queued image to be written; the error of the first
    /// image that could not be, if any (the images after it removed).
    pub fn finish(mut self) -> Result<(), OutputError> {
        self.stop()
    }

    fn stop(&mut self) -> Result<(), OutputError> {
        drop(self.sender.take());
        let mut panicked = false;
        for worker in self.workers.drain(..) {
            panicked |= worker.join().is_err();
        }
        let mut state = lock_state(&self.state);
        if let Some((number, error)) = state.failure.take() {
            for (_, path) in state.written.iter().filter(|(n, _)| *n > number) {
                let _ = fs::remove_file(path);
            }
            return Err(error);
        }
        if panicked {
            return Err(OutputError::Io {
                path: PathBuf::new(),
                source: io::Error::other("a PNG writer thread panicked"),
            });
        }
        Ok(())
    }
}

impl Drop for PngWriterPool {
    fn drop(&mut self) {
        // Dropped without finish (an error elsewhere): let the workers
        // drain what is queued and stop.
        let _ = self.stop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_no_file_behind() {
        let dir = std::env::temp_dir().join(format!("shadelab-output-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        // The target is a non-empty folder: encoding succeeds, the rename fails.
        let target = dir.join("taken.png");
        fs::create_dir_all(target.join("inside")).unwrap();
        let image = Image {
            width: 2,
            height: 1,
            pixels: vec![255; 8],
            encoding: Default::default(),
        };
        let error = write_png(&target, &image).unwrap_err();
        assert!(error.to_string().contains("taken.png"), "{error}");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("taken.png")]);
        write_png(&dir.join("ok.png"), &image).unwrap();
        assert_eq!(
            image::open(dir.join("ok.png"))
                .unwrap()
                .to_rgba8()
                .into_raw(),
            image.pixels
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_sequence_that_fails_stops_at_the_failed_image_without_gaps() {
        let dir = std::env::temp_dir().join(format!("shadelab-pool-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        // Image 3's name is taken by a non-empty folder: its rename fails.
        fs::create_dir_all(dir.join("f-3.png/inside")).unwrap();
        let image = Image {
            width: 64,
            height: 64,
            pixels: vec![7; 64 * 64 * 4],
            encoding: Default::default(),
        };
        let pool = PngWriterPool::new(3);
        for i in 0..12 {
            // Queuing may stop early, once the failure is known.
            if pool
                .write(dir.join(format!("f-{i}.png")), image.clone())
                .is_err()
            {
                break;
            }
        }
        let error = pool.finish().unwrap_err().to_string();
        assert!(error.contains("f-3.png"), "{error}");
        for i in 0..3 {
            assert!(dir.join(format!("f-{i}.png")).is_file(), "frame {i} kept");
        }
        for i in 4..12 {
            assert!(
                !dir.join(format!("f-{i}.png")).exists(),
                "frame {i} removed"
            );
        }
        let names: Vec<String> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(names.is_empty(), "temporary files left: {names:?}");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn interrupted_writes_leave_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("shadelab-temp-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let target = dir.join("slow.png");
        let (started, wait) = std::sync::mpsc::channel();
        let (resume, resumed) = std::sync::mpsc::channel::<()>();
        let writer = std::thread::spawn(move || {
            write_atomically(&target, |w| {
                w.write_all(b"partial").unwrap();
                started.send(()).unwrap();
                let _ = resumed.recv();
                Ok(())
            })
        });
        wait.recv().unwrap();
        let held = remove_temporary_files();
        let left: Vec<_> = fs::read_dir(&dir).unwrap().collect();
        assert!(left.is_empty(), "{left:?}");
        drop(held);
        resume.send(()).unwrap();
        // The write goes on after the guard is dropped and fails: its
        // temporary file is gone.
        assert!(writer.join().unwrap().is_err());
        fs::remove_dir_all(&dir).unwrap();
    }
}
