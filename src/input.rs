//! Reading the files a user names, and the files those files name, within
//! bounds: only regular files, no larger than a limit, and (for the files a
//! model or a scene file refers to) only from inside the folders allowed.
//!
//! Every input shadelab reads goes through [`read_file`] or
//! [`read_prefix`]: scene files, glTF files and their buffers, and the
//! images `diff` compares. A FIFO, a device such as `/dev/zero` or a folder
//! is refused before it is read, and so is a file larger than
//! [`FileAccess::max_bytes`].

use std::fs;
use std::io::{self, Read};
use std::path::{Component, Path, PathBuf};

/// The largest input file read without being told otherwise, and the most
/// memory an image decoder may allocate: 1 GiB. A 1M-triangle glTF model
/// is about 50 MB; an 8192x8192 RGBA PNG decodes to 256 MiB.
pub const DEFAULT_MAX_BYTES: u64 = 1 << 30;

/// What may be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileAccess {
    /// The largest file read, in bytes, and the most memory an image
    /// decoder may allocate; also the budget of everything read and
    /// decoded through this access and its clones together (see
    /// [`Budget`]).
    pub max_bytes: u64,
    /// Folders, besides a model's (or scene file's) own, that the files it
    /// refers to may come from. Empty: only its own folder and below.
    pub extra_roots: Vec<PathBuf>,
    /// What has been read and decoded so far.
    pub budget: Budget,
    /// The files read so far, by identity, so that a file named twice is
    /// read (and charged to the budget) once.
    pub read: ReadOnce,
}

impl Default for FileAccess {
    fn default() -> Self {
        FileAccess {
            max_bytes: DEFAULT_MAX_BYTES,
            extra_roots: Vec::new(),
            budget: Budget::default(),
            read: ReadOnce::default(),
        }
    }
}

/// A file's identity: the device and inode of the opened file, not its
/// name, so that `a.bin`, `./a.bin` and a hard link to it are one file.
pub type FileId = (u64, u64);

/// The bytes of the files one run has read, shared by every clone of its
/// [`FileAccess`] (like its [`Budget`]): four glTF buffers or two images
/// naming one file are read, held and charged once. Each entry holds the
/// first `taken` bytes asked for (all of a file shorter than that). Like
/// the budget it is state, not a setting, and takes no part in comparing
/// two accesses.
#[derive(Clone, Debug, Default)]
pub struct ReadOnce(
    std::sync::Arc<std::sync::Mutex<std::collections::HashMap<FileId, (u64, SharedBytes)>>>,
);

impl PartialEq for ReadOnce {
    fn eq(&self, _: &ReadOnce) -> bool {
        true
    }
}

impl Eq for ReadOnce {}

/// Bytes read once and shared by everything that names their file.
pub type SharedBytes = std::sync::Arc<Vec<u8>>;

impl ReadOnce {
    /// The bytes of file `id` already read, when they hold the first
    /// `take` bytes (or the whole file, when it is shorter).
    fn get(&self, id: FileId, take: u64) -> Option<SharedBytes> {
        let map = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let (taken, bytes) = map.get(&id)?;
        (*taken >= take || (bytes.len() as u64) < *taken).then(|| bytes.clone())
    }

    /// What was charged for file `id` before (0 when it was not read).
    fn held(&self, id: FileId) -> u64 {
        let map = self.0.lock().unwrap_or_else(|e| e.into_inner());
        map.get(&id).map_or(0, |(_, bytes)| bytes.len() as u64)
    }

    fn keep(&self, id: FileId, taken: u64, bytes: SharedBytes) {
        let mut map = self.0.lock().unwrap_or_else(|e| e.into_inner());
        map.insert(id, (taken, bytes));
    }
}

