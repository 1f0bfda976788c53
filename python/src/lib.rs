//! `shadelab._native`: the thin layer between Python and the shadelab
//! library. The Python package (`python/shadelab/`) turns keyword options
//! into the command line's flags and pixels into numpy arrays; this module
//! parses the flags with the command line's own definitions, renders
//! through the library with the GIL released, and raises errors as the
//! exceptions of `shadelab/_errors.py`. See docs/python.md.

use std::sync::{Arc, Mutex};

use anyhow::{anyhow, bail, Result};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use errors::IntoPy as _;
use frames::{FrameStream, SharedRenderer, Stream};
use options::{Model, Prepared};
use pixels::Pixels;
use shadelab::animation::Motion;
use shadelab::compare::run::{background_rgba8, flip_by_default};
use shadelab::imaging::difference::DiffScale;
use shadelab::imaging::RgbImage;
use shadelab::opengl::GlModel;
use shadelab::{
    CompareOptions, Contender, Encoding, Image, RenderSettings, Renderer, ShadingModel,
};

/// The command line's flag definitions and their parsers, compiled into
/// this crate from the binary's own sources so that `render(**options)`
/// takes exactly the flags `shadelab render` takes, with the same
/// defaults, checks and messages. Only the flag modules are included.
#[allow(dead_code, unused_imports, unused_macros)]
#[path = "../../src/cli"]
mod cli {
    pub mod exit;
    pub mod scene_args;
    pub mod spec;
}
mod errors;
mod frames;
mod options;
mod pixels;
mod scene;

/// An RGBA image for Python, lent to numpy without a copy.
fn rgba(image: Image) -> PyResult<Pixels> {
    Pixels::new(image.width, image.height, 4, image.pixels)
}

/// An RGB image (difference maps, composites) for Python.
fn rgb(image: RgbImage) -> PyResult<Pixels> {
    let (width, height) = image.dimensions();
    Pixels::new(width, height, 3, image.into_raw())
}

/// The objects of a scene built in Python (`Scene._native_objects()`), or
/// `None` for a file or the built-in scene.
type PyObjects<'py> = Option<Vec<Bound<'py, PyDict>>>;

/// The objects of a scene built in Python, as the library's scene.
fn python_scene(objects: PyObjects<'_>) -> PyResult<Option<Vec<scene::ObjectSpec>>> {
    objects
        .map(|list| list.iter().map(scene::ObjectSpec::from_dict).collect())
        .transpose()
}

/// Parses the flags and builds the scene (no device needed).
fn prepared(objects: Option<Vec<scene::ObjectSpec>>, argv: &[String]) -> Result<Prepared> {
    let parsed = options::parse(argv)?;
    let base = objects.map(scene::build).transpose()?;
    options::prepare(&parsed, base)
}

/// The shading model whose OpenGL counterpart `gl_model` is.
fn counterpart(gl_model: GlModel) -> ShadingModel {
    ShadingModel::ALL
        .into_iter()
        .chain([ShadingModel::GlFlat])
        .find(|&m| GlModel::counterpart(m) == Some(gl_model))
        .unwrap_or(ShadingModel::Gouraud)
}

/// OpenGL's image of a prepared scene, with a context made on this thread
/// for it (a GL context belongs to the thread that made it).
fn opengl_image(prepared: &Prepared, gl_model: GlModel) -> Result<Image> {
    let settings = RenderSettings {
        shading: counterpart(gl_model),
        ..prepared.settings
    };
    Ok(shadelab::opengl_reference(&prepared.scene, &settings)?)
}

/// One Vulkan device with its pipelines and uploaded meshes, for many
/// renders. Used from Python as `shadelab.Renderer`.
#[pyclass(module = "shadelab._native", name = "Renderer")]
struct NativeRenderer {
    /// `None` once closed. The lock is taken with the GIL released, so a
    /// second Python thread using the same renderer waits for the first;
    /// a frame iterator's thread holds it for the whole sequence.
    renderer: SharedRenderer,
    /// The frame iterator started last, while it may still be rendering.
    stream: Mutex<Option<Arc<Stream>>>,
    device_name: String,
}

