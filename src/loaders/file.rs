//! Scene files: a TOML description of everything a render needs (image,
//! camera, lighting options, lights, objects from built-in meshes or glTF
//! files), so an experiment can be written down, kept and rerun. The
//! format is documented in `docs/scene-format.md`; keep the two in step.
//!
//! Parsing is strict: unknown keys and wrong types are errors with the
//! line and column where they occur, and problems found after parsing
//! (an unknown mesh, a bad light) name the line of the table they are in.

use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{EulerRot, Mat4, Quat, Vec3, Vec4};
use serde::Deserialize;
use toml::Spanned;

mod pieces;
mod texture;
mod values;

use values::{exact_opt, Background, Colour, ComponentList, LightPosition, Scale};

use super::gltf::{self as gltf_loader, GltfError, GltfOptions};
use crate::input::{read_file, read_inside_once, FileAccess};
use crate::scene::framing::{self, View};
use crate::scene::normals::{NormalOptions, NormalWeighting};
use crate::scene::{
    Camera, ColourMaterial, Components, Light, LightKind, LightSpace, LightingOptions, Material,
    Mesh, MeshSpec, NormalMode, Object, ObjectState, Projection, Scene, SpecularModel,
};
use crate::shading::ShadingModel;

/// Why a scene file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum SceneFileError {
    /// The file cannot be read.
    #[error("{}: cannot read the scene file: {reason}", file.display())]
    Io {
        /// The scene file.
        file: PathBuf,
        /// The operating system's reason.
        reason: String,
    },
    /// A file with no content at all (an empty file is more likely a
    /// mistake than a wish for the default scene).
    #[error("{}: the scene file is empty", file.display())]
    Empty {
        /// The scene file.
        file: PathBuf,
    },
    /// TOML that does not parse, an unknown key or a value of the wrong type.
    #[error("{}:{line}:{column}: {message}", file.display())]
    Syntax {
        /// The scene file.
        file: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column (in characters), from 1.
        column: usize,
        /// What is wrong, on one line.
        message: String,
    },
    /// A value that parses but cannot be used (an unknown mesh, a light
    /// without a position).
    #[error("{}:{line}: {message}", file.display())]
    Invalid {
        /// The scene file.
        file: PathBuf,
        /// Line of the table holding the value, from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A glTF model an object names cannot be loaded.
    #[error("{}:{line}: object {index}: {source}", file.display())]
    Gltf {
        /// The scene file.
        file: PathBuf,
        /// Line of the object's table.
        line: usize,
        /// The object, from 1.
        index: usize,
        /// Why the model failed.
        source: GltfError,
    },
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ImageTable {
    #[serde(default, deserialize_with = "exact_opt")]
    size: Option<[u32; 2]>,
    samples: Option<u32>,
    srgb: Option<bool>,
    model: Option<String>,
    background: Option<Background>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraTable {
    #[serde(default, deserialize_with = "exact_opt")]
    eye: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    target: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    up: Option<[f32; 3]>,
    fov: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
    view: Option<String>,
    projection: Option<String>,
    xmag: Option<f32>,
    ymag: Option<f32>,
    left: Option<f32>,
    right: Option<f32>,
    bottom: Option<f32>,
    top: Option<f32>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct LightingTable {
    global_ambient: Option<Colour>,
    local_viewer: Option<bool>,
    two_sided: Option<bool>,
    specular: Option<String>,
    components: Option<ComponentList>,
    separate_specular: Option<bool>,
    normals: Option<String>,
    colour_material: Option<String>,
    colour_material_face: Option<String>,
}

/// `[polygon]`: GL's face state.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct PolygonTable {
    cull_face: Option<String>,
    front_face: Option<String>,
    provoking_vertex: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LightTable {
    #[serde(rename = "type")]
    kind: Option<String>,
    position: Option<LightPosition>,
    space: Option<String>,
    #[serde(default, deserialize_with = "exact_opt")]
    direction: Option<[f32; 3]>,
    colour: Option<Colour>,
    ambient: Option<Colour>,
    diffuse: Option<Colour>,
    specular: Option<Colour>,
    #[serde(default, deserialize_with = "exact_opt")]
    attenuation: Option<[f32; 3]>,
    cutoff: Option<f32>,
    exponent: Option<f32>,
}

/// Changes to a material; every key is optional.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialTable {
    colour: Option<Colour>,
    ambient: Option<Colour>,
    diffuse: Option<Colour>,
    specular: Option<Colour>,
    emission: Option<Colour>,
    shininess: Option<f32>,
    alpha: Option<f32>,
}

impl MaterialTable {
    fn apply(&self, m: &mut Material) {
        if let Some(c) = self.colour {
            m.ambient = c.rgb();
            m.diffuse = c.rgb();
        }
        let set = |slot: &mut Vec3, value: Option<Colour>| {
            if let Some(c) = value {
                *slot = c.rgb();
            }
        };
        set(&mut m.ambient, self.ambient);
        set(&mut m.diffuse, self.diffuse);
        set(&mut m.specular, self.specular);
        set(&mut m.emission, self.emission);
        m.shininess = self.shininess.unwrap_or(m.shininess);
        m.alpha = self.alpha.unwrap_or(m.alpha);
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct NormalsTable {
    /// GL's `GL_NORMALIZE` / `GL_RESCALE_NORMAL` for this object.
    mode: Option<String>,
    weighting: Option<String>,
    crease_angle: Option<f32>,
}

/// An object's `normals`: GL's normal mode for its draw (`"rescale"`), or
/// a table of normal generation settings that may also name the mode.
#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "normals = \"normalize\" | \"rescale\" | \"none\", or a table { mode, weighting, crease_angle }"
)]
enum ObjectNormals {
    Mode(String),
    Table(NormalsTable),
}

impl ObjectNormals {
    fn mode(&self) -> Option<&str> {
        match self {
            ObjectNormals::Mode(m) => Some(m),
            ObjectNormals::Table(t) => t.mode.as_deref(),
        }
    }

    fn generation(&self) -> Option<&NormalsTable> {
        match self {
            ObjectNormals::Mode(_) => None,
            ObjectNormals::Table(t) => Some(t),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectTable {
    mesh: Option<String>,
    gltf: Option<PathBuf>,
    gltf_scene: Option<usize>,
    normals: Option<ObjectNormals>,
    colour_material: Option<String>,
    colour_material_face: Option<String>,
    cull_face: Option<String>,
    front_face: Option<String>,
    shade_model: Option<String>,
    rewind_mirrored: Option<bool>,
    #[serde(default, deserialize_with = "exact_opt")]
    translate: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    rotate: Option<[f32; 3]>,
    scale: Option<Scale>,
    transform: Option<Vec<TransformStep>>,
    material: Option<MaterialTable>,
    back_material: Option<MaterialTable>,
    texture: Option<texture::TextureTable>,
    emissive_texture: Option<texture::TextureTable>,
}

/// One step of an object's `transform` list: exactly one of `translate`,
/// `rotate` (degrees, about `axis`), `scale` or `matrix` (16 numbers,
/// column-major as `glLoadMatrixf` and glTF).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TransformStep {
    #[serde(default, deserialize_with = "exact_opt")]
    translate: Option<[f32; 3]>,
    rotate: Option<f32>,
    #[serde(default, deserialize_with = "exact_opt")]
    axis: Option<[f32; 3]>,
    scale: Option<Scale>,
    matrix: Option<[f32; 16]>,
}

impl TransformStep {
    /// The step's matrix, as the GL call it stands for builds it.
    fn matrix(&self) -> Result<Mat4, String> {
        let given = [
            self.translate.is_some(),
            self.rotate.is_some(),
            self.scale.is_some(),
            self.matrix.is_some(),
        ];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err(
                "each transform step needs exactly one of translate, rotate, scale or matrix"
                    .into(),
            );
        }
        if self.axis.is_some() && self.rotate.is_none() {
            return Err("axis belongs to a rotate step".into());
        }
        if let Some(t) = self.translate {
            return Ok(Mat4::from_translation(Vec3::from(t)));
        }
        if let Some(angle) = self.rotate {
            let axis = Vec3::from(self.axis.unwrap_or([0.0, 0.0, 1.0]));
            // glRotate normalises the axis; a zero axis has no rotation.
            let Some(axis) = axis.try_normalize() else {
                return Err("a rotate step needs a non-zero axis".into());
            };
            return Ok(Mat4::from_axis_angle(axis, angle.to_radians()));
        }
        if let Some(scale) = self.scale {
            return Ok(Mat4::from_scale(match scale {
                Scale::Uniform(s) => Vec3::splat(s),
                Scale::Axes(a) => Vec3::from(a),
            }));
        }
        Ok(Mat4::from_cols_array(&self.matrix.unwrap_or_default()))
    }
}

/// The product of the steps in the order written: each step post-multiplies
/// the matrix so far, as each `glTranslate`/`glRotate`/`glScale`/
/// `glMultMatrix` call does, so the last step is applied to the vertices
/// first.
fn compose(steps: &[TransformStep]) -> Result<Mat4, String> {
    steps
        .iter()
        .enumerate()
        .try_fold(Mat4::IDENTITY, |m, (i, step)| {
            step.matrix()
                .map(|s| m * s)
                .map_err(|e| format!("transform step {}: {e}", i + 1))
        })
}

/// The GL state an `[[object]]` sets for its own draw.
fn object_state(t: &ObjectTable) -> Result<ObjectState, String> {
    Ok(ObjectState {
        normals: t
            .normals
            .as_ref()
            .and_then(ObjectNormals::mode)
            .map(str::parse)
            .transpose()?,
        colour_material: t.colour_material.as_deref().map(str::parse).transpose()?,
        colour_material_face: t
            .colour_material_face
            .as_deref()
            .map(str::parse)
            .transpose()?,
        cull_face: t.cull_face.as_deref().map(str::parse).transpose()?,
        front_face: t.front_face.as_deref().map(str::parse).transpose()?,
        shade_model: t.shade_model.as_deref().map(str::parse).transpose()?,
    })
}

/// Where the values a scene file does not write come from (the top-level
/// `defaults` key).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Defaults {
    /// shadelab's own (`"shadelab"`, the default): a red plastic material,
    /// white lights, a default light when none is given, a dark grey
    /// background.
    #[default]
    Shadelab,
    /// OpenGL's initial state (`"opengl"`), so that a GL program can be
    /// ported call by call: material ambient 0.2, diffuse 0.8, no specular
    /// or emission, shininess 0; `GL_LIGHT0` white, lights 1 and up black;
    /// a light's position (0, 0, 1, 0) in eye space; spot cutoff 180 (not a
    /// spot); no light unless one is written; black background; and, for
    /// the later GL state, what GL does when it is not enabled. See
    /// docs/scene-format.md, "OpenGL's defaults".
    OpenGl,
}

impl std::str::FromStr for Defaults {
    type Err = String;
    /// `shadelab` or `opengl`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "shadelab" => Ok(Defaults::Shadelab),
            "opengl" | "gl" => Ok(Defaults::OpenGl),
            _ => Err(format!(
                "unknown defaults {s:?} (expected \"shadelab\" or \"opengl\")"
            )),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileTables {
    defaults: Option<Spanned<String>>,
    image: Option<ImageTable>,
    camera: Option<Spanned<CameraTable>>,
    lighting: Option<Spanned<LightingTable>>,
    polygon: Option<Spanned<PolygonTable>>,
    light: Option<Vec<Spanned<LightTable>>>,
    material: Option<Spanned<MaterialTable>>,
    object: Option<Vec<Spanned<ObjectTable>>>,
}

/// Image settings a scene file gives; `None` where it says nothing, so
/// command-line flags and defaults can fill in.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FileImage {
    /// Width and height.
    pub size: Option<(u32, u32)>,
    /// Samples per pixel.
    pub samples: Option<u32>,
    /// sRGB-encoded output.
    pub srgb: Option<bool>,
    /// Shading model.
    pub model: Option<ShadingModel>,
}

/// How a scene's camera is decided when the file does not place one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FramingOptions {
    /// View direction of an automatic camera; given, it also replaces a
    /// camera the input brings.
    pub view: Option<View>,
    /// Image aspect (width / height) the automatic camera fits; `None` for
    /// the scene file's size (or square).
    pub aspect: Option<f32>,
    /// Normal generation for glTF primitives without normals.
    pub normals: NormalOptions,
}

/// A parsed scene file: the scene, its image settings, and warnings from
/// the glTF models it names.
#[derive(Clone, Debug)]
pub struct SceneFile {
    /// The scene.
    pub scene: Scene,
    /// What the file says about the image.
    pub image: FileImage,
    /// One line per thing skipped or approximated.
    pub warnings: Vec<String>,
    /// The files read besides the scene file: glTF models, their buffers
    /// and images, and texture images.
    pub files: Vec<PathBuf>,
}

/// The line and column (from 1; column in characters) of byte `at` of `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    LineIndex::new(text).line_column(text, at)
}

