//! A `VkPipelineCache` kept on disk between runs, so a real GPU's driver
//! compiles each pipeline once per machine rather than once per process.
//! (Lavapipe's cache data is only a header: there Mesa's own shader disk
//! cache does this job.)
//!
//! The file lives in `$SHADELAB_CACHE_DIR`, else `$XDG_CACHE_HOME/shadelab`,
//! else `~/.cache/shadelab`; an empty `SHADELAB_CACHE_DIR` turns the cache
//! off. Its name carries the device, the driver version and a hash of the
//! embedded shaders, so an update of either starts a new file. Data whose
//! header does not match this device is ignored, never handed to the driver
//! (drivers are not required to survive foreign data), and any failure to
//! read or write the cache only costs compile time: it is never an error.

use std::fs;
use std::path::{Path, PathBuf};

use ash::vk;

use super::{shaders, Context};

/// Environment variable naming the cache folder; empty turns the cache off.
pub const CACHE_DIR_ENV: &str = "SHADELAB_CACHE_DIR";

/// The pipeline cache of one renderer and where it is kept.
pub(crate) struct PipelineCache {
    pub cache: vk::PipelineCache,
    path: Option<PathBuf>,
    /// Whether pipelines were created since loading, i.e. worth saving.
    pub dirty: bool,
}

/// The folder the cache goes in, or `None` when it is off or there is no
/// home to put it in.
pub fn cache_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os(CACHE_DIR_ENV) {
        return (!dir.is_empty()).then(|| PathBuf::from(dir));
    }
    if let Some(xdg) = std::env::var_os("XDG_CACHE_HOME").filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(xdg).join("shadelab"));
    }
    let home = std::env::var_os("HOME").filter(|d| !d.is_empty())?;
    Some(PathBuf::from(home).join(".cache").join("shadelab"))
}

/// FNV-1a over every embedded SPIR-V module: changes whenever a shader does.
fn shader_hash() -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for module in shaders::ALL {
        for &byte in module.iter() {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
    }
    hash
}

/// The cache file for this device, driver and set of shaders.
fn file_name(props: &vk::PhysicalDeviceProperties) -> String {
    let uuid: String = props
        .pipeline_cache_uuid
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    format!(
        "pipelines-{:04x}-{:04x}-{:08x}-{uuid}-{:016x}.bin",
        props.vendor_id,
        props.device_id,
        props.driver_version,
        shader_hash()
    )
}

/// Whether `data` starts with a version-one pipeline cache header for this
/// device (the layout the Vulkan specification fixes for every driver).
pub(crate) fn header_matches(data: &[u8], props: &vk::PhysicalDeviceProperties) -> bool {
    let word = |at: usize| {
        data.get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let header_len = word(0).unwrap_or(0) as usize;
    header_len >= 32
        && data.len() >= header_len
        && word(4) == Some(vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32)
        && word(8) == Some(props.vendor_id)
        && word(12) == Some(props.device_id)
        && data[16..32] == props.pipeline_cache_uuid
}

impl PipelineCache {
    /// Creates the cache, seeded from disk when a matching file exists.
    pub fn load(ctx: &Context) -> Self {
        let path = cache_dir().map(|dir| dir.join(file_name(&ctx.properties)));
        let seed = path
            .as_deref()
            // Through the bounded read: a cache file replaced by a FIFO or
            // a device must not hang or fill memory.
            .and_then(|p| crate::input::read_file(p, &crate::input::FileAccess::default()).ok())
            .filter(|data| header_matches(data, &ctx.properties));
        let create = |data: &[u8]| {
            let info = vk::PipelineCacheCreateInfo::default().initial_data(data);
            // SAFETY: a valid create-info; `data` is empty or carries a
            // header this device wrote (checked above). Destroyed in
            // PipelineCache::destroy.
            unsafe { ctx.device.create_pipeline_cache(&info, None) }
        };
        let cache = seed
            .as_deref()
            .and_then(|data| create(data).ok())
            .or_else(|| create(&[]).ok())
            .unwrap_or_else(vk::PipelineCache::null);
        PipelineCache {
            cache,
            path,
            dirty: false,
        }
    }

    /// Writes the cache to disk if pipelines were created since it was
    /// loaded. Failures are ignored: the cache is only an optimisation.
    pub fn save(&mut self, device: &ash::Device) {
        let (Some(path), false) = (&self.path, self.cache == vk::PipelineCache::null()) else {
            return;
        };
        if !self.dirty {
            return;
        }
        // SAFETY: the cache is live and not being written by another thread
        // (pipelines are built on the renderer's thread only).
        let Ok(data) = (unsafe { device.get_pipeline_cache_data(self.cache) }) else {
            return;
        };
        if write_file(path, &data).is_ok() {
            self.dirty = false;
        }
    }

    /// Destroys the cache.
    ///
    /// # Safety
    /// No pipeline creation may be using it; call once.
    pub unsafe fn destroy(&mut self, device: &ash::Device) {
        // SAFETY: guaranteed by the caller; a null handle is ignored.
        unsafe { device.destroy_pipeline_cache(self.cache, None) };
        self.cache = vk::PipelineCache::null();
    }
}

/// Writes `data` to `path` through a temporary file and a rename, so that a
/// concurrent reader sees the old file or the new one, never half of one.
fn write_file(path: &Path, data: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        fs::create_dir_all(dir)?;
    }
    crate::output::write_bytes(path, data).map_err(std::io::Error::other)
}
