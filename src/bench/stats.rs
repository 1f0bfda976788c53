//! A frame's stages and their medians.

use std::time::Duration;

use crate::gpu::Timings;

/// One stage of a frame and how long it took; `None` where the device
/// cannot say (the GPU clock without timestamp queries).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageTime {
    /// The stage's name: a table column and a JSON key (spaces become `_`).
    pub name: &'static str,
    /// How long it took.
    pub time: Option<Duration>,
}

/// The name of the last stage, the whole frame.
pub const WHOLE_FRAME: &str = "frame";

/// The whole-frame time among `stages` (from [`frame_stages`]).
pub fn whole_frame(stages: &[StageTime]) -> Option<Duration> {
    stages
        .iter()
        .find(|s| s.name == WHOLE_FRAME)
        .and_then(|s| s.time)
}

/// The stages of one frame, in table order: the one place that turns a
/// renderer's [`Timings`] into rows (a new field is one line here).
/// `encode` is the in-memory PNG encode, `frame` the whole frame (render
/// and encode) by the wall clock.
pub fn frame_stages(timings: &Timings, encode: Duration, frame: Duration) -> Vec<StageTime> {
    let stage = |name, time| StageTime { name, time };
    vec![
        stage("prepare", Some(timings.prepare)),
        stage("pipelines", Some(timings.pipelines)),
        stage("upload", Some(timings.upload)),
        stage("draw", Some(timings.draw)),
        stage("gpu draw", timings.gpu_draw),
        stage("readback", Some(timings.readback)),
        stage("encode", Some(encode)),
        stage(WHOLE_FRAME, Some(frame)),
    ]
}

/// The median of `times`: the middle one, or the mean of the two middle
/// ones. `None` when `times` is empty or any time is missing (a stage
/// measured on some frames only has no honest median).
pub fn median(times: &[Option<Duration>]) -> Option<Duration> {
    let mut known: Vec<Duration> = times.iter().copied().collect::<Option<_>>()?;
    known.sort_unstable();
    let n = known.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(known[n / 2]),
        _ => Some((known[n / 2 - 1] + known[n / 2]) / 2),
    }
}

/// Each stage's median over `frames` (all produced by [`frame_stages`],
/// so they list the same stages in the same order); `None` without frames.
pub fn stage_medians(frames: &[Vec<StageTime>]) -> Option<Vec<StageTime>> {
    let first = frames.first()?;
    Some(
        first
            .iter()
            .enumerate()
            .map(|(i, stage)| {
                let times: Vec<Option<Duration>> = frames
                    .iter()
                    .map(|f| f.get(i).and_then(|s| s.time))
                    .collect();
                StageTime {
                    name: stage.name,
                    time: median(&times),
                }
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Option<Duration> {
        Some(Duration::from_millis(n))
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[ms(5), ms(1), ms(3)]), ms(3));
        assert_eq!(median(&[ms(4), ms(1), ms(2), ms(10)]), ms(3));
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[ms(1), None]), None);
    }

    #[test]
    fn every_timing_becomes_a_stage_and_a_missing_gpu_clock_stays_missing() {
        let timings = Timings {
            draw: Duration::from_millis(7),
            ..Timings::default()
        };
        let stages = frame_stages(&timings, Duration::from_millis(2), Duration::from_millis(9));
        let names: Vec<&str> = stages.iter().map(|s| s.name).collect();
        assert_eq!(
            names,
            [
                "prepare",
                "pipelines",
                "upload",
                "draw",
                "gpu draw",
                "readback",
                "encode",
                "frame"
            ]
        );
        assert_eq!(stages[3].time, ms(7));
        assert_eq!(stages[4].time, None);
        assert_eq!(stages[6].time, ms(2));
    }

    #[test]
    fn stage_medians_go_stage_by_stage() {
        let frame = |draw| {
            frame_stages(
                &Timings {
                    draw: Duration::from_millis(draw),
                    ..Timings::default()
                },
                Duration::ZERO,
                Duration::from_millis(draw + 1),
            )
        };
        let medians = stage_medians(&[frame(9), frame(1), frame(4)]).unwrap();
        assert_eq!(medians[3].time, ms(4));
        assert_eq!(medians[7].time, ms(5));
        assert_eq!(stage_medians(&[]), None);
    }
}
