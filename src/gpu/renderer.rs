//! Frames start to finish: prepare and upload meshes (once per scene
//! geometry), draw offscreen, copy the image into host memory. Two frames
//! are in flight in a batch: while the device draws frame N, the host reads
//! back frame N-1 and hands it on, so readback and encoding hide behind the
//! rasteriser.

use std::borrow::Borrow;
use std::time::{Duration, Instant};

use ash::vk;

use super::geometry::{self, Draw, GeometryCache, Layout, SceneGeometry, Submitter};
use super::memory::{subresource_range, Buffer, ResourceSet};
use super::overlay::{
    Overlay, OverlayFrame, OverlayKind, OverlayPass, OverlayPipelines, OverlayPush,
};
use super::pipelines::{
    Faces, PipelineKey, PipelineKind, Pipelines, TextureVariant, TEXCOORD_BINDING,
};
use super::target::Target;
use super::textures::{TextureCache, TextureCacheUsage};
use super::uniforms::{LightingVariant, ObjectBlock, SceneBlock};
use super::{conv, Context, GpuError, VkContext};
use crate::eye_space::{EyeLighting, EyeMaterial, ObjectTransforms};
use crate::pixels::{Encoding, Image};
use crate::scene::Scene;
use crate::shading::{Recipe, ShadingModel};

use super::FENCE_TIMEOUT_NS;

mod sort_last;
use sort_last::Half;
pub use sort_last::SORT_LAST_MIN_TRIANGLES;

/// Frames a batch keeps in flight: one drawing while the other is read
/// back. More would only add memory on a device with one queue.
pub const FRAMES_IN_FLIGHT: usize = 2;

/// Image size, multisampling, encoding and shading model of a render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel (1 = no multisampling), resolved before readback.
    pub samples: u32,
    /// Store sRGB-encoded values instead of the equation's linear values.
    pub srgb: bool,
    /// Which of the four shading models.
    pub shading: ShadingModel,
    /// Teaching overlays drawn over the shaded image (none by default).
    pub overlay: Overlay,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 512,
            height: 512,
            samples: 1,
            srgb: false,
            shading: ShadingModel::Phong,
            overlay: Overlay::NONE,
        }
    }
}

/// The image a render reads back: the crate's one image type, under the
/// name the renderer's callers have long used for it.
pub type RenderedImage = Image;

/// Time of each stage of one frame. In a batch, stages of neighbouring
/// frames overlap: `draw` of frame N runs while frame N-1 is read back and
/// encoded.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Mesh preparation on the CPU (faceting, centroids, packing), written
    /// straight into device memory; zero when the frame reuses an upload.
    pub prepare: Duration,
    /// Pipeline creation (zero when already built by this renderer).
    pub pipelines: Duration,
    /// Allocation of the geometry buffer and, on devices without unified
    /// memory, the staging copy; zero when the frame reuses an upload.
    pub upload: Duration,
    /// Decoding and uploading textures (with their mipmaps); zero when the
    /// scene has none or they were uploaded already.
    pub texture_upload: Duration,
    /// From recording the frame's commands (and, for its first use, making
    /// its target) to seeing them complete: the draw and the device-side copy
    /// of the image. On lavapipe this includes the shaders' JIT compilation
    /// on a pipeline's first use; in a batch, waiting behind the frame before.
    pub draw: Duration,
    /// Reading the copied image out of host-visible memory.
    pub readback: Duration,
    /// The draw on the device's own clock (timestamp queries around the
    /// rendering), when the queue supports timestamps.
    pub gpu_draw: Option<Duration>,
    /// Draw commands recorded for the shaded image: one per run of
    /// neighbouring objects that share a mesh, pipeline and textures (drawn
    /// as instances), overlays not counted.
    pub draw_calls: u32,
}

/// Renders scenes with one [`Context`], keeping pipelines, uploaded
/// geometry and per-frame targets between renders.
pub struct Renderer {
    pipelines: Pipelines,
    /// Made on the first render with an overlay.
    overlays: Option<OverlayPipelines>,
    geometry: GeometryCache,
    textures: TextureCache,
    slots: Vec<Slot>,
    command_pool: vk::CommandPool,
    upload_commands: vk::CommandBuffer,
    upload_fence: vk::Fence,
    /// Two timestamps per slot, when the queue has timestamps.
    queries: Option<vk::QueryPool>,
    /// A second renderer on a helper device of the same instance, drawing
    /// the second half of a big scene's triangles (sort_last.rs).
    helper: Option<Box<Renderer>>,
    /// The depth of the last frame delivered from a slot that reads it back.
    depth_out: Option<Vec<u8>>,
    // Declared last so that it drops after Renderer::drop has destroyed
    // everything made from its device.
    ctx: Context,
}

/// One frame in flight: its command buffer, fence and the resources its
/// commands use, reused by every frame that lands in this slot.
struct Slot {
    commands: vk::CommandBuffer,
    fence: vk::Fence,
    resources: Option<SlotResources>,
    pending: Option<Pending>,
}

/// What a slot's frames need per frame: the target and the uniforms.
struct SlotResources {
    key: SlotKey,
    target: Target,
    uniforms: Buffer,
    descriptor_set: vk::DescriptorSet,
    // Owns everything above; drops (waiting for the slot's fence) when replaced.
    set: ResourceSet,
}

#[derive(Clone, Copy, PartialEq, Eq)]
struct SlotKey {
    width: u32,
    height: u32,
    samples: vk::SampleCountFlags,
    srgb: bool,
    objects: usize,
    /// Whether the depth is read back too (a half of a sort-last render).
    keep_depth: bool,
}

/// One draw of a frame: `count` objects from `first` on, in scene order,
/// that draw the same prepared mesh with the same pipeline and textures,
/// as instances `first..first + count` (an instance reads its own object
/// block, lighting.glsl). Runs of such objects are common (a grid of
/// spheres, a city of cubes), and on lavapipe one draw of many instances
/// costs far less than as many draws (docs/performance.md).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Batch {
    draw: Draw,
    /// The pipeline's key: the objects' own, made `instanced` for a batch
    /// of more than one.
    key: PipelineKey,
    /// The pipeline of `key` (filled in once the batches are known).
    pipeline: vk::Pipeline,
    /// The objects' textures (set TEXTURE_SET), `None` when untextured.
    texture_set: Option<vk::DescriptorSet>,
    first: u32,
    count: u32,
    /// The stretch of the mesh's indices (or, unindexed, its vertices)
    /// drawn: the whole mesh, except where a sort-last half cuts it.
    first_element: u32,
    elements: u32,
}

impl Batch {
    /// Whether the shaders read the drawn object's block as a uniform
    /// buffer at a dynamic offset (a draw of one object) rather than from
    /// the storage buffer (lighting.glsl).
    fn reads_drawn_object(&self) -> bool {
        !self.key.instanced
    }
}

