//! `shadelab render`: one scene to one PNG.

use super::exit::outln;
use std::path::Path;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use image::RgbaImage;

use super::animation::{check_animation_output, print_rows, TimingSums};
use super::guard::Files;
use super::out_dir::check_writable;
use super::{progress, RenderArgs};
use shadelab::animation::encode::{check_memory, write_animation, AnimationFormat};
use shadelab::animation::{frame_path, Frames};
use shadelab::bench::targets;
use shadelab::compare::from_render;
use shadelab::gpu::{self, Context, RenderSettings, Renderer};
use shadelab::output::{write_png, PngWriterPool};
use shadelab::scene::Scene;
use shadelab::shading::ShadingModel;

pub const EXAMPLES: &str = "\
Examples:
  shadelab render                                    the default scene to ./shadelab.png
  shadelab render model.glb -m gouraud               a glTF model, framed and lit by default
  shadelab render assets/scenes/spotlight-triangle.toml  a scene file (flags override it)
  shadelab render -m gouraud --mesh uv-sphere:12x8 -o gouraud.png
  shadelab render --light spot:pos=0,0,3:dir=0,0,-1:cutoff=8:exponent=4 --mesh plane
  shadelab render --light directional:dir=1,1,1 --light point:pos=-2,0,2:colour=0,0,1
  shadelab render --material colour=0.2,0.4,0.9:shininess=0.5 --components specular
  shadelab render --mesh torus --two-sided --back-material colour=0,1,0 --timings
  shadelab render --turntable 36 -o spin.png         spin-000.png ... spin-035.png, the eye orbiting
  shadelab render --orbit-light 24 -m gouraud --mesh uv-sphere:12x8 --animate orbit.gif
                                                     the light circling: numbered frames and a GIF
  shadelab render --turntable 72 --animate spin.png --no-frames --fps 24
                                                     only the animated PNG

--turntable N and --orbit-light N render N frames of one full turn (frame 0 is
the scene as given) and write them next to -o, numbered from 0 and padded to at
least three digits. --animate FILE also writes them as one image that loops
forever: FILE.png is an animated PNG (exact pixels), FILE.gif a GIF (256 colours
per frame). --no-frames leaves out the numbered frames.";

/// Fails early, before any rendering, when the output cannot be written.
fn check_output(path: &Path) -> Result<()> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png {
        bail!("output file {} must end in .png", path.display());
    }
    check_writable(path, "output file")
}

pub fn run(args: RenderArgs) -> Result<ExitCode> {
    let total = Instant::now();
    let batch = args.motion.motion();
    if batch.is_none() || !args.no_frames {
        check_output(&args.output)?;
    }
    if let Some(path) = &args.animate.animate {
        check_animation_output(path)?;
    }
    super::scene_args::check_load_flags(args.input.as_deref(), &args.scene.load)?;
    // Checked before loading (cheap) and again with every file the input
    // named, before rendering.
    let outputs = |files: &mut Files| {
        match batch {
            Some((_, count)) if !args.no_frames => {
                for i in 0..count {
                    files.output(&frame_path(&args.output, i, count), "frame");
                }
            }
            Some(_) => {}
            None => {
                files.output(&args.output, "-o");
            }
        }
        if let Some(path) = &args.animate.animate {
            files.output(path, "--animate");
        }
    };
    let mut files = Files::new();
    if let Some(input) = &args.input {
        files.input(input, "the input");
    }
    outputs(&mut files);
    files.check()?;
    // Start-up overlap: the instance and device are made on another thread
    // while this one reads the input and builds the mesh, so a render costs
    // the longer of the two, not their sum. (Batches make their own.)
    let device = batch.is_none().then(|| {
        let options = args.device.options();
        std::thread::spawn(move || Context::new(&options))
    });
    let load_start = Instant::now();
    let input =
        super::scene_args::base_input(args.input.as_deref(), &args.scene.load, args.image.aspect())
            .and_then(|loaded| {
                let load_time = load_start.elapsed();
                let mut files = Files::new();
                for file in &loaded.files {
                    files.input(file, "the input file");
                }
                outputs(&mut files);
                files.check()?;
                let mut scene = loaded.scene;
                let built_in = args
                    .input
                    .is_none()
                    .then(|| args.image.aspect().unwrap_or(1.0));
                let mesh_time = args.scene.apply(&mut scene, built_in)?;
                Ok((loaded.image, scene, load_time, mesh_time))
            });
    let (image_settings, scene, load_time, mesh_time) = match input {
        Ok(input) => input,
        Err(error) => {
            // Let the device thread finish (and its context drop) before
            // the process exits with the error.
            if let Some(thread) = device {
                let _ = thread.join();
            }
            return Err(error);
        }
    };
    let model = args
        .model
        .or(image_settings.model)
        .unwrap_or(ShadingModel::Phong);
    let settings = args
        .image
        .settings_over(&image_settings, model, scene.camera.aspect_ratio);
    if let Some((motion, count)) = batch {
        let frames = motion.frames(&scene, count)?;
        if args.animate.animate.is_some() {
            check_memory(settings.width, settings.height, count)?;
        }
        let setup = Setup {
            total,
            load: load_time,
            mesh: mesh_time,
        };
        return run_batch(&args, &scene, frames, settings, setup);
    }

    let context = match device {
        Some(thread) => thread
            .join()
            .map_err(|_| anyhow::anyhow!("the thread creating the Vulkan device panicked"))??,
        None => Context::new(&args.device.options())?,
    };
    let (instance_time, device_time) = (context.instance_time, context.device_time);
    let counts = context.validation_counts();
    let mut renderer = Renderer::new(context)?;
    let device_name = renderer.context().device_name().to_string();
    let triangles = triangle_count(&scene);
    // Asked for, a big mesh on lavapipe is drawn in two halves on two
    // devices at once and composited by depth, with the same pixels. Not
    // by default: it costs more CPU and memory than it was shown to save
    // (docs/performance.md, "Big meshes").
    let sort_last = triangles >= gpu::SORT_LAST_MIN_TRIANGLES
        && std::env::var(gpu::SORT_LAST_ENV).is_ok_and(|v| v.trim() == "1")
        && renderer.add_sort_last_helper()?;
    // By value: the mesh is freed once uploaded, before the draw.
    let (image, timings) = if sort_last {
        renderer.render_sort_last(scene, &settings)?
    } else {
        renderer.render(scene, &settings)?
    };
    let start = Instant::now();
    write_png(&args.output, &image)?;
    let encode = start.elapsed();
    drop(renderer);

    outln!(
        "wrote {} ({}x{}, {}, {} triangles, {})",
        args.output.display(),
        settings.width,
        settings.height,
        settings.shading,
        triangles,
        device_name
    );
    if args.timings {
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        let rows = [
            ("instance", instance_time),
            ("device", device_time),
            ("load", load_time),
            ("mesh", mesh_time),
            ("prepare", timings.prepare),
            ("pipelines", timings.pipelines),
            ("upload", timings.upload),
            ("draw", timings.draw),
            ("readback", timings.readback),
            ("encode", encode),
            ("total", total.elapsed()),
        ];
        for (stage, time) in rows {
            outln!("  {stage:<11} {:>9.2} ms", ms(time));
        }
        // Read last, after the image is written and the device is gone.
        if let Some(bytes) = targets::peak_memory_bytes() {
            outln!("{}", targets::peak_memory_row(bytes));
        }
    }
    Ok(super::validation_status(&counts))
}

