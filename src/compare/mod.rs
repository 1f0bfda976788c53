//! Comparing shading models: the orchestration that renders a scene on
//! the GPU (and takes images from OpenGL, files or the analytic truth),
//! measures the images with the image arithmetic of [`crate::imaging`], and
//! makes the tables, plots and pages of `compare`, `sweep`, `figures` and
//! `diff`.
//!
//! * [`run`]: `shadelab compare` itself: render, measure, close-ups.
//! * [`truth`]: the analytic sphere, ray-cast and lit per pixel, for `sweep`.
//! * [`sweep`]: the error-versus-tessellation table, CSV and plot.
//! * [`profile`]: intensity along a scanline per model, and the analytic sphere.
//! * [`figures`]: the course notes' figures as built-in scenes.
//! * [`html`]: the self-contained report and gallery pages.
//!
//! This module also reads and writes the images compared ([`load_image`],
//! [`save_rgba`]) and holds [`CompareError`].

pub mod figures;
pub mod html;
pub mod profile;
pub mod run;
pub mod sweep;
pub mod truth;

use std::path::{Path, PathBuf};

pub use crate::imaging::{same_size, RgbImage, RgbaImage};

use crate::gpu::{GpuError, RenderedImage};
use crate::imaging::{crop, ImagingError};
use crate::output::{write_png, OutputError};

