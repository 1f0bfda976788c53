//! Scenes written the way an OpenGL program draws them, for
//! tests/opengl_conformance.rs: shadelab reads a scene file, and OpenGL is
//! handed what a GL program issues for it, built here without shadelab's
//! loaders: the mesh as its generator lists it (never a loaded, baked or
//! rewound copy), the object's transform from GL's own matrix stack
//! (`OpenGl::compose` of the same calls), and the face, normal and colour
//! material state as the program sets it around each draw. Camera, lights
//! and materials are copied from shadelab's reading of the file; those are
//! checked by the other scenes of the suite.
//!
//! Each mirrored scene has distinct front (blue) and back (yellow)
//! materials, so that a swap of the two faces cannot pass.

use std::path::Path;

use glam::{Vec3, Vec4};
use shadelab::opengl::{GlTransform, OpenGl};
use shadelab::scene::{
    ColourMaterial, ColourMaterialFace, CullFace, FrontFace, Mesh, MeshSpec, NormalMode, Object,
    ObjectState, ProvokingVertex, Scene, ShadeModel,
};
use shadelab::shading::ShadingModel;

use super::{case, Case, ALL_GL_AND_FLAT, VERTEX_LIT};

/// The scene files here are small: 64 x 64 images keep the suite quick.
const SIZE: u32 = 64;

fn parse(name: &str, text: &str, folder: Option<&Path>) -> Scene {
    shadelab::loaders::file::parse(
        text,
        Path::new(name),
        folder,
        &shadelab::loaders::file::FramingOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"))
    .scene
}

/// One draw of a GL program: `mesh` as listed, placed by `steps` (GL's
/// matrix calls, composed by GL), with `state` set before it; materials
/// from `like` (shadelab's reading of the same object).
fn gl_draw(
    opengl: &mut OpenGl,
    mesh: Mesh,
    steps: &[GlTransform],
    state: ObjectState,
    like: &Object,
) -> Object {
    let mut object = Object::new(mesh, like.material);
    object.back_material = like.back_material;
    object.transform = opengl.compose(steps).expect("GL composes the steps");
    object.state = state;
    object
}

/// The GL program's scene: the camera and lights shadelab read, its own
/// scene-wide state and draws.
fn gl_program(
    read: &Scene,
    options: shadelab::scene::LightingOptions,
    objects: Vec<Object>,
) -> Scene {
    Scene {
        camera: read.camera,
        lights: read.lights.clone(),
        options,
        objects,
        background: Vec4::ZERO,
    }
}

fn built(spec: &str) -> Mesh {
    spec.parse::<MeshSpec>()
        .and_then(|s| s.build())
        .unwrap_or_else(|e| panic!("{spec}: {e}"))
}

fn sized(name: &'static str, scene: Scene, gl_scene: Scene, models: &[ShadingModel]) -> Case {
    Case {
        gl_scene: Some(gl_scene),
        width: SIZE,
        height: SIZE,
        ..case(name, scene, models)
    }
}

const TORUS: &str = "torus:24x12";

/// A torus mirrored by `glScalef(-1, 1, 1)` after a tilt, under every cull
/// mode, front face and one- and two-sided lighting, in every shading
/// model GL has (gl-flat included): GL judges facing after the transform,
/// so the mirrored torus shows its back faces under `GL_CCW`.
pub fn mirrored(opengl: &mut OpenGl) -> Vec<Case> {
    let mut cases = Vec::new();
    for (cull, cull_name) in [
        (CullFace::None, "none"),
        (CullFace::Back, "back"),
        (CullFace::Front, "front"),
    ] {
        for (front, front_name) in [
            (FrontFace::CounterClockwise, "ccw"),
            (FrontFace::Clockwise, "cw"),
        ] {
            for two_sided in [false, true] {
                let text = format!(
                    "[image]\nbackground = [0, 0, 0, 0]\n\
                     [camera]\neye = [0.3, 0.8, 3.4]\n\
                     [lighting]\nglobal_ambient = 0.15\ntwo_sided = {two_sided}\n\
                     [polygon]\ncull_face = \"{cull_name}\"\nfront_face = \"{front_name}\"\n\
                     [[light]]\ntype = \"point\"\nposition = [-1.5, 2, 3]\n\
                     [[object]]\nmesh = \"{TORUS}\"\n\
                     transform = [ {{ rotate = 55, axis = [1, 0.3, 0] }}, {{ scale = [-1, 1, 1] }} ]\n\
                     material = {{ colour = [0.2, 0.4, 0.9], specular = 0.5, shininess = 20 }}\n\
                     back_material = {{ colour = [0.9, 0.8, 0.1], specular = 0.2, shininess = 8 }}\n"
                );
                let scene = parse("mirrored.toml", &text, None);
                let steps = [
                    GlTransform::Rotate {
                        degrees: 55.0,
                        axis: Vec3::new(1.0, 0.3, 0.0),
                    },
                    GlTransform::Scale(Vec3::new(-1.0, 1.0, 1.0)),
                ];
                let draw = gl_draw(
                    opengl,
                    built(TORUS),
                    &steps,
                    ObjectState::default(),
                    &scene.objects[0],
                );
                let options = shadelab::scene::LightingOptions {
                    global_ambient: Vec3::splat(0.15),
                    two_sided,
                    cull_face: cull,
                    front_face: front,
                    ..scene.options
                };
                let gl_scene = gl_program(&scene, options, vec![draw]);
                let sides = if two_sided { "two_sided" } else { "one_sided" };
                let name = format!("mirrored_cull_{cull_name}_{front_name}_{sides}");
                cases.push(sized(leak(name), scene, gl_scene, &ALL_GL_AND_FLAT));
            }
        }
    }
    cases
}

/// Case names are `&'static str`; the few built here live for the test.
fn leak(name: String) -> &'static str {
    Box::leak(name.into_boxed_str())
}

