//! `shadelab info`: what Vulkan offers on this machine.

use super::exit::outln;
use std::process::ExitCode;

use anyhow::Result;

use super::DeviceArgs;
use shadelab::gpu;

fn mib(bytes: u64) -> String {
    format!("{} MiB", bytes / (1024 * 1024))
}

pub fn run(args: &DeviceArgs) -> Result<ExitCode> {
    let report = gpu::system_report()?;
    outln!("Vulkan instance version {}", report.instance_version);
    outln!(
        "validation layer: {}",
        if report.validation_layer {
            "installed"
        } else {
            "not installed (Debian: vulkan-validationlayers)"
        }
    );
    for d in &report.devices {
        outln!();
        outln!("device {}: {} ({})", d.index, d.name, d.kind);
        outln!("  Vulkan {}, driver {}", d.api_version, d.driver);
        if let Some(why) = &d.unusable {
            outln!("  not usable by shadelab: {why}");
        }
        outln!("  max image side           {}", d.max_image_dimension_2d);
        let counts: Vec<String> = d.sample_counts.iter().map(u32::to_string).collect();
        outln!("  sample counts            {}", counts.join(", "));
        outln!("  max uniform buffer range {}", d.max_uniform_buffer_range);
        outln!("  timestamp period         {} ns", d.timestamp_period_ns);
        for (i, (size, local)) in d.heaps.iter().enumerate() {
            outln!(
                "  memory heap {i}            {}{}",
                mib(*size),
                if *local { ", device-local" } else { "" }
            );
        }
        for (i, flags) in d.memory_types.iter().enumerate() {
            outln!("  memory type {i}            {flags}");
        }
    }
    if report.devices.is_empty() {
        outln!("no Vulkan devices (install mesa-vulkan-drivers for lavapipe)");
    }
    // Show which device a render would pick, opening it (and validating, if asked).
    let context = gpu::Context::new(&args.options())?;
    outln!();
    outln!("shadelab renders on: {}", context.device_name());
    let counts = context.validation_counts();
    drop(context);
    Ok(super::validation_status(&counts))
}
