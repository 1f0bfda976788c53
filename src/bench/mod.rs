//! `shadelab bench`: how long each stage of a render takes on this machine.
//!
//! Two parts. The *matrix* ([`run_matrix`]) renders every combination of
//! mesh, image size, shading model and sample count in this process: per
//! configuration a fresh renderer, one first frame (pipeline creation and,
//! on lavapipe, the shaders' JIT compilation) reported on its own, then
//! repeated frames whose per-stage medians are reported. The *targets*
//! ([`targets`]) run whole `shadelab render` processes and report their
//! wall time and peak memory.
//!
//! Everything here is plain Rust over [`crate::gpu`]'s public API; the
//! statistics, table and JSON live in [`stats`] and [`report`].

pub mod big_mesh;
pub mod gltf;
pub mod report;
pub mod stats;
pub mod targets;

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::gpu::{
    Context, ContextOptions, GpuError, RenderSettings, Renderer, Timings, ValidationCounts,
};
use crate::scene::{Mesh, MeshError, MeshSpec, Scene};
use crate::shading::ShadingModel;

pub use stats::{frame_stages, median, whole_frame, StageTime};

/// Why a bench could not run at all (a single configuration failing is
/// recorded in its [`Outcome`] instead).
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The device could not be opened for the first configuration.
    #[error("cannot open the Vulkan device: {0}")]
    Device(#[source] GpuError),
    /// A mesh of the plan could not be built.
    #[error("cannot build mesh {label}: {source}")]
    Mesh {
        /// The mesh as the user named it.
        label: String,
        /// The cause.
        source: MeshError,
    },
    /// The plan has nothing to run.
    #[error("nothing to measure: {0} is empty")]
    Empty(&'static str),
}

/// The matrix's meshes by name: UV spheres of about 2k, 100k and 1M
/// triangles (`2 * slices * (stacks - 1)`).
pub const NAMED_MESHES: [(&str, &str, MeshSpec); 3] = [
    (
        "2k",
        "uv-sphere:32x33",
        MeshSpec::UvSphere {
            slices: 32,
            stacks: 33,
        },
    ),
    (
        "100k",
        "uv-sphere:224x225",
        MeshSpec::UvSphere {
            slices: 224,
            stacks: 225,
        },
    ),
    (
        "1m",
        "uv-sphere:1000x501",
        MeshSpec::UvSphere {
            slices: 1000,
            stacks: 501,
        },
    ),
];

/// A mesh of the matrix: how it is labelled and what it is.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchMesh {
    /// The label in the table and JSON (a mesh spec a user can pass to
    /// `render --mesh`).
    pub label: String,
    /// The mesh.
    pub spec: MeshSpec,
}

impl BenchMesh {
    /// One of [`NAMED_MESHES`] by its name (`2k`, `100k`, `1m`, any case)
    /// or its spec, or else any built-in mesh spec.
    pub fn parse(s: &str) -> Result<BenchMesh, String> {
        let s = s.trim();
        if let Some((_, label, spec)) = NAMED_MESHES
            .iter()
            .find(|(name, label, _)| name.eq_ignore_ascii_case(s) || *label == s)
        {
            return Ok(BenchMesh {
                label: label.to_string(),
                spec: spec.clone(),
            });
        }
        let spec: MeshSpec = s.parse().map_err(|e: MeshError| {
            let names: Vec<&str> = NAMED_MESHES.iter().map(|m| m.0).collect();
            format!(
                "'{s}' is neither a bench mesh ({}) nor a mesh spec: {e}",
                names.join(", ")
            )
        })?;
        Ok(BenchMesh {
            label: s.to_string(),
            spec,
        })
    }
}

/// What to measure: the axes of the matrix and the frames per configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Meshes, in order.
    pub meshes: Vec<BenchMesh>,
    /// Image sizes (width, height).
    pub sizes: Vec<(u32, u32)>,
    /// Shading models.
    pub models: Vec<ShadingModel>,
    /// Samples per pixel.
    pub samples: Vec<u32>,
    /// Repeated frames per configuration, after the first frame.
    pub frames: u32,
}