/// The frame's draws: consecutive objects are merged into one batch when
/// they share the prepared mesh, the pipeline key and the texture set;
/// objects with nothing to draw are left out. Only neighbours are merged,
/// so the device draws the triangles in scene order exactly as one draw
/// per object would (equal depths keep resolving to the earlier object).
fn batches(
    geometry: &SceneGeometry,
    keys: &[PipelineKey],
    texture_sets: &[Option<vk::DescriptorSet>],
) -> Vec<Batch> {
    let mut out: Vec<Batch> = Vec::new();
    let mut last_region = None;
    for (index, ((&region, &key), &texture_set)) in geometry
        .regions
        .iter()
        .zip(keys)
        .zip(texture_sets)
        .enumerate()
    {
        let draw = geometry.draws[region as usize];
        if draw.vertex_count == 0 {
            last_region = None;
            continue;
        }
        let first = index as u32;
        match out.last_mut() {
            Some(b)
                if last_region == Some(region)
                    && PipelineKey {
                        instanced: false,
                        ..b.key
                    } == key
                    && b.texture_set == texture_set
                    && b.first + b.count == first =>
            {
                b.count += 1;
                b.key.instanced = true;
            }
            _ => out.push(Batch {
                draw,
                key: PipelineKey {
                    instanced: false,
                    ..key
                },
                pipeline: vk::Pipeline::null(),
                texture_set,
                first,
                count: 1,
                first_element: 0,
                elements: draw.indices.map_or(draw.vertex_count, |(_, _, n)| n),
            }),
        }
        last_region = Some(region);
    }
    out
}

/// A submitted frame not yet handed on.
struct Pending {
    index: usize,
    timings: Timings,
    started: Instant,
    width: u32,
    height: u32,
    encoding: Encoding,
}

/// Byte offsets of the blocks in a slot's uniform buffer: the scene block,
/// then every object's block, tightly packed as the storage buffer's array
/// (std430: a stride of the block's size, a multiple of 16).
struct UniformLayout {
    scene_size: u64,
    objects_start: u64,
    stride: u64,
}

// The storage buffer's array stride is the block's size (std430), and the
// drawn object's uniform buffer is bound at multiples of it, so it must be
// a multiple of every offset alignment a device may ask for (at most 256);
// tests/uniform_layout.rs checks the stride glslang chose.
const _: () = assert!(std::mem::size_of::<ObjectBlock>().is_multiple_of(256));

impl UniformLayout {
    fn new(ctx: &Context) -> Self {
        let align = ctx
            .limits
            .min_uniform_buffer_offset_alignment
            .max(ctx.limits.min_storage_buffer_offset_alignment)
            .max(16);
        let scene_size = std::mem::size_of::<SceneBlock>() as u64;
        // Every block's offset is a multiple of its size, which suits the
        // dynamic offset of the drawn object's uniform buffer on any device
        // (Vulkan caps minUniformBufferOffsetAlignment at 256).
        debug_assert!((std::mem::size_of::<ObjectBlock>() as u64).is_multiple_of(align));
        UniformLayout {
            scene_size,
            objects_start: scene_size.div_ceil(align) * align,
            stride: std::mem::size_of::<ObjectBlock>() as u64,
        }
    }

    /// The bytes of the object blocks of `objects` objects (at least one,
    /// so that the storage buffer's range is never empty).
    fn objects_bytes(&self, objects: usize) -> u64 {
        self.stride * objects.max(1) as u64
    }

    fn bytes(&self, objects: usize) -> u64 {
        self.objects_start + self.objects_bytes(objects)
    }
}

impl Renderer {
    /// Creates the layouts, command buffers, fences and timestamp queries on `ctx`.
    pub fn new(ctx: Context) -> Result<Self, GpuError> {
        let pipelines = Pipelines::new(&ctx)?;
        let mut renderer = Renderer {
            pipelines,
            overlays: None,
            geometry: GeometryCache::default(),
            textures: TextureCache::default(),
            slots: Vec::new(),
            command_pool: vk::CommandPool::null(),
            upload_commands: vk::CommandBuffer::null(),
            upload_fence: vk::Fence::null(),
            queries: None,
            helper: None,
            depth_out: None,
            ctx,
        };
        // On failure, Drop destroys whatever was made (null handles are
        // skipped by Vulkan's destroy functions).
        renderer.command_objects()?;
        Ok(renderer)
    }

    fn command_objects(&mut self) -> Result<(), GpuError> {
        let device = &self.ctx.device;
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(self.ctx.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a valid create-info; destroyed in Renderer::drop.
        self.command_pool =
            unsafe { device.create_command_pool(&info, None) }.call("vkCreateCommandPool")?;
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1 + FRAMES_IN_FLIGHT as u32);
        // SAFETY: the pool is live; buffers are freed with the pool.
        let buffers =
            unsafe { device.allocate_command_buffers(&info) }.call("vkAllocateCommandBuffers")?;
        // Created signalled, so that a resource set guarded by a fence that
        // has never been submitted frees at once (`submit` resets it first).
        let new_fence = || {
            let info = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
            // SAFETY: a valid create-info; destroyed in Renderer::drop.
            unsafe { device.create_fence(&info, None) }.call("vkCreateFence")
        };
        self.upload_commands = buffers[0];
        self.upload_fence = new_fence()?;
        for &commands in &buffers[1..] {
            let fence = new_fence()?;
            self.slots.push(Slot {
                commands,
                fence,
                resources: None,
                pending: None,
            });
        }
        if self.ctx.timestamp_valid_bits > 0 {
            let info = vk::QueryPoolCreateInfo::default()
                .query_type(vk::QueryType::TIMESTAMP)
                .query_count(2 * FRAMES_IN_FLIGHT as u32);
            // SAFETY: a valid create-info; destroyed in Renderer::drop.
            self.queries =
                Some(unsafe { device.create_query_pool(&info, None) }.call("vkCreateQueryPool")?);
        }
        Ok(())
    }

    /// The context this renderer draws with.
    pub fn context(&self) -> &Context {
        &self.ctx
    }

    /// What this renderer's texture cache holds now: images kept for later
    /// frames, within [`crate::gpu::TEXTURE_BUDGET_BYTES`] and
    /// [`crate::gpu::TEXTURE_MAX_IMAGES`] (except while a single scene
    /// needs more). For tests and diagnostics.
    pub fn texture_cache_usage(&self) -> TextureCacheUsage {
        self.textures.usage()
    }

    /// Checks the size and sample count against the device's limits.
    pub fn check_settings(&self, settings: &RenderSettings) -> Result<(), GpuError> {
        self.checked_samples(settings).map(drop)
    }

