//! The figures of the course notes ("OpenGL Lighting", A. Ramires, 2020)
//! remade from built-in scenes: each figure is a list of panels, a layout
//! and a caption. Rendering is the caller's (it needs the GPU); this module
//! says what to render and puts the results together.

use glam::{Mat4, Vec3, Vec4};
use image::Rgba;

use super::profile::{Profile, ProfileLine};
use super::run::background_rgba8;
use super::{CompareError, RgbImage, RgbaImage};
use crate::gpu::Overlay;
use crate::imaging::composite::{arrange, Layout, Panel};
use crate::imaging::crop::{crop_zoom, largest_difference};
use crate::imaging::metrics::Mask;
use crate::scene::{
    Camera, Components, Light, LightKind, Material, MeshSpec, Object, Scene, SpecularModel,
};
use crate::shading::ShadingModel;

pub mod texture_highlight;

/// Where a panel's pixels come from.
#[derive(Clone, Debug)]
pub enum Source {
    /// A render of `scene` under `model` at the figure's panel size.
    Render {
        /// The scene.
        scene: Box<Scene>,
        /// The shading model.
        model: ShadingModel,
    },
    /// An image made on the CPU (the Mach-band strips).
    Image(RgbaImage),
    /// A render with a teaching overlay drawn over it.
    Overlaid {
        /// The scene.
        scene: Box<Scene>,
        /// The shading model.
        model: ShadingModel,
        /// What is drawn over it.
        overlay: Overlay,
    },
    /// The scanline profile of earlier panels of the same figure (plain
    /// renders), with the analytic sphere where `scene` is a unit sphere;
    /// plotted at the panel size.
    Profile {
        /// Indices of the panels whose images are profiled, in order.
        of: Vec<usize>,
        /// The line.
        line: ProfileLine,
        /// The scene rendered, for the analytic sphere and the background.
        scene: Box<Scene>,
    },
}

/// One panel of a figure.
#[derive(Clone, Debug)]
pub struct PanelSpec {
    /// Its label, drawn above it and used in file names.
    pub label: String,
    /// Its pixels.
    pub source: Source,
}

/// One figure of the notes.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File-name stem, e.g. `gouraud-vs-phong`.
    pub name: &'static str,
    /// The notes' figure it remakes, e.g. "Figure 4.9".
    pub notes_figure: &'static str,
    /// A short title.
    pub title: &'static str,
    /// What the figure shows, for the gallery.
    pub caption: &'static str,
    /// The panels, left to right (or top to bottom).
    pub panels: Vec<PanelSpec>,
    /// Row or column.
    pub layout: Layout,
    /// Whether the first two panels are a before/after pair for a slider.
    pub comparison: bool,
    /// Crop every panel to the region where the first two differ most,
    /// enlarged this many times.
    pub closeup: Option<u32>,
}

impl Figure {
    /// File name of panel `i` (in the gallery's `panels/` folder).
    pub fn panel_file(&self, i: usize) -> String {
        let label: String = self.panels[i]
            .label
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '-'
                }
            })
            .collect();
        let label = label
            .split('-')
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>()
            .join("-");
        format!("{}-{}-{label}.png", self.name, i + 1)
    }
}

/// The spotlight figure's triangle centroid in world space, where the spot
/// is aimed: the triangle's vertices are (-1, -1), (1, -1) and (0, 1).
pub const SPOT_CENTRE: Vec3 = Vec3::new(0.0, -1.0 / 3.0, 0.0);

fn sphere(slices: u32, stacks: u32) -> crate::scene::Mesh {
    MeshSpec::UvSphere { slices, stacks }
        .build()
        .expect("built-in sphere parameters are valid")
}

/// One object under one light, global ambient 0.2, the default camera.
fn scene(mesh: crate::scene::Mesh, material: Material, light: LightKind) -> Scene {
    let mut scene = Scene::default_scene();
    scene.objects = vec![Object::new(mesh, material)];
    scene.lights = vec![Light::white(light)];
    scene
}

fn with_components(mut scene: Scene, components: Components) -> Scene {
    scene.options.components = components;
    scene
}

fn render(label: &str, scene: Scene, model: ShadingModel) -> PanelSpec {
    PanelSpec {
        label: label.to_string(),
        source: Source::Render {
            scene: Box::new(scene),
            model,
        },
    }
}

