//! glTF 2.0 models (`.gltf` with embedded or external buffers, `.glb`) as
//! scene objects, cameras and lights.
//!
//! The `gltf` crate parses and validates the JSON (references between
//! objects, enum values). Everything that touches bytes is done here,
//! with every length checked before use: the `.glb` container
//! ([`container`]), buffer resolution, and accessor reads (`accessor`).
//! A file can therefore be rejected with a message, never crash the
//! program or make it allocate what the file merely claims.
//!
//! Each primitive instance is an object. Under a node transform that does
//! not mirror, the object shares the primitive's mesh and carries the
//! transform, with `GL_NORMALIZE` on; under a mirroring one the instance
//! is baked into world space (positions, normals by the inverse-transpose,
//! winding flipped), with an identity transform. Either way the faces the
//! file calls front are drawn as front, whatever the node hierarchy did.

mod accessor;
pub mod container;
mod error;
pub mod material;
pub mod textures;
pub mod write;

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::path::Path;

use glam::{Mat4, Quat, Vec2, Vec3};
use gltf::accessor::Dimensions;
use gltf::mesh::Mode;

use crate::input::FileAccess;
pub use container::ExternalFiles;
pub use error::{GltfError, GltfProblem};

use crate::scene::mesh::MAX_TRIANGLES;
use crate::scene::normals::{self, NormalOptions};
use crate::scene::texture::{Texture, MAX_TEXCOORD_SETS};
use crate::scene::{Camera, Light, Material, Mesh, NormalMode, Object, Projection};
use material::{PbrFactors, PunctualKind, PunctualLight};
use textures::{MaterialTextures, TextureRef};

/// Extensions a file may list in `extensionsRequired`. Lights, emissive
/// strength and the specular extension are read; quantized attributes are
/// decoded to floats (the node transforms that dequantize them are applied
/// like any other, and so are the texture transforms that dequantize
/// texture coordinates); texture transforms are handed to the renderer.
pub const SUPPORTED_REQUIRED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_mesh_quantization",
    "KHR_materials_emissive_strength",
    "KHR_materials_specular",
    "KHR_texture_transform",
];

/// The deepest node hierarchy walked; deeper means a cycle or a hostile file.
const MAX_NODE_DEPTH: usize = 256;

/// The most node visits in one scene (nodes instanced under several
/// parents count each time), so a small file cannot ask for an exponential walk.
const MAX_NODE_VISITS: usize = 100_000;

/// Choices made while loading.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GltfOptions {
    /// Which of the file's scenes to draw; `None` for its default scene
    /// (or scene 0 when it names none).
    pub scene: Option<usize>,
    /// How normals are generated for primitives without them.
    pub normals: NormalOptions,
    /// The material of primitives without one; `None` for shadelab's
    /// light grey ([`material::no_material`]). A scene file under
    /// `defaults = "opengl"` gives GL's initial material here.
    pub missing_material: Option<Material>,
}

/// A camera placed by a node of the drawn scene.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfCamera {
    /// Index in the file's `cameras`.
    pub index: usize,
    /// The camera's name, if it has one.
    pub name: Option<String>,
    /// The camera, or why it cannot be used (bad values).
    pub camera: Result<Camera, String>,
}

/// What a glTF file contributes to a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfModel {
    /// One object per drawn primitive instance, in world space.
    pub objects: Vec<Object>,
    /// Cameras in the order the scene's nodes place them.
    pub cameras: Vec<GltfCamera>,
    /// `KHR_lights_punctual` lights placed by the scene's nodes.
    pub lights: Vec<Light>,
    /// Whether any drawn material is double-sided (GL's two-sided lighting
    /// is a global switch, so one such material turns it on).
    pub two_sided: bool,
    /// Things skipped or approximated, one line each, said once per file.
    pub warnings: Vec<String>,
    /// The scene drawn.
    pub scene: usize,
    /// The files read besides the model's own: its external buffers and
    /// images.
    pub files: Vec<std::path::PathBuf>,
}

impl GltfModel {
    /// The first usable camera, or camera `index` of the file, which must be
    /// placed by a node of the drawn scene and have usable values.
    pub fn camera(&self, index: Option<usize>) -> Result<Option<Camera>, GltfProblem> {
        // Without an index the first camera the scene places is used; an
        // unusable one is an error, as an unusable camera in a scene file
        // is, rather than silently replaced by framing.
        let Some(index) = index.or_else(|| self.cameras.first().map(|c| c.index)) else {
            return Ok(None);
        };
        let Some(placed) = self.cameras.iter().find(|c| c.index == index) else {
            let available: Vec<String> = self.cameras.iter().map(|c| c.index.to_string()).collect();
            return Err(GltfProblem::Camera {
                index,
                problem: format!(
                    "no node of scene {} places it (cameras placed: {})",
                    self.scene,
                    if available.is_empty() {
                        "none".to_string()
                    } else {
                        available.join(", ")
                    }
                ),
            });
        };
        placed
            .camera
            .clone()
            .map(Some)
            .map_err(|problem| GltfProblem::Camera { index, problem })
    }
}

