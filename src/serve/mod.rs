//! `shadelab serve`: the interactive explorer. A small HTTP/1.1 server on
//! `std::net` (GET only, one request per connection) hands the embedded
//! page out and renders on request with one [`Renderer`] shared by every
//! client.
//!
//! Threads: one accepts connections and passes them to a fixed pool of
//! workers through a bounded queue (a full queue gets 503 at once); the
//! workers parse and validate requests; one render thread owns the
//! renderer and takes jobs from a short list in which a newer frame of the
//! same page replaces the older one still waiting (the older request gets
//! 409), so a drag never builds a backlog. Nothing but the scene given at
//! start-up and the embedded assets is ever read.

pub mod view;

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Condvar, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use base64::Engine as _;
use serde::Serialize;

use crate::compare::composite::with_colour_bar;
use crate::compare::difference::{difference_map, DiffScale};
use crate::compare::flip::FlipStats;
use crate::compare::metrics::{measure, Mask, Metrics};
use crate::compare::profile::{Profile, ProfileLine};
use crate::compare::run::{
    background_rgba8, compare, render_contenders_timed, Closeup, CompareOptions, Contender, Render,
};
use crate::compare::{RgbImage, RgbaImage};
use crate::gpu::{Context, ContextOptions, Overlay, RenderSettings, Renderer};
use crate::scene::{Mesh, Scene};
use view::{MeshChoice, View};

/// Most triangles a scene given to `serve` may have (each panel draws them
/// all, twice with an overlay).
pub const MAX_SCENE_TRIANGLES: usize = 1_000_000;
/// Longest request head (request line and headers) accepted, in bytes.
pub const MAX_HEAD: usize = 8192;

const INDEX_HTML: &str = include_str!("../../assets/serve/index.html");
const APP_JS: &str = include_str!("../../assets/serve/app.js");
const STYLE_CSS: &str = include_str!("../../assets/serve/style.css");

/// How the server runs.
pub struct ServeOptions {
    /// Where to listen.
    pub address: SocketAddr,
    /// Worker threads parsing requests (and waiting for renders).
    pub workers: usize,
    /// Connections waiting for a worker before new ones get 503.
    pub queue: usize,
    /// The scene every view starts from.
    pub scene: Scene,
    /// Its file, as given on the command line (for the compare command).
    pub scene_file: Option<String>,
    /// The Vulkan context's options.
    pub context: ContextOptions,
}

/// What can stop the server from starting.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The address cannot be listened on.
    #[error("cannot listen on {address}: {source}")]
    Bind {
        /// The address.
        address: SocketAddr,
        /// The cause.
        source: std::io::Error,
    },
    /// The scene is too big to explore interactively.
    #[error("the scene has {0} triangles; serve accepts at most {MAX_SCENE_TRIANGLES}")]
    TooManyTriangles(usize),
    /// The renderer could not start.
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    /// A thread could not be started.
    #[error("cannot start a thread: {0}")]
    Thread(std::io::Error),
}

/// A started server: listening, its renderer ready.
pub struct Server {
    listener: TcpListener,
    shared: Arc<Shared>,
    workers: usize,
    queue: usize,
    /// The device's name.
    pub device: String,
}

