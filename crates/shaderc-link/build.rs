//! Debian's `libshaderc_combined.a` (package `libshaderc-dev`) is not really
//! "combined": it leaves glslang and SPIRV-Tools symbols undefined, and the
//! shared `libshaderc.so` has the same hole. The `shaderc` crate's
//! `prefer-static-linking` feature links the archive; this build script adds
//! the static archives that fill the hole, from `glslang-dev` and
//! `spirv-tools`. Linking them takes seconds, where shaderc's
//! `build-from-source` compiles glslang from C++ for over ten minutes on a
//! two-core machine.
//!
//! Which glslang archives exist depends on the release: up to glslang 13
//! (Debian 12) the front end is split over `libHLSL.a`, `libOGLCompiler.a`,
//! `libOSDependent.a`, `libMachineIndependent.a` and `libGenericCodeGen.a`;
//! glslang 14 and later (Ubuntu 24.04, Debian 13) folded them into
//! `libglslang.a` and install them no more. So the required archives are
//! named and the split ones are linked only where they are installed.
//!
//! The library order matters to a static linker: users of a symbol come
//! before its definition, so glslang's front end precedes its code
//! generators, and SPIRV-Tools-opt precedes SPIRV-Tools.

use std::env;
use std::path::{Path, PathBuf};

/// Every archive that may be needed, in link order, and whether every
/// glslang release installs it.
const LIBRARIES: &[(&str, Required)] = &[
    ("glslang", Required::Always),
    ("glslang-default-resource-limits", Required::Always),
    ("HLSL", Required::UpToGlslang13),
    ("OGLCompiler", Required::UpToGlslang13),
    ("SPIRV", Required::UpToGlslang13),
    ("MachineIndependent", Required::UpToGlslang13),
    ("OSDependent", Required::UpToGlslang13),
    ("GenericCodeGen", Required::UpToGlslang13),
    ("SPIRV-Tools-opt", Required::Always),
    ("SPIRV-Tools", Required::Always),
];

#[derive(Clone, Copy, PartialEq)]
enum Required {
    /// Installed by every glslang or SPIRV-Tools release.
    Always,
    /// Split out of `libglslang.a` only before glslang 14.
    UpToGlslang13,
}

fn main() {
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    let dir = library_dir();
    println!("cargo:rustc-link-search=native={}", dir.display());
    for &(lib, required) in LIBRARIES {
        let present = dir.join(format!("lib{lib}.a")).exists();
        if !present && required == Required::Always {
            panic!(
                "lib{lib}.a not found in {}: install Debian's or Ubuntu's glslang-dev and \
                 spirv-tools (see docs/architecture.md, 'How shaders are built'), or set SHADERC_LIB_DIR",
                dir.display()
            );
        }
        if present {
            println!(
                "cargo:rerun-if-changed={}",
                dir.join(format!("lib{lib}.a")).display()
            );
            println!("cargo:rustc-link-lib=static={lib}");
        }
    }
    println!("cargo:rustc-link-lib=dylib=stdc++");
}

/// Where the static archives live: `SHADERC_LIB_DIR` if set, else Debian's
/// multiarch library folder for the target.
fn library_dir() -> PathBuf {
    if let Ok(dir) = env::var("SHADERC_LIB_DIR") {
        return PathBuf::from(dir);
    }
    let arch = env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_else(|_| "x86_64".into());
    let arch = if arch == "x86" {
        "i386".to_string()
    } else {
        arch
    };
    let multiarch = PathBuf::from(format!("/usr/lib/{arch}-linux-gnu"));
    if multiarch.is_dir() {
        multiarch
    } else {
        Path::new("/usr/lib").to_path_buf()
    }
}
