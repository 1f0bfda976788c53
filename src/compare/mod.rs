//! Comparing images: the metrics, maps, composites and pages with which
//! shadelab shows what one shading model loses against another.
//!
//! Nothing here touches Vulkan. [`run`] renders through [`crate::gpu`]'s
//! `Renderer`; everything else works on [`RgbaImage`]s, any two images of the
//! same size, which is what `shadelab diff` needs too.
//!
//! * [`metrics`]: max difference and where, mean absolute error, RMSE,
//!   PSNR, share of pixels over 1/2/4/8 levels, with a background mask.
//! * [`difference`]: the absolute-difference map and its colour bar.
//! * [`flip`]: NVIDIA's FLIP perceptual error map and its statistics.
//! * [`composite`] and [`text`]: labelled side-by-side images.
//! * [`crop`]: close-ups and the finder of the region of largest difference.
//! * [`truth`]: the analytic sphere, ray-cast and lit per pixel, for `sweep`.
//! * [`sweep`]: the error-versus-tessellation table, CSV and plot.
//! * [`figures`]: the course notes' figures as built-in scenes.
//! * [`html`]: the self-contained report and gallery pages.
//! * [`run`]: `shadelab compare` itself: render, measure, close-ups.
//! * [`profile`]: intensity along a scanline per model, and the analytic sphere.

pub mod colour_map;
pub mod composite;
pub mod crop;
pub mod difference;
pub mod figures;
pub mod flip;
pub mod html;
pub mod metrics;
pub mod profile;
pub mod run;
pub mod sweep;
pub mod text;
pub mod truth;
pub mod verdict;

use std::path::{Path, PathBuf};

pub use image::{RgbImage, RgbaImage};

use crate::gpu::{GpuError, RenderedImage};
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

/// Opens a PNG (or any format the `image` crate was built with) as RGBA8.
pub fn load_image(path: &Path) -> Result<RgbaImage, CompareError> {
    image::open(path)
        .map(|i| i.to_rgba8())
        .map_err(|source| CompareError::Unreadable {
            path: path.to_path_buf(),
            source,
        })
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
    };
    Ok(write_png(path, &render)?)
}

/// Writes an RGB image as an opaque RGBA PNG, atomically.
pub fn save_rgb(path: &Path, image: &RgbImage) -> Result<(), CompareError> {
    let pixels = image
        .pixels()
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    let render = RenderedImage {
        width: image.width(),
        height: image.height(),
        pixels,
    };
    Ok(write_png(path, &render)?)
}

/// Checks that two images can be compared pixel by pixel.
pub fn same_size(
    a_name: &str,
    a: &RgbaImage,
    b_name: &str,
    b: &RgbaImage,
) -> Result<(), CompareError> {
    if a.dimensions() == b.dimensions() {
        return Ok(());
    }
    Err(CompareError::SizeMismatch {
        a_name: a_name.to_string(),
        a: a.dimensions(),
        b_name: b_name.to_string(),
        b: b.dimensions(),
    })
}
