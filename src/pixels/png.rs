//! The one PNG profile of every still image shadelab writes or serves
//! from a render: RGBA8, fast compression, the Paeth filter.

use std::io::Write;

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};

use super::Image;
use crate::error::Error;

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
pub fn encode_png_into(writer: impl Write, image: &Image) -> Result<(), image::ImageError> {
    encode_rgba_png_into(writer, image.width, image.height, &image.pixels)
}

/// [`encode_png_into`] for RGBA8 pixels held elsewhere (an
/// `image::RgbaImage`), without copying them into an [`Image`] first.
pub fn encode_rgba_png_into(
    writer: impl Write,
    width: u32,
    height: u32,
    rgba: &[u8],
) -> Result<(), image::ImageError> {
    PngEncoder::new_with_quality(writer, PNG_COMPRESSION, PNG_FILTER).write_image(
        rgba,
        width,
        height,
        ExtendedColorType::Rgba8,
    )
}

/// Encodes the RGB8 pixels `rgb` (`width` x `height`, rows top first) as
/// the same RGBA8 PNG, alpha 255, into `writer`: the rows are widened a
/// band at a time while they stream into the encoder, so no RGBA copy of
/// the whole image is made (for compare's side-by-side at 8192x8192 one
/// such copy was over 1 GiB). The compression and filter settings are the
/// ones every other PNG shadelab writes uses (fast compression, Paeth).
pub fn encode_rgb_as_rgba_png_into(
    writer: impl Write,
    width: u32,
    height: u32,
    rgb: &[u8],
) -> Result<(), image::ImageError> {
    let io = |e: png::EncodingError| image::ImageError::IoError(std::io::Error::other(e));
    let row = width as usize * 3;
    if rgb.len() != row * height as usize {
        return Err(image::ImageError::Parameter(
            image::error::ParameterError::from_kind(
                image::error::ParameterErrorKind::DimensionMismatch,
            ),
        ));
    }
    let mut encoder = png::Encoder::new(writer, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Paeth);
    let mut writer = encoder.write_header().map_err(io)?;
    let mut stream = writer.stream_writer().map_err(io)?;
    const BAND_ROWS: usize = 64;
    let mut band = Vec::with_capacity(width as usize * 4 * BAND_ROWS);
    for rows in rgb.chunks(row.max(1) * BAND_ROWS) {
        band.clear();
        for p in rows.chunks_exact(3) {
            band.extend_from_slice(&[p[0], p[1], p[2], 255]);
        }
        stream
            .write_all(&band)
            .map_err(image::ImageError::IoError)?;
    }
    stream.finish().map_err(io)?;
    writer.finish().map_err(io)
}

/// Encodes `image` as an RGBA8 PNG in memory, exactly as a file is
/// encoded.
pub fn encode_png(image: &Image) -> Result<Vec<u8>, image::ImageError> {
    let mut bytes = Vec::new();
    encode_png_into(&mut bytes, image)?;
    Ok(bytes)
}

impl Image {
    /// The image as a PNG file's bytes (RGBA8), exactly as
    /// [`Image::write_png`] writes them. The values are stored as they are;
    /// an sRGB-encoded image is what a PNG viewer expects.
    pub fn encode_png(&self) -> Result<Vec<u8>, Error> {
        self.check_size()?;
        encode_png(self).map_err(|e| Error::InvalidImage(format!("cannot encode as PNG: {e}")))
    }
}
