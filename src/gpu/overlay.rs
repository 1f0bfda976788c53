//! Teaching overlays drawn over the shaded image in the same render pass:
//! the triangle edges (wireframe), the vertices (dots), the normals the
//! shading used (short lines) and the lights (markers, arrows and cones).
//!
//! Exact by construction: the wireframe and the dots draw the very vertex
//! buffer and draw ranges the shading model used (faceted or smooth,
//! indexed or not), with the polygon mode LINE or POINT instead of FILL and
//! the same transform in the vertex shader, so every line lies on an edge
//! the rasteriser drew. The normals read the same vertex buffer again, one
//! vertex (or, for the faceted models, one triangle) per instance, and the
//! lights are drawn from the scene block the lighting equation reads
//! (shaders/overlay_normals.vert, shaders/overlay_lights.vert): no second
//! copy of either is made on the CPU.
//!
//! The wireframe, dots and normals are depth-tested against the shaded
//! surface (LESS_OR_EQUAL, no depth writes) with a bias towards the viewer:
//! only what the visible surface carries shows, as a hidden-line drawing
//! does. The edge bias is per polygon, so it follows the triangle's slope
//! in depth and holds at grazing angles; normal lines are line primitives,
//! which Vulkan's depth bias does not reach, so their shader pulls them
//! forward itself. Lights are drawn over everything: a light is often
//! behind the object it lights, and a marker hidden there would teach
//! nothing.

use std::collections::HashMap;
use std::fmt;
use std::mem::offset_of;

use ash::vk;

use super::shaders;
use super::{Context, GpuError, VkContext};
use crate::scene::{Mesh, Scene};
use crate::shading::ShadedVertex;

/// Which overlays a render draws over the shaded image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Overlay {
    /// The triangle edges, as lines.
    pub wireframe: bool,
    /// The vertices, as round dots.
    pub vertices: bool,
    /// The normals the shading model used, as short lines leaving the
    /// surface: each vertex's normal for Gouraud, Phong and GL's flat, and
    /// each triangle's face normal from its centroid for the notes' flat
    /// and interpolation models (the arrows of the course notes' Figures
    /// 4.5, 4.6 and 4.8). [`Overlay::NORMAL_LENGTH`] of the mesh's
    /// bounding radius long.
    pub normals: bool,
    /// Each light: a ring and cross on a positional light's position, the
    /// cone of a spot light (its axis reaching the scene's centre, its
    /// half-angle the cutoff), and for a directional or point light an
    /// arrow pointing the way its light travels, from the edge of the
    /// scene's bounding sphere halfway to its centre (so a point light
    /// behind the viewer or off the image still shows where it is). Drawn
    /// over everything, never hidden by the surface.
    pub lights: bool,
}

impl Overlay {
    /// No overlay: the plain render.
    pub const NONE: Overlay = Overlay {
        wireframe: false,
        vertices: false,
        normals: false,
        lights: false,
    };

