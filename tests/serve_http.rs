//! `shadelab serve` at the HTTP level: hostile requests get a clear 4xx
//! (never a crash, never a file), the concurrency bound answers 503, a
//! newer frame from the same page replaces a waiting one, and a bounded
//! load test of several dragging clients runs without errors with flat
//! memory (its throughput and latency percentiles are printed).

use std::net::TcpStream;
use std::time::{Duration, Instant};

mod common;
use common::serve::{raw, Served};

fn text(body: &[u8]) -> String {
    String::from_utf8_lossy(body).to_string()
}

#[test]
fn hostile_requests_get_a_clear_refusal_and_the_server_keeps_serving() {
    let mut server = Served::start(&[]);
    let huge = "9".repeat(400);
    let long_query = format!("az={}", "1".repeat(3000));
    let cases: Vec<(String, u16, &str)> = vec![
        (
            "/frame?size=10".into(),
            400,
            "size must be between 64 and 1024",
        ),
        (
            format!("/frame?size={huge}"),
            400,
            "size must be a whole number",
        ),
        (
            "/frame?size=-512".into(),
            400,
            "size must be a whole number",
        ),
        ("/frame?size=512&size=512".into(), 400, "more than once"),
        ("/frame?az=1e999".into(), 400, "az must be between"),
        ("/frame?el=NaN".into(), 400, "el must be between"),
        ("/frame?dist=0".into(), 400, "dist must be between"),
        ("/frame?cutoff=91".into(), 400, "cutoff must be between"),
        (
            "/frame?exponent=abc".into(),
            400,
            "exponent must be a number",
        ),
        (
            "/frame?shininess=0.1".into(),
            400,
            "shininess must be between 0.5 and 256",
        ),
        (
            "/frame?shininess=300".into(),
            400,
            "shininess must be between 0.5 and 256",
        ),
        (
            "/frame?specular=cook".into(),
            400,
            "specular must be blinn or phong",
        ),
        ("/frame?light=area".into(), 400, "light must be"),
        (
            "/frame?components=".into(),
            400,
            "components needs at least one",
        ),
        ("/frame?components=glow".into(), 400, "unknown term 'glow'"),
        ("/frame?models=phong".into(), 400, "2 to 4"),
        ("/frame?models=flat,flat".into(), 400, "twice"),
        ("/frame?models=a,b".into(), 400, "unknown shading model"),
        (
            "/frame?models=flat,gouraud,phong,interpolation,phong".into(),
            400,
            "2 to 4",
        ),
        (
            "/frame?pair=flat,phong".into(),
            400,
            "not one of the models",
        ),
        ("/frame?pair=phong".into(), 400, "pair needs TEST,REFERENCE"),
        ("/frame?mesh=/etc/passwd".into(), 400, "mesh must be"),
        ("/frame?mesh=file:../scene.toml".into(), 400, "mesh must be"),
        (
            "/frame?slices=2".into(),
            400,
            "slices must be between 3 and 256",
        ),
        (
            "/frame?stacks=100000".into(),
            400,
            "stacks must be between 2 and 128",
        ),
        (
            "/frame?subdivisions=9".into(),
            400,
            "subdivisions must be between 0 and 6",
        ),
        ("/frame?local=2".into(), 400, "local must be 0 or 1"),
        (
            "/frame?twosided=maybe".into(),
            400,
            "twosided must be 0 or 1",
        ),
        ("/frame?overlay=arrows".into(), 400, "unknown overlay"),
        (
            "/frame?size=128&row=128".into(),
            400,
            "row must be between 0 and 127",
        ),
        ("/frame?row=-3".into(), 400, "row must be a whole number"),
        ("/frame?row=1e3".into(), 400, "row must be a whole number"),
        ("/frame?row=4&row=5".into(), 400, "more than once"),
        ("/frame?client=../../x".into(), 400, "client must be"),
        (
            "/frame?path=/etc/passwd".into(),
            400,
            "unknown parameter 'path'",
        ),
        ("/frame?az=%G0".into(), 400, "malformed %-escape"),
        ("/frame?az=%C0%AF".into(), 400, "not UTF-8"),
        (format!("/frame?{long_query}"), 400, "at most 2048"),
        ("/save?size=2000".into(), 400, "size must be between"),
        ("/etc/passwd".into(), 404, "not found"),
        ("/../../../../etc/passwd".into(), 404, "not found"),
        ("/%2e%2e/%2e%2e/etc/passwd".into(), 404, "not found"),
        ("/app.js/../../Cargo.toml".into(), 404, "not found"),
        ("//etc/passwd".into(), 404, "not found"),
        ("/assets/serve/app.js".into(), 404, "not found"),
        ("/index.html%00".into(), 404, "not found"),
    ];
    for (target, status, reason) in &cases {
        let (got, body) = server.get(target);
        let body = text(&body);
        assert_eq!(got, *status, "{target}: {body}");
        assert!(
            body.contains(reason),
            "{target}: expected '{reason}' in {body:?}"
        );
        assert!(!body.contains("root:"), "{target} leaked a file");
    }
    let raw_cases: Vec<(Vec<u8>, u16, &str)> = vec![
        (
            b"POST /frame HTTP/1.1\r\nContent-Length: 2\r\n\r\nhi".to_vec(),
            405,
            "only GET and HEAD",
        ),
        (b"DELETE / HTTP/1.1\r\n\r\n".to_vec(), 405, "only GET"),
        (
            b"GET /frame HTTP/1.1\r\nContent-Length: 5\r\n\r\nhello".to_vec(),
            400,
            "carries no body",
        ),
        (
            b"GET / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n".to_vec(),
            400,
            "carries no body",
        ),
        (
            b"GET / HTTP/2.0\r\n\r\n".to_vec(),
            505,
            "unsupported protocol",
        ),
        (b"GET /\r\n\r\n".to_vec(), 400, "malformed request line"),
        (
            b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03\r\n\r\n".to_vec(),
            400,
            "",
        ),
        (
            b"GET http://evil/ HTTP/1.1\r\n\r\n".to_vec(),
            400,
            "must be a path",
        ),
        (
            format!("GET / HTTP/1.1\r\nX-Big: {}\r\n\r\n", "a".repeat(10_000)).into_bytes(),
            431,
            "exceeds 8192 bytes",
        ),
        (b"GET / HTTP/1.1".to_vec(), 400, "closed mid-request"),
    ];
    for (request, status, reason) in &raw_cases {
        let (got, body) = server.raw(request);
        assert_eq!(got, *status, "{:?}: {}", text(request), text(&body));
        if !reason.is_empty() {
            assert!(
                text(&body).contains(reason),
                "{:?}: {}",
                text(request),
                text(&body)
            );
        }
    }
    // HEAD gives the head only; the page and a frame still work.
    let (status, body) = server.raw(b"HEAD / HTTP/1.1\r\n\r\n");
    assert_eq!((status, body.len()), (200, 0));
    let (status, body) = server.get("/");
    assert_eq!(status, 200);
    assert!(text(&body).contains("shadelab explorer"));
    let (status, body) = server.get("/frame?size=64&slices=6&stacks=3");
    assert_eq!(status, 200, "{}", text(&body));
    let json: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(json["panels"].as_array().unwrap().len(), 2);
    server.assert_healthy();
}

