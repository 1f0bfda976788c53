//! Animated images: APNG (lossless, every frame's exact pixels) and GIF
//! (256 colours per frame, for places that show nothing else), looping
//! forever, written atomically like every other output.

use std::io::Write;
use std::path::{Path, PathBuf};

use image::RgbaImage;

use crate::output::{write_atomically, OutputError};

/// Frames per second without `--fps`.
pub const DEFAULT_FPS: u32 = 12;
/// The fastest rate: GIF counts delays in hundredths of a second and
/// viewers slow anything under two of them down.
pub const MAX_FPS: u32 = 50;
/// The most pixel bytes an animation may hold in memory while it is made
/// (every frame is kept until the file is encoded).
pub const MAX_HELD_BYTES: u64 = 2 << 30;
/// NeuQuant's sampling step for GIF palettes (1 best to 30 fastest); the
/// quantiser is deterministic, so the same frames give the same file.
const GIF_SPEED: i32 = 10;

/// An animated image format, chosen by the file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AnimationFormat {
    /// `.png`: animated PNG, lossless RGBA.
    Apng,
    /// `.gif`: one palette of at most 256 colours per frame, 1-bit alpha.
    Gif,
}

impl AnimationFormat {
    /// The format `path`'s extension names (`.png` or `.gif`, any case).
    pub fn from_path(path: &Path) -> Result<Self, EncodeError> {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match extension.as_deref() {
            Some("png") => Ok(AnimationFormat::Apng),
            Some("gif") => Ok(AnimationFormat::Gif),
            _ => Err(EncodeError::Extension(path.to_path_buf())),
        }
    }

    /// `APNG` or `GIF`.
    pub fn name(self) -> &'static str {
        match self {
            AnimationFormat::Apng => "APNG",
            AnimationFormat::Gif => "GIF",
        }
    }
}

/// Why an animation cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    /// The file name does not say which format.
    #[error("animation file {0} must end in .png (APNG) or .gif")]
    Extension(PathBuf),
    /// The frame rate is outside `1..=MAX_FPS`.
    #[error("frames per second must be from 1 to {MAX_FPS}, got {0}")]
    Fps(u32),
    /// There is nothing to animate.
    #[error("an animation needs at least one frame")]
    NoFrames,
    /// The frames are not all the same size.
    #[error("frame {index} is {}x{} pixels, frame 0 is {}x{}", got.0, got.1, expected.0, expected.1)]
    FrameSize {
        /// The first frame of another size, from 0.
        index: usize,
        /// Width and height of frame 0.
        expected: (u32, u32),
        /// Width and height of frame `index`.
        got: (u32, u32),
    },
    /// A side longer than GIF's 16-bit sizes hold.
    #[error("{path}: a GIF is at most 65535 pixels on a side, the frames are {width}x{height}")]
    TooLargeForGif {
        /// The file that was to be written.
        path: PathBuf,
        /// Frame width.
        width: u32,
        /// Frame height.
        height: u32,
    },
    /// The frames would not fit in the memory an animation may use.
    #[error(
        "{count} frames of {width}x{height} would hold {} MiB in memory, at most {} MiB: \
         use fewer frames or a smaller image",
        held_bytes(*width, *height, *count) >> 20,
        MAX_HELD_BYTES >> 20
    )]
    TooMuchMemory {
        /// Frame width.
        width: u32,
        /// Frame height.
        height: u32,
        /// Number of frames.
        count: usize,
    },
    /// Encoding or writing the file failed.
    #[error(transparent)]
    Write(#[from] OutputError),
}

/// Checks a frame rate: 1 to [`MAX_FPS`].
pub fn check_fps(fps: u32) -> Result<(), EncodeError> {
    if (1..=MAX_FPS).contains(&fps) {
        Ok(())
    } else {
        Err(EncodeError::Fps(fps))
    }
}

fn held_bytes(width: u32, height: u32, count: usize) -> u64 {
    u64::from(width)
        .saturating_mul(u64::from(height))
        .saturating_mul(4)
        .saturating_mul(count as u64)
}

/// Checks, before anything is rendered, that `count` RGBA8 frames of
/// `width` x `height` fit in [`MAX_HELD_BYTES`].
pub fn check_memory(width: u32, height: u32, count: usize) -> Result<(), EncodeError> {
    if held_bytes(width, height, count) > MAX_HELD_BYTES {
        return Err(EncodeError::TooMuchMemory {
            width,
            height,
            count,
        });
    }
    Ok(())
}

