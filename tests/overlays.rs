//! The teaching overlays on pixels, under the validation layer: in a tiny
//! scene of two squares (a small one in front of a big one), the wireframe
//! lies where the triangles' edges project, nowhere else, and not through
//! the front square; vertex dots sit on the projected vertices; every pixel
//! away from them is the plain render's. Normal lines end where the
//! CPU-projected normals end, lights are drawn where they project and a
//! spot's cone opens at its cutoff; bad overlay names fail cleanly.

use glam::{Mat3, Mat4, Vec3, Vec4};
use shadelab::gpu::{Overlay, RenderSettings, RenderedImage, Renderer};
use shadelab::scene::{Light, LightKind, Mesh, Object, Scene};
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
                    ..Overlay::NONE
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
                    vertices: true,
                    ..Overlay::NONE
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
        // Every overlay at once: the plain frames must not notice.
        let both = Overlay {
            wireframe: true,
            vertices: true,
            normals: true,
            lights: true,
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

/// Whether a pixel of `colour` lies within one pixel of (x, y).
fn colour_near(image: &RenderedImage, p: (f32, f32), colour: [u8; 4]) -> bool {
    let (cx, cy) = (p.0.floor() as i32, p.1.floor() as i32);
    (-1..=1).any(|dy| {
        (-1..=1).any(|dx| {
            let (x, y) = (cx + dx, cy + dy);
            (0..SIZE as i32).contains(&x)
                && (0..SIZE as i32).contains(&y)
                && image.pixel(x as u32, y as u32) == colour
        })
    })
}

/// A square of half-side `HALF` in z = 0 whose vertex normals lean out
/// from its centre (as a dome's would), so that every normal line shows
/// on screen with its own direction.
const HALF: f32 = 0.6;
fn dome_square() -> Mesh {
    let mut mesh = square(HALF, (0.0, 0.0, 0.0));
    mesh.normals = mesh
        .positions
        .iter()
        .map(|p| (0.6 * p.normalize() + Vec3::Z).normalize())
        .collect();
    mesh
}

/// The lines the normals overlay should draw for `mesh` under `transform`
/// in `model`, as world-space (foot, tip) pairs: from each vertex along its
/// normal for Gouraud, from each triangle's centroid along its face normal
/// for flat. The length is `Overlay::NORMAL_LENGTH` of the square's
/// bounding radius (half its diagonal), scaled with the object by the cube
/// root of its volume scale, and the direction is the normal through the
/// inverse transpose, which is the one the lighting uses.
fn expected_normals(mesh: &Mesh, transform: Mat4, model: ShadingModel) -> Vec<(Vec3, Vec3)> {
    let radius = HALF * 2f32.sqrt();
    let linear = Mat3::from_mat4(transform);
    let length = Overlay::NORMAL_LENGTH * radius * linear.determinant().abs().cbrt();
    let normal_matrix = linear.inverse().transpose();
    let line = |foot: Vec3, normal: Vec3| {
        let foot = transform.transform_point3(foot);
        (foot, foot + length * (normal_matrix * normal).normalize())
    };
    match model {
        ShadingModel::Flat | ShadingModel::Interpolation => mesh
            .indices
            .chunks_exact(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|i| mesh.positions[t[i] as usize]);
                line((a + b + c) / 3.0, (b - a).cross(c - a).normalize())
            })
            .collect(),
        _ => mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(&p, &n)| line(p, n))
            .collect(),
    }
}

