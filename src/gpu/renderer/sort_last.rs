//! Sort-last rendering on two devices: a big scene's triangles are cut in
//! two halves in draw order, each half is drawn on its own device (on
//! lavapipe, each device runs its draws, vertex stage and binning included,
//! on a thread of its own), and the two images are composited per pixel
//! by depth, as a compositor such as IceT does across cluster nodes.
//!
//! Why the result is exactly the one-device image: the pipelines write
//! depth with the `LESS` test and blend nothing (pipelines.rs), so a pixel
//! of one device's image holds the colour of the first triangle, in draw
//! order, of the smallest depth that covers it (or the background at the
//! cleared depth 1). Each half finds that triangle among its own
//! triangles; the whole scene's is the half's with the smaller depth, and
//! on equal depths the first half's, whose triangles come first in the
//! draw order. Both devices run the same pipelines on the same data, so a
//! triangle's depth and colour at a pixel are the same bits on either.
//! Multisampling (a resolved pixel mixes several triangles) and the
//! overlays (drawn with other depth tests) are left to one device.

use std::sync::Arc;
use std::time::Instant;

use ash::vk;

use super::{Batch, RenderSettings, RenderedImage, Renderer, Timings};
use crate::gpu::{Context, GpuError};
use crate::scene::Scene;

/// Scenes of fewer triangles are drawn on one device: the second device's
/// pipelines, the depth readback and the compositing cost a few
/// milliseconds, which only a big draw wins back (docs/performance.md).
pub const SORT_LAST_MIN_TRIANGLES: usize = 250_000;

/// One of the two halves of a frame's triangles, in draw order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Half {
    /// The first `total / 2` triangles (rounded to whole instances).
    First,
    /// The rest.
    Second,
}

/// The triangles a batch draws (per instance times instances).
fn triangles(batch: &Batch) -> u64 {
    u64::from(batch.elements / 3) * u64::from(batch.count)
}

/// Where the first half ends, in triangles from the start of the frame:
/// half of them, moved to an instance boundary when it falls inside a
/// batch of several instances (an instance is drawn whole by one device).
fn cut(batches: &[Batch]) -> u64 {
    let total: u64 = batches.iter().map(triangles).sum();
    let mut cut = total / 2;
    let mut start = 0;
    for batch in batches {
        let end = start + triangles(batch);
        if cut > start && cut < end && batch.count > 1 {
            let per = u64::from(batch.elements / 3);
            let instances = ((cut - start) as f64 / per as f64).round() as u64;
            cut = start + instances * per;
            break;
        }
        start = end;
    }
    cut
}

/// The batches that draw `half` of the frame's triangles, in the same
/// order, each with the same pipeline, mesh and object blocks as in the
/// whole frame: a batch across the cut is split by index range (one
/// instance) or by instances.
pub(super) fn half_of(batches: &[Batch], half: Half) -> Vec<Batch> {
    let cut = cut(batches);
    let mut out = Vec::with_capacity(batches.len());
    let mut start = 0;
    for batch in batches {
        let end = start + triangles(batch);
        let (lo, hi) = match half {
            Half::First => (start, end.min(cut)),
            Half::Second => (start.max(cut), end),
        };
        if lo < hi {
            let mut part = *batch;
            if batch.count == 1 {
                part.first_element = batch.first_element + ((lo - start) * 3) as u32;
                part.elements = ((hi - lo) * 3) as u32;
            } else {
                let per = u64::from(batch.elements / 3);
                part.first = batch.first + ((lo - start) / per) as u32;
                part.count = ((hi - lo) / per) as u32;
            }
            out.push(part);
        }
        start = end;
    }
    out
}

/// Puts into `first` the pixels of `second` that are strictly nearer:
/// each pixel keeps the first half's colour unless the second half's
/// depth is smaller. The depths are `D32_SFLOAT` values, 4 bytes a pixel
/// in the host's byte order, as the two devices read them back.
pub(crate) fn composite(first: &mut [u8], first_depth: &[u8], second: &[u8], second_depth: &[u8]) {
    let depth = |b: &[u8]| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]);
    for (((pixel, near), other), far) in first
        .chunks_exact_mut(4)
        .zip(first_depth.chunks_exact(4))
        .zip(second.chunks_exact(4))
        .zip(second_depth.chunks_exact(4))
    {
        if depth(far) < depth(near) {
            pixel.copy_from_slice(other);
        }
    }
}

