//! Flags that describe a scene and an image, shared by every command that
//! renders. They change a base scene (the built-in default, or later a
//! scene file): a flag that is not given leaves the base as it is.

use super::exit::errln;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context as _, Result};
use clap::{Args, ValueEnum};
use glam::{Vec3, Vec4};

use super::spec;
use shadelab::gpu::{Overlay, RenderSettings};
use shadelab::input::FileAccess;
use shadelab::loaders::file::{FileImage, FramingOptions};
use shadelab::loaders::load::{self, LoadOptions, Loaded};
use shadelab::scene::framing::{self, View};
use shadelab::scene::normals::{NormalOptions, NormalWeighting};
use shadelab::scene::texture::MAX_TEXTURE_SIDE;
use shadelab::scene::{
    Camera, ColourMaterial, Components, CullFace, FrontFace, Light, LightKind, MeshSpec,
    NormalMode, Object, Projection, Scene, SpecularModel, Texture, TextureImage,
};
use shadelab::shading::ShadingModel;

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpecularArg {
    /// Half vector: max(n.h, 0)^shininess (OpenGL's).
    Blinn,
    /// Reflection vector: max(r.v, 0)^shininess.
    Phong,
}

/// Image size without a flag or a scene file saying otherwise.
pub const DEFAULT_SIZE: (u32, u32) = (512, 512);

/// The size of an image whose size nobody gave: [`DEFAULT_SIZE`], widened
/// or heightened to `aspect` (768x512 for 1.5, 512x1024 for 0.5); the
/// aspect is clamped to [1/16, 16] so that no side passes 8192.
pub fn default_size(aspect: Option<f32>) -> (u32, u32) {
    let Some(aspect) = aspect.filter(|a| a.is_finite() && *a > 0.0) else {
        return DEFAULT_SIZE;
    };
    let aspect = aspect.clamp(1.0 / 16.0, 16.0);
    let side = DEFAULT_SIZE.1 as f32;
    if aspect >= 1.0 {
        ((side * aspect).round() as u32, DEFAULT_SIZE.1)
    } else {
        (DEFAULT_SIZE.0, (side / aspect).round() as u32)
    }
}

/// Image size, multisampling and encoding. Each is optional so that a
/// scene file's value stands unless the flag is given.
#[derive(Args, Debug, Clone)]
pub struct ImageArgs {
    /// Image size, WxH or N for NxN [default: the scene file's, else 512 high with the camera's
    /// aspect ratio (a glTF camera's aspectRatio), else 512x512].
    #[arg(short, long, value_name = "WxH", value_parser = spec::size, allow_hyphen_values = true)]
    pub size: Option<(u32, u32)>,
    /// Samples per pixel for multisampling (1, 2, 4 or 8; the device decides which exist)
    /// [default: 1, or the scene file's].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub samples: Option<u32>,
    /// Store sRGB-encoded colours (default: the equation's values, as GL's default framebuffer).
    #[arg(long)]
    pub srgb: bool,
    /// Teaching overlays over the shaded image: wireframe (the triangle edges), vertices
    /// (dots), normals (the normals the model used), lights (positions, directions, spot
    /// cones), comma-separated, or none.
    #[arg(long, value_name = "LIST", default_value = "none")]
    pub overlay: Overlay,
}

impl ImageArgs {
    /// The render settings for one shading model, from the flags alone.
    pub fn settings(&self, shading: ShadingModel) -> RenderSettings {
        self.settings_over(&FileImage::default(), shading, None)
    }

    /// The render settings: flags over the scene file's values over the
    /// defaults, where the default size takes `camera_aspect` (the camera's
    /// [`aspect_ratio`](shadelab::scene::Camera::aspect_ratio)).
    pub fn settings_over(
        &self,
        file: &FileImage,
        shading: ShadingModel,
        camera_aspect: Option<f32>,
    ) -> RenderSettings {
        let (width, height) = self
            .size
            .or(file.size)
            .unwrap_or_else(|| default_size(camera_aspect));
        RenderSettings {
            width,
            height,
            samples: self.samples.or(file.samples).unwrap_or(1),
            srgb: self.srgb || file.srgb.unwrap_or(false),
            shading,
            overlay: self.overlay,
        }
    }

