//! Vertex normals for meshes that arrive without them (glTF allows it).
//!
//! The course notes' method: a face normal is the normalised cross product
//! of two edges, and a vertex normal is the average of the normals of the
//! faces that share the vertex. Two additions make it usable on real files:
//!
//! * Vertices are first *welded* by position. A "polygon soup" (every
//!   triangle with its own three vertices, common in exported files) would
//!   otherwise give every vertex exactly one face to average, i.e. faceted
//!   normals under every shading model.
//! * A crease angle keeps hard edges: a face only contributes to a corner's
//!   normal when it bends away from that corner's face by at most the
//!   angle, so a cube stays a cube under Gouraud shading while a finely
//!   tessellated sphere stays smooth.
//!
//! The average can weight each face equally (the notes), by its area, or by
//! the angle its corner makes at the vertex; angle weighting does not
//! change when a face is split into more triangles, the other two do.
//!
//! Zero-area triangles have no normal; they contribute nothing, and a
//! vertex that touches only such triangles gets `+Z` rather than NaN.

use std::collections::HashMap;

use glam::{Vec2, Vec3};

use super::texture::MAX_TEXCOORD_SETS;
use super::Mesh;

/// How the normals of the faces around a vertex are averaged.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum NormalWeighting {
    /// Every face counts the same (the course notes' method).
    #[default]
    Uniform,
    /// Each face counts in proportion to its area.
    Area,
    /// Each face counts in proportion to its interior angle at the vertex.
    Angle,
}

impl NormalWeighting {
    /// The names accepted by [`str::parse`], for messages and help text.
    pub const NAMES: [&'static str; 3] = ["uniform", "area", "angle"];
}

impl std::str::FromStr for NormalWeighting {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "uniform" => Ok(NormalWeighting::Uniform),
            "area" => Ok(NormalWeighting::Area),
            "angle" => Ok(NormalWeighting::Angle),
            _ => Err(format!(
                "unknown normal weighting {s:?} (expected {})",
                NormalWeighting::NAMES.join(", ")
            )),
        }
    }
}

/// Everything that decides generated normals.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NormalOptions {
    /// How face normals are averaged.
    pub weighting: NormalWeighting,
    /// Faces meeting at more than this angle (degrees) keep a hard edge;
    /// `None` averages every face around a position (fully smooth).
    pub crease_angle_degrees: Option<f32>,
}

/// The normal a vertex gets when no face around it has an area.
const FALLBACK_NORMAL: Vec3 = Vec3::Z;

/// The unnormalised normal of a triangle: its direction is the face normal
/// and its length twice the area.
fn area_vector(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    (b - a).cross(c - a)
}

/// The interior angle (radians) at `at` between the edges toward `p` and `q`;
/// 0 where an edge has no length.
fn corner_angle(at: Vec3, p: Vec3, q: Vec3) -> f32 {
    let (u, v) = (p - at, q - at);
    let denominator = u.length() * v.length();
    if denominator <= f32::MIN_POSITIVE || !denominator.is_finite() {
        return 0.0;
    }
    // atan2 of |u x v| and u.v is accurate for angles near 0 and pi,
    // where acos of the normalised dot product is not.
    u.cross(v).length().atan2(u.dot(v))
}