#[test]
fn normal_lines_end_where_the_projected_normals_end() {
    let tilt = Mat4::from_rotation_y(0.6) * Mat4::from_rotation_x(-0.35);
    let transforms = [
        ("uniform", Mat4::from_scale(Vec3::splat(0.9)) * tilt),
        // Stretched along the world's x after the tilt (so across the
        // square's normal, not along it): the lines follow the inverse
        // transpose, so the face normals stay perpendicular to the
        // stretched square rather than leaning with the stretch.
        (
            "stretched",
            Mat4::from_scale(Vec3::new(1.5, 0.7, 1.0)) * tilt,
        ),
    ];
    let green = Overlay::NORMAL_COLOUR;
    common::with_renderer(|renderer| {
        for (name, transform) in transforms {
            let mesh = dome_square();
            let mut scene = scene();
            let material = scene.objects[0].material;
            let mut object = Object::new(mesh.clone(), material);
            object.transform = transform;
            scene.objects = vec![object];
            for model in [ShadingModel::Gouraud, ShadingModel::Flat] {
                let settings = |overlay| RenderSettings {
                    width: SIZE,
                    height: SIZE,
                    shading: model,
                    overlay,
                    ..RenderSettings::default()
                };
                let plain = renderer
                    .render(&scene, &settings(Overlay::NONE))
                    .expect("render")
                    .0;
                let normals = Overlay {
                    normals: true,
                    ..Overlay::NONE
                };
                let overlaid = renderer
                    .render(&scene, &settings(normals))
                    .expect("render")
                    .0;
                let lines: Vec<Segment> = expected_normals(&mesh, transform, model)
                    .iter()
                    .map(|&(foot, tip)| (project(&scene, foot), project(&scene, tip)))
                    .collect();
                let test = format!("overlays-normals-{name}-{model}");
                let mut problems = Vec::new();
                for &(foot, tip) in &lines {
                    if !colour_near(&overlaid, tip, green) {
                        problems.push(format!("no line end near ({:.1}, {:.1})", tip.0, tip.1));
                    }
                    for i in 3..10 {
                        let t = i as f32 / 10.0;
                        let p = (foot.0 + t * (tip.0 - foot.0), foot.1 + t * (tip.1 - foot.1));
                        if !colour_near(&overlaid, p, green) {
                            problems.push(format!("no line near ({:.1}, {:.1})", p.0, p.1));
                        }
                    }
                }
                for y in 0..SIZE {
                    for x in 0..SIZE {
                        if overlaid.pixel(x, y) == plain.pixel(x, y) {
                            continue;
                        }
                        let p = (x as f32 + 0.5, y as f32 + 0.5);
                        if overlaid.pixel(x, y) != green {
                            problems.push(format!(
                                "pixel ({x}, {y}) changed, not to the normals' colour"
                            ));
                        } else if !lines.iter().any(|&(a, b)| distance(p, a, b) <= 1.5) {
                            problems.push(format!("pixel ({x}, {y}) drawn away from every normal"));
                        }
                    }
                }
                if !problems.is_empty() {
                    save_on_failure(&test, &plain, &overlaid);
                    panic!(
                        "{name} {model}: {} problems (images in target/test-output/{test}/), first: {:?}",
                        problems.len(),
                        &problems[..problems.len().min(8)]
                    );
                }
            }
        }
    });
}

/// The two squares' bounding sphere in world space (the default camera's
/// view only translates, so eye-space directions are world ones): centre
/// of their box, distance to the farthest corner.
fn squares_sphere() -> (Vec3, f32) {
    let corners: Vec<Vec3> = square(BACK.0, BACK.1)
        .positions
        .into_iter()
        .chain(square(FRONT.0, FRONT.1).positions)
        .collect();
    let lo = corners.iter().fold(Vec3::splat(f32::MAX), |a, &p| a.min(p));
    let hi = corners.iter().fold(Vec3::splat(f32::MIN), |a, &p| a.max(p));
    let centre = 0.5 * (lo + hi);
    let radius = corners
        .iter()
        .map(|p| p.distance(centre))
        .fold(0.0, f32::max);
    (centre, radius)
}