    /// The aspect ratio (width / height) the flags ask for, if they give a size.
    pub fn aspect(&self) -> Option<f32> {
        self.size.map(|(w, h)| w as f32 / h.max(1) as f32)
    }
}

/// How a glTF model or scene file is read: choices the file does not make.
#[derive(Args, Debug, Clone, Default)]
pub struct LoadArgs {
    /// glTF: which of the file's scenes to draw [default: its default scene].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub gltf_scene: Option<usize>,
    /// glTF: use camera N of the file (a camera that a node of the scene places)
    /// [default: the first such camera; without one the model is framed].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub camera_index: Option<usize>,
    /// Frame the whole model from this side, instead of a camera in the file: front (from +Z),
    /// side (from +X), top (from +Y), iso (from (1,1,1)) or three-quarter (30 degrees right of
    /// and 20 above the front) [default for glTF models without a camera: three-quarter; for
    /// scene files: front].
    #[arg(long, value_name = "VIEW", value_parser = parse_view)]
    pub view: Option<View>,
    /// Generated normals (for glTF primitives without them): how face normals are averaged,
    /// uniform, area or angle [default: uniform].
    #[arg(long, value_name = "WEIGHTING", value_parser = parse_weighting)]
    pub normal_weighting: Option<NormalWeighting>,
    /// Generated normals: faces meeting at more than DEG degrees keep a hard edge
    /// [default: none, fully smooth].
    #[arg(long, value_name = "DEG", value_parser = parse_crease, allow_hyphen_values = true)]
    pub crease_angle: Option<f32>,
    /// Also let a model or scene file read the files it names from inside DIR (repeatable);
    /// by default they must lie inside the folder of the file that names them.
    #[arg(long, value_name = "DIR")]
    pub allow_files_under: Vec<std::path::PathBuf>,
    /// Refuse input files larger than SIZE (bytes, or with K, M, G: 512M, 2G) [default: 1G].
    #[arg(long, value_name = "SIZE", value_parser = parse_max_size, allow_hyphen_values = true)]
    pub max_input_size: Option<u64>,
}

/// `--max-input-size`.
pub fn parse_max_size(s: &str) -> Result<u64, String> {
    shadelab::input::parse_size(s)
}

fn parse_view(s: &str) -> Result<View, String> {
    s.parse()
}

fn parse_weighting(s: &str) -> Result<NormalWeighting, String> {
    s.parse()
}

fn parse_crease(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(angle) if (0.0..=180.0).contains(&angle) => Ok(angle),
        _ => Err(format!(
            "expected an angle from 0 to 180 degrees, got '{s}'"
        )),
    }
}

impl LoadArgs {
    /// The library's load options, for an image of the given aspect (if known).
    pub fn options(&self, aspect: Option<f32>) -> LoadOptions {
        LoadOptions {
            framing: FramingOptions {
                view: self.view,
                aspect,
                normals: NormalOptions {
                    weighting: self.normal_weighting.unwrap_or_default(),
                    crease_angle_degrees: self.crease_angle,
                },
            },
            gltf_scene: self.gltf_scene,
            camera_index: self.camera_index,
            files: self.file_access(),
        }
    }

    /// The limits on what the input may read.
    pub fn file_access(&self) -> FileAccess {
        FileAccess {
            max_bytes: self
                .max_input_size
                .unwrap_or(shadelab::input::DEFAULT_MAX_BYTES),
            extra_roots: self.allow_files_under.clone(),
            budget: Default::default(),
            read: Default::default(),
        }
    }
}

