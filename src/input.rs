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
    /// decoder may allocate.
    pub max_bytes: u64,
    /// Folders, besides a model's (or scene file's) own, that the files it
    /// refers to may come from. Empty: only its own folder and below.
    pub extra_roots: Vec<PathBuf>,
}

impl Default for FileAccess {
    fn default() -> Self {
        FileAccess {
            max_bytes: DEFAULT_MAX_BYTES,
            extra_roots: Vec::new(),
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
    let limit = access.max_bytes;
    let (file, size) = open_regular(path, limit)?;
    let mut data = Vec::with_capacity(size as usize);
    file.take(limit.saturating_add(1))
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

/// The first `prefix` bytes of the regular file at `path` (all of it when
/// shorter): a glTF buffer reads no more than its declared length. The
/// file must still be within `access.max_bytes`.
pub fn read_prefix(path: &Path, prefix: u64, access: &FileAccess) -> Result<Vec<u8>, ReadError> {
    let (file, size) = open_regular(path, access.max_bytes)?;
    let take = prefix.min(access.max_bytes);
    let mut data = Vec::with_capacity(size.min(take) as usize);
    file.take(take)
        .read_to_end(&mut data)
        .map_err(|source| ReadError::Io { source })?;
    Ok(data)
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
    // Checked here, with messages of our own, rather than by the reader.
    reader.no_limits();
    let mut decoder = reader.into_decoder().map_err(undecodable)?;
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
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(max_side);
    limits.max_image_height = Some(max_side);
    limits.max_alloc = Some(access.max_bytes);
    decoder.set_limits(limits).map_err(undecodable)?;
    let image = image::DynamicImage::from_decoder(decoder).map_err(undecodable)?;
    Ok(DecodedImage {
        width,
        height,
        rgba8: image.into_rgba8().into_raw(),
    })
}

/// The file that `reference` (a path a model or scene file gives, relative
/// to `folder`, the folder of the file that names it) stands for, once
/// checked to stay inside `folder` or one of `access.extra_roots` after
/// `..` and symbolic links are resolved. Absolute references are refused
/// unless they fall under an extra root.
pub fn resolve_inside(
    folder: &Path,
    reference: &Path,
    access: &FileAccess,
) -> Result<PathBuf, ReadError> {
    let joined = folder.join(reference);
    let resolved = fs::canonicalize(&joined).map_err(|source| ReadError::Io { source })?;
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
        return Ok(resolved);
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
        assert_eq!(read_prefix(&dir.join("eight"), 3, &access).unwrap(), b"123");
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
        assert!(resolve_inside(&model, Path::new("sub/a.bin"), &access).is_ok());
        assert!(resolve_inside(&model, Path::new("sub/../sub/a.bin"), &access).is_ok());
        for bad in ["../outside.bin", "link.bin", "/etc/passwd"] {
            let e = resolve_inside(&model, Path::new(bad), &access).unwrap_err();
            assert!(e.to_string().contains("--allow-files-under"), "{bad}: {e}");
        }
        let wider = FileAccess {
            extra_roots: vec![dir.clone()],
            ..FileAccess::default()
        };
        assert!(resolve_inside(&model, Path::new("../outside.bin"), &wider).is_ok());
        assert!(resolve_inside(&model, Path::new("link.bin"), &wider).is_ok());
        assert!(resolve_inside(&model, Path::new("/etc/passwd"), &wider).is_err());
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