/// Where each line of a text starts, so that a position's line is a binary
/// search: messages about any of a large file's objects cost the same as
/// about its first (counting newlines per object made loading quadratic).
struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    fn new(text: &str) -> Self {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        LineIndex { starts }
    }

    /// The line (from 1) holding byte `at`.
    fn line(&self, at: usize) -> usize {
        self.starts.partition_point(|&start| start <= at).max(1)
    }

    /// The line and column (from 1; column in characters) of byte `at`.
    fn line_column(&self, text: &str, at: usize) -> (usize, usize) {
        let at = at.min(text.len());
        let line = self.line(at);
        let start = self.starts[line - 1];
        let column = text.get(start..at).map_or(0, |l| l.chars().count()) + 1;
        (line, column)
    }
}

/// Reads and interprets the scene file at `path`. Relative glTF paths are
/// resolved against the scene file's folder, with the default
/// [`FileAccess`].
pub fn load(path: &Path, framing: &FramingOptions) -> Result<SceneFile, SceneFileError> {
    load_with(path, framing, &FileAccess::default())
}

/// [`load`] with explicit limits: the largest file read, and the folders
/// besides the scene file's own that its glTF models may come from.
pub fn load_with(
    path: &Path,
    framing: &FramingOptions,
    access: &FileAccess,
) -> Result<SceneFile, SceneFileError> {
    let text = read_file(path, access).map_err(|e| SceneFileError::Io {
        file: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    let text = String::from_utf8(text).map_err(|e| {
        let (line, column) = line_column(
            &String::from_utf8_lossy(e.as_bytes()),
            e.utf8_error().valid_up_to(),
        );
        SceneFileError::Syntax {
            file: path.to_path_buf(),
            line,
            column,
            message: "the file is not UTF-8 text".into(),
        }
    })?;
    let folder = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parse_with(&text, path, Some(folder), framing, access)
}

/// Interprets scene-file text. `file` names it in messages; `folder`
/// resolves glTF paths (`None` refuses glTF objects, as the fuzzer wants).
pub fn parse(
    text: &str,
    file: &Path,
    folder: Option<&Path>,
    framing: &FramingOptions,
) -> Result<SceneFile, SceneFileError> {
    parse_with(text, file, folder, framing, &FileAccess::default())
}

/// [`parse`] with explicit limits for the glTF models the file names (see
/// [`load_with`]).
pub fn parse_with(
    text: &str,
    file: &Path,
    folder: Option<&Path>,
    framing: &FramingOptions,
    access: &FileAccess,
) -> Result<SceneFile, SceneFileError> {
    if text.trim().is_empty() {
        return Err(SceneFileError::Empty {
            file: file.to_path_buf(),
        });
    }
    let tables = match pieces::parse(text) {
        Some(tables) => tables,
        None => parse_whole(text, file)?,
    };
    let mut builder = Builder {
        text,
        lines: LineIndex::new(text),
        meshes: HashMap::new(),
        file,
        folder,
        framing,
        defaults: Defaults::Shadelab,
        access,
        warnings: Vec::new(),
        files: Vec::new(),
        images: texture::TextureImages {
            folder,
            access,
            decoded: HashMap::new(),
            files: Vec::new(),
        },
    };
    if let Some(d) = &tables.defaults {
        builder.defaults = d
            .get_ref()
            .parse()
            .map_err(|e| builder.invalid(d.span(), e))?;
    }
    builder.build(tables)
}

/// Reads the whole text as one TOML document.
fn parse_whole(text: &str, file: &Path) -> Result<FileTables, SceneFileError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
        SceneFileError::Syntax {
            file: file.to_path_buf(),
            line,
            column,
            message: e.message().trim().replace('\n', "; "),
        }
    })
}

