//! Where the light and its highlight are on the panels: the camera's
//! projection the page draws the light with (and inverts to drag it), and
//! the row the live profile starts on.

use glam::{Mat3, Mat4, Vec3};
use serde::Serialize;

use crate::compare::RgbaImage;
use crate::scene::{LightKind, Scene, SpecularModel};

/// What the page needs to draw the light on a panel and to turn a pointer
/// on a panel back into a light direction: the projection the renderer
/// uses (`camera.projection(aspect) * camera.view()`, column-major, image
/// pixels from clip space as Vulkan maps them, y down) and its inverse,
/// and the radius of the sphere about the origin a directional light is
/// drawn on (the scene's bounding radius, so on the unit sphere the marker
/// sits where the normal points at the light). A point or spot light is
/// drawn at its position, which the page computes from its controls as
/// [`super::view::View::light_kind`] does.
#[derive(Clone, Serialize)]
pub struct LightMarkerJson {
    /// World to clip space, column-major (glam's order).
    pub matrix: [f32; 16],
    /// Its inverse, clip to world space.
    pub inverse: [f32; 16],
    /// The sphere a directional light is drawn on.
    pub radius: f32,
    /// The eye, in world space (a directional light's marker on the far
    /// side of that sphere is drawn hollow).
    pub eye: [f32; 3],
}

impl LightMarkerJson {
    /// The marker's projection for `scene`, rendered square.
    pub fn new(scene: &Scene, radius: f32) -> LightMarkerJson {
        let m: Mat4 = scene.camera.projection(1.0) * scene.camera.view();
        LightMarkerJson {
            matrix: m.to_cols_array(),
            inverse: m.inverse().to_cols_array(),
            radius,
            eye: scene.camera.eye.to_array(),
        }
    }
}

/// The largest distance of a vertex from the origin, after its object's
/// transform (1 for the unit sphere); at least a small positive radius, so
/// that a degenerate scene still has a sphere to drag on.
pub fn scene_radius(scene: &Scene) -> f32 {
    let radius = scene
        .objects
        .iter()
        .flat_map(|o| {
            o.mesh
                .positions
                .iter()
                .map(move |p| o.transform.transform_point3(*p).length())
        })
        .filter(|r| r.is_finite())
        .fold(0.0_f32, f32::max);
    radius.max(1e-3)
}

/// The row of the highlight in `image`: the brightest pixel by Rec. 709
/// luma (what the profile plots), pixels of the `background` colour left
/// out. Where several pixels share the largest luma (a saturated
/// highlight), the middle of their rows, so that the profile crosses the
/// highlight's middle rather than its top edge. `None` for an image of
/// background only.
pub fn highlight_row(image: &RgbaImage, background: [u8; 4]) -> Option<u32> {
    let mut best = -1_i64;
    let (mut first, mut last) = (0, 0);
    for (y, row) in image.rows().enumerate() {
        for p in row {
            if p.0 == background {
                continue;
            }
            // Integer Rec. 709 weights (x10000): ties are exact.
            let luma =
                2126 * i64::from(p.0[0]) + 7152 * i64::from(p.0[1]) + 722 * i64::from(p.0[2]);
            if luma > best {
                best = luma;
                (first, last) = (y, y);
            } else if luma == best {
                last = y;
            }
        }
    }
    (best >= 0).then(|| ((first + last) / 2) as u32)
}

/// Whether the brightest pixel can be something else than the highlight:
/// a texture or vertex colours vary the surface's own brightness, so the
/// brightest pixel may be the brightest texel.
pub fn surface_varies(scene: &Scene) -> bool {
    scene
        .objects
        .iter()
        .any(|o| !o.textures.is_empty() || !o.mesh.colours.is_empty())
}

