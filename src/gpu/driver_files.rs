//! Finding lavapipe's driver library, so that a render on the CPU device
//! can hand it to the Vulkan loader directly (`VK_LUNARG_direct_driver_loading`)
//! instead of letting the loader open every installed driver to see which
//! one has a device. On a machine without a GPU that search is most of the
//! instance's cost (docs/performance.md, "The first minute").
//!
//! The shortcut is taken only where it cannot change which device a render
//! gets: the user asked for lavapipe by name, or asked for the default
//! device on a machine with no GPU device node at all (no GPU driver can
//! then find hardware, so the default is the CPU device). A user who chose
//! the drivers through the loader's own variables keeps the loader's
//! choice, and `SHADELAB_DIRECT_DRIVER=0` turns the shortcut off.

use std::path::{Path, PathBuf};

use super::DeviceSelector;

/// Set to `0` (or `false`, `off`, `no`) to always let the Vulkan loader
/// find the drivers itself.
pub const DIRECT_DRIVER_ENV: &str = "SHADELAB_DIRECT_DRIVER";

/// The loader's variables that choose or add drivers, or add layers:
/// when one is set, the user has said which drivers or layers to use, and
/// the loader is left to honour it (without the loader no layer loads).
const LOADER_DRIVER_VARIABLES: [&str; 5] = [
    "VK_ICD_FILENAMES",
    "VK_DRIVER_FILES",
    "VK_ADD_DRIVER_FILES",
    "VK_INSTANCE_LAYERS",
    "VK_LOADER_LAYERS_ENABLE",
];

/// Device nodes through which a GPU driver reaches hardware: the kernel's
/// DRM nodes (Mesa's drivers, virtual GPUs), NVIDIA's own driver and WSL's.
const GPU_NODES: [&str; 3] = ["/dev/dri", "/dev/nvidiactl", "/dev/dxg"];

/// Whether a render with `selector` may skip the loader's driver search
/// and load lavapipe alone, given the environment (`var`) and whether a
/// path exists (`exists`); both are parameters so that tests can decide.
pub(crate) fn wants_lavapipe_alone(
    selector: Option<&DeviceSelector>,
    var: impl Fn(&str) -> Option<String>,
    exists: impl Fn(&Path) -> bool,
) -> bool {
    let off = var(DIRECT_DRIVER_ENV).is_some_and(|v| {
        matches!(
            v.trim().to_ascii_lowercase().as_str(),
            "0" | "false" | "off" | "no"
        )
    });
    if off
        || LOADER_DRIVER_VARIABLES
            .iter()
            .any(|name| var(name).is_some_and(|v| !v.is_empty()))
    {
        return false;
    }
    match selector {
        // Only lavapipe's device name contains "llvmpipe".
        Some(DeviceSelector::Name(name)) => name.to_ascii_lowercase().contains("llvmpipe"),
        // An index counts every driver's devices: only the loader knows it.
        Some(DeviceSelector::Index(_)) => false,
        None => !GPU_NODES.iter().any(|node| exists(Path::new(node))),
    }
}

/// The folders the loader reads driver manifests from on Linux, in its
/// order (its documentation, "Driver Discovery on Linux"): the
/// configuration folders, then the data folders.
fn manifest_folders(var: &impl Fn(&str) -> Option<String>) -> Vec<PathBuf> {
    let home = var("HOME").filter(|h| !h.is_empty());
    let list = |name: &str, default: &str| -> Vec<PathBuf> {
        var(name)
            .filter(|v| !v.is_empty())
            .unwrap_or_else(|| default.to_string())
            .split(':')
            .filter(|p| !p.is_empty())
            .map(PathBuf::from)
            .collect()
    };
    let mut folders = Vec::new();
    match var("XDG_CONFIG_HOME").filter(|v| !v.is_empty()) {
        Some(dir) => folders.push(PathBuf::from(dir)),
        None => folders.extend(home.iter().map(|h| Path::new(h).join(".config"))),
    }
    folders.extend(list("XDG_CONFIG_DIRS", "/etc/xdg"));
    folders.push(PathBuf::from("/etc"));
    match var("XDG_DATA_HOME").filter(|v| !v.is_empty()) {
        Some(dir) => folders.push(PathBuf::from(dir)),
        None => folders.extend(home.iter().map(|h| Path::new(h).join(".local/share"))),
    }
    folders.extend(list("XDG_DATA_DIRS", "/usr/local/share:/usr/share"));
    folders
        .into_iter()
        .map(|f| f.join("vulkan/icd.d"))
        .collect()
}