/// Changes to the scene: camera, lights, geometry, materials, options.
#[derive(Args, Debug, Clone)]
pub struct SceneArgs {
    /// Specular term [default: blinn].
    #[arg(long, value_enum)]
    pub specular: Option<SpecularArg>,
    /// Built-in mesh for every object: NAME or NAME:key=value,... (uv-sphere:slices=64,stacks=32,
    /// uv-sphere:8x6, icosphere:subdivisions=3 or icosphere:3, torus:48x24, cube,
    /// plane:subdivisions=4, snowman, triangle, teapot:grid=7,size=1 (glutSolidTeapot),
    /// cylinder:base=1,top=1,height=2,slices=32,stacks=8 or cylinder:32x8 (gluCylinder), cone
    /// (a cylinder with top=0), disk:inner=0,outer=1,slices=32,loops=4 (gluDisk)). Without an
    /// input file, a mesh that the default camera cannot see whole is framed from the front.
    #[arg(long, value_name = "SPEC", value_parser = parse_mesh)]
    pub mesh: Option<MeshSpec>,
    /// An image (PNG or JPEG) on every object as its base-colour texture, read through the
    /// mesh's texture coordinates (the built-in shapes have theirs) and multiplied into the lit
    /// colour as GL_MODULATE does (`--material colour=1` shows the image's own colours)
    /// [default: the input's textures].
    #[arg(long, value_name = "FILE")]
    pub texture: Option<std::path::PathBuf>,
    /// Eye position [default: the input's camera; without an input 0,0,3.5; a glTF model
    /// without a camera is framed]. A perspective camera's clip planes widen to keep the
    /// scene whole from the new eye.
    #[arg(long, value_name = "X,Y,Z", value_parser = spec::vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point looked at [default: the input's; without an input 0,0,0].
    #[arg(long, value_name = "X,Y,Z", value_parser = spec::vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Up direction [default: the input's; without an input 0,1,0].
    #[arg(long, value_name = "X,Y,Z", value_parser = spec::vec3, allow_hyphen_values = true)]
    pub up: Option<Vec3>,
    /// Vertical field of view in degrees, above 0 and below 180 [default: the input's; without
    /// an input 40].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub fov: Option<f32>,
    /// Orthographic projection showing YMAG above and below the view axis
    /// (glTF's ymag; the width follows the image); without a value, the size
    /// the perspective view has at the target.
    #[arg(long, value_name = "YMAG", num_args = 0..=1, default_missing_value = "0", value_parser = ortho_mag)]
    pub ortho: Option<f32>,
    /// Orthographic projection as glOrtho(LEFT, RIGHT, BOTTOM, TOP, NEAR, FAR)
    /// in eye space, mapped onto the image as GL maps it onto the viewport.
    #[arg(long, value_name = "L,R,B,T,N,F", value_parser = spec::ortho_box, allow_hyphen_values = true, conflicts_with = "ortho")]
    pub ortho_box: Option<[f32; 6]>,
    /// A light (repeatable; replaces the scene's lights; `none` for no light):
    /// KIND:key=value:... with KIND directional|point|spot and keys pos (X,Y,Z or X,Y,Z,W), dir,
    /// space (world or eye), colour,
    /// ambient, diffuse, specular, att=kc,kl,kq, cutoff, exponent.
    #[arg(long, value_name = "SPEC", value_parser = spec::light, allow_hyphen_values = true)]
    pub light: Vec<Option<Light>>,
    /// Changes to every object's front material: key=value:... with keys colour, ambient,
    /// diffuse, specular, emission, shininess, alpha.
    #[arg(long, value_name = "SPEC", value_parser = spec::material_edit)]
    pub material: Vec<spec::MaterialEdit>,
    /// Changes to the back material (seen with --two-sided), same keys as --material.
    #[arg(long, value_name = "SPEC", value_parser = spec::material_edit)]
    pub back_material: Vec<spec::MaterialEdit>,
    /// Terms drawn: a list of ambient, diffuse, specular, emission, or all [default: all].
    #[arg(long, value_name = "LIST", value_parser = spec::components)]
    pub components: Option<Components>,
    /// Global ambient intensity (GL_LIGHT_MODEL_AMBIENT) [default: 0.2].
    #[arg(long, value_name = "R,G,B", value_parser = spec::colour, allow_hyphen_values = true)]
    pub global_ambient: Option<Vec3>,
    /// Local viewer: view vector toward the eye instead of +Z.
    #[arg(long)]
    pub local_viewer: bool,
    /// Two-sided lighting: back faces use the flipped normal and the back material.
    #[arg(long)]
    pub two_sided: bool,
    /// Separate specular colour (GL_LIGHT_MODEL_COLOR_CONTROL = GL_SEPARATE_SPECULAR_COLOR):
    /// per vertex, specular is clamped and interpolated apart from the rest and added per pixel.
    #[arg(long)]
    pub separate_specular: bool,
    /// Transformed normals: normalize (GL_NORMALIZE), rescale (GL_RESCALE_NORMAL) or none
    /// (used as transformed: a scaled object is lit too brightly or darkly) [default: normalize].
    #[arg(long, value_name = "MODE", value_parser = parse_normals)]
    pub normals: Option<NormalMode>,
    /// Vertex colours: multiply (Ka and Kd, glTF's COLOR_0), none (ignored), or the material
    /// colour glColorMaterial replaces: ambient, diffuse, ambient_and_diffuse, specular, emission
    /// [default: multiply].
    #[arg(long, value_name = "MODE", value_parser = parse_colour_material)]
    pub colour_material: Option<ColourMaterial>,
    /// Face culling, glCullFace: none, back, front or front_and_back [default: none].
    #[arg(long, value_name = "FACES", value_parser = parse_cull)]
    pub cull_face: Option<CullFace>,
    /// Front faces, glFrontFace: ccw or cw (decides culling and two-sided lighting)
    /// [default: ccw].
    #[arg(long, value_name = "WINDING", value_parser = parse_front)]
    pub front_face: Option<FrontFace>,
    /// Background colour, components from 0 to 1 [default: the scene file's, else
    /// 0.1,0.1,0.12,1].
    #[arg(long, value_name = "R,G,B[,A]", value_parser = spec::rgba, allow_hyphen_values = true)]
    pub background: Option<Vec4>,
    #[command(flatten)]
    pub load: LoadArgs,
}

