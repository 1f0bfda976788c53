//! Races and tampering, through the `shadelab` command (docs/files.md):
//! a folder or a file swapped for a link while a run works on it, and a
//! hand-edited or linked out-dir manifest. Each race runs for a bounded
//! time. They run the command, not the library, so that they also run
//! against an older build (`SHADELAB_TEST_BINARY`, see `tests/common`),
//! where they should fail.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

mod common;

use common::command::{shadelab, shadelab_ok, text};

fn scratch(name: &str) -> PathBuf {
    common::command::scratch("races", name)
}

/// How long each race runs.
const RACE: Duration = Duration::from_secs(8);

/// Sorted names in `dir` (one level).
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The inode of each file in `dir`, by name.
fn identities(dir: &Path) -> Vec<(String, u64)> {
    use std::os::unix::fs::MetadataExt as _;
    listing(dir)
        .into_iter()
        .filter_map(|n| Some((n.clone(), fs::symlink_metadata(dir.join(&n)).ok()?.ino())))
        .collect()
}

/// Exchanges the names `a` and `b` atomically (`renameat2` with
/// `RENAME_EXCHANGE`): each path always names one of the two.
fn exchange(a: &Path, b: &Path) {
    if let Err(e) = try_exchange(a, b) {
        panic!("renameat2: {e}");
    }
}

/// [`exchange`], or why the file system cannot.
fn try_exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt as _;
    let c = |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes()).unwrap();
    let (a, b) = (c(a), c(b));
    // SAFETY: both are NUL-terminated paths that outlive the call; the
    // call reads them only.
    let done = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if done == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// A thread flipping something until stopped; `stop` returns how many
/// flips it made.
struct Flipper {
    stop: Arc<AtomicBool>,
    thread: JoinHandle<u64>,
}

impl Flipper {
    fn start(mut flip: impl FnMut() + Send + 'static) -> Flipper {
        let stop = Arc::new(AtomicBool::new(false));
        let thread = {
            let stop = stop.clone();
            std::thread::spawn(move || {
                let mut flips = 0u64;
                while !stop.load(Ordering::Relaxed) {
                    flip();
                    flips += 1;
                }
                flips
            })
        };
        Flipper { stop, thread }
    }

    fn stop(self) -> u64 {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap()
    }
}

/// How long a file flipper leaves the regular file in place after each
/// flip: long enough for some runs to read it, short enough for many flips
/// to fall inside each run.
const HOLD: Duration = Duration::from_micros(100);

/// Flips `file` between a regular file holding `inside` and a link to
/// `target`, each time by renaming a fresh name over it, so that `file`
/// always exists.
fn flip_file(file: PathBuf, target: &'static str, inside: Vec<u8>) -> Flipper {
    let tmp = file.with_extension("flip");
    Flipper::start(move || {
        let _ = fs::remove_file(&tmp);
        std::os::unix::fs::symlink(target, &tmp).unwrap();
        fs::rename(&tmp, &file).unwrap();
        fs::write(&tmp, &inside).unwrap();
        fs::rename(&tmp, &file).unwrap();
        std::thread::sleep(HOLD);
    })
}

/// Whether a failed load's message is the refusal of a link out of the
/// folder (and not a failure to use what was read).
fn refused_as_outside(stderr: &str) -> bool {
    stderr.contains("through a symbolic link") || stderr.contains("leads out of the folder")
}