/// The delay of one frame as GIF stores it, in hundredths of a second
/// (rounded: 12 fps gives 8, that is 12.5 frames a second).
pub fn gif_delay(fps: u32) -> u16 {
    let fps = fps.max(1);
    ((100 + fps / 2) / fps).clamp(1, u32::from(u16::MAX)) as u16
}

/// Writes `frames` to `path` as an animation at `fps` frames per second
/// that loops forever, in the format its extension names (see
/// [`AnimationFormat::from_path`]). APNG frames keep their exact pixels and
/// last exactly 1/fps s; GIF frames are quantised to 256 colours each (alpha
/// 0 becomes transparent, any other alpha opaque) and last
/// [`gif_delay`] hundredths. The file appears complete or not at all.
pub fn write_animation(path: &Path, frames: &[RgbaImage], fps: u32) -> Result<(), EncodeError> {
    let format = AnimationFormat::from_path(path)?;
    check_fps(fps)?;
    let first = frames.first().ok_or(EncodeError::NoFrames)?;
    let size = first.dimensions();
    if let Some(index) = frames.iter().position(|f| f.dimensions() != size) {
        return Err(EncodeError::FrameSize {
            index,
            expected: size,
            got: frames[index].dimensions(),
        });
    }
    let (width, height) = size;
    let encode_error =
        |source: Box<dyn std::error::Error + Send + Sync>| OutputError::EncodeAnimation {
            path: path.to_path_buf(),
            format: format.name(),
            source,
        };
    match format {
        AnimationFormat::Apng => write_atomically(path, |writer| {
            write_apng(writer, frames, width, height, fps).map_err(|e| encode_error(e.into()))
        })?,
        AnimationFormat::Gif => {
            let (Ok(w), Ok(h)) = (u16::try_from(width), u16::try_from(height)) else {
                return Err(EncodeError::TooLargeForGif {
                    path: path.to_path_buf(),
                    width,
                    height,
                });
            };
            write_atomically(path, |writer| {
                write_gif(writer, frames, w, h, gif_delay(fps)).map_err(|e| encode_error(e.into()))
            })?
        }
    }
    Ok(())
}

