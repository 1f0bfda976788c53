//! `shadelab bench`: parsing the filters and reporting; the measuring,
//! statistics, table and JSON are in `shadelab::bench`.

use super::exit::{errln, out, outln};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context as _, Result};

use super::{BenchArgs, EXIT_VALIDATION};
use shadelab::bench::gltf as gltf_bench;
use shadelab::bench::report::{matrix_table, targets_table, to_json};
use shadelab::bench::targets::{default_targets, run_object_targets, run_targets, OBJECT_COUNTS};
use shadelab::bench::{run_matrix, whole_frame, BenchMesh, Outcome, Plan, Progress};
use shadelab::output::write_bytes;

/// The folder of the Khronos glTF sample models, when there is one.
const SAMPLES_ENV: &str = "SHADELAB_SAMPLES";

pub const EXAMPLES: &str = "\
Examples:
  shadelab bench                                     the full matrix (several minutes on lavapipe)
  shadelab bench --quick                             a short subset, well under a minute
  shadelab bench --meshes 1m --sizes 1024 --models phong --samples 1,4 --frames 10
  shadelab bench --quick --json bench.json           the same numbers as JSON
  shadelab bench --targets                           whole render processes: wall time, peak memory
  shadelab bench --objects --runs 5                  whole renders of 2,500 to 100,000 objects or glTF nodes
  shadelab bench --big-mesh --frames 5               1M triangles: as built, vertex-cache order, two devices

Each configuration (mesh x size x model x samples) gets a fresh renderer:
'first' is its first frame, which includes pipeline creation and, on
lavapipe, the shaders' JIT compilation (Mesa may cache compiled shaders on
disk between runs). The stage columns are medians over --frames more
frames: prepare (mesh preparation), pipelines, upload, draw (wall clock),
gpu draw (the device's clock; '-' without timestamps), readback, encode (the
PNG encode files use, in memory) and frame (all of it). Set-up (instance,
device) is measured once per run. A configuration the device refuses is
listed as skipped; one that fails is listed and makes the exit status 1.";

/// Bench meshes, as `--meshes` gives them.
#[derive(Clone, Debug)]
pub struct Meshes(Vec<BenchMesh>);

/// `2k,100k,uv-sphere:slices=8,stacks=6,cube`: a piece with `=` but no `:`
/// continues the mesh spec before it (whose own parameters are separated
/// by commas).
pub fn parse_meshes(s: &str) -> Result<Meshes, String> {
    let mut specs: Vec<String> = Vec::new();
    for piece in s.split(',') {
        match specs.last_mut() {
            Some(last) if piece.contains('=') && !piece.contains(':') => {
                last.push(',');
                last.push_str(piece);
            }
            _ => specs.push(piece.to_string()),
        }
    }
    specs
        .iter()
        .map(|m| BenchMesh::parse(m))
        .collect::<Result<_, _>>()
        .map(Meshes)
}

/// Image sizes, as `--sizes` gives them.
#[derive(Clone, Debug)]
pub struct Sizes(Vec<(u32, u32)>);

/// `256,1024x768`: N is NxN.
pub fn parse_sizes(s: &str) -> Result<Sizes, String> {
    s.split(',')
        .map(|v| {
            let v = v.trim();
            let size = super::spec::size(v)?;
            if size.0 == 0 || size.1 == 0 {
                return Err(format!("image sides must be at least 1 pixel, got '{v}'"));
            }
            Ok(size)
        })
        .collect::<Result<_, _>>()
        .map(Sizes)
}

/// Sample counts, as `--samples` gives them.
#[derive(Clone, Debug)]
pub struct SampleCounts(Vec<u32>);

/// `1,4`: powers of two up to 64 (the device decides which it supports).
pub fn parse_samples(s: &str) -> Result<SampleCounts, String> {
    s.split(',')
        .map(|v| match v.trim().parse::<u32>() {
            Ok(n) if n.is_power_of_two() && n <= 64 => Ok(n),
            _ => Err(format!(
                "sample counts are powers of two from 1 to 64, got '{}' in '{s}'",
                v.trim()
            )),
        })
        .collect::<Result<_, _>>()
        .map(SampleCounts)
}

