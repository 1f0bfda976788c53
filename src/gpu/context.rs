//! Instance, device choice and logical device.

use std::cell::Cell;
use std::ffi::CStr;
use std::fmt;
use std::str::FromStr;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use ash::vk;

use super::debug::ValidationCounts;
use super::instance::{layer_available, Instance, REQUIRED_API};
use super::{GpuError, VkContext};

/// Held while a context is made (instance, device choice, device) or
/// destroyed.
///
/// The Vulkan loader keeps every instance and logical device of the process
/// in lists that `vkCreateDevice`, `vkDestroyDevice` and device enumeration
/// change without a lock, while `vkGetDeviceProcAddr` (which `ash` calls for
/// every device function right after creation) walks them. Two contexts made
/// or dropped on two threads at once can therefore read a freed entry: the
/// batch tests crashed there in 13 runs of 30 on Debian 13's loader
/// (docs/architecture.md, "Threads"). The Vulkan specification lets these
/// calls run concurrently, so the fault is the loader's; until every
/// supported loader is fixed, shadelab serialises them itself. It happens
/// once per renderer, so the lock costs nothing measurable; rendering is not
/// serialised.
static LOADER_LIFECYCLE: Mutex<()> = Mutex::new(());

thread_local! {
    /// Whether this thread holds [`LOADER_LIFECYCLE`]: making a context
    /// holds it throughout and makes (and on an error path drops) an
    /// instance inside, which takes it too.
    static LIFECYCLE_HELD: Cell<bool> = const { Cell::new(false) };
}

/// [`LOADER_LIFECYCLE`], held until dropped; taken again on a thread that
/// holds it already, it is a no-op.
pub(super) struct Lifecycle(Option<MutexGuard<'static, ()>>);

impl Drop for Lifecycle {
    fn drop(&mut self) {
        if self.0.is_some() {
            LIFECYCLE_HELD.with(|held| held.set(false));
        }
    }
}

/// Takes [`LOADER_LIFECYCLE`] unless this thread holds it. A panic while it
/// was held cannot leave the `()` it guards in a bad state, so a poisoned
/// lock is simply taken.
pub(super) fn loader_lifecycle() -> Lifecycle {
    if LIFECYCLE_HELD.with(Cell::get) {
        return Lifecycle(None);
    }
    let guard = LOADER_LIFECYCLE
        .lock()
        .unwrap_or_else(PoisonError::into_inner);
    LIFECYCLE_HELD.with(|held| held.set(true));
    Lifecycle(Some(guard))
}

/// Which device to render on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DeviceSelector {
    /// The index in `shadelab info`'s list.
    Index(usize),
    /// A case-insensitive part of the device name, e.g. `llvmpipe`.
    Name(String),
}

impl FromStr for DeviceSelector {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.parse::<usize>() {
            Ok(i) => DeviceSelector::Index(i),
            Err(_) => DeviceSelector::Name(s.to_string()),
        })
    }
}

impl fmt::Display for DeviceSelector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DeviceSelector::Index(i) => write!(f, "{i}"),
            DeviceSelector::Name(n) => f.write_str(n),
        }
    }
}

/// How to create a [`Context`].
#[derive(Clone, Debug, Default)]
pub struct ContextOptions {
    /// Enable the Khronos validation layer and count its messages.
    pub validation: bool,
    /// Also enable the layer's synchronisation validation (hazards between
    /// commands and between submissions, such as frames in flight racing
    /// on one resource). Implies `validation`; slow, so for tests.
    pub synchronization_validation: bool,
    /// Upload geometry through a staging buffer and a copy even where
    /// device memory is host-visible: the path a discrete GPU takes, made
    /// testable on lavapipe and integrated GPUs.
    pub staging_uploads: bool,
    /// A specific device; by default the best one (discrete > integrated >
    /// virtual > CPU).
    pub device: Option<DeviceSelector>,
}

