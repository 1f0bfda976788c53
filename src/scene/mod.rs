//! The scene model: camera, lights, materials, objects and lighting
//! options. Pure data on the CPU; nothing here knows about Vulkan.

mod builder;
mod camera;
pub mod framing;
mod light;
mod material;
pub mod mesh;
pub mod normals;
pub mod primitives;
pub mod texture;
pub mod vertex_cache;

pub use builder::SceneBuilder;
pub use camera::{Camera, Projection};
pub use light::{Light, LightKind, LightSpace};
pub use material::Material;
pub use mesh::{Mesh, MeshError};
pub use primitives::MeshSpec;
pub use texture::{ObjectTextures, Texture, TextureImage};

use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};

use crate::shared_constants::MAX_LIGHTS;

/// Which specular term the equation uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SpecularModel {
    /// Blinn's half vector, max(n.h, 0)^shininess: OpenGL's.
    #[default]
    Blinn,
    /// Phong's reflection vector, max(r.v, 0)^shininess.
    Phong,
}

/// Which terms of the lighting sum are drawn; the notes' figure
/// "ambient + diffuse + specular = final" renders them one at a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Components {
    /// Ka * Ia (global and per light).
    pub ambient: bool,
    /// Kd * Id * max(n.l, 0).
    pub diffuse: bool,
    /// Ks * Is * S.
    pub specular: bool,
    /// Ke.
    pub emission: bool,
}

impl Components {
    /// Every term: the full equation.
    pub const ALL: Components = Components {
        ambient: true,
        diffuse: true,
        specular: true,
        emission: true,
    };
    /// No term: a black image (useful only as a starting point).
    pub const NONE: Components = Components {
        ambient: false,
        diffuse: false,
        specular: false,
        emission: false,
    };
}

impl Default for Components {
    fn default() -> Self {
        Components::ALL
    }
}

/// `glCullFace`, with `GL_CULL_FACE` enabled (anything but `None`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CullFace {
    /// `GL_CULL_FACE` disabled: every triangle is drawn (GL's default).
    #[default]
    None,
    /// `GL_BACK`: back faces are not drawn.
    Back,
    /// `GL_FRONT`: front faces are not drawn.
    Front,
    /// `GL_FRONT_AND_BACK`: no triangle is drawn.
    FrontAndBack,
}

/// `glFrontFace`: which winding on screen is a front face. It decides
/// culling and, under two-sided lighting, which material and normal a
/// triangle gets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FrontFace {
    /// `GL_CCW`: counter-clockwise in window coordinates is front (GL's default).
    #[default]
    CounterClockwise,
    /// `GL_CW`: clockwise is front.
    Clockwise,
}

impl std::str::FromStr for CullFace {
    type Err = String;
    /// `none`, `back`, `front` or `front_and_back` (also `front-and-back`).
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().replace('-', "_").as_str() {
            "none" => Ok(CullFace::None),
            "back" => Ok(CullFace::Back),
            "front" => Ok(CullFace::Front),
            "front_and_back" => Ok(CullFace::FrontAndBack),
            _ => Err(format!(
                "unknown cull_face {s:?} (expected none, back, front or front_and_back)"
            )),
        }
    }
}

impl std::str::FromStr for FrontFace {
    type Err = String;
    /// `ccw` or `cw`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "ccw" => Ok(FrontFace::CounterClockwise),
            "cw" => Ok(FrontFace::Clockwise),
            _ => Err(format!("unknown front_face {s:?} (expected ccw or cw)")),
        }
    }
}

/// `glProvokingVertex` (GL 3.2, `ARB_provoking_vertex`): which vertex of a
/// triangle gives its colour under GL's flat shading (`gl-flat`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ProvokingVertex {
    /// `GL_LAST_VERTEX_CONVENTION`: the last vertex as listed (GL's
    /// default, and GL 2.1's only rule).
    #[default]
    Last,
    /// `GL_FIRST_VERTEX_CONVENTION`: the first vertex as listed.
    First,
}

impl std::str::FromStr for ProvokingVertex {
    type Err = String;
    /// `last` or `first`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "last" => Ok(ProvokingVertex::Last),
            "first" => Ok(ProvokingVertex::First),
            _ => Err(format!(
                "unknown provoking_vertex {s:?} (expected last or first)"
            )),
        }
    }
}

