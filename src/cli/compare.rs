//! `shadelab compare`: one scene under several shading models, measured
//! against a reference model, with maps, composites, close-ups and a page.

use super::exit::outln;
use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context as _, Result};
use serde::Serialize;

use super::animation::check_animation_output;
use super::{progress, CompareArgs, Compared};
use shadelab::animation::encode::{check_memory, write_animation, AnimationFormat};
use shadelab::animation::Motion;
use shadelab::compare::html::{compare_report, CompareReport, PairReport};
use shadelab::compare::profile::Profile;
use shadelab::compare::run::{
    animate, background_rgba8, flip_by_default, measure_compared, render_compared, Closeup,
    CompareOptions, Comparison, Contender, Rendered,
};
use shadelab::compare::{from_render, RgbaImage};
use shadelab::gpu::{Context, RenderSettings, Renderer};
use shadelab::imaging::crop::Rect;
use shadelab::imaging::flip::FlipStats;
use shadelab::imaging::metrics::Metrics;
use shadelab::opengl::OpenGl;
use shadelab::output::write_bytes;
use shadelab::scene::Scene;
use shadelab::shading::ShadingModel;

pub const EXAMPLES: &str = "\
Examples:
  shadelab compare                                   gouraud vs phong, default scene, ./compare/
  shadelab compare --mesh uv-sphere:12x8 --highlight --html
  shadelab compare --models all --json metrics.json  flat, interpolation, gouraud against phong
  shadelab compare --crop 200,120,64,64 --zoom 8     close-ups of one region
  shadelab compare --models gouraud,phong --reference gouraud --diff-scale 16
  shadelab compare --models gouraud,opengl,phong,opengl-glsl --reference opengl
                                                     shadelab next to what OpenGL itself draws
  shadelab compare --orbit-light 24 --mesh uv-sphere:12x8 --animate orbit.gif
                                                     the light circling, the models side by side

Files written to --out-dir: MODEL.png per model, side-by-side.png, and per
compared pair diff-TEST-REF.png (absolute difference with its colour bar) and
flip-TEST-REF.png (FLIP error); closeup-*.png with --crop or --highlight;
report.html with --html.

With --orbit-light N (or --turntable N), --animate FILE.png|FILE.gif is
required: it gets N frames of the labelled renders side by side in motion, as
side-by-side.png shows them; the files above are made for frame 0, the scene as
given. FILE is relative to the current folder, not to --out-dir.";

#[derive(Serialize)]
struct PairJson<'a> {
    test: &'a str,
    reference: &'a str,
    metrics: &'a Metrics,
    /// `null` where FLIP was not computed (above 4096 x 4096 pixels).
    flip: Option<&'a FlipStats>,
    difference_map: &'a str,
    flip_map: Option<&'a str>,
}

#[derive(Serialize)]
struct ReportJson<'a> {
    width: u32,
    height: u32,
    models: Vec<&'a str>,
    reference: &'a str,
    mask_background: bool,
    closeup: Option<Rect>,
    pairs: Vec<PairJson<'a>>,
}

/// The entries as contenders: shadelab's renders, and OpenGL's images drawn
/// here with one OpenGL context for all of them.
fn contenders(
    scene: &Scene,
    models: &[Compared],
    settings: &[RenderSettings],
) -> Result<Vec<Contender>> {
    let mut opengl = None;
    models
        .iter()
        .zip(settings)
        .map(|(&model, s)| match model {
            Compared::Model(_) => Ok(Contender::model(*s)),
            Compared::OpenGl(gl_model) => {
                let gl = match &mut opengl {
                    Some(gl) => gl,
                    None => opengl.insert(OpenGl::new()?),
                };
                let image = gl
                    .render(scene, s.width, s.height, gl_model)
                    .with_context(|| format!("OpenGL ({gl_model})"))?;
                Ok(Contender::Image {
                    name: gl_model.name().to_string(),
                    image: from_render(image),
                })
            }
        })
        .collect()
}

/// The files of one pair: its difference map and its FLIP map.
fn pair_files(test: &str, reference: &str) -> (String, String) {
    (
        format!("diff-{test}-{reference}.png"),
        format!("flip-{test}-{reference}.png"),
    )
}