struct Shared {
    jobs: Mutex<VecDeque<Job>>,
    ready: Condvar,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum JobKind {
    Frame,
    Save,
}

struct Job {
    kind: JobKind,
    /// A frame's images as raw pixels in a binary answer (`/frame.raw`)
    /// rather than PNGs in JSON (`/frame`).
    raw: bool,
    client: Option<String>,
    view: View,
    reply: mpsc::Sender<Result<Vec<u8>, JobError>>,
}

enum JobError {
    Superseded,
    Failed(String),
}

impl Server {
    /// Binds, starts the render thread and waits until its renderer exists.
    pub fn start(options: ServeOptions) -> Result<Server, ServeError> {
        let triangles: usize = options
            .scene
            .objects
            .iter()
            .map(|o| o.mesh.triangle_count())
            .sum();
        if triangles > MAX_SCENE_TRIANGLES {
            return Err(ServeError::TooManyTriangles(triangles));
        }
        let listener = TcpListener::bind(options.address).map_err(|source| ServeError::Bind {
            address: options.address,
            source,
        })?;
        let shared = Arc::new(Shared {
            jobs: Mutex::new(VecDeque::new()),
            ready: Condvar::new(),
        });
        let (started, ready) = mpsc::channel();
        let context = options.context.clone();
        let base = options.scene;
        let scene_file = options.scene_file;
        let render_shared = shared.clone();
        thread::Builder::new()
            .name("render".into())
            .spawn(move || {
                let renderer = Context::new(&context).and_then(Renderer::new);
                match renderer {
                    Ok(renderer) => {
                        let _ = started.send(Ok(renderer.context().device_name().to_string()));
                        render_loop(renderer, &render_shared, &base, scene_file.as_deref());
                    }
                    Err(e) => {
                        let _ = started.send(Err(e));
                    }
                }
            })
            .map_err(ServeError::Thread)?;
        let device = ready.recv().map_err(|_| {
            ServeError::Thread(std::io::Error::other("the render thread stopped"))
        })??;
        Ok(Server {
            listener,
            shared,
            workers: options.workers.max(1),
            queue: options.queue.max(1),
            device,
        })
    }

    /// The address listened on (with the port the system chose for port 0).
    pub fn local_address(&self) -> std::io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    /// Serves until the process ends.
    pub fn run(self) -> Result<(), ServeError> {
        let (send, receive) = mpsc::sync_channel::<TcpStream>(self.queue);
        let receive = Arc::new(Mutex::new(receive));
        for i in 0..self.workers {
            let receive = receive.clone();
            let shared = self.shared.clone();
            thread::Builder::new()
                .name(format!("http-{i}"))
                .spawn(move || worker(&receive, &shared))
                .map_err(ServeError::Thread)?;
        }
        accept_loop(&self.listener, &send);
        Ok(())
    }
}

fn accept_loop(listener: &TcpListener, send: &SyncSender<TcpStream>) {
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        match send.try_send(stream) {
            Ok(()) => {}
            Err(TrySendError::Full(mut stream)) => {
                let _ = stream.set_write_timeout(Some(Duration::from_secs(1)));
                let _ = respond(
                    &mut stream,
                    503,
                    "text/plain; charset=utf-8",
                    b"busy: too many requests at once; try again\n",
                    false,
                );
            }
            Err(TrySendError::Disconnected(_)) => return,
        }
    }
}

fn worker(receive: &Mutex<Receiver<TcpStream>>, shared: &Shared) {
    loop {
        let stream = match receive.lock() {
            Ok(r) => r.recv(),
            Err(_) => return,
        };
        let Ok(mut stream) = stream else { return };
        let _ = stream.set_read_timeout(Some(Duration::from_secs(10)));
        let _ = stream.set_write_timeout(Some(Duration::from_secs(30)));
        let _ = handle(&mut stream, shared);
    }
}

/// A parsed request: method, path and query.
#[derive(Debug, PartialEq)]
pub struct Request {
    /// GET or HEAD.
    pub head_only: bool,
    /// The path, not decoded.
    pub path: String,
    /// The query string after `?`, not decoded.
    pub query: String,
}

/// Why a request is refused: status and reason.
#[derive(Debug, PartialEq)]
pub struct Refusal(pub u16, pub String);

/// Parses a request head (everything up to the blank line).
pub fn parse_head(head: &[u8]) -> Result<Request, Refusal> {
    let bad = |why: &str| Refusal(400, why.to_string());
    let text = std::str::from_utf8(head).map_err(|_| bad("the request head is not UTF-8"))?;
    let mut lines = text.split("\r\n");
    let request_line = lines.next().unwrap_or("");
    let parts: Vec<&str> = request_line.split(' ').collect();
    let [method, target, version] = parts.as_slice() else {
        return Err(bad("malformed request line"));
    };
    if !version.starts_with("HTTP/1.") {
        return Err(Refusal(
            505,
            format!("unsupported protocol version '{version}'"),
        ));
    }
    let head_only = match *method {
        "GET" => false,
        "HEAD" => true,
        _ => {
            return Err(Refusal(
                405,
                format!("method {method} is not allowed; only GET and HEAD"),
            ))
        }
    };
    for line in lines.filter(|l| !l.is_empty()) {
        let Some((name, value)) = line.split_once(':') else {
            return Err(bad("malformed header line"));
        };
        let name = name.trim().to_ascii_lowercase();
        let value = value.trim();
        if name == "transfer-encoding" || (name == "content-length" && value != "0") {
            return Err(bad("a GET request carries no body"));
        }
    }
    if !target.starts_with('/') {
        return Err(bad("the request target must be a path starting with /"));
    }
    let (path, query) = target.split_once('?').unwrap_or((target, ""));
    Ok(Request {
        head_only,
        path: path.to_string(),
        query: query.to_string(),
    })
}

