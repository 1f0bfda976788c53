//! A camera and a light for scenes that bring neither: frame the bounding
//! sphere of everything drawn, and light it from over the viewer's shoulder.

use glam::Vec3;

use super::{Camera, Light, LightKind, Object};

/// Where an automatic camera looks from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum View {
    /// From +Z looking down -Z, +Y up (OpenGL's default view direction).
    #[default]
    Front,
    /// From +X looking down -X, +Y up.
    Side,
    /// From +Y looking down -Y, -Z up (the front of the model at the bottom).
    Top,
    /// From (1, 1, 1) toward the centre, +Y up.
    Iso,
    /// From the front, 30 degrees to the right and 20 degrees above, +Y up:
    /// the three-quarter view model viewers open with, which shows the
    /// front, a side and the top of a box at once. The default for glTF
    /// models without a camera.
    ThreeQuarter,
}

impl View {
    /// The names accepted by [`str::parse`].
    pub const NAMES: [&'static str; 5] = ["front", "side", "top", "iso", "three-quarter"];

    /// Unit direction from the centre toward the eye, and the up vector.
    fn axes(self) -> (Vec3, Vec3) {
        match self {
            View::Front => (Vec3::Z, Vec3::Y),
            View::Side => (Vec3::X, Vec3::Y),
            View::Top => (Vec3::Y, Vec3::NEG_Z),
            View::Iso => (Vec3::ONE.normalize(), Vec3::Y),
            View::ThreeQuarter => {
                let (azimuth, elevation) = (30f32.to_radians(), 20f32.to_radians());
                let toward_eye = Vec3::new(
                    azimuth.sin() * elevation.cos(),
                    elevation.sin(),
                    azimuth.cos() * elevation.cos(),
                );
                (toward_eye, Vec3::Y)
            }
        }
    }
}

impl std::str::FromStr for View {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "front" => Ok(View::Front),
            "side" => Ok(View::Side),
            "top" => Ok(View::Top),
            "iso" => Ok(View::Iso),
            "three-quarter" | "threequarter" | "3/4" => Ok(View::ThreeQuarter),
            _ => Err(format!(
                "unknown view {s:?} (expected {})",
                View::NAMES.join(", ")
            )),
        }
    }
}

/// The bounding sphere (centre, radius) of every object's world-space
/// vertices: the centre of their box, the radius to its farthest vertex.
/// `None` when nothing has a vertex.
pub fn bounding_sphere(objects: &[Object]) -> Option<(Vec3, f32)> {
    // Two passes over the vertices, without collecting them: a
    // million-vertex model would otherwise copy its positions once more.
    fn world(o: &Object) -> impl Iterator<Item = Vec3> + '_ {
        let transform = o.transform;
        o.mesh
            .positions
            .iter()
            .map(move |&p| transform.transform_point3(p))
    }
    let (lo, hi) = objects.iter().flat_map(world).fold(
        None,
        |bounds: Option<(Vec3, Vec3)>, p| match bounds {
            None => Some((p, p)),
            Some((lo, hi)) => Some((lo.min(p), hi.max(p))),
        },
    )?;
    let centre = 0.5 * (lo + hi);
    let radius = objects
        .iter()
        .flat_map(world)
        .map(|p| p.distance_squared(centre))
        .fold(0.0f32, f32::max)
        .sqrt();
    Some((centre, radius))
}

/// The field of view automatic cameras use, in degrees (the default camera's).
pub const FRAMING_FOV_DEGREES: f32 = 40.0;

/// A camera from `view` that fits the sphere (centre, radius) in an image of
/// the given aspect (width / height), with a little margin: the sphere
/// touches neither the narrower field of view's edges nor the clip planes.
pub fn frame(centre: Vec3, radius: f32, view: View, aspect: f32) -> Camera {
    let (toward_eye, up) = view.axes();
    // A point (or empty) model still needs a distance to stand at.
    let radius = if radius > 1e-6 && radius.is_finite() {
        radius
    } else {
        1.0
    };
    let half_vertical = (FRAMING_FOV_DEGREES.to_radians() * 0.5).tan();
    let aspect = if aspect.is_finite() && aspect > 0.0 {
        aspect
    } else {
        1.0
    };
    let half_narrow = half_vertical * aspect.min(1.0);
    // The sphere fills the narrower half-angle: d = r / sin(atan(t)).
    let margin = 1.1;
    let distance = margin * radius * (1.0 + half_narrow * half_narrow).sqrt() / half_narrow;
    Camera {
        eye: centre + toward_eye * distance,
        target: centre,
        up,
        fov_y_degrees: FRAMING_FOV_DEGREES,
        near: (distance - radius * 1.5).max(distance * 1e-3),
        far: distance + radius * 1.5,
        ..Camera::default()
    }
}

