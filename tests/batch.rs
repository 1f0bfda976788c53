//! Batches with frames in flight: the validation layer's synchronisation
//! validation sees no hazard, and every frame of a batch is byte-identical
//! to the same frame rendered alone.

mod common;

use std::sync::Arc;

use glam::Vec3;
use shadelab::animation::{orbit_light, turntable};
use shadelab::gpu::{
    ContextOptions, GpuError, RenderSettings, RenderedImage, Renderer, FRAMES_IN_FLIGHT,
};
use shadelab::scene::primitives::MeshSpec;
use shadelab::scene::{Mesh, Scene};
use shadelab::shading::ShadingModel;

/// Runs `f` on a renderer with synchronisation validation on and asserts
/// that the layer said nothing.
fn with_sync_validated_renderer<T>(f: impl FnOnce(&mut Renderer) -> T) -> T {
    common::with_renderer_options(sync_validation(), f)
}

fn sync_validation() -> ContextOptions {
    ContextOptions {
        synchronization_validation: true,
        ..ContextOptions::default()
    }
}

fn settings(width: u32, height: u32, samples: u32, shading: ShadingModel) -> RenderSettings {
    RenderSettings {
        width,
        height,
        samples,
        srgb: false,
        shading,
        overlay: Default::default(),
    }
}

fn sphere(slices: u32, stacks: u32) -> Arc<Mesh> {
    Arc::new(MeshSpec::UvSphere { slices, stacks }.build().unwrap())
}

/// A batch that exercises every path of the frame loop: a turntable on one
/// shared mesh, an orbiting light, model, size, sample-count and sRGB
/// changes between neighbouring frames (new pipelines and new slot targets
/// while the other slot is in flight), two-sided lighting, and more
/// distinct meshes than the geometry cache keeps (evictions mid-batch).
fn mixed_batch() -> Vec<(Scene, RenderSettings)> {
    let base = Scene::default_scene();
    let mut frames = Vec::new();
    for (i, scene) in turntable(&base, 4).unwrap().enumerate() {
        let model = [ShadingModel::Gouraud, ShadingModel::Phong][i % 2];
        frames.push((scene, settings(48, 40, 1, model)));
    }
    for (i, scene) in orbit_light(&base, 3).unwrap().enumerate() {
        let model = [ShadingModel::Flat, ShadingModel::Interpolation][i % 2];
        frames.push((scene, settings(40, 48, 4, model)));
    }
    let mut two_sided = base.clone();
    two_sided.options.two_sided = true;
    two_sided.objects[0].mesh = Arc::new(MeshSpec::DEFAULT_TORUS.build().unwrap());
    for model in ShadingModel::ALL {
        frames.push((two_sided.clone(), settings(32, 32, 1, model)));
    }
    for n in 0..10 {
        let mut scene = base.clone();
        scene.objects[0].mesh = sphere(6 + n, 4 + n);
        scene.camera.eye += Vec3::new(0.1 * n as f32, 0.0, 0.0);
        let mut s = settings(36, 36, 1, ShadingModel::ALL[n as usize % 4]);
        s.srgb = n % 3 == 0;
        frames.push((scene, s));
    }
    frames
}

/// Renders `frames` as one batch on a renderer made with `options`.
fn render_batch(options: ContextOptions, frames: &[(Scene, RenderSettings)]) -> Vec<RenderedImage> {
    common::with_renderer_options(options, |renderer| {
        let mut images = Vec::new();
        renderer
            .render_many(
                frames.iter().map(|(scene, s)| (scene, *s)),
                |index, image, _| {
                    assert_eq!(index, images.len(), "frames arrive in order");
                    images.push(image);
                    Ok::<(), GpuError>(())
                },
            )
            .expect("batch renders");
        images
    })
}

#[test]
fn a_batch_is_hazard_free_and_equals_frames_rendered_one_by_one() {
    let frames = mixed_batch();
    assert!(frames.len() > 4 * FRAMES_IN_FLIGHT);
    let batched = render_batch(sync_validation(), &frames);
    assert_eq!(batched.len(), frames.len());
    // Alone: a fresh renderer per frame, so nothing is shared or reused.
    for (i, ((scene, s), batch_image)) in frames.iter().zip(&batched).enumerate() {
        let alone = common::with_renderer(|r| r.render(scene, s).expect("render").0);
        if alone != *batch_image {
            let a = common::save(
                "batch",
                &format!("{i}-batch"),
                s.width,
                s.height,
                &batch_image.pixels,
            );
            common::save(
                "batch",
                &format!("{i}-alone"),
                s.width,
                s.height,
                &alone.pixels,
            );
            panic!(
                "frame {i} ({:?}) differs from its render alone; see {}",
                s.shading,
                a.display()
            );
        }
        assert!(
            alone
                .pixels
                .chunks_exact(4)
                .any(|p| p[..3] != alone.pixels[..3]),
            "frame {i} is a flat colour: nothing was drawn"
        );
    }
}

