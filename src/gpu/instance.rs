//! The Vulkan instance: the loader, the validation layer and its
//! messenger, or, on the CPU device, lavapipe opened directly with no
//! loader in between (src/gpu/driver_files.rs). One [`Instance`] may serve several
//! devices (a sort-last render draws on two, src/gpu/sort_last.rs), so it
//! is shared through an `Arc` and destroyed when its last device is gone.

use std::ffi::{c_char, CStr};
use std::sync::Arc;

use ash::vk;

use super::debug::{messenger_info, ValidationCounts};
use super::{driver_files, ContextOptions, GpuError, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";
/// Dynamic rendering and synchronization2 are core in 1.3; lavapipe has it.
pub(crate) const REQUIRED_API: u32 = vk::API_VERSION_1_3;

/// An instance and what must outlive it: destroyed once, in `Drop`, after
/// every device made from it (each [`Context`](super::Context) holds an `Arc`).
pub(crate) struct Instance {
    pub handle: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    pub validation: Arc<ValidationCounts>,
    /// Whether lavapipe was opened directly, without the loader.
    pub direct: bool,
    // Dropped after Drop::drop has destroyed the instance: the entry
    // points, then the driver library they point into when it was opened
    // here (the loader's Entry holds its own library).
    entry: ash::Entry,
    _driver: Option<libloading::Library>,
}

fn load_entry() -> Result<ash::Entry, GpuError> {
    // SAFETY: loading libvulkan runs its initialisers; the Khronos loader is
    // designed to be loaded this way, and the Entry is kept alive for as
    // long as any function pointer taken from it (Instance::entry).
    unsafe { ash::Entry::load() }.map_err(|e| GpuError::Loader(e.to_string()))
}

pub(crate) fn layer_available(entry: &ash::Entry) -> Result<bool, GpuError> {
    // SAFETY: a plain query with no inputs.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }
        .call("vkEnumerateInstanceLayerProperties")?;
    Ok(layers
        .iter()
        .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER)))
}

/// Lavapipe's library and an entry whose functions are lavapipe's own
/// (its `vk_icdGetInstanceProcAddr`, the loader-driver interface's one
/// exported function), when the render may use lavapipe alone and the
/// library loads.
fn lavapipe_entry(options: &ContextOptions) -> Option<(libloading::Library, ash::Entry)> {
    let var = |name: &str| std::env::var(name).ok();
    if !driver_files::wants_lavapipe_alone(options.device.as_ref(), var, |p| p.exists()) {
        return None;
    }
    let path = driver_files::lavapipe_library(var)?;
    // SAFETY: this is the library the loader itself would open for this
    // manifest, in the same way (its initialisers run; Mesa's drivers are
    // built to be loaded by dlopen). It is kept loaded until after the
    // instance using it is destroyed (Instance::_driver).
    let library = unsafe { libloading::Library::new(&path) }.ok()?;
    // SAFETY: the loader-driver interface defines these symbols with these
    // signatures (Vulkan-Loader's LoaderDriverInterface.md).
    let (get, negotiate) = unsafe {
        let get = *library
            .get::<vk::PFN_vkGetInstanceProcAddr>(b"vk_icdGetInstanceProcAddr\0")
            .ok()?;
        let negotiate = library
            .get::<unsafe extern "system" fn(*mut u32) -> vk::Result>(
                b"vk_icdNegotiateLoaderICDInterfaceVersion\0",
            )
            .ok()
            .map(|f| *f);
        (get, negotiate)
    };
    if let Some(negotiate) = negotiate {
        // The interface a loader without surfaces would ask for; the
        // driver answers with what it supports, and only its window-system
        // code reads the result. SAFETY: a plain call with a live pointer.
        let mut version = 5u32;
        if unsafe { negotiate(&mut version) } != vk::Result::SUCCESS {
            return None;
        }
    }
    // SAFETY: `get` is the driver's vkGetInstanceProcAddr, and the library
    // it lives in outlives the Entry (Instance field order).
    let entry = unsafe {
        ash::Entry::from_static_fn(ash::StaticFn {
            get_instance_proc_addr: get,
        })
    };
    Some((library, entry))
}

/// Creates an instance, with the validation layer and a messenger chained
/// in (so instance creation itself is validated) when `counts` is given,
fn create(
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

impl Instance {
    /// Creates the instance for `options`: through the loader, validated
    /// if asked; or, where `lavapipe_alone` and the render is sure to get
    /// lavapipe (driver_files::wants_lavapipe_alone) and no layer is
    /// wanted, on lavapipe's own entry points with no loader at all
    /// (`direct` then says so). The Vulkan loader on Debian 12 (1.3.239)
    /// does not implement `VK_LUNARG_direct_driver_loading`, which would
    /// keep the loader and skip only its driver search.
    pub fn new(options: &ContextOptions, lavapipe_alone: bool) -> Result<Instance, GpuError> {
        let _lifecycle = super::context::loader_lifecycle();
        let validation_on = options.validation || options.synchronization_validation;
        let validation = Arc::new(ValidationCounts::default());
        if lavapipe_alone && !validation_on {
            if let Some((library, entry)) = lavapipe_entry(options) {
                // A driver that will not make an instance this way still
                // can through the loader, below.
                if let Ok(handle) = create(&entry, None, false) {
                    return Ok(Instance {
                        handle,
                        debug: None,
                        validation,
                        direct: true,
                        entry,
                        _driver: Some(library),
                    });
                }
            }
        }
        let entry = load_entry()?;
        if validation_on && !layer_available(&entry)? {
            return Err(GpuError::ValidationLayerMissing);
        }
        let counts = validation_on.then_some(&*validation);
        let handle = create(&entry, counts, options.synchronization_validation)?;
        let mut instance = Instance {
            handle,
            debug: None,
            validation,
            direct: false,
            entry,
            _driver: None,
        };
        if validation_on {
            let loader = ash::ext::debug_utils::Instance::new(&instance.entry, &instance.handle);
            let info = messenger_info(&instance.validation);
            // SAFETY: `info` points at the counts, which the instance keeps
            // alive (Arc) until after the messenger is destroyed. On error
            // `instance` drops and destroys the instance.
            let messenger = unsafe { loader.create_debug_utils_messenger(&info, None) }
                .call("vkCreateDebugUtilsMessengerEXT")?;
            instance.debug = Some((loader, messenger));
        }
        Ok(instance)
    }

    /// The loader, for queries that need no instance.
    pub fn entry(&self) -> &ash::Entry {
        &self.entry
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        let _lifecycle = super::context::loader_lifecycle();
        // SAFETY: every device made from this instance is gone (each
        // Context holds an Arc to it and destroys its device first); the
        // messenger and then the instance are destroyed once, children
        // first.
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.handle.destroy_instance(None);
        }
    }
}