fn parse_normals(s: &str) -> Result<NormalMode, String> {
    s.parse()
}

fn parse_colour_material(s: &str) -> Result<ColourMaterial, String> {
    s.parse()
}

fn parse_cull(s: &str) -> Result<CullFace, String> {
    s.parse()
}

fn parse_front(s: &str) -> Result<FrontFace, String> {
    s.parse()
}

/// `--ortho`'s value; 0 stands for "not given" (framed).
fn ortho_mag(s: &str) -> Result<f32, String> {
    if s == "0" {
        Ok(0.0)
    } else {
        spec::positive(s)
    }
}

fn parse_mesh(s: &str) -> Result<MeshSpec, String> {
    s.parse()
        .map_err(|e: shadelab::scene::MeshError| e.to_string())
}

/// The default scene's point light, relative to its camera: where it
/// stays when the built-in scene is framed from another side.
const DEFAULT_LIGHT_FROM_CAMERA: Vec3 = Vec3::new(-3.0, 4.0, 5.0);

/// The image `--texture` names, decoded within the input size limit.
fn texture_image(path: &std::path::Path, access: &FileAccess) -> Result<Arc<TextureImage>> {
    let cannot = |e: shadelab::input::ReadError| anyhow!("--texture {}: {e}", path.display());
    let bytes = shadelab::input::read_file(path, access).map_err(cannot)?;
    let decoded =
        shadelab::input::decode_image(&bytes, MAX_TEXTURE_SIDE, access).map_err(cannot)?;
    Ok(Arc::new(TextureImage {
        name: path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
        width: decoded.width,
        height: decoded.height,
        rgba8: decoded.rgba8,
    }))
}

/// Whether the default camera sees every object whole: their bounding
/// sphere inside the narrower half of its field of view.
fn default_camera_sees(scene: &Scene, aspect: f32) -> bool {
    let Some((centre, radius)) = framing::bounding_sphere(&scene.objects) else {
        return true;
    };
    let camera = &scene.camera;
    let distance = camera.eye.distance(centre);
    let half = (camera.fov_y_degrees.to_radians() * 0.5).tan() * aspect.min(1.0);
    distance > radius && (radius / distance).asin() <= half.atan()
}

