//! Surface materials of OpenGL's fixed-function model.

use glam::Vec3;

/// The material coefficients of the lighting equation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ka: reflects the global and per-light ambient intensities.
    pub ambient: Vec3,
    /// Kd: Lambertian reflectance.
    pub diffuse: Vec3,
    /// Ks: specular reflectance.
    pub specular: Vec3,
    /// Ke: light the surface emits itself.
    pub emission: Vec3,
    /// Specular exponent, any value >= 0 (GL limits it to 128; we do not).
    pub shininess: f32,
    /// Alpha of the result: GL takes it from the diffuse colour.
    pub alpha: f32,
}

impl Default for Material {
    /// GL's default material: ambient 0.2, diffuse 0.8, no specular or
    /// emission, shininess 0.
    fn default() -> Self {
        Material {
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            emission: Vec3::ZERO,
            shininess: 0.0,
            alpha: 1.0,
        }
    }
}

impl Material {
    /// A material whose ambient and diffuse are `colour` (scaled for
    /// ambient), with a white highlight of the given shininess.
    pub fn plastic(colour: Vec3, shininess: f32) -> Self {
        Material {
            ambient: colour,
            diffuse: colour,
            specular: Vec3::ONE,
            emission: Vec3::ZERO,
            shininess,
            alpha: 1.0,
        }
    }

    /// Why this material is not usable, if it is not.
    pub fn problem(&self) -> Option<String> {
        let colours = [self.ambient, self.diffuse, self.specular, self.emission];
        if colours
            .iter()
            .any(|c| !c.is_finite() || c.min_element() < 0.0)
        {
            return Some("material colours must be finite and non-negative".into());
        }
        if !(self.shininess.is_finite() && self.shininess >= 0.0) {
            return Some(format!(
                "shininess must be finite and >= 0, got {}",
                self.shininess
            ));
        }
        if !(self.alpha.is_finite() && (0.0..=1.0).contains(&self.alpha)) {
            return Some(format!("alpha must be in [0, 1], got {}", self.alpha));
        }
        None
    }
}
