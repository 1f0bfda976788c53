//! Frame sequences as scenes: a camera orbiting the scene (turntable) or
//! its lights circling the object (orbit light), and the animated images
//! ([`encode`]) that show them. Pure data and encoding; nothing here knows
//! about Vulkan.
//!
//! A frame is a whole [`Scene`], so a sequence can go straight to
//! `Renderer::render_many`. Cloning a scene is cheap: its meshes are shared
//! through `Arc`, and the motions here change only the camera or the
//! lights, never a mesh.

pub mod encode;

use std::fmt;
use std::path::{Path, PathBuf};

use glam::{Quat, Vec3};

use crate::scene::Scene;

/// The most frames a sequence may have: ten per degree of a full turn,
/// far more than any figure needs and few enough to keep a mistyped count
/// from running for hours.
pub const MAX_FRAMES: usize = 3600;

/// Why a frame sequence cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum SequenceError {
    /// The frame count is outside `1..=MAX_FRAMES`.
    #[error("the number of frames must be from 1 to {MAX_FRAMES}, got {0}")]
    FrameCount(usize),
    /// The axis of the motion is undefined.
    #[error("{0}")]
    Axis(&'static str),
}

/// Checks a frame count: 1 to [`MAX_FRAMES`].
pub fn check_frame_count(count: usize) -> Result<(), SequenceError> {
    if (1..=MAX_FRAMES).contains(&count) {
        Ok(())
    } else {
        Err(SequenceError::FrameCount(count))
    }
}

/// What moves from frame to frame. Every motion is one full turn over the
/// sequence, in equal steps: frame `i` of `n` is turned by 360° · i / n, so
/// frame 0 is the scene as given and the sequence loops without repeating a
/// frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Motion {
    /// The eye orbits the camera's target about the camera's up axis
    /// (counter-clockwise seen from above, by the right-hand rule about
    /// `up`); target and up stay, so the object seems to spin the other
    /// way on a turntable. Lights stay where they are in the world.
    Turntable,
    /// Every light circles the view axis, the line from the target to the
    /// eye (counter-clockwise as the viewer sees it). A light's distance
    /// from the axis and its height along it do not change, so its
    /// highlight travels once round the visible side of the object at a
    /// constant angle from the centre, crossing vertices and triangle
    /// interiors in turn: the classic demonstration of Gouraud's highlight
    /// jumping from vertex to vertex while Phong's glides. Directional
    /// lights turn their direction; point and spot lights their position,
    /// and spot lights also their cone axis (a spot aimed at the target
    /// stays aimed at it). A light on the view axis (a headlight) does not
    /// move. The camera stays.
    OrbitLight,
}

impl Motion {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Turntable => "turntable",
            Motion::OrbitLight => "orbit-light",
        }
    }

    /// The rotation axis (unit length, through the camera's target) of this
    /// motion for `scene`.
    pub fn axis(self, scene: &Scene) -> Result<Vec3, SequenceError> {
        let camera = &scene.camera;
        let (axis, problem) = match self {
            Motion::Turntable => (camera.up, "a turntable needs a non-zero camera up vector"),
            Motion::OrbitLight => (
                camera.eye - camera.target,
                "an orbiting light needs the eye and the target apart",
            ),
        };
        axis.try_normalize().ok_or(SequenceError::Axis(problem))
    }

    /// The `count` frames of this motion applied to `scene`, made one at a
    /// time as they are asked for. Fails on a count outside
    /// `1..=MAX_FRAMES` or an undefined axis.
    pub fn frames(self, scene: &Scene, count: usize) -> Result<Frames<'_>, SequenceError> {
        check_frame_count(count)?;
        let axis = self.axis(scene)?;
        Ok(Frames {
            motion: self,
            scene,
            axis,
            count,
            next: 0,
        })
    }

    /// Frame `index` of `count` (`index` taken modulo `count`).
    fn frame(self, scene: &Scene, axis: Vec3, index: usize, count: usize) -> Scene {
        let index = index % count;
        if index == 0 {
            // Exactly the input: rotating by zero still rounds.
            return scene.clone();
        }
        let angle = std::f64::consts::TAU * index as f64 / count as f64;
        let rotation = Quat::from_axis_angle(axis, angle as f32);
        let centre = scene.camera.target;
        let about_centre = |p: Vec3| centre + rotation * (p - centre);
        let mut frame = scene.clone();
        match self {
            Motion::Turntable => frame.camera.eye = about_centre(scene.camera.eye),
            Motion::OrbitLight => {
                for light in &mut frame.lights {
                    light.kind = light.kind.moved(about_centre, |d| rotation * d);
                }
            }
        }
        frame
    }
}

impl fmt::Display for Motion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The frames of a [`Motion`], in order; see [`Motion::frames`].
#[derive(Clone, Debug)]
pub struct Frames<'a> {
    motion: Motion,
    scene: &'a Scene,
    axis: Vec3,
    count: usize,
    next: usize,
}

