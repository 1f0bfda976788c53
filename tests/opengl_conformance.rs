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
//! Textured scenes (tests/textured, the ones tests/reference_textures.rs
//! checks the CPU reference on) run in
//! `shadelab_textures_render_what_opengl_renders`; there the pixels the
//! CPU reference finds at a sampling tie are left out too, and the
//! textured scenes have their own tolerances (see `textured_cases`).
//!
//! On a failure the scene's actual (Vulkan), expected (OpenGL) and
//! difference (x16) PNGs are written under `target/test-output/
//! opengl_conformance/<scene>-<model>/`. `cargo test --test
//! opengl_conformance -- --nocapture` prints the per-scene and per-model
//! numbers the README quotes.

mod common;
mod gl_programs;
mod textured;

use std::collections::BTreeMap;

use common::{max_channel_diff, render, save_comparison, scene_with, with_renderer};
use glam::{Mat4, Vec3};
use shadelab::gpu::RenderedImage;
use shadelab::opengl::{GlModel, GlTransform, OpenGl};
use shadelab::scene::{
    ColourMaterial, CullFace, FrontFace, Light, LightKind, Material, MeshSpec, NormalMode, Scene,
    SpecularModel,
};
use shadelab::shading::ShadingModel;

/// Textured scenes: pixels the CPU reference finds closer than this to a
/// sampling decision (texels or levels of detail) are not compared.
const TIE_MARGIN: f64 = 0.02;

/// Share of compared pixels that must be within 1 level.
const WITHIN_ONE: f64 = 0.999;
/// No compared pixel may be further off than this.
const MAX_DIFF: u8 = 2;

/// One scene and the models it is compared in.
struct Case {
    name: &'static str,
    scene: Scene,
    /// What OpenGL is given, when it differs from `scene` in how the same
    /// state is said (a transform built by GL's own matrix calls).
    gl_scene: Option<Scene>,
    /// The w OpenGL is given each positional light's position with
    /// (`OpenGl::set_positional_light_w`); 1 for most scenes.
    gl_light_w: f32,
    /// OpenGL uploads the textures as `GL_SRGB8_ALPHA8`
    /// (`OpenGl::set_srgb_textures`) into its linear framebuffer.
    gl_srgb_textures: bool,
    /// Nothing is drawn (every face culled): both images must be empty.
    empty: bool,
    width: u32,
    height: u32,
    models: Vec<ShadingModel>,
    /// The largest difference allowed ([`MAX_DIFF`] but for textured
    /// scenes minified through mipmaps).
    max_diff: u8,
    /// The share within one level required ([`WITHIN_ONE`] but for
    /// minified textured scenes).
    within_one: f64,
    /// Textured: pixels the CPU reference finds at a sampling tie (a
    /// nearest texel's edge, a level boundary; see
    /// `ReferenceImage::sampling_margin`) are left out, as either side may
    /// decide them either way.
    skip_ties: bool,
}

/// How one render compared.
#[derive(Clone, Copy, Debug, Default)]
struct Stats {
    compared: usize,
    identical: usize,
    within_one: usize,
    over_two: usize,
    max_diff: u8,
    max_at: (u32, u32),
    coverage: usize,
    /// Pixels covered in either image, edges included.
    covered_any: usize,
}

impl Stats {
    fn share_within_one(&self) -> f64 {
        self.within_one as f64 / self.compared.max(1) as f64
    }

    fn passes(&self, case: &Case) -> bool {
        if case.empty {
            return self.covered_any == 0;
        }
        self.compared > 0
            && self.coverage == 0
            && self.max_diff <= case.max_diff
            && self.share_within_one() >= case.within_one
    }