    /// [`Renderer::check_settings`], giving the sample count as Vulkan's flag.
    fn checked_samples(&self, settings: &RenderSettings) -> Result<vk::SampleCountFlags, GpuError> {
        let max = Target::max_side(&self.ctx);
        let (width, height) = (settings.width, settings.height);
        if width == 0 || height == 0 || width > max || height > max {
            return Err(GpuError::InvalidSize { width, height, max });
        }
        let supported = Target::sample_counts(&self.ctx);
        let Some(flag) = conv::sample_count(settings.samples).filter(|f| supported.contains(*f))
        else {
            let list: Vec<String> = conv::sample_counts(supported)
                .iter()
                .map(u32::to_string)
                .collect();
            return Err(GpuError::Unsupported(format!(
                "{} samples per pixel are not supported by {}; it supports {}",
                settings.samples,
                self.ctx.device_name(),
                list.join(", ")
            )));
        };
        // Refuse up front what cannot fit, rather than failing (or, on a CPU
        // device, swapping) halfway through allocation.
        let needed = Target::bytes_needed(&self.ctx, width, height, settings.samples);
        let heap = self.ctx.largest_device_local_heap();
        if needed > heap {
            return Err(GpuError::Unsupported(format!(
                "a {width}x{height} image with {} sample(s) needs {} MiB of device memory; {} has {} MiB",
                settings.samples,
                needed >> 20,
                self.ctx.device_name(),
                heap >> 20
            )));
        }
        Ok(flag)
    }

    /// Renders `scene` and reads the image back. A scene given by value is
    /// dropped as soon as its data is on the device, before the draw.
    pub fn render(
        &mut self,
        scene: impl Borrow<Scene>,
        settings: &RenderSettings,
    ) -> Result<(RenderedImage, Timings), GpuError> {
        let mut result = None;
        self.render_many([(scene, *settings)], |_, image, timings| {
            result = Some((image, timings));
            Ok::<(), GpuError>(())
        })?;
        Ok(result.expect("render_many hands on every frame it was given"))
    }

    /// Renders a sequence of frames, handing each image to `on_frame` with
    /// its index in `frames`, in order. Up to [`FRAMES_IN_FLIGHT`] frames are
    /// in flight: frame N+1 is recorded and submitted before frame N is
    /// handed on, so `on_frame` (say, PNG encoding) overlaps the device's
    /// work. Every frame is rendered exactly as [`Renderer::render`] renders
    /// it alone: same pipeline, same data, byte-identical pixels.
    pub fn render_many<S, E>(
        &mut self,
        frames: impl IntoIterator<Item = (S, RenderSettings)>,
        mut on_frame: impl FnMut(usize, RenderedImage, Timings) -> Result<(), E>,
    ) -> Result<(), E>
    where
        S: Borrow<Scene>,
        E: From<GpuError>,
    {
        let result = self.run_batch(frames, &mut on_frame, None);
        if result.is_err() {
            // Whatever is still in flight is waited for and dropped, so the
            // next batch starts from idle slots.
            self.abandon_pending();
        }
        result
    }

    /// [`Renderer::render_many`], or with `half` that half of each frame's
    /// triangles alone, its depth kept for [`Renderer::depth_out`].
    fn run_batch<S, E>(
        &mut self,
        frames: impl IntoIterator<Item = (S, RenderSettings)>,
        on_frame: &mut impl FnMut(usize, RenderedImage, Timings) -> Result<(), E>,
        half: Option<Half>,
    ) -> Result<(), E>
    where
        S: Borrow<Scene>,
        E: From<GpuError>,
    {
        for (index, (item, settings)) in frames.into_iter().enumerate() {
            let scene: &Scene = item.borrow();
            // A sort-last half's scene was validated once for both halves.
            if half.is_none() {
                scene.validate().map_err(GpuError::from)?;
            }
            let samples = self.checked_samples(&settings)?;
            let slot = index % FRAMES_IN_FLIGHT;
            // The slot's last frame is the oldest in flight: handing it on
            // first keeps the frames in order.
            self.deliver(slot, on_frame)?;

            let mut timings = Timings::default();
            // Each object's recipe: the render's model, changed by the
            // object's own glShadeModel (ShadingModel::for_object).
            let recipes: Vec<Recipe> = scene
                .objects
                .iter()
                .map(|o| settings.shading.object_recipe(o, &scene.options))
                .collect();
            let geometry = match self.geometry.find(scene, &recipes) {
                Some(found) => found,
                None => {
                    let layout = Layout::new(scene, &recipes);
                    if self.geometry.must_evict_for(layout.bytes) {
                        // Any frame in flight may draw from any entry.
                        self.deliver_all(on_frame)?;
                        self.geometry.evict_for(layout.bytes);
                    }
                    let start = Instant::now();
                    let uploader = Uploader {
                        device: &self.ctx.device,
                        queue: self.ctx.queue,
                        commands: self.upload_commands,
                        fence: self.upload_fence,
                    };
                    let (uploaded, prepare) =
                        geometry::upload(&self.ctx, scene, &layout, &uploader)?;
                    timings.prepare = prepare;
                    timings.upload = start.elapsed().saturating_sub(prepare);
                    self.geometry.insert(uploaded)
                }
            };

            let texture_sets = self.texture_sets(scene, settings.srgb, &mut timings, on_frame)?;

            let start = Instant::now();
            let lighting = EyeLighting::from_scene(scene);
            let base_key = PipelineKey {
                kind: PipelineKind::from(settings.shading.recipe().rate),
                lighting: LightingVariant::new(&lighting),
                vertex_colour: scene.objects.iter().any(|o| !o.mesh.colours.is_empty()),
                colour_format: Target::colour_format(settings.srgb),
                samples,
                faces: Faces::new(&scene.options),
                textures: TextureVariant::default(),
                instanced: false,
            };
            // One pipeline per texture variant and per-object GL state
            // present (the shade model's in `kind`); objects that share
            // both share a pipeline.
            let keys: Vec<PipelineKey> = scene
                .objects
                .iter()
                .zip(&recipes)
                .map(|(object, recipe)| {
                    let options = object.options(&scene.options);
                    PipelineKey {
                        kind: PipelineKind::from(recipe.rate),
                        textures: TextureVariant::of(&object.textures),
                        faces: Faces::new(&options),
                        lighting: base_key.lighting.for_object(&options),
                        ..base_key
                    }
                })
                .collect();
            let mut batches = batches(self.geometry.get(geometry), &keys, &texture_sets);
            if let Some(half) = half {
                batches = sort_last::half_of(&batches, half);
            }
            for batch in &mut batches {
                batch.pipeline = self.pipelines.get(&self.ctx, batch.key)?;
            }
            timings.draw_calls = batches.len() as u32;
            let overlay_passes = self.overlay_passes(&settings, samples)?;
            let overlay_frame = OverlayFrame::new(scene, lighting.lights.len());
            timings.pipelines = start.elapsed();

            self.check_object_count(scene.objects.len())?;
            let started = Instant::now();
            let key = SlotKey {
                width: settings.width,
                height: settings.height,
                samples,
                srgb: settings.srgb,
                objects: scene.objects.len().max(1),
                keep_depth: half.is_some(),
            };
            self.prepare_slot(slot, key)?;
            self.write_uniforms(slot, scene, &lighting)?;
            let geometry = self.geometry.get(geometry);
            let overlays = Overlays {
                passes: &overlay_passes,
                frame: &overlay_frame,
            };
            self.record(slot, &batches, &overlays, geometry, scene)?;
            // Everything the device needs is recorded or uploaded: a scene
            // handed over by value (and with it, if this was its last
            // reference, its meshes) is freed before the draw, not after.
            drop(item);
            self.submit(slot)?;
            self.slots[slot].pending = Some(Pending {
                index,
                timings,
                started,
                width: settings.width,
                height: settings.height,
                encoding: if settings.srgb {
                    Encoding::Srgb
                } else {
                    Encoding::Linear
                },
            });
        }
        self.deliver_all(on_frame)
    }