/// The light of scenes without one: a white directional light from above,
/// to the left and behind the viewer, in the camera's frame (the default
/// scene's light direction, (-3, 4, 5), seen from its camera). It has no
/// position, so it suits models of any size.
pub fn default_light(camera: &Camera) -> Light {
    let back = (camera.eye - camera.target).normalize_or(Vec3::Z);
    let right = camera.up.cross(back).normalize_or(Vec3::X);
    let up = back.cross(right);
    Light::white(LightKind::Directional {
        direction: (-3.0 * right + 4.0 * up + 5.0 * back).normalize(),
    })
}

/// Diffuse intensity of [`model_light`]: with GL's global ambient of 0.2
/// and a base colour of 1 (Ka = Kd = 1) the lit colour peaks at 0.9, so a
/// white or textured model keeps its shading and its highlight shows
/// above it instead of everything saturating to white.
pub const MODEL_LIGHT_DIFFUSE: f32 = 0.7;

/// The light of glTF models that bring none: [`default_light`]'s direction,
/// diffuse [`MODEL_LIGHT_DIFFUSE`], specular 1. glTF's base colours are
/// reflectances up to 1, which GL's full-intensity light saturates.
pub fn model_light(camera: &Camera) -> Light {
    let mut light = default_light(camera);
    light.diffuse = Vec3::splat(MODEL_LIGHT_DIFFUSE);
    light
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Material, MeshSpec};
    use glam::Mat4;

    #[test]
    fn framing_fits_the_sphere_in_the_narrow_field_of_view() {
        let c = Vec3::new(1.0, 2.0, 3.0);
        for (view, aspect) in [
            (View::Front, 1.0),
            (View::Side, 0.5),
            (View::Top, 2.0),
            (View::Iso, 1.0),
        ] {
            let camera = frame(c, 2.0, view, aspect);
            assert!(camera.problem().is_none(), "{view:?}");
            let d = camera.eye.distance(c);
            // Angle the sphere subtends, against the narrower half field of view.
            let subtends = (2.0 / d).asin();
            let half_v = (FRAMING_FOV_DEGREES.to_radians() * 0.5).tan();
            let narrow = (half_v * aspect.min(1.0)).atan();
            assert!(
                subtends < narrow && subtends > 0.8 * narrow,
                "{view:?} {subtends} {narrow}"
            );
            assert!(camera.near < d - 2.0 && camera.far > d + 2.0);
        }
        let front = frame(Vec3::ZERO, 1.0, View::Front, 1.0);
        assert!(front.eye.x == 0.0 && front.eye.y == 0.0 && front.eye.z > 0.0);
        let top = frame(Vec3::ZERO, 1.0, View::Top, 1.0);
        assert!(top.eye.y > 0.0 && top.up == Vec3::NEG_Z);
        // Degenerate sizes still give a usable camera.
        assert!(frame(Vec3::ZERO, 0.0, View::Front, f32::NAN)
            .problem()
            .is_none());
    }

    #[test]
    fn the_bounding_sphere_covers_every_transformed_vertex() {
        let mut object =
            crate::scene::Object::new(MeshSpec::Cube.build().unwrap(), Material::default());
        object.transform =
            Mat4::from_translation(Vec3::new(10.0, 0.0, 0.0)) * Mat4::from_scale(Vec3::splat(2.0));
        let (centre, radius) = bounding_sphere(&[object]).unwrap();
        assert!((centre - Vec3::new(10.0, 0.0, 0.0)).length() < 1e-5);
        assert!((radius - 2.0 * 3f32.sqrt()).abs() < 1e-5);
        assert_eq!(bounding_sphere(&[]), None);
    }

    #[test]
    fn the_default_light_comes_from_over_the_viewers_shoulder() {
        let camera = Camera::default();
        let LightKind::Directional { direction } = default_light(&camera).kind else {
            panic!("not directional");
        };
        assert!((direction - Vec3::new(-3.0, 4.0, 5.0).normalize()).length() < 1e-5);
        let side = frame(Vec3::ZERO, 1.0, View::Side, 1.0);
        let LightKind::Directional { direction } = default_light(&side).kind else {
            panic!("not directional");
        };
        // Lights the side facing the camera (+X), from above.
        assert!(direction.x > 0.5 && direction.y > 0.4);
    }
}
