//! `shadelab bench` as a user runs it: tiny matrices (64x64, one mesh) so
//! each test takes about a second. No timing is asserted, only that the
//! numbers are there. Also the PNG settings measurement (ignored: run it
//! by hand, see `png_settings`).

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::command::{scratch, shadelab, shadelab_ok, text};
use shadelab::bench::targets::{run_targets, Target};

const TINY: [&str; 11] = [
    "bench",
    "--meshes",
    "2k",
    "--sizes",
    "64",
    "--models",
    "gouraud,phong",
    "--samples",
    "1",
    "--frames",
    "2",
];

const STAGES: [&str; 8] = [
    "prepare",
    "pipelines",
    "upload",
    "draw",
    "gpu draw",
    "readback",
    "encode",
    "frame",
];

fn args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    TINY.iter().copied().chain(extra.iter().copied()).collect()
}

#[test]
fn a_tiny_run_prints_the_device_and_a_row_per_configuration() {
    let dir = scratch("bench", "tiny");
    let out = shadelab_ok(&dir, &args(&[]));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("device: "), "{stdout}");
    assert!(
        stdout.contains("set-up, once per run: instance"),
        "{stdout}"
    );
    let lines: Vec<&str> = stdout.lines().collect();
    let header = lines
        .iter()
        .position(|l| l.starts_with("mesh"))
        .unwrap_or_else(|| panic!("a table header: {stdout}"));
    for column in ["triangles", "size", "model", "samples", "first"]
        .iter()
        .chain(&STAGES)
    {
        assert!(lines[header].contains(column), "column {column}: {stdout}");
    }
    let rows = &lines[header + 1..];
    assert_eq!(rows.len(), 2, "{stdout}");
    for (row, model) in rows.iter().zip(["gouraud", "phong"]) {
        let words: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(
            &words[..5],
            ["uv-sphere:32x33", "2,048", "64x64", model, "1"],
            "{row}"
        );
        // first + 8 stages, each a number of ms or '-' (the GPU clock).
        assert_eq!(words.len(), 5 + 1 + STAGES.len(), "{row}");
        for word in &words[5..] {
            assert!(
                *word == "-" || word.parse::<f64>().is_ok_and(|v| v >= 0.0),
                "{word} in {row}"
            );
        }
    }
    // One progress line per configuration on stderr.
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("[1/2]") && stderr.contains("[2/2]"),
        "{stderr}"
    );
}

#[test]
fn json_holds_every_configuration_with_its_stage_medians() {
    let dir = scratch("bench", "json");
    shadelab_ok(&dir, &args(&["--json", "bench.json"]));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("bench.json")).expect("bench.json"))
            .expect("valid JSON");
    let matrix = &json["matrix"];
    assert!(matrix["device"].is_string(), "{json}");
    assert!(matrix["set_up_ms"]["instance"].is_number(), "{json}");
    assert_eq!(matrix["frames"], 2);
    let configs = matrix["configurations"].as_array().expect("configurations");
    assert_eq!(configs.len(), 2);
    for (config, model) in configs.iter().zip(["gouraud", "phong"]) {
        assert_eq!(config["model"], model);
        assert_eq!(config["mesh"], "uv-sphere:32x33");
        assert_eq!(config["triangles"], 2048);
        assert_eq!(
            (&config["width"], &config["height"]),
            (&64.into(), &64.into())
        );
        assert_eq!(config["status"], "measured");
        for part in ["first_frame_ms", "median_ms"] {
            for stage in STAGES {
                let value = &config[part][stage.replace(' ', "_")];
                if stage == "gpu draw" {
                    assert!(value.is_null() || value.is_number(), "{part}.{stage}");
                } else {
                    assert!(value.as_f64().is_some_and(|v| v >= 0.0), "{part}.{stage}");
                }
            }
        }
    }
    assert!(json["targets"].is_null());
}

#[test]
fn a_configuration_the_device_refuses_is_skipped_not_fatal() {
    let dir = scratch("bench", "refused");
    let out = shadelab_ok(
        &dir,
        &[
            "bench",
            "--meshes",
            "triangle",
            "--sizes",
            "32,100000",
            "--models",
            "flat",
            "--samples",
            "1",
            "--frames",
            "1",
        ],
    );
    let stdout = text(&out.stdout);
    let row = |size: &str| {
        stdout
            .lines()
            .find(|l| l.contains(size))
            .unwrap_or_else(|| panic!("a row for {size}: {stdout}"))
            .to_string()
    };
    assert!(!row("32x32").contains("skipped"), "{stdout}");
    assert!(row("100000x100000").contains("skipped: "), "{stdout}");
}