#[test]
fn a_panels_folder_swapped_during_removal_leads_nowhere() {
    // While `figures` removes the panels of its last run, `o/panels` flips
    // between the real folder and a link to `elsewhere` (exchanged
    // atomically, so that it is always one or the other), which holds hard
    // links to the very same files (so that even their identity matches).
    // The names in `elsewhere` are the user's: no run may remove one.
    let dir = scratch("panels-swap");
    let figures = ["figures", "-s", "24", "--samples", "1", "--out-dir", "o"];
    shadelab_ok(&dir, &figures);
    let elsewhere = dir.join("elsewhere");
    fs::create_dir_all(&elsewhere).unwrap();
    std::os::unix::fs::symlink("../elsewhere", dir.join("o/link")).unwrap();
    // Some file systems (older overlayfs) cannot exchange two names.
    if let Err(e) = try_exchange(&dir.join("o/panels"), &dir.join("o/link")) {
        eprintln!("skipped: this file system cannot exchange names atomically ({e})");
        return;
    }
    exchange(&dir.join("o/panels"), &dir.join("o/link"));
    let deadline = Instant::now() + RACE;
    let (mut runs, mut failed, mut exercised, mut flips) = (0, 0, 0, 0);
    let mut lost = Vec::new();
    while Instant::now() < deadline && lost.is_empty() {
        for name in listing(&dir.join("o/panels")) {
            let _ = fs::remove_file(elsewhere.join(&name));
            fs::hard_link(dir.join("o/panels").join(&name), elsewhere.join(&name)).unwrap();
        }
        let before = listing(&elsewhere);
        let written = identities(&dir.join("o/panels"));
        let flipper = {
            let (panels, link) = (dir.join("o/panels"), dir.join("o/link"));
            Flipper::start(move || {
                exchange(&panels, &link);
                std::thread::yield_now();
            })
        };
        let out = shadelab(&dir, &figures);
        flips += flipper.stop();
        if fs::symlink_metadata(dir.join("o/panels"))
            .unwrap()
            .file_type()
            .is_symlink()
        {
            exchange(&dir.join("o/panels"), &dir.join("o/link"));
        }
        runs += 1;
        failed += usize::from(!out.status.success());
        // A panel of the last run removed or rewritten: this run got as
        // far as its removal.
        exercised += usize::from(identities(&dir.join("o/panels")) != written);
        let after = listing(&elsewhere);
        lost = before.into_iter().filter(|n| !after.contains(n)).collect();
    }
    eprintln!(
        "{runs} runs ({failed} failed while the folder was swapped, {exercised} reached \
         the removal), {flips} swaps"
    );
    assert!(
        lost.is_empty(),
        "run {runs} removed {} of the user's files through the link: {lost:?}",
        lost.len()
    );
    assert!(exercised > 0 && flips > 0, "the race was not run");
}