impl BenchArgs {
    /// The matrix: the full one or --quick, with each filter replacing its axis.
    fn plan(&self) -> Plan {
        let mut plan = if self.quick {
            Plan::quick()
        } else {
            Plan::full()
        };
        if let Some(m) = &self.meshes {
            plan.meshes.clone_from(&m.0);
        }
        if let Some(s) = &self.sizes {
            plan.sizes.clone_from(&s.0);
        }
        if let Some(m) = &self.models {
            plan.models.clone_from(&m.0);
        }
        if let Some(s) = &self.samples {
            plan.samples.clone_from(&s.0);
        }
        plan.frames = self.frames.unwrap_or(plan.frames);
        plan
    }
}

fn write_json(path: &Path, json: &str) -> Result<()> {
    write_bytes(path, json.as_bytes())?;
    outln!("wrote {}", path.display());
    Ok(())
}

pub fn run(args: BenchArgs) -> Result<ExitCode> {
    if let Some(path) = &args.json {
        super::out_dir::check_writable(path, "JSON file")?;
    }
    if args.targets {
        return run_target_processes(&args);
    }
    if let Some(counts) = &args.objects {
        return run_object_processes(&args, counts);
    }
    if let Some(files) = &args.gltf {
        return run_gltf(&args, files);
    }
    if args.big_mesh {
        let (rows, reorder) =
            shadelab::bench::big_mesh::run(&args.device.options(), args.frames.unwrap_or(3))?;
        out!("{}", shadelab::bench::big_mesh::table(&rows, reorder));
        return Ok(ExitCode::SUCCESS);
    }
    let plan = args.plan();
    let total = plan.configurations().len() as u64;
    let bar = super::progress::bar(total);
    let report = run_matrix(&plan, &args.device.options(), |event| match event {
        Progress::Device(name) => errln!(
            "shadelab bench: {total} configuration(s) on {name}, 1 + {} frame(s) each",
            plan.frames
        ),
        Progress::Start { config, .. } => bar.set_message(format!(
            "{} {}x{} {} {}x",
            config.mesh.label, config.width, config.height, config.model, config.samples
        )),
        Progress::Done {
            index,
            total,
            result,
        } => {
            bar.inc(1);
            let c = &result.config;
            let what = match &result.outcome {
                Outcome::Measured { first, medians } => {
                    let ms =
                        |stages: &[_]| whole_frame(stages).map_or(0.0, |t| t.as_secs_f64() * 1e3);
                    format!("frame {:.2} ms (first {:.2} ms)", ms(medians), ms(first))
                }
                Outcome::Skipped(why) => format!("skipped: {why}"),
                Outcome::Failed(why) => format!("FAILED: {why}"),
            };
            bar.suspend(|| {
                errln!(
                    "[{}/{total}] {} {}x{} {} {} sample(s): {what}",
                    index + 1,
                    c.mesh.label,
                    c.width,
                    c.height,
                    c.model,
                    c.samples
                )
            });
        }
    })?;
    bar.finish_and_clear();
    out!("{}", matrix_table(&report));
    if let Some(path) = &args.json {
        write_json(path, &to_json(Some(&report), None))?;
    }
    let failed = report
        .results
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Failed(_)))
        .count();
    let (errors, warnings) = report.validation_messages();
    drop(report);
    if failed > 0 {
        bail!("{failed} configuration(s) failed (listed in the table)");
    }
    if errors + warnings > 0 {
        errln!(
            "shadelab: the validation layer reported {errors} error(s) and {warnings} warning(s)"
        );
        return Ok(ExitCode::from(EXIT_VALIDATION));
    }
    Ok(ExitCode::SUCCESS)
}

