//! Everything that talks to Vulkan, on `ash`. Nothing outside this module
//! imports `ash`; the rest of the crate hands it a [`Scene`](crate::scene::Scene)
//! and gets pixels back.
//!
//! Ownership: [`Context`] owns the device and destroys it in its `Drop`,
//! and shares (`Arc`) the instance, the debug messenger and the loader,
//! which go when the last device made from them does; [`Renderer`] owns what lives as
//! long as it does (pipelines, layouts, command pool, fences, queries);
//! buffers, images and their memory live in a `memory::ResourceSet`
//! (one per frame slot, one per uploaded scene geometry) that destroys
//! them once when it drops.

mod context;
mod conv;
mod debug;
mod driver_files;
mod geometry;
mod instance;
mod memory;
mod overlay;
pub mod pipeline_cache;
mod pipelines;
mod renderer;
pub mod shaders;
mod target;
mod textures;
pub mod uniforms;

pub use context::{
    system_report, Context, ContextOptions, DeviceKind, DeviceReport, DeviceSelector, SystemReport,
};
pub use conv::VulkanCode;
pub use debug::ValidationCounts;
pub use driver_files::DIRECT_DRIVER_ENV;
pub use overlay::Overlay;
pub use renderer::{
    RenderSettings, RenderedImage, Renderer, Timings, FRAMES_IN_FLIGHT, SORT_LAST_MIN_TRIANGLES,
};
pub use textures::{
    TextureCacheUsage, BUDGET_BYTES as TEXTURE_BUDGET_BYTES, MAX_IMAGES as TEXTURE_MAX_IMAGES,
};

use ash::vk;

/// No render on any device shadelab supports takes this long; reaching it
/// means the driver is stuck, and an error beats a hang.
pub(crate) const FENCE_TIMEOUT_NS: u64 = 600_000_000_000;

/// Environment variable that turns the validation layer on (`1`, `true`).
pub const VALIDATION_ENV: &str = "SHADELAB_VALIDATION";
/// Environment variable that adds synchronisation validation (`1`, `true`).
pub const SYNC_VALIDATION_ENV: &str = "SHADELAB_SYNC_VALIDATION";
/// Environment variable that, set to `1`, has `shadelab render` draw a
/// big render on lavapipe over two devices (`Renderer::render_sort_last`)
/// instead of one.
pub const SORT_LAST_ENV: &str = "SHADELAB_SORT_LAST";
/// Environment variable that chooses the device like `--device`.
pub const DEVICE_ENV: &str = "SHADELAB_DEVICE";

/// What can go wrong on the Vulkan side, phrased for the user.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// The Vulkan loader library could not be opened.
    #[error("cannot load the Vulkan loader ({0}); install libvulkan1 and a driver such as mesa-vulkan-drivers")]
    Loader(String),
    /// A Vulkan call failed.
    #[error("{call} failed: {result}")]
    Vulkan {
        /// The Vulkan function.
        call: &'static str,
        /// Its result code.
        result: VulkanCode,
    },
    /// Memory for a resource could not be allocated.
    #[error("out of memory allocating {what} ({bytes} bytes): {result}")]
    OutOfMemory {
        /// What the memory was for.
        what: &'static str,
        /// How much was asked for.
        bytes: u64,
        /// The Vulkan result.
        result: VulkanCode,
    },
    /// Validation was asked for but the Khronos layer is not installed.
    #[error("the validation layer VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)")]
    ValidationLayerMissing,
    /// No device can render.
    #[error("no usable Vulkan device: {0}")]
    NoDevice(String),
    /// `--device` named no device.
    #[error("no Vulkan device matches '{wanted}'; devices: {available}")]
    DeviceNotFound {
        /// What the user asked for.
        wanted: String,
        /// The devices there are.
        available: String,
    },
    /// The device lacks something a render needs.
    #[error("{0}")]
    Unsupported(String),
    /// Submitted work did not finish in time: the driver is stuck.
    #[error("the device did not finish its work within {seconds} s")]
    Timeout {
        /// How long shadelab waited.
        seconds: u64,
    },
    /// The image size is outside what the device allows.
    #[error("image size {width}x{height} is not possible: each side must be between 1 and {max} on this device")]
    InvalidSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The device's largest image side.
        max: u32,
    },
    /// The scene is malformed.
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
}

/// Attaches the name of the Vulkan call to its error result.
pub(crate) trait VkContext<T> {
    fn call(self, call: &'static str) -> Result<T, GpuError>;
}

impl<T> VkContext<T> for Result<T, vk::Result> {
    fn call(self, call: &'static str) -> Result<T, GpuError> {
        self.map_err(|result| conv::vulkan_error(call, result))
    }
}

impl From<GpuError> for crate::error::Error {
    /// Sorts the Vulkan side's failures into what a caller can act on: no
    /// device at all, a lost device, settings the device refuses, a bad
    /// scene, and the rest.
    fn from(error: GpuError) -> Self {
        use crate::error::Error;
        match error {
            GpuError::Scene(scene) => Error::invalid_scene(scene),
            GpuError::Loader(_)
            | GpuError::NoDevice(_)
            | GpuError::DeviceNotFound { .. }
            | GpuError::ValidationLayerMissing => Error::NoVulkanDevice {
                source: Box::new(error),
            },
            GpuError::Vulkan { result, .. } if result.is_device_lost() => Error::DeviceLost {
                source: Box::new(error),
            },
            GpuError::Timeout { .. } => Error::DeviceLost {
                source: Box::new(error),
            },
            GpuError::InvalidSize { .. } => Error::InvalidSettings {
                source: Box::new(error),
            },
            // What the device lacks is mostly about the settings (samples,
            // memory for the image size); `Renderer::render` checks those
            // first and reports them as `InvalidSettings`.
            GpuError::Unsupported(_) | GpuError::Vulkan { .. } | GpuError::OutOfMemory { .. } => {
                Error::Vulkan {
                    source: Box::new(error),
                }
            }
        }
    }
}