    /// The overlay names [`str::parse`] accepts, in the order they print.
    pub const NAMES: [&'static str; 4] = ["wireframe", "vertices", "normals", "lights"];

    /// Whether nothing is drawn over the image.
    pub fn is_none(&self) -> bool {
        *self == Overlay::NONE
    }

    /// Colour of the wireframe (RGBA8, stored as is in a linear target): a
    /// light cyan that stays visible on the dark unlit side and on a white
    /// highlight alike.
    pub const WIREFRAME_COLOUR: [u8; 4] = [51, 217, 255, 255];
    /// Colour of the vertex dots (RGBA8): a yellow apart from the
    /// wireframe's cyan and from the built-in scene's red.
    pub const VERTEX_COLOUR: [u8; 4] = [255, 230, 0, 255];
    /// Colour of the normal lines (RGBA8): a saturated green, bright enough
    /// to read on the unlit (near-black) side, saturated enough to read on
    /// a white highlight, and apart from the cyan, yellow and the scenes'
    /// usual red.
    pub const NORMAL_COLOUR: [u8; 4] = [40, 255, 40, 255];
    /// Colour of the lights' drawing (RGBA8): a magenta, apart from every
    /// other overlay and from the black or grey backgrounds it mostly lies on.
    pub const LIGHT_COLOUR: [u8; 4] = [255, 60, 255, 255];

    /// Length of a normal line as a fraction of the mesh's bounding radius
    /// (the distance from the centre of its bounding box to its farthest
    /// position, in object space; scaled with the object as drawn). A
    /// fifth: long enough to read the direction, short enough that the
    /// lines of neighbouring vertices of a 16x8 sphere do not cross.
    pub const NORMAL_LENGTH: f32 = 0.2;

    /// Line width in pixels for an image: 1 at 512 pixels, growing with the
    /// image so a projected image keeps the same look.
    pub fn line_width(width: u32, height: u32) -> f32 {
        (width.min(height) as f32 / 512.0).round().max(1.0)
    }

    /// Diameter of a vertex dot in pixels for an image: 6 at 512 pixels.
    pub fn point_size(width: u32, height: u32) -> f32 {
        (width.min(height) as f32 / 85.0).round().max(3.0)
    }

    /// Radius in pixels of the ring round a positional light: 11 at 512
    /// pixels, at least 4. Its cross is 1.6 times as long each way.
    pub fn light_marker_radius(width: u32, height: u32) -> f32 {
        (width.min(height) as f32 / 48.0).round().max(4.0)
    }

    /// The normal lines' length for `mesh` in its object space:
    /// [`Overlay::NORMAL_LENGTH`] of its bounding radius (0 without
    /// positions).
    pub fn normal_length(mesh: &Mesh) -> f32 {
        let Some((lo, hi)) = mesh.bounds() else {
            return 0.0;
        };
        let centre = 0.5 * (lo + hi);
        let radius = mesh
            .positions
            .iter()
            .map(|p| p.distance_squared(centre))
            .fold(0.0f32, f32::max)
            .sqrt();
        Overlay::NORMAL_LENGTH * radius
    }
}

impl std::str::FromStr for Overlay {
    type Err = String;

    /// `wireframe`, `vertices`, `normals`, `lights`, several
    /// comma-separated, or `none`.
    fn from_str(s: &str) -> Result<Self, String> {
        let mut overlay = Overlay::NONE;
        if s.trim().eq_ignore_ascii_case("none") {
            return Ok(overlay);
        }
        for part in s.split(',') {
            match part.trim().to_ascii_lowercase().as_str() {
                "wireframe" | "wire" | "edges" => overlay.wireframe = true,
                "vertices" | "vertex" | "points" => overlay.vertices = true,
                "normals" | "normal" => overlay.normals = true,
                "lights" | "light" => overlay.lights = true,
                other => {
                    return Err(format!(
                        "unknown overlay '{other}': expected {} (comma-separated) or none",
                        Overlay::NAMES.join(", ")
                    ))
                }
            }
        }
        Ok(overlay)
    }
}

impl fmt::Display for Overlay {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let on = [self.wireframe, self.vertices, self.normals, self.lights];
        let names: Vec<&str> = Overlay::NAMES
            .iter()
            .zip(on)
            .filter_map(|(&name, on)| on.then_some(name))
            .collect();
        if names.is_empty() {
            f.write_str("none")
        } else {
            f.write_str(&names.join(","))
        }
    }
}

/// Vertices drawn per light by shaders/overlay_lights.vert: 51 line
/// segments (a 12-segment ring and a cross, an 8-line cone with a
/// 24-segment rim, a 5-line arrow), of which each light's kind uses some
/// and clips the rest away.
const LIGHT_VERTICES: u32 = 2 * (12 + 2 + 8 + 24 + 5);

/// The push constants of the overlay shaders (shaders/overlay.glsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct OverlayPush {
    pub colour: [f32; 4],
    /// The scene's bounding sphere in eye space: centre, radius.
    pub centre_radius: [f32; 4],
    /// One pixel in normalised device coordinates: (2 / width, 2 / height).
    pub pixel: [f32; 2],
    pub point_size: f32,
    /// The drawn object's normal length in its object space.
    pub normal_length: f32,
    /// The drawn object's index (its block in the storage buffer).
    pub object_index: u32,
    /// The ring round a positional light, in pixels.
    pub marker_radius: f32,
}

/// What one overlay pass draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum OverlayKind {
    Wireframe,
    Vertices,
    /// The normals of indexed (smooth) meshes: one line per vertex.
    VertexNormals,
    /// The face normals of unwelded (faceted) meshes: one line per
    /// triangle, from its centroid.
    FaceNormals,
    Lights,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct OverlayKey {
    kind: OverlayKind,
    colour_format: vk::Format,
    samples: vk::SampleCountFlags,
}

