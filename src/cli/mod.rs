//! Command-line interface: `shadelab render`, `compare`, `diff`, `sweep`,
//! `figures`, `bench` and `info`. Parsing and reporting only; the work is in the
//! library.

mod animation;
mod bench;
mod compare;
mod diff;
mod figures;
mod info;
mod out_dir;
mod progress;
mod render;
mod scene_args;
mod spec;
mod sweep;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use animation::{AnimateArgs, MotionArgs};
use scene_args::{ImageArgs, SceneArgs};
use shadelab::compare::crop::{Rect, MAX_ZOOM};
use shadelab::compare::difference::DiffScale;
use shadelab::compare::verdict::Thresholds;
use shadelab::gpu::{self, ContextOptions, DeviceSelector};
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
    /// Print the Vulkan instance version and every device with its limits.
    Info(DeviceArgs),
}

/// Options shared by every command that opens a device.
#[derive(Args, Debug, Clone)]
struct DeviceArgs {
    /// Device to use: its index in `shadelab info` or part of its name
    /// (default: discrete > integrated > virtual > CPU).
    #[arg(long, value_name = "N|NAME", env = gpu::DEVICE_ENV)]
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
    /// What to render: a scene file (.toml) or a glTF 2.0 model (.gltf, .glb)
    /// [default: the built-in scene].
    #[arg(value_name = "SCENE")]
    input: Option<PathBuf>,
    /// Output PNG file (written atomically). With --turntable or --orbit-light: the pattern
    /// of the numbered frames, out.png giving out-000.png, out-001.png, ...
    #[arg(short, long, value_name = "FILE", default_value = "shadelab.png")]
    output: PathBuf,
    /// Shading model: flat, interpolation, gouraud or phong [default: phong, or the scene
    /// file's].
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
    s.split(',')
        .map(|m| parse_model(m.trim()))
        .collect::<Result<Vec<_>, _>>()
        .map(Models)
}

fn parse_compared_models(s: &str) -> Result<Models, String> {
    let models = parse_models(s)?;
    if models.0.len() < 2 {
        return Err(format!(
            "give at least two models to compare (e.g. gouraud,phong or all), got '{s}'"
        ));
    }
    Ok(models)
}

