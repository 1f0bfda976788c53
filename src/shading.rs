//! Shading models as two axes: which normals the mesh carries (face or
//! vertex) and where the lighting equation runs (per triangle, per vertex,
//! per pixel). A mesh preparation step handles the first axis and picks the
//! point the equation is evaluated at; the pipeline handles the second.

use std::fmt;
use std::str::FromStr;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::scene::Mesh;

/// The four shading models of the course notes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShadingModel {
    /// One colour per triangle: face normal, lit once at the centroid.
    Flat,
    /// Face normals lit at each vertex; colours interpolated.
    Interpolation,
    /// Smooth vertex normals lit at each vertex; colours interpolated.
    Gouraud,
    /// Smooth normals interpolated; lit at each pixel.
    Phong,
}

/// Which normals a prepared mesh carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NormalSource {
    /// Each triangle gets its own three vertices carrying its face normal.
    Face,
    /// The mesh's own (smooth) vertex normals.
    Vertex,
}

/// Where the lighting equation is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightingRate {
    /// Once per triangle, at its centroid (vertex-lit pipeline, flat colour).
    PerTriangle,
    /// At each vertex, colours interpolated (vertex-lit pipeline).
    PerVertex,
    /// At each pixel on interpolated normals (pixel-lit pipeline).
    PerPixel,
}

/// A shading model as its two axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Recipe {
    /// Face or vertex normals.
    pub normals: NormalSource,
    /// Per triangle, vertex or pixel.
    pub rate: LightingRate,
}

impl ShadingModel {
    /// Every model, in the order of the notes.
    pub const ALL: [ShadingModel; 4] = [
        ShadingModel::Flat,
        ShadingModel::Interpolation,
        ShadingModel::Gouraud,
        ShadingModel::Phong,
    ];

    /// The model's place on the two axes: the table of DESIGN.md.
    pub fn recipe(self) -> Recipe {
        use LightingRate::*;
        use NormalSource::*;
        let (normals, rate) = match self {
            ShadingModel::Flat => (Face, PerTriangle),
            ShadingModel::Interpolation => (Face, PerVertex),
            ShadingModel::Gouraud => (Vertex, PerVertex),
            ShadingModel::Phong => (Vertex, PerPixel),
        };
        Recipe { normals, rate }
    }

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ShadingModel::Flat => "flat",
            ShadingModel::Interpolation => "interpolation",
            ShadingModel::Gouraud => "gouraud",
            ShadingModel::Phong => "phong",
        }
    }
}

impl fmt::Display for ShadingModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown shading model name.
#[derive(Debug, thiserror::Error)]
#[error("unknown shading model '{0}' (expected flat, interpolation, gouraud or phong)")]
pub struct UnknownShadingModel(pub String);

impl FromStr for ShadingModel {
    type Err = UnknownShadingModel;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ShadingModel::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| UnknownShadingModel(s.to_string()))
    }
}

/// One vertex of a prepared mesh, as the pipelines read it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ShadedVertex {
    /// Object-space position (rasterised).
    pub position: [f32; 3],
    /// Object-space normal, unit length.
    pub normal: [f32; 3],
    /// Object-space point where the vertex-lit pipeline evaluates the
    /// equation: the position itself, or the triangle's centroid for flat.
    pub lit_at: [f32; 3],
    /// Factor on the material's Kd and Ka: the mesh's vertex colour (white
    /// without one), or for flat the mean of the triangle's three.
    pub colour: [f32; 3],
}

/// A mesh ready for one recipe: vertices and counter-clockwise triangles.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedMesh {
    /// Vertex stream.
    pub vertices: Vec<ShadedVertex>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

/// The unit normal of triangle (a, b, c) by the cross product of two edges,
/// or `fallback` when the triangle has no area (no NaN reaches a shader).
pub fn face_normal(a: Vec3, b: Vec3, c: Vec3, fallback: Vec3) -> Vec3 {
    (b - a).cross(c - a).try_normalize().unwrap_or(fallback)
}

