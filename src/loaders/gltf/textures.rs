//! glTF textures as the scene's [`Texture`](crate::scene::Texture)s: which image, sampler,
//! coordinate set and `KHR_texture_transform` a material's base-colour and
//! emissive textures use, and the images' bytes (a `.glb` buffer view, a
//! `data:` URI or a file beside the model) decoded once each, in parallel.
//!
//! Nothing here refuses a file: an image that cannot be read or decoded is
//! a warning naming it, and the materials that use it are drawn without it
//! (docs/gltf.md, "Textures").

use std::borrow::Cow;
use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use glam::Vec2;
use gltf::texture::{MagFilter, MinFilter, WrappingMode};

use super::container::{self, ExternalFiles};
use crate::input::{
    decode_image, read_inside_once, DecodedImage, FileAccess, ReadError, SharedBytes,
};
use crate::scene::texture::{
    Filter, Sampler, TextureImage, TextureTransform, Wrap, MAX_TEXCOORD_SETS, MAX_TEXTURE_SIDE,
};

/// A texture a material names, before its image is decoded.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureRef {
    /// Index in the file's `images`.
    pub image: usize,
    /// The glTF sampler's state, shadelab's defaults where it has none.
    pub sampler: Sampler,
    /// The coordinate set read (`KHR_texture_transform`'s `texCoord` when
    /// given, the texture info's otherwise).
    pub texcoord: usize,
    /// `KHR_texture_transform`, the identity without it.
    pub transform: TextureTransform,
}

/// The textures of one glTF material that shadelab draws.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MaterialTextures {
    /// `pbrMetallicRoughness.baseColorTexture`.
    pub base_colour: Option<TextureRef>,
    /// `emissiveTexture`.
    pub emissive: Option<TextureRef>,
}

/// `GL_TEXTURE_MAG_FILTER` and `GL_TEXTURE_MIN_FILTER` / wrap modes of a
/// glTF sampler; an undefined filter takes [`Sampler::default`]'s (glTF
/// lets the viewer choose).
pub fn sampler(s: &gltf::texture::Sampler<'_>) -> Sampler {
    let defaults = Sampler::default();
    let mag_filter = match s.mag_filter() {
        Some(MagFilter::Nearest) => Filter::Nearest,
        Some(MagFilter::Linear) => Filter::Linear,
        None => defaults.mag_filter,
    };
    let (min_filter, mipmap) = match s.min_filter() {
        Some(MinFilter::Nearest) => (Filter::Nearest, None),
        Some(MinFilter::Linear) => (Filter::Linear, None),
        Some(MinFilter::NearestMipmapNearest) => (Filter::Nearest, Some(Filter::Nearest)),
        Some(MinFilter::LinearMipmapNearest) => (Filter::Linear, Some(Filter::Nearest)),
        Some(MinFilter::NearestMipmapLinear) => (Filter::Nearest, Some(Filter::Linear)),
        Some(MinFilter::LinearMipmapLinear) => (Filter::Linear, Some(Filter::Linear)),
        None => (defaults.min_filter, defaults.mipmap),
    };
    let wrap = |w: WrappingMode| match w {
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::Repeat => Wrap::Repeat,
    };
    Sampler {
        mag_filter,
        min_filter,
        mipmap,
        wrap_s: wrap(s.wrap_s()),
        wrap_t: wrap(s.wrap_t()),
    }
}

/// The texture a texture info names, or why it is skipped (a coordinate
/// set other than 0 and 1, a transform with non-finite numbers).
pub fn texture_ref(info: &gltf::texture::Info<'_>) -> Result<TextureRef, String> {
    let texture = info.texture();
    let (transform, set) = match info.texture_transform() {
        Some(t) => (
            TextureTransform {
                offset: Vec2::from(t.offset()),
                rotation: t.rotation(),
                scale: Vec2::from(t.scale()),
            },
            t.tex_coord().unwrap_or(info.tex_coord()),
        ),
        None => (TextureTransform::default(), info.tex_coord()),
    };
    if set as usize >= MAX_TEXCOORD_SETS {
        return Err(format!(
            "reads TEXCOORD_{set}; only TEXCOORD_0 and TEXCOORD_1 are read"
        ));
    }
    if !transform.is_finite() {
        return Err("its KHR_texture_transform holds NaN or infinity".into());
    }
    Ok(TextureRef {
        image: texture.source().index(),
        sampler: sampler(&texture.sampler()),
        texcoord: set as usize,
        transform,
    })
}

