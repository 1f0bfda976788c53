//! `shadelab render`: one scene to one PNG.

use std::path::Path;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{bail, Context as _, Result};

use super::{RenderArgs, SpecularArg};
use shadelab::gpu::{Context, RenderSettings, Renderer};
use shadelab::output::write_png;
use shadelab::scene::{Scene, SpecularModel};

pub const EXAMPLES: &str = "\
Examples:
  shadelab render                                    the default scene to ./shadelab.png
  shadelab render -m gouraud --mesh uv-sphere:12x8 -o gouraud.png
  shadelab render --light spot:pos=0,0,3:dir=0,0,-1:cutoff=8:exponent=4 --mesh plane
  shadelab render --light directional:dir=1,1,1 --light point:pos=-2,0,2:colour=0,0,1
  shadelab render --material colour=0.2,0.4,0.9:shininess=0.5 --components specular
  shadelab render --mesh torus --two-sided --back-material colour=0,1,0 --timings";

/// Builds the scene the flags describe: the default scene, changed.
fn scene_from(args: &RenderArgs) -> Result<(Scene, Duration)> {
    let mut scene = Scene::default_scene();
    let start = Instant::now();
    if let Some(mesh) = &args.mesh {
        scene.objects[0].mesh = mesh
            .build()
            .with_context(|| format!("cannot build mesh {mesh}"))?;
    }
    let mesh_time = start.elapsed();
    let camera = &mut scene.camera;
    camera.eye = args.eye.unwrap_or(camera.eye);
    camera.target = args.target.unwrap_or(camera.target);
    camera.up = args.up.unwrap_or(camera.up);
    camera.fov_y_degrees = args.fov.unwrap_or(camera.fov_y_degrees);
    if !args.light.is_empty() {
        scene.lights = args.light.iter().flatten().copied().collect();
    }
    let object = &mut scene.objects[0];
    for edit in &args.material {
        edit.apply(&mut object.material);
    }
    object.back_material = object.material;
    for edit in &args.back_material {
        edit.apply(&mut object.back_material);
    }
    let options = &mut scene.options;
    options.components = args.components;
    options.global_ambient = args.global_ambient.unwrap_or(options.global_ambient);
    options.local_viewer = args.local_viewer;
    options.two_sided = args.two_sided;
    options.specular = match args.specular {
        SpecularArg::Blinn => SpecularModel::Blinn,
        SpecularArg::Phong => SpecularModel::Phong,
    };
    scene.background = args.background.unwrap_or(scene.background);
    scene.validate()?;
    Ok((scene, mesh_time))
}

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
    let (scene, mesh_time) = scene_from(&args)?;
    let settings = RenderSettings {
        width: args.size.0,
        height: args.size.1,
        samples: args.samples,
        srgb: args.srgb,
        shading: args.model,
    };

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
            println!("  {stage:<10} {:>9.2} ms", ms(time));
        }
    }
    Ok(super::validation_status(&counts))
}
