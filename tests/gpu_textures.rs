//! Textures on the Vulkan renderer, in every shading model, against
//! expectations computed here from the rule of docs/textures.md:
//!
//!   rgb = min(T.rgb * P.rgb + Ke * E.rgb + S.rgb, 1),  a = T.a * P.a
//!
//! The scenes are chosen so that the rule gives each pixel's colour in a
//! line of arithmetic: a square plane filling an orthographic view, its
//! texture coordinates running linearly across the pixels, and materials
//! that are emissive or ambient only, so P is a constant. Texel lookups
//! (`nearest`, wrap modes) and the sRGB formulas are written out in this
//! file; nothing here calls the renderer's or the reference's texture code.
//! Pixel centres never fall on a texel edge: every image side is a multiple
//! of 16 pixels per texel edge, and centres sit at half pixels.
//!
//! Tolerances: 0 levels where the arithmetic is exact in floating point (a
//! texel times 1), 1 level where a product or sum of texels is rounded to 8
//! bits, 2 levels for sRGB, whose decoding and encoding the driver does
//! with its own approximations.
//!
//! The validation layer is on for every test (tests/common).

mod common;

use std::sync::Arc;
use std::time::Duration;

use glam::{Mat4, Vec2, Vec3, Vec4};
use shadelab::gpu::{
    RenderSettings, RenderedImage, Renderer, TEXTURE_BUDGET_BYTES, TEXTURE_MAX_IMAGES,
};
use shadelab::scene::texture::{Filter, Sampler, TextureTransform, Wrap};
use shadelab::scene::{
    Camera, ColourMaterial, Light, LightKind, LightingOptions, Material, Mesh, MeshSpec, Object,
    ObjectTextures, Projection, Scene, Texture, TextureImage,
};
use shadelab::shading::ShadingModel;

use common::{sampler, save, save_comparison, with_renderer};

/// Image side of the plane tests: 4 texels of 16 pixels, or 2 of 32.
const SIDE: u32 = 64;

/// A material that only emits `ke` (P = Ke exactly, alpha 1).
fn emissive(ke: Vec3) -> Material {
    Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        emission: ke,
        shininess: 0.0,
        alpha: 1.0,
    }
}

/// The square (-1, -1)..(1, 1) at z = 0 facing +z, two triangles, with
/// texture coordinate set `set` running from `uv0` at the top-left corner
/// to `uv1` at the bottom-right (u along +x, v along -y: image rows top
/// first) and the other set, if `other` is given, set to that constant.
fn plane(set: usize, uv0: Vec2, uv1: Vec2, other: Option<Vec2>) -> Mesh {
    let positions = vec![
        Vec3::new(-1.0, 1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(-1.0, -1.0, 0.0),
    ];
    let uv = vec![uv0, Vec2::new(uv1.x, uv0.y), uv1, Vec2::new(uv0.x, uv1.y)];
    let mut texcoords: [Vec<Vec2>; 2] = Default::default();
    texcoords[set] = uv;
    if let Some(c) = other {
        texcoords[1 - set] = vec![c; 4];
    }
    Mesh {
        positions,
        normals: vec![Vec3::Z; 4],
        indices: vec![0, 3, 2, 0, 2, 1],
        colours: Vec::new(),
        texcoords,
    }
}

/// The plane seen straight on, filling a square image exactly.
fn plane_scene(mesh: Mesh, material: Material, textures: ObjectTextures) -> Scene {
    let mut object = Object::new(mesh, material);
    object.textures = textures;
    Scene {
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 2.0),
            projection: Projection::Orthographic { ymag: 1.0 },
            ..Camera::default()
        },
        lights: Vec::new(),
        options: LightingOptions {
            global_ambient: Vec3::ZERO,
            ..Default::default()
        },
        objects: vec![object],
        background: Vec4::ZERO,
    }
}

/// A 4x4 image, every texel a different colour; texel (1, 2) half transparent.
fn pattern_4x4() -> TextureImage {
    let mut rgba8 = Vec::new();
    for y in 0..4u8 {
        for x in 0..4u8 {
            let alpha = if (x, y) == (1, 2) { 128 } else { 255 };
            rgba8.extend_from_slice(&[20 + 60 * x, 10 + 70 * y, 200 - 40 * x - 10 * y, alpha]);
        }
    }
    TextureImage {
        name: "pattern".into(),
        width: 4,
        height: 4,
        rgba8,
    }
}

/// A 4x4 image named "glow" whose texel i (row-major) is `texel(i)`: the
/// emissive textures, each a pattern other than [`pattern_4x4`].
fn glow_4x4(texel: impl Fn(u8) -> [u8; 4]) -> TextureImage {
    TextureImage {
        name: "glow".into(),
        width: 4,
        height: 4,
        rgba8: (0..16u8).flat_map(texel).collect(),
    }
}

/// A 2x2 image: red, green over blue, white.
fn pattern_2x2() -> TextureImage {
    TextureImage {
        name: "2x2".into(),
        width: 2,
        height: 2,
        rgba8: vec![
            255, 0, 0, 255, /**/ 0, 255, 0, 255, //
            0, 0, 255, 255, /**/ 255, 255, 255, 255,
        ],
    }
}

/// Nearest filtering, no mipmaps, the given wrap modes.
fn nearest(wrap: Wrap) -> Sampler {
    sampler(Filter::Nearest, Filter::Nearest, None, wrap)
}

fn texture(image: &Arc<TextureImage>, sampler: Sampler) -> Texture {
    Texture {
        image: image.clone(),
        sampler,
        texcoord: 0,
        transform: TextureTransform::default(),
        srgb: None,
    }
}

fn settings(model: ShadingModel, side: u32, srgb: bool) -> RenderSettings {
    RenderSettings {
        width: side,
        height: side,
        samples: 1,
        srgb,
        shading: model,
        overlay: Default::default(),
    }
}

fn draw(renderer: &mut Renderer, scene: &Scene, model: ShadingModel, srgb: bool) -> RenderedImage {
    draw_sized(renderer, scene, &settings(model, SIDE, srgb))
}

