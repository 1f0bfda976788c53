//! The Rust side of `bench/python/api_overhead.py`: the default scene
//! rendered through the library API, timed the way the Python side times
//! `Renderer.render()`, so the two can be compared in one run
//! (docs/performance.md, "Python").
//!
//!     cargo run --release --example python_peer -- 200
//!
//! prints one JSON object: the first call from nothing (`oneshot_ms`), then
//! that many renders on a kept renderer with the scene made per call
//! (`new_scene`, as Python's `render()` makes it from its options) and with
//! one kept scene (`same_scene`), each render as `[wall ms, CPU ms]`. CPU
//! time is the process's (every thread, lavapipe's rasteriser threads
//! included), which is what a loaded machine distorts least.
//!
//!     cargo run --release --example python_peer -- turntable 100
//!
//! renders the torus turntable of `shadelab render --turntable 100 --mesh
//! torus --eye 0,2,4.5` through `Renderer::render_many`, dropping each
//! frame (what a Python loop over `iter_turntable` does with no work of its
//! own), and prints its `{"wall": ms, "cpu": ms}` from the renderer's
//! creation on.

use std::time::Instant;

use shadelab::{RenderSettings, Renderer, Scene};

/// The process's CPU time so far, in milliseconds.
fn cpu_ms() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec for the call to fill; the
    // clock id is a constant every Linux has.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    if rc != 0 {
        return f64::NAN;
    }
    t.tv_sec as f64 * 1e3 + t.tv_nsec as f64 / 1e6
}

/// `count` renders, each timed as `[wall ms, CPU ms]`.
fn timed(
    count: usize,
    mut render: impl FnMut() -> Result<(), shadelab::Error>,
) -> Result<String, shadelab::Error> {
    let mut rows = Vec::with_capacity(count);
    for _ in 0..count {
        let (wall, cpu) = (Instant::now(), cpu_ms());
        render()?;
        rows.push(format!(
            "[{:.3},{:.3}]",
            wall.elapsed().as_secs_f64() * 1e3,
            cpu_ms() - cpu
        ));
    }
    Ok(format!("[{}]", rows.join(",")))
}

/// The turntable mode: frames rendered and dropped.
fn turntable(count: usize) -> Result<(), shadelab::Error> {
    let (wall, cpu) = (Instant::now(), cpu_ms());
    let mut scene = Scene::default_scene();
    scene.objects[0].mesh = std::sync::Arc::new(shadelab::Mesh::shape("torus")?);
    scene.camera.eye = shadelab::Vec3::new(0.0, 2.0, 4.5);
    let frames = shadelab::animation::Motion::Turntable
        .frames(&scene, count)
        .map_err(|e| shadelab::Error::InvalidScene { source: e.into() })?;
    let settings = RenderSettings::default();
    let mut renderer = Renderer::new()?;
    renderer.render_many(frames.map(|frame| (frame, settings)), |_, image| {
        drop(image);
        Ok(())
    })?;
    drop(renderer);
    println!(
        "{{\"wall\":{:.3},\"cpu\":{:.3}}}",
        wall.elapsed().as_secs_f64() * 1e3,
        cpu_ms() - cpu
    );
    Ok(())
}

fn main() -> Result<(), shadelab::Error> {
    if std::env::args().nth(1).as_deref() == Some("turntable") {
        let count = std::env::args().nth(2).and_then(|a| a.parse().ok());
        return turntable(count.unwrap_or(100));
    }
    let count: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200)
        .max(1);
    let settings = RenderSettings::default();

    // One call from nothing: device, pipelines, scene, render.
    let start = Instant::now();
    let image = shadelab::render(&Scene::default_scene(), &settings)?;
    let oneshot = start.elapsed().as_secs_f64() * 1e3;
    assert_eq!(image.pixels.len(), 512 * 512 * 4);

    let mut renderer = Renderer::new()?;
    renderer.render(&Scene::default_scene(), &settings)?;
    let new_scene = timed(count, || {
        renderer.render(&Scene::default_scene(), &settings)?;
        Ok(())
    })?;
    let scene = Scene::default_scene();
    let same_scene = timed(count, || {
        renderer.render(&scene, &settings)?;
        Ok(())
    })?;
    println!(
        "{{\"oneshot_ms\":{oneshot:.3},\"new_scene\":{new_scene},\"same_scene\":{same_scene}}}"
    );
    Ok(())
}
