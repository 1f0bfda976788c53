//! The render side: the list of jobs waiting for the one renderer (a
//! newer frame of a page replaces its older one still waiting) and the
//! render thread that takes them and builds each answer.

use std::collections::VecDeque;
use std::sync::{mpsc, Condvar, Mutex};
use std::time::Instant;

use super::cache::{MeshCache, PanelCache};
use super::light::{highlight_row, reflection_row, scene_radius, surface_varies, LightMarkerJson};
use super::view::{MeshChoice, View};
use super::wire::{
    png_rgb, png_rgba, FrameImage, FrameJson, FramePanelJson, ImageRef, PanelJson, ProfileJson,
    RenderTiming, SaveJson, SavedPair, PIXEL_BLOCK_START,
};
use crate::compare::profile::{Profile, ProfileLine};
use crate::compare::run::{
    background_rgba8, compare, render_contenders_timed, Closeup, CompareOptions, Contender,
};
use crate::compare::RgbaImage;
use crate::gpu::{Overlay, Renderer};
use crate::imaging::composite::with_colour_bar;
use crate::imaging::difference::{difference_map, DiffScale};
use crate::imaging::metrics::{measure, Mask};
use crate::scene::Scene;

pub(super) struct Shared {
    pub(super) jobs: Mutex<VecDeque<Job>>,
    pub(super) ready: Condvar,
    /// The view a query starts from (on the scene's own meshes when serve
    /// was given a file).
    pub(super) initial: View,
    /// The page, telling its script that starting view.
    pub(super) index_html: String,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum JobKind {
    Frame,
    Save,
}

pub(super) struct Job {
    pub(super) kind: JobKind,
    /// A frame's images as raw pixels in a binary answer (`/frame.raw`)
    /// rather than PNGs in JSON (`/frame`).
    pub(super) raw: bool,
    pub(super) client: Option<String>,
    pub(super) view: View,
    pub(super) reply: mpsc::Sender<Result<Vec<u8>, JobError>>,
}

pub(super) enum JobError {
    Superseded,
    Failed(String),
}

pub(super) fn submit(
    shared: &Shared,
    kind: JobKind,
    raw: bool,
    client: Option<String>,
    view: View,
) -> Result<Vec<u8>, JobError> {
    let (reply, answer) = mpsc::channel();
    let job = Job {
        kind,
        raw,
        client,
        view,
        reply,
    };
    {
        let mut jobs = shared
            .jobs
            .lock()
            .map_err(|_| JobError::Failed("the renderer stopped".into()))?;
        let same_page = jobs.iter_mut().find(|j| {
            j.kind == JobKind::Frame
                && kind == JobKind::Frame
                && j.client.is_some()
                && j.client == job.client
        });
        match same_page {
            Some(waiting) => {
                let old = std::mem::replace(waiting, job);
                let _ = old.reply.send(Err(JobError::Superseded));
            }
            None => jobs.push_back(job),
        }
    }
    shared.ready.notify_one();
    answer
        .recv()
        .unwrap_or_else(|_| Err(JobError::Failed("the renderer stopped".into())))
}

pub(super) fn render_loop(
    mut renderer: Renderer,
    shared: &Shared,
    base: &Scene,
    scene_file: Option<&str>,
) {
    let mut meshes = MeshCache(Vec::new());
    let mut panels = PanelCache::default();
    let mut radii = Radii(Vec::new());
    loop {
        let job = {
            let Ok(mut jobs) = shared.jobs.lock() else {
                return;
            };
            loop {
                if let Some(job) = jobs.pop_front() {
                    break job;
                }
                jobs = match shared.ready.wait(jobs) {
                    Ok(j) => j,
                    Err(_) => return,
                };
            }
        };
        let result = run_job(
            &mut renderer,
            &mut meshes,
            &mut panels,
            &mut radii,
            base,
            scene_file,
            &job,
        );
        let _ = job.reply.send(result.map_err(JobError::Failed));
    }
}

/// The bounding radius of each mesh choice seen (the light marker's
/// sphere), so that a big model's vertices are walked once, not per frame.
pub(super) struct Radii(Vec<(MeshChoice, f32)>);

impl Radii {
    fn of(&mut self, choice: MeshChoice, scene: &Scene) -> f32 {
        if let Some((_, r)) = self.0.iter().find(|(c, _)| *c == choice) {
            return *r;
        }
        let r = scene_radius(scene);
        if self.0.len() >= 8 {
            self.0.remove(0);
        }
        self.0.push((choice, r));
        r
    }
}

/// The panel the profile's row is looked for in when the view leaves the
/// row open: Phong's (its highlight is the one per-pixel lighting draws),
/// else the pair's reference.
fn highlight_panel(view: &View) -> usize {
    view.models
        .iter()
        .position(|&m| m == crate::shading::ShadingModel::Phong)
        .or_else(|| view.models.iter().position(|&m| m == view.pair.1))
        .unwrap_or(0)
}

/// The profile's row: the view's, or the highlight's: the brightest
/// pixels of `image`, or, where a texture or vertex colours make the
/// surface's own brightness vary, the projected reflection point.
fn resolve_row(view: &View, scene: &Scene, image: &RgbaImage, background: [u8; 4]) -> u32 {
    view.row
        .or_else(|| {
            if surface_varies(scene) {
                reflection_row(scene, view.light_kind(), view.size)
            } else {
                highlight_row(image, background)
            }
        })
        .unwrap_or(view.size / 2)
}

/// Milliseconds from `from` to `to`.
pub(super) fn ms(from: Instant, to: Instant) -> f64 {
    to.duration_since(from).as_secs_f64() * 1e3
}

pub(super) fn run_job(
    renderer: &mut Renderer,
    meshes: &mut MeshCache,
    panels_cache: &mut PanelCache,
    radii: &mut Radii,
    base: &Scene,
    scene_file: Option<&str>,
    job: &Job,
) -> Result<Vec<u8>, String> {
    let start = Instant::now();
    // A preview renders a smaller view; the command shown is the full
    // frame's, which the drag ends on.
    let full = &job.view;
    let previewed = (job.kind == JobKind::Frame && full.preview).then(|| full.preview_view());
    let view = previewed.as_ref().unwrap_or(full);
    let mesh = meshes.get(view.mesh, view)?;
    let scene = view.scene(base, mesh);
    scene.validate().map_err(|e| e.to_string())?;
    let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangle_count()).sum();
    let background = background_rgba8(scene.background, false);
    let contenders = |overlay: Overlay| -> Vec<Contender> {
        view.models
            .iter()
            .map(|&m| Contender::model(view.settings(m, overlay)))
            .collect()
    };
    let reference = view
        .models
        .iter()
        .position(|&m| m == view.pair.1)
        .ok_or("the pair's reference is not among the models")?;
    match job.kind {
        JobKind::Save => {
            // Exactly what `shadelab compare` computes, with its defaults.
            let options = CompareOptions {
                reference,
                mask_background: true,
                background,
                diff_scale: DiffScale::Log,
                closeup: Closeup::None,
                zoom: 4,
                // Views are at most 1024 pixels square: FLIP always.
                flip: true,
            };
            let result = compare(renderer, &scene, contenders(view.overlay), &options)
                .map_err(|e| e.to_string())?;
            let shown = result
                .renders
                .get(highlight_panel(view))
                .ok_or("no render to find the highlight in")?;
            let command = view.command(
                scene_file,
                resolve_row(view, &scene, &shown.image, background),
            );
            let renders = (0..result.renders.len())
                .map(|i| {
                    Ok(PanelJson {
                        model: view.models[i].name(),
                        png: png_rgba(result.shown(i))?,
                    })
                })
                .collect::<Result<Vec<_>, String>>()?;
            let pairs = result
                .pairs
                .iter()
                .map(|p| {
                    Ok(SavedPair {
                        test: result.test_name(p).to_string(),
                        reference: result.reference_name().to_string(),
                        metrics: p.metrics.clone(),
                        flip: p.flip_stats.ok_or("FLIP was not computed")?,
                        difference_png: png_rgb(&p.difference_map)?,
                        flip_png: png_rgb(p.flip_map.as_ref().ok_or("FLIP was not computed")?)?,
                    })
                })
                .collect::<Result<Vec<_>, String>>()?;
            let json = SaveJson {
                command,
                renders,
                side_by_side_png: png_rgb(&result.side_by_side)?,
                pairs,
            };
            serde_json::to_vec(&json).map_err(|e| e.to_string())
        }
        JobKind::Frame => {
            let mut jobs = contenders(Overlay::NONE);
            let count = jobs.len();
            if !view.overlay.is_none() {
                jobs.extend(contenders(view.overlay));
            }
            let jobs = panels_cache.reuse(view, jobs);
            let prepared = Instant::now();
            let (rendered, timings) =
                render_contenders_timed(renderer, &scene, jobs).map_err(|e| e.to_string())?;
            let rendered_at = Instant::now();
            panels_cache.keep(view, &rendered);
            let test = view
                .models
                .iter()
                .position(|&m| m == view.pair.0)
                .ok_or("the pair's test is not among the models")?;
            let (a, b) = (&rendered[test].image, &rendered[reference].image);
            // As compare measures: background left out, log-scale map.
            let mask = Mask::without_background(a, b, background);
            let metrics = measure(a, b, &mask);
            let map = difference_map(a, b, &mask, DiffScale::Log);
            let map =
                with_colour_bar(&map, &DiffScale::Log.colour_bar()).map_err(|e| e.to_string())?;
            let row = resolve_row(
                view,
                &scene,
                &rendered[highlight_panel(view)].image,
                background,
            );
            // The full frame's row: a preview's scaled back up.
            let full_row = full.row.unwrap_or_else(|| {
                (u64::from(row) * u64::from(full.size) / u64::from(view.size)) as u32
            });
            let command = full.command(scene_file, full_row);
            let plain: Vec<(&str, &RgbaImage)> = view
                .models
                .iter()
                .zip(&rendered[..count])
                .map(|(m, r)| (m.name(), &r.image))
                .collect();
            let profile = Profile::measure(ProfileLine::Row(row), &plain, background, Some(&scene))
                .map_err(|e| e.to_string())?;
            let measured = Instant::now();
            let shown = if rendered.len() > count {
                &rendered[count..]
            } else {
                &rendered[..]
            };
            // The binary frame is built in place: a u32 (little-endian) for
            // the pixel block's length, the block, then the JSON; the
            // pixels are copied once, straight from the renders.
            let mut pixels = Vec::new();
            if job.raw {
                let (w, h) = (view.size as usize, view.size as usize);
                pixels.reserve(PIXEL_BLOCK_START + 4 * w * h * (shown.len() + 2));
                pixels.resize(PIXEL_BLOCK_START, 0);
            }
            let mut panels = Vec::with_capacity(shown.len());
            for (r, m) in shown.iter().zip(&view.models) {
                panels.push(FramePanelJson {
                    model: m.name(),
                    image: FrameImage::new(job.raw, &mut pixels, ImageRef::Rgba(&r.image))?,
                });
            }
            let difference = FrameImage::new(job.raw, &mut pixels, ImageRef::Rgb(&map))?;
            let json = FrameJson {
                panels,
                test: view.pair.0.name(),
                reference: view.pair.1.name(),
                difference: difference.into(),
                metrics,
                profile: ProfileJson::new(row, &profile),
                light: LightMarkerJson::new(&scene, radii.of(view.mesh, &scene)),
                preview: full.preview,
                triangles,
                prepare_ms: ms(start, prepared),
                render_ms: ms(prepared, rendered_at),
                measure_ms: ms(rendered_at, measured),
                encode_ms: ms(measured, Instant::now()),
                renders: timings
                    .iter()
                    .map(|t| RenderTiming {
                        draw_ms: t.draw.as_secs_f64() * 1e3,
                        readback_ms: t.readback.as_secs_f64() * 1e3,
                        device_draw_ms: t.gpu_draw.map(|d| d.as_secs_f64() * 1e3),
                    })
                    .collect(),
                total_ms: ms(start, Instant::now()),
                command,
            };
            if !job.raw {
                return serde_json::to_vec(&json).map_err(|e| e.to_string());
            }
            let length = u32::try_from(pixels.len() - PIXEL_BLOCK_START)
                .map_err(|_| "the frame's pixels are too many")?;
            pixels[..PIXEL_BLOCK_START].copy_from_slice(&length.to_le_bytes());
            serde_json::to_writer(&mut pixels, &json).map_err(|e| e.to_string())?;
            Ok(pixels)
        }
    }
}
