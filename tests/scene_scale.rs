//! Scene files with many objects load in time proportional to their size.
//!
//! The benchmark is ignored by `cargo test`; run it with
//!
//!     cargo test --release --test scene_scale -- --ignored --nocapture
//!
//! It prints the time to parse and validate 5k, 10k, 20k and 100k
//! `[[object]]` tables (median of 3) and fails if the curve is far from
//! linear. The tests that always run check that error lines stay right
//! deep into a large file, which the line index must get right, and that
//! objects sharing a mesh, drawn as instances of one draw, give the very
//! pixels of one draw per object.

mod common;

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use glam::{Mat4, Vec3, Vec4};
use shadelab::gpu::{Overlay, RenderSettings, RenderedImage, Renderer, Timings};
use shadelab::loaders::file::{parse, FramingOptions, SceneFileError};
use shadelab::scene::{Light, LightKind, Material, Mesh, MeshSpec, Object, Scene};
use shadelab::shading::ShadingModel;

/// A scene with `count` objects, each a small built-in mesh with its own
/// transform and material, as a generated scene would have.
fn many_objects(count: usize) -> String {
    let mut text = String::from("[camera]\neye = [0, 0, 40]\n\n");
    let meshes = [
        "cube",
        "triangle",
        "uv-sphere:8x4",
        "icosphere:subdivisions=1",
    ];
    for i in 0..count {
        let (x, y) = ((i % 100) as f32 * 0.3 - 15.0, (i / 100) as f32 * 0.3 - 15.0);
        text.push_str(&format!(
            "[[object]]\nmesh = \"{}\"\ntranslate = [{x}, {y}, 0]\nscale = 0.1\n\
             [object.material]\ndiffuse = [0.{}, 0.5, 0.5]\nshininess = {}\n\n",
            meshes[i % meshes.len()],
            i % 10,
            i % 100,
        ));
    }
    text
}

#[test]
fn an_error_deep_in_a_large_file_names_its_line() {
    let count = 20_000;
    let mut text = many_objects(count);
    let line = text.lines().count() + 2;
    text.push_str("[[object]]\nmesh = \"dodecahedron\"\n");
    let err = parse(
        &text,
        Path::new("big.toml"),
        None,
        &FramingOptions::default(),
    )
    .unwrap_err();
    match &err {
        SceneFileError::Invalid { line: at, .. } => assert_eq!(*at, line - 1, "{err}"),
        other => panic!("expected an invalid-object error, got {other}"),
    }
    assert!(
        err.to_string().contains(&format!("object {}", count + 1)),
        "{err}"
    );
}

#[test]
#[ignore = "benchmark: run with --release -- --ignored --nocapture"]
fn scene_loading_is_linear() {
    let mut per_object = Vec::new();
    for count in [5_000, 10_000, 20_000, 100_000] {
        let text = many_objects(count);
        let mut times: Vec<f64> = (0..3)
            .map(|_| {
                let start = Instant::now();
                let scene = parse(
                    &text,
                    Path::new("bench.toml"),
                    None,
                    &FramingOptions::default(),
                )
                .expect("the generated scene parses");
                let seconds = start.elapsed().as_secs_f64();
                assert_eq!(scene.scene.objects.len(), count);
                seconds
            })
            .collect();
        times.sort_by(f64::total_cmp);
        let median = times[1];
        // The TOML parser alone, into an untyped table: the floor.
        let start = Instant::now();
        let table: toml::Table = toml::from_str(&text).expect("TOML");
        let toml_alone = start.elapsed().as_secs_f64();
        drop(table);
        println!(
            "{count:>7} objects, {:>5.1} MB: {median:>7.3} s ({:.2} us per object; \
             the TOML parser alone {toml_alone:.3} s)",
            text.len() as f64 / 1e6,
            median / count as f64 * 1e6
        );
        per_object.push(median / count as f64);
    }
    // Linear: the cost per object at 100k within 3x of that at 5k
    // (quadratic would make it 20x).
    let ratio = per_object[3] / per_object[0];
    assert!(
        ratio < 3.0,
        "cost per object grew {ratio:.1}x from 5k to 100k objects"
    );
}

