//! Labelled composites: images side by side (or stacked) with their names
//! drawn above them, and maps with their colour bar drawn below.

use image::{Rgb, RgbaImage};

use super::colour_map::ColourBar;
use super::{text, ImagingError, RgbImage};

/// The colour behind and between panels: darker than any default
/// background, so each panel's edge shows.
pub const BACKDROP: [u8; 3] = [24, 24, 28];
const LABEL: [u8; 3] = [235, 235, 235];
const PAD: u32 = 12;

/// How panels are arranged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Left to right.
    Row,
    /// Top to bottom (for wide images such as the Mach-band strips).
    Column,
}

/// One labelled image of a composite.
#[derive(Clone, Copy, Debug)]
pub struct Panel<'a> {
    /// Drawn above the image.
    pub label: &'a str,
    /// The image; alpha is blended over [`BACKDROP`].
    pub image: &'a RgbaImage,
}

/// `image` blended over [`BACKDROP`] by its alpha.
pub fn over_backdrop(image: &RgbaImage) -> RgbImage {
    let mut out = RgbImage::new(image.width(), image.height());
    for (p, o) in image.chunks_exact(4).zip(out.chunks_exact_mut(3)) {
        let a = u32::from(p[3]);
        for c in 0..3 {
            // round((p a + B (255 - a)) / 255) in integers: the exact
            // quotient is never halfway (its numerator is an integer), so
            // this is the rounding of the real blend.
            let blended = u32::from(p[c]) * a + u32::from(BACKDROP[c]) * (255 - a);
            o[c] = ((blended + 127) / 255) as u8;
        }
    }
    out
}

/// An opaque RGBA copy of an RGB image (to use a map as a panel).
pub fn opaque(image: &RgbImage) -> RgbaImage {
    RgbaImage::from_raw(image.width(), image.height(), opaque_pixels(image))
        .unwrap_or_else(|| RgbaImage::new(image.width(), image.height()))
}

/// The RGBA8 bytes of an RGB image, alpha 255: one pass over the rows
/// (an iterator of 4-byte arrays was a fifth of a compare run at 4200x4200).
pub fn opaque_pixels(image: &RgbImage) -> Vec<u8> {
    let mut pixels = vec![255u8; image.width() as usize * image.height() as usize * 4];
    for (p, o) in image.chunks_exact(3).zip(pixels.chunks_exact_mut(4)) {
        o[..3].copy_from_slice(p);
    }
    pixels
}

/// The smallest size labels shrink to so that they fit their panels.
const MIN_LABEL_SIZE: f64 = 9.0;
/// Pixels a label keeps clear of its panel's width (half on each side).
const LABEL_MARGIN: u32 = 4;

/// Label size in pixels for panels of the given size: readable on a
/// projector at any size from 128 to 1024 pixels.
fn label_size(panel_width: u32) -> f64 {
    (f64::from(panel_width) / 14.0).clamp(14.0, 28.0)
}

fn blit(target: &mut RgbImage, source: &RgbImage, left: u32, top: u32) {
    for (x, y, p) in source.enumerate_pixels() {
        if left + x < target.width() && top + y < target.height() {
            target.put_pixel(left + x, top + y, *p);
        }
    }
}