#[test]
fn a_hand_edited_or_linked_manifest_removes_nothing() {
    let dir = scratch("manifest-tamper");
    let compare = [
        "compare",
        "-s",
        "16",
        "--models",
        "gouraud,phong",
        "--out-dir",
        "o",
    ];
    shadelab_ok(&dir, &compare);
    let users = ["o/mine.txt", "o/.git/config", "outside.txt"];
    let plant = || {
        fs::create_dir_all(dir.join("o/.git")).unwrap();
        for f in users {
            fs::write(dir.join(f), b"the user's").unwrap();
        }
    };
    let kept = |how: &str| {
        for f in users {
            assert!(dir.join(f).exists(), "{how}: {f} was removed");
        }
    };
    // The names appended by hand, as a user would write them.
    plant();
    let manifest = dir.join("o/.shadelab-files");
    let mut edited = fs::read_to_string(&manifest).unwrap();
    edited.push_str("mine.txt\n.git/config\n../outside.txt\n");
    fs::write(&manifest, edited).unwrap();
    let out = shadelab(&dir, &compare);
    kept("a hand-edited manifest");
    assert!(out.status.success(), "{}", text(&out.stderr));
    // A manifest that is a link to a list of the user's files: not
    // followed, and the list it points to left as it is.
    plant();
    let list = "mine.txt\n.git/config\n";
    fs::write(dir.join("list.txt"), list).unwrap();
    fs::remove_file(&manifest).unwrap();
    std::os::unix::fs::symlink("../list.txt", &manifest).unwrap();
    let out = shadelab(&dir, &compare);
    kept("a manifest that is a link");
    assert_eq!(fs::read_to_string(dir.join("list.txt")).unwrap(), list);
    if !out.status.success() {
        let stderr = text(&out.stderr);
        assert!(stderr.contains(".shadelab-files"), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// `model/m.gltf`, the tests' quad with `buffers` buffers all naming
/// `b.bin` (the first one's bytes are drawn, every one is read), and
/// `outside.bin`, a file of 7 bytes beside the folder: a buffer read from
/// there is too short, and the load fails saying so.
fn quad_with_many_buffers(dir: &Path, buffers: usize) -> Vec<u8> {
    use base64::Engine as _;
    let quad = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf/quad.gltf");
    let mut json: serde_json::Value = serde_json::from_slice(&fs::read(quad).unwrap()).unwrap();
    let data_uri = json["buffers"][0]["uri"].as_str().unwrap().to_string();
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(data_uri.split_once(',').unwrap().1)
        .unwrap();
    json["buffers"] = (0..buffers)
        .map(|_| serde_json::json!({ "byteLength": bytes.len(), "uri": "b.bin" }))
        .collect();
    fs::create_dir_all(dir.join("model")).unwrap();
    fs::write(dir.join("model/b.bin"), &bytes).unwrap();
    fs::write(dir.join("outside.bin"), b"outside").unwrap();
    fs::write(dir.join("model/m.gltf"), serde_json::to_vec(&json).unwrap()).unwrap();
    bytes
}

#[test]
fn a_buffer_swapped_for_a_link_is_never_read() {
    // While one thread flips the model's buffer file between a regular
    // file and a link out of the folder, each render loads 200 buffers
    // naming it. Each is either refused as a link out of the folder or
    // read inside; one read from outside fails the load as too short.
    let dir = scratch("buffer-swap");
    let inside = quad_with_many_buffers(&dir, 200);
    let render = ["render", "model/m.gltf", "-s", "8", "-o", "out.png"];
    shadelab_ok(&dir, &render);
    let flipper = flip_file(dir.join("model/b.bin"), "../outside.bin", inside);
    let deadline = Instant::now() + RACE;
    let (mut read, mut refused, mut outside) = (0, 0, None);
    while Instant::now() < deadline && outside.is_none() {
        let out = shadelab(&dir, &render);
        let stderr = text(&out.stderr);
        if out.status.success() {
            read += 1;
        } else if refused_as_outside(&stderr) {
            refused += 1;
        } else {
            outside = Some(stderr);
        }
    }
    let flips = flipper.stop();
    eprintln!("{read} renders read the buffers inside, {refused} refused a link, {flips} swaps");
    if let Some(stderr) = outside {
        panic!(
            "run {} read a buffer from outside the folder: {stderr}",
            read + refused + 1
        );
    }
    assert!(flips > 0 && read + refused > 0);
}

#[test]
fn a_scene_files_gltf_swapped_for_a_link_is_never_read() {
    // The same race for the glTF file a scene file names: `m.gltf` flips
    // between the quad and a link to a file outside the folder that is no
    // glTF at all, while each load reads it for 100 objects.
    let dir = scratch("gltf-swap");
    fs::create_dir_all(dir.join("model")).unwrap();
    let quad =
        fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf/quad.gltf")).unwrap();
    fs::write(dir.join("model/m.gltf"), &quad).unwrap();
    fs::write(dir.join("outside.gltf"), b"outside").unwrap();
    let scene: String = (0..100)
        .map(|i| {
            format!(
                "[[object]]\ngltf = \"m.gltf\"\ntransform = [{{ translate = [{}, 0, 0] }}]\n",
                i as f32 * 0.01
            )
        })
        .collect();
    fs::write(dir.join("model/s.toml"), scene).unwrap();
    let render = ["render", "model/s.toml", "-s", "8", "-o", "out.png"];
    shadelab_ok(&dir, &render);
    let flipper = flip_file(dir.join("model/m.gltf"), "../outside.gltf", quad);
    let deadline = Instant::now() + RACE;
    let (mut read, mut refused, mut outside) = (0, 0, None);
    while Instant::now() < deadline && outside.is_none() {
        let out = shadelab(&dir, &render);
        let stderr = text(&out.stderr);
        if out.status.success() {
            read += 1;
        } else if refused_as_outside(&stderr) {
            refused += 1;
        } else {
            outside = Some(stderr);
        }
    }
    let flips = flipper.stop();
    eprintln!("{read} renders read m.gltf inside, {refused} refused a link, {flips} swaps");
    if let Some(stderr) = outside {
        panic!(
            "run {} read the glTF from outside the folder: {stderr}",
            read + refused + 1
        );
    }
    assert!(flips > 0 && read + refused > 0);
}
