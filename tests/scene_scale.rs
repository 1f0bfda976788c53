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
//! pixels of one draw per object, and that a glTF file's nodes share their
//! mesh and are lit as when each was baked into a copy of it.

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

/// A `.gltf` of one mesh placed by `nodes.len()` nodes (each a column-major
/// matrix), its buffer embedded.
fn gltf_of_nodes(mesh: &Mesh, nodes: &[Mat4]) -> String {
    use base64::Engine as _;
    let mut bytes = Vec::new();
    for p in &mesh.positions {
        bytes.extend(p.to_array().iter().flat_map(|c| c.to_le_bytes()));
    }
    for n in &mesh.normals {
        bytes.extend(n.to_array().iter().flat_map(|c| c.to_le_bytes()));
    }
    for i in &mesh.indices {
        bytes.extend(i.to_le_bytes());
    }
    let (count, vec3) = (mesh.positions.len(), mesh.positions.len() * 12);
    let (lo, hi) = mesh.positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let nodes: Vec<String> = nodes
        .iter()
        .map(|m| format!("{{\"mesh\": 0, \"matrix\": {:?}}}", m.to_cols_array()))
        .collect();
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0,
  "scenes": [{{"nodes": {list:?}}}],
  "nodes": [{nodes}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}}, "indices": 2}}]}}],
  "buffers": [{{"byteLength": {len}, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": {vec3}}},
    {{"buffer": 0, "byteOffset": {vec3}, "byteLength": {vec3}}},
    {{"buffer": 0, "byteOffset": {two}, "byteLength": {index_bytes}}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": {count}, "type": "VEC3", "min": {lo:?}, "max": {hi:?}}},
    {{"bufferView": 1, "componentType": 5126, "count": {count}, "type": "VEC3"}},
    {{"bufferView": 2, "componentType": 5125, "count": {indices}, "type": "SCALAR"}}]}}"#,
        list = (0..nodes.len()).collect::<Vec<_>>(),
        nodes = nodes.join(", "),
        len = bytes.len(),
        data = base64::engine::general_purpose::STANDARD.encode(&bytes),
        two = 2 * vec3,
        index_bytes = mesh.indices.len() * 4,
        indices = mesh.indices.len(),
        lo = lo.to_array(),
        hi = hi.to_array(),
    )
}

#[test]
fn gltf_nodes_sharing_a_mesh_draw_as_instances_lit_as_baked_copies() {
    use shadelab::loaders::load::{model_scene, LoadOptions};
    use shadelab::scene::NormalMode;
    let sphere = MeshSpec::UvSphere {
        slices: 12,
        stacks: 7,
    }
    .build()
    .unwrap();
    // A 6x6 grid of turned, unevenly scaled spheres (the normals must be
    // renormalised), then one mirrored by a negative scale.
    let mut nodes: Vec<Mat4> = (0..36)
        .map(|i| {
            let (x, y) = ((i % 6) as f32 - 2.5, (i / 6) as f32 - 2.5);
            Mat4::from_translation(Vec3::new(x, y, 0.0))
                * Mat4::from_rotation_y(0.2 * i as f32)
                * Mat4::from_scale(Vec3::new(0.45, 0.3, 0.2 + 0.01 * i as f32))
        })
        .collect();
    nodes.push(
        Mat4::from_translation(Vec3::new(0.0, 3.3, 0.0))
            * Mat4::from_scale(Vec3::new(-0.4, 0.4, 0.4)),
    );
    let dir = common::command::scratch("scene_scale", "gltf_nodes");
    let path = dir.join("nodes.gltf");
    std::fs::write(&path, gltf_of_nodes(&sphere, &nodes)).unwrap();
    let mut scene = model_scene(&path, &LoadOptions::default())
        .expect("the model loads")
        .scene;
    assert_eq!(scene.objects.len(), nodes.len());
    // Without the scene's GL_NORMALIZE, only the objects' own renormalise.
    scene.options.normals = NormalMode::None;
    let shared = &scene.objects[0].mesh;
    for (object, node) in scene.objects.iter().zip(&nodes).take(36) {
        assert!(
            Arc::ptr_eq(&object.mesh, shared),
            "a node's mesh was copied"
        );
        assert_eq!(object.transform, *node);
    }
    let mirrored = scene.objects.last().unwrap();
    assert!(!Arc::ptr_eq(&mirrored.mesh, shared), "the mirror is baked");
    assert_eq!(mirrored.transform, Mat4::IDENTITY);
    // The same scene with every node baked into a copy of the mesh (unit
    // normals in world space), drawn under GL_NORMALIZE as the loader asks
    // for the nodes it does not bake.
    let mut baked = scene.clone();
    for object in &mut baked.objects {
        if object.transform == Mat4::IDENTITY {
            continue;
        }
        let mut mesh = Mesh::default();
        mesh.append_transformed(&object.mesh, object.transform);
        object.mesh = Arc::new(mesh);
        object.transform = Mat4::IDENTITY;
        object.state.normals = Some(NormalMode::Normalize);
    }
    common::with_renderer(|renderer| {
        for model in ShadingModel::EVERY {
            let settings = RenderSettings {
                width: 192,
                height: 192,
                shading: model,
                ..RenderSettings::default()
            };
            let (instanced, timings) = render_with(renderer, &scene, &settings);
            let (one_each, _) = render_with(renderer, &baked, &settings);
            // The 36 sharing nodes, then the mirror.
            assert_eq!(timings.draw_calls, 2, "{model}: draws");
            // The same triangles through a matrix applied on the device
            // rather than on the host: a pixel whose centre lies on an edge
            // may fall to the other side by a rounding; the lighting of
            // every other pixel is the baked copies'.
            let pixels = (settings.width * settings.height) as usize;
            let over_one = (0..pixels)
                .filter(|&p| common::max_channel_diff(&instanced.pixels, &one_each.pixels, p) > 1)
                .count();
            if over_one > pixels / 500 {
                common::save_comparison(
                    &format!("gltf_nodes/{model}"),
                    settings.width,
                    settings.height,
                    &instanced.pixels,
                    &one_each.pixels,
                );
                panic!("{model}: {over_one} of {pixels} pixels differ by more than 1 level from the baked nodes (images in target/test-output/gltf_nodes)");
            }
        }
    });
}
