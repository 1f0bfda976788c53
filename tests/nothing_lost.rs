//! Nothing lost, nothing reached: the `shadelab` command under hostile
//! input and hostile conditions (docs/files.md). No output replaces an
//! input, a model reads nothing outside its folder, reads are bounded, and
//! a closed stdout, a signal, a full disk or an old output folder leave the
//! user's files as they should be.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::command::{shadelab, shadelab_ok, text};

fn scratch(name: &str) -> PathBuf {
    common::command::scratch("nothing-lost", name)
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gltf")
        .join(name)
}

/// Status 1 (or `status`), one error line containing every `expected`.
fn assert_error(out: &Output, status: i32, expected: &[&str]) {
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(status), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for e in expected {
        assert!(stderr.contains(e), "expected {e:?} in {stderr}");
    }
}

/// Names in `dir` (recursively, relative), sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p.clone());
            }
            out.push(p.strip_prefix(dir).unwrap().display().to_string());
        }
    }
    out.sort();
    out
}

fn temporaries(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|n| n.contains(".tmp-"))
        .collect()
}

/// Two small different PNGs, a.png and b.png, in `dir`.
fn two_images(dir: &Path) {
    shadelab_ok(dir, &["render", "--size", "24", "-o", "a.png"]);
    shadelab_ok(
        dir,
        &["render", "--size", "24", "--mesh", "cube", "-o", "b.png"],
    );
}

/// The tests' quad as a `.gltf` in `dir/model/` whose buffer is the file
/// `uri`; its bytes are written to `dir/model/quad.bin` and
/// `dir/outside.bin`.
fn quad_with_buffer(dir: &Path, name: &str, uri: &str) -> PathBuf {
    use base64::Engine as _;
    let mut json: serde_json::Value =
        serde_json::from_slice(&fs::read(data("quad.gltf")).unwrap()).unwrap();
    let data_uri = json["buffers"][0]["uri"].as_str().unwrap().to_string();
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(data_uri.split_once(',').unwrap().1)
        .unwrap();
    fs::create_dir_all(dir.join("model")).unwrap();
    fs::write(dir.join("model/quad.bin"), &bytes).unwrap();
    fs::write(dir.join("outside.bin"), &bytes).unwrap();
    json["buffers"][0]["uri"] = uri.into();
    let path = dir.join("model").join(name);
    fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    path
}

#[test]
fn an_output_never_overwrites_an_input() {
    let dir = scratch("overwrite");
    two_images(&dir);
    let a = fs::read(dir.join("a.png")).unwrap();
    fs::hard_link(dir.join("a.png"), dir.join("hard.png")).unwrap();
    std::os::unix::fs::symlink("a.png", dir.join("soft.png")).unwrap();
    fs::create_dir(dir.join("sub")).unwrap();
    for json in ["a.png", "hard.png", "soft.png", "sub/../a.png", "./b.png"] {
        let out = shadelab(&dir, &["diff", "a.png", "b.png", "--json", json]);
        assert_error(&out, 4, &["refusing to overwrite an input", json]);
    }
    // An input called diff.png, and the out-dir that would receive diff.png.
    fs::copy(dir.join("a.png"), dir.join("diff.png")).unwrap();
    let out = shadelab(&dir, &["diff", "diff.png", "b.png", "--out-dir", "."]);
    assert_error(&out, 4, &["diff.png", "the image A"]);
    assert_eq!(fs::read(dir.join("a.png")).unwrap(), a);
    assert_eq!(fs::read(dir.join("diff.png")).unwrap(), a);

    // compare's --json naming its own scene file, and an out-dir render
    // named like the scene's input.
    fs::write(dir.join("s.toml"), "[[object]]\nmesh = \"cube\"\n").unwrap();
    let scene = fs::read(dir.join("s.toml")).unwrap();
    let out = shadelab(
        &dir,
        &[
            "compare",
            "s.toml",
            "--size",
            "16",
            "--out-dir",
            ".",
            "--json",
            "s.toml",
        ],
    );
    assert_error(&out, 1, &["--json s.toml", "s.toml"]);
    assert_eq!(fs::read(dir.join("s.toml")).unwrap(), scene);

    // A glTF buffer is an input too: a model whose buffer file is called
    // phong.png survives `compare --out-dir` of its folder.
    let model = quad_with_buffer(&dir, "m.gltf", "phong.png");
    fs::copy(dir.join("model/quad.bin"), dir.join("model/phong.png")).unwrap();
    let buffer = fs::read(dir.join("model/phong.png")).unwrap();
    let out = shadelab(
        &dir,
        &[
            "compare",
            model.to_str().unwrap(),
            "--size",
            "16",
            "--out-dir",
            "model",
        ],
    );
    assert_error(&out, 1, &["phong.png", "the input file"]);
    assert_eq!(fs::read(dir.join("model/phong.png")).unwrap(), buffer);
    let out = shadelab(
        &dir,
        &["render", model.to_str().unwrap(), "-o", "model/phong.png"],
    );
    assert_error(&out, 1, &["phong.png"]);
    assert_eq!(fs::read(dir.join("model/phong.png")).unwrap(), buffer);

    // Two outputs that are one file.
    let out = shadelab(
        &dir,
        &[
            "render",
            "--turntable",
            "3",
            "-s",
            "16",
            "-o",
            "t.png",
            "--animate",
            "t-001.png",
        ],
    );
    assert_error(&out, 1, &["two outputs are the same file", "t-001.png"]);
    assert!(!dir.join("t-000.png").exists());
}

#[test]
fn a_models_files_stay_inside_its_folder() {
    let dir = scratch("reach");
    let ok = quad_with_buffer(&dir, "ok.gltf", "quad.bin");
    shadelab_ok(
        &dir,
        &["render", ok.to_str().unwrap(), "-s", "16", "-o", "ok.png"],
    );
    std::os::unix::fs::symlink("../outside.bin", dir.join("model/link.bin")).unwrap();
    for (name, uri, expected) in [
        ("up.gltf", "../outside.bin", "leaves the folder"),
        ("escaped.gltf", "%2e%2e/outside.bin", "leaves the folder"),
        ("passwd.gltf", "/etc/passwd", "absolute path"),
        ("link.gltf", "link.bin", "symbolic link"),
    ] {
        let model = quad_with_buffer(&dir, name, uri);
        let out = shadelab(&dir, &["render", model.to_str().unwrap(), "-o", "x.png"]);
        assert_error(&out, 1, &[name, expected, "--allow-files-under"]);
        assert!(!dir.join("x.png").exists());
    }
    // The flag widens the root explicitly.
    let up = dir.join("model/up.gltf");
    shadelab_ok(
        &dir,
        &[
            "render",
            up.to_str().unwrap(),
            "-s",
            "16",
            "--allow-files-under",
            ".",
            "-o",
            "up.png",
        ],
    );
    // A scene file's models follow the same rule, relative to it.
    fs::create_dir(dir.join("scenes")).unwrap();
    fs::write(
        dir.join("scenes/up.toml"),
        "[[object]]\ngltf = \"../model/ok.gltf\"\n",
    )
    .unwrap();
    fs::write(
        dir.join("scenes/abs.toml"),
        "[[object]]\ngltf = \"/dev/zero\"\n",
    )
    .unwrap();
    let out = shadelab(&dir, &["render", "scenes/up.toml", "-o", "x.png"]);
    assert_error(&out, 1, &["up.toml:1", "leaves the folder"]);
    let out = shadelab(&dir, &["render", "scenes/abs.toml", "-o", "x.png"]);
    assert_error(&out, 1, &["abs.toml:1", "absolute path"]);
    shadelab_ok(
        &dir,
        &[
            "render",
            "scenes/up.toml",
            "-s",
            "16",
            "--allow-files-under",
            "model",
            "-o",
            "scene.png",
        ],
    );
}