/// A position's key for welding: its exact bits, with -0.0 treated as 0.0
/// (they are the same point).
fn weld_key(p: Vec3) -> [u32; 3] {
    p.to_array().map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

/// Builds a mesh with generated normals from positions, optional
/// per-vertex colours (empty for none) and triangles.
///
/// Vertices that share a position exactly are welded first. Without a
/// crease angle (and without colours) the result has one vertex per
/// distinct position; with one, a position is split into as many vertices
/// as it has distinct normals (and colours). Triangles keep their order and
/// winding. Every index must be below `positions.len()`, `colours` empty or
/// as long as `positions`, and `indices.len()` a multiple of three; the
/// caller (the glTF loader) has checked all three.
pub fn generate(
    positions: &[Vec3],
    colours: &[Vec3],
    indices: &[u32],
    options: NormalOptions,
) -> Mesh {
    generate_with_texcoords(positions, colours, &Default::default(), indices, options)
}

/// [`generate`] for vertices that also carry texture coordinates (each set
/// empty or one per position): they travel with their vertex, and two
/// corners at one position with different coordinates (a texture seam)
/// stay two vertices, sharing the normal of their position. Welding, and
/// so the averaging, is still by position alone: a seam does not crease
/// the shading.
pub fn generate_with_texcoords(
    positions: &[Vec3],
    colours: &[Vec3],
    texcoords: &[Vec<Vec2>; MAX_TEXCOORD_SETS],
    indices: &[u32],
    options: NormalOptions,
) -> Mesh {
    let triangle_count = indices.len() / 3;

    // Welding: the position class of every input vertex.
    let mut class_of_key: HashMap<[u32; 3], u32> = HashMap::new();
    let mut class_positions: Vec<Vec3> = Vec::new();
    let class: Vec<u32> = positions
        .iter()
        .map(|&p| {
            *class_of_key.entry(weld_key(p)).or_insert_with(|| {
                class_positions.push(p);
                (class_positions.len() - 1) as u32
            })
        })
        .collect();
    let corners: Vec<[u32; 3]> = (0..triangle_count)
        .map(|t| [0, 1, 2].map(|k| class[indices[3 * t + k] as usize]))
        .collect();

    // Per triangle: its unit normal (None when it has no area) and the
    // weight each of its corners contributes.
    let faces: Vec<(Option<Vec3>, [f32; 3])> = corners
        .iter()
        .map(|tri| {
            let [a, b, c] = tri.map(|i| class_positions[i as usize]);
            let cross = area_vector(a, b, c);
            let unit = cross.try_normalize();
            let weights = match options.weighting {
                NormalWeighting::Uniform => [1.0; 3],
                NormalWeighting::Area => [0.5 * cross.length(); 3],
                NormalWeighting::Angle => [
                    corner_angle(a, b, c),
                    corner_angle(b, c, a),
                    corner_angle(c, a, b),
                ],
            };
            (unit, weights)
        })
        .collect();

    // The triangles around each position class (compressed rows).
    let class_count = class_positions.len();
    let mut start = vec![0usize; class_count + 1];
    for tri in &corners {
        for &c in tri {
            start[c as usize + 1] += 1;
        }
    }
    for i in 0..class_count {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut around = vec![(0u32, 0u8); start[class_count]];
    for (t, tri) in corners.iter().enumerate() {
        for (k, &c) in tri.iter().enumerate() {
            around[fill[c as usize]] = (t as u32, k as u8);
            fill[c as usize] += 1;
        }
    }

    // The weighted sum of the faces around `class` that pass `include`.
    let sum_around = |class: u32, include: &dyn Fn(Vec3) -> bool| -> Vec3 {
        let rows = &around[start[class as usize]..start[class as usize + 1]];
        rows.iter()
            .filter_map(|&(t, k)| {
                let (unit, weights) = faces[t as usize];
                unit.filter(|&n| include(n))
                    .map(|n| n * weights[k as usize])
            })
            .sum()
    };
    let smooth: Vec<Vec3> = (0..class_count as u32)
        .map(|c| {
            sum_around(c, &|_| true)
                .try_normalize()
                .unwrap_or(FALLBACK_NORMAL)
        })
        .collect();

    // Each corner averages the faces around its position; with a crease
    // angle only those within the angle of the corner's own face. Corners
    // that end up with the same position, normal (and colour) share one
    // output vertex.
    let cos_crease = options
        .crease_angle_degrees
        .map(|degrees| degrees.clamp(0.0, 180.0).to_radians().cos());
    let mut mesh = Mesh::default();
    type Key = (u32, [u32; 3], [u32; 3], [u32; 2 * MAX_TEXCOORD_SETS]);
    let mut vertex_of: HashMap<Key, u32> = HashMap::new();
    for (t, tri) in corners.iter().enumerate() {
        let own = faces[t].0;
        for (k, &c) in tri.iter().enumerate() {
            let normal = match (cos_crease, own) {
                (Some(cos_crease), Some(own)) => {
                    sum_around(c, &|n| n.dot(own) >= cos_crease - 1e-6)
                        .try_normalize()
                        .unwrap_or(own)
                }
                // Without a crease angle, or for a degenerate face that has
                // no direction to compare with: the position's smooth normal.
                _ => smooth[c as usize],
            };
            let source = indices[3 * t + k] as usize;
            let colour = colours.get(source).copied();
            let uv = texcoords.each_ref().map(|set| set.get(source).copied());
            let mut uv_bits = [0u32; 2 * MAX_TEXCOORD_SETS];
            for (s, coordinate) in uv.iter().enumerate() {
                let [u, v] = coordinate.unwrap_or(Vec2::ZERO).to_array();
                uv_bits[2 * s] = u.to_bits();
                uv_bits[2 * s + 1] = v.to_bits();
            }
            let key = (
                c,
                normal.to_array().map(f32::to_bits),
                colour.unwrap_or(Vec3::ONE).to_array().map(f32::to_bits),
                uv_bits,
            );
            let index = *vertex_of.entry(key).or_insert_with(|| {
                mesh.positions.push(class_positions[c as usize]);
                mesh.normals.push(normal);
                if let Some(colour) = colour {
                    mesh.colours.push(colour);
                }
                for (set, coordinate) in mesh.texcoords.iter_mut().zip(uv) {
                    if let Some(coordinate) = coordinate {
                        set.push(coordinate);
                    }
                }
                (mesh.positions.len() - 1) as u32
            });
            mesh.indices.push(index);
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::MeshSpec;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    /// A mesh as a polygon soup: every triangle with its own three vertices.
    fn soup(mesh: &Mesh) -> (Vec<Vec3>, Vec<u32>) {
        let positions = mesh
            .indices
            .iter()
            .map(|&i| mesh.positions[i as usize])
            .collect();
        (positions, (0..mesh.indices.len() as u32).collect())
    }

    fn options(weighting: NormalWeighting, crease: Option<f32>) -> NormalOptions {
        NormalOptions {
            weighting,
            crease_angle_degrees: crease,
        }
    }

    /// The hand-computed case: one vertex at the origin shared by a big
    /// triangle in the XY plane (normal +Z, area 2, angle 90 degrees at the
    /// origin) and a small one in the XZ plane (edges (0,0,0.5) and
    /// (0.5,0,0.5), cross product (0,0.25,0): normal +Y, area 0.125, angle
    /// 45 degrees at the origin).
    fn two_faces() -> (Vec<Vec3>, Vec<u32>) {
        let positions = vec![
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(0.0, 0.0, 0.5),
            Vec3::new(0.5, 0.0, 0.5),
        ];
        (positions, vec![0, 1, 2, 0, 3, 4])
    }

    #[test]
    fn weightings_give_the_hand_computed_normal() {
        let (positions, indices) = two_faces();
        let at_origin = |w| generate(&positions, &[], &indices, options(w, None)).normals[0];
        // Uniform: (0,0,1) + (0,1,0), normalised.
        assert!(close(
            at_origin(NormalWeighting::Uniform),
            Vec3::new(0.0, 1.0, 1.0).normalize()
        ));
        // Area: 2 * (0,0,1) + 0.125 * (0,1,0).
        assert!(close(
            at_origin(NormalWeighting::Area),
            Vec3::new(0.0, 0.125, 2.0).normalize()
        ));
        // Angle: 90 degrees * (0,0,1) + 45 degrees * (0,1,0), i.e. 2 : 1.
        assert!(close(
            at_origin(NormalWeighting::Angle),
            Vec3::new(0.0, 1.0, 2.0).normalize()
        ));
        // A vertex of one face only gets that face's normal under any weighting.
        for w in [
            NormalWeighting::Uniform,
            NormalWeighting::Area,
            NormalWeighting::Angle,
        ] {
            let mesh = generate(&positions, &[], &indices, options(w, None));
            assert!(close(mesh.normals[1], Vec3::Z));
            assert!(close(mesh.normals[3], Vec3::Y));
        }
    }

    #[test]
    fn angle_weighting_ignores_how_a_face_is_split() {
        // Two faces meeting at the origin, each spanning 90 degrees there:
        // one triangle with normal +Z, and a face with normal +X split into
        // two 45-degree triangles at the origin. Uniform weighting counts the
        // split face twice; angle weighting counts both faces the same.
        let o = Vec3::ZERO;
        let positions = vec![
            o,
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, -1.0, -1.0),
        ];
        // (-X) x (-Y) = +Z; (-Y) x (0,-1,-1) = +X; (0,-1,-1) x (-Z) = +X.
        let indices = vec![0, 1, 2, 0, 2, 4, 0, 4, 3];
        let mesh = generate(
            &positions,
            &[],
            &indices,
            options(NormalWeighting::Angle, None),
        );
        let n = mesh.normals[0];
        assert!(close(n, Vec3::new(1.0, 0.0, 1.0).normalize()), "{n}");
        let uniform = generate(
            &positions,
            &[],
            &indices,
            options(NormalWeighting::Uniform, None),
        );
        assert!(
            close(uniform.normals[0], Vec3::new(2.0, 0.0, 1.0).normalize()),
            "{}",
            uniform.normals[0]
        );
    }

    #[test]
    fn a_faceted_cube_soup_stays_a_cube_with_a_crease_angle() {
        let cube = MeshSpec::Cube.build().unwrap();
        let (positions, indices) = soup(&cube);
        let hard = generate(
            &positions,
            &[],
            &indices,
            options(NormalWeighting::Uniform, Some(30.0)),
        );
        // 6 faces x 4 corners, each with the face's own normal: the
        // built-in cube exactly.
        assert_eq!(hard.vertex_count(), 24);
        assert_eq!(hard.triangle_count(), 12);
        for t in 0..hard.triangle_count() {
            let [a, b, c] = hard.triangle(t).map(|i| hard.positions[i as usize]);
            let face = area_vector(a, b, c).normalize();
            for i in hard.triangle(t) {
                assert!(close(hard.normals[i as usize], face));
            }
        }

        // Without a crease angle the soup welds to 8 corners. Angle
        // weighting points them exactly along the diagonals: each of the
        // three faces at a corner spans 90 degrees there, whether as one
        // triangle or two.
        let smooth = generate(
            &positions,
            &[],
            &indices,
            options(NormalWeighting::Angle, None),
        );
        assert_eq!(smooth.vertex_count(), 8);
        for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
            assert!(close(*n, p.normalize()), "{p} {n}");
        }
    }

    #[test]
    fn a_welded_sphere_gets_normals_along_the_radius() {
        let sphere = MeshSpec::Icosphere { subdivisions: 3 }.build().unwrap();
        let (positions, indices) = soup(&sphere);
        for weighting in [
            NormalWeighting::Uniform,
            NormalWeighting::Area,
            NormalWeighting::Angle,
        ] {
            let mesh = generate(&positions, &[], &indices, options(weighting, None));
            assert_eq!(mesh.vertex_count(), sphere.vertex_count(), "welded");
            assert_eq!(mesh.triangle_count(), sphere.triangle_count());
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                assert!(n.dot(p.normalize()) > 0.995, "{weighting:?} {p} {n}");
            }
            // A crease angle larger than the facets' bend changes nothing.
            let creased = generate(&positions, &[], &indices, options(weighting, Some(30.0)));
            assert_eq!(creased.vertex_count(), sphere.vertex_count());
        }
    }

    #[test]
    fn a_soup_with_duplicated_positions_is_welded_before_averaging() {
        // Two triangles of a roof ridge, each with its own copies of the
        // ridge vertices: without welding each ridge vertex would keep its
        // own face's normal.
        let positions = vec![
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 1.0),
            // Copies of the two ridge vertices, then the other side.
            Vec3::new(0.0, 1.0, 1.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let indices = vec![0, 1, 2, 3, 4, 5];
        let mesh = generate(&positions, &[], &indices, NormalOptions::default());
        assert_eq!(mesh.vertex_count(), 4);
        let ridge = mesh
            .positions
            .iter()
            .position(|&p| p == Vec3::new(0.0, 1.0, 0.0))
            .unwrap();
        // The two faces are mirror images across x = 0: the ridge normal is +Y.
        assert!(
            close(mesh.normals[ridge], Vec3::Y),
            "{}",
            mesh.normals[ridge]
        );
        // -0.0 and 0.0 weld too.
        let signed = vec![Vec3::new(-0.0, 0.0, 0.0), Vec3::X, Vec3::Y, Vec3::ZERO];
        let m = generate(&signed, &[], &[0, 1, 2, 3, 2, 1], NormalOptions::default());
        assert_eq!(m.vertex_count(), 3);
    }

    #[test]
    fn degenerate_triangles_never_give_nan() {
        // A zero-area triangle alone, one sharing a vertex with a good
        // triangle, and a triangle with two identical corners.
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::X * 2.0,
            Vec3::Y,
            Vec3::new(5.0, 5.0, 5.0),
        ];
        let indices = vec![0, 1, 2, 0, 1, 3, 4, 4, 4];
        for weighting in [
            NormalWeighting::Uniform,
            NormalWeighting::Area,
            NormalWeighting::Angle,
        ] {
            for crease in [None, Some(0.0), Some(45.0), Some(180.0)] {
                let mesh = generate(&positions, &[], &indices, options(weighting, crease));
                mesh.validate().unwrap();
                for n in &mesh.normals {
                    assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-5, "{n}");
                }
                // The good triangle's normal wins at its vertices.
                let origin = mesh.indices[0] as usize;
                assert!(
                    close(mesh.normals[origin], Vec3::Z),
                    "{weighting:?} {crease:?}"
                );
                // The isolated point-triangle falls back to +Z.
                let lone = mesh.indices[6] as usize;
                assert_eq!(mesh.normals[lone], FALLBACK_NORMAL);
            }
        }
        assert_eq!(corner_angle(Vec3::ZERO, Vec3::ZERO, Vec3::X), 0.0);
    }

    #[test]
    fn texture_coordinates_travel_with_their_vertices_and_keep_seams() {
        // A quad soup in the XY plane whose two triangles meet along the
        // diagonal; the second triangle's copy of one diagonal corner has
        // other coordinates (a seam), the other copy the same ones.
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::ZERO,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::Y,
        ];
        let uv = vec![
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(0.5, 0.5),
            Vec2::new(0.0, 0.0),
        ];
        let sets = [uv.clone(), Vec::new()];
        let indices: Vec<u32> = (0..6).collect();
        let mesh =
            generate_with_texcoords(&positions, &[], &sets, &indices, NormalOptions::default());
        mesh.validate().unwrap();
        // The origin welds (same coordinates); (1, 1) stays two vertices.
        assert_eq!(mesh.vertex_count(), 5);
        assert!(mesh.texcoords[1].is_empty());
        for (corner, &i) in mesh.indices.iter().enumerate() {
            assert_eq!(mesh.positions[i as usize], positions[corner]);
            assert_eq!(mesh.texcoords[0][i as usize], uv[corner], "corner {corner}");
            assert!(close(mesh.normals[i as usize], Vec3::Z));
        }
    }

    #[test]
    fn weighting_names_parse() {
        assert_eq!("Area".parse(), Ok(NormalWeighting::Area));
        assert_eq!("angle".parse(), Ok(NormalWeighting::Angle));
        assert_eq!("uniform".parse(), Ok(NormalWeighting::Uniform));
        assert!("mean"
            .parse::<NormalWeighting>()
            .unwrap_err()
            .contains("uniform, area, angle"));
    }
}