/// The bytes one run has read and decoded so far, shared by every clone
/// of its [`FileAccess`]: every file read and every image decoded is
/// charged before its memory is allocated, and what would take the total
/// over `max_bytes` is refused. Two images naming the same huge PNG, or
/// four buffers naming the same sparse file, then cost one limit in all,
/// not one each. The budget is state, not a setting: it takes no part in
/// comparing two accesses.
#[derive(Clone, Debug, Default)]
pub struct Budget(std::sync::Arc<std::sync::atomic::AtomicU64>);

impl PartialEq for Budget {
    fn eq(&self, _: &Budget) -> bool {
        true
    }
}

impl Eq for Budget {}

impl Budget {
    /// The bytes charged so far.
    pub fn used(&self) -> u64 {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Refuses `bytes` more (needed for a while, not kept: a decoder's
    /// working buffer) when they would take the total over `limit`.
    pub fn fits(&self, bytes: u64, limit: u64) -> Result<(), ReadError> {
        let used = self.used();
        if used.saturating_add(bytes) > limit {
            return Err(ReadError::OverBudget { bytes, used, limit });
        }
        Ok(())
    }

    /// Charges `bytes`, or refuses them when the total would exceed
    /// `limit`.
    pub fn charge(&self, bytes: u64, limit: u64) -> Result<(), ReadError> {
        use std::sync::atomic::Ordering;
        let mut used = self.0.load(Ordering::Relaxed);
        loop {
            let total = used.saturating_add(bytes);
            if total > limit {
                return Err(ReadError::OverBudget { bytes, used, limit });
            }
            match self
                .0
                .compare_exchange_weak(used, total, Ordering::Relaxed, Ordering::Relaxed)
            {
                Ok(_) => return Ok(()),
                Err(now) => used = now,
            }
        }
    }
}

/// Why an input file was not read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// Opening or reading failed.
    #[error("{source}")]
    Io {
        /// The cause.
        source: io::Error,
    },
    /// A FIFO, a device, a socket or a folder.
    #[error("it is {0}, not a regular file")]
    NotAFile(&'static str),
    /// Over the size limit.
    #[error(
        "it is {size} bytes, over the limit of {limit} bytes (raise it with --max-input-size)"
    )]
    TooLarge {
        /// The file's size (at least this much, for a file that grew).
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// An image whose pixels would take more memory than allowed.
    #[error(
        "it is a {width}x{height} image, {bytes} bytes decoded, over the limit of {limit} bytes \
         (raise it with --max-input-size)"
    )]
    DecodedTooLarge {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// Bytes the decoded image takes.
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// More than the run's budget, counting what it read and decoded
    /// before.
    #[error(
        "it needs {bytes} bytes, and the run has already read and decoded {used}: over the limit \
         of {limit} bytes for all its inputs together (raise it with --max-input-size)"
    )]
    OverBudget {
        /// What this file or image needs.
        bytes: u64,
        /// What was charged before.
        used: u64,
        /// The limit.
        limit: u64,
    },
    /// A JPEG whose data stops before its end-of-image marker.
    #[error("it is a truncated JPEG (its data stops before the end-of-image marker)")]
    Truncated,
    /// A referenced path that leaves the folders allowed.
    #[error("{0}")]
    Outside(String),
    /// An image with a side over the largest allowed, refused from its
    /// header before its pixels are decoded.
    #[error("it is a {width}x{height} image; the largest side supported is {max_side}")]
    ImageTooWide {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// The largest side allowed.
        max_side: u32,
    },
    /// Bytes that are not an image of a supported format, or a corrupt one.
    #[error("it cannot be decoded: {0}")]
    Undecodable(String),
}

