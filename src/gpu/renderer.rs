//! One render, start to finish: prepare meshes, upload, draw offscreen,
//! copy the image into host memory.

use std::time::{Duration, Instant};

use ash::vk;

use super::memory::{subresource_range, Buffer, FrameResources};
use super::pipelines::{PipelineKind, Pipelines};
use super::target::Target;
use super::uniforms::{LightingVariant, ObjectBlock, SceneBlock};
use super::{Context, GpuError, VkContext};
use crate::lighting::{EyeLighting, EyeMaterial, ObjectTransforms};
use crate::scene::Scene;
use crate::shading::{prepare, PreparedMesh, ShadingModel};

/// No render on any device shadelab supports takes this long; reaching it
/// means the driver is stuck, and an error beats a hang.
const FENCE_TIMEOUT_NS: u64 = 600_000_000_000;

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
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 512,
            height: 512,
            samples: 1,
            srgb: false,
            shading: ShadingModel::Phong,
        }
    }
}

/// A rendered image: RGBA8, rows top to bottom, tightly packed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RenderedImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes.
    pub pixels: Vec<u8>,
}

impl RenderedImage {
    /// The RGBA value at column `x`, row `y` (row 0 is the top).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.pixels[i],
            self.pixels[i + 1],
            self.pixels[i + 2],
            self.pixels[i + 3],
        ]
    }
}

/// Wall-clock time of each stage of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Mesh preparation on the CPU (faceting, centroids).
    pub prepare: Duration,
    /// Pipeline creation (zero when already built by this renderer).
    pub pipelines: Duration,
    /// Buffer creation and upload through the staging buffer.
    pub upload: Duration,
    /// Recording, submitting and waiting for the draw. On lavapipe this
    /// includes the shaders' JIT compilation on first use.
    pub draw: Duration,
    /// Copy to the host-visible buffer and reading it out.
    pub readback: Duration,
    /// The draw on the device's own clock (timestamp queries around the
    /// rendering), when the queue supports timestamps.
    pub gpu_draw: Option<Duration>,
}

/// Renders scenes with one [`Context`].
pub struct Renderer {
    pipelines: Pipelines,
    command_pool: vk::CommandPool,
    upload_commands: vk::CommandBuffer,
    draw_commands: vk::CommandBuffer,
    copy_commands: vk::CommandBuffer,
    fence: vk::Fence,
    // Declared last so that it drops after Renderer::drop has destroyed
    // everything made from its device.
    ctx: Context,
}

impl Renderer {
    /// Creates the layouts, command buffers and fence on `ctx`.
    pub fn new(ctx: Context) -> Result<Self, GpuError> {
        let mut pipelines = Pipelines::new(&ctx)?;
        let made = Self::command_objects(&ctx);
        match made {
            Ok((command_pool, [upload_commands, draw_commands, copy_commands], fence)) => {
                Ok(Renderer {
                    pipelines,
                    command_pool,
                    upload_commands,
                    draw_commands,
                    copy_commands,
                    fence,
                    ctx,
                })
            }
            Err(e) => {
                // SAFETY: nothing has used the layouts yet; destroyed once.
                unsafe { pipelines.destroy(&ctx.device) };
                Err(e)
            }
        }
    }