/// A grid of small spheres, each with its own material, all drawing
/// `sphere` (one `Arc`) except a cube in the middle of the run; the last
/// row repeats the first at the same depth with other materials, so that
/// equal depths decide between objects (the earlier one must win).
fn instanced_grid(sphere: &Arc<Mesh>, cube: &Arc<Mesh>) -> Scene {
    let mut scene = common::scene_with(
        MeshSpec::Triangle,
        Material::default(),
        vec![
            Light::white(LightKind::Directional {
                direction: Vec3::new(-1.0, 1.0, 1.0),
            }),
            Light::white(LightKind::Point {
                position: Vec3::new(0.5, 0.5, 1.0),
            }),
        ],
    );
    scene.objects.clear();
    scene.options.two_sided = true;
    scene.background = Vec4::new(0.1, 0.1, 0.1, 1.0);
    let mut place = |mesh: &Arc<Mesh>, x: f32, y: f32, k: usize| {
        let colour = Vec3::new(
            0.1 + 0.07 * (k % 12) as f32,
            0.3,
            0.9 - 0.06 * (k % 13) as f32,
        );
        let material = Material::plastic(colour, (k * 7 % 128) as f32);
        let back = Material::plastic(Vec3::new(0.2, 0.8, 0.2), 10.0);
        let mut object = Object::new(Arc::clone(mesh), material);
        object.back_material = back;
        object.transform = Mat4::from_translation(Vec3::new(x, y, 0.0))
            * Mat4::from_scale(Vec3::splat(0.11))
            * Mat4::from_rotation_y(k as f32 * 0.3);
        scene.objects.push(object);
    };
    let side = 9;
    for k in 0..side * side {
        let (x, y) = ((k % side) as f32, (k / side) as f32);
        let mesh = if k == 40 { cube } else { sphere };
        place(mesh, -0.8 + 0.2 * x, -0.8 + 0.2 * y, k);
    }
    for k in 0..side {
        place(sphere, -0.8 + 0.2 * k as f32, -0.8, 1000 + k);
    }
    scene
}

/// The same scene with every object's mesh its own copy: nothing is shared,
/// so every object is prepared and drawn on its own.
fn unshared(scene: &Scene) -> Scene {
    let mut copy = scene.clone();
    for object in &mut copy.objects {
        object.mesh = Arc::new(Mesh::clone(&object.mesh));
    }
    copy
}

fn render_with(
    renderer: &mut Renderer,
    scene: &Scene,
    settings: &RenderSettings,
) -> (RenderedImage, Timings) {
    renderer.render(scene, settings).expect("render")
}

#[test]
fn objects_sharing_a_mesh_draw_as_instances_with_the_pixels_of_one_draw_each() {
    let sphere = Arc::new(
        MeshSpec::UvSphere {
            slices: 12,
            stacks: 7,
        }
        .build()
        .unwrap(),
    );
    let cube = Arc::new(MeshSpec::Cube.build().unwrap());
    let shared = instanced_grid(&sphere, &cube);
    let separate = unshared(&shared);
    let objects = shared.objects.len() as u32;
    common::with_renderer(|renderer| {
        for model in ShadingModel::EVERY {
            for overlay in [
                Overlay::NONE,
                Overlay {
                    wireframe: true,
                    ..Overlay::NONE
                },
                // Normals are drawn per object, also inside an instanced batch.
                Overlay {
                    normals: true,
                    ..Overlay::NONE
                },
            ] {
                let settings = RenderSettings {
                    width: 160,
                    height: 160,
                    shading: model,
                    overlay,
                    ..RenderSettings::default()
                };
                let (instanced, timings) = render_with(renderer, &shared, &settings);
                let (one_each, alone) = render_with(renderer, &separate, &settings);
                // Most of the image is covered, by objects of many colours.
                let background = [26, 26, 26, 255];
                let covered = instanced
                    .pixels
                    .chunks_exact(4)
                    .filter(|p| *p != background)
                    .count();
                assert!(
                    covered > 160 * 160 / 4,
                    "{model}: only {covered} pixels drawn"
                );
                // The spheres before the cube, the cube, the spheres after.
                assert_eq!(timings.draw_calls, 3, "{model}: shared draws");
                assert_eq!(alone.draw_calls, objects, "{model}: unshared draws");
                if instanced.pixels != one_each.pixels {
                    let name = format!("{model}-{overlay}");
                    common::save_comparison(
                        &format!("instanced_objects/{name}"),
                        settings.width,
                        settings.height,
                        &instanced.pixels,
                        &one_each.pixels,
                    );
                    panic!("{name}: instanced draws differ from one draw per object (images in target/test-output/instanced_objects)");
                }
            }
        }
    });
}

