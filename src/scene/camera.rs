//! The pinhole camera: where the eye is, what it looks at, and how the
//! frustum maps to Vulkan's clip space.

use glam::{Mat4, Vec3};

/// A perspective camera described the way `gluLookAt` and `gluPerspective`
/// describe one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position in world space.
    pub eye: Vec3,
    /// The point the eye looks at.
    pub target: Vec3,
    /// Up direction; need not be orthogonal to the view direction.
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_degrees: f32,
    /// Near clipping distance (> 0).
    pub near: f32,
    /// Far clipping distance (> near).
    pub far: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: Vec3::new(0.0, 0.0, 3.5),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 40.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Camera {
    /// World to eye space: the eye at the origin looking down -Z with +Y up,
    /// as in OpenGL.
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// Eye space to Vulkan clip space for an image of the given aspect
    /// (width / height).
    ///
    /// It has the frustum of `gluPerspective` but maps depth to [0, 1] and
    /// flips Y, because Vulkan's framebuffer Y points down. Flipping here
    /// (rather than with a negative viewport height) keeps the rows of the
    /// read-back image in top-to-bottom order, and it turns GL's
    /// counter-clockwise front faces into Vulkan's counter-clockwise front
    /// faces in framebuffer coordinates.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        let mut m =
            Mat4::perspective_rh(self.fov_y_degrees.to_radians(), aspect, self.near, self.far);
        m.y_axis.y = -m.y_axis.y;
        m
    }

    /// Why this camera cannot produce an image, if it cannot.
    pub fn problem(&self) -> Option<String> {
        let finite = self.eye.is_finite()
            && self.target.is_finite()
            && self.up.is_finite()
            && self.fov_y_degrees.is_finite()
            && self.near.is_finite()
            && self.far.is_finite();
        if !finite {
            return Some("values must be finite numbers".into());
        }
        let forward = self.target - self.eye;
        if forward.length_squared() < 1e-12 {
            return Some("eye and target are the same point".into());
        }
        if self.up.length_squared() < 1e-12
            || forward.cross(self.up).length_squared()
                < 1e-12 * forward.length_squared() * self.up.length_squared()
        {
            return Some("up vector is zero or parallel to the view direction".into());
        }
        if !(self.fov_y_degrees > 0.0 && self.fov_y_degrees < 180.0) {
            return Some(format!(
                "field of view must be in (0, 180) degrees, got {}",
                self.fov_y_degrees
            ));
        }
        if !(self.near > 0.0 && self.far > self.near) {
            return Some(format!(
                "clip planes need 0 < near < far, got near {} far {}",
                self.near, self.far
            ));
        }
        None
    }
}