/// `--gltf`: real models, timed by stage.
fn run_gltf(args: &BenchArgs, files: &[std::path::PathBuf]) -> Result<ExitCode> {
    let mut inputs = files.to_vec();
    if inputs.is_empty() {
        let dir = Path::new("target").join("bench-inputs");
        eprintln!(
            "shadelab bench: the 1M-triangle sphere is {}/uv-sphere-1m.glb",
            dir.display()
        );
        inputs.push(
            gltf_bench::sphere_glb(&dir)
                .with_context(|| format!("cannot write the sphere .glb in {}", dir.display()))?,
        );
        // The Khronos sample models are not part of the repository: they are
        // timed only where SHADELAB_SAMPLES names a folder holding them.
        let samples = std::env::var_os(SAMPLES_ENV).map(PathBuf::from);
        if samples.is_none() {
            eprintln!(
                "shadelab bench: {SAMPLES_ENV} is not set; the sample models DamagedHelmet and \
                 BoxTextured are left out"
            );
        }
        for model in samples.iter().flat_map(|samples| {
            [
                "DamagedHelmet/glTF-Binary/DamagedHelmet.glb",
                "BoxTextured/glTF-Binary/BoxTextured.glb",
            ]
            .map(|model| samples.join(model))
        }) {
            if model.is_file() {
                inputs.push(model);
            }
        }
        inputs.push(gltf_bench::TEXTURED_SPHERE_NAME.into());
    }
    let settings = gltf_bench::settings(shadelab::shading::ShadingModel::Gouraud);
    let mut rows = Vec::new();
    for path in &inputs {
        eprintln!("shadelab bench: {} x{}", path.display(), args.runs);
        let row = if path.as_os_str() == gltf_bench::TEXTURED_SPHERE_NAME && !path.exists() {
            gltf_bench::measure_textured_sphere(args.runs, &settings, &args.device.options())
        } else {
            gltf_bench::measure(path, args.runs, &settings, &args.device.options())
        };
        rows.push(row.map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?);
    }
    print!("{}", gltf_bench::table(&rows));
    Ok(ExitCode::SUCCESS)
}

/// The flags every child `shadelab render` of `--targets` and `--objects`
/// gets: the device choice and validation.
fn child_flags(args: &BenchArgs) -> Vec<String> {
    let mut extra = Vec::new();
    if let Some(device) = &args.device.device {
        extra.extend(["--device".to_string(), device.to_string()]);
    }
    if args.device.validation {
        extra.push("--validation".to_string());
    }
    extra
}

/// `--targets`: whole `shadelab render` processes of this very binary.
fn run_target_processes(args: &BenchArgs) -> Result<ExitCode> {
    let exe = std::env::current_exe().context("cannot find the shadelab binary to run")?;
    let extra = child_flags(args);
    let targets = default_targets();
    let bar = super::progress::bar(targets.len() as u64);
    let results = run_targets(&exe, &targets, args.runs, &extra, |target| {
        bar.inc(1);
        bar.suspend(|| errln!("shadelab bench: {} x{}", target.name, args.runs));
        bar.set_message(target.name.clone());
    })
    .context("cannot make a temporary folder for the targets' images")?;
    bar.finish_and_clear();
    report_targets(args, &results)
}

/// `--objects`: the many-objects curve, whole processes as `--targets`.
fn run_object_processes(args: &BenchArgs, counts: &[u32]) -> Result<ExitCode> {
    let exe = std::env::current_exe().context("cannot find the shadelab binary to run")?;
    let extra = child_flags(args);
    let counts: Vec<usize> = if counts.is_empty() {
        OBJECT_COUNTS.to_vec()
    } else {
        counts.iter().map(|&c| c as usize).collect()
    };
    let bar = super::progress::bar(counts.len() as u64);
    let results = run_object_targets(&exe, &counts, args.runs, &extra, |target| {
        bar.inc(1);
        bar.suspend(|| errln!("shadelab bench: {} x{}", target.name, args.runs));
        bar.set_message(target.name.clone());
    })
    .context("cannot write the scene files or images in a temporary folder")?;
    bar.finish_and_clear();
    report_targets(args, &results)
}

/// Prints the targets' table (and JSON); fails if a target failed.
fn report_targets(
    args: &BenchArgs,
    results: &[shadelab::bench::targets::TargetResult],
) -> Result<ExitCode> {
    out!("{}", targets_table(results));
    if let Some(path) = &args.json {
        write_json(path, &to_json(None, Some(results)))?;
    }
    let failed = results.iter().filter(|r| r.failure.is_some()).count();
    if failed > 0 {
        bail!("{failed} target(s) failed (listed in the table)");
    }
    Ok(ExitCode::SUCCESS)
}
