//! Teaching overlays: the triangle edges (wireframe) and the vertices (dots)
//! of the mesh as it was rendered, drawn over the shaded image in the same
//! render pass.
//!
//! Exact by construction: the overlay draws the very vertex buffer and draw
//! ranges the shading model used (faceted or smooth, indexed or not), with
//! the polygon mode LINE or POINT instead of FILL and the same transform in
//! the vertex shader, so every line lies on an edge the rasteriser drew.
//!
//! Depth-tested against the shaded surface (LESS_OR_EQUAL, no depth writes)
//! with a slope-scaled depth bias towards the viewer: only the edges and
//! vertices of the visible surface show, as a hidden-line drawing does, and
//! a line never loses to the triangle it bounds. The bias is per polygon, so
//! it follows the triangle's slope in depth and holds at grazing angles.

use std::collections::HashMap;
use std::fmt;
use std::mem::offset_of;

use ash::vk;

use super::shaders;
use super::{Context, GpuError, VkContext};
use crate::shading::ShadedVertex;

/// Which overlays a render draws over the shaded image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Overlay {
    /// The triangle edges, as lines.
    pub wireframe: bool,
    /// The vertices, as round dots.
    pub vertices: bool,
}

impl Overlay {
    /// No overlay: the plain render.
    pub const NONE: Overlay = Overlay {
        wireframe: false,
        vertices: false,
    };

    /// Whether nothing is drawn over the image.
    pub fn is_none(&self) -> bool {
        !self.wireframe && !self.vertices
    }

    /// Colour of the wireframe (RGBA8, stored as is in a linear target): a
    /// light cyan that stays visible on the dark unlit side and on a white
    /// highlight alike.
    pub const WIREFRAME_COLOUR: [u8; 4] = [51, 217, 255, 255];
    /// Colour of the vertex dots (RGBA8): a yellow apart from the
    /// wireframe's cyan and from the built-in scene's red.
    pub const VERTEX_COLOUR: [u8; 4] = [255, 230, 0, 255];

    /// Line width in pixels for an image: 1 at 512 pixels, growing with the
    /// image so a projected image keeps the same look.
    pub fn line_width(width: u32, height: u32) -> f32 {
        (width.min(height) as f32 / 512.0).round().max(1.0)
    }

    /// Diameter of a vertex dot in pixels for an image: 6 at 512 pixels.
    pub fn point_size(width: u32, height: u32) -> f32 {
        (width.min(height) as f32 / 85.0).round().max(3.0)
    }
}

impl std::str::FromStr for Overlay {
    type Err = String;

    /// `wireframe`, `vertices`, both comma-separated, or `none`.
    fn from_str(s: &str) -> Result<Self, String> {
        let mut overlay = Overlay::NONE;
        if s.trim().eq_ignore_ascii_case("none") {
            return Ok(overlay);
        }
        for part in s.split(',') {
            match part.trim().to_ascii_lowercase().as_str() {
                "wireframe" | "wire" | "edges" => overlay.wireframe = true,
                "vertices" | "vertex" | "points" => overlay.vertices = true,
                other => {
                    return Err(format!(
                        "unknown overlay '{other}': expected wireframe, vertices (comma-separated) or none"
                    ))
                }
            }
        }
        Ok(overlay)
    }
}

impl fmt::Display for Overlay {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.wireframe, self.vertices) {
            (false, false) => f.write_str("none"),
            (true, false) => f.write_str("wireframe"),
            (false, true) => f.write_str("vertices"),
            (true, true) => f.write_str("wireframe,vertices"),
        }
    }
}

/// The push constants of shaders/overlay.vert and overlay.frag.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct OverlayPush {
    pub colour: [f32; 4],
    pub point_size: f32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct OverlayKey {
    points: bool,
    colour_format: vk::Format,
    samples: vk::SampleCountFlags,
}

/// One overlay draw over a frame: its pipeline, push constants and width.
#[derive(Clone, Copy)]
pub(crate) struct OverlayPass {
    pub pipeline: vk::Pipeline,
    pub push: OverlayPush,
    pub line_width: f32,
}

/// The overlay pipelines and their layout (the shading pipelines' set
/// layout plus the push constants). Destroyed by [`OverlayPipelines::destroy`].
pub(crate) struct OverlayPipelines {
    pub layout: vk::PipelineLayout,
    built: HashMap<OverlayKey, vk::Pipeline>,
}