/// The panels arranged in a row or column, each with its label above it,
/// and an optional title above everything.
pub fn arrange(
    panels: &[Panel<'_>],
    layout: Layout,
    title: Option<&str>,
) -> Result<RgbImage, ImagingError> {
    let widest = panels.iter().map(|p| p.image.width()).max().unwrap_or(1);
    let tallest = panels.iter().map(|p| p.image.height()).max().unwrap_or(1);
    let mut size = label_size(match layout {
        Layout::Row => widest,
        Layout::Column => widest.min(480),
    });
    // A label wider than its panel would run into its neighbour's: all the
    // labels of a figure shrink together until the widest fits (one size
    // reads better than a mix), down to a size still legible.
    for panel in panels {
        let (w, _) = text::measure(panel.label, size)?;
        let room = panel.image.width().saturating_sub(LABEL_MARGIN).max(1);
        if w > room {
            size = (size * f64::from(room) / f64::from(w)).max(MIN_LABEL_SIZE);
        }
    }
    let label_height = (size * 1.5).ceil() as u32;
    let width = match layout {
        Layout::Row => PAD + panels.iter().map(|p| p.image.width() + PAD).sum::<u32>(),
        Layout::Column => PAD + widest + PAD,
    };
    // The title, too, shrinks to the figure's width rather than be cut off
    // at both sides.
    let mut title_size = size * 1.15;
    if let Some(title) = title {
        let (w, _) = text::measure(title, title_size)?;
        let room = width.saturating_sub(2 * PAD).max(1);
        if w > room {
            title_size = (title_size * f64::from(room) / f64::from(w)).max(MIN_LABEL_SIZE);
        }
    }
    let title_height = if title.is_some() {
        (title_size * 1.6).ceil() as u32
    } else {
        0
    };
    let height = match layout {
        Layout::Row => PAD + title_height + label_height + tallest + PAD,
        Layout::Column => {
            PAD + title_height
                + panels
                    .iter()
                    .map(|p| label_height + p.image.height() + PAD)
                    .sum::<u32>()
        }
    };
    let mut out = RgbImage::from_pixel(width, height, Rgb(BACKDROP));
    if let Some(title) = title {
        text::draw_centred(
            &mut out,
            title,
            width as i32 / 2,
            PAD as i32,
            title_size,
            LABEL,
        )?;
    }
    let (mut left, mut top) = (PAD, PAD + title_height);
    for panel in panels {
        let image = over_backdrop(panel.image);
        let centre = left + image.width() / 2;
        text::draw_centred(
            &mut out,
            panel.label,
            centre as i32,
            top as i32 + (size * 0.15) as i32,
            size,
            LABEL,
        )?;
        blit(&mut out, &image, left, top + label_height);
        match layout {
            Layout::Row => left += image.width() + PAD,
            Layout::Column => top += label_height + image.height() + PAD,
        }
    }
    Ok(out)
}

/// `map` with its colour bar, tick labels and title below it.
pub fn with_colour_bar(map: &RgbImage, bar: &ColourBar) -> Result<RgbImage, ImagingError> {
    // The bar needs room for its ten tick labels whatever the map's size.
    let bar_width = map.width().max(420);
    let width = bar_width + 2 * PAD;
    let tick_size = 13.0;
    let title_size = 14.0;
    let bar_height = 16;
    let height = PAD + map.height() + PAD + 20 + bar_height + 4 + 18 + PAD;
    let mut out = RgbImage::from_pixel(width, height, Rgb(BACKDROP));
    blit(&mut out, map, PAD + (bar_width - map.width()) / 2, PAD);
    let mut y = PAD + map.height() + PAD;
    text::draw(
        &mut out,
        &bar.title,
        (PAD as i32, y as i32),
        title_size,
        LABEL,
    )?;
    y += 20;
    for x in 0..bar_width {
        let colour = (bar.map)(f64::from(x) / f64::from(bar_width - 1));
        for dy in 0..bar_height {
            out.put_pixel(PAD + x, y + dy, Rgb(colour));
        }
    }
    y += bar_height;
    for (position, label) in &bar.ticks {
        let x = PAD + (position * f64::from(bar_width - 1)).round() as u32;
        for dy in 0..4 {
            out.put_pixel(x.min(width - 1), y + dy, Rgb(LABEL));
        }
        let (w, _) = text::measure(label, tick_size)?;
        // Keep the first and last labels inside the image.
        let left = (x as i32 - w as i32 / 2).clamp(2, (width - w - 2) as i32);
        text::draw(&mut out, label, (left, (y + 5) as i32), tick_size, LABEL)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_labels_shrink_to_stay_over_their_own_panel() {
        let side = 90;
        let grey = RgbaImage::from_pixel(side, 40, image::Rgba([90, 90, 90, 255]));
        let labels = ["separate: gouraud", "untextured: gouraud", "a"];
        // At the size panels this wide get, the first two overrun them by
        // more than the padding between panels.
        let size = label_size(side);
        for label in &labels[..2] {
            let (w, _) = text::measure(label, size).unwrap();
            assert!(w > side + PAD, "{label}: {w} px at {size}");
        }
        let panels: Vec<Panel<'_>> = labels
            .iter()
            .map(|label| Panel {
                label,
                image: &grey,
            })
            .collect();
        let out = arrange(&panels, Layout::Row, None).unwrap();
        // Text is light on the dark backdrop; the padding between panels,
        // in the label row, must hold none of it.
        let label_rows = 0..(out.height() - PAD - 40);
        for gap in 0..=labels.len() as u32 {
            let x0 = gap * (side + PAD);
            for x in x0..x0 + PAD {
                for y in label_rows.clone() {
                    assert!(
                        out.get_pixel(x, y).0[1] < 120,
                        "label text in the gap at ({x}, {y})"
                    );
                }
            }
        }
        // A title longer than the figure is wide stays inside it.
        let titled = arrange(&panels[2..], Layout::Row, Some(labels[1])).unwrap();
        for y in 0..titled.height() {
            for x in (0..PAD / 2).chain(titled.width() - PAD / 2..titled.width()) {
                assert!(
                    titled.get_pixel(x, y).0[1] < 120,
                    "title text at the edge ({x}, {y})"
                );
            }
        }
        // And the labels are still drawn.
        let lit = (0..out.width())
            .flat_map(|x| label_rows.clone().map(move |y| (x, y)))
            .filter(|&(x, y)| out.get_pixel(x, y).0[1] > 150)
            .count();
        assert!(lit > 50, "{lit}");
    }

    #[test]
    fn a_row_places_panels_left_to_right_below_their_labels() {
        let red = RgbaImage::from_pixel(40, 30, image::Rgba([255, 0, 0, 255]));
        let blue = RgbaImage::from_pixel(40, 30, image::Rgba([0, 0, 255, 255]));
        let panels = [
            Panel {
                label: "a",
                image: &red,
            },
            Panel {
                label: "b",
                image: &blue,
            },
        ];
        let out = arrange(&panels, Layout::Row, None).unwrap();
        assert_eq!(out.width(), PAD + 40 + PAD + 40 + PAD);
        let bottom = out.height() - PAD - 1;
        assert_eq!(out.get_pixel(PAD + 20, bottom).0, [255, 0, 0]);
        assert_eq!(out.get_pixel(2 * PAD + 60, bottom).0, [0, 0, 255]);
        // The label row holds drawn text (some light pixels above the panel).
        let label_lit = (0..out.width())
            .flat_map(|x| (0..bottom - 30).map(move |y| (x, y)))
            .filter(|&(x, y)| out.get_pixel(x, y).0[1] > 150)
            .count();
        assert!(label_lit > 5, "{label_lit}");
    }

    #[test]
    fn transparent_pixels_show_the_backdrop() {
        let clear = RgbaImage::new(2, 2);
        assert_eq!(over_backdrop(&clear).get_pixel(0, 0).0, BACKDROP);
    }
}