impl Plan {
    /// The full matrix: 2k, 100k and 1M triangles; 256², 1024², 2048²;
    /// flat, gouraud, phong; 1 and 4 samples; 5 frames.
    pub fn full() -> Plan {
        Plan {
            meshes: NAMED_MESHES
                .iter()
                .map(|(_, label, spec)| BenchMesh {
                    label: label.to_string(),
                    spec: spec.clone(),
                })
                .collect(),
            sizes: vec![(256, 256), (1024, 1024), (2048, 2048)],
            models: vec![
                ShadingModel::Flat,
                ShadingModel::Gouraud,
                ShadingModel::Phong,
            ],
            samples: vec![1, 4],
            frames: 5,
        }
    }

    /// The short subset: 2k and 100k triangles; 256² and 1024²; gouraud and
    /// phong; 1 sample; 3 frames.
    pub fn quick() -> Plan {
        let full = Plan::full();
        Plan {
            meshes: full.meshes[..2].to_vec(),
            sizes: vec![(256, 256), (1024, 1024)],
            models: vec![ShadingModel::Gouraud, ShadingModel::Phong],
            samples: vec![1],
            frames: 3,
        }
    }

    /// Every configuration, mesh outermost (so each mesh is built once),
    /// then size, model and samples.
    pub fn configurations(&self) -> Vec<Config> {
        let mut configs = Vec::new();
        for mesh in &self.meshes {
            for &(width, height) in &self.sizes {
                for &model in &self.models {
                    for &samples in &self.samples {
                        configs.push(Config {
                            mesh: mesh.clone(),
                            width,
                            height,
                            model,
                            samples,
                        });
                    }
                }
            }
        }
        configs
    }

    fn check(&self) -> Result<(), BenchError> {
        let empty = [
            ("the mesh list", self.meshes.is_empty()),
            ("the size list", self.sizes.is_empty()),
            ("the model list", self.models.is_empty()),
            ("the sample list", self.samples.is_empty()),
        ];
        match empty.iter().find(|(_, e)| *e) {
            Some((what, _)) => Err(BenchError::Empty(what)),
            None => Ok(()),
        }
    }
}

/// One cell of the matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The mesh.
    pub mesh: BenchMesh,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Shading model.
    pub model: ShadingModel,
    /// Samples per pixel.
    pub samples: u32,
}

impl Config {
    /// The render settings of this configuration.
    pub fn settings(&self) -> RenderSettings {
        RenderSettings {
            width: self.width,
            height: self.height,
            samples: self.samples,
            srgb: false,
            shading: self.model,
            overlay: Default::default(),
        }
    }
}

/// The stage times of one frame, in table order (see [`frame_stages`]).
pub type FrameTimes = Vec<StageTime>;

/// What measuring one configuration gave.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// It ran: the first frame and the per-stage medians of the others.
    Measured {
        /// The first frame's stages (pipelines and shader compilation in it).
        first: FrameTimes,
        /// Each stage's median over the repeated frames.
        medians: FrameTimes,
    },
    /// The device refused it (size, samples, memory); not an error.
    Skipped(String),
    /// Something else went wrong; the run goes on but fails at the end.
    Failed(String),
}

/// One configuration and what measuring it gave.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigResult {
    /// The configuration.
    pub config: Config,
    /// Its mesh's triangle count.
    pub triangles: u64,
    /// The measurements, or why there are none.
    pub outcome: Outcome,
}

/// Instance and device creation of the run's first context.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SetUp {
    /// Creating the instance (loader, layers, driver discovery).
    pub instance: Duration,
    /// Choosing and creating the device.
    pub device: Duration,
}

/// Everything the matrix measured.
#[derive(Debug)]
pub struct MatrixReport {
    /// The device's name.
    pub device: String,
    /// Set-up of the first context (a cold start of this process).
    pub set_up: SetUp,
    /// Repeated frames per configuration.
    pub frames: u32,
    /// Whether the validation layer was on (timings then mean little).
    pub validation: bool,
    /// One entry per configuration, in plan order.
    pub results: Vec<ConfigResult>,
    /// The validation counts of every context, kept past their destruction.
    pub validation_counts: Vec<Arc<ValidationCounts>>,
}