#[test]
fn a_bounded_number_is_served_at_once_and_the_rest_get_503() {
    // Two workers and eight waiting places (and the channel's hand-over
    // to a waiting worker). A silent connection holds its place for 0.25 s
    // at most while the server is short of workers, so on a loaded machine
    // one batch of silent connections may be gone before the request that
    // should find them: a thread keeps opening them instead (each held for
    // the last 64 opened), and the request is asked until one finds every
    // place taken.
    let mut server = Served::start(&["--workers", "2"]);
    let address = server.address;
    let flooding = std::sync::atomic::AtomicBool::new(true);
    let deadline = Instant::now() + Duration::from_secs(10);
    let (status, body) = std::thread::scope(|threads| {
        threads.spawn(|| {
            let mut held = std::collections::VecDeque::new();
            while flooding.load(std::sync::atomic::Ordering::Relaxed) {
                if let Ok(connection) = TcpStream::connect(address) {
                    held.push_back(connection);
                }
                if held.len() > 64 {
                    held.pop_front();
                }
                std::thread::sleep(Duration::from_millis(5));
            }
        });
        // Let the first silent connections fill the places.
        std::thread::sleep(Duration::from_millis(100));
        let answer = loop {
            let start = Instant::now();
            let (status, body) = server.get("/");
            if status == 503 {
                assert!(
                    start.elapsed() < Duration::from_secs(2),
                    "503 took {:?}",
                    start.elapsed()
                );
                break (status, body);
            }
            if Instant::now() > deadline {
                break (status, body);
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        flooding.store(false, std::sync::atomic::Ordering::Relaxed);
        answer
    });
    assert_eq!(status, 503, "never refused: {}", text(&body));
    assert!(text(&body).contains("busy"));
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let (status, _) = server.get("/");
        if status == 200 {
            break;
        }
        assert!(Instant::now() < deadline, "the server did not recover");
        std::thread::sleep(Duration::from_millis(50));
    }
    server.assert_healthy();
}

#[test]
fn clients_trickling_their_heads_do_not_starve_the_others() {
    use std::io::Write as _;
    // Forty connections each sending a byte of a request head every two
    // seconds, for a bounded eight seconds: every other request is still
    // answered within a few seconds (the head deadline counts in all, and
    // shortens while the server is short of workers).
    let mut server = Served::start(&[]);
    let address = server.address;
    let stop = Instant::now() + Duration::from_secs(8);
    let slow: Vec<_> = (0..40)
        .map(|_| {
            std::thread::spawn(move || {
                let Ok(mut stream) = TcpStream::connect(address) else {
                    return;
                };
                for byte in b"GET / HTTP/1.1\r\nX-Slow: yes" {
                    if Instant::now() > stop || stream.write_all(&[*byte]).is_err() {
                        return;
                    }
                    std::thread::sleep(Duration::from_secs(2));
                }
            })
        })
        .collect();
    // The first second: the forty arrive and the first of them are let go.
    std::thread::sleep(Duration::from_secs(1));
    let mut worst = Duration::ZERO;
    while Instant::now() < stop {
        let start = Instant::now();
        let (status, body) = server.get("/style.css");
        let took = start.elapsed();
        worst = worst.max(took);
        assert_eq!(status, 200, "after {took:?}: {}", text(&body));
        std::thread::sleep(Duration::from_millis(250));
    }
    assert!(worst < Duration::from_secs(4), "a request waited {worst:?}");
    for t in slow {
        t.join().unwrap();
    }
    server.assert_healthy();
}

#[test]
fn only_its_own_host_and_page_get_answers() {
    let mut server = Served::start(&[]);
    let own = server.address.to_string();
    let port = server.address.port();
    let ask = |head: String| server.raw(format!("{head}\r\n\r\n").as_bytes());
    for (head, status) in [
        (format!("GET / HTTP/1.1\r\nHost: {own}"), 200),
        (format!("GET / HTTP/1.1\r\nHost: localhost:{port}"), 200),
        (format!("GET / HTTP/1.1\r\nHost: rebound.example:{port}"), 421),
        (format!("GET /frame?size=64 HTTP/1.1\r\nHost: rebound.example:{port}"), 421),
        (
            format!("GET /frame?size=64 HTTP/1.1\r\nHost: {own}\r\nSec-Fetch-Site: cross-site"),
            403,
        ),
        (
            format!("GET /save?size=64 HTTP/1.1\r\nHost: {own}\r\nOrigin: http://evil.example"),
            403,
        ),
        (
            format!("GET /frame?size=64 HTTP/1.1\r\nHost: {own}\r\nOrigin: http://{own}\r\nSec-Fetch-Site: same-origin"),
            200,
        ),
    ] {
        let (got, body) = ask(head.clone());
        assert_eq!(got, status, "{head}: {}", text(&body));
    }
    server.assert_healthy();
}

#[test]
fn the_page_is_not_told_absolute_paths() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("serve-paths");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("secret-place.toml");
    std::fs::write(&scene, "[[object]]\nmesh = \"cube\"\n").unwrap();
    let mut server = Served::start(&[scene.to_str().unwrap()]);
    let (status, body) = server.get("/frame?size=64");
    assert_eq!(status, 200, "{}", text(&body));
    let json: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let command = json["command"].as_str().unwrap();
    assert!(command.contains("secret-place.toml"), "{command}");
    assert!(!command.contains(dir.to_str().unwrap()), "{command}");
    server.assert_healthy();
}

