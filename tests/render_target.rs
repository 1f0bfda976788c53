//! The offscreen target: sizes, multisampling, sRGB, readback, bad input.

mod common;

use common::{render, save, scene_with, with_renderer};
use glam::{Vec3, Vec4};
use shadelab::gpu::{GpuError, RenderSettings};
use shadelab::reference;
use shadelab::scene::{Light, LightKind, Material, MeshSpec, Scene};
use shadelab::shading::ShadingModel;

fn sphere() -> Scene {
    let light = Light::white(LightKind::Directional {
        direction: Vec3::new(0.3, 0.6, 1.0),
    });
    scene_with(
        MeshSpec::UvSphere {
            slices: 32,
            stacks: 16,
        },
        Material::plastic(Vec3::new(0.9, 0.5, 0.1), 30.0),
        vec![light],
    )
}

fn settings(width: u32, height: u32, samples: u32) -> RenderSettings {
    RenderSettings {
        width,
        height,
        samples,
        srgb: false,
        shading: ShadingModel::Phong,
        overlay: Default::default(),
    }
}

#[test]
fn sizes_of_zero_or_beyond_the_device_limit_are_refused() {
    with_renderer(|r| {
        let scene = sphere();
        for (w, h) in [(0, 64), (64, 0), (0, 0), (u32::MAX, 1)] {
            match r.render(&scene, &settings(w, h, 1)) {
                Err(GpuError::InvalidSize { width, height, max }) => {
                    assert_eq!((width, height), (w, h));
                    assert!(
                        max >= 4096,
                        "lavapipe and every GPU allow at least 4096, got {max}"
                    );
                }
                other => panic!("{w}x{h}: expected InvalidSize, got {:?}", other.map(|_| ())),
            }
        }
        let max = match r.render(&scene, &settings(1_000_000, 1, 1)) {
            Err(GpuError::InvalidSize { max, .. }) => max,
            other => panic!("expected InvalidSize, got {:?}", other.map(|_| ())),
        };
        let message = r
            .render(&scene, &settings(max + 1, 8, 1))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            message.contains(&format!("between 1 and {max}")),
            "{message}"
        );
        // The limit itself is accepted (a thin strip keeps it cheap).
        let (image, _) = r
            .render(&scene, &settings(max, 1, 1))
            .expect("a max-width strip renders");
        assert_eq!(image.pixels.len(), max as usize * 4);
    });
}

#[test]
fn tiny_and_thin_images_read_back_correctly() {
    let scene = sphere();
    with_renderer(|r| {
        for (w, h) in [(1, 1), (1, 37), (37, 1), (3, 5)] {
            let gpu = render(r, &scene, w, h, ShadingModel::Phong);
            let cpu = reference::render(&scene, w, h, ShadingModel::Phong).to_rgba8();
            assert_eq!(gpu.pixels.len(), (w * h * 4) as usize);
            for i in 0..(w * h) as usize {
                let d = common::max_channel_diff(&gpu.pixels, &cpu, i);
                assert!(d <= 2, "{w}x{h}: pixel {i} differs by {d}");
            }
        }
    });
}

#[test]
fn unsupported_sample_counts_name_the_supported_ones() {
    with_renderer(|r| {
        let scene = sphere();
        let mut supported = vec![];
        for samples in [1, 2, 3, 4, 8, 0] {
            match r.render(&scene, &settings(32, 32, samples)) {
                Ok(_) => supported.push(samples),
                Err(GpuError::Unsupported(message)) => {
                    assert!(
                        message.contains("samples per pixel") && message.contains("supports 1"),
                        "{message}"
                    )
                }
                Err(e) => panic!("{samples} samples: unexpected error {e}"),
            }
        }
        assert!(
            supported.contains(&1) && !supported.contains(&3) && !supported.contains(&0),
            "{supported:?}"
        );
    });
}