/// Prepares `mesh` for `recipe`: smooth meshes are used as they are;
/// face-normal meshes are unwelded so each triangle carries its own normal.
pub fn prepare(mesh: &Mesh, recipe: Recipe) -> PreparedMesh {
    let vertex = |position: Vec3, normal: Vec3, lit_at: Vec3, colour: Vec3| ShadedVertex {
        position: position.to_array(),
        normal: normal.to_array(),
        lit_at: lit_at.to_array(),
        colour: colour.to_array(),
    };
    match recipe.normals {
        NormalSource::Vertex => {
            let vertices = mesh
                .positions
                .iter()
                .zip(&mesh.normals)
                .enumerate()
                .map(|(i, (&p, &n))| vertex(p, n, p, colour_of(mesh, i as u32)))
                .collect();
            // Per-triangle lighting on smooth normals would need the centroid
            // per triangle, so it is unwelded too (no model uses it yet).
            if recipe.rate != LightingRate::PerTriangle {
                return PreparedMesh {
                    vertices,
                    indices: mesh.indices.clone(),
                };
            }
            unwelded(mesh, recipe.rate, |t| {
                let [a, b, c] = mesh.triangle(t).map(|i| mesh.normals[i as usize]);
                (a + b + c).try_normalize().unwrap_or(Vec3::Z)
            })
        }
        NormalSource::Face => unwelded(mesh, recipe.rate, |t| {
            let [a, b, c] = mesh.triangle(t).map(|i| mesh.positions[i as usize]);
            let [na, nb, nc] = mesh.triangle(t).map(|i| mesh.normals[i as usize]);
            face_normal(a, b, c, (na + nb + nc).try_normalize().unwrap_or(Vec3::Z))
        }),
    }
}

/// The vertex colour of vertex `i`, white when the mesh has none.
fn colour_of(mesh: &Mesh, i: u32) -> Vec3 {
    mesh.colours.get(i as usize).copied().unwrap_or(Vec3::ONE)
}

/// Gives every triangle its own three vertices with the normal
/// `normal_of(triangle)`, lit at the vertex or (per triangle) the centroid.
fn unwelded(mesh: &Mesh, rate: LightingRate, normal_of: impl Fn(usize) -> Vec3) -> PreparedMesh {
    let count = mesh.triangle_count();
    let mut vertices = Vec::with_capacity(count * 3);
    for t in 0..count {
        let triangle = mesh.triangle(t);
        let corners = triangle.map(|i| mesh.positions[i as usize]);
        let colours = triangle.map(|i| colour_of(mesh, i));
        let normal = normal_of(t).to_array();
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        let mean_colour = (colours[0] + colours[1] + colours[2]) / 3.0;
        for (p, colour) in corners.into_iter().zip(colours) {
            let (lit_at, colour) = if rate == LightingRate::PerTriangle {
                (centroid, mean_colour)
            } else {
                (p, colour)
            };
            vertices.push(ShadedVertex {
                position: p.to_array(),
                normal,
                lit_at: lit_at.to_array(),
                colour: colour.to_array(),
            });
        }
    }
    let indices = (0..count as u32 * 3).collect();
    PreparedMesh { vertices, indices }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tilted_triangle() -> Mesh {
        Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, 1.0, 1.0)],
            normals: vec![Vec3::Z, Vec3::Z, Vec3::Z],
            indices: vec![0, 1, 2],
            colours: Vec::new(),
        }
    }

    #[test]
    fn every_model_parses_from_its_name() {
        for model in ShadingModel::ALL {
            assert_eq!(model.name().parse::<ShadingModel>().unwrap(), model);
        }
        assert!("goraud".parse::<ShadingModel>().is_err());
    }

    #[test]
    fn face_normals_come_from_the_edges_not_the_vertex_normals() {
        let prepared = prepare(&tilted_triangle(), ShadingModel::Interpolation.recipe());
        let expected = Vec3::new(0.0, -1.0, 1.0).normalize();
        for v in &prepared.vertices {
            assert!((Vec3::from(v.normal) - expected).length() < 1e-6);
            assert_eq!(v.lit_at, v.position);
        }
    }

    #[test]
    fn flat_lights_every_corner_at_the_centroid() {
        let prepared = prepare(&tilted_triangle(), ShadingModel::Flat.recipe());
        let centroid = Vec3::splat(1.0 / 3.0);
        for v in &prepared.vertices {
            assert!(
                (Vec3::from(v.lit_at) - centroid).length() < 1e-6,
                "{:?}",
                v.lit_at
            );
        }
    }

    #[test]
    fn smooth_models_keep_the_mesh_as_it_is() {
        let mesh = tilted_triangle();
        let prepared = prepare(&mesh, ShadingModel::Phong.recipe());
        assert_eq!(prepared.indices, mesh.indices);
        assert_eq!(Vec3::from(prepared.vertices[2].normal), Vec3::Z);
    }

    #[test]
    fn degenerate_triangles_get_a_finite_normal() {
        let mesh = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
            normals: vec![Vec3::Y; 3],
            indices: vec![0, 1, 2],
            colours: Vec::new(),
        };
        let prepared = prepare(&mesh, ShadingModel::Flat.recipe());
        assert!(prepared
            .vertices
            .iter()
            .all(|v| Vec3::from(v.normal) == Vec3::Y));
    }
}
