//! `shadelab compare` as a library function: render one scene several ways,
//! measure every image against a reference, and return the renders, pairs,
//! maps and close-ups for the caller to write, print or serve.
//!
//! A [`Contender`] is one entry of the comparison: a render of the scene
//! by the [`Renderer`] under given settings, or an image made elsewhere
//! (another renderer, a file). Everything after rendering works on images
//! only, so new kinds of contender need no change to the measuring.

use std::collections::HashSet;
use std::rc::Rc;

use glam::Vec4;

use super::{from_render, CompareError, RgbImage, RgbaImage};
use crate::animation::Frames;
use crate::gpu::{Overlay, RenderSettings, Renderer, Timings};
use crate::imaging::composite::{arrange, opaque, with_colour_bar, Layout, Panel};
use crate::imaging::crop::{crop_zoom, largest_difference, Rect};
use crate::imaging::difference::{difference_map, DiffScale};
use crate::imaging::flip::{flip, FlipMap, FlipStats};
use crate::imaging::metrics::{measure, Mask, Metrics};
use crate::scene::Scene;

/// One entry of a comparison.
#[derive(Clone, Debug)]
pub enum Contender {
    /// The scene rendered by the comparison's renderer with these settings.
    Render {
        /// The name used in labels, tables and file names.
        name: String,
        /// Size, samples, encoding and shading model.
        settings: RenderSettings,
    },
    /// An image made elsewhere, compared as it is.
    Image {
        /// The name used in labels, tables and file names.
        name: String,
        /// Its pixels; it must have the size of the others.
        image: RgbaImage,
    },
}

impl Contender {
    /// A render under `settings`, named after its shading model.
    pub fn model(settings: RenderSettings) -> Self {
        Contender::Render {
            name: settings.shading.name().to_string(),
            settings,
        }
    }

    /// The contender's name.
    pub fn name(&self) -> &str {
        match self {
            Contender::Render { name, .. } | Contender::Image { name, .. } => name,
        }
    }
}

/// Where close-ups are taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Closeup {
    /// No close-ups.
    None,
    /// This rectangle.
    Rect(Rect),
    /// The region where the first pair differs most, a sixth of the
    /// image's shorter side square (at least 8 pixels).
    Highlight,
}

/// How the images are measured and shown.
#[derive(Clone, Copy, Debug)]
pub struct CompareOptions {
    /// Index of the reference among the contenders.
    pub reference: usize,
    /// Leave pixels that hold `background` in both images out of every
    /// average, percentage and map.
    pub mask_background: bool,
    /// The 8-bit clear colour ([`background_rgba8`]).
    pub background: [u8; 4],
    /// The difference map's scale.
    pub diff_scale: DiffScale,
    /// Where close-ups are taken.
    pub closeup: Closeup,
    /// Close-up enlargement (nearest neighbour).
    pub zoom: u32,
    /// Whether FLIP is computed ([`flip_by_default`] gives diff's rule).
    pub flip: bool,
}

/// Images up to this many pixels (4096 x 4096) get FLIP unless told
/// otherwise; above it FLIP's working images cost minutes and gigabytes
/// (`diff --flip auto` and `compare` keep to the same rule).
pub const AUTO_FLIP_PIXELS: u64 = 4096 * 4096;

/// Whether FLIP is computed by default for `width` x `height` images.
pub fn flip_by_default(width: u32, height: u32) -> bool {
    u64::from(width) * u64::from(height) <= AUTO_FLIP_PIXELS
}

impl CompareOptions {
    /// `shadelab compare`'s defaults for `scene`: the first image is the
    /// reference, pixels holding the scene's background in both images are
    /// left out, the difference map's scale is logarithmic, no close-ups,
    /// FLIP computed (set `flip` from [`flip_by_default`] for large images,
    /// as the command does).
    pub fn for_scene(scene: &Scene, srgb: bool) -> Self {
        CompareOptions {
            reference: 0,
            mask_background: true,
            background: background_rgba8(scene.background, srgb),
            diff_scale: DiffScale::Log,
            closeup: Closeup::None,
            zoom: 4,
            flip: true,
        }
    }
}