/// A wavy surface drawn twice in one mesh: the second copy has other
/// vertex colours and lies at exactly the same depths as the first, except
/// where x > 0.3, where it is nearer. With the cut between the copies,
/// every covered pixel is a depth tie between the halves (the first must
/// win) or a pixel where the second half is nearer (the second must win).
fn surface_drawn_twice(quads: u32) -> Mesh {
    let mut mesh = Mesh {
        positions: Vec::new(),
        normals: Vec::new(),
        indices: Vec::new(),
        colours: Vec::new(),
        texcoords: Default::default(),
    };
    let side = quads + 1;
    for (copy, colour) in [Vec3::new(1.0, 0.3, 0.3), Vec3::new(0.3, 0.4, 1.0)]
        .into_iter()
        .enumerate()
    {
        let base = mesh.positions.len() as u32;
        for j in 0..side {
            for i in 0..side {
                let x = -1.0 + 2.0 * i as f32 / quads as f32;
                let y = -1.0 + 2.0 * j as f32 / quads as f32;
                let z = 0.2 * (5.0 * x).sin() * (4.0 * y).cos();
                let nearer = if copy == 1 && x > 0.3 { 0.05 } else { 0.0 };
                let dx = (5.0 * x).cos() * (4.0 * y).cos();
                let dy = -0.8 * (5.0 * x).sin() * (4.0 * y).sin();
                mesh.positions.push(Vec3::new(x, y, z + nearer));
                mesh.normals.push(Vec3::new(-dx, -dy, 1.0).normalize());
                mesh.colours.push(colour);
            }
        }
        for j in 0..quads {
            for i in 0..quads {
                let at = base + j * side + i;
                mesh.indices
                    .extend([at, at + 1, at + side + 1, at, at + side + 1, at + side]);
            }
        }
    }
    mesh
}

#[test]
fn sort_last_over_two_devices_gives_the_pixels_of_one_bit_for_bit() {
    let surface = Arc::new(surface_drawn_twice(260));
    let mut ties = common::scene_with(MeshSpec::Triangle, Material::default(), Vec::new());
    ties.objects = vec![Object::new(surface, Material::plastic(Vec3::ONE, 30.0))];
    ties.lights = vec![Light::white(LightKind::Point {
        position: Vec3::new(-1.0, 1.0, 2.0),
    })];
    ties.background = Vec4::new(0.1, 0.1, 0.1, 1.0);
    // 89 instanced spheres and a cube: the cut falls inside a batch of
    // instances, and the grid's last row ties with its first.
    let sphere = Arc::new(
        MeshSpec::UvSphere {
            slices: 64,
            stacks: 32,
        }
        .build()
        .unwrap(),
    );
    let cube = Arc::new(MeshSpec::Cube.build().unwrap());
    let grid = instanced_grid(&sphere, &cube);
    common::with_renderer(|renderer| {
        if !renderer.add_sort_last_helper().expect("helper device") {
            eprintln!("skipped: the device is not a CPU device, which sort-last is for");
            return;
        }
        for (name, scene) in [("ties", &ties), ("instanced", &grid)] {
            for model in ShadingModel::EVERY {
                let settings = RenderSettings {
                    width: 160,
                    height: 160,
                    shading: model,
                    ..RenderSettings::default()
                };
                assert!(renderer.sorts_last(scene, &settings), "{name}: not split");
                let (one, one_timings) = render_with(renderer, scene, &settings);
                let (two, two_timings) = renderer
                    .render_sort_last(scene.clone(), &settings)
                    .expect("sort-last render");
                // Each half drew its own share: one more draw where the
                // cut splits a batch.
                assert_eq!(
                    two_timings.draw_calls,
                    one_timings.draw_calls + 1,
                    "{name} {model}: draws"
                );
                let background = [26, 26, 26, 255];
                let covered = one
                    .pixels
                    .chunks_exact(4)
                    .filter(|p| *p != background)
                    .count();
                assert!(
                    covered > 160 * 160 / 4,
                    "{name} {model}: {covered} pixels drawn"
                );
                if one.pixels != two.pixels {
                    let test = format!("sort_last/{name}-{model}");
                    common::save_comparison(&test, 160, 160, &two.pixels, &one.pixels);
                    panic!("{name} {model}: two devices differ from one (images in target/test-output/sort_last)");
                }
            }
        }
    });
}
