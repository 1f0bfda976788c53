//! `shadelab render`: one scene to one PNG.

use std::path::Path;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{bail, Result};

use super::RenderArgs;
use shadelab::bench::targets;
use shadelab::gpu::{Context, Renderer};
use shadelab::output::write_png;
use shadelab::shading::ShadingModel;

pub const EXAMPLES: &str = "\
Examples:
  shadelab render                                    the default scene to ./shadelab.png
  shadelab render model.glb -m gouraud               a glTF model, framed and lit by default
  shadelab render assets/scenes/shininess.toml        a scene file (flags override it)
  shadelab render -m gouraud --mesh uv-sphere:12x8 -o gouraud.png
  shadelab render --light spot:pos=0,0,3:dir=0,0,-1:cutoff=8:exponent=4 --mesh plane
  shadelab render --light directional:dir=1,1,1 --light point:pos=-2,0,2:colour=0,0,1
  shadelab render --material colour=0.2,0.4,0.9:shininess=0.5 --components specular
  shadelab render --mesh torus --two-sided --back-material colour=0,1,0 --timings";

/// Fails early, before any rendering, when the output cannot be written.
fn check_output(path: &Path) -> Result<()> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png {
        bail!("output file {} must end in .png", path.display());
    }
    if path.is_dir() {
        bail!("output file {} is a directory", path.display());
    }
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !parent.is_dir() {
        bail!(
            "cannot write {}: folder {} does not exist",
            path.display(),
            parent.display()
        );
    }
    Ok(())
}

pub fn run(args: RenderArgs) -> Result<ExitCode> {
    let total = Instant::now();
    check_output(&args.output)?;
    let load_start = Instant::now();
    let loaded = super::scene_args::base_input(
        args.input.as_deref(),
        &args.scene.load,
        args.image.aspect(),
    )?;
    let load_time = load_start.elapsed();
    let mut scene = loaded.scene;
    let mesh_time = args.scene.apply(&mut scene)?;
    let model = args
        .model
        .or(loaded.image.model)
        .unwrap_or(ShadingModel::Phong);
    let settings = args.image.settings_over(&loaded.image, model);

    let context = Context::new(&args.device.options())?;
    let (instance_time, device_time) = (context.instance_time, context.device_time);
    let counts = context.validation_counts();
    let mut renderer = Renderer::new(context)?;
    let device_name = renderer.context().device_name().to_string();
    let (image, timings) = renderer.render(&scene, &settings)?;
    let start = Instant::now();
    write_png(&args.output, &image)?;
    let encode = start.elapsed();
    drop(renderer);

    let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangle_count()).sum();
    println!(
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
            println!("  {stage:<11} {:>9.2} ms", ms(time));
        }
        // Read last, after the image is written and the device is gone.
        if let Some(bytes) = targets::peak_memory_bytes() {
            println!("{}", targets::peak_memory_row(bytes));
        }
    }
    Ok(super::validation_status(&counts))
}
