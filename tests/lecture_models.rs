//! The models a teacher reaches for, from the command line: OBJ files, the
//! teapot and GLU's quadrics, a texture given by flag, and the built-in
//! scene framed and viewed like a model.

use std::fs;
use std::path::{Path, PathBuf};

mod common;

use common::command::{shadelab, shadelab_ok, text};

fn scratch(name: &str) -> PathBuf {
    common::command::scratch("lecture_models", name)
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/obj")
        .join(name)
}

fn read(path: &Path) -> image::RgbaImage {
    image::open(path).expect("a readable PNG").to_rgba8()
}

/// Whether a pixel is the checker's green quarter (green well above red
/// and blue).
fn greenish(p: &image::Rgba<u8>) -> bool {
    p[1] > 90 && u16::from(p[1]) > 2 * u16::from(p[0].max(p[2]))
}

#[test]
fn an_obj_model_renders_with_its_material_and_texture_the_right_way_up() {
    let dir = scratch("obj");
    let cube = data("cube.obj");
    let out = shadelab_ok(
        &dir,
        &[
            "render",
            cube.to_str().unwrap(),
            "--view",
            "front",
            "--size",
            "128",
            "-o",
            "cube.png",
        ],
    );
    assert!(text(&out.stderr).is_empty(), "{}", text(&out.stderr));
    let image = read(&dir.join("cube.png"));
    // The front face fills the middle; the checker's green quarter is its
    // top-left (OBJ's vt (0, 1) is the image's top-left corner).
    let (w, h) = image.dimensions();
    let at = |fx: f32, fy: f32| *image.get_pixel((fx * w as f32) as u32, (fy * h as f32) as u32);
    assert!(greenish(&at(0.33, 0.33)), "top-left {:?}", at(0.33, 0.33));
    for (fx, fy) in [(0.67, 0.33), (0.33, 0.67), (0.67, 0.67)] {
        assert!(!greenish(&at(fx, fy)), "({fx}, {fy}) is {:?}", at(fx, fy));
    }
}

