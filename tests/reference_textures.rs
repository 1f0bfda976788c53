//! The CPU reference's textures against OpenGL's: textured scenes drawn by
//! `shadelab::reference` (its own sampler, src/reference/sampling.rs, and
//! the combination rule of docs/textures.md in src/lighting.rs) and by
//! Mesa's OpenGL (src/opengl/: `glTexImage2D`, `GL_MODULATE` and `GL_ADD`
//! units, `GL_GENERATE_MIPMAP`, the texture matrix; the GLSL 1.20 program
//! with `texture2D` for phong), pixel by pixel.
//!
//! What is shared: the scene, the mesh preparation of `shadelab::shading`
//! (vertex order and texture coordinates per prepared vertex) and the
//! image bytes. Not shared: sampling, mipmap generation, the texture
//! transform (GL builds it with glTranslate/glRotate/glScale), lighting,
//! rasterisation, the combination of texel and colour. This proves the
//! CPU reference, against which (and against OpenGL) the Vulkan renderer
//! is checked.
//!
//! Compared pixels: covered in both images away from the silhouette (the
//! one-pixel ring whose coverage the two rasterisers may decide
//! differently, found as in tests/opengl_conformance.rs from alpha: the
//! background has alpha 0, everything drawn alpha 1), at least
//! [`EDGE_MARGIN`] pixels from an edge of the reference's triangle, and at
//! least [`TIE_MARGIN`] from a discrete sampling decision
//! (`ReferenceImage::sampling_margin`: a nearest texel's edge, a nearest
//! mipmap level's rounding boundary), where a GPU may pick the other
//! texel or level.
//!
//! Tolerances, per scene (the `Tolerance` of each case). Magnified
//! textures and the lighting-rule scenes: at most 2 levels and 99.5 % of
//! the pixels within 1, the untextured conformance's bound loosened a
//! little for the filter's fixed-point weights (llvmpipe blends texels
//! with 8-bit weights) and for the emissive unit's texels, which hold
//! Ke * E rounded to 8 bits. Measured: at most 2 levels, at least
//! 99.91 % within 1. Minified, mipmapped scenes: at most 4 levels and 90 %
//! within 1, because GL's level of detail is its own computation (float
//! derivatives per quad, its log2 and its fixed-point level fraction), and
//! a λ off by δ moves a trilinear blend between levels whose texels differ
//! by Δ by about δ·Δ. Measured: at most 3 levels, 92 % within 1. The
//! textures keep Δ at 10 to 20 levels, so a wrong level or a different
//! formula shows: with the max-of-components ρ the Vulkan specification
//! also allows, the reference is 14 levels off OpenGL on
//! `linear-mipmap-nearest-leaning` (so Mesa uses the Euclidean ρ, as the
//! reference does).
//!
//! On a failure (or with `TEXTURES_SAVE=1`) the reference (actual), OpenGL
//! (expected) and difference (x16) PNGs are written under
//! `target/test-output/reference_textures/<scene>-<model>/`; `cargo test
//! --test reference_textures -- --nocapture` prints every scene's numbers.

mod common;

use std::sync::Arc;

use common::{diff_image, save};
use glam::{Mat4, Vec2, Vec3, Vec4};
use shadelab::gpu::RenderedImage;
use shadelab::opengl::{GlModel, OpenGl};
use shadelab::reference::{self, ReferenceImage, ReferenceOptions};
use shadelab::scene::texture::{Filter, Sampler, TextureTransform, Wrap};
use shadelab::scene::{
    Camera, ColourMaterial, Light, LightKind, LightingOptions, Material, Mesh, MeshSpec, Object,
    Scene, Texture, TextureImage,
};
use shadelab::shading::ShadingModel;

/// Pixels closer than this to an edge of the reference's triangle are
/// not compared (as tests/common's GPU-versus-reference comparison).
const EDGE_MARGIN: f64 = 0.05;
/// Pixels whose lookup came closer than this to a sampling decision
/// (texels, or levels of detail) are not compared.
const TIE_MARGIN: f64 = 0.02;

/// How far a scene may be off.
#[derive(Clone, Copy, Debug)]
struct Tolerance {
    /// No compared pixel further off than this (8-bit levels).
    max: u8,
    /// At least this share of the compared pixels within 1 level.
    within_one: f64,
}

/// Magnified textures and the lighting rule (see the file's documentation).
const MAGNIFIED: Tolerance = Tolerance {
    max: 2,
    within_one: 0.995,
};

/// Minified through mipmaps: GL computes its own level of detail (see the
/// file's documentation).
const MINIFIED: Tolerance = Tolerance {
    max: 4,
    within_one: 0.90,
};

