//! Command-line interface: `shadelab render`, `compare`, `diff`, `sweep`,
//! `figures`, `bench` and `info`. Parsing and reporting only; the work is in the
//! library.

mod animation;
mod bench;
mod compare;
mod diff;
pub(crate) mod exit;
mod figures;
mod guard;
mod info;
mod memory;
mod out_dir;
mod progress;
mod render;
mod scene_args;
mod serve;
mod spec;
mod sweep;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use animation::{AnimateArgs, MotionArgs};
use scene_args::{ImageArgs, SceneArgs};
use shadelab::gpu::{self, ContextOptions, DeviceSelector};
use shadelab::imaging::crop::{Rect, MAX_ZOOM};
use shadelab::imaging::difference::DiffScale;
use shadelab::imaging::verdict::Thresholds;
use shadelab::opengl::GlModel;
use shadelab::shading::ShadingModel;

/// Exit status when the validation layer reported problems.
const EXIT_VALIDATION: u8 = 3;

#[derive(Parser, Debug)]
#[command(
    name = "shadelab",
    version,
    about = "Headless Vulkan renderer of OpenGL's fixed-function lighting model",
    long_about = "Renders scenes offscreen with OpenGL's classic local lighting model \
                  (ambient + diffuse + Phong/Blinn specular, directional/point/spot lights) \
                  under four shading models: flat, interpolation, gouraud and phong. \
                  Runs on any Vulkan 1.3 device, including Mesa's lavapipe on the CPU."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene to a PNG (the built-in default scene without options).
    Render(Box<RenderArgs>),
    /// Render one scene under several shading models and measure the differences.
    Compare(Box<CompareArgs>),
    /// Measure two images against each other, with pass/warn/fail thresholds for CI.
    Diff(Box<DiffArgs>),
    /// Gouraud and Phong error against the analytic sphere as the mesh gets finer.
    Sweep(Box<SweepArgs>),
    /// Regenerate the figures of the OpenGL lighting course notes, with a gallery page.
    Figures(Box<FiguresArgs>),
    /// Measure each stage of a render on this machine: a matrix of meshes, sizes, models
    /// and samples, or (--targets) whole render processes.
    Bench(Box<BenchArgs>),
    /// The interactive explorer: a local web page with live panels, difference map and metrics.
    Serve(Box<ServeArgs>),
    /// Print the Vulkan instance version and every device with its limits.
    Info(DeviceArgs),
}

/// Options shared by every command that opens a device.
#[derive(Args, Debug, Clone)]
struct DeviceArgs {
    /// Device to use: its index in `shadelab info` or part of its name
    /// (default: discrete > integrated > virtual > CPU).
    #[arg(long, value_name = "N|NAME", env = gpu::DEVICE_ENV, value_parser = parse_device)]
    device: Option<DeviceSelector>,
    /// Enable the Khronos validation layer; exit with status 3 if it reports anything.
    #[arg(long, env = gpu::VALIDATION_ENV, value_parser = clap::builder::FalseyValueParser::new())]
    validation: bool,
    /// Also enable the layer's synchronisation validation (slow; implies --validation).
    #[arg(long, env = gpu::SYNC_VALIDATION_ENV, value_parser = clap::builder::FalseyValueParser::new())]
    sync_validation: bool,
}

impl DeviceArgs {
    fn options(&self) -> ContextOptions {
        ContextOptions {
            validation: self.validation,
            synchronization_validation: self.sync_validation,
            device: self.device.clone(),
            ..ContextOptions::default()
        }
    }
}

