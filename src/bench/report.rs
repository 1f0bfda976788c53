//! The bench's results as an aligned text table and as JSON.

use std::collections::BTreeMap;
use std::time::Duration;

use serde::Serialize;

use super::stats::{whole_frame, StageTime};
use super::targets::TargetResult;
use super::{ConfigResult, MatrixReport, Outcome};

/// Milliseconds with two decimals, `-` where unknown.
fn ms(time: Option<Duration>) -> String {
    time.map_or_else(|| "-".into(), |t| format!("{:.2}", t.as_secs_f64() * 1e3))
}

/// `1000000` as `1,000,000`.
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A table cell: text aligned left or right in its column.
enum Cell {
    Left(String),
    Right(String),
}

/// A row: cells, then optionally a note that runs on past the columns it
/// replaces (a skipped configuration).
struct Row {
    cells: Vec<Cell>,
    note: Option<String>,
}

/// Lays `rows` out under `headers`, two spaces between columns. A column
/// is right-aligned (header included) when its first cell is.
fn aligned(headers: &[&str], rows: &[Row]) -> String {
    let mut widths: Vec<usize> = headers.iter().map(|h| h.len()).collect();
    let mut right = vec![false; headers.len()];
    for row in rows {
        for (i, cell) in row.cells.iter().enumerate() {
            let text = match cell {
                Cell::Left(t) => t,
                Cell::Right(t) => t,
            };
            widths[i] = widths[i].max(text.chars().count());
        }
    }
    if let Some(row) = rows.iter().find(|r| r.note.is_none()).or(rows.first()) {
        for (i, cell) in row.cells.iter().enumerate() {
            right[i] = matches!(cell, Cell::Right(_));
        }
    }
    let line = |cells: Vec<(bool, &str)>, note: Option<&str>| {
        let mut out = String::new();
        for (i, (right, text)) in cells.iter().enumerate() {
            if i > 0 {
                out.push_str("  ");
            }
            let pad = widths[i].saturating_sub(text.chars().count());
            if *right {
                out.push_str(&" ".repeat(pad));
                out.push_str(text);
            } else {
                out.push_str(text);
                out.push_str(&" ".repeat(pad));
            }
        }
        if let Some(note) = note {
            out.push_str("  ");
            out.push_str(note);
        }
        out.trim_end().to_string() + "\n"
    };
    let mut out = line(
        headers
            .iter()
            .enumerate()
            .map(|(i, h)| (right[i], *h))
            .collect(),
        None,
    );
    for row in rows {
        let cells = row
            .cells
            .iter()
            .map(|c| match c {
                Cell::Left(t) => (false, t.as_str()),
                Cell::Right(t) => (true, t.as_str()),
            })
            .collect();
        out.push_str(&line(cells, row.note.as_deref()));
    }
    out
}

/// The columns that describe a configuration, before its times.
const CONFIG_HEADERS: [&str; 5] = ["mesh", "triangles", "size", "model", "samples"];

fn config_cells(result: &ConfigResult) -> Vec<Cell> {
    let c = &result.config;
    vec![
        Cell::Left(c.mesh.label.clone()),
        Cell::Right(thousands(result.triangles)),
        Cell::Left(format!("{}x{}", c.width, c.height)),
        Cell::Left(c.model.name().to_string()),
        Cell::Right(c.samples.to_string()),
    ]
}

/// The stage names of the first measured configuration (every measured
/// one has the same, from [`super::frame_stages`]).
fn stage_names(report: &MatrixReport) -> Vec<&'static str> {
    report
        .results
        .iter()
        .find_map(|r| match &r.outcome {
            Outcome::Measured { medians, .. } => Some(medians.iter().map(|s| s.name).collect()),
            _ => None,
        })
        .unwrap_or_default()
}