    fn add(&mut self, o: &Stats) {
        self.compared += o.compared;
        self.identical += o.identical;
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

/// Compares per the rule in the file's documentation, leaving out the
/// pixels `skip` names.
fn compare(actual: &RenderedImage, expected: &RenderedImage, skip: &[bool]) -> Stats {
    let mut s = Stats::default();
    for y in 0..i64::from(actual.height) {
        for x in 0..i64::from(actual.width) {
            if covered(actual, x, y) || covered(expected, x, y) {
                s.covered_any += 1;
            }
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
            if skip.get(i).copied().unwrap_or(false) {
                continue;
            }
            let d = max_channel_diff(&actual.pixels, &expected.pixels, i);
            s.compared += 1;
            if d == 0 {
                s.identical += 1;
            }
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
                let gl_scene = case.gl_scene.as_ref().unwrap_or(&case.scene);
                opengl
                    .set_positional_light_w(case.gl_light_w)
                    .unwrap_or_else(|e| panic!("{}: {e}", case.name));
                opengl.set_srgb_textures(case.gl_srgb_textures);
                let expected = opengl
                    .render(gl_scene, case.width, case.height, gl_model)
                    .unwrap_or_else(|e| panic!("{}: OpenGL: {e}", case.name));
                let actual = render(renderer, &case.scene, case.width, case.height, model);
                let ties: Vec<bool> = if case.skip_ties {
                    let cpu =
                        shadelab::reference::render(&case.scene, case.width, case.height, model);
                    cpu.sampling_margin
                        .iter()
                        .map(|&m| m < TIE_MARGIN)
                        .collect()
                } else {
                    Vec::new()
                };
                let s = compare(&actual, &expected, &ties);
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
                if !s.passes(case) || std::env::var_os("CONFORMANCE_SAVE").is_some() {
                    let dir = format!("opengl_conformance/{}-{model}", case.name);
                    let (w, h) = (case.width, case.height);
                    let p = save_comparison(&dir, w, h, &actual.pixels, &expected.pixels);
                    failures.push(format!(
                        "{} ({model}): {s:?}; images in {}",
                        case.name,
                        p.display()
                    ));
                }
            }
        }
    });
    let renders: usize = cases.iter().map(|c| c.models.len()).sum();
    eprintln!("{} scenes, {renders} renders compared", cases.len());
    for (label, s) in &per_model {
        eprintln!(
            "TOTAL {label:<30} pixels {:>7}  max difference {}  within 1 level {:.4} %  identical {:.2} %",
            s.compared,
            s.max_diff,
            100.0 * s.share_within_one(),
            100.0 * s.identical as f64 / s.compared.max(1) as f64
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
const PER_FRAGMENT: [ShadingModel; 1] = [ShadingModel::Phong];
const GL_FLAT: [ShadingModel; 1] = [ShadingModel::GlFlat];
/// The fixed-function counterparts only.
const VERTEX_LIT: [ShadingModel; 3] = [
    ShadingModel::Gouraud,
    ShadingModel::Interpolation,
    ShadingModel::GlFlat,
];
const ALL_GL_AND_FLAT: [ShadingModel; 4] = [
    ShadingModel::Gouraud,
    ShadingModel::Interpolation,
    ShadingModel::Phong,
    ShadingModel::GlFlat,
];

fn uv_sphere(slices: u32, stacks: u32) -> MeshSpec {
    MeshSpec::UvSphere { slices, stacks }
}

fn sphere(lights: Vec<Light>, material: Material) -> Scene {
    let mut scene = scene_with(uv_sphere(24, 12), material, lights);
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
        gl_scene: None,
        gl_light_w: 1.0,
        gl_srgb_textures: false,
        empty: false,
        width: 96,
        height: 80,
        models: models.to_vec(),
        max_diff: MAX_DIFF,
        within_one: WITHIN_ONE,
        skip_ties: false,
    }
}

fn directional(direction: Vec3) -> Light {
    Light::white(LightKind::Directional { direction })
}

fn point(position: Vec3) -> Light {
    Light::white(LightKind::Point { position })
}

fn spot(position: Vec3, direction: Vec3, cutoff_degrees: f32, exponent: f32) -> Light {
    Light::white(LightKind::Spot {
        position,
        direction,
        cutoff_degrees,
        exponent,
    })
}

/// One light of each kind, coloured apart so a swapped term shows.
fn three_lights() -> Vec<Light> {
    vec![
        Light {
            diffuse: Vec3::new(0.6, 0.3, 0.2),
            specular: Vec3::splat(0.5),
            ..directional(Vec3::new(-1.0, 1.0, 1.0))
        },
        Light {
            diffuse: Vec3::new(0.2, 0.5, 0.3),
            specular: Vec3::new(0.3, 0.6, 0.3),
            attenuation: [0.5, 0.2, 0.05],
            ambient: Vec3::splat(0.1),
            ..point(Vec3::new(2.0, -1.0, 2.5))
        },
        Light {
            diffuse: Vec3::new(0.2, 0.3, 0.9),
            specular: Vec3::splat(0.8),
            attenuation: [1.0, 0.05, 0.0],
            ..spot(
                Vec3::new(0.0, 2.0, 3.0),
                Vec3::new(0.0, -0.6, -1.0),
                25.0,
                3.0,
            )
        },
    ]
}

/// A directional and an unattenuated point light.
fn unattenuated_lights() -> Vec<Light> {
    let mut lights = three_lights();
    lights.truncate(2);
    lights[1].attenuation = [1.0, 0.0, 0.0];
    lights
}

/// A subdivided plane facing the camera, lit by `light`: a surface a
/// spot's cone can cross, with vertices for per-vertex lighting.
fn wall(light: Light, subdivisions: u32) -> Scene {
    let mut scene = scene_with(MeshSpec::Plane { subdivisions }, grey(30.0), vec![light]);
    scene.camera.eye = Vec3::new(0.0, 0.0, 2.6);
    scene
}

/// The torus of the issue: three lights that saturate diffuse where the
/// highlights are, so the colour control matters per vertex.
fn torus(lights: Vec<Light>) -> Scene {
    let mut material = grey(25.0);
    material.diffuse = Vec3::new(0.9, 0.7, 0.6);
    let mut scene = scene_with(
        MeshSpec::Torus {
            major_segments: 32,
            minor_segments: 16,
            major_radius: 1.0,
            minor_radius: 0.4,
        },
        material,
        lights,
    );
    scene.objects[0].transform = Mat4::from_rotation_x(0.9);
    scene.options.global_ambient = Vec3::splat(0.2);
    scene
}

/// Lights, light model and materials: the state of glLight, glLightModel
/// and glMaterial.
fn lighting_state() -> Vec<Case> {
    let mut cases = vec![
        case(
            "directional",
            sphere(vec![directional(Vec3::new(-1.0, 1.0, 1.5))], grey(20.0)),
            &ALL_GL,
        ),
        case(
            "point",
            sphere(vec![point(Vec3::new(1.5, 1.0, 2.0))], grey(20.0)),
            &ALL_GL,
        ),
        case(
            "spot",
            sphere(
                vec![spot(
                    Vec3::new(0.5, 2.0, 3.0),
                    Vec3::new(-0.2, -0.6, -1.0),
                    30.0,
                    4.0,
                )],
                grey(20.0),
            ),
            &ALL_GL,
        ),
    ];
    for (name, attenuation) in [
        ("attenuation_constant", [2.0, 0.0, 0.0]),
        ("attenuation_linear", [0.2, 0.4, 0.0]),
        ("attenuation_quadratic", [0.3, 0.0, 0.15]),
    ] {
        let light = Light {
            attenuation,
            ..point(Vec3::new(-1.0, 1.5, 1.8))
        };
        cases.push(case(name, sphere(vec![light], grey(15.0)), &ALL_GL));
    }
    // The cone's edge runs across the wall between vertices: a hard edge
    // (exponent 0) and a soft one.
    cases.push(case(
        "spot_cone_edge_hard",
        wall(
            spot(
                Vec3::new(0.3, 0.2, 2.0),
                Vec3::new(-0.1, 0.0, -1.0),
                18.0,
                0.0,
            ),
            6,
        ),
        &ALL_GL,
    ));
    cases.push(case(
        "spot_exponent_soft",
        wall(
            spot(
                Vec3::new(-0.2, 0.3, 1.5),
                Vec3::new(0.2, -0.1, -1.0),
                40.0,
                20.0,
            ),
            8,
        ),
        &ALL_GL,
    ));
    cases.push(spot_boundary());
    let mut local = sphere(three_lights(), grey(30.0));
    local.options.local_viewer = true;
    cases.push(case("local_viewer", local, &ALL_GL));
    cases.push(case(
        "infinite_viewer_three_kinds",
        sphere(three_lights(), grey(30.0)),
        &ALL_GL,
    ));
    let mut phong = sphere(three_lights(), grey(30.0));
    phong.options.specular = SpecularModel::Phong;
    cases.push(case(
        "phong_specular_infinite_viewer",
        phong.clone(),
        &PER_FRAGMENT,
    ));
    phong.options.local_viewer = true;
    cases.push(case("phong_specular_local_viewer", phong, &PER_FRAGMENT));
    // Shininess 0 on the fixed function only with lights Mesa lights
    // correctly there; see mesa_fixed_function_shininess_zero_deviates.
    cases.push(case(
        "shininess_0",
        sphere(unattenuated_lights(), grey(0.0)),
        &ALL_GL,
    ));
    cases.push(case(
        "shininess_0_attenuated_lights",
        sphere(three_lights(), grey(0.0)),
        &PER_FRAGMENT,
    ));
    for (name, shininess) in [("shininess_0_5", 0.5), ("shininess_128", 128.0)] {
        cases.push(case(name, sphere(three_lights(), grey(shininess)), &ALL_GL));
    }
    let mut glowing = grey(20.0);
    glowing.emission = Vec3::new(0.3, 0.05, 0.1);
    cases.push(case(
        "emission",
        sphere(vec![directional(Vec3::new(1.0, 0.5, 1.0))], glowing),
        &ALL_GL,
    ));
    let mut ambient = sphere(vec![directional(Vec3::new(1.0, 0.5, 1.0))], grey(20.0));
    ambient.options.global_ambient = Vec3::new(0.5, 0.3, 0.7);
    cases.push(case("global_ambient", ambient, &ALL_GL));
    cases.push(case("two_sided_back_material", two_sided(true), &ALL_GL));
    cases.push(case("one_sided_back_faces", two_sided(false), &ALL_GL));
    cases.push(case(
        "eight_lights",
        sphere(eight_lights(), grey(12.0)),
        &ALL_GL,
    ));
    let mut separate = torus(three_lights());
    separate.options.separate_specular = true;
    cases.push(case("separate_specular", separate, &ALL_GL));
    cases.push(case("single_colour_torus", torus(three_lights()), &ALL_GL));
    // Two white lights whose highlights overlap on a coarse sphere: the
    // specular sum passes 1 at vertices, so GL's separate clamp of the
    // secondary colour before interpolation shows inside the triangles.
    let mut hot = Material {
        specular: Vec3::ONE,
        ..grey(6.0)
    };
    hot.diffuse = Vec3::new(0.5, 0.3, 0.2);
    let mut saturated = scene_with(
        uv_sphere(10, 6),
        hot,
        vec![
            directional(Vec3::new(0.3, 0.3, 1.0)),
            directional(Vec3::new(-0.2, 0.4, 1.0)),
        ],
    );
    saturated.options.separate_specular = true;
    cases.push(case(
        "separate_specular_saturated_secondary",
        saturated,
        &ALL_GL_AND_FLAT,
    ));
    cases
}

/// A point exactly on a spot's cone: a 0-degree cone along the axis of a
/// spot at the eye, seen by the centre pixel of an odd image (its centre
/// lies exactly on the axis) and by the plane's middle vertex. GL 2.1's
/// text lights that point; Mesa's fixed function does not. Whichever rule
/// shadelab follows shows as the middle vertex's colour spread over its
/// triangles (gouraud) or as the centre pixel (phong).
fn spot_boundary() -> Case {
    let mut scene = wall(
        spot(
            Vec3::new(0.0, 0.0, 2.6),
            Vec3::new(0.0, 0.0, -1.0),
            0.0,
            0.0,
        ),
        4,
    );
    scene.objects[0].transform = Mat4::from_scale(Vec3::splat(3.0));
    scene.camera.fov_y_degrees = 60.0;
    Case {
        width: 33,
        height: 33,
        ..case("spot_boundary", scene, &ALL_GL)
    }
}

/// Two planes, the right one turned so its back faces the camera; its
/// back material is green, its front red.
fn two_sided(on: bool) -> Scene {
    let front = Material::plastic(Vec3::new(0.8, 0.3, 0.2), 10.0);
    let back = Material {
        specular: Vec3::new(0.2, 0.2, 0.9),
        ..Material::plastic(Vec3::new(0.1, 0.7, 0.3), 5.0)
    };
    let mut scene =
        common::facing_and_turned_planes(4, front, back, point(Vec3::new(0.0, 0.5, 2.0)));
    scene.options.two_sided = on;
    scene.options.local_viewer = true;
    scene
}

/// GL's eight lights, every kind, dim enough not to saturate.
fn eight_lights() -> Vec<Light> {
    (0..8)
        .map(|i| {
            let angle = i as f32 * std::f32::consts::TAU / 8.0;
            let place = Vec3::new(angle.cos() * 3.0, angle.sin() * 3.0, 2.0);
            let colour = Vec3::new(0.1 + 0.02 * i as f32, 0.15, 0.2 - 0.02 * i as f32);
            let light = match i % 3 {
                0 => directional(place),
                1 => point(place),
                _ => spot(place, -place, 25.0, 2.0),
            };
            Light {
                diffuse: colour,
                specular: colour,
                ambient: Vec3::splat(0.01),
                ..light
            }
        })
        .collect()
}

/// Geometry and transforms: faceted meshes, non-uniform scale, a moved
/// camera.
fn geometry_state() -> Vec<Case> {
    let mut cube = scene_with(MeshSpec::Cube, grey(20.0), three_lights());
    cube.objects[0].transform = Mat4::from_rotation_y(0.6)
        * Mat4::from_rotation_x(0.4)
        * Mat4::from_scale(Vec3::splat(0.8));
    cube.camera.eye = Vec3::new(0.0, 0.0, 4.0);
    let mut ico = scene_with(
        MeshSpec::Icosphere { subdivisions: 1 },
        grey(20.0),
        three_lights(),
    );
    ico.options.local_viewer = true;
    let mut torus = torus(three_lights());
    torus.objects[0].transform =
        Mat4::from_rotation_x(0.7) * Mat4::from_scale(Vec3::new(1.0, 0.6, 1.2));
    torus.camera.eye = Vec3::new(1.5, 2.0, 3.0);
    torus.camera.up = Vec3::new(0.1, 1.0, 0.0);
    let mut snowman = scene_with(MeshSpec::Snowman, grey(10.0), three_lights());
    snowman.camera.eye = Vec3::new(0.0, 0.0, 5.0);
    let mut normal_cases = Vec::new();
    for (name, normals, scale) in [
        (
            "normalize_nonuniform_scale",
            NormalMode::Normalize,
            Vec3::new(1.4, 0.6, 1.0),
        ),
        (
            "rescale_nonuniform_scale",
            NormalMode::Rescale,
            Vec3::new(1.4, 0.6, 1.0),
        ),
        (
            "no_normalize_nonuniform_scale",
            NormalMode::None,
            Vec3::new(1.4, 0.6, 1.0),
        ),
        (
            "rescale_uniform_scale",
            NormalMode::Rescale,
            Vec3::splat(0.6),
        ),
        (
            "no_normalize_uniform_scale",
            NormalMode::None,
            Vec3::splat(0.6),
        ),
    ] {
        let mut scene = sphere(three_lights(), grey(20.0));
        scene.objects[0].transform = Mat4::from_rotation_z(0.5) * Mat4::from_scale(scale);
        scene.options.normals = normals;
        normal_cases.push(case(name, scene, &ALL_GL_AND_FLAT));
    }
    let mut cases = vec![
        case("faceted_cube", cube, &ALL_GL),
        case("faceted_icosphere", ico, &ALL_GL),
        case("snowman_coarse_spheres", snowman, &ALL_GL),
        case("nonuniform_scale_moved_camera", torus, &ALL_GL),
    ];
    cases.extend(normal_cases);
    // glColorMaterial in each mode, vertex colours varying over the mesh.
    for (name, mode) in [
        ("colour_material_ambient", ColourMaterial::Ambient),
        ("colour_material_diffuse", ColourMaterial::Diffuse),
        (
            "colour_material_ambient_and_diffuse",
            ColourMaterial::AmbientAndDiffuse,
        ),
        ("colour_material_specular", ColourMaterial::Specular),
        ("colour_material_emission", ColourMaterial::Emission),
        ("colour_material_none", ColourMaterial::None),
    ] {
        let mut scene = sphere(three_lights(), grey(20.0));
        scene.options.global_ambient = Vec3::splat(0.3);
        let mesh = std::sync::Arc::make_mut(&mut scene.objects[0].mesh);
        mesh.colours = mesh
            .positions
            .iter()
            .map(|p| (*p * 0.5 + Vec3::splat(0.5)).clamp(Vec3::ZERO, Vec3::ONE))
            .collect();
        scene.options.colour_material = mode;
        let models: &[ShadingModel] = if mode == ColourMaterial::None {
            &ALL_GL_AND_FLAT
        } else {
            &VERTEX_LIT
        };
        cases.push(case(name, scene, models));
    }
    cases
}

/// `glShadeModel(GL_FLAT)`: each triangle the colour of its last vertex.
fn flat_shading() -> Vec<Case> {
    let mut local = torus(three_lights());
    local.options.local_viewer = true;
    let mut separate = torus(three_lights());
    separate.options.separate_specular = true;
    vec![
        case(
            "gl_flat_sphere",
            sphere(three_lights(), grey(30.0)),
            &GL_FLAT,
        ),
        case("gl_flat_torus_local_viewer", local, &GL_FLAT),
        case("gl_flat_separate_specular", separate, &GL_FLAT),
        case("gl_flat_two_sided", two_sided(true), &GL_FLAT),
        case(
            "gl_flat_spot_cone_edge",
            wall(
                spot(
                    Vec3::new(0.3, 0.2, 2.0),
                    Vec3::new(-0.1, 0.0, -1.0),
                    18.0,
                    0.0,
                ),
                6,
            ),
            &GL_FLAT,
        ),
    ]
}

/// `glCullFace` and `glFrontFace`, alone and with two-sided lighting.
fn culling() -> Vec<Case> {
    let mut cases = Vec::new();
    for (name, cull, front, two_sided_on) in [
        (
            "cull_back",
            CullFace::Back,
            FrontFace::CounterClockwise,
            false,
        ),
        (
            "cull_front",
            CullFace::Front,
            FrontFace::CounterClockwise,
            false,
        ),
        (
            "cull_front_two_sided",
            CullFace::Front,
            FrontFace::CounterClockwise,
            true,
        ),
        (
            "front_face_cw_two_sided",
            CullFace::None,
            FrontFace::Clockwise,
            true,
        ),
        (
            "front_face_cw_cull_back",
            CullFace::Back,
            FrontFace::Clockwise,
            false,
        ),
    ] {
        let mut scene = two_sided(two_sided_on);
        scene.options.cull_face = cull;
        scene.options.front_face = front;
        cases.push(case(name, scene, &ALL_GL_AND_FLAT));
    }
    // Front culled on a closed mesh: the inside of the torus shows.
    let mut inside = torus(three_lights());
    inside.options.cull_face = CullFace::Front;
    inside.options.two_sided = true;
    inside.objects[0].back_material = Material {
        diffuse: Vec3::new(0.2, 0.7, 0.3),
        ..grey(10.0)
    };
    cases.push(case("cull_front_torus_inside", inside, &ALL_GL_AND_FLAT));
    let mut nothing = two_sided(true);
    nothing.options.cull_face = CullFace::FrontAndBack;
    cases.push(Case {
        empty: true,
        ..case("cull_front_and_back", nothing, &ALL_GL)
    });
    cases
}

/// An object placed by a list of GL calls in a scene file; OpenGL gets the
/// matrix its own matrix stack makes from the same calls.
fn transform_lists(opengl: &mut OpenGl) -> Vec<Case> {
    let text = "\
[camera]
eye = [0.5, 1.0, 4.0]
[lighting]
global_ambient = 0.1
[[light]]
type = \"point\"
position = [-2, 2, 3]
[[object]]
mesh = \"torus:32x16\"
material = { colour = [0.3, 0.5, 0.8], shininess = 30 }
transform = [
  { translate = [0.2, -0.1, 0] },
  { rotate = 50, axis = [1, 1, 0] },
  { scale = [1.2, 0.5, 0.9] },
  { rotate = -30, axis = [0, 0, 1] },
  { matrix = [1,0,0,0, 0.3,1,0,0, 0,0,1,0, 0,0.1,0,1] },
]
";
    let mut scene = shadelab::loaders::file::parse(
        text,
        std::path::Path::new("transform-list.toml"),
        None,
        &shadelab::loaders::file::FramingOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
    .scene;
    scene.background = glam::Vec4::ZERO;
    let steps = [
        GlTransform::Translate(Vec3::new(0.2, -0.1, 0.0)),
        GlTransform::Rotate {
            degrees: 50.0,
            axis: Vec3::new(1.0, 1.0, 0.0),
        },
        GlTransform::Scale(Vec3::new(1.2, 0.5, 0.9)),
        GlTransform::Rotate {
            degrees: -30.0,
            axis: Vec3::Z,
        },
        GlTransform::Matrix([
            1.0, 0.0, 0.0, 0.0, 0.3, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.1, 0.0, 1.0,
        ]),
    ];
    let mut gl_scene = scene.clone();
    gl_scene.objects[0].transform = opengl.compose(&steps).expect("GL composes the steps");
    vec![Case {
        gl_scene: Some(gl_scene),
        ..case("transform_list", scene, &ALL_GL_AND_FLAT)
    }]
}

fn parse_scene(name: &str, text: &str) -> Scene {
    shadelab::loaders::file::parse(
        text,
        std::path::Path::new(name),
        None,
        &shadelab::loaders::file::FramingOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"))
    .scene
}

/// A GL program's scene ported with `defaults = "opengl"`: two lights
/// written with nothing but their existence and a place, the rest GL's.
const GL_DEFAULTS_SCENE: &str = "\
defaults = \"opengl\"
[lighting]
global_ambient = 0.2
[[light]]
[[light]]
type = \"point\"
position = [2, 1, 2]
diffuse = [0.3, 0.6, 0.2]
[[object]]
mesh = \"uv-sphere:24x12\"
";

/// Lights in eye space (headlights, GL's initial (0, 0, 1, 0) one among
/// them) with a camera off the axis, so that eye and world space differ;
/// and GL's defaults rendered.
fn light_spaces() -> Vec<Case> {
    let headlight = |light: Light| Light {
        space: shadelab::scene::LightSpace::Eye,
        ..light
    };
    let mut eye = torus(vec![
        headlight(Light {
            diffuse: Vec3::new(0.5, 0.3, 0.2),
            ..directional(Vec3::Z)
        }),
        headlight(Light {
            diffuse: Vec3::new(0.2, 0.4, 0.7),
            ..spot(
                Vec3::new(0.5, 0.5, 0.0),
                Vec3::new(-0.2, -0.2, -1.0),
                20.0,
                5.0,
            )
        }),
        Light {
            diffuse: Vec3::splat(0.3),
            ..point(Vec3::new(-2.0, 2.0, 1.0))
        },
    ]);
    eye.camera.eye = Vec3::new(2.0, 1.5, 2.5);
    let mut ortho = torus(three_lights());
    ortho.camera.make_orthographic(None, None);
    ortho.options.local_viewer = true;
    let mut ortho_box = sphere(three_lights(), grey(20.0));
    ortho_box.camera.projection = shadelab::scene::Projection::OrthographicBox {
        left: -1.6,
        right: 1.2,
        bottom: -1.1,
        top: 1.3,
    };
    let defaults = parse_scene("gl-defaults.toml", GL_DEFAULTS_SCENE);
    // Homogeneous positions: shadelab reads the file's (x, y, z, w) and
    // OpenGL is handed the very same four numbers (the dehomogenised point
    // scaled back by w), so GL's own rule decides, for w above 1 and below 0.
    let homogeneous = |w: f32| {
        let (p, q) = (Vec3::new(-1.5, 1.0, 2.0), Vec3::new(1.2, -0.4, 1.5));
        let text = format!(
            "[lighting]\nglobal_ambient = 0.05\nlocal_viewer = true\n\
             [[light]]\ntype = \"point\"\nposition = [{}, {}, {}, {w}]\n\
             diffuse = [0.7, 0.4, 0.3]\nattenuation = [0.6, 0.2, 0.1]\n\
             [[light]]\ntype = \"spot\"\nposition = [{}, {}, {}, {w}]\n\
             direction = [-1.2, 0.4, -1.5]\ncutoff = 25\nexponent = 4\n\
             diffuse = [0.2, 0.4, 0.7]\n\
             [[object]]\nmesh = \"uv-sphere:24x12\"\nmaterial = {{ shininess = 30 }}\n",
            p.x * w,
            p.y * w,
            p.z * w,
            q.x * w,
            q.y * w,
            q.z * w,
        );
        // OpenGL's copy of the scene holds the lights at p and q as written
        // here, not as shadelab read them from the file, and is handed
        // (w * p, w): shadelab's reading of the file is what is checked.
        let scene = parse_scene("homogeneous.toml", &text);
        let mut gl_scene = scene.clone();
        let places = [p, q];
        for (light, &place) in gl_scene.lights.iter_mut().zip(&places) {
            light.kind = match light.kind {
                LightKind::Point { .. } => LightKind::Point { position: place },
                LightKind::Spot {
                    direction,
                    cutoff_degrees,
                    exponent,
                    ..
                } => LightKind::Spot {
                    position: place,
                    direction,
                    cutoff_degrees,
                    exponent,
                },
                other => panic!("homogeneous.toml: a positional light expected, got {other:?}"),
            };
        }
        Case {
            gl_scene: Some(gl_scene),
            gl_light_w: w,
            ..case(
                if w > 0.0 {
                    "homogeneous_lights_w_2_5"
                } else {
                    "homogeneous_lights_w_minus_0_5"
                },
                scene,
                &ALL_GL_AND_FLAT,
            )
        }
    };
    vec![
        homogeneous(2.5),
        homogeneous(-0.5),
        case("eye_space_lights", eye, &ALL_GL_AND_FLAT),
        case("gl_defaults", defaults, &ALL_GL_AND_FLAT),
        case("orthographic_local_viewer", ortho, &ALL_GL_AND_FLAT),
        case("glortho_box", ortho_box, &ALL_GL_AND_FLAT),
    ]
}

/// `defaults = "opengl"` gives what a fresh GL context holds, queried from
/// GL itself: the material, `GL_LIGHT0` and a later light, the light model
/// ambient and the clear colour.
#[test]
fn gl_defaults_are_the_state_of_a_fresh_gl_context() {
    let gl = shadelab::opengl::initial_state().unwrap_or_else(|e| panic!("{e}"));
    let scene = parse_scene(
        "gl-defaults.toml",
        "defaults = \"opengl\"\n[[light]]\n[[light]]\n[[object]]\nmesh = \"cube\"\n",
    );
    let rgb = |v: [f32; 4]| Vec3::new(v[0], v[1], v[2]);
    let m = &scene.objects[0].material;
    assert_eq!(
        [m.ambient, m.diffuse, m.specular, m.emission],
        gl.material.map(rgb),
        "material"
    );
    assert_eq!(m.alpha, gl.material[1][3], "alpha is the diffuse alpha");
    assert_eq!(m.shininess, gl.shininess, "shininess");
    // A glTF mesh without a material gets the same: GL has one initial
    // material for every draw that sets none.
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf");
    let gltf = shadelab::loaders::file::parse(
        "defaults = \"opengl\"\n[[object]]\ngltf = \"quad.gltf\"\n",
        std::path::Path::new("gl-defaults-gltf.toml"),
        Some(&folder),
        &shadelab::loaders::file::FramingOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
    .scene;
    let q = &gltf.objects[0].material;
    assert_eq!(
        [q.ambient, q.diffuse, q.specular, q.emission],
        gl.material.map(rgb),
        "glTF mesh without a material"
    );
    assert_eq!((q.alpha, q.shininess), (gl.material[1][3], gl.shininess));
    // Per-object GL state a scene does not set is GL's initial state too.
    let state = scene.objects[0].options(&scene.options);
    assert_eq!(
        state.normals,
        NormalMode::None,
        "GL_NORMALIZE starts disabled"
    );
    assert_eq!(state.colour_material, ColourMaterial::None);
    assert_eq!(
        state.cull_face,
        CullFace::None,
        "GL_CULL_FACE starts disabled"
    );
    assert_eq!(state.front_face, FrontFace::CounterClockwise);
    assert_eq!(
        scene.options.global_ambient,
        rgb(gl.global_ambient),
        "global ambient"
    );
    assert_eq!(scene.background.to_array(), gl.clear_colour, "background");
    for (i, (light, gl_light)) in scene.lights.iter().zip(&gl.lights).enumerate() {
        assert_eq!(light.ambient, rgb(gl_light.ambient), "light {i} ambient");
        assert_eq!(light.diffuse, rgb(gl_light.diffuse), "light {i} diffuse");
        assert_eq!(light.specular, rgb(gl_light.specular), "light {i} specular");
        assert_eq!(
            light.attenuation, gl_light.attenuation,
            "light {i} attenuation"
        );
        assert_eq!(gl_light.spot_cutoff, 180.0, "GL: light {i} is not a spot");
        // GL's (0, 0, 1, 0) in eye coordinates: a directional light toward +Z
        // of the eye.
        assert_eq!(gl_light.position, [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(light.space, shadelab::scene::LightSpace::Eye, "light {i}");
        match light.kind {
            LightKind::Directional { direction } => {
                assert_eq!(direction.normalize(), Vec3::Z, "light {i}")
            }
            other => panic!("light {i}: {other:?}, GL's is directional"),
        }
    }
}

/// The whole suite in one run, so that its per-model totals (printed
/// with `--nocapture`) are the numbers the README quotes.
#[test]
fn shadelab_renders_what_opengl_renders() {
    let mut cases = lighting_state();
    cases.extend(geometry_state());
    cases.extend(flat_shading());
    cases.extend(culling());
    cases.extend(light_spaces());
    let mut opengl = OpenGl::new().unwrap_or_else(|e| panic!("{e}"));
    cases.extend(transform_lists(&mut opengl));
    drop(opengl);
    run(cases);
}

/// Scenes as GL programs draw them (tests/gl_programs): mirrored objects
/// under every face state, mirrored normals, GL's initial material on a
/// glTF mesh without one, and GL state changed between draws.
#[test]
fn gl_programs_render_what_opengl_renders() {
    let mut opengl = OpenGl::new().unwrap_or_else(|e| panic!("{e}"));
    let cases = gl_programs::all(&mut opengl);
    drop(opengl);
    run(cases);
}

/// `glShadeModel` per object (tests/gl_programs): flat and smooth objects
/// in one scene, in a gouraud and a gl-flat render (and under
/// interpolation and phong, where an object's shade model does nothing).
#[test]
fn shade_model_per_object_renders_what_opengl_renders() {
    let mut opengl = OpenGl::new().unwrap_or_else(|e| panic!("{e}"));
    let cases = gl_programs::shade_model_per_object(&mut opengl);
    drop(opengl);
    run(cases);
}

/// The two provoking-vertex conventions give OpenGL different images, so
/// the scenes that compare them with shadelab can tell one from the other.
#[test]
fn the_provoking_vertex_conventions_differ_in_opengl() {
    let mut opengl = OpenGl::new().unwrap_or_else(|e| panic!("{e}"));
    let cases = gl_programs::provoking_vertices(&mut opengl);
    let images: Vec<RenderedImage> = cases
        .iter()
        .map(|c| {
            let scene = c.gl_scene.as_ref().expect("a GL program");
            opengl
                .render(scene, c.width, c.height, GlModel::Flat)
                .unwrap_or_else(|e| panic!("{}: {e}", c.name))
        })
        .collect();
    let differing = (0..images[0].pixels.len() / 4)
        .filter(|&i| max_channel_diff(&images[0].pixels, &images[1].pixels, i) > 8)
        .count();
    assert!(differing > 200, "only {differing} pixels differ");
}

/// The textured scenes of tests/textured (which tests/reference_textures.rs
/// checks the CPU reference on) as Case values for [`run`], under the
/// tolerances tests/reference_textures.rs states: magnified ones at most 2
/// levels and 99.5 % within 1 (the emissive unit's rounded texels),
/// mipmapped ones at most 4 levels and 90 % within 1 (each side's level of
/// detail is its own; lavapipe and Mesa's GL happen to share theirs).
/// The sRGB scenes draw sRGB textures into a linear framebuffer, as GL
/// does with `GL_SRGB8_ALPHA8` textures in GL 2.1's default framebuffer:
/// shadelab's textures say `srgb = Some(true)` (its output stays linear),
/// OpenGL is told to upload them as sRGB.
fn textured_cases() -> Vec<Case> {
    let mut cases = textured::magnified();
    cases.extend(textured::minified());
    cases.extend(textured::wrap_and_transform());
    cases.extend(textured::lighting_rule());
    cases.extend(textured::srgb());
    cases.extend(textured::border());
    cases
        .into_iter()
        .map(|c| {
            let (max_diff, within_one) = match c.kind {
                // GL's emissive unit holds Ke * E rounded to 8 bits: a
                // few more pixels a level further off (measured against
                // the Vulkan renderer: 99.72 % within 1 at worst).
                textured::Kind::Magnified => (MAX_DIFF, 0.995),
                textured::Kind::Minified => (4, 0.90),
            };
            let mut scene = c.scene;
            if c.srgb {
                for object in &mut scene.objects {
                    for texture in [
                        &mut object.textures.base_colour,
                        &mut object.textures.emissive,
                    ]
                    .into_iter()
                    .flatten()
                    {
                        texture.srgb = Some(true);
                    }
                }
            }
            Case {
                width: 128,
                height: 128,
                max_diff,
                within_one,
                skip_ties: true,
                gl_srgb_textures: c.srgb,
                gl_scene: c.srgb.then(|| {
                    let mut gl = scene.clone();
                    for object in &mut gl.objects {
                        for texture in [
                            &mut object.textures.base_colour,
                            &mut object.textures.emissive,
                        ]
                        .into_iter()
                        .flatten()
                        {
                            texture.srgb = None;
                        }
                    }
                    gl
                }),
                ..case(c.name, scene, &c.models)
            }
        })
        .collect()
}

/// Textured scenes, the Vulkan renderer against OpenGL.
#[test]
fn shadelab_textures_render_what_opengl_renders() {
    run(textured_cases());
}

/// A known deviation of Mesa's fixed function from the GL specification,
/// pinned so that the exclusion above is revisited when Mesa changes.
///
/// With shininess 0 and an attenuated light (a spot, or a positional light
/// with attenuation other than (1, 0, 0)), Mesa's `ffvertex_prog.c`
/// replicates n.l into all four inputs of its LIT operation, so the
/// specular exponent becomes n.l and the factor (n.l)^(n.l) (between
/// 0.69 and 1) where GL 2.1's equation gives (n.h)^0 = 1. shadelab and the
/// GLSL port follow the specification. Here: specular only, one spot with
/// exponent 0 (spot factor 1 inside the cone), Ks = Is = 1: the
/// specification's colour is exactly 1 (255) wherever n.l > 0 inside the
/// cone.
#[test]
fn mesa_fixed_function_shininess_zero_deviates() {
    let mut material = grey(0.0);
    material.specular = Vec3::ONE;
    let light = spot(
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::new(0.0, 0.0, -1.0),
        60.0,
        0.0,
    );
    let mut scene = sphere(vec![light], material);
    scene.options.components = shadelab::scene::Components {
        specular: true,
        ..shadelab::scene::Components::NONE
    };
    let mut opengl = OpenGl::new().unwrap_or_else(|e| panic!("{e}"));
    let fixed = opengl
        .render(&scene, 64, 64, GlModel::Smooth)
        .expect("fixed function");
    let glsl = opengl
        .render(&scene, 64, 64, GlModel::PerFragment)
        .expect("GLSL");
    // Halfway to the rim, n.l is about 0.6: Mesa gives about 0.6^0.6 = 0.74.
    let (x, y) = (48, 32);
    assert_eq!(
        glsl.pixel(x, y)[0],
        255,
        "the GLSL port follows the specification"
    );
    let mesa = fixed.pixel(x, y)[0];
    assert!(
        (150..=220).contains(&mesa),
        "Mesa's fixed function gave {mesa} at ({x}, {y}); if it is 255 Mesa follows the \
         specification now: compare shininess 0 with attenuated lights in the suite again"
    );
}

/// `glColorMaterial(GL_BACK, GL_AMBIENT_AND_DIFFUSE)` with two-sided
/// lighting: GL 2.1 section 2.14.3 says the back material follows the
/// current colour. Mesa 22.3 (Debian 12) does not light the back faces with
/// the vertex colour; Mesa 25 (Debian 13) does. shadelab follows the
/// specification either way: its back faces are checked against what Mesa
/// draws for them under `GL_FRONT_AND_BACK` (where the back material follows
/// the colour just the same) and, where Mesa follows the specification,
/// against Mesa's `GL_BACK` itself; its front faces against Mesa's under
/// `GL_BACK`. A Mesa that follows it only in part fails the test.
#[test]
fn colour_material_on_back_faces_follows_the_specification() {
    use shadelab::scene::ColourMaterialFace;
    let size = 64;
    let back = gl_programs::colour_material_planes(ColourMaterialFace::Back, true);
    let both = gl_programs::colour_material_planes(ColourMaterialFace::FrontAndBack, true);
    let mut opengl = OpenGl::new().unwrap_or_else(|e| panic!("{e}"));
    let mut gl = |scene: &Scene| {
        opengl
            .render(scene, size, size, GlModel::Smooth)
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let (gl_back, gl_both) = (gl(&back), gl(&both));
    let ours = with_renderer(|r| render(r, &back, size, size, ShadingModel::Gouraud));
    let near = |a: [u8; 4], b: [u8; 4]| (0..3).all(|i| a[i].abs_diff(b[i]) <= 1);
    let (mut back_pixels, mut back_agree, mut mesa_spec, mut front_pixels, mut front_agree) =
        (0, 0, 0, 0, 0);
    let mut back_agree_gl_back = 0;
    for y in 8..56 {
        for x in 4..60 {
            if gl_back.pixel(x, y)[3] == 0 || ours.pixel(x, y)[3] == 0 {
                continue;
            }
            // The right plane shows its back; the left one its front.
            if x > 34 {
                back_pixels += 1;
                back_agree += usize::from(near(ours.pixel(x, y), gl_both.pixel(x, y)));
                mesa_spec += usize::from(near(gl_back.pixel(x, y), gl_both.pixel(x, y)));
                back_agree_gl_back += usize::from(near(ours.pixel(x, y), gl_back.pixel(x, y)));
            } else if x < 30 {
                front_pixels += 1;
                front_agree += usize::from(near(ours.pixel(x, y), gl_back.pixel(x, y)));
            }
        }
    }
    assert!(
        back_pixels > 300 && front_pixels > 300,
        "{back_pixels} {front_pixels}"
    );
    assert!(
        back_agree * 1000 >= back_pixels * 999,
        "shadelab's back faces: {back_agree} of {back_pixels} as Mesa's coloured back material"
    );
    assert!(
        front_agree * 1000 >= front_pixels * 999,
        "front faces: {front_agree} of {front_pixels} as Mesa's under GL_BACK"
    );
    if mesa_spec * 1000 >= back_pixels * 999 {
        // This Mesa follows the specification: compare with it directly.
        assert!(
            back_agree_gl_back * 1000 >= back_pixels * 999,
            "shadelab's back faces: {back_agree_gl_back} of {back_pixels} as Mesa's under GL_BACK"
        );
        eprintln!("Mesa colours the back material under GL_BACK, as the specification says");
    } else {
        assert!(
            mesa_spec * 2 < back_pixels,
            "Mesa colours the back material under GL_BACK in {mesa_spec} of {back_pixels} \
             pixels: neither the specification's picture nor Mesa 22.3's"
        );
        eprintln!("Mesa leaves the back material uncoloured under GL_BACK (Mesa 22.3's deviation)");
    }
}