    /// Each object's texture descriptor set (`None` when untextured),
    /// uploading images on first use. Entries whose images were dropped,
    /// and the least recently used ones when the new images would take the
    /// cache past its budget (src/gpu/textures.rs), are freed first, after
    /// finishing every frame in flight (any of them may sample them).
    fn texture_sets<E: From<GpuError>>(
        &mut self,
        scene: &Scene,
        srgb: bool,
        timings: &mut Timings,
        on_frame: &mut impl FnMut(usize, RenderedImage, Timings) -> Result<(), E>,
    ) -> Result<Vec<Option<vk::DescriptorSet>>, E> {
        self.textures.begin_frame();
        if self.textures.must_evict_for(scene, srgb) {
            self.deliver_all(on_frame)?;
            self.textures.evict_for(scene, srgb);
        }
        let uploader = Uploader {
            device: &self.ctx.device,
            queue: self.ctx.queue,
            commands: self.upload_commands,
            fence: self.upload_fence,
        };
        let mut sets = Vec::with_capacity(scene.objects.len());
        for object in &scene.objects {
            if object.textures.is_empty() {
                sets.push(None);
                continue;
            }
            let (set, uploading) = self.textures.binding(
                &self.ctx,
                self.pipelines.texture_set_layout,
                &object.textures,
                srgb,
                &uploader,
            )?;
            timings.texture_upload += uploading;
            sets.push(Some(set));
        }
        Ok(sets)
    }

    /// The overlay draws a frame with these settings needs (none for most).
    fn overlay_passes(
        &mut self,
        settings: &RenderSettings,
        samples: vk::SampleCountFlags,
    ) -> Result<Vec<OverlayPass>, GpuError> {
        if settings.overlay.is_none() {
            return Ok(Vec::new());
        }
        let overlays = match &mut self.overlays {
            Some(o) => o,
            None => self
                .overlays
                .insert(OverlayPipelines::new(&self.ctx, self.pipelines.set_layout)?),
        };
        overlays.passes(
            &self.ctx,
            settings.overlay,
            Target::colour_format(settings.srgb),
            samples,
            (settings.width, settings.height),
        )
    }

    /// Hands on every frame in flight, oldest first.
    fn deliver_all<E: From<GpuError>>(
        &mut self,
        on_frame: &mut impl FnMut(usize, RenderedImage, Timings) -> Result<(), E>,
    ) -> Result<(), E> {
        let mut order: Vec<(usize, usize)> = (0..self.slots.len())
            .filter_map(|s| self.slots[s].pending.as_ref().map(|p| (p.index, s)))
            .collect();
        order.sort_unstable();
        for (_, slot) in order {
            self.deliver(slot, on_frame)?;
        }
        Ok(())
    }

    /// Waits for the slot's frame, if it has one in flight, reads it back
    /// and hands it to `on_frame`.
    fn deliver<E: From<GpuError>>(
        &mut self,
        slot: usize,
        on_frame: &mut impl FnMut(usize, RenderedImage, Timings) -> Result<(), E>,
    ) -> Result<(), E> {
        let Some(mut pending) = self.slots[slot].pending.take() else {
            return Ok(());
        };
        wait_for(&self.ctx.device, self.slots[slot].fence)?;
        pending.timings.draw = pending.started.elapsed();
        pending.timings.gpu_draw = self.gpu_draw_time(slot)?;
        let start = Instant::now();
        let resources = self.slots[slot]
            .resources
            .as_ref()
            .expect("a slot with a frame in flight has its resources");
        let len = pending.width as usize * pending.height as usize * 4;
        let pixels = resources.set.read(&resources.target.readback, len)?;
        if let Some(depth) = &resources.target.depth_readback {
            self.depth_out = Some(resources.set.read(depth, len)?);
        }
        pending.timings.readback = start.elapsed();
        let image = Image {
            width: pending.width,
            height: pending.height,
            pixels,
            encoding: pending.encoding,
        };
        on_frame(pending.index, image, pending.timings)
    }

    /// Waits for every frame in flight and forgets them (after an error).
    fn abandon_pending(&mut self) {
        for slot in &mut self.slots {
            if slot.pending.take().is_some() {
                let _ = wait_for(&self.ctx.device, slot.fence);
            }
        }
    }

