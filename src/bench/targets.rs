//! Whole-process targets: `shadelab render` run as a child process, timed
//! from outside, with the peak memory it reports about itself.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use super::stats::median;

/// The label of the row `render --timings` prints with the process's peak
/// resident memory, and [`parse_peak_memory`] reads back.
pub const PEAK_MEMORY_LABEL: &str = "peak memory";

/// The process's peak resident set size in bytes (`VmHWM` in
/// `/proc/self/status`); `None` where the system does not say (not Linux).
pub fn peak_memory_bytes() -> Option<u64> {
    let status = fs::read_to_string("/proc/self/status").ok()?;
    parse_vm_hwm(&status)
}

/// `VmHWM:    123456 kB` to bytes.
fn parse_vm_hwm(status: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let mut words = line["VmHWM:".len()..].split_whitespace();
    let kib: u64 = words.next()?.parse().ok()?;
    (words.next()? == "kB").then_some(kib * 1024)
}

/// The `--timings` row for a peak of `bytes`, in whole MiB (rounded up, so
/// a small process does not read 0), aligned with the other rows.
pub fn peak_memory_row(bytes: u64) -> String {
    format!(
        "  {PEAK_MEMORY_LABEL:<11} {:>9} MiB",
        bytes.div_ceil(1024 * 1024)
    )
}

/// The MiB of the [`peak_memory_row`] in a `render --timings` output.
pub fn parse_peak_memory(stdout: &str) -> Option<u64> {
    let line = stdout
        .lines()
        .find_map(|l| l.trim_start().strip_prefix(PEAK_MEMORY_LABEL))?;
    let mut words = line.split_whitespace();
    let mib = words.next()?.parse().ok()?;
    (words.next()? == "MiB").then_some(mib)
}

/// One whole-process measurement: `shadelab ARGS`.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// What it is, for the table.
    pub name: String,
    /// The arguments after the binary (the output file is added).
    pub args: Vec<String>,
    /// Environment variables set for it, e.g. one that turns an
    /// optimisation off to measure it against the same binary.
    pub env: Vec<(String, String)>,
}

/// The targets: the 1,000,000-triangle UV sphere at 1024x1024 under
/// gouraud and phong, and the default render with no scene arguments;
/// the sphere also over two devices (`SHADELAB_SORT_LAST=1`) and the
/// default render also with the Vulkan loader's driver search
/// (`SHADELAB_DIRECT_DRIVER=0`), so that one run compares each option
/// with the default, round by round.
pub fn default_targets() -> Vec<Target> {
    let sphere = |model: &str, env: &[(&str, &str)]| Target {
        name: format!(
            "1M triangles, 1024x1024, {model}{}",
            if env.is_empty() { "" } else { ", two devices" }
        ),
        env: owned(env),
        args: [
            "render",
            "--mesh",
            "uv-sphere:1000x501",
            "--size",
            "1024x1024",
            "--model",
            model,
        ]
        .map(String::from)
        .to_vec(),
    };
    let two_devices = [(crate::gpu::SORT_LAST_ENV, "1")];
    vec![
        sphere("gouraud", &[]),
        sphere("gouraud", &two_devices),
        sphere("phong", &[]),
        sphere("phong", &two_devices),
        Target {
            name: "default render".into(),
            args: vec!["render".into()],
            env: Vec::new(),
        },
        Target {
            name: "default render, loader's driver search".into(),
            args: vec!["render".into()],
            env: owned(&[(crate::gpu::DIRECT_DRIVER_ENV, "0")]),
        },
    ]
}

fn owned(env: &[(&str, &str)]) -> Vec<(String, String)> {
    env.iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// What running a target gave.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetResult {
    /// The target.
    pub target: Target,
    /// Wall time of each run, from spawn to exit.
    pub runs: Vec<Duration>,
    /// CPU time (user and system, all threads) of each run.
    pub cpu: Vec<Duration>,
    /// The largest peak memory the runs reported, in MiB (`None` where the
    /// system does not report it).
    pub peak_memory_mib: Option<u64>,
    /// Why the target failed, if it did (runs then holds those that
    /// finished before).
    pub failure: Option<String>,
}