/// How an image is named in messages and in [`TextureImage::name`]: its
/// file name for an external file, else `image N`, with the image's own
/// name when it has one.
pub fn image_label(document: &gltf::Document, index: usize) -> String {
    let json = &document.as_json().images[index];
    let named = |base: String| match &json.name {
        Some(name) => format!("{base} ({name:?})"),
        None => base,
    };
    match &json.uri {
        Some(uri) if !uri.starts_with("data:") => container::percent_decode(uri)
            .unwrap_or_else(|| uri.clone())
            .rsplit('/')
            .next()
            .unwrap_or_default()
            .to_string(),
        Some(_) => named(format!("image {index} (data URI)")),
        None => named(format!("image {index}")),
    }
}

/// What decoding the images gave.
#[derive(Debug, Default)]
pub struct DecodedImages {
    /// The images decoded, by index in the file's `images`.
    pub images: HashMap<usize, Arc<TextureImage>>,
    /// One line per image that could not be used, naming it and why.
    pub warnings: Vec<String>,
    /// The external image files read.
    pub files: Vec<PathBuf>,
}

/// The encoded bytes of image `index`: a slice of a buffer view (of the
/// `.glb`'s BIN chunk or any buffer), a decoded `data:` URI or a file
/// next to the model, read within `files`' rules (once per run: the bytes
/// of a file named before are those read then, shared).
fn image_bytes<'b>(
    document: &gltf::Document,
    buffers: &'b [&'b [u8]],
    files: ExternalFiles<'_>,
    index: usize,
) -> Result<(Encoded<'b>, Option<PathBuf>), String> {
    // Read from the JSON: the crate's `Image::source` unwraps a missing
    // mimeType and a missing uri.
    let json = &document.as_json().images[index];
    if let Some(view_index) = &json.buffer_view {
        let view = document
            .views()
            .nth(view_index.value())
            .ok_or_else(|| format!("buffer view {} does not exist", view_index.value()))?;
        let buffer = buffers
            .get(view.buffer().index())
            .ok_or_else(|| format!("buffer {} does not exist", view.buffer().index()))?;
        let (start, length) = (view.offset() as u64, view.length() as u64);
        let end = start.saturating_add(length);
        if end > buffer.len() as u64 {
            return Err(format!(
                "buffer view {} (bytes {start}..{end}) lies outside buffer {} ({} bytes)",
                view.index(),
                view.buffer().index(),
                buffer.len()
            ));
        }
        return Ok((
            Encoded::Bytes(Cow::Borrowed(&buffer[start as usize..end as usize])),
            None,
        ));
    }
    let Some(uri) = &json.uri else {
        return Err("it has neither a uri nor a bufferView".into());
    };
    if uri.starts_with("data:") {
        return container::decode_data_uri(uri).map(|d| (Encoded::Bytes(Cow::Owned(d)), None));
    }
    let ExternalFiles::In { folder, access } = files else {
        return Err("external files are not allowed here".into());
    };
    if uri.contains("://") {
        return Err("only relative file URIs are supported".into());
    }
    let name = container::percent_decode(uri).ok_or("its uri has a malformed %-escape")?;
    // Opened, then checked to lie inside the folder (no gap between the
    // check and the read).
    let read = read_inside_once(folder, std::path::Path::new(&name), access)
        .map_err(|e| format!("cannot read {}: {e}", folder.join(&name).display()))?;
    Ok((Encoded::File(read.bytes), Some(read.path)))
}

/// An image's encoded bytes: from a buffer view or a `data:` URI, or a
/// file's, shared with every other image naming that file.
enum Encoded<'b> {
    Bytes(Cow<'b, [u8]>),
    File(SharedBytes),
}

impl Encoded<'_> {
    fn bytes(&self) -> &[u8] {
        match self {
            Encoded::Bytes(bytes) => bytes,
            Encoded::File(bytes) => bytes,
        }
    }

    /// Whether both are the bytes of one file (read once, so shared).
    fn same_file(&self, other: &Encoded<'_>) -> bool {
        matches!((self, other), (Encoded::File(a), Encoded::File(b)) if Arc::ptr_eq(a, b))
    }
}