#[derive(Args, Debug)]
#[command(after_long_help = compare::EXAMPLES)]
struct CompareArgs {
    /// Scene file to start from (default: the built-in scene); the flags below change it.
    #[arg(value_name = "SCENE")]
    scene_file: Option<PathBuf>,
    /// Shading models to render, comma-separated, or `all` (flat, interpolation, gouraud, phong).
    #[arg(long, value_name = "LIST", default_value = "gouraud,phong", value_parser = parse_compared_models)]
    models: Models,
    /// The model every other is measured against [default: the last of --models].
    #[arg(long, value_name = "MODEL", value_parser = parse_model)]
    reference: Option<ShadingModel>,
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
    #[arg(long, value_name = "X,Y,W,H", conflicts_with = "highlight")]
    crop: Option<Rect>,
    /// Close-ups of the region where the first pair differs most, found automatically.
    #[arg(long)]
    highlight: bool,
    /// Enlargement of the close-ups (nearest neighbour).
    #[arg(long, value_name = "K", default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=MAX_ZOOM as i64))]
    zoom: u32,
    /// Leave pixels that are the background colour in both images out of every average
    /// and percentage (the default).
    #[arg(long, overrides_with = "no_mask_background")]
    mask_background: bool,
    /// Count every pixel, background included.
    #[arg(long, overrides_with = "mask_background")]
    no_mask_background: bool,
    /// Scale of the difference maps: `log` (1 level visible, nothing saturates) or N
    /// (linear, saturating at N levels).
    #[arg(long, value_name = "log|N", default_value = "log")]
    diff_scale: DiffScale,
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
    #[arg(long, value_name = "T", default_value = "0", value_parser = parse_levels)]
    fail: f64,
    /// Fail only when more than P percent of the pixels exceed --fail.
    #[arg(long, value_name = "P", default_value = "0", value_parser = parse_percent)]
    failpercent: f64,
    /// Fail when any pixel differs by more than H levels, whatever --failpercent allows.
    #[arg(long, value_name = "H", value_parser = parse_levels)]
    hardfail: Option<f64>,
    /// A pixel differing by more than T levels counts toward a warning [default: --fail's T,
    /// so that without --warn a comparison passes or fails].
    #[arg(long, value_name = "T", value_parser = parse_levels)]
    warn: Option<f64>,
    /// Warn only when more than P percent of the pixels exceed --warn [default: --failpercent's P].
    #[arg(long, value_name = "P", value_parser = parse_percent)]
    warnpercent: Option<f64>,
    /// Leave out pixels of this colour in both images: `auto` (the top-left pixel's) or
    /// R,G,B[,A] (default: count every pixel, as idiff does).
    #[arg(long, value_name = "auto|R,G,B[,A]", value_parser = parse_background)]
    mask_background: Option<BackgroundArg>,
    /// Write diff.png and flip.png into DIR (created if missing).
    #[arg(long, value_name = "DIR")]
    out_dir: Option<PathBuf>,
    /// Also write the metrics and verdict as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Scale of the difference map: `log` or N (linear, saturating at N levels).
    #[arg(long, value_name = "log|N", default_value = "log")]
    diff_scale: DiffScale,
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
#[command(after_long_help = sweep::EXAMPLES)]
struct SweepArgs {
    /// Folder for sweep.csv, sweep.png and sweep.svg; created if missing.
    #[arg(long, value_name = "DIR", default_value = "sweep")]
    out_dir: PathBuf,
    /// Slice counts of the UV spheres (stacks are half of each).
    #[arg(long, value_name = "LIST", default_value = "6,8,12,16,24,32,48,64,128,192,256,512", value_parser = parse_slices)]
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
    #[arg(short, long, value_name = "WxH", default_value = "320x320", value_parser = spec::size)]
    size: (u32, u32),
    /// Samples per pixel (multisampling smooths the silhouettes; 1 or 4 on lavapipe).
    #[arg(long, value_name = "N", default_value_t = 4)]
    samples: u32,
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
    /// With --targets: runs of each target (the median is reported).
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    runs: u32,
    /// Instead of the matrix, time glTF inputs by stage (read, load, upload, texture upload,
    /// draw) at 1024x1024 gouraud: the listed files, or by default the 1,000,000-triangle
    /// UV sphere .glb (written to target/bench-inputs/ on first use) and the sample models
    /// DamagedHelmet and BoxTextured when ../shared/gltf-samples is there.
    #[arg(long, value_name = "FILES", num_args = 0.., value_delimiter = ',', conflicts_with_all = ["quick", "targets", "frames", "meshes", "sizes", "models", "samples"])]
    gltf: Option<Vec<PathBuf>>,
    /// Frames measured per configuration after its first frame [default: 5, --quick: 3].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1000))]
    frames: Option<u32>,
    /// Meshes, comma-separated: 2k, 100k, 1m (UV spheres of 2,048, 100,352 and 1,000,000
    /// triangles) or any --mesh spec such as uv-sphere:8x6 or cube [default: 2k,100k,1m].
    #[arg(long, value_name = "LIST", value_parser = bench::parse_meshes)]
    meshes: Option<bench::Meshes>,
    /// Image sizes, comma-separated: WxH, or N for NxN [default: 256,1024,2048].
    #[arg(long, value_name = "LIST", value_parser = bench::parse_sizes)]
    sizes: Option<bench::Sizes>,
    /// Shading models, comma-separated, or `all` [default: flat,gouraud,phong].
    #[arg(long, value_name = "LIST", value_parser = parse_models)]
    models: Option<Models>,
    /// Samples per pixel, comma-separated [default: 1,4].
    #[arg(long, value_name = "LIST", value_parser = bench::parse_samples)]
    samples: Option<bench::SampleCounts>,
    /// Also write the results as JSON to FILE (written atomically).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    #[command(flatten)]
    device: DeviceArgs,
}

fn parse_model(s: &str) -> Result<ShadingModel, String> {
    s.parse()
        .map_err(|e: shadelab::shading::UnknownShadingModel| e.to_string())
}

/// Runs the command line and turns errors into a message and exit status 1.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render::run(*args),
        Command::Compare(args) => compare::run(*args),
        Command::Diff(args) => diff::run(*args),
        Command::Sweep(args) => sweep::run(*args),
        Command::Figures(args) => figures::run(*args),
        Command::Bench(args) => bench::run(*args),
        Command::Info(args) => info::run(&args),
    };
    shadelab::output::flush_stdout();
    match result {
        Ok(status) => status,
        Err(error) => {
            eprintln!("shadelab: error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

/// Reports validation messages counted during a command; a non-zero count
/// turns a successful run into exit status 3.
fn validation_status(counts: &gpu::ValidationCounts) -> ExitCode {
    if counts.total() == 0 {
        return ExitCode::SUCCESS;
    }
    eprintln!(
        "shadelab: the validation layer reported {} error(s) and {} warning(s)",
        counts.errors(),
        counts.warnings()
    );
    ExitCode::from(EXIT_VALIDATION)
}