/// Reads the head of a request: up to the blank line, at most [`MAX_HEAD`].
/// Also says whether bytes followed it (a body, or a second request).
fn read_head(stream: &mut TcpStream) -> Result<(Vec<u8>, bool), Refusal> {
    let mut head = Vec::with_capacity(1024);
    let mut buf = [0u8; 2048];
    loop {
        let end = head.windows(4).position(|w| w == b"\r\n\r\n");
        if end.unwrap_or(head.len()) > MAX_HEAD {
            return Err(Refusal(
                431,
                format!("the request head exceeds {MAX_HEAD} bytes"),
            ));
        }
        if let Some(end) = end {
            let extra = head.len() > end + 4;
            head.truncate(end);
            return Ok((head, extra));
        }
        if head.len() > MAX_HEAD {
            return Err(Refusal(
                431,
                format!("the request head exceeds {MAX_HEAD} bytes"),
            ));
        }
        match stream.read(&mut buf) {
            Ok(0) => return Err(Refusal(400, "the connection closed mid-request".into())),
            Ok(n) => head.extend_from_slice(&buf[..n]),
            Err(_) => return Err(Refusal(408, "the request did not arrive in time".into())),
        }
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        409 => "Conflict",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        505 => "HTTP Version Not Supported",
        _ => "Error",
    }
}

fn respond(
    stream: &mut TcpStream,
    status: u16,
    content_type: &str,
    body: &[u8],
    head_only: bool,
) -> std::io::Result<()> {
    respond_with(stream, status, content_type, body, head_only, "")
}

/// [`respond`] with `extra` header lines (each ending in CRLF).
fn respond_with(
    stream: &mut TcpStream,
    status: u16,
    content_type: &str,
    body: &[u8],
    head_only: bool,
    extra: &str,
) -> std::io::Result<()> {
    let allow = if status == 405 {
        "Allow: GET, HEAD\r\n"
    } else {
        ""
    };
    let head = format!(
        "HTTP/1.1 {status} {}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n{allow}{extra}Connection: close\r\n\r\n",
        reason(status),
        body.len()
    );
    // Nagle's algorithm off: with it, the last partial segment of a frame
    // could wait for the browser's delayed acknowledgement of the head.
    // Head and body are written one after the other, not joined: a frame's
    // megabytes of pixels are not copied once more.
    let _ = stream.set_nodelay(true);
    stream.write_all(head.as_bytes())?;
    if !head_only {
        stream.write_all(body)?;
    }
    stream.flush()
}

