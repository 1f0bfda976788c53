//! The HTML pages in a real browser: Debian's `chromium`, headless. A
//! check page beside each page loads it in a frame, lists every image with
//! its natural width and writes the list into its own DOM, which
//! `--dump-dom` prints; chromium's log (`--enable-logging=stderr`) carries
//! every console message of both pages, and the generated pages must log
//! nothing at all (no script error, no warning).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

fn shadelab(dir: &Path, args: &[&str]) {
    common::command::shadelab_ok(dir, args);
}

fn scratch(name: &str) -> PathBuf {
    common::command::scratch("browser", name)
}

const CHECK_PAGE: &str = r#"<!DOCTYPE html>
<html><body><pre id="result">pending</pre>
<iframe id="page" src="PAGE" width="1400" height="900"></iframe>
<script>
document.getElementById('page').addEventListener('load', function () {
  var doc = this.contentDocument;
  var images = Array.prototype.slice.call(doc.images).map(function (image) {
    return [image.getAttribute('src'), image.complete, image.naturalWidth];
  });
  // Exercise the sliders' controls: a broken script would throw here or log.
  Array.prototype.forEach.call(doc.querySelectorAll('.compare button'), function (b) { b.click(); });
  document.getElementById('result').textContent = 'RESULT' + JSON.stringify(images) + 'END';
});
</script></body></html>
"#;

/// Opens `page` (in `dir`) in headless chromium; returns every image as
/// (src, natural width) and the console lines of the log.
fn open_in_chromium(dir: &Path, page: &str) -> (Vec<(String, u64)>, Vec<String>) {
    let check = dir.join(format!("check-{page}"));
    fs::write(&check, CHECK_PAGE.replace("PAGE", page)).unwrap();
    let profile = dir.join(format!("chromium-profile-{page}"));
    let _ = fs::remove_dir_all(&profile);
    let url = format!("file://{}", check.canonicalize().unwrap().display());
    // coreutils' timeout: a browser that never finishes loading fails the
    // test after two minutes instead of hanging the suite.
    let out = Command::new("timeout")
        .args([
            "120",
            "chromium",
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--allow-file-access-from-files",
            "--enable-logging=stderr",
            "--v=0",
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
            &url,
        ])
        .output()
        .expect("timeout runs");
    assert_ne!(
        out.status.code(),
        Some(127),
        "chromium is not installed (Debian: apt-get install chromium)"
    );
    assert_ne!(
        out.status.code(),
        Some(124),
        "chromium did not finish within 120 s"
    );
    let _ = fs::remove_dir_all(&profile);
    let dom = String::from_utf8_lossy(&out.stdout).into_owned();
    let log = String::from_utf8_lossy(&out.stderr).into_owned();
    let json = dom
        .split("RESULT")
        .nth(1)
        .and_then(|rest| rest.split("END").next())
        .unwrap_or_else(|| panic!("the check page did not finish: {dom}\n{log}"));
    let json = json.replace("&quot;", "\"").replace("&amp;", "&");
    let list: Vec<(String, bool, u64)> = serde_json::from_str(&json).expect("image list");
    let console = log
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    (list.into_iter().map(|(s, _, w)| (s, w)).collect(), console)
}

#[test]
fn the_figures_gallery_loads_every_image_without_console_messages() {
    let dir = scratch("figures");
    shadelab(&dir, &["figures", "--size", "96x96", "--samples", "1"]);
    let (images, console) = open_in_chromium(&dir.join("figures"), "index.html");
    assert!(console.is_empty(), "console: {console:#?}");
    assert!(images.len() >= 22, "{images:?}");
    for (src, width) in &images {
        assert!(*width > 0, "{src} did not load");
    }
}

#[test]
fn the_compare_report_loads_every_image_without_console_messages() {
    let dir = scratch("compare");
    shadelab(
        &dir,
        &[
            "compare",
            "--size",
            "96x96",
            "--mesh",
            "uv-sphere:12x8",
            "--html",
            "--highlight",
            "--models",
            "all",
        ],
    );
    let (images, console) = open_in_chromium(&dir.join("compare"), "report.html");
    assert!(console.is_empty(), "console: {console:#?}");
    // 4 renders twice (slider and list), the composite, 3 pairs of maps, close-ups.
    assert!(images.len() >= 4 + 2 + 1 + 6, "{images:?}");
    for (src, width) in &images {
        assert!(*width > 0, "{src} did not load");
    }
}

#[test]
fn the_check_itself_sees_a_broken_image_and_a_console_error() {
    // The harness must be able to fail: a page with a missing image and a
    // script error.
    let dir = scratch("broken");
    fs::write(
        dir.join("page.html"),
        "<html><body><img src=\"missing.png\"><script>console.error('boom');</script></body></html>",
    )
    .unwrap();
    let (images, console) = open_in_chromium(&dir, "page.html");
    assert_eq!(images, vec![("missing.png".to_string(), 0)]);
    assert!(console.iter().any(|l| l.contains("boom")), "{console:?}");
}