#[derive(Args, Debug)]
#[command(after_long_help = render::EXAMPLES)]
struct RenderArgs {
    /// What to render: a scene file (.toml), a glTF 2.0 model (.gltf, .glb) or an OBJ model (.obj)
    /// [default: the built-in scene].
    #[arg(value_name = "SCENE")]
    input: Option<PathBuf>,
    /// Output PNG file (written atomically). With --turntable or --orbit-light: the pattern
    /// of the numbered frames, out.png giving out-000.png, out-001.png, ...
    #[arg(short, long, value_name = "FILE", default_value = "shadelab.png")]
    output: PathBuf,
    /// Shading model: flat, interpolation, gouraud, phong, or gl-flat (OpenGL's
    /// glShadeModel(GL_FLAT): each triangle lit at its last vertex with that vertex's normal;
    /// `flat` is the notes' face normal at the centroid) [default: phong, or the scene file's].
    #[arg(short, long, value_name = "MODEL", value_parser = parse_model)]
    model: Option<ShadingModel>,
    /// Print how long each stage took (with a frame sequence: totals over the frames).
    #[arg(long)]
    timings: bool,
    #[command(flatten)]
    motion: MotionArgs,
    #[command(flatten)]
    animate: AnimateArgs,
    /// With --animate: write only the animated image, no numbered frames.
    #[arg(long, requires = "animate")]
    no_frames: bool,
    #[command(flatten)]
    image: ImageArgs,
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    device: DeviceArgs,
}

/// A list of shading models: `gouraud,phong` or `all`.
#[derive(Clone, Debug)]
struct Models(Vec<ShadingModel>);

fn parse_models(s: &str) -> Result<Models, String> {
    if s.trim().eq_ignore_ascii_case("all") {
        return Ok(Models(ShadingModel::ALL.to_vec()));
    }
    let models = s
        .split(',')
        .map(|m| parse_model(m.trim()))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, model) in models.iter().enumerate() {
        if models[..i].contains(model) {
            return Err(format!("{model} is given twice in '{s}'"));
        }
    }
    Ok(Models(models))
}

/// One entry of `compare --models`: a shading model rendered by shadelab,
/// or OpenGL itself drawing the scene (`opengl`, `opengl-faceted`,
/// `opengl-flat`, `opengl-glsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Compared {
    Model(ShadingModel),
    OpenGl(GlModel),
}

impl Compared {
    fn name(self) -> &'static str {
        match self {
            Compared::Model(m) => m.name(),
            Compared::OpenGl(m) => m.name(),
        }
    }
}

impl std::fmt::Display for Compared {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The entries of `compare --models`.
#[derive(Clone, Debug)]
struct ComparedModels(Vec<Compared>);

fn parse_compared(s: &str) -> Result<Compared, String> {
    if let Some(m) = GlModel::ALL
        .into_iter()
        .find(|m| m.name().eq_ignore_ascii_case(s))
    {
        return Ok(Compared::OpenGl(m));
    }
    parse_model(s).map(Compared::Model).map_err(|e| {
        format!("{e}; or OpenGL itself: opengl, opengl-faceted, opengl-flat, opengl-glsl")
    })
}

fn parse_compared_models(s: &str) -> Result<ComparedModels, String> {
    let models = if s.trim().eq_ignore_ascii_case("all") {
        ShadingModel::ALL.map(Compared::Model).to_vec()
    } else {
        s.split(',')
            .map(|m| parse_compared(m.trim()))
            .collect::<Result<Vec<_>, _>>()?
    };
    if models.len() < 2 {
        return Err(format!(
            "give at least two models to compare (e.g. gouraud,phong or all), got '{s}'"
        ));
    }
    for (i, model) in models.iter().enumerate() {
        if models[..i].contains(model) {
            return Err(format!("{model} is given twice in '{s}'"));
        }
    }
    Ok(ComparedModels(models))
}

#[derive(Args, Debug)]
#[command(after_long_help = compare::EXAMPLES)]
struct CompareArgs {
    /// What to compare: a scene file (.toml), a glTF 2.0 model (.gltf, .glb) or an OBJ model (.obj)
    /// [default: the built-in scene]; the flags below change it.
    #[arg(value_name = "SCENE")]
    scene_file: Option<PathBuf>,
    /// Shading models to render, comma-separated, or `all` (flat, interpolation, gouraud, phong;
    /// gl-flat, glShadeModel(GL_FLAT), when named). OpenGL itself draws opengl (fixed function,
    /// gouraud's counterpart), opengl-faceted (interpolation's), opengl-flat (gl-flat's) and
    /// opengl-glsl (GL's equation per fragment, phong's).
    #[arg(long, value_name = "LIST", default_value = "gouraud,phong", value_parser = parse_compared_models)]
    models: ComparedModels,
    /// The model every other is measured against [default: the last of --models].
    #[arg(long, value_name = "MODEL", value_parser = parse_compared)]
    reference: Option<Compared>,
    /// Folder for the images (and report.html); created if missing.
    #[arg(long, value_name = "DIR", default_value = "compare")]
    out_dir: PathBuf,
    /// Also write the metrics as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Also write report.html: renders, composite, maps and metrics on one self-contained page.
    #[arg(long)]
    html: bool,
    /// Close-ups of this rectangle of every image (X,Y,W,H in pixels).
    #[arg(
        long,
        value_name = "X,Y,W,H",
        conflicts_with = "highlight",
        allow_hyphen_values = true
    )]
    crop: Option<Rect>,
    /// Close-ups of the region where the first pair differs most, found automatically.
    #[arg(long)]
    highlight: bool,
    /// Enlargement of the close-ups (nearest neighbour).
    #[arg(long, value_name = "K", default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=MAX_ZOOM as i64), allow_hyphen_values = true)]
    zoom: u32,
    /// Leave pixels that are the background colour in both images out of every average
    /// and percentage (the default).
    #[arg(long, conflicts_with = "no_mask_background")]
    mask_background: bool,
    /// Count every pixel, background included.
    #[arg(long)]
    no_mask_background: bool,
    /// Scale of the difference maps: `log` (1 level visible, nothing saturates) or N
    /// (linear, saturating at N levels).
    #[arg(
        long,
        value_name = "log|N",
        default_value = "log",
        allow_hyphen_values = true
    )]
    diff_scale: DiffScale,
    /// Also plot the intensity along a scanline for every model (and the analytic sphere when
    /// the scene is a unit sphere): row:Y or X0,Y0,X1,Y1 in pixels; writes profile.png,
    /// profile.svg and profile.csv.
    #[arg(long, value_name = "LINE")]
    profile: Option<shadelab::compare::profile::ProfileLine>,
    #[command(flatten)]
    motion: MotionArgs,
    #[command(flatten)]
    animate: AnimateArgs,
    #[command(flatten)]
    image: ImageArgs,
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    device: DeviceArgs,
}