fn overlaid(label: &str, scene: Scene, model: ShadingModel, overlay: Overlay) -> PanelSpec {
    PanelSpec {
        label: label.to_string(),
        source: Source::Overlaid {
            scene: Box::new(scene),
            model,
            overlay,
        },
    }
}

/// The pixel row through the Blinn highlight of a unit sphere under a
/// directional light seen by an infinite viewer (where n = h), in an image
/// of `height` rows with the scene's camera.
fn highlight_row(scene: &Scene, direction: Vec3, height: u32) -> u32 {
    let view = scene.camera.view();
    let light_eye = view.transform_vector3(direction).normalize();
    let normal_eye = (light_eye + Vec3::Z).normalize();
    let point = view.inverse().transform_vector3(normal_eye);
    let clip = scene.camera.projection(1.0) * view * point.extend(1.0);
    let ndc_y = clip.y / clip.w;
    (((ndc_y + 1.0) * 0.5 * height as f32) as u32).min(height.saturating_sub(1))
}

/// Puts a profile panel's plot together from the figure's images so far.
pub fn profile_panel(
    of: &[usize],
    line: ProfileLine,
    scene: &Scene,
    labels: &[&str],
    images: &[RgbaImage],
    (width, height): (u32, u32),
) -> Result<RgbaImage, CompareError> {
    let renders: Vec<(&str, &RgbaImage)> = of
        .iter()
        .filter_map(|&i| Some((*labels.get(i)?, images.get(i)?)))
        .collect();
    let background = background_rgba8(scene.background, false);
    let profile = Profile::measure(line, &renders, background, Some(scene))?;
    let plot = profile.plot_png(width, height)?;
    Ok(image::DynamicImage::ImageRgb8(plot).into_rgba8())
}

const UPPER_LEFT: LightKind = LightKind::Point {
    position: Vec3::new(-3.0, 4.0, 5.0),
};

/// Mach bands on a shaded surface: a 16-slice `gluCylinder` stood up
/// (+Z turned to +Y), flat-shaded, so each slice is one grey and the
/// steps rise and fall round the curve; Gouraud beside it, and the
/// intensity along the middle row of both.
fn mach_cylinder(height: u32) -> Figure {
    let mesh = MeshSpec::Cylinder {
        base: 1.0,
        top: 1.0,
        height: 1.6,
        slices: 16,
        stacks: 1,
    }
    .build()
    .expect("built-in cylinder parameters are valid");
    let mut standing = scene(
        mesh,
        Material::plastic(Vec3::splat(0.7), 0.0),
        LightKind::Directional {
            direction: Vec3::new(-1.0, 0.3, 1.0).normalize(),
        },
    );
    standing.objects[0].material.specular = Vec3::ZERO;
    standing.objects[0].transform = Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2)
        * Mat4::from_translation(Vec3::new(0.0, 0.0, -0.8));
    let row = height / 2;
    Figure {
        name: "mach-bands-cylinder",
        notes_figure: "Figure 4.3",
        title: "Mach bands on a flat-shaded cylinder",
        caption: "A 16-slice cylinder, flat-shaded: each slice is one grey, yet each \
                  looks darker next to its brighter neighbour and lighter next to its \
                  darker one, as the strips of the previous figure do. The profile of \
                  the middle row shows the flat steps (flat) and the straight segments \
                  between the edges (Gouraud), whose creases the eye also sees as bands.",
        panels: vec![
            render("flat", standing.clone(), ShadingModel::Flat),
            render("gouraud", standing.clone(), ShadingModel::Gouraud),
            PanelSpec {
                label: format!("profile of row {row}"),
                source: Source::Profile {
                    of: vec![0, 1],
                    line: ProfileLine::Row(row),
                    scene: Box::new(standing),
                },
            },
        ],
        layout: Layout::Row,
        comparison: false,
        closeup: None,
    }
}

/// Strips of `steps` bands of constant grey rising in equal steps.
pub fn mach_strip(width: u32, height: u32, steps: u32) -> RgbaImage {
    RgbaImage::from_fn(width, height, |x, _| {
        let band = (x * steps / width).min(steps - 1);
        let level = 40 + (band * 175 / (steps - 1).max(1)) as u8;
        Rgba([level, level, level, 255])
    })
}