/// The matrix as text: a header (device, set-up, what the numbers are)
/// and one row per configuration, times in milliseconds.
pub fn matrix_table(report: &MatrixReport) -> String {
    let mut out = format!("device: {}\n", report.device);
    if report.validation {
        out.push_str("validation layer on: these timings are not representative\n");
    }
    out.push_str(&format!(
        "set-up, once per run: instance {} ms, device {} ms\n",
        ms(Some(report.set_up.instance)),
        ms(Some(report.set_up.device))
    ));
    out.push_str(&format!(
        "times in ms; 'first': the first frame of each configuration (pipelines, shader \
         compilation included);\nthe stages: medians of the {} frame(s) after it; \
         '-': the device has no clock for it\n\n",
        report.frames
    ));
    let stages = stage_names(report);
    let mut headers: Vec<&str> = CONFIG_HEADERS.to_vec();
    headers.push("first");
    headers.extend(&stages);
    let rows: Vec<Row> = report
        .results
        .iter()
        .map(|result| {
            let mut cells = config_cells(result);
            let note = match &result.outcome {
                Outcome::Measured { first, medians } => {
                    cells.push(Cell::Right(ms(whole_frame(first))));
                    cells.extend(medians.iter().map(|s| Cell::Right(ms(s.time))));
                    None
                }
                Outcome::Skipped(why) => Some(format!("skipped: {why}")),
                Outcome::Failed(why) => Some(format!("FAILED: {why}")),
            };
            Row { cells, note }
        })
        .collect();
    out.push_str(&aligned(&headers, &rows));
    out
}

/// The targets as text: median wall time and peak memory per target.
pub fn targets_table(results: &[TargetResult]) -> String {
    let headers = [
        "target",
        "runs",
        "median wall ms",
        "median cpu ms",
        "peak MiB",
        "command",
    ];
    let rows: Vec<Row> = results
        .iter()
        .map(|r| Row {
            cells: vec![
                Cell::Left(r.target.name.clone()),
                Cell::Right(r.runs.len().to_string()),
                Cell::Right(ms(r.median())),
                Cell::Right(ms(r.median_cpu())),
                Cell::Right(r.peak_memory_mib.map_or("-".into(), |m| m.to_string())),
                Cell::Left(format!(
                    "{}shadelab {}",
                    r.target
                        .env
                        .iter()
                        .map(|(k, v)| format!("{k}={v} "))
                        .collect::<String>(),
                    r.target.args.join(" ")
                )),
            ],
            note: r.failure.as_ref().map(|f| format!("FAILED: {f}")),
        })
        .collect();
    let mut out = String::from(
        "whole processes, in rounds (wall time from spawn to exit; cpu: user and system, all threads; peak memory: the child's VmHWM)\n\n",
    );
    out.push_str(&aligned(&headers, &rows));
    out
}

/// Stage times in milliseconds by JSON key (`gpu draw` as `gpu_draw`);
/// `null` where unknown.
fn stage_map(stages: &[StageTime]) -> BTreeMap<String, Option<f64>> {
    stages
        .iter()
        .map(|s| {
            (
                s.name.replace(' ', "_"),
                s.time.map(|t| t.as_secs_f64() * 1e3),
            )
        })
        .collect()
}

#[derive(Serialize)]
struct JsonReport {
    shadelab: &'static str,
    matrix: Option<JsonMatrix>,
    targets: Option<Vec<JsonTarget>>,
}

#[derive(Serialize)]
struct JsonMatrix {
    device: String,
    validation: bool,
    set_up_ms: BTreeMap<String, f64>,
    frames: u32,
    configurations: Vec<JsonConfig>,
}

#[derive(Serialize)]
struct JsonConfig {
    mesh: String,
    triangles: u64,
    width: u32,
    height: u32,
    model: &'static str,
    samples: u32,
    /// `measured`, `skipped` or `failed`.
    status: &'static str,
    note: Option<String>,
    first_frame_ms: Option<BTreeMap<String, Option<f64>>>,
    median_ms: Option<BTreeMap<String, Option<f64>>>,
}

#[derive(Serialize)]
struct JsonTarget {
    name: String,
    command: Vec<String>,
    env: Vec<(String, String)>,
    runs_ms: Vec<f64>,
    cpu_ms: Vec<f64>,
    median_wall_ms: Option<f64>,
    median_cpu_ms: Option<f64>,
    peak_memory_mib: Option<u64>,
    status: &'static str,
    note: Option<String>,
}

fn json_config(result: &ConfigResult) -> JsonConfig {
    let c = &result.config;
    let (status, note, first, medians) = match &result.outcome {
        Outcome::Measured { first, medians } => (
            "measured",
            None,
            Some(stage_map(first)),
            Some(stage_map(medians)),
        ),
        Outcome::Skipped(why) => ("skipped", Some(why.clone()), None, None),
        Outcome::Failed(why) => ("failed", Some(why.clone()), None, None),
    };
    JsonConfig {
        mesh: c.mesh.label.clone(),
        triangles: result.triangles,
        width: c.width,
        height: c.height,
        model: c.model.name(),
        samples: c.samples,
        status,
        note,
        first_frame_ms: first,
        median_ms: medians,
    }
}