fn draw_sized(renderer: &mut Renderer, scene: &Scene, settings: &RenderSettings) -> RenderedImage {
    renderer.render(scene, settings).expect("render").0
}

/// The plane with coordinates `uv0`..`uv1` in set 0 emitting `ke`, its
/// only texture `base` (so P = Ke).
fn base_textured_plane(uv0: Vec2, uv1: Vec2, ke: Vec3, base: Texture) -> Scene {
    plane_scene(
        plane(0, uv0, uv1, None),
        emissive(ke),
        ObjectTextures {
            base_colour: Some(base),
            emissive: None,
        },
    )
}

/// The (u, v) at the centre of pixel (x, y) of a square image of `side`
/// for coordinates running from `uv0` (top-left) to `uv1` (bottom-right).
fn uv_at(x: u32, y: u32, side: u32, uv0: Vec2, uv1: Vec2) -> Vec2 {
    let t = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / side as f32;
    uv0 + (uv1 - uv0) * t
}

/// GL_NEAREST's texel of `image` at `uv`, both axes wrapped by `wrap`.
fn nearest_texel(image: &TextureImage, uv: Vec2, wrap: Wrap) -> [u8; 4] {
    image.texel(
        nearest_index(uv.x, image.width, wrap),
        nearest_index(uv.y, image.height, wrap),
    )
}

/// GL_NEAREST's texel index along one axis of `n` texels, after wrapping.
fn nearest_index(coordinate: f32, n: u32, wrap: Wrap) -> u32 {
    let n_f = n as f32;
    let t = match wrap {
        Wrap::Repeat => coordinate - coordinate.floor(),
        Wrap::ClampToEdge | Wrap::ClampToBorder(_) => coordinate.clamp(0.0, 1.0),
        Wrap::MirroredRepeat => {
            let tile = coordinate.floor();
            let f = coordinate - tile;
            if (tile as i64).rem_euclid(2) == 1 {
                1.0 - f
            } else {
                f
            }
        }
    };
    ((t * n_f).floor() as u32).min(n - 1)
}

/// Compares `actual` with `expected` over every pixel, writing the images
/// when some channel differs by more than `tolerance`.
fn assert_image(test: &str, actual: &RenderedImage, expected: &[u8], tolerance: u8) {
    let mut worst = (0u8, 0usize);
    for (i, (a, e)) in actual.pixels.iter().zip(expected).enumerate() {
        let d = a.abs_diff(*e);
        if d > worst.0 {
            worst = (d, i);
        }
    }
    if worst.0 > tolerance {
        let (w, h) = (actual.width, actual.height);
        let path = save_comparison(test, w, h, &actual.pixels, expected);
        let pixel = worst.1 / 4;
        let (x, y) = (pixel as u32 % w, pixel as u32 / w);
        panic!(
            "{test}: channel {} of pixel ({x}, {y}) is {} levels off (tolerance {tolerance}): \
             actual {:?}, expected {:?}; images next to {}",
            worst.1 % 4,
            worst.0,
            &actual.pixels[pixel * 4..pixel * 4 + 4],
            &expected[pixel * 4..pixel * 4 + 4],
            path.display()
        );
    }
}

/// Draws `scene` in every shading model and compares each image with
/// `expected` (see [`assert_image`]), naming them `<test>_<model>`.
fn assert_in_every_model(test: &str, scene: &Scene, expected: &[u8], tolerance: u8) {
    with_renderer(|r| {
        for model in ShadingModel::EVERY {
            let actual = draw(r, scene, model, false);
            assert_image(&format!("{test}_{model}"), &actual, expected, tolerance);
        }
    });
}

/// The expected image of a plane whose every pixel is `colour(u, v)`.
fn expected_over_plane(
    side: u32,
    uv0: Vec2,
    uv1: Vec2,
    colour: impl Fn(Vec2) -> [u8; 4],
) -> Vec<u8> {
    let mut out = Vec::with_capacity((side * side * 4) as usize);
    for y in 0..side {
        for x in 0..side {
            out.extend_from_slice(&colour(uv_at(x, y, side, uv0, uv1)));
        }
    }
    out
}

fn unorm(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

#[test]
fn nearest_texels_land_where_the_coordinates_say_in_every_model() {
    // Ke = 1, so P = 1 and each pixel is its texel, alpha included:
    // T * 1 is exact, tolerance 0.
    let image = Arc::new(pattern_4x4());
    let (uv0, uv1) = (Vec2::ZERO, Vec2::ONE);
    let scene = base_textured_plane(uv0, uv1, Vec3::ONE, texture(&image, nearest(Wrap::Repeat)));
    let expected =
        expected_over_plane(SIDE, uv0, uv1, |uv| nearest_texel(&image, uv, Wrap::Repeat));
    assert_in_every_model("nearest_texels", &scene, &expected, 0);
}

#[test]
fn base_colour_reads_texcoord_1_through_its_transform() {
    // The texture reads set 1 (set 0 is a constant that would show one
    // texel everywhere), through scale 0.5 and offset (0.5, 0.25):
    // u' = 0.5 u + 0.5, v' = 0.5 v + 0.25, worked out here by hand.
    let image = Arc::new(pattern_4x4());
    let (uv0, uv1) = (Vec2::ZERO, Vec2::ONE);
    let mut base = texture(&image, nearest(Wrap::Repeat));
    base.texcoord = 1;
    base.transform = TextureTransform {
        offset: Vec2::new(0.5, 0.25),
        rotation: 0.0,
        scale: Vec2::splat(0.5),
    };
    let scene = plane_scene(
        plane(1, uv0, uv1, Some(Vec2::splat(0.1))),
        emissive(Vec3::ONE),
        ObjectTextures {
            base_colour: Some(base),
            emissive: None,
        },
    );
    let expected = expected_over_plane(SIDE, uv0, uv1, |uv| {
        let uv = Vec2::new(0.5 * uv.x + 0.5, 0.5 * uv.y + 0.25);
        nearest_texel(&image, uv, Wrap::Repeat)
    });
    assert_in_every_model("texcoord_1_transform", &scene, &expected, 0);
}

#[test]
fn wrap_modes_repeat_clamp_and_mirror_outside_zero_to_one() {
    // Coordinates from -1 to 2: three tiles of a 2x2 image across the
    // plane, 32 pixels a tile, 16 a texel. s and t take the same mode.
    let image = Arc::new(pattern_2x2());
    with_renderer(|r| {
        for wrap in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
            let models = [ShadingModel::Gouraud, ShadingModel::Phong];
            assert_wrapped(r, &image, wrap, &models, &format!("wrap_{wrap:?}"));
        }
    });
}

