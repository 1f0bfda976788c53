//! Flags and helpers for frame sequences: `--turntable N`, `--orbit-light
//! N`, `--animate FILE`, `--fps` and `--no-frames`, shared by `render` and
//! `compare`.

use super::exit::outln;
use std::path::Path;
use std::time::Duration;

use anyhow::Result;
use clap::Args;

use shadelab::animation::encode::{self, AnimationFormat, DEFAULT_FPS};
use shadelab::animation::{check_frame_count, Motion, MAX_FRAMES};
use shadelab::gpu::Timings;

/// What moves, and over how many frames. At most one of the two.
#[derive(Args, Debug, Clone)]
#[group(id = "motion", multiple = false)]
pub struct MotionArgs {
    /// Render N frames with the eye orbiting the camera's target about its up axis, one full
    /// turn (frame 0 is the scene as given).
    #[arg(long, value_name = "N", value_parser = parse_frame_count, allow_hyphen_values = true)]
    pub turntable: Option<usize>,
    /// Render N frames with every light circling the view axis through the target, one full
    /// turn: the highlight travels round the object (frame 0 is the scene as given).
    #[arg(long, value_name = "N", value_parser = parse_frame_count, allow_hyphen_values = true)]
    pub orbit_light: Option<usize>,
}

impl MotionArgs {
    /// The motion asked for and its frame count, if any.
    pub fn motion(&self) -> Option<(Motion, usize)> {
        match (self.turntable, self.orbit_light) {
            (Some(n), _) => Some((Motion::Turntable, n)),
            (None, Some(n)) => Some((Motion::OrbitLight, n)),
            (None, None) => None,
        }
    }
}

/// The animated image of a frame sequence.
#[derive(Args, Debug, Clone)]
pub struct AnimateArgs {
    /// With --turntable or --orbit-light: also write the frames as one animated image that
    /// loops forever, FILE.png (APNG, lossless) or FILE.gif (256 colours per frame).
    #[arg(long, value_name = "FILE", requires = "motion")]
    pub animate: Option<std::path::PathBuf>,
    /// Frames per second of the animation, 1 to 50 [default: 12].
    #[arg(long, value_name = "FPS", requires = "animate", value_parser = parse_fps, allow_hyphen_values = true)]
    pub fps: Option<u32>,
}

impl AnimateArgs {
    /// The frame rate asked for, or the default.
    pub fn fps(&self) -> u32 {
        self.fps.unwrap_or(DEFAULT_FPS)
    }
}

fn parse_frame_count(s: &str) -> Result<usize, String> {
    let count = s.trim().parse::<usize>().map_err(|_| {
        format!("expected a whole number of frames from 1 to {MAX_FRAMES}, got '{s}'")
    })?;
    check_frame_count(count).map_err(|e| e.to_string())?;
    Ok(count)
}

fn parse_fps(s: &str) -> Result<u32, String> {
    let fps = s
        .trim()
        .parse::<u32>()
        .map_err(|_| format!("expected a whole number of frames per second, got '{s}'"))?;
    encode::check_fps(fps).map_err(|e| e.to_string())?;
    Ok(fps)
}

/// Checks an `--animate` file before rendering: a known extension, a
/// writable place.
pub fn check_animation_output(path: &Path) -> Result<AnimationFormat> {
    let format = AnimationFormat::from_path(path)?;
    super::out_dir::check_writable(path, "output file")?;
    Ok(format)
}

/// The stages of many renders added up.
#[derive(Clone, Copy, Debug, Default)]
pub struct TimingSums {
    /// Frames added.
    pub frames: usize,
    /// Every stage, summed.
    pub sum: Timings,
    /// The device's draw time summed, while every frame had one.
    pub gpu_draw: Option<Duration>,
}

impl TimingSums {
    /// Adds one render's timings.
    pub fn add(&mut self, t: &Timings) {
        self.gpu_draw = match (self.frames, self.gpu_draw, t.gpu_draw) {
            (0, _, Some(d)) => Some(d),
            (_, Some(sum), Some(d)) => Some(sum + d),
            _ => None,
        };
        self.frames += 1;
        let s = &mut self.sum;
        s.prepare += t.prepare;
        s.pipelines += t.pipelines;
        s.upload += t.upload;
        s.draw += t.draw;
        s.readback += t.readback;
    }

    /// The rows of `--timings` for the render stages, labelled as sums.
    pub fn rows(&self) -> Vec<(&'static str, Duration)> {
        let s = &self.sum;
        let mut rows = vec![
            ("prepare (sum)", s.prepare),
            ("pipelines (sum)", s.pipelines),
            ("upload (sum)", s.upload),
            ("draw (sum)", s.draw),
        ];
        if let Some(gpu) = self.gpu_draw {
            rows.push(("gpu draw (sum)", gpu));
        }
        rows.push(("readback (sum)", s.readback));
        rows
    }
}

/// Prints `--timings` rows in milliseconds.
pub fn print_rows(rows: &[(&str, Duration)]) {
    for (stage, time) in rows {
        outln!("  {stage:<14} {:>10.2} ms", time.as_secs_f64() * 1e3);
    }
}