/// Lavapipe's driver library as its manifest names it: the first
/// `lvp_icd.<arch>.json` (or `lvp_icd.json`) in the loader's folders.
/// `None` when there is none or it cannot be read; the caller then leaves
/// the search to the loader.
pub(crate) fn lavapipe_library(var: impl Fn(&str) -> Option<String>) -> Option<PathBuf> {
    let names = [
        format!("lvp_icd.{}.json", std::env::consts::ARCH),
        "lvp_icd.json".to_string(),
    ];
    manifest_folders(&var).iter().find_map(|folder| {
        names.iter().find_map(|name| {
            let manifest = folder.join(name);
            // A manifest is a few hundred bytes; anything large is not one.
            let access = crate::input::FileAccess {
                max_bytes: 1 << 16,
                ..Default::default()
            };
            let text = crate::input::read_file(&manifest, &access).ok()?;
            library_in_manifest(&manifest, &text)
        })
    })
}

/// The `ICD.library_path` of a driver manifest, made absolute against the
/// manifest's folder when it is a relative path (a bare file name is left
/// for the dynamic linker to find, as the loader does).
fn library_in_manifest(manifest: &Path, text: &[u8]) -> Option<PathBuf> {
    let json: serde_json::Value = serde_json::from_slice(text).ok()?;
    let path = Path::new(json.get("ICD")?.get("library_path")?.as_str()?);
    if path.as_os_str().is_empty() {
        return None;
    }
    if path.is_relative() && path.components().count() > 1 {
        return Some(manifest.parent()?.join(path));
    }
    Some(path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let map: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |name| map.get(name).cloned()
    }

    #[test]
    fn lavapipe_alone_only_where_the_choice_cannot_change() {
        let no_gpu = |_: &Path| false;
        let gpu = |p: &Path| p == Path::new("/dev/dri");
        let llvmpipe = DeviceSelector::Name("LLVMpipe".into());
        assert!(wants_lavapipe_alone(None, env(&[]), no_gpu));
        assert!(!wants_lavapipe_alone(None, env(&[]), gpu));
        assert!(wants_lavapipe_alone(Some(&llvmpipe), env(&[]), gpu));
        let other = DeviceSelector::Name("radeon".into());
        assert!(!wants_lavapipe_alone(Some(&other), env(&[]), no_gpu));
        assert!(!wants_lavapipe_alone(
            Some(&DeviceSelector::Index(0)),
            env(&[]),
            no_gpu
        ));
        for variable in LOADER_DRIVER_VARIABLES {
            let set = env(&[(variable, "/x/icd.json")]);
            assert!(
                !wants_lavapipe_alone(Some(&llvmpipe), set, no_gpu),
                "{variable}"
            );
        }
        for off in ["0", "false", "OFF", "no"] {
            let set = env(&[(DIRECT_DRIVER_ENV, off)]);
            assert!(!wants_lavapipe_alone(None, set, no_gpu), "{off}");
        }
        let on = env(&[(DIRECT_DRIVER_ENV, "1"), ("VK_DRIVER_FILES", "")]);
        assert!(wants_lavapipe_alone(None, on, no_gpu));
    }

    #[test]
    fn manifest_library_paths() {
        let manifest = Path::new("/usr/share/vulkan/icd.d/lvp_icd.x86_64.json");
        let json = br#"{"ICD": {"api_version": "1.1.230", "library_path": "/usr/lib/libvulkan_lvp.so"}, "file_format_version": "1.0.0"}"#;
        assert_eq!(
            library_in_manifest(manifest, json),
            Some(PathBuf::from("/usr/lib/libvulkan_lvp.so"))
        );
        let relative = br#"{"ICD": {"library_path": "../../lib/libvulkan_lvp.so"}}"#;
        assert_eq!(
            library_in_manifest(manifest, relative),
            Some(PathBuf::from(
                "/usr/share/vulkan/icd.d/../../lib/libvulkan_lvp.so"
            ))
        );
        let bare = br#"{"ICD": {"library_path": "libvulkan_lvp.so"}}"#;
        assert_eq!(
            library_in_manifest(manifest, bare),
            Some(PathBuf::from("libvulkan_lvp.so"))
        );
        assert_eq!(library_in_manifest(manifest, b"{}"), None);
        assert_eq!(library_in_manifest(manifest, b"not json"), None);
        assert_eq!(
            library_in_manifest(manifest, br#"{"ICD": {"library_path": 3}}"#),
            None
        );
    }

    #[test]
    fn manifest_folders_follow_the_loader() {
        let folders = manifest_folders(&env(&[("HOME", "/home/u")]));
        let expected: Vec<PathBuf> = [
            "/home/u/.config",
            "/etc/xdg",
            "/etc",
            "/home/u/.local/share",
            "/usr/local/share",
            "/usr/share",
        ]
        .iter()
        .map(|f| Path::new(f).join("vulkan/icd.d"))
        .collect();
        assert_eq!(folders, expected);
        let custom = manifest_folders(&env(&[("XDG_DATA_DIRS", "/opt/a:/opt/b")]));
        assert!(custom.ends_with(&[
            PathBuf::from("/opt/a/vulkan/icd.d"),
            PathBuf::from("/opt/b/vulkan/icd.d")
        ]));
    }
}
