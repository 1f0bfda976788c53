//! The teaching overlays on pixels, under the validation layer: in a tiny
//! scene of two squares (a small one in front of a big one), the wireframe
//! lies where the triangles' edges project, nowhere else, and not through
//! the front square; vertex dots sit on the projected vertices; every pixel
//! away from them is the plain render's.

use glam::{Mat4, Vec3, Vec4};
use shadelab::gpu::{Overlay, RenderSettings, RenderedImage, Renderer};
use shadelab::scene::{Mesh, Object, Scene};
use shadelab::shading::ShadingModel;

mod common;

const SIZE: u32 = 96;
/// The big square behind, centred.
const BACK: (f32, (f32, f32, f32)) = (0.8, (0.0, 0.0, 0.0));
/// The small one in front, off centre so that the back square's diagonal
/// crosses it without lining up with its own edges.
const FRONT: (f32, (f32, f32, f32)) = (0.3, (0.1, -0.2, 0.5));

/// A square of half-side `half` around (x, y, z), facing +Z: two triangles
/// with the diagonal from the lower left to the upper right corner.
fn square(half: f32, (x, y, z): (f32, f32, f32)) -> Mesh {
    Mesh {
        positions: vec![
            Vec3::new(x - half, y - half, z),
            Vec3::new(x + half, y - half, z),
            Vec3::new(x + half, y + half, z),
            Vec3::new(x - half, y + half, z),
        ],
        normals: vec![Vec3::Z; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        colours: Vec::new(),
        texcoords: Default::default(),
    }
}

fn scene() -> Scene {
    let mut scene = Scene::default_scene();
    let material = scene.objects[0].material;
    scene.objects = vec![
        Object::new(square(BACK.0, BACK.1), material),
        Object::new(square(FRONT.0, FRONT.1), material),
    ];
    scene.background = Vec4::new(0.0, 0.0, 0.0, 1.0);
    scene
}

/// Pixel coordinates (x right, y down, pixel centres at +0.5) of a point.
fn project(scene: &Scene, p: Vec3) -> (f32, f32) {
    let clip: Mat4 = scene.camera.projection(1.0) * scene.camera.view();
    let c = clip * p.extend(1.0);
    let ndc = c.truncate() / c.w;
    (
        (ndc.x + 1.0) * 0.5 * SIZE as f32,
        (ndc.y + 1.0) * 0.5 * SIZE as f32,
    )
}

/// A line segment between two pixel positions.
type Segment = ((f32, f32), (f32, f32));

/// Distance from (x, y) to the segment a-b.
fn distance(p: (f32, f32), a: (f32, f32), b: (f32, f32)) -> f32 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let length2 = dx * dx + dy * dy;
    let t = if length2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
    ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt()
}

/// The projected edges of a square: four sides and the diagonal.
fn edges(scene: &Scene, (half, at): (f32, (f32, f32, f32))) -> Vec<Segment> {
    let v: Vec<(f32, f32)> = square(half, at)
        .positions
        .iter()
        .map(|&p| project(scene, p))
        .collect();
    vec![
        (v[0], v[1]),
        (v[1], v[2]),
        (v[2], v[3]),
        (v[3], v[0]),
        (v[0], v[2]),
    ]
}

fn render(renderer: &mut Renderer, model: ShadingModel, overlay: Overlay) -> RenderedImage {
    let settings = RenderSettings {
        width: SIZE,
        height: SIZE,
        shading: model,
        overlay,
        ..RenderSettings::default()
    };
    renderer.render(scene(), &settings).expect("render").0
}

fn save_on_failure(test: &str, plain: &RenderedImage, overlaid: &RenderedImage) {
    common::save(test, "plain.png", SIZE, SIZE, &plain.pixels);
    common::save(test, "overlay.png", SIZE, SIZE, &overlaid.pixels);
    common::save(
        test,
        "diff.png",
        SIZE,
        SIZE,
        &common::diff_image(&plain.pixels, &overlaid.pixels),
    );
}

