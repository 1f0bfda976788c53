//! The host memory a run will need, estimated from its sizes before any
//! work: a run that cannot fit is refused at once, not after minutes of
//! rendering and gigabytes of swap (docs/files.md, "Limits").

use anyhow::{bail, Result};

/// Lowers the memory a run may plan for below what the system reports
/// (bytes, or with K, M, G: `4G`). `/proc/meminfo` shows the host's memory
/// inside a container whose own limit is lower, and a test needs a ceiling
/// that does not depend on the machine it runs on.
pub const MAX_MEMORY_VAR: &str = "SHADELAB_MAX_MEMORY";

/// The memory the system can give without swapping (`MemAvailable` of
/// `/proc/meminfo`), in bytes; `None` where it cannot be read.
fn system_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// The memory a run may plan for, and whether [`MAX_MEMORY_VAR`] set it:
/// the smaller of the system's and the variable's; `None` where neither is
/// known. A variable that is not a size is an error, not ignored.
fn available() -> Result<Option<(u64, bool)>> {
    let system = system_available();
    let Some(value) = std::env::var_os(MAX_MEMORY_VAR) else {
        return Ok(system.map(|m| (m, false)));
    };
    let text = value.to_string_lossy();
    let cap = shadelab::input::parse_size(&text)
        .map_err(|e| anyhow::anyhow!("{MAX_MEMORY_VAR}={text}: {e}"))?;
    Ok(Some(match system {
        Some(m) if m < cap => (m, false),
        _ => (cap, true),
    }))
}

/// Bytes per pixel a comparison holds at its peak: each contender's render
/// and its shown copy and composite panel (12 bytes), and per pair its mask
/// and maps (8 bytes), with FLIP's working images (16 more). Calibrated on
/// `compare -s 8192 --models all --html --highlight`, which peaked at 7.8 GB
/// (116 bytes per pixel) before FLIP was skipped at that size.
pub fn compare_bytes(pixels: u64, contenders: u64, pairs: u64, flip: bool) -> u64 {
    let per_pair = if flip { 24 } else { 8 };
    pixels.saturating_mul(12 * contenders + per_pair * pairs)
}

/// Bytes per pixel a sweep holds: the analytic sphere's colours (f32 RGB
/// and coverage, 16 bytes) and its 8-bit copy, the render being measured
/// and the one being read back, and the error's working copy.
pub fn sweep_bytes(pixels: u64) -> u64 {
    pixels.saturating_mul(40)
}

/// Refuses a run whose estimate exceeds the memory available, naming what
/// needs it.
pub fn check(needed: u64, what: &str) -> Result<()> {
    let Some((available, capped)) = available()? else {
        return Ok(());
    };
    if needed > available {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        bail!(
            "{what} needs about {:.1} GiB of memory; {:.1} GiB are available{}: use a smaller --size",
            gib(needed),
            gib(available),
            if capped {
                format!(" ({MAX_MEMORY_VAR})")
            } else {
                String::new()
            }
        );
    }
    Ok(())
}
