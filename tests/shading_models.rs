//! What distinguishes the four shading models, as a user sees it.

mod common;

use common::{max_channel_diff, render, save, scene_with, with_renderer};
use glam::Vec3;
use shadelab::gpu::RenderedImage;
use shadelab::reference;
use shadelab::scene::{Light, LightKind, Material, MeshSpec};
use shadelab::shading::ShadingModel;

/// A sphere with a sharp highlight from a light beside the eye.
fn highlight_scene(slices: u32, stacks: u32) -> shadelab::scene::Scene {
    let material = Material::plastic(Vec3::new(0.6, 0.2, 0.2), 80.0);
    let light = Light::white(LightKind::Directional {
        direction: Vec3::new(0.4, 0.5, 1.0),
    });
    scene_with(MeshSpec::UvSphere { slices, stacks }, material, vec![light])
}

/// Largest and mean channel difference over pixels covered in both images.
fn difference(a: &RenderedImage, b: &RenderedImage) -> (u8, f64) {
    let mut max = 0;
    let mut sum = 0.0;
    let mut n = 0usize;
    for i in 0..(a.width * a.height) as usize {
        if a.pixels[i * 4 + 3] == 0 || b.pixels[i * 4 + 3] == 0 {
            continue;
        }
        let d = max_channel_diff(&a.pixels, &b.pixels, i);
        max = max.max(d);
        sum += f64::from(d);
        n += 1;
    }
    (max, sum / n.max(1) as f64)
}

/// Gouraud interpolates the colours of a coarse sphere's vertices and
/// loses the highlight that Phong shading finds between them; on a fine
/// sphere the two converge. Measured on lavapipe (shininess 80, 256x256):
/// coarse (10x6 sphere) max 204 levels, mean 12.6; fine (256x128) max 9,
/// mean 0.12.
#[test]
fn gouraud_and_phong_differ_on_a_coarse_sphere_and_converge_on_a_fine_one() {
    let (coarse, fine) = with_renderer(|r| {
        let diff_at = |r: &mut _, slices, stacks| {
            let scene = highlight_scene(slices, stacks);
            let gouraud = render(r, &scene, 256, 256, ShadingModel::Gouraud);
            let phong = render(r, &scene, 256, 256, ShadingModel::Phong);
            save(
                "gouraud_vs_phong",
                &format!("gouraud_{slices}.png"),
                256,
                256,
                &gouraud.pixels,
            );
            save(
                "gouraud_vs_phong",
                &format!("phong_{slices}.png"),
                256,
                256,
                &phong.pixels,
            );
            difference(&gouraud, &phong)
        };
        (diff_at(r, 10, 6), diff_at(r, 256, 128))
    });
    eprintln!(
        "coarse: max {} mean {:.3}; fine: max {} mean {:.3}",
        coarse.0, coarse.1, fine.0, fine.1
    );
    assert!(
        coarse.0 >= 100,
        "coarse sphere: gouraud and phong should differ by >= 100 levels, got {coarse:?}"
    );
    assert!(
        coarse.1 >= 5.0,
        "coarse sphere: mean difference should be >= 5 levels, got {coarse:?}"
    );
    assert!(
        fine.0 <= 12,
        "fine sphere: max difference should be <= 12 levels, got {fine:?}"
    );
    assert!(
        fine.1 <= 0.25,
        "fine sphere: mean difference should be <= 0.25 levels, got {fine:?}"
    );
}

