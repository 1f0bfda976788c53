//! `shadelab compare`: one scene under several shading models, measured
//! against a reference model, with maps, composites, close-ups and a page.

use std::path::Path;
use std::process::ExitCode;
use std::rc::Rc;

use anyhow::{bail, Context as _, Result};
use serde::Serialize;

use super::animation::check_animation_output;
use super::{progress, CompareArgs};
use shadelab::animation::encode::{check_memory, write_animation, AnimationFormat};
use shadelab::animation::Frames;
use shadelab::compare::composite::{arrange, opaque, with_colour_bar, Layout, Panel};
use shadelab::compare::crop::{crop_zoom, largest_difference, Rect};
use shadelab::compare::difference::difference_map;
use shadelab::compare::flip::{flip, FlipMap, FlipStats};
use shadelab::compare::html::{compare_report, CompareReport, PairReport};
use shadelab::compare::metrics::{measure, Mask, Metrics};
use shadelab::compare::{from_render, save_rgb, save_rgba, RgbImage, RgbaImage};
use shadelab::gpu::{Context, RenderSettings, Renderer};
use shadelab::output::write_bytes;
use shadelab::shading::ShadingModel;

pub const EXAMPLES: &str = "\
Examples:
  shadelab compare                                   gouraud vs phong, default scene, ./compare/
  shadelab compare --mesh uv-sphere:12x8 --highlight --html
  shadelab compare --models all --json metrics.json  flat, interpolation, gouraud against phong
  shadelab compare --crop 200,120,64,64 --zoom 8     close-ups of one region
  shadelab compare --models gouraud,phong --reference gouraud --diff-scale 16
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
    flip: &'a FlipStats,
    difference_map: &'a str,
    flip_map: &'a str,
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

/// The 8-bit colour the renderer clears to: what background pixels hold.
fn background_rgba8(colour: glam::Vec4, srgb: bool) -> [u8; 4] {
    let encode = |v: f32| {
        let v = v.clamp(0.0, 1.0);
        if srgb {
            if v <= 0.003_130_8 {
                v * 12.92
            } else {
                1.055 * v.powf(1.0 / 2.4) - 0.055
            }
        } else {
            v
        }
    };
    let c = colour.to_array();
    [
        (encode(c[0]) * 255.0).round() as u8,
        (encode(c[1]) * 255.0).round() as u8,
        (encode(c[2]) * 255.0).round() as u8,
        (c[3].clamp(0.0, 1.0) * 255.0).round() as u8,
    ]
}

struct Pair {
    test: ShadingModel,
    metrics: Metrics,
    flip: FlipMap,
    flip_stats: FlipStats,
    mask: Mask,
    difference: String,
    flip_file: String,
}