/// The row of the reflection point: the vertex (the mean of the vertices
/// that tie), facing the eye and lit, where the specular term peaks (n.h for Blinn, r.v for Phong, with the
/// infinite or local viewer of the scene), projected by the camera into an
/// image `size` rows high. Occlusion is not tested, so on a concave model
/// it can be a hidden vertex; `None` when no vertex is lit and in view.
/// `light` is the world-space light the view places.
pub fn reflection_row(scene: &Scene, light: LightKind, size: u32) -> Option<u32> {
    let view = scene.camera.view();
    let projection = scene.camera.projection(1.0);
    let local = scene.options.local_viewer;
    let blinn = scene.options.specular == SpecularModel::Blinn;
    // The best score, and the sum and count of the vertices that reach it:
    // a flat face's vertices tie, and their mean is the face's middle.
    let mut best: Option<(f32, Vec3, f32)> = None;
    for object in &scene.objects {
        let model_view = view * object.transform;
        let normals = Mat3::from_mat4(model_view).inverse().transpose();
        for (p, n) in object.mesh.positions.iter().zip(&object.mesh.normals) {
            let p = model_view.transform_point3(*p);
            let n = (normals * *n).normalize_or_zero();
            let to_eye = if local {
                (-p).normalize_or_zero()
            } else {
                Vec3::Z
            };
            if n.dot(-p) <= 0.0 {
                continue;
            }
            let l = match light {
                LightKind::Directional { direction } => view.transform_vector3(direction),
                LightKind::Point { position } | LightKind::Spot { position, .. } => {
                    view.transform_point3(position) - p
                }
            }
            .normalize_or_zero();
            if n.dot(l) <= 0.0 {
                continue;
            }
            let score = if blinn {
                n.dot((l + to_eye).normalize_or_zero())
            } else {
                (2.0 * n.dot(l) * n - l).dot(to_eye)
            };
            best = match best {
                Some((b, sum, count)) if (score - b).abs() <= 1e-5 => {
                    Some((b, sum + p, count + 1.0))
                }
                Some((b, _, _)) if score < b => best,
                _ => Some((score, p, 1.0)),
            };
        }
    }
    let (_, sum, count) = best?;
    let p = sum / count;
    let clip = projection * p.extend(1.0);
    if clip.w <= 0.0 {
        return None;
    }
    let y = (clip.y / clip.w + 1.0) * 0.5 * size as f32;
    (y.is_finite() && y >= 0.0).then(|| (y as u32).min(size.saturating_sub(1)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use image::Rgba;

    #[test]
    fn the_highlight_row_is_the_brightest_pixels_middle() {
        let background = [10, 10, 10, 255];
        let mut image = RgbaImage::from_pixel(8, 8, Rgba(background));
        assert_eq!(highlight_row(&image, background), None);
        image.put_pixel(1, 6, Rgba([100, 100, 100, 255]));
        assert_eq!(highlight_row(&image, background), Some(6));
        // A saturated blob over rows 2 to 5: its middle.
        for y in 2..=5 {
            image.put_pixel(4, y, Rgba([255, 255, 255, 255]));
        }
        assert_eq!(highlight_row(&image, background), Some(3));
        // Green weighs more than red in luma.
        let mut image = RgbaImage::from_pixel(4, 4, Rgba(background));
        image.put_pixel(0, 0, Rgba([255, 0, 0, 255]));
        image.put_pixel(0, 3, Rgba([0, 255, 0, 255]));
        assert_eq!(highlight_row(&image, background), Some(3));
    }

    #[test]
    fn the_reflection_row_is_where_the_normal_is_the_half_vector() {
        // On the (finely tessellated) default sphere, under a directional
        // light and the infinite viewer: n = h, projected (computed here
        // from the camera, apart from the function).
        let scene = Scene::default_scene();
        let camera = &scene.camera;
        for direction in [Vec3::new(-0.4, 0.6, 0.7), Vec3::new(0.5, -0.3, 0.8)] {
            let view = camera.view();
            let h = (view.transform_vector3(direction).normalize() + Vec3::Z).normalize();
            let point = view.inverse().transform_vector3(h);
            let ndc = (camera.projection(1.0) * view).project_point3(point);
            let expected = (ndc.y + 1.0) * 0.5 * 512.0;
            let row = reflection_row(&scene, LightKind::Directional { direction }, 512)
                .expect("a lit vertex");
            // A vertex, not the exact point: the 64x32 sphere's rows of
            // vertices are about 20 pixels apart at 512, so within half that.
            assert!(
                (row as f32 - expected).abs() <= 11.0,
                "{direction}: row {row}, expected {expected}"
            );
        }
        // A light behind the sphere lights nothing the eye sees... except
        // the rim; one straight behind lights no facing vertex.
        let behind = LightKind::Directional {
            direction: Vec3::new(0.0, 0.0, -1.0),
        };
        assert_eq!(reflection_row(&scene, behind, 512), None);
        assert!(!surface_varies(&scene));
    }

    #[test]
    fn the_marker_projection_is_the_cameras_and_inverts() {
        let scene = Scene::default_scene();
        let marker = LightMarkerJson::new(&scene, scene_radius(&scene));
        assert!((marker.radius - 1.0).abs() < 1e-5, "{}", marker.radius);
        let m = Mat4::from_cols_array(&marker.matrix);
        let inverse = Mat4::from_cols_array(&marker.inverse);
        // The origin is the middle of the image; +Y world is up, which is
        // towards row 0 (clip y negative) after Vulkan's flip.
        let centre = m.project_point3(Vec3::ZERO);
        assert!(centre.x.abs() < 1e-6 && centre.y.abs() < 1e-6);
        assert!(m.project_point3(Vec3::Y).y < 0.0);
        let p = Vec3::new(0.3, -0.2, 0.5);
        let back = inverse.project_point3(m.project_point3(p));
        assert!((back - p).length() < 1e-4, "{back}");
    }
}