/// Whether a render of `scene` with `settings` on `ctx` is drawn in two
/// halves when a helper device is there.
fn qualifies(ctx: &Context, scene: &Scene, settings: &RenderSettings) -> bool {
    let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangle_count()).sum();
    settings.samples == 1
        && settings.overlay.is_none()
        && ctx.depth_format == vk::Format::D32_SFLOAT
        && triangles >= SORT_LAST_MIN_TRIANGLES
}

impl Renderer {
    /// On a CPU device (lavapipe), adds a second device on the same
    /// instance, so that [`Renderer::render_sort_last`] can draw a big
    /// scene's two halves at once. Returns whether there is one; a GPU
    /// draws in parallel by itself and gets none.
    pub fn add_sort_last_helper(&mut self) -> Result<bool, GpuError> {
        if self.ctx.properties.device_type != vk::PhysicalDeviceType::CPU {
            return Ok(false);
        }
        if self.helper.is_none() {
            let helper = Renderer::new(self.ctx.helper()?)?;
            self.helper = Some(Box::new(helper));
        }
        Ok(true)
    }

    /// Whether [`Renderer::render_sort_last`] would draw `scene` on two
    /// devices: a helper exists, the scene has at least
    /// [`SORT_LAST_MIN_TRIANGLES`], one sample and no overlay.
    pub fn sorts_last(&self, scene: &Scene, settings: &RenderSettings) -> bool {
        self.helper.is_some() && qualifies(&self.ctx, scene, settings)
    }

    /// Renders `scene` as [`Renderer::render`] does, with the same pixels,
    /// bit for bit; where [`Renderer::sorts_last`], the triangles' second
    /// half is drawn on the helper device on a second thread while this
    /// one draws the first, and the two are composited by depth.
    pub fn render_sort_last(
        &mut self,
        scene: Scene,
        settings: &RenderSettings,
    ) -> Result<(RenderedImage, Timings), GpuError> {
        if !self.sorts_last(&scene, settings) {
            return self.render(scene, settings);
        }
        // Once for both halves (which skip it): a million triangles take a
        // few milliseconds to check.
        scene.validate()?;
        let Some(mut helper) = self.helper.take() else {
            return self.render(scene, settings);
        };
        // Each half drops its reference once its commands are recorded,
        // so the scene is freed before the later of the two draws.
        let scene = Arc::new(scene);
        let second_scene = Arc::clone(&scene);
        let settings = *settings;
        let (first, second) = std::thread::scope(|scope| {
            let helper = &mut helper;
            let second =
                scope.spawn(move || helper.render_half(second_scene, settings, Half::Second));
            let first = self.render_half(scene, settings, Half::First);
            let second = second
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            (first, second)
        });
        self.helper = Some(helper);
        let (mut image, first_depth, a) = first?;
        let (second_image, second_depth, b) = second?;
        let start = Instant::now();
        composite(
            &mut image.pixels,
            &first_depth,
            &second_image.pixels,
            &second_depth,
        );
        let timings = Timings {
            prepare: a.prepare.max(b.prepare),
            pipelines: a.pipelines.max(b.pipelines),
            upload: a.upload.max(b.upload),
            texture_upload: a.texture_upload.max(b.texture_upload),
            draw: a.draw.max(b.draw),
            readback: a.readback.max(b.readback) + start.elapsed(),
            gpu_draw: a.gpu_draw.max(b.gpu_draw),
            draw_calls: a.draw_calls + b.draw_calls,
        };
        Ok((image, timings))
    }

