//! The SPIR-V that build.rs compiled from `shaders/`, embedded as bytes.
//! Public so that tests can reflect on it (see tests/uniform_layout.rs).

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