fn kind_of(metadata: &fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    let t = metadata.file_type();
    if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

/// Opens `path` for reading if it is a regular file of at most `limit`
/// bytes; returns the file and its size.
fn open_regular(path: &Path, limit: u64) -> Result<(fs::File, u64), ReadError> {
    use std::os::unix::fs::OpenOptionsExt as _;
    let io = |source| ReadError::Io { source };
    // Checked before opening: opening a FIFO for reading waits for a writer.
    let metadata = fs::metadata(path).map_err(io)?;
    if !metadata.is_file() {
        return Err(ReadError::NotAFile(kind_of(&metadata)));
    }
    // Non-blocking, in case the path was swapped for a FIFO since; the
    // flag has no effect on reading a regular file.
    let file = fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(io)?;
    let metadata = file.metadata().map_err(io)?;
    if !metadata.is_file() {
        return Err(ReadError::NotAFile(kind_of(&metadata)));
    }
    if metadata.len() > limit {
        return Err(ReadError::TooLarge {
            size: metadata.len(),
            limit,
        });
    }
    Ok((file, metadata.len()))
}

/// The whole of the regular file at `path`, refused when it is larger than
/// `access.max_bytes` (also when it grows past the limit while read).
pub fn read_file(path: &Path, access: &FileAccess) -> Result<Vec<u8>, ReadError> {
    let (file, size) = open_regular(path, access.max_bytes)?;
    read_open(file, size, access.max_bytes, access)
}

/// The first `prefix` bytes of the regular file at `path` (all of it when
/// shorter): a glTF buffer reads no more than its declared length. The
/// file must still be within `access.max_bytes`.
pub fn read_prefix(path: &Path, prefix: u64, access: &FileAccess) -> Result<Vec<u8>, ReadError> {
    let (file, size) = open_regular(path, access.max_bytes)?;
    read_open(file, size, prefix.min(access.max_bytes), access)
}

/// A decoded image: 8-bit RGBA, rows top first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DecodedImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes: R, G, B, A per pixel.
    pub rgba8: Vec<u8>,
}

/// Decodes a PNG or JPEG (told apart by their signatures, not by a name or
/// a MIME type, which files get wrong) to 8-bit RGBA.
///
/// The header is read first: an image with a side over `max_side`, or
/// whose RGBA pixels would take more than `access.max_bytes`, is refused
/// before anything is allocated for its pixels, so a hostile header cannot
/// make the decoder reserve gigabytes. The decoder is also given the same
/// limits, for what it allocates on its own. 16-bit, grey and palette
/// images are converted to RGBA8 (16-bit channels scaled to 8 bits, grey
/// copied to red, green and blue, a missing alpha made opaque).
pub fn decode_image(
    bytes: &[u8],
    max_side: u32,
    access: &FileAccess,
) -> Result<DecodedImage, ReadError> {
    use image::{ImageDecoder as _, ImageFormat};
    let undecodable = |e: image::ImageError| ReadError::Undecodable(e.to_string());
    let mut reader = image::ImageReader::new(io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|source| ReadError::Io { source })?;
    match reader.format() {
        Some(ImageFormat::Png | ImageFormat::Jpeg) => {}
        Some(other) => {
            return Err(ReadError::Undecodable(format!(
                "it is {other:?}; PNG and JPEG are supported"
            )))
        }
        None => {
            return Err(ReadError::Undecodable(
                "it starts like neither a PNG nor a JPEG".into(),
            ))
        }
    }
    if reader.format() == Some(ImageFormat::Jpeg) && jpeg_truncated(bytes) {
        return Err(ReadError::Truncated);
    }
    // The memory limit is set before the header is read: a PNG's iCCP or
    // text chunks, read with the header, are bounded by it too. The sides
    // are checked below, from the header, with messages of our own.
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(
        access
            .max_bytes
            .saturating_sub(access.budget.used())
            .max(1 << 20),
    );
    let mut header_limits = image::Limits::no_limits();
    header_limits.max_alloc = limits.max_alloc;
    reader.limits(header_limits);
    limits.max_image_width = Some(max_side);
    limits.max_image_height = Some(max_side);
    let mut decoder = reader.into_decoder().map_err(|e| match e {
        image::ImageError::Limits(_) => ReadError::Undecodable(format!(
            "its header asks for more memory than allowed ({e}; raise it with --max-input-size)"
        )),
        e => undecodable(e),
    })?;
    let (width, height) = decoder.dimensions();
    if width == 0 || height == 0 || width > max_side || height > max_side {
        return Err(ReadError::ImageTooWide {
            width,
            height,
            max_side,
        });
    }
    let decoded = u64::from(width) * u64::from(height) * 4;
    if decoded > access.max_bytes {
        return Err(ReadError::DecodedTooLarge {
            width,
            height,
            bytes: decoded,
            limit: access.max_bytes,
        });
    }
    // While decoding, the decoder's own buffer and the RGBA8 copy; after
    // it, the RGBA8 pixels are what the run keeps.
    let needed = decoded.saturating_add(decoder.total_bytes());
    access.budget.fits(needed, access.max_bytes)?;
    access.budget.charge(decoded, access.max_bytes)?;
    decoder.set_limits(limits).map_err(undecodable)?;
    let image = image::DynamicImage::from_decoder(decoder).map_err(undecodable)?;
    Ok(DecodedImage {
        width,
        height,
        rgba8: image.into_rgba8().into_raw(),
    })
}