#[test]
fn bad_filters_are_clear_errors() {
    let dir = scratch("bench", "bad");
    for (flag, value, message) in [
        ("--models", "blinn", "blinn"),
        ("--sizes", "0", "at least 1 pixel"),
        ("--sizes", "big", "WIDTHxHEIGHT"),
        ("--meshes", "3k", "2k, 100k, 1m"),
        ("--samples", "3", "powers of two"),
        ("--frames", "0", "0"),
    ] {
        let out = shadelab(&dir, &["bench", flag, value]);
        assert!(!out.status.success(), "{flag} {value} fails");
        let stderr = text(&out.stderr);
        assert!(
            stderr.contains(flag) && stderr.contains(message),
            "{flag} {value}: {stderr}"
        );
        assert!(out.stdout.is_empty(), "{flag} {value}: nothing measured");
    }
    let out = shadelab(&dir, &["bench", "--targets", "--quick"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("cannot be used with"));
    let out = shadelab(&dir, &["bench", "--json", "missing/bench.json"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("does not exist"));
}

#[test]
fn render_timings_report_the_peak_memory() {
    let dir = scratch("bench", "peak");
    let out = shadelab_ok(&dir, &["render", "--size", "32x32", "--timings"]);
    let stdout = text(&out.stdout);
    let peak = shadelab::bench::targets::parse_peak_memory(&stdout);
    if cfg!(target_os = "linux") {
        assert!(peak.is_some_and(|mib| mib > 0), "{stdout}");
    }
}

#[test]
fn targets_run_the_binary_and_clean_up_their_images() {
    let exe = Path::new(env!("CARGO_BIN_EXE_shadelab"));
    let targets = [
        Target {
            name: "small".into(),
            args: ["render", "--size", "32x32"].map(String::from).to_vec(),
            env: Vec::new(),
        },
        Target {
            name: "broken".into(),
            args: ["render", "--mesh", "nope"].map(String::from).to_vec(),
            env: Vec::new(),
        },
    ];
    let mut heard = Vec::new();
    let results = run_targets(exe, &targets, 2, &[], |t| heard.push(t.name.clone()))
        .expect("a temporary folder");
    assert_eq!(heard, ["small", "broken"]);
    assert_eq!(results[0].runs.len(), 2);
    assert!(results[0].median().is_some() && results[0].failure.is_none());
    if cfg!(target_os = "linux") {
        assert!(results[0].peak_memory_mib.is_some_and(|m| m > 0));
        // Each run's CPU time, which a render cannot do without.
        assert_eq!(results[0].cpu.len(), 2);
        assert!(results[0].cpu.iter().all(|t| !t.is_zero()));
    }
    let failure = results[1].failure.as_deref().unwrap_or_default();
    assert!(failure.contains("exit status 2"), "{failure}");
    let folder = std::env::temp_dir().join(format!("shadelab-bench-{}", std::process::id()));
    assert!(!folder.exists(), "{} is removed", folder.display());
}

/// Encode time and size of a 1024x1024 render under PNG settings, to
/// choose `output.rs`'s. The `png` crate itself offers no more than these:
/// in png 0.18 its `Fastest` is fdeflate with the Up filter (`Fast` + `Up`
/// here) and its `Fast` is fdeflate with adaptive filtering (measured
/// directly, they took the same time as the rows here). Run by hand (a
/// measurement, not a test):
///
///     cargo test --release --test bench png_settings -- --ignored --nocapture
#[test]
#[ignore = "a measurement; run by hand with --ignored --nocapture"]
fn png_settings() {
    use image::codecs::png::{CompressionType as C, FilterType as F, PngEncoder};
    use image::{ExtendedColorType, ImageEncoder};
    use shadelab::gpu::{RenderSettings, RenderedImage};
    use shadelab::scene::{MeshSpec, Scene};
    use shadelab::shading::ShadingModel;

    let mut scenes = vec![("default scene", Scene::default_scene())];
    let mut dense = Scene::default_scene();
    dense.objects[0].mesh = MeshSpec::UvSphere {
        slices: 224,
        stacks: 225,
    }
    .build()
    .expect("mesh")
    .into();
    dense.background.w = 0.0;
    scenes.push(("100k sphere, transparent", dense));
    let images: Vec<(&str, RenderedImage)> = common::with_renderer(|renderer| {
        scenes
            .iter()
            .map(|(name, scene)| {
                let settings = RenderSettings {
                    width: 1024,
                    height: 1024,
                    shading: ShadingModel::Phong,
                    overlay: Default::default(),
                    ..RenderSettings::default()
                };
                (*name, renderer.render(scene, &settings).expect("render").0)
            })
            .collect()
    });

    type Encode = Box<dyn Fn(&RenderedImage) -> Vec<u8>>;
    let via_image = |c: C, f: F| -> Encode {
        Box::new(move |im: &RenderedImage| {
            let mut out = Vec::new();
            PngEncoder::new_with_quality(&mut out, c, f)
                .write_image(&im.pixels, im.width, im.height, ExtendedColorType::Rgba8)
                .expect("encode");
            out
        })
    };
    let settings: Vec<(&str, Encode)> = vec![
        (
            "output.rs (encode_png)",
            Box::new(|im: &RenderedImage| shadelab::output::encode_png(im).expect("encode")),
        ),
        ("image Fast + Adaptive", via_image(C::Fast, F::Adaptive)),
        ("image Fast + NoFilter", via_image(C::Fast, F::NoFilter)),
        ("image Fast + Sub", via_image(C::Fast, F::Sub)),
        ("image Fast + Up", via_image(C::Fast, F::Up)),
        ("image Fast + Avg", via_image(C::Fast, F::Avg)),
        ("image Fast + Paeth", via_image(C::Fast, F::Paeth)),
        ("image Level(1) + Up", via_image(C::Level(1), F::Up)),
        ("image Level(1) + Paeth", via_image(C::Level(1), F::Paeth)),
        (
            "image Default + Adaptive",
            via_image(C::Default, F::Adaptive),
        ),
        (
            "image Uncompressed",
            via_image(C::Uncompressed, F::NoFilter),
        ),
    ];
    for (scene, image) in &images {
        let raw = image.pixels.len();
        println!(
            "\n{scene}, 1024x1024 phong, raw RGBA {} KiB; median of 15 encodes",
            raw / 1024
        );
        println!("{:<26} {:>9} {:>10} {:>7}", "setting", "ms", "KiB", "% raw");
        for (name, encode) in &settings {
            let mut times: Vec<Duration> = Vec::new();
            let mut size = 0;
            encode(image); // warm-up: allocations, caches
            for _ in 0..15 {
                let start = Instant::now();
                size = encode(image).len();
                times.push(start.elapsed());
            }
            times.sort_unstable();
            println!(
                "{name:<26} {:>9.2} {:>10} {:>7.1}",
                times[7].as_secs_f64() * 1e3,
                size / 1024,
                size as f64 * 100.0 / raw as f64
            );
        }
    }
}

/// `bench --gltf FILES`: one row per input with load, upload, texture
/// upload and draw apart; a file that fails to load is an error naming it.
#[test]
fn gltf_rows_time_each_input_by_stage() {
    let dir = scratch("bench", "gltf");
    let quad = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf/quad.glb");
    let quad = quad.to_str().expect("UTF-8 path");
    let out = shadelab_ok(&dir, &["bench", "--gltf", quad, "--runs", "1"]);
    let stdout = text(&out.stdout);
    let header = stdout.lines().next().unwrap_or_default();
    for column in [
        "read ms",
        "load ms",
        "upload ms",
        "texture up ms",
        "draw ms",
    ] {
        assert!(header.contains(column), "{stdout}");
    }
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("quad.glb") && l.contains(" 2 ")),
        "a row for the two-triangle quad: {stdout}"
    );
    let missing = shadelab(&dir, &["bench", "--gltf", "nowhere.glb"]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(text(&missing.stderr).contains("nowhere.glb"));
}

/// `bench --gltf textured-sphere`: the built-in textured row, whose
/// texture upload (a 2048x2048 image with its mipmaps) is a time, not
/// zero, and which has no file to read.
#[test]
fn the_textured_sphere_row_times_its_texture_upload() {
    let dir = scratch("bench", "gltf_textured");
    let out = shadelab_ok(&dir, &["bench", "--gltf", "textured-sphere", "--runs", "1"]);
    let stdout = text(&out.stdout);
    let header: Vec<&str> = stdout
        .lines()
        .next()
        .unwrap_or_default()
        .split("  ")
        .collect();
    let row = stdout
        .lines()
        .find(|l| l.starts_with("textured-sphere"))
        .unwrap_or_else(|| panic!("a textured-sphere row: {stdout}"));
    let cells: Vec<&str> = row.split_whitespace().collect();
    // input, triangles, read, load, load cpu, upload, texture up, draw.
    assert_eq!(cells.len(), 8, "{header:?} {row}");
    assert_eq!(cells[1], "100352", "the 100k sphere: {row}");
    assert_eq!(cells[2], "-", "nothing is read: {row}");
    let texture_ms: f64 = cells[6].parse().expect("a time");
    assert!(texture_ms > 0.0, "the texture upload is timed: {row}");
}