/// Draws `image` (2 texels a side) across the plane at coordinates -1..2
/// with `wrap` and P = Ke = 1 in each of `models`, 96 pixels square (16 a
/// texel), and compares with the texels picked here, tolerance 0; the
/// images are named `<test>_<model>`.
fn assert_wrapped(
    r: &mut Renderer,
    image: &Arc<TextureImage>,
    wrap: Wrap,
    models: &[ShadingModel],
    test: &str,
) {
    let side = 96;
    let (uv0, uv1) = (Vec2::splat(-1.0), Vec2::splat(2.0));
    let scene = base_textured_plane(uv0, uv1, Vec3::ONE, texture(image, nearest(wrap)));
    let expected = expected_over_plane(side, uv0, uv1, |uv| nearest_texel(image, uv, wrap));
    for &model in models {
        let actual = draw_sized(r, &scene, &settings(model, side, false));
        assert_image(&format!("{test}_{model}"), &actual, &expected, 0);
    }
}

#[test]
fn mirrored_repeat_holds_under_flat_shading() {
    // The wrap test above runs the smooth models; flat and gl-flat draw
    // through their own pipelines (per-triangle colours), whose texture
    // coordinates must still be interpolated per fragment and mirrored.
    // Same 2x2 image, coordinates -1..2, P = Ke = 1: tolerance 0.
    let image = Arc::new(pattern_2x2());
    let models = [ShadingModel::Flat, ShadingModel::GlFlat];
    with_renderer(|r| assert_wrapped(r, &image, Wrap::MirroredRepeat, &models, "mirrored_flat"));
}

#[test]
fn texture_transform_rotation_follows_the_extension_matrix() {
    // KHR_texture_transform as the Khronos sample TextureTransformTest
    // shows it (its arrow points at the green marker, docs/gltf.md;
    // tests/texture_loading.rs checks the sample): uv' = T * R * S * uv with
    //   u' = cos * sx * u + sin * sy * v + ox
    //   v' = -sin * sx * u + cos * sy * v + oy,
    // written out here, not taken from TextureTransform. (The GLSL snippet
    // in the extension's README reads as the transpose of this rotation;
    // the sample model, which viewers are tested against, decides.)
    // Rotation 90 degrees, scale (1, 0.5), offset (1, 0.25):
    // u' = 0.5 v + 1, v' = 0.25 - u. Rotating the other way, or scaling
    // after rotating, gives other texels. No pixel centre lands within
    // 1/64 texel of an edge, so cos(pi/2) not being exactly 0 in f32 does
    // not matter: tolerance 0.
    let image = Arc::new(pattern_4x4());
    let (uv0, uv1) = (Vec2::ZERO, Vec2::ONE);
    let (rotation, scale, offset) = (
        std::f32::consts::FRAC_PI_2,
        Vec2::new(1.0, 0.5),
        Vec2::new(1.0, 0.25),
    );
    let mut base = texture(&image, nearest(Wrap::Repeat));
    base.transform = TextureTransform {
        offset,
        rotation,
        scale,
    };
    let scene = base_textured_plane(uv0, uv1, Vec3::ONE, base);
    let expected = expected_over_plane(SIDE, uv0, uv1, |uv| {
        let (c, s) = (f64::from(rotation).cos(), f64::from(rotation).sin());
        let (u, v) = (f64::from(uv.x), f64::from(uv.y));
        let (sx, sy) = (f64::from(scale.x), f64::from(scale.y));
        let u2 = c * sx * u + s * sy * v + f64::from(offset.x);
        let v2 = -s * sx * u + c * sy * v + f64::from(offset.y);
        nearest_texel(&image, Vec2::new(u2 as f32, v2 as f32), Wrap::Repeat)
    });
    // The hand-worked form of the same numbers, to catch a slip above.
    let hand = expected_over_plane(SIDE, uv0, uv1, |uv| {
        nearest_texel(
            &image,
            Vec2::new(0.5 * uv.y + 1.0, 0.25 - uv.x),
            Wrap::Repeat,
        )
    });
    assert_eq!(expected, hand, "the matrix and the hand-worked form agree");
    assert_in_every_model("transform_rotation", &scene, &expected, 0);
}

/// The plane with every vertex coloured `colour`.
fn coloured_plane(colour: Vec3) -> Mesh {
    let mut mesh = plane(0, Vec2::ZERO, Vec2::ONE, None);
    mesh.colours = vec![colour; mesh.positions.len()];
    mesh
}

#[test]
fn a_vertex_colour_and_a_texel_multiply_under_colour_material_multiply() {
    // glTF's rule (ColourMaterial::Multiply): the vertex colour C scales Ka
    // and Kd; with Ka = 1 under global ambient 1, no lights and Ke = 0,
    // P = C exactly, so rgb = T * C. Every vertex has the same C, so no
    // model's interpolation changes it. Under ColourMaterial::None the
    // colour is ignored and rgb = T. Tolerance 1 (T * C rounded to 8 bits).
    let image = Arc::new(pattern_4x4());
    let (uv0, uv1) = (Vec2::ZERO, Vec2::ONE);
    let colour = Vec3::new(1.0, 0.5, 0.25);
    let material = Material {
        ambient: Vec3::ONE,
        ..emissive(Vec3::ZERO)
    };
    let mut scene = plane_scene(
        coloured_plane(colour),
        material,
        ObjectTextures {
            base_colour: Some(texture(&image, nearest(Wrap::Repeat))),
            emissive: None,
        },
    );
    scene.options.global_ambient = Vec3::ONE;
    let texel_at = |uv: Vec2| nearest_texel(&image, uv, Wrap::Repeat);
    let multiplied = expected_over_plane(SIDE, uv0, uv1, |uv| {
        let t = texel_at(uv);
        let c = colour.to_array();
        let level = |i: usize| unorm(f32::from(t[i]) / 255.0 * c[i]);
        [level(0), level(1), level(2), t[3]]
    });
    let ignored = expected_over_plane(SIDE, uv0, uv1, texel_at);
    with_renderer(|r| {
        for model in ShadingModel::EVERY {
            scene.options.colour_material = ColourMaterial::Multiply;
            let actual = draw(r, &scene, model, false);
            assert_image(
                &format!("vertex_colour_multiply_{model}"),
                &actual,
                &multiplied,
                1,
            );
            scene.options.colour_material = ColourMaterial::None;
            let actual = draw(r, &scene, model, false);
            assert_image(&format!("vertex_colour_none_{model}"), &actual, &ignored, 1);
        }
    });
}

