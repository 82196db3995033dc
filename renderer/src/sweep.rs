//! A simulated goniometer (`render --sweep`): the eye turned under the microscope, pose by pose,
//! as a biologist records the pseudopupil's motion to read the eye's axes.
//!
//! Poses are azimuth and elevation, in degrees, of the camera about the view it starts from (the
//! eye's mean axis unless `--look-from` says otherwise), around the point it looks at: azimuth
//! turns about the camera's up direction (positive toward its right), then elevation about its
//! turned right (positive up). The distance and the point looked at stay. Each pose's image is
//! written beside the output as `STEM_az+AAA.A_el+EEE.E.png` (signed, zero-padded degrees, one
//! decimal), and the ground truth as `STEM_truth.json`.

use crate::camera::Camera;
use glam::{DQuat, DVec3};
use placement::LensLayout;
use std::path::{Path, PathBuf};

/// One axis of a sweep: from `start` to `end` (included) in steps of `step`, degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepAxis {
    pub start: f64,
    pub end: f64,
    pub step: f64,
}

impl SweepAxis {
    /// Every angle of the axis, degrees.
    pub fn angles(&self) -> Vec<f64> {
        let count = ((self.end - self.start) / self.step + 1e-9).floor() as usize + 1;
        (0..count)
            .map(|k| self.start + k as f64 * self.step)
            .collect()
    }
}

/// A goniometer sweep: every azimuth with every elevation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sweep {
    pub azimuth: SweepAxis,
    pub elevation: SweepAxis,
}

/// The most poses one sweep may take.
pub const MAX_POSES: usize = 10_000;

impl Sweep {
    /// Parses `AZ0:AZ1:STEP,EL0:EL1:STEP` (degrees; an axis may be one angle, `A`).
    pub fn parse(text: &str) -> Result<Sweep, String> {
        let axis = |part: &str| -> Result<SweepAxis, String> {
            let v: Vec<f64> = part
                .split(':')
                .map(|t| t.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| format!("'{part}': {e}"))?;
            let axis = match v[..] {
                [a] => SweepAxis {
                    start: a,
                    end: a,
                    step: 1.0,
                },
                [start, end, step] => SweepAxis { start, end, step },
                _ => return Err(format!("'{part}': expected A or A0:A1:STEP")),
            };
            let finite = [axis.start, axis.end, axis.step]
                .iter()
                .all(|x| x.is_finite());
            if !finite || axis.step <= 0.0 || axis.end < axis.start {
                return Err(format!("'{part}': needs A0 <= A1 and STEP > 0"));
            }
            if axis.start.abs() > 180.0 || axis.end.abs() > 180.0 {
                return Err(format!("'{part}': angles within ±180 degrees"));
            }
            Ok(axis)
        };
        let (az, el) = text
            .split_once(',')
            .ok_or_else(|| format!("'{text}': expected AZ0:AZ1:STEP,EL0:EL1:STEP"))?;
        let sweep = Sweep {
            azimuth: axis(az)?,
            elevation: axis(el)?,
        };
        let poses = sweep.azimuth.angles().len() * sweep.elevation.angles().len();
        if poses > MAX_POSES {
            return Err(format!("'{text}': {poses} poses, at most {MAX_POSES}"));
        }
        Ok(sweep)
    }

    /// Every pose (azimuth, elevation), azimuth outer.
    pub fn poses(&self) -> Vec<(f64, f64)> {
        let elevations = self.elevation.angles();
        self.azimuth
            .angles()
            .into_iter()
            .flat_map(|az| elevations.iter().map(move |&el| (az, el)))
            .collect()
    }
}

/// `start` turned to pose (`azimuth`, `elevation`) degrees about the point it looks at.
pub fn pose_camera(start: &Camera, azimuth: f64, elevation: f64) -> Camera {
    let (right, up, _) = start.basis();
    let turn_az = DQuat::from_axis_angle(up, azimuth.to_radians());
    let turned_right = turn_az * right;
    let turn = DQuat::from_axis_angle(turned_right, -elevation.to_radians()) * turn_az;
    Camera {
        from: start.at + turn * (start.from - start.at),
        up: turn * up,
        ..*start
    }
}

/// Where pose (`azimuth`, `elevation`)'s image goes, beside `output`.
pub fn pose_path(output: &Path, azimuth: f64, elevation: f64) -> PathBuf {
    let stem = output
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy());
    output.with_file_name(format!("{stem}_az{azimuth:+06.1}_el{elevation:+06.1}.png"))
}

/// Where the ground truth goes, beside `output`.
pub fn truth_path(output: &Path) -> PathBuf {
    let stem = output
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy());
    output.with_file_name(format!("{stem}_truth.json"))
}

/// Where the axes of lenses `ids` come nearest together (least squares over the lines through
/// their centres along their axes, world units): for a pupil's lenses, where their rhabdoms'
/// virtual images superimpose, the deep pseudopupil's place. `None` for fewer than two lenses or
/// parallel axes.
pub fn axes_convergence(layout: &LensLayout, ids: &[u32]) -> Option<DVec3> {
    if ids.len() < 2 {
        return None;
    }
    // Σ (I − a aᵀ) x = Σ (I − a aᵀ) c.
    let (mut m, mut b) = (glam::DMat3::ZERO, DVec3::ZERO);
    for &id in ids {
        let a = glam::Vec3::from(layout.lenses()[id as usize].axis)
            .as_dvec3()
            .normalize();
        let c = layout.world_center(id as usize);
        let p = glam::DMat3::IDENTITY - glam::DMat3::from_cols(a * a.x, a * a.y, a * a.z);
        m += p;
        b += p * c;
    }
    (m.determinant().abs() > 1e-12).then(|| m.inverse() * b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweeps_parse_their_poses_and_refuse_what_is_not_one() {
        let s = Sweep::parse("-10:10:5,0").unwrap();
        assert_eq!(s.azimuth.angles(), [-10.0, -5.0, 0.0, 5.0, 10.0]);
        assert_eq!(s.poses().len(), 5);
        assert_eq!(Sweep::parse("0:1:0.25,-2:2:2").unwrap().poses().len(), 15);
        for bad in [
            "",
            "1",
            "1:2,3",
            "2:1:1,0",
            "0:1:0,0",
            "0:1:-1,0",
            "nan,0",
            "0:400:1,0",
            "-180:180:0.01,-90:90:1",
        ] {
            assert!(Sweep::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_pose_turns_the_camera_about_its_target_right_and_up() {
        let start = Camera::toward(DVec3::ZERO, DVec3::Z, 4.0, 30.0);
        let right = pose_camera(&start, 90.0, 0.0);
        assert!(
            (right.from - DVec3::new(4.0, 0.0, 0.0)).length() < 1e-9,
            "{}",
            right.from
        );
        let up = pose_camera(&start, 0.0, 90.0);
        assert!(
            (up.from - DVec3::new(0.0, 4.0, 0.0)).length() < 1e-9,
            "{}",
            up.from
        );
        let both = pose_camera(&start, 30.0, 20.0);
        assert!((both.from.length() - 4.0).abs() < 1e-9 && both.at == DVec3::ZERO);
        assert_eq!(
            pose_path(Path::new("out/run.png"), -5.0, 12.5),
            Path::new("out/run_az-005.0_el+012.5.png")
        );
    }
}