/// The notes' classic: a narrow spotlight aimed at the middle of one large
/// triangle reaches none of its vertices. Gouraud interpolates three black
/// vertices; Phong lights the spot.
#[test]
fn spotlight_between_the_vertices_is_missed_by_gouraud_and_found_by_phong() {
    let material = Material {
        ambient: Vec3::ZERO,
        ..Material::plastic(Vec3::splat(0.8), 20.0)
    };
    // The triangle (-1,-1), (1,-1), (0,1) has its centroid at (0, -1/3).
    let centre = Vec3::new(0.0, -1.0 / 3.0, 0.0);
    let spot = LightKind::Spot {
        position: centre + Vec3::Z,
        direction: -Vec3::Z,
        cutoff_degrees: 15.0,
        exponent: 2.0,
    };
    let scene = scene_with(MeshSpec::Triangle, material, vec![Light::white(spot)]);
    let (size, (gouraud, phong)) = (
        201,
        with_renderer(|r| {
            (
                render(r, &scene, 201, 201, ShadingModel::Gouraud),
                render(r, &scene, 201, 201, ShadingModel::Phong),
            )
        }),
    );
    save("spotlight", "gouraud.png", size, size, &gouraud.pixels);
    save("spotlight", "phong.png", size, size, &phong.pixels);
    // Where the centroid lands on screen.
    let clip = scene.camera.projection(1.0) * scene.camera.view() * centre.extend(1.0);
    let to_pixel = |ndc: f32| ((ndc + 1.0) * 0.5 * size as f32) as u32;
    let (x, y) = (to_pixel(clip.x / clip.w), to_pixel(clip.y / clip.w));
    for dy in 0..5 {
        for dx in 0..5 {
            let g = gouraud.pixel(x + dx - 2, y + dy - 2);
            assert_eq!(
                &g[..3],
                &[0, 0, 0],
                "gouraud must be black under the spot near ({x},{y}), got {g:?}"
            );
        }
    }
    let p = phong.pixel(x, y);
    assert!(
        p[0] > 200,
        "phong must light the spot at ({x},{y}), got {p:?}"
    );
}

/// Flat shading: every pixel of a triangle has one colour, bit for bit.
#[test]
fn flat_gives_each_triangle_one_colour() {
    let material = Material::plastic(Vec3::new(0.3, 0.6, 0.9), 30.0);
    let light = Light::white(LightKind::Point {
        position: Vec3::new(1.0, 1.5, 2.0),
    });
    let scene = scene_with(
        MeshSpec::Icosphere { subdivisions: 2 },
        material,
        vec![light],
    );
    let image = with_renderer(|r| render(r, &scene, 240, 240, ShadingModel::Flat));
    save("flat", "flat.png", 240, 240, &image.pixels);
    let cpu = reference::render(&scene, 240, 240, ShadingModel::Flat);
    let mut colours: std::collections::HashMap<(usize, usize), [u8; 4]> = Default::default();
    let mut checked = 0;
    for y in 0..240 {
        for x in 0..240 {
            let i = cpu.index(x, y);
            let Some(triangle) = cpu.coverage[i] else {
                continue;
            };
            if cpu.edge_distance[i] < 0.5 {
                continue;
            }
            let c = image.pixel(x, y);
            let first = *colours.entry(triangle).or_insert(c);
            assert_eq!(
                first, c,
                "triangle {triangle:?} has two colours, at ({x},{y})"
            );
            checked += 1;
        }
    }
    assert!(
        colours.len() >= 40 && checked > 10_000,
        "{} triangles, {checked} pixels checked",
        colours.len()
    );
    let distinct: std::collections::HashSet<_> = colours.values().collect();
    assert!(
        distinct.len() >= 20,
        "triangles facing different ways differ: {} colours",
        distinct.len()
    );
}

/// Interpolation shading lights the corners of a face-normal triangle, so
/// with a point light close to the surface the colour varies inside it
/// (flat would be constant).
#[test]
fn interpolation_varies_inside_a_triangle_under_a_near_point_light() {
    let material = Material::plastic(Vec3::splat(0.8), 10.0);
    let light = Light::white(LightKind::Point {
        position: Vec3::new(-0.8, -0.8, 0.3),
    });
    let scene = scene_with(MeshSpec::Triangle, material, vec![light]);
    let (interp, flat) = with_renderer(|r| {
        (
            render(r, &scene, 160, 160, ShadingModel::Interpolation),
            render(r, &scene, 160, 160, ShadingModel::Flat),
        )
    });
    save(
        "interpolation",
        "interpolation.png",
        160,
        160,
        &interp.pixels,
    );
    let covered = |img: &RenderedImage| -> std::collections::HashSet<[u8; 4]> {
        img.pixels
            .chunks_exact(4)
            .filter(|p| p[3] != 0)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .collect()
    };
    let varied = covered(&interp).len();
    assert!(
        varied > 50,
        "interpolation: expected many colours inside the triangle, got {varied}"
    );
    assert_eq!(
        covered(&flat).len(),
        1,
        "flat: one colour for the one triangle"
    );
}

/// The same scene rendered twice gives the same bytes.
#[test]
fn renders_are_deterministic() {
    let scene = highlight_scene(32, 16);
    for model in ShadingModel::ALL {
        let (a, b) = with_renderer(|r| {
            (
                render(r, &scene, 97, 89, model),
                render(r, &scene, 97, 89, model),
            )
        });
        assert!(a == b, "{model}: two renders differ");
    }
}