impl TargetResult {
    /// The median wall time of the runs.
    pub fn median(&self) -> Option<Duration> {
        let runs: Vec<Option<Duration>> = self.runs.iter().copied().map(Some).collect();
        median(&runs)
    }

    /// The median CPU time of the runs.
    pub fn median_cpu(&self) -> Option<Duration> {
        let runs: Vec<Option<Duration>> = self.cpu.iter().copied().map(Some).collect();
        median(&runs)
    }
}

/// Object counts of the many-objects curve (`bench --objects`).
pub const OBJECT_COUNTS: [usize; 5] = [2_500, 5_000, 10_000, 20_000, 100_000];

/// Image size of the many-objects curve: small, so that the per-object
/// costs (loading, preparing, recording, drawing) are what is measured.
pub const OBJECTS_IMAGE_SIZE: &str = "32x32";

/// A scene file of `count` one-triangle objects in a square grid, each
/// with its own place and diffuse colour, all the same built-in mesh: the
/// shape of a generated scene (a grid of spheres, a city of cubes).
pub fn objects_scene(count: usize) -> String {
    let side = (count as f64).sqrt().ceil().max(1.0) as usize;
    let step = 30.0 / side as f64;
    let mut text = String::with_capacity(count * 128 + 32);
    text.push_str("[camera]\neye = [0, 0, 40]\n\n");
    for i in 0..count {
        let (x, y) = (
            (i % side) as f64 * step - 15.0,
            (i / side) as f64 * step - 15.0,
        );
        text.push_str(&format!(
            "[[object]]\nmesh = \"triangle\"\ntranslate = [{x:.4}, {y:.4}, 0]\nscale = {step:.4}\n\
             [object.material]\ndiffuse = [0.{}, 0.5, 0.5]\n\n",
            i % 10
        ));
    }
    text
}