/// Multisampling blends the silhouette and leaves the interior alone
/// (without sample shading the fragment shader runs once per pixel).
#[test]
fn multisampling_smooths_edges_and_keeps_the_interior() {
    let scene = sphere();
    let (single, multi) = with_renderer(|r| {
        let single = render(r, &scene, 128, 128, ShadingModel::Phong);
        let multi = r
            .render(&scene, &settings(128, 128, 4))
            .expect("4 samples: lavapipe and GPUs have it")
            .0;
        (single, multi)
    });
    save("msaa", "single.png", 128, 128, &single.pixels);
    save("msaa", "multi.png", 128, 128, &multi.pixels);
    let cpu = reference::render(&scene, 128, 128, ShadingModel::Phong);
    let mut partial = 0;
    for i in 0..128 * 128 {
        let interior = cpu.coverage[i].is_some() && cpu.edge_distance[i] > 1.5;
        let alpha = multi.pixels[i * 4 + 3];
        if interior {
            let d = common::max_channel_diff(&single.pixels, &multi.pixels, i);
            assert!(d <= 1, "interior pixel {i} changed by {d} under MSAA");
        }
        if alpha > 0 && alpha < 255 {
            partial += 1;
        }
    }
    // The silhouette of a sphere of radius ~40 px has ~250 edge pixels.
    assert!(
        partial > 100,
        "only {partial} partially covered pixels along the silhouette"
    );
}

/// `--srgb` stores the sRGB encoding of the same linear values.
#[test]
fn srgb_target_encodes_the_linear_result() {
    let scene = sphere();
    let srgb = with_renderer(|r| {
        r.render(
            &scene,
            &RenderSettings {
                srgb: true,
                ..settings(64, 64, 1)
            },
        )
        .expect("srgb")
        .0
    });
    let cpu = reference::render(&scene, 64, 64, ShadingModel::Phong);
    let encode = |v: f64| {
        let s = if v <= 0.003_130_8 {
            v * 12.92
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        (s.clamp(0.0, 1.0) * 255.0).round() as i32
    };
    let mut brighter = 0;
    for i in 0..64 * 64 {
        if cpu.coverage[i].is_none() || cpu.edge_distance[i] < 0.05 {
            continue;
        }
        let c = cpu.colour[i];
        for (channel, v) in [c.x, c.y, c.z].into_iter().enumerate() {
            let got = i32::from(srgb.pixels[i * 4 + channel]);
            assert!(
                (got - encode(v)).abs() <= 2,
                "pixel {i} channel {channel}: {got} vs {}",
                encode(v)
            );
            brighter += usize::from(got > (v * 255.0).round() as i32 + 5);
        }
    }
    assert!(brighter > 1000, "sRGB encoding brightens mid-tones");
}

#[test]
fn a_scene_without_objects_is_the_background() {
    let mut scene = sphere();
    scene.objects.clear();
    scene.background = Vec4::new(0.2, 0.4, 0.6, 1.0);
    let image = with_renderer(|r| render(r, &scene, 17, 9, ShadingModel::Gouraud));
    assert!(image
        .pixels
        .chunks_exact(4)
        .all(|p| p == [51, 102, 153, 255]));
}

#[test]
fn non_finite_scenes_are_refused_before_drawing() {
    with_renderer(|r| {
        let mut scene = sphere();
        scene.camera.eye.x = f32::NAN;
        let e = r
            .render(&scene, &settings(8, 8, 1))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("camera"), "{e}");
        let mut scene = sphere();
        std::sync::Arc::make_mut(&mut scene.objects[0].mesh).positions[3].y = f32::INFINITY;
        let e = r
            .render(&scene, &settings(8, 8, 1))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("mesh"), "{e}");
        let mut scene = sphere();
        scene.objects[0].material.shininess = f32::NAN;
        assert!(r.render(&scene, &settings(8, 8, 1)).is_err());
        let mut scene = sphere();
        scene.lights = vec![
            Light::white(LightKind::Point {
                position: Vec3::ZERO
            });
            17
        ];
        let e = r
            .render(&scene, &settings(8, 8, 1))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("at most 16"), "{e}");
    });
}