/// Loads the glTF file at `path` (`.gltf` or `.glb`; the content decides),
/// resolving external buffers relative to its folder, with the default
/// [`FileAccess`].
pub fn load(path: &Path, options: &GltfOptions) -> Result<GltfModel, GltfError> {
    load_with(path, options, &FileAccess::default())
}

/// [`load`] with explicit limits: the largest file read and the folders
/// external buffers may come from besides the model's own.
pub fn load_with(
    path: &Path,
    options: &GltfOptions,
    access: &FileAccess,
) -> Result<GltfModel, GltfError> {
    let fail = |problem| GltfError {
        file: path.to_path_buf(),
        problem,
    };
    let bytes = crate::input::read_file(path, access).map_err(|e| {
        fail(GltfProblem::Io {
            what: "the file".into(),
            reason: e.to_string(),
        })
    })?;
    load_read(path, &bytes, options, access)
}

/// Loads the glTF file at `path` from `bytes`, its content already read
/// (by a caller that opened the file first and checked what it opened,
/// as a scene file's `gltf =` is read), resolving external buffers
/// relative to the folder of `path`.
pub fn load_read(
    path: &Path,
    bytes: &[u8],
    options: &GltfOptions,
    access: &FileAccess,
) -> Result<GltfModel, GltfError> {
    let fail = |problem| GltfError {
        file: path.to_path_buf(),
        problem,
    };
    let folder = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    load_bytes(bytes, ExternalFiles::In { folder, access }, options).map_err(fail)
}

/// Loads a glTF asset from memory; `files` says where external buffers are
/// looked up, if anywhere.
pub fn load_bytes(
    bytes: &[u8],
    files: ExternalFiles<'_>,
    options: &GltfOptions,
) -> Result<GltfModel, GltfProblem> {
    if bytes.is_empty() {
        return Err(GltfProblem::Empty);
    }
    let (json, bin) = if container::is_glb(bytes) {
        let glb = container::parse_glb(bytes)?;
        (glb.json, glb.bin)
    } else {
        (bytes, None)
    };
    let mut root: gltf::json::Root =
        gltf::json::deserialize::from_slice(json).map_err(|e| GltfProblem::Json(e.to_string()))?;
    if let Some(name) = root
        .extensions_required
        .iter()
        .find(|name| !SUPPORTED_REQUIRED_EXTENSIONS.contains(&name.as_str()))
    {
        return Err(GltfProblem::UnsupportedExtension {
            name: name.clone(),
            supported: SUPPORTED_REQUIRED_EXTENSIONS.join(", "),
        });
    }
    // Checked above against shadelab's own list; the crate's list differs.
    root.extensions_required.clear();
    check_before_validation(&root)?;
    let document = gltf::Document::from_json(root).map_err(|e| match e {
        gltf::Error::Validation(errors) => {
            let shown: Vec<String> = errors
                .iter()
                .take(3)
                .map(|(path, error)| format!("{path}: {error}"))
                .collect();
            let more = errors.len().saturating_sub(3);
            GltfProblem::Invalid(if more > 0 {
                format!("{} (and {more} more)", shown.join("; "))
            } else {
                shown.join("; ")
            })
        }
        other => GltfProblem::Invalid(other.to_string()),
    })?;

    let mut files_read = Vec::new();
    let buffers = document
        .buffers()
        .map(|buffer| {
            let uri = match buffer.source() {
                gltf::buffer::Source::Bin => None,
                gltf::buffer::Source::Uri(uri) => Some(uri),
            };
            let (data, file) =
                container::buffer_data(buffer.index(), uri, buffer.length(), bin, files)?;
            files_read.extend(file);
            Ok(data)
        })
        .collect::<Result<Vec<_>, GltfProblem>>()?;
    let buffers: Vec<&[u8]> = buffers.iter().map(|b| &**b).collect();

    Loader {
        document: &document,
        buffers: &buffers,
        files,
        options,
        meshes: HashMap::new(),
        model: GltfModel {
            objects: Vec::new(),
            cameras: Vec::new(),
            lights: Vec::new(),
            two_sided: false,
            warnings: Vec::new(),
            scene: 0,
            files: files_read,
        },
        skipped: Vec::new(),
        pending: Vec::new(),
        skipped_textures: BTreeMap::new(),
        warned_materials: HashSet::new(),
        lights_with_range: 0,
        triangles: 0,
        visits: 0,
        on_path: vec![false; document.nodes().len()],
    }
    .run()
}

/// Checks what the `gltf` crate's validation reads before checking it:
/// its primitive hook indexes `accessors` with the POSITION attribute
/// unchecked (gltf-json 1.4.1, mesh.rs), which panics on a bad index.
/// Found by the fuzzer.
fn check_before_validation(root: &gltf::json::Root) -> Result<(), GltfProblem> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, accessor) in &primitive.attributes {
                if accessor.value() >= root.accessors.len() {
                    return Err(GltfProblem::Invalid(format!(
                        "meshes[{m}].primitives[{p}].attributes[{}]: accessor {} does not exist ({} accessors)",
                        match semantic {
                            gltf::json::validation::Checked::Valid(s) => s.to_string(),
                            gltf::json::validation::Checked::Invalid => "?".into(),
                        },
                        accessor.value(),
                        root.accessors.len()
                    )));
                }
            }
        }
    }
    Ok(())
}

