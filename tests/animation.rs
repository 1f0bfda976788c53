//! Frame sequences on the command line: `render --turntable N` and
//! `--orbit-light N` with numbered frames and `--animate FILE`, and
//! `compare --orbit-light N --animate FILE`. Small images and few frames.

mod common;

use std::fs;
use std::io::BufReader;
use std::path::Path;

use common::command::{scratch, shadelab, shadelab_ok, text};

const SIZE: &str = "64x64";

/// The file names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn pixels(path: &Path) -> Vec<u8> {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
        .into_raw()
}

/// An APNG's size, play count, and each frame's pixels and delay.
struct Apng {
    size: (u32, u32),
    plays: u32,
    frames: Vec<(Vec<u8>, (u16, u16))>,
}

fn read_apng(path: &Path) -> Apng {
    let file = BufReader::new(fs::File::open(path).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let info = reader.info();
    let size = (info.width, info.height);
    let control = *info.animation_control().expect("an animated PNG");
    let mut buffer = vec![0; reader.output_buffer_size().unwrap()];
    let mut frames = Vec::new();
    for _ in 0..control.num_frames {
        let output = reader.next_frame(&mut buffer).unwrap();
        let fc = reader
            .info()
            .frame_control()
            .expect("a frame control chunk");
        frames.push((
            buffer[..output.buffer_size()].to_vec(),
            (fc.delay_num, fc.delay_den),
        ));
    }
    Apng {
        size,
        plays: control.num_plays,
        frames,
    }
}

/// A GIF's size, repeat, and each frame's width, height and delay.
struct Gif {
    size: (u16, u16),
    repeat: gif::Repeat,
    frames: Vec<(u16, u16, u16)>,
}

fn read_gif(path: &Path) -> Gif {
    let mut decoder = gif::DecodeOptions::new()
        .read_info(BufReader::new(fs::File::open(path).unwrap()))
        .unwrap();
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        frames.push((frame.width, frame.height, frame.delay));
    }
    Gif {
        size: (decoder.width(), decoder.height()),
        repeat: decoder.repeat(),
        frames,
    }
}

#[test]
fn a_turntable_writes_numbered_frames_that_start_at_the_plain_render() {
    let dir = scratch("animation", "turntable");
    let out = shadelab_ok(
        &dir,
        &["render", "--turntable", "5", "-s", SIZE, "-o", "spin.png"],
    );
    assert!(
        text(&out.stdout).contains("spin-000.png"),
        "{}",
        text(&out.stdout)
    );
    let expected: Vec<String> = (0..5).map(|i| format!("spin-00{i}.png")).collect();
    assert_eq!(names(&dir), expected);

    let frames: Vec<Vec<u8>> = expected.iter().map(|n| pixels(&dir.join(n))).collect();
    for (i, a) in frames.iter().enumerate() {
        assert_eq!(a.len(), 64 * 64 * 4);
        for (j, b) in frames.iter().enumerate().skip(i + 1) {
            assert_ne!(a, b, "frames {i} and {j} are the same image");
        }
    }
    shadelab_ok(&dir, &["render", "-s", SIZE, "-o", "plain.png"]);
    assert_eq!(frames[0], pixels(&dir.join("plain.png")));
}

#[test]
fn an_orbiting_light_as_apng_holds_the_numbered_frames_exactly() {
    let dir = scratch("animation", "orbit-apng");
    shadelab_ok(
        &dir,
        &[
            "render",
            "--orbit-light",
            "4",
            "-m",
            "gouraud",
            "--mesh",
            "uv-sphere:12x8",
            "-s",
            SIZE,
            "-o",
            "f.png",
            "--animate",
            "loop.png",
            "--fps",
            "10",
        ],
    );
    assert_eq!(
        names(&dir),
        [
            "f-000.png",
            "f-001.png",
            "f-002.png",
            "f-003.png",
            "loop.png"
        ]
    );
    let apng = read_apng(&dir.join("loop.png"));
    assert_eq!(apng.size, (64, 64));
    assert_eq!(apng.plays, 0, "loops forever");
    assert_eq!(apng.frames.len(), 4);
    for (i, (frame, delay)) in apng.frames.iter().enumerate() {
        assert_eq!(*delay, (1, 10));
        assert_eq!(
            *frame,
            pixels(&dir.join(format!("f-00{i}.png"))),
            "frame {i}"
        );
    }
    assert_ne!(apng.frames[0].0, apng.frames[1].0, "the light moves");
}