impl NativeRenderer {
    /// Refuses to wait for a frame iterator's thread: the caller may be the
    /// very code that consumes the iterator, and the thread waits for it.
    fn check_not_streaming(&self) -> Result<()> {
        let stream = self
            .stream
            .lock()
            .map_err(|_| anyhow!("the renderer was poisoned by an earlier failure"))?;
        if stream.as_ref().is_some_and(|s| s.running()) {
            bail!(
                "this renderer is rendering the frames of an iterator: take them all, or call \
                 the iterator's close(), before using the renderer again (or use a second \
                 Renderer)"
            );
        }
        Ok(())
    }

    fn with<T>(&self, f: impl FnOnce(&mut Renderer) -> Result<T>) -> Result<T> {
        self.check_not_streaming()?;
        let mut guard = self
            .renderer
            .lock()
            .map_err(|_| anyhow!("the renderer was poisoned by an earlier failure"))?;
        match guard.as_mut() {
            Some(renderer) => f(renderer),
            None => bail!("the renderer is closed"),
        }
    }

    /// Starts a frame iterator: `render` runs on its thread with the
    /// renderer.
    fn stream<F>(&self, count: usize, render: F) -> Result<FrameStream>
    where
        F: FnOnce(
                &mut Renderer,
                &mut dyn FnMut(Image) -> Result<(), shadelab::Error>,
            ) -> Result<(), shadelab::Error>
            + Send
            + 'static,
    {
        let mut current = self
            .stream
            .lock()
            .map_err(|_| anyhow!("the renderer was poisoned by an earlier failure"))?;
        if current.as_ref().is_some_and(|s| s.running()) {
            bail!(
                "this renderer is already rendering the frames of an iterator: take them all, \
                 or call its close(), first (or use a second Renderer)"
            );
        }
        let stream = Stream::start(Arc::clone(&self.renderer), count, render)?;
        *current = Some(Arc::clone(&stream));
        Ok(FrameStream::new(stream))
    }

    /// Renders a prepared scene: shadelab's models on this device, OpenGL's
    /// through EGL.
    fn image(&self, prepared: Prepared) -> Result<Image> {
        match prepared.model {
            Model::Shadelab(_) => self.with(|r| Ok(r.render(&prepared.scene, &prepared.settings)?)),
            Model::OpenGl(gl_model) => opengl_image(&prepared, gl_model),
        }
    }
}

#[pymethods]
impl NativeRenderer {
    #[new]
    #[pyo3(signature = (device=None, validation=None))]
    fn new(py: Python<'_>, device: Option<String>, validation: Option<bool>) -> PyResult<Self> {
        py.detach(|| -> Result<Self> {
            let options = options::DeviceOptions::resolve(device, validation)?;
            let renderer = Renderer::with_options(&options)?;
            Ok(NativeRenderer {
                device_name: renderer.device_name().to_string(),
                renderer: Arc::new(Mutex::new(Some(renderer))),
                stream: Mutex::new(None),
            })
        })
        .py_err(py)
    }

    /// The Vulkan device's name.
    #[getter]
    fn device_name(&self) -> String {
        self.device_name.clone()
    }

