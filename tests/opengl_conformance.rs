//! Conformance: shadelab's Vulkan renders against OpenGL itself (Mesa's
//! compatibility-profile fixed function, and a GLSL 1.20 port of GL's
//! equation reading GL's own light and material state), scene by scene,
//! pixel by pixel. Each scene aims at one piece of GL state or one
//! interaction. gouraud, interpolation and GL's flat are compared with the
//! fixed function; phong with the per-fragment GLSL.
//!
//! Tolerance: at least 99.9 % of the compared pixels within 1 level (of
//! 255) in every channel, and none more than 2 levels off. Both sides
//! compute in f32 but not in the same order, so a value near a rounding
//! boundary can round either way (1 level); a wrong term, transform or
//! state shows up as many levels on many pixels.
//!
//! How edges are found: every scene has a background of alpha 0 and
//! materials of alpha 1, so alpha tells coverage in both images. A pixel is
//! compared when it and its eight neighbours are covered in both images;
//! the one-pixel ring along every silhouette is left out (there the two
//! rasterisers' sub-pixel snapping of vertices may decide coverage
//! differently). Interior triangle edges are compared like any pixel. Away
//! from the ring, a pixel covered in one image and not the other counts as
//! a failure (`coverage`).
//!
//! On a failure the scene's actual (Vulkan), expected (OpenGL) and
//! difference (x16) PNGs are written under `target/test-output/
//! opengl_conformance/<scene>-<model>/`. `cargo test --test
//! opengl_conformance -- --nocapture` prints the per-scene and per-model
//! numbers the README quotes.

mod common;

use std::collections::BTreeMap;

use common::{diff_image, max_channel_diff, render, save, scene_with, with_renderer};
use glam::Vec3;
use shadelab::gpu::RenderedImage;
use shadelab::opengl::{GlModel, OpenGl};
use shadelab::scene::{Light, LightKind, Material, MeshSpec, Scene};
use shadelab::shading::ShadingModel;

/// Share of compared pixels that must be within 1 level.
const WITHIN_ONE: f64 = 0.999;
/// No compared pixel may be further off than this.
const MAX_DIFF: u8 = 2;

/// One scene and the models it is compared in.
struct Case {
    name: &'static str,
    scene: Scene,
    width: u32,
    height: u32,
    models: Vec<ShadingModel>,
}

/// How one render compared.
#[derive(Clone, Copy, Debug, Default)]
struct Stats {
    compared: usize,
    within_one: usize,
    over_two: usize,
    max_diff: u8,
    max_at: (u32, u32),
    coverage: usize,
}

impl Stats {
    fn share_within_one(&self) -> f64 {
        self.within_one as f64 / self.compared.max(1) as f64
    }

    fn passes(&self) -> bool {
        self.compared > 0
            && self.coverage == 0
            && self.max_diff <= MAX_DIFF
            && self.share_within_one() >= WITHIN_ONE
    }

    fn add(&mut self, o: &Stats) {
        self.compared += o.compared;
        self.within_one += o.within_one;
        self.over_two += o.over_two;
        self.coverage += o.coverage;
        self.max_diff = self.max_diff.max(o.max_diff);
    }
}

fn covered(image: &RenderedImage, x: i64, y: i64) -> bool {
    if x < 0 || y < 0 || x >= i64::from(image.width) || y >= i64::from(image.height) {
        return false;
    }
    image.pixels[(y as usize * image.width as usize + x as usize) * 4 + 3] != 0
}

/// Compares per the rule in the file's documentation.
fn compare(actual: &RenderedImage, expected: &RenderedImage) -> Stats {
    let mut s = Stats::default();
    for y in 0..i64::from(actual.height) {
        for x in 0..i64::from(actual.width) {
            let near_silhouette = (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    !covered(actual, x + dx, y + dy) || !covered(expected, x + dx, y + dy)
                })
            });
            if near_silhouette {
                // Covered in one and not the other, with a neighbourhood
                // entirely covered or entirely empty in both, is a coverage
                // failure rather than an edge.
                let ring = |img: &RenderedImage| {
                    (-1..=1).all(|dy| (-1..=1).all(|dx| covered(img, x + dx, y + dy)))
                };
                let empty = |img: &RenderedImage| {
                    (-1..=1).all(|dy| (-1..=1).all(|dx| !covered(img, x + dx, y + dy)))
                };
                if (ring(actual) && empty(expected)) || (empty(actual) && ring(expected)) {
                    s.coverage += 1;
                }
                continue;
            }
            let i = y as usize * actual.width as usize + x as usize;
            let d = max_channel_diff(&actual.pixels, &expected.pixels, i);
            s.compared += 1;
            if d <= 1 {
                s.within_one += 1;
            }
            if d > 2 {
                s.over_two += 1;
            }
            if d > s.max_diff {
                s.max_diff = d;
                s.max_at = (x as u32, y as u32);
            }
        }
    }
    s
}

