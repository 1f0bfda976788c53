//! Pixel-difference metrics between two RGBA8 images of the same size.
//!
//! Every metric looks at the colour channels R, G and B in 8-bit levels;
//! alpha is not compared (FLIP ignores it too, and a render's alpha is the
//! material's, not something a viewer sees). A pixel's difference is its
//! largest channel difference. A [`Mask`] leaves pixels out of every
//! average and percentage, e.g. the background that both images share.

use serde::Serialize;

use super::RgbaImage;

/// The thresholds, in 8-bit levels, of [`Metrics::over`]: the share of
/// pixels whose difference exceeds 1, 2, 4 and 8 levels.
pub const THRESHOLDS: [u8; 4] = [1, 2, 4, 8];

/// Which pixels a comparison counts.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mask {
    width: u32,
    height: u32,
    counted: Vec<bool>,
}

impl Mask {
    /// Counts every pixel.
    pub fn all(width: u32, height: u32) -> Self {
        Mask {
            width,
            height,
            counted: vec![true; width as usize * height as usize],
        }
    }

    /// Leaves out the pixels that are exactly `background` (RGBA) in both
    /// images: what neither image drew on.
    pub fn without_background(a: &RgbaImage, b: &RgbaImage, background: [u8; 4]) -> Self {
        let counted = a
            .pixels()
            .zip(b.pixels())
            .map(|(p, q)| !(p.0 == background && q.0 == background))
            .collect();
        Mask {
            width: a.width(),
            height: a.height(),
            counted,
        }
    }

    /// Whether pixel (x, y) is counted.
    pub fn counts(&self, x: u32, y: u32) -> bool {
        self.counted[y as usize * self.width as usize + x as usize]
    }

    /// Whether the pixel at row-major index `i` is counted.
    pub fn counts_index(&self, i: usize) -> bool {
        self.counted[i]
    }

    /// How many pixels are counted.
    pub fn counted(&self) -> usize {
        self.counted.iter().filter(|&&c| c).count()
    }

    /// Width and height.
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The part of the mask inside the `w` x `h` rectangle at (`x`, `y`),
    /// which must lie inside it.
    pub fn crop(&self, x: u32, y: u32, w: u32, h: u32) -> Mask {
        let counted = (y..y + h)
            .flat_map(|row| {
                let start = row as usize * self.width as usize + x as usize;
                self.counted[start..start + w as usize].iter().copied()
            })
            .collect();
        Mask {
            width: w,
            height: h,
            counted,
        }
    }
}

/// The share of counted pixels over one threshold.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Over {
    /// The threshold in 8-bit levels.
    pub levels: u8,
    /// Pixels whose difference exceeds it.
    pub pixels: usize,
    /// The same as a percentage of the counted pixels.
    pub percent: f64,
}

/// The pixel-difference metrics of one pair of images.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Pixels counted (not masked out).
    pub counted_pixels: usize,
    /// Pixels masked out.
    pub masked_pixels: usize,
    /// The largest channel difference in 8-bit levels, over counted pixels.
    pub max_difference: u8,
    /// The first pixel (row by row) where it occurs; `None` when the
    /// images are identical over the counted pixels.
    pub max_at: Option<(u32, u32)>,
    /// Mean absolute channel difference in levels.
    pub mean_absolute_error: f64,
    /// Root mean square channel difference in levels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio, 20 log10(255 / RMSE) in dB; `None` when
    /// the RMSE is zero (infinite PSNR).
    pub psnr_db: Option<f64>,
    /// Share of pixels over each of [`THRESHOLDS`].
    pub over: Vec<Over>,
}

impl Metrics {
    /// Pixels whose difference exceeds `levels` (any threshold, not only
    /// those of [`THRESHOLDS`]), as a percentage of the counted pixels.
    pub fn percent_over(a: &RgbaImage, b: &RgbaImage, mask: &Mask, levels: f64) -> f64 {
        let (count, total) = pixel_differences(a, b)
            .enumerate()
            .filter(|(i, _)| mask.counts_index(*i))
            .fold((0usize, 0usize), |(c, t), (_, d)| {
                (c + usize::from(f64::from(d) > levels), t + 1)
            });
        percent(count, total)
    }
}

/// The largest channel difference of each pixel, row by row.
pub fn pixel_differences<'a>(a: &'a RgbaImage, b: &'a RgbaImage) -> impl Iterator<Item = u8> + 'a {
    a.pixels()
        .zip(b.pixels())
        .map(|(p, q)| (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0))
}

fn percent(count: usize, total: usize) -> f64 {
    if total == 0 {
        0.0
    } else {
        100.0 * count as f64 / total as f64
    }
}