impl Frames<'_> {
    /// Frame `index` of the sequence (`index` taken modulo its length).
    pub fn frame(&self, index: usize) -> Scene {
        self.motion.frame(self.scene, self.axis, index, self.count)
    }
}

impl Iterator for Frames<'_> {
    type Item = Scene;

    fn next(&mut self) -> Option<Scene> {
        if self.next == self.count {
            return None;
        }
        let frame = self.frame(self.next);
        self.next += 1;
        Some(frame)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.count - self.next;
        (left, Some(left))
    }
}

impl ExactSizeIterator for Frames<'_> {}

/// `count` frames of the camera orbiting `scene` (see [`Motion::Turntable`]).
pub fn turntable(scene: &Scene, count: usize) -> Result<Frames<'_>, SequenceError> {
    Motion::Turntable.frames(scene, count)
}

/// `count` frames of the lights circling the object (see
/// [`Motion::OrbitLight`]).
pub fn orbit_light(scene: &Scene, count: usize) -> Result<Frames<'_>, SequenceError> {
    Motion::OrbitLight.frames(scene, count)
}

/// The file of frame `index` of `count` next to `output`: `out.png` gives
/// `out-000.png`, `out-001.png`, ..., numbered from 0 and zero-padded to the
/// width of `count - 1`, at least three digits, so the files sort in order.
pub fn frame_path(output: &Path, index: usize, count: usize) -> PathBuf {
    let width = digits(count.saturating_sub(1)).max(3);
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "frame".into());
    let name = match output.extension() {
        Some(ext) => format!("{stem}-{index:0width$}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{index:0width$}"),
    };
    output.with_file_name(name)
}