/// Every file a run writes into --out-dir, as the code below names them.
fn out_dir_files(
    models: &[&str],
    reference: &str,
    closeup: bool,
    html: bool,
    profile: bool,
    flip: bool,
) -> Vec<String> {
    let tests = models.iter().filter(|&&m| m != reference);
    let mut files: Vec<String> = models.iter().map(|m| format!("{m}.png")).collect();
    files.push("side-by-side.png".into());
    for test in tests.clone() {
        let (difference, flip_file) = pair_files(test, reference);
        files.push(difference);
        if flip {
            files.push(flip_file);
        }
    }
    if closeup {
        files.extend(models.iter().map(|m| format!("closeup-{m}.png")));
        for test in tests {
            files.push(format!("closeup-diff-{test}-{reference}.png"));
            if flip {
                files.push(format!("closeup-flip-{test}-{reference}.png"));
            }
        }
        files.push("closeup-side-by-side.png".into());
    }
    if profile {
        files.extend(PROFILE_FILES.map(String::from));
    }
    if html {
        files.push("report.html".into());
    }
    files
}

/// The files `--profile` writes into --out-dir.
const PROFILE_FILES: [&str; 3] = ["profile.png", "profile.svg", "profile.csv"];

/// Everything a run needs, checked before any work: the scene, each
/// model's settings, the animation, the comparison's options, and the
/// files it will write (none of them an input).
struct Plan {
    models: Vec<Compared>,
    reference: Compared,
    scene: Scene,
    settings: Vec<RenderSettings>,
    /// The motion, its frame count and the --animate file.
    animation: Option<(Motion, usize, std::path::PathBuf)>,
    options: CompareOptions,
    /// The names written into --out-dir.
    written: Vec<String>,
    /// The run's inputs, which the out-dir's removal of the last run keeps.
    inputs: super::out_dir::Inputs,
}

pub fn run(args: CompareArgs) -> Result<ExitCode> {
    let plan = plan(&args)?;
    let context = Context::new(&args.device.options())?;
    let counts = context.validation_counts();
    let mut renderer = Renderer::new(context)?;
    // The device's limits, before anything (OpenGL's images included)
    // is drawn.
    for settings in &plan.settings {
        renderer.check_settings(settings)?;
    }
    let device_name = renderer.context().device_name().to_string();
    let rendered = render_all(&args, &plan, &mut renderer)?;
    // The renderer's render targets and readback buffers are as large as
    // the images: freed before the measuring, which needs as much again.
    drop(renderer);
    let result = measure_compared(rendered, &plan.options)?;
    let mut out = super::out_dir::start_run(&args.out_dir, &plan.written, &plan.inputs)?;
    let crops = write_images(&args, &plan, &result, &mut out)?;
    let description = describe(&args, &plan, &result, &device_name);
    outln!("{description}");
    outln!("{}", table(&result));
    if let Some(closeups) = &result.closeups {
        outln!(
            "close-up: {} (x,y,w,h) enlarged {}x",
            closeups.rect,
            closeups.zoom
        );
    }
    if let Some(path) = &args.json {
        write_json(path, &args, &result)?;
        outln!("wrote {}", path.display());
    }
    if args.html {
        let report = html_report(&args, &result, description, &crops);
        out.write_bytes("report.html", compare_report(&report).as_bytes())?;
    }
    outln!("wrote {}", display_dir(&args.out_dir));
    Ok(super::validation_status(&counts))
}