/// A primitive converted once, drawn by every node that instances its mesh.
struct Primitive {
    /// Shared by the objects of every instance placed with an identity
    /// transform (the common case of a single mesh), which so cost no copy.
    mesh: std::sync::Arc<Mesh>,
    material: Material,
    double_sided: bool,
    /// The textures its material draws, images not yet decoded.
    textures: MaterialTextures,
    /// `mesh 3 ("Name") primitive 0`, for warnings.
    label: String,
}

/// What an object placed by the walk still needs once the images are
/// decoded: its textures, and its primitive's label for warnings.
struct PendingTextures {
    textures: MaterialTextures,
    label: String,
}

/// The state of one load: the document, its buffers and what is collected.
struct Loader<'d> {
    document: &'d gltf::Document,
    buffers: &'d [&'d [u8]],
    /// Where external images are read from.
    files: ExternalFiles<'d>,
    options: &'d GltfOptions,
    /// Converted primitives of each mesh index.
    meshes: HashMap<usize, std::rc::Rc<Vec<Primitive>>>,
    model: GltfModel,
    /// Non-triangle primitives, for one warning.
    skipped: Vec<String>,
    /// One per object of `model.objects`, in the same order.
    pending: Vec<PendingTextures>,
    /// Texture kinds GL's lighting has no use for, with the materials that
    /// have them, for one warning.
    skipped_textures: BTreeMap<&'static str, BTreeSet<usize>>,
    /// Materials already converted once (their warnings are given once).
    warned_materials: HashSet<usize>,
    lights_with_range: usize,
    triangles: u64,
    visits: usize,
    /// Nodes on the current path from the root, to detect cycles.
    on_path: Vec<bool>,
}

/// `mesh 3 ("Name")` for messages.
fn mesh_label(mesh: &gltf::Mesh<'_>) -> String {
    match mesh.name() {
        Some(name) => format!("{} ({name:?})", mesh.index()),
        None => mesh.index().to_string(),
    }
}

/// A node's local transform; a non-unit rotation quaternion (allowed to
/// drift in files) is normalised, a zero one counts as no rotation.
fn local_matrix(node: &gltf::Node<'_>) -> Mat4 {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => Mat4::from_cols_array_2d(&matrix),
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let q = Quat::from_array(rotation);
            let length = q.length();
            let rotation = if length.is_finite() && length > 1e-12 {
                q / length
            } else {
                Quat::IDENTITY
            };
            Mat4::from_scale_rotation_translation(
                Vec3::from(scale),
                rotation,
                Vec3::from(translation),
            )
        }
    }
}

/// Triangles (three indices each) from a primitive's vertex order.
fn triangles(mode: Mode, mut order: Vec<u32>) -> Vec<u32> {
    let n = order.len();
    match mode {
        Mode::Triangles => {
            order.truncate(n - n % 3);
            order
        }
        // glTF 2.0 section 3.7.2.1: triangle i of a strip is
        // (v_i, v_{i+1+i%2}, v_{i+2-i%2}), which keeps every triangle's
        // winding; of a fan it is (v_{i+1}, v_{i+2}, v_0).
        Mode::TriangleStrip => (0..n.saturating_sub(2))
            .flat_map(|i| [order[i], order[i + 1 + i % 2], order[i + 2 - i % 2]])
            .collect(),
        Mode::TriangleFan => (0..n.saturating_sub(2))
            .flat_map(|i| [order[i + 1], order[i + 2], order[0]])
            .collect(),
        _ => Vec::new(),
    }
}

impl<'d> Loader<'d> {
    fn run(mut self) -> Result<GltfModel, GltfProblem> {
        let scene_count = self.document.scenes().len();
        let index = match self.options.scene {
            Some(i) => i,
            None => self.document.default_scene().map_or(0, |s| s.index()),
        };
        let Some(scene) = self.document.scenes().nth(index) else {
            return Err(GltfProblem::Scene(if scene_count == 0 {
                "the file has no scene to draw".into()
            } else {
                format!("scene {index} does not exist (the file has {scene_count})")
            }));
        };
        self.model.scene = index;
        for node in scene.nodes() {
            self.visit(&node, Mat4::IDENTITY, 0)?;
        }

        if self.model.objects.is_empty() {
            let skipped = if self.skipped.is_empty() {
                String::new()
            } else {
                format!(
                    "; skipped primitives that are not triangles: {}",
                    self.skipped.join(", ")
                )
            };
            return Err(GltfProblem::NoTriangles {
                scene: index,
                skipped,
            });
        }
        let mut warnings = Vec::new();
        if !self.skipped.is_empty() {
            warnings.push(format!(
                "skipped {} primitive(s) that are not triangles: {}",
                self.skipped.len(),
                self.skipped.join(", ")
            ));
        }
        if !self.skipped_textures.is_empty() {
            let kinds: Vec<String> = self
                .skipped_textures
                .iter()
                .map(|(kind, materials)| {
                    let list: Vec<String> = materials.iter().map(|m| m.to_string()).collect();
                    format!("{kind} (material {})", list.join(", "))
                })
                .collect();
            warnings.push(format!(
                "skipped textures with no counterpart in GL's lighting: {}",
                kinds.join("; ")
            ));
        }
        warnings.append(&mut self.attach_textures());
        if self.lights_with_range > 0 {
            warnings.push(format!(
                "{} light(s) have a range, which GL's attenuation cannot express; it is ignored",
                self.lights_with_range
            ));
        }
        // GL's fixed function has neither; the meshes are drawn in their
        // bind pose (as stored), at the nodes' own transforms (docs/gltf.md).
        let (skins, animations) = (
            self.document.skins().len(),
            self.document.animations().len(),
        );
        if skins > 0 || animations > 0 {
            let mut parts = Vec::new();
            if skins > 0 {
                parts.push(format!("{skins} skin(s)"));
            }
            if animations > 0 {
                parts.push(format!("{animations} animation(s)"));
            }
            warnings.push(format!(
                "{} not applied: meshes are drawn as stored (the bind pose), nodes at their \
                 own transforms",
                parts.join(" and ")
            ));
        }
        warnings.append(&mut self.model.warnings);
        self.model.warnings = warnings;
        self.finish_cameras();
        Ok(self.model)
    }