    /// One frame of `half` of the scene's triangles, with its depth.
    fn render_half(
        &mut self,
        scene: Arc<Scene>,
        settings: RenderSettings,
        half: Half,
    ) -> Result<(RenderedImage, Vec<u8>, Timings), GpuError> {
        let mut result = None;
        let mut keep = |_, image, timings| {
            result = Some((image, timings));
            Ok::<(), GpuError>(())
        };
        let ran = self.run_batch([(scene, settings)], &mut keep, Some(half));
        if ran.is_err() {
            self.abandon_pending();
        }
        ran?;
        let depth = self.depth_out.take();
        match (result, depth) {
            (Some((image, timings)), Some(depth)) => Ok((image, depth, timings)),
            _ => Err(GpuError::Unsupported(
                "a sort-last half came back without its image or depth".into(),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::geometry::Draw;
    use crate::gpu::pipelines::{Faces, PipelineKey, PipelineKind, TextureVariant};

    fn key() -> PipelineKey {
        PipelineKey {
            kind: PipelineKind::VertexLit,
            lighting: bytemuck::Zeroable::zeroed(),
            vertex_colour: false,
            colour_format: vk::Format::R8G8B8A8_UNORM,
            samples: vk::SampleCountFlags::TYPE_1,
            faces: Faces::new(&crate::scene::LightingOptions::default()),
            textures: TextureVariant::default(),
            instanced: false,
        }
    }

    fn batch(first: u32, count: u32, triangles: u32, key: PipelineKey) -> Batch {
        Batch {
            draw: Draw {
                vertex_offset: 0,
                vertex_count: 3 * triangles,
                lit_at_offset: None,
                texcoords_offset: None,
                indices: Some((0, vk::IndexType::UINT32, 3 * triangles)),
            },
            key,
            pipeline: vk::Pipeline::null(),
            texture_set: None,
            first,
            count,
            first_element: 0,
            elements: 3 * triangles,
        }
    }

    /// The triangles each half draws, as (object, triangle) pairs in order.
    fn drawn(batches: &[Batch]) -> Vec<(u32, u32)> {
        batches
            .iter()
            .flat_map(|b| {
                (b.first..b.first + b.count).flat_map(move |object| {
                    let first = b.first_element / 3;
                    (first..first + b.elements / 3).map(move |t| (object, t))
                })
            })
            .collect()
    }

    #[test]
    fn the_halves_draw_every_triangle_once_in_order() {
        let key = key();
        let cases: Vec<Vec<Batch>> = vec![
            vec![batch(0, 1, 1_000_001, key)],
            vec![
                batch(0, 1, 10, key),
                batch(1, 1, 7, key),
                batch(2, 1, 3, key),
            ],
            vec![batch(0, 5, 4, key)],
            vec![
                batch(0, 1, 9, key),
                batch(1, 6, 2, key),
                batch(7, 1, 1, key),
            ],
            vec![batch(0, 1, 1, key)],
        ];
        for batches in cases {
            let whole = drawn(&batches);
            let first = drawn(&half_of(&batches, Half::First));
            let second = drawn(&half_of(&batches, Half::Second));
            assert_eq!([first.clone(), second.clone()].concat(), whole);
            let total = whole.len() as i64;
            // Within one instance of the middle.
            assert!(
                (first.len() as i64 - total / 2).abs() <= 6,
                "{} of {total}",
                first.len()
            );
        }
    }

    #[test]
    fn composite_keeps_the_first_half_on_ties() {
        let pixel = |v: u8| [v, v, v, 255];
        let depths = |d: &[f32]| d.iter().flat_map(|d| d.to_ne_bytes()).collect::<Vec<u8>>();
        let mut first: Vec<u8> = [pixel(1), pixel(2), pixel(3), pixel(4)].concat();
        let second: Vec<u8> = [pixel(10), pixel(20), pixel(30), pixel(40)].concat();
        composite(
            &mut first,
            &depths(&[0.5, 0.5, 1.0, 0.25]),
            &second,
            &depths(&[0.25, 0.5, 1.0, 0.75]),
        );
        assert_eq!(first, [pixel(10), pixel(2), pixel(3), pixel(4)].concat());
    }
}