fn run(cases: Vec<Case>) {
    let mut opengl = OpenGl::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("OpenGL: {}", opengl.renderer());
    let mut failures = Vec::new();
    let mut per_model: BTreeMap<String, Stats> = BTreeMap::new();
    with_renderer(|renderer| {
        for case in &cases {
            for &model in &case.models {
                let gl_model = GlModel::counterpart(model)
                    .unwrap_or_else(|| panic!("{model} has no OpenGL counterpart"));
                let expected = opengl
                    .render(&case.scene, case.width, case.height, gl_model)
                    .unwrap_or_else(|e| panic!("{}: OpenGL: {e}", case.name));
                let actual = render(renderer, &case.scene, case.width, case.height, model);
                let s = compare(&actual, &expected);
                let label = format!("{model} vs {gl_model}");
                eprintln!(
                    "{:<28} {label:<30} compared {:>6}  max {:>3} at {:?}  within 1: {:>8.4} %  over 2: {}  coverage: {}",
                    case.name,
                    s.compared,
                    s.max_diff,
                    s.max_at,
                    100.0 * s.share_within_one(),
                    s.over_two,
                    s.coverage
                );
                per_model.entry(label).or_default().add(&s);
                if !s.passes() || std::env::var_os("CONFORMANCE_SAVE").is_some() {
                    let dir = format!("opengl_conformance/{}-{model}", case.name);
                    let (w, h) = (case.width, case.height);
                    save(&dir, "actual.png", w, h, &actual.pixels);
                    save(&dir, "expected.png", w, h, &expected.pixels);
                    let p = save(
                        &dir,
                        "diff.png",
                        w,
                        h,
                        &diff_image(&actual.pixels, &expected.pixels),
                    );
                    failures.push(format!(
                        "{} ({model}): {s:?}; images in {}",
                        case.name,
                        p.display()
                    ));
                }
            }
        }
    });
    for (label, s) in &per_model {
        eprintln!(
            "TOTAL {label:<30} pixels {:>7}  max difference {}  within 1 level {:.4} %",
            s.compared,
            s.max_diff,
            100.0 * s.share_within_one()
        );
    }
    assert!(
        failures.is_empty(),
        "scenes off OpenGL:\n{}",
        failures.join("\n")
    );
}

const ALL_GL: [ShadingModel; 3] = [
    ShadingModel::Gouraud,
    ShadingModel::Interpolation,
    ShadingModel::Phong,
];

fn sphere(lights: Vec<Light>, material: Material) -> Scene {
    let mut scene = scene_with(
        MeshSpec::UvSphere {
            slices: 24,
            stacks: 12,
        },
        material,
        lights,
    );
    scene.options.global_ambient = Vec3::splat(0.1);
    scene
}

fn grey(shininess: f32) -> Material {
    Material {
        ambient: Vec3::new(0.3, 0.25, 0.2),
        diffuse: Vec3::new(0.7, 0.6, 0.5),
        specular: Vec3::new(0.6, 0.6, 0.6),
        emission: Vec3::ZERO,
        shininess,
        alpha: 1.0,
    }
}

fn case(name: &'static str, scene: Scene, models: &[ShadingModel]) -> Case {
    Case {
        name,
        scene,
        width: 96,
        height: 80,
        models: models.to_vec(),
    }
}

fn light_kinds() -> Vec<Case> {
    vec![
        case(
            "directional",
            sphere(
                vec![Light::white(LightKind::Directional {
                    direction: Vec3::new(-1.0, 1.0, 1.5),
                })],
                grey(20.0),
            ),
            &ALL_GL,
        ),
        case(
            "point",
            sphere(
                vec![Light::white(LightKind::Point {
                    position: Vec3::new(1.5, 1.0, 2.0),
                })],
                grey(20.0),
            ),
            &ALL_GL,
        ),
    ]
}

#[test]
fn fixed_function_and_glsl_agree_with_shadelab() {
    let cases = light_kinds();
    run(cases);
}