/// Widens a perspective camera's clip planes, when `--eye` or `--target`
/// moved it, so that they still hold every object's bounding sphere.
///
/// A model without a camera is framed with clip planes fitted to the framed
/// eye (`framing::frame`); kept for an eye the flags moved closer, they cut
/// the nearest part of the model off, or all of it. The planes only ever
/// widen: a scene that clips on purpose from the new eye keeps its cut.
fn widen_clip_planes(camera: &mut Camera, objects: &[Object]) {
    if camera.projection != Projection::Perspective {
        return;
    }
    let Some((centre, radius)) = framing::bounding_sphere(objects) else {
        return;
    };
    let distance = camera.eye.distance(centre);
    // The same margins framing uses; the near plane stays in front of the
    // eye when the eye is inside the sphere.
    let near = (distance - radius * 1.5).max(1e-3 * distance.max(radius));
    let far = distance + radius * 1.5;
    if near.is_finite() && far.is_finite() && near > 0.0 {
        camera.near = camera.near.min(near);
        camera.far = camera.far.max(far);
    }
}

impl SceneArgs {
    /// Frames the built-in scene for an image of `aspect`: from `--view`
    /// when given, else from the front when `--mesh` made something the
    /// default camera cannot see whole, as a model without a camera is
    /// framed (unless the camera flags place the camera themselves). The
    /// default light keeps its place relative to the camera.
    fn frame_built_in(&self, scene: &mut Scene, aspect: f32) {
        if self.eye.is_some() || self.target.is_some() || self.up.is_some() {
            return;
        }
        let view = self.load.view;
        if view.is_none() && (self.mesh.is_none() || default_camera_sees(scene, aspect)) {
            return;
        }
        let Some((centre, radius)) = framing::bounding_sphere(&scene.objects) else {
            return;
        };
        let before = scene.camera;
        scene.camera = framing::frame(centre, radius, view.unwrap_or(View::Front), aspect);
        if scene.lights == Scene::default_scene().lights {
            let camera = &scene.camera;
            let back = (camera.eye - camera.target).normalize_or(Vec3::Z);
            let right = camera.up.cross(back).normalize_or(Vec3::X);
            let up = back.cross(right);
            let scale = camera.eye.distance(camera.target) / before.eye.distance(before.target);
            let offset = DEFAULT_LIGHT_FROM_CAMERA;
            let position =
                camera.target + scale * (offset.x * right + offset.y * up + offset.z * back);
            scene.lights = vec![Light::white(LightKind::Point { position })];
        }
    }