fn handle(stream: &mut TcpStream, shared: &Shared) -> std::io::Result<()> {
    let parsed = read_head(stream).and_then(|(head, extra)| {
        let request = parse_head(&head)?;
        if extra {
            return Err(Refusal(400, "a GET request carries no body".into()));
        }
        Ok(request)
    });
    let request = match parsed {
        Ok(r) => r,
        Err(Refusal(status, why)) => {
            return respond(
                stream,
                status,
                "text/plain; charset=utf-8",
                format!("{why}\n").as_bytes(),
                false,
            );
        }
    };
    let text = "text/plain; charset=utf-8";
    let head_only = request.head_only;
    match request.path.as_str() {
        "/" | "/index.html" => respond(
            stream,
            200,
            "text/html; charset=utf-8",
            INDEX_HTML.as_bytes(),
            head_only,
        ),
        "/app.js" => respond(
            stream,
            200,
            "text/javascript; charset=utf-8",
            APP_JS.as_bytes(),
            head_only,
        ),
        "/style.css" => respond(
            stream,
            200,
            "text/css; charset=utf-8",
            STYLE_CSS.as_bytes(),
            head_only,
        ),
        "/frame" | "/frame.raw" | "/save" => {
            let kind = if request.path == "/save" {
                JobKind::Save
            } else {
                JobKind::Frame
            };
            let raw = request.path == "/frame.raw";
            let (view, client) = match View::from_query(&request.query) {
                Ok(v) => v,
                Err(why) => {
                    return respond(stream, 400, text, format!("{why}\n").as_bytes(), head_only)
                }
            };
            let received = Instant::now();
            match submit(shared, kind, raw, client, view) {
                // The time from the parsed request to the answer ready to
                // send (waiting for the renderer, the job, its JSON), for
                // the page's breakdown of where a frame's time goes.
                Ok(body) => respond_with(
                    stream,
                    200,
                    if raw {
                        "application/octet-stream"
                    } else {
                        "application/json"
                    },
                    &body,
                    head_only,
                    &format!(
                        "Server-Timing: handled;dur={:.2}\r\n",
                        received.elapsed().as_secs_f64() * 1e3
                    ),
                ),
                Err(JobError::Superseded) => respond(
                    stream,
                    409,
                    text,
                    b"superseded by a newer request from the same page\n",
                    head_only,
                ),
                Err(JobError::Failed(why)) => {
                    respond(stream, 400, text, format!("{why}\n").as_bytes(), head_only)
                }
            }
        }
        _ => respond(stream, 404, text, b"not found\n", head_only),
    }
}

fn submit(
    shared: &Shared,
    kind: JobKind,
    raw: bool,
    client: Option<String>,
    view: View,
) -> Result<Vec<u8>, JobError> {
    let (reply, answer) = mpsc::channel();
    let job = Job {
        kind,
        raw,
        client,
        view,
        reply,
    };
    {
        let mut jobs = shared
            .jobs
            .lock()
            .map_err(|_| JobError::Failed("the renderer stopped".into()))?;
        let same_page = jobs.iter_mut().find(|j| {
            j.kind == JobKind::Frame
                && kind == JobKind::Frame
                && j.client.is_some()
                && j.client == job.client
        });
        match same_page {
            Some(waiting) => {
                let old = std::mem::replace(waiting, job);
                let _ = old.reply.send(Err(JobError::Superseded));
            }
            None => jobs.push_back(job),
        }
    }
    shared.ready.notify_one();
    answer
        .recv()
        .unwrap_or_else(|_| Err(JobError::Failed("the renderer stopped".into())))
}

/// Meshes built for recent views, newest last: a mesh the renderer has
/// seen keeps its upload as long as this `Arc` lives.
struct MeshCache(Vec<(MeshChoice, Arc<Mesh>)>);

impl MeshCache {
    fn get(&mut self, choice: MeshChoice, view: &View) -> Result<Option<Arc<Mesh>>, String> {
        let Some(spec) = view.mesh_spec() else {
            return Ok(None);
        };
        if let Some(i) = self.0.iter().position(|(c, _)| *c == choice) {
            let entry = self.0.remove(i);
            let mesh = entry.1.clone();
            self.0.push(entry);
            return Ok(Some(mesh));
        }
        let mesh = Arc::new(
            spec.build()
                .map_err(|e| format!("cannot build mesh {spec}: {e}"))?,
        );
        if self.0.len() >= 4 {
            self.0.remove(0);
        }
        self.0.push((choice, mesh.clone()));
        Ok(Some(mesh))
    }
}

/// The last frame's renders, so that a change which leaves a panel's
/// image as it was (the profile row, the pair, adding a model) renders only
/// the panels that change. A render depends on the view's scene (every
/// field but the models, the pair and the row) and its own settings; the
/// renderer is deterministic, so a kept image is the one a new render
/// would give (the browser test checks the panels against compare's).
#[derive(Default)]
struct PanelCache {
    /// The view the images were rendered for, with the fields that do not
    /// change a render set to their defaults.
    scene: Option<View>,
    images: Vec<(RenderSettings, RgbaImage)>,
}

impl PanelCache {
    /// The view with every field that does not change a render set to its
    /// default.
    fn scene_of(view: &View) -> View {
        let default = View::default();
        View {
            models: default.models,
            pair: default.pair,
            row: default.row,
            ..view.clone()
        }
    }

