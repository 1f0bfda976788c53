//! NVIDIA's FLIP perceptual error (through the `nv-flip` crate, which
//! builds FLIP's own C++): a per-pixel error in [0, 1] that weighs colour
//! and edge differences the way a viewer at a given distance sees them.

use image::Rgb;
use serde::Serialize;

use super::colour_map::{magma, ColourBar};
use super::difference::MASKED;
use super::metrics::Mask;
use super::{RgbImage, RgbaImage};

/// FLIP's default viewing condition: 0.7 m from a 0.7 m wide 4K monitor,
/// about 67 pixels per degree of visual angle.
pub const PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;

/// A FLIP error map: one value in [0, 1] per pixel, row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct FlipMap {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The errors.
    pub values: Vec<f32>,
}

/// Summary statistics of a FLIP map over the counted pixels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FlipStats {
    /// Mean error: the single number FLIP's authors recommend.
    pub mean: f64,
    /// Median (50th percentile).
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest error.
    pub max: f64,
}

/// The FLIP error of `test` against `reference` (same size; alpha is
/// ignored, colours are taken as sRGB-encoded, as FLIP expects of
/// low-dynamic-range images).
pub fn flip(reference: &RgbaImage, test: &RgbaImage) -> FlipMap {
    let rgb = |image: &RgbaImage| {
        let data: Vec<u8> = image.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect();
        nv_flip::FlipImageRgb8::with_data(image.width(), image.height(), &data)
    };
    let map = nv_flip::flip(rgb(reference), rgb(test), PIXELS_PER_DEGREE);
    FlipMap {
        width: reference.width(),
        height: reference.height(),
        values: map.to_vec(),
    }
}

impl FlipMap {
    /// Mean and percentiles over the pixels `mask` counts (nearest rank);
    /// all zero when it counts none.
    pub fn stats(&self, mask: &Mask) -> FlipStats {
        let mut values: Vec<f32> = self
            .values
            .iter()
            .enumerate()
            .filter(|(i, _)| mask.counts_index(*i))
            .map(|(_, &v)| v)
            .collect();
        if values.is_empty() {
            return FlipStats {
                mean: 0.0,
                median: 0.0,
                p95: 0.0,
                p99: 0.0,
                max: 0.0,
            };
        }
        values.sort_by(f32::total_cmp);
        let rank = |p: f64| {
            let i = ((p * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1;
            f64::from(values[i])
        };
        let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / values.len() as f64;
        FlipStats {
            mean,
            median: rank(0.5),
            p95: rank(0.95),
            p99: rank(0.99),
            max: f64::from(values[values.len() - 1]),
        }
    }

    /// The map through magma, masked pixels grey.
    pub fn to_image(&self, mask: &Mask) -> RgbImage {
        RgbImage::from_fn(self.width, self.height, |x, y| {
            let i = (y * self.width + x) as usize;
            Rgb(if mask.counts_index(i) {
                magma(f64::from(self.values[i]))
            } else {
                MASKED
            })
        })
    }

    /// The colour bar of [`FlipMap::to_image`].
    pub fn colour_bar() -> ColourBar {
        ColourBar {
            title: "FLIP error (0 = no visible difference, 1 = largest)".into(),
            map: magma,
            ticks: (0..=4)
                .map(|k| (f64::from(k) / 4.0, format!("{:.2}", f64::from(k) / 4.0)))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_have_zero_flip_and_a_changed_patch_does_not() {
        let a = RgbaImage::from_pixel(32, 32, image::Rgba([90, 90, 90, 255]));
        let map = flip(&a, &a);
        assert!(map.values.iter().all(|&v| v == 0.0));
        let mut b = a.clone();
        for y in 12..20 {
            for x in 12..20 {
                b.put_pixel(x, y, image::Rgba([250, 250, 250, 255]));
            }
        }
        let map = flip(&a, &b);
        let stats = map.stats(&Mask::all(32, 32));
        assert!(stats.max > 0.5, "{stats:?}");
        assert!(stats.mean > 0.0 && stats.mean < stats.max);
        assert!(stats.median <= stats.p95 && stats.p95 <= stats.p99);
        // The far corner does not see the patch.
        assert!(map.values[0] < 0.05, "{}", map.values[0]);
    }
}