    /// Gives cameras without `zfar` a far plane beyond the whole model.
    fn finish_cameras(&mut self) {
        let bounds = self
            .model
            .objects
            .iter()
            .filter_map(|o| o.mesh.bounds())
            .reduce(|(lo, hi), (l, h)| (lo.min(l), hi.max(h)));
        let Some((lo, hi)) = bounds else { return };
        let (centre, radius) = (0.5 * (lo + hi), 0.5 * (hi - lo).length());
        for placed in &mut self.model.cameras {
            if let Ok(camera) = &mut placed.camera {
                if !camera.far.is_finite() {
                    let reach = (camera.eye - centre).length() + radius;
                    camera.far = (2.0 * reach).max(camera.near * 1000.0);
                }
            }
        }
    }

    fn visit(
        &mut self,
        node: &gltf::Node<'_>,
        parent: Mat4,
        depth: usize,
    ) -> Result<(), GltfProblem> {
        let index = node.index();
        let fail = |problem: String| GltfProblem::Node {
            node: index,
            problem,
        };
        if self.on_path[index] {
            return Err(fail(
                "the node hierarchy has a cycle through this node".into(),
            ));
        }
        if depth >= MAX_NODE_DEPTH {
            return Err(fail(format!(
                "the node hierarchy is deeper than {MAX_NODE_DEPTH} levels"
            )));
        }
        self.visits += 1;
        if self.visits > MAX_NODE_VISITS {
            return Err(fail(format!(
                "the scene visits more than {MAX_NODE_VISITS} nodes"
            )));
        }
        let world = parent * local_matrix(node);
        if !world.is_finite() {
            return Err(fail("its transform is not finite".into()));
        }
        if let Some(mesh) = node.mesh() {
            // The same rule as a scene file's object transform: a singular
            // one (a zero scale) flattens the mesh and leaves its normals
            // undefined, so it is refused rather than drawn as nothing.
            if world.determinant() == 0.0 {
                return Err(fail(
                    "its transform is singular (a zero scale?); it must be invertible".into(),
                ));
            }
            let primitives = self.primitives(&mesh)?;
            for primitive in primitives.iter() {
                self.place(primitive, world)?;
            }
        }
        if let Some(camera) = node.camera() {
            self.place_camera(&camera, world);
        }
        if let Some(light) = node.light() {
            self.place_light(light.index(), world)?;
        }
        self.on_path[index] = true;
        for child in node.children() {
            self.visit(&child, world, depth + 1)?;
        }
        self.on_path[index] = false;
        Ok(())
    }

    /// One instance of a primitive, baked into world space.
    fn place(&mut self, primitive: &Primitive, world: Mat4) -> Result<(), GltfProblem> {
        self.triangles += primitive.mesh.triangle_count() as u64;
        if self.triangles > MAX_TRIANGLES {
            return Err(GltfProblem::TooLarge {
                what: "the number of triangles drawn".into(),
                count: self.triangles,
                limit: MAX_TRIANGLES,
            });
        }
        // Nodes that place one mesh without mirroring it share it, with
        // the node's transform on the object: thousands of nodes are then
        // one instanced draw, not a draw and a baked copy each
        // (docs/performance.md, "Many objects"). GL_NORMALIZE on gives the
        // normals baking gave, renormalised after any scale. A mirroring
        // transform is baked, with each triangle rewound, so that the
        // mesh's counter-clockwise faces stay its front (docs/gltf.md).
        let object = if world.determinant() > 0.0 {
            let mut object = Object::new(primitive.mesh.clone(), primitive.material);
            object.transform = world;
            if world != Mat4::IDENTITY {
                object.state.normals = Some(NormalMode::Normalize);
            }
            object
        } else {
            let mut mesh = Mesh::default();
            mesh.append_transformed(&primitive.mesh, world);
            Object::new(mesh, primitive.material)
        };
        self.model.two_sided |= primitive.double_sided;
        self.model.objects.push(object);
        self.pending.push(PendingTextures {
            textures: primitive.textures.clone(),
            label: primitive.label.clone(),
        });
        Ok(())
    }