/// How many panels [`catalogue`] holds, whatever the size: known without
/// building it, so that a size too large for memory is refused before the
/// scenes (some of whose images grow with the size) are built.
pub const PANELS: usize = 44;

/// The red plastic of the sphere figures.
fn red() -> Material {
    Material::plastic(Vec3::new(0.8, 0.15, 0.1), 40.0)
}

/// The fine sphere of the lighting-equation figures, where the mesh must
/// not show.
fn fine() -> crate::scene::Mesh {
    sphere(64, 32)
}

/// Only the lighting terms asked for (no emission).
fn only(ambient: bool, diffuse: bool, specular: bool) -> Components {
    Components {
        ambient,
        diffuse,
        specular,
        emission: false,
    }
}

/// A figure of panels side by side, neither a before/after pair nor a
/// close-up.
fn row(
    name: &'static str,
    notes_figure: &'static str,
    title: &'static str,
    caption: &'static str,
    panels: Vec<PanelSpec>,
) -> Figure {
    Figure {
        name,
        notes_figure,
        title,
        caption,
        panels,
        layout: Layout::Row,
        comparison: false,
        closeup: None,
    }
}

/// [`row`] whose first two panels are a before/after pair.
fn pair(
    name: &'static str,
    notes_figure: &'static str,
    title: &'static str,
    caption: &'static str,
    panels: Vec<PanelSpec>,
) -> Figure {
    Figure {
        comparison: true,
        ..row(name, notes_figure, title, caption, panels)
    }
}

/// Every figure, with panels of `width` x `height` pixels, in the order of
/// the notes.
pub fn catalogue(width: u32, height: u32) -> Vec<Figure> {
    // The 12x8 sphere of the Gouraud/Phong figures, and its light.
    let head_on_direction = Vec3::new(0.4, 0.5, 1.0);
    let coarse = coarse_glossy_sphere(head_on_direction);
    vec![
        diffuse_ambient(),
        shininess(),
        components(),
        flat_snowman(),
        mach_bands(width, height),
        mach_cylinder(height),
        interpolation_vs_gouraud(),
        normals_at_a_shared_edge(),
        gouraud_vs_phong(&coarse),
        gouraud_vs_phong_wireframe(&coarse),
        scanline_profile(&coarse, head_on_direction, height),
        highlight_closeup(coarse),
        texture_highlight::figure(),
        spotlight(),
        blinn_vs_phong(),
        flat_vs_gl_flat(),
    ]
}

fn diffuse_ambient() -> Figure {
    let mut ambient_scene = scene(fine(), red(), UPPER_LEFT);
    ambient_scene.options.global_ambient = Vec3::splat(0.35);
    row(
        "diffuse-ambient",
        "Figure 3.2",
        "Diffuse, ambient, and their sum",
        "Lambert's diffuse term alone leaves the side facing away from the light \
         black; the ambient term alone is a flat silhouette; their sum is the \
         crude stand-in for indirect light that local lighting relies on.",
        vec![
            render(
                "diffuse",
                with_components(ambient_scene.clone(), only(false, true, false)),
                ShadingModel::Phong,
            ),
            render(
                "ambient",
                with_components(ambient_scene.clone(), only(true, false, false)),
                ShadingModel::Phong,
            ),
            render(
                "ambient + diffuse",
                with_components(ambient_scene, only(true, true, false)),
                ShadingModel::Phong,
            ),
        ],
    )
}

fn shininess() -> Figure {
    let blue = |shininess| Material {
        ambient: Vec3::new(0.1, 0.15, 0.4),
        diffuse: Vec3::new(0.1, 0.2, 0.6),
        specular: Vec3::splat(0.8),
        shininess,
        ..Material::default()
    };
    row(
        "shininess",
        "Figure 3.6",
        "The shininess exponent",
        "The same blue sphere with shininess 0.5, 2, 10, 40 and 160 (Blinn \
         specular, lit per pixel). Below 1 the curve flattens and the highlight \
         spreads over the whole lit side; larger values concentrate it into a \
         small, sharp spot.",
        [0.5, 2.0, 10.0, 40.0, 160.0]
            .iter()
            .map(|&s| {
                render(
                    &format!("shininess {s}"),
                    scene(fine(), blue(s), UPPER_LEFT),
                    ShadingModel::Phong,
                )
            })
            .collect(),
    )
}

