//! Command-line interface: `shadelab render` and `shadelab info`.

mod info;
mod render;
mod scene_args;
mod spec;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use scene_args::{ImageArgs, SceneArgs};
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

#[derive(Args, Debug)]
#[command(after_long_help = render::EXAMPLES)]
struct RenderArgs {
    /// What to render: a scene file (.toml) or a glTF 2.0 model (.gltf, .glb)
    /// [default: the built-in scene].
    #[arg(value_name = "SCENE")]
    input: Option<PathBuf>,
    /// Output PNG file (written atomically).
    #[arg(short, long, value_name = "FILE", default_value = "shadelab.png")]
    output: PathBuf,
    /// Shading model: flat, interpolation, gouraud or phong [default: phong, or the scene
    /// file's].
    #[arg(short, long, value_name = "MODEL", value_parser = parse_model)]
    model: Option<ShadingModel>,
    /// Print how long each stage took.
    #[arg(long)]
    timings: bool,
    #[command(flatten)]
    image: ImageArgs,
    #[command(flatten)]
    scene: SceneArgs,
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