struct Builder<'a> {
    text: &'a str,
    lines: LineIndex,
    meshes: HashMap<String, Arc<Mesh>>,
    file: &'a Path,
    folder: Option<&'a Path>,
    framing: &'a FramingOptions,
    defaults: Defaults,
    access: &'a FileAccess,
    warnings: Vec<String>,
    files: Vec<PathBuf>,
    images: texture::TextureImages<'a>,
}

impl Builder<'_> {
    fn invalid(&self, span: Range<usize>, message: String) -> SceneFileError {
        SceneFileError::Invalid {
            file: self.file.to_path_buf(),
            line: self.lines.line(span.start),
            message,
        }
    }

    fn build(mut self, tables: FileTables) -> Result<SceneFile, SceneFileError> {
        let background = tables.image.as_ref().and_then(|i| i.background);
        let image = self.image(tables.image.unwrap_or_default())?;
        let mut options = LightingOptions::default();
        if self.defaults == Defaults::OpenGl {
            // GL_NORMALIZE and GL_RESCALE_NORMAL both start disabled.
            options.normals = NormalMode::None;
            // GL_COLOR_MATERIAL starts disabled: vertex colours are ignored.
            options.colour_material = ColourMaterial::None;
        }
        if let Some(lighting) = &tables.lighting {
            self.lighting(lighting, &mut options)?;
        }
        if let Some(polygon) = &tables.polygon {
            let t = polygon.get_ref();
            let invalid = |m: String| self.invalid(polygon.span(), m);
            if let Some(c) = &t.cull_face {
                options.cull_face = c.parse().map_err(invalid)?;
            }
            if let Some(f) = &t.front_face {
                options.front_face = f.parse().map_err(invalid)?;
            }
            if let Some(p) = &t.provoking_vertex {
                options.provoking_vertex = p.parse().map_err(invalid)?;
            }
        }

        let gl = self.defaults == Defaults::OpenGl;
        let mut base = if gl {
            Material::default()
        } else {
            Scene::default_scene().objects[0].material
        };
        if let Some(m) = &tables.material {
            m.get_ref().apply(&mut base);
            if let Some(problem) = base.problem() {
                return Err(self.invalid(m.span(), format!("[material]: {problem}")));
            }
        }
        let mut objects = Vec::new();
        let mut file_lights = Vec::new();
        for (i, object) in tables.object.iter().flatten().enumerate() {
            let (mut placed, mut lights, two_sided) = self.object(i + 1, object, base)?;
            objects.append(&mut placed);
            file_lights.append(&mut lights);
            options.two_sided |= two_sided
                && tables
                    .lighting
                    .as_ref()
                    .and_then(|l| l.get_ref().two_sided)
                    .is_none();
        }
        if objects.is_empty() {
            return Err(SceneFileError::Invalid {
                file: self.file.to_path_buf(),
                line: 1,
                message: "no [[object]] to draw".into(),
            });
        }

        let aspect = self
            .framing
            .aspect
            .or(image.size.map(|(w, h)| w as f32 / h.max(1) as f32))
            .unwrap_or(1.0);
        let camera = self.camera(tables.camera.as_ref(), &objects, aspect)?;
        let lights = match &tables.light {
            Some(lights) => lights
                .iter()
                .enumerate()
                .map(|(i, l)| self.light(i, l))
                .collect::<Result<Vec<_>, _>>()?,
            None if !file_lights.is_empty() => file_lights,
            // GL enables no light until the program does.
            None if gl => Vec::new(),
            None => vec![framing::default_light(&camera)],
        };
        let mut scene = Scene {
            camera,
            lights,
            options,
            objects,
            // glClearColor's initial value.
            background: if gl {
                Vec4::ZERO
            } else {
                Scene::default_scene().background
            },
        };
        if let Some(background) = background {
            scene.background = match background {
                Background::Grey(g) => Vec4::new(g, g, g, 1.0),
                Background::Rgb(c) => Vec3::from(c).extend(1.0),
                Background::Rgba(c) => Vec4::from(c),
            };
        }
        scene.validate().map_err(|e| SceneFileError::Invalid {
            file: self.file.to_path_buf(),
            line: 1,
            message: e.to_string(),
        })?;
        let mut files = self.files;
        files.append(&mut self.images.files);
        Ok(SceneFile {
            scene,
            image,
            warnings: self.warnings,
            files,
        })
    }

    fn image(&self, table: ImageTable) -> Result<FileImage, SceneFileError> {
        let model = match &table.model {
            None => None,
            Some(name) => Some(
                name.parse::<ShadingModel>()
                    .map_err(|e| self.invalid(self.find("model"), e.to_string()))?,
            ),
        };
        if let Some([w, h]) = table.size {
            if w == 0 || h == 0 {
                return Err(self.invalid(
                    self.find("size"),
                    format!("image size must be at least 1x1, got {w}x{h}"),
                ));
            }
        }
        Ok(FileImage {
            size: table.size.map(|[w, h]| (w, h)),
            samples: table.samples,
            srgb: table.srgb,
            model,
        })
    }

    /// The span of the first line that sets `key`, for messages about
    /// values in tables without spans.
    fn find(&self, key: &str) -> Range<usize> {
        let mut at = 0;
        for line in self.text.split_inclusive('\n') {
            let trimmed = line.trim_start();
            if trimmed.starts_with(key) && trimmed[key.len()..].trim_start().starts_with('=') {
                return at..at + line.len();
            }
            at += line.len();
        }
        0..0
    }

    fn lighting(
        &self,
        table: &Spanned<LightingTable>,
        options: &mut LightingOptions,
    ) -> Result<(), SceneFileError> {
        let span = table.span();
        let t = table.get_ref();
        if let Some(c) = t.global_ambient {
            options.global_ambient = c.rgb();
            let g = options.global_ambient;
            if !g.is_finite() || g.min_element() < 0.0 {
                return Err(self.invalid(
                    span.clone(),
                    "global_ambient must be finite and not negative".into(),
                ));
            }
        }
        options.local_viewer = t.local_viewer.unwrap_or(options.local_viewer);
        options.two_sided = t.two_sided.unwrap_or(options.two_sided);
        options.separate_specular = t.separate_specular.unwrap_or(options.separate_specular);
        if let Some(n) = &t.normals {
            options.normals = n.parse().map_err(|e| self.invalid(span.clone(), e))?;
        }
        if let Some(f) = &t.colour_material_face {
            options.colour_material_face = f.parse().map_err(|e| self.invalid(span.clone(), e))?;
        }
        if let Some(c) = &t.colour_material {
            options.colour_material = c.parse().map_err(|e| self.invalid(span.clone(), e))?;
        }
        if let Some(s) = &t.specular {
            options.specular = match s.to_ascii_lowercase().as_str() {
                "blinn" => SpecularModel::Blinn,
                "phong" => SpecularModel::Phong,
                _ => {
                    return Err(self.invalid(
                        span,
                        format!("unknown specular model {s:?} (expected \"blinn\" or \"phong\")"),
                    ))
                }
            };
        }
        if let Some(list) = &t.components {
            let names = match list {
                ComponentList::One(one) => vec![one.clone()],
                ComponentList::Many(many) => many.clone(),
            };
            if names.is_empty() {
                return Err(self.invalid(
                    span,
                    "components = [] draws nothing; list at least one of ambient, diffuse, \
                     specular, emission (or \"all\")"
                        .into(),
                ));
            }
            let mut c = Components::NONE;
            for name in &names {
                match name.to_ascii_lowercase().as_str() {
                    "all" => c = Components::ALL,
                    "ambient" => c.ambient = true,
                    "diffuse" => c.diffuse = true,
                    "specular" => c.specular = true,
                    "emission" => c.emission = true,
                    _ => {
                        return Err(self.invalid(
                            span,
                            format!(
                                "unknown component {name:?} (expected all, ambient, diffuse, specular, emission)"
                            ),
                        ))
                    }
                }
            }
            options.components = c;
        }
        Ok(())
    }

    fn camera(
        &self,
        table: Option<&Spanned<CameraTable>>,
        objects: &[Object],
        aspect: f32,
    ) -> Result<Camera, SceneFileError> {
        let empty = CameraTable::default();
        let (t, span) = table.map_or((&empty, 0..0), |t| (t.get_ref(), t.span()));
        let view = match &t.view {
            Some(v) => Some(
                v.parse::<View>()
                    .map_err(|e| self.invalid(span.clone(), e))?,
            ),
            None => None,
        };
        // The command line's --view wins over the file's; an eye in the
        // file means the file places the camera itself.
        let view = self.framing.view.or(view);
        let mut camera = if t.eye.is_some() && self.framing.view.is_none() {
            Camera::default()
        } else {
            let (centre, radius) = framing::bounding_sphere(objects).unwrap_or((Vec3::ZERO, 1.0));
            framing::frame(centre, radius, view.unwrap_or_default(), aspect)
        };
        if self.framing.view.is_none() {
            camera.eye = t.eye.map_or(camera.eye, Vec3::from);
            camera.target = t.target.map_or(camera.target, Vec3::from);
            camera.up = t.up.map_or(camera.up, Vec3::from);
        }
        camera.fov_y_degrees = t.fov.unwrap_or(camera.fov_y_degrees);
        camera.near = t.near.unwrap_or(camera.near);
        camera.far = t.far.unwrap_or(camera.far);
        let orthographic = match t
            .projection
            .as_deref()
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            None | Some("perspective") => false,
            Some("orthographic") => true,
            Some(other) => {
                return Err(self.invalid(
                    span,
                    format!("unknown projection {other:?} (expected perspective or orthographic)"),
                ))
            }
        };
        let ortho_keys = [t.xmag, t.ymag, t.left, t.right, t.bottom, t.top];
        if !orthographic && ortho_keys.iter().any(Option::is_some) {
            return Err(self.invalid(
                span,
                "xmag, ymag, left, right, bottom and top need projection = \"orthographic\"".into(),
            ));
        }
        if orthographic {
            match (t.left, t.right, t.bottom, t.top) {
                (None, None, None, None) => camera.make_orthographic(t.xmag, t.ymag),
                (Some(left), Some(right), Some(bottom), Some(top)) => {
                    if t.xmag.is_some() || t.ymag.is_some() {
                        return Err(self.invalid(
                            span,
                            "give either xmag/ymag or left/right/bottom/top, not both".into(),
                        ));
                    }
                    camera.projection = Projection::OrthographicBox {
                        left,
                        right,
                        bottom,
                        top,
                    };
                    camera.aspect_ratio = Some(((right - left) / (top - bottom)).abs());
                }
                _ => {
                    return Err(self.invalid(
                        span,
                        "an orthographic box needs all of left, right, bottom and top".into(),
                    ))
                }
            }
        }
        if let Some(problem) = camera.problem() {
            return Err(self.invalid(span, problem));
        }
        Ok(camera)
    }

    /// Light `index` (from 0, GL's `GL_LIGHTi`) of the file.
    fn light(&self, index: usize, table: &Spanned<LightTable>) -> Result<Light, SceneFileError> {
        let span = table.span();
        let t = table.get_ref();
        let gl = self.defaults == Defaults::OpenGl;
        let invalid = |message: String| self.invalid(span.clone(), message);
        let homogeneous = t.position.map(LightPosition::homogeneous);
        // What the position alone makes, as glLightfv(GL_POSITION) does.
        let placed = match homogeneous {
            Some(p) => Some(
                LightKind::from_gl_position(p)
                    .ok_or_else(|| invalid("light position must be finite".into()))?,
            ),
            None => None,
        };
        let point = match placed {
            Some(LightKind::Point { position }) => Some(position),
            _ => None,
        };
        let at_infinity = match placed {
            Some(LightKind::Directional { direction }) => Some(direction),
            _ => None,
        };
        let kind_name = match &t.kind {
            Some(k) => k.to_ascii_lowercase(),
            // GL has no light types: a light is directional or positional
            // by its position's w, and a spot by its cutoff.
            None if gl || matches!(t.position, Some(LightPosition::Homogeneous(_))) => {
                match placed {
                    None | Some(LightKind::Directional { .. }) => "directional".into(),
                    Some(_) if t.cutoff.is_some_and(|c| c != 180.0) => "spot".into(),
                    Some(_) => "point".into(),
                }
            }
            None => {
                return Err(invalid(
                    "a light needs type = \"directional\", \"point\" or \"spot\" (or a position [x, y, z, w])".into(),
                ))
            }
        };
        let mut space = match &t.space {
            Some(s) => s.parse::<LightSpace>().map_err(&invalid)?,
            None => LightSpace::World,
        };
        let need_point = || {
            if at_infinity.is_some() {
                return Err(invalid(format!(
                    "a {kind_name} light needs a position with w != 0 (w = 0 is a directional light)"
                )));
            }
            point.ok_or_else(|| invalid(format!("a {kind_name} light needs position")))
        };
        // GL_SPOT_CUTOFF 180 means "not a spot"; it is GL's default.
        let cutoff = t.cutoff.or(if gl { Some(180.0) } else { None });
        let kind = match kind_name.as_str() {
            "directional" => match (t.direction, at_infinity, point) {
                (_, _, Some(_)) => {
                    return Err(invalid(
                        "a directional light's position needs w = 0 (or give direction)".into(),
                    ))
                }
                (Some(_), Some(_), _) => {
                    return Err(invalid(
                        "give a directional light direction or position [x, y, z, 0], not both"
                            .into(),
                    ))
                }
                (Some(d), None, _) => LightKind::Directional {
                    direction: Vec3::from(d),
                },
                (None, Some(d), _) => LightKind::Directional { direction: d },
                (None, None, _) if gl => {
                    // GL's initial GL_POSITION, (0, 0, 1, 0), was never
                    // moved by a view matrix: it is in eye space.
                    if t.space.is_none() {
                        space = LightSpace::Eye;
                    }
                    LightKind::Directional { direction: Vec3::Z }
                }
                (None, None, _) => {
                    return Err(invalid(
                        "a directional light needs direction (toward the light)".into(),
                    ))
                }
            },
            "spot" if cutoff != Some(180.0) => {
                let position = need_point()?;
                let direction = match t.direction {
                    Some(d) => Vec3::from(d),
                    // GL's initial GL_SPOT_DIRECTION, (0, 0, -1), is in eye
                    // space, so only an eye-space light inherits it.
                    None if gl && space == LightSpace::Eye => -Vec3::Z,
                    None if gl => return Err(invalid(
                        "a spot light needs direction (GL's default, [0, 0, -1], is in eye space)"
                            .into(),
                    )),
                    None => -position,
                };
                LightKind::Spot {
                    position,
                    direction,
                    cutoff_degrees: cutoff.unwrap_or(30.0),
                    exponent: t.exponent.unwrap_or(0.0),
                }
            }
            "point" | "spot" => LightKind::Point {
                position: need_point()?,
            },
            other => {
                return Err(invalid(format!(
                    "unknown light type {other:?} (expected directional, point or spot)"
                )))
            }
        };
        let mut light = Light::white(kind);
        light.space = space;
        if gl && index > 0 {
            // GL_LIGHT1 and up start black; only GL_LIGHT0 is white.
            light.diffuse = Vec3::ZERO;
            light.specular = Vec3::ZERO;
        }
        if let Some(c) = t.colour {
            light.diffuse = c.rgb();
            light.specular = c.rgb();
        }
        light.ambient = t.ambient.map_or(light.ambient, Colour::rgb);
        light.diffuse = t.diffuse.map_or(light.diffuse, Colour::rgb);
        light.specular = t.specular.map_or(light.specular, Colour::rgb);
        light.attenuation = t.attenuation.unwrap_or(light.attenuation);
        if let Some(problem) = light.problem() {
            return Err(invalid(problem));
        }
        Ok(light)
    }

    /// The objects (several for a glTF model), the lights a glTF model
    /// brings and whether it asks for two-sided lighting.
    fn object(
        &mut self,
        index: usize,
        table: &Spanned<ObjectTable>,
        base: Material,
    ) -> Result<(Vec<Object>, Vec<Light>, bool), SceneFileError> {
        let span = table.span();
        let line = self.lines.line(span.start);
        let t = table.get_ref();
        let mut textures = Vec::new();
        for (key, texture) in [
            ("texture", &t.texture),
            ("emissive_texture", &t.emissive_texture),
        ] {
            if let Some(texture) = texture {
                match self.images.texture(key, texture) {
                    Ok(texture) => textures.push((key, texture)),
                    Err(e) => return Err(self.invalid(span, format!("object {index}: {e}"))),
                }
            }
        }
        let fail =
            |message: String| self.invalid(span.clone(), format!("object {index}: {message}"));
        let transform = match &t.transform {
            Some(steps) => {
                if t.translate.is_some() || t.rotate.is_some() || t.scale.is_some() {
                    return Err(fail(
                        "give transform = [...] or translate/rotate/scale, not both".into(),
                    ));
                }
                compose(steps).map_err(&fail)?
            }
            None => {
                let scale = match t.scale {
                    None => Vec3::ONE,
                    Some(Scale::Uniform(s)) => Vec3::splat(s),
                    Some(Scale::Axes(a)) => Vec3::from(a),
                };
                let [rx, ry, rz] = t.rotate.unwrap_or([0.0; 3]).map(f32::to_radians);
                let rotation = Quat::from_euler(EulerRot::ZYX, rz, ry, rx);
                Mat4::from_scale_rotation_translation(
                    scale,
                    rotation,
                    Vec3::from(t.translate.unwrap_or([0.0; 3])),
                )
            }
        };
        if !transform.is_finite() || transform.determinant() == 0.0 {
            return Err(fail("its transform must be finite and invertible".into()));
        }
        let state = object_state(t).map_err(&fail)?;
        let (mut objects, mut lights, two_sided) = match (&t.mesh, &t.gltf) {
            (Some(_), Some(_)) => return Err(fail("give mesh or gltf, not both".into())),
            (None, None) => {
                return Err(fail(
                    "needs mesh = \"NAME[:params]\" or gltf = \"PATH\"".into(),
                ))
            }
            (Some(spec), None) => {
                let spec = spec.parse::<MeshSpec>().map_err(|e| fail(e.to_string()))?;
                // Objects with the same mesh share it: built once, held
                // once, uploaded once.
                let key = spec.to_string();
                let mesh = match self.meshes.get(&key) {
                    Some(mesh) => Arc::clone(mesh),
                    None => {
                        let mesh = Arc::new(spec.build().map_err(|e| fail(e.to_string()))?);
                        self.meshes.insert(key, Arc::clone(&mesh));
                        mesh
                    }
                };
                (vec![Object::new(mesh, base)], Vec::new(), false)
            }
            (None, Some(relative)) => {
                let Some(folder) = self.folder else {
                    return Err(fail("glTF objects are not allowed here".into()));
                };
                // The same rule as for a model's buffers: a scene file
                // from elsewhere must not make shadelab read files outside
                // its folder. Opened first, then what was opened checked
                // (docs/files.md, "Opened, then checked"): a file swapped
                // for a link after a check is never read. Objects naming
                // one file share one read of it.
                let read = read_inside_once(folder, relative, self.access).map_err(|e| {
                    fail(format!(
                        "cannot read gltf = {:?}: {e}",
                        relative.display().to_string()
                    ))
                })?;
                let path = read.path;
                let normals = self
                    .normals(t.normals.as_ref().and_then(ObjectNormals::generation))
                    .map_err(&fail)?;
                let model = gltf_loader::load_read(
                    &path,
                    &read.bytes,
                    &GltfOptions {
                        scene: t.gltf_scene,
                        normals,
                        // GL has one initial material for every draw that
                        // sets none; shadelab's glTF grey is its own.
                        missing_material: (self.defaults == Defaults::OpenGl).then_some(base),
                    },
                    self.access,
                )
                .map_err(|source| SceneFileError::Gltf {
                    file: self.file.to_path_buf(),
                    line,
                    index,
                    source,
                })?;
                self.files.push(path.clone());
                self.files.extend(model.files.iter().cloned());
                self.warnings.extend(
                    model
                        .warnings
                        .iter()
                        .map(|w| format!("{}: {w}", path.display())),
                );
                (model.objects, model.lights, model.two_sided)
            }
        };
        for object in &mut objects {
            if let Some(m) = &t.material {
                m.apply(&mut object.material);
            }
            object.back_material = object.material;
            if let Some(m) = &t.back_material {
                m.apply(&mut object.back_material);
            }
            for (which, material) in [
                ("material", &object.material),
                ("back_material", &object.back_material),
            ] {
                if let Some(problem) = material.problem() {
                    return Err(
                        self.invalid(span.clone(), format!("object {index}: {which}: {problem}"))
                    );
                }
            }
            // The mesh is drawn as listed through the transform, as a GL
            // program draws it (a mirror shows its back faces unless the
            // object says front_face = "cw"); rewinding is asked for.
            object.transform = transform * object.transform;
            // The file's GL state for this object; where it says nothing,
            // what the model set (a glTF node's GL_NORMALIZE).
            object.state = state.or(&object.state);
        }
        if t.rewind_mirrored == Some(true) {
            objects = objects.into_iter().map(Object::rewound_mirror).collect();
        }
        for object in &mut objects {
            for (key, texture) in &textures {
                if object.mesh.texcoords[texture.texcoord].is_empty() {
                    let set = texture.texcoord;
                    // What to do about it depends on where the mesh came
                    // from: a built-in icosphere has no coordinates at all,
                    // a glTF primitive lacks the attribute TEXCOORD_n.
                    let (mesh, hint) = match &t.mesh {
                        Some(spec) if spec.trim_start().starts_with("icosphere") => (
                            format!("mesh {spec:?}"),
                            " (the icosphere has none; use uv-sphere)".to_string(),
                        ),
                        Some(spec) => (format!("mesh {spec:?}"), String::new()),
                        None => (
                            "a primitive of the glTF model".to_string(),
                            format!(
                                " (it has no TEXCOORD_{set} attribute; give the model texture coordinates, or drop the scene file's {key})"
                            ),
                        ),
                    };
                    return Err(self.invalid(
                        span.clone(),
                        format!(
                            "object {index}: {key} reads texture coordinate set {set}, which {mesh} does not have{hint}"
                        ),
                    ));
                }
                let slot = if *key == "texture" {
                    &mut object.textures.base_colour
                } else {
                    &mut object.textures.emissive
                };
                *slot = Some(texture.clone());
            }
        }
        for light in &mut lights {
            light.kind = light.kind.moved(
                |p| transform.transform_point3(p),
                |d| transform.transform_vector3(d),
            );
        }
        Ok((objects, lights, two_sided))
    }

    fn normals(&self, table: Option<&NormalsTable>) -> Result<NormalOptions, String> {
        let mut options = self.framing.normals;
        let Some(t) = table else { return Ok(options) };
        if let Some(w) = &t.weighting {
            options.weighting = w.parse::<NormalWeighting>()?;
        }
        if let Some(angle) = t.crease_angle {
            if !(0.0..=180.0).contains(&angle) {
                return Err(format!(
                    "crease_angle must be in [0, 180] degrees, got {angle}"
                ));
            }
            options.crease_angle_degrees = Some(angle);
        }
        Ok(options)
    }
}