fn triangle_count(scene: &Scene) -> usize {
    scene.objects.iter().map(|o| o.mesh.triangle_count()).sum()
}

/// Times measured before the renderer exists.
struct Setup {
    total: Instant,
    load: Duration,
    mesh: Duration,
}

/// PNG writer threads for a batch: the rasteriser keeps lavapipe's own
/// threads busy, so two are enough to keep encoding off the critical path.
const PNG_WRITERS: usize = 2;

/// `--turntable N` / `--orbit-light N`: every frame through one renderer,
/// each numbered PNG written as it arrives; with `--animate` the frames are
/// also kept for the animated image.
fn run_batch(
    args: &RenderArgs,
    scene: &Scene,
    frames: Frames<'_>,
    settings: RenderSettings,
    setup: Setup,
) -> Result<ExitCode> {
    let count = frames.len();
    let write_frames = !args.no_frames;
    let animate = args.animate.animate.as_deref();

    let context = Context::new(&args.device.options())?;
    let (instance_time, device_time) = (context.instance_time, context.device_time);
    let counts = context.validation_counts();
    let mut renderer = Renderer::new(context)?;
    let device_name = renderer.context().device_name().to_string();

    let bar = progress::bar(count as u64);
    let mut held: Vec<RgbaImage> = Vec::with_capacity(if animate.is_some() { count } else { 0 });
    let mut sums = TimingSums::default();
    let start = Instant::now();
    let writers = PngWriterPool::new(PNG_WRITERS);
    let rendered = renderer.render_many(
        frames.map(|frame| (frame, settings)),
        |index, image, timings| -> Result<()> {
            sums.add(&timings);
            let path = frame_path(&args.output, index, count);
            match (write_frames, animate.is_some()) {
                (true, true) => {
                    writers.write(path, image.clone())?;
                    held.push(from_render(image));
                }
                (true, false) => writers.write(path, image)?,
                (false, _) => held.push(from_render(image)),
            }
            bar.inc(1);
            Ok(())
        },
    );
    // What encoding did not hide behind rendering. A frame that could not
    // be written stops the rendering too; its error is the one to report.
    let encode_start = Instant::now();
    let written = writers.finish();
    bar.finish_and_clear();
    written?;
    rendered?;
    let encode = encode_start.elapsed();
    let wall = start.elapsed();
    bar.finish_and_clear();
    drop(renderer);

    let described = format!(
        "{} in {count} frames, {}x{}, {}, {} triangles, {device_name}",
        args.motion.motion().map_or("", |(motion, _)| motion.name()),
        settings.width,
        settings.height,
        settings.shading,
        triangle_count(scene),
    );
    if write_frames {
        outln!(
            "wrote {} ... {} ({described})",
            frame_path(&args.output, 0, count).display(),
            frame_path(&args.output, count - 1, count).display(),
        );
    }
    let mut animation_time = Duration::ZERO;
    if let Some(path) = animate {
        let t = Instant::now();
        write_animation(path, &held, args.animate.fps())?;
        animation_time = t.elapsed();
        let format = AnimationFormat::from_path(path)?;
        outln!(
            "wrote {} ({} {} fps, {})",
            path.display(),
            format.name(),
            args.animate.fps(),
            if write_frames {
                format!("{count} frames")
            } else {
                described
            }
        );
    }
    if args.timings {
        outln!("  {:<14} {count:>10}", "frames");
        let mut rows = vec![
            ("instance", instance_time),
            ("device", device_time),
            ("load", setup.load),
            ("mesh", setup.mesh),
        ];
        rows.extend(sums.rows());
        rows.push(("encode wait", encode));
        rows.push(("frames wall", wall));
        if animate.is_some() {
            rows.push(("animation", animation_time));
        }
        rows.push(("total", setup.total.elapsed()));
        print_rows(&rows);
    }
    Ok(super::validation_status(&counts))
}