/// What `shadelab info` prints about one physical device.
#[derive(Clone, Debug)]
pub struct DeviceReport {
    /// Index in enumeration order (what `--device N` takes).
    pub index: usize,
    /// Device name.
    pub name: String,
    /// Discrete GPU, integrated GPU, virtual GPU, CPU or other.
    pub kind: DeviceKind,
    /// Vulkan version the device supports.
    pub api_version: String,
    /// Driver name and information string.
    pub driver: String,
    /// Why shadelab cannot use it, if it cannot.
    pub unusable: Option<String>,
    /// Largest image side.
    pub max_image_dimension_2d: u32,
    /// Supported sample counts for colour and depth attachments both.
    pub sample_counts: Vec<u32>,
    /// Largest uniform buffer range.
    pub max_uniform_buffer_range: u32,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period_ns: f32,
    /// Memory heaps: size in bytes and whether device-local.
    pub heaps: Vec<(u64, bool)>,
    /// Memory types as readable flag lists.
    pub memory_types: Vec<String>,
}

/// What `shadelab info` prints.
#[derive(Clone, Debug)]
pub struct SystemReport {
    /// Instance (loader) version.
    pub instance_version: String,
    /// Whether the Khronos validation layer is installed.
    pub validation_layer: bool,
    /// Every physical device.
    pub devices: Vec<DeviceReport>,
}

/// The Vulkan instance and device shadelab renders with.
pub struct Context {
    /// The instance's function table (a copy of `shared.handle`).
    pub(crate) instance: ash::Instance,
    /// The device chosen, for format queries.
    pub(crate) physical: vk::PhysicalDevice,
    pub(crate) limits: vk::PhysicalDeviceLimits,
    /// Identity of the device and driver (the pipeline cache's key).
    pub(crate) properties: vk::PhysicalDeviceProperties,
    pub(crate) memory: vk::PhysicalDeviceMemoryProperties,
    /// Valid bits of the queue's timestamps; 0 when it has none.
    pub(crate) timestamp_valid_bits: u32,
    /// See [`ContextOptions::staging_uploads`].
    pub(crate) staging_uploads: bool,
    pub(crate) device: ash::Device,
    pub(crate) queue: vk::Queue,
    pub(crate) queue_family: u32,
    pub(crate) depth_format: vk::Format,
    /// The optional 1.0 features enabled (those the overlays use, where the
    /// device has them).
    pub(crate) features: vk::PhysicalDeviceFeatures,
    device_name: String,
    /// Time spent creating the instance (loader, layers, driver discovery).
    pub instance_time: Duration,
    /// Time spent choosing and creating the device.
    pub device_time: Duration,
    /// Whether the instance was given lavapipe alone (no driver search).
    pub direct_driver: bool,
    // Owns the instance, the messenger and the loader; dropped after
    // Context::drop has destroyed the device. Shared with a helper device
    // made by Context::helper.
    shared: Arc<Instance>,
}

fn version_string(v: u32) -> String {
    format!(
        "{}.{}.{}",
        vk::api_version_major(v),
        vk::api_version_minor(v),
        vk::api_version_patch(v)
    )
}

/// The kind of a physical device, in the order the default choice prefers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum DeviceKind {
    /// A discrete GPU.
    DiscreteGpu,
    /// A GPU sharing the host's memory.
    IntegratedGpu,
    /// A GPU in a virtual machine.
    VirtualGpu,
    /// Software rendering on the CPU, such as lavapipe.
    Cpu,
    /// Anything else.
    Other,
}

impl fmt::Display for DeviceKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            DeviceKind::DiscreteGpu => "discrete GPU",
            DeviceKind::IntegratedGpu => "integrated GPU",
            DeviceKind::VirtualGpu => "virtual GPU",
            DeviceKind::Cpu => "CPU",
            DeviceKind::Other => "other",
        })
    }
}