    /// `jobs` with each render this cache holds replaced by its image.
    fn reuse(&self, view: &View, jobs: Vec<Contender>) -> Vec<Contender> {
        if self.scene.as_ref() != Some(&PanelCache::scene_of(view)) {
            return jobs;
        }
        jobs.into_iter()
            .map(|job| match job {
                Contender::Render { name, settings } => {
                    match self.images.iter().find(|(s, _)| *s == settings) {
                        Some((_, image)) => Contender::Image {
                            name,
                            image: image.clone(),
                        },
                        None => Contender::Render { name, settings },
                    }
                }
                image => image,
            })
            .collect()
    }

    /// Keeps this frame's renders (in the order of `view`'s jobs) in place
    /// of the last frame's.
    fn keep(&mut self, view: &View, rendered: &[Render]) {
        let settings = view
            .models
            .iter()
            .map(|&m| view.settings(m, Overlay::NONE))
            .chain(
                (!view.overlay.is_none())
                    .then(|| view.models.iter().map(|&m| view.settings(m, view.overlay)))
                    .into_iter()
                    .flatten(),
            );
        self.scene = Some(PanelCache::scene_of(view));
        self.images = settings
            .zip(rendered)
            .map(|(s, r)| (s, r.image.clone()))
            .collect();
    }
}

fn render_loop(mut renderer: Renderer, shared: &Shared, base: &Scene, scene_file: Option<&str>) {
    let mut meshes = MeshCache(Vec::new());
    let mut panels = PanelCache::default();
    loop {
        let job = {
            let Ok(mut jobs) = shared.jobs.lock() else {
                return;
            };
            loop {
                if let Some(job) = jobs.pop_front() {
                    break job;
                }
                jobs = match shared.ready.wait(jobs) {
                    Ok(j) => j,
                    Err(_) => return,
                };
            }
        };
        let result = run_job(
            &mut renderer,
            &mut meshes,
            &mut panels,
            base,
            scene_file,
            &job,
        );
        let _ = job.reply.send(result.map_err(JobError::Failed));
    }
}

fn png_rgba(image: &RgbaImage) -> Result<String, String> {
    encode(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgba8,
    )
}

fn png_rgb(image: &RgbImage) -> Result<String, String> {
    encode(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgb8,
    )
}

/// A PNG as base64: fast compression, since it travels over loopback and
/// every millisecond counts while dragging; the pixels are the same.
fn encode(
    raw: &[u8],
    width: u32,
    height: u32,
    colour: image::ExtendedColorType,
) -> Result<String, String> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder as _;
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Sub)
        .write_image(raw, width, height, colour)
        .map_err(|e| format!("cannot encode a PNG: {e}"))?;
    Ok(base64::engine::general_purpose::STANDARD.encode(bytes))
}