/// Mirrored spheres under `normals` none, rescale and normalize, uniformly
/// and non-uniformly scaled, drawn as a GL program draws a mirrored copy
/// (`glFrontFace(GL_CW)` around it): GL lights the normal the
/// inverse-transpose of the model-view gives, at its own length unless
/// `GL_NORMALIZE` (or `GL_RESCALE_NORMAL`'s factor) changes it.
pub fn mirrored_normals(opengl: &mut OpenGl) -> Vec<Case> {
    let mut cases = Vec::new();
    for (mode, mode_name) in [
        (NormalMode::None, "none"),
        (NormalMode::Rescale, "rescale"),
        (NormalMode::Normalize, "normalize"),
    ] {
        for (scale, scale_name) in [
            (Vec3::new(-0.7, 0.7, 0.7), "uniform"),
            (Vec3::new(-1.2, 0.6, 0.9), "nonuniform"),
        ] {
            let text = format!(
                "[image]\nbackground = [0, 0, 0, 0]\n\
                 [camera]\neye = [0, 0, 3]\n\
                 [lighting]\nglobal_ambient = 0.1\nnormals = \"{mode_name}\"\n\
                 [polygon]\nfront_face = \"cw\"\n\
                 [[light]]\ntype = \"directional\"\ndirection = [-1, 1, 1.5]\ncolour = 0.6\n\
                 [[object]]\nmesh = \"uv-sphere:24x12\"\n\
                 transform = [ {{ rotate = 30, axis = [0, 0, 1] }}, {{ scale = [{}, {}, {}] }} ]\n\
                 material = {{ colour = [0.7, 0.5, 0.3], specular = 0.4, shininess = 15 }}\n",
                scale.x, scale.y, scale.z
            );
            let scene = parse("mirrored-normals.toml", &text, None);
            let steps = [
                GlTransform::Rotate {
                    degrees: 30.0,
                    axis: Vec3::Z,
                },
                GlTransform::Scale(scale),
            ];
            let draw = gl_draw(
                opengl,
                built("uv-sphere:24x12"),
                &steps,
                ObjectState::default(),
                &scene.objects[0],
            );
            let options = shadelab::scene::LightingOptions {
                normals: mode,
                front_face: FrontFace::Clockwise,
                ..scene.options
            };
            let gl_scene = gl_program(&scene, options, vec![draw]);
            let name = format!("mirrored_normals_{mode_name}_{scale_name}");
            cases.push(sized(leak(name), scene, gl_scene, &ALL_GL_AND_FLAT));
        }
    }
    cases
}