fn graphics_queue_family(instance: &ash::Instance, physical: vk::PhysicalDevice) -> Option<u32> {
    // SAFETY: `physical` was enumerated from `instance`.
    let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
    families
        .iter()
        .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
        .map(|i| i as u32)
}

fn describe(instance: &ash::Instance, index: usize, physical: vk::PhysicalDevice) -> DeviceReport {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: `physical` belongs to `instance`, which is a 1.3 instance, so
    // vkGetPhysicalDeviceProperties2 is available; `props2` chains only
    // structs that live across the call.
    unsafe { instance.get_physical_device_properties2(physical, &mut props2) };
    let props = props2.properties;
    // SAFETY: as above.
    let memory = unsafe { instance.get_physical_device_memory_properties(physical) };
    let limits = props.limits;
    let counts = limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts;
    let unusable = if props.api_version < REQUIRED_API {
        Some(format!(
            "supports Vulkan {}, shadelab needs 1.3",
            version_string(props.api_version)
        ))
    } else if graphics_queue_family(instance, physical).is_none() {
        Some("has no graphics queue".to_string())
    } else {
        None
    };
    let c_str = |s: Result<&CStr, _>| {
        s.map(|s: &CStr| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    DeviceReport {
        index,
        name: c_str(props.device_name_as_c_str()),
        kind: super::conv::device_kind(props.device_type),
        api_version: version_string(props.api_version),
        driver: format!(
            "{} ({})",
            c_str(driver.driver_name_as_c_str()),
            c_str(driver.driver_info_as_c_str())
        ),
        unusable,
        max_image_dimension_2d: limits.max_image_dimension2_d,
        sample_counts: super::conv::sample_counts(counts),
        max_uniform_buffer_range: limits.max_uniform_buffer_range,
        timestamp_period_ns: limits.timestamp_period,
        heaps: memory
            .memory_heaps_as_slice()
            .iter()
            .map(|h| (h.size, h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL)))
            .collect(),
        memory_types: memory
            .memory_types_as_slice()
            .iter()
            .map(|t| format!("{:?}", t.property_flags))
            .collect(),
    }
}

fn enumerate(
    instance: &ash::Instance,
) -> Result<Vec<(vk::PhysicalDevice, DeviceReport)>, GpuError> {
    // SAFETY: a query on a live instance.
    let physicals =
        unsafe { instance.enumerate_physical_devices() }.call("vkEnumeratePhysicalDevices")?;
    Ok(physicals
        .into_iter()
        .enumerate()
        .map(|(i, p)| (p, describe(instance, i, p)))
        .collect())
}

/// Lists the instance version and every device, for `shadelab info`.
pub fn system_report() -> Result<SystemReport, GpuError> {
    let _lifecycle = loader_lifecycle();
    // Every driver, as the loader finds them: this is the list to choose from.
    let instance = Instance::new(&ContextOptions::default(), false)?;
    let entry = instance.entry();
    // SAFETY: a plain query.
    let version = unsafe { entry.try_enumerate_instance_version() }
        .call("vkEnumerateInstanceVersion")?
        .unwrap_or(vk::API_VERSION_1_0);
    let validation_layer = layer_available(entry)?;
    let devices = enumerate(&instance.handle)?;
    Ok(SystemReport {
        instance_version: version_string(version),
        validation_layer,
        devices: devices.into_iter().map(|(_, d)| d).collect(),
    })
}

fn choose(
    devices: &[(vk::PhysicalDevice, DeviceReport)],
    selector: Option<&DeviceSelector>,
) -> Result<(vk::PhysicalDevice, DeviceReport), GpuError> {
    let listing = || {
        devices
            .iter()
            .map(|(_, d)| format!("{}: {} ({})", d.index, d.name, d.kind))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let chosen = match selector {
        Some(DeviceSelector::Index(i)) => devices.get(*i),
        Some(DeviceSelector::Name(name)) => {
            let wanted = name.to_lowercase();
            let matching: Vec<_> = devices
                .iter()
                .filter(|(_, d)| d.name.to_lowercase().contains(&wanted))
                .collect();
            matching
                .iter()
                .find(|(_, d)| d.unusable.is_none())
                .or(matching.first())
                .copied()
        }
        None => {
            let best = devices
                .iter()
                .filter(|(_, d)| d.unusable.is_none())
                .min_by_key(|(_, d)| (d.kind, d.index));
            return best.cloned().ok_or_else(|| {
                GpuError::NoDevice(if devices.is_empty() {
                    "no Vulkan driver found (install mesa-vulkan-drivers for lavapipe)".into()
                } else {
                    format!(
                        "none supports Vulkan 1.3 with a graphics queue ({})",
                        listing()
                    )
                })
            });
        }
    };
    let Some((physical, report)) = chosen else {
        return Err(GpuError::DeviceNotFound {
            wanted: selector.map(|s| s.to_string()).unwrap_or_default(),
            available: listing(),
        });
    };
    if let Some(why) = &report.unusable {
        return Err(GpuError::NoDevice(format!(
            "device {} ({}) {why}",
            report.index, report.name
        )));
    }
    Ok((*physical, report.clone()))
}

/// The best depth format the device can attach, D32_SFLOAT first.
fn pick_depth_format(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
) -> Result<vk::Format, GpuError> {
    [
        vk::Format::D32_SFLOAT,
        vk::Format::D32_SFLOAT_S8_UINT,
        vk::Format::X8_D24_UNORM_PACK32,
        vk::Format::D24_UNORM_S8_UINT,
        vk::Format::D16_UNORM,
    ]
    .into_iter()
    .find(|&f| {
        // SAFETY: a query on a device of this instance.
        let props = unsafe { instance.get_physical_device_format_properties(physical, f) };
        props
            .optimal_tiling_features
            .contains(vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT)
    })
    .ok_or_else(|| GpuError::Unsupported("the device offers no depth attachment format".into()))
}

impl Context {
    /// Opens the loader, creates the instance (with validation if asked),
    /// picks a device and creates it with one graphics queue.
    ///
    /// Where the device is sure to be lavapipe (asked for by name, or the
    /// default on a machine with no GPU: src/gpu/driver_files.rs), the
    /// loader is handed lavapipe alone instead of searching every
    /// installed driver; if that fails in any way, the loader's own search
    /// is used, so the shortcut can only make a render faster.
    pub fn new(options: &ContextOptions) -> Result<Self, GpuError> {
        let start = Instant::now();
        // Held until the device exists: every loader call below changes or
        // walks the loader's process-wide lists (see LOADER_LIFECYCLE).
        let _lifecycle = loader_lifecycle();
        let shared = Instance::new(options, true)?;
        let found =
            enumerate(&shared.handle).and_then(|devices| choose(&devices, options.device.as_ref()));
        let (shared, (physical, report)) = match found {
            Ok(chosen) => (shared, chosen),
            Err(_) if shared.direct => {
                drop(shared);
                let shared = Instance::new(options, false)?;
                let devices = enumerate(&shared.handle)?;
                let chosen = choose(&devices, options.device.as_ref())?;
                (shared, chosen)
            }
            Err(e) => return Err(e),
        };
        let instance_time = start.elapsed();
        Context::open(
            Arc::new(shared),
            physical,
            report.name,
            options.staging_uploads,
            instance_time,
        )
    }

    /// A second device on the same physical device and instance, with its
    /// own queue: on lavapipe each device runs its commands on a thread of
    /// its own, so two can draw at once (src/gpu/sort_last.rs). Costs no
    /// instance creation.
    pub fn helper(&self) -> Result<Context, GpuError> {
        Context::open(
            Arc::clone(&self.shared),
            self.physical,
            self.device_name.clone(),
            self.staging_uploads,
            Duration::ZERO,
        )
    }

    /// Creates the device on `physical` (a usable 1.3 device of `shared`).
    fn open(
        shared: Arc<Instance>,
        physical: vk::PhysicalDevice,
        device_name: String,
        staging_uploads: bool,
        instance_time: Duration,
    ) -> Result<Self, GpuError> {
        let start = Instant::now();
        // Also for a helper device, made outside Context::new.
        let _lifecycle = loader_lifecycle();
        let instance = shared.handle.clone();
        let queue_family = graphics_queue_family(&instance, physical)
            .ok_or_else(|| GpuError::NoDevice(format!("{device_name} has no graphics queue")))?;
        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true);
        // SAFETY: a plain query on a device of `instance`.
        let available = unsafe { instance.get_physical_device_features(physical) };
        // The overlays draw the mesh again as lines and points; the shading
        // itself needs none of these, so a device without them still renders.
        let features = vk::PhysicalDeviceFeatures::default()
            .fill_mode_non_solid(available.fill_mode_non_solid == vk::TRUE)
            .wide_lines(available.wide_lines == vk::TRUE)
            .large_points(available.large_points == vk::TRUE);
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_features(&features)
            .push_next(&mut features13);
        // SAFETY: `physical` is a 1.3 device of `instance` (checked by
        // choose); the features enabled are core in 1.3 or were reported
        // available just above.
        let device =
            unsafe { instance.create_device(physical, &info, None) }.call("vkCreateDevice")?;
        // SAFETY: family and index 0 were requested at device creation.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        // SAFETY: plain queries on the chosen device.
        let (props, memory) = unsafe {
            (
                instance.get_physical_device_properties(physical),
                instance.get_physical_device_memory_properties(physical),
            )
        };
        // SAFETY: as above.
        let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
        let timestamp_valid_bits = families
            .get(queue_family as usize)
            .map_or(0, |f| f.timestamp_valid_bits);
        let depth_format = match pick_depth_format(&instance, physical) {
            Ok(f) => f,
            Err(e) => {
                // SAFETY: the device was just created and nothing uses it.
                unsafe { device.destroy_device(None) };
                return Err(e);
            }
        };
        Ok(Context {
            instance,
            physical,
            limits: props.limits,
            properties: props,
            memory,
            timestamp_valid_bits,
            staging_uploads,
            device,
            queue,
            queue_family,
            depth_format,
            features,
            device_name,
            instance_time,
            device_time: start.elapsed(),
            direct_driver: shared.direct,
            shared,
        })
    }

    /// What the device can do with `format` in optimally tiled images.
    pub(crate) fn optimal_features(&self, format: vk::Format) -> vk::FormatFeatureFlags {
        // SAFETY: a query on the device this context was made from.
        unsafe {
            self.instance
                .get_physical_device_format_properties(self.physical, format)
        }
        .optimal_tiling_features
    }

    /// The name of the device in use.
    pub fn device_name(&self) -> &str {
        &self.device_name
    }

    /// Size of the largest device-local memory heap, in bytes.
    pub fn largest_device_local_heap(&self) -> u64 {
        self.memory
            .memory_heaps_as_slice()
            .iter()
            .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|h| h.size)
            .max()
            .unwrap_or(0)
    }

    /// The validation message counts (all zero without validation). Keep the
    /// `Arc` past the context's drop to see messages sent at destruction,
    /// such as leak reports.
    pub fn validation_counts(&self) -> Arc<ValidationCounts> {
        Arc::clone(&self.shared.validation)
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: the Context owns the device and destroys it once. Renderer
        // (which owns every object made from the device) is dropped before
        // its Context, and waiting for idle means no queue work still uses
        // them. The instance is destroyed after this, when the last Arc to
        // it (this one, or a helper's) drops.
        unsafe {
            let _ = self.device.device_wait_idle();
            let _lifecycle = loader_lifecycle();
            self.device.destroy_device(None);
        }
    }
}