fn write_apng(
    writer: impl Write,
    frames: &[RgbaImage],
    width: u32,
    height: u32,
    fps: u32,
) -> Result<(), png::EncodingError> {
    let mut encoder = png::Encoder::new(writer, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    // As write_png: fast deflate with adaptive filtering.
    encoder.set_compression(png::Compression::Fast);
    let count = u32::try_from(frames.len()).unwrap_or(u32::MAX);
    encoder.set_animated(count, 0)?; // 0 plays: forever
    let fps = u16::try_from(fps).unwrap_or(u16::MAX);
    encoder.set_frame_delay(1, fps)?;
    let mut writer = encoder.write_header()?;
    for frame in frames {
        writer.write_image_data(frame.as_raw())?;
    }
    writer.finish()
}

fn write_gif(
    writer: impl Write,
    frames: &[RgbaImage],
    width: u16,
    height: u16,
    delay: u16,
) -> Result<(), gif::EncodingError> {
    let mut encoder = gif::Encoder::new(writer, width, height, &[])?;
    encoder.set_repeat(gif::Repeat::Infinite)?;
    for image in frames {
        // The quantiser rewrites the pixels it is given.
        let mut pixels = image.as_raw().clone();
        let mut frame = gif::Frame::from_rgba_speed(width, height, &mut pixels, GIF_SPEED);
        frame.delay = delay;
        // Clear to transparent before the next frame, so a transparent
        // background never shows the frame before it.
        frame.dispose = gif::DisposalMethod::Background;
        encoder.write_frame(&frame)?;
    }
    encoder.into_inner().map(drop)
}

#[cfg(test)]
mod tests {
    use std::fs;
    use std::io::BufReader;

    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "shadelab-encode-test-{}-{name}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Three different frames: a gradient that shifts, with one
    /// transparent corner.
    fn frames(width: u32, height: u32) -> Vec<RgbaImage> {
        (0..3u32)
            .map(|i| {
                RgbaImage::from_fn(width, height, |x, y| {
                    let alpha = if x == 0 && y == 0 { 0 } else { 255 };
                    image::Rgba([
                        (x * 40 + i * 60) as u8,
                        (y * 50) as u8,
                        (i * 100) as u8,
                        alpha,
                    ])
                })
            })
            .collect()
    }

    #[test]
    fn an_apng_holds_every_frame_exactly() {
        let dir = scratch("apng");
        let path = dir.join("a.png");
        let frames = frames(5, 4);
        write_animation(&path, &frames, 12).unwrap();

        let file = BufReader::new(fs::File::open(&path).unwrap());
        let mut reader = png::Decoder::new(file).read_info().unwrap();
        let info = reader.info();
        assert_eq!((info.width, info.height), (5, 4));
        let control = info.animation_control().unwrap();
        assert_eq!((control.num_frames, control.num_plays), (3, 0));
        let mut buffer = vec![0; reader.output_buffer_size().unwrap()];
        for expected in &frames {
            let output = reader.next_frame(&mut buffer).unwrap();
            assert_eq!((output.width, output.height), (5, 4));
            let control = reader.info().frame_control().unwrap();
            assert_eq!((control.delay_num, control.delay_den), (1, 12));
            assert_eq!(
                &buffer[..output.buffer_size()],
                expected.as_raw().as_slice()
            );
        }
        assert!(reader.next_frame(&mut buffer).is_err(), "only three frames");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_gif_holds_every_frame_and_loops() {
        let dir = scratch("gif");
        let path = dir.join("a.GIF");
        let frames = frames(6, 3);
        write_animation(&path, &frames, 25).unwrap();

        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options
            .read_info(BufReader::new(fs::File::open(&path).unwrap()))
            .unwrap();
        assert_eq!((decoder.width(), decoder.height()), (6, 3));
        let mut count = 0;
        while let Some(frame) = decoder.read_next_frame().unwrap() {
            assert_eq!((frame.width, frame.height, frame.delay), (6, 3, 4));
            // Few colours: the palette is exact, and alpha 0 is transparent.
            let expected = &frames[count];
            for (got, want) in frame.buffer.chunks(4).zip(expected.as_raw().chunks(4)) {
                if want[3] == 0 {
                    assert_eq!(got[3], 0);
                } else {
                    assert_eq!(got, want);
                }
            }
            count += 1;
        }
        assert_eq!(count, 3);
        assert_eq!(decoder.repeat(), gif::Repeat::Infinite);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_same_frames_give_the_same_gif() {
        let dir = scratch("gif-deterministic");
        // Many colours, so the quantiser has to choose.
        let frames: Vec<RgbaImage> = (0..2)
            .map(|i| {
                RgbaImage::from_fn(40, 40, |x, y| {
                    image::Rgba([(x * 6) as u8, (y * 6) as u8, ((x + y) * 3 + i) as u8, 255])
                })
            })
            .collect();
        let (a, b) = (dir.join("a.gif"), dir.join("b.gif"));
        write_animation(&a, &frames, 12).unwrap();
        write_animation(&b, &frames, 12).unwrap();
        assert_eq!(fs::read(&a).unwrap(), fs::read(&b).unwrap());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_requests_write_nothing() {
        let dir = scratch("refused");
        let frames = frames(4, 4);
        let error = write_animation(&dir.join("a.webp"), &frames, 12).unwrap_err();
        assert!(error.to_string().contains("a.webp"), "{error}");
        assert!(error.to_string().contains(".gif"), "{error}");
        assert!(write_animation(&dir.join("noext"), &frames, 12).is_err());
        assert!(matches!(
            write_animation(&dir.join("a.png"), &[], 12),
            Err(EncodeError::NoFrames)
        ));
        assert!(matches!(
            write_animation(&dir.join("a.png"), &frames, 0),
            Err(EncodeError::Fps(0))
        ));
        assert!(matches!(
            write_animation(&dir.join("a.gif"), &frames, MAX_FPS + 1),
            Err(EncodeError::Fps(_))
        ));
        let mut mixed = frames.clone();
        mixed.push(RgbaImage::new(3, 4));
        assert!(matches!(
            write_animation(&dir.join("a.gif"), &mixed, 12),
            Err(EncodeError::FrameSize { index: 3, .. })
        ));
        let wide = vec![RgbaImage::new(70_000, 1)];
        assert!(matches!(
            write_animation(&dir.join("a.gif"), &wide, 12),
            Err(EncodeError::TooLargeForGif { .. })
        ));
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_write_leaves_no_file_behind() {
        let dir = scratch("taken");
        let target = dir.join("taken.gif");
        fs::create_dir_all(target.join("inside")).unwrap();
        let error = write_animation(&target, &frames(2, 2), 12).unwrap_err();
        assert!(error.to_string().contains("taken.gif"), "{error}");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn memory_and_delays() {
        assert!(check_memory(512, 512, 24).is_ok());
        let error = check_memory(4096, 4096, 3600).unwrap_err();
        assert!(error.to_string().contains("fewer frames"), "{error}");
        assert_eq!(gif_delay(12), 8);
        assert_eq!(gif_delay(25), 4);
        assert_eq!(gif_delay(50), 2);
        assert_eq!(gif_delay(1), 100);
        assert_eq!(gif_delay(3), 33);
    }
}