#[test]
fn colour_material_emission_replaces_ke_that_the_emissive_texture_scales() {
    // glColorMaterial(GL_EMISSION): the vertex colour C replaces Ke, and
    // with an emissive texture Ke is added per fragment times E
    // (docs/textures.md): rgb = T * P + C * E with P = Ka * Ia,global =
    // 0.5 (Ke left out of P). The material's own Ke, (0.1, 0.9, 0.3), must
    // show nowhere; were it used, or C added to P, the colours differ.
    // Tolerance 1 (a product and a sum rounded to 8 bits).
    let base = Arc::new(pattern_4x4());
    let glow = Arc::new(glow_4x4(|i| [15 * i, 200 - 7 * i, 40 + 5 * i, 255]));
    let (uv0, uv1) = (Vec2::ZERO, Vec2::ONE);
    let colour = Vec3::new(1.0, 0.5, 0.25);
    let material = Material {
        ambient: Vec3::splat(0.5),
        ..emissive(Vec3::new(0.1, 0.9, 0.3))
    };
    let mut scene = plane_scene(
        coloured_plane(colour),
        material,
        ObjectTextures {
            base_colour: Some(texture(&base, nearest(Wrap::Repeat))),
            emissive: Some(texture(&glow, nearest(Wrap::Repeat))),
        },
    );
    scene.options.global_ambient = Vec3::ONE;
    scene.options.colour_material = ColourMaterial::Emission;
    let expected = expected_over_plane(SIDE, uv0, uv1, |uv| {
        let i = |c: f32| nearest_index(c, 4, Wrap::Repeat);
        let (t, e) = (base.texel(i(uv.x), i(uv.y)), glow.texel(i(uv.x), i(uv.y)));
        let c = colour.to_array();
        let level =
            |k: usize| unorm(f32::from(t[k]) / 255.0 * 0.5 + c[k] * f32::from(e[k]) / 255.0);
        [level(0), level(1), level(2), t[3]]
    });
    assert_in_every_model("colour_material_emission", &scene, &expected, 1);
}

#[test]
fn the_texture_cache_stays_within_its_image_count_and_evicts_the_oldest() {
    // More distinct images than the cache keeps, drawn one scene after
    // another while every image stays alive (so none is freed as dead):
    // the cache's own accounting (Renderer::texture_cache_usage) never
    // exceeds TEXTURE_MAX_IMAGES, each frame still shows its own image
    // (a solid colour, P = Ke = 1, tolerance 0), a recently drawn image is
    // not uploaded again, and the first one, evicted long ago, is.
    let count = TEXTURE_MAX_IMAGES + 4;
    let images: Vec<Arc<TextureImage>> = (0..count)
        .map(|i| {
            let level = (i * 7 % 256) as u8;
            Arc::new(TextureImage::solid(
                &format!("solid {i}"),
                8,
                8,
                [level, 255 - level, 100, 255],
            ))
        })
        .collect();
    let scene_of = |image: &Arc<TextureImage>| {
        base_textured_plane(
            Vec2::ZERO,
            Vec2::ONE,
            Vec3::ONE,
            texture(image, nearest(Wrap::Repeat)),
        )
    };
    let side = 16;
    let gouraud = settings(ShadingModel::Gouraud, side, false);
    let solid = |image: &TextureImage| -> Vec<u8> {
        (0..side * side).flat_map(|_| image.texel(0, 0)).collect()
    };
    with_renderer(|r| {
        let mut most = 0;
        for image in &images {
            let (actual, timings) = r.render(scene_of(image), &gouraud).expect("render");
            let expected = solid(image);
            assert_image("texture_cache_frames", &actual, &expected, 0);
            assert!(
                timings.texture_upload > Duration::ZERO,
                "a new image uploads"
            );
            let usage = r.texture_cache_usage();
            assert!(usage.bytes <= TEXTURE_BUDGET_BYTES, "{usage:?}");
            most = most.max(usage.images);
        }
        assert_eq!(
            most, TEXTURE_MAX_IMAGES,
            "the cache filled up, and no further"
        );
        let (_, again) = r
            .render(scene_of(&images[count - 1]), &gouraud)
            .expect("render");
        assert_eq!(again.texture_upload, Duration::ZERO, "the newest is kept");
        let (actual, first) = r.render(scene_of(&images[0]), &gouraud).expect("render");
        assert!(
            first.texture_upload > Duration::ZERO,
            "the oldest was evicted"
        );
        assert_image("texture_cache_reupload", &actual, &solid(&images[0]), 0);
        assert_eq!(r.texture_cache_usage().images, TEXTURE_MAX_IMAGES);
    });
}