#[test]
fn a_broken_obj_file_is_an_error_naming_the_file_and_line() {
    let dir = scratch("broken");
    fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n").unwrap();
    let out = shadelab(&dir, &["render", "bad.obj"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("bad.obj") && stderr.contains("line 4"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!dir.join("shadelab.png").exists(), "nothing written");
}

#[test]
fn texture_flag_textures_the_teapot_and_is_checked() {
    let dir = scratch("texture");
    let checker = data("checker.png");
    let args = |texture: bool| {
        let mut a = vec![
            "render",
            "--mesh",
            "teapot",
            "--size",
            "96",
            "--material",
            "colour=1",
        ];
        if texture {
            a.extend(["--texture", checker.to_str().unwrap()]);
        }
        a
    };
    let mut plain = args(false);
    plain.extend(["-o", "plain.png"]);
    shadelab_ok(&dir, &plain);
    let mut textured = args(true);
    textured.extend(["-o", "textured.png"]);
    shadelab_ok(&dir, &textured);
    let count = |name: &str| {
        read(&dir.join(name))
            .pixels()
            .filter(|p| greenish(p))
            .count()
    };
    assert_eq!(count("plain.png"), 0);
    assert!(count("textured.png") > 100, "{}", count("textured.png"));

    let out = shadelab(&dir, &["render", "--texture", "missing.png"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("--texture missing.png"),
        "{}",
        text(&out.stderr)
    );
    let out = shadelab_ok(
        &dir,
        &[
            "render",
            "--mesh",
            "icosphere:2",
            "--texture",
            checker.to_str().unwrap(),
        ],
    );
    assert!(
        text(&out.stderr).contains("no texture coordinates"),
        "{}",
        text(&out.stderr)
    );
}

/// Whether every pixel of the image's outer ring is the background.
fn border_is_background(image: &image::RgbaImage) -> bool {
    let (w, h) = image.dimensions();
    let background = *image.get_pixel(0, 0);
    (0..w).all(|x| *image.get_pixel(x, 0) == background && *image.get_pixel(x, h - 1) == background)
        && (0..h).all(|y| {
            *image.get_pixel(0, y) == background && *image.get_pixel(w - 1, y) == background
        })
}

#[test]
fn built_in_meshes_are_framed_and_view_is_honoured_without_an_input() {
    let dir = scratch("framing");
    for mesh in ["cube", "teapot", "cylinder", "cone", "disk", "torus"] {
        let name = format!("{mesh}.png");
        shadelab_ok(
            &dir,
            &["render", "--mesh", mesh, "--size", "64", "-o", &name],
        );
        assert!(
            border_is_background(&read(&dir.join(&name))),
            "{mesh} touches the frame"
        );
    }
    shadelab_ok(
        &dir,
        &[
            "render",
            "--mesh",
            "teapot",
            "--size",
            "64",
            "-o",
            "front.png",
        ],
    );
    shadelab_ok(
        &dir,
        &[
            "render", "--mesh", "teapot", "--size", "64", "--view", "top", "-o", "top.png",
        ],
    );
    let (front, top) = (read(&dir.join("front.png")), read(&dir.join("top.png")));
    let differing = front
        .pixels()
        .zip(top.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(differing > 500, "--view top changed {differing} pixels");
    assert!(border_is_background(&top));
    // The default scene keeps its camera.
    shadelab_ok(&dir, &["render", "--size", "64", "-o", "default.png"]);
    shadelab_ok(
        &dir,
        &[
            "render",
            "--size",
            "64",
            "--mesh",
            "uv-sphere",
            "-o",
            "sphere.png",
        ],
    );
    assert_eq!(
        read(&dir.join("default.png")),
        read(&dir.join("sphere.png"))
    );
}

#[test]
fn gltf_skins_and_animations_are_dropped_with_a_warning() {
    let samples = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/samples");
    let load = |name: &str| {
        shadelab::loaders::load::load(&samples.join(name), &Default::default()).expect(name)
    };
    let fox = load("Fox/glTF-Binary/Fox.glb");
    let warning = fox
        .warnings
        .iter()
        .find(|w| w.contains("skin"))
        .unwrap_or_else(|| panic!("no warning: {:?}", fox.warnings));
    assert!(
        warning.contains("1 skin(s) and 3 animation(s) not applied"),
        "{warning}"
    );
    let duck = load("Duck/glTF-Binary/Duck.glb");
    assert!(
        !duck
            .warnings
            .iter()
            .any(|w| w.contains("skin") || w.contains("animation")),
        "{:?}",
        duck.warnings
    );
}

/// `compare` leaves the background out and `diff` counts every pixel by
/// default: each says which pixels it counted, and `diff
/// --mask-background auto` counts what `compare` does.
#[test]
fn diff_and_compare_say_which_pixels_they_counted() {
    let dir = scratch("counted");
    let out = shadelab_ok(
        &dir,
        &[
            "compare",
            "--models",
            "gouraud,phong",
            "--size",
            "48",
            "--mesh",
            "uv-sphere:12x8",
        ],
    );
    let compare = text(&out.stdout);
    let counted = |line: &str, marker: &str| -> u64 {
        let before = line.split(marker).next().unwrap_or_default();
        let digits: String = before
            .chars()
            .rev()
            .skip_while(|c| !c.is_ascii_digit())
            .take_while(char::is_ascii_digit)
            .collect();
        digits
            .chars()
            .rev()
            .collect::<String>()
            .parse()
            .expect(line)
    };
    let summary = compare
        .lines()
        .find(|l| l.contains("pixels counted"))
        .expect(&compare);
    assert!(
        summary.contains("background (the clear colour in both images) left out"),
        "{summary}"
    );
    let compare_count = counted(summary, " of ");
    let diff = |extra: &[&str]| {
        let mut args = vec!["diff", "compare/gouraud.png", "compare/phong.png"];
        args.extend(extra);
        let out = shadelab(&dir, &args);
        assert!(
            out.status.code().is_some_and(|c| c <= 2),
            "{}",
            text(&out.stderr)
        );
        text(&out.stdout)
            .lines()
            .next()
            .unwrap_or_default()
            .to_string()
    };
    let all = diff(&[]);
    assert!(
        all.contains("2304 of 2304 pixels counted (every pixel;"),
        "{all}"
    );
    let masked = diff(&["--mask-background", "auto"]);
    assert!(masked.contains("left out, as compare does"), "{masked}");
    assert_eq!(
        counted(&masked, " of "),
        compare_count,
        "{masked} / {summary}"
    );
}

/// The Mach-band figure on a surface: under flat shading the middle row
/// of the cylinder is a few flat steps (one per visible slice), under
/// Gouraud a ramp of many levels.
#[test]
fn the_mach_band_cylinder_is_flat_steps_under_flat_shading() {
    use shadelab::compare::figures::{catalogue, Source};
    let figures = catalogue(128, 128);
    let figure = figures
        .iter()
        .find(|f| f.name == "mach-bands-cylinder")
        .expect("the figure");
    let levels = |panel: usize| {
        let Source::Render { scene, model } = &figure.panels[panel].source else {
            panic!("panel {panel} is a render");
        };
        let settings = shadelab::RenderSettings {
            width: 128,
            height: 128,
            shading: *model,
            ..Default::default()
        };
        let image = shadelab::render(scene, &settings).expect("a render");
        let background = image.pixel(0, 64)[..3].to_vec();
        let mut row: Vec<u8> = (0..128)
            .map(|x| image.pixel(x, 64))
            .filter(|p| p[..3] != background[..])
            .map(|p| p[0])
            .collect();
        assert!(row.len() > 60, "the cylinder spans the row");
        row.dedup();
        row.len()
    };
    let (flat, gouraud) = (levels(0), levels(1));
    assert!((3..=9).contains(&flat), "flat: {flat} levels along the row");
    assert!(gouraud > 3 * flat, "gouraud: {gouraud} levels, flat {flat}");
}

/// A model framed automatically gets clip planes fitted to the framed eye;
/// `--eye` moving the camera closer must not cut the model off with them.
/// A 2x2 square at z = 0 seen from 2 units away fills the 40-degree view
/// (its half-angle is 26.6 degrees); the framed near plane (about 2.4 from
/// the eye, for a framing distance of about 4.6) would clip all of it.
#[test]
fn eye_moved_closer_to_a_framed_model_does_not_clip_it() {
    let dir = scratch("eye_closer");
    fs::write(
        dir.join("square.obj"),
        "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n",
    )
    .unwrap();
    shadelab_ok(
        &dir,
        &[
            "render",
            "square.obj",
            "--eye",
            "0,0,2",
            "--target",
            "0,0,0",
            "--up",
            "0,1,0",
            "-s",
            "32x32",
            "-o",
            "near.png",
        ],
    );
    // From far away the square is small: its corner pixel is the background.
    shadelab_ok(
        &dir,
        &[
            "render",
            "square.obj",
            "--eye",
            "0,0,20",
            "--target",
            "0,0,0",
            "-s",
            "32x32",
            "-o",
            "far.png",
        ],
    );
    let background = *read(&dir.join("far.png")).get_pixel(0, 0);
    let image = read(&dir.join("near.png"));
    let uncovered = image.pixels().filter(|p| **p == background).count();
    assert_eq!(
        uncovered, 0,
        "{uncovered} of 1024 pixels show the background {background:?}: the square was clipped"
    );
}
