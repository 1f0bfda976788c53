//! `bench --big-mesh`: the options for drawing the 1,000,000-triangle
//! sphere faster than one lavapipe thread's vertex stage allows, measured
//! side by side in one process, frame by frame alternating: the mesh as
//! built, the mesh reordered for the vertex cache (src/scene/vertex_cache.rs),
//! and the triangles split over two devices (sort-last,
//! `Renderer::render_sort_last`). Each row also says whether its image is
//! the as-built one-device image, bit for bit.

use std::sync::Arc;
use std::time::{Duration, Instant};

use super::stats::median;
use crate::gpu::{Context, ContextOptions, GpuError, RenderSettings, RenderedImage, Renderer};
use crate::scene::vertex_cache::{direct_mapped_misses, reordered};
use crate::scene::{Mesh, MeshSpec, Scene};
use crate::shading::ShadingModel;

/// Tipsify's cache size for the reorder: large enough for wide fans, so
/// that each of llvmpipe's segments of about 340 triangles covers a
/// compact patch (docs/performance.md).
pub const TIPSIFY_CACHE: usize = 64;

/// One frame's draw, whole render call and process CPU time.
type Sample = (Duration, Duration, Option<Duration>);

/// One way of drawing, measured.
#[derive(Clone, Debug)]
pub struct BigMeshRow {
    /// Shading model.
    pub model: ShadingModel,
    /// What is drawn how.
    pub option: &'static str,
    /// Vertex shader runs llvmpipe's cache model predicts.
    pub shaded_vertices: usize,
    /// Median of the frames' draw (recording to fence, wall).
    pub draw: Option<Duration>,
    /// Median of the frames' whole render call (upload, draw, readback,
    /// compositing), wall.
    pub frame: Option<Duration>,
    /// Median CPU time of the process during the frame (all threads).
    pub cpu: Option<Duration>,
    /// Whether the image is the as-built one-device image, bit for bit.
    pub identical: bool,
}

/// The process's CPU time so far (all threads), where the system says.
fn process_cpu() -> Option<Duration> {
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
    // SAFETY: getrusage writes a whole rusage into the pointer it is given;
    // it is read only when the call succeeded.
    let usage = unsafe {
        if libc::getrusage(libc::RUSAGE_SELF, usage.as_mut_ptr()) != 0 {
            return None;
        }
        usage.assume_init()
    };
    let time = |t: libc::timeval| {
        Duration::from_secs(t.tv_sec.max(0) as u64) + Duration::from_micros(t.tv_usec.max(0) as u64)
    };
    Some(time(usage.ru_utime) + time(usage.ru_stime))
}

/// Measures the three options on `uv-sphere:1000x501` at 1024x1024 under
/// gouraud and phong, `frames` frames each after one uncounted frame,
/// the options alternating frame by frame. Returns the rows and the time
/// the reorder took.
pub fn run(options: &ContextOptions, frames: u32) -> Result<(Vec<BigMeshRow>, Duration), GpuError> {
    let built = MeshSpec::UvSphere {
        slices: 1000,
        stacks: 501,
    }
    .build()
    .map_err(|e| GpuError::Unsupported(e.to_string()))?;
    let start = Instant::now();
    let tipsified = reordered(&built, TIPSIFY_CACHE);
    let reorder_time = start.elapsed();
    let misses = |m: &Mesh| direct_mapped_misses(&m.indices, 256, 1024);
    let (built_misses, tipsified_misses) = (misses(&built), misses(&tipsified));
    let scene_of = |mesh: Mesh| {
        let mut scene = Scene::default_scene();
        let mesh = Arc::new(mesh);
        for object in &mut scene.objects {
            object.mesh = Arc::clone(&mesh);
        }
        scene
    };
    let (as_built, reordered_scene) = (scene_of(built), scene_of(tipsified));
    let mut renderer = Renderer::new(Context::new(options)?)?;
    let two_devices = renderer.add_sort_last_helper()?;
    let mut rows = Vec::new();
    for model in [ShadingModel::Gouraud, ShadingModel::Phong] {
        let settings = RenderSettings {
            width: 1024,
            height: 1024,
            shading: model,
            ..RenderSettings::default()
        };
        let mut options: Vec<(&'static str, &Scene, bool, usize)> = vec![
            ("as built, one device", &as_built, false, built_misses),
            (
                "Tipsify order, one device",
                &reordered_scene,
                false,
                tipsified_misses,
            ),
        ];
        if two_devices {
            options.push((
                "as built, two devices (sort-last)",
                &as_built,
                true,
                built_misses,
            ));
        }
        let mut samples: Vec<Vec<Sample>> = vec![Vec::new(); options.len()];
        let mut images: Vec<Option<RenderedImage>> = vec![None; options.len()];
        for frame in 0..=frames {
            for (i, &(_, scene, split, _)) in options.iter().enumerate() {
                let cpu = process_cpu();
                let start = Instant::now();
                // A copy of the scene each time: render_sort_last takes it by
                // value, and an upload is part of every option's frame.
                let (image, timings) = if split {
                    renderer.render_sort_last(scene.clone(), &settings)?
                } else {
                    renderer.render(scene.clone(), &settings)?
                };
                let wall = start.elapsed();
                let cpu = process_cpu().zip(cpu).map(|(a, b)| a.saturating_sub(b));
                if frame > 0 {
                    samples[i].push((timings.draw, wall, cpu));
                }
                images[i] = Some(image);
            }
        }
        let reference = images[0].as_ref().map(|i| &i.pixels);
        for (i, &(option, _, _, shaded_vertices)) in options.iter().enumerate() {
            let pick = |f: fn(&Sample) -> Option<Duration>| {
                median(&samples[i].iter().map(f).collect::<Vec<_>>())
            };
            rows.push(BigMeshRow {
                model,
                option,
                shaded_vertices,
                draw: pick(|s| Some(s.0)),
                frame: pick(|s| Some(s.1)),
                cpu: pick(|s| s.2),
                identical: images[i].as_ref().map(|i| &i.pixels) == reference,
            });
        }
    }
    Ok((rows, reorder_time))
}

/// The rows as a text table.
pub fn table(rows: &[BigMeshRow], reorder: Duration) -> String {
    let ms =
        |d: Option<Duration>| d.map_or("-".into(), |d| format!("{:.1}", d.as_secs_f64() * 1e3));
    let mut out = format!(
        "1,000,000-triangle UV sphere at 1024x1024; medians; the reorder took {:.1} ms\n\n",
        reorder.as_secs_f64() * 1e3
    );
    out.push_str(&format!(
        "{:<8} {:<34} {:>15} {:>9} {:>9} {:>9} {:>10}\n",
        "model", "option", "shaded vertices", "draw ms", "frame ms", "cpu ms", "identical"
    ));
    for r in rows {
        out.push_str(&format!(
            "{:<8} {:<34} {:>15} {:>9} {:>9} {:>9} {:>10}\n",
            r.model.to_string(),
            r.option,
            r.shaded_vertices,
            ms(r.draw),
            ms(r.frame),
            ms(r.cpu),
            if r.identical { "yes" } else { "NO" }
        ));
    }
    out
}