/// Reads the scene and checks every argument and every output before
/// anything renders or is written.
fn plan(args: &CompareArgs) -> Result<Plan> {
    let models = args.models.0.clone();
    let reference = args.reference.unwrap_or(models[models.len() - 1]);
    // The first render of the reference model is the reference.
    let Some(reference_index) = models.iter().position(|&m| m == reference) else {
        bail!("--reference {reference} is not one of --models");
    };
    super::scene_args::check_load_flags(args.scene_file.as_deref(), &args.scene.load)?;
    let loaded = super::scene_args::base_input(
        args.scene_file.as_deref(),
        &args.scene.load,
        args.image.aspect(),
    )?;
    let mut scene = loaded.scene;
    let built_in = args
        .scene_file
        .is_none()
        .then(|| args.image.aspect().unwrap_or(1.0));
    args.scene.apply(&mut scene, built_in)?;
    // An OpenGL entry takes the image size of the others; its drawing is its own.
    let settings: Vec<RenderSettings> = models
        .iter()
        .map(|&m| match m {
            Compared::Model(m) => {
                args.image
                    .settings_over(&loaded.image, m, scene.camera.aspect_ratio)
            }
            Compared::OpenGl(_) => args.image.settings_over(
                &loaded.image,
                ShadingModel::Gouraud,
                scene.camera.aspect_ratio,
            ),
        })
        .collect();
    let uses_opengl = models.iter().any(|m| matches!(m, Compared::OpenGl(_)));
    for &model in &models {
        if let Compared::OpenGl(gl_model) = model {
            shadelab::opengl::check_scene(&scene, gl_model)
                .with_context(|| format!("--models {gl_model}"))?;
        }
    }
    if uses_opengl && (settings[0].samples != 1 || settings[0].srgb) {
        bail!("OpenGL models render with one sample per pixel and no sRGB encoding; drop --samples and --srgb");
    }
    if let Some(line) = args.profile {
        // Refused before anything renders or is written.
        line.pixels(settings[0].width, settings[0].height)?;
    }
    let animation = match (args.motion.motion(), &args.animate.animate) {
        (Some(_), Some(_)) if uses_opengl => {
            bail!("--animate with OpenGL models is not supported; compare one frame")
        }
        (Some((motion, count)), Some(path)) => {
            check_animation_output(path)?;
            // Refused here (a motion the scene cannot have); made again
            // when rendered.
            motion.frames(&scene, count)?;
            let (width, height) = (settings[0].width, settings[0].height);
            // An upper bound of the composite composite::arrange makes: the
            // panels in a row with 12 pixels of padding around each, a label
            // row of at most 42 pixels above them.
            let row_width = width.saturating_add(24).saturating_mul(models.len() as u32);
            check_memory(row_width, height.saturating_add(100), count)?;
            Some((motion, count, path.clone()))
        }
        (Some((motion, _)), None) => bail!(
            "--{motion} in compare needs --animate FILE.png or FILE.gif for the animated \
             side-by-side image"
        ),
        (None, _) => None,
    };
    // Checks before any work: the close-up fits, the folder is writable,
    // and no output is an input or another output.
    if let Some(rect) = args.crop {
        let (width, height) = (settings[0].width, settings[0].height);
        if !rect.fits(width, height) {
            bail!("--crop {rect} does not fit inside the {width}x{height} image");
        }
    }
    // diff's rule: FLIP up to 4096 x 4096 pixels. Then what the run will
    // hold, against the memory there is.
    let (width, height) = (settings[0].width, settings[0].height);
    let flip = flip_by_default(width, height);
    let pixels = u64::from(width) * u64::from(height);
    let count = models.len() as u64;
    super::memory::check(
        super::memory::compare_bytes(pixels, count, count - 1, flip),
        &format!("comparing {count} {width}x{height} images"),
    )?;
    super::out_dir::prepare(&args.out_dir)?;
    let names: Vec<&str> = models.iter().map(|m| m.name()).collect();
    let written = out_dir_files(
        &names,
        reference.name(),
        args.crop.is_some() || args.highlight,
        args.html,
        args.profile.is_some(),
        flip,
    );
    super::out_dir::check_planned(&args.out_dir, &written)?;
    let mut files = super::guard::Files::new();
    for file in &loaded.files {
        files.input(file, "the input file");
    }
    for name in &written {
        files.output(&args.out_dir.join(name), "output");
    }
    if let Some(path) = &args.json {
        super::out_dir::check_writable(path, "JSON file")?;
        files.output(path, "--json");
    }
    if let Some((_, _, path)) = &animation {
        files.output(path, "--animate");
    }
    files.check()?;
    let options = CompareOptions {
        reference: reference_index,
        mask_background: args.mask_background(),
        background: background_rgba8(scene.background, args.image.srgb),
        diff_scale: args.diff_scale,
        closeup: match (args.crop, args.highlight) {
            (Some(rect), _) => Closeup::Rect(rect),
            (None, true) => Closeup::Highlight,
            (None, false) => Closeup::None,
        },
        zoom: args.zoom,
        flip,
    };
    Ok(Plan {
        models,
        reference,
        scene,
        settings,
        animation,
        options,
        written,
        inputs: files.input_inodes(),
    })
}