    fn place_camera(&mut self, camera: &gltf::Camera<'_>, world: Mat4) {
        let index = camera.index();
        // Read from the JSON: validation does not promise that the object
        // named by `type` is present.
        let json = &self.document.as_json().cameras[index];
        let eye = world.transform_point3(Vec3::ZERO);
        let forward = world.transform_vector3(Vec3::NEG_Z);
        let up = world.transform_vector3(Vec3::Y);
        let camera = match (&json.perspective, &json.orthographic) {
            (Some(p), _) => {
                let fov = p.yfov.to_degrees();
                let far = p.zfar.unwrap_or(f32::INFINITY);
                if !(fov.is_finite() && fov > 0.0 && fov < 180.0) {
                    Err(format!("yfov {} is not in (0, pi)", p.yfov))
                } else if !(p.znear.is_finite() && p.znear > 0.0 && far > p.znear) {
                    Err(format!(
                        "needs 0 < znear < zfar, got znear {} zfar {far}",
                        p.znear
                    ))
                } else {
                    let camera = Camera {
                        eye,
                        target: eye + forward,
                        up,
                        fov_y_degrees: fov,
                        near: p.znear,
                        far,
                        projection: Projection::Perspective,
                        aspect_ratio: p.aspect_ratio,
                    };
                    // The far plane may still be infinite (set later from
                    // the model's size); check the rest with a stand-in.
                    let mut finite = camera;
                    finite.far = p.znear * 2.0;
                    match finite.problem() {
                        Some(problem) => Err(problem),
                        None => Ok(camera),
                    }
                }
            }
            (None, Some(o)) => {
                // glTF 2.0 section 3.10.3: the box spans -xmag..xmag and
                // -ymag..ymag; ymag sets the scale and xmag / ymag the
                // aspect an image takes when its size is not given.
                let camera = Camera {
                    eye,
                    target: eye + forward,
                    up,
                    near: o.znear,
                    far: o.zfar,
                    projection: Projection::Orthographic { ymag: o.ymag.abs() },
                    aspect_ratio: (o.xmag != 0.0 && o.ymag != 0.0).then(|| (o.xmag / o.ymag).abs()),
                    ..Camera::default()
                };
                match camera.problem() {
                    Some(problem) => Err(problem),
                    None => Ok(camera),
                }
            }
            (None, None) => Err("has neither a perspective nor an orthographic object".into()),
        };
        self.model.cameras.push(GltfCamera {
            index,
            name: json.name.clone(),
            camera,
        });
    }

    fn place_light(&mut self, index: usize, world: Mat4) -> Result<(), GltfProblem> {
        use gltf::json::extensions::scene::khr_lights_punctual::Type;
        use gltf::json::validation::Checked;
        let Some(json) = self
            .document
            .as_json()
            .extensions
            .as_ref()
            .and_then(|e| e.khr_lights_punctual.as_ref())
            .and_then(|l| l.lights.get(index))
        else {
            return Err(GltfProblem::Light {
                index,
                problem: "does not exist".into(),
            });
        };
        let kind = match (&json.type_, &json.spot) {
            (Checked::Valid(Type::Directional), _) => PunctualKind::Directional,
            (Checked::Valid(Type::Point), _) => PunctualKind::Point,
            (Checked::Valid(Type::Spot), Some(spot)) => PunctualKind::Spot {
                inner: spot.inner_cone_angle,
                outer: spot.outer_cone_angle,
            },
            (Checked::Valid(Type::Spot), None) => {
                return Err(GltfProblem::Light {
                    index,
                    problem: "a spot light without its \"spot\" object".into(),
                })
            }
            (Checked::Invalid, _) => {
                return Err(GltfProblem::Light {
                    index,
                    problem: "unknown light type".into(),
                })
            }
        };
        if let Some(problem) = punctual_problem(json.intensity, json.color, &kind) {
            return Err(GltfProblem::Light { index, problem });
        }
        if json.range.is_some() {
            self.lights_with_range += 1;
        }
        let light = material::light(&PunctualLight {
            colour: json.color,
            intensity: json.intensity,
            position: world.transform_point3(Vec3::ZERO),
            direction: world
                .transform_vector3(Vec3::NEG_Z)
                .try_normalize()
                .unwrap_or(Vec3::NEG_Z),
            kind,
        });
        if let Some(problem) = light.problem() {
            return Err(GltfProblem::Light { index, problem });
        }
        self.model.lights.push(light);
        Ok(())
    }

    /// The converted primitives of `mesh`, converted on first use.
    fn primitives(
        &mut self,
        mesh: &gltf::Mesh<'_>,
    ) -> Result<std::rc::Rc<Vec<Primitive>>, GltfProblem> {
        if let Some(done) = self.meshes.get(&mesh.index()) {
            return Ok(done.clone());
        }
        let mut converted = Vec::new();
        for primitive in mesh.primitives() {
            if let Some(p) = self.convert(mesh, &primitive)? {
                converted.push(p);
            }
        }
        let converted = std::rc::Rc::new(converted);
        self.meshes.insert(mesh.index(), converted.clone());
        Ok(converted)
    }