impl CompareArgs {
    fn mask_background(&self) -> bool {
        !self.no_mask_background
    }
}

/// Which pixels `diff --mask-background` leaves out.
#[derive(Clone, Copy, Debug)]
enum BackgroundArg {
    /// The top-left pixel's colour, when both images share it.
    Auto,
    /// This RGBA8 colour.
    Colour([u8; 4]),
}

fn parse_background(s: &str) -> Result<BackgroundArg, String> {
    if s.trim().eq_ignore_ascii_case("auto") {
        return Ok(BackgroundArg::Auto);
    }
    let parts: Result<Vec<u8>, _> = s.split(',').map(|p| p.trim().parse::<u8>()).collect();
    match parts.as_deref() {
        Ok(&[r, g, b]) => Ok(BackgroundArg::Colour([r, g, b, 255])),
        Ok(&[r, g, b, a]) => Ok(BackgroundArg::Colour([r, g, b, a])),
        _ => Err(format!(
            "expected 'auto' or R,G,B[,A] in 8-bit levels (0 to 255), got '{s}'"
        )),
    }
}

fn parse_levels(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("expected a number of levels >= 0, got '{s}'")),
    }
}

fn parse_percent(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if (0.0..=100.0).contains(&v) => Ok(v),
        _ => Err(format!("expected a percentage from 0 to 100, got '{s}'")),
    }
}