    /// Renders one image: the pixels and the warnings of loading.
    #[pyo3(signature = (objects, argv))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        objects: PyObjects<'py>,
        argv: Vec<String>,
    ) -> PyResult<(Pixels, Vec<String>)> {
        let objects = python_scene(objects)?;
        let (image, warnings) = py
            .detach(|| -> Result<_> {
                let prepared = prepared(objects, &argv)?;
                let warnings = prepared.warnings.clone();
                Ok((self.image(prepared)?, warnings))
            })
            .py_err(py)?;
        Ok((rgba(image)?, warnings))
    }

    /// Renders several scenes in one batch (frames in flight overlap), as
    /// an iterator of their pixels. Every job is prepared (and its errors
    /// raised) before the first frame.
    fn stream_many<'py>(
        &self,
        py: Python<'py>,
        jobs: Vec<(PyObjects<'py>, Vec<String>)>,
    ) -> PyResult<FrameStream> {
        let jobs = jobs
            .into_iter()
            .map(|(objects, argv)| Ok((python_scene(objects)?, argv)))
            .collect::<PyResult<Vec<_>>>()?;
        py.detach(|| -> Result<FrameStream> {
            let prepared = jobs
                .into_iter()
                .map(|(objects, argv)| prepared(objects, &argv))
                .collect::<Result<Vec<_>>>()?;
            if let Some(p) = prepared
                .iter()
                .find(|p| matches!(p.model, Model::OpenGl(_)))
            {
                bail!(
                    "render_many renders shadelab's models; {} is OpenGL's (use render)",
                    p.model.name()
                );
            }
            self.stream(prepared.len(), move |r, hand_over| {
                r.render_many(
                    prepared.into_iter().map(|p| (p.scene, p.settings)),
                    |_, image| hand_over(image),
                )
            })
        })
        .py_err(py)
    }

    /// `count` frames of a turntable (`turntable`) or an orbiting light
    /// (`orbit-light`), as `render --turntable N` / `--orbit-light N` makes
    /// them, in one batch, as an iterator of their pixels. Options and the
    /// sequence are checked before the first frame.
    fn stream_motion<'py>(
        &self,
        py: Python<'py>,
        objects: PyObjects<'py>,
        argv: Vec<String>,
        motion: &str,
        count: usize,
    ) -> PyResult<FrameStream> {
        let objects = python_scene(objects)?;
        py.detach(|| -> Result<FrameStream> {
            let motion = match motion {
                "turntable" => Motion::Turntable,
                "orbit-light" | "orbit_light" => Motion::OrbitLight,
                other => bail!("unknown motion '{other}' (expected turntable or orbit-light)"),
            };
            shadelab::animation::check_frame_count(count)
                .map_err(|e| options::OptionError(format!("frames: {e}")))?;
            let prepared = prepared(objects, &argv)?;
            if let Model::OpenGl(m) = prepared.model {
                bail!(
                    "frame sequences render shadelab's models; {} is OpenGL's",
                    m.name()
                );
            }
            // The sequence's own checks (an axis to turn about), here
            // rather than at the first frame.
            motion.frames(&prepared.scene, count)?;
            self.stream(count, move |r, hand_over| {
                let frames = motion
                    .frames(&prepared.scene, count)
                    .map_err(|e| shadelab::Error::InvalidScene { source: e.into() })?;
                let settings = prepared.settings;
                r.render_many(frames.map(|frame| (frame, settings)), |_, image| {
                    hand_over(image)
                })
            })
        })
        .py_err(py)
    }

    /// `shadelab compare`'s renders, maps and metrics (as its `--json`
    /// writes them), without files.
    // The arguments are the Python method's keywords.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (objects, argv, models, reference, mask_background, diff_scale))]
    fn compare<'py>(
        &self,
        py: Python<'py>,
        objects: PyObjects<'py>,
        argv: Vec<String>,
        models: Vec<String>,
        reference: Option<String>,
        mask_background: bool,
        diff_scale: String,
    ) -> PyResult<Bound<'py, PyDict>> {
        let objects = python_scene(objects)?;
        let comparison = py
            .detach(|| -> Result<_> {
                let models = models
                    .iter()
                    .map(|m| {
                        options::parse_model(m)
                            .map_err(|e| options::OptionError(format!("models: {e}")))
                    })
                    .collect::<Result<Vec<Model>, _>>()?;
                if models.len() < 2 {
                    bail!(options::OptionError(
                        "models: give at least two models to compare (e.g. gouraud,phong)".into()
                    ));
                }
                for (i, m) in models.iter().enumerate() {
                    if models[..i].contains(m) {
                        bail!(options::OptionError(format!("models: {} is given twice", m.name())));
                    }
                }
                let reference = match reference {
                    None => models.len() - 1,
                    Some(name) => {
                        let wanted = options::parse_model(&name)
                            .map_err(|e| options::OptionError(format!("reference: {e}")))?;
                        models.iter().position(|m| *m == wanted).ok_or_else(|| {
                            options::OptionError(format!("reference: {name} is not one of models"))
                        })?
                    }
                };
                let diff_scale: DiffScale = diff_scale
                    .parse()
                    .map_err(|e: String| options::OptionError(format!("diff_scale: {e}")))?;
                let prepared = prepared(objects, &argv)?;
                let base = prepared.settings;
                let mut contenders = Vec::with_capacity(models.len());
                for model in &models {
                    contenders.push(match *model {
                        Model::Shadelab(shading) => Contender::model(RenderSettings { shading, ..base }),
                        Model::OpenGl(gl_model) => {
                            shadelab::opengl::check_scene(&prepared.scene, gl_model)?;
                            if base.samples != 1 || base.srgb {
                                bail!("OpenGL models render with one sample per pixel and no sRGB encoding; drop --samples and --srgb");
                            }
                            Contender::Image {
                                name: gl_model.name().to_string(),
                                image: opengl_image(&prepared, gl_model)?.into_rgba_image(),
                            }
                        }
                    });
                }
                let options = CompareOptions {
                    reference,
                    mask_background,
                    diff_scale,
                    // FLIP up to 4096x4096, as `compare` computes it.
                    flip: flip_by_default(base.width, base.height),
                    ..CompareOptions::for_scene(&prepared.scene, base.srgb)
                };
                let scene = &prepared.scene;
                let comparison = self.with(|r| Ok(r.compare_with(scene, contenders, &options)?))?;
                let metrics = comparison
                    .pairs
                    .iter()
                    .map(|p| {
                        Ok((
                            serde_json::to_string(&p.metrics)?,
                            serde_json::to_string(&p.flip_stats)?,
                        ))
                    })
                    .collect::<Result<Vec<_>>>()?;
                Ok((comparison, metrics))
            })
            .py_err(py)?;
        let (comparison, metrics) = comparison;
        let result = PyDict::new(py);
        let renders = comparison
            .renders
            .into_iter()
            .map(|r| {
                let (w, h) = r.image.dimensions();
                Ok((r.name, Pixels::new(w, h, 4, r.image.into_raw())?))
            })
            .collect::<PyResult<Vec<_>>>()?;
        result.set_item("renders", renders)?;
        result.set_item("reference", comparison.reference)?;
        result.set_item("side_by_side", rgb(comparison.side_by_side)?)?;
        let pairs = comparison
            .pairs
            .into_iter()
            .zip(metrics)
            .map(|(p, (metrics, flip))| {
                let pair = PyDict::new(py);
                pair.set_item("test", p.test)?;
                pair.set_item("metrics", metrics)?;
                pair.set_item("flip", flip)?;
                pair.set_item("difference_map", rgb(p.difference_map)?)?;
                pair.set_item("flip_map", p.flip_map.map(rgb).transpose()?)?;
                Ok(pair)
            })
            .collect::<PyResult<Vec<_>>>()?;
        result.set_item("pairs", pairs)?;
        Ok(result)
    }

    /// The validation layer's (errors, warnings) so far on this device:
    /// zero unless it was made with validation on and found something.
    fn validation_counts(&self, py: Python<'_>) -> PyResult<(u64, u64)> {
        py.detach(|| {
            self.with(|r| {
                let counts = r.engine().context().validation_counts();
                Ok((counts.errors() as u64, counts.warnings() as u64))
            })
        })
        .py_err(py)
    }

    /// Stops a frame iterator still rendering, waits for the device and
    /// destroys it; later calls raise.
    fn close(&self, py: Python<'_>) -> PyResult<()> {
        py.detach(|| {
            let stream = self.stream.lock().ok().and_then(|mut s| s.take());
            if let Some(stream) = stream {
                stream.stop();
            }
            if let Ok(mut guard) = self.renderer.lock() {
                guard.take();
            }
        });
        Ok(())
    }
}