fn digits(mut n: usize) -> usize {
    let mut digits = 1;
    while n >= 10 {
        n /= 10;
        digits += 1;
    }
    digits
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::scene::{Light, LightKind};

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-4
    }

    fn scene_with_every_light_kind() -> Scene {
        let mut scene = Scene::default_scene();
        scene.camera.eye = Vec3::new(1.0, 2.0, 3.0);
        scene.camera.target = Vec3::new(0.5, -0.5, 0.0);
        scene.lights = vec![
            Light::white(LightKind::Directional {
                direction: Vec3::new(1.0, 1.0, 1.0),
            }),
            Light::white(LightKind::Point {
                position: Vec3::new(-3.0, 4.0, 5.0),
            }),
            Light::white(LightKind::Spot {
                position: Vec3::new(2.0, 0.0, 2.0),
                direction: Vec3::new(-2.0, 0.0, -2.0),
                cutoff_degrees: 20.0,
                exponent: 2.0,
            }),
        ];
        scene
    }

    #[test]
    fn frame_zero_is_the_input() {
        let scene = scene_with_every_light_kind();
        for motion in [Motion::Turntable, Motion::OrbitLight] {
            for count in [1, 2, 7, 360] {
                let first = motion.frames(&scene, count).unwrap().next().unwrap();
                assert_eq!(first, scene, "{motion} of {count}");
            }
        }
    }

    #[test]
    fn a_sequence_has_the_frames_asked_for() {
        let scene = Scene::default_scene();
        let frames = turntable(&scene, 24).unwrap();
        assert_eq!(frames.len(), 24);
        assert_eq!(frames.count(), 24);
    }

    #[test]
    fn frame_counts_outside_the_range_are_refused() {
        let scene = Scene::default_scene();
        for count in [0, MAX_FRAMES + 1, usize::MAX] {
            let error = turntable(&scene, count).unwrap_err();
            assert!(
                error
                    .to_string()
                    .contains(&format!("from 1 to {MAX_FRAMES}")),
                "{error}"
            );
            assert!(orbit_light(&scene, count).is_err());
        }
        assert!(turntable(&scene, MAX_FRAMES).is_ok());
    }

    #[test]
    fn half_way_round_a_turntable_the_eye_is_opposite() {
        let scene = scene_with_every_light_kind();
        let camera = scene.camera;
        let half = turntable(&scene, 8).unwrap().frame(4);
        // Opposite across the up axis through the target: the part of
        // eye - target across the axis flips, the part along it stays.
        let offset = camera.eye - camera.target;
        let up = camera.up.normalize();
        let along = up * offset.dot(up);
        let expected = camera.target + along - (offset - along);
        assert!(close(half.camera.eye, expected), "{:?}", half.camera.eye);
        assert_eq!(half.camera.target, camera.target);
        assert_eq!(half.camera.up, camera.up);
        assert_eq!(half.lights, scene.lights);
    }

    #[test]
    fn a_turntable_keeps_the_eye_at_its_distance_and_height() {
        let scene = scene_with_every_light_kind();
        let camera = scene.camera;
        let distance = camera.eye.distance(camera.target);
        let height = (camera.eye - camera.target).dot(camera.up);
        let frames: Vec<Scene> = turntable(&scene, 12).unwrap().collect();
        for frame in &frames {
            let eye = frame.camera.eye;
            assert!((eye.distance(camera.target) - distance).abs() < 1e-4);
            assert!(((eye - camera.target).dot(camera.up) - height).abs() < 1e-4);
            assert!(frame.camera.problem().is_none());
        }
        // Every frame is a different viewpoint.
        for (i, a) in frames.iter().enumerate() {
            for b in &frames[i + 1..] {
                assert!(!close(a.camera.eye, b.camera.eye));
            }
        }
    }

    #[test]
    fn a_quarter_turn_goes_counter_clockwise_seen_from_above() {
        let scene = Scene::default_scene(); // eye on +Z, up +Y
        let quarter = turntable(&scene, 4).unwrap().frame(1);
        assert!(close(quarter.camera.eye, Vec3::new(3.5, 0.0, 0.0)));
    }

    #[test]
    fn orbiting_lights_turn_about_the_view_axis() {
        let scene = scene_with_every_light_kind();
        let camera = scene.camera;
        let axis = (camera.eye - camera.target).normalize();
        let n = 6;
        let frames = orbit_light(&scene, n).unwrap();
        for i in 0..n {
            let frame = frames.frame(i);
            assert_eq!(frame.camera, camera);
            let rotation = Quat::from_axis_angle(axis, std::f32::consts::TAU * i as f32 / n as f32);
            for (moved, original) in frame.lights.iter().zip(&scene.lights) {
                assert_eq!(moved.diffuse, original.diffuse);
                match (moved.kind, original.kind) {
                    (
                        LightKind::Directional { direction: d },
                        LightKind::Directional { direction: d0 },
                    ) => {
                        assert!(close(d, rotation * d0));
                        assert!((d.dot(axis) - d0.dot(axis)).abs() < 1e-4);
                    }
                    (LightKind::Point { position: p }, LightKind::Point { position: p0 }) => {
                        assert!(close(p, camera.target + rotation * (p0 - camera.target)));
                        // Same distance from the target and same height along the axis.
                        let (r, r0) = (p - camera.target, p0 - camera.target);
                        assert!((r.length() - r0.length()).abs() < 1e-4);
                        assert!((r.dot(axis) - r0.dot(axis)).abs() < 1e-4);
                    }
                    (
                        LightKind::Spot {
                            position: p,
                            direction: d,
                            cutoff_degrees,
                            ..
                        },
                        LightKind::Spot {
                            position: p0,
                            direction: d0,
                            cutoff_degrees: c0,
                            ..
                        },
                    ) => {
                        assert!(close(p, camera.target + rotation * (p0 - camera.target)));
                        assert!(close(d, rotation * d0));
                        assert_eq!(cutoff_degrees, c0);
                    }
                    other => panic!("the kind of light changed: {other:?}"),
                }
            }
        }
    }

    #[test]
    fn a_light_goes_counter_clockwise_as_the_viewer_sees_it() {
        let mut scene = Scene::default_scene(); // eye on +Z
        scene.lights = vec![Light::white(LightKind::Point {
            position: Vec3::new(2.0, 0.0, 1.0),
        })];
        let quarter = orbit_light(&scene, 4).unwrap().frame(1);
        let LightKind::Point { position } = quarter.lights[0].kind else {
            panic!("still a point light");
        };
        assert!(close(position, Vec3::new(0.0, 2.0, 1.0)), "{position:?}");
    }

    #[test]
    fn frames_share_the_meshes_of_the_input() {
        let scene = Scene::default_scene();
        for frame in orbit_light(&scene, 3)
            .unwrap()
            .chain(turntable(&scene, 3).unwrap())
        {
            assert!(Arc::ptr_eq(&frame.objects[0].mesh, &scene.objects[0].mesh));
        }
    }

    #[test]
    fn an_undefined_axis_is_an_error() {
        let mut scene = Scene::default_scene();
        scene.camera.up = Vec3::ZERO;
        assert!(turntable(&scene, 4).unwrap_err().to_string().contains("up"));
        scene.camera.target = scene.camera.eye;
        assert!(orbit_light(&scene, 4)
            .unwrap_err()
            .to_string()
            .contains("eye"));
    }

    #[test]
    fn frame_files_are_numbered_next_to_the_output() {
        let out = Path::new("dir/out.png");
        assert_eq!(frame_path(out, 0, 24), Path::new("dir/out-000.png"));
        assert_eq!(frame_path(out, 23, 24), Path::new("dir/out-023.png"));
        assert_eq!(frame_path(out, 5, 1000), Path::new("dir/out-005.png"));
        assert_eq!(frame_path(out, 5, 1001), Path::new("dir/out-0005.png"));
        assert_eq!(frame_path(out, 1000, 3600), Path::new("dir/out-1000.png"));
        assert_eq!(
            frame_path(Path::new("a.b.PNG"), 1, 2),
            Path::new("a.b-001.PNG")
        );
    }
}
