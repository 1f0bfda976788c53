//! The bytes of a glTF asset: the JSON (from a `.gltf`, or from a `.glb`'s
//! first chunk) and each buffer's data (the `.glb`'s BIN chunk, a base64
//! `data:` URI, or a file next to the asset).
//!
//! The `.glb` container is parsed here rather than by the `gltf` crate so
//! that every length is checked against the bytes actually present before
//! anything is sliced: a hostile header must give an error, not a panic.

use std::path::{Path, PathBuf};

use base64::Engine as _;

use super::error::GltfProblem;
use crate::input::{read_prefix_inside_once, FileAccess, SharedBytes};

/// `glTF` in little-endian: the first four bytes of every `.glb`.
const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// The two parts of a `.glb`, borrowed from the file's bytes.
#[derive(Debug)]
pub struct Glb<'a> {
    /// The JSON chunk.
    pub json: &'a [u8],
    /// The BIN chunk, when present.
    pub bin: Option<&'a [u8]>,
}

fn read_u32(bytes: &[u8], at: usize) -> Option<u32> {
    let word = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([word[0], word[1], word[2], word[3]]))
}

/// Whether `bytes` start like a `.glb` (whatever the file is called).
pub fn is_glb(bytes: &[u8]) -> bool {
    bytes.starts_with(GLB_MAGIC)
}

/// Splits a `.glb` into its JSON and BIN chunks, checking the header's
/// version and length and every chunk's length against the bytes present.
pub fn parse_glb(bytes: &[u8]) -> Result<Glb<'_>, GltfProblem> {
    let bad = |m: String| GltfProblem::Container(m);
    if !is_glb(bytes) {
        return Err(bad("it does not start with \"glTF\"".into()));
    }
    let (Some(version), Some(length)) = (read_u32(bytes, 4), read_u32(bytes, 8)) else {
        return Err(bad(format!(
            "the 12-byte header is truncated ({} bytes)",
            bytes.len()
        )));
    };
    if version != 2 {
        return Err(bad(format!("version {version}; only glTF 2 is supported")));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(bad(format!(
            "the header says {length} bytes but the file has {} (truncated?)",
            bytes.len()
        )));
    }
    let body = &bytes[..length];
    let mut at = 12usize;
    let mut chunks = Vec::new();
    while at < body.len() {
        let (Some(chunk_length), Some(kind)) = (read_u32(body, at), read_u32(body, at + 4)) else {
            return Err(bad(format!("chunk header at byte {at} is truncated")));
        };
        let start = at + 8;
        let end = start
            .checked_add(chunk_length as usize)
            .filter(|&end| end <= body.len())
            .ok_or_else(|| {
                bad(format!(
                    "chunk at byte {at} claims {chunk_length} bytes, {} are left (truncated?)",
                    body.len().saturating_sub(start)
                ))
            })?;
        chunks.push((kind, &body[start..end]));
        // Chunks are padded to 4 bytes; be lenient about padding only.
        at = end.next_multiple_of(4);
    }
    let mut chunks = chunks.into_iter();
    let json = match chunks.next() {
        Some((CHUNK_JSON, json)) => json,
        Some((kind, _)) => {
            return Err(bad(format!(
                "the first chunk must be JSON, found type 0x{kind:08x}"
            )))
        }
        None => return Err(bad("it has no JSON chunk".into())),
    };
    // Chunks of unknown types after the BIN chunk are to be ignored (spec).
    let bin = match chunks.next() {
        Some((CHUNK_BIN, bin)) => Some(bin),
        _ => None,
    };
    Ok(Glb { json, bin })
}