    /// One primitive as a mesh with its material, or `None` for a
    /// primitive that is not triangles (skipped with a warning). The
    /// steps: positions, triangle indices, colours, normals (the file's or
    /// generated), texture coordinates, material.
    fn convert(
        &mut self,
        mesh: &gltf::Mesh<'_>,
        primitive: &gltf::Primitive<'_>,
    ) -> Result<Option<Primitive>, GltfProblem> {
        let fail = |problem: String| GltfProblem::Primitive {
            mesh: mesh_label(mesh),
            primitive: primitive.index(),
            problem,
        };
        let mode = primitive.mode();
        let mode_name = match mode {
            Mode::Points => Some("POINTS"),
            Mode::Lines => Some("LINES"),
            Mode::LineLoop => Some("LINE_LOOP"),
            Mode::LineStrip => Some("LINE_STRIP"),
            _ => None,
        };
        if let Some(name) = mode_name {
            self.skipped.push(format!(
                "mesh {} primitive {} ({name})",
                mesh_label(mesh),
                primitive.index()
            ));
            return Ok(None);
        }
        let positions = self.positions(primitive, &fail)?;
        let vertex_count = positions.len();
        let indices = self.indices(mesh, primitive, vertex_count, &fail)?;
        let colours = self.colours(primitive, vertex_count, &fail)?;
        let file_normals = self.file_normals(mesh, primitive, vertex_count, &fail)?;
        let texcoords = self.texcoords(primitive, vertex_count, &fail)?;
        let mesh_data = match file_normals {
            Some(normals) => Mesh {
                positions,
                normals,
                indices,
                colours,
                texcoords,
            },
            None => normals::generate_with_texcoords(
                &positions,
                &colours,
                &texcoords,
                &indices,
                self.options.normals,
            ),
        };

        let (material, double_sided, textures) =
            self.material(primitive.material()).map_err(fail)?;
        Ok(Some(Primitive {
            mesh: std::sync::Arc::new(mesh_data),
            material,
            double_sided,
            textures,
            label: format!("mesh {} primitive {}", mesh_label(mesh), primitive.index()),
        }))
    }