/// Runs shadelab with a deadline: a read of /dev/zero or a FIFO must not
/// hang or grow without bound.
fn shadelab_within(dir: &Path, args: &[&str], limit: Duration) -> Output {
    shadelab_within_env(dir, args, limit, &[])
}

/// [`shadelab_within`] with extra environment variables.
fn shadelab_within_env(dir: &Path, args: &[&str], limit: Duration, env: &[(&str, &str)]) -> Output {
    let mut child = Command::new(common::command::binary())
        .args(args)
        .envs(env.iter().copied())
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("shadelab {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn reads_are_bounded() {
    let dir = scratch("bounded");
    let limit = Duration::from_secs(20);
    for name in ["z.glb", "z.gltf", "z.toml"] {
        std::os::unix::fs::symlink("/dev/zero", dir.join(name)).unwrap();
        let out = shadelab_within(&dir, &["render", name, "-o", "x.png"], limit);
        assert_error(&out, 1, &[name, "character device, not a regular file"]);
    }
    let fifo = dir.join("f.gltf");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let out = shadelab_within(&dir, &["render", "f.gltf", "-o", "x.png"], limit);
    assert_error(&out, 1, &["f.gltf", "FIFO"]);
    // A scene's model that is a device, reached through an allowed folder.
    fs::write(dir.join("s.toml"), "[[object]]\ngltf = \"/dev/zero\"\n").unwrap();
    let out = shadelab_within(
        &dir,
        &[
            "render",
            "s.toml",
            "--allow-files-under",
            "/dev",
            "-o",
            "x.png",
        ],
        limit,
    );
    assert_error(&out, 1, &["s.toml", "character device"]);
    // The size limit, and the flag that moves it.
    let model = quad_with_buffer(&dir, "q.gltf", "quad.bin");
    let out = shadelab(
        &dir,
        &[
            "render",
            model.to_str().unwrap(),
            "--max-input-size",
            "100",
            "-o",
            "x.png",
        ],
    );
    assert_error(&out, 1, &["q.gltf", "over the limit of 100 bytes"]);
    two_images(&dir);
    let out = shadelab(&dir, &["diff", "a.png", "b.png", "--max-input-size", "50"]);
    assert_error(&out, 4, &["a.png", "over the limit of 50 bytes"]);
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.png")).unwrap();
    let out = shadelab_within(&dir, &["diff", "zero.png", "b.png"], limit);
    assert_error(&out, 4, &["zero.png", "character device"]);
    // A small PNG that claims 60000x60000 RGBA pixels (13 GiB decoded).
    let png = png_claiming(60_000, 60_000);
    fs::write(dir.join("huge.png"), &png).unwrap();
    let out = shadelab_within(&dir, &["diff", "huge.png", "b.png"], limit);
    assert_error(&out, 4, &["huge.png"]);
    assert!(
        text(&out.stderr).contains("60000x60000 image"),
        "{}",
        text(&out.stderr)
    );
    assert!(!dir.join("x.png").exists());
}

/// A PNG of a header and nothing else: signature, IHDR (8-bit RGBA of
/// `width` x `height`), IEND.
fn png_claiming(width: u32, height: u32) -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = !0u32;
        for &b in bytes {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 != 0 {
                    (crc >> 1) ^ 0xEDB8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }
    let chunk = |kind: &[u8], body: &[u8]| {
        let mut c = (body.len() as u32).to_be_bytes().to_vec();
        let mut typed = kind.to_vec();
        typed.extend_from_slice(body);
        c.extend_from_slice(&typed);
        c.extend_from_slice(&crc32(&typed).to_be_bytes());
        c
    };
    let mut ihdr = width.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&height.to_be_bytes());
    ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(chunk(b"IHDR", &ihdr));
    // The start of a zlib stream, so the decoder gets as far as the pixels.
    png.extend(chunk(b"IDAT", &[0x78, 0x9c, 0x03, 0x00]));
    png.extend(chunk(b"IEND", &[]));
    png
}

