//! shadelab: a headless Vulkan renderer of OpenGL's fixed-function lighting
//! (ambient + Lambert diffuse + Phong/Blinn specular over directional,
//! point and spot lights), shading a scene five ways (flat, gl-flat,
//! interpolation, Gouraud, Phong) so that the results can be compared
//! pixel by pixel, with each other, with the analytic truth and with
//! OpenGL itself. It runs on any Vulkan 1.3 device, Mesa's lavapipe (CPU)
//! included.
//!
//! ```
//! // The built-in scene (a red sphere under one white light), 512x512, Phong.
//! let image = shadelab::render(&shadelab::Scene::default_scene(), &Default::default())?;
//! let png: Vec<u8> = image.encode_png()?;
//! assert_eq!(&png[1..4], b"PNG");
//! # Ok::<(), shadelab::Error>(())
//! ```
//!
//! # Concepts
//!
//! * A [`Scene`] is plain data: a [`Camera`], up to eight [`Light`]s,
//!   objects (a shared [`Mesh`] with a [`Material`] and a transform) and
//!   GL's light-model state ([`LightingOptions`]). Build one in code with
//!   [`Scene::builder`], meshes with [`Mesh::from_arrays`] or
//!   [`Mesh::shape`], or load a scene file or glTF model with
//!   [`Scene::load`]. Every way applies the same checks, with the same
//!   messages.
//! * [`RenderSettings`]: size, samples, sRGB encoding and the
//!   [`ShadingModel`].
//! * [`render`] draws one image on the default device; a [`Renderer`] keeps
//!   the device, pipelines and uploaded meshes for many
//!   ([`Renderer::render_many`] keeps two frames in flight).
//! * An [`Image`] is RGBA8 pixels with their size and [`Encoding`]; it
//!   encodes itself as PNG ([`Image::encode_png`], [`Image::write_png`]) or
//!   becomes an [`image::RgbaImage`].
//! * [`compare()`] renders several shading models and measures them (the
//!   metrics, FLIP and maps of `shadelab compare`); [`analytic_sphere`],
//!   [`cpu_reference`] and [`opengl_reference`] make the images to hold a
//!   render against.
//! * Every fallible call returns [`Error`], whose variants say what kind of
//!   failure it is and whose `source()` chain the detail.
//!
//! docs/library.md has a tour, the threading rules and what is stable.
//!
//! # Inside
//!
//! A scene is prepared for a shading model (face or vertex normals x lit
//! per triangle, vertex or pixel: `shading`), drawn offscreen by the GPU
//! module (the only one that touches Vulkan) and read back. The lighting
//! equation exists twice: in `shaders/lighting.glsl` and as the f64
//! reference in `lighting`, which the CPU reference rasteriser uses to
//! render the same scene for the tests. The modules below the root are the
//! command line's and the tests' and are not part of the stable API
//! (docs/architecture.md describes each).

#![warn(missing_docs)]

mod error;
mod facade;
mod pixels;

pub use error::{Cause, Error};
pub use facade::{analytic_sphere, compare, cpu_reference, opengl_reference, render, Renderer};
pub use pixels::{Encoding, Image};

pub use compare::run::{CompareOptions, Comparison, Contender, Pair};
pub use gpu::{ContextOptions, DeviceSelector, Overlay, RenderSettings, Timings};
pub use imaging::flip::FlipStats;
pub use imaging::metrics::Metrics;
pub use loaders::load::{LoadOptions, Loaded};
pub use scene::{
    Camera, ColourMaterial, Components, CullFace, FrontFace, Light, LightKind, LightSpace,
    LightingOptions, Material, Mesh, NormalMode, Object, Projection, Scene, SceneBuilder,
    SpecularModel,
};
pub use shading::ShadingModel;

/// The vector and matrix types scenes are made of (`glam`), so that a
/// caller needs no `glam` dependency of its own.
pub use glam::{Mat4, Vec2, Vec3, Vec4};

#[doc(hidden)]
pub mod animation;
#[doc(hidden)]
pub mod bench;
#[doc(hidden)]
pub mod compare;
#[doc(hidden)]
pub mod eye_space;
#[doc(hidden)]
pub mod folder;
#[doc(hidden)]
pub mod gpu;
#[doc(hidden)]
pub mod imaging;
#[doc(hidden)]
pub mod input;
#[doc(hidden)]
pub mod lighting;
#[doc(hidden)]
pub mod loaders;
#[doc(hidden)]
pub mod opengl;
#[doc(hidden)]
pub mod output;
#[doc(hidden)]
pub mod reference;
#[doc(hidden)]
pub mod scene;
#[doc(hidden)]
pub mod serve;
#[doc(hidden)]
pub mod shading;
#[doc(hidden)]
pub mod shared_constants;