fn components() -> Figure {
    let mut base = scene(fine(), red(), UPPER_LEFT);
    // Brighter than GL's 0.2 so the ambient panel reads on a projector.
    base.options.global_ambient = Vec3::splat(0.35);
    row(
        "components",
        "Figure 3.7",
        "Ambient + diffuse + specular = final",
        "The three terms of the lighting equation rendered one at a time, and \
         their sum: GL clamps the sum to [0, 1], which is why the highlight \
         turns white.",
        vec![
            render(
                "ambient",
                with_components(base.clone(), only(true, false, false)),
                ShadingModel::Phong,
            ),
            render(
                "diffuse",
                with_components(base.clone(), only(false, true, false)),
                ShadingModel::Phong,
            ),
            render(
                "specular",
                with_components(base.clone(), only(false, false, true)),
                ShadingModel::Phong,
            ),
            render("final", base, ShadingModel::Phong),
        ],
    )
}

fn flat_snowman() -> Figure {
    let snow = Material {
        specular: Vec3::splat(0.3),
        ..Material::plastic(Vec3::new(0.85, 0.87, 0.92), 20.0)
    };
    let mut snowman = scene(
        MeshSpec::Snowman.build().expect("the snowman is valid"),
        snow,
        UPPER_LEFT,
    );
    snowman.camera = Camera {
        eye: Vec3::new(0.0, 0.3, 4.6),
        target: Vec3::new(0.0, 0.0, 0.0),
        ..Camera::default()
    };
    row(
        "flat-snowman",
        "Figure 4.2",
        "Flat shading",
        "Each triangle lit once, at its centroid, with its own face normal: every \
         facet of the 16x8 spheres is one colour, and triangles of different \
         orientation stand apart.",
        vec![render("flat", snowman, ShadingModel::Flat)],
    )
}

fn mach_bands(width: u32, height: u32) -> Figure {
    let strip_width = (width * 2).max(256);
    let strip_height = (height / 3).max(32);
    Figure {
        layout: Layout::Column,
        comparison: true,
        ..row(
            "mach-bands",
            "Figure 4.3",
            "Mach bands",
            "Bands of constant grey rising in equal steps. Each band looks darker \
             near its brighter neighbour and lighter near its darker one, although \
             it is flat: the eye accentuates changes of brightness. The effect is \
             stronger with narrow bands, which is why finer flat-shaded meshes do \
             not simply look smooth.",
            vec![
                PanelSpec {
                    label: "8 wide steps".into(),
                    source: Source::Image(mach_strip(strip_width, strip_height, 8)),
                },
                PanelSpec {
                    label: "32 narrow steps".into(),
                    source: Source::Image(mach_strip(strip_width, strip_height, 32)),
                },
            ],
        )
    }
}

fn interpolation_vs_gouraud() -> Figure {
    let near_light = LightKind::Point {
        position: Vec3::new(1.2, 1.4, 2.2),
    };
    let matte = Material {
        specular: Vec3::splat(0.25),
        ..Material::plastic(Vec3::new(0.3, 0.6, 0.25), 10.0)
    };
    let coarse_near = scene(sphere(16, 8), matte, near_light);
    pair(
        "interpolation-vs-gouraud",
        "Figure 4.7",
        "Interpolation versus Gouraud shading",
        "A 16x8 sphere lit by a nearby point light. Interpolation shading lights \
         each vertex with its triangle's face normal: colours vary inside a \
         triangle but jump across every edge. Gouraud shading uses one smooth \
         normal per vertex, shared by the triangles around it, and the edges \
         disappear.",
        vec![
            render(
                "interpolation",
                coarse_near.clone(),
                ShadingModel::Interpolation,
            ),
            render("gouraud", coarse_near, ShadingModel::Gouraud),
        ],
    )
}