#[test]
fn one_scene_with_more_images_than_the_cache_keeps_still_draws() {
    // The images of the scene being drawn are never evicted for it: a
    // scene of TEXTURE_MAX_IMAGES + 2 textured strips draws each strip in
    // its own colour (P = Ke = 1, tolerance 0), the cache holding them all
    // for that frame; a following one-image scene shrinks it back.
    let count = TEXTURE_MAX_IMAGES + 2;
    let side = count as u32 * 4;
    let images: Vec<Arc<TextureImage>> = (0..count)
        .map(|i| {
            let level = (i * 5 % 256) as u8;
            Arc::new(TextureImage::solid(
                &format!("strip {i}"),
                4,
                4,
                [level, 50, 255 - level, 255],
            ))
        })
        .collect();
    let mut scene = plane_scene(
        plane(0, Vec2::ZERO, Vec2::ONE, None),
        emissive(Vec3::ONE),
        ObjectTextures::default(),
    );
    let template = scene.objects.pop().expect("the plane");
    for (i, image) in images.iter().enumerate() {
        // Strip i covers columns 4i..4i+4 of the image: the plane squeezed
        // to 2/count of the view's width and moved into place.
        let width = 2.0 / count as f32;
        let x = -1.0 + width * (i as f32 + 0.5);
        let mut object = template.clone();
        object.transform = Mat4::from_translation(Vec3::new(x, 0.0, 0.0))
            * Mat4::from_scale(Vec3::new(width / 2.0, 1.0, 1.0));
        object.textures.base_colour = Some(texture(image, nearest(Wrap::Repeat)));
        scene.objects.push(object);
    }
    let mut expected = Vec::new();
    for _y in 0..side {
        for x in 0..side {
            expected.extend_from_slice(&images[(x / 4) as usize].texel(0, 0));
        }
    }
    with_renderer(|r| {
        let actual = draw_sized(r, &scene, &settings(ShadingModel::Phong, side, false));
        assert_image("texture_cache_big_scene", &actual, &expected, 0);
        assert_eq!(r.texture_cache_usage().images, count);
        let small = base_textured_plane(
            Vec2::ZERO,
            Vec2::ONE,
            Vec3::ONE,
            texture(&images[0], nearest(Wrap::Repeat)),
        );
        // The next scene, though its one image is cached, takes the cache
        // back to its count (the big scene's oldest two go); one with a
        // new image (a fresh Arc) keeps it there.
        r.render(&small, &settings(ShadingModel::Phong, 16, false))
            .expect("render");
        assert_eq!(r.texture_cache_usage().images, TEXTURE_MAX_IMAGES);
        let fresh = Arc::new(TextureImage::solid("fresh", 4, 4, [1, 2, 3, 255]));
        let mut other = small.clone();
        other.objects[0].textures.base_colour = Some(texture(&fresh, nearest(Wrap::Repeat)));
        r.render(&other, &settings(ShadingModel::Phong, 16, false))
            .expect("render");
        assert_eq!(r.texture_cache_usage().images, TEXTURE_MAX_IMAGES);
    });
}

#[test]
fn an_emissive_texture_scales_ke_and_adds_after_the_modulated_primary() {
    // Ka = 0.5 under global ambient 1 gives P = 0.5 exactly; Ke = 1 is
    // scaled by E per fragment and added: rgb = T * 0.5 + E. Were Ke left
    // in P, P would clamp to 1 and every pixel would be T + E. The emissive
    // image is a different 4x4 pattern, read from set 0 while the base
    // colour reads set 1 mirrored in u, so a swapped texture or set shows.
    let base = Arc::new(pattern_4x4());
    let emission = Arc::new(glow_4x4(|i| [4 * i, 90 - 5 * i, 3 * i * (i % 3), 255]));
    let (uv0, uv1) = (Vec2::ZERO, Vec2::ONE);
    let mut mesh = plane(0, uv0, uv1, None);
    mesh.texcoords[1] = mesh.texcoords[0]
        .iter()
        .map(|uv| Vec2::new(1.0 - uv.x, uv.y))
        .collect();
    let material = Material {
        ambient: Vec3::splat(0.5),
        emission: Vec3::ONE,
        ..emissive(Vec3::ZERO)
    };
    let mut base_texture = texture(&base, nearest(Wrap::ClampToEdge));
    base_texture.texcoord = 1;
    let mut scene = plane_scene(
        mesh,
        material,
        ObjectTextures {
            base_colour: Some(base_texture),
            emissive: Some(texture(&emission, nearest(Wrap::ClampToEdge))),
        },
    );
    scene.options.global_ambient = Vec3::ONE;
    let expected = expected_over_plane(SIDE, uv0, uv1, |uv| {
        let i = |c: f32| nearest_index(c, 4, Wrap::ClampToEdge);
        let t = base.texel(i(1.0 - uv.x), i(uv.y));
        let e = emission.texel(i(uv.x), i(uv.y));
        let level = |c: usize| unorm(f32::from(t[c]) / 255.0 * 0.5 + f32::from(e[c]) / 255.0);
        [level(0), level(1), level(2), t[3]]
    });
    assert_in_every_model("emissive_texture", &scene, &expected, 1);
}

#[test]
fn back_faces_under_two_sided_lighting_add_the_back_emission_times_the_texel() {
    // The plane turned 180 degrees about y shows its back, u now running
    // right to left. Two-sided: the back material (Ka = 0.25 under global
    // ambient 1, Ke = (1, 0.5, 0.25)) applies, rgb = T * 0.25 + Ke * E,
    // both textures reading set 0. The front material would give other
    // colours (Ka 0, Ke 0).
    let base = Arc::new(pattern_4x4());
    let glow = Arc::new(glow_4x4(|i| [200 - 9 * i, 12 * i, 100, 255]));
    let (uv0, uv1) = (Vec2::ZERO, Vec2::ONE);
    let back = Material {
        ambient: Vec3::splat(0.25),
        emission: Vec3::new(1.0, 0.5, 0.25),
        ..emissive(Vec3::ZERO)
    };
    let mut scene = plane_scene(
        plane(0, uv0, uv1, None),
        emissive(Vec3::ZERO),
        ObjectTextures {
            base_colour: Some(texture(&base, nearest(Wrap::Repeat))),
            emissive: Some(texture(&glow, nearest(Wrap::Repeat))),
        },
    );
    scene.objects[0].back_material = back;
    scene.objects[0].transform = Mat4::from_rotation_y(std::f32::consts::PI);
    scene.options.two_sided = true;
    scene.options.global_ambient = Vec3::ONE;
    let expected = expected_over_plane(SIDE, uv0, uv1, |uv| {
        let i = |c: f32| nearest_index(c, 4, Wrap::Repeat);
        let (x, y) = (i(1.0 - uv.x), i(uv.y));
        let (t, e) = (base.texel(x, y), glow.texel(x, y));
        let ke = back.emission.to_array();
        let level =
            |c: usize| unorm(f32::from(t[c]) / 255.0 * 0.25 + ke[c] * f32::from(e[c]) / 255.0);
        [level(0), level(1), level(2), t[3]]
    });
    assert_in_every_model("two_sided_emissive", &scene, &expected, 1);
}

