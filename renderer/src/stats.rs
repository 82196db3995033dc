//! Per-lens statistics of a frame and the pseudopupil they reveal (`render --lens-stats`, the
//! report's `pupil`).
//!
//! A lens's *brightness* is the mean linear luminance of the pixels whose camera ray entered it
//! first. The *dark lenses* are the lit lenses (those with pixels) darker than half the median lit
//! lens: the lenses that form the pseudopupil. The pupil's *mean axis* is the normalised sum of their
//! optical axes; its *angle to the camera* is the angle between that axis and the direction from
//! their mean centre to the camera; its *angular radius* is √2 × the RMS angle between each dark
//! lens's axis and the mean axis (exact for axes filling a disk uniformly).

use crate::camera::Camera;
use crate::frame::{Frame, NO_LENS};
use glam::{DVec3, Vec3};
use placement::LensLayout;

/// One lens as a frame sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LensStat {
    pub id: u32,
    /// Its centre projected to pixel coordinates (x right, y down); NaN behind the camera.
    pub px: f64,
    pub py: f64,
    /// Pixels whose camera ray entered this lens first.
    pub pixels: u32,
    /// Their mean linear luminance (0 when it has none).
    pub brightness: f64,
}

/// The pseudopupil found in a frame; see the module docs for each figure.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pupil {
    pub dark_lenses: Vec<u32>,
    pub mean_axis: Option<DVec3>,
    /// Degrees.
    pub angle_to_camera: Option<f64>,
    /// Degrees.
    pub angular_radius: Option<f64>,
}

fn srgb_to_linear(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Statistics of every lens of `layout` in `frame`, rendered from `camera`.
pub fn lens_stats(frame: &Frame, layout: &LensLayout, camera: &Camera) -> Vec<LensStat> {
    let mut sums = vec![(0u32, 0.0f64); layout.lenses.len()];
    for (id, px) in frame.lens_ids.iter().zip(frame.rgba.chunks_exact(4)) {
        if let Some(sum) = (*id != NO_LENS)
            .then(|| sums.get_mut(*id as usize))
            .flatten()
        {
            let [r, g, b] = [px[0], px[1], px[2]].map(srgb_to_linear);
            sum.0 += 1;
            sum.1 += 0.2126 * r + 0.7152 * g + 0.0722 * b;
        }
    }
    sums.iter()
        .enumerate()
        .map(|(i, &(pixels, total))| {
            let (px, py) = camera
                .project(layout.world_center(i), frame.width, frame.height)
                .unwrap_or((f64::NAN, f64::NAN));
            LensStat {
                id: i as u32,
                px,
                py,
                pixels,
                brightness: if pixels > 0 {
                    total / pixels as f64
                } else {
                    0.0
                },
            }
        })
        .collect()
}

/// The pseudopupil: the dark lenses and where their axes point.
pub fn pupil(stats: &[LensStat], layout: &LensLayout, camera: &Camera) -> Pupil {
    let mut lit: Vec<f64> = stats
        .iter()
        .filter(|s| s.pixels > 0)
        .map(|s| s.brightness)
        .collect();
    if lit.is_empty() {
        return Pupil::default();
    }
    lit.sort_by(f64::total_cmp);
    let median = lit[lit.len() / 2];
    let dark_lenses: Vec<u32> = stats
        .iter()
        .filter(|s| s.pixels > 0 && s.brightness < 0.5 * median)
        .map(|s| s.id)
        .collect();
    if dark_lenses.is_empty() {
        return Pupil {
            dark_lenses,
            ..Pupil::default()
        };
    }
    let axis_of = |id: u32| Vec3::from(layout.lenses[id as usize].axis).as_dvec3();
    let mean_axis = dark_lenses
        .iter()
        .map(|&id| axis_of(id))
        .sum::<DVec3>()
        .normalize_or_zero();
    let centre = dark_lenses
        .iter()
        .map(|&id| layout.world_center(id as usize))
        .sum::<DVec3>()
        / dark_lenses.len() as f64;
    let angle = |a: DVec3, b: DVec3| a.dot(b).clamp(-1.0, 1.0).acos().to_degrees();
    let rms = (dark_lenses
        .iter()
        .map(|&id| angle(axis_of(id), mean_axis).powi(2))
        .sum::<f64>()
        / dark_lenses.len() as f64)
        .sqrt();
    Pupil {
        angle_to_camera: Some(angle(mean_axis, camera.direction_from(centre))),
        angular_radius: Some(std::f64::consts::SQRT_2 * rms),
        mean_axis: Some(mean_axis),
        dark_lenses,
    }
}

/// Mean sphere tests per pixel over the pixels on the eye (those whose ray made any test).
pub fn mean_tests_per_pixel(frame: &Frame) -> f64 {
    let on_eye: Vec<u32> = frame.tests.iter().copied().filter(|&t| t > 0).collect();
    on_eye.iter().map(|&t| t as f64).sum::<f64>() / on_eye.len().max(1) as f64
}