    fn command_objects(
        ctx: &Context,
    ) -> Result<(vk::CommandPool, [vk::CommandBuffer; 3], vk::Fence), GpuError> {
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(ctx.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a valid create-info; destroyed in Renderer::drop or below.
        let pool =
            unsafe { ctx.device.create_command_pool(&info, None) }.call("vkCreateCommandPool")?;
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(3);
        // SAFETY: `pool` is live; buffers are freed with the pool.
        let buffers = unsafe { ctx.device.allocate_command_buffers(&info) };
        // SAFETY: a valid create-info.
        let fence = unsafe {
            ctx.device
                .create_fence(&vk::FenceCreateInfo::default(), None)
        };
        match (buffers, fence) {
            (Ok(b), Ok(f)) => Ok((pool, [b[0], b[1], b[2]], f)),
            (b, f) => {
                // SAFETY: error path: destroy what exists, once, unused.
                unsafe {
                    if let Ok(f) = f {
                        ctx.device.destroy_fence(f, None);
                    }
                    ctx.device.destroy_command_pool(pool, None);
                }
                let result = b.err().or(f.err()).unwrap_or(vk::Result::ERROR_UNKNOWN);
                Err(GpuError::Vulkan {
                    call: "vkAllocateCommandBuffers/vkCreateFence",
                    result,
                })
            }
        }
    }

    /// The context this renderer draws with.
    pub fn context(&self) -> &Context {
        &self.ctx
    }

    /// Checks the size and sample count against the device's limits.
    pub fn check_settings(
        &self,
        settings: &RenderSettings,
    ) -> Result<vk::SampleCountFlags, GpuError> {
        let max = Target::max_side(&self.ctx);
        let (width, height) = (settings.width, settings.height);
        if width == 0 || height == 0 || width > max || height > max {
            return Err(GpuError::InvalidSize { width, height, max });
        }
        let supported = Target::sample_counts(&self.ctx);
        let flag = vk::SampleCountFlags::from_raw(settings.samples);
        if !settings.samples.is_power_of_two() || settings.samples > 64 || !supported.contains(flag)
        {
            let list: Vec<String> = (0..7)
                .map(|b| 1u32 << b)
                .filter(|n| supported.as_raw() & n != 0)
                .map(|n| n.to_string())
                .collect();
            return Err(GpuError::Unsupported(format!(
                "{} samples per pixel are not supported by {}; it supports {}",
                settings.samples,
                self.ctx.device_name(),
                list.join(", ")
            )));
        }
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

    /// Renders `scene` and reads the image back.
    pub fn render(
        &mut self,
        scene: &Scene,
        settings: &RenderSettings,
    ) -> Result<(RenderedImage, Timings), GpuError> {
        scene.validate()?;
        let samples = self.check_settings(settings)?;
        let extent = vk::Extent2D {
            width: settings.width,
            height: settings.height,
        };
        let mut timings = Timings::default();

        let start = Instant::now();
        let recipe = settings.shading.recipe();
        let meshes: Vec<PreparedMesh> = scene
            .objects
            .iter()
            .map(|o| prepare(&o.mesh, recipe))
            .collect();
        timings.prepare = start.elapsed();

        let start = Instant::now();
        let colour_format = Target::colour_format(settings.srgb);
        let lighting = LightingVariant::new(&EyeLighting::from_scene(scene));
        let pipeline = self.pipelines.get(
            &self.ctx,
            PipelineKind::from(recipe.rate),
            lighting,
            colour_format,
            samples,
        )?;
        timings.pipelines = start.elapsed();

        let mut frame = FrameResources::new(&self.ctx);
        let start = Instant::now();
        let geometry = self.upload(&mut frame, &meshes)?;
        timings.upload = start.elapsed();

        let start = Instant::now();
        let target = Target::new(&mut frame, &self.ctx, extent, samples, settings.srgb)?;
        let descriptors = self.uniforms(&mut frame, scene, extent)?;
        self.record_draw(&target, pipeline, &geometry, &descriptors, scene)?;
        self.submit_and_wait(self.draw_commands)?;
        timings.draw = start.elapsed();

        let start = Instant::now();
        self.record_copy(&target)?;
        self.submit_and_wait(self.copy_commands)?;
        let pixels = frame.read(&target.readback, target.readback.size as usize)?;
        timings.readback = start.elapsed();
        Ok((
            RenderedImage {
                width: settings.width,
                height: settings.height,
                pixels,
            },
            timings,
        ))
    }

    /// Renders a sequence of frames, handing each image to `on_frame` with
    /// its index in `frames`, in order. Every frame is rendered exactly as
    /// [`Renderer::render`] would render it alone.
    pub fn render_many<S, E>(
        &mut self,
        frames: impl IntoIterator<Item = (S, RenderSettings)>,
        mut on_frame: impl FnMut(usize, RenderedImage, Timings) -> Result<(), E>,
    ) -> Result<(), E>
    where
        S: std::borrow::Borrow<Scene>,
        E: From<GpuError>,
    {
        for (index, (scene, settings)) in frames.into_iter().enumerate() {
            let (image, timings) = self.render(scene.borrow(), &settings)?;
            on_frame(index, image, timings)?;
        }
        Ok(())
    }

    /// Copies every mesh into one vertex and one index buffer in
    /// device-local memory, through a host-visible staging buffer.
    fn upload(
        &self,
        frame: &mut FrameResources<'_>,
        meshes: &[PreparedMesh],
    ) -> Result<Geometry, GpuError> {
        let mut vertex_bytes = Vec::new();
        let mut index_bytes = Vec::new();
        let mut draws = Vec::with_capacity(meshes.len());
        for mesh in meshes {
            draws.push(Draw {
                vertex_offset: vertex_bytes.len() as u64,
                index_offset: index_bytes.len() as u64,
                index_count: mesh.indices.len() as u32,
            });
            vertex_bytes.extend_from_slice(bytemuck::cast_slice(&mesh.vertices));
            index_bytes.extend_from_slice(bytemuck::cast_slice(&mesh.indices));
        }
        if index_bytes.is_empty() {
            return Ok(Geometry {
                vertices: None,
                indices: None,
                draws,
            });
        }
        let staging_len = (vertex_bytes.len() + index_bytes.len()) as u64;
        let staging = frame.buffer(
            staging_len,
            vk::BufferUsageFlags::TRANSFER_SRC,
            vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT,
            vk::MemoryPropertyFlags::empty(),
            "the staging buffer",
        )?;
        frame.write(&staging, 0, &vertex_bytes)?;
        frame.write(&staging, vertex_bytes.len() as u64, &index_bytes)?;
        let local = vk::MemoryPropertyFlags::DEVICE_LOCAL;
        let none = vk::MemoryPropertyFlags::empty();
        let dst = vk::BufferUsageFlags::TRANSFER_DST;
        let vertices = frame.buffer(
            vertex_bytes.len() as u64,
            vk::BufferUsageFlags::VERTEX_BUFFER | dst,
            local,
            none,
            "the vertex buffer",
        )?;
        let indices = frame.buffer(
            index_bytes.len() as u64,
            vk::BufferUsageFlags::INDEX_BUFFER | dst,
            local,
            none,
            "the index buffer",
        )?;

        let device = &self.ctx.device;
        let cb = self.upload_commands;
        // SAFETY: the command buffer is not in use (every submit is waited
        // for); the copies stay inside the buffers, which were sized from the
        // same byte vectors; the barrier makes the copies visible to vertex
        // input in later submissions.
        unsafe {
            begin(device, cb)?;
            device.cmd_copy_buffer(
                cb,
                staging.buffer,
                vertices.buffer,
                &[vk::BufferCopy {
                    src_offset: 0,
                    dst_offset: 0,
                    size: vertices.size,
                }],
            );
            device.cmd_copy_buffer(
                cb,
                staging.buffer,
                indices.buffer,
                &[vk::BufferCopy {
                    src_offset: vertices.size,
                    dst_offset: 0,
                    size: indices.size,
                }],
            );
            let barriers = [vertices, indices].map(|b| {
                vk::BufferMemoryBarrier2::default()
                    .src_stage_mask(vk::PipelineStageFlags2::COPY)
                    .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                    .dst_stage_mask(
                        vk::PipelineStageFlags2::VERTEX_ATTRIBUTE_INPUT
                            | vk::PipelineStageFlags2::INDEX_INPUT,
                    )
                    .dst_access_mask(
                        vk::AccessFlags2::VERTEX_ATTRIBUTE_READ | vk::AccessFlags2::INDEX_READ,
                    )
                    .buffer(b.buffer)
                    .offset(0)
                    .size(vk::WHOLE_SIZE)
            });
            device.cmd_pipeline_barrier2(
                cb,
                &vk::DependencyInfo::default().buffer_memory_barriers(&barriers),
            );
            device.end_command_buffer(cb).call("vkEndCommandBuffer")?;
        }
        self.submit_and_wait(cb)?;
        Ok(Geometry {
            vertices: Some(vertices),
            indices: Some(indices),
            draws,
        })
    }

    /// Writes the scene block and one object block per object into a
    /// host-visible uniform buffer and points a descriptor set at it.
    fn uniforms(
        &self,
        frame: &mut FrameResources<'_>,
        scene: &Scene,
        extent: vk::Extent2D,
    ) -> Result<Descriptors, GpuError> {
        let lighting = EyeLighting::from_scene(scene);
        let aspect = extent.width as f32 / extent.height as f32;
        let scene_block = SceneBlock::new(&lighting, scene.camera.projection(aspect));
        let view = scene.camera.view().as_dmat4();

        let align = self.ctx.limits.min_uniform_buffer_offset_alignment.max(16);
        let round_up = |n: u64| n.div_ceil(align) * align;
        let scene_size = std::mem::size_of::<SceneBlock>() as u64;
        let object_size = std::mem::size_of::<ObjectBlock>() as u64;
        let objects_start = round_up(scene_size);
        let stride = round_up(object_size);
        let total = objects_start + stride * scene.objects.len().max(1) as u64;
        let buffer = frame.buffer(
            total,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT,
            vk::MemoryPropertyFlags::empty(),
            "the uniform buffer",
        )?;
        let mut bytes = vec![0u8; total as usize];
        bytes[..scene_size as usize].copy_from_slice(bytemuck::bytes_of(&scene_block));
        let mut offsets = Vec::with_capacity(scene.objects.len());
        for (i, object) in scene.objects.iter().enumerate() {
            let transforms = ObjectTransforms::new(view, object.transform.as_dmat4());
            let block = ObjectBlock::new(
                &transforms,
                &EyeMaterial::from(&object.material),
                &EyeMaterial::from(&object.back_material),
            );
            let offset = objects_start + stride * i as u64;
            bytes[offset as usize..(offset + object_size) as usize]
                .copy_from_slice(bytemuck::bytes_of(&block));
            offsets.push(offset as u32);
        }
        frame.write(&buffer, 0, &bytes)?;

        let sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER,
                descriptor_count: 1,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
                descriptor_count: 1,
            },
        ];
        let pool = frame.descriptor_pool(
            &vk::DescriptorPoolCreateInfo::default()
                .max_sets(1)
                .pool_sizes(&sizes),
        )?;
        let layouts = [self.pipelines.set_layout];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&layouts);
        // SAFETY: the pool has room for exactly this set; freed with the pool.
        let set = unsafe { self.ctx.device.allocate_descriptor_sets(&info) }
            .call("vkAllocateDescriptorSets")?[0];
        let scene_info = [vk::DescriptorBufferInfo {
            buffer: buffer.buffer,
            offset: 0,
            range: scene_size,
        }];
        let object_info = [vk::DescriptorBufferInfo {
            buffer: buffer.buffer,
            offset: 0,
            range: object_size,
        }];
        let writes = [
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .buffer_info(&scene_info),
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(1)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC)
                .buffer_info(&object_info),
        ];
        // SAFETY: the set and buffer are live and the ranges lie inside the buffer.
        unsafe { self.ctx.device.update_descriptor_sets(&writes, &[]) };
        Ok(Descriptors {
            set,
            object_offsets: offsets,
        })
    }

    fn record_draw(
        &self,
        target: &Target,
        pipeline: vk::Pipeline,
        geometry: &Geometry,
        descriptors: &Descriptors,
        scene: &Scene,
    ) -> Result<(), GpuError> {
        let device = &self.ctx.device;
        let cb = self.draw_commands;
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
                .new_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .image(target.depth.image)
                .subresource_range(subresource_range(target.depth_aspect)),
        ];
        if let Some(resolved) = &target.resolved {
            barriers.push(to_attachment(resolved.image));
        }

        let bg = scene.background;
        let clear = vk::ClearValue {
            color: vk::ClearColorValue {
                float32: [bg.x, bg.y, bg.z, bg.w],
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
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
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
        let to_transfer = [vk::ImageMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::COPY)
            .dst_access_mask(vk::AccessFlags2::TRANSFER_READ)
            .old_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .new_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
            .image(target.output().image)
            .subresource_range(colour_range)];

        // SAFETY: the command buffer is idle (every submit is waited for);
        // every handle recorded is owned by `frame` or the renderer and lives
        // until the submission completes; the barriers order the layout
        // transitions before and after the rendering that uses them.
        unsafe {
            begin(device, cb)?;
            device.cmd_pipeline_barrier2(
                cb,
                &vk::DependencyInfo::default().image_memory_barriers(&barriers),
            );
            device.cmd_begin_rendering(cb, &rendering);
            device.cmd_set_viewport(cb, 0, &[viewport]);
            device.cmd_set_scissor(cb, 0, &[area]);
            if let (Some(vertices), Some(indices)) = (&geometry.vertices, &geometry.indices) {
                device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, pipeline);
                for (draw, &offset) in geometry.draws.iter().zip(&descriptors.object_offsets) {
                    if draw.index_count == 0 {
                        continue;
                    }
                    device.cmd_bind_descriptor_sets(
                        cb,
                        vk::PipelineBindPoint::GRAPHICS,
                        self.pipelines.layout,
                        0,
                        &[descriptors.set],
                        &[offset],
                    );
                    device.cmd_bind_vertex_buffers(
                        cb,
                        0,
                        &[vertices.buffer],
                        &[draw.vertex_offset],
                    );
                    device.cmd_bind_index_buffer(
                        cb,
                        indices.buffer,
                        draw.index_offset,
                        vk::IndexType::UINT32,
                    );
                    device.cmd_draw_indexed(cb, draw.index_count, 1, 0, 0, 0);
                }
            }
            device.cmd_end_rendering(cb);
            device.cmd_pipeline_barrier2(
                cb,
                &vk::DependencyInfo::default().image_memory_barriers(&to_transfer),
            );
            device.end_command_buffer(cb).call("vkEndCommandBuffer")?;
        }
        Ok(())
    }

    fn record_copy(&self, target: &Target) -> Result<(), GpuError> {
        let device = &self.ctx.device;
        let cb = self.copy_commands;
        // Row length 0: rows tightly packed, so odd widths need no padding
        // (4-byte texels keep every row 4-byte aligned).
        let region = vk::BufferImageCopy {
            buffer_offset: 0,
            buffer_row_length: 0,
            buffer_image_height: 0,
            image_subresource: vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            },
            image_offset: vk::Offset3D { x: 0, y: 0, z: 0 },
            image_extent: vk::Extent3D {
                width: target.extent.width,
                height: target.extent.height,
                depth: 1,
            },
        };
        let to_host = [vk::BufferMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)
            .buffer(target.readback.buffer)
            .offset(0)
            .size(vk::WHOLE_SIZE)];
        // SAFETY: as in record_draw; the image is in TRANSFER_SRC_OPTIMAL
        // (transitioned at the end of the draw submission, which precedes
        // this one on the same queue), and the host barrier makes the copy
        // visible to the map and read that follow the fence wait.
        unsafe {
            begin(device, cb)?;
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
            device.end_command_buffer(cb).call("vkEndCommandBuffer")?;
        }
        Ok(())
    }

    fn submit_and_wait(&self, cb: vk::CommandBuffer) -> Result<(), GpuError> {
        let device = &self.ctx.device;
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(cb)];
        let submit = [vk::SubmitInfo2::default().command_buffer_infos(&buffers)];
        // SAFETY: the fence is unsignalled or reset here and not in use; the
        // command buffer was fully recorded; the queue is used only from
        // this thread.
        unsafe {
            device.reset_fences(&[self.fence]).call("vkResetFences")?;
            device
                .queue_submit2(self.ctx.queue, &submit, self.fence)
                .call("vkQueueSubmit2")?;
            match device.wait_for_fences(&[self.fence], true, FENCE_TIMEOUT_NS) {
                Ok(()) => Ok(()),
                Err(vk::Result::TIMEOUT) => Err(GpuError::Timeout {
                    seconds: FENCE_TIMEOUT_NS / 1_000_000_000,
                }),
                Err(result) => Err(GpuError::Vulkan {
                    call: "vkWaitForFences",
                    result,
                }),
            }
        }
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

/// Where each object's vertices and indices lie in the shared buffers.
struct Geometry {
    vertices: Option<Buffer>,
    indices: Option<Buffer>,
    draws: Vec<Draw>,
}

struct Draw {
    vertex_offset: u64,
    index_offset: u64,
    index_count: u32,
}

struct Descriptors {
    set: vk::DescriptorSet,
    object_offsets: Vec<u32>,
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // SAFETY: after waiting for idle nothing uses these objects; each is
        // destroyed once (the pool frees its command buffers), before the
        // Context field drops and destroys the device.
        unsafe {
            let _ = self.ctx.device.device_wait_idle();
            self.ctx.device.destroy_fence(self.fence, None);
            self.ctx
                .device
                .destroy_command_pool(self.command_pool, None);
            self.pipelines.destroy(&self.ctx.device);
        }
    }
}
