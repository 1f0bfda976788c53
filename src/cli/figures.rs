//! `shadelab figures`: the course notes' figures, one PNG each, and a
//! gallery page.

use super::exit::outln;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context as _, Result};

use super::FiguresArgs;
use shadelab::compare::figures::{catalogue, compose, profile_panel, Source, PANELS};
use shadelab::compare::from_render;
use shadelab::compare::html::{gallery, GalleryEntry};
use shadelab::gpu::{Context, Overlay, RenderSettings, Renderer};
use shadelab::scene::Scene;
use shadelab::shading::ShadingModel;

pub const EXAMPLES: &str = "\
Examples:
  shadelab figures                                   ./figures/index.html and one PNG per figure
  shadelab figures --out-dir lecture --size 480x480 --samples 1

Writes FIGURE.png (labelled composite), panels/FIGURE-N-LABEL.png (each panel
alone, for the page's sliders) and index.html (captions, sliders) into
--out-dir, one FIGURE for each of:
  diffuse-ambient              diffuse, ambient, and their sum
  shininess                    the shininess exponent from 0.5 to 160
  components                   ambient + diffuse + specular = final
  flat-snowman                 flat shading
  mach-bands                   Mach bands, wide and narrow steps
  mach-bands-cylinder          Mach bands on a flat-shaded cylinder, with its profile
  interpolation-vs-gouraud     interpolation versus Gouraud shading
  normals-at-a-shared-edge     the normals each of them uses at a shared edge, drawn
  gouraud-vs-phong             Gouraud versus Phong shading
  gouraud-vs-phong-wireframe   the same, with the mesh drawn over it
  scanline-profile             intensity along the row through the highlight
  highlight-closeup            close-up of the highlight
  texture-highlight            a checker texture hides Gouraud's highlight under
                               single colour; separate specular shows it
  spotlight                    a spotlight that misses every vertex
  blinn-vs-phong               Blinn's half vector versus Phong's reflection vector
  flat-vs-gl-flat              the notes' flat shading versus OpenGL's GL_FLAT";

pub fn run(args: FiguresArgs) -> Result<ExitCode> {
    let start = Instant::now();
    let (width, height) = args.size;
    // Checked first, before the out-dir is made or the scenes are built
    // (building them alone takes seconds at a large size): every panel is
    // kept until its figure is composed, twice with --overlay (the plain
    // render for the profiles), and a figure's composite as large again:
    // about 12 bytes per pixel of every panel.
    let total = PANELS;
    let pixels = u64::from(width) * u64::from(height);
    super::memory::check(
        pixels.saturating_mul(12).saturating_mul(total as u64),
        &format!("{total} panels of {width}x{height}"),
    )?;
    super::out_dir::prepare(&args.out_dir)?;
    super::out_dir::prepare_sub(&args.out_dir, "panels")?;
    let figures = catalogue(width, height);
    let mut written = vec!["index.html".to_string()];
    for figure in &figures {
        written.push(format!("{}.png", figure.name));
        written
            .extend((0..figure.panels.len()).map(|i| format!("panels/{}", figure.panel_file(i))));
    }
    super::out_dir::check_planned(&args.out_dir, &written)?;

    debug_assert_eq!(figures.iter().map(|f| f.panels.len()).sum::<usize>(), total);
    let context = Context::new(&args.device.options())?;
    let counts = context.validation_counts();
    let mut renderer = Renderer::new(context)?;
    renderer.check_settings(&RenderSettings {
        width,
        height,
        samples: args.samples,
        srgb: false,
        shading: ShadingModel::Phong,
        overlay: args.overlay,
    })?;
    let bar = super::progress::bar(total as u64);
    // Every rendered panel of every figure in one batch, so each image is
    // converted while the next renders.
    let settings = |model: ShadingModel, overlay: Overlay| RenderSettings {
        width,
        height,
        samples: args.samples,
        srgb: false,
        shading: model,
        overlay,
    };
    let jobs: Vec<(&Scene, RenderSettings)> = figures
        .iter()
        .flat_map(|f| &f.panels)
        .filter_map(|panel| match &panel.source {
            Source::Render { scene, model } => Some((&**scene, settings(*model, args.overlay))),
            Source::Overlaid {
                scene,
                model,
                overlay,
            } => Some((&**scene, settings(*model, *overlay))),
            Source::Image(_) | Source::Profile { .. } => None,
        })
        .collect();
    // A profile reads its panels' plain renders, whatever --overlay says.
    let plain_jobs: Vec<(&Scene, RenderSettings)> = figures
        .iter()
        .flat_map(|f| &f.panels)
        .filter_map(|panel| match &panel.source {
            Source::Render { scene, model } if args.overlay != Overlay::NONE => {
                Some((&**scene, settings(*model, Overlay::NONE)))
            }
            _ => None,
        })
        .collect();
    let plain_count = plain_jobs.len();
    let mut rendered = Vec::with_capacity(jobs.len());
    let mut plain = Vec::with_capacity(plain_count);
    let total_jobs = jobs.len();
    renderer
        .render_many(
            jobs.into_iter().chain(plain_jobs),
            |i, image, _| -> Result<()> {
                if i < total_jobs {
                    rendered.push(from_render(image));
                    bar.inc(1);
                } else {
                    plain.push(from_render(image));
                }
                Ok(())
            },
        )
        .context("cannot render the figures")?;
    // Figures reads no file: nothing of the last run is kept as an input.
    let mut out = super::out_dir::start_run(&args.out_dir, &written, &Vec::new())?;
    let mut rendered = rendered.into_iter();
    let mut plain = plain.into_iter();
    let mut entries = Vec::new();
    for figure in &figures {
        let mut images = Vec::new();
        // The images a profile measures: plain renders, in panel order.
        let mut measured = Vec::new();
        let labels: Vec<&str> = figure.panels.iter().map(|p| p.label.as_str()).collect();
        for panel in &figure.panels {
            let (shown, clean) = match &panel.source {
                Source::Render { .. } => {
                    let shown = rendered
                        .next()
                        .context("render_many hands on one image per job")?;
                    let clean = if plain_count > 0 {
                        plain.next().context("one plain render per panel")?
                    } else {
                        shown.clone()
                    };
                    (shown, clean)
                }
                Source::Overlaid { .. } => {
                    let shown = rendered
                        .next()
                        .context("render_many hands on one image per job")?;
                    (shown.clone(), shown)
                }
                Source::Image(image) => {
                    bar.inc(1);
                    (image.clone(), image.clone())
                }
                Source::Profile { of, line, scene } => {
                    bar.inc(1);
                    let plot =
                        profile_panel(of, *line, scene, &labels, &measured, (width, height))?;
                    (plot.clone(), plot)
                }
            };
            images.push(shown);
            measured.push(clean);
        }
        let (composite, panels) = compose(figure, images)?;
        let file = format!("{}.png", figure.name);
        out.save_rgb(&file, &composite)?;
        let mut panel_files = Vec::new();
        for (i, image) in panels.iter().enumerate() {
            let name = figure.panel_file(i);
            out.save_rgba(&format!("panels/{name}"), image)?;
            panel_files.push((figure.panels[i].label.clone(), format!("panels/{name}")));
        }
        entries.push(GalleryEntry {
            title: figure.title.to_string(),
            notes_figure: figure.notes_figure.to_string(),
            caption: figure.caption.to_string(),
            image: file,
            panels: panel_files,
            comparison: figure.comparison,
        });
    }
    bar.finish_and_clear();
    drop(renderer);
    let command = format!(
        "shadelab figures --size {width}x{height} --samples {}",
        args.samples
    );
    out.write_bytes("index.html", gallery(&entries, &command).as_bytes())?;
    outln!(
        "wrote {} figures ({total} panels, {width}x{height}) and {} in {:.1} s",
        entries.len(),
        args.out_dir.join("index.html").display(),
        start.elapsed().as_secs_f64()
    );
    Ok(super::validation_status(&counts))
}
