//! Command-line interface: `shadelab render` and `shadelab info`.

mod info;
mod render;
mod spec;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

use shadelab::gpu::{self, ContextOptions, DeviceSelector};
use shadelab::scene::{Components, Light, MeshSpec};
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
}

impl DeviceArgs {
    fn options(&self) -> ContextOptions {
        ContextOptions {
            validation: self.validation,
            device: self.device.clone(),
        }
    }
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum SpecularArg {
    /// Half vector: max(n.h, 0)^shininess (OpenGL's).
    Blinn,
    /// Reflection vector: max(r.v, 0)^shininess.
    Phong,
}

#[derive(Args, Debug)]
#[command(after_long_help = render::EXAMPLES)]
struct RenderArgs {
    /// Output PNG file (written atomically).
    #[arg(short, long, value_name = "FILE", default_value = "shadelab.png")]
    output: PathBuf,
    /// Image size.
    #[arg(short, long, value_name = "WxH", default_value = "512x512", value_parser = spec::size)]
    size: (u32, u32),
    /// Samples per pixel for multisampling (1, 2, 4 or 8; the device decides which exist).
    #[arg(long, value_name = "N", default_value_t = 1)]
    samples: u32,
    /// Store sRGB-encoded colours (default: the equation's values, as GL's default framebuffer).
    #[arg(long)]
    srgb: bool,
    /// Shading model.
    #[arg(short, long, value_name = "MODEL", default_value = "phong", value_parser = parse_model)]
    model: ShadingModel,
    /// Specular term.
    #[arg(long, value_enum, default_value = "blinn")]
    specular: SpecularArg,
    /// Built-in mesh: NAME or NAME:key=value,... (uv-sphere:slices=64,stacks=32, uv-sphere:8x6,
    /// icosphere:subdivisions=3, torus:48x24, cube, plane:subdivisions=4, snowman, triangle).
    #[arg(long, value_name = "SPEC", value_parser = parse_mesh)]
    mesh: Option<MeshSpec>,
    /// Eye position.
    #[arg(long, value_name = "X,Y,Z", value_parser = spec::vec3, allow_hyphen_values = true)]
    eye: Option<glam::Vec3>,
    /// Point looked at.
    #[arg(long, value_name = "X,Y,Z", value_parser = spec::vec3, allow_hyphen_values = true)]
    target: Option<glam::Vec3>,
    /// Up direction.
    #[arg(long, value_name = "X,Y,Z", value_parser = spec::vec3, allow_hyphen_values = true)]
    up: Option<glam::Vec3>,
    /// Vertical field of view in degrees.
    #[arg(long, value_name = "DEG")]
    fov: Option<f32>,
    /// A light (repeatable; replaces the default light; `none` for no light):
    /// KIND:key=value:... with KIND directional|point|spot and keys pos, dir, colour,
    /// ambient, diffuse, specular, att=kc,kl,kq, cutoff, exponent.
    #[arg(long, value_name = "SPEC", value_parser = spec::light, allow_hyphen_values = true)]
    light: Vec<Option<Light>>,
    /// Changes to the front material: key=value:... with keys colour, ambient, diffuse,
    /// specular, emission, shininess, alpha.
    #[arg(long, value_name = "SPEC", value_parser = spec::material_edit)]
    material: Vec<spec::MaterialEdit>,
    /// Changes to the back material (seen with --two-sided), same keys as --material.
    #[arg(long, value_name = "SPEC", value_parser = spec::material_edit)]
    back_material: Vec<spec::MaterialEdit>,
    /// Terms drawn: a list of ambient, diffuse, specular, emission, or all.
    #[arg(long, value_name = "LIST", default_value = "all", value_parser = spec::components)]
    components: Components,
    /// Global ambient intensity (GL_LIGHT_MODEL_AMBIENT).
    #[arg(long, value_name = "R,G,B", value_parser = spec::colour)]
    global_ambient: Option<glam::Vec3>,
    /// Local viewer: view vector toward the eye instead of +Z.
    #[arg(long)]
    local_viewer: bool,
    /// Two-sided lighting: back faces use the flipped normal and the back material.
    #[arg(long)]
    two_sided: bool,
    /// Background colour.
    #[arg(long, value_name = "R,G,B[,A]", value_parser = spec::rgba)]
    background: Option<glam::Vec4>,
    /// Print how long each stage took.
    #[arg(long)]
    timings: bool,
    #[command(flatten)]
    device: DeviceArgs,
}

fn parse_model(s: &str) -> Result<ShadingModel, String> {
    s.parse()
        .map_err(|e: shadelab::shading::UnknownShadingModel| e.to_string())
}

fn parse_mesh(s: &str) -> Result<MeshSpec, String> {
    s.parse()
        .map_err(|e: shadelab::scene::MeshError| e.to_string())
}

/// Runs the command line and turns errors into a message and exit status 1.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render::run(*args),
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