#[test]
fn srgb_decodes_texels_before_lighting_and_encodes_the_result() {
    // Ke = 0.5: by default the stored byte is the texel's value, so the
    // pixel is byte * 0.5; with --srgb the byte is decoded, halved in
    // linear and encoded again (the sRGB formulas of IEC 61966-2-1).
    let image = Arc::new(pattern_4x4());
    let (uv0, uv1) = (Vec2::ZERO, Vec2::ONE);
    let scene = base_textured_plane(
        uv0,
        uv1,
        Vec3::splat(0.5),
        texture(&image, nearest(Wrap::Repeat)),
    );
    let decode = |b: u8| {
        let c = f32::from(b) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let encode = |l: f32| {
        if l <= 0.003_130_8 {
            l * 12.92
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        }
    };
    let texel_at = |uv: Vec2| nearest_texel(&image, uv, Wrap::Repeat);
    let plain = expected_over_plane(SIDE, uv0, uv1, |uv| {
        let t = texel_at(uv);
        let c = |i: usize| unorm(f32::from(t[i]) / 255.0 * 0.5);
        [c(0), c(1), c(2), t[3]]
    });
    let srgb = expected_over_plane(SIDE, uv0, uv1, |uv| {
        let t = texel_at(uv);
        let c = |i: usize| unorm(encode(decode(t[i]) * 0.5));
        // Alpha is linear in both formats.
        [c(0), c(1), c(2), t[3]]
    });
    with_renderer(|r| {
        for model in [
            ShadingModel::Flat,
            ShadingModel::Gouraud,
            ShadingModel::Phong,
        ] {
            let actual = draw(r, &scene, model, false);
            assert_image(&format!("srgb_off_{model}"), &actual, &plain, 1);
            let actual = draw(r, &scene, model, true);
            assert_image(&format!("srgb_on_{model}"), &actual, &srgb, 2);
        }
    });
}

/// A 64x64 checkerboard of single black and white texels: every mip
/// level from 1 down is grey 127.5 (each 2x2 box holds two of each).
fn checkerboard() -> TextureImage {
    let rgba8 = (0..64u32 * 64)
        .flat_map(|i| {
            let v = if (i % 64 + i / 64) % 2 == 0 { 255 } else { 0 };
            [v, v, v, 255]
        })
        .collect();
    TextureImage {
        name: "checkerboard".into(),
        width: 64,
        height: 64,
        rgba8,
    }
}

#[test]
fn mipmaps_average_a_checkerboard_to_grey_when_minified() {
    // 15.3 repeats of 64 texels over 64 pixels: about 15 texels per pixel,
    // level of detail near 4, where the generated levels are uniform grey.
    // Without mipmaps the same view aliases: pixels land on single black
    // or white texels (or between them), so the spread is wide, which shows
    // the test can tell the two apart.
    let image = Arc::new(checkerboard());
    let (uv0, uv1) = (Vec2::ZERO, Vec2::splat(15.3));
    let scene_with = |s: Sampler| base_textured_plane(uv0, uv1, Vec3::ONE, texture(&image, s));
    let mipmapped = scene_with(sampler(
        Filter::Linear,
        Filter::Linear,
        Some(Filter::Linear),
        Wrap::Repeat,
    ));
    let plain = scene_with(Sampler {
        mipmap: None,
        ..nearest(Wrap::Repeat)
    });
    with_renderer(|r| {
        for model in [
            ShadingModel::Flat,
            ShadingModel::Gouraud,
            ShadingModel::Phong,
        ] {
            let actual = draw(r, &mipmapped, model, false);
            // 127.5 rounded either way by the blits, 2 levels for filtering
            // between levels that rounded differently.
            let off = actual
                .pixels
                .chunks_exact(4)
                .position(|p| p[3] != 255 || p[..3].iter().any(|&c| !(126..=129).contains(&c)));
            if let Some(i) = off {
                let test = format!("mipmaps_{model}");
                save(&test, "actual.png", SIDE, SIDE, &actual.pixels);
                panic!(
                    "{test}: pixel {i} is {:?}, not grey 127.5 +- 2",
                    &actual.pixels[i * 4..i * 4 + 4]
                );
            }
            // Under --srgb the levels are made in linear (black and white
            // average to 0.5), and 0.5 is stored encoded: 1.055 * 0.5^(1/2.4)
            // - 0.055 = 0.7354, level 187.5; 2 levels for the driver's sRGB.
            let srgb = draw(r, &mipmapped, model, true);
            if let Some(p) = srgb
                .pixels
                .chunks_exact(4)
                .find(|p| p[3] != 255 || p[..3].iter().any(|&c| !(185..=190).contains(&c)))
            {
                save(
                    &format!("mipmaps_srgb_{model}"),
                    "actual.png",
                    SIDE,
                    SIDE,
                    &srgb.pixels,
                );
                panic!("{model}: sRGB mipmaps should average in linear to 187.5, got {p:?}");
            }
            let aliased = draw(r, &plain, model, false);
            let values: Vec<u8> = aliased.pixels.chunks_exact(4).map(|p| p[0]).collect();
            let spread = values.iter().max().unwrap() - values.iter().min().unwrap();
            assert!(
                spread > 200,
                "{model}: without mipmaps the checkerboard should alias, spread {spread}"
            );
        }
    });
}

/// A lit UV sphere with texture coordinates (all (0.5, 0.5): the tests
/// below use solid textures, so where they read does not matter).
fn sphere_scene(material: Material, separate_specular: bool) -> Scene {
    let mut mesh = MeshSpec::UvSphere {
        slices: 48,
        stacks: 24,
    }
    .build()
    .expect("sphere");
    mesh.texcoords[0] = vec![Vec2::splat(0.5); mesh.positions.len()];
    Scene {
        camera: Camera::default(),
        lights: vec![Light {
            ambient: Vec3::splat(0.3),
            ..Light::white(LightKind::Directional {
                direction: Vec3::new(0.3, 0.4, 1.0),
            })
        }],
        options: LightingOptions {
            global_ambient: Vec3::splat(0.1),
            separate_specular,
            ..Default::default()
        },
        objects: vec![Object::new(mesh, material)],
        background: Vec4::ZERO,
    }
}

#[test]
fn a_solid_texture_equals_the_material_with_its_colours_scaled() {
    // GL_MODULATE by a constant T is P * T; with no specular and P below 1
    // (no clamping) that is the equation on Ke*T, Ka*T, Kd*T, which the
    // untextured pipeline draws. Both images come from this renderer, but
    // through different shader variants: a texture applied to the wrong
    // term, or not at all, shows. Tolerance 1: T*P and the sum of scaled
    // terms round differently.
    let t = [204u8, 102, 51, 255];
    let scale = Vec3::new(204.0, 102.0, 51.0) / 255.0;
    let material = Material {
        ambient: Vec3::new(0.4, 0.5, 0.6),
        diffuse: Vec3::new(0.6, 0.5, 0.4),
        specular: Vec3::ZERO,
        emission: Vec3::new(0.05, 0.1, 0.02),
        shininess: 0.0,
        alpha: 1.0,
    };
    let mut textured = sphere_scene(material, false);
    // The default sampler: trilinear, so mipmaps of a small image too.
    textured.objects[0].textures.base_colour =
        Some(Texture::new(TextureImage::solid("solid", 8, 8, t)));
    let scaled = sphere_scene(
        Material {
            ambient: material.ambient * scale,
            diffuse: material.diffuse * scale,
            emission: material.emission * scale,
            ..material
        },
        false,
    );
    with_renderer(|r| {
        for model in ShadingModel::EVERY {
            let actual = draw(r, &textured, model, false);
            let expected = draw(r, &scaled, model, false);
            assert!(
                expected
                    .pixels
                    .chunks_exact(4)
                    .filter(|p| p[3] != 0)
                    .count()
                    > 1000,
                "the sphere covers the image"
            );
            assert_image(
                &format!("solid_texture_{model}"),
                &actual,
                &expected.pixels,
                1,
            );
        }
    });
}

#[test]
fn a_separate_specular_highlight_stays_white_on_a_black_texture() {
    // T = 0: under separate specular rgb = S (a white highlight on black),
    // under single colour rgb = 0 everywhere (the texture hides the
    // highlight; docs/textures.md).
    let material = Material {
        ambient: Vec3::splat(0.3),
        diffuse: Vec3::splat(0.7),
        specular: Vec3::ONE,
        emission: Vec3::ZERO,
        shininess: 20.0,
        alpha: 1.0,
    };
    let black = Texture {
        sampler: nearest(Wrap::Repeat),
        ..Texture::new(TextureImage::solid("black", 2, 2, [0, 0, 0, 255]))
    };
    with_renderer(|r| {
        for model in [ShadingModel::Gouraud, ShadingModel::Phong] {
            for separate in [true, false] {
                let mut scene = sphere_scene(material, separate);
                scene.objects[0].textures.base_colour = Some(black.clone());
                let image = draw(r, &scene, model, false);
                let covered: Vec<&[u8]> =
                    image.pixels.chunks_exact(4).filter(|p| p[3] != 0).collect();
                assert!(covered.len() > 1000, "the sphere covers the image");
                let brightest = covered.iter().map(|p| p[0]).max().unwrap();
                let test = format!("highlight_{model}_separate_{separate}");
                if separate {
                    if brightest < 240 {
                        save(&test, "actual.png", SIDE, SIDE, &image.pixels);
                    }
                    assert!(brightest >= 240, "{test}: highlight peaks at {brightest}");
                    // White: the specular colours are grey, the rest black.
                    assert!(
                        covered.iter().all(|p| p[0] == p[1] && p[1] == p[2]),
                        "{test}: a coloured pixel"
                    );
                } else {
                    if brightest != 0 {
                        save(&test, "actual.png", SIDE, SIDE, &image.pixels);
                    }
                    assert_eq!(
                        brightest, 0,
                        "{test}: single colour, T = 0 hides everything"
                    );
                }
            }
        }
    });
}

#[test]
fn untextured_objects_draw_the_same_next_to_a_textured_one() {
    // A lit sphere alone, then with a textured plane beside it (drawn
    // first, so the pipeline and texture bindings switch before the
    // sphere): the sphere's pixels are bit-identical (tolerance 0). Both
    // images are this renderer's; the untextured shaders are the ones of
    // before textures (the report compares them with that build).
    let material = Material {
        specular: Vec3::splat(0.6),
        shininess: 30.0,
        ..Material::default()
    };
    let alone = sphere_scene(material, true);
    let mut both = alone.clone();
    both.objects[0].transform =
        Mat4::from_translation(Vec3::new(0.6, 0.0, 0.0)) * Mat4::from_scale(Vec3::splat(0.5));
    let mut alone = alone;
    alone.objects[0].transform = both.objects[0].transform;
    let mut plane_object = Object::new(plane(0, Vec2::ZERO, Vec2::ONE, None), emissive(Vec3::ONE));
    plane_object.transform =
        Mat4::from_translation(Vec3::new(-0.8, 0.0, 0.0)) * Mat4::from_scale(Vec3::splat(0.4));
    plane_object.textures.base_colour =
        Some(texture(&Arc::new(pattern_4x4()), nearest(Wrap::Repeat)));
    both.objects.insert(0, plane_object);
    with_renderer(|r| {
        for model in ShadingModel::EVERY {
            let expected = draw(r, &alone, model, false);
            let actual = draw(r, &both, model, false);
            // Only where the sphere is (the plane lies elsewhere).
            let mut masked = actual.clone();
            for (m, e) in masked
                .pixels
                .chunks_exact_mut(4)
                .zip(expected.pixels.chunks_exact(4))
            {
                if e[3] == 0 {
                    m.copy_from_slice(e);
                }
            }
            assert_image(
                &format!("untextured_unchanged_{model}"),
                &masked,
                &expected.pixels,
                0,
            );
            assert!(
                actual.pixels != expected.pixels,
                "{model}: the textured plane is drawn too"
            );
        }
    });
}

/// Renders a textured plane in every model and writes the images under
/// target/test-output/textured_planes/ for a person to look at.
#[test]
fn textured_sphere_images_for_looking_at() {
    let image = Arc::new(pattern_4x4());
    let mut mesh = MeshSpec::UvSphere {
        slices: 24,
        stacks: 12,
    }
    .build()
    .expect("sphere");
    // Longitude and latitude from the position: u around, v down.
    mesh.texcoords[0] = mesh
        .positions
        .iter()
        .map(|p| {
            Vec2::new(
                0.5 + p.z.atan2(p.x) / std::f32::consts::TAU,
                0.5 - p.y.asin() / std::f32::consts::PI,
            )
        })
        .collect();
    let material = Material {
        specular: Vec3::splat(0.7),
        shininess: 40.0,
        ..Material::default()
    };
    let mut scene = sphere_scene(material, true);
    scene.objects[0].mesh = Arc::new(mesh);
    scene.objects[0].textures.base_colour = Some(Texture {
        sampler: nearest(Wrap::Repeat),
        ..texture(&image, nearest(Wrap::Repeat))
    });
    with_renderer(|r| {
        for model in ShadingModel::EVERY {
            let (image, _) = r
                .render(&scene, &settings(model, 256, false))
                .expect("render");
            save(
                "textured_sphere",
                &format!("{model}.png"),
                256,
                256,
                &image.pixels,
            );
            assert!(image.pixels.chunks_exact(4).any(|p| p[3] != 0));
        }
        // With an overlay, multisampling and sRGB at once (the validation
        // layer checks the textured and overlay pipelines share a frame).
        let combined = RenderSettings {
            samples: 4,
            srgb: true,
            overlay: shadelab::gpu::Overlay {
                wireframe: true,
                ..shadelab::gpu::Overlay::NONE
            },
            ..settings(ShadingModel::Phong, 256, true)
        };
        let (image, _) = r.render(&scene, &combined).expect("render");
        save(
            "textured_sphere",
            "phong-srgb-msaa-wireframe.png",
            256,
            256,
            &image.pixels,
        );
    });
}

/// A checkerboard floor running into the distance, with and without
/// mipmaps, written under target/test-output/checkerboard_floor/ to look
/// at: without them the far rows alias into moire, with them they fade to
/// grey.
#[test]
fn checkerboard_floor_images_for_looking_at() {
    let image = Arc::new(checkerboard());
    let mut scene = plane_scene(
        plane(0, Vec2::ZERO, Vec2::splat(8.0), None),
        emissive(Vec3::ONE),
        ObjectTextures::default(),
    );
    scene.camera = Camera {
        eye: Vec3::new(0.0, 0.25, 1.2),
        target: Vec3::new(0.0, 0.0, -1.0),
        ..Camera::default()
    };
    scene.objects[0].transform =
        Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2) * Mat4::from_scale(Vec3::splat(4.0));
    with_renderer(|r| {
        for (name, mipmap) in [("mipmapped", Some(Filter::Linear)), ("plain", None)] {
            scene.objects[0].textures.base_colour = Some(texture(
                &image,
                Sampler {
                    mipmap,
                    ..Sampler::default()
                },
            ));
            let (out, _) = r
                .render(&scene, &settings(ShadingModel::Gouraud, 256, false))
                .expect("render");
            save(
                "checkerboard_floor",
                &format!("{name}.png"),
                256,
                256,
                &out.pixels,
            );
            assert!(out.pixels.chunks_exact(4).any(|p| p[3] != 0));
        }
    });
}

