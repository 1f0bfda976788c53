//! Instance, device choice and logical device.

use std::ffi::{c_char, CStr};
use std::fmt;
use std::str::FromStr;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use ash::vk;

use super::debug::{messenger_info, ValidationCounts};
use super::{GpuError, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";
/// Dynamic rendering and synchronization2 are core in 1.3; lavapipe has it.
const REQUIRED_API: u32 = vk::API_VERSION_1_3;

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

/// Takes [`LOADER_LIFECYCLE`]. A panic while it was held cannot leave the
/// `()` it guards in a bad state, so a poisoned lock is simply taken.
fn loader_lifecycle() -> MutexGuard<'static, ()> {
    LOADER_LIFECYCLE
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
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
    // Field order is irrelevant to destruction: Drop does it explicitly.
    pub(crate) instance: ash::Instance,
    /// The device chosen, for format queries.
    pub(crate) physical: vk::PhysicalDevice,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    validation: Arc<ValidationCounts>,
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
    // Keeps the loader library loaded for as long as the function pointers
    // above are used; dropped last.
    _entry: ash::Entry,
}

fn load_entry() -> Result<ash::Entry, GpuError> {
    // SAFETY: loading libvulkan runs its initialisers; the Khronos loader is
    // designed to be loaded this way, and the Entry is kept alive for as
    // long as any function pointer taken from it (Context::_entry).
    unsafe { ash::Entry::load() }.map_err(|e| GpuError::Loader(e.to_string()))
}

fn version_string(v: u32) -> String {
    format!(
        "{}.{}.{}",
        vk::api_version_major(v),
        vk::api_version_minor(v),
        vk::api_version_patch(v)
    )
}

fn layer_available(entry: &ash::Entry) -> Result<bool, GpuError> {
    // SAFETY: a plain query with no inputs.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }
        .call("vkEnumerateInstanceLayerProperties")?;
    Ok(layers
        .iter()
        .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER)))
}

/// Creates an instance, with the validation layer and a messenger chained
/// in (so instance creation itself is validated) when `counts` is given.
fn create_instance(
    entry: &ash::Entry,
    counts: Option<&ValidationCounts>,
    synchronization: bool,
) -> Result<ash::Instance, GpuError> {
    let app = vk::ApplicationInfo::default()
        .application_name(c"shadelab")
        .engine_name(c"shadelab")
        .api_version(REQUIRED_API);
    let layers: Vec<*const c_char> = if counts.is_some() {
        vec![VALIDATION_LAYER.as_ptr()]
    } else {
        vec![]
    };
    let synchronization = synchronization && counts.is_some();
    let mut extensions: Vec<*const c_char> = Vec::new();
    if counts.is_some() {
        extensions.push(ash::ext::debug_utils::NAME.as_ptr());
    }
    if synchronization {
        // Provided by the validation layer itself.
        extensions.push(ash::ext::validation_features::NAME.as_ptr());
    }
    let enabled = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled);
    let mut messenger = counts.map(messenger_info);
    let mut info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layers)
        .enabled_extension_names(&extensions);
    if let Some(messenger) = messenger.as_mut() {
        info = info.push_next(messenger);
    }
    if synchronization {
        info = info.push_next(&mut features);
    }
    // SAFETY: every pointer in `info` refers to locals that outlive the call.
    unsafe { entry.create_instance(&info, None) }.call("vkCreateInstance")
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
    let entry = load_entry()?;
    let _lifecycle = loader_lifecycle();
    // SAFETY: a plain query.
    let version = unsafe { entry.try_enumerate_instance_version() }
        .call("vkEnumerateInstanceVersion")?
        .unwrap_or(vk::API_VERSION_1_0);
    let validation_layer = layer_available(&entry)?;
    let instance = create_instance(&entry, None, false)?;
    let devices = enumerate(&instance);
    // SAFETY: nothing was created from this instance except physical-device
    // handles, which need no destruction.
    unsafe { instance.destroy_instance(None) };
    Ok(SystemReport {
        instance_version: version_string(version),
        validation_layer,
        devices: devices?.into_iter().map(|(_, d)| d).collect(),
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
    pub fn new(options: &ContextOptions) -> Result<Self, GpuError> {
        let start = Instant::now();
        let entry = load_entry()?;
        // Held until the device exists: every loader call below changes or
        // walks the loader's process-wide lists (see LOADER_LIFECYCLE).
        let _lifecycle = loader_lifecycle();
        let validation_on = options.validation || options.synchronization_validation;
        if validation_on && !layer_available(&entry)? {
            return Err(GpuError::ValidationLayerMissing);
        }
        let validation = Arc::new(ValidationCounts::default());
        let instance = create_instance(
            &entry,
            validation_on.then_some(&*validation),
            options.synchronization_validation,
        )?;
        // From here on, a failure must destroy what exists: the guard below
        // is disarmed once the Context owns everything.
        let mut partial = Partial {
            instance: Some(&instance),
            debug: None,
        };
        if validation_on {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let info = messenger_info(&validation);
            // SAFETY: `info` points at `validation`, which the Context keeps
            // alive (Arc) until after the messenger is destroyed.
            let messenger = unsafe { loader.create_debug_utils_messenger(&info, None) }
                .call("vkCreateDebugUtilsMessengerEXT")?;
            partial.debug = Some((loader, messenger));
        }
        let instance_time = start.elapsed();

        let start = Instant::now();
        let devices = enumerate(&instance)?;
        let (physical, report) = choose(&devices, options.device.as_ref())?;
        let queue_family = graphics_queue_family(&instance, physical)
            .ok_or_else(|| GpuError::NoDevice(format!("{} has no graphics queue", report.name)))?;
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
        let debug = partial.debug.take();
        partial.instance = None;
        drop(partial);
        Ok(Context {
            instance,
            physical,
            debug,
            validation,
            limits: props.limits,
            properties: props,
            memory,
            timestamp_valid_bits,
            staging_uploads: options.staging_uploads,
            device,
            queue,
            queue_family,
            depth_format,
            features,
            device_name: report.name,
            instance_time,
            device_time: start.elapsed(),
            _entry: entry,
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
        Arc::clone(&self.validation)
    }
}

/// Destroys a half-built instance (and messenger) when `Context::new` fails
/// after creating it.
struct Partial<'a> {
    instance: Option<&'a ash::Instance>,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
}

impl Drop for Partial<'_> {
    fn drop(&mut self) {
        let Some(instance) = self.instance else {
            return;
        };
        // SAFETY: only reached on an error path of Context::new, where no
        // device exists yet; the messenger and then the instance are
        // destroyed once, children first.
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            instance.destroy_instance(None);
        }
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: waiting is a plain call on the device the Context owns.
        let _ = unsafe { self.device.device_wait_idle() };
        let _lifecycle = loader_lifecycle();
        // SAFETY: the Context owns the device, messenger and instance and
        // destroys each once, children first. Renderer (which owns every
        // object made from the device) is dropped before its Context, and
        // waiting for idle above means no queue work still uses them.
        unsafe {
            self.device.destroy_device(None);
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}
