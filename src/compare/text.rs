//! Text on images, in DejaVu Sans embedded in the binary (see
//! `assets/fonts/`), so labels look the same on every machine and no font
//! needs to be installed. Drawing goes through `plotters`, which also draws
//! the sweep plot with the same font.

use std::sync::OnceLock;

use plotters::backend::{BitMapBackend, DrawingBackend};
use plotters::style::{FontFamily, FontStyle, IntoFont, RGBColor, TextStyle};

use super::{CompareError, RgbImage};

/// DejaVu Sans, from Debian's fonts-dejavu-core (licence beside it).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name under which the font is registered with plotters: its
/// generic sans-serif, so plot code can name `FontFamily::SansSerif`.
pub const FAMILY: FontFamily<'static> = FontFamily::SansSerif;

/// Registers the embedded font with plotters once per process.
pub fn ensure_font() -> Result<(), CompareError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FAMILY.as_str(), FontStyle::Normal, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(CompareError::Draw {
            what: "text",
            message: "the embedded DejaVu Sans font did not load".into(),
        })
    }
}

fn style(size: f64, colour: [u8; 3]) -> TextStyle<'static> {
    (FAMILY, size)
        .into_font()
        .color(&RGBColor(colour[0], colour[1], colour[2]))
}

fn draw_error(e: impl std::fmt::Display) -> CompareError {
    CompareError::Draw {
        what: "text",
        message: e.to_string(),
    }
}

/// Width and height in pixels of `text` at `size` pixels.
pub fn measure(text: &str, size: f64) -> Result<(u32, u32), CompareError> {
    ensure_font()?;
    let mut buffer = [0u8; 3];
    let backend = BitMapBackend::with_buffer(&mut buffer, (1, 1));
    backend
        .estimate_text_size(text, &style(size, [0, 0, 0]))
        .map_err(draw_error)
}

/// Draws `text` with its top-left corner at `at`, `size` pixels high.
pub fn draw(
    image: &mut RgbImage,
    text: &str,
    at: (i32, i32),
    size: f64,
    colour: [u8; 3],
) -> Result<(), CompareError> {
    ensure_font()?;
    let (w, h) = image.dimensions();
    let mut backend = BitMapBackend::with_buffer(image.as_mut(), (w, h));
    backend
        .draw_text(text, &style(size, colour), at)
        .map_err(draw_error)?;
    backend.present().map_err(draw_error)
}

/// Draws `text` centred horizontally on `centre_x`, top at `top`.
pub fn draw_centred(
    image: &mut RgbImage,
    text: &str,
    centre_x: i32,
    top: i32,
    size: f64,
    colour: [u8; 3],
) -> Result<(), CompareError> {
    let (w, _) = measure(text, size)?;
    draw(image, text, (centre_x - w as i32 / 2, top), size, colour)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_drawn_inside_its_measured_box() {
        let mut image = RgbImage::new(120, 40);
        let (w, h) = measure("Gouraud", 20.0).unwrap();
        assert!(w > 40 && w < 110 && h > 10 && h < 30, "{w}x{h}");
        draw(&mut image, "Gouraud", (5, 5), 20.0, [255, 255, 255]).unwrap();
        let lit: Vec<(u32, u32)> = image
            .enumerate_pixels()
            .filter(|(_, _, p)| p[0] > 128)
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(lit.len() > 50, "some glyph pixels: {}", lit.len());
        // The backend places glyphs by their font box, a few pixels above
        // the ink's top for capitals: allow a quarter of the size around.
        let slack = 5;
        assert!(
            lit.iter()
                .all(|&(x, y)| x + 2 >= 5 && x <= 7 + w && y + slack >= 5 && y <= 5 + h + slack),
            "measured {w}x{h} at (5, 5)"
        );
    }
}