/// The analytic sphere of the scene (the library's `analytic_sphere`: the
/// first object taken as the unit sphere it stands for, ray-cast and lit
/// exactly), with the background colour off the sphere, and the coverage
/// (1 where a pixel centre sees the sphere).
#[pyfunction]
fn analytic_sphere<'py>(
    py: Python<'py>,
    objects: PyObjects<'py>,
    argv: Vec<String>,
) -> PyResult<(Pixels, Bound<'py, PyBytes>)> {
    let objects = python_scene(objects)?;
    let (image, coverage) = py
        .detach(|| -> Result<_> {
            let prepared = prepared(objects, &argv)?;
            let settings = prepared.settings;
            let mut image =
                shadelab::analytic_sphere(&prepared.scene, settings.width, settings.height)?;
            let background = background_rgba8(prepared.scene.background, false);
            // Off the sphere the truth is transparent black (alpha 0; on it
            // alpha is the material's, which validation keeps above 0 or
            // the sphere would be invisible anyway).
            let coverage: Vec<u8> = image
                .pixels
                .chunks_exact(4)
                .map(|p| u8::from(p != [0, 0, 0, 0]))
                .collect();
            for (pixel, covered) in image.pixels.chunks_exact_mut(4).zip(&coverage) {
                if *covered == 0 {
                    pixel.copy_from_slice(&background);
                }
            }
            Ok((image, coverage))
        })
        .py_err(py)?;
    Ok((rgba(image)?, PyBytes::new(py, &coverage)))
}