/// `glShadeModel` for one object's draw. The render's shading model says
/// how every other object is drawn; this changes it only where the render's
/// model is one of GL's fixed-function ones (`gouraud`, which is
/// `GL_SMOOTH`, and `gl-flat`, which is `GL_FLAT`), as a GL program that
/// switches `glShadeModel` between draws does: see
/// [`crate::shading::ShadingModel::for_object`] and docs/scene-format.md,
/// "State per object".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShadeModel {
    /// `GL_FLAT`: each triangle takes its provoking vertex's colour
    /// (shadelab's `gl-flat`).
    Flat,
    /// `GL_SMOOTH`: colours interpolated (shadelab's `gouraud`).
    Smooth,
}

impl std::str::FromStr for ShadeModel {
    type Err = String;
    /// `flat` or `smooth`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "flat" => Ok(ShadeModel::Flat),
            "smooth" => Ok(ShadeModel::Smooth),
            _ => Err(format!(
                "unknown shade_model {s:?} (expected flat or smooth)"
            )),
        }
    }
}

/// What happens to a normal after the normal matrix (the inverse-transpose
/// of the model-view's upper 3x3) has transformed it: GL's `GL_NORMALIZE`
/// and `GL_RESCALE_NORMAL` switches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum NormalMode {
    /// `GL_NORMALIZE`: made unit length per vertex (and, per pixel, again
    /// after interpolation). Correct for any transform; shadelab's default.
    #[default]
    Normalize,
    /// `GL_RESCALE_NORMAL`: multiplied by 1 / |third row of the inverse of
    /// the model-view's upper 3x3| (GL 2.1 section 2.11.3), which makes
    /// unit normals unit length again under a uniform scale, but not under
    /// a non-uniform one.
    Rescale,
    /// Neither enabled (GL's default): the transformed normal is used as it
    /// is, so an object scaled by s is lit as if its normals were 1/s long
    /// (too bright when shrunk, too dark when enlarged).
    None,
}

impl std::str::FromStr for NormalMode {
    type Err = String;
    /// `normalize` (or `normalise`), `rescale` or `none`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "normalize" | "normalise" => Ok(NormalMode::Normalize),
            "rescale" => Ok(NormalMode::Rescale),
            "none" => Ok(NormalMode::None),
            _ => Err(format!(
                "unknown normals {s:?} (expected normalize, rescale or none)"
            )),
        }
    }
}

/// What a vertex colour does to the material: `glColorMaterial` with
/// `GL_COLOR_MATERIAL` enabled (the material colour it names is replaced by
/// the vertex colour, on front and back faces), disabled, or glTF's rule.
///
/// Meshes without vertex colours have white ones, GL's initial current
/// colour. Vertex colours carry no alpha: where the diffuse colour is
/// replaced, its alpha becomes 1, as after `glColor3f`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ColourMaterial {
    /// Not a GL mode: the vertex colour multiplies Ka and Kd (glTF's
    /// `COLOR_0`). shadelab's default.
    #[default]
    Multiply,
    /// `GL_COLOR_MATERIAL` disabled (GL's initial state): vertex colours
    /// are ignored.
    None,
    /// `GL_AMBIENT`: replaces Ka.
    Ambient,
    /// `GL_DIFFUSE`: replaces Kd.
    Diffuse,
    /// `GL_AMBIENT_AND_DIFFUSE` (GL's mode when enabled): replaces Ka and Kd.
    AmbientAndDiffuse,
    /// `GL_SPECULAR`: replaces Ks.
    Specular,
    /// `GL_EMISSION`: replaces Ke.
    Emission,
}

impl std::str::FromStr for ColourMaterial {
    type Err = String;
    /// `multiply`, `none`, `ambient`, `diffuse`, `ambient_and_diffuse`
    /// (also `ambient-and-diffuse`), `specular` or `emission`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().replace('-', "_").as_str() {
            "multiply" => Ok(ColourMaterial::Multiply),
            "none" => Ok(ColourMaterial::None),
            "ambient" => Ok(ColourMaterial::Ambient),
            "diffuse" => Ok(ColourMaterial::Diffuse),
            "ambient_and_diffuse" => Ok(ColourMaterial::AmbientAndDiffuse),
            "specular" => Ok(ColourMaterial::Specular),
            "emission" => Ok(ColourMaterial::Emission),
            _ => Err(format!(
                "unknown colour_material {s:?} (expected multiply, none, ambient, diffuse, ambient_and_diffuse, specular or emission)"
            )),
        }
    }
}