/// Whether a JPEG stops before its end: its last end-of-image marker
/// (FF D9) does not follow its last start-of-scan (FF DA). An embedded
/// thumbnail ends in a marker of its own, before the main image's scan.
pub fn jpeg_truncated(bytes: &[u8]) -> bool {
    let last = |marker: u8| bytes.windows(2).rposition(|w| w == [0xFF, marker]);
    match (last(0xDA), last(0xD9)) {
        (Some(scan), Some(end)) => end < scan,
        (Some(_), None) => true,
        // No scan at all: the decoder says what is wrong.
        (None, _) => false,
    }
}

/// Fails unless `resolved` (where `reference`, relative to `folder`,
/// leads) lies inside `folder` or one of the extra roots.
fn check_inside(
    folder: &Path,
    reference: &Path,
    resolved: &Path,
    access: &FileAccess,
) -> Result<(), ReadError> {
    let mut roots = Vec::with_capacity(1 + access.extra_roots.len());
    if !reference.is_absolute() {
        roots.push(folder);
    }
    roots.extend(access.extra_roots.iter().map(PathBuf::as_path));
    let inside = roots.iter().any(|root| {
        fs::canonicalize(root)
            .map(|root| resolved.starts_with(root))
            .unwrap_or(false)
    });
    if inside {
        return Ok(());
    }
    let why = if reference.is_absolute() {
        "it is an absolute path".to_string()
    } else if reference
        .components()
        .any(|c| matches!(c, Component::ParentDir))
    {
        format!("it leaves the folder {}", folder.display())
    } else {
        format!(
            "it leads out of the folder {} (to {}, through a symbolic link)",
            folder.display(),
            resolved.display()
        )
    };
    Err(ReadError::Outside(format!(
        "{why}; files are read only from inside the referring file's folder \
         (allow another folder with --allow-files-under DIR)"
    )))
}

/// Opens the file `reference` names (relative to `folder`) first, then
/// checks the file opened: where it really lies (the kernel's name for the
/// open descriptor, `/proc/self/fd/N`), that it is inside the folders
/// allowed, that it is a regular file within `limit`. A file swapped for a
/// link out of the folder between a check and the read is then never
/// read: there is no such gap.
fn open_inside(
    folder: &Path,
    reference: &Path,
    access: &FileAccess,
) -> Result<(PathBuf, fs::File, u64, FileId), ReadError> {
    use std::os::fd::AsRawFd as _;
    use std::os::unix::fs::MetadataExt as _;
    use std::os::unix::fs::OpenOptionsExt as _;
    let io = |source| ReadError::Io { source };
    // Non-blocking: opening a FIFO for reading would wait for a writer.
    let file = fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_CLOEXEC)
        .open(folder.join(reference))
        .map_err(io)?;
    let real = fs::read_link(format!("/proc/self/fd/{}", file.as_raw_fd())).map_err(io)?;
    check_inside(folder, reference, &real, access)?;
    let metadata = file.metadata().map_err(io)?;
    if !metadata.is_file() {
        return Err(ReadError::NotAFile(kind_of(&metadata)));
    }
    if metadata.len() > access.max_bytes {
        return Err(ReadError::TooLarge {
            size: metadata.len(),
            limit: access.max_bytes,
        });
    }
    let id = (metadata.dev(), metadata.ino());
    Ok((real, file, metadata.len(), id))
}