/// One overlay draw over a frame: what it draws, its pipeline, push
/// constants and width.
#[derive(Clone, Copy)]
pub(crate) struct OverlayPass {
    pub kind: OverlayKind,
    pub pipeline: vk::Pipeline,
    pub push: OverlayPush,
    pub line_width: f32,
}

/// What the overlays need of a frame besides its meshes: how many lights
/// the scene block holds and where the scene is.
#[derive(Clone, Copy, Debug)]
pub(crate) struct OverlayFrame {
    pub light_count: u32,
    /// Eye-space bounding sphere of every object: centre, radius (the
    /// camera's target and 1 for a scene without vertices).
    pub centre_radius: [f32; 4],
}

impl OverlayFrame {
    /// The frame data for `scene`, whose scene block holds `light_count`
    /// lights.
    pub fn new(scene: &Scene, light_count: usize) -> Self {
        let view = scene.camera.view();
        let (centre, radius) = crate::scene::framing::bounding_sphere(&scene.objects)
            .filter(|&(_, r)| r > 0.0 && r.is_finite())
            .unwrap_or((scene.camera.target, 1.0));
        let centre = view.transform_point3(centre);
        OverlayFrame {
            light_count: light_count.min(crate::shared_constants::MAX_LIGHTS) as u32,
            centre_radius: centre.extend(radius).to_array(),
        }
    }