impl MatrixReport {
    /// Whether any configuration failed (skips do not count).
    pub fn any_failed(&self) -> bool {
        self.results
            .iter()
            .any(|r| matches!(r.outcome, Outcome::Failed(_)))
    }

    /// Validation errors and warnings over all contexts.
    pub fn validation_messages(&self) -> (u32, u32) {
        self.validation_counts
            .iter()
            .fold((0, 0), |(e, w), c| (e + c.errors(), w + c.warnings()))
    }
}

/// What [`run_matrix`] tells its caller as it goes.
pub enum Progress<'a> {
    /// The device is open: its name, before the first configuration.
    Device(&'a str),
    /// Configuration `index` of `total` starts.
    Start {
        /// Its position, from 0.
        index: usize,
        /// How many there are.
        total: usize,
        /// The configuration.
        config: &'a Config,
    },
    /// Configuration `index` of `total` is done.
    Done {
        /// Its position, from 0.
        index: usize,
        /// How many there are.
        total: usize,
        /// What it gave.
        result: &'a ConfigResult,
    },
}

/// Runs every configuration of `plan` on the device `options` chooses.
///
/// Each configuration gets its own context and renderer, so that its first
/// frame pays for pipeline creation as a fresh process would, and nothing
/// one configuration caches helps the next. The set-up reported is the
/// first context's (the cold one). Meshes are built once each, outside
/// the timings.
pub fn run_matrix(
    plan: &Plan,
    options: &ContextOptions,
    mut progress: impl FnMut(Progress<'_>),
) -> Result<MatrixReport, BenchError> {
    plan.check()?;
    let configs = plan.configurations();
    let total = configs.len();
    let context = Context::new(options).map_err(BenchError::Device)?;
    let device = context.device_name().to_string();
    let set_up = SetUp {
        instance: context.instance_time,
        device: context.device_time,
    };
    let mut first_context = Some(context);
    progress(Progress::Device(&device));
    let mut report = MatrixReport {
        device,
        set_up,
        frames: plan.frames,
        validation: options.validation,
        results: Vec::with_capacity(total),
        validation_counts: Vec::new(),
    };
    let mut scene = Scene::default_scene();
    let mut built: Option<(MeshSpec, Arc<Mesh>)> = None;
    for (index, config) in configs.iter().enumerate() {
        progress(Progress::Start {
            index,
            total,
            config,
        });
        let mesh = match &built {
            Some((spec, mesh)) if *spec == config.mesh.spec => Arc::clone(mesh),
            _ => {
                // Free the previous mesh before building the next.
                drop(built.take());
                let mesh =
                    Arc::new(
                        config
                            .mesh
                            .spec
                            .build()
                            .map_err(|source| BenchError::Mesh {
                                label: config.mesh.label.clone(),
                                source,
                            })?,
                    );
                built = Some((config.mesh.spec.clone(), Arc::clone(&mesh)));
                mesh
            }
        };
        let triangles = mesh.triangle_count() as u64;
        for object in &mut scene.objects {
            object.mesh = Arc::clone(&mesh);
        }
        let context = match first_context.take() {
            Some(context) => Ok(context),
            None => Context::new(options),
        };
        let outcome = match context {
            Ok(context) => {
                report.validation_counts.push(context.validation_counts());
                measure_config(context, &scene, &config.settings(), plan.frames)
            }
            Err(e) => Outcome::Failed(format!("cannot open the device: {e}")),
        };
        report.results.push(ConfigResult {
            config: config.clone(),
            triangles,
            outcome,
        });
        progress(Progress::Done {
            index,
            total,
            result: &report.results[index],
        });
    }
    Ok(report)
}

/// A fresh renderer on `context`, one first frame, then `frames` more.
fn measure_config(
    context: Context,
    scene: &Scene,
    settings: &RenderSettings,
    frames: u32,
) -> Outcome {
    let mut renderer = match Renderer::new(context) {
        Ok(r) => r,
        Err(e) => return classify(e),
    };
    if let Err(e) = renderer.check_settings(settings) {
        return classify(e);
    }
    let mut frame = || -> Result<FrameTimes, FrameError> {
        let start = Instant::now();
        let (image, timings): (_, Timings) = renderer.render(scene, settings)?;
        let encode_start = Instant::now();
        let png = crate::output::encode_png(&image)?;
        let encode = encode_start.elapsed();
        drop(png);
        Ok(frame_stages(&timings, encode, start.elapsed()))
    };
    let first = match frame() {
        Ok(f) => f,
        Err(e) => return e.into_outcome(),
    };
    let mut samples = Vec::with_capacity(frames as usize);
    for _ in 0..frames {
        match frame() {
            Ok(f) => samples.push(f),
            Err(e) => return e.into_outcome(),
        }
    }
    let medians = stats::stage_medians(&samples).unwrap_or_else(|| first.clone());
    Outcome::Measured { first, medians }
}

/// A frame's failure: the render's or the encoder's.
#[derive(Debug, thiserror::Error)]
enum FrameError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("PNG encoding failed: {0}")]
    Encode(#[from] image::ImageError),
}