/// One image of the comparison.
#[derive(Clone, Debug)]
pub struct Render {
    /// The contender's name.
    pub name: String,
    /// Its pixels.
    pub image: RgbaImage,
}

/// One image measured against the reference.
#[derive(Clone, Debug)]
pub struct Pair {
    /// Index of the measured image in [`Comparison::renders`].
    pub test: usize,
    /// The pixels that count.
    pub mask: Mask,
    /// Differences in 8-bit levels.
    pub metrics: Metrics,
    /// The FLIP error per pixel (`None` when not computed, see
    /// [`CompareOptions::flip`]).
    pub flip: Option<FlipMap>,
    /// FLIP's mean and percentiles over the mask.
    pub flip_stats: Option<FlipStats>,
    /// The absolute-difference map with its colour bar.
    pub difference_map: RgbImage,
    /// The FLIP map with its colour bar.
    pub flip_map: Option<RgbImage>,
}

/// The close-ups: every image cropped and enlarged, and their row.
#[derive(Clone, Debug)]
pub struct Closeups {
    /// The region, in image pixels.
    pub rect: Rect,
    /// The enlargement.
    pub zoom: u32,
    /// Label and image: each render, then each pair's difference and FLIP
    /// maps (labelled `diff TEST-REF` and `flip TEST-REF`).
    pub images: Vec<(String, RgbaImage)>,
    /// All of them side by side under one title.
    pub composite: RgbImage,
}

/// Everything one comparison produced.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Every image, in the contenders' order.
    pub renders: Vec<Render>,
    /// Index of the reference in `renders`.
    pub reference: usize,
    /// The renders in a row, labelled with their names.
    pub side_by_side: RgbImage,
    /// Every other image against the reference, in order.
    pub pairs: Vec<Pair>,
    /// The close-ups, when asked for.
    pub closeups: Option<Closeups>,
    /// The renders again with the overlays their settings ask for (in the
    /// contenders' order; an image contender as it is), when any asks.
    /// Everything above is measured on the plain renders: an overlay is for
    /// showing, and its lines would count as differences.
    pub overlaid: Option<Vec<RgbaImage>>,
}

impl Comparison {
    /// The reference's name.
    pub fn reference_name(&self) -> &str {
        &self.renders[self.reference].name
    }

    /// The measured image's name of `pair`.
    pub fn test_name(&self, pair: &Pair) -> &str {
        &self.renders[pair.test].name
    }

    /// The images to show: the overlaid renders where there are any, else
    /// the plain ones.
    pub fn shown(&self, index: usize) -> &RgbaImage {
        self.overlaid
            .as_ref()
            .map_or(&self.renders[index].image, |o| &o[index])
    }

    /// Width and height shared by every image.
    pub fn size(&self) -> (u32, u32) {
        self.renders[self.reference].image.dimensions()
    }
}

/// Renders every contender and measures each against the reference
/// ([`render_compared`], then [`measure_compared`]).
pub fn compare(
    renderer: &mut Renderer,
    scene: &Scene,
    contenders: Vec<Contender>,
    options: &CompareOptions,
) -> Result<Comparison, CompareError> {
    let rendered = render_compared(renderer, scene, contenders, options)?;
    measure_compared(rendered, options)
}

/// The images a comparison measures: the plain renders (and passed-through
/// images) in the contenders' order, and, when some contender asked for
/// overlays, the overlaid renders shown instead.
pub struct Rendered {
    /// The plain images, measured.
    pub renders: Vec<Render>,
    /// The overlaid renders, shown side by side, if any were asked for.
    pub overlaid: Option<Vec<RgbaImage>>,
}