pub fn run(args: CompareArgs) -> Result<ExitCode> {
    let models = args.models.0.clone();
    let reference = args.reference.unwrap_or(models[models.len() - 1]);
    if !models.contains(&reference) {
        bail!("--reference {reference} is not one of --models");
    }
    let loaded = super::scene_args::base_input(
        args.scene_file.as_deref(),
        &args.scene.load,
        args.image.aspect(),
    )?;
    let mut scene = loaded.scene;
    args.scene.apply(&mut scene)?;
    let settings: Vec<RenderSettings> = models
        .iter()
        .map(|&m| {
            args.image
                .settings_over(&loaded.image, m, scene.camera.aspect_ratio)
        })
        .collect();
    let animation = match (args.motion.motion(), &args.animate.animate) {
        (Some((motion, count)), Some(path)) => {
            check_animation_output(path)?;
            let frames = motion.frames(&scene, count)?;
            let (width, height) = (settings[0].width, settings[0].height);
            // An upper bound of the composite composite::arrange makes: the
            // panels in a row with 12 pixels of padding around each, a label
            // row of at most 42 pixels above them.
            let row_width = width.saturating_add(24).saturating_mul(models.len() as u32);
            check_memory(row_width, height.saturating_add(100), count)?;
            Some((frames, path.as_path()))
        }
        (Some((motion, _)), None) => bail!(
            "--{motion} in compare needs --animate FILE.png or FILE.gif for the animated \
             side-by-side image"
        ),
        (None, _) => None,
    };
    super::out_dir::prepare(&args.out_dir)?;
    let out = |name: &str| args.out_dir.join(name);

    let context = Context::new(&args.device.options())?;
    let counts = context.validation_counts();
    let mut renderer = Renderer::new(context)?;
    let device_name = renderer.context().device_name().to_string();
    let renders = match animation {
        None => {
            // One batch: the mesh is uploaded once for all the models, and
            // each image is converted while the next one renders.
            let mut renders: Vec<(ShadingModel, RgbaImage)> = Vec::new();
            renderer.render_many(
                settings.iter().map(|s| (&scene, *s)),
                |index, image, _| -> Result<()> {
                    renders.push((models[index], from_render(image)));
                    Ok(())
                },
            )?;
            renders
        }
        Some((frames, path)) => {
            let (first, composites) = render_animation(&mut renderer, frames, &models, &settings)?;
            write_animation(path, &composites, args.animate.fps())?;
            println!(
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
            first
        }
    };
    drop(renderer);

    for (model, image) in &renders {
        save_rgba(&out(&format!("{model}.png")), image)?;
    }
    save_rgb(&out("side-by-side.png"), &side_by_side(&renders)?)?;

    let background = background_rgba8(scene.background, args.image.srgb);
    // The first render of the reference model is the reference; any other
    // render, another copy of the same model included, is measured against it.
    let reference_index = models
        .iter()
        .position(|&m| m == reference)
        .expect("checked above");
    let reference_image = &renders[reference_index].1;
    let (width, height) = reference_image.dimensions();
    let mut pairs = Vec::new();
    for (_, (model, image)) in renders
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != reference_index)
    {
        let mask = if args.mask_background() {
            Mask::without_background(image, reference_image, background)
        } else {
            Mask::all(width, height)
        };
        let metrics = measure(image, reference_image, &mask);
        let flip_map = flip(reference_image, image);
        let flip_stats = flip_map.stats(&mask);
        let difference = format!("diff-{model}-{reference}.png");
        let map = difference_map(image, reference_image, &mask, args.diff_scale);
        save_rgb(
            &out(&difference),
            &with_colour_bar(&map, &args.diff_scale.colour_bar())?,
        )?;
        let flip_file = format!("flip-{model}-{reference}.png");
        save_rgb(
            &out(&flip_file),
            &with_colour_bar(&flip_map.to_image(&mask), &FlipMap::colour_bar())?,
        )?;
        pairs.push(Pair {
            test: *model,
            metrics,
            flip: flip_map,
            flip_stats,
            mask,
            difference,
            flip_file,
        });
    }

    // Close-ups: the given rectangle, or the region where the first pair differs most.
    let closeup = match (args.crop, args.highlight) {
        (Some(rect), _) => Some(rect),
        (None, true) => {
            let first = &pairs[0];
            let image = &renders
                .iter()
                .find(|(m, _)| *m == first.test)
                .expect("rendered")
                .1;
            let side = (width.min(height) / 6).max(8);
            Some(largest_difference(
                image,
                reference_image,
                &first.mask,
                side,
                side,
            ))
        }
        (None, false) => None,
    };
    let mut crops: Vec<(String, String)> = Vec::new();
    if let Some(rect) = closeup {
        let mut images: Vec<(String, RgbaImage)> = Vec::new();
        for (model, image) in &renders {
            images.push((model.name().to_string(), crop_zoom(image, rect, args.zoom)?));
        }
        for pair in &pairs {
            let image = &renders
                .iter()
                .find(|(m, _)| *m == pair.test)
                .expect("rendered")
                .1;
            let map = difference_map(image, reference_image, &pair.mask, args.diff_scale);
            images.push((
                format!("diff {}-{reference}", pair.test),
                crop_zoom(&opaque(&map), rect, args.zoom)?,
            ));
            images.push((
                format!("flip {}-{reference}", pair.test),
                crop_zoom(&opaque(&pair.flip.to_image(&pair.mask)), rect, args.zoom)?,
            ));
        }
        for (label, image) in &images {
            let file = format!("closeup-{}.png", label.replace(' ', "-"));
            save_rgba(&out(&file), image)?;
            crops.push((label.clone(), file));
        }
        let panels: Vec<Panel<'_>> = images
            .iter()
            .map(|(label, image)| Panel { label, image })
            .collect();
        let title = format!("close-up of {rect} (x,y,w,h), enlarged {}x", args.zoom);
        save_rgb(
            &out("closeup-side-by-side.png"),
            &arrange(&panels, Layout::Row, Some(&title))?,
        )?;
    }

    let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangle_count()).sum();
    let description = format!(
        "{} under {}; {width}x{height}, {triangles} triangles, {} sample(s) per pixel, on {device_name}; \
         measured against {reference}",
        args.scene_file
            .as_deref()
            .map_or("the built-in scene".to_string(), |p| p.display().to_string()),
        models.iter().map(|m| m.name()).collect::<Vec<_>>().join(", "),
        args.image.settings_over(&loaded.image, reference, None).samples,
    );
    println!("{description}");
    println!("{}", table(&pairs, reference));
    if let Some(rect) = closeup {
        println!("close-up: {rect} (x,y,w,h) enlarged {}x", args.zoom);
    }

    if let Some(path) = &args.json {
        let json = ReportJson {
            width,
            height,
            models: models.iter().map(|m| m.name()).collect(),
            reference: reference.name(),
            mask_background: args.mask_background(),
            closeup,
            pairs: pairs
                .iter()
                .map(|p| PairJson {
                    test: p.test.name(),
                    reference: reference.name(),
                    metrics: &p.metrics,
                    flip: &p.flip_stats,
                    difference_map: &p.difference,
                    flip_map: &p.flip_file,
                })
                .collect(),
        };
        let text =
            serde_json::to_string_pretty(&json).context("cannot encode the metrics as JSON")?;
        write_bytes(path, text.as_bytes())?;
        println!("wrote {}", path.display());
    }
    if args.html {
        let report = CompareReport {
            description,
            command: command_line(),
            renders: renders
                .iter()
                .map(|(m, _)| (m.name().to_string(), format!("{m}.png")))
                .collect(),
            composite: "side-by-side.png".into(),
            pairs: pairs
                .iter()
                .map(|p| PairReport {
                    test: p.test.name().into(),
                    reference: reference.name().into(),
                    metrics: p.metrics.clone(),
                    flip: p.flip_stats,
                    difference: p.difference.clone(),
                    flip_map: p.flip_file.clone(),
                    crops: crops
                        .iter()
                        .filter(|(label, _)| !label.contains(' ') || label.contains(p.test.name()))
                        .cloned()
                        .collect(),
                })
                .collect(),
            masked: args.mask_background(),
        };
        write_bytes(&out("report.html"), compare_report(&report).as_bytes())?;
    }
    println!("wrote {}", display_dir(&args.out_dir));
    Ok(super::validation_status(&counts))
}

