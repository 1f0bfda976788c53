//! The README stays a short, true overview: its set-up matches what CI
//! installs, its links lead somewhere, and its commands run.

use std::fs;
use std::path::Path;

fn repo_file(path: &str) -> String {
    let full = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    fs::read_to_string(&full).unwrap_or_else(|e| panic!("{}: {e}", full.display()))
}

/// The packages of the first `apt-get install` command in `text`, which
/// may continue over lines ending in `\`.
fn apt_packages(text: &str) -> Vec<String> {
    let joined = text.replace("\\\n", " ");
    let line = joined
        .lines()
        .find(|l| l.contains("apt-get install"))
        .expect("an apt-get install line");
    let after = line.split("apt-get install").nth(1).unwrap_or_default();
    let mut packages: Vec<String> = after
        .split_whitespace()
        .filter(|w| !w.starts_with('-'))
        .map(str::to_owned)
        .collect();
    packages.sort();
    packages
}

#[test]
fn system_packages_match_ci() {
    let readme = apt_packages(&repo_file("README.md"));
    let ci = apt_packages(&repo_file(".ci/run"));
    assert!(!readme.is_empty());
    assert_eq!(
        readme, ci,
        "README's apt-get line and .ci/run's list differ"
    );
}

#[test]
fn quick_start_has_the_two_commands() {
    let readme = repo_file("README.md");
    for command in ["    cargo run --release -- render\n", "    cargo test\n"] {
        assert!(readme.contains(command), "README lacks {command:?}");
    }
}

#[test]
fn readme_is_an_overview() {
    // The reference lives in docs/; the README was 41 KB when it held it.
    let size = repo_file("README.md").len();
    assert!(
        size < 12_000,
        "README is {size} bytes; move reference text to docs/"
    );
}

#[test]
fn relative_links_lead_to_files() {
    for doc in [
        "README.md",
        "docs/commands.md",
        "docs/comparing.md",
        "docs/gltf.md",
        "docs/testing.md",
        "docs/architecture.md",
        "docs/scene-format.md",
        "docs/performance.md",
    ] {
        let text = repo_file(doc);
        let base = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(doc)
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        for target in text.split("](").skip(1).filter_map(|s| s.split(')').next()) {
            if target.starts_with("http") || target.starts_with('#') {
                continue;
            }
            let file = target.split('#').next().unwrap_or_default();
            assert!(
                base.join(file).exists(),
                "{doc} links to {target}, which does not exist"
            );
        }
    }
}