    /// Applies the flags to `scene` and validates the result. Returns the
    /// time spent building a `--mesh`. `built_in` is the image's aspect
    /// when `scene` is the built-in one (no input file), which a `--view`
    /// or a `--mesh` may frame.
    pub fn apply(&self, scene: &mut Scene, built_in: Option<f32>) -> Result<Duration> {
        let start = Instant::now();
        if let Some(spec) = &self.mesh {
            let mesh = Arc::new(
                spec.build()
                    .with_context(|| format!("cannot build mesh {spec}"))?,
            );
            for object in &mut scene.objects {
                object.mesh = mesh.clone();
                // A texture reading a coordinate set the new mesh lacks
                // (the icosphere has none) is dropped, not an error: the
                // object is drawn with its factors, as a glTF texture that
                // cannot be drawn is.
                for slot in [
                    &mut object.textures.base_colour,
                    &mut object.textures.emissive,
                ] {
                    if let Some(texture) = slot {
                        if mesh.texcoords[texture.texcoord].is_empty() {
                            errln!(
                                "shadelab: warning: --mesh {spec} has no texture coordinate set {}; \
                                 texture {:?} is not drawn",
                                texture.texcoord,
                                texture.image.name
                            );
                            *slot = None;
                        }
                    }
                }
            }
        }
        let mesh_time = start.elapsed();
        if let Some(path) = &self.texture {
            let image = texture_image(path, &self.load.file_access())?;
            let mut untextured = 0;
            for object in &mut scene.objects {
                if object.mesh.texcoords[0].is_empty() {
                    untextured += 1;
                    continue;
                }
                object.textures.base_colour = Some(Texture::new(image.clone()));
            }
            if untextured > 0 {
                errln!(
                    "shadelab: warning: --texture {}: {untextured} object(s) have no texture \
                     coordinates and are drawn untextured{}",
                    path.display(),
                    if matches!(self.mesh, Some(MeshSpec::Icosphere { .. })) {
                        " (the icosphere has none; uv-sphere has)"
                    } else {
                        ""
                    }
                );
            }
        }
        if let Some(aspect) = built_in {
            self.frame_built_in(scene, aspect);
        }
        let moved = self.eye.is_some() || self.target.is_some();
        let camera = &mut scene.camera;
        camera.eye = self.eye.unwrap_or(camera.eye);
        camera.target = self.target.unwrap_or(camera.target);
        if moved {
            widen_clip_planes(camera, &scene.objects);
        }
        let camera = &mut scene.camera;
        camera.up = self.up.unwrap_or(camera.up);
        camera.fov_y_degrees = self.fov.unwrap_or(camera.fov_y_degrees);
        if let Some(ymag) = self.ortho {
            camera.make_orthographic(None, (ymag > 0.0).then_some(ymag));
        }
        if let Some([left, right, bottom, top, near, far]) = self.ortho_box {
            camera.projection = Projection::OrthographicBox {
                left,
                right,
                bottom,
                top,
            };
            camera.near = near;
            camera.far = far;
        }
        if !self.light.is_empty() {
            scene.lights = self.light.iter().flatten().copied().collect();
        }
        for object in &mut scene.objects {
            // Back materials follow front edits unless edited themselves.
            let back_was_front = object.back_material == object.material;
            for edit in &self.material {
                edit.apply(&mut object.material);
            }
            if back_was_front {
                object.back_material = object.material;
            }
            for edit in &self.back_material {
                edit.apply(&mut object.back_material);
            }
        }
        let options = &mut scene.options;
        options.components = self.components.unwrap_or(options.components);
        options.global_ambient = self.global_ambient.unwrap_or(options.global_ambient);
        options.local_viewer |= self.local_viewer;
        options.two_sided |= self.two_sided;
        options.separate_specular |= self.separate_specular;
        options.normals = self.normals.unwrap_or(options.normals);
        options.colour_material = self.colour_material.unwrap_or(options.colour_material);
        options.cull_face = self.cull_face.unwrap_or(options.cull_face);
        options.front_face = self.front_face.unwrap_or(options.front_face);
        options.specular = match self.specular {
            Some(SpecularArg::Blinn) => SpecularModel::Blinn,
            Some(SpecularArg::Phong) => SpecularModel::Phong,
            None => options.specular,
        };
        scene.background = self.background.unwrap_or(scene.background);
        scene.validate()?;
        Ok(mesh_time)
    }
}

/// Refuses load flags that the input cannot use: `--gltf-scene` and
/// `--camera-index` choose within a glTF file, so they need one.
pub fn check_load_flags(path: Option<&std::path::Path>, load_args: &LoadArgs) -> Result<()> {
    let is_gltf = path
        .and_then(|p| p.extension())
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
    for dir in &load_args.allow_files_under {
        if !dir.is_dir() {
            bail!("--allow-files-under {}: no such folder", dir.display());
        }
    }
    if is_gltf {
        return Ok(());
    }
    let flag = match (load_args.gltf_scene, load_args.camera_index) {
        (Some(_), _) => "--gltf-scene",
        (None, Some(_)) => "--camera-index",
        (None, None) => return Ok(()),
    };
    match path {
        None => bail!("{flag} chooses within a glTF file; give a .gltf or .glb model to use it"),
        Some(p) => bail!(
            "{flag} chooses within a glTF file, and {} is not one (a scene file gives \
             gltf_scene per object)",
            p.display()
        ),
    }
}

/// What a command starts from before its flags apply: the built-in default
/// scene, or the file at `path` (a `.toml` scene file, a `.gltf` or `.glb`
/// model) read with the load flags, framed for the image aspect when the
/// command line fixes it, with the image settings a scene file gives.
/// Warnings go to stderr.
pub fn base_input(
    path: Option<&std::path::Path>,
    load_args: &LoadArgs,
    aspect: Option<f32>,
) -> Result<Loaded> {
    let Some(path) = path else {
        return Ok(Loaded {
            scene: Scene::default_scene(),
            image: FileImage::default(),
            warnings: Vec::new(),
            files: Vec::new(),
        });
    };
    let loaded = load::load(path, &load_args.options(aspect))?;
    for warning in &loaded.warnings {
        errln!("shadelab: warning: {warning}");
    }
    Ok(loaded)
}