/// Upload time of a 2048x2048 RGBA texture with and without mipmaps
/// (`cargo test --release --test gpu_textures -- --ignored --nocapture`).
/// Each upload is timed on a fresh image (a new `Arc`), median of five:
/// `Timings::texture_upload`, from the staging copy's allocation to the
/// end of the submission that copies it and makes the mipmaps.
#[test]
#[ignore = "a measurement, not a check"]
fn texture_upload_time_2048() {
    let rgba8: Vec<u8> = (0..2048u32 * 2048)
        .flat_map(|i| {
            [
                (i % 251) as u8,
                (i / 2048 % 241) as u8,
                (i % 7 * 30) as u8,
                255,
            ]
        })
        .collect();
    // Without the validation layer: its bookkeeping is not the upload's.
    let options = shadelab::gpu::ContextOptions {
        validation: false,
        ..Default::default()
    };
    common::with_renderer_options(options, |r| {
        for mipmap in [None, Some(Filter::Linear)] {
            let mut times = Vec::new();
            for _ in 0..5 {
                let image = Arc::new(TextureImage {
                    name: "big".into(),
                    width: 2048,
                    height: 2048,
                    rgba8: rgba8.clone(),
                });
                let mut scene = plane_scene(
                    plane(0, Vec2::ZERO, Vec2::ONE, None),
                    emissive(Vec3::ONE),
                    ObjectTextures::default(),
                );
                scene.objects[0].textures.base_colour = Some(texture(
                    &image,
                    Sampler {
                        mipmap,
                        ..Sampler::default()
                    },
                ));
                let (_, timings) = r
                    .render(&scene, &settings(ShadingModel::Phong, 64, false))
                    .expect("render");
                times.push(timings.texture_upload);
            }
            times.sort();
            println!(
                "2048x2048 upload, mipmaps {}: median {:.2} ms (min {:.2}, max {:.2})",
                mipmap.is_some(),
                times[2].as_secs_f64() * 1e3,
                times[0].as_secs_f64() * 1e3,
                times[4].as_secs_f64() * 1e3
            );
        }
    });
}