/// Renders every contender in one batch (the plain renders, then the
/// overlaid ones when any contender has overlays). Nothing is measured, so
/// that a caller can free the renderer (its render targets and readback
/// buffers, as large as the images) before [`measure_compared`].
pub fn render_compared(
    renderer: &mut Renderer,
    scene: &Scene,
    contenders: Vec<Contender>,
    options: &CompareOptions,
) -> Result<Rendered, CompareError> {
    check_contenders(contenders.iter().map(Contender::name), options.reference)?;
    let overlays = contenders
        .iter()
        .any(|c| matches!(c, Contender::Render { settings, .. } if !settings.overlay.is_none()));
    if !overlays {
        return Ok(Rendered {
            renders: render_contenders(renderer, scene, contenders)?,
            overlaid: None,
        });
    }
    let count = contenders.len();
    let plain: Vec<Contender> = contenders
        .iter()
        .cloned()
        .map(|c| match c {
            Contender::Render { name, settings } => Contender::Render {
                name,
                settings: RenderSettings {
                    overlay: Overlay::NONE,
                    ..settings
                },
            },
            image => image,
        })
        .collect();
    let both: Vec<Contender> = plain.into_iter().chain(contenders).collect();
    let mut renders = render_contenders(renderer, scene, both)?;
    let overlaid: Vec<RgbaImage> = renders
        .split_off(count)
        .into_iter()
        .map(|r| r.image)
        .collect();
    Ok(Rendered {
        renders,
        overlaid: Some(overlaid),
    })
}

/// Measures what [`render_compared`] rendered; with overlays, the
/// side-by-side image shows the overlaid renders.
pub fn measure_compared(
    rendered: Rendered,
    options: &CompareOptions,
) -> Result<Comparison, CompareError> {
    let mut comparison = measure_renders(rendered.renders, options)?;
    let Some(overlaid) = rendered.overlaid else {
        return Ok(comparison);
    };
    let shown: Vec<Render> = comparison
        .renders
        .iter()
        .zip(&overlaid)
        .map(|(r, image)| Render {
            name: r.name.clone(),
            image: image.clone(),
        })
        .collect();
    comparison.side_by_side = side_by_side(&shown)?;
    comparison.overlaid = Some(overlaid);
    Ok(comparison)
}

/// The contenders as images, in their order: renders of `scene` made in one
/// batch, other images passed through.
pub fn render_contenders(
    renderer: &mut Renderer,
    scene: &Scene,
    contenders: Vec<Contender>,
) -> Result<Vec<Render>, CompareError> {
    Ok(render_contenders_timed(renderer, scene, contenders)?.0)
}

/// [`render_contenders`], with the renderer's timings of each render in
/// the batch (in the renders' order; passed-through images have none).
pub fn render_contenders_timed(
    renderer: &mut Renderer,
    scene: &Scene,
    contenders: Vec<Contender>,
) -> Result<(Vec<Render>, Vec<Timings>), CompareError> {
    let jobs: Vec<(usize, RenderSettings)> = contenders
        .iter()
        .enumerate()
        .filter_map(|(i, c)| match c {
            Contender::Render { settings, .. } => Some((i, *settings)),
            Contender::Image { .. } => None,
        })
        .collect();
    let mut rendered: Vec<Option<RgbaImage>> = vec![None; contenders.len()];
    let mut timings = vec![Timings::default(); jobs.len()];
    renderer.render_many(
        jobs.iter().map(|(_, s)| (scene, *s)),
        |index, image, frame_timings| -> Result<(), CompareError> {
            rendered[jobs[index].0] = Some(from_render(image));
            timings[index] = frame_timings;
            Ok(())
        },
    )?;
    let renders = contenders
        .into_iter()
        .zip(rendered)
        .map(|(contender, image)| match contender {
            Contender::Render { name, .. } => Render {
                name,
                // render_many hands back every frame or fails.
                image: image.unwrap_or_default(),
            },
            Contender::Image { name, image } => Render { name, image },
        })
        .collect();
    Ok((renders, timings))
}

