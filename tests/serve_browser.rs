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

/// Each panel's model and its pixels as shown: the page paints raw pixels
/// on canvases, and a canvas's PNG is exactly what it holds (the panels are
/// opaque, so the canvas's premultiplied storage loses nothing).
const PANELS: &str = "Array.from(document.querySelectorAll('#panels canvas')).map((c) => \
     [c.dataset.model, c.toDataURL('image/png')])";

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
    // The azimuth dragged: previews while the slider is held, then the
    // full frame on release, which is what compare must match.
    browser.eval(
        "document.getElementById('az').dispatchEvent(new PointerEvent('pointerdown', {bubbles: true})); true",
    );
    move_control(&mut browser, "az", "50");
    browser.wait_for("window.shadelabFrames() >= 2", 60);
    move_control(&mut browser, "az", "60");
    browser.wait_for("window.shadelabFrames() >= 3", 60);
    assert_eq!(
        browser.eval("window.shadelabTimings.map((t) => t.preview)"),
        serde_json::json!([false, true, true]),
        "previews while the slider is held"
    );
    browser.eval("window.dispatchEvent(new PointerEvent('pointerup')); true");
    browser.wait_for("window.shadelabFrames() >= 4", 60);
    move_control(&mut browser, "row", "100");
    browser.wait_for("window.shadelabFrames() >= 5", 60);
    assert_eq!(
        browser.eval("window.shadelabTimings.slice(3).map((t) => t.preview)"),
        serde_json::json!([false, false]),
        "full frames once it is let go"
    );
    let after = browser.eval(PANELS);
    assert_ne!(before, after, "the images did not change");
    let search = browser.eval("location.search");
    assert!(
        search.as_str().unwrap().contains("az=60") && search.as_str().unwrap().contains("row=100"),
        "the address does not hold the state: {search}"
    );
    // Moving one control leaves the others as they were (the shininess
    // used to drift from 40 to the slider's rounded 39.89).
    assert!(
        !search.as_str().unwrap().contains("shininess"),
        "a control that was not touched changed: {search}"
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
    let diff = browser.eval("document.getElementById('diff').toDataURL('image/png')");
    assert_same(
        "difference",
        &decode(diff.as_str().unwrap()),
        &out.join("diff-gouraud-phong.png"),
    );
    // The live profile is compare's profile.csv for the same row, and the
    // page drew it: the canvas holds the curves' colours.
    let profile = browser.eval("window.shadelabProfile");
    assert_eq!(profile["row"].as_u64(), Some(100));
    let csv = std::fs::read_to_string(out.join("profile.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let series = profile["series"].as_array().unwrap();
    assert_eq!(header.len(), 3 + series.len(), "{header:?}");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 256);
    for (k, s) in series.iter().enumerate() {
        assert_eq!(s["label"].as_str(), Some(header[3 + k]));
        for (i, v) in s["values"].as_array().unwrap().iter().enumerate() {
            let cell = rows[i][3 + k];
            match (v.as_f64(), cell.parse::<f64>()) {
                (None, Err(_)) if cell.is_empty() => {}
                (Some(v), Ok(c)) => assert!(
                    (v - c).abs() <= 1.5e-5,
                    "{}: pixel {i}: page {v}, compare {c}",
                    header[3 + k]
                ),
                other => panic!(
                    "{}: pixel {i}: page {v}, compare '{cell}' ({other:?})",
                    header[3 + k]
                ),
            }
        }
    }
    let painted = browser.eval(
        "(() => { const c = document.getElementById('profile'); \
         const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; \
         let n = 0; for (let i = 0; i < d.length; i += 4) \
         if (d[i + 3] > 200 && Math.abs(d[i] - 0xd5) < 40 && Math.abs(d[i + 1] - 0x5e) < 40 && d[i + 2] < 50) n++; \
         return n; })()",
    );
    assert!(
        painted.as_u64().unwrap() > 100,
        "the profile canvas shows no gouraud curve: {painted}"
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

    // With "row follows the pointer", moving over a panel (no button
    // pressed) profiles the row under the pointer.
    let frames = browser.eval("window.shadelabFrames()").as_u64().unwrap();
    browser.eval(
        "(() => { document.getElementById('follow').click(); \
         const img = document.querySelector('#panels canvas'); const r = img.getBoundingClientRect(); \
         img.dispatchEvent(new PointerEvent('pointermove', {bubbles: true, \
           clientX: r.left + r.width / 2, clientY: r.top + r.height * 200.5 / 256})); \
         return true; })()",
    );
    browser.wait_for(&format!("window.shadelabFrames() > {frames}"), 60);
    let profile = browser.eval("window.shadelabProfile");
    assert_eq!(
        profile["row"].as_u64(),
        Some(200),
        "the row under the pointer"
    );
    let search = browser.eval("location.search");
    assert!(search.as_str().unwrap().contains("row=200"), "{search}");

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
    const ROUNDS: usize = 3;
    const CHANGES: usize = 14;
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
    // Warm-up changes, both sizes: pipelines and frame slots exist before
    // timing.
    for (i, lod) in [false, true, false, true].into_iter().enumerate() {
        drag(&mut browser, lod, 2, -80 + 3 * i as i32);
    }
    let load_before = load_average();
    // Alternating, in one run: a slider dragged with full frames (the
    // explorer before previews; "fast preview" off) and with half-size
    // previews, then the full frame when the slider is let go.
    let (mut full, mut previews, mut finals, mut timings) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for round in 0..ROUNDS {
        let at = -60 + (round as i32) * 40;
        let (during, _, t) = drag(&mut browser, false, CHANGES, at);
        full.extend(during);
        timings.extend(t.into_iter().map(|t| (false, t)));
        let (during, last, t) = drag(&mut browser, true, CHANGES, at + 1);
        previews.extend(during);
        finals.extend(last);
        timings.extend(t.into_iter().map(|t| (true, t)));
    }
    let load_after = load_average();
    let status = browser.eval("document.getElementById('status').textContent");
    let summary = |ms: &mut Vec<f64>| {
        ms.sort_by(f64::total_cmp);
        let at = |p: f64| ms[((ms.len() - 1) as f64 * p).round() as usize];
        format!(
            "{} changes: median {:.1} ms, p95 {:.1} ms, min {:.1}, max {:.1}",
            ms.len(),
            at(0.5),
            at(0.95),
            ms[0],
            ms[ms.len() - 1]
        )
    };
    // Where the time goes: the server's parts and the renderer's, per
    // kind of frame (a step the browser did not time counts as NaN).
    for (kind, preview) in [("full frames", false), ("previews", true)] {
        let of: Vec<&Value> = timings
            .iter()
            .filter(|(lod, t)| *lod == preview && t["preview"].as_bool() == Some(preview))
            .map(|(_, t)| t)
            .collect();
        if of.is_empty() {
            continue;
        }
        let median_of = |key: &str| {
            let mut v: Vec<f64> = of
                .iter()
                .map(|t| t[key].as_f64().unwrap_or(f64::NAN))
                .collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let median_sum = |key: &str| {
            let mut v: Vec<f64> = of
                .iter()
                .map(|t| {
                    t[key]
                        .as_array()
                        .unwrap()
                        .iter()
                        .filter_map(Value::as_f64)
                        .sum()
                })
                .collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        println!(
            "{kind}, medians: server {:.1} ms (render {:.1}, measure {:.1}, encode {:.1}; renderer's \
             draw {:.1}, on the device's clock {:.1}, readback {:.1}), page {:.1} ms, {:.0} KiB",
            median_of("server"),
            median_of("render"),
            median_of("measure"),
            median_of("encode"),
            median_sum("draws"),
            median_sum("devices"),
            median_sum("readbacks"),
            median_of("page"),
            median_of("bytes") / 1024.0,
        );
    }
    println!(
        "explorer latency, gouraud+phong at 512x512, icosphere:6 (81920 triangles), {ROUNDS} \
         alternating rounds, load average {load_before} / {load_after}:"
    );
    println!("  full frames while dragging: {}", summary(&mut full));
    println!("  previews while dragging:    {}", summary(&mut previews));
    println!("  the full frame on release:  {}", summary(&mut finals));
    println!("  (last: {status})");
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .unwrap_or_default()
        .split_whitespace()
        .next()
        .unwrap_or("?")
        .to_string()
}

/// A drag of the azimuth slider: pressed, `changes` moves (each waited
/// for), let go. Returns the latency of each move, that of the full frame
/// after the release (previews only) and the page's timings of them all.
fn drag(
    browser: &mut Browser,
    lod: bool,
    changes: usize,
    from: i32,
) -> (Vec<f64>, Option<f64>, Vec<Value>) {
    browser.eval(&format!(
        "(() => {{ document.getElementById('lod').checked = {lod}; \
         document.getElementById('az').dispatchEvent(new PointerEvent('pointerdown', {{bubbles: true}})); \
         return true; }})()"
    ));
    let first = browser
        .eval("window.shadelabLatencies.length")
        .as_u64()
        .unwrap() as usize;
    let mut during = Vec::new();
    for i in 0..changes {
        let frames = frames(browser);
        move_control(browser, "az", &format!("{}", from + 2 * i as i32));
        wait_for_frame_after(browser, frames);
        during.push(
            browser
                .eval("window.shadelabLatencies[window.shadelabLatencies.length - 1]")
                .as_f64()
                .unwrap(),
        );
    }
    let frames_before = frames(browser);
    browser.eval("window.dispatchEvent(new PointerEvent('pointerup')); true");
    let last = lod.then(|| {
        wait_for_frame_after(browser, frames_before);
        browser.wait_for(
            "window.shadelabTimings[window.shadelabTimings.length - 1].preview === false",
            60,
        );
        browser
            .eval("window.shadelabLatencies[window.shadelabLatencies.length - 1]")
            .as_f64()
            .unwrap()
    });
    let timings = browser.eval(&format!("window.shadelabTimings.slice({first})"));
    (during, last, timings.as_array().unwrap().clone())
}

/// The README's screenshot of the explorer, taken in real time (not a
/// headless `--screenshot` run on virtual time, whose page clock made the
/// status line read less than the server's own time): a few changes
/// first, so the status shows a warm frame. Writes
/// target/test-output/serve-browser/serve.png; copy it to
/// assets/readme/serve.png.
#[test]
#[ignore = "makes the README screenshot: run with --ignored"]
fn readme_screenshot() {
    let server = Served::start(&[]);
    let dir = common::command::scratch("serve-browser", "screenshot");
    let mut browser = Browser::open(
        &server.url("/?overlay=wireframe,vertices&shininess=80&el=30"),
        dir.join("chromium-profile"),
        (1280, 720),
    );
    // A projector's screen, the size the page is laid out for.
    set_viewport(&mut browser, (1280, 720));
    browser.wait_for(
        "typeof window.shadelabFrames === 'function' && window.shadelabFrames() >= 1",
        90,
    );
    for az in ["-24", "-22", "-20"] {
        let frames = browser.eval("window.shadelabFrames()").as_u64().unwrap();
        move_control(&mut browser, "az", az);
        browser.wait_for(&format!("window.shadelabFrames() > {frames}"), 60);
    }
    let shot = browser.call(
        "Page.captureScreenshot",
        serde_json::json!({"format": "png"}),
    );
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(shot["data"].as_str().expect("a screenshot"))
        .unwrap();
    let file = common::output_dir("serve-browser").join("serve.png");
    std::fs::write(&file, bytes).unwrap();
    let status = browser.eval("document.getElementById('status').textContent");
    println!("wrote {} (status: {status})", file.display());
}

/// The viewport's size exactly (a headless window's is not).
fn set_viewport(browser: &mut Browser, (width, height): (u32, u32)) {
    browser.call(
        "Emulation.setDeviceMetricsOverride",
        serde_json::json!({"width": width, "height": height, "deviceScaleFactor": 1, "mobile": false}),
    );
}

fn screenshot(browser: &mut Browser, name: &str) -> std::path::PathBuf {
    let shot = browser.call(
        "Page.captureScreenshot",
        serde_json::json!({"format": "png"}),
    );
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(shot["data"].as_str().expect("a screenshot"))
        .unwrap();
    let file = common::output_dir("serve-browser").join(format!("{name}.png"));
    std::fs::write(&file, bytes).unwrap();
    file
}

/// Nothing scrolls, and the panels, the difference map and the profile
/// lie inside the viewport: (what, left, top, right, bottom) of each
/// element that is not.
const OUTSIDE: &str = "(() => { const w = innerWidth, h = innerHeight; \
     const items = Array.from(document.querySelectorAll('#panels canvas')).concat(\
       [document.getElementById('diff'), document.getElementById('profile')]); \
     const out = items.map((e) => [e.id || e.dataset.model, e.getBoundingClientRect()]) \
       .filter(([, r]) => r.width < 40 || r.left < 0 || r.top < 0 || r.right > w + 0.5 || r.bottom > h + 0.5) \
       .map(([n, r]) => [n, r.left, r.top, r.right, r.bottom]); \
     const s = document.scrollingElement; \
     if (s.scrollHeight > h || s.scrollWidth > w) out.push(['page scrolls', s.scrollWidth, s.scrollHeight]); \
     return out; })()";

fn wait_for_frame_after(browser: &mut Browser, frames: u64) {
    browser.wait_for(&format!("window.shadelabFrames() > {frames}"), 60);
}

fn frames(browser: &mut Browser) -> u64 {
    browser.eval("window.shadelabFrames()").as_u64().unwrap()
}

/// The middle row of the Phong panel's brightest pixels (Rec. 709 luma,
/// the background colour of its top left pixel left out), read from the
/// canvas apart from the page's code.
const BRIGHTEST_PHONG_ROW: &str = "(() => { const c = document.querySelector('#panels canvas[data-model=phong]'); \
     const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; \
     const bg = [d[0], d[1], d[2]]; let best = -1, first = 0, last = 0; \
     for (let i = 0; i < d.length; i += 4) { \
       if (d[i] === bg[0] && d[i + 1] === bg[1] && d[i + 2] === bg[2]) continue; \
       const l = 2126 * d[i] + 7152 * d[i + 1] + 722 * d[i + 2]; const y = Math.floor(i / 4 / c.width); \
       if (l > best) { best = l; first = y; last = y; } else if (l === best) last = y; } \
     return Math.floor((first + last) / 2); })()";

/// Where the light marker is drawn on the first panel, as fractions of
/// the panel (its centre), or null when hidden.
const MARKER: &str = "(() => { const c = document.querySelector('#panels canvas'); \
     const l = c.parentElement.querySelector('.light'); if (l.hidden) return null; \
     const r = c.getBoundingClientRect(), m = l.getBoundingClientRect(); \
     return [((m.left + m.right) / 2 - r.left) / r.width, ((m.top + m.bottom) / 2 - r.top) / r.height, \
       l.classList.contains('behind')]; })()";

/// Where the light at (`az`, `el`) degrees projects on the unit sphere's
/// panels (as fractions of the panel), computed here through the default
/// camera, apart from the page.
fn expected_marker(az: f32, el: f32) -> (f32, f32) {
    let camera = shadelab::scene::Camera::default();
    let (a, e) = (az.to_radians(), el.to_radians());
    let l = glam::Vec3::new(a.sin() * e.cos(), e.sin(), a.cos() * e.cos());
    let ndc = (camera.projection(1.0) * camera.view()).project_point3(l);
    ((ndc.x + 1.0) / 2.0, (ndc.y + 1.0) / 2.0)
}

fn assert_marker_at(browser: &mut Browser, (x, y): (f32, f32), tolerance: f32, what: &str) {
    let marker = browser.eval(MARKER);
    let (mx, my) = (
        marker[0].as_f64().unwrap_or(f64::NAN) as f32,
        marker[1].as_f64().unwrap_or(f64::NAN) as f32,
    );
    assert!(
        (mx - x).abs() <= tolerance && (my - y).abs() <= tolerance,
        "{what}: the light is drawn at {marker}, expected ({x}, {y})"
    );
}

/// The explorer on a lecture hall's projector, at 1280x720 and 1920x1080:
/// the panels, the difference map and the profile in view without
/// scrolling; controls that do not apply disabled (and enabled when they
/// do); the light drawn where the render's projection puts it and dragged
/// there (the render follows, through previews, to a full frame); the
/// profile on the highlight's row; presentation mode (key and button)
/// hiding the controls and enlarging panels and text. Screenshots of each
/// state go to target/test-output/serve-browser/projector-*.png.
#[test]
fn the_explorer_fits_a_projector() {
    let mut server = Served::start(&[]);
    let dir = common::command::scratch("serve-browser", "projector");
    for (width, height) in [(1280u32, 720u32), (1920, 1080)] {
        let name = format!("projector-{width}x{height}");
        let mut browser = Browser::open(
            &server.url("/"),
            dir.join(format!("chromium-{width}")),
            (width, height),
        );
        set_viewport(&mut browser, (width, height));
        browser.wait_for(
            "typeof window.shadelabFrames === 'function' && window.shadelabFrames() >= 1",
            90,
        );
        let outside = browser.eval(OUTSIDE);
        screenshot(&mut browser, &name);
        assert_eq!(outside, serde_json::json!([]), "{name}: out of view");

        // Under the default directional light, on the UV sphere: no spot,
        // no distance, no subdivisions.
        let disabled =
            "['dist', 'cutoff', 'exponent', 'slices', 'stacks', 'subdivisions', 'shininess'] \
            .map((id) => document.getElementById(id).disabled)";
        assert_eq!(
            browser.eval(disabled),
            serde_json::json!([true, true, true, false, false, true, false]),
            "{name}: directional light, UV sphere"
        );

        // The light where the camera projects it; the profile on the
        // Phong panel's brightest row (checked against the pixels in
        // serve_http): here, its middle is the marker's half-vector row.
        assert_marker_at(&mut browser, expected_marker(-30.0, 35.0), 0.004, &name);
        assert_eq!(
            browser.eval("document.getElementById('onhighlight').checked"),
            serde_json::json!(true)
        );
        let row = browser.eval("window.shadelabProfile.row").as_u64().unwrap();
        let shown = browser.eval("+document.getElementById('row').value");
        assert_eq!(shown.as_u64(), Some(row), "the slider shows the row used");
        assert!(
            (150..256).contains(&row),
            "{name}: row {row} is not on the upper left highlight"
        );
        assert_eq!(
            browser.eval(BRIGHTEST_PHONG_ROW).as_u64(),
            Some(row),
            "{name}: the profile is not on the Phong panel's brightest row"
        );

        // Dragging the light on a panel: previews while held, the full
        // frame on release, and the light ends under the pointer.
        let before = frames(&mut browser);
        browser.eval(
            "(() => { const c = document.querySelector('#panels canvas'); const r = c.getBoundingClientRect(); \
             const at = (fx, fy) => ({bubbles: true, clientX: r.left + fx * r.width, clientY: r.top + fy * r.height}); \
             c.dispatchEvent(new PointerEvent('pointerdown', at(0.62, 0.40))); \
             c.dispatchEvent(new PointerEvent('pointermove', at(0.66, 0.36))); return true; })()",
        );
        wait_for_frame_after(&mut browser, before);
        let preview = browser.eval(
            "[window.shadelabTimings[window.shadelabTimings.length - 1].preview, \
              document.querySelector('#panels canvas').width]",
        );
        assert_eq!(
            preview,
            serde_json::json!([true, 256]),
            "{name}: a preview while held"
        );
        screenshot(&mut browser, &format!("{name}-dragging"));
        browser.eval(
            "(() => { const c = document.querySelector('#panels canvas'); const r = c.getBoundingClientRect(); \
             c.dispatchEvent(new PointerEvent('pointerup', {bubbles: true, clientX: r.left + 0.66 * r.width, \
               clientY: r.top + 0.36 * r.height})); return true; })()",
        );
        browser.wait_for(
            "!window.shadelabTimings[window.shadelabTimings.length - 1].preview \
             && document.querySelector('#panels canvas').width === 512",
            60,
        );
        let search = browser.eval("location.search");
        assert!(
            search.as_str().unwrap().contains("az="),
            "{name}: the drag did not move the light: {search}"
        );
        // Rounded to whole degrees: about 3.5 pixels of 512 here.
        assert_marker_at(
            &mut browser,
            (0.66, 0.36),
            0.012,
            &format!("{name} after the drag"),
        );
        // On the near side: the sphere's point under the pointer, not the
        // one behind it on the same ray.
        assert_eq!(
            browser.eval(MARKER)[2],
            serde_json::json!(false),
            "{name}: the dragged light went behind the sphere"
        );
        let (az, el) = (
            browser
                .eval("+document.getElementById('az').value")
                .as_f64()
                .unwrap() as f32,
            browser
                .eval("+document.getElementById('el').value")
                .as_f64()
                .unwrap() as f32,
        );
        assert_marker_at(&mut browser, expected_marker(az, el), 0.004, &name);
        let row = browser.eval("window.shadelabProfile.row").as_u64().unwrap();
        assert_eq!(
            browser.eval(BRIGHTEST_PHONG_ROW).as_u64(),
            Some(row),
            "{name}"
        );
        assert!(
            row < 256,
            "{name}: the light moved up and right, the highlight row {row} did not follow"
        );
        screenshot(&mut browser, &format!("{name}-dragged"));

        // A spot light: its cutoff, exponent and distance apply.
        let before = frames(&mut browser);
        browser.eval(
            "(() => { const s = document.getElementById('light'); s.value = 'spot'; \
             s.dispatchEvent(new Event('input', {bubbles: true})); return true; })()",
        );
        wait_for_frame_after(&mut browser, before);
        assert_eq!(
            browser.eval(disabled),
            serde_json::json!([false, false, false, false, false, true, false]),
            "{name}: spot light"
        );
        let before = frames(&mut browser);
        browser.eval(
            "(() => { const s = document.getElementById('mesh'); s.value = 'icosphere'; \
             s.dispatchEvent(new Event('input', {bubbles: true})); return true; })()",
        );
        wait_for_frame_after(&mut browser, before);
        assert_eq!(
            browser.eval(disabled),
            serde_json::json!([false, false, false, true, true, false, false]),
            "{name}: icosphere"
        );
        screenshot(&mut browser, &format!("{name}-spot"));
        // This spot (5 from the origin, the eye at 3.5) is behind the eye:
        // no marker, and the panel says so.
        assert_eq!(
            browser.eval(MARKER),
            Value::Null,
            "{name}: spot behind the eye"
        );
        assert_eq!(
            browser.eval("document.querySelector('#panels .light-note').textContent"),
            serde_json::json!("the light is behind the eye")
        );

        // Dragging it over the sphere's lit side keeps it on the viewer's
        // side (the ray meets its distance's sphere, which holds the eye,
        // only behind the surface).
        let before = frames(&mut browser);
        browser.eval(
            "(() => { const c = document.querySelector('#panels canvas'); const r = c.getBoundingClientRect(); \
             const at = {bubbles: true, clientX: r.left + 0.4 * r.width, clientY: r.top + 0.45 * r.height}; \
             c.dispatchEvent(new PointerEvent('pointerdown', at)); \
             c.dispatchEvent(new PointerEvent('pointerup', at)); return true; })()",
        );
        wait_for_frame_after(&mut browser, before);
        let az = browser
            .eval("+document.getElementById('az').value")
            .as_f64()
            .unwrap();
        assert!(
            (-60.0..0.0).contains(&az),
            "{name}: the spot was dragged to azimuth {az}, not in front and to the left"
        );

        // All four models side by side still fit.
        let before = frames(&mut browser);
        browser.eval(
            "(() => { for (const m of ['flat', 'interpolation']) \
               document.querySelector('input[name=model][value=' + m + ']').checked = true; \
             document.getElementById('controls').dispatchEvent(new Event('input', {bubbles: true})); \
             return true; })()",
        );
        wait_for_frame_after(&mut browser, before);
        browser.wait_for(
            "document.querySelectorAll('#panels canvas').length === 4",
            60,
        );
        // The pair chosen before stays (the page used to leave it out of
        // the query, and the server took flat against phong).
        assert_eq!(
            browser.eval("document.getElementById('pair').textContent"),
            serde_json::json!("gouraud against phong (log)"),
            "{name}: the difference pair"
        );
        let outside = browser.eval(OUTSIDE);
        screenshot(&mut browser, &format!("{name}-four"));
        assert_eq!(
            outside,
            serde_json::json!([]),
            "{name}: four models out of view"
        );

        // Presentation mode, by its key: no controls, bigger panels and
        // text, still all in view; the button leaves it.
        let panel_width = |b: &mut Browser| {
            b.eval("document.querySelector('#panels canvas').getBoundingClientRect().width")
                .as_f64()
                .unwrap()
        };
        let font = |b: &mut Browser| {
            b.eval("parseFloat(getComputedStyle(document.body).fontSize)")
                .as_f64()
                .unwrap()
        };
        let (normal_width, normal_font) = (panel_width(&mut browser), font(&mut browser));
        browser.eval(
            "document.dispatchEvent(new KeyboardEvent('keydown', {key: 'p', bubbles: true})); true",
        );
        assert_eq!(
            browser.eval(
                "[document.body.classList.contains('presenting'), \
                document.getElementById('controls').offsetParent === null]"
            ),
            serde_json::json!([true, true]),
            "{name}: presentation mode"
        );
        let (wide, big) = (panel_width(&mut browser), font(&mut browser));
        let outside = browser.eval(OUTSIDE);
        screenshot(&mut browser, &format!("{name}-presenting"));
        assert!(
            // At 720 rows the height bounds the panels (the profile and the
            // metrics share it): they gain the controls' width, the text half
            // its size.
            wide > 1.08 * normal_width && big > 1.3 * normal_font,
            "{name}: presentation panels {wide} (were {normal_width}), text {big} (was {normal_font})"
        );
        assert_eq!(
            outside,
            serde_json::json!([]),
            "{name} presenting: out of view"
        );
        browser.eval("document.getElementById('present').click(); true");
        assert_eq!(
            browser.eval("document.body.classList.contains('presenting')"),
            serde_json::json!(false)
        );
        let problems: Vec<&String> = browser
            .console
            .iter()
            .filter(|m| !m.starts_with("log verbose") && !m.starts_with("log info"))
            .collect();
        assert!(problems.is_empty(), "the page logged: {problems:?}");
    }
    server.assert_healthy();
}

/// `serve MODEL` opens on the model in the page: "the scene's" chosen, the
/// model's triangles drawn, no mesh key in the address; a screenshot at
/// 1280x720 (projector-model.png).
#[test]
fn the_page_opens_on_the_model_it_was_given() {
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/obj/cube.obj");
    let mut server = Served::start(&[model]);
    let dir = common::command::scratch("serve-browser", "model");
    let mut browser = Browser::open(&server.url("/"), dir.join("chromium"), (1280, 720));
    set_viewport(&mut browser, (1280, 720));
    browser.wait_for(
        "typeof window.shadelabFrames === 'function' && window.shadelabFrames() >= 1",
        90,
    );
    screenshot(&mut browser, "projector-model");
    assert_eq!(
        browser.eval("document.getElementById('mesh').value"),
        serde_json::json!("scene")
    );
    let status = browser.eval("document.getElementById('status').textContent");
    assert!(
        status.as_str().unwrap().contains("panels of 12 triangles"),
        "not the cube: {status}"
    );
    assert_eq!(browser.eval("location.search"), serde_json::json!(""));
    server.assert_healthy();
}