impl FrameError {
    fn into_outcome(self) -> Outcome {
        match self {
            FrameError::Gpu(e) => classify(e),
            e @ FrameError::Encode(_) => Outcome::Failed(e.to_string()),
        }
    }
}

/// A device's refusal (size, samples, memory) skips a configuration;
/// anything else fails it.
fn classify(error: GpuError) -> Outcome {
    match error {
        GpuError::Unsupported(_) | GpuError::InvalidSize { .. } | GpuError::OutOfMemory { .. } => {
            Outcome::Skipped(error.to_string())
        }
        other => Outcome::Failed(other.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_meshes_have_the_triangle_counts_they_are_named_for() {
        let counts: Vec<u64> = NAMED_MESHES
            .iter()
            .map(|(_, _, spec)| spec.triangle_count().unwrap())
            .collect();
        assert_eq!(counts, [2_048, 100_352, 1_000_000]);
        for (_, label, spec) in &NAMED_MESHES {
            assert_eq!(&label.parse::<MeshSpec>().unwrap(), spec, "{label}");
        }
    }

    #[test]
    fn meshes_parse_by_name_label_or_spec() {
        assert_eq!(BenchMesh::parse("2K").unwrap().label, "uv-sphere:32x33");
        assert_eq!(
            BenchMesh::parse("uv-sphere:224x225").unwrap().spec,
            NAMED_MESHES[1].2
        );
        let custom = BenchMesh::parse(" cube ").unwrap();
        assert_eq!(
            (custom.label.as_str(), custom.spec),
            ("cube", MeshSpec::Cube)
        );
        let error = BenchMesh::parse("3k").unwrap_err();
        assert!(error.contains("2k, 100k, 1m"), "{error}");
        let error = BenchMesh::parse("uv-sphere:65536x65536").unwrap_err();
        assert!(error.contains("uv-sphere:65536x65536"), "{error}");
    }

    #[test]
    fn configurations_run_mesh_outermost() {
        let plan = Plan::quick();
        let configs = plan.configurations();
        assert_eq!(configs.len(), 2 * 2 * 2);
        assert!(configs[..4].iter().all(|c| c.mesh == plan.meshes[0]));
        assert_eq!(
            (configs[1].model, configs[2].width),
            (ShadingModel::Phong, 1024)
        );
        assert_eq!(Plan::full().configurations().len(), 3 * 3 * 3 * 2);
    }

    #[test]
    fn an_empty_axis_is_an_error() {
        let plan = Plan {
            models: Vec::new(),
            ..Plan::quick()
        };
        let error = plan.check().unwrap_err().to_string();
        assert!(error.contains("model list"), "{error}");
    }

    #[test]
    fn refusals_skip_and_other_errors_fail() {
        let refused = classify(GpuError::Unsupported("no".into()));
        assert!(matches!(refused, Outcome::Skipped(_)));
        let stuck = classify(GpuError::Timeout { seconds: 1 });
        assert!(matches!(stuck, Outcome::Failed(_)));
    }
}