/// The whole of the file `reference` names, relative to `folder`, and
/// where it lies: opened first, then checked (see `open_inside`), within
/// `access`'s limits and budget.
pub fn read_inside(
    folder: &Path,
    reference: &Path,
    access: &FileAccess,
) -> Result<(PathBuf, Vec<u8>), ReadError> {
    let (path, file, size, _) = open_inside(folder, reference, access)?;
    let data = read_open(file, size, access.max_bytes, access)?;
    Ok((path, data))
}

/// A file read once per run (see [`read_inside_once`]).
#[derive(Clone, Debug)]
pub struct ReadInside {
    /// Where the file opened really lies.
    pub path: PathBuf,
    /// Its device and inode: one key for every name it was given.
    pub id: FileId,
    /// Its bytes, shared with every other reference to it.
    pub bytes: SharedBytes,
}

/// [`read_inside`], read once per run: a file already read through
/// `access` (or a clone), whatever name it was given, is not read or
/// charged again but shared.
pub fn read_inside_once(
    folder: &Path,
    reference: &Path,
    access: &FileAccess,
) -> Result<ReadInside, ReadError> {
    read_prefix_inside_once(folder, reference, access.max_bytes, access)
}

/// [`read_prefix_inside`], read once per run (see [`read_inside_once`]):
/// a longer prefix of a file read before is read again, and only the
/// bytes beyond what was charged before are charged.
pub fn read_prefix_inside_once(
    folder: &Path,
    reference: &Path,
    prefix: u64,
    access: &FileAccess,
) -> Result<ReadInside, ReadError> {
    let (path, file, size, id) = open_inside(folder, reference, access)?;
    let take = prefix.min(access.max_bytes);
    if let Some(bytes) = access.read.get(id, take) {
        return Ok(ReadInside { path, id, bytes });
    }
    let held = access.read.held(id);
    let limit = access.max_bytes;
    let expected = size.min(take);
    access.budget.charge(expected.saturating_sub(held), limit)?;
    let mut data = Vec::with_capacity(expected as usize);
    file.take(take.saturating_add(u64::from(take == limit)))
        .read_to_end(&mut data)
        .map_err(|source| ReadError::Io { source })?;
    if data.len() as u64 > limit {
        return Err(ReadError::TooLarge {
            size: data.len() as u64,
            limit,
        });
    }
    let bytes = std::sync::Arc::new(data);
    access.read.keep(id, take, bytes.clone());
    Ok(ReadInside { path, id, bytes })
}

/// The first `prefix` bytes of the file `reference` names (see
/// [`read_inside`]).
pub fn read_prefix_inside(
    folder: &Path,
    reference: &Path,
    prefix: u64,
    access: &FileAccess,
) -> Result<(PathBuf, Vec<u8>), ReadError> {
    let (path, file, size, _) = open_inside(folder, reference, access)?;
    let data = read_open(file, size, prefix.min(access.max_bytes), access)?;
    Ok((path, data))
}

/// At most `take` bytes of an opened regular file of `size` bytes,
/// charged to the budget before they are read; a file that grew past the
/// limit while read is refused.
fn read_open(
    file: fs::File,
    size: u64,
    take: u64,
    access: &FileAccess,
) -> Result<Vec<u8>, ReadError> {
    let limit = access.max_bytes;
    let expected = size.min(take);
    access.budget.charge(expected, limit)?;
    let mut data = Vec::with_capacity(expected as usize);
    file.take(take.saturating_add(u64::from(take == limit)))
        .read_to_end(&mut data)
        .map_err(|source| ReadError::Io { source })?;
    if data.len() as u64 > limit {
        return Err(ReadError::TooLarge {
            size: data.len() as u64,
            limit,
        });
    }
    Ok(data)
}