/// Renders every model at every frame of the sequence through one renderer
/// and lays each frame's renders side by side, labelled, as
/// `side-by-side.png` is. Returns the renders of frame 0 (the scene as
/// given: the usual outputs are made from them) and the composites.
fn render_animation(
    renderer: &mut Renderer,
    frames: Frames<'_>,
    models: &[ShadingModel],
    settings: &[RenderSettings],
) -> Result<(Renders, Vec<RgbaImage>)> {
    let count = frames.len();
    let bar = progress::bar((count * models.len()) as u64);
    let mut first = Vec::new();
    let mut current: Renders = Vec::with_capacity(models.len());
    let mut composites = Vec::with_capacity(count);
    // Each frame's scene is shared by its renders, one per model.
    let jobs = frames.flat_map(|scene| {
        let scene = Rc::new(scene);
        settings.iter().map(move |s| (Rc::clone(&scene), *s))
    });
    renderer.render_many(jobs, |index, image, _| -> Result<()> {
        current.push((models[index % models.len()], from_render(image)));
        if current.len() == models.len() {
            composites.push(opaque(&side_by_side(&current)?));
            if index < models.len() {
                first = std::mem::take(&mut current);
            } else {
                current.clear();
            }
        }
        bar.inc(1);
        Ok(())
    })?;
    bar.finish_and_clear();
    Ok((first, composites))
}

/// One render per model, in the order of `--models`.
type Renders = Vec<(ShadingModel, RgbaImage)>;

/// The renders in a row, each labelled with its model's name.
fn side_by_side(renders: &[(ShadingModel, RgbaImage)]) -> Result<RgbImage> {
    let panels: Vec<Panel<'_>> = renders
        .iter()
        .map(|(m, image)| Panel {
            label: m.name(),
            image,
        })
        .collect();
    Ok(arrange(&panels, Layout::Row, None)?)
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
fn table(pairs: &[Pair], reference: ShadingModel) -> String {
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
        out.push_str(&format!(
            "\n{:<24} {:>4} {:>11} {:>8.3} {:>8.3} {:>7} {:>7.2} {:>7.2} {:>7.2} {:>7.2} {:>7.4} {:>7.4}",
            format!("{} vs {reference}", p.test),
            m.max_difference,
            at,
            m.mean_absolute_error,
            m.rmse,
            psnr,
            m.over[0].percent,
            m.over[1].percent,
            m.over[2].percent,
            m.over[3].percent,
            p.flip_stats.mean,
            p.flip_stats.p95,
        ));
    }
    out.push_str(&format!(
        "\n({} of {} pixels counted; differences in 8-bit levels over R, G, B)",
        pairs.first().map_or(0, |p| p.metrics.counted_pixels),
        pairs
            .first()
            .map_or(0, |p| p.metrics.counted_pixels + p.metrics.masked_pixels),
    ));
    out
}