/// The folder of the small glTF files the tests share.
fn gltf_folder() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf")
}

/// A glTF mesh without a material under `defaults = "opengl"`: drawn with
/// GL's initial material, as every draw of a GL program that sets none.
/// The GL program lists quad.gltf's four corners and two triangles, with
/// the +Z normal shadelab generates for a file without normals.
pub fn gl_defaults_gltf(opengl: &mut OpenGl) -> Vec<Case> {
    let text = "\
defaults = \"opengl\"
[image]
background = [0, 0, 0, 0]
[camera]
eye = [0, 0, 3.2]
[[light]]
type = \"point\"
position = [1, 1.5, 1]
[[object]]
gltf = \"quad.gltf\"
transform = [ { rotate = -35, axis = [1, 0, 0] }, { rotate = 20, axis = [0, 1, 0] } ]
";
    let folder = gltf_folder();
    let scene = parse("gl-defaults-gltf.toml", text, Some(&folder));
    let quad = Mesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        normals: vec![Vec3::Z; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Mesh::default()
    };
    let steps = [
        GlTransform::Rotate {
            degrees: -35.0,
            axis: Vec3::X,
        },
        GlTransform::Rotate {
            degrees: 20.0,
            axis: Vec3::Y,
        },
    ];
    // GL's initial material: what a fresh context holds
    // (gl_defaults_are_the_state_of_a_fresh_gl_context checks
    // Material::default() against it).
    let mut draw = Object::new(quad, shadelab::scene::Material::default());
    draw.transform = opengl.compose(&steps).expect("GL composes the steps");
    let options = shadelab::scene::LightingOptions {
        normals: NormalMode::None,
        colour_material: ColourMaterial::None,
        ..shadelab::scene::LightingOptions::default()
    };
    let gl_scene = gl_program(&scene, options, vec![draw]);
    vec![sized(
        "gl_defaults_gltf_without_material",
        scene,
        gl_scene,
        &ALL_GL_AND_FLAT,
    )]
}

