//! A CPU reference renderer: the same scene, shading model and camera as
//! the GPU path, rasterised in f64 with the reference lighting equation.
//!
//! It exists to test the GPU, so it follows the GPU's rules rather than
//! inventing its own: the mesh preparation of [`crate::shading`], the
//! projection of [`crate::scene::Camera`], pixel centres at half-integers,
//! perspective-correct interpolation, a depth test with `LESS`, colours
//! clamped per vertex before interpolation in the vertex-lit models, and
//! the scene's face culling and front-face winding. It does no clipping: triangles
//! with a vertex behind the eye are skipped, so tests keep their geometry
//! in front of the camera.
//!
//! Besides colours it records which triangle covers each pixel and how
//! close the pixel centre lies to that triangle's edges: at an edge the GPU
//! may pick the neighbouring triangle (rasterisers snap vertices to a
//! sub-pixel grid), so comparisons skip those pixels.

use glam::{DMat4, DVec2, DVec3, DVec4};

use crate::lighting::{EyeLighting, EyeMaterial, LitColour, ObjectTransforms};
use crate::scene::{CullFace, FrontFace, Scene};
use crate::shading::{prepare, LightingRate, ShadingModel};

/// The result of [`render`].
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGBA in [0, 1] per pixel, rows top to bottom.
    pub colour: Vec<DVec4>,
    /// The covering triangle per pixel: (object index, triangle index).
    pub coverage: Vec<Option<(usize, usize)>>,
    /// Distance in pixels from the pixel centre to the nearest edge of its
    /// covering triangle (infinite for background pixels).
    pub edge_distance: Vec<f64>,
}

impl ReferenceImage {
    /// Index of pixel (x, y) in the per-pixel vectors.
    pub fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// The image quantised to RGBA8 as a UNORM attachment stores it:
    /// round to nearest.
    pub fn to_rgba8(&self) -> Vec<u8> {
        self.colour
            .iter()
            .flat_map(|c| {
                c.to_array()
                    .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
            })
            .collect()
    }
}

/// One vertex after the vertex stage.
struct Processed {
    /// Framebuffer position (x right, y down, pixels) and depth.
    screen: DVec3,
    /// Clip-space w, for perspective-correct interpolation.
    w: f64,
    eye_position: DVec3,
    eye_normal: DVec3,
    colour: DVec3,
    front: LitColour,
    back: LitColour,
}