/// Parses a size such as `1073741824`, `512M`, `2G` or `64KiB` (powers of
/// 1024), for `--max-input-size`.
pub fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (digits, unit) = t.split_at(split);
    let shift = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 0,
        "k" | "kb" | "kib" => 10,
        "m" | "mb" | "mib" => 20,
        "g" | "gb" | "gib" => 30,
        "t" | "tb" | "tib" => 40,
        _ => return Err(format!("expected a size such as 512M or 2G, got '{s}'")),
    };
    digits
        .parse::<u64>()
        .ok()
        .and_then(|n| n.checked_mul(1u64 << shift))
        .filter(|&n| n > 0)
        .ok_or_else(|| format!("expected a size above zero such as 512M or 2G, got '{s}'"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("shadelab-input-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn devices_folders_and_large_files_are_refused_before_reading() {
        let access = FileAccess {
            max_bytes: 8,
            ..FileAccess::default()
        };
        let zero = read_file(Path::new("/dev/zero"), &access).unwrap_err();
        assert!(zero.to_string().contains("character device"), "{zero}");
        let dir = scratch("limits");
        assert!(read_file(&dir, &access)
            .unwrap_err()
            .to_string()
            .contains("folder"));
        fs::write(dir.join("nine"), b"123456789").unwrap();
        let big = read_file(&dir.join("nine"), &access).unwrap_err();
        assert!(big.to_string().contains("9 bytes"), "{big}");
        assert!(big.to_string().contains("--max-input-size"), "{big}");
        fs::write(dir.join("eight"), b"12345678").unwrap();
        assert_eq!(read_file(&dir.join("eight"), &access).unwrap(), b"12345678");
        // The budget is the run's: the same access has spent its 8 bytes.
        let spent = read_prefix(&dir.join("eight"), 3, &access).unwrap_err();
        assert!(
            spent.to_string().contains("all its inputs together"),
            "{spent}"
        );
        let fresh = FileAccess {
            max_bytes: 8,
            ..FileAccess::default()
        };
        assert_eq!(read_prefix(&dir.join("eight"), 3, &fresh).unwrap(), b"123");
        assert_eq!(fresh.budget.used(), 3);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn references_stay_inside_their_folder() {
        let dir = scratch("inside");
        let model = dir.join("model");
        fs::create_dir_all(model.join("sub")).unwrap();
        fs::write(model.join("sub/a.bin"), b"a").unwrap();
        fs::write(dir.join("outside.bin"), b"o").unwrap();
        std::os::unix::fs::symlink(dir.join("outside.bin"), model.join("link.bin")).unwrap();
        let access = FileAccess::default();
        assert!(read_inside(&model, Path::new("sub/a.bin"), &access).is_ok());
        assert!(read_inside(&model, Path::new("sub/../sub/a.bin"), &access).is_ok());
        for bad in ["../outside.bin", "link.bin", "/etc/passwd"] {
            let e = read_inside(&model, Path::new(bad), &access).unwrap_err();
            assert!(e.to_string().contains("--allow-files-under"), "{bad}: {e}");
        }
        let wider = FileAccess {
            extra_roots: vec![dir.clone()],
            ..FileAccess::default()
        };
        assert!(read_inside(&model, Path::new("../outside.bin"), &wider).is_ok());
        assert!(read_inside(&model, Path::new("link.bin"), &wider).is_ok());
        assert!(read_inside(&model, Path::new("/etc/passwd"), &wider).is_err());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn sizes_parse_with_binary_units() {
        assert_eq!(parse_size("100").unwrap(), 100);
        assert_eq!(parse_size("2G").unwrap(), 2 << 30);
        assert_eq!(parse_size("512MiB").unwrap(), 512 << 20);
        assert!(parse_size("0").is_err());
        assert!(parse_size("-1").is_err());
        assert!(parse_size("1Q").is_err());
        assert!(parse_size("99999999999T").is_err());
    }
}