/// Renders every model (every frame, with --animate, whose animation is
/// written here); the first frame's renders are measured.
fn render_all(args: &CompareArgs, plan: &Plan, renderer: &mut Renderer) -> Result<Rendered> {
    let models = &plan.models;
    Ok(match &plan.animation {
        None => render_compared(
            renderer,
            &plan.scene,
            contenders(&plan.scene, models, &plan.settings)?,
            &plan.options,
        )?,
        Some((motion, count, path)) => {
            let frames = motion.frames(&plan.scene, *count)?;
            let bar = progress::bar((frames.len() * models.len()) as u64);
            let (first, composites) = animate(renderer, frames, &plan.settings, || bar.inc(1))?;
            bar.finish_and_clear();
            write_animation(path, &composites, args.animate.fps())?;
            outln!(
                "wrote {} ({} {} fps, {} frames of {} side by side)",
                path.display(),
                AnimationFormat::from_path(path)?.name(),
                args.animate.fps(),
                composites.len(),
                models
                    .iter()
                    .map(|m| m.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            );
            Rendered {
                renders: first,
                overlaid: None,
            }
        }
    })
}

/// Writes the renders, the profile, the composites, the maps and the
/// close-ups into --out-dir; returns the close-ups as (label, file).
fn write_images(
    args: &CompareArgs,
    plan: &Plan,
    result: &Comparison,
    out: &mut super::out_dir::OutDir,
) -> Result<Vec<(String, String)>> {
    for (i, render) in result.renders.iter().enumerate() {
        out.save_rgba(&format!("{}.png", render.name), result.shown(i))?;
    }
    if let Some(line) = args.profile {
        let renders: Vec<(&str, &RgbaImage)> = result
            .renders
            .iter()
            .map(|r| (r.name.as_str(), &r.image))
            .collect();
        let profile = Profile::measure(line, &renders, plan.options.background, Some(&plan.scene))?;
        let (width, height) = result.size();
        let (plot_w, plot_h) = (
            width.clamp(640, 1600),
            (width.clamp(640, 1600) * 9 / 16).max(height / 2),
        );
        let [png, svg, csv] = PROFILE_FILES;
        out.save_rgb(png, &profile.plot_png(plot_w, plot_h)?)?;
        out.write_bytes(svg, profile.plot_svg(plot_w, plot_h)?.as_bytes())?;
        out.write_bytes(csv, profile.to_csv().as_bytes())?;
    }
    out.save_rgb("side-by-side.png", &result.side_by_side)?;
    let reference_name = result.reference_name();
    for pair in &result.pairs {
        let (difference, flip_file) = pair_files(result.test_name(pair), reference_name);
        out.save_rgb(&difference, &pair.difference_map)?;
        if let Some(map) = &pair.flip_map {
            out.save_rgb(&flip_file, map)?;
        }
    }
    let mut crops: Vec<(String, String)> = Vec::new();
    if let Some(closeups) = &result.closeups {
        for (label, image) in &closeups.images {
            let file = format!("closeup-{}.png", label.replace(' ', "-"));
            out.save_rgba(&file, image)?;
            crops.push((label.clone(), file));
        }
        out.save_rgb("closeup-side-by-side.png", &closeups.composite)?;
    }
    Ok(crops)
}

/// The line saying what was compared, on what, against what.
fn describe(args: &CompareArgs, plan: &Plan, result: &Comparison, device_name: &str) -> String {
    let (width, height) = result.size();
    let triangles: usize = plan
        .scene
        .objects
        .iter()
        .map(|o| o.mesh.triangle_count())
        .sum();
    format!(
        "{} under {}; {width}x{height}, {triangles} triangles, {} sample(s) per pixel, on {device_name}; \
         measured against {}",
        args.scene_file
            .as_deref()
            .map_or("the built-in scene".to_string(), |p| p.display().to_string()),
        plan.models.iter().map(|m| m.name()).collect::<Vec<_>>().join(", "),
        plan.settings[plan.options.reference].samples,
        plan.reference,
    )
}

/// Each pair's difference and FLIP map files.
fn map_files(result: &Comparison) -> Vec<(String, String)> {
    result
        .pairs
        .iter()
        .map(|p| pair_files(result.test_name(p), result.reference_name()))
        .collect()
}

/// Writes the metrics as JSON to `path`.
fn write_json(path: &Path, args: &CompareArgs, result: &Comparison) -> Result<()> {
    let (width, height) = result.size();
    let reference_name = result.reference_name();
    let files = map_files(result);
    let json = ReportJson {
        width,
        height,
        models: result.renders.iter().map(|r| r.name.as_str()).collect(),
        reference: reference_name,
        mask_background: args.mask_background(),
        closeup: result.closeups.as_ref().map(|c| c.rect),
        pairs: result
            .pairs
            .iter()
            .zip(&files)
            .map(|(p, (difference, flip_file))| PairJson {
                test: result.test_name(p),
                reference: reference_name,
                metrics: &p.metrics,
                flip: p.flip_stats.as_ref(),
                difference_map: difference,
                flip_map: p.flip_map.as_ref().map(|_| flip_file.as_str()),
            })
            .collect(),
    };
    let text = serde_json::to_string_pretty(&json).context("cannot encode the metrics as JSON")?;
    write_bytes(path, text.as_bytes())?;
    Ok(())
}

/// The report page's contents.
fn html_report(
    args: &CompareArgs,
    result: &Comparison,
    description: String,
    crops: &[(String, String)],
) -> CompareReport {
    let reference_name = result.reference_name();
    let files = map_files(result);
    CompareReport {
        description,
        command: command_line(),
        renders: result
            .renders
            .iter()
            .map(|r| (r.name.clone(), format!("{}.png", r.name)))
            .collect(),
        composite: "side-by-side.png".into(),
        pairs: result
            .pairs
            .iter()
            .zip(&files)
            .map(|(p, (difference, flip_file))| {
                let test = result.test_name(p);
                PairReport {
                    test: test.into(),
                    reference: reference_name.into(),
                    metrics: p.metrics.clone(),
                    flip: p.flip_stats,
                    difference: difference.clone(),
                    flip_map: p.flip_map.as_ref().map(|_| flip_file.clone()),
                    crops: crops
                        .iter()
                        .filter(|(label, _)| !label.contains(' ') || label.contains(test))
                        .cloned()
                        .collect(),
                }
            })
            .collect(),
        masked: args.mask_background(),
    }
}

fn display_dir(dir: &Path) -> String {
    format!("{}/", dir.display())
}

/// The command as typed, for the report's footnote.
fn command_line() -> String {
    let args: Vec<String> = std::env::args().skip(1).collect();
    format!("shadelab {}", args.join(" "))
}

/// The metrics table printed on stdout.
fn table(result: &Comparison) -> String {
    let pairs = &result.pairs;
    let reference = result.reference_name();
    let mut out = format!(
        "{:<24} {:>4} {:>11} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "pair",
        "max",
        "at",
        "meanabs",
        "RMSE",
        "PSNR",
        ">1 %",
        ">2 %",
        ">4 %",
        ">8 %",
        "FLIP",
        "p95"
    );
    for p in pairs {
        let m = &p.metrics;
        let at = m.max_at.map_or("-".into(), |(x, y)| format!("{x},{y}"));
        let psnr = m.psnr_db.map_or("inf".into(), |v| format!("{v:.2}"));
        let (flip_mean, flip_p95) = match &p.flip_stats {
            Some(f) => (format!("{:.4}", f.mean), format!("{:.4}", f.p95)),
            None => ("-".into(), "-".into()),
        };
        out.push_str(&format!(
            "\n{:<24} {:>4} {:>11} {:>8.3} {:>8.3} {:>7} {:>7.2} {:>7.2} {:>7.2} {:>7.2} {:>7} {:>7}",
            format!("{} vs {reference}", result.test_name(p)),
            m.max_difference,
            at,
            m.mean_absolute_error,
            m.rmse,
            psnr,
            m.over[0].percent,
            m.over[1].percent,
            m.over[2].percent,
            m.over[3].percent,
            flip_mean,
            flip_p95,
        ));
    }
    let masked = pairs.first().map_or(0, |p| p.metrics.masked_pixels);
    // `diff` counts every pixel unless told otherwise; say which were
    // counted here so the two commands' numbers can be told apart.
    let which = if masked > 0 {
        "the background (the clear colour in both images) left out; --no-mask-background \
         counts every pixel, as diff does by default"
    } else {
        "every pixel"
    };
    out.push_str(&format!(
        "\n({} of {} pixels counted: {which}; differences in 8-bit levels over R, G, B)",
        pairs.first().map_or(0, |p| p.metrics.counted_pixels),
        pairs
            .first()
            .map_or(0, |p| p.metrics.counted_pixels + p.metrics.masked_pixels),
    ));
    out
}