#[test]
fn wireframe_lies_on_the_visible_projected_edges_and_nowhere_else() {
    let scene = scene();
    let back = edges(&scene, BACK);
    let front = edges(&scene, FRONT);
    let front_corners: Vec<(f32, f32)> = square(FRONT.0, FRONT.1)
        .positions
        .iter()
        .map(|&p| project(&scene, p))
        .collect();
    // Inside the front square's projection, by more than `margin` pixels.
    let inside_front = |p: (f32, f32), margin: f32| {
        p.0 > front_corners[0].0 + margin
            && p.0 < front_corners[1].0 - margin
            && p.1 < front_corners[0].1 - margin
            && p.1 > front_corners[2].1 + margin
    };
    let wire = Overlay::WIREFRAME_COLOUR;
    common::with_renderer(|renderer| {
        for model in [ShadingModel::Flat, ShadingModel::Phong] {
            let plain = render(renderer, model, Overlay::NONE);
            let overlaid = render(
                renderer,
                model,
                Overlay {
                    wireframe: true,
                    vertices: false,
                },
            );
            let test = format!("overlays-wireframe-{model}");
            let mut problems = Vec::new();
            // Visible edges: every point along them has a line pixel within
            // one pixel (the back diagonal only outside the front square).
            for &(a, b) in back.iter().chain(&front) {
                for i in 1..20 {
                    let t = i as f32 / 20.0;
                    let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                    let behind_front = back.contains(&(a, b)) && inside_front(p, -1.5);
                    if behind_front {
                        continue;
                    }
                    let (cx, cy) = (p.0.floor() as i32, p.1.floor() as i32);
                    let found = (-1..=1).any(|dy| {
                        (-1..=1).any(|dx| {
                            let (x, y) = (cx + dx, cy + dy);
                            (0..SIZE as i32).contains(&x)
                                && (0..SIZE as i32).contains(&y)
                                && overlaid.pixel(x as u32, y as u32) == wire
                        })
                    });
                    if !found {
                        problems.push(format!("no line near ({:.1}, {:.1})", p.0, p.1));
                    }
                }
            }
            for y in 0..SIZE {
                for x in 0..SIZE {
                    let p = (x as f32 + 0.5, y as f32 + 0.5);
                    let near = |list: &[Segment], d: f32| {
                        list.iter().any(|&(a, b)| distance(p, a, b) <= d)
                    };
                    let changed = overlaid.pixel(x, y) != plain.pixel(x, y);
                    // Within 1.5 pixels of a visible edge a line may be drawn;
                    // elsewhere the image is the plain render's.
                    let visible_back = near(&back, 1.5) && !inside_front(p, 1.5);
                    let allowed = near(&front, 1.5) || visible_back;
                    if changed && !allowed {
                        problems.push(format!(
                            "pixel ({x}, {y}) changed away from every visible edge"
                        ));
                    }
                    if changed && overlaid.pixel(x, y) != wire {
                        problems.push(format!(
                            "pixel ({x}, {y}) changed to {:?}, not the wireframe colour",
                            overlaid.pixel(x, y)
                        ));
                    }
                }
            }
            if !problems.is_empty() {
                save_on_failure(&test, &plain, &overlaid);
                panic!(
                    "{model}: {} problems (images in target/test-output/{test}/), first: {:?}",
                    problems.len(),
                    &problems[..problems.len().min(8)]
                );
            }
        }
    });
}

#[test]
fn vertex_dots_sit_on_the_projected_vertices() {
    let scene = scene();
    let dot = Overlay::VERTEX_COLOUR;
    let radius = Overlay::point_size(SIZE, SIZE) / 2.0;
    let vertices: Vec<(f32, f32)> = square(BACK.0, BACK.1)
        .positions
        .iter()
        .chain(&square(FRONT.0, FRONT.1).positions)
        .map(|&p| project(&scene, p))
        .collect();
    common::with_renderer(|renderer| {
        for model in [ShadingModel::Gouraud, ShadingModel::Flat] {
            let plain = render(renderer, model, Overlay::NONE);
            let overlaid = render(
                renderer,
                model,
                Overlay {
                    wireframe: false,
                    vertices: true,
                },
            );
            let test = format!("overlays-vertices-{model}");
            let mut problems = Vec::new();
            for &(vx, vy) in &vertices {
                let (x, y) = (vx.floor() as u32, vy.floor() as u32);
                if overlaid.pixel(x, y) != dot {
                    problems.push(format!("no dot at vertex ({vx:.1}, {vy:.1})"));
                }
            }
            for y in 0..SIZE {
                for x in 0..SIZE {
                    let p = (x as f32 + 0.5, y as f32 + 0.5);
                    let near = vertices.iter().any(|&v| distance(p, v, v) <= radius + 1.0);
                    let changed = overlaid.pixel(x, y) != plain.pixel(x, y);
                    if changed && (!near || overlaid.pixel(x, y) != dot) {
                        problems.push(format!("pixel ({x}, {y}) changed away from the vertices"));
                    }
                }
            }
            if !problems.is_empty() {
                save_on_failure(&test, &plain, &overlaid);
                panic!(
                    "{model}: {} problems (images in target/test-output/{test}/), first: {:?}",
                    problems.len(),
                    &problems[..problems.len().min(8)]
                );
            }
        }
    });
}

#[test]
fn overlays_render_multisampled_and_leave_the_plain_frames_of_a_batch_alone() {
    common::with_renderer(|renderer| {
        let both = Overlay {
            wireframe: true,
            vertices: true,
        };
        let base = RenderSettings {
            width: SIZE,
            height: SIZE,
            shading: ShadingModel::Gouraud,
            ..RenderSettings::default()
        };
        let frames = [
            RenderSettings { ..base },
            RenderSettings {
                overlay: both,
                ..base
            },
            RenderSettings {
                overlay: both,
                samples: 4,
                ..base
            },
            RenderSettings { ..base },
        ];
        let scene = scene();
        let mut images = Vec::new();
        renderer
            .render_many(frames.iter().map(|s| (&scene, *s)), |_, image, _| {
                images.push(image);
                Ok::<(), shadelab::gpu::GpuError>(())
            })
            .expect("batch");
        assert_eq!(images[0], images[3], "a plain frame after overlaid ones");
        assert_ne!(images[0], images[1], "the overlay changed nothing");
        // Resolved samples blend the lines into the surface: count the
        // pixels that turned clearly cyan on the red squares.
        let wire_pixels = |image: &RenderedImage| {
            image
                .pixels
                .chunks_exact(4)
                .filter(|p| p[1] > 120 && p[2] > 120 && p[1] > p[0])
                .count()
        };
        assert_eq!(wire_pixels(&images[0]), 0, "cyan pixels without an overlay");
        assert!(
            wire_pixels(&images[2]) > SIZE as usize,
            "the multisampled overlay has few wireframe pixels"
        );
    });
}