/// Three objects in one scene, each with its own GL state, as a program
/// changes it between draws: a mirrored torus drawn with
/// `glFrontFace(GL_CW)` and `glCullFace(GL_BACK)`; a shrunk sphere without
/// `GL_NORMALIZE` and with `glColorMaterial(GL_FRONT_AND_BACK,
/// GL_AMBIENT_AND_DIFFUSE)` (white current colour); a cube under
/// `GL_RESCALE_NORMAL` with front faces culled (its inside shows). The
/// scene-wide state (`GL_NORMALIZE`, no culling) is what the others keep.
pub fn per_object_state(opengl: &mut OpenGl) -> Vec<Case> {
    let text = "\
[image]
background = [0, 0, 0, 0]
[camera]
eye = [0, 0.5, 5]
[lighting]
global_ambient = 0.15
two_sided = true
[[light]]
type = \"point\"
position = [-2, 2, 4]
[[object]]
mesh = \"torus:24x12\"
transform = [ { translate = [-1.1, 0.6, 0] }, { rotate = 60, axis = [1, 0, 0] }, { scale = [-0.7, 0.7, 0.7] } ]
front_face = \"cw\"
cull_face = \"back\"
material = { colour = [0.2, 0.4, 0.9], specular = 0.5, shininess = 20 }
back_material = { colour = [0.9, 0.8, 0.1] }
[[object]]
mesh = \"uv-sphere:16x8\"
transform = [ { translate = [1.1, 0.6, 0] }, { scale = 0.6 } ]
normals = \"none\"
colour_material = \"ambient_and_diffuse\"
material = { colour = [0.8, 0.2, 0.2], specular = 0.3, shininess = 10 }
[[object]]
mesh = \"cube\"
transform = [ { translate = [0, -0.9, 0] }, { rotate = 30, axis = [1, 1, 0] }, { scale = 0.6 } ]
normals = { mode = \"rescale\" }
cull_face = \"front\"
material = { colour = [0.3, 0.8, 0.4], specular = 0.2, shininess = 5 }
back_material = { colour = [0.8, 0.3, 0.7] }
";
    let scene = parse("per-object-state.toml", text, None);
    assert_eq!(scene.objects.len(), 3);
    let torus = gl_draw(
        opengl,
        built("torus:24x12"),
        &[
            GlTransform::Translate(Vec3::new(-1.1, 0.6, 0.0)),
            GlTransform::Rotate {
                degrees: 60.0,
                axis: Vec3::X,
            },
            GlTransform::Scale(Vec3::new(-0.7, 0.7, 0.7)),
        ],
        ObjectState {
            front_face: Some(FrontFace::Clockwise),
            cull_face: Some(CullFace::Back),
            ..ObjectState::default()
        },
        &scene.objects[0],
    );
    let sphere = gl_draw(
        opengl,
        built("uv-sphere:16x8"),
        &[
            GlTransform::Translate(Vec3::new(1.1, 0.6, 0.0)),
            GlTransform::Scale(Vec3::splat(0.6)),
        ],
        ObjectState {
            normals: Some(NormalMode::None),
            colour_material: Some(ColourMaterial::AmbientAndDiffuse),
            ..ObjectState::default()
        },
        &scene.objects[1],
    );
    let cube = gl_draw(
        opengl,
        built("cube"),
        &[
            GlTransform::Translate(Vec3::new(0.0, -0.9, 0.0)),
            GlTransform::Rotate {
                degrees: 30.0,
                axis: Vec3::new(1.0, 1.0, 0.0),
            },
            GlTransform::Scale(Vec3::splat(0.6)),
        ],
        ObjectState {
            normals: Some(NormalMode::Rescale),
            cull_face: Some(CullFace::Front),
            ..ObjectState::default()
        },
        &scene.objects[2],
    );
    let options = shadelab::scene::LightingOptions {
        global_ambient: Vec3::splat(0.15),
        two_sided: true,
        ..shadelab::scene::LightingOptions::default()
    };
    let gl_scene = gl_program(&scene, options, vec![torus, sphere, cube]);
    vec![sized("per_object_state", scene, gl_scene, &VERTEX_LIT)]
}

/// `glShadeModel` changed between draws: two coarse spheres of one mesh
/// side by side, the right `GL_SMOOTH` and drawn first, the left
/// `GL_FLAT` (so a flat draw that reused the smooth one's prepared mesh
/// would take the wrong vertex's colour); below them a
/// mirrored torus drawn `GL_FLAT` under `glFrontFace(GL_CW)` (its
/// triangles' last vertices as listed) and a torus that says nothing, so
/// it is drawn as the render's model says. In a gouraud render the left
/// sphere and the mirrored torus are flat; in a gl-flat render the right
/// sphere is smooth. (Under interpolation and phong an object's shade
/// model does nothing, on either side: docs/scene-format.md.)
pub fn shade_model_per_object(opengl: &mut OpenGl) -> Vec<Case> {
    let text = "\
[image]
background = [0, 0, 0, 0]
[camera]
eye = [0, 0.3, 5]
[lighting]
global_ambient = 0.15
[[light]]
type = \"point\"
position = [-2, 2, 4]
[[object]]
mesh = \"uv-sphere:12x8\"
transform = [ { translate = [1.1, 0.7, 0] }, { rotate = 20, axis = [1, 0, 0] }, { scale = 0.8 } ]
shade_model = \"smooth\"
material = { colour = [0.3, 0.6, 0.8], specular = 0.4, shininess = 12 }
[[object]]
mesh = \"uv-sphere:12x8\"
transform = [ { translate = [-1.1, 0.7, 0] }, { rotate = 20, axis = [1, 0, 0] }, { scale = 0.8 } ]
shade_model = \"flat\"
material = { colour = [0.8, 0.5, 0.2], specular = 0.4, shininess = 12 }
[[object]]
mesh = \"torus:24x12\"
transform = [ { translate = [-1, -0.9, 0] }, { rotate = 65, axis = [1, 0, 0] }, { scale = [-0.6, 0.6, 0.6] } ]
front_face = \"cw\"
shade_model = \"flat\"
material = { colour = [0.7, 0.3, 0.6], specular = 0.5, shininess = 20 }
[[object]]
mesh = \"torus:24x12\"
transform = [ { translate = [1, -0.9, 0] }, { rotate = 65, axis = [1, 0, 0] }, { scale = 0.6 } ]
material = { colour = [0.4, 0.8, 0.3], specular = 0.5, shininess = 20 }
";
    let scene = parse("shade-model-per-object.toml", text, None);
    assert_eq!(scene.objects.len(), 4);
    let tilt = GlTransform::Rotate {
        degrees: 20.0,
        axis: Vec3::X,
    };
    let turn = GlTransform::Rotate {
        degrees: 65.0,
        axis: Vec3::X,
    };
    let shade = |shade_model| ObjectState {
        shade_model,
        ..ObjectState::default()
    };
    let flat_sphere = gl_draw(
        opengl,
        built("uv-sphere:12x8"),
        &[
            GlTransform::Translate(Vec3::new(-1.1, 0.7, 0.0)),
            tilt,
            GlTransform::Scale(Vec3::splat(0.8)),
        ],
        shade(Some(ShadeModel::Flat)),
        &scene.objects[1],
    );
    let smooth_sphere = gl_draw(
        opengl,
        built("uv-sphere:12x8"),
        &[
            GlTransform::Translate(Vec3::new(1.1, 0.7, 0.0)),
            tilt,
            GlTransform::Scale(Vec3::splat(0.8)),
        ],
        shade(Some(ShadeModel::Smooth)),
        &scene.objects[0],
    );
    let flat_mirrored_torus = gl_draw(
        opengl,
        built(TORUS),
        &[
            GlTransform::Translate(Vec3::new(-1.0, -0.9, 0.0)),
            turn,
            GlTransform::Scale(Vec3::new(-0.6, 0.6, 0.6)),
        ],
        ObjectState {
            front_face: Some(FrontFace::Clockwise),
            ..shade(Some(ShadeModel::Flat))
        },
        &scene.objects[2],
    );
    let torus = gl_draw(
        opengl,
        built(TORUS),
        &[
            GlTransform::Translate(Vec3::new(1.0, -0.9, 0.0)),
            turn,
            GlTransform::Scale(Vec3::splat(0.6)),
        ],
        shade(None),
        &scene.objects[3],
    );
    let options = shadelab::scene::LightingOptions {
        global_ambient: Vec3::splat(0.15),
        ..shadelab::scene::LightingOptions::default()
    };
    let gl_scene = gl_program(
        &scene,
        options,
        vec![smooth_sphere, flat_sphere, flat_mirrored_torus, torus],
    );
    vec![Case {
        width: 96,
        height: 96,
        ..sized("shade_model_per_object", scene, gl_scene, &ALL_GL_AND_FLAT)
    }]
}

/// `glProvokingVertex`: a coarse sphere and a mirrored torus in `gl-flat`
/// under the last-vertex convention (GL's default) and the first
/// (`GL_FIRST_VERTEX_CONVENTION`), each triangle the colour of that vertex
/// as listed.
pub fn provoking_vertices(opengl: &mut OpenGl) -> Vec<Case> {
    let mut cases = Vec::new();
    for (provoking, name) in [
        (ProvokingVertex::Last, "provoking_vertex_last"),
        (ProvokingVertex::First, "provoking_vertex_first"),
    ] {
        let word = if provoking == ProvokingVertex::First {
            "first"
        } else {
            "last"
        };
        let text = format!(
            "[image]\nbackground = [0, 0, 0, 0]\n\
             [camera]\neye = [0, 0.4, 4]\n\
             [polygon]\nprovoking_vertex = \"{word}\"\n\
             [[light]]\ntype = \"point\"\nposition = [-2, 2, 3]\n\
             [[object]]\nmesh = \"uv-sphere:10x6\"\ntranslate = [-0.9, 0, 0]\nscale = 0.8\n\
             material = {{ colour = [0.8, 0.5, 0.2], shininess = 20 }}\n\
             [[object]]\nmesh = \"{TORUS}\"\nfront_face = \"cw\"\n\
             transform = [ {{ translate = [0.9, 0, 0] }}, {{ rotate = 70, axis = [1, 0, 0] }}, {{ scale = [-0.6, 0.6, 0.6] }} ]\n\
             material = {{ colour = [0.2, 0.5, 0.8], shininess = 20 }}\n"
        );
        let scene = parse("provoking.toml", &text, None);
        let sphere = gl_draw(
            opengl,
            built("uv-sphere:10x6"),
            &[
                GlTransform::Translate(Vec3::new(-0.9, 0.0, 0.0)),
                GlTransform::Scale(Vec3::splat(0.8)),
            ],
            ObjectState::default(),
            &scene.objects[0],
        );
        let torus = gl_draw(
            opengl,
            built(TORUS),
            &[
                GlTransform::Translate(Vec3::new(0.9, 0.0, 0.0)),
                GlTransform::Rotate {
                    degrees: 70.0,
                    axis: Vec3::X,
                },
                GlTransform::Scale(Vec3::new(-0.6, 0.6, 0.6)),
            ],
            ObjectState {
                front_face: Some(FrontFace::Clockwise),
                ..ObjectState::default()
            },
            &scene.objects[1],
        );
        let options = shadelab::scene::LightingOptions {
            provoking_vertex: provoking,
            ..shadelab::scene::LightingOptions::default()
        };
        let gl_scene = gl_program(&scene, options, vec![sphere, torus]);
        cases.push(sized(name, scene, gl_scene, &[ShadingModel::GlFlat]));
    }
    cases
}

/// Two planes, the right one turned to show its back, with vertex colours
/// over them, under `glColorMaterial(face, GL_AMBIENT_AND_DIFFUSE)`.
pub fn colour_material_planes(face: ColourMaterialFace, two_sided: bool) -> Scene {
    let front = shadelab::scene::Material::plastic(Vec3::new(0.8, 0.3, 0.2), 10.0);
    let back = shadelab::scene::Material {
        specular: Vec3::new(0.2, 0.2, 0.9),
        ..shadelab::scene::Material::plastic(Vec3::new(0.1, 0.7, 0.3), 5.0)
    };
    let light = shadelab::scene::Light::white(shadelab::scene::LightKind::Point {
        position: Vec3::new(0.0, 0.5, 2.0),
    });
    let mut scene = super::common::facing_and_turned_planes(4, front, back, light);
    scene.options.global_ambient = Vec3::splat(0.2);
    scene.options.two_sided = two_sided;
    scene.options.local_viewer = true;
    scene.options.colour_material = ColourMaterial::AmbientAndDiffuse;
    scene.options.colour_material_face = face;
    let mesh = std::sync::Arc::make_mut(&mut scene.objects[0].mesh);
    mesh.colours = mesh
        .positions
        .iter()
        .map(|p| Vec3::new(0.5 + 0.4 * p.x, 0.5 + 0.4 * p.y, 0.6))
        .collect();
    let coloured = scene.objects[0].mesh.clone();
    scene.objects[1].mesh = coloured;
    scene
}

/// `glColorMaterial` for one face: under `GL_FRONT` the back material
/// keeps its own colours; under `GL_BACK` the front one does, and so do
/// back faces without two-sided lighting (GL lights them with the front
/// material). `GL_BACK` with two-sided lighting is not compared: Mesa's
/// fixed function colours no face there
/// (`colour_material_on_back_faces_follows_the_specification`).
pub fn colour_material_one_face() -> Vec<Case> {
    [
        (
            "colour_material_front_face_two_sided",
            ColourMaterialFace::Front,
            true,
        ),
        (
            "colour_material_front_face_one_sided",
            ColourMaterialFace::Front,
            false,
        ),
        (
            "colour_material_both_faces_two_sided",
            ColourMaterialFace::FrontAndBack,
            true,
        ),
        (
            "colour_material_back_face_one_sided",
            ColourMaterialFace::Back,
            false,
        ),
    ]
    .into_iter()
    .map(|(name, face, two_sided)| Case {
        width: SIZE,
        height: SIZE,
        ..case(name, colour_material_planes(face, two_sided), &VERTEX_LIT)
    })
    .collect()
}

/// Every scene of this module.
pub fn all(opengl: &mut OpenGl) -> Vec<Case> {
    let mut cases = mirrored(opengl);
    cases.extend(mirrored_normals(opengl));
    cases.extend(gl_defaults_gltf(opengl));
    cases.extend(per_object_state(opengl));
    cases.extend(provoking_vertices(opengl));
    cases.extend(colour_material_one_face());
    cases
}