struct Case {
    name: &'static str,
    scene: Scene,
    srgb: bool,
    models: Vec<ShadingModel>,
    tolerance: Tolerance,
}

#[derive(Clone, Copy, Debug, Default)]
struct Stats {
    compared: usize,
    within_one: usize,
    max_diff: u8,
    max_at: (u32, u32),
    /// Covered in one image only, away from the silhouette ring.
    coverage: usize,
    /// Left out for a sampling tie.
    ties: usize,
}

fn covered(image: &RenderedImage, x: i64, y: i64) -> bool {
    if x < 0 || y < 0 || x >= i64::from(image.width) || y >= i64::from(image.height) {
        return false;
    }
    image.pixels[(y as usize * image.width as usize + x as usize) * 4 + 3] != 0
}

fn compare(cpu: &ReferenceImage, actual: &RenderedImage, expected: &RenderedImage) -> Stats {
    let mut s = Stats::default();
    for y in 0..i64::from(actual.height) {
        for x in 0..i64::from(actual.width) {
            let around = |img: &RenderedImage, want: bool| {
                (-1..=1).all(|dy| (-1..=1).all(|dx| covered(img, x + dx, y + dy) == want))
            };
            if !(around(actual, true) && around(expected, true)) {
                if (around(actual, true) && around(expected, false))
                    || (around(actual, false) && around(expected, true))
                {
                    s.coverage += 1;
                }
                continue;
            }
            let i = cpu.index(x as u32, y as u32);
            if cpu.edge_distance[i] < EDGE_MARGIN {
                continue;
            }
            if cpu.sampling_margin[i] < TIE_MARGIN {
                s.ties += 1;
                continue;
            }
            let d = (0..4)
                .map(|c| actual.pixels[i * 4 + c].abs_diff(expected.pixels[i * 4 + c]))
                .max()
                .unwrap_or(0);
            s.compared += 1;
            s.within_one += usize::from(d <= 1);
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
    let mut failures = Vec::new();
    for case in &cases {
        opengl.set_srgb_textures(case.srgb);
        for &model in &case.models {
            let gl_model = GlModel::counterpart(model).expect("a GL counterpart");
            let (w, h) = (128, 128);
            let expected = opengl
                .render(&case.scene, w, h, gl_model)
                .unwrap_or_else(|e| panic!("{}: OpenGL: {e}", case.name));
            let cpu = reference::render_with(
                &case.scene,
                w,
                h,
                model,
                ReferenceOptions { srgb: case.srgb },
            );
            let actual = RenderedImage {
                width: w,
                height: h,
                pixels: cpu.to_rgba8(),
            };
            let s = compare(&cpu, &actual, &expected);
            let share = s.within_one as f64 / s.compared.max(1) as f64;
            eprintln!(
                "{:<30} {model:<14} compared {:>6}  max {:>3} at {:?}  within 1: {:>8.4} %  ties {}  coverage {}",
                case.name,
                s.compared,
                s.max_diff,
                s.max_at,
                100.0 * share,
                s.ties,
                s.coverage
            );
            let t = case.tolerance;
            let pass = s.compared > 2000
                && s.coverage == 0
                && s.max_diff <= t.max
                && share >= t.within_one;
            if !pass || std::env::var_os("TEXTURES_SAVE").is_some() {
                let dir = format!("reference_textures/{}-{model}", case.name);
                save(&dir, "actual.png", w, h, &actual.pixels);
                save(&dir, "expected.png", w, h, &expected.pixels);
                let p = save(
                    &dir,
                    "diff.png",
                    w,
                    h,
                    &diff_image(&actual.pixels, &expected.pixels),
                );
                if !pass {
                    failures.push(format!(
                        "{} ({model}): {s:?} against {t:?}; images in {}",
                        case.name,
                        p.display()
                    ));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "the CPU reference's textures are off OpenGL's:\n{}",
        failures.join("\n")
    );
}

/// Every model that has an OpenGL counterpart.
const ALL_GL: [ShadingModel; 4] = [
    ShadingModel::Gouraud,
    ShadingModel::Interpolation,
    ShadingModel::GlFlat,
    ShadingModel::Phong,
];
const SMOOTH_AND_PHONG: [ShadingModel; 2] = [ShadingModel::Gouraud, ShadingModel::Phong];

/// An image from a function of the texel.
fn image(name: &str, width: u32, height: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> TextureImage {
    let mut rgba8 = Vec::with_capacity(width as usize * height as usize * 4);
    for y in 0..height {
        for x in 0..width {
            rgba8.extend_from_slice(&f(x, y));
        }
    }
    TextureImage {
        name: name.into(),
        width,
        height,
        rgba8,
    }
}

/// Texels that tell their neighbours apart in every channel and show the
/// image's orientation: red grows to the right, green downwards, blue
/// alternates, the top-left texel is white.
fn labelled(width: u32, height: u32) -> TextureImage {
    image("labelled", width, height, |x, y| {
        if (x, y) == (0, 0) {
            return [255, 255, 255, 255];
        }
        let ramp = |i: u32, n: u32| (30 + 200 * i / (n - 1).max(1)) as u8;
        let b = if (x + y) % 2 == 0 { 60 } else { 200 };
        [ramp(x, width), ramp(y, height), b, 255]
    })
}

/// A smooth image with fine detail on top (for minification: levels
/// differ, but by a bounded amount per level).
fn detailed(size: u32) -> TextureImage {
    image("detailed", size, size, |x, y| {
        let fine = if (x / 2 + y / 2) % 2 == 0 { 24 } else { 0 };
        let r = 60 + (120 * x / size) as u8 + fine;
        let g = 60 + (120 * y / size) as u8 + fine;
        let b = 200 - (80 * (x + y) / (2 * size)) as u8;
        [r, g, b, 255]
    })
}

fn sampler(mag: Filter, min: Filter, mipmap: Option<Filter>, wrap: Wrap) -> Sampler {
    Sampler {
        mag_filter: mag,
        min_filter: min,
        mipmap,
        wrap_s: wrap,
        wrap_t: wrap,
    }
}

fn texture(image: TextureImage, sampler: Sampler) -> Texture {
    Texture {
        sampler,
        ..Texture::new(Arc::new(image))
    }
}

/// A subdivided plane over [-1, 1]² with coordinates (0, 0) at the top
/// left and (1, 1) at the bottom right, set 1 being set 0 mirrored in u.
fn plane(subdivisions: u32) -> Mesh {
    let mut mesh = MeshSpec::Plane { subdivisions }.build().expect("plane");
    let uv: Vec<Vec2> = mesh
        .positions
        .iter()
        .map(|p| Vec2::new((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0))
        .collect();
    mesh.texcoords[1] = uv.iter().map(|t| Vec2::new(1.0 - t.x, t.y)).collect();
    mesh.texcoords[0] = uv;
    mesh
}

/// A UV sphere whose seam column is duplicated (u runs 0 to 1 round it,
/// the seam at the back), v from the north pole (0) to the south (1).
fn sphere(slices: u32, stacks: u32) -> Mesh {
    let mut mesh = Mesh::default();
    for j in 0..=stacks {
        let theta = std::f32::consts::PI * j as f32 / stacks as f32;
        for i in 0..=slices {
            let phi = std::f32::consts::TAU * i as f32 / slices as f32 - std::f32::consts::PI;
            let p = Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            mesh.positions.push(p);
            mesh.normals.push(p);
            mesh.texcoords[0].push(Vec2::new(
                i as f32 / slices as f32,
                j as f32 / stacks as f32,
            ));
        }
    }
    let at = |i: u32, j: u32| j * (slices + 1) + i;
    for j in 0..stacks {
        for i in 0..slices {
            let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            mesh.indices.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    mesh
}

fn material() -> Material {
    Material {
        ambient: Vec3::new(0.3, 0.3, 0.3),
        diffuse: Vec3::new(0.8, 0.8, 0.8),
        specular: Vec3::new(0.4, 0.4, 0.4),
        emission: Vec3::ZERO,
        shininess: 20.0,
        alpha: 1.0,
    }
}

fn scene(mesh: Mesh, transform: Mat4, textures: Vec<Option<Texture>>) -> Scene {
    let mut object = Object::new(mesh, material());
    object.transform = transform;
    object.textures.base_colour = textures.first().cloned().flatten();
    object.textures.emissive = textures.get(1).cloned().flatten();
    Scene {
        camera: Camera::default(),
        lights: vec![Light {
            specular: Vec3::splat(0.8),
            ..Light::white(LightKind::Directional {
                direction: Vec3::new(-0.5, 0.8, 1.0),
            })
        }],
        options: LightingOptions {
            global_ambient: Vec3::splat(0.15),
            ..Default::default()
        },
        objects: vec![object],
        background: Vec4::ZERO,
    }
}

fn case(name: &'static str, scene: Scene, models: &[ShadingModel], tolerance: Tolerance) -> Case {
    Case {
        name,
        scene,
        srgb: false,
        models: models.to_vec(),
        tolerance,
    }
}

/// A plane leaning back 60 degrees: the level of detail grows up the
/// image, so one plane crosses several levels.
fn leaning() -> Mat4 {
    Mat4::from_translation(Vec3::new(0.0, -0.3, 0.0)) * Mat4::from_rotation_x(-1.05)
}

#[test]
fn magnified_textures_match_opengl() {
    let nearest = sampler(Filter::Nearest, Filter::Nearest, None, Wrap::Repeat);
    let linear = sampler(Filter::Linear, Filter::Linear, None, Wrap::Repeat);
    run(vec![
        case(
            "nearest-plane",
            scene(
                plane(4),
                Mat4::IDENTITY,
                vec![Some(texture(labelled(8, 8), nearest))],
            ),
            &ALL_GL,
            MAGNIFIED,
        ),
        case(
            "linear-plane",
            scene(
                plane(4),
                Mat4::IDENTITY,
                vec![Some(texture(labelled(8, 8), linear))],
            ),
            &ALL_GL,
            MAGNIFIED,
        ),
        case(
            "nearest-sphere",
            scene(
                sphere(24, 12),
                Mat4::from_rotation_y(0.4),
                vec![Some(texture(labelled(16, 8), nearest))],
            ),
            &ALL_GL,
            MAGNIFIED,
        ),
        case(
            "linear-sphere",
            scene(
                sphere(24, 12),
                Mat4::from_rotation_y(0.4),
                vec![Some(texture(labelled(16, 8), linear))],
            ),
            &ALL_GL,
            MAGNIFIED,
        ),
    ]);
}

#[test]
fn mipmapped_minification_matches_opengl() {
    let tiled = |s: Sampler| {
        let mut t = texture(detailed(64), s);
        t.transform.scale = Vec2::splat(4.0);
        Some(t)
    };
    let mip = |min, between| sampler(Filter::Linear, min, Some(between), Wrap::Repeat);
    run(vec![
        case(
            "trilinear-leaning",
            scene(
                plane(8),
                leaning(),
                vec![tiled(mip(Filter::Linear, Filter::Linear))],
            ),
            &SMOOTH_AND_PHONG,
            MINIFIED,
        ),
        case(
            "linear-mipmap-nearest-leaning",
            scene(
                plane(8),
                leaning(),
                vec![tiled(mip(Filter::Linear, Filter::Nearest))],
            ),
            &SMOOTH_AND_PHONG,
            MINIFIED,
        ),
        case(
            "nearest-mipmap-linear-facing",
            scene(
                plane(4),
                Mat4::IDENTITY,
                vec![tiled(sampler(
                    Filter::Nearest,
                    Filter::Nearest,
                    Some(Filter::Linear),
                    Wrap::Repeat,
                ))],
            ),
            &SMOOTH_AND_PHONG,
            MINIFIED,
        ),
    ]);
}

#[test]
fn wrap_modes_and_the_transform_match_opengl() {
    // Coordinates from -0.75 to 1.75: every wrap mode shows outside [0, 1].
    let outside = |wrap_s, wrap_t| {
        let mut t = texture(
            labelled(8, 8),
            Sampler {
                wrap_s,
                wrap_t,
                ..sampler(Filter::Linear, Filter::Linear, None, Wrap::Repeat)
            },
        );
        t.transform = TextureTransform {
            offset: Vec2::splat(-0.75),
            rotation: 0.0,
            scale: Vec2::splat(2.5),
        };
        Some(t)
    };
    let mut rotated = texture(
        labelled(8, 8),
        sampler(Filter::Linear, Filter::Linear, None, Wrap::MirroredRepeat),
    );
    rotated.transform = TextureTransform {
        offset: Vec2::new(0.3, -0.2),
        rotation: 0.6,
        scale: Vec2::new(1.5, 0.8),
    };
    run(vec![
        case(
            "repeat",
            scene(
                plane(4),
                Mat4::IDENTITY,
                vec![outside(Wrap::Repeat, Wrap::Repeat)],
            ),
            &SMOOTH_AND_PHONG,
            MAGNIFIED,
        ),
        case(
            "clamp-s-mirror-t",
            scene(
                plane(4),
                Mat4::IDENTITY,
                vec![outside(Wrap::ClampToEdge, Wrap::MirroredRepeat)],
            ),
            &SMOOTH_AND_PHONG,
            MAGNIFIED,
        ),
        case(
            "mirror-s-clamp-t",
            scene(
                plane(4),
                Mat4::IDENTITY,
                vec![outside(Wrap::MirroredRepeat, Wrap::ClampToEdge)],
            ),
            &SMOOTH_AND_PHONG,
            MAGNIFIED,
        ),
        case(
            "transform",
            scene(plane(4), Mat4::IDENTITY, vec![Some(rotated)]),
            &ALL_GL,
            MAGNIFIED,
        ),
    ]);
}

#[test]
fn srgb_textures_match_opengl() {
    let magnified = texture(
        labelled(8, 8),
        sampler(Filter::Linear, Filter::Linear, None, Wrap::Repeat),
    );
    let mut minified = texture(
        detailed(64),
        sampler(
            Filter::Linear,
            Filter::Linear,
            Some(Filter::Linear),
            Wrap::Repeat,
        ),
    );
    minified.transform.scale = Vec2::splat(4.0);
    let srgb = |mut c: Case| {
        c.srgb = true;
        c
    };
    run(vec![
        srgb(case(
            "srgb-magnified",
            scene(plane(4), Mat4::IDENTITY, vec![Some(magnified)]),
            &SMOOTH_AND_PHONG,
            MAGNIFIED,
        )),
        srgb(case(
            "srgb-trilinear-leaning",
            scene(plane(8), leaning(), vec![Some(minified)]),
            &SMOOTH_AND_PHONG,
            MINIFIED,
        )),
    ]);
}

/// The combination rule of docs/textures.md in the scenes it is about.
#[test]
fn the_lighting_rule_matches_opengl() {
    let linear = sampler(Filter::Linear, Filter::Linear, None, Wrap::Repeat);
    // A dark texture under a strong highlight: with separate specular the
    // highlight stays white, with single colour the texture darkens it.
    let dark = image("dark", 4, 4, |x, y| {
        [20 + 10 * x as u8, 30, 25 + 10 * y as u8, 255]
    });
    let highlight = |separate: bool| {
        let mut s = scene(
            sphere(32, 16),
            Mat4::IDENTITY,
            vec![Some(texture(dark.clone(), linear))],
        );
        s.objects[0].material.specular = Vec3::splat(1.0);
        s.objects[0].material.shininess = 30.0;
        s.lights[0].specular = Vec3::ONE;
        s.options.separate_specular = separate;
        s
    };
    // An emissive texture, with and without a base texture: Ke * E added
    // after the modulation, Ke out of the primary colour.
    let glow = image("glow", 8, 8, |x, y| {
        let on = (x + y) % 3 == 0;
        [
            if on { 250 } else { 20 },
            40 + 20 * x as u8,
            30 * y as u8,
            255,
        ]
    });
    let emissive = |base: bool| {
        let mut s = scene(
            plane(4),
            Mat4::from_rotation_y(0.3),
            vec![
                base.then(|| texture(labelled(8, 8), linear)),
                Some(texture(glow.clone(), linear)),
            ],
        );
        s.objects[0].material.emission = Vec3::new(0.8, 0.6, 0.4);
        s.objects[0].material.diffuse = Vec3::splat(0.5);
        s
    };
    // Vertex colours through colour material (GL's way of giving them to
    // the material), times the texel.
    let mut coloured = scene(
        plane(4),
        Mat4::IDENTITY,
        vec![Some(texture(labelled(8, 8), linear))],
    );
    {
        let object = &mut coloured.objects[0];
        let mesh = Arc::make_mut(&mut object.mesh);
        mesh.colours = mesh
            .positions
            .iter()
            .map(|p| Vec3::new(0.6 + 0.4 * p.x.abs(), 0.5 + 0.5 * p.y.max(0.0), 0.9))
            .collect();
    }
    coloured.options.colour_material = ColourMaterial::AmbientAndDiffuse;
    // Coordinate set 1 (set 0 mirrored in u) for the base texture.
    let mut second_set = scene(
        plane(4),
        Mat4::IDENTITY,
        vec![Some(texture(labelled(8, 8), linear))],
    );
    if let Some(t) = second_set.objects[0].textures.base_colour.as_mut() {
        t.texcoord = 1;
    }
    run(vec![
        case(
            "separate-specular-dark",
            highlight(true),
            &ALL_GL,
            MAGNIFIED,
        ),
        case("single-colour-dark", highlight(false), &ALL_GL, MAGNIFIED),
        case("emissive-and-base", emissive(true), &ALL_GL, MAGNIFIED),
        case(
            "emissive-only",
            emissive(false),
            &SMOOTH_AND_PHONG,
            MAGNIFIED,
        ),
        case(
            "vertex-colour-times-texel",
            coloured,
            &[
                ShadingModel::Gouraud,
                ShadingModel::Interpolation,
                ShadingModel::GlFlat,
            ],
            MAGNIFIED,
        ),
        case("texcoord-set-1", second_set, &SMOOTH_AND_PHONG, MAGNIFIED),
    ]);
}
