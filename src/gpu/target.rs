//! The offscreen render target: colour (multisampled and resolved when
//! asked), depth, and the host-visible buffer the image is read back into.

use ash::vk;

use super::memory::{Buffer, Image, ResourceSet};
use super::{Context, GpuError};

/// The attachments and readback buffer of one render.
pub(crate) struct Target {
    pub extent: vk::Extent2D,
    /// Rendered into: multisampled when `samples > 1`, else also `resolved`.
    pub colour: Image,
    /// Single-sampled result that is copied out (the resolve target with MSAA).
    pub resolved: Option<Image>,
    pub depth: Image,
    pub depth_aspect: vk::ImageAspectFlags,
    pub readback: Buffer,
    /// The depth image read back too (4 bytes a pixel, `D32_SFLOAT`), for
    /// a render that is one half of a sort-last pair (src/gpu/sort_last.rs).
    pub depth_readback: Option<Buffer>,
}

impl Target {
    /// The format of the colour attachment: UNORM stores the equation's
    /// value as GL's default framebuffer does; sRGB encodes it.
    pub fn colour_format(srgb: bool) -> vk::Format {
        if srgb {
            vk::Format::R8G8B8A8_SRGB
        } else {
            vk::Format::R8G8B8A8_UNORM
        }
    }

    /// The largest side an image may have on this device.
    pub fn max_side(ctx: &Context) -> u32 {
        let l = &ctx.limits;
        l.max_image_dimension2_d
            .min(l.max_framebuffer_width)
            .min(l.max_framebuffer_height)
            .min(l.max_viewport_dimensions[0])
            .min(l.max_viewport_dimensions[1])
    }

    /// The sample counts usable for both colour and depth.
    pub fn sample_counts(ctx: &Context) -> vk::SampleCountFlags {
        ctx.limits.framebuffer_color_sample_counts & ctx.limits.framebuffer_depth_sample_counts
    }

    /// Device memory the attachments and readback buffer of a render take,
    /// before alignment: colour and depth per sample, the resolve image
    /// when multisampled, and the readback buffer.
    pub fn bytes_needed(ctx: &Context, width: u32, height: u32, samples: u32) -> u64 {
        let depth_bytes: u64 = match ctx.depth_format {
            vk::Format::D16_UNORM => 2,
            vk::Format::D32_SFLOAT_S8_UINT => 8,
            _ => 4,
        };
        let resolve = if samples > 1 { 4 } else { 0 };
        u64::from(width)
            * u64::from(height)
            * ((4 + depth_bytes) * u64::from(samples) + resolve + 4)
    }

    /// Creates the attachments (sizes and samples already checked), and
    /// with `keep_depth` a buffer the depth is read back into (single
    /// sampled, `D32_SFLOAT` only: the caller checks).
    pub fn new(
        frame: &mut ResourceSet,
        ctx: &Context,
        extent: vk::Extent2D,
        samples: vk::SampleCountFlags,
        srgb: bool,
        keep_depth: bool,
    ) -> Result<Target, GpuError> {
        let colour_format = Target::colour_format(srgb);
        let multisampled = samples != vk::SampleCountFlags::TYPE_1;
        let colour_usage = if multisampled {
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT
        } else {
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC
        };
        let colour = frame.image(
            extent,
            colour_format,
            samples,
            colour_usage,
            vk::ImageAspectFlags::COLOR,
            "the colour attachment",
        )?;
        let resolved = if multisampled {
            Some(frame.image(
                extent,
                colour_format,
                vk::SampleCountFlags::TYPE_1,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                vk::ImageAspectFlags::COLOR,
                "the resolved colour image",
            )?)
        } else {
            None
        };
        let depth_aspect = match ctx.depth_format {
            vk::Format::D32_SFLOAT_S8_UINT | vk::Format::D24_UNORM_S8_UINT => {
                vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL
            }
            _ => vk::ImageAspectFlags::DEPTH,
        };
        let depth_usage = if keep_depth {
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC
        } else {
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT
        };
        let depth = frame.image(
            extent,
            ctx.depth_format,
            samples,
            depth_usage,
            vk::ImageAspectFlags::DEPTH,
            "the depth attachment",
        )?;
        let bytes = u64::from(extent.width) * u64::from(extent.height) * 4;
        let depth_readback = if keep_depth {
            Some(frame.buffer(
                bytes,
                vk::BufferUsageFlags::TRANSFER_DST,
                vk::MemoryPropertyFlags::HOST_VISIBLE,
                vk::MemoryPropertyFlags::HOST_CACHED,
                "the depth readback buffer",
            )?)
        } else {
            None
        };
        let readback = frame.buffer(
            bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            vk::MemoryPropertyFlags::HOST_VISIBLE,
            vk::MemoryPropertyFlags::HOST_CACHED,
            "the readback buffer",
        )?;
        Ok(Target {
            extent,
            colour,
            resolved,
            depth,
            depth_aspect,
            readback,
            depth_readback,
        })
    }

    /// The single-sampled image holding the final pixels.
    pub fn output(&self) -> &Image {
        self.resolved.as_ref().unwrap_or(&self.colour)
    }
}