/// Rec. 709 luma of an 8-bit RGB pixel, 0 to 1 (written here, apart from
/// the profile code it checks).
fn luma(p: [u8; 4]) -> f64 {
    (0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])) / 255.0
}

/// The live profile is the chosen row of the very panels the frame
/// carries: each model's value at pixel i is the luma of that panel's
/// pixel (i, row), `null` where it shows the background; the analytic
/// sphere (the built-in scene is the unit sphere) comes last and Phong
/// follows it closely. The reference is the decoded panel PNGs.
#[test]
fn a_frame_carries_the_scanline_profile_of_its_row() {
    use base64::Engine as _;
    let mut server = Served::start(&[]);
    let (size, row) = (128u32, 52u32);
    let (status, body) = server.get(&format!(
        "/frame?size={size}&row={row}&slices=16&stacks=8&overlay=wireframe"
    ));
    assert_eq!(status, 200, "{}", text(&body));
    let json: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let profile = &json["profile"];
    assert_eq!(profile["row"].as_u64(), Some(u64::from(row)));
    let series = profile["series"].as_array().unwrap();
    let labels: Vec<&str> = series
        .iter()
        .map(|s| s["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["gouraud", "phong", "analytic sphere"]);
    assert!(json["command"]
        .as_str()
        .unwrap()
        .ends_with(&format!("--profile row:{row}")));
    // Without the overlay the panels are the plain renders the profile
    // measures.
    let (status, plain) = server.get(&format!("/frame?size={size}&row={row}&slices=16&stacks=8"));
    assert_eq!(status, 200, "{}", text(&plain));
    let plain: serde_json::Value = serde_json::from_slice(&plain).unwrap();
    assert_eq!(
        plain["profile"], json["profile"],
        "the overlay changed the profile"
    );
    for (k, panel) in plain["panels"].as_array().unwrap().iter().enumerate() {
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(panel["png"].as_str().unwrap())
            .unwrap();
        let image = image::load_from_memory(&bytes).unwrap().to_rgba8();
        let background = image.get_pixel(0, 0).0;
        let values = series[k]["values"].as_array().unwrap();
        assert_eq!(values.len(), size as usize);
        let mut surface = 0;
        for (x, v) in values.iter().enumerate() {
            let p = image.get_pixel(x as u32, row).0;
            if p == background {
                assert!(
                    v.is_null(),
                    "{}: pixel {x} is background, got {v}",
                    labels[k]
                );
            } else {
                let v = v
                    .as_f64()
                    .unwrap_or_else(|| panic!("{}: pixel {x} has no value", labels[k]));
                assert!(
                    (v - luma(p)).abs() <= 1e-5,
                    "{}: pixel {x}: {v} against {}",
                    labels[k],
                    luma(p)
                );
                surface += 1;
            }
        }
        assert!(
            surface > size / 3,
            "{}: {surface} surface pixels on row {row}",
            labels[k]
        );
    }
    let (phong, truth) = (
        series[1]["values"].as_array().unwrap(),
        series[2]["values"].as_array().unwrap(),
    );
    let both: Vec<f64> = phong
        .iter()
        .zip(truth)
        .filter_map(|(p, t)| Some((p.as_f64()? - t.as_f64()?).abs()))
        .collect();
    assert!(both.len() > (size / 3) as usize);
    let mean = both.iter().sum::<f64>() / both.len() as f64;
    assert!(
        mean < 0.05,
        "phong is {mean} from the analytic sphere on average"
    );
    server.assert_healthy();
}

#[test]
fn a_newer_frame_from_the_same_page_replaces_the_waiting_one() {
    let mut server = Served::start(&[]);
    let address = server.address;
    // A slow frame keeps the renderer busy while the page's two arrive.
    let slow = std::thread::spawn(move || {
        raw(address, b"GET /frame?size=1024&subdivisions=6&mesh=icosphere&models=flat,interpolation,gouraud,phong HTTP/1.1\r\n\r\n")
    });
    std::thread::sleep(Duration::from_millis(100));
    let first = std::thread::spawn(move || {
        raw(
            address,
            b"GET /frame?size=64&az=1&client=page1 HTTP/1.1\r\n\r\n",
        )
    });
    std::thread::sleep(Duration::from_millis(50));
    let (second, _) = raw(
        address,
        b"GET /frame?size=64&az=2&client=page1 HTTP/1.1\r\n\r\n",
    );
    let (first, body) = first.join().unwrap();
    assert_eq!(slow.join().unwrap().0, 200);
    assert_eq!(second, 200);
    assert_eq!(first, 409, "{}", text(&body));
    assert!(text(&body).contains("superseded"));
    server.assert_healthy();
}

fn rss_kib(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

#[test]
fn load_several_clients_dragging_for_a_fixed_time() {
    const CLIENTS: usize = 4;
    const SECONDS: u64 = 4;
    let mut server = Served::start(&[]);
    let address = server.address;
    let run = |seconds: u64| {
        let threads: Vec<_> = (0..CLIENTS)
            .map(|c| {
                std::thread::spawn(move || {
                    let end = Instant::now() + Duration::from_secs(seconds);
                    let mut latencies = Vec::new();
                    let mut errors = Vec::new();
                    let mut step = 0;
                    while Instant::now() < end {
                        step += 1;
                        let az = (step * 7 + c * 40) % 360;
                        let target = format!(
                            "/frame?az={}&el=30&slices=64&stacks=32&size=256&client=load{c}",
                            az as i64 - 180
                        );
                        let start = Instant::now();
                        let (status, body) =
                            raw(address, format!("GET {target} HTTP/1.1\r\n\r\n").as_bytes());
                        latencies.push(start.elapsed().as_secs_f64() * 1e3);
                        if status != 200 {
                            errors.push(format!("{status}: {}", text(&body)));
                        }
                    }
                    (latencies, errors)
                })
            })
            .collect();
        let mut latencies = Vec::new();
        let mut errors = Vec::new();
        for t in threads {
            let (l, e) = t.join().unwrap();
            latencies.extend(l);
            errors.extend(e);
        }
        (latencies, errors)
    };
    // Warm up (pipelines, mesh, frame slots), then measure.
    let _ = run(1);
    let warm = rss_kib(server.pid());
    let (mut latencies, errors) = run(SECONDS);
    let after = rss_kib(server.pid());
    assert!(
        errors.is_empty(),
        "errors under load: {:?}",
        &errors[..errors.len().min(5)]
    );
    latencies.sort_by(f64::total_cmp);
    println!(
        "load: {CLIENTS} clients for {SECONDS} s at 256x256, 3968 triangles, gouraud+phong: {} frames, \
         {:.1} frames/s, latency p50 {:.1} ms, p95 {:.1} ms, max {:.1} ms; RSS {} -> {} MiB",
        latencies.len(),
        latencies.len() as f64 / SECONDS as f64,
        percentile(&latencies, 0.5),
        percentile(&latencies, 0.95),
        latencies[latencies.len() - 1],
        warm / 1024,
        after / 1024
    );
    assert!(latencies.len() >= CLIENTS, "hardly any frame was served");
    // Flat: no growth beyond noise once warm (a leak of one frame's images
    // per request would add hundreds of MiB here).
    assert!(
        after <= warm + warm / 5 + 16 * 1024,
        "memory grew under load: {warm} KiB -> {after} KiB"
    );
    server.assert_healthy();
}

/// `/frame.raw` carries the same frame as `/frame` with the images as raw
/// RGBA pixels: the pixel block's length, the block, then the JSON. The
/// reference is `/frame`'s PNGs decoded by the `image` crate (both come
/// from the same renders; this checks the binary layout the page reads).
/// The second request differs only in the profile row, so its panels are
/// the kept renders: they must equal the first's, and a changed light
/// must change them.
#[test]
fn a_raw_frame_carries_the_panels_and_difference_map_as_pixels() {
    use base64::Engine as _;
    let mut server = Served::start(&[]);
    let query = "size=96&slices=16&stacks=8";
    let (status, body) = server.get(&format!("/frame?{query}"));
    assert_eq!(status, 200, "{}", text(&body));
    let png: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let unpack = |body: &[u8]| -> (serde_json::Value, Vec<u8>) {
        let length = u32::from_le_bytes(body[..4].try_into().unwrap()) as usize;
        let json = serde_json::from_slice(&body[4 + length..]).unwrap();
        (json, body[4..4 + length].to_vec())
    };
    // The layout of docs/serve.md: the fill colour, a row table of spans
    // (first column, column after the last) and the spans' pixels.
    let pixels_of = |at: &serde_json::Value, block: &[u8]| -> image::RgbaImage {
        let number = |key: &str| at[key].as_u64().unwrap() as usize;
        let (w, h) = (number("width"), number("height"));
        let fill: Vec<u8> = at["fill"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as u8)
            .collect();
        let mut bytes = fill.repeat(w * h);
        let (rows, mut from) = (number("rows"), number("offset"));
        for y in 0..h {
            let at = |k: usize| u16::from_le_bytes([block[k], block[k + 1]]) as usize;
            let (first, end) = (at(rows + 4 * y), at(rows + 4 * y + 2));
            if end > first {
                let n = 4 * (end - first);
                bytes[4 * (y * w + first)..][..n].copy_from_slice(&block[from..from + n]);
                from += n;
            }
        }
        image::RgbaImage::from_raw(w as u32, h as u32, bytes).unwrap()
    };
    let decoded = |b64: &serde_json::Value| {
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(b64.as_str().unwrap())
            .unwrap();
        image::load_from_memory(&bytes).unwrap().to_rgba8()
    };
    let mut first = Vec::new();
    for extra in ["", "&row=10"] {
        let (status, body) = server.get(&format!("/frame.raw?{query}{extra}"));
        assert_eq!(status, 200, "{}", text(&body));
        let (json, block) = unpack(&body);
        assert_eq!(json["metrics"], png["metrics"]);
        let panels = json["panels"].as_array().unwrap();
        assert_eq!(panels.len(), 2);
        let mut shown = Vec::new();
        for (k, panel) in panels.iter().enumerate() {
            assert_eq!(panel["model"], png["panels"][k]["model"]);
            let image = pixels_of(&panel["pixels"], &block);
            assert!(
                image == decoded(&png["panels"][k]["png"]),
                "panel {k} of /frame.raw{extra} differs from /frame's"
            );
            shown.push(image);
        }
        assert!(
            pixels_of(&json["difference_pixels"], &block) == decoded(&png["difference_png"]),
            "the difference map of /frame.raw{extra} differs from /frame's"
        );
        if extra.is_empty() {
            first = shown;
        } else {
            assert!(shown == first, "a row change changed the panels");
            assert_eq!(json["profile"]["row"].as_u64(), Some(10));
        }
    }
    let (status, body) = server.get(&format!("/frame.raw?{query}&row=10&az=40"));
    assert_eq!(status, 200, "{}", text(&body));
    let (json, block) = unpack(&body);
    assert!(
        pixels_of(&json["panels"][0]["pixels"], &block) != first[0],
        "a light change left the panel as it was"
    );
    server.assert_healthy();
}

/// A connection to `address` (IPv4) whose receive buffer is a few
/// kilobytes, so that an answer it never reads fills it at once instead
/// of the megabytes loopback would otherwise take in.
fn connect_with_small_window(address: std::net::SocketAddr) -> TcpStream {
    use std::os::fd::FromRawFd as _;
    let std::net::SocketAddr::V4(v4) = address else {
        panic!("the server listens on IPv4 in these tests: {address}");
    };
    // SAFETY: plain socket(2); the result is checked before use.
    let fd = unsafe { libc::socket(libc::AF_INET, libc::SOCK_STREAM | libc::SOCK_CLOEXEC, 0) };
    assert!(fd >= 0, "socket failed");
    let size: libc::c_int = 4096;
    // SAFETY: `fd` is the socket just made; the option value is a live
    // c_int of the size given.
    let set = unsafe {
        libc::setsockopt(
            fd,
            libc::SOL_SOCKET,
            libc::SO_RCVBUF,
            (&size as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        )
    };
    assert_eq!(set, 0, "setsockopt failed");
    let peer = libc::sockaddr_in {
        sin_family: libc::AF_INET as libc::sa_family_t,
        sin_port: v4.port().to_be(),
        sin_addr: libc::in_addr {
            s_addr: u32::from(*v4.ip()).to_be(),
        },
        sin_zero: [0; 8],
    };
    // SAFETY: `peer` is a live sockaddr_in and its size is given.
    let connected = unsafe {
        libc::connect(
            fd,
            (&peer as *const libc::sockaddr_in).cast(),
            std::mem::size_of::<libc::sockaddr_in>() as libc::socklen_t,
        )
    };
    assert_eq!(connected, 0, "connect failed");
    // SAFETY: `fd` is an open, connected socket that nothing else owns.
    unsafe { TcpStream::from_raw_fd(fd) }
}

#[test]
fn clients_that_never_read_their_frames_do_not_starve_the_others() {
    use std::io::Write as _;
    // Twelve pages (more than the eight workers) each ask for a 1024x1024
    // raw frame (two panels, the difference map and more: megabytes) and
    // never read it, for a bounded eight seconds. Every other request is
    // still answered within a few seconds: a stalled answer gives its
    // worker up while others wait, instead of holding it for the whole
    // answer deadline (10 s).
    let mut server = Served::start(&[]);
    let address = server.address;
    let stop = Instant::now() + Duration::from_secs(8);
    let silent: Vec<_> = (0..12)
        .map(|k| {
            std::thread::spawn(move || {
                let mut stream = connect_with_small_window(address);
                let request = format!(
                    "GET /frame.raw?size=1024&client=silent{k} HTTP/1.1\r\nHost: {address}\r\n\r\n"
                );
                stream.write_all(request.as_bytes()).unwrap();
                // Held open, never read.
                while Instant::now() < stop {
                    std::thread::sleep(Duration::from_millis(100));
                }
                drop(stream);
            })
        })
        .collect();
    std::thread::sleep(Duration::from_millis(500));
    let mut worst = Duration::ZERO;
    while Instant::now() < stop {
        let start = Instant::now();
        let (status, body) = server.get("/style.css");
        let took = start.elapsed();
        worst = worst.max(took);
        assert_eq!(status, 200, "after {took:?}: {}", text(&body));
        std::thread::sleep(Duration::from_millis(250));
    }
    eprintln!("slowest answer beside twelve silent pages: {worst:?}");
    assert!(worst < Duration::from_secs(4), "a request waited {worst:?}");
    for t in silent {
        t.join().unwrap();
    }
    server.assert_healthy();
}

/// The explorer's normals and lights toggles (`overlay=normals,lights`)
/// reach the panels: green normal lines and the magenta light drawing on
/// each, and the equivalent command carries the flag.
#[test]
fn the_normals_and_lights_overlays_reach_the_panels() {
    use base64::Engine as _;
    let mut server = Served::start(&[]);
    let (status, body) = server.get("/frame?size=96&slices=8&stacks=4&overlay=normals,lights");
    assert_eq!(status, 200, "{}", text(&body));
    let json: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert!(
        json["command"]
            .as_str()
            .unwrap()
            .contains("--overlay normals,lights"),
        "{}",
        json["command"]
    );
    for panel in json["panels"].as_array().unwrap() {
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(panel["png"].as_str().unwrap())
            .unwrap();
        let image = image::load_from_memory(&bytes).unwrap().to_rgba8();
        let count = |wanted: fn(&[u8; 4]) -> bool| image.pixels().filter(|p| wanted(&p.0)).count();
        let green = count(|p| p[1] > 200 && p[0] < 100 && p[2] < 100);
        let magenta = count(|p| p[0] > 200 && p[2] > 200 && p[1] < 120);
        assert!(green > 20, "{green} normal-line pixels");
        assert!(magenta > 5, "{magenta} light pixels");
    }
    server.assert_healthy();
}

/// `serve MODEL` opens on the model: the page is told to start on the
/// scene's meshes and a query that names no mesh renders the model's
/// triangles, not a sphere wearing its texture; the sphere is still one
/// choice away. Without a model the page starts on the UV sphere.
#[test]
fn a_server_given_a_model_starts_on_it() {
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/obj/cube.obj");
    let mut server = Served::start(&[model]);
    let (status, page) = server.get("/");
    assert_eq!(status, 200);
    assert!(
        text(&page).contains("data-mesh=\"scene\""),
        "the page is not told to start on the model"
    );
    let (status, body) = server.get("/frame?size=64");
    assert_eq!(status, 200, "{}", text(&body));
    let json: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(json["triangles"].as_u64(), Some(12), "the cube's triangles");
    assert!(!json["command"].as_str().unwrap().contains("--mesh"));
    let (status, body) = server.get("/frame?size=64&mesh=uv-sphere");
    assert_eq!(status, 200, "{}", text(&body));
    let json: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(json["triangles"].as_u64(), Some(2 * 12 * 7));
    server.assert_healthy();

    let mut plain = Served::start(&[]);
    let (_, page) = plain.get("/");
    assert!(text(&page).contains("data-mesh=\"uv-sphere\""));
    plain.assert_healthy();
}

fn decode_panel(panel: &serde_json::Value) -> image::RgbaImage {
    use base64::Engine as _;
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(panel["png"].as_str().unwrap())
        .unwrap();
    image::load_from_memory(&bytes).unwrap().to_rgba8()
}

/// Without a chosen row the profile runs through the highlight: the row of
/// the Phong panel's brightest pixels (found here in the decoded PNG), which
/// is within a few pixels of where the unit sphere's normal is the half
/// vector (Blinn's highlight under an infinite viewer, computed here from
/// the camera). A preview is half the side and says so; its command is the
/// full frame's.
#[test]
fn the_profile_starts_on_the_highlight_and_a_preview_is_half_size() {
    let mut server = Served::start(&[]);
    let size = 256u32;
    for (az, el) in [(-30.0f32, 35.0f32), (40.0, -20.0), (0.0, 0.0)] {
        let (status, body) = server.get(&format!("/frame?size={size}&az={az}&el={el}"));
        assert_eq!(status, 200, "{}", text(&body));
        let json: serde_json::Value = serde_json::from_slice(&body).unwrap();
        let phong = decode_panel(&json["panels"][1]);
        assert_eq!(json["panels"][1]["model"].as_str(), Some("phong"));
        let background = phong.get_pixel(0, 0).0;
        let mut best = -1.0;
        let mut rows = Vec::new();
        for (x, y, p) in phong.enumerate_pixels() {
            let _ = x;
            if p.0 == background {
                continue;
            }
            let l = luma(p.0);
            if l > best + 1e-12 {
                best = l;
                rows = vec![y];
            } else if (l - best).abs() <= 1e-12 {
                rows.push(y);
            }
        }
        let expected = (rows[0] + rows[rows.len() - 1]) / 2;
        let row = json["profile"]["row"].as_u64().unwrap() as u32;
        assert_eq!(row, expected, "az {az} el {el}: not the brightest row");
        assert!(json["command"]
            .as_str()
            .unwrap()
            .ends_with(&format!("--profile row:{row}")));
        // Where n = h on the unit sphere, through the default camera.
        let camera = shadelab::scene::Camera::default();
        let view = camera.view();
        let (a, e) = (az.to_radians(), el.to_radians());
        let l = glam::Vec3::new(a.sin() * e.cos(), e.sin(), a.cos() * e.cos());
        let h = (view.transform_vector3(l).normalize() + glam::Vec3::Z).normalize();
        let point = view.inverse().transform_vector3(h);
        let ndc = (camera.projection(1.0) * view).project_point3(point);
        let analytic = (ndc.y + 1.0) * 0.5 * size as f32;
        assert!(
            (row as f32 - analytic).abs() <= 0.04 * size as f32,
            "az {az} el {el}: row {row}, the analytic highlight at {analytic}"
        );
    }
    // Save finds the same row, so its command is the frame's.
    let (_, frame) = server.get(&format!(
        "/frame?size={size}&az=40&el=-20&overlay=wireframe"
    ));
    let (status, saved) = server.get(&format!("/save?size={size}&az=40&el=-20&overlay=wireframe"));
    assert_eq!(status, 200, "{}", text(&saved));
    let frame: serde_json::Value = serde_json::from_slice(&frame).unwrap();
    let saved: serde_json::Value = serde_json::from_slice(&saved).unwrap();
    assert_eq!(frame["command"], saved["command"]);
    let (status, body) = server.get(&format!("/frame?size={size}&row=101&preview=1"));
    assert_eq!(status, 200, "{}", text(&body));
    let json: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(json["preview"].as_bool(), Some(true));
    assert_eq!(decode_panel(&json["panels"][0]).dimensions(), (128, 128));
    assert_eq!(json["profile"]["row"].as_u64(), Some(50));
    let command = json["command"].as_str().unwrap();
    assert!(
        command.contains("--size 256") && command.ends_with("--profile row:101"),
        "{command}"
    );
    server.assert_healthy();
}

/// On a textured model the brightest pixel can be a bright texel, so the
/// profile starts on the projected reflection point instead: on the
/// checker-textured cube under the default light (up and left, in front)
/// that is the middle of the front face, whose four vertices share the
/// normal nearest the half vector; projected here with the frame's own
/// matrix.
#[test]
fn on_a_textured_model_the_profile_starts_on_the_reflection_point() {
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/obj/cube.obj");
    let mut server = Served::start(&[model]);
    let size = 256u32;
    let (status, body) = server.get(&format!("/frame?size={size}"));
    assert_eq!(status, 200, "{}", text(&body));
    let json: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let m: Vec<f32> = json["light"]["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap() as f32)
        .collect();
    let m = glam::Mat4::from_cols_slice(&m);
    let centre = m.project_point3(glam::Vec3::new(0.0, 0.0, 1.0));
    let expected = ((centre.y + 1.0) * 0.5 * size as f32) as u64;
    let row = json["profile"]["row"].as_u64().unwrap();
    assert!(
        row.abs_diff(expected) <= 1,
        "row {row}, the front face's middle at {expected}"
    );
    server.assert_healthy();
}