/// Renders `scene` at `width` x `height` with `model` on the CPU.
pub fn render(scene: &Scene, width: u32, height: u32, model: ShadingModel) -> ReferenceImage {
    let pixels = width as usize * height as usize;
    let mut image = ReferenceImage {
        width,
        height,
        colour: vec![scene.background.as_dvec4(); pixels],
        coverage: vec![None; pixels],
        edge_distance: vec![f64::INFINITY; pixels],
    };
    let mut depth = vec![1.0f64; pixels];
    let lighting = EyeLighting::from_scene(scene);
    let view = scene.camera.view().as_dmat4();
    let projection = scene
        .camera
        .projection(width as f32 / height as f32)
        .as_dmat4();
    let recipe = model.recipe();

    for (object_index, object) in scene.objects.iter().enumerate() {
        let transforms = ObjectTransforms::new(view, object.transform.as_dmat4(), lighting.normals);
        let front_material = EyeMaterial::from(&object.material);
        let back_material = EyeMaterial::from(&object.back_material);
        let prepared = prepare(&object.mesh, recipe);
        let processed: Vec<Processed> = prepared
            .vertices
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let eye_position = transforms
                    .model_view
                    .transform_point3(v.position().as_dvec3());
                let eye_normal = lighting.normal(transforms.normal_matrix * v.normal().as_dvec3());
                let lit_at = transforms
                    .model_view
                    .transform_point3(prepared.lit_at(i).as_dvec3());
                let colour = v.colour().as_dvec3();
                let front = lighting.shade_split(
                    lit_at,
                    eye_normal,
                    &front_material.with_vertex_colour(colour, lighting.colour_material),
                );
                let back = if lighting.two_sided {
                    lighting.shade_split(
                        lit_at,
                        -eye_normal,
                        &back_material.with_vertex_colour(colour, lighting.colour_material),
                    )
                } else {
                    front
                };
                let (screen, w) = to_screen(projection, eye_position, width, height);
                Processed {
                    screen,
                    w,
                    eye_position,
                    eye_normal,
                    colour,
                    front,
                    back,
                }
            })
            .collect();

        for (triangle, corner) in prepared.indices.chunks_exact(3).enumerate() {
            let [a, b, c] = [0, 1, 2].map(|k| &processed[corner[k] as usize]);
            if a.w <= 0.0 || b.w <= 0.0 || c.w <= 0.0 {
                continue;
            }
            let (pa, pb, pc) = (
                a.screen.truncate(),
                b.screen.truncate(),
                c.screen.truncate(),
            );
            let area = cross(pb - pa, pc - pa);
            if area == 0.0 {
                continue;
            }
            // Y points down in framebuffer space, so a triangle that is
            // counter-clockwise on screen has negative signed area here.
            let counter_clockwise = area < 0.0;
            let front_facing = match scene.options.front_face {
                FrontFace::CounterClockwise => counter_clockwise,
                FrontFace::Clockwise => !counter_clockwise,
            };
            let culled = match scene.options.cull_face {
                CullFace::None => false,
                CullFace::Back => !front_facing,
                CullFace::Front => front_facing,
                CullFace::FrontAndBack => true,
            };
            if culled {
                continue;
            }
            let min = pa.min(pb).min(pc);
            let max = pa.max(pb).max(pc);
            let x0 = (min.x - 0.5).ceil().max(0.0) as u32;
            let y0 = (min.y - 0.5).ceil().max(0.0) as u32;
            let x1 = ((max.x - 0.5).floor().min(f64::from(width) - 1.0)).max(-1.0);
            let y1 = ((max.y - 0.5).floor().min(f64::from(height) - 1.0)).max(-1.0);
            if x1 < 0.0 || y1 < 0.0 {
                continue;
            }
            let edges = [(pb, pc), (pc, pa), (pa, pb)];
            for y in y0..=y1 as u32 {
                for x in x0..=x1 as u32 {
                    let p = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                    // Barycentric weights from signed sub-areas.
                    let weights = edges.map(|(e0, e1)| cross(e1 - e0, p - e0) / area);
                    if weights.iter().any(|&w| w < 0.0) {
                        continue;
                    }
                    let z =
                        weights[0] * a.screen.z + weights[1] * b.screen.z + weights[2] * c.screen.z;
                    let i = image.index(x, y);
                    let in_front = z < depth[i] && (0.0..=1.0).contains(&z);
                    if !in_front {
                        continue;
                    }
                    depth[i] = z;
                    let distance = edges
                        .iter()
                        .map(|&(e0, e1)| (cross(e1 - e0, p - e0) / (e1 - e0).length()).abs())
                        .fold(f64::INFINITY, f64::min);
                    // Perspective-correct weights.
                    let pw = [weights[0] / a.w, weights[1] / b.w, weights[2] / c.w];
                    let sum = pw[0] + pw[1] + pw[2];
                    let pw = pw.map(|v| v / sum);
                    // The primary and secondary colours are interpolated
                    // apart and summed per fragment (GL's colour sum).
                    let mix = |f: fn(&Processed) -> &LitColour| {
                        LitColour::mix(pw, [f(a), f(b), f(c)]).combined()
                    };
                    let colour = match recipe.rate {
                        LightingRate::PerTriangle | LightingRate::PerProvokingVertex => {
                            // Every corner of a flat triangle has the same
                            // colour; for GL's flat the first corner is the
                            // provoking one (prepared_indices put it there).
                            if front_facing {
                                a.front.combined()
                            } else {
                                a.back.combined()
                            }
                        }
                        LightingRate::PerVertex => {
                            if front_facing {
                                mix(|v| &v.front)
                            } else {
                                mix(|v| &v.back)
                            }
                        }
                        LightingRate::PerPixel => {
                            let position = pw[0] * a.eye_position
                                + pw[1] * b.eye_position
                                + pw[2] * c.eye_position;
                            let normal = lighting.normal(
                                pw[0] * a.eye_normal + pw[1] * b.eye_normal + pw[2] * c.eye_normal,
                            );
                            let colour = pw[0] * a.colour + pw[1] * b.colour + pw[2] * c.colour;
                            if lighting.two_sided && !front_facing {
                                lighting.shade(
                                    position,
                                    -normal,
                                    &back_material
                                        .with_vertex_colour(colour, lighting.colour_material),
                                )
                            } else {
                                lighting.shade(
                                    position,
                                    normal,
                                    &front_material
                                        .with_vertex_colour(colour, lighting.colour_material),
                                )
                            }
                        }
                    };
                    image.colour[i] = colour;
                    image.coverage[i] = Some((object_index, triangle));
                    image.edge_distance[i] = distance;
                }
            }
        }
    }
    image
}

/// Eye space to framebuffer pixels (x right, y down) and [0, 1] depth, as
/// Vulkan's viewport transform does with a full-image viewport.
fn to_screen(projection: DMat4, eye: DVec3, width: u32, height: u32) -> (DVec3, f64) {
    let clip = projection * eye.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    let x = (ndc.x + 1.0) * 0.5 * f64::from(width);
    let y = (ndc.y + 1.0) * 0.5 * f64::from(height);
    (DVec3::new(x, y, ndc.z), clip.w)
}

fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}