/// What can go wrong while comparing images and writing the results.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A scanline profile's line does not fit the image.
    #[error("profile: {0}")]
    Profile(String),
    /// The two images differ in size, so no pixel-by-pixel comparison exists.
    #[error("image sizes differ: {a_name} is {}x{}, {b_name} is {}x{}", a.0, a.1, b.0, b.1)]
    SizeMismatch {
        /// The first image's name (file or model).
        a_name: String,
        /// Its size.
        a: (u32, u32),
        /// The second image's name.
        b_name: String,
        /// Its size.
        b: (u32, u32),
    },
    /// An input image could not be opened or decoded.
    #[error("cannot read {path}: {source}")]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: image::ImageError,
    },
    /// An input image is not a regular file, is too large, or cannot be read.
    #[error("cannot read {path}: {source}")]
    Input {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: crate::input::ReadError,
    },
    /// An input image is readable but not something to compare as it is.
    #[error("cannot compare {path}: {reason}")]
    Refused {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A crop rectangle does not lie inside the image.
    #[error("crop {rect} does not fit inside the {width}x{height} image")]
    CropOutside {
        /// The rectangle, as X,Y,W,H.
        rect: crop::Rect,
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
    },
    /// An output file could not be written.
    #[error(transparent)]
    Write(#[from] OutputError),
    /// Rendering an image to compare failed.
    #[error(transparent)]
    Render(#[from] GpuError),
    /// Fewer than two images to compare.
    #[error("a comparison needs at least two images, not {0}")]
    TooFew(usize),
    /// Two images share a name, so their files and labels would collide.
    #[error("{0} is given twice; each image of a comparison needs its own name")]
    DuplicateName(String),
    /// The reference index is past the images.
    #[error("reference {reference} is not one of the {count} images")]
    NoReference {
        /// The index asked for.
        reference: usize,
        /// How many images there are.
        count: usize,
    },
    /// Drawing text or a plot failed.
    #[error("cannot draw {what}: {message}")]
    Draw {
        /// The picture being drawn.
        what: &'static str,
        /// The drawing library's message.
        message: String,
    },
}

/// Opens an 8-bit PNG as RGBA8. Refused, with the reason, rather than
/// changed on the way: a folder, a 16-bit image (reducing it to 8 bits
/// would hide differences below 1/255), and an animated PNG (only its
/// first frame would be compared).
pub fn load_image(path: &Path) -> Result<RgbaImage, CompareError> {
    load_image_within(path, &crate::input::FileAccess::default())
}

/// [`load_image`] within limits: the file is read only if it is a regular
/// file of at most `access.max_bytes`, and the decoder may allocate no more
/// than that either (a small PNG can claim a huge image).
pub fn load_image_within(
    path: &Path,
    access: &crate::input::FileAccess,
) -> Result<RgbaImage, CompareError> {
    let refuse = |reason: String| CompareError::Refused {
        path: path.to_path_buf(),
        reason,
    };
    if path.is_dir() {
        return Err(refuse("it is a folder, not an image".into()));
    }
    let bytes = crate::input::read_file(path, access).map_err(|source| CompareError::Input {
        path: path.to_path_buf(),
        source,
    })?;
    if let Ok(reader) = png::Decoder::new(std::io::Cursor::new(&bytes)).read_info() {
        let info = reader.info();
        if let Some(animation) = info.animation_control {
            return Err(refuse(format!(
                "it is an animated PNG ({} frames); diff compares single images \
                 (compare its frames one by one)",
                animation.num_frames
            )));
        }
        if info.bit_depth == png::BitDepth::Sixteen {
            return Err(refuse(
                "it is a 16-bit PNG; diff measures 8-bit levels and will not reduce \
                 it silently (convert both images to 8 bits first)"
                    .into(),
            ));
        }
    }
    let unreadable = |source| CompareError::Unreadable {
        path: path.to_path_buf(),
        source,
    };
    let truncated = crate::input::jpeg_truncated(&bytes);
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| unreadable(image::ImageError::IoError(e)))?;
    if reader.format() == Some(image::ImageFormat::Jpeg) && truncated {
        return Err(CompareError::Input {
            path: path.to_path_buf(),
            source: crate::input::ReadError::Truncated,
        });
    }
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(access.max_bytes);
    reader.limits(limits);
    let decoder = reader.into_decoder().map_err(unreadable)?;
    // The header's size decides the allocations (the decoded pixels, then
    // their RGBA8 copy): checked before either is made.
    let (width, height) = image::ImageDecoder::dimensions(&decoder);
    let rgba8 = u64::from(width) * u64::from(height) * 4;
    let decoded = image::ImageDecoder::total_bytes(&decoder).max(rgba8);
    if decoded > access.max_bytes {
        return Err(CompareError::Input {
            path: path.to_path_buf(),
            source: crate::input::ReadError::DecodedTooLarge {
                width,
                height,
                bytes: decoded,
                limit: access.max_bytes,
            },
        });
    }
    let input = |source| CompareError::Input {
        path: path.to_path_buf(),
        source,
    };
    // The decoded pixels and their RGBA8 copy while decoding, the RGBA8
    // image after it, against the run's budget (both images of a diff
    // together).
    access
        .budget
        .fits(decoded.saturating_add(rgba8), access.max_bytes)
        .map_err(input)?;
    access
        .budget
        .charge(rgba8, access.max_bytes)
        .map_err(input)?;
    image::DynamicImage::from_decoder(decoder)
        .map(|i| i.to_rgba8())
        .map_err(unreadable)
}

/// Converts a render into the image type used here (no copy).
pub fn from_render(render: RenderedImage) -> RgbaImage {
    let (w, h) = (render.width, render.height);
    RgbaImage::from_raw(w, h, render.pixels).unwrap_or_else(|| RgbaImage::new(w, h))
}

/// Writes an RGBA image as PNG, atomically.
pub fn save_rgba(path: &Path, image: &RgbaImage) -> Result<(), CompareError> {
    let render = RenderedImage {
        width: image.width(),
        height: image.height(),
        pixels: image.as_raw().clone(),
        encoding: Default::default(),
    };
    Ok(write_png(path, &render)?)
}

/// Writes an RGB image as an opaque RGBA PNG, atomically.
pub fn save_rgb(path: &Path, image: &RgbImage) -> Result<(), CompareError> {
    let pixels = crate::imaging::composite::opaque_pixels(image);
    let render = RenderedImage {
        width: image.width(),
        height: image.height(),
        pixels,
        encoding: Default::default(),
    };
    Ok(write_png(path, &render)?)
}

impl From<ImagingError> for CompareError {
    /// The image arithmetic's failures keep their variant and message.
    fn from(error: ImagingError) -> Self {
        match error {
            ImagingError::SizeMismatch {
                a_name,
                a,
                b_name,
                b,
            } => CompareError::SizeMismatch {
                a_name,
                a,
                b_name,
                b,
            },
            ImagingError::CropOutside {
                rect,
                width,
                height,
            } => CompareError::CropOutside {
                rect,
                width,
                height,
            },
            ImagingError::Draw { what, message } => CompareError::Draw { what, message },
        }
    }
}

impl From<CompareError> for crate::error::Error {
    fn from(error: CompareError) -> Self {
        use crate::error::Error;
        match error {
            CompareError::Render(gpu) => gpu.into(),
            CompareError::Write(output) => output.into(),
            CompareError::Input { path, source } => match source {
                crate::input::ReadError::Io { source } => Error::io(path, source),
                other => Error::Io {
                    path,
                    source: Box::new(other),
                },
            },
            other => Error::Compare {
                source: Box::new(other),
            },
        }
    }
}