    /// The device time between the slot's two timestamps.
    fn gpu_draw_time(&self, slot: usize) -> Result<Option<Duration>, GpuError> {
        let Some(pool) = self.queries else {
            return Ok(None);
        };
        let mut stamps = [0u64; 2];
        // SAFETY: both queries were written by the slot's submission, which
        // has completed (its fence was waited for).
        unsafe {
            self.ctx.device.get_query_pool_results(
                pool,
                2 * slot as u32,
                &mut stamps,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .call("vkGetQueryPoolResults")?;
        let bits = self.ctx.timestamp_valid_bits;
        let mask = if bits >= 64 {
            u64::MAX
        } else {
            (1u64 << bits) - 1
        };
        let ticks = (stamps[1] & mask).wrapping_sub(stamps[0] & mask) & mask;
        let ns = ticks as f64 * f64::from(self.ctx.limits.timestamp_period);
        Ok(Some(Duration::from_nanos(ns as u64)))
    }

    /// Refuses a scene whose object blocks do not fit in one storage
    /// buffer range of this device (at least 2^27 bytes, about 310,000
    /// objects, on any Vulkan device).
    fn check_object_count(&self, objects: usize) -> Result<(), GpuError> {
        let bytes = UniformLayout::new(&self.ctx).objects_bytes(objects);
        let max = u64::from(self.ctx.limits.max_storage_buffer_range);
        if bytes > max {
            return Err(GpuError::Unsupported(format!(
                "{objects} objects need {} MiB of object blocks; {} binds at most {} MiB in one storage buffer",
                bytes >> 20,
                self.ctx.device_name(),
                max >> 20
            )));
        }
        Ok(())
    }

    /// Makes sure the (idle) slot has a target of the right size and a
    /// uniform buffer big enough for the scene.
    fn prepare_slot(&mut self, slot: usize, key: SlotKey) -> Result<(), GpuError> {
        if self.slots[slot]
            .resources
            .as_ref()
            .is_some_and(|r| r.key == key)
        {
            return Ok(());
        }
        // Dropping the old set waits for this slot's fence (the only work
        // that used it) and frees it first, so two targets of a big size
        // never coexist in one slot.
        self.slots[slot].resources = None;
        let mut set = ResourceSet::new(&self.ctx, self.slots[slot].fence);
        let extent = vk::Extent2D {
            width: key.width,
            height: key.height,
        };
        let target = Target::new(
            &mut set,
            &self.ctx,
            extent,
            key.samples,
            key.srgb,
            key.keep_depth,
        )?;
        let layout = UniformLayout::new(&self.ctx);
        let uniforms = set.buffer(
            layout.bytes(key.objects),
            vk::BufferUsageFlags::UNIFORM_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
            vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT,
            vk::MemoryPropertyFlags::empty(),
            "the uniform buffer",
        )?;
        let sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER,
                descriptor_count: 1,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::STORAGE_BUFFER,
                descriptor_count: 1,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
                descriptor_count: 1,
            },
        ];
        let pool = set.descriptor_pool(
            &vk::DescriptorPoolCreateInfo::default()
                .max_sets(1)
                .pool_sizes(&sizes),
        )?;
        let layouts = [self.pipelines.set_layout];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&layouts);
        // SAFETY: the pool has room for exactly this set; freed with the pool.
        let descriptor_set = unsafe { self.ctx.device.allocate_descriptor_sets(&info) }
            .call("vkAllocateDescriptorSets")?[0];
        let scene_info = [vk::DescriptorBufferInfo {
            buffer: uniforms.buffer,
            offset: 0,
            range: layout.scene_size,
        }];
        let object_info = [vk::DescriptorBufferInfo {
            buffer: uniforms.buffer,
            offset: layout.objects_start,
            range: layout.objects_bytes(key.objects),
        }];
        // One block, moved to the drawn object by the dynamic offset.
        let drawn_info = [vk::DescriptorBufferInfo {
            buffer: uniforms.buffer,
            offset: layout.objects_start,
            range: layout.stride,
        }];
        let writes = [
            vk::WriteDescriptorSet::default()
                .dst_set(descriptor_set)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .buffer_info(&scene_info),
            vk::WriteDescriptorSet::default()
                .dst_set(descriptor_set)
                .dst_binding(1)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&object_info),
            vk::WriteDescriptorSet::default()
                .dst_set(descriptor_set)
                .dst_binding(2)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC)
                .buffer_info(&drawn_info),
        ];
        // SAFETY: the set and buffer are live, the ranges lie inside the
        // buffer, and no submission uses the set yet.
        unsafe { self.ctx.device.update_descriptor_sets(&writes, &[]) };
        self.slots[slot].resources = Some(SlotResources {
            key,
            target,
            uniforms,
            descriptor_set,
            set,
        });
        Ok(())
    }

    /// Writes the scene block and one object block per object, in scene
    /// order, into the (idle) slot's uniform buffer.
    fn write_uniforms(
        &self,
        slot: usize,
        scene: &Scene,
        lighting: &EyeLighting,
    ) -> Result<(), GpuError> {
        let resources = self.slots[slot]
            .resources
            .as_ref()
            .expect("prepare_slot ran first");
        let extent = resources.target.extent;
        let aspect = extent.width as f32 / extent.height as f32;
        let scene_block = SceneBlock::new(lighting, scene.camera.projection(aspect));
        let view = scene.camera.view().as_dmat4();
        let layout = UniformLayout::new(&self.ctx);
        let mut bytes = vec![0u8; layout.bytes(scene.objects.len()) as usize];
        bytes[..layout.scene_size as usize].copy_from_slice(bytemuck::bytes_of(&scene_block));
        let objects = &mut bytes[layout.objects_start as usize..];
        for (object, out) in scene
            .objects
            .iter()
            .zip(objects.chunks_exact_mut(layout.stride as usize))
        {
            let normals = object.options(&scene.options).normals;
            let transforms = ObjectTransforms::new(view, object.transform.as_dmat4(), normals);
            let block = ObjectBlock::new(
                &transforms,
                &EyeMaterial::from(&object.material),
                &EyeMaterial::from(&object.back_material),
            )
            .with_textures(&object.textures);
            out.copy_from_slice(bytemuck::bytes_of(&block));
        }
        resources.set.write(&resources.uniforms, 0, &bytes)
    }

    /// Records the slot's frame: the attachments' transitions, the draws
    /// and overlays inside one dynamic rendering, then the copy of the
    /// image into the slot's readback buffer.
    fn record(
        &self,
        slot: usize,
        batches: &[Batch],
        overlays: &Overlays<'_>,
        geometry: &SceneGeometry,
        scene: &Scene,
    ) -> Result<(), GpuError> {
        let device = &self.ctx.device;
        let cb = self.slots[slot].commands;
        let resources = self.slots[slot]
            .resources
            .as_ref()
            .expect("prepare_slot ran first");
        let target = &resources.target;
        let first_query = 2 * slot as u32;
        // SAFETY: the command buffer is idle (the slot's last frame was
        // waited for); every handle recorded is owned by the slot, the
        // geometry or texture cache or the renderer and lives until the
        // submission completes (the caches evict only when nothing is in
        // flight); the barriers order the layout transitions around the
        // rendering, the copy after it, and the host read after the copy.
        unsafe {
            begin(device, cb)?;
            if let Some(pool) = self.queries {
                device.cmd_reset_query_pool(cb, pool, first_query, 2);
                device.cmd_write_timestamp2(
                    cb,
                    vk::PipelineStageFlags2::TOP_OF_PIPE,
                    pool,
                    first_query,
                );
            }
            record_to_attachments(device, cb, target);
            record_begin_rendering(device, cb, target, scene.background);
            let buffer = geometry.buffer.as_ref().map(|b| b.buffer);
            if let Some(buffer) = buffer {
                self.record_batches(cb, buffer, batches, resources.descriptor_set);
            }
            if let Some(pipelines) = &self.overlays {
                let objects = resources.descriptor_set;
                record_overlays(
                    device, cb, buffer, batches, objects, pipelines, overlays, scene,
                );
            }
            device.cmd_end_rendering(cb);
            if let Some(pool) = self.queries {
                device.cmd_write_timestamp2(
                    cb,
                    vk::PipelineStageFlags2::ALL_GRAPHICS,
                    pool,
                    first_query + 1,
                );
            }
            record_readback(device, cb, target);
            device.end_command_buffer(cb).call("vkEndCommandBuffer")?;
        }
        Ok(())
    }

    /// Records the frame's draws, one per batch, binding only what changes
    /// from one batch to the next: set 0 (`objects`) again only where a
    /// draw reads its object's block at a new dynamic offset.
    ///
    /// # Safety
    /// `cb` is recording inside the frame's rendering; `buffer` holds every
    /// batch's data and `objects` is the slot's set 0, both outliving the
    /// submission.
    unsafe fn record_batches(
        &self,
        cb: vk::CommandBuffer,
        buffer: vk::Buffer,
        batches: &[Batch],
        objects: vk::DescriptorSet,
    ) {
        let device = &self.ctx.device;
        let stride = UniformLayout::new(&self.ctx).stride as u32;
        let mut bound_offset = None;
        let mut bound_pipeline = None;
        let mut bound_textures = None;
        let mut bound_draw = None;
        // SAFETY: guaranteed by the caller; the pipelines and texture sets
        // are live (owned by the renderer and its texture cache).
        unsafe {
            for batch in batches {
                let offset = if batch.reads_drawn_object() {
                    Some(batch.first * stride)
                } else {
                    // Any offset will do; keep what is bound.
                    bound_offset.or(Some(0))
                };
                if bound_offset != offset {
                    device.cmd_bind_descriptor_sets(
                        cb,
                        vk::PipelineBindPoint::GRAPHICS,
                        self.pipelines.layout,
                        0,
                        &[objects],
                        &[offset.unwrap_or(0)],
                    );
                    bound_offset = offset;
                }
                if bound_pipeline != Some(batch.pipeline) {
                    device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, batch.pipeline);
                    bound_pipeline = Some(batch.pipeline);
                }
                if let Some(set) = batch.texture_set.filter(|&s| bound_textures != Some(s)) {
                    device.cmd_bind_descriptor_sets(
                        cb,
                        vk::PipelineBindPoint::GRAPHICS,
                        self.pipelines.layout,
                        crate::shared_constants::TEXTURE_SET,
                        &[set],
                        &[],
                    );
                    bound_textures = Some(set);
                }
                let draw = &batch.draw;
                if bound_draw != Some(*draw) {
                    bind_mesh(device, cb, buffer, draw, true);
                    bound_draw = Some(*draw);
                }
                draw_instances(device, cb, batch);
            }
        }
    }

    /// Submits the slot's recorded frame, signalling its fence.
    fn submit(&self, slot: usize) -> Result<(), GpuError> {
        let Slot {
            commands, fence, ..
        } = self.slots[slot];
        submit(&self.ctx.device, self.ctx.queue, commands, fence)
    }
}