/// The `face` of `glColorMaterial(face, mode)`: which faces' material the
/// vertex colour replaces. glTF's multiply (not a GL mode) applies to both.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ColourMaterialFace {
    /// `GL_FRONT_AND_BACK` (GL's initial value).
    #[default]
    FrontAndBack,
    /// `GL_FRONT`: the back material keeps its own colours.
    Front,
    /// `GL_BACK`: the front material keeps its own colours (and so do back
    /// faces without two-sided lighting, which GL lights with the front
    /// material).
    Back,
}

impl ColourMaterialFace {
    /// Whether the vertex colour reaches the material of the `back` (true)
    /// or front (false) face.
    pub fn reaches(self, back: bool) -> bool {
        match self {
            ColourMaterialFace::FrontAndBack => true,
            ColourMaterialFace::Front => !back,
            ColourMaterialFace::Back => back,
        }
    }
}

impl std::str::FromStr for ColourMaterialFace {
    type Err = String;
    /// `front_and_back` (also `front-and-back` or `both`), `front` or `back`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().replace('-', "_").as_str() {
            "front_and_back" | "both" => Ok(ColourMaterialFace::FrontAndBack),
            "front" => Ok(ColourMaterialFace::Front),
            "back" => Ok(ColourMaterialFace::Back),
            _ => Err(format!(
                "unknown colour_material_face {s:?} (expected front_and_back, front or back)"
            )),
        }
    }
}

/// The global switches of GL's light model (`glLightModel`), and the GL
/// state that decides how triangles are lit and drawn around it
/// (face culling and winding).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightingOptions {
    /// Ia_global, GL's `GL_LIGHT_MODEL_AMBIENT` (default 0.2).
    pub global_ambient: Vec3,
    /// `GL_LIGHT_MODEL_LOCAL_VIEWER`: v points at the eye instead of +Z.
    pub local_viewer: bool,
    /// `GL_LIGHT_MODEL_TWO_SIDE`: back faces use the flipped normal and the
    /// back material.
    pub two_sided: bool,
    /// Blinn or Phong specular.
    pub specular: SpecularModel,
    /// The terms drawn.
    pub components: Components,
    /// `GL_LIGHT_MODEL_COLOR_CONTROL = GL_SEPARATE_SPECULAR_COLOR` (true) or
    /// `GL_SINGLE_COLOR` (false, GL's default). Per vertex, GL then clamps
    /// the primary (emission + ambient + diffuse) and the secondary
    /// (specular) colour separately, interpolates them separately and adds
    /// them per fragment (after texturing). Per pixel it changes nothing.
    pub separate_specular: bool,
    /// `glCullFace` / `GL_CULL_FACE`.
    pub cull_face: CullFace,
    /// `glFrontFace`.
    pub front_face: FrontFace,
    /// `GL_NORMALIZE`, `GL_RESCALE_NORMAL` or neither.
    pub normals: NormalMode,
    /// `glColorMaterial` / `GL_COLOR_MATERIAL`, or glTF's multiply.
    pub colour_material: ColourMaterial,
    /// `glColorMaterial`'s face.
    pub colour_material_face: ColourMaterialFace,
    /// `glProvokingVertex`: the vertex whose colour a `gl-flat` triangle
    /// takes.
    pub provoking_vertex: ProvokingVertex,
}

impl Default for LightingOptions {
    fn default() -> Self {
        LightingOptions {
            global_ambient: Vec3::splat(0.2),
            local_viewer: false,
            two_sided: false,
            specular: SpecularModel::Blinn,
            components: Components::ALL,
            separate_specular: false,
            cull_face: CullFace::None,
            front_face: FrontFace::CounterClockwise,
            normals: NormalMode::Normalize,
            colour_material: ColourMaterial::Multiply,
            colour_material_face: ColourMaterialFace::FrontAndBack,
            provoking_vertex: ProvokingVertex::Last,
        }
    }
}

/// The GL state a program changes between draws (`glEnable(GL_NORMALIZE)`,
/// `glColorMaterial`, `glCullFace`, `glFrontFace`, `glShadeModel`), for
/// one object: each `None` takes the scene's value from
/// [`LightingOptions`] (the shade model: the render's shading model).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ObjectState {
    /// `GL_NORMALIZE`, `GL_RESCALE_NORMAL` or neither, for this draw.
    pub normals: Option<NormalMode>,
    /// `glColorMaterial` / `GL_COLOR_MATERIAL`, for this draw.
    pub colour_material: Option<ColourMaterial>,
    /// `glColorMaterial`'s face, for this draw.
    pub colour_material_face: Option<ColourMaterialFace>,
    /// `glCullFace` / `GL_CULL_FACE`, for this draw.
    pub cull_face: Option<CullFace>,
    /// `glFrontFace`, for this draw.
    pub front_face: Option<FrontFace>,
    /// `glShadeModel`, for this draw; it applies where the render's model
    /// is `gouraud` or `gl-flat` ([`ShadeModel`]).
    pub shade_model: Option<ShadeModel>,
}