/// Measures `a` against `b` over the pixels `mask` counts. The images and
/// the mask must have the same size (see [`super::same_size`]).
pub fn measure(a: &RgbaImage, b: &RgbaImage, mask: &Mask) -> Metrics {
    assert_eq!(a.dimensions(), b.dimensions(), "callers check sizes first");
    assert_eq!(
        a.dimensions(),
        mask.dimensions(),
        "the mask fits the images"
    );
    let width = a.width();
    let mut max_difference = 0u8;
    let mut max_at = None;
    let mut sum = 0u64;
    let mut sum_squares = 0u64;
    let mut counted = 0usize;
    let mut over = [0usize; THRESHOLDS.len()];
    for (i, (p, q)) in a.pixels().zip(b.pixels()).enumerate() {
        if !mask.counts_index(i) {
            continue;
        }
        counted += 1;
        let mut pixel_max = 0u8;
        for c in 0..3 {
            let d = p[c].abs_diff(q[c]);
            pixel_max = pixel_max.max(d);
            sum += u64::from(d);
            sum_squares += u64::from(d) * u64::from(d);
        }
        if pixel_max > max_difference {
            max_difference = pixel_max;
            max_at = Some((i as u32 % width, i as u32 / width));
        }
        for (count, &t) in over.iter_mut().zip(&THRESHOLDS) {
            *count += usize::from(pixel_max > t);
        }
    }
    let samples = (counted * 3).max(1) as f64;
    let mean_absolute_error = sum as f64 / samples;
    let rmse = (sum_squares as f64 / samples).sqrt();
    let psnr_db = (rmse > 0.0).then(|| 20.0 * (255.0 / rmse).log10());
    Metrics {
        width,
        height: a.height(),
        counted_pixels: counted,
        masked_pixels: (width * a.height()) as usize - counted,
        max_difference,
        max_at,
        mean_absolute_error,
        rmse,
        psnr_db,
        over: over
            .iter()
            .zip(THRESHOLDS)
            .map(|(&pixels, levels)| Over {
                levels,
                pixels,
                percent: percent(pixels, counted),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    fn image(width: u32, height: u32, pixels: &[[u8; 4]]) -> RgbaImage {
        RgbaImage::from_fn(width, height, |x, y| Rgba(pixels[(y * width + x) as usize]))
    }

    #[test]
    fn identical_images_have_no_error_and_infinite_psnr() {
        let a = image(2, 1, &[[10, 20, 30, 255], [1, 2, 3, 255]]);
        let m = measure(&a, &a, &Mask::all(2, 1));
        assert_eq!(m.max_difference, 0);
        assert_eq!(m.max_at, None);
        assert_eq!(m.rmse, 0.0);
        assert_eq!(m.psnr_db, None);
        assert!(m.over.iter().all(|o| o.pixels == 0));
    }

    #[test]
    fn rmse_psnr_mean_and_max_match_hand_computed_values() {
        // Differences per channel: pixel 0: (3, 0, 4); pixel 1: (0, 0, 0);
        // pixel 2: (0, 9, 0); pixel 3: (1, 1, 1). Alpha differs but is ignored.
        let a = image(
            2,
            2,
            &[
                [10, 10, 10, 255],
                [50, 50, 50, 255],
                [0, 0, 0, 0],
                [7, 7, 7, 255],
            ],
        );
        let b = image(
            2,
            2,
            &[
                [13, 10, 6, 255],
                [50, 50, 50, 255],
                [0, 9, 0, 255],
                [8, 6, 8, 255],
            ],
        );
        let m = measure(&a, &b, &Mask::all(2, 2));
        // 12 samples: sum 3+4+9+1+1+1 = 19; squares 9+16+81+1+1+1 = 109.
        assert!((m.mean_absolute_error - 19.0 / 12.0).abs() < 1e-12);
        assert!((m.rmse - (109.0f64 / 12.0).sqrt()).abs() < 1e-12);
        let psnr = 20.0 * (255.0 / (109.0f64 / 12.0).sqrt()).log10();
        assert!((m.psnr_db.unwrap() - psnr).abs() < 1e-9);
        assert_eq!(m.max_difference, 9);
        assert_eq!(m.max_at, Some((0, 1)));
        // Pixel differences 4, 0, 9, 1: over 1 -> two pixels (4, 9); over 2
        // -> two; over 4 -> one (9); over 8 -> one.
        let counts: Vec<_> = m.over.iter().map(|o| (o.levels, o.pixels)).collect();
        assert_eq!(counts, vec![(1, 2), (2, 2), (4, 1), (8, 1)]);
        assert_eq!(m.over[0].percent, 50.0);
        assert_eq!(m.over[3].percent, 25.0);
    }

    #[test]
    fn the_first_pixel_with_the_largest_difference_is_reported() {
        let a = image(3, 1, &[[0, 0, 0, 255]; 3]);
        let b = image(3, 1, &[[0, 0, 0, 255], [5, 0, 0, 255], [0, 5, 0, 255]]);
        assert_eq!(measure(&a, &b, &Mask::all(3, 1)).max_at, Some((1, 0)));
    }

    #[test]
    fn the_background_mask_leaves_shared_background_out_of_averages() {
        let bg = [0, 0, 0, 255];
        // Two background pixels in both, one in only one image, one object pixel.
        let a = image(4, 1, &[bg, bg, bg, [100, 100, 100, 255]]);
        let b = image(4, 1, &[bg, bg, [2, 2, 2, 255], [100, 100, 104, 255]]);
        let mask = Mask::without_background(&a, &b, bg);
        assert_eq!(mask.counted(), 2);
        let m = measure(&a, &b, &mask);
        assert_eq!((m.counted_pixels, m.masked_pixels), (2, 2));
        // Samples: (2,2,2) and (0,0,4): mean 10/6.
        assert!((m.mean_absolute_error - 10.0 / 6.0).abs() < 1e-12);
        // Over 1: both counted pixels (2 and 4): 100 %; unmasked it would be 50 %.
        assert_eq!(m.over[0].percent, 100.0);
        assert_eq!(measure(&a, &b, &Mask::all(4, 1)).over[0].percent, 50.0);
        assert_eq!(Metrics::percent_over(&a, &b, &mask, 3.0), 50.0);
    }

    #[test]
    fn a_mask_that_counts_nothing_gives_zeros_not_nan() {
        let bg = [9, 9, 9, 255];
        let a = image(1, 1, &[bg]);
        let m = measure(&a, &a, &Mask::without_background(&a, &a, bg));
        assert_eq!(m.counted_pixels, 0);
        assert_eq!(m.rmse, 0.0);
        assert_eq!(m.over[0].percent, 0.0);
    }
}