/// Below this many encoded bytes in all, images are decoded on the calling
/// thread: starting threads would cost more than it saves.
const PARALLEL_BYTES: usize = 256 * 1024;

/// Decodes every job, in parallel (a worker per core, each taking the next
/// image) when there are several and enough bytes to be worth it. Results
/// come back in the jobs' order.
pub fn decode_all(jobs: &[&[u8]], access: &FileAccess) -> Vec<Result<DecodedImage, ReadError>> {
    let decode = |bytes: &[u8]| decode_image(bytes, MAX_TEXTURE_SIDE, access);
    let total: usize = jobs.iter().map(|j| j.len()).sum();
    let workers = std::thread::available_parallelism()
        .map_or(1, usize::from)
        .min(jobs.len());
    if workers <= 1 || total < PARALLEL_BYTES {
        return jobs.iter().map(|j| decode(j)).collect();
    }
    let next = AtomicUsize::new(0);
    let mut results: Vec<Option<Result<DecodedImage, ReadError>>> =
        (0..jobs.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(bytes) = jobs.get(i) else { break };
                        done.push((i, decode(bytes)));
                    }
                    done
                })
            })
            .collect();
        for handle in handles {
            // A panic in a decoder is the decoder's bug; pass it on rather
            // than hide it as a missing image.
            let done = handle
                .join()
                .unwrap_or_else(|e| std::panic::resume_unwind(e));
            for (i, result) in done {
                results[i] = Some(result);
            }
        }
    });
    results
        .into_iter()
        .map(|r| r.expect("every job is taken by a worker"))
        .collect()
}

/// Reads and decodes the images `wanted` (indices in the file's `images`,
/// those the drawn materials use), each once, and each file once: images
/// naming one file share one decoded image (and one charge to the budget).
pub fn decode_images(
    document: &gltf::Document,
    buffers: &[&[u8]],
    files: ExternalFiles<'_>,
    wanted: &BTreeSet<usize>,
) -> DecodedImages {
    let default_access = FileAccess::default();
    let access = match files {
        ExternalFiles::In { access, .. } => access,
        ExternalFiles::Refused => &default_access,
    };
    let mut out = DecodedImages::default();
    let mut sources: Vec<(usize, String, Encoded<'_>)> = Vec::new();
    // Images whose file an earlier source holds: (image, that source).
    let mut again = Vec::new();
    for &index in wanted {
        let label = image_label(document, index);
        match image_bytes(document, buffers, files, index) {
            Ok((bytes, file)) => match sources.iter().position(|(_, _, b)| b.same_file(&bytes)) {
                Some(first) => again.push((index, first)),
                None => {
                    out.files.extend(file);
                    sources.push((index, label, bytes));
                }
            },
            Err(why) => out.warnings.push(unusable(index, &label, &why)),
        }
    }
    let jobs: Vec<&[u8]> = sources.iter().map(|(_, _, b)| b.bytes()).collect();
    let decoded = decode_all(&jobs, access);
    let mut by_source = Vec::with_capacity(sources.len());
    for ((index, label, _), result) in sources.into_iter().zip(decoded) {
        match result {
            Ok(image) => {
                let image = Arc::new(TextureImage {
                    name: label,
                    width: image.width,
                    height: image.height,
                    rgba8: image.rgba8,
                });
                out.images.insert(index, image.clone());
                by_source.push(Ok(image));
            }
            Err(why) => {
                let why = why.to_string();
                out.warnings.push(unusable(index, &label, &why));
                by_source.push(Err(why));
            }
        }
    }
    for (index, first) in again {
        match &by_source[first] {
            Ok(image) => {
                out.images.insert(index, image.clone());
            }
            Err(why) => {
                let label = image_label(document, index);
                out.warnings.push(unusable(index, &label, why));
            }
        }
    }
    out
}

/// The warning for an image that cannot be used.
fn unusable(index: usize, label: &str, why: &str) -> String {
    let which = if label.starts_with("image ") {
        label.to_string()
    } else {
        format!("image {index} ({label})")
    };
    format!("texture {which} is not drawn: {why}; its materials use their factors alone")
}