impl ObjectState {
    /// This state, with `other`'s settings where this one sets nothing.
    pub fn or(&self, other: &ObjectState) -> ObjectState {
        ObjectState {
            normals: self.normals.or(other.normals),
            colour_material: self.colour_material.or(other.colour_material),
            colour_material_face: self.colour_material_face.or(other.colour_material_face),
            cull_face: self.cull_face.or(other.cull_face),
            front_face: self.front_face.or(other.front_face),
            shade_model: self.shade_model.or(other.shade_model),
        }
    }
}

impl LightingOptions {
    /// The options one object is drawn with: the scene's, with what the
    /// object's `state` sets in their place.
    pub fn for_object(&self, state: &ObjectState) -> LightingOptions {
        LightingOptions {
            normals: state.normals.unwrap_or(self.normals),
            colour_material: state.colour_material.unwrap_or(self.colour_material),
            colour_material_face: state
                .colour_material_face
                .unwrap_or(self.colour_material_face),
            cull_face: state.cull_face.unwrap_or(self.cull_face),
            front_face: state.front_face.unwrap_or(self.front_face),
            ..*self
        }
    }
}

/// A mesh placed in the world with its materials.
///
/// The mesh is drawn as listed, through `transform`, as a GL program draws
/// it: a transform with a negative determinant (a mirror) turns the
/// counter-clockwise triangles of its mesh clockwise on screen, so under
/// `glFrontFace(GL_CCW)` they are back faces (culled by `GL_BACK`, lit
/// with the back material under two-sided lighting); GL programs say
/// `front_face = Some(FrontFace::Clockwise)` for such an object.
/// [`Object::rewound_mirror`] bakes the mirror in instead.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// Geometry in object space. Shared, because animation frames and
    /// comparisons render one mesh many times: the renderer keeps it
    /// uploaded for as long as some `Arc` of it is alive in its cache, and a
    /// mutation (`Arc::make_mut`) makes a new mesh it uploads afresh.
    pub mesh: Arc<Mesh>,
    /// Object to world.
    pub transform: Mat4,
    /// Material of front faces (and of back faces without two-sided lighting).
    pub material: Material,
    /// Material of back faces under two-sided lighting.
    pub back_material: Material,
    /// Textures on both faces (`GL_MODULATE`, see [`texture`]); they read
    /// the mesh's texture coordinates.
    pub textures: ObjectTextures,
    /// GL state set for this object's draw alone.
    pub state: ObjectState,
}

impl Object {
    /// An untransformed object with one material on both sides.
    pub fn new(mesh: impl Into<Arc<Mesh>>, material: Material) -> Self {
        Object {
            mesh: mesh.into(),
            transform: Mat4::IDENTITY,
            material,
            back_material: material,
            textures: ObjectTextures::default(),
            state: ObjectState::default(),
        }
    }

    /// This object with a mirroring transform (negative determinant)
    /// baked into a copy of its mesh, each triangle's winding reversed and
    /// the normals renormalised, so that its faces keep the mesh's own
    /// facing: shadelab's behaviour before it followed GL, kept as an
    /// explicit choice (`rewind_mirrored = true` in a scene file). Not what
    /// GL draws: GL judges facing after the transform, takes the last
    /// vertex as listed as the provoking one, and lights with the
    /// transformed normal's own length. Other objects are returned as
    /// they are.
    pub fn rewound_mirror(mut self) -> Self {
        if self.transform.determinant() < 0.0 {
            let mut baked = Mesh::default();
            baked.append_transformed(&self.mesh, self.transform);
            self.mesh = Arc::new(baked);
            self.transform = Mat4::IDENTITY;
        }
        self
    }

    /// The options this object is drawn with in `scene`.
    pub fn options(&self, scene_options: &LightingOptions) -> LightingOptions {
        scene_options.for_object(&self.state)
    }
}

/// Everything that determines the image, apart from its size and the
/// shading model.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The viewpoint.
    pub camera: Camera,
    /// At most [`MAX_LIGHTS`] lights.
    pub lights: Vec<Light>,
    /// Global lighting switches.
    pub options: LightingOptions,
    /// What is drawn.
    pub objects: Vec<Object>,
    /// Clear colour (RGBA, written as is like every other colour).
    pub background: Vec4,
}