/// Two triangles P and Q sharing the edge p2p3 = q2q3, cut from a cylinder
/// of radius 1 round the Y axis (corners at -60, 0 and 60 degrees round
/// it), with the cylinder's own normals at the corners: the picture of the
/// notes' Figures 4.5 and 4.6.
pub fn shared_edge_mesh() -> crate::scene::Mesh {
    let at = |degrees: f32, y: f32| {
        let (s, c) = degrees.to_radians().sin_cos();
        (Vec3::new(s, y, c), Vec3::new(s, 0.0, c))
    };
    let corners = [at(-60.0, 0.0), at(0.0, -1.0), at(0.0, 1.0), at(60.0, 0.0)];
    crate::scene::Mesh {
        positions: corners.iter().map(|c| c.0).collect(),
        normals: corners.iter().map(|c| c.1).collect(),
        // P = (p1, p2, p3), Q = (q1, q3, q2), both counter-clockwise from +Z.
        indices: vec![0, 1, 2, 3, 2, 1],
        colours: Vec::new(),
        texcoords: Default::default(),
    }
}

fn normals_at_a_shared_edge() -> Figure {
    // In front of the edge and a little to its left, inside the view, so
    // that its marker shows and each face meets it at its own angle.
    let light = LightKind::Point {
        position: Vec3::new(-0.25, 1.0, 1.6),
    };
    let matte = Material {
        specular: Vec3::splat(0.2),
        ..Material::plastic(Vec3::new(0.75, 0.6, 0.3), 10.0)
    };
    let mut edge = scene(shared_edge_mesh(), matte, light);
    // From above the edge's middle, so the normals, which lie across the
    // edge, are seen from the side rather than end on.
    edge.camera = Camera {
        eye: Vec3::new(0.0, 1.8, 2.6),
        target: Vec3::new(0.0, 0.0, 0.6),
        ..Camera::default()
    };
    let drawn = Overlay {
        wireframe: true,
        normals: true,
        lights: true,
        ..Overlay::NONE
    };
    pair(
        "normals-at-a-shared-edge",
        "Figures 4.5 and 4.6",
        "Normals at a shared edge: interpolation versus Gouraud",
        "Two triangles sharing an edge, cut from a cylinder, under a nearby point \
         light (the magenta ring and arrow), with the normals each model used \
         drawn in green. Interpolation shading gives each triangle its face normal (drawn \
         from its centre), so the two triangles light the shared vertices \
         differently and their colours jump across the edge. Gouraud shading \
         gives each vertex the cylinder's normal (drawn at the vertices), shared \
         by both triangles, so the colour is continuous across the edge.",
        vec![
            overlaid(
                "interpolation",
                edge.clone(),
                ShadingModel::Interpolation,
                drawn,
            ),
            overlaid("gouraud", edge, ShadingModel::Gouraud, drawn),
        ],
    )
}

/// The 12x8 sphere with a sharp highlight lit from `direction`.
fn coarse_glossy_sphere(direction: Vec3) -> Scene {
    let glossy = Material::plastic(Vec3::new(0.6, 0.2, 0.2), 80.0);
    scene(sphere(12, 8), glossy, LightKind::Directional { direction })
}

fn gouraud_vs_phong(coarse: &Scene) -> Figure {
    pair(
        "gouraud-vs-phong",
        "Figure 4.9",
        "Gouraud versus Phong shading",
        "A 12x8 sphere with a sharp highlight (shininess 80). Gouraud shading \
         evaluates the equation at the vertices and interpolates colours, so the \
         highlight, which falls between vertices, is smeared into a dim \
         polygon. Phong shading interpolates the normals and lights every pixel: \
         the highlight is round and where it belongs.",
        vec![
            render("gouraud", coarse.clone(), ShadingModel::Gouraud),
            render("phong", coarse.clone(), ShadingModel::Phong),
        ],
    )
}

fn gouraud_vs_phong_wireframe(coarse: &Scene) -> Figure {
    let both = Overlay {
        wireframe: true,
        vertices: true,
        ..Overlay::NONE
    };
    pair(
        "gouraud-vs-phong-wireframe",
        "Figure 4.9",
        "Gouraud versus Phong, with the mesh",
        "The previous figure with the triangles' edges and the vertices drawn \
         over it, from the very vertex stream each render drew. The highlight \
         falls between vertices: Gouraud lights only the vertices (the dots) and \
         interpolates, so the spot becomes a dim patch spanning the triangles \
         around it; Phong lights every pixel.",
        vec![
            overlaid("gouraud", coarse.clone(), ShadingModel::Gouraud, both),
            overlaid("phong", coarse.clone(), ShadingModel::Phong, both),
        ],
    )
}

