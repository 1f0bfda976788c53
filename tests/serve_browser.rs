//! The explorer in a real browser (Debian's headless Chromium over the
//! DevTools protocol): the page loads, a moved control brings new images,
//! those images and metrics are exactly what `shadelab compare` writes for
//! the parameters the page shows, "save" gives compare's images and
//! numbers too, and the page logs nothing. An ignored test is the latency
//! benchmark (control change to painted panels, 2 panels, 81,920
//! triangles at 512x512):
//! `cargo test --test serve_browser -- --ignored --nocapture`.

use base64::Engine as _;
use serde_json::Value;

mod common;
use common::devtools::Browser;
use common::serve::Served;

const PANELS: &str =
    "Array.from(document.querySelectorAll('#panels img')).map((i) => [i.dataset.model, i.src])";

fn move_control(browser: &mut Browser, id: &str, value: &str) {
    browser.eval(&format!(
        "(() => {{ const c = document.getElementById('{id}'); c.value = '{value}'; \
         c.dispatchEvent(new Event('input', {{bubbles: true}})); return true; }})()"
    ));
}

fn decode(data_url: &str) -> image::DynamicImage {
    let b64 = data_url
        .strip_prefix("data:image/png;base64,")
        .expect("a PNG data URL");
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(b64)
        .expect("base64");
    image::load_from_memory(&bytes).expect("a PNG")
}

fn assert_same(what: &str, shown: &image::DynamicImage, file: &std::path::Path) {
    let expected = image::open(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let (a, b) = (shown.to_rgba8(), expected.to_rgba8());
    if a != b {
        let dir = common::output_dir("serve-browser");
        a.save(dir.join(format!("{what}-page.png"))).unwrap();
        b.save(dir.join(format!("{what}-compare.png"))).unwrap();
        panic!(
            "{what}: the page's image differs from {} (both in {})",
            file.display(),
            dir.display()
        );
    }
}

#[test]
fn the_page_follows_a_control_and_shows_what_compare_renders() {
    let mut server = Served::start(&[]);
    let dir = common::command::scratch("serve-browser", "page");
    let mut browser = Browser::open(
        &server.url("/?slices=16&stacks=8&size=256&overlay=wireframe"),
        dir.join("chromium-profile"),
        (1400, 1000),
    );
    browser.wait_for(
        "typeof window.shadelabFrames === 'function' && window.shadelabFrames() >= 1",
        90,
    );
    let before = browser.eval(PANELS);
    move_control(&mut browser, "az", "60");
    browser.wait_for("window.shadelabFrames() >= 2", 60);
    let after = browser.eval(PANELS);
    assert_ne!(before, after, "the images did not change");
    let search = browser.eval("location.search");
    assert!(
        search.as_str().unwrap().contains("az=60"),
        "the address does not hold the state: {search}"
    );

    // The same parameters through `shadelab compare`.
    let command = browser.eval("document.getElementById('command').textContent");
    let command = command.as_str().unwrap().to_string();
    let words: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(&words[..2], ["shadelab", "compare"], "{command}");
    let out = dir.join("compare");
    let mut args: Vec<String> = words[1..].iter().map(|s| s.to_string()).collect();
    args.extend(["--out-dir".into(), out.display().to_string()]);
    args.extend([
        "--json".into(),
        dir.join("metrics.json").display().to_string(),
    ]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    common::command::shadelab_ok(&dir, &args);

    let panels = after.as_array().unwrap();
    assert_eq!(panels.len(), 2);
    for panel in panels {
        let model = panel[0].as_str().unwrap();
        let shown = decode(panel[1].as_str().unwrap());
        assert_same(model, &shown, &out.join(format!("{model}.png")));
    }
    let diff = browser.eval("document.getElementById('diff').src");
    assert_same(
        "difference",
        &decode(diff.as_str().unwrap()),
        &out.join("diff-gouraud-phong.png"),
    );
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    let page_metrics = browser.eval("window.shadelabMetrics");
    assert_eq!(
        page_metrics, report["pairs"][0]["metrics"],
        "metrics differ from compare's"
    );

    // "save": compare's images and numbers, FLIP included.
    let query = search.as_str().unwrap().trim_start_matches('?').to_string();
    let (status, body) = server.get(&format!("/save?{query}"));
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
    let saved: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(saved["command"].as_str(), Some(command.as_str()));
    for render in saved["renders"].as_array().unwrap() {
        let model = render["model"].as_str().unwrap();
        let png = format!("data:image/png;base64,{}", render["png"].as_str().unwrap());
        assert_same(
            &format!("saved-{model}"),
            &decode(&png),
            &out.join(format!("{model}.png")),
        );
    }
    assert_eq!(saved["pairs"][0]["metrics"], report["pairs"][0]["metrics"]);
    assert_eq!(saved["pairs"][0]["flip"], report["pairs"][0]["flip"]);

    let problems: Vec<&String> = browser
        .console
        .iter()
        .filter(|m| !m.starts_with("log verbose") && !m.starts_with("log info"))
        .collect();
    assert!(problems.is_empty(), "the page logged: {problems:?}");
    server.assert_healthy();
}

#[test]
#[ignore = "a benchmark: run with --ignored --nocapture"]
fn latency_benchmark_control_change_to_painted_panels() {
    const CHANGES: usize = 40;
    let server = Served::start(&[]);
    let dir = common::command::scratch("serve-browser", "latency");
    let mut browser = Browser::open(
        &server.url("/?mesh=icosphere&subdivisions=6&size=512"),
        dir.join("chromium-profile"),
        (1400, 1000),
    );
    browser.wait_for(
        "typeof window.shadelabFrames === 'function' && window.shadelabFrames() >= 1",
        90,
    );
    // Warm-up changes: pipelines and frame slots exist before timing.
    for i in 0..3 {
        let frames = browser.eval("window.shadelabFrames()").as_u64().unwrap();
        move_control(&mut browser, "az", &format!("{}", -80 + i));
        browser.wait_for(&format!("window.shadelabFrames() > {frames}"), 60);
    }
    let first = browser
        .eval("window.shadelabLatencies.length")
        .as_u64()
        .unwrap() as usize;
    for i in 0..CHANGES {
        let frames = browser.eval("window.shadelabFrames()").as_u64().unwrap();
        move_control(&mut browser, "az", &format!("{}", -60 + 3 * i as i32));
        browser.wait_for(&format!("window.shadelabFrames() > {frames}"), 60);
    }
    let all = browser.eval("window.shadelabLatencies");
    let mut ms: Vec<f64> = all.as_array().unwrap()[first..]
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    ms.sort_by(f64::total_cmp);
    let at = |p: f64| ms[((ms.len() - 1) as f64 * p).round() as usize];
    let status = browser.eval("document.getElementById('status').textContent");
    println!(
        "explorer latency, {} changes, gouraud+phong at 512x512, icosphere:6 (81920 triangles): \
         median {:.1} ms, p95 {:.1} ms, min {:.1} ms, max {:.1} ms (last: {status})",
        ms.len(),
        at(0.5),
        at(0.95),
        ms[0],
        ms[ms.len() - 1]
    );
}