/// PNG bytes of RGBA8 pixels, encoded as `shadelab render` writes them.
#[pyfunction]
fn encode_png<'py>(
    py: Python<'py>,
    width: u32,
    height: u32,
    pixels: Vec<u8>,
) -> PyResult<Bound<'py, PyBytes>> {
    let expected = width as usize * height as usize * 4;
    if pixels.len() != expected {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{width}x{height} RGBA needs {expected} bytes, got {}",
            pixels.len()
        )));
    }
    let png = py
        .detach(|| -> Result<Vec<u8>> {
            Ok(Image::new(width, height, pixels, Encoding::Linear)?.encode_png()?)
        })
        .py_err(py)?;
    Ok(PyBytes::new(py, &png))
}

/// Checks options without rendering: the image settings they give and the
/// warnings of loading (for tests and for `shadelab.settings`).
#[pyfunction]
fn settings<'py>(
    py: Python<'py>,
    objects: PyObjects<'py>,
    argv: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let objects = python_scene(objects)?;
    let prepared = py.detach(|| prepared(objects, &argv)).py_err(py)?;
    let s = prepared.settings;
    let result = PyDict::new(py);
    result.set_item("size", (s.width, s.height))?;
    result.set_item("samples", s.samples)?;
    result.set_item("srgb", s.srgb)?;
    result.set_item("model", prepared.model.name())?;
    result.set_item("warnings", prepared.warnings)?;
    let triangles: usize = prepared
        .scene
        .objects
        .iter()
        .map(|o| o.mesh.triangle_count())
        .sum();
    result.set_item("triangles", triangles)?;
    Ok(result)
}

#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<NativeRenderer>()?;
    module.add_class::<FrameStream>()?;
    module.add_class::<Pixels>()?;
    module.add_function(wrap_pyfunction!(analytic_sphere, module)?)?;
    module.add_function(wrap_pyfunction!(encode_png, module)?)?;
    module.add_function(wrap_pyfunction!(settings, module)?)?;
    Ok(())
}
