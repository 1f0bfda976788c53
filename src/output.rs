//! Writing images to disk without ever leaving a partial file behind.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};

use crate::gpu::RenderedImage;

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

/// The PNG settings of every image shadelab writes: fdeflate's fast
/// compression with the Paeth filter. On 1024x1024 renders
/// (`png_settings` in `tests/bench.rs`) this encodes about three times
/// faster than adaptive filtering for a file under 1 % larger (7.7 % of
/// the raw pixels); Up is as fast but 20 % larger, and no filter leaves
/// fdeflate nothing to compress.
const PNG_COMPRESSION: CompressionType = CompressionType::Fast;
/// See [`PNG_COMPRESSION`].
const PNG_FILTER: FilterType = FilterType::Paeth;

/// Encodes `image` as an RGBA8 PNG into `writer`, with the settings every
/// file shadelab writes uses.
pub fn encode_png_into(writer: impl Write, image: &RenderedImage) -> Result<(), image::ImageError> {
    PngEncoder::new_with_quality(writer, PNG_COMPRESSION, PNG_FILTER).write_image(
        &image.pixels,
        image.width,
        image.height,
        ExtendedColorType::Rgba8,
    )
}

/// Encodes `image` as an RGBA8 PNG in memory, exactly as [`write_png`]
/// encodes it into a file (for `shadelab bench`).
pub fn encode_png(image: &RenderedImage) -> Result<Vec<u8>, image::ImageError> {
    let mut bytes = Vec::new();
    encode_png_into(&mut bytes, image)?;
    Ok(bytes)
}

/// Encodes `image` as an RGBA8 PNG and writes it to `path` atomically (see
/// [`write_atomically`]).
pub fn write_png(path: &Path, image: &RenderedImage) -> Result<(), OutputError> {
    write_atomically(path, |writer| {
        encode_png_into(writer, image).map_err(|source| OutputError::Encode {
            path: path.to_path_buf(),
            source,
        })
    })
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
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let io_error = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let temporary = temporary_path(path);
    let result = (|| {
        let file = fs::File::create(&temporary).map_err(io_error)?;
        let mut writer = BufWriter::new(file);
        write(&mut writer)?;
        writer.into_inner().map_err(|e| io_error(e.into_error()))?;
        fs::rename(&temporary, path).map_err(io_error)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temporary);
    }
    result
}

/// `dir/.name.tmp-PID-N`: hidden, in the same folder (so rename is
/// atomic), and unique per process and per write, so that threads writing
/// the same file (encoder workers, tests sharing a cache) never share one.
fn temporary_path(path: &Path) -> PathBuf {
    static WRITES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = WRITES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "image".into());
    path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Flushes stdout, ignoring a closed pipe (e.g. `shadelab info | head`).
pub fn flush_stdout() {
    let _ = io::stdout().flush();
}

/// Writes PNGs on worker threads, so that a batch's encoding overlaps the
/// rendering of the frames after it. At most `2 x workers` images wait in
/// its queue: a slow disk slows the renderer down instead of filling memory.
pub struct PngWriterPool {
    sender: Option<std::sync::mpsc::SyncSender<(PathBuf, RenderedImage)>>,
    workers: Vec<std::thread::JoinHandle<Result<(), OutputError>>>,
}

impl PngWriterPool {
    /// Starts `workers` threads (at least one).
    pub fn new(workers: usize) -> Self {
        let workers = workers.max(1);
        let (sender, receiver) =
            std::sync::mpsc::sync_channel::<(PathBuf, RenderedImage)>(2 * workers);
        let receiver = std::sync::Arc::new(std::sync::Mutex::new(receiver));
        let workers = (0..workers)
            .map(|_| {
                let receiver = std::sync::Arc::clone(&receiver);
                std::thread::spawn(move || loop {
                    // The lock is held only while taking a job, not while
                    // encoding it. A poisoned lock means another worker
                    // panicked; stop taking work.
                    let job = match receiver.lock() {
                        Ok(r) => r.recv(),
                        Err(_) => return Ok(()),
                    };
                    let Ok((path, image)) = job else {
                        return Ok(());
                    };
                    write_png(&path, &image)?;
                })
            })
            .collect();
        PngWriterPool {
            sender: Some(sender),
            workers,
        }
    }

    /// Queues `image` to be written to `path`; blocks while the queue is
    /// full. Fails early if a worker has already failed (its error is
    /// returned by [`PngWriterPool::finish`]).
    pub fn write(&self, path: PathBuf, image: RenderedImage) -> Result<(), OutputError> {
        let sender = self.sender.as_ref().expect("finish consumes the pool");
        sender
            .send((path.clone(), image))
            .map_err(|_| OutputError::Io {
                path,
                source: io::Error::other("a PNG writer thread stopped after an error"),
            })
    }

    /// Waits for every queued image to be written; the first error, if any.
    pub fn finish(mut self) -> Result<(), OutputError> {
        drop(self.sender.take());
        let mut first = Ok(());
        for worker in self.workers.drain(..) {
            let result = worker.join().unwrap_or_else(|_| {
                Err(OutputError::Io {
                    path: PathBuf::new(),
                    source: io::Error::other("a PNG writer thread panicked"),
                })
            });
            if first.is_ok() {
                first = result;
            }
        }
        first
    }
}

impl Drop for PngWriterPool {
    fn drop(&mut self) {
        // Dropped without finish (an error elsewhere): let the workers
        // drain what is queued and stop.
        drop(self.sender.take());
        for worker in self.workers.drain(..) {
            let _ = worker.join();
        }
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
        let image = RenderedImage {
            width: 2,
            height: 1,
            pixels: vec![255; 8],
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
}