/// Measures every image against `options.reference`: metrics, difference
/// and FLIP maps, and the close-ups asked for.
pub fn measure_renders(
    renders: Vec<Render>,
    options: &CompareOptions,
) -> Result<Comparison, CompareError> {
    check_contenders(renders.iter().map(|r| r.name.as_str()), options.reference)?;
    let reference = &renders[options.reference];
    let (width, height) = reference.image.dimensions();
    for render in &renders {
        if render.image.dimensions() != (width, height) {
            return Err(CompareError::SizeMismatch {
                a_name: render.name.clone(),
                a: render.image.dimensions(),
                b_name: reference.name.clone(),
                b: (width, height),
            });
        }
    }
    let reference_image = &reference.image;
    let mut pairs = Vec::new();
    for (test, render) in renders.iter().enumerate() {
        if test == options.reference {
            continue;
        }
        let image = &render.image;
        let mask = if options.mask_background {
            Mask::without_background(image, reference_image, options.background)
        } else {
            Mask::all(width, height)
        };
        let metrics = measure(image, reference_image, &mask);
        let flip_map = options.flip.then(|| flip(reference_image, image));
        let flip_stats = flip_map.as_ref().map(|f| f.stats(&mask));
        let map = difference_map(image, reference_image, &mask, options.diff_scale);
        let difference_map = with_colour_bar(&map, &options.diff_scale.colour_bar())?;
        let flip_image = match &flip_map {
            Some(f) => Some(with_colour_bar(&f.to_image(&mask), &FlipMap::colour_bar())?),
            None => None,
        };
        pairs.push(Pair {
            test,
            mask,
            metrics,
            flip: flip_map,
            flip_stats,
            difference_map,
            flip_map: flip_image,
        });
    }
    let rect = match options.closeup {
        Closeup::None => None,
        Closeup::Rect(rect) => Some(rect),
        Closeup::Highlight => pairs.first().map(|first| {
            let side = (width.min(height) / 6).max(8);
            largest_difference(
                &renders[first.test].image,
                reference_image,
                &first.mask,
                side,
                side,
            )
        }),
    };
    let closeups = match rect {
        Some(rect) => Some(closeups(
            &renders,
            options.reference,
            &pairs,
            rect,
            options,
        )?),
        None => None,
    };
    let side_by_side = side_by_side(&renders)?;
    Ok(Comparison {
        reference: options.reference,
        side_by_side,
        pairs,
        closeups,
        renders,
        overlaid: None,
    })
}

fn closeups(
    renders: &[Render],
    reference: usize,
    pairs: &[Pair],
    rect: Rect,
    options: &CompareOptions,
) -> Result<Closeups, CompareError> {
    let zoom = options.zoom;
    let reference_name = &renders[reference].name;
    let reference_image = &renders[reference].image;
    let mut images: Vec<(String, RgbaImage)> = Vec::new();
    for render in renders {
        images.push((render.name.clone(), crop_zoom(&render.image, rect, zoom)?));
    }
    // The difference map is per pixel, so the close-up's is the map of the
    // cropped images: made from the rectangle alone, not the whole image.
    let whole = Rect {
        x: 0,
        y: 0,
        w: rect.w,
        h: rect.h,
    };
    let reference_crop = crop_zoom(reference_image, rect, 1)?;
    for pair in pairs {
        let test = &renders[pair.test];
        let mask = pair.mask.crop(rect.x, rect.y, rect.w, rect.h);
        let test_crop = crop_zoom(&test.image, rect, 1)?;
        let map = difference_map(&test_crop, &reference_crop, &mask, options.diff_scale);
        images.push((
            format!("diff {}-{reference_name}", test.name),
            crop_zoom(&opaque(&map), whole, zoom)?,
        ));
        if let Some(flip) = &pair.flip {
            images.push((
                format!("flip {}-{reference_name}", test.name),
                crop_zoom(&opaque(&flip.to_image(&pair.mask)), rect, zoom)?,
            ));
        }
    }
    let panels: Vec<Panel<'_>> = images
        .iter()
        .map(|(label, image)| Panel { label, image })
        .collect();
    let title = format!("close-up of {rect} (x,y,w,h), enlarged {zoom}x");
    let composite = arrange(&panels, Layout::Row, Some(&title))?;
    Ok(Closeups {
        rect,
        zoom,
        images,
        composite,
    })
}