/// Binds a prepared mesh's vertex streams (the shading ones only when
/// `shading`: the overlays read positions alone) and its indices.
///
/// # Safety
/// `cb` is recording; `buffer` holds the draw's data.
unsafe fn bind_mesh(
    device: &ash::Device,
    cb: vk::CommandBuffer,
    buffer: vk::Buffer,
    draw: &Draw,
    shading: bool,
) {
    // SAFETY: guaranteed by the caller; the offsets lie inside the buffer
    // (geometry::Layout placed them).
    unsafe {
        device.cmd_bind_vertex_buffers(cb, 0, &[buffer], &[draw.vertex_offset]);
        if shading {
            if let Some(lit_at) = draw.lit_at_offset {
                device.cmd_bind_vertex_buffers(cb, 1, &[buffer], &[lit_at]);
            }
            if let Some(texcoords) = draw.texcoords_offset {
                device.cmd_bind_vertex_buffers(cb, TEXCOORD_BINDING, &[buffer], &[texcoords]);
            }
        }
        if let Some((at, index_type, _)) = draw.indices {
            device.cmd_bind_index_buffer(cb, buffer, at, index_type);
        }
    }
}

/// Draws a batch's instances of its bound mesh: instance i reads object
/// block `first + i` (gl_InstanceIndex counts from the first instance).
///
/// # Safety
/// `cb` is recording inside a rendering with the batch's mesh bound.
unsafe fn draw_instances(device: &ash::Device, cb: vk::CommandBuffer, batch: &Batch) {
    // SAFETY: guaranteed by the caller.
    unsafe {
        let (first, elements) = (batch.first_element, batch.elements);
        match batch.draw.indices {
            Some(_) => device.cmd_draw_indexed(cb, elements, batch.count, first, 0, batch.first),
            None => device.cmd_draw(cb, elements, batch.count, first, batch.first),
        }
    }
}

/// A frame's overlay passes and what they need of the frame.
struct Overlays<'a> {
    passes: &'a [OverlayPass],
    frame: &'a OverlayFrame,
}

