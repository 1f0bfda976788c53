//! `shadelab info`: what Vulkan offers on this machine.

use std::process::ExitCode;

use anyhow::Result;

use super::DeviceArgs;
use shadelab::gpu;

fn mib(bytes: u64) -> String {
    format!("{} MiB", bytes / (1024 * 1024))
}

pub fn run(args: &DeviceArgs) -> Result<ExitCode> {
    let report = gpu::system_report()?;
    println!("Vulkan instance version {}", report.instance_version);
    println!(
        "validation layer: {}",
        if report.validation_layer {
            "installed"
        } else {
            "not installed (Debian: vulkan-validationlayers)"
        }
    );
    for d in &report.devices {
        println!();
        println!("device {}: {} ({})", d.index, d.name, d.kind);
        println!("  Vulkan {}, driver {}", d.api_version, d.driver);
        if let Some(why) = &d.unusable {
            println!("  not usable by shadelab: {why}");
        }
        println!("  max image side           {}", d.max_image_dimension_2d);
        let counts: Vec<String> = d.sample_counts.iter().map(u32::to_string).collect();
        println!("  sample counts            {}", counts.join(", "));
        println!("  max uniform buffer range {}", d.max_uniform_buffer_range);
        println!("  timestamp period         {} ns", d.timestamp_period_ns);
        for (i, (size, local)) in d.heaps.iter().enumerate() {
            println!(
                "  memory heap {i}            {}{}",
                mib(*size),
                if *local { ", device-local" } else { "" }
            );
        }
        for (i, flags) in d.memory_types.iter().enumerate() {
            println!("  memory type {i}            {flags}");
        }
    }
    if report.devices.is_empty() {
        println!("no Vulkan devices (install mesa-vulkan-drivers for lavapipe)");
    }
    // Show which device a render would pick, opening it (and validating, if asked).
    let context = gpu::Context::new(&args.options())?;
    println!();
    println!("shadelab renders on: {}", context.device_name());
    let counts = context.validation_counts();
    drop(context);
    Ok(super::validation_status(&counts))
}
