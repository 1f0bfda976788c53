//! The wire format of answers: frames and saves as JSON, their images as
//! base64 PNGs or as raw pixel spans in a binary frame (docs/serve.md,
//! "Frames on the wire").

use base64::Engine as _;
use serde::Serialize;

use crate::compare::profile::Profile;
use crate::compare::{RgbImage, RgbaImage};
use crate::imaging::flip::FlipStats;
use crate::imaging::metrics::Metrics;

pub(super) fn png_rgba(image: &RgbaImage) -> Result<String, String> {
    encode(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgba8,
    )
}

pub(super) fn png_rgb(image: &RgbImage) -> Result<String, String> {
    encode(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgb8,
    )
}

/// A PNG as base64: fast compression, since it travels over loopback and
/// every millisecond counts while dragging; the pixels are the same.
pub(super) fn encode(
    raw: &[u8],
    width: u32,
    height: u32,
    colour: image::ExtendedColorType,
) -> Result<String, String> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder as _;
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Sub)
        .write_image(raw, width, height, colour)
        .map_err(|e| format!("cannot encode a PNG: {e}"))?;
    Ok(base64::engine::general_purpose::STANDARD.encode(bytes))
}

/// An image of a frame in either encoding.
pub(super) enum ImageRef<'a> {
    Rgba(&'a RgbaImage),
    Rgb(&'a RgbImage),
}

/// Where a binary frame's pixel block starts: after its length.
pub(super) const PIXEL_BLOCK_START: usize = 4;

/// Where one image of a binary frame lies in its pixel block: `width` x
/// `height` RGBA8 pixels, rows top to bottom, as a fill colour and one
/// span of pixels per row (docs/serve.md, "Frames on the wire"); the page
/// copies the spans into an `ImageData`, nothing to decode.
#[derive(Serialize)]
pub(super) struct RawImageJson {
    pub(super) width: u32,
    pub(super) height: u32,
    /// The colour of every pixel outside the rows' spans (RGBA).
    pub(super) fill: [u8; 4],
    /// Where the row table lies: per row, its span's first column and the
    /// column after its last (u16 each, little-endian); an empty span is
    /// a row of `fill` only.
    pub(super) rows: usize,
    /// Where the spans' pixels lie, row after row.
    pub(super) offset: usize,
}

/// A frame's image: a base64 PNG (`/frame`) or raw pixels (`/frame.raw`).
#[derive(Serialize)]
pub(super) enum FrameImage {
    #[serde(rename = "png")]
    Png(String),
    #[serde(rename = "pixels")]
    Raw(RawImageJson),
}

impl FrameImage {
    /// Encodes `image` as a PNG, or appends it as raw pixels to `pixels`,
    /// a binary frame being built (offsets count from its pixel block,
    /// after the block's length). Raw: the colour of the top left pixel
    /// fills the image, and each row carries only the span from its first
    /// to its last pixel of another colour; the panels' background is
    /// about half of every row, and this halves the bytes the browser
    /// takes in, losslessly.
    pub(super) fn new(
        raw: bool,
        pixels: &mut Vec<u8>,
        image: ImageRef,
    ) -> Result<FrameImage, String> {
        if !raw {
            return Ok(FrameImage::Png(match image {
                ImageRef::Rgba(i) => png_rgba(i)?,
                ImageRef::Rgb(i) => png_rgb(i)?,
            }));
        }
        let (rgba, (width, height)) = match image {
            ImageRef::Rgba(i) => (
                std::borrow::Cow::Borrowed(i.as_raw().as_slice()),
                i.dimensions(),
            ),
            ImageRef::Rgb(i) => {
                let mut expanded = Vec::with_capacity(i.as_raw().len() / 3 * 4);
                for p in i.as_raw().chunks_exact(3) {
                    expanded.extend_from_slice(&[p[0], p[1], p[2], 255]);
                }
                (std::borrow::Cow::Owned(expanded), i.dimensions())
            }
        };
        let row_bytes = width as usize * 4;
        let fill: [u8; 4] = rgba[..4].try_into().map_err(|_| "an empty image")?;
        let rows = pixels.len() - PIXEL_BLOCK_START;
        let mut spans = Vec::with_capacity(height as usize);
        for row in rgba.chunks_exact(row_bytes) {
            let other = |p: &[u8]| p != fill;
            let first = row.chunks_exact(4).position(other);
            let span = match first {
                Some(first) => {
                    let last = row.chunks_exact(4).rposition(other).unwrap_or(first);
                    (first, last + 1)
                }
                None => (0, 0),
            };
            for column in [span.0, span.1] {
                let column =
                    u16::try_from(column).map_err(|_| "an image too wide for a raw frame")?;
                pixels.extend_from_slice(&column.to_le_bytes());
            }
            spans.push(span);
        }
        let offset = pixels.len() - PIXEL_BLOCK_START;
        for (row, (first, end)) in rgba.chunks_exact(row_bytes).zip(spans) {
            pixels.extend_from_slice(&row[4 * first..4 * end]);
        }
        Ok(FrameImage::Raw(RawImageJson {
            width,
            height,
            fill,
            rows,
            offset,
        }))
    }
}

/// The difference map, as `difference_png` or `difference_pixels`.
#[derive(Serialize)]
pub(super) enum DifferenceJson {
    #[serde(rename = "difference_png")]
    Png(String),
    #[serde(rename = "difference_pixels")]
    Raw(RawImageJson),
}

impl From<FrameImage> for DifferenceJson {
    fn from(image: FrameImage) -> DifferenceJson {
        match image {
            FrameImage::Png(p) => DifferenceJson::Png(p),
            FrameImage::Raw(r) => DifferenceJson::Raw(r),
        }
    }
}

/// A panel of a frame: the model and its image, which serialises as
/// `png` or `pixels` beside `model`.
#[derive(Serialize)]
pub(super) struct FramePanelJson {
    pub(super) model: &'static str,
    #[serde(flatten)]
    pub(super) image: FrameImage,
}

#[derive(Serialize)]
pub(super) struct PanelJson {
    pub(super) model: &'static str,
    pub(super) png: String,
}

/// The live scanline profile: one row of the plain renders (and of the
/// analytic sphere where the scene is the unit sphere), as
/// `shadelab compare --profile row:Y` measures it; values are luma 0 to 1
/// rounded to 5 decimals (as compare's profile.csv), `null` off the
/// surface.
#[derive(Serialize)]
pub(super) struct ProfileJson {
    pub(super) row: u32,
    pub(super) series: Vec<SeriesJson>,
}

#[derive(Serialize)]
pub(super) struct SeriesJson {
    pub(super) label: String,
    pub(super) values: Vec<Option<f64>>,
}

impl ProfileJson {
    pub(super) fn new(row: u32, profile: &Profile) -> ProfileJson {
        ProfileJson {
            row,
            series: profile
                .series
                .iter()
                .map(|s| SeriesJson {
                    label: s.label.clone(),
                    values: s
                        .values
                        .iter()
                        .map(|v| v.map(|v| (v * 1e5).round() / 1e5))
                        .collect(),
                })
                .collect(),
        }
    }
}

/// One render's stages as the renderer measured them (in a batch the
/// draw of one overlaps the readback of the one before).
#[derive(Serialize)]
pub(super) struct RenderTiming {
    pub(super) draw_ms: f64,
    pub(super) readback_ms: f64,
    pub(super) device_draw_ms: Option<f64>,
}

#[derive(Serialize)]
pub(super) struct FrameJson {
    pub(super) panels: Vec<FramePanelJson>,
    pub(super) test: &'static str,
    pub(super) reference: &'static str,
    /// The difference map: `difference_png` or `difference_pixels`.
    #[serde(flatten)]
    pub(super) difference: DifferenceJson,
    pub(super) metrics: Metrics,
    pub(super) profile: ProfileJson,
    /// How the page draws and drags the light on the panels.
    pub(super) light: super::light::LightMarkerJson,
    /// Whether this is a reduced-resolution preview (while dragging).
    pub(super) preview: bool,
    pub(super) triangles: usize,
    /// Server time in milliseconds: the scene built and checked, the
    /// panels rendered and read back, metrics, difference map and profile
    /// measured, the images encoded (PNGs, or packed raw), and all of it;
    /// `renders` lists only the renders done (kept ones are not redone).
    pub(super) prepare_ms: f64,
    pub(super) render_ms: f64,
    pub(super) measure_ms: f64,
    pub(super) encode_ms: f64,
    /// The renderer's own timings of each render in the batch.
    pub(super) renders: Vec<RenderTiming>,
    pub(super) total_ms: f64,
    pub(super) command: String,
}

#[derive(Serialize)]
pub(super) struct SavedPair {
    pub(super) test: String,
    pub(super) reference: String,
    pub(super) metrics: Metrics,
    pub(super) flip: FlipStats,
    pub(super) difference_png: String,
    pub(super) flip_png: String,
}

#[derive(Serialize)]
pub(super) struct SaveJson {
    pub(super) command: String,
    pub(super) renders: Vec<PanelJson>,
    pub(super) side_by_side_png: String,
    pub(super) pairs: Vec<SavedPair>,
}