fn scanline_profile(coarse: &Scene, direction: Vec3, height: u32) -> Figure {
    let row_y = highlight_row(coarse, direction, height);
    row(
        "scanline-profile",
        "Figures 4.3 and 4.9",
        "Intensity along the row through the highlight",
        "The same 12x8 sphere, one pixel row through the highlight, plotted for \
         flat, Gouraud and Phong shading and for the analytic sphere. Flat shading \
         is a staircase (the steps the eye turns into Mach bands); Gouraud is \
         straight between the edges it crosses and misses the peak; Phong follows \
         the analytic curve closely.",
        vec![
            render("flat", coarse.clone(), ShadingModel::Flat),
            render("gouraud", coarse.clone(), ShadingModel::Gouraud),
            render("phong", coarse.clone(), ShadingModel::Phong),
            PanelSpec {
                label: format!("profile of row {row_y}"),
                source: Source::Profile {
                    of: vec![0, 1, 2],
                    line: ProfileLine::Row(row_y),
                    scene: Box::new(coarse.clone()),
                },
            },
        ],
    )
}

fn highlight_closeup(coarse: Scene) -> Figure {
    Figure {
        closeup: Some(4),
        ..pair(
            "highlight-closeup",
            "Figure 4.10",
            "Close-up of the highlight",
            "The region where the two renders of the previous figure differ most, \
             found automatically and enlarged four times by nearest neighbour (each \
             square is one pixel): Gouraud's highlight follows the triangles, Phong's \
             follows the sphere.",
            vec![
                render("gouraud", coarse.clone(), ShadingModel::Gouraud),
                render("phong", coarse, ShadingModel::Phong),
            ],
        )
    }
}

fn spotlight() -> Figure {
    let grey = Material {
        ambient: Vec3::ZERO,
        ..Material::plastic(Vec3::splat(0.8), 20.0)
    };
    let spot = LightKind::Spot {
        position: SPOT_CENTRE + Vec3::Z,
        direction: -Vec3::Z,
        cutoff_degrees: 15.0,
        // A soft fall-off toward the rim (cos(15 deg)^20 = 0.5).
        exponent: 20.0,
    };
    let mut spot_scene = scene(MeshSpec::Triangle.build().expect("valid"), grey, spot);
    // A lighter background, so that the unlit (black) triangle still shows.
    spot_scene.background = Vec4::new(0.3, 0.32, 0.36, 1.0);
    pair(
        "spotlight",
        "Section 4.4",
        "A spotlight that misses every vertex",
        "One large triangle and a narrow spotlight (15 degree cone) aimed at its \
         centre. No vertex is inside the cone, so Gouraud shading computes black \
         at all three and interpolates black everywhere. Phong shading evaluates \
         the equation at every pixel and finds the spot.",
        vec![
            render("gouraud", spot_scene.clone(), ShadingModel::Gouraud),
            render("phong", spot_scene, ShadingModel::Phong),
        ],
    )
}

fn blinn_vs_phong() -> Figure {
    let side = LightKind::Directional {
        direction: Vec3::new(1.0, 0.6, 0.4),
    };
    let mut blinn = scene(
        fine(),
        Material::plastic(Vec3::new(0.2, 0.35, 0.7), 30.0),
        side,
    );
    let mut phong = blinn.clone();
    blinn.options.specular = SpecularModel::Blinn;
    phong.options.specular = SpecularModel::Phong;
    pair(
        "blinn-vs-phong",
        "Figures 3.3 to 3.5",
        "Blinn's half vector versus Phong's reflection vector",
        "The same shininess (30) with the light well to the side of the viewer. \
         Blinn's term, max(n.h, 0)^s, falls off more slowly than Phong's \
         max(r.v, 0)^s, so its highlight is larger and rounder; a Phong exponent \
         about four times Blinn's gives a similar spot. OpenGL uses Blinn's.",
        vec![
            render("Blinn specular", blinn, ShadingModel::Phong),
            render("Phong specular", phong, ShadingModel::Phong),
        ],
    )
}

