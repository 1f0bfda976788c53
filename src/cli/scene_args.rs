//! Flags that describe a scene and an image, shared by every command that
//! renders. They change a base scene (the built-in default, or later a
//! scene file): a flag that is not given leaves the base as it is.

use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use clap::{Args, ValueEnum};
use glam::{Vec3, Vec4};

use super::spec;
use shadelab::gpu::RenderSettings;
use shadelab::scene::{Components, Light, MeshSpec, Scene, SpecularModel};
use shadelab::shading::ShadingModel;

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpecularArg {
    /// Half vector: max(n.h, 0)^shininess (OpenGL's).
    Blinn,
    /// Reflection vector: max(r.v, 0)^shininess.
    Phong,
}

/// Image size, multisampling and encoding.
#[derive(Args, Debug, Clone)]
pub struct ImageArgs {
    /// Image size.
    #[arg(short, long, value_name = "WxH", default_value = "512x512", value_parser = spec::size)]
    pub size: (u32, u32),
    /// Samples per pixel for multisampling (1, 2, 4 or 8; the device decides which exist).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub samples: u32,
    /// Store sRGB-encoded colours (default: the equation's values, as GL's default framebuffer).
    #[arg(long)]
    pub srgb: bool,
}

impl ImageArgs {
    /// The render settings for one shading model.
    pub fn settings(&self, shading: ShadingModel) -> RenderSettings {
        RenderSettings {
            width: self.size.0,
            height: self.size.1,
            samples: self.samples,
            srgb: self.srgb,
            shading,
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
    /// uv-sphere:8x6, icosphere:subdivisions=3, torus:48x24, cube, plane:subdivisions=4, snowman,
    /// triangle).
    #[arg(long, value_name = "SPEC", value_parser = parse_mesh)]
    pub mesh: Option<MeshSpec>,
    /// Eye position.
    #[arg(long, value_name = "X,Y,Z", value_parser = spec::vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point looked at.
    #[arg(long, value_name = "X,Y,Z", value_parser = spec::vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Up direction.
    #[arg(long, value_name = "X,Y,Z", value_parser = spec::vec3, allow_hyphen_values = true)]
    pub up: Option<Vec3>,
    /// Vertical field of view in degrees.
    #[arg(long, value_name = "DEG")]
    pub fov: Option<f32>,
    /// A light (repeatable; replaces the scene's lights; `none` for no light):
    /// KIND:key=value:... with KIND directional|point|spot and keys pos, dir, colour,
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
    #[arg(long, value_name = "R,G,B", value_parser = spec::colour)]
    pub global_ambient: Option<Vec3>,
    /// Local viewer: view vector toward the eye instead of +Z.
    #[arg(long)]
    pub local_viewer: bool,
    /// Two-sided lighting: back faces use the flipped normal and the back material.
    #[arg(long)]
    pub two_sided: bool,
    /// Background colour.
    #[arg(long, value_name = "R,G,B[,A]", value_parser = spec::rgba)]
    pub background: Option<Vec4>,
}

fn parse_mesh(s: &str) -> Result<MeshSpec, String> {
    s.parse()
        .map_err(|e: shadelab::scene::MeshError| e.to_string())
}

impl SceneArgs {
    /// Applies the flags to `scene` and validates the result. Returns the
    /// time spent building a `--mesh`.
    pub fn apply(&self, scene: &mut Scene) -> Result<Duration> {
        let start = Instant::now();
        if let Some(spec) = &self.mesh {
            let mesh = spec
                .build()
                .with_context(|| format!("cannot build mesh {spec}"))?;
            for object in &mut scene.objects {
                object.mesh = mesh.clone();
            }
        }
        let mesh_time = start.elapsed();
        let camera = &mut scene.camera;
        camera.eye = self.eye.unwrap_or(camera.eye);
        camera.target = self.target.unwrap_or(camera.target);
        camera.up = self.up.unwrap_or(camera.up);
        camera.fov_y_degrees = self.fov.unwrap_or(camera.fov_y_degrees);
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

/// The scene a command starts from before its flags apply: the built-in
/// default scene, or (once scene files exist) the file at `path`.
pub fn base_scene(path: Option<&std::path::Path>) -> Result<Scene> {
    match path {
        None => Ok(Scene::default_scene()),
        Some(path) => anyhow::bail!(
            "cannot read {}: scene files are not supported yet",
            path.display()
        ),
    }
}