/// The overlays over the shaded image: the same batches again as lines or
/// points (wireframe, dots), their vertex streams read as normals, then
/// the lights. `buffer` is the frame's geometry (`None`: no triangles).
///
/// # Safety
/// As [`Renderer::record_batches`]; the overlay pipelines are live.
#[allow(clippy::too_many_arguments)]
unsafe fn record_overlays(
    device: &ash::Device,
    cb: vk::CommandBuffer,
    buffer: Option<vk::Buffer>,
    batches: &[Batch],
    objects: vk::DescriptorSet,
    pipelines: &OverlayPipelines,
    overlays: &Overlays<'_>,
    scene: &Scene,
) {
    if overlays.passes.is_empty() {
        return;
    }
    let push = |push: &OverlayPush| {
        // SAFETY: `cb` is recording (the caller's promise) and the range
        // is the layout's.
        unsafe {
            device.cmd_push_constants(
                cb,
                pipelines.layout,
                vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                0,
                bytemuck::bytes_of(push),
            );
        }
    };
    // SAFETY: guaranteed by the caller; `objects` is the frame's set 0.
    // The overlay layout has a push constant range the shading layout
    // lacks, so the two are not compatible for set 0 and it is bound again.
    unsafe {
        device.cmd_bind_descriptor_sets(
            cb,
            vk::PipelineBindPoint::GRAPHICS,
            pipelines.layout,
            0,
            &[objects],
            &[0],
        );
        for pass in overlays.passes {
            device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, pass.pipeline);
            device.cmd_set_line_width(cb, pass.line_width);
            match pass.kind {
                OverlayKind::Wireframe | OverlayKind::Vertices => {
                    let Some(buffer) = buffer else { continue };
                    push(&pass.push);
                    for batch in batches {
                        bind_mesh(device, cb, buffer, &batch.draw, false);
                        draw_instances(device, cb, batch);
                    }
                }
                OverlayKind::VertexNormals | OverlayKind::FaceNormals => {
                    let Some(buffer) = buffer else { continue };
                    let faces = pass.kind == OverlayKind::FaceNormals;
                    // Indexed draws are the smooth (vertex-normal) meshes,
                    // unwelded ones the face-normal meshes, three vertices
                    // per triangle (PreparedSize::of).
                    for batch in batches.iter().filter(|b| b.draw.indices.is_none() == faces) {
                        let draw = &batch.draw;
                        let elements = if faces {
                            draw.vertex_count / 3
                        } else {
                            draw.vertex_count
                        };
                        device.cmd_bind_vertex_buffers(cb, 0, &[buffer], &[draw.vertex_offset]);
                        // The objects of a batch share the mesh, so its length.
                        let length =
                            Overlay::normal_length(&scene.objects[batch.first as usize].mesh);
                        for object in batch.first..batch.first + batch.count {
                            let object_push = OverlayPush {
                                normal_length: length,
                                object_index: object,
                                ..pass.push
                            };
                            push(&object_push);
                            device.cmd_draw(cb, 2, elements, 0, 0);
                        }
                    }
                }
                OverlayKind::Lights => {
                    let (vertices, lights) = overlays.frame.light_draw();
                    if lights == 0 {
                        continue;
                    }
                    let light_push = OverlayPush {
                        centre_radius: overlays.frame.centre_radius,
                        ..pass.push
                    };
                    push(&light_push);
                    device.cmd_draw(cb, vertices, lights, 0, 0);
                }
            }
        }
    }
}

/// Moves the frame's attachments into their rendering layouts. The slot's
/// previous frame finished before the host waited for its fence, so every
/// attachment starts from UNDEFINED: its old contents are cleared anyway.
///
/// # Safety
/// `cb` is recording, outside a rendering.
unsafe fn record_to_attachments(device: &ash::Device, cb: vk::CommandBuffer, target: &Target) {
    let colour_range = subresource_range(vk::ImageAspectFlags::COLOR);
    let to_attachment = |image| {
        vk::ImageMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::NONE)
            .src_access_mask(vk::AccessFlags2::NONE)
            .dst_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
            .dst_access_mask(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE)
            .old_layout(vk::ImageLayout::UNDEFINED)
            .new_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .image(image)
            .subresource_range(colour_range)
    };
    let mut barriers = vec![
        to_attachment(target.colour.image),
        vk::ImageMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::NONE)
            .src_access_mask(vk::AccessFlags2::NONE)
            .dst_stage_mask(
                vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS
                    | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
            )
            .dst_access_mask(
                vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ
                    | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
            )
            .old_layout(vk::ImageLayout::UNDEFINED)
            .new_layout(vk::ImageLayout::ATTACHMENT_OPTIMAL)
            .image(target.depth.image)
            .subresource_range(subresource_range(target.depth_aspect)),
    ];
    if let Some(resolved) = &target.resolved {
        barriers.push(to_attachment(resolved.image));
    }
    // SAFETY: guaranteed by the caller; the images are the target's.
    unsafe {
        device.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().image_memory_barriers(&barriers),
        );
    }
}

/// Begins the frame's rendering: colour cleared to `background` (resolved
/// when multisampled), depth cleared to 1, viewport and scissor the whole
/// target.
///
/// # Safety
/// `cb` is recording, outside a rendering, after [`record_to_attachments`].
unsafe fn record_begin_rendering(
    device: &ash::Device,
    cb: vk::CommandBuffer,
    target: &Target,
    background: glam::Vec4,
) {
    let clear = vk::ClearValue {
        color: vk::ClearColorValue {
            float32: background.to_array(),
        },
    };
    let mut colour_attachment = vk::RenderingAttachmentInfo::default()
        .image_view(target.colour.view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(clear);
    if let Some(resolved) = &target.resolved {
        colour_attachment = colour_attachment
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .resolve_mode(vk::ResolveModeFlags::AVERAGE)
            .resolve_image_view(resolved.view)
            .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL);
    }
    let colour_attachments = [colour_attachment];
    let depth_attachment = vk::RenderingAttachmentInfo::default()
        .image_view(target.depth.view)
        // ATTACHMENT_OPTIMAL (synchronization2, enabled) rather than
        // DEPTH_ATTACHMENT_OPTIMAL, which needs separateDepthStencilLayouts.
        .image_layout(vk::ImageLayout::ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(if target.depth_readback.is_some() {
            vk::AttachmentStoreOp::STORE
        } else {
            vk::AttachmentStoreOp::DONT_CARE
        })
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        });
    let area = vk::Rect2D {
        offset: vk::Offset2D { x: 0, y: 0 },
        extent: target.extent,
    };
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&colour_attachments)
        .depth_attachment(&depth_attachment);
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: target.extent.width as f32,
        height: target.extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    // SAFETY: guaranteed by the caller; the views are the target's.
    unsafe {
        device.cmd_begin_rendering(cb, &rendering);
        device.cmd_set_viewport(cb, 0, &[viewport]);
        device.cmd_set_scissor(cb, 0, &[area]);
    }
}

/// Copies the rendered (or resolved) image into the readback buffer and
/// makes it visible to the host. Row length 0: rows tightly packed, so odd
/// widths need no padding (4-byte texels keep every row 4-byte aligned).
///
/// # Safety
/// `cb` is recording, after the rendering ended.
unsafe fn record_readback(device: &ash::Device, cb: vk::CommandBuffer, target: &Target) {
    let to_transfer = [vk::ImageMemoryBarrier2::default()
        .src_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
        .src_access_mask(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE)
        .dst_stage_mask(vk::PipelineStageFlags2::COPY)
        .dst_access_mask(vk::AccessFlags2::TRANSFER_READ)
        .old_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .new_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
        .image(target.output().image)
        .subresource_range(subresource_range(vk::ImageAspectFlags::COLOR))];
    let region = whole_image_copy(vk::ImageAspectFlags::COLOR, target.extent);
    let to_host = [copied_for_the_host(target.readback.buffer)];
    // SAFETY: guaranteed by the caller; the image and buffer are the
    // target's, the region lies inside both.
    unsafe {
        device.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().image_memory_barriers(&to_transfer),
        );
        device.cmd_copy_image_to_buffer(
            cb,
            target.output().image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            target.readback.buffer,
            &[region],
        );
        device.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().buffer_memory_barriers(&to_host),
        );
        if let Some(depth) = &target.depth_readback {
            record_depth_readback(device, cb, target, depth);
        }
    }
}

