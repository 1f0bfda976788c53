//! Conversions between shadelab's plain types and Vulkan's, in one place so
//! that no `ash` type crosses the public API (the pattern of wgpu-hal's
//! `conv.rs`).
//!
//! Error mapping: every failing Vulkan call becomes a [`GpuError`] that
//! names the call; its result code is kept as a [`VulkanCode`], which
//! prints the specification's description of it, gives its name
//! (`ERROR_DEVICE_LOST`) and classifies the codes a caller can act on. Codes shadelab treats specially are
//! mapped to their own variants before they get here: `TIMEOUT` from a
//! fence wait to [`GpuError::Timeout`], a failed allocation to
//! [`GpuError::OutOfMemory`].

use std::fmt;

use ash::vk;

use super::{DeviceKind, GpuError};

/// A Vulkan result code, without the Vulkan type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VulkanCode(i32);

impl VulkanCode {
    /// The numeric `VkResult`, as the specification lists it.
    pub fn raw(self) -> i32 {
        self.0
    }

    /// The code's name in the specification, such as `ERROR_DEVICE_LOST`.
    pub fn name(self) -> String {
        format!("{:?}", vk::Result::from_raw(self.0))
    }

    /// The device or host ran out of memory.
    pub fn is_out_of_memory(self) -> bool {
        matches!(
            vk::Result::from_raw(self.0),
            vk::Result::ERROR_OUT_OF_HOST_MEMORY | vk::Result::ERROR_OUT_OF_DEVICE_MEMORY
        )
    }

    /// The device was lost (a driver crash or reset): nothing more can run on it.
    pub fn is_device_lost(self) -> bool {
        vk::Result::from_raw(self.0) == vk::Result::ERROR_DEVICE_LOST
    }
}

impl From<vk::Result> for VulkanCode {
    fn from(result: vk::Result) -> Self {
        VulkanCode(result.as_raw())
    }
}

impl fmt::Display for VulkanCode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // ash describes every code it knows and prints others as numbers.
        fmt::Display::fmt(&vk::Result::from_raw(self.0), f)
    }
}

/// The error for a failed call.
pub(crate) fn vulkan_error(call: &'static str, result: vk::Result) -> GpuError {
    GpuError::Vulkan {
        call,
        result: result.into(),
    }
}

/// The kind of a physical device.
pub(crate) fn device_kind(t: vk::PhysicalDeviceType) -> DeviceKind {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => DeviceKind::DiscreteGpu,
        vk::PhysicalDeviceType::INTEGRATED_GPU => DeviceKind::IntegratedGpu,
        vk::PhysicalDeviceType::VIRTUAL_GPU => DeviceKind::VirtualGpu,
        vk::PhysicalDeviceType::CPU => DeviceKind::Cpu,
        _ => DeviceKind::Other,
    }
}

/// The flag for `samples` per pixel, or `None` when that is not a count
/// Vulkan can express (1, 2, 4, ... 64).
pub(crate) fn sample_count(samples: u32) -> Option<vk::SampleCountFlags> {
    (samples.is_power_of_two() && samples <= 64).then(|| vk::SampleCountFlags::from_raw(samples))
}

/// The sample counts in `flags`, ascending.
pub(crate) fn sample_counts(flags: vk::SampleCountFlags) -> Vec<u32> {
    (0..7)
        .map(|b| 1u32 << b)
        .filter(|n| flags.as_raw() & n != 0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_keep_vulkans_names_and_classes() {
        let lost = VulkanCode::from(vk::Result::ERROR_DEVICE_LOST);
        assert_eq!(lost.name(), "ERROR_DEVICE_LOST");
        assert!(lost.to_string().contains("device has been lost"));
        assert!(lost.is_device_lost() && !lost.is_out_of_memory());
        assert!(VulkanCode::from(vk::Result::ERROR_OUT_OF_DEVICE_MEMORY).is_out_of_memory());
        assert_eq!(lost.raw(), -4);
    }

    #[test]
    fn sample_counts_round_trip() {
        assert_eq!(sample_count(4), Some(vk::SampleCountFlags::TYPE_4));
        assert_eq!(sample_count(3), None);
        assert_eq!(sample_count(128), None);
        let flags = vk::SampleCountFlags::TYPE_1 | vk::SampleCountFlags::TYPE_8;
        assert_eq!(sample_counts(flags), vec![1, 8]);
    }
}