#[test]
fn uploads_through_a_staging_buffer_are_hazard_free_and_give_the_same_frames() {
    // Lavapipe's memory is host-visible, so geometry is normally written in
    // place; this forces the staging copy a discrete GPU uses.
    let frames = mixed_batch();
    let staged = render_batch(
        ContextOptions {
            synchronization_validation: true,
            staging_uploads: true,
            ..ContextOptions::default()
        },
        &frames,
    );
    let direct = render_batch(
        ContextOptions {
            validation: true,
            ..ContextOptions::default()
        },
        &frames,
    );
    assert!(
        staged == direct,
        "staged and in-place uploads render differently"
    );
}

#[test]
fn an_error_in_the_callback_stops_the_batch_and_the_renderer_stays_usable() {
    let frames = mixed_batch();
    with_sync_validated_renderer(|renderer| {
        let mut seen = 0;
        let result = renderer.render_many(
            frames.iter().map(|(scene, s)| (scene, *s)),
            |index, _, _| {
                seen += 1;
                if index == 2 {
                    return Err(GpuError::Unsupported("stop here".into()));
                }
                Ok(())
            },
        );
        assert!(matches!(result, Err(GpuError::Unsupported(m)) if m == "stop here"));
        assert_eq!(seen, 3, "no frame is handed on after the error");
        // The frames still in flight were waited for and dropped: the next
        // batch starts clean and renders what a fresh renderer does.
        let (scene, s) = &frames[5];
        let again = renderer.render(scene, s).expect("render after an error").0;
        let alone = common::with_renderer(|r| r.render(scene, s).expect("render").0);
        assert_eq!(again, alone);
    });
}

#[test]
fn a_scene_given_by_value_is_freed_before_the_renderer_returns() {
    let mut scene = Scene::default_scene();
    let mesh = sphere(40, 20);
    let weak = Arc::downgrade(&mesh);
    scene.objects[0].mesh = mesh;
    common::with_renderer(|renderer| {
        renderer
            .render(scene, &settings(32, 32, 1, ShadingModel::Phong))
            .expect("render");
        assert!(
            weak.upgrade().is_none(),
            "the renderer keeps no strong reference to an uploaded mesh"
        );
        // A new mesh (possibly at the old address) is uploaded afresh, not
        // mistaken for the freed one.
        let other = Scene::default_scene();
        let fresh = renderer
            .render(&other, &settings(32, 32, 1, ShadingModel::Phong))
            .expect("render")
            .0;
        let alone = common::with_renderer(|r| {
            r.render(&other, &settings(32, 32, 1, ShadingModel::Phong))
                .expect("render")
                .0
        });
        assert_eq!(fresh, alone);
    });
}

#[test]
fn cli_batches_run_clean_under_synchronisation_validation() {
    use common::command::{scratch, text};
    let dir = scratch("batch", "cli_sync_validation");
    for args in [
        &["render", "--turntable", "5", "-s", "40x40", "-o", "t.png"][..],
        &[
            "compare",
            "--orbit-light",
            "4",
            "-s",
            "40x40",
            "--animate",
            "o.png",
            "--out-dir",
            "c",
        ][..],
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .args(args)
            .current_dir(&dir)
            .env("SHADELAB_SYNC_VALIDATION", "1")
            .env("SHADELAB_CACHE_DIR", "")
            .env_remove("SHADELAB_DEVICE")
            .output()
            .expect("the shadelab binary runs");
        // Exit 3 would mean the layer reported something.
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}\nstderr: {}",
            text(&out.stderr)
        );
    }
    assert!(dir.join("t-004.png").is_file() && dir.join("o.png").is_file());
}

/// Renderers made and dropped on several threads at once, as the tests and
/// an embedding program do. The Vulkan loader changes its process-wide lists
/// of instances and devices without a lock, so unserialised context creation
/// and destruction crashed (SIGSEGV in `vkGetDeviceProcAddr` while another
/// thread enumerated devices) on Debian 13's loader: without the lock, this
/// test crashed in 5 runs of 10 under gdb (which widens the window; rarely
/// without it), the batch tests above in 13 of 30. shadelab holds one lock
/// around those calls. The last round renders, so a device that came up broken
/// would show as a wrong frame.
#[test]
fn renderers_made_and_dropped_on_many_threads_at_once_all_render() {
    const THREADS: usize = 4;
    const ROUNDS: usize = 10;
    let scene = Scene::default_scene();
    let s = settings(16, 16, 1, ShadingModel::Gouraud);
    let expected = common::with_renderer(|r| r.render(&scene, &s).expect("render").0);
    let start = std::sync::Barrier::new(THREADS);
    std::thread::scope(|threads| {
        for thread in 0..THREADS {
            let (scene, s, expected, start) = (&scene, &s, &expected, &start);
            threads.spawn(move || {
                // Both kinds of instance the batch tests make at once.
                let options = if thread % 2 == 0 {
                    sync_validation()
                } else {
                    ContextOptions {
                        validation: true,
                        ..ContextOptions::default()
                    }
                };
                start.wait();
                for _ in 1..ROUNDS {
                    common::with_renderer_options(options.clone(), |_| ());
                }
                let image = common::with_renderer_options(options, |r| {
                    r.render(scene, s).expect("render").0
                });
                assert_eq!(
                    &image, expected,
                    "a renderer made beside others draws the same frame"
                );
            });
        }
    });
}