#[derive(Args, Debug)]
#[command(after_long_help = diff::EXAMPLES)]
struct DiffArgs {
    /// The first (reference) image.
    #[arg(value_name = "A.png")]
    a: PathBuf,
    /// The second (test) image.
    #[arg(value_name = "B.png")]
    b: PathBuf,
    /// A pixel differing by more than T levels counts toward failure.
    #[arg(long, value_name = "T", default_value = "0", value_parser = parse_levels, allow_hyphen_values = true)]
    fail: f64,
    /// Fail only when more than P percent of the pixels exceed --fail.
    #[arg(long, value_name = "P", default_value = "0", value_parser = parse_percent, allow_hyphen_values = true)]
    failpercent: f64,
    /// Fail when any pixel differs by more than H levels, whatever --failpercent allows.
    #[arg(long, value_name = "H", value_parser = parse_levels, allow_hyphen_values = true)]
    hardfail: Option<f64>,
    /// A pixel differing by more than T levels counts toward a warning [default: --fail's T,
    /// so that without --warn a comparison passes or fails].
    #[arg(long, value_name = "T", value_parser = parse_levels, allow_hyphen_values = true)]
    warn: Option<f64>,
    /// Warn only when more than P percent of the pixels exceed --warn [default: --failpercent's P].
    #[arg(long, value_name = "P", value_parser = parse_percent, allow_hyphen_values = true)]
    warnpercent: Option<f64>,
    /// Leave out pixels of this colour in both images: `auto` (the top-left pixel's) or
    /// R,G,B[,A] (default: count every pixel, as idiff does).
    #[arg(long, value_name = "auto|R,G,B[,A]", value_parser = parse_background, allow_hyphen_values = true)]
    mask_background: Option<BackgroundArg>,
    /// Write diff.png and flip.png into DIR (created if missing).
    #[arg(long, value_name = "DIR")]
    out_dir: Option<PathBuf>,
    /// Also write the metrics and verdict as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Scale of the difference map: `log` or N (linear, saturating at N levels).
    #[arg(
        long,
        value_name = "log|N",
        default_value = "log",
        allow_hyphen_values = true
    )]
    diff_scale: DiffScale,
    /// Refuse images larger than SIZE, as files or decoded (bytes, or with K, M, G: 512M,
    /// 2G) [default: 1G].
    #[arg(long, value_name = "SIZE", value_parser = scene_args::parse_max_size, allow_hyphen_values = true)]
    max_input_size: Option<u64>,
    /// FLIP perceptual error: `auto` computes it up to 16 megapixels (4096x4096) and
    /// skips it above, saying so; `on` always; `off` never. The thresholds never use it.
    #[arg(long, value_name = "auto|on|off", default_value = "auto", value_parser = parse_flip)]
    flip: FlipPolicy,
}

/// When `diff` computes FLIP.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FlipPolicy {
    Auto,
    On,
    Off,
}

fn parse_flip(s: &str) -> Result<FlipPolicy, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "auto" => Ok(FlipPolicy::Auto),
        "on" => Ok(FlipPolicy::On),
        "off" => Ok(FlipPolicy::Off),
        _ => Err(format!("expected auto, on or off, got '{s}'")),
    }
}

impl DiffArgs {
    fn thresholds(&self) -> Thresholds {
        Thresholds {
            fail: self.fail,
            fail_percent: self.failpercent,
            hard_fail: self.hardfail,
            warn: self.warn.unwrap_or(self.fail),
            warn_percent: self.warnpercent.unwrap_or(self.failpercent),
        }
    }
}

/// A list of UV-sphere slice counts.
#[derive(Clone, Debug)]
struct Slices(Vec<u32>);

fn parse_slices(s: &str) -> Result<Slices, String> {
    let slices = s
        .split(',')
        .map(|v| match v.trim().parse::<u32>() {
            Ok(n) if (4..=4096).contains(&n) => Ok(n),
            _ => Err(format!(
                "slice counts must be whole numbers from 4 to 4096, got '{v}' in '{s}'"
            )),
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Slices(slices))
}

#[derive(Args, Debug)]
#[command(
    after_long_help = sweep::EXAMPLES,
    mut_arg("size", |a| a.help("Image size, WxH or N for NxN [default: 512x512]")),
    mut_arg("samples", |a| a.help(
        "Samples per pixel for multisampling (1, 2, 4 or 8; the device decides which exist) \
         [default: 1]"
    )),
    mut_arg("background", |a| a.help("Background colour, components from 0 to 1 \
        [default: 0.1,0.1,0.12,1]")),
    // Sweep reads no input file: the flags about reading one do not apply
    // (and are refused, see sweep::run).
    mut_args(|a| if sweep::INPUT_FLAGS.contains(&a.get_id().as_str()) { a.hide(true) } else { a }),
)]
struct SweepArgs {
    /// Folder for sweep.csv, sweep.png and sweep.svg; created if missing.
    #[arg(long, value_name = "DIR", default_value = "sweep")]
    out_dir: PathBuf,
    /// Slice counts of the UV spheres (stacks are half of each).
    #[arg(long, value_name = "LIST", default_value = "6,8,12,16,24,32,48,64,128,192,256,512", value_parser = parse_slices, allow_hyphen_values = true)]
    slices: Slices,
    /// Shading models to measure, comma-separated, or `all`.
    #[arg(long, value_name = "LIST", default_value = "gouraud,phong", value_parser = parse_models)]
    models: Models,
    #[command(flatten)]
    image: ImageArgs,
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    device: DeviceArgs,
}