/// An image of a frame in either encoding.
enum ImageRef<'a> {
    Rgba(&'a RgbaImage),
    Rgb(&'a RgbImage),
}

/// Where a binary frame's pixel block starts: after its length.
const PIXEL_BLOCK_START: usize = 4;

/// Where one image of a binary frame lies in its pixel block: `width` x
/// `height` RGBA8 pixels, rows top to bottom, as a fill colour and one
/// span of pixels per row (docs/serve.md, "Frames on the wire"); the page
/// copies the spans into an `ImageData`, nothing to decode.
#[derive(Serialize)]
struct RawImageJson {
    width: u32,
    height: u32,
    /// The colour of every pixel outside the rows' spans (RGBA).
    fill: [u8; 4],
    /// Where the row table lies: per row, its span's first column and the
    /// column after its last (u16 each, little-endian); an empty span is
    /// a row of `fill` only.
    rows: usize,
    /// Where the spans' pixels lie, row after row.
    offset: usize,
}

/// A frame's image: a base64 PNG (`/frame`) or raw pixels (`/frame.raw`).
#[derive(Serialize)]
enum FrameImage {
    #[serde(rename = "png")]
    Png(String),
    #[serde(rename = "pixels")]
    Raw(RawImageJson),
}

impl FrameImage {
    /// Encodes `image` as a PNG, or appends it as raw pixels to `pixels`,
    /// a binary frame being built (offsets count from its pixel block,
    /// after the block's length). Raw: the colour of the top left pixel
    /// fills the image, and each row carries only the span from its first
    /// to its last pixel of another colour; the panels' background is
    /// about half of every row, and this halves the bytes the browser
    /// takes in, losslessly.
    fn new(raw: bool, pixels: &mut Vec<u8>, image: ImageRef) -> Result<FrameImage, String> {
        if !raw {
            return Ok(FrameImage::Png(match image {
                ImageRef::Rgba(i) => png_rgba(i)?,
                ImageRef::Rgb(i) => png_rgb(i)?,
            }));
        }
        let (rgba, (width, height)) = match image {
            ImageRef::Rgba(i) => (
                std::borrow::Cow::Borrowed(i.as_raw().as_slice()),
                i.dimensions(),
            ),
            ImageRef::Rgb(i) => {
                let mut expanded = Vec::with_capacity(i.as_raw().len() / 3 * 4);
                for p in i.as_raw().chunks_exact(3) {
                    expanded.extend_from_slice(&[p[0], p[1], p[2], 255]);
                }
                (std::borrow::Cow::Owned(expanded), i.dimensions())
            }
        };
        let row_bytes = width as usize * 4;
        let fill: [u8; 4] = rgba[..4].try_into().map_err(|_| "an empty image")?;
        let rows = pixels.len() - PIXEL_BLOCK_START;
        let mut spans = Vec::with_capacity(height as usize);
        for row in rgba.chunks_exact(row_bytes) {
            let other = |p: &[u8]| p != fill;
            let first = row.chunks_exact(4).position(other);
            let span = match first {
                Some(first) => {
                    let last = row.chunks_exact(4).rposition(other).unwrap_or(first);
                    (first, last + 1)
                }
                None => (0, 0),
            };
            for column in [span.0, span.1] {
                let column =
                    u16::try_from(column).map_err(|_| "an image too wide for a raw frame")?;
                pixels.extend_from_slice(&column.to_le_bytes());
            }
            spans.push(span);
        }
        let offset = pixels.len() - PIXEL_BLOCK_START;
        for (row, (first, end)) in rgba.chunks_exact(row_bytes).zip(spans) {
            pixels.extend_from_slice(&row[4 * first..4 * end]);
        }
        Ok(FrameImage::Raw(RawImageJson {
            width,
            height,
            fill,
            rows,
            offset,
        }))
    }
}

/// The difference map, as `difference_png` or `difference_pixels`.
#[derive(Serialize)]
enum DifferenceJson {
    #[serde(rename = "difference_png")]
    Png(String),
    #[serde(rename = "difference_pixels")]
    Raw(RawImageJson),
}

impl From<FrameImage> for DifferenceJson {
    fn from(image: FrameImage) -> DifferenceJson {
        match image {
            FrameImage::Png(p) => DifferenceJson::Png(p),
            FrameImage::Raw(r) => DifferenceJson::Raw(r),
        }
    }
}

/// A panel of a frame: the model and its image, which serialises as
/// `png` or `pixels` beside `model`.
#[derive(Serialize)]
struct FramePanelJson {
    model: &'static str,
    #[serde(flatten)]
    image: FrameImage,
}

#[derive(Serialize)]
struct PanelJson {
    model: &'static str,
    png: String,
}

/// The live scanline profile: one row of the plain renders (and of the
/// analytic sphere where the scene is the unit sphere), as
/// `shadelab compare --profile row:Y` measures it; values are luma 0 to 1
/// rounded to 5 decimals (as compare's profile.csv), `null` off the
/// surface.
#[derive(Serialize)]
struct ProfileJson {
    row: u32,
    series: Vec<SeriesJson>,
}

#[derive(Serialize)]
struct SeriesJson {
    label: String,
    values: Vec<Option<f64>>,
}

impl ProfileJson {
    fn new(row: u32, profile: &Profile) -> ProfileJson {
        ProfileJson {
            row,
            series: profile
                .series
                .iter()
                .map(|s| SeriesJson {
                    label: s.label.clone(),
                    values: s
                        .values
                        .iter()
                        .map(|v| v.map(|v| (v * 1e5).round() / 1e5))
                        .collect(),
                })
                .collect(),
        }
    }
}

/// One render's stages as the renderer measured them (in a batch the
/// draw of one overlaps the readback of the one before).
#[derive(Serialize)]
struct RenderTiming {
    draw_ms: f64,
    readback_ms: f64,
    device_draw_ms: Option<f64>,
}

#[derive(Serialize)]
struct FrameJson {
    panels: Vec<FramePanelJson>,
    test: &'static str,
    reference: &'static str,
    /// The difference map: `difference_png` or `difference_pixels`.
    #[serde(flatten)]
    difference: DifferenceJson,
    metrics: Metrics,
    profile: ProfileJson,
    triangles: usize,
    /// Server time in milliseconds: the scene built and checked, the
    /// panels rendered and read back, metrics, difference map and profile
    /// measured, the images encoded (PNGs, or packed raw), and all of it;
    /// `renders` lists only the renders done (kept ones are not redone).
    prepare_ms: f64,
    render_ms: f64,
    measure_ms: f64,
    encode_ms: f64,
    /// The renderer's own timings of each render in the batch.
    renders: Vec<RenderTiming>,
    total_ms: f64,
    command: String,
}

#[derive(Serialize)]
struct SavedPair {
    test: String,
    reference: String,
    metrics: Metrics,
    flip: FlipStats,
    difference_png: String,
    flip_png: String,
}

#[derive(Serialize)]
struct SaveJson {
    command: String,
    renders: Vec<PanelJson>,
    side_by_side_png: String,
    pairs: Vec<SavedPair>,
}

/// Milliseconds from `from` to `to`.
fn ms(from: Instant, to: Instant) -> f64 {
    to.duration_since(from).as_secs_f64() * 1e3
}

fn run_job(
    renderer: &mut Renderer,
    meshes: &mut MeshCache,
    panels_cache: &mut PanelCache,
    base: &Scene,
    scene_file: Option<&str>,
    job: &Job,
) -> Result<Vec<u8>, String> {
    let start = Instant::now();
    let view = &job.view;
    let mesh = meshes.get(view.mesh, view)?;
    let scene = view.scene(base, mesh);
    scene.validate().map_err(|e| e.to_string())?;
    let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangle_count()).sum();
    let background = background_rgba8(scene.background, false);
    let command = view.command(scene_file);
    let contenders = |overlay: Overlay| -> Vec<Contender> {
        view.models
            .iter()
            .map(|&m| Contender::model(view.settings(m, overlay)))
            .collect()
    };
    let reference = view
        .models
        .iter()
        .position(|&m| m == view.pair.1)
        .ok_or("the pair's reference is not among the models")?;
    match job.kind {
        JobKind::Save => {
            // Exactly what `shadelab compare` computes, with its defaults.
            let options = CompareOptions {
                reference,
                mask_background: true,
                background,
                diff_scale: DiffScale::Log,
                closeup: Closeup::None,
                zoom: 4,
            };
            let result = compare(renderer, &scene, contenders(view.overlay), &options)
                .map_err(|e| e.to_string())?;
            let renders = (0..result.renders.len())
                .map(|i| {
                    Ok(PanelJson {
                        model: view.models[i].name(),
                        png: png_rgba(result.shown(i))?,
                    })
                })
                .collect::<Result<Vec<_>, String>>()?;
            let pairs = result
                .pairs
                .iter()
                .map(|p| {
                    Ok(SavedPair {
                        test: result.test_name(p).to_string(),
                        reference: result.reference_name().to_string(),
                        metrics: p.metrics.clone(),
                        flip: p.flip_stats,
                        difference_png: png_rgb(&p.difference_map)?,
                        flip_png: png_rgb(&p.flip_map)?,
                    })
                })
                .collect::<Result<Vec<_>, String>>()?;
            let json = SaveJson {
                command,
                renders,
                side_by_side_png: png_rgb(&result.side_by_side)?,
                pairs,
            };
            serde_json::to_vec(&json).map_err(|e| e.to_string())
        }
        JobKind::Frame => {
            let mut jobs = contenders(Overlay::NONE);
            let count = jobs.len();
            if !view.overlay.is_none() {
                jobs.extend(contenders(view.overlay));
            }
            let jobs = panels_cache.reuse(view, jobs);
            let prepared = Instant::now();
            let (rendered, timings) =
                render_contenders_timed(renderer, &scene, jobs).map_err(|e| e.to_string())?;
            let rendered_at = Instant::now();
            panels_cache.keep(view, &rendered);
            let test = view
                .models
                .iter()
                .position(|&m| m == view.pair.0)
                .ok_or("the pair's test is not among the models")?;
            let (a, b) = (&rendered[test].image, &rendered[reference].image);
            // As compare measures: background left out, log-scale map.
            let mask = Mask::without_background(a, b, background);
            let metrics = measure(a, b, &mask);
            let map = difference_map(a, b, &mask, DiffScale::Log);
            let map =
                with_colour_bar(&map, &DiffScale::Log.colour_bar()).map_err(|e| e.to_string())?;
            let row = view.profile_row();
            let plain: Vec<(&str, &RgbaImage)> = view
                .models
                .iter()
                .zip(&rendered[..count])
                .map(|(m, r)| (m.name(), &r.image))
                .collect();
            let profile = Profile::measure(ProfileLine::Row(row), &plain, background, Some(&scene))
                .map_err(|e| e.to_string())?;
            let measured = Instant::now();
            let shown = if rendered.len() > count {
                &rendered[count..]
            } else {
                &rendered[..]
            };
            // The binary frame is built in place: a u32 (little-endian) for
            // the pixel block's length, the block, then the JSON; the
            // pixels are copied once, straight from the renders.
            let mut pixels = Vec::new();
            if job.raw {
                let (w, h) = (view.size as usize, view.size as usize);
                pixels.reserve(PIXEL_BLOCK_START + 4 * w * h * (shown.len() + 2));
                pixels.resize(PIXEL_BLOCK_START, 0);
            }
            let mut panels = Vec::with_capacity(shown.len());
            for (r, m) in shown.iter().zip(&view.models) {
                panels.push(FramePanelJson {
                    model: m.name(),
                    image: FrameImage::new(job.raw, &mut pixels, ImageRef::Rgba(&r.image))?,
                });
            }
            let difference = FrameImage::new(job.raw, &mut pixels, ImageRef::Rgb(&map))?;
            let json = FrameJson {
                panels,
                test: view.pair.0.name(),
                reference: view.pair.1.name(),
                difference: difference.into(),
                metrics,
                profile: ProfileJson::new(row, &profile),
                triangles,
                prepare_ms: ms(start, prepared),
                render_ms: ms(prepared, rendered_at),
                measure_ms: ms(rendered_at, measured),
                encode_ms: ms(measured, Instant::now()),
                renders: timings
                    .iter()
                    .map(|t| RenderTiming {
                        draw_ms: t.draw.as_secs_f64() * 1e3,
                        readback_ms: t.readback.as_secs_f64() * 1e3,
                        device_draw_ms: t.gpu_draw.map(|d| d.as_secs_f64() * 1e3),
                    })
                    .collect(),
                total_ms: ms(start, Instant::now()),
                command,
            };
            if !job.raw {
                return serde_json::to_vec(&json).map_err(|e| e.to_string());
            }
            let length = u32::try_from(pixels.len() - PIXEL_BLOCK_START)
                .map_err(|_| "the frame's pixels are too many")?;
            pixels[..PIXEL_BLOCK_START].copy_from_slice(&length.to_le_bytes());
            serde_json::to_writer(&mut pixels, &json).map_err(|e| e.to_string())?;
            Ok(pixels)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn request_heads_are_parsed_strictly() {
        let ok = parse_head(b"GET /frame?az=1 HTTP/1.1\r\nHost: x").unwrap();
        assert_eq!((ok.path.as_str(), ok.query.as_str()), ("/frame", "az=1"));
        for (head, status) in [
            (&b"POST / HTTP/1.1"[..], 405),
            (b"GET / HTTP/2.0", 505),
            (b"GET / HTTP/1.1\r\nContent-Length: 5", 400),
            (b"GET / HTTP/1.1\r\nTransfer-Encoding: chunked", 400),
            (b"GET  / HTTP/1.1", 400),
            (b"GET http://x/ HTTP/1.1", 400),
            (b"GET / HTTP/1.1\r\nbroken", 400),
            (b"\xff\xfe", 400),
        ] {
            assert_eq!(
                parse_head(head).unwrap_err().0,
                status,
                "{:?}",
                String::from_utf8_lossy(head)
            );
        }
    }
}
