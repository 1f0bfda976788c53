//! The OpenGL state beyond the light model (separate specular colour, GL's
//! flat shading, colour material, normal rescaling, transform lists,
//! eye-space lights, culling and winding, GL's defaults, the spot cone
//! boundary): GPU renders against the CPU reference renderer, and the
//! properties of each rule that hold whatever the equation's details.
//!
//! Tolerance against the reference, as in tests/gpu_vs_reference.rs: at
//! most 2 levels (of 255) in any channel and at most 1% of the compared
//! pixels more than 1 level off, skipping pixels within 0.05 px of a
//! triangle edge (there the two rasterisers may pick different triangles).

mod common;

use common::{compare_with_reference, render, save, scene_with, with_renderer};
use glam::{Mat4, Vec3};
use shadelab::gpu::{RenderedImage, Renderer};
use shadelab::reference;
use shadelab::scene::{Light, LightKind, Material, MeshSpec, Scene};
use shadelab::shading::ShadingModel;

const EDGE_MARGIN: f64 = 0.05;
const TOLERANCE: u8 = 2;

fn check_with(
    renderer: &mut Renderer,
    test: &str,
    scene: &Scene,
    size: (u32, u32),
    model: ShadingModel,
) -> RenderedImage {
    let (width, height) = size;
    let gpu = render(renderer, scene, width, height, model);
    let cpu = reference::render(scene, width, height, model);
    let c = compare_with_reference(test, &gpu, &cpu, EDGE_MARGIN, TOLERANCE);
    eprintln!("{test}: {c:?}");
    assert!(
        c.covered > (width * height / 10) as usize,
        "{test}: too few covered pixels compared: {c:?}"
    );
    assert_eq!(c.coverage_mismatches, 0, "{test}: coverage differs: {c:?}");
    assert!(
        c.max_diff <= TOLERANCE,
        "{test}: max difference {} at {:?} exceeds {TOLERANCE}: {c:?}",
        c.max_diff,
        c.max_at
    );
    assert!(
        c.over_one * 100 <= c.compared,
        "{test}: more than 1% of pixels off by more than 1 level: {c:?}"
    );
    gpu
}

/// Pixels of `a` and `b` whose largest channel difference exceeds `levels`,
/// and the largest difference.
fn differing(a: &RenderedImage, b: &RenderedImage, levels: u8) -> (usize, u8) {
    let mut count = 0;
    let mut max = 0;
    for (p, q) in a.pixels.chunks_exact(4).zip(b.pixels.chunks_exact(4)) {
        let d = (0..4).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
        max = max.max(d);
        count += usize::from(d > levels);
    }
    (count, max)
}

fn save_pair(test: &str, a: &RenderedImage, b: &RenderedImage) {
    save(test, "a.png", a.width, a.height, &a.pixels);
    save(test, "b.png", b.width, b.height, &b.pixels);
}

/// Three bright lights of each kind on a shiny torus: many vertices where
/// diffuse + specular saturates and a neighbour's does not, which is where
/// the two colour-control rules part.
fn bright_torus() -> Scene {
    let lights = vec![
        Light {
            diffuse: Vec3::new(0.9, 0.5, 0.3),
            ..Light::white(LightKind::Directional {
                direction: Vec3::new(-1.0, 1.0, 1.0),
            })
        },
        Light {
            diffuse: Vec3::new(0.3, 0.8, 0.4),
            attenuation: [0.6, 0.1, 0.02],
            ..Light::white(LightKind::Point {
                position: Vec3::new(2.0, -1.0, 2.5),
            })
        },
        Light {
            diffuse: Vec3::new(0.3, 0.4, 0.9),
            ..Light::white(LightKind::Spot {
                position: Vec3::new(0.0, 2.0, 3.0),
                direction: Vec3::new(0.0, -0.6, -1.0),
                cutoff_degrees: 35.0,
                exponent: 2.0,
            })
        },
    ];
    let mut scene = scene_with(
        MeshSpec::Torus {
            major_segments: 24,
            minor_segments: 12,
            major_radius: 1.0,
            minor_radius: 0.4,
        },
        Material::plastic(Vec3::new(0.7, 0.5, 0.4), 12.0),
        lights,
    );
    scene.objects[0].transform = Mat4::from_rotation_x(0.9);
    scene.options.global_ambient = Vec3::splat(0.15);
    scene
}

#[test]
fn separate_specular_gouraud_matches_the_reference_and_changes_the_picture() {
    let mut scene = bright_torus();
    with_renderer(|r| {
        let single = check_with(
            r,
            "single_colour_gouraud",
            &scene,
            (160, 120),
            ShadingModel::Gouraud,
        );
        scene.options.separate_specular = true;
        let separate = check_with(
            r,
            "separate_specular_gouraud",
            &scene,
            (160, 120),
            ShadingModel::Gouraud,
        );
        for model in [ShadingModel::Flat, ShadingModel::Interpolation] {
            check_with(
                r,
                &format!("separate_specular_{model}"),
                &scene,
                (160, 120),
                model,
            );
        }
        scene.options.two_sided = true;
        check_with(
            r,
            "separate_specular_two_sided_gouraud",
            &scene,
            (160, 120),
            ShadingModel::Gouraud,
        );
        // Not a vacuous switch: per vertex the rules differ visibly.
        let (count, max) = differing(&single, &separate, 4);
        eprintln!("single vs separate gouraud: {count} pixels over 4 levels, max {max}");
        if count < 50 {
            save_pair("separate_specular_changes", &single, &separate);
        }
        assert!(
            count >= 50 && max >= 10,
            "separate specular barely changes gouraud: {count} pixels, max {max}"
        );
    });
}

#[test]
fn separate_specular_changes_nothing_per_pixel() {
    // Per pixel, clamp(clamp(p) + clamp(s)) = clamp(p + s) for p, s >= 0:
    // shown on the GPU, not assumed.
    let mut scene = bright_torus();
    with_renderer(|r| {
        let single = render(r, &scene, 160, 120, ShadingModel::Phong);
        scene.options.separate_specular = true;
        let separate = render(r, &scene, 160, 120, ShadingModel::Phong);
        let (count, max) = differing(&single, &separate, 1);
        if max > 1 {
            save_pair("separate_specular_per_pixel", &single, &separate);
        }
        assert!(
            count == 0 && max <= 1,
            "phong with and without separate specular: {count} pixels over 1 level, max {max}"
        );
    });
}
