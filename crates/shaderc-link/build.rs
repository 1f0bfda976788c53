//! Debian's `libshaderc_combined.a` (package `libshaderc-dev`) is not really
//! "combined": it leaves glslang and SPIRV-Tools symbols undefined, and the
//! shared `libshaderc.so` has the same hole. The `shaderc` crate's
//! `prefer-static-linking` feature links the archive; this build script adds
//! the static archives that fill the hole, from `glslang-dev` and
//! `spirv-tools`. Linking them takes seconds, where shaderc's
//! `build-from-source` compiles glslang from C++ for over ten minutes on a
//! two-core machine.
//!
//! The library order matters to a static linker: users of a symbol come
//! before its definition, so glslang's front end precedes its code
//! generators, and SPIRV-Tools-opt precedes SPIRV-Tools.

use std::env;
use std::path::{Path, PathBuf};

const LIBRARIES: &[&str] = &[
    "glslang",
    "glslang-default-resource-limits",
    "HLSL",
    "OGLCompiler",
    "SPIRV",
    "MachineIndependent",
    "OSDependent",
    "GenericCodeGen",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
];

fn main() {
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    let dir = library_dir();
    println!("cargo:rustc-link-search=native={}", dir.display());
    for lib in LIBRARIES {
        if !dir.join(format!("lib{lib}.a")).exists() {
            panic!(
                "lib{lib}.a not found in {}: install Debian's glslang-dev and spirv-tools \
                 (see docs/architecture.md, 'How shaders are built'), or set SHADERC_LIB_DIR",
                dir.display()
            );
        }
        println!("cargo:rustc-link-lib=static={lib}");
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