#[test]
fn lights_are_drawn_where_they_project_and_spot_cones_open_at_the_cutoff() {
    let magenta = Overlay::LIGHT_COLOUR;
    let lights = Overlay {
        lights: true,
        ..Overlay::NONE
    };
    let point = Vec3::new(-0.5, 0.45, 0.3);
    let apex = Vec3::new(-0.6, -0.5, 0.0);
    let cutoff: f32 = 30.0;
    let direction = Vec3::new(0.7, 0.5, 0.5).normalize();
    let cases = [
        ("point", LightKind::Point { position: point }),
        (
            "spot",
            LightKind::Spot {
                position: apex,
                direction: Vec3::X,
                cutoff_degrees: cutoff,
                exponent: 0.0,
            },
        ),
        ("directional", LightKind::Directional { direction }),
    ];
    common::with_renderer(|renderer| {
        for (name, kind) in cases {
            let mut scene = scene();
            scene.lights = vec![Light::white(kind)];
            let settings = |overlay| RenderSettings {
                width: SIZE,
                height: SIZE,
                shading: ShadingModel::Gouraud,
                overlay,
                ..RenderSettings::default()
            };
            let plain = renderer
                .render(&scene, &settings(Overlay::NONE))
                .expect("render")
                .0;
            let overlaid = renderer
                .render(&scene, &settings(lights))
                .expect("render")
                .0;
            let test = format!("overlays-lights-{name}");
            let mut problems = Vec::new();
            let drawn = |x: u32, y: u32| overlaid.pixel(x, y) == magenta;
            match name {
                "point" => {
                    let at = project(&scene, point);
                    if !colour_near(&overlaid, at, magenta) {
                        problems.push(format!("no marker at ({:.1}, {:.1})", at.0, at.1));
                    }
                    // And the arrow from the scene towards it.
                    let (centre, radius) = squares_sphere();
                    let towards = (point - centre).normalize();
                    for t in [0.6, 0.75, 0.9] {
                        let p = project(&scene, centre + t * radius * towards);
                        if !colour_near(&overlaid, p, magenta) {
                            problems.push(format!("no arrow near ({:.1}, {:.1})", p.0, p.1));
                        }
                    }
                }
                "spot" => {
                    let at = project(&scene, apex);
                    if !colour_near(&overlaid, at, magenta) {
                        problems.push(format!("no marker at ({:.1}, {:.1})", at.0, at.1));
                    }
                    // The axis runs along +x on screen (the cone lies across
                    // the view), so its two outermost lines leave the apex at
                    // +-cutoff. Between 9 and 17 pixels out (past the marker,
                    // short of the rim) every drawn pixel lies inside the
                    // wedge, and both edges are drawn.
                    let (sin, cos) = cutoff.to_radians().sin_cos();
                    let edges = [(cos, sin), (cos, -sin)];
                    for (ex, ey) in edges {
                        for r in [10.0, 12.5, 15.0] {
                            let p = (at.0 + r * ex, at.1 + r * ey);
                            if !colour_near(&overlaid, p, magenta) {
                                problems
                                    .push(format!("no cone edge near ({:.1}, {:.1})", p.0, p.1));
                            }
                        }
                    }
                    for y in 0..SIZE {
                        for x in 0..SIZE {
                            let (dx, dy) = (x as f32 + 0.5 - at.0, y as f32 + 0.5 - at.1);
                            let r = (dx * dx + dy * dy).sqrt();
                            if !(9.0..=17.0).contains(&r) || !drawn(x, y) {
                                continue;
                            }
                            // Distance outside the wedge |angle| <= cutoff.
                            let outside = edges
                                .iter()
                                .map(|&(ex, ey)| {
                                    let along = dx * ex + dy * ey;
                                    let across = (dx * ey - dy * ex).abs();
                                    if along > 0.0 {
                                        across
                                    } else {
                                        r
                                    }
                                })
                                .fold(f32::MAX, f32::min);
                            let angle = dy.atan2(dx).to_degrees().abs();
                            if angle > cutoff && outside > 1.5 {
                                problems.push(format!(
                                    "pixel ({x}, {y}) drawn at {angle:.1} degrees, outside the {cutoff} degree cone"
                                ));
                            }
                        }
                    }
                }
                _ => {
                    // The arrow runs from the bounding sphere's edge
                    // towards its centre, along the light's direction.
                    let (centre, radius) = squares_sphere();
                    for t in [0.6, 0.75, 0.9] {
                        let p = project(&scene, centre + t * radius * direction);
                        if !colour_near(&overlaid, p, magenta) {
                            problems.push(format!("no arrow near ({:.1}, {:.1})", p.0, p.1));
                        }
                    }
                }
            }
            // Nothing but the light's colour is drawn.
            for y in 0..SIZE {
                for x in 0..SIZE {
                    if overlaid.pixel(x, y) != plain.pixel(x, y) && !drawn(x, y) {
                        problems.push(format!(
                            "pixel ({x}, {y}) changed, not to the lights' colour"
                        ));
                    }
                }
            }
            if !overlaid.pixels.chunks_exact(4).any(|p| p == magenta) {
                problems.push("nothing drawn".into());
            }
            if !problems.is_empty() {
                save_on_failure(&test, &plain, &overlaid);
                panic!(
                    "{name}: {} problems (images in target/test-output/{test}/), first: {:?}",
                    problems.len(),
                    &problems[..problems.len().min(8)]
                );
            }
        }
    });
}

#[test]
fn unknown_overlay_names_are_usage_errors_and_known_ones_render() {
    use common::command::{scratch, shadelab, shadelab_ok, text};
    for command in ["render", "compare", "figures"] {
        let dir = scratch("overlays-cli", command);
        let out = shadelab(&dir, &[command, "--overlay", "normals,arrows"]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{command}: {stderr}");
        assert!(
            stderr.contains("unknown overlay 'arrows'")
                && stderr.contains("wireframe, vertices, normals, lights"),
            "{command}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{command}: {stderr}");
        let left: Vec<_> = std::fs::read_dir(&dir).expect("scratch").collect();
        assert!(left.is_empty(), "{command} left files behind");
    }
    let dir = scratch("overlays-cli", "render-ok");
    shadelab_ok(
        &dir,
        &[
            "render",
            "--size",
            "64",
            "-m",
            "flat",
            "--overlay",
            "wireframe,normals,lights",
            "-o",
            "overlaid.png",
        ],
    );
    assert!(dir.join("overlaid.png").is_file());
}