    /// The primitive's `POSITION`s, each finite.
    fn positions(
        &self,
        primitive: &gltf::Primitive<'_>,
        fail: &dyn Fn(String) -> GltfProblem,
    ) -> Result<Vec<Vec3>, GltfProblem> {
        let Some(position_accessor) = primitive.get(&gltf::Semantic::Positions) else {
            return Err(fail("has no POSITION attribute".into()));
        };
        accessor::expect(
            &position_accessor,
            "POSITION",
            &[Dimensions::Vec3],
            accessor::types::POSITION,
        )?;
        let positions = accessor::read_vec3(&position_accessor, self.buffers)?;
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(fail(format!(
                "position {i} is not finite: {}",
                positions[i]
            )));
        }
        Ok(positions)
    }

    /// The primitive's triangles as a list of indices (strips and fans
    /// unrolled), each below `vertex_count`, refused before unrolling when
    /// the model would pass [`MAX_TRIANGLES`].
    fn indices(
        &mut self,
        mesh: &gltf::Mesh<'_>,
        primitive: &gltf::Primitive<'_>,
        vertex_count: usize,
        fail: &dyn Fn(String) -> GltfProblem,
    ) -> Result<Vec<u32>, GltfProblem> {
        let mode = primitive.mode();
        let order: Vec<u32> = match primitive.indices() {
            Some(indices) => {
                let order = accessor::read_indices(&indices, self.buffers)?;
                if let Some(at) = order.iter().position(|&i| i as usize >= vertex_count) {
                    return Err(fail(format!(
                        "index {} at position {at} of accessor {} is out of range for {vertex_count} vertices",
                        order[at],
                        indices.index()
                    )));
                }
                order
            }
            None => (0..vertex_count as u32).collect(),
        };
        if mode == Mode::Triangles && !order.len().is_multiple_of(3) {
            self.model.warnings.push(format!(
                "mesh {} primitive {}: {} indices is not a multiple of 3; the last {} are ignored",
                mesh_label(mesh),
                primitive.index(),
                order.len(),
                order.len() % 3
            ));
        }
        // Refuse before converting: a strip of 67M indices would otherwise
        // become 200M indices first.
        let triangle_count = match mode {
            Mode::Triangles => order.len() / 3,
            _ => order.len().saturating_sub(2),
        } as u64;
        if self.triangles + triangle_count > MAX_TRIANGLES {
            return Err(GltfProblem::TooLarge {
                what: format!(
                    "the number of triangles of mesh {} primitive {}",
                    mesh_label(mesh),
                    primitive.index()
                ),
                count: triangle_count,
                limit: MAX_TRIANGLES,
            });
        }
        Ok(triangles(mode, order))
    }

    /// The primitive's `COLOR_0` (RGB, each channel clamped to [0, 1],
    /// non-finite ones 0), or none.
    fn colours(
        &self,
        primitive: &gltf::Primitive<'_>,
        vertex_count: usize,
        fail: &dyn Fn(String) -> GltfProblem,
    ) -> Result<Vec<Vec3>, GltfProblem> {
        let Some(colours) = primitive.get(&gltf::Semantic::Colors(0)) else {
            return Ok(Vec::new());
        };
        accessor::expect(
            &colours,
            "COLOR_0",
            &[Dimensions::Vec3, Dimensions::Vec4],
            accessor::types::COLOUR,
        )?;
        let values = accessor::read_vectors(&colours, self.buffers)?;
        if values.len() != vertex_count {
            return Err(fail(format!(
                "COLOR_0 has {} elements for {vertex_count} positions",
                values.len()
            )));
        }
        // Alpha is not modulated: GL's alpha is the material's.
        Ok(values
            .into_iter()
            .map(|v| {
                Vec3::new(v[0], v[1], v[2]).map(|c| {
                    if c.is_finite() {
                        c.clamp(0.0, 1.0)
                    } else {
                        0.0
                    }
                })
            })
            .collect())
    }

    /// The primitive's `NORMAL`s made unit length, or `None` (with a
    /// warning when the file has some that are zero or not finite) for
    /// normals to be generated.
    fn file_normals(
        &mut self,
        mesh: &gltf::Mesh<'_>,
        primitive: &gltf::Primitive<'_>,
        vertex_count: usize,
        fail: &dyn Fn(String) -> GltfProblem,
    ) -> Result<Option<Vec<Vec3>>, GltfProblem> {
        let Some(normals) = primitive.get(&gltf::Semantic::Normals) else {
            return Ok(None);
        };
        accessor::expect(
            &normals,
            "NORMAL",
            &[Dimensions::Vec3],
            accessor::types::NORMAL,
        )?;
        let mut values = accessor::read_vec3(&normals, self.buffers)?;
        if values.len() != vertex_count {
            return Err(fail(format!(
                "NORMAL has {} elements for {vertex_count} positions",
                values.len()
            )));
        }
        // In place: no second vector of normals.
        let mut all_unit = true;
        for v in &mut values {
            match v.try_normalize() {
                Some(unit) => *v = unit,
                None => all_unit = false,
            }
        }
        let unit = all_unit.then_some(values);
        if unit.is_none() {
            self.model.warnings.push(format!(
                "mesh {} primitive {}: some normals are zero or not finite; normals were generated instead",
                mesh_label(mesh),
                primitive.index()
            ));
        }
        Ok(unit)
    }

    /// The primitive's `TEXCOORD_0` and `TEXCOORD_1` (empty where absent),
    /// each finite.
    fn texcoords(
        &self,
        primitive: &gltf::Primitive<'_>,
        vertex_count: usize,
        fail: &dyn Fn(String) -> GltfProblem,
    ) -> Result<[Vec<Vec2>; MAX_TEXCOORD_SETS], GltfProblem> {
        let mut texcoords: [Vec<Vec2>; MAX_TEXCOORD_SETS] = Default::default();
        for (set, coords) in texcoords.iter_mut().enumerate() {
            let Some(accessor) = primitive.get(&gltf::Semantic::TexCoords(set as u32)) else {
                continue;
            };
            let name = format!("TEXCOORD_{set}");
            accessor::expect(
                &accessor,
                &name,
                &[Dimensions::Vec2],
                accessor::types::TEXCOORD,
            )?;
            let values = accessor::read_vec2(&accessor, self.buffers)?;
            if values.len() != vertex_count {
                return Err(fail(format!(
                    "{name} has {} elements for {vertex_count} positions",
                    values.len()
                )));
            }
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(fail(format!("{name} {i} is not finite: {}", values[i])));
            }
            *coords = values;
        }
        Ok(texcoords)
    }

    /// The fixed-function material of a primitive's glTF material, whether
    /// it is double-sided, and the textures it draws.
    fn material(
        &mut self,
        m: gltf::Material<'_>,
    ) -> Result<(Material, bool, MaterialTextures), String> {
        let Some(material_index) = m.index() else {
            let material = self
                .options
                .missing_material
                .unwrap_or_else(material::no_material);
            return Ok((material, false, MaterialTextures::default()));
        };
        let pbr = m.pbr_metallic_roughness();
        let specular = m.specular();
        let factors = PbrFactors {
            base_colour: pbr.base_color_factor(),
            metallic: pbr.metallic_factor(),
            roughness: pbr.roughness_factor(),
            metallic_roughness_textured: pbr.metallic_roughness_texture().is_some(),
            emissive: m.emissive_factor(),
            emissive_strength: m.emissive_strength().unwrap_or(1.0),
            specular: specular.as_ref().map_or(1.0, |s| s.specular_factor()),
            specular_colour: specular
                .as_ref()
                .map_or([1.0; 3], |s| s.specular_color_factor()),
        };
        let first_time = self.warned_materials.insert(material_index);
        for (kind, present) in [
            ("normal", m.normal_texture().is_some()),
            ("occlusion", m.occlusion_texture().is_some()),
            (
                "metallic-roughness",
                pbr.metallic_roughness_texture().is_some(),
            ),
        ] {
            if present {
                self.skipped_textures
                    .entry(kind)
                    .or_default()
                    .insert(material_index);
            }
        }
        let mut texture = |what: &str, info: Option<gltf::texture::Info<'_>>| {
            let reference = textures::texture_ref(&info?);
            match reference {
                Ok(reference) => Some(reference),
                Err(why) => {
                    if first_time {
                        self.model.warnings.push(format!(
                            "material {material_index}: its {what} is not drawn: {why}"
                        ));
                    }
                    None
                }
            }
        };
        let textures = MaterialTextures {
            base_colour: texture("baseColorTexture", pbr.base_color_texture()),
            emissive: texture("emissiveTexture", m.emissive_texture()),
        };
        if let Some(problem) = factors.problem() {
            return Err(format!("material {material_index}: {problem}"));
        }
        Ok((
            material::fixed_function(&factors),
            m.double_sided(),
            textures,
        ))
    }

    /// Decodes the images the placed objects' textures use (each once, in
    /// parallel) and gives every object its textures; returns the warnings
    /// for images that cannot be used and textures that read a coordinate
    /// set their primitive lacks. Such objects are drawn without the
    /// texture: with the base colour factor alone, and without emission for
    /// an emissive texture (its factor alone, usually 1, would make the
    /// whole surface glow where the texture is mostly black).
    fn attach_textures(&mut self) -> Vec<String> {
        let wanted: BTreeSet<usize> = self
            .pending
            .iter()
            .flat_map(|p| [&p.textures.base_colour, &p.textures.emissive])
            .flatten()
            .map(|t| t.image)
            .collect();
        if wanted.is_empty() {
            return Vec::new();
        }
        let decoded = textures::decode_images(self.document, self.buffers, self.files, &wanted);
        self.model.files.extend(decoded.files);
        let mut warnings = decoded.warnings;
        let mut lacking = BTreeSet::new();
        for (object, pending) in self.model.objects.iter_mut().zip(&self.pending) {
            let mut attach = |what: &'static str, reference: &Option<TextureRef>| {
                let reference = reference.as_ref()?;
                let image = decoded.images.get(&reference.image)?;
                if object.mesh.texcoords[reference.texcoord].is_empty() {
                    lacking.insert(format!(
                        "{}: its {what} reads TEXCOORD_{}, which the primitive does not have; \
                         it is drawn without it",
                        pending.label, reference.texcoord
                    ));
                    return None;
                }
                Some(Texture {
                    image: image.clone(),
                    sampler: reference.sampler,
                    texcoord: reference.texcoord,
                    transform: reference.transform,
                    srgb: None,
                })
            };
            object.textures.base_colour = attach("baseColorTexture", &pending.textures.base_colour);
            object.textures.emissive = attach("emissiveTexture", &pending.textures.emissive);
            if pending.textures.emissive.is_some() && object.textures.emissive.is_none() {
                object.material.emission = Vec3::ZERO;
                object.back_material.emission = Vec3::ZERO;
            }
        }
        warnings.extend(lacking);
        warnings
    }
}

