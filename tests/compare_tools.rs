//! The comparison tools as a user runs them: `diff` exit codes, `compare`
//! on a coarse sphere, the `sweep` against the analytic sphere, `figures`
//! and its gallery. Every run has the validation layer on.

use std::fs;
use std::path::{Path, PathBuf};

mod common;

use common::command::{shadelab, shadelab_ok, text};

fn scratch(name: &str) -> PathBuf {
    common::command::scratch("compare-tools", name)
}

use image::{Rgba, RgbaImage};

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(path).expect("JSON written")).expect("valid JSON")
}

/// A 10x10 grey image; `changes` sets (x, y, added red levels).
fn grey(dir: &Path, name: &str, changes: &[(u32, u32, u8)]) -> String {
    let mut image = RgbaImage::from_pixel(10, 10, Rgba([100, 100, 100, 255]));
    for &(x, y, d) in changes {
        image.put_pixel(x, y, Rgba([100 + d, 100, 100, 255]));
    }
    image.save(dir.join(name)).expect("write test image");
    name.to_string()
}

#[test]
fn diff_exit_codes_follow_the_thresholds() {
    let dir = scratch("diff-codes");
    let a = grey(&dir, "a.png", &[]);
    // Three pixels differ: by 3, 3 and 10 levels (3 % of 100 pixels).
    let b = grey(&dir, "b.png", &[(1, 1, 3), (2, 2, 3), (3, 3, 10)]);
    let code = |extra: &[&str]| {
        let mut args = vec!["diff", a.as_str(), b.as_str()];
        args.extend_from_slice(extra);
        let out = shadelab(&dir, &args);
        (out.status.code(), text(&out.stdout), text(&out.stderr))
    };
    assert_eq!(code(&[]).0, Some(2), "any difference fails by default");
    let same = shadelab(&dir, &["diff", &a, &a]);
    assert_eq!(same.status.code(), Some(0), "{}", text(&same.stdout));
    assert!(text(&same.stdout).contains("PASS"));
    assert_eq!(
        code(&["--fail", "10"]).0,
        Some(0),
        "nothing above 10 levels"
    );
    assert_eq!(code(&["--fail", "9"]).0, Some(2), "one pixel above 9");
    assert_eq!(
        code(&["--fail", "2", "--failpercent", "3"]).0,
        Some(0),
        "3 % allowed"
    );
    assert_eq!(code(&["--fail", "2", "--failpercent", "2.9"]).0, Some(2));
    assert_eq!(
        code(&["--fail", "2", "--failpercent", "5", "--hardfail", "9"]).0,
        Some(2),
        "hardfail overrides the allowed share"
    );
    let (status, stdout, _) = code(&["--fail", "10", "--warn", "3"]);
    assert_eq!(status, Some(1), "{stdout}");
    assert!(stdout.contains("WARN"));
    assert_eq!(
        code(&["--fail", "10", "--warn", "3", "--warnpercent", "1"]).0,
        Some(0)
    );
    assert_eq!(
        code(&["--fail", "10", "--warn", "3", "--warnpercent", "0.9"]).0,
        Some(1)
    );

    let small = RgbaImage::from_pixel(10, 9, Rgba([100, 100, 100, 255]));
    small.save(dir.join("small.png")).unwrap();
    let (status, _, stderr) = {
        let out = shadelab(&dir, &["diff", &a, "small.png"]);
        (out.status.code(), text(&out.stdout), text(&out.stderr))
    };
    assert_eq!(status, Some(3));
    assert!(
        stderr.contains("10x10") && stderr.contains("10x9"),
        "{stderr}"
    );

    let out = shadelab(&dir, &["diff", &a, "missing.png"]);
    assert_eq!(out.status.code(), Some(4));
    assert!(
        text(&out.stderr).contains("missing.png"),
        "{}",
        text(&out.stderr)
    );
    fs::write(dir.join("garbage.png"), b"not a png").unwrap();
    let out = shadelab(&dir, &["diff", "garbage.png", &a]);
    assert_eq!(out.status.code(), Some(4));
    assert!(text(&out.stderr).contains("garbage.png"));

    // A usage mistake is clap's exit status 2, with a usage message.
    let out = shadelab(&dir, &["diff", &a, &b, "--failpercent", "200"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("percentage"),
        "{}",
        text(&out.stderr)
    );

    // Maps and JSON on request.
    shadelab_ok(
        &dir,
        &[
            "diff",
            &a,
            &b,
            "--out-dir",
            "maps",
            "--json",
            "d.json",
            "--fail",
            "20",
        ],
    );
    assert!(dir.join("maps/diff.png").is_file() && dir.join("maps/flip.png").is_file());
    let j = json(&dir.join("d.json"));
    assert_eq!(j["verdict"], "PASS");
    assert_eq!(j["metrics"]["max_difference"], 10);
    assert_eq!(j["metrics"]["max_at"], serde_json::json!([3, 3]));
}

#[test]
fn diff_verdict_names_the_threshold_and_the_json_records_it() {
    let dir = scratch("diff-verdict");
    let a = grey(&dir, "a.png", &[]);
    // Three pixels differ: by 3, 3 and 10 levels (3 % of 100 pixels).
    let b = grey(&dir, "b.png", &[(1, 1, 3), (2, 2, 3), (3, 3, 10)]);
    let run = |extra: &[&str]| {
        let mut args = vec!["diff", a.as_str(), b.as_str()];
        args.extend_from_slice(extra);
        text(&shadelab(&dir, &args).stdout)
    };
    let out = run(&["--fail", "2", "--failpercent", "5", "--hardfail", "8"]);
    assert!(
        out.contains(
            "FAIL: --hardfail: the largest difference, 10 levels, is 2 over the 8 allowed"
        ),
        "{out}"
    );
    let out = run(&["--fail", "2", "--failpercent", "1"]);
    assert!(
        out.contains("FAIL: --failpercent: 3.000 % of pixels differ by more than 2 levels, 2.000 points over the 1 % allowed"),
        "{out}"
    );
    let out = run(&["--fail", "10", "--warn", "2", "--warnpercent", "0.5"]);
    assert!(out.contains("WARN: --warnpercent: 3.000 %"), "{out}");

    shadelab(
        &dir,
        &[
            "diff",
            &a,
            &b,
            "--fail",
            "2",
            "--failpercent",
            "1",
            "--json",
            "v.json",
            "--flip",
            "off",
        ],
    );
    let j = json(&dir.join("v.json"));
    assert_eq!(j["verdict"], "FAIL");
    assert!(j["reason"].as_str().unwrap().starts_with("--failpercent"));
    assert_eq!(j["thresholds"]["fail"], 2.0);
    assert_eq!(j["thresholds"]["fail_percent"], 1.0);
    assert_eq!(j["thresholds"]["hard_fail"], serde_json::Value::Null);
    assert_eq!(j["percent_over_fail"], 3.0);
    // --flip off: no FLIP, and the JSON says so with null.
    assert_eq!(j["flip"], serde_json::Value::Null);
}

#[test]
fn diff_refuses_what_it_would_silently_change() {
    let dir = scratch("diff-refused");
    let a = grey(&dir, "a.png", &[]);
    let refused = |b: &str, why: &str| {
        let out = shadelab(&dir, &["diff", &a, b]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(4), "{b}: {stderr}");
        assert!(stderr.contains(b) && stderr.contains(why), "{b}: {stderr}");
    };
    // 16 bits: two images differing by 1/65535 would compare equal at 8.
    image::ImageBuffer::<image::Rgba<u16>, _>::from_pixel(
        10,
        10,
        image::Rgba([25_700, 25_700, 25_700, 65_535]),
    )
    .save(dir.join("deep.png"))
    .unwrap();
    refused("deep.png", "16-bit");
    // An animated PNG: only its first frame would be compared.
    let frames = vec![
        RgbaImage::from_pixel(10, 10, Rgba([100, 100, 100, 255])),
        RgbaImage::from_pixel(10, 10, Rgba([0, 0, 0, 255])),
    ];
    shadelab::animation::encode::write_animation(&dir.join("moving.png"), &frames, 10).unwrap();
    refused("moving.png", "animated PNG (2 frames)");
    fs::create_dir_all(dir.join("folder.png")).unwrap();
    refused("folder.png", "is a folder");
}

/// Measured on lavapipe, default scene with a 12x8 sphere at 256x256:
/// gouraud vs phong max 191 levels, RMSE 26.8, 81 % of object pixels over
/// 1 level, FLIP mean 0.17 (at 512x512: 191, 26.8, 81 %, 0.16).
#[test]
fn compare_on_a_coarse_sphere_measures_gouraud_against_phong() {
    let dir = scratch("compare-coarse");
    let out = shadelab_ok(
        &dir,
        &[
            "compare",
            "--mesh",
            "uv-sphere:12x8",
            "--size",
            "256x256",
            "--json",
            "m.json",
            "--html",
            "--highlight",
        ],
    );
    let stdout = text(&out.stdout);
    assert!(stdout.contains("gouraud vs phong"), "{stdout}");
    let j = json(&dir.join("m.json"));
    let pair = &j["pairs"][0];
    assert_eq!(pair["test"], "gouraud");
    assert_eq!(pair["reference"], "phong");
    let m = &pair["metrics"];
    let max = m["max_difference"].as_u64().unwrap();
    let rmse = m["rmse"].as_f64().unwrap();
    let over1 = m["over"][0]["percent"].as_f64().unwrap();
    let flip = pair["flip"]["mean"].as_f64().unwrap();
    eprintln!("coarse sphere: max {max}, RMSE {rmse:.3}, >1 {over1:.2} %, FLIP {flip:.4}");
    assert!(max >= 150, "max {max}");
    assert!(rmse >= 15.0, "RMSE {rmse}");
    assert!(over1 >= 50.0, "over 1 level {over1} %");
    assert!(flip >= 0.08, "FLIP mean {flip}");
    // The mask left the shared background out.
    assert!(m["masked_pixels"].as_u64().unwrap() > 20_000);
    for file in [
        "gouraud.png",
        "phong.png",
        "side-by-side.png",
        "diff-gouraud-phong.png",
        "flip-gouraud-phong.png",
        "closeup-gouraud.png",
        "closeup-phong.png",
        "closeup-side-by-side.png",
        "report.html",
    ] {
        assert!(dir.join("compare").join(file).is_file(), "{file}");
    }
    // A crop of the highlight is as large as the zoom says.
    let crop = image::open(dir.join("compare/closeup-phong.png")).unwrap();
    assert_eq!(crop.width(), 4 * (256 / 6));
    // The report names both sides of its slider on the images, and its
    // close-up row shrinks to the page's width rather than overflowing it.
    let report = std::fs::read_to_string(dir.join("compare/report.html")).unwrap();
    assert!(
        report.contains("<span class=\"side left\">gouraud</span>"),
        "{report}"
    );
    assert!(
        report.contains("<span class=\"side right\">phong</span>"),
        "{report}"
    );
    let row = report
        .find("<div class=\"renders crops\">")
        .expect("a close-up row");
    assert!(report[row..].contains("closeup-phong.png"));
    assert!(report.contains(".crops figure { flex: 1 1 0; min-width: 0; }"));
}

/// A model given twice would write its files twice over; the library test
/// `an_image_contender_equal_to_the_render_reports_zero` (tests/compare_run.rs)
/// measures a render against itself instead.
#[test]
fn a_model_given_twice_is_refused() {
    let dir = scratch("compare-self");
    let out = shadelab(
        &dir,
        &["compare", "--models", "phong,phong", "--size", "32x32"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("phong is given twice"),
        "{}",
        text(&out.stderr)
    );
    assert!(!dir.join("compare/phong.png").exists());
}

#[test]
fn compare_refuses_bad_requests_clearly() {
    let dir = scratch("compare-bad");
    let out = shadelab(&dir, &["compare", "--models", "phong"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("at least two"));
    let out = shadelab(
        &dir,
        &["compare", "--size", "64x64", "--crop", "60,60,10,10"],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("60,60,10,10"),
        "{}",
        text(&out.stderr)
    );
    let out = shadelab(&dir, &["compare", "scene.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("scene.toml"));
}

/// Measured on lavapipe at 128x128 (default scene, RMSE in levels):
///
/// | mesh   | triangles | gouraud | phong |
/// |--------|-----------|---------|-------|
/// | 6x3    | 24        | 43.0    | 20.9  |
/// | 8x4    | 48        | 42.2    | 18.0  |
/// | 12x6   | 120       | 33.0    | 6.2   |
/// | 16x8   | 224       | 19.2    | 3.97  |
/// | 32x16  | 960       | 7.07    | 1.09  |
/// | 64x32  | 3968      | 2.23    | 0.42  |
/// | 128x64 | 16128     | 0.73    | 0.29  |
///
/// Phong's floor, 0.29, is the rounding to 8 bits (1/sqrt(12) = 0.289).
#[test]
fn sweep_phong_error_falls_with_tessellation_and_gouraud_is_worse() {
    let dir = scratch("sweep");
    let out = shadelab_ok(
        &dir,
        &[
            "sweep",
            "--size",
            "128x128",
            "--slices",
            "6,8,12,16,32,64,128",
        ],
    );
    eprintln!("{}", text(&out.stdout));
    let csv = fs::read_to_string(dir.join("sweep/sweep.csv")).unwrap();
    let mut gouraud = Vec::new();
    let mut phong = Vec::new();
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let rmse: f64 = f[4].parse().unwrap();
        match f[3] {
            "gouraud" => gouraud.push(rmse),
            "phong" => phong.push(rmse),
            other => panic!("unexpected model {other}"),
        }
    }
    assert_eq!((gouraud.len(), phong.len()), (7, 7));
    assert!(
        phong.windows(2).all(|w| w[1] < w[0]),
        "phong error falls at every step: {phong:?}"
    );
    assert!(phong[6] < 0.4, "phong ends below 0.4 levels: {phong:?}");
    assert!(phong[0] > 10.0, "a 6x3 sphere is far from round: {phong:?}");
    for (k, (g, p)) in gouraud.iter().zip(&phong).take(6).enumerate() {
        assert!(g > &(1.5 * p), "level {k}: gouraud {g} vs phong {p}");
    }
    for file in ["sweep.png", "sweep.svg"] {
        assert!(fs::metadata(dir.join("sweep").join(file)).unwrap().len() > 1000);
    }
    let out = shadelab(&dir, &["sweep", "--mesh", "cube"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("--mesh"));
}

/// The `src` and `href` values of a page.
fn links(html: &str) -> Vec<String> {
    let mut found = Vec::new();
    for key in ["src=\"", "href=\""] {
        for part in html.split(key).skip(1) {
            found.push(part.split('"').next().unwrap_or("").to_string());
        }
    }
    found
}

#[test]
fn figures_writes_every_file_its_gallery_lists_and_shows_what_gouraud_misses() {
    let dir = scratch("figures");
    shadelab_ok(&dir, &["figures", "--size", "160x160", "--samples", "1"]);
    let figures = dir.join("figures");
    let html = fs::read_to_string(figures.join("index.html")).unwrap();
    let listed = links(&html);
    let catalogue = shadelab::compare::figures::catalogue(160, 160);
    for figure in &catalogue {
        assert!(
            listed.contains(&format!("{}.png", figure.name)),
            "{}",
            figure.name
        );
        for i in 0..figure.panels.len() {
            let panel = format!("panels/{}", figure.panel_file(i));
            assert!(listed.contains(&panel), "{panel} listed");
        }
    }
    for file in &listed {
        assert!(!file.contains("://"), "no network references: {file}");
        let image = image::open(figures.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(image.width() > 0);
    }
    // The spot is aimed at the triangle's centroid; find it on screen.
    let spot = catalogue.iter().find(|f| f.name == "spotlight").unwrap();
    let shadelab::compare::figures::Source::Render { scene, .. } = &spot.panels[0].source else {
        panic!("the spotlight figure is rendered");
    };
    let centre = shadelab::compare::figures::SPOT_CENTRE;
    let clip = scene.camera.projection(1.0) * scene.camera.view() * centre.extend(1.0);
    let x = ((clip.x / clip.w + 1.0) * 0.5 * 160.0) as u32;
    let y = ((clip.y / clip.w + 1.0) * 0.5 * 160.0) as u32;
    let pixel = |file: &str| {
        image::open(figures.join("panels").join(file))
            .unwrap()
            .to_rgba8()
            .get_pixel(x, y)
            .0
    };
    let gouraud = pixel("spotlight-1-gouraud.png");
    let phong = pixel("spotlight-2-phong.png");
    assert_eq!(&gouraud[..3], &[0, 0, 0], "gouraud: black at the spot");
    assert!(phong[0] > 150, "phong: lit at the spot, got {phong:?}");
    texture_highlight_is_hidden_by_single_colour(&figures, &catalogue, 160);
}

/// `figures --help` names every figure the command writes, in order.
#[test]
fn figures_help_lists_every_figure() {
    let out = shadelab_ok(&scratch("figures-help"), &["figures", "--help"]);
    let help = text(&out.stdout);
    let listed: Vec<&str> = help
        .lines()
        .skip_while(|l| !l.contains("one FIGURE for each of:"))
        .skip(1)
        // A figure's line starts with its name; a description's second
        // line is indented further.
        .filter_map(|l| l.strip_prefix("  ").filter(|rest| !rest.starts_with(' ')))
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    let names: Vec<&str> = shadelab::compare::figures::catalogue(32, 32)
        .iter()
        .map(|f| f.name)
        .collect();
    assert_eq!(listed, names, "{help}");
}

/// `texture-highlight`: at the centre of the highlight, where the figure
/// puts a dark texel, the rendered panels follow docs/textures.md's rule
/// rgb = min(T.P + S, 1), evaluated here by hand from the scene's numbers
/// (no renderer code): under single colour P holds the specular term and
/// clamps to 1, so Phong draws the texel itself, and Gouraud, whose
/// interpolated P falls short of the peak, differs from it by little;
/// under separate specular S = Ks.Is = 1 is added after the texture, so
/// Phong is white and Gouraud, missing most of S, is far from it.
fn texture_highlight_is_hidden_by_single_colour(
    figures: &Path,
    catalogue: &[shadelab::compare::figures::Figure],
    size: u32,
) {
    use shadelab::compare::figures::{texture_highlight, Source};
    use shadelab::scene::LightKind;
    let figure = catalogue
        .iter()
        .find(|f| f.name == "texture-highlight")
        .unwrap();
    let Source::Render { scene, .. } = &figure.panels[1].source else {
        panic!("the texture-highlight figure is rendered");
    };
    let LightKind::Directional { direction } = scene.lights[0].kind else {
        panic!("a directional light");
    };
    // The camera looks down -Z at the unit sphere (a view without
    // rotation), so with an infinite viewer the highlight is where the
    // normal is the half vector between the light and +Z.
    assert_eq!(
        scene.camera.view().transform_vector3(glam::Vec3::Z),
        glam::Vec3::Z
    );
    let h = (direction.normalize() + glam::Vec3::Z).normalize();
    let clip = scene.camera.projection(1.0) * scene.camera.view() * h.extend(1.0);
    let x = ((clip.x / clip.w + 1.0) * 0.5 * size as f32) as u32;
    let y = ((clip.y / clip.w + 1.0) * 0.5 * size as f32) as u32;
    // P at the spot before clamping: global ambient, diffuse and specular
    // (n.h = 1) of a white light; it must reach 1 for the check below.
    let material = &scene.objects[0].material;
    let p = material.ambient * scene.options.global_ambient
        + material.diffuse * h.dot(direction.normalize())
        + material.specular;
    assert!(p.min_element() >= 1.0, "P at the spot {p}");
    let pixel = |i: usize| {
        let file = figure.panel_file(i);
        image::open(figures.join("panels").join(&file))
            .unwrap_or_else(|e| panic!("{file}: {e}"))
            .to_rgba8()
            .get_pixel(x, y)
            .0
    };
    let files: Vec<String> = (0..4).map(|i| figure.panel_file(i)).collect();
    assert_eq!(
        files,
        [
            "texture-highlight-1-single-gouraud.png",
            "texture-highlight-2-single-phong.png",
            "texture-highlight-3-separate-gouraud.png",
            "texture-highlight-4-separate-phong.png",
        ]
    );
    let [single_gouraud, single_phong, separate_gouraud, separate_phong] = [0, 1, 2, 3].map(pixel);
    let dark = texture_highlight::DARK_TEXEL;
    // Measured at 160x160, pixel (95, 61): single colour gouraud
    // [31, 40, 74], phong [38, 50, 92] (the texel); separate specular
    // gouraud [84, 91, 114], phong white.
    let panels = figures.join("panels");
    let panels = panels.display();
    let off = |a: [u8; 4], b: [u8; 4]| (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap();
    // The pixel centre is within a pixel of the spot's centre: the
    // specular term there is still above 0.95 (shininess 30), which keeps
    // P above 1 and S within 13 levels of white.
    assert!(
        off(single_phong, dark) <= 2,
        "single phong {single_phong:?} vs the texel {dark:?} ({panels})"
    );
    assert!(
        separate_phong[..3].iter().all(|&c| c >= 242),
        "separate phong {separate_phong:?} ({panels})"
    );
    let hidden = off(single_gouraud, single_phong);
    let shown = off(separate_gouraud, separate_phong);
    assert!(
        shown >= 64,
        "gouraud's error under separate specular: {shown} levels ({panels})"
    );
    assert!(
        4 * hidden <= shown,
        "gouraud's error under single colour ({hidden} levels) is not hidden beside \
         separate specular's ({shown}; {panels})"
    );
}

#[test]
fn compare_overlays_show_the_mesh_but_measure_the_plain_renders_and_profiles_plot_a_row() {
    let dir = scratch("compare-overlay-profile");
    let common = [
        "compare",
        "--mesh",
        "uv-sphere:12x8",
        "--size",
        "96",
        "--models",
        "flat,gouraud,phong",
    ];
    let run = |out: &str, extra: &[&str]| {
        let mut args: Vec<&str> = common.to_vec();
        args.extend(["--out-dir", out, "--json"]);
        let json_file = format!("{out}.json");
        args.push(&json_file);
        args.extend(extra);
        common::command::shadelab_ok(&dir, &args);
        json(&dir.join(&json_file))
    };
    let plain = run("plain", &[]);
    let overlaid = run(
        "overlaid",
        &["--overlay", "wireframe,vertices", "--profile", "row:40"],
    );
    assert_eq!(
        plain["pairs"], overlaid["pairs"],
        "the overlay changed the measurements"
    );
    let image = |sub: &str| {
        image::open(dir.join(sub).join("gouraud.png"))
            .unwrap()
            .to_rgba8()
    };
    assert_ne!(image("plain"), image("overlaid"), "no overlay drawn");
    let csv = std::fs::read_to_string(dir.join("overlaid/profile.csv")).unwrap();
    assert!(
        csv.starts_with("i,x,y,flat,gouraud,phong,analytic sphere\n"),
        "{}",
        &csv[..csv.len().min(80)]
    );
    assert_eq!(csv.lines().count(), 1 + 96);
    assert!(csv.lines().nth(49).unwrap().starts_with("48,48,40,0."));
    for file in ["profile.png", "profile.svg"] {
        assert!(dir.join("overlaid").join(file).is_file(), "{file}");
    }
    let out = common::command::shadelab(
        &dir,
        &[
            "compare",
            "--size",
            "64",
            "--profile",
            "row:64",
            "--out-dir",
            "bad",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = common::command::text(&out.stderr);
    assert!(err.contains("row 64 is outside the 64x64 image"), "{err}");
    assert!(
        !dir.join("bad/phong.png").exists(),
        "a refused run wrote images"
    );
}