/// Not a figure of the notes: what a GL program's glShadeModel(GL_FLAT)
/// draws, beside the notes' flat, on the same smooth sphere.
fn flat_vs_gl_flat() -> Figure {
    let smooth_sphere = scene(
        sphere(16, 8),
        Material::plastic(Vec3::new(0.3, 0.45, 0.75), 30.0),
        UPPER_LEFT,
    );
    pair(
        "flat-vs-gl-flat",
        "OpenGL's GL_FLAT (not in the notes)",
        "The notes' flat shading versus OpenGL's",
        "A 16x8 sphere. The notes' flat shading lights each triangle once, at its \
         centroid, with its face normal. OpenGL's glShadeModel(GL_FLAT) lights every \
         vertex with its own smooth normal and paints each triangle with the colour \
         of its last (provoking) vertex, so the facets are shifted toward that \
         corner's light and a highlight can jump to one triangle of a vertex's fan.",
        vec![
            render("flat (notes)", smooth_sphere.clone(), ShadingModel::Flat),
            render("gl-flat (GL_FLAT)", smooth_sphere, ShadingModel::GlFlat),
        ],
    )
}

/// Puts a figure together from its panels' images (in panel order):
/// applies the close-up, labels and arranges. Returns the composite and
/// the (possibly cropped) panel images.
pub fn compose(
    figure: &Figure,
    images: Vec<RgbaImage>,
) -> Result<(RgbImage, Vec<RgbaImage>), CompareError> {
    let images = match (figure.closeup, images.as_slice()) {
        (Some(zoom), [a, b, ..]) => {
            let mask = Mask::all(a.width(), a.height());
            let rect = largest_difference(a, b, &mask, a.width() / zoom, a.height() / zoom);
            images
                .iter()
                .map(|image| crop_zoom(image, rect, zoom))
                .collect::<Result<Vec<_>, _>>()?
        }
        _ => images,
    };
    let labels: Vec<String> = figure
        .panels
        .iter()
        .map(|p| match figure.closeup {
            Some(zoom) => format!("{} (\u{d7}{zoom})", p.label),
            None => p.label.clone(),
        })
        .collect();
    let panels: Vec<Panel<'_>> = labels
        .iter()
        .zip(&images)
        .map(|(label, image)| Panel { label, image })
        .collect();
    let composite = arrange(&panels, figure.layout, Some(figure.title))?;
    Ok((composite, images))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_figure_is_valid_and_named_uniquely() {
        let figures = catalogue(64, 64);
        assert_eq!(figures.len(), 16);
        let mut names: Vec<_> = figures.iter().map(|f| f.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 16);
        for f in &figures {
            assert!(!f.panels.is_empty());
            assert!(!f.comparison || f.panels.len() >= 2, "{}", f.name);
            for p in &f.panels {
                if let Source::Render { scene, .. } | Source::Overlaid { scene, .. } = &p.source {
                    scene
                        .validate()
                        .unwrap_or_else(|e| panic!("{}: {e}", f.name));
                }
            }
        }
        let gouraud_vs_phong = figures.iter().find(|f| f.name == "gouraud-vs-phong");
        assert_eq!(
            gouraud_vs_phong.map(|f| f.panel_file(1)).as_deref(),
            Some("gouraud-vs-phong-2-phong.png")
        );
    }

    #[test]
    fn the_panel_count_is_known_before_the_catalogue_is_built() {
        for (width, height) in [(64, 64), (200, 40), (33, 257)] {
            let panels: usize = catalogue(width, height)
                .iter()
                .map(|f| f.panels.len())
                .sum();
            assert_eq!(panels, PANELS, "at {width}x{height}");
        }
    }

    #[test]
    fn mach_strips_are_flat_inside_each_band_and_rise_in_equal_steps() {
        let strip = mach_strip(80, 4, 8);
        let levels: Vec<u8> = (0..8).map(|b| strip.get_pixel(b * 10 + 5, 2)[0]).collect();
        assert_eq!(levels, vec![40, 65, 90, 115, 140, 165, 190, 215]);
        assert_eq!(strip.get_pixel(10, 0), strip.get_pixel(19, 3));
    }
}