#[test]
fn a_gif_alone_with_no_frames() {
    let dir = scratch("animation", "gif-only");
    shadelab_ok(
        &dir,
        &[
            "render",
            "--turntable",
            "3",
            "-s",
            SIZE,
            "--animate",
            "spin.gif",
            "--no-frames",
        ],
    );
    assert_eq!(names(&dir), ["spin.gif"]);
    let gif = read_gif(&dir.join("spin.gif"));
    assert_eq!(gif.size, (64, 64));
    assert_eq!(gif.repeat, gif::Repeat::Infinite);
    assert_eq!(
        gif.frames,
        vec![(64, 64, 8); 3],
        "12 fps: 8 hundredths each"
    );
}

#[test]
fn compare_animates_the_models_side_by_side() {
    let dir = scratch("animation", "compare");
    let out = shadelab_ok(
        &dir,
        &[
            "compare",
            "--orbit-light",
            "3",
            "--mesh",
            "uv-sphere:12x8",
            "-s",
            SIZE,
            "--animate",
            "both.gif",
        ],
    );
    assert!(
        text(&out.stdout).contains("both.gif"),
        "{}",
        text(&out.stdout)
    );
    let gif = read_gif(&dir.join("both.gif"));
    assert_eq!(gif.frames.len(), 3);
    let (width, height) = gif.size;
    assert!(
        width > 2 * 64 && height > 64,
        "two labelled panels: {width}x{height}"
    );
    // The usual outputs, for the scene as given.
    let written = names(&dir.join("compare"));
    for file in ["gouraud.png", "phong.png", "side-by-side.png"] {
        assert!(written.iter().any(|n| n == file), "{written:?}");
    }
}

#[test]
fn bad_requests_fail_clearly_and_write_nothing() {
    let cases: &[(&str, &[&str], &str)] = &[
        ("zero", &["render", "--turntable", "0"], "from 1 to 3600"),
        (
            "huge",
            &["render", "--orbit-light", "100000"],
            "from 1 to 3600",
        ),
        (
            "not-a-number",
            &["render", "--turntable", "lots"],
            "whole number",
        ),
        (
            "both",
            &["render", "--turntable", "3", "--orbit-light", "3"],
            "cannot be used with",
        ),
        (
            "extension",
            &["render", "--turntable", "3", "--animate", "spin.webp"],
            "spin.webp",
        ),
        (
            "folder",
            &[
                "render",
                "--turntable",
                "3",
                "--animate",
                "missing/spin.gif",
            ],
            "does not exist",
        ),
        (
            "frames-folder",
            &["render", "--turntable", "3", "-o", "missing/f.png"],
            "does not exist",
        ),
        (
            "fps",
            &[
                "render",
                "--turntable",
                "3",
                "--animate",
                "a.gif",
                "--fps",
                "0",
            ],
            "frames per second",
        ),
        (
            "animate-alone",
            &["render", "--animate", "a.gif"],
            "--turntable",
        ),
        ("no-frames-alone", &["render", "--no-frames"], "--animate"),
        (
            "compare-without-animate",
            &["compare", "--orbit-light", "3"],
            "needs --animate",
        ),
        (
            "compare-extension",
            &["compare", "--orbit-light", "3", "--animate", "both.txt"],
            "both.txt",
        ),
    ];
    for (name, args, message) in cases {
        let dir = scratch("animation-refused", name);
        let mut args = args.to_vec();
        args.extend(["-s", SIZE]);
        let out = shadelab(&dir, &args);
        let stderr = text(&out.stderr);
        assert!(!out.status.success(), "{name}: {args:?} succeeded");
        assert!(stderr.contains(message), "{name}: {stderr}");
        assert!(names(&dir).is_empty(), "{name} wrote {:?}", names(&dir));
    }
}