/// At least two entries, unique names, and a reference among them.
fn check_contenders<'a>(
    names: impl Iterator<Item = &'a str>,
    reference: usize,
) -> Result<(), CompareError> {
    let mut seen = HashSet::new();
    let mut count = 0;
    for name in names {
        count += 1;
        if !seen.insert(name) {
            return Err(CompareError::DuplicateName(name.to_string()));
        }
    }
    if count < 2 {
        return Err(CompareError::TooFew(count));
    }
    if reference >= count {
        return Err(CompareError::NoReference { reference, count });
    }
    Ok(())
}

/// The renders in a row, each labelled with its name.
pub fn side_by_side(renders: &[Render]) -> Result<RgbImage, CompareError> {
    let panels: Vec<Panel<'_>> = renders
        .iter()
        .map(|r| Panel {
            label: &r.name,
            image: &r.image,
        })
        .collect();
    Ok(arrange(&panels, Layout::Row, None)?)
}

/// Renders every setting at every frame of the sequence through one
/// renderer and lays each frame's renders side by side, labelled, as
/// [`Comparison::side_by_side`] is. Returns the renders of frame 0 (the
/// scene as given) and the composites; `on_render` is called after each
/// render (for a progress bar).
pub fn animate(
    renderer: &mut Renderer,
    frames: Frames<'_>,
    settings: &[RenderSettings],
    mut on_render: impl FnMut(),
) -> Result<(Vec<Render>, Vec<RgbaImage>), CompareError> {
    let count = frames.len();
    let per_frame = settings.len();
    let mut first = Vec::new();
    let mut current: Vec<Render> = Vec::with_capacity(per_frame);
    let mut composites = Vec::with_capacity(count);
    // Each frame's scene is shared by its renders, one per setting.
    let jobs = frames.flat_map(|scene| {
        let scene = Rc::new(scene);
        settings.iter().map(move |s| (Rc::clone(&scene), *s))
    });
    renderer.render_many(jobs, |index, image, _| -> Result<(), CompareError> {
        current.push(Render {
            name: settings[index % per_frame].shading.name().to_string(),
            image: from_render(image),
        });
        if current.len() == per_frame {
            composites.push(opaque(&side_by_side(&current)?));
            if index < per_frame {
                first = std::mem::take(&mut current);
            } else {
                current.clear();
            }
        }
        on_render();
        Ok(())
    })?;
    Ok((first, composites))
}

