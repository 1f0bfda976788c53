//! Close-ups: a rectangle of every image enlarged by nearest neighbour (so
//! each pixel stays a visible square, like the notes' close-up of a face),
//! and the finder of the rectangle where two images differ most.

use std::fmt;
use std::str::FromStr;

use serde::Serialize;

use super::metrics::Mask;
use super::{ImagingError, RgbaImage};

/// A rectangle of pixels: left, top, width, height.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Rect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width (> 0).
    pub w: u32,
    /// Height (> 0).
    pub h: u32,
}

impl fmt::Display for Rect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{},{}", self.x, self.y, self.w, self.h)
    }
}

impl FromStr for Rect {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Result<Vec<u32>, _> = s.split(',').map(|p| p.trim().parse::<u32>()).collect();
        match parts.as_deref() {
            Ok(&[x, y, w, h]) if w > 0 && h > 0 => Ok(Rect { x, y, w, h }),
            _ => Err(format!(
                "expected X,Y,W,H in whole pixels with W and H above 0, got '{s}'"
            )),
        }
    }
}

impl Rect {
    /// Whether the rectangle lies inside a `width` x `height` image.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        u64::from(self.x) + u64::from(self.w) <= u64::from(width)
            && u64::from(self.y) + u64::from(self.h) <= u64::from(height)
    }
}

/// The largest zoom factor accepted: beyond it a crop of a large image
/// becomes gigabytes.
pub const MAX_ZOOM: u32 = 64;

/// `rect` of `image`, each pixel enlarged to `zoom` x `zoom`.
pub fn crop_zoom(image: &RgbaImage, rect: Rect, zoom: u32) -> Result<RgbaImage, ImagingError> {
    if !rect.fits(image.width(), image.height()) {
        return Err(ImagingError::CropOutside {
            rect,
            width: image.width(),
            height: image.height(),
        });
    }
    let zoom = zoom.clamp(1, MAX_ZOOM);
    Ok(RgbaImage::from_fn(rect.w * zoom, rect.h * zoom, |x, y| {
        *image.get_pixel(rect.x + x / zoom, rect.y + y / zoom)
    }))
}

/// The `w` x `h` rectangle (clamped to the image) whose summed pixel
/// difference between `a` and `b` is largest, over counted pixels; the
/// first such rectangle row by row when several tie. Every position is
/// tried in constant time each, from column sums over `h` rows that slide
/// down one row at a time: memory for one row of sums, where a summed-area
/// table of the whole image took 8 bytes a pixel (512 MiB at 8192x8192).
pub fn largest_difference(a: &RgbaImage, b: &RgbaImage, mask: &Mask, w: u32, h: u32) -> Rect {
    let (width, height) = a.dimensions();
    let (w, h) = (w.clamp(1, width.max(1)), h.clamp(1, height.max(1)));
    let (cols, win) = (width as usize, w as usize);
    // The counted difference of pixel (x, y); 0 outside the images.
    let difference = |x: usize, y: usize| -> u64 {
        let i = y * cols + x;
        if y >= height as usize || !mask.counts_index(i) {
            return 0;
        }
        let (p, q) = (a.as_raw(), b.as_raw());
        let d = (0..3)
            .map(|c| p[4 * i + c].abs_diff(q[4 * i + c]))
            .max()
            .unwrap_or(0);
        u64::from(d)
    };
    // column[x]: the sum over rows y..y + h of column x.
    let mut column: Vec<u64> = (0..cols)
        .map(|x| (0..h as usize).map(|y| difference(x, y)).sum())
        .collect();
    let mut best = (0u64, 0u32, 0u32);
    for y in 0..=(height - h) {
        let mut sum: u64 = column[..win].iter().sum();
        for x in 0..=(width - w) as usize {
            if x > 0 {
                sum = sum + column[x + win - 1] - column[x - 1];
            }
            if sum > best.0 {
                best = (sum, x as u32, y);
            }
        }
        if y < height - h {
            let (top, bottom) = (y as usize, (y + h) as usize);
            for (x, c) in column.iter_mut().enumerate() {
                *c = *c + difference(x, bottom) - difference(x, top);
            }
        }
    }
    Rect {
        x: best.1,
        y: best.2,
        w,
        h,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    #[test]
    fn rectangles_parse_and_refuse_nonsense() {
        assert_eq!(
            "1,2,3,4".parse::<Rect>(),
            Ok(Rect {
                x: 1,
                y: 2,
                w: 3,
                h: 4
            })
        );
        for bad in ["1,2,3", "1,2,0,4", "a,b,c,d", "-1,0,2,2"] {
            assert!(bad.parse::<Rect>().is_err(), "{bad}");
        }
    }

    #[test]
    fn zoom_repeats_each_pixel_and_outside_crops_are_refused() {
        let mut image = RgbaImage::from_pixel(4, 4, Rgba([0, 0, 0, 255]));
        image.put_pixel(2, 1, Rgba([255, 0, 0, 255]));
        let rect = Rect {
            x: 2,
            y: 1,
            w: 2,
            h: 2,
        };
        let zoomed = crop_zoom(&image, rect, 3).unwrap();
        assert_eq!(zoomed.dimensions(), (6, 6));
        assert_eq!(zoomed.get_pixel(2, 2).0, [255, 0, 0, 255]);
        assert_eq!(zoomed.get_pixel(3, 2).0, [0, 0, 0, 255]);
        let outside = Rect {
            x: 3,
            y: 3,
            w: 2,
            h: 1,
        };
        let error = crop_zoom(&image, outside, 2).unwrap_err();
        assert!(error.to_string().contains("3,3,2,1"), "{error}");
    }

    #[test]
    fn the_finder_lands_on_the_differing_block() {
        let a = RgbaImage::from_pixel(40, 30, Rgba([0, 0, 0, 255]));
        let mut b = a.clone();
        for y in 20..24 {
            for x in 30..34 {
                b.put_pixel(x, y, Rgba([0, 50, 0, 255]));
            }
        }
        let rect = largest_difference(&a, &b, &Mask::all(40, 30), 4, 4);
        assert_eq!(
            rect,
            Rect {
                x: 30,
                y: 20,
                w: 4,
                h: 4
            }
        );
        // A window larger than the image is clamped to it.
        let whole = largest_difference(&a, &b, &Mask::all(40, 30), 100, 100);
        assert_eq!(
            whole,
            Rect {
                x: 0,
                y: 0,
                w: 40,
                h: 30
            }
        );
    }
}