/// Decodes percent-escapes (`%20`) of a relative URI; other characters,
/// raw UTF-8 and spaces included, are kept as they are (real files have both).
pub(super) fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The data of a `data:` URI, which must be base64 (the only encoding
/// glTF uses for buffers and images).
pub(super) fn decode_data_uri(uri: &str) -> Result<Vec<u8>, String> {
    let (header, payload) = uri
        .split_once(',')
        .ok_or("data URI without a comma before its data")?;
    if !header.ends_with(";base64") {
        return Err(format!("data URI {header:?} is not base64"));
    }
    base64::engine::general_purpose::STANDARD
        .decode(payload.trim_end())
        .map_err(|e| format!("bad base64 in data URI: {e}"))
}

/// Where the asset's external files are looked up, and whether they may be.
#[derive(Clone, Copy, Debug)]
pub enum ExternalFiles<'a> {
    /// Relative URIs resolve against `folder` (the asset's own) and must
    /// stay inside it or one of `access`'s extra roots.
    In {
        /// The asset's folder.
        folder: &'a Path,
        /// Size limit and extra roots.
        access: &'a FileAccess,
    },
    /// External files are refused (loading from memory, as the fuzzer does).
    Refused,
}

/// A buffer's bytes: borrowed from the `.glb`'s BIN chunk, or the first
/// `len` bytes of what was read or decoded, shared with every other buffer
/// or image that names the same file (see [`crate::input::ReadOnce`]).
#[derive(Clone, Debug)]
pub enum BufferBytes<'b> {
    /// A slice of the `.glb`.
    Borrowed(&'b [u8]),
    /// The first `len` bytes of shared data.
    Shared(SharedBytes, usize),
}

impl std::ops::Deref for BufferBytes<'_> {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        match self {
            BufferBytes::Borrowed(bytes) => bytes,
            BufferBytes::Shared(bytes, len) => &bytes[..*len],
        }
    }
}