/// The 8-bit colour the renderer clears to: what background pixels hold.
pub fn background_rgba8(colour: Vec4, srgb: bool) -> [u8; 4] {
    let encode = |v: f32| {
        let v = f64::from(v.clamp(0.0, 1.0));
        if srgb {
            crate::pixels::srgb::encode(v)
        } else {
            v
        }
    };
    let c = colour.to_array();
    [
        (encode(c[0]) * 255.0).round() as u8,
        (encode(c[1]) * 255.0).round() as u8,
        (encode(c[2]) * 255.0).round() as u8,
        (c[3].clamp(0.0, 1.0) * 255.0).round() as u8,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    fn options(reference: usize) -> CompareOptions {
        CompareOptions {
            reference,
            mask_background: true,
            background: [0, 0, 0, 255],
            diff_scale: DiffScale::Log,
            closeup: Closeup::None,
            zoom: 4,
            flip: true,
        }
    }

    fn image(name: &str, f: impl Fn(u32, u32) -> [u8; 4]) -> Render {
        Render {
            name: name.into(),
            image: RgbaImage::from_fn(32, 24, |x, y| Rgba(f(x, y))),
        }
    }

    #[test]
    fn measures_every_image_against_the_reference() {
        let reference = image("ref", |x, _| [x as u8 * 4, 0, 0, 255]);
        let same = image("same", |x, _| [x as u8 * 4, 0, 0, 255]);
        // 10 levels brighter in red on the right half, where the reference
        // is not background.
        let off = image("off", |x, _| {
            [x as u8 * 4 + if x >= 16 { 10 } else { 0 }, 0, 0, 255]
        });
        let result = measure_renders(vec![same, off, reference], &options(2)).unwrap();
        assert_eq!(result.reference_name(), "ref");
        assert_eq!(result.pairs.len(), 2);
        let names: Vec<&str> = result.pairs.iter().map(|p| result.test_name(p)).collect();
        assert_eq!(names, ["same", "off"]);
        assert_eq!(result.pairs[0].metrics.max_difference, 0);
        let off = &result.pairs[1].metrics;
        assert_eq!(off.max_difference, 10);
        assert_eq!(off.max_at, Some((16, 0)));
        // Column 0 is black in both: the background mask drops it.
        assert_eq!(off.masked_pixels, 24);
        assert!(result.closeups.is_none());
        assert!(result.side_by_side.width() > 3 * 32);
    }

    #[test]
    fn highlight_finds_the_region_that_differs() {
        let reference = image("ref", |_, _| [100, 100, 100, 255]);
        let test = image("test", |x, y| {
            if (20..28).contains(&x) && (4..12).contains(&y) {
                [200, 100, 100, 255]
            } else {
                [100, 100, 100, 255]
            }
        });
        let mut opts = options(1);
        opts.closeup = Closeup::Highlight;
        let result = measure_renders(vec![test, reference], &opts).unwrap();
        let closeups = result.closeups.expect("close-ups");
        let r = closeups.rect;
        assert_eq!((r.w, r.h), (8, 8));
        assert!(
            r.x <= 20 && r.x + r.w >= 28 && r.y <= 4 && r.y + r.h >= 12,
            "{r}"
        );
        // Two renders, one diff and one FLIP map, each enlarged 4x.
        assert_eq!(closeups.images.len(), 4);
        assert!(closeups
            .images
            .iter()
            .all(|(_, i)| i.dimensions() == (32, 32)));
        assert_eq!(closeups.images[2].0, "diff test-ref");
    }

    #[test]
    fn refuses_what_cannot_be_compared() {
        let a = || image("a", |_, _| [0, 0, 0, 255]);
        let b = || image("b", |_, _| [0, 0, 0, 255]);
        assert!(matches!(
            measure_renders(vec![a()], &options(0)),
            Err(CompareError::TooFew(1))
        ));
        assert!(matches!(
            measure_renders(vec![a(), a()], &options(0)),
            Err(CompareError::DuplicateName(n)) if n == "a"
        ));
        assert!(matches!(
            measure_renders(vec![a(), b()], &options(2)),
            Err(CompareError::NoReference { .. })
        ));
        let small = Render {
            name: "small".into(),
            image: RgbaImage::new(8, 8),
        };
        let err = measure_renders(vec![a(), small], &options(0)).unwrap_err();
        assert!(err.to_string().contains("small is 8x8"), "{err}");
    }

    #[test]
    fn background_is_the_stored_colour() {
        assert_eq!(
            background_rgba8(Vec4::new(0.1, 0.1, 0.12, 1.0), false),
            [26, 26, 31, 255]
        );
        // 0.5 linear is 188 after the sRGB encode.
        assert_eq!(
            background_rgba8(Vec4::splat(0.5), true),
            [188, 188, 188, 128]
        );
    }
}
