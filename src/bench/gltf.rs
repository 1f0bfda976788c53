//! `shadelab bench --gltf`: real-model inputs, timed by stage. Loading
//! (read, parse, convert to a scene) is timed on its own, in this process
//! and without a device, then the scene is rendered on one renderer and the
//! upload and the draw are reported apart.
//!
//! The million-triangle input is a `.glb` written from the built-in UV
//! sphere ([`sphere_glb`]), kept under `target/` rather than in git.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::gpu::{Context, ContextOptions, GpuError, RenderSettings, Renderer};
use crate::scene::gltf::write::{glb, WrittenMaterial};
use crate::scene::load::{model_scene, LoadOptions};
use crate::scene::MeshSpec;
use crate::shading::ShadingModel;

/// The UV sphere of the million-triangle inputs (and of bench/peers/run.sh):
/// 1000 x 501 gives 1000 x 500 x 2 = 1,000,000 triangles.
pub const SPHERE_1M: MeshSpec = MeshSpec::UvSphere {
    slices: 1000,
    stacks: 501,
};

/// Writes the million-triangle sphere as `uv-sphere-1m.glb` in `dir`
/// (unless a file of that name is there already) and returns its path.
pub fn sphere_glb(dir: &Path) -> std::io::Result<PathBuf> {
    let path = dir.join("uv-sphere-1m.glb");
    if !path.is_file() {
        std::fs::create_dir_all(dir)?;
        let mesh = SPHERE_1M
            .build()
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        crate::output::write_bytes(&path, &glb(&mesh, &WrittenMaterial::default()))
            .map_err(|e| std::io::Error::other(e.to_string()))?;
    }
    Ok(path)
}

/// One input's times, medians over the runs.
#[derive(Clone, Debug)]
pub struct GltfRow {
    /// The file.
    pub path: PathBuf,
    /// Triangles drawn.
    pub triangles: usize,
    /// Reading the file's bytes alone.
    pub read: Duration,
    /// Reading, parsing and converting into a scene, ready to upload.
    pub load: Duration,
    /// The CPU time of that (this thread's time on a CPU, from Linux's
    /// schedstat), which a machine busy with other work does not inflate;
    /// `None` where the kernel does not say.
    pub load_cpu: Option<Duration>,
    /// Mesh preparation and geometry upload (first frame).
    pub upload: Duration,
    /// Texture decode and upload, when the model has textures.
    pub texture_upload: Duration,
    /// The draw, wall clock (median of the frames after the first).
    pub draw: Duration,
}

/// Loads `path` `runs` times, then renders it `runs + 1` times at
/// `settings` on one renderer.
pub fn measure(
    path: &Path,
    runs: u32,
    settings: &RenderSettings,
    context: &ContextOptions,
) -> Result<GltfRow, String> {
    let options = LoadOptions::default();
    let mut reads = Vec::new();
    let mut loads = Vec::new();
    let mut cpus = Vec::new();
    let mut scene = None;
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        reads.push(start.elapsed());
        drop(bytes);
        let (start, cpu_start) = (Instant::now(), thread_cpu_time());
        let loaded = model_scene(path, &options).map_err(|e| e.to_string())?;
        loads.push(start.elapsed());
        if let (Some(a), Some(b)) = (cpu_start, thread_cpu_time()) {
            cpus.push(b.saturating_sub(a));
        }
        scene = Some(loaded.scene);
    }
    let scene = scene.ok_or("no run")?;
    let triangles = scene.objects.iter().map(|o| o.mesh.triangle_count()).sum();
    let gpu = |e: GpuError| e.to_string();
    let mut renderer = Renderer::new(Context::new(context).map_err(gpu)?).map_err(gpu)?;
    let (_, first) = renderer.render(&scene, settings).map_err(gpu)?;
    let mut draws = Vec::new();
    for _ in 0..runs.max(1) {
        let (_, timings) = renderer.render(&scene, settings).map_err(gpu)?;
        draws.push(timings.draw);
    }
    Ok(GltfRow {
        path: path.to_path_buf(),
        triangles,
        read: mid(&mut reads),
        load: mid(&mut loads),
        load_cpu: (!cpus.is_empty()).then(|| mid(&mut cpus)),
        upload: first.prepare + first.upload,
        texture_upload: first.texture_upload,
        draw: mid(&mut draws),
    })
}

/// This thread's time on a CPU so far (the first field of
/// /proc/thread-self/schedstat, in nanoseconds).
fn thread_cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

fn mid(times: &mut [Duration]) -> Duration {
    times.sort_unstable();
    times.get(times.len() / 2).copied().unwrap_or_default()
}

/// The settings of the glTF rows: 1024x1024, one sample, `model`.
pub fn settings(model: ShadingModel) -> RenderSettings {
    RenderSettings {
        width: 1024,
        height: 1024,
        samples: 1,
        shading: model,
        ..RenderSettings::default()
    }
}

/// The rows as a table.
pub fn table(rows: &[GltfRow]) -> String {
    let ms = |d: Duration| format!("{:.2}", d.as_secs_f64() * 1e3);
    let mut out = format!(
        "{:<28} {:>10} {:>8} {:>8} {:>12} {:>10} {:>14} {:>9}\n",
        "input",
        "triangles",
        "read ms",
        "load ms",
        "load cpu ms",
        "upload ms",
        "texture up ms",
        "draw ms"
    );
    for r in rows {
        let name = r.path.file_name().map_or_else(
            || r.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        out.push_str(&format!(
            "{:<28} {:>10} {:>8} {:>8} {:>12} {:>10} {:>14} {:>9}\n",
            name,
            r.triangles,
            ms(r.read),
            ms(r.load),
            r.load_cpu.map_or("-".to_string(), ms),
            ms(r.upload),
            ms(r.texture_upload),
            ms(r.draw)
        ));
    }
    out
}