    /// The lights' draw: vertices per light and the number of lights.
    pub fn light_draw(&self) -> (u32, u32) {
        (LIGHT_VERTICES, self.light_count)
    }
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
    /// and size, building pipelines on first use, in drawing order: edges,
    /// dots, normals, then the lights over everything.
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
        if (overlay.wireframe || overlay.vertices) && ctx.features.fill_mode_non_solid != vk::TRUE {
            return Err(GpuError::Unsupported(format!(
                "the wireframe and vertex overlays need the fillModeNonSolid feature, which {} lacks",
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
        for (wanted, kind, colour) in [
            (
                overlay.wireframe,
                OverlayKind::Wireframe,
                Overlay::WIREFRAME_COLOUR,
            ),
            (
                overlay.vertices,
                OverlayKind::Vertices,
                Overlay::VERTEX_COLOUR,
            ),
            (
                overlay.normals,
                OverlayKind::VertexNormals,
                Overlay::NORMAL_COLOUR,
            ),
            (
                overlay.normals,
                OverlayKind::FaceNormals,
                Overlay::NORMAL_COLOUR,
            ),
            (overlay.lights, OverlayKind::Lights, Overlay::LIGHT_COLOUR),
        ] {
            if !wanted {
                continue;
            }
            let key = OverlayKey {
                kind,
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
                kind,
                pipeline,
                push: OverlayPush {
                    // k/255 converts back to exactly k in a UNORM target.
                    colour: colour.map(|c| f32::from(c) / 255.0),
                    pixel: [2.0 / width as f32, 2.0 / height as f32],
                    point_size,
                    marker_radius: Overlay::light_marker_radius(width, height),
                    ..OverlayPush::default()
                },
                line_width,
            });
        }
        Ok(passes)
    }

    fn build(&self, ctx: &Context, key: OverlayKey) -> Result<vk::Pipeline, GpuError> {
        let device = &ctx.device;
        let (vertex_spirv, fragment_spirv) = match key.kind {
            OverlayKind::Wireframe => (shaders::OVERLAY_VERT, shaders::OVERLAY_FRAG),
            OverlayKind::Vertices => (shaders::OVERLAY_VERT, shaders::OVERLAY_FRAG_POINTS),
            OverlayKind::VertexNormals => (shaders::OVERLAY_NORMALS_VERT, shaders::OVERLAY_FRAG),
            OverlayKind::FaceNormals => {
                (shaders::OVERLAY_NORMALS_VERT_FACES, shaders::OVERLAY_FRAG)
            }
            OverlayKind::Lights => (shaders::OVERLAY_LIGHTS_VERT, shaders::OVERLAY_FRAG),
        };
        let vertex = super::pipelines::shader_module(device, vertex_spirv)?;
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
        let vertex_size = std::mem::size_of::<ShadedVertex>() as u32;
        let position = offset_of!(ShadedVertex, position) as u32;
        let normal = offset_of!(ShadedVertex, normal) as u32;
        let attribute = |location, offset, format| vk::VertexInputAttributeDescription {
            location,
            binding: 0,
            format,
            offset,
        };
        let xyz = vk::Format::R32G32B32_SFLOAT;
        // The normal exactly as the shading pipelines fetch it.
        let snorm = vk::Format::R16G16B16A16_SNORM;
        let (bindings, attributes): (Vec<_>, Vec<_>) = match key.kind {
            // The shading pipelines' binding 0, of which only the position is read.
            OverlayKind::Wireframe | OverlayKind::Vertices => (
                vec![vk::VertexInputBindingDescription {
                    binding: 0,
                    stride: vertex_size,
                    input_rate: vk::VertexInputRate::VERTEX,
                }],
                vec![attribute(0, position, xyz)],
            ),
            // The same stream read one vertex per instance: instance i is
            // vertex i, and the line's two vertices are its two ends.
            OverlayKind::VertexNormals => (
                vec![vk::VertexInputBindingDescription {
                    binding: 0,
                    stride: vertex_size,
                    input_rate: vk::VertexInputRate::INSTANCE,
                }],
                vec![attribute(0, position, xyz), attribute(1, normal, snorm)],
            ),
            // An unwelded stream read one triangle per instance: its three
            // positions (for the centroid) and its first corner's normal,
            // which all three carry (the face normal).
            OverlayKind::FaceNormals => (
                vec![vk::VertexInputBindingDescription {
                    binding: 0,
                    stride: 3 * vertex_size,
                    input_rate: vk::VertexInputRate::INSTANCE,
                }],
                vec![
                    attribute(0, position, xyz),
                    attribute(1, normal, snorm),
                    attribute(2, vertex_size + position, xyz),
                    attribute(3, 2 * vertex_size + position, xyz),
                ],
            ),
            // Made in the shader from the scene block's lights.
            OverlayKind::Lights => (Vec::new(), Vec::new()),
        };
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let mesh_edges = matches!(key.kind, OverlayKind::Wireframe | OverlayKind::Vertices);
        let input_assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(if mesh_edges {
                vk::PrimitiveTopology::TRIANGLE_LIST
            } else {
                vk::PrimitiveTopology::LINE_LIST
            });
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        // Pulled towards the viewer by one unit of depth resolution plus the
        // triangle's depth slope over about a pixel: enough for a line's
        // pixel to win against the triangle it borders, too little for an
        // edge behind the surface to show through. Line primitives (normals,
        // lights) are not biased by Vulkan; the normals' shader does it.
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(match key.kind {
                OverlayKind::Wireframe => vk::PolygonMode::LINE,
                OverlayKind::Vertices => vk::PolygonMode::POINT,
                _ => vk::PolygonMode::FILL,
            })
            .cull_mode(vk::CullModeFlags::NONE)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .depth_bias_enable(mesh_edges)
            .depth_bias_constant_factor(if mesh_edges { -2.0 } else { 0.0 })
            .depth_bias_slope_factor(if mesh_edges { -1.5 } else { 0.0 })
            .line_width(1.0);
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(key.samples);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(key.kind != OverlayKind::Lights)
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
        for text in [
            "none",
            "wireframe",
            "vertices",
            "wireframe,vertices",
            "normals",
            "lights",
            "normals,lights",
            "wireframe,vertices,normals,lights",
        ] {
            let overlay: Overlay = text.parse().unwrap();
            assert_eq!(overlay.to_string(), text);
        }
        assert_eq!(
            " Vertices , wireframe".parse::<Overlay>().unwrap(),
            Overlay {
                wireframe: true,
                vertices: true,
                ..Overlay::NONE
            }
        );
        assert_eq!(
            "lights,Normals".parse::<Overlay>().unwrap(),
            Overlay {
                normals: true,
                lights: true,
                ..Overlay::NONE
            }
        );
        let err = "wireframe,arrows".parse::<Overlay>().unwrap_err();
        assert!(err.contains("'arrows'"), "{err}");
        assert!(err.contains("normals, lights"), "{err}");
    }
}