impl OverlayPipelines {
    /// Creates the layout over the shading pipelines' descriptor set layout.
    pub fn new(ctx: &Context, set_layout: vk::DescriptorSetLayout) -> Result<Self, GpuError> {
        let set_layouts = [set_layout];
        let ranges = [vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
            offset: 0,
            size: std::mem::size_of::<OverlayPush>() as u32,
        }];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&set_layouts)
            .push_constant_ranges(&ranges);
        // SAFETY: a valid create-info over a live set layout; destroyed in
        // OverlayPipelines::destroy.
        let layout = unsafe { ctx.device.create_pipeline_layout(&info, None) }
            .call("vkCreatePipelineLayout")?;
        Ok(OverlayPipelines {
            layout,
            built: HashMap::new(),
        })
    }

    /// The passes drawing `overlay` on a target of this format, sample count
    /// and size, building pipelines on first use.
    pub fn passes(
        &mut self,
        ctx: &Context,
        overlay: Overlay,
        colour_format: vk::Format,
        samples: vk::SampleCountFlags,
        (width, height): (u32, u32),
    ) -> Result<Vec<OverlayPass>, GpuError> {
        if overlay.is_none() {
            return Ok(Vec::new());
        }
        if ctx.features.fill_mode_non_solid != vk::TRUE {
            return Err(GpuError::Unsupported(format!(
                "overlays need the fillModeNonSolid feature, which {} lacks",
                ctx.device_name()
            )));
        }
        let line_width = if ctx.features.wide_lines == vk::TRUE {
            Overlay::line_width(width, height).clamp(
                ctx.limits.line_width_range[0],
                ctx.limits.line_width_range[1],
            )
        } else {
            1.0
        };
        let point_size = if ctx.features.large_points == vk::TRUE {
            Overlay::point_size(width, height).clamp(
                ctx.limits.point_size_range[0],
                ctx.limits.point_size_range[1],
            )
        } else {
            1.0
        };
        let mut passes = Vec::new();
        for (wanted, points, colour) in [
            (overlay.wireframe, false, Overlay::WIREFRAME_COLOUR),
            (overlay.vertices, true, Overlay::VERTEX_COLOUR),
        ] {
            if !wanted {
                continue;
            }
            let key = OverlayKey {
                points,
                colour_format,
                samples,
            };
            let pipeline = match self.built.get(&key) {
                Some(&p) => p,
                None => {
                    let p = self.build(ctx, key)?;
                    self.built.insert(key, p);
                    p
                }
            };
            passes.push(OverlayPass {
                pipeline,
                // k/255 converts back to exactly k in a UNORM target.
                push: OverlayPush {
                    colour: colour.map(|c| f32::from(c) / 255.0),
                    point_size,
                },
                line_width,
            });
        }
        Ok(passes)
    }

    fn build(&self, ctx: &Context, key: OverlayKey) -> Result<vk::Pipeline, GpuError> {
        let device = &ctx.device;
        let fragment_spirv = if key.points {
            shaders::OVERLAY_FRAG_POINTS
        } else {
            shaders::OVERLAY_FRAG
        };
        let vertex = super::pipelines::shader_module(device, shaders::OVERLAY_VERT)?;
        let fragment = match super::pipelines::shader_module(device, fragment_spirv) {
            Ok(m) => m,
            Err(e) => {
                // SAFETY: created above, used by nothing.
                unsafe { device.destroy_shader_module(vertex, None) };
                return Err(e);
            }
        };
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vertex)
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fragment)
                .name(c"main"),
        ];
        // The shading pipelines' binding 0, of which only the position is read.
        let bindings = [vk::VertexInputBindingDescription {
            binding: 0,
            stride: std::mem::size_of::<ShadedVertex>() as u32,
            input_rate: vk::VertexInputRate::VERTEX,
        }];
        let attributes = [vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: offset_of!(ShadedVertex, position) as u32,
        }];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        // Pulled towards the viewer by one unit of depth resolution plus the
        // triangle's depth slope over about a pixel: enough for a line's
        // pixel to win against the triangle it borders, too little for an
        // edge behind the surface to show through.
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(if key.points {
                vk::PolygonMode::POINT
            } else {
                vk::PolygonMode::LINE
            })
            .cull_mode(vk::CullModeFlags::NONE)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .depth_bias_enable(true)
            .depth_bias_constant_factor(-2.0)
            .depth_bias_slope_factor(-1.5)
            .line_width(1.0);
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(key.samples);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(false)
            .depth_compare_op(vk::CompareOp::LESS_OR_EQUAL);
        let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        let blend =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [
            vk::DynamicState::VIEWPORT,
            vk::DynamicState::SCISSOR,
            vk::DynamicState::LINE_WIDTH,
        ];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let colour_formats = [key.colour_format];
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&colour_formats)
            .depth_attachment_format(ctx.depth_format);
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(self.layout)
            .push_next(&mut rendering);
        // SAFETY: every pointer in `info` refers to locals alive across the
        // call, the two modules are this pipeline's alone, and the polygon
        // mode is LINE or POINT only when fillModeNonSolid is enabled
        // (checked in `passes`).
        unsafe {
            super::pipelines::create_pipeline(
                device,
                vk::PipelineCache::null(),
                &info,
                [vertex, fragment],
            )
        }
    }

    /// Destroys every overlay pipeline and the layout.
    ///
    /// # Safety
    /// The device must be idle with respect to them, and this must be
    /// called once.
    pub unsafe fn destroy(&mut self, device: &ash::Device) {
        // SAFETY: guaranteed by the caller.
        unsafe {
            for (_, pipeline) in self.built.drain() {
                device.destroy_pipeline(pipeline, None);
            }
            device.destroy_pipeline_layout(self.layout, None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Overlay;

    #[test]
    fn overlay_lists_parse_and_print_back() {
        for text in ["none", "wireframe", "vertices", "wireframe,vertices"] {
            let overlay: Overlay = text.parse().unwrap();
            assert_eq!(overlay.to_string(), text);
        }
        assert_eq!(
            " Vertices , wireframe".parse::<Overlay>().unwrap(),
            Overlay {
                wireframe: true,
                vertices: true
            }
        );
        let err = "wireframe,normals".parse::<Overlay>().unwrap_err();
        assert!(err.contains("'normals'"), "{err}");
    }
}
