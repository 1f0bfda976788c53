//! The absolute-difference map: each pixel's largest channel difference
//! through a colour map, on a scale that makes one-level differences
//! visible.

use std::fmt;
use std::str::FromStr;

use super::colour_map::{heat, ColourBar};
use super::metrics::{pixel_differences, Mask};
use super::{RgbImage, RgbaImage};

/// The colour of masked-out (background) pixels: a neutral grey that no
/// difference maps to, so "not compared" is not read as "equal".
pub const MASKED: [u8; 3] = [52, 52, 58];

/// How a difference in 8-bit levels maps onto the colour map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiffScale {
    /// log(1 + d) / log(256): one level is already an eighth of the way up
    /// and nothing saturates before 255.
    Log,
    /// d / N, saturating at N levels.
    Linear(u8),
}

impl DiffScale {
    /// Where difference `d` lies on the colour map, in [0, 1].
    pub fn position(self, d: u8) -> f64 {
        match self {
            DiffScale::Log => (1.0 + f64::from(d)).ln() / 256f64.ln(),
            DiffScale::Linear(n) => (f64::from(d) / f64::from(n)).min(1.0),
        }
    }

    /// The colour bar that states this scale.
    pub fn colour_bar(self) -> ColourBar {
        let (title, ticks) = match self {
            DiffScale::Log => (
                "largest channel difference, 8-bit levels (log scale)".to_string(),
                [0u8, 1, 2, 4, 8, 16, 32, 64, 128, 255]
                    .iter()
                    .map(|&d| (self.position(d), d.to_string()))
                    .collect(),
            ),
            DiffScale::Linear(n) => (
                format!("largest channel difference, 8-bit levels (linear, saturates at {n})"),
                (0..=4)
                    .map(|k| {
                        let d = (f64::from(n) * f64::from(k) / 4.0).round();
                        let label = if k == 4 {
                            format!("\u{2265}{n}")
                        } else {
                            format!("{d}")
                        };
                        (f64::from(k) / 4.0, label)
                    })
                    .collect(),
            ),
        };
        ColourBar {
            title,
            map: heat,
            ticks,
        }
    }
}

impl fmt::Display for DiffScale {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DiffScale::Log => f.write_str("log"),
            DiffScale::Linear(n) => write!(f, "{n}"),
        }
    }
}

impl FromStr for DiffScale {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.eq_ignore_ascii_case("log") {
            return Ok(DiffScale::Log);
        }
        match s.parse::<u8>() {
            Ok(n) if n > 0 => Ok(DiffScale::Linear(n)),
            _ => Err(format!(
                "expected 'log' or a whole number of levels from 1 to 255, got '{s}'"
            )),
        }
    }
}

/// The difference map of `a` and `b` (same size): masked pixels grey,
/// the rest through [`heat`] on `scale`.
pub fn difference_map(a: &RgbaImage, b: &RgbaImage, mask: &Mask, scale: DiffScale) -> RgbImage {
    // A difference is one of 256 levels: each level's colour is worked out
    // once, not once per pixel (at 4200x4200 the colour map's logarithm
    // and interpolation per pixel were a fifth of a compare run).
    let colours: Vec<[u8; 3]> = (0..=255u8).map(|d| heat(scale.position(d))).collect();
    let mut map = RgbImage::new(a.width(), a.height());
    for (i, (d, out)) in pixel_differences(a, b)
        .zip(map.chunks_exact_mut(3))
        .enumerate()
    {
        let colour = if mask.counts_index(i) {
            colours[usize::from(d)]
        } else {
            MASKED
        };
        out.copy_from_slice(&colour);
    }
    map
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_parse_and_place_differences() {
        assert_eq!("log".parse::<DiffScale>(), Ok(DiffScale::Log));
        assert_eq!("16".parse::<DiffScale>(), Ok(DiffScale::Linear(16)));
        assert!("0".parse::<DiffScale>().is_err());
        assert!("300".parse::<DiffScale>().is_err());
        assert_eq!(DiffScale::Log.position(0), 0.0);
        assert!((DiffScale::Log.position(255) - 1.0).abs() < 1e-12);
        assert!(DiffScale::Log.position(1) > 0.12);
        assert_eq!(DiffScale::Linear(16).position(8), 0.5);
        assert_eq!(DiffScale::Linear(16).position(200), 1.0);
    }

    #[test]
    fn equal_pixels_are_black_masked_ones_grey() {
        let a = RgbaImage::from_pixel(3, 1, image::Rgba([10, 10, 10, 255]));
        let mut b = a.clone();
        b.put_pixel(1, 0, image::Rgba([10, 60, 10, 255]));
        let mut mask = Mask::all(3, 1);
        let map = difference_map(&a, &b, &mask, DiffScale::Log);
        assert_eq!(map.get_pixel(0, 0).0, [0, 0, 0]);
        assert_ne!(map.get_pixel(1, 0).0, [0, 0, 0]);
        mask = Mask::without_background(&a, &b, [10, 10, 10, 255]);
        let map = difference_map(&a, &b, &mask, DiffScale::Log);
        assert_eq!(map.get_pixel(0, 0).0, MASKED);
    }
}