/// A `.gltf` of the same grid as [`objects_scene`]: one one-triangle mesh
/// placed by `count` nodes, each with its own translation and scale, the
/// buffer embedded. The shape of an exported scene of many instances.
pub fn objects_gltf(count: usize) -> String {
    use base64::Engine as _;
    let side = (count as f64).sqrt().ceil().max(1.0) as usize;
    let step = 30.0 / side as f64;
    let mut bytes = Vec::with_capacity(80);
    let positions = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let normals = [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    for v in positions.iter().chain(&normals) {
        bytes.extend(v.to_le_bytes());
    }
    for i in [0u16, 1, 2] {
        bytes.extend(i.to_le_bytes());
    }
    let data = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let mut nodes = String::with_capacity(count * 72);
    for i in 0..count {
        let (x, y) = (
            (i % side) as f64 * step - 15.0,
            (i / side) as f64 * step - 15.0,
        );
        if i > 0 {
            nodes.push(',');
        }
        nodes.push_str(&format!(
            "{{\"mesh\":0,\"translation\":[{x:.4},{y:.4},0],\"scale\":[{step:.4},{step:.4},{step:.4}]}}"
        ));
    }
    let roots = (0..count)
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(",");
    format!(
        "{{\"asset\":{{\"version\":\"2.0\"}},\"scene\":0,\"scenes\":[{{\"nodes\":[{roots}]}}],\
         \"nodes\":[{nodes}],\
         \"meshes\":[{{\"primitives\":[{{\"attributes\":{{\"POSITION\":0,\"NORMAL\":1}},\"indices\":2}}]}}],\
         \"buffers\":[{{\"byteLength\":{len},\"uri\":\"data:application/octet-stream;base64,{data}\"}}],\
         \"bufferViews\":[{{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36}},\
         {{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36}},{{\"buffer\":0,\"byteOffset\":72,\"byteLength\":6}}],\
         \"accessors\":[{{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}},\
         {{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}},\
         {{\"bufferView\":2,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}}]}}",
        len = bytes.len(),
    )
}

/// Runs the many-objects curve: for each count a scene file of
/// [`objects_scene`] and a glTF file of [`objects_gltf`], written to a
/// temporary folder, each rendered as `exe render FILE --size 32x32` (see
/// [`run_targets`]).
pub fn run_object_targets(
    exe: &Path,
    counts: &[usize],
    runs: u32,
    extra: &[String],
    progress: impl FnMut(&Target),
) -> io::Result<Vec<TargetResult>> {
    let folder = TemporaryFolder::new("objects")?;
    // Scene files first, then the same counts as glTF files: the file
    // name (with {} for the count), its text, and what the row calls it.
    type Kind = (&'static str, fn(usize) -> String, &'static str);
    let kinds: [Kind; 2] = [
        ("objects-{}.toml", objects_scene, "objects"),
        ("nodes-{}.gltf", objects_gltf, "glTF nodes"),
    ];
    let mut targets = Vec::with_capacity(2 * counts.len());
    for (file, text, what) in kinds {
        for &count in counts {
            let path = folder.0.join(file.replace("{}", &count.to_string()));
            crate::output::write_bytes(&path, text(count).as_bytes())
                .map_err(|e| io::Error::other(e.to_string()))?;
            targets.push(Target {
                name: format!("{count} {what}, {OBJECTS_IMAGE_SIZE}"),
                args: vec![
                    "render".into(),
                    path.display().to_string(),
                    "--size".into(),
                    OBJECTS_IMAGE_SIZE.into(),
                ],
                env: Vec::new(),
            });
        }
    }
    run_targets(exe, &targets, runs, extra, progress)
}

/// A folder removed (with its contents) when dropped.
struct TemporaryFolder(PathBuf);

impl TemporaryFolder {
    fn new(what: &str) -> io::Result<Self> {
        let path =
            std::env::temp_dir().join(format!("shadelab-bench-{what}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&path);
        fs::create_dir_all(&path)?;
        // Removed on Ctrl-C too, not only when dropped.
        crate::output::register_temporary_folder(&path);
        Ok(TemporaryFolder(path))
    }
}

impl Drop for TemporaryFolder {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
        crate::output::forget_temporary_folder(&self.0);
    }
}

/// Runs each target `runs` times as `exe ARGS EXTRA --timings -o TMP/N.png`
/// (EXTRA: device choice and the like), writing the images into a
/// temporary folder that is removed afterwards. The runs go in rounds,
/// every target once per round, so that a change in the machine's load
/// falls on all of them alike. `progress` hears each target's name before
/// its first run. Fails only when the folder cannot be made; a target that
/// fails is recorded in its result and not run again.
pub fn run_targets(
    exe: &Path,
    targets: &[Target],
    runs: u32,
    extra: &[String],
    mut progress: impl FnMut(&Target),
) -> io::Result<Vec<TargetResult>> {
    let folder = TemporaryFolder::new("images")?;
    let mut results: Vec<TargetResult> = targets
        .iter()
        .map(|target| TargetResult {
            target: target.clone(),
            runs: Vec::new(),
            cpu: Vec::new(),
            peak_memory_mib: None,
            failure: None,
        })
        .collect();
    for round in 0..runs {
        for (i, result) in results.iter_mut().enumerate() {
            if round == 0 {
                progress(&result.target);
            }
            if result.failure.is_some() {
                continue;
            }
            let output = folder.0.join(format!("target-{i}.png"));
            match run_once(exe, &result.target, extra, &output) {
                Ok((wall, cpu, peak)) => {
                    result.runs.push(wall);
                    result.cpu.extend(cpu);
                    result.peak_memory_mib = result.peak_memory_mib.max(peak);
                }
                Err(why) => result.failure = Some(why),
            }
        }
    }
    Ok(results)
}

/// CPU time (user and system) of the waited-for children of this process
/// so far; `None` where the system does not say.
fn children_cpu() -> Option<Duration> {
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
    // SAFETY: getrusage writes a whole rusage into the pointer it is given,
    // which points at one; it is read only when the call succeeded.
    let usage = unsafe {
        if libc::getrusage(libc::RUSAGE_CHILDREN, usage.as_mut_ptr()) != 0 {
            return None;
        }
        usage.assume_init()
    };
    let time = |t: libc::timeval| {
        Duration::from_secs(t.tv_sec.max(0) as u64) + Duration::from_micros(t.tv_usec.max(0) as u64)
    };
    Some(time(usage.ru_utime) + time(usage.ru_stime))
}

/// One child process: its wall time, CPU time and reported peak memory,
/// or why it failed.
fn run_once(
    exe: &Path,
    target: &Target,
    extra: &[String],
    output: &Path,
) -> Result<(Duration, Option<Duration>, Option<u64>), String> {
    let cpu_before = children_cpu();
    let start = Instant::now();
    let out = Command::new(exe)
        .args(&target.args)
        .envs(target.env.iter().map(|(k, v)| (k, v)))
        .args(extra)
        .arg("--timings")
        .arg("--output")
        .arg(output)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    let wall = start.elapsed();
    // The child was waited for by output(), so its time is counted now.
    let cpu = children_cpu()
        .zip(cpu_before)
        .map(|(after, before)| after.saturating_sub(before));
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let last = stderr.lines().rev().find(|l| !l.trim().is_empty());
        return Err(format!(
            "exit status {}: {}",
            out.status
                .code()
                .map_or_else(|| "none (killed)".into(), |c| c.to_string()),
            last.unwrap_or("no message")
        ));
    }
    Ok((
        wall,
        cpu,
        parse_peak_memory(&String::from_utf8_lossy(&out.stdout)),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vm_hwm_is_read_in_kib() {
        let status = "Name:\tshadelab\nVmPeak:\t  9999 kB\nVmHWM:\t    2048 kB\nVmRSS:\t 1 kB\n";
        assert_eq!(parse_vm_hwm(status), Some(2048 * 1024));
        assert_eq!(parse_vm_hwm("VmHWM: lots\n"), None);
        assert_eq!(parse_vm_hwm("Name: x\n"), None);
    }

    #[test]
    fn the_peak_memory_row_parses_back() {
        let row = peak_memory_row(300 * 1024 * 1024 + 1);
        let stdout = format!("wrote x.png\n  total         12.00 ms\n{row}\n");
        assert_eq!(parse_peak_memory(&stdout), Some(301));
        assert_eq!(parse_peak_memory("  total 1 ms\n"), None);
    }

    #[test]
    fn this_process_has_a_peak_on_linux() {
        if cfg!(target_os = "linux") {
            assert!(peak_memory_bytes().is_some_and(|b| b > 0));
        }
    }

    #[test]
    fn the_objects_scene_has_the_objects_it_is_named_for() {
        for count in [1, 7, 100] {
            let text = objects_scene(count);
            let loaded = crate::loaders::file::parse(
                &text,
                Path::new("objects.toml"),
                None,
                &crate::loaders::file::FramingOptions::default(),
            )
            .unwrap();
            assert_eq!(loaded.scene.objects.len(), count);
            assert!(loaded
                .scene
                .objects
                .iter()
                .all(|o| o.mesh.triangle_count() == 1));
        }
    }

    #[test]
    fn the_objects_gltf_has_the_nodes_it_is_named_for_sharing_one_mesh() {
        let folder = TemporaryFolder::new("objects-gltf-test").unwrap();
        for count in [1, 7, 100] {
            let path = folder.0.join(format!("nodes-{count}.gltf"));
            fs::write(&path, objects_gltf(count)).unwrap();
            let model = crate::loaders::gltf::load(&path, &Default::default()).unwrap();
            assert_eq!(model.objects.len(), count);
            assert!(model
                .objects
                .iter()
                .all(|o| std::sync::Arc::ptr_eq(&o.mesh, &model.objects[0].mesh)
                    && o.mesh.triangle_count() == 1));
        }
    }

    #[test]
    fn the_medians_are_of_the_runs() {
        let result = TargetResult {
            target: default_targets().remove(4),
            runs: [3, 1, 2].map(Duration::from_millis).to_vec(),
            cpu: [5, 4, 6].map(Duration::from_millis).to_vec(),
            peak_memory_mib: None,
            failure: None,
        };
        assert_eq!(result.median(), Some(Duration::from_millis(2)));
        assert_eq!(result.median_cpu(), Some(Duration::from_millis(5)));
    }
}