/// Why a scene cannot be rendered.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The camera is unusable.
    #[error("camera: {0}")]
    Camera(String),
    /// A light is unusable.
    #[error("light {index}: {problem}")]
    Light {
        /// Position in the scene's light list, from 1.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// More lights than the shaders hold.
    #[error("{0} lights given; at most {MAX_LIGHTS} are supported")]
    TooManyLights(usize),
    /// A material is unusable.
    #[error("object {index} material: {problem}")]
    Material {
        /// Position in the scene's object list, from 1.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// A mesh is malformed.
    #[error("object {index} mesh: {source}")]
    Mesh {
        /// Position in the scene's object list, from 1.
        index: usize,
        /// What is wrong.
        source: MeshError,
    },
    /// A texture is unusable, or its mesh lacks the coordinates it reads.
    #[error("object {index} texture: {problem}")]
    Texture {
        /// Position in the scene's object list, from 1.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// A transform or option holds NaN or infinity.
    #[error("{0} must hold finite numbers")]
    NotFinite(&'static str),
    /// A background component outside 0 to 1 (the image stores no other).
    #[error("background colour components must be from 0 to 1, got {0}")]
    Background(String),
}

impl From<SceneError> for crate::error::Error {
    fn from(error: SceneError) -> Self {
        crate::error::Error::invalid_scene(error)
    }
}

impl From<MeshError> for crate::error::Error {
    fn from(error: MeshError) -> Self {
        crate::error::Error::invalid_scene(error)
    }
}

impl Scene {
    /// The built-in default scene: a smooth red sphere lit by one white
    /// light from the upper left front, with a clear highlight.
    pub fn default_scene() -> Self {
        let mesh = MeshSpec::UvSphere {
            slices: 64,
            stacks: 32,
        }
        .build()
        .expect("the default sphere parameters are valid");
        Scene {
            camera: Camera::default(),
            lights: vec![Light::white(LightKind::Point {
                position: Vec3::new(-3.0, 4.0, 5.0),
            })],
            options: LightingOptions::default(),
            objects: vec![Object::new(
                mesh,
                Material::plastic(Vec3::new(0.8, 0.15, 0.1), 40.0),
            )],
            background: Scene::DEFAULT_BACKGROUND,
        }
    }

    /// Checks everything a user can get wrong: non-finite numbers,
    /// impossible cameras, lights and materials, malformed meshes.
    pub fn validate(&self) -> Result<(), SceneError> {
        if let Some(problem) = self.camera.problem() {
            return Err(SceneError::Camera(problem));
        }
        if self.lights.len() > MAX_LIGHTS {
            return Err(SceneError::TooManyLights(self.lights.len()));
        }
        for (i, light) in self.lights.iter().enumerate() {
            if let Some(problem) = light.problem() {
                return Err(SceneError::Light {
                    index: i + 1,
                    problem,
                });
            }
        }
        let ambient = self.options.global_ambient;
        if !ambient.is_finite() || ambient.min_element() < 0.0 {
            return Err(SceneError::NotFinite("global ambient (non-negative)"));
        }
        if !self.background.is_finite() {
            return Err(SceneError::NotFinite("background colour"));
        }
        if self.background.min_element() < 0.0 || self.background.max_element() > 1.0 {
            let c = self.background.to_array().map(|v| v.to_string());
            return Err(SceneError::Background(c.join(",")));
        }
        let mut validated = std::collections::HashSet::new();
        for (i, object) in self.objects.iter().enumerate() {
            for material in [&object.material, &object.back_material] {
                if let Some(problem) = material.problem() {
                    return Err(SceneError::Material {
                        index: i + 1,
                        problem,
                    });
                }
            }
            for texture in object.textures.iter() {
                let problem = texture.problem().or_else(|| {
                    object.mesh.texcoords[texture.texcoord].is_empty().then(|| {
                        format!(
                            "{:?} reads texture coordinate set {}, which the mesh does not have",
                            texture.image.name, texture.texcoord
                        )
                    })
                });
                if let Some(problem) = problem {
                    return Err(SceneError::Texture {
                        index: i + 1,
                        problem,
                    });
                }
            }
            if !object.transform.is_finite() || object.transform.determinant() == 0.0 {
                return Err(SceneError::NotFinite("object transform (and invertible)"));
            }
            // A mesh shared by many objects is checked once.
            if validated.insert(Arc::as_ptr(&object.mesh)) {
                object.mesh.validate().map_err(|source| SceneError::Mesh {
                    index: i + 1,
                    source,
                })?;
            }
        }
        Ok(())
    }
}