#[derive(Args, Debug)]
#[command(after_long_help = figures::EXAMPLES)]
struct FiguresArgs {
    /// Folder for the figures and index.html; created if missing.
    #[arg(long, value_name = "DIR", default_value = "figures")]
    out_dir: PathBuf,
    /// Size of each rendered panel, WxH or N for NxN.
    #[arg(short, long, value_name = "WxH", default_value = "320x320", value_parser = spec::size, allow_hyphen_values = true)]
    size: (u32, u32),
    /// Samples per pixel (multisampling smooths the silhouettes; 1 or 4 on lavapipe).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 4,
        allow_hyphen_values = true
    )]
    samples: u32,
    /// Teaching overlays over every rendered panel: wireframe, vertices, normals, lights
    /// (comma-separated) or none; the figures that need one have it already.
    #[arg(long, value_name = "LIST", default_value = "none")]
    overlay: shadelab::gpu::Overlay,
    #[command(flatten)]
    device: DeviceArgs,
}

#[derive(Args, Debug)]
#[command(after_long_help = bench::EXAMPLES)]
struct BenchArgs {
    /// The short subset: 2k and 100k triangles, 256x256 and 1024x1024, gouraud and phong,
    /// 1 sample, 3 frames (the filters below still replace an axis).
    #[arg(long)]
    quick: bool,
    /// Instead of the matrix, run whole `shadelab render` processes (1M triangles at
    /// 1024x1024 gouraud and phong, the default render): median wall time and peak memory.
    #[arg(long, conflicts_with_all = ["quick", "frames", "meshes", "sizes", "models", "samples"])]
    targets: bool,
    /// With --targets or --gltf: runs of each target or input (the median is reported).
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100), allow_hyphen_values = true)]
    runs: u32,
    /// Instead of the matrix, time glTF inputs by stage (read, load, upload, texture upload,
    /// draw) at 1024x1024 gouraud: the listed files, or by default the 1,000,000-triangle
    /// UV sphere .glb (written to target/bench-inputs/ on first use), the sample models
    /// DamagedHelmet and BoxTextured when $SHADELAB_SAMPLES names the sample models' folder, and
    /// `textured-sphere` (a 100k-triangle sphere with a generated 2048x2048 texture, built
    /// in memory; also accepted as a FILES entry).
    #[arg(long, value_name = "FILES", num_args = 0.., value_delimiter = ',', conflicts_with_all = ["quick", "targets", "frames", "meshes", "sizes", "models", "samples"])]
    gltf: Option<Vec<PathBuf>>,
    /// Instead of the matrix, the many-objects curve: whole `shadelab render` processes of
    /// scene files with N one-triangle objects, and of glTF files with N nodes placing one
    /// triangle mesh, at 32x32 (median wall time, peak memory), for the listed counts
    /// [default: 2500,5000,10000,20000,100000].
    #[arg(long, value_name = "COUNTS", num_args = 0.., value_delimiter = ',', value_parser = clap::value_parser!(u32).range(1..=1_000_000), conflicts_with_all = ["quick", "targets", "gltf", "frames", "meshes", "sizes", "models", "samples"])]
    objects: Option<Vec<u32>>,
    /// Instead of the matrix, the 1,000,000-triangle sphere at 1024x1024 (gouraud, phong)
    /// drawn three ways in one process, frames alternating: as built, reordered for the
    /// vertex cache, and over two devices (sort-last); --frames frames each [default: 3].
    #[arg(long, conflicts_with_all = ["quick", "targets", "gltf", "objects", "meshes", "sizes", "models", "samples"])]
    big_mesh: bool,
    /// Frames measured per configuration after its first frame [default: 5, --quick: 3].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1000), allow_hyphen_values = true)]
    frames: Option<u32>,
    /// Meshes, comma-separated: 2k, 100k, 1m (UV spheres of 2,048, 100,352 and 1,000,000
    /// triangles) or any --mesh spec such as uv-sphere:8x6 or cube [default: 2k,100k,1m].
    #[arg(long, value_name = "LIST", value_parser = bench::parse_meshes)]
    meshes: Option<bench::Meshes>,
    /// Image sizes, comma-separated: WxH, or N for NxN [default: 256,1024,2048].
    #[arg(long, value_name = "LIST", value_parser = bench::parse_sizes, allow_hyphen_values = true)]
    sizes: Option<bench::Sizes>,
    /// Shading models, comma-separated, or `all` [default: flat,gouraud,phong].
    #[arg(long, value_name = "LIST", value_parser = parse_models)]
    models: Option<Models>,
    /// Samples per pixel, comma-separated [default: 1,4].
    #[arg(long, value_name = "LIST", value_parser = bench::parse_samples, allow_hyphen_values = true)]
    samples: Option<bench::SampleCounts>,
    /// Also write the results as JSON to FILE (written atomically).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    #[command(flatten)]
    device: DeviceArgs,
}

