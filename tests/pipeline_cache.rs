//! The pipeline cache on disk: written after a render, read back on the
//! next, and never trusted blindly: a corrupt or foreign file is ignored
//! (the validation layer stays silent) and replaced.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;

use common::command::{scratch, shadelab, text};

/// `shadelab ARGS` with the pipeline cache in `cache` (or off, for "").
fn run_with_cache(dir: &Path, cache: &str, args: &[&str]) -> Output {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(args)
        .current_dir(dir)
        .env("SHADELAB_VALIDATION", "1")
        .env("SHADELAB_CACHE_DIR", cache)
        .env_remove("SHADELAB_DEVICE")
        .output()
        .expect("the shadelab binary runs");
    assert!(
        out.status.success(),
        "{args:?}: status {:?}\nstderr: {}",
        out.status.code(),
        text(&out.stderr)
    );
    out
}

fn cache_files(cache: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = fs::read_dir(cache)
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    files.sort();
    files
}

/// The version-one header every driver writes: length >= 32, version 1.
fn has_cache_header(data: &[u8]) -> bool {
    let word = |at: usize| u32::from_le_bytes(data[at..at + 4].try_into().unwrap());
    data.len() >= 32 && word(0) >= 32 && word(4) == 1
}

const RENDER: &[&str] = &["render", "-s", "32x32", "-o", "out.png"];

#[test]
fn a_render_writes_the_cache_and_the_next_one_reads_it() {
    let dir = scratch("pipeline_cache", "write_and_read");
    let cache = dir.join("cache");
    run_with_cache(&dir, cache.to_str().unwrap(), RENDER);
    let files = cache_files(&cache);
    assert_eq!(files.len(), 1, "one cache file: {files:?}");
    let name = files[0].file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        name.starts_with("pipelines-") && name.ends_with(".bin"),
        "{name}"
    );
    assert!(has_cache_header(&fs::read(&files[0]).unwrap()));
    // A second run loads it; the same file stays the only one.
    run_with_cache(&dir, cache.to_str().unwrap(), RENDER);
    assert_eq!(cache_files(&cache), files);
}

#[test]
fn a_corrupt_or_foreign_cache_file_is_ignored_and_replaced() {
    let dir = scratch("pipeline_cache", "corrupt");
    let cache = dir.join("cache");
    run_with_cache(&dir, cache.to_str().unwrap(), RENDER);
    let file = cache_files(&cache).pop().expect("a cache file");
    let good = fs::read(&file).unwrap();
    let reference = fs::read(dir.join("out.png")).unwrap();

    let mut foreign = good.clone();
    foreign[16] ^= 0xff; // another device's pipelineCacheUUID
    let truncated = good[..good.len().min(20)].to_vec();
    for (what, data) in [
        ("garbage", b"not a pipeline cache at all".to_vec()),
        ("empty", Vec::new()),
        ("truncated header", truncated),
        ("foreign device", foreign),
    ] {
        fs::write(&file, &data).unwrap();
        // The validation layer is on: handing the driver bad data would be
        // reported (exit 3) or crash.
        run_with_cache(&dir, cache.to_str().unwrap(), RENDER);
        let after = fs::read(&file).unwrap();
        assert!(
            has_cache_header(&after),
            "{what}: replaced by a valid cache"
        );
        assert_eq!(
            fs::read(dir.join("out.png")).unwrap(),
            reference,
            "{what}: the image does not depend on the cache"
        );
    }
}

#[test]
fn an_empty_cache_dir_turns_the_cache_off_and_an_unwritable_one_is_harmless() {
    let dir = scratch("pipeline_cache", "off");
    run_with_cache(&dir, "", RENDER);
    assert_eq!(
        cache_files(&dir).len(),
        1,
        "only out.png: {:?}",
        cache_files(&dir)
    );
    // A file where the folder should be: the cache cannot be written, the
    // render still succeeds.
    fs::write(dir.join("blocked"), b"").unwrap();
    let out = shadelab(&dir, &["render", "-s", "16x16", "-o", "b.png"]);
    assert!(out.status.success());
    run_with_cache(
        &dir,
        dir.join("blocked").join("cache").to_str().unwrap(),
        RENDER,
    );
}