/// Why a `KHR_lights_punctual` light's values are outside the ranges the
/// extension gives them (the rules docs/gltf.md lists), if they are.
fn punctual_problem(intensity: f32, colour: [f32; 3], kind: &PunctualKind) -> Option<String> {
    if !(intensity.is_finite() && intensity >= 0.0) {
        return Some(format!(
            "intensity must be finite and non-negative, got {intensity}"
        ));
    }
    if colour.iter().any(|c| !(c.is_finite() && *c >= 0.0)) {
        return Some(format!(
            "color components must be finite and non-negative, got {colour:?}"
        ));
    }
    if let PunctualKind::Spot { inner, outer } = *kind {
        if !(outer.is_finite() && outer > 0.0 && outer <= std::f32::consts::FRAC_PI_2) {
            return Some(format!(
                "outerConeAngle must be in (0, pi/2] radians, got {outer}"
            ));
        }
        if !(inner.is_finite() && inner >= 0.0 && inner < outer) {
            return Some(format!(
                "innerConeAngle must be in [0, outerConeAngle), got {inner} (outer {outer})"
            ));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_become_counter_clockwise_triangles() {
        // A strip 0 1 2 3 over a quad: (0,1,2), then (1,3,2) keeps the winding.
        assert_eq!(
            triangles(Mode::TriangleStrip, vec![0, 1, 2, 3]),
            [0, 1, 2, 1, 3, 2]
        );
        assert_eq!(
            triangles(Mode::TriangleFan, vec![0, 1, 2, 3]),
            [1, 2, 0, 2, 3, 0]
        );
        assert_eq!(triangles(Mode::Triangles, vec![0, 1, 2, 3]), [0, 1, 2]);
        assert!(triangles(Mode::TriangleStrip, vec![0, 1]).is_empty());
        assert!(triangles(Mode::TriangleFan, vec![]).is_empty());
    }
}