fn json_target(result: &TargetResult) -> JsonTarget {
    let ms = |t: Duration| t.as_secs_f64() * 1e3;
    JsonTarget {
        name: result.target.name.clone(),
        command: result.target.args.clone(),
        env: result.target.env.clone(),
        runs_ms: result.runs.iter().copied().map(ms).collect(),
        cpu_ms: result.cpu.iter().copied().map(ms).collect(),
        median_wall_ms: result.median().map(ms),
        median_cpu_ms: result.median_cpu().map(ms),
        peak_memory_mib: result.peak_memory_mib,
        status: if result.failure.is_some() {
            "failed"
        } else {
            "measured"
        },
        note: result.failure.clone(),
    }
}

/// The same data as the tables, as pretty-printed JSON: `matrix` and
/// `targets`, each `null` when that part did not run.
pub fn to_json(matrix: Option<&MatrixReport>, targets: Option<&[TargetResult]>) -> String {
    let matrix = matrix.map(|m| JsonMatrix {
        device: m.device.clone(),
        validation: m.validation,
        set_up_ms: [
            (
                "instance".to_string(),
                m.set_up.instance.as_secs_f64() * 1e3,
            ),
            ("device".to_string(), m.set_up.device.as_secs_f64() * 1e3),
        ]
        .into_iter()
        .collect(),
        frames: m.frames,
        configurations: m.results.iter().map(json_config).collect(),
    });
    let report = JsonReport {
        shadelab: env!("CARGO_PKG_VERSION"),
        matrix,
        targets: targets.map(|t| t.iter().map(json_target).collect()),
    };
    // Plain data with string keys: serialising cannot fail.
    serde_json::to_string_pretty(&report).unwrap_or_default() + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::{frame_stages, BenchMesh, Config, SetUp};
    use crate::gpu::Timings;
    use crate::shading::ShadingModel;

    fn report() -> MatrixReport {
        let config = |model| Config {
            mesh: BenchMesh::parse("2k").unwrap(),
            width: 64,
            height: 64,
            model,
            samples: 1,
        };
        let stages = frame_stages(
            &Timings {
                draw: Duration::from_micros(1500),
                ..Timings::default()
            },
            Duration::from_millis(1),
            Duration::from_millis(3),
        );
        MatrixReport {
            device: "test device".into(),
            set_up: SetUp {
                instance: Duration::from_millis(10),
                device: Duration::from_millis(2),
            },
            frames: 2,
            validation: false,
            results: vec![
                ConfigResult {
                    config: config(ShadingModel::Gouraud),
                    triangles: 2048,
                    outcome: Outcome::Measured {
                        first: stages.clone(),
                        medians: stages,
                    },
                },
                ConfigResult {
                    config: config(ShadingModel::Phong),
                    triangles: 2048,
                    outcome: Outcome::Skipped("too big".into()),
                },
            ],
            validation_counts: Vec::new(),
        }
    }

    #[test]
    fn the_table_has_a_row_per_configuration_and_notes_skips() {
        let table = matrix_table(&report());
        assert!(table.contains("device: test device"), "{table}");
        let lines: Vec<&str> = table.lines().collect();
        let header = lines.iter().position(|l| l.starts_with("mesh")).unwrap();
        assert!(lines[header].contains("gpu draw"), "{table}");
        let measured = lines[header + 1];
        assert!(measured.contains("2,048") && measured.contains("gouraud"));
        assert!(
            measured.contains("1.50") && measured.contains(" - "),
            "{measured}"
        );
        assert!(lines[header + 2].ends_with("skipped: too big"), "{table}");
        // Right-aligned columns line up with their headers.
        let end = |l: &str, word: &str| l.find(word).unwrap() + word.len();
        assert_eq!(end(lines[header], "frame"), measured.len());
    }

    #[test]
    fn json_holds_the_configurations_and_their_medians() {
        let json: serde_json::Value =
            serde_json::from_str(&to_json(Some(&report()), None)).unwrap();
        let configs = json["matrix"]["configurations"].as_array().unwrap();
        assert_eq!(configs.len(), 2);
        assert_eq!(configs[0]["median_ms"]["draw"], 1.5);
        assert!(configs[0]["median_ms"]["gpu_draw"].is_null());
        assert_eq!(configs[1]["status"], "skipped");
        assert!(json["targets"].is_null());
    }

    #[test]
    fn thousands_separators() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(100_352), "100,352");
        assert_eq!(thousands(1_000_000), "1,000,000");
    }
}