/// The data of buffer `index`, cut to its declared `byte_length`, and the
/// file it came from, if any.
///
/// `uri` is the buffer's URI, `None` for the `.glb`'s BIN chunk. A buffer
/// shorter than it claims is an error; a longer one is cut (the spec allows
/// padding). A file URI must be relative and stay inside the asset's folder
/// (see [`crate::input::read_inside`]), so that a downloaded model
/// cannot make shadelab read `/etc/passwd` or `../../secret`. The BIN
/// chunk is borrowed, not copied: a 24 MB `.glb` is then read once.
pub fn buffer_data<'b>(
    index: usize,
    uri: Option<&str>,
    byte_length: usize,
    bin: Option<&'b [u8]>,
    files: ExternalFiles<'_>,
) -> Result<(BufferBytes<'b>, Option<PathBuf>), GltfProblem> {
    let problem = |problem: String| GltfProblem::Buffer { index, problem };
    let mut file = None;
    let data: BufferBytes<'b> = match uri {
        None => BufferBytes::Borrowed(
            bin.ok_or_else(|| problem("has no uri and the file has no BIN chunk".into()))?,
        ),
        Some(uri) if uri.starts_with("data:") => {
            let bytes = decode_data_uri(uri).map_err(problem)?;
            let len = bytes.len();
            BufferBytes::Shared(std::sync::Arc::new(bytes), len)
        }
        Some(uri) => {
            let ExternalFiles::In { folder, access } = files else {
                return Err(problem(format!(
                    "external file {uri:?} is not allowed here"
                )));
            };
            if uri.contains("://") {
                return Err(problem(format!(
                    "{uri:?}: only relative file URIs are supported"
                )));
            }
            let name = percent_decode(uri)
                .ok_or_else(|| problem(format!("{uri:?} has a malformed %-escape")))?;
            let io = |path: &Path, e: crate::input::ReadError| GltfProblem::Io {
                what: format!("buffer {index} file {}", path.display()),
                reason: e.to_string(),
            };
            // Read no more than the buffer claims: a huge file behind a
            // small buffer is not loaded in full. Opened, then checked to
            // lie inside the folder: never checked by path, then read.
            // Several buffers naming one file share one read of it.
            let read =
                read_prefix_inside_once(folder, Path::new(&name), byte_length as u64, access)
                    .map_err(|e| io(&folder.join(&name), e))?;
            let data = read.bytes;
            file = Some(read.path);
            let len = data.len();
            BufferBytes::Shared(data, len)
        }
    };
    if data.len() < byte_length {
        return Err(problem(format!(
            "byteLength is {byte_length} but only {} bytes of data are present",
            data.len()
        )));
    }
    let data = match data {
        BufferBytes::Borrowed(bytes) => BufferBytes::Borrowed(&bytes[..byte_length]),
        BufferBytes::Shared(bytes, _) => BufferBytes::Shared(bytes, byte_length),
    };
    Ok((data, file))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glb(chunks: &[(u32, &[u8])], claimed: Option<u32>) -> Vec<u8> {
        let mut body = Vec::new();
        for (kind, data) in chunks {
            body.extend_from_slice(&(data.len() as u32).to_le_bytes());
            body.extend_from_slice(&kind.to_le_bytes());
            body.extend_from_slice(data);
            while body.len() % 4 != 0 {
                body.push(0);
            }
        }
        let mut out = b"glTF".to_vec();
        out.extend_from_slice(&2u32.to_le_bytes());
        let length = claimed.unwrap_or(12 + body.len() as u32);
        out.extend_from_slice(&length.to_le_bytes());
        out.extend(body);
        out
    }

    #[test]
    fn a_well_formed_glb_splits_into_json_and_bin() {
        let bytes = glb(&[(CHUNK_JSON, b"{}  "), (CHUNK_BIN, &[1, 2, 3])], None);
        let parsed = parse_glb(&bytes).unwrap();
        assert_eq!(parsed.json, b"{}  ");
        assert_eq!(parsed.bin, Some(&[1u8, 2, 3][..]));
    }

    #[test]
    fn hostile_headers_are_errors_not_panics() {
        let good = glb(&[(CHUNK_JSON, b"{}  "), (CHUNK_BIN, &[0; 8])], None);
        for cut in 0..good.len() {
            // Every truncation is either an error or (cut at a chunk
            // boundary with the header patched) a smaller valid file.
            let _ = parse_glb(&good[..cut]);
        }
        let claims_more = glb(&[(CHUNK_JSON, b"{}  ")], Some(1_000_000));
        assert!(parse_glb(&claims_more)
            .unwrap_err()
            .to_string()
            .contains("truncated"));
        let tiny_length = glb(&[(CHUNK_JSON, b"{}  ")], Some(3));
        assert!(matches!(
            parse_glb(&tiny_length),
            Err(GltfProblem::Container(_))
        ));
        let mut huge_chunk = glb(&[(CHUNK_JSON, b"{}  ")], None);
        huge_chunk[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(parse_glb(&huge_chunk).is_err());
        let bin_first = glb(&[(CHUNK_BIN, b"{}  ")], None);
        assert!(parse_glb(&bin_first)
            .unwrap_err()
            .to_string()
            .contains("JSON"));
        let mut v1 = good.clone();
        v1[4] = 1;
        assert!(parse_glb(&v1)
            .unwrap_err()
            .to_string()
            .contains("version 1"));
    }

    #[test]
    fn uris_decode_percent_escapes_and_keep_raw_utf8() {
        assert_eq!(
            percent_decode("Normal%20Map.png").unwrap(),
            "Normal Map.png"
        );
        assert_eq!(
            percent_decode("Box With Spaces.bin").unwrap(),
            "Box With Spaces.bin"
        );
        assert_eq!(
            percent_decode("Unicode❤♻Binary.bin").unwrap(),
            "Unicode❤♻Binary.bin"
        );
        assert_eq!(percent_decode("bad%2"), None);
        assert_eq!(percent_decode("bad%zz"), None);
        assert_eq!(percent_decode("%ff"), None);
    }

    #[test]
    fn buffers_shorter_than_claimed_are_refused() {
        let data = buffer_data(
            0,
            Some("data:application/octet-stream;base64,AAECAw=="),
            4,
            None,
            ExternalFiles::Refused,
        )
        .unwrap()
        .0;
        assert_eq!(&*data, [0, 1, 2, 3]);
        let short = buffer_data(
            2,
            Some("data:application/octet-stream;base64,AAECAw=="),
            40,
            None,
            ExternalFiles::Refused,
        )
        .unwrap_err();
        assert_eq!(
            short.to_string(),
            "buffer 2: byteLength is 40 but only 4 bytes of data are present"
        );
        assert!(buffer_data(0, None, 4, None, ExternalFiles::Refused).is_err());
        assert!(buffer_data(0, Some("x.bin"), 4, None, ExternalFiles::Refused).is_err());
        assert!(buffer_data(0, Some("data:;base64,@@"), 1, None, ExternalFiles::Refused).is_err());
    }
}
