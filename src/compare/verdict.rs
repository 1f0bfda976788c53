//! Pass, warn or fail: idiff-style thresholds for using `shadelab diff` in
//! CI. A pixel "exceeds" a threshold when its largest channel difference is
//! strictly above it (in 8-bit levels).

use super::metrics::{Mask, Metrics};
use super::RgbaImage;

/// The thresholds, as `idiff` names them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// A pixel differing by more than this counts toward failure.
    pub fail: f64,
    /// Fail when more than this percentage of pixels exceed `fail`.
    pub fail_percent: f64,
    /// Fail when any pixel differs by more than this, whatever the share.
    pub hard_fail: Option<f64>,
    /// A pixel differing by more than this counts toward a warning.
    pub warn: f64,
    /// Warn when more than this percentage of pixels exceed `warn`.
    pub warn_percent: f64,
}

impl Default for Thresholds {
    /// Any difference at all fails (idiff's default).
    fn default() -> Self {
        Thresholds {
            fail: 0.0,
            fail_percent: 0.0,
            hard_fail: None,
            warn: 0.0,
            warn_percent: 0.0,
        }
    }
}

/// The outcome of a thresholded comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Within every threshold.
    Pass,
    /// Over the warning thresholds only.
    Warn,
    /// Over a failure threshold.
    Fail,
}

/// Judges `a` against `b` (with their `metrics` over `mask`).
pub fn judge(
    a: &RgbaImage,
    b: &RgbaImage,
    mask: &Mask,
    metrics: &Metrics,
    t: &Thresholds,
) -> Verdict {
    let max = f64::from(metrics.max_difference);
    if t.hard_fail.is_some_and(|h| max > h) {
        return Verdict::Fail;
    }
    if Metrics::percent_over(a, b, mask, t.fail) > t.fail_percent {
        return Verdict::Fail;
    }
    if Metrics::percent_over(a, b, mask, t.warn) > t.warn_percent {
        return Verdict::Warn;
    }
    Verdict::Pass
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::metrics::measure;
    use image::Rgba;

    /// Ten pixels: differences 0, 0, 0, 0, 0, 0, 0, 3, 3, 10.
    fn pair() -> (RgbaImage, RgbaImage) {
        let a = RgbaImage::from_pixel(10, 1, Rgba([100, 100, 100, 255]));
        let mut b = a.clone();
        b.put_pixel(7, 0, Rgba([103, 100, 100, 255]));
        b.put_pixel(8, 0, Rgba([100, 97, 100, 255]));
        b.put_pixel(9, 0, Rgba([100, 100, 110, 255]));
        (a, b)
    }

    fn verdict(t: Thresholds) -> Verdict {
        let (a, b) = pair();
        let mask = Mask::all(10, 1);
        let m = measure(&a, &b, &mask);
        judge(&a, &b, &mask, &m, &t)
    }

    #[test]
    fn thresholds_decide_as_idiff_does() {
        assert_eq!(verdict(Thresholds::default()), Verdict::Fail);
        // 3 of 10 pixels over 2 levels = 30 %.
        let loose = Thresholds {
            fail: 2.0,
            fail_percent: 30.0,
            warn: 20.0,
            ..Default::default()
        };
        assert_eq!(verdict(loose), Verdict::Pass);
        assert_eq!(
            verdict(Thresholds {
                fail_percent: 29.0,
                ..loose
            }),
            Verdict::Fail
        );
        assert_eq!(
            verdict(Thresholds {
                hard_fail: Some(9.0),
                ..loose
            }),
            Verdict::Fail
        );
        assert_eq!(
            verdict(Thresholds {
                hard_fail: Some(10.0),
                ..loose
            }),
            Verdict::Pass
        );
        // Warn: 1 pixel (10 %) over 5 levels.
        assert_eq!(verdict(Thresholds { warn: 5.0, ..loose }), Verdict::Warn);
        assert_eq!(
            verdict(Thresholds {
                warn: 5.0,
                warn_percent: 10.0,
                ..loose
            }),
            Verdict::Pass
        );
    }
}