/// A device index or part of a name; an empty name, which every device's
/// name contains, is refused.
fn parse_device(s: &str) -> Result<DeviceSelector, String> {
    if s.trim().is_empty() {
        return Err(
            "expected a device index or part of a device name (see shadelab info), got an \
             empty name"
                .into(),
        );
    }
    s.trim()
        .parse()
        .map_err(|e: std::convert::Infallible| match e {})
}

#[derive(Args, Debug)]
#[command(after_long_help = serve::EXAMPLES)]
struct ServeArgs {
    /// Scene file or glTF model to explore [default: the built-in sphere].
    #[arg(value_name = "SCENE")]
    scene: Option<PathBuf>,
    /// TCP port (0: any free port, printed at start).
    #[arg(long, default_value_t = 8470)]
    port: u16,
    /// Listen on this address instead of 127.0.0.1 (for example 0.0.0.0): the explorer is then
    /// reachable from other machines.
    #[arg(long, value_name = "IP")]
    listen: Option<std::net::IpAddr>,
    /// Requests handled at once; four times as many wait, the rest get 503.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=64))]
    workers: u32,
    #[command(flatten)]
    load: scene_args::LoadArgs,
    #[command(flatten)]
    device: DeviceArgs,
}

fn parse_model(s: &str) -> Result<ShadingModel, String> {
    s.parse()
        .map_err(|e: shadelab::shading::UnknownShadingModel| e.to_string())
}

/// Runs the command line and turns errors into a message and exit status 1.
pub fn main() -> ExitCode {
    exit::handle_signals();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version go to stdout, where clap ignores a write
        // error; they get the handling of every other output.
        Err(e) if !e.use_stderr() => {
            if let Err(error) = e.print() {
                exit::stdout_failed(&error);
            }
            exit::flush_stdout();
            return ExitCode::from(e.exit_code() as u8);
        }
        Err(e) => e.exit(),
    };
    let result = match cli.command {
        Command::Render(args) => render::run(*args),
        Command::Compare(args) => compare::run(*args),
        Command::Diff(args) => diff::run(*args),
        Command::Sweep(args) => sweep::run(*args),
        Command::Figures(args) => figures::run(*args),
        Command::Bench(args) => bench::run(*args),
        Command::Serve(args) => serve::run(*args),
        Command::Info(args) => info::run(&args),
    };
    exit::flush_stdout();
    match result {
        Ok(status) => status,
        Err(error) => {
            exit::errln!("shadelab: error: {}", error_chain(&error));
            ExitCode::FAILURE
        }
    }
}

/// An error and its causes on one line, `a: b: c`, each said once: many
/// errors already include their cause's message in their own, and `{:#}`
/// would print it twice ("cannot write x: Read-only file system (os error
/// 30): Read-only file system (os error 30)").
pub fn error_chain(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if text.is_empty() || line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// Reports validation messages counted during a command; a non-zero count
/// turns a successful run into exit status 3.
fn validation_status(counts: &gpu::ValidationCounts) -> ExitCode {
    if counts.total() == 0 {
        return ExitCode::SUCCESS;
    }
    exit::errln!(
        "shadelab: the validation layer reported {} error(s) and {} warning(s)",
        counts.errors(),
        counts.warnings()
    );
    ExitCode::from(EXIT_VALIDATION)
}
