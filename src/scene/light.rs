//! Light sources of OpenGL's fixed-function model.

use glam::{Vec3, Vec4};

/// What kind of light, and where it is. Positions and directions are in
/// the light's [`LightSpace`]: world-space ones are moved to eye space by
/// the camera's view matrix, as `glLightfv(GL_POSITION)` does with the
/// model-view matrix current at the time; eye-space ones are used as given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// A light at infinity (GL position with w = 0). `direction` points
    /// from the scene toward the light.
    Directional {
        /// Toward the light; need not be unit length.
        direction: Vec3,
    },
    /// A point light radiating in every direction.
    Point {
        /// Position in world space.
        position: Vec3,
    },
    /// A point light restricted to a cone.
    Spot {
        /// Position in world space.
        position: Vec3,
        /// Axis of the cone, pointing away from the light.
        direction: Vec3,
        /// Half-angle of the cone in degrees, in [0, 90].
        cutoff_degrees: f32,
        /// Falloff toward the rim: the spot factor is cos(angle)^exponent.
        exponent: f32,
    },
}

impl LightKind {
    /// The light `glLightfv(GL_POSITION, [x, y, z, w])` makes: w = 0 is a
    /// directional light toward (x, y, z); any other w a point light at
    /// (x, y, z) / w. GL keeps the position homogeneous, transforms it by
    /// the model-view matrix and, for w != 0, lights with the vector from
    /// the vertex to the dehomogenised point (GL 2.1 section 2.14.1); the
    /// view matrix is affine (its last row is 0, 0, 0, 1), so dividing by w
    /// first gives the same point, the same direction and the same
    /// attenuation distance. `None` for a non-finite position.
    pub fn from_gl_position(position: Vec4) -> Option<LightKind> {
        if !position.is_finite() {
            return None;
        }
        Some(if position.w == 0.0 {
            LightKind::Directional {
                direction: position.truncate(),
            }
        } else {
            LightKind::Point {
                position: position.truncate() / position.w,
            }
        })
    }

    /// The same light moved: positions mapped by `point`, directions (a
    /// directional light's, a spot's axis) by `direction`. Cone and
    /// exponent stay. Used for node transforms and for orbiting lights.
    pub fn moved(self, point: impl Fn(Vec3) -> Vec3, direction: impl Fn(Vec3) -> Vec3) -> Self {
        match self {
            LightKind::Directional { direction: d } => LightKind::Directional {
                direction: direction(d),
            },
            LightKind::Point { position } => LightKind::Point {
                position: point(position),
            },
            LightKind::Spot {
                position,
                direction: d,
                cutoff_degrees,
                exponent,
            } => LightKind::Spot {
                position: point(position),
                direction: direction(d),
                cutoff_degrees,
                exponent,
            },
        }
    }
}

/// The coordinates a light's position and direction are given in: which
/// model-view matrix was current when a GL program called
/// `glLightfv(GL_POSITION)` and `glLightfv(GL_SPOT_DIRECTION)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LightSpace {
    /// World space (the default): set after the view transform, so the
    /// light stays put in the scene when the camera moves.
    #[default]
    World,
    /// Eye space: set while the model-view matrix is the identity, before
    /// the view transform, so the light moves with the camera (a
    /// headlight). GL's initial light position, (0, 0, 1, 0), is one.
    Eye,
}

impl std::str::FromStr for LightSpace {
    type Err = String;
    /// `world` or `eye`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "world" => Ok(LightSpace::World),
            "eye" => Ok(LightSpace::Eye),
            _ => Err(format!("unknown light space {s:?} (expected world or eye)")),
        }
    }
}

/// One light with its three colours and distance attenuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Kind and placement.
    pub kind: LightKind,
    /// The coordinates of `kind`'s position and direction.
    pub space: LightSpace,
    /// Ambient intensity Ia_i.
    pub ambient: Vec3,
    /// Diffuse intensity Id_i.
    pub diffuse: Vec3,
    /// Specular intensity Is_i.
    pub specular: Vec3,
    /// Constant, linear and quadratic attenuation (kc, kl, kq); ignored for
    /// directional lights, as in GL.
    pub attenuation: [f32; 3],
}

impl Light {
    /// A white light (diffuse and specular 1, ambient 0, no attenuation), as
    /// GL's `GL_LIGHT0` defaults.
    pub fn white(kind: LightKind) -> Self {
        Light {
            kind,
            space: LightSpace::World,
            ambient: Vec3::ZERO,
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
            attenuation: [1.0, 0.0, 0.0],
        }
    }

    /// Why this light is not usable, if it is not.
    pub fn problem(&self) -> Option<String> {
        let colours = [self.ambient, self.diffuse, self.specular];
        if colours
            .iter()
            .any(|c| !c.is_finite() || c.min_element() < 0.0)
        {
            return Some("light colours must be finite and non-negative".into());
        }
        let [kc, kl, kq] = self.attenuation;
        if ![kc, kl, kq].iter().all(|a| a.is_finite() && *a >= 0.0) {
            return Some("attenuation factors must be finite and non-negative".into());
        }
        match self.kind {
            LightKind::Directional { direction } => {
                if !direction.is_finite() || direction.length_squared() == 0.0 {
                    return Some("a directional light needs a finite, non-zero direction".into());
                }
            }
            LightKind::Point { position } => {
                if !position.is_finite() {
                    return Some("light position must be finite".into());
                }
            }
            LightKind::Spot {
                position,
                direction,
                cutoff_degrees,
                exponent,
            } => {
                if !position.is_finite() {
                    return Some("light position must be finite".into());
                }
                if !direction.is_finite() || direction.length_squared() == 0.0 {
                    return Some("a spot light needs a finite, non-zero direction".into());
                }
                if !(0.0..=90.0).contains(&cutoff_degrees) {
                    return Some(format!(
                        "spot cutoff must be in [0, 90] degrees, got {cutoff_degrees}"
                    ));
                }
                if !(exponent.is_finite() && exponent >= 0.0) {
                    return Some(format!(
                        "spot exponent must be finite and >= 0, got {exponent}"
                    ));
                }
            }
        }
        if !matches!(self.kind, LightKind::Directional { .. })
            && kc == 0.0
            && kl == 0.0
            && kq == 0.0
        {
            return Some(
                "attenuation factors cannot all be zero (the light would be infinitely bright)"
                    .into(),
            );
        }
        None
    }
}