/// Runs shadelab with stdout a pipe whose reading end is already closed.
fn with_closed_stdout(dir: &Path, args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_or_full_stdout_is_not_a_crash() {
    let dir = scratch("stdout");
    two_images(&dir);
    for args in [
        &["info"][..],
        &["render", "-s", "16", "-o", "r.png"],
        &["render", "-s", "16", "--turntable", "2", "-o", "t.png"],
        &["compare", "-s", "16", "--out-dir", "c"],
        &["sweep", "-s", "16", "--slices", "6,8", "--out-dir", "s"],
        &[
            "bench",
            "--meshes",
            "cube",
            "--sizes",
            "16",
            "--models",
            "flat",
            "--samples",
            "1",
            "--frames",
            "1",
        ],
    ] {
        let out = with_closed_stdout(&dir, args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(141), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    }
    // diff keeps 0 to 4 for its verdicts: a closed stdout is 141 there too.
    let out = with_closed_stdout(&dir, &["diff", "a.png", "b.png"]);
    assert_eq!(out.status.code(), Some(141), "{}", text(&out.stderr));
    // A full stdout is an error with a message, said once.
    for (args, status) in [
        (&["info"][..], 1),
        (&["diff", "a.png", "a.png"], 4),
        (&["render", "--help"], 1),
        (&["--version"], 1),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .args(args)
            .current_dir(&dir)
            .stdout(fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(status), "{args:?}: {stderr}");
        assert_eq!(
            stderr.matches("No space left on device").count(),
            1,
            "{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn signals_leave_no_debris() {
    let dir = scratch("signals");
    for (signal, status) in [("TERM", 143), ("INT", 130)] {
        let frames = dir.join(signal);
        fs::create_dir(&frames).unwrap();
        let child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .args(["render", "--turntable", "400", "-s", "192", "-o"])
            .arg(frames.join("f.png"))
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Interrupt it while it writes frames.
        let start = Instant::now();
        while names(&frames).len() < 3 {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "no frames written"
            );
            std::thread::sleep(Duration::from_millis(5));
        }
        let killed = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(status), "{}", text(&out.stderr));
        assert!(temporaries(&frames).is_empty(), "{:?}", names(&frames));
        // What is left is complete frames, numbered from 0 without a gap.
        let left = names(&frames);
        assert!(!left.is_empty() && left.len() < 400);
        for (i, name) in left.iter().enumerate() {
            assert_eq!(*name, format!("f-{i:03}.png"));
            image::open(frames.join(name)).expect("a complete PNG");
        }
    }
}

#[test]
fn an_out_dir_holds_one_run() {
    let dir = scratch("out-dir");
    let common = ["--size", "32", "--mesh", "uv-sphere:8x6", "--out-dir", "o"];
    let run = |extra: &[&str]| {
        let mut args = vec!["compare"];
        args.extend(common);
        args.extend(extra);
        shadelab_ok(&dir, &args);
        names(&dir.join("o"))
    };
    let first = run(&["--html", "--highlight", "--models", "all"]);
    assert!(first.contains(&"report.html".to_string()));
    assert!(first.iter().any(|n| n.starts_with("closeup-")));
    fs::write(dir.join("o/notes.txt"), "mine").unwrap();
    let second = run(&[]);
    let expected = [
        ".shadelab-files",
        "diff-gouraud-phong.png",
        "flip-gouraud-phong.png",
        "gouraud.png",
        "notes.txt",
        "phong.png",
        "side-by-side.png",
    ];
    assert_eq!(second, expected);
    // Another command into the same folder replaces the run as a whole.
    let out = shadelab(
        &dir,
        &["sweep", "--size", "32", "--slices", "6,8", "--out-dir", "o"],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(
        names(&dir.join("o")),
        [
            ".shadelab-files",
            "notes.txt",
            "sweep.csv",
            "sweep.png",
            "sweep.svg"
        ]
    );
}

#[test]
fn a_failed_frame_sequence_names_the_frame_and_the_cause_and_leaves_no_gap() {
    let dir = scratch("frames");
    // Frame 4's name is taken by a non-empty folder: writing it fails.
    fs::create_dir_all(dir.join("f-004.png/keep")).unwrap();
    let out = shadelab(
        &dir,
        &["render", "--turntable", "10", "-s", "32", "-o", "f.png"],
    );
    assert_error(&out, 1, &["f-004.png"]);
    let stderr = text(&out.stderr);
    assert!(!stderr.contains("writer thread"), "{stderr}");
    // The cause, said once.
    assert_eq!(stderr.matches("(os error").count(), 1, "{stderr}");
    let mut left = names(&dir);
    left.retain(|n| !n.starts_with("f-004.png"));
    assert_eq!(left, ["f-000.png", "f-001.png", "f-002.png", "f-003.png"]);
}

/// A small tmpfs mounted for one test, unmounted when dropped.
struct SmallDisk(PathBuf);

impl SmallDisk {
    /// `None` where mounting is not allowed (not root, or in a container
    /// without the capability).
    fn mount(path: &Path, size: &str) -> Option<SmallDisk> {
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(path)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| SmallDisk(path.to_path_buf()))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_during_a_turntable_is_reported_as_such() {
    let dir = scratch("full-disk");
    let disk = dir.join("disk");
    fs::create_dir(&disk).unwrap();
    // 192x192 frames are 10 to 22 KB: 60 KB fill up within a few frames.
    let Some(mounted) = SmallDisk::mount(&disk, "60k") else {
        eprintln!(
            "skipped: cannot mount a tmpfs here (needs root); the folder test covers the rest"
        );
        return;
    };
    let out = shadelab(
        &dir,
        &[
            "render",
            "--turntable",
            "10",
            "-s",
            "192",
            "-o",
            "disk/spin.png",
        ],
    );
    let left = names(&disk);
    drop(mounted);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(
        stderr.matches("No space left on device").count(),
        1,
        "{stderr}"
    );
    assert!(!stderr.contains("writer thread"), "{stderr}");
    // The frame named is the first one missing; all before it are there.
    let written = left.len();
    assert!(written > 0 && written < 10, "{left:?}");
    for (i, name) in left.iter().enumerate() {
        assert_eq!(*name, format!("spin-{i:03}.png"), "{left:?}");
    }
    assert!(
        stderr.contains(&format!("spin-{written:03}.png")),
        "names frame {written}: {stderr}"
    );
}

#[test]
fn negative_numbers_are_values() {
    let dir = scratch("negative");
    for (args, expected) in [
        (&["render", "--fov", "-5"][..], "field of view"),
        (&["render", "--background", "-1,0,0"], "background"),
        (&["render", "--crease-angle", "-1"], "0 to 180"),
        (
            &["render", "--eye", "-1,0,3", "--fov", "-5"],
            "field of view",
        ),
        (&["render", "--global-ambient", "-0.5"], "negative"),
        (&["compare", "--crop", "-1,0,4,4"], "-1,0,4,4"),
        (&["diff", "a.png", "b.png", "--fail", "-1"], "levels >= 0"),
        (
            &["diff", "a.png", "b.png", "--failpercent", "-1"],
            "percentage",
        ),
    ] {
        let out = shadelab(&dir, args);
        let stderr = text(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(
            !stderr.contains("-- -"),
            "{args:?}: clap's advice: {stderr}"
        );
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    assert!(names(&dir).is_empty());
}

#[test]
fn checks_come_before_work() {
    let dir = scratch("early");
    let quick = |args: &[&str]| {
        let start = Instant::now();
        let out = shadelab(&dir, args);
        (out, start.elapsed())
    };
    // A crop outside the image fails before anything is rendered.
    let (out, _) = quick(&[
        "compare",
        "--size",
        "64",
        "--crop",
        "60,60,10,10",
        "--out-dir",
        "c",
    ]);
    assert_error(&out, 1, &["60,60,10,10", "64x64"]);
    assert!(!dir.join("c").exists() || names(&dir.join("c")).iter().all(|n| !n.ends_with(".png")));
    // An unwritable --json or --animate (its folder is a file).
    fs::write(dir.join("file"), "").unwrap();
    let (out, _) = quick(&["bench", "--quick", "--json", "file/b.json"]);
    assert_error(&out, 1, &["file/b.json"]);
    let (out, _) = quick(&[
        "compare",
        "-s",
        "16",
        "--out-dir",
        "c",
        "--json",
        "file/c.json",
    ]);
    assert_error(&out, 1, &["file/c.json"]);
    assert!(!dir.join("c").exists() || names(&dir.join("c")).iter().all(|n| !n.ends_with(".png")));
    let (out, _) = quick(&[
        "render",
        "--turntable",
        "4",
        "-s",
        "16",
        "-o",
        "t.png",
        "--animate",
        "file/a.gif",
    ]);
    assert_error(&out, 1, &["file/a.gif"]);
    assert!(!dir.join("t-000.png").exists());
    // Flags the input cannot use.
    for (args, expected) in [
        (&["render", "--camera-index", "0"][..], "--camera-index"),
        (&["render", "--gltf-scene", "1"], "--gltf-scene"),
        (&["compare", "--camera-index", "0"], "--camera-index"),
    ] {
        let (out, _) = quick(args);
        assert_error(&out, 1, &[expected, "glTF"]);
    }
    let (out, _) = quick(&["render", "--allow-files-under", "no-such-folder"]);
    assert_error(&out, 1, &["no-such-folder", "no such folder"]);
    fs::write(dir.join("s.toml"), "[[object]]\nmesh = \"cube\"\n").unwrap();
    let (out, _) = quick(&["render", "s.toml", "--gltf-scene", "0"]);
    assert_error(&out, 1, &["--gltf-scene", "s.toml"]);
    for args in [
        &["compare", "--models", "gouraud,gouraud"][..],
        &["sweep", "--models", "phong,flat,phong"],
        &["compare", "--mask-background", "--no-mask-background"],
        &["render", "--device", ""],
    ] {
        let (out, _) = quick(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
    assert!(!dir.join("shadelab.png").exists());
}

#[test]
fn help_is_true() {
    let dir = scratch("help");
    let help = |command: &str| text(&shadelab_ok(&dir, &[command, "--help"]).stdout);
    // Every file the help of any command cites exists.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for command in ["render", "compare", "diff", "sweep", "figures", "bench"] {
        let text = help(command);
        for word in text.split_whitespace() {
            if word.starts_with("assets/") {
                assert!(root.join(word).exists(), "{command} --help cites {word}");
            }
        }
    }
    let sweep = help("sweep");
    assert!(!sweep.contains("scene file"), "{sweep}");
    let compare = help("compare");
    let scene = compare
        .split("[SCENE]")
        .nth(2)
        .and_then(|s| s.split("Options:").next())
        .unwrap_or_default()
        .to_string();
    assert!(scene.contains("glTF"), "{scene}");
    // The defaults shown are the built-in scene's.
    let render = help("render");
    let camera = shadelab::scene::Camera::default();
    let background = shadelab::scene::Scene::default_scene().background;
    let v = |v: &[f32]| v.iter().map(f32::to_string).collect::<Vec<_>>().join(",");
    for (flag, default) in [
        ("--eye", v(&camera.eye.to_array())),
        ("--fov", camera.fov_y_degrees.to_string()),
        ("--background", v(&background.to_array())),
    ] {
        let section = render
            .split(&format!("{flag} <"))
            .nth(1)
            .unwrap()
            .split("\n\n")
            .next()
            .unwrap()
            .to_string();
        assert!(section.contains("[default:"), "{flag}: {section}");
        assert!(section.contains(&default), "{flag}: {default} in {section}");
    }
}

/// The manifest's entries: the names it lists, sorted.
fn manifest_names(dir: &Path) -> Vec<String> {
    let text = fs::read_to_string(dir.join(".shadelab-files")).unwrap_or_default();
    let mut listed: Vec<String> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| l.splitn(5, ' ').nth(4).map(String::from))
        .collect();
    listed.sort();
    listed
}

/// The regular files in `dir` (recursively, relative), but the manifest.
fn files_on_disk(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|n| dir.join(n).is_file() && n != ".shadelab-files")
        .collect()
}

#[test]
fn an_out_dir_never_removes_an_input_of_the_run() {
    let dir = scratch("own-inputs");
    let small = ["--size", "24", "--mesh", "uv-sphere:8x6"];
    let mut compare = vec!["compare", "--out-dir", "c"];
    compare.extend(small);
    shadelab_ok(&dir, &compare);
    let gouraud = fs::read(dir.join("c/gouraud.png")).unwrap();
    let phong = fs::read(dir.join("c/phong.png")).unwrap();
    // diff measures two images of the last run into the same folder.
    let out = shadelab(
        &dir,
        &["diff", "c/gouraud.png", "c/phong.png", "--out-dir", "c"],
    );
    assert!(
        out.status.code().is_some_and(|c| c <= 2),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(fs::read(dir.join("c/gouraud.png")).unwrap(), gouraud);
    assert_eq!(fs::read(dir.join("c/phong.png")).unwrap(), phong);
    assert!(dir.join("c/diff.png").is_file());
    // A later run clears them: they stayed listed.
    shadelab_ok(
        &dir,
        &["sweep", "--size", "24", "--slices", "6", "--out-dir", "c"],
    );
    assert!(!dir.join("c/gouraud.png").exists());
    assert!(!dir.join("c/diff.png").exists());
    // sweep then diff of its plot.
    let plot = fs::read(dir.join("c/sweep.png")).unwrap();
    let out = shadelab(
        &dir,
        &["diff", "c/sweep.png", "c/sweep.png", "--out-dir", "c"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(fs::read(dir.join("c/sweep.png")).unwrap(), plot);
    // A scene whose texture is an image of the last run in the out-dir.
    shadelab_ok(&dir, &compare);
    fs::write(
        dir.join("s.toml"),
        "[[object]]\nmesh = \"uv-sphere:8x6\"\ntexture = { image = \"c/gouraud.png\" }\n",
    )
    .unwrap();
    let gouraud = fs::read(dir.join("c/gouraud.png")).unwrap();
    shadelab_ok(
        &dir,
        &[
            "compare",
            "s.toml",
            "--size",
            "24",
            "--models",
            "flat,phong",
            "--out-dir",
            "c",
        ],
    );
    assert_eq!(fs::read(dir.join("c/gouraud.png")).unwrap(), gouraud);
}

#[test]
fn a_planted_link_does_not_redirect_a_write() {
    let dir = scratch("planted");
    two_images(&dir);
    fs::write(dir.join("victim.txt"), b"the user's").unwrap();
    for _ in 0..5 {
        let mut child = Command::new(common::command::binary())
            .args(["diff", "a.png", "b.png", "--json", "out.json"])
            .current_dir(&dir)
            .env("SHADELAB_VALIDATION", "1")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Links at every name a predictable scheme would use next.
        let pid = child.id();
        for n in 0..8 {
            let _ = std::os::unix::fs::symlink(
                dir.join("victim.txt"),
                dir.join(format!(".out.json.tmp-{pid}-{n}")),
            );
        }
        let _ = child.wait();
        assert_eq!(fs::read(dir.join("victim.txt")).unwrap(), b"the user's");
        for e in fs::read_dir(&dir).unwrap().flatten() {
            if e.file_name().to_string_lossy().contains(".tmp-") {
                fs::remove_file(e.path()).unwrap();
            }
        }
    }
    let json = fs::read_to_string(dir.join("out.json")).unwrap();
    assert!(json.contains("\"verdict\""), "{json}");
}

#[test]
fn special_files_are_written_in_place_never_replaced() {
    use std::os::unix::fs::FileTypeExt as _;
    let dir = scratch("special");
    two_images(&dir);
    // A FIFO: the JSON (the PNG) goes through it, and it stays a FIFO.
    for (fifo, args) in [
        (
            "j.fifo",
            &["diff", "a.png", "b.png", "--json", "j.fifo"][..],
        ),
        ("r.png", &["render", "--size", "16", "-o", "r.png"][..]),
    ] {
        let fifo = dir.join(fifo);
        assert!(Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || fs::read(fifo).unwrap())
        };
        // A writer of our own, held while shadelab runs: the reader is
        // open before shadelab starts and ends when the last writer
        // closes, whether or not shadelab wrote into the FIFO (a build
        // that replaces the FIFO makes this test fail, not hang).
        use std::os::unix::fs::OpenOptionsExt as _;
        let ours = loop {
            match fs::OpenOptions::new()
                .write(true)
                .custom_flags(libc::O_NONBLOCK)
                .open(&fifo)
            {
                Ok(f) => break f,
                Err(_) => std::thread::sleep(Duration::from_millis(10)),
            }
        };
        let out = shadelab(&dir, args);
        drop(ours);
        let got = reader.join().unwrap();
        assert!(
            out.status.code().is_some_and(|c| c <= 2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(
            got.len() > 8,
            "{args:?}: {} bytes through the FIFO",
            got.len()
        );
        assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    }
    // A link to the process's stdout: the JSON comes out on stdout and the
    // link stays a link.
    std::os::unix::fs::symlink("/proc/self/fd/1", dir.join("stdout.json")).unwrap();
    let out = shadelab(&dir, &["diff", "a.png", "b.png", "--json", "stdout.json"]);
    assert!(
        text(&out.stdout).contains("\"verdict\""),
        "{}",
        text(&out.stderr)
    );
    assert!(fs::symlink_metadata(dir.join("stdout.json"))
        .unwrap()
        .file_type()
        .is_symlink());
    // A character device of our own (root only: the system's /dev/null is
    // not put at risk by this test).
    let made = |name: &str| {
        Command::new("mknod")
            .arg(dir.join(name))
            .args(["c", "1", "3"])
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    if made("null") && made("null.png") {
        let char_device = |name: &str| {
            fs::symlink_metadata(dir.join(name))
                .unwrap()
                .file_type()
                .is_char_device()
        };
        let out = shadelab(&dir, &["diff", "a.png", "b.png", "--json", "null"]);
        assert!(
            out.status.code().is_some_and(|c| c <= 2),
            "{}",
            text(&out.stderr)
        );
        assert!(char_device("null"));
        let out = shadelab(&dir, &["render", "--size", "16", "-o", "null.png"]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        assert!(char_device("null.png"));
    }
    // In an out-dir, a FIFO where a file would go is refused before any
    // work and left as it is.
    fs::create_dir(dir.join("o")).unwrap();
    assert!(Command::new("mkfifo")
        .arg(dir.join("o/diff.png"))
        .status()
        .unwrap()
        .success());
    let out = shadelab(&dir, &["diff", "a.png", "b.png", "--out-dir", "o"]);
    assert_error(&out, 4, &["o/diff.png", "not a regular file"]);
    assert!(fs::symlink_metadata(dir.join("o/diff.png"))
        .unwrap()
        .file_type()
        .is_fifo());
}

#[test]
fn profile_outputs_are_guarded_and_listed() {
    let dir = scratch("profile");
    let common = ["--size", "24", "--mesh", "uv-sphere:8x6", "--out-dir", "c"];
    let mut with_profile = vec!["compare", "--profile", "row:12"];
    with_profile.extend(common);
    shadelab_ok(&dir, &with_profile);
    for f in ["profile.png", "profile.svg", "profile.csv"] {
        assert!(dir.join("c").join(f).is_file(), "{f}");
    }
    // A later run without --profile removes them.
    let mut plain = vec!["compare"];
    plain.extend(common);
    shadelab_ok(&dir, &plain);
    assert!(!dir.join("c/profile.png").exists());
    // A scene texture called profile.png in the out-dir is an input.
    fs::copy(dir.join("c/phong.png"), dir.join("c/profile.png")).unwrap();
    let texture = fs::read(dir.join("c/profile.png")).unwrap();
    fs::write(
        dir.join("s.toml"),
        "[[object]]\nmesh = \"uv-sphere:8x6\"\ntexture = { image = \"c/profile.png\" }\n",
    )
    .unwrap();
    let mut scene = vec!["compare", "s.toml", "--profile", "row:12"];
    scene.extend(common);
    let out = shadelab(&dir, &scene);
    assert_error(&out, 1, &["refusing to overwrite an input", "profile.png"]);
    assert_eq!(fs::read(dir.join("c/profile.png")).unwrap(), texture);
}

#[test]
fn every_file_a_command_writes_is_in_its_manifest() {
    let dir = scratch("every-write");
    two_images(&dir);
    let runs: [&[&str]; 4] = [
        &[
            "compare",
            "--size",
            "24",
            "--mesh",
            "uv-sphere:8x6",
            "--models",
            "all",
            "--html",
            "--highlight",
            "--profile",
            "row:12",
            "--out-dir",
            "o",
        ],
        &["diff", "a.png", "b.png", "--out-dir", "o"],
        &["sweep", "--size", "24", "--slices", "6,8", "--out-dir", "o"],
        &["figures", "--size", "24x24", "--out-dir", "o"],
    ];
    for args in runs {
        let out = shadelab(&dir, args);
        assert!(
            out.status.code().is_some_and(|c| c <= 2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        let o = dir.join("o");
        assert_eq!(files_on_disk(&o), manifest_names(&o), "{args:?}");
        assert!(!files_on_disk(&o).is_empty());
    }
}

#[test]
fn writes_go_through_the_output_module() {
    // Every file shadelab writes goes through src/output.rs (atomic,
    // exclusive temporary files, special files in place) and, in an
    // output folder, through src/cli/out_dir.rs (guard and manifest); this
    // finds any other write in the sources (tests excepted).
    let allowed = [
        "src/output.rs",
        "src/folder.rs",
        "src/cli/out_dir.rs",
        "src/input.rs",
    ];
    let calls = [
        "fs::write(",
        "File::create(",
        "OpenOptions::new()",
        "fs::rename(",
        "fs::copy(",
        "remove_file(",
        "create_new(",
        "libc::open",
        "libc::unlink",
    ];
    // The sources of another checkout can be scanned instead, to see the
    // test fail on the code before a fix.
    let root = std::env::var_os("SHADELAB_TEST_SOURCES")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    let root = root.as_path();
    let mut stack = vec![root.join("src")];
    let mut found = Vec::new();
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let relative = p.strip_prefix(root).unwrap().display().to_string();
            if !relative.ends_with(".rs") || allowed.contains(&relative.as_str()) {
                continue;
            }
            let source = fs::read_to_string(&p).unwrap();
            let code = source.split("#[cfg(test)]").next().unwrap_or("");
            for call in calls {
                if code.contains(call) {
                    found.push(format!("{relative}: {call}"));
                }
            }
            if relative.starts_with("src/cli/") {
                let writes = path_writes(code);
                let allowed = single_file_writes(&relative);
                if writes != allowed {
                    found.push(format!(
                        "{relative}: {writes} writes by path ({allowed} allowed: the \
                         single-file outputs; an out-dir file goes through OutDir)"
                    ));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "writes outside the output module: {found:#?}"
    );
}

/// Calls in `code` of the writers that take a path (`write_bytes(path,
/// ..)`, `write_png`, and compare's `save_rgb`/`save_rgba`), not the
/// out-dir's methods of the same names (`out.write_bytes(name, ..)`) and
/// not their definitions.
fn path_writes(code: &str) -> usize {
    let mut count = 0;
    for name in ["write_bytes(", "write_png(", "save_rgb(", "save_rgba("] {
        for (at, _) in code.match_indices(name) {
            let before = code[..at].trim_end_matches(|c: char| c.is_alphanumeric() || c == '_');
            let whole = before.len() == at;
            let method = before.ends_with('.');
            let definition = before.ends_with("fn ");
            if whole && !method && !definition {
                count += 1;
            }
        }
    }
    count
}

/// The writes by path a command's module may make: each writes one file a
/// flag names (`-o`, `--json`), never one of an output folder.
fn single_file_writes(relative: &str) -> usize {
    match relative {
        // -o FILE
        "src/cli/render.rs" => 1,
        // --json FILE
        "src/cli/compare.rs" | "src/cli/diff.rs" | "src/cli/bench.rs" => 1,
        _ => 0,
    }
}

#[test]
fn a_panels_folder_that_is_a_link_is_refused() {
    let dir = scratch("panels-link");
    fs::create_dir_all(dir.join("o")).unwrap();
    fs::create_dir_all(dir.join("elsewhere")).unwrap();
    std::os::unix::fs::symlink("../elsewhere", dir.join("o/panels")).unwrap();
    let out = shadelab(&dir, &["figures", "--size", "24x24", "--out-dir", "o"]);
    assert_error(&out, 1, &["o/panels", "symbolic link"]);
    assert!(names(&dir.join("elsewhere")).is_empty());
}

/// Runs `shadelab ARGS` in `dir` and returns its exit status, its stderr
/// and its peak resident memory in KiB (from `wait4`, for this child
/// alone).
// The child is waited for by `wait4`, which std's lint cannot see.
#[allow(clippy::zombie_processes)]
fn shadelab_peak(dir: &Path, args: &[&str]) -> (Option<i32>, String, u64) {
    use std::io::Read as _;
    let mut child = Command::new(common::command::binary())
        .args(args)
        .current_dir(dir)
        .env("SHADELAB_VALIDATION", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value for wait4 to fill.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: the pid is this test's own child, not yet waited for; the
    // pointers are to live locals.
    let pid = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert!(pid > 0, "wait4 failed");
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    (code, reader.join().unwrap(), usage.ru_maxrss as u64)
}

/// An 8x8 RGBA PNG whose iCCP chunk holds a `profile_bytes` profile of
/// zeros (a few hundred kilobytes compressed).
fn png_with_profile(profile_bytes: usize) -> Vec<u8> {
    let mut info = png::Info::with_size(8, 8);
    info.color_type = png::ColorType::Rgba;
    info.bit_depth = png::BitDepth::Eight;
    info.icc_profile = Some(vec![0u8; profile_bytes].into());
    let mut bytes = Vec::new();
    let mut writer = png::Encoder::with_info(&mut bytes, info)
        .unwrap()
        .write_header()
        .unwrap();
    writer.write_image_data(&[200; 8 * 8 * 4]).unwrap();
    writer.finish().unwrap();
    bytes
}

fn textured_scene(dir: &Path, name: &str, textures: &[&str]) {
    let mut text = String::new();
    for (i, t) in textures.iter().enumerate() {
        text.push_str(&format!(
            "[[object]]\nmesh = \"uv-sphere:8x6\"\ntransform = [{{ translate = [{}, 0, 0] }}]\n\
             texture = {{ image = \"{t}\" }}\n",
            i as f32 * 0.5
        ));
    }
    fs::write(dir.join(name), text).unwrap();
}

#[test]
fn one_budget_for_everything_a_run_decodes() {
    let dir = scratch("budget");
    // Two different 4000x4000 textures, 64 MB each decoded (and as much
    // again for the decoder's own buffer while decoding), under a 150 MiB
    // budget: the first fits, the second does not.
    for (name, v) in [("t1.png", 10u8), ("t2.png", 20)] {
        image::RgbaImage::from_pixel(4000, 4000, image::Rgba([v, 100, 50, 255]))
            .save(dir.join(name))
            .unwrap();
    }
    textured_scene(&dir, "two.toml", &["t1.png", "t2.png"]);
    let out = shadelab(
        &dir,
        &[
            "render",
            "two.toml",
            "-s",
            "16",
            "--max-input-size",
            "150M",
            "-o",
            "x.png",
        ],
    );
    assert_error(
        &out,
        1,
        &["t2.png", "for all its inputs together", "--max-input-size"],
    );
    assert!(!dir.join("x.png").exists());
    // One file named twice is read and decoded once: within the budget.
    textured_scene(&dir, "same.toml", &["t1.png", "t1.png"]);
    shadelab_ok(
        &dir,
        &[
            "render",
            "same.toml",
            "-s",
            "16",
            "--max-input-size",
            "150M",
            "-o",
            "x.png",
        ],
    );
    // A 256 MiB colour profile in an 8x8 PNG is bounded by the limits set
    // before the header is read: the peak stays near that of a plain 8x8
    // texture.
    fs::write(dir.join("icc.png"), png_with_profile(256 << 20)).unwrap();
    image::RgbaImage::from_pixel(8, 8, image::Rgba([200; 4]))
        .save(dir.join("plain.png"))
        .unwrap();
    textured_scene(&dir, "icc.toml", &["icc.png"]);
    textured_scene(&dir, "plain.toml", &["plain.png"]);
    let args = |scene: &'static str| {
        [
            "render",
            scene,
            "-s",
            "16",
            "--max-input-size",
            "64M",
            "-o",
            "y.png",
        ]
    };
    let (code, err, plain) = shadelab_peak(&dir, &args("plain.toml"));
    assert_eq!(code, Some(0), "{err}");
    let (code, err, icc) = shadelab_peak(&dir, &args("icc.toml"));
    assert_eq!(code, Some(0), "{err}");
    eprintln!("peak: plain texture {plain} KiB, 256 MiB profile {icc} KiB");
    assert!(icc < plain + 100 * 1024, "{icc} KiB against {plain} KiB");
    let (_, err, diffed) = shadelab_peak(
        &dir,
        &["diff", "icc.png", "icc.png", "--max-input-size", "64M"],
    );
    eprintln!("peak: diff of the profile PNG {diffed} KiB");
    assert!(diffed < 150 * 1024, "{diffed} KiB: {err}");
}

#[test]
fn truncated_images_are_refused_with_a_message() {
    let dir = scratch("truncated");
    let noise = image::RgbImage::from_fn(64, 64, |x, y| {
        image::Rgb([(x * 4) as u8, (y * 4) as u8, ((x * y) % 256) as u8])
    });
    noise.save(dir.join("whole.jpg")).unwrap();
    let whole = fs::read(dir.join("whole.jpg")).unwrap();
    fs::write(dir.join("cut.jpg"), &whole[..whole.len() * 6 / 10]).unwrap();
    let out = shadelab(&dir, &["diff", "cut.jpg", "whole.jpg"]);
    assert_error(&out, 4, &["cut.jpg", "truncated JPEG"]);
    textured_scene(&dir, "s.toml", &["cut.jpg"]);
    let out = shadelab(&dir, &["render", "s.toml", "-s", "16", "-o", "x.png"]);
    assert_error(&out, 1, &["cut.jpg", "truncated JPEG"]);
    assert!(!dir.join("x.png").exists());
    // The whole file is fine.
    textured_scene(&dir, "w.toml", &["whole.jpg"]);
    shadelab_ok(&dir, &["render", "w.toml", "-s", "16", "-o", "x.png"]);
}

#[test]
fn sizes_are_refused_before_the_work() {
    // A 16384x16384 sweep needs about 10 GiB, the comparison about 8 GiB:
    // under a 4 GiB ceiling both are refused in seconds, not after
    // computing the analytic sphere (43 s) or drawing OpenGL's image
    // (6.5 s) first. The ceiling is set, not the machine's: Mesa 22.3's
    // lavapipe refused these for device memory, Mesa 25's has room for
    // them, and a machine may have the host memory too.
    let dir = scratch("sizes");
    let limit = Duration::from_secs(20);
    let ceiling = [("SHADELAB_MAX_MEMORY", "4G")];
    for args in [
        &["sweep", "-s", "16384", "--slices", "8", "--out-dir", "o"][..],
        &[
            "compare",
            "-s",
            "16384",
            "--models",
            "opengl,gouraud",
            "--out-dir",
            "o",
        ],
    ] {
        let start = Instant::now();
        let out = shadelab_within_env(&dir, args, limit, &ceiling);
        let took = start.elapsed();
        assert_eq!(
            out.status.code(),
            Some(1),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(
            text(&out.stderr).contains("memory"),
            "{args:?}: {}",
            text(&out.stderr)
        );
        eprintln!("{args:?}: refused in {took:?}");
        assert!(names(&dir).iter().all(|n| !n.ends_with(".png")));
    }
    // A ceiling that is not a size is an error naming the variable.
    let out = shadelab_within_env(
        &dir,
        &["sweep", "-s", "64", "--slices", "8", "--out-dir", "o"],
        limit,
        &[("SHADELAB_MAX_MEMORY", "lots")],
    );
    assert_error(&out, 1, &["SHADELAB_MAX_MEMORY=lots"]);
}

#[test]
fn a_buffer_swapped_for_a_link_during_loading_is_never_read() {
    // The race, for a bounded two seconds: while one thread flips the
    // model's buffer between a regular file and a link out of the folder,
    // loads either fail (naming the link) or read the buffer inside. The
    // file outside holds other positions, so reading it would show.
    let dir = scratch("swap");
    let model = quad_with_buffer(&dir, "m.gltf", "b.bin");
    let inside = fs::read(dir.join("model/quad.bin")).unwrap();
    fs::write(dir.join("model/b.bin"), &inside).unwrap();
    let mut outside = inside.clone();
    for b in outside.iter_mut() {
        *b = b.wrapping_add(1);
    }
    fs::write(dir.join("outside.bin"), &outside).unwrap();
    let expected = shadelab::loaders::gltf::load(&model, &Default::default())
        .unwrap()
        .objects[0]
        .mesh
        .positions
        .clone();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let swapper = {
        let (dir, stop) = (dir.clone(), stop.clone());
        std::thread::spawn(move || {
            let (b, tmp) = (dir.join("model/b.bin"), dir.join("model/b.tmp"));
            let mut swaps = 0u64;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                let _ = fs::remove_file(&tmp);
                std::os::unix::fs::symlink("../outside.bin", &tmp).unwrap();
                fs::rename(&tmp, &b).unwrap();
                fs::write(&tmp, &inside).unwrap();
                fs::rename(&tmp, &b).unwrap();
                swaps += 1;
            }
            swaps
        })
    };
    let deadline = Instant::now() + Duration::from_secs(2);
    let (mut read, mut refused) = (0, 0);
    while Instant::now() < deadline {
        match shadelab::loaders::gltf::load(&model, &Default::default()) {
            Ok(m) => {
                read += 1;
                assert_eq!(m.objects[0].mesh.positions, expected, "read from outside");
            }
            Err(e) => {
                refused += 1;
                let e = e.to_string();
                assert!(e.contains("symbolic link") || e.contains("b.bin"), "{e}");
            }
        }
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let swaps = swapper.join().unwrap();
    eprintln!("{read} loads read the buffer, {refused} refused, {swaps} swaps");
    assert!(swaps > 0 && read + refused > 0);
}

/// The tests' quad with texture coordinates as `dir/NAME.gltf`, its
/// `buffers` buffers all naming `shared.bin` (padded to `buffer_bytes`),
/// its base-colour and emissive textures two images both naming
/// `tex.png`.
fn quad_naming_one_file(dir: &Path, name: &str, buffers: usize, buffer_bytes: usize) -> PathBuf {
    use base64::Engine as _;
    let mut json: serde_json::Value =
        serde_json::from_slice(&fs::read(data("quad.gltf")).unwrap()).unwrap();
    let data_uri = json["buffers"][0]["uri"].as_str().unwrap().to_string();
    let mut bytes = base64::engine::general_purpose::STANDARD
        .decode(data_uri.split_once(',').unwrap().1)
        .unwrap();
    assert_eq!(bytes.len(), 60);
    for uv in [[0f32, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]] {
        for c in uv {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    bytes.resize(buffer_bytes, 0);
    fs::write(dir.join("shared.bin"), &bytes).unwrap();
    json["buffers"] = (0..buffers)
        .map(|_| serde_json::json!({ "byteLength": buffer_bytes, "uri": "shared.bin" }))
        .collect();
    json["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "buffer": 0, "byteOffset": 60, "byteLength": 32 }));
    json["accessors"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!(
            { "bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2" }
        ));
    let primitive = &mut json["meshes"][0]["primitives"][0];
    primitive["attributes"]["TEXCOORD_0"] = 2.into();
    primitive["material"] = 0.into();
    json["images"] = serde_json::json!([{ "uri": "tex.png" }, { "uri": "./tex.png" }]);
    json["textures"] = serde_json::json!([{ "source": 0 }, { "source": 1 }]);
    json["materials"] = serde_json::json!([{
        "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } },
        "emissiveTexture": { "index": 1 },
        "emissiveFactor": [1, 1, 1]
    }]);
    let path = dir.join(name);
    fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    path
}

#[test]
fn a_file_named_twice_is_read_once() {
    let dir = scratch("read-once");
    // 1024x1024: 4 MiB decoded, as much again for the decoder while it
    // decodes; a few kilobytes encoded.
    image::RgbaImage::from_pixel(1024, 1024, image::Rgba([200, 40, 40, 255]))
        .save(dir.join("tex.png"))
        .unwrap();
    let run = |model: &str, budget: &str| {
        shadelab(
            &dir,
            &[
                "render",
                model,
                "-s",
                "16",
                "--max-input-size",
                budget,
                "-o",
                "out.png",
            ],
        )
    };
    // Four buffers naming one 4 MiB file, within a budget that holds one
    // copy of it (and the two images' one decoded copy) but not two.
    quad_naming_one_file(&dir, "four.gltf", 4, 4 << 20);
    let out = run("four.gltf", "13M");
    assert!(
        out.status.success(),
        "four buffers naming one file: {}",
        text(&out.stderr)
    );
    assert!(
        !text(&out.stderr).contains("not drawn"),
        "{}",
        text(&out.stderr)
    );
    // One small buffer; the two images naming one file fit a budget that
    // holds one decoded copy (with the decoder's working buffer) only.
    quad_naming_one_file(&dir, "two.gltf", 1, 92);
    let out = run("two.gltf", "10M");
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        !text(&out.stderr).contains("not drawn"),
        "the second image naming tex.png was refused: {}",
        text(&out.stderr)
    );
    // The budget still holds: one decoded copy and the decoder's buffer
    // do not fit 5 MiB.
    let out = run("two.gltf", "5M");
    assert!(
        text(&out.stderr).contains("not drawn"),
        "{}",
        text(&out.stderr)
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_texture_named_through_two_paths_is_read_once() {
    // One 1024x1024 image under two names, `tex.png` and a hard link to
    // it: two paths, one file. Decoded once it fits a budget of 10 MiB
    // (4 MiB kept, as much again for the decoder while it decodes); twice,
    // it does not (see a_file_named_twice_is_read_once).
    let dir = scratch("two-paths");
    image::RgbaImage::from_pixel(1024, 1024, image::Rgba([40, 200, 40, 255]))
        .save(dir.join("tex.png"))
        .unwrap();
    fs::hard_link(dir.join("tex.png"), dir.join("again.png")).unwrap();
    let run = |model: &str, budget: &str| {
        shadelab(
            &dir,
            &[
                "render",
                model,
                "-s",
                "16",
                "--max-input-size",
                budget,
                "-o",
                "out.png",
            ],
        )
    };
    // A scene file: two objects, one texture each.
    textured_scene(&dir, "s.toml", &["tex.png", "again.png"]);
    let out = run("s.toml", "10M");
    assert!(
        out.status.success(),
        "scene file, two paths to one image: {}",
        text(&out.stderr)
    );
    // The budget still holds: a second, different image of the same size
    // does not fit.
    image::RgbaImage::from_pixel(1024, 1024, image::Rgba([40, 40, 200, 255]))
        .save(dir.join("other.png"))
        .unwrap();
    textured_scene(&dir, "s2.toml", &["tex.png", "other.png"]);
    let out = run("s2.toml", "10M");
    assert_error(&out, 1, &["other.png", "all its inputs together"]);
    // An OBJ model whose two materials name the image by the two paths.
    fs::write(
        dir.join("m.mtl"),
        "newmtl a\nKd 1 1 1\nmap_Kd tex.png\nnewmtl b\nKd 1 1 1\nmap_Kd again.png\n",
    )
    .unwrap();
    fs::write(
        dir.join("m.obj"),
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n\
         usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 2/2 4/4 3/3\n",
    )
    .unwrap();
    let out = run("m.obj", "10M");
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        !text(&out.stderr).contains("untextured"),
        "OBJ, two paths to one image: {}",
        text(&out.stderr)
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn figures_too_large_for_memory_are_refused_before_anything() {
    let dir = scratch("figures-size");
    let side = 12_000u64;
    let needed = side * side * 12 * shadelab::compare::figures::PANELS as u64;
    // A ceiling below the need, whatever this machine has.
    let ceiling = (needed / 2).to_string();
    let out = shadelab_within_env(
        &dir,
        &["figures", "-s", "12000", "--out-dir", "f"],
        Duration::from_secs(20),
        &[("SHADELAB_MAX_MEMORY", ceiling.as_str())],
    );
    assert_error(&out, 1, &["memory", "--size", "panels of 12000x12000"]);
    // Refused before the out-dir was made, and so before the scenes
    // (built after it) were: nothing on disk.
    assert!(!dir.join("f").exists(), "the out-dir was made");
    assert!(names(&dir).is_empty(), "{:?}", names(&dir));
    fs::remove_dir_all(&dir).unwrap();
}