/// Copies the depth image into `buffer` (4 bytes a pixel: the caller made
/// the target `D32_SFLOAT` and single sampled) and makes it visible to the
/// host.
///
/// # Safety
/// `cb` is recording, after the rendering ended; the depth image was
/// stored (`STORE`) and made with `TRANSFER_SRC`.
unsafe fn record_depth_readback(
    device: &ash::Device,
    cb: vk::CommandBuffer,
    target: &Target,
    buffer: &Buffer,
) {
    let to_transfer = [vk::ImageMemoryBarrier2::default()
        .src_stage_mask(vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS)
        .src_access_mask(vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE)
        .dst_stage_mask(vk::PipelineStageFlags2::COPY)
        .dst_access_mask(vk::AccessFlags2::TRANSFER_READ)
        .old_layout(vk::ImageLayout::ATTACHMENT_OPTIMAL)
        .new_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
        .image(target.depth.image)
        .subresource_range(subresource_range(target.depth_aspect))];
    let region = whole_image_copy(vk::ImageAspectFlags::DEPTH, target.extent);
    let to_host = [copied_for_the_host(buffer.buffer)];
    // SAFETY: guaranteed by the caller; the image and buffer are the
    // target's, the region lies inside both (4 bytes a texel both sides).
    unsafe {
        device.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().image_memory_barriers(&to_transfer),
        );
        device.cmd_copy_image_to_buffer(
            cb,
            target.depth.image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer.buffer,
            &[region],
        );
        device.cmd_pipeline_barrier2(
            cb,
            &vk::DependencyInfo::default().buffer_memory_barriers(&to_host),
        );
    }
}

/// Submits `cb` on `queue`, signalling `fence` (unsignalled or reset here).
fn submit(
    device: &ash::Device,
    queue: vk::Queue,
    cb: vk::CommandBuffer,
    fence: vk::Fence,
) -> Result<(), GpuError> {
    let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(cb)];
    let submit = [vk::SubmitInfo2::default().command_buffer_infos(&buffers)];
    // SAFETY: the fence is not in use by a pending submission (its last
    // one was waited for); the command buffer was fully recorded; the queue
    // is used only from the renderer's thread.
    unsafe {
        device.reset_fences(&[fence]).call("vkResetFences")?;
        let result = device.queue_submit2(queue, &submit, fence);
        if result.is_err() {
            // The fence was reset but nothing will signal it; an empty
            // submission does, so the resource set it guards can still be
            // freed. If this fails too the device is lost and waits return.
            let _ = device.queue_submit2(queue, &[], fence);
        }
        result.call("vkQueueSubmit2")
    }
}

/// Waits for `fence`, turning a stuck device into an error.
fn wait_for(device: &ash::Device, fence: vk::Fence) -> Result<(), GpuError> {
    // SAFETY: the fence belongs to this device.
    match unsafe { device.wait_for_fences(&[fence], true, FENCE_TIMEOUT_NS) } {
        Ok(()) => Ok(()),
        Err(vk::Result::TIMEOUT) => Err(GpuError::Timeout {
            seconds: FENCE_TIMEOUT_NS / 1_000_000_000,
        }),
        Err(result) => Err(super::conv::vulkan_error("vkWaitForFences", result)),
    }
}

/// Begins one-time recording into an idle command buffer.
///
/// # Safety
/// `cb` must not be pending execution.
unsafe fn begin(device: &ash::Device, cb: vk::CommandBuffer) -> Result<(), GpuError> {
    let info =
        vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
    // SAFETY: guaranteed by the caller; the pool allows implicit reset.
    unsafe { device.begin_command_buffer(cb, &info) }.call("vkBeginCommandBuffer")
}

/// The renderer's upload command buffer and fence, for staging copies.
struct Uploader<'a> {
    device: &'a ash::Device,
    queue: vk::Queue,
    commands: vk::CommandBuffer,
    fence: vk::Fence,
}

impl Submitter for Uploader<'_> {
    fn submit_once(
        &self,
        record: &mut dyn FnMut(&ash::Device, vk::CommandBuffer),
    ) -> Result<(), GpuError> {
        // SAFETY: the upload command buffer is idle: every use of it is
        // waited for before submit_once returns.
        unsafe { begin(self.device, self.commands)? };
        record(self.device, self.commands);
        // SAFETY: recording began above.
        unsafe { self.device.end_command_buffer(self.commands) }.call("vkEndCommandBuffer")?;
        submit(self.device, self.queue, self.commands, self.fence)?;
        wait_for(self.device, self.fence)
    }

    fn fence(&self) -> vk::Fence {
        self.fence
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // SAFETY: after waiting for idle nothing uses these objects; each is
        // destroyed once (the pool frees its command buffers), before the
        // Context field drops and destroys the device. Null handles (from a
        // failed `new`) are ignored by the destroy functions.
        unsafe {
            let _ = self.ctx.device.device_wait_idle();
            self.geometry.clear();
            self.textures.clear();
            let device = &self.ctx.device;
            for slot in self.slots.drain(..) {
                drop(slot.resources);
                device.destroy_fence(slot.fence, None);
            }
            if let Some(pool) = self.queries.take() {
                device.destroy_query_pool(pool, None);
            }
            device.destroy_fence(self.upload_fence, None);
            device.destroy_command_pool(self.command_pool, None);
            if let Some(mut overlays) = self.overlays.take() {
                overlays.destroy(device);
            }
            self.pipelines.destroy(device);
        }
    }
}

/// A copy of one aspect of a whole single-level image, tightly packed from
/// the start of a buffer.
fn whole_image_copy(aspect: vk::ImageAspectFlags, extent: vk::Extent2D) -> vk::BufferImageCopy {
    vk::BufferImageCopy {
        buffer_offset: 0,
        buffer_row_length: 0,
        buffer_image_height: 0,
        image_subresource: vk::ImageSubresourceLayers {
            aspect_mask: aspect,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        },
        image_offset: vk::Offset3D { x: 0, y: 0, z: 0 },
        image_extent: vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        },
    }
}

/// Makes a copy's writes to `buffer` visible to the host's reads.
fn copied_for_the_host(buffer: vk::Buffer) -> vk::BufferMemoryBarrier2<'static> {
    vk::BufferMemoryBarrier2::default()
        .src_stage_mask(vk::PipelineStageFlags2::COPY)
        .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
        .dst_stage_mask(vk::PipelineStageFlags2::HOST)
        .dst_access_mask(vk::AccessFlags2::HOST_READ)
        .buffer(buffer)
        .offset(0)
        .size(vk::WHOLE_SIZE)
}
